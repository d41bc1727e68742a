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

#include "iwpgpe/detail/pgpe_checkpoint.hpp"
#include "iwpgpe/detail/pgpe_estimator.hpp"
#include "iwpgpe/detail/stall_rule.hpp"
#include "iwpgpe/diagonal_gaussian.hpp"
#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/pgpe_config.hpp"
#include "iwpgpe/ring_buffer.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"
#include "iwpgpe/update_report.hpp"

namespace iwpgpe {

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
  using ScalarType = Scalar;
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
  /// Smallest and largest τ any configuration may use for this Scalar: above
  /// the floor the scores (θ−η)/τ² and ((θ−η)²−τ²)/τ³ of a 40σ sample, times
  /// a return of 1e6, stay finite; below the ceiling η + 40τ cannot overflow.
  /// float: [1e-6, 1e6] units of θ; double: [1e-12, 1e12].
  static constexpr Scalar kStddevFloor = sizeof(Scalar) >= 8 ? static_cast<Scalar>(1e-12) : static_cast<Scalar>(1e-6);
  static constexpr Scalar kStddevCeiling = sizeof(Scalar) >= 8 ? static_cast<Scalar>(1e12) : static_cast<Scalar>(1e6);
  /// Largest |Δ log τ_i| per update for which D₂(new ‖ old) stays finite: ½ ln 2.
  static constexpr Scalar kMaxLogStddevStep = static_cast<Scalar>(0.34657359027997264);

  /// Largest finite Scalar: the upper end of "> 0 and finite".
  static constexpr Scalar kRealMax = std::numeric_limits<Scalar>::max();

  /// Checks every range of `config` against this compile-time capacity and
  /// this Scalar: each field's own range, the rows of iwpgpe/pgpe_schema.h
  /// (read with this learner's Capacity, kStddevFloor, kStddevCeiling,
  /// kMaxLogStddevStep, kMaxInnerSteps, kMaxBacktracks), and by hand:
  /// N' ∈ [N, Capacity] for the importance-weighted estimator; min_stddev ≤
  /// initial_stddev ≤ max_stddev; min_update_ess ∈ [1, N'] (N on-policy);
  /// truncation_factor 0 or ≥ 1 (finite); N even for symmetric sampling.
  /// Returns kOk, kInvalidConfig, or kUnsupported (balance heuristic without
  /// generation storage). Cannot modify anything. O(1).
  static Status validate(const Config& c) noexcept;
  static constexpr std::uint32_t kMaxInnerSteps = 16U;
  static constexpr std::uint32_t kMaxBacktracks = 16U;
  /// Largest K of the stall rule (its schema row's upper bound).
  static constexpr std::uint32_t kMaxStallUpdates = 1000000U;

  /// Starts learning afresh: η = initial_mean, τ = initial_stddev, empty
  /// ring, generator seeded with `seed`. On any failure (invalid config,
  /// non-finite mean) nothing changes. Counters are kept (they only go up).
  /// O(Capacity) to clear the ring, P logarithms.
  Status configure(const Config& config, const Vector& initial_mean, std::uint64_t seed) noexcept;

  /// As configure(), with τ₀ given per parameter (e.g. from the task's
  /// feature scales: control/exploration.hpp) instead of config.initial_stddev
  /// for all. Fails, changing nothing, with validate()'s codes,
  /// kNonFiniteInput (non-finite mean or τ₀) or kOutOfRange (some τ₀ outside
  /// [min_stddev, max_stddev]). O(Capacity), P logarithms.
  Status configure(const Config& config, const Vector& initial_mean, const Vector& initial_stddev,
                   std::uint64_t seed) noexcept;


 private:
  // configure()'s body, shared with the constructor; `config` already valid.
  void reset(const Config& config, const Vector& initial_mean, std::uint64_t seed,
             const Vector* initial_stddev = nullptr) noexcept;

 public:
  /// Replaces the estimator options (estimator, weighting, baseline, step
  /// rule, window, ε, τ bounds, ...) keeping ρ, the ring and the generation,
  /// e.g. to compare estimators on the same data. Fails, changing nothing,
  /// with validate()'s codes, kOutOfRange (the current τ lies outside the new
  /// bounds) or kRolloutInProgress (changing symmetric pairing mid-pair).
  /// O(P).
  Status set_options(const Config& config) noexcept;

