// TickController and TrackingMonitor on the paths the other tests leave: a
// binding whose features fail mid-rollout, a policy output or a return that
// overflows, a rollout whose entry the learner refuses (a θ the caller drew
// in kFault), a pending record whose learner was reconfigured, a homing
// joint at the start posture that still moves (the settle check, with and
// without a timeout), the last update's report, and the consistency
// allowance of a reading that reaches a hard stop faster than the speed
// limit (issue 32, deliverable 1: every branch of
// lib/include/iwpgpe/control/ taken; ctest control:branches:*).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/control/tracking_monitor.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "toy_plant.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

// What the scripted binding returns; each test sets what it needs
// (Script::reset() first).
struct Script {
  static inline Status features_status = Status::kOk;
  static inline double feature_value = 0.1;
  static inline double reward_value = -1.0;
  static void reset() {
    features_status = Status::kOk;
    feature_value = 0.1;
    reward_value = -1.0;
  }
};

// Two joints, two features (both Script::feature_value), one measurement,
// reward Script::reward_value − |ψ|² per tick, γ = 1, start posture 0.
struct ScriptedBinding {
  using Scalar = double;
  static constexpr int kJoints = 2;
  static constexpr int kFeatures = 2;
  static constexpr int kMeasurements = 1;
  static constexpr int kTicks = 10;
  static constexpr double kGamma = 1.0;
  using JointVector = Eigen::Matrix<double, kJoints, 1>;
  using MeasurementVector = Eigen::Matrix<double, kMeasurements, 1>;
  using FeatureVector = Eigen::Matrix<double, kFeatures, 1>;
  static Status features(const JointVector&, const JointVector&, const MeasurementVector&,
                         FeatureVector& phi) noexcept {
    phi.setConstant(Script::feature_value);
    return Script::features_status;
  }
  static Status reward(const JointVector& q, const JointVector&, const MeasurementVector&, double& r) noexcept {
    r = Script::reward_value - q.squaredNorm();  // the trajectory shows in the return
    return Status::kOk;
  }
  static JointVector start_posture_rad() noexcept { return JointVector::Zero(); }
};

using Learner = iwpgpe::PgpeLearner<double, 4, 16>;
using Ctl = TickController<ScriptedBinding, Learner>;

iwpgpe::PgpeConfig<double> learner_config() {
  iwpgpe::PgpeConfig<double> c;
  c.samples_per_update = 2;
  c.reuse_window = 4;
  return c;
}

// The controller on a toy plant, 10-tick trials, a short lenient homing.
struct Harness {
  Ctl ctl;
  iwpgpe_test::ToyPlant<2, 1> plant;
  Ctl::Output out;
  Ctl::Config config = Ctl::default_config();
  bool enable = true;

  Harness() {
    Script::reset();
    config.homing_min_duration_s = 0.02;
    config.settle_ticks = 2;
    config.settle_position_rad = 0.5;
    config.settle_velocity_rad_s = 5.0;
    config.position_min_rad.setConstant(-2.0);
    config.position_max_rad.setConstant(2.0);
    REQUIRE(ctl.configure(config) == Status::kOk);
    REQUIRE(ctl.learner().configure(learner_config(), Learner::Vector::Zero(), 11U) == Status::kOk);
  }
  void step() {
    const auto in = plant.input<Ctl::Input>(enable);
    ctl.tick(in, out);
    plant.step(out.torque_Nm);
    within_limits();
  }
  /// Steps until `done()` holds after a tick (at most `limit` ticks).
  template <class Done>
  void step_until(Done done, int limit = 5000) {
    for (int i = 0; i < limit; ++i) {
      step();
      if (done()) { return; }
    }
    FAIL("the awaited tick did not come within " << limit << " ticks");
  }
  void within_limits() const {
    const auto& c = ctl.config();
    REQUIRE(out.torque_Nm.allFinite());
    REQUIRE(out.desired_velocity_rad_s.allFinite());
    REQUIRE(out.desired_position_rad.allFinite());
    REQUIRE((out.torque_Nm.cwiseAbs().array() <= c.torque_max_Nm.array()).all());
    REQUIRE((out.desired_velocity_rad_s.cwiseAbs().array() <= c.velocity_max_rad_s.array()).all());
    REQUIRE((out.desired_position_rad.array() >= c.position_min_rad.array()).all());
    REQUIRE((out.desired_position_rad.array() <= c.position_max_rad.array()).all());
  }
};

}  // namespace

