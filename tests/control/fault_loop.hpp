// tests/control/fault_loop.hpp — the simulated loop of targets/host-sim
// (iwpgpe::sim::SimulatedLoop, sim/include/iwpgpe_sim/simulated_loop.hpp:
// sim arm or Wii cart-pole rig, the real TickController, an operator who
// re-arms after every fault: enable off for one tick, then on) with the
// default IW-PGPE learner and its FaultInjector always on between plant and
// controller, and what the fault tests check on it: every output finite and inside the
// configured limits, each entry into kFault with the phase it cut short, and
// each recorded rollout against the same θ on a clean plant.
//
// A rollout is a pure function of θ and of the plant's state at its first
// sample (the controller starts ψ^des at that reading; the cart-pole hangs at
// rest whenever no rollout runs). The loop keeps a copy of the plant taken
// at the first sample of every rollout, and clean_return(θ, plant) re-runs θ
// on a fresh, fault-free loop whose plant is replaced by that copy just
// before its own first rollout sample: equal returns, bit for bit, mean the
// recorded rollout saw only a healthy plant through healthy sensors.
//
// canonical_trials (default): as host-sim, the loop's canonical reset
// (simulated_loop.hpp) puts the plant back at the exact start state on the
// ticks outside rollouts and homing, so every rollout starts from the same
// state; off, nothing is reset, as on the robot.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "../support/pgpe_config_2026_12_17.hpp"
#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_sim/simulated_loop.hpp"

namespace iwpgpe_test::faults {

using iwpgpe::Status;
using iwpgpe::control::Phase;
using JointVector = Eigen::Matrix<double, 5, 1>;

struct ReachingEnv : iwpgpe::sim::ReachingLoopPlant<double> {
  static constexpr const char* kName = "reaching";
};

struct CartPoleEnv : iwpgpe::sim::CartPoleLoopPlant<double> {
  static constexpr const char* kName = "cart-pole";
};

/// One entry into kFault.
struct FaultEntry {
  std::uint32_t tick = 0;
  Status reason = Status::kOk;
  Phase cut = Phase::kFault;  ///< the phase of the tick before
  bool discarded = false;     ///< the controller discarded a learning rollout on this entry
  bool awaiting = false;      ///< a finished rollout was awaiting its confirming homing
};

/// The tracking quantities the controller's monitor bounds, over every
/// tick outside kFault (tracking_monitor.hpp has the definitions).
struct TrackingStats {
  static constexpr int kBounds = 4;
  static constexpr double kBounds_rad[kBounds] = {0.6, 0.8, 1.0, 1.2};
  double max_error_rad = 0;             ///< max |ψ^des − ψ|
  double max_error_by_joint_rad[5] = {};
  double max_homing_error_rad = 0;      ///< the same in kHoming
  std::uint32_t longest_run_over[kBounds] = {};  ///< consecutive ticks with |ψ^des − ψ| > kBounds_rad[k], one joint
  double max_unchanged_motion_rad = 0;  ///< max Σ|ψ̇^des|Δt while a reading inside the limits stood still
  /// max Σ|ψ̇^des|Δt of the motion commanded away from a stop while a
  /// reading on or beyond that limit stood still (a joint held on its stop)
  double max_unchanged_motion_at_stop_rad = 0;
  double max_consistency_rad = 0;       ///< max of the smaller leaky sum when both agree in sign (velocity_consistency_rad)
  /// max |Δψ − ψ̇Δt| on a tick that starts or ends on a hard stop, as a
  /// share of what the consistency check allows there (1: the allowance)
  double max_stop_term_share = 0;
  double max_torque_excess_Nm = 0;      ///< max |τ^meas − τ_cmd(previous tick)| − ratio·|τ_cmd|
  std::uint64_t ticks = 0;
  std::uint64_t rollouts = 0;           ///< rollouts that ran all T ticks
};

template <class Env>
using LearnerOf = iwpgpe::PgpeLearner<double, Env::Binding::kFeatures * 5, 64, 16>;
template <class Env>
using LoopOf = iwpgpe::sim::SimulatedLoop<Env, iwpgpe::control::TickController<typename Env::Binding, LearnerOf<Env>>>;

template <class Env>
class FaultLoop : public LoopOf<Env> {
 public:
  using Base = LoopOf<Env>;
  using Binding = typename Env::Binding;
  using Ctl = typename Base::Ctl;
  using Learner = LearnerOf<Env>;
  using Config = typename Base::Config;
  using Injector = typename Base::Injector;
  using Parameters = typename Ctl::Parameters;
  using Base::ctl;
  using Base::env;
  using Base::injector;
  using Base::out;

