// config.cpp — table-driven YAML config: one registry entry per dotted key with a parser (string →
// field, validating) and a printer (field → YAML flow text).
#include "trainer/config.hpp"

#include "trainer/checkpoint.hpp"  // read_whole_file

#include <algorithm>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

namespace trainer {

const char* variant_name(Variant v) noexcept {
  switch (v) {
    case Variant::kFull: return "full";
    case Variant::kNoTcg: return "no-tcg";
    case Variant::kNoTpp: return "no-tpp";
    case Variant::kSingleScale: return "single-scale";
    case Variant::kHardGated: return "hard-gated";
  }
  return "unknown";
}

namespace {

constexpr std::uint64_t kMaxConfigBytes = 1 << 20;  // a real config is ~2 kB

struct BadValue : std::runtime_error {
  using std::runtime_error::runtime_error;
};

YAML::Node config_parse_flow(const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw BadValue(std::string("not valid YAML: ") + e.what());
  }
}

template <typename T>
T config_scalar(const YAML::Node& n) {
  if (!n.IsScalar()) throw BadValue("expected a scalar");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw BadValue("wrong type");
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

struct Entry {
  std::function<void(TrainConfig&, const YAML::Node&)> set;
  std::function<std::string(const TrainConfig&)> get;
};

using Registry = std::map<std::string, Entry>;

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

const Registry& registry() {
  static const Registry reg = [] {
    Registry r;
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
    const double big = 1e9;
    reg_int_list(r, "policy.actor_hidden", [](TrainConfig& c) -> auto& { return c.policy.actor_hidden; }, 1, 8192, false);
    reg_int_list(r, "policy.critic_hidden", [](TrainConfig& c) -> auto& { return c.policy.critic_hidden; }, 1, 8192, false);
    reg_double(r, "policy.init_std", [](TrainConfig& c) -> auto& { return c.policy.init_std; }, 1e-4, 10);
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
    reg_double(r, "ppo.reward_scale", [](TrainConfig& c) -> auto& { return c.ppo.reward_scale; }, 1e-6, 1e6);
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
    reg_double(r, "reward.sigma_lin", [](TrainConfig& c) -> auto& { return c.reward.sigma_lin; }, 1e-4, 100);
    reg_double(r, "reward.sigma_yaw", [](TrainConfig& c) -> auto& { return c.reward.sigma_yaw; }, 1e-4, 100);
    reg_double(r, "reward.cmd_scale", [](TrainConfig& c) -> auto& { return c.reward.cmd_scale; }, 0, 100);
    reg_double(r, "amp.input_noise", [](TrainConfig& c) -> auto& { return c.amp.input_noise; }, 0, 10);
    reg_string(r, "amp.gp_samples", [](TrainConfig& c) -> auto& { return c.amp.gp_samples; }, {"reference", "both"});
    reg_double(r, "reward.free_joint_weight", [](TrainConfig& c) -> auto& { return c.reward.free_joint_weight; }, 0, 100);
    reg_bool(r, "env.fall_termination", [](TrainConfig& c) -> auto& { return c.env.fall_termination; });
    reg_string(r, "tpp.success", [](TrainConfig& c) -> auto& { return c.tpp.success; }, {"stood", "kept_up"});
    reg_range(r, "command.vx", [](TrainConfig& c) -> auto& { return c.command.vx; }, -5, 5);
    reg_range(r, "command.vy", [](TrainConfig& c) -> auto& { return c.command.vy; }, -5, 5);
    reg_range(r, "command.wz", [](TrainConfig& c) -> auto& { return c.command.wz; }, -5, 5);
    reg_double(r, "command.zero_fraction", [](TrainConfig& c) -> auto& { return c.command.zero_fraction; }, 0, 1);
    reg_string(r, "env.backend", [](TrainConfig& c) -> auto& { return c.env.backend; }, {"bullet", "g1", "mujoco", "fake"});
    r["env.backend"].set = [set = r["env.backend"].set](TrainConfig& c, const YAML::Node& n) {
      set(c, n);
      if (c.env.backend == "g1") c.env.backend = "bullet";  // the former name of bullet (old configs, checkpoints)
    };
    reg_string(r, "reward.task_blend", [](TrainConfig& c) -> auto& { return c.reward.task_blend; },
               {"paper", "retain_rise"});
    reg_string(r, "reward.rise_form", [](TrainConfig& c) -> auto& { return c.reward.rise_form; }, {"sum", "product"});
    reg_int(r, "env.num_envs", [](TrainConfig& c) -> auto& { return c.env.num_envs; }, 1, 1 << 16);
    reg_double(r, "env.standing_fraction", [](TrainConfig& c) -> auto& { return c.env.standing_fraction; }, 0, 1);
    reg_double(r, "env.episode_seconds", [](TrainConfig& c) -> auto& { return c.env.episode_seconds; }, 0.02, 3600);
    r["env.terrains"] = Entry{[](TrainConfig& c, const YAML::Node& n) {
                                if (!n.IsSequence() || n.size() == 0) throw BadValue("expected a non-empty list");
                                std::vector<std::string> out;
                                for (const auto& x : n) {
                                  const auto s = config_scalar<std::string>(x);
                                  if (s != "flat" && s != "gravel" && s != "slope10" && s != "slope15")
                                    throw BadValue("terrain '" + s + "' not in {flat, gravel, slope10, slope15}");
                                  out.push_back(s);
                                }
                                c.env.terrains = out;
                              },
                              [](const TrainConfig& c) {
                                std::string s = "[";
                                for (const auto& t : c.env.terrains) s += (s.size() > 1 ? ", " : "") + t;
                                return s + "]";
                              }};
    r["amp.masked_joints"] = Entry{[](TrainConfig& c, const YAML::Node& n) {
                                     if (!n.IsSequence()) throw BadValue("expected a list of joint or feature names");
                                     std::vector<std::string> out;
                                     for (const auto& x : n) {
                                       const auto s = config_scalar<std::string>(x);
                                       if (s.empty()) throw BadValue("an empty name");
                                       if (std::find(out.begin(), out.end(), s) != out.end())
                                         throw BadValue("'" + s + "' is listed twice");
                                       out.push_back(s);
                                     }
                                     c.amp.masked_joints = out;
                                   },
                                   [](const TrainConfig& c) {
                                     std::string s = "[";
                                     for (const auto& t : c.amp.masked_joints) s += (s.size() > 1 ? ", " : "") + t;
                                     return s + "]";
                                   }};
    reg_bool(r, "env.domain_randomization", [](TrainConfig& c) -> auto& { return c.env.domain_randomization; });
    reg_bool(r, "env.pushes", [](TrainConfig& c) -> auto& { return c.env.pushes; });
    reg_bool(r, "env.standing_fall_reset", [](TrainConfig& c) -> auto& { return c.env.standing_fall_reset; });
    reg_string(r, "env.templates_path", [](TrainConfig& c) -> auto& { return c.env.templates_path; });
    reg_string(r, "env.clips_path", [](TrainConfig& c) -> auto& { return c.env.clips_path; });
    reg_int(r, "env.sim_threads", [](TrainConfig& c) -> auto& { return c.env.sim_threads; }, 0, 1024);
    reg_double(r, "tpp.lambda_v", [](TrainConfig& c) -> auto& { return c.tpp.lambda_v; }, -1, 1e6);
    reg_double(r, "tpp.lambda_i", [](TrainConfig& c) -> auto& { return c.tpp.lambda_i; }, -1, 1e6);
    reg_double(r, "tpp.lambda_u", [](TrainConfig& c) -> auto& { return c.tpp.lambda_u; }, -1, 1e6);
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
    reg_bool(r, "policy.privileged_critic", [](TrainConfig& c) -> auto& { return c.policy.privileged_critic; });
    reg_double(r, "env.action_scale", [](TrainConfig& c) -> auto& { return c.env.action_scale; }, 1e-3, 10);
    reg_bool(r, "reward.collision_after_upright", [](TrainConfig& c) -> auto& { return c.reward.collision_after_upright; });
    reg_double(r, "start.clip_fraction", [](TrainConfig& c) -> auto& { return c.start.clip_fraction; }, 0, 1);
    reg_double(r, "start.phase_min", [](TrainConfig& c) -> auto& { return c.start.phase_min; }, 0, 1);
    reg_double(r, "start.phase_floor", [](TrainConfig& c) -> auto& { return c.start.phase_floor; }, 0, 1);
    reg_double(r, "start.phase_step", [](TrainConfig& c) -> auto& { return c.start.phase_step; }, 1e-4, 1);
    reg_double(r, "start.promote", [](TrainConfig& c) -> auto& { return c.start.promote; }, 0, 1);
    reg_double(r, "start.demote", [](TrainConfig& c) -> auto& { return c.start.demote; }, 0, 1);
    reg_int(r, "start.window", [](TrainConfig& c) -> auto& { return c.start.window; }, 1, 1000000);
    reg_double(r, "start.phase_band", [](TrainConfig& c) -> auto& { return c.start.phase_band; }, 1e-3, 1);
    reg_double(r, "start.below_floor", [](TrainConfig& c) -> auto& { return c.start.below_floor; }, 0, 1);
    reg_double(r, "assist.force", [](TrainConfig& c) -> auto& { return c.assist.force; }, 0, 2000);
    reg_double(r, "assist.full_height", [](TrainConfig& c) -> auto& { return c.assist.full_height; }, 0, 2);
    reg_double(r, "assist.off_height", [](TrainConfig& c) -> auto& { return c.assist.off_height; }, 0, 2);
    reg_double(r, "assist.decay", [](TrainConfig& c) -> auto& { return c.assist.decay; }, 0, 1);
    reg_double(r, "assist.promote", [](TrainConfig& c) -> auto& { return c.assist.promote; }, 0, 1);
    reg_int(r, "assist.window", [](TrainConfig& c) -> auto& { return c.assist.window; }, 1, 1000000);
    reg_double(r, "assist.min_scale", [](TrainConfig& c) -> auto& { return c.assist.min_scale; }, 0, 1);
    reg_double(r, "assist.rearm", [](TrainConfig& c) -> auto& { return c.assist.rearm; }, 0, 1);
    return r;
  }();
  return reg;
}

/// "<source>:<line>" for a node that came from a document (yaml-cpp marks are 0-based), else "<source>".
std::string config_where(const std::string& source, const YAML::Mark& m) {
  return m.is_null() || m.line < 0 ? source : source + ":" + std::to_string(m.line + 1);
}

void set_key(TrainConfig& cfg, const std::string& key, const YAML::Node& value, const std::string& where,
             const std::string& value_text) {
  const auto& reg = registry();
  const auto it = reg.find(key);
  if (it == reg.end())
    throw std::runtime_error(where + ": unknown key '" + key + "' (value '" + value_text + "')");
  try {
    it->second.set(cfg, value);
  } catch (const BadValue& e) {
    throw std::runtime_error(where + ": key '" + key + "': " + e.what() + " (value '" + value_text + "')");
  }
}

void config_flow_style(YAML::Node n) {
  if (n.IsSequence() || n.IsMap()) n.SetStyle(YAML::EmitterStyle::Flow);
  if (n.IsSequence())
    for (auto c : n) config_flow_style(c);
  if (n.IsMap())
    for (auto kv : n) config_flow_style(kv.second);
}

/// One-line YAML text of a value for error messages (block sequences and maps in flow style).
std::string node_text(const YAML::Node& n) {
  YAML::Node c = YAML::Clone(n);
  config_flow_style(c);
  YAML::Emitter e;
  e << YAML::Flow << c;
  return e.c_str();
}

/// Applies one schedule entry's assignments to `cfg` (each through the key registry, then the
/// cross-field checks); `where` names the entry in errors.
void apply_entry(TrainConfig& cfg, const ScheduleEntry& e, const std::string& where) {
  for (const auto& [key, text] : e.set) {
    YAML::Node v;
    try {
      v = config_parse_flow(text);
    } catch (const BadValue& b) {
      throw std::runtime_error(where + ": key '" + key + "': " + b.what() + " (value '" + text + "')");
    }
    set_key(cfg, key, v, where, text);
  }
  validate(cfg, where);
}

/// `schedule:` — a list of {at: <env steps>, set: {<dotted key>: <value>, ...}}, at non-decreasing.
/// Every entry is checked here by applying the schedule, in order, to the defaults' copy of each
/// key, so a bad key or value is reported at load with its line, not hours into a run.
std::vector<ScheduleEntry> parse_schedule(const YAML::Node& n, const std::string& source) {
  const std::string top = config_where(source, n.Mark());
  if (n.IsNull()) return {};
  if (!n.IsSequence())
    throw std::runtime_error(top + ": key 'schedule': expected a list of {at: <env steps>, set: {key: value}} (value '" +
                             node_text(n) + "')");
  std::vector<ScheduleEntry> out;
  for (const auto& item : n) {
    const std::string where = config_where(source, item.Mark());
    if (!item.IsMap())
      throw std::runtime_error(where + ": key 'schedule': an entry must be {at: <env steps>, set: {...}} (value '" +
                               node_text(item) + "')");
    for (const auto& kv : item) {
      const auto k = kv.first.IsScalar() ? kv.first.as<std::string>() : std::string();
      if (k != "at" && k != "set")
        throw std::runtime_error(where + ": key 'schedule': unknown entry field '" + node_text(kv.first) +
                                 "' (an entry has 'at' and 'set')");
    }
    if (!item["at"] || !item["set"])
      throw std::runtime_error(where + ": key 'schedule': an entry needs both 'at' and 'set' (value '" + node_text(item) + "')");
    ScheduleEntry e;
    double at = 0;
    try {
      at = config_double(item["at"]);
    } catch (const BadValue& b) {
      throw std::runtime_error(where + ": key 'schedule.at': " + b.what() + " (value '" + node_text(item["at"]) + "')");
    }
    if (at < 0 || at > 1e15 || at != std::floor(at))
      throw std::runtime_error(where + ": key 'schedule.at': must be a whole number of env steps in [0, 1e15] (value '" +
                               node_text(item["at"]) + "')");
    e.at_steps = static_cast<std::int64_t>(at);
    if (!out.empty() && e.at_steps < out.back().at_steps)
      throw std::runtime_error(where + ": key 'schedule.at': entries must be in order of env steps (value '" +
                               node_text(item["at"]) + "' after " + std::to_string(out.back().at_steps) + ")");
    const YAML::Node& set = item["set"];
    if (!set.IsMap() || set.size() == 0)
      throw std::runtime_error(where + ": key 'schedule.set': expected a non-empty mapping of dotted keys (value '" +
                               node_text(set) + "')");
    for (const auto& kv : set) {
      const std::string key = kv.first.IsScalar() ? kv.first.as<std::string>() : node_text(kv.first);
      if (registry().count(key) == 0)
        throw std::runtime_error(config_where(source, kv.first.Mark()) + ": key 'schedule.set': unknown key '" + key +
                                 "' (value '" + node_text(kv.second) + "')");
      for (const auto& [k2, v2] : e.set)
        if (k2 == key)
          throw std::runtime_error(config_where(source, kv.first.Mark()) + ": key 'schedule.set': key '" + key +
                                   "' given twice in one entry (value '" + node_text(kv.second) + "')");
      e.set.emplace_back(key, node_text(kv.second));
    }
    out.push_back(std::move(e));
  }
  return out;
}

/// One-line flow text of the schedule (to_yaml's `schedule:` line; parse_schedule reads it back).
std::string schedule_text(const std::vector<ScheduleEntry>& sched) {
  std::string s = "[";
  for (std::size_t i = 0; i < sched.size(); ++i) {
    s += (i ? ", " : "") + std::string("{at: ") + std::to_string(sched[i].at_steps) + ", set: {";
    for (std::size_t k = 0; k < sched[i].set.size(); ++k)
      s += (k ? ", " : "") + sched[i].set[k].first + ": " + sched[i].set[k].second;
    s += "}}";
  }
  return s + "]";
}

/// Counts document starts (the parser events only; no tree is built).
struct ConfigDocCounter : YAML::EventHandler {
  int documents = 0;
  YAML::Mark last_start;
  void OnDocumentStart(const YAML::Mark& m) override {
    ++documents;
    last_start = m;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

/// Sets every leaf of `node` (nested maps become dotted keys). `seen` maps each dotted key already
/// set to its line: yaml-cpp keeps the last of two equal keys silently, so duplicates are caught
/// here — also across spellings (`ppo: {lr: ..}` and `ppo.lr: ..` are the same key).
void walk(TrainConfig& cfg, const YAML::Node& node, const std::string& prefix, const std::string& source,
          std::map<std::string, int>& seen) {
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())
      throw std::runtime_error(config_where(source, kv.first.Mark()) + ": a key must be a plain name (value '" +
                               node_text(kv.first) + "')");
    const std::string key = prefix + kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    const std::string where = config_where(source, kv.first.Mark());
    if (key == "schedule") {
      const auto [it, fresh] = seen.emplace(key, kv.first.Mark().line + 1);
      if (!fresh)
        throw std::runtime_error(where + ": key 'schedule' given twice (first at line " + std::to_string(it->second) + ")");
      cfg.schedule = parse_schedule(v, source);
      continue;
    }
    if (v.IsMap() && registry().count(key) == 0) {
      if (v.size() == 0) throw std::runtime_error(where + ": key '" + key + "': empty mapping (value '{}')");
      walk(cfg, v, key + ".", source, seen);
      continue;
    }
    const int line = kv.first.Mark().line + 1;
    const auto [it, fresh] = seen.emplace(key, line);
    if (!fresh)
      throw std::runtime_error(where + ": key '" + key + "' given twice (first at line " + std::to_string(it->second) +
                               "; value '" + node_text(v) + "')");
    set_key(cfg, key, v, where, node_text(v));
  }
}

}  // namespace

TrainConfig parse_config(const std::string& yaml_text, const std::string& source, TrainConfig base) {
  YAML::Node root;
  bool second = false;
  YAML::Mark second_mark;
  try {
    root = YAML::Load(yaml_text);
    // A second document is looked for with two parser steps at most: YAML::LoadAll loops forever
    // (growing memory) on some malformed input, e.g. a stray ", 1.0]" (found by fuzz_config).
    std::istringstream is(yaml_text);
    YAML::Parser parser(is);
    ConfigDocCounter counter;
    if (parser.HandleNextDocument(counter) && parser.HandleNextDocument(counter) && counter.documents > 1) {
      second = true;
      second_mark = counter.last_start;
    }
  } catch (const YAML::ParserException& e) {
    throw std::runtime_error(config_where(source, e.mark) + ": YAML parse error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(source + ": YAML parse error: " + e.what());
  }
  if (!root.IsDefined() || root.IsNull())
    throw std::runtime_error(source + ": empty config (no keys; a config is a non-empty mapping)");
  if (second)
    throw std::runtime_error(config_where(source, second_mark) + ": a second YAML document (a config is one document)");
  if (!root.IsMap() || root.size() == 0)
    throw std::runtime_error(config_where(source, root.Mark()) + ": top level must be a non-empty mapping (value '" +
                             node_text(root) + "')");
  std::map<std::string, int> seen;
  walk(base, root, "", source, seen);
  validate(base, source);
  // Every stage must be a valid config too (a bad stage fails at load, not when it is reached).
  TrainConfig staged = base;
  for (std::size_t i = 0; i < base.schedule.size(); ++i)
    apply_entry(staged, base.schedule[i], source + ": schedule entry " + std::to_string(i + 1) + " (at " +
                                              std::to_string(base.schedule[i].at_steps) + " env steps)");
  return base;
}

TrainConfig load_config(const std::string& path) {
  return parse_config(read_whole_file(path, "config", kMaxConfigBytes), path);
}

void apply_override(TrainConfig& cfg, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::runtime_error("--set: expected key=value (value '" + assignment + "')");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  YAML::Node v;
  try {
    v = config_parse_flow(text);
  } catch (const BadValue& e) {
    throw std::runtime_error("--set: key '" + key + "': " + e.what() + " (value '" + text + "')");
  }
  set_key(cfg, key, v, "--set", text);
  validate(cfg, "--set " + assignment);
}

std::string to_yaml(const TrainConfig& cfg) {
  std::string out = "# unirelo trainer configuration (every key; dotted keys = nesting)\n";
  for (const auto& [key, e] : registry()) out += key + ": " + e.get(cfg) + "\n";
  if (!cfg.schedule.empty()) out += "schedule: " + schedule_text(cfg.schedule) + "\n";
  return out;
}

void validate(const TrainConfig& cfg, const std::string& source) {
  if (cfg.assist.force > 0 && !(cfg.assist.off_height > cfg.assist.full_height))
    throw std::runtime_error(source + ": key 'assist.off_height': must exceed assist.full_height (value '" +
                             config_fmt(cfg.assist.off_height) + "', full_height " + config_fmt(cfg.assist.full_height) + ")");
  if (cfg.start.demote >= cfg.start.promote)
    throw std::runtime_error(source + ": key 'start.demote': must be below start.promote (value '" +
                             config_fmt(cfg.start.demote) + "', promote " + config_fmt(cfg.start.promote) + ")");
  if (cfg.start.phase_floor > cfg.start.phase_min)
    throw std::runtime_error(source + ": key 'start.phase_floor': must not exceed start.phase_min (value '" +
                             config_fmt(cfg.start.phase_floor) + "', phase_min " + config_fmt(cfg.start.phase_min) + ")");
  const long batch = static_cast<long>(cfg.env.num_envs) * cfg.run.steps_per_env;
  if (batch < cfg.ppo.minibatches)
    throw std::runtime_error(source + ": key 'ppo.minibatches': more minibatches than samples per iteration (value '" +
                             std::to_string(cfg.ppo.minibatches) + "', samples " + std::to_string(batch) + ")");
}

TrainConfig config_at(const TrainConfig& cfg, std::int64_t env_steps) {
  TrainConfig out = cfg;
  for (std::size_t i = 0; i < cfg.schedule.size() && cfg.schedule[i].at_steps <= env_steps; ++i)
    apply_entry(out, cfg.schedule[i], "schedule entry " + std::to_string(i + 1) + " (at " +
                                          std::to_string(cfg.schedule[i].at_steps) + " env steps)");
  return out;
}

std::vector<std::string> config_keys() {
  std::vector<std::string> keys;
  for (const auto& kv : registry()) keys.push_back(kv.first);
  return keys;
}

}  // namespace trainer
