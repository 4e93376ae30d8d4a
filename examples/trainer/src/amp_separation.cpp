// amp_separation.cpp — single-feature AUCs of reference vs gate-weighted policy AMP frames.
#include "trainer/amp_separation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace trainer {

double weighted_auc(const float* ref, int n_ref, int stride_ref, const float* pol, const float* w_pol, int n_pol,
                    int stride_pol) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double w_sum = 0;
  for (int k = 0; k < n_pol; ++k) w_sum += w_pol[k];
  if (n_ref <= 0 || !(w_sum > 0)) return nan;
  // Each policy sample x_j counts the reference samples above it plus half of those tied with it
  // (binary searches in the sorted reference): AUC = Σ_j w_j (#ref > x_j + ½ #ref = x_j) / (n_ref Σ w).
  std::vector<float> r(static_cast<std::size_t>(n_ref));
  for (int k = 0; k < n_ref; ++k) r[static_cast<std::size_t>(k)] = ref[static_cast<std::ptrdiff_t>(k) * stride_ref];
  std::sort(r.begin(), r.end());
  double score = 0;
  for (int k = 0; k < n_pol; ++k) {
    const float x = pol[static_cast<std::ptrdiff_t>(k) * stride_pol];
    const auto lo = std::lower_bound(r.begin(), r.end(), x);
    const auto hi = std::upper_bound(lo, r.end(), x);
    const double above = static_cast<double>(r.end() - hi), tied = static_cast<double>(hi - lo);
    score += w_pol[k] * (above + 0.5 * tied);
  }
  return score / (static_cast<double>(n_ref) * w_sum);
}

std::vector<FeatureSeparation> feature_separation(const float* ref, int n_ref, const float* pol, const float* w_pol,
                                                  int n_pol, int H, int D) {
  if (H <= 0 || D <= 0) throw std::invalid_argument("feature_separation: H and D must be positive");
  if ((n_ref > 0 && ref == nullptr) || (n_pol > 0 && (pol == nullptr || w_pol == nullptr)))
    throw std::invalid_argument("feature_separation: null sample data");
  const std::ptrdiff_t last = static_cast<std::ptrdiff_t>(H - 1) * D, stride = static_cast<std::ptrdiff_t>(H) * D;
  double w_sum = 0;
  for (int k = 0; k < n_pol; ++k) w_sum += w_pol[k];
  std::vector<FeatureSeparation> out(static_cast<std::size_t>(D));
  for (int d = 0; d < D; ++d) {
    FeatureSeparation& f = out[static_cast<std::size_t>(d)];
    f.feature = d;
    f.auc = weighted_auc(ref + last + d, n_ref, static_cast<int>(stride), pol + last + d, w_pol, n_pol,
                         static_cast<int>(stride));
    double s = 0, ss = 0;
    for (int k = 0; k < n_ref; ++k) {
      const double x = ref[last + d + k * stride];
      s += x;
      ss += x * x;
    }
    if (n_ref > 0) {
      f.ref_mean = s / n_ref;
      f.ref_std = std::sqrt(std::max(0.0, ss / n_ref - f.ref_mean * f.ref_mean));
    }
    s = ss = 0;
    for (int k = 0; k < n_pol; ++k) {
      const double x = pol[last + d + k * stride];
      s += w_pol[k] * x;
      ss += w_pol[k] * x * x;
    }
    if (w_sum > 0) {
      f.pol_mean = s / w_sum;
      f.pol_std = std::sqrt(std::max(0.0, ss / w_sum - f.pol_mean * f.pol_mean));
    }
  }
  // NaN AUCs (no weight on the policy side) sort last.
  std::stable_sort(out.begin(), out.end(), [](const FeatureSeparation& a, const FeatureSeparation& b) {
    const double sa = std::isnan(a.auc) ? -1.0 : a.separation(), sb = std::isnan(b.auc) ? -1.0 : b.separation();
    return sa > sb;
  });
  return out;
}

std::vector<int> masked_amp_features(const std::vector<std::string>& entries, const TrainEnv& env) {
  std::vector<int> out;
  const int D = env.amp_dim();
  for (const auto& e : entries) {
    bool found = false;
    for (int d = 0; d < D; ++d) {
      const std::string n = env.amp_feature_name(d);
      if (n == e || n == "q." + e || n == "qd." + e) {
        out.push_back(d);
        found = true;
      }
    }
    if (!found)
      throw std::invalid_argument("amp.masked_joints: '" + e + "' names no AMP feature of this env (a joint such as " +
                                  "left_wrist_roll, or a feature such as " + env.amp_feature_name(std::min(D - 1, 0)) +
                                  ")");
  }
  return out;
}

}  // namespace trainer
