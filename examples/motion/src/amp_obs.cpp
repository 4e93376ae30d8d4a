// The AMP observation z and the terrain-relative heading frame.
#include "motion/amp_obs.hpp"

#include <cmath>
#include <stdexcept>

namespace motion {

std::string amp_feature_name(int d) {
  using L = AmpObsLayout;
  static constexpr std::array<const char*, 3> kAxis{"x", "y", "z"};
  static constexpr std::array<const char*, kNumKeyBodies> kKey{"left_hand", "right_hand", "left_foot", "right_foot",
                                                               "head"};
  const auto joint = [](int j) {
    std::string n = kJointNames[static_cast<std::size_t>(j)];
    const std::string suffix = "_joint";
    if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      n.resize(n.size() - suffix.size());
    return n;
  };
  const auto axis = [](int k) { return std::string(kAxis[static_cast<std::size_t>(k)]); };
  if (d >= L::kJointPos && d < L::kJointVel) return "q." + joint(d - L::kJointPos);
  if (d >= L::kJointVel && d < L::kHeight) return "qd." + joint(d - L::kJointVel);
  if (d == L::kHeight) return "height";
  if (d >= L::kLinVelH && d < L::kAngVelH) return "v_H." + axis(d - L::kLinVelH);
  if (d >= L::kAngVelH && d < L::kGravityB) return "w_H." + axis(d - L::kAngVelH);
  if (d >= L::kGravityB && d < L::kKeyBodies) return "g_B." + axis(d - L::kGravityB);
  if (d >= L::kKeyBodies && d < L::kDim) {
    const int k = d - L::kKeyBodies;
    return "key." + std::string(kKey[static_cast<std::size_t>(k / 3)]) + "." + axis(k % 3);
  }
  return "f" + std::to_string(d);
}

std::array<KeyBody, kNumKeyBodies> default_key_bodies(const Kinematics&) {
  // Points on always-present links (independent of fixed/merged links and sites of a particular
  // URDF); they coincide with the site_* frames of examples/models/g1/g1_29dof.urdf.
  return {{{"left_wrist_yaw_link", Eigen::Vector3d(0.095, 0.0, 0.0)},
           {"right_wrist_yaw_link", Eigen::Vector3d(0.095, 0.0, 0.0)},
           {"left_ankle_roll_link", Eigen::Vector3d(0.035, 0.0, -0.035)},
           {"right_ankle_roll_link", Eigen::Vector3d(0.035, 0.0, -0.035)},
           {"torso_link", Eigen::Vector3d(0.0092, 0.0003, 0.406)}}};
}

Eigen::Matrix3d heading_frame(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& n_W_in) {
  Eigen::Vector3d n = n_W_in;
  const double nn = n.squaredNorm();
  if (!(nn > 1e-18) || !std::isfinite(nn)) {
    n = Eigen::Vector3d::UnitZ();
  } else {
    n /= std::sqrt(nn);
  }
  const auto project = [&](const Eigen::Vector3d& v) -> Eigen::Vector3d { return v - n.dot(v) * n; };
  Eigen::Vector3d x = project(R_WB.col(0));
  if (!(x.squaredNorm() > 1e-12)) x = project(Eigen::Vector3d::UnitX());
  if (!(x.squaredNorm() > 1e-12)) x = project(Eigen::Vector3d::UnitY());
  x.normalize();
  Eigen::Matrix3d R_WH;
  R_WH.col(0) = x;
  R_WH.col(1) = n.cross(x);
  R_WH.col(2) = n;
  return R_WH;
}

AmpObservation::AmpObservation(const Kinematics& kin) : AmpObservation(kin, default_key_bodies(kin)) {}

AmpObservation::AmpObservation(const Kinematics& kin, const std::array<KeyBody, kNumKeyBodies>& key_bodies)
    : kin_(&kin), key_(key_bodies) {
  for (size_t i = 0; i < key_.size(); ++i) key_link_[i] = kin.require_link(key_[i].link);
  needed_ = kin.ancestor_mask(std::vector<int>(key_link_.begin(), key_link_.end()));
}

template <typename Scalar>
void AmpObservation::compute(const AmpFrame& f, FkResult& ws, Scalar* z) const {
  using L = AmpObsLayout;
  const Eigen::Quaterniond q_WR = f.q_WR.normalized();
  const Eigen::Matrix3d R_WB = q_WR.toRotationMatrix();
  kin_->forward(f.p_WR, q_WR, f.q, ws, &needed_);
  for (int j = 0; j < kNumJoints; ++j) {
    z[L::kJointPos + j] = static_cast<Scalar>(f.q[j]);
    z[L::kJointVel + j] = static_cast<Scalar>(f.qd[j]);
  }
  const Eigen::Matrix3d R_WH = heading_frame(R_WB, f.n_W);
  const Eigen::Vector3d n = R_WH.col(2);
  z[L::kHeight] = static_cast<Scalar>(std::isfinite(f.height) ? f.height : n.z() * (f.p_WR.z() - f.terrain_height));
  const Eigen::Vector3d v_H = R_WH.transpose() * f.v_WR;
  const Eigen::Vector3d w_H = R_WH.transpose() * f.w_WR;
  const Eigen::Vector3d g_B = R_WB.transpose() * Eigen::Vector3d(0.0, 0.0, -1.0);
  for (int a = 0; a < 3; ++a) {
    z[L::kLinVelH + a] = static_cast<Scalar>(v_H[a]);
    z[L::kAngVelH + a] = static_cast<Scalar>(w_H[a]);
    z[L::kGravityB + a] = static_cast<Scalar>(g_B[a]);
  }
  for (int k = 0; k < kNumKeyBodies; ++k) {
    const Eigen::Vector3d p_WK = Kinematics::point_W(ws, key_link_[static_cast<size_t>(k)], key_[static_cast<size_t>(k)].p_L);
    const Eigen::Vector3d p_H = R_WH.transpose() * (p_WK - f.p_WR);
    for (int a = 0; a < 3; ++a) z[L::kKeyBodies + 3 * k + a] = static_cast<Scalar>(p_H[a]);
  }
}

template void AmpObservation::compute<float>(const AmpFrame&, FkResult&, float*) const;
template void AmpObservation::compute<double>(const AmpFrame&, FkResult&, double*) const;

}  // namespace motion