TEST_CASE("features that fail mid-rollout: zero commanded velocity on that tick, then a fault with their status") {
  auto h = std::make_unique<Harness>();
  Script::feature_value = 2.0;  // a policy that moves (θ drawn around 0: small, nonzero)
  h->step_until([&] { return h->out.phase == Phase::kRollout && h->out.rollout_tick == 3U; });
  Script::features_status = Status::kNonFiniteInput;
  h->step();
  CHECK(h->out.phase == Phase::kRollout);
  CHECK(h->out.rollout_tick == 4U);
  CHECK(h->out.desired_velocity_rad_s.isZero());
  h->step();
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.status == Status::kNonFiniteInput);
  CHECK(h->ctl.fault_reason() == Status::kNonFiniteInput);
  CHECK(h->ctl.discarded_rollouts() == 1U);
  CHECK_FALSE(h->ctl.learner().has_pending());
}

TEST_CASE("a policy output that overflows (theta phi = inf): zero velocity, then an out_of_range fault") {
  auto h = std::make_unique<Harness>();
  Script::feature_value = 1e308;
  REQUIRE(h->ctl.request_evaluation(Ctl::Parameters::Constant(1e308)) == Status::kOk);
  h->step_until([&] { return h->out.phase == Phase::kRollout; });
  CHECK(h->out.desired_velocity_rad_s.isZero());  // u = ±inf zeroed, not clamped to ±velocity_max
  CHECK(h->out.status == Status::kOk);
  h->step();
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.fault_reason == Status::kOutOfRange);
  CHECK(h->ctl.discarded_rollouts() == 0U);  // an evaluation: nothing of the learner's to discard
  CHECK_FALSE(h->ctl.record_pending());
  CHECK(h->ctl.rollouts_completed() == 0U);
}

TEST_CASE("a return that overflows is not recorded: discarded, the record tick reports non_finite_input") {
  auto h = std::make_unique<Harness>();
  Script::reward_value = 1e308;  // γ = 1: the second tick's sum is +inf
  h->step_until([&] { return h->out.phase == Phase::kRecord; });
  CHECK(h->out.status == Status::kNonFiniteInput);
  CHECK(h->ctl.last_rollout().record_status == Status::kNonFiniteInput);
  CHECK(std::isinf(h->ctl.last_rollout().return_value));
  CHECK(h->ctl.discarded_rollouts() == 1U);
  CHECK(h->ctl.learner().rollouts().size() == 0U);
  CHECK_FALSE(h->ctl.learner().has_pending());
  h->step();
  CHECK(h->out.phase == Phase::kHoming);  // no fault: the next trial follows
}

TEST_CASE("entering a rollout with a stray pending theta: refused into kFault, the stray draw dropped, learning resumes") {
  auto h = std::make_unique<Harness>();
  Learner::Vector stray;
  REQUIRE(h->ctl.learner().draw(stray) == Status::kOk);
  int homing = 0;
  for (int i = 0; i < 2000; ++i) {
    h->step();
    if (h->out.phase == Phase::kHoming) {
      ++homing;
      continue;
    }
    if (homing > 0) { break; }
  }
  REQUIRE(homing > 0);
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.status == Status::kRolloutInProgress);
  CHECK(h->out.fault_reason == Status::kRolloutInProgress);
  CHECK(h->out.rollout_tick == 0U);
  CHECK_FALSE(h->ctl.learner().has_pending());  // the stray θ is discarded, not run
  CHECK(h->ctl.discarded_rollouts() == 0U);     // no rollout of the controller's was lost
  // Re-armed (enable off, then on), the next entry draws afresh and runs.
  h->enable = false;
  h->step();
  h->enable = true;
  h->step_until([&] { return h->out.phase == Phase::kRollout; });
  CHECK(h->ctl.learner().has_pending());
}

