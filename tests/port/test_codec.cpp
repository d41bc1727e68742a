// The CB-i codec's own rules (port/PROTOCOL.md): CRC-8, encoder range and
// rounding, E2E receive state (repeat, jump, resync, lost frames), bit
// flips, reserved bits, frame kinds. The cross-check against the DBC is in
// test_dbc.cpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <random>

#include "dbc_reader.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;

namespace {

bool same_frame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.length == b.length && a.flags == b.flags && a.timestamp_ns == b.timestamp_ns &&
         std::memcmp(a.data, b.data, sizeof a.data) == 0;
}

CanFrame sentinel_frame() {
  CanFrame f;
  f.id = 0x7AB;
  f.length = 3;
  f.flags = 0xEE;
  for (auto& b : f.data) { b = 0xA5; }
  f.timestamp_ns = 42;
  return f;
}

JointCommand some_command() {
  JointCommand c;
  for (int j = 0; j < kJoints; ++j) {
    c.desired_position_rad[j] = 0.1 * j - 0.2;
    c.desired_velocity_rad_s[j] = -0.5 * j;
    c.torque_Nm[j] = 3.0 * j;
  }
  return c;
}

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

CodecStatus feed(Decoder& d, MessageId id, std::uint8_t counter) {
  Message m;
  return d.decode(frame_with_counter(id, counter), m);
}

std::uint32_t rejected(const Decoder& d, CodecStatus s) { return d.counters().rejected[static_cast<int>(s)]; }

// One frame of a counter sequence and the decoder's answer to it.
struct Fed {
  std::uint8_t counter;
  CodecStatus expect;
};

// Feeds frames of `id` with the counters of `sequence` in order, checking each answer.
void feed_all(Decoder& d, MessageId id, std::initializer_list<Fed> sequence) {
  int k = 0;
  for (const Fed& f : sequence) {
    INFO("frame " << k++ << " of the sequence, counter " << static_cast<int>(f.counter));
    CHECK(feed(d, id, f.counter) == f.expect);
  }
}

}  // namespace

TEST_CASE("codec: CRC-8 SAE J1850 check value and the E2E CRC") {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK(crc8_sae_j1850(check, 9) == 0x4B);
  CHECK(iwpgpe_test::dbc::crc8_j1850_bitwise(check, 9) == (0x4B ^ 0xFF));  // raw register before xorout
  // Published SAE J1850 / AUTOSAR Crc_CalculateCRC8 examples.
  const std::uint8_t zeros[4] = {0, 0, 0, 0};
  CHECK(crc8_sae_j1850(zeros, 4) == 0x59);
  const std::uint8_t v2[3] = {0xF2, 0x01, 0x83};
  CHECK(crc8_sae_j1850(v2, 3) == 0x37);
  const std::uint8_t v3[4] = {0x0F, 0xAA, 0x00, 0x55};
  CHECK(crc8_sae_j1850(v3, 4) == 0x79);
  const std::uint8_t v4[4] = {0xFF, 0xFF, 0xFF, 0xFF};
  CHECK(crc8_sae_j1850(v4, 4) == 0x74);
  CHECK(crc8_sae_j1850(nullptr, 0) == 0x00);
  // e2e_crc8 = CRC over ID low, ID high, bytes 1..len-1, against the
  // bitwise reference on random data.
  std::mt19937 rng(1);
  for (int n = 0; n < 2000; ++n) {
    std::uint8_t d[64];
    for (auto& b : d) { b = static_cast<std::uint8_t>(rng()); }
    const auto id = static_cast<std::uint16_t>(rng() & 0x7FFU);
    const auto len = static_cast<std::uint8_t>(rng() % 65U);
    REQUIRE(e2e_crc8(id, d, len) == iwpgpe_test::dbc::e2e_crc(id, d, len));
    std::uint8_t buf[66] = {static_cast<std::uint8_t>(id & 0xFFU), static_cast<std::uint8_t>(id >> 8)};
    if (len > 1) { std::memcpy(buf + 2, d + 1, len - 1U); }
    REQUIRE(e2e_crc8(id, d, len) == crc8_sae_j1850(buf, len > 1 ? len + 1U : 2U));
  }
}

