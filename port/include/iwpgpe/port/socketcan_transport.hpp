// iwpgpe/port/socketcan_transport.hpp — the CanTransport of a Linux host:
// one CAN_RAW socket on a SocketCAN interface (open), or an already-open
// datagram fd carrying raw `struct can_frame` / `struct canfd_frame` images
// (adopt: the socketpair seam of the tests and of a virtual robot).
//
// Linux only (the library iwpgpe::port_socketcan is built on Linux hosts).
// No heap, no exceptions, no RTTI: every call returns a TransportStatus and
// leaves errno's value of the failing call in last_errno(). This header
// includes no OS header.
//
// Clock: every CanFrame::timestamp_ns this transport hands out is
// CLOCK_MONOTONIC, nanoseconds. Where the socket gives kernel receive stamps
// (SO_TIMESTAMPNS: CAN_RAW sockets, AF_UNIX datagram/seqpacket sockets), the
// stamp — which the kernel takes on CLOCK_REALTIME — is mapped to
// CLOCK_MONOTONIC by the realtime − monotonic offset read right after the
// recvmsg (a wall-clock step between the frame's arrival and that read
// shifts that one stamp; the result is clamped to "now"). Without a kernel
// stamp the frame is stamped with CLOCK_MONOTONIC at the recvmsg. Stamps
// handed out by one transport never go backwards (each is at least the
// previous one).
#pragma once

#include <cstdint>

#include "iwpgpe/port/can_frame.hpp"
#include "iwpgpe/port/can_transport.hpp"

namespace iwpgpe::port {

/// Capacity of the receive ID filter (kernel CAN_RAW_FILTER entries).
inline constexpr std::uint8_t kSocketCanMaxFilters = 16;
/// Longest interface name accepted by open(): IFNAMSIZ − 1.
inline constexpr std::uint8_t kSocketCanMaxInterfaceName = 15;

/// Error classes (the CAN_ERR_* bits of <linux/can/error.h>; the .cpp checks
/// that the values agree) for SocketCanOptions::error_classes.
enum SocketCanErrorClass : std::uint32_t {
  kCanErrTxTimeout = 0x001U,  ///< TX timeout (by the netdevice driver)
  kCanErrLostArbitration = 0x002U,
  kCanErrController = 0x004U,  ///< controller problems: warning / passive / overflow
  kCanErrProtocol = 0x008U,    ///< protocol violations (bit / form / stuff errors)
  kCanErrTransceiver = 0x010U,
  kCanErrNoAck = 0x020U,
  kCanErrBusOff = 0x040U,
  kCanErrBusError = 0x080U,
  kCanErrRestarted = 0x100U,  ///< the controller restarted (after bus-off)
};

/// The default error subscription: bus-off, controller problems (warning,
/// error-passive), restarted and TX timeout; lost arbitration, protocol and
/// bus errors off (they come in floods on a bad bus).
inline constexpr std::uint32_t kSocketCanDefaultErrorClasses =
    kCanErrTxTimeout | kCanErrController | kCanErrBusOff | kCanErrRestarted;

/// One receive filter entry: a frame passes when its kind (11- / 29-bit)
/// equals `extended` and (frame id & mask) == (id & mask). Remote frames pass
/// like data frames (the codec rejects and counts them).
struct SocketCanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FFU;
  bool extended = false;
};

/// Configuration of open() / adopt(). Plain data, 208 bytes; cannot fail.
struct SocketCanOptions {
  /// CAN FD: FD frames may be sent and are received (CAN_RAW_FD_FRAMES). On
  /// open() the interface's MTU must then be CANFD_MTU (72).
  bool fd = true;
  /// Receive filter: filters[0 … filter_count-1]; filter_count 0 = every ID.
  /// Kernel filter (CAN_RAW_FILTER) on open(), the same test in software on
  /// adopt() (counted in TransportCounters::filtered_out).
  std::uint8_t filter_count = 0;
  SocketCanFilter filters[kSocketCanMaxFilters] = {};
  /// Error frames to receive (SocketCanErrorClass bits; 0 = none).
  /// CAN_RAW_ERR_FILTER on open(); in software on adopt().
  std::uint32_t error_classes = kSocketCanDefaultErrorClasses;
  /// SO_RCVBUF / SO_SNDBUF in bytes (the kernel doubles them); 0 = leave the
  /// system default. A small send buffer bounds the frames queued ahead of a
  /// new one (latency); a small receive buffer makes overflows (counted as
  /// rx_overflows) come sooner.
  std::int32_t receive_buffer_bytes = 0;
  std::int32_t send_buffer_bytes = 0;

