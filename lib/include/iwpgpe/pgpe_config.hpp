// iwpgpe/pgpe_config.hpp — the run-time hyper-parameters of PGPE / IW-PGPE.
//
// PgpeConfig<S>{} is the configuration the hyper-parameter search chose on
// the host simulation (targets/host-sim/search.py: both tasks, scored at
// reaching 300–2,400 and cart-pole 100–600 trials on training seeds, the
// finalists compared on validation seeds; results/search/iwpgpe-chosen.json,
// checked row for row by the ctest host-sim:presets-match-search) and is
// reported on held-out seeds (targets/host-sim/results/table.md);
// PgpeConfig<S>::paper() is
// the paper's literal setting (N = 5, N' = 10, plain weights, ε = 0.1 on the
// fixed step), kept for reproduction — it is known to collapse on the sim
// reaching task (README, "Results"). The fields, their defaults and ranges
// are the rows of iwpgpe/pgpe_schema.h; ranges are checked by
// PgpeLearner::validate(), which depends on the learner's capacities.
#pragma once

#include <cstdint>

#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/pgpe_schema.h"
#include "iwpgpe/schema.hpp"

namespace iwpgpe {

template <typename Scalar>
struct PgpeConfig {
  // One member per row of iwpgpe/pgpe_schema.h (in IWPGPE_PGPE_TABLE_MEMBERS
  // order, the layout before the table), with its default (the tuned
  // one above); the rows say each field's meaning and range. Highlights:
  // N ≥ 1 new rollouts per update (one symmetric pair by default), N' the
  // rollouts reused (with the balance heuristic the window also ends at the
  // oldest stored generation: 16 generations × N = 2 = 32), ε the rate of η,
  // τ₀ = initial_stddev, the natural step in (η, log τ) with |Δ log τ_i|
  // bounded (below ½ ln 2 ≈ 0.347 the next update's weights of
  // this update's samples have finite variance, D₂ < ∞) and a KL region of
  // max_kl_step nats (the step is scaled so that ½ Σ (Δη_i/τ_i)² + Σ (Δ log
  // τ_i)² stays below it; the exact KL is then at most 1.27× this), updates
  // refused below a
  // window ESS of min_update_ess; K = inner_steps recursive natural steps
  // (Sugimoto et al. 2016; PB-POIS, Metelli et al. 2018: steps 2..K re-weight
  // the window under the candidate and are accepted only while its ESS stays
  // ≥ inner_min_ess_fraction·M and the surrogate Σ w R / Σ w grows; 1 is the
  // single step, bit for bit); rates × (ESS/N)^ess_rate_exponent; a
  // CMA-ES-like step path s ← (1−c) s + √(c(2−c)) √P u/‖u‖, u = Δη/τ, moving
  // every log τ by κ (‖s‖/√P − 1); and with scale_initial_stddev τ₀(f, a) =
  // s_g · u_a / φ_f per feature group (applied by whoever knows the features:
  // control/exploration.hpp configure_learner(), the C ABI, host-sim;
  // PgpeLearner::configure() without a τ₀ vector uses initial_stddev); the
  // stall rule (on with K > 0: after K updates without a new best estimate
  // and τ shrunk, η ← the best mean and τ raised; detail/stall_rule.hpp).
  IWPGPE_PGPE_TABLE_MEMBERS(IWPGPE_SCHEMA_MEMBER)

  // A preset is a table of (row, kind, value) over the defaults (pgpe_schema.h).
#define IWPGPE_PGPE_PRESET_ROW_(name, kind, value) c.name = IWPGPE_SCHEMA_DEFAULT_##kind(value);

  /// The paper's literal setting: N = 5, N' = 10, plain weights, b*, ε = 0.1
  /// on the fixed step ρ ← ρ + ε ĝ, one step per update; the rows of
  /// IWPGPE_PGPE_PAPER_TABLE (iwpgpe/pgpe_schema.h) over the defaults, no
  /// stall rule. τ₀ and its floor, which the paper does not give, are the
  /// default's uniform initial_stddev and min_stddev.
  /// Cannot fail. O(1).
  static constexpr PgpeConfig paper() noexcept {
    PgpeConfig c{};
    IWPGPE_PGPE_PAPER_TABLE(IWPGPE_PGPE_PRESET_ROW_)
    return c;
  }

  /// The strongest on-policy PGPE (the rows of IWPGPE_PGPE_CLIPUP_TABLE over
  /// the defaults): no reuse, mirrored pairs, ClipUp on centered ranks,
  /// pgpelib's bounded relative τ change, no stall rule, its knobs the
  /// finalist of its own search (results/search/pgpe-clipup-chosen.json, the
  /// same budget as the default's); what "reuse pays" is measured against.
  /// Cannot fail. O(1).
  static constexpr PgpeConfig pgpe_clipup() noexcept {
    PgpeConfig c{};
    IWPGPE_PGPE_CLIPUP_TABLE(IWPGPE_PGPE_PRESET_ROW_)
    return c;
  }

  /// Every option after ABI 6 on, at a value that exercises it (the rows of
  /// IWPGPE_PGPE_EXERCISE_TABLE over the defaults; the ClipUp step): not a
  /// tuned configuration, but what the tests run the learner's guarantees
  /// under (sliced update, checkpoint round trip, no allocation), so that a
  /// new option is covered by its schema line. Cannot fail. O(1).
  static constexpr PgpeConfig exercising_later_rows() noexcept {
    PgpeConfig c{};
    IWPGPE_PGPE_EXERCISE_TABLE(IWPGPE_PGPE_PRESET_ROW_)
    return c;
  }
#undef IWPGPE_PGPE_PRESET_ROW_
};

}  // namespace iwpgpe
