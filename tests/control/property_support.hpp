// tests/control/property_support.hpp — the pieces of the randomized
// property test that are not the reference model's checks: a heap-free
// violation log, the reference input guard (written from the documented
// rules, not from input_guard.hpp), a perfectly tracking plant, random
// configurations and the adversarial input events.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <Eigen/Core>

#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe_test::property {

using iwpgpe::Status;

inline float uniform(iwpgpe::Pcg32& rng, float lo, float hi) {
  return lo + (hi - lo) * rng.uniform_closed_open<float>();
}
inline float log_uniform(iwpgpe::Pcg32& rng, float lo, float hi) {
  return std::exp(uniform(rng, std::log(lo), std::log(hi)));
}
inline bool chance(iwpgpe::Pcg32& rng, float p) { return rng.uniform_closed_open<float>() < p; }

/// Counts failed expectations by message, with the first case and tick of
/// each; no heap (the test checks that nothing allocates).
class Violations {
 public:
  void begin_case(std::uint64_t seed) { seed_ = seed; }
  void expect(bool ok, const char* what) {
    if (ok) { return; }
    ++total_;
    for (auto& e : entries_) {
      if (e.what == what || e.what == nullptr) {
        if (e.what == nullptr) {
          e.what = what;
          e.first_seed = seed_;
        }
        ++e.count;
        return;
      }
    }
  }
  std::uint64_t count() const { return total_; }
  void report() const {
    for (const auto& e : entries_) {
      if (e.what != nullptr) {
        std::printf("  VIOLATED %llu times (first in case seed %llu): %s\n", static_cast<unsigned long long>(e.count),
                    static_cast<unsigned long long>(e.first_seed), e.what);
      }
    }
  }

 private:
  struct Entry {
    const char* what = nullptr;
    std::uint64_t count = 0;
    std::uint64_t first_seed = 0;
  };
  Entry entries_[48];
  std::uint64_t total_ = 0;
  std::uint64_t seed_ = 0;
};

struct CaseStats {
  std::uint64_t ticks = 0;
  std::uint64_t updates_adversarial = 0;
  std::uint64_t extreme_refused = 0;
  std::uint64_t events[32] = {};
};

/// The documented input checks (input_guard.hpp's comment), in the order
/// stated there, written independently: 64-bit sequence arithmetic.
template <class Input, class Cfg>
struct RefGuard {
  bool has_previous = false;
  std::uint32_t sequence = 0;
  double timestamp_s = 0;

  void reset() { has_previous = false; }
  Status check(const Input& in, const Cfg& c) {
    if (!std::isfinite(in.timestamp_s)) { return Status::kNonFiniteInput; }
    bool finite = true;
    bool plausible = true;
    for (int i = 0; i < in.position_rad.size(); ++i) {
      finite = finite && std::isfinite(in.position_rad[i]) && std::isfinite(in.velocity_rad_s[i]);
      const float lo = c.position_min_rad[i] - c.reading_margin_rad;
      const float hi = c.position_max_rad[i] + c.reading_margin_rad;
      plausible = plausible && in.position_rad[i] >= lo && in.position_rad[i] <= hi &&
                  std::fabs(in.velocity_rad_s[i]) <= c.reading_velocity_max_rad_s;
    }
    for (int i = 0; i < in.measurement.size(); ++i) { finite = finite && std::isfinite(in.measurement[i]); }
    Status s = Status::kOk;
    if (has_previous) {
      const std::uint64_t d = (static_cast<std::uint64_t>(in.sequence) + (1ULL << 32) - sequence) % (1ULL << 32);
      const double dt = in.timestamp_s - timestamp_s;
      const bool seq_back = c.check_sequence && (d == 0U || d >= (1ULL << 31));
      const bool time_back = c.check_timestamp && !(dt > 0.0);
      const bool seq_jump = c.check_sequence && !seq_back && d > 1ULL + c.max_missed_ticks;
      const bool time_jump = c.check_timestamp && !time_back && dt > static_cast<double>(c.watchdog_timeout_s);
      if (seq_back || time_back) {
        s = Status::kStaleInput;
      } else if (seq_jump || time_jump) {
        s = Status::kWatchdog;
      }
    }
    has_previous = true;
    sequence = in.sequence;
    timestamp_s = in.timestamp_s;
    if (!finite) { return Status::kNonFiniteInput; }
    if (!plausible) { return Status::kOutOfRange; }
    if (s == Status::kOk && !in.enable) { return Status::kDisabled; }
    return s;
  }
};

