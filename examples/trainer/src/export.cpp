// export.cpp — the deployable actor as TorchScript built in C++ (no Python): parameters and the
// observation normalization registered on a torch::jit::Module, forward() defined from source, plus
// a JSON sidecar with the policy interface facts; and the same actor as ONNX (onnx_actor/onnx_actor.hpp).
#include <torch/script.h>
#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "trainer/checkpoint.hpp"
#include "trainer/config.hpp"
#include "trainer/rl_core.hpp"
#include "trainer/trainer.hpp"
#include "onnx_actor/onnx_actor.hpp"

namespace trainer {

using namespace onnx_actor;  // the ONNX file format (examples/common)

namespace {

/// The actor in the layout of the older checkpoints' 'policy' section (obs_dim, action_dim, layers,
/// normalizer mean and denominator, clip), read from the networks ('actor_critic') and the
/// observation normalizer ('obs_norm'): a checkpoint no longer stores the actor twice.
std::string policy_from_networks(const Sections& s, const std::string& path) {
  ByteReader dims(section(s, "dims", path), "checkpoint " + path + " section 'dims'");
  (void)dims.pod<int>();
  const int O = dims.pod<int>(), A = dims.pod<int>();
  if (O <= 0 || A <= 0) dims.fail("bad policy shape");
  ByteWriter w;
  w.pod(O);
  w.pod(A);
  std::vector<std::pair<torch::Tensor, torch::Tensor>> layers;
  try {
    torch::serialize::InputArchive ar, actor;
    std::istringstream is(section(s, "actor_critic", path));
    ar.load_from(is);
    ar.read("actor", actor);
    for (int l = 0; l < 64; ++l) {
      torch::serialize::InputArchive layer;
      if (!actor.try_read("l" + std::to_string(l), layer)) break;
      torch::Tensor W, b;
      layer.read("weight", W);
      layer.read("bias", b);
      layers.emplace_back(W.to(torch::kFloat32).contiguous(), b.to(torch::kFloat32).contiguous());
    }
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + path + " section 'actor_critic': the actor does not read: " +
                             e.what_without_backtrace());
  }
  if (layers.empty()) throw std::runtime_error("checkpoint " + path + " section 'actor_critic': no actor layers");
  w.pod(static_cast<int>(layers.size()));
  for (const auto& [W, b] : layers) {
    if (W.dim() != 2 || b.dim() != 1 || b.size(0) != W.size(0))
      throw std::runtime_error("checkpoint " + path + " section 'actor_critic': malformed actor layer");
    w.pod(static_cast<int>(W.size(0)));
    w.pod(static_cast<int>(W.size(1)));
    w.vec(std::vector<float>(W.data_ptr<float>(), W.data_ptr<float>() + W.numel()));
    w.vec(std::vector<float>(b.data_ptr<float>(), b.data_ptr<float>() + b.numel()));
  }
  RunningNorm norm(O);
  ByteReader rn(section(s, "obs_norm", path), "checkpoint " + path + " section 'obs_norm'");
  norm.load(rn, O);
  std::vector<float> mean(static_cast<std::size_t>(O)), denom(static_cast<std::size_t>(O));
  for (int i = 0; i < O; ++i) {
    mean[static_cast<std::size_t>(i)] = static_cast<float>(norm.mean(i));
    denom[static_cast<std::size_t>(i)] = static_cast<float>(norm.stddev(i) + RunningNorm::kEps);
  }
  w.vec(mean);
  w.vec(denom);
  w.pod(RunningNorm::kClip);
  return w.take();
}

/// Refuses NaN / inf in what is about to be exported (the export would otherwise exit 0 and every
/// evaluated trial blow up).
void refuse_nonfinite(const std::vector<float>& v, const std::string& what, const std::string& path,
                      const char* sec) {
  std::size_t bad = 0;
  for (const float x : v) bad += std::isfinite(x) ? 0 : 1;
  if (bad > 0)
    throw std::runtime_error("checkpoint " + path + " section '" + sec + "': " + what + " holds " + std::to_string(bad) +
                             " non-finite value(s) (NaN or inf) of " + std::to_string(v.size()) + "; nothing exported");
}

}  // namespace

