// Command-line options of iwpgpe-host-sim.
//
// Learner fields are std::optional: unset means "the library's default"
// (iwpgpe::PgpeLearner<...>::default_config(), PgpeConfig<S>::paper() under
// --preset paper, or ReinforceConfig<S>{}), so no default value of a learner
// is repeated here. parse_options() checks syntax and ranges; what depends on
// the library's defaults (N' ≥ N once both are known) is checked where the
// configuration is built (main.cpp), with the same exit code 2.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/pgpe_schema.h"
#include "strict_number.hpp"

namespace host_sim {

/// Bounds host-sim puts on its own arguments (the library checks the rest).
struct Limits {
  static constexpr std::uint32_t kMaxUpdates = 1000000;  ///< --updates
  static constexpr std::uint32_t kRolloutCapacity = 64;  ///< ring / REINFORCE batch capacity: max N, N'
  static constexpr double kMaxReachGain = 1e3;           ///< --reach-policy k, 1/s
  static constexpr double kMaxAbsTheta = 1e6;            ///< --evaluate inputs
};

struct Options {
  std::string task = "reaching";   // reaching | cart-pole
  std::string learner = "iwpgpe";  // iwpgpe | pgpe | iwpgpe-paper | iwpgpe-adaptive | reinforce
  bool paper_preset = false;       // --preset paper
  std::uint64_t seed = 1;
  std::uint32_t updates = 100;
  std::optional<std::uint32_t> trials;  // --trials T: updates = T / N (the budget in learning trials)

  // ---- learner fields: unset = the library default. One per row of
  // iwpgpe/pgpe_schema.h (its flag sets it; the estimator has none: --learner)
#define HOST_SIM_TYPE_REAL double
#define HOST_SIM_TYPE_U32 std::uint32_t
#define HOST_SIM_TYPE_BOOL bool
#define HOST_SIM_TYPE_ESTIMATOR iwpgpe::Estimator
#define HOST_SIM_TYPE_WEIGHTING iwpgpe::Weighting
#define HOST_SIM_TYPE_BASELINE iwpgpe::Baseline
#define HOST_SIM_TYPE_STEP_RULE iwpgpe::StepRule
#define HOST_SIM_TYPE_WINDOW iwpgpe::ReuseWindow
#define HOST_SIM_OPTION_(name, kind, ...) std::optional<HOST_SIM_TYPE_##kind> name;
  IWPGPE_PGPE_TABLE(HOST_SIM_OPTION_)
#undef HOST_SIM_OPTION_

  // ---- program --------------------------------------------------------------
  std::string csv = "-";    // file, "-" = stdout, "" = none
  std::string trace;        // file for the final mean-policy trial, "" = none
  std::string plot;         // --plot FILE.png: the curve drawn by gnuplot after the run, "" = none
  bool quiet = false;
  bool evaluate = false;
  bool bench = false;
  bool print_config = false;
  bool print_initial_stddev = false;  // --print-initial-stddev: τ₀ per parameter, one line
  std::uint32_t eval_every = 1;       // --eval-every K: the mean-policy trial (and its CSV row) every K updates and after the last
  // ---- checkpoint and resume (resume.hpp) ------------------------------------
  std::string checkpoint;                 // --checkpoint FILE: "" = none
  bool checkpoint_every_update = false;   // --checkpoint-every update (default: every recorded trial)
  bool resume = false;                    // --resume: continue from --checkpoint FILE if it exists
  // ---- fault injection (sim/fault_injector) ----------------------------------
  double fault_rate = 0;                  // --fault-rate r: expected faults per trial, [0, 10]
  std::uint64_t fault_seed = 1;           // --fault-seed S
  std::optional<double> reach_policy_gain;  // --reach-policy k: print the exact-reach θ
  bool help = false;
};

/// Parses argv. Returns false (and writes a one-line message to `error`) on
/// a bad option, value or combination.
bool parse_options(int argc, char** argv, Options& o, std::string& error);
/// The --help text.
const char* usage();

/// Strict number parsing, shared with --evaluate (targets/common/
/// strict_number.hpp). The whole text must be the number (no leading/trailing
/// junk); integers are decimal digits only (no sign, no exponent, no going
/// through double) and must fit `max`; reals must be finite.
using iwpgpe_targets::parse_real;
using iwpgpe_targets::parse_uint;

}  // namespace host_sim
