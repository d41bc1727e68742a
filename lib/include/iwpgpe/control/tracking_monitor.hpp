// iwpgpe/control/tracking_monitor.hpp — does each joint follow its command,
// and do its readings agree with each other? Four checks on the ticks the
// controller commands motion (every phase but kFault), for the faults the
// input guard cannot see because every sample is finite, fresh and
// plausible:
//
//  * stuck reading (kStaleInput): a joint's position reading has not
//    changed, not by one bit, while the command asked it to move by more
//    than stuck_reading_motion_rad since it last did (Σ |ψ̇^des| Δt over
//    the ticks since). Readings on or beyond the position limits are exempt
//    (the joint may rest on a mechanical stop there).
//  * position/velocity consistency (kStaleInput, part of
//    check_stuck_reading): in rollout and homing, the position's change
//    against the velocity readings, Σ (Δψ − ψ̇ Δt) by both end-point rules
//    (backward: ψ̇ₖ, forward: ψ̇ₖ₋₁), leaky over kConsistencyTicks; both
//    beyond ±velocity_consistency_rad on the same side: a frozen position
//    beside a live velocity, or a frozen velocity beside a position that
//    accelerates, whatever the command does. Any sensor whose velocity lies
//    between the two rules (an encoder's backward difference, a continuous
//    plant's trapezoid) passes. A tick that starts or ends on a hard stop
//    adds only what exceeds twice the period's motion at the faster
//    reading (or the speed limit): a reading frozen on the stop while the
//    joint leaves it shows on the tick it reads again.
//  * drive torque (kDriveMismatch): where ControlInput::torque_valid says a
//    drive measures its torque, |τ^meas − τ_command(previous tick)| >
//    drive_torque_tolerance_Nm + drive_torque_tolerance_ratio·|τ_command| on
//    drive_mismatch_ticks consecutive ticks: a limp, locked (braked) or
//    starved drive, from its first ticks, whether or not the joint lags.
//  * tracking error (kOutOfRange): |ψ^des − ψ| > tracking_error_max_rad on
//    tracking_error_ticks consecutive ticks: a joint that does not follow —
//    limp, torque-starved or blocked — once the command has moved away from
//    it by the bound (the only plant-fault check without torque sensors).
//
// How fast: each check faults on the tick its condition has held for its
// ticks (drive_mismatch_ticks, tracking_error_ticks) or its missed motion
// has reached its bound; a limp or starved joint without torque sensors
// only once its command leads it by tracking_error_max_rad, not at all for
// one the policy hardly moves. Measured on the sim arm
// (tests/control/test_fault_injection.cpp): see README.md, 'Never losing the
// experience: checkpoints, storage, resume', the fault-injection item.
//
// Not detected: a stuck reading that misses less than the bounds (a joint
// at rest or slow, a fault of a few ticks: 1e-3 rad of missed motion); a
// drive that delivers less torque than commanded by less than the tolerance
// (small commands, or a mild loss); any fault while it lasts less than the
// check's ticks. Each changes the trajectory, so the rollout it touches is
// recorded with a return a healthy plant would not give. Two of them cannot
// be told from a healthy robot by any check on these readings, and are
// bounded instead (test_fault_injection.cpp, "bounded, not detected", on the
// sim, measured on 1,200 scenarios each): a drive delivering half its
// torque on a joint whose commands stay under 1.25 N·m (the missing torque
// within the tolerance, on lightly loaded joints below the sensors'
// unknown offsets) changes a recorded return by ≤ 7.4e-4 (relative); a
// reading frozen on a rollout's last 5 ticks (its missed motion below the
// CB-i bus's 1e-4 rad position step) by ≤ 1.5e-6. How many records these
// faults corrupt in random mixes of every kind, before and with these
// checks (test_fault_injection.cpp "[.corruption]"), and by how much,
// measured: see README.md, 'Never losing the experience: checkpoints,
// storage, resume', the corruption table. Dropouts, repeated samples and NaN
// readings are the input guard's (input_guard.hpp): caught on the tick,
// never recorded.
// The defaults (controller_schema.h) lie above what fault-free learning
// reaches; measured: the same README item.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// `DriveTorque` false: the build for drives without torque sensors — the
/// drive-torque check is compiled out (torque_Nm, torque_valid and
/// check_drive_torque are never read, kDriveMismatch never returned), the
/// other three checks find the same as with it, tick for tick
/// (tests/control/test_checks_cost_rewrite.cpp). TickController takes it as its third
/// template argument; the C ABI's IWPGPE_C_DRIVE_TORQUE=0 (iwpgpe_c/iwpgpe.h).
template <typename Scalar, int J, bool DriveTorque = true>
class TrackingMonitor {
 public:
  using JointVector = Eigen::Matrix<Scalar, J, 1>;
  using Config = ControllerConfig<Scalar, J>;
  static_assert(J >= 1 && J <= 32, "one bit per joint in the previous reading's flags");
  /// The velocity-consistency sum forgets with a time constant of this many
  /// ticks (1 s at 1 kHz): long enough to add up a fault's missing motion,
  /// short enough that rounding in healthy readings cannot add up for hours.
  static constexpr int kConsistencyTicks = 1000;
  static constexpr bool kDriveTorque = DriveTorque;

