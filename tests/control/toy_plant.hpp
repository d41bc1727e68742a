// tests/control/toy_plant.hpp — a tiny plant for the controller tests: J
// decoupled joints, each an inertia with viscous friction, stepped by
// semi-implicit Euler at 1 ms; the "hand" is a fixed linear map of ψ.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace iwpgpe_test {

template <int J, int M, typename S = double>
struct ToyPlant {
  using JointVector = Eigen::Matrix<S, J, 1>;
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
  S inertia_kg_m2 = S(0.2);
  S damping_Nm_s_rad = S(1.0);
  S dt_s = S(0.001);
  std::uint32_t sequence = 0;
  S time_s = 0;

  void step(const JointVector& tau_Nm) {
    const JointVector qdd = (tau_Nm - damping_Nm_s_rad * qd) / inertia_kg_m2;
    qd += dt_s * qdd;
    q += dt_s * qd;
    ++sequence;
    time_s += dt_s;
  }

  Eigen::Matrix<S, M, 1> measurement() const {
    Eigen::Matrix<S, M, 1> m;
    for (int i = 0; i < M; ++i) { m[i] = S(0.2) * q[i % J] + S(0.1) * q[(i + 1) % J] + S(0.3); }
    return m;
  }

  template <class Input>
  Input input(bool enable = true) const {
    Input in;
    in.sequence = sequence;
    in.timestamp_s = time_s;
    in.position_rad = q;
    in.velocity_rad_s = qd;
    in.measurement = measurement();
    in.enable = enable;
    return in;
  }
};

}  // namespace iwpgpe_test
