// The options of issue 31 in the learner: ClipUp's bounded speed and
// momentum, centered weighted ranks (pgpelib's on equal weights, invariant to
// an increasing transformation of the returns, bounded), the additive rules'
// bounded relative τ change, the shape-only τ gradient, the fresh-rollout
// step-size path (no growth without evidence, where the mean's step path
// grows from reuse alone), and every new option's range refused.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "iwpgpe/pgpe_learner.hpp"
#include "quadratic_problem.hpp"

using namespace iwpgpe;
using iwpgpe_test::QuadraticProblem;

namespace {

constexpr int P = 8;
using Learner = PgpeLearner<double, P, 32, 16>;
using Vec = Learner::Vector;
using Report = Learner::Report;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

QuadraticProblem<double, P> far_problem() {
  QuadraticProblem<double, P> q;
  for (int i = 0; i < P; ++i) { q.optimum(i) = 3.0 + 0.25 * i; }
  return q;
}

template <class F>
Status step_once(Learner& l, const F& objective, Report* r = nullptr) {
  while (!l.update_due()) {
    Vec th;
    REQUIRE(l.draw(th) == Status::kOk);
    REQUIRE(l.record_return(objective(th)) == Status::kOk);
  }
  return l.update(r);
}

PgpeConfig<double> clipup_config() {
  PgpeConfig<double> c = Learner::default_config();
  c.step_rule = StepRule::kClipUp;
  c.learning_rate = 0.04;
  c.clipup_max_speed = 0.1;
  c.clipup_momentum = 0.9;
  c.stddev_learning_rate = 0.1;
  c.max_stddev_change = 0.2;
  c.rank_returns = true;
  return c;
}

bool same_bits(const Vec& a, const Vec& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * P) == 0; }

}  // namespace

TEST_CASE("ClipUp: the mean moves by the velocity, its speed never above the bound, momentum builds it up") {
  const auto q = far_problem();
  Learner l;
  REQUIRE(l.configure(clipup_config(), Vec::Zero(), 5U) == Status::kOk);
  double first_speed = 0;
  for (int u = 0; u < 60; ++u) {
    const Vec before = l.mean();
    const Vec tau = l.stddev();
    Report r;
    REQUIRE(step_once(l, q, &r) == Status::kOk);
    const double speed = (l.mean() - before).norm();
    CHECK(speed <= 0.1 * (1 + 1e-12));
    CHECK((l.mean() - before - l.velocity()).norm() <= 1e-12);
    // pgpelib's bounded relative τ change: each τ_i within ±20 %.
    CHECK(((l.stddev() - tau).array().abs() <= 0.2 * tau.array() * (1 + 1e-12)).all());
    if (u == 0) {
      first_speed = speed;
      CHECK(first_speed == Approx(0.04).epsilon(1e-12));  // v = ε ĝ/‖ĝ‖ from rest: exactly the step size
    }
  }
  CHECK(l.velocity().norm() == Approx(0.1).epsilon(1e-9));  // consistent directions: clipped at the bound
  CHECK(q(l.mean()) > q(Vec::Zero()));
}

TEST_CASE("ClipUp: the speed bound is in units of theta whatever tau is") {
  const auto q = far_problem();
  for (const double tau0 : {1e-3, 0.1, 2.0}) {
    PgpeConfig<double> c = clipup_config();
    c.initial_stddev = tau0;
    c.learn_stddev = false;
    Learner l;
    REQUIRE(l.configure(c, Vec::Zero(), 2U) == Status::kOk);
    for (int u = 0; u < 30; ++u) { REQUIRE(step_once(l, q) == Status::kOk); }
    INFO("tau0 " << tau0);
    CHECK(l.mean().norm() > 1.0);   // 30 updates at up to 0.1: far from η₀ = 0 even with τ = 1e-3
    CHECK(l.mean().norm() <= 3.0 + 1e-9);
  }
}

TEST_CASE("centered ranks: invariant to an increasing transformation of the returns, bit for bit") {
  const auto q = far_problem();
  for (const StepRule rule : {StepRule::kNatural, StepRule::kClipUp, StepRule::kNormalized}) {
    PgpeConfig<double> c = clipup_config();
    c.step_rule = rule;
    if (rule != StepRule::kClipUp) { c.learning_rate = 0.3; }
    Learner a;
    Learner b;
    REQUIRE(a.configure(c, Vec::Zero(), 9U) == Status::kOk);
    REQUIRE(b.configure(c, Vec::Zero(), 9U) == Status::kOk);
    const auto raw = [&q](const Vec& t) { return q(t); };
    const auto warped = [&q](const Vec& t) { return 7.0 + 3.0 * std::exp(0.01 * q(t)); };  // increasing in q
    for (int u = 0; u < 40; ++u) {
      REQUIRE(step_once(a, raw) == Status::kOk);
      REQUIRE(step_once(b, warped) == Status::kOk);
    }
    INFO("rule " << static_cast<int>(rule));
    CHECK(same_bits(a.mean(), b.mean()));
    CHECK(same_bits(a.stddev(), b.stddev()));
  }
  // Without ranks the same warp changes the step.
  PgpeConfig<double> c = clipup_config();
  c.rank_returns = false;
  Learner a;
  Learner b;
  REQUIRE(a.configure(c, Vec::Zero(), 9U) == Status::kOk);
  REQUIRE(b.configure(c, Vec::Zero(), 9U) == Status::kOk);
  for (int u = 0; u < 10; ++u) {
    REQUIRE(step_once(a, [&q](const Vec& t) { return q(t); }) == Status::kOk);
    REQUIRE(step_once(b, [&q](const Vec& t) { return 7.0 + 3.0 * std::exp(0.01 * q(t)); }) == Status::kOk);
  }
  CHECK_FALSE(same_bits(a.stddev(), b.stddev()));
}

