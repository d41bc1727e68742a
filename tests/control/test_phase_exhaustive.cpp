// The phase function (lib/include/iwpgpe/control/phase.hpp) over its whole
// domain: every value a Phase can hold (all 256 of its std::uint8_t, the 5
// declared and 251 that are not) × every one of the 64 combinations of
// PhaseEvents, each result checked against a table written here from the
// header's comment — rows "from, events that must hold, events that must
// not, to", the first matching row wins — not against a copy of its switch.
// Then entered_phase() over every (to, refused) and phase_name() over every
// value. 256 × 64 + 256 × 2 + 256 cases; microseconds.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <string>

#include "iwpgpe/control/phase.hpp"

using iwpgpe::control::entered_phase;
using iwpgpe::control::kPhaseCount;
using iwpgpe::control::next_phase;
using iwpgpe::control::Phase;
using iwpgpe::control::phase_name;
using iwpgpe::control::PhaseEvents;

namespace {

// One bit per event, in PhaseEvents' order.
enum : unsigned {
  kFaultBit = 1U << 0,
  kRearm = 1U << 1,
  kHomed = 1U << 2,
  kRolloutDone = 1U << 3,
  kUpdateDue = 1U << 4,
  kUpdateDone = 1U << 5,
  kAllEvents = 64U,
};

PhaseEvents events_of(unsigned bits) {
  PhaseEvents e;
  e.fault = (bits & kFaultBit) != 0U;
  e.rearm = (bits & kRearm) != 0U;
  e.homed = (bits & kHomed) != 0U;
  e.rollout_done = (bits & kRolloutDone) != 0U;
  e.update_due = (bits & kUpdateDue) != 0U;
  e.update_done = (bits & kUpdateDone) != 0U;
  return e;
}

constexpr int kAnyOther = -1;  // a row for every phase but kFault (the "other  fault  kFault" row)
constexpr int kUndeclared = -2;  // a row for every value that is no declared Phase

struct Row {
  int from;         ///< a Phase value, kAnyOther or kUndeclared
  unsigned all_of;  ///< events that must hold
  unsigned none_of; ///< events that must not
  Phase to;
};

// phase.hpp's table ("from, event (the first that holds wins), to"), read
// top to bottom. kRecord's and kUpdate's "otherwise" rows have no condition;
// kHoming without `homed` stays in kHoming; undeclared values fail safe.
constexpr Row kTable[] = {
    {static_cast<int>(Phase::kFault), kRearm, kFaultBit, Phase::kHoming},
    {static_cast<int>(Phase::kFault), 0U, 0U, Phase::kFault},
    {kUndeclared, 0U, 0U, Phase::kFault},
    {kAnyOther, kFaultBit, 0U, Phase::kFault},
    {static_cast<int>(Phase::kHoming), kUpdateDue, 0U, Phase::kUpdate},
    {static_cast<int>(Phase::kHoming), kHomed | kRolloutDone, 0U, Phase::kRecord},
    {static_cast<int>(Phase::kHoming), kHomed, 0U, Phase::kRollout},
    {static_cast<int>(Phase::kHoming), 0U, 0U, Phase::kHoming},
    {static_cast<int>(Phase::kRollout), kRolloutDone, 0U, Phase::kHoming},
    {static_cast<int>(Phase::kRollout), 0U, 0U, Phase::kRollout},
    {static_cast<int>(Phase::kRecord), kUpdateDue, 0U, Phase::kUpdate},
    {static_cast<int>(Phase::kRecord), 0U, 0U, Phase::kHoming},
    {static_cast<int>(Phase::kUpdate), kUpdateDone, 0U, Phase::kHoming},
    {static_cast<int>(Phase::kUpdate), 0U, 0U, Phase::kUpdate},
};

bool declared(int value) { return value >= 0 && value < kPhaseCount; }

bool row_applies(const Row& r, int value) {
  if (r.from == kUndeclared) { return !declared(value); }
  if (r.from == kAnyOther) { return declared(value) && value != static_cast<int>(Phase::kFault); }
  return r.from == value;
}

/// The table's answer and the row that gave it.
Phase expected(int value, unsigned bits, int& row_index) {
  for (int i = 0; i < static_cast<int>(sizeof kTable / sizeof kTable[0]); ++i) {
    const Row& r = kTable[i];
    if (row_applies(r, value) && (bits & r.all_of) == r.all_of && (bits & r.none_of) == 0U) {
      row_index = i;
      return r.to;
    }
  }
  row_index = -1;
  return Phase::kFault;
}

/// Any std::uint8_t as a Phase, as a value read from memory would be
/// (the enum's underlying type is std::uint8_t: every value is valid).
Phase phase_value(int v) {
  Phase p;
  const auto byte = static_cast<std::uint8_t>(v);
  static_assert(sizeof p == sizeof byte, "Phase is one byte");
  std::memcpy(&p, &byte, sizeof p);
  return p;
}

// The edges of phase.hpp's diagram, and staying put.
bool drawn_edge(Phase from, Phase to) {
  if (from == to) { return true; }
  switch (from) {
    case Phase::kFault: return to == Phase::kHoming;
    case Phase::kHoming: return to == Phase::kUpdate || to == Phase::kRecord || to == Phase::kRollout || to == Phase::kFault;
    case Phase::kRollout: return to == Phase::kHoming || to == Phase::kFault;
    case Phase::kRecord: return to == Phase::kUpdate || to == Phase::kHoming || to == Phase::kFault;
    case Phase::kUpdate: return to == Phase::kHoming || to == Phase::kFault;
  }
  return to == Phase::kFault;
}

}  // namespace

