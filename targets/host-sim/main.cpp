// iwpgpe-host-sim — learns the paper's reaching and Wii cart-pole swing-up
// tasks on the sim plants, every tick going through the same lib tick
// controller (iwpgpe::control::TickController) the robot runs.
//
//   iwpgpe-host-sim --task reaching --learner iwpgpe --seed 3 --updates 100 --csv run.csv
//   iwpgpe-host-sim --task cart-pole --evaluate < thetas.txt
//
// The learner configuration is the library's default (PgpeLearner::
// default_config(); --preset paper: PgpeConfig::paper()) with only the
// options given on the command line overridden. T = 1 s at 1 kHz, γ = 0.999,
// the paper's rewards (lib/include/iwpgpe/tasks/). No per-tick I/O except
// --trace of the final mean-policy trial.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_sim/fault_injector.hpp"
#include "iwpgpe_sim/simulated_loop.hpp"
#include "learner_rows.hpp"
#include "options.hpp"
#include "csv_rows.hpp"
#include "resume.hpp"
#include "reference_returns.hpp"
#include "episode_runner.hpp"

namespace {

using iwpgpe::Status;
using iwpgpe::control::Phase;
using iwpgpe::control::RolloutMode;
using Clock = std::chrono::steady_clock;
using host_sim::CartPoleEnv;
using host_sim::kMaxTicksPerTrial;
using host_sim::PhaseTiming;
using host_sim::ReachingEnv;
using host_sim::Runner;

// ---- learner set-up -------------------------------------------------------
// The configuration starts from the library's own default (or the paper
// preset) and each option the user gave overrides one field; nothing else.

const char* name(iwpgpe::Estimator e) { return e == iwpgpe::Estimator::kOnPolicy ? "on-policy" : "importance-weighted"; }
const char* name(iwpgpe::Weighting w) {
  switch (w) {
    case iwpgpe::Weighting::kPlain: return "plain";
    case iwpgpe::Weighting::kSelfNormalized: return "self-normalized";
    case iwpgpe::Weighting::kTruncated: return "truncated";
    case iwpgpe::Weighting::kBalanceHeuristic: return "balance";
  }
  return "?";
}
const char* name(iwpgpe::Baseline b) {
  switch (b) {
    case iwpgpe::Baseline::kOptimal: return "optimal";
    case iwpgpe::Baseline::kZero: return "zero";
    case iwpgpe::Baseline::kMean: return "mean";
  }
  return "?";
}
const char* name(iwpgpe::StepRule r) {
  switch (r) {
    case iwpgpe::StepRule::kFixed: return "fixed";
    case iwpgpe::StepRule::kNormalized: return "normalized";
    case iwpgpe::StepRule::kNatural: return "natural";
    case iwpgpe::StepRule::kClipUp: return "clipup";
  }
  return "?";
}
const char* name(iwpgpe::ReuseWindow w) { return w == iwpgpe::ReuseWindow::kFixed ? "fixed" : "adaptive"; }

template <class T>
const T& printable(const T& v) { return v; }
const char* printable(iwpgpe::Estimator e) { return name(e); }
const char* printable(iwpgpe::Weighting e) { return name(e); }
const char* printable(iwpgpe::Baseline e) { return name(e); }
const char* printable(iwpgpe::StepRule e) { return name(e); }
const char* printable(iwpgpe::ReuseWindow e) { return name(e); }

/// "name value" per row of iwpgpe/pgpe_schema.h, in learner_rows.hpp's order
/// (the order before the schema).
template <typename S>
void print_config(const iwpgpe::PgpeConfig<S>& c, std::ostream& os) {
  host_sim::for_each_learner_row([&](auto row) {
    using Row = decltype(row);
    os << Row::name << " " << printable(Row::of(c)) << "\n";
  });
}
template <typename S>
void print_config(const iwpgpe::ReinforceConfig<S>& c, std::ostream& os) {
  os << "samples_per_update " << c.samples_per_update << "\nlearning_rate " << c.learning_rate
     << "\ninitial_action_stddev " << c.initial_action_stddev << "\nmin_action_stddev " << c.min_action_stddev
     << "\nmax_action_stddev " << c.max_action_stddev << "\nbaseline " << name(c.baseline) << "\nstep_rule "
     << name(c.step_rule) << "\nlearn_stddev " << c.learn_stddev << "\n";
}

template <typename T, typename U>
void override_field(T& field, const std::optional<U>& given) {
  if (given) { field = static_cast<T>(*given); }
}

/// The PGPE configuration the options describe. False (and `err`) when a
/// combination is invalid; the library's validate() has the last word.
template <class Learner>
bool build_config(const host_sim::Options& o, typename Learner::Config& c, std::string& err) {
  c = o.paper_preset ? Learner::Config::paper() : Learner::default_config();
  if (o.learner == "pgpe-clipup") { c = Learner::Config::pgpe_clipup(); }
  if (o.learner == "pgpe") { c.estimator = iwpgpe::Estimator::kOnPolicy; }
  if (o.learner == "iwpgpe-adaptive") { c.window = iwpgpe::ReuseWindow::kAdaptiveEss; }
#define HOST_SIM_OVERRIDE_(name, ...) override_field(c.name, o.name);
  IWPGPE_PGPE_TABLE(HOST_SIM_OVERRIDE_)
#undef HOST_SIM_OVERRIDE_
  if (c.estimator == iwpgpe::Estimator::kImportanceWeighted && c.reuse_window < c.samples_per_update) {
    err = "--Nprime " + std::to_string(c.reuse_window) + " is below N = " + std::to_string(c.samples_per_update) +
          (o.reuse_window ? "" : " (the default N'; give --Nprime too)") + ": N' must be at least N";
    return false;
  }
  std::string natural_only;  // the flags of the rows of scope NATURAL, the given ones first
  std::string adaptive_only;  // ... of scope ADAPTIVE (natural or clipup)
  bool natural_given = false;
  bool adaptive_given = false;
#define HOST_SIM_NATURAL_ALL(name, flag)
#define HOST_SIM_NATURAL_PGPE(name, flag)
#define HOST_SIM_NATURAL_IW(name, flag)
#define HOST_SIM_NATURAL_NATURAL(name, flag)                          \
  natural_given = natural_given || o.name.has_value();              \
  natural_only += std::string(natural_only.empty() ? "--" : ", --") + flag;
#define HOST_SIM_NATURAL_ADAPTIVE(name, flag)                         \
  adaptive_given = adaptive_given || o.name.has_value();            \
  adaptive_only += std::string(adaptive_only.empty() ? "--" : ", --") + flag;
#define HOST_SIM_NATURAL_(name, kind, def, range, lo, hi, slot, flag, flag_off, scope, help) \
  HOST_SIM_NATURAL_##scope(name, flag)
  IWPGPE_PGPE_TABLE(HOST_SIM_NATURAL_)
#undef HOST_SIM_NATURAL_
#undef HOST_SIM_NATURAL_ADAPTIVE
#undef HOST_SIM_NATURAL_NATURAL
#undef HOST_SIM_NATURAL_IW
#undef HOST_SIM_NATURAL_PGPE
#undef HOST_SIM_NATURAL_ALL
  if (c.step_rule != iwpgpe::StepRule::kNatural && natural_given) {
    err = natural_only + " need the natural step; the step rule is " + name(c.step_rule);
    return false;
  }
  if (c.step_rule != iwpgpe::StepRule::kNatural && c.step_rule != iwpgpe::StepRule::kClipUp && adaptive_given) {
    err = adaptive_only + " need the natural or the clipup step; the step rule is " + name(c.step_rule);
    return false;
  }
  if (c.symmetric_sampling && c.samples_per_update % 2U != 0U) {
    err = "--symmetric needs an even N (N = " + std::to_string(c.samples_per_update) + ")";
    return false;
  }
  if (c.min_stddev > c.initial_stddev || c.initial_stddev > c.max_stddev) {
    err = "need min-stddev <= initial-stddev <= max-stddev (" + std::to_string(c.min_stddev) + ", " +
          std::to_string(c.initial_stddev) + ", " + std::to_string(c.max_stddev) + ")";
    return false;
  }
  return true;
}

template <class Ctl, typename S, int P, std::size_t C, std::size_t G>
Status setup(Ctl& ctl, iwpgpe::PgpeLearner<S, P, C, G>& l, const host_sim::Options& o, std::uint32_t& n,
             std::string& err) {
  using L = iwpgpe::PgpeLearner<S, P, C, G>;
  typename L::Config c;
  if (!build_config<L>(o, c, err)) { return Status::kInvalidConfig; }
  n = c.samples_per_update;
  if (o.print_config) {
    std::cout << "learner " << o.learner << "\nseed " << o.seed << "\n";
    print_config(c, std::cout);
  }
  const Status s = iwpgpe::control::configure_learner(ctl, c, ctl.config(), L::Vector::Zero(), o.seed);
  if (s != Status::kOk) { err = std::string("learner configuration refused: ") + iwpgpe::status_name(s); }
  if (s == Status::kOk && o.print_initial_stddev) {
    std::cout.precision(17);
    for (int i = 0; i < P; ++i) { std::cout << (i ? " " : "") << l.stddev()[i]; }
    std::cout << "\n";
  }
  return s;
}

template <class Ctl, typename S, int F, int A, std::size_t B>
Status setup(Ctl&, iwpgpe::ReinforceLearner<S, F, A, B>& l, const host_sim::Options& o, std::uint32_t& n,
             std::string& err) {
  using L = iwpgpe::ReinforceLearner<S, F, A, B>;
  typename L::Config c{};
  override_field(c.samples_per_update, o.samples_per_update);
  override_field(c.learning_rate, o.learning_rate);
  override_field(c.initial_action_stddev, o.initial_stddev);
  override_field(c.min_action_stddev, o.min_stddev);
  override_field(c.max_action_stddev, o.max_stddev);
  override_field(c.learn_stddev, o.learn_stddev);
  override_field(c.baseline, o.baseline);
  override_field(c.step_rule, o.step_rule);
  if (c.min_action_stddev > c.initial_action_stddev || c.initial_action_stddev > c.max_action_stddev) {
    err = "need min-stddev <= initial-stddev <= max-stddev (" + std::to_string(c.min_action_stddev) + ", " +
          std::to_string(c.initial_action_stddev) + ", " + std::to_string(c.max_action_stddev) + ")";
    return Status::kInvalidConfig;
  }
  n = c.samples_per_update;
  if (o.print_config) {
    std::cout << "learner " << o.learner << "\nseed " << o.seed << "\n";
    print_config(c, std::cout);
  }
  const Status s = l.configure(c, L::Vector::Zero(), o.seed);
  if (s != Status::kOk) { err = std::string("learner configuration refused: ") + iwpgpe::status_name(s); }
  return s;
}


/// Splits one --evaluate line into exactly P finite numbers, |θ_i| ≤
/// Limits::kMaxAbsTheta. Returns false with a message otherwise.
template <int P>
bool parse_theta_line(const std::string& line, Eigen::Matrix<double, P, 1>& theta, bool& blank, std::string& err) {
  std::string tok;
  int n = 0;
  blank = true;
  const auto flush = [&]() {
    if (tok.empty()) { return true; }
    blank = false;
    double v = 0;
    if (!host_sim::parse_real(tok.c_str(), v)) {
      err = "'" + tok + "' is not a finite number";
      return false;
    }
    if (n >= P) {
      err = "more than " + std::to_string(P) + " numbers";
      return false;
    }
    if (!(std::fabs(v) <= host_sim::Limits::kMaxAbsTheta)) {
      err = "'" + tok + "' exceeds |theta| <= 1e6";
      return false;
    }
    theta[n++] = v;
    tok.clear();
    return true;
  };
  for (const char ch : line) {
    if (ch == ' ' || ch == '\t' || ch == '\r' || ch == ',') {
      if (!flush()) { return false; }
    } else {
      tok.push_back(ch);
    }
  }
  if (!flush()) { return false; }
  if (blank) { return true; }
  if (n != P) {
    err = "expected " + std::to_string(P) + " numbers, got " + std::to_string(n);
    return false;
  }
  return true;
}

/// The hand-made exact-reach policy for the reaching task:
/// ψ̇^des = −k(ψ − ψ*) with ψ* from damped least-squares inverse kinematics
/// of the hand onto p_T within the controller's position limits.
int print_reach_policy(double gain) {
  using Task = iwpgpe::tasks::ReachingTask<double>;
  using JV = Eigen::Matrix<double, 5, 1>;
  iwpgpe::sim::ArmPlant<double> plant;
  using Config = iwpgpe::control::ControllerConfig<double, 5>;
  const Config limits = iwpgpe::control::arm_controller_config(Config{}, plant.params());
  const JV lo = limits.position_min_rad;
  const JV hi = limits.position_max_rad;
  JV q = Task::start_posture_rad();
  for (int it = 0; it < 500; ++it) {
    (void)plant.reset(q, JV::Zero());
    const Eigen::Vector3d e = Task::target_m() - plant.hand_position_m();
    iwpgpe::sim::ArmPlant<double>::HandJacobian j;
    plant.hand_jacobian(j);
    const Eigen::Matrix<double, 3, 5> jp = j.topRows<3>();
    const Eigen::Matrix3d m = jp * jp.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    q += jp.transpose() * m.ldlt().solve(e);
    q = q.cwiseMax(lo).cwiseMin(hi);
  }
  (void)plant.reset(q, JV::Zero());
  const double dist = (plant.hand_position_m() - Task::target_m()).norm();
  constexpr int F = Task::kFeatures;
  Eigen::Matrix<double, Task::kParams, 1> theta = Eigen::Matrix<double, Task::kParams, 1>::Zero();
  for (int a = 0; a < 5; ++a) {
    theta[a * F + a] = -gain;             // Θ(ψ_a, a)
    theta[a * F + (F - 1)] = gain * q[a];  // Θ(1, a)
  }
  std::fprintf(stderr, "reach policy: k = %g /s, psi* = [%.6f %.6f %.6f %.6f %.6f] rad, IK hand distance %.3g m\n",
               gain, q[0], q[1], q[2], q[3], q[4], dist);
  std::cout.precision(17);
  for (int i = 0; i < Task::kParams; ++i) { std::cout << (i ? " " : "") << theta[i]; }
  std::cout << "\n";
  return 0;
}

/// Median τ per feature group (positions, velocities, bias); NaN for REINFORCE.
template <class Binding, typename S, int P, std::size_t C, std::size_t G>
std::array<double, 3> group_medians_of(const iwpgpe::PgpeLearner<S, P, C, G>& l) {
  const auto m = iwpgpe::control::median_stddev_by_group<Binding>(l.stddev());
  return {m[0], m[1], m[2]};
}
template <class Binding, class L>
std::array<double, 3> group_medians_of(const L&) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan, nan};
}

