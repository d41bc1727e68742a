// iwpgpe/detail/pgpe_estimator.hpp — the estimator math behind
// PgpeLearner::update(): importance weights (plain, self-normalised,
// truncated, balance heuristic), the ESS-selected window, the window's values
// (returns or centered weighted ranks), the optimal baseline b*, the
// gradient, and the four step rules (fixed, normalised, natural, ClipUp) with
// their bounds and divergences; for the natural rule also the recursive inner
// steps on the window's importance-weighted surrogate, and for the natural and
// ClipUp rules the step-size path. Not a public interface: it reads the
// learner's state through a View and keeps only scratch. The Gaussian's
// log-density and scores are DiagonalGaussian's (diagonal_gaussian.hpp), not
// a copy.
//
// The stages of advance() and the scratch each writes and reads (M = window_,
// rows 0..M-1 newest first). A member may be read from the stage that writes
// it until the update finishes (advance() back at kIdle) or is cancel()ed;
// after a finished kOk update only the proposal (next_mean_, next_stddev_,
// next_path_, step_z_, next_velocity_) and gradient_* / gradient_scale_ (for
// gradient() and scaled_gradient()) stay meaningful, until the next advance().
// table_ alone outlives updates (its rows are kept by generation and
// forgotten by forget_row()/forget_table()).
//
//   stage          writes                                        reads
//   kIdle          window_, theta_, row_, after_behaviour_,      the ring, the stored generations
//   (start; then   runs_, run_generation_, run_slot_,
//   kBehaviour's   run_log_share_, oldest_, current_slot_
//   first rows)    (balance heuristic); coefficient_ = NaN
//                  (balance heuristic with b*)
//   kBehaviour     table_ cells and row ranges, log_behaviour_,  window_, row_, theta_, runs_, run_*,
//   (one or more)  log_target_ (balance heuristic), row_;        oldest_, current_slot_; plain/self-
//                  coefficient_[n] = row n's ‖∇log p‖² where     normalised/truncated: the records'
//                  it made the current generation's cell         log p(θ|ρ')
//   kSelectWindow  log_weight_; then as kIdle for the selected   log_behaviour_, log_target_, theta_
//   (adaptive)     window (window_, theta_, row_, run_*, ...)
//   kWeigh         log_weight_, relative_, weighing_             theta_, log_behaviour_, log_target_,
//                                                                the ring's returns
//   kShape         value_, order_ (ranks), value_mean_,           relative_, the ring's returns
//   (in kWeigh's   value_stddev_
//   call without
//   ranks)
//   kBaseline      baseline_; balance heuristic with b*: then     relative_, value_, theta_, weighing_;
//                  kGradient's and (inner_steps 1) kStep's       coefficient_'s norms (balance
//                  work in the same call                         heuristic with b*)
//   kGradient      coefficient_, gradient_mean_,                 value_, relative_, baseline_, theta_,
//                  gradient_stddev_, gradient_scale_             weighing_.absolute_scale
//   kStep          step_mean_, step_stddev_, offset_mean_,        gradient_*, gradient_scale_, value_,
//                  offset_log_stddev_, next_mean_, next_stddev_,  value_mean_, value_stddev_, baseline_,
//                  next_path_, step_z_, next_velocity_; inner    theta_, window_, the View's path,
//                  steps (K > 1) also log_weight_, relative_,    previous step and velocity
//                  coefficient_, gradient_* under candidates
//
// Scratch not in the table: stage_ (the next stage). Every stage is bounded:
// see Stage below for its cost.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include "iwpgpe/detail/exp_nonpositive.hpp"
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

/// A cache of log p(θ_n | ρ_g) for ring slot n and generation slot g, for
/// the balance heuristic. Each row keeps the range [lo, hi] of generation
/// numbers its cells hold; an update fills only what its window lacks — the
/// new rollouts' rows and the newest generation's column — so the mixture
/// costs O((M + N·G)·P) multiply-adds and M·G exponentials instead of
/// O(M·G·P). A cell of generation g is valid while g is stored: its slot is
/// overwritten only by generation g + G, when g is no longer stored.
/// Memory: C·G scalars + 2C u32. The G = 0 specialisation holds nothing.
template <typename Scalar, std::size_t Capacity, std::size_t GenerationCapacity>
struct DensityTable {
  std::array<std::array<Scalar, GenerationCapacity>, Capacity> log_density{};
  std::array<std::uint32_t, Capacity> lo{};  ///< lo > hi: the row holds nothing
  std::array<std::uint32_t, Capacity> hi{};
  DensityTable() noexcept { forget_all(); }
  void forget(std::size_t slot) noexcept {
    lo[slot] = 1U;
    hi[slot] = 0U;
  }
  void forget_all() noexcept {
    for (std::size_t i = 0; i < Capacity; ++i) { forget(i); }
  }
};
template <typename Scalar, std::size_t Capacity>
struct DensityTable<Scalar, Capacity, 0U> {
  void forget(std::size_t) noexcept {}
  void forget_all() noexcept {}
};

template <typename Scalar, int P, std::size_t Capacity, std::size_t GenerationSlots, std::size_t GenerationCapacity>
class PgpeEstimator {
 public:
  using Vector = Eigen::Matrix<Scalar, P, 1>;
  using Config = PgpeConfig<Scalar>;
  using Record = RolloutRecord<Scalar, P>;
  using Report = UpdateReport<Scalar>;
  using GenerationRecord = detail::GenerationRecord<Scalar, P>;
  using Table = DensityTable<Scalar, Capacity, GenerationCapacity>;
  using Gaussian = DiagonalGaussian<Scalar, P>;

  /// What the estimator reads of the learner (references into it).
  struct View {
    const Config& config;
    const Gaussian& distribution;
    Scalar log_normaliser;
    const RingBuffer<Record, Capacity>& ring;
    const RingBuffer<GenerationRecord, GenerationSlots>& generations;
    std::uint32_t generation;
    const Vector& stddev_path;    ///< the cumulative step path s (kNatural, kClipUp)
    const Vector& previous_step;  ///< Δη/τ of the previous successful update (zero before it)
    const Vector& velocity;       ///< ClipUp's velocity v, units of θ per update (zero for the other rules)
  };

  /// The stages of one update, in order; each is one call of advance(), and
  /// each is bounded (cost per stage, P parameters, M the window, G the
  /// stored generations): kIdle (the set-up, O(M) and ≤ G logarithms, then
  /// the first kBehaviour rows in the same call) → kBehaviour … (the density
  /// table and the balance heuristic's mixture, at most kSliceCells table
  /// cells beyond the first row per call: O((kSliceCells + G)·P) and at most
  /// (kSliceCells/kMixtureCells + 1)·G exps — float's exp_above_floor(),
  /// no libm — each below the float floor skipped) → kSelectWindow
  /// (kAdaptiveEss only, O(M·P); then kBehaviour again for the selected
  /// window) → kWeigh (O(M·P), 2M exps; with returns, not ranks, also
  /// kShape's O(M)) → kBaseline (O(M·P) divisions; with the balance
  /// heuristic's b* O(M) from kBehaviour's norms, and then kGradient's
  /// O(M·P) and, with inner_steps 1, kStep's work in the same call) →
  /// kGradient (O(M·P)) → kStep (the step rule: O(P), 3P exps/logs — float:
  /// the divergences' 2P logs as two, LogOfProduct — O(M·P) more for the
  /// fresh path; with inner_steps K > 1 also K−1 inner steps of O((1 +
  /// max_backtracks)·M·P) each, all in this one call). kShape, between
  /// kWeigh and kBaseline: O(M) for returns, O(M²) comparisons at worst for
  /// ranks.
  enum class Stage : std::uint8_t { kIdle, kBehaviour, kSelectWindow, kWeigh, kShape, kBaseline, kGradient, kStep };
  /// Table cells (log-densities of P parameters) one kBehaviour call
  /// computes beyond its first row; a row's mixture counts kMixtureCells.
  /// 64: a full default window (the two new rows' 2·16 cells, the others'
  /// one each, 32 mixtures) in two calls, ≈ 40,000 M4F instructions the
  /// larger (targets/cortex-m/profile/m4f-update.txt).
  static constexpr std::size_t kSliceCells = 64U;
  static constexpr std::size_t kMixtureCells = 2U;
  /// The mixture's terms below e^kMixtureFloor of its largest are skipped
  /// (under half an ulp of a sum ≥ 1): −(24 + 1)·ln 2 = −17.3 in float;
  /// double skips none (−Inf: its bits as before the floor).
  static constexpr Scalar kMixtureFloor = sizeof(Scalar) == sizeof(float)
                                              ? static_cast<Scalar>(-25.0 * 0.69314718055994531)
                                              : -std::numeric_limits<Scalar>::infinity();

