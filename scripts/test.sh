#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine:
#   1. installs what is missing (scripts/setup.sh, apt-get),
#   2. host Release build with warnings as errors, every ctest,
#   3. the same suite again under AddressSanitizer + UndefinedBehaviorSanitizer,
#      then the control, C ABI and codec tests in a GCC --coverage build and
#      gcovr's check that they take every branch and line of the safety code
#      (preset coverage, cmake/Coverage.cmake; report build/coverage/coverage/),
#   4. the libFuzzer targets of tests/fuzz built with clang and each run for
#      20 s from its seed corpus and kept regressions (preset fuzz),
#   5. lib/, sim/, port/ and the firmware images cross-compiled for a
#      Cortex-M4F and a Cortex-M7, the images run under qemu-system-arm, and
#      the archives checked for heap, exception and RTTI symbols, and the
#      M4F images again at -O2; each board's tick cost checked against
#      targets/cortex-m/cost_baseline.txt (fw:cost-*: +10 % fails),
#   6. everything cross-compiled for aarch64 Linux and the suite run under
#      qemu-aarch64 (without the MuJoCo cross-checks, the VM test and the
#      three long learning runs: preset aarch64-ci).
#
# --quick: the inner loop — step 1, the host release build, and its unit
# tests (test preset quick: no VM, no kill-resume runs, no learning curves);
# minutes on an existing build/release or a warm ccache (README).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [[ ${1:-} == --quick ]]; then
  start=$SECONDS
  cmake --preset release
  cmake --build --preset release
  ctest --preset quick
  echo "== quick: release build + unit tests passed in $((SECONDS - start)) s"
  exit 0
elif (($#)); then
  echo "usage: bash scripts/test.sh [--quick]" >&2
  exit 2
fi
start=$SECONDS
mkdir -p build
log=build/test-output.log
: > "$log"
# stage <preset> <title>: one workflow preset, its output kept in $log, and
# its wall time (the README's per-stage times are these lines).
stage() {
  local t=$SECONDS
  echo "== $2"
  cmake --workflow --preset "$1" 2>&1 | tee -a "$log"
  echo "== $1: $((SECONDS - t)) s" | tee -a "$log"
}
stage release "host release build + tests"
stage sanitize "ASan + UBSan build + tests"
stage coverage "GCC --coverage build + control, C ABI and codec tests + branch coverage check (gcovr)"
grep -E "^  total:|^exclusions" build/coverage/coverage/coverage.txt | tee -a "$log"
stage fuzz "libFuzzer (clang) short runs (the three fuzzers at once)"
stage cortex-m4f "Cortex-M4F cross build + firmware tests under QEMU (mps2-an386) + link check"
stage cortex-m7 "Cortex-M7 cross build + firmware tests under QEMU (mps2-an500)"
archives=$(find build/cortex-m4f -name '*.a' -not -path '*/CMakeFiles/*' | sort | tr '\n' ';')
cmake -DNM=arm-none-eabi-nm -DARCHIVES="${archives%;}" -P cmake/CheckNoHeapSymbols.cmake
stage cortex-m4f-o2 "Cortex-M4F at -O2: the same images and tests, its own cost baseline"
stage aarch64-ci "aarch64 Linux cross build + tests under qemu-aarch64"
echo "== all test stages passed in $((SECONDS - start)) s"
# One closing line over both ctest runs (ctest already failed the script
# above if any test failed).
awk '/tests passed, [0-9]+ tests failed out of/ { total += $NF; failed += $(NF-4) }
     END { printf "tests: %d passed, %d failed\n", total - failed, failed }' "$log"
