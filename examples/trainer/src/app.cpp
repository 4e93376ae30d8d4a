// app.cpp — training driver: backend selection, CSV log, progress bar, checkpoints, summary.
#include "trainer/app.hpp"

#include "recipe.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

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

nlohmann::json by_start_json(const EvalSummary& e) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [label, c] : e.by_start)
    j[label] = {{"episodes", c.first}, {"successes", c.second},
                {"success_rate", c.first > 0 ? static_cast<double>(c.second) / c.first : 0.0}};
  return j;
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

nlohmann::json eval_json(const EvalSummary& e) {
  // Success per start kind: the get-up rate (fallen starts) is the headline; "success_rate" stays
  // the share of all starts (standing ones included) for readers of older summaries.
  int fallen = 0, fallen_ok = 0, standing = 0, standing_ok = 0;
  for (const auto& [label, c] : e.by_start) {
    (label == "standing" ? standing : fallen) += c.first;
    (label == "standing" ? standing_ok : fallen_ok) += c.second;
  }
  auto rate = [](int ok, int n) { return n > 0 ? nlohmann::json(static_cast<double>(ok) / n) : nlohmann::json(); };
  return {{"getup_success_rate", rate(fallen_ok, fallen)},
          {"success_by_start_kind",
           {{"fallen", {{"episodes", fallen}, {"successes", fallen_ok}, {"success_rate", rate(fallen_ok, fallen)}}},
            {"standing", {{"episodes", standing}, {"successes", standing_ok}, {"success_rate", rate(standing_ok, standing)}}}}},
          {"episodes", e.episodes},          {"mean_return", e.mean_return},
          {"mean_step_reward", e.mean_step_reward}, {"mean_alpha", e.mean_alpha},
          {"success_rate", e.success_rate},  {"mean_return_without_style", e.mean_return_without_style},
          {"standing_episodes", e.standing_episodes},
          {"standing_upright_s", std::isfinite(e.standing_upright_s) ? nlohmann::json(e.standing_upright_s) : nlohmann::json()},
          {"fallen_success_rate", std::isfinite(e.fallen_success_rate) ? nlohmann::json(e.fallen_success_rate) : nlohmann::json()},
          {"success_by_start", by_start_json(e)}};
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

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// Per-iteration cost figures of a data-parallel run (medians written to <out>/parallel.json).
struct ParallelStats {
  std::vector<double> iter_s, steps_per_s, comm_s[Comm::kChannels], bytes, calls;
  CommStats last[Comm::kChannels];
  void sample(const Comm& c, double iteration_s, double sps) {
    iter_s.push_back(iteration_s);
    steps_per_s.push_back(sps);
    double b = 0, n = 0;
    for (int k = 0; k < Comm::kChannels; ++k) {
      const auto& s = c.stats(k);
      comm_s[k].push_back(s.seconds - last[k].seconds);
      b += static_cast<double>(s.bytes - last[k].bytes);
      n += static_cast<double>(s.calls - last[k].calls);
      last[k] = s;
    }
    bytes.push_back(b);
    calls.push_back(n);
  }
  nlohmann::json json(const Comm& c, const TrainConfig& cfg) const {
    // the first iteration (warm-up: allocation, first checkpoint) is left out when there are more
    auto tail = [this](const std::vector<double>& v) {
      return v.size() > 1 ? std::vector<double>(v.begin() + 1, v.end()) : v;
    };
    const double it = median(tail(iter_s)), c0 = median(tail(comm_s[0])), c1 = median(tail(comm_s[1]));
    return {{"ranks", c.size()},
            {"communicator", c.name()},
            {"envs_per_rank", cfg.env.num_envs / c.size()},
            {"iterations_measured", static_cast<int>(tail(iter_s).size())},
            {"median_iteration_s", it},
            {"median_env_steps_per_s", median(tail(steps_per_s))},
            {"median_comm_s_rollout_and_ppo", c0},
            {"median_comm_s_discriminators", c1},
            {"comm_share_rollout_and_ppo", it > 0 ? c0 / it : NAN},
            {"median_bytes_per_iteration", median(tail(bytes))},
            {"median_collectives_per_iteration", median(tail(calls))},
            {"note", "per rank; comm seconds include waiting for the slowest rank; the discriminator channel "
                     "overlaps the PPO update (its own thread)"}};
  }
};

/// Iteration in the first field of a log row, or -1 if it is not a plain non-negative integer.
long log_row_iteration(const std::string& line) {
  const auto comma = line.find(',');
  const std::string f = line.substr(0, comma);
  if (f.empty() || f.size() > 12 || f.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(f);
}

}  // namespace

double truncate_log_to_iteration(const std::string& csv_path, int iteration, const std::vector<std::string>& columns) {
  std::ifstream in(csv_path, std::ios::binary);
  if (!in) return 0;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  in.close();
  auto split = [](const std::string& line) {
    std::vector<std::string> f;
    std::size_t p = 0;
    for (;;) {
      const auto c = line.find(',', p);
      f.push_back(line.substr(p, c == std::string::npos ? std::string::npos : c - p));
      if (c == std::string::npos) return f;
      p = c + 1;
    }
  };
  std::string header_now;
  for (std::size_t i = 0; i < columns.size(); ++i) header_now += (i ? "," : "") + columns[i];
  // A resume whose configuration adds or drops log columns (e.g. a new start label) rewrites the log
  // under the new header: each old row keeps its values by column name, new columns stay empty.
  std::vector<long> source_of;  // new column -> old column index, -1 = absent; empty = same header
  std::size_t wall_col = 0;
  bool have_wall = false;
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == "wall_s") {
      wall_col = i;
      have_wall = true;
    }
  std::string kept;
  double wall = 0;
  std::size_t pos = 0;
  bool header = true;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // an unterminated last row was cut by a kill: dropped
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (header) {
      header = false;
      if (!columns.empty() && line != header_now) {
        const auto old = split(line);
        for (const auto& c : columns) {
          const auto it = std::find(old.begin(), old.end(), c);
          source_of.push_back(it == old.end() ? -1 : static_cast<long>(it - old.begin()));
        }
        kept += header_now + "\n";
      } else {
        kept += line + "\n";
      }
      continue;
    }
    const long it = log_row_iteration(line);
    if (it < 0 || it > iteration) continue;  // after the checkpoint (rerun now) or not a row
    std::vector<std::string> fields = split(line);
    if (!source_of.empty()) {
      std::vector<std::string> mapped;
      for (const long k : source_of)
        mapped.push_back(k >= 0 && static_cast<std::size_t>(k) < fields.size() ? fields[static_cast<std::size_t>(k)] : "");
      fields = std::move(mapped);
      for (std::size_t i = 0; i < fields.size(); ++i) kept += (i ? "," : "") + fields[i];
      kept += "\n";
    } else {
      kept += line + "\n";
    }
    if (have_wall && wall_col < fields.size()) {
      const std::string& f = fields[wall_col];
      char* end = nullptr;
      const double w = std::strtod(f.c_str(), &end);
      if (!f.empty() && end == f.c_str() + f.size() && std::isfinite(w) && w >= 0) wall = w;
    }
  }
  if (kept != text) {
    const std::string tmp = csv_path + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << kept;
      out.close();
      if (!out) throw std::runtime_error(tmp + ": write failed");
    }
    std::filesystem::rename(tmp, csv_path);
  }
  return wall;
}

