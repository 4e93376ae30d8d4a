// g1_backend.cpp — TrainEnv over g1sim::VecEnv, ReferenceSource over motion::WindowSampler, and the
// library reward pipeline.
#include "trainer/g1_backend.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <stdexcept>

#include "g1sim/g1sim.hpp"
#include "motion/amp_obs.hpp"
#include "motion/clip.hpp"
#include "motion/kinematics.hpp"
#include "motion/reference_set.hpp"
#include "trainer/library_reward.hpp"

namespace trainer {

std::string default_manifest_path() { return std::string(UNIRELO_MOTION_DATA_DIR_DEFAULT) + "/manifest.txt"; }

/// The get-up clips of the manifest (whole files tagged recovery), for reference-state starts.
std::vector<motion::MotionClip> load_start_clips(const std::string& manifest_path) {
  const motion::Manifest m = motion::load_manifest(manifest_path);
  std::vector<motion::MotionClip> out;
  std::vector<std::string> seen;
  for (const auto& c : m.clips) {
    if (c.tag != motion::ClipTag::kRecovery) continue;
    if (std::find(seen.begin(), seen.end(), c.file) != seen.end()) continue;
    seen.push_back(c.file);
    const std::string path = c.file.size() > 0 && c.file[0] == '/' ? c.file : m.dir + "/" + c.file;
    out.push_back(motion::load_lafan_g1_csv(path, c.fps));
  }
  return out;
}

namespace {

/// Shared kinematics for both the policy side and the reference side of z.
struct G1Kin {
  motion::Kinematics kin;
  motion::AmpObservation obs;
  explicit G1Kin(const std::string& urdf) : kin(motion::Kinematics::from_urdf_file(urdf)), obs(kin) {}
};

class G1Env final : public TrainEnv {
 public:
  G1Env(const g1sim::SimConfig& sc, std::shared_ptr<G1Kin> kin, bool privileged, std::vector<motion::MotionClip> clips)
      : sim_(sc), kin_(std::move(kin)), privileged_(privileged), clips_(std::move(clips)) {
    if (sim_.templates().size() == 0)
      throw std::runtime_error("g1 backend: no fallen-pose templates loaded from '" + sc.templates_path +
                               "' (generate them with g1_make_templates)");
    const int n = sim_.num_envs();
    for (int e = 0; e < n; ++e) fk_.push_back(kin_->kin.make_result());
    amp_.assign(static_cast<std::size_t>(n) * motion::kAmpObsDim, 0.f);
    wrench_.resize(static_cast<std::size_t>(n));
    res_.num_envs = n;
    res_.actor_dim = sim_.obs_dim();
    res_.critic_dim = critic_obs_dim();
    res_.amp_dim = motion::kAmpObsDim;
    res_.amp_frames = amp_.data();
    res_.signals.resize(static_cast<std::size_t>(n));
    res_.blew_up.assign(static_cast<std::size_t>(n), 0);
    if (sc.gait_clock.enabled) res_.gait_phase.assign(static_cast<std::size_t>(n), -1.0);
    for (int e = 0; e < n; ++e) refresh(e);
    refresh_views();
  }
  int num_envs() const override { return sim_.num_envs(); }
  int obs_dim() const override { return sim_.obs_dim(); }
  int critic_obs_dim() const override { return privileged_ ? sim_.critic_obs_dim() : sim_.obs_dim(); }
  int action_dim() const override { return g1sim::kNumJoints; }
  int amp_dim() const override { return motion::kAmpObsDim; }
  std::string amp_feature_name(int d) const override { return motion::amp_feature_name(d); }
  int num_templates() const override { return sim_.templates().size(); }
  std::string template_posture(int j) const override { return g1sim::posture_name(sim_.templates()[j].posture); }
  int num_start_clips() const override { return static_cast<int>(clips_.size()); }
  std::string start_clip_name(int k) const override { return clips_.at(static_cast<std::size_t>(k)).name; }
  double control_dt() const override { return sim_.config().dt * sim_.config().decimation; }

