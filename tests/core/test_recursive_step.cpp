// The recursive natural step (PgpeConfig::inner_steps), the step-size path,
// the ESS-scaled rate, and the balance heuristic's incremental density table:
// K = 1 is the single step bit for bit, the recursive step never leaves its
// bounds, the table gives the mixture a direct computation gives.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/rng.hpp"
#include "../support/pgpe_config_2026_12_17.hpp"

using namespace iwpgpe;

namespace {

constexpr int P = 6;
using Learner = PgpeLearner<double, P, 64>;
using Vec = Learner::Vector;

double toy_return(const Vec& t) { return -(t.array() - 1.0).square().sum() + 3.0 * t[0]; }

/// The library default as it was before the recursive step existed
/// (2026-12-17, 261c870), every field spelled out so a change of today's
/// default cannot move this test.
PgpeConfig<double> single_step_config() { return iwpgpe_test::pgpe_config_2026_12_17<double>(); }

[[maybe_unused]] std::uint64_t fnv(const Vec& v, std::uint64_t h) {  // used where the hash is pinned (x86-64)
  for (int i = 0; i < P; ++i) {
    std::uint64_t b = 0;
    const double d = v[i];
    std::memcpy(&b, &d, 8);
    for (int k = 0; k < 8; ++k) {
      h ^= (b >> (8 * k)) & 0xFFU;
      h *= 1099511628211ULL;
    }
  }
  return h;
}

void run_updates(Learner& l, int updates) {
  for (int u = 0; u < updates; ++u) {
    while (!l.update_due()) {
      Vec th;
      REQUIRE(l.draw(th) == Status::kOk);
      REQUIRE(l.record_return(toy_return(th)) == Status::kOk);
    }
    (void)l.update();
  }
}

}  // namespace

TEST_CASE("K = 1 with the new options off is the single natural step of before, bit for bit") {
  // Hashes of η and τ after 30 updates, seed 7, made by the code before the
  // recursive step, the path and the density table (commit 261c870, x86-64,
  // -ffp-contract=off, and — as lib/ builds since 2026-12-23 — with
  // EIGEN_DONT_VECTORIZE, so every sum in index order): balance heuristic,
  // plain, self-normalised, and symmetric pairs with a tight region.
  struct Case {
    Weighting w;
    bool pairs;
    std::uint64_t hash;
    double eta0;
    double tau0;
  };
  const Case cases[] = {
      {Weighting::kBalanceHeuristic, false, 0xc9603281fda505e6ULL, 2.5169732753018463, 0.36602803210543211},
      {Weighting::kPlain, false, 0xb1f3a37f4fcc6ff5ULL, 2.4180125447462859, 0.35678800036161673},
      {Weighting::kSelfNormalized, false, 0x3e4090fd8b29fcd0ULL, 2.4283990499336223, 0.37712051647403616},
      {Weighting::kBalanceHeuristic, true, 0x6804cb095efcc2b9ULL, 2.5498077681684643, 0.36748708846533901},
  };
  for (const Case& k : cases) {
    PgpeConfig<double> c = single_step_config();
    c.weighting = k.w;
    if (k.pairs) {
      c.symmetric_sampling = true;
      c.samples_per_update = 4;
      c.max_kl_step = 0.5;
    }
    static Learner l;
    REQUIRE(l.configure(c, Vec::Zero(), 7U) == Status::kOk);
    run_updates(l, 30);
    REQUIRE(l.generation() == 30U);
#if defined(__x86_64__)
    CHECK(fnv(l.stddev(), fnv(l.mean(), 1469598103934665603ULL)) == k.hash);
#endif
    // Elsewhere libm's exp/log may differ in the last bit: the same numbers
    // to 1e-9 (a different step would differ in the first digits).
    CHECK(l.mean()[0] == Approx(k.eta0).epsilon(1e-9));
    CHECK(l.stddev()[0] == Approx(k.tau0).epsilon(1e-9));
  }
}

