# iwpgpe-cbi-controller: the tick controller against the CB-i over SocketCAN.
# controller_loop.hpp (one cycle, no real time) is also what tests/port's
# seam test drives.
add_library(iwpgpe_cbi_controller_loop INTERFACE)
target_include_directories(iwpgpe_cbi_controller_loop INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# The robot-side models (the arm's kinematics, the virtual cart-pole) come
# from iwpgpe::tasks; nothing of sim/ (its headers are not even on the path).
target_link_libraries(iwpgpe_cbi_controller_loop INTERFACE iwpgpe::iwpgpe iwpgpe::port)
# Its command line is read with CLI11 (Debian's libcli11-dev, header-only).
find_package(CLI11 2.1 CONFIG REQUIRED)
# main.cpp is the wiring: options.cpp reads the command line, session.hpp sets
# the run up, run_loop.hpp runs the real-time loop, summary.hpp prints the end.
add_executable(iwpgpe-cbi-controller main.cpp options.cpp)
target_link_libraries(iwpgpe-cbi-controller PRIVATE iwpgpe_cbi_controller_loop iwpgpe::port_socketcan iwpgpe::port_file
  iwpgpe_targets_common CLI11::CLI11)
iwpgpe_host_target(iwpgpe-cbi-controller)
install(TARGETS iwpgpe-cbi-controller RUNTIME DESTINATION bin)
