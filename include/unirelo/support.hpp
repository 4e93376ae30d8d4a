// unirelo/support.hpp — terrain-relative support representation and signed support margin, Eq. (6):
// C̃ = Π_ξ(C_t), S = conv(C̃), m^sup = sdist(Π_ξ(p_com), S). The only unirelo header that includes CGAL.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>

#include "unirelo/core.hpp"
#include "unirelo/detail/tangent_frame.hpp"
#include "unirelo/state.hpp"

namespace unirelo {

/// Parameters of the support-margin kernel (all lengths in metres).
template <typename Scalar>
struct SupportParams {
  /// Margin returned when no valid active point exists (an empty support region). Must be ≤ 0.
  /// Finite on purpose: it enters R_feas (w_m m) and the energy deficit [m* − m]_+ and must not
  /// poison them with −∞. −1 m is far beyond any margin a fallen G1 produces with a real contact.
  Scalar empty_margin = Scalar(-1);
  /// Points (and CoM) with any world coordinate of magnitude above this are treated as invalid
  /// (like NaN/inf) and ignored. Keeps every intermediate finite; 1e6 m is far outside any terrain.
  Scalar max_abs_coordinate = Scalar(1e6);
  /// Pipeline switch: also put load-bearing non-foot sites (sites 2.., load criterion of Sec. III-C)
  /// into the support polygon. Off by default: Eq. (6) builds S from the foot corners 𝒞_t only.
  bool include_nonfoot_sites = false;

