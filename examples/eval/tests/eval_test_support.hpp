// eval_test_support.hpp — what the evaluator's test files share: whether the simulator (and its
// fallen-pose templates) can be built here.
#pragma once

#include <exception>

#include "g1sim/g1sim.hpp"
#include "runner.hpp"

namespace unirelo::eval::test {

/// -1: the sim cannot be built (stub); otherwise the number of fallen-pose templates it loaded.
inline int sim_templates() {
  static const int n = [] {
    try {
      g1sim::VecEnv env(sim_config(EvalOptions{}, 1));
      return static_cast<int>(env.templates().size());
    } catch (const std::exception&) {
      return -1;
    }
  }();
  return n;
}

}  // namespace unirelo::eval::test
