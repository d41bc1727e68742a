// virtual_robot.hpp — the simulated CB-i arm behind the CAN protocol: what
// iwpgpe-virtual-cbi runs, and what the seam test drives in lockstep.
//
// Frame by frame (handle()): a JointCommand becomes the torque applied from
// now on; a heartbeat refreshes the enable; a Sync(k) advances the plant to
// cycle k (the cycles since the last Sync × substeps 1 ms plant steps,
// capped at max_catch_up_s) under the applied torque, samples the arm and
// answers JointState(k) and, with gyro on, Gyro(k) (the hand-frame z rate the
// Wii remote in the hand measures). Every fault_every Syncs a RobotFault
// status frame goes out.
//
// The robot's own safety, independent of the controller: no valid
// JointCommand for command_timeout_cycles Syncs, or no heartbeat with the
// enable request for heartbeat_timeout_cycles Syncs → the drives brake (PD
// hold of the posture at that moment) and RobotFault reports a command
// timeout until valid commands come back. The plant also saturates torques
// at its own limits. Between Syncs nothing moves (the robot's clock is the
// Sync).
//
// Joint torque sensors (JointState τ^meas, status bit 5; on by default,
// VirtualRobotConfig::torque_sensor): each JointState reports the torque the
// plant really applied in its last step (ArmPlant::applied_torque_Nm: the
// command or the brake's PD hold, saturated at the plant's limits) read
// through iwpgpe::sim::TorqueSensor<double, 5> with its default parameters —
// offsets +0.08, −0.05, +0.10, −0.07, +0.04 N·m (joint order), Gaussian noise
// σ = 0.03 N·m, 0.01 N·m steps — seeded with torque_sensor_seed (default
// kDefaultTorqueSensorSeed = 19, fixed: the robot has no seed option), one
// reading per answered Sync. A reading beyond the field (±327.67 N·m) is
// clamped and flagged kJointReadingSaturated, as ψ and ψ̇ are. With the
// sensor off the valid bit is clear and the field 0 (the controller's "no
// torque measured" path).
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/port/can_transport.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"
#include "iwpgpe/port/cbi_send.hpp"
#include "iwpgpe/tasks/reaching_task.hpp"
#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_sim/torque_sensor.hpp"

namespace cbi {

namespace proto = iwpgpe::port::cbi;

/// The torque sensors' noise seed when none is given (fixed, so runs repeat).
inline constexpr std::uint64_t kDefaultTorqueSensorSeed = 19;

struct VirtualRobotConfig {
  std::uint32_t substeps = 1;                   ///< 1 ms plant steps per control cycle (period / 1 ms)
  bool gyro = false;                            ///< send Gyro frames (cart-pole task)
  std::uint32_t command_timeout_cycles = 20;    ///< 20 ms at 1 kHz
  std::uint32_t heartbeat_timeout_cycles = 50;  ///< 50 ms at 1 kHz
  std::uint32_t fault_every = 10;               ///< RobotFault status every 10 Syncs (100 Hz)
  double max_catch_up_s = 0.1;                  ///< at most this much plant time per Sync
  double brake_kp_Nm_rad = 300;
  double brake_kd_Nm_s_rad = 30;
  bool torque_sensor = true;                    ///< report τ^meas (status bit 5); false: no sensor, bit clear, field 0
  std::uint64_t torque_sensor_seed = kDefaultTorqueSensorSeed;  ///< TorqueSensor noise seed
};

struct VirtualRobotStats {
  std::uint64_t syncs = 0;
  std::uint64_t commands = 0;
  std::uint64_t heartbeats = 0;
  std::uint64_t states_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t braking_cycles = 0;
  std::uint64_t brake_engagements = 0;
  std::uint64_t plant_steps = 0;
  std::uint64_t saturated_readings = 0;
  std::uint64_t skipped_cycles = 0;   ///< Sync cycles jumped over (robot or bus was late)
};

class VirtualRobot {
 public:
  using Arm = iwpgpe::sim::ArmPlant<double>;
  using JointVector = Arm::JointVector;
  using TorqueSensor = iwpgpe::sim::TorqueSensor<double, Arm::kJoints>;

