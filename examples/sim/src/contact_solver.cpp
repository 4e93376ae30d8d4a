// contact_solver.cpp — see contact_solver.hpp. Conventions (Bullet's): generalized velocity
// u = [ω_base (world), v_base COM (world), q̇ in dof order]; a contact row's Jacobian J satisfies
// J·u = velocity of the contact point along the row direction; its response is Δu = M⁻¹Jᵀ.
#include "contact_solver.hpp"

#include "bt_eigen.hpp"

#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>

namespace g1sim::detail {
namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

Mat3 skew(const Vec3& c) {
  Mat3 s;
  s << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  return s;
}

}  // namespace

bool FactoredContactSolver::structure(btMultiBody* mb) {
  if (mb == structure_of_ && mb->getNumLinks() + 1 == static_cast<int>(body_dof_.size())) return true;
  structure_of_ = nullptr;
  if (mb->hasFixedBase()) return false;
  const int n = mb->getNumLinks();
  const int nd = mb->getNumDofs() + 6;
  for (int i = 0; i < n; ++i) {
    const btMultibodyLink& L = mb->getLink(i);
    if (L.m_jointType != btMultibodyLink::eRevolute || L.m_parent >= i) return false;
  }
  // The tree pattern: base dofs 0..5 are a chain, joint dof 6+i hangs off its parent link's dof
  // (or the end of the base chain). Each dof's ancestor list is stored nearest first, so the
  // ancestors of dof k beyond position t are exactly the ancestors of its t-th ancestor.
  std::vector<int> parent(static_cast<std::size_t>(nd), -1);
  body_dof_.assign(static_cast<std::size_t>(n + 1), 5);
  for (int k = 1; k < 6; ++k) parent[static_cast<std::size_t>(k)] = k - 1;
  for (int i = 0; i < n; ++i) {
    const int k = 6 + mb->getLink(i).m_dofOffset;
    body_dof_[static_cast<std::size_t>(i + 1)] = k;
    parent[static_cast<std::size_t>(k)] = body_dof_[static_cast<std::size_t>(mb->getParent(i) + 1)];
    if (parent[static_cast<std::size_t>(k)] >= k) return false;
  }
  off_.assign(static_cast<std::size_t>(nd + 1), 0);
  anc_.clear();
  for (int k = 0; k < nd; ++k) {
    for (int j = parent[static_cast<std::size_t>(k)]; j >= 0; j = parent[static_cast<std::size_t>(j)]) anc_.push_back(j);
    off_[static_cast<std::size_t>(k + 1)] = static_cast<int>(anc_.size());
  }
  nd_ = nd;
  l_.resize(anc_.size());
  d_.resize(static_cast<std::size_t>(nd));
  dinv_.resize(static_cast<std::size_t>(nd));
  x_.resize(static_cast<std::size_t>(3 * nd));
  chain_.reserve(static_cast<std::size_t>(nd));
  Ic_.resize(static_cast<std::size_t>(n + 1));
  S_.resize(static_cast<std::size_t>(n + 1));
  R_.resize(static_cast<std::size_t>(n + 1));
  c_.resize(static_cast<std::size_t>(n + 1));
  structure_of_ = mb;
  return true;
}

