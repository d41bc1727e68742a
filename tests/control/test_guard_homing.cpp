// InputGuard and MinJerkPath on their own.
#include <catch2/catch.hpp>

#include <cmath>

#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/input_guard.hpp"

using iwpgpe::Status;
using namespace iwpgpe::control;

TEST_CASE("input guard precedence and memory") {
  using Guard = InputGuard<double, 2, 1>;
  Guard g;
  ControllerConfig<double, 2> c;
  Guard::Input in;
  in.enable = true;
  in.sequence = 10;
  in.timestamp_s = 1.0;
  CHECK(g.check(in, c) == Status::kOk);  // first sample: anything goes
  in.sequence = 11;
  in.timestamp_s = 1.001;
  in.measurement[0] = INFINITY;
  CHECK(g.check(in, c) == Status::kNonFiniteInput);  // sequence/time remembered
  in.measurement[0] = 0;
  in.sequence = 12;
  in.timestamp_s = 1.002;
  in.enable = false;
  CHECK(g.check(in, c) == Status::kDisabled);
  in.enable = true;
  CHECK(g.check(in, c) == Status::kStaleInput);  // same as the remembered one
  in.sequence = 13;
  in.timestamp_s = 1.0025;
  CHECK(g.check(in, c) == Status::kOk);
  in.timestamp_s = NAN;
  CHECK(g.check(in, c) == Status::kNonFiniteInput);
  in.sequence = 14;
  in.timestamp_s = 1.0035;
  CHECK(g.check(in, c) == Status::kOk);
  c.check_sequence = false;
  in.sequence = 14;
  in.timestamp_s = 1.0045;
  CHECK(g.check(in, c) == Status::kOk);
  c.check_timestamp = false;
  in.timestamp_s = 5.0;
  CHECK(g.check(in, c) == Status::kOk);
  g.reset();
  c = ControllerConfig<double, 2>{};
  in.sequence = 3;
  in.timestamp_s = 0;
  CHECK(g.check(in, c) == Status::kOk);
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
  using Guard = InputGuard<float, 2, 1>;
  Guard g;
  ControllerConfig<float, 2> c;
  Guard::Input in;
  in.enable = true;
  const double day_s = 86400.0;
  for (std::uint32_t k = 0; k < 2000; ++k) {
    in.sequence = k;
    in.timestamp_s = day_s + 0.001 * static_cast<double>(k);
    REQUIRE(g.check(in, c) == Status::kOk);
  }
  CHECK(static_cast<float>(day_s + 0.001) == static_cast<float>(day_s));  // why it must be double
}

TEST_CASE("input guard: implausible readings rank after non-finite, before stale") {
  using Guard = InputGuard<float, 2, 1>;
  Guard g;
  ControllerConfig<float, 2> c;
  Guard::Input in;
  in.enable = true;
  in.sequence = 5;
  in.timestamp_s = 2.0;
  CHECK(g.check(in, c) == Status::kOk);
  in.position_rad[1] = c.position_max_rad[1] + 2 * c.reading_margin_rad;  // and stale (same sample)
  CHECK(g.check(in, c) == Status::kOutOfRange);
  in.velocity_rad_s[0] = NAN;
  CHECK(g.check(in, c) == Status::kNonFiniteInput);
  CHECK(readings_unusable(Status::kOutOfRange));
  CHECK(readings_unusable(Status::kNonFiniteInput));
  CHECK_FALSE(readings_unusable(Status::kStaleInput));
  CHECK_FALSE(readings_unusable(Status::kDisabled));
}

TEST_CASE("input guard: a measured torque is checked only where its joint's torque_valid bit is set") {
  using Guard = InputGuard<double, 2, 1>;
  Guard g;
  ControllerConfig<double, 2> c;
  Guard::Input in;
  in.enable = true;
  in.torque_Nm[1] = NAN;  // joint 1 has no sensor: its field is not a reading
  in.torque_valid = 0x1;
  for (std::uint32_t k = 0; k < 3; ++k) {
    in.sequence = k;
    in.timestamp_s = 0.001 * k;
    CHECK(g.check(in, c) == Status::kOk);
  }
  in.sequence = 3;
  in.timestamp_s = 0.003;
  in.torque_valid = 0x3;  // now it is
  CHECK(g.check(in, c) == Status::kNonFiniteInput);
  in.sequence = 4;
  in.timestamp_s = 0.004;
  in.torque_Nm[1] = 0.5;
  CHECK(g.check(in, c) == Status::kOk);
  in.sequence = 5;
  in.timestamp_s = 0.005;
  in.torque_Nm[0] = INFINITY;
  CHECK(g.check(in, c) == Status::kNonFiniteInput);
}