  /// Forgets the history: the next check() starts every check afresh (no
  /// previous reading, no previous command). Cannot fail. O(J).
  void reset() noexcept {
    has_previous_ = false;
    was_continuous_ = false;
    unchanged_motion_rad_.setZero();
    consistency_back_rad_.setZero();
    consistency_forward_rad_.setZero();
    over_ticks_.setZero();
    mismatch_ticks_.setZero();
  }

  /// One commanding tick. `in`: the sample (any struct with position_rad,
  /// velocity_rad_s, torque_Nm, torque_valid as ControlInput; finite where
  /// read); `out`: the command computed from it (desired_position_rad rad,
  /// desired_velocity_rad_s rad/s, torque_Nm N·m, already inside the
  /// limits); `elapsed_ticks`: the periods since the previous check()'s
  /// sample (1 + the ticks a loop that tolerates gaps missed, as
  /// InputGuard::elapsed_ticks(); the robot held the previous command over
  /// them): the consistency sums take Δψ over that many periods against
  /// ψ̇ · elapsed_ticks · period_s. Returns, first finding wins: kStaleInput
  /// (stuck reading, either form), kDriveMismatch (drive torque), kOutOfRange (tracking error), as in
  /// the file comment; else kOk. A check switched off in `c` never fires.
  /// Cannot fail otherwise. O(J), no memory: one pass over the joints for
  /// all four checks; whether this reading lies inside the position limits
  /// is kept as a bit for the next tick, not recomputed from the stored
  /// reading (a change of the limits in `c` between two calls without a
  /// reset() takes effect for the previous reading on the call after).
  template <class Input, class Output>
  Status check(const Input& in, const Output& out, const Config& c, bool continuous,
               std::uint32_t elapsed_ticks = 1) noexcept {
    // The configuration's scalars once (the loop writes this object's
    // floats, which the compiler must otherwise assume may alias them).
    const bool stuck_on = c.check_stuck_reading;
    const bool tracking_on = c.check_tracking;
    const Scalar stuck_motion_rad = c.stuck_reading_motion_rad;
    const Scalar consistency_rad = c.velocity_consistency_rad;
    constexpr Scalar kKeep = static_cast<Scalar>(1) - static_cast<Scalar>(1) / static_cast<Scalar>(kConsistencyTicks);
    const Scalar period_s = c.period_s;
    // Exactly period_s for a sample one period after the last (x · 1 = x).
    const Scalar step_s = period_s * static_cast<Scalar>(elapsed_ticks);
    const Scalar error_max_rad = c.tracking_error_max_rad;
    const std::uint32_t error_ticks = c.tracking_error_ticks;
    // The sums' terms: only between two `continuous` ticks (below). When the
    // last check() was not continuous (or there was none: reset()), both
    // sums hold 0, so kKeep · 0 + 0 = 0 is what they become: no arithmetic.
    const bool summing = continuous && was_continuous_;
    const bool fresh = !has_previous_;
    // Bit i: the previous reading of joint i was not strictly inside its
    // limits (read only when summing, i.e. when there was one).
    const std::uint32_t previous_outside = previous_outside_bits_;
    std::uint32_t outside_bits = 0;
    const Scalar* q_in = in.position_rad.data();
    const Scalar* qd_in = in.velocity_rad_s.data();
    const Scalar* q_des = out.desired_position_rad.data();
    const Scalar* qd_des = out.desired_velocity_rad_s.data();
    const Scalar* q_min = c.position_min_rad.data();
    const Scalar* q_max = c.position_max_rad.data();
    const Scalar* speed_max = c.velocity_max_rad_s.data();
    Scalar* unchanged = unchanged_motion_rad_.data();
    Scalar* back = consistency_back_rad_.data();
    Scalar* fwd = consistency_forward_rad_.data();
    Scalar* previous_qd = previous_rad_s_.data();
    Scalar* previous = previous_rad_.data();
    std::uint32_t* over = over_ticks_.data();
    // The drive-torque check's part (DriveTorque only): the joints measured.
    const std::uint32_t measured = DriveTorque && c.check_drive_torque && has_previous_ ? in.torque_valid : 0U;
    const Scalar torque_tol_Nm = c.drive_torque_tolerance_Nm;
    const Scalar torque_ratio = c.drive_torque_tolerance_ratio;
    const Scalar* tau_in = in.torque_Nm.data();
    const Scalar* tau_out = out.torque_Nm.data();
    Scalar* previous_tau = previous_command_Nm_.data();
    std::uint32_t* mismatch = mismatch_ticks_.data();
    bool stuck = false;
    std::uint32_t over_most = 0;      // the largest tracking count: lag iff ≥ tracking_error_ticks
    std::uint32_t mismatch_most = 0;  // the largest drive-mismatch count
    std::uint32_t bit = 1U;
    for (int i = 0; i < J; ++i, bit <<= 1U) {
      const Scalar q = q_in[i];
      const Scalar qd = qd_in[i];
      const bool inside = q > q_min[i] && q < q_max[i];
      outside_bits |= inside ? 0U : bit;
      // Σ|ψ̇^des|Δt since the reading last moved (0 when it moved now).
      const Scalar still_motion_rad = fresh || !inside || q != previous[i] ? Scalar(0) : unchanged[i];
      // ψ's change against the ψ̇ readings, leaky, by both end-point rules:
      // backward (Δψ against ψ̇ₖΔt, what a drive that differentiates its
      // encoder reports) and forward (against ψ̇ₖ₋₁Δt). Any sensor whose
      // readings follow a rule in between (the trapezoid of a continuous
      // plant included) keeps the two sums of opposite signs or one of them
      // small (their difference telescopes to (ψ̇ₙ − ψ̇₀)Δt); a reading that
      // misses motion drives both the same way. Only between two
      // `continuous` ticks (rollout and homing: the arm moves under the
      // command; a simulator may put it back at its start in the other
      // phases). A tick that ends or starts on a hard stop (a reading on or
      // beyond a position limit with a zero velocity reading: the stop took
      // or gave the velocity within the period, so the joint moved by at
      // most its faster reading, or the speed limit, times the period) adds
      // only what exceeds twice that: a reading frozen on the stop that
      // comes back far from it shows on that tick. A tick with a reading
      // faster than velocity_max_rad_s (the joint is not following the
      // command: a drive or plant that caps its own speed within the
      // period) adds only what exceeds 10 % of the period's motion.
      bool disagree = false;
      if (summing) {
        const Scalar qd_before = previous_qd[i];
        const Scalar dq = q - previous[i];
        Scalar term_back = dq - qd * step_s;
        Scalar term_fwd = dq - qd_before * step_s;
        const Scalar speed_now = std::abs(qd);
        const Scalar speed_before = std::abs(qd_before);
        const bool on_stop = (!inside || (previous_outside & bit) != 0U) && (qd == 0 || qd_before == 0);
        if (on_stop || speed_now > speed_max[i] || speed_before > speed_max[i]) {  // else: as read, no extra cost
          const Scalar faster = speed_now > speed_before ? speed_now : speed_before;
          const Scalar allowed = on_stop ? Scalar(2) * (faster > speed_max[i] ? faster : speed_max[i]) * step_s
                                         : static_cast<Scalar>(0.05) * (speed_now + speed_before) * step_s;
          term_back = deadband(term_back, allowed);
          term_fwd = deadband(term_fwd, allowed);
        }
        const Scalar sum_back = kKeep * back[i] + term_back;
        const Scalar sum_fwd = kKeep * fwd[i] + term_fwd;
        back[i] = sum_back;
        fwd[i] = sum_fwd;
        // Both beyond the bound on the same side; |sum_back| > bound first
        // (the sums stay small while the readings agree: one comparison).
        disagree = std::abs(sum_back) > consistency_rad &&
                   ((sum_back > consistency_rad && sum_fwd > consistency_rad) ||
                    (sum_back < -consistency_rad && sum_fwd < -consistency_rad));
      } else {
        back[i] = 0;
        fwd[i] = 0;
      }
      if (stuck_on) {
        stuck = stuck || still_motion_rad > stuck_motion_rad || disagree;
        // Bounded: the sum faults once above its bound, and each term is at
        // most kMaxVelocity_rad_s · kMaxPeriod_s; the leaky sums are bounded
        // by kConsistencyTicks × their largest term (readings the input
        // guard passed are bounded).
        unchanged[i] = still_motion_rad + std::abs(qd_des[i]) * period_s;
      } else {
        unchanged[i] = still_motion_rad;
      }
      if constexpr (DriveTorque) {
        // The drive delivered the previous tick's command (inside
        // ±torque_max by construction, so no saturation to allow for)
        // within the tolerance.
        const Scalar commanded = previous_tau[i];
        std::uint32_t m = 0;
        if ((measured & bit) != 0U &&
            std::abs(tau_in[i] - commanded) > torque_tol_Nm + torque_ratio * std::abs(commanded)) {
          m = mismatch[i] + static_cast<std::uint32_t>(mismatch[i] != UINT32_MAX);  // saturates after 2^32 ticks
        }
        mismatch[i] = m;
        mismatch_most = m > mismatch_most ? m : mismatch_most;
        previous_tau[i] = tau_out[i];
      }
      std::uint32_t n = 0;
      if (std::abs(q_des[i] - q) > error_max_rad) {
        n = over[i] + static_cast<std::uint32_t>(over[i] != UINT32_MAX);  // saturates after 2^32 ticks
      }
      over[i] = n;
      over_most = n > over_most ? n : over_most;
      previous[i] = q;
      previous_qd[i] = qd;
    }
    previous_outside_bits_ = outside_bits;
    has_previous_ = true;
    was_continuous_ = continuous;
    if (stuck) { return Status::kStaleInput; }
    if (DriveTorque && mismatch_most >= c.drive_mismatch_ticks) { return Status::kDriveMismatch; }
    return tracking_on && over_most >= error_ticks ? Status::kOutOfRange : Status::kOk;
  }

