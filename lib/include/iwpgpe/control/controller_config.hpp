// iwpgpe/control/controller_config.hpp — run-time configuration of the tick
// controller: PD gains, limits, timing, homing and safety options.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// What the output does in kFault.
enum class FaultMode : std::uint8_t {
  kHoldPosture,  ///< PD to the posture latched at fault entry, ψ̇^des = 0 (zero torque if the input is not finite)
  kZeroTorque,   ///< τ = 0
};

template <typename Scalar, int J>
struct ControllerConfig {
  using JointVector = Eigen::Matrix<Scalar, J, 1>;

  // ---- PD tracking: τ = −K_P(ψ − ψ^des) − K_D(ψ̇ − ψ̇^des) -------------------
  JointVector kp_Nm_rad = JointVector::Constant(static_cast<Scalar>(300));
  JointVector kd_Nm_s_rad = JointVector::Constant(static_cast<Scalar>(30));

  // ---- limits enforced inside every tick, whatever θ says -------------------
  JointVector position_min_rad = JointVector::Constant(static_cast<Scalar>(-1));  ///< ψ^des ≥ this
  JointVector position_max_rad = JointVector::Constant(static_cast<Scalar>(1));   ///< ψ^des ≤ this
  JointVector velocity_max_rad_s = JointVector::Constant(static_cast<Scalar>(5)); ///< |ψ̇^des| ≤ this
  JointVector torque_max_Nm = JointVector::Constant(static_cast<Scalar>(50));     ///< |τ| ≤ this

  // ---- rollout --------------------------------------------------------------
  std::uint32_t rollout_ticks = 1000;                 ///< T ≥ 1 (paper: 1 s at 1 kHz)
  Scalar period_s = static_cast<Scalar>(0.001);       ///< control period (> 0), integrates ψ^des
  Scalar discount = static_cast<Scalar>(0.999);       ///< γ ∈ (0, 1]

  // ---- homing ---------------------------------------------------------------
  JointVector start_posture_rad = JointVector::Zero();///< target of homing, within the limits
  Scalar homing_min_duration_s = static_cast<Scalar>(0.3);  ///< > 0
  Scalar homing_max_speed_rad_s = static_cast<Scalar>(2);   ///< > 0: peak speed of the min-jerk path
  Scalar settle_position_rad = static_cast<Scalar>(0.1);    ///< > 0: |ψ − ψ_start|∞ to count as settled
  Scalar settle_velocity_rad_s = static_cast<Scalar>(0.05); ///< > 0: |ψ̇|∞ to count as settled
  std::uint32_t settle_ticks = 20;            ///< ≥ 1 consecutive settled ticks
  std::uint32_t settle_timeout_ticks = 5000;  ///< after the path ends; 0 = wait forever; exceeded → fault kOutOfRange

  // ---- input checks ---------------------------------------------------------
  bool check_sequence = true;    ///< stale if sequence does not advance; watchdog if it jumps by > 1 + max_missed_ticks
  bool check_timestamp = true;   ///< stale if timestamp does not advance; watchdog if it jumps by > watchdog_timeout_s
  std::uint32_t max_missed_ticks = 0;
  Scalar watchdog_timeout_s = static_cast<Scalar>(0.0025);  ///< > period_s
  FaultMode fault_mode = FaultMode::kHoldPosture;

  /// kOk or kInvalidConfig (non-finite or out-of-range value, start posture
  /// outside the limits). Cannot modify anything. O(J).
  Status validate() const noexcept {
    const auto pos = [](Scalar x) { return std::isfinite(x) && x > 0; };
    if (!kp_Nm_rad.allFinite() || !kd_Nm_s_rad.allFinite() || (kp_Nm_rad.array() < 0).any() ||
        (kd_Nm_s_rad.array() < 0).any()) {
      return Status::kInvalidConfig;
    }
    if (!position_min_rad.allFinite() || !position_max_rad.allFinite() ||
        (position_min_rad.array() >= position_max_rad.array()).any()) {
      return Status::kInvalidConfig;
    }
    if (!velocity_max_rad_s.allFinite() || !torque_max_Nm.allFinite() ||
        (velocity_max_rad_s.array() <= 0).any() || (torque_max_Nm.array() <= 0).any()) {
      return Status::kInvalidConfig;
    }
    if (!start_posture_rad.allFinite() || (start_posture_rad.array() < position_min_rad.array()).any() ||
        (start_posture_rad.array() > position_max_rad.array()).any()) {
      return Status::kInvalidConfig;
    }
    if (rollout_ticks < 1U || !pos(period_s) || !pos(discount) || discount > 1) { return Status::kInvalidConfig; }
    if (!pos(homing_min_duration_s) || !pos(homing_max_speed_rad_s) || !pos(settle_position_rad) ||
        !pos(settle_velocity_rad_s) || settle_ticks < 1U) {
      return Status::kInvalidConfig;
    }
    if (!pos(watchdog_timeout_s) || watchdog_timeout_s <= period_s) { return Status::kInvalidConfig; }
    if (fault_mode != FaultMode::kHoldPosture && fault_mode != FaultMode::kZeroTorque) {
      return Status::kInvalidConfig;
    }
    return Status::kOk;
  }
};

}  // namespace iwpgpe::control
