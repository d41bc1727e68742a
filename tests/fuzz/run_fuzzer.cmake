# run_fuzzer.cmake — one bounded libFuzzer run (ctest fuzz:<target>:run).
#   cmake -DMAKE_SEEDS=<fuzz_make_seeds> [-DEMULATOR=...] -DFUZZER=<exe> -DTARGET=<target>
#         -DREGRESSIONS=<dir> -DWORK=<dir> -DSECONDS=<s> -DTIMEOUT=<s> -P run_fuzzer.cmake
# Generates the seeds from the current code into WORK/seeds
# (make_seeds.cmake), copies TARGET's seeds and the kept regressions into
# WORK/corpus (the repository is never written), fuzzes for SECONDS, and
# fails on any crash, timeout, leak or sanitizer report (libFuzzer's exit
# code; the ctest also matches the reports' text). Crashing inputs are left
# in WORK/artifacts/ (see README.md: how to keep one as a regression).
foreach(v MAKE_SEEDS FUZZER TARGET REGRESSIONS WORK SECONDS TIMEOUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_fuzzer.cmake: -D${v}= missing")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/artifacts)
set(OUT ${WORK}/seeds)
include(${CMAKE_CURRENT_LIST_DIR}/make_seeds.cmake)
set(n 0)
foreach(dir ${OUT}/${TARGET} ${REGRESSIONS})
  file(GLOB files LIST_DIRECTORIES false ${dir}/*)
  if("${dir}" STREQUAL "${REGRESSIONS}")
    set(kind regressions)
  else()
    set(kind corpus)
  endif()
  foreach(f IN LISTS files)
    get_filename_component(name ${f} NAME)
    if(name MATCHES "^\\.")
      continue()
    endif()
    configure_file(${f} ${WORK}/corpus/${kind}-${name} COPYONLY)
    math(EXPR n "${n} + 1")
  endforeach()
endforeach()
message(STATUS "${n} seed and regression inputs; fuzzing for ${SECONDS} s")
execute_process(
  COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=${TIMEOUT} -rss_limit_mb=2048
          -print_final_stats=1 -artifact_prefix=${WORK}/artifacts/ ${WORK}/corpus
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "libFuzzer exited with ${rc}; inputs in ${WORK}/artifacts/")
endif()
