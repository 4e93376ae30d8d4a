// unirelo/metrics.hpp — evaluation metrics of Sec. IV: SR / TTS / TTF (Table II) and RTSR / ASM /
// CTE (Table III, Eq. (15)); a per-trial tracker fed once per control step, per-seed summaries and
// mean ± std over seeds. Depends on core.hpp (Eigen/Core) and the STL only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "unirelo/core.hpp"

namespace unirelo {

/// The "stable-upright condition" and the secondary-fall condition (the paper names both but gives
/// no thresholds; defaults and reasons are in docs/parameters.md).
///
/// Upright at a step: h ≥ h_min AND o ≥ o_min (h terrain-relative base height [m], o = n_Wᵀ z_B).
/// Stable upright: upright on consecutive steps whose total duration (steps × dt) reaches t_hold.
/// Fall (only checked after stable upright was established): h < h_fall OR o < o_fall.
/// A non-finite h or o is never upright, and after standing it counts as a fall.
template <typename Scalar>
struct UprightCondition {
  /// G1 pelvis stands at ≈ 0.75–0.79 m (0.793 m at q = 0); 0.60 m (≈ 80 %) still admits the
  /// deeper knee flexion used on 15° slopes but excludes kneeling / sitting (≲ 0.5 m).
  Scalar h_min = Scalar(0.60);
  /// cos(30°) ≈ 0.866 → 0.85: trunk within ~32° of the terrain normal.
  Scalar o_min = Scalar(0.85);
  /// Continuous hold [s] (25 control steps at 50 Hz).
  Scalar t_hold = Scalar(0.5);
  /// Fall when the pelvis drops below 0.40 m (kneeling/sitting or lower) ...
  Scalar h_fall = Scalar(0.40);
  /// ... or the trunk tilts more than 60° from the terrain normal (cos 60° = 0.5).
  Scalar o_fall = Scalar(0.5);

