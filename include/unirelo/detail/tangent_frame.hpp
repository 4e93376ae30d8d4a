// unirelo/detail/tangent_frame.hpp — the terrain tangent frame (t1, t2, n) and projector P∥ = I − nnᵀ
// of Eq. (6) and Eq. (7). Eigen-only, so that feasibility.hpp can use it without CGAL; its public
// home is unirelo/support.hpp, which includes this header.
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "unirelo/core.hpp"

namespace unirelo {

/// Right-handed orthonormal frame attached to the local terrain tangent plane.
///
/// `n` is the (sanitized) unit terrain normal n_ξ^w; `t1`, `t2` span the tangent plane with
/// t1 × t2 = n. Build it with `make_tangent_frame`, which documents every fallback.
template <typename Scalar>
struct TangentFrame {
  Vec3<Scalar> t1 = Vec3<Scalar>::UnitX();  ///< first tangent axis (world-x direction projected).
  Vec3<Scalar> t2 = Vec3<Scalar>::UnitY();  ///< second tangent axis, n × t1.
  Vec3<Scalar> n = Vec3<Scalar>::UnitZ();   ///< unit normal, out of the ground.
  bool normal_fallback = false;             ///< true when the given normal was unusable and world z was used.

  /// Tangent-plane projector P∥ = I₃ − n nᵀ (Eq. 7 text).
  [[nodiscard]] Mat3<Scalar> projector() const { return Mat3<Scalar>::Identity() - n * n.transpose(); }

  /// P∥ v without forming the matrix: v − n (nᵀ v).
  template <typename Derived>
  [[nodiscard]] Vec3<Scalar> tangent(const Eigen::MatrixBase<Derived>& v) const {
    return v - n * n.dot(v);
  }
};

using TangentFramef = TangentFrame<float>;
using TangentFramed = TangentFrame<double>;

/// Builds the tangent frame of a terrain normal.
///
/// - n = n_W / ‖n_W‖ (computed overflow-safe, so huge finite normals are fine). If n_W has a
///   non-finite entry or ‖n_W‖² < Constants::degenerate_sq() (this includes the zero vector), the
///   normal falls back to world z (0, 0, 1) and `normal_fallback` is set.
/// - t1 = normalized P∥ e_x (world x projected onto the plane). If ‖P∥ e_x‖² < 0.01 (the normal is
///   within ≈5.7° of ±world x), t1 = normalized P∥ e_y instead (world y). The 0.01 threshold keeps
///   t1 accurate to a few ulps; at that tilt P∥ e_y has norm ≥ 0.99.
/// - t2 = n × t1, so (t1, t2, n) is right-handed and orthonormal.
/// Never throws, never allocates.
template <typename Scalar, typename Derived>
[[nodiscard]] TangentFrame<Scalar> make_tangent_frame(const Eigen::MatrixBase<Derived>& n_W) noexcept {
  TangentFrame<Scalar> f;
  const Vec3<Scalar> n_in = n_W.template cast<Scalar>();
  // Scale by the largest magnitude first so that huge (finite) normals do not overflow.
  const Scalar m = n_in.cwiseAbs().maxCoeff();
  const bool finite = std::isfinite(n_in.x()) && std::isfinite(n_in.y()) && std::isfinite(n_in.z());
  const Vec3<Scalar> v = (finite && m > Scalar(0)) ? Vec3<Scalar>(n_in / m) : Vec3<Scalar>::UnitZ();
  const Scalar v_sq = v.squaredNorm();  // in [1, 3] when m > 0
  if (!finite || !(m > Scalar(0)) || m * m * v_sq < Constants<Scalar>::degenerate_sq()) {
    f.n = Vec3<Scalar>::UnitZ();
    f.normal_fallback = true;
  } else {
    f.n = v / std::sqrt(v_sq);
  }
  Vec3<Scalar> t = Vec3<Scalar>::UnitX() - f.n * f.n.x();
  if (t.squaredNorm() < Scalar(0.01)) t = Vec3<Scalar>::UnitY() - f.n * f.n.y();
  f.t1 = t.normalized();
  // t2 = n × t1, written out so this header needs Eigen/Core only (cross() lives in Eigen/Geometry).
  const Vec3<Scalar>& a = f.n;
  const Vec3<Scalar>& b = f.t1;
  f.t2 = Vec3<Scalar>(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x());
  return f;
}

/// Tangent-plane coordinates (t1ᵀ p_W, t2ᵀ p_W) of a world point (Π_ξ of Eq. 6, in the frame's basis).
template <typename Scalar, typename Derived>
[[nodiscard]] Vec2<Scalar> project(const TangentFrame<Scalar>& frame, const Eigen::MatrixBase<Derived>& p_W) noexcept {
  return Vec2<Scalar>(frame.t1.dot(p_W), frame.t2.dot(p_W));
}

}  // namespace unirelo
