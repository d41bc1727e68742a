// RamFlash: NOR semantics (erase to 0xFF, program ANDs), alignment and range
// checks, the ECC-style strict mode, the power-cut injector (after K
// programmed bytes, at an erase; no damage or partial garbage) and the
// device faults the store tests rely on.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>

#include "iwpgpe/port/ram_flash.hpp"

using iwpgpe::Status;
using iwpgpe::port::PowerCutDamage;
using iwpgpe::port::RamFlash;

namespace {

using Flash = RamFlash<64, 4, 4>;  // 4 sectors of 64 bytes, 4-byte program unit

bool all_bytes(const std::uint8_t* p, std::size_t n, std::uint8_t v) {
  for (std::size_t i = 0; i < n; ++i) {
    if (p[i] != v) { return false; }
  }
  return true;
}

}  // namespace

TEST_CASE("ram flash: starts erased, erase sets a sector to 0xFF and only that sector") {
  Flash f;
  CHECK(f.size_bytes() == 256U);
  CHECK(all_bytes(f.data(), 256, 0xFF));
  std::memset(f.data(), 0x00, 256);
  REQUIRE(f.erase(2) == Status::kOk);
  CHECK(all_bytes(f.data() + 128, 64, 0xFF));
  CHECK(all_bytes(f.data(), 128, 0x00));
  CHECK(all_bytes(f.data() + 192, 64, 0x00));
  CHECK(f.erase(4) == Status::kOutOfRange);
  CHECK(f.counters().erases == 1U);
  CHECK(f.counters().rejected_calls == 1U);
}

TEST_CASE("ram flash: program only clears bits, programming over programmed bytes ANDs them") {
  Flash f;
  const std::uint8_t a[4] = {0xF0, 0x0F, 0xAA, 0xFF};
  const std::uint8_t b[4] = {0x3C, 0xFF, 0x55, 0x00};
  REQUIRE(f.program(8, a, 4) == Status::kOk);
  REQUIRE(f.program(8, b, 4) == Status::kOk);
  std::uint8_t r[4] = {};
  REQUIRE(f.read(8, r, 4) == Status::kOk);
  CHECK(r[0] == 0x30);
  CHECK(r[1] == 0x0F);
  CHECK(r[2] == 0x00);
  CHECK(r[3] == 0x00);
  CHECK(f.counters().bytes_programmed == 8U);
}

TEST_CASE("ram flash: program needs whole units inside the device, read takes any range inside it") {
  Flash f;
  const std::uint8_t d[8] = {};
  std::uint8_t r[8] = {};
  CHECK(f.program(2, d, 4) == Status::kInvalidConfig);
  CHECK(f.program(4, d, 6) == Status::kInvalidConfig);
  CHECK(f.program(252, d, 8) == Status::kOutOfRange);
  CHECK(f.program(0, nullptr, 4) == Status::kInvalidConfig);
  CHECK(f.read(3, r, 5) == Status::kOk);
  CHECK(f.read(250, r, 8) == Status::kOutOfRange);
  CHECK(f.counters().rejected_calls == 5U);
  CHECK(all_bytes(f.data(), 256, 0xFF));
}

TEST_CASE("ram flash: with require_erased, programming a unit that is not erased is refused, nothing written") {
  Flash f;
  f.set_require_erased(true);
  const std::uint8_t a[4] = {0xF0, 0xF0, 0xF0, 0xF0};
  const std::uint8_t b[8] = {0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F};
  REQUIRE(f.program(4, a, 4) == Status::kOk);
  CHECK(f.program(0, b, 8) == Status::kStorageError);
  CHECK(f.data()[0] == 0xFF);  // the erased unit before it is not written either
  CHECK(f.data()[4] == 0xF0);
  REQUIRE(f.erase(0) == Status::kOk);
  CHECK(f.program(0, b, 8) == Status::kOk);
}

