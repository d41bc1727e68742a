// iwpgpe/checkpoint.hpp — the checkpoint format shared by every learner:
// a fixed-size, versioned, little-endian blob, sealed by a CRC-32.
//
//   offset  bytes  field
//   0       4      magic 0x43505749 ("IWPC" in memory order)
//   4       2      format version (kFormatVersion)
//   6       1      learner kind (1 = PgpeLearner, 2 = ReinforceLearner)
//   7       1      bytes per scalar (4 = float, 8 = double)
//   8       2      dimension 0: P (PGPE) or F (REINFORCE)
//   10      2      dimension 1: 0 (PGPE) or A (REINFORCE)
//   12      2      capacity: ring capacity (PGPE) or batch capacity (REINFORCE)
//   14      2      generation capacity (PGPE), 0 (REINFORCE)
//   16      4      total size in bytes, trailer included
//   20      4      reserved, zero
//   24      …      the learner's state (pgpe_checkpoint.hpp, reinforce_checkpoint.hpp)
//   size−4  4      CRC-32 (iwpgpe/crc32.hpp) of bytes [0, size−4)
//
// Bytes 6..15 are the signature: a host double checkpoint and a Cortex-M
// float one of the same task differ in byte 7, a reaching and a cart-pole
// one in bytes 8..9. Every integer is little-endian, every scalar its IEEE-754
// bit pattern little-endian, every bool one byte 0 or 1; unused ring slots
// are written as zeros, so save → load → save gives identical bytes.
//
// Loading checks, in this order: at least a header (kTruncated), the magic
// (kCorruptData), the version (kVersionMismatch), the signature
// (kShapeMismatch), the total size (kTruncated if fewer bytes were given),
// the CRC (kCorruptData), then every field's range and the consistency of the
// state (kCorruptData). Nothing here allocates, throws or blocks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "iwpgpe/crc32.hpp"
#include "iwpgpe/pgpe_schema.h"
#include "iwpgpe/status.hpp"

namespace iwpgpe::checkpoint {

constexpr std::uint32_t kMagic = 0x43505749U;
/// 2: the learner's config gained the recursive step, the step-size path
/// and per-feature τ₀ fields, its state the path and the previous step.
/// 3: the status counters take a fixed block of kCounterSlots (a new status
/// code no longer moves anything; a file of another status count is a
/// version mismatch; kDriveMismatch came with it).
/// 3 + n: the learner's config gained the n rows of
/// IWPGPE_PGPE_TABLE_LATER (iwpgpe/pgpe_schema.h), one version each, so a
/// new option needs no hand-written bump; any other change bumps the 3.
/// REINFORCE shares the header, so its version follows too.
constexpr std::uint16_t kFormatVersion = static_cast<std::uint16_t>(3U + IWPGPE_PGPE_LATER_ROWS);
constexpr std::size_t kHeaderBytes = 24U;
constexpr std::size_t kTrailerBytes = 4U;

enum class LearnerKind : std::uint8_t { kPgpe = 1, kReinforce = 2 };

/// What a blob was written by: the learner family, the scalar type and the
/// compile-time shape. Two learners may exchange checkpoints iff equal.
struct Signature {
  LearnerKind kind = LearnerKind::kPgpe;
  std::uint8_t scalar_bytes = 0;
  std::uint16_t dimension0 = 0;
  std::uint16_t dimension1 = 0;
  std::uint16_t capacity = 0;
  std::uint16_t generation_capacity = 0;