  /// Runs the next stage of the update of the learner state `v` (which must
  /// not change between the calls of one update: the learner cancel()s on
  /// every change). `finished` is set when the update's proposal is complete
  /// (kOk: next_mean()/next_stddev() hold the proposed ρ, next_path()/step_z()
  /// the path and step to keep, `r` the step's size, divergences and
  /// diagnostics) or failed (the status); until then the call returns kOk
  /// and `r` holds what the stages so far filled in. The stages read and
  /// write only this object's scratch, so the same state gives the same
  /// bits whether the stages run in one call (PgpeLearner::update()) or
  /// spread over many ticks.
  Status advance(const View& v, Report& r, bool& finished) noexcept {
    finished = false;
    Status s = Status::kOk;
    switch (stage_) {
      case Stage::kIdle:
        s = start(v);
        if (s == Status::kOk) { behaviour_slice(v); }  // the set-up is O(M): the first rows in the same call
        break;
      case Stage::kBehaviour: behaviour_slice(v); break;
      case Stage::kSelectWindow: select_window(v); break;
      case Stage::kWeigh:
        s = weigh(v, v.distribution, v.log_normaliser, weighing_, true);
        r.window = static_cast<std::uint32_t>(window_);
        r.max_log_weight = weighing_.max_log_weight;
        r.effective_sample_size = weighing_.ess;
        if (s == Status::kOk) {
          r.mean_return = weighing_.mean_return;
          r.return_stddev = std::sqrt(weighing_.var_return);
          stage_ = Stage::kShape;
          if (!v.config.rank_returns) {  // returns: kShape is O(M), in this call
            shape_values(v);
            stage_ = Stage::kBaseline;
          }
        }
        break;
      case Stage::kShape:
        shape_values(v);
        stage_ = Stage::kBaseline;
        break;
      case Stage::kBaseline:
        if (baseline_from_table(v)) {  // b* is O(M): b*, the gradient and (one step) the step in this call
          baseline_ = table_baseline(v);
          r.baseline = baseline_;
          gradient_with(v, v.distribution, baseline_, weighing_);
          stage_ = Stage::kStep;
          if (v.config.inner_steps <= 1U) {
            s = step(v, r);
            finished = true;
          }
          break;
        }
        baseline_ = baseline_at(v, v.distribution, weighing_);
        r.baseline = baseline_;
        stage_ = Stage::kGradient;
        break;
      case Stage::kGradient:
        gradient_with(v, v.distribution, baseline_, weighing_);
        stage_ = Stage::kStep;
        break;
      case Stage::kStep:
        s = step(v, r);
        finished = true;
        break;
    }
    if (s != Status::kOk) { finished = true; }
    if (finished) { stage_ = Stage::kIdle; }
    return s;
  }

  /// One kBehaviour call: the next rows, then the stage after the pass.
  void behaviour_slice(const View& v) noexcept {
    behaviour_rows(v);
    if (row_ >= window_) { stage_ = after_behaviour_; }
  }

  /// The stage the next advance() runs (kIdle: no update under way).
  Stage stage() const noexcept { return stage_; }
  /// Forgets an update under way (the next advance() starts afresh). O(1).
  void cancel() noexcept { stage_ = Stage::kIdle; }

  const Vector& next_mean() const noexcept { return next_mean_; }
  const Vector& next_stddev() const noexcept { return next_stddev_; }
  /// The step-size path after the proposed step (kNatural; else unchanged).
  const Vector& next_path() const noexcept { return next_path_; }
  /// The proposed step of η in units of the old τ, Δη/τ.
  const Vector& step_z() const noexcept { return step_z_; }
  /// ClipUp's velocity after the proposed step (the other rules: unchanged).
  const Vector& next_velocity() const noexcept { return next_velocity_; }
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

  /// Sets up the pass that fills log_behaviour_[0..m) (newest first): the
  /// log of the density each rollout's weight divides by — its own
  /// behaviour density, or the balance heuristic's mixture over the newest
  /// m, fixed for the whole update — and for the balance heuristic also
  /// log_target_[0..m) = log p(θ|ρ₀) from the table (the current ρ is the
  /// newest stored generation). behaviour_rows() does the rows; then the
  /// stage `next`. O(M) + at most G logarithms.
  void start_behaviour(const View& v, std::size_t m, Stage next) noexcept {
    window_ = m;
    point_at_window(v, m);
    row_ = 0;
    after_behaviour_ = next;
    stage_ = Stage::kBehaviour;
    if constexpr (GenerationCapacity > 0U) {
      if (v.config.estimator != Estimator::kImportanceWeighted ||
          v.config.weighting != Weighting::kBalanceHeuristic) {
        return;
      }
      // Runs of equal generation (non-increasing with age) and their counts.
      runs_ = 0;
      std::size_t last_count = 0;  // runs mostly share their count (N): one logarithm for them
      Scalar last_log_share = 0;
      for (std::size_t i = 0; i < m && runs_ < GenerationSlots;) {
        const std::uint32_t g = v.ring.at_age(i).generation;
        std::size_t count = 0;
        while (i < m && v.ring.at_age(i).generation == g) { ++i; ++count; }
        if (find_generation(v, g) == nullptr) { continue; }  // excluded by candidate_window(); defensive
        run_generation_[runs_] = g;
        run_slot_[runs_] = static_cast<GenerationIndex>(generation_slot(v, g));
        if (count != last_count) {
          last_count = count;
          last_log_share = std::log(static_cast<Scalar>(count) / static_cast<Scalar>(m));
        }
        run_log_share_[runs_] = last_log_share;
        ++runs_;
      }
      oldest_ = runs_ > 0U ? run_generation_[runs_ - 1U] : v.generation;
      current_slot_ = generation_slot(v, v.generation);
    }
  }

  /// The next rows of the behaviour pass: all of them without the balance
  /// heuristic (O(M)); with it, rows until kSliceCells table cells (the
  /// row's missing log-densities plus kMixtureCells for its mixture) are
  /// spent, at least one row.
  void behaviour_rows(const View& v) noexcept {
    const std::size_t m = window_;
    if (v.config.estimator != Estimator::kImportanceWeighted) {
      row_ = m;
      return;
    }
    if (v.config.weighting != Weighting::kBalanceHeuristic) {
      for (std::size_t i = row_; i < m; ++i) { log_behaviour_[i] = v.ring.at_age(i).behaviour_log_density; }
      row_ = m;
      return;
    }
    if constexpr (GenerationCapacity > 0U) {
      std::size_t spent = 0;
      for (; row_ < m && spent < kSliceCells; ++row_) {
        const std::size_t i = row_;
        const std::size_t slot = v.ring.slot_of_age(i);
        spent += fill_row(v, slot, v.ring.at_age(i).theta, oldest_, v.generation, i) + kMixtureCells;
        const auto& cells = table_.log_density[slot];
        Scalar terms_max = -std::numeric_limits<Scalar>::infinity();
        for (std::size_t k = 0; k < runs_; ++k) {
          terms_max = std::max(terms_max, cells[run_slot_[k]] + run_log_share_[k]);
        }
        // log Σ_k e^{t_k} = t_max + log Σ_k e^{t_k − t_max}; a term below
        // kMixtureFloor (e^{t − t_max} < 2^−(digits+1), under half an ulp of
        // the sum, which is ≥ 1) is skipped instead of exponentiated: the sum
        // moves by less than runs_ half-ulps (tests/core/test_pgpe_estimator.cpp
        // holds the weights to the direct formula).
        Scalar sum = 0;
        for (std::size_t k = 0; k < runs_; ++k) {
          const Scalar x = (cells[run_slot_[k]] + run_log_share_[k]) - terms_max;
          if (!(x < kMixtureFloor)) { sum += exp_above_floor(x); }  // x ∈ [floor, 0], or NaN: NaN
        }
        // sum >= 1: candidate_window() keeps only rows of stored generations, so
        // runs_ >= 1 and the largest term is exp(0) = 1.
        // cppcheck-suppress invalidFunctionArg ; sum >= 1 (above)
        log_behaviour_[i] = terms_max + log_at_least_one(sum);
        log_target_[i] = cells[current_slot_];
      }
    } else {
      row_ = m;  // unreachable: validate() refuses the balance heuristic without generations
    }
  }

