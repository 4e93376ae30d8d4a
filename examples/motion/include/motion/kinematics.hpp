// motion/kinematics.hpp — forward kinematics, named points, CoM and lowest collision point of the
// G1 29-DoF tree, loaded from its URDF with urdfdom (floating base = the URDF root link, "pelvis").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "g1_common/joint_names.hpp"

namespace motion {

/// Number of actuated joints (Unitree motor order 0-28).
inline constexpr int kNumJoints = g1_common::kNumJoints;

/// Joint names in Unitree motor order (index = motor index), the shared table of
/// g1_common/joint_names.hpp. The URDF must contain all of them.
inline constexpr const std::array<const char*, kNumJoints>& kJointNames = g1_common::kJointNames;

/// Sole points in the ankle_roll link frame (the foot contact-sphere centres of the G1 URDF), in the
/// order of unirelo::StepSignals::p_WFc: left heel +y, heel −y, toe +y, toe −y, then the right foot.
extern const std::array<Eigen::Vector3d, 4> kSolePoints_A;

/// A collision primitive rigidly attached to a link. Meshes are not represented (the model is
/// expected to use primitives; mesh colliders are skipped and counted in Kinematics::num_skipped_meshes).
struct Collider {
  enum class Type { kSphere, kBox, kCylinder, kCapsule };
  Type type = Type::kSphere;
  int link = -1;                                       ///< link index.
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();  ///< geometry pose in the link frame.
  /// sphere: (r, 0, 0); box: half extents; cylinder / capsule: (r, half length of the straight
  /// part, 0), axis = geometry z.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

/// How to read the URDF's collision primitives.
struct KinematicsOptions {
  /// Treat <cylinder> as a capsule whose straight part has the cylinder's length (our G1 model's
  /// convention, examples/models/g1: Bullet simulates them as capsules). false: a true cylinder.
  bool cylinders_are_capsules = true;
};

/// Caller-owned FK output: the world pose of every link, indexed like Kinematics' links.
struct FkResult {
  std::vector<Eigen::Isometry3d> X_WL;
};

/// The kinematic tree. Immutable after construction; all queries are const and thread-safe.
class Kinematics {
 public:
  /// Parses a URDF file. @throws std::runtime_error naming the file if it cannot be parsed, a joint
  /// of kJointNames is missing or not revolute/continuous, or an unsupported joint type is moving.
  static Kinematics from_urdf_file(const std::string& path, const KinematicsOptions& options = {});
  /// Same from a URDF string; `source` names it in error messages.
  static Kinematics from_urdf_string(const std::string& xml, const std::string& source = "<string>",
                                     const KinematicsOptions& options = {});

  [[nodiscard]] int num_links() const { return static_cast<int>(links_.size()); }
  /// Link index by name, or −1 if absent.
  [[nodiscard]] int link_index(std::string_view name) const;
  /// Link index by name. @throws std::runtime_error if absent.
  [[nodiscard]] int require_link(std::string_view name) const;
  [[nodiscard]] const std::string& link_name(int i) const { return links_[static_cast<size_t>(i)].name; }
  [[nodiscard]] double link_mass(int i) const { return links_[static_cast<size_t>(i)].mass; }
  [[nodiscard]] const Eigen::Vector3d& link_com_L(int i) const { return links_[static_cast<size_t>(i)].com_L; }
  /// Parent link index (−1 for the root).
  [[nodiscard]] int parent(int i) const { return links_[static_cast<size_t>(i)].parent; }
  [[nodiscard]] double total_mass() const { return total_mass_; }
  /// URDF joint limits in motor order [rad].
  [[nodiscard]] const std::array<double, kNumJoints>& q_lower() const { return q_lower_; }
  [[nodiscard]] const std::array<double, kNumJoints>& q_upper() const { return q_upper_; }
  [[nodiscard]] const std::vector<Collider>& colliders() const { return colliders_; }
  [[nodiscard]] int num_skipped_meshes() const { return skipped_meshes_; }
  /// Indices of the left / right ankle_roll links.
  [[nodiscard]] int left_foot() const { return foot_[0]; }
  [[nodiscard]] int right_foot() const { return foot_[1]; }

  /// A result buffer sized for this model (allocate once, reuse).
  [[nodiscard]] FkResult make_result() const;

  /// Forward kinematics: X_WL of every link from the root pose (p_WR, q_WR: the root link's frame
  /// in world) and the joint angles q[0..28] in motor order. Allocation-free when `out` comes from
  /// make_result(). `q_WR` need not be normalized (it is normalized here).
  /// If `links` is non-null only links with links[i] != 0 are updated (the mask must contain the
  /// ancestors of every included link, see ancestor_mask); the others keep stale values.
  void forward(const Eigen::Vector3d& p_WR, const Eigen::Quaterniond& q_WR, const double* q,
               FkResult& out, const std::vector<char>* links = nullptr) const;
  /// The mask of `link_ids` and all their ancestors (for the partial forward()).
  [[nodiscard]] std::vector<char> ancestor_mask(const std::vector<int>& link_ids) const;

  /// World position of the point p_L fixed in link `link`.
  [[nodiscard]] static Eigen::Vector3d point_W(const FkResult& fk, int link, const Eigen::Vector3d& p_L) {
    return fk.X_WL[static_cast<size_t>(link)] * p_L;
  }
  /// The 8 sole points (kSolePoints_A on the left then the right ankle_roll link) in world.
  void sole_points_W(const FkResult& fk, std::array<Eigen::Vector3d, 8>& p_WFc) const;
  /// Whole-body centre of mass p_WC.
  [[nodiscard]] Eigen::Vector3d com_W(const FkResult& fk) const;

  /// Lowest point of the body along −n_W: min over all collision primitives (their support point
  /// in direction −n_W) and the sole points of n_Wᵀ p. Returns that minimum (a height along n_W
  /// relative to the world origin) and writes the point to `p_W_lowest` if non-null.
  /// `n_W` must be unit. With no collider the sole points alone are used.
  /// If `links` is non-null only the colliders of links with links[i] != 0 count, and the sole
  /// points of a foot only if its ankle_roll link is included (+inf if nothing counts).
  [[nodiscard]] double lowest_height(const FkResult& fk, const Eigen::Vector3d& n_W,
                                     Eigen::Vector3d* p_W_lowest = nullptr,
                                     const std::vector<char>* links = nullptr) const;

 private:
  struct Link {
    std::string name;
    int parent = -1;
    int motor = -1;                                        ///< motor index of the joint to the parent, −1 if fixed.
    Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< joint frame in the parent link frame.
    Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();     ///< unit rotation axis in the joint frame.
    double mass = 0.0;
    Eigen::Vector3d com_L = Eigen::Vector3d::Zero();
  };
  std::vector<Link> links_;  ///< topological order: parent index < child index; links_[0] is the root.
  std::vector<Collider> colliders_;
  std::array<double, kNumJoints> q_lower_{};
  std::array<double, kNumJoints> q_upper_{};
  std::array<int, 2> foot_{{-1, -1}};
  double total_mass_ = 0.0;
  int skipped_meshes_ = 0;
};

}  // namespace motion
