// FileStore: round trips, the file's byte table, a missing file, truncated
// and corrupted files, a stale <path>.tmp, failing system calls (errno and
// the call's name), path limits; and the save time of a 44 KB blob (the
// figure in port/README.md). Each test works in its own fresh directory
// (storage_temp_dir.hpp).
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "iwpgpe/port/file_store.hpp"
#include "storage_support.hpp"
#include "storage_temp_dir.hpp"

using iwpgpe::Status;
using iwpgpe::port::FileStore;
using storage_test::make_blob;
using storage_test::TempDir;

namespace {

// Most tests' start: a FileStore on <a fresh directory>/ckpt (the file not
// there yet). The test body sees `dir` and `s`.
struct StoreInFreshDir {
  TempDir dir;
  FileStore s;
  StoreInFreshDir() { REQUIRE(s.init(dir.file("ckpt").c_str()) == Status::kOk); }
};

std::vector<std::uint8_t> blob(std::uint32_t id, std::size_t size) {
  std::vector<std::uint8_t> b(size);
  make_blob(id, b.data(), size);
  return b;
}

std::vector<std::uint8_t> read_file(const std::string& p) {
  std::vector<std::uint8_t> d;
  FILE* f = std::fopen(p.c_str(), "rb");
  if (f == nullptr) { return d; }
  int c = 0;
  while ((c = std::fgetc(f)) != EOF) { d.push_back(static_cast<std::uint8_t>(c)); }
  std::fclose(f);
  return d;
}

void write_file(const std::string& p, const std::vector<std::uint8_t>& d) {
  FILE* f = std::fopen(p.c_str(), "wb");
  REQUIRE(f != nullptr);
  if (!d.empty()) { REQUIRE(std::fwrite(d.data(), 1, d.size(), f) == d.size()); }
  std::fclose(f);
}

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

Status load(FileStore& s, std::vector<std::uint8_t>& got, std::size_t capacity = 65536) {
  got.assign(capacity, 0);
  std::size_t n = 0;
  const Status st = s.load(got.data(), capacity, &n);
  got.resize(st == Status::kOk ? n : 0);
  return st;
}

double now_s() {
  struct timespec ts {};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

TEST_CASE_METHOD(StoreInFreshDir, "file store: a saved blob loads back byte for byte, each save replaces the last") {
  for (std::size_t size : {std::size_t{0}, std::size_t{1}, std::size_t{22000}, std::size_t{44000}, std::size_t{17}}) {
    const auto d = blob(static_cast<std::uint32_t>(size), size);
    REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
    std::vector<std::uint8_t> got;
    REQUIRE(load(s, got) == Status::kOk);
    CHECK(got == d);
    CHECK_FALSE(exists(dir.file("ckpt.tmp")));
  }
  CHECK(s.counters().saves == 5U);
  CHECK(s.counters().loads == 5U);
  // A second object over the same path (the next run) sees the last blob.
  FileStore t;
  REQUIRE(t.init(dir.file("ckpt").c_str()) == Status::kOk);
  std::vector<std::uint8_t> got;
  REQUIRE(load(t, got) == Status::kOk);
  CHECK(got == blob(17, 17));
}

TEST_CASE_METHOD(StoreInFreshDir, "file store: the file is the byte table of file_store.hpp") {
  const auto d = blob(5, 1234);
  REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
  const auto f = read_file(dir.file("ckpt"));
  REQUIRE(f.size() == 16U + 1234U);
  CHECK(std::memcmp(f.data(), "IWF1", 4) == 0);
  CHECK(storage_test::le32(f.data() + 4) == 1234U);
  CHECK(storage_test::le32(f.data() + 8) == iwpgpe::crc32(d.data(), d.size()));
  CHECK(storage_test::le32(f.data() + 12) == iwpgpe::crc32(f.data(), 12));
  CHECK(std::equal(d.begin(), d.end(), f.begin() + 16));
}

TEST_CASE("file store: a missing file is kNoData (errno ENOENT), a load too small is kTruncated with the length") {
  TempDir dir;
  FileStore s;
  REQUIRE(s.init(dir.file("none").c_str()) == Status::kOk);
  std::vector<std::uint8_t> got;
  std::size_t n = 7;
  CHECK(s.load(nullptr, 0, &n) == Status::kNoData);
  CHECK(n == 0U);
  CHECK(s.last_errno() == ENOENT);
  CHECK(std::string(s.last_error_call()) == "open");
  CHECK(s.counters().no_data == 1U);
  const auto d = blob(1, 500);
  REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
  std::vector<std::uint8_t> small(499, 0xA5);
  CHECK(s.load(small.data(), small.size(), &n) == Status::kTruncated);
  CHECK(n == 500U);
  CHECK(small == std::vector<std::uint8_t>(499, 0xA5));
}

TEST_CASE_METHOD(StoreInFreshDir, "file store: a file cut at any length is kCorruptData") {
  const auto d = blob(2, 300);
  REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
  const auto whole = read_file(dir.file("ckpt"));
  REQUIRE(whole.size() == 316U);
  for (std::size_t len = 0; len < whole.size(); ++len) {
    write_file(dir.file("ckpt"), std::vector<std::uint8_t>(whole.begin(), whole.begin() + static_cast<long>(len)));
    std::vector<std::uint8_t> got;
    INFO("length " << len);
    REQUIRE(load(s, got) == Status::kCorruptData);
  }
  // One byte too many is corrupt too.
  auto longer = whole;
  longer.push_back(0);
  write_file(dir.file("ckpt"), longer);
  std::vector<std::uint8_t> got;
  CHECK(load(s, got) == Status::kCorruptData);
  CHECK(s.counters().corrupt_records == 317U);
}

TEST_CASE_METHOD(StoreInFreshDir, "file store: any one flipped byte of the file is kCorruptData") {
  const auto d = blob(3, 200);
  REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
  const auto whole = read_file(dir.file("ckpt"));
  for (std::size_t i = 0; i < whole.size(); ++i) {
    auto bad = whole;
    bad[i] ^= 0x20U;
    write_file(dir.file("ckpt"), bad);
    std::vector<std::uint8_t> got;
    INFO("byte " << i);
    REQUIRE(load(s, got) == Status::kCorruptData);
  }
  write_file(dir.file("ckpt"), whole);
  std::vector<std::uint8_t> got;
  CHECK(load(s, got) == Status::kOk);
}

TEST_CASE("file store: a length field above max_blob_bytes is corrupt, whatever the file size") {
  TempDir dir;
  FileStore s;
  REQUIRE(s.init(dir.file("ckpt").c_str(), 100) == Status::kOk);
  CHECK(s.max_blob_bytes() == 100U);
  const auto d = blob(4, 101);
  CHECK(s.save(d.data(), d.size()) == Status::kTruncated);
  CHECK_FALSE(exists(dir.file("ckpt")));
  FileStore big;
  REQUIRE(big.init(dir.file("ckpt").c_str()) == Status::kOk);
  REQUIRE(big.save(d.data(), d.size()) == Status::kOk);
  std::vector<std::uint8_t> got;
  CHECK(load(s, got) == Status::kCorruptData);
}

TEST_CASE_METHOD(StoreInFreshDir,
                 "file store: a leftover <path>.tmp from an interrupted save does not affect load, and the next save replaces it") {
  const auto d = blob(1, 1000);
  REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
  // What a save killed half-way leaves: the first part of a newer file.
  const auto e = blob(2, 1000);
  FileStore other;
  REQUIRE(other.init(dir.file("other").c_str()) == Status::kOk);
  REQUIRE(other.save(e.data(), e.size()) == Status::kOk);
  auto partial = read_file(dir.file("other"));
  partial.resize(600);
  write_file(dir.file("ckpt.tmp"), partial);
  std::vector<std::uint8_t> got;
  REQUIRE(load(s, got) == Status::kOk);
  CHECK(got == d);
  REQUIRE(s.save(e.data(), e.size()) == Status::kOk);
  CHECK_FALSE(exists(dir.file("ckpt.tmp")));
  REQUIRE(load(s, got) == Status::kOk);
  CHECK(got == e);
}

TEST_CASE("file store: a save into a directory that does not exist is kStorageError with ENOENT from open") {
  TempDir dir;
  FileStore s;
  REQUIRE(s.init(dir.file("missing/ckpt").c_str()) == Status::kOk);
  const auto d = blob(1, 10);
  CHECK(s.save(d.data(), d.size()) == Status::kStorageError);
  CHECK(s.last_errno() == ENOENT);
  CHECK(std::string(s.last_error_call()) == "open");
  CHECK(s.counters().storage_errors == 1U);
  CHECK(s.counters().save_failures == 1U);
}

TEST_CASE("file store: a rename that fails (the path is a directory) is kStorageError and leaves no .tmp") {
  TempDir dir;
  REQUIRE(::mkdir(dir.file("ckpt").c_str(), 0755) == 0);
  FileStore s;
  REQUIRE(s.init(dir.file("ckpt").c_str()) == Status::kOk);
  const auto d = blob(1, 10);
  CHECK(s.save(d.data(), d.size()) == Status::kStorageError);
  CHECK(std::string(s.last_error_call()) == "rename");
  CHECK(s.last_errno() == EISDIR);
  CHECK_FALSE(exists(dir.file("ckpt.tmp")));
  std::vector<std::uint8_t> got;
  CHECK(load(s, got) == Status::kStorageError);  // read() of a directory: EISDIR
  CHECK(s.last_errno() == EISDIR);
}

TEST_CASE_METHOD(StoreInFreshDir,
                 "file store: a write cut short by the file size limit (short write, then EFBIG) leaves the old file") {
  const auto d = blob(1, 3000);
  REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
  struct rlimit old {};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &old) == 0);
  struct sigaction ignore {};
  struct sigaction previous {};
  ignore.sa_handler = SIG_IGN;
  REQUIRE(::sigaction(SIGXFSZ, &ignore, &previous) == 0);
  struct rlimit limit = old;
  limit.rlim_cur = 4000;  // the header and part of the payload fit
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &limit) == 0);
  const auto e = blob(2, 8000);
  const Status st = s.save(e.data(), e.size());
  const int err = s.last_errno();
  const std::string call = s.last_error_call();
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::sigaction(SIGXFSZ, &previous, nullptr);
  CHECK(st == Status::kStorageError);
  CHECK(err == EFBIG);
  CHECK(call == "write");
  CHECK_FALSE(exists(dir.file("ckpt.tmp")));
  std::vector<std::uint8_t> got;
  REQUIRE(load(s, got) == Status::kOk);
  CHECK(got == d);
}

