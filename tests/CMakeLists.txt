# Test suite: Catch2 v2 (Debian's catch2 2.13), every test registered with ctest.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(iwpgpe_catch_main STATIC catch_main.cpp)
target_link_libraries(iwpgpe_catch_main PUBLIC Catch2::Catch2)
iwpgpe_host_target(iwpgpe_catch_main)

# iwpgpe_add_test(<name> SOURCES ... LIBS ...): one Catch2 executable, its
# TEST_CASEs discovered and registered with ctest one by one.
function(iwpgpe_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE iwpgpe_catch_main ${T_LIBS})
  iwpgpe_host_target(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}:")
endfunction()

# One folder per area; each is owned by the code it tests.
foreach(area core sim control)
  if(area STREQUAL "sim" AND NOT TARGET iwpgpe::sim)
    continue()   # configured with -DIWPGPE_BUILD_SIM=OFF
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
