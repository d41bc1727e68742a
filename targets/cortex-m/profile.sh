#!/usr/bin/env bash
# targets/cortex-m/profile.sh — where the instructions of one tick go, per
# function: one steady-state rollout tick (t = T/2), one homing tick, one
# record tick and one update tick (update U+1, the window full for U >= 16)
# of the reaching firmware, on the Cortex-M4F under QEMU (every instruction
# single-stepped through QEMU's gdbstub and folded per symbol) or, with
# --host, of its host twin under callgrind (instrumentation on for the
# tick only). The picking and both back ends: profile.py (its docstring).
#
#   targets/cortex-m/profile.sh [--host] [--after-updates U] [image]
#     image  default build/cortex-m4f/targets/cortex-m/iwpgpe-fw-reaching-bench.elf
#            (cmake --workflow --preset cortex-m4f), with --host
#            build/release/targets/cortex-m/iwpgpe-fw-reaching-bench
#            (cmake --preset release && cmake --build build/release
#            --target iwpgpe-fw-reaching-bench); the test image
#            iwpgpe-fw-reaching runs 3 updates: use --after-updates 2
#     U      20 (of the bench's 24)
# Writes targets/cortex-m/profile/m4f-<phase>.txt or host-<phase>.txt
# (PROFILE_OUT=dir to write elsewhere): the total, the image's own SysTick
# figure for comparison, self instructions per group and per function with
# percentages, inclusive instructions and calls.
# Cost: M4F 4-7 min (three QEMU runs to update U, ~210,000 steps of ~0.3 ms
# each), host ~1.5 min (two valgrind runs). Deterministic: the same image
# gives the same files. Needs qemu-system-arm, binutils-arm-none-eabi,
# valgrind (--host) and /usr/bin/python3; no gdb (profile.py speaks the
# remote protocol itself; Debian's gdb has no Arm target, gdb-multiarch has).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
host=0
args=()
while [ $# -gt 0 ]; do
  case $1 in
    --host) host=1; args+=(--host) ;;
    --after-updates) args+=(--after-updates "$2"); shift ;;
    -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
    *) image=$1 ;;
  esac
  shift
done
if [ $host = 1 ]; then
  image=${image:-$root/build/release/targets/cortex-m/iwpgpe-fw-reaching-bench}
  tools=(valgrind:valgrind vgdb:valgrind nm:binutils readelf:binutils)
else
  image=${image:-$root/build/cortex-m4f/targets/cortex-m/iwpgpe-fw-reaching-bench.elf}
  tools=(qemu-system-arm:qemu-system-arm arm-none-eabi-nm:binutils-arm-none-eabi)
fi
for t in "${tools[@]}" /usr/bin/python3:python3; do
  command -v "${t%%:*}" >/dev/null || { echo "profile.sh: ${t%%:*} not found (apt-get install ${t#*:})" >&2; exit 2; }
done
[ -f "$image" ] || { echo "profile.sh: no $image (build it first: see the header)" >&2; exit 2; }
exec /usr/bin/python3 "$here/profile.py" "${args[@]}" "$image" "${PROFILE_OUT:-$here/profile}"
