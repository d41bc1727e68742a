// The task definitions in lib/include/iwpgpe/tasks (features, rewards,
// constants, the arm's kinematic model).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <type_traits>

#include "iwpgpe/tasks/arm_model.hpp"
#include "iwpgpe/tasks/cart_pole_task.hpp"
#include "iwpgpe/tasks/reaching_task.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe_sim/arm_plant.hpp"

using iwpgpe::Status;

TEMPLATE_TEST_CASE("reaching task: dimensions, features and reward", "", float, double) {
  using T = iwpgpe::tasks::ReachingTask<TestType>;
  STATIC_REQUIRE(T::kFeatures == 11);
  STATIC_REQUIRE(T::kActions == 5);
  STATIC_REQUIRE(T::kParams == 55);
  STATIC_REQUIRE(T::kTicks == 1000);
  CHECK(T::kGamma == TestType(0.999));
  typename T::JointVector q, qd;
  q << 1, 2, 3, 4, 5;
  qd << 6, 7, 8, 9, 10;
  typename T::FeatureVector phi;
  REQUIRE(T::features(q, qd, phi) == Status::kOk);
  for (int i = 0; i < 10; ++i) { CHECK(phi[i] == TestType(i + 1)); }
  CHECK(phi[10] == TestType(1));

  TestType r = -1;
  REQUIRE(T::reward(T::target_m(), q, q, r) == Status::kOk);
  CHECK(r == TestType(1));
  typename T::Vector3 hand = T::target_m();
  hand.x() += TestType(0.1);
  typename T::JointVector des = q;
  des[0] += TestType(2);
  REQUIRE(T::reward(hand, q, des, r) == Status::kOk);
  CHECK(r == Approx(std::exp(-10.0 * 0.01) - 0.0005 * 4.0).epsilon(1e-5));

  typename T::JointVector bad = q;
  bad[1] = std::numeric_limits<TestType>::quiet_NaN();
  const TestType before = r;
  CHECK(T::reward(hand, bad, des, r) == Status::kNonFiniteInput);
  CHECK(r == before);
  const auto phi_before = phi;
  CHECK(T::features(q, bad, phi) == Status::kNonFiniteInput);
  CHECK(phi == phi_before);
}

TEMPLATE_TEST_CASE("reaching reward refuses every non-finite input and an overflowing distance", "", float,
                   double) {
  using T = iwpgpe::tasks::ReachingTask<TestType>;
  const TestType inf = std::numeric_limits<TestType>::infinity();
  const TestType nan = std::numeric_limits<TestType>::quiet_NaN();
  const TestType huge = std::numeric_limits<TestType>::max() / 4;
  typename T::JointVector q = T::start_posture_rad();
  for (TestType v : {inf, -inf, nan, huge}) {
    for (int which = 0; which < 3; ++which) {
      for (int i = 0; i < 3; ++i) {  // every input, a few coefficients each
        typename T::Vector3 hand = T::target_m();
        typename T::JointVector pos = q;
        typename T::JointVector des = q;
        if (which == 0) { hand[i] = v; }
        if (which == 1) { pos[i] = v; }
        if (which == 2) { des[i + 2] = v; }
        TestType r = 7;
        INFO("value " << v << " input " << which << " index " << i);
        CHECK(T::reward(hand, pos, des, r) == Status::kNonFiniteInput);
        CHECK(r == TestType(7));
      }
    }
  }
  typename T::JointVector both = q;  // +Inf − +Inf: NaN, refused too
  both[0] = inf;
  TestType r = 7;
  CHECK(T::reward(T::target_m(), both, both, r) == Status::kNonFiniteInput);
}