TEST_CASE("ram flash: a power cut after K programmed bytes, counted across calls, then the device is off") {
  Flash f;
  std::uint8_t d[16];
  for (std::size_t i = 0; i < 16; ++i) { d[i] = static_cast<std::uint8_t>(i); }
  f.cut_power_after_programmed_bytes(10, PowerCutDamage::kNone);
  REQUIRE(f.program(0, d, 8) == Status::kOk);          // bytes 1..8
  CHECK(f.program(8, d + 8, 8) == Status::kStorageError);  // bytes 9, 10, then the cut
  CHECK_FALSE(f.powered());
  CHECK(std::memcmp(f.data(), d, 10) == 0);
  CHECK(all_bytes(f.data() + 10, 6, 0xFF));  // the cut byte and the rest of the call: not written
  // Off: nothing works, nothing changes.
  std::uint8_t r[4] = {1, 2, 3, 4};
  CHECK(f.program(16, d, 4) == Status::kStorageError);
  CHECK(f.erase(0) == Status::kStorageError);
  CHECK(f.read(0, r, 4) == Status::kStorageError);
  CHECK(all_bytes(f.data() + 16, 4, 0xFF));
  CHECK(f.data()[0] == 0x00);
  CHECK(f.counters().power_cuts == 1U);
  // The reboot.
  f.power_on();
  CHECK(f.powered());
  CHECK(f.read(0, r, 4) == Status::kOk);
  CHECK(f.program(16, d, 4) == Status::kOk);  // disarmed: no second cut
}

TEST_CASE("ram flash: a cut at K = 0 interrupts the very next programmed byte") {
  Flash f;
  const std::uint8_t d[4] = {0, 0, 0, 0};
  f.cut_power_after_programmed_bytes(0, PowerCutDamage::kNone);
  CHECK(f.program(0, d, 4) == Status::kStorageError);
  CHECK(all_bytes(f.data(), 4, 0xFF));
}

TEST_CASE("ram flash: partial damage gives the cut byte a random subset of its 0-bits, no other change") {
  // Over many seeds: the cut byte keeps every bit the target keeps, loses
  // only bits the target clears, and all three outcomes (none, some, all of
  // them) occur.
  const std::uint8_t target[4] = {0x12, 0x00, 0xA5, 0x3C};
  int untouched = 0;
  int partial = 0;
  int complete = 0;
  for (std::uint32_t seed = 1; seed <= 400; ++seed) {
    Flash f;
    f.cut_power_after_programmed_bytes(2, PowerCutDamage::kPartial, seed);
    REQUIRE(f.program(0, target, 4) == Status::kStorageError);
    const std::uint8_t got = f.data()[2];
    REQUIRE(static_cast<std::uint8_t>(got & target[2]) == target[2]);  // target's 1-bits stay 1
    REQUIRE(f.data()[0] == target[0]);
    REQUIRE(f.data()[1] == target[1]);
    REQUIRE(f.data()[3] == 0xFF);
    if (got == 0xFF) {
      ++untouched;
    } else if (got == target[2]) {
      ++complete;
    } else {
      ++partial;
    }
  }
  CHECK(untouched > 0);
  CHECK(partial > 0);
  CHECK(complete > 0);
}

TEST_CASE("ram flash: a power cut at an erase leaves the sector untouched, or with random bits set") {
  Flash f;
  std::memset(f.data(), 0x00, 256);
  f.cut_power_at_erase(1, PowerCutDamage::kNone);
  REQUIRE(f.erase(0) == Status::kOk);             // the first erase completes
  CHECK(f.erase(1) == Status::kStorageError);     // the second is cut
  CHECK(all_bytes(f.data() + 64, 64, 0x00));
  CHECK_FALSE(f.powered());
  f.power_on();

  std::memset(f.data(), 0x5A, 256);
  f.cut_power_at_erase(0, PowerCutDamage::kPartial, 7);
  CHECK(f.erase(3) == Status::kStorageError);
  int changed = 0;
  for (std::size_t i = 192; i < 256; ++i) {
    REQUIRE(static_cast<std::uint8_t>(f.data()[i] | 0x5A) == f.data()[i]);  // bits only set
    changed += f.data()[i] != 0x5A ? 1 : 0;
  }
  CHECK(changed > 0);
  CHECK(all_bytes(f.data(), 192, 0x5A));
}

