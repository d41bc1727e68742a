// The controller's safety under hostile configurations and readings, each
// test reproducing a failure once found: a fault right after the N-th record,
// configurations whose arithmetic overflows, NaN through the clamps, homing
// bounds, the fault latch and its re-arm, the watchdog's counter, absurd
// readings. The C ABI's side of the same contract: test_c_abi_contract.cpp.
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <memory>

#include "iwpgpe/control/clamp.hpp"
#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/input_guard.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "toy_plant.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

template <typename S>
struct Rig {
  using Learner = iwpgpe::PgpeLearner<S, 55, 8, 4>;
  using Ctl = TickController<ReachingBinding<S>, Learner>;
  Ctl ctl;
  iwpgpe_test::ToyPlant<5, 3, S> plant;
  typename Ctl::Output out;

  explicit Rig(std::uint32_t ticks = 30) {
    auto c = Ctl::default_config();
    c.rollout_ticks = ticks;
    c.homing_min_duration_s = static_cast<S>(0.02);
    c.settle_ticks = 2;
    c.settle_position_rad = static_cast<S>(1);
    c.settle_velocity_rad_s = static_cast<S>(10);
    REQUIRE(ctl.configure(c) == Status::kOk);
    auto lc = Learner::default_config();
    lc.samples_per_update = 2;
    lc.reuse_window = 4;
    REQUIRE(ctl.learner().configure(lc, Learner::Vector::Zero(), 3U) == Status::kOk);
    plant.q = c.start_posture_rad;
  }
  typename Ctl::Input input(bool enable = true) const { return plant.template input<typename Ctl::Input>(enable); }
  void step(bool enable = true) { feed(input(enable)); }
  void feed(const typename Ctl::Input& in) {
    ctl.tick(in, out);
    plant.step(out.torque_Nm);
  }
  void rearm() {
    step(false);
    step(true);
  }
};

using RigD = Rig<double>;
using RigF = Rig<float>;

}  // namespace

TEST_CASE("a fault on the tick after the N-th record does not stop learning") {
  auto r = std::make_unique<RigD>();
  std::uint32_t rearms = 0;
  std::uint32_t missed = 0;
  for (int i = 0; i < 20000; ++i) {
    r->step();
    if (r->out.phase == Phase::kRecord && r->ctl.learner().update_due()) {
      r->step(false);  // the fault hits exactly where the update would have run
      ++missed;
      REQUIRE(r->out.phase == Phase::kFault);
    }
    if (r->out.phase == Phase::kFault) {
      r->rearm();
      ++rearms;
    }
  }
  CHECK(missed >= 10U);
  CHECK(r->ctl.updates() >= missed - 1U);  // every missed update ran after the recovery
  CHECK(r->ctl.counters().count(Status::kUpdateDue) == 0U);
  CHECK(rearms <= missed + 1U);  // no fault loop: each missed update cost one re-arm
}

TEST_CASE("configurations whose arithmetic can overflow are refused") {
  using Cfg = ControllerConfig<float, 5>;
  const Cfg good;
  REQUIRE(good.validate() == Status::kOk);
  const auto refused = [&](auto edit) {
    Cfg c = good;
    edit(c);
    return c.validate() == Status::kInvalidConfig;
  };
  CHECK(refused([](Cfg& c) { c.position_min_rad.setConstant(-3e38f); c.position_max_rad.setConstant(3e38f); }));
  CHECK(refused([](Cfg& c) { c.position_max_rad[2] = 101.0f; }));
  CHECK(refused([](Cfg& c) { c.velocity_max_rad_s[0] = 3e38f; }));
  CHECK(refused([](Cfg& c) { c.torque_max_Nm[4] = FLT_MAX; }));
  CHECK(refused([](Cfg& c) { c.kp_Nm_rad[1] = 1e7f; }));
  CHECK(refused([](Cfg& c) { c.kd_Nm_s_rad[1] = 1e6f; }));
  CHECK(refused([](Cfg& c) { c.period_s = 1e-30f; }));
  CHECK(refused([](Cfg& c) { c.reading_velocity_max_rad_s = NAN; }));
  CHECK(refused([](Cfg& c) { c.reading_margin_rad = -1.0f; }));
  CHECK(refused([](Cfg& c) { c.watchdog_timeout_s = INFINITY; }));
}

TEST_CASE("the clamps are NaN-proof") {
  using V = Eigen::Matrix<float, 3, 1>;
  V x(NAN, INFINITY, -INFINITY);
  const V limit(1, 2, 3);
  ClampResult r = clamp_abs<float, 3>(x, limit);
  CHECK(r.non_finite);
  CHECK(r.limited);
  CHECK(x == V(0, 2, -3));
  V q(NAN, 0.5f, 7.0f);
  r = clamp_box<float, 3>(q, V(-1, -1, -1), V(1, 1, 1), V(0.25f, 0, 0));
  CHECK(r.non_finite);
  CHECK(q == V(0.25f, 0.5f, 1.0f));
}

