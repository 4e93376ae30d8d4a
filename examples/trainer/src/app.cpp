// app.cpp — training driver: backend selection, CSV log, progress bar, checkpoints, summary.
#include "trainer/app.hpp"

#include "config_registry.hpp"
#include "recipe.hpp"
#include "run_log.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "trainer/checkpoint.hpp"
#include "trainer/comm.hpp"
#include "trainer/fake_env.hpp"
#ifdef UNIRELO_TRAINER_HAS_G1
#include "trainer/g1_backend.hpp"
#endif

namespace trainer {

namespace {

/// The trainer on `cfg` with the env, reference and reward built from `env_cfg` (a rank's share).
std::unique_ptr<Trainer> build_trainer(const TrainConfig& cfg, const TrainConfig& env_cfg) {
  if (cfg.env.backend == "fake") {
    const int mode = cfg.variant == Variant::kHardGated ? 1 : (cfg.variant == Variant::kSingleScale ? 2 : 0);
    const int n = env_cfg.env.num_envs;
    return std::make_unique<Trainer>(cfg, std::make_unique<FakeEnv>(n, 6, env_cfg.run.seed), std::make_unique<FakeReference>(6),
                                     std::make_unique<FakeReward>(n, cfg.amp.rho >= 0 ? cfg.amp.rho : 1.0, mode));
  }
#ifdef UNIRELO_TRAINER_HAS_G1
  G1Parts parts = make_g1_parts(env_cfg);
  return std::make_unique<Trainer>(cfg, std::move(parts.env), std::move(parts.refs), std::move(parts.reward));
#else
  throw std::runtime_error("env.backend '" + cfg.env.backend + "' is not available in this build (configure with "
                           "-DUNIRELO_EXAMPLE_PARTS=\"motion;sim;trainer\" once the library pipeline exists)");
#endif
}

}  // namespace

TrainConfig rank_env_config(const TrainConfig& cfg, int rank, int ranks) {
  const int n = cfg.env.num_envs;
  if (ranks > n)
    throw CollectiveError(std::to_string(ranks) + " ranks but env.num_envs is " + std::to_string(n) +
                          ": every rank needs at least one env (start at most " + std::to_string(n) +
                          " ranks, or raise env.num_envs; it counts the envs of the whole job)");
  if (n % ranks != 0)
    throw CollectiveError("env.num_envs " + std::to_string(n) + " does not split evenly over " + std::to_string(ranks) +
                          " ranks (it counts the envs of the whole job; use a multiple of " + std::to_string(ranks) + ")");
  TrainConfig local = cfg;
  local.env.num_envs = n / ranks;
  local.run.seed = rank_seed(cfg.run.seed, rank);
  const long samples = static_cast<long>(local.env.num_envs) * cfg.run.steps_per_env;
  if (samples < cfg.ppo.minibatches)
    throw CollectiveError("key 'ppo.minibatches': " + std::to_string(cfg.ppo.minibatches) + " minibatches but each of the " +
                          std::to_string(ranks) + " ranks collects " + std::to_string(samples) + " samples per iteration");
  return local;
}

std::unique_ptr<Trainer> make_trainer(const TrainConfig& cfg, Comm* comm) {
  if (comm == nullptr || comm->size() <= 1) return build_trainer(cfg, cfg);
  auto tr = build_trainer(cfg, rank_env_config(cfg, comm->rank(), comm->size()));
  tr->set_comm(comm);
  return tr;
}

void check_same_config(const TrainConfig& cfg, Comm& comm) {
  if (comm.size() <= 1) return;
  const std::string mine = to_yaml(cfg);
  const std::string root = comm.broadcast(mine, 0);
  const bool same = fnv1a64(mine.data(), mine.size()) == fnv1a64(root.data(), root.size()) && mine == root;
  const auto verdicts = comm.gather_all(same ? std::string() : config_difference(mine, root), 0);
  std::string msg;
  for (std::size_t r = 0; r < verdicts.size(); ++r)
    if (!verdicts[r].empty()) msg += (msg.empty() ? "" : "; ") + std::string("rank ") + std::to_string(r) + ": " + verdicts[r];
  if (!msg.empty())
    throw CollectiveError("the ranks were given different configs (" + msg + "); every rank must train the same config");
}

namespace {

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

void progress(int it, int total, double sps, double ret, double alpha, double elapsed, const std::string& starts) {
  const int width = 24;
  const double frac = total > 0 ? static_cast<double>(it) / total : 1.0;
  const int fill = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(fill), '=');
  if (fill < width) bar += '>';
  bar.resize(width, ' ');
  const double eta = it > 0 ? elapsed / it * (total - it) : NAN;
  std::fprintf(stderr, "\r[%s] %d/%d it | %.0f env-steps/s | reward/step %.3g | alpha %.3f |%s ETA %s   ", bar.c_str(), it,
               total, sps, ret, alpha, starts.c_str(), fmt_duration(eta).c_str());
  std::fflush(stderr);
}

/// " prone 0.12 supine 0.00 ..." from the log row's success_<label> columns (last 100 episodes each).
std::string start_success_text(const std::vector<std::string>& cols, const std::vector<double>& row) {
  std::string out;
  for (std::size_t i = 0; i < cols.size() && i < row.size(); ++i) {
    if (cols[i].rfind("success_", 0) != 0 || !std::isfinite(row[i])) continue;
    char buf[48];
    std::snprintf(buf, sizeof buf, " %s %.2f", cols[i].c_str() + 8, row[i]);
    out += buf;
  }
  return out.empty() ? out : " up" + out + " |";
}

/// Fault drill for the data-parallel tests: UNIRELO_FAULT="<rank>:<iteration>" makes that rank
/// throw after that iteration.
void fault_drill(int rank, int iteration) {
  const char* f = std::getenv("UNIRELO_FAULT");
  if (f == nullptr) return;
  int r = -1, it = -1;
  if (std::sscanf(f, "%d:%d", &r, &it) == 2 && r == rank && it == iteration)
    throw std::runtime_error("fault drill (UNIRELO_FAULT=" + std::string(f) + ") after iteration " + std::to_string(iteration));
}

/// One `train`/`resume` call: what the driver's steps share.
struct Run {
  Run(const TrainConfig& c, std::string out, std::string resume, Comm* cm)
      : cfg(c), out_dir(std::move(out)), resume_checkpoint(std::move(resume)), comm(cm) {}
  const TrainConfig& cfg;
  std::string out_dir, resume_checkpoint;
  Comm* comm = nullptr;
  bool writer = true;  ///< rank 0 (or the single process): writes every file
  int rank = 0;
  TrainConfig current;  ///< the recipe stage's config
  std::unique_ptr<Trainer> tr;
  nlohmann::json summary;
  double wall_offset = 0;  ///< wall_s the log had reached before this trainer's clock started
  std::string init_path;   ///< the untrained policy compared against (evaluate_policies)
  [[nodiscard]] std::string path(const char* name) const { return out_dir + "/" + name; }
};

/// Training-curve summary: mean return of the last 100 completed (stochastic) training episodes at
/// the first iteration where it exists vs at the end.
struct Curve {
  double first_ret = NAN, last_ret = NAN, first_alpha = NAN, last_alpha = NAN;
  int first_it = -1;
  void sample(int it, double ret, double alpha) {
    if (!std::isfinite(ret)) return;
    if (first_it < 0) {
      first_it = it;
      first_ret = ret;
      first_alpha = alpha;
    }
    last_ret = ret;
    last_alpha = alpha;
  }
};

void append_line(const std::string& path, const std::string& line) {
  std::ofstream rl(path, std::ios::app);
  rl << line << "\n";
  rl.close();
  if (!rl) throw std::runtime_error(path + ": write failed");
}

/// A key changed on resume (`--set`) that a schedule entry already reached also sets would be set
/// back by the stage's re-derivation before the first iteration: refused, naming the key, the
/// entry and both values, instead of a change that silently does nothing.
void refuse_overrides_the_schedule_undoes(const TrainConfig& saved, const TrainConfig& asked, std::int64_t env_steps,
                                          const ScheduleClock& clock) {
  const TrainConfig staged = config_at(asked, env_steps, clock);
  for (const auto& [key, entry] : config_registry()) {
    const std::string want = entry.get(asked);
    if (want == entry.get(saved) || entry.get(staged) == want) continue;
    std::string where;
    for (std::size_t i = 0; i < asked.schedule.size(); ++i)
      for (const auto& [k, v] : asked.schedule[i].set)
        if (k == key && asked.schedule[i].at_steps <= env_steps - clock.delay)
          where = "schedule entry " + std::to_string(i + 1) + " (at " + std::to_string(asked.schedule[i].at_steps) +
                  " env steps) sets it to " + v;
    throw std::runtime_error("resume --set: key '" + key + "': " + where + ", and a resume at " +
                             std::to_string(env_steps) + " env steps re-applies the schedule, so the value '" + want +
                             "' would be undone (change the schedule instead, e.g. --set schedule=[...])");
  }
}

/// Loads the checkpoint; the writer truncates the log to it and records the resume.
void resume_run(Run& r) {
  const TrainConfig saved = checkpoint_config(r.resume_checkpoint);
  const std::string changes = config_changes(saved, r.cfg);
  r.tr->load_checkpoint(r.resume_checkpoint);
  refuse_overrides_the_schedule_undoes(saved, r.cfg, r.tr->env_steps(), r.tr->schedule_clock());
  if (r.writer) {
    r.wall_offset = truncate_log_to_iteration(r.path("train_log.csv"), r.tr->iteration(), r.tr->log_columns());
    truncate_log_to_iteration(r.path("amp_separation.csv"), r.tr->iteration(), amp_separation_columns());
    append_line(r.path("resumes.txt"), "iteration " + std::to_string(r.tr->iteration()) + " | checkpoint " +
                                           r.resume_checkpoint + " | " + (changes.empty() ? "config unchanged" : changes));
  }
  std::ifstream sf(r.path("summary.json"));
  if (sf) r.summary = nlohmann::json::parse(sf, nullptr, false);
  if (r.summary.is_discarded()) r.summary = nlohmann::json::object();
  if (r.writer)
    std::fprintf(stderr, "[unirelo] resumed %s at iteration %d\n", r.resume_checkpoint.c_str(), r.tr->iteration());
}

/// A new run: the config, and the untrained policy (so that, after training, both policies are
/// evaluated under the SAME final discriminators and reward: the style reward of an untrained
/// discriminator is not comparable with that of a trained one).
void start_run(const Run& r) {
  std::ofstream(r.path("config.yaml")) << to_yaml(r.cfg);
  if (r.cfg.run.eval_episodes > 0)
    write_checkpoint_file(r.path("initial_policy.bin"), {{"policy", r.tr->policy_snapshot()}});
}

/// Enters the recipe's stage for the trainer's step count, if it changed; true when it did.
bool enter_recipe_stage(Run& r) {
  const std::string changes = enter_stage(r.tr, r.current, r.path("checkpoint.bin"), r.comm, r.writer);
  if (changes.empty()) return false;
  if (!r.writer) return true;
  const std::int64_t delay = r.tr->schedule_clock().delay;
  append_line(r.path("resumes.txt"), "iteration " + std::to_string(r.tr->iteration()) + " | schedule stage at " +
                                         std::to_string(r.tr->env_steps()) + " env steps" +
                                         (delay > 0 ? " (schedule clock " + std::to_string(r.tr->env_steps() - delay) + ")" : "") +
                                         " | " + changes);
  std::fprintf(stderr, "[unirelo] stage at %lld env steps: %s\n", static_cast<long long>(r.tr->env_steps()),
               changes.c_str());
  return true;
}

/// One iteration of the recipe's gates on the iteration's log row (rank 0's decision on every rank);
/// a gate that opens or times out is written to resumes.txt and stderr.
void step_recipe_gates(Run& r, const std::vector<double>& row) {
  const ScheduleClock before = r.tr->schedule_clock();
  ScheduleClock clock = before;
  const std::string what = step_schedule_clock(r.current, clock, r.tr->env_steps(), r.tr->log_columns(), row);
  // Data parallel: the log row is the job's (merged), so every rank decides alike; while a gate is
  // deciding (its clock moved), every rank still takes rank 0's clock. No collective otherwise, so
  // a schedule without gates costs nothing per iteration.
  const bool deciding = clock.delay != before.delay || clock.gates_passed != before.gates_passed;
  if (r.comm && r.comm->size() > 1 && deciding) {
    std::string text = std::to_string(clock.delay) + " " + std::to_string(clock.gates_passed) + " " + std::to_string(clock.waiting);
    std::istringstream is(r.comm->broadcast(text, 0));
    is >> clock.delay >> clock.gates_passed >> clock.waiting;
  }
  r.tr->set_schedule_clock(clock);
  if (what.empty() || !r.writer) return;
  append_line(r.path("resumes.txt"), "iteration " + std::to_string(r.tr->iteration()) + " | " + what);
  std::fprintf(stderr, "[unirelo] %s\n", what.c_str());
}

std::size_t column_index(const std::vector<std::string>& cols, const char* name) {
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == name) return i;
  return 0;
}

