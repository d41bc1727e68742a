// TwoSlotStore over a RamFlash: round trips, the slot it writes, the newest
// record by sequence number (across the wrap), fall-back from a corrupted
// record, refusals that leave the flash alone, device failures that leave
// the previous record loadable, and the byte table of the header.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <vector>

#include "iwpgpe/port/ram_flash.hpp"
#include "iwpgpe/port/two_slot_store.hpp"
#include "storage_support.hpp"

using namespace storage_test;  // Status, RamFlash, TwoSlotStore, the record by hand (storage_support.hpp)

namespace {

// 8 sectors of 256 bytes, 4-byte program unit; the store's two slots of
// 4 sectors (1 KiB) each: blobs up to 1024 - 20 = 1004 bytes.
using Flash = RamFlash<256, 8, 4>;
using Store = TwoSlotStore<256, 4, 4>;
constexpr std::size_t kSlot1 = 1024;  // byte offset of slot 1

// A flash that refuses to program a unit twice (like ECC flash): every test
// below passes on it, so the store never relies on ANDing.
struct Bench {
  Flash flash;
  Store store{flash};
  Bench() { flash.set_require_erased(true); }
};

std::vector<std::uint8_t> blob(std::uint32_t id, std::size_t size) {
  std::vector<std::uint8_t> b(size);
  make_blob(id, b.data(), size);
  return b;
}

// load() into a buffer of `capacity`; returns the status and the bytes.
Status load(Store& s, std::vector<std::uint8_t>& got, std::size_t capacity = Store::kMaxBlobBytes) {
  got.assign(capacity, 0);
  std::size_t n = 0;
  const Status st = s.load(got.data(), capacity, &n);
  got.resize(st == Status::kOk ? n : 0);
  return st;
}

std::vector<std::uint8_t> image(const Flash& f) { return {f.data(), f.data() + f.size_bytes()}; }

// `fresh`, a store started over flash whose newest record is damaged, loads
// `expected` (the other slot's record) and counts exactly one corrupt record.
void check_falls_back_to(Store& fresh, const std::vector<std::uint8_t>& expected) {
  std::vector<std::uint8_t> got;
  REQUIRE(load(fresh, got) == Status::kOk);
  CHECK(got == expected);
  CHECK(fresh.counters().corrupt_records == 1U);
}

}  // namespace

TEST_CASE("two-slot: a saved blob loads back byte for byte, for every length class up to the slot's capacity") {
  static_assert(Store::kMaxBlobBytes == 1004, "slot 1024 bytes, header 20");
  Bench b;
  CHECK(b.store.max_blob_bytes() == 1004U);
  CHECK(b.store.check_flash() == Status::kOk);
  for (std::size_t size : {std::size_t{1}, std::size_t{3}, std::size_t{4}, std::size_t{5}, std::size_t{255},
                           std::size_t{236}, std::size_t{237}, std::size_t{1000}, std::size_t{1003},
                           std::size_t{1004}, std::size_t{0}}) {
    const auto d = blob(static_cast<std::uint32_t>(size), size);
    REQUIRE(b.store.save(d.data(), d.size()) == Status::kOk);
    std::vector<std::uint8_t> got;
    REQUIRE(load(b.store, got) == Status::kOk);
    CHECK(got == d);
  }
  CHECK(b.store.counters().saves == 11U);
  CHECK(b.store.counters().loads == 11U);
  CHECK(b.store.counters().save_failures == 0U);
  CHECK(b.store.counters().corrupt_records == 0U);
}

TEST_CASE("two-slot: saves alternate between the slots and number them 1, 2, 3, ...") {
  Bench b;
  for (std::uint32_t i = 1; i <= 5; ++i) {
    const auto d = blob(i, 100 + i);
    REQUIRE(b.store.save(d.data(), d.size()) == Status::kOk);
    const auto newest = read_slot_header(b.flash.data(), (i % 2U == 1U) ? 0U : kSlot1);
    const auto other = read_slot_header(b.flash.data(), (i % 2U == 1U) ? kSlot1 : 0U);
    CHECK(newest.sequence == i);
    CHECK(newest.length == 100 + i);
    if (i > 1) {
      CHECK(other.sequence == i - 1);  // the previous record is still there, whole
      CHECK(other.header_crc_ok);
    } else {
      CHECK(other.erased);
    }
  }
}

