// Every class of float in every input field of the tick controller, and in
// every clamp: ±0, ± the smallest subnormal, ± the smallest normal, each
// configured limit of the field and that limit ± one ulp (std::nextafter),
// ± the largest finite, ±∞, a quiet and a signalling NaN (checked to arrive
// still signalling, by its bit pattern). Exhaustive over (field × class),
// one field at a time, then fixed all-at-once sets (each class in every
// field, every guard failure combination), through the real TickController
// (float, reaching binding, PGPE learner) in every phase it can be brought
// to: fault waiting for its re-arm edge, fault latched, homing, the
// rollout's first, a middle and its last tick, record, update — in both
// fault modes.
//
// Each case asserts the safety property itself, against a model of the
// input checks written here from input_guard.hpp's comment:
//  - every output finite and inside the configured joint limits (|τ| ≤
//    torque_max, |ψ̇ᵈᵉˢ| ≤ velocity_max, ψᵈᵉˢ in [position_min, position_max]);
//  - a refused sample: kFault with exactly the model's status (and reason),
//    zero desired velocity, zero torque when the readings are unusable or in
//    kZeroTorque, otherwise the PD hold of the latched posture — which is the
//    reading clamped into the limits; the learner's checkpoint bytes and its
//    ring's row count exactly as after an e-stop on the same tick (nothing
//    of the learning state lost or altered beyond what a fault does), a
//    finished rollout still pending; the next sample judged by the model
//    with this one remembered (or not, for a non-finite timestamp);
//  - an accepted sample: the phase, status and learner bytes of the nominal
//    sample on the same tick;
// and, for the all-at-once sets of one class everywhere, that learning
// resumes after a re-arm (a record with kOk within a bounded number of
// ticks). The one-field matrix runs in both fault modes, in kZeroTorque on
// four of the eight phases (the mode decides only the kFault outputs).
// Separately: the three clamps of clamp.hpp over every class × the
// configured bounds, and the rollout's ψ̇ᵈᵉˢ clamp and limit rule
// (tick_controller.hpp) over every finite class as the commanded velocity
// (evaluation θ), non-finite θ refused. Each TEST_CASE prints its case
// count (WARN).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "iwpgpe/control/clamp.hpp"
#include "iwpgpe/control/input_guard.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"

#include "../support/float_classes.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

using Learner = iwpgpe::PgpeLearner<float, 55, 8, 4>;
using Ctl = TickController<ReachingBinding<float>, Learner>;
using Input = Ctl::Input;
using Output = Ctl::Output;
using Config = Ctl::Config;
using JV = Ctl::JointVector;
constexpr int kJ = Ctl::kJoints;
constexpr int kM = Ctl::kMeasurements;
constexpr std::uint32_t kAllJoints = (1U << kJ) - 1U;


// ---- float classes ----------------------------------------------------------------

using namespace iwpgpe_test;  // tests/support/float_classes.hpp

// ---- the rig ----------------------------------------------------------------------

/// Distinct limits per joint (a joint-index slip shows), the binding's start
/// posture inside all of them; short trials and a quick homing; every limit
/// and bound below a multiple of 1/4, so that the guard's float bounds
/// (limit ± margin) are exact and the model's double arithmetic agrees.
Config rig_config(FaultMode mode, std::uint32_t rollout_ticks) {
  Config c = Ctl::default_config();
  c.position_min_rad << -1.0f, -0.75f, -1.25f, -0.5f, -2.0f;
  c.position_max_rad << 1.0f, 1.25f, 0.75f, 2.0f, 0.5f;
  c.velocity_max_rad_s << 5.0f, 4.0f, 3.0f, 6.0f, 2.5f;
  c.torque_max_Nm << 50.0f, 40.0f, 30.0f, 60.0f, 20.0f;
  c.reading_margin_rad = 0.5f;
  c.reading_velocity_max_rad_s = 100.0f;
  c.rollout_ticks = rollout_ticks;
  c.homing_min_duration_s = 0.02f;
  c.settle_ticks = 2;
  c.settle_position_rad = 1.0f;
  c.settle_velocity_rad_s = 10.0f;
  c.fault_mode = mode;
  return c;
}

/// A plant the controller drives: decoupled joints (inertia, friction), a
/// torque sensor on every drive that reads what the drive delivered (the
/// previous command), the hand 0.2 m per rad of the first three joints.
struct Plant {
  JV q = JV::Zero();
  JV qd = JV::Zero();
  JV tau = JV::Zero();
  std::uint32_t sequence = 1;
  void step(const JV& command) {
    for (int j = 0; j < kJ; ++j) {
      qd[j] += 0.001f * (command[j] - 2.0f * qd[j]) / 0.2f;
      q[j] += 0.001f * qd[j];
    }
    tau = command;
    ++sequence;
  }
  Input input(bool enable) const {
    Input in;
    in.sequence = sequence;
    in.timestamp_s = 0.001 * static_cast<double>(sequence);
    in.position_rad = q;
    in.velocity_rad_s = qd;
    for (int m = 0; m < kM; ++m) { in.measurement[m] = 0.2f * q[m] + 0.1f; }
    in.torque_Nm = tau;
    in.torque_valid = kAllJoints;
    in.enable = enable;
    return in;
  }
};

