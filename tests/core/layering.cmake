# tests/core/layering.cmake — lib/'s layers hold (lib/CMakeLists.txt):
#
#   core:layering_includes        no #include in lib/ crosses a layer, and lib/
#                                 includes nothing of sim/, port/, targets/
#                                 (cmake/CheckLayerIncludes.cmake)
#   core:layering_symbols         no archive needs a symbol that only a part it
#                                 may not use (or sim/, port/) defines
#                                 (cmake/CheckLayerSymbols.cmake, nm)
#   core:layering_*_detects_*     each check fails on a planted violation.
# The link tests proper are the consumer's consumer_<part> programs
# (core:install_and_find_package), each linking one part alone.
add_test(NAME core:layering_includes
  COMMAND ${CMAKE_COMMAND} -DLIB_DIR=${PROJECT_SOURCE_DIR}/lib
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayerIncludes.cmake)
add_test(NAME core:layering_includes_detects_control_including_tasks
  COMMAND ${CMAKE_COMMAND} -DLIB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/layering/canary_lib
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayerIncludes.cmake)
set_tests_properties(core:layering_includes_detects_control_including_tasks PROPERTIES WILL_FAIL TRUE)

set(_outside "")
foreach(t iwpgpe_sim iwpgpe_port iwpgpe_port_socketcan iwpgpe_port_file)
  if(TARGET ${t})
    list(APPEND _outside "$<TARGET_FILE:${t}>")
  endif()
endforeach()
list(JOIN _outside "," _outside)
set(_parts
  -DPARTS=core,tasks,control,c
  -DARCHIVE_core=$<TARGET_FILE:iwpgpe_core> -DUSES_core=
  -DARCHIVE_tasks=$<TARGET_FILE:iwpgpe_tasks> -DUSES_tasks=core
  -DUSES_control=core
  -DARCHIVE_c=$<TARGET_FILE:iwpgpe_c> -DUSES_c=core,tasks,control)
add_test(NAME core:layering_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} ${_parts} -DARCHIVE_control=$<TARGET_FILE:iwpgpe_control>
          -DOUTSIDE=${_outside} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayerSymbols.cmake)

# A "control" archive that calls into the tasks: the symbol check must fail.
add_library(iwpgpe_layering_canary STATIC layering/control_calls_tasks.cpp)
target_link_libraries(iwpgpe_layering_canary PRIVATE iwpgpe::tasks)
add_test(NAME core:layering_symbols_detects_control_calling_tasks
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} ${_parts} -DARCHIVE_control=$<TARGET_FILE:iwpgpe_layering_canary>
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayerSymbols.cmake)
set_tests_properties(core:layering_symbols_detects_control_calling_tasks PROPERTIES WILL_FAIL TRUE)
