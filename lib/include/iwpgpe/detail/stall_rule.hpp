// iwpgpe/detail/stall_rule.hpp — the stall rule of PgpeLearner (its three
// rows in iwpgpe/pgpe_schema.h: K, the minimal gain, the restart level): a small pure
// function of plain data, so that the learner's mode logic is tested on the
// host by itself (tests/core/test_stall_rule.cpp). Not a public interface.
//
// After every successful update the learner passes the update's estimate
// of the expected return under the distribution it has just left, Ĵ(ρ) =
// Σ w R / Σ w over the window (UpdateReport::mean_return; generic: never the
// target or a task metric). A new best is an estimate above the best so far
// by more than the minimal gain times |best|. When K updates in a row
// bring none and τ has shrunk below the restart level (the geometric mean of
// τ_i/τ₀_i at most the restart level: exploration has converged), the verdict is
// a restart: the learner moves η back to the mean of the best estimate and
// widens every τ_i to at least the level times τ₀_i (a local restart in the
// style of IPOP-/BIPOP-CMA-ES), keeping the ring, whose rollouts the next
// updates re-weight as usual. The state only ever counts up between restarts.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace iwpgpe::detail {

/// What the stall rule remembers between updates (checkpointed).
template <typename Scalar>
struct StallState {
  Scalar best_return = 0;         ///< the best estimate so far (valid when has_best)
  bool has_best = false;
  std::uint32_t since_best = 0;   ///< successful updates since the last new best (saturates)
  std::uint32_t restarts = 0;     ///< restarts so far (saturates)
};

enum class StallVerdict : std::uint8_t {
  kImproved,  ///< a new best: remember this update's mean
  kWaiting,   ///< no new best (yet), or τ still above the restart level: nothing to do
  kRestart,   ///< restart exploration around the best mean
};

/// The verdict on one successful update, with its estimated return
/// `estimate` (finite), K = `k`, the minimal relative gain `min_gain` and the
/// restart level `restart_level`. `log_stddev_ratio()` returns mean_i log(τ_i/τ₀_i)
/// of the distribution after the update; it is called only when K updates
/// without a new best have passed (its P logarithms are paid only then).
/// k = 0 turns restarts off (the best is still tracked). Cannot
/// fail. O(1) plus the callback.
template <typename Scalar, class LogStddevRatio>
StallVerdict stall_verdict(StallState<Scalar>& s, Scalar estimate, std::uint32_t k, Scalar min_gain,
                           Scalar restart_level, LogStddevRatio&& log_stddev_ratio) noexcept {
  if (!s.has_best || estimate > s.best_return + min_gain * std::fabs(s.best_return)) {
    s.best_return = estimate;
    s.has_best = true;
    s.since_best = 0;
    return StallVerdict::kImproved;
  }
  if (s.since_best < std::numeric_limits<std::uint32_t>::max()) { ++s.since_best; }
  if (k == 0U || s.since_best < k) { return StallVerdict::kWaiting; }
  const Scalar ratio = log_stddev_ratio();
  if (!(ratio <= std::log(restart_level))) { return StallVerdict::kWaiting; }
  s.since_best = 0;
  if (s.restarts < std::numeric_limits<std::uint32_t>::max()) { ++s.restarts; }
  return StallVerdict::kRestart;
}

}  // namespace iwpgpe::detail
