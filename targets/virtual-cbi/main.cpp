// iwpgpe-virtual-cbi — the simulated CB-i arm (sim/) behind the CAN
// protocol (port/PROTOCOL.md), so iwpgpe-cbi-controller runs end to end
// against a simulated robot over a CAN interface.
//
//   iwpgpe-virtual-cbi --interface vcan0 --task cart-pole --rate-hz 1000
//
// Event-driven: every received frame is handled at once (virtual_robot.hpp);
// the plant advances on each Sync from the controller, so the robot keeps
// the controller's pace whatever the machine's speed. Runs until SIGINT /
// SIGTERM, then prints a summary.
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "cbi_bus.hpp"
#include "iwpgpe/port/socketcan_transport.hpp"
#include "virtual_robot.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const char* kUsage =
    "usage: iwpgpe-virtual-cbi [options]\n"
    "  --interface NAME   SocketCAN interface (CAN FD capable)          [vcan0]\n"
    "  --task reaching|cart-pole  (cart-pole: Gyro frames are sent)      [reaching]\n"
    "  --rate-hz R        the controller's rate; divides 1000 Hz         [1000]\n"
    "  --command-timeout-ms M  brake after M ms without a valid command [20]\n"
    "  --no-torque-sensor the drives report no measured torque (JointState status bit 5\n"
    "                     clear, torque field 0); by default each joint reports the applied\n"
    "                     torque + offset + N(0, 0.03 N·m) noise in 0.01 N·m steps (seed 19)\n"
    "  --no-realtime      do not ask for SCHED_FIFO / mlockall (asked by default: the\n"
    "                     simulated drives must answer each Sync within the controller's wait)\n"
    "  --seam-fd FD       instead of --interface: an inherited datagram socket carrying\n"
    "                     struct canfd_frame images (tests/port's process seam)\n";

struct Options {
  std::string interface = "vcan0";
  std::string task = "reaching";
  double rate_hz = 1000;
  double command_timeout_ms = 20;
  int seam_fd = -1;  // test seam: an inherited socket carrying canfd_frame datagrams
  bool realtime = true;
  bool torque_sensor = true;
};

enum class Parsed { kRun, kHelp, kRefused };

/// One option with a value (`a` and its value `v`); false after its message.
bool parse_value(const std::string& a, const char* v, Options& o) {
  char* end = nullptr;
  if (a == "--interface") {
    o.interface = v;
  } else if (a == "--seam-fd") {
    const long fd = std::strtol(v, &end, 10);
    if (*end != '\0' || fd < 0 || fd > 1000000) {
      std::fprintf(stderr, "iwpgpe-virtual-cbi: --seam-fd needs a file descriptor\n");
      return false;
    }
    o.seam_fd = static_cast<int>(fd);
  } else if (a == "--task") {
    o.task = v;
    if (o.task != "reaching" && o.task != "cart-pole") {
      std::fprintf(stderr, "iwpgpe-virtual-cbi: --task must be reaching or cart-pole\n");
      return false;
    }
  } else if (a == "--rate-hz") {
    o.rate_hz = std::strtod(v, &end);
    const double sub = 1000.0 / o.rate_hz;
    if (*end != '\0' || !(o.rate_hz >= 1 && o.rate_hz <= 1000) || std::fabs(sub - std::round(sub)) > 1e-9) {
      std::fprintf(stderr, "iwpgpe-virtual-cbi: --rate-hz must divide 1000 Hz\n");
      return false;
    }
  } else if (a == "--command-timeout-ms") {
    o.command_timeout_ms = std::strtod(v, &end);
    if (*end != '\0' || !(o.command_timeout_ms > 0 && o.command_timeout_ms <= 10000)) {
      std::fprintf(stderr, "iwpgpe-virtual-cbi: --command-timeout-ms needs (0, 10000]\n");
      return false;
    }
  } else {
    std::fprintf(stderr, "iwpgpe-virtual-cbi: unknown option '%s'\n%s", a.c_str(), kUsage);
    return false;
  }
  return true;
}

/// The command line, read left to right; the first bad option ends it with
/// its message. --help prints the usage.
Parsed parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return Parsed::kHelp;
    }
    if (a == "--no-realtime") {
      o.realtime = false;
      continue;
    }
    if (a == "--no-torque-sensor") {
      o.torque_sensor = false;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "iwpgpe-virtual-cbi: %s needs a value (or is unknown)\n%s", a.c_str(), kUsage);
      return Parsed::kRefused;
    }
    if (!parse_value(a, argv[++i], o)) { return Parsed::kRefused; }
  }
  return Parsed::kRun;
}