TEMPLATE_TEST_CASE("cart-pole task: dimensions, features and reward", "", float, double) {
  using T = iwpgpe::tasks::CartPoleTask<TestType>;
  STATIC_REQUIRE(T::kFeatures == 15);
  STATIC_REQUIRE(T::kActions == 5);
  STATIC_REQUIRE(T::kParams == 75);
  typename T::JointVector q, qd;
  q << 1, 2, 3, 4, 5;
  qd << 6, 7, 8, 9, 10;
  typename T::FeatureVector phi;
  REQUIRE(T::features(q, qd, TestType(0.25), TestType(-0.5), TestType(3), TestType(-2), phi) == Status::kOk);
  const TestType expect[15] = {1, 2, 3, 4, 5, TestType(0.25), 3, 6, 7, 8, 9, 10, TestType(-0.5), -2, 1};
  for (int i = 0; i < 15; ++i) { CHECK(phi[i] == expect[i]); }

  TestType r = -1;
  REQUIRE(T::reward(TestType(0), TestType(0), q, q, r) == Status::kOk);
  CHECK(r == TestType(1));
  REQUIRE(T::reward(TestType(0.5), TestType(1), q, q, r) == Status::kOk);
  CHECK(r == Approx(std::exp(-1.25)).epsilon(1e-6));
  // Hanging is the worst pose; ±π give the same reward.
  TestType r_pi = 0, r_mpi = 0;
  REQUIRE(T::reward(TestType(0), T::kStartPoleAngle_rad, q, q, r_pi) == Status::kOk);
  CHECK(T::reward(TestType(0), -T::kStartPoleAngle_rad, q, q, r_mpi) == Status::kOutOfRange);
  REQUIRE(T::reward(TestType(0), -T::kStartPoleAngle_rad + TestType(1e-3), q, q, r_mpi) == Status::kOk);
  CHECK(r_pi < TestType(1e-4));
  CHECK(r_mpi == Approx(r_pi).epsilon(0.01));
  CHECK(T::features(q, qd, TestType(0), TestType(0), TestType(4), TestType(0), phi) == Status::kOutOfRange);
  CHECK(T::features(q, qd, std::numeric_limits<TestType>::infinity(), TestType(0), TestType(0), TestType(0),
                    phi) == Status::kNonFiniteInput);
  CHECK(T::kCouplingGain_N_s_m == TestType(100));
  CHECK(T::kCouplingAlpha_m_rad == TestType(5));
}

TEMPLATE_TEST_CASE("arm model: the hand follows the kinematic chain (zero posture, elbow flexion, torso yaw)", "",
                   float, double) {
  using K = iwpgpe::tasks::ArmKinematics<TestType>;
  using JV = typename K::JointVector;
  using V3 = typename K::Vector3;
  const auto m = iwpgpe::tasks::default_arm_model<TestType>();
  const TestType tol = std::is_same<TestType, float>::value ? TestType(1e-6) : TestType(1e-15);
  // Zero posture: hanging straight down, the hand 0.6 m below the left shoulder.
  V3 hand = K::hand_position_m(m, JV::Zero());
  CHECK((hand - V3(0, TestType(0.45 - 0.29 - 0.31), TestType(-0.20))).norm() < tol);
  // Elbow flexed 90°: the forearm points forward (+x) from the elbow.
  JV q = JV::Zero();
  q[4] = TestType(1.5707963267948966);
  hand = K::hand_position_m(m, q);
  CHECK((hand - V3(TestType(0.31), TestType(0.45 - 0.29), TestType(-0.20))).norm() < tol);
  // Torso yaw +90° turns the chest left: the left shoulder (z = −0.2) goes back (−x).
  q = JV::Zero();
  q[0] = TestType(1.5707963267948966);
  typename K::Frames f;
  K::frames(m, q, f);
  CHECK((f.hand_m - V3(TestType(-0.20), TestType(0.45 - 0.29 - 0.31), 0)).norm() < tol);
  CHECK((f.hand_m - K::hand_position_m(m, q)).norm() == TestType(0));
  // Each world axis is the parent's rotation of the local axis; for
  // coordinate axes that is the link's own rotation column.
  for (std::size_t i = 0; i < K::kLinks; ++i) {
    CHECK((f.rotation[i] * m.joint_axis[i] - f.axis[i]).norm() < tol);
    CHECK(std::abs(f.rotation[i].determinant() - TestType(1)) < tol);
  }
}