std::string config_changes(const TrainConfig& before, const TrainConfig& after) {
  auto lines = [](const std::string& yaml) {
    std::map<std::string, std::string> m;
    std::istringstream is(yaml);
    for (std::string l; std::getline(is, l);) {
      if (l.empty() || l[0] == '#') continue;
      const auto colon = l.find(": ");
      if (colon != std::string::npos) m[l.substr(0, colon)] = l.substr(colon + 2);
    }
    return m;
  };
  const auto a = lines(to_yaml(before)), b = lines(to_yaml(after));
  std::string out;
  for (const auto& [key, v] : b) {
    const auto it = a.find(key);
    const std::string old = it == a.end() ? "(absent)" : it->second;
    if (old != v) out += (out.empty() ? "" : " | ") + key + ": " + old + " -> " + v;
  }
  return out;
}

int run_training(const TrainConfig& cfg, const std::string& out_dir, const std::string& resume_checkpoint, Comm* comm) {
  // Data parallel: every rank trains, rank 0 alone writes (log, checkpoints, summary, progress).
  const bool writer = comm == nullptr || comm->rank() == 0;
  const int rank = comm ? comm->rank() : 0;
  if (comm) check_same_config(cfg, *comm);
  if (writer) {
    std::filesystem::create_directories(out_dir);
    for (const auto& stale : remove_stale_checkpoint_temps(out_dir))
      std::fprintf(stderr, "[unirelo] removed %s (left by a writer that no longer runs)\n", stale.c_str());
  }
  // The recipe's stage: a new run starts in the stage of 0 env steps; a resume runs the
  // checkpoint's own config and enter_stage below moves it on if its step count says so.
  TrainConfig current = resume_checkpoint.empty() ? config_at(cfg, 0) : cfg;
  auto tr = make_trainer(current, comm);
  const std::uint64_t eval_seed = cfg.run.seed * 7919 + 1;
  nlohmann::json summary;
  const std::string summary_path = out_dir + "/summary.json";
  double wall_offset = 0;
  if (!resume_checkpoint.empty()) {
    const std::string changes = config_changes(checkpoint_config(resume_checkpoint), cfg);
    tr->load_checkpoint(resume_checkpoint);
    if (writer) {
      wall_offset = truncate_log_to_iteration(out_dir + "/train_log.csv", tr->iteration(), tr->log_columns());
      std::ofstream rl(out_dir + "/resumes.txt", std::ios::app);
      rl << "iteration " << tr->iteration() << " | checkpoint " << resume_checkpoint << " | "
         << (changes.empty() ? "config unchanged" : changes) << "\n";
      rl.close();
      if (!rl) throw std::runtime_error(out_dir + "/resumes.txt: write failed");
    }
    std::ifstream sf(summary_path);
    if (sf) summary = nlohmann::json::parse(sf, nullptr, false);
    if (summary.is_discarded()) summary = nlohmann::json::object();
    if (writer) std::fprintf(stderr, "[unirelo] resumed %s at iteration %d\n", resume_checkpoint.c_str(), tr->iteration());
  } else if (writer) {
    std::ofstream(out_dir + "/config.yaml") << to_yaml(cfg);
    // The untrained policy is kept so that, after training, both policies are evaluated under the
    // SAME final discriminators and reward (the style reward of an untrained discriminator is not
    // comparable with that of a trained one).
    if (cfg.run.eval_episodes > 0) write_checkpoint_file(out_dir + "/initial_policy.bin", {{"policy", tr->policy_snapshot()}});
  }
  const std::string csv_path = out_dir + "/train_log.csv";
  const bool fresh_csv = resume_checkpoint.empty() || !std::filesystem::exists(csv_path);
  std::ofstream csv;
  if (writer) {
    csv.open(csv_path, fresh_csv ? std::ios::trunc : std::ios::app);
    if (!csv) throw std::runtime_error(csv_path + ": cannot open for writing");
  }
  if (writer && fresh_csv) {
    const auto& cols = tr->log_columns();
    for (std::size_t i = 0; i < cols.size(); ++i) csv << (i ? "," : "") << cols[i];
    csv << "\n";
  }
  const std::string ckpt = out_dir + "/checkpoint.bin";
  const auto t0 = std::chrono::steady_clock::now();
  const int start = tr->iteration();
  const auto& cols = tr->log_columns();
  auto col = [&cols](const char* name) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == name) return i;
    return std::size_t(0);
  };
  const std::size_t c_sps = col("steps_per_s"), c_ret = col("mean_step_reward"), c_alpha = col("mean_alpha");
  const std::size_t c_epret = col("mean_return"), c_wall = col("wall_s");
  // Training-curve summary: mean return of the last 100 completed (stochastic) training episodes at
  // the first iteration where it exists vs at the end.
  double first_ret = NAN, last_ret = NAN, first_alpha = NAN, last_alpha = NAN;
  int first_it = -1;
  ParallelStats pstats;
  const std::string resumes_path = out_dir + "/resumes.txt";
  auto stage = [&] {
    const std::string changes = enter_stage(tr, current, ckpt, comm, writer);
    if (changes.empty()) return false;
    if (!writer) return true;
    std::ofstream rl(resumes_path, std::ios::app);
    rl << "iteration " << tr->iteration() << " | schedule stage at " << tr->env_steps() << " env steps | " << changes
       << "\n";
    if (!rl) throw std::runtime_error(resumes_path + ": write failed");
    std::fprintf(stderr, "[unirelo] stage at %lld env steps: %s\n", static_cast<long long>(tr->env_steps()),
                 changes.c_str());
    return true;
  };
  double last_wall = wall_offset;
  if (stage()) wall_offset = last_wall;
  while (tr->iteration() < cfg.run.iterations) {
    if (stage()) wall_offset = last_wall;  // a rebuilt trainer's clock starts at 0; the log's goes on
    auto row = tr->run_iteration();
    if (c_wall > 0) row[c_wall] += wall_offset;  // wall_s continues the resumed run's clock
    if (c_wall > 0) last_wall = row[c_wall];
    const int it = tr->iteration();
    if (comm) pstats.sample(*comm, tr->last_timing().total, row[c_sps]);
    fault_drill(rank, it);
    if (writer && (it % cfg.run.log_every == 0 || it == cfg.run.iterations)) {
      for (std::size_t i = 0; i < row.size(); ++i) {
        if (i) csv << ",";
        if (std::isfinite(row[i])) {
          char buf[40];
          std::snprintf(buf, sizeof buf, "%.9g", row[i]);
          csv << buf;
        }
      }
      csv << "\n";
      csv.flush();
    }
    if (std::isfinite(row[c_epret])) {
      if (first_it < 0) {
        first_it = it;
        first_ret = row[c_epret];
        first_alpha = row[c_alpha];
      }
      last_ret = row[c_epret];
      last_alpha = row[c_alpha];
    }
    if (writer && cfg.run.progress) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      progress(it - start, cfg.run.iterations - start, row[c_sps], row[c_ret], row[c_alpha], el,
               start_success_text(cols, row));
    }
    if (it % cfg.run.checkpoint_every == 0 || it == cfg.run.iterations) {
      tr->verify_ranks_agree();  // data parallel: every rank holds rank 0's learning state
      if (writer) tr->save_checkpoint(ckpt);
    }
  }
  if (writer && cfg.run.progress) std::fprintf(stderr, "\n");
  if (writer && tr->iteration() == start) tr->save_checkpoint(ckpt);
  if (writer && comm && (comm->size() > 1 || std::string(comm->name()) == "mpi"))
    std::ofstream(out_dir + "/parallel.json") << pstats.json(*comm, cfg).dump(2) << "\n";
  // Evaluation runs on rank 0's envs alone (no collectives); the other ranks are done.
  if (writer && cfg.run.eval_episodes > 0) {
    std::fprintf(stderr, "[unirelo] evaluating the trained policy...\n");
    summary["trained"] = eval_json(tr->evaluate(cfg.run.eval_episodes, eval_seed));
    summary["trained_stochastic"] = eval_json(tr->evaluate(cfg.run.eval_episodes, eval_seed, true));
    std::string init_path = out_dir + "/initial_policy.bin";
    if (!std::filesystem::exists(init_path) && !resume_checkpoint.empty())  // resume --out NEWDIR
      init_path = (std::filesystem::path(resume_checkpoint).parent_path() / "initial_policy.bin").string();
    if (std::filesystem::exists(init_path)) {
      std::fprintf(stderr, "[unirelo] evaluating the untrained policy (same initial states, final discriminators)...\n");
      const std::string trained = tr->policy_snapshot();
      tr->restore_policy(section(read_checkpoint_file(init_path), "policy", init_path));
      summary["untrained"] = eval_json(tr->evaluate(cfg.run.eval_episodes, eval_seed));
      summary["untrained_stochastic"] = eval_json(tr->evaluate(cfg.run.eval_episodes, eval_seed, true));
      tr->restore_policy(trained);
    }
    summary["evaluation"] =
        "trained/untrained: deterministic (mean action); *_stochastic: actions sampled from the Gaussian policy "
        "(the objective PPO optimizes) with the same noise stream; same initial states and seeds for both "
        "policies, reward computed with the final discriminators";
    summary["iterations"] = tr->iteration();
    summary["env_steps"] = tr->env_steps();
    summary["variant"] = variant_name(cfg.variant);
    if (first_it >= 0)
      summary["training_curve"] = {{"first_iteration_with_episodes", first_it},
                                   {"first_mean_episode_return", first_ret},
                                   {"last_mean_episode_return", last_ret},
                                   {"first_mean_alpha", first_alpha},
                                   {"last_mean_alpha", last_alpha},
                                   {"note", "stochastic training episodes (last 100), rewards under the discriminators "
                                            "of their time"}};
    if (summary.contains("untrained_stochastic")) {
      summary["stochastic_return_improvement"] = summary["trained_stochastic"]["mean_return"].get<double>() -
                                                 summary["untrained_stochastic"]["mean_return"].get<double>();
      summary["stochastic_return_without_style_improvement"] =
          summary["trained_stochastic"]["mean_return_without_style"].get<double>() -
          summary["untrained_stochastic"]["mean_return_without_style"].get<double>();
    }
    if (summary.contains("untrained")) {
      summary["return_improvement"] =
          summary["trained"]["mean_return"].get<double>() - summary["untrained"]["mean_return"].get<double>();
      summary["return_without_style_improvement"] =
          summary["trained"]["mean_return_without_style"].get<double>() -
          summary["untrained"]["mean_return_without_style"].get<double>();
      summary["alpha_improvement"] =
          summary["trained"]["mean_alpha"].get<double>() - summary["untrained"]["mean_alpha"].get<double>();
      if (summary["trained"]["standing_upright_s"].is_number() && summary["untrained"]["standing_upright_s"].is_number())
        summary["standing_upright_improvement_s"] = summary["trained"]["standing_upright_s"].get<double>() -
                                                    summary["untrained"]["standing_upright_s"].get<double>();
    }
    std::ofstream(summary_path) << summary.dump(2) << "\n";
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
      return 0;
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
                summary["trained"]["mean_return_without_style"].get<double>(),
                summary["trained"]["mean_alpha"].get<double>());
  }
  return 0;
}

}  // namespace trainer
