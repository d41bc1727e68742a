// iwpgpe-host-sim — learns the paper's reaching and Wii cart-pole swing-up
// tasks on the sim plants, every tick going through the same lib tick
// controller (iwpgpe::control::TickController) the robot runs.
//
//   iwpgpe-host-sim --task reaching --learner iwpgpe --seed 3 --updates 100 --csv run.csv
//   iwpgpe-host-sim --task cart-pole --evaluate < thetas.txt
//
// Defaults are the paper's: N = 5, N' = 10, γ = 0.999, ε = 0.1, T = 1 s at
// 1 kHz, the paper's rewards (lib/include/iwpgpe/tasks/). No per-tick I/O.
#include <algorithm>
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

#include "iwpgpe/control/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_sim/wii_cart_pole_rig.hpp"
#include "options.hpp"

namespace {

using iwpgpe::Status;
using iwpgpe::control::Phase;
using iwpgpe::control::RolloutMode;
using Clock = std::chrono::steady_clock;

// ---- environments: the sim plants as the controller's input/output -------

struct ReachingEnv {
  using Binding = iwpgpe::control::ReachingBinding<double>;
  static constexpr const char* kMetricName = "final_hand_distance_m";
  iwpgpe::sim::ArmPlant<double> arm;

  const iwpgpe::sim::ArmParams<double>& arm_params() const { return arm.params(); }
  Status reset(const Eigen::Matrix<double, 5, 1>& q) { return arm.reset(q, Eigen::Matrix<double, 5, 1>::Zero()); }
  template <class Input>
  void fill(Input& in) const {
    in.position_rad = arm.position_rad();
    in.velocity_rad_s = arm.velocity_rad_s();
    in.measurement = arm.hand_position_m();
  }
  void step(const Eigen::Matrix<double, 5, 1>& tau, bool /*rollout*/) { (void)arm.step(tau); }
  // Metric of an evaluation trial: hand-to-target distance at its end.
  void metric_begin() {}
  void metric_tick() {}
  double metric_end() const { return (arm.hand_position_m() - Binding::Task::target_m()).norm(); }
};

struct CartPoleEnv {
  using Binding = iwpgpe::control::CartPoleBinding<double>;
  static constexpr const char* kMetricName = "min_abs_pole_angle_rad";
  iwpgpe::sim::WiiCartPoleRig<double> rig;
  double min_abs_theta = 0;