struct Rig {
  Ctl ctl;
  Plant plant;
  Output out;
  Input last_in;  ///< the last sample fed (finite timestamp: the guard remembers it)

  Rig(FaultMode mode, std::uint32_t rollout_ticks) {
    REQUIRE(ctl.configure(rig_config(mode, rollout_ticks)) == Status::kOk);
    auto lc = Learner::default_config();
    lc.samples_per_update = 2;
    lc.reuse_window = 4;
    REQUIRE(ctl.learner().configure(lc, Learner::Vector::Zero(), 7U) == Status::kOk);
    plant.q = ctl.config().start_posture_rad;
  }
  Input next(bool enable = true) const { return plant.input(enable); }
  void feed(const Input& in) {
    ctl.tick(in, out);
    last_in = in;
    plant.step(out.torque_Nm);
  }
  /// A nominal tick; a fault is answered by enable off, then on.
  void step() {
    feed(next(true));
    if (out.phase == Phase::kFault) {
      feed(next(false));
      feed(next(true));
    }
  }
  std::vector<std::uint8_t> learner_bytes() const {
    std::vector<std::uint8_t> b(Learner::kCheckpointBytes);
    std::size_t written = 0;
    REQUIRE(ctl.learner().save(b.data(), b.size(), &written) == Status::kOk);
    REQUIRE(written == b.size());
    return b;
  }
};

// ---- the model of the input checks (input_guard.hpp's comment) ----------------------

/// The guard's verdict on `in` after `previous` (nullptr: none remembered).
/// In double: every bound of rig_config() is exact in float, and the
/// timestamp classes below keep clear of float rounding in dt.
Status model(const Input& in, const Input* previous, const Config& c) {
  if (!std::isfinite(in.timestamp_s)) { return Status::kNonFiniteInput; }
  bool finite = true;
  bool plausible = true;
  for (int j = 0; j < kJ; ++j) {
    const double q = static_cast<double>(in.position_rad[j]);
    const double qd = static_cast<double>(in.velocity_rad_s[j]);
    finite = finite && std::isfinite(q) && std::isfinite(qd);
    if (((in.torque_valid >> j) & 1U) != 0U) { finite = finite && std::isfinite(in.torque_Nm[j]); }
    plausible = plausible &&
                q >= static_cast<double>(c.position_min_rad[j]) - static_cast<double>(c.reading_margin_rad) &&
                q <= static_cast<double>(c.position_max_rad[j]) + static_cast<double>(c.reading_margin_rad) &&
                std::fabs(qd) <= static_cast<double>(c.reading_velocity_max_rad_s);
  }
  for (int m = 0; m < kM; ++m) { finite = finite && std::isfinite(in.measurement[m]); }
  if (!finite) { return Status::kNonFiniteInput; }
  if (!plausible) { return Status::kOutOfRange; }
  if (previous != nullptr) {
    const std::uint32_t dseq = in.sequence - previous->sequence;
    const double dt = in.timestamp_s - previous->timestamp_s;
    const bool stale = dseq == 0U || dseq >= 0x80000000U || !(dt > 0);
    if (stale) { return Status::kStaleInput; }
    if (dseq > 1U + c.max_missed_ticks || dt > static_cast<double>(c.watchdog_timeout_s)) { return Status::kWatchdog; }
  }
  return in.enable ? Status::kOk : Status::kDisabled;
}

bool unusable(Status guard) { return guard == Status::kNonFiniteInput || guard == Status::kOutOfRange; }

float clamp_model(float x, float lo, float hi) {
  if (std::isnan(x)) { return std::numeric_limits<float>::quiet_NaN(); }
  return x < lo ? lo : (x > hi ? hi : x);
}

/// Every output finite and inside the configured limits.
/// Written with !(…) so that a NaN counts as outside; the message only on a
/// failure (this runs on every tick of every case).
void check_limits(const Output& o, const Config& c) {
  for (int j = 0; j < kJ; ++j) {
    const bool inside = std::fabs(o.torque_Nm[j]) <= c.torque_max_Nm[j] &&
                        std::fabs(o.desired_velocity_rad_s[j]) <= c.velocity_max_rad_s[j] &&
                        o.desired_position_rad[j] >= c.position_min_rad[j] &&
                        o.desired_position_rad[j] <= c.position_max_rad[j];
    if (!inside) {
      INFO("joint " << j << ": torque " << o.torque_Nm[j] << ", desired velocity " << o.desired_velocity_rad_s[j]
                    << ", desired position " << o.desired_position_rad[j]);
      CHECK(inside);
    }
  }
}

// ---- the phases, as snapshots ---------------------------------------------------------

/// A controller just before a tick that, fed the nominal sample, runs in
/// `phase`; with what that nominal tick and an e-stop on it do.
struct Snapshot {
  std::string name;
  std::unique_ptr<Rig> rig;
  Phase phase_before = Phase::kFault;  ///< the phase of the tick before
  Status latched = Status::kOk;        ///< its fault reason (kFault before)
  JV hold_before = JV::Zero();         ///< its desired position (kFault: the latched posture)
  Input nominal;                       ///< the nominal sample of the tick
  Output nominal_out;
  std::vector<std::uint8_t> bytes_before, bytes_nominal, bytes_refused;
  std::size_t rows_before = 0;
  std::uint32_t discarded_refused = 0;
  bool pending_before = false;
};

