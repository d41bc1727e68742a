#include "options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace host_sim {

const char* usage() {
  return "usage: iwpgpe-host-sim [options]\n"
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
         "  --N n                            new rollouts per update, 1 .. 64\n"
         "  --Nprime n                       reused rollouts (IW-PGPE), N .. 64\n"
         "  --learning-rate e                rate of eta (all step rules), (0, 1000]\n"
         "  --initial-stddev s               tau (PGPE) / action sigma (REINFORCE), (0, 1000]\n"
         "  --min-stddev s --max-stddev s    clamps of tau / sigma, (0, 1000]\n"
         "  --step-rule natural|normalized|fixed   (REINFORCE: normalized|fixed)\n"
         "  --weighting plain|self-normalized|truncated|balance   (IW-PGPE)\n"
         "  --baseline optimal|zero|mean\n"
         "  --window fixed|adaptive          (IW-PGPE)\n"
         "  --min-ess-fraction f             adaptive window acceptance, (0, 1]\n"
         "  --truncation-factor c            truncated weights cap, 0 = sqrt(N') or [1, 1e6]\n"
         "  --symmetric | --no-symmetric     symmetric (mirrored) PGPE sampling\n"
         "  --fixed-stddev | --learn-stddev  learn the mean only / also tau\n"
         "  natural step only:\n"
         "  --stddev-learning-rate e         rate of log tau, (0, 1000]\n"
         "  --max-log-stddev-step d          bound on |d log tau_i| per update, (0, 10]\n"
         "  --max-kl-step k                  trust region per update, nats, (0, 1000]\n"
         "  --min-update-ess n               refuse updates whose window ESS is below n, [1, 64]\n"
         "  --inner-steps K                  natural steps per update on the window's surrogate, 1 .. 16\n"
         "  --inner-min-ess-fraction f       ESS an inner step must keep, fraction of the window, (0, 1]\n"
         "  --max-backtracks n               halvings of a rejected inner step, 0 .. 16\n"
         "  --ess-rate-exponent b            rates x (ESS/N)^b, [0, 2]\n"
         "  --stddev-path-rate c             rate of the step-size path, (0, 1]\n"
         "  --stddev-path-gain k             log tau += k (|path|/sqrt(P) - 1) per update, [0, 1]\n"
         "exploration (PGPE):\n"
         "  --feature-stddev | --uniform-stddev   tau0 per parameter from the feature scales / initial-stddev for all\n"
         "  --initial-stddev-position s      tau0 scale of position-feature gains, (0, 1000]\n"
         "  --initial-stddev-velocity s      tau0 scale of velocity-feature gains, (0, 1000]\n"
         "  --initial-stddev-bias s          tau0 scale of the bias, (0, 1000]\n"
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
         "Exit status: 0 done, 2 bad command line, configuration, input or a run that cannot progress.\n";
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
    const auto choice = [&](auto& out, auto parse, const char* names) {
      std::string v;
      if (!text(v)) { return false; }
      typename std::remove_reference_t<decltype(out)>::value_type e{};
      if (!parse(v, e)) {
        error = "unknown value for " + a + ": '" + v + "' (expected " + names + ")";
        return false;
      }
      out = e;
      return true;
    };
    const auto note = [&](std::string& list) {
      if (list.empty()) { list = a; }
    };
    constexpr std::uint32_t cap = Limits::kRolloutCapacity;
    bool ok = true;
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
    else if (a == "--N") { ok = count32(o.samples_per_update, 1, cap); }
    else if (a == "--Nprime") { ok = count32(o.reuse_window, 1, cap); note(iw_only); }
    else if (a == "--learning-rate") { ok = real(o.learning_rate, 0, true, Limits::kMaxRate); }
    else if (a == "--initial-stddev") { ok = real(o.initial_stddev, 0, true, Limits::kMaxStddev); }
    else if (a == "--min-stddev") { ok = real(o.min_stddev, 0, true, Limits::kMaxStddev); }
    else if (a == "--max-stddev") { ok = real(o.max_stddev, 0, true, Limits::kMaxStddev); }
    else if (a == "--weighting") { ok = choice(o.weighting, parse_weighting, weighting_names); note(iw_only); }
    else if (a == "--baseline") { ok = choice(o.baseline, parse_baseline, "optimal|zero|mean"); }
    else if (a == "--step-rule") { ok = choice(o.step_rule, parse_step_rule, "natural|normalized|fixed"); }
    else if (a == "--window") { ok = choice(o.window, parse_window, "fixed|adaptive"); note(iw_only); }
    else if (a == "--min-ess-fraction") { ok = real(o.min_ess_fraction, 0, true, 1); note(iw_only); }
    else if (a == "--truncation-factor") {
      ok = real(o.truncation_factor, 0, false, 1e6);
      if (ok && *o.truncation_factor > 0 && *o.truncation_factor < 1) {
        error = "--truncation-factor must be 0 (= sqrt(N')) or at least 1";
        ok = false;
      }
      note(iw_only);
    }
    else if (a == "--symmetric") { o.symmetric = true; note(pgpe_only); }
    else if (a == "--no-symmetric") { o.symmetric = false; note(pgpe_only); }
    else if (a == "--fixed-stddev") { o.learn_stddev = false; }
    else if (a == "--learn-stddev") { o.learn_stddev = true; }
    else if (a == "--stddev-learning-rate") { ok = real(o.stddev_learning_rate, 0, true, Limits::kMaxRate); note(pgpe_only); }
    else if (a == "--max-log-stddev-step") { ok = real(o.max_log_stddev_step, 0, true, 10); note(pgpe_only); }
    else if (a == "--max-kl-step") { ok = real(o.max_kl_step, 0, true, Limits::kMaxKl); note(pgpe_only); }
    else if (a == "--min-update-ess") { ok = real(o.min_update_ess, 1, false, cap); note(pgpe_only); }
    else if (a == "--inner-steps") { ok = count32(o.inner_steps, 1, 16); note(pgpe_only); }
    else if (a == "--inner-min-ess-fraction") { ok = real(o.inner_min_ess_fraction, 0, true, 1); note(pgpe_only); }
    else if (a == "--max-backtracks") { ok = count32(o.max_backtracks, 0, 16); note(pgpe_only); }
    else if (a == "--ess-rate-exponent") { ok = real(o.ess_rate_exponent, 0, false, 2); note(pgpe_only); }
    else if (a == "--stddev-path-rate") { ok = real(o.stddev_path_rate, 0, true, 1); note(pgpe_only); }
    else if (a == "--stddev-path-gain") { ok = real(o.stddev_path_gain, 0, false, 1); note(pgpe_only); }
    else if (a == "--feature-stddev") { o.scale_initial_stddev = true; note(pgpe_only); }
    else if (a == "--uniform-stddev") { o.scale_initial_stddev = false; note(pgpe_only); }
    else if (a == "--initial-stddev-position") { ok = real(o.initial_stddev_position, 0, true, Limits::kMaxStddev); note(pgpe_only); }
    else if (a == "--initial-stddev-velocity") { ok = real(o.initial_stddev_velocity, 0, true, Limits::kMaxStddev); note(pgpe_only); }
    else if (a == "--initial-stddev-bias") { ok = real(o.initial_stddev_bias, 0, true, Limits::kMaxStddev); note(pgpe_only); }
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
