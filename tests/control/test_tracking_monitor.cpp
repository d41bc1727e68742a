// TrackingMonitor on its own: the stuck-reading, consistency, drive-torque and tracking-error
// checks, their switches and precedence, and the configuration ranges.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "iwpgpe/control/tracking_monitor.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

using Monitor = TrackingMonitor<double, 2>;
using V = Monitor::JointVector;
using Config = ControllerConfig<double, 2>;

Config config() {
  Config c;
  c.period_s = 0.001;
  c.stuck_reading_motion_rad = 0.0105;  // 10.5 ticks at 1 rad/s
  c.tracking_error_max_rad = 0.5;
  c.tracking_error_ticks = 3;
  return c;
}

}  // namespace

TEST_CASE("stuck reading: a position that stands still while commanded to move faults stale_input") {
  Monitor m;
  const Config c = config();
  const V q(0.2, 0.3);
  const V moving(1.0, 0.0);  // joint 0 commanded at 1 rad/s, joint 1 still
  int ticks = 0;
  Status s = Status::kOk;
  while (s == Status::kOk && ticks < 100) {
    s = m.check(q, q, moving, c);
    ++ticks;
  }
  CHECK(s == Status::kStaleInput);
  CHECK(ticks == 12);  // the first check has no history; the 12th has 11 ticks (0.011 rad) of commanded motion behind it

  m.reset();
  V reading = q;
  for (int t = 0; t < 100; ++t) {  // a reading that changes, however little, never faults
    reading[0] += 1e-9;
    REQUIRE(m.check(reading, reading, moving, c) == Status::kOk);
  }
  m.reset();
  for (int t = 0; t < 100; ++t) { REQUIRE(m.check(q, q, V::Zero(), c) == Status::kOk); }  // no command: no fault
}

TEST_CASE("stuck reading: exempt on and beyond the position limits (a mechanical stop), and when switched off") {
  Config c = config();
  Monitor m;
  const V on_limit(c.position_max_rad[0], 0.0);
  const V beyond(c.position_min_rad[0] - 0.01, 0.0);
  const V moving(1.0, 0.0);
  for (int t = 0; t < 100; ++t) { REQUIRE(m.check(on_limit, on_limit, moving, c) == Status::kOk); }
  m.reset();
  for (int t = 0; t < 100; ++t) { REQUIRE(m.check(beyond, beyond, moving, c) == Status::kOk); }
  c.check_stuck_reading = false;
  m.reset();
  const V inside(0.2, 0.3);
  for (int t = 0; t < 100; ++t) { REQUIRE(m.check(inside, inside, moving, c) == Status::kOk); }
}

TEST_CASE("tracking error: beyond the bound on tracking_error_ticks consecutive ticks faults out_of_range") {
  Config c = config();
  Monitor m;
  const V q(0.0, 0.0);
  const V far(0.0, 0.6);  // joint 1 0.6 rad behind its command
  const V near(0.0, 0.4);
  const V v(0.0, 0.0);
  CHECK(m.check(q, far, v, c) == Status::kOk);
  CHECK(m.check(q, far, v, c) == Status::kOk);
  CHECK(m.check(q, near, v, c) == Status::kOk);  // back inside: the count starts again
  CHECK(m.check(q, far, v, c) == Status::kOk);
  CHECK(m.check(q, far, v, c) == Status::kOk);
  CHECK(m.check(q, far, v, c) == Status::kOutOfRange);  // the third in a row
  CHECK(m.check(q, -far, v, c) == Status::kOutOfRange);  // either side
  c.check_tracking = false;
  CHECK(m.check(q, far, v, c) == Status::kOk);
  c.check_tracking = true;
  m.reset();
  CHECK(m.check(q, far, v, c) == Status::kOk);  // reset forgets the count
}

TEST_CASE("a stuck reading ranks before a tracking error") {
  Config c = config();
  c.tracking_error_ticks = 1;
  Monitor m;
  const V q(0.2, 0.3);
  const V command(0.2, 1.0);  // joint 1 far off, joint 0 stuck under a moving command
  const V moving(1.0, 0.0);
  Status s = Status::kOk;
  for (int t = 0; t < 20; ++t) { s = m.check(q, command, moving, c); }
  CHECK(s == Status::kStaleInput);
}

TEST_CASE("monitor configuration: ranges refused by validate()") {
  const auto refused = [](void (*edit)(ControllerConfig<float, 5>&)) {
    ControllerConfig<float, 5> c;
    edit(c);
    return c.validate() == Status::kInvalidConfig;
  };
  CHECK(ControllerConfig<float, 5>{}.validate() == Status::kOk);
  CHECK(refused([](ControllerConfig<float, 5>& c) { c.tracking_error_max_rad = 0.0f; }));
  CHECK(refused([](ControllerConfig<float, 5>& c) { c.tracking_error_max_rad = 201.0f; }));
  CHECK(refused([](ControllerConfig<float, 5>& c) { c.tracking_error_max_rad = NAN; }));
  CHECK(refused([](ControllerConfig<float, 5>& c) { c.tracking_error_ticks = 0U; }));
  CHECK(refused([](ControllerConfig<float, 5>& c) { c.tracking_error_ticks = (1U << 24) + 1U; }));
  CHECK(refused([](ControllerConfig<float, 5>& c) { c.stuck_reading_motion_rad = -1.0f; }));
  CHECK(refused([](ControllerConfig<float, 5>& c) { c.stuck_reading_motion_rad = INFINITY; }));
}

