// fw_store.cpp — fw_store.h over iwpgpe::port::TwoSlotStore and RamFlash.
#include "fw_store.h"

#include <cstddef>
#include <cstdint>

#include "iwpgpe/port/ram_flash.hpp"
#include "iwpgpe/port/run_record.hpp"
#include "iwpgpe/port/two_slot_store.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace {

using Flash = iwpgpe::port::RamFlash<4096, 10, 8>;
using Store = iwpgpe::port::TwoSlotStore<4096, 5, 8>;
static_assert(Store::kMaxBlobBytes >= FW_RUN_HEADER_BYTES + IWPGPE_REACHING_CHECKPOINT_SIZE,
              "a slot holds the reaching run record");
static_assert(FW_RUN_HEADER_BYTES == iwpgpe::port::kRunRecordHeaderBytes, "the run record's header");

// The flash model in its own NOLOAD section (mps2-sections.ld): RAM standing
// for the part's flash, counted apart from the image's RAM.
#if defined(__arm__)
__attribute__((section(".fw_flash")))
#endif
Flash g_flash;
Store g_store(g_flash);

struct Latency {
  Latency() noexcept { g_flash.set_latency_polls(FW_FLASH_ERASE_TICKS, FW_FLASH_PROGRAM_TICKS); }
} g_latency;

}  // namespace

extern "C" int fw_store_load(unsigned char* out, size_t capacity, size_t* size) {
  return static_cast<int>(g_store.load(out, capacity, size));
}

extern "C" int fw_store_begin_save(const unsigned char* data, size_t size) {
  return static_cast<int>(g_store.begin_save(data, size));
}

extern "C" int fw_store_step(void) {
  switch (g_store.step()) {
    case iwpgpe::port::SaveStep::kBusy: return 0;
    case iwpgpe::port::SaveStep::kDone: return 1;
    default: return -1;
  }
}

extern "C" int fw_store_status(void) { return static_cast<int>(g_store.save_status()); }

extern "C" int fw_run_encode(unsigned char* out, uint32_t updates, uint32_t trials, size_t learner_bytes) {
  iwpgpe::port::RunRecord r;
  r.task = iwpgpe::port::kRunTaskReaching;
  r.rows = updates;
  r.updates = updates;
  r.trials = trials;
  return iwpgpe::port::encode_run_record_header(r, learner_bytes, out, FW_RUN_HEADER_BYTES) ==
                 iwpgpe::port::RunRecordStatus::kOk
             ? 0
             : -1;
}

extern "C" int fw_run_decode(const unsigned char* data, size_t size, uint32_t* updates, uint32_t* trials,
                             size_t* learner_offset, size_t* learner_bytes) {
  iwpgpe::port::RunRecord r;
  const std::uint8_t* learner = nullptr;
  if (iwpgpe::port::decode_run_record(data, size, iwpgpe::port::kRunTaskReaching, 0U, &r, &learner,
                                      learner_bytes) != iwpgpe::port::RunRecordStatus::kOk) {
    return -1;
  }
  *updates = r.updates;
  *trials = r.trials;
  *learner_offset = static_cast<std::size_t>(learner - data);
  return 0;
}

extern "C" unsigned char* fw_store_image(size_t* size) {
  *size = Flash::kSizeBytes;
  return g_flash.data();
}