TEST_CASE("centered ranks on equal weights are pgpelib's rank/(n-1) - 1/2, and ties share a value") {
  // On-policy (w = 1), N = 6 distinct returns, mean baseline (= 0 for centered
  // ranks): the gradient is (1/N) Σ u_n ∇ log p(θ_n), u = rank/(N−1) − ½.
  PgpeConfig<double> c = Learner::default_config();
  c.estimator = Estimator::kOnPolicy;
  c.samples_per_update = 6;
  c.symmetric_sampling = false;
  c.baseline = Baseline::kMean;
  c.rank_returns = true;
  c.min_update_ess = 1;
  const std::array<double, 6> returns = {5.0, -1.0, 2.5, 100.0, 0.0, 2.4};
  const std::array<double, 6> ranks = {4, 0, 3, 5, 1, 2};
  for (const bool ties : {false, true}) {
    Learner l;
    REQUIRE(l.configure(c, Vec::Zero(), 3U) == Status::kOk);
    std::array<Vec, 6> theta;
    for (int n = 0; n < 6; ++n) {
      REQUIRE(l.draw(theta[static_cast<std::size_t>(n)]) == Status::kOk);
      const double r = ties && n == 5 ? 2.5 : returns[static_cast<std::size_t>(n)];  // rows 2 and 5 tie
      REQUIRE(l.record_return(r) == Status::kOk);
    }
    Vec dm;
    Vec ds;
    REQUIRE(l.gradient(dm, ds) == Status::kOk);
    Vec em = Vec::Zero();
    Vec es = Vec::Zero();
    for (std::size_t n = 0; n < 6; ++n) {
      // The ring's row of age a is the rollout recorded a rollouts ago; ranks are per rollout.
      double u = ranks[n] / 5.0 - 0.5;
      if (ties && (n == 2 || n == 5)) { u = 2.5 / 5.0 - 0.5; }  // ranks 2 and 3 share 2.5
      Vec sm;
      Vec ss;
      l.distribution().scores(theta[n], sm, ss);
      em += u * sm / 6.0;
      es += u * ss / 6.0;
    }
    INFO("ties " << ties);
    CHECK((dm - em).norm() <= 1e-12 * (1 + em.norm()));
    CHECK((ds - es).norm() <= 1e-12 * (1 + es.norm()));
  }
}

TEST_CASE("the additive rules' relative tau change is bounded by max_stddev_change, 0 leaves it free") {
  const auto q = far_problem();
  for (const StepRule rule : {StepRule::kFixed, StepRule::kNormalized}) {
    PgpeConfig<double> c = Learner::default_config();
    c.step_rule = rule;
    c.learning_rate = rule == StepRule::kFixed ? 0.05 : 2.0;
    c.max_stddev_change = 0.03;
    Learner l;
    REQUIRE(l.configure(c, Vec::Zero(), 4U) == Status::kOk);
    for (int u = 0; u < 30; ++u) {
      const Vec tau = l.stddev();
      const Status s = step_once(l, q);
      REQUIRE((s == Status::kOk || s == Status::kDegenerateUpdate));
      CHECK(((l.stddev() - tau).array().abs() <= 0.03 * tau.array() * (1 + 1e-12)).all());
    }
    c.max_stddev_change = 0;
    Learner free_tau;
    REQUIRE(free_tau.configure(c, Vec::Zero(), 4U) == Status::kOk);
    double largest = 0;
    for (int u = 0; u < 30; ++u) {
      const Vec tau = free_tau.stddev();
      (void)step_once(free_tau, q);
      largest = std::max(largest, ((free_tau.stddev() - tau).array().abs() / tau.array()).maxCoeff());
    }
    INFO("rule " << static_cast<int>(rule));
    CHECK(largest > 0.03);
  }
}

TEST_CASE("the shape-only tau gradient keeps the geometric mean of tau (the path alone scales it)") {
  const auto q = far_problem();
  PgpeConfig<double> c = Learner::default_config();
  c.stddev_shape_only = true;
  c.stddev_learning_rate = 0.05;  // small enough that the per-coordinate clip never binds here
  c.max_log_stddev_step = 0.34;
  Learner l;
  REQUIRE(l.configure(c, Vec::Zero(), 6U) == Status::kOk);
  const double log_tau0 = l.stddev().array().log().mean();
  bool moved = false;
  for (int u = 0; u < 25; ++u) {
    REQUIRE(step_once(l, q) == Status::kOk);
    moved = moved || (l.stddev().array().log() - log_tau0).abs().maxCoeff() > 1e-3;
    CHECK(l.stddev().array().log().mean() == Approx(log_tau0).margin(1e-9));
  }
  CHECK(moved);  // the shape did change
}

