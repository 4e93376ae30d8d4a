// unirelo/support.hpp — terrain-relative support representation and signed support margin, Eq. (6):
// C̃ = Π_ξ(C_t), S = conv(C̃), m^sup = sdist(Π_ξ(p_com), S). The only unirelo header that includes CGAL.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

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
  /// The tangent frame was unusable (an axis t1/t2 with a non-finite entry or a squared norm above
  /// kSupportMaxAxisSq): nothing was projected, margin = params.empty_margin.
  bool invalid_frame = false;
};

/// Every foot corner plus every support site of StepSignals. support_margin itself takes more.
inline constexpr int kMaxSupportPoints = kMaxFootCorners + kMaxSupportSites;

/// Points support_margin hulls in its stack buffer (≈ 6 KB of stack); larger inputs, e.g. a simulator
/// reporting every contact of a foot, take a buffer-free hull walk instead (see support_margin).
/// This is a performance threshold, not a limit.
inline constexpr int kSupportBufferPoints = 128;

/// Largest squared norm support_margin accepts for a tangent axis t1 or t2 (an orthonormal frame has
/// 1; the slack admits an approximately normalized caller-built frame, and the bound keeps every
/// projected coordinate finite).
inline constexpr double kSupportMaxAxisSq = 4.0;

namespace detail {

using SupportKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SupportPoint2 = SupportKernel::Point_2;

// Coordinates below this magnitude (metres, relative to the CoM) are flushed to zero. This bounds
// the exponent range seen by CGAL's exact fallback, so its multiprecision numbers stay in their
// inline storage (no allocation), and changes the geometry by at most 1e-12 m.
inline constexpr double kSupportFlushToZero = 1e-12;
// Projected coordinates beyond this magnitude are dropped with the point (only reachable with an
// enormous max_abs_coordinate): it keeps every product in the distance formulas finite.
inline constexpr double kSupportMaxPlanar = 1e100;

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

template <typename Scalar>
[[nodiscard]] inline bool support_axis_ok(const Vec3<Scalar>& t) noexcept {
  const Eigen::Vector3d d = t.template cast<double>();
  return d.allFinite() && d.squaredNorm() <= kSupportMaxAxisSq;
}

// The valid active points of one support_margin call, projected on the tangent plane relative to
// the CoM: Π_ξ(p) − Π_ξ(p_WC) in the (t1, t2) basis, computed in double and flushed near zero.
template <typename Scalar>
struct SupportPointSet {
  const Vec3<Scalar>* points;
  const bool* active;
  int num_points;  // ≥ 0, 0 when points/active is null
  const Vec3<Scalar>* sites;
  const bool* site_active;
  int num_sites;  // ≥ 0, 0 when sites/site_active is null
  Eigen::Vector3d c, t1, t2;
  Scalar max_abs;

  // Calls f(point) for every valid active point, corners first, in input order.
  template <typename F>
  void for_each(F&& f) const {
    const auto visit = [&](const Vec3<Scalar>& p) {
      if (!support_point_valid(p, max_abs)) return;
      const Eigen::Vector3d d = p.template cast<double>() - c;
      const double u = t1.dot(d), v = t2.dot(d);
      if (!(std::abs(u) <= kSupportMaxPlanar && std::abs(v) <= kSupportMaxPlanar)) return;
      f(SupportPoint2(support_flush(u), support_flush(v)));
    };
    for (int i = 0; i < num_points; ++i)
      if (active[i]) visit(points[i]);
    for (int j = 0; j < num_sites; ++j)
      if (site_active[j]) visit(sites[j]);
  }
};

// Andrew's monotone chain on CGAL's exact predicates, writing the strictly convex hull (ccw from the
// lexicographically smallest point, no duplicates, no collinear vertices) into `hull`. `pts` is
// sorted in place. Returns the vertex count (0 for n == 0, 1 if all points coincide, 2 if all are
// collinear). Allocation-free.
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

// Signed distance of the origin (the projected CoM) to the hull, accumulated edge by edge over the
// ccw edges (a, b) of a strictly convex hull with ≥ 3 vertices: the origin is inside unless it is
// strictly right of an edge; inside, the margin is the distance to the nearest edge line, outside
// minus the distance to the nearest edge segment.
struct SupportEdgeAccumulator {
  bool inside = true;
  double best_line = std::numeric_limits<double>::infinity();
  double best_segment = std::numeric_limits<double>::infinity();

