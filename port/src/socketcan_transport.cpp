// SocketCAN transport (see iwpgpe/port/socketcan_transport.hpp). Linux only.
#include "iwpgpe/port/socketcan_transport.hpp"

#include <linux/can.h>
#include <net/if_arp.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

namespace iwpgpe::port {

static_assert(kCanErrTxTimeout == CAN_ERR_TX_TIMEOUT && kCanErrLostArbitration == CAN_ERR_LOSTARB &&
                  kCanErrController == CAN_ERR_CRTL && kCanErrProtocol == CAN_ERR_PROT &&
                  kCanErrTransceiver == CAN_ERR_TRX && kCanErrNoAck == CAN_ERR_ACK &&
                  kCanErrBusOff == CAN_ERR_BUSOFF && kCanErrBusError == CAN_ERR_BUSERROR &&
                  kCanErrRestarted == CAN_ERR_RESTARTED,
              "SocketCanErrorClass must mirror <linux/can/error.h>");
static_assert(kSocketCanMaxInterfaceName + 1 == IFNAMSIZ, "interface name limit is IFNAMSIZ - 1");
static_assert(sizeof(struct can_frame) == CAN_MTU && sizeof(struct canfd_frame) == CANFD_MTU,
              "kernel frame images");
static_assert(sizeof(SocketCanOptions) == 208, "update the size in SocketCanOptions' comment");

namespace {

constexpr std::int64_t kNsPerSecond = 1000000000;

void bump(std::uint32_t& c, std::uint32_t n = 1U) noexcept {
  c = (n > UINT32_MAX - c) ? UINT32_MAX : c + n;
}

std::int64_t to_ns(const struct timespec& ts) noexcept {
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + static_cast<std::int64_t>(ts.tv_nsec);
}

std::int64_t clock_ns(clockid_t clock) noexcept {
  struct timespec ts {};
  ::clock_gettime(clock, &ts);  // cannot fail for CLOCK_MONOTONIC / CLOCK_REALTIME
  return to_ns(ts);
}

bool valid_options(const SocketCanOptions& o) noexcept {
  return o.filter_count <= kSocketCanMaxFilters && o.receive_buffer_bytes >= 0 && o.send_buffer_bytes >= 0;
}

int set_int_option(int fd, int level, int name, int value) noexcept {
  return ::setsockopt(fd, level, name, &value, static_cast<socklen_t>(sizeof(value)));
}

// ---- set-up of open() / adopt() -------------------------------------------

/// What a set-up step of open() / adopt() reports: kOk, or the status, errno's
/// value of the failing call and the call (as last_errno() / last_error_call()
/// will say).
struct SetupResult {
  TransportStatus status;
  int err;
  const char* call;
};
constexpr SetupResult kSetupOk{TransportStatus::kOk, 0, ""};

/// `call` failed with status `s`: errno is read right after it.
SetupResult failed(TransportStatus s, const char* call) noexcept { return SetupResult{s, errno, call}; }

/// The index of the CAN interface `interface` (name_length bytes, checked by
/// open()) into `ifindex`. Refuses an interface that is not CAN and, with
/// FD frames, one whose MTU is not CANFD_MTU.
SetupResult find_can_interface(int fd, const char* interface, std::size_t name_length, bool fd_frames,
                               int& ifindex) noexcept {
  struct ifreq ifr {};
  std::memcpy(ifr.ifr_name, interface, name_length);  // ifr zeroed: NUL-terminated
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) { return failed(TransportStatus::kIoError, "ioctl(SIOCGIFINDEX)"); }
  ifindex = ifr.ifr_ifindex;
  if (::ioctl(fd, SIOCGIFHWADDR, &ifr) != 0) { return failed(TransportStatus::kIoError, "ioctl(SIOCGIFHWADDR)"); }
  if (ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    return SetupResult{TransportStatus::kInvalidArgument, ENODEV, "open(not a CAN interface)"};
  }
  if (fd_frames) {
    if (::ioctl(fd, SIOCGIFMTU, &ifr) != 0) { return failed(TransportStatus::kIoError, "ioctl(SIOCGIFMTU)"); }
    if (ifr.ifr_mtu != CANFD_MTU) {
      return SetupResult{TransportStatus::kInvalidArgument, EMSGSIZE, "open(fd on an interface with MTU != 72)"};
    }
  }
  return kSetupOk;
}

/// The kernel receive filters of `options` (CAN_RAW_FILTER); none given: the
/// kernel's default, every frame.
SetupResult set_receive_filters(int fd, const SocketCanOptions& options) noexcept {
  if (options.filter_count == 0) { return kSetupOk; }
  struct can_filter filters[kSocketCanMaxFilters] = {};
  for (std::uint8_t i = 0; i < options.filter_count; ++i) {
    const SocketCanFilter& f = options.filters[i];
    const canid_t id_mask = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    filters[i].can_id = (f.id & id_mask) | (f.extended ? CAN_EFF_FLAG : 0U);
    filters[i].can_mask = (f.mask & id_mask) | CAN_EFF_FLAG;  // kind must match; RTR passes
  }
  const auto bytes = static_cast<socklen_t>(sizeof(struct can_filter) * options.filter_count);
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters, bytes) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(CAN_RAW_FILTER)");
  }
  return kSetupOk;
}

