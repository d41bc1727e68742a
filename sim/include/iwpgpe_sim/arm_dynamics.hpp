// iwpgpe_sim/arm_dynamics.hpp — rigid-body dynamics of the 5-DOF arm:
// forward kinematics, composite-rigid-body mass matrix (CRBA), recursive
// Newton–Euler bias forces (RNEA with q̈ = 0), hand Jacobian, and forward
// dynamics q̈ = M⁻¹(τ − b − D q̇) by a fixed-size LDLᵀ solve. forward() is
// the hot path (4 calls per ArmPlant step): one fused pass of the same
// algorithms; the separate functions are the reference it is tested against.
//
// All quantities are expressed in the world frame W of
// iwpgpe/tasks/arm_model.hpp (x forward, y up, z right, origin at the centre
// of the torso joints); the joint frames and the hand point are that model's
// forward kinematics (tasks::ArmKinematics), the rest is the simulation's.
// Heap-free, exception-free; everything lives in fixed-size members or the
// caller's objects. Cost figures are for n = 5 joints.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "iwpgpe/status.hpp"
#include "iwpgpe/tasks/arm_model.hpp"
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

  using ModelKinematics = tasks::ArmKinematics<Scalar>;

  /// World-frame kinematics of every link at one posture: the model's joint
  /// frames and hand point (rotation, origin_m, axis, hand_m) and what the
  /// dynamics add.
  struct Kinematics : ModelKinematics::Frames {
    Vector3 axis_moment_m[kLinks];  ///< axis[i] × origin_m[i] (Plücker moment), m
    Vector3 com_m[kLinks];      ///< link i's centre of mass in W, m
    Matrix3 inertia_kg_m2[kLinks];  ///< link i's inertia about its COM, in W axes
  };

  /// Stores the parameters. Cannot fail (validation is ArmPlant::configure's
  /// job). O(1).
  /// Also classifies every joint axis once: an axis exactly equal to +x, +y
  /// or +z takes forward()'s coordinate-axis fast path, any other unit axis
  /// the general (Rodrigues) path; both give the same result to rounding.
  explicit ArmDynamics(const Params& params) noexcept : p_(params) {
    for (std::size_t i = 0; i < kLinks; ++i) {
      const Vector3& a = p_.joint_axis[i];
      axis_kind_[i] = -1;
      for (int c = 0; c < 3; ++c) {
        if (a == Vector3::Unit(c)) { axis_kind_[i] = c; }
      }
      has_offset_[i] = !p_.joint_offset_m[i].isZero(Scalar(0));
      // Inertia split for forward(): base = the moment shared by the most
      // axes, excess terms for the others (zero excesses dropped).
      const Vector3& d = p_.link_inertia_kg_m2[i];
      int b = 0;
      if (d[1] == d[2]) { b = 1; }
      inertia_base_[i] = d[b];
      inertia_terms_[i] = 0;
      for (int c = 0; c < 3; ++c) {
        if (c == b || d[c] == d[b]) { continue; }
        const auto t = static_cast<std::size_t>(inertia_terms_[i]++);
        inertia_col_[i][t] = c;
        inertia_excess_[i][t] = d[c] - d[b];
      }
    }
  }

  const Params& params() const noexcept { return p_; }

  /// Forward kinematics at `q_rad`: the model's frames
  /// (tasks::ArmKinematics::frames), then every link's COM, Plücker moment
  /// and world inertia. Cannot fail (non-finite in, non-finite out: callers
  /// check inputs). Cost: 5 sin/cos pairs + ~20 3×3 products.
  void kinematics(const JointVector& q_rad, Kinematics& k) const noexcept;

  /// Joint-space inertia matrix M(q), armature included on the diagonal,
  /// kg·m², by the composite-rigid-body algorithm. Cannot fail. O(n²).
  void mass_matrix(const Kinematics& k, JointMatrix& m) const noexcept;

  /// Bias forces b(q, q̇) = C(q, q̇)q̇ + g(q), N·m (Coriolis, centrifugal and
  /// gravity; no friction, no armature), by RNEA with q̈ = 0. Cannot fail. O(n).
  void bias(const Kinematics& k, const JointVector& qd_rad_s, JointVector& b) const noexcept;

  /// Hand Jacobian in W: rows 0–2 ∂p_hand/∂q (m/rad), rows 3–5 the angular
  /// velocity per joint rate (1). Cannot fail. O(n).
  void hand_jacobian(const Kinematics& k, HandJacobian& jac) const noexcept;

  /// Hand angular velocity in W, rad/s: Σ z_j q̇_j. Cannot fail. O(n).
  void hand_angular_velocity(const Kinematics& k, const JointVector& qd_rad_s,
                             Vector3& w_rad_s) const noexcept;

  /// Forward dynamics: solves M q̈ = τ − b − D q̇ for q̈ (rad/s²). Fails with
  /// kNonFiniteUpdate (qdd untouched) if M is not positive definite or the
  /// result is not finite. Same algorithms as kinematics() + mass_matrix() +
  /// bias() (agreeing with them to rounding), fused into one pass over flat
  /// scalars: coordinate-axis joints rotate two columns (12 products instead
  /// of 27), inertias are rotated as R·diag(I)·Rᵀ with symmetric storage,
  /// zero joint offsets are skipped, and M is factored by a square-root-free
  /// LDLᵀ interleaved with the CRBA. Cost: O(n) for the kinematics and the
  /// RNEA, O(n²) for the CRBA, O(n³) for the n × n LDLᵀ, n sin/cos pairs; no
  /// memory. Measured: see sim/README.md, "Benchmark".
  Status forward(const JointVector& q_rad, const JointVector& qd_rad_s,
                 const JointVector& tau_Nm, JointVector& qdd_rad_s2) const noexcept;

  /// forward() at the posture whose joint angles have sines `sin_q` and
  /// cosines `cos_q` (ArmPlant::step gets them by angle addition, see
  /// shift_angles()). Same failures and cost as forward() minus the 5 sin/cos.
  Status forward_sin_cos(const JointVector& sin_q, const JointVector& cos_q,
                         const JointVector& qd_rad_s, const JointVector& tau_Nm,
                         JointVector& qdd_rad_s2) const noexcept;

  /// sin(q + δ), cos(q + δ) from sin q, cos q by angle addition. |δ| ≤ 1/16
  /// rad (an RK4 stage moves a joint by ≤ ½·1 ms·q̇): sin δ, cos δ by their
  /// Taylor series to δ⁹ / δ⁸ (truncation < 1e-18 relative), else std::sin/cos.
  /// Agrees with std::sin(q + δ) to a few ulp. Cannot fail. O(n), no memory.
  static void shift_angles(const JointVector& sin_q, const JointVector& cos_q,
                           const JointVector& delta_rad, JointVector& sin_out,
                           JointVector& cos_out) noexcept;

  /// Kinetic energy ½ q̇ᵀ M q̇ (rotor armature included), J. Cannot fail. O(n²).
  Scalar kinetic_energy_J(const Kinematics& k, const JointVector& qd_rad_s) const noexcept;

  /// Gravitational potential energy Σ m_i g y_com,i (zero at y = 0), J.
  /// Cannot fail. O(n).
  Scalar potential_energy_J(const Kinematics& k) const noexcept;

 private:
  // r ← r · (rotation by the angle with cos c, sin s about the coordinate
  // axis k, where (A, B) = (k+1, k+2) mod 3): only columns A and B change.
  template <int A, int B>
  static void rotate_columns(Matrix3& r, Scalar c, Scalar s) noexcept {
    for (int a = 0; a < 3; ++a) {
      const Scalar ra = r(a, A);
      const Scalar rb = r(a, B);
      r(a, A) = c * ra + s * rb;
      r(a, B) = c * rb - s * ra;
    }
  }
  // out = u × v on flat 3-arrays.
  static void cross(const Scalar* u, const Scalar* v, Scalar* out) noexcept {
    out[0] = u[1] * v[2] - u[2] * v[1];
    out[1] = u[2] * v[0] - u[0] * v[2];
    out[2] = u[0] * v[1] - u[1] * v[0];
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
  static bool cholesky_solve(JointMatrix m, const JointVector& rhs, JointVector& x) noexcept;
  // inertia += m (|d|² I − d dᵀ)  (parallel-axis term of a point mass at d).
  static void add_point_mass(Scalar m, const Vector3& d, Matrix3& inertia) noexcept {
    const Scalar d2 = d.squaredNorm();
    inertia.diagonal().array() += m * d2;
    inertia.noalias() -= (m * d) * d.transpose();
  }

  Params p_;
  int axis_kind_[kLinks] = {};      // 0/1/2: axis is +x/+y/+z; −1: general
  bool has_offset_[kLinks] = {};    // joint_offset_m[i] ≠ 0
  Scalar inertia_base_[kLinks] = {};       // I_i = base E + Σ excess r_c r_cᵀ
  int inertia_terms_[kLinks] = {};         // 0, 1 or 2
  int inertia_col_[kLinks][2] = {};
  Scalar inertia_excess_[kLinks][2] = {};
};

