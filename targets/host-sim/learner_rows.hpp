// host-sim's view of the rows of iwpgpe/pgpe_schema.h: one tag type per row
// (its name, whether it has a command-line flag, and the field of that name
// in any struct) and the order host-sim lists them in.
//
// The order is IWPGPE_PGPE_TABLE_MEMBERS, PgpeConfig's member order, which
// predates the schema (the ABI 3 rows in checkpoint-slot order, then the
// later rows). --print-config prints its lines in it and the resume
// fingerprint (resume.cpp) hashes the options in it, so the run state of
// an older host-sim, re-framed as a run record, still resumes
// (tests/host-sim/old_record_resume.sh) and old --print-config outputs
// still diff clean. A new row goes at the end
// of the table (IWPGPE_PGPE_TABLE_LATER), hence at the end of this order;
// the fingerprint hashes a later row only when it is set, so a new option
// left at its default changes no run's fingerprint. Header-only; no memory,
// no failure; O(rows) per visit.
#pragma once

#include <type_traits>

#include "iwpgpe/pgpe_schema.h"

namespace host_sim {
namespace rows {

#define HOST_SIM_ROW_TAG_(later_, name_, kind, def, range, lo, hi, slot, flag_, flag_off, scope, help) \
  struct name_ {                                                                                        \
    static constexpr const char* name = #name_;                                                         \
    static constexpr bool has_flag = !std::is_same_v<decltype(flag_), int>;                             \
    static constexpr bool later = later_; /* a row of IWPGPE_PGPE_TABLE_LATER */                        \
    template <class T>                                                                                  \
    static auto& of(T& t) { return t.name_; }                                                           \
  };
#define HOST_SIM_ROW_TAG_ABI6_(...) HOST_SIM_ROW_TAG_(false, __VA_ARGS__)
#define HOST_SIM_ROW_TAG_LATER_(...) HOST_SIM_ROW_TAG_(true, __VA_ARGS__)
IWPGPE_PGPE_TABLE_ABI3(HOST_SIM_ROW_TAG_ABI6_)
IWPGPE_PGPE_TABLE_ABI5(HOST_SIM_ROW_TAG_ABI6_)
IWPGPE_PGPE_TABLE_LATER(HOST_SIM_ROW_TAG_LATER_)
#undef HOST_SIM_ROW_TAG_LATER_
#undef HOST_SIM_ROW_TAG_ABI6_
#undef HOST_SIM_ROW_TAG_

}  // namespace rows

/// Calls visit(Row{}) for every row of iwpgpe/pgpe_schema.h in host-sim's
/// order (above); Row is a tag of host_sim::rows.
template <class Visit>
void for_each_learner_row(Visit&& visit) {
#define HOST_SIM_ROW_VISIT_(name_, ...) visit(rows::name_{});
  IWPGPE_PGPE_TABLE_MEMBERS(HOST_SIM_ROW_VISIT_)
#undef HOST_SIM_ROW_VISIT_
}

}  // namespace host_sim