TEST_CASE("two-slot: the record on the flash is the byte table of two_slot_store.hpp") {
  Bench b;
  const auto d = blob(9, 37);
  REQUIRE(b.store.save(d.data(), d.size()) == Status::kOk);
  const std::uint8_t* s = b.flash.data();
  CHECK(std::memcmp(s, "IWS1", 4) == 0);
  const auto h = read_slot_header(s, 0);
  CHECK(h.magic == iwpgpe::port::kTwoSlotMagic);
  CHECK(h.sequence == 1U);
  CHECK(h.length == 37U);
  CHECK(h.payload_crc == iwpgpe::crc32(d.data(), d.size()));
  CHECK(h.header_crc_ok);
  CHECK(std::memcmp(s + 20, d.data(), 37) == 0);  // payload right after the 20-byte header (unit 4)
  CHECK(s[57] == 0xFF);                            // padding of the last unit
  CHECK(s[58] == 0xFF);
  CHECK(s[59] == 0xFF);

  // And a record written by hand from the table is loaded.
  Bench c;
  const auto e = blob(10, 500);
  plant_record(c.flash.data(), kSlot1, 1024, 20, 41, e.data(), e.size());
  std::vector<std::uint8_t> got;
  REQUIRE(load(c.store, got) == Status::kOk);
  CHECK(got == e);
}

TEST_CASE("two-slot: with an 8-byte unit the header is padded to 24 bytes and the payload starts there") {
  RamFlash<256, 8, 8> flash;
  TwoSlotStore<256, 4, 8> store(flash);
  static_assert(TwoSlotStore<256, 4, 8>::kHeaderRegionBytes == 24, "20 rounded up to 8");
  const auto d = blob(3, 13);
  REQUIRE(store.save(d.data(), d.size()) == Status::kOk);
  CHECK(flash.data()[20] == 0xFF);
  CHECK(flash.data()[23] == 0xFF);
  CHECK(std::memcmp(flash.data() + 24, d.data(), 13) == 0);
  std::uint8_t got[13] = {};
  std::size_t n = 0;
  REQUIRE(store.load(got, sizeof got, &n) == Status::kOk);
  CHECK(n == 13U);
  CHECK(std::memcmp(got, d.data(), 13) == 0);
}

TEST_CASE("two-slot: load takes the newest sequence number, in either slot and across the 32-bit wrap") {
  struct Case {
    std::uint32_t seq0, seq1;
    int expect_slot;
  };
  const Case cases[] = {{7, 6, 0}, {6, 7, 1}, {0xFFFFFFFFU, 0, 1}, {0, 0xFFFFFFFFU, 0},
                        {0x7FFFFFFFU, 0x80000000U, 1}, {5, 5, 0}};
  for (const Case& c : cases) {
    Bench b;
    const auto d0 = blob(100, 200);
    const auto d1 = blob(101, 300);
    plant_record(b.flash.data(), 0, 1024, 20, c.seq0, d0.data(), d0.size());
    plant_record(b.flash.data(), kSlot1, 1024, 20, c.seq1, d1.data(), d1.size());
    std::vector<std::uint8_t> got;
    REQUIRE(load(b.store, got) == Status::kOk);
    CHECK(got == (c.expect_slot == 0 ? d0 : d1));
    // The next save goes to the other slot, numbered newest + 1 (wrapping).
    const auto d2 = blob(102, 50);
    REQUIRE(b.store.save(d2.data(), d2.size()) == Status::kOk);
    const std::uint32_t newest = c.expect_slot == 0 ? c.seq0 : c.seq1;
    const auto h = read_slot_header(b.flash.data(), c.expect_slot == 0 ? kSlot1 : 0U);
    CHECK(h.sequence == newest + 1U);
    REQUIRE(load(b.store, got) == Status::kOk);
    CHECK(got == d2);
  }
}

