// start_policy.hpp — where each training episode starts: the TPP sampler over (template, terrain)
// cells (Eq. 12–13), standing starts (EnvConfig::standing_fraction), reference-state starts from
// the get-up clips with their phase curriculum (StartConfig), and the command draw. Every draw comes
// from the runner's generator in a fixed order, and an aid that is off draws nothing, so the
// paper's configuration is unchanged by the aids' existence. Torch-free.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trainer/config.hpp"
#include "trainer/env.hpp"
#include "trainer/rl_core.hpp"
#include "unirelo/sampler.hpp"

namespace trainer {

/// kClipBelow: a clip start drawn below the curriculum floor (StartConfig::below_floor).
enum class StartKind : std::uint8_t { kTemplate = 0, kStanding = 1, kClip = 2, kClipBelow = 3 };

/// One drawn episode start.
struct EpisodeStart {
  ResetRequest request;
  StartKind kind = StartKind::kTemplate;
  unirelo::TppCell cell{};  ///< the TPP cell (template starts only update the sampler)
};

class StartPolicy {
 public:
  StartPolicy(const TrainConfig& cfg, const TrainEnv& env);

  /// A training start: TPP cell, then (if enabled) the standing and clip draws, then the command.
  EpisodeStart draw(Rng& rng, std::uint64_t seed_word);
  /// An evaluation start: template and terrain uniform, the same standing share as training, no
  /// clip starts (they are a training aid), the command as in training.
  EpisodeStart draw_evaluation(Rng& rng) const;
  /// The episode's outcome: template starts update TPP with `stood` (the paper's success: the
  /// stable-upright condition was reached), or with `kept_up` under tpp.success = kept_up (a rise
  /// that falls again is no success); clip starts feed the phase curriculum with `kept_up`
  /// (stood and did not fall again before the episode ended — a start next to standing reaches
  /// the hold at once, so reaching it alone would promote a policy that then falls).
  /// `length` (env steps) feeds the running mean lengths of standing and other episodes that
  /// env.standing_share = samples turns into the standing draw's probability.
  void report(const EpisodeStart& start, bool stood, bool kept_up, double episode_return, int length);

  /// The probability that a reset starts standing: env.standing_fraction under
  /// env.standing_share = episodes; under samples, p = s L_o / (s L_o + (1 − s) L_s), which makes
  /// the standing starts' expected share of the env steps p L_s / (p L_s + (1 − p) L_o) equal s
  /// (s itself until both kinds have finished an episode, and for s = 0 or 1).
  [[nodiscard]] double standing_probability() const noexcept;
  /// The standing starts' expected share of the env steps at that probability,
  /// p L_s / (p L_s + (1 − p) L_o); NaN until both kinds have finished an episode.
  [[nodiscard]] double standing_sample_share() const noexcept;
  /// Running mean lengths [env steps] of finished standing and other episodes (0 before the first);
  /// an exponential mean over ~100 episodes (kLengthRate).
  [[nodiscard]] double mean_length_standing() const noexcept { return len_standing_; }
  [[nodiscard]] double mean_length_other() const noexcept { return len_other_; }
  static constexpr double kLengthRate = 0.01;

  /// Whether an episode of this start kind gets the walking terms and a drawn command
  /// (env.walking_starts: every kind under "all", standing starts only under "standing").
  [[nodiscard]] bool walks(StartKind kind) const noexcept { return !standing_walk_only_ || kind == StartKind::kStanding; }

  /// Report label of a start: "standing", the template's posture ("prone", ...), "clip", or
  /// "clip_low" (below the floor; a label only when start.below_floor > 0).
  [[nodiscard]] std::string label(const EpisodeStart& s) const;
  [[nodiscard]] const std::vector<std::string>& labels() const noexcept { return labels_; }

  [[nodiscard]] const unirelo::TppSampler<double>& sampler() const noexcept { return *sampler_; }
  /// The curriculum's current lowest clip phase (1 = last frame).
  [[nodiscard]] double phase_min() const noexcept { return phase_min_; }

  [[nodiscard]] std::string save() const;
  /// @throws std::runtime_error (`what` names the checkpoint) on a malformed or mismatched state.
  /// With `new_terrains` (the run's terrain set differs from the checkpoint's) the saved sampler is
  /// checked but not taken: this policy's fresh sampler stays; the phase curriculum is restored.
  void load(const std::string& bytes, const std::string& what, bool new_terrains = false);

 private:
  [[nodiscard]] std::array<double, 3> draw_command(Rng& rng) const;
  TrainConfig cfg_;
  bool standing_walk_only_ = false;  // env.walking_starts == "standing" (read per env step: kept as a flag)
  std::vector<unirelo::Terrain> terrains_;
  std::vector<std::string> postures_, labels_;
  int num_templates_ = 0, num_clips_ = 0;
  std::unique_ptr<unirelo::TppSampler<double>> sampler_;
  double phase_min_ = 1.0;
  int window_n_ = 0, window_success_ = 0;
  double len_standing_ = 0, len_other_ = 0;
};

/// Parses a terrain name of the config ("flat", "gravel", "slope10", "slope15").
[[nodiscard]] unirelo::Terrain terrain_of(const std::string& name);

}  // namespace trainer
