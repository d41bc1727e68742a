// Randomized property test of the tick controller: random
// configurations — some with values outside the stated ranges — and
// adversarial input sequences (NaN/Inf/denormal/implausible readings,
// timestamps and sequence numbers going back, repeating and jumping, missing
// samples, enable toggled in every phase, reconfiguration in every phase,
// huge θ), checked tick by tick against a small independent reference
// model of the documented behaviour:
//   - every output finite and inside the limits of the accepted configuration;
//   - configurations outside the stated ranges are refused, others accepted;
//   - a fault is entered on exactly the ticks the reference guard says, with
//     the reason it says, and stays latched with that reason;
//   - kFault is left exactly on a rising edge of enable seen on valid samples;
//   - phases follow the table of phase.hpp: T rollout ticks, one record tick,
//     a due update before any rollout, kUpdate until the update's last
//     slice (counted on a kUpdate tick), never a kUpdateDue fault;
//   - ψ^des moves no faster than the homing speed in homing and the velocity
//     limit in a rollout;
//   - after the adversarial part, clean input with an operator re-arming
//     after faults gives at least two more updates (liveness);
//   - no tick allocates.
// Fixed seeds. IWPGPE_PROPERTY_CASES=<n> runs n cases instead of the CI
// count (IWPGPE_PROPERTY_SEED=<s> changes the base seed).
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "alloc_counter.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe_c/iwpgpe.h"
#include "property_support.hpp"
#include "../support/c_output_limits.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;
using namespace iwpgpe_test::property;

namespace {

using Learner = iwpgpe::PgpeLearner<float, 55, 8, 4>;
using Ctl = TickController<ReachingBinding<float>, Learner>;
using Cfg = Ctl::Config;
using Input = Ctl::Input;
using Output = Ctl::Output;

/// The reference model: what the documentation says must happen.
struct Reference {
  RefGuard<Input, Cfg> guard;
  Phase phase = Phase::kFault;
  Status reason = Status::kDisabled;
  bool enable_previous = false;
  std::uint32_t rollout_tick = 0;
  bool awaiting_record = false;  ///< a rollout ran all T ticks; its homing has not ended yet
  std::uint32_t new_records = 0;
  std::uint32_t updates = 0;
  bool update_running = false;  ///< kUpdate was entered; the update is not counted yet
  std::uint32_t samples_per_update = 1;
  bool have_previous_desired = false;
  Eigen::Matrix<float, 5, 1> previous_desired = Eigen::Matrix<float, 5, 1>::Zero();
};

// kStaleInput is the tracking monitor's stuck reading: this plant follows
// ψ^des and ignores ψ̇^des, so with rollouts of a tick or two (ψ^des(t+1) is
// never commanded before the homing starts from the reading) its readings
// can stand still while the commands ask for motion, and a ψ^des clamped
// onto a limit stops it within the period.
bool internal_fault_reason(Status s) {
  return s == Status::kOutOfRange || s == Status::kNonFiniteInput || s == Status::kNonFiniteUpdate ||
         s == Status::kStaleInput;
}

struct Runner {
  Violations& v;
  iwpgpe::Pcg32 rng;
  std::unique_ptr<Ctl> ctl = std::make_unique<Ctl>();
  Reference ref;
  Cfg cfg;
  TrackerPlant<Input> plant;
  Output out;
  std::uint64_t tick_index = 0;

  explicit Runner(Violations& violations) : v(violations), rng(0U) {}

  /// A fresh case: new controller, reference and plant; no allocation.
  void reset(std::uint64_t seed) {
    rng = iwpgpe::Pcg32(seed);
    *ctl = Ctl();
    ref = Reference{};
    cfg = Cfg{};
    plant = TrackerPlant<Input>{};
    out = Output{};
    tick_index = 0;
  }

  bool configure(const Cfg& c, bool expect_ok) {
    const Status s = ctl->configure(c);
    v.expect(s == (expect_ok ? Status::kOk : Status::kInvalidConfig), "configure() answer vs the stated ranges");
    if (s != Status::kOk) { return false; }
    cfg = c;
    ref.guard.reset();
    ref.awaiting_record = false;  // configure() discards a pending rollout
    if (ref.phase != Phase::kFault) {
      ref.phase = Phase::kFault;
      ref.reason = Status::kDisabled;
    }
    ref.have_previous_desired = false;
    return true;
  }

