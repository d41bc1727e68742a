// SocketCAN transport over the socketpair seam (adopt()): frames both ways,
// wire images, timestamps, software filter, timeouts, back-pressure, error
// frames, malformed datagrams, closed peer; and open() on a host without CAN.
#include <catch2/catch.hpp>

#include <linux/can.h>
#include <fcntl.h>
#include <linux/can/error.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <random>

#include "alloc_counter.hpp"
#include "iwpgpe/port/socketcan_transport.hpp"
#include "socketcan_test_frames.hpp"

using namespace iwpgpe_test::socketcan;  // CanFrame, TransportStatus, port:: … (socketcan_test_frames.hpp)

namespace {

struct Pair {
  int fds[2] = {-1, -1};
  Pair() { REQUIRE(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) == 0); }
  ~Pair() {
    for (int fd : fds) {
      if (fd >= 0) { ::close(fd); }
    }
  }
  int release(int i) {
    const int fd = fds[i];
    fds[i] = -1;
    return fd;
  }
};

/// Two transports on the two ends of one seam.
struct Seam {
  Pair pair;
  SocketCanTransport a;
  SocketCanTransport b;
  explicit Seam(const SocketCanOptions& oa = {}, const SocketCanOptions& ob = {}) {
    REQUIRE(a.adopt(pair.fds[0], oa) == TransportStatus::kOk);
    pair.release(0);
    REQUIRE(b.adopt(pair.fds[1], ob) == TransportStatus::kOk);
    pair.release(1);
  }
};

/// One transport (a) and the raw other end of the seam (for injecting images).
struct RawSeam {
  Pair pair;
  SocketCanTransport a;
  explicit RawSeam(const SocketCanOptions& oa = {}) {
    REQUIRE(a.adopt(pair.fds[0], oa) == TransportStatus::kOk);
    pair.release(0);
  }
  int raw() const { return pair.fds[1]; }
  ssize_t inject(const void* bytes, std::size_t size) { return ::send(raw(), bytes, size, MSG_NOSIGNAL); }
  ssize_t inject_error(canid_t classes, std::uint8_t d1 = 0) {
    struct can_frame f {};
    f.can_id = CAN_ERR_FLAG | classes;
    f.len = CAN_ERR_DLC;
    f.data[1] = d1;
    return inject(&f, sizeof(f));
  }
  ssize_t inject_classic(canid_t id, std::uint8_t len) {
    struct can_frame f {};
    f.can_id = id;
    f.len = len;
    for (std::uint8_t i = 0; i < 8; ++i) { f.data[i] = static_cast<std::uint8_t>(0xA0 + i); }
    return inject(&f, sizeof(f));
  }
};

}  // namespace

TEST_CASE("open on a host without CAN (or without vcan0) fails with a clear status") {
  SocketCanTransport t;
  const TransportStatus s = t.open("vcan0");
  if (s == TransportStatus::kOk) {
    SUCCEED("this host has a vcan0: the selftest covers it");
    CHECK(t.is_open());
    CHECK(t.kernel_filters());
    return;
  }
  // Either no PF_CAN (EAFNOSUPPORT from socket()), no such interface (ENODEV),
  // or vcan0 at mtu 16 (EMSGSIZE, kInvalidArgument).
  INFO("status " << port::transport_status_name(s) << ", errno " << t.last_errno() << " (" << std::strerror(t.last_errno())
                 << ") from " << t.last_error_call());
  CHECK_FALSE(t.is_open());
  CHECK(t.native_handle() == -1);
  if (s == TransportStatus::kIoError) {
    CHECK((t.last_errno() == EAFNOSUPPORT || t.last_errno() == ENODEV));
    CHECK(std::strlen(t.last_error_call()) > 0);
    CHECK(t.counters().io_errors == 1);
  } else {
    CHECK(s == TransportStatus::kInvalidArgument);
    CHECK(t.last_errno() == EMSGSIZE);
  }
  CanFrame f;
  CHECK(t.send(make_frame(0x80, 8, false)) == TransportStatus::kNotOpen);
  CHECK(t.receive(f, 0) == TransportStatus::kNotOpen);
}

