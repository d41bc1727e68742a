// The C ABI's checkpoints: iwpgpe_save / iwpgpe_load move a context's
// learning state to another context (a restarted controller) so that it
// learns on exactly as the saved one would; a bad blob is refused with its
// reason and the context keeps running untouched.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "c_abi_fixture.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace {

using iwpgpe_c_test::Context;
using iwpgpe_c_test::small;

}  // namespace

TEST_CASE("checkpoint sizes per task", "[checkpoint]") {
  CHECK(iwpgpe_checkpoint_size(IWPGPE_TASK_REACHING) == IWPGPE_REACHING_CHECKPOINT_SIZE);
  CHECK(iwpgpe_checkpoint_size(IWPGPE_TASK_CART_POLE) == IWPGPE_CART_POLE_CHECKPOINT_SIZE);
  CHECK(iwpgpe_checkpoint_size(IWPGPE_TASK_COUNT) == 0u);
  CHECK(iwpgpe_checkpoint_size(-1) == 0u);
}

TEST_CASE("a context loaded from another's checkpoint learns on exactly as that one", "[checkpoint]") {
  for (int task : {IWPGPE_TASK_REACHING, IWPGPE_TASK_CART_POLE}) {
    CAPTURE(task);
    const iwpgpe_config c = small(task, 6);
    Context a(c);
    a.run_trials(9);  // several updates (N = 2), a ring that holds 6
    // Saved on the record tick of that trial (after the homing that
    // confirmed it): nothing is pending, so the saved state is complete and
    // a restarted context draws next what `a` draws next.
    while (a.run(1).phase != IWPGPE_PHASE_RECORD) {}
    const std::vector<std::uint8_t> saved = a.save();
    REQUIRE(saved.size() == iwpgpe_checkpoint_size(task));

    Context b(c);  // the restarted controller
    REQUIRE(iwpgpe_load(b.ctx, saved.data(), saved.size()) == IWPGPE_OK);
    CHECK((b.save() == saved));
    a.run_trials(8);
    b.run_trials(8);
    const std::vector<std::uint8_t> a_end = a.save();
    CHECK((b.save() == a_end));
    CHECK_FALSE((a_end == saved));  // it did learn on
  }
}

TEST_CASE("loading mid-trial discards that trial and disarms, saving mid-trial loses only it", "[checkpoint]") {
  const iwpgpe_config c = small(IWPGPE_TASK_REACHING, 6);
  Context a(c);
  a.run(400);
  iwpgpe_output out = a.run(1);
  while (out.phase != IWPGPE_PHASE_ROLLOUT) { out = a.run(1); }
  const std::vector<std::uint8_t> mid = a.save();  // the running trial is not in it
  out = a.run(1);
  CHECK(out.phase == IWPGPE_PHASE_ROLLOUT);        // saving did not disturb it
  const std::uint32_t discarded = iwpgpe_discarded_rollouts(a.ctx);
  REQUIRE(iwpgpe_load(a.ctx, mid.data(), mid.size()) == IWPGPE_OK);
  CHECK(iwpgpe_discarded_rollouts(a.ctx) == discarded + 1u);
  const iwpgpe_input in = a.plant.input(1);
  iwpgpe_tick(a.ctx, &in, &out);
  CHECK(out.phase == IWPGPE_PHASE_FAULT);
  CHECK(out.fault_reason == IWPGPE_DISABLED);
  out = a.run(600);  // re-armed by the enable edge, homes, learns on
  CHECK(iwpgpe_status_count(a.ctx, IWPGPE_OK) > 0u);
  CHECK(out.phase != IWPGPE_PHASE_FAULT);
}

TEST_CASE("a bad checkpoint is refused with its reason and the context runs on untouched", "[checkpoint]") {
  const iwpgpe_config c = small(IWPGPE_TASK_REACHING, 6);
  Context a(c);
  a.run(800);
  std::vector<std::uint8_t> good = a.save();
  Context other(small(IWPGPE_TASK_CART_POLE, 6));
  const std::vector<std::uint8_t> cart_pole = other.save();
  const iwpgpe_output before_out = a.run(1);
  const std::vector<std::uint8_t> before = a.save();

  CHECK(iwpgpe_load(a.ctx, cart_pole.data(), cart_pole.size()) == IWPGPE_SHAPE_MISMATCH);
  CHECK(iwpgpe_load(a.ctx, good.data(), good.size() - 1u) == IWPGPE_TRUNCATED);
  CHECK(iwpgpe_load(a.ctx, nullptr, good.size()) == IWPGPE_TRUNCATED);
  std::vector<std::uint8_t> flipped = good;
  flipped[1000] ^= 0x10u;
  CHECK(iwpgpe_load(a.ctx, flipped.data(), flipped.size()) == IWPGPE_CORRUPT_DATA);
  std::vector<std::uint8_t> newer = good;
  newer[4] = 9u;
  CHECK(iwpgpe_load(a.ctx, newer.data(), newer.size()) == IWPGPE_VERSION_MISMATCH);
  CHECK(a.save() == before);
  const iwpgpe_output after_out = a.run(1);
  CHECK(after_out.phase == before_out.phase);  // not disarmed

  std::size_t written = 99;
  std::vector<std::uint8_t> small_buffer(100);
  CHECK(iwpgpe_save(a.ctx, small_buffer.data(), small_buffer.size(), &written) == IWPGPE_TRUNCATED);
  CHECK(written == 0u);
  CHECK(iwpgpe_save(a.ctx, nullptr, 0, &written) == IWPGPE_TRUNCATED);
  CHECK(iwpgpe_save(nullptr, good.data(), good.size(), &written) == IWPGPE_INVALID_CONFIG);
  CHECK(iwpgpe_load(nullptr, good.data(), good.size()) == IWPGPE_INVALID_CONFIG);
  CHECK(std::string(iwpgpe_status_name(IWPGPE_SHAPE_MISMATCH)) == "shape_mismatch");
}