TEST_CASE("codec: message ids, indices and lengths") {
  for (int i = 0; i < kMessageCount; ++i) {
    CHECK(message_index(message_id_at(i)) == i);
    CHECK(is_message_id(static_cast<std::uint32_t>(message_id_at(i))));
    CHECK(valid_can_length(message_length(message_id_at(i)), true));
  }
  int count = 0;
  for (std::uint32_t id = 0; id < 0x1000; ++id) { count += is_message_id(id) ? 1 : 0; }
  CHECK(count == kMessageCount);
}

TEST_CASE("codec: encoder sets FD + BRS, length, E2E bytes, per-ID counters from 0, wrapping") {
  Encoder enc;
  CanFrame f;
  REQUIRE(enc.encode(some_command(), f) == CodecStatus::kOk);
  CHECK(f.id == 0x100U);
  CHECK(f.length == 32);
  CHECK(f.flags == (kCanFlagFd | kCanFlagBrs));
  CHECK(f.data[1] == 0);
  CHECK(f.data[0] == e2e_crc8(0x100, f.data, 32));
  for (int i = 32; i < kCanFdMaxLength; ++i) { CHECK(f.data[i] == 0); }
  REQUIRE(enc.encode(Sync{5}, f) == CodecStatus::kOk);
  CHECK(f.data[1] == 0);  // own counter per ID
  CHECK((f.data[2] == 5 && f.data[3] == 0 && f.data[4] == 0 && f.data[5] == 0));
  for (int k = 1; k < 300; ++k) {
    REQUIRE(enc.encode(some_command(), f) == CodecStatus::kOk);
    CHECK(f.data[1] == static_cast<std::uint8_t>(k));
  }
  REQUIRE(enc.encode(JointState{}, f) == CodecStatus::kOk);
  CHECK(f.id == 0x180U);
  CHECK(f.length == 48);
  CHECK(valid_can_length(f.length, true));
  CHECK(f.data[0] == e2e_crc8(0x180, f.data, 48));
  for (int i = 2; i < kCanFdMaxLength; ++i) { CHECK(f.data[i] == 0); }
}

