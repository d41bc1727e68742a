iwpgpe_add_test(core_tests
  SOURCES test_rng.cpp test_ring_buffer.cpp test_gaussian.cpp
          test_pgpe_estimator.cpp test_pgpe_learner.cpp test_reinforce.cpp
  LIBS iwpgpe::iwpgpe)
