// The codec against port/dbc/cbi.dbc, read at test time by an independent
// DBC reader (dbc_reader.hpp): the DBC's layout, every signal's full raw
// range through the encoder, random valid payloads through the decoder, and
// every ID × length through the decoder. If the codec or the DBC changes
// alone, these fail.
#include <catch2/catch.hpp>

#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "cbi_fields.hpp"
#include "dbc_reader.hpp"
#include "iwpgpe/port/cbi_protocol.hpp"

using namespace iwpgpe::port;
using namespace iwpgpe::port::cbi;
namespace dbc = iwpgpe_test::dbc;
namespace cf = iwpgpe_test::cbi_fields;

namespace {

const dbc::Database& database() {
  static const dbc::Database db = dbc::load(IWPGPE_CBI_DBC_PATH);
  return db;
}

bool is_e2e(const dbc::Signal& s) { return s.name == "CRC" || s.name == "Counter"; }

// Raw values to try for a signal: all of them up to 16 bits, a dense sample
// (every value below 2^16, the top 2^16, powers of two ± 1, 100 000 random)
// above.
std::vector<std::int64_t> raw_values(const dbc::Signal& s, std::mt19937_64& rng) {
  std::vector<std::int64_t> v;
  if (s.length <= 16) {
    for (std::int64_t r = s.raw_min(); r <= s.raw_max(); ++r) { v.push_back(r); }
    return v;
  }
  std::set<std::int64_t> set;
  for (std::int64_t r = 0; r < 65536; ++r) {
    set.insert(s.raw_min() + r);
    set.insert(s.raw_max() - r);
  }
  for (int b = 0; b < s.length; ++b) {
    for (std::int64_t d : {-1, 0, 1}) {
      const std::int64_t r = (std::int64_t{1} << b) + d;
      if (r >= s.raw_min() && r <= s.raw_max()) { set.insert(r); }
    }
  }
  std::uniform_int_distribution<std::int64_t> dist(s.raw_min(), s.raw_max());
  for (int i = 0; i < 100000; ++i) { set.insert(dist(rng)); }
  v.assign(set.begin(), set.end());
  return v;
}

template <typename T>
const dbc::Message& dbc_message() {
  const dbc::Message* m = database().find(static_cast<std::uint32_t>(cf::id_of(static_cast<const T*>(nullptr))));
  REQUIRE(m != nullptr);
  return *m;
}

// Field of each DBC signal (nullptr for CRC, Counter, reserved).
template <typename T>
std::vector<const cf::Field<T>*> field_of_signal(const dbc::Message& dm, const std::vector<cf::Field<T>>& fields) {
  std::vector<const cf::Field<T>*> out(dm.signals.size(), nullptr);
  for (const cf::Field<T>& f : fields) {
    const int i = dm.index(f.signal);
    INFO(dm.name << "." << f.signal);
    REQUIRE(i >= 0);
    out[static_cast<std::size_t>(i)] = &f;
  }
  for (std::size_t i = 0; i < dm.signals.size(); ++i) {
    const dbc::Signal& s = dm.signals[i];
    INFO(dm.name << "." << s.name << " has no codec field and is neither E2E nor reserved");
    CHECK((out[i] != nullptr || is_e2e(s) || s.reserved()));
  }
  return out;
}

// (a) every raw value of every field signal: the codec encodes physical =
// raw × DBC factor, the DBC reader decodes the bytes to the same value, the
// codec decodes them back to it; E2E and reserved signals as specified.
template <typename T>
void check_encode_all_raw(const dbc::Message& dm, const std::vector<const cf::Field<T>*>& field_of) {
  std::mt19937_64 rng(0xCB1);
  Encoder enc;
  Decoder dec;
  std::uint8_t counter = 0;
  long frames = 0;
  long mismatches = 0;
  std::string first;
  const auto fail = [&](const std::string& what) {
    if (mismatches++ == 0) { first = what; }
  };
  for (std::size_t si = 0; si < dm.signals.size(); ++si) {
    if (field_of[si] == nullptr) { continue; }
    const dbc::Signal& s = dm.signals[si];
    for (std::int64_t raw : raw_values(s, rng)) {
      T t = cf::base_message(static_cast<const T*>(nullptr));
      field_of[si]->set(t, s.physical(raw));
      CanFrame f;
      const CodecStatus st = enc.encode(t, f);
      ++frames;
      if (st != CodecStatus::kOk) {
        fail(s.name + " raw " + std::to_string(raw) + ": encode " + codec_status_name(st));
        continue;
      }
      if (f.id != dm.id || f.length != dm.length || f.flags != (kCanFlagFd | kCanFlagBrs)) {
        fail("frame header");
      }
      const std::vector<double> v = dm.decode(f.data);
      Message out;
      const CodecStatus ds = dec.decode(f, out);
      if (ds != CodecStatus::kOk) { fail(s.name + ": decode " + codec_status_name(ds)); }
      const T& back = cf::part(out, static_cast<const T*>(nullptr));
      for (std::size_t k = 0; k < dm.signals.size(); ++k) {
        const dbc::Signal& sk = dm.signals[k];
        double want = 0.0;
        if (sk.name == "CRC") {
          want = dbc::e2e_crc(dm.id, f.data, f.length);
        } else if (sk.name == "Counter") {
          want = counter;
        } else if (field_of[k] != nullptr) {
          want = field_of[k]->get(t);
          if (field_of[k]->get(back) != v[k]) { fail(s.name + " raw " + std::to_string(raw) + ": codec decode of " + sk.name); }
        }
        if (v[k] != want) {
          char buf[160];
          std::snprintf(buf, sizeof buf, " raw %lld: DBC %s = %.17g, want %.17g", static_cast<long long>(raw),
                        sk.name.c_str(), v[k], want);
          fail(s.name + buf);
        }
      }
      counter = static_cast<std::uint8_t>(counter + 1U);
    }
  }
  INFO(dm.name << ": " << frames << " frames, first mismatch: " << first);
  CHECK(mismatches == 0);
  CHECK(frames > 0);
}

// Random payload with valid E2E bytes; reserved signals, and signals whose
// ValidWhen bit is 0, zeroed unless `keep_reserved`.
void random_payload(const dbc::Message& dm, std::mt19937_64& rng, std::uint8_t counter, bool keep_reserved,
                    std::uint8_t* data) {
  for (int i = 0; i < dm.length; ++i) { data[i] = static_cast<std::uint8_t>(rng()); }
  if (!keep_reserved) {
    for (const dbc::Signal& s : dm.signals) {
      if (s.reserved()) { s.put_raw(data, 0); }
    }
    dm.clear_without_valid(data);
  }
  data[1] = counter;
  data[0] = dbc::e2e_crc(dm.id, data, dm.length);
}

// (b) random valid payloads: the codec's decode equals the DBC's; with
// reserved bits left random, the codec rejects exactly the frames whose
// reserved signals the DBC reads as non-zero or that set a signal whose
// ValidWhen bit is 0.
template <typename T>
void check_decode_random(const dbc::Message& dm, const std::vector<const cf::Field<T>*>& field_of) {
  std::mt19937_64 rng(0xD8C);
  Decoder dec;
  std::uint8_t counter = 7;
  long mismatches = 0;
  long reserved_rejected = 0;
  for (int n = 0; n < 40000; ++n) {
    const bool keep_reserved = (n % 2) == 1;
    CanFrame f;
    f.id = dm.id;
    f.length = static_cast<std::uint8_t>(dm.length);
    f.flags = kCanFlagFd | kCanFlagBrs;
    random_payload(dm, rng, counter, keep_reserved, f.data);
    const std::vector<double> v = dm.decode(f.data);
    bool reserved_set = false;
    for (std::size_t k = 0; k < dm.signals.size(); ++k) { reserved_set |= dm.signals[k].reserved() && v[k] != 0.0; }
    reserved_set |= dm.set_without_valid(f.data) != nullptr;
    Message out;
    const CodecStatus st = dec.decode(f, out);
    if (reserved_set) {
      mismatches += st != CodecStatus::kOutOfRange;
      ++reserved_rejected;
      continue;  // rejected: the receive state did not move, reuse the counter
    }
    if (st != CodecStatus::kOk) {
      ++mismatches;
      continue;
    }
    counter = static_cast<std::uint8_t>(counter + 1U);
    CHECK(out.id == static_cast<MessageId>(dm.id));
    const T& got = cf::part(out, static_cast<const T*>(nullptr));
    for (std::size_t k = 0; k < dm.signals.size(); ++k) {
      if (field_of[k] != nullptr && field_of[k]->get(got) != v[k]) { ++mismatches; }
    }
  }
  INFO(dm.name);
  CHECK(mismatches == 0);
  CHECK(dec.counters().frames_lost == 0);
  CHECK(dec.counters().rejected[static_cast<int>(CodecStatus::kOutOfRange)] == static_cast<std::uint32_t>(reserved_rejected));
}

// (a) and (b) for message type T, over its DBC entry and each DBC signal's codec field.
template <typename T>
void check_message() {
  const dbc::Message& dm = dbc_message<T>();
  const auto fields = cf::fields(static_cast<const T*>(nullptr));
  const auto field_of = field_of_signal(dm, fields);
  SECTION(std::string("encode: every raw value, DBC decode equal ") + dm.name) { check_encode_all_raw<T>(dm, field_of); }
  SECTION(std::string("decode: random valid payloads equal the DBC decode ") + dm.name) {
    check_decode_random<T>(dm, field_of);
  }
}

}  // namespace

