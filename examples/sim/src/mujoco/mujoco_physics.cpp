// mujoco_physics.cpp — PhysicsWorld on MuJoCo 2.2: one mjModel copy and one mjData per world.
//
// Stepping keeps MuJoCo's split step: after every state change or step the position and velocity
// stages (mj_step1) are current, so the readers see the new state and a step runs only mj_step2
// (forces, constraint solve, Euler integration). Contacts are read between mj_step2 and the next
// mj_step1: the points detected at the start of the step with the forces of that step, as Bullet's
// manifold points are.
#include "mujoco_physics.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "mjcf.hpp"

namespace g1sim::detail {

namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// MuJoCo reports errors through a process-wide hook whose default ends the process. Ours throws;
// every MuJoCo call that can raise one (compile, step with an exhausted stack) is ours to catch.
void mj_error_to_exception(const char* msg) { throw std::runtime_error(std::string("MuJoCo: ") + msg); }
// MuJoCo's default warning hook prints and appends to MUJOCO_LOG.TXT in the working directory. Its
// warnings are also counted in mjData::warning, which the world reads after every step (diverged():
// the task counts a blow-up), so the hook stays silent.
void mj_warning_ignored(const char*) {}

Eigen::Vector3d v3(const mjtNum* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

// What every world shares: the compiled model and the index maps between our numbering and MuJoCo's.
struct MjShared {
  const ModelDesc& model;
  const SimConfig& cfg;
  ModelPtr base;
  std::array<int, kNumBodies> mj_body{};     // our body → MuJoCo body id
  std::vector<int> our_body;                  // MuJoCo body id → our body (−1 for the world)
  std::array<int, kNumJoints> qpos_adr{}, dof_adr{};
  int plane_geom = -1, hfield_geom = -1, apron_geom = -1, hfield = -1;
  std::array<Eigen::Vector3d, kNumBodies> inertia0;  // compiled principal inertia of each body
};

class MujocoWorld final : public PhysicsWorld {
 public:
  explicit MujocoWorld(const MjShared& s) : S_(s), m_(mj_copyModel(nullptr, s.base.get())) {
    if (!m_) throw std::runtime_error("MuJoCo: mj_copyModel failed");
    d_.reset(mj_makeData(m_.get()));
    if (!d_) throw std::runtime_error("MuJoCo: mj_makeData failed");
    contacts_.reserve(64);
    stale_ = true;
  }

  void set_terrain(const TerrainGeometry& terrain) override {
    const bool gravel = terrain.kind() == unirelo::Terrain::kGravel;
    enable_geom(S_.plane_geom, !gravel);
    enable_geom(S_.hfield_geom, gravel);
    enable_geom(S_.apron_geom, gravel);
    if (!gravel) {
      // The plane's normal (−sin θ, 0, cos θ) is its local z turned by −θ about y.
      const Eigen::Quaterniond q(terrain.R_WT());
      mjtNum* gq = m_->geom_quat + 4 * S_.plane_geom;
      gq[0] = q.w(), gq[1] = q.x(), gq[2] = q.y(), gq[3] = q.z();
    } else {
      terrain_heights_changed(terrain);
    }
    stale_ = true;
  }

  void terrain_heights_changed(const TerrainGeometry& terrain) override {
    if (terrain.kind() != unirelo::Terrain::kGravel) return;
    constexpr int n = TerrainGeometry::kGridN;
    const double A = std::max(terrain.amplitude(), 1e-6);
    const auto& h = terrain.heights();
    float* data = m_->hfield_data + m_->hfield_adr[S_.hfield];
    // The geom is turned 90° about z: MuJoCo's grid point (row r, column c) lies at world
    // (x, y) = (R − r·dy, c·dx − R), i.e. TerrainGeometry's vertex (i, j) = (n−1−r, c).
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const double z = h[static_cast<std::size_t>(c * n + (n - 1 - r))];
        data[r * n + c] = static_cast<float>(std::clamp((z + A) / (2 * A), 0.0, 1.0));
      }
    stale_ = true;
  }

  void set_friction(double mu) override {
    for (int g : {S_.plane_geom, S_.hfield_geom, S_.apron_geom}) m_->geom_friction[3 * g] = mu;
  }

  void set_body_mass(int body, double mass, double inertia_scale) override {
    const int b = S_.mj_body[static_cast<std::size_t>(body)];
    m_->body_mass[b] = mass;
    const Eigen::Vector3d I = S_.inertia0[static_cast<std::size_t>(body)] * inertia_scale;
    for (int k = 0; k < 3; ++k) m_->body_inertia[3 * b + k] = I[k];
    const_stale_ = true;
  }

  void set_joint_state(const JointArray& q, const JointArray& qd) override {
    for (int j = 0; j < kNumJoints; ++j) {
      d_->qpos[S_.qpos_adr[static_cast<std::size_t>(j)]] = q[static_cast<std::size_t>(j)];
      d_->qvel[S_.dof_adr[static_cast<std::size_t>(j)]] = qd[static_cast<std::size_t>(j)];
    }
    stale_ = true;
  }
  void set_joint_velocity(int joint, double qd) override {
    d_->qvel[S_.dof_adr[static_cast<std::size_t>(joint)]] = qd;
    stale_ = true;
  }
  void set_base_pose(const Eigen::Isometry3d& X_WB) override {
    // Keep the pelvis COM velocity across a pose change, as Bullet's base velocity (at the COM) does.
    const Eigen::Vector3d v_com = base_com_velocity(), w = base_angular_velocity();
    const Eigen::Quaterniond q(X_WB.linear());
    for (int k = 0; k < 3; ++k) d_->qpos[k] = X_WB.translation()[k];
    d_->qpos[3] = q.w(), d_->qpos[4] = q.x(), d_->qpos[5] = q.y(), d_->qpos[6] = q.z();
    write_base_velocity(v_com, w);
    stale_ = true;
  }
  void set_base_velocity(const Eigen::Vector3d& v_WM0, const Eigen::Vector3d& w_WB) override {
    write_base_velocity(v_WM0, w_WB);
    stale_ = true;
  }
  void add_base_velocity(const Eigen::Vector3d& dv_W) override {
    for (int k = 0; k < 3; ++k) d_->qvel[k] += dv_W[k];  // a uniform translation: origin and COM alike
    stale_ = true;
  }
  void clear_contacts() override {
    mju_zero(d_->qacc_warmstart, m_->nv);  // MuJoCo's only state carried between steps
    contacts_.clear();
  }

  void step(const JointArray& tau, const Wrench* wrench, int wrench_body) override {
    refresh();
    mju_zero(d_->qfrc_applied, m_->nv);
    mju_zero(d_->xfrc_applied, 6 * m_->nbody);
    for (int j = 0; j < kNumJoints; ++j) d_->qfrc_applied[S_.dof_adr[static_cast<std::size_t>(j)]] = tau[static_cast<std::size_t>(j)];
    if (wrench) {  // MuJoCo applies xfrc_applied at the body's COM, world frame
      mjtNum* x = d_->xfrc_applied + 6 * S_.mj_body[static_cast<std::size_t>(wrench_body)];
      for (int k = 0; k < 3; ++k) x[k] = wrench->force_W[k], x[3 + k] = wrench->torque_W[k];
    }
    mj_step2(m_.get(), d_.get());
    read_contacts();
    mj_step1(m_.get(), d_.get());
    // MuJoCo resets a world whose qpos/qvel/qacc went bad and counts a warning: that is a blow-up.
    int bad = 0;
    for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC}) bad += d_->warning[w].number;
    diverged_ = bad != bad_seen_;
    bad_seen_ = bad;
  }
  bool diverged() const override { return diverged_; }

  void joint_state(JointArray& q, JointArray& qd) const override {
    for (int j = 0; j < kNumJoints; ++j) {
      q[static_cast<std::size_t>(j)] = d_->qpos[S_.qpos_adr[static_cast<std::size_t>(j)]];
      qd[static_cast<std::size_t>(j)] = d_->qvel[S_.dof_adr[static_cast<std::size_t>(j)]];
    }
  }
  Eigen::Isometry3d link_pose(int body) const override {
    refresh();
    const int b = S_.mj_body[static_cast<std::size_t>(body)];
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = v3(d_->xpos + 3 * b);
    X.linear() = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(d_->xmat + 9 * b);
    return X;
  }
  void read_bodies(BodyStates& out) const override {
    refresh();
    for (int i = 0; i < kNumBodies; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const int b = S_.mj_body[ui];
      out.X_WL[ui] = link_pose(i);
      out.p_WM[ui] = v3(d_->xipos + 3 * b);
      mjtNum vel[6];
      mj_objectVelocity(m_.get(), d_.get(), mjOBJ_BODY, b, vel, 0);  // (angular, linear) at the COM, world axes
      out.w_WL[ui] = v3(vel);
      out.v_WM[ui] = v3(vel + 3);
      out.mass[ui] = m_->body_mass[b];
    }
  }
  const std::vector<ContactPoint>& contacts() const override { return contacts_; }

 private:
  void enable_geom(int g, bool on) {
    m_->geom_contype[g] = 0;
    m_->geom_conaffinity[g] = on ? 1 : 0;
  }

  // Pelvis COM velocity from the free joint's (origin velocity, world; angular velocity, local).
  Eigen::Vector3d base_angular_velocity() const {
    const Eigen::Quaterniond q(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]);
    return q.normalized() * v3(d_->qvel + 3);
  }
  Eigen::Vector3d base_com_velocity() const {
    const Eigen::Quaterniond q(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]);
    const Eigen::Vector3d r = q.normalized() * S_.model.bodies[0].com;  // origin → COM, world
    return v3(d_->qvel) + base_angular_velocity().cross(r);
  }
  void write_base_velocity(const Eigen::Vector3d& v_com, const Eigen::Vector3d& w_W) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]).normalized();
    const Eigen::Vector3d r = q * S_.model.bodies[0].com;
    const Eigen::Vector3d v_origin = v_com - w_W.cross(r);
    const Eigen::Vector3d w_local = q.conjugate() * w_W;
    for (int k = 0; k < 3; ++k) d_->qvel[k] = v_origin[k], d_->qvel[3 + k] = w_local[k];
  }

  // Brings the derived model constants (after mass changes) and the position/velocity stages (after
  // state changes) up to date. Logically const: the readers see the state that was set.
  void refresh() const {
    if (const_stale_) {
      if (!scratch_) scratch_.reset(mj_makeData(m_.get()));
      mj_setConst(m_.get(), scratch_.get());
      const_stale_ = false;
      stale_ = true;
    }
    if (!stale_) return;
    mj_step1(m_.get(), d_.get());
    stale_ = false;
  }

  void read_contacts() {
    contacts_.clear();
    for (int i = 0; i < d_->ncon; ++i) {
      const mjContact& c = d_->contact[i];
      const int b1 = m_->geom_bodyid[c.geom1], b2 = m_->geom_bodyid[c.geom2];
      const bool robot_is_2 = b1 == 0;  // the terrain geoms belong to the world body
      const int rb = robot_is_2 ? b2 : b1;
      if ((b1 == 0) == (b2 == 0)) continue;  // not a robot–terrain pair
      if (c.dist > kContactDistance) continue;
      ContactPoint p;
      p.body = S_.our_body[static_cast<std::size_t>(rb)];
      p.p_W = v3(c.pos);
      if (c.efc_address >= 0) {
        mjtNum f[6];
        mj_contactForce(m_.get(), d_.get(), i, f);
        // Contact frame rows: normal (geom1 → geom2), two tangents; the force acts on geom2.
        const Eigen::Vector3d F = f[0] * v3(c.frame) + f[1] * v3(c.frame + 3) + f[2] * v3(c.frame + 6);
        p.f_W = robot_is_2 ? F : Eigen::Vector3d(-F);
      }
      contacts_.push_back(p);
    }
  }

  const MjShared& S_;
  ModelPtr m_;
  DataPtr d_;
  mutable DataPtr scratch_;
  mutable bool stale_ = true, const_stale_ = false;
  bool diverged_ = false;
  int bad_seen_ = 0;
  std::vector<ContactPoint> contacts_;
};

