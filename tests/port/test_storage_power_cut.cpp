// The power-cut test: the two-slot store's save is interrupted at
// every byte offset of what it programs (and at each of its erases); after
// the "reboot" (power back, a new store object over the same flash) load
// returns exactly the last complete blob — or the new one, but only once the
// cut came after the header CRC began to be programmed — never anything
// else, never an error while an intact older record exists; and a save
// after the reboot succeeds and is what load then returns.
//
// Each cut starts from the same flash image (a memcpy of a snapshot), so
// every case is the same save interrupted at a different point.
//
// The same sweeps run the sliced save (begin_save + one step() per tick) on
// a flash with erase / program latency, and a second sweep cuts the power
// after every step of the sliced save (cut_power_now: in the middle of the
// flash operation that step started, or between operations).
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

#include "iwpgpe/port/ram_flash.hpp"
#include "iwpgpe/port/two_slot_store.hpp"
#include "storage_support.hpp"

using namespace storage_test;  // Status, RamFlash, TwoSlotStore, PowerCutDamage, make_blob (storage_support.hpp)

namespace {

struct SweepResult {
  std::size_t cuts = 0;             // interrupted saves checked
  std::size_t program_bytes = 0;    // bytes the save programs (cut points 0 .. program_bytes - 1)
  std::size_t erases = 0;           // erases the save does
  std::size_t program_calls = 0;    // program() calls the save makes
  std::size_t new_after_cut = 0;    // cuts after which the new blob was loaded
  std::size_t first_new_cut = 0;    // smallest K (damage kNone) after which the new blob was loaded
  std::size_t failures = 0;
  std::string first_failure;
};

enum class Before { kThreeSaves, kNothing };
// How the interrupted save runs: save(), or the sliced save on a flash whose
// erase takes 3 polls and program 2 (the latency is set for it only).
enum class Mode { kSync, kSliced };
constexpr std::uint32_t kSlicedErasePolls = 3;
constexpr std::uint32_t kSlicedProgramPolls = 2;

template <class Store>
Status run_save(Mode mode, Store& s, const std::uint8_t* data, std::size_t size) {
  return mode == Mode::kSync ? s.save(data, size) : sliced_save(s, data, size);
}

// `prev_size` / `new_size`: the committed blobs' and the interrupted save's
// lengths. kNothing: the interrupted save is the flash's first.
template <class Flash, class Store>
SweepResult sweep(Flash& flash, std::uint8_t* snapshot, std::uint8_t* buf, std::uint8_t* prev, std::uint8_t* next,
                  std::uint8_t* after, std::size_t prev_size, std::size_t new_size, Before before,
                  bool both_damages, std::size_t post_save_stride, Mode mode = Mode::kSync) {
  SweepResult r;
  auto fail = [&r](const std::string& what) {
    if (r.failures++ == 0) { r.first_failure = what; }
  };
  flash.erase_all();
  flash.set_require_erased(true);
  make_blob(3, prev, prev_size);
  make_blob(4, next, new_size);
  make_blob(5, after, new_size);
  if (before == Before::kThreeSaves) {
    Store s(flash);
    for (std::uint32_t id = 1; id <= 3; ++id) {
      make_blob(id, buf, prev_size);
      REQUIRE(s.save(buf, prev_size) == Status::kOk);
    }
  }
  std::memcpy(snapshot, flash.data(), Flash::kSizeBytes);
  if (mode == Mode::kSliced) { flash.set_latency_polls(kSlicedErasePolls, kSlicedProgramPolls); }

  // The uninterrupted save, to learn how much it programs and erases.
  {
    const auto c0 = flash.counters();
    Store s(flash);
    REQUIRE(run_save(mode, s, next, new_size) == Status::kOk);
    r.program_bytes = flash.counters().bytes_programmed - c0.bytes_programmed;
    r.erases = flash.counters().erases - c0.erases;
    r.program_calls = flash.counters().programs - c0.programs;
  }
  // The store the interrupted saves run on: like the controller's, it has
  // loaded at boot (so its save goes straight to the write; a failed save
  // keeps what it knows, and every cut starts from the same image).
  std::memcpy(flash.data(), snapshot, Flash::kSizeBytes);
  Store primed(flash);
  {
    std::size_t n = 0;
    REQUIRE(primed.load(buf, Store::kMaxBlobBytes, &n) ==
            (before == Before::kThreeSaves ? Status::kOk : Status::kNoData));
  }
  const std::size_t unit = flash.program_unit_bytes();
  const std::size_t payload_programmed = (new_size + unit - 1) / unit * unit;
  REQUIRE(r.program_bytes == payload_programmed + Store::kHeaderRegionBytes);
  // The new record can only be valid once its header CRC (header bytes
  // 16..19, programmed after the payload and header bytes 0..15) has begun.
  const std::size_t commit_lower = payload_programmed + 16;
  r.first_new_cut = r.program_bytes + 1;

  // After a cut: power back, a new store; check the load, then a save.
  auto reboot_and_check = [&](std::size_t k, bool may_be_new, bool must_be_new, bool save_after,
                              const char* where) {
    flash.power_on();
    Store s(flash);
    std::size_t n = 0;
    const Status st = s.load(buf, Store::kMaxBlobBytes, &n);
    const bool is_prev = before == Before::kThreeSaves && st == Status::kOk && n == prev_size &&
                         std::memcmp(buf, prev, n) == 0;
    const bool is_new = st == Status::kOk && n == new_size && std::memcmp(buf, next, n) == 0;
    const bool nothing = before == Before::kNothing && (st == Status::kNoData || st == Status::kCorruptData);
    std::ostringstream o;
    o << where << " K=" << k << ": load " << iwpgpe::status_name(st) << " n=" << n;
    if (!(is_prev || is_new || nothing)) { fail(o.str() + " (neither the previous nor the new blob)"); }
    if (is_new && !may_be_new) { fail(o.str() + " (the new blob before its commit point)"); }
    if (!is_new && must_be_new) { fail(o.str() + " (the completed save was lost)"); }
    if (is_new) { ++r.new_after_cut; }
    if (save_after) {
      if (run_save(mode, s, after, new_size) != Status::kOk) { fail(o.str() + ": the save after the reboot failed"); }
      Store t(flash);
      const Status st2 = t.load(buf, Store::kMaxBlobBytes, &n);
      if (st2 != Status::kOk || n != new_size || std::memcmp(buf, after, n) != 0) {
        fail(o.str() + ": the save after the reboot did not load back");
      }
    }
    return is_new;
  };

  // Cuts at each erase of the save.
  for (std::size_t e = 0; e < r.erases; ++e) {
    for (const PowerCutDamage d : {PowerCutDamage::kNone, PowerCutDamage::kPartial}) {
      std::memcpy(flash.data(), snapshot, Flash::kSizeBytes);
      flash.cut_power_at_erase(e, d, static_cast<std::uint32_t>(e + 1));
      if (run_save(mode, primed, next, new_size) != Status::kStorageError || flash.powered()) {
        fail("erase " + std::to_string(e) + ": the cut save did not fail");
      }
      reboot_and_check(e, false, false, true, "erase cut");
      ++r.cuts;
    }
  }

  // Cuts after every programmed byte K (K = program_bytes: the save completes).
  for (std::size_t k = 0; k <= r.program_bytes; ++k) {
    const bool completes = k == r.program_bytes;
    for (int pass = 0; pass < (both_damages ? 2 : 1); ++pass) {
      // One damage per K (alternating) or both.
      const PowerCutDamage d = (both_damages ? pass == 1 : k % 2U == 1U) ? PowerCutDamage::kPartial
                                                                         : PowerCutDamage::kNone;
      std::memcpy(flash.data(), snapshot, Flash::kSizeBytes);
      flash.cut_power_after_programmed_bytes(k, d, static_cast<std::uint32_t>(k * 2654435761U + 1U));
      // (The save that completes would move `primed` on: a fresh store then.)
      Store fresh(flash);
      const Status st = run_save(mode, completes ? static_cast<iwpgpe::port::TwoSlotStoreBase&>(fresh) : primed,
                                 next, new_size);
      if (st != (completes ? Status::kOk : Status::kStorageError) || flash.powered() == !completes) {
        fail("K=" + std::to_string(k) + ": save returned " + iwpgpe::status_name(st));
      }
      flash.disarm_power_cut();
      const bool save_after = k % post_save_stride == 0U || k + 32U >= r.program_bytes;
      const bool is_new = reboot_and_check(k, k >= commit_lower, completes, save_after, "program cut");
      if (is_new && d == PowerCutDamage::kNone && k < r.first_new_cut) { r.first_new_cut = k; }
      ++r.cuts;
    }
  }
  flash.set_latency_polls(0, 0);
  return r;
}

struct StepSweepResult {
  std::size_t steps = 0;          // step() calls of the uninterrupted sliced save
  std::size_t cuts = 0;           // interrupted saves checked
  std::size_t new_after_cut = 0;  // cuts after which the new blob was loaded
  std::size_t failures = 0;
  std::string first_failure;
};

// The sliced save (latency erase_polls / program_polls) cut after every
// number of steps S = 0 .. steps (S = steps: it completed), with each
// damage: the power goes in the middle of the operation the S-th step left
// running, or between operations. After the reboot load returns the
// previous blob, or the new one only once the header's program has begun,
// always the new one once step() said kDone; a save after it succeeds.
template <class Flash, class Store>
StepSweepResult sweep_steps(Flash& flash, std::uint8_t* snapshot, std::uint8_t* buf, std::uint8_t* prev,
                            std::uint8_t* next, std::uint8_t* after, std::size_t prev_size, std::size_t new_size,
                            Before before, std::uint32_t erase_polls, std::uint32_t program_polls) {
  StepSweepResult r;
  auto fail = [&r](const std::string& what) {
    if (r.failures++ == 0) { r.first_failure = what; }
  };
  flash.set_latency_polls(0, 0);
  flash.erase_all();
  flash.set_require_erased(true);
  make_blob(3, prev, prev_size);
  make_blob(4, next, new_size);
  make_blob(5, after, new_size);
  if (before == Before::kThreeSaves) {
    Store s(flash);
    for (std::uint32_t id = 1; id <= 3; ++id) {
      make_blob(id, buf, prev_size);
      REQUIRE(s.save(buf, prev_size) == Status::kOk);
    }
  }
  std::memcpy(snapshot, flash.data(), Flash::kSizeBytes);
  flash.set_latency_polls(erase_polls, program_polls);
  // A store that has loaded at boot, as the controller's.
  auto booted = [&](Store& s) {
    std::size_t n = 0;
    const Status st = s.load(buf, Store::kMaxBlobBytes, &n);
    REQUIRE(st == (before == Before::kThreeSaves ? Status::kOk : Status::kNoData));
  };
  {
    Store s(flash);
    booted(s);
    REQUIRE(sliced_save(s, next, new_size, &r.steps) == Status::kOk);
  }
  // The header program starts at step steps - max(1, program_polls) + 1 (1-based).
  const std::size_t header_steps = program_polls > 0U ? program_polls : 1U;
  const std::size_t header_started = r.steps - header_steps;
  for (std::size_t cut_after = 0; cut_after <= r.steps; ++cut_after) {
    for (const PowerCutDamage d : {PowerCutDamage::kNone, PowerCutDamage::kPartial}) {
      std::memcpy(flash.data(), snapshot, Flash::kSizeBytes);
      std::ostringstream o;
      o << "cut after " << cut_after << " of " << r.steps << " steps, damage " << static_cast<int>(d);
      {
        Store s(flash);
        booted(s);
        REQUIRE(s.begin_save(next, new_size) == Status::kOk);
        SaveStep last = SaveStep::kBusy;
        for (std::size_t i = 0; i < cut_after; ++i) { last = s.step(); }
        const bool completed = cut_after == r.steps;
        if (last != (completed ? SaveStep::kDone : SaveStep::kBusy)) { fail(o.str() + ": unexpected step result"); }
        flash.cut_power_now(d, static_cast<std::uint32_t>(cut_after * 2654435761U + 7U));
        if (!completed && s.step() != SaveStep::kFailed) { fail(o.str() + ": the step after the cut did not fail"); }
      }
      flash.power_on();
      Store s(flash);
      std::size_t n = 0;
      const Status st = s.load(buf, Store::kMaxBlobBytes, &n);
      const bool is_prev = before == Before::kThreeSaves && st == Status::kOk && n == prev_size &&
                           std::memcmp(buf, prev, n) == 0;
      const bool is_new = st == Status::kOk && n == new_size && std::memcmp(buf, next, n) == 0;
      const bool nothing = before == Before::kNothing && (st == Status::kNoData || st == Status::kCorruptData);
      o << ": load " << iwpgpe::status_name(st) << " n=" << n;
      if (!(is_prev || is_new || nothing)) { fail(o.str() + " (neither the previous nor the new blob)"); }
      if (is_new && cut_after < header_started) { fail(o.str() + " (the new blob before its header)"); }
      if (!is_new && cut_after == r.steps) { fail(o.str() + " (the completed save was lost)"); }
      if (is_new) { ++r.new_after_cut; }
      if (sliced_save(s, after, new_size) != Status::kOk) { fail(o.str() + ": the save after the reboot failed"); }
      Store t(flash);
      if (t.load(buf, Store::kMaxBlobBytes, &n) != Status::kOk || n != new_size ||
          std::memcmp(buf, after, n) != 0) {
        fail(o.str() + ": the save after the reboot did not load back");
      }
      ++r.cuts;
    }
  }
  flash.set_latency_polls(0, 0);
  return r;
}

void report_steps(const char* name, const StepSweepResult& r) {
  INFO(name << ": " << r.steps << " steps, " << r.cuts << " cuts, new blob after " << r.new_after_cut);
  INFO("first failure: " << r.first_failure);
  CHECK(r.failures == 0U);
  CHECK(r.cuts == 2U * (r.steps + 1U));
}

void report(const char* name, const SweepResult& r) {
  INFO(name << ": " << r.cuts << " cuts, " << r.program_bytes << " bytes programmed, " << r.erases
            << " erases, new blob after " << r.new_after_cut << " cuts (first at K=" << r.first_new_cut << ")");
  INFO("first failure: " << r.first_failure);
  CHECK(r.failures == 0U);
}

// Big: a realistic checkpoint (24,000 bytes; the float learner's is ~22 KB),
// slots of 6 sectors of 4 KiB, an 8-byte program unit (STM32L4-style
// double-word programming).
using BigFlash = RamFlash<4096, 12, 8>;
using BigStore = TwoSlotStore<4096, 6, 8>;
BigFlash g_big_flash;
std::uint8_t g_big_snapshot[BigFlash::kSizeBytes];
std::uint8_t g_buf[BigStore::kMaxBlobBytes];
std::uint8_t g_prev[BigStore::kMaxBlobBytes];
std::uint8_t g_next[BigStore::kMaxBlobBytes];
std::uint8_t g_after[BigStore::kMaxBlobBytes];

// The small sweeps: slots of half the flash each, every cut with both kinds
// of damage, the save after the reboot at every cut.
template <std::size_t kSectorBytes, std::size_t kSectorCount, std::size_t kUnit>
SweepResult sweep_every_cut(RamFlash<kSectorBytes, kSectorCount, kUnit>& flash, std::size_t prev_size,
                            std::size_t new_size, Before before, Mode mode = Mode::kSync) {
  static std::uint8_t snapshot[kSectorBytes * kSectorCount];  // sweep() fills it before reading it
  using Store = TwoSlotStore<kSectorBytes, kSectorCount / 2, kUnit>;
  return sweep<RamFlash<kSectorBytes, kSectorCount, kUnit>, Store>(flash, snapshot, g_buf, g_prev, g_next, g_after,
                                                                    prev_size, new_size, before, true, 1, mode);
}

template <std::size_t kSectorBytes, std::size_t kSectorCount, std::size_t kUnit>
StepSweepResult sweep_every_step(RamFlash<kSectorBytes, kSectorCount, kUnit>& flash, std::size_t prev_size,
                                 std::size_t new_size, Before before, std::uint32_t erase_polls,
                                 std::uint32_t program_polls) {
  static std::uint8_t snapshot[kSectorBytes * kSectorCount];  // sweep_steps() fills it before reading it
  using Store = TwoSlotStore<kSectorBytes, kSectorCount / 2, kUnit>;
  return sweep_steps<RamFlash<kSectorBytes, kSectorCount, kUnit>, Store>(
      flash, snapshot, g_buf, g_prev, g_next, g_after, prev_size, new_size, before, erase_polls, program_polls);
}

}  // namespace

