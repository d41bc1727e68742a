// The run record (iwpgpe/port/run_record.hpp): the byte table, round trips,
// every refusal with its own status (and a name and text for each), a record
// cut at every length, the in-place encode the CAN controller's writer uses.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "iwpgpe/port/run_record.hpp"

using iwpgpe::port::decode_run_record;
using iwpgpe::port::encode_run_record;
using iwpgpe::port::encode_run_record_header;
using iwpgpe::port::kRunRecordHeaderBytes;
using iwpgpe::port::kRunTaskCartPole;
using iwpgpe::port::kRunTaskReaching;
using iwpgpe::port::RunRecord;
using iwpgpe::port::RunRecordStatus;

namespace {

constexpr std::uint64_t kFingerprint = 0x0123456789ABCDEFULL;

RunRecord sample() {
  RunRecord r;
  r.task = kRunTaskCartPole;
  r.fingerprint = kFingerprint;
  r.rows = 15;
  r.updates = 14;
  r.trials = 290;
  r.batch_trials = 7;
  r.batch_return_sum = -3.25;
  r.attempts = 0x100000001ULL;
  r.faults = 3;
  return r;
}

std::vector<std::uint8_t> learner_bytes(std::size_t n) {
  std::vector<std::uint8_t> b(n);
  for (std::size_t i = 0; i < n; ++i) { b[i] = static_cast<std::uint8_t>(i * 7U + 1U); }
  return b;
}

std::vector<std::uint8_t> encoded(const RunRecord& r, const std::vector<std::uint8_t>& learner) {
  std::vector<std::uint8_t> out(kRunRecordHeaderBytes + learner.size());
  std::size_t written = 0;
  REQUIRE(encode_run_record(r, learner.data(), learner.size(), out.data(), out.size(), &written) ==
          RunRecordStatus::kOk);
  REQUIRE(written == out.size());
  return out;
}

struct Decoded {
  RunRecordStatus status = RunRecordStatus::kOk;
  RunRecord r;
  const std::uint8_t* learner = nullptr;
  std::size_t learner_size = 0;
};
Decoded decode(const std::vector<std::uint8_t>& rec, std::size_t size, std::uint16_t task = kRunTaskCartPole,
               std::uint64_t fingerprint = kFingerprint) {
  Decoded d;
  d.r.rows = 999;  // sentinel: a refusal must not write it
  d.status = decode_run_record(rec.data(), size, task, fingerprint, &d.r, &d.learner, &d.learner_size);
  return d;
}

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8U |
         static_cast<std::uint32_t>(p[2]) << 16U | static_cast<std::uint32_t>(p[3]) << 24U;
}
std::uint64_t le64(const std::uint8_t* p) { return le32(p) | static_cast<std::uint64_t>(le32(p + 4)) << 32U; }

}  // namespace

TEST_CASE("run record: the byte table of port/README.md") {
  const auto learner = learner_bytes(5);
  const auto rec = encoded(sample(), learner);
  REQUIRE(rec.size() == 65U);
  CHECK(std::memcmp(rec.data(), "IWRR", 4) == 0);
  CHECK(le32(rec.data()) == iwpgpe::port::kRunRecordMagic);
  CHECK((rec[4] | rec[5] << 8) == 1);  // version
  CHECK((rec[6] | rec[7] << 8) == kRunTaskCartPole);
  CHECK(le64(&rec[8]) == kFingerprint);
  CHECK(le32(&rec[16]) == 15U);   // rows
  CHECK(le32(&rec[20]) == 14U);   // updates
  CHECK(le32(&rec[24]) == 290U);  // trials
  CHECK(le32(&rec[28]) == 7U);    // batch_trials
  const double sum = -3.25;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &sum, 8);
  CHECK(le64(&rec[32]) == bits);  // batch_return_sum, IEEE-754
  CHECK(le64(&rec[40]) == 0x100000001ULL);  // attempts
  CHECK(le64(&rec[48]) == 3U);              // faults
  CHECK(le32(&rec[56]) == 5U);              // learner bytes
  CHECK(std::memcmp(&rec[60], learner.data(), 5) == 0);
}