/// The runner's controller and learner configured from `o` (setup() also
/// prints what --print-config / --print-initial-stddev ask for). False when
/// either is refused, the message on stderr. n_per_update: N, the learning
/// trials per update.
template <class R>
bool configure(R& runner, const host_sim::Options& o, std::uint32_t& n_per_update) {
  if (runner.config_status() != Status::kOk) {
    std::cerr << "controller configuration refused: " << iwpgpe::status_name(runner.config_status()) << "\n";
    return false;
  }
  std::string err;
  if (setup(runner.controller(), runner.controller().learner(), o, n_per_update, err) != Status::kOk) {
    std::cerr << "iwpgpe-host-sim: " << err << "\n";
    return false;
  }
  return true;
}

/// --evaluate: one trial per θ line of stdin, "return metric" per line on
/// stdout (flushed: one process serves a stream). Blank lines are skipped.
/// 0 at the end of the input; 2 at the first bad line or failed trial.
template <class R>
int evaluate_lines(R& runner) {
  constexpr int P = R::Ctl::kParams;
  std::string line;
  std::string err;
  std::cout.precision(10);
  std::uint64_t line_no = 0;
  while (std::getline(std::cin, line)) {
    ++line_no;
    typename R::Ctl::Parameters theta;
    bool blank = true;
    if (!parse_theta_line<P>(line, theta, blank, err)) {
      std::cerr << "iwpgpe-host-sim --evaluate: line " << line_no << ": " << err << " (expected " << P
                << " finite numbers per line)\n";
      return 2;
    }
    if (blank) { continue; }
    const auto t = runner.evaluate(theta);
    if (!t.completed || !std::isfinite(t.return_value) || !std::isfinite(t.metric)) {
      std::cerr << "iwpgpe-host-sim --evaluate: line " << line_no << ": the trial "
                << (t.completed ? "gave a non-finite return or metric" : "did not complete (rollout faulted)")
                << "; rejected\n";
      return 2;
    }
    std::cout << t.return_value << " " << t.metric << std::endl;  // flushed: one process serves a stream
  }
  return 0;
}