/// A plant that tracks the command perfectly: the next reading is the last
/// ψ^des and ψ̇^des, so homing always settles and the base stream is clean.
template <class Input>
struct TrackerPlant {
  using V = Eigen::Matrix<float, 5, 1>;
  V q = V::Zero();
  V qd = V::Zero();
  std::uint32_t sequence = 0;
  double time_s = 0;
  double period_s = 0.001;
  Input last{};

  template <class Cfg>
  void reset(const Cfg& c, iwpgpe::Pcg32& rng) {
    q = c.start_posture_rad;
    qd.setZero();
    sequence = rng.next_u32();
    time_s = static_cast<double>(uniform(rng, 0.0f, 1e5f));
    period_s = static_cast<double>(c.period_s);
  }
  template <class Cfg>
  void retime(const Cfg& c) {
    period_s = static_cast<double>(c.period_s);
    q = q.cwiseMax(c.position_min_rad).cwiseMin(c.position_max_rad);
    qd.setZero();
  }
  Input sample(bool enable) const {
    Input in;
    in.sequence = sequence;
    in.timestamp_s = time_s;
    in.position_rad = q;
    in.velocity_rad_s = qd;
    in.measurement << 0.3f + 0.2f * q[1], -0.2f + 0.3f * q[2], 0.1f * q[0];
    in.enable = enable;
    return in;
  }
  /// Moves to ψ^des in one period; the velocity reading is that motion's
  /// backward difference (a drive that differentiates its encoder), so
  /// position and velocity readings agree as a real joint's do.
  template <class Output>
  void track(const Output& out) {
    const V next = out.desired_position_rad;
    qd = (next - q) / static_cast<float>(period_s);
    q = next;
    advance(1U);
  }
  void advance(std::uint32_t k) {
    sequence += k;
    time_s += period_s * static_cast<double>(k);
  }
};

/// A random configuration: every field inside the stated ranges, or — with
/// probability 0.35, `plausible` false — one of them outside.
template <class Cfg>
Cfg random_config(iwpgpe::Pcg32& rng, const typename Cfg::JointVector& start_rad, bool& plausible) {
  Cfg c;
  c.start_posture_rad = start_rad;
  for (int j = 0; j < start_rad.size(); ++j) {
    c.position_min_rad[j] = start_rad[j] - uniform(rng, 0.2f, 1.5f);
    c.position_max_rad[j] = start_rad[j] + uniform(rng, 0.2f, 1.5f);
    c.velocity_max_rad_s[j] = uniform(rng, 0.5f, 10.0f);
    c.torque_max_Nm[j] = uniform(rng, 1.0f, 100.0f);
    c.kp_Nm_rad[j] = uniform(rng, 0.0f, 500.0f);
    c.kd_Nm_s_rad[j] = uniform(rng, 0.0f, 50.0f);
  }
  c.rollout_ticks = 1U + rng.next_u32() % 40U;
  c.period_s = log_uniform(rng, 2e-4f, 2e-3f);
  c.discount = uniform(rng, 0.9f, 1.0f);
  c.homing_min_duration_s = uniform(rng, 0.002f, 0.05f);
  c.homing_max_speed_rad_s = uniform(rng, 2.0f, 20.0f);
  c.settle_position_rad = uniform(rng, 0.01f, 1.0f);
  c.settle_velocity_rad_s = uniform(rng, 0.01f, 5.0f);
  c.settle_ticks = 1U + rng.next_u32() % 4U;
  c.settle_timeout_ticks = chance(rng, 0.3f) ? 0U : 50U + rng.next_u32() % 500U;
  c.check_sequence = chance(rng, 0.8f);
  c.check_timestamp = chance(rng, 0.8f);
  c.max_missed_ticks = chance(rng, 0.3f) ? rng.next_u32() % 4U : 0U;
  c.watchdog_timeout_s = c.period_s * uniform(rng, 1.5f, 4.0f);
  c.reading_margin_rad = uniform(rng, 0.0f, 1.0f);
  c.reading_velocity_max_rad_s = uniform(rng, 20.0f, 200.0f);
  c.fault_mode = chance(rng, 0.5f) ? decltype(c.fault_mode)::kHoldPosture : decltype(c.fault_mode)::kZeroTorque;
  plausible = !chance(rng, 0.35f);
  if (plausible) { return c; }
  const int j = static_cast<int>(rng.next_u32() % static_cast<std::uint32_t>(start_rad.size()));
  switch (rng.next_u32() % 13U) {
    case 0:
    case 1:  // astronomically wide limits, start posture far out (the reported NaN ψ̇^des)
      c.position_min_rad.setConstant(-3e38f);
      c.position_max_rad.setConstant(3e38f);
      c.start_posture_rad[j] = -2e38f;
      c.reading_margin_rad = 0;
      break;
    case 2: c.position_max_rad[j] = 101.0f; break;
    case 3: c.velocity_max_rad_s[j] = 3e38f; break;
    case 4: c.torque_max_Nm[j] = FLT_MAX; break;
    case 5: c.kp_Nm_rad[j] = 1e7f; break;
    case 6: c.homing_max_speed_rad_s = 1e-30f; break;
    case 7: c.max_missed_ticks = UINT32_MAX; break;
    case 8: c.period_s = 1e-30f; break;
    case 9: c.kd_Nm_s_rad[j] = NAN; break;
    case 10: c.reading_margin_rad = -1.0f; break;
    case 11: c.discount = 1.5f; break;
    default: c.watchdog_timeout_s = INFINITY; break;
  }
  return c;
}

