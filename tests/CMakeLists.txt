# Test suite: Catch2 v2 (Debian's catch2 2.13), every test registered with ctest.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(iwpgpe_catch_main STATIC catch_main.cpp)
target_link_libraries(iwpgpe_catch_main PUBLIC Catch2::Catch2)
iwpgpe_host_target(iwpgpe_catch_main)
# Catch2's runner is the slowest file to compile at -O3 and runs for
# microseconds: -O1 (the tests' own files keep the build type's flags).
target_compile_options(iwpgpe_catch_main PRIVATE -O1)
# Nor does it need the sanitizers: uninstrumented, it compiles in a third of
# the time (31 s → 11 s on the 2-core machine, 2026-12-23), and every
# test's own code, and the libraries it calls, stay instrumented.
if(IWPGPE_SANITIZE)
  target_compile_options(iwpgpe_catch_main PRIVATE -fno-sanitize=all)
endif()

# iwpgpe_add_test(<area>_<suite> SOURCES ... LIBS ...): one Catch2
# executable, its TEST_CASEs discovered and registered with ctest one by one
# as <area>:<suite>:<TEST_CASE name>. <area> is the tests/ folder that calls
# it (core, tasks, control, c_abi, sim, port); the executable's name must
# begin with <area>_ and <suite> is the rest, so control_no_alloc's cases are
# control:no_alloc:<case> and `ctest -R '^port:'` selects a whole layer.
# Script tests follow the same scheme by hand: <area>:<name>. Under a
# CMAKE_CROSSCOMPILING_EMULATOR (qemu-user), the TEST_CASEs tagged
# [no-emulator] are left out: each says at its tag what the emulator lacks.
# Catch2 and Eigen/Dense are parsed once per build, not once per test file:
# a precompiled header every test reuses (-include'd before the file's own
# includes). A test built with other macros for either (the no-alloc tests'
# EIGEN_RUNTIME_NO_MALLOC, -UNDEBUG) finds it invalid and GCC reads the
# headers as text instead: the same code, only slower to compile.
# The no-alloc tests have their own (iwpgpe_test_pch_no_alloc): their Eigen
# is compiled with EIGEN_RUNTIME_NO_MALLOC and live assertions.
# (-Winvalid-pch is on: a header that no longer matches fails the build.)
add_library(iwpgpe_test_pch OBJECT support/pch_anchor.cpp)
add_library(iwpgpe_test_pch_no_alloc OBJECT support/pch_anchor.cpp)
foreach(pch iwpgpe_test_pch iwpgpe_test_pch_no_alloc)
  target_link_libraries(${pch} PRIVATE Catch2::Catch2 iwpgpe::core)
  target_precompile_headers(${pch} PRIVATE <catch2/catch.hpp> <Eigen/Dense>)
  iwpgpe_host_target(${pch})
endforeach()
target_compile_definitions(iwpgpe_test_pch_no_alloc PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(iwpgpe_test_pch_no_alloc PRIVATE -UNDEBUG)

function(iwpgpe_add_test name)
  if(name IN_LIST IWPGPE_TEST_SKIP)
    return()   # a stage that leaves it out (IWPGPE_TEST_SKIP: the coverage preset)
  endif()
  cmake_parse_arguments(T "" "PCH" "SOURCES;LIBS" ${ARGN})
  if(NOT T_PCH)
    set(T_PCH iwpgpe_test_pch)
  endif()
  # <area>: the first folder below tests/ of the calling CMakeLists.txt
  # (an included tests/port/*.cmake keeps its includer's folder).
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_FUNCTION_LIST_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "/.*" "" area "${rel}")
  set(suite "")
  if(area MATCHES "^[a-z_]+$")
    string(REGEX REPLACE "^${area}_" "" suite "${name}")
  endif()
  if(suite STREQUAL "" OR suite STREQUAL name)
    message(FATAL_ERROR "iwpgpe_add_test(${name}) in tests/${rel}: name the executable ${area}_<suite>")
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE iwpgpe_catch_main ${T_LIBS})
  target_precompile_headers(${name} REUSE_FROM ${T_PCH})
  iwpgpe_host_target(${name})
  set(spec "")
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    # ~[.] too: a test spec of our own replaces Catch2's default one, which
    # leaves the hidden cases ([.measure] …) out, and without it those
    # long measurements were registered, and run, under the emulator only.
    set(spec TEST_SPEC "~[no-emulator]~[.]")
  endif()
  # A case whose name the discovery cut (a ";" in it) would run nothing and
  # pass: a test spec that matches no case fails instead.
  catch_discover_tests(${name} TEST_PREFIX "${area}:${suite}:" ${spec}
    PROPERTIES FAIL_REGULAR_EXPRESSION "No test cases matched|No tests ran")
endfunction()

