// iwpgpe/tasks/cart_pole_plant.hpp — cart on a rail with a hanging/swinging
// pole, pushed by the Wii remote's angular velocity through the paper's
// F = −k(ż − αω) (eq. exp_cart_force; k = 100, α = 5). The paper's virtual
// environment: the robot-side controller steps it with the measured ω
// (targets/cbi-controller), the host simulation with the simulated arm's
// (iwpgpe_sim/wii_cart_pole_rig.hpp).
//
// Coordinates: z cart position along the rail, m (0 = rail centre, positive
// towards the end a positive ω pushes to); θ pole angle, rad, 0 = upright,
// positive when the pole's top leans towards +z; the pole starts hanging,
// θ = π. The state keeps θ continuous (unwrapped, pole_angle_unwrapped_rad());
// pole_angle_rad() wraps it into (−π, π].
// Dynamics (Lagrange, uniform rod, l = L/2, I = mL²/3 about the pivot):
//   (M+m) z̈ + m l cosθ θ̈ − m l sinθ θ̇² = F − b ż
//   m l cosθ z̈ + I θ̈ − m g l sinθ = 0
// F = −k ż + k α ω is evaluated inside each integrator stage with ω held
// constant over the 1 ms step (the −kż term is a viscous coupling), RK4.
// Rail ends: after a step, a cart past ±rail_half_length_m is put on the end
// stop and stopped (perfectly inelastic); the stop's impulse acts on the cart
// only, so the pole's generalised momentum m l cosθ ż + I θ̇ is conserved
// through the impact (the pole swings on). Counted by rail_hits(); step()
// still returns kOk.
// Depends on Eigen and iwpgpe/status.hpp only. Heap-free, exception-free.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "iwpgpe/status.hpp"
#include "iwpgpe/tasks/cart_pole_params.hpp"

namespace iwpgpe::tasks {

template <class Scalar>
class CartPolePlant {
 public:
  using Params = CartPoleParams<Scalar>;
  static constexpr Scalar kStep_s = Scalar(0.001);  ///< one control period, s
  static constexpr Scalar kPi = Scalar(3.14159265358979323846);

  /// Default parameters, hanging at rest at the rail centre. Cannot fail.
  CartPolePlant() noexcept : p_(default_cart_pole_params<Scalar>()) { reset_hanging(); }

  /// Replaces the parameters and resets to hanging. kNonFiniteInput / kInvalidConfig
  /// (non-positive mass, length, rail or gyro range; negative friction, gain or g)
  /// leave the plant unchanged. O(1).
  Status configure(const Params& p) noexcept;

  /// Cart at rest at z = 0, pole hanging at rest (θ = π). Cannot fail. O(1).
  void reset_hanging() noexcept { x_[0] = x_[1] = x_[3] = Scalar(0); x_[2] = kPi; }

  /// Sets an arbitrary state (z m, ż m/s, θ rad, θ̇ rad/s). kNonFiniteInput
  /// or kOutOfRange (|z| beyond the rail) leave the state unchanged. O(1).
  Status reset(Scalar z_m, Scalar zd_m_s, Scalar theta_rad, Scalar thetad_rad_s) noexcept;

  /// Advances 1 ms with the Wii remote's angular velocity ω (rad/s, held).
  /// NaN/Inf: kNonFiniteInput, state unchanged. |ω| > gyro_max_rad_s:
  /// saturated, stepped, kOutOfRange. Cost: 4 derivative evaluations
  /// (one sin/cos pair each), no memory.
  Status step(Scalar wii_angular_velocity_rad_s) noexcept;

  Scalar cart_position_m() const noexcept { return x_[0]; }
  Scalar cart_velocity_m_s() const noexcept { return x_[1]; }
  /// Pole angle wrapped into (−π, π], rad; 0 upright, ±π hanging. O(1).
  Scalar pole_angle_rad() const noexcept {
    Scalar a = std::remainder(x_[2], Scalar(2) * kPi);  // [−π, π]
    if (a <= -kPi) { a += Scalar(2) * kPi; }
    return a;
  }
  /// Continuous pole angle (no wrapping), rad; starts at π. O(1).
  Scalar pole_angle_unwrapped_rad() const noexcept { return x_[2]; }
  Scalar pole_rate_rad_s() const noexcept { return x_[3]; }

