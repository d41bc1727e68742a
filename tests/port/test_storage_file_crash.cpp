// FileStore crash atomicity: a child process saves a sequence of distinct
// blobs (20–44 KB) in a loop and is SIGKILLed at 60 different moments;
// after each kill, load returns a complete blob of the sequence (CRC and
// every byte right), and it is the last one whose save returned or the one
// being saved at the kill — never a torn or an older one.
//
// SIGKILL models a crash of the process, not a power cut: the page cache
// survives it, so this pins the rename protocol (never a half-written
// <path>), not the fsyncs (which only a power cut would show).
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>

#include "iwpgpe/port/file_store.hpp"
#include "storage_support.hpp"
#include "storage_temp_dir.hpp"

using iwpgpe::Status;
using iwpgpe::port::FileStore;

namespace {

constexpr std::size_t kMaxBlob = 44000;

std::size_t blob_size(std::uint32_t id) { return 20000 + (static_cast<std::size_t>(id) * 7919U) % 24001U; }

// Shared with the child: the index of the save in progress and of the last
// one that returned kOk (equal between saves).
struct Progress {
  std::atomic<std::uint32_t> started;
  std::atomic<std::uint32_t> completed;
  std::atomic<std::uint32_t> child_failed;
};

[[noreturn]] void child_loop(const char* path, std::uint32_t first, Progress* p) {
  static std::uint8_t buf[kMaxBlob];
  FileStore s;
  if (s.init(path) != Status::kOk) { _exit(2); }
  for (std::uint32_t id = first;; ++id) {
    const std::size_t n = blob_size(id);
    storage_test::make_blob(id, buf, n);
    p->started.store(id);
    if (s.save(buf, n) != Status::kOk) {
      p->child_failed.store(1);
      _exit(3);
    }
    p->completed.store(id);
  }
}

void sleep_us(long us) {
  struct timespec ts {};
  ts.tv_sec = us / 1000000;
  ts.tv_nsec = (us % 1000000) * 1000;
  while (nanosleep(&ts, &ts) != 0) {}
}

}  // namespace

TEST_CASE("file store crash: SIGKILL at 60 moments of a save loop never leaves a torn or stale checkpoint") {
  storage_test::TempDir dir;
  const std::string path = dir.file("ckpt");
  void* mem = mmap(nullptr, sizeof(Progress), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  REQUIRE(mem != MAP_FAILED);
  auto* progress = new (mem) Progress{};

  static std::uint8_t expected[kMaxBlob];
  static std::uint8_t got[kMaxBlob];
  FileStore store;
  REQUIRE(store.init(path.c_str()) == Status::kOk);
  storage_test::make_blob(0, expected, blob_size(0));
  REQUIRE(store.save(expected, blob_size(0)) == Status::kOk);

  std::uint32_t next = 1;
  int mid_save = 0;
  int new_visible_early = 0;  // killed after the rename, before save() returned
  constexpr int kKills = 60;
  for (int k = 0; k < kKills; ++k) {
    progress->started.store(next - 1);
    progress->completed.store(next - 1);
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) { child_loop(path.c_str(), next, progress); }
    // Let the child complete one save, then kill it after a delay that
    // differs from kill to kill (0 .. 4.8 ms, in steps of 81 µs).
    for (int spin = 0; spin < 20000 && progress->completed.load() < next && progress->child_failed.load() == 0;
         ++spin) {
      sleep_us(100);
    }
    sleep_us((k * 81L) % 4860L);
    REQUIRE(kill(pid, SIGKILL) == 0);
    int wstatus = 0;
    REQUIRE(waitpid(pid, &wstatus, 0) == pid);
    REQUIRE(progress->child_failed.load() == 0U);
    REQUIRE(WIFSIGNALED(wstatus));
    REQUIRE(WTERMSIG(wstatus) == SIGKILL);

    const std::uint32_t started = progress->started.load();
    const std::uint32_t completed = progress->completed.load();
    REQUIRE(completed >= next);  // the child did save (else the kill proves nothing)
    std::size_t n = 0;
    const Status st = store.load(got, sizeof got, &n);
    INFO("kill " << k << ": started " << started << ", completed " << completed << ", load "
                 << iwpgpe::status_name(st) << " n=" << n);
    REQUIRE(st == Status::kOk);
    REQUIRE(n >= 4U);
    const std::uint32_t id = storage_test::le32(got);
    INFO("loaded blob " << id);
    REQUIRE((id == completed || id == started));
    REQUIRE(n == blob_size(id));
    storage_test::make_blob(id, expected, n);
    REQUIRE(std::memcmp(got, expected, n) == 0);
    if (started != completed) {
      ++mid_save;
      if (id == started) { ++new_visible_early; }
    }
    next = started + 1;
  }
  munmap(mem, sizeof(Progress));
  INFO("kills inside a save: " << mid_save << " of " << kKills << ", new blob already visible: " << new_visible_early);
  CHECK(mid_save >= kKills / 4);  // the kills do land inside saves
  CHECK(store.counters().corrupt_records == 0U);
  std::printf("file store crash test: %d kills, %d inside a save, %d after the rename but before save() returned\n",
              kKills, mid_save, new_visible_early);
}
