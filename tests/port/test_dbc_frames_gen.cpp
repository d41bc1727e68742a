// Writes frames encoded by the codec, one a line, for the independent DBC
// check tests/port/dbc_canmatrix_check.py (python3-canmatrix decodes them
// with port/dbc/cbi.dbc alone):
//   test_port_dbc_frames_gen --out FILE [--per-kind N] [--seed S] [--flip K] [--clear-valid K]
// Every frame kind, N frames each (default 600), interleaved round-robin in
// ID order. Each signal's values span its whole field, taken from the codec's
// own scalings and struct widths (not from the DBC): frame 0 every field at
// its minimum, 1 at its maximum, 2 zero, 3 and 4 minimum and maximum
// alternating between neighbouring fields, 5 just inside the rounding edges
// (min − 0.49 LSB, max + 0.49 LSB; integers min + 1, max − 1), 6 ± one LSB,
// 7 exact half steps (the rounding boundary), then random values from a
// fixed seed (default 19): uniform over the field, every tenth a half step.
// A field whose valid bit the rule picked 0 is then zeroed (JointState's
// MeasuredTorqueN without JointNTorqueValid, cbi_fields make_consistent());
// frame 1 (every maximum) has every valid bit set, and as each torque and
// its valid bit are neighbouring fields, one of the alternating frames 3, 4
// pairs the torque's minimum with its valid bit set (full range covered).
// A line:  ID(hex) LENGTH FLAGS PAYLOAD(hex) Signal=value ...
// with FLAGS "FD", "FDBRS" or "CLASSIC" and each value the physical value
// handed to the encoder (%.17g), named by its DBC signal (cbi_fields.hpp).
// --flip K flips bit 4 of payload byte 3 of frame K after encoding (for the
// canary test that shows the check fails); --clear-valid K clears joint 0's
// torque-valid bit (status byte 24, bit 5) of frame K, a JointState, after
// encoding and makes the CRC valid again (the canary of the ValidWhen rule:
// a torque sent without its valid bit). Exit 0, or 1 if the codec
// refused a value, 2 on a usage or file error.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "cbi_fields.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;
namespace cf = iwpgpe_test::cbi_fields;

namespace {

// The range of one field as the codec defines it (cbi_protocol.hpp).
struct Range {
  double lo = 0;
  double hi = 0;
  double step = 1;      // physical value of one raw step (LSB)
  bool scaled = false;  // int16 × scale (rounded by the encoder); else an exact integer
};

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

Range scaled(double scale) { return {-32768.0 * scale, 32767.0 * scale, scale, true}; }
Range integer(double hi) { return {0.0, hi, 1.0, false}; }

Range range_of(MessageId id, const std::string& name) {
  if (starts_with(name, "DesiredPosition") || starts_with(name, "Position")) { return scaled(kPositionScale_rad); }
  if (starts_with(name, "DesiredVelocity") || starts_with(name, "Velocity")) { return scaled(kVelocityScale_rad_s); }
  if (starts_with(name, "Torque") || starts_with(name, "MeasuredTorque")) { return scaled(kTorqueScale_Nm); }
  if (starts_with(name, "Rate")) { return scaled(kGyroScale_rad_s); }
  if (name == "Cycle") { return integer(id == MessageId::kSync ? 4294967295.0 : 65535.0); }  // Sync u32, else u16
  if (name == "Updates") { return integer(65535.0); }
  if (name == "Phase" || name == "FaultReason" || name == "FaultCode") { return integer(255.0); }
  return integer(1.0);  // a flag / status / mask bit
}

class Values {
 public:
  explicit Values(std::uint32_t seed) : rng_(seed) {}

  double pick(int frame, int field, const Range& r) {
    const bool odd = (field % 2) != 0;
    switch (frame) {
      case 0: return r.lo;
      case 1: return r.hi;
      case 2: return 0.0;
      case 3: return odd ? r.hi : r.lo;
      case 4: return odd ? r.lo : r.hi;
      case 5:
        if (r.scaled) { return odd ? r.hi + 0.49 * r.step : r.lo - 0.49 * r.step; }
        return r.hi > 1.0 ? (odd ? r.hi - 1.0 : r.lo + 1.0) : (odd ? 1.0 : 0.0);
      case 6: return r.scaled ? (odd ? -r.step : r.step) : (odd ? 0.0 : 1.0);
      case 7: return r.scaled ? half_step(r) : random(r);
      default: break;
    }
    if (r.scaled && std::uniform_int_distribution<int>(0, 9)(rng_) == 0) { return half_step(r); }
    return random(r);
  }

