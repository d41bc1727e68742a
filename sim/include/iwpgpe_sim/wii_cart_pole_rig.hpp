// iwpgpe_sim/wii_cart_pole_rig.hpp — the arm holding the Wii remote and the
// virtual cart-pole it drives (iwpgpe/tasks/cart_pole_plant.hpp), stepped
// together at 1 kHz.
//
// Gyro axis: the remote is held rigidly in the hand, so its gyro measures
// the hand's angular velocity in the hand's own frame (link 4). ω is the z
// component of that vector: the remote's pitch rate about the elbow-flexion
// axis (world +z, to the robot's right, at the zero posture), i.e. swinging
// the remote forward-up by shoulder or elbow flexion gives ω > 0 and pushes
// the cart towards +z.
// Timing: ω is sampled at the start of each tick (as a gyro read at the
// control tick), then the arm and the cart-pole each advance 1 ms.
#pragma once

#include "iwpgpe/status.hpp"
#include "iwpgpe/tasks/cart_pole_plant.hpp"
#include "iwpgpe_sim/arm_plant.hpp"

namespace iwpgpe::sim {

template <class Scalar>
class WiiCartPoleRig {
 public:
  using Arm = ArmPlant<Scalar>;
  using CartPole = tasks::CartPolePlant<Scalar>;
  using JointVector = typename Arm::JointVector;
  static constexpr int kGyroAxis = 2;  ///< index into the hand-frame angular velocity

  /// Arm at rest at `arm_position_rad`, pole hanging at rest at the rail
  /// centre. Fails like ArmPlant::reset (nothing changed on failure). O(n).
  Status reset(const JointVector& arm_position_rad) noexcept {
    const Status s = arm_.reset(arm_position_rad, JointVector::Zero());
    if (s == Status::kOk) { cart_pole_.reset_hanging(); }
    return s;
  }

  /// Wii remote reading now: hand-frame angular velocity about kGyroAxis,
  /// rad/s. Cannot fail. O(kinematics).
  Scalar wii_angular_velocity_rad_s() const noexcept {
    return arm_.hand_angular_velocity_local_rad_s()[kGyroAxis];
  }

  /// One 1 ms tick under arm torque `torque_Nm`. A non-finite torque is
  /// rejected (kNonFiniteInput, nothing moves). Otherwise both plants step;
  /// returns the arm's status if not kOk (e.g. kOutOfRange for a saturated
  /// torque), else the cart-pole's (kOutOfRange for a saturated ω).
  /// Cost: ArmPlant::step + one kinematics + CartPolePlant::step.
  Status step(const JointVector& torque_Nm) noexcept {
    if (!torque_Nm.allFinite()) { return Status::kNonFiniteInput; }
    const Scalar w = wii_angular_velocity_rad_s();
    const Status sa = arm_.step(torque_Nm);
    if (sa == Status::kNonFiniteUpdate) { return sa; }
    const Status sc = cart_pole_.step(w);
    return sa != Status::kOk ? sa : sc;
  }

  Arm& arm() noexcept { return arm_; }
  const Arm& arm() const noexcept { return arm_; }
  CartPole& cart_pole() noexcept { return cart_pole_; }
  const CartPole& cart_pole() const noexcept { return cart_pole_; }

 private:
  Arm arm_;
  CartPole cart_pole_;
};

// Instantiated once, in sim/src/instantiations.cpp: users of these
// scalars do not compile them again.
extern template class WiiCartPoleRig<float>;
extern template class WiiCartPoleRig<double>;

}  // namespace iwpgpe::sim