TEST_CASE("open rejects bad interface names and options before any system call") {
  SocketCanTransport t;
  CHECK(t.open(nullptr) == TransportStatus::kInvalidArgument);
  CHECK(t.open("") == TransportStatus::kInvalidArgument);
  CHECK(t.open("a_sixteen_chars_") == TransportStatus::kInvalidArgument);  // IFNAMSIZ is 16 with the NUL
  CHECK(t.last_errno() == ENAMETOOLONG);
  SocketCanOptions bad;
  bad.filter_count = 17;
  CHECK(t.open("vcan0", bad) == TransportStatus::kInvalidArgument);
  SocketCanOptions negative;
  negative.receive_buffer_bytes = -1;
  CHECK(t.open("vcan0", negative) == TransportStatus::kInvalidArgument);
  CHECK_FALSE(t.is_open());
  CHECK(t.counters().io_errors == 0);
}

TEST_CASE("SocketCanOptions::add_filter bounds") {
  SocketCanOptions o;
  CHECK(o.add_filter(0x7FF));
  CHECK_FALSE(o.add_filter(0x800));
  CHECK(o.add_filter(0x1FFFFFFF, true));
  CHECK_FALSE(o.add_filter(0x20000000, true));
  for (int i = 2; i < port::kSocketCanMaxFilters; ++i) { CHECK(o.add_filter(static_cast<std::uint32_t>(i))); }
  CHECK(o.filter_count == port::kSocketCanMaxFilters);
  CHECK_FALSE(o.add_filter(0x10));
  CHECK(o.filter_count == port::kSocketCanMaxFilters);
}

TEST_CASE("adopt rejects what cannot carry frame datagrams and leaves the fd to the caller") {
  SocketCanTransport t;
  CHECK(t.adopt(-1) == TransportStatus::kInvalidArgument);
  int stream[2];
  REQUIRE(socketpair(AF_UNIX, SOCK_STREAM, 0, stream) == 0);
  CHECK(t.adopt(stream[0]) == TransportStatus::kInvalidArgument);
  CHECK_FALSE(t.is_open());
  int pipefd[2];
  REQUIRE(pipe(pipefd) == 0);
  CHECK(t.adopt(pipefd[0]) == TransportStatus::kInvalidArgument);
  CHECK(t.last_errno() == ENOTSOCK);
  // The caller still owns them: closing succeeds.
  CHECK(::close(stream[0]) == 0);
  CHECK(::close(stream[1]) == 0);
  CHECK(::close(pipefd[0]) == 0);
  CHECK(::close(pipefd[1]) == 0);
}

TEST_CASE("classic and FD frames both ways over the seam, no heap") {
  Seam s;
  CHECK(s.a.fd_enabled());
  CHECK_FALSE(s.a.kernel_filters());
  const CanFrame classic = make_frame(0x080, 8, false, 3);
  const CanFrame fd32 = make_frame(0x100, 32, true, 5);
  const CanFrame fd12 = make_frame(0x190, 12, true, 9);
  CanFrame fd64 = make_frame(0x180, 64, true, 11);
  fd64.flags = port::kCanFlagFd;  // FD without BRS is representable too
  CanFrame empty = make_frame(0x010, 0, false);
  CanFrame ext = make_frame(0x1ABCDEF0, 8, false, 2);
  ext.flags = port::kCanFlagExtended;
  CanFrame remote = make_frame(0x123, 4, false);
  remote.flags = port::kCanFlagRemote;
  std::memset(remote.data, 0, sizeof(remote.data));
  const CanFrame sequence[] = {classic, fd32, fd12, fd64, empty, ext, remote};

  CanFrame got;
  std::uint64_t allocations = 0;
  for (const CanFrame& f : sequence) {
    TransportStatus sent_ab, recv_ab, sent_ba, recv_ba;
    CanFrame back;
    {
      iwpgpe_test::AllocationWindow w;
      sent_ab = s.a.send(f);
      recv_ab = s.b.receive(got, 100 * kMs);
      sent_ba = s.b.send(got);
      recv_ba = s.a.receive(back, 100 * kMs);
      allocations += w.allocations();
    }
    INFO("id " << f.id << " length " << int{f.length});
    CHECK(sent_ab == TransportStatus::kOk);
    REQUIRE(recv_ab == TransportStatus::kOk);
    CHECK(same_payload(got, f));
    CHECK(got.timestamp_ns > 0);
    CHECK(sent_ba == TransportStatus::kOk);
    REQUIRE(recv_ba == TransportStatus::kOk);
    CHECK(same_payload(back, f));
  }
  CHECK(allocations == 0);
  CHECK(s.a.counters().frames_sent == 7);
  CHECK(s.a.counters().frames_received == 7);
  CHECK(s.b.counters().frames_sent == 7);
  CHECK(s.b.counters().frames_received == 7);
  CHECK(s.a.counters().io_errors == 0);
}

