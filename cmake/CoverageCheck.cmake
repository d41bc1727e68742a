# cmake -DMODE=reset -DBUILD_DIR=<build> -P CoverageCheck.cmake
#   deletes every count file (*.gcda) under <build>.
# cmake -DMODE=check -DGCOVR=<gcovr> -DGCOV=<gcov> -DSOURCE_DIR=<checkout>
#       -DBUILD_DIR=<build> -DREPORT_DIR=<dir> -DFILES="a|dir/|b"
#       -DMAX_EXCLUSIONS=<n> -P CoverageCheck.cmake
#   the ctest coverage:check (cmake/Coverage.cmake). Runs gcovr over the
#   counts the tests left under <build>, keeping only FILES (paths from the
#   checkout; one ending in '/' is every file below it), and writes into
#   REPORT_DIR:
#     coverage.json   gcovr's tracefile (every line and branch; gcovr -a reads it)
#     summary.json    per-file and total line / branch counts
#     lines.txt       gcovr's text report of lines (the missing ones listed)
#     branches.txt    the same for branches (lines with a branch not taken)
#     index.html      annotated sources (index.*.html), for reading
#     coverage.txt    what this check decided: per-file branches and lines,
#                     each exclusion marker with its reason, the verdict.
#   Fails unless every branch and every line of FILES is taken, the GCOVR_EXCL
#   markers in FILES are at most MAX_EXCLUSIONS (a _START/_STOP pair counts
#   once) and each carries its reason in the same comment.
#
# gcov: through cmake/gcov_all_branches.py, which writes gcovr's .gcov files
# from gcov's JSON report of the counts, for FILES only
# (IWPGPE_COVERAGE_ONLY): with the branches gcov-12's text report leaves out
# (a template member defined out of its class with two or more
# instantiations in one object: InputGuard::check in the control archive),
# and without the two edges of each call that may throw.
#
# gcovr's options, and why:
#   --branches (the text report of branches, branches.txt) and the totals of
#     lines and branches in summary.json, which this check compares.
#   --exclude-throw-branches: not needed, and not used: the library is built
#     without exceptions, but the control headers are also instantiated in
#     the test programs, which Catch2 needs built with them, and there GCC
#     adds at each call a noexcept function makes to one that may throw an
#     edge to std::terminate. gcovr's option drops that edge and keeps its
#     twin (the normal return) as a branch of one way; the wrapper drops
#     both, so every branch left is a condition's.
#   --exclude-unreachable-branches: not used. It drops the branches of any
#     line gcovr judges to hold no code ("}" and the like); none of those is
#     in these files once the call edges are gone, and a filter that could
#     hide a real branch is not worth having.
#   no -j: gcovr 5.2 hangs when a worker thread fails (an assertion while
#     merging a function compiled from two versions of a header, in a tree
#     edited during its build) where one thread stops with the error.
cmake_minimum_required(VERSION 3.25)

if(MODE STREQUAL "reset")
  file(GLOB_RECURSE counts LIST_DIRECTORIES false "${BUILD_DIR}/*.gcda")
  list(LENGTH counts n)
  if(counts)
    file(REMOVE ${counts})
  endif()
  message(STATUS "coverage: deleted ${n} count files under ${BUILD_DIR}")
  return()
endif()

foreach(v GCOVR GCOV SOURCE_DIR BUILD_DIR REPORT_DIR FILES MAX_EXCLUSIONS)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "" OR "${${v}}" MATCHES "-NOTFOUND$")
    message(FATAL_ERROR "coverage: ${v} is not set (gcovr missing? scripts/setup.sh installs it)")
  endif()
endforeach()
string(REPLACE "|" ";" FILES "${FILES}")

file(GLOB_RECURSE counts LIST_DIRECTORIES false "${BUILD_DIR}/*.gcda")
if(NOT counts)
  message(FATAL_ERROR "coverage: no counts (*.gcda) under ${BUILD_DIR}: run the tests first (ctest --preset coverage)")
endif()
# gcovr searches the folders that hold counts: the objects of a program this
# run did not start (left out by IWPGPE_TEST_SKIP, or a target an earlier
# configuration of the build had) are not read as code no test took.
set(searched "")
foreach(c IN LISTS counts)
  get_filename_component(d "${c}" DIRECTORY)
  list(APPEND searched "${d}")
endforeach()
list(REMOVE_DUPLICATES searched)

# One absolute-path filter per entry; the source files it stands for.
set(filters "")
set(only "")
set(sources "")
foreach(f IN LISTS FILES)
  string(REGEX REPLACE "([][.+*?^$(){}|\\\\])" "\\\\\\1" escaped "${SOURCE_DIR}/${f}")
  if(only)
    string(APPEND only "|")
  endif()
  if(f MATCHES "/$")
    string(APPEND only "^${escaped}")
    list(APPEND filters --filter "${escaped}")
    file(GLOB_RECURSE below LIST_DIRECTORIES false "${SOURCE_DIR}/${f}*")
    list(APPEND sources ${below})
  else()
    string(APPEND only "^${escaped}$")
    list(APPEND filters --filter "${escaped}$")
    list(APPEND sources "${SOURCE_DIR}/${f}")
  endif()
endforeach()
list(SORT sources)

