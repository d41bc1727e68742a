// iwpgpe/learner_options.hpp — run-time options shared by the learners.
// Each enum is one choice of the estimator; the defaults are stated at the
// field that holds them in PgpeConfig / ReinforceConfig.
#pragma once

#include <cstdint>

namespace iwpgpe {

/// Which samples enter a gradient estimate.
enum class Estimator : std::uint8_t {
  kOnPolicy,            ///< PGPE: only the newest N rollouts, w = 1 (Sehnke et al. 2010)
  kImportanceWeighted,  ///< IW-PGPE: the newest N' rollouts, w = p(θ|ρ)/p(θ|ρ') (Zhao et al. 2013)
};

/// How importance weights are formed (IW-PGPE only).
enum class Weighting : std::uint8_t {
  kPlain,            ///< w = p(θ|ρ)/p(θ|ρ'_n): the paper's unbiased estimator
  kSelfNormalized,   ///< w / mean(w): consistent, bounded, slightly biased
  kTruncated,        ///< min(w, c·mean(w)), c = truncation_factor (√N' by default; Ionides 2008)
  kBalanceHeuristic, ///< p(θ|ρ) / Σ_k (n_k/N') p(θ|ρ'_k): the mixture of the window's
                     ///< behaviour distributions (Veach & Guibas 1995). Needs GenerationCapacity > 0.
};

/// The constant baseline b subtracted from the returns.
enum class Baseline : std::uint8_t {
  kOptimal,  ///< b* = Σ R w² ‖∇log p‖² / Σ w² ‖∇log p‖² (variance-minimising; Zhao et al. 2013)
  kZero,     ///< b = 0
  kMean,     ///< b = Σ w R / Σ w (weighted mean return)
};

/// How the estimated gradient g becomes a step of ρ.
enum class StepRule : std::uint8_t {
  /// ρ ← ρ + ε g: the paper's rule. Its step scales with the returns (a
  /// reward twice as large doubles the step) and with 1/τ, so ε must be
  /// re-tuned per task.
  kFixed,
  /// Returns divided by their weighted standard deviation in the window,
  /// gradient preconditioned by the inverse Fisher information of the
  /// Gaussian (τ² for η, τ²/2 for τ): Δη = ε τ² g_η / σ_R, Δτ = ε τ²/2 g_τ / σ_R.
  /// Invariant to the scale and offset of the returns and to the units of θ,
  /// so one ε serves both tasks.
  kNormalized,
  /// Natural step in (η, log τ) with standardised returns, bounded per
  /// update (separable NES with importance weights): Δη = ε τ ⊙ ĝ_z,
  /// Δ log τ = ε_τ ĝ_logτ, |Δ log τ_i| clipped (pgpe_schema.h), the whole step
  /// scaled into a KL trust region of max_kl_step nats; the returns are
  /// divided by their unweighted spread in the window, so no dominant weight
  /// can inflate the step. τ is multiplicative: it never jumps to a clamp.
  /// Default.
  kNatural,
  /// ClipUp (Toklu, Liskowski, Srivastava, PPSN 2020; pgpelib's semantics)
  /// for η: the natural-η gradient τ² ⊙ g_η normalised to unit length,
  /// v ← m v + ε ĝ with ‖v‖ clipped to a maximum speed (units of θ per
  /// update), η ← η + v: the mean travels at a bounded speed whatever τ is.
  /// τ as pgpelib: τ ← τ + ε_τ τ² ⊙ g_τ, each |Δτ_i| bounded relative to τ_i.
  kClipUp,
};

/// How many past rollouts are reused (IW-PGPE only).
enum class ReuseWindow : std::uint8_t {
  kFixed,        ///< the newest N' rollouts (the paper)
  kAdaptiveEss,  ///< the largest window M ∈ [N, N'] whose effective sample size
                 ///< ESS = (Σw)²/Σw² is at least min_ess_fraction·M
};

/// What a feature φ_f of a linear policy u = Θᵀφ measures, for per-feature
/// exploration (PgpeConfig::scale_initial_stddev): each group has its own τ₀
/// scale (initial_stddev_position / _velocity / _bias).
enum class FeatureGroup : std::uint8_t {
  kPosition,  ///< a position-like state: a joint angle, the cart position, the pole angle
  kVelocity,  ///< its rate
  kBias,      ///< the constant feature 1
};

}  // namespace iwpgpe
