# tests/vm — the CB-i port on the real Linux CAN stack, in a VM: a stock
# Debian 12 kernel under qemu-system-x86_64 (TCG; no KVM needed) with vcan0
# (CAN FD). can-vm.sh fetches the kernel at test time (apt-get download,
# cached in ${IWPGPE_VM_CACHE:-~/.cache/iwpgpe-vm}). See README.md.
#
#   vm:can              guest-can-tests.sh with whichever of the port's programs
#                       this build has (the checks that need a missing one are
#                       left out); without any of them, the smoke test
#   vm:can-exit-status  the smoke test failing on purpose: the guest's exit
#                       status must come out of the VM (expects 3)
#   vm:python-can       a python-can + canmatrix robot against the controller,
#                       and its canary (below)
#
# Not in the sanitizer build (ASan under TCG is slow and the sanitizer runtime
# is another thing to copy in), nor in a cross build (the guest is x86-64).
if(IWPGPE_SANITIZE OR CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()

set(vm_script ${CMAKE_CURRENT_SOURCE_DIR}/can-vm.sh)
set(vm_files "")
set(vm_checks "")
if(TARGET iwpgpe-socketcan-selftest)
  list(APPEND vm_files $<TARGET_FILE:iwpgpe-socketcan-selftest>)
  list(APPEND vm_checks check_socketcan_selftest)
endif()
if(TARGET iwpgpe-virtual-cbi AND TARGET iwpgpe-cbi-controller)
  list(APPEND vm_files $<TARGET_FILE:iwpgpe-virtual-cbi> $<TARGET_FILE:iwpgpe-cbi-controller>)
  list(APPEND vm_checks check_controller_loop)
  if(TARGET iwpgpe-dbc-decode AND EXISTS ${PROJECT_SOURCE_DIR}/port/dbc/cbi.dbc)
    list(APPEND vm_files $<TARGET_FILE:iwpgpe-dbc-decode> ${PROJECT_SOURCE_DIR}/port/dbc/cbi.dbc)
    list(APPEND vm_checks check_dbc_decode)
  endif()
  list(APPEND vm_checks check_flood_and_stall)
endif()

# Guest settings for vm:can (guest-can-tests.sh lists them). Default: the
# controller in --lockstep (no deadlines): the emulated guest cannot hold
# 1 kHz real time (README.md has the figures); with it, 3 updates took ~205 s.
set(IWPGPE_VM_ENV "VM_CONTROLLER_ARGS=--lockstep" CACHE STRING "NAME=VALUE;... exported in the vm:can guest (can-vm.sh --env)")
set(vm_env_args "")
foreach(kv IN LISTS IWPGPE_VM_ENV)
  list(APPEND vm_env_args --env "${kv}")
endforeach()

if(vm_checks)
  list(JOIN vm_checks " " vm_checks_str)
  add_test(NAME vm:can
    COMMAND bash ${vm_script} --timeout 840 --env "VM_CHECKS=${vm_checks_str}" ${vm_env_args}
      ${CMAKE_CURRENT_SOURCE_DIR}/guest-can-tests.sh ${vm_files})
  set(vm_can_timeout 900)
else()
  add_test(NAME vm:can COMMAND bash ${vm_script} --timeout 300 ${CMAKE_CURRENT_SOURCE_DIR}/guest-smoke.sh)
  set(vm_can_timeout 360)
endif()
add_test(NAME vm:can-exit-status
  COMMAND bash ${vm_script} --timeout 300 --expect-status 3 --env IWPGPE_SMOKE_FAIL=1
    ${CMAKE_CURRENT_SOURCE_DIR}/guest-smoke.sh)

set(vm_tests vm:can vm:can-exit-status)

# vm:python-can — an independent robot: tests/vm/cbi_robot.py with Debian's
# python3-can and python3-canmatrix (frame layouts from cbi.dbc) against the
# controller on vcan0, and its canary. can-vm.sh --python puts
# /usr/bin/python3 and the files the script imports into the initramfs; a
# missing python3-can / python3-canmatrix fails the test (never a skip).
if(TARGET iwpgpe-cbi-controller AND EXISTS ${PROJECT_SOURCE_DIR}/port/dbc/cbi.dbc)
  add_test(NAME vm:python-can
    COMMAND bash ${vm_script} --timeout 600 --python ${CMAKE_CURRENT_SOURCE_DIR}/cbi_robot.py
      --env "VM_CHECKS=check_python_robot check_python_robot_canary"
      ${CMAKE_CURRENT_SOURCE_DIR}/guest-can-tests.sh $<TARGET_FILE:iwpgpe-cbi-controller>
      ${PROJECT_SOURCE_DIR}/port/dbc/cbi.dbc ${CMAKE_CURRENT_SOURCE_DIR}/cbi_robot.py)
  set_tests_properties(vm:python-can PROPERTIES TIMEOUT 660)
  list(APPEND vm_tests vm:python-can)
endif()

set_tests_properties(vm:can PROPERTIES TIMEOUT ${vm_can_timeout})
set_tests_properties(vm:can-exit-status PROPERTIES TIMEOUT 360)
# RESOURCE_LOCK + RUN_SERIAL: the emulated guest wants the host's cores to
# itself. (Run beside the other tests, the release stage got no shorter:
# vm:can took 189 s instead of 86 s, and clang-tidy as long again.)
set_tests_properties(${vm_tests} PROPERTIES
  LABELS vm RESOURCE_LOCK iwpgpe-vm RUN_SERIAL TRUE)
