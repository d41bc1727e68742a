// TickController::restore_learner() disarms as configure() does (one
// private disarm()): a restore in the middle of a rollout leaves no state of
// the replaced run behind — not the input guard's previous sample, not the
// tracking monitor's previous reading and sums, not a fault the monitor
// found on the last tick before the restore — under both fault-response
// modes. Each section below failed before the fix (the restore skipped the
// guard, monitor and pending-fault resets).
#include <catch2/catch.hpp>

#include <cstdint>
#include <memory>
#include <vector>

#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "toy_plant.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

using Pgpe = iwpgpe::PgpeLearner<double, 55, 16>;
using Ctl = TickController<ReachingBinding<double>, Pgpe>;

struct RestoreHarness {
  Ctl ctl;
  iwpgpe_test::ToyPlant<5, 3> plant;
  Ctl::Output out;

  explicit RestoreHarness(FaultMode mode) {
    auto c = Ctl::default_config();
    c.rollout_ticks = 100;
    c.homing_min_duration_s = 0.05;
    c.settle_ticks = 5;
    c.position_min_rad.setConstant(-2.0);
    c.position_max_rad.setConstant(2.0);
    c.fault_mode = mode;
    c.drive_mismatch_ticks = 1;  // one disagreeing torque reading is a finding
    REQUIRE(ctl.configure(c) == Status::kOk);
    iwpgpe::PgpeConfig<double> lc;
    lc.samples_per_update = 2;
    lc.reuse_window = 4;
    REQUIRE(ctl.learner().configure(lc, Pgpe::Vector::Zero(), 5U) == Status::kOk);
    plant.q = c.start_posture_rad;
  }
  Ctl::Input input(bool enable = true) const { return plant.input<Ctl::Input>(enable); }
  void step(bool enable = true) { apply(input(enable)); }
  void apply(const Ctl::Input& in) {
    ctl.tick(in, out);
    plant.step(out.torque_Nm);
  }
  /// Runs until the controller is `ticks` ticks into a learning rollout.
  void run_into_rollout(std::uint32_t ticks) {
    for (int i = 0; i < 20000 && !(out.phase == Phase::kRollout && out.rollout_tick == ticks); ++i) {
      step();
      REQUIRE(out.phase != Phase::kFault);  // but the start-up tick
    }
    REQUIRE(out.phase == Phase::kRollout);
    REQUIRE(ctl.record_pending() == false);
  }
  /// A checkpoint of the learner as it is now, and its restore.
  void restore() {
    std::vector<std::uint8_t> blob(Pgpe::kCheckpointBytes);
    REQUIRE(ctl.learner().save(blob.data(), blob.size()) == Status::kOk);
    const std::uint32_t discarded = ctl.discarded_rollouts();
    REQUIRE(ctl.restore_learner(blob.data(), blob.size()) == Status::kOk);
    CHECK(ctl.phase() == Phase::kFault);
    CHECK(ctl.fault_reason() == Status::kDisabled);
    CHECK(ctl.discarded_rollouts() == discarded + 1U);  // the running rollout's θ belonged to the replaced state
  }
  /// From kFault: enable off for a tick, then on: homing, and on to the
  /// next rollout without any fault.
  void rearm_and_reach_rollout() {
    step(false);
    REQUIRE(out.phase == Phase::kFault);
    step(true);
    REQUIRE(out.phase == Phase::kHoming);
    reach_rollout();
  }
  /// From kHoming: on to the next rollout without any fault.
  void reach_rollout() {
    for (int i = 0; i < 20000 && out.phase != Phase::kRollout; ++i) {
      step();
      INFO("tick " << i << " of the homing, status " << iwpgpe::status_name(out.status));
      REQUIRE(out.phase != Phase::kFault);
    }
    CHECK(out.phase == Phase::kRollout);
  }
};

}  // namespace

TEST_CASE("restore_learner mid-rollout carries no guard, monitor or pending-fault state over (both fault modes)") {
  const FaultMode mode = GENERATE(FaultMode::kZeroTorque, FaultMode::kHoldPosture);
  INFO("fault mode " << (mode == FaultMode::kZeroTorque ? "zero_torque" : "hold_posture"));
  auto h = std::make_unique<RestoreHarness>(mode);
  h->run_into_rollout(40);

  SECTION("a fault the monitor found on the last tick before the restore is not reported after it") {
    // The drive measures a torque far from the last command: the monitor's
    // finding faults on the next tick, which is after the restore.
    auto in = h->input();
    in.torque_valid = 0x1FU;
    for (int j = 0; j < 5; ++j) { in.torque_Nm[j] = h->out.torque_Nm[j] + 20.0; }
    h->apply(in);
    REQUIRE(h->out.phase == Phase::kRollout);
    REQUIRE(h->out.status == Status::kOk);  // found now, reported on the next tick
    const std::uint32_t mismatches = h->ctl.counters().count(Status::kDriveMismatch);
    h->restore();
    h->step();
    CHECK(h->out.phase == Phase::kFault);
    CHECK(h->out.status == Status::kOk);
    CHECK(h->out.fault_reason == Status::kDisabled);
    CHECK(h->ctl.counters().count(Status::kDriveMismatch) == mismatches);
    h->rearm_and_reach_rollout();
  }

  SECTION("the input history is forgotten: a restarted sample stream is accepted as it is") {
    h->restore();
    h->plant.sequence = 0;  // e.g. the sensor bus restarted with the process
    h->plant.time_s = 0;
    h->step();
    CHECK(h->out.phase == Phase::kFault);
    CHECK(h->out.status == Status::kOk);
    CHECK(h->ctl.counters().count(Status::kStaleInput) == 0U);
    CHECK(h->ctl.counters().count(Status::kWatchdog) == 0U);
    h->rearm_and_reach_rollout();
  }

  SECTION("the monitor does not compare the first reading after the re-arm with the pre-restore one") {
    h->restore();
    h->step(false);
    REQUIRE(h->out.phase == Phase::kFault);
    // The arm was moved while disarmed (by hand, or sagging under zero
    // torque) and is at rest: its position differs from the last rollout
    // reading with no velocity to account for it.
    h->plant.q[2] += 0.05;
    h->plant.qd.setZero();
    h->step(true);
    REQUIRE(h->out.phase == Phase::kHoming);
    h->step();
    CHECK(h->out.phase == Phase::kHoming);
    CHECK(h->out.status == Status::kOk);
    CHECK(h->ctl.counters().count(Status::kStaleInput) == 0U);
    h->reach_rollout();
  }
}
