#!/usr/bin/env bash
# can-vm.sh — run a shell test script inside a small Linux VM that has the
# real SocketCAN stack (can, can-raw, can-dev, vcan) and a CAN FD vcan0 up.
#
# The build machine's own kernel has no CAN and no /dev/kvm, so this boots a
# stock Debian 12 kernel (linux-image-amd64's current ABI package, fetched with
# `apt-get download` and cached) under qemu-system-x86_64 in software
# emulation (TCG), with a busybox initramfs made here on each run.
#
# Usage: can-vm.sh [options] GUEST_SCRIPT [FILE...] [-- GUEST_ARGS...]
#   GUEST_SCRIPT  shell script run by the guest's busybox sh as
#                 `sh /iwpgpe/guest-test.sh GUEST_ARGS...`, cwd /iwpgpe;
#                 its exit status is this script's exit status.
#   FILE...       put in the guest's /iwpgpe (flat, by base name; /iwpgpe is
#                 first on PATH). ELF executables bring their shared
#                 libraries (ldd) and the dynamic loader along.
# Options:
#   --log FILE      serial console log (default: a file in the work dir)
#   --timeout SEC   wall-clock limit for the VM (default 600, IWPGPE_VM_TIMEOUT)
#   --mem SIZE      guest memory (default 512M, IWPGPE_VM_MEM)
#   --smp N         guest CPUs (default 2, IWPGPE_VM_SMP)
#   --env NAME=VAL  exported in the guest before GUEST_SCRIPT runs (repeatable)
#   --keep          keep the work dir (initramfs tree, log)
#   --python SCRIPT put /usr/bin/python3 into the guest with every file the
#                   python script SCRIPT imports: `/usr/bin/python3 -I SCRIPT
#                   --list-imports`, run here, must print them (absolute
#                   paths, one a line: modules, their .pyc, extension .so
#                   files, which bring their ldd libraries); they keep their
#                   paths and times (so the .pyc stay valid). SCRIPT itself
#                   is a FILE like any other
#   --expect-status N  exit 0 iff the guest script exited N (1 otherwise):
#                   for tests that the status really passes out
#   -h, --help
# Environment:
#   IWPGPE_VM_CACHE       kernel cache (default ~/.cache/iwpgpe-vm)
#   IWPGPE_VM_KERNEL_PKG  kernel package to use instead of resolving
#                         linux-image-amd64 (e.g. linux-image-6.1.0-58-amd64)
#   IWPGPE_VM_CPU         qemu -cpu model (default: qemu's own)
#   IWPGPE_VM_NO_LOCK     set: do not wait for other can-vm.sh VMs on this
#                         machine (by default one boots at a time, flock on
#                         <cache>/vm.lock)
#
# Exit status: the guest script's status, passed out through the serial
# console as a line `IWPGPE-VM-EXIT=<n>`; no marker (guest crashed, hung,
# timed out) → 124 on timeout, else 125; set-up errors → 2.
set -euo pipefail

die() { echo "can-vm: error: $*" >&2; exit 2; }
note() { echo "can-vm: $*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }

t_start=$(now)

log_file=""
timeout_s=${IWPGPE_VM_TIMEOUT:-600}
mem=${IWPGPE_VM_MEM:-512M}
smp=${IWPGPE_VM_SMP:-2}
keep=0
expect_status=""
guest_env=()
python_script=""
guest_script=""
files=()
guest_args=()

while (($#)); do
  case "$1" in
    --log) log_file=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --mem) mem=$2; shift 2 ;;
    --smp) smp=$2; shift 2 ;;
    --env) [[ $2 == *=* ]] || die "--env wants NAME=VALUE, got '$2'"; guest_env+=("$2"); shift 2 ;;
    --keep) keep=1; shift ;;
    --python) python_script=$2; shift 2 ;;
    --expect-status) [[ $2 =~ ^[0-9]+$ ]] || die "--expect-status wants a number"; expect_status=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}"; exit 0 ;;
    --) shift; guest_args=("$@"); break ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) if [[ -z $guest_script ]]; then guest_script=$1; else files+=("$1"); fi; shift ;;
  esac
done
[[ -n $guest_script ]] || die "no guest script (see --help)"
[[ -f $guest_script ]] || die "guest script '$guest_script' not found"
for f in "${files[@]}"; do [[ -f $f ]] || die "file '$f' not found"; done
[[ -z $python_script || -f $python_script ]] || die "--python script '$python_script' not found"

