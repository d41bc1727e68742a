// The learner as a control loop sees it: draw, record, update — and what
// happens when the inputs are bad.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <new>

#include "iwpgpe/pgpe_learner.hpp"
#include "quadratic_problem.hpp"

using namespace iwpgpe;
using iwpgpe_test::QuadraticProblem;

namespace {

constexpr int P = 10;
using Learner = PgpeLearner<double, P, 32>;
using Vec = Learner::Vector;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

QuadraticProblem<double, P> toy_problem() {
  QuadraticProblem<double, P> p;
  Pcg32 g(11U);
  for (int i = 0; i < P; ++i) { p.optimum(i) = 2 * g.uniform_closed_open<double>() - 1; }
  return p;
}

PgpeConfig<double> toy_config() {
  PgpeConfig<double> c = Learner::default_config();
  c.learning_rate = 0.3;
  c.initial_stddev = 0.5;
  return c;
}

/// Runs rollouts until the next update is due.
template <typename L, typename Problem>
void collect(L& learner, const Problem& problem) {
  while (!learner.update_due()) {
    typename L::Vector theta;
    REQUIRE(learner.draw(theta) == Status::kOk);
    REQUIRE(learner.record_return(problem(theta)) == Status::kOk);
  }
}

/// Byte-wise snapshot of everything the learner has learned.
struct Snapshot {
  Vec mean, stddev;
  std::size_t ring_size;
  double newest_return;
  std::uint32_t generation, new_rollouts;
  explicit Snapshot(const Learner& l)
      : mean(l.mean()), stddev(l.stddev()), ring_size(l.rollouts().size()),
        newest_return(l.rollouts().empty() ? 0.0 : l.rollouts().at_age(0).return_value),
        generation(l.generation()), new_rollouts(l.new_rollouts()) {}
  bool operator==(const Snapshot& o) const {
    return mean == o.mean && stddev == o.stddev && ring_size == o.ring_size &&
           newest_return == o.newest_return && generation == o.generation && new_rollouts == o.new_rollouts;
  }
};

}  // namespace

TEST_CASE("the learner solves a 10-parameter quadratic within 600 rollouts from seed 1") {
  const auto problem = toy_problem();
  Learner learner;
  REQUIRE(learner.configure(toy_config(), Vec::Zero(), 1U) == Status::kOk);
  const double start_error = (learner.mean() - problem.optimum).squaredNorm();
  int rollouts = 0;
  while (rollouts < 600 && (learner.mean() - problem.optimum).squaredNorm() > 1e-2) {
    collect(learner, problem);
    rollouts += 5;
    REQUIRE(learner.update() == Status::kOk);
  }
  INFO("rollouts used: " << rollouts << ", start error " << start_error);
  CHECK((learner.mean() - problem.optimum).squaredNorm() <= 1e-2);
  CHECK(rollouts < 600);
}

TEST_CASE("the same seed gives bit-identical rho after K updates, another seed does not") {
  const auto problem = toy_problem();
  Learner a, b, c;
  REQUIRE(a.configure(toy_config(), Vec::Zero(), 42U) == Status::kOk);
  REQUIRE(b.configure(toy_config(), Vec::Zero(), 42U) == Status::kOk);
  REQUIRE(c.configure(toy_config(), Vec::Zero(), 43U) == Status::kOk);
  for (int k = 0; k < 25; ++k) {
    collect(a, problem);
    collect(b, problem);
    collect(c, problem);
    REQUIRE(a.update() == Status::kOk);
    REQUIRE(b.update() == Status::kOk);
    REQUIRE(c.update() == Status::kOk);
  }
  CHECK(std::memcmp(a.mean().data(), b.mean().data(), sizeof(double) * P) == 0);
  CHECK(std::memcmp(a.stddev().data(), b.stddev().data(), sizeof(double) * P) == 0);
  CHECK(a.mean() != c.mean());
}

