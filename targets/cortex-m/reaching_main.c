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
 * also the cost of 1024 NOPs, the bench image's -icount calibration),
 * FW_SAVE (0; 1: a checkpoint saved after every update, sliced over the
 * ticks that follow it — see save_piece() and README.md, "Checkpoint save" — and the
 * cost,save row). With FW_SAVE the command line (QEMU: -semihosting-config
 * arg=...) may give updates=<n> (instead of FW_UPDATES) and flash=<host
 * file>: the flash model is read from that file at start, when it exists,
 * the run resuming from its newest checkpoint, and written to it at exit. */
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
#ifndef FW_SAVE
#define FW_SAVE 0
#endif
#if FW_SAVE
#include "fw_store.h"
/* Checkpoint bytes CRC'd per tick by iwpgpe_save_step (~17.6 counts, 11
 * instructions a byte on the M4F: ~36,000 counts a tick). */
#define FW_SAVE_CRC_BYTES 2048u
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
#if FW_SAVE
  /* Checkpoint save: after each update, in the ticks that follow it, one
   * bounded piece of work per tick beside the controller's tick. */
  int save_stage;            /* 0 idle, 1 CRC (iwpgpe_save_step), 2 flash (fw_store_step) */
  uint32_t saved_updates;    /* out.updates the last capture was of */
  iwpgpe_save_job job;
  phase_cost save;           /* per tick of a save: the controller's tick + the save's piece */
  uint32_t saves, save_failures, saves_late, save_ticks_max;
  uint32_t save_ticks;       /* ticks of the save in flight */
  uint32_t worst_tick, worst_piece; /* the worst save tick: the controller's counts and the piece's */
  int worst_phase, worst_stage;     /* its phase and save stage (0 = the capture) */
  uint32_t piece_max[3];            /* the dearest piece of each stage: capture, CRC, store step */
  int save_on;               /* 0 while a resume re-arms */
  uint32_t updates_base;     /* updates before this process (a resume's), out.updates counts the rest */
  uint32_t trials;           /* learning trials so far, the resumed ones included */
#endif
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

#if FW_SAVE
/* The run record: its 60-byte header (the update and trial counts), then
 * the learner's checkpoint. */
static unsigned char g_blob[FW_RUN_HEADER_BYTES + IWPGPE_REACHING_CHECKPOINT_SIZE];

/* One tick's piece of the checkpoint save; returns its counts.
 * Stage 0 -> 1 (the capture): once an update has ended (out.updates moved
 * on, the phase past the update), iwpgpe_save_begin writes the checkpoint
 * but its CRC into g_blob behind the run record's header (written too) —
 * the learner's state at that tick, the snapshot:
 * the learner runs on afterwards (homing, the evaluation trial, the next
 * rollouts) without touching it. Stage 1: FW_SAVE_CRC_BYTES of its CRC a
 * tick, the last piece writing it (g_blob is then iwpgpe_save's bytes).
 * Stage 2: the two-slot store's sliced save, one step a tick (one flash
 * poll/start, 256 bytes CRC'd and read back). An update that ends while a
 * save is in flight is captured when it is over (counted in saves_late). */