/// The CAN_RAW options: FD frames (options.fd), the receive filters, the
/// error classes delivered as error frames, no echo of the socket's own frames.
SetupResult set_can_raw_options(int fd, const SocketCanOptions& options) noexcept {
  if (options.fd && set_int_option(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(CAN_RAW_FD_FRAMES)");
  }
  const SetupResult filtered = set_receive_filters(fd, options);
  if (filtered.status != TransportStatus::kOk) { return filtered; }
  const can_err_mask_t err_mask = options.error_classes & CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, static_cast<socklen_t>(sizeof(err_mask))) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(CAN_RAW_ERR_FILTER)");
  }
  if (set_int_option(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, 0) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(CAN_RAW_RECV_OWN_MSGS)");
  }
  return kSetupOk;
}

/// The socket buffer sizes of `options` (0: the kernel's default), shared by
/// open() and adopt().
SetupResult set_buffer_sizes(int fd, const SocketCanOptions& options) noexcept {
  if (options.receive_buffer_bytes > 0 && set_int_option(fd, SOL_SOCKET, SO_RCVBUF, options.receive_buffer_bytes) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(SO_RCVBUF)");
  }
  if (options.send_buffer_bytes > 0 && set_int_option(fd, SOL_SOCKET, SO_SNDBUF, options.send_buffer_bytes) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(SO_SNDBUF)");
  }
  return kSetupOk;
}

/// Everything open() sets on its fresh CAN_RAW socket, in this order: the
/// interface lookup, the CAN_RAW options, kernel receive stamps
/// (SO_TIMESTAMPNS) and drop counts (SO_RXQ_OVFL), the buffer sizes, then
/// the bind to the interface. Stops at the first failing call.
SetupResult set_up_can_socket(int fd, const char* interface, std::size_t name_length,
                              const SocketCanOptions& options) noexcept {
  int ifindex = 0;
  SetupResult r = find_can_interface(fd, interface, name_length, options.fd, ifindex);
  if (r.status == TransportStatus::kOk) { r = set_can_raw_options(fd, options); }
  if (r.status != TransportStatus::kOk) { return r; }
  if (set_int_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(SO_TIMESTAMPNS)");
  }
  if (set_int_option(fd, SOL_SOCKET, SO_RXQ_OVFL, 1) != 0) {
    return failed(TransportStatus::kIoError, "setsockopt(SO_RXQ_OVFL)");
  }
  r = set_buffer_sizes(fd, options);
  if (r.status != TransportStatus::kOk) { return r; }
  struct sockaddr_can addr {};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<const struct sockaddr*>(&addr), static_cast<socklen_t>(sizeof(addr))) != 0) {
    return failed(TransportStatus::kIoError, "bind");
  }
  return kSetupOk;
}

// ---- the receive path -----------------------------------------------------

/// The buffers of one recvmsg: the frame image and its control messages
/// (receive stamp, drop count). Refers to itself: not copied.
struct Datagram {
  // One byte more than the largest frame: a longer datagram shows as size 73 or MSG_TRUNC.
  alignas(struct canfd_frame) unsigned char rx[CANFD_MTU + 1];
  alignas(struct cmsghdr) unsigned char control[CMSG_SPACE(sizeof(struct timespec)) +
                                                CMSG_SPACE(sizeof(std::uint32_t)) + 64];
  struct iovec iov {};
  struct msghdr msg {};

  /// One non-blocking recvmsg on `fd` into the buffers; its result.
  ssize_t receive_from(int fd) noexcept {
    iov.iov_base = rx;
    iov.iov_len = sizeof(rx);
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    return ::recvmsg(fd, &msg, MSG_DONTWAIT);
  }
};

