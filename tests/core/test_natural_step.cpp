// The bounded natural step (StepRule::kNatural, the default): the regression
// of the collapse under one dominant weight, τ never jumping to a
// clamp, the reported divergences, and the learner's own safety (valid
// after construction, τ range, non-finite draws and steps).
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <limits>

#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/rng.hpp"

using namespace iwpgpe;

namespace {

constexpr int P = 6;
using Learner = PgpeLearner<double, P, 64>;
using Vec = Learner::Vector;

/// Σ_i (θ_i − 1)², negated: a smooth toy return.
double toy_return(const Vec& theta) { return -(theta.array() - 1.0).square().sum(); }

/// The paper's window (plain weights, N = 5, N' = 10) in which one old sample
/// dominates: 5 rollouts under ρ', then ρ moved onto the best of them with a
/// narrower τ, then 5 rollouts under ρ.
Status dominated_window_update(StepRule rule, UpdateReport<double>& report, Learner& learner) {
  PgpeConfig<double> c = PgpeConfig<double>::paper();
  c.step_rule = rule;
  c.learning_rate = 0.6;
  c.initial_stddev = 0.5;
  REQUIRE(learner.configure(c, Vec::Zero(), 5U) == Status::kOk);
  Vec best = Vec::Zero();
  double best_return = -std::numeric_limits<double>::infinity();
  for (int n = 0; n < 5; ++n) {
    Vec theta;
    REQUIRE(learner.draw(theta) == Status::kOk);
    const double r = toy_return(theta);
    if (r > best_return) { best_return = r; best = theta; }
    REQUIRE(learner.record_return(r) == Status::kOk);
  }
  // Not an update: the 5 old rollouts stay due, so take them as the window
  // of the next update by moving ρ (a new generation) and collecting 5 more.
  REQUIRE(learner.update() != Status::kNotReady);
  REQUIRE(learner.set_distribution(best, Vec::Constant(0.2)) == Status::kOk);
  for (int n = 0; n < 5; ++n) {
    Vec theta;
    REQUIRE(learner.draw(theta) == Status::kOk);
    REQUIRE(learner.record_return(toy_return(theta)) == Status::kOk);
  }
  return learner.update(&report);
}

}  // namespace

TEST_CASE("a window dominated by one weight gives a bounded or refused natural step") {
  Learner learner;
  UpdateReport<double> r;
  const Vec tau_before = Vec::Constant(0.2);
  const Status s = dominated_window_update(StepRule::kNatural, r, learner);
  INFO("ESS " << r.effective_sample_size << " max log w " << r.max_log_weight << " KL " << r.kl_divergence);
  REQUIRE(r.max_log_weight > 3.0);  // the window really is dominated
  REQUIRE((s == Status::kOk || s == Status::kDegenerateUpdate));
  if (s == Status::kOk) {
    const double bound = learner.config().max_kl_step;
    CHECK(r.kl_divergence <= 1.3 * bound);  // exact KL ≤ 1.27 × its second-order bound for |Δlog τ| ≤ ½ ln 2
    CHECK(std::isfinite(r.renyi2_divergence));
    CHECK(std::isfinite(r.step_norm));
    const auto ratio = (learner.stddev().array() / tau_before.array()).log().abs();
    CHECK(ratio.maxCoeff() <= learner.config().max_log_stddev_step + 1e-12);
  }
}

TEST_CASE("an update with ESS below min_update_ess is refused and changes nothing") {
  Learner learner;
  UpdateReport<double> r;
  (void)dominated_window_update(StepRule::kNatural, r, learner);
  const Vec mean = learner.mean();
  const Vec stddev = learner.stddev();
  REQUIRE(learner.set_options([&] { PgpeConfig<double> o = learner.config(); o.min_update_ess = 5; return o; }()) ==
          Status::kOk);
  Vec theta;
  for (int n = 0; n < 5; ++n) {
    REQUIRE(learner.draw(theta) == Status::kOk);
    REQUIRE(learner.record_return(toy_return(theta) + 1e3 * n) == Status::kOk);
  }
  // The window now holds the 5 rollouts of this ρ and 5 of the previous one.
  const Status s = learner.update(&r);
  if (r.effective_sample_size < 5) {
    CHECK(s == Status::kDegenerateUpdate);
    CHECK(learner.mean() == mean);
    CHECK(learner.stddev() == stddev);
  }
}