/// The simulated arm at the controller's rate, its timeouts in cycles;
/// nullptr (after the message) if the plant does not reset.
std::unique_ptr<cbi::VirtualRobot> make_robot(const Options& o) {
  const double period_s = 1.0 / o.rate_hz;
  cbi::VirtualRobotConfig c;
  c.substeps = static_cast<std::uint32_t>(std::lround(1000.0 / o.rate_hz));
  c.gyro = o.task == "cart-pole";
  c.command_timeout_cycles =
      static_cast<std::uint32_t>(std::max(1.0, std::round(o.command_timeout_ms * 1e-3 / period_s)));
  c.heartbeat_timeout_cycles = static_cast<std::uint32_t>(std::max(1.0, std::round(0.05 / period_s)));
  c.fault_every = static_cast<std::uint32_t>(std::max(1.0, std::round(0.01 / period_s)));
  c.torque_sensor = o.torque_sensor;
  auto robot = std::make_unique<cbi::VirtualRobot>();
  if (robot->reset(c) != iwpgpe::Status::kOk) {
    std::fprintf(stderr, "iwpgpe-virtual-cbi: plant reset failed\n");
    return nullptr;
  }
  return robot;
}

/// CAN FD, receiving only the controller's frames: --interface, or --seam-fd's socket.
bool open_bus(iwpgpe::port::SocketCanTransport& bus, const Options& o) {
  using cbi::proto::MessageId;
  const MessageId controller[] = {MessageId::kControllerHeartbeat, MessageId::kSync, MessageId::kJointCommand};
  return iwpgpe_targets::open_cbi_bus(bus, controller, o.seam_fd, o.interface, "iwpgpe-virtual-cbi");
}

/// SCHED_FIFO and mlockall unless --no-realtime; a refusal is reported, not fatal.
void try_realtime(bool wanted) {
  if (!wanted) { return; }
  sched_param sp{};
  sp.sched_priority = 79;  // just below the controller's 80
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr, "virtual-cbi: SCHED_FIFO refused (%s): normal scheduling, replies may be late\n",
                 std::strerror(errno));
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "virtual-cbi: mlockall refused (%s)\n", std::strerror(errno));
  }
}

/// Every received frame handled at once, until SIGINT / SIGTERM.
void serve(cbi::VirtualRobot& robot, iwpgpe::port::SocketCanTransport& bus) {
  while (g_stop == 0) {
    iwpgpe::port::CanFrame f;
    const auto s = bus.receive(f, 100000000);  // 100 ms, so a signal is seen promptly
    if (s == iwpgpe::port::TransportStatus::kOk) { robot.handle(f, bus); }
  }
}

void print_summary(const cbi::VirtualRobot& robot) {
  const auto& st = robot.stats();
  const auto& d = robot.decoder_counters();
  std::printf("summary: syncs=%llu commands=%llu heartbeats=%llu states_sent=%llu send_failures=%llu\n",
              static_cast<unsigned long long>(st.syncs), static_cast<unsigned long long>(st.commands),
              static_cast<unsigned long long>(st.heartbeats), static_cast<unsigned long long>(st.states_sent),
              static_cast<unsigned long long>(st.send_failures));
  std::printf("summary: brake_engagements=%llu braking_cycles=%llu skipped_cycles=%llu plant_steps=%llu "
              "malformed_frames=%u accepted_frames=%u\n",
              static_cast<unsigned long long>(st.brake_engagements), static_cast<unsigned long long>(st.braking_cycles),
              static_cast<unsigned long long>(st.skipped_cycles), static_cast<unsigned long long>(st.plant_steps),
              d.malformed(), d.accepted);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const Parsed parsed = parse(argc, argv, o);
  if (parsed != Parsed::kRun) { return parsed == Parsed::kHelp ? 0 : 2; }
  const auto robot = make_robot(o);
  if (robot == nullptr) { return 2; }
  iwpgpe::port::SocketCanTransport bus;
  if (!open_bus(bus, o)) { return 2; }
  try_realtime(o.realtime);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::fprintf(stderr, "virtual-cbi: %s on %s at %g Hz, torque sensors %s\n", o.task.c_str(), o.interface.c_str(),
               o.rate_hz, o.torque_sensor ? "on" : "off");
  serve(*robot, bus);
  print_summary(*robot);
  return 0;
}
