// vec_env.cpp — per-env Bullet worlds (float64 build), terrains, PD control, signals, observations.
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>

#include "g1sim/g1sim.hpp"
#include "bt_eigen.hpp"
#include "contact_solver.hpp"
#include "model.hpp"

#ifndef BT_USE_DOUBLE_PRECISION
#error "g1sim is built against the float64 Bullet (pkg-config bullet-float64)"
#endif

namespace g1sim {

using detail::bt;
using detail::eig;
using detail::ModelDesc;
using detail::ShapeDesc;

double slope_angle(unirelo::Terrain xi) noexcept {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  switch (xi) {
    case unirelo::Terrain::kSlope10: return 10 * kDeg;
    case unirelo::Terrain::kSlope15: return 15 * kDeg;
    default: return 0;
  }
}

JointArray standing_pose(unirelo::Terrain xi, double yaw) {
  JointArray q = default_pose();
  const double th = slope_angle(xi);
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

namespace {


std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Terrain frame: z_T = n_W.
Eigen::Matrix3d R_WT(unirelo::Terrain xi) {
  return Eigen::AngleAxisd(-slope_angle(xi), Eigen::Vector3d::UnitY()).toRotationMatrix();
}

constexpr int kGroupRobot = 2, kGroupTerrain = 1;
constexpr double kApronDrop = 0.005;  // apron plane this far below the lowest gravel height

// Bullet link frame F of a body: at its COM, along the principal axes of its (armature-augmented)
// inertia. X_LF maps F coordinates to link coordinates.
struct BodyFrame {
  Eigen::Isometry3d X_LF = Eigen::Isometry3d::Identity();
  Eigen::Vector3d principal = Eigen::Vector3d::Zero();
};

BodyFrame principal_frame(const detail::BodyDesc& b, double armature) {
  Eigen::Matrix3d I = b.inertia + armature * b.axis * b.axis.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  // Prefer the frame closest to the link axes (keeps the Bullet frames readable).
  BodyFrame f;
  f.X_LF.linear() = R;
  f.X_LF.translation() = b.com;
  f.principal = es.eigenvalues();
  return f;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
struct Env {
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  detail::FactoredContactSolver* factored = nullptr;  // == solver when SimConfig::factored_contacts
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;  // index = body (nullptr if none)
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::array<bool, kNumJoints> limit_active{};  // limit constraint currently in the world

  unirelo::Terrain terrain = unirelo::Terrain::kFlat;
  bool has_terrain = false;
  std::unique_ptr<btCollisionShape> terrain_shape;
  std::unique_ptr<btCollisionObject> terrain_obj;
  std::unique_ptr<btCollisionShape> apron_shape;  // gravel only: plane z = -A around/below the field
  std::unique_ptr<btCollisionObject> apron_obj;
  std::vector<double> heights;  // gravel heightfield, row-major (y rows, x columns)

  std::mt19937_64 rng;
  std::uint64_t reset_count = 0;
  JointArray damping{};
  JointArray q_target{};
  JointArray kp{}, kd{};  // PD gains in use: SimConfig::gains scaled by VecEnv::set_gain_scale
  std::array<double, kNumJoints + 1> mass_scale{};
  double added_mass = 0;
  double next_push = 1e30;
  std::vector<std::array<float, kFrameDim>> clean_frames;  // ring for the communication delay
  std::array<Eigen::Vector3d, kNumJoints + 1> force_acc{};
  std::array<Eigen::Vector3d, 2> head_torso_force{};  // torso link split: [torso, head]
  std::array<bool, kNumJoints + 1> contact{};
  std::array<bool, 2> head_torso_contact{};
  double t_phys = 0, t_sig = 0;
  EnvSignals sig;

  ~Env() {
    if (world) {
      for (std::size_t j = 0; j < limits.size(); ++j)
        if (limit_active[j]) world->removeMultiBodyConstraint(limits[j].get());
      if (mb) world->removeMultiBody(mb.get());
      for (auto& c : colliders)
        if (c) world->removeCollisionObject(c.get());
      if (terrain_obj) world->removeCollisionObject(terrain_obj.get());
      if (apron_obj) world->removeCollisionObject(apron_obj.get());
    }
    limits.clear();
    colliders.clear();
    mb.reset();
    terrain_obj.reset();
    apron_obj.reset();
    world.reset();
  }
};

struct VecEnv::Impl {
  SimConfig cfg;
  ModelDesc model;
  std::vector<BodyFrame> frames;  // per body
  TemplateSet templates;
  std::vector<std::unique_ptr<Env>> envs;
  std::vector<float> obs;
  std::vector<float> critic;  // kCriticObsDim x N, filled on demand
  bool critic_stale = true;
  std::unique_ptr<tbb::task_arena> arena;
  int blowups = 0;
  bool timing = false;
  JointArray q_default = default_pose();
  JointArray q_lower{}, q_upper{}, soft_lower{}, soft_upper{}, effort{};
  // Named points (body, position in link frame).
  std::array<std::pair<int, Eigen::Vector3d>, kNumSites> sites{};
  std::array<std::pair<int, Eigen::Vector3d>, 8> corners{};
  std::array<std::pair<int, Eigen::Vector3d>, kNumKeyBodies> keys{};
  std::array<int, kNumSites> site_of_body_default{};
  std::array<int, kNumJoints + 1> site_of_body{};  // -1: belongs to no site group
  std::array<bool, kNumJoints + 1> desired_contact{};  // feet and hands
  int torso_body = 0, left_foot_body = 0, right_foot_body = 0, assist_body = 0;
  double head_split_z = 0.32;  // torso-frame z above which a torso contact is a head contact
  // gravel grid
  int hf_n = 201;
  double hf_cell = 0.08;

  // --- construction -----------------------------------------------------------------------
  void build_env(Env& e, int index);
  void set_terrain(Env& e, unirelo::Terrain xi, bool regenerate);
  // --- terrain queries ----------------------------------------------------------------------
  double height(const Env& e, double x, double y) const;
  Eigen::Vector3d normal_at(const Env& e, double x, double y) const;
  Eigen::Vector3d local_normal(const Env& e, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // --- state -----------------------------------------------------------------------------------
  void reset_env(Env& e, int index, const ResetSpec& spec, const FallenTemplate* psi, double lift,
                 const RobotState* x = nullptr, bool place_on_ground = false);
  void place(Env& e, const JointArray& q, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& v, const Eigen::Vector3d& w,
             double lift);
  void set_state(Env& e, const RobotState& x, bool place_on_ground);
  double lowest_clearance(const Env& e) const;
  void fill_critic();
  void forward(Env& e);
  void clear_contacts(Env& e);
  template <typename T>
  bool control_step(Env& e, int index, const T* action, const Wrench* assist);
  void accumulate_contacts(Env& e);
  void update_limits(Env& e);
  void extract(Env& e);
  void make_frame(const Env& e, std::array<float, kFrameDim>& f) const;
  void push_observation(Env& e, int index, bool fill);
  Eigen::Isometry3d link_pose(const Env& e, int body) const;
  template <typename T>
  void step_all(const T* actions, const Wrench* assist);
};

// ---------------------------------------------------------------------------------------------
void VecEnv::Impl::build_env(Env& e, int index) {
  e.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  e.dispatcher = std::make_unique<btCollisionDispatcher>(e.collision_config.get());
  e.broadphase = std::make_unique<btDbvtBroadphase>();
  if (cfg.factored_contacts) {
    auto solver = std::make_unique<detail::FactoredContactSolver>();
    solver->set_check(cfg.check_contact_rows);
    e.factored = solver.get();
    e.solver = std::move(solver);
  } else {
    e.solver = std::make_unique<btMultiBodyConstraintSolver>();
  }
  e.world = std::make_unique<btMultiBodyDynamicsWorld>(e.dispatcher.get(), e.broadphase.get(), e.solver.get(),
                                                       e.collision_config.get());
  e.world->setGravity(btVector3(0, 0, -9.81));
  e.world->getSolverInfo().m_numIterations = cfg.solver_iterations;
  // Warm-start the joint-limit rows from the previous step's impulses as Bullet already does for
  // contacts: with it 5 iterations hold the limits as well as 10 did without (docs/simulation.md).
  if (cfg.articulated_warmstart) e.world->getSolverInfo().m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;
  // Without split impulse the reported velocities are the ones that move the bodies (with split
  // impulse a body pressed into the ground can report a steady non-zero velocity while not moving).
  e.world->getSolverInfo().m_splitImpulse = cfg.split_impulse;
  e.world->getDispatchInfo().m_deterministicOverlappingPairs = true;

  const auto& B = model.bodies;
  const auto& F0 = frames[0];
  e.mb = std::make_unique<btMultiBody>(kNumJoints, B[0].mass, bt(F0.principal), false, false);
  for (int j = 0; j < kNumJoints; ++j) {
    const auto& b = B[static_cast<std::size_t>(j + 1)];
    const auto& fc = frames[static_cast<std::size_t>(j + 1)];
    const auto& fp = frames[static_cast<std::size_t>(b.parent)];
    const Eigen::Matrix3d Rp = fp.X_LF.linear(), Rc = fc.X_LF.linear();
    const Eigen::Matrix3d R_FcFp = (Rp.transpose() * b.X_PL.linear() * Rc).transpose();
    const Eigen::Vector3d axis_F = Rc.transpose() * b.axis;
    const Eigen::Vector3d d = Rp.transpose() * (b.X_PL.translation() - fp.X_LF.translation());
    const Eigen::Vector3d ev = Rc.transpose() * fc.X_LF.translation();
    e.mb->setupRevolute(j, b.mass, bt(fc.principal), b.parent - 1, bt(Eigen::Quaterniond(R_FcFp).normalized()),
                        bt(axis_F), bt(d), bt(ev), true);
  }
  e.mb->finalizeMultiDof();
  e.mb->setLinearDamping(0);
  e.mb->setAngularDamping(0);
  e.mb->setUseGyroTerm(true);
  e.mb->setHasSelfCollision(false);
  e.mb->setCanSleep(false);
  e.mb->setMaxCoordinateVelocity(100);
  e.world->addMultiBody(e.mb.get(), kGroupRobot, kGroupTerrain);

  e.colliders.resize(B.size());
  for (std::size_t bi = 0; bi < B.size(); ++bi) {
    // No dynamic AABB tree: with at most a few children per link a linear pass is cheaper.
    auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(B[bi].shapes.size()));
    const Eigen::Isometry3d X_FL = frames[bi].X_LF.inverse();
    for (const auto& s : B[bi].shapes) {
      std::unique_ptr<btCollisionShape> child;
      switch (s.kind) {
        case ShapeDesc::Kind::kSphere: child = std::make_unique<btSphereShape>(s.dims.x()); break;
        case ShapeDesc::Kind::kBox: child = std::make_unique<btBoxShape>(bt(s.dims)); break;
        case ShapeDesc::Kind::kCapsule: child = std::make_unique<btCapsuleShapeZ>(s.dims.x(), 2 * s.dims.y()); break;
      }
      compound->addChildShape(bt(Eigen::Isometry3d(X_FL * s.X_LS)), child.get());
      e.shapes.push_back(std::move(child));
    }
    auto col = std::make_unique<btMultiBodyLinkCollider>(e.mb.get(), static_cast<int>(bi) - 1);
    col->setCollisionShape(compound.get());
    col->setFriction(1.0);
    col->setRestitution(0.0);
    col->setActivationState(DISABLE_DEACTIVATION);  // otherwise Bullet's islands freeze a resting robot
    e.shapes.push_back(std::move(compound));
    // Every link gets a collider: Bullet assigns a multibody constraint to the island of its link's
    // collider and silently drops it when there is none (the waist-roll limit did not act). Links
    // without shapes get an empty compound that collides with nothing (mask 0).
    e.world->addCollisionObject(col.get(), kGroupRobot, B[bi].shapes.empty() ? 0 : kGroupTerrain);
    if (bi == 0) e.mb->setBaseCollider(col.get());
    else e.mb->getLink(static_cast<int>(bi) - 1).m_collider = col.get();
    e.colliders[bi] = std::move(col);
  }
  for (int j = 0; j < kNumJoints; ++j) {
    auto lim = std::make_unique<btMultiBodyJointLimitConstraint>(e.mb.get(), j, q_lower[static_cast<std::size_t>(j)],
                                                                q_upper[static_cast<std::size_t>(j)]);
    e.limits.push_back(std::move(lim));
  }
  e.clean_frames.resize(static_cast<std::size_t>(std::max(0, cfg.dr.max_delay_steps)) + 1);
  e.sig.lib.num_joints = kNumJoints;
  e.sig.lib.q = e.sig.q.data();
  e.sig.lib.qd = e.sig.qd.data();
  e.sig.lib.tau = e.sig.tau.data();
  e.sig.lib.action = e.sig.action.data();
  e.sig.lib.prev_action = e.sig.prev_action.data();
  e.sig.lib.q_lower = e.sig.q_lower.data();
  e.sig.lib.q_upper = e.sig.q_upper.data();
  e.sig.q_lower = soft_lower;
  e.sig.q_upper = soft_upper;
  e.kp = cfg.gains.kp;
  e.kd = cfg.gains.kd;
  e.rng.seed(splitmix(cfg.seed ^ splitmix(static_cast<std::uint64_t>(index) + 1)));
}

void VecEnv::Impl::set_terrain(Env& e, unirelo::Terrain xi, bool regenerate) {
  const bool changed = !e.has_terrain || e.terrain != xi;
  if (changed) {
    if (e.terrain_obj) e.world->removeCollisionObject(e.terrain_obj.get());
    if (e.apron_obj) e.world->removeCollisionObject(e.apron_obj.get());
    e.terrain_obj.reset();
    e.terrain_shape.reset();
    e.apron_obj.reset();
    e.apron_shape.reset();
    if (xi == unirelo::Terrain::kGravel) {
      e.heights.assign(static_cast<std::size_t>(hf_n * hf_n), 0.0);
      regenerate = true;
      const double A = cfg.dr.gravel_amplitude;
      auto hf = std::make_unique<btHeightfieldTerrainShape>(hf_n, hf_n, e.heights.data(), -A, A, 2, false);
      hf->setLocalScaling(btVector3(hf_cell, hf_cell, 1.0));
      e.terrain_shape = std::move(hf);
    } else {
      const double th = slope_angle(xi);
      e.terrain_shape = std::make_unique<btStaticPlaneShape>(btVector3(-std::sin(th), 0, std::cos(th)), 0);
    }
    e.terrain_obj = std::make_unique<btCollisionObject>();
    e.terrain_obj->setCollisionShape(e.terrain_shape.get());
    e.terrain_obj->setWorldTransform(btTransform::getIdentity());
    e.terrain_obj->setRestitution(0);
    e.world->addCollisionObject(e.terrain_obj.get(), kGroupTerrain, kGroupRobot);
    if (xi == unirelo::Terrain::kGravel) {
      // Beyond the 16 m field a robot would fall into the void: a plane at the lowest gravel height
      // continues the ground 5 mm below the lowest possible gravel height (inside the field it never
      // carries anything).
      e.apron_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), -cfg.dr.gravel_amplitude - kApronDrop);
      e.apron_obj = std::make_unique<btCollisionObject>();
      e.apron_obj->setCollisionShape(e.apron_shape.get());
      e.apron_obj->setWorldTransform(btTransform::getIdentity());
      e.apron_obj->setRestitution(0);
      e.world->addCollisionObject(e.apron_obj.get(), kGroupTerrain, kGroupRobot);
    }
    e.terrain = xi;
    e.has_terrain = true;
  }
  if (xi == unirelo::Terrain::kGravel && regenerate) {
    std::uniform_real_distribution<double> U(-cfg.dr.gravel_amplitude, cfg.dr.gravel_amplitude);
    for (auto& h : e.heights) h = U(e.rng);
  }
}

double VecEnv::Impl::height(const Env& e, double x, double y) const {
  switch (e.terrain) {
    case unirelo::Terrain::kFlat: return 0;
    case unirelo::Terrain::kSlope10:
    case unirelo::Terrain::kSlope15: return std::tan(slope_angle(e.terrain)) * x;
    case unirelo::Terrain::kGravel: break;
  }
  // Bullet's default split of each cell (no flip/diamond/zigzag): triangles (i,j)-(i,j+1)-(i+1,j) and
  // (i+1,j)-(i,j+1)-(i+1,j+1), i.e. the diagonal runs from (i,j+1) to (i+1,j).
  const double half = 0.5 * (hf_n - 1);
  double gx = x / hf_cell + half, gy = y / hf_cell + half;
  if (!(gx >= 0 && gy >= 0 && gx <= hf_n - 1 && gy <= hf_n - 1)) return -cfg.dr.gravel_amplitude - kApronDrop;
  gx = std::min(gx, hf_n - 1.000001);
  gy = std::min(gy, hf_n - 1.000001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const double u = gx - i, v = gy - j;
  auto H = [&](int a, int b) { return e.heights[static_cast<std::size_t>(b * hf_n + a)]; };
  const double h00 = H(i, j), h10 = H(i + 1, j), h01 = H(i, j + 1), h11 = H(i + 1, j + 1);
  if (u + v <= 1) return h00 + u * (h10 - h00) + v * (h01 - h00);
  return h11 + (1 - u) * (h01 - h11) + (1 - v) * (h10 - h11);
}

Eigen::Vector3d VecEnv::Impl::normal_at(const Env& e, double x, double y) const {
  if (e.terrain != unirelo::Terrain::kGravel) return R_WT(e.terrain).col(2);
  const double s = 1e-4;
  const double hx = (height(e, x + s, y) - height(e, x - s, y)) / (2 * s);
  const double hy = (height(e, x, y + s) - height(e, x, y - s)) / (2 * s);
  return Eigen::Vector3d(-hx, -hy, 1).normalized();
}

// Least-squares plane z = αx + βy + γ through the heightfield vertices in the rectangle spanned by
// the two feet, padded by 0.15 m. Planes: the exact normal.
Eigen::Vector3d VecEnv::Impl::local_normal(const Env& e, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (e.terrain != unirelo::Terrain::kGravel) return R_WT(e.terrain).col(2);
  const double pad = 0.15, half = 0.5 * (hf_n - 1);
  const int i0 = std::max(0, static_cast<int>(std::floor((std::min(a.x(), b.x()) - pad) / hf_cell + half)));
  const int i1 = std::min(hf_n - 1, static_cast<int>(std::ceil((std::max(a.x(), b.x()) + pad) / hf_cell + half)));
  const int j0 = std::max(0, static_cast<int>(std::floor((std::min(a.y(), b.y()) - pad) / hf_cell + half)));
  const int j1 = std::min(hf_n - 1, static_cast<int>(std::ceil((std::max(a.y(), b.y()) + pad) / hf_cell + half)));
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atz = Eigen::Vector3d::Zero();
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const Eigen::Vector3d r((i - half) * hf_cell, (j - half) * hf_cell, 1.0);
      AtA += r * r.transpose();
      Atz += r * e.heights[static_cast<std::size_t>(j * hf_n + i)];
    }
  if ((i1 - i0 + 1) * (j1 - j0 + 1) < 3 || std::abs(AtA.determinant()) < 1e-12) return Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d c = AtA.ldlt().solve(Atz);
  return Eigen::Vector3d(-c.x(), -c.y(), 1).normalized();
}

Eigen::Isometry3d VecEnv::Impl::link_pose(const Env& e, int body) const {
  const btTransform T = body == 0 ? e.mb->getBaseWorldTransform() : e.mb->getLink(body - 1).m_cachedWorldTransform;
  return eig(T) * frames[static_cast<std::size_t>(body)].X_LF.inverse();
}

void VecEnv::Impl::forward(Env& e) {
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> lo;
  e.mb->forwardKinematics(w2l, lo);
  e.mb->updateCollisionObjectWorldTransforms(w2l, lo);
}

void VecEnv::Impl::clear_contacts(Env& e) {
  auto* cache = e.world->getBroadphase()->getOverlappingPairCache();
  for (auto& c : e.colliders)
    if (c && c->getBroadphaseHandle()) cache->cleanProxyFromPairs(c->getBroadphaseHandle(), e.dispatcher.get());
}

void VecEnv::Impl::place(Env& e, const JointArray& q, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& v,
                         const Eigen::Vector3d& w, double lift) {
  for (int j = 0; j < kNumJoints; ++j) {
    e.mb->setJointPos(j, q[static_cast<std::size_t>(j)]);
    e.mb->setJointVel(j, 0);
  }
  Eigen::Isometry3d X_WL = Eigen::Isometry3d::Identity();
  X_WL.linear() = R_WB;
  X_WL.translation() = Eigen::Vector3d(0, 0, 1.5);
  e.mb->setBaseWorldTransform(bt(Eigen::Isometry3d(X_WL * frames[0].X_LF)));
  forward(e);
  const double shift = -lowest_clearance(e) + 0.0005 + lift;
  X_WL.translation().z() += shift;
  e.mb->setBaseWorldTransform(bt(Eigen::Isometry3d(X_WL * frames[0].X_LF)));
  e.mb->setBaseVel(bt(v));
  e.mb->setBaseOmega(bt(w));
  forward(e);
  clear_contacts(e);
}

// Lowest point of every collision primitive, measured vertically from the surface (the robot is
// then shifted vertically so that point touches, 0.5 mm clearance). Sphere/capsule caps use the
// terrain's plane normal to find their lowest point. Needs forward kinematics done.
double VecEnv::Impl::lowest_clearance(const Env& e) const {
  auto clearance = [&](const Eigen::Vector3d& p) { return p.z() - height(e, p.x(), p.y()); };
  const double nz = R_WT(e.terrain)(2, 2);
  double lowest = 1e30;
  for (std::size_t bi = 0; bi < model.bodies.size(); ++bi) {
    if (model.bodies[bi].shapes.empty()) continue;
    const Eigen::Isometry3d X_WLi = link_pose(e, static_cast<int>(bi));
    for (const auto& s : model.bodies[bi].shapes) {
      const Eigen::Isometry3d X = X_WLi * s.X_LS;
      switch (s.kind) {
        case ShapeDesc::Kind::kSphere: lowest = std::min(lowest, clearance(X.translation()) - s.dims.x() / nz); break;
        case ShapeDesc::Kind::kCapsule:
          for (double sgn : {-1.0, 1.0})
            lowest = std::min(lowest, clearance(X * Eigen::Vector3d(0, 0, sgn * s.dims.y())) - s.dims.x() / nz);
          break;
        case ShapeDesc::Kind::kBox:
          for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3d corner((c & 1 ? 1 : -1) * s.dims.x(), (c & 2 ? 1 : -1) * s.dims.y(),
                                         (c & 4 ? 1 : -1) * s.dims.z());
            lowest = std::min(lowest, clearance(X * corner));
          }
          break;
      }
    }
  }
  return lowest;
}

// Sets the exact state x: the Bullet base frame F0 sits at the pelvis COM, so the pelvis pose and
// origin velocity are re-expressed there (v_F0 = v_WB + w × (p_WF0 − p_WB)).
void VecEnv::Impl::set_state(Env& e, const RobotState& x, bool place_on_ground) {
  for (int j = 0; j < kNumJoints; ++j) {
    e.mb->setJointPos(j, x.q[static_cast<std::size_t>(j)]);
    e.mb->setJointVel(j, x.qd[static_cast<std::size_t>(j)]);
  }
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = x.quat_WB.normalized().toRotationMatrix();
  X_WB.translation() = x.p_WB;
  e.mb->setBaseWorldTransform(bt(Eigen::Isometry3d(X_WB * frames[0].X_LF)));
  forward(e);
  if (place_on_ground) {
    X_WB.translation().z() += -lowest_clearance(e) + 0.0005;
    e.mb->setBaseWorldTransform(bt(Eigen::Isometry3d(X_WB * frames[0].X_LF)));
    forward(e);
  }
  const Eigen::Vector3d p_WF0 = X_WB * frames[0].X_LF.translation();
  e.mb->setBaseVel(bt(Eigen::Vector3d(x.v_WB + x.w_WB.cross(p_WF0 - X_WB.translation()))));
  e.mb->setBaseOmega(bt(x.w_WB));
  clear_contacts(e);
}

void VecEnv::Impl::reset_env(Env& e, int index, const ResetSpec& spec, const FallenTemplate* psi, double lift,
                             const RobotState* x, bool place_on_ground) {
  const auto& dr = cfg.dr;
  const bool on = dr.enabled;
  e.rng.seed(splitmix(cfg.seed ^ splitmix(static_cast<std::uint64_t>(index) * 0x100000001b3ULL +
                                          splitmix(spec.seed + (spec.seed == 0 ? e.reset_count : 0)))));
  ++e.reset_count;
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  auto U = [&](const std::array<double, 2>& r) { return r[0] + (r[1] - r[0]) * U01(e.rng); };

  set_terrain(e, spec.terrain, on && dr.randomize_gravel);
  double friction = 1.0;
  if (spec.terrain == unirelo::Terrain::kGravel)
    friction = on ? U(dr.gravel_friction) : 0.5 * (dr.gravel_friction[0] + dr.gravel_friction[1]);
  else if (on && dr.randomize_friction)
    friction = U(dr.friction);
  e.terrain_obj->setFriction(friction);
  if (e.apron_obj) e.apron_obj->setFriction(friction);

  // Masses: scale each body (mass and inertia together), optional payload on the pelvis.
  for (std::size_t bi = 0; bi < model.bodies.size(); ++bi) {
    const double s = on && dr.randomize_mass ? U(dr.mass_scale) : 1.0;
    double m = model.bodies[bi].mass * s;
    double k = s;
    if (bi == 0 && on && dr.randomize_base_mass) {
      const double add = U(dr.added_base_mass);
      k = s * (m + add) / m;
      m += add;
    }
    e.mass_scale[bi] = k;
    const btVector3 I = bt(Eigen::Vector3d(frames[bi].principal * k));
    if (bi == 0) {
      e.mb->setBaseMass(m);
      e.mb->setBaseInertia(I);
    } else {
      e.mb->getLink(static_cast<int>(bi) - 1).m_mass = m;
      e.mb->getLink(static_cast<int>(bi) - 1).m_inertiaLocal = I;
    }
  }
  for (auto& d : e.damping) d = on && dr.randomize_damping ? U(dr.joint_damping) : 0.0;
  e.sig.delay_steps = on && dr.delay && dr.max_delay_steps > 0
                          ? static_cast<int>(std::floor(U01(e.rng) * (dr.max_delay_steps + 1 - 1e-9)))
                          : 0;
  e.next_push = on && dr.pushes ? -std::log(1.0 - U01(e.rng)) * dr.push_interval_s : 1e30;

  const Eigen::Matrix3d R_yaw_T = R_WT(spec.terrain) * Eigen::AngleAxisd(spec.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  if (x) {
    set_state(e, *x, place_on_ground);
    e.q_target = x->q;
  } else if (psi) {
    const Eigen::Matrix3d R_T0W = R_WT(psi->made_on).transpose();
    const Eigen::Matrix3d R = R_yaw_T * R_T0W * psi->quat_WB.normalized().toRotationMatrix();
    place(e, psi->q, R, R_yaw_T * R_T0W * psi->v0, R_yaw_T * R_T0W * psi->w0, lift);
    e.q_target = psi->q;
  } else {
    const JointArray q = standing_pose(spec.terrain, spec.yaw);
    place(e, q, Eigen::AngleAxisd(spec.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d::Zero(),
          Eigen::Vector3d::Zero(), lift);
    e.q_target = q;
  }
  e.sig.action.fill(0);
  e.sig.prev_action.fill(0);
  e.sig.tau.fill(0);
  e.sig.command = spec.command;
  e.sig.terrain = spec.terrain;
  e.sig.friction = friction;
  e.sig.t = 0;
  e.sig.step = 0;
  e.sig.template_index = x ? -3 : psi ? spec.template_index : -1;
  e.sig.blew_up = false;
  for (auto& f : e.force_acc) f.setZero();
  for (auto& f : e.head_torso_force) f.setZero();
  e.contact.fill(false);
  e.head_torso_contact.fill(false);
  extract(e);
  push_observation(e, index, true);
}

// A joint-limit constraint costs two solver rows (each an O(links) response computation) even far
// from the limit, so a joint's constraint is only in the world while the joint is within
// SimConfig::limit_margin + twice the distance it travels in one substep of a limit.
void VecEnv::Impl::update_limits(Env& e) {
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const double q = e.mb->getJointPos(j), qd = std::abs(e.mb->getJointVel(j));
    const double reach = cfg.limit_margin + 2.0 * qd * cfg.dt;
    const bool need = q - q_lower[uj] < reach || q_upper[uj] - q < reach;
    if (need != e.limit_active[uj]) {
      if (need) e.world->addMultiBodyConstraint(e.limits[uj].get());
      else e.world->removeMultiBodyConstraint(e.limits[uj].get());
      e.limit_active[uj] = need;
    }
  }
}

void VecEnv::Impl::accumulate_contacts(Env& e) {
  const int nm = e.dispatcher->getNumManifolds();
  const double inv_dt = 1.0 / cfg.dt;
  e.sig.num_contact_points = 0;
  for (int m = 0; m < nm; ++m) {
    const btPersistentManifold* pm = e.dispatcher->getManifoldByIndexInternal(m);
    const int np = pm->getNumContacts();
    if (np == 0) continue;
    const auto* ca = btMultiBodyLinkCollider::upcast(pm->getBody0());
    const auto* cb = btMultiBodyLinkCollider::upcast(pm->getBody1());
    const bool robot_is_a = ca != nullptr;
    const auto* col = robot_is_a ? ca : cb;
    if (!col) continue;
    const int body = col->m_link + 1;
    for (int k = 0; k < np; ++k) {
      const btManifoldPoint& pt = pm->getContactPoint(k);
      if (pt.getDistance() > 0.005) continue;
      ++e.sig.num_contact_points;
      btVector3 F = pt.m_normalWorldOnB * pt.m_appliedImpulse + pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                    pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
      Eigen::Vector3d f = eig(F) * (robot_is_a ? inv_dt : -inv_dt);
      e.force_acc[static_cast<std::size_t>(body)] += f;
      e.contact[static_cast<std::size_t>(body)] = true;
      if (body == torso_body) {
        const Eigen::Vector3d p = eig(robot_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        const double z = (link_pose(e, body).inverse() * p).z();
        const int which = z > head_split_z ? 1 : 0;
        e.head_torso_force[static_cast<std::size_t>(which)] += f;
        e.head_torso_contact[static_cast<std::size_t>(which)] = true;
      }
    }
  }
}

void VecEnv::Impl::extract(Env& e) {
  EnvSignals& s = e.sig;
  btMultiBody& mb = *e.mb;
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[static_cast<std::size_t>(j)] = mb.getJointPos(j);
    s.qd[static_cast<std::size_t>(j)] = mb.getJointVel(j);
  }
  s.q_target = e.q_target;
  // Body poses and velocities (Bullet frames F at the COMs).
  std::array<Eigen::Isometry3d, kNumJoints + 1> X_WF;
  X_WF[0] = eig(mb.getBaseWorldTransform());
  for (int j = 0; j < kNumJoints; ++j) X_WF[static_cast<std::size_t>(j + 1)] = eig(mb.getLink(j).m_cachedWorldTransform);
  btVector3 omega_loc[kNumJoints + 1], vel_loc[kNumJoints + 1];
  mb.compTreeLinkVelocities(omega_loc, vel_loc);
  double M = 0;
  Eigen::Vector3d mc = Eigen::Vector3d::Zero(), mv = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kNumJoints + 1> vF, wF;
  for (int b = 0; b <= kNumJoints; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    const double m = b == 0 ? mb.getBaseMass() : mb.getLinkMass(b - 1);
    vF[ub] = X_WF[ub].linear() * eig(vel_loc[b]);
    wF[ub] = X_WF[ub].linear() * eig(omega_loc[b]);
    M += m;
    mc += m * X_WF[ub].translation();
    mv += m * vF[ub];
  }
  s.mass = M;
  s.p_WC = mc / M;
  s.v_WC = mv / M;
  auto pose = [&](int b) { return Eigen::Isometry3d(X_WF[static_cast<std::size_t>(b)] * frames[static_cast<std::size_t>(b)].X_LF.inverse()); };
  auto point_vel = [&](int b, const Eigen::Vector3d& p_W) {
    const auto ub = static_cast<std::size_t>(b);
    return Eigen::Vector3d(vF[ub] + wF[ub].cross(p_W - X_WF[ub].translation()));
  };
  const Eigen::Isometry3d X_WB = pose(0);
  const Eigen::Matrix3d R_WB = X_WB.linear();
  s.p_WB = X_WB.translation();
  s.quat_WB = Eigen::Quaterniond(R_WB).normalized();
  s.w_WR = wF[0];
  s.v_WR = point_vel(0, s.p_WB);
  s.w_b = R_WB.transpose() * s.w_WR;
  s.g_b = R_WB.transpose() * Eigen::Vector3d(0, 0, -1);

  std::array<Eigen::Isometry3d, kNumJoints + 1> X_WL;
  for (int b = 0; b <= kNumJoints; ++b) X_WL[static_cast<std::size_t>(b)] = pose(b);
  auto point = [&](const std::pair<int, Eigen::Vector3d>& bp) {
    return Eigen::Vector3d(X_WL[static_cast<std::size_t>(bp.first)] * bp.second);
  };
  for (int k = 0; k < kNumKeyBodies; ++k) s.p_WK[static_cast<std::size_t>(k)] = point(keys[static_cast<std::size_t>(k)]);
  for (int k = 0; k < kNumSites; ++k) s.p_WS[static_cast<std::size_t>(k)] = point(sites[static_cast<std::size_t>(k)]);
  const int foot_body[2] = {left_foot_body, right_foot_body};
  for (int f = 0; f < 2; ++f) {
    const Eigen::Vector3d p = X_WL[static_cast<std::size_t>(foot_body[f])].translation();
    s.v_WF[static_cast<std::size_t>(f)] = point_vel(foot_body[f], p);
  }
  s.knee[0] = s.q[3];
  s.knee[1] = s.q[9];

  // Terrain-relative quantities.
  s.n_W = local_normal(e, s.p_WK[static_cast<std::size_t>(KeyBody::kLeftFoot)], s.p_WK[static_cast<std::size_t>(KeyBody::kRightFoot)]);
  s.terrain_height_under_base = height(e, s.p_WB.x(), s.p_WB.y());
  s.h = (s.p_WB.z() - s.terrain_height_under_base) * s.n_W.z();
  s.o = s.n_W.dot(R_WB.col(2));
  for (int c = 0; c < 8; ++c) {
    const auto uc = static_cast<std::size_t>(c);
    s.p_WFc[uc] = point(corners[uc]);
    const double gap = (s.p_WFc[uc].z() - height(e, s.p_WFc[uc].x(), s.p_WFc[uc].y())) * s.n_W.z();
    s.corner_active[uc] = gap < 0.004 && e.contact[static_cast<std::size_t>(foot_body[c / 4])];
  }
  // Contact forces averaged over the substeps of the control step.
  const double inv = s.step == 0 && s.t == 0 ? 0.0 : 1.0 / cfg.decimation;
  for (auto& f : s.f_WS) f.setZero();
  s.site_contact.fill(false);
  s.num_undesired_contacts = 0;
  s.undesired_contact_mask = 0;
  s.contact_mask = 0;
  for (int b = 0; b <= kNumJoints; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    if (e.contact[ub]) s.contact_mask |= 1u << b;
    if (e.contact[ub] && !desired_contact[ub]) {
      ++s.num_undesired_contacts;
      s.undesired_contact_mask |= 1u << b;
    }
    const int site = site_of_body[ub];
    if (site < 0) continue;
    if (b == torso_body) {
      s.f_WS[static_cast<std::size_t>(Site::kTorso)] += e.head_torso_force[0] * inv;
      s.f_WS[static_cast<std::size_t>(Site::kHead)] += e.head_torso_force[1] * inv;
      s.site_contact[static_cast<std::size_t>(Site::kTorso)] = s.site_contact[static_cast<std::size_t>(Site::kTorso)] || e.head_torso_contact[0];
      s.site_contact[static_cast<std::size_t>(Site::kHead)] = s.site_contact[static_cast<std::size_t>(Site::kHead)] || e.head_torso_contact[1];
    } else {
      s.f_WS[static_cast<std::size_t>(site)] += e.force_acc[ub] * inv;
      s.site_contact[static_cast<std::size_t>(site)] = s.site_contact[static_cast<std::size_t>(site)] || e.contact[ub];
    }
  }
  s.timed_out = s.t >= cfg.episode_seconds - 1e-9;
  s.fallen = s.o < 0.5 || s.h < 0.35;

  // The library's view.
  auto& L = s.lib;
  L.terrain = s.terrain;
  L.n_W = s.n_W;
  L.g_W = Eigen::Vector3d(0, 0, -9.81);
  L.R_WB = R_WB;
  L.h = s.h;
  L.o = s.o;
  L.p_WC = s.p_WC;
  L.v_WR = s.v_WR;
  L.w_WR = s.w_WR;
  L.num_corners = 8;
  for (int c = 0; c < 8; ++c) {
    L.p_WFc[static_cast<std::size_t>(c)] = s.p_WFc[static_cast<std::size_t>(c)];
    L.corner_active[static_cast<std::size_t>(c)] = s.corner_active[static_cast<std::size_t>(c)];
  }
  L.num_sites = kNumSites;
  for (int k = 0; k < kNumSites; ++k) {
    L.p_WS[static_cast<std::size_t>(k)] = s.p_WS[static_cast<std::size_t>(k)];
    L.f_WS[static_cast<std::size_t>(k)] = s.f_WS[static_cast<std::size_t>(k)];
  }
  L.v_WF = s.v_WF;
  L.knee = s.knee;
  L.command = s.command;
  L.num_undesired_contacts = s.num_undesired_contacts;
}

void VecEnv::Impl::make_frame(const Env& e, std::array<float, kFrameDim>& f) const {
  const EnvSignals& s = e.sig;
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    f[static_cast<std::size_t>(kObsQ + j)] = static_cast<float>(s.q[uj] - q_default[uj]);
    f[static_cast<std::size_t>(kObsQd + j)] = static_cast<float>(s.qd[uj]);
    f[static_cast<std::size_t>(kObsPrevAction + j)] = static_cast<float>(s.action[uj]);
  }
  for (int i = 0; i < 3; ++i) {
    f[static_cast<std::size_t>(kObsGb + i)] = static_cast<float>(s.g_b[i]);
    f[static_cast<std::size_t>(kObsWb + i)] = static_cast<float>(s.w_b[i]);
    f[static_cast<std::size_t>(kObsCommand + i)] = static_cast<float>(s.command[i]);
  }
}

void VecEnv::Impl::push_observation(Env& e, int index, bool fill) {
  const auto ring = e.clean_frames.size();
  std::array<float, kFrameDim> clean;
  make_frame(e, clean);
  if (fill) {
    for (auto& fr : e.clean_frames) fr = clean;
  } else {
    e.clean_frames[static_cast<std::size_t>(e.sig.step) % ring] = clean;
  }
  const int d = std::min(e.sig.delay_steps, static_cast<int>(ring) - 1);
  std::array<float, kFrameDim> seen =
      e.clean_frames[static_cast<std::size_t>(((e.sig.step - d) % static_cast<int>(ring) + static_cast<int>(ring)) % static_cast<int>(ring))];
  const auto& dr = cfg.dr;
  if (dr.enabled && dr.observation_noise) {
    std::uniform_real_distribution<float> U(-1.f, 1.f);
    auto noise = [&](int off, int n, double scale) {
      for (int i = 0; i < n; ++i) seen[static_cast<std::size_t>(off + i)] += static_cast<float>(scale) * U(e.rng);
    };
    noise(kObsQ, kNumJoints, dr.noise_q);
    noise(kObsQd, kNumJoints, dr.noise_qd);
    noise(kObsGb, 3, dr.noise_gb);
    noise(kObsWb, 3, dr.noise_wb);
  }
  float* col = obs.data() + static_cast<std::size_t>(index) * kObsDim;
  if (fill) {
    for (int h = 0; h < kHistory; ++h) std::memcpy(col + h * kFrameDim, seen.data(), sizeof(float) * kFrameDim);
  } else {
    std::memmove(col + kFrameDim, col, sizeof(float) * kFrameDim * (kHistory - 1));
    std::memcpy(col, seen.data(), sizeof(float) * kFrameDim);
  }
}

template <typename T>
bool VecEnv::Impl::control_step(Env& e, int index, const T* action, const Wrench* assist) {
  EnvSignals& s = e.sig;
  bool ok = true;
  for (int j = 0; j < kNumJoints; ++j) ok = ok && std::isfinite(static_cast<double>(action[j]));
  if (!ok) return false;
  s.prev_action = s.action;
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    s.action[uj] = static_cast<double>(action[j]);
    e.q_target[uj] = q_default[uj] + cfg.action_scale * s.action[uj];
  }
  const auto& dr = cfg.dr;
  if (s.t >= e.next_push) {
    std::uniform_real_distribution<double> U(-dr.push_max_vxy, dr.push_max_vxy);
    e.mb->setBaseVel(e.mb->getBaseVel() + btVector3(U(e.rng), U(e.rng), 0));
    std::uniform_real_distribution<double> U01(0.0, 1.0);
    e.next_push = s.t - std::log(1.0 - U01(e.rng)) * dr.push_interval_s;
  }
  for (auto& f : e.force_acc) f.setZero();
  for (auto& f : e.head_torso_force) f.setZero();
  e.contact.fill(false);
  e.head_torso_contact.fill(false);
  using clock = std::chrono::steady_clock;
  const auto t0 = timing ? clock::now() : clock::time_point{};
  double t_contacts = 0;
  const auto& kp = e.kp;
  const auto& kd = e.kd;
  // A zero wrench is skipped, so it is bit for bit the same as none.
  const bool push_body = assist != nullptr && (!assist->force_W.isZero(0) || !assist->torque_W.isZero(0));
  const btVector3 assist_f = push_body ? bt(assist->force_W) : btVector3(0, 0, 0);
  const btVector3 assist_t = push_body ? bt(assist->torque_W) : btVector3(0, 0, 0);
  for (int sub = 0; sub < cfg.decimation; ++sub) {
    e.mb->clearForcesAndTorques();
    update_limits(e);
    // Bullet applies link forces at the link frame origin, which is the body's COM here (world frame).
    if (push_body) {
      if (assist_body == 0) {
        e.mb->addBaseForce(assist_f);
        e.mb->addBaseTorque(assist_t);
      } else {
        e.mb->addLinkForce(assist_body - 1, assist_f);
        e.mb->addLinkTorque(assist_body - 1, assist_t);
      }
    }
    for (int j = 0; j < kNumJoints; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const double q = e.mb->getJointPos(j), qd = e.mb->getJointVel(j);
      double tau = kp[uj] * (e.q_target[uj] - q) - kd[uj] * qd;
      tau = std::clamp(tau, -effort[uj], effort[uj]);
      tau -= e.damping[uj] * qd;  // passive joint friction (not part of the motor's effort budget)
      s.tau[uj] = tau;
      e.mb->addJointTorque(j, tau);
    }
    e.world->stepSimulation(cfg.dt, 0, cfg.dt);
    const auto tc = timing ? clock::now() : clock::time_point{};
    accumulate_contacts(e);
    if (timing) t_contacts += std::chrono::duration<double>(clock::now() - tc).count();
  }
  s.t += cfg.dt * cfg.decimation;
  ++s.step;
  const auto t1 = timing ? clock::now() : clock::time_point{};
  extract(e);
  push_observation(e, index, false);
  if (timing) {
    const auto t2 = clock::now();
    e.t_phys += std::chrono::duration<double>(t1 - t0).count() - t_contacts;
    e.t_sig += std::chrono::duration<double>(t2 - t1).count() + t_contacts;
  }
  // Blow-up: non-finite or runaway state.
  const bool finite = s.p_WB.allFinite() && s.v_WR.allFinite() && s.w_WR.allFinite() &&
                      std::all_of(s.q.begin(), s.q.end(), [](double x) { return std::isfinite(x); }) &&
                      std::all_of(s.qd.begin(), s.qd.end(), [](double x) { return std::isfinite(x); });
  return finite && s.v_WR.norm() < cfg.blowup_speed && s.w_WR.norm() < 4 * cfg.blowup_speed &&
         s.p_WB.cwiseAbs().maxCoeff() < 1e3;
}