/// The iterations: stage, iterate, log, progress, checkpoint.
void train_loop(Run& r, Curve& curve, ParallelStats& pstats) {
  const auto& cfg = r.cfg;
  std::optional<TrainLog> csv;
  const std::string csv_path = r.path("train_log.csv");
  if (r.writer)
    csv.emplace(csv_path, r.resume_checkpoint.empty() || !std::filesystem::exists(csv_path), r.tr->log_columns());
  const std::string ckpt = r.path("checkpoint.bin");
  const auto t0 = std::chrono::steady_clock::now();
  const int start = r.tr->iteration();
  const auto& cols0 = r.tr->log_columns();
  const std::size_t c_sps = column_index(cols0, "steps_per_s"), c_ret = column_index(cols0, "mean_step_reward");
  const std::size_t c_alpha = column_index(cols0, "mean_alpha"), c_epret = column_index(cols0, "mean_return");
  const std::size_t c_wall = column_index(cols0, "wall_s");
  double last_wall = r.wall_offset;
  if (enter_recipe_stage(r)) r.wall_offset = last_wall;
  while (r.tr->iteration() < cfg.run.iterations) {
    if (enter_recipe_stage(r)) r.wall_offset = last_wall;  // a rebuilt trainer's clock starts at 0; the log's goes on
    auto row = r.tr->run_iteration();
    step_recipe_gates(r, row);
    if (c_wall > 0) row[c_wall] += r.wall_offset;  // wall_s continues the resumed run's clock
    if (c_wall > 0) last_wall = row[c_wall];
    const int it = r.tr->iteration();
    if (r.comm) pstats.sample(*r.comm, r.tr->last_timing().total, row[c_sps], r.tr->gradient_collectives());
    fault_drill(r.rank, it);
    if (csv && (it % cfg.run.log_every == 0 || it == cfg.run.iterations)) csv->write(row);
    curve.sample(it, row[c_epret], row[c_alpha]);
    if (r.writer && cfg.run.progress) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      progress(it - start, cfg.run.iterations - start, row[c_sps], row[c_ret], row[c_alpha], el,
               start_success_text(r.tr->log_columns(), row));
    }
    if (it % cfg.run.checkpoint_every == 0 || it == cfg.run.iterations) {
      r.tr->verify_ranks_agree();  // data parallel: every rank holds rank 0's learning state
      if (r.writer) {
        r.tr->save_checkpoint(ckpt);
        append_amp_separation(r.path("amp_separation.csv"), it, r.tr->env_steps(), r.tr->amp_separation(2048),
                              r.tr->env(), 8);
      }
    }
  }
  if (r.writer && cfg.run.progress) std::fprintf(stderr, "\n");
  if (r.writer && r.tr->iteration() == start) r.tr->save_checkpoint(ckpt);
}