  /// check() for a plant without velocity or torque readings (velocity 0,
  /// no torque measured, no torque commanded): the first stuck check and
  /// the tracking check only. Cannot fail. O(J), no memory.
  Status check(const JointVector& position_rad, const JointVector& desired_position_rad,
               const JointVector& desired_velocity_rad_s, const Config& c) noexcept {
    struct {
      JointVector position_rad, velocity_rad_s, torque_Nm;
      std::uint32_t torque_valid;
    } in{position_rad, JointVector::Zero(), JointVector::Zero(), 0U};
    struct {
      JointVector desired_position_rad, desired_velocity_rad_s, torque_Nm;
    } out{desired_position_rad, desired_velocity_rad_s, JointVector::Zero()};
    return check(in, out, c, false);
  }

 private:
  static Scalar deadband(Scalar x, Scalar width) noexcept {
    return x > width ? x - width : (x < -width ? x + width : Scalar(0));
  }

  JointVector previous_rad_ = JointVector::Zero();
  JointVector previous_command_Nm_ = JointVector::Zero();   ///< the τ commanded on the last check()
  JointVector unchanged_motion_rad_ = JointVector::Zero();  ///< Σ|ψ̇^des|Δt since the reading last changed
  JointVector previous_rad_s_ = JointVector::Zero();
  JointVector consistency_back_rad_ = JointVector::Zero();     ///< leaky Σ (Δψ − ψ̇ₖΔt)
  JointVector consistency_forward_rad_ = JointVector::Zero();  ///< leaky Σ (Δψ − ψ̇ₖ₋₁Δt)
  Eigen::Matrix<std::uint32_t, J, 1> over_ticks_ = Eigen::Matrix<std::uint32_t, J, 1>::Zero();
  Eigen::Matrix<std::uint32_t, J, 1> mismatch_ticks_ = Eigen::Matrix<std::uint32_t, J, 1>::Zero();
  std::uint32_t previous_outside_bits_ = 0;  ///< bit i: the last reading of joint i not strictly inside its limits
  bool has_previous_ = false;
  bool was_continuous_ = false;  ///< the last check() was `continuous` (its readings start the sum's next term)
};

// The robot's shape (5 joints), compiled once into the iwpgpe::control archive
// (src/control/instantiations.cpp).
extern template class TrackingMonitor<float, 5>;
extern template class TrackingMonitor<double, 5>;

}  // namespace iwpgpe::control
