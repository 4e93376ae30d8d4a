// config_registry.cpp — the config's key registry: every dotted key with its range or allowed
// values (the parser) and its YAML flow text (the printer), grouped by section. The parsing of
// documents, --set overrides and schedules is config.cpp's.
#include "config_registry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace trainer {

YAML::Node config_parse_flow(const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw BadValue(std::string("not valid YAML: ") + e.what());
  }
}

double config_double(const YAML::Node& n) {
  const double v = config_scalar<double>(n);
  if (!std::isfinite(v)) throw BadValue("not finite");
  return v;
}

/// Shortest of 15 or 17 significant digits that reads back as exactly `v` (0.005, not 0.0050000000000000001).
std::string config_fmt(double v) {
  for (int digits : {15, 17}) {
    std::ostringstream os;
    os.precision(digits);
    os << v;
    if (digits == 17 || std::strtod(os.str().c_str(), nullptr) == v) return os.str();
  }
  return {};
}

namespace {

using Entry = ConfigEntry;
using Registry = ConfigRegistry;

template <typename Get>
void reg_double(Registry& r, const std::string& key, Get field, double lo, double hi) {
  r[key] = Entry{[field, lo, hi](TrainConfig& c, const YAML::Node& n) {
                   const double v = config_double(n);
                   if (v < lo || v > hi)
                     throw BadValue("out of range [" + config_fmt(lo) + ", " + config_fmt(hi) + "]");
                   field(c) = v;
                 },
                 [field](const TrainConfig& c) { return config_fmt(field(const_cast<TrainConfig&>(c))); }};
}

template <typename Get>
void reg_int(Registry& r, const std::string& key, Get field, long lo, long hi) {
  r[key] = Entry{[field, lo, hi](TrainConfig& c, const YAML::Node& n) {
                   const long v = config_scalar<long>(n);
                   if (v < lo || v > hi)
                     throw BadValue("out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
                   field(c) = static_cast<int>(v);
                 },
                 [field](const TrainConfig& c) { return std::to_string(field(const_cast<TrainConfig&>(c))); }};
}

template <typename Get>
void reg_bool(Registry& r, const std::string& key, Get field) {
  r[key] = Entry{[field](TrainConfig& c, const YAML::Node& n) { field(c) = config_scalar<bool>(n); },
                 [field](const TrainConfig& c) {
                   return std::string(field(const_cast<TrainConfig&>(c)) ? "true" : "false");
                 }};
}

template <typename Get>
void reg_string(Registry& r, const std::string& key, Get field, std::vector<std::string> allowed = {}) {
  r[key] = Entry{[field, allowed](TrainConfig& c, const YAML::Node& n) {
                   const auto v = n.IsNull() ? std::string() : config_scalar<std::string>(n);
                   if (!allowed.empty()) {
                     bool ok = false;
                     std::string list;
                     for (const auto& a : allowed) {
                       ok = ok || a == v;
                       list += (list.empty() ? "" : ", ") + a;
                     }
                     if (!ok) throw BadValue("must be one of {" + list + "}");
                   }
                   field(c) = v;
                 },
                 [field](const TrainConfig& c) {
                   YAML::Emitter e;
                   e << YAML::DoubleQuoted << field(const_cast<TrainConfig&>(c));
                   return std::string(e.c_str());
                 }};
}

template <typename Get>
void reg_int_list(Registry& r, const std::string& key, Get field, long lo, long hi, bool allow_empty) {
  r[key] = Entry{[field, lo, hi, allow_empty](TrainConfig& c, const YAML::Node& n) {
                   if (!n.IsSequence()) throw BadValue("expected a list, e.g. [256, 128]");
                   std::vector<int> out;
                   for (const auto& x : n) {
                     const long v = config_scalar<long>(x);
                     if (v < lo || v > hi) throw BadValue("entry out of range");
                     out.push_back(static_cast<int>(v));
                   }
                   if (out.empty() && !allow_empty) throw BadValue("must not be empty");
                   field(c) = out;
                 },
                 [field](const TrainConfig& c) {
                   std::string s = "[";
                   for (int v : field(const_cast<TrainConfig&>(c))) s += (s.size() > 1 ? ", " : "") + std::to_string(v);
                   return s + "]";
                 }};
}

/// A list of names: `not_a_list` is the error for anything but a sequence (or an empty one, unless
/// `allow_empty`); `check(name, names so far)` throws BadValue for a name it refuses.
template <typename Get, typename Check>
void reg_name_list(Registry& r, const std::string& key, Get field, bool allow_empty, std::string not_a_list, Check check) {
  r[key] = Entry{[field, allow_empty, not_a_list, check](TrainConfig& c, const YAML::Node& n) {
                   if (!n.IsSequence() || (n.size() == 0 && !allow_empty)) throw BadValue(not_a_list);
                   std::vector<std::string> out;
                   for (const auto& x : n) {
                     const auto s = config_scalar<std::string>(x);
                     check(s, out);
                     out.push_back(s);
                   }
                   field(c) = out;
                 },
                 [field](const TrainConfig& c) {
                   std::string s = "[";
                   for (const auto& t : field(const_cast<TrainConfig&>(c))) s += (s.size() > 1 ? ", " : "") + t;
                   return s + "]";
                 }};
}

/// A list of exactly `size` finite numbers in [lo, hi], or an empty list (the key's default).
template <typename Get>
void reg_pose(Registry& r, const std::string& key, Get field, std::size_t size, double lo, double hi, std::string what) {
  r[key] = Entry{[field, size, lo, hi, what](TrainConfig& c, const YAML::Node& n) {
                   if (!n.IsSequence() || (n.size() != 0 && n.size() != size))
                     throw BadValue("expected [] or a list of " + std::to_string(size) + " angles [rad] (" + what + ")");
                   std::vector<double> out;
                   for (std::size_t i = 0; i < n.size(); ++i) {
                     double v = 0;
                     try {
                       v = config_double(n[i]);
                     } catch (const BadValue& e) {
                       throw BadValue("entry " + std::to_string(i) + ": " + e.what());
                     }
                     if (v < lo || v > hi)
                       throw BadValue("entry " + std::to_string(i) + " (" + config_fmt(v) + ") out of range [" + config_fmt(lo) + ", " + config_fmt(hi) + "]");
                     out.push_back(v);
                   }
                   field(c) = out;
                 },
                 [field](const TrainConfig& c) {
                   std::string s = "[";
                   for (double v : field(const_cast<TrainConfig&>(c))) s += (s.size() > 1 ? ", " : "") + config_fmt(v);
                   return s + "]";
                 }};
}

/// A list of exactly N finite values in [lo, hi] (`what` names the entries in the error).
template <std::size_t N, typename Get>
void reg_array(Registry& r, const std::string& key, Get field, double lo, double hi, std::string what) {
  r[key] = Entry{[field, lo, hi, what](TrainConfig& c, const YAML::Node& n) {
                   if (!n.IsSequence() || n.size() != N)
                     throw BadValue("expected a list of " + std::to_string(N) + " values (" + what + ")");
                   std::array<double, N> out{};
                   for (std::size_t i = 0; i < N; ++i) {
                     try {
                       out[i] = config_double(n[i]);
                     } catch (const BadValue& e) {
                       throw BadValue("entry " + std::to_string(i) + ": " + e.what());
                     }
                     if (out[i] < lo || out[i] > hi)
                       throw BadValue("entry " + std::to_string(i) + " (" + config_fmt(out[i]) + ") out of range [" +
                                      config_fmt(lo) + ", " + config_fmt(hi) + "]");
                   }
                   field(c) = out;
                 },
                 [field](const TrainConfig& c) {
                   std::string s = "[";
                   for (double v : field(const_cast<TrainConfig&>(c))) s += (s.size() > 1 ? ", " : "") + config_fmt(v);
                   return s + "]";
                 }};
}

template <typename Get>
void reg_range(Registry& r, const std::string& key, Get field, double lo, double hi) {
  r[key] = Entry{[field, lo, hi](TrainConfig& c, const YAML::Node& n) {
                   if (!n.IsSequence() || n.size() != 2) throw BadValue("expected [min, max]");
                   const double a = config_double(n[0]), b = config_double(n[1]);
                   if (a > b) throw BadValue("min > max");
                   if (a < lo || b > hi) throw BadValue("out of range [" + config_fmt(lo) + ", " + config_fmt(hi) + "]");
                   field(c) = {a, b};
                 },
                 [field](const TrainConfig& c) {
                   const auto& v = field(const_cast<TrainConfig&>(c));
                   return "[" + config_fmt(v[0]) + ", " + config_fmt(v[1]) + "]";
                 }};
}

/// The method variant and the actor-critic networks.
void add_policy_keys(Registry& r) {
  r["variant"] = Entry{[](TrainConfig& c, const YAML::Node& n) {
                         const auto v = config_scalar<std::string>(n);
                         for (Variant x : {Variant::kFull, Variant::kNoTcg, Variant::kNoTpp,
                                           Variant::kSingleScale, Variant::kHardGated})
                           if (v == variant_name(x)) {
                             c.variant = x;
                             return;
                           }
                         throw BadValue("must be one of {full, no-tcg, no-tpp, single-scale, hard-gated}");
                       },
                       [](const TrainConfig& c) { return std::string(variant_name(c.variant)); }};
  reg_int_list(r, "policy.actor_hidden", [](TrainConfig& c) -> auto& { return c.policy.actor_hidden; }, 1, 8192, false);
  reg_int_list(r, "policy.critic_hidden", [](TrainConfig& c) -> auto& { return c.policy.critic_hidden; }, 1, 8192, false);
  reg_double(r, "policy.init_std", [](TrainConfig& c) -> auto& { return c.policy.init_std; }, 1e-4, 10);
  reg_bool(r, "policy.privileged_critic", [](TrainConfig& c) -> auto& { return c.policy.privileged_critic; });
}

/// The PPO update.
void add_ppo_keys(Registry& r) {
  const double big = 1e9;
  reg_double(r, "ppo.lr", [](TrainConfig& c) -> auto& { return c.ppo.lr; }, 1e-8, 1);
  reg_double(r, "ppo.clip", [](TrainConfig& c) -> auto& { return c.ppo.clip; }, 1e-4, 1);
  reg_double(r, "ppo.gamma", [](TrainConfig& c) -> auto& { return c.ppo.gamma; }, 0, 1);
  reg_double(r, "ppo.lam", [](TrainConfig& c) -> auto& { return c.ppo.lam; }, 0, 1);
  reg_int(r, "ppo.epochs", [](TrainConfig& c) -> auto& { return c.ppo.epochs; }, 1, 1000);
  reg_int(r, "ppo.minibatches", [](TrainConfig& c) -> auto& { return c.ppo.minibatches; }, 1, 100000);
  reg_double(r, "ppo.entropy_coef", [](TrainConfig& c) -> auto& { return c.ppo.entropy_coef; }, 0, 10);
  reg_double(r, "ppo.value_coef", [](TrainConfig& c) -> auto& { return c.ppo.value_coef; }, 0, 100);
  reg_double(r, "ppo.max_grad_norm", [](TrainConfig& c) -> auto& { return c.ppo.max_grad_norm; }, 1e-6, big);
  reg_string(r, "ppo.schedule", [](TrainConfig& c) -> auto& { return c.ppo.schedule; }, {"fixed", "adaptive"});
  reg_double(r, "ppo.desired_kl", [](TrainConfig& c) -> auto& { return c.ppo.desired_kl; }, 1e-6, 10);
  reg_int(r, "ppo.minibatch_parts", [](TrainConfig& c) -> auto& { return c.ppo.minibatch_parts; }, 1, 64);
  reg_double(r, "ppo.gait_bc", [](TrainConfig& c) -> auto& { return c.ppo.gait_bc; }, 0, 100);
  reg_bool(r, "ppo.gait_bc_alpha", [](TrainConfig& c) -> auto& { return c.ppo.gait_bc_alpha; });
  reg_double(r, "ppo.reward_scale", [](TrainConfig& c) -> auto& { return c.ppo.reward_scale; }, 1e-6, 1e6);
}

/// The AMP discriminators, their replay and their inputs.
void add_amp_keys(Registry& r) {
  reg_int_list(r, "amp.disc_hidden", [](TrainConfig& c) -> auto& { return c.amp.disc_hidden; }, 1, 8192, false);
  reg_double(r, "amp.disc_lr", [](TrainConfig& c) -> auto& { return c.amp.disc_lr; }, 1e-8, 1);
  reg_double(r, "amp.weight_decay", [](TrainConfig& c) -> auto& { return c.amp.weight_decay; }, 0, 1);
  reg_int(r, "amp.batch", [](TrainConfig& c) -> auto& { return c.amp.batch; }, 1, 1 << 20);
  reg_int(r, "amp.updates", [](TrainConfig& c) -> auto& { return c.amp.updates; }, 0, 10000);
  reg_int(r, "amp.replay_capacity", [](TrainConfig& c) -> auto& { return c.amp.replay_capacity; }, 1, 1 << 24);
  reg_double(r, "amp.rho", [](TrainConfig& c) -> auto& { return c.amp.rho; }, -1, 1e6);
  reg_double(r, "amp.gp_weight", [](TrainConfig& c) -> auto& { return c.amp.gp_weight; }, -1, 1e6);
  reg_double(r, "amp.output_weight_decay", [](TrainConfig& c) -> auto& { return c.amp.output_weight_decay; }, -1, 1);
  reg_string(r, "amp.norm", [](TrainConfig& c) -> auto& { return c.amp.norm; }, {"reference", "joint"});
  reg_string(r, "amp.policy_joint_vel", [](TrainConfig& c) -> auto& { return c.amp.policy_joint_vel; },
             {"measured", "difference"});
  reg_double(r, "amp.input_noise", [](TrainConfig& c) -> auto& { return c.amp.input_noise; }, 0, 10);
  reg_string(r, "amp.gp_samples", [](TrainConfig& c) -> auto& { return c.amp.gp_samples; }, {"reference", "both"});
  reg_name_list(r, "amp.masked_joints", [](TrainConfig& c) -> auto& { return c.amp.masked_joints; }, true,
                "expected a list of joint or feature names", [](const std::string& s, const std::vector<std::string>& so_far) {
                  if (s.empty()) throw BadValue("an empty name");
                  if (std::find(so_far.begin(), so_far.end(), s) != so_far.end())
                    throw BadValue("'" + s + "' is listed twice");
                });
}

/// The reward terms and the command ranges.
void add_reward_keys(Registry& r) {
  reg_double(r, "reward.sigma_lin", [](TrainConfig& c) -> auto& { return c.reward.sigma_lin; }, 1e-4, 100);
  reg_double(r, "reward.sigma_yaw", [](TrainConfig& c) -> auto& { return c.reward.sigma_yaw; }, 1e-4, 100);
  reg_double(r, "reward.cmd_scale", [](TrainConfig& c) -> auto& { return c.reward.cmd_scale; }, 0, 100);
  reg_double(r, "reward.lin_scale", [](TrainConfig& c) -> auto& { return c.reward.lin_scale; }, 0, 100);
  reg_double(r, "reward.alpha_hold", [](TrainConfig& c) -> auto& { return c.reward.alpha_hold; }, 0, 2);
  reg_double(r, "reward.yaw_scale", [](TrainConfig& c) -> auto& { return c.reward.yaw_scale; }, 0, 100);
  reg_double(r, "reward.track_sq", [](TrainConfig& c) -> auto& { return c.reward.track_sq; }, 0, 100);
  reg_double(r, "reward.upper_posture", [](TrainConfig& c) -> auto& { return c.reward.upper_posture; }, 0, 100);
  reg_pose(r, "reward.upper_pose", [](TrainConfig& c) -> auto& { return c.reward.upper_pose; }, 17, -3.2, 3.2,
           "waist yaw, roll, pitch, then the left and the right arm's 7 joints, motor order");
  reg_double(r, "reward.upper_velocity", [](TrainConfig& c) -> auto& { return c.reward.upper_velocity; }, 0, 100);
  reg_double(r, "reward.free_joint_weight", [](TrainConfig& c) -> auto& { return c.reward.free_joint_weight; }, 0, 100);
  reg_double(r, "reward.feet_air_time", [](TrainConfig& c) -> auto& { return c.reward.feet_air_time; }, 0, 1000);
  reg_double(r, "reward.air_time_target", [](TrainConfig& c) -> auto& { return c.reward.air_time_target; }, 0.02, 5);
  reg_double(r, "reward.single_stance", [](TrainConfig& c) -> auto& { return c.reward.single_stance; }, 0, 100);
  reg_double(r, "reward.foot_slip", [](TrainConfig& c) -> auto& { return c.reward.foot_slip; }, 0, 100);
  reg_double(r, "reward.gait_contact", [](TrainConfig& c) -> auto& { return c.reward.gait_contact; }, 0, 100);
  reg_double(r, "reward.gait_stance", [](TrainConfig& c) -> auto& { return c.reward.gait_stance; }, 0.05, 0.95);
  reg_double(r, "reward.gait_offset", [](TrainConfig& c) -> auto& { return c.reward.gait_offset; }, 0, 1);
  reg_double(r, "reward.swing_height", [](TrainConfig& c) -> auto& { return c.reward.swing_height; }, 0, 1000);
  reg_double(r, "reward.swing_target", [](TrainConfig& c) -> auto& { return c.reward.swing_target; }, 0, 0.5);
  reg_double(r, "reward.swing_unload", [](TrainConfig& c) -> auto& { return c.reward.swing_unload; }, 0, 100);
  reg_double(r, "reward.gait_joint_ref", [](TrainConfig& c) -> auto& { return c.reward.gait_joint_ref; }, 0, 100);
  reg_double(r, "reward.gait_joint_amp", [](TrainConfig& c) -> auto& { return c.reward.gait_joint_amp; }, 0, 1);
  reg_pose(r, "reward.gait_stance_pose", [](TrainConfig& c) -> auto& { return c.reward.gait_stance_pose; }, 3, -2.6, 2.9,
           "hip pitch, knee, ankle pitch of both legs");
  reg_range(r, "command.vx", [](TrainConfig& c) -> auto& { return c.command.vx; }, -5, 5);
  reg_range(r, "command.vy", [](TrainConfig& c) -> auto& { return c.command.vy; }, -5, 5);
  reg_range(r, "command.wz", [](TrainConfig& c) -> auto& { return c.command.wz; }, -5, 5);
  reg_double(r, "command.zero_fraction", [](TrainConfig& c) -> auto& { return c.command.zero_fraction; }, 0, 1);
  reg_string(r, "reward.task_blend", [](TrainConfig& c) -> auto& { return c.reward.task_blend; },
             {"paper", "retain_rise"});
  reg_string(r, "reward.rise_form", [](TrainConfig& c) -> auto& { return c.reward.rise_form; }, {"sum", "product"});
  reg_bool(r, "reward.collision_after_upright", [](TrainConfig& c) -> auto& { return c.reward.collision_after_upright; });
}

/// The environments: backend, count, terrains, episodes, randomization.
void add_env_keys(Registry& r) {
  reg_bool(r, "env.fall_termination", [](TrainConfig& c) -> auto& { return c.env.fall_termination; });
  reg_string(r, "env.walking_starts", [](TrainConfig& c) -> auto& { return c.env.walking_starts; }, {"all", "standing"});
  reg_string(r, "env.backend", [](TrainConfig& c) -> auto& { return c.env.backend; }, {"bullet", "g1", "mujoco", "fake"});
  r["env.backend"].set = [set = r["env.backend"].set](TrainConfig& c, const YAML::Node& n) {
    set(c, n);
    if (c.env.backend == "g1") c.env.backend = "bullet";  // the former name of bullet (old configs, checkpoints)
  };
  reg_int(r, "env.num_envs", [](TrainConfig& c) -> auto& { return c.env.num_envs; }, 1, 1 << 16);
  reg_double(r, "env.standing_fraction", [](TrainConfig& c) -> auto& { return c.env.standing_fraction; }, 0, 1);
  reg_string(r, "env.standing_share", [](TrainConfig& c) -> auto& { return c.env.standing_share; }, {"episodes", "samples"});
  reg_double(r, "env.episode_seconds", [](TrainConfig& c) -> auto& { return c.env.episode_seconds; }, 0.02, 3600);
  reg_name_list(r, "env.terrains", [](TrainConfig& c) -> auto& { return c.env.terrains; }, false,
                "expected a non-empty list", [](const std::string& s, const std::vector<std::string>&) {
                  if (s != "flat" && s != "gravel" && s != "slope10" && s != "slope15")
                    throw BadValue("terrain '" + s + "' not in {flat, gravel, slope10, slope15}");
                });
  reg_bool(r, "env.domain_randomization", [](TrainConfig& c) -> auto& { return c.env.domain_randomization; });
  reg_bool(r, "env.pushes", [](TrainConfig& c) -> auto& { return c.env.pushes; });
  reg_bool(r, "env.standing_fall_reset", [](TrainConfig& c) -> auto& { return c.env.standing_fall_reset; });
  reg_string(r, "env.templates_path", [](TrainConfig& c) -> auto& { return c.env.templates_path; });
  reg_string(r, "env.clips_path", [](TrainConfig& c) -> auto& { return c.env.clips_path; });
  reg_int(r, "env.sim_threads", [](TrainConfig& c) -> auto& { return c.env.sim_threads; }, 0, 1024);
  reg_double(r, "env.action_scale", [](TrainConfig& c) -> auto& { return c.env.action_scale; }, 1e-3, 10);
  reg_bool(r, "env.gait_clock", [](TrainConfig& c) -> auto& { return c.env.gait_clock; });
  reg_double(r, "env.gait_period", [](TrainConfig& c) -> auto& { return c.env.gait_period; }, 0.1, 10);
  reg_double(r, "env.gait_min_command", [](TrainConfig& c) -> auto& { return c.env.gait_min_command; }, -1, 10);
  reg_double(r, "env.gait_feedforward", [](TrainConfig& c) -> auto& { return c.env.gait_feedforward; }, 0, 1);
  reg_double(r, "env.slope_scale", [](TrainConfig& c) -> auto& { return c.env.slope_scale; }, 0.05, 1);
}

/// Episode starts: the TPP sampler and the reference-state (clip) starts.
void add_start_keys(Registry& r) {
  reg_string(r, "tpp.success", [](TrainConfig& c) -> auto& { return c.tpp.success; }, {"stood", "kept_up"});
  reg_double(r, "tpp.lambda_v", [](TrainConfig& c) -> auto& { return c.tpp.lambda_v; }, -1, 1e6);
  reg_double(r, "tpp.lambda_i", [](TrainConfig& c) -> auto& { return c.tpp.lambda_i; }, -1, 1e6);
  reg_double(r, "tpp.lambda_u", [](TrainConfig& c) -> auto& { return c.tpp.lambda_u; }, -1, 1e6);
  // The method's open numbers (Eqs. 8-10), defaults the library's; see MethodConfig.
  reg_double(r, "method.w_c", [](TrainConfig& c) -> auto& { return c.method.w_c; }, 0, 1000);
  reg_double(r, "method.w_m", [](TrainConfig& c) -> auto& { return c.method.w_m; }, 0, 1000);
  reg_double(r, "method.w_k", [](TrainConfig& c) -> auto& { return c.method.w_k; }, 0, 1000);
  reg_double(r, "method.w_s", [](TrainConfig& c) -> auto& { return c.method.w_s; }, 0, 1000);
  reg_double(r, "method.w_d", [](TrainConfig& c) -> auto& { return c.method.w_d; }, 0, 1000);
  reg_double(r, "method.f_n_min", [](TrainConfig& c) -> auto& { return c.method.f_n_min; }, 0, 10000);
  reg_double(r, "method.zeta_k_h", [](TrainConfig& c) -> auto& { return c.method.zeta_k_h; }, 1e-3, 1000);
  reg_double(r, "method.zeta_h_s", [](TrainConfig& c) -> auto& { return c.method.zeta_h_s; }, 0, 2);
  reg_double(r, "method.zeta_k_o", [](TrainConfig& c) -> auto& { return c.method.zeta_k_o; }, 1e-3, 1000);
  reg_double(r, "method.zeta_o_s", [](TrainConfig& c) -> auto& { return c.method.zeta_o_s; }, -1, 1);
  reg_array<6>(r, "method.beta", [](TrainConfig& c) -> auto& { return c.method.beta; }, 0, 10000,
               "margin, knee, slip, height, upright, downhill");
  reg_double(r, "method.m_star", [](TrainConfig& c) -> auto& { return c.method.m_star; }, -1, 1);
  reg_double(r, "method.h_star", [](TrainConfig& c) -> auto& { return c.method.h_star; }, 0, 2);
  reg_double(r, "method.o_star", [](TrainConfig& c) -> auto& { return c.method.o_star; }, -1, 1);
  reg_double(r, "method.e_tol", [](TrainConfig& c) -> auto& { return c.method.e_tol; }, 0, 10000);
  reg_double(r, "method.e_norm", [](TrainConfig& c) -> auto& { return c.method.e_norm; }, 1e-6, 10000);
  reg_double(r, "method.lambda_pot", [](TrainConfig& c) -> auto& { return c.method.lambda_pot; }, 0, 1000);
  reg_double(r, "start.clip_fraction", [](TrainConfig& c) -> auto& { return c.start.clip_fraction; }, 0, 1);
  reg_double(r, "start.phase_min", [](TrainConfig& c) -> auto& { return c.start.phase_min; }, 0, 1);
  reg_double(r, "start.phase_floor", [](TrainConfig& c) -> auto& { return c.start.phase_floor; }, 0, 1);
  reg_double(r, "start.phase_step", [](TrainConfig& c) -> auto& { return c.start.phase_step; }, 1e-4, 1);
  reg_double(r, "start.promote", [](TrainConfig& c) -> auto& { return c.start.promote; }, 0, 1);
  reg_double(r, "start.demote", [](TrainConfig& c) -> auto& { return c.start.demote; }, 0, 1);
  reg_int(r, "start.window", [](TrainConfig& c) -> auto& { return c.start.window; }, 1, 1000000);
  reg_double(r, "start.phase_band", [](TrainConfig& c) -> auto& { return c.start.phase_band; }, 1e-3, 1);
  reg_double(r, "start.below_floor", [](TrainConfig& c) -> auto& { return c.start.below_floor; }, 0, 1);
}

/// The get-up assist (a vertical pull on the torso) and its schedule.
void add_assist_keys(Registry& r) {
  reg_double(r, "assist.force", [](TrainConfig& c) -> auto& { return c.assist.force; }, 0, 2000);
  reg_double(r, "assist.full_height", [](TrainConfig& c) -> auto& { return c.assist.full_height; }, 0, 2);
  reg_double(r, "assist.off_height", [](TrainConfig& c) -> auto& { return c.assist.off_height; }, 0, 2);
  reg_double(r, "assist.decay", [](TrainConfig& c) -> auto& { return c.assist.decay; }, 0, 1);
  reg_double(r, "assist.promote", [](TrainConfig& c) -> auto& { return c.assist.promote; }, 0, 1);
  reg_int(r, "assist.window", [](TrainConfig& c) -> auto& { return c.assist.window; }, 1, 1000000);
  reg_double(r, "assist.min_scale", [](TrainConfig& c) -> auto& { return c.assist.min_scale; }, 0, 1);
  reg_double(r, "assist.demote", [](TrainConfig& c) -> auto& { return c.assist.demote; }, 0, 1);
  reg_double(r, "assist.rearm", [](TrainConfig& c) -> auto& { return c.assist.rearm; }, 0, 1);
}

/// The run: seed, length, threads, checkpoints and logging.
void add_run_keys(Registry& r) {
  r["run.seed"] = Entry{[](TrainConfig& c, const YAML::Node& n) { c.run.seed = config_scalar<std::uint64_t>(n); },
                        [](const TrainConfig& c) { return std::to_string(c.run.seed); }};
  reg_int(r, "run.iterations", [](TrainConfig& c) -> auto& { return c.run.iterations; }, 0, 100000000);
  reg_int(r, "run.steps_per_env", [](TrainConfig& c) -> auto& { return c.run.steps_per_env; }, 1, 100000);
  reg_int(r, "run.threads", [](TrainConfig& c) -> auto& { return c.run.threads; }, 1, 1024);
  reg_int(r, "run.checkpoint_every", [](TrainConfig& c) -> auto& { return c.run.checkpoint_every; }, 1, 100000000);
  reg_int(r, "run.eval_episodes", [](TrainConfig& c) -> auto& { return c.run.eval_episodes; }, 0, 100000);
  reg_bool(r, "run.progress", [](TrainConfig& c) -> auto& { return c.run.progress; });
  reg_int(r, "run.log_every", [](TrainConfig& c) -> auto& { return c.run.log_every; }, 1, 1000000);
  reg_bool(r, "run.checkpoint_replay", [](TrainConfig& c) -> auto& { return c.run.checkpoint_replay; });
}
}  // namespace

const ConfigRegistry& config_registry() {
  static const ConfigRegistry reg = [] {
    Registry r;
    add_policy_keys(r);
    add_ppo_keys(r);
    add_amp_keys(r);
    add_reward_keys(r);
    add_env_keys(r);
    add_start_keys(r);
    add_assist_keys(r);
    add_run_keys(r);
    return r;
  }();
  return reg;
}

}  // namespace trainer
