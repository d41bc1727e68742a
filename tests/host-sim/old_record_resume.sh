#!/usr/bin/env bash
# A run record written by an older host-sim (8047049, before the option
# schema) must still resume: fixtures/before_schema.record and
# before_schema.partial.csv are what that binary left when killed (-9) after
# 14 of 40 updates of
#   --task reaching --updates 40 --learning-rate 0.2 --weighting self-normalized
#   --quiet --checkpoint before_schema.record --csv before_schema.partial.csv
# and before_schema.full.csv is its uninterrupted run. The resumed curve must
# equal it (every column but elapsed_s); the same record under another option
# must be refused (exit 2), so a fingerprint that ignores options fails too.
# Usage: old_record_resume.sh BIN
set -u
bin=$1
here=$(cd "$(dirname "$0")" && pwd)/fixtures
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(--task reaching --updates 40 --learning-rate 0.2 --weighting self-normalized --quiet)
fail=0
learning_columns() { cut -d, -f1-23 "$1"; }  # every column before elapsed_s
[ "$(head -1 "$here/before_schema.full.csv" | cut -d, -f24)" = elapsed_s ] || { echo "FAIL: fixture layout"; exit 1; }

cp "$here/before_schema.record" "$tmp/record"
cp "$here/before_schema.partial.csv" "$tmp/curve.csv"
if ! "$bin" "${args[@]}" --checkpoint "$tmp/record" --csv "$tmp/curve.csv" --resume 2> "$tmp/err"; then
  echo "FAIL: the older record did not resume: $(cat "$tmp/err")"; fail=1
elif ! diff <(learning_columns "$tmp/curve.csv") <(learning_columns "$here/before_schema.full.csv") > "$tmp/diff"; then
  echo "FAIL: the resumed curve differs from the older binary's uninterrupted run:"; head "$tmp/diff"; fail=1
else
  echo "ok   the older record resumed; the curve equals the older uninterrupted run"
fi

cp "$here/before_schema.record" "$tmp/record"
cp "$here/before_schema.partial.csv" "$tmp/curve.csv"
"$bin" "${args[@]}" --learning-rate 0.21 --checkpoint "$tmp/record" --csv "$tmp/curve.csv" --resume 2> "$tmp/err"
rc=$?
if [ "$rc" -ne 2 ] || ! grep -q "other options" "$tmp/err"; then
  echo "FAIL: the record resumed under another --learning-rate (exit $rc)"; fail=1
else
  echo "ok   the record is refused under another --learning-rate"
fi
exit $fail
