// triangle_contact_test.cpp — the exact primitive–triangle contacts of the analytic gravel collision
// (triangle_contact.hpp) against brute force (dense sampling, exact point–box distances, penetration
// as the minimum over many directions), their properties (pushing a primitive out along the normal by
// the depth makes it touch, witness points on the surfaces, vertex-order invariance), hostile input,
// and the GravelFieldShape grid against Bullet's own getVertex.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "bt_eigen.hpp"
#include "gravel_collision.hpp"
#include "triangle_contact.hpp"

namespace {

using namespace g1sim::detail;
using Eigen::Vector3d;

Triangle random_triangle(std::mt19937_64& rng, double scale = 0.08) {
  std::uniform_real_distribution<double> U(-1, 1);
  Triangle t;
  for (auto& v : t.v) v = Vector3d(U(rng), U(rng), 0.3 * U(rng)) * scale;
  return t;
}

// Points of the triangle on a barycentric grid (m + 1)(m + 2)/2.
std::vector<Vector3d> sample_triangle(const Triangle& t, int m) {
  std::vector<Vector3d> p;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; i + j <= m; ++j) {
      const double u = double(i) / m, v = double(j) / m;
      p.push_back(t.v[0] + u * (t.v[1] - t.v[0]) + v * (t.v[2] - t.v[0]));
    }
  return p;
}

// Exact distance from p to a box (0 inside) and the signed distance (< 0 inside).
double box_signed_distance(const BoxGeom& b, const Vector3d& p) {
  const Vector3d q = (b.R.transpose() * (p - b.center)).cwiseAbs() - b.half;
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0 ? outside : q.maxCoeff();
}

BoxGeom random_box(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1), S(0.01, 0.12);
  BoxGeom b;
  b.R = Eigen::Quaterniond(Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
  b.half = Vector3d(S(rng), S(rng), S(rng));
  b.center = Vector3d(U(rng), U(rng), U(rng)) * 0.05;
  return b;
}

// Support of the box / triangle in direction u.
double box_support(const BoxGeom& b, const Vector3d& u) {
  return b.center.dot(u) + (b.half.array() * (b.R.transpose() * u).array().abs()).sum();
}
double tri_support(const Triangle& t, const Vector3d& u) {
  return std::max({t.v[0].dot(u), t.v[1].dot(u), t.v[2].dot(u)});
}

// Penetration depth of box and triangle by brute force: min over directions u of the translation
// along u that separates them, h_T(u) + h_B(−u); a Fibonacci sphere, then two local refinements.
double brute_penetration(const BoxGeom& b, const Triangle& t) {
  auto f = [&](const Vector3d& u) { return tri_support(t, u) + box_support(b, -u); };
  double best = std::numeric_limits<double>::infinity();
  Vector3d best_u = Vector3d::UnitZ();
  const int N = 40000;
  for (int i = 0; i < N; ++i) {
    const double z = 1 - 2 * (i + 0.5) / N, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
    const Vector3d u(r * std::cos(phi), r * std::sin(phi), z);
    const double v = f(u);
    if (v < best) {
      best = v;
      best_u = u;
    }
  }
  std::mt19937_64 rng(5);
  std::normal_distribution<double> G(0, 1);
  for (double spread : {0.03, 0.003, 0.0003, 0.00003})
    for (int i = 0; i < 6000; ++i) {
      const Vector3d u = (best_u + spread * Vector3d(G(rng), G(rng), G(rng))).normalized();
      const double v = f(u);
      if (v < best) {
        best = v;
        best_u = u;
      }
    }
  return best;
}

TEST(TriangleContact, ClosestOnTriangleMatchesDenseSampling) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-0.15, 0.15);
  for (int k = 0; k < 40; ++k) {
    const Triangle t = random_triangle(rng);
    const Vector3d p(U(rng), U(rng), U(rng));
    const Vector3d q = closest_on_triangle(p, t);
    double brute = std::numeric_limits<double>::infinity();
    for (const Vector3d& s : sample_triangle(t, 300)) brute = std::min(brute, (p - s).norm());
    const double d = (p - q).norm();
    EXPECT_LE(d, brute + 1e-12) << k;
    EXPECT_GE(d, brute - 1e-3) << k;  // grid spacing ≤ 0.16 m / 300
    // q is in the triangle: its own closest point.
    EXPECT_LT((closest_on_triangle(q, t) - q).norm(), 1e-12) << k;
  }
}