  const iwpgpe::sim::ArmParams<double>& arm_params() const { return rig.arm().params(); }
  Status reset(const Eigen::Matrix<double, 5, 1>& q) { return rig.reset(q); }
  template <class Input>
  void fill(Input& in) const {
    const auto& cp = rig.cart_pole();
    in.position_rad = rig.arm().position_rad();
    in.velocity_rad_s = rig.arm().velocity_rad_s();
    in.measurement << cp.cart_position_m(), cp.cart_velocity_m_s(), cp.pole_angle_rad(), cp.pole_rate_rad_s();
  }
  // The virtual cart-pole only runs during rollouts; otherwise it is held
  // hanging at rest at the rail centre, so every rollout starts there.
  void step(const Eigen::Matrix<double, 5, 1>& tau, bool rollout) {
    if (rollout) {
      (void)rig.step(tau);
    } else {
      (void)rig.arm().step(tau);
      rig.cart_pole().reset_hanging();
    }
  }
  void metric_begin() { min_abs_theta = std::numeric_limits<double>::infinity(); }
  void metric_tick() { min_abs_theta = std::min(min_abs_theta, std::fabs(rig.cart_pole().pole_angle_rad())); }
  double metric_end() const { return min_abs_theta; }
};

// ---- learner set-up -------------------------------------------------------

template <typename S, int P, std::size_t C, std::size_t G>
Status setup(iwpgpe::PgpeLearner<S, P, C, G>& l, const host_sim::Options& o, std::string& err) {
  iwpgpe::PgpeConfig<S> c;
  c.samples_per_update = o.samples_per_update;
  c.reuse_window = std::max(o.reuse_window, o.samples_per_update);
  c.learning_rate = o.learning_rate;
  c.initial_stddev = o.initial_stddev;
  c.min_stddev = o.min_stddev;
  c.max_stddev = o.max_stddev;
  c.estimator = o.learner == "pgpe" ? iwpgpe::Estimator::kOnPolicy : iwpgpe::Estimator::kImportanceWeighted;
  c.window = o.learner == "iwpgpe-adaptive" ? iwpgpe::ReuseWindow::kAdaptiveEss : iwpgpe::ReuseWindow::kFixed;
  c.min_ess_fraction = o.min_ess_fraction;
  c.truncation_factor = o.truncation_factor;
  c.symmetric_sampling = o.symmetric;
  c.learn_stddev = !o.fixed_stddev;
  if (o.weighting == "plain") { c.weighting = iwpgpe::Weighting::kPlain; }
  else if (o.weighting == "self-normalized") { c.weighting = iwpgpe::Weighting::kSelfNormalized; }
  else if (o.weighting == "truncated") { c.weighting = iwpgpe::Weighting::kTruncated; }
  else if (o.weighting == "balance") { c.weighting = iwpgpe::Weighting::kBalanceHeuristic; }
  else { err = "unknown weighting " + o.weighting; return Status::kInvalidConfig; }
  if (o.baseline == "optimal") { c.baseline = iwpgpe::Baseline::kOptimal; }
  else if (o.baseline == "zero") { c.baseline = iwpgpe::Baseline::kZero; }
  else if (o.baseline == "mean") { c.baseline = iwpgpe::Baseline::kMean; }
  else { err = "unknown baseline " + o.baseline; return Status::kInvalidConfig; }
  if (o.step_rule == "normalized") { c.step_rule = iwpgpe::StepRule::kNormalized; }
  else if (o.step_rule == "fixed") { c.step_rule = iwpgpe::StepRule::kFixed; }
  else { err = "unknown step rule " + o.step_rule; return Status::kInvalidConfig; }
  const Status s = l.configure(c, iwpgpe::PgpeLearner<S, P, C, G>::Vector::Zero(), o.seed);
  if (s != Status::kOk) { err = std::string("learner configuration refused: ") + iwpgpe::status_name(s); }
  return s;
}

template <typename S, int F, int A, std::size_t B>
Status setup(iwpgpe::ReinforceLearner<S, F, A, B>& l, const host_sim::Options& o, std::string& err) {
  iwpgpe::ReinforceConfig<S> c;
  c.samples_per_update = o.samples_per_update;
  c.learning_rate = o.learning_rate;
  c.initial_action_stddev = o.initial_stddev;
  c.min_action_stddev = o.min_stddev;
  c.max_action_stddev = o.max_stddev;
  c.learn_stddev = !o.fixed_stddev;
  if (o.baseline == "optimal") { c.baseline = iwpgpe::Baseline::kOptimal; }
  else if (o.baseline == "zero") { c.baseline = iwpgpe::Baseline::kZero; }
  else if (o.baseline == "mean") { c.baseline = iwpgpe::Baseline::kMean; }
  else { err = "unknown baseline " + o.baseline; return Status::kInvalidConfig; }
  c.step_rule = o.step_rule == "fixed" ? iwpgpe::StepRule::kFixed : iwpgpe::StepRule::kNormalized;
  const Status s = l.configure(c, iwpgpe::ReinforceLearner<S, F, A, B>::Vector::Zero(), o.seed);
  if (s != Status::kOk) { err = std::string("learner configuration refused: ") + iwpgpe::status_name(s); }
  return s;
}

// ---- the run --------------------------------------------------------------

struct PhaseTiming {
  double total_ns = 0;
  double max_ns = 0;
  std::uint64_t ticks = 0;
};

template <class Env, class Learner>
class Runner {
 public:
  using Binding = typename Env::Binding;
  using Ctl = iwpgpe::control::TickController<Binding, Learner>;

  struct Trial {
    double return_value = 0;
    double metric = 0;
  };

