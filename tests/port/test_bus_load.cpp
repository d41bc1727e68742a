// Worst-case bus load of the CB-i frame set (port/PROTOCOL.md "Bus load") and
// of the alternatives that were considered. Prints the table PROTOCOL.md
// quotes:  ctest --test-dir build/release -R bus_load -V
//
// Bit counts are worst-case (maximal bit stuffing) per ISO 11898-1:2015, base
// frame format (11-bit ID), data frames only, and include the 3-bit
// intermission (IFS) so that back-to-back frames add up to the bus time.
//
// ---- classic CAN (CBFF), n data bytes --------------------------------------
//   stuffable (SOF .. end of CRC sequence):
//     SOF 1 + ID 11 + RTR 1 + IDE 1 + r0 1 + DLC 4 + data 8n + CRC 15 = 34 + 8n
//   worst-case stuff bits: the first after 5 equal bits, then one per 4 bits
//   (the stuff bit itself starts the next run): floor((34 + 8n − 1) / 4)
//   not stuffed: CRC delimiter 1 + ACK slot 1 + ACK delimiter 1 + EOF 7 +
//     IFS 3 = 13
//   bits(n) = 34 + 8n + floor((33 + 8n) / 4) + 13      (n = 8: 135 bits)
//
// ---- CAN FD (FBFF), n data bytes, bit-rate switch on -------------------------
//   arbitration phase, nominal rate:
//     SOF 1 + ID 11 + RRS 1 + IDE 1 + FDF 1 + res 1 + BRS 1 = 17
//     (the rate switches at the BRS sample point; the whole BRS bit is counted
//     at the nominal rate — an upper bound)
//   data phase, data rate (BRS sample point .. CRC delimiter sample point):
//     ESI 1 + DLC 4 + data 8n                          (dynamically stuffed)
//     stuff count 4 (3-bit Gray count + parity) + CRC 17 (n ≤ 16) or 21 (n > 16)
//     fixed stuff bits in the CRC field: one before the stuff count, then one
//     after every 4 bits of stuff count + CRC: 1 + floor((4 + crc − 1) / 4)
//     = 6 (CRC-17) or 7 (CRC-21)
//   dynamic stuffing, SOF .. end of data (22 + 8n bits), worst case
//     floor((22 + 8n − 1) / 4) stuff bits; of these at most
//     floor((17 − 1) / 4) = 4 fall into the arbitration phase (the 4th right
//     after BRS, counted there at the slower rate — upper bound); the rest
//     are data-phase bits
//   after the data phase, nominal rate: CRC delimiter 1 (the switch back is at
//     its sample point; counted whole at the nominal rate — upper bound) +
//     ACK slot 1 + ACK delimiter 1 + EOF 7 + IFS 3 = 13
//   nominal bits = 17 + 4 + 13 = 34
//   data bits(n) = 5 + 8n + (floor((21 + 8n) / 4) − 4) + 4 + crc + fsb(crc)
//   time(n) = 34 / f_nominal + data bits(n) / f_data
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port::cbi;

namespace {

int classic_bits(int n) { return 34 + 8 * n + (33 + 8 * n) / 4 + 13; }

constexpr int kFdNominalBits = 17 + 4 + 13;
int fd_crc_bits(int n) { return n <= 16 ? 17 : 21; }
int fd_fixed_stuff_bits(int n) { return 1 + (4 + fd_crc_bits(n) - 1) / 4; }
int fd_data_bits(int n) {
  const int dynamic_stuff = (22 + 8 * n - 1) / 4;
  return 5 + 8 * n + (dynamic_stuff - 4) + 4 + fd_crc_bits(n) + fd_fixed_stuff_bits(n);
}

// Worst-case duration of one frame, seconds.
double fd_frame_s(int n, double nominal_bps, double data_bps) {
  return kFdNominalBits / nominal_bps + fd_data_bits(n) / data_bps;
}
double classic_frame_s(int n, double bps) { return classic_bits(n) / bps; }

struct Stream {
  int bytes;        // payload per frame
  int frames;       // frames per period
  double rate_hz;   // periods per second
};

struct Option {
  std::string name;
  bool fd;
  double nominal_bps;
  double data_bps;
  std::vector<Stream> streams;
};

double load(const Option& o) {
  double busy_s = 0.0;  // per second
  for (const Stream& s : o.streams) {
    const double t = o.fd ? fd_frame_s(s.bytes, o.nominal_bps, o.data_bps) : classic_frame_s(s.bytes, o.nominal_bps);
    busy_s += t * s.frames * s.rate_hz;
  }
  return busy_s;
}

int len(MessageId id) { return message_length(id); }

// The CB-i set over FD: every message once per cycle (1 kHz) or at 100 Hz.
std::vector<Stream> cbi_fd_set() {
  return {{len(MessageId::kSync), 1, 1000.0},         {len(MessageId::kJointCommand), 1, 1000.0},
          {len(MessageId::kJointState), 1, 1000.0},   {len(MessageId::kGyro), 1, 1000.0},
          {len(MessageId::kControllerHeartbeat), 1, 100.0}, {len(MessageId::kRobotFault), 1, 100.0}};
}

// Classic, naive: one 8-byte frame per joint for state and for command
// (ψ, ψ̇, τ^meas, status + CRC — no room for the counter, optimistic / ψdes,
// ψ̇des, τ + CRC + counter), Sync, Gyro (ω without cycle), all 8-byte frames;
// Heartbeat and RobotFault 8 bytes at 100 Hz.
std::vector<Stream> classic_naive(double cycle_hz) {
  return {{8, 5, cycle_hz}, {8, 5, cycle_hz}, {8, 1, cycle_hz}, {8, 1, cycle_hz}, {8, 1, 100.0}, {8, 1, 100.0}};
}

// Classic, packed: the FD payloads cut into the fewest 8-byte frames
// (48 → 6 × 8, 32 → 4 × 8, 12 → 8 + 4) — optimistic: no E2E bytes added per
// frame.
std::vector<Stream> classic_packed(double cycle_hz) {
  std::vector<Stream> out;
  for (const Stream& s : cbi_fd_set()) {
    const double hz = s.rate_hz >= 1000.0 ? cycle_hz : s.rate_hz;
    if (s.bytes / 8 > 0) { out.push_back({8, s.bytes / 8, hz}); }
    if (s.bytes % 8 != 0) { out.push_back({s.bytes % 8, 1, hz}); }
  }
  return out;
}

}  // namespace