  /// Arm at rest at the task start posture, torque sensors (default
  /// parameters) restarted from c.torque_sensor_seed. Fails like
  /// ArmPlant::reset. O(1).
  iwpgpe::Status reset(const VirtualRobotConfig& c,
                       const JointVector& start_rad = iwpgpe::tasks::ReachingTask<double>::start_posture_rad()) noexcept {
    config_ = c;
    torque_Nm_.setZero();
    hold_rad_ = start_rad;
    const iwpgpe::Status s = torque_sensor_.configure(TorqueSensor::Params{}, c.torque_sensor_seed);
    if (s != iwpgpe::Status::kOk) { return s; }  // not with the default parameters
    return arm_.reset(start_rad, JointVector::Zero());
  }

  /// Handles one received frame; may send frames on `bus`. Never fails:
  /// malformed frames are counted by the decoder and ignored.
  void handle(const iwpgpe::port::CanFrame& f, iwpgpe::port::CanTransport& bus) noexcept {
    proto::Message m;
    if (decoder_.decode(f, m) != proto::CodecStatus::kOk) { return; }
    switch (m.id) {
      case proto::MessageId::kJointCommand: {
        ++stats_.commands;
        for (int i = 0; i < Arm::kJoints; ++i) { command_Nm_[i] = m.joint_command.torque_Nm[i]; }
        last_command_sync_ = syncs_seen_;
        have_command_ = true;
        break;
      }
      case proto::MessageId::kControllerHeartbeat:
        ++stats_.heartbeats;
        if (m.heartbeat.enable) {
          last_enable_sync_ = syncs_seen_;
          have_enable_ = true;
        } else {
          have_enable_ = false;  // an explicit "disable" stops at once
        }
        break;
      case proto::MessageId::kSync:
        on_sync(m.sync.cycle, bus);
        break;
      default:
        break;  // robot → controller frames (not expected with the filter)
    }
  }

  const Arm& arm() const noexcept { return arm_; }
  const VirtualRobotStats& stats() const noexcept { return stats_; }
  const proto::DecoderCounters& decoder_counters() const noexcept { return decoder_.counters(); }
  bool braking() const noexcept { return braking_; }

 private:
  void on_sync(std::uint32_t cycle, iwpgpe::port::CanTransport& bus) noexcept {
    ++stats_.syncs;
    std::uint32_t cycles = 1;
    if (have_sync_) {
      cycles = cycle - last_cycle_;  // wraps correctly
      if (cycles == 0 || cycles > 0x7FFFFFFFU) { return; }  // repeated or older Sync: ignore
      if (cycles > 1) { stats_.skipped_cycles += cycles - 1U; }
    }
    const double per_cycle_s = static_cast<double>(config_.substeps) * Arm::kStep_s;
    const auto max_cycles = static_cast<std::uint32_t>(std::ceil(config_.max_catch_up_s / per_cycle_s));
    if (cycles > max_cycles) { cycles = max_cycles; }
    if (have_sync_) {
      for (std::uint32_t c = 0; c < cycles; ++c) { step_one_cycle(); }
    }
    have_sync_ = true;
    last_cycle_ = cycle;
    send_state(cycle, bus);
  }

