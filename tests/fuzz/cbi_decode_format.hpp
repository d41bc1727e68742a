// tests/fuzz/cbi_decode_format.hpp — the byte format fuzz_cbi_decode reads
// (and make_seeds.cpp writes). An input is a sequence of records, each an
// op byte and its operands; a short input simply ends (missing bytes read 0).
//
//   op & 3 == 0 or 1   kFrame: one frame into the decoder under test.
//     sel (u8):  bits 0–2 the ID: 0–5 = the message of that dense index,
//                6 = a raw u16 ID follows, 7 = a raw u32 ID follows;
//                bit 3: a raw flags byte follows (else FD | BRS);
//                bit 4: a raw length byte follows (else the message's length,
//                       8 for an ID that is not a message);
//                bit 5: auto counter: byte 1 = (the last auto counter of
//                       this ID) + (op >> 2), so op >> 2 == 1 is the
//                       well-behaved sender, 0 a repeat, 2..3 a loss, more
//                       a jump;
//                bit 6: auto CRC: byte 0 = e2e_crc8 over the final bytes.
//     then min(length, 64) payload bytes (bytes 0 and 1 included, overwritten
//     by the auto counter / CRC when those bits are set).
//   op & 3 == 2   kEncode: one message through the Encoder and back.
//     kind (u8 % 6, dense message index), then the message's fields in frame
//     order; each physical value in the mode (op >> 2) & 3: 0 = raw double
//     bits (u64), 1 = raw int16 (u16) × scale, 2 = i32 / 2^16 raw steps
//     (near-halves, just outside the field), 3 = an index (u8) into a table
//     of special values (NaN, ±Inf, ±DBL_MAX, the field's edges, ...).
//     Integer fields (cycle, status bits, flags) are read raw. JointState:
//     cycle, ψ ×5, ψ̇ ×5, status ×5, τ^meas ×5 (PROTOCOL.md byte order).
//   op & 3 == 3   kReset: decoder.reset_sequence().
#pragma once

#include <cstdint>

namespace iwpgpe::fuzz::cbi_format {

inline constexpr std::uint8_t kOpFrame = 0;
inline constexpr std::uint8_t kOpEncode = 2;
inline constexpr std::uint8_t kOpReset = 3;

inline constexpr std::uint8_t kSelRawId16 = 6;
inline constexpr std::uint8_t kSelRawId32 = 7;
inline constexpr std::uint8_t kSelRawFlags = 1U << 3;
inline constexpr std::uint8_t kSelRawLength = 1U << 4;
inline constexpr std::uint8_t kSelAutoCounter = 1U << 5;
inline constexpr std::uint8_t kSelAutoCrc = 1U << 6;

inline constexpr std::uint8_t kModeRawDouble = 0;
inline constexpr std::uint8_t kModeRawInt16 = 1;
inline constexpr std::uint8_t kModeFraction = 2;
inline constexpr std::uint8_t kModeSpecial = 3;

/// op byte of a frame record with counter advance `delta` (0..63).
constexpr std::uint8_t frame_op(unsigned delta) noexcept {
  return static_cast<std::uint8_t>(kOpFrame | ((delta & 0x3FU) << 2U));
}
/// op byte of an encode record in value mode `mode` (0..3).
constexpr std::uint8_t encode_op(unsigned mode) noexcept {
  return static_cast<std::uint8_t>(kOpEncode | ((mode & 3U) << 2U));
}

}  // namespace iwpgpe::fuzz::cbi_format