template <typename T>
void VecEnv::Impl::step_all(const T* actions, const Wrench* assist) {
  UNIRELO_THROW_UNLESS(actions != nullptr, "actions is null");
  const int n = static_cast<int>(envs.size());
  if (assist)
    for (int i = 0; i < n; ++i)
      UNIRELO_THROW_UNLESS(assist[i].force_W.allFinite() && assist[i].torque_W.allFinite(), "assist wrench of env", i,
                           "not finite");
  critic_stale = true;
  std::vector<char> blown(static_cast<std::size_t>(n), 0);
  auto body = [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i < r.end(); ++i) {
      Env& e = *envs[static_cast<std::size_t>(i)];
      e.sig.blew_up = false;
      if (!control_step(e, i, actions + static_cast<std::size_t>(i) * kNumJoints, assist ? assist + i : nullptr)) {
        ResetSpec spec;
        spec.terrain = e.terrain;
        spec.command = e.sig.command;
        reset_env(e, i, spec, nullptr, 0);
        e.sig.blew_up = true;
        blown[static_cast<std::size_t>(i)] = 1;
      }
    }
  };
  auto run = [&] { tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), body, tbb::simple_partitioner()); };
  if (arena) arena->execute(run);
  else run();
  for (int i = 0; i < n; ++i)
    if (blown[static_cast<std::size_t>(i)]) {
      ++blowups;
      if (cfg.log_blowups) std::fprintf(stderr, "g1sim: env %d blew up (non-finite or runaway state); reset to standing\n", i);
    }
}

