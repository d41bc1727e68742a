// iwpgpe/tasks/task_bindings.hpp — the paper's two tasks (iwpgpe/tasks/)
// seen through the one interface the tick controller uses (part of
// iwpgpe::tasks: includes core and tasks headers only, never control/; the
// names stay in iwpgpe::control, where the controller's users look for them):
//   Scalar, kJoints, kFeatures, kMeasurements, kTicks, kGamma;
//   static Status features(ψ, ψ̇, measurement, φ);
//   static Status reward(ψ, ψ^des, measurement, r);
//   static JointVector start_posture_rad();
//   static FeatureGroup feature_group(int f);
//   static S feature_scale(int f, ψ_min, ψ_max, ψ̇_max);
// A binding only reorders arguments; the task headers hold the definitions.
// Feature scales (per-feature exploration, control/exploration.hpp) are
// orders of magnitude of each feature in a trial, from the task's
// definition and the configured joint limits, never from any policy: a
// joint angle's is half its configured range (rad), a joint rate's its
// configured velocity bound (rad/s), the bias's 1.
// arm_controller_config(): the controller's joint limits for the CB-i arm
// model (tasks/arm_model.hpp), the one place they are derived.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/status.hpp"
#include "iwpgpe/tasks/arm_model.hpp"
#include "iwpgpe/tasks/cart_pole_task.hpp"
#include "iwpgpe/tasks/reaching_task.hpp"

namespace iwpgpe::control {

/// Reaching: measurement = hand position p_E (m, task frame; on the robot
/// from its own kinematics). Cost of features/reward: O(J), one exp.
template <typename S>
struct ReachingBinding {
  using Scalar = S;
  using Task = tasks::ReachingTask<S>;
  static constexpr int kJoints = Task::kJoints;
  static constexpr int kFeatures = Task::kFeatures;
  static constexpr int kMeasurements = 3;
  static constexpr int kTicks = Task::kTicks;
  static constexpr S kGamma = Task::kGamma;
  using JointVector = Eigen::Matrix<S, kJoints, 1>;
  using MeasurementVector = Eigen::Matrix<S, kMeasurements, 1>;
  using FeatureVector = Eigen::Matrix<S, kFeatures, 1>;

  static Status features(const JointVector& q_rad, const JointVector& qd_rad_s, const MeasurementVector&,
                         FeatureVector& phi) noexcept {
    return Task::features(q_rad, qd_rad_s, phi);
  }
  static Status reward(const JointVector& q_rad, const JointVector& q_des_rad, const MeasurementVector& m,
                       S& r) noexcept {
    return Task::reward(m, q_rad, q_des_rad, r);
  }
  static JointVector start_posture_rad() noexcept { return Task::start_posture_rad(); }

  /// φ = [ψ (5), ψ̇ (5), 1]. Cannot fail (f outside [0, F) is the bias). O(1).
  static FeatureGroup feature_group(int f) noexcept {
    return f < kJoints ? FeatureGroup::kPosition : f < 2 * kJoints ? FeatureGroup::kVelocity : FeatureGroup::kBias;
  }
  /// Scale of φ_f: half the joint's configured range (rad), its velocity
  /// bound (rad/s), 1. Cannot fail. O(1).
  static S feature_scale(int f, const JointVector& position_min_rad, const JointVector& position_max_rad,
                         const JointVector& velocity_max_rad_s) noexcept {
    if (f < kJoints) { return static_cast<S>(0.5) * (position_max_rad[f] - position_min_rad[f]); }
    if (f < 2 * kJoints) { return velocity_max_rad_s[f - kJoints]; }
    return static_cast<S>(1);
  }
};

/// Cart-pole swing-up: measurement = (z m, ż m/s, θ rad, θ̇ rad/s) of the
/// virtual cart-pole. θ may be given unwrapped: it is wrapped into (−π, π]
/// here. Cost: O(J), one exp, one remainder.
template <typename S>
struct CartPoleBinding {
  using Scalar = S;
  using Task = tasks::CartPoleTask<S>;
  static constexpr int kJoints = Task::kJoints;
  static constexpr int kFeatures = Task::kFeatures;
  static constexpr int kMeasurements = 4;
  static constexpr int kTicks = Task::kTicks;
  static constexpr S kGamma = Task::kGamma;
  using JointVector = Eigen::Matrix<S, kJoints, 1>;
  using MeasurementVector = Eigen::Matrix<S, kMeasurements, 1>;
  using FeatureVector = Eigen::Matrix<S, kFeatures, 1>;