TEST_CASE("the old normalised step on the same dominated window is the collapse (documents the regression)") {
  Learner natural, normalized;
  UpdateReport<double> rn, ro;
  const Status sn = dominated_window_update(StepRule::kNatural, rn, natural);
  const Status so = dominated_window_update(StepRule::kNormalized, ro, normalized);
  REQUIRE(so == Status::kOk);
  WARN("dominated window: normalised step KL " << ro.kl_divergence << " vs natural " << rn.kl_divergence);
  CHECK(ro.kl_divergence > 3.0 * natural.config().max_kl_step);
  if (sn == Status::kOk) { CHECK(rn.kl_divergence < ro.kl_divergence); }
}

TEST_CASE("τ cannot reach a clamp in one update from the middle of its range, whatever the returns") {
  Pcg32 g(77U);
  for (int trial = 0; trial < 200; ++trial) {
    Learner learner;
    PgpeConfig<double> c = Learner::default_config();
    c.min_stddev = 1e-3;
    c.max_stddev = 10;
    c.initial_stddev = 0.1;  // geometric middle of [1e-3, 10]
    c.samples_per_update = 5;
    c.symmetric_sampling = false;
    c.reuse_window = 5 + 5 * static_cast<std::uint32_t>(trial % 4);
    c.learning_rate = 0.1 + 5.0 * g.uniform_closed_open<double>();
    c.stddev_learning_rate = 0.1 + 50.0 * g.uniform_closed_open<double>();
    REQUIRE(learner.configure(c, Vec::Zero(), static_cast<std::uint64_t>(trial)) == Status::kOk);
    for (int update = 0; update < 6; ++update) {
      const Vec before = learner.stddev();
      Vec theta;
      while (!learner.update_due()) {
        REQUIRE(learner.draw(theta) == Status::kOk);
        const double u = g.uniform_closed_open<double>();
        REQUIRE(learner.record_return(u < 0.2 ? 1e6 * u : -u) == Status::kOk);  // adversarial outliers
      }
      UpdateReport<double> r;
      const Status s = learner.update(&r);
      REQUIRE((s == Status::kOk || s == Status::kDegenerateUpdate));
      const auto log_ratio = (learner.stddev().array() / before.array()).log().abs();
      REQUIRE(log_ratio.maxCoeff() <= c.max_log_stddev_step + 1e-12);
      REQUIRE(learner.stddev().minCoeff() > c.min_stddev);
      REQUIRE(learner.stddev().maxCoeff() < c.max_stddev);
    }
  }
}

TEST_CASE("the reported D2 is the log of the next update's mean squared weight (Monte Carlo)") {
  Learner learner;
  PgpeConfig<double> c = Learner::default_config();
  c.max_kl_step = 0.5;
  REQUIRE(learner.configure(c, Vec::Zero(), 3U) == Status::kOk);
  const DiagonalGaussian<double, P> old_rho = learner.distribution();
  Vec theta;
  while (!learner.update_due()) {
    REQUIRE(learner.draw(theta) == Status::kOk);
    REQUIRE(learner.record_return(toy_return(theta)) == Status::kOk);
  }
  UpdateReport<double> r;
  REQUIRE(learner.update(&r) == Status::kOk);
  const DiagonalGaussian<double, P>& new_rho = learner.distribution();
  NormalSampler<double> normal(Pcg32(9U));
  double sum_w2 = 0, sum_log_ratio = 0;
  constexpr int kSamples = 400000;
  for (int n = 0; n < kSamples; ++n) {
    old_rho.sample(normal, theta);
    const double lw = new_rho.log_density(theta) - old_rho.log_density(theta);
    sum_w2 += std::exp(2 * lw);
    new_rho.sample(normal, theta);
    sum_log_ratio += new_rho.log_density(theta) - old_rho.log_density(theta);
  }
  INFO("KL " << r.kl_divergence << " D2 " << r.renyi2_divergence);
  CHECK(std::log(sum_w2 / kSamples) == Approx(r.renyi2_divergence).margin(0.05 + 0.05 * r.renyi2_divergence));
  CHECK(sum_log_ratio / kSamples == Approx(r.kl_divergence).margin(0.02));
  CHECK(r.kl_divergence > 0);
  CHECK(r.kl_divergence <= 1.3 * c.max_kl_step);
}