  /// Same as the free function validate(*this) (member form, as EnergyParams/TaskParams have).
  void validate() const;
};

/// Throws std::invalid_argument unless empty_margin ≤ 0 (finite) and max_abs_coordinate > 0 (finite).
template <typename Scalar>
void validate(const SupportParams<Scalar>& p) {
  UNIRELO_THROW_UNLESS(std::isfinite(p.empty_margin) && p.empty_margin <= Scalar(0),
                       "empty_margin =", p.empty_margin);
  UNIRELO_THROW_UNLESS(std::isfinite(p.max_abs_coordinate) && p.max_abs_coordinate > Scalar(0),
                       "max_abs_coordinate =", p.max_abs_coordinate);
}

template <typename Scalar>
void SupportParams<Scalar>::validate() const {
  unirelo::validate(*this);
}

/// Output of `support_margin`.
template <typename Scalar>
struct SupportResult {
  Scalar margin = Scalar(0);   ///< signed margin m^sup [m]: + inside, − outside (see support_margin).
  int num_points = 0;          ///< valid active points that entered the hull (after NaN/huge filtering).
  int num_hull_vertices = 0;   ///< vertices of the strictly convex hull (duplicates/collinear removed).
  bool inside = false;         ///< hull is a proper polygon (≥ 3 vertices) and the CoM lies in it (boundary included).
};

/// Most points the kernel accepts: every foot corner plus every support site.
inline constexpr int kMaxSupportPoints = kMaxFootCorners + kMaxSupportSites;

namespace detail {

using SupportKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SupportPoint2 = SupportKernel::Point_2;

// Coordinates below this magnitude (metres, relative to the CoM) are flushed to zero. This bounds
// the exponent range seen by CGAL's exact fallback, so its multiprecision numbers stay in their
// inline storage (no allocation), and changes the geometry by at most 1e-12 m.
inline constexpr double kSupportFlushToZero = 1e-12;

template <typename Scalar>
[[nodiscard]] inline bool support_point_valid(const Vec3<Scalar>& p, Scalar max_abs) noexcept {
  // Written so that NaN fails every comparison.
  return std::abs(p.x()) <= max_abs && std::abs(p.y()) <= max_abs && std::abs(p.z()) <= max_abs;
}

[[nodiscard]] inline double support_flush(double x) noexcept { return std::abs(x) < kSupportFlushToZero ? 0.0 : x; }

// Distance from the origin to segment [a, b] (a ≠ b not required).
[[nodiscard]] inline double support_origin_segment_distance(double ax, double ay, double bx, double by) noexcept {
  const double ex = bx - ax, ey = by - ay;
  const double len_sq = ex * ex + ey * ey;
  double t = 0.0;
  if (len_sq > 0.0) t = std::clamp(-(ax * ex + ay * ey) / len_sq, 0.0, 1.0);
  const double px = ax + t * ex, py = ay + t * ey;
  return std::sqrt(px * px + py * py);
}

// Andrew's monotone chain on CGAL's exact predicates, writing the strictly convex hull (ccw, no
// duplicates, no collinear vertices) into `hull`. `pts` is sorted in place. Returns the vertex count
// (0 for n == 0, 1 if all points coincide, 2 if all are collinear). Allocation-free.
//
// Why not CGAL::convex_hull_2 / ch_graham_andrew: in CGAL 5.5 every 2-D hull function allocates
// (ch_graham_andrew copies its input into a std::vector and keeps its stack in another; akl_toussaint,
// bykat, eddy and melkman use vectors/lists/deques; ch_jarvis allocates through
// Tee_for_output_iterator whenever postconditions are on). The hull logic here is a dozen lines; the
// robustness-critical part — the orientation and lexicographic predicates — is CGAL's.
template <std::size_t N, std::size_t M>
[[nodiscard]] inline int support_hull(std::array<SupportPoint2, N>& pts, int n, std::array<SupportPoint2, M>& hull) noexcept {
  static_assert(M >= 2 * N, "hull buffer too small");
  if (n <= 0) return 0;
  const auto less_xy = SupportKernel().less_xy_2_object();
  std::sort(pts.begin(), pts.begin() + n, less_xy);
  int u = 1;  // unique count
  for (int i = 1; i < n; ++i)
    if (pts[static_cast<std::size_t>(i)] != pts[static_cast<std::size_t>(u - 1)]) pts[static_cast<std::size_t>(u++)] = pts[static_cast<std::size_t>(i)];
  if (u == 1) {
    hull[0] = pts[0];
    return 1;
  }
  int k = 0;
  auto keep_left = [&](const SupportPoint2& p, int floor) {
    while (k >= floor + 2 &&
           CGAL::orientation(hull[static_cast<std::size_t>(k - 2)], hull[static_cast<std::size_t>(k - 1)], p) != CGAL::LEFT_TURN)
      --k;
    hull[static_cast<std::size_t>(k++)] = p;
  };
  for (int i = 0; i < u; ++i) keep_left(pts[static_cast<std::size_t>(i)], 0);  // lower chain
  const int lower = k - 1;
  for (int i = u - 2; i >= 0; --i) keep_left(pts[static_cast<std::size_t>(i)], lower);  // upper chain
  return k - 1;  // the last point repeats the first
}

}  // namespace detail

/// Signed support margin of Eq. (6), m^sup = sdist(Π_ξ(p_WC), conv(Π_ξ(𝒞_t))).
///
/// The active points (foot corners with `active[i]`, plus optional extra sites with
/// `site_active[j]`) and the CoM are projected onto the tangent plane of `frame`, the strictly convex
/// hull of the projected points is built with CGAL's exact predicates, and
/// - proper polygon (≥ 3 hull vertices): margin = +distance from the projected CoM to the nearest
///   edge when inside (0 on the boundary), −Euclidean distance to the polygon when outside;
/// - all points coincide (1 vertex): margin = −distance to that point;
/// - all points collinear (2 vertices): margin = −distance to the segment (0 on it). A degenerate
///   region has no interior, so the margin is never positive;
/// - no valid active point: margin = params.empty_margin, num_hull_vertices = 0;
/// - invalid CoM (non-finite or beyond max_abs_coordinate): margin = params.empty_margin,
///   num_hull_vertices = 0, inside = false.
/// Points with a non-finite coordinate or one beyond params.max_abs_coordinate are ignored. Counts
/// beyond the capacities (kMaxFootCorners points, kMaxSupportSites sites) are clamped; negative
/// counts are 0; null arrays mean "none". The geometry runs in double for both scalar types
/// (coordinates relative to the CoM, so the result is translation-invariant to rounding); the
/// predicates are exact, the distances are ordinary floating point.
/// Never throws, never allocates, never calls a virtual function.
template <typename Scalar>
[[nodiscard]] SupportResult<Scalar> support_margin(const TangentFrame<Scalar>& frame, const Vec3<Scalar>* points,
                                                   const bool* active, int num_points, const Vec3<Scalar>& p_WC,
                                                   const SupportParams<Scalar>& params = {},
                                                   const Vec3<Scalar>* sites = nullptr,
                                                   const bool* site_active = nullptr, int num_sites = 0) noexcept {
  SupportResult<Scalar> r;
  r.margin = params.empty_margin;
  const Scalar max_abs = params.max_abs_coordinate;

  std::array<detail::SupportPoint2, kMaxSupportPoints> pts;
  int n = 0;
  const Eigen::Vector3d c = p_WC.template cast<double>();
  const Eigen::Vector3d t1 = frame.t1.template cast<double>();
  const Eigen::Vector3d t2 = frame.t2.template cast<double>();
  auto add = [&](const Vec3<Scalar>& p) {
    if (!detail::support_point_valid(p, max_abs)) return;
    const Eigen::Vector3d d = p.template cast<double>() - c;
    pts[static_cast<std::size_t>(n++)] = detail::SupportPoint2(detail::support_flush(t1.dot(d)), detail::support_flush(t2.dot(d)));
  };
  if (points != nullptr && active != nullptr) {
    const int m = std::min(num_points, kMaxFootCorners);
    for (int i = 0; i < m; ++i)
      if (active[i]) add(points[i]);
  }
  if (sites != nullptr && site_active != nullptr) {
    const int m = std::min(num_sites, kMaxSupportSites);
    for (int j = 0; j < m; ++j)
      if (site_active[j]) add(sites[j]);
  }
  r.num_points = n;
  if (!detail::support_point_valid(p_WC, max_abs)) return r;

  std::array<detail::SupportPoint2, 2 * kMaxSupportPoints + 1> hull;
  const int k = detail::support_hull(pts, n, hull);
  r.num_hull_vertices = k;
  if (k == 0) return r;
  const detail::SupportPoint2 origin(0.0, 0.0);
  if (k == 1) {
    r.margin = static_cast<Scalar>(-std::sqrt(hull[0].x() * hull[0].x() + hull[0].y() * hull[0].y()));
    return r;
  }
  if (k == 2) {
    r.margin = static_cast<Scalar>(-detail::support_origin_segment_distance(hull[0].x(), hull[0].y(), hull[1].x(), hull[1].y()));
    return r;
  }
  bool inside = true;
  for (int i = 0; i < k && inside; ++i) {
    const auto& a = hull[static_cast<std::size_t>(i)];
    const auto& b = hull[static_cast<std::size_t>((i + 1) % k)];
    if (CGAL::orientation(a, b, origin) == CGAL::RIGHT_TURN) inside = false;
  }
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < k; ++i) {
    const auto& a = hull[static_cast<std::size_t>(i)];
    const auto& b = hull[static_cast<std::size_t>((i + 1) % k)];
    double d;
    if (inside) {
      // Distance from the origin to the edge's supporting line: cross(b − a, o − a) / ‖b − a‖.
      const double ex = b.x() - a.x(), ey = b.y() - a.y();
      d = std::max(0.0, (ex * (-a.y()) - ey * (-a.x())) / std::sqrt(ex * ex + ey * ey));
    } else {
      d = detail::support_origin_segment_distance(a.x(), a.y(), b.x(), b.y());
    }
    best = std::min(best, d);
  }
  r.inside = inside;
  r.margin = static_cast<Scalar>(inside ? best : -best);
  return r;
}

/// Convenience overload on std::array buffers (e.g. the StepSignals arrays).
template <typename Scalar, std::size_t N>
[[nodiscard]] SupportResult<Scalar> support_margin(const TangentFrame<Scalar>& frame,
                                                   const std::array<Vec3<Scalar>, N>& points,
                                                   const std::array<bool, N>& active, int num_points,
                                                   const Vec3<Scalar>& p_WC,
                                                   const SupportParams<Scalar>& params = {}) noexcept {
  return support_margin(frame, points.data(), active.data(), std::min(num_points, static_cast<int>(N)), p_WC, params);
}

}  // namespace unirelo
