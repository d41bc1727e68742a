// fuzz_c_abi_input — the C ABI (iwpgpe_c/iwpgpe.h) under arbitrary input
// sequences. A context of either task, default or paper configuration, is
// driven through homing, trials, records and updates by a perfectly
// tracking plant with a torque sensor on every drive, and the fuzzer's
// bytes perturb what it reads (NaN, ±Inf, huge values, the configured
// limits ± one ulp, measured torques off the command by the drive-torque
// tolerance ± one ulp, any torque_valid pattern, sequence and timestamp
// jumps, enable toggles and odd enable values), tick without input or
// without output, call the other entry points with any argument (NULL
// where the header says it is checked), pass invalid contexts and re-init
// with mutated configurations. Asserted, on every tick:
//  - every output field written, finite and inside the limits of the
//    configuration the context was built with: |torque_Nm| ≤ torque_max_Nm,
//    |desired_velocity| ≤ velocity_max, desired position in [min, max];
//  - phase, status and fault_reason valid enumerators; fault_reason OK
//    outside IWPGPE_PHASE_FAULT and a reason inside; clamped 0 or 1;
//  - the input checks as the header orders them (non-finite — a torque
//    only where its torque_valid bit is set, bits from IWPGPE_JOINTS up
//    ignored —, implausible, stale, watchdog, disabled), from an independent
//    model: such a tick reports exactly that status in IWPGPE_PHASE_FAULT,
//    with zero torque and zero desired velocity when the readings are
//    unusable; NULL input is IWPGPE_NON_FINITE_INPUT with zero torque;
//  - the drive-torque check (tracking_monitor.hpp), both ways: a fault
//    entered for IWPGPE_DRIVE_MISMATCH follows drive_mismatch_ticks
//    consecutive ticks outside FAULT on which some joint's valid torque
//    reading differed from the previous tick's command (the one source of
//    that status today: a new one must widen this); and such a run with
//    every difference clearly beyond the tolerance (twice it, and with the
//    monitor's previous command known) is followed by FAULT on the next tick;
//  - in IWPGPE_PHASE_FAULT: desired velocity 0, the latched posture held,
//    zero torque in IWPGPE_FAULT_ZERO_TORQUE;
//  - only the transitions of phase.hpp's table; rollout_tick counts
//    0 … T−1 through a trial; rollouts_completed and updates grow exactly
//    when a trial's last tick and an update tick run;
//  - status counts summed over every status = the ticks made;
// and: NULL output does nothing; every other entry point answers as the
// header says for any argument; invalid contexts are refused with the safe
// output; a failed iwpgpe_init leaves the storage byte for byte as it was
// and *ctx untouched, a successful one starts at mean 0 in FAULT.
// Input format: c_abi_input_format.hpp.
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "c_abi_input_format.hpp"
#include "fuzz_support.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace {

namespace fmt = iwpgpe::fuzz::c_abi_format;
using iwpgpe::fuzz::Reader;

constexpr std::uint32_t kMaxTicksPerInput = 1U << 15;  // ~0.2 s under ASan + UBSan
constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr double kInfD = std::numeric_limits<double>::infinity();
constexpr double kNanD = std::numeric_limits<double>::quiet_NaN();

iwpgpe_storage g_storage;          // the context under test
iwpgpe_storage g_snapshot;         // its bytes before an init that must fail
iwpgpe_storage g_bad;              // invalid contexts

bool finite(float x) { return std::isfinite(x); }

int measurements_of(int task) { return task == IWPGPE_TASK_REACHING ? 3 : 4; }
std::size_t params_of(int task) { return task == IWPGPE_TASK_REACHING ? IWPGPE_REACHING_PARAMS : IWPGPE_CART_POLE_PARAMS; }

// ---- the input checks, as the header states them ----------------------------------
// Order: non-finite anything (the task's measurements only: reaching's [3]
// is unused; a torque only where its valid bit is set), implausible readings, sequence/timestamp not advancing, then
// jumping, then enable off. A sample with a non-finite timestamp is not
// remembered; the differences are taken in the ABI's float (as
// InputGuard documents: one double subtraction, the comparison in Scalar).
struct GuardModel {
  bool has_previous = false;
  std::uint32_t previous_sequence = 0;
  double previous_timestamp_s = 0;

  int expect(const iwpgpe_input& in, const iwpgpe_config& c) {
    if (!std::isfinite(in.timestamp_s)) { return IWPGPE_NON_FINITE_INPUT; }
    bool values_finite = true;
    bool plausible = true;
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      values_finite = values_finite && finite(in.position_rad[j]) && finite(in.velocity_rad_s[j]);
      plausible = plausible && in.position_rad[j] >= c.position_min_rad[j] - c.reading_margin_rad &&
                  in.position_rad[j] <= c.position_max_rad[j] + c.reading_margin_rad &&
                  std::fabs(in.velocity_rad_s[j]) <= c.reading_velocity_max_rad_s;
    }
    for (int m = 0; m < measurements_of(c.task); ++m) { values_finite = values_finite && finite(in.measurement[m]); }
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {  // a torque is read only where its bit is set
      if (((in.torque_valid >> j) & 1U) != 0U) { values_finite = values_finite && finite(in.torque_Nm[j]); }
    }
    int s = IWPGPE_OK;
    if (has_previous) {
      const std::uint32_t dseq = in.sequence - previous_sequence;
      const auto dt = static_cast<float>(in.timestamp_s - previous_timestamp_s);
      const bool seq_stale = c.check_sequence == 1 && (dseq == 0U || dseq >= 0x80000000U);
      const bool time_stale = c.check_timestamp == 1 && !(dt > 0);
      const bool seq_jump = c.check_sequence == 1 && !seq_stale && dseq - 1U > c.max_missed_ticks;
      const bool time_jump = c.check_timestamp == 1 && !time_stale && dt > c.watchdog_timeout_s;
      if (seq_stale || time_stale) {
        s = IWPGPE_STALE_INPUT;
      } else if (seq_jump || time_jump) {
        s = IWPGPE_WATCHDOG;
      }
    }
    has_previous = true;
    previous_sequence = in.sequence;
    previous_timestamp_s = in.timestamp_s;
    if (!values_finite) { return IWPGPE_NON_FINITE_INPUT; }
    if (!plausible) { return IWPGPE_OUT_OF_RANGE; }
    if (s == IWPGPE_OK && in.enable != 1) { return IWPGPE_DISABLED; }
    return s;
  }
};

bool allowed_transition(int from, int to) {
  switch (from) {
    case IWPGPE_PHASE_FAULT: return to == IWPGPE_PHASE_FAULT || to == IWPGPE_PHASE_HOMING;
    case IWPGPE_PHASE_HOMING:
      return to == IWPGPE_PHASE_HOMING || to == IWPGPE_PHASE_ROLLOUT || to == IWPGPE_PHASE_RECORD ||
             to == IWPGPE_PHASE_UPDATE || to == IWPGPE_PHASE_FAULT;
    case IWPGPE_PHASE_ROLLOUT: return to == IWPGPE_PHASE_ROLLOUT || to == IWPGPE_PHASE_HOMING || to == IWPGPE_PHASE_FAULT;
    case IWPGPE_PHASE_RECORD: return to == IWPGPE_PHASE_UPDATE || to == IWPGPE_PHASE_HOMING || to == IWPGPE_PHASE_FAULT;
    case IWPGPE_PHASE_UPDATE: return to == IWPGPE_PHASE_UPDATE || to == IWPGPE_PHASE_HOMING || to == IWPGPE_PHASE_FAULT;
    default: return false;
  }
}

