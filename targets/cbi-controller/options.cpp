// iwpgpe-cbi-controller's command line: CLI11 recognises the options
// (--flag VALUE or --flag=VALUE; a repeated one: the last wins) and reports a
// missing value; values are taken as text and checked as they are read by
// targets/common/strict_number.hpp's rules (decimal only: no hex, spaces,
// signs on integers, trailing junk).
#include "options.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_options.hpp"
#include "strict_number.hpp"

namespace cbi_controller {
namespace {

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

// An option's callback that refuses its value writes `err` and throws
// Refused (cli_options.hpp): the first bad option ends the parse.
using iwpgpe_targets::Refused;

/// The CLI11 app and the checks every option's callback shares. The add_*
/// groups register the options in the order of the usage text; each callback
/// writes its field of `o` or refuses with its message.
class CommandLine {
 public:
  CommandLine(Options& o, std::string& err) : o_(o), err_(err) {
    app_.set_help_flag();     // kUsage instead
    app_.allow_extras(true);  // an unknown option: the message in read()
  }
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  void add_help() {
    flag("-h,--help", [] {
      std::fputs(kUsage, stdout);
      std::exit(0);
    });
  }

  /// Where the frames go: a SocketCAN interface or the test seam's socket.
  void add_bus_options() {
    value("--interface", "NAME", [this](const std::string& v) { o_.interface = v; });
    value("--seam-fd", "FD", [this](const std::string& v) {
      o_.seam_fd = static_cast<int>(integer(v, 1000000, "--seam-fd needs a file descriptor"));
    });
  }

  /// What is learnt, at which rate, for how long, and the learning curve.
  void add_run_options() {
    value("--task", "reaching|cart-pole", [this](const std::string& v) {
      o_.task = v;
      if (o_.task != "reaching" && o_.task != "cart-pole") { refuse("--task must be reaching or cart-pole"); }
    });
    value("--rate-hz", "R", [this](const std::string& v) {
      const double d = real(v, "--rate-hz needs a number", [](double) { return true; });
      const double sub = 1000.0 / d;
      if (!(d >= 1 && d <= 1000) || std::fabs(sub - std::round(sub)) > 1e-9) {
        refuse("--rate-hz must divide 1000 Hz (1000, 500, 250, 200, 100, ...)");
      }
      // Measured (lockstep with iwpgpe-virtual-cbi): at 250 and 100 Hz the PD
      // torque held for a period does not settle the arm; every homing times out.
      if (d < 500) { refuse("--rate-hz below 500 Hz: the arm's PD gains do not settle it (use 1000 or 500)"); }
      o_.rate_hz = d;
    });
    value("--updates", "N", [this](const std::string& v) {
      o_.updates = static_cast<std::uint32_t>(integer(v, 1000000, "--updates needs 0..1000000"));
    });
    value("--duration-s", "S", [this](const std::string& v) {
      o_.duration_s = real(v, "--duration-s needs a number >= 0", [](double d) { return d >= 0; });
    });
    value("--csv", "FILE", [this](const std::string& v) { o_.csv = v; });
  }

  /// The checkpoint file, how often it is written, and --resume from it.
  void add_checkpoint_options() {
    value("--checkpoint", "FILE", [this](const std::string& v) {
      if (v.empty()) { refuse("--checkpoint needs a file"); }
      o_.checkpoint = v;
    });
    value("--checkpoint-every", "trial|update", [this](const std::string& v) {
      if (v != "trial" && v != "update") { refuse("--checkpoint-every needs trial or update"); }
      o_.checkpoint_every_update = v == "update";
    });
    flag("--resume", [this] { o_.resume = true; });
  }

  /// The cycle's timing, the safety thresholds, the limits and the seed.
  void add_loop_options() {
    value("--state-wait-us", "U", [this](const std::string& v) {
      o_.state_wait_us = real(v, "--state-wait-us needs a number >= 0", [](double d) { return d >= 0; });
    });
    value("--max-missed-cycles", "N", [this](const std::string& v) {
      o_.max_missed_cycles = static_cast<std::uint32_t>(integer(v, 1000, "--max-missed-cycles needs 0..1000"));
    });
    value("--stale-ms", "M", [this](const std::string& v) {
      o_.stale_ms = real(v, "--stale-ms needs (0, 10000]", [](double d) { return d > 0 && d <= 10000; });
    });
    value("--rearm-ms", "M", [this](const std::string& v) {
      o_.rearm_ms = real(v, "--rearm-ms needs (0, 60000]", [](double d) { return d > 0 && d <= 60000; });
    });
    value("--torque-scale", "F", [this](const std::string& v) {
      o_.torque_scale = real(v, "--torque-scale needs (0, 1]", [](double d) { return d > 0 && d <= 1; });
    });
    value("--velocity-scale", "F", [this](const std::string& v) {
      o_.velocity_scale = real(v, "--velocity-scale needs (0, 1]", [](double d) { return d > 0 && d <= 1; });
    });
    value("--seed", "N", [this](const std::string& v) {
      o_.seed = integer(v, UINT64_MAX, "--seed needs an unsigned integer");
    });
  }

  /// The on/off switches without a value.
  void add_switches() {
    flag("--no-realtime", [this] { o_.realtime = false; });
    flag("--no-evaluate", [this] { o_.evaluate_mean = false; });
    flag("--quiet", [this] { o_.quiet = true; });
    flag("--lockstep", [this] { o_.lockstep = true; });
  }

  /// Runs the callbacks in command-line order, then the checks across options.
  bool read(int argc, char** argv) {
    if (!iwpgpe_targets::parse_options(app_, argc, argv, err_)) { return false; }
    if (!app_.remaining().empty()) {
      err_ = "unknown option '" + app_.remaining().front() + "'";
      return false;
    }
    if (o_.resume && o_.checkpoint.empty()) {
      err_ = "--resume needs --checkpoint FILE";
      return false;
    }
    return true;
  }

 private:
  [[noreturn]] void refuse(const char* message) {
    err_ = message;
    throw Refused{};
  }
  template <class Take>
  void value(const char* name, const char* type, Take take) {
    iwpgpe_targets::value_option(app_, name, type, take);
  }
  template <class Take>
  void flag(const char* name, Take take) {
    iwpgpe_targets::flag_option(app_, name, take);
  }
  /// A real (then `ok(d)` must hold), else `message`.
  template <class Ok>
  double real(const std::string& v, const char* message, Ok ok) {
    double d = 0;
    if (!iwpgpe_targets::parse_real(v.c_str(), d) || !ok(d)) { refuse(message); }
    return d;
  }
  /// An integer in [0, max], else `message`.
  std::uint64_t integer(const std::string& v, std::uint64_t max, const char* message) {
    std::uint64_t u = 0;
    if (!iwpgpe_targets::parse_uint(v.c_str(), max, u)) { refuse(message); }
    return u;
  }

  CLI::App app_{"iwpgpe-cbi-controller"};
  Options& o_;
  std::string& err_;
};

}  // namespace

bool parse(int argc, char** argv, Options& o, std::string& err) {
  CommandLine cl(o, err);
  cl.add_help();
  cl.add_bus_options();
  cl.add_run_options();
  cl.add_checkpoint_options();
  cl.add_loop_options();
  cl.add_switches();
  return cl.read(argc, argv);
}

}  // namespace cbi_controller