  /// Replaces ρ (e.g. restoring a checkpoint). Fails with kNonFiniteInput or
  /// kOutOfRange (τ outside [min_stddev, max_stddev]) and then changes nothing;
  /// on success it starts a new generation, so the ring's samples are
  /// re-weighted against the new ρ. Refused (kRolloutInProgress) while a
  /// drawn θ is pending. O(P).
  Status set_distribution(const Vector& mean, const Vector& stddev) noexcept;

  /// Draws θ for the next rollout from the current ρ and keeps it pending
  /// until record_return() or discard_pending(). Fails with
  /// kRolloutInProgress (θ is set to the pending draw), or kUpdateDue (N
  /// rollouts are in: call update() first; θ is set to η, the mean policy),
  /// or kNonFiniteUpdate (η + τz overflowed; θ = η, nothing pending). Cost: O(P), P normal deviates (none for the mirrored half of a
  /// symmetric pair).
  Status draw(Vector& theta) noexcept;

  /// Records the return of the pending rollout into the ring (evicting the
  /// oldest when full). Fails with kNoPendingRollout or kNonFiniteInput (NaN
  /// or Inf return: the pending θ stays pending, so the caller may retry or
  /// discard). Units: whatever the task's reward is, summed with discount. O(P).
  Status record_return(Scalar return_value) noexcept;

  /// Records a rollout whose θ the caller drew from the current ρ by other
  /// means (e.g. replayed from a log). Its behaviour density is taken as the
  /// current p(θ|ρ). Fails with kRolloutInProgress, kUpdateDue or
  /// kNonFiniteInput (NaN/Inf θ or return); nothing changes then. O(P).
  Status record_rollout(const Vector& theta, Scalar return_value) noexcept;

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

  /// One gradient step of ρ from the window of reused rollouts: every
  /// slice of update_slice() in one call, so the same bits.
  /// Returns kOk; kNotReady (fewer than N new rollouts, nothing changes);
  /// kDegenerateUpdate (all weights underflowed, returns all equal, or zero
  /// gradient) or kNonFiniteUpdate (the step overflowed): ρ is unchanged in
  /// both, the N new rollouts stay in the ring and the learner goes on
  /// collecting. `report` may be null.
  /// Cost: O((M + N·G)·P) for the balance heuristic's density table over G
  /// generations (O(M·P) for the other weightings), at most M·G
  /// exponentials for its mixture (float: without libm; terms below the
  /// float floor skipped), O(M·P) for b* (the balance heuristic's: O(M),
  /// its norms made with the table's newest column) and the gradient, O(P)
  /// exponentials and logarithms for the step (M = window); no memory
  /// beyond the object's own scratch.
  Status update(Report* report = nullptr) noexcept {
    bool finished = false;
    Status s = Status::kOk;
    while (!finished) { s = update_slice(finished, report); }
    return s;
  }

  /// The next bounded slice of the update, for a control loop that must not
  /// spend a whole update in one period (TickController runs one per tick).
  /// While slices remain it returns kOk with `finished` false, and changes
  /// nothing but the update's scratch (update_due() stays true, draw()
  /// refuses with kUpdateDue, `report` is not written). The last slice sets
  /// `finished` and returns what update() returns, writing `report` (may
  /// be null) and counting the status; a refused update (kNotReady) is
  /// finished at once. Any change of the state the update reads (configure,
  /// set_options, set_distribution, a record, load, gradient()) starts the
  /// update under way afresh, so the result is bit for bit update()'s.
  /// Cost per slice: one stage of detail::PgpeEstimator::Stage (a few
  /// cheap ones in one call: see Stage) — at most O((kSliceCells + G)·P)
  /// multiply-adds and O(kSliceCells·G) exponentials for the table and
  /// mixture slices, O(M·P) for the weights, the baseline and the gradient,
  /// O(P) exponentials and logarithms for the step and the new generation
  /// (plus K−1 inner steps of O((1 + B)·M·P) each, B = max_backtracks, when
  /// inner_steps K > 1). The default's full window: 4 slices, ≈ 119,000
  /// M4F instructions in all, ≤ ≈ 42,000 a slice. Figures: README, "Update cost".
  Status update_slice(bool& finished, Report* report = nullptr) noexcept;

  /// An update_slice() sequence has begun and not finished. O(1).
  bool update_in_progress() const noexcept { return estimator_.stage() != EstimatorMath::Stage::kIdle; }