/// The trained and the untrained policy, deterministic and stochastic, from the same starts.
void evaluate_policies(Run& r) {
  const auto& cfg = r.cfg;
  auto& summary = r.summary;
  const std::uint64_t eval_seed = cfg.run.seed * 7919 + 1;
  std::fprintf(stderr, "[unirelo] evaluating the trained policy...\n");
  summary["trained"] = eval_json(r.tr->evaluate(cfg.run.eval_episodes, eval_seed));
  summary["trained_stochastic"] = eval_json(r.tr->evaluate(cfg.run.eval_episodes, eval_seed, true));
  r.init_path = r.path("initial_policy.bin");
  if (!std::filesystem::exists(r.init_path) && !r.resume_checkpoint.empty())  // resume --out NEWDIR
    r.init_path = (std::filesystem::path(r.resume_checkpoint).parent_path() / "initial_policy.bin").string();
  const std::string& init_path = r.init_path;
  if (std::filesystem::exists(init_path)) {
    std::fprintf(stderr, "[unirelo] evaluating the untrained policy (same initial states, final discriminators)...\n");
    const std::string trained = r.tr->policy_snapshot();
    r.tr->restore_policy(section(read_checkpoint_file(init_path), "policy", init_path));
    summary["untrained"] = eval_json(r.tr->evaluate(cfg.run.eval_episodes, eval_seed));
    summary["untrained_stochastic"] = eval_json(r.tr->evaluate(cfg.run.eval_episodes, eval_seed, true));
    r.tr->restore_policy(trained);
  }
  summary["evaluation"] =
      "trained/untrained: deterministic (mean action); *_stochastic: actions sampled from the Gaussian policy "
      "(the objective PPO optimizes) with the same noise stream; same initial states and seeds for both "
      "policies, reward computed with the final discriminators";
}