  const StepResult& reset(int env, const ResetRequest& r) override {
    g1sim::ResetSpec spec;
    spec.terrain = r.terrain;
    spec.template_index = r.template_index;
    spec.command = Eigen::Vector3d(r.command[0], r.command[1], r.command[2]);
    spec.seed = r.seed;
    spec.yaw = 0;
    if (r.clip >= 0)
      sim_.reset_to_state(env, spec, clip_state(r.clip, r.phase, r.terrain), /*place_on_ground=*/true);
    else
      sim_.reset(env, spec);
    refresh(env);
    refresh_views();
    res_.blew_up[static_cast<std::size_t>(env)] = 0;
    return res_;
  }
  const StepResult& step(const float* actions, const Wrench* assist) override {
    if (assist != nullptr) {
      for (std::size_t e = 0; e < wrench_.size(); ++e) {
        wrench_[e].force_W = Eigen::Vector3d(assist[e].force_W[0], assist[e].force_W[1], assist[e].force_W[2]);
        wrench_[e].torque_W = Eigen::Vector3d(assist[e].torque_W[0], assist[e].torque_W[1], assist[e].torque_W[2]);
      }
      sim_.step(actions, wrench_.data());
    } else {
      sim_.step(actions);
    }
    for (int e = 0; e < sim_.num_envs(); ++e) {
      refresh(e);
      res_.blew_up[static_cast<std::size_t>(e)] = sim_.blew_up(e) ? 1 : 0;
    }
    refresh_views();
    return res_;
  }
  const StepResult& result() const override { return res_; }
  RobotState state(int env) const override {
    const g1sim::RobotState x = sim_.state(env);
    RobotState out;
    out.p_WB = {x.p_WB.x(), x.p_WB.y(), x.p_WB.z()};
    out.quat_WB = {x.quat_WB.w(), x.quat_WB.x(), x.quat_WB.y(), x.quat_WB.z()};
    out.v_WB = {x.v_WB.x(), x.v_WB.y(), x.v_WB.z()};
    out.w_WB = {x.w_WB.x(), x.w_WB.y(), x.w_WB.z()};
    out.q.assign(x.q.begin(), x.q.end());
    out.qd.assign(x.qd.begin(), x.qd.end());
    out.contact_mask = sim_.signals(env).undesired_contact_mask;
    return out;
  }
  long total_blowups() const override { return sim_.blowups(); }
  std::string policy_metadata_json() const override {
    nlohmann::json j;
    j["robot"] = "unitree_g1_29dof";
    std::vector<std::string> names;
    for (const char* n : g1sim::joint_names()) names.emplace_back(n);
    j["joint_names"] = names;
    j["joint_order"] = "unitree motor order 0-28";
    const auto q0 = g1sim::default_pose();
    j["default_joint_angles"] = std::vector<double>(q0.begin(), q0.end());
    j["action_scale"] = sim_.config().action_scale;
    j["action_to_target"] = "q_target = default_joint_angles + action_scale * action";
    j["kp"] = std::vector<double>(sim_.config().gains.kp.begin(), sim_.config().gains.kp.end());
    j["kd"] = std::vector<double>(sim_.config().gains.kd.begin(), sim_.config().gains.kd.end());
    j["control_hz"] = 1.0 / control_dt();
    j["pd_hz"] = 1.0 / sim_.config().dt;
    j["history_length"] = g1sim::kHistory;
    j["frame_dim"] = g1sim::kFrameDim;
    j["history_order"] = "newest frame first";
    j["observation_frame_slices"] = {
        {"q_minus_default", {g1sim::kObsQ, g1sim::kObsQ + 29}},
        {"qd", {g1sim::kObsQd, g1sim::kObsQd + 29}},
        {"projected_gravity", {g1sim::kObsGb, g1sim::kObsGb + 3}},
        {"base_angular_velocity", {g1sim::kObsWb, g1sim::kObsWb + 3}},
        {"previous_action", {g1sim::kObsPrevAction, g1sim::kObsPrevAction + 29}},
        {"command", {g1sim::kObsCommand, g1sim::kObsCommand + 3}}};
    j["obs_dim"] = sim_.obs_dim();
    const g1sim::GaitClock& clock = sim_.config().gait_clock;
    if (clock.enabled)
      j["gait_clock"] = {{"period_s", clock.period},
                         {"min_command", clock.min_command},
                         {"rows", {g1sim::kObsDim, g1sim::kObsDim + g1sim::kClockDim}},
                         {"definition", "phase = (t / period_s) mod 1, t = seconds since the episode start; rows "
                                        "[sin 2 pi phase, cos 2 pi phase] after the history while |(vx, vy)| or "
                                        "|wz| of the command exceeds min_command (always when it is negative), else 0"}};
    return j.dump();
  }

 private:
  /// Clip k's frame at phase ∈ [0, 1] as a state at rest, its orientation carried onto the terrain
  /// frame (slopes: rotated about y so the clip's floor becomes the slope).
  g1sim::RobotState clip_state(int k, double phase, unirelo::Terrain terrain) const {
    const auto& c = clips_.at(static_cast<std::size_t>(k));
    const int f = std::clamp(static_cast<int>(std::lround(phase * (c.num_frames() - 1))), 0, c.num_frames() - 1);
    g1sim::RobotState x;
    const Eigen::Quaterniond R_WT(g1sim::slope_rotation(terrain, sim_.config().slope_scale));
    x.p_WB = R_WT * c.p_WR.col(f);
    x.quat_WB = (R_WT * c.orientation(f)).normalized();
    x.v_WB.setZero();
    x.w_WB.setZero();
    for (int j = 0; j < g1sim::kNumJoints; ++j) {
      x.q[static_cast<std::size_t>(j)] = c.q(j, f);
      x.qd[static_cast<std::size_t>(j)] = 0;
    }
    return x;
  }
  void refresh(int env) {
    const auto& s = sim_.signals(env);
    motion::AmpFrame f;
    f.p_WR = s.p_WB;
    f.q_WR = s.quat_WB;
    f.v_WR = s.v_WR;
    f.w_WR = s.w_WR;
    f.q = s.q.data();
    f.qd = s.qd.data();
    f.terrain_height = s.terrain_height_under_base;
    f.n_W = s.n_W;
    kin_->obs.compute<float>(f, fk_[static_cast<std::size_t>(env)], amp_.data() + static_cast<std::size_t>(env) * motion::kAmpObsDim);
    res_.signals[static_cast<std::size_t>(env)] = &s.lib;
    if (!res_.gait_phase.empty()) res_.gait_phase[static_cast<std::size_t>(env)] = s.gait_phase;
  }
  void refresh_views() {
    res_.actor_obs = sim_.observations();
    res_.critic_obs = privileged_ ? sim_.critic_observations() : sim_.observations();
  }

