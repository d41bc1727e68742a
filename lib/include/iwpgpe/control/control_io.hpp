// iwpgpe/control/control_io.hpp — the plain-data input and output of one
// controller tick.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/control/phase.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// One sample of everything the controller reads, taken at the tick.
/// J joints; M task-specific measurements (reaching: hand position p_E in
/// the task frame, m; cart-pole: z m, ż m/s, θ rad, θ̇ rad/s).
template <typename Scalar, int J, int M>
struct ControlInput {
  std::uint32_t sequence = 0;   ///< must advance by one per tick (wraps); see ControllerConfig
  /// Sample time, s; must advance by about one period. Double whatever
  /// Scalar is: a float clock's resolution is coarser than a 1 ms period
  /// after 2^14 s (4.6 h), which would turn every tick into a stale-input
  /// fault. One double subtraction per tick, also on a single-precision MCU.
  double timestamp_s = 0;
  Eigen::Matrix<Scalar, J, 1> position_rad = Eigen::Matrix<Scalar, J, 1>::Zero();    ///< ψ
  Eigen::Matrix<Scalar, J, 1> velocity_rad_s = Eigen::Matrix<Scalar, J, 1>::Zero();  ///< ψ̇
  Eigen::Matrix<Scalar, M, 1> measurement = Eigen::Matrix<Scalar, M, 1>::Zero();
  /// τ^meas, N·m: the torque each drive delivered over the last period (its
  /// own sensor: the previous tick's command as the drive executed it).
  /// Read only where torque_valid has the joint's bit.
  Eigen::Matrix<Scalar, J, 1> torque_Nm = Eigen::Matrix<Scalar, J, 1>::Zero();
  /// Bit j set: torque_Nm[j] is a measurement (the drive has a torque
  /// sensor and reports it valid). 0 (the default): nothing measured, and
  /// the drive-torque check (tracking_monitor.hpp) is off for every joint.
  std::uint32_t torque_valid = 0;
  bool enable = false;          ///< external enable; false = e-stop
  static_assert(J >= 1 && J <= 32, "torque_valid has one bit per joint");
};

/// What the controller commands for the coming period.
template <typename Scalar, int J>
struct ControlOutput {
  Eigen::Matrix<Scalar, J, 1> desired_position_rad = Eigen::Matrix<Scalar, J, 1>::Zero();   ///< ψ^des
  Eigen::Matrix<Scalar, J, 1> desired_velocity_rad_s = Eigen::Matrix<Scalar, J, 1>::Zero(); ///< ψ̇^des
  Eigen::Matrix<Scalar, J, 1> torque_Nm = Eigen::Matrix<Scalar, J, 1>::Zero();              ///< τ, always finite
  Phase phase = Phase::kFault;      ///< the phase this tick ran in
  Status status = Status::kOk;      ///< this tick's worst event (kOk, a fault reason, a learner status)
  Status fault_reason = Status::kOk;///< while in kFault: why (latched at entry); else kOk
  std::uint32_t rollout_tick = 0;   ///< t ∈ [0, T) in kRollout, else 0
  std::uint32_t rollouts_completed = 0;  ///< rollouts that ran all T ticks (learning + evaluation)
  std::uint32_t updates = 0;        ///< update() calls made
  bool clamped = false;             ///< a ψ^des, ψ̇^des or τ limit acted this tick
};

}  // namespace iwpgpe::control
