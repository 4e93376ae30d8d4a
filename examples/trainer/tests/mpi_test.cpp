// mpi_test.cpp — `mpirun -np K unirelo train` end to end (label mpi): one rank under mpirun is the
// plain process bit for bit; a fixed K is deterministic; 2 ranks × 4 envs follow the learning curve
// of 1 process × 8 envs; checkpoints move between rank counts; a rank that throws or is killed
// stops the job with a non-zero exit in bounded time and leaves the last checkpoint loadable, and a
// stopped rank is named by the hang watchdog; a resume at the same rank count continues every
// rank's episodes; the merges outside the gradients are 3 collectives per iteration; bad
// input (more ranks than envs, uneven split, different configs, missing hostfile) is a clear error;
// a short G1 run on two ranks. The fake env does the exact checks.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "trainer/app.hpp"
#include "trainer/checkpoint.hpp"
#include "trainer/config.hpp"
#include "trainer/trainer.hpp"
#include "test_support.hpp"

extern char** environ;

namespace {

using namespace trainer;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string test_dir(const std::string& name) { return test::fresh_dir("unirelo_mpi_test_" + name); }

struct Result {
  int code = -1;  ///< exit status; 128 + signal if killed; -1 on timeout
  std::string output;
  double seconds = 0;
};

/// Runs argv (no shell) with `env` added, output to a file; `during(pid)` is polled while it runs.
Result run(const std::vector<std::string>& args, double timeout_s, const std::vector<std::string>& env = {},
           const std::function<bool(pid_t)>& during = {}) {
  static int counter = 0;
  const std::string log = (fs::temp_directory_path() / ("unirelo_mpi_test_out_" + std::to_string(::getpid()) + "_" +
                                                        std::to_string(counter++)))
                              .string();
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) envs.emplace_back(*e);
  for (const auto& e : env) envs.push_back(e);
  std::vector<char*> envp;
  for (auto& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  Result r;
  const auto t0 = Clock::now();
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), envp.data()) != 0) {
    posix_spawn_file_actions_destroy(&fa);
    r.output = "cannot start " + args[0];
    return r;
  }
  posix_spawn_file_actions_destroy(&fa);
  bool hook = static_cast<bool>(during);
  int status = 0;
  while (true) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) {
      r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout_s) {
      kill(pid, SIGTERM);
      std::this_thread::sleep_for(std::chrono::seconds(2));
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.code = -1;
      break;
    }
    if (hook && during(pid)) hook = false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  r.output = ss.str();
  fs::remove(log);
  return r;
}

std::vector<std::string> mpirun(int np) {
  return {UNIRELO_MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-np", std::to_string(np), "-x", "UNIRELO_FAULT"};
}

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// The tiny fake-env config of the trainer tests, as a YAML file.
std::string tiny_config(const std::string& dir, int num_envs = 8, int iterations = 4) {
  TrainConfig c = test::tiny_config();
  c.env.num_envs = num_envs;
  c.run.iterations = iterations;
  c.run.checkpoint_every = 2;
  c.run.eval_episodes = 0;
  const std::string path = dir + "/config.in.yaml";
  std::ofstream(path) << to_yaml(c);
  return path;
}

std::vector<std::string> train(const std::string& config, const std::string& out, const std::vector<std::string>& sets = {}) {
  std::vector<std::string> a = {UNIRELO_CLI, "train", "--config", config, "--out", out};
  for (const auto& s : sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

/// The CSV log as rows of cells, with the timing columns (wall_s, steps_per_s, t_*) blanked.
std::vector<std::vector<std::string>> log_rows(const std::string& dir) {
  std::ifstream f(dir + "/train_log.csv");
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (header.empty()) {
      header = cells;
      continue;
    }
    for (std::size_t i = 0; i < cells.size() && i < header.size(); ++i)
      if (header[i] == "wall_s" || header[i] == "steps_per_s" || header[i].rfind("t_", 0) == 0) cells[i] = "";
    rows.push_back(cells);
  }
  return rows;
}

double column_mean(const std::string& dir, const std::string& name, int from, int to) {
  std::ifstream f(dir + "/train_log.csv");
  std::string line;
  std::getline(f, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) header.push_back(c);
  }
  const auto col = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  double s = 0;
  int n = 0, row = 0;
  while (std::getline(f, line)) {
    ++row;
    std::stringstream ss(line);
    std::string c;
    for (std::size_t i = 0; std::getline(ss, c, ','); ++i)
      if (i == col && row >= from && row <= to && !c.empty()) {
        s += std::stod(c);
        ++n;
      }
  }
  return n > 0 ? s / n : NAN;
}

/// The checkpoint's sections: byte-identical between two runs of the same job, every one of them.
Sections learning_sections(const std::string& path) { return read_checkpoint_file(path); }

void expect_same_sections(const Sections& a, const Sections& b) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << "section " << name << " differs";
  }
}

