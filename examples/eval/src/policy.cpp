// policy.cpp — zero / untrained / TorchScript policies and the joint-map adapter.
#include "policy.hpp"

#include <torch/script.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "g1sim/g1sim.hpp"
#include "onnx_actor/onnx_actor.hpp"
#include "file_checksum/fnv1a.hpp"

namespace unirelo::eval {
namespace {

namespace fs = std::filesystem;

std::string strip_joint_suffix(std::string s) {
  const std::string suffix = "_joint";
  if (s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0)
    s.resize(s.size() - suffix.size());
  return s;
}

class ZeroPolicy final : public Policy {
 public:
  void act(const float*, int n, float* actions) override {
    std::fill(actions, actions + static_cast<std::ptrdiff_t>(n) * kSimJoints, 0.0f);
  }
  [[nodiscard]] std::string describe() const override { return "zero action (default pose by PD)"; }
};

class UntrainedPolicy final : public Policy {
 public:
  explicit UntrainedPolicy(std::uint64_t seed) : seed_(seed) {
    std::mt19937_64 rng(seed);
    const int dims[4] = {g1sim::kObsDim, 256, 128, kSimJoints};
    for (int l = 0; l < 3; ++l) {
      const int in = dims[l], out = dims[l + 1];
      const float bound = 1.0f / std::sqrt(static_cast<float>(in));
      const float scale = l == 2 ? 0.01f : 1.0f;
      std::uniform_real_distribution<float> u(-bound, bound);
      w_[l].resize(out, in);
      b_[l].resize(out);
      for (int i = 0; i < out; ++i) {
        for (int j = 0; j < in; ++j) w_[l](i, j) = scale * u(rng);
        b_[l](i) = scale * u(rng);
      }
    }
  }
  void act(const float* obs, int n, float* actions) override {
    Eigen::Map<const Eigen::MatrixXf> x(obs, g1sim::kObsDim, n);
    Eigen::MatrixXf h = x;
    for (int l = 0; l < 3; ++l) {
      Eigen::MatrixXf z = w_[l] * h;
      z.colwise() += b_[l];
      if (l < 2) z = z.unaryExpr([](float v) { return v > 0.0f ? v : std::expm1(v); });
      h.swap(z);
    }
    Eigen::Map<Eigen::MatrixXf>(actions, kSimJoints, n) = h;
  }
  [[nodiscard]] std::string describe() const override {
    return "untrained MLP 480-256-128-29 (seed " + std::to_string(seed_) + ")";
  }

 private:
  std::uint64_t seed_;
  Eigen::MatrixXf w_[3];
  Eigen::VectorXf b_[3];
};

class TorchPolicy final : public Policy {
 public:
  TorchPolicy(torch::jit::Module module, JointMap map, int in_dim, std::string path, std::string variant,
              g1sim::GaitClock clock)
      : module_(std::move(module)), map_(std::move(map)), in_dim_(in_dim), path_(std::move(path)),
        variant_(std::move(variant)), clock_(clock) {}
  [[nodiscard]] std::string label_hint() const override { return variant_; }
  [[nodiscard]] g1sim::GaitClock gait_clock() const override { return clock_; }

  void act(const float* obs, int n, float* actions) override {
    torch::NoGradGuard no_grad;
    torch::Tensor in;
    if (map_.obs_rows.empty() && map_.maps_actions()) {
      // The sim's previous-action rows hold a_sim = offset + gain·a_pol: give the policy its own units.
      buf_.assign(obs, obs + static_cast<std::ptrdiff_t>(n) * obs_dim());
      map_.unmap_previous_actions(buf_.data(), obs_dim(), n);
      in = torch::from_blob(buf_.data(), {n, in_dim_}, torch::kFloat32);
    } else if (map_.obs_rows.empty()) {
      // The observation buffer is obs_dim × n column-major = n × obs_dim row-major.
      in = torch::from_blob(const_cast<float*>(obs), {n, in_dim_}, torch::kFloat32);
    } else {
      buf_.resize(static_cast<std::size_t>(n) * map_.obs_rows.size());
      map_.gather(obs, obs_dim(), n, buf_.data());
      in = torch::from_blob(buf_.data(), {n, in_dim_}, torch::kFloat32);
    }
    torch::Tensor out = module_.forward({in}).toTensor().to(torch::kFloat32).contiguous();
    if (out.dim() != 2 || out.size(0) != n || out.size(1) != map_.size()) {
      std::ostringstream os;
      os << "policy " << path_ << ": output shape " << out.sizes() << ", expected [" << n << ", "
         << map_.size() << "]";
      throw std::runtime_error(os.str());
    }
    map_.scatter(out.data_ptr<float>(), n, actions);
  }
  [[nodiscard]] std::string describe() const override {
    return "TorchScript " + path_ + " (" + std::to_string(map_.size()) + " joints, input " +
           std::to_string(in_dim_) + ")";
  }

