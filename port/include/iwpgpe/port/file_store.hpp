// iwpgpe/port/file_store.hpp — the CheckpointStore of a Linux host: one file,
// replaced atomically.
//
// save(): write `<path>.tmp` (open O_WRONLY|O_CREAT|O_TRUNC|O_CLOEXEC, mode
// 0644; every byte written, short writes and EINTR handled), fsync it,
// close it, rename() it over `<path>`, fsync the directory. rename() is the
// commit: a crash or power cut before it leaves `<path>` as it was (and
// perhaps a stale `<path>.tmp`, which load() ignores and the next save()
// truncates); after the directory fsync the new file is durable.
//
// File (little-endian):
//
//   offset  bytes   field
//   0       4       magic 0x31465749 (the bytes "IWF1")
//   4       4       payload length in bytes
//   8       4       CRC-32 (iwpgpe/crc32.hpp) of the payload
//   12      4       CRC-32 of bytes 0..11
//   16      length  payload (the blob); the file is exactly 16 + length bytes
//
// Linux only (library iwpgpe::port_file, built on Linux hosts). No heap, no
// exceptions, no RTTI, no FILE streams: POSIX calls on fixed buffers. The header
// includes no OS header. One writer per path (two processes saving to the
// same path race on `<path>.tmp`). Blocking: save() waits for two fsyncs
// (milliseconds to tens of milliseconds on a disk) — not for a control loop's
// deadline path.
#pragma once

#include <cstddef>
#include <cstdint>

#include "iwpgpe/port/checkpoint_store.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::port {

inline constexpr std::uint32_t kFileStoreMagic = 0x31465749U;  ///< "IWF1" in byte order
inline constexpr std::size_t kFileStoreHeaderBytes = 16;
/// Bytes of each path buffer, terminating NUL included: `<path>.tmp` must fit.
inline constexpr std::size_t kFileStorePathCapacity = 256;
/// Longest path init() accepts: 251 characters (+ ".tmp" + NUL = 256).
inline constexpr std::size_t kFileStoreMaxPathLength = kFileStorePathCapacity - 5U;
/// init()'s default max_blob_bytes: 16 MiB (the checkpoints are 22–44 KB).
inline constexpr std::size_t kFileStoreDefaultMaxBlobBytes = std::size_t{16} << 20U;

class FileStore final : public CheckpointStore {
 public:
  /// Not configured: save() and load() answer kInvalidConfig until init().
  /// Cannot fail; no system call. Memory: the object is 840 bytes on a
  /// 64-bit host (three 256-byte path buffers, counters).
  FileStore() noexcept = default;
  FileStore(const FileStore&) = delete;
  FileStore& operator=(const FileStore&) = delete;

  /// Sets the file to `path` (absolute or relative; its directory must
  /// exist when save() runs) and the longest blob accepted. Touches no file
  /// (no system call). Counters are kept.
  /// Can fail: kInvalidConfig (path null, empty, ending in '/', longer than
  /// kFileStoreMaxPathLength; max_blob_bytes 0 or above 2^32 - 1 - 16): the
  /// store is then not configured. O(path length).
  Status init(const char* path, std::size_t max_blob_bytes = kFileStoreDefaultMaxBlobBytes) noexcept;

  /// CheckpointStore::save, as described above. Can fail: kInvalidConfig
  /// (not configured, data null with size > 0), kTruncated (size >
  /// max_blob_bytes(); no file touched), kStorageError (a system call failed:
  /// last_errno(), last_error_call(); e.g. ENOENT from "open" when the
  /// directory does not exist, ENOSPC / EFBIG / EIO from "write" or "fsync").
  /// A failure before the rename leaves `<path>` untouched and removes
  /// `<path>.tmp`; a failure of the directory fsync comes after the rename:
  /// load() may then return the new blob, which is not yet known durable.
  /// Cost: about 8 system calls, two fsyncs (see port/README.md for the
  /// measured time), one CRC-32 over the blob. No heap, no copy of the blob.
  Status save(const std::uint8_t* data, std::size_t size) noexcept override;

  /// CheckpointStore::load: open, fstat, read the 16-byte header, read the
  /// payload into `out`, check the CRC. kNoData when `<path>` does not exist
  /// (last_errno() ENOENT); kCorruptData when the file is shorter or longer
  /// than its header says, the magic or a CRC does not match, or its length
  /// field exceeds max_blob_bytes() (then `out` may hold the bad bytes);
  /// kTruncated when the blob is longer than `capacity` (*size = its length,
  /// `out` not written); kStorageError when a system call failed;
  /// kInvalidConfig as in CheckpointStore. Cost: 4–5 system calls, one CRC
  /// over the blob. No heap.
  Status load(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept override;

  std::size_t max_blob_bytes() const noexcept override { return max_blob_bytes_; }
  const CheckpointStoreCounters& counters() const noexcept override { return counters_; }

  /// The configured path, `<path>.tmp`, and the directory that save()
  /// fsyncs ("." for a bare file name, "/" for a file in the root); all ""
  /// before init(). Cannot fail. O(1).
  const char* path() const noexcept { return path_; }
  const char* temporary_path() const noexcept { return tmp_; }
  const char* directory() const noexcept { return dir_; }

  /// errno of the last failed system call (0 before any), and the name of
  /// that call ("open", "write", "fsync", "close", "rename", "open(dir)",
  /// "fsync(dir)", "fstat", "read"; "" before any). kNoData records ENOENT
  /// from "open" too. Cannot fail. O(1).
  int last_errno() const noexcept { return last_errno_; }
  const char* last_error_call() const noexcept { return last_error_call_; }

 private:
  Status save_file(const std::uint8_t* data, std::size_t size) noexcept;
  Status load_file(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept;
  Status fail(const char* call, int err) noexcept;

  char path_[kFileStorePathCapacity] = {};
  char tmp_[kFileStorePathCapacity] = {};
  char dir_[kFileStorePathCapacity] = {};
  bool configured_ = false;
  std::size_t max_blob_bytes_ = 0;
  int last_errno_ = 0;
  const char* last_error_call_ = "";
  CheckpointStoreCounters counters_{};
};

}  // namespace iwpgpe::port
