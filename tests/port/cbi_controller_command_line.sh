#!/usr/bin/env bash
# iwpgpe-cbi-controller's command line: every bad one exits 2 with its
# message before the CAN bus is touched; the number rules are
# targets/common/strict_number.hpp's (no hex, no leading or trailing spaces
# or junk, no sign on an integer), whichever way the value is given
# (--flag VALUE or --flag=VALUE). A good command line gets past the parse
# (to "cannot open CAN interface" on an interface that does not exist).
# Usage: cbi_controller_command_line.sh BIN
set -u
bin=$1
fail=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# expect_2 "message fragment" args...
expect_2() {
  local want=$1; shift
  local rc
  timeout 20 "$bin" --interface iwpgpe-none0 --no-realtime --quiet "$@" < /dev/null > "$tmp/out" 2> "$tmp/err"; rc=$?
  if [ "$rc" -ne 2 ] || ! grep -q -- "$want" "$tmp/err"; then
    echo "FAIL: iwpgpe-cbi-controller $*: exit $rc, stderr: $(head -c 300 "$tmp/err")"
    fail=1
  else
    echo "ok   exit 2: $* -> $(head -1 "$tmp/err")"
  fi
}
for form in sep eq; do
  opt() { if [ $form = eq ]; then printf '%s\n' "$1=$2"; else printf '%s\n%s\n' "$1" "$2"; fi; }
  while IFS='|' read -r flag bad want; do
    mapfile -t args < <(opt "$flag" "$bad")
    expect_2 "iwpgpe-cbi-controller: $want" "${args[@]}"
  done <<'TABLE'
--updates|0x10|--updates needs 0..1000000
--updates| 5|--updates needs 0..1000000
--updates|5 |--updates needs 0..1000000
--updates|+5|--updates needs 0..1000000
--updates|5abc|--updates needs 0..1000000
--updates|1e3|--updates needs 0..1000000
--updates|1000001|--updates needs 0..1000000
--seed|-1|--seed needs an unsigned integer
--seed|18446744073709551616|--seed needs an unsigned integer
--seed|0x1|--seed needs an unsigned integer
--seam-fd|1000001|--seam-fd needs a file descriptor
--rate-hz|0x3e8|--rate-hz needs a number
--rate-hz| 1000|--rate-hz needs a number
--rate-hz|1000x|--rate-hz needs a number
--rate-hz|inf|--rate-hz needs a number
--rate-hz|300|--rate-hz must divide 1000 Hz
--rate-hz|250|--rate-hz below 500 Hz
--rate-hz|100|--rate-hz below 500 Hz
--max-missed-cycles|1001|--max-missed-cycles needs 0..1000
--max-missed-cycles|-1|--max-missed-cycles needs 0..1000
--max-missed-cycles|2.5|--max-missed-cycles needs 0..1000
--duration-s|-1|--duration-s needs a number >= 0
--duration-s|nan|--duration-s needs a number >= 0
--state-wait-us|1e999|--state-wait-us needs a number >= 0
--stale-ms|0|--stale-ms needs (0, 10000]
--rearm-ms|60001|--rearm-ms needs (0, 60000]
--torque-scale|1.5|--torque-scale needs (0, 1]
--velocity-scale|0x1p-1|--velocity-scale needs (0, 1]
--task|bogus|--task must be reaching or cart-pole
--checkpoint-every|hourly|--checkpoint-every needs trial or update
TABLE
done
expect_2 "iwpgpe-cbi-controller: --checkpoint needs a file" --checkpoint ''
expect_2 "iwpgpe-cbi-controller: --seed: 1 required N missing" --seed
expect_2 "iwpgpe-cbi-controller: unknown option '--bogus'" --bogus
expect_2 "iwpgpe-cbi-controller: unknown option 'stray'" stray
expect_2 "iwpgpe-cbi-controller: --resume needs --checkpoint FILE" --resume
# good command lines: parsed, then the missing interface
expect_2 "cannot open CAN interface 'iwpgpe-none0'" --updates 5 --seed 18446744073709551615 --rate-hz 500 \
  --torque-scale 0.5 --velocity-scale=1 --stale-ms 10 --rearm-ms 200 --duration-s 0 --task cart-pole \
  --checkpoint-every update --no-evaluate --max-missed-cycles 0
if ! "$bin" --help | grep -q -- "--interface NAME"; then echo "FAIL: --help"; fail=1; else echo "ok   --help"; fi
exit $fail
