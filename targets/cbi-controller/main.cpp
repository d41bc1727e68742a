// iwpgpe-cbi-controller — the robot-side Linux process: runs the tick
// controller against the CB-i arm over CAN (port/PROTOCOL.md).
//
//   iwpgpe-cbi-controller --interface can0 --task reaching --updates 20 --csv curve.csv
//
// A fixed-rate loop on absolute deadlines (clock_nanosleep, CLOCK_MONOTONIC):
// Sync out, JointState in (waiting at most --state-wait-us), tick, command
// out. SCHED_FIFO and mlockall when permitted (a clear message when not).
// States stale for --stale-ms: safe stop; they come back: re-armed after
// --rearm-ms. A deadline missed by a whole period is counted and the loop
// skips to the next future deadline (the cycle counter jumps, so the tick
// controller sees the gap). SIGINT/SIGTERM: a final hold command, the
// enable request off, a summary, exit 0.
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "checkpoint_writer.hpp"
#include "controller_loop.hpp"
#include "csv_rows.hpp"
#include "strict_number.hpp"
#include "iwpgpe/port/socketcan_transport.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Options {
  std::string interface = "can0";
  int seam_fd = -1;                // test seam: an inherited socket carrying canfd_frame datagrams
  std::string task = "reaching";
  double rate_hz = 1000;
  std::uint32_t updates = 0;       // 0: run until a signal
  double duration_s = 0;           // 0: no limit
  std::string csv;
  double state_wait_us = 0;        // 0: until 80 % of the period has passed
  std::uint32_t max_missed_cycles = cbi::ControllerLoop<cbi::ReachingMeasurement>::kDefaultMaxMissedCycles;
  double stale_ms = 10;
  double rearm_ms = 200;
  std::uint64_t seed = 1;
  bool realtime = true;
  bool evaluate_mean = true;
  bool quiet = false;
  bool lockstep = false;           // no deadlines: each cycle starts when the last one's state arrived
  double torque_scale = 1.0;       // fraction of the arm's torque limits the controller may command
  double velocity_scale = 0.8;     // fraction of the arm's speed limits
  std::string checkpoint;          // "": none
  bool checkpoint_every_update = false;
  bool resume = false;
};

const char* kUsage =
    "usage: iwpgpe-cbi-controller [options]\n"
    "  --interface NAME     SocketCAN interface (CAN FD capable, e.g. can0, vcan0)   [can0]\n"
    "  --task reaching|cart-pole                                                       [reaching]\n"
    "  --rate-hz R          control rate: 1000 or 500 (the arm's PD gains settle it no slower) [1000]\n"
    "  --updates N          stop after N learner updates (0 = until SIGINT/SIGTERM)   [0]\n"
    "  --duration-s S       stop after S seconds (0 = no limit)                       [0]\n"
    "  --csv FILE           learning curve: one row per update                       [none]\n"
    "  --state-wait-us U    per-cycle wait for the joint state (0 = 80 % of a period)  [0]\n"
    "  --max-missed-cycles N  cycles the joint states may skip (lost frames, a late cycle)\n"
    "                       before the tick's watchdog faults, 0..1000                [2]\n"
    "  --stale-ms M         safe stop after M ms without a valid joint state          [10]\n"
    "  --rearm-ms M         re-arm after M ms of valid states following a fault       [200]\n"
    "  --torque-scale F     torque limit = F x the arm's limits, 0 < F <= 1           [1]\n"
    "  --velocity-scale F   speed limit = F x the arm's limits, 0 < F <= 1            [0.8]\n"
    "  --seed N             learner seed                                              [1]\n"
    "  --no-realtime        do not ask for SCHED_FIFO / mlockall\n"
    "  --no-evaluate        no mean-policy trial after each update\n"
    "  --quiet              no progress lines on stderr\n"
    "  --checkpoint FILE    the learner and the run's progress, after every recorded trial, written\n"
    "                       atomically by a normal-priority thread (the loop never waits)   [none]\n"
    "  --checkpoint-every trial|update                                                 [trial]\n"
    "  --resume             continue from --checkpoint FILE if it exists (the robot re-arms it)\n"
    "  --lockstep           simulation only: no deadlines; a cycle waits for the robot's answer\n"
    "                       (--state-wait-us, default 20 ms) and the next starts at once, so the\n"
    "                       loop keeps a simulated robot's pace on a machine too slow for real\n"
    "                       time (the QEMU VM test); the tick's clock stays cycle x period\n"
    "  --seam-fd FD         instead of --interface: an inherited datagram socket carrying\n"
    "                       struct canfd_frame images (tests/port's process seam)\n";

