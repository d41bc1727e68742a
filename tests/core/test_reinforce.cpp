// REINFORCE, the comparison learner: exploration on the actions.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "iwpgpe/reinforce_learner.hpp"

using namespace iwpgpe;

namespace {
constexpr int F = 3;
constexpr int A = 2;
using Learner = ReinforceLearner<double, F, A, 16>;

/// A T-step regulation problem: track u* = K*ᵀφ for fixed features; the
/// return is −Σ_t ‖u_t − u*_t‖².
struct Tracking {
  Eigen::Matrix<double, F, A> gain_star;
  Tracking() { gain_star << 0.5, -1.0, 0.2, 0.3, -0.4, 0.8; }
  double rollout(Learner& l, int steps) const {
    double ret = 0;
    for (int t = 0; t < steps; ++t) {
      Learner::Features phi(std::sin(0.3 * t), std::cos(0.2 * t), 1.0);
      Learner::Action u;
      REQUIRE(l.act(phi, u) == Status::kOk);
      ret -= (u - gain_star.transpose() * phi).squaredNorm();
    }
    return ret;
  }
};
}  // namespace

TEST_CASE("REINFORCE improves a tracking policy from a fixed seed") {
  const Tracking task;
  ReinforceConfig<double> c;
  c.samples_per_update = 10;
  c.learning_rate = 0.5;
  c.initial_action_stddev = 0.3;
  Learner learner;
  REQUIRE(learner.configure(c, Learner::Vector::Zero(), 3U) == Status::kOk);
  const Eigen::Map<const Eigen::Matrix<double, F, A>> gain(learner.mean().data());
  const double start = (gain - task.gain_star).squaredNorm();
  for (int k = 0; k < 100; ++k) {
    while (!learner.update_due()) {
      REQUIRE(learner.begin_rollout() == Status::kOk);
      REQUIRE(learner.record_return(task.rollout(learner, 20)) == Status::kOk);
    }
    const Status s = learner.update();
    REQUIRE(s == Status::kOk);
  }
  const double end = (gain - task.gain_star).squaredNorm();
  INFO("gain error " << start << " -> " << end);
  CHECK(end < 0.2 * start);
}

TEST_CASE("REINFORCE rejects NaN features and returns and keeps its policy") {
  Learner learner;
  REQUIRE(learner.configure(ReinforceConfig<double>{}, Learner::Vector::Constant(0.1), 1U) == Status::kOk);
  const Learner::Vector before = learner.mean();
  REQUIRE(learner.begin_rollout() == Status::kOk);
  Learner::Features phi(1.0, std::numeric_limits<double>::quiet_NaN(), 1.0);
  Learner::Action u;
  CHECK(learner.act(phi, u) == Status::kNonFiniteInput);
  CHECK(u.allFinite());
  CHECK(learner.record_return(1.0) == Status::kNonFiniteInput);  // spoiled rollout
  CHECK(learner.discard_pending() == Status::kOk);
  REQUIRE(learner.begin_rollout() == Status::kOk);
  CHECK(learner.record_return(std::numeric_limits<double>::infinity()) == Status::kNonFiniteInput);
  CHECK(learner.mean() == before);
  CHECK(learner.counters().count(Status::kNonFiniteInput) == 3U);
}
