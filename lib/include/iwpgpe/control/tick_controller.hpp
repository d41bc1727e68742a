// iwpgpe/control/tick_controller.hpp — the learning controller run once per
// control period (1 kHz by default): homing → rollout → record → update,
// with the safety checks inside every tick.
//
//   TickController<ReachingBinding<double>, PgpeLearner<double, 55, 64>> c;
//   c.learner().configure(pgpe_config, eta0, seed);   // only while in kFault
//   c.configure(controller_config);
//   every period: c.tick(input, output);  then apply output.torque_Nm
//
// Rollout tick t (t = 0 … T−1), x(t) the input of the tick:
//   φ = φ(x(t)); ψ̇^des(t) = Θᵀφ (PGPE: the θ drawn at rollout start;
//   REINFORCE: plus the per-tick action noise), clamped to ±velocity_max and
//   zeroed where ψ^des already sits on a limit pushing outward;
//   τ = −K_P(ψ − ψ^des(t)) − K_D(ψ̇ − ψ̇^des(t)), clamped to ±torque_max;
//   R += γ^t r(x(t)) with r's cost term taken at ψ^des(t);
//   ψ^des(t+1) = clamp(ψ^des(t) + Δt ψ̇^des(t), position limits); ψ^des(0) = ψ(0).
//
// Faults (checked every tick, before anything else; any phase → kFault):
// non-finite input (kNonFiniteInput), sequence/timestamp not advancing
// (kStaleInput), sequence/timestamp jump (kWatchdog), enable off
// (kDisabled), settle timeout or a non-finite command (kOutOfRange), a
// learner refusing to start a rollout (its status). kFault is latched and is
// left only on a rising edge of `enable` in a tick with valid input; the
// controller starts in kFault (reason kDisabled), so the first enabled tick
// arms it. A learning rollout cut short by a fault is not a sample: the
// learner's pending rollout is dropped with discard_pending() (PGPE: the
// drawn θ is forgotten, a symmetric pair is broken; REINFORCE: the
// trajectory score is dropped) and counted in discarded_rollouts(); this
// includes a fault on the tick right after the T-th rollout tick, before
// kRecord ran (conservative: the last sample may already be bad). The
// next rollout after homing draws afresh. Evaluation rollouts are never
// recorded, so a fault only abandons them.
//
// Cost per tick — bounded, data-independent, no memory, never blocks:
//   fault/record/hold: O(J); homing: O(J) (+ the draw on the tick that
//   enters kRollout: O(P), P Box–Muller deviates and one log-density);
//   rollout: F·J multiply-adds + O(J) + one exp (+ J deviates for REINFORCE);
//   update: the learner's update, O(N'·P) + N' exps. IW-PGPE, N' = 10,
//   P = 75: ≈ 13 000 flops (10 log-densities, 10 score norms for b*, 10
//   score vectors, the step; 3–6 flops per parameter each) + 10 exps + 75
//   logs for the new normaliser. Measured on the host (AMD EPYC, -O3,
//   `iwpgpe-host-sim --task cart-pole --updates 50 --bench`): update tick
//   5.0 µs mean / 8.0 µs max; rollout tick 0.17 µs (REINFORCE 0.35 µs);
//   adaptive window + balance heuristic 12 µs mean / 50 µs max. This is far
//   inside a 1 ms tick on an FPU-equipped MCU in the learner's Scalar (an
//   M7 with a double FPU: ~0.1 ms); with double on a single-precision-only
//   core (Cortex-M4F, soft double) it may approach or exceed the 1 ms tick:
//   use float there. The update therefore runs in one tick (kUpdate), not
//   spread over the homing ticks; the plant is held at the last ψ^des
//   during kRecord and kUpdate.
#pragma once

#include <algorithm>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/control/control_io.hpp"
#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/input_guard.hpp"
#include "iwpgpe/control/learner_adapter.hpp"
#include "iwpgpe/control/phase.hpp"
#include "iwpgpe/linear_policy.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::control {

/// Which policy the next rollout runs.
enum class RolloutMode : std::uint8_t {
  kLearn,          ///< the learner's exploring policy; recorded, N of them trigger an update
  kEvaluateMean,   ///< the learner's mean policy (η / Θ), deterministic, not recorded
  kEvaluateFixed,  ///< a caller-given θ, deterministic, not recorded
};