/// The run's figures and the trained − untrained differences.
void summarize(Run& r, const Curve& curve) {
  auto& summary = r.summary;
  summary["iterations"] = r.tr->iteration();
  summary["env_steps"] = r.tr->env_steps();
  summary["variant"] = variant_name(r.cfg.variant);
  if (curve.first_it >= 0)
    summary["training_curve"] = {{"first_iteration_with_episodes", curve.first_it},
                                 {"first_mean_episode_return", curve.first_ret},
                                 {"last_mean_episode_return", curve.last_ret},
                                 {"first_mean_alpha", curve.first_alpha},
                                 {"last_mean_alpha", curve.last_alpha},
                                 {"note", "stochastic training episodes (last 100), rewards under the discriminators "
                                          "of their time"}};
  auto diff = [&summary](const char* a, const char* b, const char* key) {
    return summary[a][key].get<double>() - summary[b][key].get<double>();
  };
  if (summary.contains("untrained_stochastic")) {
    summary["stochastic_return_improvement"] = diff("trained_stochastic", "untrained_stochastic", "mean_return");
    summary["stochastic_return_without_style_improvement"] =
        diff("trained_stochastic", "untrained_stochastic", "mean_return_without_style");
  }
  if (summary.contains("untrained")) {
    summary["return_improvement"] = diff("trained", "untrained", "mean_return");
    summary["return_without_style_improvement"] = diff("trained", "untrained", "mean_return_without_style");
    summary["alpha_improvement"] = diff("trained", "untrained", "mean_alpha");
    if (summary["trained"]["standing_upright_s"].is_number() && summary["untrained"]["standing_upright_s"].is_number())
      summary["standing_upright_improvement_s"] = diff("trained", "untrained", "standing_upright_s");
  }
}

