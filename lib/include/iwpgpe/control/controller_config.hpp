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

#include "iwpgpe/control/controller_schema.h"
#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/schema.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// What the output does in kFault.
enum class FaultMode : std::uint8_t {
  kHoldPosture,  ///< PD to the posture latched at fault entry, ψ̇^des = 0 (zero torque if the reading is unusable)
  kZeroTorque,   ///< τ = 0
};
/// Whether `m` is a declared FaultMode (one read from an int may not be). O(1).
constexpr bool declared(FaultMode m) noexcept { return m == FaultMode::kHoldPosture || m == FaultMode::kZeroTorque; }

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

  // ---- the fields: one member per row of iwpgpe/control/controller_schema.h
  // (in IWPGPE_CONTROLLER_TABLE_MEMBERS order, the layout before the table),
  // with its default; the rows say each field's meaning and range. PD
  // tracking τ = −K_P(ψ − ψ^des) − K_D(ψ̇ − ψ̇^des); limits enforced inside
  // every tick, whatever θ says; the rollout (T ticks, period, γ); homing to
  // the start posture and the settle check; the input checks; the tracking
  // monitor (tracking_monitor.hpp) with its defaults (why they are safe: the
  // schema's comment; measured figures: README.md) and the drive-torque check.
  IWPGPE_CONTROLLER_TABLE_MEMBERS(IWPGPE_SCHEMA_MEMBER)

  /// kOk or kInvalidConfig (non-finite or outside the ranges above, start
  /// posture outside the limits, a homing path longer than kMaxHomingTicks).
  /// Cannot modify anything. O(J).
  Status validate() const noexcept {
#define IWPGPE_CONTROLLER_CHECK_(...) IWPGPE_SCHEMA_CHECK(*this, Status::kInvalidConfig, __VA_ARGS__)
    // The rows of range ANY and HAND and the BOOL rows expand to in_range()
    // calls that are true by construction; every other row's refusal is
    // taken (tests/control/test_branches_guard_config.cpp).
    IWPGPE_CONTROLLER_TABLE(IWPGPE_CONTROLLER_CHECK_)  // GCOVR_EXCL_BR_LINE: those rows' refusals cannot be taken
#undef IWPGPE_CONTROLLER_CHECK_
    for (int i = 0; i < J; ++i) {
      if (!(position_min_rad[i] < position_max_rad[i]) ||
          !(start_posture_rad[i] >= position_min_rad[i] && start_posture_rad[i] <= position_max_rad[i])) {
        return Status::kInvalidConfig;
      }
    }
    const Scalar widest_rad = (position_max_rad - position_min_rad).maxCoeff();
    const Scalar path_ticks = MinJerkPath<Scalar, J>::period_count(widest_rad, homing_min_duration_s,
                                                                    homing_max_speed_rad_s, period_s);
    if (!(path_ticks <= static_cast<Scalar>(kMaxHomingTicks))) { return Status::kInvalidConfig; }
    if (!(watchdog_timeout_s > period_s) || !(watchdog_timeout_s <= kMaxDuration_s)) { return Status::kInvalidConfig; }
    return Status::kOk;
  }
};

// The robot's shape (5 joints), compiled once into the iwpgpe::control archive
// (src/control/instantiations.cpp): users of exactly these types link that
// object code instead of instantiating it again.
extern template struct ControllerConfig<float, 5>;
extern template struct ControllerConfig<double, 5>;

}  // namespace iwpgpe::control
