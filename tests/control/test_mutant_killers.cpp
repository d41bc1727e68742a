// Tests that kill the mutants tests/mutation/mutate.py found surviving in the
// safety code (issue 32, deliverable 3): each pins down a behaviour no other
// test looked at closely enough — a flag a clamp reports, the exact edge of a
// bound, a component a loop must not touch. tests/mutation/REPORT.md lists
// the mutants; each case names the ones it kills.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "iwpgpe/control/clamp.hpp"
#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/input_guard.hpp"
#include "iwpgpe/control/phase.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/control/tracking_monitor.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

// A vector followed in memory by one more scalar: a loop that runs one
// component too far (i <= J) reads or writes `guard`.
template <typename S, int J>
struct Guarded {
  Eigen::Matrix<S, J, 1> v = Eigen::Matrix<S, J, 1>::Zero();
  S guard = 0;
  bool contiguous() const {
    return static_cast<const void*>(&guard) == static_cast<const void*>(v.data() + J);
  }
};

template <typename S>
ClampResult clamp_one(S& x, S lo, S hi, S fallback) {
  ClampResult r;
  clamp_scalar(x, lo, hi, fallback, r);
  return r;
}

// clamp_box and clamp_abs over J components with a poisoned scalar right after
// each vector: the clamp must leave it alone and report nothing for it.
template <typename S, int J>
void check_only_j_components() {
  Guarded<S, J> x, lo, hi, fallback, limit;
  REQUIRE(x.contiguous());
  REQUIRE(lo.contiguous());
  REQUIRE(hi.contiguous());
  REQUIRE(fallback.contiguous());
  REQUIRE(limit.contiguous());
  lo.v.setConstant(S(-1));
  hi.v.setConstant(S(1));
  limit.v.setConstant(S(1));
  x.v.setConstant(S(0.5));
  const S poison = std::numeric_limits<S>::max();
  x.guard = poison;  // out of every bound below: a clamp that reaches it changes it
  lo.guard = hi.guard = fallback.guard = limit.guard = S(0);
  const ClampResult box = clamp_box<S, J>(x.v, lo.v, hi.v, fallback.v);
  CHECK_FALSE(box.limited);
  CHECK_FALSE(box.non_finite);
  CHECK(x.guard == poison);
  CHECK(x.v == Eigen::Matrix<S, J, 1>::Constant(S(0.5)));
  const ClampResult abs = clamp_abs<S, J>(x.v, limit.v);
  CHECK_FALSE(abs.limited);
  CHECK_FALSE(abs.non_finite);
  CHECK(x.guard == poison);
}

}  // namespace

// Kills clamp.hpp: `r.limited = true` removed or made false in either
// saturating branch (the vector tests saw `limited` only with another
// component limited as well).
TEST_CASE("clamp_scalar: a value above hi or below lo alone reports limited, a NaN alone only non_finite") {
  double x = 2.0;
  ClampResult r = clamp_one(x, -1.0, 1.0, 0.25);
  CHECK(x == 1.0);
  CHECK(r.limited);
  CHECK_FALSE(r.non_finite);
  x = -2.0;
  r = clamp_one(x, -1.0, 1.0, 0.25);
  CHECK(x == -1.0);
  CHECK(r.limited);
  CHECK_FALSE(r.non_finite);
  x = std::numeric_limits<double>::quiet_NaN();
  r = clamp_one(x, -1.0, 1.0, 0.25);
  CHECK(x == 0.25);
  CHECK_FALSE(r.limited);
  CHECK(r.non_finite);
  for (const double edge : {-1.0, 1.0, 0.0}) {  // the bounds themselves are inside
    x = edge;
    r = clamp_one(x, -1.0, 1.0, 0.25);
    CHECK(x == edge);
    CHECK_FALSE(r.limited);
    CHECK_FALSE(r.non_finite);
  }
  float f = std::numeric_limits<float>::infinity();
  ClampResult rf = clamp_one(f, -3.0f, 3.0f, 0.0f);
  CHECK(f == 3.0f);
  CHECK(rf.limited);
  CHECK_FALSE(rf.non_finite);
}

// Kills clamp.hpp: `i < J` made `i <= J` in clamp_box and clamp_abs (the
// robot's shapes come from the archive, a 3-joint one is compiled here).
TEST_CASE("clamp_box and clamp_abs touch only their J components") {
  check_only_j_components<float, 3>();
  check_only_j_components<float, 5>();
  check_only_j_components<double, 5>();
}

// ---- input guard -------------------------------------------------------------------

// Kills input_guard.hpp: `elapsed_ticks_ = 1` removed at the start of check().
TEST_CASE("input guard: elapsed_ticks is the gap of a sample that passed the sequence checks, 1 after a stale one, a non-finite timestamp or a reset") {
  InputGuard<double, 2, 1> g;
  ControllerConfig<double, 2> c;
  c.max_missed_ticks = 3;
  c.watchdog_timeout_s = 0.01;
  InputGuard<double, 2, 1>::Input in;
  in.enable = true;
  const auto at = [&](std::uint32_t sequence, double timestamp_s) {
    in.sequence = sequence;
    in.timestamp_s = timestamp_s;
    return g.check(in, c);
  };
  REQUIRE(at(10, 1.000) == Status::kOk);
  CHECK(g.elapsed_ticks() == 1U);
  REQUIRE(at(13, 1.003) == Status::kOk);  // two samples lost
  CHECK(g.elapsed_ticks() == 3U);
  REQUIRE(at(13, 1.004) == Status::kStaleInput);  // the sequence did not advance
  CHECK(g.elapsed_ticks() == 1U);
  REQUIRE(at(17, 1.007) == Status::kOk);
  REQUIRE(g.elapsed_ticks() == 4U);
  g.reset();
  REQUIRE(at(40, 2.0) == Status::kOk);  // the first sample after a reset
  CHECK(g.elapsed_ticks() == 1U);
  REQUIRE(at(42, 2.002) == Status::kOk);
  REQUIRE(g.elapsed_ticks() == 2U);
  REQUIRE(at(47, NAN) == Status::kNonFiniteInput);  // a non-finite timestamp: the earliest return
  CHECK(g.elapsed_ticks() == 1U);
}

