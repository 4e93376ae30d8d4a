// eval.cpp — run_eval: both protocols for every policy, Tables II/III, trial log and figure CSVs.
#include "eval/eval.hpp"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "eval_limits.hpp"
#include "policy.hpp"
#include "recorder.hpp"
#include "runner.hpp"
#include "tables.hpp"
#include "unirelo/gates.hpp"

namespace unirelo::eval {
namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path.string());
  f << text;
}

[[noreturn]] void refuse(const std::string& what) { throw std::invalid_argument(what); }

std::string range_text(double lo, double hi) {
  std::ostringstream os;
  os << "[" << lo << ", " << hi << "]";
  return os.str();
}

template <typename T>
void check_range(const char* name, T v, double lo, double hi) {
  const double d = static_cast<double>(v);
  if (!(std::isfinite(d) && d >= lo && d <= hi)) {
    std::ostringstream os;
    os << name << " " << v << " is outside " << range_text(lo, hi);
    refuse(os.str());
  }
}

void refuse_duplicates(const char* flag, const std::vector<std::string>& keys) {
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (keys[i] == keys[k]) refuse(std::string(flag) + " lists \"" + keys[i] + "\" twice (each trial would run twice)");
}

// The same bounds as the CLI flags (cli.cpp), for options set in code.
void validate(const EvalOptions& o) {
  check_range("--seeds", o.seeds, 1, limits::kMaxSeeds);
  check_range("--trials", o.trials, 1, limits::kMaxTrials);
  check_range("--threads", o.threads, 0, limits::kMaxThreads);
  check_range("--batch-envs", o.batch_envs, 1, limits::kMaxBatchEnvs);
  check_range("--horizon", o.horizon_s, limits::kMinHorizon, limits::kMaxHorizon);
  check_range("--forward-cmd", o.forward_cmd, -limits::kMaxCommand, limits::kMaxCommand);
  check_range("--lateral-cmd", o.lateral_cmd, -limits::kMaxCommand, limits::kMaxCommand);
  check_range("--yaw-cmd", o.yaw_cmd, -limits::kMaxCommand, limits::kMaxCommand);
  check_range("--record-trials", o.record_trials, 0, limits::kMaxTrials);
  if (o.terrains.empty()) refuse("no terrains");
  if (o.postures.empty()) refuse("no postures");
  for (const auto& t : o.terrains) (void)parse_terrain(t);
  for (const auto& p : o.postures) (void)parse_posture(p);
  refuse_duplicates("--terrains", o.terrains);
  refuse_duplicates("--postures", o.postures);
  const double jobs = static_cast<double>(o.terrains.size()) * static_cast<double>(o.postures.size()) * o.seeds * o.trials;
  if (jobs > static_cast<double>(limits::kMaxJobs)) {
    std::ostringstream os;
    os << o.terrains.size() << " terrains x " << o.postures.size() << " postures x " << o.seeds << " seeds x "
       << o.trials << " trials = " << jobs << " trials per policy, more than " << limits::kMaxJobs;
    refuse(os.str());
  }
  const int policies = o.policies.empty() ? 2 : static_cast<int>(o.policies.size());
  check_range("--policy count", policies, 1, limits::kMaxPolicies);
  check_range("--fig9-a", o.fig9_policy_a, 0, policies - 1);
  check_range("--fig9-b", o.fig9_policy_b, -1, policies - 1);
  (void)parse_terrain(o.fig9_terrain);
  (void)parse_posture(o.fig9_posture);
  // TrialTracker validates the upright / tracking parameters.
  (void)unirelo::TrialTracker<double>(0.02, o.upright, o.tracking);
}

