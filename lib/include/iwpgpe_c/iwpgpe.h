/* iwpgpe_c/iwpgpe.h — C ABI of the iwpgpe tick controller (C99 and C++).
 *
 * WHAT IT IS
 * A learning controller for one humanoid arm, run once per control period
 * (1 kHz): it homes the arm to a start posture, runs T-tick trials of a
 * linear policy u = Theta^T phi(x) drawn by IW-PGPE (importance-weighted
 * policy gradients with parameter-based exploration), records each trial's
 * discounted return and updates the policy distribution every N trials,
 * with every safety check inside each tick. One fixed build: single
 * precision (iwpgpe_real = float, for a Cortex-M4F's single-precision FPU;
 * the update runs in bounded slices, one per tick; measured per tick:
 * targets/cortex-m/README.md, 'Figures'); the paper's reaching task (55
 * parameters) or Wii cart-pole swing-up (75); a learner keeping the newest
 * IWPGPE_RING_CAPACITY trials and IWPGPE_GENERATION_CAPACITY past policy
 * distributions. Semantics in full (phases, faults, clamps, costs):
 * lib/include/iwpgpe/control/tick_controller.hpp and phase.hpp.
 *
 * USE
 *   static iwpgpe_storage storage;   (static: IWPGPE_CONTEXT_SIZE bytes; reaching only:
 *                                     iwpgpe_reaching_storage, IWPGPE_REACHING_CONTEXT_SIZE)
 *   iwpgpe_config cfg; iwpgpe_context* ctx = NULL;
 *   iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg);   then edit cfg
 *   if (iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) != IWPGPE_OK) refuse to start;
 *   every period: fill an iwpgpe_input; iwpgpe_tick(ctx, &in, &out); apply out.torque_Nm
 *     (no sample this period: iwpgpe_tick(ctx, NULL, &out) and apply it all the same).
 *
 * GUARANTEES
 * - No function allocates, blocks, throws or reads beyond its arguments.
 *   None is thread-safe on the same context; different contexts are
 *   independent. Every call is O(1) or O(P) except iwpgpe_init
 *   (O(IWPGPE_RING_CAPACITY)) and an update tick, which runs one bounded
 *   slice of the update (O((24 + G)·P) or O(N'·P); the update takes several
 *   IWPGPE_PHASE_UPDATE ticks: PgpeLearner::update_slice in the C++ header).
 * - Every output of iwpgpe_tick is finite and inside the limits of the
 *   configuration the context was built with, whatever the input.
 * - A call that fails changes nothing, unless its comment says otherwise.
 * - Units are in the field names: _rad, _rad_s, _Nm, _Nm_rad, _Nm_s_rad, _s, _m.
 *
 * NULL AND UNINITIALISED ARGUMENTS
 * - A context pointer is valid only as set by a successful iwpgpe_init, and
 *   while its storage is not overwritten. Every function checks a NULL or
 *   misaligned context and the context's validity tag (a 64-bit value
 *   written last by iwpgpe_init), so a zeroed or garbage context is
 *   refused (to 1 in 2^63 odds) instead of being used; see each function.
 *   A pointer to memory you do not own cannot be detected.
 * - iwpgpe_config: must come from iwpgpe_default_config or
 *   iwpgpe_paper_config (which set cfg.abi_version); iwpgpe_init refuses a
 *   configuration whose abi_version is not IWPGPE_ABI_VERSION (an
 *   uninitialised struct or one from another header version) and checks
 *   every other field against its range.
 * - iwpgpe_input: every field is read and checked every tick (see the
 *   struct); an uninitialised input is checked like any other and almost
 *   always faults. iwpgpe_output: every field is written by every
 *   iwpgpe_tick with a non-NULL out, so it need not be initialised.
 */
#ifndef IWPGPE_C_IWPGPE_H
#define IWPGPE_C_IWPGPE_H

#include <stddef.h>
#include <stdint.h>

