// Physics sanity tests of the arm plant: energy, PD under gravity, limits,
// bad commands, conditioning, reachability of the paper's target, float.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "iwpgpe/tasks/reaching_task.hpp"
#include "iwpgpe_sim/arm_plant.hpp"

namespace {

using iwpgpe::Status;
template <class S>
using Plant = iwpgpe::sim::ArmPlant<S>;
using JV = Plant<double>::JointVector;

// Frictionless, effectively unlimited copy of the default arm.
iwpgpe::sim::ArmParams<double> free_params() {
  auto p = iwpgpe::sim::default_arm_params<double>();
  p.damping_Nm_s_rad.setZero();
  p.position_min_rad.setConstant(-1e3);
  p.position_max_rad.setConstant(1e3);
  p.velocity_max_rad_s.setConstant(1e3);
  return p;
}

}  // namespace

TEST_CASE("unforced frictionless arm conserves energy over 10 s (RK4, 4th order)") {
  Plant<double> plant;
  REQUIRE(plant.configure(free_params()) == Status::kOk);
  JV q0, qd0;
  q0 << 0.3, 1.2, 0.8, -0.4, 1.0;
  qd0 << 1.0, -2.0, 1.5, 2.0, -3.0;
  REQUIRE(plant.reset(q0, qd0) == Status::kOk);
  const double e0 = plant.energy_J();
  double worst = 0, max_rate = 0;
  for (int t = 0; t < 10000; ++t) {
    REQUIRE(plant.step(JV::Zero()) == Status::kOk);
    worst = std::max(worst, std::abs(plant.energy_J() - e0));
    max_rate = std::max(max_rate, plant.velocity_rad_s().cwiseAbs().maxCoeff());
  }
  // RK4's global error is O(h⁴): with the fastest time scale of the motion
  // τ = 1/max|q̇| the energy error over T = 10 s is of order
  // E_kin · (T/τ) · (h/τ)⁴. A second-order scheme would sit near
  // E_kin · (T/τ) · (h/τ)², ~10⁴ times above this bound.
  REQUIRE(plant.reset(q0, JV::Zero()) == Status::kOk);
  const double kinetic0 = e0 - plant.energy_J();
  const double tau_s = 1.0 / max_rate;
  const double bound = kinetic0 * (10.0 / tau_s) * std::pow(1e-3 / tau_s, 4.0);
  INFO("max |ΔE| " << worst << " J, bound " << bound << " J, E_kin(0) " << kinetic0
                    << " J, max rate " << max_rate);
  CHECK(max_rate > 3.0);  // a vigorous, non-trivial motion
  CHECK(worst <= bound);

  // The same motion with the default joint friction loses energy: the energy
  // function and the damping are both live.
  auto damped = free_params();
  damped.damping_Nm_s_rad = iwpgpe::sim::default_arm_params<double>().damping_Nm_s_rad;
  REQUIRE(plant.configure(damped) == Status::kOk);
  REQUIRE(plant.reset(q0, qd0) == Status::kOk);
  for (int t = 0; t < 1000; ++t) { REQUIRE(plant.step(JV::Zero()) == Status::kOk); }
  CHECK(plant.energy_J() < e0 - 1.0);
}

TEST_CASE("float arm tracks the double plant over a 1 s PD trajectory") {
  Plant<float> pf;
  Plant<double> pd;
  JV q0, qd0;
  q0 << 0.3, 1.2, 0.8, -0.4, 1.0;
  qd0 << 0.5, -1.0, 1.0, 1.0, -1.0;
  REQUIRE(pd.reset(q0, qd0) == Status::kOk);
  REQUIRE(pf.reset(q0.cast<float>(), qd0.cast<float>()) == Status::kOk);
  JV goal;
  goal << 0.2, 0.9, 0.5, 0.0, 1.2;
  double worst = 0;
  for (int t = 0; t < 1000; ++t) {
    const JV tau = 80.0 * (goal - pd.position_rad()) - 10.0 * pd.velocity_rad_s();
    const auto tauf = (80.0F * (goal.cast<float>() - pf.position_rad()) - 10.0F * pf.velocity_rad_s()).eval();
    REQUIRE(pd.step(tau) == Status::kOk);
    REQUIRE(pf.step(tauf) == Status::kOk);
    worst = std::max(worst, (pf.position_rad().cast<double>() - pd.position_rad()).cwiseAbs().maxCoeff());
  }
  INFO("worst float/double difference " << worst << " rad");
  CHECK(worst < 1e-4);
  CHECK((pd.position_rad() - q0).norm() > 0.1);
}