  /// The gradient estimate ĝ = (1/M) Σ (R_n − b) w_n ∇ρ log p(θ_n|ρ) of the
  /// current window under the configured estimator, weights and baseline,
  /// without stepping (for diagnostics and tests; update() uses the same
  /// computation). ρ, the ring and the due state are unchanged. Fails with
  /// kDegenerateUpdate (empty window or all weights underflow) or
  /// kNonFiniteUpdate (a weight overflowed); the outputs are then zero.
  /// Cost O(M·P). Units: return units per unit of η and τ.
  Status gradient(Vector& d_mean, Vector& d_stddev, Report* report = nullptr) noexcept;

  // ---- checkpoints (format: iwpgpe/checkpoint.hpp, detail/pgpe_checkpoint.hpp)

  /// Size of every checkpoint of this learner type, in bytes (fixed: the
  /// whole ring and generation store are written, unused slots as zeros).
  /// The shipped shapes' sizes: IWPGPE_*_CHECKPOINT_SIZE and the README.
  static constexpr std::size_t kCheckpointBytes = detail::PgpeCheckpoint<PgpeLearner>::kBytes;
  /// The signature this learner type writes and accepts (bytes 6..15).
  static constexpr checkpoint::Signature checkpoint_signature() noexcept {
    return detail::PgpeCheckpoint<PgpeLearner>::signature();
  }

  /// Writes the whole learning state (ρ, ring, generations, generator, pair
  /// state, counters, configuration, update count) into `out`. A rollout
  /// pending now is not written: a learner loaded from this checkpoint has
  /// nothing pending and counts it in lost_rollouts(). This learner is not
  /// changed. Fails with kTruncated (out null or capacity <
  /// kCheckpointBytes; nothing written). `written` (may be null) gets the
  /// size, 0 on failure. Cost: O(kCheckpointBytes), one CRC pass; no memory.
  Status save(std::uint8_t* out, std::size_t capacity, std::size_t* written = nullptr) const noexcept;

  /// save() without the CRC pass: every byte of save()'s blob but its last
  /// four (the CRC-32 of the bytes before them), which are left zero — the
  /// snapshot of a sliced save (iwpgpe_save_begin), which CRCs in pieces
  /// later and writes them. The same failures; cost O(kCheckpointBytes)
  /// without the CRC (about a fifth of save()'s on the Cortex-M4F); no memory.
  Status save_unsealed(std::uint8_t* out, std::size_t capacity, std::size_t* written = nullptr) const noexcept;

  /// Checks `size` bytes as a checkpoint of this learner type without
  /// loading it. Returns kOk, kTruncated (too short), kCorruptData (magic,
  /// CRC, or a field out of range / inconsistent), kVersionMismatch or
  /// kShapeMismatch (another learner kind, Scalar, P or capacity). Bytes
  /// past kCheckpointBytes are ignored. Cannot modify anything (it is not
  /// counted). Cost: O(kCheckpointBytes), no memory beyond ~3P scalars of stack.
  static Status check_checkpoint(const std::uint8_t* data, std::size_t size) noexcept;

  /// Replaces the whole state with a checkpoint's: the learner continues
  /// exactly as the one that saved it would have (same draws, same updates),
  /// counters included (they are the saved learner's history). Fails with
  /// check_checkpoint()'s codes and then changes nothing (not even the
  /// counters). A pending θ is dropped on success. Cost: two passes of
  /// O(kCheckpointBytes) and 1 + G·P logarithms; no memory.
  Status load(const std::uint8_t* data, std::size_t size) noexcept;

  /// Rollouts that were pending when a checkpoint in this learner's history
  /// was saved, and so were lost on loading it. Only goes up (saturates).
  std::uint32_t lost_rollouts() const noexcept { return lost_rollouts_; }

