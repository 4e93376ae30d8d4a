// model.hpp (private) — the G1 model as loaded from the URDF, independent of Bullet: rigid bodies
// after merging fixed children, their collision primitives and named frames (sites).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

#include "g1sim/g1sim.hpp"

namespace g1sim::detail {

struct ShapeDesc {
  enum class Kind { kSphere, kBox, kCapsule } kind = Kind::kSphere;
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();  ///< shape pose in its body's link frame.
  Eigen::Vector3d dims = Eigen::Vector3d::Zero();  ///< sphere: (r); box: half extents; capsule: (r, half straight length) along local z.
};

struct BodyDesc {
  std::string name;
  int parent = -1;                 ///< body index of the parent (-1 for the floating base).
  std::string joint_name;
  Eigen::Isometry3d X_PL = Eigen::Isometry3d::Identity();  ///< parent link frame → this link frame at q = 0.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          ///< joint axis in this link frame (unit).
  double lower = 0, upper = 0, effort = 0, velocity = 0;
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();            ///< in the link frame.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();        ///< about the COM, link axes.
  std::vector<ShapeDesc> shapes;
};

struct FrameDesc {
  std::string name;
  int body = 0;
  Eigen::Vector3d p_L = Eigen::Vector3d::Zero();
};

/// Body 0 is the pelvis (floating base); body i + 1 is the child of motor joint i.
struct ModelDesc {
  std::vector<BodyDesc> bodies;
  std::vector<FrameDesc> frames;
  double total_mass = 0;
  [[nodiscard]] int body_index(const std::string& name) const;   ///< throws if absent.
  [[nodiscard]] const FrameDesc& frame(const std::string& name) const;  ///< throws if absent.
};

/// Parses the URDF and checks it against the G1 motor order.
/// @throws std::runtime_error naming the offending element (link/joint and attribute).
ModelDesc load_model(const std::string& path);

}  // namespace g1sim::detail