TEST(TriangleContact, ClosestSegmentsMatchDenseSampling) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> U(-0.1, 0.1);
  for (int k = 0; k < 40; ++k) {
    Vector3d p0(U(rng), U(rng), U(rng)), p1(U(rng), U(rng), U(rng)), q0(U(rng), U(rng), U(rng)), q1(U(rng), U(rng), U(rng));
    if (k % 5 == 0) q1 = q0 + (p1 - p0);  // parallel
    if (k % 7 == 0) p1 = p0;              // a point
    Vector3d a, b;
    const double d = std::sqrt(closest_segments(p0, p1, q0, q1, a, b));
    EXPECT_NEAR((a - b).norm(), d, 1e-15);
    double brute = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 1000; ++i)
      for (int j = 0; j <= 1000; j += 1) {
        const Vector3d x = p0 + (i / 1000.0) * (p1 - p0), y = q0 + (j / 1000.0) * (q1 - q0);
        brute = std::min(brute, (x - y).norm());
      }
    EXPECT_LE(d, brute + 1e-12) << k;
    EXPECT_GE(d, brute - 4e-4) << k;
    // The points are on their segments.
    EXPECT_LT((closest_on_segment(a, p0, p1) - a).norm(), 1e-12);
    EXPECT_LT((closest_on_segment(b, q0, q1) - b).norm(), 1e-12);
  }
}

TEST(TriangleContact, CapsuleAndSphereAgainstBruteForce) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> U(-1, 1);
  int hits = 0, pen = 0;
  for (int k = 0; k < 60; ++k) {
    const Triangle t = random_triangle(rng);
    const Vector3d c(U(rng) * 0.08, U(rng) * 0.08, U(rng) * 0.06);
    const Vector3d axis = Vector3d(U(rng), U(rng), U(rng)).normalized() * (k % 3 == 0 ? 0.0 : 0.06);
    const Vector3d a = c - axis, b = c + axis;
    const double r = 0.015 + 0.03 * std::abs(U(rng)), thr = 0.01;
    // Brute force: the segment's samples against the triangle's samples.
    const std::vector<Vector3d> ts = sample_triangle(t, 120);
    double core = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 120; ++i) {
      const Vector3d x = a + (i / 120.0) * (b - a);
      for (const Vector3d& y : ts) core = std::min(core, (x - y).norm());
    }
    TriangleContact out;
    const bool hit = capsule_triangle(a, b, r, t, thr, out);
    if (core - r > thr + 2e-3) {
      EXPECT_FALSE(hit) << k;
      continue;
    }
    if (core < 2e-3) continue;  // pierced or nearly: checked by the push-out property below
    if (core - r < thr - 2e-3) {
      ASSERT_TRUE(hit) << k;
    }
    if (!hit) continue;
    ++hits;
    pen += out.distance < 0;
    EXPECT_NEAR(out.distance, core - r, 2e-3) << k;
    EXPECT_LE(out.distance, core - r + 1e-12) << k;
    EXPECT_NEAR(out.n_T.norm(), 1.0, 1e-12);
    EXPECT_LT((closest_on_triangle(out.p_TB, t) - out.p_TB).norm(), 1e-12) << k;  // on the triangle
    const Vector3d p_A = out.p_TB + out.distance * out.n_T;                     // on the capsule
    EXPECT_NEAR((p_A - closest_on_segment(p_A, a, b)).norm(), r, 1e-9) << k;
  }
  EXPECT_GT(hits, 10);
  EXPECT_GT(pen, 3);
}

