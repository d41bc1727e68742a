# tests/tasks — the paper's tasks and what the robot side takes from them
# (lib/include/iwpgpe/tasks): rewards, features, bindings, the arm's
# kinematic model and the virtual cart-pole the Wii remote drives. Some
# check the robot-side model against the sim plant, so they need sim/.
iwpgpe_add_test(tasks_unit
  SOURCES test_tasks.cpp test_cart_pole_sanity.cpp
  LIBS iwpgpe::sim iwpgpe::tasks)
