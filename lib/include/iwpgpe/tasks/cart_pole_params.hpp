// iwpgpe/tasks/cart_pole_params.hpp — the virtual cart-pole of the Wii task
// (the paper's virtual environment: it runs on the robot-side controller and
// in the host simulation alike, tasks/cart_pole_plant.hpp).
//
// Cart and pole: PILCO's cart-pole (Deisenroth & Rasmussen, "PILCO: A
// Model-Based and Data-Efficient Approach to Policy Search", ICML 2011, and
// Deisenroth's thesis, 2010): cart 0.5 kg, pole 0.5 kg uniform rod of length
// 0.5 m pivoting at its end, cart friction 0.1 N·s/m, g = 9.82 m/s².
// Drive: the paper's F = −k(ż − αω) with k = 100 N·s/m and α = 5 m/rad.
// Rail: ±2.4 m (the classic Barto–Sutton–Anderson 1983 track half-length;
// PILCO's cart has no rail, the paper gives none).
#pragma once

namespace iwpgpe::tasks {

/// Units: kg, m, N·s/m, m/rad, m/s², rad/s. Plain data; CartPolePlant::configure checks it.
template <class Scalar>
struct CartPoleParams {
  Scalar cart_mass_kg;
  Scalar pole_mass_kg;
  Scalar pole_length_m;          ///< full length of the uniform rod (COM at half)
  Scalar cart_friction_N_s_m;    ///< viscous cart friction b (force −b ż)
  Scalar coupling_gain_N_s_m;    ///< the paper's k
  Scalar coupling_alpha_m_rad;   ///< the paper's α
  Scalar gravity_m_s2;
  Scalar rail_half_length_m;     ///< hard stops at z = ±this
  Scalar gyro_max_rad_s;         ///< |ω| beyond this is saturated (Wii MotionPlus: 2000 °/s)
};

/// The default set above. Cannot fail. O(1).
template <class Scalar>
constexpr CartPoleParams<Scalar> default_cart_pole_params() noexcept {
  return CartPoleParams<Scalar>{Scalar(0.5),  Scalar(0.5), Scalar(0.5), Scalar(0.1),
                                Scalar(100),  Scalar(5),   Scalar(9.82), Scalar(2.4),
                                Scalar(34.906585)};
}

}  // namespace iwpgpe::tasks
