cmake_minimum_required(VERSION 3.25)
project(iwpgpe VERSION 0.1.0 LANGUAGES C CXX
  DESCRIPTION "Heap-free importance-weighted PGPE for robot controllers")

# ---- options -------------------------------------------------------------
include(CMakeDependentOption)
set(IWPGPE_HOST ON)
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(IWPGPE_HOST OFF)   # bare-metal: only the portable libraries
endif()
option(IWPGPE_WERROR "Treat warnings as errors" ON)
cmake_dependent_option(IWPGPE_BUILD_TESTS "Build the Catch2 test suite" ON "IWPGPE_HOST" OFF)
cmake_dependent_option(IWPGPE_BUILD_TARGETS "Build host programs in targets/" ON "IWPGPE_HOST" OFF)
option(IWPGPE_BUILD_SIM "Build the host/target simulation library sim/" ON)
option(IWPGPE_BUILD_FIRMWARE "Build targets/cortex-m: the firmware images (arm-none-eabi) or, on a host, their twins" ON)
option(IWPGPE_SANITIZE "Build everything with ASan+UBSan" OFF)
option(IWPGPE_MUJOCO_CHECKS "Cross-check sim/ against MuJoCo in the tests" ON)
option(IWPGPE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; preset fuzz)" OFF)
# Scope of a test stage (CMakePresets.json): a stage that repeats the host
# suite under a sanitizer or an emulator builds only what it runs.
option(IWPGPE_BUILD_HOST_SIM "Build targets/host-sim (the research program) and its tests" ON)
# targets/python: the Python module iwpgpe (pybind11) and its pytest suite
# (tests/python), built when python3-dev and pybind11-dev are found. Off in
# the presets of a sanitizer (an ASan build and a Python extension do not
# mix), the coverage, fuzz and mutation runs and the cross builds (no
# target Python).
option(IWPGPE_BUILD_PYTHON "Build the Python module targets/python and its tests/python pytest suite when Python 3 and pybind11 are found" ON)
option(IWPGPE_LONG_TESTS "Build the long learning-curve tests (control_learning: the ctests control:learning:*)" ON)
option(IWPGPE_FUZZ_REPLAY "Replay the fuzz corpora and regressions in the test suite (the fuzz preset runs them anyway)" ON)
set(IWPGPE_TEST_AREAS "core;tasks;control;c_abi;sim;port;vm;fuzz;host-sim;static_analysis" CACHE STRING
  "The tests/ folders whose tests are built and registered; port/<part> for one part of tests/port (codec, transport, loop, storage)")
set(IWPGPE_TEST_SKIP "" CACHE STRING "Test programs (iwpgpe_add_test names) not built, in the areas that are")
option(IWPGPE_COVERAGE "GCC --coverage on every object, and the ctest coverage:check (cmake/Coverage.cmake; preset coverage)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
# ccache, when installed (scripts/setup.sh installs it), in front of every
# compiler: a rebuild of an unchanged file is a cache hit. A clean clone on
# a machine with an empty cache gains nothing; -DIWPGPE_CCACHE=OFF turns it off.
# The tests compile against a precompiled header (tests/CMakeLists.txt),
# which ccache refuses to cache unless told that the PCH's macros and
# timestamps may be trusted (sloppiness) and, with GCC, unless the compiler
# names the .gch it reads in its preprocessed output (-fpch-preprocess):
# without both, every test file was a cache miss on every run. BASEDIR:
# paths inside the checkout are hashed relative to it, so a clone at another
# path (a CI run's fresh clone) hits the entries of an earlier one.
option(IWPGPE_CCACHE "Compile through ccache when it is installed" ON)
if(IWPGPE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(IWPGPE_CCACHE_PROGRAM ccache)
  if(IWPGPE_CCACHE_PROGRAM)
    set(_iwpgpe_ccache ${CMAKE_COMMAND} -E env
        CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
        CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
        ${IWPGPE_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${_iwpgpe_ccache})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${_iwpgpe_ccache})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fpch-preprocess>)
    endif()
  endif()
endif()
include(IwpgpeFlags)
include(StaticAnalysis)   # ctests static_analysis:* (clang-tidy, cppcheck over lib/ and port/)

if(IWPGPE_SANITIZE)
  # vptr off: its check needs the type information that the RTTI-less
  # library code (-fno-rtti) does not emit, so RTTI-enabled users of a class
  # with virtual functions (CanTransport) would not link.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12 reports false -Wmaybe-uninitialized inside libstdc++ (std::function
  # in <regex>, pulled in by Catch2) under -fsanitize at -O2; the Release
  # build keeps the warning as an error for our own code. (GCC only: clang
  # has no such warning and would reject the option under -Werror.)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(IWPGPE_COVERAGE)
  # Branch and line counts of every object (gcov); the preset builds at -O0
  # so that each branch of the source is one in the object code.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    message(FATAL_ERROR "IWPGPE_COVERAGE needs GCC (gcov, gcovr): cmake --preset coverage")
  endif()
  add_compile_options(--coverage)
  add_link_options(--coverage)
endif()
if(IWPGPE_FUZZ)
  # tests/fuzz/README.md: every object gets libFuzzer's coverage
  # instrumentation (on top of IWPGPE_SANITIZE's ASan + UBSan); the fuzz
  # executables alone link the libFuzzer runtime (-fsanitize=fuzzer).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IWPGPE_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link
    -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(lib)
if(IWPGPE_BUILD_SIM)
  add_subdirectory(sim)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/port/CMakeLists.txt)
  add_subdirectory(port)
endif()
if(IWPGPE_BUILD_TARGETS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/targets/CMakeLists.txt)
  add_subdirectory(targets)
endif()
if(IWPGPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(IWPGPE_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)   # the fuzz preset: the fuzzers and nothing else of tests/
endif()
if(IWPGPE_COVERAGE AND IWPGPE_BUILD_TESTS)
  include(Coverage)   # ctest coverage:check and the target iwpgpe_coverage_reset
endif()
# The Cortex-M firmware: images and their QEMU ctests in an arm-none-eabi
# build, the same mains as host programs elsewhere (targets/cortex-m/README.md).
if(IWPGPE_BUILD_FIRMWARE AND IWPGPE_BUILD_SIM AND (IWPGPE_HOST OR CMAKE_SYSTEM_PROCESSOR STREQUAL "arm"))
  if(NOT IWPGPE_HOST)
    enable_testing()
  endif()
  add_subdirectory(targets/cortex-m)
endif()
