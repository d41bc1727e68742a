// iwpgpe/reinforce_learner.hpp — REINFORCE (Williams 1992) for the same
// linear policy, for side-by-side comparison with PGPE: exploration is on the
// actions, u_t = Θᵀφ(x_t) + σ ⊙ ξ_t with ξ_t ~ N(0, I) drawn every tick, and
// the gradient of log π over the whole trajectory is accumulated as the
// rollout runs. The baseline is REINFORCE's own variance-optimal one, per
// component (Peters & Schaal 2008): b_i = Σ_n s_{n,i}² R_n / Σ_n s_{n,i}².
//
// Control-loop use:
//   learner.draw(theta);                      // θ = Θ, the rollout's mean policy
//   each tick: learner.act(phi, u);           // O(F·A)
//   learner.record_return(R);                 // or discard_pending()
//   if (learner.update_due()) learner.update(&report);   // O(N·(F+1)·A)
//
// θ is laid out as PGPE's: θ[a·F + f] = Θ(f, a) (column-major F×A).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include "iwpgpe/detail/reinforce_checkpoint.hpp"
#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"
#include "iwpgpe/update_report.hpp"

namespace iwpgpe {

template <typename Scalar>
struct ReinforceConfig {
  std::uint32_t samples_per_update = 5;                   ///< N ∈ [1, MaxBatch]
  Scalar learning_rate = static_cast<Scalar>(0.1);        ///< ε > 0
  Scalar initial_action_stddev = static_cast<Scalar>(0.1);///< σ at configure(), units of u
  Scalar min_action_stddev = static_cast<Scalar>(1e-3);
  Scalar max_action_stddev = static_cast<Scalar>(10);
  Baseline baseline = Baseline::kOptimal;  ///< kOptimal here is the per-component REINFORCE b*
  StepRule step_rule = StepRule::kNormalized;  ///< kNormalized: returns / σ_R, diagonal empirical Fisher
  bool learn_stddev = true;
};

template <typename Scalar, int F, int A, std::size_t MaxBatch>
class ReinforceLearner {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be float or double");
  static_assert(F > 0 && A > 0, "need at least one feature and one action");
  static_assert(MaxBatch > 0, "need room for at least one rollout per update");

 public:
  using ScalarType = Scalar;
  static constexpr std::size_t kMaxBatch = MaxBatch;
  static constexpr int kFeatures = F;
  static constexpr int kActions = A;
  static constexpr int kParams = F * A;
  static constexpr int kScores = F * A + A;  ///< Θ then σ
  using Vector = Eigen::Matrix<Scalar, kParams, 1>;
  using Features = Eigen::Matrix<Scalar, F, 1>;
  using Action = Eigen::Matrix<Scalar, A, 1>;
  using ScoreVector = Eigen::Matrix<Scalar, kScores, 1>;
  using Config = ReinforceConfig<Scalar>;
  using Report = UpdateReport<Scalar>;

  ReinforceLearner() noexcept { (void)configure(Config{}, Vector::Zero(), 0U); }

  /// Checks the ranges of `c`. Returns kOk or kInvalidConfig. O(1).
  static Status validate(const Config& c) noexcept;

  /// Starts afresh with Θ = initial_theta and σ = initial_action_stddev.
  /// On failure (kInvalidConfig, kNonFiniteInput) nothing changes. O(N·P).
  Status configure(const Config& config, const Vector& initial_theta, std::uint64_t seed) noexcept;

  /// Starts a rollout, with the same verb as PgpeLearner::draw(): `theta`
  /// is set to Θ, which stays fixed for the rollout (exploration is on the
  /// actions, drawn by act()). Fails, changing nothing but `theta` (= Θ),
  /// with kRolloutInProgress or kUpdateDue. O(P).
  Status draw(Vector& theta) noexcept;

  /// True while a rollout is started and not yet recorded or discarded
  /// (PgpeLearner's name for in_rollout()). O(1).
  bool has_pending() const noexcept { return in_rollout_; }

