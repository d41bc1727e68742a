// iwpgpe-socketcan-selftest <ifname> — the SocketCAN transport against a real
// SocketCAN interface (vcan0 at mtu 72 in the test VM; a real can0 works too
// but then needs a second node or a loopback-capable bus).
//
// One line per check ("ok   …", "FAIL …: why", "skip …: why"), then
// "selftest: N passed, M failed". Exit 0 iff nothing failed; 77 (ctest: skipped)
// when the kernel has no PF_CAN or the interface does not exist.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "iwpgpe/port/socketcan_transport.hpp"
#include "socketcan_test_frames.hpp"

using namespace iwpgpe_test::socketcan;  // CanFrame, TransportStatus, port:: … (socketcan_test_frames.hpp)

namespace {

int g_passed = 0;
int g_failed = 0;
int g_skipped = 0;

void check(bool ok, const char* name, const char* why = "") {
  if (ok) {
    ++g_passed;
    std::printf("ok   %s\n", name);
  } else {
    ++g_failed;
    std::printf("FAIL %s: %s\n", name, why);
  }
  std::fflush(stdout);
}

void skip(const char* name, const char* why) {
  ++g_skipped;
  std::printf("skip %s: %s\n", name, why);
  std::fflush(stdout);
}

/// Reads until nothing came for 20 ms; returns how many data frames.
int drain(SocketCanTransport& t) {
  CanFrame f;
  int n = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    const TransportStatus s = t.receive(f, 20 * kMs);
    if (s == TransportStatus::kTimeout) { break; }
    if (s == TransportStatus::kOk) { ++n; }
  }
  return n;
}

/// Sends, retrying kWouldBlock for up to 100 ms.
TransportStatus send_retry(SocketCanTransport& t, const CanFrame& f) {
  TransportStatus s = t.send(f);
  for (int i = 0; i < 100 && s == TransportStatus::kWouldBlock; ++i) {
    usleep(1000);
    s = t.send(f);
  }
  return s;
}

char g_why[256];
const char* why(const char* fmt, TransportStatus s, const SocketCanTransport& t) {
  std::snprintf(g_why, sizeof(g_why), "%s: status %s, errno %d (%s) from %s", fmt, transport_status_name(s),
                t.last_errno(), std::strerror(t.last_errno()), t.last_error_call());
  return g_why;
}

/// One frame from -> to: sent, received within 200 ms with the same id,
/// length, flags and bytes.
void check_one_way(SocketCanTransport& from, SocketCanTransport& to, const CanFrame& f, const char* name) {
  CanFrame got;
  const TransportStatus s = from.send(f);
  const TransportStatus r = to.receive(got, 200 * kMs);
  check(s == TransportStatus::kOk && r == TransportStatus::kOk && same_payload(got, f), name,
        why("send/receive", r, to));
}

/// Writes one error frame from a plain CAN_RAW socket. Returns errno, 0 on success.
int send_error_frame(int raw, canid_t classes, std::uint8_t d1) {
  struct can_frame f {};
  f.can_id = CAN_ERR_FLAG | classes;
  f.len = CAN_ERR_DLC;
  f.data[1] = d1;
  return ::write(raw, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f)) ? 0 : errno;
}

void error_frame_checks(const char* ifname, SocketCanTransport& a) {
  const int raw = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  struct sockaddr_can addr {};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(ifname));
  if (raw < 0 || ::bind(raw, reinterpret_cast<const struct sockaddr*>(&addr), sizeof(addr)) != 0) {
    std::snprintf(g_why, sizeof(g_why), "raw socket: errno %d (%s)", errno, std::strerror(errno));
    check(false, "error frames: raw injector socket", g_why);
    if (raw >= 0) { ::close(raw); }
    return;
  }
  CanFrame got;
  const int err = send_error_frame(raw, CAN_ERR_BUSOFF, 0);
  if (err != 0) {
    std::snprintf(g_why, sizeof(g_why), "the kernel refuses to send an error frame from user space: errno %d (%s)",
                  err, std::strerror(err));
    skip("error frames (bus-off, error-passive, warning, restarted)", g_why);
    ::close(raw);
    return;
  }
  TransportStatus s = a.receive(got, 200 * kMs);
  if (s == TransportStatus::kTimeout) {
    skip("error frames (bus-off, error-passive, warning, restarted)",
         "the error frame was sent but this kernel does not loop it back to other sockets");
    ::close(raw);
    return;
  }
  check(s == TransportStatus::kBusOff && a.counters().bus_off == 1, "error frame: CAN_ERR_BUSOFF -> bus_off",
        why("expected bus_off", s, a));
  (void)send_error_frame(raw, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE);
  s = a.receive(got, 200 * kMs);
  check(s == TransportStatus::kErrorPassive, "error frame: CAN_ERR_CRTL_RX_PASSIVE -> error_passive",
        why("expected error_passive", s, a));
  (void)send_error_frame(raw, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  s = a.receive(got, 200 * kMs);
  check(s == TransportStatus::kErrorPassive && a.counters().error_passive == 2,
        "error frame: CAN_ERR_CRTL_TX_PASSIVE -> error_passive", why("expected error_passive", s, a));
  (void)send_error_frame(raw, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING);
  (void)send_error_frame(raw, CAN_ERR_RESTARTED, 0);
  s = a.receive(got, 50 * kMs);
  check(s == TransportStatus::kTimeout && a.counters().error_warning == 1 && a.counters().controller_restarts == 1,
        "error frames: warning and restarted counted, not reported", why("expected timeout", s, a));
  // Lost arbitration is not subscribed by default: the kernel's error filter drops it.
  (void)send_error_frame(raw, CAN_ERR_LOSTARB, 0);
  s = a.receive(got, 50 * kMs);
  check(s == TransportStatus::kTimeout && a.counters().error_frames == 5,
        "error frames: unsubscribed class (lost arbitration) not delivered", why("expected timeout", s, a));
  ::close(raw);
}

}  // namespace