TEST(TriangleContact, CapsulePushedOutAlongTheNormalTouches) {
  // Every contact, piercing ones included: moving the capsule by −distance along n leaves it touching
  // (distance ≈ 0), moving it 1 mm further leaves a 1 mm gap.
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> U(-1, 1);
  int pierced = 0, n_cases = 0;
  for (int k = 0; k < 300; ++k) {
    const Triangle t = random_triangle(rng);
    const Vector3d c(U(rng) * 0.03, U(rng) * 0.03, U(rng) * 0.02);
    const Vector3d axis = Vector3d(U(rng), U(rng), U(rng)).normalized() * 0.05;
    const double r = 0.02;
    TriangleContact out;
    if (!capsule_triangle(c - axis, c + axis, r, t, 0.005, out) || out.distance > 0) continue;
    ++n_cases;
    Vector3d ps, pt;
    pierced += closest_segment_triangle(c - axis, c + axis, t, ps, pt) == 0.0;
    const Vector3d shift = -out.distance * out.n_T;
    TriangleContact after;
    ASSERT_TRUE(capsule_triangle(c - axis + shift, c + axis + shift, r, t, 0.005, after)) << k;
    EXPECT_NEAR(after.distance, 0.0, 1e-9) << k;
    const Vector3d more = shift + 0.001 * out.n_T;
    ASSERT_TRUE(capsule_triangle(c - axis + more, c + axis + more, r, t, 0.005, after)) << k;
    EXPECT_NEAR(after.distance, 0.001, 1e-9) << k;
  }
  EXPECT_GT(n_cases, 50);
  EXPECT_GT(pierced, 5);
}

TEST(TriangleContact, BoxSeparatedDistanceMatchesExactPointBoxMinimum) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> U(-1, 1);
  int checked = 0;
  for (int k = 0; k < 400 && checked < 40; ++k) {
    const Triangle t = random_triangle(rng, 0.1);
    const BoxGeom b = random_box(rng);
    TriangleContact out;
    const bool hit = box_triangle(b, t, 0.02, out);
    // Reference: min over dense triangle samples of the exact point–box distance.
    double brute = std::numeric_limits<double>::infinity();
    for (const Vector3d& s : sample_triangle(t, 200)) brute = std::min(brute, std::max(0.0, box_signed_distance(b, s)));
    if (brute < 1e-3) continue;  // overlapping: the next test
    if (brute > 0.02 + 2e-3) {
      EXPECT_FALSE(hit) << k;
      continue;
    }
    if (brute > 0.02 - 2e-3) continue;  // too close to the threshold to call
    ASSERT_TRUE(hit) << k;
    ++checked;
    EXPECT_LE(out.distance, brute + 1e-12) << k;
    EXPECT_GE(out.distance, brute - 1.5e-3) << k;  // sampling spacing ≤ 0.2 m / 200 · √2
    EXPECT_LT((closest_on_triangle(out.p_TB, t) - out.p_TB).norm(), 1e-12) << k;
    EXPECT_NEAR(box_signed_distance(b, out.p_TB + out.distance * out.n_T), 0.0, 1e-12) << k;
  }
  EXPECT_GE(checked, 20);
}

TEST(TriangleContact, BoxPenetrationIsTheMinimumTranslation) {
  std::mt19937_64 rng(16);
  int checked = 0;
  for (int k = 0; k < 400 && checked < 25; ++k) {
    const Triangle t = random_triangle(rng, 0.1);
    const BoxGeom b = random_box(rng);
    TriangleContact out;
    if (!box_triangle(b, t, 0.005, out) || out.distance >= 0) continue;
    ++checked;
    const double brute = brute_penetration(b, t);
    EXPECT_NEAR(-out.distance, brute, 1e-6) << k;
    EXPECT_LE(-out.distance, brute + 1e-12) << k;
    EXPECT_LT((closest_on_triangle(out.p_TB, t) - out.p_TB).norm(), 1e-9) << k;
    // Pushed out by the depth along n the box touches; 1 mm further it is 1 mm away.
    BoxGeom moved = b;
    moved.center += -out.distance * out.n_T;
    TriangleContact after;
    ASSERT_TRUE(box_triangle(moved, t, 0.005, after)) << k;
    EXPECT_NEAR(after.distance, 0.0, 1e-9) << k;
    moved.center += 0.001 * out.n_T;
    ASSERT_TRUE(box_triangle(moved, t, 0.005, after)) << k;
    EXPECT_NEAR(after.distance, 0.001, 1e-9) << k;
  }
  EXPECT_GE(checked, 20);
}

