// iwpgpe/crc32.hpp — CRC-32 (IEEE 802.3 / zlib / PNG: reflected polynomial
// 0xEDB88320, initial value and final XOR 0xFFFFFFFF; check value of the
// nine ASCII bytes "123456789" is 0xCBF43926).
//
// Used by the learner checkpoints (iwpgpe/checkpoint.hpp) and by the storage
// backends in port/. Nibble-table implementation: 64 bytes of constant
// table, two table look-ups per byte, no heap, constexpr.
#pragma once

#include <cstddef>
#include <cstdint>

namespace iwpgpe {

/// Streaming CRC-32. Start with kCrc32Initial, feed bytes with crc32_update()
/// in any number of pieces, finish with crc32_finish(). Cannot fail.
constexpr std::uint32_t kCrc32Initial = 0xFFFFFFFFU;

namespace detail {
/// The 16 nibble remainders, in .rodata once (a table local to the function
/// is rebuilt on the stack at every call by GCC -Os).
inline constexpr std::uint32_t kCrc32Nibbles[16] = {
    0x00000000U, 0x1DB71064U, 0x3B6E20C8U, 0x26D930ACU, 0x76DC4190U, 0x6B6B51F4U, 0x4DB26158U, 0x5005713CU,
    0xEDB88320U, 0xF00F9344U, 0xD6D6A3E8U, 0xCB61B38CU, 0x9B64C2B0U, 0x86D3D2D4U, 0xA00AE278U, 0xBDBDF21CU};
}  // namespace detail

/// Feeds `size` bytes. `data` may be null only when size is 0. Cannot fail.
/// Cost: O(size), about 10 integer operations per byte; no memory.
constexpr std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* data, std::size_t size) noexcept {
  constexpr const std::uint32_t* kTable = detail::kCrc32Nibbles;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    crc = (crc >> 4U) ^ kTable[crc & 0x0FU];
    crc = (crc >> 4U) ^ kTable[crc & 0x0FU];
  }
  return crc;
}

/// The final CRC value of a stream fed since kCrc32Initial. Cannot fail. O(1).
constexpr std::uint32_t crc32_finish(std::uint32_t crc) noexcept { return crc ^ 0xFFFFFFFFU; }

/// CRC-32 of one buffer. Cannot fail. O(size).
constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t size) noexcept {
  return crc32_finish(crc32_update(kCrc32Initial, data, size));
}

}  // namespace iwpgpe
