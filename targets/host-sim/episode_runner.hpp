// episode_runner.hpp — the episodes of iwpgpe-host-sim: the paper's two
// tasks as environments of the sim loop (iwpgpe_sim/simulated_loop.hpp) with
// their task metric and trace row, and the Runner that drives one
// TickController over them tick by tick (a trial = homing + rollout +
// record, learning trials until an update, the mean policy's or a given θ's
// evaluation trial). Shared by iwpgpe-host-sim (main.cpp) and the Python
// module (targets/python: iwpgpe.tasks), so that both run the same trials
// bit for bit. Host code: it uses <ostream> for --trace and steady_clock for
// --bench; a Runner is large (the whole loop and controller by value): put
// it on the heap or in static storage. Nothing here allocates.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <ostream>

#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_sim/fault_injector.hpp"
#include "iwpgpe_sim/simulated_loop.hpp"
#include "iwpgpe/port/run_record.hpp"
#include "reference_returns.hpp"

namespace host_sim {

using Progress = iwpgpe::port::RunRecord;  // as resume.hpp

// The runner's short names (host_sim::Status is iwpgpe::Status).
using iwpgpe::Status;
using iwpgpe::control::Phase;
using iwpgpe::control::RolloutMode;
using Clock = std::chrono::steady_clock;

// ---- environments: the sim plants of the loop (iwpgpe_sim/simulated_loop.hpp)
// with the task metric and the trace row ---------------------------------

struct ReachingEnv : iwpgpe::sim::ReachingLoopPlant<double> {
  static constexpr const char* kMetricName = "final_hand_distance_m";
  static constexpr const char* kTaskName = "reaching";
  static constexpr double kReferenceReturn = host_sim::kReferenceReturnReaching;
  static void describe_metric(double m, char* out, std::size_t n) {
    std::snprintf(out, n, "hand %.3f m from the target", m);
  }
  // Metric of an evaluation trial: hand-to-target distance at its end.
  void metric_begin() {}
  void metric_tick() {}
  double metric_end() const { return (arm_plant.hand_position_m() - Binding::Task::target_m()).norm(); }
  static const char* trace_header() { return "q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,hand_x_m,hand_y_m,hand_z_m"; }
  void trace_row(std::ostream& os) const {
    const auto& q = arm_plant.position_rad();
    const auto h = arm_plant.hand_position_m();
    os << q[0] << "," << q[1] << "," << q[2] << "," << q[3] << "," << q[4] << "," << h[0] << "," << h[1] << "," << h[2];
  }
};

struct CartPoleEnv : iwpgpe::sim::CartPoleLoopPlant<double> {
  // Longest continuous time the pole stays within 0.3 rad of upright in a
  // trial, s. A pole that spins through upright at ω rad/s scores only
  // 0.6/ω (0.06 s at 10 rad/s): "|θ| < 0.3 rad at some moment" cannot tell
  // the two apart, this can (README, "Cart-pole goal").
  static constexpr const char* kMetricName = "upright_time_s";
  static constexpr const char* kTaskName = "cart-pole";
  static constexpr double kReferenceReturn = host_sim::kReferenceReturnCartPole;
  static void describe_metric(double m, char* out, std::size_t n) {
    std::snprintf(out, n, "pole held upright for %.2f s of 1 s", m);
  }
  static constexpr double kUprightBand_rad = 0.3;
  double run_s = 0;
  double best_run_s = 0;

