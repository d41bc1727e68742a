// iwpgpe/control/tick_controller.hpp — the learning controller run once per
// control period (1 kHz by default): homing → rollout → homing → record →
// (update →) ..., the record only once the homing after a rollout passed,
// with the safety checks inside every tick.
//
//   TickController<ReachingBinding<double>, PgpeLearner<double, 55, 64>> c;
//   c.learner().configure(pgpe_config, eta0, seed);   // only while in kFault
//   c.configure(controller_config);
//   every period: c.tick(input, output);  then apply output.torque_Nm
//   (no sample this period: c.tick_without_input(output))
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
// non-finite input or no input (kNonFiniteInput), implausible readings —
// beyond the joint limits by reading_margin_rad, or faster than
// reading_velocity_max_rad_s — (kOutOfRange), sequence/timestamp not
// advancing (kStaleInput), sequence/timestamp jump (kWatchdog), enable off
// (kDisabled), settle timeout or a non-finite command (kOutOfRange), a
// learner refusing to start a rollout (its status); and, from the tracking
// monitor (tracking_monitor.hpp) on the ticks outside kFault, a position
// reading that stands still while commanded to move or disagrees with the
// velocity readings (kStaleInput), a measured drive torque that is not the
// one commanded (kDriveMismatch), or a joint that does not follow its
// command (kOutOfRange), all on the tick after the finding, like the settle
// timeout. kFault is latched and is
// left only on a rising edge of `enable` seen on valid input (off in one
// valid sample, on in a later one, no fault in between counts: samples that
// fail a check do not enter the enable history), whatever else is called:
// configure() keeps the latch, its reason and the enable history. The
// controller starts in kFault (reason kDisabled) with the history "off", so
// the first valid enabled tick arms it. A learning rollout is a sample only
// once the homing after it has brought the arm back and passed the settle
// check without a fault: it is recorded on the kRecord tick that follows
// that homing (phase.hpp). A rollout cut short by a fault, or whose homing
// faults (a limp joint that cannot settle, a frozen reading or a locked
// joint the homing path moves, a fault that began in the rollout's last
// ticks and lasts), is not a sample: the learner's pending rollout is
// dropped with discard_pending() (PGPE: the drawn θ is forgotten, a
// symmetric pair is broken; REINFORCE: the trajectory score is dropped) and
// counted in discarded_rollouts(). A fault of the input guard during that
// homing (no or bad sample, a stale or jumping stream, enable off) says
// nothing about the finished rollout — the guard would have caught it in
// the rollout — so the rollout stays pending through kFault and is recorded
// after the homing that follows the re-arm; configure() and
// restore_learner() discard it. The next rollout draws afresh; an update a
// fault made the controller miss runs on the first homing tick after the
// recovery (phase.hpp), so learning always resumes.
//
// Ownership: the running rollout (mode, θ, return, tick) has one owner,
// `rollout_` (struct Rollout below), from the entry of kRollout to its
// record or abandonment; its state, not a flag, tells the next tick that
// the T-th tick ran. The learner keeps only what it needs to record it (its
// pending draw); a requested evaluation θ is a request, copied into the
// rollout when one starts.
//
// Every output is finite and inside the configured limits for every
// configuration validate() accepts, whatever the input: the ranges make the
// arithmetic overflow-free, and every clamp is NaN-proof (clamp.hpp); a
// non-finite intermediate gives zero torque this tick and a kOutOfRange fault.
//
// Cost per tick — bounded, data-independent, no memory, never blocks (the
// tracking monitor adds O(J) outside kFault):
//   fault/record/hold: O(J); homing: O(J) (+ the draw on the tick that
//   enters kRollout: O(P), P Box–Muller deviates and one log-density);
//   rollout: F·J multiply-adds + O(J) + one exp (+ J deviates for REINFORCE);
//   update: the learner's update (PgpeLearner::update's contract: with the
//   balance heuristic O((M + N·G)·P) for the density table, M·G exps for the
//   mixture, O(M·P) for b* and the gradient, O(P) exps/logs for the step;
//   M the window, G the stored generations) is spread over the kUpdate
//   ticks, one bounded slice each (PgpeLearner::update_slice), the plant
//   held at the last ψ^des as in kRecord; the result is bit for bit the
//   one-call update's. The slices run in kUpdate rather than in the homing
//   that follows, so that every homing and rollout starts the same way
//   however many slices an update takes (a cold density table after a
//   checkpoint load takes several times more).
//   Measured figures (host and Cortex-M) are in the README's "Update cost"
//   and targets/cortex-m/README.md.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/finite.hpp"

