// The fixed-rate loop of iwpgpe-cbi-controller, on absolute deadlines
// (clock_nanosleep, CLOCK_MONOTONIC): Sync out, JointState in (waiting at
// most --state-wait-us), tick, command out; per cycle the learning curve's
// row when one is due and the checkpoint the cycle earned. A deadline missed
// by a whole period is counted and the loop skips to the next future
// deadline (the cycle counter jumps, so the tick controller sees the gap).
// --lockstep: no deadlines, each cycle starts when the last one ended.
#pragma once

#include <time.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <ostream>

#include "iwpgpe/port/run_record.hpp"
#include "iwpgpe/status.hpp"
#include "options.hpp"
#include "session.hpp"

namespace cbi_controller {

inline std::int64_t to_ns(const timespec& t) { return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec; }
inline timespec from_ns(std::int64_t ns) {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  t.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return t;
}
inline std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return to_ns(t);
}

/// What the loop counted, for the summary.
struct LoopTally {
  std::uint64_t deadline_misses = 0;
  std::uint64_t skipped_cycles = 0;  // whole periods skipped after the misses
  std::uint32_t trials = 0;          // recorded learning trials, the resumed ones included
  std::uint64_t checkpoint_save_failures = 0;  // serialisations that failed: no record offered (offer_checkpoint)
};

/// A checkpoint the cycle earned: serialises `learner` into `writer`'s
/// staging buffer (`capacity` bytes there; the loop passes the learner's
/// kCheckpointBytes, the size the writer was started with) and, only if that
/// succeeded, offers `record` (the run's progress) with it. A failed
/// serialisation — the learner's save() refuses a null or too small buffer
/// with kTruncated, writing nothing — offers nothing: the buffer still holds
/// an older learner state, which must not go out under the new row and
/// trial counts; the newest record the writer holds (staged or written)
/// stays the newest, and `failures` counts one more (it only goes up,
/// saturating). Returns the save's status. Never blocks (offer() does not);
/// O(kCheckpointBytes), no memory.
template <class Learner, class Writer>
iwpgpe::Status offer_checkpoint(const Learner& learner, Writer& writer, std::size_t capacity,
                                const iwpgpe::port::RunRecord& record, std::uint64_t& failures) noexcept {
  const iwpgpe::Status s = learner.save(writer.learner_buffer(), capacity);
  if (s != iwpgpe::Status::kOk) {
    if (failures != UINT64_MAX) { ++failures; }
    return s;
  }
  writer.offer(record);
  return s;
}

/// Runs cycles until `stop` is set, --updates' row is out or --duration-s
/// has passed. Constructed once the process is set up (its clock starts then).
template <class Task>
class RunLoop {
 public:
  RunLoop(Session<Task>& s, const Options& o, const volatile std::sig_atomic_t& stop)
      : s_(s), o_(o), stop_(stop) {
    tally_.trials = s.resumed.trials;
  }

  LoopTally run() {
    if (s_.already_done) {
      std::fprintf(stderr, "cbi-controller: --resume: update %u was already reached: nothing left to run\n",
                   o_.updates);
    }
    while (stop_ == 0 && !s_.already_done) {
      if (!sleep_until_deadline()) { break; }
      s_.loop->begin_cycle(s_.bus, cycle_);
      const cbi::Progress p = s_.loop->finish_cycle(s_.bus, wait_ns_);
      const double elapsed = static_cast<double>(now_ns() - start_ns_) * 1e-9;
      const std::uint32_t updates_now = updates_before_ + p.updates;
      const bool row = account(p, updates_now, elapsed);
      const bool last_row = o_.updates > 0 && row && updates_now >= o_.updates;  // the row of update N is out
      checkpoint(p, updates_now, last_row);
      if (last_row) { break; }
      if (o_.duration_s > 0 && elapsed >= o_.duration_s) { break; }
      next_deadline();
    }
    return tally_;
  }

 private:
  using Learner = typename Session<Task>::Learner;

  /// False: a signal came (while sleeping or before).
  bool sleep_until_deadline() {
    const timespec ts = from_ns(deadline_ns_);
    while (!o_.lockstep && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && stop_ == 0) {}
    return stop_ == 0;
  }