  /// Mechanical energy of cart + pole (kinetic + gravity, zero at the pivot
  /// height), J. Cannot fail. O(1).
  Scalar energy_J() const noexcept {
    const Scalar l = Scalar(0.5) * p_.pole_length_m;
    const Scalar inertia = p_.pole_mass_kg * p_.pole_length_m * p_.pole_length_m / Scalar(3);
    const Scalar c = std::cos(x_[2]);
    const Scalar zd = x_[1], td = x_[3];
    return Scalar(0.5) * (p_.cart_mass_kg + p_.pole_mass_kg) * zd * zd +
           p_.pole_mass_kg * l * c * zd * td + Scalar(0.5) * inertia * td * td +
           p_.pole_mass_kg * p_.gravity_m_s2 * l * c;
  }

  /// Generalised inertia of (z, θ) at the current θ: [[M+m, m l cosθ],
  /// [m l cosθ, mL²/3]] (kg, kg·m, kg·m²). Cannot fail. O(1).
  void mass_matrix(Eigen::Matrix<Scalar, 2, 2>& m_out) const noexcept {
    const Scalar l = Scalar(0.5) * p_.pole_length_m;
    const Scalar m12 = p_.pole_mass_kg * l * std::cos(x_[2]);
    m_out << p_.cart_mass_kg + p_.pole_mass_kg, m12, m12,
        p_.pole_mass_kg * p_.pole_length_m * p_.pole_length_m / Scalar(3);
  }
  /// Bias forces (centrifugal + gravity, MuJoCo's qfrc_bias convention):
  /// (−m l sinθ θ̇² N, −m g l sinθ N·m). Friction and drive excluded. O(1).
  void bias_forces(Eigen::Matrix<Scalar, 2, 1>& b_out) const noexcept {
    const Scalar l = Scalar(0.5) * p_.pole_length_m;
    const Scalar s = std::sin(x_[2]);
    b_out << -p_.pole_mass_kg * l * s * x_[3] * x_[3], -p_.pole_mass_kg * p_.gravity_m_s2 * l * s;
  }

  const Params& params() const noexcept { return p_; }
  const StatusCounters& counters() const noexcept { return counters_; }
  /// Number of steps that ended on a rail end stop.
  std::uint32_t rail_hits() const noexcept { return rail_hits_; }

 private:
  // ẋ for x = (z, ż, θ, θ̇) under the drive force k α ω (N).
  void derivative(const Scalar x[4], Scalar drive_N, Scalar dx[4]) const noexcept {
    const Scalar m = p_.pole_mass_kg;
    const Scalar l = Scalar(0.5) * p_.pole_length_m;
    const Scalar inertia = m * p_.pole_length_m * p_.pole_length_m / Scalar(3);
    const Scalar s = std::sin(x[2]);
    const Scalar c = std::cos(x[2]);
    const Scalar m11 = p_.cart_mass_kg + m;
    const Scalar m12 = m * l * c;
    const Scalar force =
        drive_N - (p_.coupling_gain_N_s_m + p_.cart_friction_N_s_m) * x[1] + m * l * s * x[3] * x[3];
    const Scalar torque = m * p_.gravity_m_s2 * l * s;
    const Scalar det = m11 * inertia - m12 * m12;  // > 0: (M+m)I − m²l²cos² ≥ M·I + m·(I − m l²) > 0
    dx[0] = x[1];
    dx[1] = (inertia * force - m12 * torque) / det;
    dx[2] = x[3];
    dx[3] = (m11 * torque - m12 * force) / det;
  }

  void apply_rail(Scalar x[4]) noexcept {
    const Scalar e = p_.rail_half_length_m;
    if (std::abs(x[0]) > e) {
      const Scalar m = p_.pole_mass_kg;
      const Scalar l = Scalar(0.5) * p_.pole_length_m;
      const Scalar inertia = m * p_.pole_length_m * p_.pole_length_m / Scalar(3);
      const bool into_stop = (x[0] > Scalar(0)) == (x[1] > Scalar(0));
      x[0] = x[0] > Scalar(0) ? e : -e;
      if (into_stop) {
        x[3] += m * l * std::cos(x[2]) * x[1] / inertia;  // p_θ conserved, ż → 0
        x[1] = Scalar(0);
      }
      if (rail_hits_ != UINT32_MAX) { ++rail_hits_; }
    }
  }

