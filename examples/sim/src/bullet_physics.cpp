// bullet_physics.cpp — PhysicsWorld on Bullet (float64): the G1 as a btMultiBody with link
// colliders and on-demand joint-limit constraints, terrain planes or heightfield, contact readout.
#include "bullet_physics.hpp"

#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>

#include "bt_eigen.hpp"
#include "contact_solver.hpp"
#include "gravel_collision.hpp"
#include "idle_work.hpp"
#include "mass_frame.hpp"

#ifndef BT_USE_DOUBLE_PRECISION
#error "g1sim is built against the float64 Bullet (pkg-config bullet-float64)"
#endif

namespace g1sim::detail {

namespace {

constexpr int kGroupRobot = 2, kGroupTerrain = 1;

// What every world of a VecEnv shares.
struct BulletShared {
  const ModelDesc& model;
  const SimConfig& cfg;
  std::vector<MassFrame> frames;  // per body
  JointArray q_lower{}, q_upper{};
};

class BulletWorld final : public PhysicsWorld {
 public:
  explicit BulletWorld(const BulletShared& shared);
  ~BulletWorld() override;
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  void set_terrain(const TerrainGeometry& terrain) override;
  void set_friction(double mu) override {
    terrain_obj_->setFriction(mu);
    if (apron_obj_) apron_obj_->setFriction(mu);
  }
  void set_body_mass(int body, double mass, double inertia_scale) override;
  void set_joint_state(const JointArray& q, const JointArray& qd) override {
    for (int j = 0; j < kNumJoints; ++j) {
      mb_->setJointPos(j, q[static_cast<std::size_t>(j)]);
      mb_->setJointVel(j, qd[static_cast<std::size_t>(j)]);
    }
  }
  void set_joint_velocity(int joint, double qd) override { mb_->setJointVel(joint, qd); }
  void set_base_pose(const Eigen::Isometry3d& X_WB) override {
    mb_->setBaseWorldTransform(bt(Eigen::Isometry3d(X_WB * S_.frames[0].X_LM)));
    forward();
  }
  void set_base_velocity(const Eigen::Vector3d& v_WM0, const Eigen::Vector3d& w_WB) override {
    mb_->setBaseVel(bt(v_WM0));
    mb_->setBaseOmega(bt(w_WB));
  }
  void add_base_velocity(const Eigen::Vector3d& dv_W) override { mb_->setBaseVel(mb_->getBaseVel() + bt(dv_W)); }
  void clear_contacts() override;
  void step(const JointArray& tau, const Wrench* wrench, int wrench_body) override;
  void joint_state(JointArray& q, JointArray& qd) const override {
    for (int j = 0; j < kNumJoints; ++j) {
      q[static_cast<std::size_t>(j)] = mb_->getJointPos(j);
      qd[static_cast<std::size_t>(j)] = mb_->getJointVel(j);
    }
  }
  Eigen::Isometry3d link_pose(int body) const override {
    const btTransform T = body == 0 ? mb_->getBaseWorldTransform() : mb_->getLink(body - 1).m_cachedWorldTransform;
    return eig(T) * S_.frames[static_cast<std::size_t>(body)].X_ML;
  }
  void read_bodies(BodyStates& out) const override;
  const std::vector<ContactPoint>& contacts() const override { return contacts_; }
  VecEnv::ContactRowStats contact_row_stats() const override;

 private:
  void forward();
  void update_limits();
  void read_contacts();

  const BulletShared& S_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<GravelCollision> gravel_collision_;  // SimConfig::bullet.analytic_gravel; outlives dispatcher_
  std::unique_ptr<G1CollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  FactoredContactSolver* factored_ = nullptr;  // == solver_ when SimConfig::bullet.factored_contacts
  std::unique_ptr<G1DynamicsWorld> world_;
  std::unique_ptr<btMultiBody> mb_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;  // index = body
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits_;
  std::array<bool, kNumJoints> limit_active_{};  // limit constraint currently in the world
  std::unique_ptr<btCollisionShape> terrain_shape_;
  std::unique_ptr<btCollisionObject> terrain_obj_;
  std::unique_ptr<btCollisionShape> apron_shape_;  // gravel only: plane below/around the field
  std::unique_ptr<btCollisionObject> apron_obj_;
  std::vector<ContactPoint> contacts_;
};

class BulletBackend final : public PhysicsBackend {
 public:
  BulletBackend(const ModelDesc& model, const SimConfig& cfg) : shared_{model, cfg, {}, {}, {}} {
    shared_.frames.resize(model.bodies.size());
    for (std::size_t b = 0; b < model.bodies.size(); ++b) {
      const double arm = b == 0 ? 0.0 : effective_armature(cfg, static_cast<int>(b) - 1);
      shared_.frames[b] = principal_frame(model.bodies[b], arm);
    }
    for (std::size_t j = 0; j < static_cast<std::size_t>(kNumJoints); ++j) {
      shared_.q_lower[j] = model.bodies[j + 1].lower;
      shared_.q_upper[j] = model.bodies[j + 1].upper;
    }
  }
  std::unique_ptr<PhysicsWorld> make_world() const override { return std::make_unique<BulletWorld>(shared_); }

