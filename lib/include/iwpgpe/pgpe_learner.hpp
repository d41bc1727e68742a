// iwpgpe/pgpe_learner.hpp — PGPE and importance-weighted PGPE (IW-PGPE).
//
// Zhao, Hachiya, Tangkaratt, Morimoto, Sugiyama, "Efficient sample reuse in
// policy gradients with parameter-based exploration", Neural Computation
// 25(6), 2013; used on CB-i by Sugimoto et al.
//
// θ ∈ R^P is drawn once per rollout from p(θ|ρ) = N(η, diag τ²). After every
// N recorded rollouts, update() follows the estimated gradient of the
// expected return with respect to ρ = (η, τ), reusing the newest N' rollouts
// of the ring, each weighted by w = p(θ|ρ)/p(θ|ρ'), ρ' the distribution that
// drew it, with the variance-optimal constant baseline b*.
//
// Control-loop use (each call O(P) unless stated, none allocates or blocks):
//
//   learner.draw(theta);            // at the start of a rollout
//   ... run the deterministic policy u = Θᵀφ(x) for T ticks, sum R ...
//   learner.record_return(R);       // or discard_pending() if it was cut short
//   if (learner.update_due()) learner.update(&report);   // O(N'·P)
//
// Memory: everything is inside the object (sizeof(PgpeLearner) — see
// bytes_per_rollout() and the README for the figures); nothing on the heap.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include "iwpgpe/diagonal_gaussian.hpp"
#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/pgpe_config.hpp"
#include "iwpgpe/ring_buffer.hpp"
#include "iwpgpe/rng.hpp"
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

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity = 16>
class PgpeLearner {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");
  static_assert(P > 0, "need at least one policy parameter");
  static_assert(Capacity > 0, "the rollout ring needs a capacity of at least one");
  static_assert(Capacity <= 65535U, "window sizes are converted to Scalar and uint32: keep the ring below 65536 rollouts");

 public:
  using Vector = Eigen::Matrix<Scalar, P, 1>;
  using Config = PgpeConfig<Scalar>;
  using Record = RolloutRecord<Scalar, P>;
  using Report = UpdateReport<Scalar>;
  static constexpr int kParams = P;
  static constexpr std::size_t kCapacity = Capacity;
  static constexpr std::size_t kGenerationCapacity = GenerationCapacity;

  /// Bytes one reused rollout occupies in the ring.
  static constexpr std::size_t bytes_per_rollout() noexcept { return sizeof(Record); }

  /// PgpeConfig{} fitted to this learner's capacities: N and N' clamped to
  /// Capacity, and self-normalised weights in place of the balance heuristic
  /// when no generations are stored. Always passes validate(). O(1).
  static constexpr Config default_config() noexcept {
    Config c{};
    if (c.samples_per_update > Capacity) { c.samples_per_update = static_cast<std::uint32_t>(Capacity); }
    if (c.reuse_window > Capacity) { c.reuse_window = static_cast<std::uint32_t>(Capacity); }
    if (c.reuse_window < c.samples_per_update) { c.reuse_window = c.samples_per_update; }
    if (c.symmetric_sampling && (c.samples_per_update % 2U) != 0U) { c.symmetric_sampling = false; }
    if (GenerationCapacity == 0U && c.weighting == Weighting::kBalanceHeuristic) {
      c.weighting = Weighting::kSelfNormalized;
    }
    return c;
  }

  /// default_config(), η = 0, seed 0: valid and ready to draw whatever the
  /// capacities. Cannot fail.
  PgpeLearner() noexcept { reset(default_config(), Vector::Zero(), 0U); }