  /// The upright test of one step: h ≥ h_min ∧ o ≥ o_min. Both comparisons are false for NaN, so
  /// a non-finite h or o is never upright.
  [[nodiscard]] constexpr bool is_upright(Scalar h, Scalar o) const noexcept { return h >= h_min && o >= o_min; }
  /// The fall test of one step: h < h_fall ∨ o < o_fall, written as ¬(h ≥ h_fall ∧ o ≥ o_fall) so
  /// that a NaN h or o counts as a fall. The one definition of the fall rule: the trial metrics,
  /// the simulator's EnvSignals::fallen and the trainer's episode log all call it.
  [[nodiscard]] constexpr bool has_fallen(Scalar h, Scalar o) const noexcept {
    return !(h >= h_fall && o >= o_fall);
  }
};

/// Command-tracking evaluation (Eq. (15)) and the recovery-to-tracking success rule (RTSR).
/// With t_u the first stable-upright instant (TTS), the command interval is
/// 𝒯_c = { steps with time t : t_u + settle_delay < t ≤ t_u + settle_delay + eval_duration }.
template <typename Scalar>
struct TrackingParams {
  /// v_ref of Eq. (15) [m/s]: the ablation's commanded forward speed (Sec. IV-C).
  Scalar v_ref = Scalar(0.25);
  /// ω_ref of Eq. (15) [rad/s].
  Scalar w_ref = Scalar(1.0);
  /// Time after t_u before tracking is scored [s] (lets the policy accelerate to the command).
  Scalar settle_delay = Scalar(1.0);
  /// Length of 𝒯_c [s].
  Scalar eval_duration = Scalar(4.0);
  /// RTSR requires mean CTE over 𝒯_c ≤ cte_max (0.5 = e.g. a 0.125 m/s speed error at v_ref 0.25).
  Scalar cte_max = Scalar(0.5);
};

/// One control step's inputs to TrialTracker. Velocities are in the terrain heading frame H
/// (docs/conventions.md): v_x = x_Hᵀ v_WR, v_y = y_Hᵀ v_WR, w_z = n_Wᵀ w_WR; the command is
/// u = [v_x^cmd, v_y^cmd, ω_z^cmd]. `margin` is m^sup_{ξ,t} of Eq. (6) in metres (signed, + inside).
template <typename Scalar>
struct TrialSample {
  Scalar h = Scalar(0);
  Scalar o = Scalar(1);
  Scalar margin = Scalar(0);
  Scalar v_x = Scalar(0);
  Scalar v_y = Scalar(0);
  Scalar w_z = Scalar(0);
  Vec3<Scalar> command = Vec3<Scalar>::Zero();
};

/// Outcome of one trial (plain aggregate). Times are in seconds since policy activation; the k-th
/// step (k = 1, 2, ...) is at time k·dt. Fields whose `has_`/bool flag is false hold NaN.
template <typename Scalar>
struct TrialResult {
  int steps = 0;                 ///< steps fed so far.
  Scalar duration = Scalar(0);   ///< steps · dt.
  bool stood = false;            ///< stable-upright condition reached (SR counts these).
  /// TTS: time at which the condition was first *established*, i.e. the step completing the hold
  /// (the hold time is included: TTS ≥ t_hold).
  Scalar tts = std::numeric_limits<Scalar>::quiet_NaN();
  /// Time of the first step of that qualifying hold (TTS − t_hold + dt), for reference.
  Scalar upright_onset = std::numeric_limits<Scalar>::quiet_NaN();
  bool fell = false;             ///< secondary fall after standing.
  /// TTF = (time of the first fall step) − TTS.
  Scalar ttf = std::numeric_limits<Scalar>::quiet_NaN();
  int asm_samples = 0;           ///< finite margins in 𝒯_u.
  int asm_nonfinite = 0;         ///< non-finite margins in 𝒯_u (skipped).
  /// ASM of Eq. (15) [m]: mean m^sup over 𝒯_u = steps from TTS (inclusive) up to, excluding, the
  /// fall step (or the last step fed).
  Scalar asm_m = std::numeric_limits<Scalar>::quiet_NaN();
  int cte_samples = 0;           ///< finite samples in 𝒯_c (up to the fall step, excluded).
  int cte_nonfinite = 0;         ///< non-finite tracking samples in 𝒯_c (skipped; they fail RTSR).
  bool cte_complete = false;     ///< 𝒯_c fully elapsed without a fall.
  /// CTE of Eq. (15) (dimensionless): mean normalized error over the 𝒯_c samples seen.
  Scalar cte = std::numeric_limits<Scalar>::quiet_NaN();
  /// RTSR success: stood ∧ ¬fell ∧ cte_complete ∧ cte_nonfinite = 0 ∧ cte ≤ cte_max. "No secondary
  /// fall within the horizon" is evaluated at the time result() is called (call it at the horizon).
  bool rtsr_success = false;
};

/// Eq. (15) integrand: ‖[(v_x − v_x^cmd)/v_ref, (v_y − v_y^cmd)/v_ref, (ω_z − ω_z^cmd)/ω_ref]‖₂.
/// NaN in → NaN out.
template <typename Scalar>
[[nodiscard]] inline Scalar command_tracking_error(const TrialSample<Scalar>& s, Scalar v_ref, Scalar w_ref) noexcept {
  const Scalar ex = (s.v_x - s.command.x()) / v_ref;
  const Scalar ey = (s.v_y - s.command.y()) / v_ref;
  const Scalar ez = (s.w_z - s.command.z()) / w_ref;
  return std::sqrt(ex * ex + ey * ey + ez * ez);
}

/// Tracks one trial step by step. step() is allocation-free, noexcept and O(1); accumulators are
/// kept in double whatever Scalar is. Nothing is recorded after a secondary fall (the metric
/// window ends there; later steps only advance `steps`).
template <typename Scalar>
class TrialTracker {
 public:
  /// @throws std::invalid_argument if dt ≤ 0 or non-finite, t_hold / settle_delay < 0,
  ///         eval_duration ≤ 0, v_ref ≤ 0, w_ref ≤ 0, cte_max < 0, or any threshold is non-finite.
  explicit TrialTracker(Scalar dt, const UprightCondition<Scalar>& upright = {},
                        const TrackingParams<Scalar>& tracking = {})
      : dt_(dt), up_(upright), tr_(tracking) {
    UNIRELO_THROW_UNLESS(std::isfinite(dt) && dt > Scalar(0), "dt =", dt);
    UNIRELO_THROW_UNLESS(std::isfinite(up_.h_min) && std::isfinite(up_.o_min) && std::isfinite(up_.h_fall) &&
                             std::isfinite(up_.o_fall),
                         "h_min =", up_.h_min, "o_min =", up_.o_min, "h_fall =", up_.h_fall, "o_fall =", up_.o_fall);
    UNIRELO_THROW_UNLESS(std::isfinite(up_.t_hold) && up_.t_hold >= Scalar(0), "t_hold =", up_.t_hold);
    UNIRELO_THROW_UNLESS(std::isfinite(tr_.settle_delay) && tr_.settle_delay >= Scalar(0), "settle_delay =",
                         tr_.settle_delay);
    UNIRELO_THROW_UNLESS(std::isfinite(tr_.eval_duration) && tr_.eval_duration > Scalar(0), "eval_duration =",
                         tr_.eval_duration);
    UNIRELO_THROW_UNLESS(std::isfinite(tr_.v_ref) && tr_.v_ref > Scalar(0), "v_ref =", tr_.v_ref);
    UNIRELO_THROW_UNLESS(std::isfinite(tr_.w_ref) && tr_.w_ref > Scalar(0), "w_ref =", tr_.w_ref);
    UNIRELO_THROW_UNLESS(tr_.cte_max >= Scalar(0), "cte_max =", tr_.cte_max);
    hold_steps_ = duration_to_steps(up_.t_hold, dt_, /*at_least_one=*/true);
    settle_steps_ = duration_to_steps(tr_.settle_delay, dt_, false);
    eval_steps_ = duration_to_steps(tr_.eval_duration, dt_, true);
  }

