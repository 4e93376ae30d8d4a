// LAFAN1-G1 CSV loading, resampling and finite-difference velocities.
#include "motion/clip.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace motion {

void MotionClip::resize(int frames) {
  p_WR.setZero(3, frames);
  quat_WR.setZero(4, frames);
  q.setZero(kNumJoints, frames);
  v_WR.setZero(3, frames);
  w_WR.setZero(3, frames);
  qd.setZero(kNumJoints, frames);
}

namespace {

std::string motion_stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = base.find_last_of('.');
  return dot == std::string::npos ? base : base.substr(0, dot);
}

[[noreturn]] void motion_row_error(const std::string& path, long line, int column, const std::string& what) {
  std::ostringstream os;
  os << path << ":" << line << ": ";
  if (column > 0) os << "column " << column << ": ";
  os << what;
  throw std::runtime_error(os.str());
}

std::string motion_trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

// Rotation vector of a unit quaternion, short arc.
Eigen::Vector3d motion_log(Eigen::Quaterniond dq) {
  if (dq.w() < 0) dq.coeffs() = -dq.coeffs();
  const double s = dq.vec().norm();
  if (s < 1e-12) return 2.0 * dq.vec();  // first order
  const double angle = 2.0 * std::atan2(s, dq.w());
  return (angle / s) * dq.vec();
}

}  // namespace

MotionClip load_lafan_g1_csv(const std::string& path, double fps) {
  if (!(fps > 0)) throw std::invalid_argument("motion::load_lafan_g1_csv: fps must be > 0 for " + path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + (std::filesystem::exists(path, ec) ? ": not a regular file" : ": cannot open"));
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return read_lafan_g1_csv(in, path, fps);
}

MotionClip read_lafan_g1_csv(std::istream& in, const std::string& path, double fps) {
  if (!(fps >= kMinClipFps && fps <= kMaxClipFps))
    throw std::invalid_argument("motion::read_lafan_g1_csv: fps " + std::to_string(fps) + " outside [" +
                                std::to_string(kMinClipFps) + ", " + std::to_string(kMaxClipFps) + "] for " + path);
  std::vector<std::array<double, kCsvColumns>> rows;
  std::string raw;
  long line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string text = motion_trim(raw);
    if (text.empty() || text[0] == '#') continue;
    const int found = 1 + static_cast<int>(std::count(text.begin(), text.end(), ','));
    if (found != kCsvColumns)
      motion_row_error(path, line, 0,
                       "expected " + std::to_string(kCsvColumns) + " columns, found " + std::to_string(found));
    std::array<double, kCsvColumns> row{};
    size_t start = 0;
    for (int col = 1; col <= kCsvColumns; ++col) {
      const size_t comma = text.find(',', start);
      const std::string cell =
          motion_trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      char* end = nullptr;
      const double v = cell.empty() ? 0.0 : std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size())
        motion_row_error(path, line, col, "not a number: '" + cell + "'");
      if (!std::isfinite(v)) motion_row_error(path, line, col, "non-finite value: '" + cell + "'");
      const bool root = col <= 3, joint = col >= 8;
      if ((root && std::abs(v) > kMaxClipRootPosition) || (joint && std::abs(v) > kMaxClipJointAngle)) {
        std::ostringstream os;
        os << (root ? "root position " : "joint angle ") << cell << " outside [-"
           << (root ? kMaxClipRootPosition : kMaxClipJointAngle) << ", " << (root ? kMaxClipRootPosition : kMaxClipJointAngle)
           << (root ? "] m" : "] rad");
        motion_row_error(path, line, col, os.str());
      }
      row[static_cast<size_t>(col - 1)] = v;
      start = comma + 1;
    }
    const double norm = std::sqrt(row[3] * row[3] + row[4] * row[4] + row[5] * row[5] + row[6] * row[6]);
    if (!(std::abs(norm - 1.0) <= kQuatNormTolerance)) {
      std::ostringstream os;
      os << "root quaternion (columns 4-7: " << row[3] << ", " << row[4] << ", " << row[5] << ", " << row[6]
         << ") has norm " << norm << ", not 1 within " << kQuatNormTolerance;
      motion_row_error(path, line, 4, os.str());
    }
    rows.push_back(row);
  }
  if (rows.empty()) throw std::runtime_error(path + ": no data rows");
  if (rows.size() > static_cast<std::size_t>(kMaxClipFrames))
    throw std::runtime_error(path + ": " + std::to_string(rows.size()) + " rows, more than " + std::to_string(kMaxClipFrames));

  MotionClip clip;
  clip.name = motion_stem(path);
  clip.fps = fps;
  clip.resize(static_cast<int>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    const auto& r = rows[k];
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    clip.p_WR.col(c) << r[0], r[1], r[2];
    Eigen::Vector4d quat(r[3], r[4], r[5], r[6]);
    quat.normalize();
    if (k > 0 && quat.dot(clip.quat_WR.col(c - 1)) < 0) quat = -quat;  // sign continuity
    clip.quat_WR.col(c) = quat;
    for (int j = 0; j < kNumJoints; ++j) clip.q(j, c) = r[static_cast<size_t>(7 + j)];
  }
  return clip;
}

