// iwpgpe_sim_bench — not a test: arm steps per second of sim/'s plant and of
// MuJoCo on the same generated model (RK4, 1 ms, torque as qfrc_applied, the
// same PD loop), measured in one run and printed as a ratio; plus simulated
// seconds per wall second of one 1 s trial.
// Usage: iwpgpe_sim_bench [steps]   (default 200000)
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_mujoco/mujoco_models.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <class S>
double run_plant(long steps, double& checksum) {
  iwpgpe::sim::ArmPlant<S> plant;
  using JV = typename iwpgpe::sim::ArmPlant<S>::JointVector;
  JV goal;
  goal << S(0.3), S(0.8), S(0.5), S(0.2), S(1.0);
  const auto t0 = Clock::now();
  for (long t = 0; t < steps; ++t) {
    if (t % 1000 == 0) { (void)plant.reset(JV::Zero(), JV::Zero()); }
    const JV tau = S(100) * (goal - plant.position_rad()) - S(20) * plant.velocity_rad_s();
    (void)plant.step(tau);
  }
  const double wall = seconds_since(t0);
  checksum += static_cast<double>(plant.position_rad().sum());
  return static_cast<double>(steps) / wall;
}

double run_mujoco(mjModel* m, long steps, double& checksum) {
  mjData* d = mj_makeData(m);
  const double goal[5] = {0.3, 0.8, 0.5, 0.2, 1.0};
  const auto t0 = Clock::now();
  for (long t = 0; t < steps; ++t) {
    if (t % 1000 == 0) { mj_resetData(m, d); }
    for (int i = 0; i < 5; ++i) { d->qfrc_applied[i] = 100.0 * (goal[i] - d->qpos[i]) - 20.0 * d->qvel[i]; }
    mj_step(m, d);
  }
  const double wall = seconds_since(t0);
  for (int i = 0; i < 5; ++i) { checksum += d->qpos[i]; }
  mj_deleteData(d);
  return static_cast<double>(steps) / wall;
}

// Best-of-25 wall time of one 1 s trial (1000 steps) → simulated s per wall s.
double trial_real_time_factor(double& checksum) {
  double best = 1e9;
  for (int rep = 0; rep < 25; ++rep) {
    const double rate = run_plant<double>(1000, checksum);
    best = std::min(best, 1000.0 / rate);
  }
  return 1.0 / best;
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 200000;
  std::string err;
  mjModel* m = iwpgpe::sim::mujoco::load_mjcf(
      iwpgpe::sim::mujoco::arm_mjcf(iwpgpe::sim::default_arm_params<double>()), err);
  if (m == nullptr) {
    std::fprintf(stderr, "MuJoCo load failed: %s\n", err.c_str());
    return 1;
  }
  double checksum = 0;
  // Warm up both, then measure interleaved (plant, MuJoCo, plant, MuJoCo) and keep the best.
  (void)run_plant<double>(steps / 10, checksum);
  (void)run_mujoco(m, steps / 10, checksum);
  double ours = 0, theirs = 0, ours_f = 0;
  for (int rep = 0; rep < 3; ++rep) {
    ours = std::max(ours, run_plant<double>(steps, checksum));
    theirs = std::max(theirs, run_mujoco(m, steps, checksum));
    ours_f = std::max(ours_f, run_plant<float>(steps, checksum));
  }
  const double rtf = trial_real_time_factor(checksum);
  std::printf("arm, RK4 at 1 ms, PD loop, %ld steps per run, best of 3:\n", steps);
  std::printf("  iwpgpe::sim::ArmPlant<double>: %10.0f steps/s\n", ours);
  std::printf("  iwpgpe::sim::ArmPlant<float>:  %10.0f steps/s\n", ours_f);
  std::printf("  MuJoCo %s mj_step:           %10.0f steps/s\n", mj_versionString(), theirs);
  std::printf("  ratio ArmPlant<double> / MuJoCo: %.2fx (goal >= 2x)\n", ours / theirs);
  std::printf("  one 1 s trial (1000 steps): %.0fx real time (goal >= 1000x)\n", rtf);
  std::printf("  (checksum %.6g)\n", checksum);
  mj_deleteModel(m);
  return 0;
}
