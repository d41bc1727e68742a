# tests/port/transport.cmake — the SocketCAN transport (port/src/socketcan_transport.cpp).
# Included by tests/port/CMakeLists.txt.
#
# port_socketcan               seam tests over socketpair(AF_UNIX, SOCK_SEQPACKET)
#   (port:socketcan:*)         (adopt()), plus open() failing cleanly where the
#                              kernel has no PF_CAN. Runs on any Linux host.
# iwpgpe-socketcan-selftest    the same checks against a real SocketCAN interface
#   (port:socketcan_selftest)  (default vcan0, mtu 72); exits 77 = skipped when
#                              PF_CAN or the interface does not exist.
if(NOT TARGET iwpgpe::port_socketcan)
  return()
endif()

iwpgpe_add_no_alloc_test(port_socketcan
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_socketcan.cpp
  LIBS iwpgpe::port_socketcan)

# UBSan's vptr check needs the typeinfo of SocketCanTransport, which the
# -fno-rtti library does not emit: off for the code that uses the class.
if(IWPGPE_SANITIZE)
  target_compile_options(port_socketcan PRIVATE -fno-sanitize=vptr)
endif()

# The transport's archive references no heap, exception or RTTI symbol.
iwpgpe_add_link_check(port:socketcan:link_check_no_heap_symbols iwpgpe_port_socketcan)

set(IWPGPE_SOCKETCAN_SELFTEST_INTERFACE "vcan0" CACHE STRING
  "SocketCAN interface the ctest entry port:socketcan_selftest uses")
add_executable(iwpgpe-socketcan-selftest ${CMAKE_CURRENT_LIST_DIR}/socketcan_selftest.cpp)
target_link_libraries(iwpgpe-socketcan-selftest PRIVATE iwpgpe::port_socketcan)
iwpgpe_host_target(iwpgpe-socketcan-selftest)
if(IWPGPE_SANITIZE)
  target_compile_options(iwpgpe-socketcan-selftest PRIVATE -fno-sanitize=vptr)
endif()
add_test(NAME port:socketcan_selftest
  COMMAND iwpgpe-socketcan-selftest ${IWPGPE_SOCKETCAN_SELFTEST_INTERFACE})
set_tests_properties(port:socketcan_selftest PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