/// Two policies with one row label would share every table row.
void refuse_duplicate_labels(const std::vector<PolicySpec>& specs) {
  for (std::size_t i = 0; i < specs.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (specs[i].label == specs[k].label)
        refuse("two policies are labelled \"" + specs[i].label + "\" (" + specs[k].source + " and " + specs[i].source +
               "); name them with LABEL=SOURCE");
}

/// Per-seed summaries of the outcomes that pass `keep`, then mean ± std over seeds.
template <typename Keep>
Stats aggregate(const std::vector<TrialOutcome>& outcomes, int seeds, Keep keep) {
  std::vector<std::vector<unirelo::TrialResult<double>>> per_seed(static_cast<std::size_t>(seeds));
  for (const auto& t : outcomes)
    if (keep(t.job)) per_seed[static_cast<std::size_t>(t.job.seed_i)].push_back(t.result);
  std::vector<unirelo::SeedSummary<double>> sums;
  for (const auto& v : per_seed)
    if (!v.empty()) sums.push_back(unirelo::summarize_seed(v));
  if (sums.empty()) return Stats{};
  return unirelo::aggregate_seeds(sums);
}

std::string csv_num(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void append_trials_csv(std::ostringstream& os, const std::string& label, const char* protocol,
                       const EvalOptions& o, const std::vector<TrialOutcome>& outcomes) {
  for (const auto& t : outcomes) {
    const auto& r = t.result;
    os << label << "," << protocol << "," << o.terrains[static_cast<std::size_t>(t.job.terrain_i)] << ","
       << o.postures[static_cast<std::size_t>(t.job.posture_i)] << "," << t.job.seed_i << "," << t.job.trial << ","
       << t.job.template_index << "," << t.job.reset_seed << "," << r.stood << "," << csv_num(r.tts) << ","
       << r.fell << "," << csv_num(r.ttf) << "," << csv_num(100.0 * r.asm_m) << "," << csv_num(r.cte) << ","
       << r.rtsr_success << "," << t.blew_up << "\n";
  }
}

std::string series_csv(const std::string& label, const EvalOptions& o, const SeriesAccumulator& s, double dt) {
  std::ostringstream os;
  auto ms = [](double sum, double sq, int n, double& mean, double& sd) {
    mean = n > 0 ? sum / n : std::nan("");
    sd = n > 1 ? std::sqrt(std::max(0.0, (sq - n * mean * mean) / (n - 1))) : 0.0;
  };
  for (std::size_t ti = 0; ti < s.count.size(); ++ti) {
    for (int k = 0; k < s.steps; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const int n = s.count[ti][ks];
      if (n == 0) continue;
      double am, as, tm, ts, hm, hs;
      ms(s.sum_alpha[ti][ks], s.sq_alpha[ti][ks], n, am, as);
      ms(s.sum_tilt[ti][ks], s.sq_tilt[ti][ks], n, tm, ts);
      ms(s.sum_sigma[ti][ks], s.sq_sigma[ti][ks], n, hm, hs);
      os << label << "," << o.terrains[ti] << "," << csv_num((k + 1) * dt) << "," << n << "," << csv_num(am) << ","
         << csv_num(as) << "," << csv_num(tm) << "," << csv_num(ts) << "," << csv_num(100.0 * hm) << ","
         << csv_num(100.0 * hs) << "\n";
    }
  }
  return os.str();
}

std::string gates_csv() {
  std::ostringstream os;
  os << "alpha,g_frame,g_seq,g_gait,hard_frame,hard_seq,hard_gait\n";
  for (int i = 0; i <= 200; ++i) {
    const double a = i / 200.0;
    const auto g = unirelo::gates(a);
    const auto h = unirelo::hard_gates(a);
    os << csv_num(a) << "," << csv_num(g[0]) << "," << csv_num(g[1]) << "," << csv_num(g[2]) << "," << h[0] << ","
       << h[1] << "," << h[2] << "\n";
  }
  return os.str();
}

/// Fig. 5 / Fig. 7: mean-centred heightfield of the ROI around the standing robot on each terrain,
/// and its lateral mean (longitudinal profile).
void write_terrain_maps(const EvalOptions& o, const fs::path& dir) {
  g1sim::VecEnv env(sim_config(o, 1));
  std::ostringstream map, prof;
  map << "terrain,x,y,dz_cm\n";
  prof << "terrain,x,roi_mean_cm\n";
  const Roi roi;
  const double spacing = 0.02;
  const int nx = static_cast<int>(std::lround(roi.length / spacing)) + 1;
  const int ny = static_cast<int>(std::lround(roi.width / spacing)) + 1;
  for (const auto& key : o.terrains) {
    g1sim::ResetSpec spec;
    spec.terrain = parse_terrain(key);
    spec.seed = mix_seed(o.base_seed, 0x5eedu, static_cast<std::uint64_t>(spec.terrain));
    env.reset(0, spec);
    const g1sim::EnvSignals& sig = env.signals(0);
    const Eigen::Vector3d mid = 0.5 * (sig.p_WK[static_cast<int>(g1sim::KeyBody::kLeftFoot)] +
                                       sig.p_WK[static_cast<int>(g1sim::KeyBody::kRightFoot)]);
    std::vector<double> z(static_cast<std::size_t>(nx * ny));
    double mean = 0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        const double x = -0.5 * roi.length + i * spacing, y = -0.5 * roi.width + j * spacing;
        const double h = env.terrain_height(0, mid.x() + x, mid.y() + y);
        z[static_cast<std::size_t>(i * ny + j)] = h;
        mean += h;
      }
    mean /= static_cast<double>(z.size());
    for (int i = 0; i < nx; ++i) {
      double row = 0;
      const double x = -0.5 * roi.length + i * spacing;
      for (int j = 0; j < ny; ++j) {
        const double dz = z[static_cast<std::size_t>(i * ny + j)] - mean;
        row += dz;
        map << key << "," << csv_num(x) << "," << csv_num(-0.5 * roi.width + j * spacing) << ","
            << csv_num(100.0 * dz) << "\n";
      }
      prof << key << "," << csv_num(x) << "," << csv_num(100.0 * row / ny) << "\n";
    }
  }
  write_file(dir / "fig5_heightmap.csv", map.str());
  write_file(dir / "fig7_profile.csv", prof.str());
}

/// Fig. 9: one start (fig9_terrain, fig9_posture, first matching template, base seed) under Protocol B
/// for policies a and b: forward velocity, pelvis pitch, α and the gates over time.
void write_fig9(const EvalOptions& o, const std::vector<PolicySpec>& specs,
                std::vector<std::unique_ptr<Policy>>& policies, const fs::path& dir) {
  const int last = static_cast<int>(policies.size()) - 1;
  const int a = std::clamp(o.fig9_policy_a, 0, last);
  const int b = o.fig9_policy_b < 0 ? std::min(a + 1, last) : std::clamp(o.fig9_policy_b, 0, last);
  std::ostringstream os;
  os << "policy,t,v_x,pitch_deg,h,o,alpha,g_frame,g_seq,g_gait,dominant,stood,fell\n";
  EvalOptions one = o;
  one.terrains = {o.fig9_terrain};
  one.postures = {o.fig9_posture};
  one.seeds = 1;
  one.trials = 1;
  g1sim::VecEnv probe(sim_config(one, 1));
  const std::vector<TrialJob> jobs = make_jobs(one, probe.templates());
  for (int which : {a, b}) {
    g1sim::VecEnv env(sim_config(one, 1, policies[static_cast<std::size_t>(which)]->gait_clock()));
    const double dt = env.config().dt * env.config().decimation;
    const int steps = std::max(1, static_cast<int>(std::lround(o.horizon_s / dt)));
    env.reset(0, trial_reset_spec(jobs[0], Eigen::Vector3d(o.forward_cmd, 0, 0)));
    unirelo::TrialTracker<double> tracker(dt, o.upright, o.tracking);
    std::vector<float> act(g1sim::kNumJoints, 0.0f);
    for (int k = 0; k < steps; ++k) {
      act_per_env(*policies[static_cast<std::size_t>(which)], env.observations(), env.obs_dim(), 1, act.data());
      env.step(act.data());
      if (env.blew_up(0)) break;
      const g1sim::EnvSignals& sig = env.signals(0);
      const LibStep ls = lib_step(sig.lib);
      const auto sample = trial_sample(sig, ls.margin);
      tracker.step(sample);
      const Eigen::Matrix3d R = sig.quat_WB.toRotationMatrix();
      const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
      const auto g = unirelo::gates(ls.alpha);
      os << specs[static_cast<std::size_t>(which)].label << "," << csv_num((k + 1) * dt) << "," << csv_num(sample.v_x)
         << "," << csv_num(pitch * 180.0 / M_PI) << "," << csv_num(sig.h) << "," << csv_num(sig.o) << ","
         << csv_num(ls.alpha) << "," << csv_num(g[0]) << "," << csv_num(g[1]) << "," << csv_num(g[2]) << ","
         << unirelo::dominant_branch(ls.alpha) << "," << tracker.stood() << "," << tracker.fell() << "\n";
    }
    if (a == b) break;
  }
  write_file(dir / "fig9_trace.csv", os.str());
}

}  // namespace

