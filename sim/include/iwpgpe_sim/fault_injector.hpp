// iwpgpe_sim/fault_injector.hpp — faults injected into the simulated loop,
// between the plant and the controller: on the sample the controller reads
// (sense), on the torque the plant receives (actuate) and on the plant's
// state after its step (constrain). A schedule of at most Capacity faults,
// each active on the ticks [start_tick, start_tick + duration_ticks), given
// one by one (add) or drawn from a seed (randomize). Deterministic: the same
// schedule and the same clean samples give the same corrupted ones.
//
// One tick of a loop with faults (tick k, `in` the clean sample of tick k):
//   if (inj.sense(k, in)) ctl.tick(in, out); else ctl.tick_without_input(out);
//   inj.actuate(k, out.torque_Nm, tau);  plant.step(tau);
//   if (inj.constrain(k, q, qd)) plant.reset(q, qd);   // q, qd: the plant's state
//
// Heap-free, exception-free; every function O(Capacity + J + M), no memory.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::sim {

enum class FaultKind : std::uint8_t {
  kDropout,           ///< no sample arrives (tick without input); the stream's sequence runs on meanwhile
  kRepeatedSample,    ///< the last delivered sample arrives again: sequence, timestamp and values stand still
  kNanBurst,          ///< NaN in one component of `channel`
  kStuckSensor,       ///< one joint's reading (`channel`) frozen at the last value delivered before the fault
  kTorqueSaturation,  ///< one joint receives clamp(torque_gain · τ, ±torque_limit_Nm)
  kJointLimp,         ///< one joint receives no torque: it moves only under gravity, coupling and friction
  kJointLocked,       ///< one joint receives no torque and stays where it was (a brake): q̇ = 0
};
constexpr int kFaultKindCount = 7;

/// Which reading a sensing fault corrupts.
enum class Channel : std::uint8_t {
  kPosition,             ///< ψ_index
  kVelocity,             ///< ψ̇_index
  kPositionAndVelocity,  ///< both (kStuckSensor, kNanBurst)
  kMeasurement,          ///< the task measurement m_index (kNanBurst only)
};

template <typename Scalar>
struct FaultSpec {
  FaultKind kind = FaultKind::kDropout;
  std::uint32_t start_tick = 0;
  std::uint32_t duration_ticks = 1;  ///< ≥ 1; start_tick + duration_ticks must not wrap
  int index = 0;                     ///< the joint, or the measurement component (kMeasurement)
  Channel channel = Channel::kPosition;
  Scalar torque_gain = 0;            ///< kTorqueSaturation: ∈ [0, 1]
  Scalar torque_limit_Nm = std::numeric_limits<Scalar>::infinity();  ///< kTorqueSaturation: ≥ 0 (+Inf: no limit)

  /// True on the ticks [start_tick, start_tick + duration_ticks). O(1).
  constexpr bool active(std::uint32_t tick) const noexcept {
    return tick >= start_tick && tick - start_tick < duration_ticks;
  }
};

/// What randomize() draws from: `count` faults, kinds uniform over
/// `kind_mask` (bit k = FaultKind k), starts uniform in [first_tick,
/// first_tick + horizon_ticks), durations uniform in [min, max], joint,
/// component and channel uniform over the valid ones, saturation gain
/// uniform in [0, max_torque_gain] and limit uniform in [0, max_torque_limit_Nm].
template <typename Scalar>
struct RandomFaults {
  std::uint32_t count = 8;
  std::uint32_t kind_mask = (1U << kFaultKindCount) - 1U;
  std::uint32_t first_tick = 0;
  std::uint32_t horizon_ticks = 100000;
  std::uint32_t min_duration_ticks = 1;
  std::uint32_t max_duration_ticks = 500;
  Scalar max_torque_gain = static_cast<Scalar>(0.05);
  Scalar max_torque_limit_Nm = 1;
};

template <typename Scalar, int J, int M, std::size_t Capacity = 32>
class FaultInjector {
 public:
  static_assert(J > 0 && M > 0 && Capacity > 0, "empty injector");
  using Spec = FaultSpec<Scalar>;
  using JointVector = Eigen::Matrix<Scalar, J, 1>;

  /// Schedules `f`. kInvalidConfig: index outside the joints (or the
  /// measurement components for kMeasurement), a channel the kind does not
  /// use, duration 0 or wrapping past 2^32, gain outside [0, 1], a NaN or
  /// negative limit. kOutOfRange: Capacity faults already scheduled. On
  /// failure nothing changes. O(1).
  Status add(const Spec& f) noexcept {
    if (!valid(f)) { return Status::kInvalidConfig; }
    if (count_ == Capacity) { return Status::kOutOfRange; }
    slots_[count_++] = Slot{f};
    return Status::kOk;
  }

