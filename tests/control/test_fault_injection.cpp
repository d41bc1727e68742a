// Fault injection in the simulated loop: each fault kind on the
// sim arm / Wii cart-pole rig, through the real TickController with the
// default IW-PGPE learner and host-sim's operator (re-arm after a fault).
// Each scenario asserts:
//  * the controller enters kFault with the expected reason within a stated
//    number of ticks of the fault's first tick;
//  * every output of every tick is finite and inside the configured limits
//    (|τ| ≤ torque_max, |ψ̇^des| ≤ velocity_max, ψ^des within the position
//    limits: clamp.hpp's contract), faulted or not;
//  * after the fault clears and the re-arm, learning goes on: rollouts are
//    recorded and updates run;
//  * no corrupted rollout is recorded: every return in the learner's ring is,
//    bit for bit, that of its θ re-run on a clean plant from the same start
//    state, and every rollout a fault cut short was discarded.
// What the controller cannot see (tracking_monitor.hpp) is pinned down at
// the end of the file.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>

#include "fault_loop.hpp"

using namespace iwpgpe_test::faults;
using iwpgpe::sim::Channel;
using iwpgpe::sim::FaultKind;
using Spec = iwpgpe::sim::FaultSpec<double>;

namespace {

/// What a scenario saw of its fault.
struct Seen {
  std::uint32_t start = 0;  ///< the fault's first tick
  std::uint32_t end = 0;    ///< the first tick after it
  bool detected = false;
  std::uint32_t delay = 0;  ///< ticks from start to the first entry into kFault
  Status reason = Status::kOk;
  std::uint32_t updates_at_end = 0;
  std::uint32_t rollouts_at_end = 0;
};

Spec spec(FaultKind kind, std::uint32_t duration_ticks, int index = 0, Channel channel = Channel::kPosition) {
  Spec f;
  f.kind = kind;
  f.duration_ticks = duration_ticks;
  f.index = index;
  f.channel = channel;
  return f;
}

/// A fault-free loop with `seed` after `updates` updates, learned once and
/// copied by every scenario that starts there (the loop is deterministic).
template <class Env>
const FaultLoop<Env>& warmed(std::uint64_t seed, std::uint32_t updates) {
  static std::map<std::pair<std::uint64_t, std::uint32_t>, std::unique_ptr<FaultLoop<Env>>> cache;
  auto& slot = cache[{seed, updates}];
  if (!slot) {
    const FaultLoop<Env>* start = nullptr;  // the longest shorter run of this seed, if any
    std::uint32_t done = 0;
    for (const auto& [key, loop] : cache) {
      if (key.first == seed && key.second < updates && loop != nullptr && key.second >= done) {
        start = loop.get();
        done = key.second;
      }
    }
    slot = start != nullptr ? std::make_unique<FaultLoop<Env>>(*start) : std::make_unique<FaultLoop<Env>>(seed);
    REQUIRE(slot->configure_status() == Status::kOk);
    REQUIRE(slot->run_updates(updates - done, (updates - done) * 20000U));
    REQUIRE(slot->entries.empty());
  }
  return *slot;
}

/// From warmed(seed, warm_updates), runs to rollout tick `at_tick` of the
/// next rollout, schedules `f` from the next tick on (its start_tick is
/// overwritten), runs through it and on until, after its end, a rollout has
/// been completed and an update has run.
template <class Env>
std::unique_ptr<FaultLoop<Env>> run_scenario(std::uint64_t seed, Spec f, std::uint32_t warm_updates,
                                             std::uint32_t at_tick, Seen& seen, bool torque_sensors = true) {
  seen = Seen{};
  auto loop = std::make_unique<FaultLoop<Env>>(warmed<Env>(seed, warm_updates));
  loop->measure_torque = torque_sensors;  // off: the drives report no torque (torque_valid 0)
  REQUIRE(loop->run_to_rollout_tick(at_tick, 20000U));
  REQUIRE(loop->entries.empty());
  f.start_tick = loop->ticks();
  REQUIRE(loop->injector.add(f) == Status::kOk);
  seen.start = f.start_tick;
  seen.end = f.start_tick + f.duration_ticks;
  while (loop->ticks() < seen.end) { loop->tick(); }
  seen.updates_at_end = loop->ctl.updates();
  seen.rollouts_at_end = loop->ctl.rollouts_completed();
  for (std::uint32_t i = 0; i < 40000U && (loop->ctl.updates() == seen.updates_at_end ||
                                           loop->ctl.rollouts_completed() == seen.rollouts_at_end);
       ++i) {
    loop->tick();
  }
  for (const auto& e : loop->entries) {
    if (e.tick >= seen.start) {
      seen.detected = true;
      seen.delay = e.tick - seen.start;
      seen.reason = e.reason;
      break;
    }
  }
  return loop;
}

/// The four promises of the file comment, for a fault that began in a rollout.
template <class Env>
void check_scenario(const FaultLoop<Env>& loop, const Seen& seen, Status reason, std::uint32_t max_delay) {
  INFO(Env::kName << ": fault on ticks [" << seen.start << ", " << seen.end << "), " << loop.entries.size()
                  << " entries into kFault, the first " << seen.delay << " ticks after its start");
  CHECK(loop.limit_violations() == 0U);
  REQUIRE(seen.detected);
  CHECK(iwpgpe::status_name(seen.reason) == iwpgpe::status_name(reason));
  CHECK(seen.delay <= max_delay);
  CHECK(loop.ctl.updates() > seen.updates_at_end);
  CHECK(loop.ctl.rollouts_completed() > seen.rollouts_at_end);
  CHECK(loop.cut_rollouts() >= 1U);
  CHECK(loop.kept_cut_rollouts() == 0U);
  CHECK(loop.ctl.discarded_rollouts() == loop.cut_rollouts());
  CHECK(loop.ctl.learner().rollouts().size() > 0U);
  CHECK(loop.corrupted_records(seen.start) == 0U);
}

template <class Env>
void measure(std::uint32_t seeds, std::uint32_t updates, bool canonical) {
  TrackingStats all;
  std::uint32_t false_faults = 0;
  for (std::uint32_t s = 1; s <= seeds; ++s) {
    auto loop = std::make_unique<FaultLoop<Env>>(s, canonical);
    REQUIRE(loop->configure_status() == Status::kOk);
    REQUIRE(loop->run_updates(updates, updates * 20000U));
    CHECK(loop->entries.empty());
    const TrackingStats& t = loop->stats;
    all.max_error_rad = std::max(all.max_error_rad, t.max_error_rad);
    all.max_homing_error_rad = std::max(all.max_homing_error_rad, t.max_homing_error_rad);
    all.max_unchanged_motion_rad = std::max(all.max_unchanged_motion_rad, t.max_unchanged_motion_rad);
    all.max_unchanged_motion_at_stop_rad = std::max(all.max_unchanged_motion_at_stop_rad, t.max_unchanged_motion_at_stop_rad);
    all.max_consistency_rad = std::max(all.max_consistency_rad, t.max_consistency_rad);
    all.max_stop_term_share = std::max(all.max_stop_term_share, t.max_stop_term_share);
    all.max_torque_excess_Nm = std::max(all.max_torque_excess_Nm, t.max_torque_excess_Nm);
    all.rollouts += t.rollouts;
    false_faults += static_cast<std::uint32_t>(loop->entries.size());
    for (int k = 0; k < TrackingStats::kBounds; ++k) {
      all.longest_run_over[k] = std::max(all.longest_run_over[k], t.longest_run_over[k]);
    }
    for (int j = 0; j < 5; ++j) {
      all.max_error_by_joint_rad[j] = std::max(all.max_error_by_joint_rad[j], t.max_error_by_joint_rad[j]);
    }
    all.ticks += t.ticks;
  }
  const double* by_joint = all.max_error_by_joint_rad;
  WARN(Env::kName << (canonical ? ", canonical trials" : ", homing from where the rollout ended") << ": " << seeds
                  << " seeds x " << updates << " updates, " << all.ticks << " ticks outside kFault: max |q_des - q| "
                  << all.max_error_rad << " rad (by joint " << by_joint[0] << " " << by_joint[1] << " " << by_joint[2]
                  << " " << by_joint[3] << " " << by_joint[4] << "; in homing " << all.max_homing_error_rad
                  << "), longest run over 0.6/0.8/1.0/1.2 rad: " << all.longest_run_over[0] << "/"
                  << all.longest_run_over[1] << "/" << all.longest_run_over[2] << "/" << all.longest_run_over[3]
                  << " ticks; max commanded motion while a reading inside the limits stood still "
                  << all.max_unchanged_motion_rad << " rad (on or beyond a limit, the motion away from it "
                  << all.max_unchanged_motion_at_stop_rad << " rad); max |position - integrated velocity| "
                  << all.max_consistency_rad << " rad (on a hard stop, " << all.max_stop_term_share
                  << " of the allowance); max torque error beyond the ratio "
                  << all.max_torque_excess_Nm << " N m; " << all.rollouts << " rollouts, " << false_faults
                  << " faults");
}

}  // namespace

