// checkpoint_writer.hpp — durable checkpoints for the real-time controller
// process without blocking its loop.
//
// The loop serialises the learner into the writer's staging buffer (tens of
// microseconds, no system call) and calls offer(); a normal-priority thread
// writes the newest offered record through the port's atomic FileStore
// (temporary file, fsync, rename, fsync of the directory: milliseconds).
// The loop never waits: if the thread is still writing, the staged record is
// handed over on a later offer() or at flush(); a newer record replaces an
// older one that was not yet handed over (counted in superseded()). Both
// buffers are allocated once, at start-up, before mlockall.
//
// Record (little-endian): u32 magic "IWCC", u16 version 1, u16 task
// (0 reaching, 1 cart-pole), u32 trials, u32 updates, f64 sum of the returns
// of the update being collected, u32 their number, u32 learner bytes, the
// learner's checkpoint (iwpgpe/checkpoint.hpp).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/port/file_store.hpp"

namespace cbi {

/// Where the controller's run stands, besides the learner.
struct RunProgress {
  std::uint16_t task = 0;
  std::uint32_t trials = 0;
  std::uint32_t updates = 0;
  double batch_return_sum = 0;
  std::uint32_t batch_trials = 0;
};

constexpr std::uint32_t kRunRecordMagic = 0x43435749U;  // "IWCC"
constexpr std::size_t kRunRecordHeaderBytes = 4U + 2U + 2U + 4U + 4U + 8U + 4U + 4U;

/// The record's header; `out` must hold kRunRecordHeaderBytes. No memory.
inline void encode_run_header(const RunProgress& p, std::uint32_t learner_bytes, std::uint8_t* out) noexcept {
  iwpgpe::checkpoint::Writer w(out, kRunRecordHeaderBytes);
  w.u32(kRunRecordMagic);
  w.u16(1U);
  w.u16(p.task);
  w.u32(p.trials);
  w.u32(p.updates);
  w.real(p.batch_return_sum);
  w.u32(p.batch_trials);
  w.u32(learner_bytes);
}

/// Parses a record's header; false on a wrong magic, version, task or size.
/// `learner` then points into `data`.
inline bool decode_run_record(const std::uint8_t* data, std::size_t size, std::uint16_t task, RunProgress& p,
                              const std::uint8_t*& learner, std::size_t& learner_size) noexcept {
  if (size < kRunRecordHeaderBytes) { return false; }
  iwpgpe::checkpoint::Reader r(data, size);
  if (r.u32() != kRunRecordMagic || r.u16() != 1U) { return false; }
  RunProgress q;
  q.task = r.u16();
  q.trials = r.u32();
  q.updates = r.u32();
  q.batch_return_sum = r.real<double>();
  q.batch_trials = r.u32();
  const std::uint32_t n = r.u32();
  if (q.task != task || n != size - kRunRecordHeaderBytes) { return false; }
  p = q;
  learner = data + kRunRecordHeaderBytes;
  learner_size = n;
  return true;
}

class CheckpointWriter {
 public:
  /// `path`: the checkpoint file; `learner_bytes`: the learner's fixed
  /// checkpoint size. Allocates both buffers and starts the thread.
  /// False (and `error`) on a bad path.
  bool start(const std::string& path, std::size_t learner_bytes, std::string& error) {
    if (store_.init(path.c_str()) != iwpgpe::Status::kOk) {
      error = "bad --checkpoint path '" + path + "'";
      return false;
    }
    learner_bytes_ = learner_bytes;
    staging_.assign(kRunRecordHeaderBytes + learner_bytes, 0U);
    handed_.assign(staging_.size(), 0U);
    thread_ = std::thread([this] { run(); });
    return true;
  }
  ~CheckpointWriter() { stop(); }

  /// Where the loop serialises the learner (learner_bytes bytes). O(1).
  std::uint8_t* learner_buffer() noexcept { return staging_.data() + kRunRecordHeaderBytes; }

  /// Called by the loop after it serialised the learner into
  /// learner_buffer(): stages the record and hands it to the thread if the
  /// thread is idle. Never blocks (try_lock only). O(record) copy at most.
  void offer(const RunProgress& p) noexcept {
    encode_run_header(p, static_cast<std::uint32_t>(learner_bytes_), staging_.data());
    if (staged_) { superseded_.fetch_add(1U, std::memory_order_relaxed); }
    staged_ = true;
    hand_over();
  }
  /// Hands a staged record over if the thread became idle. Never blocks.
  void poll() noexcept {
    if (staged_) { hand_over(); }
  }

  /// Blocks until every staged record is on disk (at exit). True if the
  /// last write succeeded.
  bool flush() {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [this] { return !busy_; });
    if (staged_) {
      std::memcpy(handed_.data(), staging_.data(), staging_.size());
      staged_ = false;
      busy_ = true;
      wake_.notify_one();
      idle_.wait(lock, [this] { return !busy_; });
    }
    return last_ok_;
  }
  void stop() {
    if (!thread_.joinable()) { return; }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  std::uint64_t written() const noexcept { return written_.load(); }
  std::uint64_t failures() const noexcept { return failures_.load(); }
  std::uint64_t superseded() const noexcept { return superseded_.load(); }
  int last_errno() const noexcept { return last_errno_.load(); }

 private:
  void hand_over() noexcept {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock() || busy_) { return; }
    std::memcpy(handed_.data(), staging_.data(), staging_.size());
    staged_ = false;
    busy_ = true;
    wake_.notify_one();
  }

  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return busy_ || quit_; });
      if (busy_) {
        lock.unlock();  // the loop may stage (not hand over) meanwhile
        const iwpgpe::Status s = store_.save(handed_.data(), handed_.size());
        lock.lock();
        last_ok_ = s == iwpgpe::Status::kOk;
        (last_ok_ ? written_ : failures_).fetch_add(1U);
        if (!last_ok_) { last_errno_.store(store_.last_errno()); }
        busy_ = false;
        idle_.notify_all();
      }
      if (quit_ && !busy_) { return; }
    }
  }

  iwpgpe::port::FileStore store_;
  std::size_t learner_bytes_ = 0;
  std::vector<std::uint8_t> staging_;  ///< the loop's only
  std::vector<std::uint8_t> handed_;   ///< the thread's while busy_
  bool staged_ = false;                ///< the loop's only
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  bool busy_ = false, quit_ = false, last_ok_ = true;
  std::thread thread_;
  std::atomic<std::uint64_t> written_{0}, failures_{0}, superseded_{0};
  std::atomic<int> last_errno_{0};
};

}  // namespace cbi