// Composite-rigid-body algorithm in one frame: world-aligned axes, reference point O = base COM.
// A body's spatial inertia about O maps its motion (ω, v_O) to (angular momentum about O, linear
// momentum): [[I_c − m[c]×², m[c]×], [−m[c]×, m·1]] with c its COM relative to O. A revolute joint
// with unit axis a through point p moves its subtree with (ω, v_O) = q̇·(a, p × a). With every
// quantity in the same frame the composite inertia of a subtree is a plain sum.
bool FactoredContactSolver::factor(btMultiBody* mb) {
  if (mb->isBaseStaticOrKinematic() || !structure(mb)) return false;
  const int n = mb->getNumLinks();
  for (int i = 0; i < n; ++i)
    if (mb->getLink(i).m_collider != nullptr && mb->getLink(i).m_collider->isKinematicObject()) return false;
  // Link poses from the multibody's own state (the cached parent-to-link rotations and COM offsets
  // its articulated-body pass uses), not from the colliders, whose transforms a caller may not have
  // refreshed after setting a state.
  const Vec3 O = eig(mb->getBasePos());
  R_[0] = eig(btMatrix3x3(mb->getWorldToBaseRot().inverse()));
  c_[0].setZero();
  for (int i = 0; i < n; ++i) {
    const auto b = static_cast<std::size_t>(i + 1);
    const auto p = static_cast<std::size_t>(mb->getParent(i) + 1);
    R_[b] = R_[p] * eig(btMatrix3x3(mb->getParentToLocalRot(i).inverse()));
    c_[b] = c_[p] + R_[b] * eig(mb->getRVector(i));
  }
  for (int b = 0; b <= n; ++b) {
    const Mat3& R = R_[static_cast<std::size_t>(b)];
    const Vec3& c = c_[static_cast<std::size_t>(b)];
    const double m = b == 0 ? mb->getBaseMass() : mb->getLinkMass(b - 1);
    const Vec3 Id = eig(b == 0 ? mb->getBaseInertia() : mb->getLinkInertia(b - 1));
    const Mat3 C = skew(c);
    auto& I = Ic_[static_cast<std::size_t>(b)];
    I.topLeftCorner<3, 3>().noalias() = R * Id.asDiagonal() * R.transpose();
    I.topLeftCorner<3, 3>().noalias() -= m * C * C;
    I.topRightCorner<3, 3>() = m * C;
    I.bottomLeftCorner<3, 3>() = -m * C;
    I.bottomRightCorner<3, 3>() = m * Mat3::Identity();
    if (b > 0) {
      const btMultibodyLink& L = mb->getLink(b - 1);
      const Vec3 a = R * eig(L.getAxisTop(0));
      const Vec3 pivot = c - R * eig(L.m_dVector);  // a point on the joint axis
      S_[static_cast<std::size_t>(b)] << a, pivot.cross(a);
    }
  }
  for (int b = n; b >= 1; --b) Ic_[static_cast<std::size_t>(mb->getParent(b - 1) + 1)] += Ic_[static_cast<std::size_t>(b)];

  // M on the pattern, row k's entries in the order of its ancestor list (nearest first).
  const int* off = off_.data();
  double* l = l_.data();
  for (int k = 0; k < 6; ++k) {
    d_[static_cast<std::size_t>(k)] = Ic_[0](k, k);
    for (int t = 0; t < k; ++t) l[off[k] + t] = Ic_[0](k, k - 1 - t);
  }
  for (int i = 0; i < n; ++i) {
    const auto b = static_cast<std::size_t>(i + 1);
    const int k = body_dof_[b];
    const Eigen::Matrix<double, 6, 1> F = Ic_[b] * S_[b];  // generalized force of the subtree's motion
    d_[static_cast<std::size_t>(k)] = S_[b].dot(F);
    int t = off[k];
    for (int q = mb->getParent(i); q >= 0; q = mb->getParent(q)) l[t++] = S_[static_cast<std::size_t>(q + 1)].dot(F);
    for (int r = 5; r >= 0; --r) l[t++] = F[r];
  }
  // In-place LᵀDL (Featherstone, RBDA §6.5), leaves first: eliminating dof k updates each ancestor
  // i (its t-th) on the diagonal and in i's own row, whose ancestors are k's beyond position t.
  const int* anc = anc_.data();
  for (int k = nd_ - 1; k >= 0; --k) {
    const double dk = d_[static_cast<std::size_t>(k)];
    if (!(dk > 0)) return false;  // not positive definite (or NaN): leave it to Bullet
    double* lk = l + off[k];
    const int len = off[k + 1] - off[k];
    for (int t = 0; t < len; ++t) {
      const int i = anc[off[k] + t];
      const double a = lk[t] / dk;
      d_[static_cast<std::size_t>(i)] -= a * lk[t];
      double* li = l + off[i];
      for (int s = 0; s < len - t - 1; ++s) li[s] -= a * lk[t + 1 + s];
      lk[t] = a;
    }
  }
  for (int k = 0; k < nd_; ++k) dinv_[static_cast<std::size_t>(k)] = 1.0 / d_[static_cast<std::size_t>(k)];
  origin_ = O;
  factored_ = mb;
  return true;
}

