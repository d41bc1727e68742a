// The CB-i controller loop (targets/cbi-controller/controller_loop.hpp)
// against the virtual robot (targets/virtual-cbi/virtual_robot.hpp) over a
// socketpair seam carrying struct canfd_frame datagrams — the same bytes a
// CAN_RAW socket exchanges — in lockstep: Sync out, the robot answers, the
// tick runs, the command goes out. No real time, so the run is exact and
// fast; the real-time processes run the same two classes over vcan0 in the
// VM test (tests/vm).
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "controller_loop.hpp"
#include "iwpgpe/port/socketcan_transport.hpp"
#include "virtual_robot.hpp"

namespace {

namespace port = iwpgpe::port;
namespace proto = iwpgpe::port::cbi;

/// A transport whose sends can be refused (kWouldBlock, the frame not sent:
/// a full transmit queue, an outage); receives pass through.
class RefusingBus final : public port::CanTransport {
 public:
  explicit RefusingBus(port::CanTransport& inner) : inner_(inner) {}
  bool refuse = false;
  std::uint64_t refused = 0;
  port::TransportStatus send(const port::CanFrame& f) noexcept override {
    if (refuse) {
      ++refused;
      return port::TransportStatus::kWouldBlock;
    }
    return inner_.send(f);
  }
  port::TransportStatus receive(port::CanFrame& out, std::int64_t timeout_ns) noexcept override {
    return inner_.receive(out, timeout_ns);
  }
  const port::TransportCounters& counters() const noexcept override { return inner_.counters(); }

 private:
  port::CanTransport& inner_;
};

template <class Task>
struct Rig {
  using Loop = cbi::ControllerLoop<Task>;
  std::unique_ptr<Loop> loop = std::make_unique<Loop>();
  std::unique_ptr<cbi::VirtualRobot> robot = std::make_unique<cbi::VirtualRobot>();
  port::SocketCanTransport controller_bus;
  port::SocketCanTransport robot_bus;
  RefusingBus controller_tx{controller_bus};  // what the loop sends and receives through
  RefusingBus robot_tx{robot_bus};            // what the robot sends and receives through
  std::uint32_t cycle = 0;
  bool robot_frozen = false;
  std::vector<double> evaluations;  // mean-policy returns, index = updates before the trial
  std::uint64_t commands_outside_limits = 0;

  explicit Rig(std::uint64_t seed = 1, bool torque_sensor = true) {
    int sv[2] = {-1, -1};
    REQUIRE(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv) == 0);
    port::SocketCanOptions co;
    for (auto id : {proto::MessageId::kRobotFault, proto::MessageId::kJointState, proto::MessageId::kGyro}) {
      REQUIRE(co.add_filter(static_cast<std::uint32_t>(id)));
    }
    port::SocketCanOptions ro;
    for (auto id : {proto::MessageId::kControllerHeartbeat, proto::MessageId::kSync, proto::MessageId::kJointCommand}) {
      REQUIRE(ro.add_filter(static_cast<std::uint32_t>(id)));
    }
    REQUIRE(controller_bus.adopt(sv[0], co) == port::TransportStatus::kOk);
    REQUIRE(robot_bus.adopt(sv[1], ro) == port::TransportStatus::kOk);
    cbi::LoopConfig lc;
    REQUIRE(loop->configure(Loop::default_config(0.001), lc, seed) == iwpgpe::Status::kOk);
    cbi::VirtualRobotConfig rc;
    rc.gyro = Task::kNeedsGyro;
    rc.torque_sensor = torque_sensor;
    REQUIRE(robot->reset(rc) == iwpgpe::Status::kOk);
  }

  void drain_robot() {
    if (robot_frozen) { return; }
    port::CanFrame f;
    while (robot_tx.receive(f, 0) == port::TransportStatus::kOk) { robot->handle(f, robot_tx); }
  }

