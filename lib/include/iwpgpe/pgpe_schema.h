/* iwpgpe/pgpe_schema.h — the learner's options, one row each: the single
 * place a PgpeConfig field is written down. C99 and C++, plain preprocessor
 * data (no code, no includes): iwpgpe/pgpe_config.hpp makes the C++ struct,
 * its defaults and PgpeLearner::validate()'s per-field ranges of it,
 * iwpgpe/detail/pgpe_checkpoint.hpp the checkpoint's config section and its
 * size, iwpgpe_c/iwpgpe.h the learner fields of iwpgpe_config,
 * lib/src/c/c_abi.cpp the translation both ways, and the programs and tests
 * their options, --help, --print-config and field lists.
 *
 * X(name, kind, default, range, lo, hi, slot, flag, flag_off, scope, help)
 *   name     the field, in PgpeConfig and iwpgpe_config alike
 *   kind     REAL (Scalar; iwpgpe_real in C), U32, BOOL (int 0/1 in C), or an
 *            enum of iwpgpe/learner_options.hpp: ESTIMATOR, WEIGHTING,
 *            BASELINE, STEP_RULE, WINDOW (int in C, values of the C tables)
 *   default  PgpeConfig<S>{}'s value: a number, 1/0, or an enumerator
 *   range    the field's own range, read in PgpeLearner's scope (Capacity,
 *            kStddevFloor ...): CLOSED [lo, hi], LO_OPEN (lo, hi], ENUM (a
 *            declared enumerator), or HAND [lo, hi] (the bounds a command
 *            line checks; validate() checks the field by hand, with the
 *            other fields it depends on)
 *   slot     the field's place in the checkpoint's config section (its byte
 *            order, which predates this table: never renumber)
 *   flag     the command-line flag without "--" (BOOL: sets 1), or 0
 *   flag_off BOOL: the flag that sets 0; otherwise 0
 *   scope    which learners the option applies to: ALL (REINFORCE too), PGPE,
 *            IW (importance-weighted only), NATURAL (StepRule::kNatural only),
 *            ADAPTIVE (the rules that adapt τ multiplicatively or by pgpelib's
 *            rule and keep the step-size path: kNatural and kClipUp)
 *   help     one line for --help
 * Cross-field conditions (min ≤ initial ≤ max, N even when symmetric,
 * N ≤ N' ≤ capacity, min_update_ess ≤ window) stay written in validate().
 *
 * Rows are in iwpgpe_config's order (the C ABI's, by the ABI version that
 * appended them); IWPGPE_PGPE_TABLE_MEMBERS lists them in PgpeConfig's
 * member order (three ABI 3 blocks swapped). A new option is a row at the
 * end of IWPGPE_PGPE_TABLE_LATER with the next free slot; the ABI and
 * checkpoint versions follow by themselves (IWPGPE_ABI_VERSION_BASE and
 * checkpoint::kFormatVersion add IWPGPE_PGPE_LATER_ROWS), so a config or a
 * checkpoint written without the row is refused rather than misread. Cost:
 * none (a macro). */
#ifndef IWPGPE_PGPE_SCHEMA_H
#define IWPGPE_PGPE_SCHEMA_H

/* The learner fields of iwpgpe_config up to ABI 3, in three blocks: the
 * choices, the sizes and rates, the rest (C order: choices first). */
#define IWPGPE_PGPE_TABLE_ABI3_CHOICES(X)                                                                      \
  X(estimator, ESTIMATOR, kImportanceWeighted, ENUM, 0, 0, 6, 0, 0, PGPE,                                      \
    "which rollouts enter the estimate: the newest N (PGPE) or the newest N' with importance weights")         \
  X(weighting, WEIGHTING, kBalanceHeuristic, ENUM, 0, 0, 7, "weighting", 0, IW,                                \
    "importance weights")                                                                                      \
  X(baseline, BASELINE, kOptimal, ENUM, 0, 0, 8, "baseline", 0, ALL, "the constant baseline b")                \
  X(step_rule, STEP_RULE, kNatural, ENUM, 0, 0, 9, "step-rule", 0, ALL,                                        \
    "how the gradient becomes a step (REINFORCE: normalized|fixed)")                                           \
  X(window, WINDOW, kFixed, ENUM, 0, 0, 10, "window", 0, IW, "how many past rollouts are reused")
