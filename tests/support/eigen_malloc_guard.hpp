// Eigen's runtime heap guard for the no-allocation tests: while an
// EigenMallocForbidden lives, any Eigen heap allocation is an assertion
// failure. Only meaningful where EIGEN_RUNTIME_NO_MALLOC is defined and
// NDEBUG is not (iwpgpe_add_no_alloc_test sets both), so this header refuses
// to compile anywhere else.
#pragma once

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this test needs Eigen's runtime malloc guard (use iwpgpe_add_no_alloc_test)"
#endif
#ifdef NDEBUG
#error "the Eigen guard is an assert: this test must be built without NDEBUG"
#endif

#include <Eigen/Core>

namespace iwpgpe_test {

struct EigenMallocForbidden {
  EigenMallocForbidden() { Eigen::internal::set_is_malloc_allowed(false); }
  ~EigenMallocForbidden() { Eigen::internal::set_is_malloc_allowed(true); }
  EigenMallocForbidden(const EigenMallocForbidden&) = delete;
  EigenMallocForbidden& operator=(const EigenMallocForbidden&) = delete;
};

}  // namespace iwpgpe_test
