// mjcf.cpp — ModelDesc → MJCF text (see mjcf.hpp).
#include "mjcf.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "g1sim/physics.hpp"

namespace g1sim::detail {

namespace {

// Constraint rows and stack: MuJoCo 2.2 sizes its dense constraint matrices by njmax² and its
// default stack heuristic allocated 28 MB per world (0.13 s to create); a lying G1 makes ~30
// contacts (≤ 4 rows each, pyramidal cones), gravel up to a few hundred. The stack use is checked
// against kMjStack in the tests (mjData::maxuse_stack).
constexpr int kMjStack = 500000;

std::string num(double x) {
  std::ostringstream os;
  os << std::setprecision(17) << x;
  return os.str();
}

std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// MJCF quaternions are (w, x, y, z).
std::string quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string pose_attrs(const Eigen::Isometry3d& X) {
  return "pos=\"" + vec(X.translation()) + "\" quat=\"" + quat(X.linear()) + "\"";
}

void write_geoms(std::ostringstream& os, const BodyDesc& b, const std::string& indent) {
  int k = 0;
  for (const ShapeDesc& s : b.shapes) {
    os << indent << "<geom name=\"" << b.name << "_c" << k++ << "\" ";
    switch (s.kind) {
      case ShapeDesc::Kind::kSphere: os << "type=\"sphere\" size=\"" << num(s.dims.x()) << "\""; break;
      case ShapeDesc::Kind::kBox: os << "type=\"box\" size=\"" << vec(s.dims) << "\""; break;
      case ShapeDesc::Kind::kCapsule:
        os << "type=\"capsule\" size=\"" << num(s.dims.x()) << " " << num(s.dims.y()) << "\"";
        break;
    }
    os << " " << pose_attrs(s.X_LS) << "/>\n";
  }
}

void write_inertial(std::ostringstream& os, const BodyDesc& b, const std::string& indent) {
  const Eigen::Matrix3d& I = b.inertia;
  os << indent << "<inertial pos=\"" << vec(b.com) << "\" mass=\"" << num(b.mass) << "\" fullinertia=\"" << num(I(0, 0))
     << " " << num(I(1, 1)) << " " << num(I(2, 2)) << " " << num(I(0, 1)) << " " << num(I(0, 2)) << " " << num(I(1, 2))
     << "\"/>\n";
}

void write_body(std::ostringstream& os, const ModelDesc& model, const SimConfig& cfg, int bi, int depth,
                const std::vector<std::vector<int>>& children) {
  const BodyDesc& b = model.bodies[static_cast<std::size_t>(bi)];
  const std::string in(static_cast<std::size_t>(2 * depth), ' ');
  if (bi == 0) {
    os << in << "<body name=\"" << b.name << "\" pos=\"0 0 1\">\n";
    os << in << "  <freejoint name=\"root\"/>\n";
  } else {
    const int j = bi - 1;
    os << in << "<body name=\"" << b.name << "\" " << pose_attrs(b.X_PL) << ">\n";
    os << in << "  <joint name=\"" << b.joint_name << "\" type=\"hinge\" axis=\"" << vec(b.axis) << "\" range=\""
       << num(b.lower) << " " << num(b.upper) << "\" limited=\"true\" armature=\"" << num(effective_armature(cfg, j))
       << "\" damping=\"0\" frictionloss=\"0\"/>\n";
  }
  write_inertial(os, b, in + "  ");
  write_geoms(os, b, in + "  ");
  for (int c : children[static_cast<std::size_t>(bi)]) write_body(os, model, cfg, c, depth + 1, children);
  os << in << "</body>\n";
}

}  // namespace

std::string make_g1_mjcf(const ModelDesc& model, const SimConfig& cfg) {
  if (static_cast<int>(model.bodies.size()) != kNumBodies)
    throw std::runtime_error("make_g1_mjcf: the model has " + std::to_string(model.bodies.size()) + " bodies, expected " +
                             std::to_string(kNumBodies));
  std::vector<std::vector<int>> children(model.bodies.size());
  for (std::size_t i = 1; i < model.bodies.size(); ++i) {
    const int p = model.bodies[i].parent;
    if (p < 0 || p >= static_cast<int>(i))
      throw std::runtime_error("make_g1_mjcf: body '" + model.bodies[i].name + "' has parent " + std::to_string(p) +
                               " (parents must precede their children)");
    children[static_cast<std::size_t>(p)].push_back(static_cast<int>(i));
  }
  const double A = cfg.dr.gravel_amplitude;
  const double radius = 0.5 * (TerrainGeometry::kGridN - 1) * TerrainGeometry::kCell;
  std::ostringstream os;
  os << "<mujoco model=\"g1_29dof\">\n"
     << "  <!-- written by unirelo's make_g1_mjcf from the G1 URDF; do not edit, regenerate -->\n"
     << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n"
     << "  <option timestep=\"" << num(cfg.dt) << "\" gravity=\"0 0 -9.81\" integrator=\"Euler\" cone=\"pyramidal\" jacobian=\"sparse\"/>\n"
     << "  <size nconmax=\"300\" njmax=\"800\" nstack=\"" << kMjStack << "\"/>\n"
     // Robot geoms: contype 1, conaffinity 0 (they never collide with each other); terrain geoms the
     // reverse. Terrain priority 1: a contact takes the terrain's friction, as Bullet's product
     // μ_terrain · 1 does. condim 3: sliding friction only, no torsional or rolling friction.
     << "  <default>\n"
     << "    <geom contype=\"1\" conaffinity=\"0\" condim=\"3\" friction=\"1 0 0\" margin=\"" << num(kContactDistance)
     << "\" gap=\"" << num(kContactDistance) << "\"/>\n"
     << "  </default>\n"
     << "  <asset>\n"
     << "    <hfield name=\"" << kMjHfieldAsset << "\" nrow=\"" << TerrainGeometry::kGridN << "\" ncol=\""
     << TerrainGeometry::kGridN << "\" size=\"" << num(radius) << " " << num(radius) << " " << num(2 * std::max(A, 1e-6))
     << " 0.1\"/>\n"
     << "  </asset>\n"
     << "  <worldbody>\n"
     << "    <geom name=\"" << kMjPlaneGeom << "\" type=\"plane\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\" priority=\"1\"/>\n"
     // The heightfield is turned 90° about z so that MuJoCo's split of each cell into two triangles
     // (diagonal from (c, r) to (c+1, r+1) in its grid) falls on TerrainGeometry's (Bullet's)
     // diagonal from (i, j+1) to (i+1, j); mujoco_physics.cpp fills the rows accordingly.
     // MuJoCo 2.2 raises every heightfield vertex by the contact margin for its collision test
     // (prisms are inflated, planes are not): the geom sits one margin lower so the robot rests on
     // the gravel as on the plane (parity_test measures the offset).
     << "    <geom name=\"" << kMjHfieldGeom << "\" type=\"hfield\" hfield=\"" << kMjHfieldAsset << "\" pos=\"0 0 "
     << num(-A - kContactDistance)
     << "\" quat=\"" << quat(Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix())
     << "\" contype=\"0\" conaffinity=\"0\" priority=\"1\"/>\n"
     << "    <geom name=\"" << kMjApronGeom << "\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 "
     << num(-A - TerrainGeometry::kApronDrop) << "\" contype=\"0\" conaffinity=\"0\" priority=\"1\"/>\n";
  write_body(os, model, cfg, 0, 2, children);
  os << "  </worldbody>\n</mujoco>\n";
  return os.str();
}

}  // namespace g1sim::detail
