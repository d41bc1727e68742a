/* fw_format.c — decimal/hex formatting over fw_puts, no stdio (C99). */
#include <string.h>

#include "fw_port.h"

void fw_put_u64(uint64_t value) {
  char buf[21];
  int i = 20;
  buf[i] = '\0';
  do {
    buf[--i] = (char)('0' + (int)(value % 10u));
    value /= 10u;
  } while (value != 0u);
  fw_puts(&buf[i]);
}

void fw_put_u32(uint32_t value) { fw_put_u64(value); }

void fw_put_i32(int32_t value) {
  if (value < 0) {
    fw_puts("-");
    fw_put_u32(0u - (uint32_t)value);
  } else {
    fw_put_u32((uint32_t)value);
  }
}

void fw_put_hex32(uint32_t value) {
  static const char digits[] = "0123456789abcdef";
  char buf[11];
  int i;
  buf[0] = '0';
  buf[1] = 'x';
  for (i = 0; i < 8; ++i) { buf[2 + i] = digits[(value >> (28 - 4 * i)) & 0xFu]; }
  buf[10] = '\0';
  fw_puts(buf);
}

void fw_put_fixed(float value, int decimals) {
  /* Exact in double: |value| < 2^31 / 10^decimals is printed digit for digit. */
  double x = (double)value;
  uint64_t scale = 1u;
  uint64_t scaled;
  char frac[10];
  int i;
  if (x != x) { fw_puts("nan"); return; }
  if (decimals < 0) { decimals = 0; }
  if (decimals > 9) { decimals = 9; }
  for (i = 0; i < decimals; ++i) { scale *= 10u; }
  if (x < 0) { fw_puts("-"); x = -x; }
  if (x > 2.0e9) { fw_puts("inf"); return; }
  scaled = (uint64_t)(x * (double)scale + 0.5);
  fw_put_u32((uint32_t)(scaled / scale));
  if (decimals == 0) { return; }
  scaled %= scale;
  for (i = decimals - 1; i >= 0; --i) {
    frac[i] = (char)('0' + (int)(scaled % 10u));
    scaled /= 10u;
  }
  frac[decimals] = '\0';
  fw_puts(".");
  fw_puts(frac);
}
