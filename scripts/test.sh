#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine:
#   1. installs what is missing (scripts/setup.sh, apt-get),
#   2. host Release build with warnings as errors, every ctest,
#   3. the same suite again under AddressSanitizer + UndefinedBehaviorSanitizer,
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
# 2–3 (the host lane) and 4–6 (the cross lane) run side by side (below).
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
cross_log=build/test-output-cross.log
: > "$log"
: > "$cross_log"
# stage <log> <preset> <title>: one workflow preset, its output appended to
# <log> (and shown, for the host lane), and its wall time: the README's
# per-stage times are these `== <preset>: N s` lines.
stage() {
  local t=$SECONDS out=$1
  echo "== $3" | tee -a "$out"
  if [[ $out == "$log" ]]; then
    cmake --workflow --preset "$2" 2>&1 | tee -a "$out"
  else
    cmake --workflow --preset "$2" >>"$out" 2>&1
  fi
  echo "== $2: $((SECONDS - t)) s" | tee -a "$out"
}
# Two lanes at once, one per core's worth of work: the host lane (release,
# then sanitize) and the cross lane (fuzz, the three firmware builds, then
# aarch64). Run one after the other, the stages left a core idle for a
# quarter of the run (the VM tests, configure steps, the emulators' single
# test processes); side by side, each fills the other's gaps. The cross
# lane's output goes to build/test-output-cross.log (its stage lines are
# shown as they end; the whole log is shown if it fails).
cross_lane() {
  stage "$cross_log" fuzz "libFuzzer (clang) short runs"
  stage "$cross_log" cortex-m4f "Cortex-M4F cross build + firmware tests under QEMU (mps2-an386) + link check"
  stage "$cross_log" cortex-m7 "Cortex-M7 cross build + firmware tests under QEMU (mps2-an500)"
  archives=$(find build/cortex-m4f -name '*.a' -not -path '*/CMakeFiles/*' | sort | tr '\n' ';')
  cmake -DNM=arm-none-eabi-nm -DARCHIVES="${archives%;}" -P cmake/CheckNoHeapSymbols.cmake >>"$cross_log" 2>&1
  stage "$cross_log" cortex-m4f-o2 "Cortex-M4F at -O2: the same images and tests, its own cost baseline"
  stage "$cross_log" aarch64-ci "aarch64 Linux cross build + tests under qemu-aarch64"
}
set -m   # the cross lane in a process group of its own, so that a failure of
cross_lane &   # the host lane stops it whole (the trap below)
cross_pid=$!
set +m
trap 'kill -- -$cross_pid 2>/dev/null || kill $cross_pid 2>/dev/null || true' EXIT
stage "$log" release "host release build + tests"
stage "$log" sanitize "ASan + UBSan build + tests"
if ! wait "$cross_pid"; then
  trap - EXIT
  echo "== the cross lane failed; its log (build/test-output-cross.log):"
  cat "$cross_log"
  exit 1
fi
trap - EXIT
echo "== all test stages passed in $((SECONDS - start)) s"
# One closing line over every ctest run (ctest already failed the script
# above if any test failed).
awk '/tests passed, [0-9]+ tests failed out of/ { total += $NF; failed += $(NF-4) }
     END { printf "tests: %d passed, %d failed\n", total - failed, failed }' "$log" "$cross_log"
