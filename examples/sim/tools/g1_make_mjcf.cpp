// g1_make_mjcf.cpp — writes the G1 MJCF that the MuJoCo backend compiles in memory, for use outside
// unirelo (MuJoCo's simulate viewer, other MuJoCo code). The committed copy
// examples/models/g1/g1_29dof.mjcf.xml is this tool's output for the default SimConfig; a test
// keeps the two equal.
//   g1_make_mjcf [--urdf PATH] --out FILE
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "g1sim/g1sim.hpp"
#include "mujoco/mjcf.hpp"
#include "model.hpp"

int main(int argc, char** argv) {
  std::string urdf = g1sim::default_model_path(), out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--urdf" || a == "--out") && i + 1 < argc) {
      (a == "--urdf" ? urdf : out) = argv[++i];
    } else {
      std::fprintf(stderr, "usage: g1_make_mjcf [--urdf PATH] --out FILE (unknown or incomplete argument '%s')\n", a.c_str());
      return 2;
    }
  }
  if (out.empty()) {
    std::fprintf(stderr, "usage: g1_make_mjcf [--urdf PATH] --out FILE\n");
    return 2;
  }
  try {
    const auto model = g1sim::detail::load_model(urdf);
    const std::string xml = g1sim::detail::make_g1_mjcf(model, g1sim::SimConfig{});
    std::ofstream f(out, std::ios::binary);
    f << xml;
    f.close();
    if (!f) throw std::runtime_error(out + ": cannot write");
    std::printf("wrote %s (%zu bytes) from %s\n", out.c_str(), xml.size(), urdf.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "g1_make_mjcf: error: %s\n", e.what());
    return 1;
  }
}
