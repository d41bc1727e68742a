# Small helpers the host programs share (no lib/ or port/ code depends on
# them): the learning-curve CSV's resume bookkeeping, strict number parsing
# (and, header-only, cli_options.hpp: how they read a command line with CLI11;
# cbi_bus.hpp: how the two ends of the CB-i bus open it).
add_library(iwpgpe_targets_common STATIC csv_rows.cpp strict_number.cpp)
target_include_directories(iwpgpe_targets_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
iwpgpe_host_target(iwpgpe_targets_common)