template <class Binding, class Learner>
class TickController {
 public:
  using Scalar = typename Binding::Scalar;
  static constexpr int kJoints = Binding::kJoints;
  static constexpr int kFeatures = Binding::kFeatures;
  static constexpr int kMeasurements = Binding::kMeasurements;
  static constexpr int kParams = kFeatures * kJoints;
  static_assert(kJoints > 0 && kFeatures > 0 && kMeasurements > 0, "empty task dimensions");
  using Adapter = LearnerAdapter<Learner, kFeatures, kJoints>;
  using Policy = LinearPolicy<Scalar, kFeatures, kJoints>;
  using Parameters = typename Policy::Parameters;
  using Features = typename Policy::Features;
  using JointVector = Eigen::Matrix<Scalar, kJoints, 1>;
  using Input = ControlInput<Scalar, kJoints, kMeasurements>;
  using Output = ControlOutput<Scalar, kJoints>;
  using Config = ControllerConfig<Scalar, kJoints>;
  using Report = UpdateReport<Scalar>;

  /// The last rollout that ran all T ticks.
  struct RolloutSummary {
    Scalar return_value = 0;       ///< R = Σ γ^t r_t
    RolloutMode mode = RolloutMode::kLearn;
    Status record_status = Status::kOk;  ///< the learner's answer to the record (kOk for evaluations)
    std::uint32_t index = 0;       ///< = rollouts_completed after it
  };

  /// The configuration with the binding's start posture, T and γ; everything
  /// else as ControllerConfig's defaults. Cannot fail. O(J).
  static Config default_config() noexcept {
    Config c;
    c.start_posture_rad = Binding::start_posture_rad();
    c.rollout_ticks = static_cast<std::uint32_t>(Binding::kTicks);
    c.discount = Binding::kGamma;
    return c;
  }

  TickController() noexcept { (void)configure(default_config()); }

  /// Replaces the configuration and disarms: phase kFault (reason
  /// kDisabled), input history forgotten, a pending learning rollout
  /// discarded. Fails with kInvalidConfig (nothing changes). O(J).
  Status configure(const Config& c) noexcept {
    const Status s = c.validate();
    if (s != Status::kOk) { return counters_.note(s); }
    config_ = c;
    if (phase_ == Phase::kRollout) { abandon_rollout(); }
    phase_ = Phase::kFault;
    fault_reason_ = Status::kDisabled;
    guard_.reset();
    enable_previous_ = false;
    hold_rad_ = config_.start_posture_rad;
    last_valid_rad_ = hold_rad_;
    desired_rad_ = hold_rad_;
    pending_fault_ = Status::kOk;
    return Status::kOk;
  }

  /// One control period: reads `in`, writes every field of `out`. Cannot
  /// fail (problems are reported in out.status and the counters; the torque
  /// is always finite and within ±torque_max). Cost: see the file comment.
  void tick(const Input& in, Output& out) noexcept {
    const Status input_status = guard_.check(in, config_);
    const bool rearm = in.enable && !enable_previous_;
    enable_previous_ = in.enable;
    const bool finite = input_status != Status::kNonFiniteInput;
    if (finite) { last_valid_rad_ = clamp_position(in.position_rad); }

    Status cause = input_status != Status::kOk ? input_status : pending_fault_;
    pending_fault_ = Status::kOk;
    PhaseEvents e;
    e.fault = cause != Status::kOk;
    e.rearm = rearm;
    e.homed = homed_;
    e.rollout_done = rollout_done_;
    e.update_due = adapter_.update_due();
    e.update_done = true;
    const Phase previous = phase_;
    phase_ = next_phase(previous, e);
    if (phase_ != previous) {
      const Status entry = enter(previous, cause, in);
      if (entry != Status::kOk) { cause = entry; }
    }

    out.clamped = false;
    out.rollout_tick = 0;
    out.status = cause;
    switch (phase_) {
      case Phase::kFault: run_fault(in, finite, out); break;
      case Phase::kHoming: run_homing(in, out); break;
      case Phase::kRollout: run_rollout(in, out); break;
      case Phase::kRecord: run_record(in, out); break;
      case Phase::kUpdate: run_update(in, out); break;
    }
    if (!out.torque_Nm.allFinite()) {  // only from absurd (finite) inputs: fail safe
      out.torque_Nm.setZero();
      pending_fault_ = Status::kOutOfRange;
      if (out.status == Status::kOk) { out.status = Status::kOutOfRange; }
    }
    out.phase = phase_;
    out.fault_reason = phase_ == Phase::kFault ? fault_reason_ : Status::kOk;
    out.rollouts_completed = rollouts_completed_;
    out.updates = updates_;
    (void)counters_.note(out.status);
  }

  /// Selects the policy of the next rollouts (takes effect when a rollout
  /// starts; the running one is not affected). Cannot fail. O(1).
  void request_learning() noexcept { requested_mode_ = RolloutMode::kLearn; }
  void request_evaluation_of_mean() noexcept { requested_mode_ = RolloutMode::kEvaluateMean; }
  /// As above with a given θ (θ[a·F + f] = Θ(f, a)). kNonFiniteInput: nothing changes. O(P).
  Status request_evaluation(const Parameters& theta) noexcept {
    if (!theta.allFinite()) { return counters_.note(Status::kNonFiniteInput); }
    fixed_theta_ = theta;
    requested_mode_ = RolloutMode::kEvaluateFixed;
    return Status::kOk;
  }

