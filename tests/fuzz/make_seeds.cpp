// make_seeds.cpp — writes the seed corpus of every fuzz target:
//
//   fuzz_make_seeds <dir>        → <dir>/<target>/<seed name>
//
// The corpus is generated, not committed (CMakeLists.txt here): the ctest
// fuzz:seeds writes it into the build tree before the replays, and each
// fuzz:<target>:run into its scratch copy, so it always follows the current
// formats, checkpoint layout and config (a new schema row). The seeds
// are small and meaningful: valid frames of every ID and a normal bus cycle,
// the receiver's counter rules and each rejection; a default-configuration
// input sequence of each task long enough for updates, short-trial
// variants, faults and recoveries, every other entry point, re-inits.
// Deterministic: the same bytes on every host.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <sys/stat.h>
#include <vector>

#include "c_abi_input_format.hpp"
#include "cbi_decode_format.hpp"
#include "checkpoint_bases.hpp"
#include "checkpoint_format.hpp"
#include "fuzz_support.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace {

namespace cbi = iwpgpe::port::cbi;
namespace cf = iwpgpe::fuzz::cbi_format;
namespace af = iwpgpe::fuzz::c_abi_format;
using iwpgpe::port::CanFrame;

/// A growing byte buffer with the Writer's interface.
struct Bytes {
  std::vector<std::uint8_t> v;
  void u8(std::uint8_t x) { v.push_back(x); }
  void u16(std::uint16_t x) {
    u8(static_cast<std::uint8_t>(x & 0xFFU));
    u8(static_cast<std::uint8_t>(x >> 8U));
  }
  void u32(std::uint32_t x) {
    for (unsigned i = 0; i < 4U; ++i) { u8(static_cast<std::uint8_t>((x >> (8U * i)) & 0xFFU)); }
  }
  void u64(std::uint64_t x) {
    u32(static_cast<std::uint32_t>(x & 0xFFFFFFFFU));
    u32(static_cast<std::uint32_t>(x >> 32U));
  }
  void i32(std::int32_t x) { u32(static_cast<std::uint32_t>(x)); }
  void f32(float x) {
    std::uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    u32(u);
  }
  void f64(double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    u64(u);
  }
};

std::string g_root;
int g_written = 0;

bool write(const char* target, const char* name, const Bytes& b) {
  const std::string dir = g_root + "/" + target;
  ::mkdir(g_root.c_str(), 0777);
  ::mkdir(dir.c_str(), 0777);
  const std::string path = dir + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::fprintf(stderr, "make_seeds: cannot write %s\n", path.c_str());
    return false;
  }
  const std::size_t n = std::fwrite(b.v.data(), 1, b.v.size(), f);
  const bool ok = std::fclose(f) == 0 && n == b.v.size();
  ++g_written;
  return ok;
}

// ---- fuzz_cbi_decode ------------------------------------------------------------------

/// A frame record that carries the frame's bytes as they are (no auto
/// counter or CRC): the frame must have a message ID and its length.
void raw_frame(Bytes& b, const CanFrame& f) {
  b.u8(cf::frame_op(0));
  b.u8(static_cast<std::uint8_t>(cbi::message_index(static_cast<cbi::MessageId>(f.id))));
  for (unsigned i = 0; i < f.length; ++i) { b.u8(f.data[i]); }
}

cbi::JointState joint_state(std::uint16_t cycle) {
  cbi::JointState s;
  s.cycle = cycle;
  for (int j = 0; j < cbi::kJoints; ++j) {
    s.position_rad[j] = 0.1 * j - 0.2 + 0.001 * cycle;
    s.velocity_rad_s[j] = 0.05 * j;
    // Joints 0–3 measure their torque; joint 4 has no sensor (field 0).
    s.joint_status[j] = j < 4 ? cbi::kJointEnabled | cbi::kJointTorqueValid : cbi::kJointEnabled;
    s.torque_Nm[j] = j < 4 ? 2.5 * j - 4.0 + 0.01 * cycle : 0.0;
  }
  return s;
}
cbi::JointCommand joint_command(int k) {
  cbi::JointCommand c;
  for (int j = 0; j < cbi::kJoints; ++j) {
    c.desired_position_rad[j] = 0.1 * j - 0.2 + 0.001 * k;
    c.desired_velocity_rad_s[j] = -0.5 + 0.25 * j;
    c.torque_Nm[j] = 3.0 * j - 6.0;
  }
  return c;
}