TEST_CASE("two-slot: a new store object over the same flash (a reboot) loads the newest and continues the numbering") {
  Flash flash;
  {
    Store s(flash);
    for (std::uint32_t i = 1; i <= 3; ++i) {
      const auto d = blob(i, 64);
      REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
    }
  }
  Store s(flash);
  std::vector<std::uint8_t> got;
  REQUIRE(load(s, got) == Status::kOk);
  CHECK(got == blob(3, 64));
  const auto d = blob(4, 64);
  REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
  CHECK(read_slot_header(flash.data(), kSlot1).sequence == 4U);  // slot 1: slot 0 held #3

  // Saving first, without a load, finds the newest by itself.
  Store t(flash);
  const auto e = blob(5, 64);
  REQUIRE(t.save(e.data(), e.size()) == Status::kOk);
  CHECK(read_slot_header(flash.data(), 0).sequence == 5U);
}

TEST_CASE("two-slot: a corrupted payload of the newest record falls back to the other slot") {
  Bench b;
  const auto older = blob(1, 700);
  const auto newer = blob(2, 650);
  REQUIRE(b.store.save(older.data(), older.size()) == Status::kOk);  // slot 0
  REQUIRE(b.store.save(newer.data(), newer.size()) == Status::kOk);  // slot 1
  b.flash.data()[kSlot1 + 20 + 333] ^= 0x04U;                         // one bit of slot 1's payload

  Store fresh(b.flash);
  check_falls_back_to(fresh, older);
  CHECK(fresh.counters().older_record_loads == 1U);

  // The next save overwrites the corrupt record, not the good one.
  const std::vector<std::uint8_t> slot0(b.flash.data(), b.flash.data() + 1024);
  const auto next = blob(3, 10);
  REQUIRE(fresh.save(next.data(), next.size()) == Status::kOk);
  CHECK(std::memcmp(b.flash.data(), slot0.data(), 1024) == 0);
  CHECK(read_slot_header(b.flash.data(), kSlot1).sequence == 2U);  // newest valid was #1: 1 + 1
  std::vector<std::uint8_t> got;
  REQUIRE(load(fresh, got) == Status::kOk);
  CHECK(got == next);
}

TEST_CASE("two-slot: a corrupted header byte of the newest record (any of the 20) falls back to the other slot") {
  for (std::size_t byte = 0; byte < 20; ++byte) {
    Bench b;
    const auto older = blob(1, 300);
    const auto newer = blob(2, 301);
    REQUIRE(b.store.save(older.data(), older.size()) == Status::kOk);
    REQUIRE(b.store.save(newer.data(), newer.size()) == Status::kOk);
    b.flash.data()[kSlot1 + byte] ^= 0x10U;
    Store fresh(b.flash);
    INFO("header byte " << byte);
    check_falls_back_to(fresh, older);
  }
}

TEST_CASE("two-slot: a length field beyond the slot is corrupt even with a matching header CRC") {
  Bench b;
  const auto good = blob(1, 100);
  REQUIRE(b.store.save(good.data(), good.size()) == Status::kOk);
  // Slot 1: a self-consistent header claiming 1005 bytes (one more than fit).
  std::uint8_t* h = b.flash.data() + kSlot1;
  storage_test::put32(h + 0, 0x31535749U);
  storage_test::put32(h + 4, 2);
  storage_test::put32(h + 8, 1005);
  storage_test::put32(h + 12, 0);
  storage_test::put32(h + 16, iwpgpe::crc32(h, 16));
  Store fresh(b.flash);
  check_falls_back_to(fresh, good);
}

TEST_CASE("two-slot: a blob larger than a slot is refused with kTruncated, the flash untouched") {
  Bench b;
  const auto d = blob(1, 500);
  REQUIRE(b.store.save(d.data(), d.size()) == Status::kOk);
  const auto before = image(b.flash);
  const auto big = blob(2, Store::kMaxBlobBytes + 1);
  CHECK(b.store.save(big.data(), big.size()) == Status::kTruncated);
  CHECK(image(b.flash) == before);
  CHECK(b.store.counters().save_failures == 1U);
  std::vector<std::uint8_t> got;
  REQUIRE(load(b.store, got) == Status::kOk);
  CHECK(got == d);
}

