// iwpgpe/rng.hpp — a portable, seedable random source whose output depends
// only on the seed: never on the standard library's implementation-defined
// distributions. Host and microcontroller draw the same theta for the same
// seed (bit-identical integers; normals equal within libm's rounding).
//
// Pcg32: PCG-XSH-RR 64/32 (M. E. O'Neill, "PCG: A Family of Simple Fast
//   Space-Efficient Statistically Good Algorithms for Random Number
//   Generation", HMC-CS-2014-0905). 16 bytes of state, period 2^64 per stream.
// NormalSampler: Box–Muller transform (constant cost, no rejection loop, so
//   the cost of a draw is data-independent), caching the second deviate.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace iwpgpe {

class Pcg32 {
 public:
  /// Seeds the generator: `seed` picks the start state, `stream` one of 2^63
  /// independent sequences. Same (seed, stream) ⇒ same sequence everywhere.
  /// Cannot fail. O(1).
  constexpr explicit Pcg32(std::uint64_t seed = 0x853c49e6748fea9bULL,
                           std::uint64_t stream = 0xda3e39cb94b95bdbULL) noexcept
      : state_(0U), increment_((stream << 1U) | 1U) {
    next_u32();
    state_ += seed;
    next_u32();
  }

  /// Next 32 uniformly distributed bits. Cannot fail. O(1), ~10 integer ops.
  constexpr std::uint32_t next_u32() noexcept {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + increment_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18U) ^ old) >> 27U);
    const auto rot = static_cast<std::uint32_t>(old >> 59U);
    return (xorshifted >> rot) | (xorshifted << ((0U - rot) & 31U));
  }

  /// Uniform on (0, 1], exactly representable in Scalar (24 bits for float,
  /// 32 bits for double), so the value is the same on every IEEE-754 target.
  /// Cannot fail. O(1).
  template <typename Scalar>
  constexpr Scalar uniform_open_closed() noexcept {
    if constexpr (sizeof(Scalar) <= 4) {
      const std::uint32_t top24 = next_u32() >> 8U;
      return static_cast<Scalar>(top24 + 1U) * static_cast<Scalar>(1.0 / 16777216.0);
    } else {
      const std::uint64_t bits = next_u32();
      return static_cast<Scalar>(bits + 1U) * static_cast<Scalar>(1.0 / 4294967296.0);
    }
  }

  /// Uniform on [0, 1), exactly representable in Scalar. Cannot fail. O(1).
  template <typename Scalar>
  constexpr Scalar uniform_closed_open() noexcept {
    return static_cast<Scalar>(1) - uniform_open_closed<Scalar>();
  }

  /// Raw state, for checkpointing: restoring (state, increment) resumes the
  /// sequence exactly. Cannot fail. O(1).
  constexpr std::uint64_t state() const noexcept { return state_; }
  constexpr std::uint64_t increment() const noexcept { return increment_; }
  static constexpr Pcg32 from_raw(std::uint64_t state, std::uint64_t increment) noexcept {
    Pcg32 g;
    g.state_ = state;
    g.increment_ = increment | 1U;
    return g;
  }

 private:
  std::uint64_t state_;
  std::uint64_t increment_;
};

/// Standard normal deviates N(0, 1) from a Pcg32, by Box–Muller.
/// Memory: the generator (16 bytes) + one cached deviate.
template <typename Scalar>
class NormalSampler {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");

 public:
  constexpr explicit NormalSampler(Pcg32 generator = Pcg32{}) noexcept : generator_(generator) {}

  /// A bound on |next()| with room to spare: a deviate beyond it (in a
  /// checkpoint) cannot have come from a sampler.
  static constexpr Scalar kMaxAbsDeviate = 8;

  /// One N(0,1) deviate. Always finite (|z| ≤ 5.8 for float, ≤ 6.7 for
  /// double, the largest Box–Muller radius √(−2 ln u) from the grid of
  /// uniforms u ≥ 2⁻²⁴ / 2⁻³²; see kMaxAbsDeviate).
  /// Cannot fail. Cost: every second call one log, sqrt, sin and cos.
  Scalar next() noexcept {
    if (has_cached_) {
      has_cached_ = false;
      return cached_;
    }
    constexpr Scalar kTwoPi = static_cast<Scalar>(6.283185307179586476925286766559);
    const Scalar u1 = generator_.uniform_open_closed<Scalar>();   // (0,1]: log finite
    const Scalar u2 = generator_.uniform_closed_open<Scalar>();
    const Scalar radius = std::sqrt(static_cast<Scalar>(-2) * std::log(u1));
    const Scalar angle = kTwoPi * u2;
    cached_ = radius * std::sin(angle);
    has_cached_ = true;
    return radius * std::cos(angle);
  }

  /// The cached second deviate of the last Box–Muller pair and whether it is
  /// pending, for checkpointing: from_raw(generator(), cached(), has_cached())
  /// continues the sequence exactly. Cannot fail. O(1).
  Scalar cached() const noexcept { return cached_; }
  bool has_cached() const noexcept { return has_cached_; }
  static NormalSampler from_raw(Pcg32 generator, Scalar cached, bool has_cached) noexcept {
    NormalSampler n(generator);
    n.cached_ = cached;
    n.has_cached_ = has_cached;
    return n;
  }

  /// Forgets the cached deviate so the next draw starts a fresh pair.
  void reset_cache() noexcept { has_cached_ = false; }
  Pcg32& generator() noexcept { return generator_; }
  const Pcg32& generator() const noexcept { return generator_; }

 private:
  Pcg32 generator_;
  Scalar cached_ = 0;
  bool has_cached_ = false;
};

}  // namespace iwpgpe
