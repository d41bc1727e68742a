// Every class of float in every field of the C ABI's iwpgpe_input, through
// iwpgpe_tick, in every phase a context can be brought to, both tasks and
// both fault modes: ±0, ± the smallest subnormal, ± the smallest normal,
// each configured limit of the field and that limit ± one ulp, ± the
// largest finite, ±∞, a quiet and a signalling NaN (its bit pattern checked
// in the struct handed over). One field at a time (position, velocity, each
// measurement — reaching's unused [3] included —, each torque with its
// valid bit set and clear), the double timestamp, the sequence, every low
// torque_valid pattern and high bits, enable values other than 0 and 1;
// then all fields at once (each class everywhere, every combination of the
// five input failures) and learning resumed after a re-arm.
//
// Each case asserts what iwpgpe.h promises, against a model of its input
// checks written from the header's iwpgpe_input comment: every output
// finite and inside the configuration's limits; a refused sample in
// IWPGPE_PHASE_FAULT with exactly the model's status (and the latched
// reason), zero desired velocity, zero torque when the readings are
// unusable or in IWPGPE_FAULT_ZERO_TORQUE; the learner's checkpoint
// (iwpgpe_save) byte for byte what an e-stop on the same tick leaves, the
// same discarded count and last return, the tick counted under its status;
// an accepted sample: the nominal tick's phase, status, counts and what the
// ABI shows of the learner (check_as_nominal()).
//
// A phase is reached once per task and mode, and each case starts from a
// copy of the context's storage bytes put back at the same address: the
// context's whole state is its storage (the header: no function reads
// beyond its arguments), and each snapshot is checked to replay its
// nominal tick bit for bit.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "iwpgpe_c/iwpgpe.h"

#include "../support/float_classes.hpp"