  // Called once per rollout tick after the plant step: one tick = 1 ms.
  void metric_begin() { run_s = best_run_s = 0; }
  void metric_tick() {
    if (std::fabs(rig.cart_pole().pole_angle_rad()) < kUprightBand_rad) {
      run_s += iwpgpe::sim::ArmPlant<double>::kStep_s;
      best_run_s = std::max(best_run_s, run_s);
    } else {
      run_s = 0;
    }
  }
  double metric_end() const { return best_run_s; }
  static const char* trace_header() {
    return "q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,hand_x_m,hand_y_m,hand_z_m,cart_z_m,pole_theta_rad";
  }
  void trace_row(std::ostream& os) const {
    const auto& q = rig.arm().position_rad();
    const auto h = rig.arm().hand_position_m();
    os << q[0] << "," << q[1] << "," << q[2] << "," << q[3] << "," << q[4] << "," << h[0] << "," << h[1] << "," << h[2]
       << "," << rig.cart_pole().cart_position_m() << "," << rig.cart_pole().pole_angle_rad();
  }
};

// ---- the run --------------------------------------------------------------

struct PhaseTiming {
  double total_ns = 0;
  double max_ns = 0;
  std::uint64_t ticks = 0;
};

/// A trial (homing + rollout + record) that has not ended after this many
/// ticks (20 s of simulated time; homing takes ≤ 3 s, the rollout 1 s) is
/// abandoned.
constexpr std::uint64_t kMaxTicksPerTrial = 20000;

template <class Env, class Learner>
class Runner {
 public:
  using Binding = typename Env::Binding;
  using Ctl = iwpgpe::control::TickController<Binding, Learner>;
  using Loop = iwpgpe::sim::SimulatedLoop<Env, Ctl>;

  struct Trial {
    double return_value = std::numeric_limits<double>::quiet_NaN();
    double metric = std::numeric_limits<double>::quiet_NaN();
    bool completed = false;
  };

  explicit Runner(bool bench) : bench_(bench) {
    loop_.inject_faults = false;  // until inject_faults() gives a rate
    config_status_ = loop_.configure(
        iwpgpe::control::arm_controller_config(Ctl::default_config(), loop_.env.arm().params()));
  }
  Status config_status() const { return config_status_; }
  Ctl& controller() { return ctl_; }
  /// Trace the rollout ticks of the next trial to `os` (nullptr: off).
  void trace_next_trial(std::ostream* os) { trace_ = os; }

  /// One tick of the loop (simulated_loop.hpp: the drives' torque sensors
  /// read what the arm applied over the last period, after any actuation
  /// fault; the canonical reset outside rollouts and homing; a fault other
  /// than the start-up "disabled" counted, then re-armed as an operator
  /// would), the controller's tick timed with --bench.
  void tick() {
    (void)loop_.sense();
    if (bench_) {
      const auto t0 = Clock::now();
      loop_.decide();
      const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
      PhaseTiming& pt = timing_[static_cast<std::size_t>(out_.phase)];
      pt.total_ns += ns;
      pt.max_ns = std::max(pt.max_ns, ns);
      ++pt.ticks;
    } else {
      loop_.decide();
    }
    loop_.act();
    if (out_.phase == Phase::kRollout) {
      env_.metric_tick();
      if (trace_ != nullptr) {
        *trace_ << out_.rollout_tick << "," << static_cast<double>(out_.rollout_tick + 1U) * ctl_.config().period_s
                << ",";
        env_.trace_row(*trace_);
        *trace_ << "\n";
      }
    }
  }

  /// Runs until the next rollout of any kind has been recorded (its kRecord
  /// tick), at most kMaxTicksPerTrial ticks. Returns its return and the task
  /// metric; completed = false if it did not end in time.
  /// Random faults, `rate` expected per trial attempt (0: none), their
  /// schedule a function of (seed, attempt number) only: a run resumed from
  /// a checkpoint meets the same faults as the uninterrupted one.
  void inject_faults(double rate, std::uint64_t seed) {
    fault_rate_ = rate;
    fault_seed_ = seed;
    loop_.inject_faults = rate > 0;
  }

  Trial run_trial() {
    ++attempts_;
    loop_.fault_tick = 0;  // the fault schedule's clock: ticks since the attempt began
    if (fault_rate_ > 0) { schedule_faults(); }
    // Sensor noise a function of the attempt number only, as the faults: a
    // resumed run reads the same torques as the uninterrupted one.
    (void)loop_.torque_sensor.configure(typename Loop::Sensor::Params{}, attempts_);
    const std::uint32_t done = ctl_.rollouts_completed();
    bool started = false;
    Trial t;
    for (std::uint64_t i = 0; i < kMaxTicksPerTrial; ++i) {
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
        t = Trial{ctl_.last_rollout().return_value, metric_, true};
        break;
      }
    }
    trace_ = nullptr;
    // Put the plant back at the exact start state (at rest) before the next
    // trial; the controller still homes to it. Without this a trial's start
    // depends on where the previous one ended (homing settles within a
    // tolerance), and the chaotic cart-pole swing-up turns that residual
    // into returns that differ by 30 % for the same θ: every trial would
    // depend on the history, and --evaluate would not be a function of θ.
    (void)loop_.reset_plant();
    return t;
  }