  /// host-sim's configuration: iwpgpe::control::arm_controller_config of
  /// the sim arm's parameters.
  static Config config() {
    const iwpgpe::sim::ArmPlant<double> plant;
    return iwpgpe::control::arm_controller_config(Ctl::default_config(), plant.params());
  }

  /// The learner these scenarios were written against: the library default
  /// of 2026-12-17 (N = 5, N' = 40, ε 0.6, τ₀ 0.5, ε_τ 0.1, |Δ log τ| ≤ 0.2),
  /// spelled out so that a new default does not move the learned motions the
  /// fault scenarios rely on (which joints swing, when a joint rests on its
  /// limit). The safety promises do not depend on the learner's settings.
  static typename Learner::Config learner_config() {
    return iwpgpe_test::pgpe_config_2026_12_17<double>();
  }

  /// learner_config() with `seed`, config() for the controller.
  explicit FaultLoop(std::uint64_t seed, bool canonical = true) {
    this->canonical_trials = canonical;
    configure_status_ = Base::configure(config());
    if (configure_status_ == Status::kOk) {
      configure_status_ = ctl.learner().configure(learner_config(), Learner::Vector::Zero(), seed);
    }
  }
  Status configure_status() const { return configure_status_; }

  /// One tick of the loop; the injector's faults for this tick apply.
  void tick() {
    const std::uint32_t tick = this->sequence();
    (void)this->sense();
    const std::uint32_t discarded_before = ctl.discarded_rollouts();
    const bool awaiting_before = ctl.record_pending();
    this->decide();
    check_output();
    if (out.phase == Phase::kFault && previous_phase_ != Phase::kFault) {
      entries.push_back(FaultEntry{tick, out.fault_reason, previous_phase_,
                                   ctl.discarded_rollouts() != discarded_before, awaiting_before});
    }
    phases.push_back(out.phase);
    for (std::size_t i = 0; i < injector.size(); ++i) {
      const auto& f = injector.fault(i);
      if (out.phase != Phase::kFault && f.active(this->fault_tick) && f.index >= 0 && f.index < 5) {
        double& m = largest_command_in_fault_Nm[f.index];
        m = std::max(m, std::abs(out.torque_Nm[f.index]));
      }
    }
    if (out.phase == Phase::kRollout && out.rollout_tick + 1U == ctl.config().rollout_ticks) { ++stats.rollouts; }
    if (out.phase == Phase::kRollout && out.rollout_tick == 0U) {  // the state this sample was taken from
      rollout_start_ = env;
      rollout_first_tick_ = tick;
    }
    if (out.phase == Phase::kRecord && ctl.last_rollout().record_status == Status::kOk) {
      const auto* newest = ctl.learner().rollouts().newest(0);
      if (newest != nullptr) { starts_.push_back(Start{newest->theta, rollout_start_, rollout_first_tick_}); }
    }
    if (out.phase == Phase::kFault) {
      has_previous_ = false;  // as the monitor: reset in kFault
      for (double& x : back_rad_) { x = 0; }
      for (double& x : fwd_rad_) { x = 0; }
      for (auto& r : run_) { for (auto& n : r) { n = 0; } }
    } else {
      observe(this->in);  // outside kFault the sample was present and valid
    }
    this->act();
    previous_phase_ = out.phase;
  }