#include "iwpgpe/control/clamp.hpp"
#include "iwpgpe/control/control_io.hpp"
#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/detail/unroll.hpp"
#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/input_guard.hpp"
#include "iwpgpe/control/learner_adapter.hpp"
#include "iwpgpe/control/phase.hpp"
#include "iwpgpe/control/tracking_monitor.hpp"
#include "iwpgpe/linear_policy.hpp"
#include "iwpgpe/status.hpp"

// Every switch on an enum below names each enumerator (-Wswitch-enum), also
// those whose `default:` shares a case so that no edge is left that no
// value can take (the coverage check counts every branch).
#pragma GCC diagnostic push
#pragma GCC diagnostic error "-Wswitch-enum"

namespace iwpgpe::control {

/// Which policy the next rollout runs.
enum class RolloutMode : std::uint8_t {
  kLearn,          ///< the learner's exploring policy; recorded, N of them trigger an update
  kEvaluateMean,   ///< the learner's mean policy (η / Θ), deterministic, not recorded
  kEvaluateFixed,  ///< a caller-given θ, deterministic, not recorded
};

/// `DriveTorque` false compiles the tracking monitor's drive-torque check
/// out (TrackingMonitor's third argument: for drives without torque
/// sensors; kDriveMismatch is never found and check_drive_torque has no
/// effect); every other check is the same. The input guard still refuses a
/// non-finite torque reading its torque_valid bit calls measured.
template <class Binding, class Learner, bool DriveTorque = true>
class TickController {
 public:
  using Scalar = typename Binding::Scalar;
  using BindingType = Binding;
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
  using Monitor = TrackingMonitor<Scalar, kJoints, DriveTorque>;
  static constexpr bool kDriveTorque = DriveTorque;

  /// The last rollout that ran all T ticks and reached kRecord.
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

  /// Replaces the configuration and disarms: phase kFault. Coming from
  /// another phase, the reason is kDisabled; a fault already latched keeps
  /// its reason. A learning rollout running or awaiting its record is
  /// discarded (counted), in any phase. The enable
  /// history is kept (with enable held on, leaving kFault still takes enable
  /// off, then on); the input history is forgotten (the next sample's
  /// sequence and timestamp are accepted as they are); the hold posture is
  /// clamped into the new limits. Fails with kInvalidConfig, and then nothing
  /// changes. O(J).
  Status configure(const Config& c) noexcept {
    const Status s = c.validate();
    if (s != Status::kOk) { return counters_.note(s); }
    config_ = c;
    if (!has_reading_) { last_valid_rad_ = config_.start_posture_rad; }
    (void)clamp_position(last_valid_rad_, config_.start_posture_rad);
    disarm();
    if (!has_reading_) { hold_rad_ = last_valid_rad_; }
    (void)clamp_position(hold_rad_, config_.start_posture_rad);
    desired_rad_ = hold_rad_;
    return Status::kOk;
  }

  /// Replaces the learner's whole state with a checkpoint (Learner::load:
  /// ρ, the ring of past rollouts, generator, counters, ...) and disarms as
  /// configure() does (disarm()): phase kFault (reason kDisabled coming
  /// from another phase; a latched fault keeps its reason), a running
  /// learning rollout discarded and counted (its θ belonged to the replaced
  /// state), the input history, the tracking monitor's history and a fault
  /// found on the last tick forgotten, the enable history kept; the
  /// operator re-arms (enable off, then on) and the arm homes first.
  /// Fails with the checkpoint codes kTruncated, kCorruptData,
  /// kVersionMismatch or kShapeMismatch (counted here) and then changes
  /// nothing, the learner included. Cost: O(Learner::kCheckpointBytes), no memory.
  Status restore_learner(const std::uint8_t* data, std::size_t size) noexcept {
    const Status checked = Learner::check_checkpoint(data, size);
    if (checked != Status::kOk) { return counters_.note(checked); }
    disarm();
    return adapter_.learner.load(data, size);
  }

  /// One control period: reads `in`, writes every field of `out`. Cannot
  /// fail (problems are reported in out.status and the counters; every
  /// output is finite and within its limits). Cost: see the file comment.
  void tick(const Input& in, Output& out) noexcept { run_tick(in, true, out); }

