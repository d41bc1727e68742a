// The C ABI (iwpgpe_c/iwpgpe.h) over TickController for the two paper tasks,
// single precision, IW-PGPE/PGPE with IWPGPE_RING_CAPACITY trials and
// IWPGPE_GENERATION_CAPACITY generations. The context is built by placement
// new in caller storage, after everything has been validated; nothing is
// ever freed (every type involved is trivially destructible). Every entry
// point checks the context's tag, written last by iwpgpe_init.
//
// IWPGPE_C_CART_POLE=0 (the iwpgpe::c_reaching archive) builds the same ABI
// for reaching only: no cart-pole code is generated, cart-pole requests get
// IWPGPE_UNSUPPORTED (iwpgpe_checkpoint_size: 0), a cart-pole context's tag
// is not recognised.
//
// IWPGPE_C_DRIVE_TORQUE=0 (the iwpgpe::c_reaching_no_torque archive, with
// IWPGPE_C_CART_POLE=0) is the build for drives without torque sensors: the
// tracking monitor's drive-torque check is compiled out (TickController's
// DriveTorque false), iwpgpe_input's torque_Nm and torque_valid are not read
// (as if torque_valid were 0), IWPGPE_DRIVE_MISMATCH is never reported.
#include "iwpgpe_c/iwpgpe.h"

#include <cstdint>
#include <new>
#include <type_traits>

#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/crc32.hpp"
#include "iwpgpe/detail/unroll.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"

