#!/usr/bin/env bash
# Installs, with apt-get, every Debian 12 package the build, tests and plots
# need. Idempotent: when everything is present it only runs dpkg-query (~0.1 s).
set -euo pipefail
packages=(
  cmake g++ make ninja-build      # build
  ccache                          # compiler cache (CMakeLists.txt: IWPGPE_CCACHE)
  clang libclang-rt-dev llvm      # tests/fuzz: clang++ with libFuzzer + ASan/UBSan runtimes, llvm-symbolizer for reports
  libeigen3-dev                   # the only library lib/ depends on
  clang-tidy cppcheck             # static analysis of lib/ and port/: the ctests static_analysis:* (.clang-tidy, cmake/StaticAnalysis.cmake)
  gcovr                           # branch coverage of the safety code: the ctest coverage:check (preset coverage, cmake/Coverage.cmake)
  catch2                          # tests (v2.13)
  libcli11-dev                    # command lines of targets/host-sim (2.1, header-only)
  libmujoco-dev libqhull-dev      # MuJoCo cross-checks of sim/ (qhull: MuJoCo's exported include dir)
  libegl-dev libgl-dev            # MuJoCo offscreen rendering (sim/README picture)
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib  # Cortex-M4F build
  g++-aarch64-linux-gnu qemu-user # aarch64 Linux cross build, its tests under qemu-aarch64
  qemu-system-arm                 # run the Cortex-M4/M7 firmware images (mps2-an386/an500, semihosting)
  gnuplot-nox                     # learning-curve plots
  can-utils                       # candump/cansend for CAN bring-up
  python3-cmaes python3-numpy python3-scipy python3-optuna  # host-sim CMA-ES baseline, reference returns, rank-sum test, the hyper-parameter search (/usr/bin/python3)
  python3-dev pybind11-dev python3-pytest python3-matplotlib  # targets/python: the module iwpgpe, its pytest suite (tests/python), the README's plot
  zlib1g-dev                      # host-sim filmstrip PNG compression
  python3-canmatrix python3-can   # tests/port: the DBC decoded by an independent tool (canmatrix); both in tests/vm/cbi_robot.py, the python-can robot of vm:python-can; /usr/bin/python3
  qemu-system-x86 busybox-static cpio  # tests/vm: boot a stock Debian kernel with the real CAN stack (vcan)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
