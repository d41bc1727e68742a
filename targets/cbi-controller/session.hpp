// What one run of iwpgpe-cbi-controller owns, and its set-up before the
// loop starts: the configured ControllerLoop, the open CAN transport, the
// progress restored by --resume, the checkpoint writer, the CSV file. Each
// set-up step prints its own message and returns false on failure (the
// program then exits 2).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cbi_bus.hpp"
#include "checkpoint_writer.hpp"
#include "controller_loop.hpp"
#include "csv_rows.hpp"
#include "iwpgpe/port/file_store.hpp"
#include "iwpgpe/port/run_record.hpp"
#include "iwpgpe/port/socketcan_transport.hpp"
#include "options.hpp"

namespace cbi_controller {

/// The run's resources, in the order they are set up (destroyed in reverse:
/// the CSV, the writer's thread, the bus, the loop).
template <class Task>
struct Session {
  using Loop = cbi::ControllerLoop<Task>;
  using Learner = std::remove_reference_t<decltype(std::declval<Loop&>().controller().learner())>;

  Session() { resumed.task = task_id; }  // fingerprint, attempts, faults: 0 (the controller keeps none)
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  std::unique_ptr<Loop> loop = std::make_unique<Loop>();  // before mlockall's MCL_FUTURE matters: allocated once, here
  iwpgpe::port::SocketCanTransport bus;
  const std::uint16_t task_id = std::strcmp(Task::kName, "reaching") == 0 ? iwpgpe::port::kRunTaskReaching
                                                                           : iwpgpe::port::kRunTaskCartPole;
  iwpgpe::port::RunRecord resumed;  // from the checkpoint under --resume; else zero progress
  bool restored = false;        // a checkpoint was loaded
  std::unique_ptr<cbi::CheckpointWriter> writer;  // --checkpoint only
  std::ofstream csv;            // --csv only
  bool already_done = false;    // the resumed run had reached --updates: no cycle to run
};

/// The tick controller's limits (scaled by --torque-scale, --velocity-scale)
/// and the loop's cycle counts (the options' times at --rate-hz).
template <class Task>
bool configure(Session<Task>& s, const Options& o) {
  using Loop = typename Session<Task>::Loop;
  const double period_s = 1.0 / o.rate_hz;
  auto c = Loop::default_config(period_s, o.max_missed_cycles);
  c.torque_max_Nm *= o.torque_scale;
  c.velocity_max_rad_s = c.velocity_max_rad_s / 0.8 * o.velocity_scale;
  cbi::LoopConfig lc;
  lc.period_s = period_s;
  lc.stale_cycles = static_cast<std::uint32_t>(std::max(1.0, std::round(o.stale_ms * 1e-3 / period_s)));
  lc.rearm_cycles = static_cast<std::uint32_t>(std::max(1.0, std::round(o.rearm_ms * 1e-3 / period_s)));
  lc.heartbeat_every = static_cast<std::uint32_t>(std::max(1.0, std::round(0.01 / period_s)));
  lc.evaluate_mean = o.evaluate_mean;
  const iwpgpe::Status cs = s.loop->configure(c, lc, o.seed);
  if (cs != iwpgpe::Status::kOk) {
    std::fprintf(stderr, "cbi-controller: configuration refused: %s\n", iwpgpe::status_name(cs));
    return false;
  }
  return true;
}

/// CAN FD, receiving only the robot's frames: --interface, or --seam-fd's socket.
template <class Task>
bool open_bus(Session<Task>& s, const Options& o) {
  using cbi::proto::MessageId;
  const MessageId robot[] = {MessageId::kRobotFault, MessageId::kJointState, MessageId::kGyro};
  return iwpgpe_targets::open_cbi_bus(s.bus, robot, o.seam_fd, o.interface, "cbi-controller");
}

/// Why --resume refuses a run record, for a person.
inline const char* refusal_text(iwpgpe::port::RunRecordStatus rs) {
  using iwpgpe::port::RunRecordStatus;
  if (rs == RunRecordStatus::kWrongTask) { return "a run record of the other --task"; }
  // The controller's records carry fingerprint 0: another one is host-sim's.
  if (rs == RunRecordStatus::kFingerprintMismatch) { return "a run record of another program (host-sim)"; }
  return iwpgpe::port::run_record_status_text(rs);
}

/// --resume: the learner and the run's progress from --checkpoint FILE. No
/// file yet: a fresh start; a file that is no run record of this task
/// (another program's, an older format's) or one the learner refuses: false.
template <class Task>
bool restore_checkpoint(Session<Task>& s, const Options& o) {
  using Learner = typename Session<Task>::Learner;
  if (!o.resume) { return true; }
  iwpgpe::port::FileStore in;
  std::vector<std::uint8_t> record(iwpgpe::port::run_record_bytes(Learner::kCheckpointBytes));
  std::size_t size = 0;
  iwpgpe::Status ls = in.init(o.checkpoint.c_str());
  if (ls == iwpgpe::Status::kOk) { ls = in.load(record.data(), record.size(), &size); }
  if (ls == iwpgpe::Status::kNoData) { return true; }
  if (ls != iwpgpe::Status::kOk) {
    std::fprintf(stderr, "cbi-controller: --resume: cannot read %s: %s\n", o.checkpoint.c_str(),
                 iwpgpe::status_name(ls));
    return false;
  }
  const std::uint8_t* learner = nullptr;
  std::size_t learner_size = 0;
  // The controller keeps no options fingerprint: it writes and expects 0.
  const auto rs = iwpgpe::port::decode_run_record(record.data(), size, s.task_id, 0U, &s.resumed, &learner,
                                                  &learner_size);
  if (rs != iwpgpe::port::RunRecordStatus::kOk) {
    std::fprintf(stderr, "cbi-controller: --resume: %s is %s (%s)\n", o.checkpoint.c_str(), refusal_text(rs),
                 iwpgpe::port::run_record_status_name(rs));
    return false;
  }
  ls = s.loop->controller().restore_learner(learner, learner_size);
  if (ls != iwpgpe::Status::kOk) {
    std::fprintf(stderr, "cbi-controller: --resume: the learner refused %s: %s\n", o.checkpoint.c_str(),
                 iwpgpe::status_name(ls));
    return false;
  }
  s.restored = true;
  std::fprintf(stderr, "cbi-controller: resumed: updates %u trials %u\n", s.resumed.updates, s.resumed.trials);
  return true;
}

/// --checkpoint: the writer's buffers and thread.
template <class Task>
bool start_checkpoint_writer(Session<Task>& s, const Options& o) {
  using Learner = typename Session<Task>::Learner;
  if (o.checkpoint.empty()) { return true; }
  s.writer = std::make_unique<cbi::CheckpointWriter>();
  std::string werr;
  // Started before try_realtime(): the thread keeps normal scheduling.
  if (!s.writer->start(o.checkpoint, Learner::kCheckpointBytes, werr)) {
    std::fprintf(stderr, "cbi-controller: %s\n", werr.c_str());
    return false;
  }
  return true;
}

/// The learning-curve rows the resumed run keeps: the record's rows (every
/// row is written before the checkpoint offered after it; a kill after a row
/// and before its checkpoint leaves one more row, which the resumed run
/// writes again: open_csv() cuts it). With the mean-policy trials row k
/// follows update k's evaluation: rows = updates + 1 means the evaluation of
/// the restored mean is out (the run goes on learning, an update that is due
/// first, as the uninterrupted run would), rows = updates that it is still
/// to come (a checkpoint at an update; the configured loop asks for it).
/// Without them row k is written at update k (rows 1..updates). Also notes
/// a run whose row of --updates is out already (its last checkpoint comes
/// after that row: run_loop.hpp): nothing is left to run.
template <class Task>
std::uint32_t plan_resumed_rows(Session<Task>& s, const Options& o) {
  if (!s.restored) { return 0; }
  const std::uint32_t rows = s.resumed.rows;
  if (o.evaluate_mean && rows > s.resumed.updates) { s.loop->controller().request_learning(); }
  const std::int64_t last_row = static_cast<std::int64_t>(rows) - (o.evaluate_mean ? 1 : 0);
  s.already_done = o.updates > 0 && last_row >= static_cast<std::int64_t>(o.updates);
  return rows;
}

/// --csv: a new file with its header, or (resumed) the first `csv_rows` rows
/// kept and appended to.
template <class Task>
bool open_csv(Session<Task>& s, const Options& o, std::uint32_t csv_rows) {
  if (o.csv.empty()) { return true; }
  const bool append = s.restored && csv_rows > 0;
  std::string cut_error;
  if (append && !iwpgpe_targets::truncate_csv(o.csv, csv_rows, cut_error)) {
    std::fprintf(stderr, "cbi-controller: --resume: %s\n", cut_error.c_str());
    return false;
  }
  s.csv.open(o.csv, append ? std::ios::app : std::ios::trunc);
  if (!s.csv) {
    std::fprintf(stderr, "cbi-controller: cannot write %s\n", o.csv.c_str());
    return false;
  }
  s.csv.precision(8);
  if (!append) { s.csv << "update,trials,mean_return_new,mean_policy_return,ess,update_status,elapsed_s\n"; }
  return true;
}

}  // namespace cbi_controller