#define IWPGPE_PGPE_TABLE_ABI3_SIZES(X)                                                                        \
  X(samples_per_update, U32, 2, CLOSED, 1, Capacity, 0, "N", 0, ALL, "N: new rollouts per update")             \
  X(reuse_window, U32, 32, HAND, 1, Capacity, 1, "Nprime", 0, IW,                                              \
    "N': rollouts reused, N .. capacity; the largest window under the adaptive window")                        \
  X(learning_rate, REAL, 0.461575, LO_OPEN, 0, kRealMax, 2, "learning-rate", 0, ALL,                           \
    "eps: rate of eta (all step rules)")                                                                       \
  X(initial_stddev, REAL, 0.195333, CLOSED, kStddevFloor, kStddevCeiling, 3, "initial-stddev", 0, ALL,         \
    "tau0, units of theta (REINFORCE: the action sigma)")                                                      \
  X(min_stddev, REAL, 0.000905159, CLOSED, kStddevFloor, kStddevCeiling, 4, "min-stddev", 0, ALL,              \
    "lower clamp of tau, <= initial-stddev")                                                                   \
  X(max_stddev, REAL, 10, CLOSED, kStddevFloor, kStddevCeiling, 5, "max-stddev", 0, ALL,                       \
    "upper clamp of tau, >= initial-stddev")
#define IWPGPE_PGPE_TABLE_ABI3_REST(X)                                                                         \
  X(min_ess_fraction, REAL, 0.5, LO_OPEN, 0, 1, 11, "min-ess-fraction", 0, IW,                                 \
    "adaptive window: ESS >= this fraction of M")                                                              \
  X(truncation_factor, REAL, 0, HAND, 0, kRealMax, 12, "truncation-factor", 0, IW,                             \
    "truncated weights' cap c: 0 (= sqrt(N')) or >= 1")                                                        \
  X(symmetric_sampling, BOOL, 1, ENUM, 0, 0, 13, "symmetric", "no-symmetric", PGPE,                            \
    "theta = eta +- tau z in mirrored pairs (needs N even)")                                                   \
  X(learn_stddev, BOOL, 1, ENUM, 0, 0, 14, "learn-stddev", "fixed-stddev", ALL,                                \
    "learn tau too / the mean only")                                                                           \
  X(stddev_learning_rate, REAL, 0.270047, LO_OPEN, 0, kRealMax, 15, "stddev-learning-rate", 0, ADAPTIVE,       \
    "eps_tau: rate of log tau (natural) or of tau (clipup)")                                                   \
  X(max_log_stddev_step, REAL, 0.108937, LO_OPEN, 0, kMaxLogStddevStep, 16, "max-log-stddev-step", 0,          \
    NATURAL, "bound on |d log tau_i| per update; below ln2/2 the next weights keep a finite variance")         \
  X(max_kl_step, REAL, 1.28017, LO_OPEN, 0, kRealMax, 17, "max-kl-step", 0, NATURAL,                           \
    "trust region per update, nats (second-order KL)")                                                         \
  X(min_update_ess, REAL, 1.5, HAND, 1, Capacity, 18, "min-update-ess", 0, NATURAL,                            \
    "refuse an update whose window ESS is below this, [1, window]")

#define IWPGPE_PGPE_TABLE_ABI3(X) \
  IWPGPE_PGPE_TABLE_ABI3_CHOICES(X) IWPGPE_PGPE_TABLE_ABI3_SIZES(X) IWPGPE_PGPE_TABLE_ABI3_REST(X)

