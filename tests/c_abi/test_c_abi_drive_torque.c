/* The drive-torque check through the C ABI, from C99, built twice: against
 * the reaching-only archive (iwpgpe::c_reaching, EXPECT_TORQUE_CHECK=1) and
 * against the build for drives without torque sensors
 * (iwpgpe::c_reaching_no_torque, EXPECT_TORQUE_CHECK=0). A drive whose
 * measured torque is far off its command faults IWPGPE_DRIVE_MISMATCH in
 * the first and goes unread in the second; so does a NaN torque reading its
 * torque_valid bit calls measured (IWPGPE_NON_FINITE_INPUT, or unread).
 * Every other input is a healthy arm resting in the start posture.
 * Exit code 0 on success. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "iwpgpe_c/iwpgpe.h"

#include "c_expect.h"

#ifndef EXPECT_TORQUE_CHECK
#error "EXPECT_TORQUE_CHECK (0 or 1) must be defined"
#endif

static iwpgpe_reaching_storage storage;

/* Ticks from a fresh context, every joint's torque measured: the commanded
 * zero for 20 ticks (the first arms it: homing), then `torque`; returns the
 * first fault reason after the arming tick, IWPGPE_OK if none within
 * `ticks`. */
static int first_fault(const iwpgpe_config* cfg, float torque, int ticks) {
  iwpgpe_context* ctx = NULL;
  iwpgpe_input in;
  iwpgpe_output out;
  int t, j;
  if (iwpgpe_init(&storage, sizeof storage, cfg, &ctx) != IWPGPE_OK) { return -1; }
  memset(&in, 0, sizeof in);
  in.enable = 1;
  for (j = 0; j < IWPGPE_JOINTS; ++j) {
    in.position_rad[j] = cfg->start_posture_rad[j];
    in.torque_Nm[j] = 0.0f;
  }
  in.torque_valid = (1u << IWPGPE_JOINTS) - 1u;
  for (t = 0; t < ticks; ++t) {
    in.sequence = (uint32_t)t;
    in.timestamp_s = 0.001 * (double)t;
    if (t == 20) {
      for (j = 0; j < IWPGPE_JOINTS; ++j) { in.torque_Nm[j] = torque; }
    }
    iwpgpe_tick(ctx, &in, &out);
    if (t > 0 && out.phase == IWPGPE_PHASE_FAULT) { return out.fault_reason; }
  }
  return IWPGPE_OK;
}

int main(void) {
  iwpgpe_config cfg;
  EXPECT(iwpgpe_default_config(IWPGPE_TASK_REACHING, &cfg) == IWPGPE_OK);
  EXPECT(cfg.check_drive_torque == 1);
  /* The arm rests, the drives report the zero they were commanded: no fault either way. */
  EXPECT(first_fault(&cfg, 0.0f, 200) == IWPGPE_OK);
#if EXPECT_TORQUE_CHECK
  EXPECT(first_fault(&cfg, 40.0f, 200) == IWPGPE_DRIVE_MISMATCH);
  EXPECT(first_fault(&cfg, (float)NAN, 200) == IWPGPE_NON_FINITE_INPUT);
#else
  EXPECT(first_fault(&cfg, 40.0f, 200) == IWPGPE_OK);
  EXPECT(first_fault(&cfg, (float)NAN, 200) == IWPGPE_OK);
#endif
  if (failures != 0) {
    fprintf(stderr, "test_c_abi_drive_torque (EXPECT_TORQUE_CHECK=%d): %d failures\n", EXPECT_TORQUE_CHECK, failures);
    return 1;
  }
  printf("test_c_abi_drive_torque (EXPECT_TORQUE_CHECK=%d): ok\n", EXPECT_TORQUE_CHECK);
  return 0;
}
