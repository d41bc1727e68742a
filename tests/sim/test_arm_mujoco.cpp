// Cross-check of sim/'s arm (CRBA, RNEA, kinematics, RK4) against MuJoCo on
// an MJCF model generated from the same parameter set.
#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include <cstdint>
#include <random>
#include <string>

#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_mujoco/mujoco_models.hpp"

namespace {

using Plant = iwpgpe::sim::ArmPlant<double>;
using JV = Plant::JointVector;

struct MujocoArm {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int hand = -1;
  MujocoArm() {
    std::string err;
    m = iwpgpe::sim::mujoco::load_mjcf(
        iwpgpe::sim::mujoco::arm_mjcf(iwpgpe::sim::default_arm_params<double>()), err);
    if (m != nullptr) {
      d = mj_makeData(m);
      hand = mj_name2id(m, mjOBJ_SITE, "hand");
    }
    INFO(err);
    REQUIRE(m != nullptr);
  }
  ~MujocoArm() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  void set(const JV& q, const JV& qd) {
    for (int i = 0; i < 5; ++i) {
      d->qpos[i] = q[i];
      d->qvel[i] = qd[i];
      d->qfrc_applied[i] = 0.0;
    }
    mj_forward(m, d);
  }
};

// ‖a − b‖ / max(‖b‖, floor): relative error with a floor for near-zero references.
double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor) {
  return (a - b).norm() / std::max(b.norm(), floor);
}

JV random_in_limits(std::mt19937_64& rng, const iwpgpe::sim::ArmParams<double>& p,
                    double margin_rad = 0.0) {
  JV q;
  for (int i = 0; i < 5; ++i) {
    std::uniform_real_distribution<double> u(p.position_min_rad[i] + margin_rad,
                                             p.position_max_rad[i] - margin_rad);
    q[i] = u(rng);
  }
  return q;
}

// What each comparison starts from: the MuJoCo model, the sim plant, its
// parameters and a stream of uniform numbers in [−1, 1] seeded with kSeed.
template <std::uint64_t kSeed>
struct ArmBench {
  MujocoArm mj;
  Plant plant;
  const iwpgpe::sim::ArmParams<double>& p = plant.params();
  std::mt19937_64 rng{kSeed};
  std::uniform_real_distribution<double> uv{-1.0, 1.0};
  /// Joint i's bound[i] × a fresh uniform number in [−1, 1], joints in order.
  JV scaled(const JV& bound) {
    JV v;
    for (int i = 0; i < 5; ++i) { v[i] = bound[i] * uv(rng); }
    return v;
  }
};

}  // namespace

TEST_CASE("arm model loads into MuJoCo with matching dimensions and masses") {
  MujocoArm mj;
  REQUIRE(mj.m->nq == 5);
  REQUIRE(mj.m->nv == 5);
  REQUIRE(mj.hand >= 0);
  const auto p = iwpgpe::sim::default_arm_params<double>();
  for (int i = 0; i < 5; ++i) {
    CHECK(mj.m->body_mass[i + 1] == Approx(p.link_mass_kg[static_cast<std::size_t>(i)]).epsilon(1e-12));
    CHECK(mj.m->dof_armature[i] == Approx(p.armature_kg_m2[i]).epsilon(1e-12));
  }
  CHECK(mj.m->opt.integrator == mjINT_RK4);
  CHECK(mj.m->opt.timestep == 0.001);
  CHECK(iwpgpe::sim::mujoco::mujoco_warning_count() == 0);
}

