// iwpgpe/detail/exp_nonpositive.hpp — e^x for x ≤ 0 without libm in float:
// the balance heuristic's mixture takes one per (row, generation) cell, and
// newlib's expf (with its errno wrapper) was ≈ 70 instructions of the
// Cortex-M4F's whole update each (targets/cortex-m/profile/m4f-update.txt).
// Not a public interface.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace iwpgpe {
namespace detail {

/// e^x for x ∈ [−87, 88] in float, unchecked (exp_nonpositive() and
/// exp_float() check):
/// Cody–Waite range reduction x = k ln 2 + r, |r| ≤ ½ ln 2 (ln 2 in two
/// parts, k·hi exact for |k| ≤ 127), Cephes' degree-5 minimax polynomial for
/// e^r, then 2^k put into the exponent bits; pure arithmetic with
/// -ffp-contract=off, so the same bits on every target (not libm's, which
/// differ between newlib and glibc). Error ≤ 2 ulp of e^x on [−87, 88]
/// (tests/core/test_pgpe_estimator.cpp sweeps it). Outside [−87, 88] the
/// result is meaningless but defined (no undefined behaviour: the exponent
/// comes from the bits, in unsigned arithmetic); NaN gives NaN. O(1), ≈ 25
/// instructions on the M4F, cannot fail.
inline float exp_in_float_range(float x) noexcept {
  constexpr float kLog2e = 1.44269504088896341F;
  constexpr float kRound = 12582912.0F;  // 1.5·2²³: adding it rounds to an integer
  constexpr std::uint32_t kRoundBits = 0x4B400000U;
  constexpr float kLn2Hi = 0.693359375F;  // 9 significant bits: k·hi is exact
  constexpr float kLn2Lo = -2.12194440e-4F;
  const float shifted = x * kLog2e + kRound;
  const float k = shifted - kRound;  // round(x / ln 2) ∈ [−126, 127]
  const float r = (x - k * kLn2Hi) - k * kLn2Lo;
  const float r2 = r * r;
  float p = 1.9875691500e-4F;
  p = p * r + 1.3981999507e-3F;
  p = p * r + 8.3334519073e-3F;
  p = p * r + 4.1665795894e-2F;
  p = p * r + 1.6666665459e-1F;
  p = p * r + 5.0000001201e-1F;
  const float e_r = p * r2 + r + 1.0F;  // e^r ∈ [0.70, 1.42]
  // 2^k: the integer k sits in shifted's low mantissa bits; biased k + 127 ∈ [1, 254].
  std::uint32_t shifted_bits = 0;
  std::memcpy(&shifted_bits, &shifted, sizeof shifted_bits);
  const std::uint32_t bits = (shifted_bits - kRoundBits + 127U) << 23U;
  float scale = 0.0F;
  std::memcpy(&scale, &bits, sizeof scale);
  return e_r * scale;
}

/// e^x for x ≤ 0: float exp_in_float_range() on [−87, 0], 0 below (e^x <
/// 1.7·10⁻³⁸, near FLT_MIN; the callers add it to a sum ≥ 1 or take it as a
/// weight relative to 1), std::exp for x > 0 (outside the contract), NaN
/// for NaN. double: std::exp (the host, where libm is cheap). O(1), cannot fail.
inline float exp_nonpositive(float x) noexcept {
  if (!(x >= -87.0F)) { return x != x ? x : 0.0F; }  // NaN stays NaN
  if (x > 0.0F) { return std::exp(x); }
  return exp_in_float_range(x);
}

inline double exp_nonpositive(double x) noexcept { return std::exp(x); }

/// e^x: float exp_in_float_range() on [−87, 88], std::exp elsewhere (and
/// for NaN); double: std::exp. O(1), cannot fail.
inline float exp_float(float x) noexcept {
  return (x >= -87.0F && x <= 88.0F) ? exp_in_float_range(x) : std::exp(x);
}
inline double exp_float(double x) noexcept { return std::exp(x); }

/// log x for x ≥ 1 (the mixture's sum): float Cephes' logf (x = m·2^e, m ∈
/// [√½, √2), a degree-9 polynomial in m − 1, ln 2 in two parts) with the
/// exponent from the bits, ≤ 2 ulp (the test sweeps [1, 64]); x that is
/// not finite or below 1 (outside the contract), std::log. double:
/// std::log. O(1), ≈ 30 instructions on the M4F, cannot fail.
inline float log_at_least_one(float x) noexcept {
  if (!(x >= 1.0F) || !(x <= 3.0e38F)) { return std::log(x); }
  std::uint32_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  std::int32_t e = static_cast<std::int32_t>((bits >> 23U) & 0xFFU) - 127;  // x = m·2^e, m ∈ [1, 2)
  bits = (bits & 0x007FFFFFU) | 0x3F800000U;
  float m = 0.0F;
  std::memcpy(&m, &bits, sizeof m);
  if (m > 1.41421356237F) {  // m ∈ [√½, √2)
    m *= 0.5F;
    ++e;
  }
  const float f = m - 1.0F;
  const float z = f * f;
  float y = 7.0376836292e-2F;
  y = y * f - 1.1514610310e-1F;
  y = y * f + 1.1676998740e-1F;
  y = y * f - 1.2420140846e-1F;
  y = y * f + 1.4249322787e-1F;
  y = y * f - 1.6668057665e-1F;
  y = y * f + 2.0000714765e-1F;
  y = y * f - 2.4999993993e-1F;
  y = y * f + 3.3333331174e-1F;
  y = y * f * z;
  const float fe = static_cast<float>(e);
  y += -2.12194440e-4F * fe;
  y += -0.5F * z;
  return (f + y) + 0.693359375F * fe;
}
inline double log_at_least_one(double x) noexcept { return std::log(x); }

/// e^x for x ∈ [kMixtureFloor-like floors, 0] (≥ −87 in float): the
/// mixture's terms, already checked against a floor above −87. float:
/// exp_in_float_range(); double: std::exp. O(1), cannot fail.
inline float exp_above_floor(float x) noexcept { return exp_in_float_range(x); }
inline double exp_above_floor(double x) noexcept { return std::exp(x); }

/// Σ log x_i for x_i > 0 as the logarithm of their product, the product
/// kept as a mantissa in [1, 2) times 2^exponent (the exponent moved out
/// of the bits after every factor: exact, so no overflow or underflow for
/// any number of normal factors): one logarithm in all instead of one per
/// term. float only (the M4F's logf is ≈ 70 instructions; double keeps its
/// sums of logarithms bit for bit). Rounding: one float multiply per factor,
/// ≈ √n/2 ulp of the product, i.e. a few 10⁻⁷ absolute in the result for
/// n ≈ 50 — not more than the sum of n rounded logarithms. A zero factor
/// gives −Inf, an infinite or NaN one Inf/NaN, as the sum would; negative
/// factors are outside the contract. add(): O(1), ≈ 8 instructions; value():
/// one logarithm. Cannot fail.
class LogOfProduct {
 public:
  void add(float x) noexcept {
    mantissa_ *= x;
    std::uint32_t bits = 0;
    std::memcpy(&bits, &mantissa_, sizeof bits);
    const std::uint32_t biased = (bits >> 23U) & 0xFFU;
    if (biased == 0U || biased == 0xFFU) { return; }  // zero, subnormal, Inf, NaN: left as they are
    exponent_ += static_cast<std::int32_t>(biased) - 127;
    bits = (bits & 0x807FFFFFU) | 0x3F800000U;
    std::memcpy(&mantissa_, &bits, sizeof bits);
  }
  float value() const noexcept {
    constexpr float kLn2 = 0.693147180559945309F;
    return std::log(mantissa_) + static_cast<float>(exponent_) * kLn2;
  }

 private:
  float mantissa_ = 1.0F;
  std::int32_t exponent_ = 0;
};

}  // namespace detail
}  // namespace iwpgpe
