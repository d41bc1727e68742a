// The stall rule (detail/stall_rule.hpp) as a pure function, then in the
// learner: it restarts exploration around the best mean on a flat objective
// once τ is below the restart level, never while the estimated return keeps
// improving, and not at all with stall_updates = 0.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

#include "iwpgpe/detail/stall_rule.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "quadratic_problem.hpp"

using namespace iwpgpe;
using detail::StallState;
using detail::StallVerdict;

namespace {

/// stall_verdict with a fixed log(τ/τ₀) and a count of how often it was asked.
struct Verdicts {
  StallState<double> state;
  double log_ratio = -10.0;  // τ far below the restart level
  int asked = 0;
  StallVerdict operator()(double estimate, std::uint32_t k, double min_gain = 1e-3, double restart = 0.5) {
    return detail::stall_verdict(state, estimate, k, min_gain, restart, [this]() {
      ++asked;
      return log_ratio;
    });
  }
};

}  // namespace

TEST_CASE("stall rule: the first estimate is a best, a steadily improving one never restarts") {
  Verdicts v;
  CHECK(v(100.0, 5U) == StallVerdict::kImproved);
  double r = 100.0;
  for (int i = 1; i < 1000; ++i) {
    r *= 1.0011;  // +0.11 % an update: above the 0.1 % a new best needs
    REQUIRE(v(r, 5U) == StallVerdict::kImproved);
  }
  CHECK(v.state.restarts == 0U);
  CHECK(v.asked == 0);  // τ is never looked at while the return improves
  CHECK(v.state.best_return == r);
}

TEST_CASE("stall rule: on a flat objective it restarts every K updates once tau is below the restart level") {
  Verdicts v;
  REQUIRE(v(50.0, 4U) == StallVerdict::kImproved);
  for (int round = 1; round <= 3; ++round) {
    for (int i = 0; i < 3; ++i) { CHECK(v(50.0 + 1e-6 * i, 4U) == StallVerdict::kWaiting); }  // gains < 0.1 %
    CHECK(v(49.0, 4U) == StallVerdict::kRestart);
    CHECK(v.state.restarts == static_cast<std::uint32_t>(round));
    CHECK(v.state.since_best == 0U);
  }
  CHECK(v.state.best_return == 50.0);  // a restart keeps the best
}

TEST_CASE("stall rule: no restart while tau is above the restart level, nor with K = 0") {
  Verdicts v;
  v.log_ratio = std::log(0.6);  // τ at 60 % of τ₀, the level 50 %: still exploring
  REQUIRE(v(10.0, 2U) == StallVerdict::kImproved);
  for (int i = 0; i < 20; ++i) { CHECK(v(10.0, 2U) == StallVerdict::kWaiting); }
  CHECK(v.asked == 19);  // asked from the K-th update without a best on
  v.log_ratio = std::log(0.5);  // at the level: restart
  CHECK(v(10.0, 2U) == StallVerdict::kRestart);

  Verdicts off;
  REQUIRE(off(10.0, 0U) == StallVerdict::kImproved);
  for (int i = 0; i < 100; ++i) { CHECK(off(10.0, 0U) == StallVerdict::kWaiting); }
  CHECK(off.asked == 0);
  CHECK(off.state.since_best == 100U);  // still counted, for the report
}

TEST_CASE("stall rule: a new best must beat the old by min_gain of |best|, negative returns too") {
  Verdicts v;
  REQUIRE(v(-200.0, 3U, 0.01) == StallVerdict::kImproved);
  CHECK(v(-199.0, 3U, 0.01) == StallVerdict::kWaiting);   // +1 < 1 % of 200
  CHECK(v(-197.9, 3U, 0.01) == StallVerdict::kImproved);  // +2.1 > 2
  CHECK(v.state.since_best == 0U);
}

namespace {

constexpr int P = 6;
using Learner = PgpeLearner<double, P, 32, 8>;
using Vec = Learner::Vector;

PgpeConfig<double> stall_config(std::uint32_t k) {
  PgpeConfig<double> c = Learner::default_config();
  c.reuse_window = 16;
  c.stall_updates = k;
  c.stall_min_gain = 1e-3;
  c.restart_stddev = 0.5;
  return c;
}

template <class F>
int run_updates(Learner& l, const F& objective, int updates, int* restarts_seen = nullptr) {
  int restarted = 0;
  for (int u = 0; u < updates; ++u) {
    while (!l.update_due()) {
      Vec th;
      REQUIRE(l.draw(th) == Status::kOk);
      REQUIRE(l.record_return(objective(th)) == Status::kOk);
    }
    Learner::Report r;
    const Status s = l.update(&r);
    REQUIRE((s == Status::kOk || s == Status::kDegenerateUpdate));
    if (r.restarted != 0U) {
      ++restarted;
      // A restart: η back at the best mean, every τ_i at least the level, ClipUp and path state cleared.
      CHECK(l.mean() == l.best_mean());
      CHECK((l.stddev().array() >= 0.5 * l.initial_stddev().array() - 1e-15).all());
      CHECK(l.velocity().isZero());
      CHECK(l.stddev_path().isZero());
    }
  }
  if (restarts_seen != nullptr) { *restarts_seen = restarted; }
  return static_cast<int>(l.stall_state().restarts);
}

}  // namespace

