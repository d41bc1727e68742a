# iwpgpe-host-sim: learns the paper's tasks on the sim plants through the
# lib tick controller; CSV learning curves, an --evaluate mode, a --bench mode.
add_executable(iwpgpe-host-sim main.cpp options.cpp)
target_link_libraries(iwpgpe-host-sim PRIVATE iwpgpe::iwpgpe iwpgpe::sim)
iwpgpe_host_target(iwpgpe-host-sim)
install(TARGETS iwpgpe-host-sim RUNTIME DESTINATION bin)
