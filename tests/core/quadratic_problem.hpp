// A problem with a closed-form gradient for the estimator tests:
// R(θ) = offset − ‖θ − θ*‖², so for θ ~ N(η, diag τ²)
//   J(ρ) = offset − Σ (η_i − θ*_i)² − Σ τ_i²,
//   ∂J/∂η = −2 (η − θ*),   ∂J/∂τ = −2 τ.
#pragma once

#include <Eigen/Core>

namespace iwpgpe_test {

template <typename Scalar, int P>
struct QuadraticProblem {
  using Vector = Eigen::Matrix<Scalar, P, 1>;
  Vector optimum = Vector::Zero();
  Scalar offset = 0;

  Scalar operator()(const Vector& theta) const { return offset - (theta - optimum).squaredNorm(); }
  Vector grad_mean(const Vector& mean) const { return static_cast<Scalar>(-2) * (mean - optimum); }
  static Vector grad_stddev(const Vector& stddev) { return static_cast<Scalar>(-2) * stddev; }
};

}  // namespace iwpgpe_test
