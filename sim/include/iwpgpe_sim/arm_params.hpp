// iwpgpe_sim/arm_params.hpp — the physics of the 5-DOF CB-i-like arm that
// only the simulation needs: every mass, inertia, armature, damping and g, on
// top of the robot-side kinematic chain and limits of
// iwpgpe/tasks/arm_model.hpp (frames, joint axes and signs: see there).
//
// Values: every number below is an ASSUMED human-proportion value (Winter,
// "Biomechanics and Motor Control of Human Movement", masses as fractions of
// the body mass, 92 kg for CB-i), not a measured CB-i value. See sim/README.md.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "iwpgpe/tasks/arm_model.hpp"

namespace iwpgpe::sim {

/// Parameters of the 5-link arm: the kinematic chain and limits
/// (tasks::ArmModel) plus the inertial and friction parameters. Link i is the
/// body moved by joint i. Units: m, kg, kg·m², N·m·s/rad, rad, rad/s, N·m.
/// Plain data, no invariants enforced here; ArmPlant::configure() checks them.
template <class Scalar>
struct ArmParams : tasks::ArmModel<Scalar> {
  using Model = tasks::ArmModel<Scalar>;
  static constexpr int kJoints = Model::kJoints;
  static constexpr std::size_t kLinks = Model::kLinks;
  using Vector3 = typename Model::Vector3;
  using JointVector = typename Model::JointVector;

  /// Mass of link i, kg (> 0; intermediate shoulder links included).
  Scalar link_mass_kg[kLinks];
  /// Centre of mass of link i in link i's frame, m.
  Vector3 link_com_m[kLinks];
  /// Principal inertia of link i about its COM, axes = link frame axes, kg·m².
  Vector3 link_inertia_kg_m2[kLinks];

  /// Rotor inertia reflected through the gear (gear ratio² · rotor), kg·m².
  JointVector armature_kg_m2;
  /// Joint viscous friction, N·m·s/rad (torque −d·q̇).
  JointVector damping_Nm_s_rad;
  /// Gravitational acceleration magnitude, m/s² (along −y).
  Scalar gravity_m_s2;
};

/// The default CB-i-like parameter set: tasks::default_arm_model() and the
/// assumed inertial parameters below (see sim/README.md). Cannot fail. O(1),
/// no memory.
template <class Scalar>
ArmParams<Scalar> default_arm_params() noexcept {
  using V3 = typename ArmParams<Scalar>::Vector3;
  using JV = typename ArmParams<Scalar>::JointVector;
  const auto s = [](double x) { return static_cast<Scalar>(x); };
  const auto v = [&](double x, double y, double z) { return V3(s(x), s(y), s(z)); };
  ArmParams<Scalar> p{};
  static_cast<tasks::ArmModel<Scalar>&>(p) = tasks::default_arm_model<Scalar>();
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

  p.armature_kg_m2 = JV(s(0.20), s(0.10), s(0.10), s(0.05), s(0.05));
  p.damping_Nm_s_rad = JV(s(2.0), s(1.0), s(1.0), s(0.5), s(0.5));
  p.gravity_m_s2 = s(9.81);
  return p;
}

// Instantiated once, in sim/src/instantiations.cpp: users of these
// scalars do not compile them again.
extern template ArmParams<float> default_arm_params<float>() noexcept;
extern template ArmParams<double> default_arm_params<double>() noexcept;

}  // namespace iwpgpe::sim
