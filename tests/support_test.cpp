// Tests for unirelo/support.hpp: tangent frame (Eq. 6 projection) and signed support margin against
// brute force, for any number of corners/sites (both hull paths, bit-identical), and hostile frames.
#include "unirelo/support.hpp"

#include <CGAL/convex_hull_2.h>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <limits>
#include <random>
#include <vector>

namespace {

using unirelo::SupportParams;
using unirelo::SupportResult;
using unirelo::TangentFrame;
using unirelo::Vec2;
using unirelo::Vec3;

template <typename Scalar>
class SupportTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SupportTest, Scalars);

// Eigen's fixed-size default constructor leaves entries uninitialized: zero every buffer explicitly.
template <typename Scalar, std::size_t N>
std::array<Vec3<Scalar>, N> zero_points() {
  std::array<Vec3<Scalar>, N> a;
  for (auto& v : a) v.setZero();
  return a;
}

template <typename Scalar>
Scalar tol() {
  return std::is_same_v<Scalar, float> ? Scalar(2e-5) : Scalar(1e-11);
}

// ---------------------------------------------------------------------------------------------
// Independent brute-force reference for the signed margin, in long double.
// Hull edges: every ordered pair (i, j) of distinct points with all other points on the left of or
// on the line i→j. Inside: origin on the left of or on every such edge. Degenerate (all collinear
// or a single point): −distance to the point set's extent.
struct RefPt {
  long double x, y;
};

long double ref_cross(RefPt o, RefPt a, RefPt b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

long double ref_seg_dist(RefPt p, RefPt a, RefPt b) {
  const long double ex = b.x - a.x, ey = b.y - a.y;
  const long double l2 = ex * ex + ey * ey;
  long double t = l2 > 0 ? ((p.x - a.x) * ex + (p.y - a.y) * ey) / l2 : 0;
  t = std::max<long double>(0, std::min<long double>(1, t));
  const long double dx = a.x + t * ex - p.x, dy = a.y + t * ey - p.y;
  return std::sqrt(dx * dx + dy * dy);
}

// `flat_tol`: relative tolerance on |cross| below which three points count as collinear.
long double ref_margin(const std::vector<RefPt>& pts, RefPt c, long double empty, long double flat_tol, int* hull_edges = nullptr) {
  if (pts.empty()) return empty;
  long double scale = 0;
  for (const auto& p : pts)
    for (const auto& q : pts) scale = std::max(scale, std::hypot(p.x - q.x, p.y - q.y));
  bool degenerate = true;
  for (std::size_t i = 0; i < pts.size() && degenerate; ++i)
    for (std::size_t j = 0; j < pts.size() && degenerate; ++j)
      for (std::size_t k = 0; k < pts.size() && degenerate; ++k)
        if (std::abs(ref_cross(pts[i], pts[j], pts[k])) > flat_tol * scale * scale) degenerate = false;
  if (degenerate) {
    long double d = std::numeric_limits<long double>::infinity();
    for (const auto& p : pts)
      for (const auto& q : pts) d = std::min(d, ref_seg_dist(c, p, q));
    return -d;
  }
  bool inside = true;
  long double d = std::numeric_limits<long double>::infinity();
  int edges = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (pts[i].x == pts[j].x && pts[i].y == pts[j].y) continue;
      bool edge = true;
      for (std::size_t k = 0; k < pts.size() && edge; ++k)
        if (ref_cross(pts[i], pts[j], pts[k]) < -flat_tol * scale * scale) edge = false;
      if (!edge) continue;
      ++edges;
      if (ref_cross(pts[i], pts[j], c) < 0) inside = false;
      d = std::min(d, ref_seg_dist(c, pts[i], pts[j]));
    }
  }
  if (hull_edges != nullptr) *hull_edges = edges;
  return inside ? d : -d;
}

// An orthonormal tangent basis built independently of make_tangent_frame (Gram-Schmidt of a
// random vector), as long double.
struct RefBasis {
  long double a[3], b[3];
};

RefBasis ref_basis(const Eigen::Vector3d& n_unit, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d r;
  do {
    r = Eigen::Vector3d(g(rng), g(rng), g(rng));
    r -= n_unit * n_unit.dot(r);
  } while (r.norm() < 0.3);
  r.normalize();
  const Eigen::Vector3d s = n_unit.cross(r);
  return RefBasis{{r.x(), r.y(), r.z()}, {s.x(), s.y(), s.z()}};
}

