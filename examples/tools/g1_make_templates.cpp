// g1_make_templates — builds the fallen-pose template file ψ_j = [q, g_b, θ_rel, v0, ω0] (Sec. III-D).
//
// For each terrain it drops G1s from random joint configurations (PD holding them) and random
// orientations 0.3 m above the surface, lets them settle for `--settle` seconds, keeps the settled,
// lying ones (|o| < 0.5), classifies prone / supine / side from the pelvis x axis (chest direction)
// against the terrain normal, and stops when every (terrain, posture) cell holds `--per-cell`
// templates (or after `--rounds` batches).
//
// Usage: g1_make_templates [--out FILE] [--per-cell N] [--seed S] [--envs N] [--rounds R] [--settle T]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "g1sim/g1sim.hpp"

namespace {

struct Args {
  std::string out = g1sim::default_templates_path();
  int per_cell = 6;
  std::uint64_t seed = 7;
  int envs = 16;
  int rounds = 40;
  double settle = 2.0;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "missing value for %s\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (k == "--out") a.out = next();
    else if (k == "--per-cell") a.per_cell = std::atoi(next());
    else if (k == "--seed") a.seed = std::strtoull(next(), nullptr, 10);
    else if (k == "--envs") a.envs = std::atoi(next());
    else if (k == "--rounds") a.rounds = std::atoi(next());
    else if (k == "--settle") a.settle = std::atof(next());
    else {
      std::fprintf(stderr, "usage: g1_make_templates [--out FILE] [--per-cell N] [--seed S] [--envs N] [--rounds R] [--settle T]\n");
      std::exit(2);
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse(argc, argv);
  g1sim::SimConfig cfg;
  cfg.num_envs = args.envs;
  cfg.seed = args.seed;
  cfg.dr.enabled = false;  // templates are captured on the nominal model
  g1sim::VecEnv env(cfg);
  std::mt19937_64 rng(args.seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::normal_distribution<double> N01(0.0, 1.0);
  const g1sim::JointArray q_def = g1sim::default_pose();
  // Joint ranges (URDF limits) from a standing env's soft limits.
  const auto& s0 = env.signals(0);
  const g1sim::JointArray lo = s0.q_lower, hi = s0.q_upper;

  g1sim::TemplateSet set;
  int count[unirelo::kNumTerrains][3] = {};
  const int steps = static_cast<int>(std::lround(args.settle / (cfg.dt * cfg.decimation)));
  std::vector<float> actions(static_cast<std::size_t>(g1sim::kNumJoints * cfg.num_envs));
  int rejected_moving = 0, rejected_upright = 0, rejected_full = 0;
  for (int round = 0; round < args.rounds; ++round) {
    bool done = true;
    for (auto& row : count)
      for (int c : row) done = done && c >= args.per_cell;
    if (done) break;
    std::vector<unirelo::Terrain> terrain(static_cast<std::size_t>(cfg.num_envs));
    for (int i = 0; i < cfg.num_envs; ++i) {
      const auto xi = static_cast<unirelo::Terrain>((round * cfg.num_envs + i) % unirelo::kNumTerrains);
      terrain[static_cast<std::size_t>(i)] = xi;
      g1sim::FallenTemplate psi;
      for (int j = 0; j < g1sim::kNumJoints; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        const double half = 0.5 * (hi[uj] - lo[uj]);
        psi.q[uj] = std::clamp(q_def[uj] + 0.4 * half * U(rng), lo[uj], hi[uj]);
      }
      Eigen::Quaterniond q(N01(rng), N01(rng), N01(rng), N01(rng));  // uniform random rotation
      psi.quat_WB = q.normalized();
      psi.made_on = unirelo::Terrain::kFlat;  // orientation given in the world frame of the drop
      g1sim::ResetSpec spec;
      spec.terrain = xi;
      spec.seed = args.seed * 1000003ULL + static_cast<std::uint64_t>(round * cfg.num_envs + i) + 1;
      env.reset_from_template(i, spec, psi, 0.3);
      for (int j = 0; j < g1sim::kNumJoints; ++j)
        actions[static_cast<std::size_t>(i * g1sim::kNumJoints + j)] =
            static_cast<float>((psi.q[static_cast<std::size_t>(j)] - q_def[static_cast<std::size_t>(j)]) / cfg.action_scale);
    }
    for (int k = 0; k < steps; ++k) env.step(actions.data());
    for (int i = 0; i < cfg.num_envs; ++i) {
      const auto& s = env.signals(i);
      const g1sim::RobotState x = env.state(i);
      if (s.blew_up || x.v_WB.norm() > 0.05 || x.w_WB.norm() > 0.3) {
        ++rejected_moving;
        continue;
      }
      if (std::abs(s.o) > 0.5) {
        ++rejected_upright;
        continue;
      }
      const Eigen::Vector3d x_B = s.quat_WB * Eigen::Vector3d::UnitX();
      const double c = x_B.dot(s.n_W);
      const g1sim::Posture p = c < -0.5 ? g1sim::Posture::kProne : c > 0.5 ? g1sim::Posture::kSupine : g1sim::Posture::kSide;
      const auto xi = terrain[static_cast<std::size_t>(i)];
      int& n = count[static_cast<int>(xi)][static_cast<int>(p)];
      if (n >= args.per_cell) {
        ++rejected_full;
        continue;
      }
      ++n;
      g1sim::FallenTemplate t;
      t.q = x.q;
      t.g_b = s.g_b;
      t.theta_rel = std::acos(std::clamp(s.o, -1.0, 1.0));
      t.v0 = x.v_WB;
      t.w0 = x.w_WB;
      t.quat_WB = x.quat_WB;
      t.posture = p;
      t.made_on = xi;
      set.items.push_back(t);
    }
    std::fprintf(stderr, "round %d: %d templates\n", round, set.size());
  }
  std::ostringstream hdr;
  hdr << "Generated by g1_make_templates --per-cell " << args.per_cell << " --seed " << args.seed << " --envs "
      << args.envs << " --settle " << args.settle << "\n";
  hdr << "Drop: random q = default + 0.4 * half-range * U(-1,1) held by PD, uniform random orientation, 0.3 m lift.\n";
  hdr << "Counts (terrain: prone supine side):";
  for (int k = 0; k < unirelo::kNumTerrains; ++k)
    hdr << " " << unirelo::terrain_name(static_cast<unirelo::Terrain>(k)) << ": " << count[k][0] << " " << count[k][1]
        << " " << count[k][2] << ";";
  set.save(args.out, hdr.str());
  std::fprintf(stderr, "wrote %s: %d templates (rejected: %d still moving, %d not lying, %d cell full)\n",
               args.out.c_str(), set.size(), rejected_moving, rejected_upright, rejected_full);
  return 0;
}