/// After a zero-length read: whether the SEQPACKET peer closed (POLLHUP /
/// POLLRDHUP); if not, it was a zero-length datagram.
bool peer_hung_up(int fd) noexcept {
  struct pollfd pfd {};
  pfd.fd = fd;
  pfd.events = POLLIN | POLLRDHUP;
  return ::poll(&pfd, 1, 0) > 0 && (pfd.revents & (POLLHUP | POLLRDHUP)) != 0;
}

/// A kernel receive stamp (SCM_TIMESTAMPNS payload at `data`, CLOCK_REALTIME)
/// on CLOCK_MONOTONIC, ns: mapped by the realtime − monotonic offset read now,
/// at most now, and now when it maps to 0 or below.
std::int64_t monotonic_stamp_ns(const unsigned char* data) noexcept {
  struct timespec ts {};
  std::memcpy(&ts, data, sizeof(ts));
  const std::int64_t real_now = clock_ns(CLOCK_REALTIME);
  const std::int64_t mono_after = clock_ns(CLOCK_MONOTONIC);
  const std::int64_t mapped = to_ns(ts) - (real_now - mono_after);
  std::int64_t stamp = mapped > mono_after ? mono_after : mapped;
  if (stamp <= 0) { stamp = mono_after; }
  return stamp;
}

/// When a datagram arrived (CLOCK_MONOTONIC, ns) and where that time came from.
struct ReceiveStamp {
  std::int64_t stamp_ns;
  SocketCanTimestampSource source;
};

/// The receive time from the datagram's control messages (the kernel stamp;
/// without one, CLOCK_MONOTONIC now), and the kernel's drop count
/// (SO_RXQ_OVFL, cumulative mod 2^32) added to `rx_overflows` since
/// `last_drop_count`, which it updates.
ReceiveStamp read_control_messages(struct msghdr& msg, std::uint32_t& rx_overflows,
                                   std::uint32_t& last_drop_count) noexcept {
  ReceiveStamp r{clock_ns(CLOCK_MONOTONIC), SocketCanTimestampSource::kMonotonicAtReceive};
  for (struct cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) { continue; }
    if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(struct timespec))) {
      r.stamp_ns = monotonic_stamp_ns(CMSG_DATA(c));
      r.source = SocketCanTimestampSource::kKernel;
    } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
      bump(rx_overflows, drops - last_drop_count);  // kernel counter is cumulative (mod 2^32)
      last_drop_count = drops;
    }
  }
  return r;
}

}  // namespace

SocketCanTransport::~SocketCanTransport() { close(); }

SocketCanTransport::SocketCanTransport(SocketCanTransport&& other) noexcept : CanTransport() {
  *this = static_cast<SocketCanTransport&&>(other);
}

SocketCanTransport& SocketCanTransport::operator=(SocketCanTransport&& other) noexcept {
  if (this == &other) { return *this; }
  close();
  fd_ = other.fd_;
  kernel_mode_ = other.kernel_mode_;
  kernel_timestamps_ = other.kernel_timestamps_;
  last_ts_source_ = other.last_ts_source_;
  last_errno_ = other.last_errno_;
  last_error_call_ = other.last_error_call_;
  last_drop_count_ = other.last_drop_count_;
  last_stamp_ns_ = other.last_stamp_ns_;
  options_ = other.options_;
  counters_ = other.counters_;
  extra_ = other.extra_;
  other.fd_ = -1;
  other.reset_state();
  return *this;
}

void SocketCanTransport::reset_state() noexcept {
  kernel_mode_ = false;
  kernel_timestamps_ = false;
  last_ts_source_ = SocketCanTimestampSource::kNone;
  last_errno_ = 0;
  last_error_call_ = "";
  last_drop_count_ = 0;
  last_stamp_ns_ = 0;
  options_ = SocketCanOptions{};
  counters_ = TransportCounters{};
  extra_ = SocketCanExtraCounters{};
}

TransportStatus SocketCanTransport::fail(TransportStatus s, int err, const char* call) noexcept {
  last_errno_ = err;
  last_error_call_ = call;
  if (s == TransportStatus::kIoError) { bump(counters_.io_errors); }
  return s;
}

void SocketCanTransport::close() noexcept {
  if (fd_ < 0) { return; }
  const int fd = fd_;
  fd_ = -1;
  // Linux releases the fd even when close() reports an error; never retry.
  if (::close(fd) != 0) { (void)fail(TransportStatus::kIoError, errno, "close"); }
}