PolicySpec parse_policy_spec(const std::string& text) {
  PolicySpec s;
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    s.source = text;
    s.label = (text == "zero" || text == "untrained") ? text : fs::path(text).stem().string();
    s.auto_label = text != "zero" && text != "untrained";
  } else {
    s.label = text.substr(0, eq);
    s.source = text.substr(eq + 1);
  }
  if (s.label.empty() || s.source.empty())
    throw std::invalid_argument("policy \"" + text + "\" needs a non-empty LABEL=SOURCE or SOURCE (zero, untrained, "
                                "a .pt or .onnx file)");
  return s;
}

int run_rollout(const RolloutOptions& ro) {
  try {
    EvalOptions o;
    o.terrains = {ro.terrain};
    o.postures = {ro.posture};
    o.seeds = 1;   // the one job is made directly (make_job), not from a list of seeds x trials
    o.trials = 1;
    o.base_seed = ro.seed;
    o.pushes = ro.pushes;
    o.sim = ro.sim;
    o.batch_envs = 1;
    o.horizon_s = ro.seconds;
    o.domain_randomization = ro.domain_randomization;
    o.forward_cmd = ro.forward_cmd;
    o.lateral_cmd = ro.lateral_cmd;
    o.yaw_cmd = ro.yaw_cmd;
    o.templates_path = ro.templates_path;
    o.model_path = ro.model_path;
    o.figures = false;
    UNIRELO_THROW_UNLESS(!ro.out.empty(), "--out is empty");
    check_range("--trial", ro.trial, 0, limits::kMaxTrials - 1);
    check_range("--seed-index", ro.seed_index, 0, limits::kMaxSeeds - 1);
    validate(o);
    PolicySpec spec = parse_policy_spec(ro.policy);
    auto policy = make_policy(spec);
    if (spec.auto_label && !policy->label_hint().empty()) spec.label = policy->label_hint();
    torch::set_num_threads(1);

    std::vector<TrialJob> jobs;
    {
      g1sim::VecEnv probe(sim_config(o, 1));
      jobs = {make_job(o, probe.templates(), 0, 0, ro.seed_index, ro.trial)};
    }
    const fs::path out(ro.out);
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    RolloutRecorder rec(o, jobs, RecordContext{spec.label, spec.source, policy->describe(), ro.command_protocol}, "",
                        0);
    rec.set_single_file(ro.out);
    const auto outcomes = run_trials(*policy, ro.command_protocol, jobs, o, nullptr, nullptr, &rec);
    const auto& r = outcomes.at(0).result;
    const auto& entry = rec.entries().at(0);
    std::cout << "wrote " << ro.out << ": " << entry["frames"].get<int>() << " frames, "
              << entry["bytes"].get<std::size_t>() << " bytes; " << (r.stood ? "stood" : "did not stand");
    if (r.stood) std::cout << " (TTS " << r.tts << " s)" << (r.fell ? ", then fell" : "");
    std::cout << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "unirelo rollout: error: " << e.what() << "\n";
    return 2;
  }
}