TEST_CASE("two-slot: load into a buffer that is too small says kTruncated and the length, buffer untouched") {
  Bench b;
  const auto d = blob(1, 600);
  REQUIRE(b.store.save(d.data(), d.size()) == Status::kOk);
  std::vector<std::uint8_t> small(599, 0xA5);
  std::size_t n = 0;
  CHECK(b.store.load(small.data(), small.size(), &n) == Status::kTruncated);
  CHECK(n == 600U);
  CHECK(small == std::vector<std::uint8_t>(599, 0xA5));
  // Asking for the length with no buffer at all.
  n = 0;
  CHECK(b.store.load(nullptr, 0, &n) == Status::kTruncated);
  CHECK(n == 600U);
  CHECK(b.store.counters().load_failures == 2U);
}

TEST_CASE("two-slot: an erased flash has no data, a flash of debris is corrupt") {
  Bench b;
  std::vector<std::uint8_t> got;
  std::size_t n = 99;
  CHECK(b.store.load(nullptr, 0, &n) == Status::kNoData);
  CHECK(n == 0U);
  CHECK(load(b.store, got) == Status::kNoData);
  CHECK(b.store.counters().no_data == 2U);
  b.flash.data()[5] = 0x00;
  CHECK(load(b.store, got) == Status::kCorruptData);
  CHECK(b.store.counters().corrupt_records == 1U);
  // A save over debris works (slot 0, numbered 1).
  const auto d = blob(1, 10);
  REQUIRE(b.store.save(d.data(), d.size()) == Status::kOk);
  CHECK(read_slot_header(b.flash.data(), 0).sequence == 1U);
}

TEST_CASE("two-slot: an erase failure is kStorageError and the previous blob stays the one loaded") {
  for (std::size_t failing : {std::size_t{4}, std::size_t{6}}) {  // slot 1's header sector, a later one
    Bench b;
    const auto d1 = blob(1, 900);
    REQUIRE(b.store.save(d1.data(), d1.size()) == Status::kOk);
    const std::vector<std::uint8_t> slot0(b.flash.data(), b.flash.data() + 1024);
    b.flash.fail_erase(failing);
    const auto d2 = blob(2, 900);
    CHECK(b.store.save(d2.data(), d2.size()) == Status::kStorageError);
    CHECK(b.store.counters().storage_errors == 1U);
    CHECK(std::memcmp(b.flash.data(), slot0.data(), 1024) == 0);
    std::vector<std::uint8_t> got;
    REQUIRE(load(b.store, got) == Status::kOk);
    CHECK(got == d1);
    // The fault gone, the next save works.
    b.flash.clear_faults();
    REQUIRE(b.store.save(d2.data(), d2.size()) == Status::kOk);
    REQUIRE(load(b.store, got) == Status::kOk);
    CHECK(got == d2);
  }
}

TEST_CASE("two-slot: a program failure (payload or header) is kStorageError and the previous blob stays") {
  for (std::size_t failing : {kSlot1 + 20 + 100, kSlot1 + 20 + 896, kSlot1 + 0, kSlot1 + 16}) {
    Bench b;
    const auto d1 = blob(1, 899);  // a partial last unit: the tail path
    REQUIRE(b.store.save(d1.data(), d1.size()) == Status::kOk);
    b.flash.fail_program_at(failing);
    const auto d2 = blob(2, 899);
    INFO("failing byte " << failing);
    CHECK(b.store.save(d2.data(), d2.size()) == Status::kStorageError);
    Store fresh(b.flash);
    std::vector<std::uint8_t> got;
    REQUIRE(load(fresh, got) == Status::kOk);
    CHECK(got == d1);
  }
}

TEST_CASE("two-slot: a bit the flash silently fails to program is caught by the read-back") {
  for (std::size_t stuck : {kSlot1 + 20 + 5, kSlot1 + 7}) {  // payload, header (sequence field)
    Bench b;
    const auto d1 = blob(1, 400);
    REQUIRE(b.store.save(d1.data(), d1.size()) == Status::kOk);
    b.flash.stick_bits_at_one(stuck, 0xFF);
    std::vector<std::uint8_t> d2(400, 0x00);  // every bit must be cleared
    INFO("stuck byte " << stuck);
    CHECK(b.store.save(d2.data(), d2.size()) == Status::kStorageError);
    std::vector<std::uint8_t> got;
    REQUIRE(load(b.store, got) == Status::kOk);
    CHECK(got == d1);
  }
}