  /// The trial and update sums; true when the cycle wrote a learning-curve row.
  bool account(const cbi::Progress& p, std::uint32_t updates_now, double elapsed) {
    if (p.rollout_recorded) {
      ++tally_.trials;
      sum_new_ += p.return_value;
      ++n_new_;
    }
    bool row = false;
    double mean_policy = std::nan("");
    if (p.update) {
      pending_mean_new_ = n_new_ > 0 ? sum_new_ / n_new_ : std::nan("");
      sum_new_ = 0;
      n_new_ = 0;
      row = !o_.evaluate_mean;
    }
    if (p.evaluation) {
      mean_policy = p.return_value;
      row = true;
    }
    if (row) {
      write_row(updates_now, mean_policy, elapsed);  // before the checkpoint of this cycle is offered
      ++rows_;
    }
    return row;
  }

  /// The CSV row (session.hpp's plan_resumed_rows) and the progress line.
  void write_row(std::uint32_t updates_now, double mean_policy, double elapsed) {
    const auto& u = controller().last_update();
    if (s_.csv.is_open()) {
      s_.csv << updates_now << "," << tally_.trials << "," << pending_mean_new_ << "," << mean_policy << ","
             << u.effective_sample_size << "," << iwpgpe::status_name(u.status) << "," << elapsed << std::endl;
    }
    if (!o_.quiet) {
      std::fprintf(stderr, "update %u  trials %u  mean return %.4f  mean-policy return %.4f  %.1f s\n", updates_now,
                   tally_.trials, pending_mean_new_, mean_policy, elapsed);
    }
  }

  /// A checkpoint after each recorded trial (or each update) and after the
  /// run's last row: without that one, the last checkpoint would come before
  /// the final update's evaluation (or, per update, before its row) and a
  /// --resume of the finished run would learn again. Else the writer gets
  /// the chance to hand over a record it still holds.
  void checkpoint(const cbi::Progress& p, std::uint32_t updates_now, bool last_row) {
    if (s_.writer == nullptr) { return; }
    if (!last_row && !(p.rollout_recorded && !o_.checkpoint_every_update) &&
        !(p.update && o_.checkpoint_every_update)) {
      s_.writer->poll();
      return;
    }
    iwpgpe::port::RunRecord r;
    r.task = s_.task_id;
    r.rows = rows_;
    r.updates = updates_now;
    r.trials = tally_.trials;
    r.batch_trials = n_new_;
    r.batch_return_sum = sum_new_;
    // Serialise now (tens of µs, no system call); the thread writes it.
    const iwpgpe::Status saved = offer_checkpoint(controller().learner(), *s_.writer, Learner::kCheckpointBytes, r,
                                                  tally_.checkpoint_save_failures);
    if (saved != iwpgpe::Status::kOk && tally_.checkpoint_save_failures == 1U) {  // the first only: no flood
      std::fprintf(stderr, "cbi-controller: the learner's serialisation failed (%s): no checkpoint offered; "
                   "counted in the summary (checkpoint_save_failures)\n", iwpgpe::status_name(saved));
    }
  }

  /// Next absolute deadline; a whole missed period is counted and skipped.
  void next_deadline() {
    deadline_ns_ += period_ns_;
    ++cycle_;
    const std::int64_t late = now_ns() - deadline_ns_;
    if (!o_.lockstep && late > period_ns_) {
      const std::int64_t skip = late / period_ns_;
      ++tally_.deadline_misses;
      tally_.skipped_cycles += static_cast<std::uint64_t>(skip);
      deadline_ns_ += skip * period_ns_;
      cycle_ += static_cast<std::uint32_t>(skip);
    }
  }

  const auto& controller() const { return static_cast<const typename Session<Task>::Loop&>(*s_.loop).controller(); }

  Session<Task>& s_;
  const Options& o_;
  const volatile std::sig_atomic_t& stop_;
  // The period of --rate-hz (1 / rate_hz s, as configure() gives the tick controller), in ns.
  const std::int64_t period_ns_ = static_cast<std::int64_t>(std::llround(1.0 / o_.rate_hz * 1e9));
  const std::int64_t wait_ns_ = o_.state_wait_us > 0 ? static_cast<std::int64_t>(o_.state_wait_us * 1e3)
                                : (o_.lockstep ? 20000000 : period_ns_ * 8 / 10);
  const std::int64_t start_ns_ = now_ns();
  std::int64_t deadline_ns_ = start_ns_;
  std::uint32_t cycle_ = 0;
  double sum_new_ = s_.resumed.batch_return_sum;    // returns of the update being collected
  std::uint32_t n_new_ = s_.resumed.batch_trials;   // their number
  const std::uint32_t updates_before_ = s_.resumed.updates;  // a resumed run counts on from there
  std::uint32_t rows_ = s_.resumed.rows;             // learning-curve rows written, the resumed ones included
  double pending_mean_new_ = std::nan("");          // the last update's mean return, for its row
  LoopTally tally_;
};

}  // namespace cbi_controller
