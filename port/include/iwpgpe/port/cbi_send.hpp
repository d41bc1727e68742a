// iwpgpe/port/cbi_send.hpp — one CB-i message onto a transport: encode,
// send, and give the frame's counter value back when the transport refused
// it (Encoder::not_sent), so the counter counts frames sent (PROTOCOL.md).
// What both ends of the bus do with every message they send.
#pragma once

#include <cstdint>

#include "iwpgpe/port/can_frame.hpp"
#include "iwpgpe/port/can_transport.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"

namespace iwpgpe::port::cbi {

/// How a send_message() ended.
enum class SendOutcome : std::uint8_t {
  kSent = 0,
  kEncodeFailed,     ///< a field out of its range: nothing was sent, no counter used
  kTransportFailed,  ///< the transport refused the frame: its counter value taken back
};

/// Encodes `m` with `encoder` and sends it on `bus`. Fails as SendOutcome
/// says (the caller counts); never blocks longer than the transport's send.
/// O(frame length), no memory.
template <class Message>
SendOutcome send_message(Encoder& encoder, CanTransport& bus, const Message& m) noexcept {
  CanFrame f;
  if (encoder.encode(m, f) != CodecStatus::kOk) { return SendOutcome::kEncodeFailed; }
  if (bus.send(f) != TransportStatus::kOk) {
    (void)encoder.not_sent(f);  // its counter value goes to the next frame of the ID
    return SendOutcome::kTransportFailed;
  }
  return SendOutcome::kSent;
}

}  // namespace iwpgpe::port::cbi
