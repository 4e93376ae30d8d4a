// Kinematic plausibility checks of reference clips (see motion/clip_check.hpp).
#include "motion/clip_check.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace motion {

namespace {

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

}  // namespace

void convex_hull_2d(const std::vector<Eigen::Vector2d>& points, std::vector<Eigen::Vector2d>& hull) {
  hull.clear();
  std::vector<Eigen::Vector2d> p;
  p.reserve(points.size());
  for (const Eigen::Vector2d& x : points)
    if (x.allFinite()) p.push_back(x);
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 2) {
    hull = p;
    return;
  }
  // Lower then upper chain; a vertex is dropped unless it makes a strict left turn, so collinear
  // points do not become vertices.
  hull.resize(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lo = k + 1; i-- > 0;) {
    while (k >= lo && cross2(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);  // the last vertex repeats the first
}

double signed_hull_distance(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (!p.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const size_t n = hull.size();
  if (n == 0) return std::numeric_limits<double>::infinity();
  if (n == 1) return (hull[0] - p).norm();
  if (n == 2) return segment_distance(hull[0], hull[1], p);
  bool inside = true;
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % n];
    if (cross2(a, b, p) < 0) inside = false;  // right of a CCW edge
    d = std::min(d, segment_distance(a, b, p));
  }
  return inside ? -d : d;
}

void collision_points_W(const Kinematics& kin, const FkResult& fk, std::vector<Eigen::Vector3d>& p_W,
                        std::vector<int>* collider) {
  p_W.clear();
  if (collider) collider->clear();
  const Eigen::Vector3d down_W(0, 0, -1);
  const auto& cs = kin.colliders();
  for (size_t ci = 0; ci < cs.size(); ++ci) {
    const Collider& c = cs[ci];
    const Eigen::Isometry3d X_WG = fk.X_WL[static_cast<size_t>(c.link)] * c.X_LG;
    const Eigen::Vector3d d_G = X_WG.linear().transpose() * down_W;
    const auto add = [&](const Eigen::Vector3d& s_G) {
      p_W.push_back(X_WG * s_G);
      if (collider) collider->push_back(static_cast<int>(ci));
    };
    switch (c.type) {
      case Collider::Type::kSphere:
        add(c.size.x() * d_G);
        break;
      case Collider::Type::kBox:
        for (int corner = 0; corner < 8; ++corner)
          add(Eigen::Vector3d((corner & 1) ? c.size.x() : -c.size.x(), (corner & 2) ? c.size.y() : -c.size.y(),
                              (corner & 4) ? c.size.z() : -c.size.z()));
        break;
      case Collider::Type::kCapsule:
        for (double end : {-1.0, 1.0}) add(Eigen::Vector3d(0, 0, end * c.size.y()) + c.size.x() * d_G);
        break;
      case Collider::Type::kCylinder: {
        const double rho = std::hypot(d_G.x(), d_G.y());
        const Eigen::Vector3d rim = rho > 1e-12 ? Eigen::Vector3d(c.size.x() * d_G.x() / rho, c.size.x() * d_G.y() / rho, 0)
                                                : Eigen::Vector3d::Zero();
        for (double end : {-1.0, 1.0}) add(rim + Eigen::Vector3d(0, 0, end * c.size.y()));
        break;
      }
    }
  }
}

double body_height(const Kinematics& kin, const FkResult& fk, const std::vector<int>& links) {
  std::vector<char> mask(static_cast<size_t>(kin.num_links()), 0);
  bool any = false;
  for (int l : links) mask[static_cast<size_t>(l)] = 1;
  for (const Collider& c : kin.colliders()) any = any || mask[static_cast<size_t>(c.link)];
  if (!any) return std::numeric_limits<double>::infinity();
  return kin.lowest_height(fk, Eigen::Vector3d::UnitZ(), nullptr, &mask);
}