TEST_CASE("power cut: a 300-byte save cut at every byte and every erase, 1-byte unit, both kinds of damage") {
  static RamFlash<256, 4, 1> flash;
  const SweepResult r = sweep_every_cut(flash, 297, 300, Before::kThreeSaves);
  report("small, unit 1", r);
  CHECK(r.program_bytes == 320U);
  CHECK(r.erases == 2U);
  CHECK(r.cuts == 2U * 2U + 2U * 321U);
  CHECK(r.first_new_cut >= 316U);  // not before the header CRC
}

TEST_CASE("power cut: a 333-byte save cut at every byte and every erase, 16-byte unit (padded header)") {
  static RamFlash<128, 8, 16> flash;
  const SweepResult r = sweep_every_cut(flash, 330, 333, Before::kThreeSaves);
  report("small, unit 16", r);
  CHECK(r.program_bytes == 336U + 32U);
  CHECK(r.erases == 3U);
}

TEST_CASE("power cut: the very first save cut at every byte leaves no data (or, past the commit, the blob)") {
  static RamFlash<256, 4, 1> flash;
  const SweepResult r = sweep_every_cut(flash, 0, 300, Before::kNothing);
  report("first save", r);
}

TEST_CASE("power cut: a 24,000-byte save cut at every one of its 24,024 programmed bytes and 6 erases") {
  // The save after each reboot (and its load) at every 64th cut and the
  // last 32 bytes; the load after the reboot at every cut.
  const auto t0 = std::chrono::steady_clock::now();
  const SweepResult r = sweep<BigFlash, BigStore>(g_big_flash, g_big_snapshot, g_buf, g_prev, g_next, g_after,
                                                  23997, 24000, Before::kThreeSaves, false, 64);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report("24,000 bytes, unit 8", r);
  std::printf("power cut sweep, 24,000-byte blob: %zu cuts (%zu erases, %zu bytes in %zu program calls per save), "
              "new blob loaded after %zu of them, first at K=%zu; %.2f s\n",
              r.cuts, r.erases, r.program_bytes, r.program_calls, r.new_after_cut, r.first_new_cut, s);
  CHECK(r.program_bytes == 24024U);
  CHECK(r.erases == 6U);
  CHECK(r.cuts == 2U * 6U + 24025U);
}

