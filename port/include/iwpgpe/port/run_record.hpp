// iwpgpe/port/run_record.hpp — the run record: where a learning run stands
// (rows of its learning curve, updates, trials, the update being collected,
// trial attempts and faults) plus the learner's own checkpoint
// (iwpgpe/checkpoint.hpp), as one blob for a CheckpointStore. The one format
// of iwpgpe-host-sim and iwpgpe-cbi-controller; a program resumes a run from
// it with --resume.
//
// Record (little-endian, inside the store's own framing and CRC; the same
// table is in port/README.md):
//
//   offset  bytes  field
//   0       4      magic 0x52525749 (the bytes "IWRR")
//   4       2      format version (kRunRecordVersion = 1)
//   6       2      task id (kRunTaskReaching 0, kRunTaskCartPole 1)
//   8       8      options fingerprint (0 from a program that keeps none)
//   16      4      rows: learning-curve rows the record accounts for
//   20      4      updates: learner updates made
//   24      4      trials: learning trials recorded
//   28      4      batch_trials: of them, in the update being collected
//   32      8      batch_return_sum: their returns' sum (IEEE-754 double)
//   40      8      attempts: trials started, learning and evaluation
//   48      8      faults: faults re-armed
//   56      4      learner bytes L
//   60      L      the learner's checkpoint; the record is exactly 60 + L bytes
//
// The formats before this one — host-sim's "IWHS" and the CAN controller's
// "IWCC" records — are recognised by their magic and refused
// (kOldFormat): their layouts differ, and a run is resumed only from the
// format it was written in.
//
// Portable (no OS header), heap-free, no exceptions, no RTTI; the code is in
// src/run_record.cpp (archive iwpgpe::port). Every function is reentrant and
// touches only its arguments.
#pragma once

#include <cstddef>
#include <cstdint>