  /// Replaces the schedule by `r.count` faults drawn from `seed` (same seed
  /// and r ⇒ same schedule). kInvalidConfig (nothing changes): count above
  /// Capacity, no kind in kind_mask, min > max or min = 0 duration, a range
  /// that wraps, a gain outside [0, 1] or a negative limit. O(count).
  Status randomize(std::uint64_t seed, const RandomFaults<Scalar>& r) noexcept {
    const std::uint32_t kinds = r.kind_mask & ((1U << kFaultKindCount) - 1U);
    if (r.count > Capacity || kinds == 0U || r.min_duration_ticks == 0U || r.min_duration_ticks > r.max_duration_ticks ||
        r.horizon_ticks == 0U || UINT32_MAX - r.first_tick < r.horizon_ticks ||
        UINT32_MAX - (r.first_tick + r.horizon_ticks) < r.max_duration_ticks ||
        !(r.max_torque_gain >= 0 && r.max_torque_gain <= 1) || !(r.max_torque_limit_Nm >= 0)) {
      return Status::kInvalidConfig;
    }
    Pcg32 rng(seed);
    clear();
    while (count_ < r.count) {
      Spec f;
      std::uint32_t k = rng.next_u32() % static_cast<std::uint32_t>(kFaultKindCount);
      while ((kinds & (1U << k)) == 0U) { k = (k + 1U) % static_cast<std::uint32_t>(kFaultKindCount); }
      f.kind = static_cast<FaultKind>(k);
      f.start_tick = r.first_tick + rng.next_u32() % r.horizon_ticks;
      f.duration_ticks = r.min_duration_ticks + rng.next_u32() % (r.max_duration_ticks - r.min_duration_ticks + 1U);
      f.index = static_cast<int>(rng.next_u32() % static_cast<std::uint32_t>(J));
      const std::uint32_t c = rng.next_u32() % (f.kind == FaultKind::kNanBurst ? 4U : 3U);
      f.channel = static_cast<Channel>(c);
      if (f.channel == Channel::kMeasurement) { f.index = static_cast<int>(rng.next_u32() % static_cast<std::uint32_t>(M)); }
      f.torque_gain = r.max_torque_gain * rng.uniform_closed_open<Scalar>();
      f.torque_limit_Nm = r.max_torque_limit_Nm * rng.uniform_closed_open<Scalar>();
      slots_[count_++] = Slot{f};
    }
    return Status::kOk;
  }

