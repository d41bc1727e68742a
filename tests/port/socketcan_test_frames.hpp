// What the SocketCAN seam tests (test_socketcan.cpp) and the selftest on a
// real interface (socketcan_selftest.cpp) both use: the clock the transport
// stamps frames with, a frame with a recognisable payload, the comparison
// of what arrived with what was sent, and the transport's names (a user's
// `using namespace iwpgpe_test::socketcan;` brings them). Heap-free (the seam tests
// are no-alloc tests); no Catch2 (the selftest is a plain program).
#pragma once

#include <time.h>

#include <cstdint>
#include <cstring>

#include "iwpgpe/port/socketcan_transport.hpp"

namespace iwpgpe_test::socketcan {

namespace port = iwpgpe::port;
using port::CanFrame;
using port::SocketCanOptions;
using port::SocketCanTimestampSource;
using port::SocketCanTransport;
using port::TransportStatus;
using port::transport_status_name;

inline constexpr std::int64_t kMs = 1000000;

/// CLOCK_MONOTONIC in ns, the clock of the transport's timestamps.
inline std::int64_t mono_ns() {
  struct timespec ts {};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

/// A frame of `length` bytes seed, seed + 7, seed + 14, …; FD frames with BRS.
inline CanFrame make_frame(std::uint32_t id, std::uint8_t length, bool fd, std::uint8_t seed = 1) {
  CanFrame f;
  f.id = id;
  f.length = length;
  f.flags = fd ? static_cast<std::uint8_t>(port::kCanFlagFd | port::kCanFlagBrs) : 0;
  for (std::uint8_t i = 0; i < length && i < port::kCanFdMaxLength; ++i) {
    f.data[i] = static_cast<std::uint8_t>(seed + 7 * i);
  }
  return f;
}

/// Same id, length, flags and payload bytes (the timestamp aside).
inline bool same_payload(const CanFrame& x, const CanFrame& y) {
  return x.id == y.id && x.length == y.length && x.flags == y.flags && std::memcmp(x.data, y.data, x.length) == 0;
}

}  // namespace iwpgpe_test::socketcan
