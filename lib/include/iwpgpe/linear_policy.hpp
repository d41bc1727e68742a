// iwpgpe/linear_policy.hpp — the deterministic linear policy u = Θᵀφ(x).
// θ ∈ R^{F·A} is Θ (F features × A actions) stored column-major:
// θ[a·F + f] = Θ(f, a), i.e. one contiguous block of F weights per action.
#pragma once

#include <Eigen/Core>

namespace iwpgpe {

template <typename Scalar, int F, int A>
struct LinearPolicy {
  static_assert(F > 0 && A > 0, "need at least one feature and one action");
  static constexpr int kFeatures = F;
  static constexpr int kActions = A;
  static constexpr int kParams = F * A;
  using Parameters = Eigen::Matrix<Scalar, kParams, 1>;
  using Features = Eigen::Matrix<Scalar, F, 1>;
  using Action = Eigen::Matrix<Scalar, A, 1>;

  /// u = Θᵀφ. Cannot fail (NaN in, NaN out: callers check finiteness of φ).
  /// Cost: F·A multiply-adds, no memory.
  static void act(const Parameters& theta, const Features& phi, Action& u) noexcept {
    const Eigen::Map<const Eigen::Matrix<Scalar, F, A>> gain(theta.data());
    u.noalias() = gain.transpose() * phi;
  }
};

}  // namespace iwpgpe