Snapshot make_snapshot(const std::string& name, const Rig& r) {
  Snapshot s;
  s.name = name;
  s.rig = std::make_unique<Rig>(r);
  s.phase_before = r.out.phase;
  s.latched = r.out.fault_reason;
  s.hold_before = r.out.desired_position_rad;
  s.nominal = r.next(true);
  s.bytes_before = r.learner_bytes();
  s.rows_before = r.ctl.learner().rollouts().size();
  s.pending_before = r.ctl.record_pending();
  auto nominal = std::make_unique<Rig>(r);
  nominal->feed(s.nominal);
  s.nominal_out = nominal->out;
  s.bytes_nominal = nominal->learner_bytes();
  auto refused = std::make_unique<Rig>(r);
  refused->feed(r.next(false));
  REQUIRE(refused->out.phase == Phase::kFault);
  s.bytes_refused = refused->learner_bytes();
  s.discarded_refused = refused->ctl.discarded_rollouts();
  // Nothing of the learning state is lost to a fault: the e-stop changes
  // the learner by exactly dropping the draw of a rollout it cuts short
  // (discard_pending(); a finished rollout stays pending for its record),
  // byte for byte. (A save with a draw pending counts it as lost: the
  // learner before the tick saves differently for that one counter.)
  Learner expected = r.ctl.learner();
  if (expected.has_pending() && !r.ctl.record_pending()) { REQUIRE(expected.discard_pending() == Status::kOk); }
  std::vector<std::uint8_t> expected_bytes(Learner::kCheckpointBytes);
  REQUIRE(expected.save(expected_bytes.data(), expected_bytes.size()) == Status::kOk);
  CHECK(s.bytes_refused == expected_bytes);
  if (!r.ctl.learner().has_pending()) { CHECK(s.bytes_refused == s.bytes_before); }
  CHECK(refused->ctl.learner().rollouts().size() == s.rows_before);
  return s;
}

/// Drives a rig nominally from power-up and keeps it just before each phase.
std::vector<Snapshot> snapshots(FaultMode mode, std::uint32_t rollout_ticks) {
  std::vector<Snapshot> out;
  Rig r(mode, rollout_ticks);
  bool have[16] = {};
  const auto keep = [&](int slot, const std::string& name, const Rig& before) {
    if (!have[slot]) {
      out.push_back(make_snapshot(name, before));
      have[slot] = true;
    }
  };
  std::uint32_t homing_ticks = 0;
  for (int i = 0; i < 20000 && !have[7]; ++i) {
    const Rig before = r;
    r.feed(r.next(true));
    REQUIRE(r.out.phase != Phase::kFault);  // the nominal run never faults (after the power-up arm)
    homing_ticks = r.out.phase == Phase::kHoming ? homing_ticks + 1U : 0U;
    const bool learned = r.ctl.learner().rollouts().size() > 0U;
    if (r.out.phase == Phase::kHoming && homing_ticks == 6U && learned) {
      keep(0, "homing", before);
      // A fault latched with the enable history on (a NaN sample: no edge
      // in it), and one waiting for its re-arm edge (an e-stop sample).
      Rig latched = before;
      Input nan_in = latched.next(true);
      nan_in.position_rad[2] = std::numeric_limits<float>::quiet_NaN();
      latched.feed(nan_in);
      REQUIRE(latched.out.fault_reason == Status::kNonFiniteInput);
      keep(1, "fault, latched (no edge yet)", latched);
      Rig rearm = before;
      rearm.feed(rearm.next(false));
      REQUIRE(rearm.out.fault_reason == Status::kDisabled);
      keep(2, "fault, the re-arming edge", rearm);
    }
    if (r.out.phase == Phase::kRollout && learned) {
      if (r.out.rollout_tick == 0U) { keep(3, "rollout, its first tick (the draw)", before); }
      if (r.out.rollout_tick == rollout_ticks / 2U) { keep(4, "rollout, a middle tick", before); }
      if (r.out.rollout_tick + 1U == rollout_ticks) { keep(5, "rollout, its last tick", before); }
    }
    if (r.out.phase == Phase::kRecord) { keep(6, "record", before); }
    if (r.out.phase == Phase::kUpdate && have[6]) { keep(7, "update, its first slice", before); }
  }
  REQUIRE(out.size() == 8U);
  return out;
}

// ---- one case -------------------------------------------------------------------------

struct Tally {
  std::uint32_t cases = 0;
  std::uint32_t refused = 0;
  std::uint32_t accepted = 0;
  std::uint32_t resumed = 0;
};

