# targets/cortex-m — firmware images for QEMU's mps2 boards (arm-none-eabi
# builds) and, on the host, the same mains as host programs ("twins") for
# the host-vs-target comparison and callgrind. README.md is the manual.
#
#   iwpgpe-fw-reaching[-paper]   the C ABI tick controller learning reaching
#                                against the sim arm (reaching_main.c)
#   iwpgpe-fw-selftest           the on-target property checks (selftest.cpp)
#
# Their ctests are fw:<name>: the image's name without iwpgpe-fw- and what
# the test checks (fw:reaching-host, fw:selftest-<board>, ...).

# C99 -pedantic for C, the project's embedded rules for C++.
function(iwpgpe_fw_flags target)
  iwpgpe_embedded_target(${target})
  set_target_properties(${target} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -pedantic -Wconversion -Wshadow -Wdouble-promotion -Wundef
      -Wmissing-prototypes -Wstrict-prototypes $<$<BOOL:${IWPGPE_WERROR}>:-Werror>>)
endfunction()

# Objects shared by the programs (compiled once per build): the port and
# formatting, and the sim arm for the reaching mains.
if(IWPGPE_HOST)
  add_library(iwpgpe_fw_base OBJECT fw_format.c host_port.c)
else()
  add_library(iwpgpe_fw_base OBJECT fw_format.c startup.c semihost.c)
  # startup.c runs before the FPU is enabled: no FP register may be used there.
  # -fno-lto: it runs before the FPU is on, so none of it may be merged
  # with (or inline) the floating-point code at link time.
  set_source_files_properties(startup.c PROPERTIES COMPILE_OPTIONS "-mgeneral-regs-only;-fno-lto")
endif()
add_library(iwpgpe_fw_sim OBJECT sim_arm.cpp)
foreach(lib iwpgpe_fw_base iwpgpe_fw_sim)
  iwpgpe_fw_flags(${lib})
  target_link_libraries(${lib} PRIVATE iwpgpe::sim iwpgpe::core)
endforeach()

# One program: its sources, object libraries, -D definitions for the main,
# and its C ABI archive (ABI: iwpgpe::c, both tasks, by default).
function(iwpgpe_fw_program name)
  cmake_parse_arguments(P "" "ABI" "SOURCES;OBJECTS;DEFINES" ${ARGN})
  if(NOT P_ABI)
    set(P_ABI iwpgpe::c)
  endif()
  add_executable(${name} ${P_SOURCES})
  iwpgpe_fw_flags(${name})
  target_compile_definitions(${name} PRIVATE ${P_DEFINES})
  # lib/'s parts by name, in dependency order: the umbrella iwpgpe::iwpgpe is an
  # INTERFACE target, whose archives CMake would place after the libm/libc
  # group below.
  target_link_libraries(${name} PRIVATE iwpgpe_fw_base ${P_OBJECTS} iwpgpe::sim
    ${P_ABI} iwpgpe::control iwpgpe::tasks iwpgpe::core)
  if(NOT IWPGPE_HOST)
    set(ld ${CMAKE_CURRENT_SOURCE_DIR}/${IWPGPE_QEMU_MACHINE}.ld)
    # -nostdlib: no crt0, no libnosys (so no _sbrk: a malloc fails to link),
    # no libstdc++; newlib's libm/libc pieces (expf, memcpy) and libgcc only.
    target_link_options(${name} PRIVATE -nostartfiles -nostdlib
      -T${ld} -L${CMAKE_CURRENT_SOURCE_DIR} -Wl,--gc-sections -Wl,-Map=${name}.map -Wl,--print-memory-usage)
    target_link_libraries(${name} PRIVATE -Wl,--start-group m c_nano gcc -Wl,--end-group)
    set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS "${ld};${CMAKE_CURRENT_SOURCE_DIR}/mps2-sections.ld")
  endif()
endfunction()

# The reaching images carry the reaching-only ABI (no cart-pole code) and
# no calibration loop.
iwpgpe_fw_program(iwpgpe-fw-reaching SOURCES reaching_main.c OBJECTS iwpgpe_fw_sim ABI iwpgpe::c_reaching)
iwpgpe_fw_program(iwpgpe-fw-reaching-paper SOURCES reaching_main.c OBJECTS iwpgpe_fw_sim ABI iwpgpe::c_reaching
  DEFINES FW_PRESET_PAPER=1)
# The same main on the build for drives without torque sensors (the
# drive-torque check compiled out: iwpgpe::c_reaching_no_torque); the sim arm
# reports no torque, so its curve is the reaching image's.
iwpgpe_fw_program(iwpgpe-fw-reaching-no-torque SOURCES reaching_main.c OBJECTS iwpgpe_fw_sim
  ABI iwpgpe::c_reaching_no_torque)