template <int R>
void FactoredContactSolver::solve(double* x, const int* chain, int chain_len) const {
  const int* off = off_.data();
  const int* anc = anc_.data();
  const double* l = l_.data();
  // x holds R right-hand sides interleaved (x[R·i + r]). Lᵀz = x first: only the chain's entries
  // are non-zero and stay so (a dof off the chain has no descendant on it); deepest first, each
  // pushes its value to its ancestors.
  for (int c = 0; c < chain_len; ++c) {
    const int i = chain[c];
    for (int k = off[i]; k < off[i + 1]; ++k)
      for (int r = 0; r < R; ++r) x[R * anc[k] + r] -= l[k] * x[R * i + r];
  }
  for (int c = 0; c < chain_len; ++c)  // D y = z
    for (int r = 0; r < R; ++r) x[R * chain[c] + r] *= dinv_[static_cast<std::size_t>(chain[c])];
  for (int i = 0; i < nd_; ++i) {  // L x = y, root first: every dof responds
    double v[R];
    for (int r = 0; r < R; ++r) v[r] = x[R * i + r];
    for (int k = off[i]; k < off[i + 1]; ++k)
      for (int r = 0; r < R; ++r) v[r] -= l[k] * x[R * anc[k] + r];
    for (int r = 0; r < R; ++r) x[R * i + r] = v[r];
  }
}

void FactoredContactSolver::respond(btMultiBody* mb, int link, const btVector3& p, const btVector3* dirs, int count, int jx) {
  // J = Sᵀw with w = [(p − O) × d; d] the unit wrench of a row about O: the base part is w, a joint
  // on the path from the link to the root contributes S·w, any other joint 0.
  const int nd = nd_;
  const Vec3 r = eig(p) - origin_;
  chain_.clear();
  for (int q = link; q >= 0; q = mb->getParent(q)) chain_.push_back(q);
  const int path = static_cast<int>(chain_.size());
  for (int k = 5; k >= 0; --k) chain_.push_back(k);  // the base dofs, deepest (5) first
  x_.assign(static_cast<std::size_t>(3 * nd), 0.0);
  for (int c = 0; c < count; ++c) {
    Eigen::Matrix<double, 6, 1> w;
    w << r.cross(eig(dirs[c])), eig(dirs[c]);
    for (int k = 0; k < 6; ++k) x_[static_cast<std::size_t>(3 * k + c)] = w[k];
    for (int t = 0; t < path; ++t) {
      const auto b = static_cast<std::size_t>(chain_[static_cast<std::size_t>(t)] + 1);
      x_[static_cast<std::size_t>(3 * body_dof_[b] + c)] = S_[b].dot(w);
    }
  }
  for (int t = 0; t < path; ++t) chain_[static_cast<std::size_t>(t)] = body_dof_[static_cast<std::size_t>(chain_[static_cast<std::size_t>(t)] + 1)];
  for (int c = 0; c < count; ++c) {
    btScalar* jac = &m_data.m_jacobians[jx + c * nd];
    for (int i = 0; i < nd; ++i) jac[i] = x_[static_cast<std::size_t>(3 * i + c)];
  }
  solve<3>(x_.data(), chain_.data(), static_cast<int>(chain_.size()));
  for (int c = 0; c < count; ++c) {
    btScalar* delta = &m_data.m_deltaVelocitiesUnitImpulse[jx + c * nd];
    for (int i = 0; i < nd; ++i) delta[i] = x_[static_cast<std::size_t>(3 * i + c)];
  }
}

bool FactoredContactSolver::supported(const btPersistentManifold* m, btMultiBody*& mb) const {
  const auto* fa = btMultiBodyLinkCollider::upcast(m->getBody0());
  const auto* fb = btMultiBodyLinkCollider::upcast(m->getBody1());
  if ((fa == nullptr) == (fb == nullptr)) return false;  // needs exactly one multibody side
  const btCollisionObject* other = fa != nullptr ? m->getBody1() : m->getBody0();
  const btMultiBodyLinkCollider* robot = fa != nullptr ? fa : fb;
  if (btRigidBody::upcast(other) != nullptr || !other->isStaticObject()) return false;
  if (other->hasAnisotropicFriction() || robot->hasAnisotropicFriction()) return false;
  for (int j = 0; j < m->getNumContacts(); ++j) {
    const btManifoldPoint& cp = m->getContactPoint(j);
    if (cp.m_combinedRollingFriction > 0 || cp.m_combinedSpinningFriction > 0) return false;
  }
  mb = robot->m_multiBody;
  return true;
}