/// --bench: mean and worst host cost of the controller's tick per phase.
template <class R>
void report_tick_cost(const R& runner) {
  std::fprintf(stderr, "tick cost by phase (host, this build): phase ticks mean_ns max_ns\n");
  for (int p = 0; p < iwpgpe::control::kPhaseCount; ++p) {
    const PhaseTiming& t = runner.timing()[p];
    if (t.ticks == 0) { continue; }
    std::fprintf(stderr, "  %-8s %10llu %10.1f %10.1f\n", iwpgpe::control::phase_name(static_cast<Phase>(p)),
                 static_cast<unsigned long long>(t.ticks), t.total_ns / static_cast<double>(t.ticks), t.max_ns);
  }
}

/// One learning run: updates 1 .. `updates` of the runner's learner, row k
/// of the CSV after update k (row 0: the initial mean policy), a checkpoint
/// after every recorded trial or update, resumable from one. What the steps
/// share: the options, the runner, the progress the checkpoint records, the
/// output streams and the last error message (one string for all steps, as
/// the checkpoint's message reads it).
template <class Env, class Learner>
class LearningRun {
 public:
  using R = Runner<Env, Learner>;
  using Trial = typename R::Trial;

  LearningRun(const host_sim::Options& o, R& runner, std::uint32_t n_per_update, std::uint32_t updates)
      : o_(o),
        runner_(runner),
        ctl_(runner.controller()),
        n_per_update_(n_per_update),
        updates_(updates),
        fp_(host_sim::fingerprint(o)),
        record_blob_(iwpgpe::port::run_record_bytes(Learner::kCheckpointBytes)) {
    prog_.task = host_sim::task_id(o);
    prog_.fingerprint = fp_;
  }

