// tests/port/storage_support.hpp — what the storage tests share: distinct,
// reproducible blobs, the two-slot record format read and written by hand
// from the byte table of two_slot_store.hpp (so the tests pin the format
// down independently of the store's own code), and the names of the stores
// on the RAM flash (a test's `using namespace storage_test;` brings them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "iwpgpe/crc32.hpp"
#include "iwpgpe/port/ram_flash.hpp"
#include "iwpgpe/port/two_slot_store.hpp"
#include "iwpgpe/status.hpp"

namespace storage_test {

using iwpgpe::Status;
using iwpgpe::port::PowerCutDamage;
using iwpgpe::port::RamFlash;
using iwpgpe::port::SaveStep;
using iwpgpe::port::TwoSlotStore;

inline std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}
inline void put32(std::uint8_t* p, std::uint32_t v) {
  for (unsigned i = 0; i < 4U; ++i) { p[i] = static_cast<std::uint8_t>(v >> (8U * i)); }
}

/// Blob `id` of `size` bytes: the id in the first 4 bytes (when they fit),
/// then an xorshift stream seeded by the id and the size.
inline void make_blob(std::uint32_t id, std::uint8_t* out, std::size_t size) {
  std::uint32_t x = (id * 2654435761U) ^ static_cast<std::uint32_t>(size) ^ 0x9E3779B9U;
  if (x == 0U) { x = 1U; }
  for (std::size_t i = 0; i < size; ++i) {
    x ^= x << 13U;
    x ^= x >> 17U;
    x ^= x << 5U;
    out[i] = static_cast<std::uint8_t>(x >> 24U);
  }
  if (size >= 4U) { put32(out, id); }
}

/// The header of a two-slot record as it lies on the flash (byte table).
struct SlotHeader {
  bool erased = true;  // all 20 header bytes 0xFF
  std::uint32_t magic = 0;
  std::uint32_t sequence = 0;
  std::uint32_t length = 0;
  std::uint32_t payload_crc = 0;
  std::uint32_t header_crc = 0;
  bool header_crc_ok = false;
};

inline SlotHeader read_slot_header(const std::uint8_t* image, std::size_t slot_offset) {
  const std::uint8_t* h = image + slot_offset;
  SlotHeader r;
  for (std::size_t i = 0; i < iwpgpe::port::kTwoSlotHeaderBytes; ++i) { r.erased = r.erased && h[i] == 0xFFU; }
  r.magic = le32(h + 0);
  r.sequence = le32(h + 4);
  r.length = le32(h + 8);
  r.payload_crc = le32(h + 12);
  r.header_crc = le32(h + 16);
  r.header_crc_ok = r.header_crc == iwpgpe::crc32(h, 16);
  return r;
}

/// Writes a record straight into a flash image by the byte table (the slot
/// is first set to 0xFF, as an erase would): to plant chosen sequence numbers.
inline void plant_record(std::uint8_t* image, std::size_t slot_offset, std::size_t slot_bytes,
                         std::size_t header_region, std::uint32_t sequence, const std::uint8_t* payload,
                         std::size_t size) {
  std::uint8_t* s = image + slot_offset;
  std::memset(s, 0xFF, slot_bytes);
  put32(s + 0, 0x31535749U);
  put32(s + 4, sequence);
  put32(s + 8, static_cast<std::uint32_t>(size));
  put32(s + 12, iwpgpe::crc32(payload, size));
  put32(s + 16, iwpgpe::crc32(s, 16));
  if (size > 0U) { std::memcpy(s + header_region, payload, size); }
}

/// A sliced save run to its end: begin_save(), then step() until it is not
/// kBusy (at most `max_steps`). Returns kOk when it committed, else what
/// begin_save() or save_status() says; `steps` gets the step() calls made.
template <class Store>
Status sliced_save(Store& s, const std::uint8_t* data, std::size_t size, std::size_t* steps = nullptr,
                   std::size_t max_steps = 100000000U) {
  if (steps != nullptr) { *steps = 0; }
  const Status st = s.begin_save(data, size);
  if (st != Status::kOk) { return st; }
  std::size_t n = 0;
  SaveStep r = SaveStep::kBusy;
  while (r == SaveStep::kBusy && n < max_steps) {
    r = s.step();
    ++n;
  }
  if (steps != nullptr) { *steps = n; }
  if (r == SaveStep::kBusy) { return Status::kUnsupported; }  // did not end in max_steps
  return r == SaveStep::kDone ? Status::kOk : s.save_status();
}

}  // namespace storage_test