// ---- the injector on its own ---------------------------------------------

TEST_CASE("fault injector: each kind does what it says, on its ticks only") {
  using Injector = iwpgpe::sim::FaultInjector<double, 5, 3>;
  using Input = FaultLoop<ReachingEnv>::Ctl::Input;
  Injector inj;
  Spec nan = spec(FaultKind::kNanBurst, 2, 2, Channel::kMeasurement);
  nan.start_tick = 3;
  Spec stuck = spec(FaultKind::kStuckSensor, 3, 1, Channel::kPositionAndVelocity);
  stuck.start_tick = 2;
  Spec sat = spec(FaultKind::kTorqueSaturation, 1, 4);
  sat.start_tick = 1;
  sat.torque_gain = 0.5;
  sat.torque_limit_Nm = 2;
  Spec lock = spec(FaultKind::kJointLocked, 2, 0);
  lock.start_tick = 1;
  for (const Spec& f : {nan, stuck, sat, lock}) { REQUIRE(inj.add(f) == Status::kOk); }
  CHECK(inj.add(spec(FaultKind::kStuckSensor, 1, 1, Channel::kMeasurement)) == Status::kInvalidConfig);
  CHECK(inj.add(spec(FaultKind::kNanBurst, 0)) == Status::kInvalidConfig);
  CHECK(inj.add(spec(FaultKind::kDropout, 1, 5)) == Status::kInvalidConfig);
  CHECK(inj.size() == 4U);

  Input in;
  for (std::uint32_t t = 0; t < 6; ++t) {
    in.sequence = t;
    in.position_rad.setConstant(0.1 * t);
    in.velocity_rad_s.setConstant(t);
    in.measurement.setConstant(t);
    REQUIRE(inj.sense(t, in));
    CHECK(std::isnan(in.measurement[2]) == (t == 3 || t == 4));
    CHECK(in.position_rad[1] == Approx(t >= 2 && t < 5 ? 0.1 : 0.1 * t));  // frozen at tick 1's value
    CHECK(in.velocity_rad_s[1] == (t >= 2 && t < 5 ? 1.0 : t));
    CHECK(in.position_rad[0] == Approx(0.1 * t));  // the other joints untouched
  }
  const JointVector tau = JointVector::Constant(10.0);
  JointVector got;
  inj.actuate(1, tau, got);
  CHECK(got[4] == 2.0);  // 0.5 · 10, clipped at 2
  CHECK(got[0] == 0.0);  // locked: no torque
  CHECK(got[1] == 10.0);
  inj.actuate(2, tau, got);
  CHECK(got[4] == 10.0);
  JointVector q = JointVector::Constant(0.3);
  JointVector qd = JointVector::Constant(1.0);
  CHECK_FALSE(inj.constrain(0, q, qd));
  CHECK(inj.constrain(1, q, qd));  // holds 0.3 and stops the joint
  CHECK(qd[0] == 0.0);
  q[0] = 0.35;
  qd[0] = 0.2;
  CHECK(inj.constrain(2, q, qd));
  CHECK(q[0] == 0.3);
  CHECK(qd[0] == 0.0);
  CHECK(qd[1] == 1.0);

  Injector drop;
  Spec d = spec(FaultKind::kDropout, 2);
  d.start_tick = 1;
  Spec r = spec(FaultKind::kRepeatedSample, 1);
  r.start_tick = 3;
  REQUIRE(drop.add(d) == Status::kOk);
  REQUIRE(drop.add(r) == Status::kOk);
  bool present[5] = {};
  std::uint32_t sequence[5] = {};
  for (std::uint32_t t = 0; t < 5; ++t) {
    in.sequence = 100U + t;
    present[t] = drop.sense(t, in);
    sequence[t] = in.sequence;
  }
  CHECK(present[0]);
  CHECK_FALSE(present[1]);
  CHECK_FALSE(present[2]);
  CHECK(present[3]);
  CHECK(sequence[3] == 100U);  // the last delivered sample again
  CHECK(sequence[4] == 104U);

  iwpgpe::sim::RandomFaults<double> rf;
  rf.count = 10;
  Injector a;
  Injector b;
  REQUIRE(a.randomize(7U, rf) == Status::kOk);
  REQUIRE(b.randomize(7U, rf) == Status::kOk);
  REQUIRE(a.size() == 10U);
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a.fault(i).kind == b.fault(i).kind);
    CHECK(a.fault(i).start_tick == b.fault(i).start_tick);
    CHECK(a.fault(i).duration_ticks == b.fault(i).duration_ticks);
    CHECK(a.fault(i).index == b.fault(i).index);
  }
  rf.count = 33;
  CHECK(a.randomize(7U, rf) == Status::kInvalidConfig);
  CHECK(a.size() == 10U);
}

