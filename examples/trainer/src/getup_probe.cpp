// getup_probe.cpp — stage 0 of the get-up plan: can PD tracking of the get-up clips rise in the
// simulator, with and without HoST's assist force? Runs through the TrainEnv step contract (clip
// starts, assist wrenches) exactly as training does.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "assist.hpp"
#include "g1sim/g1sim.hpp"
#include "motion/clip.hpp"
#include "trainer/g1_backend.hpp"
#include "unirelo/metrics.hpp"

namespace trainer {

std::vector<motion::MotionClip> load_start_clips(const std::string& manifest_path);  // g1_backend.cpp

int run_getup_probe(const TrainConfig& base, const ProbeOptions& o) {
  TrainConfig cfg = base;
  const std::string manifest = cfg.env.clips_path.empty() ? default_manifest_path() : cfg.env.clips_path;
  const auto clips = load_start_clips(manifest);
  if (clips.empty()) throw std::runtime_error(manifest + ": no get-up (recovery) clips to probe");
  struct Case {
    int clip;
    double force, slow;
  };
  std::vector<Case> cases;
  for (int k = 0; k < static_cast<int>(clips.size()); ++k)
    for (double f : o.forces)
      for (double s : o.slowdowns) cases.push_back({k, f, s});
  cfg.env.num_envs = static_cast<int>(cases.size());
  cfg.env.domain_randomization = false;
  cfg.start.clip_fraction = 1.0;  // loads the clips into the env
  cfg.policy.privileged_critic = false;
  auto parts = make_g1_parts(cfg);
  TrainEnv& env = *parts.env;
  const int N = env.num_envs(), A = env.action_dim();
  const double dt = env.control_dt();
  const auto q0 = g1sim::default_pose();
  std::vector<AssistSchedule> assist;
  std::vector<unirelo::TrialTracker<double>> tracker;
  for (const auto& c : cases) {
    AssistConfig ac = cfg.assist;
    ac.force = c.force;
    assist.emplace_back(ac);
    tracker.emplace_back(dt);
  }
  for (int e = 0; e < N; ++e) {
    ResetRequest r;
    r.clip = cases[static_cast<std::size_t>(e)].clip;
    r.phase = 0;
    r.template_index = -1;
    env.reset(e, r);
  }
  double longest = 0;
  for (const auto& c : cases) longest = std::max(longest, clips[static_cast<std::size_t>(c.clip)].duration() * c.slow);
  const int steps = static_cast<int>(std::ceil((longest + o.hold_seconds) / dt));
  std::vector<float> act(static_cast<std::size_t>(N) * A);
  std::vector<Wrench> w(static_cast<std::size_t>(N));
  std::vector<double> hmax(static_cast<std::size_t>(N), 0.0);
  std::vector<int> stood_at(static_cast<std::size_t>(N), -1);
  for (int t = 0; t < steps; ++t) {
    for (int e = 0; e < N; ++e) {
      const auto& c = cases[static_cast<std::size_t>(e)];
      const auto& clip = clips[static_cast<std::size_t>(c.clip)];
      const double x = std::min((t + 1) * dt / c.slow * clip.fps, static_cast<double>(clip.num_frames() - 1));
      const int f0 = static_cast<int>(std::floor(x));
      const int f1 = std::min(f0 + 1, clip.num_frames() - 1);
      const double u = x - f0;
      for (int j = 0; j < A; ++j) {
        const double q = (1 - u) * clip.q(j, f0) + u * clip.q(j, f1);
        act[static_cast<std::size_t>(e) * A + j] = static_cast<float>((q - q0[static_cast<std::size_t>(j)]) / cfg.env.action_scale);
      }
      w[static_cast<std::size_t>(e)] = assist[static_cast<std::size_t>(e)].wrench(env.result().sig(e).h);
    }
    const auto& res = env.step(act.data(), w.data());
    for (int e = 0; e < N; ++e) {
      const auto ue = static_cast<std::size_t>(e);
      unirelo::TrialSample<double> ts;
      ts.h = res.sig(e).h;
      ts.o = res.sig(e).o;
      tracker[ue].step(ts);
      hmax[ue] = std::max(hmax[ue], ts.h);
      if (stood_at[ue] < 0 && tracker[ue].stood()) stood_at[ue] = t;
    }
  }
  std::printf("%-14s %8s %6s %8s %8s %8s %6s %8s\n", "clip", "force_N", "slow", "h_max", "h_end", "o_end", "stood",
              "t_up_s");
  for (int e = 0; e < N; ++e) {
    const auto& c = cases[static_cast<std::size_t>(e)];
    const auto& s = env.result().sig(e);
    std::printf("%-14s %8.0f %6.2f %8.3f %8.3f %8.3f %6s %8.2f\n", clips[static_cast<std::size_t>(c.clip)].name.c_str(),
                c.force, c.slow, hmax[static_cast<std::size_t>(e)], s.h, s.o, tracker[static_cast<std::size_t>(e)].stood() ? "yes" : "no",
                stood_at[static_cast<std::size_t>(e)] >= 0 ? (stood_at[static_cast<std::size_t>(e)] + 1) * dt : std::nan(""));
  }
  return 0;
}

}  // namespace trainer