file(REMOVE_RECURSE "${REPORT_DIR}")
file(MAKE_DIRECTORY "${REPORT_DIR}")
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env "IWPGPE_COVERAGE_ONLY=${only}" "IWPGPE_COVERAGE_RAW=${REPORT_DIR}/raw"
          ${GCOVR} --root ${SOURCE_DIR} ${filters}
          --gcov-executable "/usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/gcov_all_branches.py ${GCOV}"
          --json ${REPORT_DIR}/coverage.json --json-summary ${REPORT_DIR}/summary.json --json-summary-pretty
          --txt ${REPORT_DIR}/lines.txt --html-details ${REPORT_DIR}/index.html
          ${searched}
  WORKING_DIRECTORY ${BUILD_DIR}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "coverage: gcovr failed (${rc}):\n${out}\n${err}")
endif()
# The branch text report from the tracefile (gcov is not run again).
execute_process(
  COMMAND ${GCOVR} --root ${SOURCE_DIR} --add-tracefile ${REPORT_DIR}/coverage.json
          --branches --txt ${REPORT_DIR}/branches.txt
  WORKING_DIRECTORY ${BUILD_DIR}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "coverage: gcovr (branch report) failed (${rc}):\n${out}\n${err}")
endif()

# ---- the figures ---------------------------------------------------------------
file(READ ${REPORT_DIR}/summary.json summary)
string(JSON nfiles LENGTH "${summary}" files)
set(report "coverage of the safety code (gcovr --branches; ${REPORT_DIR})\n")
string(APPEND report "  branches taken / total   lines taken / total   file\n")
set(reported "")
if(nfiles GREATER 0)
  math(EXPR last "${nfiles} - 1")
  foreach(i RANGE ${last})
    string(JSON name GET "${summary}" files ${i} filename)
    string(JSON bc GET "${summary}" files ${i} branch_covered)
    string(JSON bt GET "${summary}" files ${i} branch_total)
    string(JSON lc GET "${summary}" files ${i} line_covered)
    string(JSON lt GET "${summary}" files ${i} line_total)
    list(APPEND reported "${name}")
    set(b "${bc} / ${bt}")
    set(l "${lc} / ${lt}")
    string(LENGTH "${b}" nb)
    string(LENGTH "${l}" nl)
    math(EXPR pb "25 - ${nb}")
    math(EXPR pl "22 - ${nl}")
    string(REPEAT " " ${pb} sb)
    string(REPEAT " " ${pl} sl)
    string(APPEND report "  ${b}${sb}${l}${sl}${name}\n")
  endforeach()
endif()
string(JSON branch_covered GET "${summary}" branch_covered)
string(JSON branch_total GET "${summary}" branch_total)
string(JSON line_covered GET "${summary}" line_covered)
string(JSON line_total GET "${summary}" line_total)
string(APPEND report "  total: branches ${branch_covered} of ${branch_total}, lines ${line_covered} of ${line_total}\n")

# ---- the exclusions --------------------------------------------------------------
# Every marker counts once (a _START/_STOP pair: its _START), and each must
# say why in the same comment (at least three words after the marker); the
# report gives what each hides, counted before the exclusions.
execute_process(
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/gcov_all_branches.py --exclusions ${REPORT_DIR}/raw
          ${SOURCE_DIR} ${sources}
  RESULT_VARIABLE rc OUTPUT_VARIABLE listing ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT listing MATCHES "exclusions ([0-9]+) unreasoned ([0-9]+)\n$")
  message(FATAL_ERROR "coverage: listing the exclusions failed (${rc}):\n${listing}\n${err}")
endif()
set(exclusions ${CMAKE_MATCH_1})
set(unreasoned ${CMAKE_MATCH_2})
string(REGEX REPLACE "exclusions [0-9]+ unreasoned [0-9]+\n$" "" listing "${listing}")
string(APPEND report "exclusions (GCOVR_EXCL markers in these files; [what each hides, as counted]): ${exclusions} of at most ${MAX_EXCLUSIONS}\n${listing}")

# ---- the verdict ------------------------------------------------------------------
set(failures "")
if(branch_total EQUAL 0 OR line_total EQUAL 0)
  string(APPEND failures "  nothing measured: the filters matched no counted file\n")
endif()
foreach(s IN LISTS sources)
  file(RELATIVE_PATH rel "${SOURCE_DIR}" "${s}")
  if(s MATCHES "\\.(cpp|c)$" AND NOT rel IN_LIST reported)
    string(APPEND failures "  ${rel}: not in the report (not compiled, or no test ran it)\n")
  endif()
endforeach()
if(branch_covered LESS branch_total)
  math(EXPR missing "${branch_total} - ${branch_covered}")
  string(APPEND failures "  ${missing} branches not taken (${REPORT_DIR}/branches.txt lists their lines)\n")
endif()
if(line_covered LESS line_total)
  math(EXPR missing "${line_total} - ${line_covered}")
  string(APPEND failures "  ${missing} lines not run (${REPORT_DIR}/lines.txt lists them)\n")
endif()
if(exclusions GREATER MAX_EXCLUSIONS)
  string(APPEND failures "  ${exclusions} exclusions, more than ${MAX_EXCLUSIONS}\n")
endif()
if(unreasoned GREATER 0)
  string(APPEND failures "  ${unreasoned} exclusion markers without a reason in their comment\n")
endif()
if(failures)
  string(APPEND report "coverage: FAIL\n${failures}")
else()
  string(APPEND report "coverage: OK\n")
endif()
file(WRITE ${REPORT_DIR}/coverage.txt "${report}")
if(failures)
  file(READ ${REPORT_DIR}/branches.txt branches)
  file(READ ${REPORT_DIR}/lines.txt lines)
  message(FATAL_ERROR "${report}\n${branches}\n${lines}")
endif()
message(STATUS "${report}")