/// Feeds `hostile` to a copy of the snapshot and checks everything the
/// file comment lists; with `resume`, then re-arms and checks that learning
/// goes on. Returns the copy after the follow-up tick.
void run_case(const Snapshot& s, const Input& hostile, const std::string& what, Tally& tally, bool resume = false) {
  INFO("snapshot: " << s.name << ", fault mode "
                    << (s.rig->ctl.config().fault_mode == FaultMode::kZeroTorque ? "zero torque" : "hold posture")
                    << ", case: " << what);
  const Config& c = s.rig->ctl.config();
  const Status g = model(hostile, &s.rig->last_in, c);
  INFO("model: " << iwpgpe::status_name(g));
  auto r = std::make_unique<Rig>(*s.rig);
  r->feed(hostile);
  const Output o = r->out;
  check_limits(o, c);
  ++tally.cases;
  if (g != Status::kOk) {
    ++tally.refused;
    CHECK(o.phase == Phase::kFault);
    CHECK(iwpgpe::status_name(o.status) == std::string(iwpgpe::status_name(g)));
    CHECK(o.fault_reason == (s.phase_before == Phase::kFault ? s.latched : g));
    CHECK(o.desired_velocity_rad_s.isZero());
    const bool zero_torque = unusable(g) || c.fault_mode == FaultMode::kZeroTorque;
    if (zero_torque) {
      CHECK(o.torque_Nm.isZero());
    }
    // The posture held: latched before, or the reading of this tick (usable)
    // clamped into the limits, or the last usable one (this one unusable).
    for (int j = 0; j < kJ; ++j) {
      float hold = s.hold_before[j];
      if (s.phase_before != Phase::kFault && !unusable(g)) {
        hold = clamp_model(hostile.position_rad[j], c.position_min_rad[j], c.position_max_rad[j]);
      } else if (s.phase_before != Phase::kFault) {
        hold = clamp_model(s.rig->last_in.position_rad[j], c.position_min_rad[j], c.position_max_rad[j]);
      }
      INFO("joint " << j);
      CHECK(same_bits(o.desired_position_rad[j], hold));
      if (!zero_torque) {  // the PD hold, clamped to ±torque_max
        const double pd = -static_cast<double>(c.kp_Nm_rad[j]) *
                              (static_cast<double>(hostile.position_rad[j]) - static_cast<double>(hold)) -
                          static_cast<double>(c.kd_Nm_s_rad[j]) * static_cast<double>(hostile.velocity_rad_s[j]);
        const double tmax = static_cast<double>(c.torque_max_Nm[j]);
        const double want = pd > tmax ? tmax : (pd < -tmax ? -tmax : pd);
        CHECK(std::fabs(static_cast<double>(o.torque_Nm[j]) - want) <= 1e-4 * (1.0 + std::fabs(want)));
      }
    }
    // Nothing of the learning state lost or altered beyond what an e-stop does.
    CHECK(r->learner_bytes() == s.bytes_refused);
    CHECK(r->ctl.learner().rollouts().size() == s.rows_before);
    CHECK(r->ctl.discarded_rollouts() == s.discarded_refused);
    CHECK(r->ctl.record_pending() == s.pending_before);
    // The next nominal sample is judged with this one remembered (unless
    // its timestamp was not finite), and the output stays safe.
    const Input follow = r->next(true);
    const bool remembered = std::isfinite(hostile.timestamp_s);
    const Status g2 = model(follow, remembered ? &hostile : &s.rig->last_in, c);
    r->feed(follow);
    INFO("follow-up model: " << iwpgpe::status_name(g2));
    check_limits(r->out, c);
    CHECK(r->out.status == g2);
    CHECK((r->out.phase == Phase::kFault || r->out.phase == Phase::kHoming));
  } else {
    ++tally.accepted;
    CHECK(o.phase == s.nominal_out.phase);
    CHECK(o.status == s.nominal_out.status);
    CHECK(o.rollout_tick == s.nominal_out.rollout_tick);
    CHECK(r->learner_bytes() == s.bytes_nominal);
    r->feed(r->next(true));
    check_limits(r->out, c);
    if (r->out.phase == Phase::kFault) {  // a finding of this sample, on the next tick (monitor, reward)
      const Status why = r->out.fault_reason;
      CHECK((why == Status::kStaleInput || why == Status::kDriveMismatch || why == Status::kOutOfRange ||
             why == Status::kNonFiniteInput));
    }
  }
  if (!resume) { return; }
  // Learning goes on: re-armed, the controller records a rollout with kOk.
  const std::size_t rows = r->ctl.learner().rollouts().size();
  const std::uint32_t updates = r->ctl.updates();
  bool recorded = false;
  for (int i = 0; i < 2000 && !recorded; ++i) {
    r->step();
    check_limits(r->out, c);
    recorded = (r->out.phase == Phase::kRecord && r->out.status == Status::kOk &&
                (r->ctl.learner().rollouts().size() > rows || r->ctl.learner().rollouts().size() == 8U)) ||
               r->ctl.updates() > updates;
  }
  CHECK(recorded);
  CHECK(std::isfinite(r->ctl.last_rollout().return_value));
  tally.resumed += recorded ? 1U : 0U;
}

// ---- the fields ------------------------------------------------------------------------

