// terrain.cpp — terrain geometry shared by the G1 task and the physics backends: slope angles and the
// slope rotation, the gravel heightfield's surface and normals, the standing pose on a slope.
#include <algorithm>
#include <cmath>

#include "g1sim/physics.hpp"

namespace g1sim {

double slope_angle(unirelo::Terrain xi) noexcept {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  switch (xi) {
    case unirelo::Terrain::kSlope10: return 10 * kDeg;
    case unirelo::Terrain::kSlope15: return 15 * kDeg;
    default: return 0;
  }
}

Eigen::AngleAxisd slope_rotation(unirelo::Terrain xi, double slope_scale) noexcept {
  return Eigen::AngleAxisd(-slope_angle(xi) * slope_scale, Eigen::Vector3d::UnitY());
}

JointArray standing_pose(unirelo::Terrain xi, double yaw) { return standing_pose(slope_angle(xi), yaw); }

JointArray standing_pose(double th, double yaw) {
  JointArray q = default_pose();
  if (th != 0) {
    // Ground rises along the robot's x by atan(tanθ cos yaw) and along its y by atan(-tanθ sin yaw).
    const double pitch = std::atan(std::tan(th) * std::cos(yaw));
    const double roll = std::atan(-std::tan(th) * std::sin(yaw));
    for (int side = 0; side < 2; ++side) {
      q[static_cast<std::size_t>(6 * side + 4)] -= pitch;  // toe up on an uphill
      q[static_cast<std::size_t>(6 * side + 5)] = std::clamp(roll, -0.26, 0.26);
    }
  }
  return q;
}

bool TerrainGeometry::set_kind(unirelo::Terrain xi) {
  if (has_kind_ && kind_ == xi) return false;
  if (xi == unirelo::Terrain::kGravel) heights_.assign(static_cast<std::size_t>(kGridN * kGridN), 0.0);
  kind_ = xi;
  has_kind_ = true;
  return true;
}

double TerrainGeometry::slope_angle() const noexcept { return g1sim::slope_angle(kind_) * slope_scale_; }

Eigen::Matrix3d TerrainGeometry::R_WT() const {
  return slope_rotation(kind_, slope_scale_).toRotationMatrix();
}

double TerrainGeometry::height(double x, double y) const {
  switch (kind_) {
    case unirelo::Terrain::kFlat: return 0;
    case unirelo::Terrain::kSlope10:
    case unirelo::Terrain::kSlope15: return std::tan(slope_angle()) * x;
    case unirelo::Terrain::kGravel: break;
  }
  // Bullet's default split of each cell (no flip/diamond/zigzag): triangles (i,j)-(i,j+1)-(i+1,j) and
  // (i+1,j)-(i,j+1)-(i+1,j+1), i.e. the diagonal runs from (i,j+1) to (i+1,j).
  const double half = 0.5 * (kGridN - 1);
  double gx = x / kCell + half, gy = y / kCell + half;
  if (!(gx >= 0 && gy >= 0 && gx <= kGridN - 1 && gy <= kGridN - 1)) return -amplitude_ - kApronDrop;
  gx = std::min(gx, kGridN - 1.000001);
  gy = std::min(gy, kGridN - 1.000001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const double u = gx - i, v = gy - j;
  auto H = [&](int a, int b) { return heights_[static_cast<std::size_t>(b * kGridN + a)]; };
  const double h00 = H(i, j), h10 = H(i + 1, j), h01 = H(i, j + 1), h11 = H(i + 1, j + 1);
  if (u + v <= 1) return h00 + u * (h10 - h00) + v * (h01 - h00);
  return h11 + (1 - u) * (h01 - h11) + (1 - v) * (h10 - h11);
}

Eigen::Vector3d TerrainGeometry::normal(double x, double y) const {
  if (kind_ != unirelo::Terrain::kGravel) return R_WT().col(2);
  const double s = 1e-4;
  const double hx = (height(x + s, y) - height(x - s, y)) / (2 * s);
  const double hy = (height(x, y + s) - height(x, y - s)) / (2 * s);
  return Eigen::Vector3d(-hx, -hy, 1).normalized();
}

// Least-squares plane z = αx + βy + γ through the heightfield vertices in the padded rectangle.
Eigen::Vector3d TerrainGeometry::local_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (kind_ != unirelo::Terrain::kGravel) return R_WT().col(2);
  const double pad = 0.15, half = 0.5 * (kGridN - 1);
  const int i0 = std::max(0, static_cast<int>(std::floor((std::min(a.x(), b.x()) - pad) / kCell + half)));
  const int i1 = std::min(kGridN - 1, static_cast<int>(std::ceil((std::max(a.x(), b.x()) + pad) / kCell + half)));
  const int j0 = std::max(0, static_cast<int>(std::floor((std::min(a.y(), b.y()) - pad) / kCell + half)));
  const int j1 = std::min(kGridN - 1, static_cast<int>(std::ceil((std::max(a.y(), b.y()) + pad) / kCell + half)));
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atz = Eigen::Vector3d::Zero();
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const Eigen::Vector3d r((i - half) * kCell, (j - half) * kCell, 1.0);
      AtA += r * r.transpose();
      Atz += r * heights_[static_cast<std::size_t>(j * kGridN + i)];
    }
  if ((i1 - i0 + 1) * (j1 - j0 + 1) < 3 || std::abs(AtA.determinant()) < 1e-12) return Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d c = AtA.ldlt().solve(Atz);
  return Eigen::Vector3d(-c.x(), -c.y(), 1).normalized();
}

}  // namespace g1sim
