// The run record (iwpgpe/port/run_record.hpp): the header through lib's
// little-endian checkpoint Writer / Reader, so its integers and the double
// have the learner checkpoint's byte order and bit patterns.
#include "iwpgpe/port/run_record.hpp"

#include <cstring>

#include "iwpgpe/checkpoint.hpp"

namespace iwpgpe::port {
namespace {

// The learner bytes field is a u32 and the record's size must fit it too.
constexpr std::size_t kMaxLearnerBytes = std::size_t{0xFFFFFFFFU} - kRunRecordHeaderBytes;

}  // namespace

const char* run_record_status_name(RunRecordStatus s) noexcept {
  switch (s) {
    case RunRecordStatus::kOk: return "ok";
    case RunRecordStatus::kInvalidArgument: return "invalid_argument";
    case RunRecordStatus::kTruncated: return "truncated";
    case RunRecordStatus::kBadMagic: return "bad_magic";
    case RunRecordStatus::kOldFormat: return "old_format";
    case RunRecordStatus::kVersionMismatch: return "version_mismatch";
    case RunRecordStatus::kWrongTask: return "wrong_task";
    case RunRecordStatus::kFingerprintMismatch: return "fingerprint_mismatch";
    case RunRecordStatus::kSizeMismatch: return "size_mismatch";
  }
  return "unknown";
}

const char* run_record_status_text(RunRecordStatus s) noexcept {
  switch (s) {
    case RunRecordStatus::kOk: return "a run record of this run";
    case RunRecordStatus::kInvalidArgument: return "no buffer given for the run record";
    case RunRecordStatus::kTruncated: return "too short to be a run record";
    case RunRecordStatus::kBadMagic: return "not a run record (magic)";
    case RunRecordStatus::kOldFormat:
      return "a record of the older format (\"IWHS\" or \"IWCC\", before the one run-record format \"IWRR\"): "
             "it cannot be resumed; start the run afresh";
    case RunRecordStatus::kVersionMismatch: return "a run record of another format version";
    case RunRecordStatus::kWrongTask: return "a run record of another task";
    case RunRecordStatus::kFingerprintMismatch: return "a run record of a run with other options";
    case RunRecordStatus::kSizeMismatch: return "a run record whose learner part has another size than its header says";
  }
  return "unknown run record status";
}

RunRecordStatus encode_run_record_header(const RunRecord& r, std::size_t learner_bytes, std::uint8_t* out,
                                         std::size_t capacity) noexcept {
  if (out == nullptr || learner_bytes > kMaxLearnerBytes) { return RunRecordStatus::kInvalidArgument; }
  if (capacity < kRunRecordHeaderBytes) { return RunRecordStatus::kTruncated; }
  checkpoint::Writer w(out, kRunRecordHeaderBytes);
  w.u32(kRunRecordMagic);
  w.u16(kRunRecordVersion);
  w.u16(r.task);
  w.u64(r.fingerprint);
  w.u32(r.rows);
  w.u32(r.updates);
  w.u32(r.trials);
  w.u32(r.batch_trials);
  w.real(r.batch_return_sum);
  w.u64(r.attempts);
  w.u64(r.faults);
  w.u32(static_cast<std::uint32_t>(learner_bytes));
  return RunRecordStatus::kOk;  // exactly kRunRecordHeaderBytes: the Writer cannot run out
}

RunRecordStatus encode_run_record(const RunRecord& r, const std::uint8_t* learner, std::size_t learner_bytes,
                                  std::uint8_t* out, std::size_t capacity, std::size_t* written) noexcept {
  if (written != nullptr) { *written = 0; }
  if (out == nullptr || (learner == nullptr && learner_bytes > 0) || learner_bytes > kMaxLearnerBytes) {
    return RunRecordStatus::kInvalidArgument;
  }
  if (capacity < run_record_bytes(learner_bytes)) { return RunRecordStatus::kTruncated; }
  const RunRecordStatus s = encode_run_record_header(r, learner_bytes, out, capacity);
  if (s != RunRecordStatus::kOk) { return s; }
  std::uint8_t* const body = out + kRunRecordHeaderBytes;
  // memmove: the learner may overlap the output (in place, or shifted).
  if (learner_bytes > 0 && learner != body) { std::memmove(body, learner, learner_bytes); }
  if (written != nullptr) { *written = run_record_bytes(learner_bytes); }
  return RunRecordStatus::kOk;
}

RunRecordStatus decode_run_record(const std::uint8_t* data, std::size_t size, std::uint16_t task,
                                  std::uint64_t fingerprint, RunRecord* r, const std::uint8_t** learner,
                                  std::size_t* learner_bytes) noexcept {
  if (r == nullptr || learner == nullptr || learner_bytes == nullptr || (data == nullptr && size > 0)) {
    return RunRecordStatus::kInvalidArgument;
  }
  if (size < kRunRecordHeaderBytes) { return RunRecordStatus::kTruncated; }
  checkpoint::Reader in(data, kRunRecordHeaderBytes);
  const std::uint32_t magic = in.u32();
  if (magic == kHostSimRecordMagic || magic == kCanControllerRecordMagic) { return RunRecordStatus::kOldFormat; }
  if (magic != kRunRecordMagic) { return RunRecordStatus::kBadMagic; }
  if (in.u16() != kRunRecordVersion) { return RunRecordStatus::kVersionMismatch; }
  RunRecord q;
  q.task = in.u16();
  if (q.task != task) { return RunRecordStatus::kWrongTask; }
  q.fingerprint = in.u64();
  if (q.fingerprint != fingerprint) { return RunRecordStatus::kFingerprintMismatch; }
  q.rows = in.u32();
  q.updates = in.u32();
  q.trials = in.u32();
  q.batch_trials = in.u32();
  q.batch_return_sum = in.real<double>();
  q.attempts = in.u64();
  q.faults = in.u64();
  const std::uint32_t n = in.u32();
  if (n != size - kRunRecordHeaderBytes) { return RunRecordStatus::kSizeMismatch; }
  *r = q;
  *learner = data + kRunRecordHeaderBytes;
  *learner_bytes = n;
  return RunRecordStatus::kOk;
}

}  // namespace iwpgpe::port
