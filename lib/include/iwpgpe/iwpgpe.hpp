// iwpgpe/iwpgpe.hpp — everything of the learner core in one include.
#pragma once

#include "iwpgpe/diagonal_gaussian.hpp"
#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/linear_policy.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "iwpgpe/ring_buffer.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"