/// Thrown from an option's callback (CLI11 runs it as the option is read, in
/// command-line order) after it wrote `err`: the first bad option ends the
/// parse.
struct Refused {};

// CLI11 recognises the options (--flag VALUE or --flag=VALUE; a repeated one:
// the last wins) and reports a missing value; values are taken as text and
// checked as they are read by targets/common/strict_number.hpp's rules
// (decimal only: no hex, spaces, signs on integers, trailing junk).
bool parse(int argc, char** argv, Options& o, std::string& err) {
  CLI::App app{"iwpgpe-cbi-controller"};
  app.set_help_flag();     // kUsage instead
  app.allow_extras(true);  // an unknown option: the message below
  const auto refuse = [&err](const char* message) {
    err = message;
    throw Refused{};
  };
  const auto value = [&app](const char* flag, const char* type, auto take) {
    app.add_option_function<std::string>(flag, take)->type_name(type)->trigger_on_parse();
  };
  const auto flag = [&app](const char* name, auto take) { app.add_flag_callback(name, take)->trigger_on_parse(); };
  // A real (then `ok(d)` must hold) or an integer in [0, max], else `message`.
  const auto real = [&refuse](const std::string& v, const char* message, auto ok) {
    double d = 0;
    if (!iwpgpe_targets::parse_real(v.c_str(), d) || !ok(d)) { refuse(message); }
    return d;
  };
  const auto integer = [&refuse](const std::string& v, std::uint64_t max, const char* message) {
    std::uint64_t u = 0;
    if (!iwpgpe_targets::parse_uint(v.c_str(), max, u)) { refuse(message); }
    return u;
  };
  flag("-h,--help", [] {
    std::fputs(kUsage, stdout);
    std::exit(0);
  });
  value("--interface", "NAME", [&](const std::string& v) { o.interface = v; });
  value("--seam-fd", "FD", [&](const std::string& v) {
    o.seam_fd = static_cast<int>(integer(v, 1000000, "--seam-fd needs a file descriptor"));
  });
  value("--task", "reaching|cart-pole", [&](const std::string& v) {
    o.task = v;
    if (o.task != "reaching" && o.task != "cart-pole") { refuse("--task must be reaching or cart-pole"); }
  });
  value("--rate-hz", "R", [&](const std::string& v) {
    const double d = real(v, "--rate-hz needs a number", [](double) { return true; });
    const double sub = 1000.0 / d;
    if (!(d >= 1 && d <= 1000) || std::fabs(sub - std::round(sub)) > 1e-9) {
      refuse("--rate-hz must divide 1000 Hz (1000, 500, 250, 200, 100, ...)");
    }
    // Measured (lockstep with iwpgpe-virtual-cbi): at 250 and 100 Hz the PD
    // torque held for a period does not settle the arm; every homing times out.
    if (d < 500) { refuse("--rate-hz below 500 Hz: the arm's PD gains do not settle it (use 1000 or 500)"); }
    o.rate_hz = d;
  });
  value("--updates", "N", [&](const std::string& v) {
    o.updates = static_cast<std::uint32_t>(integer(v, 1000000, "--updates needs 0..1000000"));
  });
  value("--duration-s", "S", [&](const std::string& v) {
    o.duration_s = real(v, "--duration-s needs a number >= 0", [](double d) { return d >= 0; });
  });
  value("--csv", "FILE", [&](const std::string& v) { o.csv = v; });
  value("--checkpoint", "FILE", [&](const std::string& v) {
    if (v.empty()) { refuse("--checkpoint needs a file"); }
    o.checkpoint = v;
  });
  value("--checkpoint-every", "trial|update", [&](const std::string& v) {
    if (v != "trial" && v != "update") { refuse("--checkpoint-every needs trial or update"); }
    o.checkpoint_every_update = v == "update";
  });
  flag("--resume", [&] { o.resume = true; });
  value("--state-wait-us", "U", [&](const std::string& v) {
    o.state_wait_us = real(v, "--state-wait-us needs a number >= 0", [](double d) { return d >= 0; });
  });
  value("--max-missed-cycles", "N", [&](const std::string& v) {
    o.max_missed_cycles = static_cast<std::uint32_t>(integer(v, 1000, "--max-missed-cycles needs 0..1000"));
  });
  value("--stale-ms", "M", [&](const std::string& v) {
    o.stale_ms = real(v, "--stale-ms needs (0, 10000]", [](double d) { return d > 0 && d <= 10000; });
  });
  value("--rearm-ms", "M", [&](const std::string& v) {
    o.rearm_ms = real(v, "--rearm-ms needs (0, 60000]", [](double d) { return d > 0 && d <= 60000; });
  });
  value("--torque-scale", "F", [&](const std::string& v) {
    o.torque_scale = real(v, "--torque-scale needs (0, 1]", [](double d) { return d > 0 && d <= 1; });
  });
  value("--velocity-scale", "F", [&](const std::string& v) {
    o.velocity_scale = real(v, "--velocity-scale needs (0, 1]", [](double d) { return d > 0 && d <= 1; });
  });
  value("--seed", "N", [&](const std::string& v) {
    o.seed = integer(v, UINT64_MAX, "--seed needs an unsigned integer");
  });
  flag("--no-realtime", [&] { o.realtime = false; });
  flag("--no-evaluate", [&] { o.evaluate_mean = false; });
  flag("--quiet", [&] { o.quiet = true; });
  flag("--lockstep", [&] { o.lockstep = true; });
  try {
    app.parse(argc, argv);
  } catch (const Refused&) {
    return false;
  } catch (const CLI::ParseError& e) {
    err = e.what();
    return false;
  }
  if (!app.remaining().empty()) {
    err = "unknown option '" + app.remaining().front() + "'";
    return false;
  }
  if (o.resume && o.checkpoint.empty()) {
    err = "--resume needs --checkpoint FILE";
    return false;
  }
  return true;
}