// ---------------------------------------------------------------------------------------------
VecEnv::VecEnv(const SimConfig& config) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.cfg = config;
  UNIRELO_THROW_UNLESS(config.num_envs > 0, "num_envs =", config.num_envs);
  UNIRELO_THROW_UNLESS(config.num_threads >= 0, "num_threads =", config.num_threads);
  UNIRELO_THROW_UNLESS(config.dt > 0 && config.decimation > 0, "dt =", config.dt, "decimation =", config.decimation);
  UNIRELO_THROW_UNLESS(config.dr.max_delay_steps >= 0, "max_delay_steps =", config.dr.max_delay_steps);
  if (I.cfg.model_path.empty()) I.cfg.model_path = default_model_path();
  I.model = detail::load_model(I.cfg.model_path);
  if (!I.cfg.templates_path.empty()) I.templates = TemplateSet::load(I.cfg.templates_path);
  I.frames.resize(I.model.bodies.size());
  for (std::size_t b = 0; b < I.model.bodies.size(); ++b) {
    const double arm = b == 0 ? 0.0
                              : std::max(I.cfg.armature[b - 1], I.cfg.armature_floor * I.cfg.gains.kd[b - 1] * I.cfg.dt);
    I.frames[b] = principal_frame(I.model.bodies[b], arm);
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const auto& b = I.model.bodies[static_cast<std::size_t>(j + 1)];
    const auto uj = static_cast<std::size_t>(j);
    I.q_lower[uj] = b.lower;
    I.q_upper[uj] = b.upper;
    I.effort[uj] = b.effort;
    const double mid = 0.5 * (b.lower + b.upper), half = 0.5 * (b.upper - b.lower);
    I.soft_lower[uj] = mid - 0.9 * half;
    I.soft_upper[uj] = mid + 0.9 * half;
  }
  const auto& M = I.model;
  auto frame = [&](const std::string& name) {
    const auto& f = M.frame(name);
    return std::make_pair(f.body, f.p_L);
  };
  for (int k = 0; k < kNumSites; ++k)
    I.sites[static_cast<std::size_t>(k)] = frame(std::string("site_") + site_name(static_cast<Site>(k)));
  const char* cn[4] = {"heel_left", "heel_right", "toe_left", "toe_right"};
  for (int c = 0; c < 8; ++c)
    I.corners[static_cast<std::size_t>(c)] = frame(std::string("site_") + (c < 4 ? "left" : "right") + "_sole_" + cn[c % 4]);
  auto origin = [&](const char* link) { return std::make_pair(M.body_index(link), Eigen::Vector3d(Eigen::Vector3d::Zero())); };
  I.keys = {origin("left_ankle_roll_link"), origin("right_ankle_roll_link"), origin("left_wrist_yaw_link"),
            origin("right_wrist_yaw_link"),  origin("left_knee_link"),        origin("right_knee_link"),
            origin("left_elbow_link"),       origin("right_elbow_link"),      origin("pelvis"),
            origin("torso_link"),            frame("site_head")};
  I.left_foot_body = M.body_index("left_ankle_roll_link");
  I.right_foot_body = M.body_index("right_ankle_roll_link");
  I.torso_body = M.body_index("torso_link");
  I.assist_body = M.body_index(I.cfg.assist_body);
  // Site groups: which bodies' contact forces add up to which site.
  I.site_of_body.fill(-1);
  auto group = [&](const char* link, Site s) { I.site_of_body[static_cast<std::size_t>(M.body_index(link))] = static_cast<int>(s); };
  for (const char* side : {"left", "right"}) {
    const bool L = std::strcmp(side, "left") == 0;
    auto nm = [&](const char* part) { return std::string(side) + "_" + part; };
    group(nm("ankle_roll_link").c_str(), L ? Site::kLeftFoot : Site::kRightFoot);
    group(nm("ankle_pitch_link").c_str(), L ? Site::kLeftFoot : Site::kRightFoot);
    group(nm("knee_link").c_str(), L ? Site::kLeftKnee : Site::kRightKnee);
    for (const char* h : {"wrist_roll_link", "wrist_pitch_link", "wrist_yaw_link"})
      group(nm(h).c_str(), L ? Site::kLeftHand : Site::kRightHand);
    for (const char* h : {"elbow_link", "shoulder_yaw_link", "shoulder_roll_link", "shoulder_pitch_link"})
      group(nm(h).c_str(), L ? Site::kLeftElbow : Site::kRightElbow);
    for (const char* h : {"hip_pitch_link", "hip_roll_link", "hip_yaw_link"}) group(nm(h).c_str(), Site::kPelvis);
  }
  group("pelvis", Site::kPelvis);
  group("waist_yaw_link", Site::kTorso);
  group("waist_roll_link", Site::kTorso);
  group("torso_link", Site::kTorso);
  I.desired_contact.fill(false);
  for (std::size_t b = 0; b < I.site_of_body.size(); ++b) {
    const int s = I.site_of_body[b];
    I.desired_contact[b] = s == static_cast<int>(Site::kLeftFoot) || s == static_cast<int>(Site::kRightFoot) ||
                           s == static_cast<int>(Site::kLeftHand) || s == static_cast<int>(Site::kRightHand);
  }

  if (config.num_threads > 0) I.arena = std::make_unique<tbb::task_arena>(config.num_threads);
  I.obs.assign(static_cast<std::size_t>(config.num_envs) * kObsDim, 0.f);
  I.envs.resize(static_cast<std::size_t>(config.num_envs));
  auto build = [&] {
    tbb::parallel_for(0, config.num_envs, [&](int i) {
      I.envs[static_cast<std::size_t>(i)] = std::make_unique<Env>();
      I.build_env(*I.envs[static_cast<std::size_t>(i)], i);
      ResetSpec spec;
      I.reset_env(*I.envs[static_cast<std::size_t>(i)], i, spec, nullptr, 0);
    });
  };
  if (I.arena) I.arena->execute(build);
  else build();
}

