// model.cpp — URDF (urdfdom) → ModelDesc: merges fixed children into their parents (mass, inertia,
// collision shapes) and keeps massless fixed children as named frames.
#include "model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace g1sim::detail {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("g1sim: model '" + path + "': " + what);
}

// Captures urdfdom's console_bridge messages so a parse failure can name the element.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond qr(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  X.linear() = qr.normalized().toRotationMatrix();
  return X;
}

bool finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

// Adds a body's inertial (mass m2, com c2 and inertia I2 in frame X_AB relative to the accumulator's
// frame A) to an accumulator.
void merge_inertial(BodyDesc& acc, double m2, const Eigen::Vector3d& c2_B, const Eigen::Matrix3d& I2_B,
                    const Eigen::Isometry3d& X_AB) {
  if (m2 <= 0) return;
  const Eigen::Vector3d c2 = X_AB * c2_B;
  const Eigen::Matrix3d I2 = X_AB.linear() * I2_B * X_AB.linear().transpose();
  const double m1 = acc.mass, m = m1 + m2;
  const Eigen::Vector3d c = (m1 * acc.com + m2 * c2) / m;
  auto shift = [&](const Eigen::Matrix3d& I, double mi, const Eigen::Vector3d& ci) {
    const Eigen::Vector3d d = ci - c;
    return Eigen::Matrix3d(I + mi * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  acc.inertia = shift(acc.inertia, m1, acc.com) + shift(I2, m2, c2);
  acc.com = c;
  acc.mass = m;
}

void add_link_content(const std::string& path, const urdf::Link& link, BodyDesc& body,
                      const Eigen::Isometry3d& X_BL) {
  if (link.inertial) {
    const auto& in = *link.inertial;
    if (!(in.mass >= 0) || !std::isfinite(in.mass))
      fail(path, "link '" + link.name + "': <mass value> must be finite and >= 0, got " + std::to_string(in.mass));
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!I.allFinite()) fail(path, "link '" + link.name + "': <inertia> has non-finite entries");
    if (in.mass > 0) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
      if (es.eigenvalues().minCoeff() <= 0)
        fail(path, "link '" + link.name + "': <inertia> is not positive definite");
    }
    const Eigen::Isometry3d X_LI = to_iso(in.origin);
    merge_inertial(body, in.mass, (X_BL * X_LI).translation(),
                   (X_BL * X_LI).linear() * I * (X_BL * X_LI).linear().transpose(), Eigen::Isometry3d::Identity());
  }
  for (const auto& col : link.collision_array) {
    if (!col || !col->geometry) fail(path, "link '" + link.name + "': <collision> without <geometry>");
    ShapeDesc s;
    s.X_LS = X_BL * to_iso(col->origin);
    if (!finite(s.X_LS)) fail(path, "link '" + link.name + "': <collision><origin> is not finite");
    switch (col->geometry->type) {
      case urdf::Geometry::SPHERE: {
        const auto& g = static_cast<const urdf::Sphere&>(*col->geometry);
        if (!(g.radius > 0)) fail(path, "link '" + link.name + "': <sphere radius> must be > 0");
        s.kind = ShapeDesc::Kind::kSphere;
        s.dims = Eigen::Vector3d(g.radius, 0, 0);
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& g = static_cast<const urdf::Box&>(*col->geometry);
        if (!(g.dim.x > 0 && g.dim.y > 0 && g.dim.z > 0))
          fail(path, "link '" + link.name + "': <box size> must be > 0");
        s.kind = ShapeDesc::Kind::kBox;
        s.dims = 0.5 * Eigen::Vector3d(g.dim.x, g.dim.y, g.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {  // simulated as a capsule; `length` is the straight part
        const auto& g = static_cast<const urdf::Cylinder&>(*col->geometry);
        if (!(g.radius > 0 && g.length >= 0))
          fail(path, "link '" + link.name + "': <cylinder radius/length> must be > 0");
        s.kind = ShapeDesc::Kind::kCapsule;
        s.dims = Eigen::Vector3d(g.radius, 0.5 * g.length, 0);
        break;
      }
      default:
        fail(path, "link '" + link.name + "': <collision> geometry must be sphere, box or cylinder (meshes are not supported)");
    }
    body.shapes.push_back(s);
  }
}

}  // namespace

int ModelDesc::body_index(const std::string& name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].name == name) return static_cast<int>(i);
  throw std::runtime_error("g1sim: model has no body '" + name + "'");
}

const FrameDesc& ModelDesc::frame(const std::string& name) const {
  for (const auto& f : frames)
    if (f.name == name) return f;
  throw std::runtime_error("g1sim: model has no frame '" + name + "'");
}