// ---- member definitions ---------------------------------------------------
// Out of the class and not inline, so that a user of a scalar declared
// `extern template` below links the iwpgpe::sim archive's copy instead of
// instantiating it again (as iwpgpe/pgpe_learner.hpp's).

template <class Scalar>
void ArmDynamics<Scalar>::kinematics(const JointVector& q_rad, Kinematics& k) const noexcept {
  ModelKinematics::frames(p_, q_rad, k);
  for (std::size_t i = 0; i < kLinks; ++i) {
    k.com_m[i] = k.origin_m[i];
    k.com_m[i].noalias() += k.rotation[i] * p_.link_com_m[i];
    k.axis_moment_m[i] = k.axis[i].cross(k.origin_m[i]);
    rotate_diagonal(k.rotation[i], p_.link_inertia_kg_m2[i], k.inertia_kg_m2[i]);
  }
}

template <class Scalar>
void ArmDynamics<Scalar>::mass_matrix(const Kinematics& k, JointMatrix& m) const noexcept {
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

template <class Scalar>
void ArmDynamics<Scalar>::bias(const Kinematics& k, const JointVector& qd_rad_s, JointVector& b) const noexcept {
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

template <class Scalar>
void ArmDynamics<Scalar>::hand_jacobian(const Kinematics& k, HandJacobian& jac) const noexcept {
  for (int j = 0; j < kJoints; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    jac.template block<3, 1>(0, j) = k.axis[ju].cross(k.hand_m - k.origin_m[ju]);
    jac.template block<3, 1>(3, j) = k.axis[ju];
  }
}

template <class Scalar>
void ArmDynamics<Scalar>::hand_angular_velocity(const Kinematics& k, const JointVector& qd_rad_s,
                                                Vector3& w_rad_s) const noexcept {
  w_rad_s.setZero();
  for (int j = 0; j < kJoints; ++j) {
    w_rad_s += k.axis[static_cast<std::size_t>(j)] * qd_rad_s[j];
  }
}

template <class Scalar>
Status ArmDynamics<Scalar>::forward(const JointVector& q_rad, const JointVector& qd_rad_s,
                                    const JointVector& tau_Nm, JointVector& qdd_rad_s2) const noexcept {
  JointVector sin_q, cos_q;
  for (int i = 0; i < kJoints; ++i) {
    sin_q[i] = std::sin(q_rad[i]);
    cos_q[i] = std::cos(q_rad[i]);
  }
  return forward_sin_cos(sin_q, cos_q, qd_rad_s, tau_Nm, qdd_rad_s2);
}

template <class Scalar>
Status ArmDynamics<Scalar>::forward_sin_cos(const JointVector& sin_q, const JointVector& cos_q,
                                            const JointVector& qd_rad_s, const JointVector& tau_Nm,
                                            JointVector& qdd_rad_s2) const noexcept {
  // ---- kinematics (world frame W). Symmetric 3×3 stored as xx yy zz xy xz yz.
  Matrix3 r = Matrix3::Identity();
  Scalar o[3] = {Scalar(0), Scalar(0), Scalar(0)};
  Scalar z[kLinks][3], org[kLinks][3], mom[kLinks][3], com[kLinks][3], in[kLinks][6];
  Scalar rc[kLinks][3];  // com − org = R lc
  for (std::size_t i = 0; i < kLinks; ++i) {
    const int ii = static_cast<int>(i);
    if (has_offset_[i]) {
      const Vector3& off = p_.joint_offset_m[i];
      for (int a = 0; a < 3; ++a) {
        o[a] += r(a, 0) * off[0] + r(a, 1) * off[1] + r(a, 2) * off[2];
      }
    }
    const Scalar sn = sin_q[ii];
    const Scalar cs = cos_q[ii];
    switch (axis_kind_[i]) {
      case 0: rotate_columns<1, 2>(r, cs, sn); break;
      case 1: rotate_columns<2, 0>(r, cs, sn); break;
      case 2: rotate_columns<0, 1>(r, cs, sn); break;
      default: {
        const Vector3& ax = p_.joint_axis[i];
        Matrix3 rj;
        ModelKinematics::axis_rotation(ax, sn, cs, rj);
        Matrix3 rn;
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) {
            rn(a, b) = r(a, 0) * rj(0, b) + r(a, 1) * rj(1, b) + r(a, 2) * rj(2, b);
          }
        }
        r = rn;
        break;
      }
    }
    if (axis_kind_[i] >= 0) {
      const int kc = axis_kind_[i];
      for (int a = 0; a < 3; ++a) { z[i][a] = r(a, kc); }
    } else {
      const Vector3& ax = p_.joint_axis[i];
      for (int a = 0; a < 3; ++a) {
        z[i][a] = r(a, 0) * ax[0] + r(a, 1) * ax[1] + r(a, 2) * ax[2];
      }
    }
    const Vector3& lc = p_.link_com_m[i];
    for (int a = 0; a < 3; ++a) {
      org[i][a] = o[a];
      rc[i][a] = r(a, 0) * lc[0] + r(a, 1) * lc[1] + r(a, 2) * lc[2];
      com[i][a] = o[a] + rc[i][a];
    }
    cross(z[i], o, mom[i]);
    // R diag(d) Rᵀ = d_b E + Σ_{c ≠ b} (d_c − d_b) r_c r_cᵀ (r_c: columns of
    // R, orthonormal): 2 rank-one terms, or 1 if two moments are equal.
    const Scalar base = inertia_base_[i];
    Scalar* ip = in[i];
    ip[0] = base;
    ip[1] = base;
    ip[2] = base;
    ip[3] = Scalar(0);
    ip[4] = Scalar(0);
    ip[5] = Scalar(0);
    for (int t = 0; t < inertia_terms_[i]; ++t) {
      const int col = inertia_col_[i][t];
      const Scalar e = inertia_excess_[i][t];
      const Scalar u[3] = {r(0, col), r(1, col), r(2, col)};
      const Scalar eu[3] = {e * u[0], e * u[1], e * u[2]};
      ip[0] += eu[0] * u[0];
      ip[1] += eu[1] * u[1];
      ip[2] += eu[2] * u[2];
      ip[3] += eu[0] * u[1];
      ip[4] += eu[0] * u[2];
      ip[5] += eu[1] * u[2];
    }
  }

  // ---- CRBA (see mass_matrix()) fused with an LDLᵀ factorisation of M in
  // reversed joint order, m[a][b] = M(n−1−a, n−1−b): the CRBA produces M's
  // columns from the last joint down, so pivot `back` of the factorisation
  // can start as soon as CRBA step `back` is done (shorter dependency
  // chain). m[a][k] (a > k) holds W(a,k) = L(a,k) d_k until row a is the
  // pivot row, then L(a,k); dinv[k] = 1/d_k.
  Scalar m[kLinks][kLinks];
  Scalar dinv[kLinks];
  {
    Scalar mass = Scalar(0);
    Scalar h[3] = {Scalar(0), Scalar(0), Scalar(0)};
    Scalar j0[6] = {Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(0)};
    for (std::size_t back = 0; back < kLinks; ++back) {
      const std::size_t jn = kLinks - 1 - back;
      const Scalar mj = p_.link_mass_kg[jn];
      const Scalar* c = com[jn];
      mass += mj;
      const Scalar mc[3] = {mj * c[0], mj * c[1], mj * c[2]};
      for (int a = 0; a < 3; ++a) { h[a] += mc[a]; }
      for (int e = 0; e < 6; ++e) { j0[e] += in[jn][e]; }
      const Scalar md2 = mj * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
      j0[0] += md2 - mc[0] * c[0];
      j0[1] += md2 - mc[1] * c[1];
      j0[2] += md2 - mc[2] * c[2];
      j0[3] -= mc[0] * c[1];
      j0[4] -= mc[0] * c[2];
      j0[5] -= mc[1] * c[2];
      const Scalar* zj = z[jn];
      const Scalar* mj_mom = mom[jn];
      Scalar f[3];
      cross(zj, h, f);
      for (int a = 0; a < 3; ++a) { f[a] -= mass * mj_mom[a]; }
      Scalar hm[3];
      cross(h, mj_mom, hm);
      const Scalar n0[3] = {
          j0[0] * zj[0] + j0[3] * zj[1] + j0[4] * zj[2] - hm[0],
          j0[3] * zj[0] + j0[1] * zj[1] + j0[5] * zj[2] - hm[1],
          j0[4] * zj[0] + j0[5] * zj[1] + j0[2] * zj[2] - hm[2]};
      for (std::size_t i = 0; i <= jn; ++i) {
        m[kLinks - 1 - i][back] = (z[i][0] * n0[0] + z[i][1] * n0[1] + z[i][2] * n0[2]) -
                                  (f[0] * mom[i][0] + f[1] * mom[i][1] + f[2] * mom[i][2]);
      }
      m[back][back] += p_.armature_kg_m2[static_cast<int>(jn)];
      // LDLᵀ pivot j = back.
      const std::size_t j = back;
      Scalar lj[kLinks] = {};  // L(j, k), k < j (only k < j is read; zeroed so every path is defined)
      Scalar dj = m[j][j];
      for (std::size_t k = 0; k < j; ++k) {
        lj[k] = m[j][k] * dinv[k];
        dj -= m[j][k] * lj[k];
      }
      if (!(dj > Scalar(0))) { return Status::kNonFiniteUpdate; }
      dinv[j] = Scalar(1) / dj;
      for (std::size_t i = j + 1; i < kLinks; ++i) {
        Scalar v = m[i][j];
        for (std::size_t k = 0; k < j; ++k) { v -= m[i][k] * lj[k]; }
        m[i][j] = v;
      }
      for (std::size_t k = 0; k < j; ++k) { m[j][k] = lj[k]; }
    }
  }

  // ---- RNEA with q̈ = 0 (see bias()), rhs = τ − b − D q̇, and L y = rhs.
  Scalar x[kLinks];  // y of L y = rhs, then q̈, both in reversed joint order
  {
    Scalar f_link[kLinks][3];
    Scalar n_link[kLinks][3];
    Scalar w[3] = {Scalar(0), Scalar(0), Scalar(0)};
    Scalar wd[3] = {Scalar(0), Scalar(0), Scalar(0)};
    Scalar acc[3] = {Scalar(0), p_.gravity_m_s2, Scalar(0)};
    for (std::size_t i = 0; i < kLinks; ++i) {
      const int ii = static_cast<int>(i);
      if (has_offset_[i] && i > 0) {
        Scalar d[3];
        for (int a = 0; a < 3; ++a) { d[a] = org[i][a] - org[i - 1][a]; }
        Scalar t1[3], t2[3], t3[3];
        cross(wd, d, t1);
        cross(w, d, t2);
        cross(w, t2, t3);
        for (int a = 0; a < 3; ++a) { acc[a] += t1[a] + t3[a]; }
      }
      const Scalar qdi = qd_rad_s[ii];
      const Scalar wz[3] = {z[i][0] * qdi, z[i][1] * qdi, z[i][2] * qdi};
      Scalar t[3];
      cross(w, wz, t);
      for (int a = 0; a < 3; ++a) {
        wd[a] += t[a];
        w[a] += wz[a];
      }
      const Scalar* c = rc[i];
      Scalar t1[3], t2[3], t3[3];
      cross(wd, c, t1);
      cross(w, c, t2);
      cross(w, t2, t3);
      const Scalar mi = p_.link_mass_kg[i];
      for (int a = 0; a < 3; ++a) { f_link[i][a] = mi * (acc[a] + t1[a] + t3[a]); }
      const Scalar* ip = in[i];
      const Scalar iw[3] = {ip[0] * w[0] + ip[3] * w[1] + ip[4] * w[2],
                            ip[3] * w[0] + ip[1] * w[1] + ip[5] * w[2],
                            ip[4] * w[0] + ip[5] * w[1] + ip[2] * w[2]};
      const Scalar iwd[3] = {ip[0] * wd[0] + ip[3] * wd[1] + ip[4] * wd[2],
                             ip[3] * wd[0] + ip[1] * wd[1] + ip[5] * wd[2],
                             ip[4] * wd[0] + ip[5] * wd[1] + ip[2] * wd[2]};
      Scalar gyro[3], cf[3];
      cross(w, iw, gyro);
      cross(c, f_link[i], cf);
      for (int a = 0; a < 3; ++a) { n_link[i][a] = iwd[a] + gyro[a] + cf[a]; }
    }
    Scalar f_child[3] = {Scalar(0), Scalar(0), Scalar(0)};
    Scalar n_child[3] = {Scalar(0), Scalar(0), Scalar(0)};
    for (std::size_t back = 0; back < kLinks; ++back) {
      const std::size_t i = kLinks - 1 - back;
      const int ii = static_cast<int>(i);
      if (i + 1 < kLinks && has_offset_[i + 1]) {
        Scalar d[3], t[3];
        for (int a = 0; a < 3; ++a) { d[a] = org[i + 1][a] - org[i][a]; }
        cross(d, f_child, t);
        for (int a = 0; a < 3; ++a) { n_child[a] += t[a]; }
      }
      for (int a = 0; a < 3; ++a) {
        n_child[a] += n_link[i][a];
        f_child[a] += f_link[i][a];
      }
      const Scalar b = z[i][0] * n_child[0] + z[i][1] * n_child[1] + z[i][2] * n_child[2];
      // Forward substitution L y = rhs (reversed order, as m) fused here:
      // reversed row `back` needs exactly this joint's rhs.
      Scalar v = (tau_Nm[ii] - b) - p_.damping_Nm_s_rad[ii] * qd_rad_s[ii];
      for (std::size_t k = 0; k < back; ++k) { v -= m[back][k] * x[k]; }
      x[back] = v;
    }
  }

  for (std::size_t i = 0; i < kLinks; ++i) { x[i] *= dinv[i]; }  // D
  for (std::size_t back = 0; back < kLinks; ++back) {  // Lᵀ x = y
    const std::size_t i = kLinks - 1 - back;
    Scalar v = x[i];
    for (std::size_t k = i + 1; k < kLinks; ++k) { v -= m[k][i] * x[k]; }
    x[i] = v;
  }
  JointVector qdd;
  for (std::size_t i = 0; i < kLinks; ++i) { qdd[static_cast<int>(i)] = x[kLinks - 1 - i]; }
  if (!qdd.allFinite()) { return Status::kNonFiniteUpdate; }
  qdd_rad_s2 = qdd;
  return Status::kOk;
}