  cbi::Progress step() {
    drain_robot();  // the previous cycle's command
    loop->begin_cycle(controller_tx, cycle);
    drain_robot();  // Sync → JointState (and Gyro)
    const cbi::Progress p = loop->finish_cycle(controller_tx, 0);
    ++cycle;
    const auto& out = loop->last_output();
    const auto& c = loop->controller().config();
    for (int i = 0; i < 5; ++i) {
      const bool inside = out.desired_position_rad[i] >= c.position_min_rad[i] &&
                          out.desired_position_rad[i] <= c.position_max_rad[i] &&
                          std::fabs(out.desired_velocity_rad_s[i]) <= c.velocity_max_rad_s[i] &&
                          std::fabs(out.torque_Nm[i]) <= c.torque_max_Nm[i];
      if (!inside) { ++commands_outside_limits; }
    }
    if (p.evaluation) {
      evaluations.resize(p.updates + 1U, std::nan(""));
      evaluations[p.updates] = p.return_value;
    }
    return p;
  }

  /// Runs until `updates` updates and the evaluation after the last one, at
  /// most max_cycles cycles. True if reached.
  bool run_until(std::uint32_t updates, std::uint64_t max_cycles = 200000) {
    for (std::uint64_t i = 0; i < max_cycles; ++i) {
      const cbi::Progress p = step();
      if (p.evaluation && p.updates >= updates) { return true; }
    }
    return false;
  }
};

// A transport that keeps what is sent (the robot's answers) and never receives.
struct CaptureBus final : port::CanTransport {
  std::vector<port::CanFrame> sent;
  port::TransportCounters c;
  port::TransportStatus send(const port::CanFrame& f) noexcept override {
    sent.push_back(f);
    return port::TransportStatus::kOk;
  }
  port::TransportStatus receive(port::CanFrame&, std::int64_t) noexcept override {
    return port::TransportStatus::kTimeout;
  }
  const port::TransportCounters& counters() const noexcept override { return c; }
};

// Drives a VirtualRobot frame by frame: a command and an enabling heartbeat
// before every Sync after the first `brake_syncs`; returns per Sync the
// JointState it answered and the torque its plant applied in the last step.
struct TorqueRun {
  std::vector<proto::JointState> states;
  std::vector<Eigen::Matrix<double, 5, 1>> applied_Nm;
};
TorqueRun run_robot(bool torque_sensor, std::uint64_t seed, int syncs, int brake_syncs) {
  cbi::VirtualRobot robot;
  cbi::VirtualRobotConfig rc;
  rc.torque_sensor = torque_sensor;
  rc.torque_sensor_seed = seed;
  REQUIRE(robot.reset(rc) == iwpgpe::Status::kOk);
  proto::Encoder enc;
  proto::Decoder dec;
  CaptureBus bus;
  TorqueRun run;
  for (int k = 0; k < syncs; ++k) {
    port::CanFrame f;
    if (k >= brake_syncs) {
      proto::JointCommand cmd;
      for (int j = 0; j < 5; ++j) { cmd.torque_Nm[j] = (j % 2 == 0 ? 1.0 : -1.0) * (0.5 + 0.3 * j) * std::sin(0.01 * k); }
      REQUIRE(enc.encode(cmd, f) == proto::CodecStatus::kOk);
      robot.handle(f, bus);
      REQUIRE(enc.encode(proto::ControllerHeartbeat{true, 2, 0, 0}, f) == proto::CodecStatus::kOk);
      robot.handle(f, bus);
    }
    REQUIRE(enc.encode(proto::Sync{static_cast<std::uint32_t>(k)}, f) == proto::CodecStatus::kOk);
    robot.handle(f, bus);
    run.applied_Nm.push_back(robot.arm().applied_torque_Nm());
    bool answered = false;
    for (const port::CanFrame& out : bus.sent) {
      proto::Message m;
      REQUIRE(dec.decode(out, m) == proto::CodecStatus::kOk);
      if (m.id == proto::MessageId::kJointState) {
        run.states.push_back(m.joint_state);
        answered = true;
      }
    }
    REQUIRE(answered);
    bus.sent.clear();
  }
  return run;
}

}  // namespace