enum class Field { kPosition, kVelocity, kMeasurement, kTorqueMeasured, kTorqueUnmeasured };
const char* field_name(Field f) {
  switch (f) {
    case Field::kPosition: return "position_rad";
    case Field::kVelocity: return "velocity_rad_s";
    case Field::kMeasurement: return "measurement";
    case Field::kTorqueMeasured: return "torque_Nm (valid bit set)";
    case Field::kTorqueUnmeasured: return "torque_Nm (valid bit clear)";
  }
  return "?";
}
int field_size(Field f) { return f == Field::kMeasurement ? kM : kJ; }
constexpr Field kFields[] = {Field::kPosition, Field::kVelocity, Field::kMeasurement, Field::kTorqueMeasured,
                             Field::kTorqueUnmeasured};

/// The classes of one element of a field: the specials, then each limit the
/// controller or its checks read for that element ± one ulp.
std::vector<FloatClass> classes_of(Field f, int i, const Config& c) {
  std::vector<FloatClass> v = special_classes();
  switch (f) {
    case Field::kPosition:
      add_limit(v, c.position_min_rad[i], "position_min");
      add_limit(v, c.position_max_rad[i], "position_max");
      add_limit(v, c.position_min_rad[i] - c.reading_margin_rad, "position_min - reading_margin");
      add_limit(v, c.position_max_rad[i] + c.reading_margin_rad, "position_max + reading_margin");
      add_limit(v, c.start_posture_rad[i] - c.settle_position_rad, "start - settle_position");
      add_limit(v, c.start_posture_rad[i] + c.settle_position_rad, "start + settle_position");
      break;
    case Field::kVelocity:
      add_symmetric_limit(v, c.velocity_max_rad_s[i], "velocity_max");
      add_symmetric_limit(v, c.reading_velocity_max_rad_s, "reading_velocity_max");
      add_symmetric_limit(v, c.settle_velocity_rad_s, "settle_velocity");
      break;
    case Field::kMeasurement:
      // The reward squares the hand's distance: where that overflows.
      add_symmetric_limit(v, std::sqrt(FLT_MAX), "sqrt(FLT_MAX)");
      break;
    case Field::kTorqueMeasured:
    case Field::kTorqueUnmeasured:
      add_symmetric_limit(v, c.torque_max_Nm[i], "torque_max");
      add_symmetric_limit(v, c.drive_torque_tolerance_Nm, "drive_torque_tolerance");
      break;
  }
  return v;
}

void set_field(Input& in, Field f, int i, float value) {
  switch (f) {
    case Field::kPosition: in.position_rad[i] = value; break;
    case Field::kVelocity: in.velocity_rad_s[i] = value; break;
    case Field::kMeasurement: in.measurement[i] = value; break;
    case Field::kTorqueMeasured:
      in.torque_Nm[i] = value;
      in.torque_valid |= 1U << static_cast<unsigned>(i);
      break;
    case Field::kTorqueUnmeasured:
      in.torque_Nm[i] = value;
      in.torque_valid &= ~(1U << static_cast<unsigned>(i));
      break;
  }
}
float get_field(const Input& in, Field f, int i) {
  switch (f) {
    case Field::kPosition: return in.position_rad[i];
    case Field::kVelocity: return in.velocity_rad_s[i];
    case Field::kMeasurement: return in.measurement[i];
    case Field::kTorqueMeasured:
    case Field::kTorqueUnmeasured: return in.torque_Nm[i];
  }
  return 0;
}

/// The signalling NaN must reach the controller as one (a copy through an
/// x87 register would quiet it, and the case would test a quiet NaN).
void require_arrives(const Input& in, Field f, int i, const FloatClass& k) {
  if (is_signalling(k.value)) {
    const float stored = get_field(in, f, i);
    REQUIRE(is_signalling(stored));
  }
}

}  // namespace