TEST_CASE("codec: JointState's measured torque — bytes 32–41, status bit 5, the valid rule both ways") {
  Encoder enc;
  Decoder dec;
  CanFrame f;
  Message m;
  JointState s;
  s.joint_status[0] = kJointEnabled | kJointTorqueValid;
  s.torque_Nm[0] = 1.234;     // 123.4 → 123
  s.joint_status[1] = kJointTorqueValid;
  s.torque_Nm[1] = -327.68;   // min
  s.joint_status[2] = kJointTorqueValid;
  s.torque_Nm[2] = 327.67;    // max
  s.joint_status[3] = kJointEnabled;  // no sensor: the field is 0
  s.torque_Nm[3] = 0.0;
  s.joint_status[4] = kJointTorqueValid | kJointReadingSaturated;
  s.torque_Nm[4] = -0.005;    // −0.5 → −1 (half away from zero)
  REQUIRE(enc.encode(s, f) == CodecStatus::kOk);
  CHECK((f.data[24] == 0x21 && f.data[25] == 0x20 && f.data[26] == 0x20 && f.data[27] == 0x01 && f.data[28] == 0x30));
  CHECK((f.data[32] == 123 && f.data[33] == 0));        // little-endian i16
  CHECK((f.data[34] == 0x00 && f.data[35] == 0x80));    // −32768
  CHECK((f.data[36] == 0xFF && f.data[37] == 0x7F));    // 32767
  CHECK((f.data[38] == 0 && f.data[39] == 0));
  CHECK((f.data[40] == 0xFF && f.data[41] == 0xFF));    // −1
  for (int i = 42; i < 48; ++i) { CHECK(f.data[i] == 0); }
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK(m.joint_state.torque_Nm[0] == 123 * kTorqueScale_Nm);
  CHECK(m.joint_state.torque_Nm[1] == -32768 * kTorqueScale_Nm);
  CHECK(m.joint_state.torque_Nm[2] == 32767 * kTorqueScale_Nm);
  CHECK(m.joint_state.torque_Nm[3] == 0.0);
  CHECK(m.joint_state.torque_Nm[4] == -1 * kTorqueScale_Nm);
  for (int j = 0; j < kJoints; ++j) { CHECK(m.joint_state.joint_status[j] == s.joint_status[j]); }

  // Encoder: range and NaN where valid; exactly 0 where not.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::uint8_t status;
    double torque_Nm;
    CodecStatus want;
  };
  const Case cases[] = {
      {kJointTorqueValid, 327.675, CodecStatus::kOutOfRange},  {kJointTorqueValid, -327.685, CodecStatus::kOutOfRange},
      {kJointTorqueValid, nan, CodecStatus::kNonFinite},       {kJointTorqueValid, -inf, CodecStatus::kNonFinite},
      {kJointTorqueValid, 327.67499, CodecStatus::kOk},        {kJointTorqueValid, 0.0, CodecStatus::kOk},
      {kJointEnabled, 0.01, CodecStatus::kOutOfRange},         {kJointEnabled, 0.001, CodecStatus::kOutOfRange},
      {kJointEnabled, -1e-300, CodecStatus::kOutOfRange},      {0, 1e9, CodecStatus::kOutOfRange},
      {kJointEnabled, nan, CodecStatus::kNonFinite},           {0, inf, CodecStatus::kNonFinite},
      {kJointEnabled, 0.0, CodecStatus::kOk},                  {kJointEnabled, -0.0, CodecStatus::kOk},
  };
  for (const Case& c : cases) {
    for (int j = 0; j < kJoints; ++j) {
      JointState bad;
      bad.joint_status[j] = c.status;
      bad.torque_Nm[j] = c.torque_Nm;
      CanFrame out = sentinel_frame();
      INFO("joint " << j << " status " << int{c.status} << " torque " << c.torque_Nm);
      CHECK(enc.encode(bad, out) == c.want);
      if (c.want != CodecStatus::kOk) { CHECK(same_frame(out, sentinel_frame())); }
    }
  }
  // Frame order decides: a bad ψ̇ before a bad torque, a bad torque after a reserved status bit.
  JointState order;
  order.velocity_rad_s[4] = nan;
  order.torque_Nm[0] = 5.0;  // valid bit clear
  CanFrame out = sentinel_frame();
  CHECK(enc.encode(order, out) == CodecStatus::kNonFinite);
  order.velocity_rad_s[4] = 0.0;
  order.joint_status[3] = 0x40;
  CHECK(enc.encode(order, out) == CodecStatus::kOutOfRange);
  order.joint_status[3] = 0;
  order.torque_Nm[0] = nan;
  order.torque_Nm[2] = 5.0;
  CHECK(enc.encode(order, out) == CodecStatus::kNonFinite);  // joint 0 first
  CHECK(same_frame(out, sentinel_frame()));

  // Decoder: a torque field set while its valid bit is clear is out_of_range,
  // whichever byte; with the bit set any value decodes.
  for (int j = 0; j < kJoints; ++j) {
    for (int byte = 0; byte < 2; ++byte) {
      Decoder d;
      CanFrame g;
      Encoder e;
      REQUIRE(e.encode(JointState{}, g) == CodecStatus::kOk);
      g.data[32 + 2 * j + byte] = 0x80;
      g.data[0] = e2e_crc8(0x180, g.data, 48);
      Message out_m;
      out_m.id = MessageId::kGyro;
      CHECK(d.decode(g, out_m) == CodecStatus::kOutOfRange);
      CHECK(out_m.id == MessageId::kGyro);
      g.data[24 + j] = kJointTorqueValid;
      g.data[0] = e2e_crc8(0x180, g.data, 48);
      REQUIRE(d.decode(g, out_m) == CodecStatus::kOk);
      CHECK(out_m.joint_state.torque_Nm[j] == (byte == 0 ? 128 : -32768) * kTorqueScale_Nm);
    }
  }
}

