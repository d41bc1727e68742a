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
//
// This file is the wiring: options.cpp reads the command line, session.hpp
// sets the run up, run_loop.hpp runs the cycles, summary.hpp prints the end.
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "controller_loop.hpp"
#include "options.hpp"
#include "run_loop.hpp"
#include "session.hpp"
#include "summary.hpp"

namespace {

using cbi_controller::Options;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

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

/// Set-up (a failing step: exit 2), the loop until a signal or the run's
/// end, the final hold command, the summary (exit 0).
template <class Task>
int run(const Options& o) {
  namespace cc = cbi_controller;
  cc::Session<Task> s;
  if (!cc::configure(s, o) || !cc::open_bus(s, o) || !cc::restore_checkpoint(s, o) ||
      !cc::start_checkpoint_writer(s, o)) {
    return 2;
  }
  const std::uint32_t csv_rows = cc::plan_resumed_rows(s, o);
  if (!cc::open_csv(s, o, csv_rows)) { return 2; }
  try_realtime(o.realtime);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const cc::LoopTally tally = cc::RunLoop<Task>(s, o, g_stop).run();

  s.loop->send_final_stop(s.bus);
  if (s.csv.is_open()) { s.csv.flush(); }
  if (s.writer != nullptr) { cc::finish_checkpoints(*s.writer, s.resumed.trials, tally.checkpoint_save_failures); }
  cc::print_run_summary(s, o, tally);
  cc::print_fault_causes(s);
  cc::print_frame_summary(s);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string err;
  if (!cbi_controller::parse(argc, argv, o, err)) {
    std::fprintf(stderr, "iwpgpe-cbi-controller: %s\n(--help lists the options)\n", err.c_str());
    return 2;
  }
  if (o.task == "reaching") { return run<cbi::ReachingMeasurement>(o); }
  return run<cbi::CartPoleMeasurement>(o);
}