bool cbi_seeds() {
  const char* t = "fuzz_cbi_decode";
  bool ok = true;
  // One valid frame of each ID.
  {
    cbi::Encoder enc;
    CanFrame f;
    Bytes b;
    cbi::RobotFault rf;
    rf.flags = cbi::kRobotEstop;
    rf.fault_code = 7;
    rf.joint_mask = 0x11;
    enc.encode(rf, f);
    raw_frame(b, f);
    ok = write(t, "frame_robot_fault", b) && ok;
    b = Bytes{};
    cbi::ControllerHeartbeat hb;
    hb.enable = true;
    hb.phase = 2;
    hb.updates = 300;
    enc.encode(hb, f);
    raw_frame(b, f);
    ok = write(t, "frame_heartbeat", b) && ok;
    b = Bytes{};
    cbi::Sync s;
    s.cycle = 0x01020304U;
    enc.encode(s, f);
    raw_frame(b, f);
    ok = write(t, "frame_sync", b) && ok;
    b = Bytes{};
    enc.encode(joint_command(1), f);
    raw_frame(b, f);
    ok = write(t, "frame_joint_command", b) && ok;
    b = Bytes{};
    enc.encode(joint_state(1), f);
    raw_frame(b, f);
    ok = write(t, "frame_joint_state", b) && ok;
    b = Bytes{};
    cbi::Gyro g;
    g.cycle = 1;
    g.rate_rad_s[0] = 1.5;
    g.rate_rad_s[1] = -30.0;
    g.rate_rad_s[2] = 0.002;
    enc.encode(g, f);
    raw_frame(b, f);
    ok = write(t, "frame_gyro", b) && ok;
  }
  // A normal bus: 30 cycles of Sync, JointState, Gyro, JointCommand; the
  // 100 Hz heartbeat and robot fault frames every 10th cycle.
  {
    cbi::Encoder enc;
    CanFrame f;
    Bytes b;
    for (std::uint32_t k = 0; k < 30; ++k) {
      cbi::Sync s;
      s.cycle = 1000 + k;
      enc.encode(s, f);
      raw_frame(b, f);
      enc.encode(joint_state(static_cast<std::uint16_t>(1000 + k)), f);
      raw_frame(b, f);
      cbi::Gyro g;
      g.cycle = static_cast<std::uint16_t>(1000 + k);
      g.rate_rad_s[2] = 0.1 * k;
      enc.encode(g, f);
      raw_frame(b, f);
      enc.encode(joint_command(static_cast<int>(k)), f);
      raw_frame(b, f);
      if (k % 10 == 0) {
        cbi::ControllerHeartbeat hb;
        hb.enable = true;
        hb.phase = 2;
        hb.updates = static_cast<std::uint16_t>(k);
        enc.encode(hb, f);
        raw_frame(b, f);
        cbi::RobotFault rf;
        enc.encode(rf, f);
        raw_frame(b, f);
      }
    }
    ok = write(t, "bus_cycle", b) && ok;
  }
  // The counter rules on JointState (auto counter + CRC): in order, lost
  // frames, a repeat, a jump and its re-synchronisation, a second jump, a
  // reset_sequence and a first frame with any counter.
  {
    cbi::Encoder enc;
    CanFrame f;
    enc.encode(joint_state(5), f);
    Bytes b;
    const unsigned deltas[] = {1, 1, 2, 3, 0, 1, 4, 1, 1, 9, 5, 1, 255};
    for (unsigned d : deltas) {
      b.u8(cf::frame_op(d));
      b.u8(static_cast<std::uint8_t>(4U | cf::kSelAutoCounter | cf::kSelAutoCrc));
      for (unsigned i = 0; i < f.length; ++i) { b.u8(f.data[i]); }
    }
    b.u8(cf::kOpReset);
    b.u8(cf::frame_op(100));
    b.u8(static_cast<std::uint8_t>(4U | cf::kSelAutoCounter | cf::kSelAutoCrc));
    for (unsigned i = 0; i < f.length; ++i) { b.u8(f.data[i]); }
    ok = write(t, "counter_rules", b) && ok;
  }
  // Every rejection reason once.
  {
    cbi::Encoder enc;
    CanFrame sync;
    cbi::Sync s;
    s.cycle = 42;
    enc.encode(s, sync);
    Bytes b;
    const auto with = [&](std::uint8_t sel, std::uint32_t id32, int flags, int length, const std::uint8_t* data,
                          unsigned n) {
      b.u8(cf::frame_op(1));
      b.u8(sel);
      if ((sel & 7U) == cf::kSelRawId16) { b.u16(static_cast<std::uint16_t>(id32)); }
      if ((sel & 7U) == cf::kSelRawId32) { b.u32(id32); }
      if ((sel & cf::kSelRawFlags) != 0) { b.u8(static_cast<std::uint8_t>(flags)); }
      if ((sel & cf::kSelRawLength) != 0) { b.u8(static_cast<std::uint8_t>(length)); }
      for (unsigned i = 0; i < n; ++i) { b.u8(data[i]); }
    };
    const std::uint8_t idx = 2;  // Sync
    with(idx, 0, 0, 0, sync.data, 8);                                            // accepted
    with(idx | cf::kSelRawFlags, 0, 0, 0, sync.data, 8);                          // classic: unknown_id
    with(idx | cf::kSelRawFlags, 0, iwpgpe::port::kCanFlagFd | iwpgpe::port::kCanFlagExtended, 0, sync.data, 8);
    with(idx | cf::kSelRawFlags, 0, iwpgpe::port::kCanFlagFd | iwpgpe::port::kCanFlagRemote, 0, sync.data, 8);
    with(idx | cf::kSelRawFlags, 0, iwpgpe::port::kCanFlagFd | iwpgpe::port::kCanFlagError, 0, sync.data, 8);
    with(cf::kSelRawId16, 0x7FF, 0, 0, sync.data, 8);                             // unknown ID
    with(cf::kSelRawId32, 0x080U | (1U << 20), 0, 0, sync.data, 8);               // 0x080 plus a high bit
    with(idx | cf::kSelRawLength, 0, 0, 12, sync.data, 8);                        // wrong length (12 bytes read)
    for (int i = 0; i < 4; ++i) { b.u8(0); }
    std::uint8_t bad_crc[8];
    std::memcpy(bad_crc, sync.data, 8);
    bad_crc[0] = static_cast<std::uint8_t>(bad_crc[0] ^ 0x01U);
    with(idx, 0, 0, 0, bad_crc, 8);                                               // bad CRC
    std::uint8_t reserved[8];
    std::memcpy(reserved, sync.data, 8);
    reserved[6] = 1;
    with(static_cast<std::uint8_t>(idx | cf::kSelAutoCrc), 0, 0, 0, reserved, 8);  // reserved byte
    with(idx, 0, 0, 0, sync.data, 8);                                             // repeated
    CanFrame js;
    enc.encode(joint_state(9), js);
    js.data[24 + 1] = cbi::kJointEnabled;  // joint 1's torque-valid bit cleared, its torque left
    with(static_cast<std::uint8_t>(4U | cf::kSelAutoCrc), 0, 0, 0, js.data, js.length);  // torque without valid bit
    ok = write(t, "rejections", b) && ok;
  }
  // The encoder: every message in every value mode.
  for (unsigned mode = 0; mode < 4; ++mode) {
    Bytes b;
    for (std::uint8_t kind = 0; kind < cbi::kMessageCount; ++kind) {
      b.u8(cf::encode_op(mode));
      b.u8(kind);
      const auto value = [&](double v, double scale, unsigned k) {
        switch (mode) {
          case cf::kModeRawDouble: b.f64(v); break;
          case cf::kModeRawInt16: b.u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(v / scale))); break;
          case cf::kModeFraction: b.i32(static_cast<std::int32_t>(v / scale * 65536.0) + 32768); break;
          default: b.u8(static_cast<std::uint8_t>(k * 3U + 5U)); break;
        }
      };
      switch (kind) {
        case 0: b.u8(cbi::kRobotFaultActive); b.u8(3); b.u8(0x04); break;
        case 1: b.u8(1); b.u8(3); b.u8(0); b.u16(17); break;
        case 2: b.u32(123456); break;
        case 3:
          for (unsigned j = 0; j < 5; ++j) { value(0.1 * j, cbi::kPositionScale_rad, j); }
          for (unsigned j = 0; j < 5; ++j) { value(-1.0 * j, cbi::kVelocityScale_rad_s, j + 5); }
          for (unsigned j = 0; j < 5; ++j) { value(10.0 * j, cbi::kTorqueScale_Nm, j + 10); }
          break;
        case 4:
          b.u16(77);
          for (unsigned j = 0; j < 5; ++j) { value(-0.1 * j, cbi::kPositionScale_rad, j); }
          for (unsigned j = 0; j < 5; ++j) { value(1.0 * j, cbi::kVelocityScale_rad_s, j + 5); }
          // joints 0–3 with a torque sensor, joint 4 without (its torque exactly 0)
          for (unsigned j = 0; j < 5; ++j) { b.u8(j < 4 ? cbi::kJointEnabled | cbi::kJointTorqueValid : cbi::kJointEnabled); }
          for (unsigned j = 0; j < 4; ++j) { value(5.0 * j - 7.5, cbi::kTorqueScale_Nm, j + 15); }
          switch (mode) {
            case cf::kModeRawDouble: b.f64(0.0); break;
            case cf::kModeRawInt16: b.u16(0); break;
            case cf::kModeFraction: b.i32(0); break;
            default: b.u8(5); break;  // the special-value table's 0.0
          }
          break;
        default:
          b.u16(78);
          for (unsigned k = 0; k < 3; ++k) { value(2.0 * k - 2.0, cbi::kGyroScale_rad_s, k); }
          break;
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "encode_mode%u", mode);
    ok = write(t, name, b) && ok;
  }
  return ok;
}