// PROTOCOL.md: +1 mod 256 per frame *sent* on an ID. A frame the transport
// refused is handed back with not_sent(): its counter value is used again.
TEST_CASE("codec: not_sent takes back the counter of the last frame of its ID, once, and nothing else") {
  Encoder enc;
  CanFrame a;
  CanFrame b;
  CanFrame s;
  REQUIRE(enc.encode(some_command(), a) == CodecStatus::kOk);  // counter 0
  REQUIRE(enc.encode(Sync{1}, s) == CodecStatus::kOk);         // Sync counter 0
  REQUIRE(enc.encode(some_command(), b) == CodecStatus::kOk);  // counter 1
  CHECK_FALSE(enc.not_sent(a));  // not the last JointCommand
  CHECK(enc.not_sent(b));
  CHECK_FALSE(enc.not_sent(b));  // a second time: nothing more to take back
  CanFrame again;
  REQUIRE(enc.encode(some_command(), again) == CodecStatus::kOk);
  CHECK(again.data[1] == 1);     // b's counter, b never went out
  CHECK(same_frame(again, b));
  REQUIRE(enc.encode(Sync{2}, s) == CodecStatus::kOk);
  CHECK(s.data[1] == 1);         // the other IDs' counters untouched
  // the wrap: counter 0 handed back after 255
  Encoder w;
  CanFrame f;
  for (int k = 0; k < 257; ++k) { REQUIRE(w.encode(Sync{0}, f) == CodecStatus::kOk); }
  REQUIRE(f.data[1] == 0);
  CHECK(w.not_sent(f));
  REQUIRE(w.encode(Sync{0}, f) == CodecStatus::kOk);
  CHECK(f.data[1] == 0);
  // not CB-i frames: unknown ID, extended, too short
  CanFrame other = sentinel_frame();
  CHECK_FALSE(w.not_sent(other));
  CanFrame ext = f;
  ext.flags = static_cast<std::uint8_t>(ext.flags | kCanFlagExtended);
  CHECK_FALSE(w.not_sent(ext));
  CanFrame shorty = f;
  shorty.length = 1;
  CHECK_FALSE(w.not_sent(shorty));
  CHECK(w.not_sent(f));
  // a receiver sees the frames that did go out advance by exactly 1
  Encoder tx;
  Decoder rx;
  Message m;
  for (int k = 0; k < 600; ++k) {
    REQUIRE(tx.encode(Sync{static_cast<std::uint32_t>(k)}, f) == CodecStatus::kOk);
    if (k % 5 != 0 && k % 7 != 0) {  // refused by the transport
      REQUIRE(tx.not_sent(f));
      continue;
    }
    REQUIRE(rx.decode(f, m) == CodecStatus::kOk);
  }
  CHECK(rx.counters().frames_lost == 0U);
  CHECK(rx.counters().malformed() == 0U);
}