# iwpgpe_add_no_alloc_test(<name> SOURCES ... LIBS ...): like iwpgpe_add_test,
# plus the allocation counter (tests/support/alloc_counter.hpp), malloc-family
# calls wrapped at link time, and Eigen's runtime malloc guard made live:
# EIGEN_RUNTIME_NO_MALLOC with NDEBUG removed, so
# Eigen::internal::set_is_malloc_allowed(false) turns any Eigen heap use into
# an assertion failure. Use template configurations of your own in these
# tests (not the ones lib/src instantiates: those are declared extern
# template, so their code comes from the archives, built without the guard)
# so the guarded code is the code compiled here. A controller over a paper
# task at 5 joints still takes its tasks, bindings, guard, homing path and
# clamps from the archives: the wrapped malloc family and the counting
# operator new see them, and the nm link check proves they allocate nothing.
add_library(iwpgpe_alloc_counter STATIC support/alloc_counter.cpp)
iwpgpe_host_target(iwpgpe_alloc_counter)
target_include_directories(iwpgpe_alloc_counter PUBLIC support)
function(iwpgpe_add_no_alloc_test name)
  if(name IN_LIST IWPGPE_TEST_SKIP)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  iwpgpe_add_test(${name} PCH iwpgpe_test_pch_no_alloc SOURCES ${T_SOURCES} LIBS iwpgpe_alloc_counter ${T_LIBS})
  target_compile_definitions(${name} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(${name} PRIVATE -UNDEBUG)
  target_link_options(${name} PRIVATE
    -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free)
endfunction()

# iwpgpe_runner(<target> <var>): what a test script runs to start <target>:
# the program itself, or, in a cross build, a generated wrapper that starts
# it under CMAKE_CROSSCOMPILING_EMULATOR (ctest adds the emulator only to a
# test whose COMMAND is the target itself).
function(iwpgpe_runner target var)
  if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
    set(${var} "$<TARGET_FILE:${target}>" PARENT_SCOPE)
    return()
  endif()
  set(wrapper ${CMAKE_BINARY_DIR}/runners/${target})
  set(${var} ${wrapper} PARENT_SCOPE)
  get_property(made GLOBAL PROPERTY IWPGPE_RUNNER_${target})
  if(made)
    return()   # one wrapper per target, however many tests start it
  endif()
  set_property(GLOBAL PROPERTY IWPGPE_RUNNER_${target} TRUE)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "' '" emulator)
  file(GENERATE OUTPUT ${wrapper}
    CONTENT "#!/bin/sh\nexec '${emulator}' '$<TARGET_FILE:${target}>' \"$@\"\n"
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  set(${var} ${wrapper} PARENT_SCOPE)
endfunction()

# iwpgpe_add_link_check(<test name> <library target>...): the link check, a
# ctest entry that fails when any object of the targets' archives references
# a heap, exception or RTTI symbol (nm; cmake/CheckNoHeapSymbols.cmake).
function(iwpgpe_add_link_check name)
  set(archives "")
  foreach(target IN LISTS ARGN)
    list(APPEND archives "$<TARGET_FILE:${target}>")
  endforeach()
  list(JOIN archives "$<SEMICOLON>" archives)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DARCHIVES=${archives}"
            -P ${PROJECT_SOURCE_DIR}/cmake/CheckNoHeapSymbols.cmake)
endfunction()

# iwpgpe_add_extern_check(<test> <canary test> SOURCE <file> LIB <target>
#   DEFINE <macro> KEPT <value> LOCAL <value> PATTERN <regex with @V@> CALLS <n>):
# a file using a type the library instantiates explicitly (extern template,
# big members out of the class) must make <n> calls to those members in the
# library's archive (one per member it uses: a member inlined whole makes
# none) and define none of them (nm; cmake/CheckCallsArchive.cmake); the
# same file with <macro> set to a LOCAL value, which the library does not
# instantiate, compiles them itself, and its check must fail (the canary).
# @V@ in PATTERN is replaced by the value.
function(iwpgpe_add_extern_check name canary)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "SOURCE;LIB;DEFINE;KEPT;LOCAL;PATTERN;CALLS" "")
  foreach(kind KEPT LOCAL)
    set(value ${arg_${kind}})
    string(MAKE_C_IDENTIFIER "${name}_${kind}" object)
    add_library(${object} OBJECT ${arg_SOURCE})
    target_link_libraries(${object} PRIVATE ${arg_LIB})
    target_compile_definitions(${object} PRIVATE "${arg_DEFINE}=${value}")
    string(REPLACE "@V@" "${value}" pattern "${arg_PATTERN}")
    set(test ${name})
    if(kind STREQUAL "LOCAL")
      set(test ${canary})
    endif()
    add_test(NAME ${test}
      COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:${object}>" "-DPATTERN=${pattern}"
              -DMIN_CALLS=${arg_CALLS}
              -P ${PROJECT_SOURCE_DIR}/cmake/CheckCallsArchive.cmake)
  endforeach()
  set_tests_properties(${canary} PROPERTIES WILL_FAIL TRUE)
endfunction()

# One folder per area; each is owned by the code it tests.
foreach(area core tasks control c_abi sim port vm fuzz)
  if(NOT area IN_LIST IWPGPE_TEST_AREAS AND NOT IWPGPE_TEST_AREAS MATCHES "(^|;)${area}/")
    continue()   # a stage that builds only some areas (IWPGPE_TEST_AREAS: the coverage preset)
  endif()
  if(area MATCHES "^(sim|tasks)$" AND NOT TARGET iwpgpe::sim)
    continue()   # configured with -DIWPGPE_BUILD_SIM=OFF
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
if("host-sim" IN_LIST IWPGPE_TEST_AREAS)
  add_subdirectory(host-sim)   # iwpgpe-host-sim command line (skips itself without targets/)
  add_subdirectory(python)     # the Python module's pytest suite (registers nothing without the module)
endif()

# static_analysis:option_files: a row added to the schemas after ABI 6 (the
# *_TABLE_LATER blocks) is named in at most 4 non-Markdown files (the
# schema, its use, its test); tests/static_analysis/option_files.py without
# --check prints every option's files. Host only.
if(NOT CMAKE_CROSSCOMPILING AND "static_analysis" IN_LIST IWPGPE_TEST_AREAS)
  add_test(NAME static_analysis:option_files COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/static_analysis/option_files.py --check)
endif()