TEST_CASE("the fresh-rollout path stays at its null length when returns are noise, the mean's step path grows") {
  // Returns independent of θ: nothing to learn. The window's steps reuse most
  // of the previous step's rollouts, so successive steps agree and the
  // mean-step path grows; the new rollouts' directions are independent, so
  // the fresh path's ‖s‖ stays near E‖N(0, I)‖ (path_length ≈ 1).
  const auto mean_length = [](bool fresh) {
    using Big = PgpeLearner<double, 40, 64, 16>;
    PgpeConfig<double> c = Big::default_config();
    c.learn_stddev = false;  // the path is measured, not used
    c.stddev_path_fresh = fresh;
    c.stddev_path_rate = 0.1;
    c.rank_returns = true;
    static Big l;
    REQUIRE(l.configure(c, Big::Vector::Zero(), 12U) == Status::kOk);
    Pcg32 noise(77U);
    double sum = 0;
    int n = 0;
    for (int u = 0; u < 400; ++u) {
      while (!l.update_due()) {
        Big::Vector th;
        REQUIRE(l.draw(th) == Status::kOk);
        REQUIRE(l.record_return(noise.uniform_closed_open<double>()) == Status::kOk);
      }
      Big::Report r;
      REQUIRE(l.update(&r) == Status::kOk);
      if (u >= 100) {
        sum += r.path_length;
        ++n;
      }
    }
    return sum / n;
  };
  const double fresh = mean_length(true);
  const double step = mean_length(false);
  CHECK(fresh == Approx(1.0).margin(0.1));
  CHECK(step > 1.3);
}

TEST_CASE("ClipUp's and the tau options refuse a value outside their range, changing nothing") {
  Learner l;
  REQUIRE(l.configure(clipup_config(), Vec::Constant(0.5), 1U) == Status::kOk);
  const Vec mean = l.mean();
  const auto refused = [&](const PgpeConfig<double>& c) {
    CHECK(Learner::validate(c) == Status::kInvalidConfig);
    CHECK(l.configure(c, Vec::Zero(), 2U) == Status::kInvalidConfig);
    CHECK(l.set_options(c) == Status::kInvalidConfig);
  };
  for (const double bad : {-0.1, 1.0, kNaN, kInf}) {
    PgpeConfig<double> c = clipup_config();
    c.clipup_momentum = bad;
    refused(c);
  }
  for (const double bad : {0.0, -1.0, kNaN, kInf}) {
    PgpeConfig<double> c = clipup_config();
    c.clipup_max_speed = bad;
    refused(c);
  }
  for (const double bad : {-0.01, 1.01, kNaN}) {
    PgpeConfig<double> c = clipup_config();
    c.max_stddev_change = bad;
    refused(c);
  }
  {
    PgpeConfig<double> c = clipup_config();
    c.step_rule = static_cast<StepRule>(4);  // not a declared rule
    refused(c);
  }
  CHECK(l.mean() == mean);
  CHECK(l.config().step_rule == StepRule::kClipUp);
  // The edges are accepted.
  PgpeConfig<double> edge = clipup_config();
  edge.clipup_momentum = 0;
  edge.max_stddev_change = 1;
  CHECK(Learner::validate(edge) == Status::kOk);
}

TEST_CASE("the pgpe_clipup preset is on-policy ClipUp on ranks with mirrored pairs, valid, and it learns") {
  constexpr PgpeConfig<double> c = PgpeConfig<double>::pgpe_clipup();
  STATIC_REQUIRE(c.estimator == Estimator::kOnPolicy);
  STATIC_REQUIRE(c.step_rule == StepRule::kClipUp);
  STATIC_REQUIRE(c.rank_returns);
  STATIC_REQUIRE(c.symmetric_sampling);
  STATIC_REQUIRE(c.samples_per_update % 2U == 0U);
  STATIC_REQUIRE(c.max_stddev_change > 0);
  using L = PgpeLearner<double, P, 64, 16>;
  REQUIRE(L::validate(c) == Status::kOk);
  const auto q = far_problem();
  L l;
  REQUIRE(l.configure(c, L::Vector::Zero(), 3U) == Status::kOk);
  for (int u = 0; u < 40; ++u) {
    while (!l.update_due()) {
      L::Vector th;
      REQUIRE(l.draw(th) == Status::kOk);
      REQUIRE(l.record_return(q(th)) == Status::kOk);
    }
    REQUIRE(l.update() == Status::kOk);
    CHECK(l.velocity().norm() <= c.clipup_max_speed * (1 + 1e-12));
  }
  CHECK(q(l.mean()) > 0.5 * q(L::Vector::Zero()));
}