TEST_CASE("outputs stay finite and inside the widest accepted limits") {
  // Every range at its extreme, in float, with readings at the edge of
  // plausibility: no output may overflow (old code: ±3e38 limits gave a NaN ψ̇^des).
  auto r = std::make_unique<RigF>(20);
  auto c = r->ctl.config();
  c.position_min_rad.setConstant(-100.0f);
  c.position_max_rad.setConstant(100.0f);
  c.velocity_max_rad_s.setConstant(1000.0f);
  c.torque_max_Nm.setConstant(1e4f);
  c.kp_Nm_rad.setConstant(1e6f);
  c.kd_Nm_s_rad.setConstant(1e5f);
  c.reading_margin_rad = 100.0f;
  c.reading_velocity_max_rad_s = 1000.0f;
  c.homing_max_speed_rad_s = 1000.0f;
  c.settle_position_rad = 200.0f;
  c.settle_velocity_rad_s = 1000.0f;
  REQUIRE(r->ctl.configure(c) == Status::kOk);
  std::uint32_t seen = 0;
  for (int i = 0; i < 3000; ++i) {
    auto in = r->input(i % 97 != 0);
    for (int j = 0; j < 5; ++j) {
      in.position_rad[j] = ((i + j) % 2 == 0 ? 1.0f : -1.0f) * 199.99f;
      in.velocity_rad_s[j] = ((i + 2 * j) % 3 == 0 ? 1.0f : -1.0f) * 999.9f;
    }
    r->ctl.tick(in, r->out);
    ++r->plant.sequence;
    r->plant.time_s += 0.001f;
    seen |= 1U << static_cast<unsigned>(r->out.phase);
    REQUIRE(r->out.torque_Nm.allFinite());
    REQUIRE(r->out.desired_velocity_rad_s.allFinite());
    REQUIRE(r->out.desired_position_rad.allFinite());
    REQUIRE((r->out.torque_Nm.cwiseAbs().array() <= 1e4f).all());
    REQUIRE((r->out.desired_velocity_rad_s.cwiseAbs().array() <= 1000.0f).all());
    REQUIRE((r->out.desired_position_rad.cwiseAbs().array() <= 100.0f).all());
    if (r->out.phase == Phase::kFault && i % 97 != 0) {
      r->ctl.tick(r->input(false), r->out);  // re-arm
      ++r->plant.sequence;
      r->plant.time_s += 0.001f;
    }
  }
  CHECK((seen & (1U << static_cast<unsigned>(Phase::kHoming))) != 0U);
}

TEST_CASE("homing speed and path length are bounded, the tick count never overflows") {
  using Cfg = ControllerConfig<float, 5>;
  Cfg c;
  c.homing_max_speed_rad_s = 1e-30f;  // UB in the old cast (UBSan), a one-tick path on x86
  CHECK(c.validate() == Status::kInvalidConfig);
  c.homing_max_speed_rad_s = Cfg::kMinHomingSpeed_rad_s;
  c.position_min_rad.setConstant(-100.0f);
  c.position_max_rad.setConstant(100.0f);
  c.period_s = 1e-5f;  // 200 rad at 1e-3 rad/s in 10 µs periods: 3.75e10 ticks
  CHECK(c.validate() == Status::kInvalidConfig);
  c.period_s = 1.0f;  // 375 000 ticks: fits
  c.watchdog_timeout_s = 2.5f;
  CHECK(c.validate() == Status::kOk);

  // The path saturates instead of casting an out-of-range count.
  MinJerkPath<float, 5> p;
  using V = MinJerkPath<float, 5>::JointVector;
  p.start(V::Zero(), V::Constant(0.9f), 0.3f, 1e-30f, 0.001f);
  CHECK(p.ticks() == kMaxHomingTicks);
  p.start(V::Zero(), V::Constant(0.9f), NAN, NAN, 0.001f);
  CHECK(p.ticks() == kMaxHomingTicks);
  // A validated path never steps faster than its speed limit.
  p.start(V::Zero(), V::Constant(0.9f), 0.01f, 0.5f, 0.001f);
  V q, qd, previous = V::Zero();
  float worst = 0;
  while (!p.finished()) {
    p.next(q, qd);
    worst = std::max(worst, (q - previous).cwiseAbs().maxCoeff());
    previous = q;
  }
  CHECK(worst <= 0.5f * 0.001f * 1.001f);
}