// ---- homing ----------------------------------------------------------------------------

// Kills homing.hpp: `count >= 1` made `count > 1` or `count >= 2` (a one-period
// path became the longest, 2^24 periods), `1U` made `2U` for a count below 1,
// and the default `ticks_ = 1` made 2.
TEST_CASE("min-jerk path: a path of one period or less takes exactly one, and a default path is finished") {
  MinJerkPath<double, 2> p;
  CHECK(p.finished());
  CHECK(p.ticks() == 1U);
  const Eigen::Vector2d a(0.25, -0.5);
  const Eigen::Vector2d b(0.2505, -0.5);
  p.start(a, b, 0.001, 1.0, 0.001);  // min duration one period, 0.94 ms by speed: one period
  CHECK(p.ticks() == 1U);
  CHECK_FALSE(p.finished());
  Eigen::Vector2d q, qd;
  p.next(q, qd);
  CHECK(p.finished());
  CHECK(q == b);
  CHECK(qd.isZero());
  p.start(a, a, 0.0, 1.0, 0.001);  // nothing to do, no minimum: a count of 0, saturated to one period
  CHECK(p.ticks() == 1U);
  p.start(a, b, 0.0015, 1.0, 0.001);  // 1.5 periods: rounded up to 2
  CHECK(p.ticks() == 2U);
}

// ---- tracking monitor --------------------------------------------------------------

namespace {

using Mon = TrackingMonitor<double, 2>;
using V2 = Mon::JointVector;
using Cfg2 = ControllerConfig<double, 2>;

struct Sample {
  V2 position_rad = V2::Zero();
  V2 velocity_rad_s = V2::Zero();
  V2 torque_Nm = V2::Zero();
  std::uint32_t torque_valid = 0;
};
struct Command {
  V2 desired_position_rad = V2::Zero();
  V2 desired_velocity_rad_s = V2::Zero();
  V2 torque_Nm = V2::Zero();
};

// Binary-exact numbers: a period of 2^-10 s, bounds of 2^-10 rad, so that a
// sum can sit exactly on its bound.
constexpr double kP = 1.0 / 1024.0;
Cfg2 exact_config() {
  Cfg2 c;
  c.period_s = kP;
  c.velocity_consistency_rad = kP;
  c.stuck_reading_motion_rad = 4 * kP;
  c.tracking_error_max_rad = 0.5;
  c.tracking_error_ticks = 1000;
  return c;
}

// One joint (0) of a monitor fed (q, q̇) pairs, the command following the reading.
struct Joint0 {
  Mon m;
  Sample in;
  Command out;
  Status feed(const Cfg2& c, double q, double qd, bool continuous = true) {
    in.position_rad[0] = q;
    in.velocity_rad_s[0] = qd;
    out.desired_position_rad = in.position_rad;
    return m.check(in, out, c, continuous, 1U);
  }
};

}  // namespace

// Kills tracking_monitor.hpp's consistency bounds made inclusive (`>` → `>=`,
// `<` → `<=`, for the backward and the forward sum on each side).
TEST_CASE("consistency: a sum exactly on the bound passes, each rule on each side") {
  const Cfg2 c = exact_config();
  // (q̇ before, q̇ now, Δψ): one rule's term exactly on the bound, the other's beyond it.
  struct Case {
    double qd0, qd1, dq;
  };
  for (const Case k : {Case{-1.0, 0.0, kP}, Case{0.0, -1.0, kP}, Case{1.0, 0.0, -kP}, Case{0.0, 1.0, -kP}}) {
    Joint0 j;
    REQUIRE(j.feed(c, 0.25, k.qd0) == Status::kOk);
    CHECK(j.feed(c, 0.25 + k.dq, k.qd1) == Status::kOk);
    Joint0 over;  // the same step one ulp longer: both beyond
    REQUIRE(over.feed(c, 0.25, k.qd0) == Status::kOk);
    const double q1 = 0.25 + k.dq;
    CHECK(over.feed(c, std::nextafter(q1, k.dq > 0 ? 1.0 : -1.0), k.qd1) == Status::kStaleInput);
  }
}

// Kills tracking_monitor.hpp: `unchanged[i] > stuck_motion_rad` made `>=`.
TEST_CASE("stuck reading: commanded motion exactly at the bound passes, the next tick faults") {
  const Cfg2 c = exact_config();  // bound 4 periods of 1 rad/s, exact
  Mon m;
  const V2 q(0.25, 0.0);
  const V2 moving(1.0, 0.0);
  REQUIRE(m.check(q, q, moving, c) == Status::kOk);  // no history yet; 1 period of motion behind it after
  for (int t = 0; t < 4; ++t) { REQUIRE(m.check(q, q, moving, c) == Status::kOk); }  // 4 periods: on the bound
  CHECK(m.check(q, q, moving, c) == Status::kStaleInput);
}

