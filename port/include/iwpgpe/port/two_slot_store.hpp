// iwpgpe/port/two_slot_store.hpp — the CheckpointStore of a microcontroller:
// two slots on a NOR flash (nor_flash.hpp), each holding one framed record;
// a save goes to the slot that does not hold the newest valid record, so the
// newest complete blob is never erased before its successor is committed.
//
// Record (little-endian; H = 20 rounded up to the program unit; port/README.md
// has the same table):
//
//   offset  bytes  field
//   0       4      magic 0x31535749 (the bytes "IWS1")
//   4       4      sequence number (1 for the first save, +1 per save, wraps)
//   8       4      payload length in bytes (<= kMaxBlobBytes)
//   12      4      CRC-32 (iwpgpe/crc32.hpp) of the payload
//   16      4      CRC-32 of bytes 0..15
//   20      H-20   0xFF (padding to the program unit)
//   H       length payload (the blob), then 0xFF to the end of its last unit
//
// A save: erase the slot's sectors that the record needs (the header's
// sector first), program the payload, read it back, then program the header
// — the commit — and read it back. A power cut before the header's last
// byte leaves a slot that is erased, or whose header fails its magic / CRC,
// or whose payload fails its CRC: never a valid record with a wrong payload.
// (The header CRC is the only guard of the header: a torn header passes with
// probability 2^-32.)
//
// A load takes the valid record (magic, header CRC, length, payload CRC) with
// the newest sequence number, by serial-number arithmetic: a is newer than b
// when (a - b) mod 2^32 is in [1, 2^31). The two slots hold consecutive
// numbers, so the counter's wrap (after 4·10^9 saves) is handled; equal
// numbers (only by writes from outside) pick slot 0.
//
// Portable (no OS header), heap-free, no exceptions, no RTTI; the logic is
// in src/two_slot_store.cpp (archive iwpgpe::port), the geometry in
// TwoSlotStore<…>. save() is blocking: it waits for the flash's erases and
// programs (milliseconds each on a real part) — call it between trials,
// never from the control loop's deadline path. The sliced save is not:
// begin_save() then one step() per control tick (each starts or polls one
// flash operation, bounded work: see step()), writing the same bytes in the
// same order as save(), with the same power-cut guarantees.
#pragma once

#include <cstddef>
#include <cstdint>

#include "iwpgpe/port/checkpoint_store.hpp"
#include "iwpgpe/port/nor_flash.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::port {

inline constexpr std::uint32_t kTwoSlotMagic = 0x31535749U;  ///< "IWS1" in byte order
inline constexpr std::size_t kTwoSlotHeaderBytes = 20;       ///< header fields, before padding
inline constexpr std::size_t kTwoSlotMaxProgramUnit = 64;    ///< largest supported program unit

/// Bytes a record header occupies with program unit `unit`: 20 rounded up.
constexpr std::size_t two_slot_header_region(std::size_t unit) noexcept {
  return (kTwoSlotHeaderBytes + unit - 1U) / unit * unit;
}

/// What TwoSlotStoreBase::step() reports.
enum class SaveStep : std::uint8_t {
  kBusy = 0,  ///< the sliced save goes on: call step() again (next tick)
  kDone,      ///< it ended with the record committed (save_status(): kOk)
  kFailed,    ///< it ended without (save_status() says why, as save() would)
};

/// CRC'd / read-back bytes per step() of a sliced save (its payload pieces).
inline constexpr std::size_t kTwoSlotStepBytes = 256;

class TwoSlotStoreBase : public CheckpointStore {
 public:
  /// CheckpointStore::save. Can fail: kInvalidConfig (data null with size >
  /// 0; the flash does not match the store's geometry — see check_flash();
  /// a sliced save in flight: load() refuses then too),
  /// kTruncated (size > max_blob_bytes(); flash untouched), kStorageError (an
  /// erase, program or read failed, or the read-back differed: the newest
  /// record before the call is intact and still the one load() returns; the
  /// target slot holds no valid record unless the failure came after its
  /// header was fully programmed — then the new record is valid and newer).
  /// Only the target slot is ever erased or programmed.
  /// Cost: erases ceil((H + size rounded up to the unit) / sector) sectors of
  /// the target slot; programs the payload in pieces of 256 bytes, each read
  /// back right after (CRC-32 computed in the same pass), then the H header
  /// bytes, read back. The first save after construction (unless a load()
  /// came first) also finds the newest record: two 20-byte header reads and
  /// a CRC over the newest valid record's payload (and the other's if that
  /// one is corrupt). Stack: bounded, independent of `size`, plus the flash
  /// driver's (measured: see port/README.md, 'Two-slot store
  /// (microcontroller)'). No heap.
  Status save(const std::uint8_t* data, std::size_t size) noexcept override { return counted_save(data, size); }