  constexpr bool operator==(const Signature& o) const noexcept {
    return kind == o.kind && scalar_bytes == o.scalar_bytes && dimension0 == o.dimension0 &&
           dimension1 == o.dimension1 && capacity == o.capacity && generation_capacity == o.generation_capacity;
  }
};

/// Bytes a scalar of type S takes on the wire (its size: 4 or 8).
template <typename S>
constexpr std::size_t scalar_bytes() noexcept {
  static_assert(std::is_same<S, float>::value || std::is_same<S, double>::value,
                "checkpoints store IEEE-754 float or double");
  return sizeof(S);
}

/// Sequential little-endian writer over a caller's buffer. A write past the
/// end sets !ok() and writes nothing (callers size the buffer exactly, so
/// this is a programming error caught by the tests). No memory of its own.
class Writer {
 public:
  constexpr Writer(std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  void u8(std::uint8_t v) noexcept { put32(v, 1U); }
  void u16(std::uint16_t v) noexcept { put32(v, 2U); }  // n is 1, 2 or 4
  void u32(std::uint32_t v) noexcept { put32(v, 4U); }
  void u64(std::uint64_t v) noexcept { put(v, 8U); }
  void boolean(bool v) noexcept { u8(v ? 1U : 0U); }
  template <typename S>
  void real(S v) noexcept {
    if constexpr (sizeof(S) == 4) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &v, 4U);
      u32(bits);
    } else {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, 8U);
      u64(bits);
    }
  }
  /// Each of the n coefficients of an Eigen vector (or anything with
  /// operator()(int)): the bytes of n real() calls, with one room check
  /// (all or nothing) — the bulk of a checkpoint, kept cheap for the sliced
  /// save's snapshot (iwpgpe_save_begin).
  template <class V>
  void reals(const V& v, int n) noexcept {
    using S = std::remove_cv_t<std::remove_reference_t<decltype(v(0))>>;
    const std::size_t count = n > 0 ? static_cast<std::size_t>(n) : 0U;
    if (!room(count * sizeof(S))) { return; }
    std::uint8_t* d = data_ + pos_;
    for (int i = 0; i < n; ++i) {
      if constexpr (sizeof(S) == 4) {
        std::uint32_t bits = 0;
        const S x = v(i);
        std::memcpy(&bits, &x, 4U);
        d[0] = static_cast<std::uint8_t>(bits);
        d[1] = static_cast<std::uint8_t>(bits >> 8U);
        d[2] = static_cast<std::uint8_t>(bits >> 16U);
        d[3] = static_cast<std::uint8_t>(bits >> 24U);
        d += 4;
      } else {
        std::uint64_t bits = 0;
        const S x = v(i);
        std::memcpy(&bits, &x, 8U);
        const auto lo = static_cast<std::uint32_t>(bits);
        const auto hi = static_cast<std::uint32_t>(bits >> 32U);
        for (unsigned b = 0; b < 4U; ++b) {
          d[b] = static_cast<std::uint8_t>(lo >> (8U * b));
          d[4U + b] = static_cast<std::uint8_t>(hi >> (8U * b));
        }
        d += 8;
      }
    }
    pos_ += count * sizeof(S);
  }
  /// `n` zero bytes (unused slots).
  void zeros(std::size_t n) noexcept {
    if (!room(n)) { return; }
    std::memset(data_ + pos_, 0, n);
    pos_ += n;
  }

  bool ok() const noexcept { return ok_; }
  std::size_t position() const noexcept { return pos_; }

 private:
  bool room(std::size_t n) noexcept {
    if (!ok_ || n > size_ - pos_) {
      ok_ = false;
      return false;
    }
    return true;
  }
  // The same bytes as put() with 32-bit shifts: a 64-bit shift per byte is a
  // library call or a long sequence on a 32-bit core (the save's cost on the
  // Cortex-M4F: see iwpgpe_save in iwpgpe_c/iwpgpe.h).
  void put32(std::uint32_t v, std::size_t n) noexcept {
    if (!room(n)) { return; }
    std::uint8_t* const d = data_ + pos_;
    d[0] = static_cast<std::uint8_t>(v);
    if (n > 1U) { d[1] = static_cast<std::uint8_t>(v >> 8U); }
    if (n > 2U) {
      d[2] = static_cast<std::uint8_t>(v >> 16U);
      d[3] = static_cast<std::uint8_t>(v >> 24U);
    }
    pos_ += n;
  }
  void put(std::uint64_t v, std::size_t n) noexcept {
    if (!room(n)) { return; }
    for (std::size_t i = 0; i < n; ++i) { data_[pos_ + i] = static_cast<std::uint8_t>(v >> (8U * i)); }
    pos_ += n;
  }

  std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