// Kills tracking_monitor.hpp: the position-only check() made `continuous`
// (its zero velocity readings would then disagree with any motion).
TEST_CASE("the position-only check: a joint moving fast passes, its readings are never checked for consistency") {
  Cfg2 c = exact_config();
  Mon m;
  V2 q(0.0, 0.0);
  const V2 qd_des(4.0, -4.0);
  for (int t = 0; t < 100; ++t) {
    q += qd_des * c.period_s;
    REQUIRE(m.check(q, q, qd_des, c) == Status::kOk);
  }
}

// Kills tracking_monitor.hpp: the tick-on-a-stop rule, its `previous_inside`
// and `on_stop` terms — leaving or reaching a limit with a zero velocity
// reading adds only what exceeds twice the period's motion at the speed limit
// (a 10 mrad step: 0.2 mrad beyond that allowance, under the 1 mrad bound),
// inside the limits the same step beside a zero velocity reading faults.
TEST_CASE("consistency: a tick that starts or ends on a limit with a zero velocity reading has the stop's allowance") {
  const Cfg2 c = exact_config();  // limits ±1 rad, speed limit 5 rad/s: the stop's allowance 2 · 5 · 2^-10 rad
  const double step = 0.01;       // 10 periods of the bound in one tick
  for (const double limit : {1.0, -1.0}) {
    const double in = limit > 0 ? -step : step;  // a step into the range
    {  // leaving the stop: on the limit, q̇ 0 → inside, moving inward at 1 rad/s
      Joint0 j;
      REQUIRE(j.feed(c, limit, 0.0) == Status::kOk);
      REQUIRE(j.feed(c, limit, 0.0) == Status::kOk);
      CHECK(j.feed(c, limit + in, limit > 0 ? -1.0 : 1.0) == Status::kOk);
    }
    {  // leaving the stop with both readings zero
      Joint0 j;
      REQUIRE(j.feed(c, limit, 0.0) == Status::kOk);
      CHECK(j.feed(c, limit + in, 0.0) == Status::kOk);
    }
    {  // reaching the stop: inside at 2 rad/s → on the limit, q̇ 0
      Joint0 j;
      REQUIRE(j.feed(c, limit + in, limit > 0 ? 2.0 : -2.0) == Status::kOk);
      CHECK(j.feed(c, limit, 0.0) == Status::kOk);
    }
    {  // beyond the limit (a stop 2 mrad outside), leaving it
      Joint0 j;
      REQUIRE(j.feed(c, limit * 1.002, 0.0) == Status::kOk);
      CHECK(j.feed(c, limit * 1.002 + in, 0.0) == Status::kOk);
    }
    {  // the same jump inside the limits: a position that moves beside a zero velocity reading
      Joint0 j;
      REQUIRE(j.feed(c, 0.5 * limit, 0.0) == Status::kOk);
      CHECK(j.feed(c, 0.5 * limit + in, 0.0) == Status::kStaleInput);
      Joint0 k;  // the previous velocity zero, the current one not
      REQUIRE(k.feed(c, 0.5 * limit, 0.0) == Status::kOk);
      CHECK(k.feed(c, 0.5 * limit + in, limit > 0 ? -1.0 : 1.0) == Status::kStaleInput);
      Joint0 l;  // the current velocity zero, the previous one not
      REQUIRE(l.feed(c, 0.5 * limit, limit > 0 ? 2.0 : -2.0) == Status::kOk);
      CHECK(l.feed(c, 0.5 * limit - in, 0.0) == Status::kStaleInput);
    }
  }
}

// Kills tracking_monitor.hpp's speed deadband: the test made to need both
// samples above the speed limit (`||` → `&&`), either test reversed or made
// inclusive, its 10 % made 20 %, and deadband()'s zero inside the band made 1.
TEST_CASE("consistency: above the speed limit a tick's terms lose 10 % of its motion, either sample fast enough") {
  const Cfg2 c = exact_config();  // speed limit 5 rad/s
  // (q̇ before, q̇ now, Δψ in periods of 1 rad/s, expected)
  struct Case {
    double qd0, qd1, dq;
    Status expected;
  };
  const Case cases[] = {
      {4.0, 6.0, 7.25, Status::kOk},          // only the new sample fast: backward 1.25 − 0.5 allowance, inside
      {6.0, 4.0, 7.25, Status::kOk},          // only the old one fast: forward 1.25 − 0.5
      {4.0, 6.0, 7.75, Status::kStaleInput},  // 1.75 − 0.5 is beyond: the allowance is 5 % of each speed
      {6.0, 4.0, 7.75, Status::kStaleInput},
      {6.0, 6.0, 6.3, Status::kOk},           // both terms 0.3 inside the 0.6 allowance: nothing added
      {5.0, 3.0, 6.2, Status::kStaleInput},   // exactly at the limit is not above it: no allowance
      {3.0, 5.0, 6.2, Status::kStaleInput},
      {1.0, 1.0, 2.05, Status::kStaleInput},  // slow: no allowance at all (1.05 beyond)
  };
  for (const Case& k : cases) {
    for (const double sign : {1.0, -1.0}) {
      Joint0 j;
      REQUIRE(j.feed(c, 0.0, sign * k.qd0) == Status::kOk);
      CHECK(j.feed(c, sign * k.dq * kP, sign * k.qd1) == k.expected);
    }
  }
}

