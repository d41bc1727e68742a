// The static-analysis canary (cmake/StaticAnalysis.cmake): the ctests
// static_analysis:canary:* run cmake/RunStaticAnalysis.cmake over this file
// and pass only if it fails with each of the findings marked here, and
// without the ones suppressed inline. Never compiled into anything.
#include <cstddef>
#include <cstdint>

#include "canary/canary.hpp"

int canary_twice(int a);
int canary_twice(int a) { return CANARY_TWICE(a); }

// bugprone-implicit-widening-of-multiplication-result: an int product
// widened into a pointer offset.
const std::uint8_t* canary_field(const std::uint8_t* p, int j);
const std::uint8_t* canary_field(const std::uint8_t* p, int j) { return p + 2 * j; }

// cert-flp30-c and clang-analyzer-security.FloatLoopCounter, suppressed on
// the line: must not be reported.
float canary_loop();
float canary_loop() {
  float s = 0;
  for (float x = 0; x < 1; x += 0.25F) { s += x; }  // NOLINT(cert-flp30-c,clang-analyzer-security.FloatLoopCounter): the canary's suppressed finding
  return s;
}

// cppcheck uninitvar: read before it is set.
int canary_uninit();
int canary_uninit() {
  int u;
  return u + canary_sum(nullptr, 0) + kCanaryTable.v[0];
}

// cppcheck unreadVariable, suppressed on its line: must not be reported.
void canary_unread();
void canary_unread() {
  // cppcheck-suppress unreadVariable ; the canary's suppressed finding
  int unused = 3;
}
