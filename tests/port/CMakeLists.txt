# tests/port — the CB-i protocol codec, the SocketCAN transport, the
# controller ↔ virtual robot loop over a socketpair seam and the checkpoint
# stores. Each part keeps its rules in its own file.
# (IWPGPE_TEST_AREAS: "port" for all of them, "port/<part>" for one.)
foreach(part codec transport loop storage)
  if("port" IN_LIST IWPGPE_TEST_AREAS OR "port/${part}" IN_LIST IWPGPE_TEST_AREAS)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake OPTIONAL)
  endif()
endforeach()

# iwpgpe-cbi-controller's command line: bad ones exit 2 before the bus is
# touched, with strict_number.hpp's number rules. A second.
if(TARGET iwpgpe-cbi-controller)
  iwpgpe_runner(iwpgpe-cbi-controller cbi_controller)
  add_test(NAME port:cbi-controller-command-line
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cbi_controller_command_line.sh ${cbi_controller})
  set_tests_properties(port:cbi-controller-command-line PROPERTIES TIMEOUT 120)

  # Its checkpoint step (run_loop.hpp's offer_checkpoint): a failed learner
  # serialisation offers nothing stale and is counted in the summary.
  iwpgpe_add_test(port_cbi_checkpoint_offer
    SOURCES test_cbi_checkpoint_offer.cpp
    LIBS iwpgpe_cbi_controller_loop iwpgpe::port_file iwpgpe::port_socketcan iwpgpe_targets_common)
  set(_offer_dir ${CMAKE_CURRENT_BINARY_DIR}/checkpoint-offer)
  file(MAKE_DIRECTORY ${_offer_dir})
  target_compile_definitions(port_cbi_checkpoint_offer PRIVATE IWPGPE_CHECKPOINT_OFFER_TEST_DIR="${_offer_dir}")
endif()
