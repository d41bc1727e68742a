// Physics sanity tests of the cart-pole plant and the Wii rig.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "iwpgpe/tasks/cart_pole_task.hpp"
#include "iwpgpe/tasks/cart_pole_plant.hpp"
#include "iwpgpe_sim/wii_cart_pole_rig.hpp"

namespace {
using iwpgpe::Status;
using Plant = iwpgpe::tasks::CartPolePlant<double>;
}  // namespace

TEST_CASE("unforced frictionless cart-pole conserves energy over 10 s (RK4)") {
  auto p = iwpgpe::tasks::default_cart_pole_params<double>();
  p.coupling_gain_N_s_m = 0.0;
  p.cart_friction_N_s_m = 0.0;
  p.rail_half_length_m = 1e3;
  Plant plant;
  REQUIRE(plant.configure(p) == Status::kOk);
  REQUIRE(plant.reset(0.0, 0.5, 0.3, 2.0) == Status::kOk);  // near upright: it falls and swings through
  const double e0 = plant.energy_J();
  double worst = 0, max_rate = 0;
  for (int t = 0; t < 10000; ++t) {
    REQUIRE(plant.step(0.0) == Status::kOk);
    worst = std::max(worst, std::abs(plant.energy_J() - e0));
    max_rate = std::max(max_rate, std::abs(plant.pole_rate_rad_s()));
  }
  // Same order argument as for the arm: E_scale · (T/τ) · (h/τ)⁴, τ = 1/max|θ̇|,
  // E_scale = m g L (the pole's energy range).
  const double tau_s = 1.0 / max_rate;
  const double bound = p.pole_mass_kg * p.gravity_m_s2 * p.pole_length_m * (10.0 / tau_s) *
                       std::pow(1e-3 / tau_s, 4.0);
  INFO("max |ΔE| " << worst << " J, bound " << bound << " J, max |θ̇| " << max_rate);
  CHECK(max_rate > 5.0);
  CHECK(worst <= bound);
}

TEST_CASE("constant remote rate drives the cart to ż = kαω/(k + b)") {
  Plant plant;
  const auto& p = plant.params();
  const double w = 0.05;
  for (int t = 0; t < 1000; ++t) { REQUIRE(plant.step(w) == Status::kOk); }
  const double expect = p.coupling_gain_N_s_m * p.coupling_alpha_m_rad * w /
                        (p.coupling_gain_N_s_m + p.cart_friction_N_s_m);
  INFO("ż " << plant.cart_velocity_m_s() << " expected " << expect);
  CHECK(plant.cart_velocity_m_s() == Approx(expect).epsilon(0.02));
  CHECK(plant.cart_position_m() > 0.0);
}

TEST_CASE("rail ends stop the cart, the pole keeps its generalised momentum") {
  Plant plant;
  const auto& p = plant.params();
  const double e = p.rail_half_length_m;
  for (int t = 0; t < 3000; ++t) {
    REQUIRE(plant.step(2.0) == Status::kOk);  // ż → 10 m/s: hits the end in ~0.25 s
    REQUIRE(std::abs(plant.cart_position_m()) <= e);
    REQUIRE(std::isfinite(plant.pole_rate_rad_s()));
  }
  CHECK(plant.rail_hits() > 0);
  CHECK(plant.cart_position_m() == e);
  CHECK(plant.cart_velocity_m_s() == 0.0);

  // One impact in isolation: p_θ = m l cosθ ż + I θ̇ is unchanged by it.
  Plant hit;
  const double th = 2.5, zd = 3.0, thd = 1.0;
  REQUIRE(hit.reset(e - 1e-4, zd, th, thd) == Status::kOk);
  const double l = 0.5 * p.pole_length_m;
  const double inertia = p.pole_mass_kg * p.pole_length_m * p.pole_length_m / 3.0;
  REQUIRE(hit.step(0.0) == Status::kOk);
  CHECK(hit.rail_hits() == 1);
  CHECK(hit.cart_velocity_m_s() == 0.0);
  const double p_before = p.pole_mass_kg * l * std::cos(th) * zd + inertia * thd;
  const double p_after = inertia * hit.pole_rate_rad_s();
  CHECK(p_after == Approx(p_before).epsilon(0.02));  // one 1 ms step of dynamics in between
  CHECK(std::abs(hit.pole_rate_rad_s() - thd) > 0.5);  // the impact really kicked the pole
  CHECK(hit.reset(e + 0.1, 0.0, 0.0, 0.0) == Status::kOutOfRange);
}

