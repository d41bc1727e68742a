/* reaching_main.c — firmware main: the tick controller, through the C ABI
 * only (iwpgpe_c/iwpgpe.h), learns the paper's reaching task against the
 * simulated arm (sim_arm.h) running on the same core (C99).
 *
 * Like targets/host-sim: controller limits = the arm's joint range less
 * 0.02 rad, 0.8 x its speed limit, its torque limit; a fault other than the
 * start-up "disabled" is re-armed (enable off for one tick, then on); the
 * arm is put back at rest in the start posture after every trial. The
 * learning curve is the mean policy's return before the first update and
 * after each of FW_UPDATES updates, one CSV row each:
 *   curve,<update>,<learning trials>,<mean-policy return>,<its float bits>
 * then the cost figures (cost,... rows; see README.md), and the exit
 * status is 0 iff the last return beats the first (1 if not, 2 on error).
 * Build-time choices: FW_UPDATES (3), FW_SEED (1; any 64-bit value, printed
 * whole in the "# reaching" header line), FW_PRESET_PAPER (0: the
 * library default learner; 1: iwpgpe_paper_config), FW_CALIBRATION (0; 1:
 * also the cost of 1024 NOPs, the bench image's -icount calibration). */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "fw_port.h"
#include "iwpgpe_c/iwpgpe.h"
#include "sim_arm.h"

#ifndef FW_UPDATES
#define FW_UPDATES 3
#endif
#ifndef FW_SEED
#define FW_SEED 1
#endif
#ifndef FW_PRESET_PAPER
#define FW_PRESET_PAPER 0
#endif
#ifndef FW_CALIBRATION
#define FW_CALIBRATION 0
#endif
#define FW_MAX_TICKS_PER_TRIAL 20000u

static iwpgpe_reaching_storage g_storage; /* reaching only: IWPGPE_REACHING_CONTEXT_SIZE, not the cart-pole-sized iwpgpe_storage */

/* Cost of iwpgpe_tick by the phase it ran in: calls, total and max counts. */
typedef struct phase_cost {
  uint32_t calls;
  uint32_t max;
  uint64_t total;
} phase_cost;

typedef struct runner {
  iwpgpe_context* ctx;
  iwpgpe_input in;
  iwpgpe_output out;
  uint32_t rollout_ticks;
  double period_s;
  int enable;
  uint32_t faults;
  phase_cost cost[IWPGPE_PHASE_COUNT + 1]; /* the last: a rollout's first tick (it draws theta) */
  /* Whole updates: the sum of one update's consecutive kUpdate ticks (its
   * slices); `whole` counts the finished ones, `open_counts` the one under way. */
  phase_cost whole;
  uint32_t open_counts;
  uint32_t last_whole;
  /* The same over the updates at a full window (the steady state): update k
   * counts when k >= steady_from = ceil(N' / N), the first whose window holds
   * N' rollouts (16 for the default's N 2, N' 32). */
  phase_cost steady;
  uint32_t steady_from;
} runner;

/* Where targets/cortex-m/profile.py finds what it reads in the image —
 * runner r's output and cost rows, the output's phase, t and update count —
 * as the compiler laid them out, so that a layout change cannot leave the
 * tool reading the wrong words: it refuses an image without this table, of
 * another FW_LAYOUT_VERSION, or whose runner size differs from its symbol's.
 * 16 words of .rodata; main() reads a word of it (volatile), which keeps it
 * through LTO and --gc-sections on every target. */
#define FW_LAYOUT_MAGIC 0x4C505749u /* "IWPL" */
#define FW_LAYOUT_VERSION 1u
typedef struct fw_layout {
  uint32_t magic, version, words;
  uint32_t runner_size, out_in_runner, cost_in_runner, cost_rows;
  uint32_t phase_cost_size, calls_in_cost, max_in_cost, total_in_cost;
  uint32_t output_size, phase_in_output, rollout_tick_in_output, updates_in_output;
  uint32_t phase_count;
} fw_layout;
extern const fw_layout fw_profile_layout;
const fw_layout fw_profile_layout = {
    FW_LAYOUT_MAGIC, FW_LAYOUT_VERSION, (uint32_t)(sizeof(fw_layout) / 4u),
    (uint32_t)sizeof(runner), (uint32_t)offsetof(runner, out), (uint32_t)offsetof(runner, cost),
    (uint32_t)(sizeof(((runner*)0)->cost) / sizeof(phase_cost)),
    (uint32_t)sizeof(phase_cost), (uint32_t)offsetof(phase_cost, calls), (uint32_t)offsetof(phase_cost, max),
    (uint32_t)offsetof(phase_cost, total),
    (uint32_t)sizeof(iwpgpe_output), (uint32_t)offsetof(iwpgpe_output, phase),
    (uint32_t)offsetof(iwpgpe_output, rollout_tick), (uint32_t)offsetof(iwpgpe_output, updates),
    (uint32_t)IWPGPE_PHASE_COUNT};

