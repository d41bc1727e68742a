// cbi_codec.cpp — the CB-i frame codec (port/PROTOCOL.md). Portable: no OS
// header, no heap, no exceptions; built for Cortex-M4F too.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "iwpgpe/port/cbi_protocol.hpp"

// Every switch on an enum in this file names each enumerator (-Wswitch-enum), also
// those whose `default:` shares a case so that no edge is left that no
// value can take (the coverage check counts every branch).
#pragma GCC diagnostic push
#pragma GCC diagnostic error "-Wswitch-enum"

namespace iwpgpe::port::cbi {
namespace {

// ---- CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF, no reflection) ----
struct Crc8Table {
  std::uint8_t v[256] = {};
  constexpr Crc8Table() {
    for (unsigned i = 0; i < 256U; ++i) {
      unsigned c = i;
      for (int b = 0; b < 8; ++b) { c = ((c & 0x80U) != 0U ? (c << 1U) ^ 0x1DU : c << 1U) & 0xFFU; }
      v[i] = static_cast<std::uint8_t>(c);
    }
  }
};
constexpr Crc8Table kCrcTable{};

// Raw (before final XOR) update of the register over n bytes.
std::uint8_t crc8_update(std::uint8_t crc, const std::uint8_t* data, std::uint32_t n) noexcept {
  for (std::uint32_t i = 0; i < n; ++i) { crc = kCrcTable.v[static_cast<std::uint8_t>(crc ^ data[i])]; }
  return crc;
}

constexpr std::uint8_t kMaxLength = 48;  // longest CB-i frame (JointState)

// ---- little-endian field access ---------------------------------------------
// Byte offset of element j (≥ 0) of an array of 16-bit fields that starts at
// byte `base`; computed in std::size_t, so no int product is widened into a
// pointer offset.
constexpr std::size_t i16_at(std::size_t base, int j) noexcept { return base + 2U * static_cast<std::size_t>(j); }
void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v & 0xFFU);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) { p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU); }
}
std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(static_cast<unsigned>(p[0]) | (static_cast<unsigned>(p[1]) << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) { v = (v << 8) | p[i]; }
  return v;
}
std::int16_t get_i16(const std::uint8_t* p) noexcept {
  const std::uint16_t u = get_u16(p);
  // Two's complement without implementation-defined narrowing.
  return u < 0x8000U ? static_cast<std::int16_t>(u) : static_cast<std::int16_t>(static_cast<int>(u) - 0x10000);
}

// Physical → raw int16 (round to nearest, halves away from zero). Rejects
// NaN/Inf and a rounded raw outside −32768…32767; writes nothing then.
CodecStatus put_scaled_i16(std::uint8_t* p, double value, double scale) noexcept {
  if (!std::isfinite(value)) { return CodecStatus::kNonFinite; }
  const double r = value / scale;
  // lround(r) is in range iff −32768.5 < r < 32767.5 (halves away from zero).
  if (!(r > -32768.5 && r < 32767.5)) { return CodecStatus::kOutOfRange; }
  const long raw = std::lround(r);
  const auto u = static_cast<std::uint16_t>(raw < 0 ? raw + 0x10000L : raw);
  put_u16(p, u);
  return CodecStatus::kOk;
}

// `n` values of `v` (indexable: an array of doubles) as consecutive scaled
// i16 fields from byte `base`: the one loop behind every vector field of
// the encoders. Returns the first refusal of put_scaled_i16 (the fields
// before it are written; the encoders then drop the buffer), else kOk.
template <class Values>
CodecStatus put_scaled_i16s(std::uint8_t* b, std::size_t base, const Values& v, int n, double scale) noexcept {
  for (int j = 0; j < n; ++j) {
    const CodecStatus s = put_scaled_i16(b + i16_at(base, j), v[j], scale);
    if (s != CodecStatus::kOk) { return s; }
  }
  return CodecStatus::kOk;
}

double get_scaled_i16(const std::uint8_t* p, double scale) noexcept {
  return static_cast<double>(get_i16(p)) * scale;
}