  /// Forgets everything (same parameters): ready for a new trial.
  void reset() noexcept {
    step_ = 0;
    run_ = 0;
    stood_step_ = -1;
    fall_step_ = -1;
    asm_sum_ = 0.0;
    asm_n_ = 0;
    asm_bad_ = 0;
    cte_sum_ = 0.0;
    cte_n_ = 0;
    cte_bad_ = 0;
  }

  /// Feeds the sample of step k = steps() + 1 (time k·dt). O(1), no allocation, no throw.
  void step(const TrialSample<Scalar>& s) noexcept {
    ++step_;
    if (fall_step_ >= 0) return;  // window closed
    if (stood_step_ < 0) {
      run_ = up_.is_upright(s.h, s.o) ? run_ + 1 : 0;  // false for NaN
      if (run_ >= hold_steps_) {
        stood_step_ = step_;
        record_post_stand(s);
      }
      return;
    }
    if (up_.has_fallen(s.h, s.o)) {  // NaN → fall
      fall_step_ = step_;
      return;
    }
    record_post_stand(s);
  }

  [[nodiscard]] std::int64_t steps() const noexcept { return step_; }
  [[nodiscard]] bool stood() const noexcept { return stood_step_ >= 0; }
  [[nodiscard]] bool fell() const noexcept { return fall_step_ >= 0; }
  [[nodiscard]] Scalar dt() const noexcept { return dt_; }
  /// Steps needed for the hold (⌈t_hold/dt⌉, at least 1; a 1e-6 relative slack absorbs rounding
  /// of t_hold/dt, so 0.5 s at dt = 0.02 s is exactly 25 steps).
  [[nodiscard]] std::int64_t hold_steps() const noexcept { return hold_steps_; }
  [[nodiscard]] std::int64_t settle_steps() const noexcept { return settle_steps_; }
  [[nodiscard]] std::int64_t eval_steps() const noexcept { return eval_steps_; }

  /// The trial's metrics as of now (treating the current step as the end of the horizon).
  [[nodiscard]] TrialResult<Scalar> result() const noexcept {
    TrialResult<Scalar> r;
    const double dt = static_cast<double>(dt_);
    r.steps = static_cast<int>(step_);
    r.duration = static_cast<Scalar>(static_cast<double>(step_) * dt);
    if (stood_step_ < 0) return r;
    r.stood = true;
    r.tts = static_cast<Scalar>(static_cast<double>(stood_step_) * dt);
    r.upright_onset = static_cast<Scalar>(static_cast<double>(stood_step_ - hold_steps_ + 1) * dt);
    if (fall_step_ >= 0) {
      r.fell = true;
      r.ttf = static_cast<Scalar>(static_cast<double>(fall_step_ - stood_step_) * dt);
    }
    r.asm_samples = static_cast<int>(asm_n_);
    r.asm_nonfinite = static_cast<int>(asm_bad_);
    if (asm_n_ > 0) r.asm_m = static_cast<Scalar>(asm_sum_ / static_cast<double>(asm_n_));
    r.cte_samples = static_cast<int>(cte_n_);
    r.cte_nonfinite = static_cast<int>(cte_bad_);
    if (cte_n_ > 0) r.cte = static_cast<Scalar>(cte_sum_ / static_cast<double>(cte_n_));
    const std::int64_t last_recorded = fall_step_ >= 0 ? fall_step_ - 1 : step_;
    r.cte_complete = last_recorded >= stood_step_ + settle_steps_ + eval_steps_;
    r.rtsr_success = !r.fell && r.cte_complete && cte_bad_ == 0 && cte_n_ > 0 &&
                     r.cte <= tr_.cte_max;
    return r;
  }

