// iwpgpe/update_report.hpp — what one learner update did, for logs,
// diagnostics and tests. Plain data, shared by every learner.
#pragma once

#include <cstdint>

#include "iwpgpe/status.hpp"

namespace iwpgpe {

/// What one update() did. Every field is valid whatever the status; fields a
/// learner does not compute stay 0.
template <typename Scalar>
struct UpdateReport {
  Status status = Status::kNotReady;
  std::uint32_t window = 0;          ///< rollouts used (M)
  Scalar effective_sample_size = 0;  ///< (Σw)²/Σw² over the window, in rollouts (1 … M)
  Scalar baseline = 0;               ///< b used, return units
  Scalar mean_return = 0;            ///< Σ w R / Σ w, return units
  Scalar return_stddev = 0;          ///< standard deviation of R that standardised the step, return units
  Scalar max_log_weight = 0;         ///< max_n log w_n (0 for on-policy)
  Scalar step_norm = 0;              ///< ‖Δρ‖₂ actually applied, units of θ (0 when ρ unchanged)
  Scalar step_shrink = 0;            ///< factor ∈ (0, 1] the trust region scaled the proposed step by (1: none)
  Scalar kl_divergence = 0;          ///< KL(p(·|ρ_new) ‖ p(·|ρ_old)) of the applied step, nats
  Scalar renyi2_divergence = 0;      ///< D₂(ρ_new ‖ ρ_old), nats: E_old[w²] = exp(D₂) for the next
                                     ///< update's weights of this update's samples (+Inf: unbounded variance)
  std::uint32_t generation = 0;      ///< successful updates so far, after this one
  // ---- step diagnostics (kNatural fills all, kClipUp all but the rate factor; other rules the step's z norm and cosine)
  Scalar step_z_norm = 0;            ///< ‖Δη/τ‖ of the applied step, in units of the old τ
  Scalar step_cosine = 0;            ///< cosine of Δη/τ with the previous update's (0 for the first)
  std::uint32_t inner_steps = 0;     ///< natural steps taken (1 … K)
  Scalar final_ess = 0;              ///< ESS of the window under the proposed ρ (the candidate's), rollouts
  Scalar rate_factor = 0;            ///< (ESS/N)^β the rates were multiplied by (1: off)
  Scalar path_length = 0;            ///< ‖s‖/E‖N(0,I)‖ of the step-size path after this update (≈ 1: unrelated steps)
  // ---- the stall rule (detail/stall_rule.hpp)
  std::uint32_t updates_since_best = 0;  ///< updates since the estimated return last reached a new best
  std::uint32_t restarted = 0;           ///< 1: this update restarted exploration around the best mean
  // ---- filled by the tick controller, which knows the task's feature groups (0 from a learner alone)
  Scalar median_stddev_position = 0;  ///< median τ over the gains of position-like features after the update
  Scalar median_stddev_velocity = 0;  ///< … of velocity-like features
  Scalar median_stddev_bias = 0;      ///< … of the bias
};

}  // namespace iwpgpe
