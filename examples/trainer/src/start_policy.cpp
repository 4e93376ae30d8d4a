// start_policy.cpp — episode starts (see start_policy.hpp).
#include "start_policy.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace trainer {

unirelo::Terrain terrain_of(const std::string& s) {
  if (s == "gravel") return unirelo::Terrain::kGravel;
  if (s == "slope10") return unirelo::Terrain::kSlope10;
  if (s == "slope15") return unirelo::Terrain::kSlope15;
  return unirelo::Terrain::kFlat;
}

StartPolicy::StartPolicy(const TrainConfig& cfg, const TrainEnv& env)
    : cfg_(cfg), num_templates_(env.num_templates()), num_clips_(env.num_start_clips()),
      phase_min_(cfg.start.phase_min) {
  standing_walk_only_ = cfg.env.walking_starts == "standing";
  UNIRELO_THROW_UNLESS(num_templates_ >= 1, "num_templates =", num_templates_);
  if (cfg.start.clip_fraction > 0 && num_clips_ == 0)
    throw std::runtime_error("start.clip_fraction is " + std::to_string(cfg.start.clip_fraction) +
                             " but this environment offers no get-up clips to start from");
  for (const auto& t : cfg.env.terrains) terrains_.push_back(terrain_of(t));
  labels_ = {"standing"};
  for (int j = 0; j < num_templates_; ++j) {
    postures_.push_back(env.template_posture(j));
    if (std::find(labels_.begin(), labels_.end(), postures_.back()) == labels_.end()) labels_.push_back(postures_.back());
  }
  labels_.push_back("clip");
  if (cfg.start.below_floor > 0) labels_.push_back("clip_low");
  unirelo::TppParams<double> tp;
  if (cfg.tpp.lambda_v >= 0) tp.lambda_v = cfg.tpp.lambda_v;
  if (cfg.tpp.lambda_i >= 0) tp.lambda_i = cfg.tpp.lambda_i;
  if (cfg.tpp.lambda_u >= 0) tp.lambda_u = cfg.tpp.lambda_u;
  tp.mode = cfg.variant == Variant::kNoTpp ? unirelo::SamplerMode::kUniform : unirelo::SamplerMode::kTpp;
  sampler_ = std::make_unique<unirelo::TppSampler<double>>(num_templates_, static_cast<int>(terrains_.size()), tp,
                                                           cfg.run.seed ^ 0x7470707370ull);
}

std::array<double, 3> StartPolicy::draw_command(Rng& rng) const {
  if (rng.uniform01<double>() < cfg_.command.zero_fraction) return {0, 0, 0};
  return {rng_uniform(rng, cfg_.command.vx[0], cfg_.command.vx[1]), rng_uniform(rng, cfg_.command.vy[0], cfg_.command.vy[1]),
          rng_uniform(rng, cfg_.command.wz[0], cfg_.command.wz[1])};
}

EpisodeStart StartPolicy::draw(Rng& rng, std::uint64_t seed_word) {
  EpisodeStart s;
  s.cell = sampler_->sample_at(rng.uniform01<double>());
  s.request.template_index = s.cell.template_index;
  s.request.terrain = terrains_[static_cast<std::size_t>(s.cell.terrain_index)];
  if (cfg_.env.standing_fraction > 0 && rng.uniform01<double>() < standing_probability()) {
    s.kind = StartKind::kStanding;
    s.request.template_index = -1;
  } else if (cfg_.start.clip_fraction > 0 && rng.uniform01<double>() < cfg_.start.clip_fraction) {
    s.kind = StartKind::kClip;
    s.request.clip = static_cast<int>(rng_below(rng, static_cast<std::uint64_t>(num_clips_)));
    // The below-floor draw exists only when the aid is on, so runs without it draw as before.
    if (cfg_.start.below_floor > 0 && phase_min_ > 0 && rng.uniform01<double>() < cfg_.start.below_floor) {
      s.kind = StartKind::kClipBelow;
      s.request.phase = rng_uniform(rng, 0.0, phase_min_);
    } else {
      s.request.phase = rng_uniform(rng, phase_min_, std::min(1.0, phase_min_ + cfg_.start.phase_band));
    }
  }
  // env.walking_starts = standing: a start that does not walk draws no command (u = 0).
  if (walks(s.kind)) s.request.command = draw_command(rng);
  s.request.seed = seed_word;
  return s;
}