TEST_CASE("arm model: the robot-side hand position is the simulated plant's, bit for bit") {
  // The reaching reward is computed from this hand on the robot
  // (targets/cbi-controller) and from the plant's in the host simulation:
  // the two must not drift apart.
  using K = iwpgpe::tasks::ArmKinematics<double>;
  using JV = K::JointVector;
  const auto m = iwpgpe::tasks::default_arm_model<double>();
  iwpgpe::sim::ArmPlant<double> plant;
  std::mt19937_64 rng(7);
  for (int n = 0; n < 200; ++n) {
    JV q;
    for (int i = 0; i < 5; ++i) {
      std::uniform_real_distribution<double> u(m.position_min_rad[i], m.position_max_rad[i]);
      q[i] = u(rng);
    }
    REQUIRE(plant.reset(q, JV::Zero()) == Status::kOk);
    const K::Vector3 robot = K::hand_position_m(m, q);
    INFO("posture " << q.transpose());
    CHECK(robot.x() == plant.hand_position_m().x());
    CHECK(robot.y() == plant.hand_position_m().y());
    CHECK(robot.z() == plant.hand_position_m().z());
  }
  // The simulation's parameters extend exactly this model.
  const auto p = iwpgpe::sim::default_arm_params<double>();
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(p.joint_offset_m[i] == m.joint_offset_m[i]);
    CHECK(p.joint_axis[i] == m.joint_axis[i]);
  }
  CHECK(p.hand_offset_m == m.hand_offset_m);
  CHECK(p.position_min_rad == m.position_min_rad);
  CHECK(p.position_max_rad == m.position_max_rad);
  CHECK(p.velocity_max_rad_s == m.velocity_max_rad_s);
  CHECK(p.torque_max_Nm == m.torque_max_Nm);
}

TEST_CASE("arm_controller_config: limits 0.02 rad inside the arm's, 80 % of its speed, its torque, the rest kept") {
  // Any config with the four joint vectors (ControllerConfig is one).
  struct Config {
    Eigen::Matrix<double, 5, 1> position_min_rad = Eigen::Matrix<double, 5, 1>::Constant(-9);
    Eigen::Matrix<double, 5, 1> position_max_rad = Eigen::Matrix<double, 5, 1>::Constant(9);
    Eigen::Matrix<double, 5, 1> velocity_max_rad_s = Eigen::Matrix<double, 5, 1>::Constant(9);
    Eigen::Matrix<double, 5, 1> torque_max_Nm = Eigen::Matrix<double, 5, 1>::Constant(9);
    double period_s = 0.004;
  };
  const auto arm = iwpgpe::tasks::default_arm_model<double>();
  const Config c = iwpgpe::control::arm_controller_config(Config{}, arm);
  CHECK(c.period_s == 0.004);
  for (int i = 0; i < 5; ++i) {
    INFO("joint " << i);
    CHECK(c.position_min_rad[i] == arm.position_min_rad[i] + 0.02);
    CHECK(c.position_max_rad[i] == arm.position_max_rad[i] - 0.02);
    CHECK(c.position_min_rad[i] < c.position_max_rad[i]);
    CHECK(c.velocity_max_rad_s[i] == 0.8 * arm.velocity_max_rad_s[i]);
    CHECK(c.torque_max_Nm[i] == arm.torque_max_Nm[i]);
  }
  // The simulated arm's parameters give the same limits (host-sim and the
  // CB-i controller configure alike).
  const Config from_sim = iwpgpe::control::arm_controller_config(Config{}, iwpgpe::sim::default_arm_params<double>());
  CHECK(from_sim.position_min_rad == c.position_min_rad);
  CHECK(from_sim.position_max_rad == c.position_max_rad);
  CHECK(from_sim.velocity_max_rad_s == c.velocity_max_rad_s);
  CHECK(from_sim.torque_max_Nm == c.torque_max_Nm);
}
