// Strict number parsing (strict_number.hpp).
#include "strict_number.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace iwpgpe_targets {

bool parse_uint(const char* text, std::uint64_t max, std::uint64_t& out) {
  if (text == nullptr || *text == '\0') { return false; }
  std::uint64_t v = 0;
  for (const char* p = text; *p != '\0'; ++p) {
    if (*p < '0' || *p > '9') { return false; }
    const auto d = static_cast<std::uint64_t>(*p - '0');
    if (v > (max - d) / 10U) { return false; }  // v * 10 + d > max
    v = v * 10U + d;
  }
  out = v;
  return true;
}

bool parse_real(const char* text, double& out) {
  if (text == nullptr || *text == '\0') { return false; }
  for (const char* p = text; *p != '\0'; ++p) {  // decimal only: no hex, inf, nan, spaces
    if (!((*p >= '0' && *p <= '9') || *p == '.' || *p == 'e' || *p == 'E' || *p == '+' || *p == '-')) { return false; }
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE || !std::isfinite(v)) { return false; }
  out = v;
  return true;
}

}  // namespace iwpgpe_targets