  void step_one_cycle() noexcept {
    ++syncs_seen_;
    const bool command_ok = have_command_ && syncs_seen_ - last_command_sync_ <= config_.command_timeout_cycles;
    const bool enable_ok = have_enable_ && syncs_seen_ - last_enable_sync_ <= config_.heartbeat_timeout_cycles;
    const bool brake = !(command_ok && enable_ok);
    if (brake && !braking_) {
      hold_rad_ = arm_.position_rad();
      ++stats_.brake_engagements;
    }
    braking_ = brake;
    if (brake) {
      ++stats_.braking_cycles;
      torque_Nm_ = config_.brake_kp_Nm_rad * (hold_rad_ - arm_.position_rad()) -
                   config_.brake_kd_Nm_s_rad * arm_.velocity_rad_s();
    } else {
      torque_Nm_ = command_Nm_;
    }
    for (std::uint32_t s = 0; s < config_.substeps; ++s) {
      (void)arm_.step(torque_Nm_);
      ++stats_.plant_steps;
    }
  }

  /// Clamps a reading into its field (±32767 raw), flagging saturation.
  static double saturate(double v, double scale, std::uint8_t& status) noexcept {
    const double lim = proto::kMaxRaw * scale;
    if (!(v <= lim && v >= -lim)) {
      status = static_cast<std::uint8_t>(status | proto::kJointReadingSaturated);
      return std::isnan(v) ? 0.0 : (v > 0 ? lim : -lim);
    }
    return v;
  }

  void send_state(std::uint32_t cycle, iwpgpe::port::CanTransport& bus) noexcept {
    proto::JointState st;
    st.cycle = static_cast<std::uint16_t>(cycle & 0xFFFFU);
    JointVector measured_Nm = JointVector::Zero();
    if (config_.torque_sensor) { torque_sensor_.measure(arm_.applied_torque_Nm(), measured_Nm); }
    for (int i = 0; i < Arm::kJoints; ++i) {
      std::uint8_t status = braking_ ? 0 : proto::kJointEnabled;
      st.position_rad[i] = saturate(arm_.position_rad()[i], proto::kPositionScale_rad, status);
      st.velocity_rad_s[i] = saturate(arm_.velocity_rad_s()[i], proto::kVelocityScale_rad_s, status);
      if (config_.torque_sensor) {
        st.torque_Nm[i] = saturate(measured_Nm[i], proto::kTorqueScale_Nm, status);
        status = static_cast<std::uint8_t>(status | proto::kJointTorqueValid);
      }
      if ((status & proto::kJointReadingSaturated) != 0) { ++stats_.saturated_readings; }
      st.joint_status[i] = status;
    }
    if (send(bus, st)) { ++stats_.states_sent; }
    if (config_.gyro) {
      proto::Gyro g;
      g.cycle = st.cycle;
      const auto w = arm_.hand_angular_velocity_local_rad_s();
      std::uint8_t ignored = 0;
      for (int a = 0; a < 3; ++a) { g.rate_rad_s[a] = saturate(w[a], proto::kGyroScale_rad_s, ignored); }
      (void)send(bus, g);
    }
    if (config_.fault_every > 0 && stats_.syncs % config_.fault_every == 0) {
      proto::RobotFault rf;
      rf.flags = braking_ ? proto::kRobotCommandTimeout : 0;
      (void)send(bus, rf);
    }
  }

  template <class M>
  bool send(iwpgpe::port::CanTransport& bus, const M& m) noexcept {
    if (proto::send_message(encoder_, bus, m) == proto::SendOutcome::kSent) { return true; }
    ++stats_.send_failures;  // an encode failure (a reading out of its field) counts here too
    return false;
  }

  VirtualRobotConfig config_;
  Arm arm_;
  TorqueSensor torque_sensor_;
  proto::Encoder encoder_;
  proto::Decoder decoder_;
  VirtualRobotStats stats_;
  JointVector command_Nm_ = JointVector::Zero();
  JointVector torque_Nm_ = JointVector::Zero();
  JointVector hold_rad_ = JointVector::Zero();
  std::uint64_t syncs_seen_ = 0;
  std::uint64_t last_command_sync_ = 0;
  std::uint64_t last_enable_sync_ = 0;
  std::uint32_t last_cycle_ = 0;
  bool have_sync_ = false;
  bool have_command_ = false;
  bool have_enable_ = false;
  bool braking_ = true;
};

}  // namespace cbi