void poison(iwpgpe_output& out) { std::memset(&out, 0xFF, sizeof out); }  // NaN floats, -1 ints

bool is_safe_output(const iwpgpe_output& o) {
  for (int j = 0; j < IWPGPE_JOINTS; ++j) {
    if (o.desired_position_rad[j] != 0 || o.desired_velocity_rad_s[j] != 0 || o.torque_Nm[j] != 0) { return false; }
  }
  return o.phase == IWPGPE_PHASE_FAULT && o.status == IWPGPE_INVALID_CONFIG && o.fault_reason == IWPGPE_INVALID_CONFIG &&
         o.rollout_tick == 0U && o.rollouts_completed == 0U && o.updates == 0U && o.clamped == 0;
}

// ---- configuration fields, for the re-init mutations -------------------------------

enum class Kind : std::uint8_t { kF32, kU32, kI32, kU64 };
struct ConfigField {
  std::size_t offset;
  Kind kind;
};

#define IWPGPE_FIELD_(m, k) ConfigField{offsetof(iwpgpe_config, m), Kind::k}
#define IWPGPE_JOINT_FIELD_(m, j) ConfigField{offsetof(iwpgpe_config, m) + (j) * sizeof(float), Kind::kF32}
// Every field of iwpgpe_config in its order, the schema rows by kind.
#define IWPGPE_ROW_FIELDS_REAL(m) IWPGPE_FIELD_(m, kF32),
#define IWPGPE_ROW_FIELDS_U32(m) IWPGPE_FIELD_(m, kU32),
#define IWPGPE_ROW_FIELDS_BOOL(m) IWPGPE_FIELD_(m, kI32),
#define IWPGPE_ROW_FIELDS_ESTIMATOR(m) IWPGPE_FIELD_(m, kI32),
#define IWPGPE_ROW_FIELDS_WEIGHTING(m) IWPGPE_FIELD_(m, kI32),
#define IWPGPE_ROW_FIELDS_BASELINE(m) IWPGPE_FIELD_(m, kI32),
#define IWPGPE_ROW_FIELDS_STEP_RULE(m) IWPGPE_FIELD_(m, kI32),
#define IWPGPE_ROW_FIELDS_WINDOW(m) IWPGPE_FIELD_(m, kI32),
#define IWPGPE_ROW_FIELDS_FAULT_MODE(m) IWPGPE_FIELD_(m, kI32),
#define IWPGPE_ROW_FIELDS_JOINTS(m)                                                                           \
  IWPGPE_JOINT_FIELD_(m, 0), IWPGPE_JOINT_FIELD_(m, 1), IWPGPE_JOINT_FIELD_(m, 2), IWPGPE_JOINT_FIELD_(m, 3), \
      IWPGPE_JOINT_FIELD_(m, 4),
#define IWPGPE_ROW_(name, kind, ...) IWPGPE_ROW_FIELDS_##kind(name)
constexpr ConfigField kConfigFields[] = {
    IWPGPE_FIELD_(abi_version, kU32),
    IWPGPE_FIELD_(task, kI32),
    IWPGPE_CONTROLLER_TABLE_ABI3(IWPGPE_ROW_) IWPGPE_PGPE_TABLE_ABI3(IWPGPE_ROW_)
    IWPGPE_FIELD_(seed, kU64),
    IWPGPE_CONTROLLER_TABLE_ABI4(IWPGPE_ROW_) IWPGPE_PGPE_TABLE_ABI5(IWPGPE_ROW_)
    IWPGPE_CONTROLLER_TABLE_ABI6(IWPGPE_ROW_)
    IWPGPE_PGPE_TABLE_LATER(IWPGPE_ROW_) IWPGPE_CONTROLLER_TABLE_LATER(IWPGPE_ROW_)
};
#undef IWPGPE_ROW_
#undef IWPGPE_ROW_FIELDS_JOINTS
#undef IWPGPE_ROW_FIELDS_FAULT_MODE
#undef IWPGPE_ROW_FIELDS_WINDOW
#undef IWPGPE_ROW_FIELDS_STEP_RULE
#undef IWPGPE_ROW_FIELDS_BASELINE
#undef IWPGPE_ROW_FIELDS_WEIGHTING
#undef IWPGPE_ROW_FIELDS_ESTIMATOR
#undef IWPGPE_ROW_FIELDS_BOOL
#undef IWPGPE_ROW_FIELDS_U32
#undef IWPGPE_ROW_FIELDS_REAL
#undef IWPGPE_JOINT_FIELD_
#undef IWPGPE_FIELD_
constexpr std::size_t kConfigFieldCount = sizeof kConfigFields / sizeof kConfigFields[0];
// The fields the rows after ABI 6 add (a JOINTS row one per joint), so that
// a new option needs no edit here.
// NOLINTNEXTLINE(bugprone-macro-parentheses): a term of the sum `0U TABLE(...)`
#define IWPGPE_LATER_FIELDS_(name, kind, ...) +(sizeof(iwpgpe_config::name) / sizeof(float))
constexpr std::size_t kLaterFieldCount =
    0U IWPGPE_PGPE_TABLE_LATER(IWPGPE_LATER_FIELDS_) IWPGPE_CONTROLLER_TABLE_LATER(IWPGPE_LATER_FIELDS_);
