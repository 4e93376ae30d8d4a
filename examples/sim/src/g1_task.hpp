// g1_task.hpp (private) — the G1 task of one environment, written only against the physics
// interface (g1sim/physics.hpp): resets and domain randomization, action → PD torques, pushes and
// the assistive wrench, signal extraction, the fall rule, the delayed and noisy observation.
#pragma once

#include <array>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "g1sim/physics.hpp"
#include "model.hpp"
#include "unirelo/metrics.hpp"

namespace g1sim::detail {

/// What the tasks of one VecEnv share: the config, the model and the named points and body groups
/// derived from it. Immutable after construction (except `timing`, set between steps).
struct TaskModel {
  TaskModel(const SimConfig& config, const ModelDesc& model);

  const SimConfig& cfg;
  const ModelDesc& model;
  JointArray q_default = default_pose();
  JointArray soft_lower{}, soft_upper{}, effort{};
  // Named points: (body, position in the body's link frame L).
  std::array<std::pair<int, Eigen::Vector3d>, kNumSites> sites{};
  std::array<std::pair<int, Eigen::Vector3d>, 8> corners{};
  // The collision sphere each sole corner is the bottom of (centre in the foot's link frame, radius;
  // radius 0: no such sphere, the corner is its site). A tilted foot touches the ground with its
  // spheres' lowest points, not with the corner sites: at 45° the site of a touching sphere is
  // r (1 − cos 45°) = 4.4 mm above the ground for the G1's 15 mm spheres.
  std::array<Eigen::Vector3d, 8> corner_sphere_center{};
  std::array<double, 8> corner_sphere_radius{};
  std::array<std::pair<int, Eigen::Vector3d>, kNumKeyBodies> keys{};
  std::array<int, kNumBodies> site_of_body{};         // -1: belongs to no site group
  std::array<bool, kNumBodies> desired_contact{};     // feet and hands
  int torso_body = 0, left_foot_body = 0, right_foot_body = 0, assist_body = 0;
  double head_split_z = 0.32;  // torso-frame z above which a torso contact is a head contact
  unirelo::UprightCondition<double> fall_rule{};  // EnvSignals::fallen: h < h_fall or o < o_fall
  bool timing = false;
};

/// How reset() poses the robot.
struct Pose {
  const FallenTemplate* psi = nullptr;  ///< a template (re-expressed on the target terrain) ...
  double lift = 0;                      ///< ... raised this far above touching;
  const RobotState* state = nullptr;    ///< or exactly this state (psi ignored) ...
  bool place_on_ground = false;         ///< ... shifted to touch the surface;
};                                      ///< neither: standing.

class G1Task {
 public:
  G1Task(const TaskModel& model, std::unique_ptr<PhysicsWorld> world, int index);

  /// Terrain, domain randomization, pose, signals; fills the observation column `obs` (VecEnv::obs_dim() rows).
  void reset(const ResetSpec& spec, const Pose& pose, float* obs);
  /// One control step; false on a non-finite action or a non-finite or runaway state (blow-up).
  template <typename T>
  bool step(const T* action, const Wrench* assist, float* obs);

  void set_gain_scale(double kp_scale, double kd_scale);
  [[nodiscard]] const EnvSignals& signals() const noexcept { return sig_; }
  [[nodiscard]] EnvSignals& signals() noexcept { return sig_; }
  [[nodiscard]] const TerrainGeometry& terrain() const noexcept { return terrain_; }
  [[nodiscard]] PhysicsWorld& world() noexcept { return *world_; }
  [[nodiscard]] const PhysicsWorld& world() const noexcept { return *world_; }
  [[nodiscard]] double physics_seconds() const noexcept { return t_phys_; }
  [[nodiscard]] double signals_seconds() const noexcept { return t_sig_; }

 private:
  void set_terrain(unirelo::Terrain xi, bool regenerate);
  void place(const JointArray& q, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& v_WM0, const Eigen::Vector3d& w,
             double lift);
  void set_state(const RobotState& x, bool place_on_ground);
  [[nodiscard]] double lowest_clearance() const;
  void clear_accumulators();
  void accumulate_contacts();
  void extract();
  void make_frame(std::array<float, kFrameDim>& f) const;
  void push_observation(float* obs, bool fill);

  const TaskModel& M_;
  std::unique_ptr<PhysicsWorld> world_;
  int index_;
  TerrainGeometry terrain_;
  std::mt19937_64 rng_;
  std::uint64_t reset_count_ = 0;
  JointArray damping_{};
  JointArray kp_{}, kd_{};  // SimConfig::gains scaled by set_gain_scale
  double next_push_ = 1e30;
  std::vector<std::array<float, kFrameDim>> clean_frames_;  // ring for the communication delay
  // Contact accumulators over the substeps of a control step, per body; the torso link is split
  // into [torso, head].
  std::array<Eigen::Vector3d, kNumBodies> force_acc_{};
  std::array<bool, kNumBodies> contact_{};
  std::array<Eigen::Vector3d, 2> head_torso_force_{};
  std::array<bool, 2> head_torso_contact_{};
  BodyStates bodies_;
  double t_phys_ = 0, t_sig_ = 0;
  EnvSignals sig_;
};

}  // namespace g1sim::detail
