# Host programs (not firmware). Each links the same lib/ tick controller the
# robot runs; sim/ provides the plants.
if(TARGET iwpgpe::sim)
  add_subdirectory(host-sim)
endif()