VecEnv::~VecEnv() = default;

int VecEnv::num_envs() const noexcept { return static_cast<int>(impl_->envs.size()); }
const SimConfig& VecEnv::config() const noexcept { return impl_->cfg; }

void VecEnv::reset(int env, const ResetSpec& spec) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(spec.template_index >= -1 && spec.template_index < impl_->templates.size(),
                       "template_index =", spec.template_index, "templates =", impl_->templates.size());
  UNIRELO_THROW_UNLESS(spec.command.allFinite(), "command not finite");
  const FallenTemplate* psi = spec.template_index >= 0 ? &impl_->templates[spec.template_index] : nullptr;
  impl_->reset_env(*impl_->envs[static_cast<std::size_t>(env)], env, spec, psi, 0);
  impl_->critic_stale = true;
}

void VecEnv::reset_all(const ResetSpec& spec) {
  for (int i = 0; i < num_envs(); ++i) reset(i, spec);
}

void VecEnv::reset_from_template(int env, const ResetSpec& spec, const FallenTemplate& psi, double lift) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(std::isfinite(lift) && lift >= 0, "lift =", lift);
  impl_->reset_env(*impl_->envs[static_cast<std::size_t>(env)], env, spec, &psi, lift);
  impl_->envs[static_cast<std::size_t>(env)]->sig.template_index = -2;
  impl_->critic_stale = true;
}

