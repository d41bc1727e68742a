# cmake -DNM=<nm> -DOBJECTS="a.o;b.o" -DPATTERN=<regex> [-DMIN_CALLS=<n>] -P CheckCallsArchive.cmake
#
# Passes when the objects call at least MIN_CALLS (default 1) functions
# matching PATTERN (demangled) in another object — nm lists them as
# undefined (U) — and define none of them; fails otherwise, printing what
# it found (a function inlined whole is neither: MIN_CALLS catches it). core:extern_shape_not_recompiled.
if(NOT NM OR NOT OBJECTS OR NOT PATTERN)
  message(FATAL_ERROR "usage: cmake -DNM=nm -DOBJECTS=a.o;b.o -DPATTERN=regex -P CheckCallsArchive.cmake")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/NmLines.cmake)
if(NOT MIN_CALLS)
  set(MIN_CALLS 1)
endif()
set(undefined 0)
set(defined 0)
foreach(object IN LISTS OBJECTS)
  iwpgpe_nm_lines(lines ${object} -C)
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "${PATTERN}")
      continue()
    endif()
    if(line MATCHES "^ +U ")
      math(EXPR undefined "${undefined} + 1")
    else()
      message(SEND_ERROR "${object} defines: ${line}")
      math(EXPR defined "${defined} + 1")
    endif()
  endforeach()
endforeach()
if(defined GREATER 0 OR undefined LESS MIN_CALLS)
  message(FATAL_ERROR "${defined} definition(s) and ${undefined} call(s) to another object of ${PATTERN}: want 0 and at least ${MIN_CALLS}")
endif()
message(STATUS "${undefined} call(s) to another object of ${PATTERN}, no definition, in ${OBJECTS}")