TEST_CASE("two-slot: a flash of another geometry is refused with kInvalidConfig, untouched") {
  const auto d = blob(1, 10);
  std::size_t n = 0;
  {
    RamFlash<128, 16, 4> other_sector;  // same size, other sector
    Store s(other_sector);
    CHECK(s.check_flash() == Status::kInvalidConfig);
    CHECK(s.save(d.data(), d.size()) == Status::kInvalidConfig);
    CHECK(s.load(nullptr, 0, &n) == Status::kInvalidConfig);
  }
  {
    RamFlash<256, 7, 4> too_small;  // 7 sectors, two slots need 8
    Store s(too_small);
    CHECK(s.save(d.data(), d.size()) == Status::kInvalidConfig);
    CHECK(too_small.counters().erases == 0U);
  }
  {
    RamFlash<256, 16, 4> big;
    Store s(big, 9);  // slots from sector 9: sector 16 would be needed
    CHECK(s.save(d.data(), d.size()) == Status::kInvalidConfig);
    Store t(big, 8);  // sectors 8..15: fits
    CHECK(t.save(d.data(), d.size()) == Status::kOk);
    CHECK(read_slot_header(big.data(), 8 * 256).sequence == 1U);
  }
  {
    RamFlash<256, 8, 8> coarser_unit;  // flash unit 8 does not divide the store's 4
    Store s(coarser_unit);
    CHECK(s.save(d.data(), d.size()) == Status::kInvalidConfig);
  }
}

TEST_CASE("two-slot: bad arguments are kInvalidConfig") {
  Bench b;
  std::uint8_t buf[4];
  std::size_t n = 0;
  CHECK(b.store.save(nullptr, 1) == Status::kInvalidConfig);
  CHECK(b.store.load(buf, sizeof buf, nullptr) == Status::kInvalidConfig);
  CHECK(b.store.load(nullptr, 4, &n) == Status::kInvalidConfig);
  CHECK(b.store.save(nullptr, 0) == Status::kOk);  // the empty blob
  CHECK(b.store.load(nullptr, 0, &n) == Status::kOk);
  CHECK(n == 0U);
  CHECK(b.store.counters().save_failures == 1U);
  CHECK(b.store.counters().load_failures == 2U);
}

TEST_CASE("two-slot: a save erases only the sectors its record needs") {
  Bench b;
  const auto small = blob(1, 200);  // 20 + 200 bytes: one sector
  REQUIRE(b.store.save(small.data(), small.size()) == Status::kOk);
  CHECK(b.flash.counters().erases == 1U);
  const auto two = blob(2, 237);  // 20 + 237 -> 260 bytes: two sectors
  REQUIRE(b.store.save(two.data(), two.size()) == Status::kOk);
  CHECK(b.flash.counters().erases == 3U);
  const auto full = blob(3, 1004);  // four sectors
  REQUIRE(b.store.save(full.data(), full.size()) == Status::kOk);
  CHECK(b.flash.counters().erases == 7U);
}

// ---- the sliced save (begin_save / step) ----------------------------------

namespace {

// Saves `sizes` in turn on two flashes of the geometry, by save() on one and
// by the sliced save on the other (latency `erase_polls` / `program_polls`),
// each save through a new store object when `reboot` (so the sliced one
// scans first); the images must agree byte for byte after every save.
template <std::size_t kSector, std::size_t kSectors, std::size_t kUnit>
void check_sliced_matches_sync(std::initializer_list<std::size_t> sizes, std::uint32_t erase_polls,
                               std::uint32_t program_polls, bool reboot) {
  using F = RamFlash<kSector, kSectors, kUnit>;
  using S = TwoSlotStore<kSector, kSectors / 2, kUnit>;
  static F sync_flash;
  static F sliced_flash;
  sync_flash.erase_all();
  sliced_flash.erase_all();
  sync_flash.set_require_erased(true);
  sliced_flash.set_require_erased(true);
  sliced_flash.set_latency_polls(erase_polls, program_polls);
  S sync_store(sync_flash);
  S sliced_store(sliced_flash);
  std::uint32_t id = 1;
  for (const std::size_t size : sizes) {
    const auto d = blob(id++, size);
    INFO("size " << size << ", unit " << kUnit << ", latency " << erase_polls << "/" << program_polls
                 << (reboot ? ", new store objects" : ""));
    if (reboot) {
      S a(sync_flash);
      S b(sliced_flash);
      REQUIRE(a.save(d.data(), size) == Status::kOk);
      REQUIRE(sliced_save(b, d.data(), size) == Status::kOk);
      CHECK(b.counters().saves == 1U);
    } else {
      REQUIRE(sync_store.save(d.data(), size) == Status::kOk);
      REQUIRE(sliced_save(sliced_store, d.data(), size) == Status::kOk);
    }
    CHECK(std::memcmp(sync_flash.data(), sliced_flash.data(), F::kSizeBytes) == 0);
    S reader(sliced_flash);
    std::vector<std::uint8_t> got(S::kMaxBlobBytes);
    std::size_t n = 0;
    REQUIRE(reader.load(got.data(), got.size(), &n) == Status::kOk);
    got.resize(n);
    CHECK(got == d);
  }
}

}  // namespace

