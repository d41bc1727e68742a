// The pure phase transition function, on its own.
#include <catch2/catch.hpp>

#include "iwpgpe/control/phase.hpp"

using iwpgpe::control::next_phase;
using iwpgpe::control::Phase;
using iwpgpe::control::PhaseEvents;

namespace {
PhaseEvents ev() { return PhaseEvents{}; }
}  // namespace

TEST_CASE("fault is latched until rearm without a fault") {
  PhaseEvents e = ev();
  CHECK(next_phase(Phase::kFault, e) == Phase::kFault);
  e.homed = e.rollout_done = e.update_due = e.update_done = true;
  CHECK(next_phase(Phase::kFault, e) == Phase::kFault);  // only rearm leaves it
  e.rearm = true;
  CHECK(next_phase(Phase::kFault, e) == Phase::kHoming);
  e.fault = true;
  CHECK(next_phase(Phase::kFault, e) == Phase::kFault);  // rearm during a fault is ignored
}

TEST_CASE("any fault wins in every phase") {
  PhaseEvents e = ev();
  e.fault = true;
  e.homed = e.rollout_done = e.update_due = e.update_done = e.rearm = true;
  for (Phase p : {Phase::kHoming, Phase::kRollout, Phase::kRecord, Phase::kUpdate}) {
    CHECK(next_phase(p, e) == Phase::kFault);
  }
}

TEST_CASE("nominal cycle homing → rollout → record → (update) → homing") {
  PhaseEvents e = ev();
  CHECK(next_phase(Phase::kHoming, e) == Phase::kHoming);
  e.homed = true;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kRollout);
  e = ev();
  CHECK(next_phase(Phase::kRollout, e) == Phase::kRollout);
  e.rollout_done = true;
  CHECK(next_phase(Phase::kRollout, e) == Phase::kRecord);
  e = ev();
  CHECK(next_phase(Phase::kRecord, e) == Phase::kHoming);
  e.update_due = true;
  CHECK(next_phase(Phase::kRecord, e) == Phase::kUpdate);
  e = ev();
  CHECK(next_phase(Phase::kUpdate, e) == Phase::kUpdate);
  e.update_done = true;
  CHECK(next_phase(Phase::kUpdate, e) == Phase::kHoming);
}

TEST_CASE("events irrelevant to a phase do not move it") {
  PhaseEvents e = ev();
  e.rearm = true;
  e.update_due = true;
  e.update_done = true;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kHoming);
  CHECK(next_phase(Phase::kRollout, e) == Phase::kRollout);
  e = ev();
  e.homed = true;
  CHECK(next_phase(Phase::kRollout, e) == Phase::kRollout);
  CHECK(next_phase(static_cast<Phase>(200), e) == Phase::kFault);
}

static_assert(next_phase(Phase::kFault, PhaseEvents{false, true, false, false, false, false}) == Phase::kHoming,
              "usable at compile time");
