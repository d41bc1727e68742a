// ArmDynamics::forward() is a fused, flattened re-implementation of
// kinematics() + mass_matrix() + bias() + a Cholesky solve, with a fast path
// for joints about +x/+y/+z and a general (Rodrigues) path for any other
// axis; ArmPlant::step feeds it sin/cos by angle addition (shift_angles).
// These tests hold both paths, and the angle addition, to the reference
// functions (which the MuJoCo cross-checks pin down), in double and float.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "iwpgpe_sim/arm_plant.hpp"

namespace {

using iwpgpe::Status;

template <class S>
using Dyn = iwpgpe::sim::ArmDynamics<S>;

// Default arm with every joint axis tilted off the coordinate axes (and one
// negative coordinate axis), so forward() takes only its general path.
template <class S>
iwpgpe::sim::ArmParams<S> tilted_params() {
  auto p = iwpgpe::sim::default_arm_params<S>();
  using V3 = typename iwpgpe::sim::ArmParams<S>::Vector3;
  p.joint_axis[0] = V3(S(0.1), S(1), S(-0.2)).normalized();
  p.joint_axis[1] = V3(S(0), S(0), S(-1));
  p.joint_axis[2] = V3(S(1), S(0.3), S(0.1)).normalized();
  p.joint_axis[3] = V3(S(-0.2), S(1), S(0.25)).normalized();
  p.joint_axis[4] = V3(S(0.15), S(-0.1), S(1)).normalized();
  return p;
}

// Reference q̈ from the unfused functions and Eigen's LLT.
template <class S>
typename Dyn<S>::JointVector reference_qdd(const Dyn<S>& dyn, const typename Dyn<S>::JointVector& q,
                                           const typename Dyn<S>::JointVector& qd,
                                           const typename Dyn<S>::JointVector& tau) {
  typename Dyn<S>::Kinematics k;
  dyn.kinematics(q, k);
  typename Dyn<S>::JointMatrix m;
  dyn.mass_matrix(k, m);
  typename Dyn<S>::JointVector b;
  dyn.bias(k, qd, b);
  const typename Dyn<S>::JointVector rhs = tau - b - dyn.params().damping_Nm_s_rad.cwiseProduct(qd);
  return m.llt().solve(rhs);
}

template <class S>
void check_forward_matches_reference(const iwpgpe::sim::ArmParams<S>& p, double tol) {
  const Dyn<S> dyn(p);
  using JV = typename Dyn<S>::JointVector;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uq(-2.0, 2.0), uv(-5.0, 5.0), ut(-40.0, 40.0);
  for (int trial = 0; trial < 200; ++trial) {
    JV q, qd, tau;
    for (int i = 0; i < 5; ++i) {
      q[i] = static_cast<S>(uq(rng));
      qd[i] = static_cast<S>(uv(rng));
      tau[i] = static_cast<S>(ut(rng));
    }
    JV qdd;
    REQUIRE(dyn.forward(q, qd, tau, qdd) == Status::kOk);
    const JV ref = reference_qdd(dyn, q, qd, tau);
    const double err = static_cast<double>((qdd - ref).norm() / std::max(ref.norm(), S(1)));
    INFO("trial " << trial << " relative error " << err);
    REQUIRE(err <= tol);
  }
}

}  // namespace

TEST_CASE("forward(): coordinate-axis fast path matches kinematics+CRBA+RNEA+LLT (double)") {
  check_forward_matches_reference(iwpgpe::sim::default_arm_params<double>(), 1e-12);
}

TEST_CASE("forward(): general-axis path matches kinematics+CRBA+RNEA+LLT (double)") {
  check_forward_matches_reference(tilted_params<double>(), 1e-12);
}

TEST_CASE("forward(): both paths match the reference in float") {
  check_forward_matches_reference(iwpgpe::sim::default_arm_params<float>(), 1e-4);
  check_forward_matches_reference(tilted_params<float>(), 1e-4);
}

