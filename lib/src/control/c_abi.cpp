// The C ABI (iwpgpe_c/iwpgpe.h) over TickController for the two paper tasks,
// single precision (iwpgpe_real = float), IW-PGPE/PGPE with a 32-rollout ring. The context is
// built by placement new in caller storage; nothing is ever freed (every
// type involved is trivially destructible, so re-init simply overwrites).
#include "iwpgpe_c/iwpgpe.h"

#include <cstdint>
#include <new>
#include <type_traits>

#include "iwpgpe/control/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"

namespace {

using iwpgpe::Status;
using iwpgpe::control::CartPoleBinding;
using iwpgpe::control::Phase;
using iwpgpe::control::ReachingBinding;
using iwpgpe::control::TickController;

constexpr std::size_t kRing = IWPGPE_RING_CAPACITY;
using Real = iwpgpe_real;
static_assert(std::is_same<Real, float>::value, "the C ABI is single precision");
using ReachingController = TickController<ReachingBinding<Real>, iwpgpe::PgpeLearner<Real, 55, kRing>>;
using CartPoleController = TickController<CartPoleBinding<Real>, iwpgpe::PgpeLearner<Real, 75, kRing>>;

static_assert(ReachingController::kJoints == IWPGPE_JOINTS && CartPoleController::kJoints == IWPGPE_JOINTS, "");
static_assert(CartPoleController::kMeasurements <= IWPGPE_MAX_MEASUREMENTS &&
                  ReachingController::kMeasurements <= IWPGPE_MAX_MEASUREMENTS, "");
static_assert(CartPoleController::kParams <= IWPGPE_MAX_PARAMS && ReachingController::kParams <= IWPGPE_MAX_PARAMS, "");
static_assert(std::is_trivially_destructible<ReachingController>::value &&
                  std::is_trivially_destructible<CartPoleController>::value,
              "contexts are never destroyed");
static_assert(static_cast<int>(Status::kCount_) == IWPGPE_STATUS_COUNT && IWPGPE_WATCHDOG == static_cast<int>(Status::kWatchdog) &&
                  IWPGPE_DISABLED == static_cast<int>(Status::kDisabled) &&
                  IWPGPE_STALE_INPUT == static_cast<int>(Status::kStaleInput),
              "C status codes must mirror iwpgpe::Status");
static_assert(IWPGPE_PHASE_UPDATE == static_cast<int>(Phase::kUpdate) &&
                  IWPGPE_PHASE_FAULT == static_cast<int>(Phase::kFault) &&
                  IWPGPE_PHASE_ROLLOUT == static_cast<int>(Phase::kRollout),
              "C phases must mirror iwpgpe::control::Phase");

constexpr std::size_t max_size(std::size_t a, std::size_t b) { return a > b ? a : b; }
constexpr std::size_t kBodySize = max_size(sizeof(ReachingController), sizeof(CartPoleController));
constexpr std::size_t kBodyAlign = max_size(alignof(ReachingController), alignof(CartPoleController));

}  // namespace

struct iwpgpe_context {
  ReachingController* reaching;  // exactly one of the two is set
  CartPoleController* cart_pole;
  alignas(kBodyAlign) unsigned char body[kBodySize];
};

static_assert(sizeof(iwpgpe_context) <= IWPGPE_CONTEXT_SIZE, "IWPGPE_CONTEXT_SIZE too small");
static_assert(alignof(iwpgpe_context) <= IWPGPE_CONTEXT_ALIGN, "IWPGPE_CONTEXT_ALIGN too small");
static_assert(alignof(iwpgpe_storage) >= IWPGPE_CONTEXT_ALIGN, "iwpgpe_storage under-aligned");