  /// theta_[0..m): the newest m rollouts' θ (the window), newest first.
  void point_at_window(const View& v, std::size_t m) noexcept {
    for (std::size_t n = 0; n < m; ++n) { theta_[n] = v.ring.at_age(n).theta.data(); }
  }

  static std::size_t generation_slot(const View& v, std::uint32_t g) noexcept {
    return v.generations.slot_of_age(v.generation - g);
  }

  /// log p(θ | d) with the bits of DiagonalGaussian::log_density (the same
  /// sum in the same order) and, in the same pass, score_norm = ‖∇ρ log
  /// p(θ|d)‖² = Σ_i (z_i² + (z_i² − 1)²)/τ_i², z = (θ − η)/τ: the squares of
  /// ∂/∂η_i = z_i/τ_i and ∂/∂τ_i = (z_i² − 1)/τ_i (coordinate_scores(), in
  /// another rounding order: b*'s denominator, not a score). O(P), cannot fail.
  static Scalar log_density_and_score_norm(const Gaussian& d, Scalar log_norm, const Scalar* theta,
                                           Scalar& score_norm) noexcept {
    if constexpr (sizeof(Scalar) != sizeof(float)) {
      // double: score_norm_squared()'s bits (and b* with them): recorded
      // runs and tests/core/test_recursive_step.cpp's hashes keep theirs.
      score_norm = d.score_norm_squared(theta);
      return d.log_density(theta, log_norm);
    }
    const Scalar* eta = d.mean.data();
    const Scalar* tau = d.stddev.data();
    constexpr Scalar kOne = 1;
    Scalar quadratic = 0;
    Scalar norm = 0;
    int i = 0;
    for (; i + 4 <= P; i += 4, theta += 4, eta += 4, tau += 4) {  // four a turn, in index order (-Os does not unroll)
      const Scalar z0 = (theta[0] - eta[0]) / tau[0];
      const Scalar s0 = z0 * z0;
      quadratic += s0;
      const Scalar t0 = s0 - kOne;
      norm += (s0 + t0 * t0) / (tau[0] * tau[0]);
      const Scalar z1 = (theta[1] - eta[1]) / tau[1];
      const Scalar s1 = z1 * z1;
      quadratic += s1;
      const Scalar t1 = s1 - kOne;
      norm += (s1 + t1 * t1) / (tau[1] * tau[1]);
      const Scalar z2 = (theta[2] - eta[2]) / tau[2];
      const Scalar s2 = z2 * z2;
      quadratic += s2;
      const Scalar t2 = s2 - kOne;
      norm += (s2 + t2 * t2) / (tau[2] * tau[2]);
      const Scalar z3 = (theta[3] - eta[3]) / tau[3];
      const Scalar s3 = z3 * z3;
      quadratic += s3;
      const Scalar t3 = s3 - kOne;
      norm += (s3 + t3 * t3) / (tau[3] * tau[3]);
    }
    for (; i < P; ++i, ++theta, ++eta, ++tau) {
      const Scalar z = (theta[0] - eta[0]) / tau[0];
      const Scalar sq = z * z;
      quadratic += sq;
      const Scalar t = sq - kOne;
      norm += (sq + t * t) / (tau[0] * tau[0]);
    }
    score_norm = norm;
    return static_cast<Scalar>(-0.5) * quadratic - log_norm;
  }

  /// Makes the cells of ring slot `slot` (window row `row`) for
  /// generations [lo, hi] (all stored) valid, computing only those the row
  /// lacks; the current generation's cell also leaves the row's ‖∇ρ log
  /// p(θ|ρ₀)‖² in coefficient_[row] (b*'s, see table_baseline()). O(P) per
  /// new cell. Returns the number of cells computed.
  std::size_t fill_row(const View& v, std::size_t slot, const Vector& theta, std::uint32_t lo,
                       std::uint32_t hi, std::size_t row) noexcept {
    std::size_t computed = 0;
    if constexpr (GenerationCapacity > 0U) {
      std::uint32_t& row_lo = table_.lo[slot];
      std::uint32_t& row_hi = table_.hi[slot];
      const auto compute = [&](std::uint32_t g) {
        const GenerationRecord& gen = v.generations.at_age(v.generation - g);
        Scalar& cell = table_.log_density[slot][generation_slot(v, g)];
        if (g == v.generation) {
          cell = log_density_and_score_norm(gen.distribution, gen.log_normaliser, theta.data(), coefficient_[row]);
        } else {
          cell = gen.distribution.log_density(theta, gen.log_normaliser);
        }
        ++computed;
      };
      if (row_lo > row_hi || hi + 1U < row_lo || lo > row_hi + 1U) {  // nothing usable: the whole range
        for (std::uint32_t g = lo; g <= hi; ++g) { compute(g); }
        row_lo = lo;
        row_hi = hi;
        return computed;
      }
      for (std::uint32_t g = lo; g < row_lo; ++g) { compute(g); }
      for (std::uint32_t g = row_hi + 1U; g <= hi; ++g) { compute(g); }
      row_lo = std::min(row_lo, lo);
      row_hi = std::max(row_hi, hi);
    } else {
      (void)v;
      (void)slot;
      (void)theta;
      (void)lo;
      (void)hi;
      (void)row;
    }
    return computed;
  }

 public:
  /// The learner pushed a rollout into ring slot `slot`: its row is stale,
  /// and an update under way starts afresh.
  void forget_row(std::size_t slot) noexcept {
    table_.forget(slot);
    cancel();
  }
  /// The ring or the generations were replaced (configure, load): the
  /// table is forgotten, and an update under way starts afresh.
  void forget_table() noexcept {
    table_.forget_all();
    cancel();
  }

 private:
  /// Fills log_weight_[0..m) under `d` and returns the maximum. `at_rho0`:
  /// d is the current ρ, whose densities the balance heuristic's table has.
  Scalar compute_log_weights(const View& v, const Gaussian& d, Scalar log_norm, std::size_t m,
                             bool at_rho0 = false) noexcept {
    const bool from_table = at_rho0 && GenerationCapacity > 0U && v.config.weighting == Weighting::kBalanceHeuristic;
    Scalar max_lw = -std::numeric_limits<Scalar>::infinity();
    for (std::size_t i = 0; i < m; ++i) {
      Scalar lw = 0;
      if (v.config.estimator == Estimator::kImportanceWeighted) {
        lw = (from_table ? log_target_[i] : d.log_density(theta_[i], log_norm)) - log_behaviour_[i];
      }
      log_weight_[i] = lw;
      max_lw = std::max(max_lw, lw);
    }
    return max_lw;
  }

  /// Running Σw and Σw² of weights given as log weights relative to their
  /// maximum (scale-free: ESS = (Σw)²/Σw² does not depend on the scale).
  struct WeightSums {
    Scalar sum = 0;
    Scalar sum_sq = 0;
    void add(Scalar log_weight, Scalar max_log_weight) noexcept { add_weight(exp_nonpositive(log_weight - max_log_weight)); }
    void add_weight(Scalar w) noexcept {
      sum += w;
      sum_sq += w * w;
    }
    Scalar ess() const noexcept { return sum_sq > 0 ? sum * sum / sum_sq : 0; }
  };


  /// The weights of the window under `d`: what weigh() leaves for gradient_at().
  struct Weighing {
    Scalar max_log_weight = 0;
    Scalar ess = 0;
    Scalar sum_relative = 0;
    Scalar absolute_scale = 0;
    Scalar mean_return = 0;  ///< Σ w R / Σ w: the self-normalised surrogate of J at d
    Scalar var_return = 0;
  };

