// Short learning runs on the sim plants from fixed seeds, every tick through
// the lib TickController, with the library's DEFAULT configuration
// (PgpeConfig{}: what every user gets): the mean policy's return must
// improve by a stated factor, and on reaching it must never collapse (the
// old default fell from 222 to ≈ 0) and end within 20 % of its best.
#include <catch2/catch.hpp>

#include <algorithm>
#include <memory>

#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe_sim/simulated_loop.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

/// The simulated loop (iwpgpe_sim/simulated_loop.hpp) as on the robot: no
/// faults, no torque sensors, no canonical reset; a fault fails the test.
template <class Plant>
class SimRun {
 public:
  using Binding = typename Plant::Binding;
  using Learner = iwpgpe::PgpeLearner<double, Binding::kFeatures * 5, 64>;
  using Ctl = TickController<Binding, Learner>;

  explicit SimRun(std::uint64_t seed) {
    loop_.inject_faults = false;
    loop_.measure_torque = false;
    loop_.canonical_trials = false;
    const auto c = iwpgpe::control::arm_controller_config(Ctl::default_config(), loop_.env.arm().params());
    REQUIRE(loop_.configure(c) == Status::kOk);
    REQUIRE(iwpgpe::control::configure_learner(ctl, iwpgpe::PgpeConfig<double>{}, c, Learner::Vector::Zero(), seed) ==
            Status::kOk);
  }

  void tick() {
    loop_.tick();
    REQUIRE(loop_.out.phase != Phase::kFault);
  }
  double evaluate_mean() {
    ctl.request_evaluation_of_mean();
    const std::uint32_t done = ctl.rollouts_completed();
    while (!(loop_.out.phase == Phase::kRecord && ctl.rollouts_completed() > done)) { tick(); }
    ctl.request_learning();
    return ctl.last_rollout().return_value;
  }
  void learn(std::uint32_t updates) {
    const std::uint32_t target = ctl.updates() + updates;
    while (ctl.updates() < target) { tick(); }
  }
  /// Updates until at least `trials` more learning trials went in (whole updates).
  void learn_trials(std::uint32_t trials) {
    const std::uint32_t n = ctl.learner().config().samples_per_update;
    learn((trials + n - 1U) / n);
  }

 private:
  iwpgpe::sim::SimulatedLoop<Plant, Ctl> loop_;

 public:
  Ctl& ctl = loop_.ctl;
};

using ReachRun = SimRun<iwpgpe::sim::ReachingLoopPlant<double>>;
using CartRun = SimRun<iwpgpe::sim::CartPoleLoopPlant<double>>;

// The short learning check: the mean policy's return before and after 150
// trials, positive before and more than `factor` times that after.
template <class Run>
void check_improves_in_150_trials(Run& run, const char* task, double factor) {
  const double before = run.evaluate_mean();
  run.learn_trials(150);
  const double after = run.evaluate_mean();
  WARN(task << " mean-policy return " << before << " -> " << after << " (x" << after / before << ")");
  CHECK(before > 0.0);
  CHECK(after > factor * before);
}

}  // namespace

// The default learner's end state on two seeds the search never saw (it
// tuned on seeds 1-10): over 200 learning trials, the mean policy evaluated
// every 10 trials. What is asserted is the end state the collapse check uses
// (last >= 80 % of the best) and that the last 50 trials all hold >= 60 % of
// it; transient dips are reported, not asserted.
TEST_CASE("reaching on the sim arm, default IW-PGPE: ends within 20 % of its best mean-policy return") {
  for (const std::uint64_t seed : {107U, 111U}) {
    auto run = std::make_unique<ReachRun>(seed);
    const double before = run->evaluate_mean();
    double best = before;
    double worst_ratio = 1.0;       // over the whole run, reported
    double worst_late_ratio = 1.0;  // over the last 50 trials, asserted
    for (int block = 0; block < 20; ++block) {
      run->learn_trials(10);
      const double now = run->evaluate_mean();
      best = std::max(best, now);
      worst_ratio = std::min(worst_ratio, now / best);
      if (block >= 15) { worst_late_ratio = std::min(worst_late_ratio, now / best); }
    }
    const double last = run->evaluate_mean();
    WARN("seed " << seed << ": mean-policy return " << before << " -> " << last << ", best " << best
                 << ", worst return / best so far " << worst_ratio << " (last 50 trials: " << worst_late_ratio << ")");
    CHECK(best > 2.0 * before);
    CHECK(last >= 0.8 * best);
    CHECK(worst_late_ratio >= 0.6);
  }
}

TEST_CASE("reaching on the sim arm: IW-PGPE improves the mean-policy return x2 in 150 trials") {
  auto run = std::make_unique<ReachRun>(3U);
  check_improves_in_150_trials(*run, "reaching", 2.0);
  CHECK(run->ctl.discarded_rollouts() == 0U);
  CHECK(run->ctl.learner().generation() == run->ctl.updates());
}

TEST_CASE("cart-pole swing-up on the sim rig: IW-PGPE improves the mean-policy return x20 in 150 trials") {
  auto run = std::make_unique<CartRun>(1U);
  check_improves_in_150_trials(*run, "cart-pole", 20.0);
}