void print_summary(const nlohmann::json& summary, const std::string& init_path) {
  const auto& tr_eval = summary["trained"];
  std::printf("get-up success (fallen starts): %s of %d | standing starts: %s of %d\n",
              tr_eval["success_by_start_kind"]["fallen"]["successes"].dump().c_str(),
              tr_eval["success_by_start_kind"]["fallen"]["episodes"].get<int>(),
              tr_eval["success_by_start_kind"]["standing"]["successes"].dump().c_str(),
              tr_eval["success_by_start_kind"]["standing"]["episodes"].get<int>());
  if (!summary.contains("untrained")) {
    std::printf("stochastic policy: trained mean return %.4g (without style %.4g) | mean action: trained mean return "
                "%.4g, mean alpha %.4f (no untrained policy to compare: %s not found)\n",
                summary["trained_stochastic"]["mean_return"].get<double>(),
                summary["trained_stochastic"]["mean_return_without_style"].get<double>(),
                summary["trained"]["mean_return"].get<double>(), summary["trained"]["mean_alpha"].get<double>(),
                init_path.c_str());
    return;
  }
  const auto us = summary.value("untrained_stochastic", nlohmann::json::object());
  std::printf("stochastic policy: untrained mean return %.4g (without style %.4g) | trained %.4g (without style %.4g)\n",
              us.value("mean_return", NAN), us.value("mean_return_without_style", NAN),
              summary["trained_stochastic"]["mean_return"].get<double>(),
              summary["trained_stochastic"]["mean_return_without_style"].get<double>());
  const auto u = summary.value("untrained", nlohmann::json::object());
  std::printf("mean action:       untrained: mean return %.4g (without style %.4g), mean alpha %.4f | trained: mean return %.4g "
              "(without style %.4g), mean alpha %.4f\n",
              u.value("mean_return", NAN), u.value("mean_return_without_style", NAN), u.value("mean_alpha", NAN),
              summary["trained"]["mean_return"].get<double>(),
              summary["trained"]["mean_return_without_style"].get<double>(), summary["trained"]["mean_alpha"].get<double>());
}


}  // namespace