# The cost bench: the default learner over 24 updates, so most update ticks
# see a full window (N' = 32 = 16 generations of N = 2 after 16 updates), and
# the 1024-NOP calibration row; its whole-update row is checked by
# fw:cost-bench-mps2-an386, its other figures are for targets/cortex-m/README.md.
iwpgpe_fw_program(iwpgpe-fw-reaching-bench SOURCES reaching_main.c fw_store.cpp OBJECTS iwpgpe_fw_sim
  ABI iwpgpe::c_reaching DEFINES FW_UPDATES=24 FW_CALIBRATION=1 FW_SAVE=1)
target_link_libraries(iwpgpe-fw-reaching-bench PRIVATE iwpgpe::port)
# The checkpoint save after every update (FW_SAVE, fw_store.cpp: the two-slot
# store on a RAM flash model with erase/program latency in ticks) in a short
# image: the resume test (fw:save-resume-<board>) runs it three times.
iwpgpe_fw_program(iwpgpe-fw-reaching-save SOURCES reaching_main.c fw_store.cpp OBJECTS iwpgpe_fw_sim
  ABI iwpgpe::c_reaching DEFINES FW_UPDATES=6 FW_SAVE=1)
target_link_libraries(iwpgpe-fw-reaching-save PRIVATE iwpgpe::port)
iwpgpe_fw_program(iwpgpe-fw-selftest SOURCES selftest.cpp)
target_link_libraries(iwpgpe-fw-selftest PRIVATE iwpgpe::port)  # the two-slot store and its RAM flash model

if(IWPGPE_HOST)
  if(IWPGPE_BUILD_TESTS)
    add_test(NAME fw:reaching-host COMMAND iwpgpe-fw-reaching)
    add_test(NAME fw:selftest-host COMMAND iwpgpe-fw-selftest)
  endif()
  return()
endif()

# ---- cross build: the images under QEMU, their symbols, the host twin ------
foreach(image iwpgpe-fw-reaching iwpgpe-fw-reaching-paper iwpgpe-fw-reaching-no-torque iwpgpe-fw-selftest
        iwpgpe-fw-reaching-save iwpgpe-fw-reaching-bench)
  string(REPLACE "iwpgpe-fw-" "" short ${image})
  add_test(NAME fw:${short}-no-heap-symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DIMAGE=$<TARGET_FILE:${image}>
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake)
endforeach()
# The reaching images: no cart-pole symbol, no calibration loop.
foreach(image iwpgpe-fw-reaching iwpgpe-fw-reaching-paper iwpgpe-fw-reaching-no-torque)
  string(REPLACE "iwpgpe-fw-" "" short ${image})
  add_test(NAME fw:${short}-reaching-only
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DIMAGE=$<TARGET_FILE:${image}> "-DFORBID=CartPole|fw_calibrate"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake)
endforeach()
set(board ${IWPGPE_QEMU_MACHINE})
add_test(NAME fw:reaching-${board} COMMAND iwpgpe-fw-reaching)
set_tests_properties(fw:reaching-${board} PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "result,improved")
add_test(NAME fw:reaching-no-torque-${board} COMMAND iwpgpe-fw-reaching-no-torque)
set_tests_properties(fw:reaching-no-torque-${board} PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "result,improved")
add_test(NAME fw:selftest-${board} COMMAND iwpgpe-fw-selftest)
set_tests_properties(fw:selftest-${board} PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION " 0 failed")

# Cost regression: the reaching image's per-phase tick cost under -icount
# (deterministic) against cost_baseline.txt, +10 % allowed (check_cost.cmake).
add_test(NAME fw:cost-${board}
  COMMAND ${CMAKE_COMMAND} "-DQEMU=qemu-system-arm;-M;${IWPGPE_QEMU_MACHINE};-cpu;${IWPGPE_QEMU_CPU}"
    -DIMAGE=$<TARGET_FILE:iwpgpe-fw-reaching> -DBASELINE=${CMAKE_CURRENT_SOURCE_DIR}/cost_baseline.txt
    -DKEY=${board}/${CMAKE_BUILD_TYPE}/iwpgpe-fw-reaching -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cost.cmake)
set_tests_properties(fw:cost-${board} PROPERTIES TIMEOUT 180)
# ... and the image without the drive-torque check, against its own rows.
add_test(NAME fw:cost-no-torque-${board}
  COMMAND ${CMAKE_COMMAND} "-DQEMU=qemu-system-arm;-M;${IWPGPE_QEMU_MACHINE};-cpu;${IWPGPE_QEMU_CPU}"
    -DIMAGE=$<TARGET_FILE:iwpgpe-fw-reaching-no-torque> -DBASELINE=${CMAKE_CURRENT_SOURCE_DIR}/cost_baseline.txt
    -DKEY=${board}/${CMAKE_BUILD_TYPE}/iwpgpe-fw-reaching-no-torque -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cost.cmake)