  /// Ticks until `n` more updates have run or `max_ticks` ticks have passed.
  /// Returns true if the updates ran.
  bool run_updates(std::uint32_t n, std::uint32_t max_ticks) {
    const std::uint32_t target = ctl.updates() + n;
    for (std::uint32_t i = 0; i < max_ticks && ctl.updates() < target; ++i) { tick(); }
    return ctl.updates() >= target;
  }
  /// Ticks until a tick in kRollout at rollout tick `rollout_tick`, at most
  /// `max_ticks`. Returns true if it came.
  bool run_to_rollout_tick(std::uint32_t rollout_tick, std::uint32_t max_ticks) {
    for (std::uint32_t i = 0; i < max_ticks; ++i) {
      tick();
      if (out.phase == Phase::kRollout && out.rollout_tick == rollout_tick) { return true; }
    }
    return false;
  }

  /// The return of θ on a fresh, fault-free loop (kEvaluateFixed) whose
  /// plant is `start` at the first rollout sample, or NaN if that trial
  /// faulted or did not finish.
  static double clean_return(const Parameters& theta, const Env& start) {
    auto clean = std::make_unique<FaultLoop>(0U);
    // The plant is replaced below between two homing-or-rollout ticks, which
    // the velocity-consistency check would take for a jump in the readings:
    // off here (it only ever faults; it changes no command).
    Config c = clean->ctl.config();
    c.velocity_consistency_rad = 2 * Config::kMaxAbsPosition_rad;
    if (clean->ctl.configure(c) != Status::kOk) { return NAN; }
    if (clean->ctl.request_evaluation(theta) != Status::kOk) { return NAN; }
    const std::uint32_t homing = homing_ticks();
    for (std::uint32_t i = 0; i < homing; ++i) { clean->tick(); }
    clean->env = start;
    for (std::uint32_t i = 0; i < 20000U; ++i) {  // the rollout, then the homing before its record
      clean->tick();
      if (!clean->entries.empty() || (i == 0U && clean->out.phase != Phase::kRollout)) { return NAN; }
      if (clean->out.phase == Phase::kRecord) { return clean->ctl.last_rollout().return_value; }
    }
    return NAN;
  }

  /// Records in the learner's ring whose return is not, bit for bit, that
  /// of their θ re-run by clean_return() from their own start state; only
  /// those recorded on or after `since_tick` (the ones before it predate
  /// every fault scheduled from there on: the loop is deterministic).
  std::uint32_t corrupted_records(std::uint32_t since_tick = 0) const {
    return static_cast<std::uint32_t>(corrupted_rollout_ticks(since_tick).size());
  }
  /// The first tick of the rollout of each such record (its record tick is
  /// that + T; UINT32_MAX if its start was not seen).
  std::vector<std::uint32_t> corrupted_rollout_ticks(std::uint32_t since_tick = 0) const {
    std::vector<std::uint32_t> bad;
    for (const Corrupted& c : corrupted(since_tick)) { bad.push_back(c.first_tick); }
    return bad;
  }
  /// Such a record: its rollout's first tick, its return, the clean one.
  struct Corrupted {
    std::uint32_t first_tick;
    double recorded;
    double clean;
  };
  std::vector<Corrupted> corrupted(std::uint32_t since_tick = 0) const {
    std::vector<Corrupted> bad;
    const auto& ring = ctl.learner().rollouts();
    const std::uint32_t t_ticks = ctl.config().rollout_ticks;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const auto* r = ring.oldest(i);
      const Start* s = start_of(r->theta);
      if (s != nullptr && s->first_tick + t_ticks < since_tick) { continue; }
      const double clean = s != nullptr ? clean_return(r->theta, s->plant) : std::nan("");
      if (std::memcmp(&clean, &r->return_value, sizeof clean) != 0) {
        bad.push_back(Corrupted{s != nullptr ? s->first_tick : UINT32_MAX, r->return_value, clean});
      }
    }
    return bad;
  }
  /// Entries into kFault that discarded a learning rollout (every rollout
  /// here learns): one cut short, or one whose confirming homing faulted.
  std::uint32_t cut_rollouts() const {
    std::uint32_t n = 0;
    for (const auto& e : entries) { n += e.discarded ? 1U : 0U; }
    return n;
  }
  /// Of those, the ones whose confirming homing faulted (the rollout had run all T ticks).
  std::uint32_t discarded_in_homing() const {
    std::uint32_t n = 0;
    for (const auto& e : entries) { n += e.discarded && e.cut == Phase::kHoming && e.awaiting ? 1U : 0U; }
    return n;
  }
  /// Entries that broke the rule: a rollout cut short (before its T-th tick)
  /// and not discarded.
  std::uint32_t kept_cut_rollouts() const {
    std::uint32_t n = 0;
    for (const auto& e : entries) { n += e.cut == Phase::kRollout && !e.awaiting && !e.discarded ? 1U : 0U; }
    return n;
  }