template <typename Scalar>
RefPt ref_project(const RefBasis& b, const Vec3<Scalar>& p) {
  const long double x = p.x(), y = p.y(), z = p.z();
  return RefPt{b.a[0] * x + b.a[1] * y + b.a[2] * z, b.b[0] * x + b.b[1] * y + b.b[2] * z};
}

template <typename Scalar>
Vec3<Scalar> random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized().cast<Scalar>();
}

// ---------------------------------------------------------------------------------------------
// Tangent frame.

TYPED_TEST(SupportTest, FrameIsOrthonormalRightHandedAndAlignedWithWorldX) {
  using S = TypeParam;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> logscale(-3.0, 3.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3<S> dir = random_unit<S>(rng);
    const S scale = static_cast<S>(std::pow(10.0, logscale(rng)));
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(Vec3<S>(dir * scale));
    ASSERT_FALSE(f.normal_fallback);
    const S t = tol<S>() * S(10);
    EXPECT_NEAR(f.n.norm(), S(1), t);
    EXPECT_NEAR(f.t1.norm(), S(1), t);
    EXPECT_NEAR(f.t2.norm(), S(1), t);
    EXPECT_NEAR(f.t1.dot(f.t2), S(0), t);
    EXPECT_NEAR(f.t1.dot(f.n), S(0), t);
    EXPECT_NEAR(f.t2.dot(f.n), S(0), t);
    EXPECT_LT((f.t1.cross(f.t2) - f.n).norm(), t);
    EXPECT_LT((f.n - dir).norm(), t);
    // t1 is the normalized projection of world x, or of world y near ±x.
    const Vec3<S> px = Vec3<S>::UnitX() - f.n * f.n.x();
    const Vec3<S> py = Vec3<S>::UnitY() - f.n * f.n.y();
    const Vec3<S> expect = px.squaredNorm() >= S(0.01) ? Vec3<S>(px.normalized()) : Vec3<S>(py.normalized());
    EXPECT_LT((f.t1 - expect).norm(), t);
  }
}

TYPED_TEST(SupportTest, FrameFallbacks) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  for (const Vec3<S>& bad : {Vec3<S>(0, 0, 0), Vec3<S>(nan, 0, 1), Vec3<S>(0, inf, 1), Vec3<S>(-inf, 0, 0),
                             Vec3<S>(S(1e-20), 0, 0)}) {
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(bad);
    EXPECT_TRUE(f.normal_fallback) << bad.transpose();
    EXPECT_EQ(f.n, Vec3<S>::UnitZ());
    EXPECT_EQ(f.t1, Vec3<S>::UnitX());
    EXPECT_EQ(f.t2, Vec3<S>::UnitY());
  }
  // Huge but finite normals are normalized without overflow.
  const TangentFrame<S> h = unirelo::make_tangent_frame<S>(Vec3<S>(0, S(3e37), S(4e37)));
  EXPECT_FALSE(h.normal_fallback);
  EXPECT_LT((h.n - Vec3<S>(0, S(0.6), S(0.8))).norm(), tol<S>());
  // Normal along ±world x: t1 comes from world y.
  for (const S sign : {S(1), S(-1)}) {
    const TangentFrame<S> fx = unirelo::make_tangent_frame<S>(Vec3<S>(sign * S(2), 0, 0));
    EXPECT_FALSE(fx.normal_fallback);
    EXPECT_LT((fx.t1 - Vec3<S>::UnitY()).norm(), tol<S>());
    EXPECT_LT((fx.t1.cross(fx.t2) - fx.n).norm(), tol<S>());
  }
}

TYPED_TEST(SupportTest, ProjectorAndProjection) {
  using S = TypeParam;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 500; ++trial) {
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(random_unit<S>(rng));
    const unirelo::Mat3<S> P = f.projector();
    const S t = tol<S>() * S(50);
    EXPECT_LT((P * f.n).norm(), t);
    EXPECT_LT((P * P - P).norm(), t);
    EXPECT_LT((P * f.t1 - f.t1).norm(), t);
    const Vec3<S> p(static_cast<S>(u(rng)), static_cast<S>(u(rng)), static_cast<S>(u(rng)));
    EXPECT_LT((f.tangent(p) - P * p).norm(), t);
    const Vec2<S> q = unirelo::project(f, p);
    const Vec3<S> back = q.x() * f.t1 + q.y() * f.t2 + f.n.dot(p) * f.n;
    EXPECT_LT((back - p).norm(), t);
  }
}

// ---------------------------------------------------------------------------------------------
// Signed margin against brute force.

