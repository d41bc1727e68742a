// The CB-i CAN FD bus as both of its ends open it (iwpgpe-cbi-controller,
// iwpgpe-virtual-cbi): CAN FD, the kernel filtering in only the other end's
// messages, over --interface or --seam-fd's inherited socket.
// Header-only: its users link iwpgpe::port_socketcan (iwpgpe_targets_common
// does not).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "iwpgpe/port/cbi_protocol.hpp"
#include "iwpgpe/port/socketcan_transport.hpp"

namespace iwpgpe_targets {

/// Opens `bus` for CAN FD, receiving only the messages `receive`: the
/// inherited datagram socket `seam_fd` (struct canfd_frame images, tests/port's
/// process seam) when it is >= 0, else the SocketCAN interface `interface`.
/// A refusal is printed to stderr as "<program>: cannot open CAN interface …"
/// and returns false.
template <std::size_t N>
bool open_cbi_bus(iwpgpe::port::SocketCanTransport& bus, const iwpgpe::port::cbi::MessageId (&receive)[N], int seam_fd,
                  const std::string& interface, const char* program) {
  iwpgpe::port::SocketCanOptions bo;
  bo.fd = true;
  for (const auto id : receive) { (void)bo.add_filter(static_cast<std::uint32_t>(id)); }
  const auto os = seam_fd >= 0 ? bus.adopt(seam_fd, bo) : bus.open(interface.c_str(), bo);
  if (os != iwpgpe::port::TransportStatus::kOk) {
    std::fprintf(stderr, "%s: cannot open CAN interface '%s': %s (%s)\n", program, interface.c_str(),
                 iwpgpe::port::transport_status_name(os), std::strerror(bus.last_errno()));
    return false;
  }
  return true;
}

}  // namespace iwpgpe_targets
