// The tick-cost work of issue 33 (deliverable 2) changes how the safety
// checks compute, not what they find: the tracking monitor in one pass with
// the previous reading's "inside the limits" kept as bits, its build without
// the drive-torque check, the input guard's double timestamp difference by
// integer arithmetic on a single-precision FPU, and the float finiteness
// test by exponent bits. Each against the computation it replaced.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "iwpgpe/control/tracking_monitor.hpp"
#include "iwpgpe/finite.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

// TrackingMonitor::check() as it was before the one-pass rewrite (commit
// db1df52), verbatim but for its name: the reference the new one must match
// finding for finding.
template <typename Scalar, int J>
class ReferenceMonitor {
 public:
  using JointVector = Eigen::Matrix<Scalar, J, 1>;
  using Config = ControllerConfig<Scalar, J>;
  static constexpr int kConsistencyTicks = 1000;
  void reset() noexcept {
    has_previous_ = false;
    was_continuous_ = false;
    unchanged_motion_rad_.setZero();
    consistency_back_rad_.setZero();
    consistency_forward_rad_.setZero();
    over_ticks_.setZero();
    mismatch_ticks_.setZero();
  }
  template <class Input, class Output>
  Status check(const Input& in, const Output& out, const Config& c, bool continuous,
               std::uint32_t elapsed_ticks = 1) noexcept {
    // The configuration's scalars once (the loop writes this object's
    // floats, which the compiler must otherwise assume may alias them).
    const bool stuck_on = c.check_stuck_reading;
    const bool tracking_on = c.check_tracking;
    const bool drive_on = c.check_drive_torque && has_previous_;
    const Scalar stuck_motion_rad = c.stuck_reading_motion_rad;
    const Scalar consistency_rad = c.velocity_consistency_rad;
    constexpr Scalar kKeep = static_cast<Scalar>(1) - static_cast<Scalar>(1) / static_cast<Scalar>(kConsistencyTicks);
    const Scalar period_s = c.period_s;
    // Exactly period_s for a sample one period after the last (x · 1 = x).
    const Scalar step_s = period_s * static_cast<Scalar>(elapsed_ticks);
    const Scalar error_max_rad = c.tracking_error_max_rad;
    const std::uint32_t error_ticks = c.tracking_error_ticks;
    const Scalar torque_tol_Nm = c.drive_torque_tolerance_Nm;
    const Scalar torque_ratio = c.drive_torque_tolerance_ratio;
    const std::uint32_t mismatch_limit = c.drive_mismatch_ticks;
    const std::uint32_t valid = in.torque_valid;
    const Scalar* q_in = in.position_rad.data();
    const Scalar* qd_in = in.velocity_rad_s.data();
    const Scalar* tau_in = in.torque_Nm.data();
    const Scalar* tau_out = out.torque_Nm.data();
    Scalar* unchanged = unchanged_motion_rad_.data();
    Scalar* back = consistency_back_rad_.data();
    Scalar* fwd = consistency_forward_rad_.data();
    Scalar* previous_qd = previous_rad_s_.data();
    Scalar* previous = previous_rad_.data();
    Scalar* previous_tau = previous_command_Nm_.data();
    std::uint32_t* over = over_ticks_.data();
    std::uint32_t* mismatch = mismatch_ticks_.data();
    bool stuck = false;
    bool drive = false;
    bool lag = false;
    for (int i = 0; i < J; ++i) {
      const Scalar q = q_in[i];
      const bool inside = q > c.position_min_rad[i] && q < c.position_max_rad[i];
      if (!has_previous_ || !inside || q != previous[i]) { unchanged[i] = 0; }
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
      const Scalar speed_max = c.velocity_max_rad_s[i];
      const Scalar speed_now = std::abs(qd_in[i]);
      const Scalar speed_before = std::abs(previous_qd[i]);
      const bool previous_inside = previous[i] > c.position_min_rad[i] && previous[i] < c.position_max_rad[i];
      const bool on_stop = (!inside || !previous_inside) && (qd_in[i] == 0 || previous_qd[i] == 0);
      const Scalar dq = q - previous[i];
      Scalar term_back = was_continuous_ ? dq - qd_in[i] * step_s : Scalar(0);
      Scalar term_fwd = was_continuous_ ? dq - previous_qd[i] * step_s : Scalar(0);
      if (on_stop || speed_now > speed_max || speed_before > speed_max) {  // else: as read, no extra cost
        const Scalar faster = speed_now > speed_before ? speed_now : speed_before;
        const Scalar allowed = on_stop ? Scalar(2) * (faster > speed_max ? faster : speed_max) * step_s
                                       : static_cast<Scalar>(0.05) * (speed_now + speed_before) * step_s;
        term_back = deadband(term_back, allowed);
        term_fwd = deadband(term_fwd, allowed);
      }
      back[i] = continuous ? kKeep * back[i] + term_back : Scalar(0);
      fwd[i] = continuous ? kKeep * fwd[i] + term_fwd : Scalar(0);
      const bool disagree = (back[i] > consistency_rad && fwd[i] > consistency_rad) ||
                            (back[i] < -consistency_rad && fwd[i] < -consistency_rad);
      if (stuck_on) {
        stuck = stuck || unchanged[i] > stuck_motion_rad || disagree;
        // Bounded: the sum faults once above its bound, and each term is at
        // most kMaxVelocity_rad_s · kMaxPeriod_s; the leaky sums are bounded
        // by kConsistencyTicks × their largest term (readings the input
        // guard passed are bounded).
        unchanged[i] += std::abs(out.desired_velocity_rad_s[i]) * period_s;
      }
      // The drive delivered the previous tick's command (inside ±torque_max
      // by construction, so no saturation to allow for) within the tolerance.
      const Scalar commanded = previous_tau[i];
      const bool measured = drive_on && ((valid >> i) & 1U) != 0U;
      if (measured && std::abs(tau_in[i] - commanded) > torque_tol_Nm + torque_ratio * std::abs(commanded)) {
        mismatch[i] += static_cast<std::uint32_t>(mismatch[i] != UINT32_MAX);  // saturates after 2^32 ticks
      } else {
        mismatch[i] = 0;
      }
      drive = drive || mismatch[i] >= mismatch_limit;
      if (std::abs(out.desired_position_rad[i] - q) > error_max_rad) {
        over[i] += static_cast<std::uint32_t>(over[i] != UINT32_MAX);  // saturates after 2^32 ticks
      } else {
        over[i] = 0;
      }
      lag = lag || (tracking_on && over[i] >= error_ticks);
      previous[i] = q;
      previous_qd[i] = qd_in[i];
      previous_tau[i] = tau_out[i];
    }
    has_previous_ = true;
    was_continuous_ = continuous;
    if (stuck) { return Status::kStaleInput; }
    if (drive) { return Status::kDriveMismatch; }
    return lag ? Status::kOutOfRange : Status::kOk;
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
  bool has_previous_ = false;
  bool was_continuous_ = false;  ///< the last check() was `continuous` (its readings start the sum's next term)
};

template <typename Scalar, int J>
struct Sample {
  Eigen::Matrix<Scalar, J, 1> position_rad, velocity_rad_s, torque_Nm;
  std::uint32_t torque_valid = 0;
};
template <typename Scalar, int J>
struct Command {
  Eigen::Matrix<Scalar, J, 1> desired_position_rad, desired_velocity_rad_s, torque_Nm;
};

// Random runs that visit every branch of the monitor: readings that move,
// freeze, sit on or beyond a limit with zero velocity, go faster than the
// speed limit, lag their command; torques on and off their command; the
// `continuous` flag in runs; samples that skip periods; resets; every check
// switched on or off. `measured` false: torque_valid always 0.
template <typename Scalar, int J, bool DriveTorque>
void compare_runs(std::uint32_t seed, bool measured, int runs, int ticks) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto chance = [&](double p) { return u(g) < p; };
  std::uint64_t found[32] = {};
  for (int run = 0; run < runs; ++run) {
    ControllerConfig<Scalar, J> c;
    c.period_s = Scalar(0.001);
    for (int i = 0; i < J; ++i) {
      c.position_min_rad[i] = Scalar(-1.0 - u(g));
      c.position_max_rad[i] = Scalar(1.0 + u(g));
      c.velocity_max_rad_s[i] = Scalar(0.5 + 2.0 * u(g));
    }
    c.stuck_reading_motion_rad = Scalar(chance(0.5) ? 0.002 : 0.05);
    c.velocity_consistency_rad = Scalar(chance(0.5) ? 2e-4 : 1e-3);
    c.tracking_error_max_rad = Scalar(chance(0.5) ? 0.05 : 1.0);
    c.tracking_error_ticks = chance(0.5) ? 3U : 100U;
    c.drive_mismatch_ticks = chance(0.5) ? 1U : 3U;
    c.check_stuck_reading = chance(0.85);
    c.check_tracking = chance(0.85);
    c.check_drive_torque = chance(0.85);
    ReferenceMonitor<Scalar, J> ref;
    TrackingMonitor<Scalar, J, DriveTorque> mon;
    Sample<Scalar, J> in;
    Command<Scalar, J> out;
    for (int i = 0; i < J; ++i) {
      in.position_rad[i] = Scalar(0.5 * u(g) - 0.25);
      in.velocity_rad_s[i] = 0;
      in.torque_Nm[i] = 0;
      out.desired_position_rad[i] = in.position_rad[i];
      out.desired_velocity_rad_s[i] = 0;
      out.torque_Nm[i] = 0;
    }
    bool continuous = true;
    for (int t = 0; t < ticks; ++t) {
      if (chance(0.02)) { continuous = !continuous; }
      if (chance(0.003)) {
        ref.reset();
        mon.reset();
      }
      const std::uint32_t elapsed = chance(0.9) ? 1U : 1U + static_cast<std::uint32_t>(u(g) * 3.0);
      const Scalar dt = c.period_s * static_cast<Scalar>(elapsed);
      const Eigen::Matrix<Scalar, J, 1> previous_command = out.torque_Nm;
      for (int i = 0; i < J; ++i) {
        const double kind = u(g);
        Scalar& q = in.position_rad[i];
        Scalar& qd = in.velocity_rad_s[i];
        if (kind < 0.55) {  // moving, velocity between the two end-point rules, a little noise
          const Scalar v = Scalar(2.0 * u(g) - 1.0);
          q += v * dt;
          qd = v + Scalar(chance(0.1) ? 0.02 * (u(g) - 0.5) : 0.0);
        } else if (kind < 0.65) {  // frozen position, live velocity
          qd = Scalar(u(g) - 0.5);
        } else if (kind < 0.72) {  // on a limit, at rest
          q = chance(0.5) ? c.position_max_rad[i] : c.position_min_rad[i];
          qd = 0;
        } else if (kind < 0.77) {  // beyond a limit
          q = c.position_max_rad[i] + Scalar(0.01 * u(g));
          qd = chance(0.5) ? Scalar(0) : Scalar(0.3);
        } else if (kind < 0.83) {  // faster than the speed limit
          qd = c.velocity_max_rad_s[i] * Scalar(1.0 + u(g));
          q += qd * dt * Scalar(0.5 + u(g));
        } else if (kind < 0.88) {  // velocity frozen at 0 while the position moves
          q += Scalar(0.002 * (u(g) - 0.5));
          qd = 0;
        } else if (kind < 0.9) {  // a jump back inside
          q = Scalar(0.5 * u(g) - 0.25);
        }  // else: the same reading again, bit for bit
        out.desired_velocity_rad_s[i] = Scalar(chance(0.2) ? 0.0 : 2.0 * u(g) - 1.0);
        out.desired_position_rad[i] = q + Scalar(chance(0.1) ? 1.5 * (u(g) - 0.5) : 0.01 * (u(g) - 0.5));
        out.torque_Nm[i] = Scalar(10.0 * (u(g) - 0.5));
        // The drive delivered the previous command, or not.
        in.torque_Nm[i] = previous_command[i] + Scalar(chance(0.8) ? 0.01 * (u(g) - 0.5) : 5.0 * (u(g) - 0.5));
      }
      in.torque_valid = measured ? static_cast<std::uint32_t>(u(g) * static_cast<double>(1U << J)) : 0U;
      const Status expected = ref.check(in, out, c, continuous, elapsed);
      const Status got = mon.check(in, out, c, continuous, elapsed);
      REQUIRE(static_cast<int>(got) == static_cast<int>(expected));
      ++found[static_cast<int>(got) % 32];
    }
  }
  // The runs reach every finding the configuration allows (else they prove little).
  CHECK(found[static_cast<int>(Status::kOk)] > 0U);
  CHECK(found[static_cast<int>(Status::kStaleInput)] > 0U);
  CHECK(found[static_cast<int>(Status::kOutOfRange)] > 0U);
  if (measured) { CHECK(found[static_cast<int>(Status::kDriveMismatch)] > 0U); }
}