namespace {

constexpr int kJ = IWPGPE_JOINTS;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

using namespace iwpgpe_test;  // tests/support/float_classes.hpp

int measurements_of(int task) { return task == IWPGPE_TASK_REACHING ? 3 : 4; }

/// The task's defaults with distinct limits per joint (each a multiple of
/// 1/4, so that limit ± margin is exact in float and in the model's
/// double), 20-tick trials, N = 2, a quick homing.
iwpgpe_config config_for(int task, int fault_mode) {
  iwpgpe_config c;
  REQUIRE(iwpgpe_default_config(task, &c) == IWPGPE_OK);
  const float lo[kJ] = {-1.0f, -0.75f, -1.25f, -0.5f, -2.0f};
  const float hi[kJ] = {1.0f, 1.25f, 0.75f, 2.0f, 0.5f};
  const float vmax[kJ] = {5.0f, 4.0f, 3.0f, 6.0f, 2.5f};
  const float tmax[kJ] = {50.0f, 40.0f, 30.0f, 60.0f, 20.0f};
  for (int j = 0; j < kJ; ++j) {
    c.position_min_rad[j] = lo[j];
    c.position_max_rad[j] = hi[j];
    c.velocity_max_rad_s[j] = vmax[j];
    c.torque_max_Nm[j] = tmax[j];
  }
  c.reading_margin_rad = 0.5f;
  c.reading_velocity_max_rad_s = 100.0f;
  c.rollout_ticks = 20;
  c.samples_per_update = 2;
  c.reuse_window = 4;
  c.homing_min_duration_s = 0.02f;
  c.settle_ticks = 2;
  c.settle_position_rad = 1.0f;
  c.settle_velocity_rad_s = 10.0f;
  c.fault_mode = fault_mode;
  c.seed = 11;
  return c;
}

/// Decoupled joints; a torque sensor on every drive reading what it
/// delivered (the previous command); measurements from the posture (the
/// hand) or a cart-pole at rest, hanging.
struct Plant {
  float q[kJ] = {};
  float qd[kJ] = {};
  float tau[kJ] = {};
  std::uint32_t sequence = 1;
  int task = IWPGPE_TASK_REACHING;
  void step(const float* command) {
    for (int j = 0; j < kJ; ++j) {
      qd[j] += 0.001f * (command[j] - 2.0f * qd[j]) / 0.2f;
      q[j] += 0.001f * qd[j];
      tau[j] = command[j];
    }
    ++sequence;
  }
  iwpgpe_input input(int enable) const {
    iwpgpe_input in;
    std::memset(&in, 0, sizeof in);
    in.sequence = sequence;
    in.timestamp_s = 0.001 * static_cast<double>(sequence);
    for (int j = 0; j < kJ; ++j) {
      in.position_rad[j] = q[j];
      in.velocity_rad_s[j] = qd[j];
      in.torque_Nm[j] = tau[j];
    }
    if (task == IWPGPE_TASK_REACHING) {
      for (int m = 0; m < 3; ++m) { in.measurement[m] = 0.2f * q[m] + 0.1f; }
    } else {
      in.measurement[2] = 3.14159265f;
    }
    in.torque_valid = (1U << kJ) - 1U;
    in.enable = enable;
    return in;
  }
};

/// The header's input checks (iwpgpe_input's comment and input_guard.hpp's),
/// in double: non-finite (the task's measurements; torques where their valid
/// bit is set, bits from IWPGPE_JOINTS up ignored), implausible, stale,
/// watchdog, disabled (enable other than 1).
int model(const iwpgpe_input& in, const iwpgpe_input* previous, const iwpgpe_config& c) {
  if (!std::isfinite(in.timestamp_s)) { return IWPGPE_NON_FINITE_INPUT; }
  bool finite = true;
  bool plausible = true;
  for (int j = 0; j < kJ; ++j) {
    const double q = static_cast<double>(in.position_rad[j]);
    const double qd = static_cast<double>(in.velocity_rad_s[j]);
    finite = finite && std::isfinite(q) && std::isfinite(qd);
    if (((in.torque_valid >> j) & 1U) != 0U) { finite = finite && std::isfinite(in.torque_Nm[j]); }
    plausible = plausible &&
                q >= static_cast<double>(c.position_min_rad[j]) - static_cast<double>(c.reading_margin_rad) &&
                q <= static_cast<double>(c.position_max_rad[j]) + static_cast<double>(c.reading_margin_rad) &&
                std::fabs(qd) <= static_cast<double>(c.reading_velocity_max_rad_s);
  }
  for (int m = 0; m < measurements_of(c.task); ++m) { finite = finite && std::isfinite(in.measurement[m]); }
  if (!finite) { return IWPGPE_NON_FINITE_INPUT; }
  if (!plausible) { return IWPGPE_OUT_OF_RANGE; }
  if (previous != nullptr) {
    const std::uint32_t dseq = in.sequence - previous->sequence;
    const double dt = in.timestamp_s - previous->timestamp_s;
    if (dseq == 0U || dseq >= 0x80000000U || !(dt > 0)) { return IWPGPE_STALE_INPUT; }
    if (dseq > 1U + c.max_missed_ticks || dt > static_cast<double>(c.watchdog_timeout_s)) { return IWPGPE_WATCHDOG; }
  }
  return in.enable == 1 ? IWPGPE_OK : IWPGPE_DISABLED;
}
bool unusable(int guard) { return guard == IWPGPE_NON_FINITE_INPUT || guard == IWPGPE_OUT_OF_RANGE; }

void check_limits(const iwpgpe_output& o, const iwpgpe_config& c) {
  for (int j = 0; j < kJ; ++j) {
    const bool inside = std::fabs(o.torque_Nm[j]) <= c.torque_max_Nm[j] &&
                        std::fabs(o.desired_velocity_rad_s[j]) <= c.velocity_max_rad_s[j] &&
                        o.desired_position_rad[j] >= c.position_min_rad[j] &&
                        o.desired_position_rad[j] <= c.position_max_rad[j];
    if (!inside) {
      INFO("joint " << j << ": torque " << o.torque_Nm[j] << ", desired velocity " << o.desired_velocity_rad_s[j]
                    << ", desired position " << o.desired_position_rad[j]);
      CHECK(inside);
    }
  }
  CHECK((o.clamped == 0 || o.clamped == 1));
}

// ---- a context, its storage and snapshots of it ------------------------------------------

struct Storage {
  iwpgpe_storage s;
};
using Bytes = std::vector<unsigned char>;

struct Live {
  std::unique_ptr<Storage> storage = std::make_unique<Storage>();
  iwpgpe_context* ctx = nullptr;
  iwpgpe_config cfg{};
  Plant plant;
  iwpgpe_input last_in{};
  iwpgpe_output out{};
  std::size_t checkpoint_size = 0;

