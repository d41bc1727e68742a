#!/usr/bin/env bash
# Soak (a script, not a ctest): host-sim learns both tasks for
# ROLLOUTS learning trials each under ASan + UBSan, with random sensor and
# actuator faults, checkpointing after every trial, killed with SIGKILL every
# KILL_MIN_S..KILL_MAX_S seconds and resumed. Next to it the same run is left
# alone. Checks, per task:
#   - zero sanitizer reports in every process's output;
#   - flat memory: the resident set size of the uninterrupted run, sampled
#     every RSS_EVERY_S seconds, grows by at most RSS_SLACK_KB after its
#     first sample past RSS_WARMUP_S (start-up: loading, ASan's shadow);
#   - the killed run's learning curve equals the uninterrupted one's (every
#     column but elapsed_s) and its final checkpoint is the same bytes;
#   - the final checkpoint reloads (a --resume of the finished run).
# Figures go to build/soak/report.md (the README quotes them).
#
#   bash scripts/soak.sh                         # 10,000 trials per task (about an hour on 2 cores)
#   ROLLOUTS=500 KILL_MAX_S=20 bash scripts/soak.sh   # a short one
#   SOAK_REPORT_ONLY=1 bash scripts/soak.sh      # the report again from build/soak's data
set -euo pipefail
cd "$(dirname "$0")/.."
ROLLOUTS=${ROLLOUTS:-10000}
FAULT_RATE=${FAULT_RATE:-0.3}
KILL_MIN_S=${KILL_MIN_S:-20}
KILL_MAX_S=${KILL_MAX_S:-120}
RSS_EVERY_S=${RSS_EVERY_S:-5}
RSS_SLACK_KB=${RSS_SLACK_KB:-4096}
RSS_WARMUP_S=${RSS_WARMUP_S:-30}
out=build/soak
mkdir -p "$out"

if [ -z "${SOAK_REPORT_ONLY:-}" ]; then
  cmake --preset sanitize > /dev/null
  cmake --build build/sanitize -j2 --target iwpgpe-host-sim > /dev/null
fi
sim=build/sanitize/targets/host-sim/iwpgpe-host-sim
updates=$(( (ROLLOUTS + 4) / 5 ))  # N = 5 learning trials per update (the default)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}

# rss_sampler PID FILE: appends "seconds,kB" every RSS_EVERY_S while PID lives.
rss_sampler() {
  local pid=$1 file=$2 t0=$SECONDS
  while kill -0 "$pid" 2> /dev/null; do
    local kb
    kb=$(awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2> /dev/null || true)
    [ -n "$kb" ] && echo "$((SECONDS - t0)),$kb" >> "$file"
    sleep "$RSS_EVERY_S"
  done
}

