// tests/fuzz/c_abi_input_format.hpp — the byte format fuzz_c_abi_input reads
// (and make_seeds.cpp writes).
//
// Byte 0, the setup: bit 0 the task (0 reaching, 1 cart-pole); bits 1–2 the
// configuration: 0 iwpgpe_default_config, 1 iwpgpe_paper_config, 2 and 3
// the same with short trials (T = 20, 20 ms homing, 2 settle ticks) so
// that a few hundred ticks reach records and updates; bits 3–7 the seed.
//
// Then records, each an op byte (op & 0x0F selects) and its operands. The
// harness keeps a plant that tracks the command perfectly (each tick's
// reading is the previous tick's desired position and velocity) with a
// torque sensor on every drive (torque_Nm the previous tick's commanded
// torque, torque_valid every joint's bit), advances sequence by 1 and the
// timestamp by period_s, holds enable and the task measurements; records
// perturb it:
//   kRun      n = 1 + u8 nominal ticks (×64 if op & 0x80)
//   kPerturb  field (u8 % kInputFields: 0 sequence, 1 timestamp, 2–6
//             position, 7–11 velocity, 12–15 measurement, 16 enable, 17–21
//             torque, 22 torque_valid), then a value in mode (op >> 4) & 3:
//             0 raw bits (u32 / f64 / f32 / i32), 1 a special value (u8
//             index: NaN, ±Inf, extremes, the configured limits ± one ulp,
//             the drive-torque tolerance band around the command ± one ulp,
//             valid-bit patterns, stale and jumping clocks), 2 the nominal
//             value plus i16 small steps, 3 clear every persistent
//             override. op & 0x80: persistent (until cleared), else for the
//             next tick only; one tick follows.
//   kJump     sequence += u32, timestamp += f64 (raw bits), one tick
//   kEnable   enable = u8 & 1 (op & 0x80: a raw i32, e.g. 2 or −1), one tick
//   kRearm    a tick with enable 0, then enable 1 (persistent) and a tick
//   kNullIn   iwpgpe_tick(ctx, NULL, &out)
//   kNullOut  iwpgpe_tick(ctx, &in, NULL): nothing may happen
//   kRawInput every field of one iwpgpe_input from the bytes (u32, f64,
//             14 × f32, i32; op & 0x80: then 5 × f32 torque and u32
//             torque_valid, else torques 0 and torque_valid 0), one tick
//   kCall     u8 selects another entry point, its arguments from the bytes
//             (request_learning / evaluation_of_mean, status_count with any
//             int, status_name / phase_name with any int, mean with any
//             capacity or NULL, mean_stddev, last_return,
//             discarded_rollouts, default/paper_config with any task or NULL)
//   kBadCtx   u8 selects an invalid context (NULL, misaligned, zeroed, a
//             live tag with bit (u8 % 64) flipped) passed to every entry point
//   kReinit   1 + ((op >> 4) & 7) config mutations (field u8, mode u8,
//             value), a storage size choice (u8), then iwpgpe_init over the
//             live context
//   other     as kRun
#pragma once

#include <cstdint>

namespace iwpgpe::fuzz::c_abi_format {

inline constexpr std::uint8_t kOpRun = 0;
inline constexpr std::uint8_t kOpPerturb = 1;
inline constexpr std::uint8_t kOpJump = 2;
inline constexpr std::uint8_t kOpEnable = 3;
inline constexpr std::uint8_t kOpRearm = 4;
inline constexpr std::uint8_t kOpNullIn = 5;
inline constexpr std::uint8_t kOpNullOut = 6;
inline constexpr std::uint8_t kOpRawInput = 7;
inline constexpr std::uint8_t kOpCall = 8;
inline constexpr std::uint8_t kOpBadCtx = 9;
inline constexpr std::uint8_t kOpReinit = 10;

inline constexpr std::uint8_t kRunTimes64 = 0x80;
inline constexpr std::uint8_t kPersistent = 0x80;
inline constexpr std::uint8_t kRawWithTorque = 0x80;  // kRawInput: the torque fields follow

inline constexpr int kFieldSequence = 0;
inline constexpr int kFieldTimestamp = 1;
inline constexpr int kFieldPosition = 2;
inline constexpr int kFieldVelocity = 7;
inline constexpr int kFieldMeasurement = 12;
inline constexpr int kFieldEnable = 16;
inline constexpr int kFieldTorque = 17;       // + joint
inline constexpr int kFieldTorqueValid = 22;
inline constexpr int kInputFields = 23;

inline constexpr std::uint8_t kModeRaw = 0;
inline constexpr std::uint8_t kModeSpecial = 1;
inline constexpr std::uint8_t kModeDelta = 2;
inline constexpr std::uint8_t kModeClear = 3;

/// Indexes into fuzz_c_abi_input.cpp's table of configuration fields (the
/// target static_asserts them), for the seeds' kReinit records. Value modes
/// of a mutation: 0 raw (f32 / u32 / i32 bits, u64 for the seed), 1 a table
/// value (u8 index), 2 a relative change (u8: ×2^(i8/16), or + i8).
inline constexpr std::uint8_t kCfgAbiVersion = 0;
inline constexpr std::uint8_t kCfgTask = 1;
inline constexpr std::uint8_t kCfgKp = 2;                 // + joint
inline constexpr std::uint8_t kCfgKd = 7;                 // + joint
inline constexpr std::uint8_t kCfgPositionMin = 12;       // + joint
inline constexpr std::uint8_t kCfgPositionMax = 17;       // + joint
inline constexpr std::uint8_t kCfgVelocityMax = 22;       // + joint
inline constexpr std::uint8_t kCfgTorqueMax = 27;         // + joint
inline constexpr std::uint8_t kCfgRolloutTicks = 37;
inline constexpr std::uint8_t kCfgReadingMargin = 50;
inline constexpr std::uint8_t kCfgReadingVelocityMax = 51;
inline constexpr std::uint8_t kCfgFaultMode = 52;
inline constexpr std::uint8_t kCfgSamplesPerUpdate = 58;
inline constexpr std::uint8_t kCfgReuseWindow = 59;
inline constexpr std::uint8_t kCfgLearningRate = 60;
inline constexpr std::uint8_t kCfgModeRaw = 0;

/// Setup byte.
constexpr std::uint8_t setup(int task, int variant, unsigned seed) noexcept {
  return static_cast<std::uint8_t>((static_cast<unsigned>(task) & 1U) | ((static_cast<unsigned>(variant) & 3U) << 1U) |
                                   ((seed & 0x1FU) << 3U));
}
constexpr std::uint8_t reinit_op(unsigned mutations) noexcept {
  return static_cast<std::uint8_t>(kOpReinit | (((mutations - 1U) & 7U) << 4U));
}
constexpr std::uint8_t perturb_op(unsigned mode, bool persistent) noexcept {
  return static_cast<std::uint8_t>(kOpPerturb | ((mode & 3U) << 4U) | (persistent ? kPersistent : 0U));
}

}  // namespace iwpgpe::fuzz::c_abi_format