/// And both checkpoints, loaded into a fresh single-process trainer, take the same next step bit for
/// bit (networks, normalizer and the optimizers' moments all enter it).
void expect_same_continuation(const std::string& a, const std::string& b) {
  std::vector<float> after[2];
  const std::string paths[2] = {a, b};
  for (int k = 0; k < 2; ++k) {
    auto tr = make_trainer(checkpoint_config(paths[k]));
    tr->load_checkpoint(paths[k]);
    (void)tr->run_iteration();
    after[k] = tr->flat_parameters();
  }
  EXPECT_TRUE(after[0] == after[1]) << a << " and " << b << " continue differently";
}

TEST(MpiOneRank, BitIdenticalToThePlainProcessWhichIsAnMpiBuildWithoutMpirun) {
  const std::string dir = test_dir("one");
  const std::string cfg = tiny_config(dir);
  const auto plain = run(train(cfg, dir + "/plain"), 300);
  ASSERT_EQ(plain.code, 0) << plain.output;
  EXPECT_FALSE(fs::exists(dir + "/plain/parallel.json"));  // no MPI was initialized
  const auto one = run(cat(mpirun(1), train(cfg, dir + "/one")), 300);
  ASSERT_EQ(one.code, 0) << one.output;
  EXPECT_TRUE(fs::exists(dir + "/one/parallel.json"));
  EXPECT_EQ(log_rows(dir + "/plain"), log_rows(dir + "/one"));
  EXPECT_EQ(log_rows(dir + "/one").size(), 4u);
  expect_same_sections(learning_sections(dir + "/plain/checkpoint.bin"), learning_sections(dir + "/one/checkpoint.bin"));
  expect_same_continuation(dir + "/plain/checkpoint.bin", dir + "/one/checkpoint.bin");
}

TEST(MpiTwoRanks, FixedRankCountIsDeterministic) {
  const std::string dir = test_dir("det");
  const std::string cfg = tiny_config(dir);
  const auto a = run(cat(mpirun(2), train(cfg, dir + "/a")), 300);
  ASSERT_EQ(a.code, 0) << a.output;
  const auto b = run(cat(mpirun(2), train(cfg, dir + "/b")), 300);
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_EQ(log_rows(dir + "/a"), log_rows(dir + "/b"));
  expect_same_sections(learning_sections(dir + "/a/checkpoint.bin"), learning_sections(dir + "/b/checkpoint.bin"));
  expect_same_continuation(dir + "/a/checkpoint.bin", dir + "/b/checkpoint.bin");
  // and it is a different run from one process with the same 8 envs (rank 1 has its own streams)
  const auto s = run(train(cfg, dir + "/serial"), 300);
  ASSERT_EQ(s.code, 0) << s.output;
  EXPECT_NE(log_rows(dir + "/a"), log_rows(dir + "/serial"));
  // env steps count the whole job: 8 envs × 8 steps per iteration
  EXPECT_EQ(log_rows(dir + "/a").back()[1], "256");
}