  /// Importance weights of the window_ newest rollouts under `d` (relative_
  /// and log_weight_) and their return statistics. kDegenerateUpdate when
  /// every weight underflows.
  Status weigh(const View& v, const Gaussian& d, Scalar log_norm, Weighing& out, bool at_rho0 = false) noexcept {
    const std::size_t m = window_;
    const Scalar max_lw = compute_log_weights(v, d, log_norm, m, at_rho0);
    const Scalar m_s = static_cast<Scalar>(m);
    out.max_log_weight = max_lw;
    // Weights. relative_[i] is the weight divided by the largest (used
    // wherever only ratios matter, so a huge max weight cannot overflow b*);
    // absolute_scale turns it back into the absolute weight. The ESS from
    // the same exponentials (WeightSums::add()'s bits, M fewer exps).
    Scalar sum_relative = 0;
    WeightSums sums;
    for (std::size_t i = 0; i < m; ++i) {
      relative_[i] = exp_nonpositive(log_weight_[i] - max_lw);
      sums.add_weight(relative_[i]);
      sum_relative += relative_[i];
    }
    out.ess = sums.ess();
    if (!std::isfinite(max_lw)) { return Status::kDegenerateUpdate; }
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
    out.sum_relative = sum_relative;
    out.absolute_scale = absolute_scale;
    if (!(absolute_scale > 0)) { return Status::kDegenerateUpdate; }  // every weight underflowed
    Scalar mean_r = 0;
    for (std::size_t i = 0; i < m; ++i) { mean_r += relative_[i] * v.ring.at_age(i).return_value; }
    mean_r /= sum_relative;
    Scalar var_r = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const Scalar dr = v.ring.at_age(i).return_value - mean_r;
      var_r += relative_[i] * dr * dr;
    }
    var_r /= sum_relative;
    out.mean_return = mean_r;
    out.var_return = var_r;
    return Status::kOk;
  }

  /// kShape: value_[0..m) = what the estimate follows for each window row —
  /// its return, or with rank_returns its centered weighted rank (below) —
  /// and their weighted mean and variance under the weights weigh() left.
  /// O(M) for returns; O(M²) comparisons at worst for ranks (an insertion
  /// sort of the window, M ≤ Capacity), no transcendental functions.
  void shape_values(const View& v) noexcept {
    const std::size_t m = window_;
    if (v.config.rank_returns) {
      centered_ranks(v, m);
    } else {
      for (std::size_t i = 0; i < m; ++i) { value_[i] = v.ring.at_age(i).return_value; }
    }
    Scalar sum = 0;
    Scalar mean = 0;
    for (std::size_t i = 0; i < m; ++i) {
      mean += relative_[i] * value_[i];
      sum += relative_[i];
    }
    mean /= sum;
    Scalar var = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const Scalar d = value_[i] - mean;
      var += relative_[i] * d * d;
    }
    value_mean_ = mean;
    value_stddev_ = std::sqrt(var / sum);
  }

  /// Centered weighted ranks (Salimans et al. 2017; pgpelib's
  /// compute_centered_ranks, weighted): with the rows sorted by return and
  /// W = Σ w, row i's midpoint rank F_i = (Σ_{R_j < R_i} w_j + ½ Σ_{R_j = R_i}
  /// w_j) / W, mapped affinely so that the lowest return gets −½ and the
  /// highest +½. With equal weights and no ties this is pgpelib's
  /// rank/(M − 1) − ½; tied returns share one value; all returns equal give
  /// 0 everywhere (the step is then degenerate). Invariant to any increasing
  /// transformation of the returns, and bounded: one outlier cannot set the
  /// step. O(M²) comparisons at worst.
  void centered_ranks(const View& v, std::size_t m) noexcept {
    for (std::size_t i = 0; i < m; ++i) {  // insertion sort of the rows by return, ascending
      const Scalar r = v.ring.at_age(i).return_value;
      std::size_t j = i;
      while (j > 0U && v.ring.at_age(order_[j - 1U]).return_value > r) {
        order_[j] = order_[j - 1U];
        --j;
      }
      order_[j] = static_cast<Order>(i);
    }
    Scalar total = 0;
    for (std::size_t i = 0; i < m; ++i) { total += relative_[i]; }
    Scalar below = 0;
    Scalar lowest = 0;
    Scalar highest = 0;
    for (std::size_t k = 0; k < m;) {  // groups of equal returns
      const Scalar r = v.ring.at_age(order_[k]).return_value;
      std::size_t end = k;
      Scalar group = 0;
      while (end < m && v.ring.at_age(order_[end]).return_value == r) { group += relative_[order_[end++]]; }
      const Scalar mid = (below + static_cast<Scalar>(0.5) * group) / total;
      for (std::size_t j = k; j < end; ++j) { value_[order_[j]] = mid; }
      if (k == 0U) { lowest = mid; }
      highest = mid;
      below += group;
      k = end;
    }
    const Scalar span = highest - lowest;
    for (std::size_t i = 0; i < m; ++i) {
      value_[i] = span > 0 ? (value_[i] - lowest) / span - static_cast<Scalar>(0.5) : static_cast<Scalar>(0);
    }
  }

  /// Σ w value / Σ w of the first m rows under the weights in relative_.
  Scalar weighted_value_mean(std::size_t m) const noexcept {
    Scalar num = 0;
    Scalar den = 0;
    for (std::size_t i = 0; i < m; ++i) {
      num += relative_[i] * value_[i];
      den += relative_[i];
    }
    return den > 0 ? num / den : 0;
  }

  /// The baseline and g = (1/M) Σ (R − b) w ∇ρ log p(θ|ρ) at `d`, from the
  /// weights weigh() left, accumulated in relative scale. Returns b.
  /// The gradient is accumulated parameter by parameter (each θ_i over the
  /// window in age order, the sums in registers): the same operations in the
  /// same order per coefficient as a sample-by-sample loop over score
  /// vectors, so the same bits, with a third of the memory traffic.
  Scalar gradient_at(const View& v, const Gaussian& d, const Weighing& w) noexcept {
    const Scalar b = baseline_at(v, d, w);
    gradient_with(v, d, b, w);
    return b;
  }

  /// The baseline of gradient_at() (kOptimal: b* = Σ w²‖∇log p‖² R / Σ w²‖∇log p‖²).
  Scalar baseline_at(const View& v, const Gaussian& d, const Weighing& w) const noexcept {
    const std::size_t m = window_;
    Scalar b = 0;
    if (v.config.baseline == Baseline::kMean) {
      b = v.config.rank_returns ? weighted_value_mean(m) : w.mean_return;
    } else if (v.config.baseline == Baseline::kOptimal) {
      Scalar num = 0;
      Scalar den = 0;
      for (std::size_t n = 0; n < m; ++n) {
        const Scalar q = relative_[n] * relative_[n] * d.score_norm_squared(theta_[n]);
        num += q * value_[n];
        den += q;
      }
      b = den > 0 ? num / den : 0;
    }
    return b;
  }

  /// float's gradient_with(): 1/τ_i taken out of the window's sums,
  /// g_η,i = Σ c_n d_n / τ_i², g_τ,i = (Σ c_n d_n² / τ_i² − Σ c_n) / τ_i with
  /// d_n = θ_n,i − η_i — the same sums as the scores' (coordinate_scores()),
  /// rounded in another order, with 8 instead of 16 instructions a (row,
  /// parameter) on the M4F. double keeps the per-row scores, bit for bit as
  /// recorded runs have them (tests/host-sim/old_record_resume.sh). O(M·P).
  void gradient_factored(const Gaussian& d) noexcept {
    const std::size_t m = window_;
    Scalar sum_c = 0;
    for (std::size_t n = 0; n < m; ++n) { sum_c += coefficient_[n]; }
    const Scalar* const* const rows = theta_.data();
    const Scalar* const coefficients = coefficient_.data();
    for (int i = 0; i < P; ++i) {
      const Scalar eta = d.mean(i);
      Scalar first = 0;   // Σ c d
      Scalar second = 0;  // Σ c d²
      std::size_t n = 0;
      for (; n + 4U <= m; n += 4U) {  // four rows a turn (-Os does not unroll)
        const Scalar d0 = rows[n][i] - eta;
        const Scalar cd0 = coefficients[n] * d0;
        first += cd0;
        second += cd0 * d0;
        const Scalar d1 = rows[n + 1U][i] - eta;
        const Scalar cd1 = coefficients[n + 1U] * d1;
        first += cd1;
        second += cd1 * d1;
        const Scalar d2 = rows[n + 2U][i] - eta;
        const Scalar cd2 = coefficients[n + 2U] * d2;
        first += cd2;
        second += cd2 * d2;
        const Scalar d3 = rows[n + 3U][i] - eta;
        const Scalar cd3 = coefficients[n + 3U] * d3;
        first += cd3;
        second += cd3 * d3;
      }
      for (; n < m; ++n) {
        const Scalar d0 = rows[n][i] - eta;
        const Scalar cd0 = coefficients[n] * d0;
        first += cd0;
        second += cd0 * d0;
      }
      const Scalar inv_tau = static_cast<Scalar>(1) / d.stddev(i);
      const Scalar inv_tau2 = inv_tau * inv_tau;
      gradient_mean_(i) = first * inv_tau2;
      gradient_stddev_(i) = (second * inv_tau2 - sum_c) * inv_tau;
    }
  }

  /// The balance heuristic's b* at ρ₀ takes ‖∇ρ log p(θ_n|ρ₀)‖² from the
  /// behaviour pass: the current generation's cell of each row is made in
  /// the same pass over θ (fill_row(), into coefficient_[n]), so b* costs
  /// O(M) instead of O(M·P). A row whose cell was already there (an update
  /// started again after gradient(), a cancel or a refused update) has NaN
  /// there (start()) and gets its norm in table_baseline(), O(P).
  bool baseline_from_table(const View& v) const noexcept {
    return GenerationCapacity > 0U && v.config.baseline == Baseline::kOptimal &&
           v.config.estimator == Estimator::kImportanceWeighted &&
           v.config.weighting == Weighting::kBalanceHeuristic;
  }

  /// b* = Σ w² ‖∇log p‖² value / Σ w² ‖∇log p‖² over the window at ρ₀, the
  /// norms from the behaviour pass (baseline_from_table()). O(M), plus O(P)
  /// for each row without its norm.
  Scalar table_baseline(const View& v) noexcept {
    Scalar num = 0;
    Scalar den = 0;
    for (std::size_t n = 0; n < window_; ++n) {
      Scalar norm = coefficient_[n];
      if (std::isnan(norm)) { (void)log_density_and_score_norm(v.distribution, v.log_normaliser, theta_[n], norm); }
      const Scalar q = relative_[n] * relative_[n] * norm;
      num += q * value_[n];
      den += q;
    }
    return den > 0 ? num / den : 0;
  }

  /// The gradient of gradient_at() with the baseline b.
  void gradient_with(const View& v, const Gaussian& d, Scalar b, const Weighing& w) noexcept {
    const std::size_t m = window_;
    (void)v;
    for (std::size_t n = 0; n < m; ++n) { coefficient_[n] = (value_[n] - b) * relative_[n]; }
    if constexpr (sizeof(Scalar) == sizeof(float)) {
      gradient_factored(d);
      gradient_scale_ = w.absolute_scale / static_cast<Scalar>(m);
      return;
    }
    // Two rows a turn (by hand: -Os does not unroll), the sums in row order:
    // the bits of one row at a time.
    for (int i = 0; i < P; ++i) {
      const Scalar eta = d.mean(i);
      const Scalar inv_tau = static_cast<Scalar>(1) / d.stddev(i);
      const Scalar inv_tau2 = inv_tau * inv_tau;
      Scalar gm = 0;
      Scalar gs = 0;
      std::size_t n = 0;
      for (; n + 2U <= m; n += 2U) {
        Scalar d_mean = 0;
        Scalar d_stddev = 0;
        Gaussian::coordinate_scores(theta_[n][i] - eta, inv_tau, inv_tau2, d_mean, d_stddev);
        gm += coefficient_[n] * d_mean;
        gs += coefficient_[n] * d_stddev;
        Gaussian::coordinate_scores(theta_[n + 1U][i] - eta, inv_tau, inv_tau2, d_mean, d_stddev);
        gm += coefficient_[n + 1U] * d_mean;
        gs += coefficient_[n + 1U] * d_stddev;
      }
      if (n < m) {
        Scalar d_mean = 0;
        Scalar d_stddev = 0;
        Gaussian::coordinate_scores(theta_[n][i] - eta, inv_tau, inv_tau2, d_mean, d_stddev);
        gm += coefficient_[n] * d_mean;
        gs += coefficient_[n] * d_stddev;
      }
      gradient_mean_(i) = gm;
      gradient_stddev_(i) = gs;
    }
    gradient_scale_ = w.absolute_scale / static_cast<Scalar>(m);
  }

 public:
  /// Fills gradient_mean_/gradient_stddev_ with g in relative weight scale
  /// and sets scale_ so that g = scale_ · gradient_*: the stages up to
  /// kStep in one call. Does not change ρ; forgets an update under way.
  Status estimate(const View& v, Report& r) noexcept {
    cancel();
    bool finished = false;
    Status s = Status::kOk;
    while (!finished && s == Status::kOk && stage_ != Stage::kStep) { s = advance(v, r, finished); }
    cancel();
    return s;
  }

 private:
  /// kIdle: the candidate window and the first behaviour pass's set-up.
  Status start(const View& v) noexcept {
    const std::size_t m = candidate_window(v);
    if (m == 0U) { return Status::kDegenerateUpdate; }
    if (baseline_from_table(v)) {  // no row's ‖∇log p‖² yet (fill_row() and table_baseline())
      for (std::size_t n = 0; n < m; ++n) { coefficient_[n] = std::numeric_limits<Scalar>::quiet_NaN(); }
    }
    const bool adaptive =
        v.config.estimator == Estimator::kImportanceWeighted && v.config.window == ReuseWindow::kAdaptiveEss;
    start_behaviour(v, m, adaptive ? Stage::kSelectWindow : Stage::kWeigh);
    return Status::kOk;
  }

  /// kSelectWindow: the ESS-selected window, then its behaviour pass.
  void select_window(const View& v) noexcept {
    const std::size_t m = window_;
    const Scalar max_lw = compute_log_weights(v, v.distribution, v.log_normaliser, m, true);
    std::size_t best = std::min<std::size_t>(v.config.samples_per_update, m);
    WeightSums sums;
    for (std::size_t i = 0; i < m; ++i) {
      sums.add(log_weight_[i], max_lw);
      const std::size_t size = i + 1U;
      if (size >= v.config.samples_per_update && sums.ess() >= v.config.min_ess_fraction * static_cast<Scalar>(size)) {
        best = size;
      }
    }
    start_behaviour(v, best, Stage::kWeigh);
  }

  /// kStep: the configured step rule on the finished estimate.
  Status step(const View& v, Report& r) noexcept {
    Status proposed = Status::kOk;
    next_velocity_ = v.velocity;
    switch (v.config.step_rule) {
      case StepRule::kNatural: proposed = propose_natural_step(v, r); break;
      case StepRule::kNormalized: proposed = propose_normalized_step(v, r); break;
      case StepRule::kFixed: proposed = propose_fixed_step(v); break;
      case StepRule::kClipUp: proposed = propose_clipup_step(v, r); break;
    }
    if (proposed != Status::kOk) { return proposed; }
    if (!next_mean_.allFinite() || !next_stddev_.allFinite()) { return Status::kNonFiniteUpdate; }
    const Scalar applied = std::sqrt((next_mean_ - v.distribution.mean).squaredNorm() +
                                     (next_stddev_ - v.distribution.stddev).squaredNorm());
    if (!std::isfinite(applied)) { return Status::kNonFiniteUpdate; }
    if (!(applied > 0)) { return Status::kDegenerateUpdate; }
    r.step_norm = applied;
    divergences(v, next_mean_, next_stddev_, r.kl_divergence, r.renyi2_divergence);
    step_diagnostics(v, r);
    return Status::kOk;
  }

 private:
  /// Standard deviation of the window's values (returns or ranks) without
  /// weights: the scale of the natural step. A dominant weight cannot shrink
  /// it. `mean_out`: their unweighted mean.
  Scalar unweighted_value_stddev(Scalar& mean_out) const noexcept {
    const std::size_t m = window_;
    Scalar mean = 0;
    for (std::size_t i = 0; i < m; ++i) { mean += value_[i]; }
    mean /= static_cast<Scalar>(m);
    Scalar var = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const Scalar d = value_[i] - mean;
      var += d * d;
    }
    mean_out = mean;
    return std::sqrt(var / static_cast<Scalar>(m));
  }

  /// Second-order KL in the Fisher metric of (η, log τ) at ρ₀ of the step
  /// (dm, ds): ½ Σ (dm_i/τ₀_i)² + Σ ds_i².
  static Scalar kl2(const Vector& tau0, const Vector& dm, const Vector& ds) noexcept {
    return static_cast<Scalar>(0.5) * dm.cwiseQuotient(tau0).squaredNorm() + ds.squaredNorm();
  }

  /// Largest t ∈ [0, 1] with kl2(D + tΔ) ≤ bound, for D = (dm, ds) already
  /// inside it and Δ = (em, es): the root of a quadratic. 0 if D is not inside.
  static Scalar region_fraction(const Vector& tau0, const Vector& dm, const Vector& ds, const Vector& em,
                                const Vector& es, Scalar bound) noexcept {
    const Scalar c = kl2(tau0, dm, ds) - bound;
    if (!(c <= 0)) { return 0; }
    const Scalar a = kl2(tau0, em, es);
    if (!(a > 0)) { return 1; }
    const Scalar b = static_cast<Scalar>(0.5) * dm.cwiseQuotient(tau0).dot(em.cwiseQuotient(tau0)) + ds.dot(es);
    // a t² + 2 b t + c = 0, c ≤ 0 < a: the positive root.
    const Scalar t = (-b + std::sqrt(b * b - a * c)) / a;
    return std::isfinite(t) ? std::min<Scalar>(1, std::max<Scalar>(0, t)) : 0;
  }

  /// The natural direction at `d` from the gradient gradient_at() left:
  /// Δη = ε τ² g_η·f, Δ log τ = ε_τ τ g_τ f / 2, f = scale / σ_R.
  bool natural_direction(const View& v, const Gaussian& d, Scalar rate_factor, Scalar spread) noexcept {
    const Scalar factor = gradient_scale_ / spread;  // absolute weights / M / σ_R
    if (!std::isfinite(factor)) { return false; }
    const auto tau = d.stddev.array();
    step_mean_.array() = (rate(v.config.learning_rate, rate_factor) * factor) * tau.square() * gradient_mean_.array();
    step_stddev_.array() = (rate(v.config.stddev_learning_rate, rate_factor) * factor * static_cast<Scalar>(0.5)) *
                           tau * gradient_stddev_.array();  // Δ log τ
    if (v.config.stddev_shape_only) { step_stddev_.array() -= step_stddev_.mean(); }
    if (!v.config.learn_stddev) { step_stddev_.setZero(); }
    return step_mean_.allFinite() && step_stddev_.allFinite();
  }
  static Scalar rate(Scalar base, Scalar factor) noexcept { return factor == 1 ? base : base * factor; }
  /// out_i ← out_i · e^{t·x_i} (double: Eigen's out.array() * (t *
  /// x.array()).exp(), bit for bit; float: exp_float()), with one
  /// exponential for a run of equal t·x_i (the path's
  /// step is one value for every coordinate its clip leaves alone, the
  /// natural step's τ part ±clip on the clipped ones). O(P), ≤ P exps.
  // cppcheck-suppress constParameter ; out is written (Eigen's operator() returns a reference)
  static void times_exp(Scalar t, const Vector& x, Vector& out) noexcept {
    Scalar last_arg = std::numeric_limits<Scalar>::quiet_NaN();  // equals nothing
    Scalar last_exp = 1;
    for (int i = 0; i < P; ++i) {
      const Scalar arg = t * x(i);
      if (!(arg == last_arg)) {
        last_arg = arg;
        last_exp = exp_float(arg);  // float: without libm (exp_nonpositive.hpp); double: std::exp
      }
      out(i) = out(i) * last_exp;
    }
  }
  /// x^y for x > 0: std::pow in double; in float exp(y·log x), a few ulp
  /// from powf for the ESS ratios and β ∈ [0, 2] it sees, and without
  /// newlib's powf in a Cortex-M image (its flash, measured: see
  /// targets/cortex-m/README.md, 'Optimisation level, the M7, and the cost
  /// check'). O(1), cannot fail.
  static Scalar power(Scalar x, Scalar y) noexcept {
    if constexpr (sizeof(Scalar) >= 8) {
      return std::pow(x, y);
    } else {
      return std::exp(y * std::log(x));
    }
  }

  /// kNatural: Δη = ε τ ⊙ ĝ_z, Δ log τ = ε_τ ĝ_logτ with the returns
  /// standardised by their unweighted spread; |Δ log τ_i| clipped, then the
  /// whole step scaled into the KL trust region (second-order KL in the
  /// Fisher metric of (η, log τ): ½ Σ (Δη/τ)² + Σ (Δ log τ)²). Then, for
  /// inner_steps > 1, further natural steps from the candidate on the same
  /// window, each re-weighted under it and accepted only if the candidate's
  /// ESS stays ≥ inner_min_ess_fraction·M and the surrogate Σ w R / Σ w
  /// grows (halving the step up to max_backtracks times), all inside the
  /// same bounds around ρ₀. Last the step-size path.
  Status propose_natural_step(const View& v, Report& r) noexcept {
    if (r.effective_sample_size < v.config.min_update_ess) { return Status::kDegenerateUpdate; }
    Scalar value_mean = 0;
    const Scalar spread = unweighted_value_stddev(value_mean);
    if (!(spread > std::numeric_limits<Scalar>::epsilon() * (std::fabs(v.config.rank_returns ? value_mean : r.mean_return) + 1))) {
      return Status::kDegenerateUpdate;  // all returns equal: no direction to follow
    }
    r.return_stddev = spread;
    Scalar rate_factor = 1;
    if (v.config.ess_rate_exponent > 0) {
      rate_factor = power(r.effective_sample_size / static_cast<Scalar>(v.config.samples_per_update),
                          v.config.ess_rate_exponent);
      if (!std::isfinite(rate_factor)) { return Status::kNonFiniteUpdate; }
    }
    r.rate_factor = rate_factor;
    if (!natural_direction(v, v.distribution, rate_factor, spread)) { return Status::kNonFiniteUpdate; }
    const Vector& tau0 = v.distribution.stddev;
    const Scalar clip = v.config.max_log_stddev_step;
    step_stddev_ = step_stddev_.cwiseMax(-clip).cwiseMin(clip);
    const Scalar kl = static_cast<Scalar>(0.5) * step_mean_.cwiseQuotient(tau0).squaredNorm() +
                      step_stddev_.squaredNorm();
    if (!std::isfinite(kl)) { return Status::kNonFiniteUpdate; }
    Scalar shrink = 1;
    if (kl > v.config.max_kl_step) { shrink = std::sqrt(v.config.max_kl_step / kl); }
    r.step_shrink = shrink;
    next_mean_.noalias() = v.distribution.mean + shrink * step_mean_;
    next_stddev_ = tau0;
    times_exp(shrink, step_stddev_, next_stddev_);
    next_stddev_ = next_stddev_.cwiseMax(v.config.min_stddev).cwiseMin(v.config.max_stddev);
    r.inner_steps = 1;
    r.final_ess = r.effective_sample_size;
    if (v.config.inner_steps > 1U) { inner_steps(v, r, rate_factor, spread); }
    stddev_path(v, r);
    return Status::kOk;
  }

  /// The recursive steps 2..K (see propose_natural_step). Works on
  /// next_mean_/next_stddev_; never fails (a step that cannot be taken ends
  /// the loop at the last accepted candidate).
  void inner_steps(const View& v, Report& r, Scalar rate_factor, Scalar spread) noexcept {
    const Vector& tau0 = v.distribution.stddev;
    const Scalar clip = v.config.max_log_stddev_step;
    const Scalar ess_floor = v.config.inner_min_ess_fraction * static_cast<Scalar>(window_);
    Gaussian current;
    current.mean = next_mean_;
    current.stddev = next_stddev_;
    Weighing w;
    if (weigh(v, current, current.log_normaliser(), w) != Status::kOk || !(w.ess >= ess_floor)) { return; }
    r.final_ess = w.ess;
    Scalar surrogate = w.mean_return;
    Gaussian candidate;
    for (std::uint32_t k = 1; k < v.config.inner_steps; ++k) {
      (void)gradient_at(v, current, w);
      if (!natural_direction(v, current, rate_factor, spread)) { return; }
      offset_mean_ = current.mean - v.distribution.mean;
      offset_log_stddev_.array() = (current.stddev.array() / tau0.array()).log();
      // Per coordinate, the total |Δ log τ| from ρ₀ stays within the clip.
      step_stddev_.array() =
        step_stddev_.array().max((-clip) - offset_log_stddev_.array()).min(clip - offset_log_stddev_.array());
      Scalar t = region_fraction(tau0, offset_mean_, offset_log_stddev_, step_mean_, step_stddev_, v.config.max_kl_step);
      bool accepted = false;
      Weighing wc;
      // NOLINTNEXTLINE(cert-flp30-c): the integer b bounds the loop; t only halves each backtrack
      for (std::uint32_t b = 0; t > 0 && b <= v.config.max_backtracks; ++b, t *= static_cast<Scalar>(0.5)) {
        candidate.mean.noalias() = current.mean + t * step_mean_;
        candidate.stddev.array() = current.stddev.array() * (t * step_stddev_.array()).exp();
        candidate.stddev = candidate.stddev.cwiseMax(v.config.min_stddev).cwiseMin(v.config.max_stddev);
        if (!candidate.mean.allFinite() || !candidate.stddev.allFinite()) { continue; }
        if (weigh(v, candidate, candidate.log_normaliser(), wc) == Status::kOk && wc.ess >= ess_floor &&
            wc.mean_return > surrogate) {
          accepted = true;
          break;
        }
      }
      if (!accepted) {
        // relative_ may hold a rejected candidate's weights: weigh the
        // current one again if anything later needs them (nothing does).
        break;
      }
      current = candidate;
      w = wc;
      surrogate = wc.mean_return;
      r.final_ess = wc.ess;
      ++r.inner_steps;
    }
    next_mean_ = current.mean;
    next_stddev_ = current.stddev;
  }

  /// E‖N(0, I_P)‖ ≈ √P (1 − 1/(4P) + 1/(21P²)) (Hansen's approximation):
  /// the path's length when successive directions are unrelated.
  static constexpr Scalar expected_path_norm() noexcept {
    const double p = static_cast<double>(P);
    double root = p;  // √P by Newton's method (constexpr; P ≥ 1)
    for (int k = 0; k < 64; ++k) { root = 0.5 * (root + p / root); }
    return static_cast<Scalar>(root * (1.0 - 1.0 / (4.0 * p) + 1.0 / (21.0 * p * p)));
  }

  /// The step-size path (cumulative step-size adaptation, Hansen &
  /// Ostermeier 2001): s ← (1 − c) s + √(c(2 − c)) √P u/‖u‖ and ℓ = ‖s‖ /
  /// E‖N(0, I)‖ (≈ 1 when successive directions are unrelated, up to
  /// √((2 − c)/c) when they agree). u is this update's step Δη/τ₀, or with
  /// stddev_path_fresh the direction the new rollouts selected, Σ_fresh
  /// (f_n − b) z_n with z_n = (θ_n − η)/τ: the window's step reuses most of
  /// the previous step's rollouts, so two steps agree even when nothing is
  /// learnt and the path grows without evidence; the new rollouts' z are
  /// independent of every earlier one, and for any values f independent of
  /// z (no selection) u/‖u‖ is uniform on the sphere — the path then keeps
  /// E‖s‖² = P, as CMA-ES's. Sets next_path_, step_z_, r.path_length;
  /// returns ℓ (NaN when there was no direction: the path is then
  /// unchanged). O(M·P) fresh, O(P) otherwise; one square root.
  Scalar path_step(const View& v, Report& r) noexcept {
    const Vector& tau0 = v.distribution.stddev;
    step_z_ = (next_mean_ - v.distribution.mean).cwiseQuotient(tau0);
    next_path_ = v.stddev_path;
    offset_mean_ = step_z_;  // u
    if (v.config.stddev_path_fresh) {
      offset_mean_.setZero();
      for (std::size_t n = 0; n < window_ && v.ring.at_age(n).generation == v.generation; ++n) {
        const Scalar f = value_[n] - baseline_;
        for (int i = 0; i < P; ++i) { offset_mean_(i) += f * ((theta_[n][i] - v.distribution.mean(i)) / tau0(i)); }
      }
    }
    const Scalar norm = offset_mean_.norm();
    if (!(norm > 0) || !std::isfinite(norm)) {
      r.path_length = next_path_.norm() / expected_path_norm();
      return std::numeric_limits<Scalar>::quiet_NaN();
    }
    const Scalar c = v.config.stddev_path_rate;
    const Scalar gain = std::sqrt(c * (2 - c) * static_cast<Scalar>(P)) / norm;
    next_path_ = (1 - c) * v.stddev_path + gain * offset_mean_;
    const Scalar length = next_path_.norm() / expected_path_norm();
    r.path_length = length;
    return length;
  }

  /// kNatural's use of the path: every log τ moved by κ (ℓ − 1) on top of
  /// the natural step, inside the same per-coordinate clip and KL region.
  /// κ = 0 leaves τ as the natural step set it.
  void stddev_path(const View& v, Report& r) noexcept {
    const Scalar length = path_step(v, r);
    if (!(v.config.stddev_path_gain > 0) || !v.config.learn_stddev || !std::isfinite(length)) { return; }
    const Vector& tau0 = v.distribution.stddev;
    const Scalar clip = v.config.max_log_stddev_step;
    offset_mean_ = next_mean_ - v.distribution.mean;
    offset_log_stddev_.array() = (next_stddev_.array() / tau0.array()).log();
    step_stddev_.setConstant(v.config.stddev_path_gain * (length - 1));
    step_stddev_.array() =
        step_stddev_.array().max((-clip) - offset_log_stddev_.array()).min(clip - offset_log_stddev_.array());
    step_mean_.setZero();
    const Scalar t = region_fraction(tau0, offset_mean_, offset_log_stddev_, step_mean_, step_stddev_, v.config.max_kl_step);
    if (!(t > 0)) { return; }
    times_exp(t, step_stddev_, next_stddev_);
    next_stddev_ = next_stddev_.cwiseMax(v.config.min_stddev).cwiseMin(v.config.max_stddev);
  }

  /// ‖Δη/τ‖ and its cosine with the previous update's.
  void step_diagnostics(const View& v, Report& r) noexcept {
    if (v.config.step_rule != StepRule::kNatural && v.config.step_rule != StepRule::kClipUp) {
      step_z_ = (next_mean_ - v.distribution.mean).cwiseQuotient(v.distribution.stddev);
      next_path_ = v.stddev_path;
    }
    r.step_z_norm = step_z_.norm();
    const Scalar previous = v.previous_step.norm();
    r.step_cosine = (r.step_z_norm > 0 && previous > 0) ? step_z_.dot(v.previous_step) / (r.step_z_norm * previous) : 0;
  }

  /// kNormalized: Δη = ε τ² g_η / σ_R, Δτ = ε τ²/2 g_τ / σ_R, σ_R the
  /// values' weighted spread (the returns', or the ranks').
  Status propose_normalized_step(const View& v, Report& r) noexcept {
    const Scalar centre = v.config.rank_returns ? value_mean_ : r.mean_return;
    if (!(value_stddev_ > std::numeric_limits<Scalar>::epsilon() * (std::fabs(centre) + 1))) {
      return Status::kDegenerateUpdate;  // all returns equal: no direction to follow
    }
    r.return_stddev = value_stddev_;
    const Scalar gain = v.config.learning_rate * gradient_scale_ / value_stddev_;
    const auto tau2 = v.distribution.stddev.array().square();
    step_mean_.array() = gain * tau2 * gradient_mean_.array();
    step_stddev_.array() = (gain * static_cast<Scalar>(0.5)) * tau2 * gradient_stddev_.array();
    return apply_additive_step(v);
  }

  /// kFixed: ρ ← ρ + ε ĝ (the paper).
  Status propose_fixed_step(const View& v) noexcept {
    const Scalar gain = v.config.learning_rate * gradient_scale_;
    step_mean_.noalias() = gain * gradient_mean_;
    step_stddev_.noalias() = gain * gradient_stddev_;
    return apply_additive_step(v);
  }

  Status apply_additive_step(const View& v) noexcept {
    if (!v.config.learn_stddev) { step_stddev_.setZero(); }
    if (!step_mean_.allFinite() || !step_stddev_.allFinite()) { return Status::kNonFiniteUpdate; }
    // A trust bound for the additive rules, which (unlike the natural step's
    // KL region) take any length the gradient estimate gives: on a robot one
    // noisy batch must not move a gain further than max_mean_step. Per
    // coordinate, so the step's direction may turn; 0 leaves it unbounded.
    if (v.config.max_mean_step > 0) {
      const Scalar bound = v.config.max_mean_step;
      step_mean_ = step_mean_.cwiseMax(-bound).cwiseMin(bound);
    }
    next_mean_.noalias() = v.distribution.mean + step_mean_;
    next_stddev_.noalias() = v.distribution.stddev + step_stddev_;
    bound_stddev_change(v);
    return Status::kOk;
  }

  /// next_stddev_ within max_stddev_change·τ_i of the current τ_i (pgpelib's
  /// stdev_max_change; 0: no bound), then inside [min_stddev, max_stddev]. O(P).
  void bound_stddev_change(const View& v) noexcept {
    const Scalar c = v.config.max_stddev_change;
    if (c > 0) {
      const auto tau = v.distribution.stddev.array();
      next_stddev_.array() = next_stddev_.array().max(tau * (1 - c)).min(tau * (1 + c));
    }
    next_stddev_ = next_stddev_.cwiseMax(v.config.min_stddev).cwiseMin(v.config.max_stddev);
  }

  /// kClipUp (Toklu et al. 2020, as pgpelib's PGPE with optimizer "clipup"):
  /// the ascent direction of η is the natural-η gradient τ² ⊙ g_η (pgpelib's
  /// Σ (f − b) (θ − η) / n), made unit length; v ← m v + ε ĝ, ‖v‖ clipped to
  /// clipup_max_speed, η ← η + v. τ ← τ + ε_τ τ² ⊙ g_τ (pgpelib's
  /// Σ (f − b) ((θ − η)² − τ²)/τ / n), its mean removed with
  /// stddev_shape_only, times exp(κ (ℓ − 1)) of the step-size path when
  /// κ > 0, each |Δτ_i| ≤ max_stddev_change·τ_i. O(P), 2 square roots and
  /// P exponentials with the path.
  Status propose_clipup_step(const View& v, Report& r) noexcept {
    const auto tau = v.distribution.stddev.array();
    step_mean_.array() = tau.square() * gradient_mean_.array();  // relative scale: only its direction is used
    const Scalar length = step_mean_.norm();
    if (!std::isfinite(length)) { return Status::kNonFiniteUpdate; }
    if (!(length > 0)) { return Status::kDegenerateUpdate; }
    next_velocity_ = v.config.clipup_momentum * v.velocity + (v.config.learning_rate / length) * step_mean_;
    const Scalar speed = next_velocity_.norm();
    r.step_shrink = 1;
    if (speed > v.config.clipup_max_speed) {
      r.step_shrink = v.config.clipup_max_speed / speed;
      next_velocity_ *= r.step_shrink;
    }
    if (!next_velocity_.allFinite()) { return Status::kNonFiniteUpdate; }
    next_mean_.noalias() = v.distribution.mean + next_velocity_;
    step_stddev_.array() = (v.config.stddev_learning_rate * gradient_scale_) * tau.square() * gradient_stddev_.array();
    if (v.config.stddev_shape_only) { step_stddev_.array() -= tau * step_stddev_.cwiseQuotient(v.distribution.stddev).mean(); }
    if (!v.config.learn_stddev) { step_stddev_.setZero(); }
    if (!step_stddev_.allFinite()) { return Status::kNonFiniteUpdate; }
    next_stddev_.noalias() = v.distribution.stddev + step_stddev_;
    next_stddev_ = next_stddev_.cwiseMax(v.config.min_stddev);  // positive before the path's factor
    const Scalar path = path_step(v, r);
    if (v.config.learn_stddev && v.config.stddev_path_gain > 0 && std::isfinite(path)) {
      next_stddev_ *= std::exp(v.config.stddev_path_gain * (path - 1));
    }
    bound_stddev_change(v);
    return Status::kOk;
  }

  /// Closed-form KL(new ‖ old) and Rényi-2 D₂(new ‖ old) of two diagonal
  /// Gaussians, nats. D₂ = +Inf when some τ_new² ≥ 2 τ_old². O(P), 2P logs.
  static void divergences(const View& v, const Vector& mean, const Vector& stddev, Scalar& kl, Scalar& d2) noexcept {
    kl = 0;
    d2 = 0;
    if constexpr (sizeof(Scalar) == sizeof(float)) {
      // float: the 2P logarithms as two logarithms of products (LogOfProduct),
      // the rest summed as below.
      LogOfProduct log_ratio;
      LogOfProduct log_mix;
      Scalar rest_kl = 0;
      Scalar rest_d2 = 0;
      bool d2_finite = true;
      for (int i = 0; i < P; ++i) {
        const Scalar so2 = v.distribution.stddev(i) * v.distribution.stddev(i);
        const Scalar sn2 = stddev(i) * stddev(i);
        const Scalar dm = mean(i) - v.distribution.mean(i);
        log_ratio.add(so2 / sn2);
        rest_kl += static_cast<Scalar>(0.5) * ((sn2 + dm * dm) / so2 - 1);
        const Scalar mix = 2 * so2 - sn2;
        if (!(mix > 0)) {
          d2_finite = false;
        } else if (d2_finite) {
          log_mix.add(so2 / mix);
          rest_d2 += dm * dm / mix;
        }
      }
      const Scalar half_log_ratio = static_cast<Scalar>(0.5) * log_ratio.value();
      kl = half_log_ratio + rest_kl;
      d2 = d2_finite ? half_log_ratio + static_cast<Scalar>(0.5) * log_mix.value() + rest_d2
                     : std::numeric_limits<Scalar>::infinity();
      return;
    }
    for (int i = 0; i < P; ++i) {
      const Scalar so2 = v.distribution.stddev(i) * v.distribution.stddev(i);
      const Scalar sn2 = stddev(i) * stddev(i);
      const Scalar dm = mean(i) - v.distribution.mean(i);
      const Scalar log_ratio = std::log(so2 / sn2);  // once: math-errno keeps the compiler from merging calls
      kl += static_cast<Scalar>(0.5) * (log_ratio + (sn2 + dm * dm) / so2 - 1);
      const Scalar mix = 2 * so2 - sn2;
      if (!(mix > 0)) {
        d2 = std::numeric_limits<Scalar>::infinity();
      } else if (std::isfinite(d2)) {
        d2 += static_cast<Scalar>(0.5) * log_ratio + static_cast<Scalar>(0.5) * std::log(so2 / mix) + dm * dm / mix;
      }
    }
  }

  std::array<Scalar, Capacity> log_weight_{};
  std::array<Scalar, Capacity> relative_{};
  std::array<Scalar, Capacity> log_behaviour_{};
  std::array<Scalar, Capacity> log_target_{};
  std::array<Scalar, Capacity> coefficient_{};
  std::array<Scalar, Capacity> value_{};
  using Order = std::conditional_t<(Capacity <= 255U), std::uint8_t, std::uint16_t>;
  std::array<Order, Capacity> order_{};
  std::array<const Scalar*, Capacity> theta_{};
  std::array<std::uint32_t, GenerationSlots> run_generation_{};
  using GenerationIndex = std::conditional_t<(GenerationSlots <= 255U), std::uint8_t, std::uint16_t>;
  std::array<GenerationIndex, GenerationSlots> run_slot_{};  ///< generation_slot() of run_generation_
  std::size_t current_slot_ = 0;                          ///< generation_slot() of the current generation
  std::array<Scalar, GenerationSlots> run_log_share_{};
  std::size_t runs_ = 0;
  std::size_t window_ = 0;
  Stage stage_ = Stage::kIdle;
  Stage after_behaviour_ = Stage::kWeigh;
  std::size_t row_ = 0;                ///< the behaviour pass's next row
  std::uint32_t oldest_ = 0;           ///< the oldest generation of the behaviour pass's window
  Weighing weighing_{};
  Scalar baseline_ = 0;
  Scalar value_mean_ = 0;
  Scalar value_stddev_ = 0;
  Table table_{};
  Vector gradient_mean_ = Vector::Zero(), gradient_stddev_ = Vector::Zero();
  Vector step_mean_ = Vector::Zero(), step_stddev_ = Vector::Zero();
  Vector offset_mean_ = Vector::Zero(), offset_log_stddev_ = Vector::Zero();
  Vector next_mean_ = Vector::Zero(), next_stddev_ = Vector::Zero();
  Vector next_path_ = Vector::Zero(), step_z_ = Vector::Zero();
  Vector next_velocity_ = Vector::Zero();
  Scalar gradient_scale_ = 0;
};

}  // namespace detail
}  // namespace iwpgpe
