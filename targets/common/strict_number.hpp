// Strict number parsing for the host programs' command lines and inputs
// (iwpgpe-host-sim's options and --evaluate, iwpgpe-cbi-controller's
// options). The whole text must be the number: no leading or trailing
// spaces or junk. Integers are decimal digits only (no sign, no exponent, no
// point, no hex, no going through double) and must fit `max`; reals are one
// finite decimal number (digits, '.', 'e'/'E', signs: no hex, inf or nan).
// No memory; a refused text leaves `out` unchanged and returns false. O(length).
#pragma once

#include <cstdint>

namespace iwpgpe_targets {

bool parse_uint(const char* text, std::uint64_t max, std::uint64_t& out);
bool parse_real(const char* text, double& out);

}  // namespace iwpgpe_targets