  /// Starts a rollout: clears the trajectory's score. Fails with
  /// kRolloutInProgress or kUpdateDue. O(P).
  Status begin_rollout() noexcept;

  /// One tick: u = Θᵀφ + σ⊙ξ, and the score ∇ log π(u|φ) is accumulated.
  /// Fails with kNoPendingRollout (u = Θᵀφ, nothing accumulated) or
  /// kNonFiniteInput (NaN/Inf φ: u = 0 and the rollout is spoiled — the
  /// caller must discard_pending()). Cost O(F·A), A normal deviates.
  Status act(const Features& phi, Action& u) noexcept;

  /// Stores the finished rollout's return with its score. Fails with
  /// kNoPendingRollout, kNonFiniteInput (NaN/Inf return or a spoiled
  /// rollout: the rollout stays open for discard_pending()). O(P).
  Status record_return(Scalar return_value) noexcept;

  /// Drops the open rollout. Fails with kNoPendingRollout. O(1).
  Status discard_pending() noexcept {
    if (!in_rollout_) { return counters_.note(Status::kNoPendingRollout); }
    in_rollout_ = false;
    spoiled_ = false;
    return Status::kOk;
  }

  bool update_due() const noexcept { return batch_size_ >= config_.samples_per_update; }

  /// Gradient step from the batch, then the batch is emptied. Returns kOk,
  /// kNotReady, kDegenerateUpdate (zero gradient or all returns equal under
  /// kNormalized) or kNonFiniteUpdate; on the last two Θ and σ are unchanged.
  /// Cost O(N·(P + A)), no memory beyond the object.
  Status update(Report* report = nullptr) noexcept;

  // ---- checkpoints (format: iwpgpe/checkpoint.hpp, detail/reinforce_checkpoint.hpp)

  /// Size of every checkpoint of this learner type, in bytes (fixed).
  static constexpr std::size_t kCheckpointBytes = detail::ReinforceCheckpoint<ReinforceLearner>::kBytes;
  static constexpr checkpoint::Signature checkpoint_signature() noexcept {
    return detail::ReinforceCheckpoint<ReinforceLearner>::signature();
  }
  /// Writes Θ, σ, the batch of recorded rollouts, the generator, counters,
  /// configuration and update count. A rollout in progress is not written
  /// (a learner loaded from it counts it in lost_rollouts()). Fails with
  /// kTruncated (out null or capacity < kCheckpointBytes). O(kCheckpointBytes).
  Status save(std::uint8_t* out, std::size_t capacity, std::size_t* written = nullptr) const noexcept;
  /// Checks a checkpoint without loading it: kOk, kTruncated, kCorruptData,
  /// kVersionMismatch or kShapeMismatch. Cannot modify anything. O(kCheckpointBytes).
  static Status check_checkpoint(const std::uint8_t* data, std::size_t size) noexcept;
  /// Replaces the whole state with a checkpoint's (counters included); on
  /// failure nothing changes. An open rollout is dropped on success.
  /// Two passes of O(kCheckpointBytes); no memory.
  Status load(const std::uint8_t* data, std::size_t size) noexcept;
  /// Rollouts open when a checkpoint in this learner's history was saved.
  std::uint32_t lost_rollouts() const noexcept { return lost_rollouts_; }

  const Vector& mean() const noexcept { return theta_; }
  const Action& action_stddev() const noexcept { return action_stddev_; }
  const StatusCounters& counters() const noexcept { return counters_; }
  const Config& config() const noexcept { return config_; }
  std::uint32_t generation() const noexcept { return generation_; }
  bool in_rollout() const noexcept { return in_rollout_; }

 private:
  template <class> friend struct detail::ReinforceCheckpoint;