TEST_CASE("run record: round trip, every field and the learner's bytes") {
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{44000}}) {
    const auto learner = learner_bytes(n);
    const auto rec = encoded(sample(), learner);
    const Decoded d = decode(rec, rec.size());
    REQUIRE(d.status == RunRecordStatus::kOk);
    CHECK(d.r.task == kRunTaskCartPole);
    CHECK(d.r.fingerprint == kFingerprint);
    CHECK(d.r.rows == 15U);
    CHECK(d.r.updates == 14U);
    CHECK(d.r.trials == 290U);
    CHECK(d.r.batch_trials == 7U);
    CHECK(d.r.batch_return_sum == -3.25);
    CHECK(d.r.attempts == 0x100000001ULL);
    CHECK(d.r.faults == 3U);
    CHECK(d.learner == rec.data() + kRunRecordHeaderBytes);  // into the record, no copy
    CHECK(d.learner_size == n);
    // std::equal, not memcmp: an empty learner's data() may be null, and
    // memcmp(…, nullptr, 0) is undefined (UBSan stops on it).
    CHECK(std::equal(learner.begin(), learner.end(), d.learner));
  }
}

TEST_CASE("run record: a fingerprint of 0 (the CAN controller keeps none) round-trips against 0 only") {
  RunRecord r = sample();
  r.fingerprint = 0;
  r.task = kRunTaskReaching;
  const auto rec = encoded(r, learner_bytes(3));
  CHECK(decode(rec, rec.size(), kRunTaskReaching, 0).status == RunRecordStatus::kOk);
  CHECK(decode(rec, rec.size(), kRunTaskReaching, 1).status == RunRecordStatus::kFingerprintMismatch);
}

TEST_CASE("run record: the header encoded in place, behind a learner already serialised there") {
  const auto learner = learner_bytes(100);
  std::vector<std::uint8_t> buf(kRunRecordHeaderBytes + learner.size(), 0xAAU);
  std::memcpy(buf.data() + kRunRecordHeaderBytes, learner.data(), learner.size());
  REQUIRE(encode_run_record_header(sample(), learner.size(), buf.data(), buf.size()) == RunRecordStatus::kOk);
  CHECK(buf == encoded(sample(), learner));
  // The whole-record encode given its own body (no copy) gives the same bytes.
  std::size_t written = 0;
  REQUIRE(encode_run_record(sample(), buf.data() + kRunRecordHeaderBytes, learner.size(), buf.data(), buf.size(),
                            &written) == RunRecordStatus::kOk);
  CHECK(buf == encoded(sample(), learner));
}

TEST_CASE("run record: each refusal has its own status, and the output is left alone") {
  const auto rec = encoded(sample(), learner_bytes(32));
  auto with = [&](std::size_t offset, std::uint8_t value) {
    auto bad = rec;
    bad[offset] = value;
    return bad;
  };
  CHECK(decode(with(0, 'X'), rec.size()).status == RunRecordStatus::kBadMagic);
  CHECK(decode(with(4, 2), rec.size()).status == RunRecordStatus::kVersionMismatch);
  CHECK(decode(with(5, 1), rec.size()).status == RunRecordStatus::kVersionMismatch);
  CHECK(decode(rec, rec.size(), kRunTaskReaching).status == RunRecordStatus::kWrongTask);
  CHECK(decode(rec, rec.size(), kRunTaskCartPole, kFingerprint + 1).status == RunRecordStatus::kFingerprintMismatch);
  CHECK(decode(with(56, 31), rec.size()).status == RunRecordStatus::kSizeMismatch);
  auto longer = rec;
  longer.push_back(0);  // a byte behind the learner
  CHECK(decode(longer, longer.size()).status == RunRecordStatus::kSizeMismatch);
  const Decoded d = decode(with(0, 'X'), rec.size());
  CHECK(d.r.rows == 999U);
  CHECK(d.learner == nullptr);
  CHECK(d.learner_size == 0U);
}