  Params p_;
  Scalar x_[4] = {};
  StatusCounters counters_;
  std::uint32_t rail_hits_ = 0;
};

// Member definitions out of the class, not inline: users of the shapes declared extern template below link the
// archive's copy (see pgpe_learner.hpp).

template <class Scalar>
Status CartPolePlant<Scalar>::configure(const Params& p) noexcept {
  const Scalar all[] = {p.cart_mass_kg,        p.pole_mass_kg,        p.pole_length_m,
                        p.cart_friction_N_s_m, p.coupling_gain_N_s_m, p.coupling_alpha_m_rad,
                        p.gravity_m_s2,        p.rail_half_length_m,  p.gyro_max_rad_s};
  for (const Scalar x : all) {
    if (!std::isfinite(x)) { return counters_.note(Status::kNonFiniteInput); }
  }
  if (!(p.cart_mass_kg > Scalar(0) && p.pole_mass_kg > Scalar(0) && p.pole_length_m > Scalar(0) &&
        p.cart_friction_N_s_m >= Scalar(0) && p.coupling_gain_N_s_m >= Scalar(0) && p.gravity_m_s2 >= Scalar(0) &&
        p.rail_half_length_m > Scalar(0) && p.gyro_max_rad_s > Scalar(0))) {
    return counters_.note(Status::kInvalidConfig);
  }
  p_ = p;
  reset_hanging();
  return counters_.note(Status::kOk);
}

template <class Scalar>
Status CartPolePlant<Scalar>::reset(Scalar z_m, Scalar zd_m_s, Scalar theta_rad, Scalar thetad_rad_s) noexcept {
  if (!std::isfinite(z_m) || !std::isfinite(zd_m_s) || !std::isfinite(theta_rad) || !std::isfinite(thetad_rad_s)) {
    return counters_.note(Status::kNonFiniteInput);
  }
  if (std::abs(z_m) > p_.rail_half_length_m) { return counters_.note(Status::kOutOfRange); }
  x_[0] = z_m;
  x_[1] = zd_m_s;
  x_[2] = theta_rad;
  x_[3] = thetad_rad_s;
  return counters_.note(Status::kOk);
}

template <class Scalar>
Status CartPolePlant<Scalar>::step(Scalar wii_angular_velocity_rad_s) noexcept {
  if (!std::isfinite(wii_angular_velocity_rad_s)) { return counters_.note(Status::kNonFiniteInput); }
  Scalar w = wii_angular_velocity_rad_s;
  const bool saturated = std::abs(w) > p_.gyro_max_rad_s;
  if (w > p_.gyro_max_rad_s) { w = p_.gyro_max_rad_s; }
  if (w < -p_.gyro_max_rad_s) { w = -p_.gyro_max_rad_s; }
  const Scalar drive_N = p_.coupling_gain_N_s_m * p_.coupling_alpha_m_rad * w;
  const Scalar h = kStep_s;
  Scalar k1[4], k2[4], k3[4], k4[4], y[4];
  derivative(x_, drive_N, k1);
  for (int i = 0; i < 4; ++i) { y[i] = x_[i] + Scalar(0.5) * h * k1[i]; }
  derivative(y, drive_N, k2);
  for (int i = 0; i < 4; ++i) { y[i] = x_[i] + Scalar(0.5) * h * k2[i]; }
  derivative(y, drive_N, k3);
  for (int i = 0; i < 4; ++i) { y[i] = x_[i] + h * k3[i]; }
  derivative(y, drive_N, k4);
  Scalar next[4];
  bool finite = true;
  for (int i = 0; i < 4; ++i) {
    next[i] = x_[i] + h / Scalar(6) * (k1[i] + Scalar(2) * k2[i] + Scalar(2) * k3[i] + k4[i]);
    finite = finite && std::isfinite(next[i]);
  }
  if (!finite) { return counters_.note(Status::kNonFiniteUpdate); }
  apply_rail(next);
  for (int i = 0; i < 4; ++i) { x_[i] = next[i]; }
  return counters_.note(saturated ? Status::kOutOfRange : Status::kOk);
}

// Compiled once into the iwpgpe::tasks archive (src/tasks/instantiations.cpp).
extern template class CartPolePlant<float>;
extern template class CartPolePlant<double>;

}  // namespace iwpgpe::tasks
