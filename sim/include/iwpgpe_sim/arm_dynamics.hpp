// iwpgpe_sim/arm_dynamics.hpp — rigid-body dynamics of the 5-DOF arm:
// forward kinematics, composite-rigid-body mass matrix (CRBA), recursive
// Newton–Euler bias forces (RNEA with q̈ = 0), hand Jacobian, and forward
// dynamics q̈ = M⁻¹(τ − b − D q̇) by a fixed-size Cholesky solve.
//
// All quantities are expressed in the world frame W of arm_params.hpp
// (x forward, y up, z right, origin at the centre of the torso joints).
// Heap-free, exception-free; everything lives in fixed-size members or the
// caller's objects. Cost figures are for n = 5 joints.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "iwpgpe/status.hpp"
#include "iwpgpe_sim/arm_params.hpp"

namespace iwpgpe::sim {

template <class Scalar>
class ArmDynamics {
 public:
  static constexpr int kJoints = ArmParams<Scalar>::kJoints;
  static_assert(kJoints == 5, "the CB-i arm model has exactly 5 joints");
  static constexpr std::size_t kLinks = static_cast<std::size_t>(kJoints);
  using Params = ArmParams<Scalar>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using JointVector = Eigen::Matrix<Scalar, kJoints, 1>;
  using JointMatrix = Eigen::Matrix<Scalar, kJoints, kJoints>;
  using HandJacobian = Eigen::Matrix<Scalar, 6, kJoints>;  ///< rows: linear xyz, angular xyz

  /// World-frame kinematics of every link at one posture.
  struct Kinematics {
    Matrix3 rotation[kLinks];   ///< link i's orientation in W
    Vector3 origin_m[kLinks];   ///< joint i's origin in W, m
    Vector3 axis[kLinks];       ///< joint i's unit axis in W
    Vector3 axis_moment_m[kLinks];  ///< axis[i] × origin_m[i] (Plücker moment), m
    Vector3 com_m[kLinks];      ///< link i's centre of mass in W, m
    Matrix3 inertia_kg_m2[kLinks];  ///< link i's inertia about its COM, in W axes
    Vector3 hand_m;              ///< hand point in W, m
  };

  /// Stores the parameters. Cannot fail (validation is ArmPlant::configure's
  /// job). O(1).
  explicit ArmDynamics(const Params& params) noexcept : p_(params) {}

  const Params& params() const noexcept { return p_; }

  /// Forward kinematics at `q_rad`. Cannot fail (non-finite in, non-finite
  /// out: callers check inputs). Cost: 5 sin/cos pairs + ~15 3×3 products.
  void kinematics(const JointVector& q_rad, Kinematics& k) const noexcept {
    Matrix3 r_parent = Matrix3::Identity();
    Vector3 o_parent = Vector3::Zero();
    for (int i = 0; i < kJoints; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      Vector3 origin = o_parent;
      origin.noalias() += r_parent * p_.joint_offset_m[iu];
      Matrix3 rj;
      axis_rotation(p_.joint_axis[iu], q_rad[i], rj);
      k.rotation[iu].noalias() = r_parent * rj;
      k.origin_m[iu] = origin;
      k.axis[iu].noalias() = r_parent * p_.joint_axis[iu];  // axis is invariant under its own rotation
      k.com_m[iu] = origin;
      k.com_m[iu].noalias() += k.rotation[iu] * p_.link_com_m[iu];
      k.axis_moment_m[iu] = k.axis[iu].cross(origin);
      rotate_diagonal(k.rotation[iu], p_.link_inertia_kg_m2[iu], k.inertia_kg_m2[iu]);
      r_parent = k.rotation[iu];
      o_parent = origin;
    }
    k.hand_m = o_parent;
    k.hand_m.noalias() += r_parent * p_.hand_offset_m;
  }

