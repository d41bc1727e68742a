// iwpgpe/port/cbi_protocol.hpp — the CB-i arm's CAN FD frame set: IDs,
// fixed-point scalings, message structs and the heap-free codec.
//
// The specification is port/PROTOCOL.md; port/dbc/cbi.dbc describes the same
// frames for CAN tools, and tests/port check the codec against the DBC so the
// two cannot drift. Portable: no OS header, no heap, no exceptions.
//
// Every frame is end-to-end protected (AUTOSAR-E2E style):
//   byte 0 = CRC-8 (SAE J1850: poly 0x1D, init 0xFF, final XOR 0xFF) over the
//            two bytes of the data ID (= the 11-bit CAN ID, low byte first)
//            followed by payload bytes 1 .. length−1;
//   byte 1 = rolling counter, +1 (mod 256) per frame sent on that ID.
// All multi-byte signals little-endian (DBC byte order @1), signed two's
// complement where marked; physical = raw × scale.
#pragma once

#include <cstdint>

#include "iwpgpe/port/can_frame.hpp"

namespace iwpgpe::port::cbi {

inline constexpr int kJoints = 5;

/// 11-bit IDs; lower = higher arbitration priority.
enum class MessageId : std::uint16_t {
  kRobotFault = 0x010,          ///< robot → controller, 8 B, 100 Hz and at once on a change
  kControllerHeartbeat = 0x020, ///< controller → robot, 8 B, 100 Hz: enable request, phase
  kSync = 0x080,                ///< controller → robot, 8 B, every control cycle
  kJointCommand = 0x100,        ///< controller → robot, 32 B, every control cycle
  kJointState = 0x180,          ///< robot → controller, 48 B, every cycle (answer to kSync)
  kGyro = 0x190,                ///< robot → controller, 12 B, every cycle (Wii remote ω, cart-pole task)
};
inline constexpr int kMessageCount = 6;

/// Dense index 0..kMessageCount-1 of a message (in ID order: RobotFault 0,
/// ControllerHeartbeat 1, Sync 2, JointCommand 3, JointState 4, Gyro 5), the
/// index of the codec's per-ID state. Cannot fail (-1 for a value that is not
/// a MessageId). O(1), no memory.
constexpr int message_index(MessageId id) noexcept {
  switch (id) {
    case MessageId::kRobotFault: return 0;
    case MessageId::kControllerHeartbeat: return 1;
    case MessageId::kSync: return 2;
    case MessageId::kJointCommand: return 3;
    case MessageId::kJointState: return 4;
    case MessageId::kGyro: return 5;
  }
  return -1;
}

/// The MessageId of a dense index (inverse of message_index). Cannot fail:
/// an index outside 0..kMessageCount-1 gives kSync. O(1), no memory.
constexpr MessageId message_id_at(int index) noexcept {
  constexpr MessageId kIds[kMessageCount] = {MessageId::kRobotFault, MessageId::kControllerHeartbeat,
                                             MessageId::kSync,       MessageId::kJointCommand,
                                             MessageId::kJointState, MessageId::kGyro};
  return (index >= 0 && index < kMessageCount) ? kIds[index] : MessageId::kSync;
}

/// True if `can_id` (11-bit) is one of MessageId. Cannot fail. O(1), no memory.
constexpr bool is_message_id(std::uint32_t can_id) noexcept {
  return can_id == 0x010U || can_id == 0x020U || can_id == 0x080U || can_id == 0x100U || can_id == 0x180U ||
         can_id == 0x190U;
}

/// Payload length of each message, bytes (an FD frame; BRS set when sent):
/// JointState 48, JointCommand 32, Gyro 12, the others 8. Cannot fail (0 for
/// a value that is not a MessageId). O(1), no memory.
constexpr std::uint8_t message_length(MessageId id) noexcept {
  switch (id) {
    case MessageId::kJointState: return 48;
    case MessageId::kJointCommand: return 32;
    case MessageId::kRobotFault:
    case MessageId::kControllerHeartbeat:
    case MessageId::kSync: return 8;
    case MessageId::kGyro: return 12;
  }
  return 0;
}

// ---- fixed-point scalings (physical = raw × scale; raw int16 unless noted) --
inline constexpr double kMaxRaw = 32767;                  ///< largest |raw| of an int16 field the encoder accepts
inline constexpr double kPositionScale_rad = 1e-4;        ///< ±3.2767 rad
inline constexpr double kVelocityScale_rad_s = 1e-3;      ///< ±32.767 rad/s
inline constexpr double kTorqueScale_Nm = 1e-2;           ///< ±327.67 N·m (JointCommand τ and JointState τ^meas)
inline constexpr double kGyroScale_rad_s = 2e-3;          ///< ±65.534 rad/s (Wii MotionPlus ≈ ±35 rad/s)

// ---- joint status bits (JointState::joint_status[j]) -----------------------
enum JointStatusBit : std::uint8_t {
  kJointEnabled = 1U << 0,      ///< drive powered and following commands
  kJointAtLimit = 1U << 1,      ///< at a hardware end stop
  kJointOverTemperature = 1U << 2,
  kJointDriveFault = 1U << 3,   ///< the drive reports a fault
  kJointReadingSaturated = 1U << 4,  ///< a reading (ψ, ψ̇ or τ^meas) exceeded its field's range and was saturated
  /// The drive has a torque sensor and JointState::torque_Nm[j] is its valid
  /// reading. Clear: no measurement, and the torque field must be 0 (the
  /// encoder refuses a non-zero torque_Nm, the decoder a non-zero field:
  /// kOutOfRange).
  kJointTorqueValid = 1U << 5,
};
/// The joint status bits that must be 0 (bits 6–7).
inline constexpr std::uint8_t kJointStatusReserved = 0xC0U;

// ---- robot fault bits (RobotFault::flags) -----------------------------------
enum RobotFaultBit : std::uint8_t {
  kRobotEstop = 1U << 0,        ///< the e-stop is pressed: no motion allowed
  kRobotFaultActive = 1U << 1,  ///< a robot-side fault (see fault_code, joint_mask)
  kRobotCommandTimeout = 1U << 2,  ///< the robot saw no valid command / heartbeat in time and stopped
};

// ---- messages (physical units) ----------------------------------------------
struct Sync {
  std::uint32_t cycle = 0;      ///< control cycle number (wraps)
};
struct JointCommand {
  double desired_position_rad[kJoints] = {};   ///< ψ^des
  double desired_velocity_rad_s[kJoints] = {}; ///< ψ̇^des
  double torque_Nm[kJoints] = {};              ///< τ (the PD torque the controller computed)
};
struct JointState {
  std::uint16_t cycle = 0;      ///< low 16 bits of the Sync cycle this sample answers
  double position_rad[kJoints] = {};         ///< ψ
  double velocity_rad_s[kJoints] = {};       ///< ψ̇
  std::uint8_t joint_status[kJoints] = {};   ///< JointStatusBit (kJointTorqueValid: torque_Nm[j] is a measurement)
  /// τ^meas, N·m: the torque drive j delivered over the last period, as its
  /// sensor read it. Meaningful only with kJointTorqueValid set in
  /// joint_status[j]; must be 0 (and decodes as 0) without it.
  double torque_Nm[kJoints] = {};
};
struct Gyro {
  std::uint16_t cycle = 0;      ///< low 16 bits of the Sync cycle this sample answers
  double rate_rad_s[3] = {};    ///< Wii remote angular velocity, remote frame x, y, z
};
struct ControllerHeartbeat {
  bool enable = false;          ///< request: drives may follow commands
  std::uint8_t phase = 0;       ///< iwpgpe::control::Phase value
  std::uint8_t fault_reason = 0;///< iwpgpe::Status value (0 = none)
  std::uint16_t updates = 0;    ///< learner updates so far (wraps)
};
struct RobotFault {
  std::uint8_t flags = 0;       ///< RobotFaultBit
  std::uint8_t fault_code = 0;  ///< robot-specific, 0 = none
  std::uint8_t joint_mask = 0;  ///< bit j = joint j involved
};

/// A decoded frame: which message and its content.
struct Message {
  MessageId id = MessageId::kSync;
  Sync sync;
  JointCommand joint_command;
  JointState joint_state;
  Gyro gyro;
  ControllerHeartbeat heartbeat;
  RobotFault robot_fault;
};

enum class CodecStatus : std::uint8_t {
  kOk = 0,
  kUnknownId,       ///< not one of MessageId (or extended / remote / error frame)
  kWrongLength,     ///< payload length differs from message_length()
  kBadCrc,          ///< CRC-8 mismatch: corrupted (or sent on the wrong ID)
  kRepeated,        ///< counter equal to the last accepted one: a stale repeat
  kCounterJump,     ///< counter advanced by more than kMaxCounterDelta: frames lost / out of order
  kOutOfRange,      ///< encode: a value outside its field's range; decode: a reserved bit/byte set
  kNonFinite,       ///< encode: NaN or Inf
};
inline constexpr int kCodecStatusCount = 8;

constexpr const char* codec_status_name(CodecStatus s) noexcept {
  switch (s) {
    case CodecStatus::kOk: return "ok";
    case CodecStatus::kUnknownId: return "unknown_id";
    case CodecStatus::kWrongLength: return "wrong_length";
    case CodecStatus::kBadCrc: return "bad_crc";
    case CodecStatus::kRepeated: return "repeated";
    case CodecStatus::kCounterJump: return "counter_jump";
    case CodecStatus::kOutOfRange: return "out_of_range";
    case CodecStatus::kNonFinite: return "non_finite";
  }
  return "unknown";
}

/// Largest accepted counter advance between two accepted frames of one ID:
/// 1 = none lost; 2..kMaxCounterDelta = some lost (accepted, counted in
/// frames_lost); more = kCounterJump (rejected; the next frame whose counter
/// follows the rejected one by 1 re-synchronises, AUTOSAR-style).
inline constexpr std::uint8_t kMaxCounterDelta = 3;

/// Plain CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final XOR 0xFF; check value
/// of the ASCII bytes "123456789" = 0x4B) over `length` bytes of `data`
/// (`data` may be null when length is 0). Cannot fail. O(length), table
/// driven (a 256-byte constant table), no other memory.
std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::uint32_t length) noexcept;

