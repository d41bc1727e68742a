# tests/c_abi — the C ABI (lib/include/iwpgpe_c/iwpgpe.h, lib/src/c).
#
# From C++, one executable: the contract (a failed init, NULL and garbage
# arguments, defaults equal to the C++ defaults field by field, the layout of
# iwpgpe_config) and iwpgpe_save / iwpgpe_load (round trip, continuation,
# refusals).
iwpgpe_add_test(c_abi_cpp
  SOURCES test_c_abi_contract.cpp test_c_abi_checkpoint.cpp
  LIBS iwpgpe::iwpgpe)
target_compile_definitions(c_abi_cpp PRIVATE
  IWPGPE_PROJECT_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  IWPGPE_PROJECT_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  IWPGPE_PROJECT_VERSION_PATCH=${PROJECT_VERSION_PATCH})

# Every float class in every iwpgpe_input field, through iwpgpe_tick in
# every phase, both tasks and fault modes (issue 32).
iwpgpe_add_test(c_abi_float_classes
  SOURCES test_c_abi_float_classes.cpp
  LIBS iwpgpe::iwpgpe)

# The entry points' edges the contract leaves (every branch of c_abi.cpp:
# the coverage check, cmake/Coverage.cmake).
iwpgpe_add_test(c_abi_branches
  SOURCES test_c_abi_branches.cpp
  LIBS iwpgpe::iwpgpe)

# From C99, strict: the header must compile as C and each program drives the
# library through it alone. test_c_abi_reaching_only links the reaching-only
# archive: the same header, cart-pole refused.
foreach(t test_c_abi test_c_abi_reaching_only)
  add_executable(${t} ${t}.c)
  set_target_properties(${t} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    LINKER_LANGUAGE CXX)
  target_compile_options(${t} PRIVATE $<$<COMPILE_LANGUAGE:C>:-std=c99 -Wall -Wextra -pedantic -Werror>)
endforeach()
target_link_libraries(test_c_abi PRIVATE iwpgpe::iwpgpe m)
target_link_libraries(test_c_abi_reaching_only PRIVATE iwpgpe::c_reaching iwpgpe::control iwpgpe::tasks iwpgpe::core)
add_test(NAME c_abi:c99 COMMAND test_c_abi)
add_test(NAME c_abi:c99_reaching_only COMMAND test_c_abi_reaching_only)
# The drive-torque check through the C ABI: on in the reaching-only archive,
# compiled out in the one for drives without torque sensors (the same source
# twice, told which to expect).
foreach(variant IN ITEMS c_reaching c_reaching_no_torque)
  set(t test_c_abi_drive_torque_${variant})
  add_executable(${t} test_c_abi_drive_torque.c)
  set_target_properties(${t} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
  target_compile_options(${t} PRIVATE $<$<COMPILE_LANGUAGE:C>:-std=c99 -Wall -Wextra -pedantic -Werror>)
  target_link_libraries(${t} PRIVATE iwpgpe::${variant} iwpgpe::control iwpgpe::tasks iwpgpe::core m)
  add_test(NAME c_abi:c99_drive_torque_${variant} COMMAND ${t})
endforeach()
target_compile_definitions(test_c_abi_drive_torque_c_reaching PRIVATE EXPECT_TORQUE_CHECK=1)
target_compile_definitions(test_c_abi_drive_torque_c_reaching_no_torque PRIVATE EXPECT_TORQUE_CHECK=0)

# The header's phase transition table, read from its text, both ways against
# the transitions of a context driven through the C ABI (trials, updates,
# faults of every input kind, checkpoint loads). Under a second.
iwpgpe_add_test(c_abi_phase_table
  SOURCES test_c_abi_phase_table.cpp
  LIBS iwpgpe::iwpgpe)
target_compile_definitions(c_abi_phase_table PRIVATE IWPGPE_C_HEADER="${PROJECT_SOURCE_DIR}/lib/include/iwpgpe_c/iwpgpe.h")