TEST_CASE("a pending record whose learner was reconfigured in kFault is dropped without counting a discard") {
  auto h = std::make_unique<Harness>();
  // A trial runs its T ticks; the homing after it is cut by enable off (an
  // input fault: the record stays pending through kFault).
  h->step_until([&] { return h->ctl.record_pending() && h->out.phase == Phase::kHoming; });
  h->enable = false;
  h->step();
  REQUIRE(h->out.phase == Phase::kFault);
  REQUIRE(h->ctl.record_pending());
  REQUIRE(h->ctl.learner().configure(learner_config(), Learner::Vector::Zero(), 12U) == Status::kOk);
  REQUIRE_FALSE(h->ctl.learner().has_pending());  // the learner forgot the drawn θ
  REQUIRE(h->ctl.configure(h->config) == Status::kOk);
  CHECK_FALSE(h->ctl.record_pending());
  CHECK(h->ctl.discarded_rollouts() == 0U);  // nothing was left in the learner to discard
  // Re-armed: the next trial is the first the new learner records.
  h->enable = true;
  h->step_until([&] { return h->out.phase == Phase::kRecord; });
  CHECK(h->ctl.last_rollout().record_status == Status::kOk);
  CHECK(h->ctl.learner().rollouts().size() == 1U);
}

TEST_CASE("last_update() is the report of the update the controller ran") {
  auto h = std::make_unique<Harness>();
  h->step_until([&] { return h->ctl.updates() == 1U; }, 20000);
  CHECK(h->ctl.last_update().generation == h->ctl.learner().generation());
  CHECK(h->ctl.last_update().generation == 1U);
  CHECK(h->ctl.last_update().window == 2U);
  CHECK(h->ctl.last_update().status == Status::kOk);
}

namespace {

// Samples held at (offset, 0) — the start posture is (0, 0) — with joint
// 1's velocity reading `speed`, a fresh sequence and timestamp each tick: a
// homing of its shortest duration, then the settle check on that reading.
struct HeldAtStart {
  Ctl ctl;
  Ctl::Output out;
  std::uint32_t sequence = 0;
  explicit HeldAtStart(std::uint32_t settle_timeout_ticks) {
    Script::reset();
    auto c = Ctl::default_config();
    c.homing_min_duration_s = 0.02;  // 20 ticks of path (no distance to cover)
    c.settle_ticks = 5;
    c.settle_position_rad = 0.1;
    c.settle_velocity_rad_s = 0.05;
    c.settle_timeout_ticks = settle_timeout_ticks;
    c.check_stuck_reading = false;  // the position stands still beside a live velocity reading on purpose
    REQUIRE(ctl.configure(c) == Status::kOk);
    REQUIRE(ctl.learner().configure(learner_config(), Learner::Vector::Zero(), 3U) == Status::kOk);
  }
  Phase tick(double speed, double offset_rad = 0.0) {
    Ctl::Input in;
    in.sequence = sequence;
    in.timestamp_s = 0.001 * sequence;
    ++sequence;
    in.position_rad[0] = offset_rad;
    in.velocity_rad_s[1] = speed;
    in.enable = true;
    ctl.tick(in, out);
    return out.phase;
  }
};

}  // namespace