TYPED_TEST(SupportTest, MarginMatchesBruteForceOnRandomTiltedSets) {
  using S = TypeParam;
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::uniform_int_distribution<int> count(0, 8);
  std::uniform_int_distribution<int> site_count(0, 16);
  std::bernoulli_distribution coin(0.6);
  std::uniform_int_distribution<int> kind(0, 5);
  SupportParams<S> params;
  int inside_cases = 0, outside_cases = 0, degenerate_cases = 0;
  for (int trial = 0; trial < 8000; ++trial) {
    Vec3<S> n = random_unit<S>(rng);
    if (n.z() < 0) n = -n;
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(n);
    const RefBasis basis = ref_basis(f.n.template cast<double>(), rng);
    const int nc = count(rng);
    const int ns = trial % 3 == 0 ? site_count(rng) : 0;
    auto corners = zero_points<S, 8>();
    std::array<bool, 8> act{};
    auto sites = zero_points<S, 16>();
    std::array<bool, 16> sact{};
    const int k = kind(rng);  // 0-2 general, 3 duplicates, 4 collinear, 5 a single repeated point
    const Eigen::Vector3d base(u(rng), u(rng), u(rng));
    const Eigen::Vector3d dirv = Eigen::Vector3d(u(rng), u(rng), u(rng));
    auto make_point = [&](int i) -> Vec3<S> {
      if (k == 3 && i > 0 && coin(rng)) return corners[static_cast<std::size_t>(std::max(0, i - 1))];
      if (k == 4) return (base + dirv * u(rng)).cast<S>();
      if (k == 5) return base.cast<S>();
      return Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
    };
    std::vector<RefPt> ref;
    for (int i = 0; i < nc; ++i) {
      corners[static_cast<std::size_t>(i)] = make_point(i);
      act[static_cast<std::size_t>(i)] = coin(rng);
      if (act[static_cast<std::size_t>(i)]) ref.push_back(ref_project(basis, corners[static_cast<std::size_t>(i)]));
    }
    for (int j = 0; j < ns; ++j) {
      sites[static_cast<std::size_t>(j)] = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
      sact[static_cast<std::size_t>(j)] = coin(rng);
      if (sact[static_cast<std::size_t>(j)]) ref.push_back(ref_project(basis, sites[static_cast<std::size_t>(j)]));
    }
    const Vec3<S> com = Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), u(rng) + 0.7).cast<S>();
    const SupportResult<S> r =
        unirelo::support_margin(f, corners.data(), act.data(), nc, com, params, sites.data(), sact.data(), ns);
    const long double expect =
        ref_margin(ref, ref_project(basis, com), static_cast<long double>(params.empty_margin), 1e-12L);
    ASSERT_NEAR(static_cast<double>(r.margin), static_cast<double>(expect), static_cast<double>(tol<S>()))
        << "trial " << trial << " kind " << k << " points " << ref.size();
    EXPECT_EQ(r.num_points, static_cast<int>(ref.size()));
    if (ref.empty()) {
      EXPECT_EQ(r.num_hull_vertices, 0);
    }
    if (r.num_hull_vertices < 3) {
      EXPECT_LE(r.margin, S(0));
      EXPECT_FALSE(r.inside);
      ++degenerate_cases;
    } else if (r.inside) {
      EXPECT_GE(r.margin, S(0));
      ++inside_cases;
    } else {
      EXPECT_LE(r.margin, S(0));
      ++outside_cases;
    }
  }
  // The generator must exercise every branch.
  EXPECT_GT(inside_cases, 200);
  EXPECT_GT(outside_cases, 200);
  EXPECT_GT(degenerate_cases, 200);
}

