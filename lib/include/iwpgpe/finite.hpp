// iwpgpe/finite.hpp — the finiteness test of the control path.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include <Eigen/Core>

namespace iwpgpe {

/// True when every coefficient of the fixed-size `x` is finite (no NaN, no
/// ±Inf): one std::isfinite per coefficient over the storage. The same
/// answer as Eigen's allFinite(), which evaluates (x − x == x − x) through
/// several out-of-line evaluator calls per coefficient when GCC optimises
/// for size (the Cortex-M firmware). Cannot fail. O(R·C), no memory.
template <typename Scalar, int R, int C, int Options, int MaxR, int MaxC>
bool all_finite(const Eigen::Matrix<Scalar, R, C, Options, MaxR, MaxC>& x) noexcept {
  static_assert(R > 0 && C > 0, "all_finite: fixed, non-empty sizes only");
  const Scalar* p = x.data();
  for (int i = 0; i < R * C; ++i) {
    if (!std::isfinite(p[i])) { return false; }
  }
  return true;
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

}  // namespace iwpgpe