TEST_CASE("wire images are exactly the kernel's: CAN_MTU for classic, CANFD_MTU for FD") {
  RawSeam s;
  REQUIRE(s.a.send(make_frame(0x080, 8, false, 1)) == TransportStatus::kOk);
  REQUIRE(s.a.send(make_frame(0x100, 32, true, 2)) == TransportStatus::kOk);
  CanFrame ext = make_frame(0x12345, 3, false);
  ext.flags = port::kCanFlagExtended;
  REQUIRE(s.a.send(ext) == TransportStatus::kOk);

  unsigned char buf[128];
  ssize_t n = recv(s.raw(), buf, sizeof(buf), 0);
  REQUIRE(n == CAN_MTU);
  struct can_frame c {};
  std::memcpy(&c, buf, sizeof(c));
  CHECK(c.can_id == 0x080U);
  CHECK(c.len == 8);
  CHECK(c.__pad == 0);
  CHECK(c.__res0 == 0);
  CHECK(c.len8_dlc == 0);
  CHECK(c.data[0] == 1);
  CHECK(c.data[7] == 1 + 49);

  n = recv(s.raw(), buf, sizeof(buf), 0);
  REQUIRE(n == CANFD_MTU);
  struct canfd_frame fdf {};
  std::memcpy(&fdf, buf, sizeof(fdf));
  CHECK(fdf.can_id == 0x100U);
  CHECK(fdf.len == 32);
  CHECK(fdf.flags == CANFD_BRS);
  CHECK(fdf.__res0 == 0);
  CHECK(fdf.__res1 == 0);
  CHECK(fdf.data[31] == static_cast<std::uint8_t>(2 + 7 * 31));
  for (int i = 32; i < 64; ++i) { CHECK(fdf.data[i] == 0); }

  n = recv(s.raw(), buf, sizeof(buf), 0);
  REQUIRE(n == CAN_MTU);
  std::memcpy(&c, buf, sizeof(c));
  CHECK(c.can_id == (0x12345U | CAN_EFF_FLAG));
  CHECK(c.len == 3);
  for (int i = 3; i < 8; ++i) { CHECK(c.data[i] == 0); }
}

TEST_CASE("send rejects invalid frames without writing") {
  SocketCanOptions classic_only;
  classic_only.fd = false;
  RawSeam s(classic_only);
  CHECK_FALSE(s.a.fd_enabled());
  CHECK(s.a.send(make_frame(0x100, 9, false)) == TransportStatus::kInvalidFrame);
  CHECK(s.a.send(make_frame(0x100, 8, true)) == TransportStatus::kInvalidFrame);  // FD on a classic transport
  CHECK(s.a.send(make_frame(0x800, 8, false)) == TransportStatus::kInvalidFrame);
  CanFrame brs = make_frame(0x100, 8, false);
  brs.flags = port::kCanFlagBrs;
  CHECK(s.a.send(brs) == TransportStatus::kInvalidFrame);
  CanFrame err = make_frame(0x100, 8, false);
  err.flags = port::kCanFlagError;
  CHECK(s.a.send(err) == TransportStatus::kInvalidFrame);
  CanFrame big_ext = make_frame(0x20000000, 8, false);
  big_ext.flags = port::kCanFlagExtended;
  CHECK(s.a.send(big_ext) == TransportStatus::kInvalidFrame);

  SocketCanTransport fdt;
  Pair p;
  REQUIRE(fdt.adopt(p.release(0)) == TransportStatus::kOk);
  CHECK(fdt.send(make_frame(0x100, 13, true)) == TransportStatus::kInvalidFrame);
  CHECK(fdt.send(make_frame(0x100, 65, true)) == TransportStatus::kInvalidFrame);
  CanFrame remote_fd = make_frame(0x100, 8, true);
  remote_fd.flags = static_cast<std::uint8_t>(remote_fd.flags | port::kCanFlagRemote);
  CHECK(fdt.send(remote_fd) == TransportStatus::kInvalidFrame);
  for (int len : {0, 8, 12, 16, 20, 24, 32, 48, 64}) {
    CHECK(fdt.send(make_frame(0x100, static_cast<std::uint8_t>(len), true)) == TransportStatus::kOk);
  }

  unsigned char buf[128];
  CHECK(recv(s.raw(), buf, sizeof(buf), MSG_DONTWAIT) == -1);  // nothing was written
  CHECK(s.a.counters().frames_sent == 0);
  CHECK(s.a.counters().io_errors == 0);
}

