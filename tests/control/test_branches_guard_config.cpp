// The control layer's configuration and helpers on the edges the other
// tests leave: every range-checked field of ControllerConfig just outside
// its range (C++ side, double: the C ABI's tests break the float one
// through iwpgpe_config), a FaultMode outside the enum, ClampResult's
// merge of a NaN finding, and the per-feature exploration's failures and
// medians (issue 32, deliverable 1: every branch of
// lib/include/iwpgpe/control/ taken; ctest control:branches:*).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "iwpgpe/control/clamp.hpp"
#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"

using iwpgpe::FeatureGroup;
using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

using Config5 = ControllerConfig<double, 5>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One value per row of the controller schema that its range refuses:
// CLOSED [lo, hi]: the doubles next to lo and hi outside, NaN, ±∞; LO_OPEN
// (lo, hi]: lo itself, the double above hi, NaN; a per-joint row on one
// joint; U32: lo − 1 and hi + 1 where they exist; the enum: values that are
// no enumerator. Rows checked by hand in validate() (HAND) and unchecked
// ones (ANY, BOOL) are below the table. Read in ControllerConfig's scope,
// as the rows' bounds are.
struct OutOfRange : Config5 {
  struct Case {
    std::string field;
    std::function<void(Config5&)> apply;
  };
  std::vector<Case> cases;

  template <class Get>
  void real_values(const std::string& name, Get get, std::initializer_list<double> values) {
    for (double v : values) {
      cases.push_back({name + " = " + std::to_string(v), [get, v](Config5& c) { get(c) = v; }});
    }
  }
  template <class Get>
  void joint_values(const std::string& name, Get get, std::initializer_list<double> values) {
    for (double v : values) {
      cases.push_back({name + "[2] = " + std::to_string(v), [get, v](Config5& c) { get(c)[2] = v; }});
    }
  }
  template <class Get>
  void add_REAL_CLOSED(const char* n, Get g, double lo, double hi) {
    real_values(n, g, {std::nextafter(lo, -kInf), std::nextafter(hi, kInf), kNaN, kInf, -kInf});
  }
  template <class Get>
  void add_REAL_LO_OPEN(const char* n, Get g, double lo, double hi) {
    real_values(n, g, {lo, std::nextafter(hi, kInf), kNaN, kInf, -kInf});
  }
  template <class Get>
  void add_JOINTS_CLOSED(const char* n, Get g, double lo, double hi) {
    joint_values(n, g, {std::nextafter(lo, -kInf), std::nextafter(hi, kInf), kNaN, kInf, -kInf});
  }
  template <class Get>
  void add_JOINTS_LO_OPEN(const char* n, Get g, double lo, double hi) {
    joint_values(n, g, {lo, std::nextafter(hi, kInf), kNaN, kInf, -kInf});
  }
  template <class Get>
  void add_U32_CLOSED(const char* n, Get g, std::uint64_t lo, std::uint64_t hi) {
    const std::string name = n;
    if (lo > 0U) {
      cases.push_back({name + " = lo - 1", [g, lo](Config5& c) { g(c) = static_cast<std::uint32_t>(lo - 1U); }});
    }
    if (hi < UINT32_MAX) {
      cases.push_back({name + " = hi + 1", [g, hi](Config5& c) { g(c) = static_cast<std::uint32_t>(hi + 1U); }});
    }
  }
  template <class Get>
  void add_FAULT_MODE_ENUM(const char* n, Get g, int, int) {
    for (int v : {2, 3, 127, 255}) {
      cases.push_back({std::string(n) + " = " + std::to_string(v),
                       [g, v](Config5& c) { g(c) = static_cast<FaultMode>(v); }});
    }
  }
  template <class Get, class L, class H>
  void add_REAL_HAND(const char*, Get, L, H) {}
  template <class Get, class L, class H>
  void add_JOINTS_HAND(const char*, Get, L, H) {}
  template <class Get, class L, class H>
  void add_U32_ANY(const char*, Get, L, H) {}
  template <class Get, class L, class H>
  void add_BOOL_ANY(const char*, Get, L, H) {}

