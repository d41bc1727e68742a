// fuzz_cbi_decode — the CB-i CAN codec (port/PROTOCOL.md) under arbitrary
// frames and frame sequences, checked against an independent model of the
// protocol written from PROTOCOL.md (not from the codec):
//  - every decode returns the status the receiver rule prescribes (checks
//    in the order kind/ID, length, CRC, reserved bits, counter; the per-ID
//    counter state with its loss, repeat, jump and re-synchronisation rules);
//  - every rejection is counted under its reason, nothing else is counted,
//    frames_lost grows by exactly the gap, malformed() is the sum;
//  - a rejected frame leaves the output message untouched; an accepted one
//    writes its id and its member only, with every decoded value equal to
//    the raw field (little-endian, two's complement, PROTOCOL.md offsets) ×
//    scale, so inside the field's range, and reserved bits clear (a
//    JointState torque is 0 where its joint's torque-valid bit is clear);
//  - an accepted frame re-encodes to the same bytes (round trip);
//  - the encoder refuses exactly the values the rules say (NaN/Inf, a
//    rounded raw outside int16, reserved bits, a JointState torque other
//    than 0 without its valid bit), leaves `out` and the counter
//    alone then, and an accepted message decodes back within half a step.
// Input format: cbi_decode_format.hpp.
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "cbi_decode_format.hpp"
#include "fuzz_support.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"

namespace {

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;
namespace fmt = iwpgpe::fuzz::cbi_format;
using iwpgpe::fuzz::Reader;

constexpr int kCount = kMessageCount;

// ---- the model, from PROTOCOL.md ------------------------------------------------

// Bitwise CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF), independent of
// the codec's table.
std::uint8_t ref_crc8(const std::uint8_t* bytes, std::size_t n, std::uint8_t crc = 0xFFU) {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ bytes[i]);
    for (int b = 0; b < 8; ++b) {
      const unsigned c = crc;
      crc = static_cast<std::uint8_t>((c & 0x80U) != 0U ? (c << 1U) ^ 0x1DU : c << 1U);
    }
  }
  return crc;
}

std::uint8_t ref_e2e(std::uint32_t id, const std::uint8_t* d, std::uint8_t length) {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(id & 0xFFU), static_cast<std::uint8_t>((id >> 8U) & 0xFFU)};
  std::uint8_t crc = ref_crc8(id_bytes, 2);
  if (length > 1) { crc = ref_crc8(d + 1, static_cast<std::size_t>(length - 1U), crc); }
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

struct Spec {
  std::uint32_t id;
  std::uint8_t length;
};
constexpr Spec kSpecs[kCount] = {{0x010, 8}, {0x020, 8}, {0x080, 8}, {0x100, 32}, {0x180, 48}, {0x190, 12}};
constexpr std::uint8_t kTorqueValidBit = 0x20;  // JointState status bit 5

int spec_index(std::uint32_t id) {
  for (int k = 0; k < kCount; ++k) {
    if (kSpecs[k].id == id) { return k; }
  }
  return -1;
}

bool zero(const std::uint8_t* d, int from, int to) {
  for (int i = from; i < to; ++i) {
    if (d[i] != 0) { return false; }
  }
  return true;
}

// PROTOCOL.md "Frames": reserved bytes and bits must be 0.
bool ref_reserved_clear(int k, const std::uint8_t* d) {
  switch (k) {
    case 0: return (d[2] & 0xF8U) == 0 && (d[4] & 0xE0U) == 0 && zero(d, 5, 8);  // RobotFault
    case 1: return (d[2] & 0xFEU) == 0 && d[7] == 0;                            // ControllerHeartbeat
    case 2: return zero(d, 6, 8);                                               // Sync
    case 3: return true;                                                        // JointCommand
    case 4:                                                                     // JointState
      for (int j = 0; j < 5; ++j) {
        if ((d[24 + j] & 0xC0U) != 0) { return false; }
        // bytes 32 + 2j, 33 + 2j: τ^meas, reserved (0) without the valid bit
        if ((d[24 + j] & kTorqueValidBit) == 0 && !zero(d, 32 + 2 * j, 34 + 2 * j)) { return false; }
      }
      return zero(d, 29, 32) && zero(d, 42, 48);
    case 5: return zero(d, 10, 12);  // Gyro
    default: return false;
  }
}