  // Distance from the origin to the edge's supporting line, cross(b − a, o − a) / ‖b − a‖, floored at 0.
  [[nodiscard]] static double line_distance(const SupportPoint2& a, const SupportPoint2& b) noexcept {
    const double ex = b.x() - a.x(), ey = b.y() - a.y();
    return std::max(0.0, (ex * (-a.y()) - ey * (-a.x())) / std::sqrt(ex * ex + ey * ey));
  }
  void edge(const SupportPoint2& a, const SupportPoint2& b) noexcept {
    if (CGAL::orientation(a, b, SupportPoint2(0.0, 0.0)) == CGAL::RIGHT_TURN) inside = false;
    if (inside) best_line = std::min(best_line, line_distance(a, b));  // unused once outside
    best_segment = std::min(best_segment, support_origin_segment_distance(a.x(), a.y(), b.x(), b.y()));
  }
  [[nodiscard]] double margin() const noexcept { return inside ? best_line : -best_segment; }
};

// Margin of a degenerate hull: one vertex (−distance to it) or two (−distance to the segment).
[[nodiscard]] inline double support_degenerate_margin(int k, const SupportPoint2& h0, const SupportPoint2& h1) noexcept {
  if (k == 1) return -std::sqrt(h0.x() * h0.x() + h0.y() * h0.y());
  return -support_origin_segment_distance(h0.x(), h0.y(), h1.x(), h1.y());
}

// Buffered path: the points are copied into a fixed array of N and hulled by support_hull; needs at
// most N points. Two passes over the hull (inside test, then one kind of distance) as in
// SupportEdgeAccumulator, which gives the same values.
template <std::size_t N, typename Scalar>
inline void support_margin_buffered(const SupportPointSet<Scalar>& set, SupportResult<Scalar>& r, double& margin) noexcept {
  std::array<SupportPoint2, N> pts;
  int n = 0;
  set.for_each([&](const SupportPoint2& q) { pts[static_cast<std::size_t>(n++)] = q; });
  r.num_points = n;
  std::array<SupportPoint2, 2 * N + 1> hull;
  const int k = support_hull(pts, n, hull);
  r.num_hull_vertices = k;
  if (k == 0) return;
  if (k <= 2) {
    margin = support_degenerate_margin(k, hull[0], hull[1]);
    return;
  }
  const SupportPoint2 origin(0.0, 0.0);
  bool inside = true;
  for (int i = 0; i < k && inside; ++i)
    if (CGAL::orientation(hull[static_cast<std::size_t>(i)], hull[static_cast<std::size_t>((i + 1) % k)], origin) ==
        CGAL::RIGHT_TURN)
      inside = false;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < k; ++i) {
    const auto& a = hull[static_cast<std::size_t>(i)];
    const auto& b = hull[static_cast<std::size_t>((i + 1) % k)];
    best = std::min(best, inside ? SupportEdgeAccumulator::line_distance(a, b)
                                 : support_origin_segment_distance(a.x(), a.y(), b.x(), b.y()));
  }
  r.inside = inside;
  margin = inside ? best : -best;
}