// Common tail of every encode: E2E bytes, then the frame.
void finish(MessageId id, std::uint8_t* buf, std::uint8_t& counter, CanFrame& out) noexcept {
  const std::uint8_t len = message_length(id);
  buf[1] = counter;
  const auto can_id = static_cast<std::uint16_t>(id);
  buf[0] = e2e_crc8(can_id, buf, len);
  out.id = can_id;
  out.length = len;
  out.flags = static_cast<std::uint8_t>(kCanFlagFd | kCanFlagBrs);
  for (std::uint8_t i = 0; i < kCanFdMaxLength; ++i) { out.data[i] = i < len ? buf[i] : std::uint8_t{0}; }
  out.timestamp_ns = 0;
  counter = static_cast<std::uint8_t>(counter + 1U);
}

// cppcheck-suppress constParameter ; the result is a writable reference into counters
std::uint8_t& counter_of(std::uint8_t* counters, MessageId id) noexcept {
  return counters[message_index(id)];
}

void bump(std::uint32_t& c) noexcept {
  if (c != UINT32_MAX) { ++c; }
}

bool all_zero(const std::uint8_t* p, int n) noexcept {
  std::uint8_t acc = 0;
  for (int i = 0; i < n; ++i) { acc = static_cast<std::uint8_t>(acc | p[i]); }
  return acc == 0;
}

// Reserved bytes / bits of each frame (PROTOCOL.md "Frames"): true if clear.
bool reserved_clear(MessageId id, const std::uint8_t* d) noexcept {
  // decode() passes only ids is_message_id() accepted: `default:` shares the
  // last case and adds no edge.
  switch (id) {
    case MessageId::kSync: return all_zero(d + 6, 2);
    case MessageId::kJointCommand: return true;
    case MessageId::kJointState: {
      for (int j = 0; j < kJoints; ++j) {
        if ((d[24 + j] & kJointStatusReserved) != 0) { return false; }
        // No torque measurement: its field is reserved (0).
        if ((d[24 + j] & kJointTorqueValid) == 0 && !all_zero(d + i16_at(32, j), 2)) { return false; }
      }
      return all_zero(d + 29, 3) && all_zero(d + 42, 6);
    }
    case MessageId::kGyro: return all_zero(d + 10, 2);
    case MessageId::kControllerHeartbeat: return (d[2] & 0xFEU) == 0 && d[7] == 0;
    case MessageId::kRobotFault:
    default: return (d[2] & 0xF8U) == 0 && (d[4] & 0xE0U) == 0 && all_zero(d + 5, 3);
  }
}

}  // namespace

std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::uint32_t length) noexcept {
  if (data == nullptr) { length = 0; }
  return static_cast<std::uint8_t>(crc8_update(0xFFU, data, length) ^ 0xFFU);
}

std::uint8_t e2e_crc8(std::uint16_t data_id, const std::uint8_t* data, std::uint8_t length) noexcept {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(data_id & 0xFFU),
                                    static_cast<std::uint8_t>(data_id >> 8)};
  std::uint8_t crc = crc8_update(0xFFU, id_bytes, 2);
  if (data != nullptr && length > 1) { crc = crc8_update(crc, data + 1, static_cast<std::uint32_t>(length - 1U)); }
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

// ---- Encoder ------------------------------------------------------------------

CodecStatus Encoder::encode(const Sync& m, CanFrame& out) noexcept {
  std::uint8_t b[kMaxLength] = {};
  put_u32(b + 2, m.cycle);
  finish(MessageId::kSync, b, counter_of(counters_, MessageId::kSync), out);
  return CodecStatus::kOk;
}

CodecStatus Encoder::encode(const JointCommand& m, CanFrame& out) noexcept {
  std::uint8_t b[kMaxLength] = {};
  CodecStatus fields = put_scaled_i16s(b, 2, m.desired_position_rad, kJoints, kPositionScale_rad);
  if (fields == CodecStatus::kOk) {
    fields = put_scaled_i16s(b, 12, m.desired_velocity_rad_s, kJoints, kVelocityScale_rad_s);
  }
  if (fields == CodecStatus::kOk) { fields = put_scaled_i16s(b, 22, m.torque_Nm, kJoints, kTorqueScale_Nm); }
  if (fields != CodecStatus::kOk) { return fields; }
  finish(MessageId::kJointCommand, b, counter_of(counters_, MessageId::kJointCommand), out);
  return CodecStatus::kOk;
}

