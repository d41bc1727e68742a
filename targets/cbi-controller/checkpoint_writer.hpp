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
// The record is port's run record (iwpgpe/port/run_record.hpp, magic
// "IWRR", the layout in port/README.md): the loop serialises the learner
// into its body and offer() puts the header in front.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "iwpgpe/port/file_store.hpp"
#include "iwpgpe/port/run_record.hpp"

namespace cbi {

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
    staging_.assign(iwpgpe::port::run_record_bytes(learner_bytes), 0U);
    handed_.assign(staging_.size(), 0U);
    thread_ = std::thread([this] { run(); });
    return true;
  }
  ~CheckpointWriter() { stop(); }

  /// Where the loop serialises the learner (learner_bytes bytes). O(1).
  std::uint8_t* learner_buffer() noexcept { return staging_.data() + iwpgpe::port::kRunRecordHeaderBytes; }

  /// Called by the loop after it serialised the learner into
  /// learner_buffer(): stages the record and hands it to the thread if the
  /// thread is idle. Never blocks (try_lock only). O(record) copy at most.
  void offer(const iwpgpe::port::RunRecord& p) noexcept {
    // Cannot fail: staging_ has room for a header, and a learner's checkpoint
    // (tens of kilobytes) is far below the record's 4 GiB limit.
    (void)iwpgpe::port::encode_run_record_header(p, learner_bytes_, staging_.data(), staging_.size());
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