  OutOfRange() {
#define IWPGPE_OUT_OF_RANGE_ROW_(name, kind, def, range, lo, hi, ...) \
  add_##kind##_##range(#name, [](Config5& c) -> auto& { return c.name; }, lo, hi);
    IWPGPE_CONTROLLER_TABLE(IWPGPE_OUT_OF_RANGE_ROW_)
#undef IWPGPE_OUT_OF_RANGE_ROW_
    // The rows validate() checks by hand, and its cross-field conditions.
    cases.push_back({"start_posture_rad above position_max_rad",
                     [](Config5& c) { c.start_posture_rad[1] = std::nextafter(c.position_max_rad[1], kInf); }});
    cases.push_back({"start_posture_rad below position_min_rad",
                     [](Config5& c) { c.start_posture_rad[4] = std::nextafter(c.position_min_rad[4], -kInf); }});
    cases.push_back({"start_posture_rad NaN", [](Config5& c) { c.start_posture_rad[0] = kNaN; }});
    cases.push_back({"position_min_rad == position_max_rad", [](Config5& c) {
                       c.position_min_rad[3] = 0.0;
                       c.position_max_rad[3] = 0.0;
                       c.start_posture_rad[3] = 0.0;
                     }});
    cases.push_back({"watchdog_timeout_s == period_s", [](Config5& c) { c.watchdog_timeout_s = c.period_s; }});
    cases.push_back({"watchdog_timeout_s above kMaxDuration_s",
                     [](Config5& c) { c.watchdog_timeout_s = std::nextafter(kMaxDuration_s, kInf); }});
    cases.push_back({"watchdog_timeout_s NaN", [](Config5& c) { c.watchdog_timeout_s = kNaN; }});
    cases.push_back({"a homing path longer than kMaxHomingTicks", [](Config5& c) {
                       c.period_s = kMinPeriod_s;
                       c.homing_min_duration_s = kMaxDuration_s;
                     }});
  }
};

}  // namespace

TEST_CASE("ControllerConfig::validate refuses every checked field just outside its range, and each cross-field rule") {
  const Config5 base{};
  REQUIRE(base.validate() == Status::kOk);
  const auto rows = std::make_unique<OutOfRange>();
  CHECK(rows->cases.size() > 100U);  // the table expanded (30 rows; 5 values per real one)
  for (const auto& k : rows->cases) {
    CAPTURE(k.field);
    Config5 c = base;
    k.apply(c);
    CHECK(c.validate() == Status::kInvalidConfig);
  }
  // The bounds themselves are inside (a CLOSED lower bound, a LO_OPEN upper one).
  Config5 c = base;
  c.kp_Nm_rad.setConstant(0.0);
  c.kd_Nm_s_rad.setConstant(Config5::kMaxDamping_Nm_s_rad);
  c.torque_max_Nm.setConstant(Config5::kMaxTorque_Nm);
  c.discount = 1.0;
  c.max_missed_ticks = Config5::kMaxMissedTicks;
  c.rollout_ticks = Config5::kMaxRolloutTicks;
  CHECK(c.validate() == Status::kOk);
}

TEST_CASE("a FaultMode outside the enum is not declared, and a controller refuses it and keeps its configuration") {
  CHECK(declared(FaultMode::kHoldPosture));
  CHECK(declared(FaultMode::kZeroTorque));
  CHECK_FALSE(declared(static_cast<FaultMode>(2)));
  CHECK_FALSE(declared(static_cast<FaultMode>(255)));
  using Ctl = TickController<ReachingBinding<double>, iwpgpe::PgpeLearner<double, 55, 16>>;
  auto ctl = std::make_unique<Ctl>();
  auto c = Ctl::default_config();
  c.fault_mode = FaultMode::kZeroTorque;
  REQUIRE(ctl->configure(c) == Status::kOk);
  auto bad = c;
  bad.fault_mode = static_cast<FaultMode>(7);
  CHECK(ctl->configure(bad) == Status::kInvalidConfig);
  CHECK(ctl->config().fault_mode == FaultMode::kZeroTorque);
  CHECK(ctl->counters().count(Status::kInvalidConfig) == 1U);
}

TEST_CASE("ClampResult |= keeps a NaN finding from either side") {
  ClampResult r;
  r |= ClampResult{false, true};
  CHECK(r.non_finite);
  CHECK_FALSE(r.limited);
  r |= ClampResult{};
  CHECK(r.non_finite);  // a later clean clamp does not clear it
  ClampResult s{true, false};
  s |= ClampResult{};
  CHECK(s.limited);
  CHECK_FALSE(s.non_finite);
  // Through the clamps: a NaN → its fallback, reported with the limit that acted.
  Eigen::Vector2d x(kNaN, 5.0);
  ClampResult t = clamp_box<double, 2>(x, Eigen::Vector2d::Constant(-1.0), Eigen::Vector2d::Constant(1.0),
                                       Eigen::Vector2d::Constant(0.25));
  t |= clamp_abs<double, 2>(x, Eigen::Vector2d::Constant(0.5));
  CHECK(t.non_finite);
  CHECK(t.limited);
  CHECK(x[0] == 0.25);
  CHECK(x[1] == 0.5);
}