TEST_CASE("codec: encoder rounds to the nearest raw step and refuses what does not fit") {
  Encoder enc;
  Decoder dec;
  CanFrame f;
  Message m;
  JointCommand c;
  c.desired_position_rad[0] = 1.23456;     // 12345.6 → 12346
  c.desired_position_rad[1] = -1.23454;    // −12345.4 → −12345
  c.desired_position_rad[2] = 3.2767;      // max
  c.desired_position_rad[3] = -3.2768;     // min
  c.desired_position_rad[4] = 3.27674999;  // 32767.4999 → 32767
  c.torque_Nm[0] = 0.005;                  // 0.5 → 1 (half away from zero)
  c.torque_Nm[1] = -0.005;                 // −0.5 → −1
  REQUIRE(enc.encode(c, f) == CodecStatus::kOk);
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK(m.joint_command.desired_position_rad[0] == 12346 * kPositionScale_rad);
  CHECK(m.joint_command.desired_position_rad[1] == -12345 * kPositionScale_rad);
  CHECK(m.joint_command.desired_position_rad[2] == 32767 * kPositionScale_rad);
  CHECK(m.joint_command.desired_position_rad[3] == -32768 * kPositionScale_rad);
  CHECK(m.joint_command.desired_position_rad[4] == 32767 * kPositionScale_rad);
  CHECK(m.joint_command.torque_Nm[0] == 1 * kTorqueScale_Nm);
  CHECK(m.joint_command.torque_Nm[1] == -1 * kTorqueScale_Nm);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Bad {
    double value;
    CodecStatus want;
  };
  const Bad position_cases[] = {{3.276751, CodecStatus::kOutOfRange}, {-3.276851, CodecStatus::kOutOfRange},
                                {4.0, CodecStatus::kOutOfRange},      {-1e300, CodecStatus::kOutOfRange},
                                {nan, CodecStatus::kNonFinite},       {inf, CodecStatus::kNonFinite},
                                {-inf, CodecStatus::kNonFinite}};
  for (const Bad& b : position_cases) {
    for (int field = 0; field < 3; ++field) {
      for (int j = 0; j < kJoints; ++j) {
        JointCommand bad = some_command();
        const double scale = field == 0 ? 1.0 : field == 1 ? 10.0 : 100.0;  // the fields' ranges scale alike
        (field == 0 ? bad.desired_position_rad : field == 1 ? bad.desired_velocity_rad_s : bad.torque_Nm)[j] =
            b.value * scale;
        CanFrame out = sentinel_frame();
        INFO("field " << field << " joint " << j << " value " << b.value);
        CHECK(enc.encode(bad, out) == b.want);
        CHECK(same_frame(out, sentinel_frame()));
      }
    }
  }
  // The counter did not advance on any failure: the next frame follows the last good one.
  REQUIRE(enc.encode(some_command(), f) == CodecStatus::kOk);
  CHECK(f.data[1] == 1);
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK(dec.counters().frames_lost == 0);

  // JointState and Gyro the same way, and their reserved status bits.
  JointState s;
  s.velocity_rad_s[2] = 32.76751;
  CanFrame out = sentinel_frame();
  CHECK(enc.encode(s, out) == CodecStatus::kOutOfRange);
  s.velocity_rad_s[2] = nan;
  CHECK(enc.encode(s, out) == CodecStatus::kNonFinite);
  s.velocity_rad_s[2] = 0.0;
  s.joint_status[4] = 0x40;
  CHECK(enc.encode(s, out) == CodecStatus::kOutOfRange);
  s.joint_status[4] = 0x80;
  CHECK(enc.encode(s, out) == CodecStatus::kOutOfRange);
  s.joint_status[4] = 0x3F;
  CHECK(same_frame(out, sentinel_frame()));
  CHECK(enc.encode(s, out) == CodecStatus::kOk);
  Gyro g;
  g.rate_rad_s[1] = 65.5351;  // 32767.55
  out = sentinel_frame();
  CHECK(enc.encode(g, out) == CodecStatus::kOutOfRange);
  g.rate_rad_s[1] = -65.536;
  CHECK(enc.encode(g, out) == CodecStatus::kOk);
  RobotFault rf;
  rf.flags = 0x08;
  out = sentinel_frame();
  CHECK(enc.encode(rf, out) == CodecStatus::kOutOfRange);
  rf.flags = 0x07;
  rf.joint_mask = 0x20;
  CHECK(enc.encode(rf, out) == CodecStatus::kOutOfRange);
  CHECK(same_frame(out, sentinel_frame()));
  rf.joint_mask = 0x1F;
  CHECK(enc.encode(rf, out) == CodecStatus::kOk);
}

TEST_CASE("codec: every single-bit flip of every frame is a bad CRC, and so is a frame moved to another ID") {
  Encoder enc;
  CanFrame frames[kMessageCount];
  JointState js;
  js.position_rad[1] = 0.3;
  js.joint_status[0] = kJointEnabled | kJointTorqueValid;
  js.torque_Nm[0] = -4.5;
  Gyro g;
  g.rate_rad_s[2] = -1.0;
  REQUIRE(enc.encode(RobotFault{kRobotEstop, 3, 1}, frames[0]) == CodecStatus::kOk);
  REQUIRE(enc.encode(ControllerHeartbeat{true, 2, 0, 77}, frames[1]) == CodecStatus::kOk);
  REQUIRE(enc.encode(Sync{123456}, frames[2]) == CodecStatus::kOk);
  REQUIRE(enc.encode(some_command(), frames[3]) == CodecStatus::kOk);
  REQUIRE(enc.encode(js, frames[4]) == CodecStatus::kOk);
  REQUIRE(enc.encode(g, frames[5]) == CodecStatus::kOk);
  for (const CanFrame& good : frames) {
    Decoder dec;
    int flips = 0;
    for (int bit = 0; bit < 8 * good.length; ++bit) {
      CanFrame f = good;
      f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8)));
      Message m;
      CHECK(dec.decode(f, m) == CodecStatus::kBadCrc);
      ++flips;
    }
    CHECK(rejected(dec, CodecStatus::kBadCrc) == static_cast<std::uint32_t>(flips));
    CHECK(dec.counters().accepted == 0);
    Message m;
    CHECK(dec.decode(good, m) == CodecStatus::kOk);  // the state never moved
  }
  // Same length, other ID: the ID is inside the CRC (the 8-byte frames; the
  // JointState is the only 48-byte one: on another ID it is a wrong length).
  const std::pair<int, int> moves[] = {{0, 1}, {1, 0}, {0, 2}, {1, 2}, {2, 0}};
  for (auto [from, to] : moves) {
    CanFrame f = frames[from];
    f.id = frames[to].id;
    Decoder dec;
    Message m;
    CHECK(dec.decode(f, m) == CodecStatus::kBadCrc);
  }
}