// [no-emulator]: qemu-user (Debian 12's 7.2) does not pass SO_TIMESTAMPNS
// through to the host kernel, so the seam has no kernel timestamps there.
TEST_CASE("timestamps: CLOCK_MONOTONIC, between send and receive, never backwards", "[no-emulator]") {
  Seam s;
  REQUIRE(s.b.kernel_timestamps());  // AF_UNIX honours SO_TIMESTAMPNS
  std::int64_t previous = 0;
  for (int i = 0; i < 50; ++i) {
    const std::int64_t before = mono_ns();
    REQUIRE(s.a.send(make_frame(0x180, 32, true, static_cast<std::uint8_t>(i))) == TransportStatus::kOk);
    if (i % 10 == 0) { usleep(2000); }
    CanFrame got;
    REQUIRE(s.b.receive(got, 100 * kMs) == TransportStatus::kOk);
    const std::int64_t after = mono_ns();
    CHECK(s.b.last_timestamp_source() == SocketCanTimestampSource::kKernel);
    // Mapping realtime → monotonic costs a few µs of uncertainty at most.
    CHECK(got.timestamp_ns >= before - 1 * kMs);
    CHECK(got.timestamp_ns <= after);
    CHECK(got.timestamp_ns >= previous);
    previous = got.timestamp_ns;
  }
  // A frame queued 5 ms before it is read carries its arrival time, not the read time.
  const std::int64_t sent_at = mono_ns();
  REQUIRE(s.a.send(make_frame(0x180, 32, true)) == TransportStatus::kOk);
  usleep(5000);
  CanFrame got;
  REQUIRE(s.b.receive(got, 0) == TransportStatus::kOk);
  CHECK(got.timestamp_ns - sent_at < 3 * kMs);
  CHECK(mono_ns() - got.timestamp_ns >= 5 * kMs);
}

TEST_CASE("software ID filter drops unexpected IDs (counted) and lets error frames through") {
  SocketCanOptions o;
  REQUIRE(o.add_filter(0x010));
  REQUIRE(o.add_filter(0x180));
  REQUIRE(o.add_filter(0x190));
  o.filters[o.filter_count++] = port::SocketCanFilter{0x700, 0x7F0, false};  // 0x700-0x70F
  RawSeam s(o);
  CHECK(s.inject_classic(0x123, 8) == CAN_MTU);
  CHECK(s.inject_classic(0x180 | CAN_EFF_FLAG, 8) == CAN_MTU);  // 29-bit 0x180 is another ID
  CHECK(s.inject_classic(0x010, 8) == CAN_MTU);
  CHECK(s.inject_classic(0x70A, 2) == CAN_MTU);
  CHECK(s.inject_classic(0x710, 2) == CAN_MTU);
  CHECK(s.inject_error(CAN_ERR_BUSOFF) == CAN_MTU);
  CHECK(s.inject_classic(0x190, 8) == CAN_MTU);

  CanFrame got;
  REQUIRE(s.a.receive(got, 100 * kMs) == TransportStatus::kOk);
  CHECK(got.id == 0x010);
  CHECK(s.a.counters().filtered_out == 2);
  REQUIRE(s.a.receive(got, 100 * kMs) == TransportStatus::kOk);
  CHECK(got.id == 0x70A);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kBusOff);
  CHECK(s.a.counters().filtered_out == 3);
  REQUIRE(s.a.receive(got, 100 * kMs) == TransportStatus::kOk);
  CHECK(got.id == 0x190);
  CHECK(s.a.receive(got, 0) == TransportStatus::kTimeout);
  CHECK(s.a.counters().frames_received == 3);
  CHECK(s.a.counters().filtered_out == 3);
}