  // ---- read-only access ---------------------------------------------------
  const Vector& mean() const noexcept { return distribution_.mean; }
  const Vector& stddev() const noexcept { return distribution_.stddev; }
  const DiagonalGaussian<Scalar, P>& distribution() const noexcept { return distribution_; }
  const Config& config() const noexcept { return config_; }
  /// The step-size path s after the last update (zero after configure()).
  const Vector& stddev_path() const noexcept { return stddev_path_; }
  /// ClipUp's velocity v, units of θ per update (zero after configure(), a
  /// restart, and for the other step rules).
  const Vector& velocity() const noexcept { return velocity_; }
  /// τ₀, per parameter, as configure() set it: the restart level's reference.
  const Vector& initial_stddev() const noexcept { return initial_stddev_; }
  /// The stall rule's state: the best estimated return, updates since, restarts.
  const detail::StallState<Scalar>& stall_state() const noexcept { return stall_; }
  /// The mean at which the best estimated return was reached (η₀ before any).
  const Vector& best_mean() const noexcept { return best_mean_; }
  const RingBuffer<Record, Capacity>& rollouts() const noexcept { return ring_; }
  const StatusCounters& counters() const noexcept { return counters_; }
  std::uint32_t generation() const noexcept { return generation_; }
  std::uint32_t new_rollouts() const noexcept { return new_rollouts_; }
  bool has_pending() const noexcept { return has_pending_; }

 private:
  template <class> friend struct detail::PgpeCheckpoint;
  using GenerationRecord = detail::GenerationRecord<Scalar, P>;
  static constexpr std::size_t kGenerationSlots = GenerationCapacity > 0 ? GenerationCapacity : 1U;
  using EstimatorMath = detail::PgpeEstimator<Scalar, P, Capacity, kGenerationSlots, GenerationCapacity>;