void VecEnv::reset_to_state(int env, const ResetSpec& spec, const RobotState& x, bool place_on_ground) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(spec.command.allFinite(), "command not finite");
  const bool finite = x.p_WB.allFinite() && x.quat_WB.coeffs().allFinite() && x.v_WB.allFinite() &&
                      x.w_WB.allFinite() && std::all_of(x.q.begin(), x.q.end(), [](double v) { return std::isfinite(v); }) &&
                      std::all_of(x.qd.begin(), x.qd.end(), [](double v) { return std::isfinite(v); });
  UNIRELO_THROW_UNLESS(finite && x.quat_WB.norm() > 0.5, "robot state not finite or quaternion not unit, |quat| =",
                       x.quat_WB.norm());
  impl_->reset_env(*impl_->envs[static_cast<std::size_t>(env)], env, spec, nullptr, 0, &x, place_on_ground);
  impl_->critic_stale = true;
}

RobotState VecEnv::state(int env) const {
  const EnvSignals& s = signals(env);
  RobotState x;
  x.p_WB = s.p_WB;
  x.quat_WB = s.quat_WB;
  x.v_WB = s.v_WR;
  x.w_WB = s.w_WR;
  x.q = s.q;
  x.qd = s.qd;
  return x;
}

void VecEnv::set_gain_scale(int env, double kp_scale, double kd_scale) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  UNIRELO_THROW_UNLESS(std::isfinite(kp_scale) && std::isfinite(kd_scale) && kp_scale >= 0 && kd_scale >= 0,
                       "kp_scale =", kp_scale, "kd_scale =", kd_scale);
  Env& e = *impl_->envs[static_cast<std::size_t>(env)];
  for (std::size_t j = 0; j < static_cast<std::size_t>(kNumJoints); ++j) {
    e.kp[j] = kp_scale * impl_->cfg.gains.kp[j];
    e.kd[j] = kd_scale * impl_->cfg.gains.kd[j];
  }
}

