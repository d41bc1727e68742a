// iwpgpe_sim/arm_plant.hpp — the 5-DOF CB-i-like arm as a plant stepped at
// the 1 kHz control rate.
//
// Integrator: classic 4-stage Runge–Kutta (RK4) over one 1 ms control
// period, the commanded torque held constant over the period (zero-order
// hold), joint viscous friction evaluated inside every stage. This is the
// same scheme as MuJoCo's integrator="RK4" with timestep 0.001 and the torque
// applied as qfrc_applied, which the tests cross-check.
//
// Limits (applied after the RK4 step, not inside it):
//  * torque: commands beyond ±torque_max_Nm are saturated; step() reports
//    kOutOfRange but still steps with the saturated torque;
//  * velocity: each joint rate is clipped to ±velocity_max_rad_s;
//  * position: a joint that passes a hard stop is put back on the stop and
//    its velocity into the stop is removed (perfectly inelastic stop).
//    Velocity clipping and stops are physics, not errors: step() returns kOk
//    and limit_events() counts them.
//
// Frame convention: see arm_params.hpp (W: x forward, y up, z right, origin
// at the centre of the torso joints). Heap-free and exception-free.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "iwpgpe/status.hpp"
#include "iwpgpe_sim/arm_dynamics.hpp"
#include "iwpgpe_sim/arm_params.hpp"

namespace iwpgpe::sim {

template <class Scalar>
class ArmPlant {
 public:
  static constexpr int kJoints = 5;
  static_assert(ArmParams<Scalar>::kJoints == kJoints, "params and plant disagree");
  using Params = ArmParams<Scalar>;
  using Dynamics = ArmDynamics<Scalar>;
  using JointVector = Eigen::Matrix<Scalar, kJoints, 1>;
  using JointMatrix = Eigen::Matrix<Scalar, kJoints, kJoints>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using HandJacobian = typename Dynamics::HandJacobian;

  /// One control period, s.
  static constexpr Scalar kStep_s = Scalar(0.001);

  /// Builds the plant with the default CB-i-like parameters, at rest in the
  /// zero posture. Cannot fail. O(1).
  ArmPlant() noexcept : dyn_(default_arm_params<Scalar>()) {}

  /// Replaces the parameters (state reset to the zero posture at rest).
  /// Fails with kNonFiniteInput if any value is NaN/Inf and kInvalidConfig if
  /// a mass, armature, damping, limit or g is negative, a limit range is
  /// empty, a link mass/inertia is not positive or an axis is not unit;
  /// on failure the plant is unchanged. O(n).
  Status configure(const Params& params) noexcept;

  /// Sets the state. Fails with kNonFiniteInput (NaN/Inf) or kOutOfRange
  /// (outside the position or velocity limits); on failure the state is
  /// unchanged. O(n).
  Status reset(const JointVector& position_rad, const JointVector& velocity_rad_s) noexcept;

  /// Advances the state by one control period (1 ms) under `torque_Nm`
  /// (N·m, held constant). NaN/Inf torque: kNonFiniteInput, state unchanged.
  /// Torque beyond the limits: saturated, stepped, kOutOfRange returned.
  /// If the integration itself produced a non-finite state (never observed
  /// with valid parameters): kNonFiniteUpdate, state unchanged.
  /// Cost: 4 forward-dynamics evaluations (each kinematics + CRBA + RNEA +
  /// 5×5 LDLᵀ, fused in ArmDynamics::forward_sin_cos), sin/cos by angle
  /// addition (5 std::sin/cos every 64th step); no memory. Measured: see
  /// sim/README.md, "Benchmark".
  Status step(const JointVector& torque_Nm) noexcept;

