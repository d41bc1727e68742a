// controller_loop.hpp — one control cycle of the CB-i controller on the CAN
// bus, without real time: the process (main.cpp) calls begin_cycle() at each
// absolute deadline and finish_cycle() right after; the seam test calls them
// in lockstep with the virtual robot. The clock and the bus are injected.
//
// A cycle k (port/PROTOCOL.md, "Cycle"):
//   begin_cycle:  Sync(k) (and every heartbeat_every cycles a heartbeat);
//   finish_cycle: frames are read until JointState(k) (and Gyro(k) for the
//                 cart-pole) or the wait ends; the tick runs on that sample;
//                 JointCommand goes out.
// No state this cycle: no tick, no command (the robot keeps the last one;
// the tick controller tolerates max_missed_ticks such gaps). No valid state
// for stale_cycles cycles: safe stop — the tick runs without input (fault,
// the hold/zero-torque output) every cycle and that command is sent. After
// any fault, rearm_cycles consecutive cycles with valid states re-arm the
// controller (enable off for one tick, then on: the tick controller's rising
// edge), so learning resumes by itself after a bus outage; an e-stop from
// the robot is never re-armed while it is pressed.
//
// Where the task measurements come from: reaching — the hand position from
// the arm model's forward kinematics here on the controller; cart-pole — the
// virtual cart-pole runs here, driven by the Gyro frame's ω (the paper's
// real–virtual setup). Neither crosses the bus.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "iwpgpe/tasks/arm_model.hpp"
#include "iwpgpe/tasks/cart_pole_plant.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/port/can_transport.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"
#include "iwpgpe/port/cbi_send.hpp"

namespace cbi {

using iwpgpe::Status;
using iwpgpe::StatusCounters;
using iwpgpe::control::Phase;
using iwpgpe::control::RolloutMode;
namespace proto = iwpgpe::port::cbi;

/// Reaching: p_E from forward kinematics of the measured ψ.
struct ReachingMeasurement {
  using Binding = iwpgpe::control::ReachingBinding<double>;
  static constexpr bool kNeedsGyro = false;
  static constexpr const char* kName = "reaching";
  iwpgpe::tasks::ArmModel<double> model = iwpgpe::tasks::default_arm_model<double>();

  void measure(const Eigen::Matrix<double, 5, 1>& q_rad, double /*gyro_rad_s*/,
               Eigen::Matrix<double, 3, 1>& m) const noexcept {
    m = iwpgpe::tasks::ArmKinematics<double>::hand_position_m(model, q_rad);
  }
  void after_tick(Phase, double) noexcept {}
};

/// Cart-pole: the virtual cart-pole, stepped by ω during rollouts and held
/// hanging at the rail centre otherwise (every rollout starts there).
struct CartPoleMeasurement {
  using Binding = iwpgpe::control::CartPoleBinding<double>;
  static constexpr bool kNeedsGyro = true;
  static constexpr const char* kName = "cart-pole";
  iwpgpe::tasks::CartPolePlant<double> cart_pole;

  void measure(const Eigen::Matrix<double, 5, 1>&, double, Eigen::Matrix<double, 4, 1>& m) const noexcept {
    m << cart_pole.cart_position_m(), cart_pole.cart_velocity_m_s(), cart_pole.pole_angle_rad(),
        cart_pole.pole_rate_rad_s();
  }
  void after_tick(Phase phase, double gyro_rad_s) noexcept {
    if (phase == Phase::kRollout) {
      (void)cart_pole.step(gyro_rad_s);
    } else {
      cart_pole.reset_hanging();
    }
  }
};

struct LoopConfig {
  double period_s = 0.001;             ///< control period (1 kHz); the robot steps its plant by the same period
  std::uint32_t stale_cycles = 10;     ///< cycles without a valid JointState before the safe stop
  std::uint32_t rearm_cycles = 200;    ///< consecutive valid cycles after a fault before re-arming
  std::uint32_t heartbeat_every = 10;  ///< cycles between heartbeats (100 Hz at 1 kHz)
  bool evaluate_mean = true;           ///< one mean-policy trial after every update (the learning curve)
};

/// What happened in the loop. Counters only go up.
struct LoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t states = 0;             ///< cycles with a valid JointState(k)
  std::uint64_t missed_states = 0;      ///< cycles without one
  std::uint64_t late_states = 0;        ///< valid JointStates of an older cycle (ignored)
  std::uint64_t missed_gyro = 0;        ///< cart-pole cycles without Gyro(k) (the last ω is used)
  std::uint64_t safe_stop_cycles = 0;
  std::uint64_t safe_stops = 0;         ///< entries into the safe stop (states stale)
  std::uint64_t resumptions = 0;        ///< safe stops that ended with valid states again
  std::uint64_t rollouts_since_resumption = 0;  ///< rollouts completed (any kind) after the last resumption
  std::uint64_t faults = 0;             ///< entries into the tick controller's fault phase (any reason)
  std::uint64_t rearms = 0;
  std::uint64_t estop_cycles = 0;       ///< cycles with the robot's e-stop pressed
  std::uint64_t joint_fault_cycles = 0; ///< cycles whose state flagged a drive fault or a saturated reading
  std::uint64_t commands_sent = 0;
  std::uint64_t send_failures = 0;      ///< transport refused a frame (queue full, I/O error)
  std::uint64_t encode_failures = 0;    ///< never expected: the command is clamped into the field ranges
  std::uint64_t bus_errors = 0;         ///< error reports from the transport (bus-off, error-passive, I/O)
};