  /// Checks every range of `config` against this compile-time capacity.
  /// Returns kOk, kInvalidConfig, or kUnsupported (balance heuristic without
  /// generation storage). Cannot modify anything. O(1).
  static Status validate(const Config& c) noexcept {
    const auto finite_positive = [](Scalar x) { return std::isfinite(x) && x > 0; };
    if (c.samples_per_update < 1U || c.samples_per_update > Capacity) { return Status::kInvalidConfig; }
    if (c.estimator == Estimator::kImportanceWeighted &&
        (c.reuse_window < c.samples_per_update || c.reuse_window > Capacity)) {
      return Status::kInvalidConfig;
    }
    if (!finite_positive(c.learning_rate) || !finite_positive(c.min_stddev) ||
        !std::isfinite(c.max_stddev) || !std::isfinite(c.initial_stddev) ||
        c.min_stddev > c.initial_stddev || c.initial_stddev > c.max_stddev) {
      return Status::kInvalidConfig;
    }
    if (!(c.min_ess_fraction > 0) || c.min_ess_fraction > 1) { return Status::kInvalidConfig; }
    if (!std::isfinite(c.truncation_factor) || c.truncation_factor < 0 ||
        (c.truncation_factor > 0 && c.truncation_factor < 1)) {
      return Status::kInvalidConfig;
    }
    if (c.symmetric_sampling && (c.samples_per_update % 2U) != 0U) { return Status::kInvalidConfig; }
    if (c.weighting == Weighting::kBalanceHeuristic && GenerationCapacity == 0U) {
      return Status::kUnsupported;
    }
    return Status::kOk;
  }