// ---- no false alarms ------------------------------------------------------

namespace {
// Five updates of normal learning on one task: no fault at all, and the
// quantities the monitor bounds well inside its bounds. The loop is returned
// for the checks that need both tasks' runs.
template <typename Env, typename Config>
std::unique_ptr<FaultLoop<Env>> check_normal_run(std::uint64_t seed, bool canonical, const Config& c) {
  auto loop = std::make_unique<FaultLoop<Env>>(seed, canonical);
  REQUIRE(loop->run_updates(5, 5U * 20000U));
  CHECK(loop->entries.empty());
  CHECK(loop->stats.max_error_rad < 0.8 * c.tracking_error_max_rad);
  CHECK(loop->stats.max_unchanged_motion_rad < 0.5 * c.stuck_reading_motion_rad);
  CHECK(loop->stats.max_consistency_rad < 0.5 * c.velocity_consistency_rad);
  CHECK(loop->stats.max_stop_term_share < 0.75);  // a joint meets or leaves a stop within one period's motion: 0.5
  CHECK(loop->stats.max_torque_excess_Nm < 0.7 * c.drive_torque_tolerance_Nm);
  return loop;
}
}  // namespace

// The monitor's defaults against normal learning, in short (the full
// measurement behind them is the hidden case below): no fault at all, and
// the quantities it bounds well inside its bounds.
TEST_CASE("normal learning on both tasks never trips the tracking monitor, its torque or consistency checks") {
  const auto c = FaultLoop<ReachingEnv>::config();
  for (const std::uint64_t seed : {1U}) {
    for (const bool canonical : {true, false}) {
      const auto reach = check_normal_run<ReachingEnv>(seed, canonical, c);
      const auto cart = check_normal_run<CartPoleEnv>(seed, canonical, c);
      if (canonical) {
        CHECK(reach->corrupted_records() == 0U);  // the comparison itself: a healthy run is clean
        CHECK(cart->corrupted_records() == 0U);
      }
    }
  }
}

// The measurement behind ControllerConfig's monitor defaults (release build):
//   IWPGPE_MEASURE_SEEDS=100 ./build/release/tests/control/control_faults "[.measure]"
TEST_CASE("measure: tracking errors of the default learner on the sim, no faults", "[.measure]") {
  const char* s = std::getenv("IWPGPE_MEASURE_SEEDS");
  const std::uint32_t seeds = s != nullptr ? static_cast<std::uint32_t>(std::atoi(s)) : 20U;
  for (const bool canonical : {true, false}) {
    measure<ReachingEnv>(seeds, 40U, canonical);
    measure<CartPoleEnv>(seeds, 40U, canonical);
  }
}

// ---- one fault kind at a time ----------------------------------------------

TEST_CASE("sensor dropout: no sample, or the last sample again, faults on the very tick") {
  for (const std::uint64_t seed : {6U}) {
    Seen seen;
    auto reach = run_scenario<ReachingEnv>(seed, spec(FaultKind::kDropout, 40), 2, 300, seen);
    check_scenario(*reach, seen, Status::kNonFiniteInput, 0);
    auto cart = run_scenario<CartPoleEnv>(seed, spec(FaultKind::kDropout, 3), 2, 998, seen);
    check_scenario(*cart, seen, Status::kNonFiniteInput, 0);  // on the rollout's last tick: that rollout is dropped
    // On the tick after the last: the rollout's samples were all good, so it
    // waits through the fault and is recorded after the homing that follows
    // the re-arm.
    cart = run_scenario<CartPoleEnv>(seed, spec(FaultKind::kDropout, 3), 2, 999, seen);
    REQUIRE(seen.detected);
    CHECK(seen.delay == 0U);
    CHECK(cart->ctl.discarded_rollouts() == 0U);
    CHECK(cart->cut_rollouts() == 0U);
    CHECK(cart->ctl.updates() > seen.updates_at_end);
    CHECK(cart->corrupted_records() == 0U);
    reach = run_scenario<ReachingEnv>(seed, spec(FaultKind::kRepeatedSample, 40), 2, 300, seen);
    check_scenario(*reach, seen, Status::kStaleInput, 0);
    cart = run_scenario<CartPoleEnv>(seed, spec(FaultKind::kRepeatedSample, 40), 2, 600, seen);
    check_scenario(*cart, seen, Status::kStaleInput, 0);
  }
}

TEST_CASE("NaN bursts in a position, a velocity or the task measurement fault on the very tick") {
  const Channel channels[] = {Channel::kPosition, Channel::kVelocity, Channel::kMeasurement};
  int index = 0;
  for (const Channel ch : channels) {
    Seen seen;
    auto reach = run_scenario<ReachingEnv>(6U, spec(FaultKind::kNanBurst, 5, index, ch), 2, 200, seen);
    check_scenario(*reach, seen, Status::kNonFiniteInput, 0);
    auto cart = run_scenario<CartPoleEnv>(6U, spec(FaultKind::kNanBurst, 5, index + 1, ch), 2, 700, seen);
    check_scenario(*cart, seen, Status::kNonFiniteInput, 0);
    ++index;
  }
}