TEST_CASE("dbc: the file parses and describes exactly the six CB-i frames as CAN FD with BRS") {
  const dbc::Database& db = database();
  INFO(db.error);
  REQUIRE(db.ok());
  CHECK(db.nodes == std::vector<std::string>{"Controller", "Robot"});
  REQUIRE(db.messages.size() == static_cast<std::size_t>(kMessageCount));
  for (int i = 0; i < kMessageCount; ++i) {
    const MessageId id = message_id_at(i);
    const dbc::Message* m = db.find(static_cast<std::uint32_t>(id));
    REQUIRE(m != nullptr);
    INFO(m->name);
    CHECK(m->length == message_length(id));
    CHECK(m->fd);
    CHECK(m->brs);
    const bool from_robot = id == MessageId::kJointState || id == MessageId::kGyro || id == MessageId::kRobotFault;
    CHECK(m->transmitter == (from_robot ? "Robot" : "Controller"));
    // Every bit of the payload is covered by exactly one signal (reserved
    // ones included): no gap, no overlap.
    std::vector<int> cover(static_cast<std::size_t>(8 * m->length), 0);
    for (const dbc::Signal& s : m->signals) {
      for (int b = 0; b < s.length; ++b) { ++cover[static_cast<std::size_t>(s.start_bit + b)]; }
      CHECK(s.offset == 0.0);
      if (s.reserved()) {
        CHECK(s.minimum == 0.0);
        CHECK(s.maximum == 0.0);
      } else {
        INFO(s.name);
        CHECK(s.minimum == Approx(s.physical(s.raw_min())).epsilon(1e-12));
        CHECK(s.maximum == Approx(s.physical(s.raw_max())).epsilon(1e-12));
      }
    }
    for (std::size_t b = 0; b < cover.size(); ++b) {
      INFO("bit " << b);
      CHECK(cover[b] == 1);
    }
    const dbc::Signal* crc = m->find("CRC");
    const dbc::Signal* counter = m->find("Counter");
    REQUIRE(crc != nullptr);
    REQUIRE(counter != nullptr);
    CHECK((crc->start_bit == 0 && crc->length == 8 && !crc->is_signed));
    CHECK((counter->start_bit == 8 && counter->length == 8 && !counter->is_signed));
  }
}