  Status compute_step(Report& r) noexcept {
    const std::size_t n = batch_size_;
    const Scalar n_s = static_cast<Scalar>(n);
    r.window = static_cast<std::uint32_t>(n);
    r.effective_sample_size = n_s;
    Scalar mean_r = 0;
    for (std::size_t i = 0; i < n; ++i) { mean_r += returns_[i]; }
    mean_r /= n_s;
    Scalar var_r = 0;
    for (std::size_t i = 0; i < n; ++i) { var_r += (returns_[i] - mean_r) * (returns_[i] - mean_r); }
    r.mean_return = mean_r;
    r.return_stddev = std::sqrt(var_r / n_s);
    r.baseline = config_.baseline == Baseline::kMean ? mean_r : 0;

    // Per-component baseline and gradient; fisher_ = mean of s², the diagonal
    // of the empirical Fisher information.
    ScoreVector& grad = gradient_;
    grad.setZero();
    fisher_.setZero();
    for (int k = 0; k < kScores; ++k) {
      Scalar b = r.baseline;
      if (config_.baseline == Baseline::kOptimal) {
        Scalar num = 0;
        Scalar den = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const Scalar s2 = scores_[i](k) * scores_[i](k);
          num += s2 * returns_[i];
          den += s2;
        }
        b = den > 0 ? num / den : 0;
      }
      for (std::size_t i = 0; i < n; ++i) {
        grad(k) += scores_[i](k) * (returns_[i] - b);
        fisher_(k) += scores_[i](k) * scores_[i](k);
      }
    }
    grad /= n_s;
    fisher_ /= n_s;
    if (config_.step_rule == StepRule::kNormalized) {
      if (!(r.return_stddev > std::numeric_limits<Scalar>::epsilon() * (std::fabs(mean_r) + 1))) {
        return Status::kDegenerateUpdate;
      }
      const Scalar floor = std::numeric_limits<Scalar>::epsilon();
      step_.array() = (config_.learning_rate / r.return_stddev) * grad.array() / (fisher_.array() + floor);
    } else {
      step_.noalias() = config_.learning_rate * grad;
    }
    if (!config_.learn_stddev) { step_.template tail<A>().setZero(); }
    if (!step_.allFinite()) { return Status::kNonFiniteUpdate; }
    const Scalar norm = step_.norm();
    if (!(norm > 0)) { return Status::kDegenerateUpdate; }
    theta_.noalias() += step_.template head<kParams>();
    action_stddev_ = (action_stddev_ + step_.template tail<A>())
                         .cwiseMax(config_.min_action_stddev)
                         .cwiseMin(config_.max_action_stddev);
    r.step_norm = norm;
    ++generation_;
    return Status::kOk;
  }

  Config config_{};
  Vector theta_ = Vector::Zero();
  Action action_stddev_ = Action::Ones();
  NormalSampler<Scalar> normal_{};
  ScoreVector score_ = ScoreVector::Zero();
  bool in_rollout_ = false;
  bool spoiled_ = false;
  std::array<ScoreVector, MaxBatch> scores_{};
  std::array<Scalar, MaxBatch> returns_{};
  std::size_t batch_size_ = 0;
  std::uint32_t generation_ = 0;
  StatusCounters counters_{};
  std::uint32_t lost_rollouts_ = 0;
  ScoreVector gradient_, fisher_, step_;
};

