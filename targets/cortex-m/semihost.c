/* semihost.c — fw_port.h on an Arm M-profile core under QEMU (C99).
 *
 * Output and exit status go through Arm semihosting (BKPT 0xAB, operation
 * in r0, argument in r1): SYS_WRITE0 (0x04) writes a NUL-terminated string,
 * SYS_EXIT_EXTENDED (0x20) ends the run with {ADP_Stopped_ApplicationExit,
 * code}, which QEMU turns into its own exit status. Run QEMU with
 * -semihosting-config enable=on,target=native; on a board without a
 * debugger attached a BKPT would hard-fault instead.
 * The cost counter is SysTick on the processor clock (24 bits, counting
 * down; fw_counter() returns it as an up-counter). */
#include <stdint.h>

#include "fw_port.h"

enum {
  kSysOpen = 0x01,
  kSysClose = 0x02,
  kSysWrite0 = 0x04,
  kSysWrite = 0x05,
  kSysRead = 0x06,
  kSysGetCmdline = 0x15,
  kSysExitExtended = 0x20,
  kAdpStoppedApplicationExit = 0x20026
};

static uint32_t semihost_call(uint32_t op, const void* arg) {
  register uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void fw_puts(const char* text) { (void)semihost_call(kSysWrite0, text); }

void fw_exit(int code) {
  const uint32_t block[2] = {kAdpStoppedApplicationExit, (uint32_t)code};
  for (;;) { (void)semihost_call(kSysExitExtended, block); }
}

void fw_cmdline(char* buf, uint32_t size) {
  uint32_t block[2];
  block[0] = (uint32_t)(uintptr_t)buf;
  block[1] = size;
  if (size == 0u) { return; }
  buf[0] = '\0';
  if (semihost_call(kSysGetCmdline, block) != 0u) { buf[0] = '\0'; }
}

static int32_t file_open(const char* path, uint32_t mode) {
  uint32_t block[3];
  uint32_t n = 0u;
  while (path[n] != '\0') { ++n; }
  block[0] = (uint32_t)(uintptr_t)path;
  block[1] = mode; /* 1: "rb", 5: "wb" */
  block[2] = n;
  return (int32_t)semihost_call(kSysOpen, block);
}

static uint32_t file_transfer(uint32_t op, int32_t handle, const void* buf, uint32_t size) {
  uint32_t block[3];
  block[0] = (uint32_t)handle;
  block[1] = (uint32_t)(uintptr_t)buf;
  block[2] = size;
  return semihost_call(op, block); /* the bytes NOT transferred */
}

static void file_close(int32_t handle) {
  uint32_t block[1];
  block[0] = (uint32_t)handle;
  (void)semihost_call(kSysClose, block);
}

int32_t fw_file_read(const char* path, void* buf, uint32_t size) {
  const int32_t h = file_open(path, 1u);
  uint32_t left;
  if (h < 0) { return -1; }
  left = file_transfer(kSysRead, h, buf, size);
  file_close(h);
  return left > size ? -1 : (int32_t)(size - left);
}

int32_t fw_file_write(const char* path, const void* buf, uint32_t size) {
  const int32_t h = file_open(path, 5u);
  uint32_t left;
  if (h < 0) { return -1; }
  left = file_transfer(kSysWrite, h, buf, size);
  file_close(h);
  return left == 0u ? 0 : -1;
}

/* SysTick (ARMv7-M B3.3): CSR, RVR, CVR. */
#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)

void fw_counter_init(void); /* startup.c calls it before main */
void fw_counter_init(void) {
  SYST_RVR = FW_COUNTER_MASK;
  SYST_CVR = 0u;
  SYST_CSR = 0x5u; /* ENABLE | CLKSOURCE = processor clock, no interrupt */
}

uint32_t fw_counter(void) { return (FW_COUNTER_MASK - SYST_CVR) & FW_COUNTER_MASK; }

/* 1024 NOPs and a return, alone in their section (no literal pool nearby). */
void fw_nop1024(void);
__asm__(".section .text.fw_nop1024,\"ax\",%progbits\n"
        ".global fw_nop1024\n.type fw_nop1024, %function\n.thumb_func\n"
        "fw_nop1024:\n.rept 1024\nnop\n.endr\nbx lr\n.size fw_nop1024, .-fw_nop1024\n.text\n");

uint32_t fw_calibrate(void) {
  const uint32_t t0 = fw_counter();
  fw_nop1024();
  return (fw_counter() - t0) & FW_COUNTER_MASK;
}

extern uint32_t __stack_limit[];
extern uint32_t __stack_top[];
#define FW_STACK_PAINT 0xC0FFEE5Au

uint32_t fw_stack_peak(void) {
  const uint32_t* p = __stack_limit;
  while (p < __stack_top && *p == FW_STACK_PAINT) { ++p; }
  return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)p);
}