TEST_CASE("a stuck sensor (a reading that stops changing while the joint moves) faults with stale_input") {
  // Detected once the command has moved the joint by stuck_reading_motion_rad
  // (0.05 rad) with the reading standing still: ≤ 100 ticks at ≥ 0.5 rad/s.
  for (int joint = 0; joint < 5; ++joint) {
    Seen seen;
    auto reach = run_scenario<ReachingEnv>(
        6U, spec(FaultKind::kStuckSensor, 400, joint, Channel::kPositionAndVelocity), 2, 100, seen);
    check_scenario(*reach, seen, Status::kStaleInput, 100);
    if (joint == 4) { continue; }  // in these cart-pole rollouts the elbow rests on its limit: exempt (see the end)
    auto cart = run_scenario<CartPoleEnv>(6U, spec(FaultKind::kStuckSensor, 400, joint, Channel::kPosition), 2, 100,
                                          seen);
    check_scenario(*cart, seen, Status::kStaleInput, 100);
  }
}

TEST_CASE("a joint that stops responding, or a starved drive, faults with drive_mismatch within a few ticks") {
  // The drive's torque sensor reads what the plant applied: 0 for a locked
  // or limp joint, a fraction for a starved one, against a command the PD
  // raises as soon as the joint falls behind. Faults once the difference
  // exceeds 0.5 N·m + 10 % on 3 consecutive ticks.
  for (int joint = 0; joint < 5; ++joint) {
    CAPTURE(joint);
    Seen seen;
    // A braked joint's reading stands still at once too: whichever check
    // fills first (stale_input or drive_mismatch).
    auto cart = run_scenario<CartPoleEnv>(7U, spec(FaultKind::kJointLocked, 600, joint), 2, 100, seen);
    CHECK((seen.reason == Status::kDriveMismatch || seen.reason == Status::kStaleInput));
    check_scenario(*cart, seen, seen.reason, 20);
    for (const FaultKind kind : {FaultKind::kJointLimp, FaultKind::kJointLocked}) {
      auto reach = run_scenario<ReachingEnv>(7U, spec(kind, 800, joint), 10, 100, seen);
      check_scenario(*reach, seen, Status::kDriveMismatch, 20);
    }
    Spec starved = spec(FaultKind::kTorqueSaturation, 800, joint);
    starved.torque_gain = 0.02;
    auto reach = run_scenario<ReachingEnv>(7U, starved, 10, 100, seen);
    check_scenario(*reach, seen, Status::kDriveMismatch, 20);
  }
}

TEST_CASE("without torque sensors: locked faults with stale_input, limp with out_of_range") {
  // Locked (a brake, the reading exactly still): the stuck-reading check,
  // within 100 ticks as above.
  for (int joint = 0; joint < 5; ++joint) {
    Seen seen;
    auto cart = run_scenario<CartPoleEnv>(7U, spec(FaultKind::kJointLocked, 600, joint), 2, 100, seen, false);
    check_scenario(*cart, seen, Status::kStaleInput, 100);
  }
  Seen seen;
  auto reach = run_scenario<ReachingEnv>(7U, spec(FaultKind::kJointLocked, 600, 1), 10, 100, seen, false);
  check_scenario(*reach, seen, Status::kStaleInput, 100);
  // Limp (no torque; gravity and the other joints move it): the tracking
  // check, once the joint lags its command by more than 1 rad for 100 ticks —
  // here the shoulder (1) and the elbow (4) of a policy that swings them, in
  // 500-800 ticks. A limp joint the policy hardly moves is not detected
  // without a torque sensor.
  for (const int joint : {1, 4}) {
    reach = run_scenario<ReachingEnv>(7U, spec(FaultKind::kJointLimp, 800, joint), 10, 100, seen, false);
    check_scenario(*reach, seen, Status::kOutOfRange, 800);
  }
  auto cart = run_scenario<CartPoleEnv>(7U, spec(FaultKind::kJointLimp, 800, 1), 2, 100, seen, false);
  check_scenario(*cart, seen, Status::kOutOfRange, 800);
}

TEST_CASE("without torque sensors: a drive starved to 2 % faults with out_of_range") {
  // The command is clamped to ±torque_max on every tick of every scenario
  // (check_scenario: limit_violations); here the drive delivers far less.
  Seen seen;
  Spec starved = spec(FaultKind::kTorqueSaturation, 800, 4);
  starved.torque_gain = 0.02;
  auto reach = run_scenario<ReachingEnv>(7U, starved, 10, 100, seen, false);
  check_scenario(*reach, seen, Status::kOutOfRange, 800);
  Spec clip = spec(FaultKind::kTorqueSaturation, 800, 1);
  clip.torque_gain = 1;
  clip.torque_limit_Nm = 1;  // the shoulder cannot hold the arm up
  reach = run_scenario<ReachingEnv>(7U, clip, 10, 100, seen, false);
  check_scenario(*reach, seen, Status::kOutOfRange, 800);
}

// ---- a fault in a rollout's last ticks that lasts -----------------------------

TEST_CASE("a fault that begins in a rollout's last ticks and lasts is caught by the homing after it: discarded") {
  // The rollout ends before the monitor can see the fault; the record waits
  // for the homing after it (phase.hpp), which drives every joint back and
  // must settle: the fault shows there and the rollout is discarded instead
  // of being recorded with a return the healthy arm would not give. Before
  // the record moved behind the homing, each of these was recorded corrupted.
  for (int joint = 0; joint < 5; ++joint) {
    CAPTURE(joint);
    Seen seen;
    auto reach = run_scenario<ReachingEnv>(7U, spec(FaultKind::kJointLocked, 3000, joint), 10, 950, seen, false);
    REQUIRE(seen.detected);
    CHECK(seen.delay < 1000U);  // the rollout's last 49 ticks, then the homing: at most ~1000 ticks
    CHECK(reach->discarded_in_homing() == 1U);
    check_scenario(*reach, seen, seen.reason, 1000);
    // With torque sensors, inside the rollout's last 49 ticks: discarded all the same.
    reach = run_scenario<ReachingEnv>(7U, spec(FaultKind::kJointLocked, 3000, joint), 10, 950, seen);
    check_scenario(*reach, seen, Status::kDriveMismatch, 49);
    if (joint == 0) { continue; }  // the torso ends these rollouts near its start: its frozen reading passes (see below)
    // A frozen reading away from the start posture: its position and
    // velocity disagree once the homing moves the joint (stale_input), or
    // the homing cannot settle.
    auto cart = run_scenario<CartPoleEnv>(6U, spec(FaultKind::kStuckSensor, 8000, joint, Channel::kPositionAndVelocity),
                                          2, 994, seen);
    REQUIRE(seen.detected);
    check_scenario(*cart, seen, seen.reason, 8000);
  }
}