const float* VecEnv::critic_observations() const {
  if (impl_->critic_stale) impl_->fill_critic();
  return impl_->critic.data();
}

void VecEnv::Impl::fill_critic() {
  const std::size_t n = envs.size();
  critic.resize(n * kCriticObsDim);
  for (std::size_t i = 0; i < n; ++i) {
    const EnvSignals& s = envs[i]->sig;
    float* col = critic.data() + i * kCriticObsDim;
    std::memcpy(col, obs.data() + i * kObsDim, sizeof(float) * kObsDim);
    float* p = col + kObsDim;
    const Eigen::Matrix3d R_BW = s.quat_WB.toRotationMatrix().transpose();
    auto put3 = [&](int off, const Eigen::Vector3d& v) {
      for (int k = 0; k < 3; ++k) p[off + k] = static_cast<float>(v[k]);
    };
    p[kPrivH] = static_cast<float>(s.h);
    p[kPrivO] = static_cast<float>(s.o);
    put3(kPrivVb, R_BW * s.v_WR);
    put3(kPrivWb, s.w_b);
    put3(kPrivGb, s.g_b);
    put3(kPrivCom, R_BW * (s.p_WC - s.p_WB));
    put3(kPrivComVel, R_BW * s.v_WC);
    put3(kPrivNormal, R_BW * s.n_W);
    const double inv_weight = s.mass > 0 ? 1.0 / (s.mass * 9.81) : 0.0;
    for (int k = 0; k < kNumSites; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      p[kPrivContact + k] = s.site_contact[uk] ? 1.f : 0.f;
      p[kPrivForce + k] = static_cast<float>(s.n_W.dot(s.f_WS[uk]) * inv_weight);
    }
    p[kPrivFriction] = static_cast<float>(s.friction);
  }
  critic_stale = false;
}