namespace {

/// Two learners built in place at addresses that differ by `offset` bytes
/// modulo 64 (a multiple of the learner's alignment), fed the same returns.
template <typename Scalar>
bool same_results_at_two_addresses(std::size_t offset) {
  using Big = PgpeLearner<Scalar, 55, 64>;  // the reaching learner's shape
  alignas(64) static unsigned char storage_a[sizeof(Big) + 64];
  alignas(64) static unsigned char storage_b[sizeof(Big) + 64];
  REQUIRE(offset % alignof(Big) == 0);
  Big* a = new (storage_a) Big;
  Big* b = new (storage_b + offset) Big;
  const auto config = Big::default_config();
  REQUIRE(a->configure(config, Big::Vector::Zero(), 7U) == Status::kOk);
  REQUIRE(b->configure(config, Big::Vector::Zero(), 7U) == Status::kOk);
  const auto r = [](const typename Big::Vector& t) {
    Scalar s = 0;  // an ill-conditioned quadratic, so the steps differ per coordinate
    for (int i = 0; i < 55; ++i) {
      const Scalar d = t(i) - static_cast<Scalar>(0.01) * static_cast<Scalar>(i);
      s -= d * d * static_cast<Scalar>(1 + i % 7);
    }
    return s;
  };
  bool same = true;
  for (int k = 0; k < 120 && same; ++k) {
    for (Big* l : {a, b}) {
      collect(*l, r);
      REQUIRE(l->update() == Status::kOk);
    }
    same = std::memcmp(a->mean().data(), b->mean().data(), sizeof(Scalar) * 55) == 0 &&
           std::memcmp(a->stddev().data(), b->stddev().data(), sizeof(Scalar) * 55) == 0;
  }
  a->~Big();
  b->~Big();
  return same;
}

}  // namespace

TEST_CASE("a learner's results do not depend on its address") {
  // Objects live in caller-provided storage aligned only as their type
  // needs (the C ABI's included): with Eigen's SIMD on, a vectorised sum
  // starts at the first 16-byte-aligned element, so learners 8 bytes apart
  // parted in the last bits after ~50 updates. lib/ builds with
  // EIGEN_DONT_VECTORIZE.
  CHECK(same_results_at_two_addresses<double>(8));
  CHECK(same_results_at_two_addresses<double>(24));
  CHECK(same_results_at_two_addresses<float>(8));
  CHECK(same_results_at_two_addresses<float>(24));
}

TEST_CASE("a NaN or Inf return is rejected, counted, and changes nothing") {
  Learner learner;
  REQUIRE(learner.configure(toy_config(), Vec::Zero(), 2U) == Status::kOk);
  Vec theta;
  REQUIRE(learner.draw(theta) == Status::kOk);
  REQUIRE(learner.record_return(-1.0) == Status::kOk);
  REQUIRE(learner.draw(theta) == Status::kOk);
  const Snapshot before(learner);
  CHECK(learner.record_return(kNaN) == Status::kNonFiniteInput);
  CHECK(learner.record_return(kInf) == Status::kNonFiniteInput);
  CHECK(learner.record_return(-kInf) == Status::kNonFiniteInput);
  CHECK(Snapshot(learner) == before);
  CHECK(learner.counters().count(Status::kNonFiniteInput) == 3U);
  CHECK(learner.has_pending());  // the caller may still record a finite return or discard
  CHECK(learner.discard_pending() == Status::kOk);
}

TEST_CASE("a NaN or Inf theta is rejected, counted, and changes nothing") {
  Learner learner;
  REQUIRE(learner.configure(toy_config(), Vec::Zero(), 2U) == Status::kOk);
  const Snapshot before(learner);
  Vec theta = Vec::Zero();
  theta(3) = kNaN;
  CHECK(learner.record_rollout(theta, 1.0) == Status::kNonFiniteInput);
  theta(3) = kInf;
  CHECK(learner.record_rollout(theta, 1.0) == Status::kNonFiniteInput);
  CHECK(learner.set_distribution(theta, Vec::Constant(0.5)) == Status::kNonFiniteInput);
  CHECK(learner.configure(toy_config(), theta, 3U) == Status::kNonFiniteInput);
  CHECK(Snapshot(learner) == before);
  CHECK(learner.counters().count(Status::kNonFiniteInput) == 4U);
}