  /// Joint-space inertia matrix M(q), armature included on the diagonal,
  /// kg·m², by the composite-rigid-body algorithm. Cannot fail. O(n²).
  void mass_matrix(const Kinematics& k, JointMatrix& m) const noexcept {
    // Composite of links j..n−1 about the world origin: mass, first moment
    // h = Σ m c, inertia J0 = Σ (I + m(|c|²E − c cᵀ)). A unit acceleration of
    // joint j (axis z through o) moves it with force f = z × h − mass (z × o)
    // and moment about the origin N0 = J0 z − h × (z × o); the moment about
    // o_i projected on z_i is z_i·N0 − f·(z_i × o_i).
    Scalar mass = Scalar(0);
    Vector3 h = Vector3::Zero();
    Matrix3 j0 = Matrix3::Zero();
    for (int j = kJoints - 1; j >= 0; --j) {
      const auto ju = static_cast<std::size_t>(j);
      const Scalar mj = p_.link_mass_kg[ju];
      const Vector3& c = k.com_m[ju];
      mass += mj;
      h += mj * c;
      j0 += k.inertia_kg_m2[ju];
      add_point_mass(mj, c, j0);
      const Vector3& zj = k.axis[ju];
      const Vector3 f = zj.cross(h) - mass * k.axis_moment_m[ju];
      Vector3 n0;
      n0.noalias() = j0 * zj;
      n0 -= h.cross(k.axis_moment_m[ju]);
      for (int i = 0; i <= j; ++i) {
        const auto iu = static_cast<std::size_t>(i);
        const Scalar mij = k.axis[iu].dot(n0) - f.dot(k.axis_moment_m[iu]);
        m(i, j) = mij;
        m(j, i) = mij;
      }
      m(j, j) += p_.armature_kg_m2[j];
    }
  }

  /// Bias forces b(q, q̇) = C(q, q̇)q̇ + g(q), N·m (Coriolis, centrifugal and
  /// gravity; no friction, no armature), by RNEA with q̈ = 0. Cannot fail. O(n).
  void bias(const Kinematics& k, const JointVector& qd_rad_s, JointVector& b) const noexcept {
    Vector3 f_link[kLinks];
    Vector3 n_link[kLinks];  // moment about the link's joint origin
    Vector3 w = Vector3::Zero();
    Vector3 wd = Vector3::Zero();
    Vector3 a_origin(Scalar(0), p_.gravity_m_s2, Scalar(0));  // base accelerates up = gravity down
    Vector3 o_prev = Vector3::Zero();
    for (int i = 0; i < kJoints; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      const Vector3 d = k.origin_m[iu] - o_prev;
      a_origin += wd.cross(d) + w.cross(w.cross(d));
      const Vector3 wz = k.axis[iu] * qd_rad_s[i];
      wd += w.cross(wz);
      w += wz;
      const Vector3 c = k.com_m[iu] - k.origin_m[iu];
      const Vector3 a_com = a_origin + wd.cross(c) + w.cross(w.cross(c));
      f_link[iu] = p_.link_mass_kg[iu] * a_com;
      Vector3 iw;
      iw.noalias() = k.inertia_kg_m2[iu] * w;
      Vector3 n;
      n.noalias() = k.inertia_kg_m2[iu] * wd;
      n_link[iu] = n + w.cross(iw) + c.cross(f_link[iu]);
      o_prev = k.origin_m[iu];
    }
    Vector3 f_child = Vector3::Zero();
    Vector3 n_child = Vector3::Zero();  // about the child's joint origin
    Vector3 o_child = Vector3::Zero();
    for (int i = kJoints - 1; i >= 0; --i) {
      const auto iu = static_cast<std::size_t>(i);
      const Vector3 n_total =
          n_link[iu] + n_child + (o_child - k.origin_m[iu]).cross(f_child);
      f_child += f_link[iu];
      n_child = n_total;
      o_child = k.origin_m[iu];
      b[i] = k.axis[iu].dot(n_total);
    }
  }

  /// Hand Jacobian in W: rows 0–2 ∂p_hand/∂q (m/rad), rows 3–5 the angular
  /// velocity per joint rate (1). Cannot fail. O(n).
  void hand_jacobian(const Kinematics& k, HandJacobian& jac) const noexcept {
    for (int j = 0; j < kJoints; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      jac.template block<3, 1>(0, j) = k.axis[ju].cross(k.hand_m - k.origin_m[ju]);
      jac.template block<3, 1>(3, j) = k.axis[ju];
    }
  }

  /// Hand angular velocity in W, rad/s: Σ z_j q̇_j. Cannot fail. O(n).
  void hand_angular_velocity(const Kinematics& k, const JointVector& qd_rad_s,
                             Vector3& w_rad_s) const noexcept {
    w_rad_s.setZero();
    for (int j = 0; j < kJoints; ++j) {
      w_rad_s += k.axis[static_cast<std::size_t>(j)] * qd_rad_s[j];
    }
  }