TEST_CASE("codec: counter rules — first accepted, repeat, lost frames, jump and resync, wrap, reset") {
  const MessageId id = MessageId::kJointState;
  SECTION("first frame accepted whatever its counter; +1 ok; repeat rejected") {
    Decoder d;
    feed_all(d, id, {{200, CodecStatus::kOk}, {200, CodecStatus::kRepeated},
                     {201, CodecStatus::kOk}, {201, CodecStatus::kRepeated}});
    CHECK(rejected(d, CodecStatus::kRepeated) == 2U);
    CHECK(d.counters().accepted == 2U);
  }
  SECTION("advance 2 and 3 accepted with the gap counted, wrap 255 → 0") {
    Decoder d;
    feed_all(d, id, {{250, CodecStatus::kOk},
                     {252, CodecStatus::kOk},    // 1 lost
                     {255, CodecStatus::kOk},    // 2 lost
                     {0, CodecStatus::kOk},      // wrap
                     {3, CodecStatus::kOk}});    // 2 lost across the wrap
    CHECK(d.counters().frames_lost == 5U);
    CHECK(d.counters().malformed() == 0U);
  }
  SECTION("advance > 3 rejected; the next frame at rejected + 1 resynchronises") {
    Decoder d;
    feed_all(d, id, {{10, CodecStatus::kOk},
                     {14, CodecStatus::kCounterJump},
                     {15, CodecStatus::kOk},  // resync
                     {16, CodecStatus::kOk},
                     {16, CodecStatus::kRepeated}});
    CHECK(rejected(d, CodecStatus::kCounterJump) == 1U);
    CHECK(d.counters().frames_lost == 0U);
  }
  SECTION("a second jump moves the resync point; a backwards counter is a jump") {
    Decoder d;
    feed_all(d, id, {{10, CodecStatus::kOk},
                     {100, CodecStatus::kCounterJump},
                     {50, CodecStatus::kCounterJump},
                     {101, CodecStatus::kCounterJump},  // resync point moved to 51
                     {9, CodecStatus::kCounterJump},    // backwards (advance 255)
                     {10, CodecStatus::kOk},            // 9 + 1 resyncs (advance 0 from last, but the resync rule wins)
                     {11, CodecStatus::kOk}});
    CHECK(rejected(d, CodecStatus::kCounterJump) == 4U);
  }
  SECTION("while a resync is pending, a frame within +1..+3 of the last accepted one is still accepted") {
    Decoder d;
    feed_all(d, id, {{10, CodecStatus::kOk},
                     {40, CodecStatus::kCounterJump},
                     {11, CodecStatus::kOk},
                     {41, CodecStatus::kCounterJump}});  // resync ended by the accepted frame
  }
  SECTION("IDs are independent; reset_sequence forgets the history but keeps the statistics") {
    Decoder d;
    CHECK(feed(d, MessageId::kSync, 5) == CodecStatus::kOk);
    CHECK(feed(d, MessageId::kGyro, 5) == CodecStatus::kOk);
    CHECK(feed(d, MessageId::kSync, 6) == CodecStatus::kOk);
    CHECK(feed(d, MessageId::kGyro, 6) == CodecStatus::kOk);
    CHECK(feed(d, MessageId::kSync, 6) == CodecStatus::kRepeated);
    d.reset_sequence();
    CHECK(feed(d, MessageId::kSync, 6) == CodecStatus::kOk);
    CHECK(feed(d, MessageId::kGyro, 100) == CodecStatus::kOk);
    CHECK(d.counters().accepted == 6U);
    CHECK(rejected(d, CodecStatus::kRepeated) == 1U);
  }
}

