/* The C ABI driven from C99: a toy plant (five damped inertias, a fake
 * hand position), several trials with updates, clamps, a NaN fault and its
 * recovery on enable, a stale input, and the name functions. Exit code 0
 * on success. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "iwpgpe_c/iwpgpe.h"

#include "c_expect.h"

/* The toy plant integrates in double; the ABI speaks iwpgpe_real (float). */
typedef struct plant {
  double q[IWPGPE_JOINTS], qd[IWPGPE_JOINTS];
  uint32_t sequence;
  double time_s;
} plant;

static void plant_input(const plant* p, int enable, iwpgpe_input* in) {
  int j;
  memset(in, 0, sizeof *in);
  in->sequence = p->sequence;
  in->timestamp_s = p->time_s;
  for (j = 0; j < IWPGPE_JOINTS; ++j) {
    in->position_rad[j] = (iwpgpe_real)p->q[j];
    in->velocity_rad_s[j] = (iwpgpe_real)p->qd[j];
  }
  in->measurement[0] = (iwpgpe_real)(0.3 + 0.2 * p->q[1]);
  in->measurement[1] = (iwpgpe_real)(-0.2 + 0.3 * p->q[2]);
  in->measurement[2] = (iwpgpe_real)(0.1 * p->q[0]);
  in->enable = enable;
}

static void plant_step(plant* p, const iwpgpe_real* tau_Nm) {
  int j;
  for (j = 0; j < IWPGPE_JOINTS; ++j) {
    p->qd[j] += 0.001 * (tau_Nm[j] - 1.0 * p->qd[j]) / 0.2;
    p->q[j] += 0.001 * p->qd[j];
  }
  ++p->sequence;
  p->time_s += 0.001;
}

static int within_limits(const iwpgpe_config* c, const iwpgpe_output* o) {
  int j;
  for (j = 0; j < IWPGPE_JOINTS; ++j) {
    if (!(fabs(o->torque_Nm[j]) <= c->torque_max_Nm[j])) return 0;
    if (!(fabs(o->desired_velocity_rad_s[j]) <= c->velocity_max_rad_s[j])) return 0;
    if (!(o->desired_position_rad[j] >= c->position_min_rad[j])) return 0;
    if (!(o->desired_position_rad[j] <= c->position_max_rad[j])) return 0;
  }
  return 1;
}

static iwpgpe_storage storage;