TEST_CASE("PD control holds a posture under gravity at the predicted static offset") {
  Plant<double> plant;
  const JV goal = iwpgpe::tasks::ReachingTask<double>::start_posture_rad() + JV(0.2, 0.6, 0.3, 0.2, 0.5);
  REQUIRE(plant.reset(goal, JV::Zero()) == Status::kOk);
  const double kp = 400.0, kd = 40.0;
  for (int t = 0; t < 3000; ++t) {
    const JV tau = kp * (goal - plant.position_rad()) - kd * plant.velocity_rad_s();
    REQUIRE(plant.step(tau) == Status::kOk);
  }
  JV g;
  plant.bias_forces(g);  // at rest: gravity only
  const JV offset = goal - plant.position_rad();
  INFO("offset " << offset.transpose() << "  g/kp " << (g / kp).transpose());
  CHECK(plant.velocity_rad_s().norm() < 1e-6);
  CHECK((kp * offset - g).norm() < 1e-4);  // static equilibrium: K_P e = g(q)
  CHECK(offset.cwiseAbs().maxCoeff() < 0.05);
  CHECK(g.norm() > 1.0);  // gravity really loads the arm
}

TEST_CASE("joint position, velocity and torque limits are respected") {
  Plant<double> plant;
  const auto& p = plant.params();
  REQUIRE(plant.reset(JV::Zero(), JV::Zero()) == Status::kOk);
  for (int t = 0; t < 2000; ++t) {
    const JV tau = t < 1000 ? p.torque_max_Nm : JV(-p.torque_max_Nm);
    REQUIRE(plant.step(tau) == Status::kOk);  // exactly at the limit: not out of range
    for (int i = 0; i < 5; ++i) {
      REQUIRE(plant.position_rad()[i] >= p.position_min_rad[i]);
      REQUIRE(plant.position_rad()[i] <= p.position_max_rad[i]);
      REQUIRE(std::abs(plant.velocity_rad_s()[i]) <= p.velocity_max_rad_s[i]);
    }
  }
  CHECK(plant.limit_events() > 0);
  CHECK(plant.position_rad().allFinite());

  // Over-limit torque: saturated (same motion as the limit itself), kOutOfRange.
  Plant<double> a, b;
  JV q0;
  q0 << 0.1, 0.5, 0.5, 0.0, 1.0;
  REQUIRE(a.reset(q0, JV::Zero()) == Status::kOk);
  REQUIRE(b.reset(q0, JV::Zero()) == Status::kOk);
  JV over = 10.0 * p.torque_max_Nm;
  over[3] = -over[3];
  JV at = p.torque_max_Nm;
  at[3] = -at[3];
  CHECK(a.step(over) == Status::kOutOfRange);
  CHECK(b.step(at) == Status::kOk);
  CHECK(a.position_rad() == b.position_rad());
  CHECK(a.velocity_rad_s() == b.velocity_rad_s());
  CHECK(a.counters().count(Status::kOutOfRange) == 1);
}

TEST_CASE("NaN/Inf commands and states are rejected and never reach the state") {
  Plant<double> plant;
  JV q0;
  q0 << 0.1, 0.5, 0.5, 0.0, 1.0;
  REQUIRE(plant.reset(q0, JV::Zero()) == Status::kOk);
  REQUIRE(plant.step(JV::Constant(1.0)) == Status::kOk);
  const JV q = plant.position_rad(), qd = plant.velocity_rad_s();
  JV bad = JV::Zero();
  bad[2] = std::nan("");
  CHECK(plant.step(bad) == Status::kNonFiniteInput);
  bad[2] = std::numeric_limits<double>::infinity();
  CHECK(plant.step(bad) == Status::kNonFiniteInput);
  CHECK(plant.reset(bad, JV::Zero()) == Status::kNonFiniteInput);
  CHECK(plant.reset(JV::Zero(), bad) == Status::kNonFiniteInput);
  CHECK(plant.reset(JV::Constant(10.0), JV::Zero()) == Status::kOutOfRange);
  CHECK(plant.reset(JV::Zero(), JV::Constant(100.0)) == Status::kOutOfRange);
  CHECK(plant.position_rad() == q);
  CHECK(plant.velocity_rad_s() == qd);
  CHECK(plant.counters().count(Status::kNonFiniteInput) == 4);
  CHECK(plant.counters().count(Status::kOutOfRange) == 2);

  auto p = iwpgpe::sim::default_arm_params<double>();
  p.link_mass_kg[1] = 0.0;
  CHECK(plant.configure(p) == Status::kInvalidConfig);
  p.link_mass_kg[1] = std::nan("");
  CHECK(plant.configure(p) == Status::kNonFiniteInput);
  CHECK(plant.position_rad() == q);
}