TEST_CASE("K = 1 and K > 1 whose inner candidates are all refused give the same step") {
  // An inner-ESS floor above any achievable ESS (1.0 · M only when all
  // weights are equal) refuses every inner step: the update is the first step.
  PgpeConfig<double> one = single_step_config();
  PgpeConfig<double> many = one;
  many.inner_steps = 8;
  many.inner_min_ess_fraction = 1.0;
  static Learner a, b;
  REQUIRE(a.configure(one, Vec::Zero(), 3U) == Status::kOk);
  REQUIRE(b.configure(many, Vec::Zero(), 3U) == Status::kOk);
  for (int u = 0; u < 12; ++u) {
    run_updates(a, 1);
    run_updates(b, 1);
  }
  CHECK(a.mean() == b.mean());
  CHECK(a.stddev() == b.stddev());
}

TEST_CASE("the recursive step stays inside its |Δ log τ| clip, its KL region and its ESS floor") {
  Pcg32 g(11U);
  int inner_taken = 0;
  for (int rep = 0; rep < 12; ++rep) {
    PgpeConfig<double> c = single_step_config();
    c.inner_steps = 2U + g.next_u32() % 7U;
    c.inner_min_ess_fraction = 0.05 + 0.3 * g.uniform_closed_open<double>();
    c.max_kl_step = 0.2 + 5.0 * g.uniform_closed_open<double>();
    c.max_log_stddev_step = 0.05 + 0.29 * g.uniform_closed_open<double>();
    c.learning_rate = 0.3 + 2.0 * g.uniform_closed_open<double>();
    c.stddev_learning_rate = 0.05 + g.uniform_closed_open<double>();
    c.ess_rate_exponent = g.uniform_closed_open<double>();
    c.stddev_path_gain = 0.3 * g.uniform_closed_open<double>();
    c.reuse_window = 10U + g.next_u32() % 50U;
    static Learner l;
    REQUIRE(l.configure(c, Vec::Zero(), 100U + static_cast<std::uint64_t>(rep)) == Status::kOk);
    for (int u = 0; u < 25; ++u) {
      while (!l.update_due()) {
        Vec th;
        REQUIRE(l.draw(th) == Status::kOk);
        REQUIRE(l.record_return(toy_return(th)) == Status::kOk);
      }
      const Vec eta0 = l.mean();
      const Vec tau0 = l.stddev();
      UpdateReport<double> r;
      if (l.update(&r) != Status::kOk) { continue; }
      const Vec ds = (l.stddev().array() / tau0.array()).log().matrix();
      CHECK(ds.cwiseAbs().maxCoeff() <= c.max_log_stddev_step * (1 + 1e-12));
      const double kl2 = 0.5 * (l.mean() - eta0).cwiseQuotient(tau0).squaredNorm() + ds.squaredNorm();
      CHECK(kl2 <= c.max_kl_step * (1 + 1e-9));
      CHECK(r.kl_divergence <= 1.27 * c.max_kl_step);
      CHECK(r.inner_steps >= 1U);
      CHECK(r.inner_steps <= c.inner_steps);
      if (r.inner_steps > 1U) {
        ++inner_taken;
        CHECK(r.final_ess >= c.inner_min_ess_fraction * static_cast<double>(r.window) * (1 - 1e-12));
      }
    }
  }
  CHECK(inner_taken > 20);  // the bounds were tested on steps that were taken
}

