/* host_port.c — fw_port.h for the host twins of the firmware mains: the
 * same main built as a host program against the host's float C ABI, for
 * the host-vs-target comparison and callgrind (C99). */
#include <stdio.h>
#include <stdlib.h>

#include "fw_port.h"

void fw_puts(const char* text) { (void)fputs(text, stdout); }

void fw_exit(int code) {
  (void)fflush(stdout);
  exit(code);
}

uint32_t fw_counter(void) { return 0u; }

uint32_t fw_stack_peak(void) { return 0u; }

uint32_t fw_calibrate(void) { return 0u; }

void fw_cmdline(char* buf, uint32_t size) {
  if (size > 0u) { buf[0] = '\0'; }
}

int32_t fw_file_read(const char* path, void* buf, uint32_t size) {
  FILE* f = fopen(path, "rb");
  size_t n;
  if (f == NULL) { return -1; }
  n = fread(buf, 1, size, f);
  (void)fclose(f);
  return (int32_t)n;
}

int32_t fw_file_write(const char* path, const void* buf, uint32_t size) {
  FILE* f = fopen(path, "wb");
  size_t n;
  if (f == NULL) { return -1; }
  n = fwrite(buf, 1, size, f);
  return fclose(f) == 0 && n == size ? 0 : -1;
}