// ---- the sliced save --------------------------------------------------------

TEST_CASE("power cut, sliced save: a 300-byte save cut at every byte and every erase, 1-byte unit, latency 3/2") {
  static RamFlash<256, 4, 1> flash;
  const SweepResult r = sweep_every_cut(flash, 297, 300, Before::kThreeSaves, Mode::kSliced);
  report("sliced, unit 1", r);
  CHECK(r.program_bytes == 320U);
  CHECK(r.erases == 2U);
  CHECK(r.cuts == 2U * 2U + 2U * 321U);
  CHECK(r.first_new_cut >= 316U);
}

TEST_CASE("power cut, sliced save: a 333-byte save cut at every byte and every erase, 16-byte unit") {
  static RamFlash<128, 8, 16> flash;
  const SweepResult r = sweep_every_cut(flash, 330, 333, Before::kThreeSaves, Mode::kSliced);
  report("sliced, unit 16", r);
  CHECK(r.program_bytes == 336U + 32U);
  CHECK(r.erases == 3U);
}

TEST_CASE("power cut, sliced save: the very first sliced save cut at every byte leaves no data (or the blob)") {
  static RamFlash<256, 4, 1> flash;
  const SweepResult r = sweep_every_cut(flash, 0, 300, Before::kNothing, Mode::kSliced);
  report("sliced, first save", r);
}

