// iwpgpe/control/phase.hpp — the tick controller's phases and its
// transition, in two pure steps kept apart so that they can be tested on
// their own: next_phase() (phase, events) → phase, then entered_phase(),
// which turns a refused entry into kFault.
//
//   kFault ──rearm──► kHoming ──homed, nothing pending──► kRollout
//     ▲               ▲ │ ▲ │                                  │
//     │               │ │ │ └──────────── rollout_done ────────┘
//     │   update_done │ │ │
//     │               │ │ └──── not update_due ────┐
//     │               │ └──homed, a finished ──► kRecord
//     │               │ ▼   rollout pending        │
//     │              kUpdate ◄──── update_due ─────┘
//     ├┄┄┄┄┄┄┄┄┄┄┄┄┄┄ entry refused ┄┄┄┄  (kRollout's entry: the learner drew no θ)
//     └── fault (from any other phase)
//
//   from      event (the first that holds wins)   to
//   kFault    rearm ∧ ¬fault                      kHoming
//   other     fault                               kFault
//   kHoming   update_due                          kUpdate  (an update a fault made us miss)
//   kHoming   homed ∧ rollout_done                kRecord  (the rollout before this homing)
//   kHoming   homed                               kRollout, or kFault if its entry is refused
//   kRollout  rollout_done                        kHoming
//   kRecord   update_due / otherwise              kUpdate / kHoming
//   kUpdate   update_done / otherwise             kHoming / kUpdate
//
// A rollout is recorded only after the homing that follows it: the arm must
// come back to the start posture and pass the settle check, with no fault
// (input guard, tracking monitor, settle timeout) on the way, before its
// return goes to the learner (a fault of the input guard there keeps the
// rollout pending for the homing after the re-arm: tick_controller.hpp).
// A fault that outlasts the rollout — a frozen
// reading or a locked joint the homing has to move, a limp or starved drive
// that cannot bring the arm home — then discards it instead of recording a
// return the healthy robot would not give. Every rollout still starts from a
// homing of its own (after kRecord the arm is already home, so that one is
// the shortest path: homing_min_duration_s plus the settle ticks), so what
// precedes a rollout is the same whether it follows a record, an update or a
// fault.
//
// kFault is latched: it is left only on `rearm` (a rising edge of the
// external enable, seen on valid input) in a tick without any fault
// condition. A due update runs before the next rollout whatever led there:
// from kRecord after the N-th record, and from kHoming when the update was
// missed (a fault on the tick after the N-th record, then a recovery), so no
// sequence of enable/fault events can keep learning from progressing: after
// any recovery, the first homing tick with an update due enters kUpdate.
// The update runs one bounded slice per kUpdate tick (TickController), the
// plant held; update_done is the end of its last slice. An update a fault
// interrupts is still due: it goes on from the homing after the re-arm.
#pragma once

#include <cstdint>

// Every switch on an enum below names each enumerator (-Wswitch-enum), also
// those whose `default:` shares a case so that no edge is left that no
// value can take (the coverage check counts every branch).
#pragma GCC diagnostic push
#pragma GCC diagnostic error "-Wswitch-enum"

namespace iwpgpe::control {

enum class Phase : std::uint8_t {
  kFault = 0,  ///< holding posture or zero torque; waits for a rising edge of enable
  kHoming,     ///< smooth trajectory back to the start posture, then the settle check
  kRollout,    ///< T ticks of the policy under test
  kRecord,     ///< one tick after the homing that confirmed the arm: the rollout's return goes into the learner
  kUpdate,     ///< the learner's update, one bounded slice per tick (TickController's cost notes)
};

/// Number of Phase values (the C ABI mirrors every one; arrays indexed by
/// Phase are sized by it). The values run 0 .. kPhaseCount − 1, kUpdate last.
constexpr int kPhaseCount = 5;
static_assert(static_cast<int>(Phase::kFault) == 0 && static_cast<int>(Phase::kUpdate) + 1 == kPhaseCount,
              "kPhaseCount: one past the last Phase value, kUpdate (a phase added after it moves this check to it)");

/// What happened, as the controller saw it at the start of a tick.
struct PhaseEvents {
  bool fault = false;         ///< any fault condition (bad/stale input, e-stop, watchdog, settle timeout)
  bool rearm = false;         ///< enable went from off to on (on valid input)
  bool homed = false;         ///< the homing trajectory ended and the settle check passed
  bool rollout_done = false;  ///< a rollout has run all T ticks and is not recorded (nor discarded) yet
  bool update_due = false;    ///< the learner holds N new rollouts
  bool update_done = false;   ///< no slice of an update remains (its last ran on an earlier tick)
};

/// The transition function. Pure, cannot fail, O(1).
constexpr Phase next_phase(Phase phase, const PhaseEvents& e) noexcept {
  if (e.fault) { return Phase::kFault; }  // from any phase, kFault's own included
  switch (phase) {
    case Phase::kFault:
    default:  // a value outside Phase stays in kFault (fail safe), re-armed or not
      return (e.rearm && phase == Phase::kFault) ? Phase::kHoming : Phase::kFault;
    case Phase::kHoming:
      if (e.update_due) { return Phase::kUpdate; }  // an update missed by a fault runs first
      if (!e.homed) { return Phase::kHoming; }
      return e.rollout_done ? Phase::kRecord : Phase::kRollout;
    case Phase::kRollout: return e.rollout_done ? Phase::kHoming : Phase::kRollout;
    case Phase::kRecord: return e.update_due ? Phase::kUpdate : Phase::kHoming;
    case Phase::kUpdate: return e.update_done ? Phase::kHoming : Phase::kUpdate;
  }
}

/// The second step: the phase after trying to enter `to`. An entry can be
/// refused (today only kRollout's, when the learner refuses to draw θ); a
/// refused entry lands in kFault, with the refusal as the fault reason.
/// Pure, cannot fail, O(1).
constexpr Phase entered_phase(Phase to, bool entry_refused) noexcept {
  return entry_refused ? Phase::kFault : to;
}

/// Stable lower-case name ("fault", "homing", ...). Cannot fail. O(1).
constexpr const char* phase_name(Phase p) noexcept {
  switch (p) {
    case Phase::kFault: return "fault";
    case Phase::kHoming: return "homing";
    case Phase::kRollout: return "rollout";
    case Phase::kRecord: return "record";
    case Phase::kUpdate: return "update";
  }
  return "unknown";
}

}  // namespace iwpgpe::control

#pragma GCC diagnostic pop