enum class Event : int {
  kNonFiniteReading, kNonFiniteTimestamp, kDenormal, kImplausible, kTimeBack, kRepeat, kSequenceBack,
  kJump, kTimeJump, kHugeMeasurement, kEnableOff, kMissing, kReconfigure, kEvaluateMean, kEvaluateHuge,
  kLearn, kCount_
};

inline Event random_event(iwpgpe::Pcg32& rng) {
  return static_cast<Event>(rng.next_u32() % static_cast<std::uint32_t>(Event::kCount_));
}

/// Applies an input-corrupting event to `in` (the plant's stream goes on).
template <class Cfg, class Input, class Plant>
void corrupt(Event e, iwpgpe::Pcg32& rng, const Cfg& c, Input& in, Plant& plant) {
  const int j = static_cast<int>(rng.next_u32() % 5U);
  const float bad[] = {NAN, INFINITY, -INFINITY};
  const float huge[] = {1e30f, -1e30f, 3e38f, -FLT_MAX};
  switch (e) {
    case Event::kNonFiniteReading: {
      const float x = bad[rng.next_u32() % 3U];
      const std::uint32_t where = rng.next_u32() % 3U;
      if (where == 0U) { in.position_rad[j] = x; }
      if (where == 1U) { in.velocity_rad_s[j] = x; }
      if (where == 2U) { in.measurement[j % 3] = x; }
      break;
    }
    case Event::kNonFiniteTimestamp: in.timestamp_s = chance(rng, 0.5f) ? NAN : INFINITY; break;
    case Event::kDenormal:
      in.position_rad[j] = chance(rng, 0.5f) ? 1e-40f : -1e-42f;  // valid (if inside the limits)
      in.velocity_rad_s[(j + 1) % 5] = 1e-41f;
      break;
    case Event::kImplausible:
      if (chance(rng, 0.5f)) {
        in.position_rad[j] = huge[rng.next_u32() % 4U];
      } else if (chance(rng, 0.5f)) {
        in.position_rad[j] = c.position_max_rad[j] + 1.5f * c.reading_margin_rad + 0.01f;
      } else {
        in.velocity_rad_s[j] = -1.5f * c.reading_velocity_max_rad_s;
      }
      break;
    case Event::kTimeBack: in.timestamp_s -= plant.period_s * static_cast<double>(uniform(rng, 0.5f, 5.0f)); break;
    case Event::kRepeat: in = plant.last; break;
    case Event::kSequenceBack: in.sequence -= 1U + rng.next_u32() % 3U; break;
    case Event::kJump: {
      plant.advance(2U + rng.next_u32() % 10U);
      const bool enable = in.enable;
      in = plant.sample(enable);
      break;
    }
    case Event::kTimeJump:
      in.timestamp_s += static_cast<double>(c.watchdog_timeout_s) * static_cast<double>(uniform(rng, 1.5f, 10.0f));
      break;
    case Event::kHugeMeasurement: in.measurement[j % 3] = 1e30f; break;
    default: break;
  }
}

}  // namespace iwpgpe_test::property