// Kills tracking_monitor.hpp: `mismatch > tolerance` made `>=`.
TEST_CASE("drive torque: a measured torque exactly at the tolerance passes, the next double above it counts") {
  Cfg2 c = exact_config();
  c.drive_torque_tolerance_Nm = 0.5;
  c.drive_torque_tolerance_ratio = 0.25;  // 0.5 + 0.25 · 8 = 2.5 N·m, exact
  c.drive_mismatch_ticks = 1;
  for (const double off : {2.5, -2.5}) {
    Mon m;
    Sample in;
    Command out;
    in.torque_valid = 0x1;
    out.torque_Nm[0] = 8.0;
    REQUIRE(m.check(in, out, c, true) == Status::kOk);  // no previous command yet
    in.torque_Nm[0] = 8.0 + off;
    CHECK(m.check(in, out, c, true) == Status::kOk);
    in.torque_Nm[0] = std::nextafter(8.0 + off, off > 0 ? 20.0 : -20.0);
    CHECK(m.check(in, out, c, true) == Status::kDriveMismatch);
  }
}

// Kills tracking_monitor.hpp: reset() keeping has_previous_ (the first check
// after it compared the drive against the command before the reset).
TEST_CASE("tracking monitor reset: the first check after it has no previous command") {
  Cfg2 c = exact_config();
  c.drive_mismatch_ticks = 1;
  Mon m;
  Sample in;
  Command out;
  in.torque_valid = 0x3;
  out.torque_Nm << 10.0, -10.0;
  REQUIRE(m.check(in, out, c, true) == Status::kOk);
  m.reset();
  out.torque_Nm.setZero();
  CHECK(m.check(in, out, c, true) == Status::kOk);  // measured 0, commanded 10 before the reset: not compared
  in.torque_Nm << 3.0, 0.0;
  CHECK(m.check(in, out, c, true) == Status::kDriveMismatch);  // now 0 was commanded
}

// Kills tracking_monitor.hpp: the defaults has_previous_ and was_continuous_
// made true (a fresh monitor compared its first sample with zeros).
TEST_CASE("tracking monitor: the first check of a fresh monitor compares nothing") {
  Cfg2 c = exact_config();
  c.drive_mismatch_ticks = 1;
  Mon m;
  Sample in;
  Command out;
  in.position_rad << 0.5, -0.5;  // far from the zeros a fresh monitor holds
  in.torque_Nm << 3.0, -3.0;     // measured, with nothing commanded yet
  in.torque_valid = 0x3;
  out.desired_position_rad = in.position_rad;
  out.torque_Nm = in.torque_Nm;
  CHECK(m.check(in, out, c, true) == Status::kOk);
  CHECK(m.check(in, out, c, true) == Status::kOk);  // and the second agrees with the first
}

// Kills tracking_monitor.hpp: reset() keeping the backward or the forward
// consistency sum.
TEST_CASE("tracking monitor reset: both consistency sums start from zero") {
  const Cfg2 c = exact_config();
  for (const bool backward : {true, false}) {
    Joint0 j;
    REQUIRE(j.feed(c, 0.25, 0.0) == Status::kOk);
    REQUIRE(j.feed(c, 0.25 + 0.9 * kP, 0.0) == Status::kOk);  // both sums at 0.9 of the bound
    j.m.reset();
    // After the reset: one rule's term 1.5 (beyond alone), the other's 0.2, which
    // only a sum carried over the reset would lift past the bound.
    REQUIRE(j.feed(c, 0.5, backward ? 0.0 : 1.3) == Status::kOk);
    CHECK(j.feed(c, 0.5 + 1.5 * kP, backward ? 1.3 : 0.0) == Status::kOk);
  }
}

// Kills tracking_monitor.hpp: `q > position_min` made `>=` (a reading exactly
// on the lower limit is on the stop, exempt from the stuck check).
TEST_CASE("stuck reading: exempt exactly on the lower limit too") {
  const Cfg2 c = exact_config();
  Mon m;
  const V2 on_limit(c.position_min_rad[0], c.position_max_rad[1]);
  const V2 moving(1.0, -1.0);
  for (int t = 0; t < 100; ++t) { REQUIRE(m.check(on_limit, on_limit, moving, c) == Status::kOk); }
}

// ---- the tick controller's fault path -----------------------------------------------

namespace {

// A controller on a "blocked" arm: the readings are what the test sets, not a
// plant's answer, so that a reading can sit beyond a limit, stay off the
// start posture, or move only when told. Binary-exact period (2^-10 s) and
// start posture (0), so that homing and settle counts are exact. After every
// tick it checks what every tick must satisfy: the torque is the PD law on
// the command the tick reports, clamped to ±torque_max (zero in kFault under
// kZeroTorque or without a usable reading), the command inside the limits,
// rollout_tick 0 outside kRollout.
template <typename S>
struct BlockedT {
  using Learner = iwpgpe::PgpeLearner<S, 55, 8, 4>;
  using Ctl = TickController<ReachingBinding<S>, Learner>;
  Ctl ctl;
  typename Ctl::Config cfg = Ctl::default_config();
  typename Ctl::Input in;
  typename Ctl::Output out;
  std::uint32_t sequence = 0;
  bool usable = true;  // the test's own knowledge of the sample: finite and plausible

