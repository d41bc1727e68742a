// iwpgpe/pgpe_config.hpp — the run-time hyper-parameters of PGPE / IW-PGPE.
//
// PgpeConfig<S>{} is the configuration that won the hyper-parameter search
// on the host simulation (targets/host-sim/search.py, both tasks, training
// seeds 1–10; results/search/) and is reported on held-out seeds
// (targets/host-sim/results/table.md); PgpeConfig<S>::paper() is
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
  std::uint32_t samples_per_update = 2;   ///< N ≥ 1: new rollouts per update (paper: 5); default: one symmetric pair
  std::uint32_t reuse_window = 32;        ///< N' ∈ [N, Capacity]: rollouts reused (paper: 10); the
                                          ///< maximum window under ReuseWindow::kAdaptiveEss. With the
                                          ///< balance heuristic the window also ends at the oldest stored
                                          ///< generation: 16 generations × N = 2 = 32.
  Scalar learning_rate = static_cast<Scalar>(0.260913);  ///< ε > 0: rate of η (and of τ under kFixed / kNormalized)
  Scalar initial_stddev = static_cast<Scalar>(0.222576);  ///< τ at configure(), units of θ
  Scalar min_stddev = static_cast<Scalar>(1e-3);       ///< τ is clamped to [min, max] after each step
  Scalar max_stddev = static_cast<Scalar>(10);
  Estimator estimator = Estimator::kImportanceWeighted;
  Weighting weighting = Weighting::kBalanceHeuristic;  ///< bounded by M/N; needs GenerationCapacity > 0
  Baseline baseline = Baseline::kOptimal;              ///< the paper's b*
  StepRule step_rule = StepRule::kNatural;             ///< bounded natural step in (η, log τ)
  ReuseWindow window = ReuseWindow::kFixed;
  Scalar min_ess_fraction = static_cast<Scalar>(0.5);  ///< (0, 1]: kAdaptiveEss acceptance ratio
  Scalar truncation_factor = 0;                        ///< kTruncated cap c; 0 means √(window)
  bool symmetric_sampling = true;   ///< θ = η ± τ⊙z in pairs (needs N even)
  bool learn_stddev = true;         ///< false: τ stays at initial_stddev (only η is learned)

  // ---- kNatural only ------------------------------------------------------
  /// ε_τ > 0: rate of log τ (Δ log τ = ε_τ · natural gradient in log τ).
  Scalar stddev_learning_rate = static_cast<Scalar>(0.425513);
  /// > 0: bound on |Δ log τ_i| per update. Below ½ ln 2 ≈ 0.347 the next
  /// update's weights of this update's samples have finite variance (D₂ < ∞).
  Scalar max_log_stddev_step = static_cast<Scalar>(0.0759098);
  /// > 0, nats: trust region. The step is scaled down so that its
  /// second-order KL ½ Σ (Δη_i/τ_i)² + Σ (Δ log τ_i)² stays at or below it
  /// (the exact KL is then at most 1.27× this). A safety bound for every
  /// weighting: 3 and 5 nats measured slower on the cart-pole, 20 and 93
  /// no better (targets/host-sim/results/search/ablation.md).
  Scalar max_kl_step = static_cast<Scalar>(10);
  /// ≥ 1, rollouts: an update whose window ESS is below this is refused
  /// (kDegenerateUpdate, ρ unchanged) instead of following one sample.
  Scalar min_update_ess = static_cast<Scalar>(1.5);

  // ---- recursive updates (kNatural only) ------------------------------------
  /// K ∈ [1, 16]: natural steps per update on the window's importance-
  /// weighted surrogate (Sugimoto et al. 2016's recursive IW-PGPE; PB-POIS,
  /// Metelli et al. 2018). Steps 2..K re-weight the window under the
  /// candidate and are accepted only while its ESS stays ≥
  /// inner_min_ess_fraction·M and the surrogate Σ w R / Σ w grows, all inside
  /// the same |Δ log τ| clip and KL region around the update's start.
  /// 1: the single step, bit for bit.
  std::uint32_t inner_steps = 1;
  /// (0, 1]: the ESS an inner candidate must keep, as a fraction of the window M.
  Scalar inner_min_ess_fraction = static_cast<Scalar>(0.4);
  /// [0, 16]: halvings of a rejected inner step before the inner loop stops.
  std::uint32_t max_backtracks = 3;

  // ---- step length from evidence (kNatural only) ------------------------------
  /// β ∈ [0, 2]: ε and ε_τ are multiplied by (ESS/N)^β, ESS the window's at
  /// the update's start (a window worth more than N fresh rollouts takes a
  /// longer step). 0: off.
  Scalar ess_rate_exponent = static_cast<Scalar>(0.554023);
  /// c ∈ (0, 1]: rate of the cumulative step path s (CMA-ES's step-size
  /// adaptation): s ← (1−c) s + √(c(2−c)) √P u/‖u‖, u = Δη/τ.
  Scalar stddev_path_rate = static_cast<Scalar>(0.3);
  /// κ ∈ [0, 1]: every log τ moves by κ (‖s‖/√P − 1) per update (τ grows
  /// when successive steps agree, shrinks when they cancel), inside the
  /// |Δ log τ| clip and the KL region. 0: off.
  Scalar stddev_path_gain = 0;

  // ---- exploration per feature ------------------------------------------------
  /// true: τ₀ per parameter from the task's feature scales, τ₀(f, a) =
  /// s_g · u_a / φ_f (u_a the action's bound, φ_f the feature's scale, g its
  /// group), applied by whoever knows the features (control/exploration.hpp:
  /// configure_learner(), the C ABI, host-sim); PgpeLearner::configure()
  /// without a τ₀ vector uses initial_stddev for every parameter.
  bool scale_initial_stddev = false;
  /// s_g > 0, dimensionless: τ₀ of the gains of position-like features
  /// (joint angles, cart position, pole angle), of velocity-like features,
  /// and of the bias, as a fraction of the action bound per feature scale.
  Scalar initial_stddev_position = static_cast<Scalar>(0.1);
  Scalar initial_stddev_velocity = static_cast<Scalar>(0.1);
  Scalar initial_stddev_bias = static_cast<Scalar>(0.1);

  /// The paper's literal setting: N = 5, N' = 10, plain weights, b*, ε = 0.1
  /// on the fixed step ρ ← ρ + ε ĝ, one step per update. τ₀, which the paper
  /// does not give, is the default's uniform initial_stddev. Cannot fail. O(1).
  static constexpr PgpeConfig paper() noexcept {
    PgpeConfig c{};
    c.samples_per_update = 5;
    c.symmetric_sampling = false;
    c.stddev_learning_rate = static_cast<Scalar>(0.1);  // unused by kFixed: the natural step's earlier values
    c.max_log_stddev_step = static_cast<Scalar>(0.2);
    c.reuse_window = 10;
    c.learning_rate = static_cast<Scalar>(0.1);
    c.weighting = Weighting::kPlain;
    c.step_rule = StepRule::kFixed;
    c.window = ReuseWindow::kFixed;
    c.min_update_ess = 1;
    c.inner_steps = 1;
    c.ess_rate_exponent = 0;
    c.stddev_path_gain = 0;
    c.scale_initial_stddev = false;
    return c;
  }
};

}  // namespace iwpgpe
