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

/// The command line: every subcommand, its options and where their values land.
struct Cli {
  CLI::App app{"unirelo: UniReLo reference trainer (PPO + gated multi-scale AMP, TCG, TPP)"};
  std::string config_path, out_dir = "runs/latest", checkpoint, run_dir, export_out;
  std::vector<std::string> sets;
  CLI::App *train = nullptr, *resume = nullptr, *exp = nullptr, *plot = nullptr;
#ifdef UNIRELO_TRAINER_HAS_G1
  trainer::ProbeOptions probe_opts;
  CLI::App* probe = nullptr;
#endif
#ifdef UNIRELO_TRAINER_HAS_EVAL
  unirelo::eval::EvalOptions eval_opts;
  unirelo::eval::RolloutOptions rollout_opts;
  CLI::App *eval = nullptr, *rollout = nullptr;
#endif
#ifdef UNIRELO_TRAINER_HAS_VIEWER
  unirelo::viewer::ServeOptions view_opts;
  CLI::App* view = nullptr;
#endif
};

void add_training_commands(Cli& c) {
  c.train = c.app.add_subcommand("train", "train a policy from a YAML config");
  c.train->add_option("--config", c.config_path, "YAML config (examples/configs/*.yaml)")->required();
  c.train->add_option("--set", c.sets, "override a key: --set ppo.lr=1e-4 (repeatable)");
  c.train->add_option("--out", c.out_dir, "output directory (log, checkpoint, config)");

  c.resume = c.app.add_subcommand("resume", "continue training from a checkpoint");
  c.resume->add_option("--checkpoint", c.checkpoint, "checkpoint.bin written by train")->required();
  c.resume->add_option("--set", c.sets, "override a key (e.g. run.iterations=2000)");
  c.resume->add_option("--out", c.out_dir, "output directory (default: the checkpoint's directory)");

  c.exp = c.app.add_subcommand("export", "export the actor as TorchScript + JSON sidecar");
  c.exp->add_option("--checkpoint", c.checkpoint, "checkpoint.bin")->required();
  c.exp->add_option("--out", c.export_out, "output directory")->required();

  c.plot = c.app.add_subcommand("plot", "plot a run's training curves (PNG) with scripts/plot_training.py");
  c.plot->add_option("--run", c.run_dir, "run directory holding train_log.csv")->required();

#ifdef UNIRELO_TRAINER_HAS_G1
  c.probe = c.app.add_subcommand("probe", "PD-track the get-up clips with an assist force (get-up stage 0)");
  c.probe->add_option("--config", c.config_path, "YAML config (env, assist window, clips)")->required();
  c.probe->add_option("--set", c.sets, "override a key (repeatable)");
  c.probe->add_option("--force", c.probe_opts.forces, "peak assist forces [N]")->delimiter(',');
  c.probe->add_option("--slow", c.probe_opts.slowdowns, "clip time stretch factors")->delimiter(',');
  c.probe->add_option("--hold", c.probe_opts.hold_seconds, "seconds to hold the last frame");
#endif
}

void add_evaluation_commands(Cli& c) {
#ifdef UNIRELO_TRAINER_HAS_EVAL
  c.eval = c.app.add_subcommand("eval", "evaluate a policy (examples/eval)");
  unirelo::eval::add_eval_cli_options(*c.eval, c.eval_opts);
  c.rollout = c.app.add_subcommand("rollout", "record one trial as a rollout file (for `unirelo view`)");
  unirelo::eval::add_rollout_cli_options(*c.rollout, c.rollout_opts);
#endif
#ifdef UNIRELO_TRAINER_HAS_VIEWER
  c.view = c.app.add_subcommand("view", "serve the browser viewer of a recorded evaluation or run directory");
  c.view_opts.site_dir = unirelo::viewer::default_site_dir();
  c.view->add_option("dir", c.view_opts.data_dir, "directory: `unirelo eval --record` output, a run, or .rollout files")
      ->required();
  c.view->add_option("--port", c.view_opts.port, "TCP port (0 = any free port)")->capture_default_str();
  c.view->add_option("--host", c.view_opts.host, "listen address")->capture_default_str();
  c.view->add_option("--site", c.view_opts.site_dir, "built viewer folder")->capture_default_str();
  c.view->add_flag("--log", c.view_opts.log_requests, "log every request on stderr");
#endif
  (void)c;
}

/// The chosen subcommand's exit status (may throw).
int dispatch(Cli& c, trainer::Comm* world) {
  if (*c.train) {
    auto cfg = trainer::load_config(c.config_path);
    for (const auto& s : c.sets) trainer::apply_override(cfg, s);
    return trainer::run_training(cfg, c.out_dir, "", world);
  }
  if (*c.resume) {
    auto cfg = trainer::checkpoint_config(c.checkpoint);
    for (const auto& s : c.sets) trainer::apply_override(cfg, s);
    if (c.resume->count("--out") == 0) {
      const auto slash = c.checkpoint.find_last_of('/');
      c.out_dir = slash == std::string::npos ? "." : c.checkpoint.substr(0, slash);
    }
    return trainer::run_training(cfg, c.out_dir, c.checkpoint, world);
  }
  if (*c.exp) {
    trainer::export_policy(c.checkpoint, c.export_out);
    std::printf("wrote %s/policy.pt and %s/policy.json\n", c.export_out.c_str(), c.export_out.c_str());
    return 0;
  }
  if (*c.plot) {
    const std::string script = std::string(UNIRELO_SOURCE_DIR) + "/scripts/plot_training.py";
    const int rc = spawn_and_wait({"/usr/bin/python3", script, c.run_dir});
    if (rc != 0) std::fprintf(stderr, "unirelo plot: /usr/bin/python3 %s <run> failed (%d)\n", script.c_str(), rc);
    return rc == 0 ? 0 : 1;
  }
#ifdef UNIRELO_TRAINER_HAS_G1
  if (*c.probe) {
    auto cfg = trainer::load_config(c.config_path);
    for (const auto& s : c.sets) trainer::apply_override(cfg, s);
    return trainer::run_getup_probe(cfg, c.probe_opts);
  }
#endif
#ifdef UNIRELO_TRAINER_HAS_EVAL
  if (*c.eval) return unirelo::eval::run_eval(c.eval_opts);
  if (*c.rollout) return unirelo::eval::run_rollout(c.rollout_opts);
#endif
#ifdef UNIRELO_TRAINER_HAS_VIEWER
  if (*c.view) return unirelo::viewer::run_view(c.view_opts);
#endif
  return 0;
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
  Cli cli;
  cli.app.require_subcommand(1);
  add_training_commands(cli);
  add_evaluation_commands(cli);
  CLI11_PARSE(cli.app, argc, argv);
  try {
    trainer::refuse_repeated_overrides(cli.sets);
    return dispatch(cli, world);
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
}
