// iwpgpe/control/learner_adapter.hpp — one small interface over the two
// learner families, so the same tick drives either:
//   PGPE / IW-PGPE: θ drawn once per rollout (begin), u = Θᵀφ deterministic;
//   REINFORCE:      Θ fixed per rollout, u = Θᵀφ + σξ drawn every tick.
// Both learners have the same verbs (draw, record_return, discard_pending,
// ...), so only act() and mean_exploration() differ. Each adapter owns its
// learner by value (the controller lives in one block of static storage)
// and holds no rollout state of its own: the θ a rollout acts with lives in
// the caller's slot (TickController's Rollout), the learner keeps what it
// needs to record it. Interface (all noexcept, none allocates, none fails
// unless it returns a Status):
//   Status begin(Parameters& theta);        // start a learning rollout, θ out
//   Status act(const Parameters& theta, const Features&, Action&);  // one tick
//   Status finish(Scalar return_value);     // record the finished rollout
//   Status discard();                       // drop a rollout cut short
//   bool update_due() const;  bool update_running() const;
//   Status update_slice(bool& finished, Report*);   // one bounded slice; PGPE: PgpeLearner::update_slice
//   const Parameters& mean() const;         // the mean policy θ (η or Θ)
//   Scalar mean_exploration() const;        // mean of τ (PGPE) or σ (REINFORCE)
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/linear_policy.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// The verbs both learner families share: draw(θ) to start a rollout,
/// record_return, discard_pending, has_pending, update_due, mean.
template <class L, typename S, int F, int A>
struct LearnerAdapterBase {
  using Learner = L;
  using Scalar = S;
  using Policy = LinearPolicy<S, F, A>;
  using Parameters = typename Policy::Parameters;
  using Features = typename Policy::Features;
  using Action = typename Policy::Action;
  using Report = UpdateReport<S>;

  /// Starts a learning rollout; θ out (PGPE: θ ~ p(θ|ρ); REINFORCE: Θ). On
  /// failure nothing is pending. O(P) (PGPE: P normal deviates, one log-density).
  Status begin(Parameters& theta) noexcept { return learner.draw(theta); }
  /// Records the finished rollout's return. O(P).
  Status finish(Scalar return_value) noexcept { return learner.record_return(return_value); }
  /// Drops a rollout cut short. O(1).
  Status discard() noexcept { return learner.discard_pending(); }
  bool in_rollout() const noexcept { return learner.has_pending(); }
  bool update_due() const noexcept { return learner.update_due(); }
  const Parameters& mean() const noexcept { return learner.mean(); }

  Learner learner{};
};

template <class Learner, int F, int A>
struct LearnerAdapter;  // specialised below; a learner not listed here does not compile

/// PGPE / IW-PGPE: u = Θᵀφ with the drawn θ, F·A multiply-adds per tick.
template <typename Scalar, int P, std::size_t C, std::size_t G, int F, int A>
struct LearnerAdapter<PgpeLearner<Scalar, P, C, G>, F, A>
    : LearnerAdapterBase<PgpeLearner<Scalar, P, C, G>, Scalar, F, A> {
  static_assert(P == F * A, "learner parameter count must equal features × actions");
  using Base = LearnerAdapterBase<PgpeLearner<Scalar, P, C, G>, Scalar, F, A>;

  /// The next bounded slice of the update (PgpeLearner::update_slice).
  Status update_slice(bool& finished, typename Base::Report* report) noexcept {
    return this->learner.update_slice(finished, report);
  }
  /// Slices of an update remain. O(1).
  bool update_running() const noexcept { return this->learner.update_in_progress(); }

  Status act(const typename Base::Parameters& theta, const typename Base::Features& phi,
             typename Base::Action& u) noexcept {
    Base::Policy::act(theta, phi, u);
    return Status::kOk;
  }
  /// Mean of τ. O(P).
  Scalar mean_exploration() const noexcept { return this->learner.stddev().mean(); }
  /// The report's median τ per feature group (Binding's groups). O(P).
  /// Nothing for a binding without feature groups (HasFeatureGroups).
  template <class Binding>
  void describe(typename Base::Report& r) const noexcept {
    if constexpr (HasFeatureGroups<Binding>::value) {
      const auto m = median_stddev_by_group<Binding>(this->learner.stddev());
      r.median_stddev_position = m[0];
      r.median_stddev_velocity = m[1];
      r.median_stddev_bias = m[2];
    } else {
      (void)r;
    }
  }
};

/// REINFORCE: u = Θᵀφ + σξ with the learner's own Θ and noise (θ unused),
/// F·A multiply-adds + A normal deviates per tick.
template <typename Scalar, int F, int A, std::size_t B>
struct LearnerAdapter<ReinforceLearner<Scalar, F, A, B>, F, A>
    : LearnerAdapterBase<ReinforceLearner<Scalar, F, A, B>, Scalar, F, A> {
  using Base = LearnerAdapterBase<ReinforceLearner<Scalar, F, A, B>, Scalar, F, A>;

  /// REINFORCE's update is O(N·(P + A)): one slice, always finished.
  Status update_slice(bool& finished, typename Base::Report* report) noexcept {
    finished = true;
    return this->learner.update(report);
  }
  bool update_running() const noexcept { return false; }

  Status act(const typename Base::Parameters&, const typename Base::Features& phi,
             typename Base::Action& u) noexcept {
    return this->learner.act(phi, u);
  }
  /// Mean of σ. O(A).
  Scalar mean_exploration() const noexcept { return this->learner.action_stddev().mean(); }
  /// REINFORCE explores the actions, not θ: no per-feature τ to report.
  template <class Binding>
  void describe(typename Base::Report&) const noexcept {}
};

}  // namespace iwpgpe::control