namespace iwpgpe::port {

inline constexpr std::uint32_t kRunRecordMagic = 0x52525749U;  ///< "IWRR" in byte order
inline constexpr std::uint16_t kRunRecordVersion = 1U;
/// Bytes before the learner's checkpoint.
inline constexpr std::size_t kRunRecordHeaderBytes = 60U;
/// The magics of the formats before this one, refused as kOldFormat.
inline constexpr std::uint32_t kHostSimRecordMagic = 0x53485749U;  ///< "IWHS" (host-sim, until run record v1)
inline constexpr std::uint32_t kCanControllerRecordMagic = 0x43435749U;  ///< "IWCC" (cbi-controller, same)

/// Task ids of the record (the paper's two tasks).
inline constexpr std::uint16_t kRunTaskReaching = 0U;
inline constexpr std::uint16_t kRunTaskCartPole = 1U;

/// Where a learning run stands, besides the learner. Each program fills the
/// fields it keeps and leaves the others 0 (the CAN controller: fingerprint,
/// attempts and faults).
struct RunRecord {
  std::uint16_t task = 0;            ///< kRunTask*
  std::uint64_t fingerprint = 0;     ///< the options that change what the run computes, hashed (a program that keeps none writes and expects 0)
  std::uint32_t rows = 0;            ///< learning-curve data rows written before this record (a resume keeps these)
  std::uint32_t updates = 0;         ///< learner updates made
  std::uint32_t trials = 0;          ///< learning trials recorded
  std::uint32_t batch_trials = 0;    ///< of them, in the update being collected
  double batch_return_sum = 0;       ///< their returns' sum (the task's return, unitless)
  std::uint64_t attempts = 0;        ///< trials started, learning and evaluation
  std::uint64_t faults = 0;          ///< faults re-armed so far
};

/// Outcome of encoding or decoding. kOk is zero.
enum class RunRecordStatus : std::uint8_t {
  kOk = 0,
  kInvalidArgument,      ///< a null pointer where bytes are needed, or a learner above 2^32 - 1 - header bytes
  kTruncated,            ///< decode: fewer bytes than a header; encode: the output buffer is too small
  kBadMagic,             ///< not a run record
  kOldFormat,            ///< a record of a format before this one ("IWHS", "IWCC")
  kVersionMismatch,      ///< a run record of another format version
  kWrongTask,            ///< a run record of another task
  kFingerprintMismatch,  ///< a run record of a run with other options
  kSizeMismatch,         ///< the learner bytes field disagrees with the record's size
};

/// Short, stable name of a status ("ok", "old_format", ...). Cannot fail
/// (an unknown value gives "unknown"). O(1), no memory.
const char* run_record_status_name(RunRecordStatus s) noexcept;

/// One sentence for a person, without the file's name ("a run record of
/// another task", ...). Cannot fail (unknown: "unknown run record status").
/// O(1), no memory: a string literal.
const char* run_record_status_text(RunRecordStatus s) noexcept;

/// Bytes of the record of a `learner_bytes`-byte learner checkpoint:
/// kRunRecordHeaderBytes + learner_bytes. Cannot fail (the caller keeps
/// learner_bytes below 2^32 - 1 - header bytes). O(1).
constexpr std::size_t run_record_bytes(std::size_t learner_bytes) noexcept {
  return kRunRecordHeaderBytes + learner_bytes;
}

/// Writes the header of the record of `r` with a `learner_bytes`-byte
/// learner into out[0 .. kRunRecordHeaderBytes - 1]; the caller puts (or has
/// put) the learner's checkpoint at out + kRunRecordHeaderBytes — a loop
/// that serialises the learner there first needs no copy.
/// Can fail: kInvalidArgument (out null, learner_bytes above 2^32 - 1 -
/// kRunRecordHeaderBytes), kTruncated (capacity < kRunRecordHeaderBytes);
/// `out` is then not written. No field of `r` is checked (a NaN sum is
/// stored as it is). O(1): 60 bytes written; no memory, no heap.
RunRecordStatus encode_run_record_header(const RunRecord& r, std::size_t learner_bytes, std::uint8_t* out,
                                         std::size_t capacity) noexcept;

/// The whole record: the header, then learner[0 .. learner_bytes - 1]
/// copied behind it (`learner` may already be out + kRunRecordHeaderBytes:
/// then nothing is copied). *written = run_record_bytes(learner_bytes) on
/// kOk, 0 on failure (written may be null).
/// Can fail: kInvalidArgument (out null; learner null with learner_bytes >
/// 0; learner_bytes too large as above), kTruncated (capacity <
/// run_record_bytes(learner_bytes)); `out` is then not written.
/// O(learner_bytes): one copy; no memory, no heap.
RunRecordStatus encode_run_record(const RunRecord& r, const std::uint8_t* learner, std::size_t learner_bytes,
                                  std::uint8_t* out, std::size_t capacity, std::size_t* written) noexcept;

/// Parses data[0 .. size - 1], a record read back from a store, for a run of
/// task `task` with options fingerprint `fingerprint`. On kOk: *r = the
/// progress, *learner = data + kRunRecordHeaderBytes (pointing into `data`,
/// no copy), *learner_bytes = its length (for the learner's load(), which
/// checks its own format).
/// Can fail, checked in this order: kInvalidArgument (r, learner or
/// learner_bytes null; data null with size > 0), kTruncated (size <
/// kRunRecordHeaderBytes), kOldFormat (the magic of "IWHS" or "IWCC"),
/// kBadMagic (any other magic), kVersionMismatch, kWrongTask (the record's
/// task is not `task`), kFingerprintMismatch (not `fingerprint`),
/// kSizeMismatch (the learner bytes field is not size -
/// kRunRecordHeaderBytes: a record cut short or with bytes behind it). On
/// failure *r, *learner and *learner_bytes are not written.
/// O(1): 60 bytes read; no memory, no heap.
RunRecordStatus decode_run_record(const std::uint8_t* data, std::size_t size, std::uint16_t task,
                                  std::uint64_t fingerprint, RunRecord* r, const std::uint8_t** learner,
                                  std::size_t* learner_bytes) noexcept;

}  // namespace iwpgpe::port
