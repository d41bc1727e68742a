# tests/port/storage.cmake — the checkpoint stores: the RAM flash model, the
# two-slot NOR flash store (behaviour, the power-cut sweep, no heap), the run
# record stored in them (port/include/iwpgpe/port/run_record.hpp, which both
# programs resume from: byte table, round trips, every refusal, cuts; no
# heap) and the Linux file store (behaviour, crash atomicity under SIGKILL).
# Included by tests/port/CMakeLists.txt. port_<suite> is built from
# test_<suite>.cpp.
foreach(suite storage_ram_flash storage_two_slot storage_power_cut run_record)
  iwpgpe_add_test(port_${suite} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_${suite}.cpp LIBS iwpgpe::port)
endforeach()
foreach(suite storage_no_alloc run_record_no_alloc)
  iwpgpe_add_no_alloc_test(port_${suite} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_${suite}.cpp LIBS iwpgpe::port)
endforeach()

# The portable archive (codec, two-slot store, RAM flash) references no
# heap, exception or RTTI symbol.
iwpgpe_add_link_check(port:storage:link_check_no_heap_symbols iwpgpe_port)

if(NOT TARGET iwpgpe::port_file)
  return()
endif()
set(_storage_dir ${CMAKE_CURRENT_BINARY_DIR}/storage)
file(MAKE_DIRECTORY ${_storage_dir})
foreach(suite storage_file storage_file_crash)
  iwpgpe_add_test(port_${suite} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_${suite}.cpp LIBS iwpgpe::port_file)
  target_compile_definitions(port_${suite} PRIVATE IWPGPE_STORAGE_TEST_DIR="${_storage_dir}")
endforeach()
iwpgpe_add_link_check(port:storage:link_check_no_heap_symbols_file iwpgpe_port_file)