// Flat frame and points on a dyadic grid: every projection is exact, so there are exact duplicates
// and exact collinear triples. Hull size is checked against CGAL::convex_hull_2, the margin against
// brute force with zero collinearity tolerance.
TYPED_TEST(SupportTest, GridSetsMatchCgalHullAndBruteForce) {
  using S = TypeParam;
  std::mt19937 rng(77);
  std::uniform_int_distribution<int> grid(-4, 4);
  std::uniform_int_distribution<int> count(0, 8);
  std::bernoulli_distribution coin(0.7);
  const TangentFrame<S> f = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  int collinear_on_hull = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int nc = count(rng);
    auto corners = zero_points<S, 8>();
    std::array<bool, 8> act{};
    std::vector<RefPt> ref;
    std::vector<CGAL::Epick::Point_2> cg;
    for (int i = 0; i < nc; ++i) {
      corners[static_cast<std::size_t>(i)] = Vec3<S>(S(grid(rng)) / 8, S(grid(rng)) / 8, S(grid(rng)) / 64);
      act[static_cast<std::size_t>(i)] = coin(rng);
      if (act[static_cast<std::size_t>(i)]) {
        ref.push_back(RefPt{corners[static_cast<std::size_t>(i)].x(), corners[static_cast<std::size_t>(i)].y()});
        cg.emplace_back(ref.back().x, ref.back().y);
      }
    }
    const Vec3<S> com(S(grid(rng)) / 16, S(grid(rng)) / 16, S(0.5));
    const SupportResult<S> r = unirelo::support_margin(f, corners, act, nc, com);
    const long double expect = ref_margin(ref, RefPt{com.x(), com.y()}, -1.0L, 0.0L);
    ASSERT_NEAR(static_cast<double>(r.margin), static_cast<double>(expect), static_cast<double>(tol<S>()))
        << "trial " << trial;
    std::vector<CGAL::Epick::Point_2> hull;
    CGAL::convex_hull_2(cg.begin(), cg.end(), std::back_inserter(hull));
    EXPECT_EQ(r.num_hull_vertices, static_cast<int>(hull.size())) << "trial " << trial;
    if (hull.size() >= 3 && ref.size() > hull.size()) ++collinear_on_hull;
    // On the grid the CoM often lies exactly on an edge: margin 0, counted as inside.
    if (r.num_hull_vertices >= 3 && expect == 0.0L) {
      EXPECT_TRUE(r.inside);
    }
  }
  EXPECT_GT(collinear_on_hull, 100);
}

// ---------------------------------------------------------------------------------------------
// Degenerate cases by hand (flat frame; CoM height is irrelevant).

TYPED_TEST(SupportTest, HandCases) {
  using S = TypeParam;
  const TangentFrame<S> f = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  SupportParams<S> params;
  params.empty_margin = S(-0.75);
  auto p = zero_points<S, 8>();
  std::array<bool, 8> a{};
  a.fill(true);

  // Empty: no active point.
  {
    std::array<bool, 8> none{};
    const auto r = unirelo::support_margin(f, p, none, 8, Vec3<S>(0, 0, 1), params);
    EXPECT_EQ(r.margin, S(-0.75));
    EXPECT_EQ(r.num_points, 0);
    EXPECT_EQ(r.num_hull_vertices, 0);
    EXPECT_FALSE(r.inside);
    EXPECT_EQ(unirelo::support_margin(f, p, a, 0, Vec3<S>(0, 0, 1), params).margin, S(-0.75));
    EXPECT_EQ(unirelo::support_margin(f, p, a, -3, Vec3<S>(0, 0, 1), params).margin, S(-0.75));
    EXPECT_EQ(unirelo::support_margin<S>(f, nullptr, nullptr, 4, Vec3<S>(0, 0, 1), params).margin, S(-0.75));
  }
  // One point, and all duplicates: −distance to the point (3-4-5 triangle).
  p[0] = Vec3<S>(S(0.3), S(0.4), S(0));
  {
    const auto r = unirelo::support_margin(f, p, a, 1, Vec3<S>(0, 0, 1), params);
    EXPECT_NEAR(r.margin, S(-0.5), tol<S>());
    EXPECT_EQ(r.num_hull_vertices, 1);
    for (int i = 1; i < 8; ++i) p[static_cast<std::size_t>(i)] = p[0];
    const auto d = unirelo::support_margin(f, p, a, 8, Vec3<S>(0, 0, 1), params);
    EXPECT_NEAR(d.margin, S(-0.5), tol<S>());
    EXPECT_EQ(d.num_points, 8);
    EXPECT_EQ(d.num_hull_vertices, 1);
    EXPECT_FALSE(d.inside);
    // CoM on the point.
    EXPECT_EQ(unirelo::support_margin(f, p, a, 8, Vec3<S>(S(0.3), S(0.4), 2), params).margin, S(0));
  }
  // Collinear: segment from (-1, 0) to (1, 0) with interior points.
  for (int i = 0; i < 8; ++i) p[static_cast<std::size_t>(i)] = Vec3<S>(S(-1) + S(i) * S(2) / 7, 0, 0);
  {
    const auto r = unirelo::support_margin(f, p, a, 8, Vec3<S>(S(0.2), S(0.25), 0), params);
    EXPECT_NEAR(r.margin, S(-0.25), tol<S>());
    EXPECT_EQ(r.num_hull_vertices, 2);
    EXPECT_FALSE(r.inside);
    const auto beyond = unirelo::support_margin(f, p, a, 8, Vec3<S>(S(4), S(4), 0), params);
    EXPECT_NEAR(beyond.margin, S(-5), tol<S>() * 10);  // distance to the end point (1, 0)
    const auto on = unirelo::support_margin(f, p, a, 8, Vec3<S>(S(0.5), 0, S(3)), params);
    EXPECT_EQ(on.margin, S(0));
    EXPECT_FALSE(on.inside);
  }
  // Unit square [0,1]² with a duplicate and an edge midpoint.
  p[0] = {0, 0, 0};
  p[1] = {1, 0, 0};
  p[2] = {1, 1, 0};
  p[3] = {0, 1, 0};
  p[4] = {S(0.5), 0, 0};
  p[5] = {1, 1, 0};
  {
    const auto r = unirelo::support_margin(f, p, a, 6, Vec3<S>(S(0.25), S(0.5), 0), params);
    EXPECT_NEAR(r.margin, S(0.25), tol<S>());
    EXPECT_TRUE(r.inside);
    EXPECT_EQ(r.num_points, 6);
    EXPECT_EQ(r.num_hull_vertices, 4);
    const auto out = unirelo::support_margin(f, p, a, 6, Vec3<S>(S(2), S(2), 0), params);
    EXPECT_NEAR(out.margin, -std::sqrt(S(2)), tol<S>());
    EXPECT_FALSE(out.inside);
    const auto edge = unirelo::support_margin(f, p, a, 6, Vec3<S>(S(0.5), S(1), 0), params);
    EXPECT_EQ(edge.margin, S(0));
    EXPECT_TRUE(edge.inside);
    // Masking a corner out turns the square into a triangle.
    std::array<bool, 8> m = a;
    m[2] = m[5] = false;
    const auto tri = unirelo::support_margin(f, p, m, 6, Vec3<S>(S(0.75), S(0.75), 0), params);
    EXPECT_FALSE(tri.inside);
    EXPECT_NEAR(tri.margin, -std::sqrt(S(2)) / 4, tol<S>());
  }
}

