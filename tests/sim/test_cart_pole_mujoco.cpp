// Cross-check of sim/'s cart-pole (Lagrange equations, drive F = −k(ż − αω),
// RK4) against MuJoCo on an MJCF cart-pole with the same parameters.
#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>

#include "iwpgpe/tasks/cart_pole_plant.hpp"
#include "iwpgpe_mujoco/mujoco_models.hpp"

namespace {

using Plant = iwpgpe::tasks::CartPolePlant<double>;

struct MujocoCartPole {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  MujocoCartPole() {
    std::string err;
    m = iwpgpe::sim::mujoco::load_mjcf(
        iwpgpe::sim::mujoco::cart_pole_mjcf(iwpgpe::tasks::default_cart_pole_params<double>()), err);
    INFO(err);
    REQUIRE(m != nullptr);
    d = mj_makeData(m);
  }
  ~MujocoCartPole() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
};

}  // namespace

TEST_CASE("cart-pole mass matrix and bias forces match MuJoCo to 1e-9") {
  MujocoCartPole mj;
  REQUIRE(mj.m->nv == 2);
  Plant plant;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_m = 0, worst_b = 0, worst_a = 0;
  const auto& p = plant.params();
  for (int trial = 0; trial < 500; ++trial) {
    const double z = 2.0 * u(rng), zd = 3.0 * u(rng), th = 4.0 * u(rng), thd = 10.0 * u(rng);
    REQUIRE(plant.reset(z, zd, th, thd) == iwpgpe::Status::kOk);
    mj.d->qpos[0] = z; mj.d->qpos[1] = th; mj.d->qvel[0] = zd; mj.d->qvel[1] = thd;
    const double w = 5.0 * u(rng);
    mj.d->qfrc_applied[0] = p.coupling_gain_N_s_m * p.coupling_alpha_m_rad * w;
    mj_forward(mj.m, mj.d);
    Eigen::Matrix2d m_sim;
    plant.mass_matrix(m_sim);
    Eigen::Matrix<double, 2, 2, Eigen::RowMajor> m_mj;
    mj_fullM(mj.m, m_mj.data(), mj.d->qM);
    worst_m = std::max(worst_m, (m_sim - m_mj).norm() / m_mj.norm());
    Eigen::Vector2d b_sim;
    plant.bias_forces(b_sim);
    const Eigen::Vector2d b_mj(mj.d->qfrc_bias[0], mj.d->qfrc_bias[1]);
    worst_b = std::max(worst_b, (b_sim - b_mj).norm() / std::max(b_mj.norm(), 1.0));
    // Accelerations through one step's first RK stage are checked by the
    // trajectory test; here compare ẍ from the equations directly.
    const Eigen::Vector2d f(mj.d->qfrc_applied[0] - (p.coupling_gain_N_s_m + p.cart_friction_N_s_m) * zd, 0.0);
    const Eigen::Vector2d acc = m_sim.ldlt().solve(f - b_sim);
    const Eigen::Vector2d a_mj(mj.d->qacc[0], mj.d->qacc[1]);
    worst_a = std::max(worst_a, (acc - a_mj).norm() / std::max(a_mj.norm(), 1.0));
  }
  INFO("worst relative errors: M " << worst_m << ", bias " << worst_b << ", qacc " << worst_a);
  CHECK(worst_m <= 1e-9);
  CHECK(worst_b <= 1e-9);
  CHECK(worst_a <= 1e-9);
}

TEST_CASE("1 s Wii-driven cart-pole trajectory from hanging matches MuJoCo RK4 to 1e-9") {
  MujocoCartPole mj;
  Plant plant;
  const auto& p = plant.params();
  plant.reset_hanging();
  mj.d->qpos[1] = plant.pole_angle_unwrapped_rad();  // θ = π: hanging
  double worst = 0, max_swing = 0;
  for (int t = 0; t < 1000; ++t) {
    const double time_s = 0.001 * t;
    // A remote being swung: two tones, ±0.5 rad/s.
    const double w = 0.3 * std::sin(2.0 * M_PI * 1.7 * time_s) + 0.2 * std::sin(2.0 * M_PI * 3.1 * time_s + 0.4);
    mj.d->qfrc_applied[0] = p.coupling_gain_N_s_m * p.coupling_alpha_m_rad * w;
    mj_step(mj.m, mj.d);
    REQUIRE(plant.step(w) == iwpgpe::Status::kOk);
    worst = std::max({worst, std::abs(plant.cart_position_m() - mj.d->qpos[0]),
                      std::abs(plant.pole_angle_unwrapped_rad() - mj.d->qpos[1]),
                      std::abs(plant.cart_velocity_m_s() - mj.d->qvel[0]) * 0.1,
                      std::abs(plant.pole_rate_rad_s() - mj.d->qvel[1]) * 0.1});
    max_swing = std::max(max_swing, std::abs(plant.pole_angle_unwrapped_rad() - M_PI));
  }
  REQUIRE(plant.rail_hits() == 0);
  INFO("worst |Δ| (m, rad; rates ×0.1 s) " << worst << ", max swing " << max_swing << " rad");
  CHECK(max_swing > 0.1);  // the pole really swung
  CHECK(worst <= 1e-9);
}