  /// One tick with `in` (or no input), checked against the reference.
  void tick(const Input* in) {
    const Status cause = in != nullptr ? ref.guard.check(*in, cfg) : Status::kNonFiniteInput;
    bool edge = false;
    if (in != nullptr && (cause == Status::kOk || cause == Status::kDisabled)) {
      edge = in->enable && !ref.enable_previous;
      ref.enable_previous = in->enable;
    }
    if (in != nullptr) {
      ctl->tick(*in, out);
      plant.last = *in;
    } else {
      ctl->tick_without_input(out);
    }
    ++tick_index;
    check_output();
    const Phase from = ref.phase;
    const Phase to = out.phase;
    const bool due = ref.new_records >= ref.samples_per_update;
    if (from == Phase::kFault) {
      if (cause == Status::kOk && edge) {
        v.expect(to == Phase::kHoming, "a rising edge on valid input leaves kFault");
      } else {
        v.expect(to == Phase::kFault, "kFault is left only on a rising edge with valid input");
      }
    } else if (cause != Status::kOk) {
      v.expect(to == Phase::kFault, "an input fault enters kFault");
      v.expect(out.fault_reason == cause, "the fault reason is the reference guard's");
      ref.reason = cause;
    } else if (to == Phase::kFault) {
      v.expect(internal_fault_reason(out.fault_reason), "an internal fault has a documented reason");
      v.expect(out.fault_reason != Status::kUpdateDue, "never a kUpdateDue fault");
      ref.reason = out.fault_reason;
    } else {
      switch (from) {
        case Phase::kHoming:
          if (due) {
            v.expect(to == Phase::kUpdate, "a due update runs from homing");
          } else if (ref.awaiting_record) {
            v.expect(to == Phase::kHoming || to == Phase::kRecord, "the homing after a rollout goes to its record");
          } else {
            v.expect(to == Phase::kHoming || to == Phase::kRollout, "homing goes to rollout");
          }
          break;
        case Phase::kRollout:
          v.expect(to == (ref.rollout_tick == cfg.rollout_ticks ? Phase::kHoming : Phase::kRollout),
                   "a rollout lasts exactly T ticks, then homes");
          break;
        case Phase::kRecord:
          v.expect(to == (due ? Phase::kUpdate : Phase::kHoming), "record goes to update iff due, else to homing");
          break;
        case Phase::kUpdate:
          v.expect(to == (ref.update_running ? Phase::kUpdate : Phase::kHoming),
                   "kUpdate lasts until the update's last slice, then homes");
          break;
        case Phase::kFault: break;
      }
    }
    if (to == Phase::kFault) { v.expect(out.fault_reason == ref.reason, "the fault reason stays latched"); }
    if (to == Phase::kRollout || to == Phase::kRecord) {
      v.expect(!ref.update_running, "no rollout or record before the update's last slice");
    }
    if (to == Phase::kRollout) {
      v.expect(!due, "no rollout while an update is due");
      if (from != Phase::kRollout) { ref.rollout_tick = 0; }
      v.expect(out.rollout_tick == ref.rollout_tick, "rollout ticks count 0 … T−1");
      ++ref.rollout_tick;
      if (ref.rollout_tick == cfg.rollout_ticks) { ref.awaiting_record = true; }  // finished: awaits its homing
    }
    if (to == Phase::kRecord) {
      v.expect(from == Phase::kHoming && ref.awaiting_record, "a record only after the homing that follows a rollout");
      ref.awaiting_record = false;
    }
    // Entering kFault discards a finished rollout unless the input guard
    // raised the fault (then it waits for the homing after the re-arm).
    if (to == Phase::kFault && from != Phase::kFault && cause == Status::kOk) { ref.awaiting_record = false; }
    if (to == Phase::kRecord) {
      const auto& last = ctl->last_rollout();
      if (last.mode == RolloutMode::kLearn && last.record_status == Status::kOk) { ++ref.new_records; }
    }
    if (to == Phase::kUpdate) {
      v.expect(due, "an update runs only when due");
      ref.update_running = true;
    }
    if (ref.update_running && out.updates == ref.updates + 1U) {
      v.expect(to == Phase::kUpdate, "an update's slices run in kUpdate");
      ++ref.updates;
      ref.new_records = 0;
      ref.update_running = false;
    }
    v.expect(out.updates == ref.updates, "update count");
    check_speed(from, to);
    ref.phase = to;
  }

  void check_output() {
    const bool finite =
        out.torque_Nm.allFinite() && out.desired_velocity_rad_s.allFinite() && out.desired_position_rad.allFinite();
    v.expect(finite, "every output finite");
    v.expect((out.torque_Nm.cwiseAbs().array() <= cfg.torque_max_Nm.array()).all(), "|τ| ≤ torque_max");
    v.expect((out.desired_velocity_rad_s.cwiseAbs().array() <= cfg.velocity_max_rad_s.array()).all(),
             "|ψ̇^des| ≤ velocity_max");
    v.expect((out.desired_position_rad.array() >= cfg.position_min_rad.array()).all() &&
                 (out.desired_position_rad.array() <= cfg.position_max_rad.array()).all(),
             "ψ^des within the position limits");
  }

