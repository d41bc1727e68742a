/* iwpgpe_c/iwpgpe.h — C ABI of the iwpgpe tick controller (C99, C++).
 *
 * One fixed configuration: single precision (iwpgpe_real = float, so an
 * IW-PGPE update fits a 1 ms tick on a Cortex-M4F's single-precision FPU,
 * where iwpgpe_real is emulated in software); the paper's reaching task
 * (55 parameters) or Wii cart-pole swing-up (75 parameters); an IW-PGPE /
 * PGPE learner with a ring of IWPGPE_RING_CAPACITY rollouts. The context is
 * opaque and lives in storage the caller provides (no heap anywhere):
 *
 *   static iwpgpe_storage storage;               // size/alignment below
 *   iwpgpe_config cfg; iwpgpe_context* ctx;
 *   iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg);
 *   if (iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) != IWPGPE_OK) ...
 *   each 1 ms: fill iwpgpe_input, iwpgpe_tick(ctx, &in, &out), apply out.torque_Nm.
 *
 * Semantics (phases, faults, clamps, costs) are those of
 * iwpgpe::control::TickController; see lib/include/iwpgpe/control/tick_controller.hpp.
 * No function blocks or allocates; none is thread-safe on the same context.
 * Units are in the field names (_rad, _rad_s, _Nm, _s, _m). */
#ifndef IWPGPE_C_IWPGPE_H
#define IWPGPE_C_IWPGPE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define IWPGPE_JOINTS 5
#define IWPGPE_MAX_MEASUREMENTS 4
#define IWPGPE_MAX_PARAMS 75
#define IWPGPE_RING_CAPACITY 32
/** Bytes and alignment of the context storage (checked by static_assert in
 *  the implementation for every build of it). */
#define IWPGPE_CONTEXT_SIZE 16384u
#define IWPGPE_CONTEXT_ALIGN 8u

/** The ABI's real type: float. The learner draws, weights and steps in it. */
typedef float iwpgpe_real;

/** Storage for one context with the right size and alignment. */
typedef union iwpgpe_storage {
  unsigned char bytes[IWPGPE_CONTEXT_SIZE];
  double align_double;
  uint64_t align_u64;
  void* align_pointer;
} iwpgpe_storage;

typedef struct iwpgpe_context iwpgpe_context; /* opaque */

/** Status codes: the same values as iwpgpe::Status. */
enum {
  IWPGPE_OK = 0,
  IWPGPE_INVALID_CONFIG = 1,
  IWPGPE_NON_FINITE_INPUT = 2,
  IWPGPE_OUT_OF_RANGE = 3,
  IWPGPE_NO_PENDING_ROLLOUT = 4,
  IWPGPE_ROLLOUT_IN_PROGRESS = 5,
  IWPGPE_UPDATE_DUE = 6,
  IWPGPE_NOT_READY = 7,
  IWPGPE_DEGENERATE_UPDATE = 8,
  IWPGPE_NON_FINITE_UPDATE = 9,
  IWPGPE_UNSUPPORTED = 10,
  IWPGPE_STALE_INPUT = 11,
  IWPGPE_DISABLED = 12,
  IWPGPE_WATCHDOG = 13,
  IWPGPE_MALFORMED_FRAME = 14,
  IWPGPE_STATUS_COUNT = 15
};

/** Phases: the same values as iwpgpe::control::Phase. */
enum { IWPGPE_PHASE_FAULT = 0, IWPGPE_PHASE_HOMING = 1, IWPGPE_PHASE_ROLLOUT = 2,
       IWPGPE_PHASE_RECORD = 3, IWPGPE_PHASE_UPDATE = 4 };

enum { IWPGPE_TASK_REACHING = 0, IWPGPE_TASK_CART_POLE = 1 };
enum { IWPGPE_ESTIMATOR_PGPE = 0, IWPGPE_ESTIMATOR_IWPGPE = 1 };
enum { IWPGPE_FAULT_HOLD_POSTURE = 0, IWPGPE_FAULT_ZERO_TORQUE = 1 };

