// The CB-i decoder (port/src/cbi_codec.cpp) over whole domains rather than
// samples, each decode's status checked against rules written here from
// port/PROTOCOL.md and cbi_protocol.hpp's Decoder comment (a bitwise CRC-8
// SAE J1850 of our own, the reserved bits of each frame, the per-ID counter
// state machine), and every refusal checked to leave the output message and
// the decoder's E2E state untouched (its object representation outside its
// public counters, byte for byte) while counting itself once under its
// reason:
//  - every 11-bit identifier (all 2,048) × every length 0..64, FD and
//    classic, each frame carrying a CRC valid for its ID and length, so that
//    only the ID, kind and length rules can refuse it; lengths 65..255 (the
//    byte a driver fills) for the six IDs and their neighbours;
//  - every 29-bit identifier whose low 11 bits are a CB-i ID (6 × 2^18), as
//    an extended frame and as a plain one with the high bits set (the CRC
//    covers only the low 16 bits of the ID, so a lax ID check would pass
//    them), and the IDs with bits 29–31 set;
//  - every value of the flags byte for each ID;
//  - every value of the CRC byte (exactly one accepted), every single-bit
//    error of each frame, the CRC of a neighbouring ID;
//  - every single payload bit set, CRC recomputed: reserved bits refused,
//    data bits accepted and decoded as the encoder would write them back;
//  - the counter: every (last accepted, next) pair of the 256² per ID (wrap,
//    repeat, skips of 1–2 lost frames, jumps), every (second, third) pair
//    after a fixed start near the wrap (re-synchronisation; two IDs), and
//    every (second, fourth) after an accepted third (a resync ended by it),
//    against the state machine of the class comment, lost frames exact.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;