TEST_CASE("the virtual robot's torque sensors report the applied torque (offset, noise, 0.01 N·m), or nothing when off",
          "[port][loop]") {
  const int kSyncs = 2000;
  const int kBrake = 100;  // the first 100 Syncs without commands: the brake's PD hold is what is applied
  const TorqueRun on = run_robot(true, cbi::kDefaultTorqueSensorSeed, kSyncs, kBrake);
  const auto offsets = iwpgpe::sim::TorqueSensor<double, 5>::default_offsets();
  double sum[5] = {};
  double sum_sq[5] = {};
  double worst = 0;
  double moved = 0;
  for (int k = 0; k < kSyncs; ++k) {
    const proto::JointState& s = on.states[static_cast<std::size_t>(k)];
    for (int j = 0; j < 5; ++j) {
      INFO("sync " << k << " joint " << j);
      REQUIRE((s.joint_status[j] & proto::kJointTorqueValid) != 0);
      CHECK((s.joint_status[j] & proto::kJointReadingSaturated) == 0);
      const double e = s.torque_Nm[j] - on.applied_Nm[static_cast<std::size_t>(k)][j] - offsets[j];
      sum[j] += e;
      sum_sq[j] += e * e;
      worst = std::max(worst, std::fabs(e));
      moved = std::max(moved, std::fabs(on.applied_Nm[static_cast<std::size_t>(k)][j]));
      CHECK(std::fabs(s.torque_Nm[j] / proto::kTorqueScale_Nm - std::round(s.torque_Nm[j] / proto::kTorqueScale_Nm)) < 1e-6);
    }
  }
  INFO("worst |tau_meas - applied - offset| " << worst << " N·m, largest |applied| " << moved << " N·m");
  CHECK(moved > 1.0);           // commands (and the brake's hold) were applied, not zero
  CHECK(worst < 5 * 0.03 + 0.01);  // 5 sigma + one quantisation step
  for (int j = 0; j < 5; ++j) {
    const double mean = sum[j] / kSyncs;
    const double sd = std::sqrt(sum_sq[j] / kSyncs - mean * mean);
    INFO("joint " << j << ": mean error " << mean << " N·m, sd " << sd << " N·m");
    CHECK(std::fabs(mean) < 0.005);              // the offset is the documented one (sigma / sqrt(n) = 0.0007)
    CHECK(sd == Approx(0.03).margin(0.004));     // noise 0.03 N·m (+ the 0.01 N·m steps' 0.003)
  }
  // Deterministic per seed; another seed, other noise.
  const TorqueRun again = run_robot(true, cbi::kDefaultTorqueSensorSeed, 50, 10);
  const TorqueRun on50 = run_robot(true, cbi::kDefaultTorqueSensorSeed, 50, 10);
  const TorqueRun other = run_robot(true, 7, 50, 10);
  int differ = 0;
  for (int k = 0; k < 50; ++k) {
    for (int j = 0; j < 5; ++j) {
      CHECK(again.states[static_cast<std::size_t>(k)].torque_Nm[j] == on50.states[static_cast<std::size_t>(k)].torque_Nm[j]);
      differ += again.states[static_cast<std::size_t>(k)].torque_Nm[j] != other.states[static_cast<std::size_t>(k)].torque_Nm[j];
    }
  }
  CHECK(differ > 100);
  // Off: no valid bit, the field 0, for every joint and Sync.
  const TorqueRun off = run_robot(false, cbi::kDefaultTorqueSensorSeed, 300, 100);
  for (const proto::JointState& s : off.states) {
    for (int j = 0; j < 5; ++j) {
      CHECK((s.joint_status[j] & proto::kJointTorqueValid) == 0);
      CHECK(s.torque_Nm[j] == 0.0);
    }
  }
}

TEST_CASE("with the robot's torque sensors off (torque_valid 0), the controller still learns over the seam",
          "[port][loop]") {
  Rig<cbi::ReachingMeasurement> rig(1, false);
  REQUIRE(rig.run_until(1));
  CHECK(rig.loop->controller().updates() == 1U);
  CHECK(rig.loop->stats().missed_states == 0U);
  CHECK(rig.loop->decoder_counters().malformed() == 0U);
  CHECK(rig.commands_outside_limits == 0U);
}

