// iwpgpe/detail/pgpe_estimator.hpp — the estimator math behind
// PgpeLearner::update(): importance weights (plain, self-normalised,
// truncated, balance heuristic), the ESS-selected window, the weighted return
// statistics, the optimal baseline b*, the gradient, and the three step rules
// with their trust region and divergences. Not a public interface: it reads
// the learner's state through a View and keeps only scratch.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "iwpgpe/diagonal_gaussian.hpp"
#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/pgpe_config.hpp"
#include "iwpgpe/ring_buffer.hpp"
#include "iwpgpe/status.hpp"
#include "iwpgpe/update_report.hpp"

namespace iwpgpe {

/// One reused rollout: θ, its return and the log-density of θ under the
/// distribution that drew it, stored at draw time (one scalar instead of a
/// copy of ρ' = 2P scalars), plus the generation (update count) it belongs to.
template <typename Scalar, int P>
struct RolloutRecord {
  Eigen::Matrix<Scalar, P, 1> theta;
  Scalar return_value = 0;            ///< R = Σ γ^{t−1} r_t
  Scalar behaviour_log_density = 0;   ///< log p(θ | ρ') at draw time
  std::uint32_t generation = 0;       ///< number of successful updates before the draw
};

namespace detail {

/// A behaviour distribution ρ'_k kept for the balance heuristic.
template <typename Scalar, int P>
struct GenerationRecord {
  DiagonalGaussian<Scalar, P> distribution;
  Scalar log_normaliser = 0;
  std::uint32_t generation = 0;
};

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationSlots>
class PgpeEstimator {
 public:
  using Vector = Eigen::Matrix<Scalar, P, 1>;
  using Config = PgpeConfig<Scalar>;
  using Record = RolloutRecord<Scalar, P>;
  using Report = UpdateReport<Scalar>;
  using GenerationRecord = detail::GenerationRecord<Scalar, P>;

  /// What the estimator reads of the learner (references into it).
  struct View {
    const Config& config;
    const DiagonalGaussian<Scalar, P>& distribution;
    Scalar log_normaliser;
    const RingBuffer<Record, Capacity>& ring;
    const RingBuffer<GenerationRecord, GenerationSlots>& generations;
    std::uint32_t generation;
  };

  /// Estimate, then the configured step rule; on kOk next_mean()/next_stddev()
  /// hold the proposed ρ and `r` its step size and divergences.
  Status propose_step(const View& v, Report& r) noexcept {
    const Status estimated = estimate(v, r);
    if (estimated != Status::kOk) { return estimated; }
    Status proposed = Status::kOk;
    switch (v.config.step_rule) {
      case StepRule::kNatural: proposed = propose_natural_step(v, r); break;
      case StepRule::kNormalized: proposed = propose_normalized_step(v, r); break;
      case StepRule::kFixed: proposed = propose_fixed_step(v); break;
    }
    if (proposed != Status::kOk) { return proposed; }
    if (!next_mean_.allFinite() || !next_stddev_.allFinite()) { return Status::kNonFiniteUpdate; }
    const Scalar applied = std::sqrt((next_mean_ - v.distribution.mean).squaredNorm() +
                                     (next_stddev_ - v.distribution.stddev).squaredNorm());
    if (!std::isfinite(applied)) { return Status::kNonFiniteUpdate; }
    if (!(applied > 0)) { return Status::kDegenerateUpdate; }
    r.step_norm = applied;
    divergences(v, next_mean_, next_stddev_, r.kl_divergence, r.renyi2_divergence);
    return Status::kOk;
  }

  const Vector& next_mean() const noexcept { return next_mean_; }
  const Vector& next_stddev() const noexcept { return next_stddev_; }
  /// The last estimate's gradient in absolute units (return units per unit of η, τ).
  void scaled_gradient(Vector& d_mean, Vector& d_stddev) const noexcept {
    d_mean.noalias() = gradient_scale_ * gradient_mean_;
    d_stddev.noalias() = gradient_scale_ * gradient_stddev_;
  }