  /// --resume: the learner and the progress from --checkpoint FILE if it
  /// exists (a fresh start if not). False (message on stderr): unreadable,
  /// another run's or refused by the learner.
  bool resume() {
    if (!o_.resume) { return true; }
    std::vector<std::uint8_t> record;
    const int got = host_sim::load_record(o_.checkpoint, record, err_);
    if (got < 0) {
      std::cerr << "iwpgpe-host-sim: --resume: " << err_ << "\n";
      return false;
    }
    if (got == 0) { return true; }
    const std::uint8_t* learner = nullptr;
    std::size_t learner_size = 0;
    const auto rs = iwpgpe::port::decode_run_record(record.data(), record.size(), host_sim::task_id(o_), fp_,
                                                    &prog_, &learner, &learner_size);
    if (rs != iwpgpe::port::RunRecordStatus::kOk) {
      std::cerr << "iwpgpe-host-sim: --resume: " << o_.checkpoint << ": " << host_sim::refusal_message(rs) << "\n";
      return false;
    }
    const Status s = ctl_.restore_learner(learner, learner_size);
    if (s != Status::kOk) {
      std::cerr << "iwpgpe-host-sim: --resume: the checkpoint's learner was refused: " << iwpgpe::status_name(s)
                << (s == Status::kVersionMismatch ? " (a learner checkpoint of another format version, e.g. an older "
                                                    "library's: this build cannot resume it)"
                                                  : "")
                << "\n";
      return false;
    }
    runner_.restore_counts(prog_.attempts, prog_.faults);
    if (!o_.quiet) { std::fprintf(stderr, "resumed: rows %u trials %u\n", prog_.rows, prog_.trials); }
    // Its last row written (the checkpoint after it): learn() has nothing to do.
    if (prog_.rows > updates_) {
      std::fprintf(stderr, "iwpgpe-host-sim: --resume: update %u was already reached: nothing left to run\n", updates_);
    }
    return true;
  }