// ---- fuzz_c_abi_input -----------------------------------------------------------------

/// kRun records for n nominal ticks.
void run(Bytes& b, unsigned n) {
  while (n >= 64U) {
    const unsigned k = n / 64U < 256U ? n / 64U : 256U;
    b.u8(af::kOpRun | af::kRunTimes64);
    b.u8(static_cast<std::uint8_t>(k - 1U));
    n -= 64U * k;
  }
  if (n > 0) {
    b.u8(af::kOpRun);
    b.u8(static_cast<std::uint8_t>(n - 1U));
  }
}
void perturb_special(Bytes& b, int field, std::uint8_t index, bool persistent) {
  b.u8(af::perturb_op(af::kModeSpecial, persistent));
  b.u8(static_cast<std::uint8_t>(field));
  b.u8(index);
}
void perturb_raw_float(Bytes& b, int field, float v, bool persistent) {
  b.u8(af::perturb_op(af::kModeRaw, persistent));
  b.u8(static_cast<std::uint8_t>(field));
  b.f32(v);
}
void clear_overrides(Bytes& b) {
  b.u8(af::perturb_op(af::kModeClear, false));
  b.u8(0);
}
void rearm(Bytes& b) { b.u8(af::kOpRearm); }
void mutate_f32(Bytes& b, std::uint8_t field, float v) {
  b.u8(field);
  b.u8(af::kCfgModeRaw);
  b.f32(v);
}
void mutate_u32(Bytes& b, std::uint8_t field, std::uint32_t v) {
  b.u8(field);
  b.u8(af::kCfgModeRaw);
  b.u32(v);
}

