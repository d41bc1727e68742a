# cmake/Coverage.cmake — the branch-coverage check of the safety code, in a
# build with IWPGPE_COVERAGE=ON (preset coverage: GCC --coverage at -O0, the
# control, C ABI, tasks and port tests). Included by the top-level
# CMakeLists.txt after tests/. Defines
#   target iwpgpe_coverage_reset  deletes the build's counts (*.gcda): the
#                                 workflow's step between the build (whose
#                                 test discovery runs every test program
#                                 once) and the tests;
#   ctest coverage:check          cmake/CoverageCheck.cmake: gcovr over
#                                 IWPGPE_COVERAGE_FILES, its reports in
#                                 <build>/coverage/, and a failure below 100 %
#                                 of branches or lines taken, or with more
#                                 than IWPGPE_COVERAGE_MAX_EXCLUSIONS
#                                 GCOVR_EXCL markers in those files (or
#                                 one without its reason). The
#                                 coverage-check test preset runs it alone,
#                                 after every other test (the coverage test
#                                 preset leaves it out).
find_program(IWPGPE_GCOVR gcovr DOC "gcovr (Debian's 5.2) for ctest coverage:check")
# gcov of the compiler that wrote the .gcno files (gcov-12 for GCC 12).
string(REGEX MATCH "^[0-9]+" _iwpgpe_gcc_major "${CMAKE_CXX_COMPILER_VERSION}")
find_program(IWPGPE_GCOV NAMES gcov-${_iwpgpe_gcc_major} gcov DOC "gcov matching the C++ compiler")
if(NOT IWPGPE_GCOVR OR NOT IWPGPE_GCOV)
  message(WARNING "IWPGPE_COVERAGE: gcovr or gcov not found (scripts/setup.sh installs gcovr): coverage:check will fail")
endif()

# The files of issue 32's deliverable 1: the control layer's headers (guard,
# clamps, phase, homing, tracking monitor, tick controller, configuration),
# the C ABI, the CB-i codec and the finiteness test. A folder ends in '/'.
set(IWPGPE_COVERAGE_FILES
  lib/include/iwpgpe/control/
  lib/src/c/c_abi.cpp
  port/src/cbi_codec.cpp
  lib/include/iwpgpe/finite.hpp)
# The GCOVR_EXCL markers the check allows in those files, each a branch or
# line no test can take, its reason in its comment, listed with what it hides
# in <build>/coverage/coverage.txt. Issue 32 aims at 10; the code holds 8
# such defensive checks today (error returns behind validated
# configurations, the tick's kOk in record and update, the non-finite
# output gate, the expansion lines of the schema tables): a ratchet, to
# come down as they are written without a dead side, never to go up.
# (Switches over enums give their `default:` to a case, under
# -Wswitch-enum; saturating counters add without a branch.)
set(IWPGPE_COVERAGE_MAX_EXCLUSIONS 8)

string(REPLACE ";" "|" _iwpgpe_coverage_files "${IWPGPE_COVERAGE_FILES}")
set(_iwpgpe_coverage_script ${PROJECT_SOURCE_DIR}/cmake/CoverageCheck.cmake)
add_custom_target(iwpgpe_coverage_reset
  COMMAND ${CMAKE_COMMAND} -DMODE=reset -DBUILD_DIR=${PROJECT_BINARY_DIR} -P ${_iwpgpe_coverage_script}
  COMMENT "coverage: deleting the counts (*.gcda) of earlier runs"
  VERBATIM)
add_test(NAME coverage:check
  COMMAND ${CMAKE_COMMAND} -DMODE=check -DGCOVR=${IWPGPE_GCOVR} -DGCOV=${IWPGPE_GCOV}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DREPORT_DIR=${PROJECT_BINARY_DIR}/coverage "-DFILES=${_iwpgpe_coverage_files}"
          -DMAX_EXCLUSIONS=${IWPGPE_COVERAGE_MAX_EXCLUSIONS} -P ${_iwpgpe_coverage_script})
set_tests_properties(coverage:check PROPERTIES TIMEOUT 600 RUN_SERIAL ON)