  /// Opens the CSV (stdout, a file cut back to the rows the checkpoint
  /// counts, or none) and the trace file; writes the CSV header on a fresh
  /// start. False (message on stderr) when a file cannot be written.
  bool open_outputs() {
    if (o_.csv == "-") {
      csv_ = &std::cout;
    } else if (!o_.csv.empty()) {
      if (prog_.rows > 0 && !iwpgpe_targets::truncate_csv(o_.csv, prog_.rows, err_)) {
        std::cerr << "iwpgpe-host-sim: --resume: " << err_ << "\n";
        return false;
      }
      file_.open(o_.csv, prog_.rows > 0 ? std::ios::app : std::ios::trunc);
      if (!file_) {
        std::cerr << "iwpgpe-host-sim: cannot write " << o_.csv << "\n";
        return false;
      }
      csv_ = &file_;
    }
    if (!o_.trace.empty()) {
      trace_.open(o_.trace);
      if (!trace_) {
        std::cerr << "iwpgpe-host-sim: cannot write " << o_.trace << "\n";
        return false;
      }
      trace_.precision(9);
    }
    if (csv_ != nullptr) { csv_->precision(8); }
    if (csv_ != nullptr && prog_.rows == 0) { write_header(); }
    return true;
  }

  /// Row 0 (on a fresh start), then every update still to run, each row
  /// followed by a checkpoint. False (message on stderr): a trial or an
  /// update that did not come, or a checkpoint that failed.
  bool learn() {
    start_ = Clock::now();
    if (prog_.rows == 0) {
      Trial eval;
      if (!evaluate_mean(0, eval)) { return false; }
      write_row(0, std::numeric_limits<double>::quiet_NaN(), eval);
      prog_.rows = 1;
      if (!checkpoint_now()) { return false; }
    }
    for (std::uint32_t k = prog_.rows; k <= updates_; ++k) {
      if (!update_and_record(k)) { return false; }
    }
    if (csv_ != nullptr) { csv_->flush(); }
    if (trace_.is_open()) { trace_.flush(); }
    return true;
  }

