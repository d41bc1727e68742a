# Shared part of the arm-none-eabi Cortex-M toolchain files (Debian's
# gcc-arm-none-eabi + newlib; QEMU's qemu-system-arm runs the images).
# The including file sets IWPGPE_CPU_FLAGS, IWPGPE_QEMU_MACHINE and
# IWPGPE_QEMU_CPU first. Bare metal: lib/, sim/ and targets/cortex-m (the
# firmware images, registered with ctest) are built; the top-level
# CMakeLists turns the host tests and programs off for Generic.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_NM arm-none-eabi-nm)
set(CMAKE_OBJDUMP arm-none-eabi-objdump)
set(CMAKE_SIZE arm-none-eabi-size)
# No board support package here: check the compiler by building a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_C_FLAGS_INIT "${IWPGPE_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${IWPGPE_CPU_FLAGS} -ffunction-sections -fdata-sections")
# Generic executables get newlib's stubs; the firmware images link with
# -nostdlib and their own minimal syscalls instead (targets/cortex-m).
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nosys.specs -Wl,--gc-sections")
# -Os, but let GCC inline the tiny functions (Eigen's coefficient accessors,
# evaluators and assignment kernels of the fixed 5-vectors) it would
# otherwise keep as calls: the rollout tick drops by a quarter for ~1 KiB of
# flash (targets/cortex-m/README.md, "Where the instructions go").
# Link-time optimisation: the controller's parts live in several archives
# (control, tasks, core, the C ABI), and without it every call between them
# — the input guard, the clamps, the tracking monitor — stays a call. On:
# the rollout tick −10 %, flash −3 KiB. Off for a per-function profile
# (targets/cortex-m/profile.sh folds by symbol, and LTO inlines most of
# them into iwpgpe_tick): -DCMAKE_INTERPROCEDURAL_OPTIMIZATION=OFF.
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()
set(CMAKE_C_FLAGS_MINSIZEREL_INIT "-Os -DNDEBUG")
set(CMAKE_CXX_FLAGS_MINSIZEREL_INIT "-Os -DNDEBUG --param max-inline-insns-size=16")

# ctest runs each image on the board's model: semihosting carries the
# output and the exit status (targets/cortex-m/semihost.c).
set(CMAKE_CROSSCOMPILING_EMULATOR
  qemu-system-arm -M ${IWPGPE_QEMU_MACHINE} -cpu ${IWPGPE_QEMU_CPU} -nographic
  -semihosting-config enable=on,target=native -kernel)

# Eigen is header-only and architecture-independent: take the host's
# /usr/share/eigen3 package config; everything else from the sysroot.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