  /// Joint positions, rad. Cannot fail. O(1).
  const JointVector& position_rad() const noexcept { return q_; }
  /// Joint velocities, rad/s. Cannot fail. O(1).
  const JointVector& velocity_rad_s() const noexcept { return qd_; }
  /// The torque the last successful step() applied (the command saturated
  /// at ±torque_max_Nm), N·m: what a drive's torque sensor measures; zero
  /// before the first step, not changed by reset() (a reset moves the arm,
  /// not the drives). Cannot fail. O(1).
  const JointVector& applied_torque_Nm() const noexcept { return applied_Nm_; }
  /// Hand (palm centre) position in W, m. Cannot fail. O(kinematics).
  Vector3 hand_position_m() const noexcept {
    typename Dynamics::Kinematics k;
    dyn_.kinematics(q_, k);
    return k.hand_m;
  }
  /// Hand angular velocity in W, rad/s. Cannot fail. O(kinematics).
  Vector3 hand_angular_velocity_rad_s() const noexcept {
    typename Dynamics::Kinematics k;
    return hand_angular_velocity_with_kinematics(k);
  }
  /// Hand angular velocity in the hand's own frame (link 4, the frame a
  /// rigidly held gyro measures in), rad/s. Its z component is the Wii
  /// remote's pitch rate used by WiiCartPoleRig. Cannot fail. O(kinematics).
  Vector3 hand_angular_velocity_local_rad_s() const noexcept {
    typename Dynamics::Kinematics k;
    const Vector3 w = hand_angular_velocity_with_kinematics(k);
    Vector3 local;
    local.noalias() = k.rotation[kJoints - 1].transpose() * w;
    return local;
  }

  /// M(q) at the current posture (armature included), kg·m². Cannot fail. O(n²).
  void mass_matrix(JointMatrix& m_out) const noexcept {
    typename Dynamics::Kinematics k;
    dyn_.kinematics(q_, k);
    dyn_.mass_matrix(k, m_out);
  }
  /// Bias forces C(q,q̇)q̇ + g(q) at the current state, N·m (friction
  /// excluded). Cannot fail. O(n).
  void bias_forces(JointVector& b_out) const noexcept {
    typename Dynamics::Kinematics k;
    dyn_.kinematics(q_, k);
    dyn_.bias(k, qd_, b_out);
  }
  /// Hand Jacobian in W (rows: linear m/rad, then angular) at the current
  /// posture. Cannot fail. O(n).
  void hand_jacobian(HandJacobian& jac_out) const noexcept {
    typename Dynamics::Kinematics k;
    dyn_.kinematics(q_, k);
    dyn_.hand_jacobian(k, jac_out);
  }
  /// Total mechanical energy (kinetic incl. rotors + gravity potential), J.
  /// Cannot fail. O(n²).
  Scalar energy_J() const noexcept {
    typename Dynamics::Kinematics k;
    dyn_.kinematics(q_, k);
    return dyn_.kinetic_energy_J(k, qd_) + dyn_.potential_energy_J(k);
  }

  const Params& params() const noexcept { return dyn_.params(); }
  const Dynamics& dynamics() const noexcept { return dyn_; }
  /// Every status this plant returned, counted. Cannot fail. O(1).
  const StatusCounters& counters() const noexcept { return counters_; }
  /// Number of (joint, step) pairs where a velocity clip or a hard stop acted.
  std::uint32_t limit_events() const noexcept { return limit_events_; }

 private:
  /// Hand angular velocity in W, rad/s, with the kinematics at the current
  /// q left in `k` (the local one needs the hand's rotation from them too).
  /// The one computation behind both public hand_angular_velocity_*().
  /// Cannot fail. O(kinematics).
  Vector3 hand_angular_velocity_with_kinematics(typename Dynamics::Kinematics& k) const noexcept {
    dyn_.kinematics(q_, k);
    Vector3 w;
    dyn_.hand_angular_velocity(k, qd_, w);
    return w;
  }
  static Status validate(const Params& p) noexcept;

  void refresh_trig() noexcept {
    for (int i = 0; i < kJoints; ++i) {
      sin_q_[i] = std::sin(q_[i]);
      cos_q_[i] = std::cos(q_[i]);
    }
    trig_age_ = 0;
  }

