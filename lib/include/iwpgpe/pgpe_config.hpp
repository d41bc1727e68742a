// iwpgpe/pgpe_config.hpp — the run-time hyper-parameters of PGPE / IW-PGPE.
//
// PgpeConfig<S>{} is the configuration that won the comparison on the host
// simulation (targets/host-sim/results/table.md); PgpeConfig<S>::paper() is
// the paper's literal setting (N = 5, N' = 10, plain weights, ε = 0.1 on the
// fixed step), kept for reproduction — it is known to collapse on the sim
// reaching task (README, "Results"). Ranges are checked by
// PgpeLearner::validate(), which depends on the learner's capacities.
#pragma once

#include <cstdint>

#include "iwpgpe/learner_options.hpp"

namespace iwpgpe {

template <typename Scalar>
struct PgpeConfig {
  std::uint32_t samples_per_update = 5;   ///< N ≥ 1: new rollouts per update (paper: 5)
  std::uint32_t reuse_window = 40;        ///< N' ∈ [N, Capacity]: rollouts reused (paper: 10); the
                                          ///< maximum window under ReuseWindow::kAdaptiveEss
  Scalar learning_rate = static_cast<Scalar>(0.6);     ///< ε > 0: rate of η (and of τ under kFixed / kNormalized)
  Scalar initial_stddev = static_cast<Scalar>(0.5);    ///< τ at configure(), units of θ
  Scalar min_stddev = static_cast<Scalar>(1e-3);       ///< τ is clamped to [min, max] after each step
  Scalar max_stddev = static_cast<Scalar>(10);
  Estimator estimator = Estimator::kImportanceWeighted;
  Weighting weighting = Weighting::kBalanceHeuristic;  ///< bounded by M/N; needs GenerationCapacity > 0
  Baseline baseline = Baseline::kOptimal;              ///< the paper's b*
  StepRule step_rule = StepRule::kNatural;             ///< bounded natural step in (η, log τ)
  ReuseWindow window = ReuseWindow::kFixed;
  Scalar min_ess_fraction = static_cast<Scalar>(0.5);  ///< (0, 1]: kAdaptiveEss acceptance ratio
  Scalar truncation_factor = 0;                        ///< kTruncated cap c; 0 means √(window)
  bool symmetric_sampling = false;  ///< θ = η ± τ⊙z in pairs (needs N even)
  bool learn_stddev = true;         ///< false: τ stays at initial_stddev (only η is learned)

  // ---- kNatural only ------------------------------------------------------
  /// ε_τ > 0: rate of log τ (Δ log τ = ε_τ · natural gradient in log τ).
  Scalar stddev_learning_rate = static_cast<Scalar>(0.1);
  /// > 0: bound on |Δ log τ_i| per update. Below ½ ln 2 ≈ 0.347 the next
  /// update's weights of this update's samples have finite variance (D₂ < ∞).
  Scalar max_log_stddev_step = static_cast<Scalar>(0.2);
  /// > 0, nats: trust region. The step is scaled down so that its
  /// second-order KL ½ Σ (Δη_i/τ_i)² + Σ (Δ log τ_i)² stays at or below it
  /// (the exact KL is then at most 1.27× this). A safety bound for every
  /// weighting: tighter regions (1–2 nats) measured slower on both tasks.
  Scalar max_kl_step = static_cast<Scalar>(10);
  /// ≥ 1, rollouts: an update whose window ESS is below this is refused
  /// (kDegenerateUpdate, ρ unchanged) instead of following one sample.
  Scalar min_update_ess = static_cast<Scalar>(1.5);

  /// The paper's literal setting: N = 5, N' = 10, plain weights, b*, ε = 0.1
  /// on the fixed step ρ ← ρ + ε ĝ. τ₀, which the paper does not
  /// give, stays the default's. Cannot fail. O(1).
  static constexpr PgpeConfig paper() noexcept {
    PgpeConfig c{};
    c.samples_per_update = 5;
    c.reuse_window = 10;
    c.learning_rate = static_cast<Scalar>(0.1);
    c.weighting = Weighting::kPlain;
    c.step_rule = StepRule::kFixed;
    c.window = ReuseWindow::kFixed;
    c.min_update_ess = 1;
    return c;
  }
};

}  // namespace iwpgpe
