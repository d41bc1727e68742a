// tests/support/pgpe_config_2026_12_17.hpp — the learner's default as it was
// on 2026-12-17 (261c870: N = 5, N′ = 40, ε 0.6, τ₀ 0.5, ε_τ 0.1,
// |Δ log τ| ≤ 0.2, one natural step), every field that matters spelled out:
// for the tests whose expectations were measured with it (the fault
// scenarios' learned motions, the single-step reference of the recursive
// step), so that a new default cannot move them.
#pragma once

#include "iwpgpe/pgpe_config.hpp"

namespace iwpgpe_test {

template <typename Scalar>
iwpgpe::PgpeConfig<Scalar> pgpe_config_2026_12_17() {
  iwpgpe::PgpeConfig<Scalar> c;
  c.samples_per_update = 5;
  c.reuse_window = 40;
  c.learning_rate = Scalar(0.6);
  c.initial_stddev = Scalar(0.5);
  c.min_stddev = Scalar(1e-3);
  c.max_stddev = Scalar(10);
  c.estimator = iwpgpe::Estimator::kImportanceWeighted;
  c.weighting = iwpgpe::Weighting::kBalanceHeuristic;
  c.baseline = iwpgpe::Baseline::kOptimal;
  c.step_rule = iwpgpe::StepRule::kNatural;
  c.window = iwpgpe::ReuseWindow::kFixed;
  c.symmetric_sampling = false;
  c.learn_stddev = true;
  c.stddev_learning_rate = Scalar(0.1);
  c.max_log_stddev_step = Scalar(0.2);
  c.max_kl_step = Scalar(10);
  c.min_update_ess = Scalar(1.5);
  c.inner_steps = 1;
  c.ess_rate_exponent = Scalar(0);
  c.stddev_path_gain = Scalar(0);
  c.scale_initial_stddev = false;
  return c;
}

}  // namespace iwpgpe_test
