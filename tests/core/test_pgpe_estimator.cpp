// The gradient estimators against mathematics with a known answer.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "iwpgpe/detail/exp_nonpositive.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "quadratic_problem.hpp"

using namespace iwpgpe;
using iwpgpe_test::QuadraticProblem;

namespace {

constexpr int P = 3;
using Learner = PgpeLearner<double, P, 64, 8>;
using Vec = Learner::Vector;

struct Setting {
  Vec target_mean = Vec(0.5, -0.3, 0.2);
  Vec target_stddev = Vec(0.4, 0.6, 0.5);
  Vec behaviour_mean = Vec(0.3, -0.1, 0.1);
  Vec behaviour_stddev = Vec(0.5, 0.7, 0.6);  // wider than the target: finite weight variance
  QuadraticProblem<double, P> problem;
  Setting() { problem.optimum = Vec(1.0, 0.0, -0.5); }
  /// The closed-form ∇J at the target ρ: (∂J/∂η, ∂J/∂τ).
  Eigen::Matrix<double, 2 * P, 1> true_gradient() const {
    Eigen::Matrix<double, 2 * P, 1> g;
    g << problem.grad_mean(target_mean), QuadraticProblem<double, P>::grad_stddev(target_stddev);
    return g;
  }
};

constexpr int kRepetitions = 4000;

/// N = 5 independent (not mirrored) draws per update, the last `window`
/// reused, τ₀ = initial_stddev.
PgpeConfig<double> five_per_update(std::uint32_t window, double initial_stddev) {
  PgpeConfig<double> c;
  c.samples_per_update = 5;
  c.symmetric_sampling = false;
  c.reuse_window = window;
  c.initial_stddev = initial_stddev;
  return c;
}

/// R(θ) = −‖θ − θ*‖² (quadratic_problem.hpp).
QuadraticProblem<double, P> quadratic_with_optimum(const Vec& theta_star) {
  QuadraticProblem<double, P> q;
  q.optimum = theta_star;
  return q;
}

/// `n` rollouts, each a fresh draw θ whose return is objective(θ).
template <typename Objective>
void record_rollouts(Learner& learner, int n, const Objective& objective) {
  for (int k = 0; k < n; ++k) {
    Vec theta;
    REQUIRE(learner.draw(theta) == Status::kOk);
    REQUIRE(learner.record_return(objective(theta)) == Status::kOk);
  }
}

PgpeConfig<double> off_policy_config(std::uint32_t window, Baseline baseline) {
  PgpeConfig<double> c;
  c.samples_per_update = window;  // the whole window is drawn under rho'
  c.reuse_window = window;
  c.initial_stddev = 0.5;
  c.min_stddev = 1e-3;
  c.baseline = baseline;
  c.weighting = Weighting::kPlain;  // the paper's estimator, whose unbiasedness is tested
  c.step_rule = StepRule::kFixed;
  return c;
}

/// Draws `window` rollouts under rho', then moves the learner to rho (so
/// every sample is off-policy) and returns the estimate.
void off_policy_estimate(Learner& learner, const Setting& s, std::uint32_t window, Baseline baseline,
                         std::uint64_t seed, Vec& g_mean, Vec& g_stddev) {
  REQUIRE(learner.configure(off_policy_config(window, baseline), s.behaviour_mean, seed) == Status::kOk);
  REQUIRE(learner.set_distribution(s.behaviour_mean, s.behaviour_stddev) == Status::kOk);
  record_rollouts(learner, static_cast<int>(window), s.problem);
  REQUIRE(learner.set_distribution(s.target_mean, s.target_stddev) == Status::kOk);
  REQUIRE(learner.gradient(g_mean, g_stddev) == Status::kOk);
}

struct Moments {
  Eigen::Matrix<double, 2 * P, 1> sum = Eigen::Matrix<double, 2 * P, 1>::Zero();
  Eigen::Matrix<double, 2 * P, 1> sum2 = Eigen::Matrix<double, 2 * P, 1>::Zero();
  int n = 0;
  void add(const Vec& a, const Vec& b) {
    Eigen::Matrix<double, 2 * P, 1> x;
    x << a, b;
    sum += x;
    sum2 += x.cwiseProduct(x);
    ++n;
  }
  Eigen::Matrix<double, 2 * P, 1> mean() const { return sum / n; }
  Eigen::Matrix<double, 2 * P, 1> variance() const {
    return (sum2 / n - mean().cwiseProduct(mean())) * (static_cast<double>(n) / (n - 1));
  }
};

/// Moments of the off-policy estimate over kRepetitions independent data
/// sets; `on_policy_formula` recomputes it with the weights forced to 1.
template <typename M>
M off_policy_moments(const Setting& s, bool on_policy_formula) {
  Learner learner;
  M m;
  for (int rep = 0; rep < kRepetitions; ++rep) {
    Vec gm, gs;
    off_policy_estimate(learner, s, 10, Baseline::kZero, static_cast<std::uint64_t>(rep) + 1U, gm, gs);
    if (on_policy_formula) {
      PgpeConfig<double> c = learner.config();
      c.estimator = Estimator::kOnPolicy;
      REQUIRE(learner.set_options(c) == Status::kOk);
      REQUIRE(learner.gradient(gm, gs) == Status::kOk);
    }
    m.add(gm, gs);
  }
  return m;
}

}  // namespace