struct Expectation {
  CodecStatus status = CodecStatus::kOk;
  std::uint32_t lost = 0;  // frames_lost increment
};

// The receiver rule, per ID.
struct RxModel {
  bool seen[kCount] = {};
  std::uint8_t last[kCount] = {};
  bool resync[kCount] = {};
  std::uint8_t rejected[kCount] = {};

  Expectation expect(const CanFrame& f) {
    Expectation e;
    const int k = spec_index(f.id);
    constexpr std::uint8_t kBad = kCanFlagExtended | kCanFlagRemote | kCanFlagError;
    if ((f.flags & kBad) != 0 || (f.flags & kCanFlagFd) == 0 || k < 0) {
      e.status = CodecStatus::kUnknownId;
      return e;
    }
    if (f.length != kSpecs[k].length) {
      e.status = CodecStatus::kWrongLength;
      return e;
    }
    if (f.data[0] != ref_e2e(f.id, f.data, f.length)) {
      e.status = CodecStatus::kBadCrc;
      return e;
    }
    if (!ref_reserved_clear(k, f.data)) {
      e.status = CodecStatus::kOutOfRange;
      return e;
    }
    const std::uint8_t c = f.data[1];
    if (seen[k]) {
      const unsigned advance = (256U + c - last[k]) % 256U;
      if (advance >= 1U && advance <= 3U) {
        e.lost = advance - 1U;
      } else if (resync[k] && c == static_cast<std::uint8_t>(rejected[k] + 1U)) {
        // re-synchronised
      } else if (advance == 0U) {
        e.status = CodecStatus::kRepeated;
        return e;
      } else {
        rejected[k] = c;
        resync[k] = true;
        e.status = CodecStatus::kCounterJump;
        return e;
      }
    }
    seen[k] = true;
    resync[k] = false;
    last[k] = c;
    return e;
  }

  void reset() {
    for (int k = 0; k < kCount; ++k) {
      seen[k] = false;
      resync[k] = false;
    }
  }
};

// ---- field access, independent of the codec -------------------------------------

int raw_i16(const std::uint8_t* p) {
  const int u = p[0] | (p[1] << 8);
  return u >= 0x8000 ? u - 0x10000 : u;
}
unsigned raw_u16(const std::uint8_t* p) { return static_cast<unsigned>(p[0] | (p[1] << 8)); }
std::uint32_t raw_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}

// The decoded value of an i16 field: raw × scale exactly, hence inside
// [−32768, 32767] × scale.
bool field_is(double decoded, const std::uint8_t* p, double scale) {
  const double expected = static_cast<double>(raw_i16(p)) * scale;
  return decoded == expected && std::fabs(decoded) <= 32768.0 * scale;
}

// ---- message comparison ----------------------------------------------------------

bool same(const double* a, const double* b, int n) {
  for (int i = 0; i < n; ++i) {
    // Bitwise: the pattern is finite, so == would do, but NaN-safe anyway.
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) { return false; }
  }
  return true;
}
bool same(const Sync& a, const Sync& b) { return a.cycle == b.cycle; }
bool same(const JointCommand& a, const JointCommand& b) {
  return same(a.desired_position_rad, b.desired_position_rad, kJoints) &&
         same(a.desired_velocity_rad_s, b.desired_velocity_rad_s, kJoints) && same(a.torque_Nm, b.torque_Nm, kJoints);
}
bool same(const JointState& a, const JointState& b) {
  return a.cycle == b.cycle && same(a.position_rad, b.position_rad, kJoints) &&
         same(a.velocity_rad_s, b.velocity_rad_s, kJoints) && same(a.torque_Nm, b.torque_Nm, kJoints) &&
         std::memcmp(a.joint_status, b.joint_status, sizeof a.joint_status) == 0;
}
bool same(const Gyro& a, const Gyro& b) { return a.cycle == b.cycle && same(a.rate_rad_s, b.rate_rad_s, 3); }
bool same(const ControllerHeartbeat& a, const ControllerHeartbeat& b) {
  return a.enable == b.enable && a.phase == b.phase && a.fault_reason == b.fault_reason && a.updates == b.updates;
}
bool same(const RobotFault& a, const RobotFault& b) {
  return a.flags == b.flags && a.fault_code == b.fault_code && a.joint_mask == b.joint_mask;
}

