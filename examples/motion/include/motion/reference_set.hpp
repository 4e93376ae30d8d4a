// motion/reference_set.hpp — the reference-motion manifest (clip tags, which tags feed which AMP
// branch), the per-frame AMP observations of every clip segment, and the seeded window samplers
// that give each discriminator its reference windows z_{t−H+1:t} (Sec. III-B, H ∈ {1, 5, 10}).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <random>
#include <string>
#include <vector>

#include "motion/amp_obs.hpp"
#include "motion/clip.hpp"

namespace motion {

/// What a clip segment shows.
enum class ClipTag { kRecovery = 0, kTransition = 1, kLocomotion = 2 };
inline constexpr int kNumClipTags = 3;
[[nodiscard]] const char* clip_tag_name(ClipTag t);
/// @throws std::invalid_argument for an unknown name ("recovery", "transition", "locomotion").
[[nodiscard]] ClipTag parse_clip_tag(const std::string& name);

/// The three discriminator branches of the paper, in the order of the gate vector g_t (Eq. (1)).
enum class AmpBranch { kFrame = 0, kSeq = 1, kGait = 2 };
inline constexpr int kNumAmpBranches = 3;
[[nodiscard]] const char* amp_branch_name(AmpBranch b);
/// @throws std::invalid_argument for an unknown name ("frame", "seq", "gait").
[[nodiscard]] AmpBranch parse_amp_branch(const std::string& name);

/// One `clip` line of the manifest: a CSV file (or a frame range of it) with a tag.
struct ManifestClip {
  std::string file;      ///< path as written (relative paths are relative to the manifest's directory).
  ClipTag tag = ClipTag::kLocomotion;
  double fps = 30.0;     ///< source frame rate of the CSV.
  int first = 0;         ///< first source frame (0-based, inclusive).
  int last = -1;         ///< last source frame (inclusive); −1 = to the end.
};

/// The manifest: clips, the tags each branch draws from, and the branch horizons.
struct Manifest {
  std::string dir;                                      ///< directory the relative paths resolve against.
  std::vector<ManifestClip> clips;
  std::array<std::vector<ClipTag>, kNumAmpBranches> branch_tags{
      {{ClipTag::kRecovery, ClipTag::kTransition},
       {ClipTag::kTransition, ClipTag::kRecovery},
       {ClipTag::kLocomotion, ClipTag::kTransition}}};
  std::array<int, kNumAmpBranches> horizon{{1, 5, 10}};
  double target_fps = 50.0;                             ///< control rate the clips are resampled to.
};

/// Parses the text manifest (format in docs/motions.md):
///   clip <file> <tag> <fps> [<first> <last>]
///   branch <frame|seq|gait> <horizon> <tag> [<tag> ...]
///   rate <hz>
/// '#' starts a comment. `branch` lines replace the defaults of that branch. Clip fps and the rate
/// must lie in [kMinClipFps, kMaxClipFps], a horizon in [1, kMaxManifestHorizon].
/// @throws std::runtime_error "<manifest>:<line>: ..." (naming the offending token) on any malformed
///   or out-of-range line, or if the file is unreadable or not a regular file.
[[nodiscard]] Manifest load_manifest(const std::string& path);
/// The parser behind load_manifest, on a stream; `path` names it in errors and gives the clip
/// directory. @throws std::runtime_error as load_manifest.
[[nodiscard]] Manifest read_manifest(std::istream& in, const std::string& path);

/// Longest AMP window a manifest may ask for [frames].
inline constexpr int kMaxManifestHorizon = 100;

/// One usable stretch of a clip at the target rate, with z precomputed for every frame.
struct ReferenceSegment {
  std::string name;          ///< "<clip name>[first:last]".
  ClipTag tag = ClipTag::kLocomotion;
  Eigen::MatrixXf z;         ///< kAmpObsDim × T (column = frame, time ascending).
  [[nodiscard]] int num_frames() const { return static_cast<int>(z.cols()); }
};

/// All reference segments of a manifest. Reference clips stand on flat ground: terrain height 0,
/// n_W = e_z.
class ReferenceMotionSet {
 public:
  /// Loads every clip (each file once), resamples it to manifest.target_fps, differentiates it and
  /// computes z for every frame of every segment. @throws std::runtime_error from the loaders, or if a
  /// frame range is empty/out of bounds.
  ReferenceMotionSet(const Manifest& manifest, const AmpObservation& obs);

  [[nodiscard]] const Manifest& manifest() const { return manifest_; }
  [[nodiscard]] const std::vector<ReferenceSegment>& segments() const { return segments_; }
  /// Indices of the segments whose tag feeds `branch` (per manifest.branch_tags).
  [[nodiscard]] std::vector<int> segments_for(AmpBranch branch) const;

 private:
  Manifest manifest_;
  std::vector<ReferenceSegment> segments_;
};

/// z of every frame of a clip (ground height 0, normal e_z), kAmpObsDim × T.
[[nodiscard]] Eigen::MatrixXf clip_observations(const MotionClip& clip, const AmpObservation& obs);

/// Samples windows of H consecutive frames from a fixed set of segments, uniformly over all
/// windows (a segment of T ≥ H frames holds T − H + 1 of them; shorter segments hold none). A window
/// never straddles two segments. Seeded, owns its RNG (not thread-safe; one sampler per thread).
/// Keeps a pointer to `set`, which must outlive the sampler.
class WindowSampler {
 public:
  /// @throws std::invalid_argument if H < 1 or the segments hold no window of length H.
  WindowSampler(const ReferenceMotionSet& set, std::vector<int> segment_ids, int horizon, std::uint64_t seed);
  /// Convenience: the segments and horizon of `branch` per the manifest.
  WindowSampler(const ReferenceMotionSet& set, AmpBranch branch, std::uint64_t seed);

  [[nodiscard]] int horizon() const { return horizon_; }
  /// Floats per sample: kAmpObsDim · H.
  [[nodiscard]] int sample_dim() const { return kAmpObsDim * horizon_; }
  [[nodiscard]] std::int64_t num_windows() const { return cumulative_.empty() ? 0 : cumulative_.back(); }

  /// Writes n samples into out[0 .. n·sample_dim()): sample s, frame h (0 = oldest), slice d at
  /// out[s·D·H + h·D + d]. If `where` is non-null it receives (segment id, first frame) per sample.
  void sample(int n, float* out, std::vector<std::pair<int, int>>* where = nullptr);

 private:
  const ReferenceMotionSet* set_;
  std::vector<int> ids_;
  std::vector<std::int64_t> cumulative_;  ///< running window counts per id.
  int horizon_;
  std::mt19937_64 rng_;
};

}  // namespace motion
