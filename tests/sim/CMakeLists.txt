# tests/sim — physics sanity tests of sim/ and (IWPGPE_MUJOCO_CHECKS) its
# cross-checks against MuJoCo, plus two programs that are not tests: the
# benchmark (iwpgpe_sim_bench) and the README picture (iwpgpe_sim_render).
iwpgpe_add_test(sim_sanity
  SOURCES test_arm_sanity.cpp test_arm_fast_path.cpp
  LIBS iwpgpe::sim iwpgpe::tasks)

if(IWPGPE_MUJOCO_CHECKS)
  find_package(mujoco REQUIRED)  # the models: iwpgpe::sim_mujoco (sim/mujoco), built when MuJoCo is found

  iwpgpe_add_test(sim_mujoco
    SOURCES test_arm_mujoco.cpp test_cart_pole_mujoco.cpp
    LIBS iwpgpe::sim_mujoco)

  add_executable(iwpgpe_sim_bench bench_arm.cpp)
  target_link_libraries(iwpgpe_sim_bench PRIVATE iwpgpe::sim_mujoco)
  iwpgpe_host_target(iwpgpe_sim_bench)

  if(TARGET iwpgpe::sim_mujoco_render)
    add_executable(iwpgpe_sim_render render_arm.cpp)
    target_link_libraries(iwpgpe_sim_render PRIVATE iwpgpe::sim_mujoco_render)
    iwpgpe_host_target(iwpgpe_sim_render)
  endif()
endif()