  /// CheckpointStore::load. Takes the newest valid record; when its payload
  /// fails its CRC, the other slot's (counted in older_record_loads).
  /// kCorruptData when a slot holds something that is not erased but no
  /// valid record exists (an interrupted first save can give kCorruptData
  /// or kNoData: both mean "nothing to resume from"); kNoData when both
  /// slots' headers are erased; kStorageError when a read failed;
  /// kInvalidConfig as save(). Cost: two 20-byte header reads, then one
  /// payload read into `out` and its CRC per record tried (at most two);
  /// a record longer than `capacity` is CRC-checked through a 64-byte stack
  /// buffer instead (kTruncated only if it is valid). Stack: bounded,
  /// independent of the record's size, plus the flash driver's (measured:
  /// see port/README.md, 'Two-slot store (microcontroller)'). No heap.
  Status load(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept override {
    return counted_load(out, capacity, size);
  }

  /// Starts a sliced save of `size` bytes at `data`: the same record, the
  /// same operations in the same order as save(), advanced by step(). `data`
  /// must stay valid and unchanged until step() returns kDone or kFailed.
  /// Can fail (nothing started, nothing touched): kInvalidConfig (data null
  /// with size > 0; the flash does not match — check_flash(); a sliced save
  /// already in flight), kTruncated (size > max_blob_bytes()). Cost: O(1);
  /// before the store knows the newest record (no load() or save() since
  /// construction) also the two 20-byte header reads of the scan (its
  /// payload CRCs are then steps). No heap.
  Status begin_save(const std::uint8_t* data, std::size_t size) noexcept;

  /// Advances the sliced save by one bounded step — call it once per tick:
  /// polls the flash operation in flight (kBusy: returns at once) and, once
  /// it is done, reads back what it programmed (at most kTwoSlotStepBytes
  /// bytes) and starts the next: one sector erase, or one payload piece of
  /// at most kTwoSlotStepBytes bytes (its CRC-32 updated: at most
  /// kTwoSlotStepBytes bytes CRC'd), or the header (the commit). A scan
  /// step (first save after construction without a load) reads and CRCs at
  /// most kTwoSlotStepBytes bytes of a record instead. So a step costs at
  /// most one poll, a read-back and a CRC of 256 bytes each, one start and
  /// the driver's start cost (RamFlash: its O(size) copy when its latency is
  /// 0) — measured on the M4F: see port/README.md. Steps: one per erase and
  /// program plus the polls the flash answers kBusy; with latency 0 it is
  /// (sectors) + ceil(size / 256) + 1 (+ 1 for the tail unit) steps.
  /// Returns kDone (committed: counted in saves), kFailed (save_status():
  /// kStorageError — the newest record before begin_save() is intact, as
  /// save() — or kInvalidConfig), kBusy otherwise; with no save in flight
  /// kFailed and save_status() kInvalidConfig (nothing counted). No heap.
  SaveStep step() noexcept;

  /// True from begin_save() until step() returns kDone / kFailed. O(1).
  bool saving() const noexcept { return stage_ != Stage::kIdle; }
  /// The outcome of the last sliced save (kOk after kDone). O(1).
  Status save_status() const noexcept { return save_status_; }

  /// Slot bytes minus the header region. Cannot fail. O(1).
  std::size_t max_blob_bytes() const noexcept override { return slot_bytes() - header_region_; }
  const CheckpointStoreCounters& counters() const noexcept override { return counters_; }

  /// kOk when the flash has this store's sector size, a program unit that
  /// divides the store's, and room for both slots after first_sector;
  /// kInvalidConfig otherwise (then save() and load() answer kInvalidConfig
  /// too). Cannot fail otherwise; O(1), three virtual calls.
  Status check_flash() const noexcept;

  /// Bytes of one slot, and the byte offset of slot 0 / 1 on the flash.
  /// Cannot fail. O(1).
  std::size_t slot_bytes() const noexcept { return sector_bytes_ * sectors_per_slot_; }
  std::size_t slot_offset(unsigned slot) const noexcept {
    return (first_sector_ + (slot != 0U ? sectors_per_slot_ : 0U)) * sector_bytes_;
  }
  /// Bytes of the header region (H above). Cannot fail. O(1).
  std::size_t header_region_bytes() const noexcept { return header_region_; }

 protected:
  TwoSlotStoreBase(NorFlash& flash, std::size_t sector_bytes, std::size_t sectors_per_slot,
                   std::size_t program_unit, std::size_t first_sector) noexcept
      : flash_(flash), sector_bytes_(sector_bytes), sectors_per_slot_(sectors_per_slot),
        unit_(program_unit), header_region_(two_slot_header_region(program_unit)), first_sector_(first_sector) {}
  ~TwoSlotStoreBase() = default;
  TwoSlotStoreBase(const TwoSlotStoreBase&) = delete;
  TwoSlotStoreBase& operator=(const TwoSlotStoreBase&) = delete;

 private:
  struct Found;
  struct Headers;
  enum class Stage : std::uint8_t { kIdle, kScan, kErase, kPayload, kTail, kHeader };
  // The overrides are inline (no key function), so that the vtable and the
  // type information go wherever a TwoSlotStore<…> is used: code built with
  // RTTI (the tests) can then derive from this -fno-rtti archive's class.
  Status counted_save(const std::uint8_t* data, std::size_t size) noexcept;
  Status counted_load(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept;
  Status save_record(const std::uint8_t* data, std::size_t size) noexcept;
  Status load_record(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept;
  Status find_newest(std::uint8_t* out, std::size_t capacity, Found& found) noexcept;
  Status read_headers(Headers& out) noexcept;
  Status payload_crc(std::size_t offset, std::size_t length, std::uint8_t* out, std::uint32_t& crc) noexcept;
  Status crc_range(std::size_t offset, std::size_t length, std::uint32_t& crc) noexcept;
  Status verify(std::size_t offset, const std::uint8_t* expected, std::size_t size) noexcept;
  void plan_write() noexcept;
  Status advance() noexcept;
  Status scan_step() noexcept;
  Status start_next() noexcept;
  SaveStep end_save(Status st) noexcept;

  NorFlash& flash_;
  std::size_t sector_bytes_;
  std::size_t sectors_per_slot_;
  std::size_t unit_;
  std::size_t header_region_;
  std::size_t first_sector_;
  // Where the newest valid record is (the next save's target is the other
  // slot): set by every scan (load(), a save's first look) and by every
  // successful save; a failed save keeps it (it touches only the target).
  bool known_ = false;
  bool known_has_record_ = false;
  unsigned known_slot_ = 0;
  std::uint32_t known_sequence_ = 0;
  CheckpointStoreCounters counters_{};
  // The sliced save (begin_save / step).
  Stage stage_ = Stage::kIdle;
  bool in_flight_ = false;  // a flash operation was started and not yet polled to its end
  Status save_status_ = Status::kOk;
  const std::uint8_t* save_data_ = nullptr;
  std::size_t save_size_ = 0;
  std::size_t cursor_ = 0;         // sectors erased / payload bytes programmed / scan bytes CRC'd
  std::size_t piece_ = 0;          // bytes of the piece in flight (its read-back)
  std::uint32_t crc_ = 0;          // running CRC-32 of the payload (or of the scanned record)
  unsigned target_ = 0;            // the slot written
  std::uint32_t sequence_ = 0;     // the record's sequence number
  // The scan: the valid headers found (at most two candidates, newest first).
  unsigned scan_count_ = 0;
  unsigned scan_index_ = 0;
  unsigned scan_slot_[2] = {0, 0};
  std::uint32_t scan_sequence_[2] = {0, 0};
  std::uint32_t scan_length_[2] = {0, 0};
  std::uint32_t scan_crc_[2] = {0, 0};
  std::uint8_t unit_buf_[kTwoSlotMaxProgramUnit] = {};  // the tail unit / the header being programmed
};

/// Two slots of kSectorsPerSlot sectors of kSectorBytes bytes each, on a
/// flash whose program unit divides kProgramUnit, from sector `first_sector`
/// on (2 * kSectorsPerSlot sectors in all). Memory: 208 bytes on the
/// Cortex-M4F, 256 on a 64-bit host (a reference to the flash, the
/// geometry, the counters, the sliced save's state and its 64-byte unit
/// buffer); no buffer of the blob's size. The constructor touches nothing (cannot fail; O(1)).
template <std::size_t kSectorBytes, std::size_t kSectorsPerSlot, std::size_t kProgramUnit = 1>
class TwoSlotStore final : public TwoSlotStoreBase {
  static_assert(kProgramUnit > 0 && (kProgramUnit & (kProgramUnit - 1)) == 0, "program unit: a power of two");
  static_assert(kProgramUnit <= kTwoSlotMaxProgramUnit, "program unit: at most kTwoSlotMaxProgramUnit bytes");
  static_assert(kSectorBytes > 0 && kSectorBytes % kProgramUnit == 0, "a sector holds whole program units");
  static_assert(kSectorsPerSlot > 0, "a slot has at least one sector");
  static_assert(kSectorsPerSlot <= UINT32_MAX / kSectorBytes, "a slot's length must fit the 32-bit length field");
  static_assert(kSectorBytes * kSectorsPerSlot > two_slot_header_region(kProgramUnit),
                "a slot must hold more than its header");

 public:
  static constexpr std::size_t kSlotBytes = kSectorBytes * kSectorsPerSlot;
  static constexpr std::size_t kHeaderRegionBytes = two_slot_header_region(kProgramUnit);
  static constexpr std::size_t kMaxBlobBytes = kSlotBytes - kHeaderRegionBytes;

  explicit TwoSlotStore(NorFlash& flash, std::size_t first_sector = 0) noexcept
      : TwoSlotStoreBase(flash, kSectorBytes, kSectorsPerSlot, kProgramUnit, first_sector) {}
};

}  // namespace iwpgpe::port