TEST_CASE("draw, record and update refuse to run out of order") {
  Learner learner;
  REQUIRE(learner.configure(toy_config(), Vec::Zero(), 2U) == Status::kOk);
  Vec theta, again;
  CHECK(learner.record_return(1.0) == Status::kNoPendingRollout);
  CHECK(learner.discard_pending() == Status::kNoPendingRollout);
  CHECK(learner.update() == Status::kNotReady);
  REQUIRE(learner.draw(theta) == Status::kOk);
  CHECK(learner.draw(again) == Status::kRolloutInProgress);
  CHECK(again == theta);
  REQUIRE(learner.record_return(1.0) == Status::kOk);
  for (std::uint32_t n = 1; n < learner.config().samples_per_update; ++n) {
    REQUIRE(learner.draw(theta) == Status::kOk);
    REQUIRE(learner.record_return(static_cast<double>(n)) == Status::kOk);
  }
  CHECK(learner.draw(theta) == Status::kUpdateDue);
  CHECK(theta == learner.mean());  // the safe answer is the mean policy
}

TEST_CASE("an update whose weights all underflow leaves rho unchanged and says so") {
  PgpeConfig<double> c = toy_config();
  c.samples_per_update = 5;
  c.symmetric_sampling = false;
  c.reuse_window = 5;
  c.step_rule = StepRule::kFixed;
  Learner learner;
  REQUIRE(learner.configure(c, Vec::Zero(), 5U) == Status::kOk);
  collect(learner, toy_problem());
  // Move rho a hundred standard deviations away: every p(θ|ρ)/p(θ|ρ') is 0.
  REQUIRE(learner.set_distribution(Vec::Constant(100.0), Vec::Constant(0.5)) == Status::kOk);
  const Snapshot before(learner);
  Learner::Report report;
  CHECK(learner.update(&report) == Status::kDegenerateUpdate);
  CHECK(report.status == Status::kDegenerateUpdate);
  CHECK(learner.mean() == before.mean);
  CHECK(learner.stddev() == before.stddev);
  CHECK(learner.rollouts().size() == before.ring_size);
  CHECK(learner.counters().count(Status::kDegenerateUpdate) == 1U);
  CHECK_FALSE(learner.update_due());  // it goes on collecting
}

TEST_CASE("an update with a zero gradient (all returns equal) leaves rho unchanged") {
  for (StepRule rule : {StepRule::kFixed, StepRule::kNormalized}) {
    PgpeConfig<double> c = toy_config();
    c.step_rule = rule;
    c.baseline = Baseline::kMean;
    Learner learner;
    REQUIRE(learner.configure(c, Vec::Zero(), 6U) == Status::kOk);
    while (!learner.update_due()) {
      Vec theta;
      REQUIRE(learner.draw(theta) == Status::kOk);
      REQUIRE(learner.record_return(2.5) == Status::kOk);
    }
    const Vec mean = learner.mean();
    const Vec stddev = learner.stddev();
    CHECK(learner.update() == Status::kDegenerateUpdate);
    CHECK(learner.mean() == mean);
    CHECK(learner.stddev() == stddev);
  }
}

TEST_CASE("an overflowing step is refused and rho is kept") {
  PgpeConfig<double> c = toy_config();
  c.step_rule = StepRule::kFixed;
  c.learning_rate = 1e300;
  c.baseline = Baseline::kZero;
  Learner learner;
  REQUIRE(learner.configure(c, Vec::Zero(), 7U) == Status::kOk);
  QuadraticProblem<double, P> huge = toy_problem();
  huge.offset = 1e20;  // ε·R·score ≈ 1e320: beyond double
  collect(learner, huge);
  const Vec mean = learner.mean();
  CHECK(learner.update() == Status::kNonFiniteUpdate);
  CHECK(learner.mean() == mean);
  CHECK(learner.mean().allFinite());
}

