// Manifest parsing, reference segments and window sampling.
#include "motion/reference_set.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace motion {

const char* clip_tag_name(ClipTag t) {
  switch (t) {
    case ClipTag::kRecovery: return "recovery";
    case ClipTag::kTransition: return "transition";
    case ClipTag::kLocomotion: return "locomotion";
  }
  return "unknown";
}

ClipTag parse_clip_tag(const std::string& name) {
  if (name == "recovery") return ClipTag::kRecovery;
  if (name == "transition") return ClipTag::kTransition;
  if (name == "locomotion") return ClipTag::kLocomotion;
  throw std::invalid_argument("unknown clip tag '" + name + "' (recovery, transition, locomotion)");
}

const char* amp_branch_name(AmpBranch b) {
  switch (b) {
    case AmpBranch::kFrame: return "frame";
    case AmpBranch::kSeq: return "seq";
    case AmpBranch::kGait: return "gait";
  }
  return "unknown";
}

AmpBranch parse_amp_branch(const std::string& name) {
  if (name == "frame") return AmpBranch::kFrame;
  if (name == "seq") return AmpBranch::kSeq;
  if (name == "gait") return AmpBranch::kGait;
  throw std::invalid_argument("unknown AMP branch '" + name + "' (frame, seq, gait)");
}

namespace {

[[noreturn]] void motion_manifest_error(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

double motion_parse_number(const std::string& path, int line, const std::string& tok, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (tok.empty() || end != tok.c_str() + tok.size() || !std::isfinite(v))
    motion_manifest_error(path, line, std::string("bad ") + what + " '" + tok + "'");
  return v;
}

int motion_parse_int(const std::string& path, int line, const std::string& tok, const char* what) {
  const double v = motion_parse_number(path, line, tok, what);
  if (v != std::floor(v) || std::abs(v) > 1e9) motion_manifest_error(path, line, std::string("bad ") + what + " '" + tok + "'");
  return static_cast<int>(v);
}

std::string motion_fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string motion_resolve(const std::string& dir, const std::string& file) {
  if (file.empty() || file[0] == '/' || dir.empty()) return file;
  return dir + "/" + file;
}

}  // namespace

Manifest load_manifest(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + ": the motion manifest is not a regular file");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the motion manifest");
  return read_manifest(in, path);
}

Manifest read_manifest(std::istream& in, const std::string& path) {
  Manifest m;
  const size_t slash = path.find_last_of('/');
  m.dir = slash == std::string::npos ? "." : path.substr(0, slash);
  std::array<bool, kNumAmpBranches> replaced{};
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.resize(hash);
    std::istringstream ss(raw);
    std::vector<std::string> tok;
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    try {
      if (tok[0] == "clip") {
        if (tok.size() != 4 && tok.size() != 6)
          motion_manifest_error(path, line, "expected: clip <file> <tag> <fps> [<first> <last>]");
        ManifestClip c;
        c.file = tok[1];
        c.tag = parse_clip_tag(tok[2]);
        c.fps = motion_parse_number(path, line, tok[3], "fps");
        if (!(c.fps >= kMinClipFps && c.fps <= kMaxClipFps))
          motion_manifest_error(path, line, "fps " + tok[3] + " outside [" + motion_fmt(kMinClipFps) + ", " +
                                                motion_fmt(kMaxClipFps) + "] Hz");
        if (tok.size() == 6) {
          c.first = motion_parse_int(path, line, tok[4], "first frame");
          c.last = motion_parse_int(path, line, tok[5], "last frame");
          if (c.first < 0 || (c.last >= 0 && c.last < c.first))
            motion_manifest_error(path, line, "bad frame range " + tok[4] + " " + tok[5]);
        }
        m.clips.push_back(c);
      } else if (tok[0] == "branch") {
        if (tok.size() < 4) motion_manifest_error(path, line, "expected: branch <frame|seq|gait> <horizon> <tag>...");
        const int b = static_cast<int>(parse_amp_branch(tok[1]));
        const int h = motion_parse_int(path, line, tok[2], "horizon");
        if (h < 1 || h > kMaxManifestHorizon)
          motion_manifest_error(path, line, "horizon " + tok[2] + " outside [1, " + std::to_string(kMaxManifestHorizon) + "]");
        auto& tags = m.branch_tags[static_cast<size_t>(b)];
        if (!replaced[static_cast<size_t>(b)]) tags.clear();
        replaced[static_cast<size_t>(b)] = true;
        m.horizon[static_cast<size_t>(b)] = h;
        for (size_t i = 3; i < tok.size(); ++i) tags.push_back(parse_clip_tag(tok[i]));
      } else if (tok[0] == "rate") {
        if (tok.size() != 2) motion_manifest_error(path, line, "expected: rate <hz>");
        m.target_fps = motion_parse_number(path, line, tok[1], "rate");
        if (!(m.target_fps >= kMinClipFps && m.target_fps <= kMaxClipFps))
          motion_manifest_error(path, line, "rate " + tok[1] + " outside [" + motion_fmt(kMinClipFps) + ", " +
                                                motion_fmt(kMaxClipFps) + "] Hz");
      } else {
        motion_manifest_error(path, line, "unknown keyword '" + tok[0] + "' (clip, branch, rate)");
      }
    } catch (const std::invalid_argument& e) {
      motion_manifest_error(path, line, e.what());
    }
  }
  if (m.clips.empty()) throw std::runtime_error(path + ": the manifest lists no clip");
  return m;
}