// Member definitions out of the class, not inline: users of the shapes declared extern template below link the
// archive's copy (see pgpe_learner.hpp).

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::validate(const Config& c) noexcept {
  if (c.samples_per_update < 1U || c.samples_per_update > MaxBatch) { return Status::kInvalidConfig; }
  if (!(std::isfinite(c.learning_rate) && c.learning_rate > 0)) { return Status::kInvalidConfig; }
  if (!(std::isfinite(c.min_action_stddev) && c.min_action_stddev > 0) || !std::isfinite(c.max_action_stddev) ||
      c.min_action_stddev > c.initial_action_stddev || c.initial_action_stddev > c.max_action_stddev) {
    return Status::kInvalidConfig;
  }
  return Status::kOk;
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::configure(const Config& config, const Vector& initial_theta,
                                                           std::uint64_t seed) noexcept {
  const Status valid = validate(config);
  if (valid != Status::kOk) { return counters_.note(valid); }
  if (!initial_theta.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
  config_ = config;
  theta_ = initial_theta;
  action_stddev_.setConstant(config.initial_action_stddev);
  normal_ = NormalSampler<Scalar>(Pcg32(seed));
  in_rollout_ = false;
  batch_size_ = 0;
  generation_ = 0;
  return Status::kOk;
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::draw(Vector& theta) noexcept {
  theta = theta_;
  return begin_rollout();
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::begin_rollout() noexcept {
  if (in_rollout_) { return counters_.note(Status::kRolloutInProgress); }
  if (update_due()) { return counters_.note(Status::kUpdateDue); }
  score_.setZero();
  spoiled_ = false;
  in_rollout_ = true;
  return Status::kOk;
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::act(const Features& phi, Action& u) noexcept {
  if (!phi.allFinite()) {
    u.setZero();
    spoiled_ = in_rollout_;
    return counters_.note(Status::kNonFiniteInput);
  }
  const Eigen::Map<const Eigen::Matrix<Scalar, F, A>> gain(theta_.data());
  u.noalias() = gain.transpose() * phi;
  if (!in_rollout_) { return counters_.note(Status::kNoPendingRollout); }
  for (int a = 0; a < A; ++a) {
    const Scalar xi = normal_.next();
    const Scalar inv_sigma = static_cast<Scalar>(1) / action_stddev_(a);
    u(a) += action_stddev_(a) * xi;
    // ∂/∂Θ(f,a) log N(u | μ, σ²) = (u−μ)/σ² φ_f = ξ/σ φ_f
    score_.template segment<F>(a * F).noalias() += (xi * inv_sigma) * phi;
    // ∂/∂σ_a log N = ((u−μ)² − σ²)/σ³ = (ξ² − 1)/σ
    score_(kParams + a) += (xi * xi - static_cast<Scalar>(1)) * inv_sigma;
  }
  return Status::kOk;
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::record_return(Scalar return_value) noexcept {
  if (!in_rollout_) { return counters_.note(Status::kNoPendingRollout); }
  if (!std::isfinite(return_value) || spoiled_ || !score_.allFinite()) {
    return counters_.note(Status::kNonFiniteInput);
  }
  scores_[batch_size_] = score_;
  returns_[batch_size_] = return_value;
  ++batch_size_;
  in_rollout_ = false;
  return Status::kOk;
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::update(Report* report) noexcept {
  Report r;
  r.generation = generation_;
  if (!update_due()) {
    r.status = counters_.note(Status::kNotReady);
    if (report != nullptr) { *report = r; }
    return r.status;
  }
  r.status = counters_.note(compute_step(r));
  batch_size_ = 0;
  r.generation = generation_;
  if (report != nullptr) { *report = r; }
  return r.status;
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::save(std::uint8_t* out, std::size_t capacity,
                                                      std::size_t* written) const noexcept {
  return detail::ReinforceCheckpoint<ReinforceLearner>::save(*this, out, capacity, written);
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::check_checkpoint(const std::uint8_t* data, std::size_t size) noexcept {
  return detail::ReinforceCheckpoint<ReinforceLearner>::template parse<false>(data, size, nullptr);
}

template <typename Scalar, int F, int A, std::size_t MaxBatch>
Status ReinforceLearner<Scalar, F, A, MaxBatch>::load(const std::uint8_t* data, std::size_t size) noexcept {
  return detail::load_checked<detail::ReinforceCheckpoint<ReinforceLearner>>(data, size, this);
}

// The robot's shapes (reaching: 11 features x 5 joints = 55 parameters;
// cart-pole: 15 x 5 = 75), compiled once into the iwpgpe::core archive
// (src/core/instantiations.cpp): users of exactly these types link that
// object code instead of instantiating it again.
extern template class ReinforceLearner<float, 11, 5, 16>;
extern template class ReinforceLearner<double, 11, 5, 16>;
extern template class ReinforceLearner<float, 15, 5, 16>;
extern template class ReinforceLearner<double, 15, 5, 16>;

}  // namespace iwpgpe
