#!/usr/bin/env bash
# One point of a tuning sweep: runs iwpgpe-host-sim for several seeds and
# prints, per seed, the trials until the mean-policy return first reaches
# THR (default 200) and until the task goal metric first meets GOAL
# (reaching: final hand distance < GOAL = 0.02 m; cart-pole: the pole within
# 0.3 rad of upright for ≥ GOAL = 0.5 s in one stretch), then each seed's
# final return / metric. "-" = not reached.
#
#   targets/host-sim/sweep.sh TASK UPDATES "SEEDS" [host-sim options...]
#   THR=200 targets/host-sim/sweep.sh reaching 120 "1 2 3 4 5 6" --learner pgpe --learning-rate 0.6
#
# Needs a Release build (cmake --preset release && cmake --build --preset release).
set -euo pipefail
cd "$(dirname "$0")/../.."
task=$1; updates=$2; seeds=$3; shift 3
bin=build/release/targets/host-sim/iwpgpe-host-sim
goal=${GOAL:-$([ "$task" = reaching ] && echo 0.02 || echo 0.5)}
dir_lt=$([ "$task" = reaching ] && echo 1 || echo 0)
dir=$(mktemp -d)
for s in $seeds; do
  echo "$bin --task $task --seed $s --updates $updates $* --quiet --csv $dir/$s.csv"
done | xargs -P "$(nproc)" -I{} sh -c '{}'
printf '%s %s:' "$task" "$*"
printf ' thr%s:' "${THR:-200}"
for s in $seeds; do awk -F, -v thr="${THR:-200}" 'NR > 1 && !h && $4 >= thr { h = $2 } END { printf " %s", (h ? h : "-") }' "$dir/$s.csv"; done
printf ' | goal:'
for s in $seeds; do awk -F, -v g="$goal" -v lt="$dir_lt" 'NR > 1 && !h && ((lt && $10 < g) || (!lt && $10 >= g)) { h = $2 } END { printf " %s", (h ? h : "-") }' "$dir/$s.csv"; done
printf ' | final:'
for s in $seeds; do tail -1 "$dir/$s.csv" | awk -F, '{ printf " %.0f/%.3g", $4, $10 }'; done
echo
rm -rf "$dir"
