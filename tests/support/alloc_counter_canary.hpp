// The canary every no-alloc test executable runs first: a vector of 100 ints
// must show up in an AllocationWindow, or a broken counter (a wrap that did
// not take, an operator new not replaced) would let every "allocates nothing"
// check below it pass for nothing. It allocates on purpose, outside any
// EigenMallocForbidden.
#pragma once

#include <catch2/catch.hpp>

#include <vector>

#include "alloc_counter.hpp"

namespace iwpgpe_test {

inline void check_counter_sees_an_allocation() {
  AllocationWindow window;
  std::vector<int> v(100, 1);
  CHECK(window.allocations() >= 1U);
  CHECK(v[99] == 1);
}

}  // namespace iwpgpe_test