int run_training(const TrainConfig& cfg, const std::string& out_dir, const std::string& resume_checkpoint, Comm* comm) {
  // Data parallel: every rank trains, rank 0 alone writes (log, checkpoints, summary, progress).
  Run r(cfg, out_dir, resume_checkpoint, comm);
  r.writer = comm == nullptr || comm->rank() == 0;
  r.rank = comm ? comm->rank() : 0;
  if (comm) check_same_config(cfg, *comm);
  if (r.writer) {
    std::filesystem::create_directories(out_dir);
    for (const auto& stale : remove_stale_checkpoint_temps(out_dir))
      std::fprintf(stderr, "[unirelo] removed %s (left by a writer that no longer runs)\n", stale.c_str());
  }
  // The recipe's stage: a new run starts in the stage of 0 env steps; a resume runs the
  // checkpoint's own config and enter_stage moves it on if its step count says so.
  r.current = resume_checkpoint.empty() ? config_at(cfg, 0, ScheduleClock{}) : cfg;
  r.tr = make_trainer(r.current, comm);
  check_schedule_columns(r.current, r.tr->log_columns());  // a gate's columns, before any training
  if (!resume_checkpoint.empty())
    resume_run(r);
  else if (r.writer)
    start_run(r);
  Curve curve;
  ParallelStats pstats;
  if (comm) comm->start_watchdog(watchdog_seconds());  // MPI: a rank that stops is named, the job ends
  train_loop(r, curve, pstats);
  if (comm) comm->stop_watchdog();  // rank 0 evaluates alone; the others are done
  if (r.writer && comm && (comm->size() > 1 || std::string(comm->name()) == "mpi"))
    std::ofstream(r.path("parallel.json")) << pstats.json(*comm, cfg).dump(2) << "\n";
  // Evaluation runs on rank 0's envs alone (no collectives); the other ranks are done.
  if (r.writer && cfg.run.eval_episodes > 0) {
    evaluate_policies(r);
    summarize(r, curve);
    std::ofstream(r.path("summary.json")) << r.summary.dump(2) << "\n";
    print_summary(r.summary, r.init_path);
  }
  return 0;
}

}  // namespace trainer
