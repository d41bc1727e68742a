// iwpgpe/tasks/cart_pole_task.hpp — the paper's Wii cart-pole swing-up task
// (Sugimoto et al., section "Cart-pole swing-up task") as the learner sees it.
//
// The robot swings a Wii remote with the same 5 joints as the reaching task
// (torso yaw, shoulder ×3, elbow; frame and signs as in reaching_task.hpp:
// x forward, y up, z right, origin at the centre of the torso joints). The
// remote's gyro rate ω (rad/s) pushes a virtual cart through
// F = −k(ż − αω), k = 100 N·s/m, α = 5 m/rad.
// Cart-pole coordinates: z cart position on the rail, m (0 = centre); θ pole
// angle, rad, 0 = upright, ±π hanging, wrapped into (−π, π] before it enters
// φ or r (the simulator's pole_angle_rad()).
// s = [ψ1..5, z, θ]; φ = [s, ṡ, 1] (15 features × 5 actions = 75 parameters).
// Reward r = exp(−(z² + θ²)) − β Σ(ψ_i − ψ_i^des)² (the paper's α = 1 for this
// task; units 1/m² and 1/rad² silently 1), β = 0.0005 /rad².
// T = 1 s = 1000 ticks of 1 ms, γ = 0.999.
// Start: arm at start_posture_rad() at rest, cart at rest at z = 0, pole at rest
// hanging (θ = π); no start-state noise.
// Depends on Eigen and iwpgpe/status.hpp only. Heap-free, exception-free.
#pragma once

#include <Eigen/Core>

#include "iwpgpe/finite.hpp"
#include <cmath>

#include "iwpgpe/status.hpp"

namespace iwpgpe::tasks {

template <class Scalar>
struct CartPoleTask {
  static constexpr int kJoints = 5;
  static constexpr int kState = kJoints + 2;          // s = [ψ, z, θ]
  static constexpr int kFeatures = 2 * kState + 1;    // 15
  static constexpr int kActions = kJoints;            // 5
  static constexpr int kParams = kFeatures * kActions;  // 75
  static_assert(kFeatures == 15 && kParams == 75, "paper: 15 features, 75 parameters");
  static constexpr Scalar kControlPeriod_s = Scalar(0.001);
  static constexpr int kTicks = 1000;  ///< T = 1 s
  static constexpr Scalar kGamma = Scalar(0.999);
  static constexpr Scalar kAlpha = Scalar(1);
  static constexpr Scalar kBeta_per_rad2 = Scalar(0.0005);
  static constexpr Scalar kCouplingGain_N_s_m = Scalar(100);  ///< k
  static constexpr Scalar kCouplingAlpha_m_rad = Scalar(5);   ///< α in F = −k(ż − αω)
  static constexpr Scalar kStartPoleAngle_rad = Scalar(3.14159265358979323846);

  using JointVector = Eigen::Matrix<Scalar, kJoints, 1>;
  using FeatureVector = Eigen::Matrix<Scalar, kFeatures, 1>;

  /// Arm start posture ψ(0), rad (the reaching task's).
  static JointVector start_posture_rad() noexcept {
    JointVector q;
    q << Scalar(0), Scalar(0.1), Scalar(0.15), Scalar(0), Scalar(0.3);
    return q;
  }

  /// φ = [ψ, z, θ, ψ̇, ż, θ̇, 1] (rad, m, rad, rad/s, m/s, rad/s). θ must already
  /// be wrapped into (−π, π]: kOutOfRange otherwise. kNonFiniteInput on NaN/Inf.
  /// On failure phi is untouched. O(kFeatures), no memory.
  static Status features(const JointVector& position_rad, const JointVector& velocity_rad_s,
                         Scalar cart_position_m, Scalar cart_velocity_m_s,
                         Scalar pole_angle_rad, Scalar pole_rate_rad_s,
                         FeatureVector& phi) noexcept {
    if (!all_finite(position_rad) || !all_finite(velocity_rad_s) ||
        !std::isfinite(cart_position_m) || !std::isfinite(cart_velocity_m_s) ||
        !std::isfinite(pole_angle_rad) || !std::isfinite(pole_rate_rad_s)) {
      return Status::kNonFiniteInput;
    }
    if (!(pole_angle_rad > -kStartPoleAngle_rad && pole_angle_rad <= kStartPoleAngle_rad)) {
      return Status::kOutOfRange;
    }
    phi.template head<kJoints>() = position_rad;
    phi[kJoints] = cart_position_m;
    phi[kJoints + 1] = pole_angle_rad;
    phi.template segment<kJoints>(kState) = velocity_rad_s;
    phi[kState + kJoints] = cart_velocity_m_s;
    phi[kState + kJoints + 1] = pole_rate_rad_s;
    phi[kFeatures - 1] = Scalar(1);
    return Status::kOk;
  }

  /// r = exp(−(z² + θ²)) − β‖ψ − ψ^des‖². θ wrapped into (−π, π] (kOutOfRange
  /// otherwise); kNonFiniteInput on NaN/Inf; r untouched on failure. O(kJoints).
  static Status reward(Scalar cart_position_m, Scalar pole_angle_rad,
                       const JointVector& position_rad, const JointVector& desired_position_rad,
                       Scalar& r) noexcept {
    if (!std::isfinite(cart_position_m) || !std::isfinite(pole_angle_rad) ||
        !all_finite(position_rad) || !all_finite(desired_position_rad)) {
      return Status::kNonFiniteInput;
    }
    if (!(pole_angle_rad > -kStartPoleAngle_rad && pole_angle_rad <= kStartPoleAngle_rad)) {
      return Status::kOutOfRange;
    }
    const Scalar q = std::exp(-kAlpha * (cart_position_m * cart_position_m +
                                         pole_angle_rad * pole_angle_rad));
    r = q - kBeta_per_rad2 * (position_rad - desired_position_rad).squaredNorm();
    return Status::kOk;
  }
};

// Compiled once into the iwpgpe::tasks archive (src/tasks/instantiations.cpp):
// users of exactly these types link that object code instead of instantiating it.
extern template struct CartPoleTask<float>;
extern template struct CartPoleTask<double>;

}  // namespace iwpgpe::tasks
