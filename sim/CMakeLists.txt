# iwpgpe::sim — host/target plant simulation (CB-i-like arm, Wii cart-pole).
# Depends on iwpgpe::core (status vocabulary, Eigen settings), iwpgpe::tasks (the
# arm's kinematic model and the virtual cart-pole, which the robot-side controller
# shares) and Eigen only; never on MuJoCo (the MuJoCo cross-checks live in tests/sim).
add_library(iwpgpe_sim STATIC src/instantiations.cpp)
add_library(iwpgpe::sim ALIAS iwpgpe_sim)
iwpgpe_embedded_target(iwpgpe_sim)
target_include_directories(iwpgpe_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC so every user agrees with lib/ on EIGEN_MAX_STATIC_ALIGN_BYTES=0, EIGEN_DONT_VECTORIZE
# and -ffp-contract=off.
target_link_libraries(iwpgpe_sim PUBLIC iwpgpe::tasks iwpgpe::core Eigen3::Eigen)

# iwpgpe::sim_loop — header-only simulated_loop.hpp: the sim plants in closed
# loop with lib's tick controller (host-sim's loop, the fault tests' loop).
# Uses iwpgpe::control besides the plants; iwpgpe_sim itself does not.
add_library(iwpgpe_sim_loop INTERFACE)
add_library(iwpgpe::sim_loop ALIAS iwpgpe_sim_loop)
target_link_libraries(iwpgpe_sim_loop INTERFACE iwpgpe::sim iwpgpe::control)

include(IwpgpeNoTestSources)
iwpgpe_no_test_sources(${CMAKE_CURRENT_SOURCE_DIR})