 private:
  /// Behaviour distribution of generation `g`, or nullptr if not stored.
  static const GenerationRecord* find_generation(const View& v, std::uint32_t g) noexcept {
    if (g > v.generation) { return nullptr; }
    const GenerationRecord* rec = v.generations.newest(v.generation - g);
    return (rec != nullptr && rec->generation == g) ? rec : nullptr;
  }

  /// How many of the newest rollouts the estimate uses (before ESS selection).
  static std::size_t candidate_window(const View& v) noexcept {
    const std::size_t n = v.config.samples_per_update;
    std::size_t m = v.config.estimator == Estimator::kOnPolicy ? n : v.config.reuse_window;
    m = std::min(m, v.ring.size());
    if (v.config.estimator == Estimator::kImportanceWeighted &&
        v.config.weighting == Weighting::kBalanceHeuristic) {
      std::size_t usable = 0;  // stop at the first rollout whose ρ' is no longer stored
      while (usable < m && find_generation(v, v.ring.at_age(usable).generation) != nullptr) { ++usable; }
      m = usable;
    }
    return m;
  }

  /// Fills log_weight_[0..m) (newest first) and returns the maximum.
  Scalar compute_log_weights(const View& v, std::size_t m) noexcept {
    Scalar max_lw = -std::numeric_limits<Scalar>::infinity();
    for (std::size_t i = 0; i < m; ++i) {
      const Record& rec = v.ring.at_age(i);
      Scalar lw = 0;
      if (v.config.estimator == Estimator::kImportanceWeighted) {
        const Scalar log_target = v.distribution.log_density(rec.theta, v.log_normaliser);
        lw = log_target - (v.config.weighting == Weighting::kBalanceHeuristic
                               ? mixture_log_density(v, rec.theta, m)
                               : rec.behaviour_log_density);
      }
      log_weight_[i] = lw;
      max_lw = std::max(max_lw, lw);
    }
    return max_lw;
  }

  /// log Σ_k (n_k/m) p(θ | ρ'_k) over the generations k of the newest m rollouts.
  static Scalar mixture_log_density(const View& v, const Vector& theta, std::size_t m) noexcept {
    // Generations are non-increasing with age: walk runs of equal generation.
    Scalar terms_max = -std::numeric_limits<Scalar>::infinity();
    std::array<Scalar, GenerationSlots> log_terms{};
    std::size_t runs = 0;
    for (std::size_t i = 0; i < m && runs < GenerationSlots;) {
      const std::uint32_t g = v.ring.at_age(i).generation;
      std::size_t count = 0;
      while (i < m && v.ring.at_age(i).generation == g) { ++i; ++count; }
      const GenerationRecord* gen = find_generation(v, g);
      if (gen == nullptr) { continue; }  // excluded by candidate_window(); defensive
      const Scalar lp = gen->distribution.log_density(theta, gen->log_normaliser);
      log_terms[runs] = lp + std::log(static_cast<Scalar>(count) / static_cast<Scalar>(m));
      terms_max = std::max(terms_max, log_terms[runs]);
      ++runs;
    }
    Scalar sum = 0;
    for (std::size_t k = 0; k < runs; ++k) { sum += std::exp(log_terms[k] - terms_max); }
    return terms_max + std::log(sum);
  }

  /// Running Σw and Σw² of weights given as log weights relative to their
  /// maximum (scale-free: ESS = (Σw)²/Σw² does not depend on the scale).
  struct WeightSums {
    Scalar sum = 0;
    Scalar sum_sq = 0;
    void add(Scalar log_weight, Scalar max_log_weight) noexcept {
      const Scalar w = std::exp(log_weight - max_log_weight);
      sum += w;
      sum_sq += w * w;
    }
    Scalar ess() const noexcept { return sum_sq > 0 ? sum * sum / sum_sq : 0; }
  };