  void check_speed(Phase from, Phase to) {
    const bool same_motion = from == to && (to == Phase::kHoming || to == Phase::kRollout);
    if (same_motion && ref.have_previous_desired) {
      const float speed = to == Phase::kHoming ? cfg.homing_max_speed_rad_s : cfg.velocity_max_rad_s.maxCoeff();
      const float step = (out.desired_position_rad - ref.previous_desired).cwiseAbs().maxCoeff();
      v.expect(step <= speed * cfg.period_s * 1.001f + 1e-5f, "ψ^des moves no faster than its speed limit");
    }
    ref.previous_desired = out.desired_position_rad;
    ref.have_previous_desired = same_motion || to == Phase::kHoming || to == Phase::kRollout;
  }
};

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* s = std::getenv(name);
  return s != nullptr && *s != '\0' ? std::strtoull(s, nullptr, 10) : fallback;
}

void run_case(Runner* r, std::uint64_t seed, Violations& v, CaseStats& stats) {
  r->reset(seed);
  iwpgpe::Pcg32& rng = r->rng;

  // The learner: small N and N', sometimes a huge mean (finite θ, |θ| ≤ 1e30).
  auto lc = Learner::default_config();
  lc.samples_per_update = 1U + rng.next_u32() % 3U;
  lc.reuse_window = lc.samples_per_update +
                    rng.next_u32() % (static_cast<std::uint32_t>(Learner::kCapacity) - lc.samples_per_update + 1U);
  lc.initial_stddev = log_uniform(rng, 0.01f, 5.0f);
  lc.min_update_ess = 1;
  lc.symmetric_sampling = lc.symmetric_sampling && lc.samples_per_update % 2U == 0U;  // pairs need an even N
  Learner::Vector eta = Learner::Vector::Zero();
  if (chance(rng, 0.15f)) { eta.setConstant((chance(rng, 0.5f) ? 1.0f : -1.0f) * log_uniform(rng, 1e3f, 1e30f)); }
  v.expect(r->ctl->learner().configure(lc, eta, rng.next_u32()) == Status::kOk, "learner configure");
  r->ref.samples_per_update = lc.samples_per_update;

  // The controller: plausible, or with one value outside the stated ranges.
  bool plausible = true;
  Cfg c = random_config<Cfg>(rng, ReachingBinding<float>::start_posture_rad(), plausible);
  while (!r->configure(c, plausible)) {
    ++stats.extreme_refused;
    c = random_config<Cfg>(rng, ReachingBinding<float>::start_posture_rad(), plausible);
  }
  r->plant.reset(c, rng);

  const float event_rate = log_uniform(rng, 0.002f, 0.05f);
  const std::uint32_t adversarial_ticks = 1500U + rng.next_u32() % 2500U;
  Phase last_phase = Phase::kFault;
  bool enable = true;
  std::uint32_t enable_off_ticks = 0;
  for (std::uint32_t t = 0; t < adversarial_ticks; ++t) {
    Input in = r->plant.sample(enable && enable_off_ticks == 0U);
    if (enable_off_ticks > 0U) { --enable_off_ticks; }
    const bool new_phase = r->out.phase != last_phase;
    last_phase = r->out.phase;
    const float p = new_phase ? 0.2f : event_rate;  // hit every phase's first tick too
    bool missing = false;
    if (chance(rng, p)) {
      const Event e = random_event(rng);
      stats.events[static_cast<int>(e)]++;
      switch (e) {
        case Event::kReconfigure: {
          bool ok = true;
          const Cfg n = chance(rng, 0.5f) ? r->cfg : random_config<Cfg>(rng, ReachingBinding<float>::start_posture_rad(), ok);
          if (r->configure(n, ok)) { r->plant.retime(n); in = r->plant.sample(in.enable); }
          break;
        }
        case Event::kEvaluateMean: r->ctl->request_evaluation_of_mean(); break;
        case Event::kEvaluateHuge: {
          Ctl::Parameters theta = Ctl::Parameters::Constant(log_uniform(rng, 1.0f, 1e30f));
          if (chance(rng, 0.3f)) { theta[3] = NAN; }
          (void)r->ctl->request_evaluation(theta);
          break;
        }
        case Event::kLearn: r->ctl->request_learning(); break;
        case Event::kEnableOff: enable_off_ticks = 1U + rng.next_u32() % 5U; in.enable = false; break;
        case Event::kMissing: missing = true; break;
        default: corrupt(e, rng, r->cfg, in, r->plant); break;
      }
    }
    r->tick(missing ? nullptr : &in);
    r->plant.track(r->out);
    // The operator re-arms now and then while in kFault.
    if (r->out.phase == Phase::kFault && enable_off_ticks == 0U && in.enable && chance(rng, 0.1f)) {
      enable_off_ticks = 1U;
    }
  }
  stats.updates_adversarial += r->ref.updates;

  // Liveness: clean input, learning requested, one re-arm per fault.
  r->ctl->request_learning();
  const std::uint32_t target = r->ref.updates + 2U;
  const std::uint64_t bound = 40000U;
  enable_off_ticks = 1U;
  for (std::uint64_t t = 0; t < bound && r->ref.updates < target; ++t) {
    const Input in = r->plant.sample(enable_off_ticks == 0U);
    if (enable_off_ticks > 0U) { --enable_off_ticks; }
    r->tick(&in);
    r->plant.track(r->out);
    if (r->out.phase == Phase::kFault && in.enable) { enable_off_ticks = 1U; }
  }
  v.expect(r->ref.updates >= target, "learning resumes after the adversarial part (liveness)");
  stats.ticks += r->tick_index;
}

}  // namespace

