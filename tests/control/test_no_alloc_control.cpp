// tick() never touches the heap, in any phase, for both learner families
// and through the C ABI: counted (operator new + wrapped malloc family) and,
// for the code compiled here, guarded by Eigen's runtime malloc assertion.
#include <catch2/catch.hpp>

#include <cstring>

#include <memory>

#include "alloc_counter.hpp"
#include "eigen_malloc_guard.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "iwpgpe_c/iwpgpe.h"
#include "iwpgpe_sim/simulated_loop.hpp"
#include "toy_plant.hpp"


using iwpgpe::Status;
using namespace iwpgpe::control;
using iwpgpe_test::AllocationWindow;
using iwpgpe_test::EigenMallocForbidden;

namespace {


// Configurations of this test's own (not instantiated in lib/src).
template <class Ctl, class Plant>
void run(Ctl& ctl, Plant& plant, int ticks, std::uint32_t& phases_seen) {
  typename Ctl::Output out;
  for (int i = 0; i < ticks; ++i) {
    auto in = plant.template input<typename Ctl::Input>(true);
    if (i == ticks / 2) { in.position_rad[0] = NAN; }       // fault …
    if (i == ticks / 2 + 1) { in.enable = false; }           // … and re-arm
    ctl.tick(in, out);
    phases_seen |= 1U << static_cast<unsigned>(out.phase);
    plant.step(out.torque_Nm);
  }
}

/// The controller's defaults with 40-tick trials and a quick, lenient
/// homing (many phase changes in few ticks), configured into `ctl`.
template <class Ctl>
typename Ctl::Config quick_config(Ctl& ctl) {
  using S = typename Ctl::Scalar;
  auto c = Ctl::default_config();
  c.rollout_ticks = 40;
  c.homing_min_duration_s = S(0.02);
  c.settle_ticks = 2;
  c.settle_position_rad = S(1.0);
  c.settle_velocity_rad_s = S(10.0);
  REQUIRE(ctl.configure(c) == Status::kOk);
  return c;
}

/// 4,000 ticks of `ctl` on `plant` (a fault and a re-arm half-way) with
/// Eigen's allocator forbidden: every phase runs, nothing allocates.
template <class Ctl, class Plant>
void check_runs_without_allocating(Ctl& ctl, Plant& plant) {
  std::uint32_t phases = 0;
  AllocationWindow window;
  {
    EigenMallocForbidden guard;
    run(ctl, plant, 4000, phases);
  }
  CHECK(window.allocations() == 0U);
  CHECK(phases == 0x1FU);  // all five phases ran
}

}  // namespace

TEST_CASE("PGPE controller tick allocates nothing in any phase") {
  using Ctl = TickController<ReachingBinding<double>, iwpgpe::PgpeLearner<double, 55, 12>>;
  auto ctl = std::make_unique<Ctl>();
  const auto c = quick_config(*ctl);
  iwpgpe::PgpeConfig<double> lc;
  lc.samples_per_update = 2;
  lc.reuse_window = 6;
  REQUIRE(ctl->learner().configure(lc, Ctl::Parameters::Zero(), 1U) == Status::kOk);
  iwpgpe_test::ToyPlant<5, 3> plant;
  plant.q = c.start_posture_rad;
  check_runs_without_allocating(*ctl, plant);
  CHECK(ctl->updates() >= 3U);
}

TEST_CASE("REINFORCE controller tick allocates nothing") {
  using Ctl = TickController<CartPoleBinding<float>, iwpgpe::ReinforceLearner<float, 15, 5, 4>>;
  auto ctl = std::make_unique<Ctl>();
  const auto c = quick_config(*ctl);
  iwpgpe::ReinforceConfig<float> rc;
  rc.samples_per_update = 2;
  REQUIRE(ctl->learner().configure(rc, Ctl::Parameters::Zero(), 1U) == Status::kOk);
  iwpgpe_test::ToyPlant<5, 4, float> plant;
  plant.q = c.start_posture_rad;
  check_runs_without_allocating(*ctl, plant);
}

TEST_CASE("C ABI init and tick allocate nothing") {
  static iwpgpe_storage storage;
  iwpgpe_config cfg;
  REQUIRE(iwpgpe_default_config(IWPGPE_TASK_CART_POLE, &cfg) == IWPGPE_OK);
  cfg.rollout_ticks = 40;
  cfg.samples_per_update = 2;
  cfg.reuse_window = 4;
  cfg.settle_position_rad = 1.0;
  cfg.settle_velocity_rad_s = 10.0;
  iwpgpe_context* ctx = nullptr;
  iwpgpe_test::ToyPlant<5, 4> plant;
  plant.q = Eigen::Map<const Eigen::Matrix<iwpgpe_real, 5, 1>>(cfg.start_posture_rad).cast<double>();
  AllocationWindow window;
  REQUIRE(iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) == IWPGPE_OK);
  iwpgpe_output out;
  for (int i = 0; i < 4000; ++i) {
    iwpgpe_input in;
    std::memset(&in, 0, sizeof in);  // every field is read: no torque measured here
    in.sequence = plant.sequence;
    in.timestamp_s = plant.time_s;
    for (int j = 0; j < 5; ++j) {
      in.position_rad[j] = static_cast<iwpgpe_real>(plant.q[j]);
      in.velocity_rad_s[j] = static_cast<iwpgpe_real>(plant.qd[j]);
    }
    const auto m = plant.measurement();
    for (int k = 0; k < 4; ++k) { in.measurement[k] = static_cast<iwpgpe_real>(m[k]); }
    in.enable = 1;
    iwpgpe_tick(ctx, &in, &out);
    plant.step(Eigen::Map<const Eigen::Matrix<iwpgpe_real, 5, 1>>(out.torque_Nm).cast<double>());
  }
  CHECK(window.allocations() == 0U);
  CHECK(out.updates >= 2U);
}

TEST_CASE("the simulated loop (plant, faults, torque sensors, re-arm, canonical reset) allocates nothing") {
  using Plant = iwpgpe::sim::CartPoleLoopPlant<double>;
  using Ctl = TickController<Plant::Binding, iwpgpe::PgpeLearner<double, 75, 12>>;
  using Loop = iwpgpe::sim::SimulatedLoop<Plant, Ctl>;
  auto loop = std::make_unique<Loop>();
  auto c = iwpgpe::control::arm_controller_config(Ctl::default_config(), loop->env.arm().params());
  c.rollout_ticks = 40;
  c.homing_min_duration_s = 0.02;
  c.settle_ticks = 2;
  c.settle_position_rad = 1.0;
  c.settle_velocity_rad_s = 10.0;
  REQUIRE(loop->configure(c) == Status::kOk);
  iwpgpe::PgpeConfig<double> lc;
  lc.samples_per_update = 2;
  lc.reuse_window = 6;
  REQUIRE(loop->ctl.learner().configure(lc, Ctl::Parameters::Zero(), 1U) == Status::kOk);
  iwpgpe::sim::RandomFaults<double> r;
  r.count = 6;
  r.horizon_ticks = 4000;
  r.max_duration_ticks = 100;
  REQUIRE(loop->injector.randomize(5U, r) == Status::kOk);
  std::uint32_t phases = 0;
  AllocationWindow window;
  {
    EigenMallocForbidden guard;
    for (int i = 0; i < 4000; ++i) {
      loop->tick();
      phases |= 1U << static_cast<unsigned>(loop->out.phase);
    }
  }
  CHECK(window.allocations() == 0U);
  CHECK(phases == 0x1FU);  // all five phases ran
  CHECK(loop->rearms() >= 1U);
  CHECK(loop->ctl.updates() >= 3U);
}
