# tests/fuzz — libFuzzer targets, one per input path (README.md here):
#   fuzz_cbi_decode        the CB-i CAN codec (port/)
#   fuzz_c_abi_input       the C ABI's input path (iwpgpe_c/iwpgpe.h)
#   fuzz_checkpoint_load   the learners' and the C ABI's checkpoint loaders
# Each target is one LLVMFuzzerTestOneInput that asserts the contracts.
#
# The seed corpus is not committed: it is generated from the current code
# (make_seeds.cpp: valid frames and inputs, trained learners' checkpoints),
# so a change of a format, of the checkpoint layout or of the config (a new
# schema row) cannot leave it stale. make_seeds.cmake writes it afresh into
# the build tree: the fixture test fuzz:seeds before the replays, and
# run_fuzzer.cmake into its scratch copy before each run. Only the kept
# regressions (regressions/<target>/, inputs found by fuzzing) are committed.
#
# The `fuzz` preset (clang, IWPGPE_FUZZ=ON): each target linked with
# -fsanitize=fuzzer (ASan + UBSan everywhere, the libraries instrumented
# with -fsanitize=fuzzer-no-link by the top-level CMakeLists), and one
# ctest per target, fuzz:<target>:run, that fuzzes for
# IWPGPE_FUZZ_SECONDS from a scratch copy of the generated seeds and the
# kept regressions (run_fuzzer.cmake).
# Every other host build: the same sources linked with regression_main.cpp,
# and the ctests fuzz:<target>:corpus and fuzz:<target>:regressions run
# every generated seed of <target> and every file of regressions/<target>/
# through it.
set(IWPGPE_FUZZ_TARGETS fuzz_cbi_decode fuzz_c_abi_input fuzz_checkpoint_load)
set(IWPGPE_FUZZ_LIBS_fuzz_cbi_decode iwpgpe::port)
set(IWPGPE_FUZZ_LIBS_fuzz_c_abi_input iwpgpe::iwpgpe)
set(IWPGPE_FUZZ_LIBS_fuzz_checkpoint_load iwpgpe::iwpgpe)

set(_regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions)

if(IWPGPE_FUZZ OR IWPGPE_FUZZ_REPLAY)
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE iwpgpe::iwpgpe iwpgpe::port)
  iwpgpe_host_target(fuzz_make_seeds)
  if(IWPGPE_FUZZ)
    # The libraries carry libFuzzer's coverage hooks; without the fuzzer's
    # main, this links their no-op runtime.
    target_link_options(fuzz_make_seeds PRIVATE -fsanitize=fuzzer-no-link)
  endif()
  # Runs under CMAKE_CROSSCOMPILING_EMULATOR (qemu) in a cross build: the
  # seeds need not be the same bytes on every host, only valid on this one.
  # (The emulator's command line with "|" for ";", which a list would split.)
  string(REPLACE ";" "|" _emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
  set(_make_seeds ${CMAKE_COMMAND} -DMAKE_SEEDS=$<TARGET_FILE:fuzz_make_seeds> "-DEMULATOR=${_emulator}")
endif()

if(IWPGPE_FUZZ)
  set(IWPGPE_FUZZ_SECONDS 20 CACHE STRING "fuzz:<target>:run: -max_total_time of each fuzzer, s")
  set(IWPGPE_FUZZ_INPUT_TIMEOUT 10 CACHE STRING "fuzz:<target>:run: -timeout for one input, s")
  foreach(t IN LISTS IWPGPE_FUZZ_TARGETS)
    add_executable(${t} ${t}.cpp)
    target_link_libraries(${t} PRIVATE ${IWPGPE_FUZZ_LIBS_${t}})
    iwpgpe_host_target(${t})
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz:${t}:run
      COMMAND ${_make_seeds} -DFUZZER=$<TARGET_FILE:${t}> -DTARGET=${t}
        -DREGRESSIONS=${_regressions}/${t} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${t}
        -DSECONDS=${IWPGPE_FUZZ_SECONDS} -DTIMEOUT=${IWPGPE_FUZZ_INPUT_TIMEOUT}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
    math(EXPR _limit "${IWPGPE_FUZZ_SECONDS} + 120")
    set_tests_properties(fuzz:${t}:run PROPERTIES TIMEOUT ${_limit}
      FAIL_REGULAR_EXPRESSION "ERROR: AddressSanitizer;ERROR: LeakSanitizer;runtime error:;ERROR: libFuzzer;contract violated")
  endforeach()
elseif(IWPGPE_FUZZ_REPLAY)
  # fuzz:seeds writes the seeds of every target (a fixture: before the
  # corpus replays, which fail on an empty directory).
  set(_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
  add_test(NAME fuzz:seeds COMMAND ${_make_seeds} -DOUT=${_seeds} -P ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cmake)
  set_tests_properties(fuzz:seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
  foreach(t IN LISTS IWPGPE_FUZZ_TARGETS)
    set(exe ${t}_regression)
    add_executable(${exe} ${t}.cpp regression_main.cpp)
    target_link_libraries(${exe} PRIVATE ${IWPGPE_FUZZ_LIBS_${t}})
    iwpgpe_host_target(${exe})
    add_test(NAME fuzz:${t}:corpus COMMAND ${exe} ${_seeds}/${t})
    set_tests_properties(fuzz:${t}:corpus PROPERTIES FIXTURES_REQUIRED fuzz_seeds)
    add_test(NAME fuzz:${t}:regressions COMMAND ${exe} --allow-empty ${_regressions}/${t})
  endforeach()
endif()