  /// θ wrapped into (−π, π]. Cannot fail for finite θ. O(1).
  static S wrap_angle_rad(S theta_rad) noexcept {
    constexpr S kPi = Task::kStartPoleAngle_rad;
    S a = std::remainder(theta_rad, static_cast<S>(2) * kPi);
    if (a <= -kPi) { a += static_cast<S>(2) * kPi; }
    if (a > kPi) { a = kPi; }
    return a;
  }
  static Status features(const JointVector& q_rad, const JointVector& qd_rad_s, const MeasurementVector& m,
                         FeatureVector& phi) noexcept {
    return Task::features(q_rad, qd_rad_s, m[0], m[1], wrap_angle_rad(m[2]), m[3], phi);
  }
  static Status reward(const JointVector& q_rad, const JointVector& q_des_rad, const MeasurementVector& m,
                       S& r) noexcept {
    return Task::reward(m[0], wrap_angle_rad(m[2]), q_rad, q_des_rad, r);
  }
  static JointVector start_posture_rad() noexcept { return Task::start_posture_rad(); }

  /// Scales of the virtual cart-pole's features, from the task's definition:
  /// the cart position's is the reward's length scale 1/√α = 1 m, the pole
  /// angle's π rad (its wrapped range), the cart velocity's the coupling's
  /// α × 1 rad/s = 5 m/s (F = −k(ż − αω) drives ż towards αω), the pole
  /// rate's 2π rad/s (one turn in the 1 s trial).
  static constexpr S kCartPositionScale_m = static_cast<S>(1);
  static constexpr S kPoleAngleScale_rad = static_cast<S>(3.14159265358979323846);
  static constexpr S kCartVelocityScale_m_s = Task::kCouplingAlpha_m_rad;
  static constexpr S kPoleRateScale_rad_s = static_cast<S>(6.28318530717958647692);

  /// φ = [ψ (5), z, θ, ψ̇ (5), ż, θ̇, 1]. Cannot fail. O(1).
  static FeatureGroup feature_group(int f) noexcept {
    return f < Task::kState ? FeatureGroup::kPosition
                            : f < 2 * Task::kState ? FeatureGroup::kVelocity : FeatureGroup::kBias;
  }
  /// Scale of φ_f: the joints' as for reaching, the cart-pole's the
  /// constants above. Cannot fail. O(1).
  static S feature_scale(int f, const JointVector& position_min_rad, const JointVector& position_max_rad,
                         const JointVector& velocity_max_rad_s) noexcept {
    if (f < kJoints) { return static_cast<S>(0.5) * (position_max_rad[f] - position_min_rad[f]); }
    if (f == kJoints) { return kCartPositionScale_m; }
    if (f == kJoints + 1) { return kPoleAngleScale_rad; }
    if (f < Task::kState + kJoints) { return velocity_max_rad_s[f - Task::kState]; }
    if (f == Task::kState + kJoints) { return kCartVelocityScale_m_s; }
    if (f == Task::kState + kJoints + 1) { return kPoleRateScale_rad_s; }
    return static_cast<S>(1);
  }
};

/// Margin of the controller's position limits inside the arm's hard stops, rad.
inline constexpr double kArmPositionMargin_rad = 0.02;
/// Fraction of the arm's speed limit the controller may command.
inline constexpr double kArmVelocityFraction = 0.8;

/// `c` with the tick controller's joint limits for `arm`: position limits
/// kArmPositionMargin_rad inside the arm's, kArmVelocityFraction of its speed
/// limit, its torque limits; every other field of `c` kept. `Config` is a
/// ControllerConfig (control/controller_config.hpp; any type with these four
/// joint vectors of `arm`'s scalar); `arm` may be sim's ArmParams (an
/// ArmModel). Used by host-sim, the CB-i controller and the tests that
/// stand for them. Cannot fail. O(joints), no memory.
template <class Config, typename S>
Config arm_controller_config(Config c, const tasks::ArmModel<S>& arm) noexcept {
  c.position_min_rad = arm.position_min_rad.array() + static_cast<S>(kArmPositionMargin_rad);
  c.position_max_rad = arm.position_max_rad.array() - static_cast<S>(kArmPositionMargin_rad);
  c.velocity_max_rad_s = static_cast<S>(kArmVelocityFraction) * arm.velocity_max_rad_s;
  c.torque_max_Nm = arm.torque_max_Nm;
  return c;
}

// Compiled once into the iwpgpe::tasks archive (src/tasks/instantiations.cpp).
extern template struct ReachingBinding<float>;
extern template struct ReachingBinding<double>;
extern template struct CartPoleBinding<float>;
extern template struct CartPoleBinding<double>;

}  // namespace iwpgpe::control
