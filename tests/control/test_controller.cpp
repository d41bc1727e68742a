// TickController on a toy plant: phase sequence, clamps under adversarial θ,
// faults (NaN, stale, watchdog, e-stop, settle timeout) and recovery, both
// learner families, evaluation rollouts.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "toy_plant.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

template <class Learner>
struct Harness {
  using Ctl = TickController<ReachingBinding<double>, Learner>;
  Ctl ctl;
  iwpgpe_test::ToyPlant<5, 3> plant;
  typename Ctl::Output out;

  explicit Harness(std::uint32_t ticks = 50) {
    auto c = Ctl::default_config();
    c.rollout_ticks = ticks;
    c.homing_min_duration_s = 0.05;
    c.settle_ticks = 5;
    c.position_min_rad.setConstant(-2.0);
    c.position_max_rad.setConstant(2.0);
    REQUIRE(ctl.configure(c) == Status::kOk);
    plant.q = c.start_posture_rad;
  }
  void step(bool enable = true) {
    const auto in = plant.template input<typename Ctl::Input>(enable);
    ctl.tick(in, out);
    plant.step(out.torque_Nm);
  }
  void check_limits() const {
    const auto& c = ctl.config();
    REQUIRE(out.torque_Nm.allFinite());
    REQUIRE(out.desired_position_rad.allFinite());
    REQUIRE(out.desired_velocity_rad_s.allFinite());
    REQUIRE((out.torque_Nm.cwiseAbs().array() <= c.torque_max_Nm.array()).all());
    REQUIRE((out.desired_velocity_rad_s.cwiseAbs().array() <= c.velocity_max_rad_s.array()).all());
    REQUIRE((out.desired_position_rad.array() >= c.position_min_rad.array()).all());
    REQUIRE((out.desired_position_rad.array() <= c.position_max_rad.array()).all());
  }
};

using Pgpe = iwpgpe::PgpeLearner<double, 55, 16>;

iwpgpe::PgpeConfig<double> small_config() {
  iwpgpe::PgpeConfig<double> c;
  c.samples_per_update = 2;
  c.reuse_window = 4;
  return c;
}

}  // namespace

TEST_CASE("phase sequence over several trials") {
  auto h = std::make_unique<Harness<Pgpe>>(50);
  REQUIRE(h->ctl.learner().configure(small_config(), Pgpe::Vector::Zero(), 7U) == Status::kOk);
  CHECK(h->ctl.phase() == Phase::kFault);
  CHECK(h->ctl.fault_reason() == Status::kDisabled);
  std::vector<Phase> seq;
  std::uint32_t rollout_ticks = 0;
  for (int i = 0; i < 20000 && h->ctl.updates() < 3U; ++i) {
    h->step();
    h->check_limits();
    if (seq.empty() || seq.back() != h->out.phase) { seq.push_back(h->out.phase); }
    if (h->out.phase == Phase::kRollout) {
      CHECK(h->out.rollout_tick == rollout_ticks % 50U);
      ++rollout_ticks;
    }
  }
  // A rollout is recorded after the homing that follows it; every rollout
  // starts from a homing of its own.
  const std::vector<Phase> cycle = {Phase::kHoming, Phase::kRollout, Phase::kHoming, Phase::kRecord,
                                    Phase::kHoming, Phase::kRollout, Phase::kHoming, Phase::kRecord,
                                    Phase::kUpdate};
  REQUIRE(seq.size() == 3 * cycle.size());
  for (std::size_t i = 0; i < seq.size(); ++i) { CHECK(seq[i] == cycle[i % cycle.size()]); }
  CHECK(rollout_ticks == 6U * 50U);
  CHECK(h->ctl.rollouts_completed() == 6U);
  CHECK(h->ctl.learner().rollouts().size() == 6U);
  CHECK(h->ctl.learner().generation() == 3U);
  CHECK(h->ctl.discarded_rollouts() == 0U);
  CHECK(h->ctl.last_rollout().mode == RolloutMode::kLearn);
  CHECK(h->ctl.counters().failures() == 0U);
}