template <class Scalar>
void ArmDynamics<Scalar>::shift_angles(const JointVector& sin_q, const JointVector& cos_q,
                                       const JointVector& delta_rad, JointVector& sin_out,
                                       JointVector& cos_out) noexcept {
  for (int i = 0; i < kJoints; ++i) {
    const Scalar d = delta_rad[i];
    Scalar sd, cd;
    if (std::abs(d) <= Scalar(0.0625)) {
      const Scalar d2 = d * d;
      sd = d * (Scalar(1) - d2 * (Scalar(1) / Scalar(6)) * (Scalar(1) - d2 * (Scalar(1) / Scalar(20)) *
           (Scalar(1) - d2 * (Scalar(1) / Scalar(42)) * (Scalar(1) - d2 * (Scalar(1) / Scalar(72))))));
      // 1 − cos δ, kept separate so cos(q + δ) loses nothing when δ is tiny.
      const Scalar omc = d2 * (Scalar(1) / Scalar(2)) * (Scalar(1) - d2 * (Scalar(1) / Scalar(12)) *
                         (Scalar(1) - d2 * (Scalar(1) / Scalar(30)) * (Scalar(1) - d2 * (Scalar(1) / Scalar(56)))));
      sin_out[i] = sin_q[i] + (cos_q[i] * sd - sin_q[i] * omc);
      cos_out[i] = cos_q[i] - (sin_q[i] * sd + cos_q[i] * omc);
      continue;
    }
    sd = std::sin(d);
    cd = std::cos(d);
    sin_out[i] = sin_q[i] * cd + cos_q[i] * sd;
    cos_out[i] = cos_q[i] * cd - sin_q[i] * sd;
  }
}

template <class Scalar>
Scalar ArmDynamics<Scalar>::kinetic_energy_J(const Kinematics& k, const JointVector& qd_rad_s) const noexcept {
  JointMatrix m;
  mass_matrix(k, m);
  JointVector mqd;
  mqd.noalias() = m * qd_rad_s;
  return Scalar(0.5) * qd_rad_s.dot(mqd);
}

template <class Scalar>
Scalar ArmDynamics<Scalar>::potential_energy_J(const Kinematics& k) const noexcept {
  Scalar e = Scalar(0);
  for (int i = 0; i < kJoints; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    e += p_.link_mass_kg[iu] * p_.gravity_m_s2 * k.com_m[iu].y();
  }
  return e;
}

template <class Scalar>
bool ArmDynamics<Scalar>::cholesky_solve(JointMatrix m, const JointVector& rhs, JointVector& x) noexcept {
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

// Instantiated once, in sim/src/instantiations.cpp: users of these
// scalars do not compile them again.
extern template class ArmDynamics<float>;
extern template class ArmDynamics<double>;

}  // namespace iwpgpe::sim
