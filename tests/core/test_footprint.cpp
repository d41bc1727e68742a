// Memory footprint of the robot's configuration, pinned so a change that
// grows it is a visible, reviewed decision (figures quoted in the README).
#include <catch2/catch.hpp>

#include "iwpgpe/pgpe_learner.hpp"

using iwpgpe::PgpeLearner;

TEST_CASE("a reaching rollout (float, P = 55) takes 232 bytes in the ring") {
  // θ: 55 × 4 B, return 4 B, behaviour log-density 4 B, generation 4 B.
  CHECK(PgpeLearner<float, 55, 64>::bytes_per_rollout() == 232U);
  CHECK(PgpeLearner<double, 55, 64>::bytes_per_rollout() == 464U);
}

TEST_CASE("the reaching learner with 64 reused rollouts and 16 generations fits in 33 KiB") {
  // 64 × 232 B ring + 16 × 448 B behaviour distributions (balance heuristic,
  // the default) + the 64 × 16 density table of the balance heuristic (4 KiB
  // + 512 B of row ranges) + ~6 KB of ρ, path, velocity, τ₀, the stall
  // rule's best mean, scratch (the window's values and rank order) and state.
  CHECK(sizeof(PgpeLearner<float, 55, 64>) <= 33U * 1024U);
  CHECK(sizeof(PgpeLearner<float, 55, 64>) >= 64U * 232U + 16U * 2U * 55U * 4U + 64U * 16U * 4U);
  // Without generation storage (no balance heuristic, no table) the ring dominates.
  CHECK(sizeof(PgpeLearner<float, 55, 64, 0>) <= 22U * 1024U);
}