  /// Appends an exact-match filter for an 11-bit ID (or a 29-bit one with
  /// `extended`). False (options unchanged) when full or the ID is out of
  /// range. O(1).
  constexpr bool add_filter(std::uint32_t id, bool extended = false) noexcept {
    const std::uint32_t mask = extended ? 0x1FFFFFFFU : 0x7FFU;
    if (filter_count >= kSocketCanMaxFilters || id > mask) { return false; }
    filters[filter_count] = SocketCanFilter{id, mask, extended};
    ++filter_count;
    return true;
  }
};

/// Where the last received frame's timestamp came from.
enum class SocketCanTimestampSource : std::uint8_t {
  kNone = 0,            ///< nothing received yet
  kKernel,              ///< SO_TIMESTAMPNS, mapped to CLOCK_MONOTONIC
  kMonotonicAtReceive,  ///< CLOCK_MONOTONIC read after recvmsg (no kernel stamp)
};

/// Counters of this transport beyond TransportCounters. Only go up (saturating).
struct SocketCanExtraCounters {
  std::uint32_t malformed_datagrams = 0;  ///< wrong size / length / flags (also counted in io_errors)
  std::uint32_t peer_closed = 0;          ///< receives that found the seam's peer gone (also in io_errors)
  std::uint32_t error_frames_ignored = 0; ///< error frames counted but not reported (warning, restarted, ...)
};

class SocketCanTransport final : public CanTransport {
 public:
  /// Not open. Cannot fail; no system call.
  SocketCanTransport() noexcept = default;
  /// Closes the socket (close()).
  ~SocketCanTransport();
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;
  /// Move: the fd, options and counters go to the new object; `other` is
  /// left closed (counters zero). Cannot fail.
  SocketCanTransport(SocketCanTransport&& other) noexcept;
  SocketCanTransport& operator=(SocketCanTransport&& other) noexcept;

  /// Opens a CAN_RAW socket (non-blocking, close-on-exec) bound to the
  /// SocketCAN interface `interface` ("can0", "vcan0"), with CAN_RAW_FD_FRAMES
  /// when options.fd, the kernel ID filter, the error filter, SO_TIMESTAMPNS,
  /// SO_RXQ_OVFL and CAN_RAW_RECV_OWN_MSGS off (frames this socket sends are
  /// not received by it; other sockets on the interface do receive them).
  /// Closes whatever was open first; counters are reset.
  /// Can fail: kInvalidArgument (null / empty / longer than 15 characters,
  /// filter_count > 16, a negative buffer size, not a CAN interface —
  /// last_errno() ENODEV, options.fd on an interface whose MTU is not 72 —
  /// last_errno() EMSGSIZE), kIoError (a system call
  /// failed: last_errno() and last_error_call() say which; EAFNOSUPPORT from
  /// "socket" = the kernel has no PF_CAN, ENODEV from "ioctl(SIOCGIFINDEX)"
  /// = no such interface). On failure nothing is left open.
  /// Cost: about 10 system calls. No heap.
  TransportStatus open(const char* interface, const SocketCanOptions& options = {}) noexcept;

  /// Seam mode: takes ownership of `fd`, a datagram or seqpacket socket
  /// (e.g. one end of socketpair(AF_UNIX, SOCK_SEQPACKET)) whose messages
  /// are raw `struct can_frame` (16 bytes) / `struct canfd_frame` (72 bytes)
  /// images, as the kernel's CAN_RAW sockets exchange them. The ID and error
  /// filters are applied in software; SO_TIMESTAMPNS is enabled if the socket
  /// supports it (else frames are stamped with CLOCK_MONOTONIC at receive).
  /// The fd's O_NONBLOCK flag is not changed (every call uses MSG_DONTWAIT).
  /// Closes whatever was open first; counters are reset.
  /// Can fail: kInvalidArgument (fd < 0, not a socket, a stream socket, bad
  /// options; the fd is then NOT taken: the caller still owns it), kIoError.
  /// Cost: 2–4 system calls. No heap.
  TransportStatus adopt(int fd, const SocketCanOptions& options = {}) noexcept;

  /// Closes the fd (if open). Cannot fail (a failing close(2) is counted in
  /// io_errors; the fd is released anyway). Idempotent. Counters are kept.
  void close() noexcept;

  /// CanTransport::send: one write (MSG_DONTWAIT | MSG_NOSIGNAL) of
  /// CAN_MTU (16) bytes for a classic frame, CANFD_MTU (72) for an FD frame
  /// (CANFD_BRS when the frame has kCanFlagBrs). Never blocks.
  /// Can fail: kNotOpen; kInvalidFrame (length not valid for the kind, FD
  /// frame on a classic transport, BRS on a classic frame, remote FD frame,
  /// error flag set, ID out of range); kWouldBlock (EAGAIN / ENOBUFS: queue
  /// full, counted in send_would_block); kIoError (anything else, e.g. EPIPE
  /// when the seam's peer is gone; counted). O(length), one system call.
  TransportStatus send(const CanFrame& frame) noexcept override;