void write_lafan_g1_csv(const MotionClip& clip, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  const auto nz = [](double v) {  // rounded to the printed precision, without "-0.000000"
    const double r = std::round(v * 1e6) / 1e6;
    return r == 0.0 ? 0.0 : r;
  };
  if (!f) throw std::runtime_error(path + ": cannot write");
  for (int k = 0; k < clip.num_frames(); ++k) {
    for (int i = 0; i < 3; ++i) std::fprintf(f, "%.6f,", nz(clip.p_WR(i, k)));
    for (int i = 0; i < 4; ++i) std::fprintf(f, "%.6f,", nz(clip.quat_WR(i, k)));
    for (int j = 0; j < kNumJoints; ++j) std::fprintf(f, j + 1 < kNumJoints ? "%.6f," : "%.6f\n", nz(clip.q(j, k)));
  }
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": write failed");
}

MotionClip resample(const MotionClip& in, double out_fps) {
  if (!(out_fps > 0)) throw std::invalid_argument("motion::resample: out_fps must be > 0");
  const int n = in.num_frames();
  if (n == 0) throw std::invalid_argument("motion::resample: empty clip '" + in.name + "'");
  // Small slack so that e.g. 3 s at 30 fps (90 intervals) maps to exactly 150 intervals at 50 Hz.
  const double frames = n == 1 ? 1.0 : std::floor(in.duration() * out_fps + 1e-9) + 1;
  if (!(frames <= kMaxClipFrames))  // also catches NaN/inf before the float-to-int conversion
    throw std::invalid_argument("motion::resample: clip '" + in.name + "' would have " + std::to_string(frames) +
                                " frames at " + std::to_string(out_fps) + " Hz (more than " +
                                std::to_string(kMaxClipFrames) + ")");
  const int m = static_cast<int>(frames);
  MotionClip out;
  out.name = in.name;
  out.fps = out_fps;
  out.resize(m);
  for (int k = 0; k < m; ++k) {
    const double s = n == 1 ? 0.0 : (k / out_fps) * in.fps;  // fractional source index
    int i0 = static_cast<int>(std::floor(s));
    if (i0 >= n - 1) i0 = std::max(0, n - 2);
    const int i1 = std::min(i0 + 1, n - 1);
    const double a = n == 1 ? 0.0 : std::min(1.0, std::max(0.0, s - i0));
    out.p_WR.col(k) = (1 - a) * in.p_WR.col(i0) + a * in.p_WR.col(i1);
    out.q.col(k) = (1 - a) * in.q.col(i0) + a * in.q.col(i1);
    const Eigen::Quaterniond qa = in.orientation(i0), qb = in.orientation(i1);
    Eigen::Quaterniond qk = qa.slerp(a, qb).normalized();
    Eigen::Vector4d c = qk.coeffs();  // (x, y, z, w)
    if (k > 0 && c.dot(out.quat_WR.col(k - 1)) < 0) c = -c;
    out.quat_WR.col(k) = c;
  }
  return out;
}

void finite_difference_velocities(MotionClip& clip) {
  const int n = clip.num_frames();
  clip.v_WR.setZero(3, n);
  clip.w_WR.setZero(3, n);
  clip.qd.setZero(kNumJoints, n);
  if (n < 2) return;
  const double dt = 1.0 / clip.fps;
  for (int k = 0; k < n; ++k) {
    const int a = k == 0 ? 0 : k - 1;
    const int b = k == n - 1 ? n - 1 : k + 1;
    const double span = (b - a) * dt;
    clip.v_WR.col(k) = (clip.p_WR.col(b) - clip.p_WR.col(a)) / span;
    clip.qd.col(k) = (clip.q.col(b) - clip.q.col(a)) / span;
    const Eigen::Quaterniond dq = clip.orientation(b) * clip.orientation(a).conjugate();
    clip.w_WR.col(k) = motion_log(dq) / span;
  }
}

MotionClip load_reference_clip(const std::string& path, double source_fps, double out_fps) {
  MotionClip clip = resample(load_lafan_g1_csv(path, source_fps), out_fps);
  finite_difference_velocities(clip);
  return clip;
}

}  // namespace motion
