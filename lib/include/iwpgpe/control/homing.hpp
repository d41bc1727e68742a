// iwpgpe/control/homing.hpp — the minimum-jerk path back to the start
// posture: ψ^des(s) = ψ0 + (ψ1 − ψ0)(10s³ − 15s⁴ + 6s⁵), s = t/D, whose peak
// speed is 1.875 |ψ1 − ψ0| / D. D is chosen at start() so that the peak
// speed stays below a limit (and D ≥ a minimum).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace iwpgpe::control {

/// Longest homing path, in periods (2^24: the tick index stays exact in
/// float). ControllerConfig::validate() refuses a configuration whose
/// widest path would need more.
constexpr std::uint32_t kMaxHomingTicks = 1U << 24;

template <typename Scalar, int J>
class MinJerkPath {
 public:
  using JointVector = Eigen::Matrix<Scalar, J, 1>;

  /// Periods a path over `distance_rad` needs, before rounding and
  /// saturation: max(min_duration_s, 1.875 distance / max_speed) / period,
  /// +Inf or NaN if that overflows. Cannot fail. O(1).
  static Scalar period_count(Scalar distance_rad, Scalar min_duration_s, Scalar max_speed_rad_s,
                             Scalar period_s) noexcept {
    const Scalar by_speed_s = static_cast<Scalar>(1.875) * distance_rad / max_speed_rad_s;
    return std::max(min_duration_s, by_speed_s) / period_s;
  }

  /// Starts a path from `from_rad` to `to_rad` (both finite, rad). D =
  /// max(min_duration_s, 1.875 max|Δ| / max_speed_rad_s), rounded up to
  /// whole periods, saturated to [1, kMaxHomingTicks] periods (a NaN count
  /// gives kMaxHomingTicks; a validated configuration never saturates high).
  /// Cannot fail. O(J).
  void start(const JointVector& from_rad, const JointVector& to_rad, Scalar min_duration_s,
             Scalar max_speed_rad_s, Scalar period_s) noexcept;

  /// Advances one tick (stays at the end once there) and gives the path's
  /// position (rad) and velocity (rad/s) there: the first call gives the
  /// point one period after `from`, the ticks()-th call exactly `to` with
  /// zero velocity. Cannot fail. O(J).
  void next(JointVector& position_rad, JointVector& velocity_rad_s) noexcept;

  /// True once the path has reached its end. O(1).
  bool finished() const noexcept { return tick_ >= ticks_; }
  std::uint32_t ticks() const noexcept { return ticks_; }

 private:
  JointVector from_ = JointVector::Zero();
  JointVector delta_ = JointVector::Zero();
  std::uint32_t ticks_ = 1;
  std::uint32_t tick_ = 1;  // ticks_ = 1: a default path is finished
  Scalar duration_s_ = 1;
};

// Member definitions out of the class, not inline: users of the shapes declared extern template below link the
// archive's copy (see pgpe_learner.hpp).

template <typename Scalar, int J>
void MinJerkPath<Scalar, J>::start(const JointVector& from_rad, const JointVector& to_rad, Scalar min_duration_s,
                                   Scalar max_speed_rad_s, Scalar period_s) noexcept {
  from_ = from_rad;
  delta_ = to_rad - from_rad;
  const Scalar count = std::ceil(period_count(delta_.cwiseAbs().maxCoeff(), min_duration_s, max_speed_rad_s, period_s));
  if (count >= 1 && count <= static_cast<Scalar>(kMaxHomingTicks)) {
    ticks_ = static_cast<std::uint32_t>(count);
  } else {
    ticks_ = count < 1 ? 1U : kMaxHomingTicks;  // NaN → the longest path
  }
  duration_s_ = static_cast<Scalar>(ticks_) * period_s;
  tick_ = 0;
}

template <typename Scalar, int J>
void MinJerkPath<Scalar, J>::next(JointVector& position_rad, JointVector& velocity_rad_s) noexcept {
  if (tick_ < ticks_) { ++tick_; }
  const Scalar s = static_cast<Scalar>(tick_) / static_cast<Scalar>(ticks_);
  const Scalar s2 = s * s;
  const Scalar shape = s2 * s * (static_cast<Scalar>(10) - static_cast<Scalar>(15) * s + static_cast<Scalar>(6) * s2);
  const Scalar rate =
      static_cast<Scalar>(30) * s2 * (static_cast<Scalar>(1) - s) * (static_cast<Scalar>(1) - s) / duration_s_;
  position_rad.noalias() = from_ + shape * delta_;
  velocity_rad_s.noalias() = rate * delta_;
}

// The robot's shape (5 joints), compiled once into the iwpgpe::control archive
// (src/control/instantiations.cpp): users of exactly these types link that
// object code instead of instantiating it again.
extern template class MinJerkPath<float, 5>;
extern template class MinJerkPath<double, 5>;

}  // namespace iwpgpe::control
