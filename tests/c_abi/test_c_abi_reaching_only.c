/* The reaching-only C ABI archive (iwpgpe::c_reaching), from C99: the same
 * header, reaching works, every cart-pole request is refused with
 * IWPGPE_UNSUPPORTED (checkpoint size 0) and leaves its outputs and the
 * storage untouched. Exit code 0 on success. */
#include <stdio.h>
#include <string.h>

#include "iwpgpe_c/iwpgpe.h"

#include "c_expect.h"

static iwpgpe_storage storage;

int main(void) {
  iwpgpe_config reaching, cart, untouched;
  iwpgpe_context* ctx = NULL;
  iwpgpe_context* cart_ctx = NULL;
  iwpgpe_input in;
  iwpgpe_output out;
  static unsigned char before[sizeof storage];
  static unsigned char checkpoint[IWPGPE_REACHING_CHECKPOINT_SIZE];
  iwpgpe_real theta[IWPGPE_REACHING_PARAMS];
  size_t written = 0;
  int j;

  EXPECT(iwpgpe_default_config(IWPGPE_TASK_REACHING, &reaching) == IWPGPE_OK);
  memset(&cart, 0x5A, sizeof cart);
  memcpy(&untouched, &cart, sizeof cart);
  EXPECT(iwpgpe_default_config(IWPGPE_TASK_CART_POLE, &cart) == IWPGPE_UNSUPPORTED);
  EXPECT(iwpgpe_paper_config(IWPGPE_TASK_CART_POLE, &cart) == IWPGPE_UNSUPPORTED);
  EXPECT(memcmp(&cart, &untouched, sizeof cart) == 0);
  EXPECT(iwpgpe_checkpoint_size(IWPGPE_TASK_CART_POLE) == 0u);
  EXPECT(iwpgpe_checkpoint_size(IWPGPE_TASK_REACHING) == IWPGPE_REACHING_CHECKPOINT_SIZE);

  /* A cart-pole init (a reaching config relabelled) is refused before the storage is touched. */
  memcpy(&cart, &reaching, sizeof cart);
  cart.task = IWPGPE_TASK_CART_POLE;
  memset(&storage, 0xA5, sizeof storage);
  memcpy(before, &storage, sizeof storage);
  EXPECT(iwpgpe_init(&storage, sizeof storage, &cart, &cart_ctx) == IWPGPE_UNSUPPORTED);
  EXPECT(cart_ctx == NULL);
  EXPECT(memcmp(before, &storage, sizeof storage) == 0);

  /* Reaching runs as with the full archive. */
  EXPECT(iwpgpe_init(&storage, sizeof storage, &reaching, &ctx) == IWPGPE_OK);
  memset(&in, 0, sizeof in);
  in.enable = 1;
  for (j = 0; j < 50; ++j) {
    in.sequence = (uint32_t)j;
    in.timestamp_s = 0.001 * (double)j;
    iwpgpe_tick(ctx, &in, &out);
  }
  EXPECT(out.phase >= 0 && out.phase < IWPGPE_PHASE_COUNT);
  EXPECT(iwpgpe_mean(ctx, theta, IWPGPE_REACHING_PARAMS) == (size_t)IWPGPE_REACHING_PARAMS);
  EXPECT(iwpgpe_save(ctx, checkpoint, sizeof checkpoint, &written) == IWPGPE_OK);
  EXPECT(written == IWPGPE_REACHING_CHECKPOINT_SIZE);
  if (failures != 0) {
    fprintf(stderr, "test_c_abi_reaching_only: %d failures\n", failures);
    return 1;
  }
  printf("test_c_abi_reaching_only: ok\n");
  return 0;
}
