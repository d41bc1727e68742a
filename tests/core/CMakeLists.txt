iwpgpe_add_test(core_tests
  SOURCES test_rng.cpp test_ring_buffer.cpp test_gaussian.cpp
          test_pgpe_estimator.cpp test_pgpe_learner.cpp test_reinforce.cpp
          test_footprint.cpp test_natural_step.cpp
  LIBS iwpgpe::iwpgpe)

iwpgpe_add_no_alloc_test(core_no_alloc_tests
  SOURCES test_no_alloc.cpp
  LIBS iwpgpe::iwpgpe)

# The link check: the library's objects reference no heap, exception or
# RTTI symbol (nm). tests/sim and port add their archives to the same check.
add_test(NAME core:link_check_no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVES=$<TARGET_FILE:iwpgpe>
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckNoHeapSymbols.cmake)

# The link check must be able to fail: a deliberately allocating object.
add_library(iwpgpe_link_check_canary STATIC link_check_canary.cpp)
add_test(NAME core:link_check_detects_operator_new
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVES=$<TARGET_FILE:iwpgpe_link_check_canary>
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckNoHeapSymbols.cmake)
set_tests_properties(core:link_check_detects_operator_new PROPERTIES WILL_FAIL TRUE)

# find_package(iwpgpe) from an installed tree, by a tiny consumer project.
add_test(NAME core:install_and_find_package
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
          -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
          "-DCXX_FLAGS=$<$<BOOL:${IWPGPE_SANITIZE}>:-fsanitize=address,undefined>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