void export_policy(const std::string& checkpoint_path, const std::string& out_dir) {
  const Sections s = read_checkpoint_file(checkpoint_path);
  const bool old_layout = s.count("policy") > 0;
  const char* sec = old_layout ? "policy" : "actor_critic";
  const std::string policy = old_layout ? s.at("policy") : policy_from_networks(s, checkpoint_path);
  ByteReader r(policy, "checkpoint " + checkpoint_path + " section '" + sec + "'");
  const int O = r.pod<int>();
  const int A = r.pod<int>();
  const int L = r.pod<int>();
  if (O <= 0 || A <= 0 || L <= 0 || L > 64) r.fail("bad policy shape");
  ActorWeights actor;
  actor.obs_dim = O;
  actor.action_dim = A;
  torch::jit::Module m("unirelo_actor");
  std::string body = "def forward(self, obs: Tensor) -> Tensor:\n";
  body += "    x = torch.clamp((obs - self.obs_mean) / self.obs_denom, -self.obs_clip, self.obs_clip)\n";
  int prev = O;
  for (int l = 0; l < L; ++l) {
    ActorWeights::Layer layer;
    layer.out = r.pod<int>();
    layer.in = r.pod<int>();
    layer.W = r.vec<float>();
    layer.b = r.vec<float>();
    const int out = layer.out, in = layer.in;
    if (in != prev || layer.W.size() != static_cast<std::size_t>(out) * in || layer.b.size() != static_cast<std::size_t>(out))
      r.fail("layer " + std::to_string(l) + " shape");
    refuse_nonfinite(layer.W, "actor layer " + std::to_string(l) + " weight", checkpoint_path, sec);
    refuse_nonfinite(layer.b, "actor layer " + std::to_string(l) + " bias", checkpoint_path, sec);
    prev = out;
    m.register_parameter("w" + std::to_string(l), torch::from_blob(layer.W.data(), {out, in}).clone(), false);
    m.register_parameter("b" + std::to_string(l), torch::from_blob(layer.b.data(), {out}).clone(), false);
    body += "    x = torch.matmul(x, self.w" + std::to_string(l) + ".t()) + self.b" + std::to_string(l) + "\n";
    if (l + 1 < L) body += "    x = torch.where(x > 0.0, x, torch.exp(x) - 1.0)\n";  // ELU(α = 1)
    actor.layers.push_back(std::move(layer));
  }
  if (prev != A) r.fail("output size " + std::to_string(prev) + " != action dim " + std::to_string(A));
  actor.obs_mean = r.vec<float>();
  actor.obs_denom = r.vec<float>();
  actor.obs_clip = r.pod<double>();
  auto& mean = actor.obs_mean;
  auto& denom = actor.obs_denom;
  const double clip = actor.obs_clip;
  refuse_nonfinite(mean, "the observation mean", checkpoint_path, old_layout ? sec : "obs_norm");
  refuse_nonfinite(denom, "the observation scale", checkpoint_path, old_layout ? sec : "obs_norm");
  if (mean.size() != static_cast<std::size_t>(O) || denom.size() != mean.size()) r.fail("normalizer size");
  m.register_buffer("obs_mean", torch::from_blob(mean.data(), {O}).clone());
  m.register_buffer("obs_denom", torch::from_blob(denom.data(), {O}).clone());
  m.register_attribute("obs_clip", c10::FloatType::get(), clip);
  body += "    return x\n";
  m.define(body);

  std::filesystem::create_directories(out_dir);
  const std::string pt = out_dir + "/policy.pt";
  const std::string tmp = pt + ".tmp";
  m.save(tmp);
  std::filesystem::rename(tmp, pt);
  // The same actor as ONNX (opset 13) for runtimes without libtorch, when the build has ONNX.
  const bool onnx = onnx_export_available();
  if (onnx) write_onnx_actor(actor, out_dir + "/policy.onnx");

  nlohmann::json meta = nlohmann::json::parse(section(s, "metadata", checkpoint_path), nullptr, false);
  if (meta.is_discarded() || !meta.is_object()) meta = nlohmann::json::object();
  meta["obs_dim"] = O;
  meta["action_dim"] = A;
  meta["policy_file"] = "policy.pt";
  {  // integrity: `unirelo eval` refuses a .pt whose bytes no longer match (a bit flip, a copy cut short)
    const std::string pt_bytes = read_whole_file(pt, "exported policy", std::uint64_t(1) << 32);
    char hex[19];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(pt_bytes.data(), pt_bytes.size())));
    meta["policy_fnv1a64"] = hex;
    meta["policy_bytes"] = pt_bytes.size();
  }
  meta["normalization"] = "folded in: x = clamp((obs - mean) / denom, -clip, clip)";
  meta["normalization_clip"] = clip;
  meta["checkpoint"] = checkpoint_path;
  {
    const TrainConfig cfg = parse_config(section(s, "config", checkpoint_path), "checkpoint config");
    meta["variant"] = variant_name(cfg.variant);
    meta["actor_hidden"] = cfg.policy.actor_hidden;
    meta["activation"] = "elu";
  }
  if (onnx) {
    meta["onnx_file"] = "policy.onnx";
    meta["onnx_opset"] = kOnnxOpset;
    meta["onnx_input"] = {{"name", kOnnxInput}, {"shape", {"batch", O}}, {"dtype", "float32"}};
    meta["onnx_output"] = {{"name", kOnnxOutput}, {"shape", {"batch", A}}, {"dtype", "float32"}};
    const std::string ox = read_whole_file(out_dir + "/policy.onnx", "exported ONNX policy", std::uint64_t(1) << 32);
    char hex[19];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(ox.data(), ox.size())));
    meta["onnx_fnv1a64"] = hex;  // `unirelo eval` checks it as it checks policy_fnv1a64
    meta["onnx_bytes"] = ox.size();
  }
  const std::string js = out_dir + "/policy.json";
  std::ofstream f(js + ".tmp");
  f << meta.dump(2) << "\n";
  f.close();
  if (!f) throw std::runtime_error(js + ": write failed");
  std::filesystem::rename(js + ".tmp", js);
}

std::vector<float> run_exported_policy(const std::string& pt_path, const std::vector<float>& obs) {
  torch::jit::Module m;
  try {
    m = torch::jit::load(pt_path);
  } catch (const c10::Error& e) {
    throw std::runtime_error(pt_path + ": cannot load TorchScript module: " + e.what_without_backtrace());
  }
  std::vector<float> in = obs;
  auto t = torch::from_blob(in.data(), {1, static_cast<std::int64_t>(in.size())}).clone();
  auto out = m.forward({t}).toTensor().contiguous();
  return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
}

}  // namespace trainer
