// sim_step_count.cpp — a fixed, short run of the Bullet G1 for instruction counting under callgrind:
//   valgrind --tool=callgrind --instr-atstart=no sim_step_count lying|standing [flat|gravel|slope10|slope15] [analytic|bullet]
// (the last: gravel contacts from SimConfig::bullet.analytic_gravel, the default, or Bullet's own path).
// One env, one thread, no domain randomization: 25 warm-up control steps, then 100 measured ones
// (callgrind collects only those when run with --instr-atstart=no; divide its total Ir by 100).
// Without valgrind it just runs the steps and prints where the robot ended up.
#include <cstdio>
#include <cstring>
#include <vector>

#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define SIM_STEP_COUNT_HAVE_CALLGRIND 1
#endif
#endif

#include "g1sim/g1sim.hpp"

namespace {

using g1sim::kNumJoints;

// Hold the reset pose (the template's joints, or the standing pose with an ankle strategy).
void sim_step_count_action(const g1sim::VecEnv& env, int tmpl, unirelo::Terrain xi, std::vector<float>& a) {
  const g1sim::JointArray q0 = g1sim::default_pose();
  const g1sim::JointArray target = tmpl >= 0 ? env.templates()[tmpl].q : g1sim::standing_pose(xi);
  for (int j = 0; j < kNumJoints; ++j)
    a[static_cast<std::size_t>(j)] = static_cast<float>((target[static_cast<std::size_t>(j)] - q0[static_cast<std::size_t>(j)]) / 0.25);
  if (tmpl >= 0) return;
  const auto& s = env.signals(0);
  Eigen::Vector3d sole = Eigen::Vector3d::Zero();
  for (const auto& c : s.p_WFc) sole += c / 8.0;
  for (int j : {4, 10}) a[static_cast<std::size_t>(j)] += static_cast<float>((15 * (s.p_WC.x() - sole.x()) + 4.5 * s.v_WC.x()) / 0.25);
  for (int j : {5, 11}) a[static_cast<std::size_t>(j)] += static_cast<float>((-15 * (s.p_WC.y() - sole.y()) - 4.5 * s.v_WC.y()) / 0.25);
}

}  // namespace

int main(int argc, char** argv) {
  const bool lying = argc < 2 || std::strcmp(argv[1], "standing") != 0;
  unirelo::Terrain xi = unirelo::Terrain::kFlat;
  if (argc >= 3) {
    bool known = false;
    for (unirelo::Terrain t : {unirelo::Terrain::kFlat, unirelo::Terrain::kGravel, unirelo::Terrain::kSlope10,
                               unirelo::Terrain::kSlope15})
      if (std::strcmp(argv[2], unirelo::terrain_name(t)) == 0) {
        xi = t;
        known = true;
      }
    if (!known) {
      std::fprintf(stderr, "sim_step_count: unknown terrain '%s' (flat, gravel, slope10, slope15)\n", argv[2]);
      return 2;
    }
  }
  g1sim::SimConfig c;
  if (argc >= 4) {
    if (std::strcmp(argv[3], "bullet") == 0) {
      c.bullet.analytic_gravel = false;
    } else if (std::strcmp(argv[3], "analytic") != 0) {
      std::fprintf(stderr, "sim_step_count: unknown gravel contact path '%s' (analytic, bullet)\n", argv[3]);
      return 2;
    }
  }
  c.num_envs = 1;
  c.num_threads = 1;
  c.dr.enabled = false;
  c.log_blowups = false;
  c.templates_path = g1sim::default_templates_path();
  g1sim::VecEnv env(c);
  int tmpl = -1;
  if (lying)
    for (int i = 0; i < env.templates().size() && tmpl < 0; ++i)
      if (env.templates()[i].posture == g1sim::Posture::kProne) tmpl = i;
  g1sim::ResetSpec spec;
  spec.template_index = tmpl;
  spec.terrain = xi;
  env.reset(0, spec);
  std::vector<float> a(kNumJoints);
  for (int k = 0; k < 25; ++k) {
    sim_step_count_action(env, tmpl, xi, a);
    env.step(a.data());
  }
#ifdef SIM_STEP_COUNT_HAVE_CALLGRIND
  CALLGRIND_START_INSTRUMENTATION;
#endif
  for (int k = 0; k < 100; ++k) {
    sim_step_count_action(env, tmpl, xi, a);
    env.step(a.data());
  }
#ifdef SIM_STEP_COUNT_HAVE_CALLGRIND
  CALLGRIND_STOP_INSTRUMENTATION;
#endif
  const auto& s = env.signals(0);
  std::printf("%s on %s: h %.4f o %.4f contacts %d\n", lying ? "lying" : "standing", unirelo::terrain_name(xi), s.h, s.o,
              s.num_contact_points);
  return 0;
}