  BlockedT() {
    cfg.period_s = static_cast<S>(kP);
    cfg.start_posture_rad.setZero();
    cfg.rollout_ticks = 20;
    cfg.homing_min_duration_s = static_cast<S>(10 * kP);
    cfg.settle_ticks = 3;
    cfg.settle_position_rad = static_cast<S>(0.25);
    cfg.settle_velocity_rad_s = static_cast<S>(0.5);
    cfg.settle_timeout_ticks = 4;
    cfg.check_stuck_reading = false;  // the readings stand still on purpose
    cfg.check_tracking = false;
    auto lc = Learner::default_config();
    lc.samples_per_update = 2;
    lc.reuse_window = 4;
    REQUIRE(ctl.learner().configure(lc, Learner::Vector::Zero(), 3U) == Status::kOk);
    in.position_rad.setZero();
    in.velocity_rad_s.setZero();
    in.measurement.setConstant(static_cast<S>(0.1));
  }
  void configure() { REQUIRE(ctl.configure(cfg) == Status::kOk); }
  void tick(bool enable = true) {
    in.sequence = sequence;
    in.timestamp_s = sequence * kP;
    in.enable = enable;
    ctl.tick(in, out);
    ++sequence;
    check_invariants();
  }
  void rearm() {
    tick(false);
    tick(true);
  }
  /// Ticks (enabled) while the phase is `p`; returns how many ticks it stayed (the tick that left it not counted).
  int ticks_in(Phase p, int limit = 100000) {
    int n = 0;
    while (n < limit) {
      tick();
      if (out.phase != p) { break; }
      ++n;
    }
    return n;
  }
  void check_invariants() {
    INFO("phase " << phase_name(out.phase) << ", tick " << sequence);
    const bool pd = out.phase != Phase::kFault || (cfg.fault_mode == FaultMode::kHoldPosture && usable);
    const S eps = std::numeric_limits<S>::epsilon();
    for (int i = 0; i < 5; ++i) {
      S expected = 0;  // the PD law in the controller's own precision and order
      if (pd) {
        expected = -(cfg.kp_Nm_rad[i] * (in.position_rad[i] - out.desired_position_rad[i]) +
                     cfg.kd_Nm_s_rad[i] * (in.velocity_rad_s[i] - out.desired_velocity_rad_s[i]));
        expected = std::max(-cfg.torque_max_Nm[i], std::min(cfg.torque_max_Nm[i], expected));
      }
      CHECK(std::abs(out.torque_Nm[i] - expected) <= 4 * eps * (1 + std::abs(expected)));
      CHECK(out.desired_position_rad[i] >= cfg.position_min_rad[i]);
      CHECK(out.desired_position_rad[i] <= cfg.position_max_rad[i]);
      CHECK(std::abs(out.desired_velocity_rad_s[i]) <= cfg.velocity_max_rad_s[i]);
    }
    if (out.phase != Phase::kRollout) { CHECK(out.rollout_tick == 0U); }
  }
};
using Blocked = BlockedT<double>;

}  // namespace

// Kills tick_controller.hpp: the reading's clamp into the limits removed
// (run_tick), and out.rollout_tick's reset to 0 made 1.
TEST_CASE("a reading beyond a limit (inside the margin) is held, homed from and rolled out from at the limit") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.cfg.position_max_rad[0] = 0.1;
  b.configure();
  b.in.position_rad[0] = 0.13;  // 0.03 beyond, reading_margin_rad 0.5: plausible, settled (0.25)
  b.rearm();
  int rollout_ticks = 0;
  std::uint32_t k = 0;  // the tick within the current rollout
  Phase previous = b.out.phase;
  for (int t = 0; t < 200; ++t) {
    b.tick();
    if (b.out.phase == Phase::kRollout) {
      if (previous != Phase::kRollout) {
        k = 0;
        CHECK(b.out.desired_position_rad[0] == 0.1);  // ψ^des(0) = ψ(0), clamped
      }
      CHECK(b.out.rollout_tick == k);
      ++k;
      ++rollout_ticks;
    }
    previous = b.out.phase;
  }
  CHECK(rollout_ticks >= 20);
  b.tick(false);  // enable off: kFault, holding the clamped reading
  REQUIRE(b.out.phase == Phase::kFault);
  CHECK(b.out.desired_position_rad[0] == 0.1);
  b.tick(false);
}

// Kills tick_controller.hpp: the homing's velocity clamp removed (the path,
// planned at homing_max_speed_rad_s, outruns a joint limited to 0.2 rad/s).
TEST_CASE("homing faster than a joint's velocity limit: the command is clamped and the torque follows it") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.cfg.velocity_max_rad_s[1] = 0.2;  // homing_max_speed_rad_s 2
  b.configure();
  b.in.position_rad[1] = 0.6;
  b.rearm();
  REQUIRE(b.out.phase == Phase::kHoming);
  bool clamped = false;
  for (int t = 0; t < 400 && b.out.phase == Phase::kHoming; ++t) {
    b.tick();
    clamped = clamped || b.out.clamped;
  }
  CHECK(clamped);
}