/// A learning-curve event, reported by finish_cycle().
struct Progress {
  bool rollout_recorded = false;  ///< a learning rollout's return went into the learner
  bool update = false;            ///< the learner updated
  bool evaluation = false;        ///< a mean-policy trial ended (after update `updates`)
  double return_value = 0;
  std::uint32_t updates = 0;
};

template <class Task>
class ControllerLoop {
 public:
  using Binding = typename Task::Binding;
  static constexpr int kParams = Binding::kFeatures * Binding::kJoints;
  using Learner = iwpgpe::PgpeLearner<double, kParams, 64, 16>;
  using Ctl = iwpgpe::control::TickController<Binding, Learner>;
  using Config = typename Ctl::Config;
  using JointVector = typename Ctl::JointVector;
  static_assert(Binding::kJoints == proto::kJoints, "the CB-i protocol carries 5 joints");

  /// Cycles a stream of joint states may skip by default (lost frames, a
  /// late controller cycle) before the tick's watchdog faults: 2 ms at 1 kHz.
  static constexpr std::uint32_t kDefaultMaxMissedCycles = 2;

  /// The controller configuration for the CB-i arm: limits from the arm's
  /// model (iwpgpe::control::arm_controller_config), T = 1 s at `period_s`,
  /// `max_missed_cycles` tolerated gaps, watchdog = max_missed + 2.5 periods.
  static Config default_config(double period_s,
                               std::uint32_t max_missed_cycles = kDefaultMaxMissedCycles) noexcept {
    Config c = iwpgpe::control::arm_controller_config(Ctl::default_config(),
                                                      iwpgpe::tasks::default_arm_model<double>());
    c.period_s = period_s;
    c.rollout_ticks = static_cast<std::uint32_t>(std::lround(1.0 / period_s));
    c.max_missed_ticks = max_missed_cycles;
    c.watchdog_timeout_s = (static_cast<double>(max_missed_cycles) + 2.5) * period_s;
    return c;
  }

  /// Configures the tick controller and the learner (default configuration,
  /// `seed`). kInvalidConfig also when a limit exceeds what the JointCommand
  /// fields can carry. Call before the first cycle.
  Status configure(const Config& c, const LoopConfig& lc, std::uint64_t seed) noexcept {
    for (int i = 0; i < Binding::kJoints; ++i) {
      if (std::fabs(c.position_min_rad[i]) > proto::kMaxRaw * proto::kPositionScale_rad ||
          std::fabs(c.position_max_rad[i]) > proto::kMaxRaw * proto::kPositionScale_rad ||
          c.velocity_max_rad_s[i] > proto::kMaxRaw * proto::kVelocityScale_rad_s ||
          c.torque_max_Nm[i] > proto::kMaxRaw * proto::kTorqueScale_Nm) {
        return Status::kInvalidConfig;
      }
    }
    if (!(lc.period_s > 0) || lc.heartbeat_every == 0 || lc.stale_cycles == 0) { return Status::kInvalidConfig; }
    Status s = ctl_.configure(c);
    if (s != Status::kOk) { return s; }
    s = iwpgpe::control::configure_learner(ctl_, Learner::default_config(), c, Learner::Vector::Zero(), seed);
    if (s != Status::kOk) { return s; }
    loop_ = lc;
    if (loop_.evaluate_mean) { ctl_.request_evaluation_of_mean(); }  // the curve's row 0: θ = η₀
    return Status::kOk;
  }

  /// Sends Sync(cycle) and, every heartbeat_every cycles, the heartbeat.
  void begin_cycle(iwpgpe::port::CanTransport& bus, std::uint32_t cycle) noexcept {
    cycle_ = cycle;
    proto::Sync sync;
    sync.cycle = cycle;
    send(bus, sync);
    if (cycle % loop_.heartbeat_every == 0) { send_heartbeat(bus, !stopping_); }
  }