TEST_CASE("the learner restarts exploration around its best mean on a flat objective") {
  // The return does not depend on θ (a tiny deterministic ripple keeps the
  // ranks defined): no estimate beats the first by 0.1 %. τ is not learnt
  // and the restart level is τ₀ itself (restart_stddev = 1), so τ is at the
  // level and every K = 5 updates without a best restart.
  Learner l;
  PgpeConfig<double> c = stall_config(5U);
  c.learn_stddev = false;
  c.restart_stddev = 1.0;
  REQUIRE(l.configure(c, Vec::Constant(0.3), 4U) == Status::kOk);
  int counter = 0;
  const auto flat = [&counter](const Vec&) { return 1.0 + 1e-9 * static_cast<double>(++counter % 7); };
  int seen = 0;
  const int restarts = run_updates(l, flat, 40, &seen);
  CHECK(restarts >= 6);  // every 5 updates without a new best, after the first update's best
  CHECK(restarts == seen);
  CHECK(l.counters().count(Status::kNonFiniteUpdate) == 0U);
}

TEST_CASE("the learner never restarts while its return improves steadily") {
  iwpgpe_test::QuadraticProblem<double, P> q;
  q.optimum = Vec::Constant(4.0);  // far from η₀ = 0: 80 updates of steady progress
  Learner l;
  REQUIRE(l.configure(stall_config(5U), Vec::Zero(), 3U) == Status::kOk);
  double first = 0;
  for (int u = 0; u < 80; ++u) {
    const int restarts = run_updates(l, q, 1);
    REQUIRE(restarts == 0);
    if (u == 0) { first = l.stall_state().best_return; }
  }
  CHECK(l.stall_state().best_return > first);  // it did improve
  CHECK(q(l.mean()) > q(Vec::Zero()));
}

TEST_CASE("the stall rule's options refuse a value outside their range, changing nothing") {
  Learner l;
  REQUIRE(l.configure(stall_config(5U), Vec::Constant(0.5), 1U) == Status::kOk);
  const auto refused = [&](const PgpeConfig<double>& c) {
    CHECK(Learner::validate(c) == Status::kInvalidConfig);
    CHECK(l.configure(c, Vec::Zero(), 2U) == Status::kInvalidConfig);
    CHECK(l.set_options(c) == Status::kInvalidConfig);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PgpeConfig<double> c = stall_config(Learner::kMaxStallUpdates + 1U);
  refused(c);
  for (const double bad : {-1e-3, nan, inf}) {
    c = stall_config(5U);
    c.stall_min_gain = bad;
    refused(c);
  }
  for (const double bad : {0.0, -0.5, 1.5, nan}) {
    c = stall_config(5U);
    c.restart_stddev = bad;
    refused(c);
  }
  CHECK(l.mean() == Vec::Constant(0.5));
  CHECK(l.config().stall_updates == 5U);
  c = stall_config(Learner::kMaxStallUpdates);  // the edges are accepted
  c.stall_min_gain = 0;
  c.restart_stddev = 1;
  CHECK(Learner::validate(c) == Status::kOk);
}

TEST_CASE("stall_updates = 0 never restarts, and leaves rho exactly as without the rule's state") {
  iwpgpe_test::QuadraticProblem<double, P> q;
  Learner a;
  Learner b;
  PgpeConfig<double> c = stall_config(0U);
  REQUIRE(a.configure(c, Vec::Zero(), 8U) == Status::kOk);
  c.stall_min_gain = 0.5;  // another tolerance changes nothing when restarts are off
  c.restart_stddev = 0.9;
  REQUIRE(b.configure(c, Vec::Zero(), 8U) == Status::kOk);
  CHECK(run_updates(a, q, 120) == 0);
  CHECK(run_updates(b, q, 120) == 0);
  CHECK(a.mean() == b.mean());
  CHECK(a.stddev() == b.stddev());
}

TEST_CASE("the presets without a stall rule: paper() and pgpe_clipup() (their searches had none), the default has it on") {
  STATIC_REQUIRE(PgpeConfig<double>::paper().stall_updates == 0U);
  STATIC_REQUIRE(PgpeConfig<double>::pgpe_clipup().stall_updates == 0U);
  STATIC_REQUIRE(PgpeConfig<double>{}.stall_updates > 0U);
}