namespace {

constexpr std::uint32_t kIds[kMessageCount] = {0x010U, 0x020U, 0x080U, 0x100U, 0x180U, 0x190U};
constexpr std::uint8_t kLengths[kMessageCount] = {8, 8, 8, 32, 48, 12};  // PROTOCOL.md's table, in ID order

int index_of(std::uint32_t id) {
  for (int k = 0; k < kMessageCount; ++k) {
    if (kIds[k] == id) { return k; }
  }
  return -1;
}

// ---- CRC-8 SAE J1850, bit by bit ----------------------------------------------------
std::uint8_t crc8_bits(std::uint8_t crc, std::uint8_t byte) {
  unsigned c = static_cast<unsigned>(crc) ^ static_cast<unsigned>(byte);
  for (int b = 0; b < 8; ++b) { c = ((c & 0x80U) != 0U ? (c << 1U) ^ 0x1DU : c << 1U) & 0xFFU; }
  return static_cast<std::uint8_t>(c);
}
/// Byte 0 of a frame: over the data ID (low byte, high byte: the low 16 bits
/// of the CAN ID) and then bytes 1 .. length−1.
std::uint8_t e2e_model(std::uint32_t can_id, const std::uint8_t* d, int length) {
  std::uint8_t crc = 0xFF;
  crc = crc8_bits(crc, static_cast<std::uint8_t>(can_id & 0xFFU));
  crc = crc8_bits(crc, static_cast<std::uint8_t>((can_id >> 8U) & 0xFFU));
  for (int i = 1; i < length && i < kCanFdMaxLength; ++i) { crc = crc8_bits(crc, d[i]); }
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}
void seal(CanFrame& f) { f.data[0] = e2e_model(f.id, f.data, f.length); }

CanFrame frame(std::uint32_t id, int length, std::uint8_t counter, std::uint8_t flags = kCanFlagFd | kCanFlagBrs) {
  CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(length);
  f.flags = flags;
  f.data[1] = counter;
  seal(f);
  return f;
}

// ---- the reserved bits (PROTOCOL.md "Frames") ---------------------------------------
/// The bits of byte `i` that must be 0 whatever else the frame holds.
std::uint8_t reserved_mask(int k, int i) {
  switch (kIds[k]) {
    case 0x080U: return i >= 6 ? 0xFFU : 0U;                                          // Sync: 6–7
    case 0x100U: return 0U;                                                           // JointCommand: none
    case 0x180U: return (i >= 24 && i <= 28) ? 0xC0U : ((i >= 29 && i <= 31) || i >= 42) ? 0xFFU : 0U;  // JointState
    case 0x190U: return i >= 10 ? 0xFFU : 0U;                                         // Gyro: 10–11
    case 0x020U: return i == 2 ? 0xFEU : (i == 7 ? 0xFFU : 0U);                       // Heartbeat: flags 1–7, 7
    case 0x010U: return i == 2 ? 0xF8U : (i == 4 ? 0xE0U : (i >= 5 ? 0xFFU : 0U));    // RobotFault
    default: return 0xFFU;
  }
}
/// Reserved-clear as PROTOCOL.md states it, JointState's conditional torque
/// fields included (0 where the joint's bit 5 is clear).
bool reserved_clear_model(int k, const std::uint8_t* d) {
  for (int i = 2; i < kLengths[k]; ++i) {
    if ((d[i] & reserved_mask(k, i)) != 0U) { return false; }
  }
  if (kIds[k] == 0x180U) {
    for (int j = 0; j < kJoints; ++j) {
      const bool valid = (d[24 + j] & 0x20U) != 0U;
      if (!valid && (d[32 + 2 * j] != 0U || d[33 + 2 * j] != 0U)) { return false; }
    }
  }
  return true;
}

// ---- the counter state machine (Decoder's comment, rule 5) ----------------------------
struct CounterModel {
  bool seen = false;
  bool resync = false;
  std::uint8_t last = 0;
  std::uint8_t rejected = 0;
  CodecStatus step(std::uint8_t c, std::uint32_t& lost) {
    if (!seen) {
      seen = true;
      last = c;
      return CodecStatus::kOk;
    }
    const auto advance = static_cast<std::uint8_t>(c - last);
    if (advance >= 1U && advance <= 3U) {
      lost += advance - 1U;
      last = c;
      resync = false;
      return CodecStatus::kOk;
    }
    if (resync && c == static_cast<std::uint8_t>(rejected + 1U)) {
      last = c;
      resync = false;
      return CodecStatus::kOk;
    }
    if (advance == 0U) { return CodecStatus::kRepeated; }
    rejected = c;
    resync = true;
    return CodecStatus::kCounterJump;
  }
};

// ---- untouched state --------------------------------------------------------------------
static_assert(std::is_trivially_copyable<Decoder>::value, "the decoder is compared as bytes");

/// The decoder's object representation outside its public counters: its E2E
/// receive state (and nothing else) — located by the counters' address, not
/// by a layout written here.
bool same_e2e_state(const Decoder& a, const Decoder& b) {
  const auto* pa = reinterpret_cast<const unsigned char*>(&a);
  const auto* pb = reinterpret_cast<const unsigned char*>(&b);
  const auto begin = static_cast<std::size_t>(reinterpret_cast<const unsigned char*>(&a.counters()) - pa);
  const std::size_t end = begin + sizeof(DecoderCounters);
  return std::memcmp(pa, pb, begin) == 0 && std::memcmp(pa + end, pb + end, sizeof(Decoder) - end) == 0;
}

bool same_counts(const DecoderCounters& a, const DecoderCounters& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// A message whose every member holds a value no decode of the frames here
/// writes; compared member by member, floats by their bits.
Message sentinel() {
  Message m;
  m.id = MessageId::kGyro;
  m.sync.cycle = 0xDEADBEEFU;
  for (int j = 0; j < kJoints; ++j) {
    m.joint_command.desired_position_rad[j] = -7.25 - j;
    m.joint_command.desired_velocity_rad_s[j] = 9.5 + j;
    m.joint_command.torque_Nm[j] = 1e300;
    m.joint_state.position_rad[j] = -1e300;
    m.joint_state.velocity_rad_s[j] = 3e300;
    m.joint_state.torque_Nm[j] = -3e300;
    m.joint_state.joint_status[j] = 0xA5;
  }
  m.joint_state.cycle = 0xBEEF;
  m.gyro.cycle = 0xCAFE;
  for (double& r : m.gyro.rate_rad_s) { r = 123456.75; }
  m.heartbeat.enable = true;
  m.heartbeat.phase = 0xEE;
  m.heartbeat.fault_reason = 0xDD;
  m.heartbeat.updates = 0xCCCC;
  m.robot_fault = RobotFault{0xBB, 0xAA, 0x99};
  return m;
}
template <class T, std::size_t N>
bool same_array(const T (&a)[N], const T (&b)[N]) {
  return std::memcmp(a, b, sizeof a) == 0;
}
bool same_message(const Message& a, const Message& b) {
  return a.id == b.id && a.sync.cycle == b.sync.cycle &&
         same_array(a.joint_command.desired_position_rad, b.joint_command.desired_position_rad) &&
         same_array(a.joint_command.desired_velocity_rad_s, b.joint_command.desired_velocity_rad_s) &&
         same_array(a.joint_command.torque_Nm, b.joint_command.torque_Nm) && a.joint_state.cycle == b.joint_state.cycle &&
         same_array(a.joint_state.position_rad, b.joint_state.position_rad) &&
         same_array(a.joint_state.velocity_rad_s, b.joint_state.velocity_rad_s) &&
         same_array(a.joint_state.joint_status, b.joint_state.joint_status) &&
         same_array(a.joint_state.torque_Nm, b.joint_state.torque_Nm) && a.gyro.cycle == b.gyro.cycle &&
         same_array(a.gyro.rate_rad_s, b.gyro.rate_rad_s) && a.heartbeat.enable == b.heartbeat.enable &&
         a.heartbeat.phase == b.heartbeat.phase && a.heartbeat.fault_reason == b.heartbeat.fault_reason &&
         a.heartbeat.updates == b.heartbeat.updates && a.robot_fault.flags == b.robot_fault.flags &&
         a.robot_fault.fault_code == b.robot_fault.fault_code && a.robot_fault.joint_mask == b.robot_fault.joint_mask;
}

/// One decode checked: its status, and for a refusal, that it moved nothing
/// but its own count (`e2e_may_change`: a counter jump, whose rejected
/// counter is remembered for the re-synchronisation). Returns the status.
struct Checker {
  std::uint32_t decodes = 0;
  std::uint32_t mismatches = 0;
  CodecStatus decode(Decoder& d, const CanFrame& f, CodecStatus want, Message& out, const char* what) {
    const Decoder before = d;
    const Message out_before = out;
    const CodecStatus got = d.decode(f, out);
    ++decodes;
    bool ok = got == want;
    if (got != CodecStatus::kOk) {
      DecoderCounters expect = before.counters();
      ++expect.rejected[static_cast<int>(got)];
      ok = ok && same_counts(d.counters(), expect) && same_message(out, out_before) &&
           (got == CodecStatus::kCounterJump || same_e2e_state(d, before));
    } else {
      ok = ok && d.counters().accepted == before.counters().accepted + 1U && out.id == static_cast<MessageId>(f.id);
    }
    if (!ok) {
      ++mismatches;
      if (mismatches <= 10U) {  // the first few, in full
        INFO(what << ": id 0x" << std::hex << f.id << std::dec << ", length " << static_cast<int>(f.length)
                  << ", flags 0x" << std::hex << static_cast<int>(f.flags) << std::dec << ", counter "
                  << static_cast<int>(f.data[1]) << ": got " << codec_status_name(got) << ", want "
                  << codec_status_name(want));
        CHECK(ok);
      }
    }
    return got;
  }
};

/// An accepted frame re-encodes to the same bytes (the decoded member holds
/// exactly the frame's fields; the encoder's first counter is 0).
bool round_trips(const CanFrame& f, const Message& m) {
  Encoder enc;
  CanFrame g;
  CodecStatus s = CodecStatus::kOutOfRange;
  switch (m.id) {
    case MessageId::kSync: s = enc.encode(m.sync, g); break;
    case MessageId::kJointCommand: s = enc.encode(m.joint_command, g); break;
    case MessageId::kJointState: s = enc.encode(m.joint_state, g); break;
    case MessageId::kGyro: s = enc.encode(m.gyro, g); break;
    case MessageId::kControllerHeartbeat: s = enc.encode(m.heartbeat, g); break;
    case MessageId::kRobotFault: s = enc.encode(m.robot_fault, g); break;
  }
  if (s != CodecStatus::kOk || g.id != f.id || g.length != f.length) { return false; }
  CanFrame h = f;
  h.data[1] = 0;  // the encoder's counter
  h.data[0] = e2e_model(h.id, h.data, h.length);
  return std::memcmp(g.data, h.data, f.length) == 0;
}

}  // namespace

TEST_CASE("cbi decode exhaustive: the bitwise CRC model is CRC-8 SAE J1850 and agrees with the codec's") {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : check) { crc = crc8_bits(crc, b); }
  CHECK((crc ^ 0xFFU) == 0x4BU);  // the catalogue's check value
  CHECK(crc8_sae_j1850(check, sizeof check) == 0x4BU);
  // The E2E CRC over every 11-bit data ID and every length, one payload.
  std::uint8_t d[kCanFdMaxLength];
  for (int i = 0; i < kCanFdMaxLength; ++i) { d[i] = static_cast<std::uint8_t>(37 * i + 11); }
  std::uint32_t mismatches = 0;
  for (std::uint32_t id = 0; id < 2048U; ++id) {
    for (int len = 0; len <= kCanFdMaxLength; ++len) {
      mismatches += e2e_crc8(static_cast<std::uint16_t>(id), d, static_cast<std::uint8_t>(len)) != e2e_model(id, d, len) ? 1U : 0U;
    }
  }
  CHECK(mismatches == 0U);
}