void FactoredContactSolver::convertContacts(btPersistentManifold** manifolds, int num_manifolds,
                                            const btContactSolverInfo& info) {
  factored_ = nullptr;
  btMultiBody* refused = nullptr;
  others_.clear();
  for (int i = 0; i < num_manifolds; ++i) {
    btMultiBody* mb = nullptr;
    bool fast = supported(manifolds[i], mb) && mb != refused;
    if (fast && factored_ != mb) {
      // One factorization per solve: a second multibody in the same island takes Bullet's path.
      fast = factored_ == nullptr && factor(mb);
      if (!fast && factored_ == nullptr) refused = mb;
    }
    if (fast) {
      convert_manifold(manifolds[i], mb, info);
    } else {
      others_.push_back(manifolds[i]);
      ++fallback_manifolds_;
    }
  }
  // Bullet's own conversion for the rest, then the multibody (joint-limit) constraints and their
  // warm start, exactly as it would have done them.
  btMultiBodyConstraintSolver::convertContacts(others_.data(), static_cast<int>(others_.size()), info);
}

void FactoredContactSolver::convert_manifold(btPersistentManifold* manifold, btMultiBody* mb, const btContactSolverInfo& info) {
  auto* col0 = const_cast<btCollisionObject*>(manifold->getBody0());
  auto* col1 = const_cast<btCollisionObject*>(manifold->getBody1());
  const auto* robot0 = btMultiBodyLinkCollider::upcast(col0);
  const bool robot_is_a = robot0 != nullptr;
  const int link = robot_is_a ? robot0->m_link : btMultiBodyLinkCollider::upcast(col1)->m_link;
  const int fixed_id = getOrInitSolverBody(robot_is_a ? *col1 : *col0, info.m_timeStep);
  const bool two_dirs = (info.m_solverMode & SOLVER_USE_2_FRICTION_DIRECTIONS) != 0;

  auto init = [&](btMultiBodySolverConstraint& row, btManifoldPoint& cp, int friction_index) {
    row.m_orgConstraint = nullptr;
    row.m_orgDofIndex = -1;
    row.m_solverBodyIdA = robot_is_a ? -1 : fixed_id;
    row.m_solverBodyIdB = robot_is_a ? fixed_id : -1;
    row.m_multiBodyA = robot_is_a ? mb : nullptr;
    row.m_multiBodyB = robot_is_a ? nullptr : mb;
    row.m_linkA = robot_is_a ? link : -1;
    row.m_linkB = robot_is_a ? -1 : link;
    row.m_originalContactPoint = &cp;
    row.m_frictionIndex = friction_index;
  };
  const int nd = mb->getNumDofs() + 6;
  const int rows = two_dirs ? 3 : 2;
  auto add_friction = [&](btManifoldPoint& cp, const btVector3& dir, int normal_index, int jx) {
    btMultiBodySolverConstraint& f = m_multiBodyFrictionContactConstraints.expandNonInitializing();
    init(f, cp, normal_index);
    setup_row(f, mb, robot_is_a, dir, cp, info, true, jx);
  };

  for (int j = 0; j < manifold->getNumContacts(); ++j) {
    btManifoldPoint& cp = manifold->getContactPoint(j);
    if (cp.getDistance() > manifold->getContactProcessingThreshold()) {
      cp.m_appliedImpulse = 0;  // the point takes no part: forget its warm start
      cp.m_prevRHS = 0;
      continue;
    }
    // Friction directions: a fixed basis of the tangent plane (Bullet 3.24's multibody rule; the
    // anisotropic-friction adjustment is the identity for the objects accepted by supported()).
    btPlaneSpace1(cp.m_normalWorldOnB, cp.m_lateralFrictionDir1, cp.m_lateralFrictionDir2);
    cp.m_lateralFrictionDir1.normalize();
    cp.m_lateralFrictionDir2.normalize();
    // The point's rows (normal, friction 1[, 2]) share the path to the root: one batched solve.
    const int jx = m_data.m_jacobians.size();
    m_data.m_jacobians.resize(jx + rows * nd);
    m_data.m_deltaVelocitiesUnitImpulse.resize(jx + rows * nd);
    const btScalar sign = robot_is_a ? 1 : -1;
    const btVector3 dirs[3] = {sign * cp.m_normalWorldOnB, sign * cp.m_lateralFrictionDir1, sign * cp.m_lateralFrictionDir2};
    respond(mb, link, robot_is_a ? cp.getPositionWorldOnA() : cp.getPositionWorldOnB(), dirs, rows, jx);

    const int normal_index = m_multiBodyNormalContactConstraints.size();
    btMultiBodySolverConstraint& row = m_multiBodyNormalContactConstraints.expandNonInitializing();
    init(row, cp, 0);
    setup_row(row, mb, robot_is_a, cp.m_normalWorldOnB, cp, info, false, jx);
    row.m_frictionIndex = m_multiBodyFrictionContactConstraints.size();
    const bool cached = (info.m_solverMode & SOLVER_ENABLE_FRICTION_DIRECTION_CACHING) != 0 &&
                        (cp.m_contactPointFlags & BT_CONTACT_FLAG_LATERAL_FRICTION_INITIALIZED) != 0;
    add_friction(cp, cp.m_lateralFrictionDir1, normal_index, jx + nd);
    if (two_dirs) add_friction(cp, cp.m_lateralFrictionDir2, normal_index, jx + 2 * nd);
    if (!cached) {
      if (two_dirs && (info.m_solverMode & SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION) != 0)
        cp.m_contactPointFlags |= BT_CONTACT_FLAG_LATERAL_FRICTION_INITIALIZED;
    } else {
      row.m_appliedImpulse = 0;  // Bullet drops the normal warm start for cached directions
      row.m_appliedPushImpulse = 0;
    }
  }
}

