# tests/control — the tick controller and its safety logic (the C ABI: tests/c_abi).
iwpgpe_add_test(control_unit
  SOURCES test_phase.cpp test_guard_homing.cpp test_tracking_monitor.cpp test_controller.cpp test_controller_safety.cpp
          test_exploration.cpp test_restore_disarm.cpp test_checks_cost_rewrite.cpp
  LIBS iwpgpe::iwpgpe)

# Exhaustive where the domain is small (issue 32): the phase function over
# every Phase byte × event combination; every float class in every input
# field and every clamp, through the real TickController in every phase.
iwpgpe_add_test(control_exhaustive
  SOURCES test_phase_exhaustive.cpp test_float_classes.cpp
  LIBS iwpgpe::iwpgpe)

# The mutants tests/mutation/mutate.py found surviving, killed (issue 32).
iwpgpe_add_test(control_mutant_killers
  SOURCES test_mutant_killers.cpp
  LIBS iwpgpe::iwpgpe)

# The paths the other tests leave (every branch of lib/include/iwpgpe/control/:
# the coverage check, cmake/Coverage.cmake).
iwpgpe_add_test(control_branches
  SOURCES test_branches_guard_config.cpp test_branches_tick.cpp
  LIBS iwpgpe::iwpgpe)

iwpgpe_add_no_alloc_test(control_no_alloc
  SOURCES test_no_alloc_control.cpp
  LIBS iwpgpe::iwpgpe iwpgpe::sim_loop)

if(TARGET iwpgpe::sim AND IWPGPE_LONG_TESTS)
  iwpgpe_add_test(control_learning
    SOURCES test_learning_sim.cpp
    LIBS iwpgpe::iwpgpe iwpgpe::sim_loop)
endif()

# Randomized property test against a reference model. Fixed seeds;
# IWPGPE_PROPERTY_CASES=<n> for a longer run. Counted allocations: linked
# with the allocation counter.
iwpgpe_add_no_alloc_test(control_property
  SOURCES test_property.cpp
  LIBS iwpgpe::iwpgpe)

# Fault injection in the simulated loop: every fault kind on the
# sim arm / cart-pole rig with the real TickController and the default learner.
if(TARGET iwpgpe::sim)
  iwpgpe_add_test(control_faults
    SOURCES test_fault_injection.cpp
    LIBS iwpgpe::iwpgpe iwpgpe::sim_loop)
endif()
