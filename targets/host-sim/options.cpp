#include "options.hpp"

#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include <CLI/CLI.hpp>

#include "cli_options.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/schema.hpp"
#include "iwpgpe_c/iwpgpe.h"
#include "schema_text.hpp"

namespace host_sim {

namespace {
std::string with_learner_options(const char* text);
}  // namespace

const char* usage() {
  static const std::string text = with_learner_options("usage: iwpgpe-host-sim [options]\n"
         "Learns the paper's tasks on the sim plants through the lib tick controller.\n"
         "Every learner option left out keeps the library's default (PgpeLearner::default_config(),\n"
         "PgpeConfig::paper() under --preset paper, ReinforceConfig{}); --print-config shows them.\n"
         "Choices are spelled as the C ABI's tables (iwpgpe_c/iwpgpe.h); the older self-normalized,\n"
         "balance and adaptive are accepted too. --flag=VALUE works as --flag VALUE; the last one wins.\n"
         "  --task reaching|cart-pole        (reaching)\n"
         "  --learner NAME                   (iwpgpe)\n"
         "      iwpgpe           the library default configuration\n"
         "      pgpe             the default with estimator on-policy (same step)\n"
         "      iwpgpe-paper     the paper's literal setting (= --preset paper)\n"
         "      pgpe-clipup      the strongest on-policy PGPE: PgpeConfig::pgpe_clipup() (ClipUp, ranks, no reuse)\n"
         "      iwpgpe-adaptive  the default with the ESS-selected window (= --window adaptive)\n"
         "      reinforce        REINFORCE on the same linear policy (ReinforceConfig defaults)\n"
         "  --preset paper                   start from PgpeConfig::paper() instead of the default\n"
         "  --seed S                         0 .. 2^64-1 (1)\n"
         "  --updates K                      0 .. 1000000 (100)\n"
         "  --trials T                       learning-trial budget instead: updates = T / N, 0 .. 1000000\n"
         "%LEARNER%"
         "program:\n"
         "  --csv FILE|-                     learning curve, one row per update (-: stdout, the default)\n"
         "  --no-csv                         no learning curve\n"
         "  --trace FILE                     per tick of the final mean-policy trial: joint angles, hand\n"
         "                                   position (and cart, pole for the cart-pole)\n"
         "  --plot FILE.png                  after the run, the learning curve of --csv FILE drawn by gnuplot\n"
         "  --quiet                          no progress on stderr: only the summary line at the end\n"
         "  --evaluate                       read theta vectors (one per line) on stdin, print\n"
         "                                   'return metric' per line (flushed)\n"
         "  --reach-policy k                 print the hand-made exact-reach theta for reaching:\n"
         "                                   dpsi_des = -k (psi - psi*), psi* from inverse kinematics\n"
         "  --print-config                   print the learner configuration that would run, and exit\n"
         "  --print-initial-stddev           print tau0 of every parameter (one line, theta's layout), and exit\n"
         "  --bench                          report per-phase tick cost after the run\n"
         "  --eval-every K                   the mean-policy trial and its CSV row only every K updates and\n"
         "                                   after the last (searches: fewer trials), 1 .. 1000000 (1)\n"
         "checkpoint and resume:\n"
         "  --checkpoint FILE                write the learner and the run's progress to FILE, atomically\n"
         "                                   (temporary, fsync, rename, fsync of the directory)\n"
         "  --checkpoint-every trial|update  after every recorded learning trial (default) or update\n"
         "  --resume                         continue from --checkpoint FILE if it exists (same options;\n"
         "                                   the CSV must be a file: its extra rows are cut)\n"
         "fault injection (learning runs):\n"
         "  --fault-rate r                   random sensor/actuator faults, r expected per trial, [0, 10] (0)\n"
         "  --fault-seed S                   their schedule's seed (1)\n"
         "Exit status: 0 done, 2 bad command line, configuration, input or a run that cannot progress.\n");
  return text.c_str();
}

namespace {

// ---- enum values and range texts: targets/common/schema_text.hpp
using iwpgpe_targets::choice_names;
using iwpgpe_targets::parse_choice;
using iwpgpe_targets::range_text;

using iwpgpe::schema::Range;
enum class Scope { kALL, kPGPE, kIW, kNATURAL, kADAPTIVE };

// The value `v` of learner flag `a` into its optional field, checked against
// its schema row's range (a HAND range: the bounds the field alone may take).
// false: `error` says why.
bool parse_field(const std::string& a, const std::string& v, std::optional<double>& out, Range r, double lo,
                 double hi, std::string& error) {
  double d = 0;
  if (!parse_real(v.c_str(), d)) {
    error = "bad number for " + a + ": '" + v + "' (expected one finite number)";
    return false;
  }
  if ((r == Range::kLO_OPEN ? !(d > lo) : !(d >= lo)) || !(d <= hi)) {
    error = a + " " + v + " is out of range " + range_text(r, lo, hi);
    return false;
  }
  out = d;
  return true;
}
bool parse_field(const std::string& a, const std::string& v, std::optional<std::uint32_t>& out, Range, double lo,
                 double hi, std::string& error) {
  const auto l = static_cast<std::uint64_t>(lo);
  const auto h = static_cast<std::uint64_t>(hi);
  std::uint64_t n = 0;
  if (!parse_uint(v.c_str(), h, n) || n < l) {
    error = "bad value for " + a + ": '" + v + "' (expected an integer in [" + std::to_string(l) + ", " +
            std::to_string(h) + "])";
    return false;
  }
  out = static_cast<std::uint32_t>(n);
  return true;
}
template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
bool parse_field(const std::string& a, const std::string& v, std::optional<E>& out, Range, double, double,
                 std::string& error) {
  E e{};
  if (!parse_choice(v, e)) {
    error = "unknown value for " + a + ": '" + v + "' (expected " + choice_names<E>() + ")";
    return false;
  }
  out = e;
  return true;
}

// An option's callback that refuses its value writes the message to the
// parse's `error` and throws Refused (cli_options.hpp): the first bad option
// ends the parse, as before CLI11.
using iwpgpe_targets::flag_option;
using iwpgpe_targets::Refused;
using iwpgpe_targets::value_option;

/// What the callbacks share while CLI11 reads one command line.
struct ParseState {
  Options& o;
  std::string& error;
  std::string preset;
  std::string iw_only;    // the first option for IW-PGPE learners only (reuse)
  std::string pgpe_only;  // the first option for the PGPE family only (not REINFORCE)
  bool updates_given = false;
  [[noreturn]] void refuse(std::string message) {
    error = std::move(message);
    throw Refused{};
  }
  void note(std::string& list, const std::string& flag) {
    if (list.empty()) { list = flag; }
  }
};

/// The rows of iwpgpe/pgpe_schema.h as host-sim's flags, their ranges read
/// with host-sim's learners' Scalar (double) and capacity.
struct LearnerFlags : iwpgpe_targets::SchemaBounds<Limits::kRolloutCapacity, 16> {