TEST_CASE("cart-pole rejects NaN/Inf, saturates the gyro range, wraps the angle") {
  Plant plant;
  for (int t = 0; t < 10; ++t) { REQUIRE(plant.step(0.3) == Status::kOk); }
  const double z = plant.cart_position_m(), th = plant.pole_angle_unwrapped_rad();
  CHECK(plant.step(std::nan("")) == Status::kNonFiniteInput);
  CHECK(plant.step(std::numeric_limits<double>::infinity()) == Status::kNonFiniteInput);
  CHECK(plant.reset(std::nan(""), 0, 0, 0) == Status::kNonFiniteInput);
  CHECK(plant.cart_position_m() == z);
  CHECK(plant.pole_angle_unwrapped_rad() == th);

  Plant a, b;
  const double wmax = a.params().gyro_max_rad_s;
  CHECK(a.step(10.0 * wmax) == Status::kOutOfRange);
  CHECK(b.step(wmax) == Status::kOk);
  CHECK(a.cart_velocity_m_s() == b.cart_velocity_m_s());
  CHECK(a.counters().count(Status::kOutOfRange) == 1);

  Plant w;
  CHECK(w.pole_angle_rad() == Approx(M_PI));  // hanging
  for (const double raw : {0.1, -0.1, 3.0, -3.0, 3.0 + 2 * M_PI, -3.0 - 4 * M_PI, 7 * M_PI}) {
    REQUIRE(w.reset(0.0, 0.0, raw, 0.0) == Status::kOk);
    const double a_rad = w.pole_angle_rad();
    CHECK(a_rad > -M_PI);
    CHECK(a_rad <= M_PI);
    CHECK(std::cos(a_rad) == Approx(std::cos(raw)).margin(1e-12));
    CHECK(std::sin(a_rad) == Approx(std::sin(raw)).margin(1e-12));
  }
  auto bad = iwpgpe::tasks::default_cart_pole_params<double>();
  bad.pole_length_m = -1.0;
  CHECK(w.configure(bad) == Status::kInvalidConfig);
}

TEST_CASE("Wii rig: elbow swing gives ω > 0 on the hand-frame z axis and pushes the cart to +z") {
  using Rig = iwpgpe::sim::WiiCartPoleRig<double>;
  using Task = iwpgpe::tasks::CartPoleTask<double>;
  Rig rig;
  REQUIRE(rig.reset(Task::start_posture_rad()) == Status::kOk);
  CHECK(rig.cart_pole().pole_angle_rad() == Approx(M_PI));
  CHECK(rig.wii_angular_velocity_rad_s() == 0.0);
  Rig::JointVector tau = Rig::JointVector::Zero();
  double w_sum = 0, max_zd = 0;
  for (int t = 0; t < 200; ++t) {
    // Gravity-ish hold on the shoulder, a positive elbow flexion torque.
    const auto& q = rig.arm().position_rad();
    tau = 200.0 * (Task::start_posture_rad() - q) - 20.0 * rig.arm().velocity_rad_s();
    tau[4] = 20.0;
    REQUIRE(rig.wii_angular_velocity_rad_s() ==
            rig.arm().hand_angular_velocity_local_rad_s()[Rig::kGyroAxis]);
    w_sum += rig.wii_angular_velocity_rad_s();
    REQUIRE(rig.step(tau) == Status::kOk);
    max_zd = std::max(max_zd, rig.cart_pole().cart_velocity_m_s());
  }
  CHECK(w_sum > 0.0);
  CHECK(rig.cart_pole().cart_position_m() > 0.0);
  CHECK(max_zd > 0.1);

  const double z = rig.cart_pole().cart_position_m();
  tau[1] = std::nan("");
  CHECK(rig.step(tau) == Status::kNonFiniteInput);
  CHECK(rig.cart_pole().cart_position_m() == z);
  CHECK(rig.arm().position_rad().allFinite());
}