// ---- random mixes ------------------------------------------------------------

namespace {

bool sensing(FaultKind k) {
  return k == FaultKind::kDropout || k == FaultKind::kRepeatedSample || k == FaultKind::kNanBurst;
}

/// Runs 16 random faults of `kind_mask` over ~6 updates' worth of ticks,
/// then 2 more updates; checks what holds for every kind. Returns the loop.
template <class Env>
std::unique_ptr<FaultLoop<Env>> soak(std::uint64_t seed, std::uint32_t kind_mask, std::uint32_t& detected_sensing,
                                     std::uint32_t& sensing_faults, std::uint32_t min_duration_ticks = 1,
                                     std::uint32_t max_duration_ticks = 400) {
  auto loop = std::make_unique<FaultLoop<Env>>(seed);
  REQUIRE(loop->configure_status() == Status::kOk);
  const char* checks = std::getenv("IWPGPE_MEASURE_CHECKS");
  if (checks != nullptr && std::strcmp(checks, "before") == 0) {  // the monitor before the torque and velocity checks
    loop->measure_torque = false;
    auto c = loop->ctl.config();
    c.velocity_consistency_rad = 200;
    REQUIRE(loop->ctl.configure(c) == Status::kOk);
  }
  iwpgpe::sim::RandomFaults<double> rf;
  rf.count = 16;
  rf.kind_mask = kind_mask;
  rf.first_tick = 2000;
  rf.horizon_ticks = 40000;
  rf.min_duration_ticks = min_duration_ticks;
  rf.max_duration_ticks = max_duration_ticks;
  REQUIRE(loop->injector.randomize(seed, rf) == Status::kOk);
  const std::uint32_t end = rf.first_tick + rf.horizon_ticks + rf.max_duration_ticks;
  while (loop->ticks() < end) { loop->tick(); }
  // Learning resumes after the last fault: a rollout and an update.
  const std::uint32_t rollouts = loop->ctl.rollouts_completed();
  const std::uint32_t updates = loop->ctl.updates();
  for (std::uint32_t i = 0; i < 60000U && (loop->ctl.rollouts_completed() == rollouts || loop->ctl.updates() == updates);
       ++i) {
    loop->tick();
  }
  CHECK(loop->ctl.rollouts_completed() > rollouts);
  CHECK(loop->ctl.updates() > updates);
  CHECK(loop->limit_violations() == 0U);
  CHECK(loop->ctl.discarded_rollouts() == loop->cut_rollouts());
  CHECK(loop->kept_cut_rollouts() == 0U);
  // A sensing fault that starts on a tick outside kFault faults that tick.
  for (std::size_t i = 0; i < loop->injector.size(); ++i) {
    const auto& f = loop->injector.fault(i);
    if (!sensing(f.kind) || f.start_tick == 0U || loop->phases[f.start_tick - 1U] == Phase::kFault) { continue; }
    ++sensing_faults;
    const bool faulted = loop->phases[f.start_tick] == Phase::kFault;
    detected_sensing += faulted ? 1U : 0U;
    CHECK(faulted);
  }
  return loop;
}

}  // namespace

TEST_CASE("random mix of sensor faults (dropouts, repeated samples, NaN bursts): never a corrupted record") {
  const std::uint32_t mask = (1U << static_cast<int>(FaultKind::kDropout)) |
                             (1U << static_cast<int>(FaultKind::kRepeatedSample)) |
                             (1U << static_cast<int>(FaultKind::kNanBurst));
  std::uint32_t detected = 0;
  std::uint32_t faults = 0;
  for (const std::uint64_t seed : {21U}) {
    auto reach = soak<ReachingEnv>(seed, mask, detected, faults);
    CHECK(reach->corrupted_records() == 0U);
    auto cart = soak<CartPoleEnv>(seed, mask, detected, faults);
    CHECK(cart->corrupted_records() == 0U);
    CHECK(reach->cut_rollouts() >= 1U);  // the faults did cut rollouts short
    CHECK(cart->cut_rollouts() >= 1U);
  }
  CHECK(faults >= 20U);
  CHECK(detected == faults);
}

TEST_CASE("random mix of every fault kind: limits hold, learning resumes, corruption only from unseen plant faults") {
  std::uint32_t detected = 0;
  std::uint32_t faults = 0;
  std::uint32_t corrupted = 0;
  std::uint32_t records = 0;
  for (const std::uint64_t seed : {31U}) {
    auto reach = soak<ReachingEnv>(seed, (1U << iwpgpe::sim::kFaultKindCount) - 1U, detected, faults);
    auto cart = soak<CartPoleEnv>(seed, (1U << iwpgpe::sim::kFaultKindCount) - 1U, detected, faults);
    CHECK(reach->cut_rollouts() >= 1U);
    CHECK(cart->cut_rollouts() >= 1U);
    // A corrupted record's rollout overlapped a stuck-sensor or plant fault
    // (the kinds the monitor sees only once they show, or not at all).
    const auto check_corruption = [&](const auto& loop) {
      const std::uint32_t t_ticks = loop.ctl.config().rollout_ticks;
      for (const std::uint32_t first : loop.corrupted_rollout_ticks()) {
        bool explained = false;
        for (std::size_t i = 0; i < loop.injector.size(); ++i) {
          const auto& f = loop.injector.fault(i);
          const bool overlaps = f.start_tick <= first + t_ticks && first < f.start_tick + f.duration_ticks;
          explained = explained || (overlaps && !sensing(f.kind));
        }
        CHECK(explained);
        ++corrupted;
      }
      records += static_cast<std::uint32_t>(loop.ctl.learner().rollouts().size());
    };
    check_corruption(*reach);
    check_corruption(*cart);
  }
  WARN("every kind, 2 runs: " << corrupted << " of " << records << " records in the rings corrupted, each by a "
                              << "stuck-sensor or plant fault the monitor did not see in time");
  CHECK(detected == faults);
}