TEST_CASE("cbi decode exhaustive: every 11-bit ID x every length 0..64, FD and classic") {
  Checker ck;
  std::uint32_t accepted = 0;
  for (std::uint32_t id = 0; id < 2048U; ++id) {
    Decoder d;
    Message m = sentinel();
    const int k = index_of(id);
    for (int len = 0; len <= kCanFdMaxLength; ++len) {
      for (bool fd : {true, false}) {
        const CanFrame f = frame(id, len, 0, fd ? static_cast<std::uint8_t>(kCanFlagFd | kCanFlagBrs) : std::uint8_t{0});
        CodecStatus want = CodecStatus::kOk;
        if (!fd || k < 0) {
          want = CodecStatus::kUnknownId;
        } else if (len != kLengths[k]) {
          want = CodecStatus::kWrongLength;
        }
        Message before = m;
        if (ck.decode(d, f, want, m, "id x length") == CodecStatus::kOk) {
          ++accepted;
          CHECK(round_trips(f, m));
          m = before;  // back to the sentinel for the refusals that follow
        }
      }
    }
  }
  CHECK(ck.mismatches == 0U);
  CHECK(accepted == static_cast<std::uint32_t>(kMessageCount));  // one per ID: its FD frame of its length
  WARN("id x length decodes: " << ck.decodes);
}