void VecEnv::set_command(int env, const Eigen::Vector3d& command) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  auto& s = impl_->envs[static_cast<std::size_t>(env)]->sig;
  s.command = command;
  s.lib.command = command;
}

void VecEnv::step(const float* actions) { impl_->step_all(actions, static_cast<const Wrench*>(nullptr)); }
void VecEnv::step(const double* actions) { impl_->step_all(actions, static_cast<const Wrench*>(nullptr)); }
void VecEnv::step(const float* actions, const Wrench* assist) { impl_->step_all(actions, assist); }
void VecEnv::step(const double* actions, const Wrench* assist) { impl_->step_all(actions, assist); }

const EnvSignals& VecEnv::signals(int env) const {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  return impl_->envs[static_cast<std::size_t>(env)]->sig;
}

const float* VecEnv::observations() const noexcept { return impl_->obs.data(); }
const TemplateSet& VecEnv::templates() const noexcept { return impl_->templates; }
int VecEnv::blowups() const noexcept { return impl_->blowups; }

VecEnv::ContactRowStats VecEnv::contact_row_stats() const {
  ContactRowStats s;
  for (const auto& e : impl_->envs) {
    if (e->factored == nullptr) continue;
    s.factored_rows += e->factored->fast_rows();
    s.bullet_manifolds += e->factored->fallback_manifolds();
    s.max_response_error = std::max(s.max_response_error, e->factored->max_check_error());
  }
  return s;
}
bool VecEnv::blew_up(int env) const { return signals(env).blew_up; }

double VecEnv::terrain_height(int env, double x, double y) const {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  return impl_->height(*impl_->envs[static_cast<std::size_t>(env)], x, y);
}

Eigen::Vector3d VecEnv::terrain_normal(int env, double x, double y) const {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs(), "env =", env, "num_envs =", num_envs());
  return impl_->normal_at(*impl_->envs[static_cast<std::size_t>(env)], x, y);
}

double VecEnv::model_mass() const noexcept { return impl_->model.total_mass; }

double VecEnv::physics_seconds() const noexcept {
  double t = 0;
  for (const auto& e : impl_->envs) t += e->t_phys;
  return t;
}
double VecEnv::signals_seconds() const noexcept {
  double t = 0;
  for (const auto& e : impl_->envs) t += e->t_sig;
  return t;
}
void VecEnv::set_timing(bool on) { impl_->timing = on; }

void VecEnv::debug_poke_joint_velocity(int env, int joint, double value) {
  UNIRELO_THROW_UNLESS(env >= 0 && env < num_envs() && joint >= 0 && joint < kNumJoints, "env =", env, "joint =", joint);
  impl_->envs[static_cast<std::size_t>(env)]->mb->setJointVel(joint, value);
}

}  // namespace g1sim