TEST_CASE("receive timeout is honoured, 0 polls once, negative is rejected") {
  Seam s;
  CanFrame got;
  got.id = 0x55;
  std::int64_t t0 = mono_ns();
  CHECK(s.b.receive(got, 20 * kMs) == TransportStatus::kTimeout);
  std::int64_t elapsed = mono_ns() - t0;
  CHECK(elapsed >= 20 * kMs);
  CHECK(elapsed < 200 * kMs);
  CHECK(got.id == 0x55);  // untouched
  t0 = mono_ns();
  CHECK(s.b.receive(got, 0) == TransportStatus::kTimeout);
  CHECK(mono_ns() - t0 < 5 * kMs);
  CHECK(s.b.receive(got, -1) == TransportStatus::kInvalidArgument);
  CHECK(s.b.counters().receive_timeouts == 2);

  // Filtered frames arriving during the wait do not extend it.
  SocketCanOptions o;
  REQUIRE(o.add_filter(0x180));
  RawSeam r(o);
  for (int i = 0; i < 5; ++i) { REQUIRE(r.inject_classic(0x123, 8) == CAN_MTU); }
  t0 = mono_ns();
  CHECK(r.a.receive(got, 20 * kMs) == TransportStatus::kTimeout);
  elapsed = mono_ns() - t0;
  CHECK(elapsed >= 20 * kMs);
  CHECK(elapsed < 200 * kMs);
  CHECK(r.a.counters().filtered_out == 5);

  // A frame arriving mid-wait ends it at once.
  REQUIRE(s.a.send(make_frame(0x180, 8, false)) == TransportStatus::kOk);
  CHECK(s.b.receive(got, 1000 * kMs) == TransportStatus::kOk);
}

namespace {
volatile sig_atomic_t g_alarms = 0;
void on_alarm(int) { g_alarms = g_alarms + 1; }
}  // namespace

TEST_CASE("signals (EINTR) during the wait do not extend the deadline") {
  Seam s;
  struct sigaction sa {};
  sa.sa_handler = on_alarm;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: ppoll returns EINTR
  struct sigaction old {};
  REQUIRE(sigaction(SIGALRM, &sa, &old) == 0);
  struct itimerval every_3ms {};
  every_3ms.it_interval.tv_usec = 3000;
  every_3ms.it_value.tv_usec = 3000;
  g_alarms = 0;
  REQUIRE(setitimer(ITIMER_REAL, &every_3ms, nullptr) == 0);
  CanFrame got;
  const std::int64_t t0 = mono_ns();
  const TransportStatus st = s.b.receive(got, 50 * kMs);
  const std::int64_t elapsed = mono_ns() - t0;
  struct itimerval off {};
  setitimer(ITIMER_REAL, &off, nullptr);
  sigaction(SIGALRM, &old, nullptr);
  CHECK(st == TransportStatus::kTimeout);
  CHECK(g_alarms >= 5);
  CHECK(elapsed >= 50 * kMs);
  CHECK(elapsed < 150 * kMs);
}

TEST_CASE("kWouldBlock when the peer does not drain, sending resumes after draining") {
  SocketCanOptions small;
  small.send_buffer_bytes = 4096;
  Seam s(small);
  int sent = 0;
  TransportStatus st = TransportStatus::kOk;
  for (int i = 0; i < 100000 && st == TransportStatus::kOk; ++i) {
    st = s.a.send(make_frame(0x100, 32, true));
    if (st == TransportStatus::kOk) { ++sent; }
  }
  CHECK(st == TransportStatus::kWouldBlock);
  CHECK(sent > 0);
  CHECK(s.a.counters().send_would_block == 1);
  CHECK(s.a.counters().frames_sent == static_cast<std::uint32_t>(sent));
  CHECK(s.a.send(make_frame(0x100, 32, true)) == TransportStatus::kWouldBlock);
  CHECK(s.a.counters().send_would_block == 2);
  CHECK(s.a.counters().io_errors == 0);
  CanFrame got;
  int drained = 0;
  while (s.b.receive(got, 0) == TransportStatus::kOk) { ++drained; }
  CHECK(drained == sent);
  CHECK(s.a.send(make_frame(0x100, 32, true)) == TransportStatus::kOk);
}

