// gravel_collision.hpp — the gravel heightfield's Bullet shape and an analytic collision algorithm for
// sphere / capsule / box colliders against it (SimConfig::bullet.analytic_gravel, docs/simulation.md).
#pragma once

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>

#include <array>
#include <memory>

class btCollisionDispatcher;
struct btCollisionAlgorithmCreateFunc;

namespace g1sim::detail {

/// Bullet's heightfield for the gravel grid, unchanged (same constructor arguments as before: n × n
/// double heights read in place, range ±amplitude, z up, no quad-edge flip, x/y scaled by `cell`), that
/// also tells the analytic algorithm where its grid is: vertex (i, j) is at
///   ((i − (n − 1)/2) · cell, (j − (n − 1)/2) · cell, heights[j n + i])
/// in the shape's frame — Bullet's getVertex — and cell (i, j) is split into the triangles
/// (i,j)-(i,j+1)-(i+1,j) and (i+1,j)-(i,j+1)-(i+1,j+1), as Bullet's processAllTriangles does.
class GravelFieldShape final : public btHeightfieldTerrainShape {
 public:
  /// @throws std::invalid_argument if n < 2, heights is null, cell ≤ 0 or amplitude < 0 (or any is
  /// non-finite).
  GravelFieldShape(int n, const double* heights, double amplitude, double cell);
  [[nodiscard]] int grid_n() const noexcept { return n_; }
  [[nodiscard]] double cell() const noexcept { return cell_; }
  [[nodiscard]] const double* grid_heights() const noexcept { return heights_; }
  /// x (or y) of grid column i, exactly as Bullet computes it.
  [[nodiscard]] double grid_coord(int i) const noexcept { return (-(n_ - 1) / 2.0 + i) * cell_; }
  [[nodiscard]] double amplitude() const noexcept { return amplitude_; }

  /// Makes the plane z = `z` (shape frame, normal +z, unbounded) part of this terrain for the analytic
  /// algorithm — the apron that continues the ground beyond the field — and the shape's bounding box
  /// unbounded in x and y and down to z (for a terrain object whose transform is a translation).
  /// Only for the analytic algorithm: Bullet's own heightfield path knows no apron.
  /// @throws std::invalid_argument if z is not finite or above the lowest height −amplitude.
  void set_apron(double z);
  [[nodiscard]] bool has_apron() const noexcept { return apron_; }
  [[nodiscard]] double apron_z() const noexcept { return apron_z_; }
  void getAabb(const btTransform& t, btVector3& aabbMin, btVector3& aabbMax) const override;

 private:
  int n_;
  double cell_;
  const double* heights_;
  double amplitude_;
  bool apron_ = false;
  double apron_z_ = 0;
};

/// The analytic sphere / capsule / box vs GravelFieldShape algorithm (both argument orders), also for
/// compounds of those (the link colliders: each child keeps its own manifolds, as under Bullet's
/// compound algorithm, without that algorithm's per-child bookkeeping). Per collider it visits the
/// triangles whose bounding box overlaps the collider's (Bullet's candidate set) and for each computes
/// the exact closest points or penetration (triangle_contact.hpp) — the per-triangle contact Bullet's
/// GJK/EPA path approximates; a box is Bullet's, its core rounded by the margin — and adds it to the
/// collider's persistent manifold, which reduces the points as Bullet's own path does. With an apron
/// (GravelFieldShape::set_apron) the plane's contacts — the collider's features within the threshold
/// of it: sphere centre, capsule end centres, box corners — go to a second manifold.
/// The create functions live here; keep this object alive as long as the dispatcher.
class GravelCollision {
 public:
  GravelCollision();
  ~GravelCollision();
  GravelCollision(const GravelCollision&) = delete;
  GravelCollision& operator=(const GravelCollision&) = delete;
  /// Makes `dispatcher` use the analytic algorithm for SPHERE, CAPSULE, BOX and COMPOUND against
  /// TERRAIN_SHAPE_PROXYTYPE. A TERRAIN shape that is not a GravelFieldShape, or a compound child of
  /// another type, then throws std::logic_error when the collider first meets it.
  void register_with(btCollisionDispatcher& dispatcher);

 private:
  std::unique_ptr<btCollisionAlgorithmCreateFunc> create_, create_swapped_;
};

}  // namespace g1sim::detail