TEST_CASE("codec: a set reserved bit is rejected, leaves out and the state alone") {
  // (byte, mask) of every reserved bit, per PROTOCOL.md.
  struct Reserved {
    MessageId id;
    int byte;
    std::uint8_t mask;
  };
  const Reserved reserved[] = {
      {MessageId::kSync, 6, 0xFF},           {MessageId::kSync, 7, 0xFF},
      {MessageId::kJointState, 24, 0xC0},    {MessageId::kJointState, 25, 0xC0},
      {MessageId::kJointState, 26, 0xC0},    {MessageId::kJointState, 27, 0xC0},
      {MessageId::kJointState, 28, 0xC0},    {MessageId::kJointState, 29, 0xFF},
      {MessageId::kJointState, 30, 0xFF},    {MessageId::kJointState, 31, 0xFF},
      // τ^meas bytes 32–41 with the torque-valid bits clear (the frame's status is 0)
      {MessageId::kJointState, 32, 0xFF},    {MessageId::kJointState, 33, 0xFF},
      {MessageId::kJointState, 34, 0xFF},    {MessageId::kJointState, 35, 0xFF},
      {MessageId::kJointState, 36, 0xFF},    {MessageId::kJointState, 37, 0xFF},
      {MessageId::kJointState, 38, 0xFF},    {MessageId::kJointState, 39, 0xFF},
      {MessageId::kJointState, 40, 0xFF},    {MessageId::kJointState, 41, 0xFF},
      {MessageId::kJointState, 42, 0xFF},    {MessageId::kJointState, 43, 0xFF},
      {MessageId::kJointState, 44, 0xFF},    {MessageId::kJointState, 45, 0xFF},
      {MessageId::kJointState, 46, 0xFF},    {MessageId::kJointState, 47, 0xFF},
      {MessageId::kGyro, 10, 0xFF},          {MessageId::kGyro, 11, 0xFF},
      {MessageId::kControllerHeartbeat, 2, 0xFE}, {MessageId::kControllerHeartbeat, 7, 0xFF},
      {MessageId::kRobotFault, 2, 0xF8},     {MessageId::kRobotFault, 4, 0xE0},
      {MessageId::kRobotFault, 5, 0xFF},     {MessageId::kRobotFault, 6, 0xFF},
      {MessageId::kRobotFault, 7, 0xFF},
  };
  int bits = 0;
  for (const Reserved& r : reserved) {
    for (int b = 0; b < 8; ++b) {
      if ((r.mask & (1U << b)) == 0) { continue; }
      Decoder d;
      Message m;
      REQUIRE(d.decode(frame_with_counter(r.id, 1), m) == CodecStatus::kOk);
      CanFrame f = frame_with_counter(r.id, 2);
      f.data[r.byte] = static_cast<std::uint8_t>(f.data[r.byte] | (1U << b));
      f.data[0] = e2e_crc8(static_cast<std::uint16_t>(f.id), f.data, f.length);
      Message out;
      out.id = MessageId::kGyro;
      out.sync.cycle = 99;
      INFO("id " << static_cast<int>(r.id) << " byte " << r.byte << " bit " << b);
      CHECK(d.decode(f, out) == CodecStatus::kOutOfRange);
      CHECK((out.id == MessageId::kGyro && out.sync.cycle == 99));
      CHECK(d.decode(frame_with_counter(r.id, 2), m) == CodecStatus::kOk);  // counter 2 still next
      CHECK(d.counters().frames_lost == 0U);
      ++bits;
    }
  }
  CHECK(bits == 8 * 2 + 2 * 5 + 8 * 3 + 8 * 10 + 8 * 6 + 8 * 2 + 7 + 8 + 5 + 3 + 8 * 3);
}

