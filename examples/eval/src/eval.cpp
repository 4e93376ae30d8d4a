// eval.cpp — run_eval: both protocols for every policy, Tables II/III, trial log and figure CSVs.
#include "eval/eval.hpp"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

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

void validate(const EvalOptions& o) {
  UNIRELO_THROW_UNLESS(o.seeds >= 1, "seeds =", o.seeds);
  UNIRELO_THROW_UNLESS(o.trials >= 1, "trials =", o.trials);
  UNIRELO_THROW_UNLESS(o.batch_envs >= 1, "batch_envs =", o.batch_envs);
  UNIRELO_THROW_UNLESS(std::isfinite(o.horizon_s) && o.horizon_s > 0, "horizon_s =", o.horizon_s);
  UNIRELO_THROW_UNLESS(std::isfinite(o.forward_cmd), "forward_cmd =", o.forward_cmd);
  UNIRELO_THROW_UNLESS(!o.terrains.empty(), "no terrains");
  UNIRELO_THROW_UNLESS(!o.postures.empty(), "no postures");
  for (const auto& t : o.terrains) (void)parse_terrain(t);
  for (const auto& p : o.postures) (void)parse_posture(p);
  (void)parse_terrain(o.fig9_terrain);
  (void)parse_posture(o.fig9_posture);
  // TrialTracker validates the upright / tracking parameters.
  (void)unirelo::TrialTracker<double>(0.02, o.upright, o.tracking);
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
  const int a = std::clamp(o.fig9_policy_a, 0, static_cast<int>(policies.size()) - 1);
  const int b = std::clamp(o.fig9_policy_b, 0, static_cast<int>(policies.size()) - 1);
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
    g1sim::VecEnv env(sim_config(one, 1));
    const double dt = env.config().dt * env.config().decimation;
    const int steps = std::max(1, static_cast<int>(std::lround(o.horizon_s / dt)));
    g1sim::ResetSpec spec;
    spec.terrain = jobs[0].terrain;
    spec.template_index = jobs[0].template_index;
    spec.seed = jobs[0].reset_seed;
    spec.command = Eigen::Vector3d(o.forward_cmd, 0, 0);
    env.reset(0, spec);
    unirelo::TrialTracker<double> tracker(dt, o.upright, o.tracking);
    std::vector<float> act(g1sim::kNumJoints, 0.0f);
    for (int k = 0; k < steps; ++k) {
      policies[static_cast<std::size_t>(which)]->act(env.observations(), 1, act.data());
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
  UNIRELO_THROW_UNLESS(!s.label.empty() && !s.source.empty(), "policy spec \"" + text + "\" needs LABEL=SOURCE");
  return s;
}

int run_rollout(const RolloutOptions& ro) {
  try {
    EvalOptions o;
    o.terrains = {ro.terrain};
    o.postures = {ro.posture};
    o.seeds = 1;
    o.trials = ro.trial + 1;
    o.base_seed = ro.seed;
    o.batch_envs = 1;
    o.horizon_s = ro.seconds;
    o.domain_randomization = ro.domain_randomization;
    o.forward_cmd = ro.forward_cmd;
    o.templates_path = ro.templates_path;
    o.model_path = ro.model_path;
    o.figures = false;
    UNIRELO_THROW_UNLESS(!ro.out.empty(), "--out is empty");
    UNIRELO_THROW_UNLESS(ro.trial >= 0, "trial =", ro.trial);
    validate(o);
    PolicySpec spec = parse_policy_spec(ro.policy);
    auto policy = make_policy(spec);
    if (spec.auto_label && !policy->label_hint().empty()) spec.label = policy->label_hint();
    torch::set_num_threads(1);

    std::vector<TrialJob> jobs;
    {
      g1sim::VecEnv probe(sim_config(o, 1));
      jobs = make_jobs(o, probe.templates());
    }
    jobs = {jobs.back()};  // trial `ro.trial` of seed 0 (the last job of the list)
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

    for (std::size_t p = 0; p < policies.size(); ++p) {
      const std::string& label = specs[p].label;
      std::cerr << "[eval] " << label << ": " << policies[p]->describe() << "\n";
      if (run_a) {
        SeriesAccumulator acc;
        auto rec = record ? recorder_for(p, false) : nullptr;
        const auto out = run_trials(*policies[p], false, jobs, options, options.figures ? &acc : nullptr, &blowups,
                                    rec.get());
        keep_records(rec);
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
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "unirelo eval: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace unirelo::eval