  g1sim::VecEnv sim_;
  std::shared_ptr<G1Kin> kin_;
  bool privileged_;
  std::vector<motion::MotionClip> clips_;
  std::vector<motion::FkResult> fk_;
  std::vector<float> amp_;
  std::vector<g1sim::Wrench> wrench_;
  StepResult res_;
};

class G1Reference final : public ReferenceSource {
 public:
  G1Reference(const std::string& manifest_path, std::shared_ptr<G1Kin> kin, bool single_scale)
      : kin_(std::move(kin)), set_(motion::load_manifest(manifest_path), kin_->obs), single_(single_scale) {
    for (std::size_t i = 0; i < set_.segments().size(); ++i) all_.push_back(static_cast<int>(i));
    if (all_.empty()) throw std::runtime_error(manifest_path + ": the manifest holds no reference segments");
  }
  int amp_dim() const override { return motion::kAmpObsDim; }
  void sample(int horizon, int count, std::uint64_t seed, float* out) override {
    std::vector<int> ids;
    if (single_) {
      ids = all_;
    } else if (horizon == set_.manifest().horizon[0]) {
      ids = set_.segments_for(motion::AmpBranch::kFrame);
    } else if (horizon == set_.manifest().horizon[1]) {
      ids = set_.segments_for(motion::AmpBranch::kSeq);
    } else if (horizon == set_.manifest().horizon[2]) {
      ids = set_.segments_for(motion::AmpBranch::kGait);
    } else {
      ids = all_;
    }
    motion::WindowSampler ws(set_, ids, horizon, seed);
    ws.sample(count, out);
  }
  void sample_frames(int count, std::uint64_t seed, float* out) override {
    motion::WindowSampler ws(set_, all_, 1, seed);
    ws.sample(count, out);
  }

 private:
  std::shared_ptr<G1Kin> kin_;
  motion::ReferenceMotionSet set_;
  bool single_;
  std::vector<int> all_;
};

}  // namespace

G1Parts make_g1_parts(const TrainConfig& cfg) {
  g1sim::SimConfig sc;
  sc.physics = g1sim::physics_from_name(cfg.env.backend);
  if (!g1sim::has_physics(sc.physics))
    throw std::runtime_error(std::string("env.backend '") + g1sim::physics_name(sc.physics) +
                             "': this build has no MuJoCo (install libmujoco-dev and reconfigure)");
  sc.num_envs = cfg.env.num_envs;
  sc.num_threads = cfg.env.sim_threads > 0 ? cfg.env.sim_threads : cfg.run.threads;
  sc.seed = cfg.run.seed;
  sc.templates_path = cfg.env.templates_path.empty() ? g1sim::default_templates_path() : cfg.env.templates_path;
  sc.dr.enabled = cfg.env.domain_randomization;
  sc.dr.pushes = cfg.env.pushes;
  sc.episode_seconds = cfg.env.episode_seconds;
  sc.log_blowups = false;
  sc.action_scale = cfg.env.action_scale;
  sc.gait_clock.enabled = cfg.env.gait_clock;
  sc.gait_clock.period = cfg.env.gait_period;
  sc.gait_clock.min_command = cfg.env.gait_min_command;
  sc.slope_scale = cfg.env.slope_scale;
  auto kin = std::make_shared<G1Kin>(sc.model_path.empty() ? g1sim::default_model_path() : sc.model_path);
  const std::string manifest = cfg.env.clips_path.empty() ? default_manifest_path() : cfg.env.clips_path;
  G1Parts p;
  p.env = std::make_unique<G1Env>(sc, kin, cfg.policy.privileged_critic,
                                  cfg.start.clip_fraction > 0 ? load_start_clips(manifest) : std::vector<motion::MotionClip>{});
  p.refs = std::make_unique<G1Reference>(manifest, kin, cfg.variant == Variant::kSingleScale);
  p.reward = make_library_reward(cfg.env.num_envs, cfg, p.env->control_dt());
  return p;
}

}  // namespace trainer
