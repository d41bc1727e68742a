// Per-feature initial exploration (control/exploration.hpp): τ₀(f, a) =
// s_g · u_a / φ_f from the binding's feature scales and the configured
// joint limits, refused for a zero or non-finite scale, clamped into the
// learner's τ range, and used by configure_learner() and the C ABI.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe_c/iwpgpe.h"

using namespace iwpgpe;
using namespace iwpgpe::control;

namespace {

using RB = ReachingBinding<double>;
using CB = CartPoleBinding<double>;
using JV = Eigen::Matrix<double, 5, 1>;
using ReachingVec = Eigen::Matrix<double, 55, 1>;

struct Limits {
  JV lo = JV(-1.0, -1.0, -0.3, -1.5, 0.0);
  JV hi = JV(1.0, 3.0, 2.5, 1.5, 2.5);
  JV v = JV::Constant(4.8);
};

PgpeConfig<double> scaled(double p, double v, double b) {
  PgpeConfig<double> c;
  c.scale_initial_stddev = true;
  c.initial_stddev_position = p;
  c.initial_stddev_velocity = v;
  c.initial_stddev_bias = b;
  return c;
}

/// A binding whose feature 1 has a scale set by the test.
struct OddBinding {
  using Scalar = double;
  static constexpr int kJoints = 5;
  static constexpr int kFeatures = 3;
  static double odd_scale;
  static FeatureGroup feature_group(int f) { return f == 2 ? FeatureGroup::kBias : FeatureGroup::kPosition; }
  static double feature_scale(int f, const JV&, const JV&, const JV&) { return f == 1 ? odd_scale : 1.0; }
};
double OddBinding::odd_scale = 1.0;

}  // namespace

TEST_CASE("τ₀ of a gain is its group's scale times the action bound over the feature's scale") {
  const Limits k;
  ReachingVec tau0;
  REQUIRE(feature_initial_stddev<RB>(scaled(0.1, 0.2, 0.3), k.lo, k.hi, k.v, tau0) == Status::kOk);
  constexpr int F = RB::kFeatures;
  // Θ(ψ_2, a = 0): joint 2's half-range is 2 rad.
  CHECK(tau0[0 * F + 1] == Approx(0.1 * 4.8 / 2.0));
  // Θ(ψ̇_3, a = 4): the velocity bound over itself.
  CHECK(tau0[4 * F + 5 + 3] == Approx(0.2 * 4.8 / 4.8));
  // Θ(1, a = 2): the bias.
  CHECK(tau0[2 * F + 10] == Approx(0.3 * 4.8));
  // The cart-pole's own features.
  Eigen::Matrix<double, 75, 1> cp;
  REQUIRE(feature_initial_stddev<CB>(scaled(0.1, 0.2, 0.3), k.lo, k.hi, k.v, cp) == Status::kOk);
  constexpr int G = CB::kFeatures;
  CHECK(cp[1 * G + 5] == Approx(0.1 * 4.8 / CB::kCartPositionScale_m));
  CHECK(cp[1 * G + 6] == Approx(0.1 * 4.8 / CB::kPoleAngleScale_rad));
  CHECK(cp[1 * G + 12] == Approx(0.2 * 4.8 / CB::kCartVelocityScale_m_s));
  CHECK(cp[1 * G + 13] == Approx(0.2 * 4.8 / CB::kPoleRateScale_rad_s));
  CHECK(cp[1 * G + 14] == Approx(0.3 * 4.8));
}

TEST_CASE("a zero, negative or non-finite feature scale or action bound is refused and writes nothing") {
  const Limits k;
  Eigen::Matrix<double, 15, 1> tau0 = Eigen::Matrix<double, 15, 1>::Constant(7.0);
  for (const double bad : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
    OddBinding::odd_scale = bad;
    CHECK(feature_initial_stddev<OddBinding>(scaled(0.1, 0.1, 0.1), k.lo, k.hi, k.v, tau0) == Status::kInvalidConfig);
    CHECK(tau0 == Eigen::Matrix<double, 15, 1>::Constant(7.0));
  }
  OddBinding::odd_scale = 1.0;
  JV v = k.v;
  v[3] = std::nan("");
  CHECK(feature_initial_stddev<OddBinding>(scaled(0.1, 0.1, 0.1), k.lo, k.hi, v, tau0) == Status::kInvalidConfig);
  v[3] = 0;
  CHECK(feature_initial_stddev<OddBinding>(scaled(0.1, 0.1, 0.1), k.lo, k.hi, v, tau0) == Status::kInvalidConfig);
  REQUIRE(feature_initial_stddev<OddBinding>(scaled(0.1, 0.1, 0.1), k.lo, k.hi, k.v, tau0) == Status::kOk);
}

