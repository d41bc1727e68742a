# targets/mujoco — host tooling around MuJoCo, outside iwpgpe::sim (whose plants
# never see MuJoCo) and outside its embedded rules (these allocate):
#
#   iwpgpe::mujoco_models  MJCF models built from sim/'s parameter sets, loaded
#                       from memory (the MuJoCo cross-checks in tests/sim, the
#                       benchmark, the renderers); built when MuJoCo is found
#   iwpgpe::mujoco_render
#                       headless EGL + MuJoCo offscreen rendering and a PNG
#                       writer (iwpgpe-host-sim-filmstrip, tests/sim's iwpgpe_sim_render);
#                       built when MuJoCo, EGL, OpenGL and zlib are found
find_package(mujoco QUIET)
if(NOT mujoco_FOUND)
  return()
endif()
add_library(iwpgpe_mujoco_models STATIC src/mujoco_models.cpp)
add_library(iwpgpe::mujoco_models ALIAS iwpgpe_mujoco_models)
target_include_directories(iwpgpe_mujoco_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iwpgpe_mujoco_models PUBLIC iwpgpe::sim iwpgpe::tasks mujoco::mujoco)
iwpgpe_host_target(iwpgpe_mujoco_models)

find_package(ZLIB QUIET)
find_library(IWPGPE_EGL_LIBRARY EGL)
find_library(IWPGPE_GL_LIBRARY OpenGL)
if(ZLIB_FOUND AND IWPGPE_EGL_LIBRARY AND IWPGPE_GL_LIBRARY)
  add_library(iwpgpe_mujoco_render STATIC src/offscreen_render.cpp)
  add_library(iwpgpe::mujoco_render ALIAS iwpgpe_mujoco_render)
  target_link_libraries(iwpgpe_mujoco_render PUBLIC iwpgpe_mujoco_models ZLIB::ZLIB
    ${IWPGPE_EGL_LIBRARY} ${IWPGPE_GL_LIBRARY})
  iwpgpe_host_target(iwpgpe_mujoco_render)
endif()
