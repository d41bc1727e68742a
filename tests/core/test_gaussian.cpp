// The search distribution: scores are the derivatives of the log-density.
#include <catch2/catch.hpp>

#include <cmath>

#include "iwpgpe/diagonal_gaussian.hpp"

using iwpgpe::DiagonalGaussian;
using iwpgpe::NormalSampler;
using iwpgpe::Pcg32;

namespace {

template <typename Scalar>
void check_scores_against_central_differences(Scalar h, Scalar relative_tolerance) {
  constexpr int P = 6;
  using D = DiagonalGaussian<Scalar, P>;
  NormalSampler<Scalar> normal(Pcg32(5U));
  for (int trial = 0; trial < 20; ++trial) {
    D d;
    for (int i = 0; i < P; ++i) {
      d.mean(i) = normal.next();
      d.stddev(i) = static_cast<Scalar>(0.5) + std::fabs(normal.next());
    }
    typename D::Vector theta;
    d.sample(normal, theta);
    typename D::Vector d_mean, d_stddev;
    d.scores(theta, d_mean, d_stddev);
    for (int i = 0; i < P; ++i) {
      D plus = d, minus = d;
      plus.mean(i) += h;
      minus.mean(i) -= h;
      const Scalar fd_mean = (plus.log_density(theta) - minus.log_density(theta)) / (2 * h);
      plus = d;
      minus = d;
      plus.stddev(i) += h;
      minus.stddev(i) -= h;
      const Scalar fd_stddev = (plus.log_density(theta) - minus.log_density(theta)) / (2 * h);
      const Scalar scale_m = std::fabs(d_mean(i)) + 1;
      const Scalar scale_s = std::fabs(d_stddev(i)) + 1;
      REQUIRE(std::fabs(d_mean(i) - fd_mean) <= relative_tolerance * scale_m);
      REQUIRE(std::fabs(d_stddev(i) - fd_stddev) <= relative_tolerance * scale_s);
    }
    const Scalar norm2 = d_mean.squaredNorm() + d_stddev.squaredNorm();
    REQUIRE(std::fabs(d.score_norm_squared(theta) - norm2) <= relative_tolerance * (norm2 + 1));
  }
}

}  // namespace

TEST_CASE("scores equal central finite differences of the log-density (double)") {
  check_scores_against_central_differences<double>(1e-6, 1e-6);
}

TEST_CASE("scores equal central finite differences of the log-density (float)") {
  // float: h = 1e-2 balances truncation (h²) and rounding (eps/h) errors.
  check_scores_against_central_differences<float>(1e-2f, 2e-2f);
}

TEST_CASE("the log-density is the normal density's logarithm") {
  DiagonalGaussian<double, 2> d;
  d.mean << 1.0, -2.0;
  d.stddev << 0.5, 2.0;
  DiagonalGaussian<double, 2>::Vector theta(1.5, 0.0);
  const double kPi = 3.14159265358979323846;
  const double p0 = std::exp(-0.5 * 1.0) / (0.5 * std::sqrt(2 * kPi));
  const double p1 = std::exp(-0.5 * 1.0) / (2.0 * std::sqrt(2 * kPi));
  CHECK(d.log_density(theta) == Approx(std::log(p0 * p1)).epsilon(1e-14));
}