TEST_CASE("ram flash: injected device faults: erase refused, program stopped at a byte, bits stuck at one") {
  Flash f;
  std::memset(f.data(), 0x00, 64);
  f.fail_erase(0);
  CHECK(f.erase(0) == Status::kStorageError);
  CHECK(all_bytes(f.data(), 64, 0x00));
  CHECK(f.erase(1) == Status::kOk);

  const std::uint8_t d[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  f.fail_program_at(70);
  CHECK(f.program(64, d, 8) == Status::kStorageError);
  CHECK(all_bytes(f.data() + 64, 6, 0x00));
  CHECK(all_bytes(f.data() + 70, 2, 0xFF));

  f.stick_bits_at_one(129, 0x81);
  CHECK(f.program(128, d, 4) == Status::kOk);  // silently wrong
  CHECK(f.data()[129] == 0x81);
  CHECK(f.data()[128] == 0x00);
  CHECK(f.counters().device_errors == 2U);

  f.clear_faults();
  CHECK(f.erase(0) == Status::kOk);
  CHECK(f.program(72, d, 4) == Status::kOk);
}

// ---- the start/poll form and the latency in polls -------------------------

using iwpgpe::port::FlashPoll;

TEST_CASE("ram flash: with latency 0 an operation ends inside its start, poll then repeats its outcome") {
  Flash f;
  std::uint8_t d[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CHECK(f.poll() == FlashPoll::kDone);  // nothing ever started
  REQUIRE(f.start_program(0, d, 8) == Status::kOk);
  CHECK_FALSE(f.busy());
  CHECK(std::memcmp(f.data(), d, 8) == 0);
  CHECK(f.poll() == FlashPoll::kDone);
  CHECK(f.poll() == FlashPoll::kDone);
  f.fail_erase(1);
  REQUIRE(f.start_erase(1) == Status::kOk);
  CHECK(f.poll() == FlashPoll::kFailed);
  CHECK(f.poll() == FlashPoll::kFailed);
  CHECK(f.counters().busy_polls == 0U);
}

TEST_CASE("ram flash: an erase of latency 3 ends at the third poll, the sector changes only then") {
  Flash f;
  std::uint8_t z[64] = {};
  REQUIRE(f.program(64, z, 64) == Status::kOk);
  f.set_latency_polls(3, 2);
  REQUIRE(f.start_erase(1) == Status::kOk);
  CHECK(f.busy());
  CHECK(f.poll() == FlashPoll::kBusy);
  CHECK(all_bytes(f.data() + 64, 64, 0x00));
  CHECK(f.poll() == FlashPoll::kBusy);
  CHECK(all_bytes(f.data() + 64, 64, 0x00));
  CHECK(f.poll() == FlashPoll::kDone);
  CHECK(all_bytes(f.data() + 64, 64, 0xFF));
  CHECK_FALSE(f.busy());
  CHECK(f.counters().busy_polls == 2U);
  CHECK(f.counters().erases == 1U);
}

TEST_CASE("ram flash: while an operation runs, another start and a read are refused, the image unchanged") {
  Flash f;
  f.set_latency_polls(2, 2);
  std::uint8_t d[4] = {0, 0, 0, 0};
  std::uint8_t r[4] = {9, 9, 9, 9};
  REQUIRE(f.start_program(0, d, 4) == Status::kOk);
  CHECK(f.start_program(4, d, 4) == Status::kInvalidConfig);
  CHECK(f.start_erase(2) == Status::kInvalidConfig);
  CHECK(f.read(0, r, 4) == Status::kInvalidConfig);
  CHECK(r[0] == 9);
  CHECK(all_bytes(f.data(), 8, 0xFF));
  CHECK(f.poll() == FlashPoll::kBusy);
  CHECK(f.poll() == FlashPoll::kDone);
  CHECK(all_bytes(f.data(), 4, 0x00));
  CHECK(all_bytes(f.data() + 4, 4, 0xFF));
  CHECK(f.counters().rejected_calls == 3U);
}

TEST_CASE("ram flash: the synchronous calls poll through the latency and behave as with latency 0") {
  Flash f;
  f.set_latency_polls(5, 4);
  std::uint8_t d[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CHECK(f.program(8, d, 8) == Status::kOk);
  CHECK(std::memcmp(f.data() + 8, d, 8) == 0);
  CHECK(f.erase(0) == Status::kOk);
  CHECK(all_bytes(f.data(), 64, 0xFF));
  f.fail_program_at(3);
  CHECK(f.program(0, d, 8) == Status::kStorageError);
  CHECK(std::memcmp(f.data(), d, 3) == 0);
  CHECK(f.counters().busy_polls == 3U + 4U + 3U);  // latency L: L - 1 busy polls, the L-th ends it
  CHECK(f.program(1, d, 4) == Status::kInvalidConfig);  // argument errors from the start, at once
  CHECK(f.erase(9) == Status::kOutOfRange);
}

TEST_CASE("ram flash: a power cut armed inside a program of latency 3 lands at its last poll") {
  Flash f;
  f.set_latency_polls(0, 3);
  std::uint8_t d[8] = {};
  f.cut_power_after_programmed_bytes(5, PowerCutDamage::kNone);
  REQUIRE(f.start_program(0, d, 8) == Status::kOk);
  CHECK(f.poll() == FlashPoll::kBusy);
  CHECK(f.poll() == FlashPoll::kBusy);
  CHECK(all_bytes(f.data(), 8, 0xFF));
  CHECK(f.poll() == FlashPoll::kFailed);
  CHECK_FALSE(f.powered());
  CHECK(all_bytes(f.data(), 5, 0x00));
  CHECK(all_bytes(f.data() + 5, 3, 0xFF));
  f.power_on();
  CHECK(f.poll() == FlashPoll::kDone);
}

TEST_CASE("ram flash: cut_power_now in a program programs the share of its elapsed polls, in an erase damages it") {
  Flash f;
  f.set_latency_polls(4, 4);
  std::uint8_t d[16] = {};
  REQUIRE(f.start_program(0, d, 16) == Status::kOk);
  CHECK(f.poll() == FlashPoll::kBusy);  // 1 of 4 polls elapsed: 4 of 16 bytes
  f.cut_power_now(PowerCutDamage::kNone);
  CHECK_FALSE(f.powered());
  CHECK_FALSE(f.busy());
  CHECK(all_bytes(f.data(), 4, 0x00));
  CHECK(all_bytes(f.data() + 4, 12, 0xFF));
  CHECK(f.poll() == FlashPoll::kFailed);
  CHECK(f.counters().power_cuts == 1U);
  f.power_on();
  // An erase cut at once with kNone leaves the sector untouched.
  REQUIRE(f.start_erase(0) == Status::kOk);
  f.cut_power_now(PowerCutDamage::kNone);
  CHECK(all_bytes(f.data(), 4, 0x00));
  CHECK(f.counters().erases == 0U);
  f.power_on();
  // With kPartial: random bits set, not a full erase (seeded: reproducible).
  REQUIRE(f.start_erase(0) == Status::kOk);
  f.cut_power_now(PowerCutDamage::kPartial, 7);
  CHECK_FALSE(all_bytes(f.data(), 4, 0x00));
  CHECK_FALSE(all_bytes(f.data(), 64, 0xFF));
  // No operation running: only the power goes.
  f.power_on();
  const std::uint8_t before = f.data()[10];
  f.cut_power_now(PowerCutDamage::kPartial, 3);
  CHECK_FALSE(f.powered());
  CHECK(f.data()[10] == before);
}