TEST(MpiTwoRanks, FollowsTheLearningCurveOfOneProcessWithAllTheEnvs) {
  // 2 ranks × 16 envs vs 1 process × 32 envs on the fake task, seeds 1-4, 16 iterations: the
  // seed-averaged per-step reward over iterations 1-8 and 9-16 agrees within 0.12, and both curves
  // rise from the first window to the second. Measured: 1 × 32 envs 0.4211 and 0.5164; 2 × 16 envs
  // 0.3911 and 0.4263 since the merges happen once per iteration (the normalizer, sampler and
  // curricula lag by one 8-step rollout, docs/scaling.md), 0.4085 and 0.5493 with per-step merges;
  // the four seeds' window means spread over 0.25-0.75. Runs are deterministic for a fixed seed and
  // rank count, so this is a fixed check, not a flaky one.
  const std::string dir = test_dir("curve");
  const std::string cfg = tiny_config(dir, 32, 16);
  double one[2] = {0, 0}, two[2] = {0, 0};
  const int windows[2][2] = {{1, 8}, {9, 16}};
  const int seeds = 4;
  for (int seed = 1; seed <= seeds; ++seed) {
    const std::vector<std::string> sets = {"run.seed=" + std::to_string(seed), "run.checkpoint_every=100"};
    const std::string d1 = dir + "/one" + std::to_string(seed), d2 = dir + "/two" + std::to_string(seed);
    const auto a = run(train(cfg, d1, sets), 600);
    ASSERT_EQ(a.code, 0) << a.output;
    const auto b = run(cat(mpirun(2), train(cfg, d2, sets)), 600);
    ASSERT_EQ(b.code, 0) << b.output;
    for (int w = 0; w < 2; ++w) {
      one[w] += column_mean(d1, "mean_step_reward", windows[w][0], windows[w][1]) / seeds;
      two[w] += column_mean(d2, "mean_step_reward", windows[w][0], windows[w][1]) / seeds;
    }
  }
  for (int w = 0; w < 2; ++w) {
    std::printf("iterations %d-%d: 1 x 32 envs %.4f | 2 x 16 envs %.4f\n", windows[w][0], windows[w][1], one[w], two[w]);
    EXPECT_NEAR(one[w], two[w], 0.12) << "window " << w;
  }
  EXPECT_GT(one[1], one[0]);
  EXPECT_GT(two[1], two[0]);
}

TEST(MpiTwoRanks, CheckpointResumesUnderAnotherRankCount) {
  const std::string dir = test_dir("resume");
  const std::string cfg = tiny_config(dir);
  const auto a = run(cat(mpirun(2), train(cfg, dir + "/run")), 300);
  ASSERT_EQ(a.code, 0) << a.output;
  const auto before = read_checkpoint_file(dir + "/run/checkpoint.bin");
  EXPECT_TRUE(before.count("parallel"));
  // 2 ranks → 1 process, two more iterations
  const auto b = run({UNIRELO_CLI, "resume", "--checkpoint", dir + "/run/checkpoint.bin", "--set", "run.iterations=6"}, 300);
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(b.output.find("4 envs per process, this run has 8"), std::string::npos) << b.output;
  auto rows = log_rows(dir + "/run");
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[5][0], "6");
  EXPECT_EQ(rows[5][1], "384");
  const auto after = read_checkpoint_file(dir + "/run/checkpoint.bin");
  EXPECT_FALSE(after.count("parallel"));
  EXPECT_NE(before.at("actor_critic"), after.at("actor_critic"));
  // 1 process → 2 ranks again
  const auto c = run(cat(mpirun(2), {UNIRELO_CLI, "resume", "--checkpoint", dir + "/run/checkpoint.bin", "--set",
                                     "run.iterations=8"}),
                     300);
  ASSERT_EQ(c.code, 0) << c.output;
  rows = log_rows(dir + "/run");
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[7][1], "512");
}