TEST_CASE("power cut, sliced save: a 24,000-byte sliced save cut at every programmed byte and erase") {
  const SweepResult r = sweep<BigFlash, BigStore>(g_big_flash, g_big_snapshot, g_buf, g_prev, g_next, g_after,
                                                  23997, 24000, Before::kThreeSaves, false, 64, Mode::kSliced);
  report("sliced, 24,000 bytes, unit 8", r);
  CHECK(r.program_bytes == 24024U);
  CHECK(r.erases == 6U);
  CHECK(r.cuts == 2U * 6U + 24025U);
}

TEST_CASE("power cut, sliced save: cut after every step (mid-operation or between), latencies 0/0, 1/1, 3/2, 5/4") {
  static RamFlash<256, 4, 1> flash;
  for (const auto& lat : {std::pair<std::uint32_t, std::uint32_t>{0, 0}, {1, 1}, {3, 2}, {5, 4}}) {
    INFO("latency " << lat.first << "/" << lat.second);
    const StepSweepResult r = sweep_every_step(flash, 297, 300, Before::kThreeSaves, lat.first, lat.second);
    report_steps("300 bytes, unit 1", r);
    CHECK(r.new_after_cut >= 2U);  // at least the completed save, both damages
  }
}

TEST_CASE("power cut, sliced save: cut after every step, 16-byte unit (tail unit, padded header), first save") {
  static RamFlash<128, 8, 16> flash;
  report_steps("333 bytes, unit 16", sweep_every_step(flash, 330, 333, Before::kThreeSaves, 2, 3));
  static RamFlash<256, 4, 1> first;
  report_steps("first save", sweep_every_step(first, 0, 300, Before::kNothing, 3, 2));
}

TEST_CASE("power cut, sliced save: a 24,000-byte sliced save cut after every one of its steps") {
  static std::uint8_t snapshot[BigFlash::kSizeBytes];
  const StepSweepResult r = sweep_steps<BigFlash, BigStore>(g_big_flash, snapshot, g_buf, g_prev, g_next, g_after,
                                                            23997, 24000, Before::kThreeSaves, 20, 1);
  report_steps("24,000 bytes, unit 8, latency 20/1", r);
  std::printf("power cut sweep, sliced 24,000-byte save: %zu steps (latency 20/1), %zu cuts, new blob after %zu\n",
              r.steps, r.cuts, r.new_after_cut);
}