CodecStatus Encoder::encode(const JointState& m, CanFrame& out) noexcept {
  std::uint8_t b[kMaxLength] = {};
  put_u16(b + 2, m.cycle);
  CodecStatus fields = put_scaled_i16s(b, 4, m.position_rad, kJoints, kPositionScale_rad);
  if (fields == CodecStatus::kOk) { fields = put_scaled_i16s(b, 14, m.velocity_rad_s, kJoints, kVelocityScale_rad_s); }
  if (fields != CodecStatus::kOk) { return fields; }
  for (int j = 0; j < kJoints; ++j) {
    if ((m.joint_status[j] & kJointStatusReserved) != 0) { return CodecStatus::kOutOfRange; }
    b[24 + j] = m.joint_status[j];
  }
  for (int j = 0; j < kJoints; ++j) {
    if ((m.joint_status[j] & kJointTorqueValid) != 0) {
      const CodecStatus s = put_scaled_i16(b + i16_at(32, j), m.torque_Nm[j], kTorqueScale_Nm);
      if (s != CodecStatus::kOk) { return s; }
    } else if (!std::isfinite(m.torque_Nm[j])) {
      return CodecStatus::kNonFinite;
    } else if (m.torque_Nm[j] != 0.0) {
      return CodecStatus::kOutOfRange;  // no measurement: the field stays 0
    }
  }
  finish(MessageId::kJointState, b, counter_of(counters_, MessageId::kJointState), out);
  return CodecStatus::kOk;
}

CodecStatus Encoder::encode(const Gyro& m, CanFrame& out) noexcept {
  std::uint8_t b[kMaxLength] = {};
  put_u16(b + 2, m.cycle);
  const CodecStatus fields = put_scaled_i16s(b, 4, m.rate_rad_s, 3, kGyroScale_rad_s);
  if (fields != CodecStatus::kOk) { return fields; }
  finish(MessageId::kGyro, b, counter_of(counters_, MessageId::kGyro), out);
  return CodecStatus::kOk;
}

CodecStatus Encoder::encode(const ControllerHeartbeat& m, CanFrame& out) noexcept {
  std::uint8_t b[kMaxLength] = {};
  b[2] = m.enable ? std::uint8_t{1} : std::uint8_t{0};
  b[3] = m.phase;
  b[4] = m.fault_reason;
  put_u16(b + 5, m.updates);
  finish(MessageId::kControllerHeartbeat, b, counter_of(counters_, MessageId::kControllerHeartbeat), out);
  return CodecStatus::kOk;
}

CodecStatus Encoder::encode(const RobotFault& m, CanFrame& out) noexcept {
  if ((m.flags & 0xF8U) != 0 || (m.joint_mask & 0xE0U) != 0) { return CodecStatus::kOutOfRange; }
  std::uint8_t b[kMaxLength] = {};
  b[2] = m.flags;
  b[3] = m.fault_code;
  b[4] = m.joint_mask;
  finish(MessageId::kRobotFault, b, counter_of(counters_, MessageId::kRobotFault), out);
  return CodecStatus::kOk;
}

bool Encoder::not_sent(const CanFrame& frame) noexcept {
  if ((frame.flags & (kCanFlagExtended | kCanFlagRemote | kCanFlagError)) != 0 || !is_message_id(frame.id) ||
      frame.length < 2) {
    return false;
  }
  std::uint8_t& counter = counter_of(counters_, static_cast<MessageId>(frame.id));
  const auto used = static_cast<std::uint8_t>(counter - 1U);
  if (frame.data[1] != used) { return false; }
  counter = used;
  return true;
}

// ---- Decoder ------------------------------------------------------------------

void Decoder::reset_sequence() noexcept {
  for (int i = 0; i < kMessageCount; ++i) {
    seen_[i] = false;
    resync_pending_[i] = false;
    last_counter_[i] = 0;
    rejected_counter_[i] = 0;
  }
}

