// Kinematics of the G1 tree parsed with urdfdom.
#include "motion/kinematics.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace motion {

const std::array<Eigen::Vector3d, 4> kSolePoints_A = {
    Eigen::Vector3d(-0.05, 0.025, -0.03), Eigen::Vector3d(-0.05, -0.025, -0.03),
    Eigen::Vector3d(0.12, 0.03, -0.03), Eigen::Vector3d(0.12, -0.03, -0.03)};

namespace {

Eigen::Isometry3d motion_to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

[[noreturn]] void motion_model_error(const std::string& source, const std::string& what) {
  throw std::runtime_error("motion::Kinematics: " + source + ": " + what);
}

}  // namespace

Kinematics Kinematics::from_urdf_file(const std::string& path, const KinematicsOptions& options) {
  std::ifstream in(path);
  if (!in) motion_model_error(path, "cannot open the URDF file");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_urdf_string(ss.str(), path, options);
}

Kinematics Kinematics::from_urdf_string(const std::string& xml, const std::string& source,
                                        const KinematicsOptions& options) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) motion_model_error(source, "urdfdom could not parse the model");
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) motion_model_error(source, "no root link");

  Kinematics k;
  std::unordered_map<std::string, int> motor_of;
  for (int i = 0; i < kNumJoints; ++i) motor_of[kJointNames[static_cast<size_t>(i)]] = i;
  std::array<bool, kNumJoints> seen{};

  // Breadth-first walk: parents are stored before their children.
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> queue{{root, -1}};
  for (size_t head = 0; head < queue.size(); ++head) {
    const urdf::LinkConstSharedPtr link = queue[head].first;
    Link L;
    L.name = link->name;
    L.parent = queue[head].second;
    if (L.parent >= 0) {
      const urdf::JointConstSharedPtr j = link->parent_joint;
      L.X_PJ = motion_to_iso(j->parent_to_joint_origin_transform);
      const auto it = motor_of.find(j->name);
      if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
        if (it == motor_of.end())
          motion_model_error(source, "revolute joint '" + j->name + "' is not one of the 29 G1 motors");
        L.motor = it->second;
        seen[static_cast<size_t>(L.motor)] = true;
        const Eigen::Vector3d a(j->axis.x, j->axis.y, j->axis.z);
        if (!(a.norm() > 0.5)) motion_model_error(source, "joint '" + j->name + "' has a zero axis");
        L.axis_J = a.normalized();
        if (j->limits) {
          k.q_lower_[static_cast<size_t>(L.motor)] = j->limits->lower;
          k.q_upper_[static_cast<size_t>(L.motor)] = j->limits->upper;
        } else {
          k.q_lower_[static_cast<size_t>(L.motor)] = -M_PI;
          k.q_upper_[static_cast<size_t>(L.motor)] = M_PI;
        }
      } else if (j->type != urdf::Joint::FIXED) {
        motion_model_error(source, "joint '" + j->name + "' has an unsupported type (only revolute and fixed)");
      } else if (it != motor_of.end()) {
        motion_model_error(source, "motor joint '" + j->name + "' is fixed in this URDF");
      }
    }
    if (link->inertial) {
      L.mass = link->inertial->mass;
      const Eigen::Isometry3d X_LI = motion_to_iso(link->inertial->origin);
      L.com_L = X_LI.translation();
    }
    const int index = static_cast<int>(k.links_.size());
    for (const urdf::CollisionSharedPtr& c : link->collision_array) {
      if (!c || !c->geometry) continue;
      Collider col;
      col.link = index;
      col.X_LG = motion_to_iso(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::SPHERE:
          col.type = Collider::Type::kSphere;
          col.size = Eigen::Vector3d(static_cast<const urdf::Sphere&>(*c->geometry).radius, 0, 0);
          break;
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c->geometry);
          col.type = Collider::Type::kBox;
          col.size = 0.5 * Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
          col.type = options.cylinders_are_capsules ? Collider::Type::kCapsule : Collider::Type::kCylinder;
          col.size = Eigen::Vector3d(cy.radius, 0.5 * cy.length, 0);
          break;
        }
        default:
          ++k.skipped_meshes_;
          continue;
      }
      k.colliders_.push_back(col);
    }
    k.total_mass_ += L.mass;
    k.links_.push_back(std::move(L));
    for (const urdf::LinkSharedPtr& child : link->child_links) queue.emplace_back(child, index);
  }
  for (int i = 0; i < kNumJoints; ++i)
    if (!seen[static_cast<size_t>(i)])
      motion_model_error(source, std::string("missing motor joint '") + kJointNames[static_cast<size_t>(i)] + "'");
  k.foot_[0] = k.link_index("left_ankle_roll_link");
  k.foot_[1] = k.link_index("right_ankle_roll_link");
  if (k.foot_[0] < 0 || k.foot_[1] < 0) motion_model_error(source, "missing left/right_ankle_roll_link");
  if (!(k.total_mass_ > 0)) motion_model_error(source, "total mass is not positive");
  return k;
}