TEST_CASE("a feature-scaled τ₀ outside the learner's τ range is clamped into it") {
  const Limits k;
  PgpeConfig<double> c = scaled(1e3, 1e-9, 0.1);
  ReachingVec tau0;
  REQUIRE(feature_initial_stddev<RB>(c, k.lo, k.hi, k.v, tau0) == Status::kOk);
  CHECK(tau0.maxCoeff() == c.max_stddev);
  CHECK(tau0.minCoeff() == c.min_stddev);
}

TEST_CASE("configure_learner applies the feature scales only when asked, and the medians report them") {
  using Ctl = TickController<RB, PgpeLearner<double, 55, 64>>;
  static Ctl ctl;
  auto k = Ctl::default_config();
  REQUIRE(ctl.configure(k) == Status::kOk);
  PgpeConfig<double> c = scaled(0.1, 0.2, 0.3);
  REQUIRE(configure_learner(ctl, c, k, Ctl::Parameters::Zero(), 1U) == Status::kOk);
  ReachingVec expect = ReachingVec::Zero();  // filled below; zeroed for GCC 12's -Wmaybe-uninitialized
  REQUIRE(feature_initial_stddev<RB>(c, k.position_min_rad, k.position_max_rad, k.velocity_max_rad_s, expect) ==
          Status::kOk);
  CHECK(ctl.learner().stddev() == expect);
  const auto med = median_stddev_by_group<RB>(ctl.learner().stddev());
  CHECK(med[static_cast<int>(FeatureGroup::kVelocity)] == Approx(0.2));
  CHECK(med[static_cast<int>(FeatureGroup::kBias)] == Approx(0.3 * k.velocity_max_rad_s[0]));
  c.scale_initial_stddev = false;
  REQUIRE(configure_learner(ctl, c, k, Ctl::Parameters::Zero(), 1U) == Status::kOk);
  CHECK(ctl.learner().stddev() == ReachingVec::Constant(c.initial_stddev));
}

TEST_CASE("the C ABI builds the feature-scaled τ₀ from its own joint limits") {
  static iwpgpe_storage storage;
  iwpgpe_config cfg;
  REQUIRE(iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg) == IWPGPE_OK);
  cfg.scale_initial_stddev = 1;
  cfg.initial_stddev_position = 0.1f;
  cfg.initial_stddev_velocity = 0.2f;
  cfg.initial_stddev_bias = 0.3f;
  iwpgpe_context* ctx = nullptr;
  REQUIRE(iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) == IWPGPE_OK);
  using RF = ReachingBinding<float>;
  Eigen::Matrix<float, 55, 1> expect = Eigen::Matrix<float, 55, 1>::Zero();  // ditto
  Eigen::Matrix<float, 5, 1> lo, hi, v;
  for (int j = 0; j < 5; ++j) {
    lo[j] = cfg.position_min_rad[j];
    hi[j] = cfg.position_max_rad[j];
    v[j] = cfg.velocity_max_rad_s[j];
  }
  PgpeConfig<float> l;
  l.initial_stddev_position = 0.1f;
  l.initial_stddev_velocity = 0.2f;
  l.initial_stddev_bias = 0.3f;
  REQUIRE(feature_initial_stddev<RF>(l, lo, hi, v, expect) == Status::kOk);
  CHECK(iwpgpe_mean_stddev(ctx) == Approx(expect.mean()).epsilon(1e-6));
  cfg.scale_initial_stddev = 2;  // a bool field
  CHECK(iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) == IWPGPE_INVALID_CONFIG);
  cfg.scale_initial_stddev = 1;
  cfg.initial_stddev_bias = 0.0f;
  CHECK(iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) == IWPGPE_INVALID_CONFIG);
}