TEST_CASE("cbi decode exhaustive: lengths 65..255 for each ID and its neighbours") {
  Checker ck;
  for (std::uint32_t base : kIds) {
    for (std::uint32_t id : {base - 1U, base, base + 1U}) {
      Decoder d;
      Message m = sentinel();
      for (int len = kCanFdMaxLength + 1; len <= 255; ++len) {
        const CanFrame f = frame(id, len, 0);
        ck.decode(d, f, index_of(id) < 0 ? CodecStatus::kUnknownId : CodecStatus::kWrongLength, m, "long length");
      }
    }
  }
  CHECK(ck.mismatches == 0U);
  WARN("long-length decodes: " << ck.decodes);
}

TEST_CASE("cbi decode exhaustive: every 29-bit ID aliasing a CB-i ID, extended or not, and bits 29-31 set") {
  // Valid frames of each CB-i ID with its CRC (which covers the low 16 bits
  // of the ID), moved to every ID with the same low 11 bits: only the ID
  // and kind checks can refuse them. 3.1 million decodes: the status is
  // counted, the untouched state checked once per sweep (no refusal may
  // write, so one write anywhere shows at the end).
  std::uint32_t decodes = 0;
  std::uint32_t wrong = 0;
  for (int k = 0; k < kMessageCount; ++k) {
    const CanFrame good = frame(kIds[k], kLengths[k], 0);
    for (bool extended : {true, false}) {
      Decoder d;
      const Decoder fresh = d;
      Message m = sentinel();
      const Message untouched = m;
      CanFrame f = good;
      if (extended) { f.flags = static_cast<std::uint8_t>(f.flags | kCanFlagExtended); }
      std::uint32_t n = 0;
      // The CRC for each of the 32 values of ID bits 11–15 (bits 16+ are not in it).
      std::uint8_t crc_of[32];
      for (std::uint32_t b = 0; b < 32U; ++b) { crc_of[b] = e2e_model((b << 11U) | kIds[k], f.data, f.length); }
      for (std::uint32_t high = extended ? 0U : 1U; high < (1U << 18U); ++high) {
        f.id = (high << 11U) | kIds[k];
        f.data[0] = crc_of[high & 31U];
        wrong += d.decode(f, m) != CodecStatus::kUnknownId ? 1U : 0U;
        ++n;
      }
      for (std::uint32_t top : {0x20000000U, 0x40000000U, 0x80000000U, 0xE0000000U}) {
        f.id = top | kIds[k];
        wrong += d.decode(f, m) != CodecStatus::kUnknownId ? 1U : 0U;
        ++n;
      }
      decodes += n;
      INFO("id 0x" << std::hex << kIds[k] << (extended ? ", extended" : ", plain"));
      CHECK(d.counters().rejected[static_cast<int>(CodecStatus::kUnknownId)] == n);
      CHECK(d.counters().malformed() == n);
      CHECK(d.counters().accepted == 0U);
      CHECK(same_e2e_state(d, fresh));
      CHECK(same_message(m, untouched));
      // ... and the decoder still takes the frame on its own ID, as the first.
      CHECK(d.decode(good, m) == CodecStatus::kOk);
    }
  }
  CHECK(wrong == 0U);
  WARN("29-bit decodes: " << decodes);
}