 private:
  BulletShared shared_;
};

}  // namespace

std::unique_ptr<PhysicsBackend> make_bullet_backend(const ModelDesc& model, const SimConfig& cfg) {
  return std::make_unique<BulletBackend>(model, cfg);
}

namespace {

BulletWorld::BulletWorld(const BulletShared& shared) : S_(shared) {
  const SimConfig& cfg = S_.cfg;
  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<G1CollisionDispatcher>(collision_config_.get());
  dispatcher_->set_cull_separated_pairs(cfg.bullet.cull_separated_pairs);
  if (cfg.bullet.analytic_gravel) {
    gravel_collision_ = std::make_unique<GravelCollision>();
    gravel_collision_->register_with(*dispatcher_);
  }
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  if (cfg.bullet.factored_contacts) {
    auto solver = std::make_unique<FactoredContactSolver>();
    solver->set_check(cfg.bullet.check_contact_rows);
    factored_ = solver.get();
    solver_ = std::move(solver);
  } else {
    solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  }
  world_ = std::make_unique<G1DynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), collision_config_.get());
  world_->set_skip_motion_prediction(cfg.bullet.skip_motion_prediction);
  world_->setGravity(btVector3(0, 0, -9.81));
  world_->getSolverInfo().m_numIterations = cfg.bullet.solver_iterations;
  // Warm-start the joint-limit rows from the previous step's impulses as Bullet already does for
  // contacts: with it 5 iterations hold the limits as well as 10 did without (docs/simulation.md).
  if (cfg.bullet.articulated_warmstart) world_->getSolverInfo().m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;
  // Without split impulse the reported velocities are the ones that move the bodies (with split
  // impulse a body pressed into the ground can report a steady non-zero velocity while not moving).
  world_->getSolverInfo().m_splitImpulse = cfg.bullet.split_impulse;
  world_->getDispatchInfo().m_deterministicOverlappingPairs = true;

  const auto& B = S_.model.bodies;
  const auto& frames = S_.frames;
  mb_ = std::make_unique<btMultiBody>(kNumJoints, B[0].mass, bt(frames[0].principal), false, false);
  for (int j = 0; j < kNumJoints; ++j) {
    const auto& b = B[static_cast<std::size_t>(j + 1)];
    const auto& fc = frames[static_cast<std::size_t>(j + 1)];
    const auto& fp = frames[static_cast<std::size_t>(b.parent)];
    const Eigen::Matrix3d Rp = fp.X_LM.linear(), Rc = fc.X_LM.linear();
    const Eigen::Matrix3d R_McMp = (Rp.transpose() * b.X_PL.linear() * Rc).transpose();
    const Eigen::Vector3d axis_M = Rc.transpose() * b.axis;
    const Eigen::Vector3d d = Rp.transpose() * (b.X_PL.translation() - fp.X_LM.translation());
    const Eigen::Vector3d ev = Rc.transpose() * fc.X_LM.translation();
    mb_->setupRevolute(j, b.mass, bt(fc.principal), b.parent - 1, bt(Eigen::Quaterniond(R_McMp).normalized()),
                       bt(axis_M), bt(d), bt(ev), true);
  }
  mb_->finalizeMultiDof();
  mb_->setLinearDamping(0);
  mb_->setAngularDamping(0);
  mb_->setUseGyroTerm(true);
  mb_->setHasSelfCollision(false);
  mb_->setCanSleep(false);
  mb_->setMaxCoordinateVelocity(100);
  world_->addMultiBody(mb_.get(), kGroupRobot, kGroupTerrain);

