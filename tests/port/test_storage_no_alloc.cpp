// The two-slot store and the RAM flash never touch the heap: saves, loads,
// fall-back from a corrupt record, refusals, device faults and a power cut
// with its reboot, counted with the malloc family wrapped at link time.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>

#include "alloc_counter.hpp"
#include "alloc_counter_canary.hpp"
#include "iwpgpe/port/ram_flash.hpp"
#include "iwpgpe/port/two_slot_store.hpp"
#include "storage_support.hpp"

using iwpgpe_test::AllocationWindow;
using namespace storage_test;  // Status, RamFlash, TwoSlotStore, PowerCutDamage, blobs (storage_support.hpp)

namespace {
using Flash = RamFlash<1024, 8, 8>;
using Store = TwoSlotStore<1024, 4, 8>;
Flash g_flash;
std::uint8_t g_blob[Store::kMaxBlobBytes];
std::uint8_t g_out[Store::kMaxBlobBytes];
}  // namespace

TEST_CASE("storage no-alloc: the allocation counter sees an allocation (so the check below can fail)") {
  iwpgpe_test::check_counter_sees_an_allocation();
}

TEST_CASE("storage no-alloc: two-slot save, load, fall-back, refusals, faults and power cuts allocate nothing") {
  int ok = 0;
  std::size_t n = 0;
  AllocationWindow window;
  for (std::uint32_t i = 1; i <= 50; ++i) {
    const std::size_t size = 1000 + 61 * i;
    Store store(g_flash);
    storage_test::make_blob(2 * i, g_blob, size);  // A
    ok += store.save(g_blob, size) == Status::kOk;
    ok += store.load(g_out, sizeof g_out, &n) == Status::kOk && n == size && std::memcmp(g_out, g_blob, n) == 0;
    ok += store.load(g_out, 10, &n) == Status::kTruncated;
    ok += store.save(g_blob, Store::kMaxBlobBytes + 1) == Status::kTruncated;
    storage_test::make_blob(2 * i + 1, g_blob, size);  // B, in the other slot
    ok += store.save(g_blob, size) == Status::kOk;
    // Corrupt B's payload: the load falls back to A.
    const auto h0 = storage_test::read_slot_header(g_flash.data(), store.slot_offset(0));
    const auto h1 = storage_test::read_slot_header(g_flash.data(), store.slot_offset(1));
    const unsigned b_slot = h1.sequence == h0.sequence + 1U ? 1U : 0U;
    g_flash.data()[store.slot_offset(b_slot) + Store::kHeaderRegionBytes + 5] ^= 0x01U;
    ok += store.load(g_out, sizeof g_out, &n) == Status::kOk && storage_test::le32(g_out) == 2 * i;
    // A device fault, a cut erase, a cut program: each save fails, A stays.
    g_flash.fail_program_at(store.slot_offset(b_slot) + Store::kHeaderRegionBytes + 8);
    ok += store.save(g_blob, size) == Status::kStorageError;
    g_flash.clear_faults();
    g_flash.cut_power_at_erase(0, PowerCutDamage::kPartial, i);
    ok += store.save(g_blob, size) == Status::kStorageError;
    g_flash.power_on();
    g_flash.cut_power_after_programmed_bytes(size / 2, PowerCutDamage::kPartial, i);
    ok += store.save(g_blob, size) == Status::kStorageError;
    g_flash.power_on();
    Store rebooted(g_flash);
    ok += rebooted.load(g_out, sizeof g_out, &n) == Status::kOk && storage_test::le32(g_out) == 2 * i;
    ok += rebooted.save(g_blob, size) == Status::kOk;
    ok += rebooted.load(g_out, sizeof g_out, &n) == Status::kOk && std::memcmp(g_out, g_blob, n) == 0;
  }
  CHECK(window.allocations() == 0U);
  CHECK(ok == 50 * 12);
}

TEST_CASE("storage no-alloc: the sliced save with latency, its scan, a cut mid-step and the reboot allocate nothing") {
  int ok = 0;
  std::size_t n = 0;
  g_flash.erase_all();
  g_flash.set_latency_polls(4, 2);
  AllocationWindow window;
  for (std::uint32_t i = 1; i <= 20; ++i) {
    const std::size_t size = 900 + 97 * i;
    Store store(g_flash);  // not loaded: the sliced save scans first
    storage_test::make_blob(i, g_blob, size);
    ok += storage_test::sliced_save(store, g_blob, size) == Status::kOk;
    ok += store.load(g_out, sizeof g_out, &n) == Status::kOk && n == size && std::memcmp(g_out, g_blob, n) == 0;
    storage_test::make_blob(i + 100, g_blob, size);
    ok += store.begin_save(g_blob, size) == Status::kOk;
    for (std::uint32_t s = 0; s < i; ++s) { (void)store.step(); }  // before its header: the old blob stays
    g_flash.cut_power_now(PowerCutDamage::kPartial, i);
    ok += store.step() == SaveStep::kFailed;
    g_flash.power_on();
    Store rebooted(g_flash);
    ok += rebooted.load(g_out, sizeof g_out, &n) == Status::kOk && storage_test::le32(g_out) == i;
  }
  CHECK(window.allocations() == 0U);
  CHECK(ok == 20 * 5);
  g_flash.set_latency_polls(0, 0);
}
