// tests/c_abi — what the C++ tests of the C ABI share: a deterministic
// first-order joint model to drive a context, and a small configuration.
#pragma once

#include <cstdint>

#include <catch2/catch.hpp>

#include "iwpgpe_c/iwpgpe.h"

namespace iwpgpe_c_test {

/// A first-order joint model at 1 kHz, deterministic: a trial is a pure
/// function of the commanded torques.
struct Plant {
  double q[IWPGPE_JOINTS] = {};
  double qd[IWPGPE_JOINTS] = {};
  std::uint32_t sequence = 0;
  iwpgpe_input input(int enable) const {
    iwpgpe_input in{};
    in.sequence = sequence;
    in.timestamp_s = 0.001 * sequence;
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      in.position_rad[j] = static_cast<float>(q[j]);
      in.velocity_rad_s[j] = static_cast<float>(qd[j]);
    }
    in.enable = enable;
    return in;
  }
  void step(const float* tau_Nm) {
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      qd[j] += 0.001 * (static_cast<double>(tau_Nm[j]) - qd[j]) / 0.2;
      q[j] += 0.001 * qd[j];
    }
    ++sequence;
  }
};

/// The task's defaults with 30-tick trials, N = 2, the given N′ and a quick,
/// lenient homing: many updates in few ticks.
inline iwpgpe_config small(int task, std::uint32_t reuse_window) {
  iwpgpe_config c;
  REQUIRE(iwpgpe_default_config(task, &c) == IWPGPE_OK);
  c.rollout_ticks = 30;
  c.samples_per_update = 2;
  c.reuse_window = reuse_window;
  c.homing_min_duration_s = 0.02f;
  c.settle_ticks = 2;
  c.settle_position_rad = 1.0f;
  c.settle_velocity_rad_s = 10.0f;
  return c;
}

}  // namespace iwpgpe_c_test