  void push_record(const Vector& theta, Scalar return_value, Scalar log_density) noexcept {
    Record record;
    record.theta = theta;
    record.return_value = return_value;
    record.behaviour_log_density = log_density;
    record.generation = generation_;
    estimator_.forget_row(ring_.next_slot());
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

  /// The view of the learner's state the estimator reads.
  typename EstimatorMath::View view() const noexcept {
    return typename EstimatorMath::View{config_,       distribution_,  log_normaliser_, ring_,    generations_,
                                        generation_,   stddev_path_,   previous_step_,  velocity_};
  }

  /// The proposal of a finished update becomes ρ: a new generation. The
  /// stall rule (detail/stall_rule.hpp) judges the update's estimate of
  /// the return under the ρ it leaves; a restart replaces the proposal by
  /// the best mean with τ widened to the restart level. O(P) (+ P
  /// logarithms when the rule looks at τ).
  void apply_step(Report& r) noexcept {
    const Vector old_mean = distribution_.mean;
    distribution_.mean = estimator_.next_mean();
    distribution_.stddev = estimator_.next_stddev();
    stddev_path_ = estimator_.next_path();
    previous_step_ = estimator_.step_z();
    velocity_ = estimator_.next_velocity();
    const auto log_ratio = [this]() noexcept {
      return (distribution_.stddev.array() / initial_stddev_.array()).log().mean();
    };
    const detail::StallVerdict verdict = detail::stall_verdict(stall_, r.mean_return, config_.stall_updates,
                                                               config_.stall_min_gain, config_.restart_stddev, log_ratio);
    if (verdict == detail::StallVerdict::kImproved) { best_mean_ = old_mean; }
    if (verdict == detail::StallVerdict::kRestart) {
      distribution_.mean = best_mean_;
      distribution_.stddev = distribution_.stddev.cwiseMax(config_.restart_stddev * initial_stddev_)
                                 .cwiseMax(config_.min_stddev)
                                 .cwiseMin(config_.max_stddev);
      stddev_path_.setZero();
      previous_step_.setZero();
      velocity_.setZero();
      r.restarted = 1U;
    }
    r.updates_since_best = stall_.since_best;
    start_new_generation();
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
  std::uint32_t lost_rollouts_ = 0;
  Vector stddev_path_ = Vector::Zero();    ///< the step-size path s (PgpeConfig::stddev_path_rate)
  Vector previous_step_ = Vector::Zero();  ///< Δη/τ of the last successful update
  Vector velocity_ = Vector::Zero();       ///< ClipUp's v (StepRule::kClipUp)
  Vector initial_stddev_ = Vector::Zero(); ///< τ₀ as configured: the stall rule's restart reference
  Vector best_mean_ = Vector::Zero();      ///< η of the best estimated return (the stall rule)
  detail::StallState<Scalar> stall_{};
  EstimatorMath estimator_{};  // the update's scratch, inside the object: no stack arrays of size Capacity
  Report update_report_{};     ///< the report of the update under way (update_slice())
};

// ---- member definitions ---------------------------------------------------
// Out of the class and not inline, so that a user of a shape declared
// `extern template` below links the iwpgpe::core archive's copy instead of
// instantiating it again (GCC instantiates the in-class, implicitly inline
// members of an extern template for inlining at -O1 and above).

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::validate(const Config& c) noexcept {
#define IWPGPE_PGPE_CHECK_(...) IWPGPE_SCHEMA_CHECK(c, Status::kInvalidConfig, __VA_ARGS__)
  IWPGPE_PGPE_TABLE(IWPGPE_PGPE_CHECK_)
#undef IWPGPE_PGPE_CHECK_
  if (c.estimator == Estimator::kImportanceWeighted &&
      (c.reuse_window < c.samples_per_update || c.reuse_window > Capacity)) {
    return Status::kInvalidConfig;
  }
  if (!(c.min_stddev <= c.initial_stddev) || !(c.initial_stddev <= c.max_stddev)) { return Status::kInvalidConfig; }
  const std::uint32_t window_max =
      c.estimator == Estimator::kImportanceWeighted ? c.reuse_window : c.samples_per_update;
  if (!(c.min_update_ess >= 1) || !(c.min_update_ess <= static_cast<Scalar>(window_max))) {
    return Status::kInvalidConfig;
  }
  if (!std::isfinite(c.truncation_factor) || c.truncation_factor < 0 ||
      (c.truncation_factor > 0 && c.truncation_factor < 1)) {
    return Status::kInvalidConfig;
  }
  if (c.symmetric_sampling && (c.samples_per_update % 2U) != 0U) { return Status::kInvalidConfig; }
  if (c.weighting == Weighting::kBalanceHeuristic && GenerationCapacity == 0U) { return Status::kUnsupported; }
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::configure(const Config& config, const Vector& initial_mean,
                                                                       std::uint64_t seed) noexcept {
  const Status valid = validate(config);
  if (valid != Status::kOk) { return counters_.note(valid); }
  if (!initial_mean.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
  reset(config, initial_mean, seed);
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::configure(const Config& config, const Vector& initial_mean,
                                                                       const Vector& initial_stddev,
                                                                       std::uint64_t seed) noexcept {
  const Status valid = validate(config);
  if (valid != Status::kOk) { return counters_.note(valid); }
  if (!initial_mean.allFinite() || !initial_stddev.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
  if ((initial_stddev.array() < config.min_stddev).any() || (initial_stddev.array() > config.max_stddev).any()) {
    return counters_.note(Status::kOutOfRange);
  }
  reset(config, initial_mean, seed, &initial_stddev);
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
void PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::reset(const Config& config, const Vector& initial_mean,
                                                                 std::uint64_t seed,
                                                                 const Vector* initial_stddev) noexcept {
  config_ = config;
  distribution_.mean = initial_mean;
  if (initial_stddev != nullptr) {
    distribution_.stddev = *initial_stddev;
  } else {
    distribution_.stddev.setConstant(config.initial_stddev);
  }
  log_normaliser_ = distribution_.log_normaliser();
  initial_stddev_ = distribution_.stddev;
  best_mean_ = initial_mean;
  stall_ = detail::StallState<Scalar>{};
  velocity_.setZero();
  normal_ = NormalSampler<Scalar>(Pcg32(seed));
  ring_.clear();
  generations_.clear();
  generation_ = 0;
  remember_generation();
  has_pending_ = false;
  has_mirror_ = false;
  new_rollouts_ = 0;
  stddev_path_.setZero();
  previous_step_.setZero();
  estimator_.forget_table();
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::set_options(const Config& config) noexcept {
  const Status valid = validate(config);
  if (valid != Status::kOk) { return counters_.note(valid); }
  if (has_pending_) { return counters_.note(Status::kRolloutInProgress); }
  if ((distribution_.stddev.array() < config.min_stddev).any() ||
      (distribution_.stddev.array() > config.max_stddev).any()) {
    return counters_.note(Status::kOutOfRange);
  }
  config_ = config;
  has_mirror_ = false;
  estimator_.cancel();
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::set_distribution(const Vector& mean,
                                                                              const Vector& stddev) noexcept {
  if (has_pending_) { return counters_.note(Status::kRolloutInProgress); }
  if (!mean.allFinite() || !stddev.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
  if ((stddev.array() < config_.min_stddev).any() || (stddev.array() > config_.max_stddev).any()) {
    return counters_.note(Status::kOutOfRange);
  }
  distribution_.mean = mean;
  distribution_.stddev = stddev;
  start_new_generation();
  estimator_.cancel();
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::draw(Vector& theta) noexcept {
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
  if (!theta.allFinite()) {  // η + τz overflowed: nothing is pending
    has_mirror_ = false;
    theta = distribution_.mean;
    return counters_.note(Status::kNonFiniteUpdate);
  }
  pending_theta_ = theta;
  pending_log_density_ = distribution_.log_density(theta, log_normaliser_);
  has_pending_ = true;
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::record_return(Scalar return_value) noexcept {
  if (!has_pending_) { return counters_.note(Status::kNoPendingRollout); }
  if (!std::isfinite(return_value)) { return counters_.note(Status::kNonFiniteInput); }
  push_record(pending_theta_, return_value, pending_log_density_);
  has_pending_ = false;
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::record_rollout(const Vector& theta,
                                                                            Scalar return_value) noexcept {
  if (has_pending_) { return counters_.note(Status::kRolloutInProgress); }
  if (update_due()) { return counters_.note(Status::kUpdateDue); }
  if (!theta.allFinite() || !std::isfinite(return_value)) { return counters_.note(Status::kNonFiniteInput); }
  push_record(theta, return_value, distribution_.log_density(theta, log_normaliser_));
  return Status::kOk;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::update_slice(bool& finished, Report* report) noexcept {
  finished = true;
  if (!update_due()) {
    Report r;
    r.generation = generation_;
    r.status = counters_.note(Status::kNotReady);
    if (report != nullptr) { *report = r; }
    return r.status;
  }
  if (!update_in_progress()) {
    update_report_ = Report{};
    update_report_.generation = generation_;
  }
  bool done = false;
  const Status proposed = estimator_.advance(view(), update_report_, done);
  if (!done) {
    finished = false;
    return Status::kOk;
  }
  new_rollouts_ = 0;
  if (proposed == Status::kOk) { apply_step(update_report_); }
  update_report_.status = counters_.note(proposed);
  update_report_.generation = generation_;
  if (report != nullptr) { *report = update_report_; }
  return update_report_.status;
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::gradient(Vector& d_mean, Vector& d_stddev,
                                                                      Report* report) noexcept {
  Report r;
  r.generation = generation_;
  r.status = estimator_.estimate(view(), r);
  d_mean.setZero();
  d_stddev.setZero();
  if (r.status == Status::kOk) {
    estimator_.scaled_gradient(d_mean, d_stddev);
    if (!d_mean.allFinite() || !d_stddev.allFinite()) {
      d_mean.setZero();
      d_stddev.setZero();
      r.status = Status::kNonFiniteUpdate;
    }
  }
  if (report != nullptr) { *report = r; }
  return counters_.note(r.status);
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::save(std::uint8_t* out, std::size_t capacity,
                                                                  std::size_t* written) const noexcept {
  return detail::PgpeCheckpoint<PgpeLearner>::save(*this, out, capacity, written);
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::save_unsealed(std::uint8_t* out, std::size_t capacity,
                                                                           std::size_t* written) const noexcept {
  return detail::PgpeCheckpoint<PgpeLearner>::save(*this, out, capacity, written, false);
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::check_checkpoint(const std::uint8_t* data,
                                                                              std::size_t size) noexcept {
  return detail::PgpeCheckpoint<PgpeLearner>::template parse<false>(data, size, nullptr);
}

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationCapacity>
Status PgpeLearner<Scalar, P, Capacity, GenerationCapacity>::load(const std::uint8_t* data, std::size_t size) noexcept {
  return detail::load_checked<detail::PgpeCheckpoint<PgpeLearner>>(data, size, this);
}

// The robot's shapes (reaching: 11 features x 5 joints = 55 parameters;
// cart-pole: 15 x 5 = 75), compiled once into the iwpgpe::core archive
// (src/core/instantiations.cpp): users of exactly these types link that
// object code instead of instantiating it again.
extern template class PgpeLearner<float, 55, 64>;
extern template class PgpeLearner<double, 55, 64>;
extern template class PgpeLearner<float, 75, 64>;
extern template class PgpeLearner<double, 75, 64>;
extern template class PgpeLearner<float, 55, 64, 0>;
extern template class PgpeLearner<double, 75, 64, 0>;

}  // namespace iwpgpe
