// iwpgpe/port/checkpoint_store.hpp — where a learner checkpoint is kept
// between runs: the interface the controller sees of its storage.
//
// A checkpoint is an opaque blob here (bytes + length): the stores never look
// inside it and do not depend on the learner's format (iwpgpe/checkpoint.hpp).
// Each store protects the blob with its own framing (length, CRC-32, and a
// sequence number where it keeps more than one copy).
//
// Implementations: TwoSlotStore (two_slot_store.hpp: two slots of a NOR
// flash, microcontrollers; portable, heap-free) and FileStore
// (file_store.hpp: one file, atomic replace; Linux hosts). Virtual calls
// only: no RTTI, no heap, no exceptions. One store object per medium at a
// time, one caller at a time (not thread-safe, not interrupt-safe).
#pragma once

#include <cstddef>
#include <cstdint>

#include "iwpgpe/status.hpp"

namespace iwpgpe::port {

/// Counters of a store. Only go up (saturating at UINT32_MAX, never wrap).
struct CheckpointStoreCounters {
  std::uint32_t saves = 0;               ///< save() calls that returned kOk
  std::uint32_t save_failures = 0;       ///< save() calls that returned anything else
  std::uint32_t loads = 0;               ///< load() calls that returned kOk
  std::uint32_t load_failures = 0;       ///< load() calls that returned anything else (kNoData included)
  std::uint32_t no_data = 0;             ///< load() calls that found no complete record (kNoData)
  std::uint32_t storage_errors = 0;      ///< calls that failed with kStorageError (device / OS failure)
  std::uint32_t corrupt_records = 0;     ///< records rejected by their framing, counted at every look
  std::uint32_t older_record_loads = 0;  ///< loads served by an older record because a newer one was corrupt
};

class CheckpointStore {
 public:
  /// Stores `size` bytes at `data` as the newest checkpoint.
  ///
  /// Durable and atomic: after kOk the new blob survives a power cut (and a
  /// crash of the process); if the power fails or the process dies during the
  /// call, a later load() returns either the previous complete blob or the new
  /// one, never a mix of the two. On any failure the previous blob is still
  /// the one load() returns (a backend may document that the new one can
  /// become visible when the failure came after its commit point).
  /// `data` may be null only when size is 0 (an empty blob is a valid blob).
  ///
  /// Can fail: kInvalidConfig (data null with size > 0, store not
  /// configured), kTruncated (size > max_blob_bytes(); nothing written),
  /// kStorageError (the device or the OS failed; see the backend's
  /// diagnostics). Cost and memory: see the backend; no heap.
  virtual Status save(const std::uint8_t* data, std::size_t size) noexcept = 0;

  /// Copies the newest complete blob to out[0 .. *size-1].
  ///
  /// Returns kOk with *size = the blob's length in bytes; kNoData (*size = 0)
  /// when no complete blob is stored (never saved, or erased); kTruncated
  /// when the blob is longer than `capacity` (*size = the length needed; out
  /// not written); kCorruptData when what is stored fails its framing and no
  /// older intact copy exists; kStorageError when the device / OS failed;
  /// kInvalidConfig when `size` is null, `out` is null with capacity > 0, or
  /// the store is not configured. `out` may be null when capacity is 0 (to
  /// ask for the length: kTruncated, or kOk for an empty blob). On any status
  /// but kOk the bytes of `out` are unspecified (a backend may have read a
  /// copy into it that then failed its CRC).
  virtual Status load(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept = 0;

  /// The longest blob save() accepts, in bytes. Cannot fail. O(1).
  virtual std::size_t max_blob_bytes() const noexcept = 0;

  /// The store's counters. Cannot fail. O(1).
  virtual const CheckpointStoreCounters& counters() const noexcept = 0;

 protected:
  CheckpointStore() = default;
  ~CheckpointStore() = default;
  CheckpointStore(const CheckpointStore&) = default;
  CheckpointStore& operator=(const CheckpointStore&) = default;
};

}  // namespace iwpgpe::port
