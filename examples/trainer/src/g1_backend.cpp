// g1_backend.cpp — TrainEnv over g1sim::VecEnv, ReferenceSource over motion::WindowSampler, and the
// library reward pipeline.
#include "trainer/g1_backend.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>

#include "g1sim/g1sim.hpp"
#include "motion/amp_obs.hpp"
#include "motion/kinematics.hpp"
#include "motion/reference_set.hpp"
#include "trainer/library_reward.hpp"

namespace trainer {

std::string default_manifest_path() { return std::string(UNIRELO_MOTION_DATA_DIR_DEFAULT) + "/manifest.txt"; }

namespace {

/// Shared kinematics for both the policy side and the reference side of z.
struct G1Kin {
  motion::Kinematics kin;
  motion::AmpObservation obs;
  explicit G1Kin(const std::string& urdf) : kin(motion::Kinematics::from_urdf_file(urdf)), obs(kin) {}
};

class G1Env final : public TrainEnv {
 public:
  G1Env(const g1sim::SimConfig& sc, std::shared_ptr<G1Kin> kin)
      : sim_(sc), kin_(std::move(kin)), fk_(kin_->kin.make_result()) {
    if (sim_.templates().size() == 0)
      throw std::runtime_error("g1 backend: no fallen-pose templates loaded from '" + sc.templates_path +
                               "' (generate them with g1_make_templates)");
  }
  int num_envs() const override { return sim_.num_envs(); }
  int obs_dim() const override { return g1sim::kObsDim; }
  int action_dim() const override { return g1sim::kNumJoints; }
  int amp_dim() const override { return motion::kAmpObsDim; }
  int num_templates() const override { return sim_.templates().size(); }
  double control_dt() const override { return sim_.config().dt * sim_.config().decimation; }
  void reset(int env, const ResetRequest& r) override {
    g1sim::ResetSpec spec;
    spec.terrain = r.terrain;
    spec.template_index = r.template_index;
    spec.command = Eigen::Vector3d(r.command[0], r.command[1], r.command[2]);
    spec.seed = r.seed;
    spec.yaw = 0;
    sim_.reset(env, spec);
  }
  void step(const float* actions) override { sim_.step(actions); }
  const float* observations() const override { return sim_.observations(); }
  const unirelo::StepSignals<double>& signals(int env) const override { return sim_.signals(env).lib; }
  void amp_frame(int env, float* z) const override {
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
    kin_->obs.compute<float>(f, fk_, z);
  }
  bool blew_up(int env) const override { return sim_.blew_up(env); }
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
    return j.dump();
  }

 private:
  g1sim::VecEnv sim_;
  std::shared_ptr<G1Kin> kin_;
  mutable motion::FkResult fk_;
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
  sc.num_envs = cfg.env.num_envs;
  sc.num_threads = cfg.env.sim_threads > 0 ? cfg.env.sim_threads : cfg.run.threads;
  sc.seed = cfg.run.seed;
  sc.templates_path = cfg.env.templates_path.empty() ? g1sim::default_templates_path() : cfg.env.templates_path;
  sc.dr.enabled = cfg.env.domain_randomization;
  sc.episode_seconds = cfg.env.episode_seconds;
  sc.log_blowups = false;
  auto kin = std::make_shared<G1Kin>(sc.model_path.empty() ? g1sim::default_model_path() : sc.model_path);
  G1Parts p;
  p.env = std::make_unique<G1Env>(sc, kin);
  p.refs = std::make_unique<G1Reference>(cfg.env.clips_path.empty() ? default_manifest_path() : cfg.env.clips_path,
                                         kin, cfg.variant == Variant::kSingleScale);
  p.reward = make_library_reward(cfg.env.num_envs, cfg);
  return p;
}

}  // namespace trainer