/// Sequential little-endian reader; a read past the end returns 0 and sets
/// !ok(). Framing was checked before any reader is made, so that cannot
/// happen on a blob that passed check_frame(). No memory of its own.
class Reader {
 public:
  constexpr Reader(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  std::uint8_t u8() noexcept { return static_cast<std::uint8_t>(get(1U)); }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(get(2U)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(get(4U)); }
  std::uint64_t u64() noexcept { return get(8U); }
  /// A bool byte: sets `valid` false unless it is 0 or 1.
  bool boolean(bool& valid) noexcept {
    const std::uint8_t b = u8();
    if (b > 1U) { valid = false; }
    return b == 1U;
  }
  template <typename S>
  S real() noexcept {
    S v = 0;
    if constexpr (sizeof(S) == 4) {
      const std::uint32_t bits = u32();
      std::memcpy(&v, &bits, 4U);
    } else {
      const std::uint64_t bits = u64();
      std::memcpy(&v, &bits, 8U);
    }
    return v;
  }
  template <class V>
  void reals(V& v, int n) noexcept {
    using S = std::remove_reference_t<decltype(v(0))>;
    for (int i = 0; i < n; ++i) { v(i) = real<S>(); }
  }
  /// True iff the next `n` bytes are all zero; skips them either way.
  bool zeros(std::size_t n) noexcept {
    if (!ok_ || n > size_ - pos_) {
      ok_ = false;
      return false;
    }
    bool all_zero = true;
    for (std::size_t i = 0; i < n; ++i) { all_zero = all_zero && data_[pos_ + i] == 0U; }
    pos_ += n;
    return all_zero;
  }
  /// The next `n` bytes without consuming them (nullptr past the end).
  const std::uint8_t* peek(std::size_t n) const noexcept {
    return (!ok_ || n > size_ - pos_) ? nullptr : data_ + pos_;
  }

  bool ok() const noexcept { return ok_; }
  std::size_t position() const noexcept { return pos_; }

 private:
  std::uint64_t get(std::size_t n) noexcept {
    if (!ok_ || n > size_ - pos_) {
      ok_ = false;
      return 0U;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) { v |= static_cast<std::uint64_t>(data_[pos_ + i]) << (8U * i); }
    pos_ += n;
    return v;
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

/// Writes the 24-byte header for a blob of `total_size` bytes. Cannot fail
/// when the writer has room (callers check w.ok()). O(1).
inline void write_header(Writer& w, const Signature& s, std::size_t total_size) noexcept {
  w.u32(kMagic);
  w.u16(kFormatVersion);
  w.u8(static_cast<std::uint8_t>(s.kind));
  w.u8(s.scalar_bytes);
  w.u16(s.dimension0);
  w.u16(s.dimension1);
  w.u16(s.capacity);
  w.u16(s.generation_capacity);
  w.u32(static_cast<std::uint32_t>(total_size));
  w.u32(0U);
}

/// Writes the CRC-32 of bytes [0, total_size − 4) into the last 4 bytes.
/// Precondition: total_size ≥ kHeaderBytes + kTrailerBytes. O(total_size).
inline void seal(std::uint8_t* data, std::size_t total_size) noexcept {
  const std::uint32_t crc = crc32(data, total_size - kTrailerBytes);
  for (std::size_t i = 0; i < 4U; ++i) { data[total_size - kTrailerBytes + i] = static_cast<std::uint8_t>(crc >> (8U * i)); }
}

/// Reads a blob's signature without checking anything beyond its length
/// (e.g. to tell a double checkpoint from a float one). Fails with
/// kTruncated (fewer than kHeaderBytes) or kCorruptData (bad magic). O(1).
inline Status read_signature(const std::uint8_t* data, std::size_t size, Signature& out) noexcept {
  if (data == nullptr || size < kHeaderBytes) { return Status::kTruncated; }
  Reader r(data, size);
  if (r.u32() != kMagic) { return Status::kCorruptData; }
  (void)r.u16();
  out.kind = static_cast<LearnerKind>(r.u8());
  out.scalar_bytes = r.u8();
  out.dimension0 = r.u16();
  out.dimension1 = r.u16();
  out.capacity = r.u16();
  out.generation_capacity = r.u16();
  return Status::kOk;
}

/// Checks the framing of `size` bytes against what a learner with signature
/// `expected` writes (`expected_size` bytes): header, magic, version,
/// signature, size, reserved field and CRC, in the order of the file
/// comment. On kOk the first expected_size bytes are a sealed blob of this
/// learner (extra bytes after it are ignored). Cannot modify anything.
/// O(size) (the CRC).
inline Status check_frame(const std::uint8_t* data, std::size_t size, const Signature& expected,
                          std::size_t expected_size) noexcept {
  Signature s;
  const Status read = read_signature(data, size, s);
  if (read != Status::kOk) { return read; }
  Reader r(data, size);
  (void)r.u32();
  if (r.u16() != kFormatVersion) { return Status::kVersionMismatch; }
  if (!(s == expected)) { return Status::kShapeMismatch; }
  for (int i = 0; i < 5; ++i) { (void)r.u16(); }
  const std::uint32_t total = r.u32();
  if (total != expected_size) { return Status::kCorruptData; }
  if (size < expected_size) { return Status::kTruncated; }
  if (r.u32() != 0U) { return Status::kCorruptData; }
  Reader trailer(data + expected_size - kTrailerBytes, kTrailerBytes);
  if (trailer.u32() != crc32(data, expected_size - kTrailerBytes)) { return Status::kCorruptData; }
  return Status::kOk;
}

/// The StatusCounters block: a count byte (kStatusCount of the writer),
/// then kCounterSlots u32, the unused ones zero. Fixed, so that a new status
/// code changes neither the size nor the layout of anything after it; a
/// file written with another number of codes is refused as a version.
constexpr std::size_t kCounterSlots = 32U;
static_assert(kStatusCount <= kCounterSlots, "more status codes than checkpoint counter slots: bump kFormatVersion");
constexpr std::size_t kCountersBytes = 1U + 4U * kCounterSlots;

/// Writes the counter block of `c`. Cannot fail. O(kCounterSlots).
inline void write_counters(Writer& w, const StatusCounters& c) noexcept {
  w.u8(static_cast<std::uint8_t>(kStatusCount));
  for (std::size_t i = 0; i < kCounterSlots; ++i) {
    w.u32(i < kStatusCount ? c.count(static_cast<Status>(i)) : 0U);
  }
}

/// Reads a counter block into `counts`. kVersionMismatch: written by a
/// library with another number of status codes (its counters do not map
/// onto ours; a loaded file must save back to the same bytes). kCorruptData:
/// a count above kCounterSlots or a non-zero unused slot. O(kCounterSlots).
inline Status read_counters(Reader& r, std::uint32_t (&counts)[kStatusCount]) noexcept {
  const std::size_t n = r.u8();
  bool unused_zero = true;
  for (std::size_t i = 0; i < kCounterSlots; ++i) {
    const std::uint32_t v = r.u32();
    if (i < kStatusCount) { counts[i] = v; }
    unused_zero = unused_zero && (i < n || v == 0U);
  }
  if (n > kCounterSlots || !unused_zero) { return Status::kCorruptData; }
  return n != kStatusCount ? Status::kVersionMismatch : Status::kOk;
}

}  // namespace iwpgpe::checkpoint