// Buffer-free path for any number of points: gift wrapping (Jarvis march) over the point set, which
// is re-read (re-projected) once per hull vertex, O(n·h) time, O(1) memory. Same exact predicates,
// same start vertex (lexicographic minimum) and same ccw order as support_hull, so the hull, every
// edge and therefore the margin are identical to the buffered path's, bit for bit.
template <typename Scalar>
inline void support_margin_walk(const SupportPointSet<Scalar>& set, SupportResult<Scalar>& r, double& margin) noexcept {
  const auto less_xy = SupportKernel().less_xy_2_object();
  int n = 0;
  SupportPoint2 start;
  set.for_each([&](const SupportPoint2& q) {
    if (n++ == 0 || less_xy(q, start)) start = q;
  });
  r.num_points = n;
  if (n == 0) return;
  SupportEdgeAccumulator acc;
  SupportPoint2 cur = start, second = start;
  int k = 0;
  while (true) {
    // Next ccw vertex: the candidate no point lies strictly right of; among collinear ones the
    // farthest, so no vertex is collinear with its neighbours.
    bool have = false;
    SupportPoint2 next;
    set.for_each([&](const SupportPoint2& q) {
      if (q == cur) return;
      if (!have) {
        next = q;
        have = true;
        return;
      }
      const CGAL::Orientation o = CGAL::orientation(cur, next, q);
      if (o == CGAL::RIGHT_TURN || (o == CGAL::COLLINEAR && CGAL::collinear_are_ordered_along_line(cur, next, q)))
        next = q;
    });
    if (!have) break;  // every point coincides with `cur`
    if (k == 0) second = next;
    ++k;
    acc.edge(cur, next);
    cur = next;
    // Exact predicates make the walk return to `start` after h ≤ n steps; the cap is only a guard.
    if (cur == start || k > n) break;
  }
  if (k == 0) k = 1;  // no edge: every point coincides with `start`
  r.num_hull_vertices = k;
  if (k <= 2) {
    margin = support_degenerate_margin(k, start, second);
    return;
  }
  r.inside = acc.inside;
  margin = acc.margin();
}

// double → Scalar without overflowing to ±inf (only reachable for float with absurd coordinates).
template <typename Scalar>
[[nodiscard]] inline Scalar support_to_scalar(double m) noexcept {
  const double lim = static_cast<double>(std::numeric_limits<Scalar>::max());
  return static_cast<Scalar>(m > lim ? lim : (m < -lim ? -lim : m));
}

// The kernel behind support_margin. Inputs above kSupportBufferPoints points take the buffer-free
// walk; `force_walk` sends smaller ones there too (tests compare the two paths).
template <typename Scalar>
[[nodiscard]] SupportResult<Scalar> support_margin_impl(const TangentFrame<Scalar>& frame, const Vec3<Scalar>* points,
                                                        const bool* active, int num_points, const Vec3<Scalar>& p_WC,
                                                        const SupportParams<Scalar>& params, const Vec3<Scalar>* sites,
                                                        const bool* site_active, int num_sites, bool force_walk) noexcept {
  SupportResult<Scalar> r;
  r.margin = params.empty_margin;
  if (!support_axis_ok(frame.t1) || !support_axis_ok(frame.t2)) {
    r.invalid_frame = true;
    return r;
  }
  SupportPointSet<Scalar> set{points,
                              active,
                              points != nullptr && active != nullptr ? std::max(num_points, 0) : 0,
                              sites,
                              site_active,
                              sites != nullptr && site_active != nullptr ? std::max(num_sites, 0) : 0,
                              p_WC.template cast<double>(),
                              frame.t1.template cast<double>(),
                              frame.t2.template cast<double>(),
                              params.max_abs_coordinate};
  if (!support_point_valid(p_WC, params.max_abs_coordinate)) {
    set.for_each([&](const SupportPoint2&) { ++r.num_points; });  // reported, as documented
    return r;
  }
  double margin = static_cast<double>(params.empty_margin);
  const std::int64_t total = std::int64_t(set.num_points) + set.num_sites;
  if (force_walk || total > kSupportBufferPoints) {
    support_margin_walk(set, r, margin);
  } else if (total <= kMaxSupportPoints) {
    support_margin_buffered<static_cast<std::size_t>(kMaxSupportPoints)>(set, r, margin);  // StepSignals-sized
  } else {
    support_margin_buffered<static_cast<std::size_t>(kSupportBufferPoints)>(set, r, margin);
  }
  r.margin = support_to_scalar<Scalar>(margin);
  return r;
}

}  // namespace detail

