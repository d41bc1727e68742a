// Tests that kill the mutants of port/src/cbi_codec.cpp that
// tests/mutation/mutate.py found surviving (issue 32, deliverable 3): bytes
// beyond a frame's length, the encoder's reads of its message, the decoder's
// writes into `out`, reset_sequence() for every ID, not_sent() at its
// shortest frame. tests/mutation/REPORT.md lists the mutants; each case
// names the ones it kills.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>

#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;

namespace {

// A valid frame of `id`: counter `counter`, payload zero, CRC over its
// length, and every byte beyond the length set to `beyond`.
CanFrame frame_of(MessageId id, std::uint8_t counter, std::uint8_t beyond) {
  CanFrame f;
  f.id = static_cast<std::uint32_t>(id);
  f.length = message_length(id);
  f.flags = kCanFlagFd | kCanFlagBrs;
  for (int i = f.length; i < kCanFdMaxLength; ++i) { f.data[i] = beyond; }
  f.data[1] = counter;
  f.data[0] = e2e_crc8(static_cast<std::uint16_t>(f.id), f.data, f.length);
  return f;
}

}  // namespace

// Kills cbi_codec.cpp reserved_clear(): the reserved-byte counts of Sync,
// JointState (bytes 42–47), Gyro and RobotFault made one longer (they then
// read the byte after the frame's length).
TEST_CASE("decode: the bytes beyond a frame's length are not part of it, whatever they hold") {
  for (int k = 0; k < kMessageCount; ++k) {
    const MessageId id = message_id_at(k);
    Decoder d;
    Message m;
    INFO("message " << static_cast<unsigned>(id));
    CHECK(d.decode(frame_of(id, 7, 0xFF), m) == CodecStatus::kOk);
    CHECK(m.id == id);
    CHECK(d.decode(frame_of(id, 8, 0x5A), m) == CodecStatus::kOk);
  }
}

// Kills cbi_codec.cpp reset_sequence(): its loop starting at index 1 (the
// first ID, kRobotFault, kept its counter history).
TEST_CASE("decode: reset_sequence forgets the counter history of every ID, the first included") {
  for (int k = 0; k < kMessageCount; ++k) {
    const MessageId id = message_id_at(k);
    Decoder d;
    Message m;
    REQUIRE(d.decode(frame_of(id, 40, 0), m) == CodecStatus::kOk);
    REQUIRE(d.decode(frame_of(id, 40, 0), m) == CodecStatus::kRepeated);
    d.reset_sequence();
    INFO("message " << static_cast<unsigned>(id));
    CHECK(d.decode(frame_of(id, 40, 0), m) == CodecStatus::kOk);  // the first after the reset: any counter
    d.reset_sequence();
    CHECK(d.decode(frame_of(id, 200, 0), m) == CodecStatus::kOk);
  }
}

// Kills cbi_codec.cpp decode(): the Gyro rate loop made `i <= 3` / `i < 4`
// (it wrote a fourth rate past Gyro, over the heartbeat member of `out`).
TEST_CASE("decode: a frame writes out.id and its own member, the other members stay as they were") {
  for (int k = 0; k < kMessageCount; ++k) {
    const MessageId id = message_id_at(k);
    Message m;
    m.sync.cycle = 0xDEADBEEFU;
    m.joint_command.torque_Nm[4] = 12.5;
    m.joint_state.torque_Nm[4] = -7.25;
    m.joint_state.joint_status[4] = 0x21;
    m.gyro.cycle = 0xBEEF;
    m.gyro.rate_rad_s[2] = 3.5;
    m.heartbeat.enable = true;
    m.heartbeat.phase = 3;
    m.heartbeat.fault_reason = 9;
    m.heartbeat.updates = 0xABCD;
    m.robot_fault.flags = 0x05;
    m.robot_fault.fault_code = 0x77;
    m.robot_fault.joint_mask = 0x1F;
    const Message before = m;
    Decoder d;
    INFO("message " << static_cast<unsigned>(id));
    REQUIRE(d.decode(frame_of(id, 1, 0), m) == CodecStatus::kOk);
    if (id != MessageId::kSync) { CHECK(m.sync.cycle == before.sync.cycle); }
    if (id != MessageId::kJointCommand) { CHECK(m.joint_command.torque_Nm[4] == before.joint_command.torque_Nm[4]); }
    if (id != MessageId::kJointState) {
      CHECK(m.joint_state.torque_Nm[4] == before.joint_state.torque_Nm[4]);
      CHECK(m.joint_state.joint_status[4] == before.joint_state.joint_status[4]);
    }
    if (id != MessageId::kGyro) {
      CHECK(m.gyro.cycle == before.gyro.cycle);
      CHECK(m.gyro.rate_rad_s[2] == before.gyro.rate_rad_s[2]);
    }
    if (id != MessageId::kControllerHeartbeat) {
      CHECK(m.heartbeat.enable == before.heartbeat.enable);
      CHECK(m.heartbeat.phase == before.heartbeat.phase);
      CHECK(m.heartbeat.fault_reason == before.heartbeat.fault_reason);
      CHECK(m.heartbeat.updates == before.heartbeat.updates);
    }
    if (id != MessageId::kRobotFault) {
      CHECK(m.robot_fault.flags == before.robot_fault.flags);
      CHECK(m.robot_fault.fault_code == before.robot_fault.fault_code);
      CHECK(m.robot_fault.joint_mask == before.robot_fault.joint_mask);
    }
  }
}

