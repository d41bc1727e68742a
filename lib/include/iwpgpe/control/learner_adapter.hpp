// iwpgpe/control/learner_adapter.hpp — one small interface over the two
// learner families, so the same tick drives either:
//   PGPE / IW-PGPE: θ drawn once per rollout (begin), u = Θᵀφ deterministic;
//   REINFORCE:      Θ fixed per rollout, u = Θᵀφ + σξ drawn every tick.
// Each adapter owns its learner by value (the controller lives in one block
// of static storage). Interface (all noexcept, none allocates):
//   Status begin();                         // start a learning rollout
//   Status act(const Features&, Action&);   // one tick of the exploring policy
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

  Status begin() noexcept { return learner.draw(theta); }
  Status act(const Features& phi, Action& u) noexcept {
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
  Parameters theta = Parameters::Zero();  ///< the θ of the current rollout
};

/// REINFORCE. Costs: begin O(P); act F·A multiply-adds + A normal deviates;
/// finish O(P); update O(N·(P + A)).
template <typename Scalar, int F, int A, std::size_t B>
struct LearnerAdapter<ReinforceLearner<Scalar, F, A, B>, F, A> {
  using Learner = ReinforceLearner<Scalar, F, A, B>;
  using Policy = LinearPolicy<Scalar, F, A>;
  using Parameters = typename Policy::Parameters;
  using Features = typename Policy::Features;
  using Action = typename Policy::Action;
  using Report = UpdateReport<Scalar>;
  static constexpr bool kExploresPerTick = true;

  Status begin() noexcept { return learner.begin_rollout(); }
  Status act(const Features& phi, Action& u) noexcept { return learner.act(phi, u); }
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