  /// Starts learning afresh: η = initial_mean, τ = initial_stddev, empty
  /// ring, generator seeded with `seed`. On any failure (invalid config,
  /// non-finite mean) nothing changes. Counters are kept (they only go up).
  /// O(Capacity) to clear the ring, P logarithms.
  Status configure(const Config& config, const Vector& initial_mean, std::uint64_t seed) noexcept {
    const Status valid = validate(config);
    if (valid != Status::kOk) { return counters_.note(valid); }
    if (!initial_mean.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
    reset(config, initial_mean, seed);
    return Status::kOk;
  }


 private:
  // configure()'s body, shared with the constructor; `config` already valid.
  void reset(const Config& config, const Vector& initial_mean, std::uint64_t seed) noexcept {
    config_ = config;
    distribution_.mean = initial_mean;
    distribution_.stddev.setConstant(config.initial_stddev);
    log_normaliser_ = distribution_.log_normaliser();
    normal_ = NormalSampler<Scalar>(Pcg32(seed));
    ring_.clear();
    generations_.clear();
    generation_ = 0;
    remember_generation();
    has_pending_ = false;
    has_mirror_ = false;
    new_rollouts_ = 0;
  }

 public:
  /// Replaces the estimator options (estimator, weighting, baseline, step
  /// rule, window, ε, τ bounds, ...) keeping ρ, the ring and the generation,
  /// e.g. to compare estimators on the same data. Fails, changing nothing,
  /// with validate()'s codes, kOutOfRange (the current τ lies outside the new
  /// bounds) or kRolloutInProgress (changing symmetric pairing mid-pair).
  /// O(P).
  Status set_options(const Config& config) noexcept {
    const Status valid = validate(config);
    if (valid != Status::kOk) { return counters_.note(valid); }
    if (has_pending_) { return counters_.note(Status::kRolloutInProgress); }
    if ((distribution_.stddev.array() < config.min_stddev).any() ||
        (distribution_.stddev.array() > config.max_stddev).any()) {
      return counters_.note(Status::kOutOfRange);
    }
    config_ = config;
    has_mirror_ = false;
    return Status::kOk;
  }

  /// Replaces ρ (e.g. restoring a checkpoint). Fails with kNonFiniteInput or
  /// kOutOfRange (τ outside [min_stddev, max_stddev]) and then changes nothing;
  /// on success it starts a new generation, so the ring's samples are
  /// re-weighted against the new ρ. Refused (kRolloutInProgress) while a
  /// drawn θ is pending. O(P).
  Status set_distribution(const Vector& mean, const Vector& stddev) noexcept {
    if (has_pending_) { return counters_.note(Status::kRolloutInProgress); }
    if (!mean.allFinite() || !stddev.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
    if ((stddev.array() < config_.min_stddev).any() || (stddev.array() > config_.max_stddev).any()) {
      return counters_.note(Status::kOutOfRange);
    }
    distribution_.mean = mean;
    distribution_.stddev = stddev;
    start_new_generation();
    return Status::kOk;
  }

  /// Draws θ for the next rollout from the current ρ and keeps it pending
  /// until record_return() or discard_pending(). Fails with
  /// kRolloutInProgress (θ is set to the pending draw), or kUpdateDue (N
  /// rollouts are in: call update() first; θ is set to η, the mean policy).
  /// Cost: O(P), P normal deviates (none for the mirrored half of a
  /// symmetric pair).
  Status draw(Vector& theta) noexcept {
    if (has_pending_) {
      theta = pending_theta_;
      return counters_.note(Status::kRolloutInProgress);
    }
    if (update_due()) {
      theta = distribution_.mean;
      return counters_.note(Status::kUpdateDue);
    }
    if (config_.symmetric_sampling) {
      if (has_mirror_) {
        theta.noalias() = distribution_.mean - distribution_.stddev.cwiseProduct(mirror_z_);
        has_mirror_ = false;
      } else {
        DiagonalGaussian<Scalar, P>::sample_standard(normal_, mirror_z_);
        theta.noalias() = distribution_.mean + distribution_.stddev.cwiseProduct(mirror_z_);
        has_mirror_ = true;
      }
    } else {
      distribution_.sample(normal_, theta);
    }
    pending_theta_ = theta;
    pending_log_density_ = distribution_.log_density(theta, log_normaliser_);
    has_pending_ = true;
    return Status::kOk;
  }

  /// Records the return of the pending rollout into the ring (evicting the
  /// oldest when full). Fails with kNoPendingRollout or kNonFiniteInput (NaN
  /// or Inf return: the pending θ stays pending, so the caller may retry or
  /// discard). Units: whatever the task's reward is, summed with discount. O(P).
  Status record_return(Scalar return_value) noexcept {
    if (!has_pending_) { return counters_.note(Status::kNoPendingRollout); }
    if (!std::isfinite(return_value)) { return counters_.note(Status::kNonFiniteInput); }
    push_record(pending_theta_, return_value, pending_log_density_);
    has_pending_ = false;
    return Status::kOk;
  }

  /// Records a rollout whose θ the caller drew from the current ρ by other
  /// means (e.g. replayed from a log). Its behaviour density is taken as the
  /// current p(θ|ρ). Fails with kRolloutInProgress, kUpdateDue or
  /// kNonFiniteInput (NaN/Inf θ or return); nothing changes then. O(P).
  Status record_rollout(const Vector& theta, Scalar return_value) noexcept {
    if (has_pending_) { return counters_.note(Status::kRolloutInProgress); }
    if (update_due()) { return counters_.note(Status::kUpdateDue); }
    if (!theta.allFinite() || !std::isfinite(return_value)) {
      return counters_.note(Status::kNonFiniteInput);
    }
    push_record(theta, return_value, distribution_.log_density(theta, log_normaliser_));
    return Status::kOk;
  }

  /// Drops the pending θ (a rollout cut short by a fault is not a valid
  /// sample of its return). For symmetric sampling the pair is broken: the
  /// next draw starts a fresh pair (each member is marginally N(η, τ²), so a
  /// lone half is still a valid sample). Fails with kNoPendingRollout. O(1).
  Status discard_pending() noexcept {
    if (!has_pending_) { return counters_.note(Status::kNoPendingRollout); }
    has_pending_ = false;
    has_mirror_ = false;
    return Status::kOk;
  }

  /// True when N rollouts were recorded since the last update.
  bool update_due() const noexcept { return new_rollouts_ >= config_.samples_per_update; }

  /// One gradient step of ρ from the window of reused rollouts.
  /// Returns kOk; kNotReady (fewer than N new rollouts, nothing changes);
  /// kDegenerateUpdate (all weights underflowed, returns all equal, or zero
  /// gradient) or kNonFiniteUpdate (the step overflowed): ρ is unchanged in
  /// both, the N new rollouts stay in the ring and the learner goes on
  /// collecting. `report` may be null.
  /// Cost: O(M·P) for M = window (O(M·G·P) with the balance heuristic over G
  /// generations), M·P logarithms-free passes plus M exponentials; no memory
  /// beyond the object's own scratch.
  Status update(Report* report = nullptr) noexcept {
    Report r;
    r.generation = generation_;
    if (!update_due()) {
      r.status = counters_.note(Status::kNotReady);
      if (report != nullptr) { *report = r; }
      return r.status;
    }
    new_rollouts_ = 0;
    r.status = counters_.note(compute_step(r));
    r.generation = generation_;
    if (report != nullptr) { *report = r; }
    return r.status;
  }

  /// The gradient estimate ĝ = (1/M) Σ (R_n − b) w_n ∇ρ log p(θ_n|ρ) of the
  /// current window under the configured estimator, weights and baseline,
  /// without stepping (for diagnostics and tests; update() uses the same
  /// computation). ρ, the ring and the due state are unchanged. Fails with
  /// kDegenerateUpdate (empty window or all weights underflow) or
  /// kNonFiniteUpdate (a weight overflowed); the outputs are then zero.
  /// Cost O(M·P). Units: return units per unit of η and τ.
  Status gradient(Vector& d_mean, Vector& d_stddev, Report* report = nullptr) noexcept {
    Report r;
    r.generation = generation_;
    r.status = estimate(r);
    d_mean.setZero();
    d_stddev.setZero();
    if (r.status == Status::kOk) {
      d_mean.noalias() = gradient_scale_ * gradient_mean_;
      d_stddev.noalias() = gradient_scale_ * gradient_stddev_;
      if (!d_mean.allFinite() || !d_stddev.allFinite()) {
        d_mean.setZero();
        d_stddev.setZero();
        r.status = Status::kNonFiniteUpdate;
      }
    }
    if (report != nullptr) { *report = r; }
    return counters_.note(r.status);
  }

  // ---- read-only access ---------------------------------------------------
  const Vector& mean() const noexcept { return distribution_.mean; }
  const Vector& stddev() const noexcept { return distribution_.stddev; }
  const DiagonalGaussian<Scalar, P>& distribution() const noexcept { return distribution_; }
  const Config& config() const noexcept { return config_; }
  const RingBuffer<Record, Capacity>& rollouts() const noexcept { return ring_; }
  const StatusCounters& counters() const noexcept { return counters_; }
  std::uint32_t generation() const noexcept { return generation_; }
  std::uint32_t new_rollouts() const noexcept { return new_rollouts_; }
  bool has_pending() const noexcept { return has_pending_; }

 private:
  struct GenerationRecord {
    DiagonalGaussian<Scalar, P> distribution;
    Scalar log_normaliser = 0;
    std::uint32_t generation = 0;
  };
  static constexpr std::size_t kGenerationSlots = GenerationCapacity > 0 ? GenerationCapacity : 1U;

  static constexpr Scalar kTiny = std::numeric_limits<Scalar>::min();

  void push_record(const Vector& theta, Scalar return_value, Scalar log_density) noexcept {
    Record record;
    record.theta = theta;
    record.return_value = return_value;
    record.behaviour_log_density = log_density;
    record.generation = generation_;
    (void)ring_.push(record);
    ++new_rollouts_;
  }

  void remember_generation() noexcept {
    if constexpr (GenerationCapacity > 0) {
      GenerationRecord g;
      g.distribution = distribution_;
      g.log_normaliser = log_normaliser_;
      g.generation = generation_;
      (void)generations_.push(g);
    }
  }

  void start_new_generation() noexcept {
    log_normaliser_ = distribution_.log_normaliser();
    ++generation_;
    remember_generation();
    has_mirror_ = false;
  }

  /// Behaviour distribution of generation `g`, or nullptr if not stored.
  const GenerationRecord* find_generation(std::uint32_t g) const noexcept {
    if (g > generation_) { return nullptr; }
    const GenerationRecord* rec = generations_.newest(generation_ - g);
    return (rec != nullptr && rec->generation == g) ? rec : nullptr;
  }

  /// How many of the newest rollouts the estimate uses (before ESS selection).
  std::size_t candidate_window() const noexcept {
    const std::size_t n = config_.samples_per_update;
    std::size_t m = config_.estimator == Estimator::kOnPolicy ? n : config_.reuse_window;
    m = std::min(m, ring_.size());
    if (config_.estimator == Estimator::kImportanceWeighted &&
        config_.weighting == Weighting::kBalanceHeuristic) {
      std::size_t usable = 0;  // stop at the first rollout whose ρ' is no longer stored
      while (usable < m && find_generation(ring_.at_age(usable).generation) != nullptr) { ++usable; }
      m = usable;
    }
    return m;
  }

  /// Fills log_weight_[0..m) (newest first) and returns the maximum.
  Scalar compute_log_weights(std::size_t m) noexcept {
    Scalar max_lw = -std::numeric_limits<Scalar>::infinity();
    for (std::size_t i = 0; i < m; ++i) {
      const Record& rec = ring_.at_age(i);
      Scalar lw = 0;
      if (config_.estimator == Estimator::kImportanceWeighted) {
        const Scalar log_target = distribution_.log_density(rec.theta, log_normaliser_);
        lw = log_target - (config_.weighting == Weighting::kBalanceHeuristic
                               ? mixture_log_density(rec.theta, m)
                               : rec.behaviour_log_density);
      }
      log_weight_[i] = lw;
      max_lw = std::max(max_lw, lw);
    }
    return max_lw;
  }

  /// log Σ_k (n_k/m) p(θ | ρ'_k) over the generations k of the newest m rollouts.
  Scalar mixture_log_density(const Vector& theta, std::size_t m) const noexcept {
    // Generations are non-increasing with age: walk runs of equal generation.
    Scalar terms_max = -std::numeric_limits<Scalar>::infinity();
    std::array<Scalar, kGenerationSlots> log_terms{};
    std::size_t runs = 0;
    for (std::size_t i = 0; i < m && runs < kGenerationSlots;) {
      const std::uint32_t g = ring_.at_age(i).generation;
      std::size_t count = 0;
      while (i < m && ring_.at_age(i).generation == g) { ++i; ++count; }
      const GenerationRecord* gen = find_generation(g);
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
  std::size_t adaptive_window(std::size_t m) noexcept {
    const Scalar max_lw = compute_log_weights(m);
    std::size_t best = std::min<std::size_t>(config_.samples_per_update, m);
    WeightSums sums;
    for (std::size_t i = 0; i < m; ++i) {
      sums.add(log_weight_[i], max_lw);
      const std::size_t size = i + 1U;
      if (size >= config_.samples_per_update && sums.ess() >= config_.min_ess_fraction * static_cast<Scalar>(size)) {
        best = size;
      }
    }
    return best;
  }

  /// Fills gradient_mean_/gradient_stddev_ with g in relative weight scale
  /// and sets scale_ so that g = scale_ · gradient_*. Does not change ρ.
  Status estimate(Report& r) noexcept {
    std::size_t m = candidate_window();
    if (m == 0U) { return Status::kDegenerateUpdate; }
    if (config_.estimator == Estimator::kImportanceWeighted && config_.window == ReuseWindow::kAdaptiveEss) {
      m = adaptive_window(m);
    }
    const Scalar max_lw = compute_log_weights(m);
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
    if (config_.estimator == Estimator::kImportanceWeighted) {
      if (config_.weighting == Weighting::kSelfNormalized) {
        absolute_scale = m_s / sum_relative;  // mean weight becomes 1
      } else if (config_.weighting == Weighting::kTruncated) {
        const Scalar c = config_.truncation_factor > 0 ? config_.truncation_factor : std::sqrt(m_s);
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
    for (std::size_t i = 0; i < m; ++i) { mean_r += relative_[i] * ring_.at_age(i).return_value; }
    mean_r /= sum_relative;
    Scalar var_r = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const Scalar d = ring_.at_age(i).return_value - mean_r;
      var_r += relative_[i] * d * d;
    }
    var_r /= sum_relative;
    r.mean_return = mean_r;
    r.return_stddev = std::sqrt(var_r);

    Scalar b = 0;
    if (config_.baseline == Baseline::kMean) {
      b = mean_r;
    } else if (config_.baseline == Baseline::kOptimal) {
      Scalar num = 0;
      Scalar den = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const Record& rec = ring_.at_age(i);
        const Scalar q = relative_[i] * relative_[i] * distribution_.score_norm_squared(rec.theta);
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
      const Record& rec = ring_.at_age(i);
      distribution_.scores(rec.theta, score_mean_, score_stddev_);
      const Scalar coefficient = (rec.return_value - b) * relative_[i];
      gradient_mean_.noalias() += coefficient * score_mean_;
      gradient_stddev_.noalias() += coefficient * score_stddev_;
    }
    gradient_scale_ = absolute_scale / m_s;
    return Status::kOk;
  }

  Status compute_step(Report& r) noexcept {
    const Status estimated = estimate(r);
    if (estimated != Status::kOk) { return estimated; }
    const Scalar mean_r = r.mean_return;
    Scalar factor = gradient_scale_;
    if (config_.step_rule == StepRule::kNormalized) {
      if (!(r.return_stddev > std::numeric_limits<Scalar>::epsilon() * (std::fabs(mean_r) + 1))) {
        return Status::kDegenerateUpdate;  // all returns equal: no direction to follow
      }
      factor /= r.return_stddev;
    }
    const Scalar step = config_.learning_rate * factor;
    if (config_.step_rule == StepRule::kNormalized) {
      const auto tau2 = distribution_.stddev.array().square();
      step_mean_.array() = step * tau2 * gradient_mean_.array();
      step_stddev_.array() = (step * static_cast<Scalar>(0.5)) * tau2 * gradient_stddev_.array();
    } else {
      step_mean_.noalias() = step * gradient_mean_;
      step_stddev_.noalias() = step * gradient_stddev_;
    }
    if (!config_.learn_stddev) { step_stddev_.setZero(); }
    if (!step_mean_.allFinite() || !step_stddev_.allFinite()) { return Status::kNonFiniteUpdate; }

    next_mean_.noalias() = distribution_.mean + step_mean_;
    next_stddev_.noalias() = distribution_.stddev + step_stddev_;
    next_stddev_ = next_stddev_.cwiseMax(config_.min_stddev).cwiseMin(config_.max_stddev);
    if (!next_mean_.allFinite()) { return Status::kNonFiniteUpdate; }
    const Scalar applied = std::sqrt((next_mean_ - distribution_.mean).squaredNorm() +
                                     (next_stddev_ - distribution_.stddev).squaredNorm());
    if (!(applied > 0)) { return Status::kDegenerateUpdate; }
    r.step_norm = applied;
    distribution_.mean = next_mean_;
    distribution_.stddev = next_stddev_;
    start_new_generation();
    return Status::kOk;
  }

  Config config_{};
  DiagonalGaussian<Scalar, P> distribution_{};
  Scalar log_normaliser_ = 0;
  NormalSampler<Scalar> normal_{};
  RingBuffer<Record, Capacity> ring_{};
  RingBuffer<GenerationRecord, kGenerationSlots> generations_{};
  std::uint32_t generation_ = 0;
  std::uint32_t new_rollouts_ = 0;
  Vector pending_theta_ = Vector::Zero();
  Scalar pending_log_density_ = 0;
  bool has_pending_ = false;
  Vector mirror_z_ = Vector::Zero();
  bool has_mirror_ = false;
  StatusCounters counters_{};
  // Update scratch, kept in the object so update() uses no stack arrays of
  // size Capacity and no heap.
  std::array<Scalar, Capacity> log_weight_{};
  std::array<Scalar, Capacity> relative_{};
  Vector gradient_mean_, gradient_stddev_, score_mean_, score_stddev_;
  Vector step_mean_, step_stddev_, next_mean_, next_stddev_;
  Scalar gradient_scale_ = 0;
};

}  // namespace iwpgpe
