// iwpgpe/control/clamp.hpp — NaN-proof clamps for the controller's outputs.
// Eigen's cwiseMin/cwiseMax pass a NaN through (std::min/max semantics);
// these do not: every result is inside its bounds whatever the input, and a
// NaN is replaced by a given fallback and reported.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace iwpgpe::control {

/// What a clamp did.
struct ClampResult {
  bool limited = false;  ///< some component was outside its bounds
  bool non_finite = false;  ///< some component was NaN (replaced by the fallback)
  ClampResult& operator|=(const ClampResult& o) noexcept {
    limited = limited || o.limited;
    non_finite = non_finite || o.non_finite;
    return *this;
  }
};

/// x ← clamp(x, lo, hi); a NaN x ← fallback (which must lie in [lo, hi]);
/// ±Inf saturates; what it did goes into `r`. Requires lo ≤ hi. The one
/// clamp every vector clamp below and the tick's output gate use. O(1).
template <typename Scalar>
inline void clamp_scalar(Scalar& x, Scalar lo, Scalar hi, Scalar fallback, ClampResult& r) noexcept {
  if (x >= lo && x <= hi) { return; }  // also false for NaN
  if (x > hi) {
    x = hi;
    r.limited = true;
  } else if (x < lo) {
    x = lo;
    r.limited = true;
  } else {
    x = fallback;
    r.non_finite = true;
  }
}

/// clamp_scalar(x, −limit, limit, 0, r), the same result, with one
/// comparison for an x inside (|x| ≤ limit is false for NaN as the two
/// bounds' test is). Requires limit ≥ 0. O(1).
template <typename Scalar>
inline void clamp_symmetric(Scalar& x, Scalar limit, ClampResult& r) noexcept {
  if (std::abs(x) <= limit) { return; }  // also false for NaN
  if (x > limit) {
    x = limit;
    r.limited = true;
  } else if (x < -limit) {
    x = -limit;
    r.limited = true;
  } else {
    x = Scalar(0);
    r.non_finite = true;
  }
}

/// x_i ← clamp(x_i, lo_i, hi_i); a NaN x_i ← fallback_i (which must lie in
/// [lo_i, hi_i]); ±Inf saturates. Requires lo ≤ hi. Cannot fail. O(J).
template <typename Scalar, int J>
ClampResult clamp_box(Eigen::Matrix<Scalar, J, 1>& x, const Eigen::Matrix<Scalar, J, 1>& lo,
                      const Eigen::Matrix<Scalar, J, 1>& hi,
                      const Eigen::Matrix<Scalar, J, 1>& fallback) noexcept {
  static_assert(J > 0, "clamp_box: at least one joint");
  ClampResult r;
  Scalar* v = x.data();  // plain storage loops: no Eigen call per coefficient at -Os
  for (int i = 0; i < J; ++i) { clamp_scalar(v[i], lo.data()[i], hi.data()[i], fallback.data()[i], r); }
  return r;
}

/// x_i ← clamp(x_i, −limit_i, limit_i); a NaN x_i ← 0. Requires limit ≥ 0.
/// Cannot fail. O(J).
template <typename Scalar, int J>
ClampResult clamp_abs(Eigen::Matrix<Scalar, J, 1>& x, const Eigen::Matrix<Scalar, J, 1>& limit) noexcept {
  static_assert(J > 0, "clamp_abs: at least one joint");
  ClampResult r;
  Scalar* v = x.data();
  for (int i = 0; i < J; ++i) { clamp_symmetric(v[i], limit.data()[i], r); }
  return r;
}

// The robot's shape (5 joints), compiled once into the iwpgpe::control archive
// (src/control/instantiations.cpp): users of exactly these types link that
// object code instead of instantiating it again.
extern template ClampResult clamp_box<float, 5>(Eigen::Matrix<float, 5, 1>&, const Eigen::Matrix<float, 5, 1>&,
                                               const Eigen::Matrix<float, 5, 1>&,
                                               const Eigen::Matrix<float, 5, 1>&) noexcept;
extern template ClampResult clamp_box<double, 5>(Eigen::Matrix<double, 5, 1>&, const Eigen::Matrix<double, 5, 1>&,
                                                const Eigen::Matrix<double, 5, 1>&,
                                                const Eigen::Matrix<double, 5, 1>&) noexcept;
extern template ClampResult clamp_abs<float, 5>(Eigen::Matrix<float, 5, 1>&,
                                               const Eigen::Matrix<float, 5, 1>&) noexcept;
extern template ClampResult clamp_abs<double, 5>(Eigen::Matrix<double, 5, 1>&,
                                                const Eigen::Matrix<double, 5, 1>&) noexcept;

}  // namespace iwpgpe::control
