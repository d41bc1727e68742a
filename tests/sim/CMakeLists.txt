# tests/sim — physics sanity tests of sim/ and (IWPGPE_MUJOCO_CHECKS) its
# cross-checks against MuJoCo, plus two programs that are not tests: the
# benchmark (iwpgpe_sim_bench) and the README picture (iwpgpe_sim_render).
iwpgpe_add_test(sim_sanity
  SOURCES test_arm_sanity.cpp test_arm_fast_path.cpp
  LIBS iwpgpe::sim iwpgpe::tasks)

# The same for the arm plant (members out of the class in arm_plant.hpp and
# arm_dynamics.hpp): a user of ArmPlant<double> calls the iwpgpe::sim
# archive's step/reset/configure and ArmDynamics::forward; the canary's long double plant is not
# instantiated by sim/ and compiles them itself.
iwpgpe_add_extern_check(sim:extern_plant_not_recompiled sim:extern_plant_check_fails_for_a_local_scalar
  SOURCE extern_plant_user.cpp LIB iwpgpe::sim DEFINE IWPGPE_PLANT_SCALAR KEPT double LOCAL "long double"
  PATTERN "(ArmPlant<@V@>::(step|reset|configure)|ArmDynamics<@V@>::forward)\\(" CALLS 4)

if(IWPGPE_MUJOCO_CHECKS)
  find_package(mujoco REQUIRED)  # the models: iwpgpe::mujoco_models (targets/mujoco), built when MuJoCo is found
  if(NOT TARGET iwpgpe::mujoco_models)  # a build without targets/ (IWPGPE_BUILD_TARGETS=OFF)
    add_subdirectory(${PROJECT_SOURCE_DIR}/targets/mujoco ${PROJECT_BINARY_DIR}/targets/mujoco)
  endif()

  iwpgpe_add_test(sim_mujoco
    SOURCES test_arm_mujoco.cpp test_cart_pole_mujoco.cpp
    LIBS iwpgpe::mujoco_models)

  add_executable(iwpgpe_sim_bench bench_arm.cpp)
  target_link_libraries(iwpgpe_sim_bench PRIVATE iwpgpe::mujoco_models)
  iwpgpe_host_target(iwpgpe_sim_bench)

  if(TARGET iwpgpe::mujoco_render)
    add_executable(iwpgpe_sim_render render_arm.cpp)
    target_link_libraries(iwpgpe_sim_render PRIVATE iwpgpe::mujoco_render)
    iwpgpe_host_target(iwpgpe_sim_render)
  endif()
endif()