TEST_CASE("a reading frozen on a hard stop while the joint leaves it faults stale_input when it reads again, and the rollout is discarded") {
  // From the every-kind mix of seed 116 (cart-pole, the "[.corruption]"
  // measurement below): the elbow rests on its stop, 20 mrad beyond its
  // lower limit, when its position and velocity readings freeze for 52 ticks
  // (from rollout tick 88). The joint leaves the stop meanwhile; on and
  // beyond a limit the stuck check is exempt, and the frozen velocity reads
  // 0. Before the stop ticks were checked at all, the rollout was recorded
  // with a return of 16.86 instead of 26.25; now the sample that reads
  // again (0.150 rad from the stop at 6 rad/s: 12× the stop's allowance of
  // twice the period's motion) faults.
  std::uint32_t detected = 0;
  std::uint32_t faults = 0;
  auto cart = soak<CartPoleEnv>(116U, (1U << iwpgpe::sim::kFaultKindCount) - 1U, detected, faults);
  const iwpgpe::sim::FaultSpec<double>* frozen = nullptr;
  for (std::size_t i = 0; i < cart->injector.size(); ++i) {
    const auto& f = cart->injector.fault(i);
    if (f.kind == FaultKind::kStuckSensor && f.index == 4 && f.start_tick == 34419U) { frozen = &f; }
  }
  REQUIRE(frozen != nullptr);
  REQUIRE(frozen->duration_ticks == 52U);
  // The first entry into kFault from the fault's start on: the tick after
  // the first sample that reads again (the monitor's finding takes effect
  // on the next tick, tick_controller.hpp).
  const FaultEntry* entry = nullptr;
  for (const auto& e : cart->entries) {
    if (entry == nullptr && e.tick >= frozen->start_tick) { entry = &e; }
  }
  REQUIRE(entry != nullptr);
  CHECK(entry->tick == frozen->start_tick + frozen->duration_ticks + 1U);
  CHECK(entry->reason == Status::kStaleInput);
  CHECK(entry->cut == Phase::kRollout);
  CHECK(entry->discarded);
  CHECK(cart->corrupted_records(frozen->start_tick) == 0U);
}

// How many records the random mix of every kind corrupts, over many seeds
// (release build; the figure in tracking_monitor.hpp and the README):
//   IWPGPE_MEASURE_SEEDS=20 [IWPGPE_MEASURE_FIRST_SEED=101] ./build/release/tests/control/control_faults "[.corruption]"
// runs seeds FIRST .. FIRST+SEEDS-1 (default 101 .. 110), so the figure can be
// checked on seeds that were not used for tuning.
TEST_CASE("measure: corrupted records in random mixes of every fault kind", "[.corruption]") {
  const char* s = std::getenv("IWPGPE_MEASURE_SEEDS");
  const std::uint32_t seeds = s != nullptr ? static_cast<std::uint32_t>(std::atoi(s)) : 10U;
  const char* first_env = std::getenv("IWPGPE_MEASURE_FIRST_SEED");
  const std::uint64_t first_seed = first_env != nullptr ? std::strtoull(first_env, nullptr, 10) : 101U;
  const char* d = std::getenv("IWPGPE_MEASURE_DURATIONS");  // "min,max" ticks; default 1,400 (transients)
  std::uint32_t min_ticks = 1;
  std::uint32_t max_ticks = 400;
  if (d != nullptr) {
    min_ticks = static_cast<std::uint32_t>(std::strtoul(d, nullptr, 10));
    const char* comma = std::strchr(d, ',');
    max_ticks = comma != nullptr ? static_cast<std::uint32_t>(std::strtoul(comma + 1, nullptr, 10)) : min_ticks;
  }
  std::uint32_t detected = 0;
  std::uint32_t faults = 0;
  std::uint32_t corrupted[2] = {};
  std::uint32_t records[2] = {};
  std::uint32_t runs_with_corruption[2] = {};
  std::uint32_t by_kind[iwpgpe::sim::kFaultKindCount][2] = {};  // [kind][fault outlasts the rollout]
  std::uint32_t by_error[3] = {};  // relative return error ≤ 1e-6, ≤ 1e-3, above
  double worst_by_kind[iwpgpe::sim::kFaultKindCount] = {};  // the largest relative return error of a record it overlapped
  double worst = 0;
  for (std::uint64_t seed = first_seed; seed < first_seed + seeds; ++seed) {
    auto reach = soak<ReachingEnv>(seed, (1U << iwpgpe::sim::kFaultKindCount) - 1U, detected, faults, min_ticks,
                                   max_ticks);
    auto cart = soak<CartPoleEnv>(seed, (1U << iwpgpe::sim::kFaultKindCount) - 1U, detected, faults, min_ticks,
                                  max_ticks);
    const auto classify = [&](const auto& loop) {
      const std::uint32_t t_ticks = loop.ctl.config().rollout_ticks;
      for (const auto& bad : loop.corrupted()) {
        const std::uint32_t first = bad.first_tick;
        const double error = std::abs(bad.recorded - bad.clean) / std::max(1e-12, std::abs(bad.clean));
        ++by_error[error > 1e-3 ? 2 : (error > 1e-6 ? 1 : 0)];
        worst = std::isnan(error) ? HUGE_VAL : std::max(worst, error);
        for (std::size_t i = 0; i < loop.injector.size(); ++i) {
          const auto& f = loop.injector.fault(i);
          if (f.start_tick <= first + t_ticks && first < f.start_tick + f.duration_ticks) {
            const bool outlasts = f.start_tick + f.duration_ticks > first + t_ticks;
            ++by_kind[static_cast<int>(f.kind)][outlasts ? 1 : 0];
            double& w = worst_by_kind[static_cast<int>(f.kind)];
            w = std::isnan(error) ? HUGE_VAL : std::max(w, error);
            if (std::getenv("IWPGPE_MEASURE_VERBOSE") != nullptr) {
              WARN(loop.env.kName << " seed " << seed << ": kind " << static_cast<int>(f.kind) << " channel "
                           << static_cast<int>(f.channel) << " joint " << f.index << " from rollout tick "
                           << static_cast<std::int64_t>(f.start_tick) - static_cast<std::int64_t>(first)
                           << " (tick " << f.start_tick << ") for " << f.duration_ticks << " ticks; return " << bad.recorded << " vs "
                           << bad.clean << " clean");
            }
          }
        }
      }
    };
    classify(*reach);
    classify(*cart);
    const std::uint32_t bad[2] = {reach->corrupted_records(), cart->corrupted_records()};
    for (int k = 0; k < 2; ++k) {
      corrupted[k] += bad[k];
      runs_with_corruption[k] += bad[k] > 0U ? 1U : 0U;
    }
    records[0] += static_cast<std::uint32_t>(reach->ctl.learner().rollouts().size());
    records[1] += static_cast<std::uint32_t>(cart->ctl.learner().rollouts().size());
  }
  WARN("every kind, durations " << min_ticks << "-" << max_ticks << " ticks, seeds " << first_seed << "-"
                                 << first_seed + seeds - 1U << ": reaching " << corrupted[0] << " of " << records[0]
                                << " records corrupted (" << runs_with_corruption[0] << " runs), cart-pole "
                                << corrupted[1] << " of " << records[1] << " (" << runs_with_corruption[1]
                                << " runs)");
  WARN("  relative return error of the corrupted records: <= 1e-6 " << by_error[0] << ", <= 1e-3 " << by_error[1]
                                                                       << ", above " << by_error[2]
                                                                       << "; the largest " << worst);
  for (int k = 0; k < iwpgpe::sim::kFaultKindCount; ++k) {
    WARN("  overlapping fault kind " << k << ": ended within the rollout " << by_kind[k][0]
                                     << ", outlasted it " << by_kind[k][1] << "; largest relative return error "
                                     << worst_by_kind[k]);
  }
  CHECK(detected == faults);
}