std::uint32_t bits_of(float x) {
  std::uint32_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
double double_of(std::uint64_t b) {
  double x = 0;
  std::memcpy(&x, &b, sizeof x);
  return x;
}
float float_of(std::uint32_t b) {
  float x = 0;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// difference_as_float_by_bits(a, b) against static_cast<float>(a − b): the
// same bits (NaN: a NaN).
bool same_difference(double a, double b) {
  const float want = static_cast<float>(a - b);
  const float got = iwpgpe::difference_as_float_by_bits(a, b);
  if (std::isnan(want)) { return std::isnan(got); }
  return bits_of(want) == bits_of(got);
}

}  // namespace

TEST_CASE("tracking monitor: the one-pass check finds what the recomputing one found, tick for tick") {
  compare_runs<double, 2, true>(1U, true, 60, 3000);
  compare_runs<float, 5, true>(2U, true, 60, 3000);
  compare_runs<double, 5, true>(3U, false, 30, 3000);
}

TEST_CASE("tracking monitor without the drive-torque check: the same findings as with it when no torque is measured") {
  compare_runs<double, 2, false>(4U, false, 60, 3000);
  compare_runs<float, 5, false>(5U, false, 60, 3000);
}

TEST_CASE("tracking monitor without the drive-torque check: a drive far off its command is not reported, nor read") {
  using With = TrackingMonitor<double, 2, true>;
  using Without = TrackingMonitor<double, 2, false>;
  static_assert(With::kDriveTorque && !Without::kDriveTorque, "the two builds");
  ControllerConfig<double, 2> c;
  c.period_s = 0.001;
  Sample<double, 2> in;
  Command<double, 2> out;
  in.position_rad.setZero();
  in.velocity_rad_s.setZero();
  in.torque_Nm << 50.0, std::numeric_limits<double>::quiet_NaN();  // off the command 0, and unreadable
  in.torque_valid = 3U;
  out.desired_position_rad.setZero();
  out.desired_velocity_rad_s.setZero();
  out.torque_Nm.setZero();
  With with;
  Without without;
  Status s_with = Status::kOk;
  for (std::uint32_t t = 0; t <= c.drive_mismatch_ticks; ++t) {
    s_with = with.check(in, out, c, true);
    CHECK(without.check(in, out, c, true) == Status::kOk);
  }
  CHECK(s_with == Status::kDriveMismatch);
}

TEST_CASE("timestamp difference by bits: the bits of static_cast<float>(a - b) for every kind of pair") {
  // Timestamps as a controller sees them: period steps at every scale.
  for (double t0 : {1e-9, 1e-3, 0.5, 1.0, 3.0, 1000.0, 16384.0, 1e6, 3.2e7, 1e12}) {
    for (double period : {1e-3, 1e-4, 0.0025, 1.0 / 3.0}) {
      double previous = t0;
      for (int k = 1; k < 300; ++k) {
        const double now = t0 + period * k;
        REQUIRE(same_difference(now, previous));
        REQUIRE(same_difference(previous, now));
        previous = now;
      }
    }
  }
  // Random pairs inside one binade (the integer path), with every spread of
  // significand differences, ties to even included (differences whose bits
  // below the float's 24 are exactly half, with and without more below).
  std::mt19937_64 g(7U);
  for (int n = 0; n < 400000; ++n) {
    const std::uint64_t exponent = 900U + g() % 300U;  // below, inside and above the integer path's range
    const std::uint64_t a_bits = (exponent << 52U) | (g() & 0xFFFFFFFFFFFFFULL);
    std::uint64_t delta = g() >> (g() % 64U);
    switch (n % 4) {
      case 0: delta &= ~((1ULL << (g() % 40U)) - 1U); break;  // trailing zeros: exact or tie cases
      case 1: delta = (1ULL << (g() % 52U)) + (g() % 3U); break;
      default: break;
    }
    const std::uint64_t b_bits = (a_bits & ~0xFFFFFFFFFFFFFULL) | ((a_bits - delta) & 0xFFFFFFFFFFFFFULL);
    REQUIRE(same_difference(double_of(a_bits), double_of(b_bits)));
    REQUIRE(same_difference(double_of(b_bits), double_of(a_bits)));
    REQUIRE(same_difference(double_of(a_bits), double_of(a_bits ^ (g() & 0x801FFFFFFFFFFFFFULL))));  // other binades, signs
  }
  // The other path's pairs: zero, signs, subnormal, huge, non-finite.
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double tiny = std::numeric_limits<double>::denorm_min();
  for (double a : {0.0, -0.0, 1.0, -1.0, tiny, 1e300, -1e300, inf, -inf, nan, 0x1p-75, 0x1p127, 0x1.fffffffffffffp126}) {
    for (double b : {0.0, -0.0, 1.0, -1.0, tiny, 1e300, inf, nan, 0x1p-75, 0x1p126, 0x1.0000000000001p126}) {
      CHECK(same_difference(a, b));
    }
  }
  CHECK(bits_of(iwpgpe::difference_as_float_by_bits(2.0, 2.0)) == bits_of(0.0F));  // +0, as a − b
}

TEST_CASE("all_finite on floats by exponent bits: false exactly for NaN and infinities") {
  using V3 = Eigen::Matrix<float, 3, 1>;
  using V55 = Eigen::Matrix<float, 55, 1>;
  std::mt19937 g(11U);
  for (std::uint32_t exponent = 0; exponent < 256U; ++exponent) {
    for (int k = 0; k < 64; ++k) {
      const std::uint32_t mantissa = k == 0 ? 0U : (k == 1 ? 0x7FFFFFU : static_cast<std::uint32_t>(g() & 0x7FFFFFU));
      const float x = float_of((static_cast<std::uint32_t>(g() & 1U) << 31U) | (exponent << 23U) | mantissa);
      for (int at = 0; at < 3; ++at) {
        V3 v(1.0F, -2.0F, 0.5F);
        v[at] = x;
        REQUIRE(iwpgpe::all_finite(v) == std::isfinite(x));
        V55 w = V55::Constant(3.0F);
        w[at * 27] = x;
        REQUIRE(iwpgpe::all_finite(w) == std::isfinite(x));
      }
    }
  }
}