 private:
  double random(const Range& r) {
    if (r.scaled) { return std::uniform_real_distribution<double>(r.lo, r.hi)(rng_); }
    return static_cast<double>(std::uniform_int_distribution<std::uint64_t>(0, static_cast<std::uint64_t>(r.hi))(rng_));
  }
  // (k + ½) LSB for a k whose neighbours k and k + 1 are both in the field.
  double half_step(const Range& r) {
    const long k = std::uniform_int_distribution<long>(-32768, 32766)(rng_);
    return (static_cast<double>(k) + 0.5) * r.step;
  }
  std::mt19937_64 rng_;
};

struct Out {
  std::FILE* f = nullptr;
  int frame = 0;      // frames written so far (all kinds)
  int flip = -1;      // --flip K
  int clear_valid = -1;  // --clear-valid K
  bool refused = false;
};

void write_frame(Out& o, CanFrame fr, const std::string& values) {
  if (o.frame == o.flip) { fr.data[3] ^= 0x10U; }
  if (o.frame == o.clear_valid && fr.id == static_cast<std::uint32_t>(MessageId::kJointState)) {
    fr.data[24] = static_cast<std::uint8_t>(fr.data[24] & ~static_cast<unsigned>(kJointTorqueValid));
    fr.data[0] = e2e_crc8(static_cast<std::uint16_t>(fr.id), fr.data, fr.length);
  }
  const bool fd = (fr.flags & kCanFlagFd) != 0;
  const bool brs = (fr.flags & kCanFlagBrs) != 0;
  std::fprintf(o.f, "%03X %u %s ", static_cast<unsigned>(fr.id), static_cast<unsigned>(fr.length),
               fd ? (brs ? "FDBRS" : "FD") : "CLASSIC");
  for (int i = 0; i < fr.length; ++i) { std::fprintf(o.f, "%02X", fr.data[i]); }
  std::fprintf(o.f, "%s\n", values.c_str());
  ++o.frame;
}

// Frame n of message type T: every field set by the value rule, encoded.
template <typename T>
void emit(Out& o, Encoder& enc, Values& vals, int n) {
  const T* tag = nullptr;
  T m{};
  std::string text;
  int index = 0;
  const auto fields = cf::fields(tag);
  for (const auto& field : fields) {
    const Range r = range_of(cf::id_of(tag), field.signal);
    field.set(m, vals.pick(n, index++, r));
  }
  cf::make_consistent(m);
  for (const auto& field : fields) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " %s=%.17g", field.signal.c_str(), field.get(m));
    text += buf;
  }
  CanFrame fr;
  const CodecStatus s = enc.encode(m, fr);
  if (s != CodecStatus::kOk) {
    std::fprintf(stderr, "frame %d (ID 0x%03X): the codec refused it: %s\n", n,
                 static_cast<unsigned>(cf::id_of(tag)), codec_status_name(s));
    o.refused = true;
    return;
  }
  write_frame(o, fr, text);
}

}  // namespace

int main(int argc, char** argv) {
  const char* path = nullptr;
  int per_kind = 600;
  std::uint32_t seed = 19;
  Out o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string opt = argv[i];
    if (opt == "--out") {
      path = argv[i + 1];
    } else if (opt == "--per-kind") {
      per_kind = std::atoi(argv[i + 1]);
    } else if (opt == "--seed") {
      seed = static_cast<std::uint32_t>(std::strtoul(argv[i + 1], nullptr, 10));
    } else if (opt == "--flip") {
      o.flip = std::atoi(argv[i + 1]);
    } else if (opt == "--clear-valid") {
      o.clear_valid = std::atoi(argv[i + 1]);
    } else {
      path = nullptr;
      break;
    }
  }
  if (path == nullptr || per_kind < 8) {
    std::fprintf(stderr, "usage: %s --out FILE [--per-kind N>=8] [--seed S] [--flip K] [--clear-valid K]\n", argv[0]);
    return 2;
  }
  o.f = std::fopen(path, "w");
  if (o.f == nullptr) {
    std::perror(path);
    return 2;
  }
  Encoder enc;
  Values vals(seed);
  for (int n = 0; n < per_kind; ++n) {  // ID order: RobotFault, Heartbeat, Sync, JointCommand, JointState, Gyro
    emit<RobotFault>(o, enc, vals, n);
    emit<ControllerHeartbeat>(o, enc, vals, n);
    emit<Sync>(o, enc, vals, n);
    emit<JointCommand>(o, enc, vals, n);
    emit<JointState>(o, enc, vals, n);
    emit<Gyro>(o, enc, vals, n);
  }
  const bool ok = std::fclose(o.f) == 0;
  std::printf("%d frames (%d per kind, seed %u) written to %s\n", o.frame, per_kind, seed, path);
  if (!ok) { return 2; }
  return o.refused ? 1 : 0;
}