TEST(MpiTwoRanks, ResumeAtTheSameRankCountContinuesEveryRanksEpisodes) {
  // 2 ranks for 4 iterations, and 2 ranks for 2 iterations resumed to 4 at 2 ranks: every rank's
  // episodes, env state, AMP windows and streams come back ("rank1" section), so the two runs
  // write the same log and the same checkpoint, byte for byte.
  const std::string dir = test_dir("same_k");
  const std::string cfg = tiny_config(dir);
  const auto a = run(cat(mpirun(2), train(cfg, dir + "/whole")), 300);
  ASSERT_EQ(a.code, 0) << a.output;
  const auto b = run(cat(mpirun(2), train(cfg, dir + "/split", {"run.iterations=2"})), 300);
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_TRUE(read_checkpoint_file(dir + "/split/checkpoint.bin").count("rank1"));
  const auto c = run(cat(mpirun(2), {UNIRELO_CLI, "resume", "--checkpoint", dir + "/split/checkpoint.bin", "--set",
                                     "run.iterations=4"}),
                     300);
  ASSERT_EQ(c.code, 0) << c.output;
  EXPECT_EQ(c.output.find("every env starts a new episode"), std::string::npos) << c.output;
  EXPECT_EQ(log_rows(dir + "/whole"), log_rows(dir + "/split"));
  expect_same_sections(learning_sections(dir + "/whole/checkpoint.bin"), learning_sections(dir + "/split/checkpoint.bin"));
}

TEST(MpiTwoRanks, AGateHoldsAndOpensOnEveryRankAlike) {
  // A gate from the first iteration until the log's iteration column reaches 3: both ranks hold the
  // clock, open the gate on the same iteration and enter the stage together (a rank that decided
  // alone would leave the other in a collective, which the watchdog would end).
  const std::string dir = test_dir("gate");
  const auto r = run(cat(mpirun(2), train(tiny_config(dir), dir + "/run",
                                          {"run.iterations=5",
                                           "schedule=[{at: 0, set: {ppo.entropy_coef: 0.02}, until: {iteration: 3}, "
                                           "wait_max: 100000}]"})),
                     300);
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream f(dir + "/run/resumes.txt");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string log = ss.str();
  EXPECT_NE(log.find("iteration 3 | schedule entry 1 (at 0 env steps): gate opened after waiting "), std::string::npos) << log;
  EXPECT_NE(log.find("iteration 3 | schedule stage at "), std::string::npos) << log;
  EXPECT_NE(log.find("(schedule clock 0) | ppo.entropy_coef: "), std::string::npos) << log;
}

/// parallel.json's value of `key` (a number), NaN when absent.
double parallel_figure(const std::string& dir, const std::string& key) {
  std::ifstream pj(dir + "/parallel.json");
  std::stringstream ss;
  ss << pj.rdbuf();
  const std::string text = ss.str(), tag = "\"" + key + "\": ";
  const auto at = text.find(tag);
  return at == std::string::npos ? NAN : std::stod(text.substr(at + tag.size()));
}

TEST(MpiTwoRanks, MergesOncePerIterationInThreeCollectivesBesidesTheGradients) {
  // Per iteration, outside the gradient all-reduces (PPO's KL rides in PPO's): one sum of the
  // normalizer moments, one gather of the episode outcomes, one sum of the log row; a checkpoint
  // adds the agreement check (one gather). 16 steps per env: a per-step merge would make 32+.
  const std::string dir = test_dir("count");
  const auto r = run(cat(mpirun(2), train(tiny_config(dir, 8, 6), dir + "/run",
                                          {"run.steps_per_env=16", "run.checkpoint_every=3"})),
                     300);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(parallel_figure(dir + "/run", "median_collectives_per_iteration_outside_gradients"), 3.0);
  EXPECT_EQ(parallel_figure(dir + "/run", "max_collectives_per_iteration_outside_gradients"), 4.0);
  EXPECT_LE(parallel_figure(dir + "/run", "max_collectives_per_iteration_outside_gradients"), 10.0);
}