TEST_CASE("the IW-PGPE gradient from off-policy samples is unbiased for the closed-form gradient") {
  const Setting s;
  const Eigen::Matrix<double, 2 * P, 1> truth = s.true_gradient();
  const Moments m = off_policy_moments<Moments>(s, false);
  // Tolerance from the sample variance: 4.5 standard errors per component
  // (two-sided, six components: false-alarm probability < 5e-5).
  const Eigen::Matrix<double, 2 * P, 1> standard_error = (m.variance() / kRepetitions).cwiseSqrt();
  for (int i = 0; i < 2 * P; ++i) {
    INFO("component " << i << ": mean " << m.mean()(i) << " truth " << truth(i) << " se " << standard_error(i));
    CHECK(std::fabs(m.mean()(i) - truth(i)) <= 4.5 * standard_error(i));
  }
}

TEST_CASE("without importance weights the reused samples give a biased gradient") {
  // The same data, weights forced to 1 (on-policy formula on off-policy
  // samples): the test above must be able to fail.
  const Setting s;
  const Eigen::Matrix<double, 2 * P, 1> truth = s.true_gradient();
  const Moments m = off_policy_moments<Moments>(s, true);
  const Eigen::Matrix<double, 2 * P, 1> standard_error = (m.variance() / kRepetitions).cwiseSqrt();
  int rejected = 0;
  for (int i = 0; i < 2 * P; ++i) {
    if (std::fabs(m.mean()(i) - truth(i)) > 4.5 * standard_error(i)) { ++rejected; }
  }
  CHECK(rejected >= 3);
}

TEST_CASE("the optimal baseline b* gives lower gradient variance than b = 0 and b = mean") {
  Setting s;
  s.problem.offset = 3.0;  // returns far from zero, as the tasks' are
  Learner learner;
  Moments optimal, zero, mean;
  constexpr int kBaselineRepetitions = 3000;
  for (int rep = 0; rep < kBaselineRepetitions; ++rep) {
    Vec gm, gs;
    off_policy_estimate(learner, s, 10, Baseline::kOptimal, static_cast<std::uint64_t>(rep) + 7U, gm, gs);
    optimal.add(gm, gs);
    PgpeConfig<double> c = learner.config();
    c.baseline = Baseline::kZero;
    REQUIRE(learner.set_options(c) == Status::kOk);
    REQUIRE(learner.gradient(gm, gs) == Status::kOk);
    zero.add(gm, gs);
    c.baseline = Baseline::kMean;
    REQUIRE(learner.set_options(c) == Status::kOk);
    REQUIRE(learner.gradient(gm, gs) == Status::kOk);
    mean.add(gm, gs);
  }
  const double v_opt = optimal.variance().sum();
  const double v_zero = zero.variance().sum();
  const double v_mean = mean.variance().sum();
  INFO("total variance: b* " << v_opt << ", b=0 " << v_zero << ", b=mean " << v_mean);
  CHECK(v_opt < v_zero);
  CHECK(v_opt < v_mean);
}

