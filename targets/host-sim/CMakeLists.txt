# iwpgpe-host-sim: learns the paper's tasks on the sim plants through the
# lib tick controller; CSV learning curves, an --evaluate mode, a --bench mode.
# Its command line is read with CLI11 (Debian's libcli11-dev, header-only).
find_package(CLI11 2.1 CONFIG REQUIRED)
add_executable(iwpgpe-host-sim main.cpp options.cpp resume.cpp)
target_link_libraries(iwpgpe-host-sim PRIVATE iwpgpe::iwpgpe iwpgpe::sim iwpgpe::port_file iwpgpe_targets_common
  CLI11::CLI11)
iwpgpe_host_target(iwpgpe-host-sim)
install(TARGETS iwpgpe-host-sim RUNTIME DESTINATION bin)

# iwpgpe-host-sim-filmstrip: renders a reaching --trace file as a filmstrip
# PNG with MuJoCo's offscreen EGL renderer (the model of sim/README's
# picture, from tests/sim/mujoco_models.cpp). Optional: built only when
# MuJoCo, EGL, OpenGL and zlib are found.
find_package(mujoco QUIET)
find_package(ZLIB QUIET)
find_library(IWPGPE_EGL_LIBRARY EGL)
find_library(IWPGPE_GL_LIBRARY OpenGL)
if(mujoco_FOUND AND ZLIB_FOUND AND IWPGPE_EGL_LIBRARY AND IWPGPE_GL_LIBRARY)
  add_executable(iwpgpe-host-sim-filmstrip filmstrip.cpp ${PROJECT_SOURCE_DIR}/tests/sim/mujoco_models.cpp)
  target_include_directories(iwpgpe-host-sim-filmstrip PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
  target_link_libraries(iwpgpe-host-sim-filmstrip PRIVATE iwpgpe::iwpgpe iwpgpe::sim mujoco::mujoco ZLIB::ZLIB
    ${IWPGPE_EGL_LIBRARY} ${IWPGPE_GL_LIBRARY})
  iwpgpe_host_target(iwpgpe-host-sim-filmstrip)
endif()