  Live(int task, int fault_mode) : cfg(config_for(task, fault_mode)) {
    REQUIRE(iwpgpe_init(&storage->s, sizeof storage->s, &cfg, &ctx) == IWPGPE_OK);
    plant.task = task;
    for (int j = 0; j < kJ; ++j) { plant.q[j] = cfg.start_posture_rad[j]; }
    checkpoint_size = iwpgpe_checkpoint_size(task);
    REQUIRE(checkpoint_size > 0U);
  }
  void feed(const iwpgpe_input& in) {
    std::memset(&out, 0xFF, sizeof out);  // every field must be written
    iwpgpe_tick(ctx, &in, &out);
    last_in = in;
    plant.step(out.torque_Nm);
  }
  void step() {
    feed(plant.input(1));
    if (out.phase == IWPGPE_PHASE_FAULT) {
      feed(plant.input(0));
      feed(plant.input(1));
    }
  }
  Bytes learner() const {
    Bytes b(checkpoint_size);
    std::size_t written = 0;
    REQUIRE(iwpgpe_save(ctx, b.data(), b.size(), &written) == IWPGPE_OK);
    REQUIRE(written == checkpoint_size);
    return b;
  }
  Bytes bytes() const {
    Bytes b(sizeof storage->s);
    std::memcpy(b.data(), &storage->s, b.size());
    return b;
  }
};

/// The context's state: its storage bytes and the harness around it.
struct State {
  Bytes storage;
  Plant plant;
  iwpgpe_input last_in{};
  iwpgpe_output out{};
};
State save_state(const Live& l) { return State{l.bytes(), l.plant, l.last_in, l.out}; }
void restore(Live& l, const State& s) {
  std::memcpy(&l.storage->s, s.storage.data(), s.storage.size());
  l.plant = s.plant;
  l.last_in = s.last_in;
  l.out = s.out;
}

struct Snapshot {
  std::string name;
  State state;
  iwpgpe_input nominal{};
  iwpgpe_output nominal_out{};
  Bytes learner_nominal, learner_refused;
  float mean_nominal[IWPGPE_MAX_PARAMS] = {};
  float last_return_nominal = 0;
  std::uint32_t discarded_nominal = 0, discarded_refused = 0;
  float last_return = 0;
  std::uint32_t counts[IWPGPE_STATUS_COUNT] = {};
};

/// Every refused sample is checked by the learner's whole checkpoint
/// (iwpgpe_save), an accepted one by what the C ABI shows of the learner —
/// θ's mean bit for bit, the last return, the discarded trials, the trial
/// and update counts — against the nominal tick's: a save costs 0.1–0.3 ms
/// here (a CRC-32 by nibbles over 24–32 KB; ~1 ms under qemu-aarch64), and
/// an accepted sample reaches the learner only through the TickController,
/// whose whole checkpoint test_float_classes.cpp compares for each accepted
/// sample of the same classes.
void check_as_nominal(const Live& l, const Snapshot& s) {
  float mean[IWPGPE_MAX_PARAMS] = {};
  REQUIRE(iwpgpe_mean(l.ctx, mean, IWPGPE_MAX_PARAMS) > 0U);
  CHECK(std::memcmp(mean, s.mean_nominal, sizeof mean) == 0);
  CHECK(same_bits(iwpgpe_last_return(l.ctx), s.last_return_nominal));
  CHECK(iwpgpe_discarded_rollouts(l.ctx) == s.discarded_nominal);
}

Snapshot make_snapshot(Live& l, const std::string& name) {
  Snapshot s;
  s.name = name;
  s.state = save_state(l);
  s.nominal = l.plant.input(1);
  s.last_return = iwpgpe_last_return(l.ctx);
  for (int k = 0; k < IWPGPE_STATUS_COUNT; ++k) { s.counts[k] = iwpgpe_status_count(l.ctx, k); }
  const Bytes before = l.learner();
  const int phase_before = l.out.phase;
  l.feed(s.nominal);
  s.nominal_out = l.out;
  s.learner_nominal = l.learner();
  REQUIRE(iwpgpe_mean(l.ctx, s.mean_nominal, IWPGPE_MAX_PARAMS) > 0U);
  s.last_return_nominal = iwpgpe_last_return(l.ctx);
  s.discarded_nominal = iwpgpe_discarded_rollouts(l.ctx);
  const Bytes storage_nominal = l.bytes();
  // The snapshot replays bit for bit: the same output, the same storage.
  restore(l, s.state);
  l.feed(s.nominal);
  CHECK(std::memcmp(&l.out, &s.nominal_out, sizeof l.out) == 0);
  CHECK(l.bytes() == storage_nominal);
  restore(l, s.state);
  l.feed(l.plant.input(0));
  REQUIRE(l.out.phase == IWPGPE_PHASE_FAULT);
  s.learner_refused = l.learner();
  s.discarded_refused = iwpgpe_discarded_rollouts(l.ctx);
  // Outside a running trial an e-stop leaves the learner byte for byte as it was.
  if (phase_before != IWPGPE_PHASE_ROLLOUT) { CHECK(s.learner_refused == before); }
  restore(l, s.state);
  return s;
}

std::vector<Snapshot> snapshots(Live& l) {
  std::vector<Snapshot> out;
  bool have[8] = {};
  bool learned = false;
  std::uint32_t homing = 0;
  const std::uint32_t t_last = l.cfg.rollout_ticks - 1U;
  const auto keep = [&](int slot, const State& before, const std::string& name) {
    if (have[slot]) { return; }
    const State now = save_state(l);
    restore(l, before);
    out.push_back(make_snapshot(l, name));
    restore(l, now);
    have[slot] = true;
  };
  for (int i = 0; i < 20000 && !have[7]; ++i) {
    const State before = save_state(l);
    l.feed(l.plant.input(1));
    REQUIRE(l.out.phase != IWPGPE_PHASE_FAULT);
    homing = l.out.phase == IWPGPE_PHASE_HOMING ? homing + 1U : 0U;
    if (l.out.phase == IWPGPE_PHASE_HOMING && homing == 6U && learned && !have[0]) {
      keep(0, before, "homing");
      const State now = save_state(l);
      restore(l, before);
      iwpgpe_input bad = l.plant.input(1);
      bad.position_rad[2] = kNan;
      l.feed(bad);
      REQUIRE(l.out.fault_reason == IWPGPE_NON_FINITE_INPUT);
      out.push_back(make_snapshot(l, "fault, latched (no edge yet)"));
      restore(l, before);
      l.feed(l.plant.input(0));
      REQUIRE(l.out.fault_reason == IWPGPE_DISABLED);
      out.push_back(make_snapshot(l, "fault, the re-arming edge"));
      restore(l, now);
      have[1] = have[2] = true;
    }
    if (l.out.phase == IWPGPE_PHASE_ROLLOUT && learned) {
      if (l.out.rollout_tick == 0U) { keep(3, before, "rollout, its first tick"); }
      if (l.out.rollout_tick == t_last / 2U) { keep(4, before, "rollout, a middle tick"); }
      if (l.out.rollout_tick == t_last) { keep(5, before, "rollout, its last tick"); }
    }
    if (l.out.phase == IWPGPE_PHASE_RECORD) {
      keep(6, before, "record");
      learned = true;
    }
    if (l.out.phase == IWPGPE_PHASE_UPDATE && have[6]) { keep(7, before, "update, its first slice"); }
  }
  REQUIRE(out.size() == 8U);
  return out;
}

struct Tally {
  std::uint32_t cases = 0, refused = 0, resumed = 0;
};

void run_case(Live& l, const Snapshot& s, const iwpgpe_input& hostile, const std::string& what, Tally& tally,
              bool resume = false) {
  INFO("task " << l.cfg.task << ", fault mode " << l.cfg.fault_mode << ", snapshot: " << s.name << ", case: " << what);
  const iwpgpe_config& c = l.cfg;
  const int g = model(hostile, &s.state.last_in, c);
  INFO("model: " << iwpgpe_status_name(g));
  restore(l, s.state);
  l.feed(hostile);
  const iwpgpe_output o = l.out;
  check_limits(o, c);
  ++tally.cases;
  if (g != IWPGPE_OK) {
    ++tally.refused;
    const bool was_fault = s.state.out.phase == IWPGPE_PHASE_FAULT;
    CHECK(o.phase == IWPGPE_PHASE_FAULT);
    CHECK(std::string(iwpgpe_status_name(o.status)) == iwpgpe_status_name(g));
    CHECK(o.fault_reason == (was_fault ? s.state.out.fault_reason : g));
    const bool zero_torque = unusable(g) || c.fault_mode == IWPGPE_FAULT_ZERO_TORQUE;
    for (int j = 0; j < kJ; ++j) {
      CHECK(o.desired_velocity_rad_s[j] == 0.0f);
      if (zero_torque) { CHECK(o.torque_Nm[j] == 0.0f); }
      // The posture held: the latched one, or this usable reading clamped
      // into the limits, or the last usable one.
      float hold = s.state.out.desired_position_rad[j];
      if (!was_fault) {
        const float q = unusable(g) ? s.state.last_in.position_rad[j] : hostile.position_rad[j];
        hold = std::min(std::max(q, c.position_min_rad[j]), c.position_max_rad[j]);
      }
      CHECK(same_bits(o.desired_position_rad[j], hold));
    }
    CHECK(l.learner() == s.learner_refused);
    CHECK(iwpgpe_discarded_rollouts(l.ctx) == s.discarded_refused);
    CHECK(same_bits(iwpgpe_last_return(l.ctx), s.last_return));
    CHECK(iwpgpe_status_count(l.ctx, g) == s.counts[g] + 1U);
    const iwpgpe_input follow = l.plant.input(1);
    const int g2 = model(follow, std::isfinite(hostile.timestamp_s) ? &hostile : &s.state.last_in, c);
    l.feed(follow);
    check_limits(l.out, c);
    CHECK(l.out.status == g2);
  } else {
    CHECK(o.phase == s.nominal_out.phase);
    CHECK(o.status == s.nominal_out.status);
    CHECK(o.rollout_tick == s.nominal_out.rollout_tick);
    CHECK(o.rollouts_completed == s.nominal_out.rollouts_completed);
    CHECK(o.updates == s.nominal_out.updates);
    check_as_nominal(l, s);
    l.feed(l.plant.input(1));
    check_limits(l.out, c);
    if (l.out.phase == IWPGPE_PHASE_FAULT) {  // a finding of this sample, on the next tick
      const int why = l.out.fault_reason;
      CHECK((why == IWPGPE_STALE_INPUT || why == IWPGPE_DRIVE_MISMATCH || why == IWPGPE_OUT_OF_RANGE ||
             why == IWPGPE_NON_FINITE_INPUT));
    }
  }
  if (!resume) { return; }
  const std::uint32_t completed = l.out.rollouts_completed;
  const std::uint32_t updates = l.out.updates;
  bool recorded = false;
  for (int i = 0; i < 2000 && !recorded; ++i) {
    l.step();
    check_limits(l.out, c);
    recorded = (l.out.phase == IWPGPE_PHASE_RECORD && l.out.status == IWPGPE_OK && l.out.rollouts_completed > completed) ||
               l.out.updates > updates;
  }
  CHECK(recorded);
  CHECK(std::isfinite(iwpgpe_last_return(l.ctx)));
  tally.resumed += recorded ? 1U : 0U;
}

// ---- the float fields of iwpgpe_input ----------------------------------------------------

enum class Field { kPosition, kVelocity, kMeasurement, kTorqueMeasured, kTorqueUnmeasured, kTorqueHighBitOnly };
const char* field_name(Field f) {
  switch (f) {
    case Field::kPosition: return "position_rad";
    case Field::kVelocity: return "velocity_rad_s";
    case Field::kMeasurement: return "measurement";
    case Field::kTorqueMeasured: return "torque_Nm (valid bit set)";
    case Field::kTorqueUnmeasured: return "torque_Nm (valid bit clear)";
    case Field::kTorqueHighBitOnly: return "torque_Nm (valid bits from IWPGPE_JOINTS up only)";
  }
  return "?";
}
int field_size(Field f) { return f == Field::kMeasurement ? IWPGPE_MAX_MEASUREMENTS : kJ; }
constexpr Field kFields[] = {Field::kPosition,       Field::kVelocity,          Field::kMeasurement,
                             Field::kTorqueMeasured, Field::kTorqueUnmeasured, Field::kTorqueHighBitOnly};

std::vector<FloatClass> classes_of(Field f, int i, const iwpgpe_config& c) {
  std::vector<FloatClass> v = special_classes();
  switch (f) {
    case Field::kPosition:
      add_limit(v, c.position_min_rad[i], "position_min");
      add_limit(v, c.position_max_rad[i], "position_max");
      add_limit(v, c.position_min_rad[i] - c.reading_margin_rad, "position_min - reading_margin");
      add_limit(v, c.position_max_rad[i] + c.reading_margin_rad, "position_max + reading_margin");
      add_limit(v, c.start_posture_rad[i] - c.settle_position_rad, "start - settle_position");
      add_limit(v, c.start_posture_rad[i] + c.settle_position_rad, "start + settle_position");
      break;
    case Field::kVelocity:
      add_symmetric_limit(v, c.velocity_max_rad_s[i], "velocity_max");
      add_symmetric_limit(v, c.reading_velocity_max_rad_s, "reading_velocity_max");
      add_symmetric_limit(v, c.settle_velocity_rad_s, "settle_velocity");
      break;
    case Field::kMeasurement:
      add_symmetric_limit(v, std::sqrt(FLT_MAX), "sqrt(FLT_MAX)");
      add_symmetric_limit(v, 3.14159265f, "pi");
      break;
    case Field::kTorqueMeasured:
    case Field::kTorqueUnmeasured:
    case Field::kTorqueHighBitOnly:
      add_symmetric_limit(v, c.torque_max_Nm[i], "torque_max");
      add_symmetric_limit(v, c.drive_torque_tolerance_Nm, "drive_torque_tolerance");
      break;
  }
  return v;
}

float* field_ptr(iwpgpe_input& in, Field f, int i) {
  switch (f) {
    case Field::kPosition: return &in.position_rad[i];
    case Field::kVelocity: return &in.velocity_rad_s[i];
    case Field::kMeasurement: return &in.measurement[i];
    case Field::kTorqueMeasured:
    case Field::kTorqueUnmeasured:
    case Field::kTorqueHighBitOnly: break;
  }
  return &in.torque_Nm[i];
}
void set_field(iwpgpe_input& in, Field f, int i, const FloatClass& k) {
  float* p = field_ptr(in, f, i);
  *p = k.value;
  const std::uint32_t bit = 1U << static_cast<unsigned>(i);
  if (f == Field::kTorqueMeasured) { in.torque_valid |= bit; }
  if (f == Field::kTorqueUnmeasured) { in.torque_valid &= ~bit; }
  if (f == Field::kTorqueHighBitOnly) { in.torque_valid = ~((1U << kJ) - 1U); }
  if (is_signalling(k.value)) { REQUIRE(is_signalling(*p)); }  // handed over still signalling
}

constexpr int kTasks[] = {IWPGPE_TASK_REACHING, IWPGPE_TASK_CART_POLE};
constexpr int kModes[] = {IWPGPE_FAULT_HOLD_POSTURE, IWPGPE_FAULT_ZERO_TORQUE};
/// The one-field matrices run on two of the four (task, fault mode) pairs,
/// which between them take each task and each mode; the all-at-once sets
/// and the NULL sample on all four.
struct TaskMode {
  int task, mode;
};
constexpr TaskMode kDiagonal[] = {{IWPGPE_TASK_REACHING, IWPGPE_FAULT_HOLD_POSTURE},
                                  {IWPGPE_TASK_CART_POLE, IWPGPE_FAULT_ZERO_TORQUE}};

}  // namespace