/* The learner fields appended in ABI 5. */
#define IWPGPE_PGPE_TABLE_ABI5(X)                                                                              \
  X(inner_steps, U32, 1, CLOSED, 1, kMaxInnerSteps, 19, "inner-steps", 0, NATURAL,                             \
    "K: natural steps per update on the window's importance-weighted surrogate")                               \
  X(inner_min_ess_fraction, REAL, 0.4, LO_OPEN, 0, 1, 22, "inner-min-ess-fraction", 0, NATURAL,                \
    "ESS an inner step must keep, fraction of the window")                                                     \
  X(max_backtracks, U32, 3, CLOSED, 0, kMaxBacktracks, 20, "max-backtracks", 0, NATURAL,                       \
    "halvings of a rejected inner step")                                                                       \
  X(ess_rate_exponent, REAL, 0.314451, CLOSED, 0, 2, 23, "ess-rate-exponent", 0, NATURAL,                      \
    "beta: rates x (ESS/N)^beta; 0 off")                                                                       \
  X(stddev_path_rate, REAL, 0.3, LO_OPEN, 0, 1, 24, "stddev-path-rate", 0, ADAPTIVE,                           \
    "rate c of the cumulative step path")                                                                      \
  X(stddev_path_gain, REAL, 0, CLOSED, 0, 1, 25, "stddev-path-gain", 0, ADAPTIVE,                              \
    "kappa: log tau += kappa (|path|/E|N(0,I)| - 1) per update; 0 off")                                        \
  X(scale_initial_stddev, BOOL, 0, ENUM, 0, 0, 21, "feature-stddev", "uniform-stddev", PGPE,                   \
    "tau0 per parameter from the task's feature scales / initial-stddev for all")                              \
  X(initial_stddev_position, REAL, 0.1, LO_OPEN, 0, kStddevCeiling, 26, "initial-stddev-position", 0, PGPE,    \
    "tau0 scale of position-feature gains, dimensionless")                                                     \
  X(initial_stddev_velocity, REAL, 0.1, LO_OPEN, 0, kStddevCeiling, 27, "initial-stddev-velocity", 0, PGPE,    \
    "tau0 scale of velocity-feature gains")                                                                    \
  X(initial_stddev_bias, REAL, 0.1, LO_OPEN, 0, kStddevCeiling, 28, "initial-stddev-bias", 0, PGPE,            \
    "tau0 scale of the bias")

/* The learner fields appended after ABI 6, oldest first: each row is one ABI
 * version and one checkpoint format version (IWPGPE_PGPE_LATER_ROWS), so
 * adding one needs no hand-written bump. Empty in ABI 6. Never remove or
 * reorder a row here: that would give an older layout's version numbers to
 * a different layout. */
#define IWPGPE_PGPE_TABLE_LATER(X)                                                                             \
  X(max_mean_step, REAL, 0, CLOSED, 0, kRealMax, 29, "max-mean-step", 0, PGPE,                                 \
    "bound on |d eta_i| per update of the fixed and normalized step rules, units of theta; 0 off")             \
  X(rank_returns, BOOL, 0, ENUM, 0, 0, 30, "rank-returns", "raw-returns", PGPE,                                \
    "returns replaced by their centered ranks in [-0.5, 0.5], weighted by the importance weights")             \
  X(clipup_momentum, REAL, 0.9, CLOSED, 0, 0.999, 31, "clipup-momentum", 0, PGPE,                              \
    "ClipUp: velocity decay m, v <- m v + eps g/|g|")                                                          \
  X(clipup_max_speed, REAL, 0.15, LO_OPEN, 0, kRealMax, 32, "clipup-max-speed", 0, PGPE,                       \
    "ClipUp: bound on |v|, units of theta per update")                                                         \
  X(max_stddev_change, REAL, 0.2, CLOSED, 0, 1, 33, "max-stddev-change", 0, PGPE,                              \
    "fixed, normalized and clipup rules: bound on |d tau_i| / tau_i per update; 0 off")                        \
  X(stddev_path_fresh, BOOL, 0, ENUM, 0, 0, 34, "stddev-path-fresh", "stddev-path-step", ADAPTIVE,             \
    "the step-size path follows the new rollouts' selected direction / the mean's step")                       \
  X(stddev_shape_only, BOOL, 0, ENUM, 0, 0, 35, "stddev-shape-only", "stddev-full-gradient", ADAPTIVE,         \
    "the gradient's d log tau has its mean over parameters removed: it shapes tau, the path scales it")        \
  X(stall_updates, U32, 260, CLOSED, 0, kMaxStallUpdates, 36, "stall-updates", 0, PGPE,                        \
    "K: restart exploration after K updates without a new best estimated return, tau below the restart level; 0 off") \
  X(stall_min_gain, REAL, 0.0271447, CLOSED, 0, kRealMax, 37, "stall-min-gain", 0, PGPE,                       \
    "a new best must exceed the old by this fraction of |best|")                                               \
  X(restart_stddev, REAL, 0.463625, LO_OPEN, 0, 1, 38, "restart-stddev", 0, PGPE,                              \
    "a restart sets tau_i >= this fraction of tau0_i, around the best mean")

