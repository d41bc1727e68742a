# Host programs (not firmware). Each links the same lib/ tick controller the
# robot runs; sim/ provides the plants. common/: small helpers they share.
add_subdirectory(common)
# Host tooling around MuJoCo (MJCF model builder, offscreen renderer): it
# allocates, so it lives here, not in sim/; optional (MuJoCo found).
if(TARGET iwpgpe::sim)
  add_subdirectory(mujoco)
endif()
if(TARGET iwpgpe::sim AND IWPGPE_BUILD_HOST_SIM)
  add_subdirectory(host-sim)
endif()
# The Python module iwpgpe: the learner and the tasks of host-sim (whose
# episode runner it shares), when Python 3 and pybind11 are found.
if(TARGET iwpgpe-host-sim AND IWPGPE_BUILD_PYTHON AND NOT CMAKE_CROSSCOMPILING AND NOT IWPGPE_SANITIZE)
  add_subdirectory(python)
endif()
# The CB-i on CAN (port/PROTOCOL.md): the robot-side controller process and
# the simulated robot behind the same protocol. Linux only (SocketCAN).
if(TARGET iwpgpe::port_socketcan AND TARGET iwpgpe::sim)
  add_subdirectory(cbi-controller)
  add_subdirectory(virtual-cbi)
endif()

# Nothing shipped compiles or includes a file of tests/ (checked at configure time).
include(IwpgpeNoTestSources)
iwpgpe_no_test_sources(${CMAKE_CURRENT_SOURCE_DIR})
