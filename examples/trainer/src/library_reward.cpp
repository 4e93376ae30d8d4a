// library_reward.cpp — the library pipeline as the trainer's RewardStage.
#include "trainer/library_reward.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "g1_common/joint_names.hpp"
#include "gait_reference.hpp"
#include "posture_cost.hpp"
#include "tracking_cost.hpp"
#include "trainer/rl_core.hpp"
#include "unirelo/metrics.hpp"
#include "unirelo/pipeline.hpp"

namespace trainer {
namespace {

using B = unirelo::RewardBreakdown<double>;

struct LoggedTerm {
  const char* name;
  int row;
};
// Every term of the breakdown that is a reward component or a TCG diagnostic (α is logged apart).
constexpr LoggedTerm kTerms[] = {
    {"total", B::kRowTotal},          {"task", B::kRowTask},
    {"rise", B::kRowRise},            {"cmd", B::kRowCmd},
    {"tcg", B::kRowTcg},              {"feas", B::kRowFeas},
    {"potential", B::kRowPotential},  {"style", B::kRowStyle},
    {"reg_total", B::kRowRegTotal},   {"reg_action_rate", B::kRowRegActionRate},
    {"reg_joint_vel", B::kRowRegJointVel}, {"reg_torque", B::kRowRegTorque},
    {"reg_joint_limit", B::kRowRegJointLimit}, {"reg_collision", B::kRowRegCollision},
    {"energy", B::kRowEnergy},        {"margin", B::kRowMargin},
    {"num_contacts", B::kRowNumContacts}, {"zeta", B::kRowZeta},
    {"viable", B::kRowViable}};
constexpr int kNumTerms = static_cast<int>(sizeof kTerms / sizeof kTerms[0]);

class LibraryReward final : public RewardStage {
 public:
  LibraryReward(int n, const TrainConfig& cfg, double control_dt)
      : n_(n), dt_(control_dt), tracker_(n), out_(static_cast<std::size_t>(unirelo::kRewardRows) * n, 0.0) {
    p_.gate_mode = cfg.variant == Variant::kHardGated
                       ? unirelo::GateMode::kHard
                       : (cfg.variant == Variant::kSingleScale ? unirelo::GateMode::kSingle : unirelo::GateMode::kContinuous);
    p_.use_tcg = cfg.variant != Variant::kNoTcg;
    p_.task.blend = cfg.reward.task_blend == "retain_rise" ? unirelo::TaskBlend::kRetainRise : unirelo::TaskBlend::kPaper;
    p_.task.rise_form = cfg.reward.rise_form == "product" ? unirelo::RiseForm::kProduct : unirelo::RiseForm::kSum;
    p_.task.sigma_lin = cfg.reward.sigma_lin;
    p_.task.sigma_yaw = cfg.reward.sigma_yaw;
    p_.task.w_lin *= cfg.reward.cmd_scale * cfg.reward.lin_scale;
    p_.task.w_yaw *= cfg.reward.cmd_scale * cfg.reward.yaw_scale;
    if (cfg.amp.rho >= 0) p_.rho = cfg.amp.rho;
    p_.tcg.gamma = cfg.ppo.gamma;
    const MethodConfig& m = cfg.method;  // the method's open numbers (Eqs. 8-10)
    p_.feasibility.w_c = m.w_c;
    p_.feasibility.w_m = m.w_m;
    p_.feasibility.w_k = m.w_k;
    p_.feasibility.w_s = m.w_s;
    p_.feasibility.w_d = m.w_d;
    p_.feasibility.f_n_min = m.f_n_min;
    p_.feasibility.k_h = m.zeta_k_h;
    p_.feasibility.h_s = m.zeta_h_s;
    p_.feasibility.k_o = m.zeta_k_o;
    p_.feasibility.o_s = m.zeta_o_s;
    for (int i = 0; i < 6; ++i) p_.energy.beta[i] = m.beta[static_cast<std::size_t>(i)];
    p_.energy.m_star = m.m_star;
    p_.energy.h_star = m.h_star;
    p_.energy.o_star = m.o_star;
    p_.energy.e_tol = m.e_tol;
    p_.energy.e_norm = m.e_norm;
    p_.tcg.lambda_pot = m.lambda_pot;
    collision_after_upright_ = cfg.reward.collision_after_upright;
    free_joint_weight_ = cfg.reward.free_joint_weight;
    free_pen_.assign(static_cast<std::size_t>(n), 0.0);
    upper_weight_ = cfg.reward.upper_posture;
    if (cfg.reward.upper_pose.size() == upper_pose_.size()) std::copy(cfg.reward.upper_pose.begin(), cfg.reward.upper_pose.end(), upper_pose_.begin());
    upper_pen_.assign(static_cast<std::size_t>(n), 0.0);
    upper_vel_weight_ = cfg.reward.upper_velocity;
    upper_vel_pen_.assign(static_cast<std::size_t>(n), 0.0);
    track_sq_weight_ = cfg.reward.track_sq;
    track_sq_pen_.assign(static_cast<std::size_t>(n), 0.0);
    air_weight_ = cfg.reward.feet_air_time;
    air_target_ = cfg.reward.air_time_target;
    air_.assign(static_cast<std::size_t>(2) * n, 0.0);
    air_pay_.assign(static_cast<std::size_t>(n), 0.0);
    single_weight_ = cfg.reward.single_stance;
    single_pay_.assign(static_cast<std::size_t>(n), 0.0);
    slip_weight_ = cfg.reward.foot_slip;
    slip_pen_.assign(static_cast<std::size_t>(n), 0.0);
    clock_.contact = cfg.reward.gait_contact;
    clock_.stance = cfg.reward.gait_stance;
    clock_.offset = cfg.reward.gait_offset;
    clock_.swing = cfg.reward.swing_height;
    clock_.target = cfg.reward.swing_target;
    clock_.unload = cfg.reward.swing_unload;
    joint_ref_weight_ = cfg.reward.gait_joint_ref;
    joint_ref_ = swing_reference(cfg.reward, cfg.reward.gait_joint_amp);
    joint_ref_pay_.assign(static_cast<std::size_t>(n), 0.0);
    hold_len_ = static_cast<int>(std::lround(cfg.reward.alpha_hold / control_dt));
    ring_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(std::max(hold_len_, 0)), kUnknown);
    unload_pen_.assign(static_cast<std::size_t>(n), 0.0);
    contact_pay_.assign(static_cast<std::size_t>(n), 0.0);
    swing_pen_.assign(static_cast<std::size_t>(n), 0.0);
    walk_.assign(static_cast<std::size_t>(n), 1.0);
    // The aids' log columns, in this order: an aid has one while its weight is > 0, and for the
    // whole run when the schedule sets its key (a stage may not change the log's columns).
    const auto aid = [&](const char* name, const char* key, double w, const std::vector<double>* column) {
      if (w > 0 || schedule_sets(cfg, key)) aids_.push_back({name, column});
    };
    aid("free_joint", "reward.free_joint_weight", free_joint_weight_, &free_pen_);
    aid("feet_air", "reward.feet_air_time", air_weight_, &air_pay_);
    aid("single_stance", "reward.single_stance", single_weight_, &single_pay_);
    aid("foot_slip", "reward.foot_slip", slip_weight_, &slip_pen_);
    aid("gait_contact", "reward.gait_contact", clock_.contact, &contact_pay_);
    aid("swing_height", "reward.swing_height", clock_.swing, &swing_pen_);
    aid("swing_unload", "reward.swing_unload", clock_.unload, &unload_pen_);
    aid("gait_joint_ref", "reward.gait_joint_ref", joint_ref_weight_, &joint_ref_pay_);
    aid("upper_posture", "reward.upper_posture", upper_weight_, &upper_pen_);
    aid("track_sq", "reward.track_sq", track_sq_weight_, &track_sq_pen_);
    aid("upper_velocity", "reward.upper_velocity", upper_vel_weight_, &upper_vel_pen_);
    unirelo::validate(p_);
  }
  std::vector<std::string> term_names() const override {
    std::vector<std::string> v;
    for (const auto& t : kTerms) v.emplace_back(t.name);
    for (const auto& a : aids_) v.emplace_back(a.name);
    return v;
  }
  void evaluate(const StepResult& step) override {
    B b;
    static const unirelo::UprightCondition<double> kUpright{};
    const bool clocked = clock_.contact > 0 || clock_.swing > 0 || clock_.unload > 0 || joint_ref_weight_ > 0;
    if (clocked && step.gait_phase.size() != static_cast<std::size_t>(n_))
      throw std::logic_error("reward.gait_contact / swing_height / swing_unload / gait_joint_ref read the gait clock's phase, but this env reports " +
                             std::to_string(step.gait_phase.size()) + " phases for " + std::to_string(n_) +
                             " envs (set env.gait_clock; the fake backend has no clock)");
    for (int e = 0; e < n_; ++e) {
      const auto& s = step.sig(e);
      // reward.collision_after_upright: a robot that is not upright (the fall rule) pays no
      // collision cost for the contacts a get-up needs (StepSignals::num_undesired_contacts).
      if (collision_after_upright_ && s.num_undesired_contacts != 0 && kUpright.has_fallen(s.h, s.o)) {
        unirelo::StepSignals<double> lying = s;
        lying.num_undesired_contacts = 0;
        unirelo::evaluate(lying, tracker_, e, p_, b);
      } else {
        unirelo::evaluate(s, tracker_, e, p_, b);
      }
      b.write_column(col(e));
      if (hold_len_ > 1) hold_alpha(e, col(e));
      const auto k = static_cast<std::size_t>(e);
      free_pen_[k] = free_joint_weight_ > 0 ? -free_joint_weight_ * free_joint_sq(s.q, s.num_joints) : 0.0;
      upper_pen_[k] = upper_weight_ > 0 ? -upper_weight_ * unit(col(e)[B::kRowAlpha]) * upper_posture_sq(s.q, s.num_joints, upper_pose_) : 0.0;
      upper_vel_pen_[k] = upper_vel_weight_ > 0 ? -upper_vel_weight_ * unit(col(e)[B::kRowAlpha]) * upper_velocity_sq(s.qd, s.num_joints) : 0.0;
      track_sq_pen_[k] = track_sq_weight_ > 0 ? -track_sq_weight_ * unit(col(e)[B::kRowAlpha]) * tracking_error_sq(s) : 0.0;
      if (air_weight_ > 0 || single_weight_ > 0) {
        const auto [air, single] = gait_aid(s, e, col(e)[B::kRowAlpha]);
        air_pay_[k] = air_weight_ * air;
        single_pay_[k] = single_weight_ * single;
      }
      slip_pen_[k] = slip_weight_ > 0 ? -slip_weight_ * foot_slip(s, col(e)[B::kRowAlpha]) : 0.0;
      if (clocked) {
        const ClockTerms c = clock_aid(s, step.gait_phase[k], col(e)[B::kRowAlpha]);
        contact_pay_[k] = clock_.contact * c.match;
        swing_pen_[k] = -clock_.swing * c.swing;
        unload_pen_[k] = -clock_.unload * c.load;
        joint_ref_pay_[k] = joint_ref_weight_ > 0 ? joint_ref_weight_ * unit(col(e)[B::kRowAlpha]) *
                                                        joint_reference_pay(s.q, s.num_joints, step.gait_phase[k], joint_ref_)
                                                  : 0.0;
      }
      if (walk_[k] == 0.0)  // env.walking_starts: this episode gets none of the walking aids
        air_pay_[k] = single_pay_[k] = slip_pen_[k] = contact_pay_[k] = swing_pen_[k] = unload_pen_[k] =
            joint_ref_pay_[k] = upper_pen_[k] = track_sq_pen_[k] = upper_vel_pen_[k] = 0.0;
    }
    if (hold_len_ > 1) pos_ = (pos_ + 1) % hold_len_;
  }
  double alpha(int e) const override { return col(e)[B::kRowAlpha]; }
  void apply_style(const float* phi) override {
    std::vector<double> pd(static_cast<std::size_t>(3) * n_);
    for (std::size_t i = 0; i < pd.size(); ++i) pd[i] = phi[i];
    unirelo::apply_style_batch<double>(unirelo::PhiMatrixMap<double>(pd.data(), 3, n_), 0, n_, p_,
                                       unirelo::RewardMatrixMap<double>(out_.data(), unirelo::kRewardRows, n_));
  }
  double total(int e) const override {
    const auto k = static_cast<std::size_t>(e);
    return col(e)[B::kRowTotal] + free_pen_[k] + air_pay_[k] + single_pay_[k] + slip_pen_[k] + contact_pay_[k] +
           swing_pen_[k] + unload_pen_[k] + joint_ref_pay_[k] + upper_pen_[k] + track_sq_pen_[k] + upper_vel_pen_[k];
  }
  double term(int e, int i) const override {
    if (i >= kNumTerms)  // the aids' columns, in term_names() order
      return (*aids_[static_cast<std::size_t>(i - kNumTerms)].column)[static_cast<std::size_t>(e)];
    return kTerms[i].row == B::kRowTotal ? total(e) : col(e)[kTerms[i].row];
  }
  void set_walking(int e, bool on) override { walk_.at(static_cast<std::size_t>(e)) = on ? 1.0 : 0.0; }
  void reset_env(int e, const StepResult& start) override {
    tracker_.reset(e);
    B scratch;  // steps the tracker on the start state: its E_0 becomes the previous energy
    unirelo::evaluate(start.sig(e), tracker_, e, p_, scratch);
    if (hold_len_ > 1) std::fill_n(ring_.begin() + static_cast<std::ptrdiff_t>(e) * hold_len_, hold_len_, kUnknown);
    air_[2 * static_cast<std::size_t>(e)] = air_[2 * static_cast<std::size_t>(e) + 1] = 0.0;
  }
  // State: the potential tracker's previous Φ per env, then (since the gait aid) each foot's air
  // time, then (with reward.alpha_hold on) the α ring and its slot. A state written before the gait
  // aid has no second vector: the air times start at 0.
  std::string save_state() const override {
    ByteWriter w;
    std::vector<double> prev(static_cast<std::size_t>(n_));
    for (int e = 0; e < n_; ++e) prev[static_cast<std::size_t>(e)] = tracker_.previous(e);
    w.vec(prev);
    w.vec(air_);
    if (hold_len_ > 1) {  // (a run without the hold writes the state it always wrote)
      w.vec(ring_);
      w.pod<std::int64_t>(pos_);
    }
    return w.take();
  }
  void load_state(const std::string& s) override {
    if (s.empty()) return;
    ByteReader r(s, "reward state");
    const auto prev = r.vec<double>();
    if (prev.size() != static_cast<std::size_t>(n_)) r.fail("num_envs mismatch");
    std::vector<double> air(air_.size(), 0.0);
    if (r.remaining() > 0) {
      air = r.vec<double>();
      if (air.size() != air_.size()) r.fail("feet air times: " + std::to_string(air.size()) + " values for " + std::to_string(n_) + " envs");
    }
    // Since reward.alpha_hold: the α ring and its position. A state without them, or written under
    // another hold length (a schedule that changed it), starts the ring empty.
    std::vector<double> ring(ring_.size(), kUnknown);
    std::int64_t pos = 0;
    if (r.remaining() > 0) {
      auto saved = r.vec<double>();
      pos = r.pod<std::int64_t>();
      if (saved.size() == ring.size() && pos >= 0 && (hold_len_ <= 1 || pos < hold_len_)) ring = std::move(saved);
      else pos = 0;
    }
    for (int e = 0; e < n_; ++e) tracker_.reset(e, prev[static_cast<std::size_t>(e)]);
    air_ = std::move(air);
    ring_ = std::move(ring);
    pos_ = static_cast<int>(pos);
  }