TEST_CASE("a learner is valid after construction whatever its capacity") {
  PgpeLearner<float, 4, 3, 0> tiny;  // below the default N and N', no generation storage
  CHECK(PgpeLearner<float, 4, 3, 0>::validate(tiny.config()) == Status::kOk);
  CHECK(tiny.config().reuse_window <= 3U);
  CHECK(tiny.config().weighting != Weighting::kBalanceHeuristic);
  CHECK(tiny.stddev().allFinite());
  CHECK(tiny.mean().allFinite());
  PgpeLearner<float, 4, 3, 0>::Vector theta;
  REQUIRE(tiny.draw(theta) == Status::kOk);
  CHECK(theta.allFinite());
  PgpeLearner<double, 2, 1> one;  // a ring of one rollout
  Eigen::Vector2d t2;
  REQUIRE(one.draw(t2) == Status::kOk);
  REQUIRE(one.record_return(1.0) == Status::kOk);
  CHECK(one.update_due());
}

TEST_CASE("τ outside the scalar's safe range is refused at configure") {
  using FL = PgpeLearner<float, 4, 16>;
  FL fl;
  PgpeConfig<float> c = FL::default_config();
  c.max_stddev = FLT_MAX;  // η + τz overflows
  CHECK(fl.configure(c, FL::Vector::Zero(), 1U) == Status::kInvalidConfig);
  c = FL::default_config();
  c.min_stddev = 1e-20f;
  c.initial_stddev = 1e-20f;  // scores overflow in float
  CHECK(fl.configure(c, FL::Vector::Zero(), 1U) == Status::kInvalidConfig);
  c.min_stddev = FL::kStddevFloor;
  c.initial_stddev = FL::kStddevFloor;
  CHECK(fl.configure(c, FL::Vector::Zero(), 1U) == Status::kOk);
  PgpeConfig<double> d = Learner::default_config();
  d.min_stddev = d.initial_stddev = 1e-20;
  Learner dl;
  CHECK(dl.configure(d, Vec::Zero(), 1U) == Status::kInvalidConfig);
  d.max_log_stddev_step = 0.4;  // beyond ½ ln 2: D₂ could be infinite
  d.min_stddev = 1e-3;
  d.initial_stddev = 0.1;
  CHECK(dl.configure(d, Vec::Zero(), 1U) == Status::kInvalidConfig);
}

TEST_CASE("whatever ρ holds, draw() gives a finite θ or refuses with nothing pending") {
  using FL = PgpeLearner<float, 4, 16>;
  FL fl;
  FL::Vector mean = FL::Vector::Constant(FLT_MAX);
  REQUIRE(fl.set_distribution(mean, FL::Vector::Constant(fl.config().max_stddev)) == Status::kOk);
  for (int n = 0; n < 100; ++n) {
    FL::Vector theta;
    const Status s = fl.draw(theta);
    REQUIRE((s == Status::kOk || s == Status::kNonFiniteUpdate));
    CHECK(theta.allFinite());
    if (s == Status::kOk) {
      REQUIRE(fl.discard_pending() == Status::kOk);
    } else {
      CHECK_FALSE(fl.has_pending());
    }
  }
}

TEST_CASE("an update never reports kOk with a non-finite step norm") {
  for (const StepRule rule : {StepRule::kFixed, StepRule::kNormalized, StepRule::kNatural}) {
    Learner learner;
    PgpeConfig<double> c = Learner::default_config();
    c.step_rule = rule;
    c.learning_rate = 1e3;
    REQUIRE(learner.configure(c, Vec::Zero(), 4U) == Status::kOk);
    Vec theta;
    for (int update = 0; update < 4; ++update) {
      int n = 0;
      while (!learner.update_due()) {
        REQUIRE(learner.draw(theta) == Status::kOk);
        REQUIRE(learner.record_return((n++ % 2 == 0 ? 1 : -1) * 1e300) == Status::kOk);
      }
      UpdateReport<double> r;
      const Status s = learner.update(&r);
      if (s == Status::kOk) {
        CHECK(std::isfinite(r.step_norm));
        CHECK(learner.mean().allFinite());
        CHECK(learner.stddev().allFinite());
      } else {
        CHECK((s == Status::kNonFiniteUpdate || s == Status::kDegenerateUpdate));
        CHECK(r.step_norm == 0);
      }
    }
  }
}
