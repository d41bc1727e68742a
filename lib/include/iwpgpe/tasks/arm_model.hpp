// iwpgpe/tasks/arm_model.hpp — the 5-DOF CB-i-like arm as the robot-side
// controller knows it: its kinematic chain (joint offsets and axes, the hand
// point), its joint limits, and forward kinematics. This is what the
// reaching task needs on the robot (the hand position p_E from the measured
// ψ) and what the controller's limits come from. The physics of the arm
// (masses, inertias, armature, friction, gravity) and its dynamics are
// simulation of the physical world and live in sim/ (iwpgpe_sim/arm_params.hpp
// extends ArmModel with them; iwpgpe_sim/arm_dynamics.hpp computes its
// kinematics here).
//
// Frame convention (the paper's task frame, used for the whole model):
//   W: origin at the centre of the torso joints, x forward, y up,
//   z = x × y (to the robot's right). Gravity is −y. The left arm hangs at
//   z < 0. Every link frame coincides with W at the zero posture (arm hanging
//   straight down, palm inward), so each joint is just a fixed offset from
//   its parent plus a unit rotation axis in its own frame.
//
// Joints (index, name, axis in its link frame, positive sense):
//   0 torso yaw           +y  (turns the chest to the left)
//   1 shoulder flexion    +z  (raises the arm forward)
//   2 shoulder abduction  +x  (raises the left arm sideways, away from the body)
//   3 humeral rotation    +y  (about the upper-arm axis)
//   4 elbow flexion       +z  (bends the forearm forward)
//
// Values: CB-i's published figures are sparse (about 1.55 m tall, ~92 kg,
// 50 DOF, 1 kHz joint control). Every number below is an ASSUMED
// human-proportion value (Winter, "Biomechanics and Motor Control of Human
// Movement", segment lengths as fractions of height H = 1.55 m), not a
// measured CB-i value. See sim/README.md.
//
// Depends on Eigen only. Heap-free, exception-free, compile-time sizes; every
// function cannot fail (non-finite in, non-finite out: callers check inputs).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

namespace iwpgpe::tasks {

/// The arm's kinematic chain and limits. Link i is the body moved by joint i.
/// Units: m, rad, rad/s, N·m. Plain data, no invariants enforced here
/// (sim's ArmPlant::configure checks the full parameter set).
template <class Scalar>
struct ArmModel {
  static constexpr int kJoints = 5;
  static constexpr std::size_t kLinks = 5;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using JointVector = Eigen::Matrix<Scalar, kJoints, 1>;

  /// Position of joint i's origin in link (i−1)'s frame (link −1 = W), m.
  Vector3 joint_offset_m[kLinks];
  /// Unit rotation axis of joint i in link i's frame (= parent's frame at q_i = 0).
  Vector3 joint_axis[kLinks];
  /// Hand point (palm centre, the "end effector") in link 4's frame, m.
  Vector3 hand_offset_m;

