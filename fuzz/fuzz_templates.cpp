// fuzz_templates.cpp — libFuzzer harness: the fallen-pose template reader. An accepted template
// must hold joint angles within ±kTemplateMaxJointAngle and a unit orientation.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "g1sim/g1sim.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const g1sim::TemplateSet set = g1sim::TemplateSet::read(in, "fuzz.txt");
    for (const auto& t : set.items) {
      for (double q : t.q)
        if (!(std::abs(q) <= g1sim::kTemplateMaxJointAngle)) __builtin_trap();
      if (!(std::abs(t.quat_WB.norm() - 1) < 1e-9) || !t.v0.allFinite() || !t.w0.allFinite()) __builtin_trap();
    }
  } catch (const std::exception&) {
  }
  return 0;
}
