/* iwpgpe/control/controller_schema.h — the tick controller's options, one
 * row each: the single place a ControllerConfig field is written down. C99
 * and C++, plain preprocessor data (no code, no includes):
 * iwpgpe/control/controller_config.hpp makes the C++ struct, its defaults and
 * validate()'s per-field ranges of it, iwpgpe_c/iwpgpe.h the controller
 * fields of iwpgpe_config, lib/src/c/c_abi.cpp the translation both ways,
 * and the tests their field lists.
 *
 * X(name, kind, default, range, lo, hi, slot, flag, flag_off, scope, help):
 * the columns of iwpgpe/pgpe_schema.h. kind: REAL, U32, BOOL, JOINTS (one
 * Scalar per joint: ControllerConfig::JointVector, iwpgpe_real[IWPGPE_JOINTS]
 * in C; the default is every joint's) or FAULT_MODE. Ranges are read in
 * ControllerConfig's scope (kMaxTorque_Nm ...), ANY means unchecked, and a
 * JOINTS range holds for every joint. slot, flag, flag_off and scope are
 * unused (0, ALL): the controller is not in the learner's checkpoint and no
 * program sets its fields from a command line. validate() adds by hand:
 * position_min < position_max, the start posture inside them, the longest
 * homing path within kMaxHomingTicks, period_s < watchdog_timeout_s.
 *
 * The tracking monitor's defaults (tracking_monitor.hpp) are set above what
 * fault-free learning on the sim arm reaches, in every phase but kFault
 * (tests/control/fault_loop.hpp: host-sim's limits, these defaults, the
 * default IW-PGPE learner): tracking_error_max_rad 1 rad and
 * tracking_error_ticks 100 leave a margin above the largest lag and above
 * its longest run near that lag; velocity_consistency_rad 1e-3 and
 * drive_torque_tolerance_Nm 0.5 lie above the largest disagreements seen
 * with the sim's torque sensors. The lag of a healthy joint grows with the
 * speed limit and shrinks with the torque limits: re-measure for other
 * limits and gains. Measured: see README.md, 'Never losing the experience: checkpoints, storage, resume' (the fault-injection item),
 * with the control_faults "[.measure]" command.
 * stuck_reading_motion_rad 0.05 rad is 500 steps of the CB-i bus's 1e-4 rad
 * position resolution (10 ticks at 4.8 rad/s, 100 at 0.5 rad/s);
 * velocity_consistency_rad 1e-3 rad is 10 of them (the bus's 1e-3 rad/s
 * velocity steps add < 1e-5 rad in a second); a drive whose velocity reading
 * lags its position by delta adds up to delta |d psi_dot| (2 ms x 5 rad/s =
 * 0.01 rad): measure the robot's and raise this above it.
 *
 * Rows are in iwpgpe_config's order (the C ABI's, by the ABI version that
 * appended them). A new option is a row at the end of
 * IWPGPE_CONTROLLER_TABLE_LATER; the ABI version follows by itself
 * (IWPGPE_ABI_VERSION_BASE adds IWPGPE_CONTROLLER_LATER_ROWS). Cost: none
 * (a macro). */
#ifndef IWPGPE_CONTROL_CONTROLLER_SCHEMA_H
#define IWPGPE_CONTROL_CONTROLLER_SCHEMA_H

/* The controller fields of iwpgpe_config up to ABI 3, in four blocks: the
 * limits, the start posture, the trial, the rest (C order). */
#define IWPGPE_CONTROLLER_TABLE_ABI3_LIMITS(X)                                                                 \
  X(kp_Nm_rad, JOINTS, 300, CLOSED, 0, kMaxStiffness_Nm_rad, 0, 0, 0, ALL, "K_P of the PD tracking law")       \
  X(kd_Nm_s_rad, JOINTS, 30, CLOSED, 0, kMaxDamping_Nm_s_rad, 0, 0, 0, ALL, "K_D of the PD tracking law")      \
  X(position_min_rad, JOINTS, -1, CLOSED, -kMaxAbsPosition_rad, kMaxAbsPosition_rad, 0, 0, 0, ALL,             \
    "lower limit of the desired position, < position_max_rad")                                                 \
  X(position_max_rad, JOINTS, 1, CLOSED, -kMaxAbsPosition_rad, kMaxAbsPosition_rad, 0, 0, 0, ALL,              \
    "upper limit of the desired position")                                                                     \
  X(velocity_max_rad_s, JOINTS, 5, LO_OPEN, 0, kMaxVelocity_rad_s, 0, 0, 0, ALL,                               \
    "bound on |desired velocity|")                                                                             \
  X(torque_max_Nm, JOINTS, 50, LO_OPEN, 0, kMaxTorque_Nm, 0, 0, 0, ALL, "bound on |torque|")
