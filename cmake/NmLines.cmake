# include()d by the nm checks (CheckNoHeapSymbols, CheckCallsArchive):
# iwpgpe_nm_lines(<out-list> <file> <nm option>...) runs ${NM} on <file> and
# returns its output as a list of lines; a failing nm stops the script.
function(iwpgpe_nm_lines out file)
  execute_process(COMMAND ${NM} ${ARGN} ${file} OUTPUT_VARIABLE text RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${file}")
  endif()
  string(REPLACE "\n" ";" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()