TEST_CASE("codec: frame kinds — classic, extended, remote, error, long lengths — are rejected and counted") {
  const CanFrame good = frame_with_counter(MessageId::kSync, 0);
  Decoder d;
  Message m;
  CanFrame f = good;
  f.flags = 0;  // classic CAN on a CB-i ID
  CHECK(d.decode(f, m) == CodecStatus::kUnknownId);
  for (std::uint8_t flag : {kCanFlagExtended, kCanFlagRemote, kCanFlagError}) {
    f = good;
    f.flags = static_cast<std::uint8_t>(f.flags | flag);
    CHECK(d.decode(f, m) == CodecStatus::kUnknownId);
  }
  f = good;
  f.id = 0x80U | 0x800U;  // beyond 11 bits
  CHECK(d.decode(f, m) == CodecStatus::kUnknownId);
  f = good;
  f.id = 0xFFFFFFFFU;
  CHECK(d.decode(f, m) == CodecStatus::kUnknownId);
  for (int len = 65; len < 256; ++len) {
    f = good;
    f.length = static_cast<std::uint8_t>(len);
    CHECK(d.decode(f, m) == CodecStatus::kWrongLength);
  }
  f = good;
  f.flags = kCanFlagFd;  // FD without BRS: accepted (BRS not checked on receive)
  CHECK(d.decode(f, m) == CodecStatus::kOk);
  CHECK(rejected(d, CodecStatus::kUnknownId) == 6U);
  CHECK(rejected(d, CodecStatus::kWrongLength) == 191U);
  CHECK(d.counters().malformed() == 197U);
}

TEST_CASE("codec: all messages round-trip") {
  Encoder enc;
  Decoder dec;
  CanFrame f;
  Message m;
  REQUIRE(enc.encode(Sync{0xDEADBEEFU}, f) == CodecStatus::kOk);
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK((m.id == MessageId::kSync && m.sync.cycle == 0xDEADBEEFU));
  REQUIRE(enc.encode(ControllerHeartbeat{true, 4, 14, 65535}, f) == CodecStatus::kOk);
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK((m.id == MessageId::kControllerHeartbeat && m.heartbeat.enable && m.heartbeat.phase == 4 &&
         m.heartbeat.fault_reason == 14 && m.heartbeat.updates == 65535));
  REQUIRE(enc.encode(RobotFault{kRobotFaultActive | kRobotCommandTimeout, 200, 0x11}, f) == CodecStatus::kOk);
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK((m.robot_fault.flags == 6 && m.robot_fault.fault_code == 200 && m.robot_fault.joint_mask == 0x11));
  JointState s;
  s.cycle = 0xBEEF;
  for (int j = 0; j < kJoints; ++j) {
    s.position_rad[j] = -3.0 + 0.25 * j;
    s.velocity_rad_s[j] = 30.0 - 7.5 * j;
    s.joint_status[j] = static_cast<std::uint8_t>((1U << j) | (j % 2 == 0 ? static_cast<unsigned>(kJointTorqueValid) : 0U));
    s.torque_Nm[j] = j % 2 == 0 ? 100.0 - 60.123 * j : 0.0;
  }
  REQUIRE(enc.encode(s, f) == CodecStatus::kOk);
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK(m.joint_state.cycle == 0xBEEF);
  for (int j = 0; j < kJoints; ++j) {
    CHECK(m.joint_state.position_rad[j] == Approx(s.position_rad[j]).margin(0.5e-4));
    CHECK(m.joint_state.velocity_rad_s[j] == Approx(s.velocity_rad_s[j]).margin(0.5e-3));
    CHECK(m.joint_state.joint_status[j] == s.joint_status[j]);
    CHECK(m.joint_state.torque_Nm[j] == Approx(s.torque_Nm[j]).margin(0.5e-2));
  }
  Gyro g{7, {34.9, -35.0, 0.001}};
  REQUIRE(enc.encode(g, f) == CodecStatus::kOk);
  REQUIRE(dec.decode(f, m) == CodecStatus::kOk);
  CHECK(m.gyro.cycle == 7);
  for (int i = 0; i < 3; ++i) { CHECK(m.gyro.rate_rad_s[i] == Approx(g.rate_rad_s[i]).margin(1e-3)); }
  CHECK(dec.counters().accepted == 5U);
  CHECK(dec.counters().malformed() == 0U);
}
