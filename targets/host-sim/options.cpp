#include "options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <type_traits>

#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/schema.hpp"

namespace host_sim {

namespace {
std::string with_learner_options(const char* text);
}  // namespace

const char* usage() {
  static const std::string text = with_learner_options("usage: iwpgpe-host-sim [options]\n"
         "Learns the paper's tasks on the sim plants through the lib tick controller.\n"
         "Every learner option left out keeps the library's default (PgpeLearner::default_config(),\n"
         "PgpeConfig::paper() under --preset paper, ReinforceConfig{}); --print-config shows them.\n"
         "  --task reaching|cart-pole        (reaching)\n"
         "  --learner NAME                   (iwpgpe)\n"
         "      iwpgpe           the library default configuration\n"
         "      pgpe             the default with estimator on-policy (same step)\n"
         "      iwpgpe-paper     the paper's literal setting (= --preset paper)\n"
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
         "  --quiet                          no progress on stderr\n"
         "  --evaluate                       read theta vectors (one per line) on stdin, print\n"
         "                                   'return metric' per line (flushed)\n"
         "  --reach-policy k                 print the hand-made exact-reach theta for reaching:\n"
         "                                   dpsi_des = -k (psi - psi*), psi* from inverse kinematics\n"
         "  --print-config                   print the learner configuration that would run, and exit\n"
         "  --print-initial-stddev           print tau0 of every parameter (one line, theta's layout), and exit\n"
         "  --bench                          report per-phase tick cost after the run\n"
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

bool parse_uint(const char* text, std::uint64_t max, std::uint64_t& out) {
  if (text == nullptr || *text == '\0') { return false; }
  std::uint64_t v = 0;
  for (const char* p = text; *p != '\0'; ++p) {
    if (*p < '0' || *p > '9') { return false; }
    const auto d = static_cast<std::uint64_t>(*p - '0');
    if (v > (max - d) / 10U) { return false; }  // v * 10 + d > max
    v = v * 10U + d;
  }
  out = v;
  return true;
}

bool parse_real(const char* text, double& out) {
  if (text == nullptr || *text == '\0') { return false; }
  for (const char* p = text; *p != '\0'; ++p) {  // decimal only: no hex, inf, nan, spaces
    if (!((*p >= '0' && *p <= '9') || *p == '.' || *p == 'e' || *p == 'E' || *p == '+' || *p == '-')) { return false; }
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE || !std::isfinite(v)) { return false; }
  out = v;
  return true;
}

namespace {

const char* weighting_names = "plain|self-normalized|truncated|balance";
bool parse_weighting(const std::string& s, iwpgpe::Weighting& w) {
  if (s == "plain") { w = iwpgpe::Weighting::kPlain; }
  else if (s == "self-normalized") { w = iwpgpe::Weighting::kSelfNormalized; }
  else if (s == "truncated") { w = iwpgpe::Weighting::kTruncated; }
  else if (s == "balance") { w = iwpgpe::Weighting::kBalanceHeuristic; }
  else { return false; }
  return true;
}
bool parse_baseline(const std::string& s, iwpgpe::Baseline& b) {
  if (s == "optimal") { b = iwpgpe::Baseline::kOptimal; }
  else if (s == "zero") { b = iwpgpe::Baseline::kZero; }
  else if (s == "mean") { b = iwpgpe::Baseline::kMean; }
  else { return false; }
  return true;
}
bool parse_step_rule(const std::string& s, iwpgpe::StepRule& r) {
  if (s == "natural") { r = iwpgpe::StepRule::kNatural; }
  else if (s == "normalized") { r = iwpgpe::StepRule::kNormalized; }
  else if (s == "fixed") { r = iwpgpe::StepRule::kFixed; }
  else { return false; }
  return true;
}
bool parse_window(const std::string& s, iwpgpe::ReuseWindow& w) {
  if (s == "fixed") { w = iwpgpe::ReuseWindow::kFixed; }
  else if (s == "adaptive") { w = iwpgpe::ReuseWindow::kAdaptiveEss; }
  else { return false; }
  return true;
}

const char* choice_names(iwpgpe::Weighting) { return weighting_names; }
const char* choice_names(iwpgpe::Baseline) { return "optimal|zero|mean"; }
const char* choice_names(iwpgpe::StepRule) { return "natural|normalized|fixed"; }
const char* choice_names(iwpgpe::ReuseWindow) { return "fixed|adaptive"; }
const char* choice_names(iwpgpe::Estimator) { return ""; }
bool parse_choice(const std::string& s, iwpgpe::Weighting& e) { return parse_weighting(s, e); }
bool parse_choice(const std::string& s, iwpgpe::Baseline& e) { return parse_baseline(s, e); }
bool parse_choice(const std::string& s, iwpgpe::StepRule& e) { return parse_step_rule(s, e); }
bool parse_choice(const std::string& s, iwpgpe::ReuseWindow& e) { return parse_window(s, e); }
bool parse_choice(const std::string&, iwpgpe::Estimator&) { return false; }

using iwpgpe::schema::Range;
enum class Scope { kALL, kPGPE, kIW, kNATURAL };

std::string range_text(Range r, double lo, double hi) {
  char text[96];
  if (hi >= std::numeric_limits<double>::max()) {  // "finite"
    std::snprintf(text, sizeof text, "%s%g, inf)", r == Range::kLO_OPEN ? "(" : "[", lo);
  } else {
    std::snprintf(text, sizeof text, "%s%g, %g]", r == Range::kLO_OPEN ? "(" : "[", lo, hi);
  }
  return text;
}

// The value of one learner flag into its optional field, checked against its
// schema row's range (a HAND range: the bounds the field alone may take).
template <class Value>
bool parse_field(const std::string& a, bool off, Value& value, std::optional<double>& out, Range r, double lo,
                 double hi, std::string& error) {
  (void)off;
  const char* v = nullptr;
  if (!value(v)) { return false; }
  double d = 0;
  if (!parse_real(v, d)) {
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
template <class Value>
bool parse_field(const std::string& a, bool off, Value& value, std::optional<std::uint32_t>& out, Range, double lo,
                 double hi, std::string& error) {
  (void)off;
  const char* v = nullptr;
  if (!value(v)) { return false; }
  const auto l = static_cast<std::uint64_t>(lo);
  const auto h = static_cast<std::uint64_t>(hi);
  std::uint64_t n = 0;
  if (!parse_uint(v, h, n) || n < l) {
    error = "bad value for " + a + ": '" + v + "' (expected an integer in [" + std::to_string(l) + ", " +
            std::to_string(h) + "])";
    return false;
  }
  out = static_cast<std::uint32_t>(n);
  return true;
}
template <class Value>
bool parse_field(const std::string&, bool off, Value&, std::optional<bool>& out, Range, double, double, std::string&) {
  out = !off;
  return true;
}
template <class Value, class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
bool parse_field(const std::string& a, bool, Value& value, std::optional<E>& out, Range, double, double,
                 std::string& error) {
  const char* v = nullptr;
  if (!value(v)) { return false; }
  E e{};
  if (!parse_choice(v, e)) {
    error = "unknown value for " + a + ": '" + v + "' (expected " + choice_names(e) + ")";
    return false;
  }
  out = e;
  return true;
}

/// The rows of iwpgpe/pgpe_schema.h as host-sim's flags, their ranges read
/// with host-sim's learners' Scalar (double) and capacity.
struct LearnerFlags {
  using L = iwpgpe::PgpeLearner<double, 1, Limits::kRolloutCapacity, 16>;
  static constexpr double Capacity = static_cast<double>(Limits::kRolloutCapacity);
  static constexpr double kStddevFloor = L::kStddevFloor;
  static constexpr double kStddevCeiling = L::kStddevCeiling;
  static constexpr double kMaxLogStddevStep = L::kMaxLogStddevStep;
  static constexpr double kRealMax = L::kRealMax;
  static constexpr double kMaxInnerSteps = L::kMaxInnerSteps;
  static constexpr double kMaxBacktracks = L::kMaxBacktracks;

  /// 1: `a` was a learner flag and its value is stored; 0: it was, with a bad
  /// value (`error` says why); -1: not a learner flag.
  template <class Value>
  static int parse(const std::string& a, Value& value, Options& o, std::string& error, std::string& pgpe_only,
                   std::string& iw_only) {
    const auto note = [&](Scope scope) {
      std::string& list = scope == Scope::kIW ? iw_only : pgpe_only;
      if (scope != Scope::kALL && list.empty()) { list = a; }
    };
#define HOST_SIM_PARSE_(name, kind, def, range, lo, hi, slot, flag, flag_off, scope, help)                      \
  if (is_flag(a, flag) || is_flag(a, flag_off)) {                                                              \
    note(Scope::k##scope);                                                                                     \
    return parse_field(a, is_flag(a, flag_off), value, o.name, Range::k##range, static_cast<double>(lo),     \
                       static_cast<double>(hi), error) ? 1 : 0;                                                \
  }
    IWPGPE_PGPE_TABLE(HOST_SIM_PARSE_)
#undef HOST_SIM_PARSE_
    return -1;
  }

  /// The --help lines of the learner options, one per row with a flag.
  static std::string usage() {
    std::string out;
    Scope last = Scope::kALL;
    const auto line = [&](Scope scope, const char* flag, const char* flag_off, const std::string& arg,
                          const char* help, const std::string& range) {
      if (flag == nullptr) { return; }
      if (scope == Scope::kNATURAL && last != Scope::kNATURAL) { out += "  natural step only:\n"; }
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
  static bool is_flag(const std::string& a, const char* flag) {
    return flag != nullptr && a.size() > 2 && a.compare(0, 2, "--") == 0 && a.compare(2, std::string::npos, flag) == 0;
  }
  static std::string arg_of(const std::optional<double>&) { return " x"; }
  static std::string arg_of(const std::optional<std::uint32_t>&) { return " n"; }
  static std::string arg_of(const std::optional<bool>&) { return ""; }
  template <class E>
  static std::string arg_of(const std::optional<E>&) { return std::string(" ") + choice_names(E{}); }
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

}  // namespace

bool parse_options(int argc, char** argv, Options& o, std::string& error) {
  std::string preset;
  // Options only some learners understand; checked against --learner below.
  std::string iw_only;   // reuse: IW-PGPE learners only
  std::string pgpe_only; // PGPE family only (not REINFORCE)
  bool updates_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](const char*& out) {
      if (i + 1 >= argc) {
        error = "missing value for " + a;
        return false;
      }
      out = argv[++i];
      return true;
    };
    // A real in [lo, hi] (lo excluded when open_lo).
    const auto real = [&](std::optional<double>& out, double lo, bool open_lo, double hi) {
      const char* v = nullptr;
      if (!value(v)) { return false; }
      double d = 0;
      if (!parse_real(v, d)) {
        error = "bad number for " + a + ": '" + v + "' (expected one finite number)";
        return false;
      }
      if ((open_lo ? !(d > lo) : !(d >= lo)) || !(d <= hi)) {
        char range[96];
        std::snprintf(range, sizeof range, "%s%g, %g]", open_lo ? "(" : "[", lo, hi);
        error = a + " " + v + " is out of range " + range;
        return false;
      }
      out = d;
      return true;
    };
    const auto integer = [&](std::uint64_t& out, std::uint64_t lo, std::uint64_t hi) {
      const char* v = nullptr;
      if (!value(v)) { return false; }
      std::uint64_t n = 0;
      if (!parse_uint(v, hi, n) || n < lo) {
        error = "bad value for " + a + ": '" + v + "' (expected an integer in [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "])";
        return false;
      }
      out = n;
      return true;
    };
    const auto count32 = [&](std::optional<std::uint32_t>& out, std::uint32_t lo, std::uint32_t hi) {
      std::uint64_t n = 0;
      if (!integer(n, lo, hi)) { return false; }
      out = static_cast<std::uint32_t>(n);
      return true;
    };
    const auto text = [&](std::string& out) {
      const char* v = nullptr;
      if (!value(v)) { return false; }
      out = v;
      return true;
    };
    const auto note = [&](std::string& list) {
      if (list.empty()) { list = a; }
    };
    bool ok = true;
    const int learner_flag = LearnerFlags::parse(a, value, o, error, pgpe_only, iw_only);
    if (learner_flag >= 0) {
      if (learner_flag == 0) { return false; }
      continue;
    }
    if (a == "--task") { ok = text(o.task); }
    else if (a == "--learner") { ok = text(o.learner); }
    else if (a == "--preset") { ok = text(preset); note(pgpe_only); }
    else if (a == "--seed") { ok = integer(o.seed, 0, UINT64_MAX); }
    else if (a == "--updates") {
      std::optional<std::uint32_t> u;
      ok = count32(u, 0, Limits::kMaxUpdates);
      if (ok) { o.updates = *u; }
      if (ok && o.trials) { error = "--trials and --updates exclude each other"; ok = false; }
      updates_given = true;
    }
    else if (a == "--trials") {
      ok = count32(o.trials, 0, Limits::kMaxUpdates);
      if (ok && updates_given) { error = "--trials and --updates exclude each other"; ok = false; }
    }
    else if (a == "--print-initial-stddev") { o.print_initial_stddev = true; note(pgpe_only); }
    else if (a == "--csv") { ok = text(o.csv); }
    else if (a == "--no-csv") { o.csv.clear(); }
    else if (a == "--trace") {
      ok = text(o.trace);
      if (ok && o.trace.empty()) { error = "--trace needs a file name"; ok = false; }
    }
    else if (a == "--quiet") { o.quiet = true; }
    else if (a == "--evaluate") { o.evaluate = true; }
    else if (a == "--reach-policy") { ok = real(o.reach_policy_gain, 0, true, Limits::kMaxReachGain); }
    else if (a == "--print-config") { o.print_config = true; }
    else if (a == "--bench") { o.bench = true; }
    else if (a == "--checkpoint") {
      ok = text(o.checkpoint);
      if (ok && o.checkpoint.empty()) { error = "--checkpoint needs a file name"; ok = false; }
    }
    else if (a == "--checkpoint-every") {
      std::string every;
      ok = text(every);
      if (ok && every != "trial" && every != "update") {
        error = "unknown --checkpoint-every '" + every + "' (expected trial|update)";
        ok = false;
      }
      o.checkpoint_every_update = every == "update";
    }
    else if (a == "--resume") { o.resume = true; }
    else if (a == "--fault-rate") {
      std::optional<double> r;
      ok = real(r, 0, false, 10);
      if (ok) { o.fault_rate = *r; }
    }
    else if (a == "--fault-seed") { ok = integer(o.fault_seed, 0, UINT64_MAX); }
    else if (a == "--help" || a == "-h") { o.help = true; }
    else {
      error = "unknown option " + a;
      return false;
    }
    if (!ok) { return false; }
  }
  if (o.help) { return true; }
  if (o.task != "reaching" && o.task != "cart-pole") {
    error = "unknown task '" + o.task + "' (expected reaching|cart-pole)";
    return false;
  }
  if (o.learner != "iwpgpe" && o.learner != "pgpe" && o.learner != "iwpgpe-paper" &&
      o.learner != "iwpgpe-adaptive" && o.learner != "reinforce") {
    error = "unknown learner '" + o.learner + "' (expected iwpgpe|pgpe|iwpgpe-paper|iwpgpe-adaptive|reinforce)";
    return false;
  }
  if (!preset.empty() && preset != "paper") {
    error = "unknown preset '" + preset + "' (expected paper)";
    return false;
  }
  o.paper_preset = preset == "paper" || o.learner == "iwpgpe-paper";
  if (o.learner == "reinforce") {
    if (!pgpe_only.empty() || !iw_only.empty()) {
      error = (pgpe_only.empty() ? iw_only : pgpe_only) + " does not apply to --learner reinforce";
      return false;
    }
    if (o.step_rule && *o.step_rule == iwpgpe::StepRule::kNatural) {
      error = "--step-rule natural does not apply to --learner reinforce (normalized|fixed)";
      return false;
    }
  }
  if (o.learner == "pgpe" && !iw_only.empty()) {
    error = iw_only + " does not apply to --learner pgpe (on-policy: no reuse)";
    return false;
  }
  if (o.learner == "iwpgpe-adaptive" && o.window) {
    error = "--window conflicts with --learner iwpgpe-adaptive (which is --window adaptive)";
    return false;
  }
  if (o.reach_policy_gain && o.task != "reaching") {
    error = "--reach-policy is for --task reaching";
    return false;
  }
  if (o.evaluate && !o.trace.empty()) {
    error = "--trace records the final mean-policy trial of a learning run, not --evaluate";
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

}  // namespace host_sim