namespace {

struct Sample {
  V position_rad = V::Zero();
  V velocity_rad_s = V::Zero();
  V torque_Nm = V::Zero();
  std::uint32_t torque_valid = 0;
};
struct Command {
  V desired_position_rad = V::Zero();
  V desired_velocity_rad_s = V::Zero();
  V torque_Nm = V::Zero();
};

// A monitor with one sample and the command it answers (zero until set).
struct Bench {
  Monitor m;
  Sample in;
  Command out;
  /// The monitor's verdict on `in` against `out`; `continuous`: in rollout or
  /// homing; the sample `elapsed_ticks` periods after the last.
  Status check(const Config& c, bool continuous = true, std::uint32_t elapsed_ticks = 1U) {
    return m.check(in, out, c, continuous, elapsed_ticks);
  }
};

}  // namespace

TEST_CASE("drive torque: a measured torque off the previous command for drive_mismatch_ticks faults drive_mismatch") {
  Config c = config();
  c.drive_mismatch_ticks = 3;
  Bench b;
  b.out.torque_Nm << 10.0, -2.0;
  b.in.torque_valid = 0x3;
  // Tick 0 has no previous command; then the drive delivers 10 ± (0.5 + 1.0) N·m: fine.
  REQUIRE(b.check(c) == Status::kOk);
  b.in.torque_Nm << 11.4, -2.6;
  for (int t = 0; t < 10; ++t) { REQUIRE(b.check(c) == Status::kOk); }
  // Joint 0 delivers nothing (limp, braked): the third such tick faults.
  b.in.torque_Nm[0] = 0.0;
  CHECK(b.check(c) == Status::kOk);
  CHECK(b.check(c) == Status::kOk);
  CHECK(b.check(c) == Status::kDriveMismatch);
  // Without the joint's valid bit (no sensor), or with the check off: never.
  b.m.reset();
  b.in.torque_valid = 0x2;
  for (int t = 0; t < 10; ++t) { REQUIRE(b.check(c) == Status::kOk); }
  b.m.reset();
  b.in.torque_valid = 0x3;
  c.check_drive_torque = false;
  for (int t = 0; t < 10; ++t) { REQUIRE(b.check(c) == Status::kOk); }
}

TEST_CASE("consistency: a velocity reading frozen while the position accelerates faults stale_input") {
  const Config c = config();
  Bench b;
  double q = 0, qd = 0;
  const double a = 20.0;  // rad/s², joint 0
  int faulted_at = -1;
  for (int t = 0; t < 200 && faulted_at < 0; ++t) {
    const double dt = c.period_s;
    q += qd * dt + 0.5 * a * dt * dt;
    qd += a * dt;
    b.in.position_rad[0] = q;
    if (t < 100) { b.in.velocity_rad_s[0] = qd; }  // frozen from tick 100 on
    b.out.desired_position_rad = b.in.position_rad;
    if (b.check(c) != Status::kOk) { faulted_at = t; }
  }
  // Missed motion ½ a k² Δt² reaches the 1e-3 rad bound after ~10 ticks
  // (plus the band of the two rules, ½ Δψ̇ Δt).
  CHECK(faulted_at > 100);
  CHECK(faulted_at < 125);
}

TEST_CASE("consistency: a backward-difference or a trapezoid velocity under hard acceleration passes, a frozen position faults") {
  const Config c = config();
  for (const bool backward : {true, false}) {
    Bench b;
    double q = 0, qd = 0;
    for (int t = 0; t < 3000; ++t) {
      const double a = 200.0 * std::sin(0.01 * t);  // up to 200 rad/s², reversing
      const double dt = c.period_s;
      const double q_next = q + qd * dt + 0.5 * a * dt * dt;
      const double qd_next = qd + a * dt;
      b.in.velocity_rad_s[0] = backward ? (q_next - q) / dt : qd_next;
      q = q_next;
      qd = qd_next;
      b.in.position_rad[0] = q;
      b.out.desired_position_rad = b.in.position_rad;
      REQUIRE(b.check(c) == Status::kOk);
    }
    // Now the position freezes while the velocity reads ≈ 0.3 rad/s or more.
    int faulted_at = -1;
    for (int t = 0; t < 200 && faulted_at < 0; ++t) {
      b.in.velocity_rad_s[0] = 0.5;
      if (b.check(c) != Status::kOk) { faulted_at = t; }
    }
    CHECK(faulted_at >= 0);
    CHECK(faulted_at < 10);  // 1e-3 rad at 0.5 rad/s: 2 ms, plus the rules' band
  }
  // Outside rollout and homing (continuous = false) the sums do not run.
  Bench b;
  b.in.velocity_rad_s[0] = 0.5;
  for (int t = 0; t < 100; ++t) {
    b.in.position_rad[0] = 0.001 * t;  // the arm put back somewhere each tick: not checked
    REQUIRE(b.check(c, false) == Status::kOk);
    b.in.position_rad[0] = 0.2;
  }
}

