// tests/fuzz/fuzz_support.hpp — what every fuzz target shares: the libFuzzer
// entry point's declaration, the contract check and a reader that turns the
// fuzzer's bytes into values.
//
// A target is built two ways (tests/fuzz/CMakeLists.txt): with clang and
// -fsanitize=fuzzer in the `fuzz` preset, and with the project's compiler
// and regression_main.cpp in every other host build, where it replays the
// seed corpus and the kept crashing inputs as ctests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

/// A violated contract: report it and trap, so that libFuzzer records the
/// input as a crash and the regression driver's test fails.
#define IWPGPE_FUZZ_CHECK(cond)                                                                 \
  do {                                                                                          \
    if (!(cond)) {                                                                              \
      std::fprintf(stderr, "%s:%d: contract violated: %s\n", __FILE__, __LINE__, #cond);        \
      std::fflush(stderr);                                                                      \
      __builtin_trap();                                                                         \
    }                                                                                           \
  } while (0)

namespace iwpgpe::fuzz {

/// Consumes the fuzzer's bytes front to back; past the end every read gives
/// zeros, so a target never needs to check the remaining size.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  bool empty() const noexcept { return pos_ >= size_; }
  std::size_t remaining() const noexcept { return pos_ < size_ ? size_ - pos_ : 0U; }

  std::uint8_t u8() noexcept { return pos_ < size_ ? data_[pos_++] : std::uint8_t{0}; }
  std::uint16_t u16() noexcept {
    const unsigned lo = u8();
    const unsigned hi = u8();
    return static_cast<std::uint16_t>(lo | (hi << 8U));
  }
  std::uint32_t u32() noexcept {
    std::uint32_t v = 0;
    for (unsigned i = 0; i < 4U; ++i) { v |= static_cast<std::uint32_t>(u8()) << (8U * i); }
    return v;
  }
  std::uint64_t u64() noexcept {
    const std::uint64_t lo = u32();
    const std::uint64_t hi = u32();
    return lo | (hi << 32U);
  }
  std::int32_t i32() noexcept {
    std::int32_t v;
    const std::uint32_t u = u32();
    std::memcpy(&v, &u, sizeof v);
    return v;
  }
  /// A float from its 4 bytes (any bit pattern: NaN, Inf, subnormal).
  float f32_bits() noexcept {
    float v;
    const std::uint32_t u = u32();
    std::memcpy(&v, &u, sizeof v);
    return v;
  }
  double f64_bits() noexcept {
    double v;
    const std::uint64_t u = u64();
    std::memcpy(&v, &u, sizeof v);
    return v;
  }
  /// Copies up to n bytes into out (the rest of out[0..n) zeroed).
  void bytes(std::uint8_t* out, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) { out[i] = u8(); }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Appends bytes to a buffer (the seed generator writes the inputs the
/// targets read). Silently stops at the capacity.
class Writer {
 public:
  Writer(std::uint8_t* out, std::size_t capacity) noexcept : out_(out), capacity_(capacity) {}
  std::size_t size() const noexcept { return size_; }
  void u8(std::uint8_t v) noexcept {
    if (size_ < capacity_) { out_[size_++] = v; }
  }
  void u16(std::uint16_t v) noexcept {
    u8(static_cast<std::uint8_t>(v & 0xFFU));
    u8(static_cast<std::uint8_t>(v >> 8U));
  }
  void u32(std::uint32_t v) noexcept {
    for (unsigned i = 0; i < 4U; ++i) { u8(static_cast<std::uint8_t>((v >> (8U * i)) & 0xFFU)); }
  }
  void u64(std::uint64_t v) noexcept {
    u32(static_cast<std::uint32_t>(v & 0xFFFFFFFFU));
    u32(static_cast<std::uint32_t>(v >> 32U));
  }
  void f32_bits(float v) noexcept {
    std::uint32_t u;
    std::memcpy(&u, &v, sizeof u);
    u32(u);
  }
  void f64_bits(double v) noexcept {
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    u64(u);
  }
  void bytes(const std::uint8_t* p, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) { u8(p[i]); }
  }

 private:
  std::uint8_t* out_;
  std::size_t capacity_;
  std::size_t size_ = 0;
};

}  // namespace iwpgpe::fuzz
