// triangle_contact.cpp — exact primitive–triangle contacts (see triangle_contact.hpp).
#include "triangle_contact.hpp"

#include <algorithm>
#include <cmath>

namespace g1sim::detail {

namespace {

using Eigen::Vector3d;

// Below this length [m] two points count as touching: the direction between them is then taken from
// the geometry (a face normal) instead of from their difference.
constexpr double kTouch = 1e-9;

bool finite(const Triangle& t) { return t.v[0].allFinite() && t.v[1].allFinite() && t.v[2].allFinite(); }

// A triangle with what the point queries reuse: edges from v0, unit normal, and the Gram matrix of
// the two edges for barycentric coordinates.
struct Prepared {
  const Triangle* t;
  Vector3d e0, e1, n;
  double g00, g01, g11, inv_det;
  bool ok;  // has an area
};

Prepared prepare(const Triangle& t) {
  Prepared P;
  P.t = &t;
  P.e0 = t.v[1] - t.v[0];
  P.e1 = t.v[2] - t.v[0];
  P.n = P.e0.cross(P.e1);
  P.g00 = P.e0.squaredNorm();
  P.g01 = P.e0.dot(P.e1);
  P.g11 = P.e1.squaredNorm();
  const double nn = P.n.squaredNorm();
  P.ok = nn > 1e-24 * P.g00 * P.g11 && nn > 0;
  P.inv_det = P.ok ? 1.0 / (P.g00 * P.g11 - P.g01 * P.g01) : 0.0;
  if (P.ok) P.n /= std::sqrt(nn);
  return P;
}

// The point of the triangle closest to p; `inside` tells whether it is p's projection on the plane.
Vector3d closest_prepared(const Prepared& P, const Vector3d& p, bool& inside) {
  const Triangle& t = *P.t;
  if (P.ok) {
    const Vector3d w = p - t.v[0];
    const double b0 = w.dot(P.e0), b1 = w.dot(P.e1);
    const double u = (P.g11 * b0 - P.g01 * b1) * P.inv_det, v = (P.g00 * b1 - P.g01 * b0) * P.inv_det;
    if (u >= 0 && v >= 0 && u + v <= 1) {
      inside = true;
      return t.v[0] + u * P.e0 + v * P.e1;
    }
  }
  inside = false;
  Vector3d best = closest_on_segment(p, t.v[0], t.v[1]);
  double best_d2 = (p - best).squaredNorm();
  for (int k = 1; k < 3; ++k) {
    const Vector3d c = closest_on_segment(p, t.v[k], t.v[(k + 1) % 3]);
    const double d2 = (p - c).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = c;
    }
  }
  return best;
}

double closest_segment_prepared(const Prepared& P, const Vector3d& a, const Vector3d& b, Vector3d& on_seg,
                                Vector3d& on_tri) {
  const Triangle& t = *P.t;
  if (P.ok) {
    const double da = P.n.dot(a - t.v[0]), db = P.n.dot(b - t.v[0]);
    if (((da <= 0 && db >= 0) || (da >= 0 && db <= 0)) && da != db) {
      const Vector3d x = a + (da / (da - db)) * (b - a);  // where the segment crosses the plane
      bool in = false;
      const Vector3d q = closest_prepared(P, x, in);
      if (in) {
        on_seg = on_tri = q;
        return 0;
      }
    }
  }
  // Not crossing the interior: the closest pair is an endpoint against the triangle's interior (its
  // projection, if that falls inside) or the segment against an edge (which covers an endpoint whose
  // nearest triangle point is on the boundary). Both endpoints projecting inside (and no crossing):
  // the nearer projection is the closest pair.
  double best = INFINITY;
  int inside = 0;
  for (const Vector3d* e : {&a, &b}) {
    if (!P.ok) break;
    const Vector3d w = *e - t.v[0];
    const double b0 = w.dot(P.e0), b1 = w.dot(P.e1);
    const double u = (P.g11 * b0 - P.g01 * b1) * P.inv_det, v = (P.g00 * b1 - P.g01 * b0) * P.inv_det;
    if (!(u >= 0 && v >= 0 && u + v <= 1)) continue;
    ++inside;
    const Vector3d q = t.v[0] + u * P.e0 + v * P.e1;
    const double d2 = (*e - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      on_seg = *e;
      on_tri = q;
    }
  }
  if (inside == 2) return std::sqrt(best);
  for (int k = 0; k < 3; ++k) {
    // An edge can hold the closest point of a point only if the point lies on its outer side (in the
    // plane through the edge perpendicular to the triangle; its end vertices belong to the other
    // edges too): skip it when the whole segment is strictly inside.
    const Vector3d& v = t.v[k];
    const Vector3d& w = t.v[(k + 1) % 3];
    if (P.ok) {
      const Vector3d m = (w - v).cross(P.n);  // outward in-plane normal of edge k
      if (m.dot(a - v) < 0 && m.dot(b - v) < 0) continue;
    }
    Vector3d ps, pt;
    const double d2 = closest_segments(a, b, v, w, ps, pt);
    if (d2 < best) {
      best = d2;
      on_seg = ps;
      on_tri = pt;
    }
  }
  return std::sqrt(best);
}

// The triangle normal pointing to the side of `side` (the +z one when side is in the plane).
Vector3d oriented_normal(const Vector3d& n_unit, double side) {
  if (side > 0) return n_unit;
  if (side < 0) return -n_unit;
  return n_unit.z() >= 0 ? n_unit : Vector3d(-n_unit);
}

// Projection interval of the triangle on u.
void triangle_interval(const Triangle& t, const Vector3d& u, double& lo, double& hi) {
  const double p0 = t.v[0].dot(u), p1 = t.v[1].dot(u), p2 = t.v[2].dot(u);
  lo = std::min({p0, p1, p2});
  hi = std::max({p0, p1, p2});
}

// Separation along the unit axis u of an interval [lo, hi] (the primitive) from the triangle's:
// returns the overlap o (the smaller of the two translations that separate them; < 0 = gap) and the
// direction `dir` (±u) in which the primitive moves to separate.
double axis_overlap(double lo, double hi, const Triangle& t, const Vector3d& u, Vector3d& dir) {
  double tlo, thi;
  triangle_interval(t, u, tlo, thi);
  const double up = thi - lo, down = hi - tlo;  // move along +u by `up`, or along −u by `down`
  if (up <= down) {
    dir = u;
    return up;
  }
  dir = -u;
  return down;
}

}  // namespace

