// Command-line options of iwpgpe-cbi-controller (the usage text: options.cpp).
#pragma once

#include <cstdint>
#include <string>

#include "controller_loop.hpp"

namespace cbi_controller {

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

/// Reads the command line into `o`. --help prints the usage and exits 0.
/// False: `err` says why (the first bad option, an unknown one, a missing
/// value, --resume without --checkpoint); nothing else was touched.
bool parse(int argc, char** argv, Options& o, std::string& err);

}  // namespace cbi_controller
