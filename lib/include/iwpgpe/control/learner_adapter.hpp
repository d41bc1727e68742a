// iwpgpe/control/learner_adapter.hpp — one small interface over the two
// learner families, so the same tick drives either:
//   PGPE / IW-PGPE: θ drawn once per rollout (begin), u = Θᵀφ deterministic;
//   REINFORCE:      Θ fixed per rollout, u = Θᵀφ + σξ drawn every tick.
// Each adapter owns its learner by value (the controller lives in one block
// of static storage) and holds no rollout state of its own: the θ a rollout
// acts with lives in the caller's slot (TickController's Rollout), the
// learner keeps what it needs to record it. Interface (all noexcept, none
// allocates):
//   Status begin(Parameters& theta);        // start a learning rollout, θ out
//   Status act(const Parameters& theta, const Features&, Action&);  // one tick
//   Status finish(Scalar return_value);     // record the finished rollout
//   Status discard();                       // drop a rollout cut short
//   bool update_due() const;  Status update(Report*);
//   const Parameters& mean() const;         // the mean policy θ (η or Θ)
//   Scalar mean_exploration() const;        // mean of τ (PGPE) or σ (REINFORCE)
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "iwpgpe/linear_policy.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

template <class Learner, int F, int A>
struct LearnerAdapter;  // specialised below; a learner not listed here does not compile

/// PGPE / IW-PGPE. Costs: begin O(P) (P normal deviates, one log-density);
/// act F·A multiply-adds; finish O(P); update O(N'·P) + N' exponentials.
template <typename Scalar, int P, std::size_t C, std::size_t G, int F, int A>
struct LearnerAdapter<PgpeLearner<Scalar, P, C, G>, F, A> {
  static_assert(P == F * A, "learner parameter count must equal features × actions");
  using Learner = PgpeLearner<Scalar, P, C, G>;
  using Policy = LinearPolicy<Scalar, F, A>;
  using Parameters = typename Policy::Parameters;
  using Features = typename Policy::Features;
  using Action = typename Policy::Action;
  using Report = UpdateReport<Scalar>;
  static constexpr bool kExploresPerTick = false;

  /// θ ~ p(θ|ρ); on failure nothing is pending (θ is whatever draw() left). O(P).
  Status begin(Parameters& theta) noexcept { return learner.draw(theta); }
  Status act(const Parameters& theta, const Features& phi, Action& u) noexcept {
    Policy::act(theta, phi, u);
    return Status::kOk;
  }
  Status finish(Scalar return_value) noexcept { return learner.record_return(return_value); }
  Status discard() noexcept { return learner.discard_pending(); }
  bool in_rollout() const noexcept { return learner.has_pending(); }
  bool update_due() const noexcept { return learner.update_due(); }
  Status update(Report* report) noexcept { return learner.update(report); }
  const Parameters& mean() const noexcept { return learner.mean(); }
  Scalar mean_exploration() const noexcept { return learner.stddev().mean(); }

  Learner learner{};
};

/// REINFORCE. Costs: begin O(P); act F·A multiply-adds + A normal deviates;
/// finish O(P); update O(N·(P + A)). θ is Θ, for the record only: the
/// exploring policy acts with the learner's own Θ and noise.
template <typename Scalar, int F, int A, std::size_t B>
struct LearnerAdapter<ReinforceLearner<Scalar, F, A, B>, F, A> {
  using Learner = ReinforceLearner<Scalar, F, A, B>;
  using Policy = LinearPolicy<Scalar, F, A>;
  using Parameters = typename Policy::Parameters;
  using Features = typename Policy::Features;
  using Action = typename Policy::Action;
  using Report = UpdateReport<Scalar>;
  static constexpr bool kExploresPerTick = true;

  Status begin(Parameters& theta) noexcept {
    const Status s = learner.begin_rollout();
    if (s == Status::kOk) { theta = learner.mean(); }
    return s;
  }
  Status act(const Parameters&, const Features& phi, Action& u) noexcept { return learner.act(phi, u); }
  Status finish(Scalar return_value) noexcept { return learner.record_return(return_value); }
  Status discard() noexcept { return learner.discard_pending(); }
  bool in_rollout() const noexcept { return learner.in_rollout(); }
  bool update_due() const noexcept { return learner.update_due(); }
  Status update(Report* report) noexcept { return learner.update(report); }
  const Parameters& mean() const noexcept { return learner.mean(); }
  Scalar mean_exploration() const noexcept { return learner.action_stddev().mean(); }

  Learner learner{};
};

}  // namespace iwpgpe::control