TEST_CASE("cbi decode exhaustive: every flags byte for each ID") {
  Checker ck;
  for (int k = 0; k < kMessageCount; ++k) {
    for (unsigned flags = 0; flags < 256U; ++flags) {
      Decoder d;
      Message m = sentinel();
      const CanFrame f = frame(kIds[k], kLengths[k], 0, static_cast<std::uint8_t>(flags));
      const bool bad_kind = (flags & (kCanFlagExtended | kCanFlagRemote | kCanFlagError)) != 0U;
      const bool fd = (flags & kCanFlagFd) != 0U;  // BRS and bits 5–7 are not looked at
      ck.decode(d, f, (bad_kind || !fd) ? CodecStatus::kUnknownId : CodecStatus::kOk, m, "flags");
    }
  }
  CHECK(ck.mismatches == 0U);
}

TEST_CASE("cbi decode exhaustive: every CRC byte value, every single-bit error, a neighbouring ID's CRC") {
  Checker ck;
  for (int k = 0; k < kMessageCount; ++k) {
    // A frame with some content (reserved bits clear), its counter 7.
    CanFrame good = frame(kIds[k], kLengths[k], 7);
    for (int i = 2; i < kLengths[k]; ++i) {
      good.data[i] = static_cast<std::uint8_t>((29 * i + 5) & ~reserved_mask(k, i));
    }
    if (kIds[k] == 0x180U) {
      for (int j = 0; j < kJoints; ++j) { good.data[24 + j] |= 0x20U; }  // torque fields valid
    }
    REQUIRE(reserved_clear_model(k, good.data));
    seal(good);
    const std::uint8_t right = good.data[0];
    for (unsigned v = 0; v < 256U; ++v) {
      Decoder d;
      Message m = sentinel();
      CanFrame f = good;
      f.data[0] = static_cast<std::uint8_t>(v);
      ck.decode(d, f, v == right ? CodecStatus::kOk : CodecStatus::kBadCrc, m, "CRC byte value");
    }
    // Every single-bit error of the frame (byte 0 included): CRC-8 detects each.
    for (int bit = 0; bit < 8 * kLengths[k]; ++bit) {
      Decoder d;
      Message m = sentinel();
      CanFrame f = good;
      f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8)));
      ck.decode(d, f, CodecStatus::kBadCrc, m, "single-bit error");
    }
    // The CRC of the neighbouring data IDs (one off either way), of the
    // other CB-i IDs, and of no ID (plain CRC-8 over bytes 1..).
    for (std::uint32_t other : {kIds[k] - 1U, kIds[k] + 1U, kIds[(k + 1) % kMessageCount]}) {
      Decoder d;
      Message m = sentinel();
      CanFrame f = good;
      f.data[0] = e2e_model(other, f.data, f.length);
      ck.decode(d, f, f.data[0] == right ? CodecStatus::kOk : CodecStatus::kBadCrc, m, "another ID's CRC");
    }
    {
      Decoder d;
      Message m = sentinel();
      CanFrame f = good;
      f.data[0] = crc8_sae_j1850(f.data + 1, f.length - 1U);
      ck.decode(d, f, f.data[0] == right ? CodecStatus::kOk : CodecStatus::kBadCrc, m, "CRC without the ID");
    }
  }
  CHECK(ck.mismatches == 0U);
  WARN("CRC decodes: " << ck.decodes);
}

