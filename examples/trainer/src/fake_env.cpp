// fake_env.cpp — deterministic stand-ins (see fake_env.hpp).
#include "trainer/fake_env.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "unirelo/amp.hpp"
#include "unirelo/gates.hpp"

namespace trainer {

FakeEnv::FakeEnv(int num_envs, int action_dim, std::uint64_t seed)
    : n_(num_envs), a_(action_dim), seed_(seed) {
  const auto na = static_cast<std::size_t>(n_) * a_;
  x_.assign(na, 0.0);
  prev_.assign(na, 0.0);
  act_.assign(na, 0.0);
  zeros_.assign(na, 0.0);
  lo_.assign(static_cast<std::size_t>(a_), -2.0);
  hi_.assign(static_cast<std::size_t>(a_), 2.0);
  cmd_.assign(static_cast<std::size_t>(n_) * 3, 0.0);
  obs_.assign(static_cast<std::size_t>(n_) * obs_dim(), 0.f);
  sig_.resize(static_cast<std::size_t>(n_));
  for (int e = 0; e < n_; ++e) rng_.emplace_back(seed ^ (0x1000u + static_cast<std::uint64_t>(e)));
  blew_.assign(static_cast<std::size_t>(n_), 0);
  amp_.assign(static_cast<std::size_t>(n_) * a_, 0.f);
  result_.num_envs = n_;
  result_.actor_dim = result_.critic_dim = obs_dim();
  result_.amp_dim = a_;
  result_.actor_obs = result_.critic_obs = obs_.data();
  result_.amp_frames = amp_.data();
  for (const auto& s : sig_) result_.signals.push_back(&s);
  result_.blew_up.assign(static_cast<std::size_t>(n_), 0);
  for (int e = 0; e < n_; ++e) refresh(e);
}

const StepResult& FakeEnv::reset(int env, const ResetRequest& r) {
  ++resets_;
  const auto ue = static_cast<std::size_t>(env);
  rng_[ue] = Rng(r.seed ^ seed_);
  for (int j = 0; j < a_; ++j) {
    const std::size_t k = ue * a_ + j;
    // template j and terrain shift the start "fallen" state; a clip start sits at −1 + phase
    const double base = r.clip >= 0 ? -1.0 + r.phase : -1.0 - 0.3 * r.template_index;
    x_[k] = base + 0.1 * static_cast<int>(r.terrain) + 0.1 * rng_normal(rng_[ue]);
    prev_[k] = act_[k] = 0.0;
  }
  for (int c = 0; c < 3; ++c) cmd_[ue * 3 + c] = r.command[static_cast<std::size_t>(c)];
  sig_[ue].terrain = r.terrain;
  blew_[ue] = 0;
  result_.blew_up[ue] = 0;
  refresh(env);
  return result_;
}

const StepResult& FakeEnv::step(const float* actions, const Wrench* assist) {
  for (int e = 0; e < n_; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    blew_[ue] = 0;
    bool bad = poison_blow_ == e;
    for (int j = 0; j < a_; ++j) {
      const std::size_t k = ue * a_ + j;
      const double a = actions[k];
      if (!std::isfinite(a)) bad = true;
      prev_[k] = act_[k];
      act_[k] = a;
      x_[k] = 0.8 * x_[k] + 0.2 * std::clamp(a, -3.0, 3.0) + 0.01 * rng_normal(rng_[ue]);
      if (assist != nullptr) x_[k] += 0.002 * assist[ue].force_W[2];
    }
    if (bad) {
      ++blowups_;
      blew_[ue] = 1;
      for (int j = 0; j < a_; ++j) x_[ue * a_ + j] = prev_[ue * a_ + j] = act_[ue * a_ + j] = 0.0;
    }
    refresh(e);
  }
  poison_blow_ = -1;
  if (poison_obs_ >= 0) {
    obs_[static_cast<std::size_t>(poison_obs_) * obs_dim()] = std::numeric_limits<float>::quiet_NaN();
    poison_obs_ = -1;
  }
  for (int e = 0; e < n_; ++e) result_.blew_up[static_cast<std::size_t>(e)] = blew_[static_cast<std::size_t>(e)];
  return result_;
}

RobotState FakeEnv::state(int env) const {
  RobotState x;
  const auto ue = static_cast<std::size_t>(env);
  x.p_WB = {0, 0, sig_[ue].h};
  x.q.assign(x_.begin() + static_cast<std::ptrdiff_t>(ue * a_), x_.begin() + static_cast<std::ptrdiff_t>((ue + 1) * a_));
  x.qd.assign(static_cast<std::size_t>(a_), 0.0);
  return x;
}

void FakeEnv::refresh(int env) {
  const auto ue = static_cast<std::size_t>(env);
  double m = 0;
  for (int j = 0; j < a_; ++j) m += x_[ue * a_ + j];
  m /= a_;
  auto& s = sig_[ue];
  s.h = 0.1 + 0.8 / (1.0 + std::exp(-2.0 * m));
  s.o = std::tanh(m);
  s.R_WB = Eigen::Matrix3d::Identity();
  s.p_WC = Eigen::Vector3d(0, 0, s.h);
  s.command = Eigen::Vector3d(cmd_[ue * 3], cmd_[ue * 3 + 1], cmd_[ue * 3 + 2]);
  s.num_joints = a_;
  s.q = x_.data() + ue * a_;
  s.qd = zeros_.data() + ue * a_;
  s.tau = zeros_.data() + ue * a_;
  s.action = act_.data() + ue * a_;
  s.prev_action = prev_.data() + ue * a_;
  s.q_lower = lo_.data();
  s.q_upper = hi_.data();
  float* o = obs_.data() + ue * obs_dim();
  for (int j = 0; j < a_; ++j) {
    o[j] = static_cast<float>(x_[ue * a_ + j]);
    o[a_ + j] = static_cast<float>(act_[ue * a_ + j]);
  }
  for (int c = 0; c < 3; ++c) o[2 * a_ + c] = static_cast<float>(cmd_[ue * 3 + c]);
  amp_frame(env, amp_.data() + ue * a_);
}

void FakeEnv::amp_frame(int env, float* z) const {
  for (int j = 0; j < a_; ++j) z[j] = static_cast<float>(x_[static_cast<std::size_t>(env) * a_ + j]);
}

std::string FakeEnv::policy_metadata_json() const {
  return "{\"robot\": \"fake\", \"action_dim\": " + std::to_string(a_) + ", \"obs_dim\": " +
         std::to_string(obs_dim()) + ", \"control_hz\": 50}";
}

bool FakeEnv::save_state(std::string* out) const {
  ByteWriter w;
  w.vec(x_);
  w.vec(prev_);
  w.vec(act_);
  w.vec(cmd_);
  w.vec(obs_);
  w.vec(blew_);
  w.pod(blowups_);
  for (const auto& r : rng_)
    for (auto s : r.state()) w.pod(s);
  for (const auto& s : sig_) w.pod(static_cast<int>(s.terrain));
  *out = w.take();
  return true;
}

bool FakeEnv::load_state(const std::string& in) {
  ByteReader r(in, "fake env state");
  x_ = r.vec<double>();
  prev_ = r.vec<double>();
  act_ = r.vec<double>();
  cmd_ = r.vec<double>();
  obs_ = r.vec<float>();
  blew_ = r.vec<std::uint8_t>();
  blowups_ = r.pod<long>();
  for (auto& g : rng_) {
    Rng::State st;
    for (auto& s : st) s = r.pod<std::uint64_t>();
    g.set_state(st);
  }
  for (auto& s : sig_) s.terrain = static_cast<unirelo::Terrain>(r.pod<int>());
  if (x_.size() != static_cast<std::size_t>(n_) * a_) return false;
  const auto obs_copy = obs_;
  for (int e = 0; e < n_; ++e) refresh(e);
  obs_ = obs_copy;  // keep a poisoned/observed value exactly as saved
  result_.actor_obs = result_.critic_obs = obs_.data();  // the loaded vectors own new buffers
  for (int e = 0; e < n_; ++e) result_.blew_up[static_cast<std::size_t>(e)] = blew_[static_cast<std::size_t>(e)];
  return true;
}

void FakeReference::sample(int horizon, int count, std::uint64_t seed, float* out) {
  Rng rng(seed);
  for (int k = 0; k < count; ++k) {
    for (int j = 0; j < dim_; ++j) {
      double v = 0.5 + 0.2 * rng_normal(rng);
      for (int h = 0; h < horizon; ++h) {
        out[(static_cast<std::size_t>(k) * horizon + h) * dim_ + j] = static_cast<float>(v);
        v = 0.5 + 0.8 * (v - 0.5) + 0.12 * rng_normal(rng);
      }
    }
  }
}

FakeReward::FakeReward(int num_envs, double rho, int gate_mode)
    : n_(num_envs), rho_(rho), mode_(gate_mode),
      alpha_(static_cast<std::size_t>(num_envs)), total_(static_cast<std::size_t>(num_envs)),
      terms_(static_cast<std::size_t>(num_envs) * 3) {}

void FakeReward::evaluate(const StepResult& step) {
  for (int e = 0; e < n_; ++e) {
    const auto& s = step.sig(e);
    const auto ue = static_cast<std::size_t>(e);
    alpha_[ue] = std::clamp((s.h - 0.1) / 0.8, 0.0, 1.0);
    double reg = 0;
    for (int j = 0; j < s.num_joints; ++j) reg += s.action[j] * s.action[j];
    terms_[3 * ue] = s.h + s.o;
    terms_[3 * ue + 2] = 0.01 * reg;
  }
}

void FakeReward::apply_style(const float* phi) {
  for (int e = 0; e < n_; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    const auto g = unirelo::gate_weights(alpha_[ue], static_cast<unirelo::GateMode>(mode_));
    const Eigen::Vector3d p(phi[3 * ue], phi[3 * ue + 1], phi[3 * ue + 2]);
    terms_[3 * ue + 1] = unirelo::style_reward(g, p);
    total_[ue] = terms_[3 * ue] + rho_ * terms_[3 * ue + 1] - terms_[3 * ue + 2];
  }
}

}  // namespace trainer