class MujocoBackend final : public PhysicsBackend {
 public:
  MujocoBackend(const ModelDesc& model, const SimConfig& cfg) : shared_{model, cfg, nullptr, {}, {}, {}, {}, -1, -1, -1, -1, {}} {
    static std::once_flag hook;
    std::call_once(hook, [] {
      mju_user_error = mj_error_to_exception;
      mju_user_warning = mj_warning_ignored;
    });
    const std::string xml = make_g1_mjcf(model, cfg);
    auto vfs = std::make_unique<mjVFS>();  // ~2 MB of file-name table: not on the stack
    mj_defaultVFS(vfs.get());
    const char* name = "g1_29dof.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
      mj_deleteVFS(vfs.get());
      throw std::runtime_error("MuJoCo: cannot allocate the in-memory MJCF file");
    }
    const int fi = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[fi], xml.data(), xml.size());
    char err[1000] = "";
    shared_.base.reset(mj_loadXML(name, vfs.get(), err, sizeof(err)));
    mj_deleteVFS(vfs.get());
    if (!shared_.base) throw std::runtime_error(std::string("MuJoCo: the G1 MJCF does not compile: ") + err);
    const mjModel* m = shared_.base.get();
    shared_.our_body.assign(static_cast<std::size_t>(m->nbody), -1);
    for (int i = 0; i < kNumBodies; ++i) {
      const auto& b = model.bodies[static_cast<std::size_t>(i)];
      const int id = mj_name2id(m, mjOBJ_BODY, b.name.c_str());
      if (id < 0) throw std::runtime_error("MuJoCo: body '" + b.name + "' missing from the compiled model");
      shared_.mj_body[static_cast<std::size_t>(i)] = id;
      shared_.our_body[static_cast<std::size_t>(id)] = i;
      shared_.inertia0[static_cast<std::size_t>(i)] = v3(m->body_inertia + 3 * id);
      if (i == 0) continue;
      const int jid = mj_name2id(m, mjOBJ_JOINT, b.joint_name.c_str());
      if (jid < 0) throw std::runtime_error("MuJoCo: joint '" + b.joint_name + "' missing from the compiled model");
      shared_.qpos_adr[static_cast<std::size_t>(i - 1)] = m->jnt_qposadr[jid];
      shared_.dof_adr[static_cast<std::size_t>(i - 1)] = m->jnt_dofadr[jid];
    }
    shared_.plane_geom = mj_name2id(m, mjOBJ_GEOM, kMjPlaneGeom);
    shared_.hfield_geom = mj_name2id(m, mjOBJ_GEOM, kMjHfieldGeom);
    shared_.apron_geom = mj_name2id(m, mjOBJ_GEOM, kMjApronGeom);
    shared_.hfield = mj_name2id(m, mjOBJ_HFIELD, kMjHfieldAsset);
    if (shared_.plane_geom < 0 || shared_.hfield_geom < 0 || shared_.apron_geom < 0 || shared_.hfield < 0)
      throw std::runtime_error("MuJoCo: terrain geoms missing from the compiled model");
  }
  std::unique_ptr<PhysicsWorld> make_world() const override { return std::make_unique<MujocoWorld>(shared_); }

 private:
  MjShared shared_;
};

}  // namespace

std::unique_ptr<PhysicsBackend> make_mujoco_backend(const ModelDesc& model, const SimConfig& cfg) {
  return std::make_unique<MujocoBackend>(model, cfg);
}

}  // namespace g1sim::detail