  /// The one summary line (stderr, also under --quiet): the final
  /// mean-policy return as a fraction of the task's reference return R*
  /// (results/reference_returns.csv), the task metric, trials, updates, the
  /// learning time, and where the curve and its plot went. With --plot FILE
  /// the plot is drawn first (gnuplot; a missing gnuplot is said, not fatal).
  void summary() const {
    if (!have_eval_) { return; }
    std::string plotted;
    if (!o_.plot.empty()) { plotted = plot(); }
    char metric[96];
    Env::describe_metric(last_eval_.metric, metric, sizeof metric);
    const double r = last_eval_.return_value;
    std::string where;
    if (o_.csv == "-") {
      where = "curve on stdout";
    } else if (!o_.csv.empty()) {
      where = "curve " + o_.csv;
    }
    if (!plotted.empty()) { where += (where.empty() ? "" : ", ") + plotted; }
    std::fprintf(stderr, "%s: after %u trials (%u updates) the mean policy returns %.1f = %.1f %% of R* %.1f, %s; %.1f s%s%s\n",
                 Env::kTaskName, prog_.trials, prog_.rows > 0 ? prog_.rows - 1U : 0U, r,
                 100.0 * r / Env::kReferenceReturn, Env::kReferenceReturn, metric, elapsed_s(),
                 where.empty() ? "" : "; ", where.c_str());
  }

  /// The end-of-run summary on stderr: injected and re-armed faults, the
  /// tick cost under --bench.
  void report() const {
    if (o_.fault_rate > 0 && !o_.quiet) {
      std::fprintf(stderr, "faults injected in this process: %llu\n",
                   static_cast<unsigned long long>(runner_.injected_faults()));
    }
    if (runner_.faults() > 0 && !o_.quiet) {
      std::fprintf(stderr, "faults (re-armed): %llu\n", static_cast<unsigned long long>(runner_.faults()));
    }
    if (o_.bench) { report_tick_cost(runner_); }
  }

 private:
  /// Update k: learning trials until the learner updates (a checkpoint after
  /// each recorded one unless --checkpoint-every update), then the mean
  /// policy's trial, row k and the checkpoint.
  bool update_and_record(std::uint32_t k) {
    const auto after_trial = [this]() {
      if (!o_.checkpoint_every_update && !checkpoint_now()) { std::exit(2); }
    };
    const std::uint64_t t0 = runner_.ticks();
    if (!runner_.run_until_update(n_per_update_, prog_, after_trial)) {
      if (csv_ != nullptr) { csv_->flush(); }
      std::fprintf(stderr,
                   "iwpgpe-host-sim: no update %u after %llu ticks (%u learning trials so far, %llu faults): the "
                   "configuration keeps the rollouts from completing; giving up\n",
                   k, static_cast<unsigned long long>(runner_.ticks() - t0), prog_.trials,
                   static_cast<unsigned long long>(runner_.faults()));
      return false;
    }
    const double mean_new = prog_.batch_trials > 0 ? prog_.batch_return_sum / prog_.batch_trials
                                                   : std::numeric_limits<double>::quiet_NaN();
    if (k % o_.eval_every == 0U || k == updates_) {  // --eval-every: the rows in between are left out
      Trial eval;
      if (!evaluate_mean(k, eval)) { return false; }
      write_row(k, mean_new, eval);
    }
    prog_.rows = k + 1U;
    prog_.batch_trials = 0;
    prog_.batch_return_sum = 0;
    return checkpoint_now();
  }

  /// The mean policy's trial after update k into `t` (traced after the last
  /// update under --trace). False (message on stderr) if it did not complete.
  bool evaluate_mean(std::uint32_t k, Trial& t) {
    if (k == updates_ && trace_.is_open()) {
      trace_ << "tick,t_s," << Env::trace_header() << "\n";
      runner_.trace_next_trial(&trace_);
    }
    t = runner_.evaluate_mean();
    if (!t.completed) {
      std::fprintf(stderr, "iwpgpe-host-sim: the mean-policy trial after update %u did not complete in %llu ticks\n",
                   k, static_cast<unsigned long long>(kMaxTicksPerTrial));
      return false;
    }
    return true;
  }