Eigen::MatrixXf clip_observations(const MotionClip& clip, const AmpObservation& obs) {
  Eigen::MatrixXf z(kAmpObsDim, clip.num_frames());
  FkResult ws = obs.kinematics().make_result();
  Eigen::VectorXd q(kNumJoints), qd(kNumJoints);
  for (int k = 0; k < clip.num_frames(); ++k) {
    AmpFrame f;
    f.p_WR = clip.p_WR.col(k);
    f.q_WR = clip.orientation(k);
    f.v_WR = clip.v_WR.col(k);
    f.w_WR = clip.w_WR.col(k);
    q = clip.q.col(k);
    qd = clip.qd.col(k);
    f.q = q.data();
    f.qd = qd.data();
    obs.compute(f, ws, z.col(k).data());
  }
  return z;
}

ReferenceMotionSet::ReferenceMotionSet(const Manifest& manifest, const AmpObservation& obs) : manifest_(manifest) {
  std::map<std::pair<std::string, double>, std::pair<MotionClip, Eigen::MatrixXf>> cache;
  for (const ManifestClip& c : manifest_.clips) {
    const std::string path = motion_resolve(manifest_.dir, c.file);
    auto key = std::make_pair(path, c.fps);
    auto it = cache.find(key);
    if (it == cache.end()) {
      MotionClip clip = load_reference_clip(path, c.fps, manifest_.target_fps);
      Eigen::MatrixXf z = clip_observations(clip, obs);
      it = cache.emplace(key, std::make_pair(std::move(clip), std::move(z))).first;
    }
    const MotionClip& clip = it->second.first;
    const int n_src = static_cast<int>(std::lround(clip.duration() * c.fps)) + 1;
    const int last_src = c.last < 0 ? n_src - 1 : c.last;
    if (c.first >= n_src || last_src >= n_src)
      throw std::runtime_error(path + ": frame range " + std::to_string(c.first) + ".." + std::to_string(c.last) +
                               " outside the clip's " + std::to_string(n_src) + " frames");
    // Target frames whose time lies in [first, last] / fps.
    const double t0 = c.first / c.fps, t1 = last_src / c.fps;
    const int k0 = static_cast<int>(std::ceil(t0 * manifest_.target_fps - 1e-9));
    const int k1 = std::min(clip.num_frames() - 1, static_cast<int>(std::floor(t1 * manifest_.target_fps + 1e-9)));
    if (k1 < k0) throw std::runtime_error(path + ": frame range holds no frame at the target rate");
    ReferenceSegment s;
    s.name = clip.name + "[" + std::to_string(c.first) + ":" + std::to_string(last_src) + "]";
    s.tag = c.tag;
    s.z = it->second.second.middleCols(k0, k1 - k0 + 1);
    segments_.push_back(std::move(s));
  }
}

std::vector<int> ReferenceMotionSet::segments_for(AmpBranch branch) const {
  const auto& tags = manifest_.branch_tags[static_cast<size_t>(branch)];
  std::vector<int> ids;
  for (size_t i = 0; i < segments_.size(); ++i)
    if (std::find(tags.begin(), tags.end(), segments_[i].tag) != tags.end()) ids.push_back(static_cast<int>(i));
  return ids;
}

WindowSampler::WindowSampler(const ReferenceMotionSet& set, std::vector<int> segment_ids, int horizon,
                             std::uint64_t seed)
    : set_(&set), ids_(std::move(segment_ids)), horizon_(horizon), rng_(seed) {
  if (horizon_ < 1) throw std::invalid_argument("motion::WindowSampler: horizon must be >= 1, got " + std::to_string(horizon));
  std::int64_t total = 0;
  for (int id : ids_) {
    if (id < 0 || id >= static_cast<int>(set.segments().size()))
      throw std::invalid_argument("motion::WindowSampler: bad segment id " + std::to_string(id));
    total += std::max(0, set.segments()[static_cast<size_t>(id)].num_frames() - horizon_ + 1);
    cumulative_.push_back(total);
  }
  if (total == 0)
    throw std::invalid_argument("motion::WindowSampler: no segment holds a window of " + std::to_string(horizon_) +
                                " frames (" + std::to_string(ids_.size()) + " segments)");
}

WindowSampler::WindowSampler(const ReferenceMotionSet& set, AmpBranch branch, std::uint64_t seed)
    : WindowSampler(set, set.segments_for(branch), set.manifest().horizon[static_cast<size_t>(branch)], seed) {}

void WindowSampler::sample(int n, float* out, std::vector<std::pair<int, int>>* where) {
  if (where) where->clear();
  std::uniform_int_distribution<std::int64_t> pick(0, num_windows() - 1);
  const Eigen::Index D = kAmpObsDim;
  for (int s = 0; s < n; ++s) {
    const std::int64_t w = pick(rng_);
    const size_t i = static_cast<size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(), w) - cumulative_.begin());
    const std::int64_t before = i == 0 ? 0 : cumulative_[i - 1];
    const int start = static_cast<int>(w - before);
    const ReferenceSegment& seg = set_->segments()[static_cast<size_t>(ids_[i])];
    Eigen::Map<Eigen::MatrixXf>(out + static_cast<std::ptrdiff_t>(s) * D * horizon_, D, horizon_) =
        seg.z.middleCols(start, horizon_);
    if (where) where->emplace_back(ids_[i], start);
  }
}

}  // namespace motion
