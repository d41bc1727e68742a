// host-sim's view of the rows of iwpgpe/pgpe_schema.h: one tag type per row
// (its name, checkpoint slot, whether it has a command-line flag, and the
// field of that name in any struct) and the order host-sim lists them in.
//
// The order is PgpeConfig's member order from before the schema existed: the
// rows of IWPGPE_PGPE_TABLE_ABI3 by their checkpoint slot (0 .. 18), then
// every later row in table order. --print-config prints its lines in it and
// the resume fingerprint (resume.cpp) hashes the options in it, so a run
// record written by an older host-sim still resumes and old --print-config
// outputs still diff clean. A new row goes at the end of the table, hence at
// the end of this order (it changes every fingerprint: its unset value is
// hashed too). Header-only; no memory, no failure; O(rows²) comparisons per
// visit (19 × 28, a few hundred).
#pragma once

#include <cstddef>
#include <type_traits>

#include "iwpgpe/pgpe_schema.h"

namespace host_sim {
namespace rows {

#define HOST_SIM_ROW_TAG_(name_, kind, def, range, lo, hi, slot_, flag_, flag_off, scope, help) \
  struct name_ {                                                                                 \
    static constexpr const char* name = #name_;                                                  \
    static constexpr unsigned slot = slot_;                                                      \
    static constexpr bool has_flag = !std::is_same_v<decltype(flag_), int>;                      \
    template <class T>                                                                           \
    static auto& of(T& t) { return t.name_; }                                                    \
  };
IWPGPE_PGPE_TABLE(HOST_SIM_ROW_TAG_)
#undef HOST_SIM_ROW_TAG_

#define HOST_SIM_ROW_COUNT_(...) +1
/// Rows up to ABI 3: their slots are 0 .. kAbi3Rows - 1.
constexpr unsigned kAbi3Rows = 0 IWPGPE_PGPE_TABLE_ABI3(HOST_SIM_ROW_COUNT_);
#undef HOST_SIM_ROW_COUNT_

/// Every slot below kAbi3Rows belongs to exactly one ABI 3 row, and no later
/// row takes one (else the order below would skip or repeat a row).
constexpr bool abi3_slots_are_a_permutation() {
  for (unsigned s = 0; s < kAbi3Rows; ++s) {
    unsigned n = 0;
#define HOST_SIM_ROW_SLOT_(name_, ...) n += rows::name_::slot == s ? 1U : 0U;
    IWPGPE_PGPE_TABLE_ABI3(HOST_SIM_ROW_SLOT_)
    if (n != 1U) { return false; }
    n = 0;
    IWPGPE_PGPE_TABLE(HOST_SIM_ROW_SLOT_)
#undef HOST_SIM_ROW_SLOT_
    if (n != 1U) { return false; }
  }
  return true;
}
static_assert(abi3_slots_are_a_permutation(), "the ABI 3 rows' slots must be 0 .. kAbi3Rows - 1, once each");

}  // namespace rows

/// Calls visit(Row{}) for every row of iwpgpe/pgpe_schema.h in host-sim's
/// order (above); Row is a tag of host_sim::rows.
template <class Visit>
void for_each_learner_row(Visit&& visit) {
  for (unsigned s = 0; s < rows::kAbi3Rows; ++s) {
#define HOST_SIM_ROW_BY_SLOT_(name_, ...) \
  if (rows::name_::slot == s) { visit(rows::name_{}); }
    IWPGPE_PGPE_TABLE_ABI3(HOST_SIM_ROW_BY_SLOT_)
#undef HOST_SIM_ROW_BY_SLOT_
  }
#define HOST_SIM_ROW_LATER_(name_, ...) \
  if (rows::name_::slot >= rows::kAbi3Rows) { visit(rows::name_{}); }
  IWPGPE_PGPE_TABLE(HOST_SIM_ROW_LATER_)
#undef HOST_SIM_ROW_LATER_
}

}  // namespace host_sim