  /// ESS of the newest m weights.
  Scalar ess_of_prefix(std::size_t m, Scalar max_lw) const noexcept {
    WeightSums sums;
    for (std::size_t i = 0; i < m; ++i) { sums.add(log_weight_[i], max_lw); }
    return sums.ess();
  }

  /// Largest window M in [N, m] with ESS(M) ≥ min_ess_fraction·M, in one pass.
  std::size_t adaptive_window(const View& v, std::size_t m) noexcept {
    const Scalar max_lw = compute_log_weights(v, m);
    std::size_t best = std::min<std::size_t>(v.config.samples_per_update, m);
    WeightSums sums;
    for (std::size_t i = 0; i < m; ++i) {
      sums.add(log_weight_[i], max_lw);
      const std::size_t size = i + 1U;
      if (size >= v.config.samples_per_update && sums.ess() >= v.config.min_ess_fraction * static_cast<Scalar>(size)) {
        best = size;
      }
    }
    return best;
  }

 public:
  /// Fills gradient_mean_/gradient_stddev_ with g in relative weight scale
  /// and sets scale_ so that g = scale_ · gradient_*. Does not change ρ.
  Status estimate(const View& v, Report& r) noexcept {
    std::size_t m = candidate_window(v);
    if (m == 0U) { return Status::kDegenerateUpdate; }
    if (v.config.estimator == Estimator::kImportanceWeighted && v.config.window == ReuseWindow::kAdaptiveEss) {
      m = adaptive_window(v, m);
    }
    const Scalar max_lw = compute_log_weights(v, m);
    const Scalar m_s = static_cast<Scalar>(m);
    r.window = static_cast<std::uint32_t>(m);
    r.max_log_weight = max_lw;
    r.effective_sample_size = ess_of_prefix(m, max_lw);
    if (!std::isfinite(max_lw)) { return Status::kDegenerateUpdate; }

    // Weights. weight_[i] is the weight in absolute scale, relative_[i] the
    // same divided by the largest (used wherever only ratios matter, so a
    // huge max weight cannot overflow b*).
    Scalar sum_relative = 0;
    for (std::size_t i = 0; i < m; ++i) {
      relative_[i] = std::exp(log_weight_[i] - max_lw);
      sum_relative += relative_[i];
    }
    Scalar absolute_scale = std::exp(max_lw);  // may overflow to Inf for kPlain
    if (v.config.estimator == Estimator::kImportanceWeighted) {
      if (v.config.weighting == Weighting::kSelfNormalized) {
        absolute_scale = m_s / sum_relative;  // mean weight becomes 1
      } else if (v.config.weighting == Weighting::kTruncated) {
        const Scalar c = v.config.truncation_factor > 0 ? v.config.truncation_factor : std::sqrt(m_s);
        const Scalar cap = c * sum_relative / m_s;
        sum_relative = 0;
        for (std::size_t i = 0; i < m; ++i) {
          relative_[i] = std::min(relative_[i], cap);
          sum_relative += relative_[i];
        }
      }
    }
    if (!(absolute_scale > 0)) { return Status::kDegenerateUpdate; }  // every weight underflowed

    // Weighted return statistics and the baseline.
    Scalar mean_r = 0;
    for (std::size_t i = 0; i < m; ++i) { mean_r += relative_[i] * v.ring.at_age(i).return_value; }
    mean_r /= sum_relative;
    Scalar var_r = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const Scalar d = v.ring.at_age(i).return_value - mean_r;
      var_r += relative_[i] * d * d;
    }
    var_r /= sum_relative;
    r.mean_return = mean_r;
    r.return_stddev = std::sqrt(var_r);

    Scalar b = 0;
    if (v.config.baseline == Baseline::kMean) {
      b = mean_r;
    } else if (v.config.baseline == Baseline::kOptimal) {
      Scalar num = 0;
      Scalar den = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const Record& rec = v.ring.at_age(i);
        const Scalar q = relative_[i] * relative_[i] * v.distribution.score_norm_squared(rec.theta);
        num += q * rec.return_value;
        den += q;
      }
      b = den > 0 ? num / den : 0;
    }
    r.baseline = b;

