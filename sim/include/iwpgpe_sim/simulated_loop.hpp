// simulated_loop.hpp — the one simulated control loop: a sim plant (the arm
// for reaching, the Wii cart-pole rig for the swing-up) as the input/output
// of the lib tick controller (iwpgpe::control::TickController), optional
// faults (FaultInjector) and drive torque sensors (TorqueSensor) between
// them, an operator who re-arms after every fault (enable off for one tick,
// then on) and the canonical reset of the plant outside rollouts and homing.
// iwpgpe-host-sim runs it, the fault tests (tests/control/fault_loop.hpp)
// add their bookkeeping around the same ticks, the learning tests run it as
// on the robot (no faults, sensors or reset). The virtual robot
// (targets/virtual-cbi) is not a user: it is the plant side of the CAN seam
// only (the controller and the operator are iwpgpe-cbi-controller's, over
// the bus), and a real robot is never reset between trials.
//
// One tick = sense() (the sample: plant state, τ^meas, enable, the input
// faults), decide() (the controller), act() (the actuation faults, one 1 ms
// plant step, locked joints, the canonical reset, the re-arm); tick() runs
// the three in that order. A caller that needs to look between them (a
// timer around decide(), a check of the output against the plant it was
// computed from) calls them itself, always all three, in that order.
//
// Canonical reset (canonical_trials, on by default): on the ticks outside
// kRollout and kHoming (kRecord, kUpdate, kFault) the plant is put back at
// rest at the configured start posture, so every homing before a rollout,
// and so every rollout, starts from the same state whatever came before and
// a trial is a pure function of its θ. The homing after a rollout, which
// confirms the arm before the record, drives it back from where the rollout
// ended; while a finished rollout still awaits that confirmation (an input
// fault in its homing keeps it pending), the plant stays where it is, so the
// homing after the re-arm confirms the real arm. Off: nothing is reset, as on
// the robot.
//
// Memory: the members only (plant, controller with its learner, injector,
// sensor, one input and one output); no heap, no exceptions. Cost per tick:
// one controller tick + one plant step + O(faults) for the injector.
// Failures: configure() returns the controller's or the plant's refusal;
// a plant step that fails (non-finite torque) leaves the plant unchanged, as
// ArmPlant::step does.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/status.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_sim/fault_injector.hpp"
#include "iwpgpe_sim/torque_sensor.hpp"
#include "iwpgpe_sim/wii_cart_pole_rig.hpp"

namespace iwpgpe::sim {

/// The reaching task's plant: the sim arm; the measurement is the hand
/// position, m.
template <typename S>
struct ReachingLoopPlant {
  using Scalar = S;
  using Binding = control::ReachingBinding<S>;
  using JointVector = typename ArmPlant<S>::JointVector;
  ArmPlant<S> arm_plant;

  ArmPlant<S>& arm() noexcept { return arm_plant; }
  const ArmPlant<S>& arm() const noexcept { return arm_plant; }
  /// At rest at `q`. Fails like ArmPlant::reset.
  Status reset(const JointVector& q) noexcept { return arm_plant.reset(q, JointVector::Zero()); }
  template <class Input>
  void fill(Input& in) const noexcept {
    in.position_rad = arm_plant.position_rad();
    in.velocity_rad_s = arm_plant.velocity_rad_s();
    in.measurement = arm_plant.hand_position_m();
  }
  void step(const JointVector& tau_Nm, bool /*rollout*/) noexcept { (void)arm_plant.step(tau_Nm); }
};

/// The Wii cart-pole swing-up's plant: the arm with the virtual cart-pole
/// driven by the hand gyro; the measurement is (z, ż, θ, θ̇).
template <typename S>
struct CartPoleLoopPlant {
  using Scalar = S;
  using Binding = control::CartPoleBinding<S>;
  using JointVector = typename ArmPlant<S>::JointVector;
  WiiCartPoleRig<S> rig;

  ArmPlant<S>& arm() noexcept { return rig.arm(); }
  const ArmPlant<S>& arm() const noexcept { return rig.arm(); }
  /// Arm at rest at `q`, cart-pole hanging at rest. Fails like WiiCartPoleRig::reset.
  Status reset(const JointVector& q) noexcept { return rig.reset(q); }
  template <class Input>
  void fill(Input& in) const noexcept {
    const auto& cp = rig.cart_pole();
    in.position_rad = rig.arm().position_rad();
    in.velocity_rad_s = rig.arm().velocity_rad_s();
    in.measurement << cp.cart_position_m(), cp.cart_velocity_m_s(), cp.pole_angle_rad(), cp.pole_rate_rad_s();
  }
  /// The virtual cart-pole runs only during rollouts; otherwise it is held
  /// hanging at rest at the rail centre, so every rollout starts there.
  void step(const JointVector& tau_Nm, bool rollout) noexcept {
    if (rollout) {
      (void)rig.step(tau_Nm);
    } else {
      (void)rig.arm().step(tau_Nm);
      rig.cart_pole().reset_hanging();
    }
  }
};

/// `Plant`: ReachingLoopPlant, CartPoleLoopPlant (or one derived from them);
/// `Controller`: a TickController of Plant::Binding.
template <class Plant, class Controller>
class SimulatedLoop {
 public:
  using Scalar = typename Plant::Scalar;
  using JointVector = typename Plant::JointVector;
  using Ctl = Controller;
  using Config = typename Ctl::Config;
  using Input = typename Ctl::Input;
  using Output = typename Ctl::Output;
  static constexpr int kJoints = ArmPlant<Scalar>::kJoints;
  using Injector = FaultInjector<Scalar, kJoints, Plant::Binding::kMeasurements>;
  using Sensor = TorqueSensor<Scalar, kJoints>;