TEST_CASE("with N' = N and identical behaviour IW-PGPE reduces exactly to PGPE") {
  const auto problem = quadratic_with_optimum(Vec(0.7, -0.4, 1.1));
  PgpeConfig<double> c = five_per_update(5, 0.5);
  c.learning_rate = 0.3;
  Learner iw, on_policy;
  c.estimator = Estimator::kImportanceWeighted;
  REQUIRE(iw.configure(c, Vec::Zero(), 3U) == Status::kOk);
  c.estimator = Estimator::kOnPolicy;
  REQUIRE(on_policy.configure(c, Vec::Zero(), 3U) == Status::kOk);
  for (int update = 0; update < 30; ++update) {
    for (int n = 0; n < 5; ++n) {
      Vec a, b;
      REQUIRE(iw.draw(a) == Status::kOk);
      REQUIRE(on_policy.draw(b) == Status::kOk);
      REQUIRE(a == b);
      REQUIRE(iw.record_return(problem(a)) == Status::kOk);
      REQUIRE(on_policy.record_return(problem(b)) == Status::kOk);
    }
    REQUIRE(iw.update() == Status::kOk);
    REQUIRE(on_policy.update() == Status::kOk);
    REQUIRE(iw.mean() == on_policy.mean());      // bit-identical
    REQUIRE(iw.stddev() == on_policy.stddev());
  }
}

TEST_CASE("self-normalised weights make the window's mean weight one") {
  const Setting s;
  Learner learner;
  Vec gm, gs;
  off_policy_estimate(learner, s, 10, Baseline::kZero, 5U, gm, gs);
  PgpeConfig<double> c = learner.config();
  c.weighting = Weighting::kSelfNormalized;
  REQUIRE(learner.set_options(c) == Status::kOk);
  Learner::Report r;
  REQUIRE(learner.gradient(gm, gs, &r) == Status::kOk);
  // Recompute ĝ by hand with w_n / mean(w).
  double lw[10];
  double sum = 0;
  for (int i = 0; i < 10; ++i) {
    const auto& rec = learner.rollouts().at_age(static_cast<std::size_t>(i));
    lw[i] = learner.distribution().log_density(rec.theta) - rec.behaviour_log_density;
    sum += std::exp(lw[i]);
  }
  Vec expect = Vec::Zero();
  for (int i = 0; i < 10; ++i) {
    const auto& rec = learner.rollouts().at_age(static_cast<std::size_t>(i));
    Vec dm, ds;
    learner.distribution().scores(rec.theta, dm, ds);
    expect += (std::exp(lw[i]) / sum) * rec.return_value * dm;
  }
  CHECK((gm - expect).norm() <= 1e-12 * (expect.norm() + 1));
}

TEST_CASE("truncated weights never exceed c times the mean weight") {
  // A target far from the behaviour gives a few huge weights.
  Setting s;
  s.target_mean = Vec(1.2, -0.9, 0.9);
  Learner learner;
  Vec gm, gs;
  off_policy_estimate(learner, s, 16, Baseline::kZero, 9U, gm, gs);
  Vec plain_m = gm;
  PgpeConfig<double> c = learner.config();
  c.weighting = Weighting::kTruncated;
  c.truncation_factor = 2.0;
  REQUIRE(learner.set_options(c) == Status::kOk);
  REQUIRE(learner.gradient(gm, gs) == Status::kOk);
  // By hand: w = min(w, 2 mean(w)).
  double w[16];
  double sum = 0;
  for (int i = 0; i < 16; ++i) {
    const auto& rec = learner.rollouts().at_age(static_cast<std::size_t>(i));
    w[i] = std::exp(learner.distribution().log_density(rec.theta) - rec.behaviour_log_density);
    sum += w[i];
  }
  const double cap = 2.0 * sum / 16;
  Vec expect = Vec::Zero();
  int capped = 0;
  for (int i = 0; i < 16; ++i) {
    const auto& rec = learner.rollouts().at_age(static_cast<std::size_t>(i));
    Vec dm, ds;
    learner.distribution().scores(rec.theta, dm, ds);
    if (w[i] > cap) { ++capped; }
    expect += std::min(w[i], cap) / 16 * rec.return_value * dm;
  }
  REQUIRE(capped >= 1);
  CHECK((gm - expect).norm() <= 1e-12 * (expect.norm() + 1));
  CHECK((gm - plain_m).norm() > 0);
}