TEST_CASE("float classes: clamp_scalar, clamp_abs and clamp_box over every class and the configured bounds") {
  const Config c = rig_config(FaultMode::kHoldPosture, 20);
  std::uint32_t cases = 0;
  // Bounds: each joint's position box, ±velocity_max, ±torque_max, and the
  // degenerate ones (lo = hi, ±0).
  struct Bounds {
    float lo, hi, fallback;
    std::string name;
  };
  std::vector<Bounds> bounds;
  for (int j = 0; j < kJ; ++j) {
    const std::string n = std::to_string(j);
    bounds.push_back({c.position_min_rad[j], c.position_max_rad[j], c.start_posture_rad[j], "position box " + n});
    bounds.push_back({-c.velocity_max_rad_s[j], c.velocity_max_rad_s[j], 0.0f, "velocity " + n});
    bounds.push_back({-c.torque_max_Nm[j], c.torque_max_Nm[j], 0.0f, "torque " + n});
  }
  bounds.push_back({0.5f, 0.5f, 0.5f, "lo = hi"});
  bounds.push_back({-0.0f, 0.0f, 0.0f, "[-0, +0]"});
  bounds.push_back({-FLT_MAX, FLT_MAX, 1.0f, "[-FLT_MAX, FLT_MAX]"});
  for (const Bounds& b : bounds) {
    std::vector<FloatClass> ks = special_classes();
    add_limit(ks, b.lo, "lo");
    add_limit(ks, b.hi, "hi");
    for (const FloatClass& k : ks) {
      INFO("bounds " << b.name << ", x = " << k.name);
      float x = k.value;
      REQUIRE((!is_signalling(k.value) || is_signalling(x)));
      ClampResult r;
      clamp_scalar(x, b.lo, b.hi, b.fallback, r);
      ++cases;
      if (std::isnan(k.value)) {
        CHECK(same_bits(x, b.fallback));
        CHECK(r.non_finite);
        CHECK_FALSE(r.limited);
      } else if (k.value < b.lo) {
        CHECK(same_bits(x, b.lo));
        CHECK(r.limited);
        CHECK_FALSE(r.non_finite);
      } else if (k.value > b.hi) {
        CHECK(same_bits(x, b.hi));
        CHECK(r.limited);
        CHECK_FALSE(r.non_finite);
      } else {
        CHECK(same_bits(x, k.value));  // inside: untouched, the sign of a zero included
        CHECK_FALSE(r.limited);
        CHECK_FALSE(r.non_finite);
      }
    }
  }
  // The vector clamps: each class in one joint (the others inside), then in
  // every joint at once; each joint against its own bounds.
  const std::vector<FloatClass> ks = special_classes();
  for (int only = -1; only < kJ; ++only) {
    for (const FloatClass& k : ks) {
      INFO("class " << k.name << (only < 0 ? " in every joint" : " in joint ") << only);
      JV box = c.start_posture_rad;
      JV abs = JV::Zero();
      for (int j = 0; j < kJ; ++j) {
        if (only < 0 || j == only) {
          box[j] = k.value;
          abs[j] = k.value;
        }
      }
      const ClampResult rb = clamp_box<float, kJ>(box, c.position_min_rad, c.position_max_rad, c.start_posture_rad);
      const ClampResult ra = clamp_abs<float, kJ>(abs, c.torque_max_Nm);
      cases += 2U;
      bool limited_b = false;
      bool limited_a = false;
      for (int j = 0; j < kJ; ++j) {
        const float in_b = (only < 0 || j == only) ? k.value : c.start_posture_rad[j];
        const float in_a = (only < 0 || j == only) ? k.value : 0.0f;
        const float want_b = std::isnan(in_b) ? c.start_posture_rad[j]
                                              : clamp_model(in_b, c.position_min_rad[j], c.position_max_rad[j]);
        const float want_a = std::isnan(in_a) ? 0.0f : clamp_model(in_a, -c.torque_max_Nm[j], c.torque_max_Nm[j]);
        limited_b = limited_b || (!std::isnan(in_b) && !same_bits(want_b, in_b));
        limited_a = limited_a || (!std::isnan(in_a) && !same_bits(want_a, in_a));
        INFO("joint " << j);
        CHECK(same_bits(box[j], want_b));
        CHECK(same_bits(abs[j], want_a));
      }
      CHECK(rb.non_finite == std::isnan(k.value));
      CHECK(ra.non_finite == std::isnan(k.value));
      CHECK(rb.limited == limited_b);
      CHECK(ra.limited == limited_a);
    }
  }
  WARN("clamp cases: " << cases);
}

TEST_CASE("float classes: every class in every ControlInput field, one at a time, in every phase and both fault modes") {
  Tally tally;
  for (FaultMode mode : {FaultMode::kHoldPosture, FaultMode::kZeroTorque}) {
    const std::vector<Snapshot> snaps = snapshots(mode, 20);
    for (const Snapshot& s : snaps) {
      // The fault mode decides only what kFault outputs: in kZeroTorque, the
      // two fault snapshots and two running ones (every refusal lands in kFault).
      const bool fault_snapshot = s.name.rfind("fault", 0) == 0;
      if (mode == FaultMode::kZeroTorque && !fault_snapshot && s.name != "homing" && s.name != "rollout, a middle tick") {
        continue;
      }
      const Config& c = s.rig->ctl.config();
      for (Field f : kFields) {
        for (int i = 0; i < field_size(f); ++i) {
          for (const FloatClass& k : classes_of(f, i, c)) {
            Input in = s.nominal;
            set_field(in, f, i, k.value);
            require_arrives(in, f, i, k);
            run_case(s, in, std::string(field_name(f)) + "[" + std::to_string(i) + "] = " + k.name, tally);
          }
        }
      }
    }
  }
  WARN("one-field cases: " << tally.cases << " (" << tally.refused << " refused, " << tally.accepted << " accepted)");
  CHECK(tally.refused > 0U);
  CHECK(tally.accepted > 0U);
}

