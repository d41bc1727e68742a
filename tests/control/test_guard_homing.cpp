// InputGuard and MinJerkPath on their own.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/input_guard.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

namespace {

// A guard over 2 joints and 1 measurement, its configuration and one input
// sample, enabled (the rest of the sample zero).
template <typename S>
struct GuardBench {
  using Guard = InputGuard<S, 2, 1>;
  Guard g;
  ControllerConfig<S, 2> c;
  typename Guard::Input in;
  GuardBench() { in.enable = true; }
  /// The guard's verdict on the sample as it stands.
  Status check() { return g.check(in, c); }
  /// The guard's verdict on the sample renumbered `sequence`, taken at `timestamp_s`.
  Status at(std::uint32_t sequence, double timestamp_s) {
    in.sequence = sequence;
    in.timestamp_s = timestamp_s;
    return check();
  }
};

}  // namespace

TEST_CASE("input guard precedence and memory") {
  GuardBench<double> b;
  CHECK(b.at(10, 1.0) == Status::kOk);  // first sample: anything goes
  b.in.measurement[0] = INFINITY;
  CHECK(b.at(11, 1.001) == Status::kNonFiniteInput);  // sequence/time remembered
  b.in.measurement[0] = 0;
  b.in.enable = false;
  CHECK(b.at(12, 1.002) == Status::kDisabled);
  b.in.enable = true;
  CHECK(b.check() == Status::kStaleInput);  // same as the remembered one
  CHECK(b.at(13, 1.0025) == Status::kOk);
  CHECK(b.at(13, NAN) == Status::kNonFiniteInput);
  CHECK(b.at(14, 1.0035) == Status::kOk);
  b.c.check_sequence = false;
  CHECK(b.at(14, 1.0045) == Status::kOk);
  b.c.check_timestamp = false;
  CHECK(b.at(14, 5.0) == Status::kOk);
  b.g.reset();
  b.c = ControllerConfig<double, 2>{};
  CHECK(b.at(3, 0) == Status::kOk);
}

TEST_CASE("min-jerk path: endpoints, speed limit, duration") {
  MinJerkPath<double, 2> p;
  const Eigen::Vector2d a(0.0, 1.0);
  const Eigen::Vector2d b(2.0, 1.0);
  p.start(a, b, 0.1, 1.0, 0.001);
  CHECK(p.ticks() == 3750U);  // 1.875 · 2 / 1 s
  Eigen::Vector2d q, qd;
  double peak = 0;
  p.next(q, qd);
  CHECK((q - a).norm() < 1e-9);
  while (!p.finished()) {
    p.next(q, qd);
    peak = std::max(peak, qd.cwiseAbs().maxCoeff());
  }
  CHECK(q.isApprox(b));
  CHECK(peak <= 1.0 + 1e-9);
  CHECK(peak > 0.99);
  p.next(q, qd);  // stays at the end
  CHECK(q.isApprox(b));
  CHECK(qd.isZero());
  p.start(a, a, 0.1, 1.0, 0.001);
  CHECK(p.ticks() == 100U);
}

TEST_CASE("a float controller's clock keeps 1 ms resolution after a day of running") {
  // The timestamp is double whatever Scalar is: in float, 86400 s + 1 ms
  // rounds back to 86400 s and every tick would look stale.
  GuardBench<float> b;
  const double day_s = 86400.0;
  for (std::uint32_t k = 0; k < 2000; ++k) {
    REQUIRE(b.at(k, day_s + 0.001 * static_cast<double>(k)) == Status::kOk);
  }
  CHECK(static_cast<float>(day_s + 0.001) == static_cast<float>(day_s));  // why it must be double
}

TEST_CASE("input guard: implausible readings rank after non-finite, before stale") {
  GuardBench<float> b;
  CHECK(b.at(5, 2.0) == Status::kOk);
  b.in.position_rad[1] = b.c.position_max_rad[1] + 2 * b.c.reading_margin_rad;  // and stale (same sample)
  CHECK(b.check() == Status::kOutOfRange);
  b.in.velocity_rad_s[0] = NAN;
  CHECK(b.check() == Status::kNonFiniteInput);
  CHECK(readings_unusable(Status::kOutOfRange));
  CHECK(readings_unusable(Status::kNonFiniteInput));
  CHECK_FALSE(readings_unusable(Status::kStaleInput));
  CHECK_FALSE(readings_unusable(Status::kDisabled));
}

TEST_CASE("input guard: a measured torque is checked only where its joint's torque_valid bit is set") {
  GuardBench<double> b;
  b.in.torque_Nm[1] = NAN;  // joint 1 has no sensor: its field is not a reading
  b.in.torque_valid = 0x1;
  for (std::uint32_t k = 0; k < 3; ++k) { CHECK(b.at(k, 0.001 * k) == Status::kOk); }
  b.in.torque_valid = 0x3;  // now it is
  CHECK(b.at(3, 0.003) == Status::kNonFiniteInput);
  b.in.torque_Nm[1] = 0.5;
  CHECK(b.at(4, 0.004) == Status::kOk);
  b.in.torque_Nm[0] = INFINITY;
  CHECK(b.at(5, 0.005) == Status::kNonFiniteInput);
}

TEST_CASE("input guard: a sequence step of exactly 2^31 counts as going back, 2^31 - 1 as a jump forward") {
  // The boundary of "differences >= 2^31 go back": one below it is a (far) step forward.
  GuardBench<double> b;
  b.c.check_timestamp = false;
  REQUIRE(b.at(5U, 1.0) == Status::kOk);
  CHECK(b.at(5U + 0x80000000U, 1.0) == Status::kStaleInput);
  b.g.reset();
  REQUIRE(b.at(5U, 1.0) == Status::kOk);
  CHECK(b.at(5U + 0x7FFFFFFFU, 1.0) == Status::kWatchdog);
  b.g.reset();  // and across the wrap: 0xFFFFFFFF -> 0 is one step forward
  REQUIRE(b.at(0xFFFFFFFFU, 1.0) == Status::kOk);
  CHECK(b.at(0U, 1.0) == Status::kOk);
}

TEST_CASE("input guard: a timestamp step of exactly the watchdog timeout passes, one ulp more trips it") {
  for (const double timeout_s : {0.25, 0.5}) {  // exact in float and double, and so are the steps
    GuardBench<float> b;
    b.c.check_sequence = false;
    b.c.watchdog_timeout_s = static_cast<float>(timeout_s);
    REQUIRE(b.at(0U, 1.0) == Status::kOk);
    CHECK(b.at(0U, 1.0 + timeout_s) == Status::kOk);
    const double over_s = static_cast<double>(std::nextafter(static_cast<float>(timeout_s), 1.0F));
    CHECK(b.at(0U, 1.0 + timeout_s + over_s) == Status::kWatchdog);
  }
}