TEST_CASE("a homing path of no length and no minimum duration is one tick long and ends at its target") {
  MinJerkPath<double, 2> p;
  const Eigen::Vector2d at(0.3, -0.2);
  p.start(at, at, 0.0, 2.0, 0.001);  // 0 periods before saturation: the shortest path, one tick
  CHECK(p.ticks() == 1U);
  CHECK_FALSE(p.finished());
  Eigen::Vector2d q, qd;
  p.next(q, qd);
  CHECK(p.finished());
  CHECK(q == at);
  CHECK(qd.isZero());
  p.start(Eigen::Vector2d::Zero(), at, kNaN, 2.0, 0.001);  // a NaN count: the longest path
  CHECK(p.ticks() == kMaxHomingTicks);
}

namespace {

// Two joints, two features: φ₀ a position feature whose scale is the
// smallest subnormal (τ₀ = s·u/φ₀ overflows), φ₁ the bias.
struct TinyScaleBinding {
  static constexpr int kFeatures = 2;
  static constexpr int kJoints = 2;
  static FeatureGroup feature_group(int f) noexcept { return f == 0 ? FeatureGroup::kPosition : FeatureGroup::kBias; }
  static double feature_scale(int f, const Eigen::Vector2d&, const Eigen::Vector2d&, const Eigen::Vector2d&) noexcept {
    return f == 0 ? std::numeric_limits<double>::denorm_min() : 1.0;
  }
};

// Three features on two joints: two position features (4 parameters), one
// velocity feature (2), no bias.
struct EvenGroupsBinding {
  static constexpr int kFeatures = 3;
  static constexpr int kJoints = 2;
  static FeatureGroup feature_group(int f) noexcept { return f < 2 ? FeatureGroup::kPosition : FeatureGroup::kVelocity; }
};

}  // namespace

TEST_CASE("per-feature exploration: an overflowing tau0 is refused and nothing is written") {
  iwpgpe::PgpeConfig<double> c;
  c.scale_initial_stddev = true;
  Eigen::Vector4d tau0 = Eigen::Vector4d::Constant(-7.0);
  const Eigen::Vector2d lo = Eigen::Vector2d::Constant(-1.0);
  const Eigen::Vector2d hi = Eigen::Vector2d::Constant(1.0);
  const Eigen::Vector2d speed = Eigen::Vector2d::Constant(5.0);
  CHECK(feature_initial_stddev<TinyScaleBinding>(c, lo, hi, speed, tau0) == Status::kInvalidConfig);
  CHECK(tau0 == Eigen::Vector4d::Constant(-7.0));
}

TEST_CASE("configure_learner with feature scales refuses limits without a speed bound and leaves the learner as it was") {
  using Pgpe = iwpgpe::PgpeLearner<double, 55, 16>;
  using Ctl = TickController<ReachingBinding<double>, Pgpe>;
  auto ctl = std::make_unique<Ctl>();
  iwpgpe::PgpeConfig<double> c;
  c.samples_per_update = 2;
  c.reuse_window = 4;
  REQUIRE(ctl->learner().configure(c, Pgpe::Vector::Constant(0.5), 3U) == Status::kOk);
  auto limits = Ctl::default_config();
  limits.velocity_max_rad_s[3] = 0.0;
  c.scale_initial_stddev = true;
  CHECK(configure_learner(*ctl, c, limits, Ctl::Parameters::Zero(), 5U) == Status::kInvalidConfig);
  CHECK(ctl->learner().mean() == Pgpe::Vector::Constant(0.5));
  limits.velocity_max_rad_s[3] = 5.0;
  CHECK(configure_learner(*ctl, c, limits, Ctl::Parameters::Zero(), 5U) == Status::kOk);
  CHECK(ctl->learner().mean() == Pgpe::Vector::Zero());
}

TEST_CASE("median tau per feature group: an even count averages the middle two, an empty group is 0") {
  Eigen::Matrix<double, 6, 1> tau;
  // θ[a·F + f]: joint 0 = (f0, f1, f2), joint 1 = (f0, f1, f2).
  tau << 4.0, 1.0, 20.0, 3.0, 2.0, 10.0;
  const auto m = median_stddev_by_group<EvenGroupsBinding>(tau);
  CHECK(m[0] == 2.5);   // position: {1, 2, 3, 4}
  CHECK(m[1] == 15.0);  // velocity: {10, 20}
  CHECK(m[2] == 0.0);   // no bias feature
}
