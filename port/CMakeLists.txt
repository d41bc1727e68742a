# port/ — the CB-i bus port and the checkpoint storage. Depends on
# iwpgpe::core only (the shared build settings; iwpgpe/status.hpp,
# iwpgpe/crc32.hpp and iwpgpe/checkpoint.hpp).
#
# iwpgpe::port            the CAN frame, the transport interface and the CB-i
#                         protocol codec; the checkpoint store interface, the
#                         two-slot NOR flash store, the RAM flash model and
#                         the run record (host-sim and the CAN controller):
#                         portable, heap-free, no OS header (built for
#                         microcontrollers too).
# iwpgpe::port_socketcan  the SocketCAN transport (Linux hosts only).
# iwpgpe::port_file       the file checkpoint store (Linux hosts only).
add_library(iwpgpe_port STATIC src/cbi_codec.cpp src/two_slot_store.cpp src/ram_flash.cpp src/storage_templates.cpp
  src/run_record.cpp)
add_library(iwpgpe::port ALIAS iwpgpe_port)
iwpgpe_embedded_target(iwpgpe_port)
target_include_directories(iwpgpe_port PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(iwpgpe_port PUBLIC iwpgpe::core)

if(IWPGPE_HOST AND CMAKE_SYSTEM_NAME STREQUAL "Linux" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/socketcan_transport.cpp)
  add_library(iwpgpe_port_socketcan STATIC src/socketcan_transport.cpp)
  add_library(iwpgpe::port_socketcan ALIAS iwpgpe_port_socketcan)
  iwpgpe_embedded_target(iwpgpe_port_socketcan)
  target_link_libraries(iwpgpe_port_socketcan PUBLIC iwpgpe::port)
endif()

if(IWPGPE_HOST AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_library(iwpgpe_port_file STATIC src/file_store.cpp)
  add_library(iwpgpe::port_file ALIAS iwpgpe_port_file)
  iwpgpe_embedded_target(iwpgpe_port_file)
  target_link_libraries(iwpgpe_port_file PUBLIC iwpgpe::port)
endif()
