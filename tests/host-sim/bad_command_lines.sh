#!/usr/bin/env bash
# host-sim command line: every bad command line below must exit 2
# with a message on stderr (never a silent wrong result, a 0 exit or a hang),
# and a few good ones must be parsed exactly. Usage: bad_command_lines.sh BIN
set -u
bin=$1
fail=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
z55=$(printf '0 %.0s' $(seq 55))
# expect_2 "stdin or -" "message fragment" args...
expect_2() {
  local input=$1 want=$2; shift 2
  local rc
  if [ "$input" = - ]; then
    timeout 20 "$bin" --no-csv --quiet "$@" < /dev/null > "$tmp/out" 2> "$tmp/err"; rc=$?
  else
    printf '%s\n' "$input" | timeout 20 "$bin" --no-csv --quiet "$@" > "$tmp/out" 2> "$tmp/err"; rc=$?
  fi
  if [ "$rc" -ne 2 ] || ! grep -q -- "$want" "$tmp/err"; then
    echo "FAIL: iwpgpe-host-sim $* (stdin: ${input:0:40}...): exit $rc, stderr: $(head -c 300 "$tmp/err")"
    fail=1
  else
    echo "ok   exit 2: $* -> $(head -1 "$tmp/err")"
  fi
}
# malformed and out-of-range values, options that exclude each other or do not apply
expect_2 - "bad value for --updates" --updates 4294967296
expect_2 - "exclude each other" --updates 3 --trials 10
expect_2 - "exclude each other" --trials 10 --updates 3
expect_2 - "bad value for --trials" --trials -1
expect_2 - "bad value for --inner-steps" --inner-steps 0
expect_2 - "bad value for --inner-steps" --inner-steps 17
expect_2 - "out of range" --ess-rate-exponent 2.5
expect_2 - "out of range" --stddev-path-gain 1.5
expect_2 - "out of range" --initial-stddev-bias 0
expect_2 - "does not apply to --learner reinforce" --learner reinforce --inner-steps 2
expect_2 - "does not apply to --learner reinforce" --learner reinforce --feature-stddev
expect_2 - "need the natural step" --step-rule fixed --ess-rate-exponent 0.5
expect_2 - "bad value for --N" --N 4294967297
expect_2 - "bad value for --seed" --seed 18446744073709551616
expect_2 - "bad value for --seed" --seed -1
expect_2 - "bad value for --seed" --seed 9.007199254740993e15
expect_2 "$(printf '1e308 %.0s' $(seq 55))" "exceeds" --evaluate
expect_2 "$(printf '1e999 %.0s' $(seq 55))" "not a finite number" --evaluate
expect_2 "$(printf 'nan %.0s' $(seq 55))" "not a finite number" --evaluate
expect_2 "$z55 foo" "not a finite number" --evaluate
expect_2 "${z55}1" "more than 55 numbers" --evaluate
expect_2 "0 0 0" "expected 55 numbers, got 3" --evaluate
expect_2 "$z55" "expected 75 numbers" --evaluate --task cart-pole
expect_2 - "out of range" --initial-stddev 1e308 --max-stddev 1e308 --updates 1
expect_2 - "unknown value for --step-rule" --learner reinforce --step-rule bogus
expect_2 - "does not apply to --learner reinforce" --learner reinforce --weighting balance
expect_2 - "unknown value for --weighting" --learner reinforce --weighting foo
expect_2 - "does not apply to --learner reinforce" --learner reinforce --step-rule natural
expect_2 - "bad value for --Nprime" --Nprime 0
expect_2 - "below N" --N 4 --Nprime 3
expect_2 - "below N" --N 10 --Nprime 5
# more of the same kind
expect_2 - "unknown value for --step-rule" --step-rule bogus
expect_2 - "bad value for --updates" --updates 1.5
expect_2 - "bad value for --updates" --updates 1e3
expect_2 - "bad value for --updates" --updates ' 5'
expect_2 - "bad number for --learning-rate" --learning-rate nan
expect_2 - "bad number for --learning-rate" --learning-rate 0x10
expect_2 - "bad number for --learning-rate" --learning-rate 0.5abc
expect_2 - "out of range" --learning-rate 0
expect_2 - "out of range" --min-ess-fraction 2
# a missing value: CLI11's message ("--seed: 1 required S missing"), by the
# flag's value name
expect_2 - "iwpgpe-host-sim: --seed: 1 required S missing" --seed
expect_2 - "iwpgpe-host-sim: --learning-rate: 1 required x missing" --learning-rate
expect_2 - "unknown option --bogus" --bogus
expect_2 - "unknown option stray" stray
expect_2 - "unknown option --bogus" --bogus=1
# the number rules, whichever way the value is given: decimal digits only for
# integers (no hex, sign, exponent, point, spaces, trailing junk), one finite
# decimal number for reals (no hex, inf, nan, spaces, trailing junk)
for bad in 0x10 5abc ' 5' '5 ' +5 -5 1e3 1.0 4294967296; do
  expect_2 - "bad value for --N" --N "$bad"
  expect_2 - "bad value for --N" --N="$bad"
