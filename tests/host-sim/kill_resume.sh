#!/usr/bin/env bash
# SIGKILL and resume: a learning run killed with SIGKILL at
# random moments, KILLS times, and restarted with --resume each time, must
# end in exactly the state of the same run left alone:
#   - the final checkpoint files (learner state + progress) are equal byte
#     for byte;
#   - the learning curves are equal (every column but elapsed_s);
#   - per kill, nothing checkpointed is lost: a restart resumes from the last
#     checkpoint the killed process reported (or the next one, written as it
#     was killed), so with a checkpoint per recorded trial at most the trial
#     in progress is lost (per update: the batch being collected).
#
# usage: kill_resume.sh HOST_SIM WORKDIR KILLS TASK UPDATES [EXTRA HOST_SIM OPTIONS...]
set -euo pipefail
sim=$1 work=$2 kills=$3 task=$4 updates=$5
shift 5
extra=("$@")
every_update=0
case " ${extra[*]} " in *" --checkpoint-every update "*) every_update=1 ;; esac
rm -rf "$work"
mkdir -p "$work"
common=(--task "$task" --updates "$updates" --seed 7 "${extra[@]}")

now() { date +%s.%N; }

# The run left alone, with the same checkpointing (its cost is part of both).
t0=$(now)
"$sim" "${common[@]}" --checkpoint "$work/ref.ckpt" --csv "$work/ref.csv" --quiet
t1=$(now)
# Start-up + load cost: a --resume of a finished run exits right after loading.
cp "$work/ref.ckpt" "$work/done.ckpt"
cp "$work/ref.csv" "$work/done.csv"
"$sim" "${common[@]}" --checkpoint "$work/done.ckpt" --resume --csv "$work/done.csv" --quiet
t2=$(now)
run_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
start_s=$(awk -v a="$t1" -v b="$t2" 'BEGIN { print b - a }')
cmp -s "$work/ref.ckpt" "$work/done.ckpt" || { echo "FAIL: resuming a finished run changed its checkpoint"; exit 1; }
echo "uninterrupted run ${run_s} s, start-up ${start_s} s"

# Kill after U(0, 2 × start-up): a life gets a few trials done on average,
# and the kills land anywhere: during start-up and loading, a trial, an
# update, a checkpoint write. UPDATES must leave work for KILLS lives.
RANDOM=4242
scale=$(awk -v s="$start_s" 'BEGIN { print 2 * s }')
killed=0 lives=0 resumed_checks=0
last_rows=-1 last_trials=-1
while :; do
  log="$work/life.$lives.err"
  "$sim" "${common[@]}" --checkpoint "$work/k.ckpt" --resume --csv "$work/k.csv" 2> "$log" &
  pid=$!
  if [ "$killed" -lt "$kills" ]; then
    delay=$(awk -v s="$scale" -v u="$RANDOM" 'BEGIN { printf "%.4f", s * u / 32767 }')
    sleep "$delay"
    kill -KILL "$pid" 2> /dev/null || true
  fi
  rc=0
  wait "$pid" || rc=$?
  # What this life resumed from must be what the previous life last
  # reported checkpointing, or the one after it (killed between the
  # atomic rename and its report): nothing checkpointed is ever lost.
  if read -r _ _ rows _ trials < <(grep -m1 '^resumed:' "$log"); then
    if [ "$last_trials" -ge 0 ]; then
      same=0 next=0
      [ "$trials" -eq "$last_trials" ] && [ "$rows" -eq "$last_rows" ] && same=1
      if [ "$every_update" = 1 ]; then
        [ "$rows" -eq $((last_rows + 1)) ] && next=1
      else
        [ "$trials" -eq $((last_trials + 1)) ] && [ "$rows" -ge "$last_rows" ] && next=1
        [ "$trials" -eq "$last_trials" ] && [ "$rows" -eq $((last_rows + 1)) ] && next=1  # the row after an update
      fi
      if [ "$same" = 0 ] && [ "$next" = 0 ]; then
        echo "FAIL: life $lives resumed at rows $rows trials $trials, the previous life reported rows $last_rows trials $last_trials"
        exit 1
      fi
    fi
    resumed_checks=$((resumed_checks + 1))
  elif [ "$last_trials" -ge 0 ] && grep -q '^checkpoint:' "$log"; then
    echo "FAIL: life $lives started afresh although an earlier life had checkpointed"; cat "$log"; exit 1
  fi  # (a life killed during start-up or loading prints nothing)
  if read -r _ _ rows _ trials < <(grep '^checkpoint:' "$log" | tail -n 1); then
    last_rows=$rows last_trials=$trials
  elif read -r _ _ rows _ trials < <(grep -m1 '^resumed:' "$log"); then
    last_rows=$rows last_trials=$trials
  fi
  # Keep lives short on any machine: one to three trials each on average.
  done_here=$(grep -c '^checkpoint:' "$log" || true)
  if [ "$done_here" -gt 3 ]; then scale=$(awk -v s="$scale" 'BEGIN { print s * 0.8 }'); fi
  if [ "$done_here" -eq 0 ]; then scale=$(awk -v s="$scale" 'BEGIN { print s * 1.2 }'); fi
  lives=$((lives + 1))
  if [ "$rc" -eq 0 ]; then break; fi
  if [ "$rc" -ne 137 ]; then echo "FAIL: life $lives exited $rc"; cat "$log"; exit 1; fi
  killed=$((killed + 1))
  if [ "$lives" -gt $((kills + 50)) ]; then echo "FAIL: no end after $lives lives"; exit 1; fi
done

if [ "$killed" -lt "$kills" ]; then
  echo "FAIL: the run ended after only $killed of $kills kills (raise UPDATES)"; exit 1
fi
cmp "$work/ref.ckpt" "$work/k.ckpt" || { echo "FAIL: the final checkpoints differ"; exit 1; }
if ! diff <(awk -F, -v OFS=, '{ NF--; print }' "$work/ref.csv") <(awk -F, -v OFS=, '{ NF--; print }' "$work/k.csv") > "$work/curve.diff"; then
  echo "FAIL: the learning curves differ"; head -20 "$work/curve.diff"; exit 1
fi
echo "PASS: $killed SIGKILLs, $lives lives ($resumed_checks resumed), final state identical byte for byte ($(stat -c %s "$work/k.ckpt") B), curve identical ($(($(wc -l < "$work/k.csv") - 1)) rows)"