  /// Forward dynamics: solves M q̈ = τ − b − D q̇ for q̈ (rad/s²). Fails with
  /// kNonFiniteUpdate (qdd untouched) if M is not positive definite or the
  /// result is not finite. Cost: kinematics + CRBA + RNEA + 5×5 Cholesky.
  Status forward(const JointVector& q_rad, const JointVector& qd_rad_s,
                 const JointVector& tau_Nm, JointVector& qdd_rad_s2) const noexcept {
    Kinematics k;
    kinematics(q_rad, k);
    JointMatrix m;
    mass_matrix(k, m);
    JointVector b;
    bias(k, qd_rad_s, b);
    JointVector rhs = tau_Nm - b;
    rhs -= p_.damping_Nm_s_rad.cwiseProduct(qd_rad_s);
    JointVector qdd;
    if (!cholesky_solve(m, rhs, qdd) || !qdd.allFinite()) { return Status::kNonFiniteUpdate; }
    qdd_rad_s2 = qdd;
    return Status::kOk;
  }

  /// Kinetic energy ½ q̇ᵀ M q̇ (rotor armature included), J. Cannot fail. O(n²).
  Scalar kinetic_energy_J(const Kinematics& k, const JointVector& qd_rad_s) const noexcept {
    JointMatrix m;
    mass_matrix(k, m);
    JointVector mqd;
    mqd.noalias() = m * qd_rad_s;
    return Scalar(0.5) * qd_rad_s.dot(mqd);
  }

  /// Gravitational potential energy Σ m_i g y_com,i (zero at y = 0), J.
  /// Cannot fail. O(n).
  Scalar potential_energy_J(const Kinematics& k) const noexcept {
    Scalar e = Scalar(0);
    for (int i = 0; i < kJoints; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      e += p_.link_mass_kg[iu] * p_.gravity_m_s2 * k.com_m[iu].y();
    }
    return e;
  }

 private:
  // Rodrigues' formula: rotation by `angle` about unit `axis`.
  static void axis_rotation(const Vector3& axis, Scalar angle, Matrix3& r) noexcept {
    const Scalar s = std::sin(angle);
    const Scalar c = std::cos(angle);
    const Scalar t = Scalar(1) - c;
    const Scalar x = axis.x(), y = axis.y(), z = axis.z();
    r << t * x * x + c, t * x * y - s * z, t * x * z + s * y,
         t * x * y + s * z, t * y * y + c, t * y * z - s * x,
         t * x * z - s * y, t * y * z + s * x, t * z * z + c;
  }
  // out = R diag(d) Rᵀ = Σ_k d_k r_k r_kᵀ (r_k: columns of R), symmetric.
  static void rotate_diagonal(const Matrix3& r, const Vector3& d, Matrix3& out) noexcept {
    for (int a = 0; a < 3; ++a) {
      for (int b = a; b < 3; ++b) {
        const Scalar v = d[0] * r(a, 0) * r(b, 0) + d[1] * r(a, 1) * r(b, 1) + d[2] * r(a, 2) * r(b, 2);
        out(a, b) = v;
        out(b, a) = v;
      }
    }
  }
  // Solves m x = rhs for symmetric positive-definite m by an in-place
  // Cholesky factorisation of a copy. False if m is not positive definite.
  static bool cholesky_solve(JointMatrix m, const JointVector& rhs, JointVector& x) noexcept {
    for (int j = 0; j < kJoints; ++j) {
      Scalar d = m(j, j);
      for (int k = 0; k < j; ++k) { d -= m(j, k) * m(j, k); }
      if (!(d > Scalar(0))) { return false; }
      const Scalar ljj = std::sqrt(d);
      m(j, j) = ljj;
      const Scalar inv = Scalar(1) / ljj;
      for (int i = j + 1; i < kJoints; ++i) {
        Scalar v = m(i, j);
        for (int k = 0; k < j; ++k) { v -= m(i, k) * m(j, k); }
        m(i, j) = v * inv;
      }
    }
    for (int i = 0; i < kJoints; ++i) {  // L y = rhs
      Scalar v = rhs[i];
      for (int k = 0; k < i; ++k) { v -= m(i, k) * x[k]; }
      x[i] = v / m(i, i);
    }
    for (int i = kJoints - 1; i >= 0; --i) {  // Lᵀ x = y
      Scalar v = x[i];
      for (int k = i + 1; k < kJoints; ++k) { v -= m(k, i) * x[k]; }
      x[i] = v / m(i, i);
    }
    return true;
  }
  // inertia += m (|d|² I − d dᵀ)  (parallel-axis term of a point mass at d).
  static void add_point_mass(Scalar m, const Vector3& d, Matrix3& inertia) noexcept {
    const Scalar d2 = d.squaredNorm();
    inertia.diagonal().array() += m * d2;
    inertia.noalias() -= (m * d) * d.transpose();
  }

  Params p_;
};

}  // namespace iwpgpe::sim
