// iwpgpe/tasks/reaching_task.hpp — the paper's target-reaching task
// (Sugimoto et al., section "Hand reaching task") as the learner sees it.
//
// Frame convention (shared with sim/): origin at the centre of the torso
// joints ("The origin is the center of torso joints"), x forward, y up,
// z = x × y to the robot's right, metres. The end effector is the LEFT hand.
// The target p_T = (0.5, 0.7, 0) m is therefore 0.5 m in front of the torso
// joints, 0.7 m above them (a little above shoulder height, which is 0.45 m in
// the sim model) and on the body's mid-plane. With the natural robot frame
// (z up, y left) the same numbers would put the target 0.7 m to the side at
// waist height, 0.84 m from the shoulder and out of reach of a 0.6 m arm;
// with y up it is 0.59 m from the shoulder at zero torso yaw and ~0.5 m with
// the chest turned towards it, i.e. reachable (tests/sim checks a pose
// within 1 cm exists).
//
// Joints ψ1..ψ5 (rad): torso yaw, shoulder flexion, shoulder abduction,
// humeral rotation, elbow flexion (signs: see iwpgpe/tasks/arm_model.hpp).
// Actions: desired joint velocities ψ̇^des (rad/s) = θᵀφ, integrated by the
// controller into ψ^des (ψ^des(0) = ψ(0)) and tracked by PD torque.
// Features φ = [ψ1..5 (rad), ψ̇1..5 (rad/s), 1]; 11 features × 5 actions = 55
// parameters. Reward r = exp(−α‖p_E − p_T‖²) − β Σ(ψ_i − ψ_i^des)², α = 10 /m²,
// β = 0.0005 /rad². T = 1 s = 1000 ticks of 1 ms, γ = 0.999.
// Start: ψ(0) = start_posture_rad(), ψ̇(0) = 0, no start-state noise (all
// exploration comes from PGPE's parameter noise).
// Depends on Eigen and iwpgpe/status.hpp only. Heap-free, exception-free.
#pragma once

#include <Eigen/Core>

#include "iwpgpe/finite.hpp"
#include <cmath>

#include "iwpgpe/status.hpp"

namespace iwpgpe::tasks {

template <class Scalar>
struct ReachingTask {
  static constexpr int kJoints = 5;
  static constexpr int kFeatures = 2 * kJoints + 1;  // 11
  static constexpr int kActions = kJoints;           // 5
  static constexpr int kParams = kFeatures * kActions;  // 55
  static_assert(kFeatures == 11 && kParams == 55, "paper: 11 features, 55 parameters");
  static constexpr Scalar kControlPeriod_s = Scalar(0.001);
  static constexpr int kTicks = 1000;  ///< T = 1 s
  static constexpr Scalar kGamma = Scalar(0.999);
  static constexpr Scalar kAlpha_per_m2 = Scalar(10);
  static constexpr Scalar kBeta_per_rad2 = Scalar(0.0005);

  using JointVector = Eigen::Matrix<Scalar, kJoints, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using FeatureVector = Eigen::Matrix<Scalar, kFeatures, 1>;

  /// Target p_T in the frame above, m.
  static Vector3 target_m() noexcept { return Vector3(Scalar(0.5), Scalar(0.7), Scalar(0)); }
  /// Start posture ψ(0), rad: arm hanging slightly forward and out, elbow a
  /// little bent, chest straight. Within the sim model's joint limits.
  static JointVector start_posture_rad() noexcept {
    JointVector q;
    q << Scalar(0), Scalar(0.1), Scalar(0.15), Scalar(0), Scalar(0.3);
    return q;
  }

  /// φ = [ψ, ψ̇, 1]. kNonFiniteInput (phi untouched) if any input is NaN/Inf.
  /// O(kFeatures), no memory.
  static Status features(const JointVector& position_rad, const JointVector& velocity_rad_s,
                         FeatureVector& phi) noexcept {
    if (!all_finite(position_rad) || !all_finite(velocity_rad_s)) {
      return Status::kNonFiniteInput;
    }
    phi.template head<kJoints>() = position_rad;
    phi.template segment<kJoints>(kJoints) = velocity_rad_s;
    phi[kFeatures - 1] = Scalar(1);
    return Status::kOk;
  }

  /// r = exp(−α‖p_E − p_T‖²) − β‖ψ − ψ^des‖² from the hand position p_E (m,
  /// frame above; on the robot from its own kinematics), the measured and the
  /// desired joint positions (rad). kNonFiniteInput (r untouched) when an
  /// input is NaN/Inf or so large that a squared distance overflows: both
  /// squared distances are tested, which a non-finite input always makes
  /// non-finite (13 tests of the inputs in two). O(kJoints), no memory.
  static Status reward(const Vector3& hand_position_m, const JointVector& position_rad,
                       const JointVector& desired_position_rad, Scalar& r) noexcept {
    const Scalar d2 = (hand_position_m - target_m()).squaredNorm();
    const Scalar e2 = (position_rad - desired_position_rad).squaredNorm();
    if (!std::isfinite(d2) || !std::isfinite(e2)) { return Status::kNonFiniteInput; }
    r = std::exp(-kAlpha_per_m2 * d2) - kBeta_per_rad2 * e2;
    return Status::kOk;
  }
};

// Compiled once into the iwpgpe::tasks archive (src/tasks/instantiations.cpp):
// users of exactly these types link that object code instead of instantiating it.
extern template struct ReachingTask<float>;
extern template struct ReachingTask<double>;

}  // namespace iwpgpe::tasks