EpisodeStart StartPolicy::draw_evaluation(Rng& rng) const {
  EpisodeStart s;
  s.request.template_index = static_cast<int>(rng_below(rng, static_cast<std::uint64_t>(num_templates_)));
  s.request.terrain = terrains_[rng_below(rng, terrains_.size())];
  if (cfg_.env.standing_fraction > 0 && rng.uniform01<double>() < standing_probability()) {
    s.kind = StartKind::kStanding;
    s.request.template_index = -1;
  }
  if (walks(s.kind)) s.request.command = draw_command(rng);
  s.request.seed = rng.next();
  return s;
}

double StartPolicy::standing_probability() const noexcept {
  const double f = cfg_.env.standing_fraction;
  if (cfg_.env.standing_share != "samples" || !(f > 0 && f < 1) || !(len_standing_ > 0 && len_other_ > 0)) return f;
  return f * len_other_ / (f * len_other_ + (1 - f) * len_standing_);
}

double StartPolicy::standing_sample_share() const noexcept {
  if (!(len_standing_ > 0 && len_other_ > 0)) return std::nan("");
  const double p = standing_probability();
  return p * len_standing_ / (p * len_standing_ + (1 - p) * len_other_);
}

void StartPolicy::report(const EpisodeStart& s, bool stood, bool kept_up, double episode_return, int length) {
  double& mean = s.kind == StartKind::kStanding ? len_standing_ : len_other_;
  const double len = static_cast<double>(std::max(length, 1));
  mean = mean > 0 ? mean + kLengthRate * (len - mean) : len;
  if (s.kind == StartKind::kTemplate) {
    sampler_->update(s.cell, cfg_.tpp.success == "kept_up" ? kept_up : stood, episode_return);
    return;
  }
  if (s.kind != StartKind::kClip) return;
  ++window_n_;
  window_success_ += kept_up ? 1 : 0;
  if (window_n_ < cfg_.start.window) return;
  const double rate = static_cast<double>(window_success_) / window_n_;
  if (rate >= cfg_.start.promote)
    phase_min_ = std::max(cfg_.start.phase_floor, phase_min_ - cfg_.start.phase_step);
  else if (rate < cfg_.start.demote)
    phase_min_ = std::min(cfg_.start.phase_min, phase_min_ + cfg_.start.phase_step);
  window_n_ = window_success_ = 0;
}

std::string StartPolicy::label(const EpisodeStart& s) const {
  switch (s.kind) {
    case StartKind::kStanding: return "standing";
    case StartKind::kClip: return "clip";
    case StartKind::kClipBelow: return "clip_low";
    case StartKind::kTemplate: break;
  }
  return postures_[static_cast<std::size_t>(s.request.template_index)];
}

std::string StartPolicy::save() const {
  std::ostringstream os;
  sampler_->save(os);
  ByteWriter w;
  w.str(os.str());
  w.pod(phase_min_);
  w.pod(window_n_);
  w.pod(window_success_);
  w.pod(len_standing_);
  w.pod(len_other_);
  return w.take();
}

void StartPolicy::load(const std::string& bytes, const std::string& what, bool new_terrains) {
  ByteReader r(bytes, what + " section 'start'");
  std::istringstream is(r.str());
  const double pm = r.pod<double>();
  const int wn = r.pod<int>(), ws = r.pod<int>();
  // The mean episode lengths came later: a checkpoint without them starts them afresh.
  double ls = 0, lo = 0;
  if (!r.done()) {
    ls = r.pod<double>();
    lo = r.pod<double>();
  }
  if (!r.done()) r.fail("trailing bytes");
  if (!(pm >= 0 && pm <= 1) || wn < 0 || ws < 0 || ws > wn) r.fail("curriculum state out of range");
  if (!(ls >= 0 && lo >= 0 && std::isfinite(ls) && std::isfinite(lo))) r.fail("mean episode lengths out of range");
  try {
    auto loaded = unirelo::TppSampler<double>::load(is);
    if (loaded.num_templates() != sampler_->num_templates() ||
        (!new_terrains && loaded.num_terrains() != sampler_->num_terrains()))
      throw std::runtime_error("sampler shape mismatch");
    if (!new_terrains) *sampler_ = std::move(loaded);
  } catch (const std::exception& e) {
    throw std::runtime_error(what + ": sampler: " + e.what());
  }
  phase_min_ = pm;
  window_n_ = wn;
  window_success_ = ws;
  len_standing_ = ls;
  len_other_ = lo;
}

}  // namespace trainer
