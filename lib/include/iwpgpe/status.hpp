// iwpgpe/status.hpp — the one error vocabulary of the library.
//
// Nothing in iwpgpe throws, allocates or returns a silent NaN: every
// operation that can fail returns a Status, and every learner / controller
// keeps a StatusCounters so that failures are visible after the fact.
// Counters only go up (they saturate at UINT32_MAX, they never wrap).
#pragma once

#include <cstddef>
#include <cstdint>

namespace iwpgpe {

/// Result of an operation. kOk is zero; everything else is a failure that
/// left the object it was called on in its previous, valid state (unless a
/// function's comment says otherwise).
enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidConfig,      ///< a configuration value is out of its documented range
  kNonFiniteInput,     ///< a NaN or Inf reached an input (return, theta, state, command)
  kOutOfRange,         ///< a finite input outside its documented range
  kNoPendingRollout,   ///< record/discard without a drawn, unrecorded theta
  kRolloutInProgress,  ///< draw while a drawn theta awaits record/discard
  kUpdateDue,          ///< N new rollouts are in: call update() before drawing again
  kNotReady,           ///< update() before N new rollouts were recorded
  kDegenerateUpdate,   ///< weights all underflowed or the gradient is zero: rho unchanged
  kNonFiniteUpdate,    ///< the computed step was not finite: rho unchanged
  kUnsupported,        ///< option not available in this compile-time configuration
  kStaleInput,         ///< sensor sequence number / timestamp did not advance, or a reading stood still while commanded to move
  kDisabled,           ///< the external enable is off (e-stop)
  kWatchdog,           ///< the control loop missed its deadline
  kMalformedFrame,     ///< a bus frame had the wrong id, length or content
  kCorruptData,        ///< stored data failed its magic number, checksum or consistency checks
  kVersionMismatch,    ///< stored data is of another format version
  kShapeMismatch,      ///< stored data is of another learner kind, scalar, dimension or capacity
  kTruncated,          ///< fewer bytes than the format needs, or an output buffer too small
  kStorageError,       ///< the storage backend failed (I/O error, erase/program failure)
  kNoData,             ///< the storage holds no complete record yet
  kDriveMismatch,      ///< a drive's measured torque disagreed with the command (tracking monitor)
  kCount_              ///< number of codes; not a status
};

constexpr std::size_t kStatusCount = static_cast<std::size_t>(Status::kCount_);

/// Short, stable, human-readable name of a status ("ok", "non_finite_input", ...).
/// Cannot fail (unknown values give "unknown"). O(1), no memory.
constexpr const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidConfig: return "invalid_config";
    case Status::kNonFiniteInput: return "non_finite_input";
    case Status::kOutOfRange: return "out_of_range";
    case Status::kNoPendingRollout: return "no_pending_rollout";
    case Status::kRolloutInProgress: return "rollout_in_progress";
    case Status::kUpdateDue: return "update_due";
    case Status::kNotReady: return "not_ready";
    case Status::kDegenerateUpdate: return "degenerate_update";
    case Status::kNonFiniteUpdate: return "non_finite_update";
    case Status::kUnsupported: return "unsupported";
    case Status::kStaleInput: return "stale_input";
    case Status::kDisabled: return "disabled";
    case Status::kWatchdog: return "watchdog";
    case Status::kMalformedFrame: return "malformed_frame";
    case Status::kCorruptData: return "corrupt_data";
    case Status::kVersionMismatch: return "version_mismatch";
    case Status::kShapeMismatch: return "shape_mismatch";
    case Status::kTruncated: return "truncated";
    case Status::kStorageError: return "storage_error";
    case Status::kNoData: return "no_data";
    case Status::kDriveMismatch: return "drive_mismatch";
    case Status::kCount_: break;
  }
  return "unknown";
}

/// One saturating counter per Status value. Only goes up.
/// Memory: 4 bytes per status code (kStatusCount * 4 bytes in all).
class StatusCounters {
 public:
  /// Counts `s` (kOk is counted too, so "calls" = sum of all). Returns `s`
  /// so that `return counters_.note(Status::kX);` reads naturally.
  /// Cannot fail; saturates at UINT32_MAX. O(1).
  constexpr Status note(Status s) noexcept {
    const auto i = static_cast<std::size_t>(s);
    if (i < kStatusCount && counts_[i] != UINT32_MAX) { ++counts_[i]; }
    return s;
  }
  /// How many times `s` was noted. Cannot fail. O(1).
  constexpr std::uint32_t count(Status s) const noexcept {
    const auto i = static_cast<std::size_t>(s);
    return i < kStatusCount ? counts_[i] : 0U;
  }
  /// The counts as stored by a checkpoint: restoring them is the one way a
  /// counter can change other than by note() (a learner loaded from a
  /// checkpoint takes the history it was saved with). Cannot fail. O(1).
  constexpr void restore(std::size_t i, std::uint32_t count) noexcept {
    if (i < kStatusCount) { counts_[i] = count; }
  }
  /// Sum over every failure code (everything but kOk), saturating. O(kStatusCount).
  constexpr std::uint32_t failures() const noexcept {
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i < kStatusCount; ++i) { sum += counts_[i]; }
    return sum > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(sum);
  }

 private:
  std::uint32_t counts_[kStatusCount] = {};
};

}  // namespace iwpgpe