  std::uint32_t ticks() const { return this->sequence(); }
  std::uint64_t limit_violations() const { return limit_violations_; }

  // env, ctl, injector, out, torque_sensor (torque_sensor.hpp's defaults)
  // and measure_torque (off: no torque measured, torque_valid 0, as before
  // the drives reported it) are the loop's.
  std::vector<FaultEntry> entries;
  std::vector<Phase> phases;  ///< the phase of every tick
  /// Per joint, the largest |τ| commanded outside kFault on a tick a fault
  /// on that joint (FaultSpec::index) was active, N·m.
  double largest_command_in_fault_Nm[5] = {};
  TrackingStats stats;

 private:
  struct Start {
    Parameters theta;
    Env plant;
    std::uint32_t first_tick;
  };

  /// Ticks from a fresh loop's first tick to its first rollout sample.
  static std::uint32_t homing_ticks() {
    static const std::uint32_t ticks = [] {
      auto loop = std::make_unique<FaultLoop>(0U);
      return loop->run_to_rollout_tick(0, 20000U) ? loop->ticks() - 1U : 0U;
    }();
    return ticks;
  }

  const Start* start_of(const Parameters& theta) const {
    for (auto it = starts_.rbegin(); it != starts_.rend(); ++it) {
      if (std::memcmp(it->theta.data(), theta.data(), sizeof(double) * static_cast<std::size_t>(theta.size())) == 0) {
        return &*it;
      }
    }
    return nullptr;
  }

  void check_output() {
    const Config& c = ctl.config();
    bool ok = out.torque_Nm.allFinite() && out.desired_velocity_rad_s.allFinite() &&
              out.desired_position_rad.allFinite();
    for (int j = 0; j < 5; ++j) {
      ok = ok && std::abs(out.torque_Nm[j]) <= c.torque_max_Nm[j] &&
           std::abs(out.desired_velocity_rad_s[j]) <= c.velocity_max_rad_s[j] &&
           out.desired_position_rad[j] >= c.position_min_rad[j] && out.desired_position_rad[j] <= c.position_max_rad[j];
    }
    if (!ok) { ++limit_violations_; }
  }