void try_realtime(bool wanted) {
  if (!wanted) {
    std::fprintf(stderr, "cbi-controller: real-time scheduling not requested (--no-realtime)\n");
    return;
  }
  sched_param sp{};
  sp.sched_priority = 80;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr,
                 "cbi-controller: SCHED_FIFO refused (%s): running with normal scheduling, deadlines may be missed "
                 "(grant CAP_SYS_NICE or an rtprio limit for real-time)\n",
                 std::strerror(errno));
  } else {
    std::fprintf(stderr, "cbi-controller: SCHED_FIFO priority 80\n");
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "cbi-controller: mlockall refused (%s): pages may fault in the loop (raise RLIMIT_MEMLOCK)\n",
                 std::strerror(errno));
  } else {
    std::fprintf(stderr, "cbi-controller: memory locked (mlockall)\n");
  }
}

std::int64_t to_ns(const timespec& t) { return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec; }
timespec from_ns(std::int64_t ns) {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  t.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return t;
}
std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return to_ns(t);
}

template <class Task>
int run(const Options& o) {
  using Loop = cbi::ControllerLoop<Task>;
  auto loop = std::make_unique<Loop>();  // before mlockall's MCL_FUTURE matters: allocated once, here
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
  const iwpgpe::Status cs = loop->configure(c, lc, o.seed);
  if (cs != iwpgpe::Status::kOk) {
    std::fprintf(stderr, "cbi-controller: configuration refused: %s\n", iwpgpe::status_name(cs));
    return 2;
  }

  iwpgpe::port::SocketCanOptions bo;
  bo.fd = true;
  const std::uint32_t ids[] = {static_cast<std::uint32_t>(cbi::proto::MessageId::kRobotFault),
                               static_cast<std::uint32_t>(cbi::proto::MessageId::kJointState),
                               static_cast<std::uint32_t>(cbi::proto::MessageId::kGyro)};
  for (const std::uint32_t id : ids) { (void)bo.add_filter(id); }
  iwpgpe::port::SocketCanTransport bus;
  const auto os = o.seam_fd >= 0 ? bus.adopt(o.seam_fd, bo) : bus.open(o.interface.c_str(), bo);
  if (os != iwpgpe::port::TransportStatus::kOk) {
    std::fprintf(stderr, "cbi-controller: cannot open CAN interface '%s': %s (%s)\n", o.interface.c_str(),
                 iwpgpe::port::transport_status_name(os), std::strerror(bus.last_errno()));
    return 2;
  }

  // ---- checkpoint and resume --------------------------------------------
  using Learner = std::remove_reference_t<decltype(loop->controller().learner())>;
  const std::uint16_t task_id = std::strcmp(Task::kName, "reaching") == 0 ? 0U : 1U;
  cbi::RunProgress resumed;
  resumed.task = task_id;
  bool restored = false;  // a checkpoint was loaded
  if (o.resume) {
    iwpgpe::port::FileStore in;
    std::vector<std::uint8_t> record(cbi::kRunRecordHeaderBytes + Learner::kCheckpointBytes);
    std::size_t size = 0;
    iwpgpe::Status ls = in.init(o.checkpoint.c_str());
    if (ls == iwpgpe::Status::kOk) { ls = in.load(record.data(), record.size(), &size); }
    if (ls == iwpgpe::Status::kOk) {
      const std::uint8_t* learner = nullptr;
      std::size_t learner_size = 0;
      if (!cbi::decode_run_record(record.data(), size, task_id, resumed, learner, learner_size)) {
        std::fprintf(stderr, "cbi-controller: --resume: %s is not a checkpoint of this program and task\n",
                     o.checkpoint.c_str());
        return 2;
      }
      ls = loop->controller().restore_learner(learner, learner_size);
      if (ls != iwpgpe::Status::kOk) {
        std::fprintf(stderr, "cbi-controller: --resume: the learner refused %s: %s\n", o.checkpoint.c_str(),
                     iwpgpe::status_name(ls));
        return 2;
      }
      restored = true;
      std::fprintf(stderr, "cbi-controller: resumed: updates %u trials %u\n", resumed.updates, resumed.trials);
    } else if (ls != iwpgpe::Status::kNoData) {
      std::fprintf(stderr, "cbi-controller: --resume: cannot read %s: %s\n", o.checkpoint.c_str(),
                   iwpgpe::status_name(ls));
      return 2;
    }
  }
  std::unique_ptr<cbi::CheckpointWriter> writer;
  if (!o.checkpoint.empty()) {
    writer = std::make_unique<cbi::CheckpointWriter>();
    std::string werr;
    // Started before try_realtime(): the thread keeps normal scheduling.
    if (!writer->start(o.checkpoint, Learner::kCheckpointBytes, werr)) {
      std::fprintf(stderr, "cbi-controller: %s\n", werr.c_str());
      return 2;
    }
  }

  // The learning-curve rows a checkpoint accounts for (every row is written
  // before the checkpoint offered after it; resume with the same options).
  // With the mean-policy trials, row k follows update k's evaluation:
  // checkpoints after trials come after row `updates` (rows 0..updates; the
  // resumed run goes on learning, an update that is due first, as the
  // uninterrupted run would), a checkpoint at an update comes before its
  // evaluation (rows 0..updates-1; the resumed run evaluates the restored
  // mean for row `updates`). Without them row k is written at update k
  // (rows 1..updates). A kill after a row and before its checkpoint leaves
  // one more row, which the resumed run writes again: cut it.
  const bool row_of_updates_written = o.evaluate_mean && !o.checkpoint_every_update;
  const std::uint32_t csv_rows = resumed.updates + (row_of_updates_written ? 1U : 0U);
  if (restored && row_of_updates_written) { loop->controller().request_learning(); }
  // The row of update --updates is already accounted for: nothing left to run.
  const std::int64_t last_row = static_cast<std::int64_t>(csv_rows) - (o.evaluate_mean ? 1 : 0);
  const bool already_done = restored && o.updates > 0 && last_row >= static_cast<std::int64_t>(o.updates);
  std::ofstream csv;
  if (!o.csv.empty()) {
    const bool append = restored && csv_rows > 0;
    std::string cut_error;
    if (append && !iwpgpe_targets::truncate_csv(o.csv, csv_rows, cut_error)) {
      std::fprintf(stderr, "cbi-controller: --resume: %s\n", cut_error.c_str());
      return 2;
    }
    csv.open(o.csv, append ? std::ios::app : std::ios::trunc);
    if (!csv) {
      std::fprintf(stderr, "cbi-controller: cannot write %s\n", o.csv.c_str());
      return 2;
    }
    csv.precision(8);
    if (!append) { csv << "update,trials,mean_return_new,mean_policy_return,ess,update_status,elapsed_s\n"; }
  }
  try_realtime(o.realtime);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(period_s * 1e9));
  const std::int64_t wait_ns = o.state_wait_us > 0 ? static_cast<std::int64_t>(o.state_wait_us * 1e3)
                               : (o.lockstep ? 20000000 : period_ns * 8 / 10);
  const std::int64_t start = now_ns();
  std::int64_t deadline = start;
  std::uint32_t cycle = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t skipped_cycles = 0;
  std::uint32_t trials = resumed.trials;
  double sum_new = resumed.batch_return_sum;
  std::uint32_t n_new = resumed.batch_trials;
  const std::uint32_t updates_before = resumed.updates;  // a resumed run counts on from there
  double pending_mean_new = std::nan("");
  const auto& ctl = loop->controller();
  if (already_done) { std::fprintf(stderr, "cbi-controller: --resume: update %u was already reached\n", o.updates); }
  while (g_stop == 0 && !already_done) {
    const timespec ts = from_ns(deadline);
    while (!o.lockstep && clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && g_stop == 0) {}
    if (g_stop != 0) { break; }
    loop->begin_cycle(bus, cycle);
    const cbi::Progress p = loop->finish_cycle(bus, wait_ns);
    const double elapsed = static_cast<double>(now_ns() - start) * 1e-9;
    if (p.rollout_recorded) {
      ++trials;
      sum_new += p.return_value;
      ++n_new;
    }
    const std::uint32_t updates_now = updates_before + p.updates;
    bool row = false;
    double mean_policy = std::nan("");
    if (p.update) {
      pending_mean_new = n_new > 0 ? sum_new / n_new : std::nan("");
      sum_new = 0;
      n_new = 0;
      row = !o.evaluate_mean;
    }
    if (p.evaluation) {
      mean_policy = p.return_value;
      row = true;
    }
    if (row) {  // before the checkpoint of this cycle is offered (the resume's CSV rows above)
      const auto& u = ctl.last_update();
      if (csv.is_open()) {
        csv << updates_now << "," << trials << "," << pending_mean_new << "," << mean_policy << ","
            << u.effective_sample_size << "," << iwpgpe::status_name(u.status) << "," << elapsed << std::endl;
      }
      if (!o.quiet) {
        std::fprintf(stderr, "update %u  trials %u  mean return %.4f  mean-policy return %.4f  %.1f s\n", updates_now,
                     trials, pending_mean_new, mean_policy, elapsed);
      }
    }
    if (writer != nullptr) {
      if ((p.rollout_recorded && !o.checkpoint_every_update) || (p.update && o.checkpoint_every_update)) {
        // Serialise now (tens of µs, no system call); the thread writes it.
        (void)ctl.learner().save(writer->learner_buffer(), Learner::kCheckpointBytes);
        writer->offer(cbi::RunProgress{task_id, trials, updates_now, sum_new, n_new});
      } else {
        writer->poll();
      }
    }
    if (o.updates > 0 && row && updates_now >= o.updates) { break; }  // the row of update N is out
    if (o.duration_s > 0 && elapsed >= o.duration_s) { break; }
    // Next absolute deadline; a whole missed period is counted and skipped.
    deadline += period_ns;
    ++cycle;
    const std::int64_t late = now_ns() - deadline;
    if (!o.lockstep && late > period_ns) {
      const std::int64_t skip = late / period_ns;
      ++deadline_misses;
      skipped_cycles += static_cast<std::uint64_t>(skip);
      deadline += skip * period_ns;
      cycle += static_cast<std::uint32_t>(skip);
    }
  }
  loop->send_final_stop(bus);
  if (csv.is_open()) { csv.flush(); }
  if (writer != nullptr) {
    const bool flushed = writer->flush();
    std::printf("summary: checkpoints_written=%llu checkpoint_failures=%llu superseded=%llu resumed_trials=%u%s\n",
                static_cast<unsigned long long>(writer->written()),
                static_cast<unsigned long long>(writer->failures()),
                static_cast<unsigned long long>(writer->superseded()), resumed.trials,
                flushed ? "" : " (the last write failed)");
    writer->stop();
  }

  const auto& s = loop->stats();
  const auto& d = loop->decoder_counters();
  const auto& t = bus.counters();
  using CS = cbi::proto::CodecStatus;
  const auto rej = [&](CS code) { return d.rejected[static_cast<int>(code)]; };
  std::printf("summary: mode=%s\n", o.lockstep ? "lockstep" : "real-time");
  std::printf("summary: task=%s rate_hz=%g cycles=%llu updates=%u trials=%u rollouts=%u discarded_rollouts=%u\n",
              Task::kName, o.rate_hz, static_cast<unsigned long long>(s.cycles), updates_before + ctl.updates(), trials,
              ctl.rollouts_completed(), ctl.discarded_rollouts());
  std::printf("summary: deadline_misses=%llu skipped_cycles=%llu states=%llu missed_states=%llu late_states=%llu\n",
              static_cast<unsigned long long>(deadline_misses), static_cast<unsigned long long>(skipped_cycles),
              static_cast<unsigned long long>(s.states), static_cast<unsigned long long>(s.missed_states),
              static_cast<unsigned long long>(s.late_states));
  std::printf("summary: safe_stops=%llu resumptions=%llu rollouts_since_resumption=%llu faults=%llu rearms=%llu "
              "estop_cycles=%llu\n",
              static_cast<unsigned long long>(s.safe_stops), static_cast<unsigned long long>(s.resumptions),
              static_cast<unsigned long long>(s.rollouts_since_resumption),
              static_cast<unsigned long long>(s.faults), static_cast<unsigned long long>(s.rearms),
              static_cast<unsigned long long>(s.estop_cycles));
  std::printf("summary: fault_causes");  // the status of each tick that entered the fault phase
  for (std::size_t i = 1; i < iwpgpe::kStatusCount; ++i) {
    const auto code = static_cast<iwpgpe::Status>(i);
    const std::uint32_t n = loop->fault_causes().count(code);
    if (n != 0) { std::printf(" %s=%u", iwpgpe::status_name(code), n); }
  }
  std::printf("\n");
  std::printf(
      "summary: malformed_frames=%u accepted_frames=%u bad_crc=%u counter_jump=%u repeated=%u wrong_length=%u "
      "unknown_id=%u out_of_range=%u frames_lost=%u\n",
      d.malformed(), d.accepted, rej(CS::kBadCrc), rej(CS::kCounterJump), rej(CS::kRepeated), rej(CS::kWrongLength),
      rej(CS::kUnknownId), rej(CS::kOutOfRange), d.frames_lost);
  std::printf("summary: commands_sent=%llu send_failures=%llu bus_errors=%llu rx_frames=%u rx_overflows=%u "
              "error_frames=%u bus_off=%u\n",
              static_cast<unsigned long long>(s.commands_sent), static_cast<unsigned long long>(s.send_failures),
              static_cast<unsigned long long>(s.bus_errors), t.frames_received, t.rx_overflows, t.error_frames,
              t.bus_off);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string err;
  if (!parse(argc, argv, o, err)) {
    std::fprintf(stderr, "iwpgpe-cbi-controller: %s\n(--help lists the options)\n", err.c_str());
    return 2;
  }
  if (o.task == "reaching") { return run<cbi::ReachingMeasurement>(o); }
  return run<cbi::CartPoleMeasurement>(o);
}