TEST_CASE("C ABI float classes: every class in every iwpgpe_input float field, one at a time, every phase") {
  Tally tally;
  for (const TaskMode& tm : kDiagonal) {
    {
      Live l(tm.task, tm.mode);
      const std::vector<Snapshot> snaps = snapshots(l);
      for (const Snapshot& s : snaps) {
        for (Field f : kFields) {
          for (int i = 0; i < field_size(f); ++i) {
            for (const FloatClass& k : classes_of(f, i, l.cfg)) {
              iwpgpe_input in = s.nominal;
              set_field(in, f, i, k);
              run_case(l, s, in, std::string(field_name(f)) + "[" + std::to_string(i) + "] = " + k.name, tally);
            }
          }
        }
      }
    }
  }
  WARN("C ABI one-field cases: " << tally.cases << " (" << tally.refused << " refused)");
  CHECK(tally.refused > 0U);
  CHECK(tally.cases > tally.refused);
}

TEST_CASE("C ABI float classes: timestamp, sequence, torque_valid and enable values, every phase") {
  Tally tally;
  for (const TaskMode& tm : kDiagonal) {
    {
      Live l(tm.task, tm.mode);
      const std::vector<Snapshot> snaps = snapshots(l);
      for (const Snapshot& s : snaps) {
        const double t0 = s.state.last_in.timestamp_s;
        const double p = static_cast<double>(l.cfg.period_s);
        const std::uint32_t q0 = s.state.last_in.sequence;
        const std::vector<iwpgpe_test::DoubleClass> times = iwpgpe_test::timestamp_classes(t0, p);
        for (const auto& t : times) {
          iwpgpe_input in = s.nominal;
          in.timestamp_s = t.value;
          if (is_signalling(t.value)) { REQUIRE(is_signalling(in.timestamp_s)); }
          run_case(l, s, in, "timestamp_s = " + t.name, tally);
        }
        for (std::uint32_t q : iwpgpe_test::sequence_cases(q0)) {
          iwpgpe_input in = s.nominal;
          in.sequence = q;
          run_case(l, s, in, "sequence = previous + " + std::to_string(q - q0), tally);
        }
        for (std::uint32_t v : iwpgpe_test::torque_valid_cases()) {
          iwpgpe_input in = s.nominal;
          in.torque_valid = v;
          run_case(l, s, in, "torque_valid = " + std::to_string(v), tally);
          for (float& t : in.torque_Nm) { t = kNan; }
          run_case(l, s, in, "torque_valid = " + std::to_string(v) + ", every torque NaN", tally);
        }
        for (int e : {0, 1, 2, -1, 256, 257, INT_MIN, INT_MAX}) {
          iwpgpe_input in = s.nominal;
          in.enable = e;
          run_case(l, s, in, "enable = " + std::to_string(e), tally);
        }
      }
    }
  }
  WARN("C ABI timestamp, sequence, torque_valid, enable cases: " << tally.cases << " (" << tally.refused << " refused)");
}