typedef struct iwpgpe_config {
  int task;                                   /* IWPGPE_TASK_* */
  /* controller */
  iwpgpe_real kp_Nm_rad[IWPGPE_JOINTS];
  iwpgpe_real kd_Nm_s_rad[IWPGPE_JOINTS];
  iwpgpe_real position_min_rad[IWPGPE_JOINTS];
  iwpgpe_real position_max_rad[IWPGPE_JOINTS];
  iwpgpe_real velocity_max_rad_s[IWPGPE_JOINTS];
  iwpgpe_real torque_max_Nm[IWPGPE_JOINTS];
  iwpgpe_real start_posture_rad[IWPGPE_JOINTS];
  uint32_t rollout_ticks;                     /* T */
  iwpgpe_real period_s;
  iwpgpe_real discount;                            /* gamma */
  iwpgpe_real homing_min_duration_s;
  iwpgpe_real homing_max_speed_rad_s;
  iwpgpe_real settle_position_rad;
  iwpgpe_real settle_velocity_rad_s;
  uint32_t settle_ticks;
  uint32_t settle_timeout_ticks;              /* 0 = forever */
  int check_sequence;                         /* bool */
  int check_timestamp;                        /* bool */
  uint32_t max_missed_ticks;
  iwpgpe_real watchdog_timeout_s;
  int fault_mode;                             /* IWPGPE_FAULT_* */
  /* learner */
  int estimator;                              /* IWPGPE_ESTIMATOR_* */
  uint32_t samples_per_update;                /* N */
  uint32_t reuse_window;                      /* N' <= IWPGPE_RING_CAPACITY */
  iwpgpe_real learning_rate;
  iwpgpe_real initial_stddev;
  iwpgpe_real min_stddev;
  iwpgpe_real max_stddev;
  uint64_t seed;
} iwpgpe_config;

typedef struct iwpgpe_input {
  uint32_t sequence;
  double timestamp_s;                          /* double: a float clock is too coarse after 4.6 h */
  iwpgpe_real position_rad[IWPGPE_JOINTS];
  iwpgpe_real velocity_rad_s[IWPGPE_JOINTS];
  /* reaching: hand position p_E (x, y, z) in m, [3] unused;
   * cart-pole: z (m), z' (m/s), theta (rad, 0 upright), theta' (rad/s). */
  iwpgpe_real measurement[IWPGPE_MAX_MEASUREMENTS];
  int enable;                                 /* 0 = e-stop */
} iwpgpe_input;

typedef struct iwpgpe_output {
  iwpgpe_real desired_position_rad[IWPGPE_JOINTS];
  iwpgpe_real desired_velocity_rad_s[IWPGPE_JOINTS];
  iwpgpe_real torque_Nm[IWPGPE_JOINTS];            /* always finite and within limits */
  int phase;                                  /* IWPGPE_PHASE_* */
  int status;                                 /* this tick */
  int fault_reason;                           /* latched, in IWPGPE_PHASE_FAULT */
  uint32_t rollout_tick;
  uint32_t rollouts_completed;
  uint32_t updates;
  int clamped;
} iwpgpe_output;

/** Fills `cfg` with the defaults for `task` (paper: N = 5, N' = 10,
 *  gamma = 0.999, T = 1000, IW-PGPE). Returns IWPGPE_INVALID_CONFIG for an
 *  unknown task or a null pointer. O(1). */
int iwpgpe_default_config(int task, iwpgpe_config* cfg);

/** Builds a context in `storage` (>= IWPGPE_CONTEXT_SIZE bytes, aligned to
 *  IWPGPE_CONTEXT_ALIGN). Returns IWPGPE_OK and sets *ctx, or
 *  IWPGPE_INVALID_CONFIG (bad size/alignment/null/config; *ctx untouched).
 *  Starts in IWPGPE_PHASE_FAULT (reason IWPGPE_DISABLED): the first enabled
 *  tick arms it. O(ring capacity). */
int iwpgpe_init(void* storage, size_t storage_size, const iwpgpe_config* cfg, iwpgpe_context** ctx);

/** One control period. Cannot fail (see out->status). Bounded cost: see
 *  tick_controller.hpp (update tick: O(N' P)). */
void iwpgpe_tick(iwpgpe_context* ctx, const iwpgpe_input* in, iwpgpe_output* out);

/** Next rollouts: learning (default) or the mean policy (not recorded). O(1). */
void iwpgpe_request_learning(iwpgpe_context* ctx);
void iwpgpe_request_evaluation_of_mean(iwpgpe_context* ctx);

/** Copies the mean policy theta (theta[a*F + f]) into `theta` (capacity
 *  entries). Returns the number of parameters (55 or 75), or 0 if capacity
 *  is too small. O(P). */
size_t iwpgpe_mean(const iwpgpe_context* ctx, iwpgpe_real* theta, size_t capacity);
/** Mean exploration stddev tau over the parameters. O(P). */
iwpgpe_real iwpgpe_mean_stddev(const iwpgpe_context* ctx);
/** Return of the last completed rollout (0 before the first). O(1). */
iwpgpe_real iwpgpe_last_return(const iwpgpe_context* ctx);
/** Number of discarded (fault-interrupted) learning rollouts. O(1). */
uint32_t iwpgpe_discarded_rollouts(const iwpgpe_context* ctx);
/** How many ticks ended with `status`. O(1). */
uint32_t iwpgpe_status_count(const iwpgpe_context* ctx, int status);

const char* iwpgpe_status_name(int status);
const char* iwpgpe_phase_name(int phase);

#ifdef __cplusplus
}
#endif

#endif /* IWPGPE_C_IWPGPE_H */
