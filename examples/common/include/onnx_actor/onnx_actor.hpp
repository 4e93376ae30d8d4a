// onnx_actor/onnx_actor.hpp — the deployable actor as an ONNX model (opset 13), written with ONNX's
// own protobuf schema and validated by its checker: the observation normalizer folded in, then the MLP.
//   obs [batch, O] → Sub(mean) → Div(denom) → Clip(−clip, clip) → (Gemm → Elu)* → Gemm → actions [batch, A]
// The same arithmetic as the trainer's TorchScript export (examples/trainer/src/export.cpp), so both
// files give the same actions. A room below the trainer (the writer's user) and the evaluator (the
// reader's): library unirelo_onnx of examples/common, which links neither.
#pragma once

#include <string>
#include <vector>

namespace onnx_actor {

/// An exported actor in plain numbers (what the checkpoint's 'policy' section holds).
struct ActorWeights {
  struct Layer {
    int out = 0, in = 0;
    std::vector<float> W;  ///< out × in, row-major.
    std::vector<float> b;  ///< out.
  };
  int obs_dim = 0, action_dim = 0;
  std::vector<Layer> layers;   ///< ELU between layers, none after the last.
  std::vector<float> obs_mean, obs_denom;
  double obs_clip = 0;
};

/// The fixed tensor names of the ONNX file (also listed in the JSON sidecar).
inline constexpr const char* kOnnxInput = "obs";
inline constexpr const char* kOnnxOutput = "actions";
inline constexpr int kOnnxOpset = 13;

/// True when this build can write ONNX files (libonnx-dev was found).
[[nodiscard]] bool onnx_export_available() noexcept;

/// Writes `path` atomically (temporary file, then rename) after ONNX's checker accepted the model.
/// @throws std::runtime_error naming the inconsistency (layer shapes, normalizer size), the checker's
///         message, or the file that could not be written; std::runtime_error if !onnx_export_available().
void write_onnx_actor(const ActorWeights& actor, const std::string& path);

/// Reads back an actor written by write_onnx_actor (the evaluator's ONNX loader). Only this
/// exporter's graph is accepted — Sub, Div, Clip, then Gemm(transB = 1) and Elu(α = 1) alternating,
/// ending in a Gemm, over float initializers — so running it needs no general ONNX runtime.
/// @throws std::runtime_error naming the file and the node, initializer or shape that differs.
[[nodiscard]] ActorWeights read_onnx_actor(const std::string& path);

}  // namespace onnx_actor
