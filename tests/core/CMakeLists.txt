iwpgpe_add_test(core_unit
  SOURCES test_rng.cpp test_ring_buffer.cpp test_gaussian.cpp
          test_pgpe_estimator.cpp test_pgpe_learner.cpp test_reinforce.cpp
          test_footprint.cpp test_natural_step.cpp test_checkpoint.cpp test_recursive_step.cpp test_update_slices.cpp test_finite.cpp
          test_stall_rule.cpp test_exploration_rules.cpp
  LIBS iwpgpe::core)

iwpgpe_add_no_alloc_test(core_no_alloc
  SOURCES test_no_alloc.cpp
  LIBS iwpgpe::core)

# The link check: the library's objects reference no heap, exception or
# RTTI symbol (nm). tests/sim and port add their archives to the same check.
iwpgpe_add_link_check(core:link_check_no_heap_symbols
  iwpgpe_core iwpgpe_tasks iwpgpe_control iwpgpe_c iwpgpe_c_reaching)

# The link check must be able to fail: a deliberately allocating object.
add_library(iwpgpe_link_check_canary STATIC link_check_canary.cpp)
iwpgpe_add_link_check(core:link_check_detects_operator_new iwpgpe_link_check_canary)
set_tests_properties(core:link_check_detects_operator_new PROPERTIES WILL_FAIL TRUE)

# A file that uses an explicitly instantiated learner shape compiles none of
# its big members (defined out of the class, not inline, in
# pgpe_learner.hpp; in-class, GCC instantiated them in every such file for
# inlining): nm shows its draw/record_return/update_slice/configure as
# calls into another object (the iwpgpe::core archive), never defined; the
# canary, the same file for a shape lib/ does not instantiate, compiles
# them itself and must fail the check.
iwpgpe_add_extern_check(core:extern_shape_not_recompiled core:extern_shape_check_fails_for_a_local_shape
  SOURCE extern_shape_user.cpp LIB iwpgpe::core DEFINE IWPGPE_SHAPE_P KEPT 55 LOCAL 7
  PATTERN "PgpeLearner<double, @V@, 64[ul]*, 16[ul]*>::(draw|record_return|update_slice|configure)\\(" CALLS 4)

# find_package(iwpgpe) from an installed tree, by a tiny consumer project
# that links the umbrella and each part alone (a cross build runs it under
# its emulator).
string(REPLACE ";" "," _iwpgpe_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
add_test(NAME core:install_and_find_package
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
          -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER} -DCC=${CMAKE_C_COMPILER}
          -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE} "-DEMULATOR=${_iwpgpe_emulator}"
          "-DCXX_FLAGS=$<$<BOOL:${IWPGPE_SANITIZE}>:-fsanitize=address,undefined>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)

# The layering of lib/CMakeLists.txt, proved (tests/core/layering.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
