#!/usr/bin/env bash
# Records from before the one run-record format (port/README.md, "Run
# record"; magic "IWRR") are refused as an old format: host-sim's own
# "IWHS" records cannot be resumed any more (an intended format change).
# fixtures/before_schema.record and before_schema.partial.csv are what an
# older host-sim (8047049, before the option schema) left when killed (-9)
# after 14 of 40 updates of
#   --task reaching --updates 40 --learning-rate 0.2 --weighting self-normalized
#   --quiet --checkpoint before_schema.record --csv before_schema.partial.csv
# and before_schema.full.csv is its uninterrupted run.
#  1. That IWHS record: exit 2, a message naming the older format, the
#     record and the CSV left as they were (not cut, not overwritten).
#  2. The same run state re-framed as a run record, field for field
#     (fixtures/before_schema.iwrr.record, made by fixtures/reframe_record.py
#     from before_schema.record), still resumes, to the same curve as that
#     binary's uninterrupted run (every column but elapsed_s): the options
#     fingerprint and the learner's checkpoint are unchanged since 8047049.
#     That holds while its learner checkpoint's format version
#     (checkpoint::kFormatVersion, u16 after the "IWPC" magic) is this
#     build's. A learner row added since (IWPGPE_PGPE_TABLE_LATER) moves
#     the version by design: then the record must be refused instead (exit
#     2, "version_mismatch", the record and the CSV untouched).
#  3. The re-framed record under another option is refused (exit 2), so a
#     fingerprint that ignores options fails too.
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
"$bin" "${args[@]}" --checkpoint "$tmp/record" --csv "$tmp/curve.csv" --resume 2> "$tmp/err"
rc=$?
if [ "$rc" -ne 2 ] || ! grep -q "older format" "$tmp/err"; then
  echo "FAIL: the IWHS record was not refused as an older format (exit $rc): $(cat "$tmp/err")"; fail=1
elif ! cmp -s "$tmp/record" "$here/before_schema.record" || ! cmp -s "$tmp/curve.csv" "$here/before_schema.partial.csv"; then
  echo "FAIL: refusing the IWHS record changed the record or the CSV"; fail=1
else
  echo "ok   the IWHS record is refused as an older format, files untouched: $(cat "$tmp/err")"
fi

# The learner checkpoint format version in a record: the u16 after "IWPC".
learner_format() {
  local at
  at=$(grep -obUaF IWPC "$1" | head -1 | cut -d: -f1)
  [ -n "$at" ] && od -An -tu2 -j $((at + 4)) -N2 --endian=little "$1" | tr -d ' '
}
"$bin" --task reaching --updates 1 --quiet --checkpoint "$tmp/fresh" --csv "$tmp/fresh.csv" 2> "$tmp/err" ||
  { echo "FAIL: a fresh one-update run failed: $(cat "$tmp/err")"; exit 1; }
fixture_format=$(learner_format "$here/before_schema.iwrr.record")
current_format=$(learner_format "$tmp/fresh")
[ -n "$fixture_format" ] && [ -n "$current_format" ] || { echo "FAIL: no learner checkpoint in the records"; exit 1; }

cp "$here/before_schema.iwrr.record" "$tmp/record"
cp "$here/before_schema.partial.csv" "$tmp/curve.csv"
if [ "$fixture_format" != "$current_format" ]; then
  "$bin" "${args[@]}" --checkpoint "$tmp/record" --csv "$tmp/curve.csv" --resume 2> "$tmp/err"
  rc=$?
  if [ "$fixture_format" -gt "$current_format" ]; then
    echo "FAIL: the fixture's learner format $fixture_format is newer than this build's $current_format"; fail=1
  elif [ "$rc" -ne 2 ] || ! grep -q "learner was refused: version_mismatch" "$tmp/err"; then
    echo "FAIL: the record of learner format $fixture_format (this build: $current_format) was not refused as" \
      "a version mismatch (exit $rc): $(cat "$tmp/err")"; fail=1
  elif ! cmp -s "$tmp/record" "$here/before_schema.iwrr.record" || ! cmp -s "$tmp/curve.csv" "$here/before_schema.partial.csv"; then
    echo "FAIL: refusing the older learner format changed the record or the CSV"; fail=1
  else
    echo "ok   the re-framed record (learner format $fixture_format, this build $current_format) is refused: $(cat "$tmp/err")"
  fi
elif ! "$bin" "${args[@]}" --checkpoint "$tmp/record" --csv "$tmp/curve.csv" --resume 2> "$tmp/err"; then
  echo "FAIL: the re-framed record did not resume: $(cat "$tmp/err")"; fail=1
elif ! diff <(learning_columns "$tmp/curve.csv") <(learning_columns "$here/before_schema.full.csv") > "$tmp/diff"; then
  echo "FAIL: the resumed curve differs from the older binary's uninterrupted run:"; head "$tmp/diff"; fail=1
else
  echo "ok   the re-framed record (learner format $current_format) resumed; the curve equals the older uninterrupted run"
fi

cp "$here/before_schema.iwrr.record" "$tmp/record"
cp "$here/before_schema.partial.csv" "$tmp/curve.csv"
"$bin" "${args[@]}" --learning-rate 0.21 --checkpoint "$tmp/record" --csv "$tmp/curve.csv" --resume 2> "$tmp/err"
rc=$?
if [ "$rc" -ne 2 ] || ! grep -q "other options" "$tmp/err"; then
  echo "FAIL: the record resumed under another --learning-rate (exit $rc)"; fail=1
else
  echo "ok   the record is refused under another --learning-rate"
fi
exit $fail