// ---- what the controller cannot see ------------------------------------------


namespace {

/// The largest relative return error, |R − R_clean| / |R_clean|, of the
/// records `loop` corrupted on or after `since_tick` (0 if none; +∞ for a
/// record whose clean re-run failed), and their count added to `corrupted`.
template <class Env>
double worst_relative_error(const FaultLoop<Env>& loop, std::uint32_t since_tick, std::uint32_t& corrupted,
                            double* worst_absolute = nullptr) {
  double worst = 0;
  for (const auto& bad : loop.corrupted(since_tick)) {
    ++corrupted;
    const double e = std::abs(bad.recorded - bad.clean) / std::abs(bad.clean);
    worst = std::isnan(e) ? HUGE_VAL : std::max(worst, e);
    if (worst_absolute != nullptr) { *worst_absolute = std::max(*worst_absolute, std::abs(bad.recorded - bad.clean)); }
  }
  return worst;
}

/// What a fault kind did over a set of scenarios: how many faulted (the
/// first entry into kFault at or after the fault's start), and the records
/// corrupted all the same (the fault was seen late, or not at all).
struct Undetected {
  std::uint32_t scenarios = 0;
  std::uint32_t detected = 0;
  std::uint32_t corrupting = 0;  ///< scenarios with a corrupted record
  std::uint32_t corrupted = 0;   ///< records
  double worst = 0;              ///< the largest relative return error of those records
  double worst_absolute = 0;     ///< their largest |R − R_clean|
  std::string worst_scenario;
};

/// A drive delivering half its torque on `joint` for 600 ticks from rollout
/// tick `at_tick`, after warmed(seed, 2). Returns the scenario's worst
/// relative return error (0: no corrupted record); `largest_Nm`: the
/// largest |τ| commanded on the joint outside kFault while it lasted.
template <class Env>
double half_torque(std::uint64_t seed, int joint, std::uint32_t at_tick, bool& detected, double& largest_Nm,
                   std::uint32_t& corrupted, double* worst_absolute = nullptr) {
  Seen seen;
  Spec half = spec(FaultKind::kTorqueSaturation, 600, joint);
  half.torque_gain = 0.5;
  auto run = run_scenario<Env>(seed, half, 2, at_tick, seen);
  CHECK(run->limit_violations() == 0U);
  CHECK(run->kept_cut_rollouts() == 0U);
  detected = seen.detected;
  largest_Nm = run->largest_command_in_fault_Nm[joint];
  return worst_relative_error(*run, seen.start, corrupted, worst_absolute);
}

/// `joint`'s reading `ch` frozen on a rollout's last 5 ticks (995-999),
/// after warmed(seed, 2). Returns as half_torque().
template <class Env>
double frozen_tail(std::uint64_t seed, int joint, Channel ch, bool& detected, std::uint32_t& corrupted,
                   double* worst_absolute = nullptr) {
  Seen seen;
  auto run = run_scenario<Env>(seed, spec(FaultKind::kStuckSensor, 5, joint, ch), 2, 994, seen);
  CHECK(run->limit_violations() == 0U);
  CHECK(run->kept_cut_rollouts() == 0U);
  detected = seen.detected;
  return worst_relative_error(*run, seen.start, corrupted, worst_absolute);
}

void add_scenario(Undetected& u, bool detected, std::uint32_t corrupted_before, double error, const std::string& name) {
  ++u.scenarios;
  u.detected += detected ? 1U : 0U;
  u.corrupting += u.corrupted > corrupted_before ? 1U : 0U;
  if (error > u.worst) {
    u.worst = error;
    u.worst_scenario = name;
  }
}

}  // namespace

// Two faults the checks cannot tell from a healthy robot (tracking_monitor.hpp,
// "Not detected"), bounded instead: what they can do to a recorded return,
// measured with the "[.undetected]" case below on 40 seeds (1–40; 1,200
// scenarios of each), pinned here on the worst scenarios it found and on the
// two this file pinned as "not detected" before.
//  * A drive that delivers half its torque on a joint whose commands stay
//    under 1.25 N·m: the missing torque (≤ 0.63 N·m) is within the drive
//    check's tolerance (0.5 N·m + 10 %), and on the joints these policies
//    hardly load it is below the sensors' calibration offsets (up to 0.1
//    N·m, unknown to the controller): no check can see it without faulting
//    healthy drives. Measured: ≤ 7.4e-4 relative (0.0051 absolute).
//  * A reading frozen on a rollout's last 5 ticks: the motion it misses
//    (6e-5 rad in cart-pole seed 6's, a joint at 0.013 rad/s) is below the
//    CB-i bus's position step (1e-4 rad), where a healthy joint's reading
//    stands still as long. Measured: ≤ 1.5e-6 relative.
// A detection that catches either one day passes (its record is discarded).
TEST_CASE("bounded, not detected: a half-torque drive under 1.25 N m changes a recorded return by at most 1e-3, a 5-tick frozen tail by at most 1e-5 (relative)") {
  constexpr double kHalfTorqueBound = 1e-3;
  constexpr double kFrozenTailBound = 1e-5;
  struct Half {
    bool cart;
    std::uint64_t seed;
    int joint;
    std::uint32_t at_tick;
  };
  // Reaching seed 7 joint 3: the scenario pinned as "not detected" before;
  // reaching seed 12 joint 3 and cart-pole seed 18 joint 2: the largest errors.
  for (const Half h : {Half{false, 7U, 3, 100U}, Half{false, 12U, 3, 500U}, Half{true, 18U, 2, 500U}}) {
    CAPTURE(h.cart, h.seed, h.joint, h.at_tick);
    bool detected = false;
    double largest_Nm = 0;
    std::uint32_t corrupted = 0;
    const double error = h.cart ? half_torque<CartPoleEnv>(h.seed, h.joint, h.at_tick, detected, largest_Nm, corrupted)
                                : half_torque<ReachingEnv>(h.seed, h.joint, h.at_tick, detected, largest_Nm, corrupted);
    CHECK(largest_Nm < 1.25);  // the class: half of every command within the tolerance
    CHECK(error <= kHalfTorqueBound);
  }
  struct Tail {
    bool cart;
    std::uint64_t seed;
    int joint;
    Channel channel;
  };
  // Cart-pole seed 6 joint 0: pinned as "not detected" before; the others:
  // the largest errors (a frozen velocity misses least and is seen least).
  for (const Tail t : {Tail{true, 6U, 0, Channel::kPositionAndVelocity}, Tail{false, 24U, 2, Channel::kVelocity},
                       Tail{false, 17U, 4, Channel::kVelocity}, Tail{true, 27U, 4, Channel::kVelocity}}) {
    CAPTURE(t.cart, t.seed, t.joint, static_cast<int>(t.channel));
    bool detected = false;
    std::uint32_t corrupted = 0;
    const double error = t.cart ? frozen_tail<CartPoleEnv>(t.seed, t.joint, t.channel, detected, corrupted)
                                : frozen_tail<ReachingEnv>(t.seed, t.joint, t.channel, detected, corrupted);
    CHECK(error <= kFrozenTailBound);
  }
}

