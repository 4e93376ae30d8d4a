// main.cpp — `unirelo` command line: train / resume / export / plot [/ eval / rollout] [/ view].
#include <CLI/CLI.hpp>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "trainer/app.hpp"
#include "trainer/cli_checks.hpp"
#include "trainer/comm.hpp"
#include "trainer/config.hpp"
#include "trainer/trainer.hpp"

#ifdef UNIRELO_TRAINER_HAS_EVAL
#include "eval/eval.hpp"
#endif
#ifdef UNIRELO_TRAINER_HAS_G1
#include "trainer/g1_backend.hpp"
#endif
#ifdef UNIRELO_TRAINER_HAS_VIEWER
#include "viewer/server.hpp"
#endif

extern char** environ;

namespace {

/// Runs `argv[0]` with the argument vector as given — no shell, so no quoting of user paths.
/// Returns the exit status (127 if it could not be started).
int spawn_and_wait(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return 127;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun/srun: one rank of a data-parallel job; otherwise a plain single process.
  std::unique_ptr<trainer::Comm> comm;
  try {
    comm = trainer::make_comm(&argc, &argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unirelo: error: %s\n", e.what());
    return 1;
  }
  trainer::Comm* const world = comm.get();
  if (world == nullptr) return 1;
  CLI::App app{"unirelo: UniReLo reference trainer (PPO + gated multi-scale AMP, TCG, TPP)"};
  app.require_subcommand(1);

  std::string config_path, out_dir = "runs/latest", checkpoint, run_dir;
  std::vector<std::string> sets;

  auto* train = app.add_subcommand("train", "train a policy from a YAML config");
  train->add_option("--config", config_path, "YAML config (examples/configs/*.yaml)")->required();
  train->add_option("--set", sets, "override a key: --set ppo.lr=1e-4 (repeatable)");
  train->add_option("--out", out_dir, "output directory (log, checkpoint, config)");

  auto* resume = app.add_subcommand("resume", "continue training from a checkpoint");
  resume->add_option("--checkpoint", checkpoint, "checkpoint.bin written by train")->required();
  resume->add_option("--set", sets, "override a key (e.g. run.iterations=2000)");
  resume->add_option("--out", out_dir, "output directory (default: the checkpoint's directory)");

  std::string export_out;
  auto* exp = app.add_subcommand("export", "export the actor as TorchScript + JSON sidecar");
  exp->add_option("--checkpoint", checkpoint, "checkpoint.bin")->required();
  exp->add_option("--out", export_out, "output directory")->required();

  auto* plot = app.add_subcommand("plot", "plot a run's training curves (PNG) with scripts/plot_training.py");
  plot->add_option("--run", run_dir, "run directory holding train_log.csv")->required();

#ifdef UNIRELO_TRAINER_HAS_G1
  trainer::ProbeOptions probe_opts;
  auto* probe = app.add_subcommand("probe", "PD-track the get-up clips with an assist force (get-up stage 0)");
  probe->add_option("--config", config_path, "YAML config (env, assist window, clips)")->required();
  probe->add_option("--set", sets, "override a key (repeatable)");
  probe->add_option("--force", probe_opts.forces, "peak assist forces [N]")->delimiter(',');
  probe->add_option("--slow", probe_opts.slowdowns, "clip time stretch factors")->delimiter(',');
  probe->add_option("--hold", probe_opts.hold_seconds, "seconds to hold the last frame");
#endif

#ifdef UNIRELO_TRAINER_HAS_EVAL
  auto* eval = app.add_subcommand("eval", "evaluate a policy (examples/eval)");
  unirelo::eval::EvalOptions eval_opts;
  unirelo::eval::add_eval_cli_options(*eval, eval_opts);
  auto* rollout = app.add_subcommand("rollout", "record one trial as a rollout file (for `unirelo view`)");
  unirelo::eval::RolloutOptions rollout_opts;
  unirelo::eval::add_rollout_cli_options(*rollout, rollout_opts);
#endif

#ifdef UNIRELO_TRAINER_HAS_VIEWER
  auto* view = app.add_subcommand("view", "serve the browser viewer of a recorded evaluation or run directory");
  unirelo::viewer::ServeOptions view_opts;
  view_opts.site_dir = unirelo::viewer::default_site_dir();
  view->add_option("dir", view_opts.data_dir, "directory: `unirelo eval --record` output, a run, or .rollout files")
      ->required();
  view->add_option("--port", view_opts.port, "TCP port (0 = any free port)")->capture_default_str();
  view->add_option("--host", view_opts.host, "listen address")->capture_default_str();
  view->add_option("--site", view_opts.site_dir, "built viewer folder")->capture_default_str();
  view->add_flag("--log", view_opts.log_requests, "log every request on stderr");
#endif

  CLI11_PARSE(app, argc, argv);
  try {
    trainer::refuse_repeated_overrides(sets);
    if (*train) {
      auto cfg = trainer::load_config(config_path);
      for (const auto& s : sets) trainer::apply_override(cfg, s);
      return trainer::run_training(cfg, out_dir, "", world);
    }
    if (*resume) {
      auto cfg = trainer::checkpoint_config(checkpoint);
      for (const auto& s : sets) trainer::apply_override(cfg, s);
      if (resume->count("--out") == 0) {
        const auto slash = checkpoint.find_last_of('/');
        out_dir = slash == std::string::npos ? "." : checkpoint.substr(0, slash);
      }
      return trainer::run_training(cfg, out_dir, checkpoint, world);
    }
    if (*exp) {
      trainer::export_policy(checkpoint, export_out);
      std::printf("wrote %s/policy.pt and %s/policy.json\n", export_out.c_str(), export_out.c_str());
      return 0;
    }
    if (*plot) {
      const std::string script = std::string(UNIRELO_SOURCE_DIR) + "/scripts/plot_training.py";
      const int rc = spawn_and_wait({"/usr/bin/python3", script, run_dir});
      if (rc != 0) std::fprintf(stderr, "unirelo plot: /usr/bin/python3 %s <run> failed (%d)\n", script.c_str(), rc);
      return rc == 0 ? 0 : 1;
    }
#ifdef UNIRELO_TRAINER_HAS_G1
    if (*probe) {
      auto cfg = trainer::load_config(config_path);
      for (const auto& s : sets) trainer::apply_override(cfg, s);
      return trainer::run_getup_probe(cfg, probe_opts);
    }
#endif
#ifdef UNIRELO_TRAINER_HAS_EVAL
    if (*eval) return unirelo::eval::run_eval(eval_opts);
    if (*rollout) return unirelo::eval::run_rollout(rollout_opts);
#endif
#ifdef UNIRELO_TRAINER_HAS_VIEWER
    if (*view) return unirelo::viewer::run_view(view_opts);
#endif
  } catch (const trainer::CollectiveError& e) {  // every rank raised it: one message, a plain exit
    if (world->rank() == 0) std::fprintf(stderr, "unirelo: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    if (world->size() > 1) {  // the other ranks may wait in a collective: end the whole job now
      std::fprintf(stderr, "\nunirelo: error on rank %d of %d: %s\nunirelo: stopping every rank\n", world->rank(),
                   world->size(), e.what());
      std::fflush(stderr);
      world->abort(1);
    }
    std::fprintf(stderr, "unirelo: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