  /// CanTransport::receive. timeout_ns 0 = take what is queued, do not wait;
  /// the deadline is absolute (CLOCK_MONOTONIC), so signals (EINTR) do not
  /// extend it. Frames the software filter drops and ignored error frames
  /// are consumed and the wait goes on to the same deadline.
  /// Error frames: bus-off → kBusOff; controller error-passive (RX or TX) →
  /// kErrorPassive; TX timeout → kIoError; warning, restarted, overflow and
  /// other classes are counted (error_warning, controller_restarts,
  /// rx_overflows, SocketCanExtraCounters::error_frames_ignored) and the wait
  /// goes on. Every error frame is counted in error_frames.
  /// Can fail: kNotOpen, kInvalidArgument (timeout_ns < 0), kTimeout,
  /// kBusOff, kErrorPassive, kIoError (system call error; malformed datagram
  /// — wrong size, bad length, FD frame on a classic transport; the seam's
  /// peer closed — last_errno() EPIPE). `out` is written only on kOk.
  /// Cost: one recvmsg per queued frame plus one ppoll per wait. No heap.
  TransportStatus receive(CanFrame& out, std::int64_t timeout_ns) noexcept override;

  /// Cannot fail. O(1).
  const TransportCounters& counters() const noexcept override { return counters_; }
  const SocketCanExtraCounters& extra_counters() const noexcept { return extra_; }

  /// errno of the last failing system call (0 if none since open/adopt).
  /// Cannot fail. O(1).
  int last_errno() const noexcept { return last_errno_; }
  /// Name of the last failing call ("socket", "bind", "setsockopt(CAN_RAW_FILTER)",
  /// "sendmsg", ...), or "" if none. Static string; cannot fail. O(1).
  const char* last_error_call() const noexcept { return last_error_call_; }

  bool is_open() const noexcept { return fd_ >= 0; }
  /// True after open() (kernel filters), false after adopt() (software).
  bool kernel_filters() const noexcept { return kernel_mode_; }
  /// FD frames enabled (options.fd of the open / adopt).
  bool fd_enabled() const noexcept { return options_.fd; }
  /// SO_TIMESTAMPNS is on for this socket (kernel stamps expected).
  bool kernel_timestamps() const noexcept { return kernel_timestamps_; }
  SocketCanTimestampSource last_timestamp_source() const noexcept { return last_ts_source_; }
  /// The fd, for an outer poll loop (-1 when closed). Do not read from it.
  int native_handle() const noexcept { return fd_; }

 private:
  TransportStatus fail(TransportStatus s, int err, const char* call) noexcept;
  void reset_state() noexcept;
  /// Decodes one datagram of `size` bytes in rx_ (see receive()).
  /// kOk = data frame in `out`; kTimeout = consumed, keep waiting.
  TransportStatus decode(const unsigned char* rx, long size, std::int64_t stamp_ns, CanFrame& out) noexcept;
  TransportStatus decode_error_frame(std::uint32_t can_id, const unsigned char* data) noexcept;
  bool passes_filter(std::uint32_t raw_id) const noexcept;
  /// receive() after a recvmsg that returned no datagram (`read_errno`):
  /// waits for data up to `deadline_ns` (CLOCK_MONOTONIC). kOk: read again;
  /// any other status is receive()'s result.
  TransportStatus after_empty_read(int read_errno, std::int64_t deadline_ns, bool& polled_event_without_data) noexcept;
  /// ppoll until the fd is readable or `deadline_ns`; kTimeout (counted) once
  /// it has passed. kOk: read again (polled_event_without_data: the poll
  /// reported an event other than POLLIN).
  TransportStatus wait_readable(std::int64_t deadline_ns, bool& polled_event_without_data) noexcept;

  int fd_ = -1;
  bool kernel_mode_ = false;
  bool kernel_timestamps_ = false;
  SocketCanTimestampSource last_ts_source_ = SocketCanTimestampSource::kNone;
  int last_errno_ = 0;
  const char* last_error_call_ = "";
  std::uint32_t last_drop_count_ = 0;  ///< last SO_RXQ_OVFL value (cumulative in the kernel)
  std::int64_t last_stamp_ns_ = 0;
  SocketCanOptions options_{};
  TransportCounters counters_{};
  SocketCanExtraCounters extra_{};
};

}  // namespace iwpgpe::port
