// triangle_contact.hpp — exact closest points and penetration of a sphere, capsule or box against one
// (two-sided) triangle: the per-triangle contact of the analytic gravel collision (gravel_collision.cpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace g1sim::detail {

/// One triangle, vertices in the terrain frame T (the world frame for our terrains).
struct Triangle {
  Eigen::Vector3d v[3];
};

/// A primitive's contact with a triangle. `n_T` is the unit normal from the triangle towards the
/// primitive, `p_TB` the point on the triangle, `distance` the signed gap (< 0: penetration depth);
/// the primitive's own point is p_TB + distance · n_T (Bullet's btManifoldResult convention, B =
/// terrain).
struct TriangleContact {
  Eigen::Vector3d n_T = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d p_TB = Eigen::Vector3d::Zero();
  double distance = 0;
};

/// A box: centre, orientation (columns = its axes) and half extents, in the terrain frame.
struct BoxGeom {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// The point of segment [a, b] closest to p. A zero-length segment returns a.
[[nodiscard]] Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b) noexcept;

/// The point of the (filled) triangle closest to p: the projection onto the triangle's plane when it
/// falls inside, otherwise the nearest point of the three edges. A degenerate (zero-area) triangle
/// is treated as its three edges.
[[nodiscard]] Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Triangle& t) noexcept;

/// Closest points of segments [p0, p1] and [q0, q1]: minimises |p(s) − q(u)|, s, u ∈ [0, 1]
/// (zero-length segments allowed). Returns the squared distance; on_p / on_q receive the points.
double closest_segments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1, Eigen::Vector3d& on_p, Eigen::Vector3d& on_q) noexcept;

/// Closest points of segment [a, b] (a == b allowed) and the triangle. Returns the distance (0 when
/// the segment meets the triangle; on_seg = on_tri is then a common point).
double closest_segment_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Triangle& t,
                                Eigen::Vector3d& on_seg, Eigen::Vector3d& on_tri) noexcept;

/// Capsule (core segment [a, b], radius r; a == b is a sphere) against the triangle. If the exact
/// signed gap d = dist(segment, triangle) − r is at most `threshold`, writes the contact and returns
/// true: normal along the closest points (the triangle's normal, on the segment's side, when the core
/// touches the plane at a single point), point on the triangle. When the core segment pierces the
/// triangle (penetration > r) the normal is the separating direction of least overlap among the
/// triangle normal and the three (segment × edge) directions, and the depth is that overlap + r —
/// the exact penetration depth of capsule and triangle. Non-finite input: no contact.
bool capsule_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, const Triangle& t,
                      double threshold, TriangleContact& out) noexcept;

/// Box against the triangle. Separating-axis test over the 13 axes (3 box faces, the triangle's
/// normal, 9 edge × edge): if one separates by more than `threshold`, no contact. If the two
/// overlap, the contact is the exact penetration (minimum over the axes of the overlap, which is the
/// minimum translation distance since these axes contain every face normal of the Minkowski
/// difference), with the witness points of the deepest features. If they are separated by at most
/// `threshold`, the exact distance and closest points from the feature pairs (box corners against
/// the triangle, triangle vertices against the box, box edges against triangle edges).
/// Non-finite input: no contact.
bool box_triangle(const BoxGeom& box, const Triangle& t, double threshold, TriangleContact& out) noexcept;

}  // namespace g1sim::detail