  /// A control period without a sample: handled as a non-finite input
  /// (fault kNonFiniteInput, zero torque, counted); the enable and input
  /// histories are left as they were. Writes every field of `out`. O(J).
  void tick_without_input(Output& out) noexcept {
    const Input none{};
    run_tick(none, false, out);
  }

  /// Selects the policy of the next rollouts (takes effect when a rollout
  /// starts; the running one is not affected). Cannot fail. O(1).
  void request_learning() noexcept { requested_mode_ = RolloutMode::kLearn; }
  void request_evaluation_of_mean() noexcept { requested_mode_ = RolloutMode::kEvaluateMean; }
  /// As above with a given θ (θ[a·F + f] = Θ(f, a)). kNonFiniteInput: nothing changes. O(P).
  Status request_evaluation(const Parameters& theta) noexcept {
    if (!all_finite(theta)) { return counters_.note(Status::kNonFiniteInput); }
    requested_theta_ = theta;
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
  /// A rollout has run all T ticks and awaits its record (the homing after
  /// it, or the one after a re-arm, has not passed yet). O(1).
  bool record_pending() const noexcept { return rollout_.state == Rollout::State::kFinished; }
  std::uint32_t updates() const noexcept { return updates_; }
  /// Every tick's out.status, counted (kOk included), and refused configure()
  /// / request_evaluation() calls. O(1).
  const StatusCounters& counters() const noexcept { return counters_; }

 private:
  /// The running rollout, from the entry of kRollout to its record (kRecord,
  /// after the homing that follows it)
  /// or abandonment (a fault): the one owner of the θ the policy acts with,
  /// of the return being summed and of the end of the rollout.
  struct Rollout {
    enum class State : std::uint8_t {
      kIdle,      ///< none: nothing pending in the learner on the controller's behalf
      kRunning,   ///< t < T ticks done
      kFinished,  ///< all T ticks done; homing back, then kRecord (or a fault's discard)
    };
    State state = State::kIdle;
    RolloutMode mode = RolloutMode::kLearn;
    Parameters theta = Parameters::Zero();  ///< PGPE: the drawn θ; evaluation: η or the requested θ; REINFORCE: Θ
    Scalar return_value = 0;
    Scalar discount_power = 1;
    std::uint32_t tick = 0;
  };

  static void bump(std::uint32_t& n) noexcept {
    n += static_cast<std::uint32_t>(n != UINT32_MAX);  // saturates after 2^32 events (49 days at 1 kHz)
  }

  ClampResult clamp_position(JointVector& q, const JointVector& fallback) const noexcept {
    return clamp_box<Scalar, kJoints>(q, config_.position_min_rad, config_.position_max_rad, fallback);
  }

  void run_tick(const Input& in, bool present, Output& out) noexcept {
    const Status guard = present ? guard_.check(in, config_) : Status::kNonFiniteInput;
    const bool usable = present && !readings_unusable(guard);
    bool rearm = false;
    if (present && (guard == Status::kOk || guard == Status::kDisabled)) {  // a valid sample
      rearm = in.enable && !enable_previous_;
      enable_previous_ = in.enable;
    }
    if (usable) {  // the reading, clamped into the limits (NaN: the last usable one)
      ClampResult ignored;
      IWPGPE_UNROLL
      for (int i = 0; i < kJoints; ++i) {
        Scalar q = in.position_rad[i];
        clamp_scalar(q, config_.position_min_rad[i], config_.position_max_rad[i], last_valid_rad_[i], ignored);
        last_valid_rad_[i] = q;
      }
      if (!has_reading_) { hold_rad_ = last_valid_rad_; }
      has_reading_ = true;
    }
    clamps_ = ClampResult{};

    Status cause = guard != Status::kOk ? guard : pending_fault_;
    pending_fault_ = Status::kOk;
    PhaseEvents e;
    e.fault = cause != Status::kOk;
    e.rearm = rearm;
    e.homed = homed_;
    e.rollout_done = rollout_.state == Rollout::State::kFinished;
    e.update_due = adapter_.update_due();
    e.update_done = !adapter_.update_running();
    const Phase previous = phase_;
    phase_ = next_phase(previous, e);
    if (phase_ != previous) {
      const Status refusal = enter(cause, guard != Status::kOk);
      phase_ = entered_phase(phase_, refusal != Status::kOk);
      if (refusal != Status::kOk) {
        latch(refusal);
        cause = refusal;
      }
    }

    out.rollout_tick = 0;
    out.status = cause;
    // `default:` shares kFault's case (phase_ only ever holds enumerators,
    // so it adds no edge; a value outside Phase would be the fault phase).
    switch (phase_) {
      case Phase::kFault:
      default: run_fault(in, usable, out); break;
      case Phase::kHoming: run_homing(in, out); break;
      case Phase::kRollout: run_rollout(in, out); break;
      case Phase::kRecord: run_record(in, out); break;
      case Phase::kUpdate: run_update(in, out); break;
    }
    finish_output(out);
    if (phase_ != Phase::kFault) { monitor(in, out); }
    out.phase = phase_;
    out.fault_reason = phase_ == Phase::kFault ? fault_reason_ : Status::kOk;
    out.rollouts_completed = rollouts_completed_;
    out.updates = updates_;
    (void)counters_.note(out.status);
  }

  /// Entry actions of the new phase_; `input_fault`: the cause is the input
  /// guard's (this tick's sample). Returns kOk, or why the entry was refused
  /// (only kRollout's can be: the learner drew no θ).
  Status enter(Status cause, bool input_fault) noexcept {
    switch (phase_) {  // `default:` shares kFault's case, as in tick()
      case Phase::kFault:
      default:
        // A finished rollout awaiting its confirming homing survives a fault
        // of the input (no or bad sample, a stale or jumping stream, enable
        // off): the guard sees those on the tick, so none of them can have
        // hidden in the rollout; the next homing confirms it. Any other
        // fault (tracking monitor, settle timeout) discards it.
        if (!(input_fault && rollout_.state == Rollout::State::kFinished)) { abandon_rollout(); }
        latch(cause);
        monitor_.reset();
        return Status::kOk;
      case Phase::kHoming:
        path_.start(last_valid_rad_, config_.start_posture_rad, config_.homing_min_duration_s,
                    config_.homing_max_speed_rad_s, config_.period_s);
        homed_ = false;
        settled_ticks_ = 0;
        waited_ticks_ = 0;
        return Status::kOk;
      case Phase::kRollout: return start_rollout();
      case Phase::kRecord:
      case Phase::kUpdate: return Status::kOk;
    }
  }

  Status start_rollout() noexcept {
    rollout_.mode = requested_mode_;
    rollout_.return_value = 0;
    rollout_.discount_power = 1;
    rollout_.tick = 0;
    Status s = Status::kOk;
    switch (rollout_.mode) {  // `default:` shares kEvaluateMean's case: the mode only ever holds enumerators
      case RolloutMode::kLearn: s = adapter_.begin(rollout_.theta); break;
      case RolloutMode::kEvaluateMean:
      default: rollout_.theta = adapter_.mean(); break;
      case RolloutMode::kEvaluateFixed: rollout_.theta = requested_theta_; break;
    }
    if (s != Status::kOk) {
      // GCOVR_EXCL_BR_START: only kLearn's begin() can fail, and only with a θ already pending
      // (kRolloutInProgress): kUpdateDue goes to kUpdate before any entry, and η + τz cannot
      // overflow with τ ≤ kStddevCeiling. Both conditions hold.
      if (rollout_.mode == RolloutMode::kLearn && adapter_.in_rollout()) { (void)adapter_.discard(); }
      // GCOVR_EXCL_BR_STOP
      rollout_.state = Rollout::State::kIdle;
      return s;
    }
    rollout_.state = Rollout::State::kRunning;
    desired_rad_ = last_valid_rad_;  // ψ^des(0) = ψ(0), clamped into the limits
    return Status::kOk;
  }

  /// What configure() and restore_learner() share: phase kFault (coming
  /// from another phase, reason kDisabled and the hold posture latched; a
  /// latched fault keeps both), the running or pending learning rollout
  /// discarded (counted), and the state of the run before forgotten — the
  /// input guard's previous sample (the next sample's sequence and
  /// timestamp are accepted as they are), the tracking monitor's history, a
  /// fault found on the last tick (pending_fault_), the homing's "homed".
  /// The enable history is kept. Cannot fail. O(J).
  void disarm() noexcept {
    abandon_rollout();  // also one kept pending through an input fault in kFault
    if (phase_ != Phase::kFault) {
      phase_ = Phase::kFault;
      latch(Status::kDisabled);
    }
    guard_.reset();
    monitor_.reset();
    homed_ = false;
    pending_fault_ = Status::kOk;
  }

  void abandon_rollout() noexcept {
    if (rollout_.state != Rollout::State::kIdle && rollout_.mode == RolloutMode::kLearn && adapter_.in_rollout()) {
      (void)adapter_.discard();
      bump(discarded_);
    }
    rollout_.state = Rollout::State::kIdle;
  }

  void latch(Status cause) noexcept {
    fault_reason_ = cause;
    hold_rad_ = last_valid_rad_;
    homed_ = false;
  }

  void pd(const Input& in, const JointVector& q_des, const JointVector& qd_des, Output& out) noexcept {
    out.desired_position_rad = q_des;
    out.desired_velocity_rad_s = qd_des;
    out.torque_Nm.noalias() = -(config_.kp_Nm_rad.cwiseProduct(in.position_rad - q_des) +
                                config_.kd_Nm_s_rad.cwiseProduct(in.velocity_rad_s - qd_des));
    // ±torque_max: finish_output()'s clamp, the one every tick passes.
  }

  void hold(const Input& in, Output& out) noexcept { pd(in, desired_rad_, JointVector::Zero(), out); }

  void run_fault(const Input& in, bool usable, Output& out) noexcept {
    desired_rad_ = hold_rad_;
    if (config_.fault_mode == FaultMode::kHoldPosture && usable) {
      hold(in, out);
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
    clamps_ |= clamp_abs<Scalar, kJoints>(qd_des, config_.velocity_max_rad_s);
    clamps_ |= clamp_position(q_des, desired_rad_);
    pd(in, q_des, qd_des, out);
    desired_rad_ = q_des;
    if (!path_.finished()) { return; }
    bool settled = true;
    for (int i = 0; i < kJoints; ++i) {
      settled = settled && std::abs(in.position_rad[i] - config_.start_posture_rad[i]) < config_.settle_position_rad &&
                std::abs(in.velocity_rad_s[i]) < config_.settle_velocity_rad_s;
    }
    if (settled) {
      bump(settled_ticks_);
    } else {
      settled_ticks_ = 0;
    }
    if (settled_ticks_ >= config_.settle_ticks) {
      homed_ = true;
    } else if (config_.settle_timeout_ticks > 0U) {
      bump(waited_ticks_);
      if (waited_ticks_ > config_.settle_timeout_ticks) { pending_fault_ = Status::kOutOfRange; }
    }
  }

  void run_rollout(const Input& in, Output& out) noexcept {
    Features phi;
    JointVector u;
    Status s = Binding::features(in.position_rad, in.velocity_rad_s, in.measurement, phi);
    if (s == Status::kOk) {
      if (rollout_.mode == RolloutMode::kLearn) {
        s = adapter_.act(rollout_.theta, phi, u);
      } else {
        Policy::act(rollout_.theta, phi, u);
      }
    }
    if (s != Status::kOk || !all_finite(u)) {
      u.setZero();
      pending_fault_ = s != Status::kOk ? s : Status::kOutOfRange;
    }
    JointVector qd_des = u;
    clamps_ |= clamp_abs<Scalar, kJoints>(qd_des, config_.velocity_max_rad_s);
    IWPGPE_UNROLL
    for (int i = 0; i < kJoints; ++i) {  // on a limit, do not push outward
      if ((desired_rad_[i] >= config_.position_max_rad[i] && qd_des[i] > 0) ||
          (desired_rad_[i] <= config_.position_min_rad[i] && qd_des[i] < 0)) {
        qd_des[i] = 0;
        clamps_.limited = true;
      }
    }
    pd(in, desired_rad_, qd_des, out);

    Scalar r = 0;
    if (Binding::reward(in.position_rad, desired_rad_, in.measurement, r) != Status::kOk) {
      pending_fault_ = Status::kNonFiniteInput;
      r = 0;
    }
    rollout_.return_value += rollout_.discount_power * r;
    rollout_.discount_power *= config_.discount;

    JointVector next = desired_rad_ + config_.period_s * qd_des;
    clamps_ |= clamp_position(next, desired_rad_);
    desired_rad_ = next;
    out.rollout_tick = rollout_.tick;
    if (++rollout_.tick >= config_.rollout_ticks) {
      rollout_.state = Rollout::State::kFinished;
      bump(rollouts_completed_);
    }
  }

  void run_record(const Input& in, Output& out) noexcept {
    Status s = Status::kOk;
    if (rollout_.mode == RolloutMode::kLearn) {
      s = adapter_.finish(rollout_.return_value);
      if (s != Status::kOk) {
        (void)adapter_.discard();
        bump(discarded_);
      }
    }
    rollout_.state = Rollout::State::kIdle;
    last_rollout_.return_value = rollout_.return_value;
    last_rollout_.mode = rollout_.mode;
    last_rollout_.record_status = s;
    last_rollout_.index = rollouts_completed_;
    if (out.status == Status::kOk) { out.status = s; }  // GCOVR_EXCL_BR_LINE: the tick's cause: kOk outside kFault
    hold(in, out);
  }

  /// One slice of the learner's update; on the last, the report and count.
  void run_update(const Input& in, Output& out) noexcept {
    bool finished = false;
    const Status s = adapter_.update_slice(finished, &last_update_);
    if (finished) {
      adapter_.template describe<Binding>(last_update_);
      bump(updates_);
      if (out.status == Status::kOk) { out.status = s; }  // GCOVR_EXCL_BR_LINE: the tick's cause: kOk outside kFault
    }
    hold(in, out);
  }

  /// Outside kFault the input was valid (any guard failure faults): does
  /// each joint follow this tick's command? A finding faults on the next
  /// tick, like a settle timeout.
  void monitor(const Input& in, const Output& out) noexcept {
    const Status s = monitor_.check(in, out, config_, phase_ == Phase::kRollout || phase_ == Phase::kHoming,
                                    guard_.elapsed_ticks());
    if (s != Status::kOk && pending_fault_ == Status::kOk) { pending_fault_ = s; }
  }

  /// The last line of defence: every output inside its limits, and a
  /// non-finite value anywhere this tick gives zero torque and a fault.
  /// One pass over the joints: τ into ±torque_max (NaN → 0), ψ̇^des into
  /// ±velocity_max (NaN → 0), ψ^des into the position box (NaN → the hold
  /// posture) — clamp_abs, clamp_abs, clamp_box, fused.
  void finish_output(Output& out) noexcept {
    Scalar* tau = out.torque_Nm.data();
    Scalar* qd = out.desired_velocity_rad_s.data();
    Scalar* q = out.desired_position_rad.data();
    for (int i = 0; i < kJoints; ++i) {
      const Scalar tau_max = config_.torque_max_Nm[i];
      const Scalar qd_max = config_.velocity_max_rad_s[i];
      clamp_symmetric(tau[i], tau_max, clamps_);
      clamp_symmetric(qd[i], qd_max, clamps_);
      clamp_scalar(q[i], config_.position_min_rad[i], config_.position_max_rad[i], hold_rad_[i], clamps_);
    }
    // GCOVR_EXCL_START: no test can reach it: validated ranges and guarded readings keep every value finite
    if (clamps_.non_finite) {
      out.torque_Nm.setZero();
      pending_fault_ = Status::kOutOfRange;
      if (out.status == Status::kOk) { out.status = Status::kOutOfRange; }
    }
    // GCOVR_EXCL_STOP
    out.clamped = clamps_.limited;
  }

  Config config_{};
  Adapter adapter_{};
  InputGuard<Scalar, kJoints, kMeasurements> guard_{};
  Monitor monitor_{};
  MinJerkPath<Scalar, kJoints> path_{};
  Rollout rollout_{};
  Phase phase_ = Phase::kFault;
  Status fault_reason_ = Status::kDisabled;
  Status pending_fault_ = Status::kOk;
  ClampResult clamps_{};
  bool enable_previous_ = false;  ///< enable of the last valid sample
  bool has_reading_ = false;      ///< a usable reading has been seen
  bool homed_ = false;
  std::uint32_t settled_ticks_ = 0;
  std::uint32_t waited_ticks_ = 0;
  RolloutMode requested_mode_ = RolloutMode::kLearn;
  Parameters requested_theta_ = Parameters::Zero();
  JointVector desired_rad_ = JointVector::Zero();     ///< the last ψ^des commanded (held in kRecord/kUpdate)
  JointVector hold_rad_ = JointVector::Zero();        ///< the posture held in kFault
  JointVector last_valid_rad_ = JointVector::Zero();  ///< the last usable reading, clamped into the limits
  RolloutSummary last_rollout_{};
  Report last_update_{};
  std::uint32_t rollouts_completed_ = 0;
  std::uint32_t discarded_ = 0;
  std::uint32_t updates_ = 0;
  StatusCounters counters_{};
};

}  // namespace iwpgpe::control

#pragma GCC diagnostic pop
