// g1sim/physics.hpp — the thin physics interface the G1 task (observations, actions → PD torques,
// domain randomization, signals) is written against: one simulated world per environment holding
// the G1 and its terrain. The Bullet implementation is src/bullet_physics.*; another engine
// implements PhysicsWorld and PhysicsBackend and nothing else (docs/simulation.md).
//
// Frames (docs/conventions.md): W world, B pelvis link frame, L_i the link frame of body i (at its
// joint, URDF axes), M_i the mass frame of body i (origin at its COM). Bodies are numbered 0 =
// pelvis, j + 1 = child of motor joint j.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <vector>

#include "g1sim/g1sim.hpp"

namespace g1sim {

inline constexpr int kNumBodies = kNumJoints + 1;

/// Contact detection distance d_c [m]: PhysicsWorld::contacts() reports the robot–terrain points
/// whose signed gap is ≤ d_c (gap < 0: penetrating). Bullet filters its manifold points by it;
/// MuJoCo gets it as every geom's margin (and gap, so only penetrating points carry force).
inline constexpr double kContactDistance = 0.005;

/// The ground of one environment: terrain class and, on gravel, the heightfield. Owned by the task
/// (which samples the heights) and realised as collision geometry by the physics world, so both
/// see the same surface. Pure geometry: every query is a const, allocation-free function.
class TerrainGeometry {
 public:
  static constexpr int kGridN = 201;          ///< heightfield vertices per side (16 m square).
  static constexpr double kCell = 0.08;       ///< vertex spacing [m].
  static constexpr double kApronDrop = 0.005; ///< apron plane this far below the lowest gravel height [m].

  /// slope_scale (SimConfig::slope_scale, a training aid) builds the slopes at that share of their
  /// angle; 1 = the terrain classes' 10° / 15°.
  explicit TerrainGeometry(double gravel_amplitude = 0.02, double slope_scale = 1.0)
      : amplitude_(gravel_amplitude), slope_scale_(slope_scale) {}

  /// Switches the class; returns true if it changed (or none was set). Switching to gravel sets a
  /// zero field of kGridN² heights; the storage then stays put until the class changes again (the
  /// physics world may keep a pointer to it).
  bool set_kind(unirelo::Terrain xi);
  [[nodiscard]] unirelo::Terrain kind() const noexcept { return kind_; }
  [[nodiscard]] double amplitude() const noexcept { return amplitude_; }
  /// The built slope angle [rad]: g1sim::slope_angle(kind()) · slope_scale (0 on flat and gravel).
  [[nodiscard]] double slope_angle() const noexcept;
  /// Gravel heights, row-major (y rows, x columns), vertex (i, j) at ((i − (n−1)/2) c, (j − (n−1)/2) c).
  [[nodiscard]] std::vector<double>& heights() noexcept { return heights_; }
  [[nodiscard]] const std::vector<double>& heights() const noexcept { return heights_; }

  /// Terrain frame T: z_T = n_W (W rotated about y on slopes; identity on flat and gravel).
  [[nodiscard]] Eigen::Matrix3d R_WT() const;
  /// Surface height z(x, y); on gravel Bullet's triangulation of each cell (diagonal from (i, j+1)
  /// to (i+1, j)); outside the field the apron plane.
  [[nodiscard]] double height(double x, double y) const;
  /// Surface normal at (x, y) (gravel: the facet's normal by central differences).
  [[nodiscard]] Eigen::Vector3d normal(double x, double y) const;
  /// Normal of the least-squares plane through the heightfield vertices in the rectangle spanned by
  /// the points a and b, padded by 0.15 m (planes: the exact normal).
  [[nodiscard]] Eigen::Vector3d local_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