/* The tick as firmware calls it; its own function so that callgrind on the
 * host build gives the same per-call figure (README.md). */
__attribute__((noinline)) void fw_controller_tick(iwpgpe_context* ctx, const iwpgpe_input* in,
                                                  iwpgpe_output* out);
__attribute__((noinline)) void fw_controller_tick(iwpgpe_context* ctx, const iwpgpe_input* in,
                                                  iwpgpe_output* out) {
  iwpgpe_tick(ctx, in, out);
}

static void tick(runner* r) {
  uint32_t t0, dt;
  phase_cost* c;
  r->in.timestamp_s = (double)r->in.sequence * r->period_s;
  sim_arm_read(r->in.position_rad, r->in.velocity_rad_s, r->in.measurement);
  r->in.measurement[3] = 0.0f;
  r->in.enable = r->enable;
  t0 = fw_counter();
  fw_controller_tick(r->ctx, &r->in, &r->out);
  dt = (fw_counter() - t0) & FW_COUNTER_MASK;
  ++r->in.sequence;
  if (r->out.phase == IWPGPE_PHASE_UPDATE) {
    r->open_counts += dt;
  } else if (r->open_counts > 0u) {  /* the update's slices are over */
    ++r->whole.calls;
    r->whole.total += r->open_counts;
    if (r->open_counts > r->whole.max) { r->whole.max = r->open_counts; }
    r->last_whole = r->open_counts;
    if (r->whole.calls >= r->steady_from) {
      ++r->steady.calls;
      r->steady.total += r->open_counts;
      if (r->open_counts > r->steady.max) { r->steady.max = r->open_counts; }
    }
    r->open_counts = 0u;
  }
  if (r->out.phase >= 0 && r->out.phase < IWPGPE_PHASE_COUNT) {
    const int first = r->out.phase == IWPGPE_PHASE_ROLLOUT && r->out.rollout_tick == 0u;
    c = &r->cost[first ? IWPGPE_PHASE_COUNT : r->out.phase];
    ++c->calls;
    c->total += dt;
    if (dt > c->max) { c->max = dt; }
  }
  (void)sim_arm_step(r->out.torque_Nm);
  r->enable = !(r->out.phase == IWPGPE_PHASE_FAULT && r->enable && r->out.fault_reason != IWPGPE_DISABLED);
  if (!r->enable) { ++r->faults; }
}

/* Ticks until a trial has been recorded; 0 if it did not end in time. */
static int run_trial(runner* r, const float start[IWPGPE_JOINTS]) {
  const uint32_t done = r->out.rollouts_completed;
  uint32_t i;
  int completed = 0;
  for (i = 0; i < FW_MAX_TICKS_PER_TRIAL && !completed; ++i) {
    tick(r);
    completed = r->out.phase == IWPGPE_PHASE_RECORD && r->out.rollouts_completed > done;
  }
  (void)sim_arm_reset(start);
  return completed;
}

static void put_curve_row(uint32_t update, uint32_t trials, float value) {
  uint32_t bits;
  memcpy(&bits, &value, sizeof bits);
  fw_puts("curve,");
  fw_put_u32(update);
  fw_puts(",");
  fw_put_u32(trials);
  fw_puts(",");
  fw_put_fixed(value, 6);
  fw_puts(",");
  fw_put_hex32(bits);
  fw_puts("\n");
}

static void put_cost_row(const char* name, const phase_cost* c) {
  fw_puts("cost,");
  fw_puts(name);
  fw_puts(",");
  fw_put_u32(c->calls);
  fw_puts(",");
  fw_put_u32(c->calls > 0u ? (uint32_t)(c->total / c->calls) : 0u);
  fw_puts(",");
  fw_put_u32(c->max);
  fw_puts("\n");
}

static int fail(const char* what) {
  fw_puts("error: ");
  fw_puts(what);
  fw_puts("\n");
  return 2;
}

