// Command-line options of iwpgpe-host-sim.
#pragma once

#include <cstdint>
#include <string>

namespace host_sim {

struct Options {
  std::string task = "reaching";      // reaching | cart-pole
  std::string learner = "iwpgpe";     // iwpgpe | pgpe | reinforce | iwpgpe-adaptive
  std::uint64_t seed = 1;
  std::uint32_t updates = 100;
  std::uint32_t samples_per_update = 5;  // N
  std::uint32_t reuse_window = 10;       // N'
  double learning_rate = 0.6;            // ε of the normalised step (the paper's 0.1 belongs to its fixed step): from the sweep in README.md
  double initial_stddev = 0.5;           // τ (PGPE) or σ (REINFORCE); the paper gives none: 0.5 from the sweep in README.md
  double min_stddev = 1e-3;
  double max_stddev = 10.0;
  std::string weighting = "plain";       // plain | self-normalized | truncated | balance
  std::string baseline = "optimal";      // optimal | zero | mean
  std::string step_rule = "normalized";  // normalized | fixed
  double min_ess_fraction = 0.5;
  double truncation_factor = 0.0;
  bool symmetric = false;
  bool fixed_stddev = false;
  std::string csv = "-";                 // file, "-" = stdout, "" = none
  bool quiet = false;
  bool evaluate = false;
  bool bench = false;
  bool help = false;
};

/// Parses argv. Returns false (and writes to `error`) on a bad option.
bool parse_options(int argc, char** argv, Options& o, std::string& error);
/// The --help text.
const char* usage();

}  // namespace host_sim