 private:
  unirelo::Terrain kind_ = unirelo::Terrain::kFlat;
  bool has_kind_ = false;
  double amplitude_;
  double slope_scale_ = 1.0;
  std::vector<double> heights_;
};

/// One robot–terrain contact point after a physics step: the force the terrain exerts on the robot
/// (normal and friction, averaged over the step) and where.
struct ContactPoint {
  int body = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
};

/// Kinematics of every body, world frame.
struct BodyStates {
  std::array<Eigen::Isometry3d, kNumBodies> X_WL;  ///< link frame L_i (X_WL[0] is X_WB).
  std::array<Eigen::Vector3d, kNumBodies> p_WM;    ///< COM of body i (origin of M_i).
  std::array<Eigen::Vector3d, kNumBodies> v_WM;    ///< velocity of that COM.
  std::array<Eigen::Vector3d, kNumBodies> w_WL;    ///< angular velocity of body i.
  std::array<double, kNumBodies> mass{};           ///< mass in use (randomized) [kg].
};

/// One environment's world. Not thread-safe; different worlds are independent. Every call is
/// deterministic: the same calls on the same world give bitwise the same results.
class PhysicsWorld {
 public:
  virtual ~PhysicsWorld() = default;

  // --- terrain -------------------------------------------------------------------------------
  /// (Re)builds the terrain collision geometry after terrain.set_kind() reported a change; the
  /// geometry must outlive the world (heights may be read in place, also after they are resampled).
  virtual void set_terrain(const TerrainGeometry& terrain) = 0;
  /// The gravel heights were resampled in place (after set_terrain or at a reset). Engines that read
  /// the heights in place (Bullet) ignore it; engines that copy them (MuJoCo) copy them again.
  virtual void terrain_heights_changed(const TerrainGeometry& /*terrain*/) {}
  virtual void set_friction(double mu) = 0;  ///< terrain friction coefficient (the robot's is 1).

  // --- randomization hooks --------------------------------------------------------------------
  /// Body mass [kg]; its rotational inertia becomes inertia_scale × the model's.
  virtual void set_body_mass(int body, double mass, double inertia_scale) = 0;

  // --- state -------------------------------------------------------------------------------------
  virtual void set_joint_state(const JointArray& q, const JointArray& qd) = 0;
  virtual void set_joint_velocity(int joint, double qd) = 0;
  /// Pelvis pose; updates the kinematics of every body (link_pose is valid afterwards).
  virtual void set_base_pose(const Eigen::Isometry3d& X_WB) = 0;
  /// Velocity of the pelvis COM and the pelvis angular velocity (world).
  virtual void set_base_velocity(const Eigen::Vector3d& v_WM0, const Eigen::Vector3d& w_WB) = 0;
  /// Adds dv_W to the pelvis (COM) velocity (a push).
  virtual void add_base_velocity(const Eigen::Vector3d& dv_W) = 0;
  /// Forgets contact state carried between steps (after a state was set).
  virtual void clear_contacts() = 0;

  // --- stepping ----------------------------------------------------------------------------------
  /// One physics step of the configured dt under joint torques tau and, if wrench is not null, an
  /// external world-frame wrench at the COM of body wrench_body; gravity (0, 0, −9.81); joint limits.
  virtual void step(const JointArray& tau, const Wrench* wrench, int wrench_body) = 0;

  // --- reading -----------------------------------------------------------------------------------
  virtual void joint_state(JointArray& q, JointArray& qd) const = 0;
  [[nodiscard]] virtual Eigen::Isometry3d link_pose(int body) const = 0;
  virtual void read_bodies(BodyStates& out) const = 0;
  /// Robot–terrain contact points of the last step (within kContactDistance, 5 mm, of touching).
  [[nodiscard]] virtual const std::vector<ContactPoint>& contacts() const = 0;
  /// The engine found a non-finite or runaway state during the last step (MuJoCo's mj_check*
  /// warnings, after which MuJoCo resets its state on its own); the task then ends the episode as a
  /// blow-up. Engines without such checks return false (the task's own finiteness test remains).
  [[nodiscard]] virtual bool diverged() const { return false; }
  /// Engine-specific solver counters (zero where not applicable).
  [[nodiscard]] virtual VecEnv::ContactRowStats contact_row_stats() const { return {}; }
};

/// Makes the worlds of one VecEnv (holds what the worlds share, e.g. the converted model).
class PhysicsBackend {
 public:
  virtual ~PhysicsBackend() = default;
  /// A world with the robot (masses nominal) and no terrain yet.
  [[nodiscard]] virtual std::unique_ptr<PhysicsWorld> make_world() const = 0;
};

}  // namespace g1sim
