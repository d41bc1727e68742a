// tests/fuzz/checkpoint_format.hpp — the byte format fuzz_checkpoint_load
// reads (and make_seeds.cpp writes).
//
// Byte 0, the setup:
//   bits 0–2  the loader: 0 PgpeLearner<float, 55, 64> (the C ABI's reaching
//             learner), 1 PgpeLearner<double, 55, 64>, 2 PgpeLearner<float,
//             55, 64, 0> (no generation store), 3 PgpeLearner<double, 4, 8,
//             4> (small: mutations land in fields), 4 ReinforceLearner<float,
//             11, 5, 16>, 5 ReinforceLearner<double, 2, 2, 4> (small), 6 the
//             C ABI, reaching (iwpgpe_load), 7 the C ABI, cart-pole;
//   bits 3–4  the mode: 0 raw (the rest of the input is the blob), 1 blob with
//             its CRC recomputed (the rest of the input is the blob; when it
//             is at least the checkpoint size, bytes [size−4, size) of the
//             checkpoint's length get the CRC of what precedes them), 2
//             patches to a valid base blob, then the CRC recomputed, 3 the
//             same patches without recomputing the CRC;
//   bits 5–6  the base state (modes 2 and 3) and the state of the learner
//             loaded into: 0 trained with the default configuration (a
//             rollout pending when saved), 1 trained with other options
//             (symmetric pairs, adaptive window / REINFORCE without σ
//             learning; C ABI: the paper configuration), 2 fresh;
//   bit 7     also run the C ABI's save/size entry points with odd arguments.
// Modes 2 and 3, after byte 0: a size choice (u8 % 4: 0 the checkpoint's
// size, 1 truncated to u16 % size bytes, 2 extended by 1 + u8 bytes of 0xA5,
// 3 the checkpoint's size), then patches to the end of the input: offset
// (u24 % size), length (1 + u8 % 16), that many bytes.
#pragma once

#include <cstdint>

namespace iwpgpe::fuzz::checkpoint_format {

inline constexpr int kLoaderCount = 8;
inline constexpr std::uint8_t kModeRaw = 0;
inline constexpr std::uint8_t kModeBlobCrcFixed = 1;
inline constexpr std::uint8_t kModePatchCrcFixed = 2;
inline constexpr std::uint8_t kModePatch = 3;
inline constexpr int kBaseCount = 3;

inline constexpr std::uint8_t kSizeExact = 0;
inline constexpr std::uint8_t kSizeTruncated = 1;
inline constexpr std::uint8_t kSizeExtended = 2;

constexpr std::uint8_t setup(int loader, unsigned mode, int base, bool abi_extras = false) noexcept {
  return static_cast<std::uint8_t>((static_cast<unsigned>(loader) & 7U) | ((mode & 3U) << 3U) |
                                   ((static_cast<unsigned>(base) & 3U) << 5U) | (abi_extras ? 0x80U : 0U));
}

}  // namespace iwpgpe::fuzz::checkpoint_format