namespace {

using iwpgpe::Status;
using iwpgpe::control::CartPoleBinding;
using iwpgpe::control::FaultMode;
using iwpgpe::control::Phase;
using iwpgpe::control::ReachingBinding;
using iwpgpe::control::TickController;

using Real = iwpgpe_real;
static_assert(std::is_same<Real, float>::value, "the C ABI is single precision");

template <class Binding>
using LearnerFor = iwpgpe::PgpeLearner<Real, Binding::kFeatures * Binding::kJoints, IWPGPE_RING_CAPACITY,
                                       IWPGPE_GENERATION_CAPACITY>;
#ifndef IWPGPE_C_DRIVE_TORQUE
#define IWPGPE_C_DRIVE_TORQUE 1
#endif
constexpr bool kWithDriveTorque = IWPGPE_C_DRIVE_TORQUE != 0;
template <class Binding>
using ControllerFor = TickController<Binding, LearnerFor<Binding>, kWithDriveTorque>;
using ReachingController = ControllerFor<ReachingBinding<Real>>;
using CartPoleController = ControllerFor<CartPoleBinding<Real>>;
using LearnerConfig = iwpgpe::PgpeConfig<Real>;

#ifndef IWPGPE_C_CART_POLE
#define IWPGPE_C_CART_POLE 1
#endif
constexpr bool kWithCartPole = IWPGPE_C_CART_POLE != 0;

// ---- dimensions ------------------------------------------------------------
static_assert(ReachingController::kJoints == IWPGPE_JOINTS && CartPoleController::kJoints == IWPGPE_JOINTS, "");
static_assert(ReachingController::kMeasurements <= IWPGPE_MAX_MEASUREMENTS &&
                  CartPoleController::kMeasurements <= IWPGPE_MAX_MEASUREMENTS, "");
static_assert(ReachingController::kParams == IWPGPE_REACHING_PARAMS &&
                  CartPoleController::kParams == IWPGPE_CART_POLE_PARAMS, "");
static_assert(IWPGPE_REACHING_PARAMS <= IWPGPE_MAX_PARAMS && IWPGPE_CART_POLE_PARAMS <= IWPGPE_MAX_PARAMS, "");
static_assert(std::is_trivially_destructible<ReachingController>::value &&
                  std::is_trivially_destructible<CartPoleController>::value,
              "contexts are never destroyed");
// The storage holds what the C++ default needs: the default is never "fitted down".
constexpr LearnerConfig kCppDefault{};
static_assert(kCppDefault.samples_per_update <= IWPGPE_RING_CAPACITY &&
                  kCppDefault.reuse_window <= IWPGPE_RING_CAPACITY,
              "IWPGPE_RING_CAPACITY must hold the default reuse window of PgpeConfig<float>{}");
static_assert(LearnerFor<ReachingBinding<Real>>::default_config().weighting == kCppDefault.weighting,
              "IWPGPE_GENERATION_CAPACITY must allow the default weighting");

// ---- every value of every table mirrors its C++ enumerator ------------------
constexpr bool same_text(const char* a, const char* b) {
  return *a == *b && (*a == '\0' || same_text(a + 1, b + 1));
}
// NOLINTNEXTLINE(bugprone-macro-parentheses): a term of the sum `0 TABLE(IWPGPE_ROW_COUNT_)`
#define IWPGPE_ROW_COUNT_(name, value, cpp, text, doc) +1
#define IWPGPE_CHECK_STATUS_(name, value, cpp, text, doc)                                    \
  static_assert((name) == static_cast<int>(Status::cpp) && (name) < IWPGPE_STATUS_COUNT &&  \
                    same_text(iwpgpe::status_name(Status::cpp), text),                     \
                #name " must mirror iwpgpe::Status::" #cpp);
#define IWPGPE_CHECK_PHASE_(name, value, cpp, text, doc)                                     \
  static_assert((name) == static_cast<int>(Phase::cpp) && (name) < IWPGPE_PHASE_COUNT &&    \
                    same_text(iwpgpe::control::phase_name(Phase::cpp), text),              \
                #name " must mirror iwpgpe::control::Phase::" #cpp);
#define IWPGPE_CHECK_ENUM_(type, count, name, cpp) \
  static_assert((name) == static_cast<int>(type::cpp) && (name) < (count), #name " must mirror " #type "::" #cpp);
#define IWPGPE_CHECK_FAULT_MODE_(name, value, cpp, text, doc) \
  IWPGPE_CHECK_ENUM_(FaultMode, IWPGPE_FAULT_MODE_COUNT, name, cpp)
#define IWPGPE_CHECK_ESTIMATOR_(name, value, cpp, text, doc) \
  IWPGPE_CHECK_ENUM_(iwpgpe::Estimator, IWPGPE_ESTIMATOR_COUNT, name, cpp)
#define IWPGPE_CHECK_WEIGHTING_(name, value, cpp, text, doc) \
  IWPGPE_CHECK_ENUM_(iwpgpe::Weighting, IWPGPE_WEIGHTING_COUNT, name, cpp)
#define IWPGPE_CHECK_BASELINE_(name, value, cpp, text, doc) \
  IWPGPE_CHECK_ENUM_(iwpgpe::Baseline, IWPGPE_BASELINE_COUNT, name, cpp)
#define IWPGPE_CHECK_STEP_RULE_(name, value, cpp, text, doc) \
  IWPGPE_CHECK_ENUM_(iwpgpe::StepRule, IWPGPE_STEP_RULE_COUNT, name, cpp)
#define IWPGPE_CHECK_WINDOW_(name, value, cpp, text, doc) \
  IWPGPE_CHECK_ENUM_(iwpgpe::ReuseWindow, IWPGPE_WINDOW_COUNT, name, cpp)

IWPGPE_STATUS_TABLE(IWPGPE_CHECK_STATUS_)
IWPGPE_PHASE_TABLE(IWPGPE_CHECK_PHASE_)
IWPGPE_FAULT_MODE_TABLE(IWPGPE_CHECK_FAULT_MODE_)
IWPGPE_ESTIMATOR_TABLE(IWPGPE_CHECK_ESTIMATOR_)
IWPGPE_WEIGHTING_TABLE(IWPGPE_CHECK_WEIGHTING_)
IWPGPE_BASELINE_TABLE(IWPGPE_CHECK_BASELINE_)
IWPGPE_STEP_RULE_TABLE(IWPGPE_CHECK_STEP_RULE_)
IWPGPE_WINDOW_TABLE(IWPGPE_CHECK_WINDOW_)
// Each table has exactly one row per C++ value (rows are distinct because
// the C++ enumerators they mirror are).
static_assert(0 IWPGPE_STATUS_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_STATUS_COUNT &&
                  IWPGPE_STATUS_COUNT == static_cast<int>(iwpgpe::kStatusCount), "status table incomplete");
static_assert(0 IWPGPE_PHASE_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_PHASE_COUNT &&
                  IWPGPE_PHASE_COUNT == iwpgpe::control::kPhaseCount, "phase table incomplete");
static_assert(0 IWPGPE_FAULT_MODE_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_FAULT_MODE_COUNT &&
                  0 IWPGPE_ESTIMATOR_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_ESTIMATOR_COUNT &&
                  0 IWPGPE_WEIGHTING_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_WEIGHTING_COUNT &&
                  0 IWPGPE_BASELINE_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_BASELINE_COUNT &&
                  0 IWPGPE_STEP_RULE_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_STEP_RULE_COUNT &&
                  0 IWPGPE_WINDOW_TABLE(IWPGPE_ROW_COUNT_) == IWPGPE_WINDOW_COUNT,
              "option tables");
// The C++ option enums (learner_options.hpp) have no count enumerator, so a
// value added there cannot be detected here: add its row to the table in
// iwpgpe.h (the row's static_assert then checks it) and bump IWPGPE_ABI_VERSION.

// ---- the context -------------------------------------------------------------
// Layout: a 64-bit tag at offset 0, the task's controller at kBodyOffset;
// a context needs only its own task's bytes (IWPGPE_REACHING_CONTEXT_SIZE /
// IWPGPE_CART_POLE_CONTEXT_SIZE), so reaching firmware need not reserve the
// cart-pole's larger learner.
constexpr std::size_t max_size(std::size_t a, std::size_t b) { return a > b ? a : b; }
constexpr std::size_t kBodyAlign = max_size(alignof(ReachingController), alignof(CartPoleController));
constexpr std::size_t kBodyOffset = (sizeof(std::uint64_t) + kBodyAlign - 1U) / kBodyAlign * kBodyAlign;
// After the controller, the tick's plain-data input and output (scratch
// overwritten by every iwpgpe_tick: built once, not zero-filled per tick).
template <class Controller>
struct TickScratch {
  typename Controller::Input in;
  typename Controller::Output out;
};
template <class Controller>
constexpr std::size_t scratch_offset() {
  constexpr std::size_t a = alignof(TickScratch<Controller>);
  return (kBodyOffset + sizeof(Controller) + a - 1U) / a * a;
}
constexpr std::size_t kReachingBytes = scratch_offset<ReachingController>() + sizeof(TickScratch<ReachingController>);
constexpr std::size_t kCartPoleBytes = scratch_offset<CartPoleController>() + sizeof(TickScratch<CartPoleController>);
// Two 64-bit tags; anything else (zeroed or garbage storage) is not a context.
constexpr std::uint64_t kTagReaching = 0x1B9E'4A5C'7D30'E8F1ULL;
constexpr std::uint64_t kTagCartPole = 0x6C21'D7A3'09F4'B65EULL;

}  // namespace

struct iwpgpe_context {
  std::uint64_t tag;  // kTagReaching or kTagCartPole, written last by iwpgpe_init; the body follows
};

static_assert(LearnerFor<ReachingBinding<Real>>::kCheckpointBytes == IWPGPE_REACHING_CHECKPOINT_SIZE &&
                  LearnerFor<CartPoleBinding<Real>>::kCheckpointBytes == IWPGPE_CART_POLE_CHECKPOINT_SIZE &&
                  IWPGPE_CHECKPOINT_SIZE >= IWPGPE_REACHING_CHECKPOINT_SIZE &&
                  IWPGPE_CHECKPOINT_SIZE >= IWPGPE_CART_POLE_CHECKPOINT_SIZE,
              "IWPGPE_*_CHECKPOINT_SIZE out of date");
static_assert(kReachingBytes <= IWPGPE_REACHING_CONTEXT_SIZE, "IWPGPE_REACHING_CONTEXT_SIZE too small");
static_assert(kCartPoleBytes <= IWPGPE_CART_POLE_CONTEXT_SIZE, "IWPGPE_CART_POLE_CONTEXT_SIZE too small");
static_assert(IWPGPE_CONTEXT_SIZE >= IWPGPE_REACHING_CONTEXT_SIZE &&
              IWPGPE_CONTEXT_SIZE >= IWPGPE_CART_POLE_CONTEXT_SIZE, "IWPGPE_CONTEXT_SIZE is for either task");
static_assert(sizeof(iwpgpe_storage) >= IWPGPE_CONTEXT_SIZE &&
              sizeof(iwpgpe_reaching_storage) >= IWPGPE_REACHING_CONTEXT_SIZE, "");
static_assert(alignof(iwpgpe_context) <= IWPGPE_CONTEXT_ALIGN && kBodyAlign <= IWPGPE_CONTEXT_ALIGN,
              "IWPGPE_CONTEXT_ALIGN too small");
static_assert(alignof(iwpgpe_reaching_storage) >= IWPGPE_CONTEXT_ALIGN, "iwpgpe_reaching_storage under-aligned");
static_assert(alignof(iwpgpe_storage) >= IWPGPE_CONTEXT_ALIGN, "iwpgpe_storage under-aligned");

namespace {

template <class Controller>
Controller& body_as(iwpgpe_context* c) noexcept {
  return *std::launder(static_cast<Controller*>(static_cast<void*>(reinterpret_cast<unsigned char*>(c) + kBodyOffset)));
}
template <class Controller>
const Controller& body_as(const iwpgpe_context* c) noexcept {
  return *std::launder(
      static_cast<const Controller*>(static_cast<const void*>(reinterpret_cast<const unsigned char*>(c) + kBodyOffset)));
}

template <class Controller>
TickScratch<Controller>& scratch_as(iwpgpe_context* c) noexcept {
  return *std::launder(static_cast<TickScratch<Controller>*>(
      static_cast<void*>(reinterpret_cast<unsigned char*>(c) + scratch_offset<Controller>())));
}

bool valid(const iwpgpe_context* ctx) noexcept {
  return ctx != nullptr && reinterpret_cast<std::uintptr_t>(ctx) % IWPGPE_CONTEXT_ALIGN == 0U &&
         (ctx->tag == kTagReaching || (kWithCartPole && ctx->tag == kTagCartPole));
}

/// f(controller) for a valid context (check valid() first).
template <class F>
auto visit(const iwpgpe_context* ctx, F&& f) noexcept {
  if constexpr (kWithCartPole) {
    if (ctx->tag != kTagReaching) { return f(body_as<CartPoleController>(ctx)); }
  }
  return f(body_as<ReachingController>(ctx));
}
template <class F>
auto visit(iwpgpe_context* ctx, F&& f) noexcept {
  if constexpr (kWithCartPole) {
    if (ctx->tag != kTagReaching) { return f(body_as<CartPoleController>(ctx)); }
  }
  return f(body_as<ReachingController>(ctx));
}

// One C field to its C++ member and back, by type (the kind column of the
// schema rows): false for an int that is no enumerator or not 0/1.
bool from_c(Real in, Real& out) noexcept {
  out = in;
  return true;
}
bool from_c(std::uint32_t in, std::uint32_t& out) noexcept {
  out = in;
  return true;
}
bool from_c(int in, bool& out) noexcept {
  if (in != 0 && in != 1) { return false; }
  out = in == 1;
  return true;
}
template <class E, std::enable_if_t<std::is_enum<E>::value, int> = 0>
bool from_c(int in, E& out) noexcept {
  if (in < 0 || in > 255) { return false; }
  out = static_cast<E>(in);
  return declared(out);
}
template <class Vec>
bool from_c(const Real (&in)[IWPGPE_JOINTS], Vec& out) noexcept {
  for (int j = 0; j < IWPGPE_JOINTS; ++j) { out[j] = in[j]; }
  return true;
}
void to_c(Real in, Real& out) noexcept { out = in; }
void to_c(std::uint32_t in, std::uint32_t& out) noexcept { out = in; }
void to_c(bool in, int& out) noexcept { out = in ? 1 : 0; }
template <class E, std::enable_if_t<std::is_enum<E>::value, int> = 0>
void to_c(E in, int& out) noexcept {
  out = static_cast<int>(in);
}
template <class Vec>
void to_c(const Vec& in, Real (&out)[IWPGPE_JOINTS]) noexcept {
  IWPGPE_UNROLL
  for (int j = 0; j < IWPGPE_JOINTS; ++j) { out[j] = in[j]; }
}

/// The two C++ configurations of `in`, validated; writes nothing else.
template <class Controller>
Status translate(const iwpgpe_config& in, typename Controller::Config& k, LearnerConfig& l) noexcept {
  using Learner = typename std::remove_reference<decltype(std::declval<Controller&>().learner())>::type;
  k = Controller::default_config();
  l = Learner::default_config();
  bool ok = true;
#define IWPGPE_FROM_C_(cpp, name, ...) ok = from_c(in.name, cpp.name) && ok;
#define IWPGPE_FROM_C_CONTROLLER_(...) IWPGPE_FROM_C_(k, __VA_ARGS__)
#define IWPGPE_FROM_C_LEARNER_(...) IWPGPE_FROM_C_(l, __VA_ARGS__)
  // GCOVR_EXCL_BR_START: from_c() of a REAL, U32 or JOINTS row cannot fail, so its && has a side no input takes
  // (the refusals, a BOOL not 0 or 1 and an int outside an enum, are from_c()'s own branches, counted above)
  IWPGPE_CONTROLLER_TABLE(IWPGPE_FROM_C_CONTROLLER_)
  IWPGPE_PGPE_TABLE(IWPGPE_FROM_C_LEARNER_)
  // GCOVR_EXCL_BR_STOP
#undef IWPGPE_FROM_C_LEARNER_
#undef IWPGPE_FROM_C_CONTROLLER_
#undef IWPGPE_FROM_C_
  if (!ok) { return Status::kInvalidConfig; }
  const Status ks = k.validate();
  if (ks != Status::kOk) { return ks; }
  const Status lv = Learner::validate(l);
  if (lv != Status::kOk || !l.scale_initial_stddev) { return lv; }
  typename Controller::Parameters tau0;  // the feature-scaled τ₀ must be computable from these limits
  return iwpgpe::control::feature_initial_stddev<typename Controller::BindingType>(
      l, k.position_min_rad, k.position_max_rad, k.velocity_max_rad_s, tau0);
}

/// Builds a controller at c + kBodyOffset from validated configurations. O(ring).
template <class Controller>
Status build(iwpgpe_context* c, const typename Controller::Config& k, const LearnerConfig& l,
             std::uint64_t seed) noexcept {
  // cppcheck-suppress legacyUninitvar ; controller points to the object placement new builds here
  auto* controller = ::new (static_cast<void*>(reinterpret_cast<unsigned char*>(c) + kBodyOffset)) Controller();
  (void)::new (static_cast<void*>(&scratch_as<Controller>(c))) TickScratch<Controller>();
  const Status ls = iwpgpe::control::configure_learner(*controller, l, k, Controller::Parameters::Zero(), seed);
  if (ls != Status::kOk) { return ls; }  // GCOVR_EXCL_BR_LINE: unreachable, l is validated and the mean finite
  return controller->configure(k);       // cannot fail either: k is validated
}

template <class Controller>
void tick(Controller& c, TickScratch<Controller>& scratch, const iwpgpe_input* in, iwpgpe_output& out) noexcept {
  typename Controller::Output& o = scratch.out;
  if (in == nullptr) {
    c.tick_without_input(o);
  } else {
    typename Controller::Input& i = scratch.in;
    i.sequence = in->sequence;
    i.timestamp_s = in->timestamp_s;
    IWPGPE_UNROLL
    for (int j = 0; j < Controller::kJoints; ++j) {
      i.position_rad[j] = in->position_rad[j];
      i.velocity_rad_s[j] = in->velocity_rad_s[j];
    }
    IWPGPE_UNROLL
    for (int m = 0; m < Controller::kMeasurements; ++m) { i.measurement[m] = in->measurement[m]; }
    if constexpr (kWithDriveTorque) {
      IWPGPE_UNROLL
      for (int j = 0; j < Controller::kJoints; ++j) { i.torque_Nm[j] = in->torque_Nm[j]; }
      i.torque_valid = in->torque_valid & ((1U << IWPGPE_JOINTS) - 1U);
    }  // else: torque_valid stays 0 (TickScratch's), the torque readings unread
    i.enable = in->enable == 1;
    c.tick(i, o);
  }
  to_c(o.desired_position_rad, out.desired_position_rad);
  to_c(o.desired_velocity_rad_s, out.desired_velocity_rad_s);
  to_c(o.torque_Nm, out.torque_Nm);
  out.phase = static_cast<int>(o.phase);
  out.status = static_cast<int>(o.status);
  out.fault_reason = static_cast<int>(o.fault_reason);
  out.rollout_tick = o.rollout_tick;
  out.rollouts_completed = o.rollouts_completed;
  out.updates = o.updates;
  out.clamped = o.clamped ? 1 : 0;
}

void safe_output(iwpgpe_output& out) noexcept {
  for (int j = 0; j < IWPGPE_JOINTS; ++j) {
    out.desired_position_rad[j] = 0;
    out.desired_velocity_rad_s[j] = 0;
    out.torque_Nm[j] = 0;
  }
  out.phase = IWPGPE_PHASE_FAULT;
  out.status = IWPGPE_INVALID_CONFIG;
  out.fault_reason = IWPGPE_INVALID_CONFIG;
  out.rollout_tick = 0;
  out.rollouts_completed = 0;
  out.updates = 0;
  out.clamped = 0;
}

template <class Controller>
int fill_config(int task, bool paper, iwpgpe_config* cfg) noexcept {
  using Learner = typename std::remove_reference<decltype(std::declval<Controller&>().learner())>::type;
  const auto k = Controller::default_config();
  const LearnerConfig l = paper ? LearnerConfig::paper() : Learner::default_config();
  *cfg = iwpgpe_config{};
  cfg->abi_version = IWPGPE_ABI_VERSION;
  cfg->task = task;
  cfg->seed = 0;
#define IWPGPE_TO_C_(cpp, name, ...) to_c(cpp.name, cfg->name);
#define IWPGPE_TO_C_CONTROLLER_(...) IWPGPE_TO_C_(k, __VA_ARGS__)
#define IWPGPE_TO_C_LEARNER_(...) IWPGPE_TO_C_(l, __VA_ARGS__)
  IWPGPE_CONTROLLER_TABLE(IWPGPE_TO_C_CONTROLLER_)
  IWPGPE_PGPE_TABLE(IWPGPE_TO_C_LEARNER_)
#undef IWPGPE_TO_C_LEARNER_
#undef IWPGPE_TO_C_CONTROLLER_
#undef IWPGPE_TO_C_
  return IWPGPE_OK;
}

int fill(int task, bool paper, iwpgpe_config* cfg) noexcept {
  if (cfg == nullptr) { return IWPGPE_INVALID_CONFIG; }
  if (task == IWPGPE_TASK_REACHING) { return fill_config<ReachingController>(task, paper, cfg); }
  if (task == IWPGPE_TASK_CART_POLE) {
    if constexpr (kWithCartPole) {
      return fill_config<CartPoleController>(task, paper, cfg);
    } else {
      return IWPGPE_UNSUPPORTED;
    }
  }
  return IWPGPE_INVALID_CONFIG;
}

}  // namespace

extern "C" {

uint32_t iwpgpe_abi_version(void) { return IWPGPE_ABI_VERSION; }

int iwpgpe_default_config(int task, iwpgpe_config* cfg) { return fill(task, false, cfg); }

int iwpgpe_paper_config(int task, iwpgpe_config* cfg) { return fill(task, true, cfg); }

int iwpgpe_init(void* storage, size_t storage_size, const iwpgpe_config* cfg, iwpgpe_context** ctx) {
  if (storage == nullptr || cfg == nullptr || ctx == nullptr ||
      reinterpret_cast<std::uintptr_t>(storage) % IWPGPE_CONTEXT_ALIGN != 0U ||
      cfg->abi_version != IWPGPE_ABI_VERSION ||
      (cfg->task != IWPGPE_TASK_REACHING && cfg->task != IWPGPE_TASK_CART_POLE) ||
      storage_size < (cfg->task == IWPGPE_TASK_REACHING ? IWPGPE_REACHING_CONTEXT_SIZE : IWPGPE_CART_POLE_CONTEXT_SIZE)) {
    return IWPGPE_INVALID_CONFIG;
  }
  // Everything is validated before the storage is touched.
  const bool reaching = cfg->task == IWPGPE_TASK_REACHING;
  if (!kWithCartPole && !reaching) { return IWPGPE_UNSUPPORTED; }
  static_assert(std::is_same<ReachingController::Config, CartPoleController::Config>::value, "");
  ReachingController::Config controller_config;
  LearnerConfig learner_config;
  Status valid_config = Status::kUnsupported;
  if (reaching) {
    valid_config = translate<ReachingController>(*cfg, controller_config, learner_config);
  } else if constexpr (kWithCartPole) {
    valid_config = translate<CartPoleController>(*cfg, controller_config, learner_config);
  }
  if (valid_config != Status::kOk) { return static_cast<int>(valid_config); }

  // cppcheck-suppress legacyUninitvar ; c points to the object placement new builds here
  auto* c = ::new (storage) iwpgpe_context;
  c->tag = 0;  // not a context while it is being built
  Status s = Status::kUnsupported;
  if (reaching) {
    s = build<ReachingController>(c, controller_config, learner_config, cfg->seed);
  } else if constexpr (kWithCartPole) {
    s = build<CartPoleController>(c, controller_config, learner_config, cfg->seed);
  }
  if (s != Status::kOk) { return static_cast<int>(s); }  // GCOVR_EXCL_BR_LINE: build() cannot fail on validated configs
  c->tag = reaching ? kTagReaching : kTagCartPole;
  *ctx = c;
  return IWPGPE_OK;
}

void iwpgpe_tick(iwpgpe_context* ctx, const iwpgpe_input* in, iwpgpe_output* out) {
  if (out == nullptr) { return; }
  if (!valid(ctx)) {
    safe_output(*out);
    return;
  }
  visit(ctx, [&](auto& c) {
    using Controller = std::remove_reference_t<decltype(c)>;
    tick(c, scratch_as<Controller>(ctx), in, *out);
  });
}

int iwpgpe_request_learning(iwpgpe_context* ctx) {
  if (!valid(ctx)) { return IWPGPE_INVALID_CONFIG; }
  visit(ctx, [](auto& c) { c.request_learning(); });
  return IWPGPE_OK;
}

int iwpgpe_request_evaluation_of_mean(iwpgpe_context* ctx) {
  if (!valid(ctx)) { return IWPGPE_INVALID_CONFIG; }
  visit(ctx, [](auto& c) { c.request_evaluation_of_mean(); });
  return IWPGPE_OK;
}

size_t iwpgpe_mean(const iwpgpe_context* ctx, iwpgpe_real* theta, size_t capacity) {
  if (!valid(ctx) || theta == nullptr) { return 0U; }
  return visit(ctx, [&](const auto& c) -> size_t {
    const auto& m = c.learner().mean();
    const auto n = static_cast<size_t>(m.size());
    if (capacity < n) { return 0U; }
    for (Eigen::Index i = 0; i < m.size(); ++i) { theta[i] = m[i]; }
    return n;
  });
}

iwpgpe_real iwpgpe_mean_stddev(const iwpgpe_context* ctx) {
  if (!valid(ctx)) { return 0; }
  return visit(ctx, [](const auto& c) { return c.adapter().mean_exploration(); });
}

iwpgpe_real iwpgpe_last_return(const iwpgpe_context* ctx) {
  if (!valid(ctx)) { return 0; }
  return visit(ctx, [](const auto& c) { return c.last_rollout().return_value; });
}

uint32_t iwpgpe_discarded_rollouts(const iwpgpe_context* ctx) {
  if (!valid(ctx)) { return 0U; }
  return visit(ctx, [](const auto& c) { return c.discarded_rollouts(); });
}

uint32_t iwpgpe_status_count(const iwpgpe_context* ctx, int status) {
  if (!valid(ctx) || status < 0 || status >= IWPGPE_STATUS_COUNT) { return 0U; }
  return visit(ctx, [&](const auto& c) { return c.counters().count(static_cast<Status>(status)); });
}

#define IWPGPE_NAME_CASE_(name, value, cpp, text, doc) \
  case name: return text;

size_t iwpgpe_checkpoint_size(int task) {
  switch (task) {
    case IWPGPE_TASK_REACHING: return LearnerFor<ReachingBinding<Real>>::kCheckpointBytes;
    case IWPGPE_TASK_CART_POLE: return kWithCartPole ? LearnerFor<CartPoleBinding<Real>>::kCheckpointBytes : 0U;
    default: return 0U;
  }
}

int iwpgpe_save(const iwpgpe_context* ctx, void* buffer, size_t capacity, size_t* written) {
  if (written != nullptr) { *written = 0U; }
  if (!valid(ctx)) { return IWPGPE_INVALID_CONFIG; }
  return visit(ctx, [&](const auto& c) {
    return static_cast<int>(c.learner().save(static_cast<std::uint8_t*>(buffer), capacity, written));
  });
}

int iwpgpe_save_begin(const iwpgpe_context* ctx, void* buffer, size_t capacity, iwpgpe_save_job* job) {
  if (job == nullptr) { return IWPGPE_INVALID_CONFIG; }
  *job = iwpgpe_save_job{};
  if (!valid(ctx)) { return IWPGPE_INVALID_CONFIG; }
  auto* const out = static_cast<std::uint8_t*>(buffer);
  size_t written = 0;
  const int st = visit(ctx, [&](const auto& c) {
    return static_cast<int>(c.learner().save_unsealed(out, capacity, &written));
  });
  if (st != IWPGPE_OK) { return st; }
  job->buffer = out;
  job->size = written;
  job->crc = iwpgpe::kCrc32Initial;
  job->state = 1U;
  return IWPGPE_OK;
}

int iwpgpe_save_step(iwpgpe_save_job* job, size_t max_bytes, size_t* written) {
  if (written != nullptr) { *written = 0U; }
  if (job == nullptr || job->state == 0U || max_bytes == 0U) { return IWPGPE_INVALID_CONFIG; }
  if (job->state == 1U) {
    const size_t body = job->size - iwpgpe::checkpoint::kTrailerBytes;
    const size_t n = body - job->crc_done < max_bytes ? body - job->crc_done : max_bytes;
    job->crc = iwpgpe::crc32_update(job->crc, job->buffer + job->crc_done, n);
    job->crc_done += n;
    if (job->crc_done == body) {
      const std::uint32_t crc = iwpgpe::crc32_finish(job->crc);
      for (size_t i = 0; i < iwpgpe::checkpoint::kTrailerBytes; ++i) {
        job->buffer[body + i] = static_cast<std::uint8_t>(crc >> (8U * i));
      }
      job->state = 2U;
    }
  }
  if (job->state == 2U && written != nullptr) { *written = job->size; }
  return IWPGPE_OK;
}

int iwpgpe_load(iwpgpe_context* ctx, const void* data, size_t size) {
  if (!valid(ctx)) { return IWPGPE_INVALID_CONFIG; }
  return visit(ctx, [&](auto& c) {
    return static_cast<int>(c.restore_learner(static_cast<const std::uint8_t*>(data), size));
  });
}

const char* iwpgpe_status_name(int status) {
  switch (status) {
    IWPGPE_STATUS_TABLE(IWPGPE_NAME_CASE_)
    default: return "unknown";
  }
}

const char* iwpgpe_phase_name(int phase) {
  switch (phase) {
    IWPGPE_PHASE_TABLE(IWPGPE_NAME_CASE_)
    default: return "unknown";
  }
}

}  // extern "C"