TEST_CASE("the step-size path grows τ when successive steps agree and is bounded by the clip") {
  // A linear return: every step points the same way, so ‖s‖/√P → √((2−c)/c).
  PgpeConfig<double> c = single_step_config();
  c.stddev_path_gain = 0.5;
  c.stddev_path_rate = 0.5;
  c.stddev_learning_rate = 1e-3;  // τ moves by the path alone
  static Learner l;
  REQUIRE(l.configure(c, Vec::Zero(), 5U) == Status::kOk);
  UpdateReport<double> r;
  for (int u = 0; u < 15; ++u) {
    while (!l.update_due()) {
      Vec th;
      REQUIRE(l.draw(th) == Status::kOk);
      REQUIRE(l.record_return(th.sum()) == Status::kOk);
    }
    const Vec tau0 = l.stddev();
    REQUIRE(l.update(&r) == Status::kOk);
    CHECK(((l.stddev().array() / tau0.array()).log().abs() <= c.max_log_stddev_step * (1 + 1e-12)).all());
  }
  CHECK(r.path_length > 1.2);
  CHECK(r.step_cosine > 0.5);
  CHECK(l.stddev().minCoeff() > 2 * c.initial_stddev);
}

TEST_CASE("the ESS-scaled rate multiplies the step by (ESS/N)^β") {
  PgpeConfig<double> c = single_step_config();
  c.max_kl_step = 1e3;  // no region: the step is the rate times the direction
  c.ess_rate_exponent = 1;
  static Learner l;
  REQUIRE(l.configure(c, Vec::Zero(), 9U) == Status::kOk);
  run_updates(l, 8);
  UpdateReport<double> r;
  while (!l.update_due()) {
    Vec th;
    REQUIRE(l.draw(th) == Status::kOk);
    REQUIRE(l.record_return(toy_return(th)) == Status::kOk);
  }
  REQUIRE(l.update(&r) == Status::kOk);
  CHECK(r.rate_factor == Approx(r.effective_sample_size / 5.0).epsilon(1e-12));
  CHECK(r.rate_factor > 1);
}

TEST_CASE("the density table gives the balance heuristic's mixture of a direct computation") {
  // The learner's gradient() with the balance heuristic against the same
  // estimator computed here from the window and the recorded ρ of every
  // generation: across ring wrap-around, generation eviction, a widened
  // window (set_options) and a checkpoint load.
  PgpeConfig<double> c = single_step_config();
  c.reuse_window = 20;
  c.baseline = Baseline::kZero;
  static Learner l;
  REQUIRE(l.configure(c, Vec::Zero(), 21U) == Status::kOk);
  std::vector<Vec> means{l.mean()}, stddevs{l.stddev()};
  const auto update_and_remember = [&](int n) {
    for (int u = 0; u < n; ++u) {
      run_updates(l, 1);
      if (l.generation() + 1U > means.size()) {
        means.push_back(l.mean());
        stddevs.push_back(l.stddev());
      }
    }
  };
  const auto check_against_direct = [&]() {
    while (!l.update_due()) {
      Vec th;
      REQUIRE(l.draw(th) == Status::kOk);
      REQUIRE(l.record_return(toy_return(th)) == Status::kOk);
    }
    Vec gm, gs;
    REQUIRE(l.gradient(gm, gs) == Status::kOk);
    // Direct: window M = min(N', ring), generations counted in it.
    const std::size_t m = std::min<std::size_t>(l.config().reuse_window, l.rollouts().size());
    std::vector<std::pair<std::uint32_t, int>> runs;
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint32_t g = l.rollouts().at_age(i).generation;
      if (runs.empty() || runs.back().first != g) { runs.push_back({g, 0}); }
      ++runs.back().second;
    }
    DiagonalGaussian<double, P> target{l.mean(), l.stddev()};
    Vec dm = Vec::Zero(), ds = Vec::Zero();
    for (std::size_t i = 0; i < m; ++i) {
      const auto& rec = l.rollouts().at_age(i);
      double mix = 0;
      for (const auto& run : runs) {
        DiagonalGaussian<double, P> b{means[run.first], stddevs[run.first]};
        mix += static_cast<double>(run.second) / static_cast<double>(m) * std::exp(b.log_density(rec.theta));
      }
      const double w = std::exp(target.log_density(rec.theta)) / mix;
      Vec sm, ss;
      target.scores(rec.theta, sm, ss);
      dm += w * rec.return_value * sm;
      ds += w * rec.return_value * ss;
    }
    dm /= static_cast<double>(m);
    ds /= static_cast<double>(m);
    CHECK((gm - dm).norm() <= 1e-9 * (1 + dm.norm()));
    CHECK((gs - ds).norm() <= 1e-9 * (1 + ds.norm()));
  };
  update_and_remember(3);
  check_against_direct();
  update_and_remember(25);  // ring (64) wrapped, 16 generations evicted and reused
  check_against_direct();
  PgpeConfig<double> wide = c;
  wide.reuse_window = 60;  // rows reach generations they were never filled for
  REQUIRE(l.set_options(wide) == Status::kOk);
  check_against_direct();
  // A loaded learner rebuilds its table.
  std::vector<std::uint8_t> blob(Learner::kCheckpointBytes);
  update_and_remember(1);
  REQUIRE(l.save(blob.data(), blob.size()) == Status::kOk);
  static Learner loaded;
  REQUIRE(loaded.load(blob.data(), blob.size()) == Status::kOk);
  REQUIRE(l.load(blob.data(), blob.size()) == Status::kOk);
  check_against_direct();
}

