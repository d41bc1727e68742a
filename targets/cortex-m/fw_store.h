/* fw_store.h — the firmware's checkpoint storage behind a C interface: a
 * two-slot store (port/include/iwpgpe/port/two_slot_store.hpp) on a NOR
 * flash modelled in RAM (RamFlash: 10 sectors of 4 KiB, an 8-byte program
 * unit, STM32L4-like) whose sector erase takes FW_FLASH_ERASE_TICKS polls
 * and a program FW_FLASH_PROGRAM_TICKS — polled once per control tick, so
 * latency in ticks of 1 ms. The flash model is in its own NOLOAD section,
 * .fw_flash (40 KiB of RAM standing for the part's flash; the figures count
 * it apart). One store per program, in static storage; not interrupt-safe.
 * Statuses are IWPGPE_* codes (the library's Status values). No function
 * allocates; only fw_store_load, fw_store_image_* are not bounded per call. */
#ifndef IWPGPE_FW_STORE_H
#define IWPGPE_FW_STORE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#ifndef FW_FLASH_ERASE_TICKS
#define FW_FLASH_ERASE_TICKS 20u /* a 4 KiB sector erase: ~20 ms on an STM32L4 */
#endif
#ifndef FW_FLASH_PROGRAM_TICKS
#define FW_FLASH_PROGRAM_TICKS 1u /* 256 bytes (32 double-words): well under 1 ms */
#endif

/** The newest checkpoint on the flash into out (capacity bytes), its length
 *  in *size: IWPGPE_OK, IWPGPE_NO_DATA, IWPGPE_CORRUPT_DATA, IWPGPE_TRUNCATED,
 *  IWPGPE_STORAGE_ERROR. Boot time only: O(record) reads and CRC. */
int fw_store_load(unsigned char* out, size_t capacity, size_t* size);
/** Starts the sliced save of size bytes at data (unchanged until it ends).
 *  IWPGPE_OK, or why not (nothing started). O(1). */
int fw_store_begin_save(const unsigned char* data, size_t size);
/** One step of the save in flight (at most one flash poll and one start,
 *  256 bytes read back and CRC'd): 0 still busy, 1 committed, -1 failed
 *  (fw_store_status() says why). */
int fw_store_step(void);
int fw_store_status(void);
/** The run record (port/include/iwpgpe/port/run_record.hpp) the firmware
 *  saves: a 60-byte header — where the run stands — before the learner's
 *  checkpoint. fw_run_encode writes the header of (updates, trials) with a
 *  learner of learner_bytes into out[0..59]: 0, or -1. fw_run_decode parses
 *  a record of size bytes: 0 with *updates, *trials and the learner's
 *  offset and length, or -1 (not a reaching run record). O(1). */
#define FW_RUN_HEADER_BYTES 60u
int fw_run_encode(unsigned char* out, uint32_t updates, uint32_t trials, size_t learner_bytes);
int fw_run_decode(const unsigned char* data, size_t size, uint32_t* updates, uint32_t* trials,
                  size_t* learner_offset, size_t* learner_bytes);
/** The whole flash model (for persisting it to a host file), its bytes in *size. */
unsigned char* fw_store_image(size_t* size);

#ifdef __cplusplus
}
#endif

#endif /* IWPGPE_FW_STORE_H */