  colliders_.resize(B.size());
  for (std::size_t bi = 0; bi < B.size(); ++bi) {
    // No dynamic AABB tree: with at most a few children per link a linear pass is cheaper.
    auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(B[bi].shapes.size()));
    const Eigen::Isometry3d& X_ML = frames[bi].X_ML;
    for (const auto& s : B[bi].shapes) {
      std::unique_ptr<btCollisionShape> child;
      switch (s.kind) {
        case ShapeDesc::Kind::kSphere: child = std::make_unique<btSphereShape>(s.dims.x()); break;
        case ShapeDesc::Kind::kBox: child = std::make_unique<btBoxShape>(bt(s.dims)); break;
        case ShapeDesc::Kind::kCapsule: child = std::make_unique<btCapsuleShapeZ>(s.dims.x(), 2 * s.dims.y()); break;
      }
      compound->addChildShape(bt(Eigen::Isometry3d(X_ML * s.X_LS)), child.get());
      shapes_.push_back(std::move(child));
    }
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb_.get(), static_cast<int>(bi) - 1);
    col->setCollisionShape(compound.get());
    col->setFriction(1.0);
    col->setRestitution(0.0);
    col->setActivationState(DISABLE_DEACTIVATION);  // otherwise Bullet's islands freeze a resting robot
    shapes_.push_back(std::move(compound));
    // Every link gets a collider: Bullet assigns a multibody constraint to the island of its link's
    // collider and silently drops it when there is none (the waist-roll limit did not act). Links
    // without shapes get an empty compound that collides with nothing (mask 0).
    world_->addCollisionObject(col.get(), kGroupRobot, B[bi].shapes.empty() ? 0 : kGroupTerrain);
    if (bi == 0) mb_->setBaseCollider(col.get());
    else mb_->getLink(static_cast<int>(bi) - 1).m_collider = col.get();
    colliders_[bi] = std::move(col);
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(kNumJoints); ++j)
    limits_.push_back(std::make_unique<btMultiBodyJointLimitConstraint>(mb_.get(), static_cast<int>(j), S_.q_lower[j],
                                                                        S_.q_upper[j]));
  contacts_.reserve(64);
}

BulletWorld::~BulletWorld() {
  for (std::size_t j = 0; j < limits_.size(); ++j)
    if (limit_active_[j]) world_->removeMultiBodyConstraint(limits_[j].get());
  world_->removeMultiBody(mb_.get());
  for (auto& c : colliders_)
    if (c) world_->removeCollisionObject(c.get());
  if (terrain_obj_) world_->removeCollisionObject(terrain_obj_.get());
  if (apron_obj_) world_->removeCollisionObject(apron_obj_.get());
  limits_.clear();
  colliders_.clear();
  mb_.reset();
  terrain_obj_.reset();
  apron_obj_.reset();
  world_.reset();
}

void BulletWorld::set_terrain(const TerrainGeometry& terrain) {
  if (terrain_obj_) world_->removeCollisionObject(terrain_obj_.get());
  if (apron_obj_) world_->removeCollisionObject(apron_obj_.get());
  terrain_obj_.reset();
  terrain_shape_.reset();
  apron_obj_.reset();
  apron_shape_.reset();
  const bool gravel = terrain.kind() == unirelo::Terrain::kGravel;
  const double A = terrain.amplitude();
  if (gravel) {
    constexpr int n = TerrainGeometry::kGridN;
    // Bullet reads the heights in place (they are resampled at resets without a rebuild). The shape is
    // Bullet's heightfield either way; the analytic algorithm (if registered) reads its grid from it.
    auto field = std::make_unique<GravelFieldShape>(n, terrain.heights().data(), A, TerrainGeometry::kCell);
    // The analytic algorithm carries the apron itself (one terrain object, see below).
    if (gravel_collision_) field->set_apron(-A - TerrainGeometry::kApronDrop);
    terrain_shape_ = std::move(field);
  } else {
    const double th = terrain.slope_angle();
    terrain_shape_ = std::make_unique<btStaticPlaneShape>(btVector3(-std::sin(th), 0, std::cos(th)), 0);
  }
  terrain_obj_ = std::make_unique<btCollisionObject>();
  terrain_obj_->setCollisionShape(terrain_shape_.get());
  terrain_obj_->setWorldTransform(btTransform::getIdentity());
  terrain_obj_->setRestitution(0);
  world_->addCollisionObject(terrain_obj_.get(), kGroupTerrain, kGroupRobot);
  if (gravel && !gravel_collision_) {
    // Beyond the 16 m field a robot would fall into the void: a plane 5 mm below the lowest possible
    // gravel height continues the ground (inside the field it never carries anything).
    apron_shape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), -A - TerrainGeometry::kApronDrop);
    apron_obj_ = std::make_unique<btCollisionObject>();
    apron_obj_->setCollisionShape(apron_shape_.get());
    apron_obj_->setWorldTransform(btTransform::getIdentity());
    apron_obj_->setRestitution(0);
    world_->addCollisionObject(apron_obj_.get(), kGroupTerrain, kGroupRobot);
  }
}

void BulletWorld::set_body_mass(int body, double mass, double inertia_scale) {
  const btVector3 I = bt(Eigen::Vector3d(S_.frames[static_cast<std::size_t>(body)].principal * inertia_scale));
  if (body == 0) {
    mb_->setBaseMass(mass);
    mb_->setBaseInertia(I);
  } else {
    mb_->getLink(body - 1).m_mass = mass;
    mb_->getLink(body - 1).m_inertiaLocal = I;
  }
}