TEST_CASE("injected error frames are reported and counted") {
  RawSeam s;
  CanFrame got;
  got.id = 0x77;
  REQUIRE(s.inject_error(CAN_ERR_BUSOFF) == CAN_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kBusOff);
  CHECK(s.a.counters().bus_off == 1);
  CHECK(s.a.counters().error_frames == 1);

  REQUIRE(s.inject_error(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE) == CAN_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kErrorPassive);
  REQUIRE(s.inject_error(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE) == CAN_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kErrorPassive);
  CHECK(s.a.counters().error_passive == 2);

  // Warning, restarted, controller overflow: counted, the wait goes on.
  REQUIRE(s.inject_error(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING) == CAN_MTU);
  REQUIRE(s.inject_error(CAN_ERR_RESTARTED) == CAN_MTU);
  REQUIRE(s.inject_error(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW) == CAN_MTU);
  REQUIRE(s.inject_classic(0x180, 8) == CAN_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kOk);
  CHECK(got.id == 0x180);
  CHECK(s.a.counters().error_warning == 1);
  CHECK(s.a.counters().controller_restarts == 1);
  CHECK(s.a.counters().rx_overflows == 1);
  CHECK(s.a.extra_counters().error_frames_ignored == 3);

  // TX timeout: an I/O error. Bus-off outranks passive in one frame.
  REQUIRE(s.inject_error(CAN_ERR_TX_TIMEOUT) == CAN_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kIoError);
  CHECK(s.a.last_errno() == ETIMEDOUT);
  REQUIRE(s.inject_error(CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED, CAN_ERR_CRTL_TX_PASSIVE) == CAN_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kBusOff);
  CHECK(s.a.counters().bus_off == 2);
  CHECK(s.a.counters().error_passive == 3);
  CHECK(s.a.counters().controller_restarts == 2);
  CHECK(s.a.counters().error_frames == 8);

  // Classes outside options.error_classes are dropped like a filtered ID.
  REQUIRE(s.inject_error(CAN_ERR_LOSTARB | CAN_ERR_PROT) == CAN_MTU);
  CHECK(s.a.receive(got, 0) == TransportStatus::kTimeout);
  CHECK(s.a.counters().filtered_out == 1);
  CHECK(s.a.counters().error_frames == 8);
  CHECK(s.a.counters().frames_received == 1);

  SocketCanOptions none;
  none.error_classes = 0;
  RawSeam quiet(none);
  REQUIRE(quiet.inject_error(CAN_ERR_BUSOFF) == CAN_MTU);
  CHECK(quiet.a.receive(got, 0) == TransportStatus::kTimeout);
  CHECK(quiet.a.counters().bus_off == 0);
}

