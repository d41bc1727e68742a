// iwpgpe/finite.hpp — the finiteness test of the control path.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include <Eigen/Core>

#include "iwpgpe/detail/unroll.hpp"

namespace iwpgpe {

/// True when every coefficient of the fixed-size `x` is finite (no NaN, no
/// ±Inf): one std::isfinite per coefficient over the storage. The same
/// answer as Eigen's allFinite(), which evaluates (x − x == x − x) through
/// several out-of-line evaluator calls per coefficient when GCC optimises
/// for size (the Cortex-M firmware). Cannot fail. O(R·C), no memory.
namespace detail {
/// A float's exponent bits plus one unit of them: bit 31 set iff all 8 are
/// set (NaN, ±Inf). O(1).
inline std::uint32_t exponent_carry(const float* x) noexcept {
  std::uint32_t bits = 0;
  std::memcpy(&bits, x, sizeof bits);
  return (bits & 0x7F800000U) + 0x00800000U;
}
}  // namespace detail

/// A float's by its exponent bits, all coefficients at once: the 8
/// exponent bits plus one carry into bit 31 only when all 8 are set
/// (NaN, ±Inf), so bit 31 of the OR over the coefficients says "one is
/// not finite" — four integer instructions a coefficient, no comparison.
template <typename Scalar, int R, int C, int Options, int MaxR, int MaxC>
bool all_finite(const Eigen::Matrix<Scalar, R, C, Options, MaxR, MaxC>& x) noexcept {
  static_assert(R > 0 && C > 0, "all_finite: fixed, non-empty sizes only");
  const Scalar* p = x.data();
  if constexpr (std::is_same<Scalar, float>::value) {
    static_assert(sizeof(float) == 4, "IEEE-754 binary32 float required");
    std::uint32_t any = 0;
    if constexpr (R * C <= 8) {  // a joint or measurement vector: unrolled (the tick's)
      IWPGPE_UNROLL
      for (int i = 0; i < R * C; ++i) { any |= detail::exponent_carry(p + i); }
    } else {
      for (int i = 0; i < R * C; ++i) { any |= detail::exponent_carry(p + i); }
    }
    return (any & 0x80000000U) == 0U;
  } else {
    for (int i = 0; i < R * C; ++i) {
      if (!std::isfinite(p[i])) { return false; }
    }
    return true;
  }
}

/// std::isfinite for a double by its exponent bits (finite unless all 11
/// are set): the same answer without the two soft-float comparisons a
/// single-precision FPU needs for the library call. Cannot fail. O(1).
inline bool finite_double(double x) noexcept {
  static_assert(sizeof(double) == 8, "IEEE-754 binary64 double required");
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  return ((bits >> 52U) & 0x7FFU) != 0x7FFU;
}

/// static_cast<float>(a − b), the same bits, by integer arithmetic when a
/// and b are positive doubles of the same exponent in [2^-74, 2^127): then
/// a − b is exact in double (same binade: the significands' difference,
/// |d| < 2^52 ulps), so the only rounding is the one to float — done here
/// by the unsigned int → float conversion (round to nearest even) of d's
/// top 32 bits with the bits below OR-ed into the last one (which keeps
/// "below, at or above half" intact), then an exact scaling by a power of
/// two (the result a normal float). Otherwise (a binade crossed, negative,
/// zero, subnormal, non-finite) the double subtraction itself. For a
/// single-precision FPU, where `a − b` is a soft-float call (~95
/// instructions on a Cortex-M4F); ~30 here. Cannot fail. O(1).
inline float difference_as_float_by_bits(double a, double b) noexcept {
  static_assert(sizeof(double) == 8 && sizeof(float) == 4, "IEEE-754 binary64 / binary32 required");
  std::uint64_t ia = 0;
  std::uint64_t ib = 0;
  std::memcpy(&ia, &a, sizeof ia);
  std::memcpy(&ib, &b, sizeof ib);
  // The biased exponent with the sign bit above it: in [kLowest, kHighest]
  // only for a positive, normal, finite double in [2^-74, 2^127).
  const auto ea = static_cast<std::uint32_t>(ia >> 52U);
  const auto eb = static_cast<std::uint32_t>(ib >> 52U);
  constexpr std::uint32_t kLowest = 1075U - 126U;  // the ulp 2^(e − 1075) ≥ 2^-126: a normal float
  constexpr std::uint32_t kHighest = 1075U + 74U;  // 2^52 ulps, times the scale below, under 2^128
  if (ea != eb || ea - kLowest > kHighest - kLowest) { return static_cast<float>(a - b); }
  // Same sign and exponent: a − b is d ulps, d the significands' difference.
  const std::uint64_t d = ia - ib;  // modulo 2^64: d's two's complement
  const bool negative = (d >> 63U) != 0U;
  const std::uint64_t m = negative ? ~d + 1U : d;  // |d| < 2^52
  const auto high = static_cast<std::uint32_t>(m >> 32U);
  auto top = static_cast<std::uint32_t>(m);
  std::uint32_t shift = 0;  // m = top · 2^shift, up to the sticky bit
  if (high != 0U) {
    const auto z = static_cast<std::uint32_t>(__builtin_clz(high));  // 12 ≤ z ≤ 31
    shift = 32U - z;
    const std::uint32_t low = top;
    top = (high << z) | (low >> shift) | static_cast<std::uint32_t>((low << z) != 0U);
  }
  const std::uint32_t scale_bits = (ea - 1075U + shift + 127U) << 23U;  // 2^(e − 1075 + shift) as a float
  float scale = 0;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  const float magnitude = static_cast<float>(top) * scale;
  return negative ? -magnitude : magnitude;
}

/// static_cast<Scalar>(a − b): on a single-precision FPU (Cortex-M4F) by
/// difference_as_float_by_bits for a float Scalar, the same bits; elsewhere
/// the double subtraction. Cannot fail. O(1).
template <typename Scalar>
Scalar difference_as(double a, double b) noexcept {
#if defined(__ARM_FP) && ((__ARM_FP & 8) == 0)
  if constexpr (sizeof(Scalar) == sizeof(float)) { return difference_as_float_by_bits(a, b); }
#endif
  return static_cast<Scalar>(a - b);
}

}  // namespace iwpgpe