TEST_CASE("tau stays inside its configured bounds whatever the gradient says") {
  PgpeConfig<double> c = toy_config();
  c.step_rule = StepRule::kFixed;   // the paper's rule overshoots freely on this scale
  c.learning_rate = 0.1;
  c.min_stddev = 0.05;
  c.max_stddev = 0.8;
  Learner learner;
  REQUIRE(learner.configure(c, Vec::Zero(), 8U) == Status::kOk);
  QuadraticProblem<double, P> steep = toy_problem();
  steep.offset = 1000.0;
  for (int k = 0; k < 20; ++k) {
    collect(learner, steep);
    const Status s = learner.update();
    REQUIRE((s == Status::kOk || s == Status::kNonFiniteUpdate || s == Status::kDegenerateUpdate));
    CHECK(learner.stddev().minCoeff() >= 0.05);
    CHECK(learner.stddev().maxCoeff() <= 0.8);
    CHECK(learner.mean().allFinite());
  }
}

TEST_CASE("max_mean_step bounds |d eta_i| of the additive step rules, and 0 leaves them unbounded") {
  QuadraticProblem<double, P> steep = toy_problem();
  steep.offset = 100.0;  // returns far from 0: large, noisy gradient estimates
  constexpr double kBound_theta = 0.05;
  for (StepRule rule : {StepRule::kFixed, StepRule::kNormalized}) {
    PgpeConfig<double> c = toy_config();
    c.step_rule = rule;
    c.learning_rate = 5.0;  // large: an unbounded step overshoots the bound
    CHECK(c.max_mean_step == 0.0);  // off by default
    // The same seed with 0 and with a bound that never binds: bit-identical
    // runs, so 0 is exactly "unbounded".
    PgpeConfig<double> loose = c;
    loose.max_mean_step = 1e300;
    PgpeConfig<double> bounded = c;
    bounded.max_mean_step = kBound_theta;
    Learner off, never, on;
    REQUIRE(off.configure(c, Vec::Zero(), 12U) == Status::kOk);
    REQUIRE(never.configure(loose, Vec::Zero(), 12U) == Status::kOk);
    REQUIRE(on.configure(bounded, Vec::Zero(), 12U) == Status::kOk);
    double largest_unbounded_theta = 0.0;
    int bound_reached = 0;
    for (int k = 0; k < 10; ++k) {
      collect(off, steep);
      collect(never, steep);
      collect(on, steep);
      const Vec before_off = off.mean();
      const Vec before_on = on.mean();
      REQUIRE(off.update() == Status::kOk);
      REQUIRE(never.update() == Status::kOk);
      REQUIRE(on.update() == Status::kOk);
      CHECK(never.mean() == off.mean());
      CHECK(never.stddev() == off.stddev());
      largest_unbounded_theta = std::max(largest_unbounded_theta, (off.mean() - before_off).cwiseAbs().maxCoeff());
      const double largest_bounded_theta = (on.mean() - before_on).cwiseAbs().maxCoeff();
      CHECK(largest_bounded_theta <= kBound_theta * (1 + 1e-12));  // eta + step rounds
      if (largest_bounded_theta >= kBound_theta * (1 - 1e-12)) { ++bound_reached; }
      CHECK(on.stddev().allFinite());
    }
    CHECK(largest_unbounded_theta > 4 * kBound_theta);  // the bound had something to do
    CHECK(bound_reached > 0);
  }
  // Negative bounds are refused like any other out-of-range field.
  PgpeConfig<double> c = toy_config();
  c.max_mean_step = -1.0;
  Learner learner;
  CHECK(learner.configure(c, Vec::Zero(), 1U) == Status::kInvalidConfig);
}