TEST_CASE("file store: init checks the path and derives the directory to fsync from it") {
  FileStore s;
  std::size_t n = 0;
  const std::uint8_t b[1] = {0};
  CHECK(s.save(b, 1) == Status::kInvalidConfig);  // before init
  CHECK(s.load(nullptr, 0, &n) == Status::kInvalidConfig);
  CHECK(s.init(nullptr) == Status::kInvalidConfig);
  CHECK(s.init("") == Status::kInvalidConfig);
  CHECK(s.init("/var/lib/iwpgpe/") == Status::kInvalidConfig);
  CHECK(s.init("x", 0) == Status::kInvalidConfig);
  const std::string longest(iwpgpe::port::kFileStoreMaxPathLength, 'a');
  CHECK(s.init(longest.c_str()) == Status::kOk);
  CHECK(std::string(s.temporary_path()) == longest + ".tmp");
  CHECK(s.init((longest + "a").c_str()) == Status::kInvalidConfig);
  CHECK(std::string(s.path()).empty());  // a failed init leaves the store unconfigured
  CHECK(s.save(b, 1) == Status::kInvalidConfig);
  REQUIRE(s.init("ckpt.bin") == Status::kOk);
  CHECK(std::string(s.directory()) == ".");
  REQUIRE(s.init("/ckpt.bin") == Status::kOk);
  CHECK(std::string(s.directory()) == "/");
  REQUIRE(s.init("/var/lib/iwpgpe/ckpt.bin") == Status::kOk);
  CHECK(std::string(s.directory()) == "/var/lib/iwpgpe");
  CHECK(std::string(s.temporary_path()) == "/var/lib/iwpgpe/ckpt.bin.tmp");
  CHECK(s.save(nullptr, 1) == Status::kInvalidConfig);
  CHECK(s.load(nullptr, 1, &n) == Status::kInvalidConfig);
  CHECK(s.load(nullptr, 0, nullptr) == Status::kInvalidConfig);
}

TEST_CASE_METHOD(StoreInFreshDir, "file store: save time of a 44 KB blob (figure for port/README.md)", "[figure]") {
  const auto d = blob(1, 44000);
  constexpr int kSaves = 20;
  std::vector<double> ms;
  for (int i = 0; i < kSaves; ++i) {
    const double t0 = now_s();
    REQUIRE(s.save(d.data(), d.size()) == Status::kOk);
    ms.push_back(1e3 * (now_s() - t0));
  }
  std::vector<std::uint8_t> got;
  const double t0 = now_s();
  REQUIRE(load(s, got) == Status::kOk);
  const double load_ms = 1e3 * (now_s() - t0);
  std::sort(ms.begin(), ms.end());
  std::printf("file store, 44,000-byte blob, %d saves in %s: median %.2f ms, min %.2f ms, max %.2f ms; load %.3f ms\n",
              kSaves, IWPGPE_STORAGE_TEST_DIR, ms[kSaves / 2], ms.front(), ms.back(), load_ms);
  CHECK(ms[kSaves / 2] < 1000.0);
}