TEST_CASE("two-slot sliced save: the same flash image as save(), byte for byte, every length class and unit") {
  for (const bool reboot : {false, true}) {
    for (const std::uint32_t latency : {0U, 1U, 3U}) {
      check_sliced_matches_sync<256, 8, 1>({1, 0, 255, 256, 257, 1004, 3, 700}, latency, latency, reboot);
      check_sliced_matches_sync<256, 8, 4>({1, 3, 4, 5, 236, 237, 1000, 1003, 1004, 0, 513}, latency + 2U,
                                           latency, reboot);
      check_sliced_matches_sync<128, 8, 16>({333, 17, 15, 16, 480, 0, 100}, latency, latency + 1U, reboot);
    }
  }
}

TEST_CASE("two-slot sliced save: the first save after a reboot scans in steps and falls back past a corrupt record") {
  Bench b;
  const auto d1 = blob(1, 700);
  const auto d2 = blob(2, 700);
  REQUIRE(b.store.save(d1.data(), d1.size()) == Status::kOk);  // slot 0, 1
  REQUIRE(b.store.save(d2.data(), d2.size()) == Status::kOk);  // slot 1, 2
  b.flash.data()[kSlot1 + 20 + 600] ^= 0x01U;                  // the newest one's payload
  Store fresh(b.flash);
  const auto d3 = blob(3, 500);
  REQUIRE(fresh.begin_save(d3.data(), d3.size()) == Status::kOk);
  // The scan: ceil(700 / 256) = 3 steps for slot 1 (CRC mismatch), 3 for slot 0; no flash operation yet.
  const auto c0 = b.flash.counters();
  for (int i = 0; i < 6; ++i) { REQUIRE(fresh.step() == SaveStep::kBusy); }
  CHECK(b.flash.counters().erases == c0.erases);
  CHECK(b.flash.counters().programs == c0.programs);
  CHECK(fresh.counters().corrupt_records == 1U);
  SaveStep r = SaveStep::kBusy;
  while (r == SaveStep::kBusy) { r = fresh.step(); }
  REQUIRE(r == SaveStep::kDone);
  // Written over the corrupt slot 1, numbered after slot 0's record: 2.
  CHECK(read_slot_header(b.flash.data(), kSlot1).sequence == 2U);
  CHECK(read_slot_header(b.flash.data(), 0).sequence == 1U);
  std::vector<std::uint8_t> got;
  Store reader(b.flash);
  REQUIRE(load(reader, got) == Status::kOk);
  CHECK(got == d3);
}