/// CRC-8 SAE J1850 over the data ID (low byte, high byte) and then bytes
/// [1, length) of `data` — the value byte 0 of a CB-i frame must hold
/// (byte 0 itself is not covered). `data` must hold `length` bytes (may be
/// null when length <= 1). Cannot fail. O(length), no memory.
std::uint8_t e2e_crc8(std::uint16_t data_id, const std::uint8_t* data, std::uint8_t length) noexcept;

/// Encodes one message per call into `out` (id, length, FD + BRS flags, E2E
/// bytes; data bytes past `length` zeroed, timestamp_ns 0). Keeps one rolling
/// counter per ID; the first frame of an ID carries counter 0. Physical
/// values are rounded to the nearest raw step (halves away from zero); a
/// value whose rounded raw lies outside the field (int16: −32768…32767)
/// gives kOutOfRange, NaN/Inf kNonFinite, a reserved flag / status / mask bit
/// set kOutOfRange (JointState::joint_status bits 6–7, RobotFault::flags bits
/// 3–7, RobotFault::joint_mask bits 5–7). JointState::torque_Nm[j] is
/// checked like the other fields where joint_status[j] has kJointTorqueValid;
/// without it the value must be exactly 0 (NaN/Inf kNonFinite, anything else
/// kOutOfRange: an unmeasured torque is never sent as a number). The first
/// failing field in frame order (ψ, ψ̇, status, τ^meas; joints in order
/// within each) decides the status; on failure `out` is untouched and the counter
/// does not advance (the caller clamps before encoding; the codec never
/// saturates silently). Sync and ControllerHeartbeat cannot fail. A frame
/// that then fails to go out is handed back with not_sent().
/// O(length), no heap. Memory: 6 bytes.
class Encoder {
 public:
  CodecStatus encode(const Sync& m, CanFrame& out) noexcept;
  CodecStatus encode(const JointCommand& m, CanFrame& out) noexcept;
  CodecStatus encode(const JointState& m, CanFrame& out) noexcept;
  CodecStatus encode(const Gyro& m, CanFrame& out) noexcept;
  CodecStatus encode(const ControllerHeartbeat& m, CanFrame& out) noexcept;
  CodecStatus encode(const RobotFault& m, CanFrame& out) noexcept;