  explicit Runner(bool bench) : bench_(bench) {
    const auto& p = env_.arm_params();
    auto c = Ctl::default_config();
    const double margin_rad = 0.02;
    c.position_min_rad = p.position_min_rad.array() + margin_rad;
    c.position_max_rad = p.position_max_rad.array() - margin_rad;
    c.velocity_max_rad_s = 0.8 * p.velocity_max_rad_s;
    c.torque_max_Nm = p.torque_max_Nm;
    config_status_ = ctl_.configure(c);
    (void)env_.reset(c.start_posture_rad);
  }
  Status config_status() const { return config_status_; }
  Ctl& controller() { return ctl_; }

  void tick() {
    in_.sequence = sequence_++;
    in_.timestamp_s = static_cast<double>(in_.sequence) * ctl_.config().period_s;
    env_.fill(in_);
    in_.enable = enable_;
    if (bench_) {
      const auto t0 = Clock::now();
      ctl_.tick(in_, out_);
      const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
      PhaseTiming& pt = timing_[static_cast<std::size_t>(out_.phase)];
      pt.total_ns += ns;
      pt.max_ns = std::max(pt.max_ns, ns);
      ++pt.ticks;
    } else {
      ctl_.tick(in_, out_);
    }
    const bool rollout = out_.phase == Phase::kRollout;

    env_.step(out_.torque_Nm, rollout);
    if (rollout) { env_.metric_tick(); }
    // A fault other than the start-up "disabled": count it, then re-arm
    // (enable off for one tick, then on) as an operator would.
    enable_ = !(out_.phase == Phase::kFault && enable_ && out_.fault_reason != Status::kDisabled);
    if (!enable_) { ++faults_; }
  }

