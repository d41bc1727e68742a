// iwpgpe_sim/arm_params.hpp — every length, mass, inertia, armature, damping
// and limit of the 5-DOF CB-i-like arm, in one place.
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
// Movement", segment lengths as fractions of height H = 1.55 m and masses as
// fractions of body mass), not a measured CB-i value. See sim/README.md.
#pragma once

#include <Eigen/Core>
#include <cstddef>

namespace iwpgpe::sim {

/// Parameters of the 5-link arm. Link i is the body moved by joint i.
/// Units: m, kg, kg·m², N·m·s/rad, rad, rad/s, N·m. Plain data, no invariants
/// enforced here; ArmPlant::configure() checks them.
template <class Scalar>
struct ArmParams {
  static constexpr int kJoints = 5;
  static constexpr std::size_t kLinks = 5;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using JointVector = Eigen::Matrix<Scalar, kJoints, 1>;

  /// Position of joint i's origin in link (i−1)'s frame (link −1 = W), m.
  Vector3 joint_offset_m[kLinks];
  /// Unit rotation axis of joint i in link i's frame (= parent's frame at q_i = 0).
  Vector3 joint_axis[kLinks];
  /// Mass of link i, kg (> 0; intermediate shoulder links included).
  Scalar link_mass_kg[kLinks];
  /// Centre of mass of link i in link i's frame, m.
  Vector3 link_com_m[kLinks];
  /// Principal inertia of link i about its COM, axes = link frame axes, kg·m².
  Vector3 link_inertia_kg_m2[kLinks];
  /// Hand point (palm centre, the "end effector") in link 4's frame, m.
  Vector3 hand_offset_m;

  /// Rotor inertia reflected through the gear (gear ratio² · rotor), kg·m².
  JointVector armature_kg_m2;
  /// Joint viscous friction, N·m·s/rad (torque −d·q̇).
  JointVector damping_Nm_s_rad;
  /// Joint position limits (hard stops), rad.
  JointVector position_min_rad, position_max_rad;
  /// Symmetric joint velocity limit, rad/s.
  JointVector velocity_max_rad_s;
  /// Symmetric joint torque limit, N·m (commands are saturated to it).
  JointVector torque_max_Nm;
  /// Gravitational acceleration magnitude, m/s² (along −y).
  Scalar gravity_m_s2;
};

/// The default CB-i-like parameter set (assumed human proportions, see the
/// header comment and sim/README.md). Cannot fail. O(1), no memory.
template <class Scalar>
ArmParams<Scalar> default_arm_params() noexcept {
  using V3 = typename ArmParams<Scalar>::Vector3;
  using JV = typename ArmParams<Scalar>::JointVector;
  const auto s = [](double x) { return static_cast<Scalar>(x); };
  const auto v = [&](double x, double y, double z) { return V3(s(x), s(y), s(z)); };
  ArmParams<Scalar> p{};
  // H = 1.55 m, body mass 92 kg (CB-i). Shoulder 0.45 m above the torso
  // joints (acromion 0.818 H − torso joints ≈ 0.53 H), half shoulder width
  // 0.20 m (biacromial 0.259 H / 2), upper arm 0.29 m (0.186 H), forearm
  // 0.23 m (0.146 H), wrist to palm centre 0.08 m.
  p.joint_offset_m[0] = v(0.0, 0.0, 0.0);     // torso yaw at the origin
  p.joint_offset_m[1] = v(0.0, 0.45, -0.20);  // left shoulder
  p.joint_offset_m[2] = v(0.0, 0.0, 0.0);     // shoulder axes intersect
  p.joint_offset_m[3] = v(0.0, 0.0, 0.0);
  p.joint_offset_m[4] = v(0.0, -0.29, 0.0);   // elbow
  p.joint_axis[0] = v(0, 1, 0);
  p.joint_axis[1] = v(0, 0, 1);
  p.joint_axis[2] = v(1, 0, 0);
  p.joint_axis[3] = v(0, 1, 0);
  p.joint_axis[4] = v(0, 0, 1);
  // Link 0: everything above the torso yaw joint that turns with it except
  // the left arm (chest, head, right arm, shoulder motors), ~40 % of 92 kg
  // lumped to 20 kg of rigid shell + electronics; COM 0.25 m up.
  p.link_mass_kg[0] = s(20.0);
  p.link_com_m[0] = v(0.0, 0.25, 0.0);
  p.link_inertia_kg_m2[0] = v(0.45, 0.35, 0.40);
  // Links 1, 2: the shoulder motor housings between intersecting axes. Given
  // mass and inertia (and the joints armature) so M stays well conditioned
  // when two shoulder axes align.
  p.link_mass_kg[1] = s(0.8);
  p.link_com_m[1] = v(0.0, 0.0, -0.03);
  p.link_inertia_kg_m2[1] = v(0.0012, 0.0010, 0.0008);
  p.link_mass_kg[2] = s(0.6);
  p.link_com_m[2] = v(0.0, -0.03, 0.0);
  p.link_inertia_kg_m2[2] = v(0.0008, 0.0006, 0.0008);
  // Link 3: upper arm, 2.8 % of 92 kg ≈ 2.5 kg, COM 43.6 % down the segment,
  // radius of gyration about COM 0.322 L (transverse), 0.1 L (axial).
  p.link_mass_kg[3] = s(2.5);
  p.link_com_m[3] = v(0.0, -0.126, 0.0);
  p.link_inertia_kg_m2[3] = v(0.0218, 0.0030, 0.0218);
  // Link 4: forearm + hand (2.2 % ≈ 2.0 kg), COM 0.14 m below the elbow.
  p.link_mass_kg[4] = s(2.0);
  p.link_com_m[4] = v(0.0, -0.14, 0.0);
  p.link_inertia_kg_m2[4] = v(0.0160, 0.0018, 0.0160);
  p.hand_offset_m = v(0.0, -0.31, 0.0);

  p.armature_kg_m2 = JV(s(0.20), s(0.10), s(0.10), s(0.05), s(0.05));
  p.damping_Nm_s_rad = JV(s(2.0), s(1.0), s(1.0), s(0.5), s(0.5));
  p.position_min_rad = JV(s(-1.0), s(-1.0), s(-0.3), s(-1.5), s(0.0));
  p.position_max_rad = JV(s(1.0), s(3.0), s(2.5), s(1.5), s(2.5));
  p.velocity_max_rad_s = JV(s(6.0), s(6.0), s(6.0), s(6.0), s(6.0));
  p.torque_max_Nm = JV(s(150.0), s(100.0), s(100.0), s(50.0), s(50.0));
  p.gravity_m_s2 = s(9.81);
  return p;
}

}  // namespace iwpgpe::sim