int Kinematics::link_index(std::string_view name) const {
  for (size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int Kinematics::require_link(std::string_view name) const {
  const int i = link_index(name);
  if (i < 0) throw std::runtime_error("motion::Kinematics: no link named '" + std::string(name) + "'");
  return i;
}

FkResult Kinematics::make_result() const {
  FkResult r;
  r.X_WL.assign(links_.size(), Eigen::Isometry3d::Identity());
  return r;
}

std::vector<char> Kinematics::ancestor_mask(const std::vector<int>& link_ids) const {
  std::vector<char> m(links_.size(), 0);
  for (int id : link_ids)
    for (int i = id; i >= 0 && !m[static_cast<size_t>(i)]; i = links_[static_cast<size_t>(i)].parent) m[static_cast<size_t>(i)] = 1;
  return m;
}

void Kinematics::forward(const Eigen::Vector3d& p_WR, const Eigen::Quaterniond& q_WR, const double* q,
                         FkResult& out, const std::vector<char>* mask) const {
  if (out.X_WL.size() != links_.size()) out.X_WL.resize(links_.size());
  Eigen::Isometry3d& X_WR = out.X_WL[0];
  X_WR.setIdentity();
  X_WR.linear() = q_WR.normalized().toRotationMatrix();
  X_WR.translation() = p_WR;
  for (size_t i = 1; i < links_.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    const Link& L = links_[i];
    const Eigen::Isometry3d& X_WP = out.X_WL[static_cast<size_t>(L.parent)];
    if (L.motor >= 0) {
      const Eigen::Matrix3d R_JC = Eigen::AngleAxisd(q[L.motor], L.axis_J).toRotationMatrix();
      Eigen::Isometry3d X_JC = Eigen::Isometry3d::Identity();
      X_JC.linear() = R_JC;
      out.X_WL[i] = X_WP * L.X_PJ * X_JC;
    } else {
      out.X_WL[i] = X_WP * L.X_PJ;
    }
  }
}

void Kinematics::sole_points_W(const FkResult& fk, std::array<Eigen::Vector3d, 8>& p_WFc) const {
  for (size_t s = 0; s < 2; ++s)
    for (size_t c = 0; c < 4; ++c) p_WFc[4 * s + c] = point_W(fk, foot_[s], kSolePoints_A[c]);
}

Eigen::Vector3d Kinematics::com_W(const FkResult& fk) const {
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < links_.size(); ++i) acc += links_[i].mass * (fk.X_WL[i] * links_[i].com_L);
  return acc / total_mass_;
}

double Kinematics::lowest_height(const FkResult& fk, const Eigen::Vector3d& n_W, Eigen::Vector3d* p_W_lowest,
                                 const std::vector<char>* links) const {
  const auto included = [&](int link) { return !links || (*links)[static_cast<size_t>(link)] != 0; };
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_p = Eigen::Vector3d::Zero();
  const auto consider = [&](const Eigen::Vector3d& p) {
    const double h = n_W.dot(p);
    if (h < best) {
      best = h;
      best_p = p;
    }
  };
  std::array<Eigen::Vector3d, 8> soles;
  sole_points_W(fk, soles);
  for (size_t i = 0; i < soles.size(); ++i)
    if (included(foot_[i / 4])) consider(soles[i]);
  for (const Collider& c : colliders_) {
    if (!included(c.link)) continue;
    const Eigen::Isometry3d X_WG = fk.X_WL[static_cast<size_t>(c.link)] * c.X_LG;
    const Eigen::Vector3d d_G = -(X_WG.linear().transpose() * n_W);  // search direction in the geometry frame
    Eigen::Vector3d s_G = Eigen::Vector3d::Zero();                    // support point of the primitive along d_G
    switch (c.type) {
      case Collider::Type::kSphere:
        s_G = c.size.x() * d_G;
        break;
      case Collider::Type::kBox:
        for (int a = 0; a < 3; ++a) s_G[a] = d_G[a] >= 0 ? c.size[a] : -c.size[a];
        break;
      case Collider::Type::kCylinder: {
        s_G.z() = d_G.z() >= 0 ? c.size.y() : -c.size.y();
        const double rho = std::hypot(d_G.x(), d_G.y());
        if (rho > 1e-12) {
          s_G.x() = c.size.x() * d_G.x() / rho;
          s_G.y() = c.size.x() * d_G.y() / rho;
        }
        break;
      }
      case Collider::Type::kCapsule: {
        s_G.z() = d_G.z() >= 0 ? c.size.y() : -c.size.y();
        s_G += c.size.x() * d_G;  // d_G is unit (n_W unit, rotation)
        break;
      }
    }
    consider(X_WG * s_G);
  }
  if (p_W_lowest) *p_W_lowest = best_p;
  return best;
}

}  // namespace motion