TYPED_TEST(SupportTest, NonFiniteAndHugePointsAreIgnored) {
  using S = TypeParam;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const S huge = std::numeric_limits<S>::max();
  const Vec3<S> bad[] = {Vec3<S>(nan, 0, 0), Vec3<S>(0, inf, 0), Vec3<S>(0, 0, -inf), Vec3<S>(huge, 0, 0),
                         Vec3<S>(S(2e6), 0, 0), Vec3<S>(0, S(-1e30), 0)};
  for (int trial = 0; trial < 500; ++trial) {
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(Vec3<S>(S(u(rng)), S(u(rng)), S(1)));
    auto clean = zero_points<S, 8>();
    auto dirty = zero_points<S, 8>();
    std::array<bool, 8> a{};
    a.fill(true);
    int n_clean = 0;
    for (int i = 0; i < 8; ++i) {
      if (i % 3 == 1) {
        dirty[static_cast<std::size_t>(i)] = bad[(trial + i) % 6];
      } else {
        dirty[static_cast<std::size_t>(i)] = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
        clean[static_cast<std::size_t>(n_clean++)] = dirty[static_cast<std::size_t>(i)];
      }
    }
    const Vec3<S> com = Eigen::Vector3d(u(rng), u(rng), 0.6).cast<S>();
    const auto rc = unirelo::support_margin(f, clean, a, n_clean, com);
    const auto rd = unirelo::support_margin(f, dirty, a, 8, com);
    EXPECT_TRUE(std::isfinite(rd.margin));
    EXPECT_EQ(rd.num_points, n_clean);
    EXPECT_EQ(rd.num_hull_vertices, rc.num_hull_vertices);
    EXPECT_EQ(rd.margin, rc.margin);
  }
  // An invalid CoM gives the documented empty margin.
  const TangentFrame<S> f = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  auto sq = zero_points<S, 8>();
  std::array<bool, 8> a{};
  a.fill(true);
  sq[0] = {0, 0, 0};
  sq[1] = {1, 0, 0};
  sq[2] = {0, 1, 0};
  for (const Vec3<S>& c : bad) {
    const auto r = unirelo::support_margin(f, sq, a, 3, c);
    EXPECT_EQ(r.margin, S(-1));
    EXPECT_EQ(r.num_hull_vertices, 0);
    EXPECT_FALSE(r.inside);
  }
}