TEST_CASE("configuration ranges are checked and a refused configure changes nothing") {
  Learner learner;
  REQUIRE(learner.configure(toy_config(), Vec::Constant(0.25), 9U) == Status::kOk);
  const Snapshot before(learner);
  auto refused = [&](PgpeConfig<double> c) {
    CHECK(learner.configure(c, Vec::Zero(), 1U) == Status::kInvalidConfig);
  };
  PgpeConfig<double> c = toy_config();
  c.samples_per_update = 0; refused(c);
  c = toy_config(); c.samples_per_update = 33; refused(c);           // above capacity
  c = toy_config(); c.reuse_window = c.samples_per_update - 1U; refused(c);  // N' < N
  c = toy_config(); c.reuse_window = 33; refused(c);                 // N' > capacity
  c = toy_config(); c.learning_rate = 0; refused(c);
  c = toy_config(); c.learning_rate = kNaN; refused(c);
  c = toy_config(); c.min_stddev = 0; refused(c);
  c = toy_config(); c.initial_stddev = 20; refused(c);               // above max
  c = toy_config(); c.min_ess_fraction = 0; refused(c);
  c = toy_config(); c.truncation_factor = 0.5; refused(c);
  CHECK(Snapshot(learner) == before);
  CHECK(learner.mean() == Vec::Constant(0.25));
}

TEST_CASE("the float learner learns too") {
  using FloatLearner = PgpeLearner<float, P, 32>;
  QuadraticProblem<float, P> problem;
  problem.optimum = toy_problem().optimum.cast<float>();
  PgpeConfig<float> c = FloatLearner::default_config();
  c.learning_rate = 0.3f;
  c.initial_stddev = 0.5f;
  FloatLearner learner;
  REQUIRE(learner.configure(c, FloatLearner::Vector::Zero(), 1U) == Status::kOk);
  const float start = (learner.mean() - problem.optimum).squaredNorm();
  for (int k = 0; k < 100; ++k) {
    collect(learner, problem);
    REQUIRE(learner.update() == Status::kOk);
  }
  CHECK((learner.mean() - problem.optimum).squaredNorm() < 0.01f * start);
}

TEST_CASE("the paper preset is the paper's literal setting over the defaults, field by field") {
  // Written out here, not from the schema's paper table, so that a changed
  // table row fails this test.
  const PgpeConfig<double> p = PgpeConfig<double>::paper();
  const PgpeConfig<double> d{};
  CHECK(p.samples_per_update == 5U);
  CHECK(p.reuse_window == 10U);
  CHECK(p.learning_rate == 0.1);
  CHECK(p.weighting == Weighting::kPlain);
  CHECK(p.step_rule == StepRule::kFixed);
  CHECK(p.window == ReuseWindow::kFixed);
  CHECK(!p.symmetric_sampling);
  CHECK(p.stddev_learning_rate == 0.1);
  CHECK(p.max_log_stddev_step == 0.2);
  CHECK(p.min_update_ess == 1.0);
  CHECK(p.inner_steps == 1U);
  CHECK(p.ess_rate_exponent == 0.0);
  CHECK(p.stddev_path_gain == 0.0);
  CHECK(!p.scale_initial_stddev);
  // every other field is the default's: each row of the schema the paper
  // table does not list (a new row too)
  const auto in_paper_table = [](const char* name) {
#define IWPGPE_PAPER_NAME_(name, ...) #name,
    const char* const listed[] = {IWPGPE_PGPE_PAPER_TABLE(IWPGPE_PAPER_NAME_)};
#undef IWPGPE_PAPER_NAME_
    return std::any_of(std::begin(listed), std::end(listed), [&](const char* l) { return std::strcmp(l, name) == 0; });
  };
  int defaults = 0;
#define IWPGPE_SAME_AS_DEFAULT_(name, ...) \
  if (!in_paper_table(#name)) {            \
    INFO(#name);                           \
    CHECK(p.name == d.name);               \
    ++defaults;                            \
  }
  IWPGPE_PGPE_TABLE(IWPGPE_SAME_AS_DEFAULT_)
#undef IWPGPE_SAME_AS_DEFAULT_
  CHECK(defaults >= 14);  // the 14 rows of ABI 6 outside the paper table, and any later one
  // the float preset rounds the same decimals
  const PgpeConfig<float> f = PgpeConfig<float>::paper();
  CHECK(f.learning_rate == 0.1F);
  CHECK(f.max_log_stddev_step == 0.2F);
  CHECK(f.samples_per_update == 5U);
  static_assert(PgpeConfig<float>::paper().reuse_window == 10U, "paper() stays constexpr");
}