/// A message filled with a recognisable pattern, so that "untouched" is visible.
Message pattern_message() {
  Message m;
  m.id = MessageId::kGyro;
  m.sync.cycle = 0xA5A5A5A5U;
  for (int j = 0; j < kJoints; ++j) {
    m.joint_command.desired_position_rad[j] = 1001.0 + j;
    m.joint_command.desired_velocity_rad_s[j] = 1002.0 + j;
    m.joint_command.torque_Nm[j] = 1003.0 + j;
    m.joint_state.position_rad[j] = 1004.0 + j;
    m.joint_state.velocity_rad_s[j] = 1005.0 + j;
    m.joint_state.joint_status[j] = 0xFF;
    m.joint_state.torque_Nm[j] = 1007.0 + j;
  }
  m.joint_state.cycle = 0xBEEF;
  m.gyro.cycle = 0xCAFE;
  for (int i = 0; i < 3; ++i) { m.gyro.rate_rad_s[i] = 1006.0 + i; }
  m.heartbeat.enable = true;
  m.heartbeat.phase = 0xEE;
  m.heartbeat.fault_reason = 0xDD;
  m.heartbeat.updates = 0xCCCC;
  m.robot_fault.flags = 0xFF;
  m.robot_fault.fault_code = 0xBB;
  m.robot_fault.joint_mask = 0xFF;
  return m;
}

/// True if every member of a and b but `except` (a dense index; -1: none) is equal.
bool same_except(const Message& a, const Message& b, int except) {
  return (except == 2 || same(a.sync, b.sync)) && (except == 3 || same(a.joint_command, b.joint_command)) &&
         (except == 4 || same(a.joint_state, b.joint_state)) && (except == 5 || same(a.gyro, b.gyro)) &&
         (except == 1 || same(a.heartbeat, b.heartbeat)) && (except == 0 || same(a.robot_fault, b.robot_fault));
}

bool same_frame(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.length == b.length && a.flags == b.flags && a.timestamp_ns == b.timestamp_ns &&
         std::memcmp(a.data, b.data, sizeof a.data) == 0;
}

// ---- decoded content against the frame bytes -------------------------------------

void check_decoded(int k, const CanFrame& f, const Message& m) {
  const std::uint8_t* d = f.data;
  switch (k) {
    case 0:
      IWPGPE_FUZZ_CHECK(m.robot_fault.flags == d[2] && (m.robot_fault.flags & 0xF8U) == 0);
      IWPGPE_FUZZ_CHECK(m.robot_fault.fault_code == d[3]);
      IWPGPE_FUZZ_CHECK(m.robot_fault.joint_mask == d[4] && (m.robot_fault.joint_mask & 0xE0U) == 0);
      break;
    case 1:
      IWPGPE_FUZZ_CHECK(m.heartbeat.enable == ((d[2] & 1U) != 0));
      IWPGPE_FUZZ_CHECK(m.heartbeat.phase == d[3] && m.heartbeat.fault_reason == d[4]);
      IWPGPE_FUZZ_CHECK(m.heartbeat.updates == raw_u16(d + 5));
      break;
    case 2: IWPGPE_FUZZ_CHECK(m.sync.cycle == raw_u32(d + 2)); break;
    case 3:
      for (int j = 0; j < kJoints; ++j) {
        IWPGPE_FUZZ_CHECK(field_is(m.joint_command.desired_position_rad[j], d + 2 + 2 * j, kPositionScale_rad));
        IWPGPE_FUZZ_CHECK(field_is(m.joint_command.desired_velocity_rad_s[j], d + 12 + 2 * j, kVelocityScale_rad_s));
        IWPGPE_FUZZ_CHECK(field_is(m.joint_command.torque_Nm[j], d + 22 + 2 * j, kTorqueScale_Nm));
      }
      break;
    case 4:
      IWPGPE_FUZZ_CHECK(m.joint_state.cycle == raw_u16(d + 2));
      for (int j = 0; j < kJoints; ++j) {
        IWPGPE_FUZZ_CHECK(field_is(m.joint_state.position_rad[j], d + 4 + 2 * j, kPositionScale_rad));
        IWPGPE_FUZZ_CHECK(field_is(m.joint_state.velocity_rad_s[j], d + 14 + 2 * j, kVelocityScale_rad_s));
        IWPGPE_FUZZ_CHECK(m.joint_state.joint_status[j] == d[24 + j] && (m.joint_state.joint_status[j] & 0xC0U) == 0);
        if ((d[24 + j] & kTorqueValidBit) != 0) {
          IWPGPE_FUZZ_CHECK(field_is(m.joint_state.torque_Nm[j], d + 32 + 2 * j, kTorqueScale_Nm));
        } else {
          IWPGPE_FUZZ_CHECK(m.joint_state.torque_Nm[j] == 0.0 && raw_i16(d + 32 + 2 * j) == 0);
        }
      }
      break;
    case 5:
      IWPGPE_FUZZ_CHECK(m.gyro.cycle == raw_u16(d + 2));
      for (int i = 0; i < 3; ++i) { IWPGPE_FUZZ_CHECK(field_is(m.gyro.rate_rad_s[i], d + 4 + 2 * i, kGyroScale_rad_s)); }
      break;
    default: IWPGPE_FUZZ_CHECK(false);
  }
}