TEST_CASE("consistency: a joint that hits and leaves a hard stop passes, a reading frozen on the stop that comes back far from it faults stale_input") {
  const Config c = config();  // limits ±1 rad, speed limit 5 rad/s
  Bench b;
  // 40 bounces within the sums' memory: 4 rad/s into the upper stop (which
  // lies 2 mrad beyond the limit; the stop takes the velocity within the
  // period), 20 ticks on it, then 4 rad/s away. Each tick on or off the stop
  // misses up to 4 mrad of motion against one of the velocity readings:
  // inside the allowance there (twice the period's motion at the speed
  // limit), so nothing adds up.
  double q = 0.9;
  for (int bounce = 0; bounce < 40; ++bounce) {
    for (int t = 0; t < 40; ++t) {  // up to the stop
      q = std::min(q + 0.004, 1.002);
      const bool stopped = q >= 1.002;
      b.in.position_rad[0] = q;
      b.in.velocity_rad_s[0] = stopped ? 0.0 : 4.0;
      b.out.desired_position_rad = b.in.position_rad;
      REQUIRE(b.check(c) == Status::kOk);
    }
    for (int t = 0; t < 25; ++t) {  // away from it
      q -= 0.004;
      b.in.position_rad[0] = q;
      b.in.velocity_rad_s[0] = -4.0;
      b.out.desired_position_rad = b.in.position_rad;
      REQUIRE(b.check(c) == Status::kOk);
    }
  }
  // On the stop, then the reading freezes there (position and velocity)
  // while the joint leaves at 4 rad/s; 30 ticks later it reads again, 0.12
  // rad away: that tick faults (the stop's allowance is 10 mrad).
  for (int t = 0; t < 40; ++t) {
    q = std::min(q + 0.004, 1.002);
    b.in.position_rad[0] = q;
    b.in.velocity_rad_s[0] = q >= 1.002 ? 0.0 : 4.0;
    b.out.desired_position_rad = b.in.position_rad;
    REQUIRE(b.check(c) == Status::kOk);
  }
  REQUIRE(b.in.velocity_rad_s[0] == 0.0);
  for (int t = 0; t < 30; ++t) {
    q -= 0.004;
    REQUIRE(b.check(c) == Status::kOk);  // frozen on the stop: nothing to see
  }
  b.in.position_rad[0] = q - 0.004;
  b.in.velocity_rad_s[0] = -4.0;
  b.out.desired_position_rad = b.in.position_rad;
  CHECK(b.check(c) == Status::kStaleInput);
}

TEST_CASE("consistency: samples that skip periods (elapsed_ticks > 1) are checked over the time they span") {
  const Config c = config();
  // A joint moving at 1 rad/s; every 5th sample is lost, so the next one
  // spans two periods (Δψ = 2 mrad). Taken as one period, each gap adds
  // 1 mrad of "missed" motion to both sums: past the 1e-3 rad bound on the
  // second gap. Taken over the two periods it spans, nothing.
  for (const bool told : {true, false}) {
    Bench b;
    b.in.velocity_rad_s[0] = 1.0;
    int faulted_at = -1;
    std::uint32_t elapsed = 1;
    for (int k = 0; k < 2000 && faulted_at < 0; ++k) {
      if (k % 5 == 4) {  // lost
        elapsed = 2;
        continue;
      }
      b.in.position_rad[0] = 1e-3 * k;
      b.out.desired_position_rad = b.in.position_rad;
      if (b.check(c, true, told ? elapsed : 1U) != Status::kOk) { faulted_at = k; }
      elapsed = 1;
    }
    if (told) {
      CHECK(faulted_at == -1);
    } else {
      CHECK(faulted_at >= 0);
      CHECK(faulted_at < 20);
    }
  }
}

TEST_CASE("tracking error: exactly at the bound is inside, the next double above it counts") {
  Config c = config();
  c.tracking_error_max_rad = 0.5;  // exact, and so is 0.5 - 0
  Monitor m;
  const V q(0.0, 0.0);
  const V at(0.0, 0.5);
  const V v(0.0, 0.0);
  for (int t = 0; t < 10; ++t) { REQUIRE(m.check(q, at, v, c) == Status::kOk); }
  const V over(0.0, std::nextafter(0.5, 1.0));
  CHECK(m.check(q, over, v, c) == Status::kOk);
  CHECK(m.check(q, over, v, c) == Status::kOk);
  CHECK(m.check(q, over, v, c) == Status::kOutOfRange);  // tracking_error_ticks = 3 in a row
}
