# iwpgpe-host-sim: learns the paper's tasks on the sim plants through the
# lib tick controller; CSV learning curves, an --evaluate mode, a --bench mode.
# Its command line is read with CLI11 (Debian's libcli11-dev, header-only).
find_package(CLI11 2.1 CONFIG REQUIRED)
add_executable(iwpgpe-host-sim main.cpp options.cpp resume.cpp)
target_link_libraries(iwpgpe-host-sim PRIVATE iwpgpe::iwpgpe iwpgpe::sim_loop iwpgpe::port_file iwpgpe_targets_common
  CLI11::CLI11)
iwpgpe_host_target(iwpgpe-host-sim)
install(TARGETS iwpgpe-host-sim RUNTIME DESTINATION bin)

# iwpgpe-host-sim-filmstrip: renders a reaching --trace file as a filmstrip
# PNG with MuJoCo's offscreen EGL renderer (the model and camera of
# sim/README's picture; targets/mujoco's iwpgpe::mujoco_render). Optional: built
# only when that library is (MuJoCo, EGL, OpenGL and zlib found).
if(TARGET iwpgpe::mujoco_render)
  add_executable(iwpgpe-host-sim-filmstrip filmstrip.cpp)
  target_link_libraries(iwpgpe-host-sim-filmstrip PRIVATE iwpgpe::iwpgpe iwpgpe::sim iwpgpe::mujoco_render)
  iwpgpe_host_target(iwpgpe-host-sim-filmstrip)
endif()