TEST_CASE("property: random configurations and adversarial inputs against the reference model") {
  const std::uint64_t cases = env_or("IWPGPE_PROPERTY_CASES", 1000U);
  const std::uint64_t base_seed = env_or("IWPGPE_PROPERTY_SEED", 20240801U);
  Violations v;
  CaseStats stats;
  std::uint64_t allocations = 0;
  auto runner = std::make_unique<Runner>(v);
  {
    iwpgpe_test::AllocationWindow window;  // every case, configure and tick included
    for (std::uint64_t k = 0; k < cases; ++k) {
      v.begin_case(base_seed + k);
      run_case(runner.get(), base_seed + k, v, stats);
    }
    allocations = window.allocations();
  }
  std::printf("property: %llu cases, %llu ticks, %llu updates in the adversarial parts, %llu out-of-range "
              "configurations refused\n",
              static_cast<unsigned long long>(cases), static_cast<unsigned long long>(stats.ticks),
              static_cast<unsigned long long>(stats.updates_adversarial),
              static_cast<unsigned long long>(stats.extreme_refused));
  v.report();
  CHECK(v.count() == 0U);
  CHECK(allocations == 0U);
  CHECK(stats.ticks > cases * 1500U);
}

namespace {

// The controller fields of ABI 3 (the ones the random configurations set),
// row by row of the schema, by kind: a joint vector element-wise, a BOOL as
// 0/1, the fault mode as its enumerator's value.
void to_c(const Cfg& k, iwpgpe_config& c) {
#define IWPGPE_TO_C_REAL(name) c.name = k.name;
#define IWPGPE_TO_C_U32(name) c.name = k.name;
#define IWPGPE_TO_C_BOOL(name) c.name = k.name ? 1 : 0;
#define IWPGPE_TO_C_FAULT_MODE(name) c.name = static_cast<int>(k.name);
#define IWPGPE_TO_C_JOINTS(name) \
  for (int j = 0; j < IWPGPE_JOINTS; ++j) { c.name[j] = k.name[j]; }
#define IWPGPE_TO_C_(name, kind, ...) IWPGPE_TO_C_##kind(name)
  IWPGPE_CONTROLLER_TABLE_ABI3(IWPGPE_TO_C_)
#undef IWPGPE_TO_C_
#undef IWPGPE_TO_C_JOINTS
#undef IWPGPE_TO_C_FAULT_MODE
#undef IWPGPE_TO_C_BOOL
#undef IWPGPE_TO_C_U32
#undef IWPGPE_TO_C_REAL
}

struct CStorage {
  iwpgpe_storage live;
  iwpgpe_storage copy;
};

}  // namespace