namespace {

template <class Controller>
Status configure(Controller& c, const iwpgpe_config& in) noexcept {
  using Config = typename Controller::Config;
  using Vec = typename Config::JointVector;
  const auto vec = [](const Real* p) { return Vec(Eigen::Map<const Vec>(p)); };
  Config k = Controller::default_config();
  k.kp_Nm_rad = vec(in.kp_Nm_rad);
  k.kd_Nm_s_rad = vec(in.kd_Nm_s_rad);
  k.position_min_rad = vec(in.position_min_rad);
  k.position_max_rad = vec(in.position_max_rad);
  k.velocity_max_rad_s = vec(in.velocity_max_rad_s);
  k.torque_max_Nm = vec(in.torque_max_Nm);
  k.start_posture_rad = vec(in.start_posture_rad);
  k.rollout_ticks = in.rollout_ticks;
  k.period_s = in.period_s;
  k.discount = in.discount;
  k.homing_min_duration_s = in.homing_min_duration_s;
  k.homing_max_speed_rad_s = in.homing_max_speed_rad_s;
  k.settle_position_rad = in.settle_position_rad;
  k.settle_velocity_rad_s = in.settle_velocity_rad_s;
  k.settle_ticks = in.settle_ticks;
  k.settle_timeout_ticks = in.settle_timeout_ticks;
  k.check_sequence = in.check_sequence != 0;
  k.check_timestamp = in.check_timestamp != 0;
  k.max_missed_ticks = in.max_missed_ticks;
  k.watchdog_timeout_s = in.watchdog_timeout_s;
  if (in.fault_mode != IWPGPE_FAULT_HOLD_POSTURE && in.fault_mode != IWPGPE_FAULT_ZERO_TORQUE) {
    return Status::kInvalidConfig;
  }
  k.fault_mode = in.fault_mode == IWPGPE_FAULT_ZERO_TORQUE ? iwpgpe::control::FaultMode::kZeroTorque
                                                           : iwpgpe::control::FaultMode::kHoldPosture;
  if (in.estimator != IWPGPE_ESTIMATOR_PGPE && in.estimator != IWPGPE_ESTIMATOR_IWPGPE) {
    return Status::kInvalidConfig;
  }
  typename std::remove_reference<decltype(c.learner())>::type::Config l;
  l.estimator = in.estimator == IWPGPE_ESTIMATOR_PGPE ? iwpgpe::Estimator::kOnPolicy
                                                      : iwpgpe::Estimator::kImportanceWeighted;
  l.samples_per_update = in.samples_per_update;
  l.reuse_window = in.reuse_window;
  l.learning_rate = in.learning_rate;
  l.initial_stddev = in.initial_stddev;
  l.min_stddev = in.min_stddev;
  l.max_stddev = in.max_stddev;
  const Status ks = k.validate();
  if (ks != Status::kOk) { return ks; }
  const Status ls = c.learner().configure(l, Controller::Parameters::Zero(), in.seed);
  if (ls != Status::kOk) { return ls; }
  return c.configure(k);
}

template <class Controller>
void tick(Controller& c, const iwpgpe_input& in, iwpgpe_output& out) noexcept {
  typename Controller::Input i;
  typename Controller::Output o;
  i.sequence = in.sequence;
  i.timestamp_s = in.timestamp_s;
  for (int j = 0; j < Controller::kJoints; ++j) {
    i.position_rad[j] = in.position_rad[j];
    i.velocity_rad_s[j] = in.velocity_rad_s[j];
  }
  for (int m = 0; m < Controller::kMeasurements; ++m) { i.measurement[m] = in.measurement[m]; }
  i.enable = in.enable != 0;
  c.tick(i, o);
  for (int j = 0; j < Controller::kJoints; ++j) {
    out.desired_position_rad[j] = o.desired_position_rad[j];
    out.desired_velocity_rad_s[j] = o.desired_velocity_rad_s[j];
    out.torque_Nm[j] = o.torque_Nm[j];
  }
  out.phase = static_cast<int>(o.phase);
  out.status = static_cast<int>(o.status);
  out.fault_reason = static_cast<int>(o.fault_reason);
  out.rollout_tick = o.rollout_tick;
  out.rollouts_completed = o.rollouts_completed;
  out.updates = o.updates;
  out.clamped = o.clamped ? 1 : 0;
}

template <class F>
auto visit(const iwpgpe_context* ctx, F&& f) noexcept {
  return ctx->reaching != nullptr ? f(*ctx->reaching) : f(*ctx->cart_pole);
}

void copy(Real* dst, const Eigen::Matrix<Real, 5, 1>& v) noexcept {
  for (int j = 0; j < 5; ++j) { dst[j] = v[j]; }
}

}  // namespace

