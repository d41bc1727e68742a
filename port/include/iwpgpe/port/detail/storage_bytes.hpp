// iwpgpe/port/detail/storage_bytes.hpp — the little helpers the storage
// backends share: little-endian 32-bit fields, saturating counters and the
// bookkeeping of a save() / load() outcome in CheckpointStoreCounters.
// Not part of the public interface. Cannot fail; O(1); no memory.
#pragma once

#include <cstdint>

#include "iwpgpe/port/checkpoint_store.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::port::detail {

/// Writes `v` to p[0..3], least significant byte first.
constexpr void put_le32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (unsigned i = 0; i < 4U; ++i) { p[i] = static_cast<std::uint8_t>((v >> (8U * i)) & 0xFFU); }
}

/// Reads the little-endian 32-bit value at p[0..3].
constexpr std::uint32_t get_le32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}

/// Adds one unless the counter is at UINT32_MAX (counters never wrap).
constexpr void bump(std::uint32_t& counter) noexcept {
  if (counter != UINT32_MAX) { ++counter; }
}

/// Counts the outcome `st` of one save(): saves or save_failures, and
/// storage_errors for kStorageError. Returns `st`, so a backend's save() is
/// `return count_save(counters_, save_file(...))`.
constexpr Status count_save(CheckpointStoreCounters& c, Status st) noexcept {
  bump(st == Status::kOk ? c.saves : c.save_failures);
  if (st == Status::kStorageError) { bump(c.storage_errors); }
  return st;
}

/// Counts the outcome `st` of one load(): loads or load_failures, and
/// no_data / storage_errors for kNoData / kStorageError. Returns `st`.
constexpr Status count_load(CheckpointStoreCounters& c, Status st) noexcept {
  bump(st == Status::kOk ? c.loads : c.load_failures);
  if (st == Status::kNoData) { bump(c.no_data); }
  if (st == Status::kStorageError) { bump(c.storage_errors); }
  return st;
}

}  // namespace iwpgpe::port::detail