  /// The transport did not send `frame` (its send returned anything but
  /// kOk): takes back the counter value `frame` used, so that the next frame
  /// of its ID carries it again — the counter counts frames sent
  /// (PROTOCOL.md), and a receiver sees no gap or jump after an outage.
  /// Call it once per refused frame, before the next encode of that ID.
  /// Returns false and changes nothing when `frame` is not the last one
  /// encoded for its ID (its counter byte is not the ID's counter − 1: a
  /// second call for the same frame, an older frame) or not a CB-i ID.
  /// O(1), no memory.
  bool not_sent(const CanFrame& frame) noexcept;

 private:
  std::uint8_t counters_[kMessageCount] = {};
};

/// Counters of a Decoder. Only go up (saturating at UINT32_MAX).
struct DecoderCounters {
  std::uint32_t accepted = 0;
  std::uint32_t rejected[kCodecStatusCount] = {};  ///< by CodecStatus (index 0 unused)
  std::uint32_t frames_lost = 0;                   ///< counter gaps inside accepted advances
  std::uint32_t malformed() const noexcept {       ///< every rejection
    std::uint32_t n = 0;
    for (int i = 1; i < kCodecStatusCount; ++i) { n = (n > UINT32_MAX - rejected[i]) ? UINT32_MAX : n + rejected[i]; }
    return n;
  }
};