TEST_CASE("C ABI float classes: all fields at once, every input failure combination, and learning resumes") {
  Tally tally;
  for (int task : kTasks) {
    for (int mode : kModes) {
      Live l(task, mode);
      const iwpgpe_config& c = l.cfg;
      const std::vector<Snapshot> snaps = snapshots(l);
      for (const Snapshot& s : snaps) {
        for (const FloatClass& k : special_classes()) {
          iwpgpe_input in = s.nominal;
          for (Field f : {Field::kPosition, Field::kVelocity, Field::kMeasurement, Field::kTorqueMeasured}) {
            for (int i = 0; i < field_size(f); ++i) { set_field(in, f, i, k); }
          }
          run_case(l, s, in, "every field = " + k.name, tally, true);
        }
        std::size_t longest = 0;
        for (Field f : kFields) { longest = std::max(longest, classes_of(f, 0, c).size()); }
        for (std::size_t n = 0; n < longest; ++n) {
          iwpgpe_input in = s.nominal;
          for (Field f : {Field::kPosition, Field::kVelocity, Field::kMeasurement, Field::kTorqueMeasured}) {
            for (int i = 0; i < field_size(f); ++i) {
              const std::vector<FloatClass> ks = classes_of(f, i, c);
              set_field(in, f, i, ks[n % ks.size()]);
            }
          }
          run_case(l, s, in, "every field = its class " + std::to_string(n), tally);
        }
        {
          iwpgpe_input in = s.nominal;
          for (int j = 0; j < kJ; ++j) {
            const bool up = j % 2 == 0;
            in.position_rad[j] = up ? c.position_max_rad[j] + c.reading_margin_rad : c.position_min_rad[j] - c.reading_margin_rad;
            in.velocity_rad_s[j] = up ? c.reading_velocity_max_rad_s : -c.reading_velocity_max_rad_s;
            in.torque_Nm[j] = up ? -c.torque_max_Nm[j] : c.torque_max_Nm[j];
          }
          for (float& m : in.measurement) { m = 1e18f; }
          run_case(l, s, in, "every field at the edge the checks still accept", tally, true);
        }
        for (unsigned set = 0; set < 32U; ++set) {
          iwpgpe_input in = s.nominal;
          if ((set & 1U) != 0U) { in.velocity_rad_s[1] = kNan; }
          if ((set & 2U) != 0U) { in.position_rad[3] = c.position_max_rad[3] + 2.0f * c.reading_margin_rad; }
          if ((set & 4U) != 0U) { in.sequence = s.state.last_in.sequence; }
          if ((set & 8U) != 0U) { in.timestamp_s = s.state.last_in.timestamp_s + 1.0; }
          if ((set & 16U) != 0U) { in.enable = 2; }
          run_case(l, s, in, "input failures " + std::to_string(set), tally);
        }
      }
    }
  }
  WARN("C ABI all-at-once cases: " << tally.cases << " (" << tally.refused << " refused), learning resumed after "
                                   << tally.resumed << " (each class everywhere, and the edge)");
  CHECK(tally.resumed == 4U * 8U * 14U);
}