    // g = (1/M) Σ (R − b) w ∇ρ log p(θ|ρ), accumulated in relative scale.
    gradient_mean_.setZero();
    gradient_stddev_.setZero();
    for (std::size_t i = 0; i < m; ++i) {
      const Record& rec = v.ring.at_age(i);
      v.distribution.scores(rec.theta, score_mean_, score_stddev_);
      const Scalar coefficient = (rec.return_value - b) * relative_[i];
      gradient_mean_.noalias() += coefficient * score_mean_;
      gradient_stddev_.noalias() += coefficient * score_stddev_;
    }
    gradient_scale_ = absolute_scale / m_s;
    return Status::kOk;
  }

 private:
  /// Standard deviation of the window's returns without weights: the scale
  /// of the natural step. A dominant weight cannot shrink it.
  static Scalar unweighted_return_stddev(const View& v, std::size_t m) noexcept {
    Scalar mean = 0;
    for (std::size_t i = 0; i < m; ++i) { mean += v.ring.at_age(i).return_value; }
    mean /= static_cast<Scalar>(m);
    Scalar var = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const Scalar d = v.ring.at_age(i).return_value - mean;
      var += d * d;
    }
    return std::sqrt(var / static_cast<Scalar>(m));
  }

  /// kNatural: Δη = ε τ ⊙ ĝ_z, Δ log τ = ε_τ ĝ_logτ with the returns
  /// standardised by their unweighted spread; |Δ log τ_i| clipped, then the
  /// whole step scaled into the KL trust region (second-order KL in the
  /// Fisher metric of (η, log τ): ½ Σ (Δη/τ)² + Σ (Δ log τ)²).
  Status propose_natural_step(const View& v, Report& r) noexcept {
    if (r.effective_sample_size < v.config.min_update_ess) { return Status::kDegenerateUpdate; }
    const std::size_t m = r.window;
    const Scalar spread = unweighted_return_stddev(v, m);
    if (!(spread > std::numeric_limits<Scalar>::epsilon() * (std::fabs(r.mean_return) + 1))) {
      return Status::kDegenerateUpdate;  // all returns equal: no direction to follow
    }
    r.return_stddev = spread;
    const Scalar factor = gradient_scale_ / spread;  // absolute weights / M / σ_R
    if (!std::isfinite(factor)) { return Status::kNonFiniteUpdate; }
    // gradient_mean_ = Σ c w̃ (θ−η)/τ², gradient_stddev_ = Σ c w̃ ((θ−η)²−τ²)/τ³:
    // the natural directions are τ² g_η (so Δη = ε τ² g_η) and τ g_τ / 2 in log τ.
    const auto tau = v.distribution.stddev.array();
    step_mean_.array() = (v.config.learning_rate * factor) * tau.square() * gradient_mean_.array();
    step_stddev_.array() = (v.config.stddev_learning_rate * factor * static_cast<Scalar>(0.5)) * tau *
                           gradient_stddev_.array();  // Δ log τ
    if (!v.config.learn_stddev) { step_stddev_.setZero(); }
    if (!step_mean_.allFinite() || !step_stddev_.allFinite()) { return Status::kNonFiniteUpdate; }
    const Scalar clip = v.config.max_log_stddev_step;
    step_stddev_ = step_stddev_.cwiseMax(-clip).cwiseMin(clip);
    const Scalar kl = static_cast<Scalar>(0.5) * step_mean_.cwiseQuotient(v.distribution.stddev).squaredNorm() +
                      step_stddev_.squaredNorm();
    if (!std::isfinite(kl)) { return Status::kNonFiniteUpdate; }
    Scalar shrink = 1;
    if (kl > v.config.max_kl_step) { shrink = std::sqrt(v.config.max_kl_step / kl); }
    r.step_shrink = shrink;
    next_mean_.noalias() = v.distribution.mean + shrink * step_mean_;
    next_stddev_.array() = tau * (shrink * step_stddev_.array()).exp();
    next_stddev_ = next_stddev_.cwiseMax(v.config.min_stddev).cwiseMin(v.config.max_stddev);
    return Status::kOk;
  }

  /// kNormalized: Δη = ε τ² g_η / σ_R, Δτ = ε τ²/2 g_τ / σ_R, σ_R weighted.
  Status propose_normalized_step(const View& v, Report& r) noexcept {
    if (!(r.return_stddev > std::numeric_limits<Scalar>::epsilon() * (std::fabs(r.mean_return) + 1))) {
      return Status::kDegenerateUpdate;  // all returns equal: no direction to follow
    }
    const Scalar step = v.config.learning_rate * gradient_scale_ / r.return_stddev;
    const auto tau2 = v.distribution.stddev.array().square();
    step_mean_.array() = step * tau2 * gradient_mean_.array();
    step_stddev_.array() = (step * static_cast<Scalar>(0.5)) * tau2 * gradient_stddev_.array();
    return apply_additive_step(v);
  }

  /// kFixed: ρ ← ρ + ε ĝ (the paper).
  Status propose_fixed_step(const View& v) noexcept {
    const Scalar step = v.config.learning_rate * gradient_scale_;
    step_mean_.noalias() = step * gradient_mean_;
    step_stddev_.noalias() = step * gradient_stddev_;
    return apply_additive_step(v);
  }

  Status apply_additive_step(const View& v) noexcept {
    if (!v.config.learn_stddev) { step_stddev_.setZero(); }
    if (!step_mean_.allFinite() || !step_stddev_.allFinite()) { return Status::kNonFiniteUpdate; }
    next_mean_.noalias() = v.distribution.mean + step_mean_;
    next_stddev_.noalias() = v.distribution.stddev + step_stddev_;
    next_stddev_ = next_stddev_.cwiseMax(v.config.min_stddev).cwiseMin(v.config.max_stddev);
    return Status::kOk;
  }

  /// Closed-form KL(new ‖ old) and Rényi-2 D₂(new ‖ old) of two diagonal
  /// Gaussians, nats. D₂ = +Inf when some τ_new² ≥ 2 τ_old². O(P), 2P logs.
  static void divergences(const View& v, const Vector& mean, const Vector& stddev, Scalar& kl, Scalar& d2) noexcept {
    kl = 0;
    d2 = 0;
    for (int i = 0; i < P; ++i) {
      const Scalar so2 = v.distribution.stddev(i) * v.distribution.stddev(i);
      const Scalar sn2 = stddev(i) * stddev(i);
      const Scalar dm = mean(i) - v.distribution.mean(i);
      kl += static_cast<Scalar>(0.5) * (std::log(so2 / sn2) + (sn2 + dm * dm) / so2 - 1);
      const Scalar mix = 2 * so2 - sn2;
      if (!(mix > 0)) {
        d2 = std::numeric_limits<Scalar>::infinity();
      } else if (std::isfinite(d2)) {
        d2 += static_cast<Scalar>(0.5) * std::log(so2 / sn2) + static_cast<Scalar>(0.5) * std::log(so2 / mix) +
              dm * dm / mix;
      }
    }
  }


  std::array<Scalar, Capacity> log_weight_{};
  std::array<Scalar, Capacity> relative_{};
  Vector gradient_mean_ = Vector::Zero(), gradient_stddev_ = Vector::Zero();
  Vector score_mean_ = Vector::Zero(), score_stddev_ = Vector::Zero();
  Vector step_mean_ = Vector::Zero(), step_stddev_ = Vector::Zero();
  Vector next_mean_ = Vector::Zero(), next_stddev_ = Vector::Zero();
  Scalar gradient_scale_ = 0;
};

}  // namespace detail
}  // namespace iwpgpe