TEST_CASE("the new options are range-checked and refused without changing anything") {
  static Learner l;
  REQUIRE(l.configure(single_step_config(), Vec::Zero(), 1U) == Status::kOk);
  const Vec mean = l.mean();
  const auto refused = [&](auto edit) {
    PgpeConfig<double> c = single_step_config();
    edit(c);
    return Learner::validate(c) == Status::kInvalidConfig && l.configure(c, Vec::Ones(), 2U) == Status::kInvalidConfig &&
           l.mean() == mean;
  };
  CHECK(refused([](auto& c) { c.inner_steps = 0; }));
  CHECK(refused([](auto& c) { c.inner_steps = 17; }));
  CHECK(refused([](auto& c) { c.max_backtracks = 17; }));
  CHECK(refused([](auto& c) { c.inner_min_ess_fraction = 0; }));
  CHECK(refused([](auto& c) { c.inner_min_ess_fraction = 1.5; }));
  CHECK(refused([](auto& c) { c.ess_rate_exponent = -0.1; }));
  CHECK(refused([](auto& c) { c.ess_rate_exponent = 2.5; }));
  CHECK(refused([](auto& c) { c.ess_rate_exponent = std::nan(""); }));
  CHECK(refused([](auto& c) { c.stddev_path_rate = 0; }));
  CHECK(refused([](auto& c) { c.stddev_path_gain = 1.5; }));
  CHECK(refused([](auto& c) { c.initial_stddev_position = 0; }));
  CHECK(refused([](auto& c) { c.initial_stddev_velocity = HUGE_VAL; }));
  CHECK(refused([](auto& c) { c.initial_stddev_bias = -1; }));
}

TEST_CASE("a per-parameter τ₀ is used as given, and a non-finite or out-of-range one is refused") {
  static Learner l;
  const PgpeConfig<double> c = single_step_config();
  Vec tau0;
  tau0 << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  REQUIRE(l.configure(c, Vec::Zero(), tau0, 4U) == Status::kOk);
  CHECK(l.stddev() == tau0);
  Vec bad = tau0;
  bad[2] = std::nan("");
  CHECK(l.configure(c, Vec::Ones(), bad, 4U) == Status::kNonFiniteInput);
  bad[2] = 0;  // below min_stddev
  CHECK(l.configure(c, Vec::Ones(), bad, 4U) == Status::kOutOfRange);
  bad[2] = 100;  // above max_stddev
  CHECK(l.configure(c, Vec::Ones(), bad, 4U) == Status::kOutOfRange);
  CHECK(l.stddev() == tau0);
  CHECK(l.mean() == Vec::Zero());
}