TEST_CASE("balance-heuristic weights are bounded by window / newest-generation count") {
  // Three generations of five rollouts each, rho moving between them.
  const auto problem = quadratic_with_optimum(Vec(2.0, -2.0, 1.0));
  PgpeConfig<double> c = five_per_update(15, 0.3);
  c.learning_rate = 0.5;
  c.weighting = Weighting::kBalanceHeuristic;
  Learner learner;
  REQUIRE(learner.configure(c, Vec::Zero(), 21U) == Status::kOk);
  for (int update = 0; update < 4; ++update) {
    record_rollouts(learner, 5, problem);
    Learner::Report r;
    REQUIRE(learner.update(&r) == Status::kOk);
    CHECK(r.window == (update == 0 ? 5U : update == 1 ? 10U : 15U));
    // newest five come from the current rho with count 5 of M: w ≤ M/5
    CHECK(r.max_log_weight <= std::log(static_cast<double>(r.window) / 5.0) + 1e-12);
  }
}

TEST_CASE("balance heuristic without generation storage is refused at configure") {
  PgpeLearner<double, P, 16, 0> learner;  // no generation storage
  PgpeConfig<double> c;
  c.reuse_window = 10;
  c.weighting = Weighting::kBalanceHeuristic;
  CHECK(learner.configure(c, Vec::Zero(), 1U) == Status::kUnsupported);
  CHECK(learner.counters().count(Status::kUnsupported) == 1U);
}

TEST_CASE("the adaptive window shrinks to N when old rollouts carry no weight") {
  const auto problem = quadratic_with_optimum(Vec(1.0, 1.0, 1.0));
  PgpeConfig<double> c = five_per_update(30, 0.2);
  c.window = ReuseWindow::kAdaptiveEss;
  c.min_ess_fraction = 0.9;  // ESS stays 5 with dead weights: M ≤ 5/0.9 keeps only the new five
  Learner learner;
  REQUIRE(learner.configure(c, Vec::Zero(), 4U) == Status::kOk);
  record_rollouts(learner, 5, problem);
  REQUIRE(learner.update() == Status::kOk);
  // Jump far away: the first five rollouts become negligible.
  REQUIRE(learner.set_distribution(Vec(5.0, 5.0, 5.0), Vec::Constant(0.2)) == Status::kOk);
  record_rollouts(learner, 5, problem);
  Learner::Report r;
  REQUIRE(learner.update(&r) == Status::kOk);
  CHECK(r.window == 5U);
  CHECK(r.effective_sample_size == Approx(5.0));
}

TEST_CASE("the adaptive window keeps reusing when the distribution barely moved") {
  PgpeConfig<double> c = five_per_update(20, 0.5);
  c.window = ReuseWindow::kAdaptiveEss;
  Learner learner;
  REQUIRE(learner.configure(c, Vec::Zero(), 4U) == Status::kOk);
  std::uint32_t last_window = 0;
  for (int update = 0; update < 4; ++update) {
    record_rollouts(learner, 5, [](const Vec& theta) { return -1e-6 * theta.squaredNorm(); });
    Learner::Report r;
    REQUIRE(learner.update(&r) == Status::kOk);
    last_window = r.window;
  }
  CHECK(last_window == 20U);
}

TEST_CASE("symmetric sampling draws mirrored pairs about the mean") {
  PgpeConfig<double> c;
  c.symmetric_sampling = true;
  c.samples_per_update = 4;
  c.reuse_window = 8;
  Learner learner;
  REQUIRE(learner.configure(c, Vec(1.0, 2.0, 3.0), 8U) == Status::kOk);
  Vec a, b;
  REQUIRE(learner.draw(a) == Status::kOk);
  REQUIRE(learner.record_return(1.0) == Status::kOk);
  REQUIRE(learner.draw(b) == Status::kOk);
  REQUIRE(learner.record_return(2.0) == Status::kOk);
  CHECK(((a + b) / 2 - learner.mean()).norm() < 1e-12);
  // a discarded half breaks the pair: the next draw is a fresh one
  REQUIRE(learner.draw(a) == Status::kOk);
  REQUIRE(learner.discard_pending() == Status::kOk);
  REQUIRE(learner.draw(b) == Status::kOk);
  CHECK(((a + b) / 2 - learner.mean()).norm() > 1e-6);
  c.samples_per_update = 5;
  CHECK(Learner::validate(c) == Status::kInvalidConfig);  // pairs need an even N
}