done
for bad in 0x10 0x1p-2 0.5abc ' 0.5' '0.5 ' inf nan 1e999 '0.5,0.6'; do
  expect_2 - "bad number for --learning-rate" --learning-rate "$bad"
  expect_2 - "bad number for --learning-rate" --learning-rate="$bad"
done
expect_2 - "bad value for --N" --N ''
expect_2 - "bad number for --learning-rate" --learning-rate ''
expect_2 - "iwpgpe-host-sim: --N: 1 required n missing" --N=  # an empty = value is a missing one (CLI11)
expect_2 - "bad value for --seed" --seed 0x10
expect_2 - "bad value for --seed" --seed ' 1'
expect_2 - "bad value for --fault-seed" --fault-seed 1x
expect_2 - "bad number for --fault-rate" --fault-rate 0x1
expect_2 - "bad number for --reach-policy" --reach-policy ' 1'
expect_2 - "unknown learner" --learner foo
expect_2 - "unknown preset" --preset foo
expect_2 - "does not apply to --learner pgpe" --learner pgpe --Nprime 10
expect_2 - "need the natural step" --step-rule fixed --max-kl-step 1
expect_2 - "min-stddev <= initial-stddev" --initial-stddev 0.1 --min-stddev 0.2
expect_2 - "even N" --symmetric --N 5
# good command lines: exact, and defaults from the library
if ! "$bin" --seed 9007199254740993 --print-config | grep -qx "seed 9007199254740993"; then
  echo "FAIL: --seed 9007199254740993 not parsed exactly"; fail=1
else echo "ok   --seed 9007199254740993 parsed exactly"; fi
if ! "$bin" --seed 18446744073709551615 --print-config | grep -qx "seed 18446744073709551615"; then
  echo "FAIL: --seed 2^64-1 not parsed exactly"; fail=1
else echo "ok   --seed 2^64-1 parsed exactly"; fi
"$bin" --print-config | grep -v '^learner ' > "$tmp/default"
"$bin" --learner pgpe --print-config | grep -v '^learner ' > "$tmp/pgpe"
if [ "$(diff "$tmp/default" "$tmp/pgpe" | grep -c '^[<>]')" -ne 2 ] || ! grep -qx "estimator on-policy" "$tmp/pgpe"; then
  echo "FAIL: --learner pgpe is not the default with the on-policy estimator:"; diff "$tmp/default" "$tmp/pgpe"; fail=1
else echo "ok   pgpe = default + on-policy"; fi
if ! diff <("$bin" --learner iwpgpe-paper --print-config | grep -v '^learner ') \
          <("$bin" --preset paper --print-config | grep -v '^learner ') > /dev/null; then
  echo "FAIL: --learner iwpgpe-paper differs from --preset paper"; fail=1
else echo "ok   iwpgpe-paper = --preset paper"; fi
if ! "$bin" --learning-rate 0.25 --print-config | grep -qx "learning_rate 0.25"; then
  echo "FAIL: --learning-rate not applied"; fail=1
else echo "ok   an option overrides its field"; fi
if [ "$("$bin" --evaluate <<< "$z55" | wc -w)" -ne 2 ]; then echo "FAIL: --evaluate of θ = 0"; fail=1
else echo "ok   --evaluate of θ = 0 prints 'return metric'"; fi
# choices: the C ABI's spellings and host-sim's older ones name the same value
same_config() {  # same_config "what" "args A" "args B"
  if ! diff <("$bin" $2 --print-config) <("$bin" $3 --print-config) > /dev/null; then
    echo "FAIL: $1: '$2' and '$3' differ"; fail=1
  else echo "ok   $1: '$2' = '$3'"; fi
}
same_config "C spelling" "--weighting self_normalized" "--weighting self-normalized"
same_config "C spelling" "--weighting balance_heuristic" "--weighting balance"
same_config "C spelling" "--window adaptive_ess" "--window adaptive"
same_config "= form" "--N=4 --learning-rate=0.25" "--N 4 --learning-rate 0.25"
same_config "last wins" "--learning-rate 0.3 --learning-rate 0.25" "--learning-rate 0.25"
same_config "last wins" "--symmetric --no-symmetric" "--no-symmetric"
if ! "$bin" --weighting self_normalized --print-config | grep -qx "weighting self-normalized"; then
  echo "FAIL: --weighting self_normalized not applied"; fail=1
else echo "ok   --weighting self_normalized applied"; fi
exit $fail
