// iwpgpe/control/exploration.hpp — per-feature initial exploration for the
// linear policy u = Θᵀφ of a task binding (PgpeConfig::scale_initial_stddev).
//
//   τ₀(f, a) = s_g(f) · u_a / φ_f
//
// u_a: the bound of action a (the configured velocity bound of joint a,
// rad/s); φ_f: the scale of feature f (Binding::feature_scale: half a
// joint's range, its velocity bound, 1 for the bias, the task's constants
// for the cart-pole); s_g: the config's dimensionless scale of f's group
// (initial_stddev_position / _velocity / _bias). A parameter's exploration
// then moves the action by about s_g of its bound when the feature is at its
// scale: the same for a gain on a joint angle (rad) and on a rate (rad/s),
// whatever the units. Generic: nothing here knows a target or a policy.
// Part of iwpgpe::control (core headers only); the binding comes in as a
// template argument.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <Eigen/Core>

#include "iwpgpe/pgpe_config.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// Whether a binding declares feature groups and scales (feature_group(f),
/// feature_scale(f, ...)): the paper's tasks do; a custom binding need not,
/// and then gets no per-feature τ₀ and no per-group τ medians.
template <class Binding, class = void>
struct HasFeatureGroups : std::false_type {};
template <class Binding>
struct HasFeatureGroups<Binding, std::void_t<decltype(Binding::feature_group(0))>> : std::true_type {};

/// Fills τ₀ (θ[a·F + f] layout) from the binding's feature scales and the
/// joint limits. Fails, writing nothing, with kInvalidConfig when a feature
/// scale or an action bound is zero, negative or non-finite, or a τ₀ is not
/// finite; each τ₀ is then clamped into [min_stddev, max_stddev] (the range
/// every update keeps τ in). Cannot allocate. O(F·A).
template <class Binding, typename S, class JointVector, class Vector>
Status feature_initial_stddev(const PgpeConfig<S>& c, const JointVector& position_min_rad,
                              const JointVector& position_max_rad, const JointVector& velocity_max_rad_s,
                              Vector& tau0) noexcept {
  constexpr int F = Binding::kFeatures;
  constexpr int A = Binding::kJoints;
  static_assert(Vector::RowsAtCompileTime == F * A, "one τ₀ per parameter of Θ (F × A)");
  Vector out;
  for (int f = 0; f < F; ++f) {
    const S scale = Binding::feature_scale(f, position_min_rad, position_max_rad, velocity_max_rad_s);
    if (!std::isfinite(scale) || !(scale > 0)) { return Status::kInvalidConfig; }
    const FeatureGroup g = Binding::feature_group(f);
    const S s = g == FeatureGroup::kPosition ? c.initial_stddev_position
                : g == FeatureGroup::kVelocity ? c.initial_stddev_velocity : c.initial_stddev_bias;
    for (int a = 0; a < A; ++a) {
      const S bound = velocity_max_rad_s[a];
      if (!std::isfinite(bound) || !(bound > 0)) { return Status::kInvalidConfig; }
      const S t = s * bound / scale;
      if (!std::isfinite(t)) { return Status::kInvalidConfig; }
      out[a * F + f] = t < c.min_stddev ? c.min_stddev : (t > c.max_stddev ? c.max_stddev : t);
    }
  }
  tau0 = out;
  return Status::kOk;
}

/// Configures a controller's PGPE learner from `config` with the initial
/// mean `mean`: with scale_initial_stddev, τ₀ from the binding's feature
/// scales and `limits` (the controller configuration the learner will run
/// under: position and velocity bounds), else config.initial_stddev for
/// every parameter. Returns the learner's configure() status or
/// feature_initial_stddev()'s, or kUnsupported (scale_initial_stddev with a
/// binding that has no feature scales); on failure nothing changes. Reconfigure the
/// learner only while the controller is in kFault. O(Capacity + P).
template <class Controller, typename S, class Limits>
Status configure_learner(Controller& controller, const PgpeConfig<S>& config, const Limits& limits,
                         const typename Controller::Parameters& mean, std::uint64_t seed) noexcept {
  if (!config.scale_initial_stddev) { return controller.learner().configure(config, mean, seed); }
  using Binding = typename Controller::BindingType;
  if constexpr (HasFeatureGroups<Binding>::value) {
    typename Controller::Parameters tau0;
    const Status s = feature_initial_stddev<Binding>(config, limits.position_min_rad, limits.position_max_rad,
                                                     limits.velocity_max_rad_s, tau0);
    if (s != Status::kOk) { return s; }
    return controller.learner().configure(config, mean, tau0, seed);
  } else {
    (void)limits;
    return Status::kUnsupported;  // the binding has no feature scales
  }
}

/// Median τ over the parameters of each feature group (index: FeatureGroup
/// kPosition, kVelocity, kBias), for diagnostics; 0 for an empty group.
/// Cannot fail. O(P) (a copy and nth_element per group), no memory.
template <class Binding, class Vector>
std::array<typename Vector::Scalar, 3> median_stddev_by_group(const Vector& tau) noexcept {
  using S = typename Vector::Scalar;
  constexpr int F = Binding::kFeatures;
  constexpr int A = Binding::kJoints;
  std::array<S, 3> out{};
  std::array<S, static_cast<std::size_t>(F * A)> v{};
  for (int g = 0; g < 3; ++g) {
    std::size_t n = 0;
    for (int f = 0; f < F; ++f) {
      if (static_cast<int>(Binding::feature_group(f)) != g) { continue; }
      for (int a = 0; a < A; ++a) { v[n++] = tau[a * F + f]; }
    }
    if (n == 0U) { continue; }
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2U);
    std::nth_element(v.begin(), mid, v.begin() + static_cast<std::ptrdiff_t>(n));
    S m = *mid;
    if (n % 2U == 0U) { m = (m + *std::max_element(v.begin(), mid)) / 2; }
    out[static_cast<std::size_t>(g)] = m;
  }
  return out;
}

}  // namespace iwpgpe::control