/// Encodes member k of m with a fresh encoder.
CodecStatus encode_member(int k, const Message& m, CanFrame& out) {
  Encoder enc;
  switch (k) {
    case 0: return enc.encode(m.robot_fault, out);
    case 1: return enc.encode(m.heartbeat, out);
    case 2: return enc.encode(m.sync, out);
    case 3: return enc.encode(m.joint_command, out);
    case 4: return enc.encode(m.joint_state, out);
    case 5: return enc.encode(m.gyro, out);
    default: return CodecStatus::kUnknownId;
  }
}

// ---- the decoder under test -----------------------------------------------------

struct DecodeHarness {
  Decoder decoder;
  RxModel model;
  Message out = pattern_message();
  std::uint8_t auto_counter[kCount] = {};

  void frame(std::uint8_t op, Reader& r) {
    CanFrame f;
    const std::uint8_t sel = r.u8();
    const unsigned id_sel = sel & 7U;
    if (id_sel == fmt::kSelRawId16) {
      f.id = r.u16();
    } else if (id_sel == fmt::kSelRawId32) {
      f.id = r.u32();
    } else {
      f.id = kSpecs[id_sel].id;
    }
    const int k = spec_index(f.id);
    f.flags = (sel & fmt::kSelRawFlags) != 0 ? r.u8() : static_cast<std::uint8_t>(kCanFlagFd | kCanFlagBrs);
    f.length = (sel & fmt::kSelRawLength) != 0 ? r.u8() : (k >= 0 ? kSpecs[k].length : std::uint8_t{8});
    const std::size_t n = f.length < kCanFdMaxLength ? f.length : kCanFdMaxLength;
    r.bytes(f.data, n);
    f.timestamp_ns = static_cast<std::int64_t>(op) * 1000;
    if ((sel & fmt::kSelAutoCounter) != 0 && k >= 0 && n >= 2) {
      auto_counter[k] = static_cast<std::uint8_t>(auto_counter[k] + (op >> 2U));
      f.data[1] = auto_counter[k];
    }
    if ((sel & fmt::kSelAutoCrc) != 0 && n >= 1) {
      f.data[0] = ref_e2e(f.id, f.data, static_cast<std::uint8_t>(n));
    }
    decode(f);
  }

