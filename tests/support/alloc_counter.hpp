// Counts every heap allocation the process makes: the global operator new
// family is replaced, and malloc/calloc/realloc/free are wrapped at link time
// (-Wl,--wrap=…, set by iwpgpe_add_no_alloc_test), so allocations from C, C++
// and Eigen code compiled into the executable all reach these counters.
#pragma once

#include <cstdint>

namespace iwpgpe_test {

/// Allocations (new or malloc-family, frees not counted) since process start.
std::uint64_t allocation_count();

/// Counts the allocations made while it lives.
class AllocationWindow {
 public:
  AllocationWindow() : start_(allocation_count()) {}
  std::uint64_t allocations() const { return allocation_count() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace iwpgpe_test
