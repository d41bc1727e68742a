# make_seeds.cmake — the generated seed corpus (CMakeLists.txt here):
#   cmake -DMAKE_SEEDS=<fuzz_make_seeds> [-DEMULATOR=<cmd|args>] -DOUT=<dir> -P make_seeds.cmake
# Empties OUT, then writes OUT/<target>/<seed> for every fuzz target, and
# fails unless every target got seeds. Included by run_fuzzer.cmake.
foreach(v MAKE_SEEDS OUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "make_seeds.cmake: -D${v}= missing")
  endif()
endforeach()
string(REPLACE "|" ";" _emulator "${EMULATOR}")
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${_emulator} ${MAKE_SEEDS} ${OUT} RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "fuzz_make_seeds exited with ${_rc}")
endif()
foreach(_t fuzz_cbi_decode fuzz_c_abi_input fuzz_checkpoint_load)
  file(GLOB _seeds LIST_DIRECTORIES false ${OUT}/${_t}/*)
  list(LENGTH _seeds _n)
  if(_n EQUAL 0)
    message(FATAL_ERROR "fuzz_make_seeds wrote no seeds for ${_t}")
  endif()
  message(STATUS "${_t}: ${_n} seeds in ${OUT}/${_t}")
endforeach()