  /// Runs until the next rollout of any kind has been recorded (its kRecord
  /// tick). Returns its return and the task metric.
  Trial run_trial(std::uint64_t max_ticks = 100000) {
    const std::uint32_t done = ctl_.rollouts_completed();
    bool started = false;
    for (std::uint64_t i = 0; i < max_ticks; ++i) {
      tick();
      if (!started && out_.phase == Phase::kRollout) {
        started = true;
        env_.metric_begin();
        env_.metric_tick();
      }
      if (out_.phase == Phase::kRollout && out_.rollout_tick + 1U == ctl_.config().rollout_ticks) {
        metric_ = env_.metric_end();
      }
      if (out_.phase == Phase::kRecord && ctl_.rollouts_completed() > done) {
        return Trial{ctl_.last_rollout().return_value, metric_};
      }
    }
    return Trial{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  }

  /// Learning rollouts until one update ran. Returns their mean return.
  double run_until_update(std::uint32_t& trials) {
    const std::uint32_t updates = ctl_.updates();
    double sum = 0;
    std::uint32_t n = 0;
    for (std::uint64_t guard = 0; ctl_.updates() == updates && guard < 1000; ++guard) {
      const Trial t = run_trial();
      if (ctl_.last_rollout().mode == RolloutMode::kLearn && ctl_.last_rollout().record_status == Status::kOk) {
        sum += t.return_value;
        ++n;
        ++trials;
      }
      if (ctl_.phase() == Phase::kUpdate || ctl_.adapter().update_due()) { tick(); }
    }
    return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
  }

  Trial evaluate_mean() {
    ctl_.request_evaluation_of_mean();
    const Trial t = run_trial();
    ctl_.request_learning();
    return t;
  }
  Trial evaluate(const typename Ctl::Parameters& theta) {
    (void)ctl_.request_evaluation(theta);
    return run_trial();
  }

  std::uint64_t faults() const { return faults_; }
  const PhaseTiming* timing() const { return timing_; }

 private:
  Env env_;
  Ctl ctl_;
  typename Ctl::Input in_;
  typename Ctl::Output out_;
  std::uint32_t sequence_ = 0;
  bool enable_ = true;
  bool bench_ = false;
  double metric_ = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t faults_ = 0;
  Status config_status_ = Status::kOk;
  PhaseTiming timing_[5] = {};
};

template <class Env, class Learner>
int run(const host_sim::Options& o) {
  using R = Runner<Env, Learner>;
  auto runner = std::make_unique<R>(o.bench);
  if (runner->config_status() != Status::kOk) {
    std::cerr << "controller configuration refused: " << iwpgpe::status_name(runner->config_status()) << "\n";
    return 2;
  }
  std::string err;
  if (setup(runner->controller().learner(), o, err) != Status::kOk) {
    std::cerr << err << "\n";
    return 2;
  }
  constexpr int P = R::Ctl::kParams;

  if (o.evaluate) {
    std::string line;
    std::cout.precision(10);
    while (std::getline(std::cin, line)) {
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream is(line);
      typename R::Ctl::Parameters theta;
      int n = 0;
      double v = 0;
      while (n < P && is >> v) { theta[n++] = v; }
      if (n == 0 && line.find_first_not_of(" \t\r") == std::string::npos) { continue; }
      if (n != P || (is >> v) || !theta.allFinite()) {
        std::cerr << "expected " << P << " finite numbers per line\n";
        return 2;
      }
      const auto t = runner->evaluate(theta);
      std::cout << t.return_value << " " << t.metric << "\n";
    }
    return 0;
  }

  std::ofstream file;
  std::ostream* csv = nullptr;
  if (o.csv == "-") {
    csv = &std::cout;
  } else if (!o.csv.empty()) {
    file.open(o.csv);
    if (!file) {
      std::cerr << "cannot write " << o.csv << "\n";
      return 2;
    }
    csv = &file;
  }
  if (csv != nullptr) {
    csv->precision(8);
    *csv << "update,trials,mean_return_new,mean_policy_return,eta_norm,mean_tau,ess,window,update_status,"
         << Env::kMetricName << ",elapsed_s\n";
  }
  const auto start = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  std::uint32_t trials = 0;
  auto& ctl = runner->controller();
  const auto row = [&](std::uint32_t k, double mean_new, const typename R::Trial& eval) {
    const auto& u = ctl.last_update();
    if (csv != nullptr) {
      *csv << k << "," << trials << "," << mean_new << "," << eval.return_value << "," << ctl.adapter().mean().norm()
           << "," << ctl.adapter().mean_exploration() << "," << (k > 0 ? u.effective_sample_size : 0.0) << ","
           << (k > 0 ? u.window : 0U) << "," << (k > 0 ? iwpgpe::status_name(u.status) : "none") << ","
           << eval.metric << "," << elapsed() << "\n";
    }
    if (!o.quiet) {
      std::fprintf(stderr, "update %u/%u  trials %u  mean return %.4f  mean-policy return %.4f  %s %.4f  %.1f s\n", k,
                   o.updates, trials, mean_new, eval.return_value, Env::kMetricName, eval.metric, elapsed());
    }
  };
  row(0, std::numeric_limits<double>::quiet_NaN(), runner->evaluate_mean());
  for (std::uint32_t k = 1; k <= o.updates; ++k) {
    const double mean_new = runner->run_until_update(trials);
    row(k, mean_new, runner->evaluate_mean());
  }
  if (csv != nullptr) { csv->flush(); }
  if (runner->faults() > 0 && !o.quiet) { std::fprintf(stderr, "faults (re-armed): %llu\n", static_cast<unsigned long long>(runner->faults())); }
  if (o.bench) {
    std::fprintf(stderr, "tick cost by phase (host, this build): phase ticks mean_ns max_ns\n");
    for (int p = 0; p < 5; ++p) {
      const PhaseTiming& t = runner->timing()[p];
      if (t.ticks == 0) { continue; }
      std::fprintf(stderr, "  %-8s %10llu %10.1f %10.1f\n", iwpgpe::control::phase_name(static_cast<Phase>(p)),
                   static_cast<unsigned long long>(t.ticks), t.total_ns / static_cast<double>(t.ticks), t.max_ns);
    }
  }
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
    std::cerr << err << "\n" << host_sim::usage();
    return 2;
  }
  if (o.help) {
    std::cout << host_sim::usage();
    return 0;
  }
  if (o.task == "reaching") { return dispatch_learner<ReachingEnv, 11>(o); }
  return dispatch_learner<CartPoleEnv, 15>(o);
}