for tool in qemu-system-x86_64 busybox dpkg-deb apt-get apt-cache ldd timeout; do
  command -v "$tool" >/dev/null || die "$tool not found (run scripts/setup.sh)"
done
busybox_bin=$(command -v busybox)
if ldd "$busybox_bin" >/dev/null 2>&1; then
  die "$busybox_bin is dynamically linked: install busybox-static"
fi

# ---------------------------------------------------------------- kernel ----
cache=${IWPGPE_VM_CACHE:-$HOME/.cache/iwpgpe-vm}
mkdir -p "$cache"
can_modules=(can-dev can can-raw vcan)

resolve_kernel_pkg() {
  if [[ -n ${IWPGPE_VM_KERNEL_PKG:-} ]]; then echo "$IWPGPE_VM_KERNEL_PKG"; return; fi
  # the candidate linux-image-amd64's Depends: linux-image-<abi>-amd64
  apt-cache depends linux-image-amd64 2>/dev/null |
    awk '$1 == "Depends:" && $2 ~ /^linux-image-[0-9].*-amd64$/ { print $2; exit }'
}

# modinfo's depends field of a .ko (kmod's modinfo if any, else read the
# NUL-separated .modinfo strings straight from the file).
ko_depends() {
  local d=""
  if command -v modinfo >/dev/null && [[ $(readlink -f "$(command -v modinfo)") != *busybox* ]]; then
    d=$(modinfo -F depends "$1" 2>/dev/null || true)
  else
    d=$(tr '\0' '\n' <"$1" | sed -n 's/^depends=//p' | head -n1)
  fi
  echo "${d//,/ }"
}