TransportStatus SocketCanTransport::open(const char* interface, const SocketCanOptions& options) noexcept {
  close();
  reset_state();
  if (interface == nullptr) { return fail(TransportStatus::kInvalidArgument, EINVAL, "open(interface)"); }
  const std::size_t name_length = ::strnlen(interface, kSocketCanMaxInterfaceName + 1U);
  if (name_length == 0 || name_length > kSocketCanMaxInterfaceName) {
    return fail(TransportStatus::kInvalidArgument, ENAMETOOLONG, "open(interface)");
  }
  if (!valid_options(options)) { return fail(TransportStatus::kInvalidArgument, EINVAL, "open(options)"); }

  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) { return fail(TransportStatus::kIoError, errno, "socket"); }
  const SetupResult r = set_up_can_socket(fd, interface, name_length, options);
  if (r.status != TransportStatus::kOk) {
    ::close(fd);  // every set-up failure closes fd and reports the failing call
    return fail(r.status, r.err, r.call);
  }
  fd_ = fd;
  kernel_mode_ = true;
  kernel_timestamps_ = true;
  options_ = options;
  return TransportStatus::kOk;
}

TransportStatus SocketCanTransport::adopt(int fd, const SocketCanOptions& options) noexcept {
  close();
  reset_state();
  if (fd < 0) { return fail(TransportStatus::kInvalidArgument, EBADF, "adopt(fd)"); }
  if (!valid_options(options)) { return fail(TransportStatus::kInvalidArgument, EINVAL, "adopt(options)"); }
  int type = 0;
  auto type_length = static_cast<socklen_t>(sizeof(type));
  if (::getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &type_length) != 0) {
    return fail(TransportStatus::kInvalidArgument, errno, "getsockopt(SO_TYPE)");  // ENOTSOCK, EBADF
  }
  if (type != SOCK_SEQPACKET && type != SOCK_DGRAM && type != SOCK_RAW) {
    return fail(TransportStatus::kInvalidArgument, EPROTOTYPE, "adopt(stream socket)");
  }
  kernel_timestamps_ = set_int_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1) == 0;
  (void)set_int_option(fd, SOL_SOCKET, SO_RXQ_OVFL, 1);  // optional: AF_UNIX ignores it
  const SetupResult r = set_buffer_sizes(fd, options);
  if (r.status != TransportStatus::kOk) { return fail(r.status, r.err, r.call); }  // the fd stays the caller's
  fd_ = fd;
  kernel_mode_ = false;
  options_ = options;
  return TransportStatus::kOk;
}

TransportStatus SocketCanTransport::send(const CanFrame& frame) noexcept {
  if (fd_ < 0) { return TransportStatus::kNotOpen; }
  const bool fd_frame = (frame.flags & kCanFlagFd) != 0;
  const bool extended = (frame.flags & kCanFlagExtended) != 0;
  const bool remote = (frame.flags & kCanFlagRemote) != 0;
  const bool brs = (frame.flags & kCanFlagBrs) != 0;
  if ((frame.flags & kCanFlagError) != 0) { return TransportStatus::kInvalidFrame; }
  if (frame.id > (extended ? CAN_EFF_MASK : CAN_SFF_MASK)) { return TransportStatus::kInvalidFrame; }
  if (!valid_can_length(frame.length, fd_frame)) { return TransportStatus::kInvalidFrame; }
  if (fd_frame && (!options_.fd || remote)) { return TransportStatus::kInvalidFrame; }
  if (!fd_frame && brs) { return TransportStatus::kInvalidFrame; }

  const canid_t can_id = frame.id | (extended ? CAN_EFF_FLAG : 0U) | (remote ? CAN_RTR_FLAG : 0U);
  struct canfd_frame image {};  // zeroed: reserved bytes and unused payload are 0
  image.can_id = can_id;
  image.len = frame.length;
  std::size_t size = CAN_MTU;
  if (fd_frame) {
    image.flags = static_cast<__u8>(brs ? CANFD_BRS : 0);
    std::memcpy(image.data, frame.data, frame.length);
    size = CANFD_MTU;
  } else if (!remote) {
    std::memcpy(image.data, frame.data, frame.length);  // classic: same layout in the first 16 bytes
  }
  // struct can_frame and struct canfd_frame share the layout of their first
  // 16 bytes (can_id, len, flags/pad, res0, len8_dlc/res1, data[0..7]).
  const ssize_t n = ::send(fd_, &image, size, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
      bump(counters_.send_would_block);
      last_errno_ = err;
      last_error_call_ = "send";
      return TransportStatus::kWouldBlock;
    }
    return fail(TransportStatus::kIoError, err, "send");
  }
  if (static_cast<std::size_t>(n) != size) { return fail(TransportStatus::kIoError, EMSGSIZE, "send(partial)"); }
  bump(counters_.frames_sent);
  return TransportStatus::kOk;
}