int run_eval(const EvalOptions& options) {
  if (options.sim == "both") return run_sim2sim(options);
  try {
    validate(options);
    std::vector<PolicySpec> specs = options.policies;
    if (specs.empty()) specs = {{"zero", "zero"}, {"untrained", "untrained"}};
    std::vector<std::unique_ptr<Policy>> policies;
    for (auto& s : specs) {
      policies.push_back(make_policy(s));
      if (s.auto_label && !policies.back()->label_hint().empty()) s.label = policies.back()->label_hint();
    }
    refuse_duplicate_labels(specs);
    torch::set_num_threads(1);  // inference batches are small; the sim owns the cores (TBB)

    const fs::path dir(options.out_dir);
    fs::create_directories(dir);

    // Fail early (and cheaply) on a bad template set / posture.
    std::vector<TrialJob> jobs;
    {
      g1sim::VecEnv probe(sim_config(options, 1));
      jobs = make_jobs(options, probe.templates());
      if (options.figures) {  // the Fig. 9 start must exist too
        EvalOptions one = options;
        one.terrains = {options.fig9_terrain};
        one.postures = {options.fig9_posture};
        (void)make_jobs(one, probe.templates());
      }
    }
    const bool run_a = options.protocol != Protocol::kContinuousCommand;
    const bool run_b = options.protocol != Protocol::kZeroCommand;

    Table2 t2;
    t2.terrains = options.terrains;
    Table2 t2p;  // Table II per start posture (rows "policy · posture")
    t2p.terrains = options.terrains;
    Table3 t3;
    t3.terrains = options.terrains;
    t3.postures = options.postures;
    t3.cells.resize(options.postures.size());
    std::ostringstream trials_csv, series;
    trials_csv << "policy,protocol,terrain,posture,seed,trial,template,reset_seed,stood,tts,fell,ttf,asm_cm,cte,"
                  "rtsr_success,blew_up\n";
    series << "policy,terrain,t,n,alpha_mean,alpha_std,tilt_mean,tilt_std,sigma_h_cm_mean,sigma_h_cm_std\n";
    const double dt = g1sim::SimConfig{}.dt * g1sim::SimConfig{}.decimation;
    int blowups = 0;
    nlohmann::json recorded = nlohmann::json::array();
    const bool record = !options.record_dir.empty();
    auto recorder_for = [&](std::size_t p, bool command) {
      RecordContext ctx{specs[p].label, specs[p].source, policies[p]->describe(), command};
      return std::make_unique<RolloutRecorder>(options, jobs, ctx, options.record_dir, options.record_trials);
    };
    auto keep_records = [&](const std::unique_ptr<RolloutRecorder>& r) {
      if (r) recorded.insert(recorded.end(), r->entries().begin(), r->entries().end());
    };

    // Trials that blew up end at the blow-up: their rows measure the sim, not the policy.
    std::vector<std::string> blown_up;  // "<label> protocol X: k of n trials"
    std::string all_blew_up;  // the first policy and protocol whose every trial blew up
    auto count_blowups = [&](const std::string& label, const char* protocol, const std::vector<TrialOutcome>& out) {
      std::size_t k = 0;
      for (const auto& t : out) k += t.blew_up ? 1 : 0;
      if (k == 0) return;
      std::ostringstream os;
      os << label << " protocol " << protocol << ": " << k << " of " << out.size() << " trials";
      blown_up.push_back(os.str());
      std::cerr << "[eval] warning: " << os.str() << " blew up (non-finite or runaway sim state; the trial ends there)\n";
      if (k == out.size() && all_blew_up.empty()) all_blew_up = os.str();
    };

    for (std::size_t p = 0; p < policies.size(); ++p) {
      const std::string& label = specs[p].label;
      std::cerr << "[eval] " << label << ": " << policies[p]->describe() << "\n";
      if (run_a) {
        SeriesAccumulator acc;
        auto rec = record ? recorder_for(p, false) : nullptr;
        const auto out = run_trials(*policies[p], false, jobs, options, options.figures ? &acc : nullptr, &blowups,
                                    rec.get());
        keep_records(rec);
        count_blowups(label, "A", out);
        append_trials_csv(trials_csv, label, "zero", options, out);
        if (options.figures) series << series_csv(label, options, acc, dt);
        t2.rows.push_back(label);
        std::vector<Stats> row;
        for (std::size_t k = 0; k < options.terrains.size(); ++k)
          row.push_back(aggregate(out, options.seeds, [k](const TrialJob& j) { return j.terrain_i == static_cast<int>(k); }));
        t2.cells.push_back(row);
        for (std::size_t q = 0; q < options.postures.size(); ++q) {  // the same trials, one row per start
          t2p.rows.push_back(label + " · " + options.postures[q]);
          std::vector<Stats> prow;
          for (std::size_t k = 0; k < options.terrains.size(); ++k)
            prow.push_back(aggregate(out, options.seeds, [k, q](const TrialJob& j) {
              return j.terrain_i == static_cast<int>(k) && j.posture_i == static_cast<int>(q);
            }));
          t2p.cells.push_back(prow);
        }
        std::cerr << "[eval]   protocol A: " << out.size() << " trials\n";
      }
      if (run_b) {
        auto rec = record ? recorder_for(p, true) : nullptr;
        const auto out = run_trials(*policies[p], true, jobs, options, nullptr, &blowups, rec.get());
        keep_records(rec);
        count_blowups(label, "B", out);
        append_trials_csv(trials_csv, label, "command", options, out);
        t3.rows.push_back(label);
        for (std::size_t q = 0; q < options.postures.size(); ++q) {
          std::vector<Stats> row;
          for (std::size_t k = 0; k < options.terrains.size(); ++k)
            row.push_back(aggregate(out, options.seeds, [k, q](const TrialJob& j) {
              return j.terrain_i == static_cast<int>(k) && j.posture_i == static_cast<int>(q);
            }));
          t3.cells[q].push_back(row);
        }
        std::cerr << "[eval]   protocol B: " << out.size() << " trials\n";
      }
    }

    std::ostringstream md;
    md << "# UniReLo evaluation\n\n" << options.seeds << " seeds × " << options.trials
       << " trials per posture–terrain combination, horizon " << options.horizon_s << " s, base seed "
       << options.base_seed << "; mean ± std over seeds; physics " << options.sim << ". Sim blow-ups: " << blowups
       << ".\n\n";
    if (!blown_up.empty()) {
      md << "**Warning: trials blew up** (non-finite or runaway sim state; each such trial ends at the blow-up, so "
            "these rows do not measure the policy):\n\n";
      for (const auto& b : blown_up) md << "- " << b << "\n";
      md << "\n";
    }
    if (run_a) {
      const std::string s = table2_markdown(t2);
      write_file(dir / "table2.md", s);
      write_file(dir / "table2.csv", table2_csv(t2));
      write_file(dir / "table2.tex", table2_latex(t2));
      md << "## Table II — zero-command get-up-to-stand (SR %, TTS s, TTF s)\n\n" << s << "\n";
      const std::string sp = table2_markdown(t2p);
      write_file(dir / "table2_postures.md", sp);
      write_file(dir / "table2_postures.csv", table2_csv(t2p));
      md << "### Table II by start posture (the same trials)\n\n" << sp << "\n";
    }
    if (run_b) {
      const std::string s = table3_markdown(t3);
      write_file(dir / "table3.md", s);
      write_file(dir / "table3.csv", table3_csv(t3));
      write_file(dir / "table3.tex", table3_latex(t3));
      md << "## Table III — continuous command " << options.forward_cmd
         << " m/s (RTSR %, ASM cm, CTE)\n\n" << s << "\n";
    }
    if (record) {
      write_record_index(options.record_dir, recorded, options);
      std::cerr << "[eval] recorded " << recorded.size() << " trials into " << options.record_dir
                << " (watch them: unirelo view " << options.record_dir << ")\n";
    }
    write_file(dir / "trials.csv", trials_csv.str());
    write_file(dir / "report.md", md.str());
    std::cout << md.str();

    if (options.figures) {
      write_file(dir / "fig3_gates.csv", gates_csv());
      if (run_a) write_file(dir / "fig6_series.csv", series.str());
      write_terrain_maps(options, dir);
      write_fig9(options, specs, policies, dir);
    }
    if (!all_blew_up.empty()) {
      std::cerr << "unirelo eval: error: every trial blew up (" << all_blew_up << "); see "
                << (dir / "report.md").string() << "\n";
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "unirelo eval: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace unirelo::eval