TEST(TriangleContact, VertexOrderDoesNotMatter) {
  std::mt19937_64 rng(17);
  for (int k = 0; k < 100; ++k) {
    const Triangle t = random_triangle(rng, 0.1);
    const Triangle f{{t.v[2], t.v[1], t.v[0]}};
    const BoxGeom b = random_box(rng);
    TriangleContact o1, o2;
    const bool h1 = box_triangle(b, t, 0.01, o1), h2 = box_triangle(b, f, 0.01, o2);
    ASSERT_EQ(h1, h2) << k;
    if (h1) {
      EXPECT_NEAR(o1.distance, o2.distance, 1e-12) << k;
    }
    const Vector3d a = b.center, e = b.center + b.R.col(0) * 0.05;
    const bool c1 = capsule_triangle(a, e, 0.02, t, 0.01, o1), c2 = capsule_triangle(a, e, 0.02, f, 0.01, o2);
    ASSERT_EQ(c1, c2) << k;
    if (c1) {
      EXPECT_NEAR(o1.distance, o2.distance, 1e-12) << k;
    }
  }
}

TEST(TriangleContact, HandComputedCases) {
  // Unit right triangle in z = 0.
  const Triangle t{{Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)}};
  TriangleContact out;
  // Sphere 0.1 above the face, radius 0.15: 5 cm deep, normal +z, contact under the centre.
  ASSERT_TRUE(capsule_triangle(Vector3d(0.2, 0.2, 0.1), Vector3d(0.2, 0.2, 0.1), 0.15, t, 0.01, out));
  EXPECT_NEAR(out.distance, -0.05, 1e-15);
  EXPECT_LT((out.n_T - Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((out.p_TB - Vector3d(0.2, 0.2, 0)).norm(), 1e-15);
  // Below the face the two-sided triangle pushes down.
  ASSERT_TRUE(capsule_triangle(Vector3d(0.2, 0.2, -0.1), Vector3d(0.2, 0.2, -0.1), 0.15, t, 0.01, out));
  EXPECT_LT((out.n_T + Vector3d::UnitZ()).norm(), 1e-15);
  // Beside the hypotenuse: the closest point is on it, distance |(1,1,0)/√2 · p − 1/√2| − r.
  const Vector3d p(0.7, 0.7, 0);
  ASSERT_TRUE(capsule_triangle(p, p, 0.3, t, 0.01, out));
  EXPECT_NEAR(out.distance, (1.4 - 1) / std::sqrt(2.0) - 0.3, 1e-15);
  EXPECT_LT((out.p_TB - Vector3d(0.5, 0.5, 0)).norm(), 1e-15);
  // A horizontal capsule lying 1 cm into the face.
  ASSERT_TRUE(capsule_triangle(Vector3d(0.1, 0.1, 0.02), Vector3d(0.5, 0.1, 0.02), 0.03, t, 0.01, out));
  EXPECT_NEAR(out.distance, -0.01, 1e-15);
  // Just beyond the threshold: nothing.
  EXPECT_FALSE(capsule_triangle(Vector3d(0.2, 0.2, 0.3), Vector3d(0.2, 0.2, 0.3), 0.1, t, 0.1999 - 0.1 - 1e-9, out));
  // An axis-aligned box resting 2 mm into the face, and one 3 mm above it.
  BoxGeom b;
  b.half = Vector3d(0.1, 0.1, 0.05);
  b.center = Vector3d(0.3, 0.3, 0.048);
  ASSERT_TRUE(box_triangle(b, t, 0.01, out));
  EXPECT_NEAR(out.distance, -0.002, 1e-15);
  EXPECT_LT((out.n_T - Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR(out.p_TB.z(), 0.0, 1e-15);
  b.center.z() = 0.053;
  ASSERT_TRUE(box_triangle(b, t, 0.01, out));
  EXPECT_NEAR(out.distance, 0.003, 1e-15);
  b.center.z() = 0.07;
  EXPECT_FALSE(box_triangle(b, t, 0.01, out));
  // A box corner 1 cm from the triangle's vertex (1, 0, 0) along +x: vertex–face distance.
  b.center = Vector3d(1.11, 0, 0);
  b.R.setIdentity();
  ASSERT_TRUE(box_triangle(b, t, 0.02, out));
  EXPECT_NEAR(out.distance, 0.01, 1e-15);
  EXPECT_LT((out.p_TB - Vector3d(1, 0, 0)).norm(), 1e-15);
}

TEST(TriangleContact, HostileInputGivesNoContact) {
  const Triangle t{{Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)}};
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  TriangleContact out;
  EXPECT_FALSE(capsule_triangle(Vector3d(nan, 0, 0), Vector3d(0, 0, 0), 0.1, t, 0.01, out));
  EXPECT_FALSE(capsule_triangle(Vector3d(0, 0, 0), Vector3d(0, 0, 0), inf, t, 0.01, out));
  EXPECT_FALSE(capsule_triangle(Vector3d(0, 0, 0), Vector3d(0, 0, 0), 0.1, t, nan, out));
  const Triangle flat{{Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(2, 0, 0)}};  // no area
  EXPECT_FALSE(capsule_triangle(Vector3d(0, 0, 0.05), Vector3d(0, 0, 0.05), 0.1, flat, 0.01, out));
  Triangle bad = t;
  bad.v[1].x() = nan;
  EXPECT_FALSE(capsule_triangle(Vector3d(0, 0, 0.05), Vector3d(0, 0, 0.05), 0.1, bad, 0.01, out));
  BoxGeom b;
  b.half = Vector3d(0.1, 0.1, 0.1);
  EXPECT_FALSE(box_triangle(b, bad, 0.01, out));
  EXPECT_FALSE(box_triangle(b, flat, 0.01, out));
  b.center.x() = nan;
  EXPECT_FALSE(box_triangle(b, t, 0.01, out));
  // Zero-length segments and identical points are fine.
  Vector3d p, q;
  EXPECT_EQ(closest_segments(Vector3d(1, 2, 3), Vector3d(1, 2, 3), Vector3d(1, 2, 3), Vector3d(1, 2, 3), p, q), 0.0);
  EXPECT_EQ(closest_on_segment(Vector3d(5, 0, 0), Vector3d(1, 1, 1), Vector3d(1, 1, 1)), Vector3d(1, 1, 1));
}

TEST(GravelFieldShape, GridIsBulletsAndBadArgumentsThrow) {
  constexpr int n = 21;
  std::vector<double> h(static_cast<std::size_t>(n * n));
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> U(-0.02, 0.02);
  for (double& x : h) x = U(rng);
  const GravelFieldShape shape(n, h.data(), 0.02, 0.08);
  for (int j = 0; j < n; j += 3)
    for (int i = 0; i < n; i += 2) {
      btVector3 v;
      shape.getVertex(i, j, v);
      EXPECT_EQ(v.x(), shape.grid_coord(i));
      EXPECT_EQ(v.y(), shape.grid_coord(j));
      EXPECT_EQ(v.z(), h[static_cast<std::size_t>(j * n + i)]);
    }
  EXPECT_THROW(GravelFieldShape(1, h.data(), 0.02, 0.08), std::invalid_argument);
  EXPECT_THROW(GravelFieldShape(n, nullptr, 0.02, 0.08), std::invalid_argument);
  EXPECT_THROW(GravelFieldShape(n, h.data(), -0.01, 0.08), std::invalid_argument);
  EXPECT_THROW(GravelFieldShape(n, h.data(), 0.02, 0.0), std::invalid_argument);
  EXPECT_THROW(GravelFieldShape(n, h.data(), 0.02, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  try {
    GravelFieldShape(n, h.data(), 0.02, -1.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cell = -1"), std::string::npos) << e.what();
  }
}

}  // namespace