 private:
  /// α clamped to [0, 1]; NaN counts 0 (every aid is gated by it).
  static double unit(double alpha) { return std::isfinite(alpha) ? std::clamp(alpha, 0.0, 1.0) : 0.0; }
  double* col(int e) { return out_.data() + static_cast<std::size_t>(e) * unirelo::kRewardRows; }
  const double* col(int e) const { return out_.data() + static_cast<std::size_t>(e) * unirelo::kRewardRows; }
  /// reward.alpha_hold: records this step's α in env e's ring (slot pos_, which evaluate() advances), and when the largest α of the last
  /// hold_len_ steps is above it, puts that α in the column with the task reward and the gates it
  /// gives (the rows apply_style and the aids read). Energy, viability and TCG stay instantaneous.
  void hold_alpha(int e, double* c) {
    double* ring = ring_.data() + static_cast<std::ptrdiff_t>(e) * hold_len_;
    const double a = c[B::kRowAlpha];
    ring[pos_] = std::isfinite(a) ? a : kUnknown;
    double held = a;
    for (int k = 0; k < hold_len_; ++k)
      if (ring[k] > held) held = ring[k];  // NaN (unknown) never compares greater
    if (!(held > a)) return;
    c[B::kRowAlpha] = held;
    c[B::kRowTask] = unirelo::task_reward(held, c[B::kRowRise], c[B::kRowCmd], p_.task.blend);
    const auto g = unirelo::gate_weights(held, p_.gate_mode);
    for (int i = 0; i < 3; ++i) c[B::kRowGates + i] = g[i];
    c[B::kRowTotal] = unirelo::total_reward(c[B::kRowTask], c[B::kRowTcg], p_.rho, 0.0, c[B::kRowRegTotal]);
  }
  /// The gait aids (legged_gym's biped terms), both gated by α and paid only while the commanded
  /// planar speed exceeds 0.1 m/s, so a lying robot or one told to stand earns neither:
  /// - feet air time (reward.feet_air_time): a foot that touches down after t_air in the air pays
  ///   α·(min(t_air, 2τ) − τ), τ = reward.air_time_target; a step shorter than τ costs;
  /// - single stance (reward.single_stance, legged_gym's `no_fly`): α per step with exactly one
  ///   foot in contact while the other has been up at most 2τ (not a one-legged stand or hop).
  /// A foot is in contact when any of its four sole corners is (corners 0–3 left, 4–7 right).
  /// Advances the env's air clocks; returns the unweighted {air time, single stance} pay.
  /// Foot f (0 left, 1 right) touches the terrain: any of its four sole corners (4f .. 4f + 3) does.
  static bool foot_in_contact(const unirelo::StepSignals<double>& s, int f) {
    for (int c = 4 * f; c < std::min(4 * f + 4, s.num_corners); ++c)
      if (s.corner_active[static_cast<std::size_t>(c)]) return true;
    return false;
  }
  /// The slip aid (reward.foot_slip, unitree_rl_gym's contact_no_vel): α Σ ‖v_F,xy‖² over the feet
  /// in contact [m²/s²], whatever the command; NaN velocities count 0. Returns the unweighted cost.
  static double foot_slip(const unirelo::StepSignals<double>& s, double alpha) {
    const double a = std::isfinite(alpha) ? std::clamp(alpha, 0.0, 1.0) : 0.0;
    double sum = 0;
    for (int f = 0; f < 2; ++f) {
      const bool contact = foot_in_contact(s, f);
      const double v2 = s.v_WF[static_cast<std::size_t>(f)].head<2>().squaredNorm();
      if (contact && std::isfinite(v2)) sum += v2;
    }
    return a * sum;
  }
  /// The gait-clock aids (unitree_rl_gym's G1 `contact` and `feet_swing_height`, and our weight
  /// shift), each gated by α and paid only while the clock runs (phase ≥ 0; −1 = idle):
  /// - contact (reward.gait_contact): Σ_f [in contact == in stance], foot f in stance while its leg
  ///   phase (φ + f · gait_offset) mod 1 < gait_stance (f = 0 left, 1 right);
  /// - swing height (reward.swing_height): Σ over feet off the ground of (Δh_f − swing_target)²,
  ///   Δh_f = n_Wᵀ(p_f − p_low) the foot site's height above the lower foot site along the normal.
  /// - swing unload (reward.swing_unload): Σ over the feet in their swing phase of the foot's share
  ///   of the two feet's normal load max(0, n_Wᵀ f_f) / Σ_g max(0, n_Wᵀ f_g) (0 with no load).
  /// Returns the unweighted terms, each times α.
  struct ClockTerms {
    double match = 0, swing = 0, load = 0;
  };
  ClockTerms clock_aid(const unirelo::StepSignals<double>& s, double phase, double alpha) const {
    ClockTerms t;
    if (!(phase >= 0 && phase < 1)) return t;
    const double a = std::isfinite(alpha) ? std::clamp(alpha, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d n = s.n_W.normalized();
    const double h[2] = {n.dot(s.p_WS[0]), n.dot(s.p_WS[1])};
    const double low = std::min(h[0], h[1]);
    const double load[2] = {std::max(0.0, n.dot(s.f_WS[0])), std::max(0.0, n.dot(s.f_WS[1]))};
    const double total = load[0] + load[1];
    for (int f = 0; f < 2; ++f) {
      double leg = phase + f * clock_.offset;
      leg -= std::floor(leg);
      const bool stance = leg < clock_.stance;
      const bool contact = foot_in_contact(s, f);
      if (contact == stance) t.match += 1;
      if (!contact && std::isfinite(h[f] - low)) t.swing += (h[f] - low - clock_.target) * (h[f] - low - clock_.target);
      if (!stance && total > 0 && std::isfinite(total)) t.load += load[f] / total;
    }
    t.match *= a;
    t.swing *= a;
    t.load *= a;
    return t;
  }
  std::pair<double, double> gait_aid(const unirelo::StepSignals<double>& s, int e, double alpha) {
    const bool moving = s.command.head<2>().norm() > 0.1;
    const double a = std::isfinite(alpha) ? std::clamp(alpha, 0.0, 1.0) : 0.0;
    double pay = 0;
    int in_contact = 0;
    double up_time = 0;  // air time of a lifted foot
    for (int f = 0; f < 2; ++f) {
      const bool contact = foot_in_contact(s, f);
      double& t = air_[2 * static_cast<std::size_t>(e) + f];
      if (!contact) {
        t += dt_;
        up_time = t;
      } else {
        if (t > 0 && moving) pay += std::min(t, 2 * air_target_) - air_target_;
        t = 0;
        ++in_contact;
      }
    }
    const bool single = moving && in_contact == 1 && up_time <= 2 * air_target_ + 1e-9;
    return {a * pay, single ? a : 0.0};
  }
  int n_;
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  int hold_len_ = 0;          ///< reward.alpha_hold in control steps (≤ 1: off).
  std::vector<double> ring_;  ///< per env, the α of the last hold_len_ steps (NaN = none yet).
  int pos_ = 0;               ///< the ring slot this step writes (the same for every env).
  double dt_;
  double air_weight_ = 0, air_target_ = 0.4;
  std::vector<double> air_;      // 2 × n: left, right foot seconds in the air
  std::vector<double> air_pay_;     // this step's weighted feet-air-time reward per env
  double single_weight_ = 0;
  std::vector<double> single_pay_;  // this step's weighted single-stance reward per env
  double slip_weight_ = 0;
  std::vector<double> slip_pen_;    // −weight · α Σ ‖v_F,xy‖² over the feet in contact
  struct ClockAid {
    double contact = 0, stance = 0.55, offset = 0.5, swing = 0, target = 0.08, unload = 0;
  } clock_;  // reward.gait_contact / gait_stance / gait_offset / swing_height / swing_target / swing_unload
  std::vector<double> contact_pay_;  // this step's weighted gait-contact reward per env
  std::vector<double> swing_pen_;    // −weight · α Σ (Δh − target)² over the feet in the air
  std::vector<double> unload_pen_;   // −weight · α · load share of the foot(s) in swing phase
  double joint_ref_weight_ = 0;       // reward.gait_joint_ref
  SwingReference joint_ref_;          // reward.gait_joint_amp, gait_stance, gait_offset
  std::vector<double> joint_ref_pay_;  // weight · α · joint_reference_pay (gait_reference.hpp)
  struct AidColumn {
    const char* name;
    const std::vector<double>* column;
  };
  std::vector<AidColumn> aids_;  // the aids' columns after kTerms, in order
  /// Whether an entry of the config's schedule sets `key`.
  static bool schedule_sets(const TrainConfig& cfg, const std::string& key) {
    for (const auto& entry : cfg.schedule)
      for (const auto& kv : entry.set)
        if (kv.first == key) return true;
    return false;
  }
  bool collision_after_upright_ = false;
  double free_joint_weight_ = 0;
  std::vector<double> free_pen_;  // −weight · Σ q² (a cost, stored with its sign)
  std::vector<double> walk_;      // 1 while env's episode gets the walking aids (env.walking_starts), else 0
  double upper_weight_ = 0;       // reward.upper_posture
  UpperPose upper_pose_ = default_upper_pose();  // reward.upper_pose (q̄)
  std::vector<double> upper_pen_;  // −weight · α · Σ (q − q̄)² over the waist and arms (posture_cost.hpp)
  double upper_vel_weight_ = 0;       // reward.upper_velocity
  std::vector<double> upper_vel_pen_;  // −weight · α · min(Σ q̇², cap) over the waist and arms
  double track_sq_weight_ = 0;       // reward.track_sq
  std::vector<double> track_sq_pen_;  // −weight · α · min(‖e‖², cap) (tracking_cost.hpp)
  unirelo::PipelineParams<double> p_;
  unirelo::PotentialTracker<double> tracker_;
  std::vector<double> out_;
};

}  // namespace

std::unique_ptr<RewardStage> make_library_reward(int num_envs, const TrainConfig& cfg, double control_dt) {
  if (!(control_dt > 0) || !std::isfinite(control_dt))
    throw std::invalid_argument("make_library_reward: control_dt = " + std::to_string(control_dt) + " (must be > 0)");
  return std::make_unique<LibraryReward>(num_envs, cfg, control_dt);
}

}  // namespace trainer