// A constant expression too, for the same table: the function is constexpr,
// so a firmware may fold it; one row of each phase checked at compile time.
static_assert(next_phase(Phase::kFault, PhaseEvents{false, true, false, false, false, false}) == Phase::kHoming, "");
static_assert(next_phase(Phase::kHoming, PhaseEvents{false, false, true, true, false, false}) == Phase::kRecord, "");
static_assert(next_phase(Phase::kRollout, PhaseEvents{false, false, false, true, false, false}) == Phase::kHoming, "");
static_assert(next_phase(Phase::kRecord, PhaseEvents{false, false, false, false, true, false}) == Phase::kUpdate, "");
static_assert(next_phase(Phase::kUpdate, PhaseEvents{false, false, false, false, false, false}) == Phase::kUpdate, "");

TEST_CASE("phase exhaustive: every Phase byte value x every event combination gives the header table's phase") {
  int row_used[sizeof kTable / sizeof kTable[0]] = {};
  std::uint32_t cases = 0;
  for (int v = 0; v < 256; ++v) {
    const Phase from = phase_value(v);
    for (unsigned bits = 0; bits < kAllEvents; ++bits) {
      int row = -1;
      const Phase want = expected(v, bits, row);
      const Phase got = next_phase(from, events_of(bits));
      ++cases;
      if (got != want || row < 0) {  // one INFO'd failure per case, not 16,384 CHECKs' worth of output
        INFO("phase value " << v << ", events 0x" << std::hex << bits << std::dec << ", table row " << row);
        CHECK(static_cast<int>(got) == static_cast<int>(want));
        CHECK(row >= 0);
      }
      ++row_used[row < 0 ? 0 : row];
      // Whatever the table says, the result is a declared phase and one of
      // the diagram's edges; a fault event never leaves the fault or reaches
      // any other phase; an undeclared value always fails safe.
      CHECK((declared(static_cast<int>(got)) && (!declared(v) ? got == Phase::kFault : drawn_edge(from, got))));
      if ((bits & kFaultBit) != 0U) { CHECK(got == Phase::kFault); }
    }
  }
  CHECK(cases == 256U * kAllEvents);
  for (int i = 0; i < static_cast<int>(sizeof kTable / sizeof kTable[0]); ++i) {
    INFO("table row " << i << " decided no case: the table has a dead row");
    CHECK(row_used[i] > 0);
  }
}

TEST_CASE("phase exhaustive: each event matters only where the table reads it") {
  // For every declared phase and every combination, flipping an event the
  // phase's rows do not mention never changes the result (kFault reads only
  // fault and rearm; kRollout only fault and rollout_done; ...).
  const unsigned read_by[kPhaseCount] = {
      kFaultBit | kRearm,                                 // kFault
      kFaultBit | kUpdateDue | kHomed | kRolloutDone,     // kHoming
      kFaultBit | kRolloutDone,                           // kRollout
      kFaultBit | kUpdateDue,                             // kRecord
      kFaultBit | kUpdateDone,                            // kUpdate
  };
  for (int v = 0; v < kPhaseCount; ++v) {
    for (unsigned bits = 0; bits < kAllEvents; ++bits) {
      const Phase base = next_phase(phase_value(v), events_of(bits));
      for (unsigned b = 1; b < kAllEvents; b <<= 1U) {
        const Phase flipped = next_phase(phase_value(v), events_of(bits ^ b));
        if ((read_by[v] & b) == 0U) {
          INFO("phase " << v << ", events 0x" << std::hex << bits << ", flipped 0x" << b);
          CHECK(flipped == base);
        }
      }
    }
    // ... and every event it reads changes the result for some combination.
    for (unsigned b = 1; b < kAllEvents; b <<= 1U) {
      if ((read_by[v] & b) == 0U) { continue; }
      bool changes = false;
      for (unsigned bits = 0; bits < kAllEvents; ++bits) {
        changes = changes || next_phase(phase_value(v), events_of(bits)) != next_phase(phase_value(v), events_of(bits ^ b));
      }
      INFO("phase " << v << ": event 0x" << std::hex << b << " is read but never matters");
      CHECK(changes);
    }
  }
}

TEST_CASE("phase exhaustive: entered_phase over every Phase byte value and both refusals") {
  for (int v = 0; v < 256; ++v) {
    const Phase to = phase_value(v);
    INFO("phase value " << v);
    CHECK(entered_phase(to, true) == Phase::kFault);
    const Phase kept = entered_phase(to, false);
    CHECK(std::memcmp(&kept, &to, sizeof to) == 0);  // not refused: exactly the phase asked for
  }
}

TEST_CASE("phase exhaustive: phase_name over every Phase byte value") {
  const char* const names[kPhaseCount] = {"fault", "homing", "rollout", "record", "update"};
  for (int v = 0; v < 256; ++v) {
    INFO("phase value " << v);
    const char* name = phase_name(phase_value(v));
    REQUIRE(name != nullptr);
    CHECK(std::string(name) == (declared(v) ? names[v] : "unknown"));
  }
}
