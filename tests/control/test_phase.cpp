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

TEST_CASE("nominal cycle homing → rollout → homing → record → homing …, and → update when due") {
  PhaseEvents e = ev();
  CHECK(next_phase(Phase::kHoming, e) == Phase::kHoming);
  e.homed = true;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kRollout);
  e = ev();
  CHECK(next_phase(Phase::kRollout, e) == Phase::kRollout);
  e.rollout_done = true;
  CHECK(next_phase(Phase::kRollout, e) == Phase::kHoming);  // home first: the record waits for the arm
  CHECK(next_phase(Phase::kHoming, e) == Phase::kHoming);   // not homed yet
  e.homed = true;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kRecord);   // homed with a rollout pending
  e = ev();
  CHECK(next_phase(Phase::kRecord, e) == Phase::kHoming);  // the next rollout starts from a homing of its own
  e.update_due = true;
  CHECK(next_phase(Phase::kRecord, e) == Phase::kUpdate);
  e = ev();
  CHECK(next_phase(Phase::kUpdate, e) == Phase::kUpdate);
  e.update_done = true;
  CHECK(next_phase(Phase::kUpdate, e) == Phase::kHoming);
}

TEST_CASE("a fault in the homing after a rollout wins over its record") {
  // Whether the rollout is then discarded or kept for the homing after the
  // re-arm is the controller's (tick_controller.hpp; test_fault_injection.cpp).
  PhaseEvents e = ev();
  e.rollout_done = true;
  e.homed = true;
  e.fault = true;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kFault);
}

TEST_CASE("events irrelevant to a phase do not move it") {
  PhaseEvents e = ev();
  e.rearm = true;
  e.update_due = true;
  e.update_done = true;
  CHECK(next_phase(Phase::kRollout, e) == Phase::kRollout);
  e.update_due = false;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kHoming);
  e = ev();
  e.homed = true;
  CHECK(next_phase(Phase::kRollout, e) == Phase::kRollout);
  CHECK(next_phase(static_cast<Phase>(200), e) == Phase::kFault);
}

TEST_CASE("a due update runs from homing, before any rollout") {
  // A fault on the tick after the N-th record skips kUpdate; after the
  // recovery, homing must not go to kRollout (the learner would refuse to
  // draw with kUpdateDue, fault, and learning would stop for good).
  PhaseEvents e = ev();
  e.update_due = true;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kUpdate);
  e.homed = true;
  CHECK(next_phase(Phase::kHoming, e) == Phase::kUpdate);  // the update wins over homed
  e = ev();
  e.update_done = true;
  CHECK(next_phase(Phase::kUpdate, e) == Phase::kHoming);
}

TEST_CASE("the entry-refusal step lands in kFault") {
  for (Phase p : {Phase::kFault, Phase::kHoming, Phase::kRollout, Phase::kRecord, Phase::kUpdate}) {
    CHECK(iwpgpe::control::entered_phase(p, false) == p);
    CHECK(iwpgpe::control::entered_phase(p, true) == Phase::kFault);
  }
}

TEST_CASE("no event sequence livelocks the phase machine (property)") {
  // Exhaustive over every phase and every one of the 64 event combinations:
  // from any phase, once faults stop and one rearm is seen, a bounded number
  // of ticks with the natural events (homed, rollout_done, update_done) and
  // update_due as the learner would set it reaches kUpdate when due, and
  // kRollout otherwise.
  const Phase phases[] = {Phase::kFault, Phase::kHoming, Phase::kRollout, Phase::kRecord, Phase::kUpdate};
  for (Phase start : phases) {
    for (unsigned bits = 0; bits < 64U; ++bits) {
      PhaseEvents first{(bits & 1U) != 0, (bits & 2U) != 0, (bits & 4U) != 0,
                        (bits & 8U) != 0, (bits & 16U) != 0, (bits & 32U) != 0};
      Phase p = next_phase(start, first);
      bool due = first.update_due;
      bool updated = false;
      bool rolled_out = false;
      // rollout_done as the controller sets it: a rollout that ran (here in
      // one tick) stays done until it is recorded or a fault discards it.
      bool pending = first.rollout_done && (start == Phase::kRollout || start == Phase::kHoming) && p != Phase::kFault;
      for (int t = 0; t < 12; ++t) {
        PhaseEvents e = ev();
        e.rearm = t == 0;  // the operator re-arms once
        e.homed = true;
        e.rollout_done = pending || p == Phase::kRollout;
        e.update_done = true;
        e.update_due = due;
        const Phase q = next_phase(p, e);
        if (p == Phase::kRollout) { pending = true; }
        if (q == Phase::kRecord || q == Phase::kFault) { pending = false; }
        if (q == Phase::kRollout) {
          CHECK_FALSE(due);  // never a rollout while an update is due
          rolled_out = true;
        }
        if (q == Phase::kUpdate) {
          updated = true;
          due = false;
        }
        p = q;
      }
      CHECK(rolled_out);
      if (first.update_due) { CHECK(updated); }
    }
  }
}

static_assert(next_phase(Phase::kFault, PhaseEvents{false, true, false, false, false, false}) == Phase::kHoming,
              "usable at compile time");
