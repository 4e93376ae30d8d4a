// episode_log.hpp — what the training log reports about finished episodes: returns, lengths and
// success over the last 100 episodes, success per start label (standing, each posture, clip), and
// the seconds standing starts stayed up before their first fall. Plus the one fall rule the trainer
// uses (the library's UprightCondition). Torch-free.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "trainer/rl_core.hpp"
#include "unirelo/metrics.hpp"

namespace trainer {

/// The fall rule of the library's trial metrics (UprightCondition h_fall / o_fall, the defaults the
/// TrialTracker and the evaluator use). NaN counts as a fall, as in TrialTracker.
[[nodiscard]] inline bool fallen(double h, double o) {
  return unirelo::UprightCondition<double>{}.has_fallen(h, o);
}

class EpisodeLog {
 public:
  static constexpr std::size_t kRecent = 100;

  /// `success`: the stable-upright condition was reached; `kept_up`: and not lost again before the
  /// episode ended (what the per-label rates report).
  void push(const std::string& label, double ret, int len, bool success, bool kept_up) {
    capped(returns_, ret);
    capped(lengths_, len);
    capped(success_, success ? 1 : 0);
    capped(by_label_[label], kept_up ? 1 : 0);
  }
  /// Seconds a standing start stayed up: steps before the first fallen(h, o) of its (h, o) trace.
  void push_upright(const std::vector<double>& ho, double dt) { push_upright_seconds(upright_seconds(ho, dt)); }
  /// The same with the seconds already measured (outcomes merged from other ranks).
  void push_upright_seconds(double s) { capped(upright_, s); }
  [[nodiscard]] static double upright_seconds(const std::vector<double>& ho, double dt) {
    std::size_t k = 0;
    while (k + 1 < ho.size() && !fallen(ho[k], ho[k + 1])) k += 2;
    return static_cast<double>(k / 2) * dt;
  }

  [[nodiscard]] double mean_return() const { return mean(returns_); }
  [[nodiscard]] double mean_length() const { return mean(lengths_); }
  [[nodiscard]] double mean_upright() const { return mean(upright_); }
  /// Share of the last 100 episodes started as `label` that stood up and stayed up (NaN if none).
  [[nodiscard]] double success(const std::string& label) const {
    const auto it = by_label_.find(label);
    return it == by_label_.end() ? std::nan("") : mean(it->second);
  }

  void save(ByteWriter& w) const {
    w.vec(returns_);
    w.vec(lengths_);
    w.vec(success_);
    w.vec(upright_);
    w.pod(static_cast<int>(by_label_.size()));
    for (const auto& [k, v] : by_label_) {
      w.str(k);
      w.vec(v);
    }
  }
  /// Reads what save() wrote: at most kRecent finite entries per list, at most 64 labels.
  void load(ByteReader& r) {
    returns_ = recent(r, "returns");
    lengths_ = recent(r, "lengths");
    success_ = recent(r, "success");
    upright_ = recent(r, "upright");
    const int n = r.pod<int>();
    if (n < 0 || n > 64) r.fail("episode log: " + std::to_string(n) + " start labels");
    by_label_.clear();
    for (int i = 0; i < n; ++i) {
      const std::string k = r.str();
      by_label_[k] = recent(r, "label");
    }
  }

 private:
  static std::vector<double> recent(ByteReader& r, const char* what) {
    auto v = r.vec<double>(kRecent);
    for (double x : v)
      if (!std::isfinite(x)) r.fail(std::string("episode log ") + what + " holds a non-finite value");
    return v;
  }
  static void capped(std::vector<double>& v, double x) {
    v.push_back(x);
    if (v.size() > kRecent) v.erase(v.begin());
  }
  static double mean(const std::vector<double>& v) {
    if (v.empty()) return std::nan("");
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  }
  std::vector<double> returns_, lengths_, success_, upright_;
  std::map<std::string, std::vector<double>> by_label_;
};

}  // namespace trainer