TEST_CASE("mass matrix is symmetric and well conditioned at every posture, aligned shoulder axes included") {
  Plant<double> plant;
  const auto& p = plant.params();
  std::mt19937_64 rng(3);
  double worst_cond = 0, min_eig = 1e9;
  for (int trial = 0; trial < 2000; ++trial) {
    JV q;
    for (int i = 0; i < 5; ++i) {
      q[i] = std::uniform_real_distribution<double>(p.position_min_rad[i], p.position_max_rad[i])(rng);
    }
    if (trial % 4 == 0) { q[2] = 1.5707963267948966; }  // flexion axis ∥ humeral rotation axis
    REQUIRE(plant.reset(q, JV::Zero()) == Status::kOk);
    Plant<double>::JointMatrix m;
    plant.mass_matrix(m);
    REQUIRE((m - m.transpose()).norm() == 0.0);
    const Eigen::SelfAdjointEigenSolver<Plant<double>::JointMatrix> es(m);
    min_eig = std::min(min_eig, es.eigenvalues().minCoeff());
    worst_cond = std::max(worst_cond, es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff());
  }
  INFO("min eigenvalue " << min_eig << " kg·m², worst condition number " << worst_cond);
  CHECK(min_eig >= p.armature_kg_m2.minCoeff());  // rigid part is PSD, armature lifts it
  CHECK(worst_cond < 200.0);
}

TEST_CASE("the paper's target p_T is reachable: a pose within limits puts the hand within 1 cm") {
  using Task = iwpgpe::tasks::ReachingTask<double>;
  Plant<double> plant;
  const auto& p = plant.params();
  JV q = Task::start_posture_rad();
  REQUIRE(plant.reset(q, JV::Zero()) == Status::kOk);
  const double start_dist = (plant.hand_position_m() - Task::target_m()).norm();
  // Damped least-squares IK on the hand position, clamped to the joint limits.
  for (int it = 0; it < 200; ++it) {
    REQUIRE(plant.reset(q, JV::Zero()) == Status::kOk);
    const Eigen::Vector3d e = Task::target_m() - plant.hand_position_m();
    Plant<double>::HandJacobian j;
    plant.hand_jacobian(j);
    const Eigen::Matrix<double, 3, 5> jp = j.topRows<3>();
    const Eigen::Matrix3d a = jp * jp.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    q += jp.transpose() * a.ldlt().solve(e);
    q = q.cwiseMax(p.position_min_rad).cwiseMin(p.position_max_rad);
  }
  REQUIRE(plant.reset(q, JV::Zero()) == Status::kOk);
  const double dist = (plant.hand_position_m() - Task::target_m()).norm();
  INFO("start distance " << start_dist << " m; reaching pose " << q.transpose() << " rad; hand "
                         << plant.hand_position_m().transpose() << " m; distance " << dist << " m");
  CHECK(start_dist > 0.5);  // the task is not solved at the start
  CHECK(dist < 0.01);
  double r = 0;
  REQUIRE(Task::reward(plant.hand_position_m(), q, q, r) == Status::kOk);
  CHECK(r > std::exp(-10.0 * 1e-4));
}

TEST_CASE("hand kinematics: zero posture hangs the hand straight below the shoulder") {
  Plant<double> plant;
  const auto& p = plant.params();
  Eigen::Vector3d expect = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 5; ++i) { expect += p.joint_offset_m[i]; }
  expect += p.hand_offset_m;
  CHECK((plant.hand_position_m() - expect).norm() < 1e-15);
  CHECK(plant.hand_position_m().y() < p.joint_offset_m[1].y() - 0.5);  // below the shoulder
  CHECK(plant.hand_position_m().z() < 0.0);                           // left side
  // Elbow flexion moves the hand forward (+x) and gives a +z hand rate.
  JV q = JV::Zero(), qd = JV::Zero();
  q[4] = 0.5;
  qd[4] = 1.0;
  REQUIRE(plant.reset(q, qd) == Status::kOk);
  CHECK(plant.hand_position_m().x() > 0.1);
  CHECK(plant.hand_angular_velocity_local_rad_s().z() == Approx(1.0));
}