#include "iwpgpe/control/controller_schema.h"
#include "iwpgpe/pgpe_schema.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- versions -------------------------------------------------------------
 * IWPGPE_VERSION_*: the library release (the CMake package version).
 * IWPGPE_ABI_VERSION: changes whenever a struct layout or a value below
 * changes meaning; iwpgpe_init refuses a config of another ABI version, and
 * iwpgpe_abi_version() gives the value the library was built with. A config
 * row appended after ABI 6 (the schemas' LATER blocks) adds one by itself;
 * any other change bumps the 6 by hand. */
#define IWPGPE_VERSION_MAJOR 0
#define IWPGPE_VERSION_MINOR 1
#define IWPGPE_VERSION_PATCH 0
#define IWPGPE_ABI_VERSION_BASE (6u + IWPGPE_PGPE_LATER_ROWS + IWPGPE_CONTROLLER_LATER_ROWS)

/* ---- dimensions (checked against the C++ types by static_assert) --------- */
#define IWPGPE_JOINTS 5                 /* joints of the arm: every joint array */
#define IWPGPE_MAX_MEASUREMENTS 4       /* task measurements: reaching 3, cart-pole 4 */
#define IWPGPE_REACHING_PARAMS 55       /* 11 features x 5 joints */
#define IWPGPE_CART_POLE_PARAMS 75      /* 15 features x 5 joints */
#define IWPGPE_MAX_PARAMS 75
/* IWPGPE_RING_CAPACITY: trials kept for reuse (reuse_window <= this): 64,
 * or 32 in the compact build — the archive iwpgpe::c_reaching, which the
 * firmware links, defines IWPGPE_RING_CAPACITY=32 for itself and its users
 * (IWPGPE_REACHING_CONTEXT_SIZE 24576 instead of 35840 bytes; the default
 * learner's window is 32, so it learns the same). The library and its users must see the same value: it is part of
 * IWPGPE_ABI_VERSION, so a config made under the other one is refused. */
#ifndef IWPGPE_RING_CAPACITY
#define IWPGPE_RING_CAPACITY 64
#endif
#define IWPGPE_GENERATION_CAPACITY 16   /* past distributions kept (balance heuristic) */
/** IWPGPE_ABI_VERSION_BASE, plus 0x10000 in the compact (32-trial) build. */
#define IWPGPE_ABI_VERSION (IWPGPE_ABI_VERSION_BASE + (IWPGPE_RING_CAPACITY == 32 ? 0x10000u : 0u))
/** Bytes of a context's storage, per task (almost all of it the learner's
 *  ring of IWPGPE_RING_CAPACITY trials and 16 generations; the
 *  implementation static_asserts that each task's context fits): a reaching
 *  context needs IWPGPE_REACHING_CONTEXT_SIZE, a cart-pole one
 *  IWPGPE_CART_POLE_CONTEXT_SIZE; IWPGPE_CONTEXT_SIZE (iwpgpe_storage) holds
 *  either. Alignment IWPGPE_CONTEXT_ALIGN for both. Learner checkpoints
 *  (iwpgpe_save / iwpgpe_load) have fixed sizes (float learner); one made
 *  with the other ring capacity is refused (IWPGPE_SHAPE_MISMATCH). A
 *  checkpoint size is its ABI 6 size plus the checkpoint bytes of the
 *  learner rows appended since (IWPGPE_PGPE_TABLE_LATER: a float row 4, a
 *  U32 4, a BOOL or an enum 1, as iwpgpe/detail/pgpe_checkpoint.hpp writes
 *  them), so a new learner option needs no edit here; the implementation
 *  static_asserts both against the C++ learner's kCheckpointBytes. */
#define IWPGPE_CHECKPOINT_BYTES_REAL_ 4u /* iwpgpe_real = float */
#define IWPGPE_CHECKPOINT_BYTES_U32_ 4u
#define IWPGPE_CHECKPOINT_BYTES_BOOL_ 1u
#define IWPGPE_CHECKPOINT_BYTES_ESTIMATOR_ 1u
#define IWPGPE_CHECKPOINT_BYTES_WEIGHTING_ 1u
#define IWPGPE_CHECKPOINT_BYTES_BASELINE_ 1u
#define IWPGPE_CHECKPOINT_BYTES_STEP_RULE_ 1u
#define IWPGPE_CHECKPOINT_BYTES_WINDOW_ 1u
/* NOLINTNEXTLINE(bugprone-macro-parentheses): a term of the sum `0u TABLE(...)`, not an expression */
#define IWPGPE_CHECKPOINT_ROW_BYTES_(name, kind, ...) +IWPGPE_CHECKPOINT_BYTES_##kind##_
/** The learner checkpoint bytes the rows after ABI 6 add (0 in ABI 6). */
#define IWPGPE_CHECKPOINT_LATER_BYTES (0u IWPGPE_PGPE_TABLE_LATER(IWPGPE_CHECKPOINT_ROW_BYTES_))
#if IWPGPE_RING_CAPACITY == 64
#define IWPGPE_REACHING_CONTEXT_SIZE 35840u   /* 35 KiB */
#define IWPGPE_CART_POLE_CONTEXT_SIZE 45056u  /* 44 KiB */
#define IWPGPE_REACHING_CHECKPOINT_SIZE_ABI6 23339u
#define IWPGPE_CART_POLE_CHECKPOINT_SIZE_ABI6 31419u
#elif IWPGPE_RING_CAPACITY == 32
#define IWPGPE_REACHING_CONTEXT_SIZE 24576u   /* 24 KiB */
#define IWPGPE_CART_POLE_CONTEXT_SIZE 31744u  /* 31 KiB */
#define IWPGPE_REACHING_CHECKPOINT_SIZE_ABI6 15915u
#define IWPGPE_CART_POLE_CHECKPOINT_SIZE_ABI6 21435u
#else
#error "IWPGPE_RING_CAPACITY must be 64 or 32"
#endif
/** The learner state added after ABI 6 for P policy parameters (ABI 16 on:
 *  ClipUp's velocity, tau0 and the stall rule's best mean, P floats each,
 *  and its best return, flag and two counters: 13 bytes). */
#define IWPGPE_CHECKPOINT_STATE_LATER_BYTES(P) (3u * 4u * (P) + 13u)
#define IWPGPE_REACHING_CHECKPOINT_SIZE \
  (IWPGPE_REACHING_CHECKPOINT_SIZE_ABI6 + IWPGPE_CHECKPOINT_LATER_BYTES + IWPGPE_CHECKPOINT_STATE_LATER_BYTES(55u))
#define IWPGPE_CART_POLE_CHECKPOINT_SIZE \
  (IWPGPE_CART_POLE_CHECKPOINT_SIZE_ABI6 + IWPGPE_CHECKPOINT_LATER_BYTES + IWPGPE_CHECKPOINT_STATE_LATER_BYTES(75u))
#define IWPGPE_CONTEXT_SIZE IWPGPE_CART_POLE_CONTEXT_SIZE      /* the larger of the two */
#define IWPGPE_CONTEXT_ALIGN 8u
#define IWPGPE_CHECKPOINT_SIZE IWPGPE_CART_POLE_CHECKPOINT_SIZE  /* the larger of the two */

/** The ABI's real type: float. The learner draws, weights and steps in it. */
typedef float iwpgpe_real;

/** Storage for one context with the right size and alignment. */
typedef union iwpgpe_storage {
  unsigned char bytes[IWPGPE_CONTEXT_SIZE];
  double align_double;
  uint64_t align_u64;
  void* align_pointer;
} iwpgpe_storage;

/** Storage for a reaching context only (IWPGPE_TASK_REACHING). */
typedef union iwpgpe_reaching_storage {
  unsigned char bytes[IWPGPE_REACHING_CONTEXT_SIZE];
  double align_double;
  uint64_t align_u64;
  void* align_pointer;
} iwpgpe_reaching_storage;

typedef struct iwpgpe_context iwpgpe_context; /* opaque */

/* ---- status codes ----------------------------------------------------------
 * One table, X(C name, value, iwpgpe::Status enumerator, iwpgpe_status_name,
 * meaning); the enum below and the implementation's static_asserts over
 * every row are generated from it. */
#define IWPGPE_STATUS_TABLE(X)                                                                          \
  X(IWPGPE_OK, 0, kOk, "ok", "success")                                                                 \
  X(IWPGPE_INVALID_CONFIG, 1, kInvalidConfig, "invalid_config",                                        \
    "a configuration value out of range; also a NULL, uninitialised or invalid argument or context")    \
  X(IWPGPE_NON_FINITE_INPUT, 2, kNonFiniteInput, "non_finite_input",                                  \
    "a NaN or Inf input (or a task feature or reward computed from one), or no input")                  \
  X(IWPGPE_OUT_OF_RANGE, 3, kOutOfRange, "out_of_range",                                               \
    "an implausible reading, a settle timeout, a non-finite command, or a joint that does not follow "  \
    "its command (tracking monitor)")                                                                   \
  X(IWPGPE_NO_PENDING_ROLLOUT, 4, kNoPendingRollout, "no_pending_rollout", "record without a drawn theta") \
  X(IWPGPE_ROLLOUT_IN_PROGRESS, 5, kRolloutInProgress, "rollout_in_progress", "draw while one is pending") \
  X(IWPGPE_UPDATE_DUE, 6, kUpdateDue, "update_due", "draw while an update is due")                      \
  X(IWPGPE_NOT_READY, 7, kNotReady, "not_ready", "update before N fresh trials")                        \
  X(IWPGPE_DEGENERATE_UPDATE, 8, kDegenerateUpdate, "degenerate_update", "update refused, policy unchanged") \
  X(IWPGPE_NON_FINITE_UPDATE, 9, kNonFiniteUpdate, "non_finite_update", "step or draw overflowed, unchanged") \
  X(IWPGPE_UNSUPPORTED, 10, kUnsupported, "unsupported", "option not available in this build")          \
  X(IWPGPE_STALE_INPUT, 11, kStaleInput, "stale_input",                                                \
    "sequence or timestamp did not advance, or a position reading stood still while commanded to move " \
    "or disagreed with the velocity readings (tracking monitor)")                                       \
  X(IWPGPE_DISABLED, 12, kDisabled, "disabled",                                                        \
    "enable off (e-stop); also the reason of a new context (iwpgpe_init) and of a disarm by iwpgpe_load") \
  X(IWPGPE_WATCHDOG, 13, kWatchdog, "watchdog", "sequence or timestamp jumped: missed ticks")           \
  X(IWPGPE_MALFORMED_FRAME, 14, kMalformedFrame, "malformed_frame", "a bus frame was malformed (port)")  \
  X(IWPGPE_CORRUPT_DATA, 15, kCorruptData, "corrupt_data", "checkpoint: bad magic, checksum or content") \
  X(IWPGPE_VERSION_MISMATCH, 16, kVersionMismatch, "version_mismatch", "checkpoint of another format version") \
  X(IWPGPE_SHAPE_MISMATCH, 17, kShapeMismatch, "shape_mismatch",                                       \
    "checkpoint of another learner, scalar type, dimension or capacity")                                \
  X(IWPGPE_TRUNCATED, 18, kTruncated, "truncated", "checkpoint data too short, or buffer too small")   \
  X(IWPGPE_STORAGE_ERROR, 19, kStorageError, "storage_error", "storage backend failed (port)")          \
  X(IWPGPE_NO_DATA, 20, kNoData, "no_data", "storage holds no complete checkpoint (port)")             \
  X(IWPGPE_DRIVE_MISMATCH, 21, kDriveMismatch, "drive_mismatch",                                       \
    "a measured torque (torque_valid) disagreed with the last command (tracking monitor)")

/* ---- phases: X(C name, value, iwpgpe::control::Phase enumerator, iwpgpe_phase_name, meaning) */
#define IWPGPE_PHASE_TABLE(X)                                                                           \
  X(IWPGPE_PHASE_FAULT, 0, kFault, "fault",                                                             \
    "PD to the posture latched at the fault (fault_mode hold_posture; zero torque on an unusable "      \
    "reading) or zero torque (zero_torque); latched: left only on a rising edge of enable (off in one " \
    "valid sample, on in a later one) on a tick without a fault")                                       \
  X(IWPGPE_PHASE_HOMING, 1, kHoming, "homing",                                                          \
    "min-jerk path to the start posture, then the settle check: before every trial, and after each "    \
    "(a trial is recorded only once the homing after it has passed)")                                   \
  X(IWPGPE_PHASE_ROLLOUT, 2, kRollout, "rollout",                                                       \
    "T ticks (rollout_tick 0 .. T-1) of the policy under test; a fault ends it (a learning trial is "   \
    "discarded)")                                                                                       \
  X(IWPGPE_PHASE_RECORD, 3, kRecord, "record",                                                          \
    "one tick after the homing that confirmed the arm: a learning trial's return goes to the learner "  \
    "(an evaluation's is only kept: iwpgpe_last_return); the arm held")                                 \
  X(IWPGPE_PHASE_UPDATE, 4, kUpdate, "update",                                                          \
    "one bounded slice of the learner's update a tick, as many ticks as it has slices (several: "       \
    "README, 'Update cost'), the arm held at the last desired posture; out.updates counts up on the last")

/* ---- phase transitions ------------------------------------------------------
 * out.phase of an iwpgpe_tick against the one before it on the same
 * context (an iwpgpe_load between them disarms: the next tick is in fault).
 * Every pair listed can happen and no other can: the learning cycle is
 * homing, rollout (T ticks), homing, record (1 tick), then every N-th
 * record an update (several ticks), then homing for the next trial.
 * tests/c_abi/test_c_abi_phase_table.cpp reads this table from this file,
 * holds the same as data, and drives a context through many trials,
 * updates, faults and loads: a pair seen that is not listed, or a listed
 * one never seen, fails it.
 *   fault   -> fault     latched: no rising edge of enable yet (or a fault on its tick)
 *   fault   -> homing    a rising edge of enable on a tick without a fault
 *   homing  -> homing    the path and the settle check (homing_min_duration_s, then settle_ticks at least)
 *   homing  -> rollout   homed, no trial awaiting its record and no update due: the next trial
 *   homing  -> record    homed after a trial: that trial's record
 *   homing  -> update    an update still due after a fault (missed, interrupted) or a load: after the re-arm
 *   homing  -> fault     any fault, a settle timeout, or a trial the learner refused to start
 *   rollout -> rollout   the T ticks
 *   rollout -> homing    after the T-th tick
 *   rollout -> fault     any fault: the trial is discarded
 *   record  -> homing    no update due (fewer than N new trials since the last, or an evaluation)
 *   record  -> update    the N-th
 *   record  -> fault     any fault (an update it made due runs from the homing after the re-arm)
 *   update  -> update    the update's next slice
 *   update  -> homing    after its last slice
 *   update  -> fault     any fault (the update goes on from the homing after the re-arm)
 */

/* ---- configuration choices: X(C name, value, C++ enumerator, name, meaning) */
#define IWPGPE_FAULT_MODE_TABLE(X) /* iwpgpe::control::FaultMode */                                     \
  X(IWPGPE_FAULT_HOLD_POSTURE, 0, kHoldPosture, "hold_posture", "PD to the posture latched at the fault") \
  X(IWPGPE_FAULT_ZERO_TORQUE, 1, kZeroTorque, "zero_torque", "zero torque")
#define IWPGPE_ESTIMATOR_TABLE(X) /* iwpgpe::Estimator */                                               \
  X(IWPGPE_ESTIMATOR_PGPE, 0, kOnPolicy, "pgpe", "the newest N trials, w = 1")                          \
  X(IWPGPE_ESTIMATOR_IWPGPE, 1, kImportanceWeighted, "iwpgpe", "the newest N' trials, importance weights")
#define IWPGPE_WEIGHTING_TABLE(X) /* iwpgpe::Weighting */                                               \
  X(IWPGPE_WEIGHTING_PLAIN, 0, kPlain, "plain", "w = p(theta|rho)/p(theta|rho'): the paper")           \
  X(IWPGPE_WEIGHTING_SELF_NORMALIZED, 1, kSelfNormalized, "self_normalized", "w / mean(w)")            \
  X(IWPGPE_WEIGHTING_TRUNCATED, 2, kTruncated, "truncated", "min(w, c mean(w))")                        \
  X(IWPGPE_WEIGHTING_BALANCE_HEURISTIC, 3, kBalanceHeuristic, "balance_heuristic", "over the window's mixture")
#define IWPGPE_BASELINE_TABLE(X) /* iwpgpe::Baseline */                                                 \
  X(IWPGPE_BASELINE_OPTIMAL, 0, kOptimal, "optimal", "the variance-minimising b*")                      \
  X(IWPGPE_BASELINE_ZERO, 1, kZero, "zero", "b = 0")                                                    \
  X(IWPGPE_BASELINE_MEAN, 2, kMean, "mean", "weighted mean return")
#define IWPGPE_STEP_RULE_TABLE(X) /* iwpgpe::StepRule */                                                \
  X(IWPGPE_STEP_FIXED, 0, kFixed, "fixed", "rho += eps g: the paper")                                   \
  X(IWPGPE_STEP_NORMALIZED, 1, kNormalized, "normalized", "standardised returns, inverse-Fisher step")  \
  X(IWPGPE_STEP_NATURAL, 2, kNatural, "natural", "bounded natural step in (eta, log tau), KL trust region") \
  X(IWPGPE_STEP_CLIPUP, 3, kClipUp, "clipup", "ClipUp: normalised gradient, momentum, clipped speed (pgpelib)")
#define IWPGPE_WINDOW_TABLE(X) /* iwpgpe::ReuseWindow */                                                \
  X(IWPGPE_WINDOW_FIXED, 0, kFixed, "fixed", "the newest N' trials")                                    \
  X(IWPGPE_WINDOW_ADAPTIVE_ESS, 1, kAdaptiveEss, "adaptive_ess", "largest M in [N, N'] with ESS >= fraction M")

#define IWPGPE_ENUM_ROW_(name, value, cpp, text, doc) name = (value),
enum iwpgpe_status { IWPGPE_STATUS_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_STATUS_COUNT /* = 22 */ };
enum iwpgpe_phase { IWPGPE_PHASE_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_PHASE_COUNT /* = 5 */ };
enum iwpgpe_fault_mode { IWPGPE_FAULT_MODE_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_FAULT_MODE_COUNT };
enum iwpgpe_estimator { IWPGPE_ESTIMATOR_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_ESTIMATOR_COUNT };
enum iwpgpe_weighting { IWPGPE_WEIGHTING_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_WEIGHTING_COUNT };
enum iwpgpe_baseline { IWPGPE_BASELINE_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_BASELINE_COUNT };
enum iwpgpe_step_rule { IWPGPE_STEP_RULE_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_STEP_RULE_COUNT };
enum iwpgpe_window { IWPGPE_WINDOW_TABLE(IWPGPE_ENUM_ROW_) IWPGPE_WINDOW_COUNT };
enum iwpgpe_task { IWPGPE_TASK_REACHING = 0, IWPGPE_TASK_CART_POLE = 1, IWPGPE_TASK_COUNT };

/* The option fields' C types, by the kind column of the schema rows. */
#define IWPGPE_C_TYPE_REAL iwpgpe_real
#define IWPGPE_C_TYPE_U32 uint32_t
#define IWPGPE_C_TYPE_BOOL int
#define IWPGPE_C_TYPE_JOINTS iwpgpe_real
#define IWPGPE_C_TYPE_ESTIMATOR int   /* IWPGPE_ESTIMATOR_* */
#define IWPGPE_C_TYPE_WEIGHTING int   /* IWPGPE_WEIGHTING_* */
#define IWPGPE_C_TYPE_BASELINE int    /* IWPGPE_BASELINE_* */
#define IWPGPE_C_TYPE_STEP_RULE int   /* IWPGPE_STEP_* */
#define IWPGPE_C_TYPE_WINDOW int      /* IWPGPE_WINDOW_* */
#define IWPGPE_C_TYPE_FAULT_MODE int  /* IWPGPE_FAULT_* */
#define IWPGPE_C_DIM_REAL
#define IWPGPE_C_DIM_U32
#define IWPGPE_C_DIM_BOOL
#define IWPGPE_C_DIM_JOINTS [IWPGPE_JOINTS]
#define IWPGPE_C_DIM_ESTIMATOR
#define IWPGPE_C_DIM_WEIGHTING
#define IWPGPE_C_DIM_BASELINE
#define IWPGPE_C_DIM_STEP_RULE
#define IWPGPE_C_DIM_WINDOW
#define IWPGPE_C_DIM_FAULT_MODE
#define IWPGPE_C_FIELD_(name, kind, ...) IWPGPE_C_TYPE_##kind name IWPGPE_C_DIM_##kind;

/** Everything a context is built from. Get one from iwpgpe_default_config
 *  or iwpgpe_paper_config, then edit fields; iwpgpe_init checks them all.
 *  The fields after task are the rows of two tables, each row one field
 *  with its C name, type, default, range and meaning:
 *  iwpgpe/control/controller_schema.h (the controller: ControllerConfig)
 *  and iwpgpe/pgpe_schema.h (the learner: iwpgpe::PgpeConfig<float>), in
 *  the order of the ABI versions that appended them. Ranges (inclusive
 *  unless "(") are those of ControllerConfig and PgpeLearner::validate():
 *  physically plausible, and chosen so that no arithmetic in a tick can
 *  overflow; with float, the learner's stddev bounds are [1e-6, 1e6] and
 *  its reuse window at most IWPGPE_RING_CAPACITY. Kinds: REAL iwpgpe_real,
 *  U32 uint32_t, JOINTS iwpgpe_real[IWPGPE_JOINTS], BOOL int (must be 0 or
 *  1), an enum kind int (one of the C table's values). */
typedef struct iwpgpe_config {
  uint32_t abi_version;                       /* = IWPGPE_ABI_VERSION, set by the *_config functions */
  int task;                                   /* IWPGPE_TASK_* */
  IWPGPE_CONTROLLER_TABLE_ABI3(IWPGPE_C_FIELD_) /* PD gains, limits, T, gamma, homing, input checks, fault mode */
  IWPGPE_PGPE_TABLE_ABI3(IWPGPE_C_FIELD_)       /* the learner up to ABI 3 */
  uint64_t seed;                                /* the learner's generator seed */
  IWPGPE_CONTROLLER_TABLE_ABI4(IWPGPE_C_FIELD_) /* ABI 4: the tracking monitor, outside IWPGPE_PHASE_FAULT */
  IWPGPE_PGPE_TABLE_ABI5(IWPGPE_C_FIELD_)       /* ABI 5: recursive steps, step length from evidence, feature tau0 */
  IWPGPE_CONTROLLER_TABLE_ABI6(IWPGPE_C_FIELD_) /* ABI 6: the second stuck-reading check, the drive-torque check */
  IWPGPE_PGPE_TABLE_LATER(IWPGPE_C_FIELD_)       /* after ABI 6: one ABI version a row */
  IWPGPE_CONTROLLER_TABLE_LATER(IWPGPE_C_FIELD_) /* after ABI 6: one ABI version a row */
} iwpgpe_config;

/** One sample, taken at the tick. Checked every tick, in this order:
 *  non-finite anything (IWPGPE_NON_FINITE_INPUT), a position beyond the
 *  limits by more than reading_margin_rad or a speed above
 *  reading_velocity_max_rad_s (IWPGPE_OUT_OF_RANGE), sequence or timestamp
 *  not advancing (IWPGPE_STALE_INPUT) or jumping (IWPGPE_WATCHDOG), enable
 *  off (IWPGPE_DISABLED); any of them is a latched fault. */
typedef struct iwpgpe_input {
  uint32_t sequence;                          /* +1 per tick (wraps) */
  double timestamp_s;                         /* double: a float clock is too coarse after 4.6 h */
  iwpgpe_real position_rad[IWPGPE_JOINTS];
  iwpgpe_real velocity_rad_s[IWPGPE_JOINTS];
  /* reaching: hand position p_E (x, y, z) in m, [3] unused;
   * cart-pole: z (m), z' (m/s), theta (rad, 0 upright), theta' (rad/s). */
  iwpgpe_real measurement[IWPGPE_MAX_MEASUREMENTS];
  /* ABI 6: the torque each drive delivered over the last period (N·m), read
   * where bit j of torque_valid is set (0: no torque measured, check off;
   * bits from IWPGPE_JOINTS up are ignored). NaN/Inf where valid: IWPGPE_NON_FINITE_INPUT.
   * The build for drives without torque sensors (the archive
   * iwpgpe::c_reaching_no_torque, IWPGPE_C_DRIVE_TORQUE=0) reads neither
   * field: the drive-torque check is compiled out. */
  iwpgpe_real torque_Nm[IWPGPE_JOINTS];
  uint32_t torque_valid;
  int enable;                                 /* 1 = enabled; 0 or any other value = e-stop */
} iwpgpe_input;

/** What to command for the coming period; every field written every tick. */
typedef struct iwpgpe_output {
  iwpgpe_real desired_position_rad[IWPGPE_JOINTS];   /* within the position limits */
  iwpgpe_real desired_velocity_rad_s[IWPGPE_JOINTS]; /* within +-velocity_max_rad_s */
  iwpgpe_real torque_Nm[IWPGPE_JOINTS];              /* within +-torque_max_Nm: apply this */
  int phase;                                  /* IWPGPE_PHASE_*: the phase this tick ran in */
  int status;                                 /* this tick's worst event (IWPGPE_OK, a fault, a learner status) */
  int fault_reason;                           /* in IWPGPE_PHASE_FAULT: why (latched at entry); else IWPGPE_OK */
  uint32_t rollout_tick;                      /* t in [0, T) in IWPGPE_PHASE_ROLLOUT, else 0 */
  uint32_t rollouts_completed;                /* trials that ran all T ticks */
  uint32_t updates;                           /* updates made */
  int clamped;                                /* 1 if a limit acted this tick */
} iwpgpe_output;

/** IWPGPE_ABI_VERSION as the library was built. Cannot fail. O(1). */
uint32_t iwpgpe_abi_version(void);

/** Fills *cfg with the defaults for `task`: the task's start posture, T and
 *  gamma, the C++ ControllerConfig defaults, and every learner field from
 *  iwpgpe::PgpeConfig<float>{} (the tuned default: see pgpe_config.hpp),
 *  seed 0, abi_version set. Returns IWPGPE_OK, or IWPGPE_INVALID_CONFIG
 *  for a NULL cfg or an unknown task, or IWPGPE_UNSUPPORTED for the
 *  cart-pole in the reaching-only archive (iwpgpe::c_reaching, for
 *  firmware that must carry no cart-pole code); then *cfg is untouched.
 *  O(1). */
int iwpgpe_default_config(int task, iwpgpe_config* cfg);

/** As iwpgpe_default_config, with the learner fields of the paper's literal
 *  setting, iwpgpe::PgpeConfig<float>::paper() (N = 5, N' = 10, plain
 *  weights, eps = 0.1 on the fixed step). Same failures. O(1). */
int iwpgpe_paper_config(int task, iwpgpe_config* cfg);

/** Builds a context in `storage` (>= IWPGPE_REACHING_CONTEXT_SIZE bytes for
 *  the reaching task, >= IWPGPE_CART_POLE_CONTEXT_SIZE for the cart-pole;
 *  aligned to IWPGPE_CONTEXT_ALIGN) and sets *ctx; the context starts in
 *  IWPGPE_PHASE_FAULT (reason IWPGPE_DISABLED) and the first enabled tick
 *  with valid input arms it; the learner starts at mean 0.
 *  Returns IWPGPE_OK, or, checking everything before writing anything:
 *  IWPGPE_INVALID_CONFIG (NULL storage, cfg or ctx; storage too small or
 *  misaligned; abi_version not IWPGPE_ABI_VERSION; any field out of range)
 *  or IWPGPE_UNSUPPORTED (an option this build lacks, or the cart-pole in
 *  the reaching-only archive iwpgpe::c_reaching). On failure the
 *  storage is left exactly as it was, byte for byte — a live context in it
 *  goes on running with its own configuration — and *ctx is untouched.
 *  On success over a live context, that context is replaced (same address).
 *  Cost O(IWPGPE_RING_CAPACITY); no other memory than storage. */
int iwpgpe_init(void* storage, size_t storage_size, const iwpgpe_config* cfg, iwpgpe_context** ctx);

/** One control period: reads *in, writes every field of *out. Cannot fail
 *  (events are reported in out->status and counted). in == NULL: the period
 *  had no sample; it is handled as a non-finite input (fault
 *  IWPGPE_NON_FINITE_INPUT, zero torque, counted). ctx NULL, misaligned or
 *  not a valid context: *out is set to zero torque, zero desired position
 *  and velocity, phase IWPGPE_PHASE_FAULT, status and fault_reason
 *  IWPGPE_INVALID_CONFIG (nothing can be counted). out == NULL: nothing
 *  happens (not even the tick). Cost: O(J) to O(N' P), tick_controller.hpp. */
void iwpgpe_tick(iwpgpe_context* ctx, const iwpgpe_input* in, iwpgpe_output* out);

/** The policy of the next trials (takes effect when a trial starts):
 *  learning (the default) or the mean policy (not recorded). Returns
 *  IWPGPE_OK, or IWPGPE_INVALID_CONFIG for a NULL/invalid ctx. O(1). */
int iwpgpe_request_learning(iwpgpe_context* ctx);
int iwpgpe_request_evaluation_of_mean(iwpgpe_context* ctx);

/** Copies the mean policy theta (theta[a*F + f] = Theta(f, a)) into
 *  `theta` (room for `capacity` entries). Returns the number of parameters
 *  (IWPGPE_REACHING_PARAMS or IWPGPE_CART_POLE_PARAMS), or 0 — theta
 *  untouched — if ctx is NULL/invalid, theta is NULL or capacity is too
 *  small. O(P). */
size_t iwpgpe_mean(const iwpgpe_context* ctx, iwpgpe_real* theta, size_t capacity);
/** Mean exploration stddev tau over the parameters; 0 for a NULL/invalid ctx. O(P). */
iwpgpe_real iwpgpe_mean_stddev(const iwpgpe_context* ctx);
/** Return of the last trial that reached its IWPGPE_PHASE_RECORD tick, a
 *  learning trial's or an evaluation's (0 before the first, or for a
 *  NULL/invalid ctx). O(1). */
iwpgpe_real iwpgpe_last_return(const iwpgpe_context* ctx);
/** Learning trials discarded (cut short by a fault, or refused by the
 *  learner); 0 for a NULL/invalid ctx. O(1). */
uint32_t iwpgpe_discarded_rollouts(const iwpgpe_context* ctx);
/** How many ticks ended with `status`, plus the iwpgpe_load calls refused
 *  with it (saturating at UINT32_MAX); 0 for a NULL/invalid ctx or an
 *  unknown status. O(1). */
uint32_t iwpgpe_status_count(const iwpgpe_context* ctx, int status);

/* ---- checkpoints -------------------------------------------------------------
 * The learner's whole state (rho, the ring of past trials with their
 * behaviour densities, the stored distributions, the generator, counters,
 * options, update count) as a fixed-size little-endian blob with magic,
 * version, a learner/scalar/dimension signature and a CRC-32
 * (lib/include/iwpgpe/checkpoint.hpp has the layout). A checkpoint of this
 * float ABI is refused by a double learner and vice versa (signature).
 * Durable storage is the integrator's (port/: file and two-slot flash). */

/** Bytes of a checkpoint of `task` (IWPGPE_REACHING_CHECKPOINT_SIZE or
 *  IWPGPE_CART_POLE_CHECKPOINT_SIZE); 0 for an unknown task, and for the
 *  cart-pole in the reaching-only archive. O(1). */
size_t iwpgpe_checkpoint_size(int task);

/** Writes the learner's state into `buffer` (`capacity` bytes) and sets
 *  *written (may be NULL) to its size. The trial running now, if any, is not
 *  in it (a context loaded from it counts it as lost) and keeps running:
 *  saving changes nothing. Returns IWPGPE_OK, IWPGPE_INVALID_CONFIG (NULL or
 *  invalid ctx) or IWPGPE_TRUNCATED (NULL buffer or capacity below
 *  iwpgpe_checkpoint_size of the ctx's task; nothing written, *written 0).
 *  Cost O(checkpoint size), one CRC pass; no memory. On the Cortex-M4F
 *  (reaching, 16,619 bytes, -Os, QEMU -icount): about 233,000 instructions
 *  at a full ring — the CRC alone 182,800, iwpgpe_save_begin's part 50,100
 *  — over a 1 ms tick's budget there: use the sliced save below from a
 *  control loop. */
int iwpgpe_save(const iwpgpe_context* ctx, void* buffer, size_t capacity, size_t* written);

/* ---- the sliced save: iwpgpe_save's bytes, the CRC in bounded pieces -------
 * iwpgpe_save_begin writes the checkpoint without its CRC — the snapshot of
 * the learner at that call, about a fifth of iwpgpe_save's cost — then each
 * iwpgpe_save_step CRCs at most max_bytes more of it (one call per tick),
 * the last one writing the CRC: the buffer then holds exactly iwpgpe_save's
 * bytes. The learner may run on between the calls (the snapshot is in the
 * buffer); the buffer must not change until the job is complete. */

/** A sliced save's state: the caller's (static or on the stack), its
 *  fields the library's. */
typedef struct iwpgpe_save_job {
  unsigned char* buffer;
  size_t size;     /* the checkpoint's bytes */
  size_t crc_done; /* bytes CRC'd so far */
  uint32_t crc;    /* the running CRC-32 register */
  uint32_t state;  /* 0: no job, 1: CRC under way, 2: complete */
} iwpgpe_save_job;

/** Starts a sliced save of ctx's learner into `buffer`: every byte of
 *  iwpgpe_save's checkpoint but its last four. Returns what iwpgpe_save
 *  would (job NULL: IWPGPE_INVALID_CONFIG); on a failure the job is empty
 *  (state 0). Cost O(checkpoint size) without the CRC: measured 50,100
 *  instructions on the Cortex-M4F (reaching at a full ring, -Os; the bench
 *  image, targets/cortex-m/README.md 'Checkpoint save'); no memory. */
int iwpgpe_save_begin(const iwpgpe_context* ctx, void* buffer, size_t capacity, iwpgpe_save_job* job);

/** CRCs at most `max_bytes` (> 0) more bytes of the job's checkpoint; the
 *  call that reaches the end writes the CRC-32 into its last four bytes.
 *  *written (may be NULL): 0 while bytes remain, the checkpoint's size once
 *  it is complete (that call and every later one). Returns IWPGPE_OK, or
 *  IWPGPE_INVALID_CONFIG (job NULL or empty, max_bytes 0; nothing done).
 *  Cost O(max_bytes): about 11 instructions a byte on the Cortex-M4F;
 *  no memory. */
int iwpgpe_save_step(iwpgpe_save_job* job, size_t max_bytes, size_t* written);

/** Replaces the learner's state with the checkpoint in `data` (`size`
 *  bytes, extra bytes ignored) and disarms: phase IWPGPE_PHASE_FAULT, reason
 *  IWPGPE_DISABLED (a fault already latched keeps its reason), a running
 *  learning trial or one awaiting its record discarded, the input history
 *  (the next sample's sequence and timestamp are accepted as they are), the
 *  tracking monitor's and a fault found on the last tick forgotten; re-arm
 *  with enable off then on (the arm homes first). Returns IWPGPE_OK,
 *  IWPGPE_INVALID_CONFIG (NULL or invalid ctx), IWPGPE_TRUNCATED (NULL
 *  data or too short), IWPGPE_CORRUPT_DATA (magic, CRC or content),
 *  IWPGPE_VERSION_MISMATCH or IWPGPE_SHAPE_MISMATCH (another task, scalar
 *  type or capacity); on any failure the context is unchanged but for
 *  that status's count (iwpgpe_status_count) and keeps running.
 *  Cost O(checkpoint size), two passes; no memory. */
int iwpgpe_load(iwpgpe_context* ctx, const void* data, size_t size);

/** Stable lower-case names ("watchdog", "rollout"), from the tables above;
 *  "unknown" for any other value. Never NULL. O(1). */
const char* iwpgpe_status_name(int status);
const char* iwpgpe_phase_name(int phase);

#ifdef __cplusplus
}
#endif

#endif /* IWPGPE_C_IWPGPE_H */
