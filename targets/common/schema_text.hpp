// How the host programs spell the learner options of iwpgpe/pgpe_schema.h:
// the enum values as the C ABI's tables name them (iwpgpe_c/iwpgpe.h), then
// host-sim's older spellings, still accepted (the first spelling of a value
// is the one help texts list); a row's range as text. Shared by
// iwpgpe-host-sim's --help and options (targets/host-sim/options.cpp) and
// the Python module's Pgpe.options() (targets/python). Header-only; host
// code (std::string).
#pragma once

#include <cstdio>
#include <limits>
#include <string>

#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/schema.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace iwpgpe_targets {

/// The names the schema table's bounds use (IWPGPE_PGPE_TABLE's lo / hi:
/// Capacity, kStddevFloor, ...), read in the scope of a double learner of
/// capacity kCapacity and kGenerations generations: host-sim's flags and the
/// Python module's options derive from it, so both read one table with the
/// same bounds as that learner's validate().
template <std::size_t kCapacity, std::size_t kGenerations>
struct SchemaBounds {
  using L = iwpgpe::PgpeLearner<double, 1, kCapacity, kGenerations>;
  static constexpr double Capacity = static_cast<double>(kCapacity);
  static constexpr double kStddevFloor = L::kStddevFloor;
  static constexpr double kStddevCeiling = L::kStddevCeiling;
  static constexpr double kMaxLogStddevStep = L::kMaxLogStddevStep;
  static constexpr double kRealMax = L::kRealMax;
  static constexpr double kMaxInnerSteps = L::kMaxInnerSteps;
  static constexpr double kMaxBacktracks = L::kMaxBacktracks;
  static constexpr double kMaxStallUpdates = L::kMaxStallUpdates;
};

template <class E>
struct Choice {
  const char* text;
  E value;
};
#define IWPGPE_TARGETS_CHOICE_(c_name, c_value, cpp, text, doc) {text, E::cpp},
template <class E>
struct Choices;
template <>
struct Choices<iwpgpe::Weighting> {
  using E = iwpgpe::Weighting;
  static constexpr Choice<E> all[] = {IWPGPE_WEIGHTING_TABLE(IWPGPE_TARGETS_CHOICE_){"self-normalized", E::kSelfNormalized},
                                      {"balance", E::kBalanceHeuristic}};
};
template <>
struct Choices<iwpgpe::Baseline> {
  using E = iwpgpe::Baseline;
  static constexpr Choice<E> all[] = {IWPGPE_BASELINE_TABLE(IWPGPE_TARGETS_CHOICE_)};
};
template <>
struct Choices<iwpgpe::StepRule> {
  using E = iwpgpe::StepRule;
  static constexpr Choice<E> all[] = {IWPGPE_STEP_RULE_TABLE(IWPGPE_TARGETS_CHOICE_)};
};
template <>
struct Choices<iwpgpe::ReuseWindow> {
  using E = iwpgpe::ReuseWindow;
  static constexpr Choice<E> all[] = {IWPGPE_WINDOW_TABLE(IWPGPE_TARGETS_CHOICE_){"adaptive", E::kAdaptiveEss}};
};
template <>
struct Choices<iwpgpe::Estimator> {  // no host-sim flag (--learner pgpe); the Python module's estimator=
  using E = iwpgpe::Estimator;
  static constexpr Choice<E> all[] = {IWPGPE_ESTIMATOR_TABLE(IWPGPE_TARGETS_CHOICE_)};
};
#undef IWPGPE_TARGETS_CHOICE_

/// Whether `c` is the first spelling of its value in Choices<E>::all.
template <class E>
bool first_spelling(const Choice<E>& c) {
  for (const auto& d : Choices<E>::all) {
    if (&d == &c) { return true; }
    if (d.value == c.value) { return false; }
  }
  return true;
}

/// "a|b|c": every value once, by its first (C ABI) spelling.
template <class E>
std::string choice_names() {
  std::string out;
  for (const auto& c : Choices<E>::all) {
    if (first_spelling(c)) { out += (out.empty() ? "" : "|") + std::string(c.text); }
  }
  return out;
}
/// The value spelled `s` (any spelling). False if none.
template <class E>
bool parse_choice(const std::string& s, E& e) {
  for (const auto& c : Choices<E>::all) {
    if (s == c.text) {
      e = c.value;
      return true;
    }
  }
  return false;
}
/// The first spelling of `e`.
template <class E>
const char* choice_name(E e) {
  for (const auto& c : Choices<E>::all) {
    if (c.value == e) { return c.text; }
  }
  return "?";
}

/// A real row's range: "[lo, hi]", "(lo, hi]", "[lo, inf)" for hi = the
/// largest double.
inline std::string range_text(iwpgpe::schema::Range r, double lo, double hi) {
  char text[96];
  if (hi >= std::numeric_limits<double>::max()) {  // "finite"
    std::snprintf(text, sizeof text, "%s%g, inf)", r == iwpgpe::schema::Range::kLO_OPEN ? "(" : "[", lo);
  } else {
    std::snprintf(text, sizeof text, "%s%g, %g]", r == iwpgpe::schema::Range::kLO_OPEN ? "(" : "[", lo, hi);
  }
  return text;
}

}  // namespace iwpgpe_targets