TEST_CASE("cbi decode exhaustive: every single payload bit, CRC recomputed: reserved bits refused, data bits decoded") {
  Checker ck;
  std::uint32_t accepted = 0;
  for (int k = 0; k < kMessageCount; ++k) {
    // Two bases: all zero; and (JointState) every torque valid with a
    // non-zero torque, so that clearing a valid bit strands a torque.
    for (int base = 0; base < (kIds[k] == 0x180U ? 2 : 1); ++base) {
      CanFrame good = frame(kIds[k], kLengths[k], 0);
      if (base == 1) {
        for (int j = 0; j < kJoints; ++j) {
          good.data[24 + j] = 0x20U;
          good.data[32 + 2 * j] = 0x01U;
        }
      }
      for (int bit = 8; bit < 8 * kLengths[k]; ++bit) {  // bytes 1.. (byte 1: the counter, first frame)
        Decoder d;
        Message m = sentinel();
        CanFrame f = good;
        f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8)));
        seal(f);
        const CodecStatus want = reserved_clear_model(k, f.data) ? CodecStatus::kOk : CodecStatus::kOutOfRange;
        if (ck.decode(d, f, want, m, "payload bit") == CodecStatus::kOk) {
          ++accepted;
          if (!round_trips(f, m)) {
            INFO("id 0x" << std::hex << f.id << std::dec << ", bit " << bit);
            CHECK(round_trips(f, m));
          }
        }
      }
    }
  }
  CHECK(ck.mismatches == 0U);
  CHECK(accepted > 0U);
  WARN("payload-bit decodes: " << ck.decodes << " (" << accepted << " accepted)");
}

TEST_CASE("cbi decode exhaustive: every (last accepted, next) counter pair per ID") {
  Checker ck;
  for (int k = 0; k < kMessageCount; ++k) {
    std::vector<CanFrame> frames;
    for (unsigned c = 0; c < 256U; ++c) { frames.push_back(frame(kIds[k], kLengths[k], static_cast<std::uint8_t>(c))); }
    for (unsigned c0 = 0; c0 < 256U; ++c0) {
      for (unsigned c1 = 0; c1 < 256U; ++c1) {
        Decoder d;
        CounterModel model;
        std::uint32_t lost = 0;
        Message m = sentinel();
        ck.decode(d, frames[c0], model.step(static_cast<std::uint8_t>(c0), lost), m, "first");
        ck.decode(d, frames[c1], model.step(static_cast<std::uint8_t>(c1), lost), m, "second");
        if (d.counters().frames_lost != lost) {
          ++ck.mismatches;
          CHECK(d.counters().frames_lost == lost);
        }
      }
    }
  }
  CHECK(ck.mismatches == 0U);
  WARN("counter-pair decodes: " << ck.decodes);
}

