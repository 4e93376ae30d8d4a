// config.cpp — the YAML config: documents, nested and dotted keys, duplicates, --set overrides and
// the schedule, each value through the key registry (config_registry.cpp), then the cross-field checks.
#include "trainer/config.hpp"

#include "config_registry.hpp"

#include "trainer/checkpoint.hpp"  // read_whole_file

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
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

/// "<source>:<line>" for a node that came from a document (yaml-cpp marks are 0-based), else "<source>".
std::string config_where(const std::string& source, const YAML::Mark& m) {
  return m.is_null() || m.line < 0 ? source : source + ":" + std::to_string(m.line + 1);
}

void set_key(TrainConfig& cfg, const std::string& key, const YAML::Node& value, const std::string& where,
             const std::string& value_text) {
  const auto& reg = config_registry();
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

/// "schedule entry N (at S env steps)": how errors and resumes.txt name entry i.
std::string entry_where(const ScheduleEntry& e, std::size_t i) {
  return "schedule entry " + std::to_string(i + 1) + " (at " + std::to_string(e.at_steps) + " env steps)";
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

/// Every stage of `base`'s schedule applied in order to a copy: a bad stage (key, value, cross-field
/// rule) fails when the config is read, not when the run reaches it. `prefix` names the source.
void check_stages(const TrainConfig& base, const std::string& prefix) {
  TrainConfig staged = base;
  for (std::size_t i = 0; i < base.schedule.size(); ++i) apply_entry(staged, base.schedule[i], prefix + entry_where(base.schedule[i], i));
}

/// A schedule entry's gate: `until: {<log column>: <least value>, ...}` with `wait_max: <env steps>`
/// (both or neither). The columns are checked against the log when the run starts
/// (check_schedule_columns): which columns a log has depends on the whole config.
void parse_gate(const YAML::Node& item, ScheduleEntry& e, const std::string& where, const std::string& source) {
  const YAML::Node until = item["until"], wait = item["wait_max"];
  if (!until && !wait) return;
  if (!until || !wait)
    throw std::runtime_error(where + ": key 'schedule." + std::string(until ? "wait_max" : "until") +
                             "': a gated entry needs both 'until' and 'wait_max' (value '" + node_text(item) + "')");
  if (!until.IsMap() || until.size() == 0)
    throw std::runtime_error(where + ": key 'schedule.until': expected a non-empty mapping of log columns to least values (value '" +
                             node_text(until) + "')");
  for (const auto& kv : until) {
    const std::string col = kv.first.IsScalar() ? kv.first.as<std::string>() : node_text(kv.first);
    double v = 0;
    try {
      v = config_double(kv.second);
    } catch (const BadValue& b) {
      throw std::runtime_error(config_where(source, kv.first.Mark()) + ": key 'schedule.until': column '" + col + "': " +
                               b.what() + " (value '" + node_text(kv.second) + "')");
    }
    for (const auto& [c2, v2] : e.until)
      if (c2 == col)
        throw std::runtime_error(config_where(source, kv.first.Mark()) + ": key 'schedule.until': column '" + col +
                                 "' given twice in one entry (value '" + node_text(kv.second) + "')");
    e.until.emplace_back(col, v);
  }
  double w = 0;
  try {
    w = config_double(wait);
  } catch (const BadValue& b) {
    throw std::runtime_error(where + ": key 'schedule.wait_max': " + b.what() + " (value '" + node_text(wait) + "')");
  }
  if (w < 1 || w > 1e15 || w != std::floor(w))
    throw std::runtime_error(where + ": key 'schedule.wait_max': must be a whole number of env steps in [1, 1e15] (value '" +
                             node_text(wait) + "')");
  e.wait_max = static_cast<std::int64_t>(w);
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
      if (k != "at" && k != "set" && k != "until" && k != "wait_max")
        throw std::runtime_error(where + ": key 'schedule': unknown entry field '" + node_text(kv.first) +
                                 "' (an entry has 'at' and 'set', and a gated one 'until' and 'wait_max')");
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
      if (config_registry().count(key) == 0)
        throw std::runtime_error(config_where(source, kv.first.Mark()) + ": key 'schedule.set': unknown key '" + key +
                                 "' (value '" + node_text(kv.second) + "')");
      if (key == "env.gait_clock")
        throw std::runtime_error(config_where(source, kv.first.Mark()) + ": key 'schedule.set': key '" + key +
                                 "' cannot change during a run: it changes the observation size (value '" +
                                 node_text(kv.second) + "')");
      for (const auto& [k2, v2] : e.set)
        if (k2 == key)
          throw std::runtime_error(config_where(source, kv.first.Mark()) + ": key 'schedule.set': key '" + key +
                                   "' given twice in one entry (value '" + node_text(kv.second) + "')");
      e.set.emplace_back(key, node_text(kv.second));
    }
    parse_gate(item, e, where, source);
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
    s += "}";
    if (!sched[i].until.empty()) {
      s += ", until: {";
      for (std::size_t k = 0; k < sched[i].until.size(); ++k)
        s += (k ? ", " : "") + sched[i].until[k].first + ": " + config_fmt(sched[i].until[k].second);
      s += "}, wait_max: " + std::to_string(sched[i].wait_max);
    }
    s += "}";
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
    if (v.IsMap() && config_registry().count(key) == 0) {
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
  check_stages(base, source + ": ");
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
  if (key == "schedule") {  // the whole schedule by hand (an experiment's branch: `--set schedule=[]`)
    cfg.schedule = parse_schedule(v, "--set");
    check_stages(cfg, "--set: ");
    return;
  }
  set_key(cfg, key, v, "--set", text);
  validate(cfg, "--set " + assignment);
}

std::string to_yaml(const TrainConfig& cfg) {
  std::string out = "# unirelo trainer configuration (every key; dotted keys = nesting)\n";
  for (const auto& [key, e] : config_registry()) out += key + ": " + e.get(cfg) + "\n";
  if (!cfg.schedule.empty()) out += "schedule: " + schedule_text(cfg.schedule) + "\n";
  return out;
}

void validate(const TrainConfig& cfg, const std::string& source) {
  if (cfg.assist.force > 0 && !(cfg.assist.off_height > cfg.assist.full_height))
    throw std::runtime_error(source + ": key 'assist.off_height': must exceed assist.full_height (value '" +
                             config_fmt(cfg.assist.off_height) + "', full_height " + config_fmt(cfg.assist.full_height) + ")");
  if (cfg.method.e_norm <= cfg.method.e_tol)
    throw std::runtime_error(source + ": key 'method.e_norm': must exceed method.e_tol (value '" +
                             config_fmt(cfg.method.e_norm) + "', e_tol " + config_fmt(cfg.method.e_tol) + ")");
  if (cfg.assist.demote > 0 && cfg.assist.demote >= cfg.assist.promote)
    throw std::runtime_error(source + ": key 'assist.demote': must be below assist.promote (value '" +
                             config_fmt(cfg.assist.demote) + "', promote " + config_fmt(cfg.assist.promote) + ")");
  if (cfg.start.demote >= cfg.start.promote)
    throw std::runtime_error(source + ": key 'start.demote': must be below start.promote (value '" +
                             config_fmt(cfg.start.demote) + "', promote " + config_fmt(cfg.start.promote) + ")");
  if (cfg.start.phase_floor > cfg.start.phase_min)
    throw std::runtime_error(source + ": key 'start.phase_floor': must not exceed start.phase_min (value '" +
                             config_fmt(cfg.start.phase_floor) + "', phase_min " + config_fmt(cfg.start.phase_min) + ")");
  if (cfg.env.gait_clock && cfg.env.backend == "fake")
    throw std::runtime_error(source + ": key 'env.gait_clock': the fake backend has no gait clock (value 'true'; "
                             "use env.backend bullet or mujoco)");
  for (const auto& [key, w] : {std::pair<const char*, double>{"reward.gait_contact", cfg.reward.gait_contact},
                               {"reward.swing_height", cfg.reward.swing_height},
                               {"reward.swing_unload", cfg.reward.swing_unload},
                               {"reward.gait_joint_ref", cfg.reward.gait_joint_ref},
                               {"env.gait_feedforward", cfg.env.gait_feedforward},
                               {"ppo.gait_bc", cfg.ppo.gait_bc}})
    if (w > 0 && !cfg.env.gait_clock)
      throw std::runtime_error(source + ": key '" + key + "': reads the gait clock's phase, but env.gait_clock is false (value '" +
                               config_fmt(w) + "')");
  const long batch = static_cast<long>(cfg.env.num_envs) * cfg.run.steps_per_env;
  if (batch < cfg.ppo.minibatches)
    throw std::runtime_error(source + ": key 'ppo.minibatches': more minibatches than samples per iteration (value '" +
                             std::to_string(cfg.ppo.minibatches) + "', samples " + std::to_string(batch) + ")");
}

TrainConfig config_at(const TrainConfig& cfg, std::int64_t env_steps) {
  ScheduleClock on_time;
  on_time.gates_passed = static_cast<int>(cfg.schedule.size());
  return config_at(cfg, env_steps, on_time);
}

TrainConfig config_at(const TrainConfig& cfg, std::int64_t env_steps, const ScheduleClock& clock) {
  TrainConfig out = cfg;
  const std::int64_t t = env_steps - clock.delay;
  int gates = 0;
  for (std::size_t i = 0; i < cfg.schedule.size() && cfg.schedule[i].at_steps <= t; ++i) {
    if (!cfg.schedule[i].until.empty() && gates++ >= clock.gates_passed) break;  // its gate is still closed
    apply_entry(out, cfg.schedule[i], entry_where(cfg.schedule[i], i));
  }
  return out;
}

namespace {
/// The index of column `name` in `columns`, or -1.
long find_column(const std::vector<std::string>& columns, const std::string& name) {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<long>(it - columns.begin());
}
}  // namespace

void check_schedule_columns(const TrainConfig& cfg, const std::vector<std::string>& columns) {
  for (std::size_t i = 0; i < cfg.schedule.size(); ++i)
    for (const auto& [col, v] : cfg.schedule[i].until)
      if (find_column(columns, col) < 0) {
        std::string some;
        for (const auto& c : columns)
          if (c.rfind("success_", 0) == 0 || c == "standing_upright_s" || c == "mean_alpha") some += (some.empty() ? "" : ", ") + c;
        throw std::runtime_error(entry_where(cfg.schedule[i], i) + ": key 'schedule.until': '" + col +
                                 "' is not a column of this run's log (value '" + config_fmt(v) + "'; e.g. " + some + ")");
      }
}

std::string step_schedule_clock(const TrainConfig& cfg, ScheduleClock& clock, std::int64_t env_steps,
                                const std::vector<std::string>& columns, const std::vector<double>& row) {
  int gates = 0;
  for (std::size_t i = 0; i < cfg.schedule.size(); ++i) {
    const ScheduleEntry& e = cfg.schedule[i];
    if (e.until.empty() || gates++ < clock.gates_passed) continue;
    const std::int64_t t = env_steps - clock.delay;
    if (t < e.at_steps) return {};  // the pending gate's mark is not reached
    std::string met;
    bool open = true;
    for (const auto& [col, least] : e.until) {
      const long k = find_column(columns, col);
      if (k < 0 || static_cast<std::size_t>(k) >= row.size())
        throw std::runtime_error(entry_where(e, i) + ": key 'schedule.until': '" + col + "' is not a column of this run's log");
      const double v = row[static_cast<std::size_t>(k)];
      met += (met.empty() ? "" : ", ") + col + " " + config_fmt(v) + (v >= least ? " >= " : " < ") + config_fmt(least);
      if (!(std::isfinite(v) && v >= least)) open = false;
    }
    // The steps past the mark were spent waiting (also in the iteration whose row opens the gate):
    // the clock stands at the mark.
    const std::int64_t over = t - e.at_steps;
    clock.delay += over;
    clock.waiting += over;
    if (!open && clock.waiting < e.wait_max) return {};
    const std::string waited = std::to_string(clock.waiting);
    ++clock.gates_passed;
    clock.waiting = 0;
    return entry_where(e, i) + ": gate " + (open ? "opened" : "timed out") + " after waiting " + waited +
           " env steps (" + met + "); later marks move by " + std::to_string(clock.delay);
  }
  return {};
}

std::vector<std::string> config_keys() {
  std::vector<std::string> keys;
  for (const auto& kv : config_registry()) keys.push_back(kv.first);
  return keys;
}

}  // namespace trainer
