// tests/c_abi — what the C++ tests of the C ABI share: a deterministic
// first-order joint model to drive a context, a small configuration, and a
// live context over the model.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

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

/// A live context on its own storage, initialised from `config`, driving a
/// Plant that starts at the configuration's start posture.
struct Context {
  std::unique_ptr<iwpgpe_storage> storage = std::make_unique<iwpgpe_storage>();
  iwpgpe_context* ctx = nullptr;
  Plant plant;
  iwpgpe_config config;
  explicit Context(const iwpgpe_config& c) : config(c) {
    REQUIRE(iwpgpe_init(storage.get(), sizeof *storage, &c, &ctx) == IWPGPE_OK);
    reset_plant();
  }
  /// Back at rest at the start posture (the sequence runs on), as the host
  /// sim does between trials: every trial then starts from the same state
  /// and is a pure function of its θ.
  void reset_plant() {
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      plant.q[j] = config.start_posture_rad[j];
      plant.qd[j] = 0;
    }
  }
  /// `ticks` periods; the enable drops for one tick whenever a fault is
  /// latched; outside homing and trials the plant is put back at rest.
  iwpgpe_output run(int ticks) {
    iwpgpe_output out{};
    for (int i = 0; i < ticks; ++i) {
      const iwpgpe_input in = plant.input(enable);
      iwpgpe_tick(ctx, &in, &out);
      plant.step(out.torque_Nm);
      enable = out.phase == IWPGPE_PHASE_FAULT && enable == 1 ? 0 : 1;
      if (out.phase != IWPGPE_PHASE_HOMING && out.phase != IWPGPE_PHASE_ROLLOUT) { reset_plant(); }
    }
    return out;
  }
  /// Runs until `trials` more trials have completed.
  void run_trials(std::uint32_t trials) {
    iwpgpe_output out = run(1);
    const std::uint32_t target = out.rollouts_completed + trials;
    for (int i = 0; i < 200000 && out.rollouts_completed < target; ++i) { out = run(1); }
    REQUIRE(out.rollouts_completed == target);
  }
  int enable = 1;
  std::vector<std::uint8_t> save() const {
    std::vector<std::uint8_t> b(IWPGPE_CHECKPOINT_SIZE);
    std::size_t written = 0;
    REQUIRE(iwpgpe_save(ctx, b.data(), b.size(), &written) == IWPGPE_OK);
    b.resize(written);
    return b;
  }
};

}  // namespace iwpgpe_c_test