TEST_CASE("over the seam, the controller learns reaching from the virtual CB-i", "[port][loop]") {
  Rig<cbi::ReachingMeasurement> rig;
  // 20 learning trials (whole updates of the default's N), a mean-policy
  // evaluation after each update.
  const std::uint32_t n = rig.loop->controller().learner().config().samples_per_update;
  const std::uint32_t updates = (20U + n - 1U) / n;
  REQUIRE(rig.run_until(updates, 400000));
  const auto& s = rig.loop->stats();
  const auto& ctl = rig.loop->controller();
  INFO("cycles " << s.cycles << " evaluations " << rig.evaluations.size());
  CHECK(ctl.updates() == updates);
  CHECK(ctl.rollouts_completed() >= updates * n + updates + 1U);  // learning rollouts + evaluations
  CHECK(s.missed_states == 0U);
  CHECK(s.safe_stops == 0U);
  CHECK(rig.loop->decoder_counters().malformed() == 0U);
  CHECK(rig.robot->decoder_counters().malformed() == 0U);
  CHECK(rig.commands_outside_limits == 0U);
  REQUIRE(rig.evaluations.size() == updates + 1U);
  double best_after = -1e300;
  for (std::size_t k = 1; k < rig.evaluations.size(); ++k) { best_after = std::max(best_after, rig.evaluations[k]); }
  INFO("mean-policy return before learning " << rig.evaluations[0] << ", best after " << best_after);
  CHECK(rig.evaluations[0] > 0);
  CHECK(best_after > 10 * rig.evaluations[0]);  // it learned to move the hand towards the target
}

TEST_CASE("over the seam, the cart-pole runs in the controller from the gyro frames", "[port][loop]") {
  Rig<cbi::CartPoleMeasurement> rig;
  REQUIRE(rig.run_until(1));
  const auto& s = rig.loop->stats();
  CHECK(s.missed_gyro == 0U);
  CHECK(s.missed_states == 0U);
  CHECK(rig.loop->controller().updates() == 1U);
  CHECK(rig.commands_outside_limits == 0U);
  // The virtual cart-pole moved: a return different from the hanging pole's.
  REQUIRE(rig.evaluations.size() == 2U);
  CHECK(rig.evaluations[0] != rig.evaluations[1]);
}

TEST_CASE("states that stop arriving give a safe stop, when they return, learning resumes", "[port][loop]") {
  Rig<cbi::ReachingMeasurement> rig;
  REQUIRE(rig.run_until(1));
  // Freeze the robot mid-run for 300 cycles: no JointState arrives.
  rig.robot_frozen = true;
  for (int i = 0; i < 300; ++i) { rig.step(); }
  const auto& s = rig.loop->stats();
  CHECK(s.safe_stops == 1U);
  CHECK(rig.loop->safe_stopped());
  CHECK(rig.loop->controller().phase() == cbi::Phase::kFault);
  CHECK(s.safe_stop_cycles == 300U - 10U + 1U);  // from the stale_cycles-th missing state on
  CHECK(rig.commands_outside_limits == 0U);
  const std::uint32_t discarded = rig.loop->controller().discarded_rollouts();
  rig.robot_frozen = false;
  REQUIRE(rig.run_until(3));
  CHECK(s.resumptions == 1U);
  CHECK(s.rearms >= 1U);
  CHECK_FALSE(rig.loop->safe_stopped());
  CHECK(rig.loop->controller().updates() == 3U);
  CHECK(rig.loop->controller().discarded_rollouts() <= discarded + 1U);  // at most the rollout in progress
  CHECK(rig.commands_outside_limits == 0U);
}

