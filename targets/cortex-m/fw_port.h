/* fw_port.h — what the firmware mains need from the board (C99).
 *
 * Two implementations: semihost.c (the mps2 boards under QEMU: semihosting
 * output and exit status, SysTick as the cost counter) and host_port.c (the
 * same mains built as host programs: stdout, exit(), no counter).
 * None allocates or blocks. */
#ifndef IWPGPE_FW_PORT_H
#define IWPGPE_FW_PORT_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Writes the NUL-terminated text (semihosting SYS_WRITE0 / stdout). */
void fw_puts(const char* text);
/** Ends the program with `code` (0 = success); never returns
 *  (semihosting SYS_EXIT_EXTENDED, ADP_Stopped_ApplicationExit). */
void fw_exit(int code);
/** A free-running up-counter for cost measurement, modulo 2^24: SysTick on
 *  the processor clock on target (instructions only under QEMU -icount, see
 *  README.md); always 0 on the host (use callgrind there). */
uint32_t fw_counter(void);
#define FW_COUNTER_MASK 0xFFFFFFu
/** fw_counter() counts across a call of a function of 1024 NOPs (and its
 *  call/return): the counts-per-instruction scale under -icount; 0 on the host. */
uint32_t fw_calibrate(void);
/** Peak stack use in bytes since reset (painted stack); 0 on the host. */
uint32_t fw_stack_peak(void);

/** The program's command line (semihosting SYS_GET_CMDLINE: QEMU's
 *  -semihosting-config arg=...), NUL-terminated in buf; "" when there is
 *  none (the host twins). */
void fw_cmdline(char* buf, uint32_t size);
/** Reads up to `size` bytes of the host file `path` into buf (semihosting
 *  SYS_OPEN/SYS_READ): the bytes read, or -1 when it cannot be opened. */
int32_t fw_file_read(const char* path, void* buf, uint32_t size);
/** Writes `size` bytes to the host file `path` (created or truncated):
 *  0, or -1 on failure. */
int32_t fw_file_write(const char* path, const void* buf, uint32_t size);

/* ---- text formatting into fw_puts (no stdio in the image) ---- */
void fw_put_u32(uint32_t value);
void fw_put_u64(uint64_t value); /* all 64 bits (newlib-nano's printf lacks %llu) */
void fw_put_i32(int32_t value);
void fw_put_hex32(uint32_t value);
/** value with `decimals` (0..9) digits after the point, rounded; "nan"/"inf". */
void fw_put_fixed(float value, int decimals);

#ifdef __cplusplus
}
#endif

#endif /* IWPGPE_FW_PORT_H */
