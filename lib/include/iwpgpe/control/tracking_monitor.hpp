// iwpgpe/control/tracking_monitor.hpp — does each joint follow its command?
// Two checks on the ticks the controller commands motion (every phase but
// kFault), for the faults the input guard cannot see because every sample
// is finite, fresh and plausible:
//
//  * stuck reading (kStaleInput): a joint's position reading has not
//    changed, not by one bit, while the command asked it to move by more
//    than stuck_reading_motion_rad since it last did (Σ |ψ̇^des| Δt over
//    the ticks since). A frozen encoder or bus value, or a joint held by a
//    brake with a noise-free sensor: from the readings alone the two look
//    the same. Readings on or beyond the position limits are exempt (the
//    joint may rest on a mechanical stop there).
//  * tracking error (kOutOfRange): |ψ^des − ψ| > tracking_error_max_rad on
//    tracking_error_ticks consecutive ticks: a joint that does not follow —
//    limp, torque-starved (the drive delivers far less than commanded), or
//    blocked — once the command has moved away from it by the bound.
//
// How fast, with the defaults, on the sim arm (tests/control/
// test_fault_injection.cpp): a frozen reading or a locked joint in 10-50
// ticks while the policy moves it; a limp or torque-starved joint only once
// its command leads it by 1 rad for 0.1 s — 500-800 ticks for a shoulder or
// elbow the policy swings, not at all for one it hardly moves.
//
// Not detected: a stuck reading while the command stands still (a still
// joint and a frozen sensor give the same samples) or on a position limit; a
// frozen velocity reading alone (only its effect on the position shows); a
// drive that delivers less torque but keeps the lag under the bound; any of
// these faults while it lasts less than the bounds take to fill. A fault that
// outlasts its rollout is caught by the homing after it, which the record
// waits for (phase.hpp), unless the homing does not show it either (a torso
// reading frozen near the start posture, a limp joint gravity brings home).
// Each changes the trajectory, so the rollout it touches is recorded with a
// return a healthy plant would not give: in random mixes of every kind (40
// seeds, test_fault_injection.cpp "[.corruption]"), 11.7 % of the records
// for faults of 1–400 ticks and 11.9 % for faults of 2–4 s — the samples do
// not say so without a plant model or a measured torque. Dropouts, repeated
// samples and NaN readings are the input guard's (input_guard.hpp): caught
// on the tick, never recorded.
// The defaults (controller_config.hpp) are measured against normal learning.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

template <typename Scalar, int J>
class TrackingMonitor {
 public:
  using JointVector = Eigen::Matrix<Scalar, J, 1>;
  using Config = ControllerConfig<Scalar, J>;

  /// Forgets the history: the next check() starts both checks afresh.
  /// Cannot fail. O(J).
  void reset() noexcept {
    has_previous_ = false;
    unchanged_motion_rad_.setZero();
    over_ticks_.setZero();
  }

  /// One commanding tick: `position_rad` the reading (finite), and the
  /// command computed from it, `desired_position_rad` (rad) and
  /// `desired_velocity_rad_s` (rad/s). Returns kStaleInput (stuck reading),
  /// kOutOfRange (tracking error), both as in the file comment, stale first;
  /// else kOk. A check switched off in `c` never fires. Cannot fail
  /// otherwise. O(J), no memory.
  Status check(const JointVector& position_rad, const JointVector& desired_position_rad,
               const JointVector& desired_velocity_rad_s, const Config& c) noexcept {
    // The configuration's scalars once (the loop writes this object's
    // floats, which the compiler must otherwise assume may alias them).
    const bool stuck_on = c.check_stuck_reading;
    const bool tracking_on = c.check_tracking;
    const Scalar stuck_motion_rad = c.stuck_reading_motion_rad;
    const Scalar period_s = c.period_s;
    const Scalar error_max_rad = c.tracking_error_max_rad;
    const std::uint32_t error_ticks = c.tracking_error_ticks;
    const Scalar* q_in = position_rad.data();
    Scalar* unchanged = unchanged_motion_rad_.data();
    Scalar* previous = previous_rad_.data();
    std::uint32_t* over = over_ticks_.data();
    Status s = Status::kOk;
    for (int i = 0; i < J; ++i) {
      const Scalar q = q_in[i];
      const bool inside = q > c.position_min_rad[i] && q < c.position_max_rad[i];
      if (!has_previous_ || !inside || q != previous[i]) { unchanged[i] = 0; }
      if (stuck_on) {
        if (unchanged[i] > stuck_motion_rad) { s = Status::kStaleInput; }
        // Bounded: the sum faults once above stuck_reading_motion_rad, and
        // each term is at most kMaxVelocity_rad_s · kMaxPeriod_s.
        unchanged[i] += std::abs(desired_velocity_rad_s[i]) * period_s;
      }
      if (std::abs(desired_position_rad[i] - q) > error_max_rad) {
        if (over[i] != UINT32_MAX) { ++over[i]; }
      } else {
        over[i] = 0;
      }
      if (tracking_on && s == Status::kOk && over[i] >= error_ticks) { s = Status::kOutOfRange; }
      previous[i] = q;
    }
    has_previous_ = true;
    return s;
  }

 private:
  JointVector previous_rad_ = JointVector::Zero();
  JointVector unchanged_motion_rad_ = JointVector::Zero();  ///< Σ|ψ̇^des|Δt since the reading last changed
  Eigen::Matrix<std::uint32_t, J, 1> over_ticks_ = Eigen::Matrix<std::uint32_t, J, 1>::Zero();
  bool has_previous_ = false;
};

// The robot's shape (5 joints), compiled once into the iwpgpe::control archive
// (src/control/instantiations.cpp).
extern template class TrackingMonitor<float, 5>;
extern template class TrackingMonitor<double, 5>;

}  // namespace iwpgpe::control