// Kills tick_controller.hpp configure(): the hold posture's clamp into new
// limits removed, and `if (!has_reading_) hold = …` negated (configure in
// kFault moved the hold to where the arm drifted to).
TEST_CASE("configure in kFault keeps the latched hold posture, clamped into the new limits") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.configure();
  b.in.position_rad[0] = 0.6;
  b.rearm();
  b.tick();
  b.tick(false);  // latched at 0.6
  REQUIRE(b.out.phase == Phase::kFault);
  REQUIRE(b.out.desired_position_rad[0] == 0.6);
  b.in.position_rad[0] = 0.4;  // the arm sags while held
  b.tick(false);
  b.configure();  // the same limits: the hold stays at 0.6
  b.tick(false);
  CHECK(b.out.desired_position_rad[0] == 0.6);
  b.cfg.position_max_rad[0] = 0.3;  // narrower: the hold comes inside, and the torque pulls there
  b.configure();
  b.tick(false);
  CHECK(b.out.desired_position_rad[0] == 0.3);
  CHECK(b.out.torque_Nm[0] < 0.0);
}

// Kills tick_controller.hpp configure(): `if (!has_reading_)` negated on
// either line (before any reading the hold posture is the start posture).
TEST_CASE("before any reading the hold posture is the configured start posture") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.cfg.start_posture_rad << 0.25, -0.25, 0.5, -0.5, 0.125;
  b.configure();
  b.ctl.tick_without_input(b.out);
  CHECK(b.out.phase == Phase::kFault);
  CHECK(b.out.desired_position_rad == b.cfg.start_posture_rad);
  CHECK(b.out.torque_Nm.isZero());
}

// Kills tick_controller.hpp: a refused rollout entry's handling — the phase
// set to kFault, the refusal latched as the reason and reported, the learner's
// pending draw discarded — and abandon_rollout()'s test made `||` (it
// discarded and counted a draw the controller does not own).
TEST_CASE("a rollout entry the learner refuses lands in kFault with the refusal as its reason, and the next one runs") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.configure();
  Blocked::Learner::Vector theta;
  REQUIRE(b.ctl.learner().draw(theta) == Status::kOk);  // a draw outside the controller: the next begin() is refused
  b.configure();  // not the controller's rollout: configure() leaves it alone
  CHECK(b.ctl.discarded_rollouts() == 0U);
  CHECK(b.ctl.learner().has_pending());
  b.rearm();  // homing tick 1; the path's 10 and 2 more settled ticks, then the entry
  CHECK(b.ticks_in(Phase::kHoming) == 11);
  CHECK(b.out.phase == Phase::kFault);
  CHECK(b.out.status == Status::kRolloutInProgress);
  CHECK(b.out.fault_reason == Status::kRolloutInProgress);
  CHECK(b.ctl.fault_reason() == Status::kRolloutInProgress);
  CHECK_FALSE(b.ctl.learner().has_pending());  // the refused entry dropped it
  b.tick();
  CHECK(b.out.phase == Phase::kFault);  // latched
  b.rearm();
  CHECK(b.ticks_in(Phase::kHoming) == 11);
  CHECK(b.out.phase == Phase::kRollout);
  CHECK(b.out.status == Status::kOk);
}

// Kills tick_controller.hpp homing: settled_ticks_ or waited_ticks_ starting
// at 1, the settled count reset to 1 instead of 0, `settled_ticks_ >=
// settle_ticks` made `>`, the settle timeout test reversed, the settle loop
// skipping joint 0, and the settle bounds made inclusive.
TEST_CASE("homing: exactly the path's ticks plus settle_ticks - 1, a broken settle starts the count again, the timeout on its tick") {
  {  // at rest on the start posture: 10 path ticks, settled on the 10th, 11th, 12th
    auto rig = std::make_unique<Blocked>();
    Blocked& b = *rig;
    b.configure();
    b.rearm();
    REQUIRE(b.out.phase == Phase::kHoming);
    CHECK(b.ticks_in(Phase::kHoming) + 1 == 12);  // the re-arm tick was the first
    CHECK(b.out.phase == Phase::kRollout);
  }
  {  // the path ends on tick 10 (settled 1), 11 settled (2), 12 too fast (0), 13, 14, 15 settled: homed
    auto rig = std::make_unique<Blocked>();
    Blocked& b = *rig;
    b.cfg.settle_timeout_ticks = 100;
    b.configure();
    b.rearm();  // tick 1
    for (int n = 2; n <= 11; ++n) {
      b.tick();
      REQUIRE(b.out.phase == Phase::kHoming);
    }
    b.in.velocity_rad_s[2] = 1.0;
    b.tick();  // tick 12: too fast
    REQUIRE(b.out.phase == Phase::kHoming);
    b.in.velocity_rad_s[2] = 0.0;
    CHECK(b.ticks_in(Phase::kHoming) == 3);  // ticks 13, 14, 15
    CHECK(b.out.phase == Phase::kRollout);
  }
  // Never settled: the path's ticks, then settle_timeout_ticks (4) more, then kFault.
  struct Off {
    int joint;
    double q, qd;
  };
  for (const Off off : {Off{0, 0.5, 0.0}, Off{0, 0.25, 0.0}, Off{0, -0.25, 0.0}, Off{3, 0.0, 0.5}, Off{0, 0.0, -0.5}}) {
    auto rig = std::make_unique<Blocked>();
    Blocked& b = *rig;
    b.configure();  // settle_timeout_ticks 4
    b.in.position_rad[off.joint] = off.q;
    b.in.velocity_rad_s[off.joint] = off.qd;
    MinJerkPath<double, 5> path;
    path.start(b.in.position_rad, b.cfg.start_posture_rad, b.cfg.homing_min_duration_s, b.cfg.homing_max_speed_rad_s,
               b.cfg.period_s);
    b.rearm();
    const int homing = 1 + b.ticks_in(Phase::kHoming);
    INFO("joint " << off.joint << " at " << off.q << " rad, " << off.qd << " rad/s");
    CHECK(homing == static_cast<int>(path.ticks()) + 4);
    CHECK(b.out.phase == Phase::kFault);
    CHECK(b.out.fault_reason == Status::kOutOfRange);
  }
  {  // a timeout of one tick
    auto rig = std::make_unique<Blocked>();
    Blocked& b = *rig;
    b.cfg.settle_timeout_ticks = 1;
    b.configure();
    b.in.velocity_rad_s[4] = 0.75;
    b.rearm();
    CHECK(1 + b.ticks_in(Phase::kHoming) == 10 + 1);
    CHECK(b.out.fault_reason == Status::kOutOfRange);
  }
}