  /// Forgets the schedule and every latched value. O(1).
  void clear() noexcept { count_ = 0; has_last_ = false; }
  std::size_t size() const noexcept { return count_; }
  /// The i-th scheduled fault, i < size(). O(1).
  const Spec& fault(std::size_t i) const noexcept { return slots_[i].spec; }
  /// True if any fault is active at `tick`. O(size()).
  bool any_active(std::uint32_t tick) const noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      if (slots_[i].spec.active(tick)) { return true; }
    }
    return false;
  }

  /// Applies the sensing faults active at `tick` to the clean sample `in`
  /// (any struct with sequence, timestamp_s, position_rad, velocity_rad_s,
  /// measurement; `enable` is the operator's and is left alone). Returns
  /// false if no sample arrives (kDropout). A repeated sample wins over the
  /// value faults; a stuck reading is the last value delivered before its
  /// fault began, a NaN burst overrides it. Call once per tick, ticks in
  /// increasing order. Cannot fail. O(size() + J + M).
  template <class Input>
  bool sense(std::uint32_t tick, Input& in) noexcept {
    bool repeat = false;
    for (std::size_t i = 0; i < count_; ++i) {
      Slot& s = slots_[i];
      if (!s.spec.active(tick)) {
        s.latched = false;
        continue;
      }
      if (s.spec.kind == FaultKind::kDropout) { return false; }
      repeat = repeat || s.spec.kind == FaultKind::kRepeatedSample;
    }
    if (repeat && has_last_) {
      in.sequence = last_sequence_;
      in.timestamp_s = last_timestamp_s_;
      in.position_rad = last_position_rad_;
      in.velocity_rad_s = last_velocity_rad_s_;
      in.measurement = last_measurement_;
      return true;
    }
    constexpr Scalar kNan = std::numeric_limits<Scalar>::quiet_NaN();
    for (std::size_t i = 0; i < count_; ++i) {
      Slot& s = slots_[i];
      if (!s.spec.active(tick) || s.spec.kind != FaultKind::kStuckSensor) { continue; }
      const int j = s.spec.index;
      if (!s.latched) {
        s.latched = true;
        s.position_rad = has_last_ ? last_position_rad_[j] : in.position_rad[j];
        s.velocity_rad_s = has_last_ ? last_velocity_rad_s_[j] : in.velocity_rad_s[j];
      }
      if (s.spec.channel != Channel::kVelocity) { in.position_rad[j] = s.position_rad; }
      if (s.spec.channel != Channel::kPosition) { in.velocity_rad_s[j] = s.velocity_rad_s; }
    }
    for (std::size_t i = 0; i < count_; ++i) {
      const Spec& f = slots_[i].spec;
      if (!f.active(tick) || f.kind != FaultKind::kNanBurst) { continue; }
      if (f.channel == Channel::kMeasurement) {
        in.measurement[f.index] = kNan;
        continue;
      }
      if (f.channel != Channel::kVelocity) { in.position_rad[f.index] = kNan; }
      if (f.channel != Channel::kPosition) { in.velocity_rad_s[f.index] = kNan; }
    }
    has_last_ = true;
    last_sequence_ = in.sequence;
    last_timestamp_s_ = in.timestamp_s;
    last_position_rad_ = in.position_rad;
    last_velocity_rad_s_ = in.velocity_rad_s;
    last_measurement_ = in.measurement;
    return true;
  }

  /// The torque the plant receives at `tick` for the commanded one (N·m):
  /// commanded, except on a saturated joint (clamp(gain·τ, ±limit)) and a
  /// limp or locked one (0). A NaN command stays NaN (the plant refuses it).
  /// Cannot fail. O(size() + J).
  void actuate(std::uint32_t tick, const JointVector& commanded_Nm, JointVector& delivered_Nm) const noexcept {
    delivered_Nm = commanded_Nm;
    for (std::size_t i = 0; i < count_; ++i) {
      const Spec& f = slots_[i].spec;
      if (!f.active(tick)) { continue; }
      Scalar& t = delivered_Nm[f.index];
      if (f.kind == FaultKind::kTorqueSaturation) {
        t *= f.torque_gain;
        if (t > f.torque_limit_Nm) { t = f.torque_limit_Nm; }
        if (t < -f.torque_limit_Nm) { t = -f.torque_limit_Nm; }
      } else if (f.kind == FaultKind::kJointLimp || f.kind == FaultKind::kJointLocked) {
        t = 0;
      }
    }
  }

  /// After the plant's step at `tick`: puts each locked joint back where it
  /// was on the first tick of its fault, at rest. Returns true if it
  /// changed the state (then reset the plant to it). Cannot fail. O(size()).
  bool constrain(std::uint32_t tick, JointVector& position_rad, JointVector& velocity_rad_s) noexcept {
    bool changed = false;
    for (std::size_t i = 0; i < count_; ++i) {
      Slot& s = slots_[i];
      if (s.spec.kind != FaultKind::kJointLocked) { continue; }
      if (!s.spec.active(tick)) {
        s.latched = false;
        continue;
      }
      const int j = s.spec.index;
      if (!s.latched) {
        s.latched = true;
        s.position_rad = position_rad[j];
      }
      changed = changed || position_rad[j] != s.position_rad || velocity_rad_s[j] != 0;
      position_rad[j] = s.position_rad;
      velocity_rad_s[j] = 0;
    }
    return changed;
  }

 private:
  struct Slot {
    Spec spec{};
    bool latched = false;    ///< stuck: the held reading; locked: the held position
    Scalar position_rad = 0;
    Scalar velocity_rad_s = 0;
  };

  static bool valid(const Spec& f) noexcept {
    const auto kind = static_cast<int>(f.kind);
    if (kind < 0 || kind >= kFaultKindCount || f.duration_ticks == 0U ||
        UINT32_MAX - f.start_tick < f.duration_ticks - 1U) {
      return false;
    }
    const bool measurement = f.channel == Channel::kMeasurement;
    if (measurement && f.kind != FaultKind::kNanBurst) { return false; }
    if (static_cast<int>(f.channel) > static_cast<int>(Channel::kMeasurement)) { return false; }
    if (f.index < 0 || f.index >= (measurement ? M : J)) { return false; }
    if (f.kind == FaultKind::kTorqueSaturation &&
        (!(f.torque_gain >= 0 && f.torque_gain <= 1) || !(f.torque_limit_Nm >= 0))) {
      return false;
    }
    return true;
  }

  Slot slots_[Capacity] = {};
  std::size_t count_ = 0;
  bool has_last_ = false;  ///< a sample has been delivered
  std::uint32_t last_sequence_ = 0;
  double last_timestamp_s_ = 0;
  JointVector last_position_rad_ = JointVector::Zero();
  JointVector last_velocity_rad_s_ = JointVector::Zero();
  Eigen::Matrix<Scalar, M, 1> last_measurement_ = Eigen::Matrix<Scalar, M, 1>::Zero();
};

// Instantiated once, in sim/src/instantiations.cpp: users of these
// scalars do not compile them again.
extern template class FaultInjector<float, 5, 3>;
extern template class FaultInjector<double, 5, 3>;
extern template class FaultInjector<float, 5, 4>;
extern template class FaultInjector<double, 5, 4>;

}  // namespace iwpgpe::sim
