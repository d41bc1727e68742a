// iwpgpe/control/input_guard.hpp — per-tick validity checks on the
// controller input: finiteness, plausibility (readings beyond the joint
// limits by a margin, absurd speeds), staleness (sequence number / timestamp
// that does not advance) and the missed-tick watchdog (a jump of either).
#pragma once

#include <cmath>
#include <cstdint>

#include "iwpgpe/control/control_io.hpp"
#include "iwpgpe/finite.hpp"
#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/detail/unroll.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// True if a guard status means the readings themselves cannot be used
/// (for feedback or as a posture): non-finite or implausible. O(1).
constexpr bool readings_unusable(Status guard_status) noexcept {
  return guard_status == Status::kNonFiniteInput || guard_status == Status::kOutOfRange;
}

template <typename Scalar, int J, int M>
class InputGuard {
 public:
  using Input = ControlInput<Scalar, J, M>;
  using Config = ControllerConfig<Scalar, J>;

  /// Forgets the previous sample: the next check() accepts any sequence and
  /// timestamp. Cannot fail. O(1).
  void reset() noexcept { has_previous_ = false; }

  /// Checks `in` against the previous sample and remembers it. Returns, in
  /// this order of precedence: kNonFiniteInput (NaN/Inf anywhere: a torque
  /// reading only where its torque_valid bit is set),
  /// kOutOfRange (a position reading outside [position_min − margin,
  /// position_max + margin] or |ψ̇| > reading_velocity_max_rad_s), kStaleInput
  /// (sequence or timestamp did not advance), kWatchdog (sequence jumped by
  /// more than 1 + max_missed_ticks, or timestamp by more than
  /// watchdog_timeout_s), kDisabled (enable off), else kOk. A sample with a
  /// non-finite timestamp is not remembered; every other one is (a NaN
  /// joint value does not make the next good sample look like a missed
  /// tick, and one corrupt sequence/timestamp costs at most two ticks).
  /// Sequence numbers wrap (differences are taken modulo 2^32; ≥ 2^31
  /// counts as going back). Cannot fail otherwise. O(J + M).
  Status check(const Input& in, const Config& c) noexcept;

  /// The periods the last check()ed sample stands for: 1 + the ticks the
  /// sequence skipped (≤ 1 + max_missed_ticks) when check_sequence is on and
  /// the sample passed the sequence checks; 1 otherwise (the first sample,
  /// any failure, sequence unchecked). The tracking monitor's consistency
  /// check takes Δt = elapsed_ticks() · period_s. Cannot fail. O(1).
  std::uint32_t elapsed_ticks() const noexcept { return elapsed_ticks_; }

 private:
  static bool plausible(const Input& in, const Config& c) noexcept {
    const Scalar margin_rad = c.reading_margin_rad;
    const Scalar speed_max_rad_s = c.reading_velocity_max_rad_s;
    bool ok = true;
    IWPGPE_UNROLL
    for (int i = 0; i < J; ++i) {  // no early exit: the same work for every sample
      const Scalar q = in.position_rad[i];
      ok = ok && q >= c.position_min_rad[i] - margin_rad && q <= c.position_max_rad[i] + margin_rad &&
           std::abs(in.velocity_rad_s[i]) <= speed_max_rad_s;
    }
    return ok;
  }

  bool has_previous_ = false;
  std::uint32_t elapsed_ticks_ = 1;
  std::uint32_t previous_sequence_ = 0;
  double previous_timestamp_s_ = 0;
};

// Member definitions out of the class, not inline: users of the shapes declared extern template below link the
// archive's copy (see pgpe_learner.hpp).

template <typename Scalar, int J, int M>
Status InputGuard<Scalar, J, M>::check(const Input& in, const Config& c) noexcept {
  elapsed_ticks_ = 1;
  if (!finite_double(in.timestamp_s)) { return Status::kNonFiniteInput; }
  bool torque_finite = true;  // only the measured joints (torque_valid)
  if (in.torque_valid != 0U) {
    IWPGPE_UNROLL
    for (int i = 0; i < J; ++i) {
      torque_finite = torque_finite && (((in.torque_valid >> i) & 1U) == 0U || std::isfinite(in.torque_Nm[i]));
    }
  }
  // A plausible reading is finite (a NaN or ±Inf fails every comparison of
  // plausible()), so the position and velocity readings' own finiteness
  // test runs only for a reading plausible() refuses: the same answer.
  const bool in_range = plausible(in, c);
  const bool values_finite = all_finite(in.measurement) && torque_finite &&
                             (in_range || (all_finite(in.position_rad) && all_finite(in.velocity_rad_s)));
  Status s = Status::kOk;
  if (has_previous_) {
    const std::uint32_t dseq = in.sequence - previous_sequence_;  // modulo 2^32
    // One double subtraction (the clock stays exact after hours), then the
    // comparisons in Scalar: on a single-precision FPU each double
    // comparison is a soft-float call, and a period-sized difference loses
    // nothing in float.
    // (On a single-precision FPU by its bits, difference_as: the same value.)
    const auto dt = difference_as<Scalar>(in.timestamp_s, previous_timestamp_s_);
    const bool seq_stale = c.check_sequence && (dseq == 0U || dseq >= 0x80000000U);
    const bool time_stale = c.check_timestamp && !(dt > 0);
    // dseq ≥ 1 here, so dseq − 1 cannot wrap (max_missed_ticks may be large).
    const bool seq_jump = c.check_sequence && !seq_stale && dseq - 1U > c.max_missed_ticks;
    const bool time_jump = c.check_timestamp && !time_stale && dt > c.watchdog_timeout_s;
    if (seq_stale || time_stale) {
      s = Status::kStaleInput;
    } else if (seq_jump || time_jump) {
      s = Status::kWatchdog;
    } else if (c.check_sequence) {
      elapsed_ticks_ = dseq;  // 1 + the ticks missed, ≤ 1 + max_missed_ticks
    }
  }
  has_previous_ = true;
  previous_sequence_ = in.sequence;
  previous_timestamp_s_ = in.timestamp_s;
  if (!values_finite) {
    s = Status::kNonFiniteInput;
  } else if (!in_range) {
    s = Status::kOutOfRange;
  } else if (s == Status::kOk && !in.enable) {
    s = Status::kDisabled;
  }
  return s;
}

// The robot's shape (5 joints), compiled once into the iwpgpe::control archive
// (src/control/instantiations.cpp): users of exactly these types link that
// object code instead of instantiating it again.
// Measurements: 3 for reaching (the hand position), 4 for cart-pole (its state).
extern template class InputGuard<float, 5, 3>;
extern template class InputGuard<double, 5, 3>;
extern template class InputGuard<float, 5, 4>;
extern template class InputGuard<double, 5, 4>;

}  // namespace iwpgpe::control
