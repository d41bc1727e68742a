iwpgpe_add_test(core_tests
  SOURCES test_rng.cpp test_ring_buffer.cpp test_gaussian.cpp
          test_pgpe_estimator.cpp
  LIBS iwpgpe::iwpgpe)
