// iwpgpe/control/phase.hpp — the tick controller's phases and the pure
// transition function (phase, events) → phase, kept apart so that it can be
// tested on its own.
//
//            ┌──────── fault (any phase) ─────────┐
//            ▼                                    │
//   kFault ──rearm──► kHoming ──homed──► kRollout ──rollout_done──► kRecord
//                        ▲                                            │
//                        ├───────────── not update_due ───────────────┤
//                        └── update_done ── kUpdate ◄── update_due ───┘
//
// kFault is latched: it is left only on `rearm` (a rising edge of the
// external enable) in a tick without any fault condition.
#pragma once

#include <cstdint>

namespace iwpgpe::control {

enum class Phase : std::uint8_t {
  kFault = 0,  ///< holding posture or zero torque; waits for a rising edge of enable
  kHoming,     ///< smooth trajectory back to the start posture, then the settle check
  kRollout,    ///< T ticks of the policy under test
  kRecord,     ///< one tick: the finished rollout's return goes into the learner
  kUpdate,     ///< the learner's update (one tick, see TickController's cost notes)
};

/// What happened, as the controller saw it at the start of a tick.
struct PhaseEvents {
  bool fault = false;         ///< any fault condition (bad/stale input, e-stop, watchdog, settle timeout)
  bool rearm = false;         ///< enable went from off to on
  bool homed = false;         ///< the homing trajectory ended and the settle check passed
  bool rollout_done = false;  ///< the T-th rollout tick has been executed
  bool update_due = false;    ///< the learner holds N new rollouts
  bool update_done = false;   ///< the update finished (always true one tick after kUpdate starts)
};

/// The transition function. Pure, cannot fail, O(1).
constexpr Phase next_phase(Phase phase, const PhaseEvents& e) noexcept {
  if (phase == Phase::kFault) { return (e.rearm && !e.fault) ? Phase::kHoming : Phase::kFault; }
  if (e.fault) { return Phase::kFault; }
  switch (phase) {
    case Phase::kHoming: return e.homed ? Phase::kRollout : Phase::kHoming;
    case Phase::kRollout: return e.rollout_done ? Phase::kRecord : Phase::kRollout;
    case Phase::kRecord: return e.update_due ? Phase::kUpdate : Phase::kHoming;
    case Phase::kUpdate: return e.update_done ? Phase::kHoming : Phase::kUpdate;
    case Phase::kFault: break;
  }
  return Phase::kFault;  // unknown value: fail safe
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