  void observe(const typename Ctl::Input& sample) {
    ++stats.ticks;
    const Config& c = ctl.config();
    for (int j = 0; j < 5; ++j) {
      const double q = sample.position_rad[j];
      const double e = std::abs(out.desired_position_rad[j] - q);
      stats.max_error_rad = std::max(stats.max_error_rad, e);
      stats.max_error_by_joint_rad[j] = std::max(stats.max_error_by_joint_rad[j], e);
      if (out.phase == Phase::kHoming) { stats.max_homing_error_rad = std::max(stats.max_homing_error_rad, e); }
      for (int k = 0; k < TrackingStats::kBounds; ++k) {
        run_[k][j] = e > TrackingStats::kBounds_rad[k] ? run_[k][j] + 1U : 0U;
        stats.longest_run_over[k] = std::max(stats.longest_run_over[k], run_[k][j]);
      }
      const bool inside = q > c.position_min_rad[j] && q < c.position_max_rad[j];
      if (!has_previous_ || !inside || q != previous_rad_[j]) { unchanged_motion_rad_[j] = 0; }
      stats.max_unchanged_motion_rad = std::max(stats.max_unchanged_motion_rad, unchanged_motion_rad_[j]);
      unchanged_motion_rad_[j] += std::abs(out.desired_velocity_rad_s[j]) * static_cast<double>(c.period_s);
      // On or beyond a limit: the commanded motion away from that stop while the reading stood still.
      const double qd_des = out.desired_velocity_rad_s[j];
      if (!has_previous_ || inside || q != previous_rad_[j]) { away_from_stop_rad_[j] = 0; }
      if (!inside && ((q <= c.position_min_rad[j] && qd_des > 0) || (q >= c.position_max_rad[j] && qd_des < 0))) {
        away_from_stop_rad_[j] += std::abs(qd_des) * static_cast<double>(c.period_s);
      }
      stats.max_unchanged_motion_at_stop_rad = std::max(stats.max_unchanged_motion_at_stop_rad, away_from_stop_rad_[j]);
      const double speed_max = c.velocity_max_rad_s[j];
      const bool previous_inside = previous_rad_[j] > c.position_min_rad[j] && previous_rad_[j] < c.position_max_rad[j];
      const bool on_stop = (!inside || !previous_inside) && (sample.velocity_rad_s[j] == 0 || previous_rad_s_[j] == 0);
      const auto continuous = [](Phase p) { return p == Phase::kRollout || p == Phase::kHoming; };
      const bool counted = continuous(previous_phase_) && has_previous_;
      const double dq = q - previous_rad_[j];
      double term_back = counted ? dq - sample.velocity_rad_s[j] * c.period_s : 0.0;
      double term_fwd = counted ? dq - previous_rad_s_[j] * c.period_s : 0.0;
      const double speed_now = std::abs(sample.velocity_rad_s[j]);
      const double speed_before = std::abs(previous_rad_s_[j]);
      double allowed = 0;
      if (on_stop) {  // at most twice the period's motion at the faster reading or the speed limit
        allowed = 2 * std::max(speed_max, std::max(speed_now, speed_before)) * c.period_s;
        stats.max_stop_term_share = std::max(stats.max_stop_term_share,
                                             std::max(std::abs(term_back), std::abs(term_fwd)) / allowed);
      } else if (speed_now > speed_max || speed_before > speed_max) {
        allowed = 0.05 * (speed_now + speed_before) * c.period_s;
      }
      const auto deadband = [](double x, double w) { return x > w ? x - w : (x < -w ? x + w : 0.0); };
      term_back = deadband(term_back, allowed);
      term_fwd = deadband(term_fwd, allowed);
      constexpr double kKeep = 1.0 - 1.0 / Ctl::Monitor::kConsistencyTicks;
      back_rad_[j] = continuous(out.phase) ? kKeep * back_rad_[j] + term_back : 0.0;
      fwd_rad_[j] = continuous(out.phase) ? kKeep * fwd_rad_[j] + term_fwd : 0.0;
      // The smallest disagreement of any rule between backward and forward differences.
      const double disagreement = back_rad_[j] * fwd_rad_[j] > 0 ? std::min(std::abs(back_rad_[j]), std::abs(fwd_rad_[j])) : 0.0;
      stats.max_consistency_rad = std::max(stats.max_consistency_rad, disagreement);
      if (has_previous_ && ((sample.torque_valid >> j) & 1U) != 0U) {
        const double excess = std::abs(sample.torque_Nm[j] - previous_command_Nm_[j]) -
                              c.drive_torque_tolerance_ratio * std::abs(previous_command_Nm_[j]);
        stats.max_torque_excess_Nm = std::max(stats.max_torque_excess_Nm, excess);
      }
    }
    previous_rad_ = sample.position_rad;
    previous_rad_s_ = sample.velocity_rad_s;
    previous_command_Nm_ = out.torque_Nm;
    has_previous_ = true;
  }

  Status configure_status_ = Status::kOk;
  Phase previous_phase_ = Phase::kFault;
  std::uint64_t limit_violations_ = 0;
  Env rollout_start_;
  std::uint32_t rollout_first_tick_ = 0;
  std::vector<Start> starts_;
  std::uint32_t run_[TrackingStats::kBounds][5] = {};
  double unchanged_motion_rad_[5] = {};
  double away_from_stop_rad_[5] = {};
  double back_rad_[5] = {};
  double fwd_rad_[5] = {};
  JointVector previous_rad_ = JointVector::Zero();
  JointVector previous_rad_s_ = JointVector::Zero();
  JointVector previous_command_Nm_ = JointVector::Zero();
  bool has_previous_ = false;
};

}  // namespace iwpgpe_test::faults
