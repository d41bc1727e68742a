// iwpgpe/schema.hpp — what the C++ code makes of an option row of
// iwpgpe/pgpe_schema.h or iwpgpe/control/controller_schema.h: the member's
// type and default, its range check, its checkpoint bytes. Used inside the
// structs and functions that expand a table (the kind and range tokens of a
// row select a macro or an overload here). Header-only; no memory, no
// failure: a range check returns false. Cost O(1) per field (O(J) for a
// per-joint field).
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "iwpgpe/learner_options.hpp"

// ---- member type and default, by kind (read in the struct's scope: Scalar,
// JointVector) --------------------------------------------------------------
#define IWPGPE_SCHEMA_TYPE_REAL Scalar
#define IWPGPE_SCHEMA_TYPE_U32 std::uint32_t
#define IWPGPE_SCHEMA_TYPE_BOOL bool
#define IWPGPE_SCHEMA_TYPE_JOINTS JointVector
#define IWPGPE_SCHEMA_TYPE_ESTIMATOR ::iwpgpe::Estimator
#define IWPGPE_SCHEMA_TYPE_WEIGHTING ::iwpgpe::Weighting
#define IWPGPE_SCHEMA_TYPE_BASELINE ::iwpgpe::Baseline
#define IWPGPE_SCHEMA_TYPE_STEP_RULE ::iwpgpe::StepRule
#define IWPGPE_SCHEMA_TYPE_WINDOW ::iwpgpe::ReuseWindow
#define IWPGPE_SCHEMA_TYPE_FAULT_MODE ::iwpgpe::control::FaultMode

#define IWPGPE_SCHEMA_DEFAULT_REAL(d) static_cast<Scalar>(d)
#define IWPGPE_SCHEMA_DEFAULT_U32(d) static_cast<std::uint32_t>(d)
#define IWPGPE_SCHEMA_DEFAULT_BOOL(d) ((d) != 0)
#define IWPGPE_SCHEMA_DEFAULT_JOINTS(d) JointVector::Constant(static_cast<Scalar>(d))
#define IWPGPE_SCHEMA_DEFAULT_ESTIMATOR(d) ::iwpgpe::Estimator::d
#define IWPGPE_SCHEMA_DEFAULT_WEIGHTING(d) ::iwpgpe::Weighting::d
#define IWPGPE_SCHEMA_DEFAULT_BASELINE(d) ::iwpgpe::Baseline::d
#define IWPGPE_SCHEMA_DEFAULT_STEP_RULE(d) ::iwpgpe::StepRule::d
#define IWPGPE_SCHEMA_DEFAULT_WINDOW(d) ::iwpgpe::ReuseWindow::d
#define IWPGPE_SCHEMA_DEFAULT_FAULT_MODE(d) ::iwpgpe::control::FaultMode::d

/// One member with its default: expand a table with it inside the struct.
#define IWPGPE_SCHEMA_MEMBER(name, kind, def, range, lo, hi, slot, flag, flag_off, scope, help) \
  IWPGPE_SCHEMA_TYPE_##kind name = IWPGPE_SCHEMA_DEFAULT_##kind(def);

/// `if` the field of `cfg` is outside its row's range, `return fail;`.
#define IWPGPE_SCHEMA_CHECK(cfg, fail, name, kind, def, range, lo, hi, slot, flag, flag_off, scope, help) \
  if (!::iwpgpe::schema::in_range(::iwpgpe::schema::Range::k##range, (cfg).name, lo, hi)) { return fail; }

namespace iwpgpe {

/// Whether `e` is one of the declared enumerators (a value read from a byte
/// or an int may not be). O(1).
constexpr bool declared(Estimator e) noexcept { return e == Estimator::kOnPolicy || e == Estimator::kImportanceWeighted; }
constexpr bool declared(Weighting w) noexcept {
  return w == Weighting::kPlain || w == Weighting::kSelfNormalized || w == Weighting::kTruncated ||
         w == Weighting::kBalanceHeuristic;
}
constexpr bool declared(Baseline b) noexcept { return b == Baseline::kOptimal || b == Baseline::kZero || b == Baseline::kMean; }
constexpr bool declared(StepRule r) noexcept {
  return r == StepRule::kFixed || r == StepRule::kNormalized || r == StepRule::kNatural || r == StepRule::kClipUp;
}
constexpr bool declared(ReuseWindow w) noexcept { return w == ReuseWindow::kFixed || w == ReuseWindow::kAdaptiveEss; }

namespace schema {

/// The range column of a row.
enum class Range : std::uint8_t {
  kCLOSED,   ///< [lo, hi]
  kLO_OPEN,  ///< (lo, hi]
  kENUM,     ///< a declared enumerator (always true for bool)
  kHAND,     ///< checked by hand in validate(); lo, hi are a command line's bounds
  kANY,      ///< every value
};

/// A number or enumerator inside its row's range (false for NaN). O(1).
template <class T, class L, class H, std::enable_if_t<std::is_arithmetic_v<T> || std::is_enum_v<T>, int> = 0>
constexpr bool in_range(Range r, T x, L lo, H hi) noexcept {
  if constexpr (std::is_enum_v<T>) {
    return r != Range::kENUM || declared(x);
  } else if constexpr (std::is_same_v<T, bool>) {
    return true;
  } else {
    const T l = static_cast<T>(lo);
    const T h = static_cast<T>(hi);
    switch (r) {
      case Range::kCLOSED: return x >= l && x <= h;
      case Range::kLO_OPEN: return x > l && x <= h;
      case Range::kENUM:
      case Range::kHAND:
      case Range::kANY: break;
    }
    return true;
  }
}

/// A per-joint vector (an Eigen column): every coefficient inside. O(J).
template <class V, class L, class H, std::enable_if_t<!std::is_arithmetic_v<V> && !std::is_enum_v<V>, int> = 0>
constexpr bool in_range(Range r, const V& v, L lo, H hi) noexcept {
  for (decltype(v.size()) i = 0; i < v.size(); ++i) {
    if (!in_range(r, v[i], lo, hi)) { return false; }
  }
  return true;
}

/// Whether `slots` holds each of 0 .. n−1 once (a table's checkpoint column).
template <std::size_t N>
constexpr bool is_permutation(const std::size_t (&slots)[N]) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    if (slots[i] >= N) { return false; }
    for (std::size_t j = i + 1; j < N; ++j) {
      if (slots[i] == slots[j]) { return false; }
    }
  }
  return true;
}

}  // namespace schema
}  // namespace iwpgpe