# soak_task TASK: both runs of one task; writes $out/TASK.result.
soak_task() {
  local task=$1 dir="$out/$1"
  rm -rf "$dir"
  mkdir -p "$dir"
  local common=(--task "$task" --updates "$updates" --seed 11 --fault-rate "$FAULT_RATE" --fault-seed 5)
  local start=$SECONDS

  # Left alone (one process: its RSS is the flat-memory figure).
  "$sim" "${common[@]}" --checkpoint "$dir/alone.ckpt" --csv "$dir/alone.csv" --quiet 2> "$dir/alone.err" &
  local alone=$!
  rss_sampler "$alone" "$dir/rss.csv" &
  local sampler=$!

  # Killed every KILL_MIN_S..KILL_MAX_S seconds and resumed.
  local kills=0 lives=0 rc
  RANDOM=$((7 + ${#task}))
  while :; do
    "$sim" "${common[@]}" --checkpoint "$dir/killed.ckpt" --resume --csv "$dir/killed.csv" --quiet \
      2> "$dir/killed.$lives.err" &
    local pid=$!
    local life=$((KILL_MIN_S + RANDOM % (KILL_MAX_S - KILL_MIN_S + 1)))
    local waited=0
    while [ "$waited" -lt "$life" ] && kill -0 "$pid" 2> /dev/null; do sleep 1; waited=$((waited + 1)); done
    if kill -0 "$pid" 2> /dev/null; then kill -KILL "$pid" 2> /dev/null || true; fi
    rc=0
    wait "$pid" || rc=$?
    lives=$((lives + 1))
    if [ "$rc" -eq 0 ]; then break; fi
    if [ "$rc" -ne 137 ]; then echo "$task: a killed-run life exited $rc" > "$dir/failure"; break; fi
    kills=$((kills + 1))
  done
  rc=0
  wait "$alone" || rc=$?
  [ "$rc" -eq 0 ] || echo "$task: the uninterrupted run exited $rc" >> "$dir/failure"
  wait "$sampler" 2> /dev/null || true
  echo "$kills $((SECONDS - start))" > "$dir/run.info"

}

# soak_result TASK: checks and figures of one task's data; writes $out/TASK/result.
soak_result() {
  local task=$1 dir="$out/$1"
  local common=(--task "$task" --updates "$updates" --seed 11 --fault-rate "$FAULT_RATE" --fault-seed 5)
  local kills wall
  read -r kills wall < "$dir/run.info"
  local reports curve state trials rss_first rss_max rss_growth samples
  # The finished run's checkpoint reloads.
  local reload=fail
  cp "$dir/killed.ckpt" "$dir/reload.ckpt"
  cp "$dir/killed.csv" "$dir/reload.csv"
  if "$sim" "${common[@]}" --checkpoint "$dir/reload.ckpt" --resume --csv "$dir/reload.csv" 2> "$dir/reload.err" &&
     grep -q '^resumed:' "$dir/reload.err" && cmp -s "$dir/killed.ckpt" "$dir/reload.ckpt"; then
    reload=ok
  fi

  reports=$(cat "$dir"/*.err | grep -cE 'ERROR: (Address|Leak)Sanitizer|runtime error:|SUMMARY: (Address|Undefined)' || true)
  curve=differs
  diff -q <(awk -F, -v OFS=, '{ NF--; print }' "$dir/alone.csv") <(awk -F, -v OFS=, '{ NF--; print }' "$dir/killed.csv") > /dev/null && curve=identical
  state=differs
  cmp -s "$dir/alone.ckpt" "$dir/killed.ckpt" && state=identical
  trials=$(tail -n 1 "$dir/alone.csv" | cut -d, -f2)
  samples=$(awk -F, -v w="$RSS_WARMUP_S" '$1 >= w' "$dir/rss.csv" | wc -l)
  rss_first=$(awk -F, -v w="$RSS_WARMUP_S" '$1 >= w { print $2; exit }' "$dir/rss.csv")
  rss_max=$(awk -F, -v w="$RSS_WARMUP_S" '$1 >= w' "$dir/rss.csv" | cut -d, -f2 | sort -n | tail -n 1)
  rss_growth=$((rss_max - rss_first))
  local verdict=PASS
  if [ "$reports" -ne 0 ] || [ "$curve" != identical ] || [ "$state" != identical ] || [ "$reload" != ok ] ||
     [ "$rss_growth" -gt "$RSS_SLACK_KB" ] || [ -f "$dir/failure" ]; then
    verdict=FAIL
  fi
  printf '| %s | %s | %s | %s | %s | %s | %s | %s kB → %s kB (+%s kB, %s samples) | %s | %s s | %s |\n' \
    "$task" "$trials" "$FAULT_RATE" "$kills" "$reports" "$curve" "$state" "$rss_first" "$rss_max" "$rss_growth" \
    "$samples" "$reload" "$wall" "$verdict" > "$dir/result"
}

if [ -z "${SOAK_REPORT_ONLY:-}" ]; then
  soak_task reaching &
  p1=$!
  soak_task cart-pole &
  p2=$!
  wait "$p1" "$p2"
fi
soak_result reaching
soak_result cart-pole

{
  echo "# Soak: report of $(date -u -r "$out/reaching/alone.csv" +%Y-%m-%dT%H:%MZ), $(nproc) cores, ROLLOUTS=$ROLLOUTS (updates $updates), ASan+UBSan (build/sanitize)"
  echo
  echo "Command: \`ROLLOUTS=$ROLLOUTS FAULT_RATE=$FAULT_RATE KILL_MIN_S=$KILL_MIN_S KILL_MAX_S=$KILL_MAX_S bash scripts/soak.sh\`"
  echo
  echo "| task | learning trials | faults / trial | SIGKILLs | sanitizer reports | curve vs uninterrupted | final state | RSS of the uninterrupted run after ${RSS_WARMUP_S} s | final checkpoint reloads | wall | verdict |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  cat "$out/reaching/result" "$out/cart-pole/result"
  cat "$out"/*/failure 2> /dev/null || true
} > "$out/report.md"
cat "$out/report.md"
! grep -q FAIL "$out/report.md"