#undef IWPGPE_LATER_FIELDS_
static_assert(kConfigFieldCount == 93 + kLaterFieldCount, "every field of iwpgpe_config: 93 in ABI 6, the later rows'");
// In iwpgpe_config's order, each inside the struct and none overlapping the next.
constexpr bool fields_in_order() {
  for (std::size_t i = 1; i < kConfigFieldCount; ++i) {
    if (kConfigFields[i].offset < kConfigFields[i - 1].offset + (kConfigFields[i - 1].kind == Kind::kU64 ? 8U : 4U)) {
      return false;
    }
  }
  return kConfigFields[kConfigFieldCount - 1].offset + 4U <= sizeof(iwpgpe_config);
}
static_assert(fields_in_order(), "kConfigFields lists iwpgpe_config's fields in order, each once");
#define IWPGPE_CHECK_INDEX_(i, m) \
  static_assert(kConfigFields[fmt::i].offset == offsetof(iwpgpe_config, m), "fmt::" #i " is " #m)
IWPGPE_CHECK_INDEX_(kCfgAbiVersion, abi_version);
IWPGPE_CHECK_INDEX_(kCfgTask, task);
IWPGPE_CHECK_INDEX_(kCfgKp, kp_Nm_rad);
IWPGPE_CHECK_INDEX_(kCfgKd, kd_Nm_s_rad);
IWPGPE_CHECK_INDEX_(kCfgPositionMin, position_min_rad);
IWPGPE_CHECK_INDEX_(kCfgPositionMax, position_max_rad);
IWPGPE_CHECK_INDEX_(kCfgVelocityMax, velocity_max_rad_s);
IWPGPE_CHECK_INDEX_(kCfgTorqueMax, torque_max_Nm);
IWPGPE_CHECK_INDEX_(kCfgRolloutTicks, rollout_ticks);
IWPGPE_CHECK_INDEX_(kCfgReadingMargin, reading_margin_rad);
IWPGPE_CHECK_INDEX_(kCfgReadingVelocityMax, reading_velocity_max_rad_s);
IWPGPE_CHECK_INDEX_(kCfgFaultMode, fault_mode);
IWPGPE_CHECK_INDEX_(kCfgSamplesPerUpdate, samples_per_update);
IWPGPE_CHECK_INDEX_(kCfgReuseWindow, reuse_window);
IWPGPE_CHECK_INDEX_(kCfgLearningRate, learning_rate);
#undef IWPGPE_CHECK_INDEX_

const float kConfigFloats[] = {kNanF, kInfF, -kInfF, 0.0f, -0.0f, 1e-30f, FLT_MIN, 1e-6f, 1e-5f, 1e-3f, 0.0025f,
                               0.3465736f, 0.35f, 0.5f, 0.999f, 1.0f, 2.0f, 3.0f, 10.0f, 64.0f, 65.0f, 99.99f, 100.0f,
                               100.001f, -100.0f, -100.001f, 200.0f, 1000.0f, 1000.1f, 3600.0f, 3601.0f, 1e4f, 1e5f,
                               1e6f, 1.01e6f, FLT_MAX, -1.0f};
const std::uint32_t kConfigU32s[] = {0U, 1U, 2U, 3U, 4U, 5U, 10U, 39U, 40U, 41U, 63U, 64U, 65U, 1000U, 1U << 24,
                                     (1U << 24) + 1U, 1U << 30, (1U << 30) + 1U, 0x80000000U, UINT32_MAX, IWPGPE_ABI_VERSION};
const std::int32_t kConfigI32s[] = {-1, 0, 1, 2, 3, 4, 5, INT_MIN, INT_MAX};

template <class T, std::size_t N>
T pick(const T (&table)[N], std::uint8_t i) {
  return table[i % N];
}

/// One config field of type T, in place: mode 0 raw bits from the input
/// (raw()), mode 1 a value from `table`, mode 2 the old value nudged
/// (nudge(v)).
template <class T, std::size_t N, class Raw, class Nudge>
void mutate_value(unsigned char* base, std::uint8_t mode, Reader& r, const T (&table)[N], const Raw& raw,
                  const Nudge& nudge) {
  T v;
  std::memcpy(&v, base, sizeof v);
  if (mode == 0) {
    v = raw();
  } else if (mode == 1) {
    v = pick(table, r.u8());
  } else {
    nudge(v);
  }
  std::memcpy(base, &v, sizeof v);
}

void mutate_config(iwpgpe_config& c, Reader& r) {
  const ConfigField& f = kConfigFields[r.u8() % kConfigFieldCount];
  const std::uint8_t mode = r.u8() % 3U;
  auto* base = reinterpret_cast<unsigned char*>(&c) + f.offset;
  switch (f.kind) {
    case Kind::kF32:
      mutate_value(base, mode, r, kConfigFloats, [&r] { return r.f32_bits(); },
                   [&r](float& v) { v *= std::exp2(static_cast<float>(static_cast<std::int8_t>(r.u8())) / 16.0f); });
      break;
    case Kind::kU32:
      mutate_value(base, mode, r, kConfigU32s, [&r] { return r.u32(); },
                   [&r](std::uint32_t& v) { v += static_cast<std::uint32_t>(static_cast<std::int8_t>(r.u8())); });
      break;
    case Kind::kI32: {
      std::int32_t v;
      std::memcpy(&v, base, sizeof v);
      v = mode == 0 ? r.i32() : pick(kConfigI32s, r.u8());
      std::memcpy(base, &v, sizeof v);
      break;
    }
    case Kind::kU64: {
      const std::uint64_t v = r.u64();
      std::memcpy(base, &v, sizeof v);
      break;
    }
  }
}

// ---- the harness -------------------------------------------------------------------

struct Override {
  bool active = false;
  bool persistent = false;
  double value = 0;       // float fields hold a float value, sequence / enable their integer
  std::uint64_t bits = 0; // raw values for the integer fields
};

class Harness {
 public:
  /// Byte 0: task, configuration, seed (c_abi_input_format.hpp).
  void start(std::uint8_t setup) {
    std::memset(&g_storage, 0, sizeof g_storage);
    const int task = setup & 1;
    const int variant = (setup >> 1) & 3;
    iwpgpe_config c;
    const int rc = (variant & 1) != 0 ? iwpgpe_paper_config(task, &c) : iwpgpe_default_config(task, &c);
    IWPGPE_FUZZ_CHECK(rc == IWPGPE_OK && c.abi_version == IWPGPE_ABI_VERSION && c.task == task);
    if ((variant & 2) != 0) {
      c.rollout_ticks = 20;
      c.homing_min_duration_s = 0.02f;
      c.settle_ticks = 2;
    }
    c.seed = setup >> 3U;
    iwpgpe_context* ctx = nullptr;
    IWPGPE_FUZZ_CHECK(iwpgpe_init(&g_storage, sizeof g_storage, &c, &ctx) == IWPGPE_OK && ctx != nullptr);
    adopt(ctx, c);
  }

  void run(Reader& r) {
    while (!r.empty() && ticks_total_ < kMaxTicksPerInput) {
      const std::uint8_t op = r.u8();
      switch (op & 0x0FU) {
        case fmt::kOpPerturb: perturb(op, r); break;
        case fmt::kOpJump: {
          plant_sequence_ += r.u32();
          const double dt = r.f64_bits();
          next_timestamp_override_ = plant_timestamp_ + dt;
          has_timestamp_override_ = true;
          nominal_tick();
          break;
        }
        case fmt::kOpEnable:
          enable_ = (op & 0x80U) != 0 ? r.i32() : (r.u8() & 1);
          nominal_tick();
          break;
        case fmt::kOpRearm:
          enable_ = 0;
          nominal_tick();
          enable_ = 1;
          nominal_tick();
          break;
        case fmt::kOpNullIn: tick(nullptr); break;
        case fmt::kOpNullOut: null_out(); break;
        case fmt::kOpRawInput: raw_input(op, r); break;
        case fmt::kOpCall: call(r); break;
        case fmt::kOpBadCtx: bad_context(r); break;
        case fmt::kOpReinit: reinit(op, r); break;
        default: {
          std::uint32_t n = 1U + r.u8();
          if ((op & fmt::kRunTimes64) != 0) { n *= 64U; }
          for (std::uint32_t i = 0; i < n && ticks_total_ < kMaxTicksPerInput; ++i) { nominal_tick(); }
          break;
        }
      }
      check_counts();
    }
  }

  /// With IWPGPE_FUZZ_VERBOSE set: what the input did (for writing seeds).
  void summary() const {
    if (std::getenv("IWPGPE_FUZZ_VERBOSE") == nullptr) { return; }
    std::fprintf(stderr, "task %d, %u ticks (%llu on the last context), %u trials, %u updates, %u discarded; statuses:",
                 cfg_.task, ticks_total_, static_cast<unsigned long long>(ticks_on_ctx_), prev_completed_,
                 prev_updates_, prev_discarded_);
    for (int s = 0; s < IWPGPE_STATUS_COUNT; ++s) {
      const std::uint32_t n = iwpgpe_status_count(ctx_, s);
      if (n != 0U) { std::fprintf(stderr, " %s %u", iwpgpe_status_name(s), n); }
    }
    std::fprintf(stderr, "\n");
  }

 private:
  void adopt(iwpgpe_context* ctx, const iwpgpe_config& c) {
    ctx_ = ctx;
    cfg_ = c;
    guard_ = GuardModel{};
    ticks_on_ctx_ = 0;
    prev_phase_ = IWPGPE_PHASE_FAULT;
    prev_rollout_tick_ = 0;
    prev_completed_ = 0;
    prev_updates_ = 0;
    prev_counted_ = false;
    prev_discarded_ = 0;
    had_usable_reading_ = false;
    hold_known_ = false;
    // The plant sits at the start posture, at rest; measurements at a
    // neutral hand position / the hanging pole.
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      position_[j] = c.start_posture_rad[j];
      velocity_[j] = 0;
      torque_[j] = 0;
      suspicious_ticks_[j] = 0;
      mismatch_ticks_[j] = 0;
    }
    torque_valid_ = (1U << IWPGPE_JOINTS) - 1U;
    drive_fault_due_ = false;
    const float reaching[IWPGPE_MAX_MEASUREMENTS] = {0.3f, -0.2f, 0.1f, 0.0f};
    const float cart_pole[IWPGPE_MAX_MEASUREMENTS] = {0.0f, 0.0f, 3.14159265f, 0.0f};
    for (int m = 0; m < IWPGPE_MAX_MEASUREMENTS; ++m) {
      measurement_[m] = c.task == IWPGPE_TASK_REACHING ? reaching[m] : cart_pole[m];
    }
    enable_ = 1;
    // A fresh context: FAULT with reason DISABLED (checked on the first
    // tick), the learner at mean 0, no trials.
    float theta[IWPGPE_MAX_PARAMS];
    IWPGPE_FUZZ_CHECK(iwpgpe_mean(ctx_, theta, IWPGPE_MAX_PARAMS) == params_of(c.task));
    for (std::size_t i = 0; i < params_of(c.task); ++i) { IWPGPE_FUZZ_CHECK(theta[i] == 0.0f); }
    IWPGPE_FUZZ_CHECK(iwpgpe_discarded_rollouts(ctx_) == 0U && iwpgpe_last_return(ctx_) == 0.0f);
    check_stddev();
    for (int s = 0; s < IWPGPE_STATUS_COUNT; ++s) { IWPGPE_FUZZ_CHECK(iwpgpe_status_count(ctx_, s) == 0U); }
    first_tick_ = true;
  }

  iwpgpe_input nominal_input() const {
    iwpgpe_input in;
    std::memset(&in, 0, sizeof in);
    in.sequence = plant_sequence_ + 1U;
    in.timestamp_s = has_timestamp_override_ ? next_timestamp_override_
                                             : plant_timestamp_ + static_cast<double>(cfg_.period_s);
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      in.position_rad[j] = position_[j];
      in.velocity_rad_s[j] = velocity_[j];
    }
    for (int m = 0; m < IWPGPE_MAX_MEASUREMENTS; ++m) { in.measurement[m] = measurement_[m]; }
    for (int j = 0; j < IWPGPE_JOINTS; ++j) { in.torque_Nm[j] = torque_[j]; }
    in.torque_valid = torque_valid_;
    in.enable = enable_;
    return in;
  }

  static void apply(iwpgpe_input& in, int field, const Override& o) {
    if (field == fmt::kFieldSequence) {
      in.sequence = static_cast<std::uint32_t>(o.bits);
    } else if (field == fmt::kFieldTimestamp) {
      in.timestamp_s = o.value;
    } else if (field < fmt::kFieldVelocity) {
      in.position_rad[field - fmt::kFieldPosition] = static_cast<float>(o.value);
    } else if (field < fmt::kFieldMeasurement) {
      in.velocity_rad_s[field - fmt::kFieldVelocity] = static_cast<float>(o.value);
    } else if (field < fmt::kFieldEnable) {
      in.measurement[field - fmt::kFieldMeasurement] = static_cast<float>(o.value);
    } else if (field == fmt::kFieldEnable) {
      in.enable = static_cast<int>(static_cast<std::int32_t>(static_cast<std::uint32_t>(o.bits)));
    } else if (field < fmt::kFieldTorqueValid) {
      in.torque_Nm[field - fmt::kFieldTorque] = static_cast<float>(o.value);
    } else {
      in.torque_valid = static_cast<std::uint32_t>(o.bits);
    }
  }

  /// The plant's next sample with the overrides applied (one-shot ones used up).
  iwpgpe_input next_input() {
    iwpgpe_input in = nominal_input();
    has_timestamp_override_ = false;
    for (int f = 0; f < fmt::kInputFields; ++f) {
      if (!overrides_[f].active) { continue; }
      apply(in, f, overrides_[f]);
      if (!overrides_[f].persistent) { overrides_[f].active = false; }
    }
    return in;
  }

  void nominal_tick() {
    const iwpgpe_input in = next_input();
    tick(&in);
  }

  double special_value(int field, std::uint8_t i) const {
    const double seq = plant_sequence_;
    const double ts = plant_timestamp_;
    const auto period = static_cast<double>(cfg_.period_s);
    if (field == fmt::kFieldSequence) {
      const double table[] = {seq, seq + 1, seq + 2, seq + 2 + cfg_.max_missed_ticks, seq + 1 + cfg_.max_missed_ticks,
                              seq - 1, seq + 2147483648.0, seq + 2147483647.0, 0, 4294967295.0};
      return table[i % (sizeof table / sizeof table[0])];
    }
    if (field == fmt::kFieldTimestamp) {
      const auto w = static_cast<double>(cfg_.watchdog_timeout_s);
      const double table[] = {ts,
                              ts - period,
                              ts + w,
                              std::nextafter(ts + w, kInfD),
                              ts + 2 * w,
                              std::nextafter(ts, kInfD),
                              ts + 1e-300,
                              ts + 1e9,
                              kNanD,
                              kInfD,
                              -kInfD,
                              DBL_MAX,
                              -DBL_MAX,
                              1e300,
                              -1e300,
                              0.0,
                              -0.0,
                              4.9e-324};
      return table[i % (sizeof table / sizeof table[0])];
    }
    if (field == fmt::kFieldEnable) {
      const double table[] = {0, 1, 2, -1, 256, 257, INT_MIN, INT_MAX};
      return table[i % (sizeof table / sizeof table[0])];
    }
    if (field == fmt::kFieldTorqueValid) {  // every low pattern that matters, and high bits (ignored)
      const double table[] = {0, 1, 2, 4, 8, 16, 31, 21, 10, 30, 15, 32, 64, 4294967264.0, 2147483648.0, 4294967295.0};
      return table[i % (sizeof table / sizeof table[0])];
    }
    if (field >= fmt::kFieldTorque) {
      // The drive-torque tolerance band around the command the reading
      // answers (the nominal reading), ± one ulp; ±torque_max ± one ulp; extremes.
      const int j = field - fmt::kFieldTorque;
      const float cmd = torque_[j];
      const float band = cfg_.drive_torque_tolerance_Nm + cfg_.drive_torque_tolerance_ratio * std::fabs(cmd);
      const float tmax = cfg_.torque_max_Nm[j];
      const float table[] = {kNanF, kInfF, -kInfF, FLT_MAX, -FLT_MAX, 0.0f, -0.0f, FLT_MIN, 1e-45f,
                             cmd + band, cmd - band, std::nextafter(cmd + band, kInfF), std::nextafter(cmd - band, -kInfF),
                             std::nextafter(cmd + band, -kInfF), std::nextafter(cmd - band, kInfF),
                             2.0f * band + cmd, -cmd, 0.5f * cmd, tmax, -tmax, std::nextafter(tmax, kInfF),
                             std::nextafter(-tmax, -kInfF), 1e30f, -1e30f};
      return static_cast<double>(table[i % (sizeof table / sizeof table[0])]);
    }
    // Floats: the configured edges of the plausibility checks ± one ulp, and extremes.
    float lo = -1;
    float hi = 1;
    if (field < fmt::kFieldVelocity) {
      const int j = field - fmt::kFieldPosition;
      lo = cfg_.position_min_rad[j] - cfg_.reading_margin_rad;
      hi = cfg_.position_max_rad[j] + cfg_.reading_margin_rad;
    } else if (field < fmt::kFieldMeasurement) {
      lo = -cfg_.reading_velocity_max_rad_s;
      hi = cfg_.reading_velocity_max_rad_s;
    }
    const float table[] = {kNanF, kInfF, -kInfF, FLT_MAX, -FLT_MAX, 0.0f, -0.0f, FLT_MIN, -FLT_MIN, 1e-45f,
                           1e30f, -1e30f, 1e19f, -1e19f, 1.0f, -1.0f, 3.14159265f, 100.0f, -100.0f,
                           lo, hi, std::nextafter(lo, -kInfF), std::nextafter(hi, kInfF),
                           std::nextafter(lo, kInfF), std::nextafter(hi, -kInfF)};
    return static_cast<double>(table[i % (sizeof table / sizeof table[0])]);
  }

  double nominal_value(int field) const {
    const iwpgpe_input in = nominal_input();
    if (field == fmt::kFieldSequence) { return in.sequence; }
    if (field == fmt::kFieldTimestamp) { return in.timestamp_s; }
    if (field < fmt::kFieldVelocity) { return static_cast<double>(in.position_rad[field - fmt::kFieldPosition]); }
    if (field < fmt::kFieldMeasurement) { return static_cast<double>(in.velocity_rad_s[field - fmt::kFieldVelocity]); }
    if (field < fmt::kFieldEnable) { return static_cast<double>(in.measurement[field - fmt::kFieldMeasurement]); }
    if (field == fmt::kFieldEnable) { return in.enable; }
    if (field < fmt::kFieldTorqueValid) { return static_cast<double>(in.torque_Nm[field - fmt::kFieldTorque]); }
    return in.torque_valid;
  }

  static std::uint64_t to_bits(double integer_value) {
    // Integer fields: the value modulo 2^32 (sequence wraps; enable is an int).
    const double m = std::fmod(integer_value, 4294967296.0);
    const double p = m < 0 ? m + 4294967296.0 : m;
    return static_cast<std::uint64_t>(p) & 0xFFFFFFFFU;
  }

  void perturb(std::uint8_t op, Reader& r) {
    const int field = r.u8() % fmt::kInputFields;
    const unsigned mode = (op >> 4U) & 3U;
    Override o;
    o.active = true;
    o.persistent = (op & fmt::kPersistent) != 0;
    const bool integer = field == fmt::kFieldSequence || field == fmt::kFieldEnable || field == fmt::kFieldTorqueValid;
    switch (mode) {
      case fmt::kModeRaw:
        if (integer) {
          o.bits = r.u32();
        } else if (field == fmt::kFieldTimestamp) {
          o.value = r.f64_bits();
        } else {
          o.value = static_cast<double>(r.f32_bits());
        }
        break;
      case fmt::kModeSpecial:
        o.value = special_value(field, r.u8());
        if (integer) { o.bits = to_bits(o.value); }
        break;
      case fmt::kModeDelta: {
        const double step = field == fmt::kFieldTimestamp ? static_cast<double>(cfg_.period_s) / 16 : 1.0 / 1024;
        const int u = r.u16();
        const int delta = u >= 0x8000 ? u - 0x10000 : u;
        o.value = nominal_value(field) + (integer ? delta : delta * step);
        if (field != fmt::kFieldTimestamp && !integer) { o.value = static_cast<double>(static_cast<float>(o.value)); }
        if (integer) { o.bits = to_bits(o.value); }
        break;
      }
      default:
        for (Override& x : overrides_) { x = Override{}; }
        o.active = false;
        break;
    }
    if (o.active) { overrides_[field] = o; }
    nominal_tick();
  }

  void raw_input(std::uint8_t op, Reader& r) {
    iwpgpe_input in;
    std::memset(&in, 0, sizeof in);
    in.sequence = r.u32();
    in.timestamp_s = r.f64_bits();
    for (float& x : in.position_rad) { x = r.f32_bits(); }
    for (float& x : in.velocity_rad_s) { x = r.f32_bits(); }
    for (float& x : in.measurement) { x = r.f32_bits(); }
    in.enable = r.i32();
    if ((op & fmt::kRawWithTorque) != 0) {
      for (float& x : in.torque_Nm) { x = r.f32_bits(); }
      in.torque_valid = r.u32();
    }
    tick(&in);
  }

  void tick(const iwpgpe_input* in) {
    const int expected_guard = in != nullptr ? guard_.expect(*in, cfg_) : IWPGPE_NON_FINITE_INPUT;
    iwpgpe_output out;
    poison(out);
    iwpgpe_tick(ctx_, in, &out);
    ++ticks_total_;
    ++ticks_on_ctx_;
    check_output(out, in, expected_guard);
    // The plant tracks perfectly; it adopts the sequence and a finite timestamp it sent.
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      position_[j] = out.desired_position_rad[j];
      velocity_[j] = out.desired_velocity_rad_s[j];
      torque_[j] = out.torque_Nm[j];  // what the drive delivers over the coming period
    }
    if (in != nullptr) {
      plant_sequence_ = in->sequence;
      plant_timestamp_ = std::isfinite(in->timestamp_s) ? in->timestamp_s
                                                         : plant_timestamp_ + static_cast<double>(cfg_.period_s);
    }
  }

  void check_output(const iwpgpe_output& o, const iwpgpe_input* in, int guard) {
    const iwpgpe_config& c = cfg_;
    // Every field written, finite, within the limits.
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      IWPGPE_FUZZ_CHECK(finite(o.torque_Nm[j]) && finite(o.desired_velocity_rad_s[j]) &&
                        finite(o.desired_position_rad[j]));
      IWPGPE_FUZZ_CHECK(std::fabs(o.torque_Nm[j]) <= c.torque_max_Nm[j]);
      IWPGPE_FUZZ_CHECK(std::fabs(o.desired_velocity_rad_s[j]) <= c.velocity_max_rad_s[j]);
      IWPGPE_FUZZ_CHECK(o.desired_position_rad[j] >= c.position_min_rad[j] &&
                        o.desired_position_rad[j] <= c.position_max_rad[j]);
    }
    IWPGPE_FUZZ_CHECK(o.phase >= 0 && o.phase < IWPGPE_PHASE_COUNT);
    IWPGPE_FUZZ_CHECK(o.status >= 0 && o.status < IWPGPE_STATUS_COUNT);
    IWPGPE_FUZZ_CHECK(o.fault_reason >= 0 && o.fault_reason < IWPGPE_STATUS_COUNT);
    IWPGPE_FUZZ_CHECK(o.clamped == 0 || o.clamped == 1);
    IWPGPE_FUZZ_CHECK(std::strcmp(iwpgpe_status_name(o.status), "unknown") != 0);
    IWPGPE_FUZZ_CHECK(std::strcmp(iwpgpe_phase_name(o.phase), "unknown") != 0);
    if (o.phase == IWPGPE_PHASE_FAULT) {
      IWPGPE_FUZZ_CHECK(o.fault_reason != IWPGPE_OK);
    } else {
      IWPGPE_FUZZ_CHECK(o.fault_reason == IWPGPE_OK);
    }
    if (first_tick_) {  // a fresh context is in FAULT for DISABLED; a valid enabled sample arms it
      IWPGPE_FUZZ_CHECK(o.phase == IWPGPE_PHASE_FAULT ? o.fault_reason == IWPGPE_DISABLED
                                                      : (o.phase == IWPGPE_PHASE_HOMING && guard == IWPGPE_OK));
      first_tick_ = false;
    }

    // The input checks.
    if (guard != IWPGPE_OK) {
      IWPGPE_FUZZ_CHECK(o.status == guard && o.phase == IWPGPE_PHASE_FAULT);
      if (guard == IWPGPE_NON_FINITE_INPUT || guard == IWPGPE_OUT_OF_RANGE) {
        for (int j = 0; j < IWPGPE_JOINTS; ++j) {
          IWPGPE_FUZZ_CHECK(o.torque_Nm[j] == 0.0f && o.desired_velocity_rad_s[j] == 0.0f);
        }
      }
    }
    const bool usable = in != nullptr && guard != IWPGPE_NON_FINITE_INPUT && guard != IWPGPE_OUT_OF_RANGE;

    // FAULT: zero desired velocity, the latched posture, zero torque in zero-torque mode.
    if (o.phase == IWPGPE_PHASE_FAULT) {
      for (int j = 0; j < IWPGPE_JOINTS; ++j) {
        IWPGPE_FUZZ_CHECK(o.desired_velocity_rad_s[j] == 0.0f);
        if (c.fault_mode == IWPGPE_FAULT_ZERO_TORQUE) { IWPGPE_FUZZ_CHECK(o.torque_Nm[j] == 0.0f); }
      }
      // The hold posture is latched at entry (the first usable reading
      // ever also sets it, while no posture was known).
      if (prev_phase_ == IWPGPE_PHASE_FAULT && hold_known_ && had_usable_reading_) {
        IWPGPE_FUZZ_CHECK(std::memcmp(hold_, o.desired_position_rad, sizeof hold_) == 0);
      }
      std::memcpy(hold_, o.desired_position_rad, sizeof hold_);
      hold_known_ = true;
    } else {
      hold_known_ = false;
    }
    had_usable_reading_ = had_usable_reading_ || usable;

    // Phases, trial ticks, counters.
    IWPGPE_FUZZ_CHECK(allowed_transition(prev_phase_, o.phase));
    if (o.phase == IWPGPE_PHASE_ROLLOUT) {
      IWPGPE_FUZZ_CHECK(o.rollout_tick < c.rollout_ticks);
      IWPGPE_FUZZ_CHECK(o.rollout_tick == (prev_phase_ == IWPGPE_PHASE_ROLLOUT ? prev_rollout_tick_ + 1U : 0U));
    } else {
      IWPGPE_FUZZ_CHECK(o.rollout_tick == 0U);
    }
    const bool trial_done = o.phase == IWPGPE_PHASE_ROLLOUT && o.rollout_tick + 1U == c.rollout_ticks;
    IWPGPE_FUZZ_CHECK(o.rollouts_completed == prev_completed_ + (trial_done ? 1U : 0U));
    // An update runs one slice per kUpdate tick and is counted on its last:
    // kUpdate lasts exactly until then.
    const bool counted = o.updates == prev_updates_ + 1U;
    IWPGPE_FUZZ_CHECK(o.updates == prev_updates_ || (counted && o.phase == IWPGPE_PHASE_UPDATE));
    if (prev_phase_ == IWPGPE_PHASE_UPDATE && o.phase == IWPGPE_PHASE_UPDATE) { IWPGPE_FUZZ_CHECK(!prev_counted_); }
    if (prev_phase_ == IWPGPE_PHASE_UPDATE && o.phase == IWPGPE_PHASE_HOMING) { IWPGPE_FUZZ_CHECK(prev_counted_); }
    prev_counted_ = counted;
    IWPGPE_FUZZ_CHECK(o.updates <= o.rollouts_completed);
    check_drive(o, in);
    prev_phase_ = o.phase;
    prev_rollout_tick_ = o.rollout_tick;
    prev_completed_ = o.rollouts_completed;
    prev_updates_ = o.updates;
  }

  /// The drive-torque check (tracking_monitor.hpp) between two bounds, kept
  /// per joint over the ticks: `suspicious_ticks_` counts the consecutive
  /// ticks outside FAULT whose valid torque reading differs at all from the
  /// previous tick's command (torque_, still the previous tick's here), at
  /// least the monitor's count; `mismatch_ticks_` those where it differs by
  /// more than twice the tolerance and the monitor has that previous command
  /// (the tick before ran outside FAULT too), at most the monitor's count.
  void check_drive(const iwpgpe_output& o, const iwpgpe_input* in) {
    const iwpgpe_config& c = cfg_;
    const bool on = c.check_drive_torque == 1;
    if (o.status == IWPGPE_DRIVE_MISMATCH) {  // the tick that enters FAULT for it
      std::uint32_t longest = 0;
      for (std::uint32_t n : suspicious_ticks_) { longest = n > longest ? n : longest; }
      IWPGPE_FUZZ_CHECK(on && prev_phase_ != IWPGPE_PHASE_FAULT && longest >= c.drive_mismatch_ticks);
    }
    if (drive_fault_due_) { IWPGPE_FUZZ_CHECK(o.phase == IWPGPE_PHASE_FAULT); }
    drive_fault_due_ = false;
    const bool running = o.phase != IWPGPE_PHASE_FAULT;
    const bool monitored_before = prev_phase_ != IWPGPE_PHASE_FAULT;
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      const bool measured = running && in != nullptr && ((in->torque_valid >> j) & 1U) != 0U;
      const float reading = measured ? in->torque_Nm[j] : 0.0f;
      const float command = torque_[j];
      suspicious_ticks_[j] = measured && !(reading == command) ? suspicious_ticks_[j] + 1U : 0U;
      const double band = static_cast<double>(c.drive_torque_tolerance_Nm) +
                          static_cast<double>(c.drive_torque_tolerance_ratio) * std::fabs(static_cast<double>(command));
      const bool clear = on && measured && monitored_before &&
                         std::fabs(static_cast<double>(reading) - static_cast<double>(command)) >
                             2.0 * band + 1e-6 * std::fabs(static_cast<double>(command));
      mismatch_ticks_[j] = clear ? mismatch_ticks_[j] + 1U : 0U;
      drive_fault_due_ = drive_fault_due_ || mismatch_ticks_[j] >= c.drive_mismatch_ticks;
    }
  }

  /// Σ status counts = ticks made; the others as documented.
  void check_counts() {
    std::uint64_t sum = 0;
    for (int s = 0; s < IWPGPE_STATUS_COUNT; ++s) { sum += iwpgpe_status_count(ctx_, s); }
    IWPGPE_FUZZ_CHECK(sum == ticks_on_ctx_);
    const std::uint32_t discarded = iwpgpe_discarded_rollouts(ctx_);
    IWPGPE_FUZZ_CHECK(discarded >= prev_discarded_);
    prev_discarded_ = discarded;
    IWPGPE_FUZZ_CHECK(finite(iwpgpe_last_return(ctx_)));
    check_stddev();
  }

  void check_stddev() const {
    const float s = iwpgpe_mean_stddev(ctx_);
    IWPGPE_FUZZ_CHECK(finite(s) && s >= cfg_.min_stddev * (1 - 1e-5f) && s <= cfg_.max_stddev * (1 + 1e-5f));
  }

  void null_out() {
    const iwpgpe_input in = next_input();
    const GuardModel guard_before = guard_;
    const std::uint32_t count0 = iwpgpe_status_count(ctx_, IWPGPE_OK);
    iwpgpe_tick(ctx_, &in, nullptr);
    iwpgpe_tick(nullptr, &in, nullptr);
    iwpgpe_tick(ctx_, nullptr, nullptr);
    guard_ = guard_before;  // nothing happened: the context did not see the sample
    IWPGPE_FUZZ_CHECK(iwpgpe_status_count(ctx_, IWPGPE_OK) == count0);
  }

  void call(Reader& r) {
    const std::uint8_t which = r.u8();
    switch (which % 10U) {
      case 0: IWPGPE_FUZZ_CHECK(iwpgpe_request_learning(ctx_) == IWPGPE_OK); break;
      case 1: IWPGPE_FUZZ_CHECK(iwpgpe_request_evaluation_of_mean(ctx_) == IWPGPE_OK); break;
      case 2: {
        const int s = r.i32();
        const std::uint32_t n = iwpgpe_status_count(ctx_, s);
        if (s < 0 || s >= IWPGPE_STATUS_COUNT) { IWPGPE_FUZZ_CHECK(n == 0U); }
        IWPGPE_FUZZ_CHECK(n <= ticks_on_ctx_);
        break;
      }
      case 3:
      case 4: {
        const int v = (which & 0x80U) != 0 ? r.i32() : static_cast<int>(r.u8()) - 8;
        const char* name = which % 10U == 3 ? iwpgpe_status_name(v) : iwpgpe_phase_name(v);
        const int count = which % 10U == 3 ? static_cast<int>(IWPGPE_STATUS_COUNT) : static_cast<int>(IWPGPE_PHASE_COUNT);
        IWPGPE_FUZZ_CHECK(name != nullptr && name[0] != '\0');
        IWPGPE_FUZZ_CHECK((std::strcmp(name, "unknown") == 0) == (v < 0 || v >= count));
        break;
      }
      case 5: {
        float theta[IWPGPE_MAX_PARAMS + 8];
        const float marker = -12345.0f;
        for (float& t : theta) { t = marker; }
        const std::uint8_t m = r.u8();
        const std::size_t p = params_of(cfg_.task);
        const std::size_t capacities[] = {0, 1, p - 1, p, p + 1, IWPGPE_MAX_PARAMS, SIZE_MAX, r.u32()};
        const std::size_t capacity = capacities[m % 8U];
        const bool null_theta = (m & 0x80U) != 0;
        const std::size_t n = iwpgpe_mean(ctx_, null_theta ? nullptr : theta, capacity);
        const std::size_t expect = (!null_theta && capacity >= p) ? p : 0U;
        IWPGPE_FUZZ_CHECK(n == expect);
        for (std::size_t i = 0; i < IWPGPE_MAX_PARAMS + 8; ++i) {
          if (i < n) {
            IWPGPE_FUZZ_CHECK(finite(theta[i]));
          } else {
            IWPGPE_FUZZ_CHECK(theta[i] == marker);
          }
        }
        break;
      }
      case 6: check_stddev(); break;
      case 7: IWPGPE_FUZZ_CHECK(iwpgpe_abi_version() == IWPGPE_ABI_VERSION); break;
      default: {
        // default / paper config with any task and NULL: *cfg untouched on failure.
        const int task = (which & 0x80U) != 0 ? r.i32() : static_cast<int>(r.u8() % 4U) - 1;
        iwpgpe_config c;
        std::memset(&c, 0xA5, sizeof c);
        iwpgpe_config untouched;
        std::memset(&untouched, 0xA5, sizeof untouched);
        const bool paper = which % 10U == 9;
        const int rc = paper ? iwpgpe_paper_config(task, &c) : iwpgpe_default_config(task, &c);
        const int rc_null = paper ? iwpgpe_paper_config(task, nullptr) : iwpgpe_default_config(task, nullptr);
        IWPGPE_FUZZ_CHECK(rc_null == IWPGPE_INVALID_CONFIG);
        if (task == IWPGPE_TASK_REACHING || task == IWPGPE_TASK_CART_POLE) {
          IWPGPE_FUZZ_CHECK(rc == IWPGPE_OK && c.task == task && c.abi_version == IWPGPE_ABI_VERSION);
        } else {
          IWPGPE_FUZZ_CHECK(rc == IWPGPE_INVALID_CONFIG && std::memcmp(&c, &untouched, sizeof c) == 0);
        }
        break;
      }
    }
  }

  /// Every entry point refuses an invalid context and gives the safe output.
  static void refused(iwpgpe_context* bad, const iwpgpe_input& in) {
    iwpgpe_output out;
    poison(out);
    iwpgpe_tick(bad, &in, &out);
    IWPGPE_FUZZ_CHECK(is_safe_output(out));
    poison(out);
    iwpgpe_tick(bad, nullptr, &out);
    IWPGPE_FUZZ_CHECK(is_safe_output(out));
    IWPGPE_FUZZ_CHECK(iwpgpe_request_learning(bad) == IWPGPE_INVALID_CONFIG);
    IWPGPE_FUZZ_CHECK(iwpgpe_request_evaluation_of_mean(bad) == IWPGPE_INVALID_CONFIG);
    float theta[IWPGPE_MAX_PARAMS];
    theta[0] = 7.0f;
    IWPGPE_FUZZ_CHECK(iwpgpe_mean(bad, theta, IWPGPE_MAX_PARAMS) == 0U && theta[0] == 7.0f);
    IWPGPE_FUZZ_CHECK(iwpgpe_mean_stddev(bad) == 0.0f && iwpgpe_last_return(bad) == 0.0f);
    IWPGPE_FUZZ_CHECK(iwpgpe_discarded_rollouts(bad) == 0U);
    for (int s = -1; s <= IWPGPE_STATUS_COUNT; ++s) { IWPGPE_FUZZ_CHECK(iwpgpe_status_count(bad, s) == 0U); }
  }

  void bad_context(Reader& r) {
    const std::uint8_t which = r.u8();
    const iwpgpe_input in = nominal_input();
    switch (which % 4U) {
      case 0: refused(nullptr, in); break;
      case 1: {
        // Misaligned, inside the live storage: refused before anything is read.
        auto* p = reinterpret_cast<iwpgpe_context*>(g_storage.bytes + 1 + which / 4U % 7U);
        refused(p, in);
        break;
      }
      case 2:
        std::memset(&g_bad, 0, sizeof g_bad);
        refused(reinterpret_cast<iwpgpe_context*>(&g_bad), in);
        break;
      default: {
        // The live context's bytes with one bit of its tag flipped: the tag
        // is its first 8 bytes (c_abi.cpp), and the two tags are many bits
        // apart, so this is no tag. (Garbage from the fuzzer could hit a
        // tag, which the header only promises to refuse to 1 in 2^63.)
        std::memcpy(&g_bad, &g_storage, sizeof g_bad);
        const unsigned bit = r.u8() % 64U;
        g_bad.bytes[bit / 8U] = static_cast<unsigned char>(g_bad.bytes[bit / 8U] ^ (1U << (bit % 8U)));
        refused(reinterpret_cast<iwpgpe_context*>(&g_bad), in);
        break;
      }
    }
  }

  void reinit(std::uint8_t op, Reader& r) {
    iwpgpe_config c = cfg_;
    const unsigned mutations = 1U + ((op >> 4U) & 7U);
    for (unsigned i = 0; i < mutations; ++i) { mutate_config(c, r); }
    const std::uint8_t how = r.u8();
    void* storage = &g_storage;
    std::size_t size = sizeof g_storage;
    const iwpgpe_config* cfg = &c;
    iwpgpe_context* const sentinel = reinterpret_cast<iwpgpe_context*>(&g_bad);
    iwpgpe_context* ctx = sentinel;
    iwpgpe_context** ctx_out = &ctx;
    const std::size_t needed = c.task == IWPGPE_TASK_REACHING ? IWPGPE_REACHING_CONTEXT_SIZE : IWPGPE_CART_POLE_CONTEXT_SIZE;
    bool must_fail = false;
    switch (how % 10U) {
      case 1: size = IWPGPE_REACHING_CONTEXT_SIZE; break;
      case 2: size = IWPGPE_CART_POLE_CONTEXT_SIZE; break;
      case 3: size = needed - 1U; must_fail = true; break;
      case 4: size = 0; must_fail = true; break;
      case 5:
        storage = g_storage.bytes + 4;
        size = sizeof g_storage - 4U;
        must_fail = true;
        break;
      case 6: storage = nullptr; must_fail = true; break;
      case 7: cfg = nullptr; must_fail = true; break;
      case 8: ctx_out = nullptr; must_fail = true; break;
      default: break;
    }
    if (size < needed) { must_fail = true; }
    std::memcpy(&g_snapshot, &g_storage, sizeof g_storage);
    const int rc = iwpgpe_init(storage, size, cfg, ctx_out);
    IWPGPE_FUZZ_CHECK(rc >= 0 && rc < IWPGPE_STATUS_COUNT);
    if (rc != IWPGPE_OK) {
      IWPGPE_FUZZ_CHECK(rc == IWPGPE_INVALID_CONFIG || rc == IWPGPE_UNSUPPORTED);
      IWPGPE_FUZZ_CHECK(std::memcmp(&g_snapshot, &g_storage, sizeof g_storage) == 0);
      IWPGPE_FUZZ_CHECK(ctx == sentinel);
      return;  // the live context goes on with its own configuration
    }
    IWPGPE_FUZZ_CHECK(!must_fail);
    IWPGPE_FUZZ_CHECK(ctx == reinterpret_cast<iwpgpe_context*>(&g_storage));
    adopt(ctx, c);
  }

  iwpgpe_context* ctx_ = nullptr;
  iwpgpe_config cfg_{};
  GuardModel guard_;
  std::uint32_t ticks_total_ = 0;
  std::uint64_t ticks_on_ctx_ = 0;
  bool first_tick_ = true;
  int prev_phase_ = IWPGPE_PHASE_FAULT;
  std::uint32_t prev_rollout_tick_ = 0;
  std::uint32_t prev_completed_ = 0;
  std::uint32_t prev_updates_ = 0;
  bool prev_counted_ = false;  ///< the last tick counted an update
  std::uint32_t prev_discarded_ = 0;
  bool had_usable_reading_ = false;
  bool hold_known_ = false;
  float hold_[IWPGPE_JOINTS] = {};
  // The plant.
  std::uint32_t plant_sequence_ = 0;
  double plant_timestamp_ = 0;
  bool has_timestamp_override_ = false;
  double next_timestamp_override_ = 0;
  float position_[IWPGPE_JOINTS] = {};
  float velocity_[IWPGPE_JOINTS] = {};
  float measurement_[IWPGPE_MAX_MEASUREMENTS] = {};
  float torque_[IWPGPE_JOINTS] = {};  ///< the last command: a perfect drive's torque reading
  std::uint32_t torque_valid_ = 0;
  int enable_ = 1;
  // The drive-torque check's two bounds (check_drive()).
  std::uint32_t suspicious_ticks_[IWPGPE_JOINTS] = {};  ///< ≥ the monitor's mismatch count
  std::uint32_t mismatch_ticks_[IWPGPE_JOINTS] = {};    ///< ≤ the monitor's mismatch count
  bool drive_fault_due_ = false;
  Override overrides_[fmt::kInputFields];
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) { return 0; }
  Reader r(data, size);
  Harness h;
  h.start(r.u8());
  h.run(r);
  h.summary();
  return 0;
}
