// iwpgpe/finite.hpp: all_finite() answers as Eigen's allFinite() does, and
// finite_double() as std::isfinite, for every class of value.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "iwpgpe/finite.hpp"

TEMPLATE_TEST_CASE("all_finite agrees with allFinite on every class of value in every position", "", float,
                   double) {
  using V = Eigen::Matrix<TestType, 5, 1>;
  using L = std::numeric_limits<TestType>;
  const TestType values[] = {0,          -0.0,        1,         L::max(),     L::lowest(), L::min(),
                             L::denorm_min(), L::infinity(), -L::infinity(), L::quiet_NaN(), -L::quiet_NaN()};
  for (TestType v : values) {
    for (int i = 0; i < 5; ++i) {
      V x = V::Constant(TestType(0.5));
      x[i] = v;
      CHECK(iwpgpe::all_finite(x) == x.allFinite());
      CHECK(iwpgpe::all_finite(x) == std::isfinite(v));
    }
  }
  Eigen::Matrix<TestType, 3, 2> m = Eigen::Matrix<TestType, 3, 2>::Ones();
  CHECK(iwpgpe::all_finite(m));
  m(2, 1) = L::infinity();
  CHECK_FALSE(iwpgpe::all_finite(m));
}

TEST_CASE("finite_double is std::isfinite by the exponent bits") {
  using L = std::numeric_limits<double>;
  for (double v : {0.0, -0.0, 1.0, 1e300, -1e300, L::max(), L::lowest(), L::min(), L::denorm_min(), L::infinity(),
                   -L::infinity(), L::quiet_NaN(), -L::quiet_NaN(), L::signaling_NaN()}) {
    CHECK(iwpgpe::finite_double(v) == std::isfinite(v));
  }
}
