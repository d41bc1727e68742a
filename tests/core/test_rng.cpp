// The random source: known answers, exact reproducibility, sane moments.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "iwpgpe/rng.hpp"

using iwpgpe::NormalSampler;
using iwpgpe::Pcg32;

TEST_CASE("Pcg32 reproduces the reference pcg32 sequence for seed 42, stream 54") {
  // pcg-c-basic's pcg32-demo: pcg32_srandom_r(&rng, 42u, 54u).
  Pcg32 rng(42U, 54U);
  const std::uint32_t expected[] = {0xa15c02b7U, 0x7b47f409U, 0xba1d3330U,
                                    0x83d2f293U, 0xbfa4784bU, 0xcbed606eU};
  for (std::uint32_t value : expected) { CHECK(rng.next_u32() == value); }
}

TEST_CASE("Pcg32 restored from its raw state resumes the same sequence") {
  Pcg32 a(7U, 3U);
  for (int i = 0; i < 10; ++i) { (void)a.next_u32(); }
  Pcg32 b = Pcg32::from_raw(a.state(), a.increment());
  for (int i = 0; i < 100; ++i) { REQUIRE(a.next_u32() == b.next_u32()); }
}

TEST_CASE("uniforms stay inside their half-open intervals") {
  Pcg32 rng(1U);
  for (int i = 0; i < 100000; ++i) {
    const float f = rng.uniform_open_closed<float>();
    REQUIRE(f > 0.0f);
    REQUIRE(f <= 1.0f);
    const double d = rng.uniform_closed_open<double>();
    REQUIRE(d >= 0.0);
    REQUIRE(d < 1.0);
  }
}

TEMPLATE_TEST_CASE("normal deviates have mean 0 and variance 1 within 5 standard errors", "", float, double) {
  NormalSampler<TestType> normal(Pcg32(2024U));
  constexpr int kDraws = 200000;
  double sum = 0;
  double sum2 = 0;
  double sum4 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double z = static_cast<double>(normal.next());
    REQUIRE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
  }
  const double n = kDraws;
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  // SE of the mean = 1/√n; SE of the variance = √((m4 − 1)/n), m4 estimated.
  CHECK(std::fabs(mean) < 5.0 / std::sqrt(n));
  CHECK(std::fabs(var - 1.0) < 5.0 * std::sqrt((sum4 / n - 1.0) / n));
}

TEST_CASE("the same seed gives bit-identical normal sequences") {
  NormalSampler<double> a(Pcg32(99U));
  NormalSampler<double> b(Pcg32(99U));
  NormalSampler<double> c(Pcg32(100U));
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.next();
    REQUIRE(x == b.next());
    differs = differs || (x != c.next());
  }
  CHECK(differs);
}