ClipCheck check_clip(const Kinematics& kin, const MotionClip& clip, const ClipCheckParams& params) {
  const int T = clip.num_frames();
  if (T == 0 || !(clip.fps > 0))
    throw std::invalid_argument("motion::check_clip: '" + clip.name + "' is empty or has fps <= 0");
  const int torso = std::max(0, kin.link_index("torso_link"));
  ClipCheck out;
  out.frames.resize(static_cast<size_t>(T));
  std::vector<Eigen::Vector2d> com(static_cast<size_t>(T));
  FkResult fk = kin.make_result();
  std::vector<Eigen::Vector3d> pts;
  std::vector<Eigen::Vector2d> support, hull;
  for (int k = 0; k < T; ++k) {
    FrameCheck& f = out.frames[static_cast<size_t>(k)];
    const Eigen::VectorXd q = clip.q.col(k);
    kin.forward(clip.p_WR.col(k), clip.orientation(k), q.data(), fk);
    f.lowest_z = kin.lowest_height(fk, Eigen::Vector3d::UnitZ());
    f.penetration = std::max(0.0, -f.lowest_z);
    collision_points_W(kin, fk, pts);
    support.clear();
    for (const Eigen::Vector3d& p : pts)
      if (p.z() < params.support_band) support.push_back(p.head<2>());
    f.support_size = static_cast<int>(support.size());
    convex_hull_2d(support, hull);
    com[static_cast<size_t>(k)] = kin.com_W(fk).head<2>();
    f.com_distance = signed_hull_distance(hull, com[static_cast<size_t>(k)]);
    f.chest_down = -fk.X_WL[static_cast<size_t>(torso)].linear()(2, 0);
    for (int j = 0; j < kNumJoints; ++j) {
      const size_t uj = static_cast<size_t>(j);
      f.joint_excess = std::max({f.joint_excess, kin.q_lower()[uj] - q[j], q[j] - kin.q_upper()[uj]});
    }
  }
  for (int k = 0; k < T; ++k) {
    const int a = std::max(0, k - 1), b = std::min(T - 1, k + 1);
    FrameCheck& f = out.frames[static_cast<size_t>(k)];
    f.com_speed = b > a ? (com[static_cast<size_t>(b)] - com[static_cast<size_t>(a)]).norm() * clip.fps / (b - a) : 0.0;
    f.slow = f.com_speed < params.slow_com_speed;
  }
  int outside = 0, outside_slow = 0, outside_slow_tol = 0;
  out.worst_distance = -std::numeric_limits<double>::infinity();
  out.worst_distance_slow = -std::numeric_limits<double>::infinity();
  out.max_float = -std::numeric_limits<double>::infinity();
  for (const FrameCheck& f : out.frames) {
    outside += f.com_distance > 0;
    out.worst_distance = std::max(out.worst_distance, f.com_distance);
    if (f.slow) {
      ++out.slow_frames;
      outside_slow += f.com_distance > 0;
      outside_slow_tol += f.com_distance > params.hull_tolerance;
      out.worst_distance_slow = std::max(out.worst_distance_slow, f.com_distance);
    }
    out.max_penetration = std::max(out.max_penetration, f.penetration);
    out.max_float = std::max(out.max_float, f.lowest_z);
    out.max_chest_down = std::max(out.max_chest_down, f.chest_down);
    out.max_joint_excess = std::max(out.max_joint_excess, f.joint_excess);
  }
  out.frac_outside = static_cast<double>(outside) / T;
  if (out.slow_frames > 0) {
    out.frac_outside_slow = static_cast<double>(outside_slow) / out.slow_frames;
    out.frac_outside_slow_tol = static_cast<double>(outside_slow_tol) / out.slow_frames;
  }
  return out;
}

std::vector<int> body_group_links(const Kinematics& kin, const std::string& group) {
  static const char* const kTable[][2] = {{"left_hand", "left_wrist_yaw_link"},  {"right_hand", "right_wrist_yaw_link"},
                                          {"left_knee", "left_knee_link"},       {"right_knee", "right_knee_link"},
                                          {"left_foot", "left_ankle_roll_link"}, {"right_foot", "right_ankle_roll_link"}};
  for (const auto& row : kTable)
    if (group == row[0]) return {kin.require_link(row[1])};
  throw std::runtime_error("motion::body_group_links: unknown body '" + group + "'");
}

std::vector<KeyPoseProbe> load_key_poses(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<KeyPoseProbe> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    KeyPoseProbe p;
    if (!(ss >> p.clip)) continue;  // blank
    std::string body;
    if (!(ss >> p.frame >> p.pose) || p.frame < 0)
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected '<csv> <frame> <pose> <body>...'");
    while (ss >> body) p.bodies.push_back(body);
    if (p.bodies.empty()) throw std::runtime_error(path + ":" + std::to_string(n) + ": no body listed");
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace motion