int main(void) {
  static runner r;
  iwpgpe_config cfg;
  float pmin[IWPGPE_JOINTS], pmax[IWPGPE_JOINTS], vmax[IWPGPE_JOINTS], tmax[IWPGPE_JOINTS];
  float first = 0.0f, last = 0.0f;
  uint32_t k, trials = 0u, attempts, j;
  int status;

  (void)*(const volatile uint32_t*)&fw_profile_layout.magic; /* keeps the table in the image */
  status = FW_PRESET_PAPER ? iwpgpe_paper_config(IWPGPE_TASK_REACHING, &cfg)
                           : iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg);
  if (status != IWPGPE_OK) { return fail("config"); }
  if (sim_arm_limits(pmin, pmax, vmax, tmax) != 0) { return fail("sim arm not constructed"); }
  for (j = 0; j < IWPGPE_JOINTS; ++j) {
    cfg.position_min_rad[j] = pmin[j] + 0.02f;
    cfg.position_max_rad[j] = pmax[j] - 0.02f;
    cfg.velocity_max_rad_s[j] = 0.8f * vmax[j];
    cfg.torque_max_Nm[j] = tmax[j];
  }
  cfg.seed = FW_SEED;
  status = iwpgpe_init(&g_storage, sizeof g_storage, &cfg, &r.ctx);
  if (status != IWPGPE_OK) { return fail(iwpgpe_status_name(status)); }
  if (sim_arm_reset(cfg.start_posture_rad) != 0) { return fail("start posture"); }
  r.rollout_ticks = cfg.rollout_ticks;
  r.period_s = (double)cfg.period_s;
  r.steady_from = (cfg.reuse_window + cfg.samples_per_update - 1u) / cfg.samples_per_update;
  r.enable = 1;

  fw_puts(FW_PRESET_PAPER ? "# reaching, paper preset" : "# reaching, default learner");
  fw_puts(", seed ");
  fw_put_u64(cfg.seed);
  fw_puts(", N ");
  fw_put_u32(cfg.samples_per_update);
  fw_puts(", N' ");
  fw_put_u32(cfg.reuse_window);
  fw_puts(", context ");
  fw_put_u32((uint32_t)sizeof g_storage);
  fw_puts(" bytes\n");
  for (k = 0; k <= FW_UPDATES; ++k) {
    const uint32_t updates = r.out.updates;
    for (attempts = 0; k > 0 && r.out.updates == updates && attempts < 2u * cfg.samples_per_update + 10u;
         ++attempts) {
      if (!run_trial(&r, cfg.start_posture_rad)) { return fail("trial did not end"); }
      ++trials;
      tick(&r); /* the update tick when one is due, else the first homing tick */
    }
    if (k > 0 && r.out.updates == updates) { return fail("no update"); }
    (void)iwpgpe_request_evaluation_of_mean(r.ctx);
    if (!run_trial(&r, cfg.start_posture_rad)) { return fail("evaluation did not end"); }
    (void)iwpgpe_request_learning(r.ctx);
    last = iwpgpe_last_return(r.ctx);
    if (k == 0) { first = last; }
    put_curve_row(k, trials, last);
  }
  fw_puts("# cost,phase,calls,mean_counts,max_counts (instructions only under -icount)\n");
  for (j = 0; j < IWPGPE_PHASE_COUNT; ++j) { put_cost_row(iwpgpe_phase_name((int)j), &r.cost[j]); }
  put_cost_row("rollout_first_tick", &r.cost[IWPGPE_PHASE_COUNT]);
  /* Not a tick: the sum of an update's slices (updates, mean, max, the last one). */
  fw_puts("# whole_update,updates,mean_counts,max_counts,last_counts\nwhole_update,");
  fw_put_u32(r.whole.calls);
  fw_puts(",");
  fw_put_u32(r.whole.calls > 0u ? (uint32_t)(r.whole.total / r.whole.calls) : 0u);
  fw_puts(",");
  fw_put_u32(r.whole.max);
  fw_puts(",");
  fw_put_u32(r.last_whole);
  fw_puts("\n");
  /* Not a tick either: a whole update at a full window (sum of its slices),
   * updates steady_from..FW_UPDATES; 0,0,0 in an image too short to get there.
   * check_cost.cmake holds it to its baseline row, outside the tick budget. */
  put_cost_row("update_whole", &r.steady);
#if FW_CALIBRATION
  fw_puts("cost,calibration_1024_nops,1,");
  fw_put_u32(fw_calibrate());
  fw_puts(",0\n");
#endif
  fw_puts("stack_peak_bytes,");
  fw_put_u32(fw_stack_peak());
  fw_puts("\nfaults,");
  fw_put_u32(r.faults);
  fw_puts("\nresult,");
  fw_puts(last > first ? "improved" : "not improved");
  fw_puts("\n");
  return last > first ? 0 : 1;
}
