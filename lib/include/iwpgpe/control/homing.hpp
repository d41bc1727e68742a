// iwpgpe/control/homing.hpp — the minimum-jerk path back to the start
// posture: ψ^des(s) = ψ0 + (ψ1 − ψ0)(10s³ − 15s⁴ + 6s⁵), s = t/D, whose peak
// speed is 1.875 |ψ1 − ψ0| / D. D is chosen at start() so that the peak
// speed stays below a limit (and D ≥ a minimum).
#pragma once

#include <algorithm>
#include <cstdint>

#include <Eigen/Core>

namespace iwpgpe::control {

template <typename Scalar, int J>
class MinJerkPath {
 public:
  using JointVector = Eigen::Matrix<Scalar, J, 1>;

  /// Starts a path from `from_rad` to `to_rad` (both finite, rad). D =
  /// max(min_duration_s, 1.875 max|Δ| / max_speed_rad_s), rounded up to
  /// whole periods. Cannot fail (preconditions checked by ControllerConfig).
  /// O(J).
  void start(const JointVector& from_rad, const JointVector& to_rad, Scalar min_duration_s,
             Scalar max_speed_rad_s, Scalar period_s) noexcept {
    from_ = from_rad;
    delta_ = to_rad - from_rad;
    const Scalar by_speed = static_cast<Scalar>(1.875) * delta_.cwiseAbs().maxCoeff() / max_speed_rad_s;
    const Scalar duration_s = std::max(min_duration_s, by_speed);
    ticks_ = static_cast<std::uint32_t>(std::ceil(duration_s / period_s));
    ticks_ = std::max<std::uint32_t>(ticks_, 1U);
    duration_s_ = static_cast<Scalar>(ticks_) * period_s;
    tick_ = 0;
  }

  /// Advances one tick (stays at the end once there) and gives the path's
  /// position (rad) and velocity (rad/s) there: the first call gives the
  /// point one period after `from`, the ticks()-th call exactly `to` with
  /// zero velocity. Cannot fail. O(J).
  void next(JointVector& position_rad, JointVector& velocity_rad_s) noexcept {
    if (tick_ < ticks_) { ++tick_; }
    const Scalar s = static_cast<Scalar>(tick_) / static_cast<Scalar>(ticks_);
    const Scalar s2 = s * s;
    const Scalar shape = s2 * s * (static_cast<Scalar>(10) - static_cast<Scalar>(15) * s + static_cast<Scalar>(6) * s2);
    const Scalar rate = static_cast<Scalar>(30) * s2 * (static_cast<Scalar>(1) - s) * (static_cast<Scalar>(1) - s) / duration_s_;
    position_rad.noalias() = from_ + shape * delta_;
    velocity_rad_s.noalias() = rate * delta_;
  }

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

}  // namespace iwpgpe::control