# extract vmlinuz + the CAN modules (decompressed) of a .deb into $1
extract_kernel() {
  local deb=$1 out=$2 tmp f name
  tmp=$(mktemp -d "$cache/extract.XXXXXX")
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" --wildcards \
    './boot/vmlinuz-*' './lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*' \
    2>/dev/null || dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" --wildcards \
    './boot/vmlinuz-*' './usr/lib/modules/*/kernel/net/can/*' './usr/lib/modules/*/kernel/drivers/net/can/*'
  mkdir -p "$tmp/out/modules"
  f=$(find "$tmp/boot" -name 'vmlinuz-*' | head -n1)
  [[ -n $f ]] || die "no vmlinuz in $deb"
  cp "$f" "$tmp/out/vmlinuz"
  for name in "${can_modules[@]}"; do
    f=$(find "$tmp" -path "$tmp/out" -prune -o \( -name "$name.ko" -o -name "$name.ko.xz" -o -name "$name.ko.zst" -o -name "$name.ko.gz" \) -print | head -n1)
    [[ -n $f ]] || die "$name.ko not in $deb (a kernel flavour without CAN? use linux-image-amd64, not -cloud)"
    case "$f" in
      *.xz) busybox xz -dc "$f" >"$tmp/out/modules/$name.ko" ;;
      *.gz) busybox gzip -dc "$f" >"$tmp/out/modules/$name.ko" ;;
      *.zst) command -v zstd >/dev/null || die "zstd needed for $f"; zstd -qdc "$f" >"$tmp/out/modules/$name.ko" ;;
      *) cp "$f" "$tmp/out/modules/$name.ko" ;;
    esac
  done
  # insmod order: each module after the modules it depends on
  local order=() left=("${can_modules[@]}") progress m dep ok
  while ((${#left[@]})); do
    progress=0
    for m in "${left[@]}"; do
      ok=1
      for dep in $(ko_depends "$tmp/out/modules/$m.ko"); do
        [[ " ${can_modules[*]} " == *" $dep "* ]] || die "$m.ko depends on $dep, which is not extracted"
        [[ " ${order[*]} " == *" $dep "* ]] || ok=0
      done
      if ((ok)); then order+=("$m"); progress=1; fi
    done
    local rest=()
    for m in "${left[@]}"; do [[ " ${order[*]} " == *" $m "* ]] || rest+=("$m"); done
    left=("${rest[@]+"${rest[@]}"}")
    ((progress)) || die "module dependency cycle among ${left[*]}"
  done
  printf '%s\n' "${order[@]}" >"$tmp/out/modules/order"
  rm -rf "$out"
  mv "$tmp/out" "$out"
  rm -rf "$tmp"
}

t_kernel=$(now)
pkg=$(resolve_kernel_pkg || true)
if [[ -z $pkg ]]; then
  # no apt lists (or no candidate): fall back to the newest kernel cached
  kdir=$(find "$cache" -mindepth 1 -maxdepth 1 -type d -name 'linux-image-*' -exec test -f '{}/vmlinuz' ';' -print | sort -V | tail -n1)
  [[ -n $kdir ]] || die "cannot resolve linux-image-amd64 with apt-cache (run 'apt-get update') and nothing is cached in $cache"
  note "apt-cache could not resolve linux-image-amd64; using cached $(basename "$kdir")"
else
  kdir=$cache/$pkg
  if [[ ! -f $kdir/vmlinuz || ! -f $kdir/modules/order ]]; then
    deb=$(find "$cache" -maxdepth 1 -name "${pkg}_*.deb" | sort -V | tail -n1)
    if [[ -z $deb ]]; then
      note "downloading $pkg into $cache"
      if ! (cd "$cache" && apt-get download -q "$pkg" 2>&1 | grep -v "couldn't be accessed by user '_apt'"); then
        # stale lists can name a version the mirror no longer has
        [[ $(id -u) -eq 0 ]] || die "apt-get download $pkg failed (try: sudo apt-get update)"
        note "download failed; apt-get update and retry"
        apt-get update -qq
        pkg=$(resolve_kernel_pkg); kdir=$cache/$pkg
        (cd "$cache" && apt-get download -q "$pkg") || die "apt-get download $pkg failed"
      fi
      deb=$(find "$cache" -maxdepth 1 -name "${pkg}_*.deb" | sort -V | tail -n1)
      [[ -n $deb ]] || die "apt-get download left no ${pkg}_*.deb in $cache"
    fi
    note "extracting vmlinuz and CAN modules from $(basename "$deb")"
    extract_kernel "$deb" "$kdir"
  fi
fi
mapfile -t mod_order <"$kdir/modules/order"
note "kernel $(basename "$kdir") (modules in order: ${mod_order[*]}); ready in $(since "$t_kernel") s"

# ------------------------------------------------------------- initramfs ----
t_initrd=$(now)
work=$(mktemp -d "${TMPDIR:-/tmp}/iwpgpe-vm.XXXXXX")
qemu_pid=""
# shellcheck disable=SC2317  # run by the traps
stop_qemu() { if [[ -n $qemu_pid ]]; then kill "$qemu_pid" 2>/dev/null || true; wait "$qemu_pid" 2>/dev/null || true; qemu_pid=""; fi; }
# shellcheck disable=SC2317
cleanup() { stop_qemu; if ((keep)); then note "work dir kept: $work"; else rm -rf "$work"; fi; }
trap cleanup EXIT
trap 'echo "can-vm: interrupted; stopping the VM" >&2; exit 143' TERM INT HUP
root=$work/root
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,lib/modules,proc,sys,dev,tmp,run,iwpgpe,etc}

cp "$busybox_bin" "$root/bin/busybox"
for applet in $("$root/bin/busybox" --list); do
  [[ $applet == busybox || $applet == */* ]] && continue
  ln -s busybox "$root/bin/$applet"
done

# copy an ELF file to $root$2 (or its own path) and, if dynamic, its libraries
# (ldd's resolved paths, kept as they are) and the loader
copy_with_libs() {
  local src=$1 dst=${2:-$1} lib
  mkdir -p "$root$(dirname "$dst")"
  cp -L "$src" "$root$dst"
  chmod +x "$root$dst" 2>/dev/null || true
  ldd "$src" >/dev/null 2>&1 || return 0   # static, or not a program
  while read -r lib; do
    [[ -n $lib && -e $root$lib ]] && continue
    [[ -n $lib ]] || continue
    mkdir -p "$root$(dirname "$lib")"
    cp -L "$lib" "$root$lib"
  done < <(ldd "$src" | awk '/=> \// { print $3 } /^[[:space:]]*\/[^ ]+ \(0x/ { print $1 }')
}
is_elf() { [[ $(head -c4 "$1" | od -An -c | tr -d ' ') == '177ELF' ]]; }

for tool in candump cangen cansend; do
  p=$(command -v "$tool") || die "$tool not found (can-utils; run scripts/setup.sh)"
  copy_with_libs "$p" "/usr/bin/$tool"
done
# iproute2's ip as the fallback if busybox's ip cannot make a vcan link
if p=$(command -v ip) && [[ $(readlink -f "$p") != *busybox* ]]; then
  copy_with_libs "$p" /usr/sbin/ip-iproute2
fi

# python (--python): the interpreter and exactly the files the script imports
if [[ -n $python_script ]]; then
  [[ -x /usr/bin/python3 ]] || die "/usr/bin/python3 not found (run scripts/setup.sh)"
  py_list=$work/python-files
  /usr/bin/python3 -I "$python_script" --list-imports >"$py_list" ||
    die "/usr/bin/python3 -I $python_script --list-imports failed (missing python3-can / python3-canmatrix? run scripts/setup.sh)"
  [[ -s $py_list ]] || die "$python_script --list-imports listed nothing"
  py_real=$(readlink -f /usr/bin/python3)
  copy_with_libs "$py_real" "$py_real"
  [[ $py_real == /usr/bin/python3 ]] || ln -sf "$py_real" "$root/usr/bin/python3"
  while IFS= read -r f; do
    [[ $f == /* && -f $f ]] || die "$python_script --list-imports: '$f' is not a file"
  done <"$py_list"
  # extension modules with their libraries; the rest (.py, .pyc) in one tar
  # (-h: a symlinked module is copied as a file; -p: the times, which the
  # .pyc files are checked against)
  while IFS= read -r f; do copy_with_libs "$f" "$f"; done < <(grep '\.so$' "$py_list")
  grep -v '\.so$' "$py_list" | sed 's|^/||' | tar -C / -h --no-recursion -cf - -T - | tar -C "$root" -xpf - ||
    die "copying the python files failed"
  py_n=$(wc -l <"$py_list")
  note "python: $py_real + $py_n files for $(basename "$python_script") ($(du -sk "$root/usr/lib" | cut -f1) KiB under /usr/lib with the libraries)"
fi

for name in "${mod_order[@]}"; do cp "$kdir/modules/$name.ko" "$root/lib/modules/"; done
printf '%s\n' "${mod_order[@]}" >"$root/lib/modules/order"

for f in "${files[@]}"; do
  base=$(basename "$f")
  [[ ! -e $root/iwpgpe/$base ]] || die "two files named $base"
  if is_elf "$f"; then copy_with_libs "$f" "/iwpgpe/$base"; else cp -L "$f" "$root/iwpgpe/$base"; fi
done
cp "$guest_script" "$root/iwpgpe/guest-test.sh"
{
  for kv in "${guest_env[@]+"${guest_env[@]}"}"; do
    printf 'export %s=%q\n' "${kv%%=*}" "${kv#*=}"
  done
  printf 'set --'; for a in "${guest_args[@]+"${guest_args[@]}"}"; do printf ' %q' "$a"; done; printf '\n'
} >"$root/iwpgpe/.env"

echo 'root:x:0:0:root:/root:/bin/sh' >"$root/etc/passwd"
echo 'root:x:0:' >"$root/etc/group"
printf '127.0.0.1 localhost\n' >"$root/etc/hosts"

cat >"$root/init" <<'INIT'
#!/bin/sh
# guest init (made by tests/vm/can-vm.sh): CAN stack up, run the test, report.
export PATH=/iwpgpe:/bin:/sbin:/usr/bin:/usr/sbin HOME=/root TERM=dumb
up() { read -r u _ </proc/uptime; echo "$u"; }
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev 2>/dev/null || mount -t tmpfs tmpfs /dev
mkdir -p /dev/pts /dev/shm /root
mount -t tmpfs tmpfs /tmp
mount -t tmpfs tmpfs /dev/shm
ip link set lo up 2>/dev/null
echo "IWPGPE-VM-INIT uptime=$(up) nproc=$(nproc)"
fail() { echo "guest init: $*"; echo "IWPGPE-VM-EXIT=125"; sync; poweroff -f; sleep 10; }
t0=$(up)
while read -r m; do
  insmod "/lib/modules/$m.ko" || fail "insmod $m.ko failed"
done </lib/modules/order
if ip link add dev vcan0 type vcan 2>/dev/null; then
  via="busybox ip"
else
  [ -x /usr/sbin/ip-iproute2 ] || fail "busybox ip cannot add a vcan link and iproute2's ip is absent"
  /usr/sbin/ip-iproute2 link add dev vcan0 type vcan || fail "ip link add dev vcan0 type vcan failed"
  via="iproute2 ip"
fi
ip link set vcan0 mtu 72 || fail "ip link set vcan0 mtu 72 failed (CAN FD)"
ip link set vcan0 up || fail "ip link set vcan0 up failed"
echo "IWPGPE-VM-CAN-UP uptime=$(up) (modules + vcan0 by $via, mtu $(cat /sys/class/net/vcan0/mtu): $(awk -v a="$t0" -v b="$(up)" 'BEGIN{printf "%.2f", b-a}') s)"
cd /iwpgpe
t1=$(up)
(. /iwpgpe/.env; exec sh /iwpgpe/guest-test.sh "$@")
rc=$?
echo "IWPGPE-VM-GUEST-DONE uptime=$(up) (guest script: $(awk -v a="$t1" -v b="$(up)" 'BEGIN{printf "%.2f", b-a}') s)"
echo "IWPGPE-VM-EXIT=$rc"
sync
poweroff -f
sleep 10
INIT
chmod +x "$root/init"

initrd=$work/initrd.cpio
if command -v cpio >/dev/null; then
  (cd "$root" && find . -print0 | LC_ALL=C sort -z | cpio --null -o -H newc --quiet) >"$initrd"
else
  (cd "$root" && find . | LC_ALL=C sort | busybox cpio -o -H newc 2>/dev/null) >"$initrd"
fi
note "initramfs $(du -k "$initrd" | cut -f1) KiB, ${#files[@]} file(s) + $(basename "$guest_script"); made in $(since "$t_initrd") s"

# ------------------------------------------------------------------ boot ----
log_file=${log_file:-$work/console.log}
mkdir -p "$(dirname "$log_file")"
: >"$log_file"
qemu=(qemu-system-x86_64 -machine q35 -accel tcg -m "$mem" -smp "$smp"
  -nographic -nodefaults -serial stdio -monitor none -no-reboot
  -kernel "$kdir/vmlinuz" -initrd "$initrd"
  -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init mitigations=off")
[[ -z ${IWPGPE_VM_CPU:-} ]] || qemu+=(-cpu "$IWPGPE_VM_CPU")
note "booting (timeout ${timeout_s} s, ${smp} CPU(s), ${mem}); console → $log_file"
# one VM at a time on this machine (ctest's RESOURCE_LOCK covers one ctest
# run only): two TCG guests on 2 cores ruin each other's timing
if [[ -z ${IWPGPE_VM_NO_LOCK:-} ]] && command -v flock >/dev/null; then
  exec 9>"$cache/vm.lock"
  if ! flock -n 9; then
    note "another can-vm.sh is running a VM here; waiting for it (up to ${timeout_s} s)"
    t_wait=$(now)
    flock -w "$timeout_s" 9 || die "still locked after ${timeout_s} s: $cache/vm.lock"
    note "waited $(since "$t_wait") s"
  fi
fi
t_boot=$(now)
mkfifo "$work/console.fifo"
# qemu in the background (so a signal to this script can stop it, see the
# traps), its console read here line by line
timeout --kill-after=10 "$timeout_s" "${qemu[@]}" </dev/null >"$work/console.fifo" 2>&1 &
qemu_pid=$!
while IFS= read -r line; do
  line=${line%$'\r'}
  printf '%s\n' "$line" >>"$log_file"
  printf '  | %s\n' "$line"
  case "$line" in
    *IWPGPE-VM-INIT\ *) note "guest init reached $(since "$t_boot") s after qemu start" ;;
    *IWPGPE-VM-CAN-UP\ *) note "CAN stack up $(since "$t_boot") s after qemu start" ;;
  esac
done <"$work/console.fifo"
qemu_rc=0
wait "$qemu_pid" || qemu_rc=$?
qemu_pid=""
note "qemu exited ($qemu_rc) after $(since "$t_boot") s; total $(since "$t_start") s"

rc=$(sed -n 's/^.*IWPGPE-VM-EXIT=\([0-9][0-9]*\)$/\1/p' "$log_file" | tail -n1)
if [[ -z $rc ]]; then
  if ((qemu_rc == 124 || qemu_rc == 137)); then
    echo "can-vm: FAIL: VM timed out after ${timeout_s} s without an exit marker" >&2; exit 124
  fi
  echo "can-vm: FAIL: no IWPGPE-VM-EXIT marker on the console (qemu status $qemu_rc)" >&2; exit 125
fi
note "guest test exit status $rc"
if [[ -n $expect_status ]]; then
  if ((rc == expect_status)); then note "as expected (--expect-status $expect_status)"; exit 0; fi
  echo "can-vm: FAIL: guest status $rc, expected $expect_status" >&2; exit 1
fi
exit "$rc"