static uint32_t save_piece(runner* r) {
  const uint32_t t0 = fw_counter();
  size_t written = 0;
  int st;
  if (r->save_stage == 0 && r->out.updates != r->saved_updates && r->out.phase != IWPGPE_PHASE_UPDATE) {
    if (r->out.updates != r->saved_updates + 1u && r->saved_updates != 0u) { ++r->saves_late; }
    r->saved_updates = r->out.updates;
    st = iwpgpe_save_begin(r->ctx, g_blob + FW_RUN_HEADER_BYTES, sizeof g_blob - FW_RUN_HEADER_BYTES, &r->job);
    if (st == IWPGPE_OK &&
        fw_run_encode(g_blob, r->updates_base + r->out.updates, r->trials, IWPGPE_REACHING_CHECKPOINT_SIZE) != 0) {
      st = IWPGPE_INVALID_CONFIG;
    }
    if (st == IWPGPE_OK) {
      r->save_stage = 1;
      r->save_ticks = 0u;
    } else {
      ++r->save_failures;
    }
  } else if (r->save_stage == 1) {
    (void)iwpgpe_save_step(&r->job, FW_SAVE_CRC_BYTES, &written);
    if (written > 0u) {
      if (fw_store_begin_save(g_blob, FW_RUN_HEADER_BYTES + written) == IWPGPE_OK) {
        r->save_stage = 2;
      } else {
        r->save_stage = 0;
        ++r->save_failures;
      }
    }
  } else if (r->save_stage == 2) {
    st = fw_store_step();
    if (st != 0) {
      r->save_stage = 0;
      if (st > 0) { ++r->saves; } else { ++r->save_failures; }
    }
  } else {
    return 0u;
  }
  return (fw_counter() - t0) & FW_COUNTER_MASK;
}
#endif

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
#if FW_SAVE
  if (r->save_on) {
    const int stage = r->save_stage;
    const uint32_t piece = save_piece(r);
    if ((stage != 0 || r->save_stage != 0) && piece > r->piece_max[stage]) { r->piece_max[stage] = piece; }
    if (stage != 0 || r->save_stage != 0) { /* a tick of a save: its capture, CRC, flash step or end */
      const uint32_t whole = dt + piece;
      ++r->save.calls;
      r->save.total += whole;
      if (whole > r->save.max) {
        r->save.max = whole;
        r->worst_tick = dt;
        r->worst_piece = piece;
        r->worst_phase = r->out.phase;
        r->worst_stage = stage;
      }
      if (++r->save_ticks > r->save_ticks_max) { r->save_ticks_max = r->save_ticks; }
    }
  }
#endif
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
  uint32_t k0 = 0u, goal = FW_UPDATES;
  int status;
#if FW_SAVE
  static char cmd[256];
  const char* flash_path = NULL;
  int resumed = 0;
#endif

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
#if FW_SAVE
  /* The command line: updates=<n>, flash=<host file> (space-separated). */
  fw_cmdline(cmd, sizeof cmd);
  for (j = 0; cmd[j] != '\0'; ++j) {
    if ((j == 0u || cmd[j - 1u] == ' ') && strncmp(&cmd[j], "updates=", 8) == 0) {
      goal = 0u;
      for (j += 8u; cmd[j] >= '0' && cmd[j] <= '9'; ++j) { goal = goal * 10u + (uint32_t)(cmd[j] - '0'); }
      if (cmd[j] == '\0') { break; }
    } else if ((j == 0u || cmd[j - 1u] == ' ') && strncmp(&cmd[j], "flash=", 6) == 0) {
      flash_path = &cmd[j + 6u];
      while (cmd[j] != '\0' && cmd[j] != ' ') { ++j; }
      if (cmd[j] == '\0') { break; }
      cmd[j] = '\0'; /* ends the path */
    }
  }
  if (flash_path != NULL) {
    size_t bytes = 0;
    unsigned char* image = fw_store_image(&bytes);
    const int32_t got = fw_file_read(flash_path, image, (uint32_t)bytes);
    if (got >= 0 && (size_t)got != bytes) { return fail("flash file of another size"); }
    resumed = got >= 0;
  }
  {
    /* Boot: the newest checkpoint, if any (this also tells the store where
     * it is, so the first save does not scan). */
    size_t size = 0, offset = 0, learner = 0;
    status = fw_store_load(g_blob, sizeof g_blob, &size);
    if (status == IWPGPE_OK) {
      if (fw_run_decode(g_blob, size, &k0, &trials, &offset, &learner) != 0) { return fail("not a run record"); }
      status = iwpgpe_load(r.ctx, g_blob + offset, learner);
      if (status != IWPGPE_OK) { return fail(iwpgpe_status_name(status)); }
      /* Loading disarms: one tick with enable off, then on; the arm back at
       * rest in the start posture, as after every trial. */
      r.enable = 0;
      tick(&r);
      r.enable = 1;
      (void)sim_arm_reset(cfg.start_posture_rad);
      r.updates_base = k0;
      r.trials = trials;
      r.saved_updates = r.out.updates;
    } else if (resumed || status != IWPGPE_NO_DATA) {
      return fail("the flash holds no checkpoint to resume from");
    }
    resumed = status == IWPGPE_OK;
    r.save_on = 1;
  }