TEST_CASE("C ABI float classes: a NULL sample in every phase is a counted non-finite fault with zero torque") {
  std::uint32_t cases = 0;
  for (int task : kTasks) {
    for (int mode : kModes) {
      Live l(task, mode);
      const std::vector<Snapshot> snaps = snapshots(l);
      for (const Snapshot& s : snaps) {
        INFO("task " << task << ", mode " << mode << ", snapshot " << s.name);
        restore(l, s.state);
        iwpgpe_output o;
        std::memset(&o, 0xFF, sizeof o);
        iwpgpe_tick(l.ctx, nullptr, &o);
        ++cases;
        check_limits(o, l.cfg);
        CHECK(o.phase == IWPGPE_PHASE_FAULT);
        CHECK(o.status == IWPGPE_NON_FINITE_INPUT);
        CHECK(o.fault_reason == (s.state.out.phase == IWPGPE_PHASE_FAULT ? s.state.out.fault_reason : IWPGPE_NON_FINITE_INPUT));
        for (int j = 0; j < kJ; ++j) {
          CHECK(o.torque_Nm[j] == 0.0f);
          CHECK(o.desired_velocity_rad_s[j] == 0.0f);
        }
        CHECK(l.learner() == s.learner_refused);
        CHECK(iwpgpe_status_count(l.ctx, IWPGPE_NON_FINITE_INPUT) == s.counts[IWPGPE_NON_FINITE_INPUT] + 1U);
      }
    }
  }
  WARN("C ABI NULL-sample cases: " << cases);
}