TEST_CASE("dbc: the DBC's scalings are the codec's") {
  const auto factor = [](MessageId id, const char* sig) {
    const dbc::Message* m = database().find(static_cast<std::uint32_t>(id));
    REQUIRE(m != nullptr);
    const dbc::Signal* s = m->find(sig);
    REQUIRE(s != nullptr);
    return s->factor;
  };
  CHECK(factor(MessageId::kJointCommand, "DesiredPosition0") == kPositionScale_rad);
  CHECK(factor(MessageId::kJointCommand, "DesiredVelocity4") == kVelocityScale_rad_s);
  CHECK(factor(MessageId::kJointCommand, "Torque2") == kTorqueScale_Nm);
  CHECK(factor(MessageId::kJointState, "Position3") == kPositionScale_rad);
  CHECK(factor(MessageId::kJointState, "Velocity1") == kVelocityScale_rad_s);
  CHECK(factor(MessageId::kGyro, "RateZ") == kGyroScale_rad_s);
  CHECK(factor(MessageId::kJointState, "MeasuredTorque0") == kTorqueScale_Nm);
  CHECK(factor(MessageId::kJointState, "MeasuredTorque4") == kTorqueScale_Nm);
}

TEST_CASE("dbc: JointState's measured torques carry the ValidWhen rule, and only they") {
  const dbc::Message* m = database().find(static_cast<std::uint32_t>(MessageId::kJointState));
  REQUIRE(m != nullptr);
  int qualified = 0;
  for (const dbc::Message& msg : database().messages) {
    for (const dbc::Signal& s : msg.signals) { qualified += s.valid_when.empty() ? 0 : 1; }
  }
  CHECK(qualified == kJoints);
  for (int j = 0; j < kJoints; ++j) {
    const dbc::Signal* t = m->find("MeasuredTorque" + std::to_string(j));
    const dbc::Signal* v = m->find("Joint" + std::to_string(j) + "TorqueValid");
    REQUIRE(t != nullptr);
    REQUIRE(v != nullptr);
    CHECK(t->valid_when == v->name);
    CHECK((t->start_bit == 256 + 16 * j && t->length == 16 && t->is_signed));  // bytes 32 + 2j, 33 + 2j
    CHECK((v->start_bit == 8 * (24 + j) + 5 && v->length == 1));               // status byte bit 5
  }
}

