# tests/fuzz — libFuzzer targets, one per input path (README.md here):
#   fuzz_cbi_decode        the CB-i CAN codec (port/)
#   fuzz_c_abi_input       the C ABI's input path (iwpgpe_c/iwpgpe.h)
#   fuzz_checkpoint_load   the learners' and the C ABI's checkpoint loaders
# Each target is one LLVMFuzzerTestOneInput that asserts the contracts.
#
# The `fuzz` preset (clang, IWPGPE_FUZZ=ON): each target linked with
# -fsanitize=fuzzer (ASan + UBSan everywhere, the libraries instrumented
# with -fsanitize=fuzzer-no-link by the top-level CMakeLists), and one
# ctest per target, fuzz:<target>:run, that fuzzes for
# IWPGPE_FUZZ_SECONDS from a scratch copy of the seed corpus and the kept
# regressions (run_fuzzer.cmake).
# Every other host build: the same sources linked with regression_main.cpp,
# and the ctests fuzz:<target>:corpus and fuzz:<target>:regressions run
# every file of corpus/<target>/ and regressions/<target>/ through it.
set(IWPGPE_FUZZ_TARGETS fuzz_cbi_decode fuzz_c_abi_input fuzz_checkpoint_load)
set(IWPGPE_FUZZ_LIBS_fuzz_cbi_decode iwpgpe::port)
set(IWPGPE_FUZZ_LIBS_fuzz_c_abi_input iwpgpe::iwpgpe)
set(IWPGPE_FUZZ_LIBS_fuzz_checkpoint_load iwpgpe::iwpgpe)

set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(_regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions)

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
      COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${t}> -DCORPUS=${_corpus}/${t}
        -DREGRESSIONS=${_regressions}/${t} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${t}
        -DSECONDS=${IWPGPE_FUZZ_SECONDS} -DTIMEOUT=${IWPGPE_FUZZ_INPUT_TIMEOUT}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
    math(EXPR _limit "${IWPGPE_FUZZ_SECONDS} + 120")
    set_tests_properties(fuzz:${t}:run PROPERTIES TIMEOUT ${_limit}
      FAIL_REGULAR_EXPRESSION "ERROR: AddressSanitizer;ERROR: LeakSanitizer;runtime error:;ERROR: libFuzzer;contract violated")
  endforeach()
elseif(IWPGPE_FUZZ_REPLAY)
  foreach(t IN LISTS IWPGPE_FUZZ_TARGETS)
    set(exe ${t}_regression)
    add_executable(${exe} ${t}.cpp regression_main.cpp)
    target_link_libraries(${exe} PRIVATE ${IWPGPE_FUZZ_LIBS_${t}})
    iwpgpe_host_target(${exe})
    add_test(NAME fuzz:${t}:corpus COMMAND ${exe} ${_corpus}/${t})
    add_test(NAME fuzz:${t}:regressions COMMAND ${exe} --allow-empty ${_regressions}/${t})
  endforeach()

  # The seed corpus is generated (make_seeds.cpp); this test regenerates it
  # into the build tree and fails if the committed one differs, e.g. after
  # a change to a target's input format or to the checkpoint layout:
  # re-run `<build>/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus` then.
  # Host builds only: the checkpoint seeds are trained learners, and another
  # libm (aarch64) may round a sin/exp/log differently.
  if(NOT CMAKE_CROSSCOMPILING)
    add_executable(fuzz_make_seeds make_seeds.cpp)
    target_link_libraries(fuzz_make_seeds PRIVATE iwpgpe::iwpgpe iwpgpe::port)
    iwpgpe_host_target(fuzz_make_seeds)
    set(_fresh ${CMAKE_CURRENT_BINARY_DIR}/fresh-corpus)
    add_test(NAME fuzz:seeds_up_to_date
      COMMAND sh -c "rm -rf '${_fresh}' && '$<TARGET_FILE:fuzz_make_seeds>' '${_fresh}' && diff -r '${_fresh}' '${_corpus}'")
  endif()
endif()