/// Signed support margin of Eq. (6), m^sup = sdist(Π_ξ(p_WC), conv(Π_ξ(𝒞_t))).
///
/// The active points (foot corners with `active[i]`, i < num_points, plus optional extra sites with
/// `site_active[j]`, j < num_sites) and the CoM are projected onto the tangent plane of `frame`, the
/// strictly convex hull of the projected points is built with CGAL's exact predicates, and
/// - proper polygon (≥ 3 hull vertices): margin = +distance from the projected CoM to the nearest
///   edge when inside (0 on the boundary), −Euclidean distance to the polygon when outside;
/// - all points coincide (1 vertex): margin = −distance to that point;
/// - all points collinear (2 vertices): margin = −distance to the segment (0 on it). A degenerate
///   region has no interior, so the margin is never positive;
/// - no valid active point: margin = params.empty_margin, num_hull_vertices = 0;
/// - invalid CoM (non-finite or beyond max_abs_coordinate): margin = params.empty_margin,
///   num_hull_vertices = 0, inside = false;
/// - unusable frame (t1 or t2 with a non-finite entry, or squared norm above kSupportMaxAxisSq):
///   margin = params.empty_margin, invalid_frame = true, nothing else computed. (A NaN frame used to
///   reach CGAL's predicates with NaN coordinates, whose assertion terminated the program.)
/// Points with a non-finite coordinate or one beyond params.max_abs_coordinate are ignored.
///
/// Counts: any number of points and sites is used — a simulator may pass every contact it reports
/// per foot (MuJoCo gives many). Up to kSupportBufferPoints points in total the hull is built in a
/// fixed stack buffer (O(n log n)); above that, by a buffer-free gift-wrapping walk over the input
/// (O(n·h), h the hull size, O(1) memory) that yields the identical hull and margin. We chose this over
/// a caller-supplied buffer (one more argument on every call, for a case the walk handles) and over
/// rejecting large counts (the contact count is the simulator's, not the caller's, choice).
/// Negative counts are 0; null arrays mean "none".
///
/// The geometry runs in double for both scalar types (coordinates relative to the CoM, so the result
/// is translation-invariant to rounding); the predicates are exact, the distances are ordinary
/// floating point. Never throws, never allocates, never calls a virtual function.
template <typename Scalar>
[[nodiscard]] SupportResult<Scalar> support_margin(const TangentFrame<Scalar>& frame, const Vec3<Scalar>* points,
                                                   const bool* active, int num_points, const Vec3<Scalar>& p_WC,
                                                   const SupportParams<Scalar>& params = {},
                                                   const Vec3<Scalar>* sites = nullptr,
                                                   const bool* site_active = nullptr, int num_sites = 0) noexcept {
  return detail::support_margin_impl(frame, points, active, num_points, p_WC, params, sites, site_active, num_sites,
                                     false);
}

/// Convenience overload on std::array buffers (e.g. the StepSignals arrays): the first num_points
/// entries (negative → 0) of `points` / `active`.
/// @throws std::invalid_argument if num_points > N (more points claimed than the array holds).
template <typename Scalar, std::size_t N>
[[nodiscard]] SupportResult<Scalar> support_margin(const TangentFrame<Scalar>& frame,
                                                   const std::array<Vec3<Scalar>, N>& points,
                                                   const std::array<bool, N>& active, int num_points,
                                                   const Vec3<Scalar>& p_WC,
                                                   const SupportParams<Scalar>& params = {}) {
  UNIRELO_THROW_UNLESS(num_points <= static_cast<int>(N), "num_points =", num_points, "but the arrays hold", N);
  return support_margin(frame, points.data(), active.data(), num_points, p_WC, params);
}

}  // namespace unirelo
