// mass_frame.hpp (private) — a body's mass frame for Bullet: at the COM, along the principal axes.
#pragma once

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "model.hpp"

namespace g1sim::detail {

// Bullet's frame of a body is its mass frame M: at the COM, along the principal axes of its
// (armature-augmented) inertia, since Bullet needs a diagonal inertia. X_LM maps M to link coordinates.
struct MassFrame {
  Eigen::Isometry3d X_LM = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_ML = Eigen::Isometry3d::Identity();
  Eigen::Vector3d principal = Eigen::Vector3d::Zero();
};

inline MassFrame principal_frame(const BodyDesc& b, double armature) {
  const Eigen::Matrix3d I = b.inertia + armature * b.axis * b.axis.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  MassFrame f;
  f.X_LM.linear() = R;
  f.X_LM.translation() = b.com;
  f.X_ML = f.X_LM.inverse();
  f.principal = es.eigenvalues();
  return f;
}

}  // namespace g1sim::detail