Vector3d closest_on_segment(const Vector3d& p, const Vector3d& a, const Vector3d& b) noexcept {
  const Vector3d d = b - a;
  const double dd = d.squaredNorm();
  if (!(dd > 0)) return a;
  const double s = std::clamp(d.dot(p - a) / dd, 0.0, 1.0);
  return a + s * d;
}

Vector3d closest_on_triangle(const Vector3d& p, const Triangle& t) noexcept {
  bool inside = false;
  return closest_prepared(prepare(t), p, inside);
}

double closest_segments(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1, Vector3d& on_p,
                        Vector3d& on_q) noexcept {
  // Minimise |r + s d1 − u d2|² over the unit square, r = p0 − q0.
  const Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, u = 0;
  if (!(a > 0) && !(e > 0)) {
    s = u = 0;
  } else if (!(a > 0)) {
    u = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (!(e > 0)) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      // Unconstrained optimum in s for the infinite lines, clamped; parallel lines: start at s = 0.
      s = den > 1e-14 * a * e ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      // Best u for that s; if it leaves [0, 1], clamp it and re-optimise s for the clamped u.
      u = (b * s + f) / e;
      if (u < 0) {
        u = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (u > 1) {
        u = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  on_p = p0 + s * d1;
  on_q = q0 + u * d2;
  return (on_p - on_q).squaredNorm();
}

double closest_segment_triangle(const Vector3d& a, const Vector3d& b, const Triangle& t, Vector3d& on_seg,
                                Vector3d& on_tri) noexcept {
  return closest_segment_prepared(prepare(t), a, b, on_seg, on_tri);
}

bool capsule_triangle(const Vector3d& a, const Vector3d& b, double r, const Triangle& t, double threshold,
                      TriangleContact& out) noexcept {
  if (!(a.allFinite() && b.allFinite() && std::isfinite(r) && std::isfinite(threshold) && finite(t))) return false;
  const Prepared P = prepare(t);
  if (!P.ok) return false;
  const Vector3d& n_unit = P.n;
  const double da = n_unit.dot(a - t.v[0]), db = n_unit.dot(b - t.v[0]), reach = r + threshold;
  if (std::min(da, db) > reach || std::max(da, db) < -reach) return false;  // wholly on one side, far
  Vector3d ps, pt;
  const double d = closest_segment_prepared(P, a, b, ps, pt);
  if (d - r > threshold) return false;
  if (d > kTouch) {
    out.n_T = (ps - pt) / d;
    out.p_TB = pt;
    out.distance = d - r;
    return true;
  }
  if (!(da * db < 0)) {  // the core touches the triangle without crossing its plane
    out.n_T = oriented_normal(n_unit, da + db);
    out.p_TB = pt;
    out.distance = d - r;
    return true;
  }
  // The core pierces the triangle: least-overlap direction among the Minkowski difference's face
  // normals (the triangle normal and segment × edge).
  const Vector3d seg = b - a;
  double best = 0;
  Vector3d best_dir = n_unit;
  bool have = false;
  for (int k = -1; k < 3; ++k) {
    Vector3d u = n_unit;
    if (k >= 0) {
      u = seg.cross(t.v[(k + 1) % 3] - t.v[k]);
      if (u.squaredNorm() < 1e-24) continue;
      u.normalize();
    }
    const double pa = a.dot(u), pb = b.dot(u);
    Vector3d dir;
    const double o = axis_overlap(std::min(pa, pb), std::max(pa, pb), t, u, dir);
    if (!have || o < best) {
      best = o;
      best_dir = dir;
      have = true;
    }
  }
  // Deepest core point against the push direction, moved out by the overlap onto the triangle.
  const Vector3d& deep = a.dot(best_dir) <= b.dot(best_dir) ? a : b;
  out.n_T = best_dir;
  bool in = false;
  out.p_TB = closest_prepared(P, deep + best_dir * best, in);
  out.distance = -(best + r);
  return true;
}

bool box_triangle(const BoxGeom& box, const Triangle& t, double threshold, TriangleContact& out) noexcept {
  if (!(box.center.allFinite() && box.R.allFinite() && box.half.allFinite() && std::isfinite(threshold) && finite(t)))
    return false;
  const Prepared P = prepare(t);
  if (!P.ok) return false;
  const Vector3d& n = P.n;
  auto on_triangle = [&P](const Vector3d& p) {
    bool inside = false;
    return closest_prepared(P, p, inside);
  };
  const Vector3d edge[3] = {t.v[1] - t.v[0], t.v[2] - t.v[1], t.v[0] - t.v[2]};
  // kind: 0 triangle normal, 1 box face (index i), 2 edge pair (box axis i, triangle edge k).
  int best_kind = -1, best_i = 0, best_k = 0;
  double best = 0;
  Vector3d best_dir = Vector3d::UnitZ();
  auto test = [&](const Vector3d& u, int kind, int i, int k) {
    const double c = box.center.dot(u);
    const double rad = box.half.x() * std::abs(box.R.col(0).dot(u)) + box.half.y() * std::abs(box.R.col(1).dot(u)) +
                       box.half.z() * std::abs(box.R.col(2).dot(u));
    Vector3d dir;
    const double o = axis_overlap(c - rad, c + rad, t, u, dir);
    // Edge axes replace a face axis only when strictly better (ties keep the face: stabler witness).
    if (best_kind < 0 || o < best - (kind == 2 ? 1e-12 : 0.0)) {
      best = o;
      best_dir = dir;
      best_kind = kind;
      best_i = i;
      best_k = k;
    }
    return o >= -threshold;
  };
  if (!test(n, 0, 0, 0)) return false;
  for (int i = 0; i < 3; ++i)
    if (!test(box.R.col(i), 1, i, 0)) return false;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      Vector3d u = box.R.col(i).cross(edge[k]);
      if (u.squaredNorm() < 1e-18 * edge[k].squaredNorm()) continue;  // parallel: covered by the face axes
      if (!test(u.normalized(), 2, i, k)) return false;
    }

  // The corner of the box furthest along −dir (ties: the + side, deterministic).
  auto corner_against = [&](const Vector3d& dir) {
    Vector3d p = box.center;
    for (int i = 0; i < 3; ++i) p += box.R.col(i) * (box.R.col(i).dot(dir) > 0 ? -box.half[i] : box.half[i]);
    return p;
  };

  if (best >= 0) {  // overlapping: penetration `best` along best_dir
    out.n_T = best_dir;
    out.distance = -best;
    if (best_kind == 0) {
      out.p_TB = on_triangle(corner_against(best_dir) + best_dir * best);
    } else if (best_kind == 1) {
      int deepest = 0;  // triangle vertex furthest into the box
      for (int k = 1; k < 3; ++k)
        if (t.v[k].dot(best_dir) > t.v[deepest].dot(best_dir)) deepest = k;
      out.p_TB = t.v[deepest];
    } else {
      Vector3d base = corner_against(best_dir);
      base -= box.R.col(best_i) * (box.R.col(best_i).dot(best_dir) > 0 ? -box.half[best_i] : box.half[best_i]);
      const Vector3d h = box.R.col(best_i) * box.half[best_i];
      Vector3d on_box, on_tri;
      (void)closest_segments(base - h, base + h, t.v[best_k], t.v[(best_k + 1) % 3], on_box, on_tri);
      out.p_TB = on_tri;
    }
    return true;
  }

  // Separated by sep = −best ≤ threshold along best_dir. The distance is at least sep; a pair of points
  // of the witness features exactly sep apart proves it is sep (the generic case: the feature's
  // witness lies inside the opposite face, or inside both edges).
  const double sep = -best;
  {
    Vector3d on_box_w, on_tri_w;
    bool exact = false;
    if (best_kind == 0) {
      on_box_w = corner_against(best_dir);
      bool inside = false;
      on_tri_w = closest_prepared(P, on_box_w - sep * best_dir, inside);
      exact = inside;
    } else if (best_kind == 1) {
      int top = 0;  // the triangle vertex nearest the box along best_dir
      for (int k = 1; k < 3; ++k)
        if (t.v[k].dot(best_dir) > t.v[top].dot(best_dir)) top = k;
      on_tri_w = t.v[top];
      on_box_w = on_tri_w + sep * best_dir;
      const Vector3d local = (box.R.transpose() * (on_box_w - box.center)).cwiseAbs();
      exact = (local.array() <= box.half.array() * (1 + 1e-12) + 1e-15).all();
    } else {
      Vector3d base = corner_against(best_dir);
      base -= box.R.col(best_i) * (box.R.col(best_i).dot(best_dir) > 0 ? -box.half[best_i] : box.half[best_i]);
      const Vector3d h = box.R.col(best_i) * box.half[best_i];
      const double d2 = closest_segments(base - h, base + h, t.v[best_k], t.v[(best_k + 1) % 3], on_box_w, on_tri_w);
      exact = std::sqrt(d2) <= sep * (1 + 1e-12) + 1e-15;
    }
    if (exact && sep > kTouch) {
      out.n_T = best_dir;
      out.p_TB = on_tri_w;
      out.distance = sep;
      return true;
    }
  }

  // Otherwise (the closest features are vertex–vertex or vertex–edge) the exact distance from all
  // feature pairs.
  Vector3d corners[8];
  for (int c = 0; c < 8; ++c) {
    Vector3d p = box.center;
    for (int i = 0; i < 3; ++i) p += box.R.col(i) * ((c >> i) & 1 ? box.half[i] : -box.half[i]);
    corners[c] = p;
  }
  double best_d2 = 0;
  bool have = false;
  Vector3d on_box = Vector3d::Zero(), on_tri = Vector3d::Zero();
  auto consider = [&](const Vector3d& pa, const Vector3d& pb) {
    const double d2 = (pa - pb).squaredNorm();
    if (!have || d2 < best_d2) {
      best_d2 = d2;
      on_box = pa;
      on_tri = pb;
      have = true;
    }
  };
  for (const Vector3d& c : corners) consider(c, on_triangle(c));
  for (const Vector3d& v : t.v) {
    const Vector3d local = box.R.transpose() * (v - box.center);
    const Vector3d clamped = local.cwiseMax(-box.half).cwiseMin(box.half);
    consider(box.center + box.R * clamped, v);
  }
  for (int c = 0; c < 8; ++c)
    for (int i = 0; i < 3; ++i) {
      if ((c >> i) & 1) continue;  // each edge once: from its corner with bit i clear
      const Vector3d& p0 = corners[c];
      const Vector3d& p1 = corners[c | (1 << i)];
      for (int k = 0; k < 3; ++k) {
        Vector3d pa, pb;
        (void)closest_segments(p0, p1, t.v[k], t.v[(k + 1) % 3], pa, pb);
        consider(pa, pb);
      }
    }
  const double d = std::sqrt(best_d2);
  if (d > threshold) return false;
  out.n_T = d > kTouch ? Vector3d((on_box - on_tri) / d) : best_dir;
  out.p_TB = on_tri;
  out.distance = d;
  return true;
}

}  // namespace g1sim::detail