// ---- the balance heuristic's cheaper update against the direct formula ----
// The update takes the mixture's exponentials with detail::exp_nonpositive
// (float) and skips terms below kMixtureFloor, and b*'s ‖∇log p‖² from the
// density table's pass over θ: the direct formula — every (row, generation)
// cell exponentiated in double, b* and the gradient from the scores — must
// give the same weights, b* and gradient within float tolerance.

TEST_CASE("exp_nonpositive is within 2 ulp of e^x on [-87, 0] and 0 below") {
  double worst_ulp = 0;
  for (int k = 0; k <= 2000000; ++k) {
    const float x = static_cast<float>(-87.0 * k / 2000000.0);
    const double exact = std::exp(static_cast<double>(x));
    const float got = detail::exp_nonpositive(x);
    const double ulp = std::nextafter(static_cast<float>(exact), 1.0F) - static_cast<float>(exact);
    worst_ulp = std::max(worst_ulp, std::fabs(static_cast<double>(got) - exact) / ulp);
  }
  INFO("worst error " << worst_ulp << " ulp");
  CHECK(worst_ulp <= 2.0);
  CHECK(detail::exp_nonpositive(0.0F) == 1.0F);
  CHECK(detail::exp_nonpositive(-88.0F) == 0.0F);
  CHECK(detail::exp_nonpositive(-std::numeric_limits<float>::infinity()) == 0.0F);
  CHECK(std::isnan(detail::exp_nonpositive(std::numeric_limits<float>::quiet_NaN())));
}