extern "C" {

int iwpgpe_default_config(int task, iwpgpe_config* cfg) {
  if (cfg == nullptr || (task != IWPGPE_TASK_REACHING && task != IWPGPE_TASK_CART_POLE)) {
    return IWPGPE_INVALID_CONFIG;
  }
  const auto k = task == IWPGPE_TASK_REACHING ? ReachingController::default_config()
                                              : CartPoleController::default_config();
  const iwpgpe::PgpeConfig<Real> l;
  *cfg = iwpgpe_config{};
  cfg->task = task;
  copy(cfg->kp_Nm_rad, k.kp_Nm_rad);
  copy(cfg->kd_Nm_s_rad, k.kd_Nm_s_rad);
  copy(cfg->position_min_rad, k.position_min_rad);
  copy(cfg->position_max_rad, k.position_max_rad);
  copy(cfg->velocity_max_rad_s, k.velocity_max_rad_s);
  copy(cfg->torque_max_Nm, k.torque_max_Nm);
  copy(cfg->start_posture_rad, k.start_posture_rad);
  cfg->rollout_ticks = k.rollout_ticks;
  cfg->period_s = k.period_s;
  cfg->discount = k.discount;
  cfg->homing_min_duration_s = k.homing_min_duration_s;
  cfg->homing_max_speed_rad_s = k.homing_max_speed_rad_s;
  cfg->settle_position_rad = k.settle_position_rad;
  cfg->settle_velocity_rad_s = k.settle_velocity_rad_s;
  cfg->settle_ticks = k.settle_ticks;
  cfg->settle_timeout_ticks = k.settle_timeout_ticks;
  cfg->check_sequence = k.check_sequence ? 1 : 0;
  cfg->check_timestamp = k.check_timestamp ? 1 : 0;
  cfg->max_missed_ticks = k.max_missed_ticks;
  cfg->watchdog_timeout_s = k.watchdog_timeout_s;
  cfg->fault_mode = IWPGPE_FAULT_HOLD_POSTURE;
  cfg->estimator = IWPGPE_ESTIMATOR_IWPGPE;
  cfg->samples_per_update = l.samples_per_update;
  cfg->reuse_window = l.reuse_window;
  cfg->learning_rate = l.learning_rate;
  cfg->initial_stddev = l.initial_stddev;
  cfg->min_stddev = l.min_stddev;
  cfg->max_stddev = l.max_stddev;
  cfg->seed = 0;
  return IWPGPE_OK;
}

int iwpgpe_init(void* storage, size_t storage_size, const iwpgpe_config* cfg, iwpgpe_context** ctx) {
  if (storage == nullptr || cfg == nullptr || ctx == nullptr || storage_size < sizeof(iwpgpe_context) ||
      reinterpret_cast<std::uintptr_t>(storage) % alignof(iwpgpe_context) != 0U ||
      (cfg->task != IWPGPE_TASK_REACHING && cfg->task != IWPGPE_TASK_CART_POLE)) {
    return IWPGPE_INVALID_CONFIG;
  }
  auto* c = ::new (storage) iwpgpe_context{};
  Status s;
  if (cfg->task == IWPGPE_TASK_REACHING) {
    c->reaching = ::new (static_cast<void*>(c->body)) ReachingController();
    c->cart_pole = nullptr;
    s = configure(*c->reaching, *cfg);
  } else {
    c->reaching = nullptr;
    c->cart_pole = ::new (static_cast<void*>(c->body)) CartPoleController();
    s = configure(*c->cart_pole, *cfg);
  }
  if (s != Status::kOk) { return static_cast<int>(s); }
  *ctx = c;
  return IWPGPE_OK;
}

void iwpgpe_tick(iwpgpe_context* ctx, const iwpgpe_input* in, iwpgpe_output* out) {
  if (ctx == nullptr || in == nullptr || out == nullptr) { return; }
  if (ctx->reaching != nullptr) {
    tick(*ctx->reaching, *in, *out);
  } else {
    tick(*ctx->cart_pole, *in, *out);
  }
}

void iwpgpe_request_learning(iwpgpe_context* ctx) {
  if (ctx == nullptr) { return; }
  if (ctx->reaching != nullptr) { ctx->reaching->request_learning(); } else { ctx->cart_pole->request_learning(); }
}

void iwpgpe_request_evaluation_of_mean(iwpgpe_context* ctx) {
  if (ctx == nullptr) { return; }
  if (ctx->reaching != nullptr) {
    ctx->reaching->request_evaluation_of_mean();
  } else {
    ctx->cart_pole->request_evaluation_of_mean();
  }
}

size_t iwpgpe_mean(const iwpgpe_context* ctx, iwpgpe_real* theta, size_t capacity) {
  if (ctx == nullptr || theta == nullptr) { return 0U; }
  return visit(ctx, [&](const auto& c) -> size_t {
    const auto& m = c.learner().mean();
    const auto n = static_cast<size_t>(m.size());
    if (capacity < n) { return 0U; }
    for (Eigen::Index i = 0; i < m.size(); ++i) { theta[i] = m[i]; }
    return n;
  });
}

iwpgpe_real iwpgpe_mean_stddev(const iwpgpe_context* ctx) {
  if (ctx == nullptr) { return 0.0; }
  return visit(ctx, [](const auto& c) { return c.adapter().mean_exploration(); });
}

iwpgpe_real iwpgpe_last_return(const iwpgpe_context* ctx) {
  if (ctx == nullptr) { return 0.0; }
  return visit(ctx, [](const auto& c) { return c.last_rollout().return_value; });
}

uint32_t iwpgpe_discarded_rollouts(const iwpgpe_context* ctx) {
  if (ctx == nullptr) { return 0U; }
  return visit(ctx, [](const auto& c) { return c.discarded_rollouts(); });
}

uint32_t iwpgpe_status_count(const iwpgpe_context* ctx, int status) {
  if (ctx == nullptr || status < 0 || status >= IWPGPE_STATUS_COUNT) { return 0U; }
  return visit(ctx, [&](const auto& c) { return c.counters().count(static_cast<Status>(status)); });
}

const char* iwpgpe_status_name(int status) {
  if (status < 0 || status >= IWPGPE_STATUS_COUNT) { return "unknown"; }
  return iwpgpe::status_name(static_cast<Status>(status));
}

const char* iwpgpe_phase_name(int phase) {
  if (phase < 0 || phase > IWPGPE_PHASE_UPDATE) { return "unknown"; }
  return iwpgpe::control::phase_name(static_cast<Phase>(phase));
}

}  // extern "C"
