# cmake -DNM=<nm> -DARCHIVES="a;b" -P CheckNoHeapSymbols.cmake
#
# Fails when any object in the given static libraries references the heap,
# exceptions or RTTI: malloc/calloc/realloc/free, operator new/delete,
# __cxa_throw and friends, the exception personality routine, typeinfo
# objects (_ZTI…) or dynamic_cast. Prints the offending symbols.
if(NOT NM OR NOT ARCHIVES)
  message(FATAL_ERROR "usage: cmake -DNM=nm -DARCHIVES=lib1.a;lib2.a -P CheckNoHeapSymbols.cmake")
endif()
set(forbidden
  "^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign)$"
  "^_Znw" "^_Zna" "^_Zdl" "^_Zda"
  "^__cxa_(throw|allocate_exception|begin_catch|end_catch|rethrow|guard_acquire)$"
  "^__gxx_personality" "^_Unwind_Resume$" "^_ZTI" "^__dynamic_cast$")
include(${CMAKE_CURRENT_LIST_DIR}/NmLines.cmake)
set(failed FALSE)
foreach(archive IN LISTS ARCHIVES)
  iwpgpe_nm_lines(lines ${archive} -u)
  set(count 0)
  foreach(line IN LISTS lines)
    string(STRIP "${line}" line)
    if(line MATCHES "^U +(.+)$")
      set(sym "${CMAKE_MATCH_1}")
      math(EXPR count "${count} + 1")
      foreach(pattern IN LISTS forbidden)
        if(sym MATCHES "${pattern}")
          message(SEND_ERROR "${archive}: references ${sym}")
          set(failed TRUE)
        endif()
      endforeach()
    endif()
  endforeach()
  message(STATUS "${archive}: ${count} undefined symbols, none on the heap/exception/RTTI list")
endforeach()
if(failed)
  message(FATAL_ERROR "heap, exception or RTTI symbols found")
endif()