set_tests_properties(fw:cost-no-torque-${board} PROPERTIES TIMEOUT 180)
# ... and the bench image's whole update at a full window (cost,update_whole:
# updates 16..24, the sum of each one's slices) and its checkpoint save's
# ticks (cost,save: the 24 saves, every tick of each; its worst also within
# the tick budget) against their rows, the same 10 % margin; the board and
# build type of the issue-33 goals (~20 s).
if(IWPGPE_QEMU_MACHINE STREQUAL "mps2-an386" AND CMAKE_BUILD_TYPE STREQUAL "MinSizeRel")
  add_test(NAME fw:cost-bench-${board}
    COMMAND ${CMAKE_COMMAND} "-DQEMU=qemu-system-arm;-M;${IWPGPE_QEMU_MACHINE};-cpu;${IWPGPE_QEMU_CPU}"
      -DIMAGE=$<TARGET_FILE:iwpgpe-fw-reaching-bench> -DBASELINE=${CMAKE_CURRENT_SOURCE_DIR}/cost_baseline.txt
      -DKEY=${board}/${CMAKE_BUILD_TYPE}/iwpgpe-fw-reaching-bench -P ${CMAKE_CURRENT_SOURCE_DIR}/check_cost.cmake)
  set_tests_properties(fw:cost-bench-${board} PROPERTIES TIMEOUT 180)
endif()

# The checkpoint save's resume: the save image run three times under QEMU
# (check_resume.cmake): uninterrupted to 6 updates; to 3 updates, its flash
# model written to a host file at exit; a new process from that file, which
# resumes from the checkpoint of update 3 and must continue the
# uninterrupted curve (~12 s).
add_test(NAME fw:save-resume-${board}
  COMMAND ${CMAKE_COMMAND} "-DQEMU=qemu-system-arm;-M;${IWPGPE_QEMU_MACHINE};-cpu;${IWPGPE_QEMU_CPU}"
    -DIMAGE=$<TARGET_FILE:iwpgpe-fw-reaching-save> -DFLASH_FILE=${CMAKE_CURRENT_BINARY_DIR}/save-resume-flash.bin
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_resume.cmake)
set_tests_properties(fw:save-resume-${board} PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "continue the uninterrupted curve")

# The profile tool against the image's own figure: the middle tick of a
# rollout single-stepped through QEMU's gdbstub (profile.py, every offset
# from the image's fw_profile_layout table) within 1 % of the image's SysTick
# mean of its rollout ticks. The board and build type profile.sh profiles
# (mps2-an386, MinSizeRel); ~30 s.
if(IWPGPE_QEMU_MACHINE STREQUAL "mps2-an386" AND CMAKE_BUILD_TYPE STREQUAL "MinSizeRel" AND EXISTS /usr/bin/python3)
  add_test(NAME fw:profile-rollout-${board}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/profile.py --check-rollout 1 --after-updates 2
      $<TARGET_FILE:iwpgpe-fw-reaching> ${CMAKE_CURRENT_BINARY_DIR}/profile-check)
  set_tests_properties(fw:profile-rollout-${board} PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "apart .*: OK")
  # ... and it refuses an image without the table (the self-test's) before reading a word.
  add_test(NAME fw:profile-refuses-image-without-layout
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/profile.py --check-rollout 1
      $<TARGET_FILE:iwpgpe-fw-selftest> ${CMAKE_CURRENT_BINARY_DIR}/profile-check)
  set_tests_properties(fw:profile-refuses-image-without-layout PROPERTIES TIMEOUT 30
    PASS_REGULAR_EXPRESSION "has no fw_profile_layout")
endif()

# Host vs target: the host twins come from a host build of the same tree
# (the release preset's by default); without one the tests are skipped.
set(IWPGPE_FW_HOST_TWIN_DIR "${PROJECT_SOURCE_DIR}/build/release/targets/cortex-m" CACHE PATH
  "Where the host twins (iwpgpe-fw-reaching[-paper]) of a host build are")
foreach(image iwpgpe-fw-reaching iwpgpe-fw-reaching-paper iwpgpe-fw-reaching-no-torque)
  string(REPLACE "iwpgpe-fw-" "" short ${image})
  add_test(NAME fw:${short}-${board}-vs-host
    COMMAND ${CMAKE_COMMAND} "-DTARGET_CMD=${CMAKE_CROSSCOMPILING_EMULATOR};$<TARGET_FILE:${image}>"
      -DHOST_CMD=${IWPGPE_FW_HOST_TWIN_DIR}/${image} -DREL_TOL_PPB=100000
      -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_curves.cmake)
  set_tests_properties(fw:${short}-${board}-vs-host PROPERTIES TIMEOUT 60 SKIP_REGULAR_EXPRESSION "SKIP: no host twin")
endforeach()