 private:
  torch::jit::Module module_;
  JointMap map_;
  int in_dim_;
  std::string path_;
  std::string variant_;
  g1sim::GaitClock clock_;
  std::vector<float> buf_;
};

std::vector<float> json_per_joint(const nlohmann::json& j, const char* key, const std::vector<int>& joints,
                                  float fallback_all, const std::vector<float>* fallback_vec,
                                  const std::string& file) {
  const std::size_t k = joints.size();
  std::vector<float> out(k, fallback_all);
  if (fallback_vec) out = *fallback_vec;
  if (!j.contains(key)) return out;
  const auto& v = j.at(key);
  // Read as double: a float conversion of 1e300 is undefined (and an inf at best).
  auto num = [&](const nlohmann::json& x) {
    const double d = x.get<double>();
    return std::isfinite(d) && std::abs(d) < 1e30 ? static_cast<float>(d) : std::numeric_limits<float>::infinity();
  };
  if (v.is_number()) {
    std::fill(out.begin(), out.end(), num(v));
  } else if (v.is_array() && v.size() == k) {
    for (std::size_t i = 0; i < k; ++i) out[i] = num(v[i]);
  } else if (v.is_array() && v.size() == static_cast<std::size_t>(kSimJoints)) {
    for (std::size_t i = 0; i < k; ++i) out[i] = num(v[static_cast<std::size_t>(joints[i])]);
  } else {
    throw std::runtime_error("sidecar " + file + ": \"" + key + "\" must be a number or an array of " +
                             std::to_string(k) + " (policy joints) or 29 (all joints) numbers");
  }
  return out;
}

}  // namespace

JointMap JointMap::identity() {
  JointMap m;
  for (int j = 0; j < kSimJoints; ++j) m.joint.push_back(j);
  m.offset.assign(kSimJoints, 0.0f);
  m.gain.assign(kSimJoints, 1.0f);
  return m;
}

void JointMap::scatter(const float* a_pol, int n, float* a_sim) const {
  const int k = size();
  for (int e = 0; e < n; ++e) {
    float* dst = a_sim + static_cast<std::ptrdiff_t>(e) * kSimJoints;
    std::fill(dst, dst + kSimJoints, 0.0f);
    const float* src = a_pol + static_cast<std::ptrdiff_t>(e) * k;
    for (int i = 0; i < k; ++i) dst[joint[static_cast<std::size_t>(i)]] = offset[static_cast<std::size_t>(i)] +
                                                                        gain[static_cast<std::size_t>(i)] * src[i];
  }
}

bool JointMap::maps_actions() const noexcept {
  for (std::size_t i = 0; i < joint.size(); ++i)
    if (offset[i] != 0.0f || gain[i] != 1.0f) return true;
  return false;
}

void JointMap::unmap_previous_actions(float* obs, int obs_dim, int n) const {
  for (int e = 0; e < n; ++e)
    for (int h = 0; h < g1sim::kHistory; ++h) {
      float* frame = obs + static_cast<std::ptrdiff_t>(e) * obs_dim + static_cast<std::ptrdiff_t>(h) * g1sim::kFrameDim;
      for (std::size_t i = 0; i < joint.size(); ++i) {
        float& v = frame[g1sim::kObsPrevAction + joint[i]];
        v = (v - offset[i]) / gain[i];
      }
    }
}

void JointMap::gather(const float* obs, int obs_dim, int n, float* in) const {
  const std::size_t d = obs_rows.size();
  for (int e = 0; e < n; ++e) {
    const float* src = obs + static_cast<std::ptrdiff_t>(e) * obs_dim;
    float* dst = in + static_cast<std::ptrdiff_t>(e) * static_cast<std::ptrdiff_t>(d);
    for (std::size_t i = 0; i < d; ++i) dst[i] = src[obs_rows[i]];
  }
}

std::vector<int> joint_indices(const std::vector<std::string>& names) {
  const auto& all = g1sim::joint_names();
  std::vector<int> idx;
  for (const auto& name : names) {
    const std::string key = strip_joint_suffix(name);
    int found = -1;
    for (int j = 0; j < kSimJoints; ++j)
      if (strip_joint_suffix(all[static_cast<std::size_t>(j)]) == key) found = j;
    if (found < 0) throw std::invalid_argument("unknown G1 joint name \"" + name + "\"");
    if (std::find(idx.begin(), idx.end(), found) != idx.end())
      throw std::invalid_argument("joint \"" + name + "\" listed twice");
    idx.push_back(found);
  }
  return idx;
}

std::vector<int> g1_23dof_joints() {
  std::vector<int> idx;
  for (int j = 0; j < kSimJoints; ++j)
    if (std::string(g1sim::joint_names()[static_cast<std::size_t>(j)]).find("wrist") == std::string::npos) idx.push_back(j);
  return idx;
}

std::vector<int> joint_subset_obs_rows(const std::vector<int>& joints) {
  std::vector<int> rows;
  for (int f = 0; f < g1sim::kHistory; ++f) {
    const int base = f * g1sim::kFrameDim;
    for (int j : joints) rows.push_back(base + g1sim::kObsQ + j);
    for (int j : joints) rows.push_back(base + g1sim::kObsQd + j);
    for (int i = 0; i < 3; ++i) rows.push_back(base + g1sim::kObsGb + i);
    for (int i = 0; i < 3; ++i) rows.push_back(base + g1sim::kObsWb + i);
    for (int j : joints) rows.push_back(base + g1sim::kObsPrevAction + j);
    for (int i = 0; i < 3; ++i) rows.push_back(base + g1sim::kObsCommand + i);
  }
  return rows;
}

std::unique_ptr<Policy> make_zero_policy() { return std::make_unique<ZeroPolicy>(); }

std::unique_ptr<Policy> make_untrained_policy(std::uint64_t seed) {
  return std::make_unique<UntrainedPolicy>(seed);
}

std::string sidecar_path(const std::string& path) {
  if (fs::exists(path + ".json")) return path + ".json";
  fs::path p(path);
  p.replace_extension(".json");
  if (p.string() != path && fs::exists(p)) return p.string();
  return "";
}

namespace {

constexpr std::uint64_t kSidecarMaxBytes = std::uint64_t(1) << 20;  // a sidecar is a few kB
constexpr std::uint64_t kPolicyMaxBytes = std::uint64_t(1) << 31;   // an exported actor is ~1 MB

/// Refuses a missing path, a directory, FIFO, socket or device (a FIFO would block the open for
/// ever, /dev/zero would never end) and a file larger than max_bytes, before anything opens it.
void require_regular_file(const std::string& path, const std::string& what, std::uint64_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw std::runtime_error(what + " \"" + path + "\" does not exist");
  if (!fs::is_regular_file(st))
    throw std::runtime_error(what + " \"" + path + "\" is not a regular file (a directory, FIFO or device)");
  const auto size = fs::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw std::runtime_error(what + " \"" + path + "\" has " + std::to_string(size) + " bytes, more than the " +
                             std::to_string(max_bytes) + " accepted");
}

/// The file's FNV-1a 64 with the standard offset basis and with the basis exports used before
/// (1469598103934665603, a digit short): a sidecar may record either.
std::pair<std::string, std::string> file_fnv1a64(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("policy file \"" + path + "\" cannot be read");
  std::uint64_t h = file_checksum::kFnv1a64Basis, legacy = file_checksum::kFnv1a64LegacyBasis;
  char buf[1 << 16];
  while (f) {
    f.read(buf, sizeof buf);
    const auto n = static_cast<std::size_t>(f.gcount());
    h = file_checksum::fnv1a64(buf, n, h);
    legacy = file_checksum::fnv1a64(buf, n, legacy);
  }
  auto hex = [](std::uint64_t v) {
    char t[19];
    std::snprintf(t, sizeof t, "%016llx", static_cast<unsigned long long>(v));
    return std::string(t);
  };
  return {hex(h), hex(legacy)};
}

/// The sidecar as a JSON object (null when there is none). @throws std::runtime_error naming the
/// sidecar for a special file, a file over 1 MiB, invalid JSON or JSON that is not an object.
nlohmann::json read_sidecar_json(const std::string& side) {
  if (side.empty()) return nullptr;
  require_regular_file(side, "sidecar", kSidecarMaxBytes);
  nlohmann::json j;
  try {
    std::ifstream f(side);
    f >> j;
  } catch (const std::exception& e) {
    throw std::runtime_error("sidecar " + side + " is not valid JSON: " + e.what());
  }
  if (!j.is_object())
    throw std::runtime_error("sidecar " + side + " is not a JSON object (it holds a " + std::string(j.type_name()) +
                             "); `unirelo export` writes {\"obs_dim\": ..., \"policy_fnv1a64\": ...}");
  return j;
}

// key / bytes_key: the sidecar's checksum entries of this file ("policy_fnv1a64" for the TorchScript
// file, "onnx_fnv1a64" for the ONNX one).
void verify_policy_checksum(const std::string& path, const std::string& side, const nlohmann::json& j,
                            const char* key = "policy_fnv1a64", const char* bytes_key = "policy_bytes") {
  if (!j.is_object() || !j.contains(key)) return;  // no sidecar / older export
  if (!j.at(key).is_string())
    throw std::runtime_error("sidecar " + side + ": \"" + std::string(key) + "\" is not a string");
  const std::string want = j.at(key).get<std::string>();
  const auto [have, have_legacy] = file_fnv1a64(path);
  if (have != want && have_legacy != want) {
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    std::string sizes;
    if (j.contains(bytes_key) && j.at(bytes_key).is_number_unsigned())
      sizes = " (exported " + std::to_string(j.at(bytes_key).get<std::uint64_t>()) + " bytes, now " +
              std::to_string(ec ? 0 : size) + ")";
    throw std::runtime_error("policy file \"" + path + "\" does not match its sidecar " + side +
                             ": FNV-1a 64 checksum " + have + ", the export recorded " + want + sizes +
                             "; the file changed after export (re-export it from the checkpoint)");
  }
}

/// An integer entry of the sidecar in [lo, hi] (a fraction or 1e20 is refused, not truncated).
int sidecar_int(const nlohmann::json& v, const std::string& what, const std::string& side, long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v.is_number_integer())
    throw std::runtime_error("sidecar " + side + ": " + what + " " + v.dump() + " is not an integer in " + range);
  const bool negative = v.is_number_unsigned() ? false : v.get<std::int64_t>() < 0;
  const long long x = negative ? v.get<std::int64_t>()
                               : static_cast<long long>(std::min<std::uint64_t>(v.get<std::uint64_t>(), 1ull << 62));
  if (x < lo || x > hi) throw std::runtime_error("sidecar " + side + ": " + what + " " + v.dump() + " is outside " + range);
  return static_cast<int>(x);
}

/// Refuses per-joint values outside [lo, hi] (an action scale of 0 or 1e300 would blow up every trial).
void check_per_joint(const std::vector<float>& v, const char* key, float lo, float hi, const std::string& side) {
  for (const float x : v)
    if (!(std::isfinite(x) && x >= lo && x <= hi)) {
      std::ostringstream os;
      os << "sidecar " << side << ": \"" << key << "\" entry " << x << " is outside [" << lo << ", " << hi << "]";
      throw std::runtime_error(os.str());
    }
}

void refuse_nonfinite(const std::string& path, const char* kind, const std::string& name, const torch::Tensor& t) {
  if (!t.is_floating_point() || t.numel() == 0) return;
  const std::int64_t bad = (~torch::isfinite(t)).sum().item<std::int64_t>();
  if (bad > 0)
    throw std::runtime_error("policy file \"" + path + "\": " + kind + " '" + name + "' holds " + std::to_string(bad) +
                             " non-finite value(s) (NaN or inf) of " + std::to_string(t.numel()) +
                             "; export it again from a finite checkpoint");
}

constexpr float kMaxJointAngle = 6.3f;    // |default joint angle| [rad], about 2π
constexpr float kMinActionScale = 1e-3f;  // [rad per action unit]
constexpr float kMaxActionScale = 10.0f;

// The sidecar facts every exported policy file shares (TorchScript or ONNX): joint map, input rows,
// variant label.
struct SidecarFacts {
  JointMap map;
  int in_dim = g1sim::kObsDim;
  std::string variant;
  g1sim::GaitClock clock;  ///< "gait_clock" (off when absent)
};

constexpr double kMaxClockPeriod = 10.0;  // [s], the trainer's env.gait_period bound

// "gait_clock": {"period_s": p, "min_command": c}: the clock rows the policy was trained with.
g1sim::GaitClock read_gait_clock(const nlohmann::json& j, const std::string& side) {
  g1sim::GaitClock c;
  if (!j.contains("gait_clock")) return c;
  const nlohmann::json& g = j.at("gait_clock");
  auto number = [&](const char* key, double lo, double hi) {
    if (!g.is_object() || !g.contains(key) || !g.at(key).is_number())
      throw std::runtime_error("sidecar " + side + ": \"gait_clock\" needs a number \"" + key + "\" (value " + g.dump() + ")");
    const double v = g.at(key).get<double>();
    if (!(v >= lo && v <= hi)) {
      std::ostringstream os;
      os << "sidecar " << side << ": \"gait_clock\"." << key << " = " << g.at(key).dump() << " is outside [" << lo
         << ", " << hi << "]";
      throw std::runtime_error(os.str());
    }
    return v;
  };
  c.enabled = true;
  c.period = number("period_s", 1e-3, kMaxClockPeriod);
  c.min_command = number("min_command", -1.0, 10.0);  // negative: the clock always runs
  return c;
}

SidecarFacts read_sidecar(const std::string& path) {  // NOLINT(readability-function-size)
  SidecarFacts out;
  JointMap& map = out.map;
  map = JointMap::identity();
  int& in_dim = out.in_dim;
  std::string& variant = out.variant;
  const std::string side = sidecar_path(path);
  if (!side.empty()) {
    const nlohmann::json j = read_sidecar_json(side);
    try {
      if (j.contains("variant") && j.at("variant").is_string()) variant = j.at("variant").get<std::string>();
      out.clock = read_gait_clock(j, side);
      if (out.clock.enabled) in_dim = g1sim::kObsDim + g1sim::kClockDim;
      if (j.contains("joint_names")) {
        map.joint = joint_indices(j.at("joint_names").get<std::vector<std::string>>());
      } else if ((j.contains("joint_set") && j.at("joint_set").get<std::string>() == "23dof") ||
                 (j.contains("action_dim") && sidecar_int(j.at("action_dim"), "action_dim", side, 1, kSimJoints) == 23)) {
        map.joint = g1_23dof_joints();
      } else if (j.contains("action_dim") && sidecar_int(j.at("action_dim"), "action_dim", side, 1, kSimJoints) != kSimJoints) {
        throw std::runtime_error("sidecar " + side + ": action_dim " + j.at("action_dim").dump() +
                                 " needs \"joint_names\" (only 29 and 23 = all but the wrists are implied)");
      }
      const std::size_t k = map.joint.size();
      if (k == 0) throw std::runtime_error("sidecar " + side + ": empty \"joint_names\"");
      const g1sim::JointArray d_sim = g1sim::default_pose();
      const float s_sim = static_cast<float>(g1sim::SimConfig{}.action_scale);
      std::vector<float> d_default(k);
      for (std::size_t i = 0; i < k; ++i) d_default[i] = static_cast<float>(d_sim[static_cast<std::size_t>(map.joint[i])]);
      const char* dkey = j.contains("default_angles") ? "default_angles" : "default_joint_angles";
      const std::vector<float> d_pol = json_per_joint(j, dkey, map.joint, 0.0f, &d_default, side);
      const std::vector<float> s_pol = json_per_joint(j, "action_scale", map.joint, s_sim, nullptr, side);
      check_per_joint(d_pol, dkey, -kMaxJointAngle, kMaxJointAngle, side);
      check_per_joint(s_pol, "action_scale", kMinActionScale, kMaxActionScale, side);
      map.offset.resize(k);
      map.gain.resize(k);
      for (std::size_t i = 0; i < k; ++i) {
        map.offset[i] = (d_pol[i] - d_default[i]) / s_sim;
        map.gain[i] = s_pol[i] / s_sim;
      }
      if (j.contains("obs_indices")) {
        const auto& rows = j.at("obs_indices");
        if (!rows.is_array() || rows.empty() || rows.size() > static_cast<std::size_t>(in_dim) * 4)
          throw std::runtime_error("sidecar " + side + ": \"obs_indices\" must be a non-empty array of row indices");
        for (const auto& r : rows) map.obs_rows.push_back(sidecar_int(r, "obs_indices entry", side, 0, in_dim - 1));
      } else if (j.contains("obs") && j.at("obs").is_string() && j.at("obs").get<std::string>() == "joint_subset") {
        map.obs_rows = joint_subset_obs_rows(map.joint);
      }
      if (!map.obs_rows.empty()) in_dim = static_cast<int>(map.obs_rows.size());
      if (j.contains("obs_dim") && (!j.at("obs_dim").is_number_integer() || j.at("obs_dim").dump() != std::to_string(in_dim)))
        throw std::runtime_error("sidecar " + side + ": obs_dim " + j.at("obs_dim").dump() +
                                 " but the evaluator feeds " + std::to_string(in_dim) +
                                 " inputs (set \"obs_indices\" or \"obs\": \"joint_subset\")");
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error("sidecar " + side + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("sidecar " + side + ": " + e.what());
    }
  }

  return out;
}

}  // namespace

std::unique_ptr<Policy> load_torchscript_policy(const std::string& path) {
  require_regular_file(path, "policy file", kPolicyMaxBytes);
  const std::string side = sidecar_path(path);
  verify_policy_checksum(path, side, read_sidecar_json(side));
  torch::jit::Module module;
  try {
    module = torch::jit::load(path);
  } catch (const c10::Error& e) {
    throw std::runtime_error("policy file \"" + path + "\" is not a loadable TorchScript module: " +
                             e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw std::runtime_error("policy file \"" + path + "\" is not a loadable TorchScript module: " + e.what());
  }
  module.eval();
  // Loaded numbers are checked at load: a NaN weight would otherwise blow up every trial.
  for (const auto& p : module.named_parameters(true)) refuse_nonfinite(path, "parameter", p.name, p.value);
  for (const auto& b : module.named_buffers(true)) refuse_nonfinite(path, "buffer", b.name, b.value);
  SidecarFacts facts = read_sidecar(path);
  JointMap map = std::move(facts.map);
  const int in_dim = facts.in_dim;
  const std::string variant = facts.variant;
  const g1sim::GaitClock clock = facts.clock;

  // Probe once so a shape mismatch is reported at load time, not mid-evaluation.
  torch::Tensor probe;
  try {
    torch::NoGradGuard no_grad;
    probe = module.forward({torch::zeros({1, in_dim})}).toTensor();
  } catch (const c10::Error& e) {
    throw std::runtime_error("policy " + path + " fails on an input of shape [1, " + std::to_string(in_dim) +
                             "]: " + e.what_without_backtrace());
  } catch (const std::exception& e) {  // torch::jit::JITException is a std::runtime_error
    throw std::runtime_error("policy " + path + " fails on an input of shape [1, " + std::to_string(in_dim) +
                             "]: " + e.what());
  }
  if (probe.dim() != 2 || probe.size(1) != map.size()) {
    std::ostringstream os;
    os << "policy " << path << ": output shape " << probe.sizes() << " for input [1, " << in_dim << "], expected [1, "
       << map.size() << "]";
    throw std::runtime_error(os.str());
  }
  return std::make_unique<TorchPolicy>(std::move(module), std::move(map), in_dim, path, variant, clock);
}

namespace {

// The exported actor read from its ONNX file (onnx_actor::read_onnx_actor: this exporter's graph only),
// evaluated with Eigen in float: normalize, clamp, ELU MLP — the TorchScript forward's arithmetic.
class OnnxPolicy final : public Policy {
 public:
  OnnxPolicy(const onnx_actor::ActorWeights& a, JointMap map, int in_dim, std::string path, std::string variant,
             g1sim::GaitClock clock)
      : map_(std::move(map)), in_dim_(in_dim), clip_(static_cast<float>(a.obs_clip)), path_(std::move(path)),
        variant_(std::move(variant)), clock_(clock) {
    mean_ = Eigen::Map<const Eigen::VectorXf>(a.obs_mean.data(), a.obs_dim);
    denom_ = Eigen::Map<const Eigen::VectorXf>(a.obs_denom.data(), a.obs_dim);
    for (const auto& L : a.layers) {
      w_.push_back(Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(L.W.data(), L.out, L.in));
      b_.push_back(Eigen::Map<const Eigen::VectorXf>(L.b.data(), L.out));
    }
  }
  [[nodiscard]] std::string label_hint() const override { return variant_; }
  [[nodiscard]] g1sim::GaitClock gait_clock() const override { return clock_; }
  void act(const float* obs, int n, float* actions) override {
    const float* in = obs;
    if (map_.obs_rows.empty() && map_.maps_actions()) {
      buf_.assign(obs, obs + static_cast<std::ptrdiff_t>(n) * obs_dim());
      map_.unmap_previous_actions(buf_.data(), obs_dim(), n);
      in = buf_.data();
    } else if (!map_.obs_rows.empty()) {
      buf_.resize(static_cast<std::size_t>(n) * map_.obs_rows.size());
      map_.gather(obs, obs_dim(), n, buf_.data());
      in = buf_.data();
    }
    Eigen::Map<const Eigen::MatrixXf> x(in, in_dim_, n);
    Eigen::MatrixXf h = ((x.colwise() - mean_).array().colwise() / denom_.array()).cwiseMax(-clip_).cwiseMin(clip_).matrix();
    for (std::size_t l = 0; l < w_.size(); ++l) {
      Eigen::MatrixXf z = w_[l] * h;
      z.colwise() += b_[l];
      if (l + 1 < w_.size()) z = z.unaryExpr([](float v) { return v > 0.0f ? v : std::expm1(v); });
      h.swap(z);
    }
    map_.scatter(h.data(), n, actions);  // K × n column-major = n × K row-major, as TorchPolicy's output
  }
  [[nodiscard]] std::string describe() const override {
    return "ONNX " + path_ + " (" + std::to_string(map_.size()) + " joints, input " + std::to_string(in_dim_) + ")";
  }

 private:
  JointMap map_;
  int in_dim_;
  float clip_;
  std::string path_, variant_;
  g1sim::GaitClock clock_;
  Eigen::VectorXf mean_, denom_;
  std::vector<Eigen::MatrixXf> w_;
  std::vector<Eigen::VectorXf> b_;
  std::vector<float> buf_;
};

}  // namespace

std::unique_ptr<Policy> load_onnx_policy(const std::string& path) {
  require_regular_file(path, "policy file", kPolicyMaxBytes);
  const std::string side = sidecar_path(path);
  verify_policy_checksum(path, side, read_sidecar_json(side), "onnx_fnv1a64", "onnx_bytes");
  const onnx_actor::ActorWeights a = onnx_actor::read_onnx_actor(path);
  SidecarFacts facts = read_sidecar(path);
  if (a.obs_dim != facts.in_dim || a.action_dim != facts.map.size())
    throw std::runtime_error("policy " + path + ": the ONNX actor maps " + std::to_string(a.obs_dim) + " inputs to " +
                             std::to_string(a.action_dim) + " actions; the evaluator feeds " + std::to_string(facts.in_dim) +
                             " and drives " + std::to_string(facts.map.size()) + " joints");
  return std::make_unique<OnnxPolicy>(a, std::move(facts.map), facts.in_dim, path, facts.variant, facts.clock);
}

std::unique_ptr<Policy> make_policy(const PolicySpec& spec) {
  if (spec.source == "zero") return make_zero_policy();
  if (spec.source == "untrained") return make_untrained_policy(20240613u);
  if (fs::path(spec.source).extension() == ".onnx") return load_onnx_policy(spec.source);
  return load_torchscript_policy(spec.source);
}

}  // namespace unirelo::eval