TEST_CASE("not detected without torque sensors: a limp joint that gravity brings home") {
  // A joint gone limp in a rollout's last ticks that gravity alone brings
  // back to the start posture (the arm hangs there): the homing after the
  // rollout settles, and the rollout is recorded.
  Seen seen;
  auto limp = run_scenario<ReachingEnv>(7U, spec(FaultKind::kJointLimp, 3000, 1), 10, 950, seen, false);
  CHECK_FALSE(seen.detected);
  CHECK(limp->corrupted_records() == 1U);
}

TEST_CASE("with torque sensors a limp joint that gravity brings home is caught in the rollout: drive_mismatch") {
  Seen seen;
  auto limp = run_scenario<ReachingEnv>(7U, spec(FaultKind::kJointLimp, 3000, 1), 10, 950, seen);
  check_scenario(*limp, seen, Status::kDriveMismatch, 49);
}

// The measurement behind the bounds pinned below (release build, ~2 min):
//   IWPGPE_MEASURE_SEEDS=20 [IWPGPE_MEASURE_FIRST_SEED=1] ./build/release/tests/control/control_faults "[.undetected]"
TEST_CASE("measure: what a half-torque drive or a frozen tail does to a recorded return", "[.undetected]") {
  const char* s = std::getenv("IWPGPE_MEASURE_SEEDS");
  const std::uint32_t seeds = s != nullptr ? static_cast<std::uint32_t>(std::atoi(s)) : 4U;
  const char* first_env = std::getenv("IWPGPE_MEASURE_FIRST_SEED");
  const std::uint64_t first = first_env != nullptr ? std::strtoull(first_env, nullptr, 10) : 1U;
  Undetected half[2][2];  // [task][the commands stayed under 1.25 N·m outside kFault]
  Undetected tail[2][3];
  const Channel channels[3] = {Channel::kPosition, Channel::kVelocity, Channel::kPositionAndVelocity};
  const char* task[2] = {"reaching", "cart-pole"};
  const char* channel[3] = {"position", "velocity", "position and velocity"};
  for (std::uint64_t seed = first; seed < first + seeds; ++seed) {
    for (int joint = 0; joint < 5; ++joint) {
      for (const std::uint32_t at : {100U, 500U, 900U}) {
        for (int k = 0; k < 2; ++k) {
          bool detected = false;
          double largest = 0;
          std::uint32_t n = 0;
          double abs_error = 0;
          const double e = k == 0 ? half_torque<ReachingEnv>(seed, joint, at, detected, largest, n, &abs_error)
                                  : half_torque<CartPoleEnv>(seed, joint, at, detected, largest, n, &abs_error);
          Undetected& u = half[k][largest < 1.25 ? 1 : 0];
          const std::uint32_t before = u.corrupted;
          u.corrupted += n;
          u.worst_absolute = std::max(u.worst_absolute, abs_error);
          std::ostringstream name;
          name << "seed " << seed << " joint " << joint << " from rollout tick " << at << ", largest command " << largest
               << " N m";
          add_scenario(u, detected, before, e, name.str());
        }
      }
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < 2; ++k) {
          bool detected = false;
          std::uint32_t n = 0;
          double abs_error = 0;
          const double e = k == 0 ? frozen_tail<ReachingEnv>(seed, joint, channels[c], detected, n, &abs_error)
                                  : frozen_tail<CartPoleEnv>(seed, joint, channels[c], detected, n, &abs_error);
          Undetected& u = tail[k][c];
          const std::uint32_t before = u.corrupted;
          u.corrupted += n;
          u.worst_absolute = std::max(u.worst_absolute, abs_error);
          std::ostringstream name;
          name << "seed " << seed << " joint " << joint;
          add_scenario(u, detected, before, e, name.str());
        }
      }
    }
  }
  const auto line = [](const Undetected& u) {
    std::ostringstream o;
    o << u.detected << " of " << u.scenarios << " faulted; " << u.corrupting << " corrupted " << u.corrupted
      << " records, worst relative return error " << u.worst << " (" << u.worst_scenario << "), largest absolute "
      << u.worst_absolute;
    return o.str();
  };
  for (int k = 0; k < 2; ++k) {
    for (int small = 1; small >= 0; --small) {
      WARN(task[k] << ", seeds " << first << "-" << first + seeds - 1U
                   << ", half torque for 600 ticks from rollout tick 100, 500 or 900, commands "
                   << (small != 0 ? "under" : "reaching") << " 1.25 N m: " << line(half[k][small]));
    }
    for (int c = 0; c < 3; ++c) {
      WARN(task[k] << ", frozen " << channel[c] << " on rollout ticks 995-999: " << line(tail[k][c]));
    }
  }
}