TEST_CASE("malformed frames on the bus are rejected and counted while control goes on", "[port][loop]") {
  Rig<cbi::ReachingMeasurement> rig;
  port::CanFrame good;
  proto::Encoder enc;
  proto::JointState st;
  REQUIRE(enc.encode(st, good) == proto::CodecStatus::kOk);
  std::uint32_t bad_crc = 0, wrong_length = 0, unknown = 0;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    if (i % 7 == 3) {  // a JointState with one payload bit flipped: bad CRC
      port::CanFrame f = good;
      f.data[4 + i % 44] = static_cast<std::uint8_t>(f.data[4 + i % 44] ^ (1U << (i % 8)));
      REQUIRE(rig.robot_bus.send(f) == port::TransportStatus::kOk);
      ++bad_crc;
    }
    if (i % 11 == 5) {  // a Gyro-ID frame with the wrong length
      port::CanFrame f = good;
      f.id = static_cast<std::uint32_t>(proto::MessageId::kGyro);
      f.length = 8;
      REQUIRE(rig.robot_bus.send(f) == port::TransportStatus::kOk);
      ++wrong_length;
    }
    if (i % 13 == 7) {  // an ID nobody listens to: the transport's filter drops it
      port::CanFrame f = good;
      f.id = 0x555;
      REQUIRE(rig.robot_bus.send(f) == port::TransportStatus::kOk);
      ++unknown;
    }
    rig.step();
  }
  const auto& d = rig.loop->decoder_counters();
  using CS = proto::CodecStatus;
  CHECK(d.rejected[static_cast<int>(CS::kBadCrc)] == bad_crc);
  CHECK(d.rejected[static_cast<int>(CS::kWrongLength)] == wrong_length);
  CHECK(rig.controller_bus.counters().filtered_out == unknown);
  CHECK(rig.loop->stats().missed_states == 0U);
  CHECK(rig.loop->stats().safe_stops == 0U);
  // 20 s of control; a trial is about 2.2 s: the 1 s rollout, the homing
  // that confirms it, its record and the short homing before the next one.
  CHECK(rig.loop->controller().rollouts_completed() >= 8U);
  CHECK(rig.commands_outside_limits == 0U);
}

// PROTOCOL.md: the rolling counter is "+1 mod 256 per frame sent on that ID".
// A frame the transport refused was not sent, so it must not use up a
// counter value: after a send outage the receiver must see every ID go on
// by exactly 1 — no frames counted lost, no counter jump rejected.
// Outages of 2 cycles (would look like 2 lost frames) and of 60 (a
// counter jump: frames rejected until the receiver re-synchronises), first
// on the controller's sends, then on the robot's.
TEST_CASE("frames the transport refused do not advance the E2E counters: no loss or jump seen after an outage",
          "[port][loop]") {
  Rig<cbi::ReachingMeasurement> rig;
  using CS = proto::CodecStatus;
  for (int i = 0; i < 300; ++i) { rig.step(); }
  for (RefusingBus* side : {&rig.controller_tx, &rig.robot_tx}) {
    for (const int outage : {2, 60}) {
      side->refuse = true;
      for (int i = 0; i < outage; ++i) { rig.step(); }
      side->refuse = false;
      for (int i = 0; i < 300; ++i) { rig.step(); }
    }
  }
  INFO("refused: controller " << rig.controller_tx.refused << ", robot " << rig.robot_tx.refused);
  CHECK(rig.controller_tx.refused >= 62U);  // a Sync every cycle, and heartbeats, commands
  CHECK(rig.robot_tx.refused >= 62U);            // a JointState per Sync
  CHECK(rig.loop->stats().send_failures == rig.controller_tx.refused);
  CHECK(rig.robot->stats().send_failures == rig.robot_tx.refused);
  const auto& at_robot = rig.robot->decoder_counters();
  const auto& at_controller = rig.loop->decoder_counters();
  CHECK(at_robot.frames_lost == 0U);
  CHECK(at_robot.rejected[static_cast<int>(CS::kCounterJump)] == 0U);
  CHECK(at_robot.malformed() == 0U);
  CHECK(at_controller.frames_lost == 0U);
  CHECK(at_controller.rejected[static_cast<int>(CS::kCounterJump)] == 0U);
  CHECK(at_controller.malformed() == 0U);
  CHECK(rig.loop->stats().safe_stops == 2U);  // the two long outages (no Sync, or no state, for 60 cycles)
  CHECK(rig.loop->stats().resumptions == 2U);
}
