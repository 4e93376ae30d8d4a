// test_support.hpp — helpers shared by the trainer's tests: a fresh temporary directory, the message
// of the exception a call throws, and the tiny fake-env configuration most tests train with.
#pragma once

#include <stdlib.h>  // mkdtemp

#include <exception>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "trainer/config.hpp"

namespace trainer::test {

/// A new, empty directory under the system's temp directory, named after `prefix`.
inline std::string fresh_dir(const std::string& prefix) {
  std::string t = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
  if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + t);
  return t;
}

/// what() of the exception `f` throws, or "(no error)".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

/// The fake env with 4 envs and 0.2 s episodes, 8-step rollouts, 16-unit networks, a 64-window
/// replay: an iteration takes milliseconds and crosses several episode boundaries.
inline TrainConfig tiny_config(Variant v = Variant::kFull) {
  TrainConfig c;
  c.variant = v;
  c.env.backend = "fake";
  c.env.num_envs = 4;
  c.env.episode_seconds = 0.2;
  c.run.steps_per_env = 8;
  c.run.threads = 1;
  c.run.progress = false;
  c.policy.actor_hidden = {16, 16};
  c.policy.critic_hidden = {16};
  c.amp.disc_hidden = {16};
  c.amp.replay_capacity = 64;
  c.amp.batch = 16;
  c.amp.updates = 2;
  c.ppo.epochs = 2;
  c.ppo.minibatches = 2;
  c.ppo.schedule = "adaptive";
  return c;
}

}  // namespace trainer::test