// Kills cbi_codec.cpp Encoder::encode(JointState): its status loop made
// `j <= kJoints` (it read the byte after joint_status[4] — padding — as a
// sixth status and wrote it into reserved byte 29).
TEST_CASE("encode: a JointState is read field by field, whatever the bytes between its fields hold") {
  JointState s;
  std::memset(static_cast<void*>(&s), 0xFF, sizeof s);  // the padding too
  s.cycle = 77;
  for (int j = 0; j < kJoints; ++j) {
    s.position_rad[j] = 0.1 * j;
    s.velocity_rad_s[j] = -0.2 * j;
    s.joint_status[j] = kJointTorqueValid;
    s.torque_Nm[j] = 1.5 * j;
  }
  Encoder e;
  CanFrame f;
  REQUIRE(e.encode(s, f) == CodecStatus::kOk);
  for (int i = 29; i < 32; ++i) { CHECK(f.data[i] == 0); }  // reserved
  Decoder d;
  Message m;
  REQUIRE(d.decode(f, m) == CodecStatus::kOk);
  CHECK(m.joint_state.cycle == 77);
  for (int j = 0; j < kJoints; ++j) {
    CHECK(m.joint_state.joint_status[j] == kJointTorqueValid);
    CHECK(m.joint_state.torque_Nm[j] == Approx(1.5 * j).margin(0.005));
  }
}

// Kills cbi_codec.cpp finish(): the encoded frame's timestamp made 1 (a frame
// to send carries 0: can_frame.hpp).
TEST_CASE("encode: every encoded frame has timestamp 0, whatever the frame held") {
  Encoder e;
  CanFrame f;
  f.timestamp_ns = 123456789;
  REQUIRE(e.encode(Sync{}, f) == CodecStatus::kOk);
  CHECK(f.timestamp_ns == 0);
  f.timestamp_ns = -5;
  REQUIRE(e.encode(JointState{}, f) == CodecStatus::kOk);
  CHECK(f.timestamp_ns == 0);
}

// Kills cbi_codec.cpp Encoder::not_sent(): its shortest frame made 3 bytes
// (`length < 2` made `<= 2` or `< 3`): a frame that still holds its counter
// byte is judged by it.
TEST_CASE("not_sent: a frame of two bytes, counter byte included, is judged by its counter") {
  Encoder e;
  CanFrame f;
  REQUIRE(e.encode(Sync{}, f) == CodecStatus::kOk);
  CanFrame cut = f;
  cut.length = 2;
  CHECK(e.not_sent(cut));  // the counter taken back
  CanFrame again;
  REQUIRE(e.encode(Sync{}, again) == CodecStatus::kOk);
  CHECK(again.data[1] == f.data[1]);
  cut.length = 1;  // no counter byte: nothing to judge by
  CHECK_FALSE(e.not_sent(cut));
}