bool SocketCanTransport::passes_filter(std::uint32_t raw_id) const noexcept {
  if (options_.filter_count == 0) { return true; }
  const bool extended = (raw_id & CAN_EFF_FLAG) != 0;
  const std::uint32_t id = raw_id & (extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  for (std::uint8_t i = 0; i < options_.filter_count; ++i) {
    const SocketCanFilter& f = options_.filters[i];
    if (f.extended == extended && (id & f.mask) == (f.id & f.mask)) { return true; }
  }
  return false;
}

TransportStatus SocketCanTransport::decode_error_frame(std::uint32_t can_id, const unsigned char* data) noexcept {
  bump(counters_.error_frames);
  const std::uint32_t classes = can_id & CAN_ERR_MASK;
  TransportStatus result = TransportStatus::kTimeout;  // "keep waiting"
  if ((classes & CAN_ERR_CRTL) != 0) {
    const unsigned char crtl = data[1];
    if ((crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) { bump(counters_.error_warning); }
    if ((crtl & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0) { bump(counters_.rx_overflows); }
    if ((crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      bump(counters_.error_passive);
      result = TransportStatus::kErrorPassive;
    }
  }
  if ((classes & CAN_ERR_RESTARTED) != 0) { bump(counters_.controller_restarts); }
  if ((classes & CAN_ERR_TX_TIMEOUT) != 0 && result == TransportStatus::kTimeout) {
    result = fail(TransportStatus::kIoError, ETIMEDOUT, "error frame (TX timeout)");
  }
  if ((classes & CAN_ERR_BUSOFF) != 0) {
    bump(counters_.bus_off);
    result = TransportStatus::kBusOff;  // outranks everything else in the frame
  }
  if (result == TransportStatus::kTimeout) { bump(extra_.error_frames_ignored); }
  return result;
}

TransportStatus SocketCanTransport::decode(const unsigned char* rx, long size, std::int64_t stamp_ns,
                                           CanFrame& out) noexcept {
  auto malformed = [&]() noexcept {
    bump(extra_.malformed_datagrams);
    return fail(TransportStatus::kIoError, EBADMSG, "recvmsg(malformed datagram)");
  };
  if (size != static_cast<long>(CAN_MTU) && size != static_cast<long>(CANFD_MTU)) { return malformed(); }
  const bool fd_frame = size == static_cast<long>(CANFD_MTU);
  canid_t can_id = 0;
  std::memcpy(&can_id, rx, sizeof(can_id));
  const std::uint8_t length = rx[offsetof(struct canfd_frame, len)];
  const std::uint8_t fd_flags = rx[offsetof(struct canfd_frame, flags)];
  const unsigned char* payload = rx + offsetof(struct canfd_frame, data);

  if ((can_id & CAN_ERR_FLAG) != 0) {
    // The kernel sends error frames as classic can_frame with len CAN_ERR_DLC.
    if (!kernel_mode_ && (can_id & CAN_ERR_MASK & options_.error_classes) == 0) {
      bump(counters_.filtered_out);
      return TransportStatus::kTimeout;
    }
    return decode_error_frame(can_id, payload);
  }
  if (fd_frame && !options_.fd) { return malformed(); }
  if (!valid_can_length(length, fd_frame)) { return malformed(); }
  const bool remote = (can_id & CAN_RTR_FLAG) != 0;
  if (fd_frame && remote) { return malformed(); }
  if (!kernel_mode_ && !passes_filter(can_id)) {
    bump(counters_.filtered_out);
    return TransportStatus::kTimeout;
  }
  const bool extended = (can_id & CAN_EFF_FLAG) != 0;
  out.id = can_id & (extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.length = length;
  std::uint8_t flags = 0;
  if (fd_frame) {
    flags = kCanFlagFd;
    if ((fd_flags & CANFD_BRS) != 0) { flags = static_cast<std::uint8_t>(flags | kCanFlagBrs); }
  }
  if (extended) { flags = static_cast<std::uint8_t>(flags | kCanFlagExtended); }
  if (remote) { flags = static_cast<std::uint8_t>(flags | kCanFlagRemote); }
  out.flags = flags;
  std::memset(out.data, 0, sizeof(out.data));
  if (!remote) { std::memcpy(out.data, payload, length); }
  out.timestamp_ns = stamp_ns;
  bump(counters_.frames_received);
  return TransportStatus::kOk;
}

TransportStatus SocketCanTransport::wait_readable(std::int64_t deadline_ns, bool& polled_event_without_data) noexcept {
  const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
  if (now >= deadline_ns) {
    bump(counters_.receive_timeouts);
    return TransportStatus::kTimeout;
  }
  const std::int64_t remaining = deadline_ns - now;
  struct timespec wait {};
  wait.tv_sec = static_cast<time_t>(remaining / kNsPerSecond);
  wait.tv_nsec = static_cast<long>(remaining % kNsPerSecond);
  struct pollfd pfd {};
  pfd.fd = fd_;
  pfd.events = POLLIN;
  const int r = ::ppoll(&pfd, 1, &wait, nullptr);
  if (r < 0) {
    const int perr = errno;
    if (perr == EINTR) { return TransportStatus::kOk; }  // the deadline stays where it was
    return fail(TransportStatus::kIoError, perr, "ppoll");
  }
  if (r == 0) { return TransportStatus::kOk; }  // timed out (or woke early): the next read's check decides
  if ((pfd.revents & POLLNVAL) != 0) { return fail(TransportStatus::kIoError, EBADF, "ppoll(POLLNVAL)"); }
  polled_event_without_data = (pfd.revents & POLLIN) == 0;
  return TransportStatus::kOk;
}

TransportStatus SocketCanTransport::after_empty_read(int read_errno, std::int64_t deadline_ns,
                                                     bool& polled_event_without_data) noexcept {
  if (read_errno == EINTR) { return TransportStatus::kOk; }
  if (read_errno != EAGAIN && read_errno != EWOULDBLOCK) {
    return fail(TransportStatus::kIoError, read_errno, "recvmsg");
  }
  if (polled_event_without_data) {
    // poll reported an event (POLLERR / POLLHUP) but there is nothing to read.
    return fail(TransportStatus::kIoError, EIO, "ppoll(error event)");
  }
  // Nothing queued: wait for the rest of the time.
  return wait_readable(deadline_ns, polled_event_without_data);
}

TransportStatus SocketCanTransport::receive(CanFrame& out, std::int64_t timeout_ns) noexcept {
  if (fd_ < 0) { return TransportStatus::kNotOpen; }
  if (timeout_ns < 0) { return TransportStatus::kInvalidArgument; }
  const std::int64_t start = clock_ns(CLOCK_MONOTONIC);
  const std::int64_t deadline = (timeout_ns > INT64_MAX - start) ? INT64_MAX : start + timeout_ns;
  bool polled_event_without_data = false;

  for (;;) {
    Datagram d;
    const ssize_t n = d.receive_from(fd_);
    if (n < 0) {
      const TransportStatus waited = after_empty_read(errno, deadline, polled_event_without_data);
      if (waited != TransportStatus::kOk) { return waited; }
      continue;
    }
    polled_event_without_data = false;
    // SEQPACKET end of stream (the peer closed: POLLHUP / POLLRDHUP), or a
    // zero-length datagram (malformed, below).
    if (n == 0 && peer_hung_up(fd_)) {
      bump(extra_.peer_closed);
      return fail(TransportStatus::kIoError, EPIPE, "recvmsg(peer closed)");
    }
    // Receive time and drop count from the control messages.
    const ReceiveStamp received = read_control_messages(d.msg, counters_.rx_overflows, last_drop_count_);
    if ((d.msg.msg_flags & MSG_TRUNC) != 0) {
      bump(extra_.malformed_datagrams);
      return fail(TransportStatus::kIoError, EMSGSIZE, "recvmsg(datagram too long)");
    }
    const std::int64_t stamp = received.stamp_ns < last_stamp_ns_ ? last_stamp_ns_ : received.stamp_ns;

    const TransportStatus s = decode(d.rx, static_cast<long>(n), stamp, out);
    if (s == TransportStatus::kOk) {
      last_stamp_ns_ = stamp;
      last_ts_source_ = received.source;
      return s;
    }
    if (s != TransportStatus::kTimeout) { return s; }
    // Consumed (filtered out / ignored error frame): keep waiting to the same deadline.
  }
}

}  // namespace iwpgpe::port