TYPED_TEST(SupportTest, MarginIsInvariantToTranslationAndRigidMotionInThePlane) {
  using S = TypeParam;
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::uniform_real_distribution<double> ang(-3.1, 3.1);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3<S> n = Vec3<S>(S(u(rng)), S(u(rng)), S(1)).normalized();
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(n);
    auto p = zero_points<S, 8>();
    auto q = zero_points<S, 8>();
    std::array<bool, 8> a{};
    a.fill(true);
    const Eigen::AngleAxis<S> rot(static_cast<S>(ang(rng)), n);
    const Vec3<S> shift = Eigen::Vector3d(3 * u(rng), 3 * u(rng), 3 * u(rng)).cast<S>();
    for (int i = 0; i < 8; ++i) {
      p[static_cast<std::size_t>(i)] = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
      q[static_cast<std::size_t>(i)] = rot * p[static_cast<std::size_t>(i)] + shift;
    }
    const Vec3<S> c = Eigen::Vector3d(u(rng), u(rng), 0.7).cast<S>();
    const auto r1 = unirelo::support_margin(f, p, a, 8, c);
    const auto r2 = unirelo::support_margin(f, q, a, 8, Vec3<S>(rot * c + shift));
    EXPECT_NEAR(r1.margin, r2.margin, tol<S>() * 20);
    EXPECT_EQ(r1.num_hull_vertices, r2.num_hull_vertices);
  }
}

// Any number of points: simulators report many contacts per foot. Beyond kSupportBufferPoints the
// kernel walks the hull without a buffer; both paths are checked against brute force, including the
// half-plane form of the inside margin, and against each other bit for bit.

// Inside margin as the distance to every half-plane of the hull: min over the hull edges of the
// signed distance of c to the edge line (edges from brute force as in ref_margin).
long double ref_halfplane_margin(const std::vector<RefPt>& pts, RefPt c) {
  long double d = std::numeric_limits<long double>::infinity();
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if (pts[i].x == pts[j].x && pts[i].y == pts[j].y) continue;
      bool edge = true;
      for (std::size_t k = 0; k < pts.size() && edge; ++k)
        if (ref_cross(pts[i], pts[j], pts[k]) < 0) edge = false;
      if (!edge) continue;
      const long double len = std::hypot(pts[j].x - pts[i].x, pts[j].y - pts[i].y);
      d = std::min(d, ref_cross(pts[i], pts[j], c) / len);
    }
  return d;
}

