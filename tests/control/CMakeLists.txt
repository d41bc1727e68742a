# tests/control — the tick controller, its safety logic and the C ABI.
iwpgpe_add_test(test_control
  SOURCES test_phase.cpp test_guard_homing.cpp test_controller.cpp
  LIBS iwpgpe::iwpgpe)