  void apply_limits(const Params& p, JointVector& q, JointVector& qd) noexcept;

  Dynamics dyn_;
  JointVector q_ = JointVector::Zero();
  JointVector qd_ = JointVector::Zero();
  JointVector applied_Nm_ = JointVector::Zero();
  StatusCounters counters_;
  std::uint32_t limit_events_ = 0;
  static constexpr std::uint32_t kTrigRefresh = 64;  // steps between exact sin/cos of q_
  JointVector sin_q_ = JointVector::Zero();  // sin/cos of q_, carried by step()
  JointVector cos_q_ = JointVector::Ones();
  std::uint32_t trig_age_ = 0;  // steps since refresh_trig()
};

// ---- member definitions ---------------------------------------------------
// Out of the class and not inline, so that a user of a scalar declared
// `extern template` below links the iwpgpe::sim archive's copy instead of
// instantiating it again (as iwpgpe/pgpe_learner.hpp's).

template <class Scalar>
Status ArmPlant<Scalar>::configure(const Params& params) noexcept {
  const Status s = validate(params);
  if (s != Status::kOk) { return counters_.note(s); }
  dyn_ = Dynamics(params);
  q_.setZero();
  qd_.setZero();
  q_ = q_.cwiseMax(params.position_min_rad).cwiseMin(params.position_max_rad);
  refresh_trig();
  return counters_.note(Status::kOk);
}

template <class Scalar>
Status ArmPlant<Scalar>::reset(const JointVector& position_rad, const JointVector& velocity_rad_s) noexcept {
  if (!position_rad.allFinite() || !velocity_rad_s.allFinite()) {
    return counters_.note(Status::kNonFiniteInput);
  }
  const Params& p = dyn_.params();
  if ((position_rad.array() < p.position_min_rad.array()).any() ||
      (position_rad.array() > p.position_max_rad.array()).any() ||
      (velocity_rad_s.cwiseAbs().array() > p.velocity_max_rad_s.array()).any()) {
    return counters_.note(Status::kOutOfRange);
  }
  q_ = position_rad;
  refresh_trig();
  qd_ = velocity_rad_s;
  return counters_.note(Status::kOk);
}

template <class Scalar>
Status ArmPlant<Scalar>::step(const JointVector& torque_Nm) noexcept {
  if (!torque_Nm.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
  const Params& p = dyn_.params();
  const JointVector tau = torque_Nm.cwiseMax(-p.torque_max_Nm).cwiseMin(p.torque_max_Nm);
  const bool saturated = (tau.array() != torque_Nm.array()).any();

  const Scalar h = kStep_s;
  const Scalar half = Scalar(0.5) * h;
  // sin/cos of the stage postures q_ + δ by angle addition from sin/cos of
  // q_ (same values to a few ulp). sin/cos of q_ itself are carried from
  // step to step the same way and recomputed exactly every kTrigRefresh
  // steps, so rounding cannot drift: 5 sin/cos per 64 steps instead of 20
  // per step.
  if (trig_age_ >= kTrigRefresh) { refresh_trig(); }
  const JointVector& s0 = sin_q_;
  const JointVector& c0 = cos_q_;
  JointVector sn, cs;
  JointVector a1, a2, a3, a4;
  Status s = dyn_.forward_sin_cos(s0, c0, qd_, tau, a1);
  Dynamics::shift_angles(s0, c0, half * qd_, sn, cs);
  const JointVector v2 = qd_ + half * a1;
  if (s == Status::kOk) { s = dyn_.forward_sin_cos(sn, cs, v2, tau, a2); }
  Dynamics::shift_angles(s0, c0, half * v2, sn, cs);
  const JointVector v3 = qd_ + half * a2;
  if (s == Status::kOk) { s = dyn_.forward_sin_cos(sn, cs, v3, tau, a3); }
  Dynamics::shift_angles(s0, c0, h * v3, sn, cs);
  const JointVector v4 = qd_ + h * a3;
  if (s == Status::kOk) { s = dyn_.forward_sin_cos(sn, cs, v4, tau, a4); }
  if (s != Status::kOk) { return counters_.note(s); }
  const Scalar sixth = h / Scalar(6);
  JointVector q_new = q_ + sixth * (qd_ + Scalar(2) * v2 + Scalar(2) * v3 + v4);
  JointVector qd_new = qd_ + sixth * (a1 + Scalar(2) * a2 + Scalar(2) * a3 + a4);
  if (!q_new.allFinite() || !qd_new.allFinite()) {
    return counters_.note(Status::kNonFiniteUpdate);
  }
  apply_limits(p, q_new, qd_new);
  Dynamics::shift_angles(s0, c0, JointVector(q_new - q_), sn, cs);
  sin_q_ = sn;
  cos_q_ = cs;
  ++trig_age_;
  q_ = q_new;
  qd_ = qd_new;
  applied_Nm_ = tau;
  return counters_.note(saturated ? Status::kOutOfRange : Status::kOk);
}

template <class Scalar>
Status ArmPlant<Scalar>::validate(const Params& p) noexcept {
  bool finite = p.hand_offset_m.allFinite() && p.armature_kg_m2.allFinite() &&
                p.damping_Nm_s_rad.allFinite() && p.position_min_rad.allFinite() &&
                p.position_max_rad.allFinite() && p.velocity_max_rad_s.allFinite() &&
                p.torque_max_Nm.allFinite() && std::isfinite(p.gravity_m_s2);
  bool valid = true;
  for (int i = 0; i < kJoints; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    finite = finite && p.joint_offset_m[iu].allFinite() && p.joint_axis[iu].allFinite() &&
             std::isfinite(p.link_mass_kg[iu]) && p.link_com_m[iu].allFinite() &&
             p.link_inertia_kg_m2[iu].allFinite();
    valid = valid && p.link_mass_kg[iu] > Scalar(0) &&
            (p.link_inertia_kg_m2[iu].array() > Scalar(0)).all() &&
            std::abs(p.joint_axis[iu].norm() - Scalar(1)) < Scalar(1e-4);
  }
  if (!finite) { return Status::kNonFiniteInput; }
  valid = valid && (p.armature_kg_m2.array() >= Scalar(0)).all() &&
          (p.damping_Nm_s_rad.array() >= Scalar(0)).all() &&
          (p.position_min_rad.array() < p.position_max_rad.array()).all() &&
          (p.velocity_max_rad_s.array() > Scalar(0)).all() &&
          (p.torque_max_Nm.array() > Scalar(0)).all() && p.gravity_m_s2 >= Scalar(0);
  return valid ? Status::kOk : Status::kInvalidConfig;
}

template <class Scalar>
void ArmPlant<Scalar>::apply_limits(const Params& p, JointVector& q, JointVector& qd) noexcept {
  for (int i = 0; i < kJoints; ++i) {
    bool hit = false;
    if (qd[i] > p.velocity_max_rad_s[i]) { qd[i] = p.velocity_max_rad_s[i]; hit = true; }
    if (qd[i] < -p.velocity_max_rad_s[i]) { qd[i] = -p.velocity_max_rad_s[i]; hit = true; }
    if (q[i] > p.position_max_rad[i]) {
      q[i] = p.position_max_rad[i];
      if (qd[i] > Scalar(0)) { qd[i] = Scalar(0); }
      hit = true;
    }
    if (q[i] < p.position_min_rad[i]) {
      q[i] = p.position_min_rad[i];
      if (qd[i] < Scalar(0)) { qd[i] = Scalar(0); }
      hit = true;
    }
    if (hit && limit_events_ != UINT32_MAX) { ++limit_events_; }
  }
}

// Instantiated once, in sim/src/instantiations.cpp: users of these
// scalars do not compile them again.
extern template class ArmPlant<float>;
extern template class ArmPlant<double>;

}  // namespace iwpgpe::sim