TEST_CASE("odd-sized and garbage datagrams are counted, never crash, and the stream goes on") {
  RawSeam s;
  CanFrame got;
  unsigned char junk[200];
  for (std::size_t i = 0; i < sizeof(junk); ++i) { junk[i] = static_cast<unsigned char>(i * 37U); }
  int malformed = 0;
  for (std::size_t size : {1U, 4U, 15U, 17U, 40U, 71U, 73U, 200U}) {
    REQUIRE(s.inject(junk, size) == static_cast<ssize_t>(size));
    CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kIoError);
    ++malformed;
  }
  // Right size, wrong content: classic len 9, FD len 13, FD remote.
  REQUIRE(s.inject_classic(0x100, 9) == CAN_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kIoError);
  ++malformed;
  struct canfd_frame bad {};
  bad.can_id = 0x100;
  bad.len = 13;
  REQUIRE(s.inject(&bad, sizeof(bad)) == CANFD_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kIoError);
  ++malformed;
  bad.len = 8;
  bad.can_id = 0x100 | CAN_RTR_FLAG;
  REQUIRE(s.inject(&bad, sizeof(bad)) == CANFD_MTU);
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kIoError);
  ++malformed;
  // Flags a newer kernel sets on received FD frames (FDF, ESI) are accepted; BRS is kept.
  struct canfd_frame fdf_esi {};
  fdf_esi.can_id = 0x190;
  fdf_esi.len = 12;
  fdf_esi.flags = CANFD_FDF | CANFD_ESI | CANFD_BRS;
  REQUIRE(s.inject(&fdf_esi, sizeof(fdf_esi)) == CANFD_MTU);
  REQUIRE(s.a.receive(got, 100 * kMs) == TransportStatus::kOk);
  CHECK(got.flags == (port::kCanFlagFd | port::kCanFlagBrs));
  CHECK(s.a.extra_counters().malformed_datagrams == static_cast<std::uint32_t>(malformed));
  CHECK(s.a.counters().io_errors == static_cast<std::uint32_t>(malformed));
  CHECK(s.a.last_errno() == EBADMSG);

  REQUIRE(s.inject_classic(0x180, 8) == CAN_MTU);
  REQUIRE(s.a.receive(got, 100 * kMs) == TransportStatus::kOk);
  CHECK(got.id == 0x180);

  // FD image to a classic-only transport: malformed, as the kernel would never deliver it.
  SocketCanOptions classic_only;
  classic_only.fd = false;
  RawSeam c(classic_only);
  struct canfd_frame fdf {};
  fdf.can_id = 0x180;
  fdf.len = 32;
  REQUIRE(c.inject(&fdf, sizeof(fdf)) == CANFD_MTU);
  CHECK(c.a.receive(got, 100 * kMs) == TransportStatus::kIoError);
  CHECK(c.a.extra_counters().malformed_datagrams == 1);

  // Random fuzz: any size 1–100, random bytes. Only the documented statuses.
  std::mt19937 rng(12345);
  RawSeam f;
  std::uint32_t ok = 0;
  for (int i = 0; i < 3000; ++i) {
    const std::size_t size = 1 + rng() % 100;
    unsigned char bytes[100];
    for (std::size_t k = 0; k < size; ++k) { bytes[k] = static_cast<unsigned char>(rng()); }
    const std::size_t send_size = (i % 3 == 0) ? CAN_MTU : (i % 3 == 1) ? CANFD_MTU : size;
    REQUIRE(f.inject(bytes, send_size <= size ? send_size : size) > 0);
    const TransportStatus st = f.a.receive(got, 0);
    const bool documented = st == TransportStatus::kOk || st == TransportStatus::kIoError ||
                            st == TransportStatus::kBusOff || st == TransportStatus::kErrorPassive ||
                            st == TransportStatus::kTimeout;
    CHECK(documented);
    if (st == TransportStatus::kOk) {
      ++ok;
      CHECK(port::valid_can_length(got.length, (got.flags & port::kCanFlagFd) != 0));
    }
  }
  CHECK(f.a.counters().frames_received == ok);
  CHECK(ok > 0);
}

TEST_CASE("a closed peer gives kIoError on receive and send (no SIGPIPE)") {
  RawSeam s;
  REQUIRE(s.inject_classic(0x180, 8) == CAN_MTU);
  ::close(s.pair.release(1));
  CanFrame got;
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kOk);  // what was queued is still delivered
  const std::int64_t t0 = mono_ns();
  CHECK(s.a.receive(got, 100 * kMs) == TransportStatus::kIoError);
  CHECK(mono_ns() - t0 < 50 * kMs);  // at once, not after the timeout
  CHECK(s.a.last_errno() == EPIPE);
  CHECK(s.a.extra_counters().peer_closed == 1);
  CHECK(s.a.send(make_frame(0x100, 32, true)) == TransportStatus::kIoError);
  CHECK(s.a.last_errno() == EPIPE);
  CHECK(s.a.counters().io_errors == 2);
}

TEST_CASE("close, destructor and move own the fd") {
  Pair p;
  const int fd = p.release(0);
  {
    SocketCanTransport t;
    REQUIRE(t.adopt(fd) == TransportStatus::kOk);
    CHECK(t.native_handle() == fd);
    SocketCanTransport moved(static_cast<SocketCanTransport&&>(t));
    CHECK_FALSE(t.is_open());
    CHECK(moved.native_handle() == fd);
    CHECK(moved.send(make_frame(0x80, 8, false)) == TransportStatus::kOk);
    SocketCanTransport assigned;
    assigned = static_cast<SocketCanTransport&&>(moved);
    CHECK_FALSE(moved.is_open());
    CHECK(assigned.counters().frames_sent == 1);
    CHECK(fcntl(fd, F_GETFD) != -1);
  }
  CHECK(fcntl(fd, F_GETFD) == -1);  // the destructor closed it
  CHECK(errno == EBADF);

  SocketCanTransport t;
  const int fd2 = p.release(1);
  REQUIRE(t.adopt(fd2) == TransportStatus::kOk);
  t.close();
  t.close();  // idempotent
  CHECK_FALSE(t.is_open());
  CHECK(fcntl(fd2, F_GETFD) == -1);
  CHECK(t.counters().io_errors == 0);
}