TEST_CASE_METHOD(ArmBench<20240611>, "arm mass matrix, bias forces, hand position, Jacobian and gyro match MuJoCo to 1e-9") {
  double worst_m = 0, worst_b = 0, worst_x = 0, worst_j = 0, worst_w = 0;
  for (int trial = 0; trial < 500; ++trial) {
    JV q = random_in_limits(rng, p);
    if (trial == 0) { q << 0, 0, 1.5707963267948966, 0, 0; }  // abduction 90°: flexion ∥ rotation axis
    const JV qd = scaled(p.velocity_max_rad_s);
    REQUIRE(plant.reset(q, qd) == iwpgpe::Status::kOk);
    mj.set(q, qd);

    Plant::JointMatrix m_sim;
    plant.mass_matrix(m_sim);
    Eigen::Matrix<double, 5, 5, Eigen::RowMajor> m_mj;
    mj_fullM(mj.m, m_mj.data(), mj.d->qM);
    worst_m = std::max(worst_m, rel_err(m_sim, m_mj, 1e-3));

    JV b_sim;
    plant.bias_forces(b_sim);
    const JV b_mj = Eigen::Map<const JV>(mj.d->qfrc_bias);
    worst_b = std::max(worst_b, rel_err(b_sim, b_mj, 1.0));

    const Eigen::Vector3d x_mj = Eigen::Map<const Eigen::Vector3d>(mj.d->site_xpos + 3 * mj.hand);
    worst_x = std::max(worst_x, rel_err(plant.hand_position_m(), x_mj, 1.0));

    Eigen::Matrix<double, 3, 5, Eigen::RowMajor> jp, jr;
    mj_jacSite(mj.m, mj.d, jp.data(), jr.data(), mj.hand);
    Plant::HandJacobian j_sim;
    plant.hand_jacobian(j_sim);
    Eigen::Matrix<double, 6, 5> j_mj;
    j_mj << jp, jr;
    worst_j = std::max(worst_j, rel_err(j_sim, j_mj, 1.0));

    double vel6[6];
    mj_objectVelocity(mj.m, mj.d, mjOBJ_SITE, mj.hand, vel6, 1);  // local frame: [rot; lin]
    worst_w = std::max(worst_w, rel_err(plant.hand_angular_velocity_local_rad_s(),
                                        Eigen::Map<const Eigen::Vector3d>(vel6), 1.0));
    // World-frame angular velocity = Jr q̇ (MuJoCo's rotational Jacobian).
    Eigen::Vector3d w_mj;
    w_mj.noalias() = jr * qd;
    worst_w = std::max(worst_w, rel_err(plant.hand_angular_velocity_rad_s(), w_mj, 1.0));
  }
  INFO("worst relative errors: M " << worst_m << ", bias " << worst_b << ", hand " << worst_x
                                   << ", Jacobian " << worst_j << ", gyro " << worst_w);
  CHECK(worst_m <= 1e-9);
  CHECK(worst_b <= 1e-9);
  CHECK(worst_x <= 1e-9);
  CHECK(worst_j <= 1e-9);
  CHECK(worst_w <= 1e-9);
}

TEST_CASE_METHOD(ArmBench<7>, "arm forward dynamics (M, bias, damping) matches MuJoCo's qacc to 1e-9") {
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const JV q = random_in_limits(rng, p);
    JV qd, tau;
    for (int i = 0; i < 5; ++i) {
      qd[i] = p.velocity_max_rad_s[i] * uv(rng);
      tau[i] = p.torque_max_Nm[i] * uv(rng);
    }
    JV qdd;
    REQUIRE(plant.dynamics().forward(q, qd, tau, qdd) == iwpgpe::Status::kOk);
    mj.set(q, qd);
    for (int i = 0; i < 5; ++i) { mj.d->qfrc_applied[i] = tau[i]; }
    mj_forward(mj.m, mj.d);
    worst = std::max(worst, rel_err(qdd, Eigen::Map<const JV>(mj.d->qacc), 1.0));
  }
  INFO("worst relative qacc error " << worst);
  CHECK(worst <= 1e-9);
}

TEST_CASE_METHOD(ArmBench<99>, "1 s closed-loop PD trajectory matches MuJoCo RK4 at 1 ms to 1e-9 rad") {
  const double kp = 100.0, kd = 20.0;
  double worst_q = 0, worst_qd = 0, travelled = 0;
  for (int run = 0; run < 5; ++run) {
    const JV q0 = random_in_limits(rng, p, 0.6);
    JV goal;  // a move of up to ±0.4 rad per joint: within the torque limits
    for (int i = 0; i < 5; ++i) { goal[i] = q0[i] + 0.4 * uv(rng); }
    REQUIRE(plant.reset(q0, JV::Zero()) == iwpgpe::Status::kOk);
    mj.set(q0, JV::Zero());
    for (int t = 0; t < 1000; ++t) {
      const JV tau = kp * (goal - plant.position_rad()) - kd * plant.velocity_rad_s();
      for (int i = 0; i < 5; ++i) { mj.d->qfrc_applied[i] = tau[i]; }
      mj_step(mj.m, mj.d);
      REQUIRE(plant.step(tau) == iwpgpe::Status::kOk);
      const JV q_mj = Eigen::Map<const JV>(mj.d->qpos);
      const JV qd_mj = Eigen::Map<const JV>(mj.d->qvel);
      worst_q = std::max(worst_q, (plant.position_rad() - q_mj).cwiseAbs().maxCoeff());
      worst_qd = std::max(worst_qd, (plant.velocity_rad_s() - qd_mj).cwiseAbs().maxCoeff());
    }
    travelled = std::max(travelled, (plant.position_rad() - q0).cwiseAbs().maxCoeff());
  }
  REQUIRE(plant.limit_events() == 0);  // the comparison is valid only without sim-side limits
  INFO("worst |Δq| " << worst_q << " rad, worst |Δq̇| " << worst_qd << " rad/s, max travel " << travelled);
  CHECK(travelled > 0.1);  // the trajectories actually moved
  CHECK(worst_q <= 1e-9);
  CHECK(worst_qd <= 1e-8);
}