 private:
  static std::int64_t duration_to_steps(Scalar duration, Scalar dt, bool at_least_one) {
    const double ratio = static_cast<double>(duration) / static_cast<double>(dt);
    UNIRELO_THROW_UNLESS(ratio < 1e15, "duration / dt too large:", ratio);
    auto n = static_cast<std::int64_t>(std::ceil(ratio * (1.0 - 1e-6)));
    if (at_least_one) n = std::max<std::int64_t>(n, 1);
    return n;
  }

  void record_post_stand(const TrialSample<Scalar>& s) noexcept {
    if (std::isfinite(s.margin)) {
      asm_sum_ += static_cast<double>(s.margin);
      ++asm_n_;
    } else {
      ++asm_bad_;
    }
    const std::int64_t k = step_ - stood_step_;  // 0 at TTS
    if (k > settle_steps_ && k <= settle_steps_ + eval_steps_) {
      const Scalar e = command_tracking_error(s, tr_.v_ref, tr_.w_ref);
      if (std::isfinite(e)) {
        cte_sum_ += static_cast<double>(e);
        ++cte_n_;
      } else {
        ++cte_bad_;
      }
    }
  }

  Scalar dt_;
  UprightCondition<Scalar> up_;
  TrackingParams<Scalar> tr_;
  std::int64_t hold_steps_ = 1;
  std::int64_t settle_steps_ = 0;
  std::int64_t eval_steps_ = 1;