  /// Configures the controller with `c` and puts the plant at rest at
  /// c.start_posture_rad. Returns the first refusal (the controller's, then
  /// the plant's). O(controller configure).
  Status configure(const Config& c) noexcept {
    const Status s = ctl.configure(c);
    const Status r = env.reset(c.start_posture_rad);
    return s != Status::kOk ? s : r;
  }

  /// The sample of this tick: the plant's state, τ^meas of the last step
  /// (measure_torque), the operator's enable, then the injector's input
  /// faults (inject_faults). Returns false if the sample is lost. O(J + M).
  bool sense() noexcept {
    in = Input{};
    in.sequence = sequence_;
    in.timestamp_s = static_cast<double>(sequence_) * static_cast<double>(ctl.config().period_s);
    env.fill(in);
    if (measure_torque) {  // the drives' sensors read what the plant applied (after any actuation fault)
      torque_sensor.measure(env.arm().applied_torque_Nm(), in.torque_Nm);
      in.torque_valid = (1U << kJoints) - 1U;
    }
    in.enable = enable_;
    present_ = !inject_faults || injector.sense(fault_tick, in);
    return present_;
  }
  /// The controller's tick on the sample (or without one). O(controller tick).
  void decide() noexcept {
    if (present_) {
      ctl.tick(in, out);
    } else {
      ctl.tick_without_input(out);
    }
  }
  /// The command through the injector's actuation faults (inject_faults)
  /// into one plant step, locked joints held, the canonical reset
  /// (canonical_trials), the operator's re-arm after a fault other than
  /// the start-up "disabled". O(J + faults).
  void act() noexcept {
    const bool rollout = out.phase == control::Phase::kRollout;
    if (inject_faults) {
      JointVector delivered_Nm;
      injector.actuate(fault_tick, out.torque_Nm, delivered_Nm);
      env.step(delivered_Nm, rollout);
      JointVector q = env.arm().position_rad();
      JointVector qd = env.arm().velocity_rad_s();
      if (injector.constrain(fault_tick, q, qd)) { (void)env.arm().reset(q, qd); }
    } else {
      env.step(out.torque_Nm, rollout);
    }
    ++fault_tick;
    // Outside rollouts and homing (kRecord, kUpdate, kFault; no rollout is
    // pending in kRecord or kUpdate: the record ends it).
    if (canonical_trials && !rollout && out.phase != control::Phase::kHoming && !ctl.record_pending()) {
      (void)reset_plant();
    }
    enable_ = !(out.phase == control::Phase::kFault && enable_ && out.fault_reason != Status::kDisabled);
    if (!enable_) { ++rearms_; }
    ++sequence_;
    ++ticks_;
  }
  void tick() noexcept {
    (void)sense();
    decide();
    act();
  }

  /// The plant at rest at the configured start posture.
  Status reset_plant() noexcept { return env.reset(ctl.config().start_posture_rad); }

  /// Ticks run so far; the sequence number of the next tick (wraps).
  std::uint64_t ticks() const noexcept { return ticks_; }
  std::uint32_t sequence() const noexcept { return sequence_; }
  /// Re-arms so far (faults other than the start-up "disabled").
  std::uint64_t rearms() const noexcept { return rearms_; }
  /// The re-arm count of a run resumed from a checkpoint.
  void restore_rearms(std::uint64_t n) noexcept { rearms_ = n; }

  Plant env;
  Ctl ctl;
  /// Between plant and controller when inject_faults; its clock is
  /// fault_tick (advanced once per tick; a caller may restart it).
  Injector injector;
  bool inject_faults = true;
  std::uint32_t fault_tick = 0;
  /// The drives' torque sensors; measure_torque off: torque_valid 0.
  Sensor torque_sensor;
  bool measure_torque = true;
  bool canonical_trials = true;
  Input in;    ///< this tick's sample, as the controller got it
  Output out;  ///< this tick's output

 private:
  std::uint32_t sequence_ = 0;
  std::uint64_t ticks_ = 0;
  std::uint64_t rearms_ = 0;
  bool enable_ = true;
  bool present_ = true;
};

}  // namespace iwpgpe::sim