TEST_CASE("bus load: frame bit counts match the known worst cases") {
  CHECK(classic_bits(8) == 135);  // the textbook worst case of an 8-byte classic frame
  CHECK(classic_bits(0) == 55);
  CHECK(fd_fixed_stuff_bits(8) == 6);
  CHECK(fd_fixed_stuff_bits(32) == 7);
  CHECK(fd_data_bits(8) == 113);
  CHECK(fd_data_bits(12) == 153);
  CHECK(fd_data_bits(32) == 358);
  CHECK(fd_data_bits(48) == 518);  // JointState: 5 + 384 + (101 − 4) + 4 + 21 + 7
  CHECK(len(MessageId::kJointState) == 48);
}

TEST_CASE("bus load: the chosen CAN FD 1/5 Mbit/s set stays under 40 % (and so 60 %), table of the alternatives") {
  const std::vector<Option> options = {
      {"CAN FD 1 / 5 Mbit/s, CB-i set, 1 kHz (chosen)", true, 1e6, 5e6, cbi_fd_set()},
      {"CAN FD 1 / 2 Mbit/s, CB-i set, 1 kHz", true, 1e6, 2e6, cbi_fd_set()},
      {"classic 1 Mbit/s, naive 10+4 frames, 1 kHz", false, 1e6, 1e6, classic_naive(1000.0)},
      {"classic 1 Mbit/s, packed, 1 kHz", false, 1e6, 1e6, classic_packed(1000.0)},
      {"classic 1 Mbit/s, naive, 500 Hz", false, 1e6, 1e6, classic_naive(500.0)},
      {"classic 1 Mbit/s, packed, 500 Hz", false, 1e6, 1e6, classic_packed(500.0)},
      {"classic 1 Mbit/s, naive, 250 Hz", false, 1e6, 1e6, classic_naive(250.0)},
      {"classic 1 Mbit/s, packed, 250 Hz", false, 1e6, 1e6, classic_packed(250.0)},
  };
  std::printf("\nWorst-case frame times (incl. IFS):\n");
  std::printf("| payload B | classic bits | classic @1M us | FD nominal+data bits | FD 1/5 us | FD 1/2 us |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int n : {4, 8, 12, 32, 48}) {
    char classic[32] = "- | -";
    if (n <= 8) { std::snprintf(classic, sizeof classic, "%d | %.1f", classic_bits(n), classic_frame_s(n, 1e6) * 1e6); }
    std::printf("| %d | %s | %d + %d | %.1f | %.1f |\n", n, classic, kFdNominalBits, fd_data_bits(n),
                fd_frame_s(n, 1e6, 5e6) * 1e6, fd_frame_s(n, 1e6, 2e6) * 1e6);
  }
  std::printf("\n| option | frames/s | busy us per 1 ms | load |\n|---|---|---|---|\n");
  for (const Option& o : options) {
    double frames = 0.0;
    for (const Stream& s : o.streams) { frames += s.frames * s.rate_hz; }
    const double l = load(o);
    std::printf("| %s | %.0f | %.1f | %.1f %% |\n", o.name.c_str(), frames, l * 1e3, 100.0 * l);
  }
  std::printf("\n");
  const double chosen = load(options[0]);
  CHECK(chosen <= 0.60);
  CHECK(chosen <= 0.40);  // the goal with the 48-byte JointState
  CHECK(chosen == Approx(0.3757).margin(1e-3));
  // The alternatives are why the chosen option is FD at 5 Mbit/s.
  CHECK(load(options[1]) > 0.60);
  CHECK(load(options[3]) > 1.0);
}