#endif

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
#if FW_SAVE
  if (resumed) {
    fw_puts("# resumed from the checkpoint of update ");
    fw_put_u32(k0);
    fw_puts("\n");
  }
#endif
  for (k = k0; k <= goal; ++k) {
    const uint32_t updates = r.out.updates;
    for (attempts = 0; k > k0 && r.out.updates == updates && attempts < 2u * cfg.samples_per_update + 10u;
         ++attempts) {
      if (!run_trial(&r, cfg.start_posture_rad)) { return fail("trial did not end"); }
      ++trials;
#if FW_SAVE
      r.trials = trials;
#endif
      tick(&r); /* the update tick when one is due, else the first homing tick */
    }
    if (k > k0 && r.out.updates == updates) { return fail("no update"); }
    (void)iwpgpe_request_evaluation_of_mean(r.ctx);
    if (!run_trial(&r, cfg.start_posture_rad)) { return fail("evaluation did not end"); }
    (void)iwpgpe_request_learning(r.ctx);
    last = iwpgpe_last_return(r.ctx);
    if (k == k0) { first = last; }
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
#if FW_SAVE
  {
    /* The save of the last update ends here if the evaluation trial did
     * not outlast it (pieces without a controller tick; not in cost,save). */
    uint32_t drain = 0u;
    while (r.save_stage != 0 && drain < 100000u) {
      (void)save_piece(&r);
      ++drain;
    }
    /* A tick of a save: the controller's tick plus the save's piece (the
     * capture, a CRC piece or a store step); saves, mean, max counts. */
    fw_puts("# cost,save,saves,mean_counts,max_counts (per tick of a save)\ncost,save,");
    fw_put_u32(r.saves);
    fw_puts(",");
    fw_put_u32(r.save.calls > 0u ? (uint32_t)(r.save.total / r.save.calls) : 0u);
    fw_puts(",");
    fw_put_u32(r.save.max);
    fw_puts("\n# save,ticks,max_ticks_per_save,failures,late,drained,checkpoint_bytes,crc_bytes_per_tick,"
            "erase_ticks,program_ticks,worst_controller_counts,worst_piece_counts,worst_phase,worst_stage,"
            "max_capture_counts,max_crc_piece_counts,max_store_step_counts\nsave,");
    fw_put_u32(r.save.calls);
    fw_puts(",");
    fw_put_u32(r.save_ticks_max);
    fw_puts(",");
    fw_put_u32(r.save_failures);
    fw_puts(",");
    fw_put_u32(r.saves_late);
    fw_puts(",");
    fw_put_u32(drain);
    fw_puts(",");
    fw_put_u32((uint32_t)sizeof g_blob);
    fw_puts(",");
    fw_put_u32(FW_SAVE_CRC_BYTES);
    fw_puts(",");
    fw_put_u32(FW_FLASH_ERASE_TICKS);
    fw_puts(",");
    fw_put_u32(FW_FLASH_PROGRAM_TICKS);
    fw_puts(",");
    fw_put_u32(r.worst_tick);
    fw_puts(",");
    fw_put_u32(r.worst_piece);
    fw_puts(",");
    fw_puts(iwpgpe_phase_name(r.worst_phase));
    fw_puts(",");
    fw_put_u32((uint32_t)r.worst_stage);
    for (j = 0; j < 3u; ++j) {
      fw_puts(",");
      fw_put_u32(r.piece_max[j]);
    }
    fw_puts("\n");
    if (r.save_stage != 0 || r.save_failures > 0u) { return fail("checkpoint save"); }
    if (flash_path != NULL) {
      size_t bytes = 0;
      const unsigned char* image = fw_store_image(&bytes);
      if (fw_file_write(flash_path, image, (uint32_t)bytes) != 0) { return fail("flash file not written"); }
    }
  }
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