#define IWPGPE_CONTROLLER_TABLE_ABI3_START(X)                                                                  \
  X(start_posture_rad, JOINTS, 0, HAND, -kMaxAbsPosition_rad, kMaxAbsPosition_rad, 0, 0, 0, ALL,               \
    "target of homing, within the position limits")
#define IWPGPE_CONTROLLER_TABLE_ABI3_TRIAL(X)                                                                  \
  X(rollout_ticks, U32, 1000, CLOSED, 1, kMaxRolloutTicks, 0, 0, 0, ALL, "T: ticks per trial (1 s at 1 kHz)")  \
  X(period_s, REAL, 0.001, CLOSED, kMinPeriod_s, kMaxPeriod_s, 0, 0, 0, ALL,                                   \
    "control period; integrates the desired position")                                                         \
  X(discount, REAL, 0.999, LO_OPEN, 0, 1, 0, 0, 0, ALL, "gamma of the trial's return")
#define IWPGPE_CONTROLLER_TABLE_ABI3_REST(X)                                                                   \
  X(homing_min_duration_s, REAL, 0.3, LO_OPEN, 0, kMaxDuration_s, 0, 0, 0, ALL,                                \
    "shortest min-jerk homing path")                                                                           \
  X(homing_max_speed_rad_s, REAL, 2, CLOSED, kMinHomingSpeed_rad_s, kMaxVelocity_rad_s, 0, 0, 0, ALL,          \
    "peak speed of the homing path; the widest path must fit kMaxHomingTicks periods")                         \
  X(settle_position_rad, REAL, 0.1, LO_OPEN, 0, 2 * kMaxAbsPosition_rad, 0, 0, 0, ALL,                         \
    "|psi - psi_start| to count as settled")                                                                   \
  X(settle_velocity_rad_s, REAL, 0.05, LO_OPEN, 0, kMaxVelocity_rad_s, 0, 0, 0, ALL,                           \
    "|psi_dot| to count as settled")                                                                           \
  X(settle_ticks, U32, 20, CLOSED, 1, 0xFFFFFFFFu, 0, 0, 0, ALL, "consecutive settled ticks")                  \
  X(settle_timeout_ticks, U32, 5000, ANY, 0, 0xFFFFFFFFu, 0, 0, 0, ALL,                                        \
    "ticks to settle after the path ends, 0 = forever; exceeded: fault kOutOfRange")                           \
  X(check_sequence, BOOL, 1, ANY, 0, 0, 0, 0, 0, ALL,                                                          \
    "stale if the sequence does not advance; watchdog if it jumps by > 1 + max_missed_ticks")                  \
  X(check_timestamp, BOOL, 1, ANY, 0, 0, 0, 0, 0, ALL,                                                         \
    "stale if the timestamp does not advance; watchdog if it jumps by > watchdog_timeout_s")                   \
  X(max_missed_ticks, U32, 0, CLOSED, 0, kMaxMissedTicks, 0, 0, 0, ALL, "ticks the sequence may skip")         \
  X(watchdog_timeout_s, REAL, 0.0025, HAND, kMinPeriod_s, kMaxDuration_s, 0, 0, 0, ALL,                        \
    "largest timestamp step, (period_s, kMaxDuration_s]")                                                      \
  X(reading_margin_rad, REAL, 0.5, CLOSED, 0, kMaxAbsPosition_rad, 0, 0, 0, ALL,                               \
    "a position reading beyond the limits by more: fault kOutOfRange")                                         \
  X(reading_velocity_max_rad_s, REAL, 100, LO_OPEN, 0, kMaxVelocity_rad_s, 0, 0, 0, ALL,                       \
    "a velocity reading faster: fault kOutOfRange")                                                            \
  X(fault_mode, FAULT_MODE, kHoldPosture, ENUM, 0, 0, 0, 0, 0, ALL, "what the output does in kFault")

#define IWPGPE_CONTROLLER_TABLE_ABI3(X)                                                                 \
  IWPGPE_CONTROLLER_TABLE_ABI3_LIMITS(X) IWPGPE_CONTROLLER_TABLE_ABI3_START(X) IWPGPE_CONTROLLER_TABLE_ABI3_TRIAL(X) \
  IWPGPE_CONTROLLER_TABLE_ABI3_REST(X)

