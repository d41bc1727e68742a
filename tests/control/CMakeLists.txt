# tests/control — the tick controller, its safety logic and the C ABI.
iwpgpe_add_test(test_control
  SOURCES test_phase.cpp test_guard_homing.cpp test_tracking_monitor.cpp test_controller.cpp test_controller_safety.cpp
          test_exploration.cpp
  LIBS iwpgpe::iwpgpe)

# The C ABI's contract from C++ (failed init, NULL and garbage arguments,
# defaults equal to the C++ defaults field by field).
# iwpgpe_save / iwpgpe_load: round trip, continuation, refusals.
iwpgpe_add_test(test_control_c_abi_checkpoint
  SOURCES test_c_abi_checkpoint.cpp
  LIBS iwpgpe::iwpgpe)

iwpgpe_add_test(test_control_c_abi_contract
  SOURCES test_c_abi_contract.cpp
  LIBS iwpgpe::iwpgpe)
target_compile_definitions(test_control_c_abi_contract PRIVATE
  IWPGPE_PROJECT_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  IWPGPE_PROJECT_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  IWPGPE_PROJECT_VERSION_PATCH=${PROJECT_VERSION_PATCH})

iwpgpe_add_no_alloc_test(test_control_no_alloc
  SOURCES test_no_alloc_control.cpp
  LIBS iwpgpe::iwpgpe iwpgpe::sim_loop)

# The C ABI from C99, strict: the header must compile as C and the test
# drives the library through it alone.
add_executable(test_c_abi test_c_abi.c)
set_target_properties(test_c_abi PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  LINKER_LANGUAGE CXX)
target_compile_options(test_c_abi PRIVATE $<$<COMPILE_LANGUAGE:C>:-std=c99 -Wall -Wextra -pedantic -Werror>)
target_link_libraries(test_c_abi PRIVATE iwpgpe::iwpgpe m)
add_test(NAME control:c_abi COMMAND test_c_abi)
# The reaching-only archive: the same header, cart-pole refused.
add_executable(test_c_abi_reaching_only test_c_abi_reaching_only.c)
set_target_properties(test_c_abi_reaching_only PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  LINKER_LANGUAGE CXX)
target_compile_options(test_c_abi_reaching_only PRIVATE $<$<COMPILE_LANGUAGE:C>:-std=c99 -Wall -Wextra -pedantic -Werror>)
target_link_libraries(test_c_abi_reaching_only PRIVATE iwpgpe::c_reaching iwpgpe::control iwpgpe::tasks iwpgpe::core)
add_test(NAME control:c_abi_reaching_only COMMAND test_c_abi_reaching_only)

if(TARGET iwpgpe::sim AND IWPGPE_LONG_TESTS)
  iwpgpe_add_test(test_control_learning
    SOURCES test_learning_sim.cpp
    LIBS iwpgpe::iwpgpe iwpgpe::sim_loop)
endif()

# Randomized property test against a reference model. Fixed seeds;
# IWPGPE_PROPERTY_CASES=<n> for a longer run. Counted allocations: linked
# with the allocation counter.
iwpgpe_add_no_alloc_test(test_control_property
  SOURCES test_property.cpp
  LIBS iwpgpe::iwpgpe)

# Fault injection in the simulated loop: every fault kind on the
# sim arm / cart-pole rig with the real TickController and the default learner.
if(TARGET iwpgpe::sim)
  iwpgpe_add_test(test_control_faults
    SOURCES test_fault_injection.cpp
    LIBS iwpgpe::iwpgpe iwpgpe::sim_loop)
endif()
