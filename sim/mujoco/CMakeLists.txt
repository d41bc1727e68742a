# sim/mujoco — host tooling around MuJoCo, outside iwpgpe::sim (whose plants
# never see MuJoCo) and outside its embedded rules (these allocate):
#
#   iwpgpe::sim_mujoco  MJCF models built from sim/'s parameter sets, loaded
#                       from memory (the MuJoCo cross-checks in tests/sim, the
#                       benchmark, the renderers); built when MuJoCo is found
#   iwpgpe::sim_mujoco_render
#                       headless EGL + MuJoCo offscreen rendering and a PNG
#                       writer (iwpgpe-host-sim-filmstrip, tests/sim's iwpgpe_sim_render);
#                       built when MuJoCo, EGL, OpenGL and zlib are found
find_package(mujoco QUIET)
if(NOT mujoco_FOUND)
  return()
endif()
add_library(iwpgpe_sim_mujoco STATIC src/mujoco_models.cpp)
add_library(iwpgpe::sim_mujoco ALIAS iwpgpe_sim_mujoco)
target_include_directories(iwpgpe_sim_mujoco PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iwpgpe_sim_mujoco PUBLIC iwpgpe::sim iwpgpe::tasks mujoco::mujoco)
iwpgpe_host_target(iwpgpe_sim_mujoco)

find_package(ZLIB QUIET)
find_library(IWPGPE_EGL_LIBRARY EGL)
find_library(IWPGPE_GL_LIBRARY OpenGL)
if(ZLIB_FOUND AND IWPGPE_EGL_LIBRARY AND IWPGPE_GL_LIBRARY)
  add_library(iwpgpe_sim_mujoco_render STATIC src/offscreen_render.cpp)
  add_library(iwpgpe::sim_mujoco_render ALIAS iwpgpe_sim_mujoco_render)
  target_link_libraries(iwpgpe_sim_mujoco_render PUBLIC iwpgpe_sim_mujoco ZLIB::ZLIB
    ${IWPGPE_EGL_LIBRARY} ${IWPGPE_GL_LIBRARY})
  iwpgpe_host_target(iwpgpe_sim_mujoco_render)
endif()
