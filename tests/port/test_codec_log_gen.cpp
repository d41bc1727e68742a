// Writes candump -L logs produced by the codec, for the iwpgpe-dbc-decode
// checks:  test_port_codec_log_gen --good G --bad B --flood F
//   good:  200 control cycles of the full frame set (one JointState dropped,
//          a counter gap the checkers report but accept), plus unrelated IDs;
//   bad:   the same with a bit flip, a truncated frame, a classic frame on
//          a CB-i ID, a reserved bit set and a measured torque sent with its
//          valid bit clear (both with a valid CRC);
//   flood: random IDs and lengths, CB-i IDs included.
#include <cstdio>
#include <random>
#include <string>

#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;

namespace {

void write(std::FILE* f, double t, const CanFrame& fr, bool fd = true) {
  std::fprintf(f, "(%.6f) vcan0 %03X%s", t, static_cast<unsigned>(fr.id), fd ? "##" : "#");
  if (fd) { std::fprintf(f, "%X", (fr.flags & kCanFlagBrs) != 0 ? 1U : 0U); }
  for (int i = 0; i < fr.length; ++i) { std::fprintf(f, "%02X", fr.data[i]); }
  std::fprintf(f, "\n");
}

void cycles(std::FILE* f, bool corrupt) {
  Encoder enc;
  double t = 1700000000.0;
  CanFrame fr;
  for (int k = 0; k < 200; ++k) {
    t += 0.001;
    enc.encode(Sync{static_cast<std::uint32_t>(k)}, fr);
    write(f, t, fr);
    JointState s;
    s.cycle = static_cast<std::uint16_t>(k);
    for (int j = 0; j < kJoints; ++j) {
      s.position_rad[j] = 0.01 * k - 0.3 * j;
      s.velocity_rad_s[j] = 0.5 - 0.01 * k;
      s.joint_status[j] = j == 3 ? kJointEnabled : kJointEnabled | kJointTorqueValid;  // joint 3: no sensor
      s.torque_Nm[j] = j == 3 ? 0.0 : 1.5 * j - 0.02 * k;
    }
    enc.encode(s, fr);
    if (k != 50) { write(f, t + 0.0001, fr); }  // one frame lost on the bus
    if (corrupt && k == 100) {
      fr.data[24 + 2] = kJointEnabled;  // joint 2's torque-valid bit cleared, its torque left, CRC made valid
      fr.data[0] = e2e_crc8(static_cast<std::uint16_t>(fr.id), fr.data, fr.length);
      write(f, t + 0.0001, fr);
    }
    if (corrupt && k == 60) {
      fr.data[7] ^= 0x10U;
      write(f, t + 0.0001, fr);
    }
    Gyro g{static_cast<std::uint16_t>(k), {0.1 * (k % 7), -0.2, 30.0}};
    enc.encode(g, fr);
    write(f, t + 0.0002, fr);
    if (corrupt && k == 70) {
      fr.length = 8;
      write(f, t + 0.0002, fr);
    }
    JointCommand c;
    for (int j = 0; j < kJoints; ++j) {
      c.desired_position_rad[j] = -0.01 * k;
      c.torque_Nm[j] = 2.5 * j - 5.0;
    }
    enc.encode(c, fr);
    write(f, t + 0.0005, fr);
    if (corrupt && k == 80) {
      CanFrame classic = fr;
      classic.length = 8;
      write(f, t + 0.0005, classic, false);
    }
    if (k % 10 == 0) {
      enc.encode(ControllerHeartbeat{true, 2, 0, static_cast<std::uint16_t>(k / 10)}, fr);
      write(f, t + 0.0006, fr);
      enc.encode(RobotFault{0, 0, 0}, fr);
      if (corrupt && k == 90) {
        fr.data[6] = 1;  // reserved byte, CRC made valid again
        fr.data[0] = e2e_crc8(static_cast<std::uint16_t>(fr.id), fr.data, fr.length);
      }
      write(f, t + 0.0007, fr);
    }
    if (k % 50 == 0) {  // someone else's traffic: unknown, not bad
      CanFrame other;
      other.id = 0x555;
      other.length = 4;
      write(f, t + 0.0008, other, false);
    }
  }
}

void flood(std::FILE* f) {
  std::mt19937 rng(77);
  const std::uint32_t ids[] = {0x010, 0x020, 0x080, 0x100, 0x180, 0x190, 0x000, 0x7FF, 0x123};
  double t = 1700000100.0;
  for (int n = 0; n < 2000; ++n) {
    CanFrame fr;
    fr.id = ids[rng() % 9U];
    const std::uint8_t lens[] = {0, 1, 8, 12, 32, 48, 64};
    fr.length = lens[rng() % 7U];
    fr.flags = kCanFlagFd | kCanFlagBrs;
    for (int i = 0; i < fr.length; ++i) { fr.data[i] = static_cast<std::uint8_t>(rng()); }
    t += 0.0001;
    write(f, t, fr, fr.length > 8 || (rng() & 1U) != 0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string opt = argv[i];
    std::FILE* f = std::fopen(argv[i + 1], "w");
    if (f == nullptr) { return 2; }
    if (opt == "--good") { cycles(f, false); }
    if (opt == "--bad") { cycles(f, true); }
    if (opt == "--flood") { flood(f); }
    std::fclose(f);
  }
  return 0;
}