ModelDesc load_model(const std::string& path) {
  // A FIFO would block the open for ever and /dev/zero would never end: regular files only, and
  // no larger than a robot description can be (the G1's URDF is ~60 kB).
  constexpr std::uintmax_t kMaxModelBytes = std::uintmax_t(64) << 20;
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    fail(path, "not a regular file (a directory, FIFO or device); --model takes a URDF file");
  if (const auto size = std::filesystem::file_size(path, ec); !ec && size > kMaxModelBytes)
    fail(path, std::to_string(size) + " bytes, more than the " + std::to_string(kMaxModelBytes) +
                   " a URDF may have here");
  std::ifstream in(path);
  if (!in) fail(path, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();

  urdf::ModelInterfaceSharedPtr urdf_model;
  {
    static std::mutex console_mutex;  // console_bridge's handler is process-global
    std::lock_guard<std::mutex> lock(console_mutex);
    CaptureHandler handler;
    console_bridge::useOutputHandler(&handler);
    urdf_model = urdf::parseURDF(ss.str());
    console_bridge::restorePreviousOutputHandler();
    if (!urdf_model) fail(path, "URDF parse error: " + (handler.messages.empty() ? std::string("unknown") : handler.messages));
  }
  const auto root = urdf_model->getRoot();
  if (!root || root->name != "pelvis")
    fail(path, "root link must be 'pelvis', got '" + (root ? root->name : std::string("<none>")) + "'");

  ModelDesc m;
  m.bodies.resize(kNumJoints + 1);
  m.bodies[0].name = "pelvis";
  std::map<std::string, int> body_of_link{{"pelvis", 0}};
  const auto& names = joint_names();
  for (int j = 0; j < kNumJoints; ++j) {
    const auto joint = urdf_model->getJoint(names[static_cast<std::size_t>(j)]);
    if (!joint) fail(path, std::string("joint '") + names[static_cast<std::size_t>(j)] + "' (motor " + std::to_string(j) + ") is missing");
    const std::string& jn = joint->name;
    if (joint->type != urdf::Joint::REVOLUTE) fail(path, "joint '" + jn + "': type must be revolute");
    if (!joint->limits) fail(path, "joint '" + jn + "': <limit> is missing");
    const auto& lim = *joint->limits;
    if (!(lim.lower < lim.upper)) fail(path, "joint '" + jn + "': <limit lower/upper> must satisfy lower < upper");
    if (!(lim.effort > 0)) fail(path, "joint '" + jn + "': <limit effort> must be > 0");
    if (!(lim.velocity > 0)) fail(path, "joint '" + jn + "': <limit velocity> must be > 0");
    Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) fail(path, "joint '" + jn + "': <axis xyz> must be a non-zero vector");
    auto it = body_of_link.find(joint->parent_link_name);
    if (it == body_of_link.end())
      fail(path, "joint '" + jn + "': parent link '" + joint->parent_link_name +
                     "' is not the pelvis or the child of an earlier joint in motor order");
    BodyDesc& b = m.bodies[static_cast<std::size_t>(j + 1)];
    b.name = joint->child_link_name;
    b.parent = it->second;
    b.joint_name = jn;
    b.X_PL = to_iso(joint->parent_to_joint_origin_transform);
    if (!finite(b.X_PL)) fail(path, "joint '" + jn + "': <origin> is not finite");
    b.axis = axis.normalized();
    b.lower = lim.lower;
    b.upper = lim.upper;
    b.effort = lim.effort;
    b.velocity = lim.velocity;
    body_of_link[b.name] = j + 1;
  }
  // Walk every body's fixed subtree: merge inertials/collisions, record frames.
  for (int bi = 0; bi <= kNumJoints; ++bi) {
    BodyDesc& b = m.bodies[static_cast<std::size_t>(bi)];
    const auto link = urdf_model->getLink(b.name);
    if (!link) fail(path, "link '" + b.name + "' is missing");
    struct Item { urdf::LinkConstSharedPtr link; Eigen::Isometry3d X_BL; };
    std::vector<Item> stack{{link, Eigen::Isometry3d::Identity()}};
    while (!stack.empty()) {
      Item it = stack.back();
      stack.pop_back();
      add_link_content(path, *it.link, b, it.X_BL);
      if (it.link != link && !(it.link->inertial && it.link->inertial->mass > 0))
        m.frames.push_back({it.link->name, bi, it.X_BL.translation()});
      for (const auto& cj : it.link->child_joints) {
        if (cj->type == urdf::Joint::FIXED) {
          const auto child = urdf_model->getLink(cj->child_link_name);
          stack.push_back({child, it.X_BL * to_iso(cj->parent_to_joint_origin_transform)});
        } else if (body_of_link.find(cj->child_link_name) == body_of_link.end()) {
          fail(path, "joint '" + cj->name + "': movable joint not in the G1 motor order");
        }
      }
    }
    if (!(b.mass > 0)) fail(path, "link '" + b.name + "': body has no mass (missing <inertial>)");
    m.total_mass += b.mass;
  }
  return m;
}

}  // namespace g1sim::detail
