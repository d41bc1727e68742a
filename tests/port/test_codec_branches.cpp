// The CB-i codec's edges the other codec tests leave: the decoder's
// counters saturate at UINT32_MAX instead of wrapping to 0, the CRC
// functions' null data, a JointState whose position field fails before its
// velocities are looked at, and not_sent() on a frame too short to hold a
// counter (issue 32, deliverable 1: every branch of port/src/cbi_codec.cpp
// taken; tests/port/codec.cmake, ctest port:codec_branches:*).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;

namespace {

// A valid frame of `id` with counter `counter` (payload zero otherwise).
CanFrame frame_with_counter(MessageId id, std::uint8_t counter) {
  CanFrame f;
  f.id = static_cast<std::uint32_t>(id);
  f.length = message_length(id);
  f.flags = kCanFlagFd | kCanFlagBrs;
  f.data[1] = counter;
  f.data[0] = e2e_crc8(static_cast<std::uint16_t>(f.id), f.data, f.length);
  return f;
}

// The decoder's counters as a writable object: counters() is a const view
// of a member of the non-const decoder, so writing through it is defined;
// it sets a count that 2^32 frames would take to reach.
DecoderCounters& counters_of(Decoder& d) { return const_cast<DecoderCounters&>(d.counters()); }

}  // namespace

TEST_CASE("decoder counters saturate at UINT32_MAX: accepted, each rejection and lost frames never wrap to 0") {
  Decoder d;
  Message m;
  counters_of(d).accepted = UINT32_MAX - 1U;
  REQUIRE(d.decode(frame_with_counter(MessageId::kSync, 0), m) == CodecStatus::kOk);
  CHECK(d.counters().accepted == UINT32_MAX);
  REQUIRE(d.decode(frame_with_counter(MessageId::kSync, 1), m) == CodecStatus::kOk);
  CHECK(d.counters().accepted == UINT32_MAX);  // held, not 0

  const int repeated = static_cast<int>(CodecStatus::kRepeated);
  counters_of(d).rejected[repeated] = UINT32_MAX;
  CHECK(d.decode(frame_with_counter(MessageId::kSync, 1), m) == CodecStatus::kRepeated);
  CHECK(d.counters().rejected[repeated] == UINT32_MAX);
  CHECK(d.counters().malformed() == UINT32_MAX);

  // Counter 1 → 4: two frames lost, the count already at its maximum.
  counters_of(d).frames_lost = UINT32_MAX - 1U;
  REQUIRE(d.decode(frame_with_counter(MessageId::kSync, 4), m) == CodecStatus::kOk);
  CHECK(d.counters().frames_lost == UINT32_MAX);
  CHECK(d.counters().accepted == UINT32_MAX);
}

TEST_CASE("CRC with null data: the data is not read, the CRC is the one of no bytes (or of the data ID alone)") {
  const std::uint8_t bytes[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  CHECK(crc8_sae_j1850(nullptr, 5) == crc8_sae_j1850(bytes, 0));
  CHECK(crc8_sae_j1850(bytes, 0) == 0x00U);  // init 0xFF, final XOR 0xFF, no byte
  const auto id = static_cast<std::uint16_t>(MessageId::kJointState);
  // Bytes [1, length) are covered: none for length 1, and none read for null data.
  CHECK(e2e_crc8(id, nullptr, 48) == e2e_crc8(id, bytes, 1));
  CHECK(e2e_crc8(id, nullptr, 48) != e2e_crc8(id, bytes, 8));
}

TEST_CASE("JointState with a non-finite or out-of-range position: refused before its velocities, counter kept") {
  Encoder e;
  JointState s;
  CanFrame out = frame_with_counter(MessageId::kSync, 9);  // must stay untouched
  const CanFrame before = out;
  s.position_rad[2] = std::numeric_limits<double>::quiet_NaN();
  s.velocity_rad_s[0] = 1e9;  // would be kOutOfRange: the position decides first
  CHECK(e.encode(s, out) == CodecStatus::kNonFinite);
  s.position_rad[2] = 1e9;
  CHECK(e.encode(s, out) == CodecStatus::kOutOfRange);
  CHECK(out.id == before.id);
  CHECK(out.length == before.length);
  CHECK(out.data[1] == before.data[1]);
  s.position_rad[2] = 0.5;
  s.velocity_rad_s[0] = 0.0;
  REQUIRE(e.encode(s, out) == CodecStatus::kOk);
  CHECK(out.data[1] == 0U);  // the first frame sent of the ID: no counter spent on the refusals
}

TEST_CASE("not_sent refuses a frame too short to hold a counter or of no CB-i ID, and the counter runs on") {
  Encoder e;
  CanFrame f;
  REQUIRE(e.encode(Sync{}, f) == CodecStatus::kOk);
  REQUIRE(f.data[1] == 0U);
  for (std::uint8_t length : {std::uint8_t{0}, std::uint8_t{1}}) {
    CanFrame short_frame = f;
    short_frame.length = length;
    CHECK_FALSE(e.not_sent(short_frame));
  }
  for (std::uint32_t id : {0x000U, 0x7FFU, static_cast<std::uint32_t>(MessageId::kSync) + 1U}) {
    REQUIRE_FALSE(is_message_id(id));
    CanFrame foreign = f;  // the same counter byte under an ID the encoder has no counter for
    foreign.id = id;
    CHECK_FALSE(e.not_sent(foreign));
  }
  CanFrame next;
  REQUIRE(e.encode(Sync{}, next) == CodecStatus::kOk);
  CHECK(next.data[1] == 1U);  // counter 0 was not taken back
  CHECK(e.not_sent(next));    // the last frame of the ID, full length: taken back
  REQUIRE(e.encode(Sync{}, next) == CodecStatus::kOk);
  CHECK(next.data[1] == 1U);
}
