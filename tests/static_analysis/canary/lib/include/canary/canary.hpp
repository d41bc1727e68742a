// The canary's header, under a lib/include/ path as the headers of lib/ and
// port/ are: its findings prove that the checks look into headers
// (.clang-tidy's HeaderFilterRegex; cppcheck analyses every non-system
// header). Never compiled into anything; cmake/StaticAnalysis.cmake.
#pragma once

// bugprone-macro-parentheses: the argument is not parenthesised.
#define CANARY_TWICE(x) x * 2

struct CanaryTable {
  int v[4];
  CanaryTable() noexcept : v{1, 2, 3, 4} {}  // not constexpr: dynamic initialisation
};

// clang-diagnostic-global-constructors (-Wglobal-constructors, which stands in
// for bugprone-dynamic-static-initializers): a static that needs code to run
// before main.
inline const CanaryTable kCanaryTable{};

// cppcheck shadowVariable: the inner `total` hides the outer one.
inline int canary_sum(const int* p, int n) noexcept {
  int total = 0;
  for (int i = 0; i < n; ++i) {
    int total = p[i];
    (void)total;
  }
  return total;
}
