// contact_solver.hpp — Bullet's multibody constraint solver with a cheaper contact-row setup.
//
// Bullet 3.24 builds every multibody contact row (one normal and two cone-friction rows per contact
// point) by running an articulated-body pass over the whole tree to get the row's response
// M⁻¹Jᵀ (btMultiBody::calcAccelerationDeltasMultiDof). For the G1 that is ~17,000 instructions a
// row and ~40 % of a lying physics step. This solver builds the joint-space mass matrix once per
// solve with the composite-rigid-body algorithm and factors it as LᵀDL on the tree's sparsity
// pattern (Featherstone, RBDA §6.5: no fill-in); a contact point's three responses then come from
// one batched pair of sparse triangular solves, and its Jacobians from the same joint motion
// subspaces. Everything else — which rows exist, right-hand sides, limits, warm starting, the
// iterations and the write-back — follows Bullet's own rules for the settings in use, so Bullet's
// iterations get the same constraint problem (docs/simulation.md, "Factored contact rows").
//
// Handled here: manifolds between one link of a floating-base multibody with revolute joints and a
// static, non-rigid-body object (the terrain), without rolling, spinning or anisotropic friction.
// Anything else (another multibody, rigid bodies, kinematic links) and the multibody constraints
// (joint limits) go through Bullet's own setup unchanged.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace g1sim::detail {

class FactoredContactSolver final : public btMultiBodyConstraintSolver {
 public:
  /// With `check` on, every row's Jacobian and response are also computed by Bullet's articulated-body pass and
  /// the largest difference is recorded (tests); it costs what the fast path saves.
  void set_check(bool check) { check_ = check; }
  /// max over checked rows of the relative ∞-norm differences of Jacobian and response from Bullet's.
  [[nodiscard]] double max_check_error() const { return max_check_error_; }
  /// Rows built by the factored path / handed to Bullet's setup, since construction.
  [[nodiscard]] long long fast_rows() const { return fast_rows_; }
  [[nodiscard]] long long fallback_manifolds() const { return fallback_manifolds_; }

 protected:
  void convertContacts(btPersistentManifold** manifolds, int num_manifolds, const btContactSolverInfo& info) override;

 private:
  // Builds and factors M for mb at its current configuration; false if mb is not supported.
  bool factor(btMultiBody* mb);
  // The dof tree of mb (computed once per multibody); false if mb is not supported.
  bool structure(btMultiBody* mb);
  bool supported(const btPersistentManifold* m, btMultiBody*& mb) const;
  void convert_manifold(btPersistentManifold* manifold, btMultiBody* mb, const btContactSolverInfo& info);
  void setup_row(btMultiBodySolverConstraint& row, btMultiBody* mb, bool robot_is_a, const btVector3& dir,
                 btManifoldPoint& cp, const btContactSolverInfo& info, bool friction, int jx);

  // x ← M⁻¹x for R interleaved right-hand sides. x must be zero outside the dofs of `chain` (a dof
  // and all its ancestors, deepest first), as a contact row's Jacobian is.
  template <int R>
  void solve(double* x, const int* chain, int chain_len) const;
  // Jacobians and responses of `count` (≤ 3) rows at point p of link along dirs (robot side's
  // sign), written to m_data's slots jx, jx + nd, ….
  void respond(btMultiBody* mb, int link, const btVector3& p, const btVector3* dirs, int count, int jx);

  btMultiBody* factored_ = nullptr;  // multibody whose M is factored for this solve
  btMultiBody* structure_of_ = nullptr;  // multibody the dof tree below was built for
  int nd_ = 0;
  std::vector<Eigen::Matrix<double, 6, 6>> Ic_;  // composite spatial inertias about the base COM
  std::vector<Eigen::Matrix<double, 6, 1>> S_;   // joint motion subspaces about the base COM
  std::vector<Eigen::Matrix3d> R_;               // body rotations (body → world)
  std::vector<Eigen::Vector3d> c_;               // body COMs relative to the base COM (world axes)
  std::vector<int> body_dof_;                    // dof of body b's joint (base: 5, the chain's end)
  Eigen::Vector3d origin_;                       // O, the base COM, at factor() time
  std::vector<double> x_;
  // M = LᵀDL with L unit lower triangular on the tree's pattern (no fill-in), packed by row: dof k's
  // ancestors are anc_[off_[k] .. off_[k+1]) nearest first and L(k, ·) for them is in l_ (M(k, ·)
  // before the factorization). d_ holds D (the diagonal of M before).
  std::vector<int> off_, anc_;
  std::vector<double> l_, d_, dinv_;
  std::vector<int> chain_;
  std::vector<btPersistentManifold*> others_;
  std::vector<btScalar> check_buf_;
  bool check_ = false;
  double max_check_error_ = 0;
  long long fast_rows_ = 0;
  long long fallback_manifolds_ = 0;
};

}  // namespace g1sim::detail