  /// The learner. Reconfigure it only while phase() == kFault. O(1).
  Learner& learner() noexcept { return adapter_.learner; }
  const Learner& learner() const noexcept { return adapter_.learner; }
  const Adapter& adapter() const noexcept { return adapter_; }
  const Config& config() const noexcept { return config_; }
  Phase phase() const noexcept { return phase_; }
  Status fault_reason() const noexcept { return fault_reason_; }
  const RolloutSummary& last_rollout() const noexcept { return last_rollout_; }
  const Report& last_update() const noexcept { return last_update_; }
  std::uint32_t rollouts_completed() const noexcept { return rollouts_completed_; }
  std::uint32_t discarded_rollouts() const noexcept { return discarded_; }
  std::uint32_t updates() const noexcept { return updates_; }
  /// Every tick's out.status, counted (kOk included). O(1).
  const StatusCounters& counters() const noexcept { return counters_; }

 private:
  JointVector clamp_position(const JointVector& q) const noexcept {
    return q.cwiseMax(config_.position_min_rad).cwiseMin(config_.position_max_rad);
  }

  void abandon_rollout() noexcept {
    if (active_mode_ == RolloutMode::kLearn && adapter_.in_rollout()) {
      (void)adapter_.discard();
      if (discarded_ != UINT32_MAX) { ++discarded_; }
    }
  }

  /// Entry actions of phase_ (left `previous`). Returns a fault cause if the
  /// entry itself failed (then phase_ is kFault).
  Status enter(Phase previous, Status cause, const Input& in) noexcept {
    switch (phase_) {
      case Phase::kFault:
        if (previous == Phase::kRollout) { abandon_rollout(); }
        enter_fault(cause);
        return Status::kOk;
      case Phase::kHoming:
        path_.start(last_valid_rad_, config_.start_posture_rad, config_.homing_min_duration_s,
                    config_.homing_max_speed_rad_s, config_.period_s);
        homed_ = false;
        settled_ticks_ = 0;
        waited_ticks_ = 0;
        return Status::kOk;
      case Phase::kRollout: {
        active_mode_ = requested_mode_;
        if (active_mode_ == RolloutMode::kLearn) {
          const Status s = adapter_.begin();
          if (s != Status::kOk) {
            phase_ = Phase::kFault;
            enter_fault(s);
            return s;
          }
        } else if (active_mode_ == RolloutMode::kEvaluateMean) {
          fixed_theta_ = adapter_.mean();
        }
        desired_rad_ = clamp_position(in.position_rad);
        return_ = 0;
        discount_power_ = 1;
        tick_in_rollout_ = 0;
        rollout_done_ = false;
        return Status::kOk;
      }
      case Phase::kRecord:
      case Phase::kUpdate:
        return Status::kOk;
    }
    return Status::kOk;
  }

  void enter_fault(Status cause) noexcept {
    fault_reason_ = cause;
    hold_rad_ = last_valid_rad_;
    homed_ = false;
    rollout_done_ = false;
  }

  void pd(const Input& in, const JointVector& q_des, const JointVector& qd_des, Output& out) const noexcept {
    out.desired_position_rad = q_des;
    out.desired_velocity_rad_s = qd_des;
    out.torque_Nm.noalias() = -(config_.kp_Nm_rad.cwiseProduct(in.position_rad - q_des) +
                                config_.kd_Nm_s_rad.cwiseProduct(in.velocity_rad_s - qd_des));
    const JointVector limited = out.torque_Nm.cwiseMax(-config_.torque_max_Nm).cwiseMin(config_.torque_max_Nm);
    out.clamped = out.clamped || (limited.array() != out.torque_Nm.array()).any();
    out.torque_Nm = limited;
  }

  void run_fault(const Input& in, bool finite, Output& out) noexcept {
    if (config_.fault_mode == FaultMode::kHoldPosture && finite) {
      pd(in, hold_rad_, JointVector::Zero(), out);
    } else {
      out.desired_position_rad = hold_rad_;
      out.desired_velocity_rad_s.setZero();
      out.torque_Nm.setZero();
    }
  }

