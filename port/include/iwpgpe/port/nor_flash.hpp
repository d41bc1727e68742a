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
// Two forms of erase and program. The start/poll form is how MCU flash
// controllers work: start_erase() / start_program() start one operation and
// return at once, poll() says whether it is still running — a control loop
// polls once per tick and never waits (TwoSlotStore's sliced save does).
// The synchronous erase() / program() start and then poll until the
// operation ends: they take as long as the device (milliseconds per sector
// erase on a microcontroller): never call them from a deadline path.
//
// Virtual calls only: no RTTI, no heap, no exceptions.
#pragma once

#include <cstddef>
#include <cstdint>

#include "iwpgpe/status.hpp"

namespace iwpgpe::port {

/// What poll() reports of the operation last started.
enum class FlashPoll : std::uint8_t {
  kDone = 0,  ///< it ended successfully (also the answer when nothing was ever started)
  kBusy,      ///< it is still running: poll again later (a later tick)
  kFailed,    ///< it ended with a device failure (what the synchronous call answers kStorageError)
};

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

  /// Starts setting every byte of sector `sector` (0-based) to 0xFF and
  /// returns at once; poll() then tells when it ends.
  /// Can fail (nothing started): kOutOfRange (no such sector), kInvalidConfig
  /// (an operation is still running: poll() first), kStorageError (the device
  /// refused to start). A failure of the erase itself is poll()'s kFailed
  /// (the sector's content is then unknown). Cost: O(1) here; the device's
  /// erase time passes between the polls.
  virtual Status start_erase(std::size_t sector) noexcept = 0;

  /// Starts programming `size` bytes from `data` at `offset` — each device
  /// byte becomes (old & new) — and returns at once; `data` must stay valid
  /// and unchanged until poll() stops answering kBusy (the controller reads
  /// it while it programs, like a DMA source).
  /// Can fail (nothing started): kInvalidConfig (data null with size > 0,
  /// offset or size not a multiple of program_unit_bytes(), an operation
  /// still running), kOutOfRange (past the end of the device), kStorageError
  /// (the device refused to start). A failure while programming is poll()'s
  /// kFailed (bytes of the call may be partly programmed). Cost: O(1) here
  /// on a controller with its own engine (O(size) on RamFlash); the device's
  /// program time passes between the polls.
  virtual Status start_program(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept = 0;

  /// The state of the operation last started: kBusy while it runs, then
  /// kDone or kFailed (repeated by every later poll() until the next start).
  /// kDone when nothing was ever started. Cannot fail otherwise. O(1); one
  /// status-register read on a real controller (RamFlash: a latency tick).
  virtual FlashPoll poll() noexcept = 0;

  /// Synchronous erase: start_erase(sector), then poll() until it ends.
  /// Can fail: start_erase()'s statuses; kStorageError when the erase failed
  /// (the sector's content is then unknown). Cost: one device erase.
  Status erase(std::size_t sector) noexcept { return finish(start_erase(sector)); }

  /// Synchronous program: start_program(), then poll() until it ends. Returns
  /// when the bytes are programmed. Can fail: start_program()'s statuses;
  /// kStorageError when programming failed (bytes of the call may be partly
  /// programmed). Cost: O(size) device program time.
  Status program(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept {
    return finish(start_program(offset, data, size));
  }

  /// Copies `size` bytes at `offset` to `out`. Any offset and size.
  /// Can fail: kInvalidConfig (out null with size > 0), kOutOfRange (past the
  /// end; an operation still running on RamFlash), kStorageError (the
  /// device failed). Cost: O(size).
  virtual Status read(std::size_t offset, std::uint8_t* out, std::size_t size) noexcept = 0;

 protected:
  NorFlash() = default;
  ~NorFlash() = default;
  NorFlash(const NorFlash&) = default;
  NorFlash& operator=(const NorFlash&) = default;

 private:
  Status finish(Status started) noexcept {
    if (started != Status::kOk) { return started; }
    FlashPoll p = poll();
    while (p == FlashPoll::kBusy) { p = poll(); }
    return p == FlashPoll::kDone ? Status::kOk : Status::kStorageError;
  }
};

}  // namespace iwpgpe::port