  /// Reads frames until JointState(cycle) (and Gyro(cycle) when the task
  /// needs it) or until `wait_ns` has passed (0: only what is queued), runs
  /// the tick and sends the command. Returns the learning-curve event.
  Progress finish_cycle(iwpgpe::port::CanTransport& bus, std::int64_t wait_ns) noexcept {
    ++stats_.cycles;
    const bool fresh = receive_sample(bus, wait_ns);
    Progress progress;
    const std::uint32_t updates_before = ctl_.updates();
    const Phase phase_before = ctl_.phase();
    if (fresh) {
      ++stats_.states;
      missing_ = 0;
      if (safe_stop_) {
        safe_stop_ = false;
        ++stats_.resumptions;
        stats_.rollouts_since_resumption = 0;
      }
      tick_with_sample();
      send_command(bus);
    } else {
      ++stats_.missed_states;
      ++missing_;
      valid_run_ = 0;
      if (missing_ >= loop_.stale_cycles) {
        if (!safe_stop_) {
          safe_stop_ = true;
          ++stats_.safe_stops;
        }
        ++stats_.safe_stop_cycles;
        ctl_.tick_without_input(out_);
        send_command(bus);
      }
    }
    if (ctl_.phase() == Phase::kFault && phase_before != Phase::kFault) {
      ++stats_.faults;
      (void)fault_causes_.note(out_.status);
    }
    // A rollout is reported at its kRecord tick, after the homing that
    // confirmed the arm, when last_rollout() describes it
    // (rollouts_completed() already counts it from its T-th tick on).
    if (ctl_.last_rollout().index != last_recorded_index_) {
      const auto& r = ctl_.last_rollout();
      last_recorded_index_ = r.index;
      ++stats_.rollouts_since_resumption;
      progress.return_value = r.return_value;
      if (r.mode == RolloutMode::kLearn) {
        progress.rollout_recorded = r.record_status == Status::kOk;
      } else {
        progress.evaluation = true;
        ctl_.request_learning();
      }
    }
    if (ctl_.updates() != updates_before) {
      progress.update = true;
      if (loop_.evaluate_mean) { ctl_.request_evaluation_of_mean(); }
    }
    progress.updates = ctl_.updates();
    return progress;
  }

  /// The last command of a run: hold where the arm is (ψ^des = the last
  /// measured ψ clamped into the limits, ψ̇^des = 0, τ = 0 — the robot's
  /// drives hold), then a heartbeat with the enable request off.
  void send_final_stop(iwpgpe::port::CanTransport& bus) noexcept {
    stopping_ = true;
    proto::JointCommand cmd;
    for (int i = 0; i < Binding::kJoints; ++i) {
      const double lo = ctl_.config().position_min_rad[i];
      const double hi = ctl_.config().position_max_rad[i];
      const double q = std::isfinite(in_.position_rad[i]) ? in_.position_rad[i] : ctl_.config().start_posture_rad[i];
      cmd.desired_position_rad[i] = q < lo ? lo : (q > hi ? hi : q);
    }
    send(bus, cmd);
    send_heartbeat(bus, false);
  }

  const Ctl& controller() const noexcept { return ctl_; }
  Ctl& controller() noexcept { return ctl_; }
  const LoopStats& stats() const noexcept { return stats_; }
  /// Per status: how many entries into the fault phase that tick's status
  /// caused (the sum is stats().faults). Counters only go up.
  const StatusCounters& fault_causes() const noexcept { return fault_causes_; }
  const proto::DecoderCounters& decoder_counters() const noexcept { return decoder_.counters(); }
  const typename Ctl::Output& last_output() const noexcept { return out_; }
  bool safe_stopped() const noexcept { return safe_stop_; }
  bool estop() const noexcept { return estop_; }