TEST_CASE("clamps hold under adversarial theta") {
  auto h = std::make_unique<Harness<Pgpe>>(200);
  auto lc = small_config();
  lc.initial_stddev = 1e3;
  lc.max_stddev = 1e4;
  Pgpe::Vector eta;
  for (int i = 0; i < eta.size(); ++i) { eta[i] = (i % 2 == 0 ? 1.0 : -1.0) * 1e6 * (1 + i); }
  REQUIRE(h->ctl.learner().configure(lc, eta, 3U) == Status::kOk);
  std::uint32_t clamped = 0;
  for (int i = 0; i < 5000; ++i) {
    h->step();
    h->check_limits();
    clamped += h->out.clamped ? 1U : 0U;
    REQUIRE(h->out.phase != Phase::kFault);
  }
  CHECK(clamped > 1000U);
  // A caller-given extreme θ (finite, 1e300) is clamped just as well.
  Pgpe::Vector huge = Pgpe::Vector::Constant(1e300);
  REQUIRE(h->ctl.request_evaluation(huge) == Status::kOk);
  const std::uint32_t done = h->ctl.rollouts_completed();
  for (int i = 0; i < 5000 && h->ctl.rollouts_completed() < done + 3U; ++i) {
    h->step();
    h->check_limits();
  }
  CHECK(h->ctl.rollouts_completed() >= done + 2U);
  CHECK(h->ctl.request_evaluation(Pgpe::Vector::Constant(NAN)) == Status::kNonFiniteInput);
}

TEST_CASE("NaN input enters fault, discards the rollout, recovers on enable") {
  auto h = std::make_unique<Harness<Pgpe>>(100);
  REQUIRE(h->ctl.learner().configure(small_config(), Pgpe::Vector::Zero(), 1U) == Status::kOk);
  while (!(h->out.phase == Phase::kRollout && h->out.rollout_tick == 30U)) { h->step(); }
  REQUIRE(h->ctl.learner().has_pending());
  auto in = h->plant.input<Harness<Pgpe>::Ctl::Input>();
  in.velocity_rad_s[2] = NAN;
  h->ctl.tick(in, h->out);
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.status == Status::kNonFiniteInput);
  CHECK(h->out.fault_reason == Status::kNonFiniteInput);
  CHECK(h->out.torque_Nm.isZero());  // no feedback on garbage
  CHECK_FALSE(h->ctl.learner().has_pending());
  CHECK(h->ctl.discarded_rollouts() == 1U);
  CHECK(h->ctl.learner().rollouts().size() == 0U);
  h->plant.step(h->out.torque_Nm);
  // Valid input again, enable still on: stays in fault, holding posture.
  for (int i = 0; i < 50; ++i) {
    h->step();
    h->check_limits();
    REQUIRE(h->out.phase == Phase::kFault);
    CHECK(h->out.fault_reason == Status::kNonFiniteInput);
    CHECK(h->out.status == Status::kOk);
  }
  h->step(false);
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.status == Status::kDisabled);
  h->step(true);
  CHECK(h->out.phase == Phase::kHoming);
  while (h->ctl.rollouts_completed() < 1U) {
    h->step();
    REQUIRE(h->out.phase != Phase::kFault);
  }
  CHECK(h->ctl.learner().rollouts().size() == 0U);  // finished, homing: not a sample yet
  while (h->out.phase != Phase::kRecord) {
    h->step();
    REQUIRE(h->out.phase != Phase::kFault);
  }
  CHECK(h->ctl.learner().rollouts().size() == 1U);
}