namespace {

template <typename S, int Q>
struct DirectBalanceHeuristic {
  using L = PgpeLearner<S, Q, 32, 16>;
  using V = typename L::Vector;
  struct Gen {
    Eigen::Matrix<double, Q, 1> mean, stddev;
  };
  std::vector<Gen> gens;  // by generation number
  void remember(const L& l) {
    gens.resize(l.generation() + 1U);
    gens[l.generation()] = Gen{l.mean().template cast<double>(), l.stddev().template cast<double>()};
  }
  static double log_density(const Gen& g, const Eigen::Matrix<double, Q, 1>& theta) {
    constexpr double kHalfLogTwoPi = 0.91893853320467274178;
    double s = 0;
    for (int i = 0; i < Q; ++i) {
      const double z = (theta(i) - g.mean(i)) / g.stddev(i);
      s += -0.5 * z * z - std::log(g.stddev(i)) - kHalfLogTwoPi;
    }
    return s;
  }
  /// Checks l.gradient() (b*, ESS, max log weight, ĝ) against the direct formula.
  void check(L& l, double rel_tol) {
    typename L::Report r;
    V gm_lib, gs_lib;
    REQUIRE(l.gradient(gm_lib, gs_lib, &r) == Status::kOk);
    const std::size_t m = r.window;
    REQUIRE(m > 0U);
    const auto& ring = l.rollouts();
    std::vector<double> lw(m), ret(m);
    std::vector<Eigen::Matrix<double, Q, 1>> th(m);
    std::map<std::uint32_t, std::size_t> count;
    for (std::size_t n = 0; n < m; ++n) { ++count[ring.at_age(n).generation]; }
    const Gen& cur = gens[l.generation()];
    double max_lw = -1e300;
    for (std::size_t n = 0; n < m; ++n) {
      th[n] = ring.at_age(n).theta.template cast<double>();
      ret[n] = static_cast<double>(ring.at_age(n).return_value);
      double mixture = 0;  // every cell, no floor: Σ_g (c_g / M) p_g(θ)
      const double ref = log_density(cur, th[n]);
      for (const auto& gc : count) {
        mixture += static_cast<double>(gc.second) / static_cast<double>(m) *
                   std::exp(log_density(gens[gc.first], th[n]) - ref);
      }
      lw[n] = -std::log(mixture);  // log p_cur − log mixture
      max_lw = std::max(max_lw, lw[n]);
    }
    double sw = 0, sw2 = 0, num = 0, den = 0;
    std::vector<double> w(m);
    for (std::size_t n = 0; n < m; ++n) {
      w[n] = std::exp(lw[n] - max_lw);
      sw += w[n];
      sw2 += w[n] * w[n];
      double norm = 0;
      for (int i = 0; i < Q; ++i) {
        const double tau = cur.stddev(i), d = th[n](i) - cur.mean(i);
        const double dm = d / (tau * tau), ds = (d * d / (tau * tau) - 1) / tau;
        norm += dm * dm + ds * ds;
      }
      num += w[n] * w[n] * norm * ret[n];
      den += w[n] * w[n] * norm;
    }
    const double b = num / den;
    Eigen::Matrix<double, Q, 1> gm = Eigen::Matrix<double, Q, 1>::Zero(), gs = gm;
    for (std::size_t n = 0; n < m; ++n) {
      for (int i = 0; i < Q; ++i) {
        const double tau = cur.stddev(i), d = th[n](i) - cur.mean(i);
        gm(i) += (ret[n] - b) * w[n] * d / (tau * tau);
        gs(i) += (ret[n] - b) * w[n] * (d * d / (tau * tau) - 1) / tau;
      }
    }
    const double scale = std::exp(max_lw) / static_cast<double>(m);
    gm *= scale;
    gs *= scale;
    double spread = 0;
    for (std::size_t n = 0; n < m; ++n) { spread = std::max(spread, std::fabs(ret[n] - b)); }
    INFO("window " << m << " generation " << l.generation());
    CHECK(static_cast<double>(r.max_log_weight) == Approx(max_lw).margin(rel_tol * 10));
    CHECK(static_cast<double>(r.effective_sample_size) == Approx(sw * sw / sw2).epsilon(rel_tol));
    CHECK(std::fabs(static_cast<double>(r.baseline) - b) <= rel_tol * (std::fabs(b) + spread));
    Eigen::Matrix<double, 2 * Q, 1> g_direct, g_lib;
    g_direct << gm, gs;
    g_lib << gm_lib.template cast<double>(), gs_lib.template cast<double>();
    CHECK((g_lib - g_direct).norm() <= rel_tol * 10 * g_direct.norm());
  }
};

/// Runs `updates` updates of the default learner (balance heuristic, b*)
/// on random returns, a jump of ρ every `jump_every` updates (far cells:
/// the mixture's floor skips them), checking against the direct formula
/// before each update.
template <typename S, int Q>
void check_against_direct(std::uint64_t seed, int updates, int jump_every, double rel_tol) {
  using D = DirectBalanceHeuristic<S, Q>;
  typename D::L l;
  D direct;
  Pcg32 rng(seed + 1000U);
  NormalSampler<S> normal{Pcg32(seed + 2000U)};
  REQUIRE(l.configure(D::L::default_config(), D::V::Zero(), seed) == Status::kOk);
  direct.remember(l);
  for (int u = 0; u < updates; ++u) {
    if (jump_every > 0 && u % jump_every == jump_every - 1) {
      typename D::V mean = l.mean(), stddev = l.stddev();
      for (int i = 0; i < Q; ++i) {
        mean(i) += static_cast<S>(3) * stddev(i) * normal.next();
        stddev(i) *= static_cast<S>(0.7);
      }
      REQUIRE(l.set_distribution(mean, stddev) == Status::kOk);
      direct.remember(l);
    }
    while (!l.update_due()) {
      typename D::V theta;
      REQUIRE(l.draw(theta) == Status::kOk);
      REQUIRE(l.record_return(static_cast<S>(10) * rng.uniform_closed_open<S>() - theta.squaredNorm()) == Status::kOk);
    }
    direct.check(l, rel_tol);
    const Status s = l.update();
    REQUIRE((s == Status::kOk || s == Status::kDegenerateUpdate));
    direct.remember(l);
  }
}

}  // namespace

TEST_CASE("the balance heuristic's weights, b* and gradient equal the direct formula within float tolerance") {
  // float, the M4F's shape (P = 55, window 32, 16 generations): the
  // mixture's exp_nonpositive and floor, b*'s norms from the table.
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    INFO("float seed " << seed);
    check_against_direct<float, 55>(seed, 40, 7, 2e-4);
  }
  // double: the same code with std::exp; the floor and the norms' other
  // rounding order stay within 1e-9.
  for (std::uint64_t seed : {4U, 5U}) {
    INFO("double seed " << seed);
    check_against_direct<double, 55>(seed, 40, 7, 1e-9);
  }
}
