// iwpgpe/diagonal_gaussian.hpp — the PGPE search distribution
// p(θ | ρ) = Π_i N(θ_i | η_i, τ_i²), ρ = (η, τ), with its log-density and
// its scores (gradients of log p with respect to η and τ). Everything is
// computed in log space so that densities of far-away samples never
// underflow before the importance weight is formed.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "iwpgpe/detail/exp_nonpositive.hpp"
#include "iwpgpe/rng.hpp"

namespace iwpgpe {

template <typename Scalar, int P>
struct DiagonalGaussian {
  static_assert(P > 0, "the distribution needs at least one parameter");
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");
  using Vector = Eigen::Matrix<Scalar, P, 1>;

  Vector mean;    ///< η, in the units of θ
  Vector stddev;  ///< τ > 0, in the units of θ

  /// θ = η + τ ⊙ z, z ~ N(0, I). Cannot fail. O(P), P normal deviates.
  // cppcheck-suppress constParameter ; theta is written (Eigen's operator() returns a reference)
  void sample(NormalSampler<Scalar>& normal, Vector& theta) const noexcept {
    for (int i = 0; i < P; ++i) { theta(i) = mean(i) + stddev(i) * normal.next(); }
  }

  /// Fills `z` with P standard normal deviates; θ = η ± τ ⊙ z is then a
  /// symmetric pair (Sehnke et al. 2010). Cannot fail. O(P).
  // cppcheck-suppress constParameter ; z is written (Eigen's operator() returns a reference)
  static void sample_standard(NormalSampler<Scalar>& normal, Vector& z) noexcept {
    for (int i = 0; i < P; ++i) { z(i) = normal.next(); }
  }

  /// Σ_i log τ_i + (P/2) log 2π: the part of −log p that does not depend on θ.
  /// Precondition: τ > 0. Cannot fail. O(P); P logarithms in double, one in float.
  /// float: Σ log τ_i as one logarithm of their product
  /// (detail::LogOfProduct: the M4F's logf is ≈ 70 instructions), a few
  /// 10⁻⁷ from the sum of logarithms; double: the sum.
  Scalar log_normaliser() const noexcept {
    constexpr Scalar kHalfLogTwoPi = static_cast<Scalar>(0.91893853320467274178032973640562);
    Scalar log_det = 0;
    if constexpr (sizeof(Scalar) == sizeof(float)) {
      detail::LogOfProduct product;
      for (int i = 0; i < P; ++i) { product.add(stddev(i)); }
      log_det = product.value();
    } else {
      for (int i = 0; i < P; ++i) { log_det += std::log(stddev(i)); }
    }
    return log_det + static_cast<Scalar>(P) * kHalfLogTwoPi;
  }

  /// log p(θ | ρ) = −½ Σ ((θ_i−η_i)/τ_i)² − log_normaliser(), with the
  /// normaliser passed in (it changes only when ρ does). Cannot fail; −Inf or
  /// NaN only for non-finite θ. O(P), no transcendental functions.
  Scalar log_density(const Vector& theta, Scalar log_normaliser_value) const noexcept {
    return log_density(theta.data(), log_normaliser_value);
  }
  /// The same on P contiguous scalars (a ring record's θ; the estimator's
  /// window keeps pointers to them). Cannot fail. O(P).
  /// The sum runs in index order, four coordinates a turn (the same bits
  /// as one at a time: unrolled by hand, which -Os does not do, for a
  /// quarter fewer instructions on the Cortex-M4F).
  Scalar log_density(const Scalar* theta, Scalar log_normaliser_value) const noexcept {
    const Scalar* eta = mean.data();
    const Scalar* tau = stddev.data();
    Scalar quadratic = 0;
    int i = 0;
    for (; i + 4 <= P; i += 4, theta += 4, eta += 4, tau += 4) {
      const Scalar z0 = (theta[0] - eta[0]) / tau[0];
      quadratic += z0 * z0;
      const Scalar z1 = (theta[1] - eta[1]) / tau[1];
      quadratic += z1 * z1;
      const Scalar z2 = (theta[2] - eta[2]) / tau[2];
      quadratic += z2 * z2;
      const Scalar z3 = (theta[3] - eta[3]) / tau[3];
      quadratic += z3 * z3;
    }
    for (; i < P; ++i, ++theta, ++eta, ++tau) {
      const Scalar z = (theta[0] - eta[0]) / tau[0];
      quadratic += z * z;
    }
    return static_cast<Scalar>(-0.5) * quadratic - log_normaliser_value;
  }

  /// log p(θ | ρ). Cannot fail (see above). O(P), P logarithms.
  Scalar log_density(const Vector& theta) const noexcept {
    return log_density(theta, log_normaliser());
  }

  /// The scores of one coordinate from diff = θ_i − η_i and inv_tau = 1/τ_i:
  /// ∂log p/∂η_i = diff/τ_i², ∂log p/∂τ_i = (diff²/τ_i² − 1)/τ_i. The one
  /// place these formulas are written: scores(), score_norm_squared() and the
  /// estimator's gradient (detail/pgpe_estimator.hpp, which loops over the
  /// window per coordinate) all call it, so they agree to the bit. O(1).
  static void coordinate_scores(Scalar diff, Scalar inv_tau, Scalar& d_mean, Scalar& d_stddev) noexcept {
    coordinate_scores(diff, inv_tau, inv_tau * inv_tau, d_mean, d_stddev);
  }
  /// The same with inv_tau2 = inv_tau · inv_tau given (a loop over the
  /// window hoists it): the same bits. O(1).
  static void coordinate_scores(Scalar diff, Scalar inv_tau, Scalar inv_tau2, Scalar& d_mean,
                                Scalar& d_stddev) noexcept {
    d_mean = diff * inv_tau2;
    d_stddev = (diff * diff * inv_tau2 - static_cast<Scalar>(1)) * inv_tau;
  }

  /// Scores at θ: ∂log p/∂η_i = (θ_i−η_i)/τ_i², ∂log p/∂τ_i = ((θ_i−η_i)²−τ_i²)/τ_i³.
  /// Cannot fail. O(P), no transcendental functions.
  void scores(const Vector& theta, Vector& d_mean, Vector& d_stddev) const noexcept {
    for (int i = 0; i < P; ++i) {
      coordinate_scores(theta(i) - mean(i), static_cast<Scalar>(1) / stddev(i), d_mean(i), d_stddev(i));
    }
  }

  /// ‖∇ρ log p(θ|ρ)‖² = Σ_i (∂η_i)² + (∂τ_i)², without storing the scores.
  /// Cannot fail. O(P).
  Scalar score_norm_squared(const Vector& theta) const noexcept { return score_norm_squared(theta.data()); }
  /// The same on P contiguous scalars. Cannot fail. O(P).
  Scalar score_norm_squared(const Scalar* theta) const noexcept {
    Scalar sum = 0;
    for (int i = 0; i < P; ++i) {
      Scalar d_eta = 0;
      Scalar d_tau = 0;
      coordinate_scores(theta[i] - mean(i), static_cast<Scalar>(1) / stddev(i), d_eta, d_tau);
      sum += d_eta * d_eta + d_tau * d_tau;
    }
    return sum;
  }
};

}  // namespace iwpgpe
