# A downstream project: finds the installed iwpgpe and links it.
cmake_minimum_required(VERSION 3.25)
project(iwpgpe_consumer CXX)
find_package(iwpgpe 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE iwpgpe::iwpgpe)