int main(int argc, char** argv) {
  const char* ifname = argc > 1 ? argv[1] : "vcan0";
  std::printf("iwpgpe-socketcan-selftest on %s\n", ifname);

  // A: the controller's view (kernel filter on the CB-i robot→controller IDs + a test range).
  SocketCanOptions oa;
  oa.add_filter(0x010);
  oa.add_filter(0x180);
  oa.add_filter(0x190);
  oa.filters[oa.filter_count++] = port::SocketCanFilter{0x700, 0x7F0, false};  // 0x700–0x70F
  SocketCanTransport a;
  TransportStatus s = a.open(ifname, oa);
  if (s != TransportStatus::kOk) {
    if (a.last_errno() == EAFNOSUPPORT) {
      std::printf("skip: this kernel has no PF_CAN (socket: %s); load can, can-raw, vcan or run in the VM\n",
                  std::strerror(a.last_errno()));
      return 77;
    }
    if (s == TransportStatus::kIoError && a.last_errno() == ENODEV) {
      std::printf("skip: no SocketCAN interface %s (ip link add dev %s type vcan; ip link set %s mtu 72 up)\n",
                  ifname, ifname, ifname);
      return 77;
    }
    if (a.last_errno() == EMSGSIZE) {
      check(false, "open with kernel filters (FD)", "interface MTU is not 72 (CAN FD): ip link set <if> mtu 72");
    } else {
      check(false, "open with kernel filters (FD)", why("open failed", s, a));
    }
    std::printf("selftest: %d passed, %d failed\n", g_passed, g_failed);
    return 1;
  }
  check(a.is_open() && a.kernel_filters() && a.kernel_timestamps(), "open with kernel filters (FD)");
  SocketCanTransport b;
  s = b.open(ifname);
  check(s == TransportStatus::kOk, "open a second transport on the same interface", why("open", s, b));
  if (s != TransportStatus::kOk) {
    std::printf("selftest: %d passed, %d failed\n", g_passed, g_failed);
    return 1;
  }
  drain(a);
  drain(b);

  CanFrame got;
  // Classic and FD frames both ways.
  check_one_way(b, a, make_frame(0x010, 8, false, 3), "classic frame B -> A (0x010, 8 bytes)");
  check_one_way(b, a, make_frame(0x180, 32, true, 5), "FD frame with BRS B -> A (0x180, 32 bytes)");
  check_one_way(b, a, make_frame(0x190, 12, true, 9), "FD frame B -> A (0x190, 12 bytes)");
  check_one_way(a, b, make_frame(0x100, 32, true, 11), "FD frame A -> B (0x100, 32 bytes)");
  check_one_way(a, b, make_frame(0x080, 8, false, 13), "classic frame A -> B (0x080, 8 bytes)");
  check(a.receive(got, 20 * kMs) == TransportStatus::kTimeout, "own frames not received (CAN_RAW_RECV_OWN_MSGS off)");

  // Kernel filter: 0x123 and 0x710 never reach A; 0x70A does.
  (void)b.send(make_frame(0x123, 8, false));
  (void)b.send(make_frame(0x710, 2, false));
  (void)b.send(make_frame(0x70A, 2, false));
  TransportStatus r = a.receive(got, 200 * kMs);
  check(r == TransportStatus::kOk && got.id == 0x70A, "kernel filter: 0x123 and 0x710 not delivered, 0x70A is",
        why("first frame", r, a));
  r = a.receive(got, 20 * kMs);
  check(r == TransportStatus::kTimeout && a.counters().filtered_out == 0,
        "kernel filter: nothing else queued, no software filtering");

  // Timestamps.
  bool stamps_ok = true;
  std::int64_t previous = 0;
  for (int i = 0; i < 20 && stamps_ok; ++i) {
    const std::int64_t before = mono_ns();
    if (send_retry(b, make_frame(0x180, 32, true, static_cast<std::uint8_t>(i))) != TransportStatus::kOk) {
      stamps_ok = false;
      break;
    }
    r = a.receive(got, 200 * kMs);
    const std::int64_t after = mono_ns();
    stamps_ok = r == TransportStatus::kOk && got.timestamp_ns >= before - kMs && got.timestamp_ns <= after &&
                got.timestamp_ns >= previous && a.last_timestamp_source() == SocketCanTimestampSource::kKernel;
    previous = got.timestamp_ns;
  }
  check(stamps_ok, "timestamps: kernel, CLOCK_MONOTONIC, between send and receive, non-decreasing");
  {
    (void)b.send(make_frame(0x190, 12, true));
    usleep(5000);
    r = a.receive(got, 0);
    check(r == TransportStatus::kOk && mono_ns() - got.timestamp_ns >= 5 * kMs,
          "timestamp is the arrival time, not the read time (5 ms queued)");
  }

  // Receive timeout.
  {
    const std::int64_t t0 = mono_ns();
    r = a.receive(got, 20 * kMs);
    const std::int64_t elapsed = mono_ns() - t0;
    std::snprintf(g_why, sizeof(g_why), "status %s after %.2f ms", transport_status_name(r),
                  static_cast<double>(elapsed) / 1e6);
    check(r == TransportStatus::kTimeout && elapsed >= 20 * kMs && elapsed < 200 * kMs,
          "receive timeout 20 ms: kTimeout after >= 20 ms, < 200 ms", g_why);
    const std::int64_t t1 = mono_ns();
    r = a.receive(got, 0);
    check(r == TransportStatus::kTimeout && mono_ns() - t1 < 5 * kMs, "receive timeout 0: returns at once");
  }

  // A classic-only transport: FD frames are not delivered to it, FD sends refused.
  {
    SocketCanOptions oc;
    oc.fd = false;
    SocketCanTransport c;
    s = c.open(ifname, oc);
    check(s == TransportStatus::kOk, "open a classic-only transport", why("open", s, c));
    if (s == TransportStatus::kOk) {
      (void)b.send(make_frame(0x180, 32, true));
      (void)b.send(make_frame(0x010, 8, false));
      r = c.receive(got, 200 * kMs);
      check(r == TransportStatus::kOk && got.id == 0x010 && (got.flags & port::kCanFlagFd) == 0,
            "classic-only transport: FD frame not delivered, classic one is", why("receive", r, c));
      check(c.send(make_frame(0x100, 32, true)) == TransportStatus::kInvalidFrame,
            "classic-only transport: FD send -> invalid_frame");
    }
    drain(a);
  }

  // Receive-queue overflow is counted (SO_RXQ_OVFL).
  {
    SocketCanOptions od;
    od.receive_buffer_bytes = 1;  // the kernel's minimum: a few frames
    od.error_classes = 0;
    SocketCanTransport d;
    s = d.open(ifname, od);
    if (s == TransportStatus::kOk) {
      int sent = 0;
      for (int i = 0; i < 300; ++i) {
        if (send_retry(b, make_frame(0x700, 8, false)) == TransportStatus::kOk) { ++sent; }
      }
      usleep(20000);
      int read = drain(d);
      // The kernel reports the drop count with the next frame queued after
      // the drops: send one more now that the queue is empty.
      if (send_retry(b, make_frame(0x700, 8, false)) == TransportStatus::kOk) { ++sent; }
      read += drain(d);
      std::snprintf(g_why, sizeof(g_why), "sent %d, read %d, rx_overflows %u", sent, read,
                    static_cast<unsigned>(d.counters().rx_overflows));
      check(read < sent && d.counters().rx_overflows > 0 &&
                static_cast<int>(d.counters().rx_overflows) + read == sent,
            "receive-queue overflow counted (SO_RXQ_OVFL): dropped + read == sent", g_why);
    } else {
      check(false, "receive-queue overflow counted (SO_RXQ_OVFL)", why("open", s, d));
    }
    drain(a);
    drain(b);
  }

  error_frame_checks(ifname, a);
  drain(b);

  // Opening what is not there.
  {
    SocketCanTransport e;
    s = e.open("nosuchcan9");
    check(s == TransportStatus::kIoError && e.last_errno() == ENODEV, "open a missing interface -> io_error, ENODEV",
          why("open", s, e));
    s = e.open("lo");
    check(s == TransportStatus::kInvalidArgument && e.last_errno() == ENODEV,
          "open a non-CAN interface (lo) -> invalid_argument, ENODEV", why("open", s, e));
    s = e.open("a_sixteen_chars_");
    check(s == TransportStatus::kInvalidArgument, "open with a 16-character name -> invalid_argument");
  }
  skip("send kWouldBlock", "vcan transmits synchronously (no TX queue to fill); covered by the seam tests");

  check(a.counters().io_errors == 0 && b.counters().io_errors == 0, "no I/O errors counted on A and B");
  b.close();
  a.close();
  if (g_skipped > 0) { std::printf("selftest: %d skipped (see the skip lines)\n", g_skipped); }
  std::printf("selftest: %d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