  /// Writes the learner and the progress to --checkpoint FILE (nothing
  /// without one). False (message on stderr) if the save failed.
  bool checkpoint_now() {
    if (o_.checkpoint.empty()) { return true; }
    prog_.attempts = runner_.attempts();
    prog_.faults = runner_.faults();
    prog_.updates = prog_.rows - 1U;  // row 0 comes before every checkpoint; row k after update k
    // The learner straight into the record's body: the header goes in front, no copy.
    std::uint8_t* const body = record_blob_.data() + iwpgpe::port::kRunRecordHeaderBytes;
    std::size_t written = 0;
    if (ctl_.learner().save(body, Learner::kCheckpointBytes, &written) != Status::kOk ||
        iwpgpe::port::encode_run_record_header(prog_, written, record_blob_.data(), record_blob_.size()) !=
            iwpgpe::port::RunRecordStatus::kOk ||
        !host_sim::save_record(o_.checkpoint, record_blob_.data(), iwpgpe::port::run_record_bytes(written), err_)) {
      std::cerr << "iwpgpe-host-sim: " << (err_.empty() ? "the learner's checkpoint failed" : err_) << "\n";
      return false;
    }
    if (!o_.quiet) { std::fprintf(stderr, "checkpoint: rows %u trials %u\n", prog_.rows, prog_.trials); }
    return true;
  }

  void write_header() {
    *csv_ << "update,trials,mean_return_new,mean_policy_return,eta_norm,mean_tau,ess,window,update_status,"
          << Env::kMetricName << ",kl_divergence,renyi2_divergence,step_shrink,return_spread,step_z_norm,"
          << "step_cosine,inner_steps,final_ess,rate_factor,path_length,median_tau_position,median_tau_velocity,"
          << "median_tau_bias,elapsed_s\n";
  }

  /// Row k of the CSV (update k's statistics; zeros / "none" for row 0) and
  /// the progress line on stderr.
  void write_row(std::uint32_t k, double mean_new, const Trial& eval) {
    const auto& u = ctl_.last_update();
    if (csv_ != nullptr) {
      *csv_ << k << "," << prog_.trials << "," << mean_new << "," << eval.return_value << ","
            << ctl_.adapter().mean().norm() << "," << ctl_.adapter().mean_exploration() << ","
            << (k > 0 ? u.effective_sample_size : 0.0) << "," << (k > 0 ? u.window : 0U) << ","
            << (k > 0 ? iwpgpe::status_name(u.status) : "none") << "," << eval.metric << ","
            << (k > 0 ? u.kl_divergence : 0.0) << "," << (k > 0 ? u.renyi2_divergence : 0.0) << ","
            << (k > 0 ? u.step_shrink : 0.0) << "," << (k > 0 ? u.return_stddev : 0.0) << ","
            << (k > 0 ? u.step_z_norm : 0.0) << "," << (k > 0 ? u.step_cosine : 0.0) << ","
            << (k > 0 ? u.inner_steps : 0U) << "," << (k > 0 ? u.final_ess : 0.0) << ","
            << (k > 0 ? u.rate_factor : 0.0) << "," << (k > 0 ? u.path_length : 0.0) << ",";
      const auto med = group_medians_of<typename Env::Binding>(ctl_.learner());
      *csv_ << med[0] << "," << med[1] << "," << med[2] << "," << elapsed_s() << "\n";
      // On disk before the checkpoint that counts it (a resume cuts rows
      // the checkpoint does not count, never needs one it lacks).
      if (!o_.checkpoint.empty()) { csv_->flush(); }
    }
    last_eval_ = eval;
    have_eval_ = true;
    if (!o_.quiet) {
      std::fprintf(stderr, "update %u/%u  trials %u  mean return %.4f  mean-policy return %.4f  %s %.4f  %.1f s\n", k,
                   updates_, prog_.trials, mean_new, eval.return_value, Env::kMetricName, eval.metric, elapsed_s());
    }
  }

  /// Wall-clock time since learn() began, s.
  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  /// --plot FILE: the learning curve of --csv FILE drawn by gnuplot (the
  /// mean-policy return against trials, with R* and 90 % of it). Returns
  /// "plot FILE", or why there is none.
  std::string plot() const {
    if (o_.csv.empty() || o_.csv == "-") { return "no plot (--plot needs --csv FILE)"; }
    FILE* gp = popen("gnuplot 2>/dev/null", "w");
    if (gp == nullptr) { return "no plot (gnuplot did not start)"; }
    const auto quoted = [](const std::string& path) {
      std::string q = "'";
      for (const char c : path) { q += c == '\'' ? std::string("''") : std::string(1, c); }
      return q + "'";
    };
    std::fprintf(gp,
                 "set terminal pngcairo size 900,520 font ',11'\nset output %s\nset datafile separator ','\n"
                 "set title '%s: mean-policy return, %s'\nset xlabel 'trials (learning rollouts)'\n"
                 "set ylabel 'return of the mean policy'\nset yrange [0:%g]\nset key bottom right\nset grid\n"
                 "plot %s using 2:4 every ::1 with lines lw 2 lc rgb '#c0392b' title 'iwpgpe-host-sim', "
                 "%g with lines dt 2 lc rgb 'gray30' title 'R* (best known)', "
                 "%g with lines dt 3 lc rgb 'gray50' title '90 %% of R*'\n",
                 quoted(o_.plot).c_str(), Env::kTaskName, o_.learner.c_str(), 1.05 * Env::kReferenceReturn,
                 quoted(o_.csv).c_str(), Env::kReferenceReturn, 0.9 * Env::kReferenceReturn);
    const int rc = pclose(gp);
    if (rc != 0) { return "no plot (gnuplot failed or is not installed: apt-get install gnuplot-nox)"; }
    return "plot " + o_.plot;
  }