// Kills tick_controller.hpp start_rollout(): the return's start made 1, the
// discount's start made 2 (the recorded return is Σ γ^t r_t of the rollout's
// own ticks).
TEST_CASE("the recorded return is the discounted sum of the rollout's rewards") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.configure();
  b.rearm();
  for (int rollout = 0; rollout < 2; ++rollout) {
    double expected = 0, discount = 1;
    while (b.out.phase != Phase::kRollout) { b.tick(); }
    while (b.out.phase == Phase::kRollout) {
      double r = 0;
      REQUIRE(ReachingBinding<double>::reward(b.in.position_rad, b.out.desired_position_rad, b.in.measurement, r) ==
              Status::kOk);
      expected += discount * r;
      discount *= b.cfg.discount;
      b.tick();
    }
    while (b.out.phase != Phase::kRecord) { b.tick(); }
    CHECK(b.ctl.last_rollout().return_value == Approx(expected).epsilon(1e-12));
    CHECK(b.ctl.last_rollout().return_value != 0.0);
  }
}

// Kills tick_controller.hpp run_rollout(): a non-finite policy output's
// handling — its test made `&&`, the zero velocity it gets, the fault it
// leaves for the next tick (removed, or its status test reversed).
TEST_CASE("a policy output that overflows commands zero velocity and faults out_of_range on the next tick") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.configure();
  b.in.position_rad.setConstant(0.1);  // φ = [0.1 × 5, 0 × 5, 1]: θ at the largest double overflows Θᵀφ
  Blocked::Ctl::Parameters theta = Blocked::Ctl::Parameters::Constant(std::numeric_limits<double>::max());
  Blocked::Ctl::Features phi;
  REQUIRE(ReachingBinding<double>::features(b.in.position_rad, b.in.velocity_rad_s, b.in.measurement, phi) ==
          Status::kOk);
  Blocked::Ctl::JointVector u;
  Blocked::Ctl::Policy::act(theta, phi, u);
  REQUIRE_FALSE(u.allFinite());
  REQUIRE(b.ctl.request_evaluation(theta) == Status::kOk);
  b.rearm();
  b.ticks_in(Phase::kHoming);
  REQUIRE(b.out.phase == Phase::kRollout);
  CHECK(b.out.desired_velocity_rad_s.isZero());
  b.tick();
  CHECK(b.out.phase == Phase::kFault);
  CHECK(b.out.fault_reason == Status::kOutOfRange);
}

// Kills tick_controller.hpp run_rollout()'s limit rule: `q̇ > 0` made `>= 0`
// or `> 1`, `q̇ < 0` made `<= 0`, the clamp flag it sets made false, and the
// clamp of the next ψ^des into the limits removed.
TEST_CASE("rollout on a limit: pushing outward is stopped and reported, a zero command is not a clamp") {
  for (const double push : {0.5, 0.0}) {
    auto rig = std::make_unique<Blocked>();
    Blocked& b = *rig;
    b.cfg.position_max_rad[0] = 0.1;
    b.cfg.position_min_rad[1] = -0.1;
    b.cfg.position_max_rad[2] = 0.1;
    b.configure();
    b.in.position_rad << 0.1, -0.1, 0.1 - 1e-4, 0.0, 0.0;  // on the upper, on the lower limit, just inside
    Blocked::Ctl::Parameters theta = Blocked::Ctl::Parameters::Zero();
    constexpr int kF = Blocked::Ctl::kFeatures;  // θ[a·F + f] = Θ(f, a); f = F − 1 is the bias
    theta[0 * kF + kF - 1] = push;
    theta[1 * kF + kF - 1] = -push;
    theta[2 * kF + kF - 1] = push;
    REQUIRE(b.ctl.request_evaluation(theta) == Status::kOk);
    b.rearm();
    b.ticks_in(Phase::kHoming);
    REQUIRE(b.out.phase == Phase::kRollout);
    INFO("push " << push);
    int ticks = 0;
    while (b.out.phase == Phase::kRollout) {
      CHECK(b.out.desired_velocity_rad_s[0] == 0.0);
      CHECK(b.out.desired_velocity_rad_s[1] == 0.0);
      CHECK(b.out.clamped == (push != 0.0));
      b.tick();
      ++ticks;
    }
    CHECK(ticks == 20);
  }
}