TEST_CASE("forward(): equal principal moments (one rank-one inertia term) and none") {
  auto p = iwpgpe::sim::default_arm_params<double>();
  p.link_inertia_kg_m2[0] = Eigen::Vector3d(0.4, 0.4, 0.4);    // isotropic: no term
  p.link_inertia_kg_m2[1] = Eigen::Vector3d(0.001, 0.002, 0.002);  // base y
  p.link_inertia_kg_m2[2] = Eigen::Vector3d(0.002, 0.002, 0.001);  // base x
  check_forward_matches_reference(p, 1e-12);
  check_forward_matches_reference(tilted_params<double>(), 1e-12);
}

TEST_CASE("forward(): non-positive-definite M and NaN torque fail cleanly, qdd untouched") {
  using JV = Dyn<double>::JointVector;
  auto p = iwpgpe::sim::default_arm_params<double>();
  const JV zero = JV::Zero();
  JV qdd = JV::Constant(3.0);
  const Dyn<double> nan_dyn(p);
  CHECK(nan_dyn.forward(zero, zero, JV::Constant(std::nan("")), qdd) == Status::kNonFiniteUpdate);
  CHECK(qdd == JV::Constant(3.0));
  for (int j = 0; j < 5; ++j) {  // ArmDynamics does not validate: a huge negative armature
    auto bad = p;                // makes pivot j of the factorisation negative
    bad.armature_kg_m2[j] = -100.0;
    const Dyn<double> dyn(bad);
    CHECK(dyn.forward(zero, zero, zero, qdd) == Status::kNonFiniteUpdate);
    CHECK(qdd == JV::Constant(3.0));
  }
}

TEST_CASE("shift_angles(): sin/cos(q + δ) to a few ulp, series and std::sin/cos branches") {
  using JV = Dyn<double>::JointVector;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uq(-3.0, 3.0);
  const double deltas[] = {0.0, 1e-12, -3e-4, 3e-3, -0.02, 0.0625, -0.0625, 0.07, -0.5, 2.0};
  for (const double scale : deltas) {
    JV q, d, s0, c0, s, c;
    for (int i = 0; i < 5; ++i) {
      q[i] = uq(rng);
      d[i] = scale * (1.0 - 0.1 * i);
      s0[i] = std::sin(q[i]);
      c0[i] = std::cos(q[i]);
    }
    Dyn<double>::shift_angles(s0, c0, d, s, c);
    for (int i = 0; i < 5; ++i) {
      INFO("delta " << d[i]);
      CHECK(std::abs(s[i] - std::sin(q[i] + d[i])) <= 1e-15);
      CHECK(std::abs(c[i] - std::cos(q[i] + d[i])) <= 1e-15);
    }
  }
}

TEST_CASE("ArmPlant::step on tilted axes matches RK4 built from the reference q̈") {
  const auto p = tilted_params<double>();
  iwpgpe::sim::ArmPlant<double> plant;
  REQUIRE(plant.configure(p) == Status::kOk);
  using JV = Dyn<double>::JointVector;
  JV q, qd;
  q << 0.2, 0.5, 0.3, -0.2, 0.8;
  qd << 0.5, -1.0, 0.7, 1.2, -0.4;
  REQUIRE(plant.reset(q, qd) == Status::kOk);
  const Dyn<double> dyn(p);
  const JV tau(3.0, -2.0, 1.0, 0.5, -0.5);
  for (int t = 0; t < 200; ++t) {
    const double h = 0.001;
    const JV a1 = reference_qdd(dyn, q, qd, tau);
    const JV v2 = qd + 0.5 * h * a1;
    const JV a2 = reference_qdd(dyn, JV(q + 0.5 * h * qd), v2, tau);
    const JV v3 = qd + 0.5 * h * a2;
    const JV a3 = reference_qdd(dyn, JV(q + 0.5 * h * v2), v3, tau);
    const JV v4 = qd + h * a3;
    const JV a4 = reference_qdd(dyn, JV(q + h * v3), v4, tau);
    q += h / 6.0 * (qd + 2.0 * v2 + 2.0 * v3 + v4);
    qd += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    REQUIRE(plant.step(tau) == Status::kOk);
  }
  CHECK((plant.position_rad() - q).norm() <= 1e-12 * std::max(q.norm(), 1.0));
  CHECK((plant.velocity_rad_s() - qd).norm() <= 1e-10 * std::max(qd.norm(), 1.0));
  REQUIRE(plant.limit_events() == 0u);
}