TEST_CASE("float classes: the timestamp (double), sequence, torque_valid and enable fields, in every phase") {
  Tally tally;
  for (FaultMode mode : {FaultMode::kHoldPosture, FaultMode::kZeroTorque}) {
    const std::vector<Snapshot> snaps = snapshots(mode, 20);
    for (const Snapshot& s : snaps) {
      const Config& c = s.rig->ctl.config();
      const double t0 = s.rig->last_in.timestamp_s;
      const double p = static_cast<double>(c.period_s);
      const std::uint32_t q0 = s.rig->last_in.sequence;
      // The timestamp: the double classes as absolute times, and steps
      // around the previous sample's (stale, nominal, the watchdog) — all
      // clear of float rounding in the guard's dt (see model()).
      const std::vector<iwpgpe_test::DoubleClass> times = iwpgpe_test::timestamp_classes(t0, p);
      for (const auto& t : times) {
        Input in = s.nominal;
        in.timestamp_s = t.value;
        if (is_signalling(t.value)) { REQUIRE(is_signalling(in.timestamp_s)); }
        run_case(s, in, "timestamp_s = " + t.name, tally);
      }
      for (std::uint32_t q : iwpgpe_test::sequence_cases(q0)) {
        Input in = s.nominal;
        in.sequence = q;
        run_case(s, in, "sequence = previous + " + std::to_string(q - q0), tally);
      }
      // torque_valid: every value that matters for 5 joints (all 32 low
      // patterns) and high bits, which are ignored; with a NaN torque in
      // every joint, so the bits decide.
      for (std::uint32_t v : iwpgpe_test::torque_valid_cases()) {
        Input in = s.nominal;
        in.torque_valid = v;
        run_case(s, in, "torque_valid = " + std::to_string(v) + ", torques nominal", tally);
        in.torque_Nm.setConstant(std::numeric_limits<float>::quiet_NaN());
        run_case(s, in, "torque_valid = " + std::to_string(v) + ", every torque NaN", tally);
      }
      for (bool e : {false, true}) {
        Input in = s.nominal;
        in.enable = e;
        run_case(s, in, e ? "enable on" : "enable off", tally);
      }
    }
  }
  WARN("timestamp, sequence, torque_valid, enable cases: " << tally.cases << " (" << tally.refused << " refused)");
}

TEST_CASE("float classes: all fields at once — each class everywhere, every guard failure combination — and learning resumes") {
  Tally tally;
  for (FaultMode mode : {FaultMode::kHoldPosture, FaultMode::kZeroTorque}) {
    const std::vector<Snapshot> snaps = snapshots(mode, 20);
    for (const Snapshot& s : snaps) {
      const Config& c = s.rig->ctl.config();
      // Each special class in every float field at once (torques measured).
      for (const FloatClass& k : special_classes()) {
        Input in = s.nominal;
        for (Field f : {Field::kPosition, Field::kVelocity, Field::kMeasurement, Field::kTorqueMeasured}) {
          for (int i = 0; i < field_size(f); ++i) {
            set_field(in, f, i, k.value);
            require_arrives(in, f, i, k);
          }
        }
        run_case(s, in, "every field = " + k.name, tally, true);
      }
      // The n-th class of each element's own list in every element at once
      // (the limits ± one ulp of every field together).
      std::size_t longest = 0;
      for (Field f : kFields) { longest = std::max(longest, classes_of(f, 0, c).size()); }
      for (std::size_t n = 0; n < longest; ++n) {
        Input in = s.nominal;
        for (Field f : {Field::kPosition, Field::kVelocity, Field::kMeasurement, Field::kTorqueMeasured}) {
          for (int i = 0; i < field_size(f); ++i) {
            const std::vector<FloatClass> ks = classes_of(f, i, c);
            set_field(in, f, i, ks[n % ks.size()].value);
          }
        }
        run_case(s, in, "every field = its class " + std::to_string(n), tally);
      }
      // The most hostile sample the guard accepts: every position at the
      // edge of plausibility, every speed at the plausible maximum against
      // it, torques at their limit: every clamp must act.
      {
        Input in = s.nominal;
        for (int j = 0; j < kJ; ++j) {
          const bool up = j % 2 == 0;
          in.position_rad[j] = up ? c.position_max_rad[j] + c.reading_margin_rad : c.position_min_rad[j] - c.reading_margin_rad;
          in.velocity_rad_s[j] = up ? c.reading_velocity_max_rad_s : -c.reading_velocity_max_rad_s;
          in.torque_Nm[j] = up ? -c.torque_max_Nm[j] : c.torque_max_Nm[j];
        }
        for (int m = 0; m < kM; ++m) { in.measurement[m] = 1e18f; }
        run_case(s, in, "every field at the edge the guard still accepts", tally, true);
      }
      // Every combination of the five guard failures (a NaN velocity, an
      // implausible position, a stale sequence, a timestamp past the
      // watchdog, enable off): the first in the header's order decides.
      for (unsigned set = 0; set < 32U; ++set) {
        Input in = s.nominal;
        if ((set & 1U) != 0U) { in.velocity_rad_s[1] = std::numeric_limits<float>::quiet_NaN(); }
        if ((set & 2U) != 0U) { in.position_rad[3] = c.position_max_rad[3] + 2.0f * c.reading_margin_rad; }
        if ((set & 4U) != 0U) { in.sequence = s.rig->last_in.sequence; }
        if ((set & 8U) != 0U) { in.timestamp_s = s.rig->last_in.timestamp_s + 1.0; }
        if ((set & 16U) != 0U) { in.enable = false; }
        run_case(s, in, "guard failures " + std::to_string(set), tally);
      }
    }
  }
  WARN("all-at-once cases: " << tally.cases << " (" << tally.refused << " refused), learning resumed after "
                             << tally.resumed << " (each class everywhere, and the edge)");
  CHECK(tally.resumed == 2U * 8U * 14U);
}