// Kills tick_controller.hpp monitor(): `phase == kRollout || phase == kHoming`
// made `&&` (the consistency sums then never ran through the controller).
TEST_CASE("the controller runs the consistency check while homing: a reading that moves beside a zero velocity faults") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.cfg.check_stuck_reading = true;
  b.configure();
  b.rearm();
  REQUIRE(b.out.phase == Phase::kHoming);
  int ticks = 0;
  while (b.out.phase == Phase::kHoming && ticks < 5) {
    b.in.position_rad[3] += 0.005;  // 5 mrad a tick, the velocity reading 0
    b.tick();
    ++ticks;
  }
  CHECK(b.out.phase == Phase::kFault);
  CHECK(b.out.fault_reason == Status::kStaleInput);
  CHECK(ticks <= 3);
}

// Kills tick_controller.hpp run_rollout(): the fault of a reward the task
// cannot compute removed (a hand position finite but too far to square).
TEST_CASE("a reward the task cannot compute faults non_finite_input on the next tick") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.configure();
  b.in.measurement << 1e200, 0.0, 0.0;  // finite: the guard passes it
  b.rearm();
  b.ticks_in(Phase::kHoming);
  REQUIRE(b.out.phase == Phase::kRollout);
  b.tick();
  CHECK(b.out.phase == Phase::kFault);
  CHECK(b.out.fault_reason == Status::kNonFiniteInput);
}

// Kills tracking_monitor.hpp: kConsistencyTicks (1000) changed, and either
// constant of kKeep = 1 − 1/kConsistencyTicks: a constant missed motion m per
// tick sums to 1000 m at most (the sums forget with a time constant of 1000
// ticks), so m just under 1/1000 of the bound never faults, m just over it does.
TEST_CASE("consistency: the sums forget with a time constant of exactly 1000 ticks") {
  const Cfg2 c = exact_config();
  for (const double per_tick : {kP / 1000.5, kP / 999.5}) {
    Joint0 j;
    int faulted_at = -1;
    for (int t = 0; t < 12000 && faulted_at < 0; ++t) {
      if (j.feed(c, 0.25 + t * per_tick, 0.0) != Status::kOk) { faulted_at = t; }  // a velocity reading of 0
    }
    INFO("missed motion per tick: bound / " << kP / per_tick);
    if (per_tick < kP / 1000) {
      CHECK(faulted_at == -1);  // the sums approach 0.9995 of the bound
    } else {
      CHECK(faulted_at > 7000);  // 1000 m (1 − k^n) passes the bound after ≈ 7,600 ticks
      CHECK(faulted_at < 8500);
    }
  }
}

// Kills tick_controller.hpp run_homing(): the clamp of the path's point into
// the limits removed. In float the min-jerk shape 10s³ − 15s⁴ + 6s⁵ rounds to
// 1.0000005 at s = 308/309, so a 1-rad path of 309 periods ending on a limit
// overshoots it by 5e-7 rad on its 308th tick.
TEST_CASE("a float homing path that ends on a limit overshoots it by rounding: the command is clamped, the torque follows") {
  auto rig = std::make_unique<BlockedT<float>>();
  BlockedT<float>& b = *rig;
  b.cfg.position_max_rad[0] = 0.5f;
  b.cfg.start_posture_rad[0] = 0.5f;  // on the limit (validate() allows it)
  b.cfg.homing_min_duration_s = static_cast<float>(309 * kP);
  b.cfg.homing_max_speed_rad_s = 10.0f;  // so that the duration is the minimum's: 309 periods
  b.cfg.velocity_max_rad_s.setConstant(10.0f);
  b.configure();
  b.in.position_rad[0] = -0.5f;
  b.rearm();
  REQUIRE(b.out.phase == Phase::kHoming);
  bool over = false;
  for (int t = 2; t <= 309; ++t) {
    b.in.position_rad = b.out.desired_position_rad;  // an arm that follows its command exactly
    b.tick();
    REQUIRE(b.out.phase == Phase::kHoming);
    over = over || b.out.clamped;
  }
  CHECK(b.out.desired_position_rad[0] == 0.5f);
  CHECK(over);  // the 308th point was clamped back onto the limit
}

// Kills tick_controller.hpp monitor(): `s != kOk && pending_fault_ == kOk`
// made `||` (a monitor finding then replaced a fault found earlier in the
// same tick): the first finding of a tick is the fault's reason.
TEST_CASE("a settle timeout and a monitor finding on the same tick: the timeout, found first, is the reason") {
  auto rig = std::make_unique<Blocked>();
  Blocked& b = *rig;
  b.cfg.check_stuck_reading = true;  // the consistency check on
  b.cfg.settle_velocity_rad_s = 0.001;
  b.configure();
  b.in.velocity_rad_s[4] = 0.002;  // never settled, and far too slow to add up to a consistency finding
  b.rearm();                       // homing tick 1; the path ends on 10, the timeout (4) trips on 14
  for (int t = 2; t <= 13; ++t) {
    b.tick();
    REQUIRE(b.out.phase == Phase::kHoming);
  }
  b.in.position_rad[2] = 0.01;  // tick 14: a jump beside a zero velocity reading, the monitor's finding
  b.tick();
  REQUIRE(b.out.phase == Phase::kHoming);
  b.tick();
  CHECK(b.out.phase == Phase::kFault);
  CHECK(b.out.fault_reason == Status::kOutOfRange);
}
