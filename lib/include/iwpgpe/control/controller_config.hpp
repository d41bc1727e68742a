// iwpgpe/control/controller_config.hpp — run-time configuration of the tick
// controller: PD gains, limits, timing, homing and safety options, and the
// physically plausible ranges validate() accepts.
//
// Why ranges and not just "finite and positive": with every value inside
// them, no arithmetic of the tick can overflow in float (the worst products
// are K_P·(position span + 2·margin) ≤ 1e6 · 400 and K_D·(reading speed +
// commanded speed) ≤ 1e5 · 2000, far below FLT_MAX), and the homing path
// fits in kMaxHomingTicks ticks, so every output is finite by construction;
// the NaN-proof clamps (clamp.hpp) are a second line of defence.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// What the output does in kFault.
enum class FaultMode : std::uint8_t {
  kHoldPosture,  ///< PD to the posture latched at fault entry, ψ̇^des = 0 (zero torque if the reading is unusable)
  kZeroTorque,   ///< τ = 0
};

template <typename Scalar, int J>
struct ControllerConfig {
  using JointVector = Eigen::Matrix<Scalar, J, 1>;

  // ---- accepted ranges (inclusive), stated in physical terms ---------------
  static constexpr Scalar kMaxAbsPosition_rad = 100;      ///< |joint limit| ≤ 16 turns
  static constexpr Scalar kMaxVelocity_rad_s = 1000;      ///< any speed limit or threshold
  static constexpr Scalar kMinHomingSpeed_rad_s = static_cast<Scalar>(1e-3);
  static constexpr Scalar kMaxTorque_Nm = 10000;
  static constexpr Scalar kMaxStiffness_Nm_rad = 1e6;     ///< K_P
  static constexpr Scalar kMaxDamping_Nm_s_rad = 1e5;     ///< K_D
  static constexpr Scalar kMinPeriod_s = static_cast<Scalar>(1e-5);  ///< 100 kHz
  static constexpr Scalar kMaxPeriod_s = 1;
  static constexpr Scalar kMaxDuration_s = 3600;          ///< homing_min_duration_s, watchdog_timeout_s
  static constexpr std::uint32_t kMaxRolloutTicks = 1U << 24;  ///< 4.6 h at 1 kHz
  static constexpr std::uint32_t kMaxMissedTicks = 1U << 30;   ///< below the 2^31 "went back" threshold

  // ---- PD tracking: τ = −K_P(ψ − ψ^des) − K_D(ψ̇ − ψ̇^des) -------------------
  JointVector kp_Nm_rad = JointVector::Constant(static_cast<Scalar>(300));    ///< [0, kMaxStiffness_Nm_rad]
  JointVector kd_Nm_s_rad = JointVector::Constant(static_cast<Scalar>(30));   ///< [0, kMaxDamping_Nm_s_rad]

  // ---- limits enforced inside every tick, whatever θ says -------------------
  /// ψ^des ∈ [min, max]; |min|, |max| ≤ kMaxAbsPosition_rad, min < max.
  JointVector position_min_rad = JointVector::Constant(static_cast<Scalar>(-1));
  JointVector position_max_rad = JointVector::Constant(static_cast<Scalar>(1));
  JointVector velocity_max_rad_s = JointVector::Constant(static_cast<Scalar>(5)); ///< |ψ̇^des| ≤ this ∈ (0, kMaxVelocity_rad_s]
  JointVector torque_max_Nm = JointVector::Constant(static_cast<Scalar>(50));     ///< |τ| ≤ this ∈ (0, kMaxTorque_Nm]

  // ---- rollout --------------------------------------------------------------
  std::uint32_t rollout_ticks = 1000;                 ///< T ∈ [1, kMaxRolloutTicks] (paper: 1 s at 1 kHz)
  Scalar period_s = static_cast<Scalar>(0.001);       ///< control period ∈ [kMinPeriod_s, kMaxPeriod_s], integrates ψ^des
  Scalar discount = static_cast<Scalar>(0.999);       ///< γ ∈ (0, 1]

  // ---- homing ---------------------------------------------------------------
  JointVector start_posture_rad = JointVector::Zero();///< target of homing, within the limits
  Scalar homing_min_duration_s = static_cast<Scalar>(0.3);  ///< (0, kMaxDuration_s]
  /// Peak speed of the min-jerk path ∈ [kMinHomingSpeed_rad_s, kMaxVelocity_rad_s]; the longest
  /// path (across the widest joint range) must also fit in kMaxHomingTicks periods.
  Scalar homing_max_speed_rad_s = static_cast<Scalar>(2);
  Scalar settle_position_rad = static_cast<Scalar>(0.1);    ///< (0, 2·kMaxAbsPosition_rad]: |ψ − ψ_start|∞ to count as settled
  Scalar settle_velocity_rad_s = static_cast<Scalar>(0.05); ///< (0, kMaxVelocity_rad_s]: |ψ̇|∞ to count as settled
  std::uint32_t settle_ticks = 20;            ///< ≥ 1 consecutive settled ticks
  std::uint32_t settle_timeout_ticks = 5000;  ///< after the path ends; 0 = wait forever; exceeded → fault kOutOfRange

