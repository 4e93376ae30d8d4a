// One control step's UniReLo reward from a hand-made state: a G1 standing on flat ground.
#include <cstdio>
#include <unirelo/unirelo.hpp>

int main() {
  using namespace unirelo;
  StepSignals<double> s;                       // defaults: flat terrain, n_W = z, upright base
  s.h = 0.74;                                  // pelvis 0.74 m above the ground
  s.p_WC = {0.02, 0.0, 0.70};                  // CoM above the feet
  const double x[4] = {-0.05, -0.05, 0.12, 0.12}, y[4] = {0.025, -0.025, 0.03, -0.03};
  for (int f = 0; f < 2; ++f)                  // 8 sole corners, left foot at y = +0.12
    for (int c = 0; c < 4; ++c) {
      const int i = 4 * f + c;
      s.p_WFc[i] = {x[c], (f == 0 ? 0.12 : -0.12) + y[c], 0.0};
      s.corner_active[i] = true;
    }
  s.num_corners = 8;
  s.num_sites = 2;                             // both feet carry half the weight
  s.f_WS[0] = s.f_WS[1] = {0.0, 0.0, 0.5 * 33.3 * 9.81};
  s.knee = {0.3, 0.3};
  s.command = {0.25, 0.0, 0.0};                // walk forward at 0.25 m/s

  PipelineParams<double> params;
  PotentialTracker<double> energy_history(1);
  RewardBreakdown<double> r;
  evaluate(s, energy_history, 0, params, r);           // stage 1: every term but style
  apply_style(Vec3<double>(0.9, 0.8, 0.7), params, r); // stage 2: discriminator outputs Φ_i
  std::printf("alpha %.3f  margin %.3f m  E %.3f  gates %.2f %.2f %.2f\n", r.alpha, r.margin,
              r.energy, r.gates[0], r.gates[1], r.gates[2]);
  std::printf("task %.3f  tcg %.3f  style %.3f  reg %.3f  total %.3f\n", r.task, r.tcg, r.style,
              r.reg_total, r.total);
  return r.alpha > 0.99 ? 0 : 1;               // a standing robot is viable
}