TYPED_TEST(SupportTest, ManyCornersAndSitesMatchBruteForce) {
  using S = TypeParam;
  std::mt19937 rng(909);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::uniform_int_distribution<int> corner_count(9, 64), many_count(130, 190);
  std::uniform_int_distribution<int> site_count(17, 48);
  std::bernoulli_distribution coin(0.6);
  SupportParams<S> params;
  int inside_cases = 0, outside_cases = 0, walked = 0;
  constexpr int kTrials = 400, kWalkTrials = 30;  // the last ones exceed the buffer
  for (int trial = 0; trial < kTrials; ++trial) {
    Vec3<S> n = random_unit<S>(rng);
    if (n.z() < 0) n = -n;
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(n);
    const RefBasis basis = ref_basis(f.n.template cast<double>(), rng);
    const int nc = trial >= kTrials - kWalkTrials ? many_count(rng) : corner_count(rng);
    const int ns = trial % 2 == 0 ? site_count(rng) : 0;
    std::vector<Vec3<S>> corners(static_cast<std::size_t>(nc)), sites(static_cast<std::size_t>(std::max(ns, 1)));
    std::unique_ptr<bool[]> act(new bool[static_cast<std::size_t>(nc)]), sact(new bool[sites.size()]);
    std::vector<RefPt> ref;
    const bool duplicates = trial % 5 == 0;
    for (int i = 0; i < nc; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      corners[ui] = duplicates && i > 0 && coin(rng) ? corners[ui - 1] : Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
      act[ui] = coin(rng);
      if (act[ui]) ref.push_back(ref_project(basis, corners[ui]));
    }
    for (int j = 0; j < ns; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      sites[uj] = Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
      sact[uj] = coin(rng);
      if (sact[uj]) ref.push_back(ref_project(basis, sites[uj]));
    }
    const Vec3<S> com = Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), u(rng) + 0.7).cast<S>();
    const SupportResult<S> r =
        unirelo::support_margin(f, corners.data(), act.get(), nc, com, params, sites.data(), sact.get(), ns);
    const RefPt c = ref_project(basis, com);
    const long double expect = ref_margin(ref, c, static_cast<long double>(params.empty_margin), 1e-12L);
    ASSERT_NEAR(static_cast<double>(r.margin), static_cast<double>(expect), static_cast<double>(tol<S>()))
        << "trial " << trial << " points " << ref.size();
    ASSERT_EQ(r.num_points, static_cast<int>(ref.size())) << trial;  // every active point counts
    walked += nc + ns > unirelo::kSupportBufferPoints ? 1 : 0;
    if (r.inside) {
      ++inside_cases;
      ASSERT_NEAR(static_cast<double>(r.margin), static_cast<double>(ref_halfplane_margin(ref, c)),
                  static_cast<double>(tol<S>()))
          << trial;
    } else {
      ++outside_cases;
    }
  }
  EXPECT_GE(walked, kWalkTrials);
  EXPECT_GT(inside_cases, 100);
  EXPECT_GT(outside_cases, 100);
  // The old capacity clamp (8 corners, 16 sites) would have dropped the last point, which squares the triangle.
  const TangentFrame<S> flat = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  std::vector<Vec3<S>> pts(200, Vec3<S>(0, 0, 0));  // more than kSupportBufferPoints: the walk
  bool all[200];
  for (bool& a : all) a = true;
  pts[1] = {1, 0, 0};
  pts[2] = {0, 1, 0};
  pts[199] = {1, 1, 0};  // squares the triangle: CoM (0.2, 0.7) is now inside with margin 0.2
  const auto sq = unirelo::support_margin(flat, pts.data(), all, 200, Vec3<S>(S(0.2), S(0.7), 0));
  EXPECT_EQ(sq.num_points, 200);
  EXPECT_EQ(sq.num_hull_vertices, 4);
  EXPECT_TRUE(sq.inside);
  EXPECT_NEAR(sq.margin, S(0.2), tol<S>());
  const auto tri = unirelo::support_margin(flat, pts.data(), all, 3, Vec3<S>(S(0.2), S(0.7), 0), params,
                                           pts.data(), all, 200);
  EXPECT_EQ(tri.num_points, 203);
  EXPECT_EQ(tri.num_hull_vertices, 4);
  EXPECT_NEAR(tri.margin, S(0.2), tol<S>());
}

TYPED_TEST(SupportTest, HullWalkEqualsBufferedPathBitForBit) {
  // Up to kSupportBufferPoints points both paths apply; they must agree exactly, also with exact
  // duplicates and collinear points (dyadic grid on a flat frame) and on tilted frames.
  using S = TypeParam;
  std::mt19937 rng(4242);
  std::uniform_int_distribution<int> grid(-3, 3);
  std::uniform_int_distribution<int> count(0, 12);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  std::bernoulli_distribution coin(0.7);
  SupportParams<S> params;
  int shapes[4] = {0, 0, 0, 0};  // hull sizes 0, 1, 2, ≥ 3
  for (int trial = 0; trial < 6000; ++trial) {
    const bool on_grid = trial % 2 == 0;
    const TangentFrame<S> f = unirelo::make_tangent_frame<S>(on_grid ? Vec3<S>::UnitZ() : random_unit<S>(rng));
    const int nc = count(rng), ns = count(rng);
    std::array<Vec3<S>, 12> corners = zero_points<S, 12>(), sites = zero_points<S, 12>();
    std::array<bool, 12> act{}, sact{};
    const int spread = trial % 7;  // 0: everything on one point, 1: on one line
    auto make = [&]() -> Vec3<S> {
      if (spread == 0) return Vec3<S>(S(0.125), S(-0.25), 0);
      if (on_grid) {
        const int g = grid(rng);
        if (spread == 1) return Vec3<S>(S(g) / 8, S(g) / 16, S(grid(rng)) / 64);
        return Vec3<S>(S(g) / 8, S(grid(rng)) / 8, S(grid(rng)) / 64);
      }
      return Eigen::Vector3d(u(rng), u(rng), u(rng)).cast<S>();
    };
    for (int i = 0; i < nc; ++i) {
      corners[static_cast<std::size_t>(i)] = make();
      act[static_cast<std::size_t>(i)] = coin(rng);
    }
    for (int j = 0; j < ns; ++j) {
      sites[static_cast<std::size_t>(j)] = make();
      sact[static_cast<std::size_t>(j)] = coin(rng);
    }
    const Vec3<S> com = on_grid ? Vec3<S>(S(grid(rng)) / 16, S(grid(rng)) / 16, S(0.5))
                                : Vec3<S>(Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.7).cast<S>());
    const auto a = unirelo::detail::support_margin_impl(f, corners.data(), act.data(), nc, com, params, sites.data(),
                                                        sact.data(), ns, false);
    const auto b = unirelo::detail::support_margin_impl(f, corners.data(), act.data(), nc, com, params, sites.data(),
                                                        sact.data(), ns, true);
    ASSERT_EQ(std::memcmp(&a.margin, &b.margin, sizeof a.margin), 0) << trial << ": " << a.margin << " vs " << b.margin;
    ASSERT_EQ(a.num_points, b.num_points) << trial;
    ASSERT_EQ(a.num_hull_vertices, b.num_hull_vertices) << trial;
    ASSERT_EQ(a.inside, b.inside) << trial;
    ++shapes[std::min(a.num_hull_vertices, 3)];
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(shapes[k], 30) << "hull size " << k;
}