TEST_CASE("run record: the older formats IWHS (host-sim) and IWCC (CAN controller) are refused as such") {
  for (const char* magic : {"IWHS", "IWCC"}) {
    // Their first 8 bytes as those programs wrote them: magic, u16 version 1, u16 0.
    std::vector<std::uint8_t> old(200, 0);
    std::memcpy(old.data(), magic, 4);
    old[4] = 1;
    CHECK(decode(old, old.size()).status == RunRecordStatus::kOldFormat);
  }
  CHECK(std::string(iwpgpe::port::run_record_status_text(RunRecordStatus::kOldFormat)).find("older format") !=
        std::string::npos);
}

TEST_CASE("run record: a record cut at every length is refused, never read past its end") {
  const auto rec = encoded(sample(), learner_bytes(40));
  for (std::size_t size = 0; size < rec.size(); ++size) {
    // A copy of exactly `size` bytes: a read past it is an ASan error in build/sanitize.
    const std::vector<std::uint8_t> cut(rec.begin(), rec.begin() + static_cast<std::ptrdiff_t>(size));
    const Decoded d = decode(cut, size);
    INFO("size " << size);
    CHECK(d.status == (size < kRunRecordHeaderBytes ? RunRecordStatus::kTruncated : RunRecordStatus::kSizeMismatch));
  }
}

TEST_CASE("run record: encode refuses a small buffer and null pointers, writing nothing") {
  const auto learner = learner_bytes(10);
  std::vector<std::uint8_t> out(kRunRecordHeaderBytes + 9, 0x55U);
  std::size_t written = 123;
  CHECK(encode_run_record(sample(), learner.data(), 10, out.data(), out.size(), &written) ==
        RunRecordStatus::kTruncated);
  CHECK(written == 0U);
  CHECK(std::all_of(out.begin(), out.end(), [](std::uint8_t b) { return b == 0x55U; }));
  CHECK(encode_run_record_header(sample(), 10, out.data(), kRunRecordHeaderBytes - 1) == RunRecordStatus::kTruncated);
  CHECK(out[0] == 0x55U);
  CHECK(encode_run_record(sample(), nullptr, 10, out.data(), out.size(), nullptr) ==
        RunRecordStatus::kInvalidArgument);
  CHECK(encode_run_record(sample(), nullptr, 0, out.data(), out.size(), nullptr) == RunRecordStatus::kOk);
  CHECK(encode_run_record(sample(), learner.data(), 10, nullptr, 100, nullptr) == RunRecordStatus::kInvalidArgument);
  CHECK(encode_run_record_header(sample(), std::size_t{0xFFFFFFFFU}, out.data(), out.size()) ==
        RunRecordStatus::kInvalidArgument);
  RunRecord r;
  const std::uint8_t* p = nullptr;
  std::size_t n = 0;
  CHECK(decode_run_record(nullptr, 10, 0, 0, &r, &p, &n) == RunRecordStatus::kInvalidArgument);
  CHECK(decode_run_record(out.data(), out.size(), 0, 0, nullptr, &p, &n) == RunRecordStatus::kInvalidArgument);
}

TEST_CASE("run record: every status has a name and a sentence") {
  for (int i = 0; i <= static_cast<int>(RunRecordStatus::kSizeMismatch); ++i) {
    const auto s = static_cast<RunRecordStatus>(i);
    CHECK(std::string(iwpgpe::port::run_record_status_name(s)) != "unknown");
    CHECK(std::string(iwpgpe::port::run_record_status_text(s)) != "unknown run record status");
  }
  CHECK(std::string(iwpgpe::port::run_record_status_name(RunRecordStatus::kWrongTask)) == "wrong_task");
  CHECK(std::string(iwpgpe::port::run_record_status_name(static_cast<RunRecordStatus>(200))) == "unknown");
}