  /// Learning rollouts until one update ran, within a budget of 2N + 10
  /// trials (kMaxTicksPerTrial ticks each). Each recorded learning trial is
  /// counted in `p` (trials, batch_trials, batch_return_sum) and then
  /// `on_recorded()` runs (the checkpoint). An update already due (a run
  /// resumed from a checkpoint taken after the N-th trial) is made first,
  /// without a trial. Returns false if the budget ran out without an update.
  template <class OnRecorded>
  bool run_until_update(std::uint32_t n_per_update, host_sim::Progress& p, OnRecorded&& on_recorded) {
    const std::uint32_t updates = ctl_.updates();
    const std::uint64_t attempts = 2ULL * n_per_update + 10ULL;
    const std::uint64_t tick_budget = attempts * kMaxTicksPerTrial;
    const std::uint64_t start_ticks = loop_.ticks();
    for (std::uint64_t a = 0; ctl_.updates() == updates && a < attempts && loop_.ticks() - start_ticks < tick_budget;
         ++a) {
      if (ctl_.adapter().update_due()) {
        for (std::uint64_t i = 0; ctl_.updates() == updates && i < kMaxTicksPerTrial; ++i) { tick(); }
        continue;
      }
      const Trial t = run_trial();
      if (t.completed && ctl_.last_rollout().mode == RolloutMode::kLearn &&
          ctl_.last_rollout().record_status == Status::kOk) {
        p.batch_return_sum += t.return_value;
        ++p.batch_trials;
        ++p.trials;
        on_recorded();
      }
      if (ctl_.phase() == Phase::kUpdate || ctl_.adapter().update_due()) { tick(); }
    }
    return ctl_.updates() != updates;
  }

  Trial evaluate_mean() {
    ctl_.request_evaluation_of_mean();
    const Trial t = run_trial();
    ctl_.request_learning();
    return t;
  }
  Trial evaluate(const typename Ctl::Parameters& theta) {
    if (ctl_.request_evaluation(theta) != Status::kOk) { return Trial{}; }
    return run_trial();
  }

  void schedule_faults() {
    iwpgpe::Pcg32 g(fault_seed_, attempts_);
    const double whole = std::floor(fault_rate_);
    const double u = g.uniform_closed_open<double>();
    iwpgpe::sim::RandomFaults<double> r;
    r.count = static_cast<std::uint32_t>(whole) + (u < fault_rate_ - whole ? 1U : 0U);
    r.horizon_ticks = 4000;       // homing (≤ 3 s) and the 1 s trial
    r.max_duration_ticks = 300;
    r.max_torque_gain = 0.3;
    r.max_torque_limit_Nm = 2;
    (void)loop_.injector.randomize(g.next_u32() | (static_cast<std::uint64_t>(g.next_u32()) << 32U), r);
    injected_ += r.count;
  }
  std::uint64_t injected_faults() const { return injected_; }

  std::uint64_t faults() const { return loop_.rearms(); }
  std::uint64_t attempts() const { return attempts_; }
  /// The counters of a run resumed from a checkpoint.
  void restore_counts(std::uint64_t attempts, std::uint64_t faults) {
    attempts_ = attempts;
    loop_.restore_rearms(faults);
  }
  std::uint64_t ticks() const { return loop_.ticks(); }
  /// Indexed by Phase value, iwpgpe::control::kPhaseCount entries.
  const PhaseTiming* timing() const { return timing_; }

 private:
  Loop loop_;
  Env& env_ = loop_.env;
  Ctl& ctl_ = loop_.ctl;
  const typename Ctl::Output& out_ = loop_.out;
  bool bench_ = false;
  double metric_ = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t attempts_ = 0;  ///< trials started (learning and evaluation)
  double fault_rate_ = 0;
  std::uint64_t fault_seed_ = 1;
  std::uint64_t injected_ = 0;
  std::ostream* trace_ = nullptr;
  Status config_status_ = Status::kOk;
  PhaseTiming timing_[iwpgpe::control::kPhaseCount] = {};  ///< by Phase value
};

}  // namespace host_sim