bool c_abi_seeds() {
  const char* t = "fuzz_c_abi_input";
  bool ok = true;
  // The default configuration of each task, long enough for two updates
  // (5 trials of T = 1000 ticks and their homing each).
  for (int task = 0; task < 2; ++task) {
    Bytes b;
    b.u8(af::setup(task, 0, static_cast<unsigned>(task)));
    run(b, 14000);
    ok = write(t, task == 0 ? "reaching_default" : "cart_pole_default", b) && ok;
  }
  // Short trials (T = 20): many records and updates; paper and default learners.
  for (int task = 0; task < 2; ++task) {
    for (int variant = 2; variant < 4; ++variant) {
      Bytes b;
      b.u8(af::setup(task, variant, static_cast<unsigned>(2 + variant)));
      run(b, 3000);
      char name[48];
      std::snprintf(name, sizeof name, "%s_short_%s", task == 0 ? "reaching" : "cart_pole",
                    variant == 2 ? "default" : "paper");
      ok = write(t, name, b) && ok;
    }
  }
  // Faults and recoveries: NaN reading, implausible reading, stale and
  // jumping clocks, odd enable values, no input, no output, a raw input.
  {
    Bytes b;
    b.u8(af::setup(0, 2, 4));
    run(b, 100);
    perturb_special(b, af::kFieldPosition + 1, 0, false);  // NaN
    run(b, 5);
    rearm(b);
    run(b, 60);
    perturb_special(b, af::kFieldVelocity + 2, 22, false);  // just above the plausible speed
    rearm(b);
    run(b, 60);
    perturb_special(b, af::kFieldTimestamp, 0, false);  // stale timestamp
    rearm(b);
    run(b, 30);
    perturb_special(b, af::kFieldTimestamp, 3, false);  // just past the watchdog
    rearm(b);
    perturb_special(b, af::kFieldSequence, 0, false);  // stale sequence
    rearm(b);
    b.u8(af::kOpJump);  // sequence and timestamp jump
    b.u32(1000);
    b.f64(1.0);
    rearm(b);
    b.u8(af::kOpEnable | 0x80);  // enable = 2: off
    b.i32(2);
    b.u8(af::kOpEnable);
    b.u8(1);
    b.u8(af::kOpNullIn);
    b.u8(af::kOpNullOut);
    rearm(b);
    run(b, 40);
    b.u8(af::kOpRawInput);
    b.u32(0);
    b.f64(0.0);
    for (int i = 0; i < 14; ++i) { b.f32(0.0f); }
    b.i32(1);
    rearm(b);
    run(b, 500);
    ok = write(t, "faults", b) && ok;
  }
  // Measurements and readings held at extremes, in trials.
  {
    Bytes b;
    b.u8(af::setup(1, 2, 5));
    run(b, 60);
    perturb_raw_float(b, af::kFieldMeasurement + 2, 1e30f, true);
    run(b, 100);
    clear_overrides(b);
    rearm(b);
    run(b, 100);
    perturb_special(b, af::kFieldVelocity, 20, true);  // at the plausible speed
    run(b, 100);
    clear_overrides(b);
    perturb_special(b, af::kFieldPosition + 4, 19, true);  // at the plausible position edge
    run(b, 100);
    clear_overrides(b);
    rearm(b);
    run(b, 300);
    ok = write(t, "extremes", b) && ok;
  }
  // Every other entry point, and invalid contexts.
  {
    Bytes b;
    b.u8(af::setup(0, 3, 6));
    run(b, 50);
    for (std::uint8_t which = 0; which < 10; ++which) {
      b.u8(af::kOpCall);
      b.u8(which);
      switch (which) {
        case 2: b.i32(IWPGPE_OK); break;
        case 3: case 4: b.u8(9); break;   // status / phase 1
        case 5: b.u8(3); b.u32(0); break;  // capacity = P
        case 8: case 9: b.u8(1); break;   // task 0
        default: break;
      }
    }
    b.u8(af::kOpCall);
    b.u8(1);  // evaluation of the mean
    run(b, 200);
    b.u8(af::kOpCall);
    b.u8(0);  // learning again
    for (std::uint8_t which = 0; which < 4; ++which) {
      b.u8(af::kOpBadCtx);
      b.u8(which);
      if (which == 3) { b.u8(5); }
    }
    run(b, 200);
    ok = write(t, "calls", b) && ok;
  }
  // Re-inits: a valid one with wide limits, refused ones (bad ABI version,
  // storage too small), then zero-torque fault mode.
  {
    Bytes b;
    b.u8(af::setup(0, 2, 7));
    run(b, 100);
    b.u8(af::reinit_op(3));
    mutate_f32(b, af::kCfgTorqueMax, 1e4f);
    mutate_f32(b, af::kCfgKp + 1, 1e6f);
    mutate_f32(b, af::kCfgReadingMargin, 100.0f);
    b.u8(0);  // full storage
    run(b, 200);
    b.u8(af::reinit_op(1));
    mutate_u32(b, af::kCfgAbiVersion, IWPGPE_ABI_VERSION + 1U);
    b.u8(0);
    b.u8(af::reinit_op(1));
    mutate_u32(b, af::kCfgSamplesPerUpdate, 2);
    b.u8(3);  // one byte too small
    run(b, 100);
    b.u8(af::reinit_op(2));
    b.u8(af::kCfgFaultMode);
    b.u8(af::kCfgModeRaw);
    b.i32(IWPGPE_FAULT_ZERO_TORQUE);
    mutate_u32(b, af::kCfgRolloutTicks, 7);
    b.u8(0);
    run(b, 100);
    perturb_special(b, af::kFieldPosition, 0, false);
    run(b, 10);
    rearm(b);
    run(b, 300);
    ok = write(t, "reinit", b) && ok;
  }
  return ok;
}

