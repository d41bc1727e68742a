#!/usr/bin/env bash
# targets/cortex-m/profile.sh — where the instructions of one tick go, per
# function: one steady-state rollout tick (t = T/2), one homing tick, one
# record tick and the whole of update U+1 (the window full for U >= 16:
# every kUpdate tick of the sliced update, folded together, each slice's own
# count listed) of the reaching firmware, on the Cortex-M4F under QEMU
# (every instruction single-stepped through QEMU's gdbstub and folded per
# symbol), with --host of its host twin under callgrind (instrumentation on
# for the ticks only), or with --aarch64 of its aarch64 Linux twin under
# qemu-aarch64 (single-stepped through its gdbstub, as on the M4F). The
# picking and the back ends: profile.py (its docstring).
#
#   targets/cortex-m/profile.sh [--host | --aarch64] [--after-updates U] [image]
#     image  default build/cortex-m4f/targets/cortex-m/iwpgpe-fw-reaching-bench.elf
#            (cmake --workflow --preset cortex-m4f; a build dir configured
#            before a toolchain change keeps its old cached flags: profile a
#            fresh one), with --host
#            build/release/targets/cortex-m/iwpgpe-fw-reaching-bench
#            (cmake --preset release && cmake --build build/release
#            --target iwpgpe-fw-reaching-bench), with --aarch64
#            build/aarch64/targets/cortex-m/iwpgpe-fw-reaching-bench
#            (cmake --preset aarch64 && cmake --build build/aarch64
#            --target iwpgpe-fw-reaching-bench); the test image
#            iwpgpe-fw-reaching runs 3 updates: use --after-updates 2
#     U      20 (of the bench's 24)
# Writes targets/cortex-m/profile/m4f-<phase>.txt, host-<phase>.txt or
# a64-<phase>.txt (PROFILE_OUT=dir to write elsewhere): the total (for the
# update: the sum over its slices, each slice's count and the worst), the
# image's own SysTick figures and cost_baseline.txt's row for comparison
# (M4F), self instructions per group and per function with percentages,
# inclusive instructions and calls. An LTO image (the M4F default) folds
# coarsely: most of the controller is inlined into run_tick.
# Cost: M4F ~4 min (three QEMU runs to update U, ~190,000 steps of ~0.3 ms),
# host ~1.5 min (two valgrind runs), aarch64 ~2.5 min (two qemu-aarch64
# runs, ~130,000 steps of ~0.4 ms). Deterministic: the same image gives the
# same files. Needs qemu-system-arm and binutils-arm-none-eabi (M4F),
# valgrind (--host), qemu-user, binutils-aarch64-linux-gnu and
# libc6-arm64-cross (--aarch64; the sysroot /usr/aarch64-linux-gnu), and
# /usr/bin/python3; no gdb (profile.py speaks the remote protocol itself;
# Debian's gdb has no Arm target, gdb-multiarch has).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
mode=m4f
args=()
while [ $# -gt 0 ]; do
  case $1 in
    --host) mode=host; args+=(--host) ;;
    --aarch64) mode=a64; args+=(--aarch64) ;;
    --after-updates) args+=(--after-updates "$2"); shift ;;
    -h|--help) sed -n '2,40p' "$0"; exit 0 ;;
    *) image=$1 ;;
  esac
  shift
done
case $mode in
  host)
    image=${image:-$root/build/release/targets/cortex-m/iwpgpe-fw-reaching-bench}
    tools=(valgrind:valgrind vgdb:valgrind nm:binutils readelf:binutils) ;;
  a64)
    image=${image:-$root/build/aarch64/targets/cortex-m/iwpgpe-fw-reaching-bench}
    tools=(qemu-aarch64:qemu-user aarch64-linux-gnu-nm:binutils-aarch64-linux-gnu
           aarch64-linux-gnu-objdump:binutils-aarch64-linux-gnu readelf:binutils)
    [ -d /usr/aarch64-linux-gnu/lib ] || { echo "profile.sh: no /usr/aarch64-linux-gnu (apt-get install libc6-arm64-cross)" >&2; exit 2; } ;;
  *)
    image=${image:-$root/build/cortex-m4f/targets/cortex-m/iwpgpe-fw-reaching-bench.elf}
    tools=(qemu-system-arm:qemu-system-arm arm-none-eabi-nm:binutils-arm-none-eabi) ;;
esac
for t in "${tools[@]}" /usr/bin/python3:python3; do
  command -v "${t%%:*}" >/dev/null || { echo "profile.sh: ${t%%:*} not found (apt-get install ${t#*:})" >&2; exit 2; }
done
[ -f "$image" ] || { echo "profile.sh: no $image (build it first: see the header)" >&2; exit 2; }
exec /usr/bin/python3 "$here/profile.py" "${args[@]}" "$image" "${PROFILE_OUT:-$here/profile}"
