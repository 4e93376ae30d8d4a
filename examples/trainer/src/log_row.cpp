// log_row.cpp — the columns of train_log.csv and their values, in one place (see log_row.hpp).
// The column set and order are the log's format: a resumed run appends to the same file.
#include <algorithm>
#include <cmath>

#include "runner.hpp"

namespace trainer {

void Trainer::Impl::fill_row(LogRow& row, const RowFigures& f) const {
  const double inv = 1.0 / f.samples;
  row.put("iteration", iter);
  row.put("env_steps", static_cast<double>(steps));
  row.put("wall_s", wall);
  row.put("steps_per_s", f.samples / f.seconds);
  row.put("mean_return", log.mean_return());
  row.put("mean_episode_length", log.mean_length());
  row.put("mean_step_reward", f.sums.reward * inv);
  row.put("mean_alpha", f.sums.alpha * inv);
  row.put("standing_upright_s", log.mean_upright());
  // The walking probe (tracking_cost.hpp): standing starts under a planar command, this iteration.
  const double wc = f.sums.walk_cmd;
  row.put("walk_cte", wc > 0 ? f.sums.walk_err / wc : std::nan(""));
  row.put("walk_speed_ratio", wc > 0 ? f.sums.walk_along / wc : std::nan(""));
  for (std::size_t k = 0; k < terms.size(); ++k) row.put("r_" + terms[k], f.sums.terms[k] * inv);
  const char* branches[] = {"frame", "seq", "gait"};
  const char* disc_figures[kDiscStats] = {"_ref", "_pol", "_loss", "_gp", "_pol_gated"};
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < kDiscStats; ++k)
      row.put(std::string("d_") + branches[b] + disc_figures[k], f.disc[static_cast<std::size_t>(b * kDiscStats + k)]);
  for (int b = 0; b < 3; ++b) row.put(std::string("gate_") + branches[b], f.sums.gates[static_cast<std::size_t>(b)] * inv);
  const char* ppo_figures[] = {"loss_policy", "loss_value", "entropy", "kl", "lr", "action_std"};
  for (std::size_t k = 0; k < 6; ++k) row.put(ppo_figures[k], f.ppo[k]);
  row.put("tpp_success_rate", f.sums.finished > 0 ? f.sums.finished_success / f.sums.finished : std::nan(""));
  row.put("tpp_episodes", f.sums.finished);
  const auto& sm = starts->sampler();
  double pmax = 0, plast = 0;
  for (int j = 0; j < sm.num_templates(); ++j) {
    plast += sm.plasticity(j);
    for (int x = 0; x < sm.num_terrains(); ++x) pmax = std::max(pmax, sm.probability(j, x));
  }
  row.put("tpp_max_prob", pmax);
  row.put("tpp_mean_plasticity", plast / sm.num_templates());
  row.put("blowups", static_cast<double>(f.blowups));
  row.put("nonfinite", static_cast<double>(f.nonfinite));
  row.put("t_sim", timing.sim);
  row.put("t_inference", timing.inference);
  row.put("t_ppo", f.t_ppo);
  row.put("t_disc", f.t_disc);
  for (const auto& l : starts->labels()) row.put("success_" + l, log.success(l));
  row.put("start_phase_min", starts->phase_min());
  row.put("assist_scale", assist.scale());
  if (cfg.env.standing_share == "samples") {
    row.put("standing_p", starts->standing_probability());
    row.put("standing_sample_share", starts->standing_sample_share());
  }
}

void Trainer::Impl::build_columns() {
  RowFigures empty;
  empty.sums.terms.assign(terms.size(), 0.0);
  LogRow row;
  fill_row(row, empty);
  columns = row.names();
}

std::vector<double> Trainer::Impl::log_row(const RowFigures& f) const {
  LogRow row;
  fill_row(row, f);
  UNIRELO_THROW_UNLESS(row.names() == columns, "log row columns differ from the header (the start labels changed?)");
  return row.take_values();
}

}  // namespace trainer