 private:
  /// True when JointState(cycle_) arrived valid and usable.
  bool receive_sample(iwpgpe::port::CanTransport& bus, std::int64_t wait_ns) noexcept {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::nanoseconds(wait_ns);
    const std::uint16_t want = static_cast<std::uint16_t>(cycle_ & 0xFFFFU);
    bool have_state = false;
    bool have_gyro = !Task::kNeedsGyro;
    while (!(have_state && have_gyro)) {
      std::int64_t remaining = 0;
      if (wait_ns > 0) {
        remaining = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now()).count();
        if (remaining < 0) { remaining = 0; }
      }
      iwpgpe::port::CanFrame f;
      const auto ts = bus.receive(f, remaining);
      if (ts == iwpgpe::port::TransportStatus::kTimeout) { break; }
      if (ts != iwpgpe::port::TransportStatus::kOk) {
        ++stats_.bus_errors;
        if (wait_ns > 0 && remaining == 0) { break; }
        continue;
      }
      proto::Message m;
      if (decoder_.decode(f, m) != proto::CodecStatus::kOk) { continue; }  // counted by the decoder
      switch (m.id) {
        case proto::MessageId::kJointState:
          if (m.joint_state.cycle != want) {
            ++stats_.late_states;
            break;
          }
          state_ = m.joint_state;
          have_state = true;
          break;
        case proto::MessageId::kGyro:
          if (m.gyro.cycle == want) {
            gyro_rad_s_ = m.gyro.rate_rad_s[2];
            have_gyro = true;
          }
          break;
        case proto::MessageId::kRobotFault:
          estop_ = (m.robot_fault.flags & proto::kRobotEstop) != 0;
          break;
        default:
          break;  // controller → robot frames (not expected with the filter)
      }
      if (wait_ns == 0 && have_state && have_gyro) { break; }
    }
    if (have_state && !have_gyro) { ++stats_.missed_gyro; }
    return have_state;
  }

  void tick_with_sample() noexcept {
    bool joint_fault = false;
    in_.torque_valid = 0;
    for (int i = 0; i < Binding::kJoints; ++i) {
      const std::uint8_t st = state_.joint_status[i];
      const bool bad = (st & (proto::kJointDriveFault | proto::kJointReadingSaturated)) != 0;
      joint_fault = joint_fault || bad;
      // An unusable reading becomes NaN: the tick's guard faults (non-finite input).
      in_.position_rad[i] = bad ? std::numeric_limits<double>::quiet_NaN() : state_.position_rad[i];
      in_.velocity_rad_s[i] = bad ? std::numeric_limits<double>::quiet_NaN() : state_.velocity_rad_s[i];
      // τ^meas where the drive reports it valid (else 0, which the decoder guarantees); NaN as ψ when bad.
      in_.torque_Nm[i] = bad ? std::numeric_limits<double>::quiet_NaN() : state_.torque_Nm[i];
      if ((st & proto::kJointTorqueValid) != 0) { in_.torque_valid |= 1U << i; }
    }
    if (joint_fault) { ++stats_.joint_fault_cycles; }
    if (estop_) { ++stats_.estop_cycles; }
    in_.sequence = cycle_;
    in_.timestamp_s = static_cast<double>(cycle_) * loop_.period_s;
    task_.measure(in_.position_rad, gyro_rad_s_, in_.measurement);
    // Re-arm after a fault once the input has been valid for rearm_cycles:
    // enable off for this one tick, on from the next (a rising edge).
    bool enable = !estop_;
    if (ctl_.phase() == Phase::kFault && !estop_) {
      ++valid_run_;
      if (valid_run_ == loop_.rearm_cycles) {
        enable = false;
        ++stats_.rearms;
        valid_run_ = 0;
      }
    } else {
      valid_run_ = 0;
    }
    in_.enable = enable;
    ctl_.tick(in_, out_);
    task_.after_tick(out_.phase, gyro_rad_s_);
  }

  void send_command(iwpgpe::port::CanTransport& bus) noexcept {
    proto::JointCommand cmd;
    for (int i = 0; i < Binding::kJoints; ++i) {
      cmd.desired_position_rad[i] = out_.desired_position_rad[i];
      cmd.desired_velocity_rad_s[i] = out_.desired_velocity_rad_s[i];
      cmd.torque_Nm[i] = out_.torque_Nm[i];
    }
    if (send(bus, cmd)) { ++stats_.commands_sent; }
  }

  void send_heartbeat(iwpgpe::port::CanTransport& bus, bool enable) noexcept {
    proto::ControllerHeartbeat hb;
    hb.enable = enable;
    hb.phase = static_cast<std::uint8_t>(ctl_.phase());
    hb.fault_reason = static_cast<std::uint8_t>(ctl_.fault_reason());
    hb.updates = static_cast<std::uint16_t>(ctl_.updates() & 0xFFFFU);
    send(bus, hb);
  }

  template <class M>
  bool send(iwpgpe::port::CanTransport& bus, const M& m) noexcept {
    const proto::SendOutcome outcome = proto::send_message(encoder_, bus, m);
    if (outcome == proto::SendOutcome::kEncodeFailed) { ++stats_.encode_failures; }
    if (outcome == proto::SendOutcome::kTransportFailed) { ++stats_.send_failures; }
    return outcome == proto::SendOutcome::kSent;
  }

  StatusCounters fault_causes_{};
  Ctl ctl_;
  Task task_;
  LoopConfig loop_;
  LoopStats stats_;
  proto::Encoder encoder_;
  proto::Decoder decoder_;
  proto::JointState state_;
  typename Ctl::Input in_;
  typename Ctl::Output out_;
  double gyro_rad_s_ = 0;
  std::uint32_t cycle_ = 0;
  std::uint32_t missing_ = 0;
  std::uint32_t valid_run_ = 0;
  std::uint32_t last_recorded_index_ = 0;
  bool safe_stop_ = false;
  bool estop_ = false;
  bool stopping_ = false;
};

}  // namespace cbi