  void run_homing(const Input& in, Output& out) noexcept {
    JointVector q_des;
    JointVector qd_des;
    path_.next(q_des, qd_des);
    const JointVector limited = qd_des.cwiseMax(-config_.velocity_max_rad_s).cwiseMin(config_.velocity_max_rad_s);
    out.clamped = (limited.array() != qd_des.array()).any();
    pd(in, clamp_position(q_des), limited, out);
    desired_rad_ = out.desired_position_rad;
    if (!path_.finished()) { return; }
    const bool settled =
        (in.position_rad - config_.start_posture_rad).cwiseAbs().maxCoeff() < config_.settle_position_rad &&
        in.velocity_rad_s.cwiseAbs().maxCoeff() < config_.settle_velocity_rad_s;
    settled_ticks_ = settled ? settled_ticks_ + 1U : 0U;
    if (settled_ticks_ >= config_.settle_ticks) {
      homed_ = true;
    } else if (config_.settle_timeout_ticks > 0U && ++waited_ticks_ > config_.settle_timeout_ticks) {
      pending_fault_ = Status::kOutOfRange;
    }
  }

  void run_rollout(const Input& in, Output& out) noexcept {
    Features phi;
    JointVector u;
    Status s = Binding::features(in.position_rad, in.velocity_rad_s, in.measurement, phi);
    if (s == Status::kOk) {
      if (active_mode_ == RolloutMode::kLearn) {
        s = adapter_.act(phi, u);
      } else {
        Policy::act(fixed_theta_, phi, u);
      }
    }
    if (s != Status::kOk || !u.allFinite()) {
      u.setZero();
      pending_fault_ = s != Status::kOk ? s : Status::kOutOfRange;
    }
    JointVector qd_des = u.cwiseMax(-config_.velocity_max_rad_s).cwiseMin(config_.velocity_max_rad_s);
    for (int i = 0; i < kJoints; ++i) {  // on a limit, do not push outward
      if ((desired_rad_[i] >= config_.position_max_rad[i] && qd_des[i] > 0) ||
          (desired_rad_[i] <= config_.position_min_rad[i] && qd_des[i] < 0)) {
        qd_des[i] = 0;
      }
    }
    out.clamped = (qd_des.array() != u.array()).any();
    pd(in, desired_rad_, qd_des, out);

    Scalar r = 0;
    if (Binding::reward(in.position_rad, desired_rad_, in.measurement, r) != Status::kOk) {
      pending_fault_ = Status::kNonFiniteInput;
    }
    return_ += discount_power_ * r;
    discount_power_ *= config_.discount;

    desired_rad_ = clamp_position(desired_rad_ + config_.period_s * qd_des);
    out.rollout_tick = tick_in_rollout_;
    if (++tick_in_rollout_ >= config_.rollout_ticks) {
      rollout_done_ = true;
      if (rollouts_completed_ != UINT32_MAX) { ++rollouts_completed_; }
    }
  }

  void run_record(const Input& in, Output& out) noexcept {
    rollout_done_ = false;
    Status s = Status::kOk;
    if (active_mode_ == RolloutMode::kLearn) {
      s = adapter_.finish(return_);
      if (s != Status::kOk) { (void)adapter_.discard(); ++discarded_; }
    }
    last_rollout_.return_value = return_;
    last_rollout_.mode = active_mode_;
    last_rollout_.record_status = s;
    last_rollout_.index = rollouts_completed_;
    if (out.status == Status::kOk) { out.status = s; }
    pd(in, desired_rad_, JointVector::Zero(), out);
  }

  void run_update(const Input& in, Output& out) noexcept {
    const Status s = adapter_.update(&last_update_);
    if (updates_ != UINT32_MAX) { ++updates_; }
    if (out.status == Status::kOk) { out.status = s; }
    pd(in, desired_rad_, JointVector::Zero(), out);
  }

  Config config_{};
  Adapter adapter_{};
  InputGuard<Scalar, kJoints, kMeasurements> guard_{};
  MinJerkPath<Scalar, kJoints> path_{};
  Phase phase_ = Phase::kFault;
  Status fault_reason_ = Status::kDisabled;
  Status pending_fault_ = Status::kOk;
  bool enable_previous_ = false;
  bool homed_ = false;
  bool rollout_done_ = false;
  std::uint32_t settled_ticks_ = 0;
  std::uint32_t waited_ticks_ = 0;
  std::uint32_t tick_in_rollout_ = 0;
  RolloutMode requested_mode_ = RolloutMode::kLearn;
  RolloutMode active_mode_ = RolloutMode::kLearn;
  Parameters fixed_theta_ = Parameters::Zero();
  JointVector desired_rad_ = JointVector::Zero();
  JointVector hold_rad_ = JointVector::Zero();
  JointVector last_valid_rad_ = JointVector::Zero();
  Scalar return_ = 0;
  Scalar discount_power_ = 1;
  RolloutSummary last_rollout_{};
  Report last_update_{};
  std::uint32_t rollouts_completed_ = 0;
  std::uint32_t discarded_ = 0;
  std::uint32_t updates_ = 0;
  StatusCounters counters_{};
};

}  // namespace iwpgpe::control