  const host_sim::Options& o_;
  R& runner_;
  typename R::Ctl& ctl_;
  const std::uint32_t n_per_update_;
  const std::uint32_t updates_;
  const std::uint64_t fp_;  ///< the options' fingerprint: a checkpoint resumes only the same run
  host_sim::Progress prog_;
  std::string err_;
  std::vector<std::uint8_t> record_blob_;  ///< the checkpoint file's run record (header + learner)
  std::ofstream file_;
  std::ostream* csv_ = nullptr;  ///< &std::cout, &file_ or none
  std::ofstream trace_;
  Clock::time_point start_{};
  Trial last_eval_{};        ///< the last mean-policy trial written (the summary's)
  bool have_eval_ = false;
};

/// --trials T: the updates it buys, T / N (N = n_per_update, the learning
/// trials per update). False, with a message, for 0 < T < N, which would buy
/// no update at all (T = 0 asks for none, as --updates 0). A T that is not a
/// multiple of N runs T / N updates, T − T mod N trials, and says so on
/// stderr (unless quiet).
inline bool trial_budget_updates(std::uint32_t trials, std::uint32_t n_per_update, bool quiet,
                                 std::uint32_t& updates) {
  if (trials > 0U && trials < n_per_update) {
    std::cerr << "iwpgpe-host-sim: --trials " << trials << " is below N = " << n_per_update
              << " (the learning trials per update): it buys no update; give --trials " << n_per_update
              << " or more (a multiple of N), or --updates K\n";
    return false;
  }
  updates = trials / n_per_update;
  if (!quiet && trials % n_per_update != 0U) {
    std::cerr << "iwpgpe-host-sim: --trials " << trials << " with N = " << n_per_update << ": " << updates
              << " updates, " << updates * n_per_update << " learning trials (the last " << trials % n_per_update
              << " buy no update and are not run)\n";
  }
  return true;
}

/// One invocation: configure, then --print-config / --print-initial-stddev
/// (done), --evaluate, or a learning run.
template <class Env, class Learner>
int run(const host_sim::Options& o) {
  using R = Runner<Env, Learner>;
  auto runner = std::make_unique<R>(o.bench);
  std::uint32_t n_per_update = 0;
  if (!configure(*runner, o, n_per_update)) { return 2; }
  if (o.print_config || o.print_initial_stddev) { return 0; }
  if (o.evaluate) { return evaluate_lines(*runner); }
  std::uint32_t updates = o.updates;
  if (o.trials && !trial_budget_updates(*o.trials, n_per_update, o.quiet, updates)) { return 2; }

  runner->inject_faults(o.fault_rate, o.fault_seed);
  LearningRun<Env, Learner> learning(o, *runner, n_per_update, updates);
  if (!learning.resume() || !learning.open_outputs() || !learning.learn()) { return 2; }
  learning.summary();
  learning.report();
  return 0;
}

template <class Env, int F>
int dispatch_learner(const host_sim::Options& o) {
  constexpr int P = F * 5;
  if (o.learner == "reinforce") { return run<Env, iwpgpe::ReinforceLearner<double, F, 5, 64>>(o); }
  return run<Env, iwpgpe::PgpeLearner<double, P, 64, 16>>(o);
}

}  // namespace

int main(int argc, char** argv) {
  host_sim::Options o;
  std::string err;
  if (!host_sim::parse_options(argc, argv, o, err)) {
    std::cerr << "iwpgpe-host-sim: " << err << "\n(--help lists the options)\n";
    return 2;
  }
  if (o.help) {
    std::cout << host_sim::usage();
    return 0;
  }
  if (o.reach_policy_gain) { return print_reach_policy(*o.reach_policy_gain); }
  if (o.task == "reaching") { return dispatch_learner<ReachingEnv, 11>(o); }
  return dispatch_learner<CartPoleEnv, 15>(o);
}