void BulletWorld::forward() {
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> lo;
  mb_->forwardKinematics(w2l, lo);
  mb_->updateCollisionObjectWorldTransforms(w2l, lo);
}

void BulletWorld::clear_contacts() {
  auto* cache = world_->getBroadphase()->getOverlappingPairCache();
  for (auto& c : colliders_)
    if (c && c->getBroadphaseHandle()) cache->cleanProxyFromPairs(c->getBroadphaseHandle(), dispatcher_.get());
}

// A joint-limit constraint costs two solver rows (each an O(links) response computation) even far
// from the limit, so a joint's constraint is only in the world while the joint is within
// SimConfig::bullet.limit_margin + twice the distance it travels in one step of a limit.
void BulletWorld::update_limits() {
  for (int j = 0; j < kNumJoints; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    const double q = mb_->getJointPos(j), qd = std::abs(mb_->getJointVel(j));
    const double reach = S_.cfg.bullet.limit_margin + 2.0 * qd * S_.cfg.dt;
    const bool need = q - S_.q_lower[uj] < reach || S_.q_upper[uj] - q < reach;
    if (need != limit_active_[uj]) {
      if (need) world_->addMultiBodyConstraint(limits_[uj].get());
      else world_->removeMultiBodyConstraint(limits_[uj].get());
      limit_active_[uj] = need;
    }
  }
}

void BulletWorld::step(const JointArray& tau, const Wrench* wrench, int wrench_body) {
  mb_->clearForcesAndTorques();
  update_limits();
  // Bullet applies link forces at the link frame origin, which is the body's COM here (world frame).
  if (wrench) {
    if (wrench_body == 0) {
      mb_->addBaseForce(bt(wrench->force_W));
      mb_->addBaseTorque(bt(wrench->torque_W));
    } else {
      mb_->addLinkForce(wrench_body - 1, bt(wrench->force_W));
      mb_->addLinkTorque(wrench_body - 1, bt(wrench->torque_W));
    }
  }
  for (int j = 0; j < kNumJoints; ++j) mb_->addJointTorque(j, tau[static_cast<std::size_t>(j)]);
  world_->stepSimulation(S_.cfg.dt, 0, S_.cfg.dt);
  read_contacts();
}

// Contact points of the robot's colliders with the terrain: λ/dt of the normal and both friction
// rows, sign-corrected for which side of the manifold the robot is on.
void BulletWorld::read_contacts() {
  contacts_.clear();
  const int nm = dispatcher_->getNumManifolds();
  const double inv_dt = 1.0 / S_.cfg.dt;
  for (int m = 0; m < nm; ++m) {
    const btPersistentManifold* pm = dispatcher_->getManifoldByIndexInternal(m);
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
      if (pt.getDistance() > kContactDistance) continue;
      const btVector3 F = pt.m_normalWorldOnB * pt.m_appliedImpulse + pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                          pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
      ContactPoint c;
      c.body = body;
      c.f_W = eig(F) * (robot_is_a ? inv_dt : -inv_dt);
      c.p_W = eig(robot_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      contacts_.push_back(c);
    }
  }
}

void BulletWorld::read_bodies(BodyStates& out) const {
  const btMultiBody& mb = *mb_;
  std::array<Eigen::Isometry3d, kNumBodies> X_WM;
  X_WM[0] = eig(mb.getBaseWorldTransform());
  for (int j = 0; j < kNumJoints; ++j) X_WM[static_cast<std::size_t>(j + 1)] = eig(mb.getLink(j).m_cachedWorldTransform);
  btVector3 omega_loc[kNumBodies], vel_loc[kNumBodies];
  mb.compTreeLinkVelocities(omega_loc, vel_loc);
  for (int b = 0; b < kNumBodies; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    out.mass[ub] = b == 0 ? mb.getBaseMass() : mb.getLinkMass(b - 1);
    out.v_WM[ub] = X_WM[ub].linear() * eig(vel_loc[b]);
    out.w_WL[ub] = X_WM[ub].linear() * eig(omega_loc[b]);
    out.p_WM[ub] = X_WM[ub].translation();
    out.X_WL[ub] = X_WM[ub] * S_.frames[ub].X_ML;
  }
}

VecEnv::ContactRowStats BulletWorld::contact_row_stats() const {
  VecEnv::ContactRowStats s;
  if (S_.cfg.bullet.cull_separated_pairs) {
    s.culled_pairs = dispatcher_->culled_pairs();
    s.narrow_phase_pairs = dispatcher_->processed_pairs();
  }
  if (factored_ == nullptr) return s;
  s.factored_rows = factored_->fast_rows();
  s.bullet_manifolds = factored_->fallback_manifolds();
  s.max_response_error = factored_->max_check_error();
  return s;
}

}  // namespace
}  // namespace g1sim::detail