TEST_CASE("stale input and the watchdog") {
  using Ctl = Harness<Pgpe>::Ctl;
  auto h = std::make_unique<Harness<Pgpe>>(100);
  for (int i = 0; i < 10; ++i) { h->step(); }
  REQUIRE(h->out.phase == Phase::kHoming);
  const auto rearm = [&] {
    h->step(false);
    h->step(true);
    REQUIRE(h->out.phase == Phase::kHoming);
  };
  SECTION("repeated sequence number") {
    auto in = h->plant.input<Ctl::Input>();
    in.sequence -= 1U;
    in.timestamp_s += 0.0005;
    h->ctl.tick(in, h->out);
    CHECK(h->out.phase == Phase::kFault);
    CHECK(h->out.fault_reason == Status::kStaleInput);
  }
  SECTION("timestamp does not advance") {
    h->plant.time_s -= 0.001;
    h->step();
    CHECK(h->out.fault_reason == Status::kStaleInput);
    h->plant.time_s += 0.001;
    rearm();
  }
  SECTION("sequence jumps: missed ticks") {
    h->plant.sequence += 2U;
    h->step();
    CHECK(h->out.fault_reason == Status::kWatchdog);
    rearm();
  }
  SECTION("timestamp jumps") {
    h->plant.time_s += 0.01;
    h->step();
    CHECK(h->out.fault_reason == Status::kWatchdog);
    rearm();
  }
  SECTION("tolerated jumps when configured") {
    auto c = h->ctl.config();
    c.max_missed_ticks = 3;
    c.watchdog_timeout_s = 0.0045;
    REQUIRE(h->ctl.configure(c) == Status::kOk);
    h->step();
    REQUIRE(h->out.phase == Phase::kFault);  // configure() disarms; enable held on does not re-arm
    rearm();
    h->plant.sequence += 3U;
    h->plant.time_s += 0.003;
    h->step();
    CHECK(h->out.phase == Phase::kHoming);
  }
  SECTION("sequence wraps around") {
    h->plant.sequence = 0xFFFFFFFFU;
    h->ctl.configure(h->ctl.config());
    h->step(false);
    h->step();  // 0xFFFFFFFF → 0, and the rising edge
    CHECK(h->out.phase == Phase::kHoming);
  }
}

TEST_CASE("lost samples tolerated by max_missed_ticks: rollouts run on without a fault") {
  // One sample in seven is lost: the plant moves on for that period under
  // the held torque, the next sample's sequence and time skip it. The
  // tracking monitor must take that sample's motion over the two periods it
  // spans, or its position/velocity consistency check calls it a stale reading.
  auto h = std::make_unique<Harness<Pgpe>>(200);
  auto c = h->ctl.config();
  c.max_missed_ticks = 2;
  c.watchdog_timeout_s = 0.0045;
  REQUIRE(h->ctl.configure(c) == Status::kOk);
  REQUIRE(h->ctl.learner().configure(small_config(), Pgpe::Vector::Zero(), 7U) == Status::kOk);
  h->step(false);
  std::uint32_t faults = 0;
  for (int k = 0; k < 6000; ++k) {
    if (k % 7 == 6) {
      h->plant.step(h->out.torque_Nm);  // this period's sample never arrives
      continue;
    }
    h->step();
    faults += h->out.phase == Phase::kFault ? 1U : 0U;
  }
  CHECK(faults == 0);
  CHECK(h->ctl.rollouts_completed() >= 8U);
  CHECK(h->ctl.counters().count(Status::kStaleInput) == 0U);
}

TEST_CASE("e-stop: zero-torque fault mode and hold-posture mode") {
  auto h = std::make_unique<Harness<Pgpe>>(100);
  auto c = h->ctl.config();
  c.fault_mode = FaultMode::kZeroTorque;
  REQUIRE(h->ctl.configure(c) == Status::kOk);
  for (int i = 0; i < 400; ++i) { h->step(); }
  REQUIRE(h->out.phase != Phase::kFault);
  h->step(false);
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.fault_reason == Status::kDisabled);
  CHECK(h->out.torque_Nm.isZero());
  c.fault_mode = FaultMode::kHoldPosture;
  REQUIRE(h->ctl.configure(c) == Status::kOk);
  h->plant.q[1] += 0.3;  // pushed away from the latched posture
  for (int i = 0; i < 3; ++i) { h->step(false); }
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.torque_Nm[1] < 0.0);  // pulls back
}