  /// Joint position limits (hard stops), rad.
  JointVector position_min_rad, position_max_rad;
  /// Symmetric joint velocity limit, rad/s.
  JointVector velocity_max_rad_s;
  /// Symmetric joint torque limit, N·m (commands are saturated to it).
  JointVector torque_max_Nm;
};

/// The default CB-i-like kinematic chain and limits (assumed human
/// proportions, see the header comment and sim/README.md). Cannot fail.
/// O(1), no memory.
template <class Scalar>
ArmModel<Scalar> default_arm_model() noexcept {
  using V3 = typename ArmModel<Scalar>::Vector3;
  using JV = typename ArmModel<Scalar>::JointVector;
  const auto s = [](double x) { return static_cast<Scalar>(x); };
  const auto v = [&](double x, double y, double z) { return V3(s(x), s(y), s(z)); };
  ArmModel<Scalar> m{};
  // H = 1.55 m. Shoulder 0.45 m above the torso joints (acromion 0.818 H −
  // torso joints ≈ 0.53 H), half shoulder width 0.20 m (biacromial
  // 0.259 H / 2), upper arm 0.29 m (0.186 H), forearm 0.23 m (0.146 H),
  // wrist to palm centre 0.08 m.
  m.joint_offset_m[0] = v(0.0, 0.0, 0.0);     // torso yaw at the origin
  m.joint_offset_m[1] = v(0.0, 0.45, -0.20);  // left shoulder
  m.joint_offset_m[2] = v(0.0, 0.0, 0.0);     // shoulder axes intersect
  m.joint_offset_m[3] = v(0.0, 0.0, 0.0);
  m.joint_offset_m[4] = v(0.0, -0.29, 0.0);   // elbow
  m.joint_axis[0] = v(0, 1, 0);
  m.joint_axis[1] = v(0, 0, 1);
  m.joint_axis[2] = v(1, 0, 0);
  m.joint_axis[3] = v(0, 1, 0);
  m.joint_axis[4] = v(0, 0, 1);
  m.hand_offset_m = v(0.0, -0.31, 0.0);
  m.position_min_rad = JV(s(-1.0), s(-1.0), s(-0.3), s(-1.5), s(0.0));
  m.position_max_rad = JV(s(1.0), s(3.0), s(2.5), s(1.5), s(2.5));
  m.velocity_max_rad_s = JV(s(6.0), s(6.0), s(6.0), s(6.0), s(6.0));
  m.torque_max_Nm = JV(s(150.0), s(100.0), s(100.0), s(50.0), s(50.0));
  return m;
}

/// Forward kinematics of an ArmModel: every joint frame and the hand point
/// in W at one posture. Stateless (the model is passed in).
template <class Scalar>
struct ArmKinematics {
  using Model = ArmModel<Scalar>;
  static constexpr int kJoints = Model::kJoints;
  static constexpr std::size_t kLinks = Model::kLinks;
  using Vector3 = typename Model::Vector3;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using JointVector = typename Model::JointVector;

  /// World-frame pose of every joint at one posture.
  struct Frames {
    Matrix3 rotation[kLinks];   ///< link i's orientation in W
    Vector3 origin_m[kLinks];   ///< joint i's origin in W, m
    Vector3 axis[kLinks];       ///< joint i's unit axis in W
    Vector3 hand_m;             ///< hand point in W, m
  };

  /// Every frame at `q_rad`. Cannot fail. Cost: 5 sin/cos pairs + ~15 3×3
  /// products, no memory.
  static void frames(const Model& m, const JointVector& q_rad, Frames& f) noexcept {
    Matrix3 r_parent = Matrix3::Identity();
    Vector3 o_parent = Vector3::Zero();
    for (int i = 0; i < kJoints; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      Vector3 origin = o_parent;
      origin.noalias() += r_parent * m.joint_offset_m[iu];
      Matrix3 rj;
      axis_rotation(m.joint_axis[iu], std::sin(q_rad[i]), std::cos(q_rad[i]), rj);
      f.rotation[iu].noalias() = r_parent * rj;
      f.origin_m[iu] = origin;
      f.axis[iu].noalias() = r_parent * m.joint_axis[iu];  // axis is invariant under its own rotation
      r_parent = f.rotation[iu];
      o_parent = origin;
    }
    f.hand_m = o_parent;
    f.hand_m.noalias() += r_parent * m.hand_offset_m;
  }

  /// The hand point p_E in W at `q_rad`, m (frames()' hand_m). Cannot fail.
  /// Cost: one frames(), no memory.
  static Vector3 hand_position_m(const Model& m, const JointVector& q_rad) noexcept {
    Frames f;
    frames(m, q_rad, f);
    return f.hand_m;
  }

  /// Rodrigues' formula: `r` = rotation about the unit `axis` by the angle
  /// whose sine is `s` and cosine `c`. Cannot fail. O(1).
  static void axis_rotation(const Vector3& axis, Scalar s, Scalar c, Matrix3& r) noexcept {
    const Scalar t = Scalar(1) - c;
    const Scalar x = axis.x(), y = axis.y(), z = axis.z();
    r << t * x * x + c, t * x * y - s * z, t * x * z + s * y,
         t * x * y + s * z, t * y * y + c, t * y * z - s * x,
         t * x * z - s * y, t * y * z + s * x, t * z * z + c;
  }
};

// Compiled once into the iwpgpe::tasks archive (src/tasks/instantiations.cpp).
extern template struct ArmKinematics<float>;
extern template struct ArmKinematics<double>;
extern template ArmModel<float> default_arm_model<float>() noexcept;
extern template ArmModel<double> default_arm_model<double>() noexcept;

}  // namespace iwpgpe::tasks