  // ---- input checks ---------------------------------------------------------
  bool check_sequence = true;    ///< stale if sequence does not advance; watchdog if it jumps by > 1 + max_missed_ticks
  bool check_timestamp = true;   ///< stale if timestamp does not advance; watchdog if it jumps by > watchdog_timeout_s
  std::uint32_t max_missed_ticks = 0;                        ///< [0, kMaxMissedTicks]
  Scalar watchdog_timeout_s = static_cast<Scalar>(0.0025);   ///< (period_s, kMaxDuration_s]
  /// A position reading outside [position_min − margin, position_max + margin]
  /// is implausible: fault kOutOfRange. ∈ [0, kMaxAbsPosition_rad].
  Scalar reading_margin_rad = static_cast<Scalar>(0.5);
  /// A velocity reading with |ψ̇| above this is implausible: fault kOutOfRange. ∈ (0, kMaxVelocity_rad_s].
  Scalar reading_velocity_max_rad_s = static_cast<Scalar>(100);
  FaultMode fault_mode = FaultMode::kHoldPosture;

  // ---- tracking monitor (tracking_monitor.hpp), every phase but kFault ------
  // Measured on the sim arm (tests/control/fault_loop.hpp: host-sim's limits,
  // these defaults, the default IW-PGPE learner), no faults, 100 seeds × 40
  // updates on each task, homing from the exact start state (host-sim) and
  // from where each rollout ended (the robot): 80 000 rollouts, 167 M ticks,
  //   IWPGPE_MEASURE_SEEDS=100 ./build/release/tests/control/test_control_faults "[.measure]"
  // (release, ≈ 7 min): |ψ^des − ψ| ≤ 0.80 rad — the torso reversing at the
  // 4.8 rad/s speed limit with its 150 N·m saturated lags that far; the other
  // joints ≤ 0.54 rad —, above 0.8 rad on at most 18 consecutive ticks, never
  // above 1.0 rad; in homing ≤ 0.29 rad. A position reading inside the
  // limits never stood still on a tick with a commanded motion (0 rad).
  // With the sim's torque sensors (sim/.../torque_sensor.hpp), 25 seeds × 40
  // updates, both homing modes: 10,000 rollouts a task, 64 M ticks (1 min 44 s,
  // 2026-12-18): position and velocity readings disagreed by ≤ 8.3e-5 rad
  // (velocity_consistency_rad 1e-3), a measured torque differed from the
  // command by ≤ 0.236 N·m beyond its 10 % (drive_torque_tolerance_Nm 0.5):
  // 0 faults.
  /// Fault kOutOfRange when |ψ^des − ψ| > tracking_error_max_rad on
  /// tracking_error_ticks consecutive ticks (a joint that does not follow).
  bool check_tracking = true;
  /// (0, 2·kMaxAbsPosition_rad]. 1 rad: 1.25 × the largest lag measured, and
  /// held 5 × longer than any lag above 0.8 rad. The lag of a healthy joint
  /// grows with the speed limit and shrinks with the torque limits: re-measure
  /// for other limits and gains.
  Scalar tracking_error_max_rad = 1;
  std::uint32_t tracking_error_ticks = 100;  ///< [1, kMaxRolloutTicks]: 0.1 s at 1 kHz
  /// Fault kStaleInput when a position reading strictly inside the limits
  /// has not changed at all while the command moved by more than
  /// stuck_reading_motion_rad since it last did (a frozen sensor).
  bool check_stuck_reading = true;
  /// (0, 2·kMaxAbsPosition_rad]. 0.05 rad: 500 steps of the CB-i bus's
  /// 1e-4 rad position resolution; 10 ticks at 4.8 rad/s, 100 at 0.5 rad/s.
  Scalar stuck_reading_motion_rad = static_cast<Scalar>(0.05);
  /// With check_stuck_reading, also kStaleInput when a joint's position and
  /// velocity readings disagree: |Σ (Δψ − ½(ψ̇ₖ + ψ̇ₖ₋₁)Δt)| > this, the sum
  /// leaky over TrackingMonitor::kConsistencyTicks, the ticks with a reading
  /// on or beyond a limit left out. A frozen position beside a moving joint's
  /// velocity, or a frozen velocity beside a position that accelerates,
  /// adds up the motion it misses; healthy readings add only their
  /// rounding. (0, 2·kMaxAbsPosition_rad]. 1e-3 rad: 10 steps of the CB-i
  /// bus's 1e-4 rad position resolution (the bus's 1e-3 rad/s velocity
  /// steps add < 1e-5 rad in a second). A drive whose velocity reading lags
  /// its position by δ adds up to δ·|Δψ̇| (2 ms × 5 rad/s = 0.01 rad):
  /// measure the robot's and raise this above it.
  Scalar velocity_consistency_rad = static_cast<Scalar>(1e-3);
  /// Fault kDriveMismatch when, on drive_mismatch_ticks consecutive ticks, a
  /// joint's measured torque (ControlInput::torque_Nm where torque_valid)
  /// differs from the torque commanded on the tick before by more than
  /// drive_torque_tolerance_Nm + drive_torque_tolerance_ratio·|τ_command|:
  /// a starved, limp or braked drive. Off for the joints without a valid
  /// measurement (torque_valid = 0: off everywhere).
  bool check_drive_torque = true;
  Scalar drive_torque_tolerance_Nm = static_cast<Scalar>(0.5);   ///< (0, kMaxTorque_Nm]
  Scalar drive_torque_tolerance_ratio = static_cast<Scalar>(0.1);///< [0, 1]
  std::uint32_t drive_mismatch_ticks = 3;                        ///< [1, kMaxRolloutTicks]

