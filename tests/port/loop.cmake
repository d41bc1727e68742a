# The controller loop against the virtual robot over a socketpair seam
# carrying struct canfd_frame datagrams (the SocketCAN transport's adopt()):
# learning for a few updates, and the safe stop / resumption on an outage.
if(TARGET iwpgpe_cbi_controller_loop AND TARGET iwpgpe_virtual_robot)
  iwpgpe_add_test(port_cbi_loop
    SOURCES test_cbi_loop.cpp
    LIBS iwpgpe_cbi_controller_loop iwpgpe_virtual_robot iwpgpe::port_socketcan)
endif()

# The two processes themselves, in real time, over a socketpair seam
# (--seam-fd): learning, a frozen robot (safe stop + resumption), SIGTERM.
if(TARGET iwpgpe-cbi-controller AND TARGET iwpgpe-virtual-cbi)
  iwpgpe_runner(iwpgpe-cbi-controller _controller)
  iwpgpe_runner(iwpgpe-virtual-cbi _robot)
  add_test(NAME port:process_seam
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/process_seam.py
      ${_controller} ${_robot} ${CMAKE_CURRENT_BINARY_DIR}/process-seam)
  set_tests_properties(port:process_seam PROPERTIES TIMEOUT 300 RUN_SERIAL ON)
endif()

# --resume after a finished run: "already reached", nothing run, files
# unchanged; a larger --updates goes on from there. Lockstep, no real time
# (no SCHED_FIFO, no deadlines): both checkpoint modes, with and without the
# mean-policy trials, about 10 s in all.
if(TARGET iwpgpe-cbi-controller AND TARGET iwpgpe-virtual-cbi)
  add_test(NAME port:cbi-controller-resume-done
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cbi_resume_done.py
      ${_controller} ${_robot} ${CMAKE_CURRENT_BINARY_DIR}/resume-done)
  set_tests_properties(port:cbi-controller-resume-done PROPERTIES TIMEOUT 300)
endif()