TEST_CASE("property: C ABI re-init with random configurations on live storage") {
  // A failed iwpgpe_init must leave the storage byte for byte as it was and
  // the live context running under its own limits; a successful one replaces
  // it. Inputs as above (tracking plant plus corruptions, NULL samples).
  const std::uint64_t cases = env_or("IWPGPE_PROPERTY_CASES", 1000U) / 4U + 1U;
  const std::uint64_t base_seed = env_or("IWPGPE_PROPERTY_SEED", 20240801U) + 7777U;
  auto st = std::make_unique<CStorage>();
  Violations v;
  std::uint64_t ticks = 0;
  std::uint64_t failed_inits = 0;
  for (std::uint64_t k = 0; k < cases; ++k) {
    v.begin_case(base_seed + k);
    iwpgpe::Pcg32 rng(base_seed + k);
    const int task = chance(rng, 0.5f) ? IWPGPE_TASK_REACHING : IWPGPE_TASK_CART_POLE;
    iwpgpe_config live_cfg;
    REQUIRE(iwpgpe_default_config(task, &live_cfg) == IWPGPE_OK);
    const auto start = Eigen::Map<const Eigen::Matrix<float, 5, 1>>(live_cfg.start_posture_rad).eval();
    iwpgpe_context* ctx = nullptr;
    bool plausible = true;
    to_c(random_config<Cfg>(rng, start, plausible), live_cfg);
    live_cfg.samples_per_update = 1U + rng.next_u32() % 3U;
    live_cfg.reuse_window = live_cfg.samples_per_update + rng.next_u32() % 8U;
    live_cfg.min_update_ess = 1.0f;
    if (live_cfg.samples_per_update % 2U != 0U) { live_cfg.symmetric_sampling = 0; }  // pairs need an even N
    live_cfg.seed = rng.next_u32();
    for (int attempt = 0; iwpgpe_init(&st->live, sizeof st->live, &live_cfg, &ctx) != IWPGPE_OK; ++attempt) {
      REQUIRE(attempt < 100);
      to_c(random_config<Cfg>(rng, start, plausible), live_cfg);
    }
    TrackerPlant<Input> plant;
    Cfg plant_cfg;
    plant_cfg.start_posture_rad = start;
    plant_cfg.period_s = live_cfg.period_s;
    plant.reset(plant_cfg, rng);
    for (int t = 0; t < 3000; ++t) {
      if (chance(rng, 0.01f)) {  // re-init: random, often out of range
        iwpgpe_config next = live_cfg;
        to_c(random_config<Cfg>(rng, start, plausible), next);
        if (chance(rng, 0.2f)) { next.step_rule = 7; }
        if (chance(rng, 0.2f)) { next.reuse_window = IWPGPE_RING_CAPACITY + 1U; }
        std::memcpy(&st->copy, &st->live, sizeof st->live);
        iwpgpe_context* other = nullptr;
        if (iwpgpe_init(&st->live, sizeof st->live, &next, &other) == IWPGPE_OK) {
          v.expect(other == ctx, "a successful re-init gives the same context");
          live_cfg = next;
          plant.period_s = static_cast<double>(next.period_s);
        } else {
          ++failed_inits;
          v.expect(other == nullptr, "a failed init leaves *ctx untouched");
          v.expect(std::memcmp(&st->copy, &st->live, sizeof st->live) == 0, "a failed init leaves the storage as it was");
        }
      }
      Input s = plant.sample(!chance(rng, 0.01f));
      if (chance(rng, 0.02f)) { corrupt(random_event(rng), rng, Cfg{}, s, plant); }
      iwpgpe_input in{};
      in.sequence = s.sequence;
      in.timestamp_s = s.timestamp_s;
      for (int j = 0; j < IWPGPE_JOINTS; ++j) {
        in.position_rad[j] = s.position_rad[j];
        in.velocity_rad_s[j] = s.velocity_rad_s[j];
      }
      for (int m = 0; m < 3; ++m) { in.measurement[m] = s.measurement[m]; }
      in.enable = s.enable ? 1 : 0;
      iwpgpe_output out;
      iwpgpe_tick(ctx, chance(rng, 0.005f) ? nullptr : &in, &out);
      ++ticks;
      plant.last = s;
      v.expect(iwpgpe_test::c_output_within_limits(live_cfg, out), "C outputs inside the live configuration's limits");
      v.expect(out.phase != IWPGPE_PHASE_FAULT || out.fault_reason != IWPGPE_UPDATE_DUE, "never a kUpdateDue fault");
      Output o;
      o.desired_position_rad = Eigen::Map<const Eigen::Matrix<float, 5, 1>>(out.desired_position_rad);
      o.desired_velocity_rad_s = Eigen::Map<const Eigen::Matrix<float, 5, 1>>(out.desired_velocity_rad_s);
      plant.track(o);
    }
  }
  std::printf("property (C ABI): %llu cases, %llu ticks, %llu failed re-inits checked byte for byte\n",
              static_cast<unsigned long long>(cases), static_cast<unsigned long long>(ticks),
              static_cast<unsigned long long>(failed_inits));
  v.report();
  CHECK(v.count() == 0U);
  CHECK(failed_inits > cases / 2U);
}
