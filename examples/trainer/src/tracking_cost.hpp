// tracking_cost.hpp — the quadratic command-tracking cost of the reward aids (reward.track_sq).
//
// Eq. (11)'s tracking terms are Gaussian kernels exp(−e²/σ) with σ = 0.25: a walk whose pelvis
// twists by ±2.4 rad/s at the step frequency (run 8 at 8 M env steps) earns ~0 of the yaw term and
// has no gradient toward less twist, because the kernel is flat far from its centre. This cost is
// the square of Eq. (15)'s normalized error, the quantity the CTE metric averages (as its norm):
//   ‖e‖² = ((v_x − u_x)/v_ref)² + ((v_y − u_y)/v_ref)² + ((ω_z − u_ω)/ω_ref)²,
// velocities in the heading frame H (unirelo::heading_velocities), v_ref = 0.25 m/s, ω_ref = 1 rad/s
// (unirelo::TrackingParams). Its slope grows with the error, so it pulls where the kernels do not.
// It is capped, so a fall (metres per second) does not dwarf every other term while α still holds.
#pragma once

#include <algorithm>
#include <cmath>

#include "unirelo/metrics.hpp"
#include "unirelo/state.hpp"
#include "unirelo/task.hpp"

namespace trainer {

inline constexpr double kTrackSqCap = 16.0;  ///< ‖e‖² cap: an error of 4 normalized units (1 m/s, 4 rad/s)

/// min(‖e‖², kTrackSqCap) of one step; 0 for a non-finite error.
inline double tracking_error_sq(const unirelo::StepSignals<double>& s,
                                const unirelo::TrackingParams<double>& ref = {}) {
  const Eigen::Vector3d v = unirelo::heading_velocities(unirelo::heading_frame(s.n_W, s.R_WB), s.v_WR, s.w_WR);
  const double ex = (v[0] - s.command[0]) / ref.v_ref;
  const double ey = (v[1] - s.command[1]) / ref.v_ref;
  const double ew = (v[2] - s.command[2]) / ref.w_ref;
  const double e2 = ex * ex + ey * ey + ew * ew;
  return std::isfinite(e2) ? std::min(e2, kTrackSqCap) : 0.0;
}

/// The walking probe of one step (the log's walk_cte and walk_speed_ratio, over the steps of
/// standing starts with a planar command): the planar command u = (u_x, u_y) and the base's planar
/// velocity v in the heading frame H give err = ‖v − u‖, cmd = ‖u‖ and along = v · u / ‖u‖, the
/// speed along the command. Over many steps Σ err / Σ cmd is a per-step CTE of the linear command
/// (1 = standing still, 0 = on command) and Σ along / Σ cmd the share of the commanded speed made
/// good (1 = on command, 0 = standing still). All 0 without a planar command or for non-finite
/// signals.
struct WalkProbe {
  double err = 0, cmd = 0, along = 0;
};
inline WalkProbe walk_probe(const unirelo::StepSignals<double>& s) {
  const double ux = s.command[0], uy = s.command[1];
  const double n = std::hypot(ux, uy);
  if (!(n > 0) || !std::isfinite(n)) return {};
  const Eigen::Vector3d v = unirelo::heading_velocities(unirelo::heading_frame(s.n_W, s.R_WB), s.v_WR, s.w_WR);
  const double err = std::hypot(v[0] - ux, v[1] - uy), along = (v[0] * ux + v[1] * uy) / n;
  if (!std::isfinite(err) || !std::isfinite(along)) return {};
  return {err, n, along};
}

}  // namespace trainer