/* `0u TABLE(IWPGPE_SCHEMA_COUNT_ROW_)` is the number of rows of TABLE, an
 * unsigned constant expression usable in #if too. The same definition is in
 * iwpgpe/control/controller_schema.h (an identical redefinition is valid C
 * and C++), so that each schema stays a header without includes. */
/* NOLINTNEXTLINE(bugprone-macro-parentheses): a term of the sum `0u TABLE(...)`, not an expression */
#define IWPGPE_SCHEMA_COUNT_ROW_(...) +1u
/* The rows after ABI 6: what IWPGPE_ABI_VERSION_BASE and
 * checkpoint::kFormatVersion add to their hand-bumped bases. */
#define IWPGPE_PGPE_LATER_ROWS (0u IWPGPE_PGPE_TABLE_LATER(IWPGPE_SCHEMA_COUNT_ROW_))

/* Every learner field, in iwpgpe_config's order. */
#define IWPGPE_PGPE_TABLE(X) IWPGPE_PGPE_TABLE_ABI3(X) IWPGPE_PGPE_TABLE_ABI5(X) IWPGPE_PGPE_TABLE_LATER(X)

/* Every learner field in PgpeConfig's member order, which predates this
 * table: the sizes and rates before the choices. It is also the checkpoint
 * slot order of the ABI 3 rows, and the order of host-sim's --print-config
 * lines and resume fingerprint. The C++ struct keeps it so that its layout,
 * hence the code reading it (the firmware's instruction counts), is
 * unchanged. */
#define IWPGPE_PGPE_TABLE_MEMBERS(X)                                                                           \
  IWPGPE_PGPE_TABLE_ABI3_SIZES(X) IWPGPE_PGPE_TABLE_ABI3_CHOICES(X) IWPGPE_PGPE_TABLE_ABI3_REST(X)             \
  IWPGPE_PGPE_TABLE_ABI5(X) IWPGPE_PGPE_TABLE_LATER(X)

/* The paper preset, PgpeConfig<S>::paper() (iwpgpe_paper_config in C): the
 * paper's literal setting, N = 5, N' = 10, plain weights, b*, eps = 0.1 on the
 * fixed step rho += eps g, one step per update, no stall rule; tau0 and its
 * floor, which the paper does not give, are the default's uniform
 * initial_stddev and min_stddev. X(name, kind, value): a
 * row of the table above (its kind again, so that a wrong one does not
 * compile) and its paper value, read as the default column; every row not
 * listed keeps its default. stddev_learning_rate and max_log_stddev_step are
 * unused by the fixed step: the natural step's earlier values. */