int main(void) {
  iwpgpe_config cfg;
  iwpgpe_context* ctx = NULL;
  iwpgpe_input in;
  iwpgpe_output out;
  plant p;
  iwpgpe_real theta[IWPGPE_MAX_PARAMS];
  int i, j, last_phase = -1, transitions = 0, limits_ok = 1;

  EXPECT(sizeof storage >= IWPGPE_CONTEXT_SIZE);
  EXPECT(iwpgpe_default_config(7, &cfg) == IWPGPE_INVALID_CONFIG);
  EXPECT(iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg) == IWPGPE_OK);
  EXPECT(cfg.abi_version == IWPGPE_ABI_VERSION && iwpgpe_abi_version() == IWPGPE_ABI_VERSION);
  EXPECT(cfg.rollout_ticks == 1000u && cfg.reuse_window <= IWPGPE_RING_CAPACITY);
  EXPECT(iwpgpe_paper_config(IWPGPE_TASK_REACHING, &cfg) == IWPGPE_OK);
  EXPECT(cfg.samples_per_update == 5u && cfg.reuse_window == 10u && cfg.weighting == IWPGPE_WEIGHTING_PLAIN &&
         cfg.step_rule == IWPGPE_STEP_FIXED);
  EXPECT(iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg) == IWPGPE_OK);
  EXPECT(fabs(cfg.discount - 0.999f) < 1e-7); /* single precision */
  EXPECT(iwpgpe_init(&storage, 16u, &cfg, &ctx) == IWPGPE_INVALID_CONFIG);
  EXPECT(iwpgpe_init(storage.bytes + 1, sizeof storage - 1u, &cfg, &ctx) == IWPGPE_INVALID_CONFIG);
  cfg.reuse_window = IWPGPE_RING_CAPACITY + 1u;
  EXPECT(iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) == IWPGPE_INVALID_CONFIG);

  cfg.reuse_window = 4u;
  cfg.samples_per_update = 2u;
  cfg.rollout_ticks = 100u;
  cfg.initial_stddev = 5.0; /* wild exploration: the clamps must hold */
  cfg.seed = 42u;
  EXPECT(iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) == IWPGPE_OK);
  if (ctx == NULL) return 1;

  memset(&p, 0, sizeof p);
  for (j = 0; j < IWPGPE_JOINTS; ++j) p.q[j] = cfg.start_posture_rad[j];
  for (i = 0; i < 400000 && transitions < 60; ++i) { /* 9 phase changes per update of 2 trials */
    plant_input(&p, 1, &in);
    iwpgpe_tick(ctx, &in, &out);
    if (!within_limits(&cfg, &out)) limits_ok = 0;
    if (out.phase != last_phase) {
      ++transitions;
      last_phase = out.phase;
    }
    EXPECT(out.phase != IWPGPE_PHASE_FAULT);
    if (out.phase == IWPGPE_PHASE_FAULT) break;
    plant_step(&p, out.torque_Nm);
  }
  EXPECT(limits_ok);
  EXPECT(out.updates >= 5u);
  EXPECT(out.rollouts_completed >= 10u);
  EXPECT(iwpgpe_mean(ctx, theta, 10u) == 0u);
  EXPECT(iwpgpe_mean(ctx, theta, IWPGPE_MAX_PARAMS) == 55u);
  EXPECT(iwpgpe_mean_stddev(ctx) > 0.0);
  EXPECT(iwpgpe_status_count(ctx, IWPGPE_OK) > 0u);

  /* A checkpoint from C: static buffer, fixed size, a reload refused once
   * damaged; loading discards a running trial. */
  uint32_t discarded_after_load = 0u;
  {
    static unsigned char checkpoint[IWPGPE_CHECKPOINT_SIZE];
    size_t written = 0u;
    EXPECT(iwpgpe_save(ctx, checkpoint, sizeof checkpoint, &written) == IWPGPE_OK);
    EXPECT(written == IWPGPE_REACHING_CHECKPOINT_SIZE && written == iwpgpe_checkpoint_size(IWPGPE_TASK_REACHING));
    checkpoint[40] ^= 1u;
    EXPECT(iwpgpe_load(ctx, checkpoint, written) == IWPGPE_CORRUPT_DATA);
    checkpoint[40] ^= 1u;
    EXPECT(iwpgpe_load(ctx, checkpoint, written) == IWPGPE_OK);
    discarded_after_load = iwpgpe_discarded_rollouts(ctx);
    EXPECT(discarded_after_load <= 1u);
    plant_input(&p, 0, &in); /* loading disarmed it: enable off, then on */
    iwpgpe_tick(ctx, &in, &out);
    plant_step(&p, out.torque_Nm);
  }

  /* Run into a rollout, then a NaN. */
  do {
    plant_input(&p, 1, &in);
    iwpgpe_tick(ctx, &in, &out);
    plant_step(&p, out.torque_Nm);
  } while (!(out.phase == IWPGPE_PHASE_ROLLOUT && out.rollout_tick == 10u));
  plant_input(&p, 1, &in);
  in.position_rad[3] = NAN;
  iwpgpe_tick(ctx, &in, &out);
  EXPECT(out.phase == IWPGPE_PHASE_FAULT);
  EXPECT(out.fault_reason == IWPGPE_NON_FINITE_INPUT);
  EXPECT(iwpgpe_discarded_rollouts(ctx) == discarded_after_load + 1u);
  for (j = 0; j < IWPGPE_JOINTS; ++j) EXPECT(out.torque_Nm[j] == 0.0);
  plant_step(&p, out.torque_Nm);
  plant_input(&p, 1, &in);
  iwpgpe_tick(ctx, &in, &out);
  EXPECT(out.phase == IWPGPE_PHASE_FAULT); /* latched */
  plant_step(&p, out.torque_Nm);
  plant_input(&p, 0, &in);
  iwpgpe_tick(ctx, &in, &out);
  EXPECT(out.status == IWPGPE_DISABLED);
  plant_step(&p, out.torque_Nm);
  plant_input(&p, 1, &in);
  iwpgpe_tick(ctx, &in, &out);
  EXPECT(out.phase == IWPGPE_PHASE_HOMING);
  plant_step(&p, out.torque_Nm);

  /* Stale input: the same sample twice. */
  plant_input(&p, 1, &in);
  iwpgpe_tick(ctx, &in, &out);
  iwpgpe_tick(ctx, &in, &out);
  EXPECT(out.phase == IWPGPE_PHASE_FAULT && out.fault_reason == IWPGPE_STALE_INPUT);
  EXPECT(iwpgpe_status_count(ctx, IWPGPE_STALE_INPUT) == 1u);

  /* No sample this period: a counted fault with zero torque. */
  for (j = 0; j < IWPGPE_JOINTS; ++j) out.torque_Nm[j] = 123.0f;
  iwpgpe_tick(ctx, NULL, &out);
  EXPECT(out.phase == IWPGPE_PHASE_FAULT && out.status == IWPGPE_NON_FINITE_INPUT);
  for (j = 0; j < IWPGPE_JOINTS; ++j) EXPECT(out.torque_Nm[j] == 0.0f);
  EXPECT(iwpgpe_status_count(ctx, IWPGPE_NON_FINITE_INPUT) >= 2u);

  /* A zeroed context is refused by every entry point, without a crash. */
  {
    static iwpgpe_storage zeroed;
    iwpgpe_context* bogus = (iwpgpe_context*)(void*)&zeroed;
    iwpgpe_tick(bogus, &in, &out);
    EXPECT(out.phase == IWPGPE_PHASE_FAULT && out.status == IWPGPE_INVALID_CONFIG);
    for (j = 0; j < IWPGPE_JOINTS; ++j) EXPECT(out.torque_Nm[j] == 0.0f);
    EXPECT(iwpgpe_mean(bogus, theta, IWPGPE_MAX_PARAMS) == 0u);
    EXPECT(iwpgpe_request_learning(bogus) == IWPGPE_INVALID_CONFIG);
    EXPECT(iwpgpe_request_learning(NULL) == IWPGPE_INVALID_CONFIG);
  }

  EXPECT(strcmp(iwpgpe_status_name(IWPGPE_WATCHDOG), "watchdog") == 0);
  EXPECT(strcmp(iwpgpe_status_name(99), "unknown") == 0);
  EXPECT(strcmp(iwpgpe_phase_name(IWPGPE_PHASE_ROLLOUT), "rollout") == 0);

  /* A failed init leaves the live context exactly as it was. */
  {
    static iwpgpe_storage before;
    iwpgpe_config bad;
    iwpgpe_context* other = NULL;
    EXPECT(iwpgpe_default_config(IWPGPE_TASK_REACHING, &bad) == IWPGPE_OK);
    bad.discount = 2.0f;
    memcpy(&before, &storage, sizeof storage);
    EXPECT(iwpgpe_init(&storage, sizeof storage, &bad, &other) == IWPGPE_INVALID_CONFIG);
    EXPECT(other == NULL);
    EXPECT(memcmp(&before, &storage, sizeof storage) == 0);
  }

  /* Cart-pole context in the same storage. */
  EXPECT(iwpgpe_default_config(IWPGPE_TASK_CART_POLE, &cfg) == IWPGPE_OK);
  EXPECT(iwpgpe_init(&storage, sizeof storage, &cfg, &ctx) == IWPGPE_OK);
  EXPECT(iwpgpe_mean(ctx, theta, IWPGPE_MAX_PARAMS) == 75u);

  /* Per-task storage: a reaching context fits the smaller reaching storage;
   * a cart-pole one is refused there, with the storage left as it was, and
   * one byte less than a task's size is refused too. */
  {
    static iwpgpe_reaching_storage small;
    static iwpgpe_reaching_storage small_before;
    iwpgpe_context* r = NULL;
    EXPECT(sizeof small >= IWPGPE_REACHING_CONTEXT_SIZE && sizeof small < sizeof storage);
    EXPECT(iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg) == IWPGPE_OK);
    EXPECT(iwpgpe_init(&small, IWPGPE_REACHING_CONTEXT_SIZE - 1u, &cfg, &r) == IWPGPE_INVALID_CONFIG && r == NULL);
    EXPECT(iwpgpe_init(&small, sizeof small, &cfg, &r) == IWPGPE_OK && r != NULL);
    EXPECT(iwpgpe_mean(r, theta, IWPGPE_MAX_PARAMS) == 55u);
    memcpy(&small_before, &small, sizeof small);
    EXPECT(iwpgpe_default_config(IWPGPE_TASK_CART_POLE, &cfg) == IWPGPE_OK);
    r = NULL;
    EXPECT(iwpgpe_init(&small, sizeof small, &cfg, &r) == IWPGPE_INVALID_CONFIG && r == NULL);
    EXPECT(memcmp(&small_before, &small, sizeof small) == 0);
    EXPECT(iwpgpe_init(&storage, IWPGPE_CART_POLE_CONTEXT_SIZE - 1u, &cfg, &r) == IWPGPE_INVALID_CONFIG);
  }

  if (failures != 0) {
    fprintf(stderr, "%d failure(s)\n", failures);
    return 1;
  }
  printf("c abi: all checks passed\n");
  return 0;
}
