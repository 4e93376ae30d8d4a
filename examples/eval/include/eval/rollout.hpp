// eval/rollout.hpp — the rollout file: one recorded trial (per control step the base pose, the 29
// joint angles, the terrain contact bits of every body, α, the three gate weights, the support
// margin, the recovery energy and every reward term of the library pipeline) with a JSON header
// naming the model, terrain, policy and protocol. Written by `unirelo eval --record` and
// `unirelo rollout`, read by the browser viewer (examples/viewer) and by read_rollout below.
//
// Layout (all integers and floats little-endian; docs/viewer.md has the full description):
//   bytes  0..15  "unirelo-rollout\n"                magic
//   bytes 16..19  uint32 version (kRolloutVersion)
//   bytes 20..23  uint32 H, length of the JSON header (a multiple of 4, space padded)
//   bytes 24..    H bytes of UTF-8 JSON (the header; "body" describes what follows)
//   then          float32 [channels × frames], channel-major (channel c's frames are contiguous)
//                 uint32  [frames] contact bits (bit b = body b of header.model.bodies)
//                 float32 [heightfield.nx × heightfield.ny] terrain heights, row-major (y rows),
//                 only when header.terrain.heightfield is present
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace unirelo::eval {

inline constexpr char kRolloutMagic[] = "unirelo-rollout\n";  ///< 16 bytes, without the NUL.
inline constexpr int kRolloutMagicSize = 16;
inline constexpr std::uint32_t kRolloutVersion = 1;

/// One recorded trial in memory.
struct Rollout {
  /// The JSON header (model, terrain, policy, protocol, trial, outcome). write_rollout sets its
  /// "format", "version" and "body" members from the fields below; read_rollout returns it as read.
  nlohmann::json header = nlohmann::json::object();
  std::vector<std::string> channels;   ///< float32 channel names ("t", "base.px", "q.<joint>", "r.alpha", ...).
  int frames = 0;                      ///< frames per channel (control steps recorded + the reset frame).
  std::vector<float> data;             ///< channel-major: data[c · frames + k].
  std::vector<std::uint32_t> contacts; ///< [frames] terrain contact bits per body.
  int hf_nx = 0, hf_ny = 0;            ///< heightfield vertices (0 × 0: none).
  std::vector<float> heightfield;      ///< [hf_ny · hf_nx] heights [m], row-major (y rows, x columns).

  /// Index of a channel. @throws std::out_of_range naming the channel if absent.
  [[nodiscard]] int channel(const std::string& name) const;
  /// data of channel c at frame k (no range check beyond the vector's).
  [[nodiscard]] float at(int c, int k) const { return data[static_cast<std::size_t>(c) * frames + k]; }
  /// Appends one frame: `values` has one value per channel (in channel order).
  /// @throws std::invalid_argument if values.size() != channels.size().
  void push_frame(const std::vector<float>& values, std::uint32_t contact_bits);
  /// Switches data from frame-major (as push_frame builds it) to the file's channel-major order.
  /// Called by write_rollout; idempotent.
  void finish();

  bool channel_major = true;           ///< false while frames are being appended.
};

/// Writes `r` to `path` (parent directory must exist).
/// @throws std::runtime_error if the file cannot be written or r is inconsistent (sizes).
void write_rollout(const std::string& path, Rollout r);

/// Serialises `r` to the file bytes (what write_rollout writes).
[[nodiscard]] std::string rollout_bytes(Rollout r);

/// Reads a rollout file. @throws std::runtime_error with "<path>: <reason>" for a missing file, a
/// foreign file (bad magic), an unsupported version, a bad JSON header, or a truncated / oversized body.
[[nodiscard]] Rollout read_rollout(const std::string& path);

/// Parses the bytes of a rollout file; `name` prefixes error messages. Same errors as read_rollout.
[[nodiscard]] Rollout parse_rollout(const std::string& bytes, const std::string& name);

}  // namespace unirelo::eval