  void decode(const CanFrame& f) {
    const CanFrame frame_before = f;
    const Message before = out;
    const DecoderCounters c0 = decoder.counters();
    const Expectation e = model.expect(f);
    const CodecStatus s = decoder.decode(f, out);
    const DecoderCounters& c1 = decoder.counters();
    IWPGPE_FUZZ_CHECK(same_frame(f, frame_before));
    IWPGPE_FUZZ_CHECK(s == e.status);
    // Counting: exactly one counter moves, by one; frames_lost only on kOk.
    const int si = static_cast<int>(s);
    IWPGPE_FUZZ_CHECK(si >= 0 && si < kCodecStatusCount);
    IWPGPE_FUZZ_CHECK(c1.accepted == c0.accepted + (s == CodecStatus::kOk ? 1U : 0U));
    for (int i = 1; i < kCodecStatusCount; ++i) {
      IWPGPE_FUZZ_CHECK(c1.rejected[i] == c0.rejected[i] + (i == si ? 1U : 0U));
    }
    IWPGPE_FUZZ_CHECK(c1.rejected[0] == 0U);
    IWPGPE_FUZZ_CHECK(c1.frames_lost == c0.frames_lost + e.lost);
    std::uint64_t sum = 0;
    for (int i = 1; i < kCodecStatusCount; ++i) { sum += c1.rejected[i]; }
    IWPGPE_FUZZ_CHECK(c1.malformed() == (sum > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(sum)));
    IWPGPE_FUZZ_CHECK(std::strcmp(codec_status_name(s), "unknown") != 0);

    if (s != CodecStatus::kOk) {
      IWPGPE_FUZZ_CHECK(out.id == before.id && same_except(out, before, -1));
      return;
    }
    const int k = spec_index(f.id);
    IWPGPE_FUZZ_CHECK(k >= 0 && message_index(out.id) == k && static_cast<std::uint32_t>(out.id) == f.id);
    IWPGPE_FUZZ_CHECK(same_except(out, before, k));
    check_decoded(k, f, out);

    // Round trip: the decoded message re-encodes to the frame's bytes (the
    // counter byte is the sender's, so it is copied and the CRC recomputed).
    CanFrame re;
    IWPGPE_FUZZ_CHECK(encode_member(k, out, re) == CodecStatus::kOk);
    IWPGPE_FUZZ_CHECK(re.id == f.id && re.length == f.length && (re.flags & kCanFlagFd) != 0);
    IWPGPE_FUZZ_CHECK(re.data[1] == 0);  // a fresh encoder's first counter
    re.data[1] = f.data[1];
    re.data[0] = e2e_crc8(static_cast<std::uint16_t>(re.id), re.data, re.length);
    IWPGPE_FUZZ_CHECK(std::memcmp(re.data, f.data, f.length) == 0);
    IWPGPE_FUZZ_CHECK(e2e_crc8(static_cast<std::uint16_t>(f.id), f.data, f.length) == ref_e2e(f.id, f.data, f.length));
  }

  void reset() {
    const DecoderCounters c0 = decoder.counters();
    decoder.reset_sequence();
    model.reset();
    const DecoderCounters& c1 = decoder.counters();
    IWPGPE_FUZZ_CHECK(c1.accepted == c0.accepted && c1.frames_lost == c0.frames_lost &&
                      std::memcmp(c1.rejected, c0.rejected, sizeof c0.rejected) == 0);
  }
};

// ---- the encoder ------------------------------------------------------------------

double special_value(std::uint8_t i, double scale) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double table[] = {
      std::numeric_limits<double>::quiet_NaN(), kInf, -kInf, DBL_MAX, -DBL_MAX, 0.0, -0.0, DBL_MIN, -DBL_MIN, 4.9e-324,
      32767 * scale, -32768 * scale, 32767.5 * scale, -32768.5 * scale,
      std::nextafter(32767.5 * scale, 0.0), std::nextafter(-32768.5 * scale, 0.0),
      std::nextafter(32767 * scale, DBL_MAX), std::nextafter(-32768 * scale, -DBL_MAX),
      0.5 * scale, -0.5 * scale, 1.5 * scale, -1.5 * scale, 2.5 * scale, 32768 * scale, -32769 * scale,
      kMaxRaw * scale, -kMaxRaw * scale, 1e300, -1e300,
  };
  constexpr std::size_t n = sizeof table / sizeof table[0];
  return table[i % n];
}

double read_value(Reader& r, unsigned mode, double scale) {
  switch (mode) {
    case fmt::kModeRawDouble: return r.f64_bits();
    case fmt::kModeRawInt16: {
      const int u = r.u16();
      return static_cast<double>(u >= 0x8000 ? u - 0x10000 : u) * scale;
    }
    case fmt::kModeFraction: return static_cast<double>(r.i32()) / 65536.0 * scale;
    default: return special_value(r.u8(), scale);
  }
}

/// What encoding `value` must give: kOk, kNonFinite or kOutOfRange (the
/// nearest raw step, halves away from zero, outside int16).
CodecStatus value_status(double value, double scale) {
  if (!std::isfinite(value)) { return CodecStatus::kNonFinite; }
  const double raw = std::round(value / scale);
  return (raw >= -32768.0 && raw <= 32767.0) ? CodecStatus::kOk : CodecStatus::kOutOfRange;
}

