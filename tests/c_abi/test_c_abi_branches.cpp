// The C ABI's entry points on the edges the contract tests leave: a NULL
// storage, the policy requests on a live context (an evaluation trial leaves
// the learner byte for byte as it was, a learning one does not), NULL and
// out-of-range arguments of the queries on a live context, a save without a
// `written` pointer, and every status and phase name from the header's
// tables (issue 32, deliverable 1: every branch of lib/src/c/c_abi.cpp taken;
// ctest c_abi:branches:*).
#include <catch2/catch.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "c_abi_fixture.hpp"
#include "iwpgpe/control/phase.hpp"
#include "iwpgpe/status.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace {

using iwpgpe_c_test::Context;
using iwpgpe_c_test::small;

/// Runs `c` until a trial has completed and the tick after its record has
/// passed: nothing is pending in the learner then.
void run_past_next_record(Context& c) {
  c.run_trials(1);
  iwpgpe_output out = c.run(1);
  for (int i = 0; i < 20000 && out.phase != IWPGPE_PHASE_RECORD; ++i) { out = c.run(1); }
  REQUIRE(out.phase == IWPGPE_PHASE_RECORD);
  out = c.run(1);
  REQUIRE(out.phase != IWPGPE_PHASE_RECORD);
}

}  // namespace

TEST_CASE("iwpgpe_init with a NULL storage is refused and writes no context") {
  iwpgpe_config c = small(IWPGPE_TASK_REACHING, 4);
  iwpgpe_context* ctx = nullptr;
  CHECK(iwpgpe_init(nullptr, sizeof(iwpgpe_storage), &c, &ctx) == IWPGPE_INVALID_CONFIG);
  CHECK(ctx == nullptr);
}

TEST_CASE("C ABI: an evaluation of the mean leaves the learner unchanged, a learning trial changes it") {
  for (int task : {IWPGPE_TASK_REACHING, IWPGPE_TASK_CART_POLE}) {
    CAPTURE(task);
    Context live(small(task, 4));
    const std::vector<std::uint8_t> fresh = live.save();
    REQUIRE(iwpgpe_request_evaluation_of_mean(live.ctx) == IWPGPE_OK);
    run_past_next_record(live);
    CHECK(live.save() == fresh);  // no draw, no record: the same state
    CHECK(iwpgpe_discarded_rollouts(live.ctx) == 0u);
    REQUIRE(iwpgpe_request_learning(live.ctx) == IWPGPE_OK);
    run_past_next_record(live);
    CHECK(live.save() != fresh);  // a drawn θ and its return are in the learner
    CHECK(iwpgpe_status_count(live.ctx, IWPGPE_OK) > 0u);
  }
}

TEST_CASE("C ABI queries on a live context: NULL and out-of-range arguments give 0, a save without written works") {
  Context live(small(IWPGPE_TASK_REACHING, 4));
  live.run(50);
  float theta[IWPGPE_MAX_PARAMS] = {};
  CHECK(iwpgpe_mean(live.ctx, nullptr, IWPGPE_MAX_PARAMS) == 0u);
  CHECK(iwpgpe_mean(live.ctx, theta, IWPGPE_REACHING_PARAMS - 1u) == 0u);
  CHECK(iwpgpe_mean(live.ctx, theta, IWPGPE_MAX_PARAMS) == static_cast<std::size_t>(IWPGPE_REACHING_PARAMS));
  REQUIRE(iwpgpe_status_count(live.ctx, IWPGPE_OK) > 0u);
  CHECK(iwpgpe_status_count(live.ctx, -1) == 0u);
  CHECK(iwpgpe_status_count(live.ctx, IWPGPE_STATUS_COUNT) == 0u);

  const std::vector<std::uint8_t> with_written = live.save();
  std::vector<std::uint8_t> buffer(IWPGPE_CHECKPOINT_SIZE, 0xA5u);
  CHECK(iwpgpe_save(live.ctx, buffer.data(), buffer.size(), nullptr) == IWPGPE_OK);
  REQUIRE(with_written.size() <= buffer.size());
  CHECK(std::memcmp(buffer.data(), with_written.data(), with_written.size()) == 0);
}

TEST_CASE("iwpgpe_status_name and iwpgpe_phase_name: every row of the header's tables, unknown outside") {
  int statuses = 0;
#define IWPGPE_CHECK_STATUS_NAME_(name, value, cpp, text, doc)                                        \
  CHECK(std::string(iwpgpe_status_name(name)) == text);                                               \
  CHECK(std::string(iwpgpe_status_name(name)) == iwpgpe::status_name(iwpgpe::Status::cpp));          \
  ++statuses;
  IWPGPE_STATUS_TABLE(IWPGPE_CHECK_STATUS_NAME_)
#undef IWPGPE_CHECK_STATUS_NAME_
  CHECK(statuses == IWPGPE_STATUS_COUNT);
  int phases = 0;
#define IWPGPE_CHECK_PHASE_NAME_(name, value, cpp, text, doc)                                                      \
  CHECK(std::string(iwpgpe_phase_name(name)) == text);                                                             \
  CHECK(std::string(iwpgpe_phase_name(name)) == iwpgpe::control::phase_name(iwpgpe::control::Phase::cpp));        \
  ++phases;
  IWPGPE_PHASE_TABLE(IWPGPE_CHECK_PHASE_NAME_)
#undef IWPGPE_CHECK_PHASE_NAME_
  CHECK(phases == IWPGPE_PHASE_COUNT);
  for (int outside : {-1, static_cast<int>(IWPGPE_STATUS_COUNT), 255, 256}) {
    CHECK(std::string(iwpgpe_status_name(outside)) == "unknown");
  }
  for (int outside : {-1, static_cast<int>(IWPGPE_PHASE_COUNT), 255, 256}) {
    CHECK(std::string(iwpgpe_phase_name(outside)) == "unknown");
  }
}
