// iwpgpe/port/nor_flash.hpp — what a storage backend sees of a NOR flash.
//
// NOR semantics: erase(sector) sets every byte of one sector to 0xFF;
// program() can only clear bits (1 → 0): programming over bytes that are
// not erased ANDs the new value into them (flashes with ECC refuse it
// instead: RamFlash::set_require_erased models those); read() returns what
// is there. Offsets are bytes from the start of the device. A driver for an
// on-chip flash controller, an SPI NOR chip, and RamFlash (ram_flash.hpp,
// the model the tests and the host simulation use) implement it.
//
// Virtual calls only: no RTTI, no heap, no exceptions. The calls are
// synchronous: erase and program take as long as the device does (on a
// microcontroller milliseconds per sector erase): never call them from a
// control loop's deadline path.
#pragma once

#include <cstddef>
#include <cstdint>

#include "iwpgpe/status.hpp"

namespace iwpgpe::port {

class NorFlash {
 public:
  /// Bytes per erase sector (> 0). Cannot fail. O(1).
  virtual std::size_t sector_bytes() const noexcept = 0;
  /// Number of sectors; the device holds sector_bytes() * sector_count() bytes.
  /// Cannot fail. O(1).
  virtual std::size_t sector_count() const noexcept = 0;
  /// Program granularity in bytes (a power of two > 0): program() takes
  /// offsets and sizes that are multiples of it. Cannot fail. O(1).
  virtual std::size_t program_unit_bytes() const noexcept = 0;

  /// Sets every byte of sector `sector` (0-based) to 0xFF.
  /// Can fail: kOutOfRange (no such sector), kStorageError (the device
  /// failed; the sector's content is then unknown). Cost: one device erase.
  virtual Status erase(std::size_t sector) noexcept = 0;

  /// Programs `size` bytes from `data` at `offset`: each device byte becomes
  /// (old & new). Returns when the bytes are programmed.
  /// Can fail: kInvalidConfig (data null with size > 0, offset or size not a
  /// multiple of program_unit_bytes()), kOutOfRange (past the end of the
  /// device), kStorageError (the device failed; bytes of the call may be
  /// partly programmed). Cost: O(size) device program time.
  virtual Status program(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept = 0;

  /// Copies `size` bytes at `offset` to `out`. Any offset and size.
  /// Can fail: kInvalidConfig (out null with size > 0), kOutOfRange (past the
  /// end), kStorageError (the device failed). Cost: O(size).
  virtual Status read(std::size_t offset, std::uint8_t* out, std::size_t size) noexcept = 0;

 protected:
  NorFlash() = default;
  ~NorFlash() = default;
  NorFlash(const NorFlash&) = default;
  NorFlash& operator=(const NorFlash&) = default;
};

}  // namespace iwpgpe::port