TEST_CASE("cbi decode exhaustive: every (second, third) counter after a start at 250, and a fourth after an accepted third") {
  Checker ck;
  std::uint32_t resyncs = 0;
  for (int k = 0; k < kMessageCount; ++k) {
    std::vector<CanFrame> frames;
    for (unsigned c = 0; c < 256U; ++c) { frames.push_back(frame(kIds[k], kLengths[k], static_cast<std::uint8_t>(c))); }
    // Two IDs (the 48-byte JointState and the 8-byte RobotFault: the state
    // machine is the same code for each, indexed; the pairs above run on all six).
    const bool swept = kIds[k] == 0x180U || kIds[k] == 0x010U;
    for (unsigned c1 = 0; c1 < (swept ? 256U : 0U); ++c1) {
      for (unsigned c2 = 0; c2 < 256U; ++c2) {
        Decoder d;
        CounterModel model;
        std::uint32_t lost = 0;
        Message m = sentinel();
        ck.decode(d, frames[250], model.step(250, lost), m, "start");
        const CodecStatus s1 = ck.decode(d, frames[c1], model.step(static_cast<std::uint8_t>(c1), lost), m, "second");
        const CodecStatus s2 = ck.decode(d, frames[c2], model.step(static_cast<std::uint8_t>(c2), lost), m, "third");
        resyncs += (s1 == CodecStatus::kCounterJump && s2 == CodecStatus::kOk) ? 1U : 0U;
        if (d.counters().frames_lost != lost) {
          ++ck.mismatches;
          CHECK(d.counters().frames_lost == lost);
        }
      }
    }
    // An accepted frame ends a pending re-synchronisation: after the jump to
    // c1, a frame one to three on from 250, then every c3 (c1 + 1 among
    // them). One ID (the state machine is the same code for each; 0.8 M decodes).
    for (unsigned c1 = 0; c1 < (kIds[k] == 0x180U ? 256U : 0U); ++c1) {
      for (unsigned c2 = 251; c2 <= 253U; ++c2) {
        for (unsigned c3 = 0; c3 < 256U; ++c3) {
          Decoder d;
          CounterModel model;
          std::uint32_t lost = 0;
          Message m = sentinel();
          ck.decode(d, frames[250], model.step(250, lost), m, "start");
          ck.decode(d, frames[c1], model.step(static_cast<std::uint8_t>(c1), lost), m, "second");
          ck.decode(d, frames[c2], model.step(static_cast<std::uint8_t>(c2), lost), m, "third");
          ck.decode(d, frames[c3], model.step(static_cast<std::uint8_t>(c3), lost), m, "fourth");
        }
      }
    }
    // Counters of one ID leave the others alone: after a jump on this ID,
    // every other ID still takes any counter as its first.
    Decoder d;
    Message m = sentinel();
    REQUIRE(d.decode(frames[10], m) == CodecStatus::kOk);
    REQUIRE(d.decode(frames[100], m) == CodecStatus::kCounterJump);
    for (int other = 0; other < kMessageCount; ++other) {
      if (other == k) { continue; }
      CHECK(d.decode(frame(kIds[other], kLengths[other], 100), m) == CodecStatus::kOk);
    }
    CHECK(d.decode(frames[101], m) == CodecStatus::kOk);  // this ID's resync, untouched by the others
  }
  CHECK(ck.mismatches == 0U);
  CHECK(resyncs > 0U);
  WARN("counter-triple decodes: " << ck.decodes << ", re-synchronisations " << resyncs);
}
