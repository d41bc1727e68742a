# tests/port/storage.cmake — the checkpoint stores: the RAM flash model, the
# two-slot NOR flash store (behaviour, the power-cut sweep, no heap), the run
# record stored in them and the Linux file store (behaviour, crash atomicity
# under SIGKILL). Included by tests/port/CMakeLists.txt.
iwpgpe_add_test(port_storage_ram_flash
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_storage_ram_flash.cpp LIBS iwpgpe::port)
iwpgpe_add_test(port_storage_two_slot
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_storage_two_slot.cpp LIBS iwpgpe::port)
iwpgpe_add_test(port_storage_power_cut
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_storage_power_cut.cpp LIBS iwpgpe::port)
iwpgpe_add_no_alloc_test(port_storage_no_alloc
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_storage_no_alloc.cpp LIBS iwpgpe::port)
# The run record (port/include/iwpgpe/port/run_record.hpp) both programs
# resume from: byte table, round trips, every refusal, cuts; no heap.
iwpgpe_add_test(port_run_record
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_run_record.cpp LIBS iwpgpe::port)
iwpgpe_add_no_alloc_test(port_run_record_no_alloc
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_run_record_no_alloc.cpp LIBS iwpgpe::port)

# The portable archive (codec, two-slot store, RAM flash) references no
# heap, exception or RTTI symbol.
add_test(NAME port:storage:link_check_no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVES=$<TARGET_FILE:iwpgpe_port>
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckNoHeapSymbols.cmake)

if(NOT TARGET iwpgpe::port_file)
  return()
endif()
set(_storage_dir ${CMAKE_CURRENT_BINARY_DIR}/storage)
file(MAKE_DIRECTORY ${_storage_dir})
iwpgpe_add_test(port_storage_file
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_storage_file.cpp LIBS iwpgpe::port_file)
iwpgpe_add_test(port_storage_file_crash
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_storage_file_crash.cpp LIBS iwpgpe::port_file)
target_compile_definitions(port_storage_file PRIVATE IWPGPE_STORAGE_TEST_DIR="${_storage_dir}")
target_compile_definitions(port_storage_file_crash PRIVATE IWPGPE_STORAGE_TEST_DIR="${_storage_dir}")
add_test(NAME port:storage:link_check_no_heap_symbols_file
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVES=$<TARGET_FILE:iwpgpe_port_file>
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckNoHeapSymbols.cmake)