// ---- fuzz_checkpoint_load ---------------------------------------------------------------

namespace kf = iwpgpe::fuzz::checkpoint_format;
namespace kb = iwpgpe::fuzz::checkpoint_bases;

template <class L>
kb::Bytes blob_of(int base) {
  L l;
  kb::make_state(l, base, 1U);
  return kb::save_of(l);
}

kb::Bytes abi_blob_of(int task, int base) {
  static iwpgpe_storage storage;
  const iwpgpe_context* ctx = kb::make_abi_state(storage, task, base, 1U);
  return ctx != nullptr ? kb::abi_save_of(ctx, task) : kb::Bytes{};
}

/// One patch record: offset (u24), 1..16 bytes.
void patch(Bytes& b, std::size_t offset, const std::uint8_t* bytes, std::size_t n) {
  b.u16(static_cast<std::uint16_t>(offset & 0xFFFFU));
  b.u8(static_cast<std::uint8_t>(offset >> 16U));
  b.u8(static_cast<std::uint8_t>(n - 1U));
  for (std::size_t i = 0; i < n; ++i) { b.u8(bytes[i]); }
}

bool checkpoint_seeds() {
  const char* t = "fuzz_checkpoint_load";
  bool ok = true;
  const char* loaders[kf::kLoaderCount] = {"pgpe_float", "pgpe_double", "pgpe_no_generations", "pgpe_small",
                                           "reinforce_float", "reinforce_small", "abi_reaching", "abi_cart_pole"};
  const char* base_names[kf::kBaseCount] = {"trained", "options", "fresh"};
  // Every loader and base: the valid base blob as it is (patch mode, no
  // patch: the accepted path), and with a field changed and the CRC fixed.
  for (int l = 0; l < kf::kLoaderCount; ++l) {
    for (int base = 0; base < kf::kBaseCount; ++base) {
      char name[64];
      Bytes b;
      b.u8(kf::setup(l, kf::kModePatchCrcFixed, base, l >= 6 && base == 0));
      b.u8(kf::kSizeExact);
      std::snprintf(name, sizeof name, "%s_%s", loaders[l], base_names[base]);
      ok = write(t, name, b) && ok;
    }
    // The version (offset 4), the total size (16) and the first payload
    // byte (24: N of the configuration) changed, the CRC recomputed.
    const std::uint8_t two[2] = {2, 0};
    const std::uint8_t big[4] = {0xFF, 0xFF, 0, 0};
    const std::uint8_t n0[4] = {0, 0, 0, 0};
    const std::pair<const char*, std::pair<std::size_t, const std::uint8_t*>> edits[] = {
        {"version", {4, two}}, {"size_field", {16, big}}, {"config_n0", {24, n0}}};
    for (const auto& e : edits) {
      Bytes b;
      b.u8(kf::setup(l, kf::kModePatchCrcFixed, 0));
      b.u8(kf::kSizeExact);
      patch(b, e.second.first, e.second.second, e.first[0] == 'v' ? 2U : 4U);
      char name[64];
      std::snprintf(name, sizeof name, "%s_edit_%s", loaders[l], e.first);
      ok = write(t, name, b) && ok;
    }
    // Truncated by one byte, and one extra byte (ignored).
    Bytes shorter;
    shorter.u8(kf::setup(l, kf::kModePatchCrcFixed, 0));
    shorter.u8(kf::kSizeTruncated);
    const std::size_t total = l == 6 ? IWPGPE_REACHING_CHECKPOINT_SIZE : 0U;
    shorter.u16(static_cast<std::uint16_t>(total == 0U ? 0xFFFFU : total - 1U));
    char name[64];
    std::snprintf(name, sizeof name, "%s_truncated", loaders[l]);
    ok = write(t, name, shorter) && ok;
    Bytes longer;
    longer.u8(kf::setup(l, kf::kModePatchCrcFixed, 0));
    longer.u8(kf::kSizeExtended);
    longer.u8(0);
    std::snprintf(name, sizeof name, "%s_extended", loaders[l]);
    ok = write(t, name, longer) && ok;
  }
  // Whole blobs for the raw and CRC-fixed modes (the framing checks):
  // the small learners in every base, the C ABI's reaching learner once.
  const auto whole = [&](int loader, unsigned mode, int base, const kb::Bytes& blob, const char* name) {
    Bytes b;
    b.u8(kf::setup(loader, mode, base));
    b.v.insert(b.v.end(), blob.begin(), blob.end());
    ok = write(t, name, b) && ok;
  };
  for (int base = 0; base < kf::kBaseCount; ++base) {
    char name[64];
    std::snprintf(name, sizeof name, "raw_pgpe_small_%s", base_names[base]);
    whole(3, kf::kModeRaw, base, blob_of<kb::PgpeSmall>(base), name);
    std::snprintf(name, sizeof name, "raw_reinforce_small_%s", base_names[base]);
    whole(5, kf::kModeRaw, base, blob_of<kb::ReinforceSmall>(base), name);
  }
  const kb::Bytes reaching = abi_blob_of(IWPGPE_TASK_REACHING, 0);
  whole(6, kf::kModeBlobCrcFixed, 0, reaching, "blob_abi_reaching_trained");
  // Raw framing failures: empty, a header only, the wrong magic.
  {
    Bytes b;
    b.u8(kf::setup(0, kf::kModeRaw, 0));
    ok = write(t, "raw_empty", b) && ok;
    whole(0, kf::kModeRaw, 0, kb::Bytes(reaching.begin(), reaching.begin() + 24), "raw_header_only");
    kb::Bytes bad = reaching;
    bad[0] = 'X';
    whole(6, kf::kModeRaw, 0, bad, "raw_abi_bad_magic");
  }
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus dir>   (e.g. build/release/tests/fuzz/seeds)\n", argv[0]);
    return 2;
  }
  g_root = argv[1];
  bool ok = cbi_seeds();
  ok = c_abi_seeds() && ok;
  ok = checkpoint_seeds() && ok;
  std::printf("%d seeds written under %s\n", g_written, g_root.c_str());
  return ok ? 0 : 1;
}