TYPED_TEST(SupportTest, ArrayOverloadRejectsMoreCornersThanTheArrayHolds) {
  using S = TypeParam;
  const TangentFrame<S> f = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  auto p = zero_points<S, 8>();
  std::array<bool, 8> a{};
  try {
    (void)unirelo::support_margin(f, p, a, 9, Vec3<S>(0, 0, 1));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("num_points = 9"), std::string::npos) << what;
    EXPECT_NE(what.find("hold 8"), std::string::npos) << what;
  }
  EXPECT_NO_THROW((void)unirelo::support_margin(f, p, a, 8, Vec3<S>(0, 0, 1)));
}

TYPED_TEST(SupportTest, UnusableCallerFrameGivesFiniteMarginAndFlag) {
  // A caller-built frame with NaN used to feed NaN coordinates to CGAL's predicates, whose
  // assertion aborted the process inside this noexcept function.
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  SupportParams<S> params;
  params.empty_margin = S(-0.5);
  std::array<Vec3<S>, 4> p = zero_points<S, 4>();
  p[1] = {1, 0, 0};
  p[2] = {1, 1, 0};
  p[3] = {0, 1, 0};
  const std::array<bool, 4> a{true, true, true, true};
  const Vec3<S> com(S(0.5), S(0.5), S(0.8));
  const TangentFrame<S> good = unirelo::make_tangent_frame<S>(Vec3<S>::UnitZ());
  const auto ok = unirelo::support_margin(good, p, a, 4, com, params);
  EXPECT_FALSE(ok.invalid_frame);
  EXPECT_NEAR(ok.margin, S(0.5), tol<S>());
  for (int which = 0; which < 6; ++which) {
    TangentFrame<S> f = good;
    switch (which) {
      case 0: f.t1.x() = nan; break;
      case 1: f.t2.z() = nan; break;
      case 2: f.t1 = Vec3<S>(inf, 0, 0); break;
      case 3: f.t2 = Vec3<S>(0, -inf, 0); break;
      case 4: f.t1 = Vec3<S>(S(3), 0, 0); break;            // squared norm 9 > kSupportMaxAxisSq
      case 5: f.t2 = Vec3<S>(0, S(1e30), S(1e30)); break;    // would overflow projected coordinates
    }
    for (bool walk : {false, true}) {
      const auto r = unirelo::detail::support_margin_impl(f, p.data(), a.data(), 4, com, params,
                                                          static_cast<const Vec3<S>*>(nullptr), nullptr, 0, walk);
      EXPECT_TRUE(r.invalid_frame) << which;
      EXPECT_EQ(r.margin, S(-0.5)) << which;
      EXPECT_FALSE(r.inside);
      EXPECT_EQ(r.num_hull_vertices, 0);
    }
  }
  // A slightly non-unit but finite frame is still used.
  TangentFrame<S> loose = good;
  loose.t1 *= S(1.01);
  EXPECT_FALSE(unirelo::support_margin(loose, p, a, 4, com, params).invalid_frame);
}

TYPED_TEST(SupportTest, ValidateRejectsBadParams) {
  using S = TypeParam;
  SupportParams<S> p;
  EXPECT_NO_THROW(unirelo::validate(p));
  EXPECT_NO_THROW(p.validate());
  p.empty_margin = S(0.1);
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.empty_margin = -std::numeric_limits<S>::infinity();
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
  p = {};
  p.max_abs_coordinate = 0;
  EXPECT_THROW(unirelo::validate(p), std::invalid_argument);
}

}  // namespace