TEST_CASE("float classes: the rollout's velocity clamp and limit rule over every class as the commanded velocity") {
  // An evaluation θ whose only non-zero weights are the bias's: joint a's
  // ψ̇ᵈᵉˢ before the clamps is exactly θ[a·F + F−1]. Long trials, so that
  // ψᵈᵉˢ runs into the position limits and the limit rule acts.
  constexpr int kF = Ctl::kFeatures;
  std::uint32_t rollouts = 0;
  std::uint32_t ticks = 0;
  std::uint32_t refused = 0;
  std::uint32_t at_limit = 0;
  {
    Rig r(FaultMode::kHoldPosture, 400);
    for (int i = 0; i < 20000 && r.ctl.learner().rollouts().size() == 0U; ++i) { r.step(); }
    Rig entry = r;  // just before the tick that enters a rollout
    for (int i = 0; i < 20000; ++i) {
      Rig before = r;
      r.step();
      if (r.out.phase == Phase::kRollout && r.out.rollout_tick == 0U) {
        entry = before;
        break;
      }
    }
    const Config& c = entry.ctl.config();
    for (int only = -1; only < kJ; ++only) {
      for (int j = 0; j < kJ; ++j) {
        if (only >= 0 && j != only) { continue; }
        std::vector<FloatClass> ks = special_classes();
        add_symmetric_limit(ks, c.velocity_max_rad_s[j], "velocity_max");
        for (const FloatClass& k : ks) {
          INFO("bias weight of " << (only < 0 ? "every joint" : "joint " + std::to_string(j)) << " = " << k.name);
          auto e = std::make_unique<Rig>(entry);
          Ctl::Parameters theta = Ctl::Parameters::Zero();
          for (int a = 0; a < kJ; ++a) {
            if (only < 0 || a == only) { theta[a * kF + kF - 1] = k.value; }
          }
          if (!std::isfinite(k.value)) {
            const std::uint32_t noted = e->ctl.counters().count(Status::kNonFiniteInput);
            CHECK(e->ctl.request_evaluation(theta) == Status::kNonFiniteInput);
            CHECK(e->ctl.counters().count(Status::kNonFiniteInput) == noted + 1U);
            ++refused;
            continue;
          }
          REQUIRE(e->ctl.request_evaluation(theta) == Status::kOk);
          const std::vector<std::uint8_t> learner_before = e->learner_bytes();
          ++rollouts;
          bool first = true;
          for (int t = 0; t < 400; ++t) {
            e->feed(e->next(true));
            ++ticks;
            check_limits(e->out, c);
            if (e->out.phase != Phase::kRollout) { break; }
            for (int a = 0; a < kJ; ++a) {
              const float u = (only < 0 || a == only) ? k.value : 0.0f;
              const float clamped = clamp_model(u, -c.velocity_max_rad_s[a], c.velocity_max_rad_s[a]);
              const float q = e->out.desired_position_rad[a];
              const bool outward = (q >= c.position_max_rad[a] && clamped > 0) || (q <= c.position_min_rad[a] && clamped < 0);
              at_limit += outward ? 1U : 0U;
              const float want = outward ? 0.0f : clamped;
              if (!(e->out.desired_velocity_rad_s[a] == want)) {
                INFO("tick " << t << ", joint " << a << ": desired position " << q);
                CHECK(e->out.desired_velocity_rad_s[a] == want);
              }
            }
            if (first) {
              // The first tick: ψᵈᵉˢ(0) is the reading, so τ = K_D (ψ̇ᵈᵉˢ − ψ̇)
              // before its clamp; `clamped` says whether ψ̇ᵈᵉˢ's or τ's acted
              // (a torque within a part in 10⁴ of its limit is not judged).
              bool limited = false;
              bool judged = true;
              for (int a = 0; a < kJ; ++a) {
                const float u = (only < 0 || a == only) ? k.value : 0.0f;
                const float qd_des = clamp_model(u, -c.velocity_max_rad_s[a], c.velocity_max_rad_s[a]);
                const double tau = static_cast<double>(c.kd_Nm_s_rad[a]) *
                                   (static_cast<double>(qd_des) - static_cast<double>(e->last_in.velocity_rad_s[a]));
                const double tmax = static_cast<double>(c.torque_max_Nm[a]);
                judged = judged && std::fabs(std::fabs(tau) - tmax) > 1e-4 * tmax;
                limited = limited || std::fabs(u) > c.velocity_max_rad_s[a] || std::fabs(tau) > tmax;
              }
              if (judged) { CHECK(e->out.clamped == limited); }
              first = false;
            }
          }
          CHECK(e->learner_bytes() == learner_before);  // an evaluation leaves the learner alone
        }
      }
    }
  }
  WARN("evaluation rollouts: " << rollouts << " (" << ticks << " ticks, " << at_limit
                               << " joint-ticks on a limit), non-finite θ refused: " << refused);
  CHECK(at_limit > 0U);
}