  std::int64_t step_ = 0;
  std::int64_t run_ = 0;
  std::int64_t stood_step_ = -1;
  std::int64_t fall_step_ = -1;
  double asm_sum_ = 0.0;
  std::int64_t asm_n_ = 0;
  std::int64_t asm_bad_ = 0;
  double cte_sum_ = 0.0;
  std::int64_t cte_n_ = 0;
  std::int64_t cte_bad_ = 0;
};

// =================================================================================================
// Aggregation
// =================================================================================================

/// One seed's figures over its trials (one table cell group of Tables II/III). Means that have no
/// contributing trial are std::nullopt (rendered "N/A").
template <typename Scalar>
struct SeedSummary {
  int num_trials = 0;
  int num_stood = 0;      ///< SR numerator.
  int num_fell = 0;       ///< stood and then fell (TTF contributors).
  int num_rtsr = 0;       ///< RTSR numerator.
  Scalar sr_percent = Scalar(0);    ///< 100 · num_stood / num_trials.
  Scalar rtsr_percent = Scalar(0);  ///< 100 · num_rtsr / num_trials.
  std::optional<Scalar> tts;        ///< mean TTS over stood trials [s].
  std::optional<Scalar> ttf;        ///< mean TTF over stood-and-fell trials [s]; nullopt = "N/A".
  std::optional<Scalar> asm_cm;     ///< mean of per-trial ASM over trials with asm_samples > 0 [cm].
  std::optional<Scalar> cte;        ///< mean of per-trial CTE over trials with cte_samples > 0.
};

/// Summarizes one seed. Each trial weighs equally in every mean (a per-trial mean first, then the
/// mean over trials). Non-finite per-trial values are skipped like absent ones.
/// @throws std::invalid_argument if `results` is empty.
template <typename Scalar>
[[nodiscard]] SeedSummary<Scalar> summarize_seed(const std::vector<TrialResult<Scalar>>& results) {
  UNIRELO_THROW_UNLESS(!results.empty(), "no trial results");
  SeedSummary<Scalar> s;
  s.num_trials = static_cast<int>(results.size());
  double tts = 0, ttf = 0, asm_m = 0, cte = 0;
  int n_tts = 0, n_ttf = 0, n_asm = 0, n_cte = 0;
  for (const auto& r : results) {
    if (r.rtsr_success) ++s.num_rtsr;
    if (!r.stood) continue;
    ++s.num_stood;
    if (std::isfinite(r.tts)) { tts += static_cast<double>(r.tts); ++n_tts; }
    if (r.fell) {
      ++s.num_fell;
      if (std::isfinite(r.ttf)) { ttf += static_cast<double>(r.ttf); ++n_ttf; }
    }
    if (r.asm_samples > 0 && std::isfinite(r.asm_m)) { asm_m += static_cast<double>(r.asm_m); ++n_asm; }
    if (r.cte_samples > 0 && std::isfinite(r.cte)) { cte += static_cast<double>(r.cte); ++n_cte; }
  }
  const double n = static_cast<double>(s.num_trials);
  s.sr_percent = static_cast<Scalar>(100.0 * s.num_stood / n);
  s.rtsr_percent = static_cast<Scalar>(100.0 * s.num_rtsr / n);
  if (n_tts > 0) s.tts = static_cast<Scalar>(tts / n_tts);
  if (n_ttf > 0) s.ttf = static_cast<Scalar>(ttf / n_ttf);
  if (n_asm > 0) s.asm_cm = static_cast<Scalar>(100.0 * asm_m / n_asm);
  if (n_cte > 0) s.cte = static_cast<Scalar>(cte / n_cte);
  return s;
}

/// Mean and sample standard deviation over seeds. `n` counts the values used; `mean` is nullopt
/// when n = 0 ("N/A"). std uses n − 1 (Bessel); with n = 1 it is defined as 0.
template <typename Scalar>
struct MeanStd {
  std::optional<Scalar> mean;
  Scalar std = Scalar(0);
  int n = 0;
};

/// Mean ± sample std of the present, finite values (nullopt and NaN/inf entries are skipped, e.g.
/// a seed in which no trial fell contributes nothing to TTF).
template <typename Scalar>
[[nodiscard]] MeanStd<Scalar> mean_std(const std::vector<std::optional<Scalar>>& values) {
  MeanStd<Scalar> out;
  double sum = 0;
  for (const auto& v : values) {
    if (v && std::isfinite(*v)) { sum += static_cast<double>(*v); ++out.n; }
  }
  if (out.n == 0) return out;
  const double mean = sum / out.n;
  double ss = 0;
  for (const auto& v : values) {
    if (v && std::isfinite(*v)) {
      const double d = static_cast<double>(*v) - mean;
      ss += d * d;
    }
  }
  out.mean = static_cast<Scalar>(mean);
  out.std = out.n > 1 ? static_cast<Scalar>(std::sqrt(ss / (out.n - 1))) : Scalar(0);
  return out;
}

template <typename Scalar>
[[nodiscard]] MeanStd<Scalar> mean_std(const std::vector<Scalar>& values) {
  std::vector<std::optional<Scalar>> v(values.begin(), values.end());
  return mean_std(v);
}

/// "mean ± std" with `precision` decimals (e.g. "93.28 ± 0.31"), or "N/A" when there is no value.
/// `separator` defaults to " ± " (UTF-8); pass " +- " for ASCII output.
template <typename Scalar>
[[nodiscard]] std::string format_mean_std(const MeanStd<Scalar>& m, int precision = 2,
                                          const char* separator = " \xC2\xB1 ") {
  if (!m.mean) return "N/A";
  precision = std::clamp(precision, 0, 12);
  char a[64], b[64];
  std::snprintf(a, sizeof a, "%.*f", precision, static_cast<double>(*m.mean));
  std::snprintf(b, sizeof b, "%.*f", precision, static_cast<double>(m.std));
  return std::string(a) + separator + b;
}

/// Over-seed table row: mean ± std of every SeedSummary field.
template <typename Scalar>
struct SummaryStats {
  int num_seeds = 0;
  MeanStd<Scalar> sr_percent, tts, ttf, rtsr_percent, asm_cm, cte;
};

/// @throws std::invalid_argument if `seeds` is empty.
template <typename Scalar>
[[nodiscard]] SummaryStats<Scalar> aggregate_seeds(const std::vector<SeedSummary<Scalar>>& seeds) {
  UNIRELO_THROW_UNLESS(!seeds.empty(), "no seed summaries");
  auto collect = [&seeds](auto field) {
    std::vector<std::optional<Scalar>> v;
    v.reserve(seeds.size());
    for (const auto& s : seeds) v.push_back(field(s));
    return mean_std(v);
  };
  SummaryStats<Scalar> out;
  out.num_seeds = static_cast<int>(seeds.size());
  out.sr_percent = collect([](const SeedSummary<Scalar>& s) { return std::optional<Scalar>(s.sr_percent); });
  out.rtsr_percent = collect([](const SeedSummary<Scalar>& s) { return std::optional<Scalar>(s.rtsr_percent); });
  out.tts = collect([](const SeedSummary<Scalar>& s) { return s.tts; });
  out.ttf = collect([](const SeedSummary<Scalar>& s) { return s.ttf; });
  out.asm_cm = collect([](const SeedSummary<Scalar>& s) { return s.asm_cm; });
  out.cte = collect([](const SeedSummary<Scalar>& s) { return s.cte; });
  return out;
}

}  // namespace unirelo
