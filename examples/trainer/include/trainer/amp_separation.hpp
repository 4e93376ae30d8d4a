// trainer/amp_separation.hpp — which AMP features tell the reference from the policy, per branch: the
// diagnostic behind a saturated discriminator (D(ref) → +1, D(pol) → −1, a style reward with no
// slope). For each feature of the frame the discriminator reads last, the weighted area under the
// ROC curve of "reference vs policy" on that feature alone; 0.5 = indistinguishable, 0 or 1 = the
// feature separates the two sides by itself. The policy side is weighted by the branch's gate
// g_i(α) (Eq. 5), so a branch is judged on the windows it is responsible for.
//
// Written next to the checkpoints (run/amp_separation.csv, docs/recipe.md); it reads the replay
// buffer and the reference source with its own generator, so the training stream is unchanged.
#pragma once

#include <string>
#include <vector>

#include "trainer/env.hpp"

namespace trainer {

/// Weighted single-feature AUC: P(x_ref > x_pol) + ½ P(x_ref = x_pol), the policy samples counted
/// with weights `w_pol` (≥ 0) and the reference samples equally. `ref` and `pol` are strided: sample
/// k's value is at ref[k · stride_ref] (pol likewise). O((n_ref + n_pol) log(n_ref + n_pol)).
/// Returns NaN when n_ref = 0 or Σ w_pol = 0.
[[nodiscard]] double weighted_auc(const float* ref, int n_ref, int stride_ref, const float* pol, const float* w_pol,
                                  int n_pol, int stride_pol);

/// One feature's separation on one branch.
struct FeatureSeparation {
  int feature = 0;        ///< index into the AMP frame (0 … D−1).
  double auc = 0.5;       ///< weighted_auc of the reference vs the policy on this feature.
  double ref_mean = 0, ref_std = 0;  ///< reference side, raw units.
  double pol_mean = 0, pol_std = 0;  ///< policy side, gate-weighted, raw units.
  /// |AUC − ½| · 2 ∈ [0, 1]: 1 when the feature alone separates the two sides.
  [[nodiscard]] double separation() const { return 2.0 * (auc > 0.5 ? auc - 0.5 : 0.5 - auc); }
};

/// Every feature of the last frame of the windows: `ref` is [n_ref, H, D] and `pol` [n_pol, H, D]
/// (row-major, oldest frame first, raw units), `w_pol` the policy windows' gate weights. Sorted by
/// separation(), largest first. @throws std::invalid_argument on non-positive H or D or null data.
[[nodiscard]] std::vector<FeatureSeparation> feature_separation(const float* ref, int n_ref, const float* pol,
                                                                const float* w_pol, int n_pol, int H, int D);

/// amp.masked_joints resolved to AMP feature indices by `env`'s feature names: an entry e selects
/// the features named "q.e" and "qd.e" (a joint) or the one named e. @throws std::invalid_argument
/// naming the entry when it selects nothing.
[[nodiscard]] std::vector<int> masked_amp_features(const std::vector<std::string>& entries, const TrainEnv& env);

}  // namespace trainer