/* Appended in ABI 4: the tracking monitor (tracking_monitor.hpp), every phase but kFault. */
#define IWPGPE_CONTROLLER_TABLE_ABI4(X)                                                                        \
  X(check_tracking, BOOL, 1, ANY, 0, 0, 0, 0, 0, ALL,                                                          \
    "fault kOutOfRange when |psi_des - psi| > tracking_error_max_rad on tracking_error_ticks ticks in a row")   \
  X(tracking_error_max_rad, REAL, 1, LO_OPEN, 0, 2 * kMaxAbsPosition_rad, 0, 0, 0, ALL,                        \
    "the tracking error a joint that follows stays below")                                                     \
  X(tracking_error_ticks, U32, 100, CLOSED, 1, kMaxRolloutTicks, 0, 0, 0, ALL, "0.1 s at 1 kHz")               \
  X(check_stuck_reading, BOOL, 1, ANY, 0, 0, 0, 0, 0, ALL,                                                     \
    "fault kStaleInput when a position reading inside the limits stood still while the command moved "         \
    "stuck_reading_motion_rad (a frozen sensor)")                                                              \
  X(stuck_reading_motion_rad, REAL, 0.05, LO_OPEN, 0, 2 * kMaxAbsPosition_rad, 0, 0, 0, ALL,                   \
    "commanded motion a moving reading must follow")

/* Appended in ABI 6: the second stuck-reading check and the drive-torque check. */
#define IWPGPE_CONTROLLER_TABLE_ABI6(X)                                                                        \
  X(velocity_consistency_rad, REAL, 1e-3, LO_OPEN, 0, 2 * kMaxAbsPosition_rad, 0, 0, 0, ALL,                   \
    "with check_stuck_reading, fault kStaleInput when |sum (d psi - mean psi_dot dt)| exceeds this, the sum "  \
    "leaky over TrackingMonitor::kConsistencyTicks, ticks on or beyond a limit left out")                      \
  X(check_drive_torque, BOOL, 1, ANY, 0, 0, 0, 0, 0, ALL,                                                      \
    "fault kDriveMismatch when a measured torque (torque_valid) differs from the last command by more than "   \
    "drive_torque_tolerance_Nm + drive_torque_tolerance_ratio |command| on drive_mismatch_ticks ticks in a row") \
  X(drive_torque_tolerance_Nm, REAL, 0.5, LO_OPEN, 0, kMaxTorque_Nm, 0, 0, 0, ALL, "absolute tolerance")      \
  X(drive_torque_tolerance_ratio, REAL, 0.1, CLOSED, 0, 1, 0, 0, 0, ALL, "tolerance per N m commanded")       \
  X(drive_mismatch_ticks, U32, 3, CLOSED, 1, kMaxRolloutTicks, 0, 0, 0, ALL, "ticks in a row")

/* The controller fields appended after ABI 6, oldest first: each row is one
 * ABI version (IWPGPE_CONTROLLER_LATER_ROWS), so adding one needs no
 * hand-written bump. iwpgpe_config puts them after the learner's later rows,
 * so a learner row added after a controller row moves it: that layout has a
 * new ABI version all the same. Empty in ABI 6; never remove or reorder a
 * row here. */
#define IWPGPE_CONTROLLER_TABLE_LATER(X)

/* The row counter of iwpgpe/pgpe_schema.h, defined identically here so that
 * each schema stays a header without includes. */
/* NOLINTNEXTLINE(bugprone-macro-parentheses): a term of the sum `0u TABLE(...)`, not an expression */
#define IWPGPE_SCHEMA_COUNT_ROW_(...) +1u
/* The rows after ABI 6: what IWPGPE_ABI_VERSION_BASE adds to its base. */
#define IWPGPE_CONTROLLER_LATER_ROWS (0u IWPGPE_CONTROLLER_TABLE_LATER(IWPGPE_SCHEMA_COUNT_ROW_))

/* Every controller field, in iwpgpe_config's order. */
#define IWPGPE_CONTROLLER_TABLE(X)                                                                 \
  IWPGPE_CONTROLLER_TABLE_ABI3(X) IWPGPE_CONTROLLER_TABLE_ABI4(X) IWPGPE_CONTROLLER_TABLE_ABI6(X) \
  IWPGPE_CONTROLLER_TABLE_LATER(X)

/* Every controller field in ControllerConfig's member order, which predates
 * this table (the trial before the start posture), so that the struct's
 * layout, hence the code reading it (the firmware's instruction counts), is
 * unchanged. */
#define IWPGPE_CONTROLLER_TABLE_MEMBERS(X)                                                                     \
  IWPGPE_CONTROLLER_TABLE_ABI3_LIMITS(X) IWPGPE_CONTROLLER_TABLE_ABI3_TRIAL(X) IWPGPE_CONTROLLER_TABLE_ABI3_START(X) \
  IWPGPE_CONTROLLER_TABLE_ABI3_REST(X) IWPGPE_CONTROLLER_TABLE_ABI4(X) IWPGPE_CONTROLLER_TABLE_ABI6(X) \
  IWPGPE_CONTROLLER_TABLE_LATER(X)

#endif /* IWPGPE_CONTROL_CONTROLLER_SCHEMA_H */
