// Encoding and decoding every CB-i message never touches the heap (counted
// with the malloc-family wrapped at link time).
#include <catch2/catch.hpp>

#include "alloc_counter.hpp"
#include "alloc_counter_canary.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;
using iwpgpe_test::AllocationWindow;

TEST_CASE("codec no-alloc: the allocation counter sees an allocation (so the check below can fail)") {
  iwpgpe_test::check_counter_sees_an_allocation();
}

TEST_CASE("codec no-alloc: encode and decode of every message, accepted and rejected, allocate nothing") {
  Encoder enc;
  Decoder dec;
  CanFrame f;
  Message m;
  JointCommand c;
  JointState s;
  Gyro g;
  int ok = 0;
  AllocationWindow window;
  for (int k = 0; k < 1000; ++k) {
    c.torque_Nm[k % kJoints] = 0.01 * k;
    s.position_rad[k % kJoints] = -0.001 * k;
    s.joint_status[k % kJoints] = kJointTorqueValid;
    s.torque_Nm[k % kJoints] = 0.01 * k;
    g.rate_rad_s[k % 3] = 0.002 * k;
    ok += enc.encode(Sync{static_cast<std::uint32_t>(k)}, f) == CodecStatus::kOk && dec.decode(f, m) == CodecStatus::kOk;
    ok += enc.encode(c, f) == CodecStatus::kOk && dec.decode(f, m) == CodecStatus::kOk;
    ok += enc.encode(s, f) == CodecStatus::kOk && dec.decode(f, m) == CodecStatus::kOk;
    ok += enc.encode(g, f) == CodecStatus::kOk && dec.decode(f, m) == CodecStatus::kOk;
    ok += enc.encode(ControllerHeartbeat{true, 1, 0, static_cast<std::uint16_t>(k)}, f) == CodecStatus::kOk &&
          dec.decode(f, m) == CodecStatus::kOk;
    ok += enc.encode(RobotFault{0, 0, 0}, f) == CodecStatus::kOk && dec.decode(f, m) == CodecStatus::kOk;
    f.data[3] ^= 1U;
    ok += dec.decode(f, m) == CodecStatus::kBadCrc;  // a rejection allocates nothing either
    c.torque_Nm[0] = 1e9;
    ok += enc.encode(c, f) == CodecStatus::kOutOfRange;
    c.torque_Nm[0] = 0.0;
  }
  CHECK(window.allocations() == 0U);
  CHECK(ok == 8000);
  CHECK(dec.counters().accepted == 6000U);
}