TEST_CASE("dbc: Sync against the codec") { check_message<Sync>(); }
TEST_CASE("dbc: JointCommand against the codec") { check_message<JointCommand>(); }
TEST_CASE("dbc: JointState against the codec") { check_message<JointState>(); }
TEST_CASE("dbc: Gyro against the codec") { check_message<Gyro>(); }
TEST_CASE("dbc: ControllerHeartbeat against the codec") { check_message<ControllerHeartbeat>(); }
TEST_CASE("dbc: RobotFault against the codec") { check_message<RobotFault>(); }

// (c) every 11-bit ID and every length 0..64 (valid E2E bytes, reserved
// zero): only the six IDs at their own length decode; the rest is rejected
// and counted, never a crash (run under the sanitize preset too).
TEST_CASE("dbc: every ID 0..0x7FF x every length 0..64 through the decoder") {
  const dbc::Database& db = database();
  REQUIRE(db.ok());
  std::mt19937_64 rng(0x7FF);
  Decoder dec;
  std::uint8_t counter[0x800] = {};
  std::uint32_t expect_ok = 0;
  std::uint32_t expect_unknown = 0;
  std::uint32_t expect_length = 0;
  long wrong = 0;
  for (std::uint32_t id = 0; id <= 0x7FF; ++id) {
    const dbc::Message* dm = db.find(id);
    for (int len = 0; len <= 64; ++len) {
      CanFrame f;
      f.id = id;
      f.length = static_cast<std::uint8_t>(len);
      f.flags = kCanFlagFd | kCanFlagBrs;
      for (int i = 0; i < len; ++i) { f.data[i] = static_cast<std::uint8_t>(rng()); }
      if (dm != nullptr && len == dm->length) {
        for (const dbc::Signal& s : dm->signals) {
          if (s.reserved()) { s.put_raw(f.data, 0); }
        }
        dm->clear_without_valid(f.data);
      }
      if (len >= 2) { f.data[1] = counter[id]; }
      if (len >= 1) { f.data[0] = dbc::e2e_crc(id, f.data, len); }
      Message out;
      out.id = MessageId::kSync;
      const CodecStatus st = dec.decode(f, out);
      CodecStatus want = CodecStatus::kUnknownId;
      if (dm != nullptr) { want = len == dm->length ? CodecStatus::kOk : CodecStatus::kWrongLength; }
      wrong += st != want;
      if (want == CodecStatus::kOk) {
        ++expect_ok;
        wrong += out.id != static_cast<MessageId>(id);
        counter[id] = static_cast<std::uint8_t>(counter[id] + 1U);
      } else {
        wrong += out.id != MessageId::kSync;  // a rejected frame leaves `out` alone
        (want == CodecStatus::kUnknownId ? expect_unknown : expect_length) += 1;
      }
    }
  }
  CHECK(wrong == 0);
  CHECK(expect_ok == 6U);
  CHECK(dec.counters().accepted == expect_ok);
  CHECK(dec.counters().rejected[static_cast<int>(CodecStatus::kUnknownId)] == expect_unknown);
  CHECK(dec.counters().rejected[static_cast<int>(CodecStatus::kWrongLength)] == expect_length);
  CHECK(dec.counters().malformed() == expect_unknown + expect_length);
  CHECK(expect_unknown == (0x800U - 6U) * 65U);
  CHECK(expect_length == 6U * 64U);
}
