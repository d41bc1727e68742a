// The run record's encode and decode never touch the heap: round trips and
// every refusal, counted with the malloc family wrapped at link time.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <vector>

#include "alloc_counter.hpp"
#include "iwpgpe/port/run_record.hpp"

using iwpgpe::port::RunRecord;
using iwpgpe::port::RunRecordStatus;
using iwpgpe_test::AllocationWindow;

namespace {
constexpr std::size_t kLearnerBytes = 4000;
std::uint8_t g_learner[kLearnerBytes];
std::uint8_t g_record[iwpgpe::port::kRunRecordHeaderBytes + kLearnerBytes];
}  // namespace

TEST_CASE("run record no-alloc: the allocation counter sees an allocation (so the check below can fail)") {
  AllocationWindow window;
  std::vector<int> v(100, 1);
  CHECK(window.allocations() >= 1U);
  CHECK(v[99] == 1);
}

TEST_CASE("run record no-alloc: encode, decode and every refusal allocate nothing") {
  int ok = 0;
  AllocationWindow window;
  for (std::uint32_t i = 0; i < 100; ++i) {
    RunRecord r;
    r.task = static_cast<std::uint16_t>(i % 2U);
    r.fingerprint = i;
    r.rows = i;
    r.trials = 3 * i;
    std::memset(g_learner, static_cast<int>(i), sizeof g_learner);
    std::size_t written = 0;
    ok += iwpgpe::port::encode_run_record(r, g_learner, sizeof g_learner, g_record, sizeof g_record, &written) ==
          RunRecordStatus::kOk;
    RunRecord back;
    const std::uint8_t* learner = nullptr;
    std::size_t n = 0;
    ok += iwpgpe::port::decode_run_record(g_record, written, r.task, i, &back, &learner, &n) ==
              RunRecordStatus::kOk &&
          back.trials == 3 * i && n == kLearnerBytes && learner[7] == static_cast<std::uint8_t>(i);
    ok += iwpgpe::port::decode_run_record(g_record, written, r.task, i + 1, &back, &learner, &n) ==
          RunRecordStatus::kFingerprintMismatch;
    ok += iwpgpe::port::decode_run_record(g_record, written - 1, r.task, i, &back, &learner, &n) ==
          RunRecordStatus::kSizeMismatch;
    ok += iwpgpe::port::decode_run_record(g_record, 10, r.task, i, &back, &learner, &n) == RunRecordStatus::kTruncated;
    ok += iwpgpe::port::encode_run_record(r, g_learner, sizeof g_learner, g_record, 100, &written) ==
          RunRecordStatus::kTruncated;
  }
  CHECK(window.allocations() == 0U);
  CHECK(ok == 600);
}