TEST_CASE("settle timeout enters fault with kOutOfRange") {
  auto h = std::make_unique<Harness<Pgpe>>(100);
  auto c = h->ctl.config();
  c.settle_timeout_ticks = 100;
  REQUIRE(h->ctl.configure(c) == Status::kOk);
  h->plant.inertia_kg_m2 = 1e9;  // cannot move
  h->plant.q.setConstant(1.5);
  for (int i = 0; i < 2000; ++i) {
    h->step();
    if (h->out.phase == Phase::kFault) { break; }
  }
  CHECK(h->out.phase == Phase::kFault);
  CHECK(h->out.fault_reason == Status::kOutOfRange);
}

TEST_CASE("REINFORCE is driven by the same tick") {
  using Rf = iwpgpe::ReinforceLearner<double, 11, 5, 8>;
  auto h = std::make_unique<Harness<Rf>>(50);
  iwpgpe::ReinforceConfig<double> rc;
  rc.samples_per_update = 2;
  REQUIRE(h->ctl.learner().configure(rc, Rf::Vector::Zero(), 5U) == Status::kOk);
  for (int i = 0; i < 20000 && h->ctl.updates() < 2U; ++i) {
    h->step();
    h->check_limits();
  }
  CHECK(h->ctl.updates() == 2U);
  CHECK(h->ctl.rollouts_completed() == 4U);
  CHECK(h->ctl.learner().generation() == 2U);
  CHECK_FALSE(h->ctl.learner().mean().isZero());
}

TEST_CASE("evaluation rollouts are not recorded") {
  auto h = std::make_unique<Harness<Pgpe>>(50);
  REQUIRE(h->ctl.learner().configure(small_config(), Pgpe::Vector::Constant(0.01), 2U) == Status::kOk);
  h->ctl.request_evaluation_of_mean();
  while (h->ctl.rollouts_completed() < 2U) { h->step(); }
  h->step();
  CHECK(h->ctl.learner().rollouts().size() == 0U);
  CHECK(h->ctl.last_rollout().mode == RolloutMode::kEvaluateMean);
  const double r_mean = h->ctl.last_rollout().return_value;
  CHECK(std::isfinite(r_mean));
  h->ctl.request_learning();
  while (h->ctl.rollouts_completed() < 4U) { h->step(); }
  h->step();
  CHECK(h->ctl.learner().rollouts().size() >= 1U);
}

TEST_CASE("invalid configuration is refused and changes nothing") {
  auto h = std::make_unique<Harness<Pgpe>>(50);
  const auto good = h->ctl.config();
  auto bad = good;
  bad.position_min_rad[0] = 3.0;
  CHECK(h->ctl.configure(bad) == Status::kInvalidConfig);
  bad = good;
  bad.watchdog_timeout_s = 0.0005;
  CHECK(h->ctl.configure(bad) == Status::kInvalidConfig);
  bad = good;
  bad.kp_Nm_rad[1] = NAN;
  CHECK(h->ctl.configure(bad) == Status::kInvalidConfig);
  bad = good;
  bad.start_posture_rad[4] = 5.0;
  CHECK(h->ctl.configure(bad) == Status::kInvalidConfig);
  CHECK(h->ctl.config().position_min_rad[0] == good.position_min_rad[0]);
}

TEST_CASE("cart-pole binding wraps the pole angle") {
  using B = CartPoleBinding<double>;
  CHECK(B::wrap_angle_rad(3 * M_PI) == Approx(M_PI));
  CHECK(B::wrap_angle_rad(-M_PI) == Approx(M_PI));
  CHECK(B::wrap_angle_rad(0.5 + 4 * M_PI) == Approx(0.5));
  B::FeatureVector phi;
  B::MeasurementVector m(0.1, 0.2, 7.0, 0.4);
  REQUIRE(B::features(B::JointVector::Zero(), B::JointVector::Zero(), m, phi) == Status::kOk);
  CHECK(phi[6] == Approx(7.0 - 2 * M_PI));
}