  /// Adds one CLI11 option per flag of a row (a BOOL row: its flag and its
  /// flag_off) to `app`; each stores into its field of st.o as it is read.
  static void add(CLI::App& app, ParseState& st) {
#define HOST_SIM_ADD_(name, kind, def, range, lo, hi, slot, flag, flag_off, scope, help)                 \
  add_row(app, st, st.o.name, Scope::k##scope, flag, flag_off, Range::k##range, static_cast<double>(lo), \
          static_cast<double>(hi));
    IWPGPE_PGPE_TABLE(HOST_SIM_ADD_)
#undef HOST_SIM_ADD_
  }

  /// The --help lines of the learner options, one per row with a flag.
  static std::string usage() {
    std::string out;
    Scope last = Scope::kALL;
    const auto line = [&](Scope scope, const char* flag, const char* flag_off, const std::string& arg,
                          const char* help, const std::string& range) {
      if (flag == nullptr) { return; }
      if (scope == Scope::kNATURAL && last != Scope::kNATURAL) { out += "  natural step only:\n"; }
      if (scope == Scope::kADAPTIVE && last != Scope::kADAPTIVE) { out += "  natural and clipup steps:\n"; }
      last = scope;
      std::string left = std::string("  --") + flag + (flag_off != nullptr ? std::string(" | --") + flag_off : arg);
      if (left.size() < 35) { left.resize(35, ' '); } else { left += ' '; }
      out += left + help + (range.empty() ? "" : ", " + range) +
             (scope == Scope::kIW ? " (IW-PGPE)" : scope == Scope::kPGPE ? " (PGPE)" : "") + "\n";
    };
#define HOST_SIM_USAGE_(name, kind, def, range, lo, hi, slot, flag, flag_off, scope, help)                      \
  line(Scope::k##scope, flag, flag_off, arg_of(o_.name), help,                                                 \
       range_of(o_.name, Range::k##range, static_cast<double>(lo), static_cast<double>(hi)));
    const Options o_;
    IWPGPE_PGPE_TABLE(HOST_SIM_USAGE_)
#undef HOST_SIM_USAGE_
    return out;
  }

 private:
  template <class T>
  static void add_row(CLI::App& app, ParseState& st, std::optional<T>& field, Scope scope, const char* flag,
                      const char* flag_off, Range r, double lo, double hi) {
    if (flag == nullptr) { return; }  // the estimator: --learner pgpe
    const auto note = [&st, scope](const std::string& a) {
      if (scope != Scope::kALL) { st.note(scope == Scope::kIW ? st.iw_only : st.pgpe_only, a); }
    };
    const std::string on = std::string("--") + flag;
    if constexpr (std::is_same_v<T, bool>) {
      flag_option(app, on, [on, note, &field] {
        note(on);
        field = true;
      });
      const std::string off = std::string("--") + flag_off;
      flag_option(app, off, [off, note, &field] {
        note(off);
        field = false;
      });
    } else {
      value_option(app, on, type_of(field), [on, note, &field, &st, r, lo, hi](const std::string& v) {
        note(on);
        if (!parse_field(on, v, field, r, lo, hi, st.error)) { throw Refused{}; }
      });
    }
  }
  static std::string type_of(const std::optional<double>&) { return "x"; }
  static std::string type_of(const std::optional<std::uint32_t>&) { return "n"; }
  template <class E>
  static std::string type_of(const std::optional<E>&) { return choice_names<E>(); }
  static std::string arg_of(const std::optional<double>&) { return " x"; }
  static std::string arg_of(const std::optional<std::uint32_t>&) { return " n"; }
  static std::string arg_of(const std::optional<bool>&) { return ""; }
  template <class E>
  static std::string arg_of(const std::optional<E>&) { return " " + choice_names<E>(); }
  static std::string range_of(const std::optional<double>&, Range r, double lo, double hi) {
    return range_text(r, lo, hi);
  }
  static std::string range_of(const std::optional<std::uint32_t>&, Range, double lo, double hi) {
    return std::to_string(static_cast<std::uint64_t>(lo)) + " .. " + std::to_string(static_cast<std::uint64_t>(hi));
  }
  template <class T>
  static std::string range_of(const std::optional<T>&, Range, double, double) { return ""; }
};

std::string with_learner_options(const char* text) {
  std::string s = text;
  const std::string mark = "%LEARNER%";
  s.replace(s.find(mark), mark.size(), LearnerFlags::usage());
  return s;
}

/// Registers `--flag VALUE`: the value is stored in `out` as it is read.
void text_option(CLI::App& app, const char* flag, std::string& out, const char* type) {
  value_option(app, flag, type, [&out](const std::string& v) { out = v; });
}
/// Registers `--flag FILE`: a non-empty file name, stored in `out`.
void file_option(CLI::App& app, ParseState& st, const char* flag, std::string& out) {
  value_option(app, flag, "FILE", [&st, &out, flag](const std::string& v) {
    if (v.empty()) { st.refuse(std::string(flag) + " needs a file name"); }
    out = v;
  });
}

/// The value `v` of `flag` as an integer in [lo, hi]; refuses the command
/// line otherwise.
std::uint64_t integer_value(ParseState& st, const char* flag, const std::string& v, std::uint64_t lo,
                            std::uint64_t hi) {
  std::uint64_t n = 0;
  if (!parse_uint(v.c_str(), hi, n) || n < lo) {
    st.refuse(std::string("bad value for ") + flag + ": '" + v + "' (expected an integer in [" + std::to_string(lo) +
              ", " + std::to_string(hi) + "])");
  }
  return n;
}
/// The value `v` of `flag` as a real in [lo, hi] (lo excluded when
/// open_lo); refuses the command line otherwise.
double real_value(ParseState& st, const char* flag, const std::string& v, double lo, bool open_lo, double hi) {
  double d = 0;
  if (!parse_real(v.c_str(), d)) {
    st.refuse(std::string("bad number for ") + flag + ": '" + v + "' (expected one finite number)");
  }
  if ((open_lo ? !(d > lo) : !(d >= lo)) || !(d <= hi)) {
    char range[96];
    std::snprintf(range, sizeof range, "%s%g, %g]", open_lo ? "(" : "[", lo, hi);
    st.refuse(std::string(flag) + " " + v + " is out of range " + range);
  }
  return d;
}

/// The options that say which run: task, learner, preset, seed, length.
void add_run_options(CLI::App& app, ParseState& st) {
  Options& o = st.o;
  text_option(app, "--task", o.task, "reaching|cart-pole");
  text_option(app, "--learner", o.learner, "NAME");
  value_option(app, "--preset", "paper", [&st](const std::string& v) {
    st.preset = v;
    st.note(st.pgpe_only, "--preset");
  });
  value_option(app, "--seed", "S",
               [&st](const std::string& v) { st.o.seed = integer_value(st, "--seed", v, 0, UINT64_MAX); });
  value_option(app, "--updates", "K", [&st](const std::string& v) {
    st.o.updates = static_cast<std::uint32_t>(integer_value(st, "--updates", v, 0, Limits::kMaxUpdates));
    if (st.o.trials) { st.refuse("--trials and --updates exclude each other"); }
    st.updates_given = true;
  });
  value_option(app, "--trials", "T", [&st](const std::string& v) {
    st.o.trials = static_cast<std::uint32_t>(integer_value(st, "--trials", v, 0, Limits::kMaxUpdates));
    if (st.updates_given) { st.refuse("--trials and --updates exclude each other"); }
  });
}

/// The program's options: outputs, modes, checkpoint and resume, fault
/// injection, help.
void add_program_options(CLI::App& app, ParseState& st) {
  Options& o = st.o;
  flag_option(app, "--print-initial-stddev", [&st] {
    st.o.print_initial_stddev = true;
    st.note(st.pgpe_only, "--print-initial-stddev");
  });
  text_option(app, "--csv", o.csv, "FILE|-");
  flag_option(app, "--no-csv", [&o] { o.csv.clear(); });
  file_option(app, st, "--trace", o.trace);
  file_option(app, st, "--plot", o.plot);
  flag_option(app, "--quiet", [&o] { o.quiet = true; });
  flag_option(app, "--evaluate", [&o] { o.evaluate = true; });
  value_option(app, "--reach-policy", "k", [&st](const std::string& v) {
    st.o.reach_policy_gain = real_value(st, "--reach-policy", v, 0, true, Limits::kMaxReachGain);
  });
  flag_option(app, "--print-config", [&o] { o.print_config = true; });
  flag_option(app, "--bench", [&o] { o.bench = true; });
  value_option(app, "--eval-every", "K", [&st](const std::string& v) {
    st.o.eval_every = static_cast<std::uint32_t>(integer_value(st, "--eval-every", v, 1, Limits::kMaxUpdates));
  });
  file_option(app, st, "--checkpoint", o.checkpoint);
  value_option(app, "--checkpoint-every", "trial|update", [&st](const std::string& v) {
    if (v != "trial" && v != "update") { st.refuse("unknown --checkpoint-every '" + v + "' (expected trial|update)"); }
    st.o.checkpoint_every_update = v == "update";
  });
  flag_option(app, "--resume", [&o] { o.resume = true; });
  value_option(app, "--fault-rate", "r",
               [&st](const std::string& v) { st.o.fault_rate = real_value(st, "--fault-rate", v, 0, false, 10); });
  value_option(app, "--fault-seed", "S",
               [&st](const std::string& v) { st.o.fault_seed = integer_value(st, "--fault-seed", v, 0, UINT64_MAX); });
  flag_option(app, "-h,--help", [&o] { o.help = true; });
}

/// Runs CLI11 over argv (each option's callback checks its value as it is
/// read). False: the first bad option, a missing value or an unknown option,
/// the message in `error`.
bool read_command_line(CLI::App& app, int argc, char** argv, std::string& error) {
  if (!iwpgpe_targets::parse_options(app, argc, argv, error)) { return false; }
  if (!app.remaining().empty()) {
    error = "unknown option " + app.remaining().front();
    return false;
  }
  return true;
}

/// The task, learner and preset names; sets o.paper_preset.
bool check_names(Options& o, const std::string& preset, std::string& error) {
  if (o.task != "reaching" && o.task != "cart-pole") {
    error = "unknown task '" + o.task + "' (expected reaching|cart-pole)";
    return false;
  }
  if (o.learner != "iwpgpe" && o.learner != "pgpe" && o.learner != "iwpgpe-paper" && o.learner != "pgpe-clipup" &&
      o.learner != "iwpgpe-adaptive" && o.learner != "reinforce") {
    error = "unknown learner '" + o.learner + "' (expected iwpgpe|pgpe|iwpgpe-paper|pgpe-clipup|iwpgpe-adaptive|reinforce)";
    return false;
  }
  if (!preset.empty() && preset != "paper") {
    error = "unknown preset '" + preset + "' (expected paper)";
    return false;
  }
  if (!preset.empty() && o.learner == "pgpe-clipup") {
    error = "--preset does not apply to --learner pgpe-clipup (which is PgpeConfig::pgpe_clipup())";
    return false;
  }
  o.paper_preset = preset == "paper" || o.learner == "iwpgpe-paper";
  return true;
}

/// The learner options against the learner: PGPE-only and IW-only flags,
/// the step rule of REINFORCE, --window under iwpgpe-adaptive.
bool check_learner_scope(const Options& o, const ParseState& st, std::string& error) {
  const std::string& iw_only = st.iw_only;
  const std::string& pgpe_only = st.pgpe_only;
  if (o.learner == "reinforce") {
    if (!pgpe_only.empty() || !iw_only.empty()) {
      error = (pgpe_only.empty() ? iw_only : pgpe_only) + " does not apply to --learner reinforce";
      return false;
    }
    if (o.step_rule && (*o.step_rule == iwpgpe::StepRule::kNatural || *o.step_rule == iwpgpe::StepRule::kClipUp)) {
      error = std::string("--step-rule ") + (*o.step_rule == iwpgpe::StepRule::kNatural ? "natural" : "clipup") +
              " does not apply to --learner reinforce (normalized|fixed)";
      return false;
    }
  }
  if ((o.learner == "pgpe" || o.learner == "pgpe-clipup") && !iw_only.empty()) {
    error = iw_only + " does not apply to --learner " + o.learner + " (on-policy: no reuse)";
    return false;
  }
  if (o.learner == "iwpgpe-adaptive" && o.window) {
    error = "--window conflicts with --learner iwpgpe-adaptive (which is --window adaptive)";
    return false;
  }
  return true;
}

/// The program options against each other: the modes exclude each other,
/// checkpoint, resume and faults need a learning run.
bool check_program_modes(const Options& o, std::string& error) {
  if (o.reach_policy_gain && o.task != "reaching") {
    error = "--reach-policy is for --task reaching";
    return false;
  }
  if (!o.plot.empty() && (o.csv.empty() || o.csv == "-")) {
    error = "--plot draws the curve of --csv FILE: give a file";
    return false;
  }
  if (o.evaluate && !o.trace.empty()) {
    error = "--trace records the final mean-policy trial of a learning run, not --evaluate";
    return false;
  }
  if (o.eval_every != 1 && !o.checkpoint.empty()) {
    error = "--eval-every and --checkpoint exclude each other (a resumed run counts one CSV row per update)";
    return false;
  }
  if (o.resume && o.checkpoint.empty()) {
    error = "--resume needs --checkpoint FILE";
    return false;
  }
  if (o.resume && o.csv == "-") {
    error = "--resume needs --csv FILE or --no-csv (a resumed run cuts the rows a kill left in the file)";
    return false;
  }
  if ((!o.checkpoint.empty() || o.fault_rate > 0) &&
      (o.evaluate || o.reach_policy_gain || o.print_config || o.print_initial_stddev)) {
    error = "--checkpoint, --resume and --fault-rate are for learning runs";
    return false;
  }
  const int modes =
      int(o.evaluate) + int(o.reach_policy_gain.has_value()) + int(o.print_config) + int(o.print_initial_stddev);
  if (modes > 1) {
    error = "--evaluate, --reach-policy, --print-config and --print-initial-stddev exclude each other";
    return false;
  }
  return true;
}

}  // namespace

bool parse_options(int argc, char** argv, Options& o, std::string& error) {
  ParseState st{o, error, {}, {}, {}, false};
  // CLI11 recognises the options (--flag VALUE or --flag=VALUE; a flag may
  // repeat, the last one wins) and reports a missing value; every value is
  // taken as text and checked here as it is read, by parse_uint / parse_real
  // and the schema rows' ranges. The options are added in this order:
  // the run's, the learner's (the schema rows), the program's.
  CLI::App app{"iwpgpe-host-sim"};
  app.set_help_flag();     // usage() instead
  app.allow_extras(true);  // an unknown option: the message in read_command_line()
  add_run_options(app, st);
  LearnerFlags::add(app, st);
  add_program_options(app, st);
  if (!read_command_line(app, argc, argv, error)) { return false; }
  if (o.help) { return true; }
  return check_names(o, st.preset, error) && check_learner_scope(o, st, error) && check_program_modes(o, error);
}

}  // namespace host_sim