TEST_CASE("configure() does not bypass the fault latch") {
  auto r = std::make_unique<RigD>();
  for (int i = 0; i < 60; ++i) { r->step(); }
  REQUIRE(r->out.phase != Phase::kFault);
  auto bad = r->input();
  bad.position_rad[1] = NAN;
  r->feed(bad);
  REQUIRE(r->out.phase == Phase::kFault);
  REQUIRE(r->out.fault_reason == Status::kNonFiniteInput);
  REQUIRE(r->ctl.configure(r->ctl.config()) == Status::kOk);
  auto other = r->ctl.config();
  other.kp_Nm_rad.setConstant(250.0);
  REQUIRE(r->ctl.configure(other) == Status::kOk);
  for (int i = 0; i < 50; ++i) {  // enable held high throughout
    r->step();
    REQUIRE(r->out.phase == Phase::kFault);
    REQUIRE(r->out.fault_reason == Status::kNonFiniteInput);  // the latched reason is kept
  }
  r->rearm();
  CHECK(r->out.phase == Phase::kHoming);
  // configure() from a running phase disarms with kDisabled and needs an edge too.
  for (int i = 0; i < 5; ++i) { r->step(); }
  REQUIRE(r->out.phase == Phase::kHoming);
  REQUIRE(r->ctl.configure(other) == Status::kOk);
  r->step();
  CHECK(r->out.phase == Phase::kFault);
  CHECK(r->out.fault_reason == Status::kDisabled);
}

TEST_CASE("only a rising edge on valid samples re-arms") {
  auto r = std::make_unique<RigD>();
  for (int i = 0; i < 5; ++i) { r->step(); }
  auto bad = r->input(false);  // a zeroed, disabled frame: stale, so not in the enable history
  bad.sequence = 0;
  bad.timestamp_s = 0;
  r->feed(bad);
  REQUIRE(r->out.phase == Phase::kFault);
  REQUIRE(r->out.fault_reason == Status::kStaleInput);
  r->step();
  CHECK(r->out.phase == Phase::kFault);  // no edge: the last valid sample had enable on
  r->ctl.tick_without_input(r->out);
  r->plant.step(r->out.torque_Nm);
  // no sample: the guard keeps its history, so the next sample is a missed-tick jump, still a fault
  r->step();
  CHECK(r->out.phase == Phase::kFault);
  r->rearm();
  CHECK(r->out.phase == Phase::kHoming);
}

TEST_CASE("max_missed_ticks cannot wrap the watchdog") {
  ControllerConfig<double, 2> c;
  c.max_missed_ticks = UINT32_MAX;
  CHECK(c.validate() == Status::kInvalidConfig);
  c.max_missed_ticks = ControllerConfig<double, 2>::kMaxMissedTicks;
  CHECK(c.validate() == Status::kOk);
  for (std::uint32_t missed : {UINT32_MAX, ControllerConfig<double, 2>::kMaxMissedTicks, 0U}) {
    c.max_missed_ticks = missed;  // the guard itself is wrap-free even unvalidated
    InputGuard<double, 2, 1> g;
    InputGuard<double, 2, 1>::Input in;
    in.enable = true;
    std::uint32_t ok = 0;
    for (std::uint32_t k = 0; k < 100; ++k) {
      in.sequence = k;
      in.timestamp_s = 0.001 * k;
      ok += g.check(in, c) == Status::kOk ? 1U : 0U;
    }
    CHECK(ok == 100U);  // old code: 1 of 100 with UINT32_MAX
  }
}

TEST_CASE("absurd but finite readings are a fault") {
  auto r = std::make_unique<RigD>(200);
  const auto& c = r->ctl.config();
  while (r->out.phase != Phase::kRollout) { r->step(); }
  auto in = r->input();
  in.position_rad[0] = 1e30;
  r->feed(in);
  CHECK(r->out.phase == Phase::kFault);
  CHECK(r->out.fault_reason == Status::kOutOfRange);
  CHECK(r->out.torque_Nm.isZero());  // no feedback on an implausible reading
  CHECK(r->ctl.discarded_rollouts() == 1U);

  InputGuard<double, 5, 3> g;
  InputGuard<double, 5, 3>::Input s;
  s.enable = true;
  std::uint32_t k = 0;
  const auto check = [&](double q0, double qd0) {
    s.sequence = k++;
    s.timestamp_s = 0.001 * s.sequence;
    s.position_rad.setZero();
    s.velocity_rad_s.setZero();
    s.position_rad[0] = q0;
    s.velocity_rad_s[4] = qd0;
    return g.check(s, c);
  };
  CHECK(check(c.position_max_rad[0] + 0.99 * c.reading_margin_rad, 0) == Status::kOk);
  CHECK(check(c.position_max_rad[0] + 1.01 * c.reading_margin_rad, 0) == Status::kOutOfRange);
  CHECK(check(c.position_min_rad[0] - 1.01 * c.reading_margin_rad, 0) == Status::kOutOfRange);
  CHECK(check(0, 0.99 * c.reading_velocity_max_rad_s) == Status::kOk);
  CHECK(check(0, -1.01 * c.reading_velocity_max_rad_s) == Status::kOutOfRange);
  CHECK(check(0, NAN) == Status::kNonFiniteInput);  // non-finite takes precedence
}
