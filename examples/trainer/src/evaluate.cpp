// evaluate.cpp — the trainer's built-in evaluation (summary.json): full episodes per env with the
// mean action (or sampled actions from a noise stream of `seed` only), through the same
// act_and_step as training, no aids, no learning. Success is the library's stable-upright condition
// (TrialTracker), reported overall, per start label and for fallen starts alone.
#include <torch/torch.h>

#include <cmath>

#include "runner.hpp"

namespace trainer {

EvalSummary Trainer::Impl::evaluate(int episodes_per_env, std::uint64_t seed, bool stochastic) {
  EvalSummary out;
  Rng erng(seed);
  Rng nrng(seed ^ 0x6E6F697365ull);  // action noise (stochastic mode), independent of the starts
  double ret_sum = 0, step_sum = 0, alpha_sum = 0, success = 0, style_sum = 0, upright_sum = 0;
  int style_index = -1;
  for (std::size_t k = 0; k < terms.size(); ++k)
    if (terms[k] == "style") style_index = static_cast<int>(k);
  std::int64_t nsteps = 0;
  int fallen_n = 0, fallen_ok = 0;
  ac->eval();
  const auto N = static_cast<std::size_t>(num_envs);
  std::vector<int> fall_step(N);
  for (int round = 0; round < episodes_per_env; ++round) {
    for (int e = 0; e < num_envs; ++e) {
      start_episode(e, starts->draw_evaluation(erng));
      fall_step[static_cast<std::size_t>(e)] = -1;
    }
    std::vector<double> ret(N, 0.0);
    for (int t = 0; t < max_episode_steps; ++t) {
      act_and_step(false, stochastic ? &nrng : nullptr, t);
      const auto& res = env->result();
      for (int e = 0; e < num_envs; ++e) {
        const auto ue = static_cast<std::size_t>(e);
        ret[ue] += rew_buf[ue];
        step_sum += rew_buf[ue];
        if (style_index >= 0) {
          const double st = reward->term(e, style_index);
          if (std::isfinite(st)) style_sum += rho * st;
        }
        alpha_sum += alpha_buf[ue];
        ++nsteps;
        unirelo::TrialSample<double> ts;
        ts.h = res.sig(e).h;
        ts.o = res.sig(e).o;
        tracker[ue].step(ts);
        if (fall_step[ue] < 0 && fallen(ts.h, ts.o)) fall_step[ue] = t;
      }
    }
    for (int e = 0; e < num_envs; ++e) {
      const auto ue = static_cast<std::size_t>(e);
      const bool ok = tracker[ue].stood();
      const auto& start = episodes[ue].start;
      ret_sum += ret[ue];
      success += ok ? 1 : 0;
      ++out.episodes;
      auto& cell = out.by_start[starts->label(start)];
      ++cell.first;
      cell.second += ok ? 1 : 0;
      if (start.kind == StartKind::kStanding) {
        upright_sum += (fall_step[ue] < 0 ? max_episode_steps : fall_step[ue]) * env->control_dt();
        ++out.standing_episodes;
      } else {
        ++fallen_n;
        fallen_ok += ok ? 1 : 0;
      }
    }
  }
  if (out.episodes > 0) {
    out.mean_return = ret_sum / out.episodes;
    out.mean_return_without_style = (ret_sum - style_sum) / out.episodes;
    out.success_rate = success / out.episodes;
  }
  out.fallen_success_rate = fallen_n > 0 ? static_cast<double>(fallen_ok) / fallen_n : std::nan("");
  out.standing_upright_s = out.standing_episodes > 0 ? upright_sum / out.standing_episodes : std::nan("");
  if (nsteps > 0) {
    out.mean_step_reward = step_sum / static_cast<double>(nsteps);
    out.mean_alpha = alpha_sum / static_cast<double>(nsteps);
  }
  for (int e = 0; e < num_envs; ++e) restart(e);  // training afterwards starts fresh episodes
  return out;
}

}  // namespace trainer