TEST_CASE("the sliced save gives iwpgpe_save's bytes, for every piece size, and is the state at its begin",
          "[checkpoint]") {
  for (int task : {IWPGPE_TASK_REACHING, IWPGPE_TASK_CART_POLE}) {
    CAPTURE(task);
    const iwpgpe_config c = small(task, 6);
    Context a(c);
    a.run_trials(7);
    a.run(37);
    const std::vector<std::uint8_t> whole = a.save();
    const std::size_t size = whole.size();
    for (const std::size_t piece : {std::size_t{1}, std::size_t{3}, std::size_t{256}, std::size_t{2048}, size - 4,
                                    size, size * 2}) {
      CAPTURE(piece);
      std::vector<std::uint8_t> buf(size, 0xA5);
      iwpgpe_save_job job;
      REQUIRE(iwpgpe_save_begin(a.ctx, buf.data(), buf.size(), &job) == IWPGPE_OK);
      std::size_t written = 1;
      std::size_t steps = 0;
      while (written == 0U || steps == 0U) {
        REQUIRE(iwpgpe_save_step(&job, piece, &written) == IWPGPE_OK);
        ++steps;
        REQUIRE(steps <= size);
      }
      CHECK(written == size);
      CHECK(steps == std::max<std::size_t>(1U, (size - 4U + piece - 1U) / piece));
      CHECK((buf == whole));
      REQUIRE(iwpgpe_save_step(&job, piece, &written) == IWPGPE_OK);  // complete: stays complete
      CHECK(written == size);
    }
    // The snapshot is taken at begin: the learner running on in between
    // does not change the bytes.
    std::vector<std::uint8_t> buf(size);
    iwpgpe_save_job job;
    REQUIRE(iwpgpe_save_begin(a.ctx, buf.data(), buf.size(), &job) == IWPGPE_OK);
    std::size_t written = 0;
    REQUIRE(iwpgpe_save_step(&job, 1000, &written) == IWPGPE_OK);
    a.run_trials(4);  // an update in between
    CHECK_FALSE((a.save() == whole));
    while (written == 0U) { REQUIRE(iwpgpe_save_step(&job, 1000, &written) == IWPGPE_OK); }
    CHECK((buf == whole));
  }
}

TEST_CASE("the sliced save runs to completion with written NULL, as documented", "[checkpoint]") {
  const iwpgpe_config c = small(IWPGPE_TASK_REACHING, 6);
  Context a(c);
  a.run_trials(5);
  const std::vector<std::uint8_t> whole = a.save();
  std::vector<std::uint8_t> buf(whole.size(), 0xA5);
  iwpgpe_save_job job;
  REQUIRE(iwpgpe_save_begin(a.ctx, buf.data(), buf.size(), &job) == IWPGPE_OK);
  std::size_t steps = 0;
  while (job.state != 2U) {
    REQUIRE(iwpgpe_save_step(&job, 4096, nullptr) == IWPGPE_OK);
    REQUIRE(++steps <= whole.size());
  }
  CHECK(steps == (whole.size() - 4U + 4095U) / 4096U);
  CHECK((buf == whole));
  REQUIRE(iwpgpe_save_step(&job, 4096, nullptr) == IWPGPE_OK);  // complete: stays complete
  CHECK((buf == whole));
  CHECK(iwpgpe_save_step(nullptr, 64, nullptr) == IWPGPE_INVALID_CONFIG);
}

TEST_CASE("the sliced save refuses what iwpgpe_save refuses, and a step without a job", "[checkpoint]") {
  const iwpgpe_config c = small(IWPGPE_TASK_REACHING, 6);
  Context a(c);
  std::vector<std::uint8_t> buf(iwpgpe_checkpoint_size(IWPGPE_TASK_REACHING));
  iwpgpe_save_job job;
  std::size_t written = 7;
  CHECK(iwpgpe_save_begin(a.ctx, buf.data(), buf.size(), nullptr) == IWPGPE_INVALID_CONFIG);
  CHECK(iwpgpe_save_begin(nullptr, buf.data(), buf.size(), &job) == IWPGPE_INVALID_CONFIG);
  CHECK(job.state == 0U);
  CHECK(iwpgpe_save_step(&job, 64, &written) == IWPGPE_INVALID_CONFIG);
  CHECK(written == 0U);
  CHECK(iwpgpe_save_begin(a.ctx, buf.data(), buf.size() - 1, &job) == IWPGPE_TRUNCATED);
  CHECK(job.state == 0U);
  CHECK(iwpgpe_save_begin(a.ctx, nullptr, buf.size(), &job) == IWPGPE_TRUNCATED);
  CHECK(iwpgpe_save_step(nullptr, 64, &written) == IWPGPE_INVALID_CONFIG);
  REQUIRE(iwpgpe_save_begin(a.ctx, buf.data(), buf.size(), &job) == IWPGPE_OK);
  CHECK(iwpgpe_save_step(&job, 0, &written) == IWPGPE_INVALID_CONFIG);
  CHECK(job.crc_done == 0U);
}
