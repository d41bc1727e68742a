# iwpgpe-virtual-cbi: the sim arm behind the CB-i CAN protocol.
add_library(iwpgpe_virtual_robot INTERFACE)
target_include_directories(iwpgpe_virtual_robot INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iwpgpe_virtual_robot INTERFACE iwpgpe::iwpgpe iwpgpe::sim iwpgpe::port)
add_executable(iwpgpe-virtual-cbi main.cpp)
target_link_libraries(iwpgpe-virtual-cbi PRIVATE iwpgpe_virtual_robot iwpgpe::port_socketcan iwpgpe_targets_common)
iwpgpe_host_target(iwpgpe-virtual-cbi)
install(TARGETS iwpgpe-virtual-cbi RUNTIME DESTINATION bin)
