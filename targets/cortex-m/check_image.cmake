# cmake -DNM=arm-none-eabi-nm -DIMAGE=x.elf [-DFORBID=regex] -P check_image.cmake
#
# Fails if the linked firmware image contains (defines or references) any
# heap, exception or RTTI symbol: malloc/free and newlib's reentrant
# _malloc_r/_free_r, _sbrk, operator new/delete, __cxa_throw,
# __cxa_allocate_exception and the rest of the C++ exception runtime,
# typeinfo objects, and any symbol matching FORBID (e.g. "CartPole" for a
# reaching-only image; mangled names hold the identifiers verbatim).
# Prints the image's symbol count and any offender.
if(NOT NM OR NOT IMAGE)
  message(FATAL_ERROR "usage: cmake -DNM=nm -DIMAGE=image.elf -P check_image.cmake")
endif()
execute_process(COMMAND ${NM} ${IMAGE} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} failed on ${IMAGE}")
endif()
set(forbidden
  "^_?(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign)$"
  "^_(malloc|calloc|realloc|free|memalign)_r$" "^_?_sbrk(_r)?$" "^end$"
  "^_Znw" "^_Zna" "^_Zdl" "^_Zda"
  "^__cxa_(throw|allocate_exception|free_exception|begin_catch|end_catch|rethrow|guard_acquire|atexit)$"
  "^__gxx_personality" "^_Unwind_" "^__aeabi_unwind_cpp_pr" "^_ZTI" "^__dynamic_cast$")
if(FORBID)
  list(APPEND forbidden "${FORBID}")
endif()
string(REPLACE "\n" ";" lines "${out}")
set(count 0)
set(failed FALSE)
foreach(line IN LISTS lines)
  if(line MATCHES "^[0-9a-fA-F ]* ([A-Za-z]) (.+)$")
    set(sym "${CMAKE_MATCH_2}")
    math(EXPR count "${count} + 1")
    foreach(pattern IN LISTS forbidden)
      if(sym MATCHES "${pattern}")
        message(SEND_ERROR "${IMAGE}: contains ${sym} (${CMAKE_MATCH_1})")
        set(failed TRUE)
      endif()
    endforeach()
  endif()
endforeach()
if(count EQUAL 0)
  message(FATAL_ERROR "${IMAGE}: no symbols read")
endif()
if(failed)
  message(FATAL_ERROR "forbidden symbols in the image (heap, exception, RTTI or FORBID)")
endif()
message(STATUS "${IMAGE}: ${count} symbols, none on the heap/exception/RTTI list")