/// The last checkpoint of a stopped job is intact: it resumes in one process for one iteration.
void expect_checkpoint_resumes(const std::string& dir) {
  ASSERT_TRUE(fs::exists(dir + "/checkpoint.bin"));
  const auto s = read_checkpoint_file(dir + "/checkpoint.bin");  // throws on damage
  int it = 0;  // the state section starts with a layout tag, then the iteration
  std::memcpy(&it, s.at("state").data() + sizeof(int), sizeof(int));
  const auto r = run({UNIRELO_CLI, "resume", "--checkpoint", dir + "/checkpoint.bin", "--out", dir + "/resumed", "--set",
                      "run.iterations=" + std::to_string(it + 1)},
                     300);
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(MpiFaults, ARankThatThrowsStopsEveryRank) {
  const std::string dir = test_dir("throw");
  const std::string cfg = tiny_config(dir, 8, 100000);
  const auto r = run(cat(mpirun(2), train(cfg, dir + "/run", {"run.checkpoint_every=1"})), 120, {"UNIRELO_FAULT=1:3"});
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_GT(r.code, 0) << "timed out: " << r.output;
  EXPECT_LT(r.seconds, 60);
  EXPECT_NE(r.output.find("error on rank 1 of 2: fault drill"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stopping every rank"), std::string::npos) << r.output;
  expect_checkpoint_resumes(dir + "/run");
}

/// Pid of the process whose parent is `parent` and whose environment holds OMPI_COMM_WORLD_RANK=rank.
pid_t child_rank(pid_t parent, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream st(e.path() / "stat");
    std::string stat;
    std::getline(st, stat);
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    int ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    std::ifstream envf(e.path() / "environ");
    std::string var;
    while (std::getline(envf, var, '\0'))
      if (var == want) return static_cast<pid_t>(std::stoi(name));
  }
  return 0;
}

TEST(MpiFaults, AKilledRankStopsTheJobAndTheCheckpointSurvives) {
  const std::string dir = test_dir("kill");
  const std::string cfg = tiny_config(dir, 8, 100000);
  pid_t victim = 0;
  const auto r = run(cat(mpirun(2), train(cfg, dir + "/run", {"run.checkpoint_every=1"})), 120, {},
                     [&](pid_t mpirun_pid) {
                       if (!fs::exists(dir + "/run/checkpoint.bin")) return false;
                       std::this_thread::sleep_for(std::chrono::milliseconds(300));  // mid-run, writes under way
                       victim = child_rank(mpirun_pid, 1);
                       if (victim > 0) kill(victim, SIGKILL);
                       return victim > 0;
                     });
  ASSERT_GT(victim, 0) << "rank 1 not found: " << r.output;
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_GT(r.code, 0) << "timed out: " << r.output;
  EXPECT_LT(r.seconds, 90);
  expect_checkpoint_resumes(dir + "/run");
}

TEST(MpiFaults, AStoppedRankIsNamedByTheWatchdogAndTheJobEnds) {
  // SIGSTOP rank 1 mid-run: no heartbeat comes from it, and with the default 60 s timeout rank 0's
  // watchdog names it and ends the job, well within 120 s of the stop.
  const std::string dir = test_dir("stop");
  const std::string cfg = tiny_config(dir, 8, 100000);
  pid_t victim = 0;
  Clock::time_point stopped;
  const auto r = run(cat(mpirun(2), train(cfg, dir + "/run", {"run.checkpoint_every=1"})), 200, {},
                     [&](pid_t mpirun_pid) {
                       if (!fs::exists(dir + "/run/checkpoint.bin")) return false;
                       victim = child_rank(mpirun_pid, 1);
                       if (victim > 0) {
                         kill(victim, SIGSTOP);
                         stopped = Clock::now();
                       }
                       return victim > 0;
                     });
  const double after_stop = std::chrono::duration<double>(Clock::now() - stopped).count();
  if (victim > 0) {  // never leave a stopped process behind
    kill(victim, SIGKILL);
    kill(victim, SIGCONT);
  }
  ASSERT_GT(victim, 0) << "rank 1 not found: " << r.output;
  EXPECT_GT(r.code, 0) << "timed out: " << r.output;
  EXPECT_LT(after_stop, 120) << r.output;
  EXPECT_GT(after_stop, 55) << r.output;  // the default timeout is 60 s: not a false alarm
  EXPECT_NE(r.output.find("hang watchdog on rank 0 of 2: rank 1 sent no heartbeat for"), std::string::npos) << r.output;
  expect_checkpoint_resumes(dir + "/run");
}

TEST(MpiBadInput, MoreRanksThanEnvsAndUnevenSplitsAreClearErrors) {
  const std::string dir = test_dir("bad_np");
  auto r = run(cat(mpirun(2), train(tiny_config(dir, 1), dir + "/a", {"ppo.minibatches=1"})), 120);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("2 ranks but env.num_envs is 1: every rank needs at least one env"), std::string::npos) << r.output;
  r = run(cat(mpirun(2), train(tiny_config(dir, 3), dir + "/b")), 120);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("env.num_envs 3 does not split evenly over 2 ranks"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/b/checkpoint.bin"));
}

TEST(MpiBadInput, RanksWithDifferentConfigsNameTheKey) {
  const std::string dir = test_dir("bad_cfg");
  const std::string cfg = tiny_config(dir);
  std::vector<std::string> a = {UNIRELO_MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-np", "1"};
  a = cat(a, train(cfg, dir + "/run", {"ppo.lr=0.001"}));
  a = cat(a, {":", "-np", "1"});
  a = cat(a, train(cfg, dir + "/run", {"ppo.lr=0.002"}));
  const auto r = run(a, 120);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("rank 1: key 'ppo.lr': '0.002' here but '0.001' on rank 0"), std::string::npos) << r.output;
}

TEST(MpiBadInput, MissingHostfileIsMpirunsClearError) {
  const std::string dir = test_dir("bad_host");
  const auto r = run(cat({UNIRELO_MPIEXEC, "--allow-run-as-root", "--hostfile", dir + "/no_such_hostfile", "-np", "2"},
                         train(tiny_config(dir), dir + "/run")),
                     60);
  EXPECT_GT(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("no_such_hostfile"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/run/checkpoint.bin"));
}

#ifdef UNIRELO_MPI_TEST_G1
TEST(MpiG1, TwoRanksTrainTheG1) {
  const std::string dir = test_dir("g1");
  const auto r = run(cat(mpirun(2), train(std::string(UNIRELO_SOURCE_DIR) + "/examples/configs/main_job.yaml", dir + "/run",
                                          {"env.num_envs=4", "run.iterations=2", "run.steps_per_env=8", "run.threads=1",
                                           "env.sim_threads=1", "run.eval_episodes=0", "run.progress=false",
                                           "run.checkpoint_every=2", "ppo.minibatches=2", "amp.batch=64",
                                           "amp.replay_capacity=256"})),
                     600);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(log_rows(dir + "/run").size(), 2u);
  EXPECT_EQ(log_rows(dir + "/run").back()[1], "64");  // 4 envs × 8 steps × 2 iterations
  std::ifstream pj(dir + "/run/parallel.json");
  std::stringstream ss;
  ss << pj.rdbuf();
  EXPECT_NE(ss.str().find("\"ranks\": 2"), std::string::npos) << ss.str();
}
#endif

}  // namespace