/// Checks and decodes frames; keeps the E2E receive state per ID. A rejected
/// frame changes neither `out` nor the E2E state (except the
/// re-synchronisation rule of kMaxCounterDelta) and is counted.
/// Never crashes on any input. O(length). Memory: ~64 bytes.
///
/// Checks, in this order (the first failing one is returned and counted):
///  1. kUnknownId: extended, remote or error frame; a classic (non-FD) frame
///     (the CB-i protocol is FD only; the BRS flag is not checked, since not
///     every receiver reports it); an ID that is not one of MessageId.
///  2. kWrongLength: length != message_length(id).
///  3. kBadCrc: byte 0 != e2e_crc8(id, data, length).
///  4. kOutOfRange: a reserved byte or bit set (PROTOCOL.md "Frames"); in
///     JointState also a non-zero torque field of a joint whose status lacks
///     kJointTorqueValid.
///  5. counter (per ID; advance = (counter − last accepted) mod 256): the
///     first frame after construction / reset_sequence() is accepted whatever
///     its counter; advance 1 accepted; 2..kMaxCounterDelta accepted, the
///     advance − 1 missing frames added to frames_lost; 0 kRepeated; more
///     kCounterJump, and the rejected counter is remembered: the next frame
///     whose counter is that one + 1 is accepted and re-synchronises (the
///     frames lost across a re-synchronisation are not counted, their
///     number being unknown). Any accepted frame ends a pending resync.
/// On kOk `out.id` and the member of that message are written; the other
/// members of `out` are left as they were. A JointState's torque_Nm[j] is
/// raw × kTorqueScale_Nm where kJointTorqueValid is set, else 0.
class Decoder {
 public:
  CodecStatus decode(const CanFrame& frame, Message& out) noexcept;
  const DecoderCounters& counters() const noexcept { return counters_; }
  /// Forgets the counters' history (after a bus restart): the next frame of
  /// each ID is accepted whatever its counter. Statistics are kept.
  void reset_sequence() noexcept;

 private:
  std::uint8_t last_counter_[kMessageCount] = {};
  std::uint8_t rejected_counter_[kMessageCount] = {};
  bool seen_[kMessageCount] = {};
  bool resync_pending_[kMessageCount] = {};
  DecoderCounters counters_;
};

}  // namespace iwpgpe::port::cbi
