// file_store.cpp — FileStore: the checkpoint as one file, replaced by
// write-to-temporary, fsync, rename, fsync of the directory. Linux (POSIX
// calls only; no FILE streams, no heap, no exceptions). Format in file_store.hpp.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>  // rename()
#include <cstring>

#include "iwpgpe/crc32.hpp"
#include "iwpgpe/port/detail/storage_bytes.hpp"
#include "iwpgpe/port/file_store.hpp"

namespace iwpgpe::port {
namespace {

using detail::bump;
using detail::get_le32;
using detail::put_le32;

constexpr std::size_t kMaxLengthField = 0xFFFFFFFFU - kFileStoreHeaderBytes;

// write() until every byte is out; EINTR retried. False with errno set.
bool write_all(int fd, const std::uint8_t* p, std::size_t n) noexcept {
  while (n > 0U) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) { continue; }
      return false;
    }
    if (w == 0) {  // a regular file never does this; do not spin
      errno = EIO;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

enum class ReadResult : std::uint8_t { kOk, kEndOfFile, kError };

// read() until n bytes are in; EINTR retried; kEndOfFile if the file ends first.
ReadResult read_all(int fd, std::uint8_t* p, std::size_t n) noexcept {
  while (n > 0U) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0) {
      if (errno == EINTR) { continue; }
      return ReadResult::kError;
    }
    if (r == 0) { return ReadResult::kEndOfFile; }
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return ReadResult::kOk;
}

int open_retry(const char* path, int flags, mode_t mode = 0) noexcept {
  int fd = -1;
  do { fd = ::open(path, flags, mode); } while (fd < 0 && errno == EINTR);
  return fd;
}

int fsync_retry(int fd) noexcept {
  int r = -1;
  do { r = ::fsync(fd); } while (r < 0 && errno == EINTR);
  return r;
}

}  // namespace

Status FileStore::fail(const char* call, int err) noexcept {
  last_errno_ = err;
  last_error_call_ = call;
  return Status::kStorageError;
}

Status FileStore::init(const char* path, std::size_t max_blob_bytes) noexcept {
  configured_ = false;
  path_[0] = tmp_[0] = dir_[0] = '\0';
  if (path == nullptr || max_blob_bytes == 0U || max_blob_bytes > kMaxLengthField) { return Status::kInvalidConfig; }
  const std::size_t n = ::strnlen(path, kFileStoreMaxPathLength + 1U);
  if (n == 0U || n > kFileStoreMaxPathLength || path[n - 1U] == '/') { return Status::kInvalidConfig; }
  std::memcpy(path_, path, n);
  path_[n] = '\0';
  std::memcpy(tmp_, path, n);
  std::memcpy(tmp_ + n, ".tmp", 5);
  const char* slash = std::strrchr(path_, '/');
  if (slash == nullptr) {
    std::memcpy(dir_, ".", 2);
  } else if (slash == path_) {
    std::memcpy(dir_, "/", 2);
  } else {
    const auto d = static_cast<std::size_t>(slash - path_);
    std::memcpy(dir_, path_, d);
    dir_[d] = '\0';
  }
  max_blob_bytes_ = max_blob_bytes;
  configured_ = true;
  return Status::kOk;
}

Status FileStore::save_file(const std::uint8_t* data, std::size_t size) noexcept {
  if (!configured_ || (data == nullptr && size > 0U)) { return Status::kInvalidConfig; }
  if (size > max_blob_bytes_) { return Status::kTruncated; }
  std::uint8_t header[kFileStoreHeaderBytes];
  put_le32(header + 0, kFileStoreMagic);
  put_le32(header + 4, static_cast<std::uint32_t>(size));
  put_le32(header + 8, crc32(data, size));
  put_le32(header + 12, crc32(header, 12));

  const int fd = open_retry(tmp_, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, S_IRUSR | S_IWUSR | S_IRGRP | S_IROTH);
  if (fd < 0) { return fail("open", errno); }
  const char* call = nullptr;
  int err = 0;
  if (!write_all(fd, header, sizeof header) || !write_all(fd, data, size)) {
    call = "write";
    err = errno;
  } else if (fsync_retry(fd) != 0) {
    call = "fsync";
    err = errno;
  }
  // close() after fsync: its EINTR leaves the fd closed on Linux (not retried).
  if (::close(fd) != 0 && call == nullptr && errno != EINTR) {
    call = "close";
    err = errno;
  }
  if (call != nullptr) {
    (void)::unlink(tmp_);
    return fail(call, err);
  }
  if (::rename(tmp_, path_) != 0) {
    err = errno;
    (void)::unlink(tmp_);
    return fail("rename", err);
  }
  // The commit is done; make the directory entry durable.
  const int dfd = open_retry(dir_, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) { return fail("open(dir)", errno); }
  const int synced = fsync_retry(dfd);
  const int dir_err = errno;
  (void)::close(dfd);
  if (synced != 0) { return fail("fsync(dir)", dir_err); }
  return Status::kOk;
}

Status FileStore::save(const std::uint8_t* data, std::size_t size) noexcept {
  return detail::count_save(counters_, save_file(data, size));
}

Status FileStore::load_file(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept {
  if (size == nullptr) { return Status::kInvalidConfig; }
  *size = 0;
  if (!configured_ || (out == nullptr && capacity > 0U)) { return Status::kInvalidConfig; }
  const int fd = open_retry(path_, O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    (void)fail("open", err);
    return err == ENOENT ? Status::kNoData : Status::kStorageError;
  }
  Status st = Status::kOk;
  struct stat info {};
  std::uint8_t header[kFileStoreHeaderBytes];
  if (::fstat(fd, &info) != 0) {
    st = fail("fstat", errno);
  } else if (static_cast<std::uint64_t>(info.st_size) < kFileStoreHeaderBytes) {
    st = Status::kCorruptData;
  } else {
    const ReadResult r = read_all(fd, header, sizeof header);
    if (r == ReadResult::kError) {
      st = fail("read", errno);
    } else if (r == ReadResult::kEndOfFile || get_le32(header) != kFileStoreMagic ||
               get_le32(header + 12) != crc32(header, 12)) {
      st = Status::kCorruptData;
    } else {
      const std::uint32_t length = get_le32(header + 4);
      if (length > max_blob_bytes_ ||
          static_cast<std::uint64_t>(info.st_size) != std::uint64_t{length} + kFileStoreHeaderBytes) {
        st = Status::kCorruptData;
      } else if (length > capacity) {
        *size = length;
        st = Status::kTruncated;
      } else {
        const ReadResult p = read_all(fd, out, length);
        if (p == ReadResult::kError) {
          st = fail("read", errno);
        } else if (p == ReadResult::kEndOfFile || crc32(out, length) != get_le32(header + 8)) {
          st = Status::kCorruptData;
        } else {
          *size = length;
        }
      }
    }
  }
  (void)::close(fd);
  if (st == Status::kCorruptData) { bump(counters_.corrupt_records); }
  return st;
}

Status FileStore::load(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept {
  return detail::count_load(counters_, load_file(out, capacity, size));
}

}  // namespace iwpgpe::port