#define IWPGPE_PGPE_PAPER_TABLE(X)                                                                             \
  X(samples_per_update, U32, 5)                                                                                \
  X(symmetric_sampling, BOOL, 0)                                                                               \
  X(stddev_learning_rate, REAL, 0.1)                                                                           \
  X(max_log_stddev_step, REAL, 0.2)                                                                            \
  X(reuse_window, U32, 10)                                                                                     \
  X(learning_rate, REAL, 0.1)                                                                                  \
  X(weighting, WEIGHTING, kPlain)                                                                              \
  X(step_rule, STEP_RULE, kFixed)                                                                              \
  X(window, WINDOW, kFixed)                                                                                    \
  X(min_update_ess, REAL, 1)                                                                                   \
  X(inner_steps, U32, 1)                                                                                       \
  X(ess_rate_exponent, REAL, 0)                                                                                \
  X(stddev_path_gain, REAL, 0)                                                                                 \
  X(scale_initial_stddev, BOOL, 0)                                                                             \
  X(stall_updates, U32, 0)

/* The strongest on-policy PGPE as a library configuration,
 * PgpeConfig<S>::pgpe_clipup(): PGPE without reuse (the newest N rollouts, in
 * mirrored pairs), the ClipUp step on centered ranks and pgpelib's bounded
 * relative change of tau — the recipe of nnaisense/pgpelib, its knobs the
 * finalist of its own search with the default's objective and budget
 * (targets/host-sim/search.py --method pgpe-clipup: trial #52, chosen on
 * validation seeds, results/search/pgpe-clipup-chosen.json; the ctest
 * host-sim:presets-match-search holds the two equal), no stall rule (its
 * search did not have one); the comparison's row "pgpe-clipup".
 * X(name, kind, value) over the defaults, as the paper table. */
#define IWPGPE_PGPE_CLIPUP_TABLE(X)                                                                            \
  X(estimator, ESTIMATOR, kOnPolicy)                                                                           \
  X(step_rule, STEP_RULE, kClipUp)                                                                             \
  X(samples_per_update, U32, 10)                                                                               \
  X(symmetric_sampling, BOOL, 1)                                                                               \
  X(learning_rate, REAL, 0.35023)                                                                              \
  X(initial_stddev, REAL, 0.13797)                                                                             \
  X(min_stddev, REAL, 0.000602192)                                                                             \
  X(stddev_learning_rate, REAL, 0.819203)                                                                      \
  X(rank_returns, BOOL, 1)                                                                                     \
  X(clipup_momentum, REAL, 0.796613)                                                                           \
  X(clipup_max_speed, REAL, 0.440657)                                                                          \
  X(max_stddev_change, REAL, 0.292374)                                                                         \
  X(stall_updates, U32, 0)

/* Every row after ABI 6 set to a value that exercises it (not a tuned
 * configuration: PgpeConfig<S>::exercising_later_rows(), over the defaults):
 * what the tests run the learner's guarantees under — a sliced update equals
 * update(), a checkpoint continues bit for bit, nothing allocates — with each
 * later option on (the ClipUp step; the natural step is the same with
 * step_rule kNatural). A new row adds its line here, so those tests cover it
 * without naming it. X(name, kind, value) as IWPGPE_PGPE_PAPER_TABLE. */
#define IWPGPE_PGPE_EXERCISE_TABLE(X)                                                                          \
  X(step_rule, STEP_RULE, kClipUp)                                                                             \
  X(learning_rate, REAL, 0.03)                                                                                 \
  X(stddev_learning_rate, REAL, 0.1)                                                                           \
  X(stddev_path_gain, REAL, 0.1)                                                                               \
  X(max_mean_step, REAL, 0.5)                                                                                  \
  X(rank_returns, BOOL, 1)                                                                                     \
  X(clipup_momentum, REAL, 0.8)                                                                                \
  X(clipup_max_speed, REAL, 0.06)                                                                              \
  X(max_stddev_change, REAL, 0.1)                                                                              \
  X(stddev_path_fresh, BOOL, 1)                                                                                \
  X(stddev_shape_only, BOOL, 1)                                                                                \
  X(stall_updates, U32, 2)                                                                                     \
  X(stall_min_gain, REAL, 0.01)                                                                                \
  X(restart_stddev, REAL, 1)

#endif /* IWPGPE_PGPE_SCHEMA_H */
