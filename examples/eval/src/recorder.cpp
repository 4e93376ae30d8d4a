// recorder.cpp — RolloutRecorder: one rollout file per recorded trial, and the index.json of a
// recorded evaluation directory.
#include "recorder.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "g1sim/physics.hpp"
#include "unirelo/pipeline.hpp"

namespace unirelo::eval {
namespace {

namespace fs = std::filesystem;

/// Names of the RewardBreakdown rows, in row order (kRowMargin .. kRowTotal).
const std::array<const char*, unirelo::RewardBreakdown<double>::kRows>& breakdown_names() {
  static const std::array<const char*, unirelo::RewardBreakdown<double>::kRows> names = {
      "margin",        "n_c",          "zeta",        "knee_err",        "slip",          "down",
      "err.margin",    "err.knee",     "err.slip",    "err.height",      "err.upright",   "err.down",
      "energy",        "alpha",        "viable",      "feas",            "potential",     "tcg",
      "rise",          "cmd",          "task",        "gate.frame",      "gate.seq",      "gate.gait",
      "style",         "reg.action_rate", "reg.joint_vel", "reg.torque", "reg.joint_limit", "reg.collision",
      "reg.total",     "total"};
  return names;
}

constexpr int kGravelWindow = 81;  ///< heightfield vertices per side stored for gravel (6.4 m square).

std::string file_token(const std::string& s) {
  std::string out;
  for (const char c : s) out.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_');
  return out.empty() ? "_" : out;
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

const char* posture_key(int template_index, const g1sim::TemplateSet& templates) {
  if (template_index < 0) return "standing";
  return g1sim::posture_name(templates[template_index].posture);
}

}  // namespace

const std::vector<std::string>& rollout_channels() {
  static const std::vector<std::string> channels = [] {
    std::vector<std::string> c = {"t",  "base.px", "base.py", "base.pz", "base.qw", "base.qx", "base.qy", "base.qz",
                                  "h",  "o",       "cmd.vx",  "cmd.vy",  "cmd.wz"};
    for (const char* j : g1sim::joint_names()) c.push_back(std::string("q.") + j);
    for (const char* r : breakdown_names()) c.push_back(r);
    return c;
  }();
  return channels;
}

RolloutRecorder::RolloutRecorder(const EvalOptions& options, const std::vector<TrialJob>& jobs, RecordContext context,
                                 std::string dir, int max_trials)
    : o_(options),
      jobs_(jobs),
      ctx_(std::move(context)),
      dir_(std::move(dir)),
      max_trials_(max_trials),
      potential_(std::max<int>(1, static_cast<int>(jobs.size()))) {
  if (!dir_.empty()) fs::create_directories(dir_);
}

bool RolloutRecorder::wanted(std::size_t job) const {
  return job < jobs_.size() && (max_trials_ <= 0 || jobs_[job].trial < max_trials_);
}

void RolloutRecorder::start(std::size_t job, const g1sim::VecEnv& env, int e, Rollout& r) const {
  const TrialJob& j = jobs_[job];
  const g1sim::EnvSignals& sig = env.signals(e);
  const g1sim::SimConfig& cfg = env.config();
  r.channels = rollout_channels();
  const std::string model_path = cfg.model_path.empty() ? g1sim::default_model_path() : cfg.model_path;
  std::vector<std::string> joints;
  for (const char* n : g1sim::joint_names()) joints.emplace_back(n);

  nlohmann::json terrain = {{"type", unirelo::terrain_name(j.terrain)},
                            {"seed", j.reset_seed},
                            {"slope_deg", g1sim::slope_angle(j.terrain) * cfg.slope_scale * 180.0 / M_PI},
                            {"normal", {sig.n_W.x(), sig.n_W.y(), sig.n_W.z()}},
                            {"friction", sig.friction},
                            {"surface", j.terrain == unirelo::Terrain::kGravel
                                            ? "heightfield"
                                            : "plane z = tan(slope) x (rises toward +x)"},
                            {"heightfield", nullptr}};
  if (j.terrain == unirelo::Terrain::kGravel) {
    // The field's vertices around the start: vertex (i, j) of the sim grid sits at
    // ((i − (n−1)/2) c, (j − (n−1)/2) c); heights are read through the env's own surface query.
    using TG = g1sim::TerrainGeometry;
    const double c = TG::kCell, half = 0.5 * (TG::kGridN - 1);
    const int w = std::min(kGravelWindow, TG::kGridN);
    auto first = [&](double p) {
      const int centre = static_cast<int>(std::lround(p / c + half));
      return std::clamp(centre - w / 2, 0, TG::kGridN - w);
    };
    const int i0 = first(sig.p_WB.x()), j0 = first(sig.p_WB.y());
    r.hf_nx = w;
    r.hf_ny = w;
    r.heightfield.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(w));
    for (int b = 0; b < w; ++b)
      for (int a = 0; a < w; ++a)
        r.heightfield[static_cast<std::size_t>(b * w + a)] =
            static_cast<float>(env.terrain_height(e, (i0 + a - half) * c, (j0 + b - half) * c));
    terrain["heightfield"] = {{"nx", w},
                              {"ny", w},
                              {"x0", (i0 - half) * c},
                              {"y0", (j0 - half) * c},
                              {"cell", c},
                              {"triangles", "cell (i,j): (i,j)-(i,j+1)-(i+1,j) and (i+1,j)-(i,j+1)-(i+1,j+1)"},
                              {"outside", -cfg.dr.gravel_amplitude - TG::kApronDrop}};
  }
  const auto& up = o_.upright;
  r.header = {
      {"model",
       {{"name", "g1_29dof"},
        {"urdf", fs::path(model_path).filename().string()},
        {"joint_names", joints},
        {"bodies", env.body_names()},
        {"control_dt", cfg.dt * cfg.decimation},
        {"physics_dt", cfg.dt}}},
      {"terrain", terrain},
      {"policy", {{"label", ctx_.policy_label}, {"source", ctx_.policy_source}, {"describe", ctx_.policy_describe}}},
      {"protocol",
       {{"name", ctx_.command_protocol ? "command" : "zero"},
        {"command", {sig.command.x(), sig.command.y(), sig.command.z()}},
        {"horizon_s", o_.horizon_s},
        {"domain_randomization", o_.domain_randomization},
        {"pushes", o_.pushes},
        {"base_seed", o_.base_seed},
        {"upright",
         {{"h_min", up.h_min}, {"o_min", up.o_min}, {"t_hold", up.t_hold}, {"h_fall", up.h_fall}, {"o_fall", up.o_fall}}}}},
      {"trial",
       {{"terrain", o_.terrains[static_cast<std::size_t>(j.terrain_i)]},
        {"posture", o_.postures[static_cast<std::size_t>(j.posture_i)]},
        {"template", j.template_index},
        {"template_posture", posture_key(j.template_index, env.templates())},
        {"seed", j.seed_i},
        {"trial", j.trial},
        {"reset_seed", j.reset_seed}}}};
}

void RolloutRecorder::on_step(std::size_t job, int step, const g1sim::VecEnv& env, int e) {
  if (!wanted(job)) return;
  Rollout& r = live_[job];
  const int jenv = static_cast<int>(job);
  if (step == 0) {
    r = Rollout{};
    start(job, env, e, r);
    potential_.reset(jenv);
  }
  const g1sim::EnvSignals& sig = env.signals(e);
  static const unirelo::PipelineParams<double> params{};
  unirelo::RewardBreakdown<double> rb;
  unirelo::evaluate(sig.lib, potential_, jenv, params, rb);
  std::array<double, unirelo::RewardBreakdown<double>::kRows> rows{};
  rb.write_column(rows.data());

  std::vector<float> v;
  v.reserve(r.channels.size());
  auto put = [&v](double x) { v.push_back(static_cast<float>(x)); };
  put(sig.t);
  put(sig.p_WB.x()), put(sig.p_WB.y()), put(sig.p_WB.z());
  put(sig.quat_WB.w()), put(sig.quat_WB.x()), put(sig.quat_WB.y()), put(sig.quat_WB.z());
  put(sig.h), put(sig.o);
  put(sig.command.x()), put(sig.command.y()), put(sig.command.z());
  for (const double q : sig.q) put(q);
  for (const double x : rows) put(x);
  r.push_frame(v, sig.contact_mask);
}

void RolloutRecorder::on_trial_end(std::size_t job, const TrialOutcome& outcome) {
  const auto it = live_.find(job);
  if (it == live_.end()) return;
  Rollout r = std::move(it->second);
  live_.erase(it);
  const auto& res = outcome.result;
  r.header["outcome"] = {{"stood", res.stood},       {"tts", finite_or_null(res.tts)},
                         {"fell", res.fell},         {"ttf", finite_or_null(res.ttf)},
                         {"blew_up", outcome.blew_up}, {"steps", res.steps}};
  const TrialJob& j = jobs_[job];
  const std::string terrain = o_.terrains[static_cast<std::size_t>(j.terrain_i)];
  const std::string posture = o_.postures[static_cast<std::size_t>(j.posture_i)];
  const std::string protocol = ctx_.command_protocol ? "command" : "zero";
  const std::string name = file_token(ctx_.policy_label) + "_" + protocol + "_" + terrain + "_" + posture + "_s" +
                           std::to_string(j.seed_i) + "_t" + std::to_string(j.trial) + ".rollout";
  const int frames = r.frames;
  const std::string bytes = rollout_bytes(std::move(r));
  const fs::path path = single_file_.empty() ? fs::path(dir_) / name : fs::path(single_file_);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot write rollout file " + path.string());
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw std::runtime_error("error writing rollout file " + path.string());
  entries_.push_back({{"file", path.filename().string()},
                      {"policy", ctx_.policy_label},
                      {"protocol", protocol},
                      {"terrain", terrain},
                      {"posture", posture},
                      {"seed", j.seed_i},
                      {"trial", j.trial},
                      {"stood", res.stood},
                      {"tts", finite_or_null(res.tts)},
                      {"fell", res.fell},
                      {"ttf", finite_or_null(res.ttf)},
                      {"blew_up", outcome.blew_up},
                      {"frames", frames},
                      {"bytes", bytes.size()}});
}

void write_record_index(const std::string& dir, const nlohmann::json& entries, const EvalOptions& options) {
  const nlohmann::json index = {{"format", "unirelo-eval-index"},
                                {"version", 1},
                                {"horizon_s", options.horizon_s},
                                {"seeds", options.seeds},
                                {"trials_per_cell", options.trials},
                                {"trials", entries}};
  const fs::path path = fs::path(dir) / "index.json";
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path.string());
  f << index.dump(1) << "\n";
}

}  // namespace unirelo::eval