TEST_CASE("homing: a joint at the start posture that still moves is not settled, and times out with out_of_range") {
  auto h = std::make_unique<HeldAtStart>(50U);
  REQUIRE(h->tick(0.2) == Phase::kHoming);  // armed: the homing's first tick
  int homing = 1;
  while (h->tick(0.2) == Phase::kHoming && homing < 1000) { ++homing; }
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.fault_reason == Status::kOutOfRange);
  CHECK(homing >= 20 + 50);  // the path, then more than settle_timeout_ticks unsettled ticks
  CHECK(homing <= 20 + 50 + 3);
  CHECK(h->ctl.rollouts_completed() == 0U);

  // At rest, but a joint held off the start posture by more than
  // settle_position_rad (the path to the start is commanded, the joint does
  // not follow): not settled either.
  auto away = std::make_unique<HeldAtStart>(50U);
  REQUIRE(away->tick(0.0, 0.3) == Phase::kHoming);
  int away_ticks = 1;
  while (away->tick(0.0, 0.3) == Phase::kHoming && away_ticks < 1000) { ++away_ticks; }
  CHECK(away->out.phase == Phase::kFault);
  CHECK(away->out.fault_reason == Status::kOutOfRange);
  CHECK(away_ticks > 50);

  // The same posture at rest: settled after settle_ticks, the trial starts.
  auto rest = std::make_unique<HeldAtStart>(50U);
  int ticks = 0;
  while (rest->tick(0.0) != Phase::kRollout && ticks < 200) { ++ticks; }
  CHECK(rest->out.phase == Phase::kRollout);
  CHECK(ticks < 20 + 50);
}

TEST_CASE("homing with settle_timeout_ticks 0 waits for the settle check forever, without a fault") {
  auto h = std::make_unique<HeldAtStart>(0U);
  for (int i = 0; i < 3000; ++i) {
    const Phase p = h->tick(0.2);
    if (i > 0) { REQUIRE(p == Phase::kHoming); }
  }
  CHECK(h->out.status == Status::kOk);
  CHECK(h->tick(0.0) == Phase::kHoming);  // settling starts: settle_ticks of rest to go
  int ticks = 1;
  while (h->tick(0.0) == Phase::kHoming && ticks < 100) { ++ticks; }
  CHECK(h->out.phase == Phase::kRollout);
  CHECK(ticks == 5);
}

TEST_CASE("consistency on a hard stop: a reading that reaches the stop at its previous speed reading is not stuck") {
  using Monitor = TrackingMonitor<double, 1>;
  using V = Monitor::JointVector;
  ControllerConfig<double, 1> c;
  c.position_min_rad = V::Constant(-1.0);
  c.position_max_rad = V::Constant(1.0);
  c.velocity_max_rad_s = V::Constant(1.0);
  c.period_s = 0.001;
  c.check_tracking = false;
  ControlOutput<double, 1> command;  // no command: only the consistency check can find anything
  // Tick 0 inside the limits, read at speed v; tick 1 on the upper stop,
  // 15 mrad further, its velocity reading 0 (the stop took it). On a stop
  // the motion is allowed up to 2 · max(faster reading, speed limit) · Δt:
  // at v = 5 rad/s (above the 1 rad/s limit) 10 mrad, and what is left
  // (5 mrad by the backward rule, none by the forward one, which expects
  // v · Δt = 5 mrad) is not a disagreement of both.
  const auto stop_after = [&](double previous_speed) {
    Monitor m;
    ControlInput<double, 1, 1> in;
    in.position_rad[0] = 0.985;
    in.velocity_rad_s[0] = previous_speed;
    REQUIRE(m.check(in, command, c, true) == Status::kOk);
    in.position_rad[0] = 1.0;
    in.velocity_rad_s[0] = 0.0;
    return m.check(in, command, c, true);
  };
  CHECK(stop_after(5.0) == Status::kOk);
  // Read at 0.5 rad/s before the stop, the allowance is 2 · 1 rad/s (the
  // speed limit) · Δt = 2 mm: 15 mm is a reading that missed the motion.
  CHECK(stop_after(0.5) == Status::kStaleInput);
}
