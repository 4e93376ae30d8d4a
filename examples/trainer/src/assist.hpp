// assist.hpp — HoST's assistive upward force on the torso as a training aid (AssistConfig): a
// vertical pull F_z = s · F · w(h) with the curriculum scale s and a height window w that is 1 below
// full_height and falls linearly to 0 at off_height, so a standing robot is never held up. The scale
// shrinks geometrically whenever the success rate of the last `window` fallen-template episodes
// passes `promote`, and is 0 for good once under min_scale; with `demote` > 0 a rate below it grows
// the scale back and min_scale is its floor. Never applied in evaluation. Torch-free.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>

#include "trainer/config.hpp"
#include "trainer/env.hpp"
#include "trainer/rl_core.hpp"

namespace trainer {

class AssistSchedule {
 public:
  AssistSchedule() = default;
  explicit AssistSchedule(const AssistConfig& cfg) : cfg_(cfg), scale_(cfg.force > 0 ? 1.0 : 0.0) {}

  [[nodiscard]] bool active() const noexcept { return scale_ > 0; }
  [[nodiscard]] double scale() const noexcept { return scale_; }

  /// The height window w(h) ∈ [0, 1] (1 below full_height, 0 at and above off_height, linear between;
  /// NaN → 0).
  [[nodiscard]] double window(double h) const noexcept {
    if (!(h < cfg_.off_height)) return 0.0;
    if (h <= cfg_.full_height) return 1.0;
    return (cfg_.off_height - h) / (cfg_.off_height - cfg_.full_height);
  }

  /// The world wrench on the assist body for pelvis height h [m].
  [[nodiscard]] Wrench wrench(double h) const noexcept {
    Wrench w;
    w.force_W[2] = scale_ * cfg_.force * window(h);
    return w;
  }

  /// Sets the curriculum scale to s ∈ (0, 1] and starts a new decision window (assist.rearm: a run
  /// whose pull was spent before its fallen starts rose gets it back on resume). No-op when force is 0.
  void rearm(double s) {
    if (!(s > 0 && s <= 1)) throw std::invalid_argument("assist rearm scale " + std::to_string(s) + " not in (0, 1]");
    scale_ = cfg_.force > 0 ? s : 0.0;
    n_ = ok_ = 0;
  }

  /// Outcome of one fallen-template episode: stood up and stayed up.
  void report(bool success) {
    if (!active()) return;
    ++n_;
    ok_ += success ? 1 : 0;
    if (n_ < cfg_.window) return;
    const double rate = static_cast<double>(ok_) / n_;
    if (rate >= cfg_.promote) {
      scale_ *= cfg_.decay;
      if (scale_ < cfg_.min_scale) scale_ = cfg_.demote > 0 ? cfg_.min_scale : 0;
    } else if (cfg_.demote > 0 && rate < cfg_.demote && cfg_.decay > 0) {
      scale_ = std::min(1.0, scale_ / cfg_.decay);
    }
    n_ = ok_ = 0;
  }

  void save(ByteWriter& w) const {
    w.pod(scale_);
    w.pod(n_);
    w.pod(ok_);
  }
  void load(ByteReader& r) {
    const double s = r.pod<double>();
    const int n = r.pod<int>(), ok = r.pod<int>();
    if (!(s >= 0 && s <= 1) || n < 0 || ok < 0 || ok > n) r.fail("assist schedule state out of range");
    scale_ = cfg_.force > 0 ? s : 0.0;
    n_ = n;
    ok_ = ok;
  }

 private:
  AssistConfig cfg_;
  double scale_ = 0;
  int n_ = 0, ok_ = 0;
};

}  // namespace trainer