CodecStatus Decoder::decode(const CanFrame& frame, Message& out) noexcept {
  const auto reject = [this](CodecStatus s) noexcept {
    bump(counters_.rejected[static_cast<int>(s)]);
    return s;
  };
  constexpr std::uint8_t kBadKind = kCanFlagExtended | kCanFlagRemote | kCanFlagError;
  // The dense index, -1 for an id that is not a MessageId (checked before the
  // cast: MessageId is 16 bits wide, frame.id 32).
  const int k = is_message_id(frame.id) ? message_index(static_cast<MessageId>(frame.id)) : -1;
  if ((frame.flags & kBadKind) != 0 || (frame.flags & kCanFlagFd) == 0 || k < 0) {
    return reject(CodecStatus::kUnknownId);
  }
  const auto id = static_cast<MessageId>(frame.id);
  if (frame.length != message_length(id)) { return reject(CodecStatus::kWrongLength); }
  const std::uint8_t* d = frame.data;
  if (d[0] != e2e_crc8(static_cast<std::uint16_t>(frame.id), d, frame.length)) {
    return reject(CodecStatus::kBadCrc);
  }
  if (!reserved_clear(id, d)) { return reject(CodecStatus::kOutOfRange); }

  // E2E sequence (see the class comment).
  const std::uint8_t c = d[1];
  if (seen_[k]) {
    const auto advance = static_cast<std::uint8_t>(c - last_counter_[k]);
    if (advance >= 1 && advance <= kMaxCounterDelta) {
      for (std::uint8_t i = 1; i < advance; ++i) { bump(counters_.frames_lost); }
    } else if (resync_pending_[k] && c == static_cast<std::uint8_t>(rejected_counter_[k] + 1U)) {
      // re-synchronised after a jump
    } else if (advance == 0) {
      return reject(CodecStatus::kRepeated);
    } else {
      rejected_counter_[k] = c;
      resync_pending_[k] = true;
      return reject(CodecStatus::kCounterJump);
    }
  }
  seen_[k] = true;
  resync_pending_[k] = false;
  last_counter_[k] = c;

  out.id = id;
  switch (id) {  // id passed is_message_id(): `default:` shares the last case and adds no edge
    case MessageId::kSync: out.sync.cycle = get_u32(d + 2); break;
    case MessageId::kJointCommand:
      for (int j = 0; j < kJoints; ++j) {
        out.joint_command.desired_position_rad[j] = get_scaled_i16(d + i16_at(2, j), kPositionScale_rad);
        out.joint_command.desired_velocity_rad_s[j] = get_scaled_i16(d + i16_at(12, j), kVelocityScale_rad_s);
        out.joint_command.torque_Nm[j] = get_scaled_i16(d + i16_at(22, j), kTorqueScale_Nm);
      }
      break;
    case MessageId::kJointState:
      out.joint_state.cycle = get_u16(d + 2);
      for (int j = 0; j < kJoints; ++j) {
        out.joint_state.position_rad[j] = get_scaled_i16(d + i16_at(4, j), kPositionScale_rad);
        out.joint_state.velocity_rad_s[j] = get_scaled_i16(d + i16_at(14, j), kVelocityScale_rad_s);
        out.joint_state.joint_status[j] = d[24 + j];
        // Without the valid bit the field is 0 (checked above): 0.0 either way.
        out.joint_state.torque_Nm[j] = get_scaled_i16(d + i16_at(32, j), kTorqueScale_Nm);
      }
      break;
    case MessageId::kGyro:
      out.gyro.cycle = get_u16(d + 2);
      for (int i = 0; i < 3; ++i) { out.gyro.rate_rad_s[i] = get_scaled_i16(d + i16_at(4, i), kGyroScale_rad_s); }
      break;
    case MessageId::kControllerHeartbeat:
      out.heartbeat.enable = (d[2] & 0x01U) != 0;
      out.heartbeat.phase = d[3];
      out.heartbeat.fault_reason = d[4];
      out.heartbeat.updates = get_u16(d + 5);
      break;
    case MessageId::kRobotFault:
    default:
      out.robot_fault.flags = d[2];
      out.robot_fault.fault_code = d[3];
      out.robot_fault.joint_mask = d[4];
      break;
  }
  bump(counters_.accepted);
  return CodecStatus::kOk;
}

}  // namespace iwpgpe::port::cbi

#pragma GCC diagnostic pop