void first_failure(CodecStatus& acc, CodecStatus s) {
  if (acc == CodecStatus::kOk) { acc = s; }
}

/// Fills `values` from the input (read_value, in order) and folds what
/// encoding each must give into `expect`.
template <std::size_t N>
void read_values(Reader& r, unsigned mode, double scale, double (&values)[N], CodecStatus& expect) {
  for (double& v : values) {
    v = read_value(r, mode, scale);
    first_failure(expect, value_status(v, scale));
  }
}

bool within_half_step(double decoded, double value, double scale) {
  return std::fabs(decoded - value) <= 0.5 * scale * (1 + 1e-9);
}

struct EncodeHarness {
  Encoder encoder;
  Decoder loopback;  // sees every frame the encoder produced, in order
  std::uint8_t expected_counter[kCount] = {};

  void encode(std::uint8_t op, Reader& r) {
    const unsigned mode = (op >> 2U) & 3U;
    const int k = r.u8() % kCount;
    Message m;
    CodecStatus expect = CodecStatus::kOk;
    CanFrame out;
    out.id = 0x7FF;
    out.length = 0xAA;
    out.flags = 0x55;
    std::memset(out.data, 0x5A, sizeof out.data);
    out.timestamp_ns = -1;
    const CanFrame untouched = out;
    CodecStatus s = CodecStatus::kOk;
    switch (k) {
      case 0:
        m.robot_fault.flags = r.u8();
        m.robot_fault.fault_code = r.u8();
        m.robot_fault.joint_mask = r.u8();
        if ((m.robot_fault.flags & 0xF8U) != 0 || (m.robot_fault.joint_mask & 0xE0U) != 0) {
          expect = CodecStatus::kOutOfRange;
        }
        s = encoder.encode(m.robot_fault, out);
        break;
      case 1:
        m.heartbeat.enable = (r.u8() & 1U) != 0;
        m.heartbeat.phase = r.u8();
        m.heartbeat.fault_reason = r.u8();
        m.heartbeat.updates = r.u16();
        s = encoder.encode(m.heartbeat, out);
        break;
      case 2:
        m.sync.cycle = r.u32();
        s = encoder.encode(m.sync, out);
        break;
      case 3:
        read_values(r, mode, kPositionScale_rad, m.joint_command.desired_position_rad, expect);
        read_values(r, mode, kVelocityScale_rad_s, m.joint_command.desired_velocity_rad_s, expect);
        read_values(r, mode, kTorqueScale_Nm, m.joint_command.torque_Nm, expect);
        s = encoder.encode(m.joint_command, out);
        break;
      case 4:
        m.joint_state.cycle = r.u16();
        read_values(r, mode, kPositionScale_rad, m.joint_state.position_rad, expect);
        read_values(r, mode, kVelocityScale_rad_s, m.joint_state.velocity_rad_s, expect);
        for (int j = 0; j < kJoints; ++j) {
          m.joint_state.joint_status[j] = r.u8();
          if ((m.joint_state.joint_status[j] & 0xC0U) != 0) { first_failure(expect, CodecStatus::kOutOfRange); }
        }
        for (int j = 0; j < kJoints; ++j) {
          m.joint_state.torque_Nm[j] = read_value(r, mode, kTorqueScale_Nm);
          const double v = m.joint_state.torque_Nm[j];
          if ((m.joint_state.joint_status[j] & kTorqueValidBit) != 0) {
            first_failure(expect, value_status(v, kTorqueScale_Nm));
          } else if (!std::isfinite(v)) {
            first_failure(expect, CodecStatus::kNonFinite);
          } else if (v != 0.0) {
            first_failure(expect, CodecStatus::kOutOfRange);  // no measurement: exactly 0
          }
        }
        s = encoder.encode(m.joint_state, out);
        break;
      default:
        m.gyro.cycle = r.u16();
        read_values(r, mode, kGyroScale_rad_s, m.gyro.rate_rad_s, expect);
        s = encoder.encode(m.gyro, out);
        break;
    }
    IWPGPE_FUZZ_CHECK(s == expect);
    if (s != CodecStatus::kOk) {
      IWPGPE_FUZZ_CHECK(same_frame(out, untouched));
      return;
    }
    // The frame: the message's ID and length, FD + BRS, its counter, a valid
    // CRC, zero padding, reserved bits clear.
    IWPGPE_FUZZ_CHECK(out.id == kSpecs[k].id && out.length == kSpecs[k].length);
    IWPGPE_FUZZ_CHECK(out.flags == (kCanFlagFd | kCanFlagBrs) && out.timestamp_ns == 0);
    IWPGPE_FUZZ_CHECK(out.data[1] == expected_counter[k]);
    expected_counter[k] = static_cast<std::uint8_t>(expected_counter[k] + 1U);
    IWPGPE_FUZZ_CHECK(out.data[0] == ref_e2e(out.id, out.data, out.length));
    IWPGPE_FUZZ_CHECK(zero(out.data, out.length, kCanFdMaxLength));
    IWPGPE_FUZZ_CHECK(ref_reserved_clear(k, out.data));

    Message back = pattern_message();
    IWPGPE_FUZZ_CHECK(loopback.decode(out, back) == CodecStatus::kOk);
    check_decoded(k, out, back);
    switch (k) {
      case 0: IWPGPE_FUZZ_CHECK(same(back.robot_fault, m.robot_fault)); break;
      case 1: IWPGPE_FUZZ_CHECK(same(back.heartbeat, m.heartbeat)); break;
      case 2: IWPGPE_FUZZ_CHECK(same(back.sync, m.sync)); break;
      case 3:
        for (int j = 0; j < kJoints; ++j) {
          IWPGPE_FUZZ_CHECK(within_half_step(back.joint_command.desired_position_rad[j],
                                             m.joint_command.desired_position_rad[j], kPositionScale_rad));
          IWPGPE_FUZZ_CHECK(within_half_step(back.joint_command.desired_velocity_rad_s[j],
                                             m.joint_command.desired_velocity_rad_s[j], kVelocityScale_rad_s));
          IWPGPE_FUZZ_CHECK(within_half_step(back.joint_command.torque_Nm[j], m.joint_command.torque_Nm[j],
                                             kTorqueScale_Nm));
        }
        break;
      case 4:
        IWPGPE_FUZZ_CHECK(back.joint_state.cycle == m.joint_state.cycle);
        for (int j = 0; j < kJoints; ++j) {
          IWPGPE_FUZZ_CHECK(within_half_step(back.joint_state.position_rad[j], m.joint_state.position_rad[j],
                                             kPositionScale_rad));
          IWPGPE_FUZZ_CHECK(within_half_step(back.joint_state.velocity_rad_s[j], m.joint_state.velocity_rad_s[j],
                                             kVelocityScale_rad_s));
          IWPGPE_FUZZ_CHECK(back.joint_state.joint_status[j] == m.joint_state.joint_status[j]);
          IWPGPE_FUZZ_CHECK(within_half_step(back.joint_state.torque_Nm[j], m.joint_state.torque_Nm[j], kTorqueScale_Nm));
        }
        break;
      default:
        IWPGPE_FUZZ_CHECK(back.gyro.cycle == m.gyro.cycle);
        for (int i = 0; i < 3; ++i) {
          IWPGPE_FUZZ_CHECK(within_half_step(back.gyro.rate_rad_s[i], m.gyro.rate_rad_s[i], kGyroScale_rad_s));
        }
        break;
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader r(data, size);
  DecodeHarness dec;
  EncodeHarness enc;
  // The CRC functions agree with the bitwise reference on the raw input too
  // (byte 0 of the input taken as a data ID's low byte, the rest as data).
  {
    const std::size_t n = size < 64 ? size : 64;
    IWPGPE_FUZZ_CHECK(crc8_sae_j1850(data, static_cast<std::uint32_t>(n)) ==
                      static_cast<std::uint8_t>(ref_crc8(data, n) ^ 0xFFU));
    IWPGPE_FUZZ_CHECK(crc8_sae_j1850(nullptr, 0) == 0x00U);  // init 0xFF, final XOR 0xFF
  }
  int records = 0;
  while (!r.empty() && records < 4096) {
    ++records;
    const std::uint8_t op = r.u8();
    switch (op & 3U) {
      case 0:
      case 1: dec.frame(op, r); break;
      case fmt::kOpEncode: enc.encode(op, r); break;
      default: dec.reset(); break;
    }
  }
  return 0;
}