void FactoredContactSolver::setup_row(btMultiBodySolverConstraint& row, btMultiBody* mb, bool robot_is_a,
                                      const btVector3& dir, btManifoldPoint& cp, const btContactSolverInfo& info,
                                      bool friction, int jx) {
  const int nd = mb->getNumDofs() + 6;
  const int link = robot_is_a ? row.m_linkA : row.m_linkB;
  const btSolverBody& fixed = m_tmpSolverBodyPool[robot_is_a ? row.m_solverBodyIdB : row.m_solverBodyIdA];
  const btVector3& pos_a = cp.getPositionWorldOnA();
  const btVector3& pos_b = cp.getPositionWorldOnB();
  const btScalar dt = info.m_timeStep;

  // Regularization and position-error gain (contact-point overrides as Bullet reads them).
  btScalar cfm = friction ? info.m_frictionCFM : info.m_globalCfm;
  btScalar erp = friction ? info.m_frictionERP : info.m_erp2;
  if (!friction) {
    if ((cp.m_contactPointFlags & (BT_CONTACT_FLAG_HAS_CONTACT_CFM | BT_CONTACT_FLAG_HAS_CONTACT_ERP)) != 0) {
      if ((cp.m_contactPointFlags & BT_CONTACT_FLAG_HAS_CONTACT_CFM) != 0) cfm = cp.m_contactCFM;
      if ((cp.m_contactPointFlags & BT_CONTACT_FLAG_HAS_CONTACT_ERP) != 0) erp = cp.m_contactERP;
    } else if ((cp.m_contactPointFlags & BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING) != 0) {
      const btScalar den = std::max<btScalar>(dt * cp.m_combinedContactStiffness1 + cp.m_combinedContactDamping1, SIMD_EPSILON);
      cfm = 1 / den;
      erp = dt * cp.m_combinedContactStiffness1 / den;
    }
  }
  cfm /= dt;

  // Storage: one delta-velocity slot per multibody per solve, one Jacobian/response pair per row.
  int& dv = robot_is_a ? row.m_deltaVelAindex : row.m_deltaVelBindex;
  dv = mb->getCompanionId();
  if (dv < 0) {
    dv = m_data.m_deltaVelocities.size();
    mb->setCompanionId(dv);
    m_data.m_deltaVelocities.resize(dv + nd);
  }
  (robot_is_a ? row.m_jacAindex : row.m_jacBindex) = jx;
  const btScalar* jac = &m_data.m_jacobians[jx];
  btScalar* delta = &m_data.m_deltaVelocitiesUnitImpulse[jx];
  ++fast_rows_;
  if (check_) {
    // Bullet's own Jacobian and articulated-body response for the same row.
    check_buf_.resize(static_cast<std::size_t>(2 * nd));
    btScalar* bj = check_buf_.data();
    btScalar* bd = bj + nd;
    mb->fillContactJacobianMultiDof(link, robot_is_a ? pos_a : pos_b, robot_is_a ? dir : -dir, bj, m_data.scratch_r,
                                    m_data.scratch_v, m_data.scratch_m);
    mb->calcAccelerationDeltasMultiDof(bj, bd, m_data.scratch_r, m_data.scratch_v);
    double ej = 0, sj = 0, ed = 0, sd = 0;
    for (int i = 0; i < nd; ++i) {
      ej = std::max(ej, std::abs(static_cast<double>(jac[i] - bj[i])));
      sj = std::max(sj, std::abs(static_cast<double>(bj[i])));
      ed = std::max(ed, std::abs(static_cast<double>(delta[i] - bd[i])));
      sd = std::max(sd, std::abs(static_cast<double>(bd[i])));
    }
    max_check_error_ = std::max({max_check_error_, ej / std::max(sj, 1e-300), ed / std::max(sd, 1e-300)});
  }

  // Geometry of the row on both sides (the fixed side has no velocity and no inverse inertia).
  const btVector3 robot_origin = link < 0 ? mb->getBasePos() : mb->getLink(link).m_cachedWorldTransform.getOrigin();
  const btVector3 rel_a = pos_a - (robot_is_a ? robot_origin : fixed.getWorldTransform().getOrigin());
  const btVector3 rel_b = pos_b - (robot_is_a ? fixed.getWorldTransform().getOrigin() : robot_origin);
  row.m_relpos1CrossNormal = rel_a.cross(dir);
  row.m_contactNormal1 = dir;
  row.m_relpos2CrossNormal = -rel_b.cross(dir);
  row.m_contactNormal2 = -dir;
  row.m_angularComponentA.setZero();
  row.m_angularComponentB.setZero();

  btScalar denom = cfm, rel_vel = 0;
  const btScalar* u = mb->getVelocityVector();
  for (int i = 0; i < nd; ++i) {
    denom += jac[i] * delta[i];
    rel_vel += u[i] * jac[i];
  }
  row.m_jacDiagABInv = denom > SIMD_EPSILON ? info.m_sor / denom : 0;
  row.m_friction = cp.m_combinedFriction;

  // Right-hand side: Baumgarte position error (or speculative approach when separated) plus the
  // velocity error towards zero, or towards the restitution velocity for the normal row.
  btScalar distance = 0, restitution = 0;
  if (!friction) {
    distance = cp.getDistance() + info.m_linearSlop;
    restitution = std::max<btScalar>(0, restitutionCurve(rel_vel, cp.m_combinedRestitution, info.m_restitutionVelocityThreshold));
  } else if ((cp.m_contactPointFlags & BT_CONTACT_FLAG_FRICTION_ANCHOR) != 0) {
    distance = (pos_a - pos_b).dot(dir);
  }
  btScalar position_error = 0, velocity_error = restitution - rel_vel;
  if (!friction && distance > 0) velocity_error -= distance / dt;
  else position_error = -distance * erp / dt;
  row.m_rhs = (position_error + velocity_error) * row.m_jacDiagABInv;
  row.m_rhsPenetration = 0;
  row.m_lowerLimit = friction ? -row.m_friction : 0;
  row.m_upperLimit = friction ? row.m_friction : 1e10;
  row.m_cfm = cfm * row.m_jacDiagABInv;
  row.m_appliedPushImpulse = 0;

  // Warm start (articulated mode): rescale last step's normal impulse by the change in rhs, only
  // when that change is small; friction rows start from zero.
  row.m_appliedImpulse = 0;
  if ((info.m_solverMode & SOLVER_USE_ARTICULATED_WARMSTARTING) != 0) {
    const btScalar prev = cp.m_prevRHS;
    if (std::abs(prev) > 1e-5 && prev < 2 * row.m_rhs && row.m_rhs < 2 * prev && !friction)
      row.m_appliedImpulse = std::max<btScalar>(0, cp.m_appliedImpulse / prev * row.m_rhs * info.m_articulatedWarmstartingFactor);
    const btScalar imp = row.m_appliedImpulse;
    if (imp != 0) {
      mb->applyDeltaVeeMultiDof2(delta, imp);
      for (int i = 0; i < nd; ++i) m_data.m_deltaVelocities[dv + i] += delta[i] * imp;
    }
  }
}

}  // namespace g1sim::detail