  /// kOk or kInvalidConfig (non-finite or outside the ranges above, start
  /// posture outside the limits, a homing path longer than kMaxHomingTicks).
  /// Cannot modify anything. O(J).
  Status validate() const noexcept {
    const auto in = [](Scalar x, Scalar lo, Scalar hi) { return x >= lo && x <= hi; };  // false for NaN
    const auto pos = [](Scalar x, Scalar hi) { return x > 0 && x <= hi; };              // false for NaN
    for (int i = 0; i < J; ++i) {
      if (!in(kp_Nm_rad[i], 0, kMaxStiffness_Nm_rad) || !in(kd_Nm_s_rad[i], 0, kMaxDamping_Nm_s_rad)) {
        return Status::kInvalidConfig;
      }
      if (!in(position_min_rad[i], -kMaxAbsPosition_rad, kMaxAbsPosition_rad) ||
          !in(position_max_rad[i], -kMaxAbsPosition_rad, kMaxAbsPosition_rad) ||
          !(position_min_rad[i] < position_max_rad[i]) ||
          !in(start_posture_rad[i], position_min_rad[i], position_max_rad[i])) {
        return Status::kInvalidConfig;
      }
      if (!pos(velocity_max_rad_s[i], kMaxVelocity_rad_s) || !pos(torque_max_Nm[i], kMaxTorque_Nm)) {
        return Status::kInvalidConfig;
      }
    }
    if (rollout_ticks < 1U || rollout_ticks > kMaxRolloutTicks || !in(period_s, kMinPeriod_s, kMaxPeriod_s) ||
        !pos(discount, 1)) {
      return Status::kInvalidConfig;
    }
    if (!pos(homing_min_duration_s, kMaxDuration_s) ||
        !in(homing_max_speed_rad_s, kMinHomingSpeed_rad_s, kMaxVelocity_rad_s) ||
        !pos(settle_position_rad, 2 * kMaxAbsPosition_rad) || !pos(settle_velocity_rad_s, kMaxVelocity_rad_s) ||
        settle_ticks < 1U) {
      return Status::kInvalidConfig;
    }
    const Scalar widest_rad = (position_max_rad - position_min_rad).maxCoeff();
    const Scalar path_ticks = MinJerkPath<Scalar, J>::period_count(widest_rad, homing_min_duration_s,
                                                                    homing_max_speed_rad_s, period_s);
    if (!(path_ticks <= static_cast<Scalar>(kMaxHomingTicks))) { return Status::kInvalidConfig; }
    if (max_missed_ticks > kMaxMissedTicks || !(watchdog_timeout_s > period_s) ||
        !(watchdog_timeout_s <= kMaxDuration_s)) {
      return Status::kInvalidConfig;
    }
    if (!in(reading_margin_rad, 0, kMaxAbsPosition_rad) || !pos(reading_velocity_max_rad_s, kMaxVelocity_rad_s)) {
      return Status::kInvalidConfig;
    }
    if (!pos(tracking_error_max_rad, 2 * kMaxAbsPosition_rad) || tracking_error_ticks < 1U ||
        tracking_error_ticks > kMaxRolloutTicks || !pos(stuck_reading_motion_rad, 2 * kMaxAbsPosition_rad) ||
        !pos(velocity_consistency_rad, 2 * kMaxAbsPosition_rad)) {
      return Status::kInvalidConfig;
    }
    if (!pos(drive_torque_tolerance_Nm, kMaxTorque_Nm) || !in(drive_torque_tolerance_ratio, 0, 1) ||
        drive_mismatch_ticks < 1U || drive_mismatch_ticks > kMaxRolloutTicks) {
      return Status::kInvalidConfig;
    }
    if (fault_mode != FaultMode::kHoldPosture && fault_mode != FaultMode::kZeroTorque) {
      return Status::kInvalidConfig;
    }
    return Status::kOk;
  }
};

// The robot's shape (5 joints), compiled once into the iwpgpe::control archive
// (src/control/instantiations.cpp): users of exactly these types link that
// object code instead of instantiating it again.
extern template struct ControllerConfig<float, 5>;
extern template struct ControllerConfig<double, 5>;

}  // namespace iwpgpe::control