TEST_CASE("two-slot sliced save: every step starts at most one flash operation, the step count is the formula") {
  for (const std::uint32_t latency : {0U, 2U}) {
    Bench b;
    b.flash.set_latency_polls(latency, latency);
    std::vector<std::uint8_t> got;
    REQUIRE(load(b.store, got) == Status::kNoData);  // the store knows: no scan
    const std::size_t size = 899;                     // 3 sectors, 3 full pieces + a 3-byte tail unit
    const auto d = blob(1, size);
    REQUIRE(b.store.begin_save(d.data(), size) == Status::kOk);
    CHECK(b.store.saving());
    std::size_t steps = 0;
    SaveStep r = SaveStep::kBusy;
    while (r == SaveStep::kBusy) {
      const auto c = b.flash.counters();
      const bool was_busy = b.flash.busy();
      r = b.store.step();
      ++steps;
      const auto ops_started = (b.flash.counters().erases - c.erases) + (b.flash.counters().programs - c.programs);
      CHECK(ops_started <= (latency == 0U ? 1U : 0U) + (was_busy ? 1U : 0U));
    }
    REQUIRE(r == SaveStep::kDone);
    CHECK_FALSE(b.store.saving());
    CHECK(b.store.save_status() == Status::kOk);
    // 20 + 896 + 4 = 920 bytes: 4 sector erases; the 896 full bytes in pieces
    // of 256, 256, 256, 128; the 3-byte tail unit; the header: 10 operations,
    // each started by the step that sees the previous one done; latency L
    // adds L - 1 busy polls each; the last step sees the header done.
    const std::size_t operations = 4U + 4U + 1U + 1U;
    CHECK(steps == operations * (latency == 0U ? 1U : latency) + 1U);
    CHECK(b.store.counters().saves == 1U);
    REQUIRE(load(b.store, got) == Status::kOk);
    CHECK(got == d);
  }
}

TEST_CASE("two-slot sliced save: refusals — in flight, bad arguments, no save — and load/save wait for it") {
  Bench b;
  const auto d = blob(1, 300);
  CHECK(b.store.step() == SaveStep::kFailed);
  CHECK(b.store.save_status() == Status::kInvalidConfig);
  CHECK(b.store.begin_save(nullptr, 4) == Status::kInvalidConfig);
  CHECK(b.store.begin_save(d.data(), Store::kMaxBlobBytes + 1) == Status::kTruncated);
  CHECK_FALSE(b.store.saving());
  REQUIRE(b.store.begin_save(d.data(), d.size()) == Status::kOk);
  CHECK(b.store.begin_save(d.data(), d.size()) == Status::kInvalidConfig);
  CHECK(b.store.save(d.data(), d.size()) == Status::kInvalidConfig);
  std::vector<std::uint8_t> got;
  CHECK(load(b.store, got) == Status::kInvalidConfig);
  SaveStep r = SaveStep::kBusy;
  while (r == SaveStep::kBusy) { r = b.store.step(); }
  REQUIRE(r == SaveStep::kDone);
  REQUIRE(load(b.store, got) == Status::kOk);
  CHECK(got == d);
  CHECK(b.store.counters().saves == 1U);
  CHECK(b.store.counters().save_failures == 4U);  // null, too long, in flight twice
}

TEST_CASE("two-slot sliced save: an erase or program failure ends it kFailed / kStorageError, the previous blob stays") {
  for (const std::size_t failing_program : {kSlot1 + 20 + 100, kSlot1 + 20 + 896, kSlot1 + 16, std::size_t{0}}) {
    Bench b;
    b.flash.set_latency_polls(2, 1);
    const auto d1 = blob(1, 899);
    const auto d2 = blob(2, 899);
    REQUIRE(b.store.save(d1.data(), d1.size()) == Status::kOk);
    if (failing_program != 0U) {
      b.flash.fail_program_at(failing_program);
    } else {
      b.flash.fail_erase(5);
    }
    INFO("failing program byte " << failing_program);
    CHECK(sliced_save(b.store, d2.data(), d2.size()) == Status::kStorageError);
    CHECK(b.store.counters().storage_errors == 1U);
    Store fresh(b.flash);
    std::vector<std::uint8_t> got;
    REQUIRE(load(fresh, got) == Status::kOk);
    CHECK(got == d1);
    b.flash.clear_faults();
    REQUIRE(sliced_save(b.store, d2.data(), d2.size()) == Status::kOk);
    REQUIRE(load(fresh, got) == Status::kOk);
    CHECK(got == d2);
  }
}

TEST_CASE("two-slot sliced save: a bit stuck at one is caught by the step's read-back") {
  Bench b;
  const auto d1 = blob(1, 600);
  const auto d2 = blob(2, 600);
  REQUIRE(b.store.save(d1.data(), d1.size()) == Status::kOk);
  b.flash.stick_bits_at_one(kSlot1 + 20 + 300, 0xFF);
  CHECK(sliced_save(b.store, d2.data(), d2.size()) == Status::kStorageError);
  Store fresh(b.flash);
  std::vector<std::uint8_t> got;
  REQUIRE(load(fresh, got) == Status::kOk);
  CHECK(got == d1);
}
