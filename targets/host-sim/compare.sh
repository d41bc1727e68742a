#!/usr/bin/env bash
# The learner comparison of issue 4: every method × SEEDS seeds on both
# tasks through iwpgpe-host-sim, then per-update median and quartiles of the
# mean-policy return, trials to a threshold, the paper's goals, and gnuplot
# PNGs. Writes targets/host-sim/results/{table.md,*.png} (committed) and the
# raw CSVs under build/compare/ (not committed).
#
#   bash targets/host-sim/compare.sh            # 10 seeds (default)
#   SEEDS=3 bash targets/host-sim/compare.sh    # a quick look
#   AGGREGATE_ONLY=1 bash targets/host-sim/compare.sh   # re-tabulate build/compare
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=${SEEDS:-10}
JOBS=${JOBS:-$(nproc)}
REACH_UPDATES=${REACH_UPDATES:-120}   # 600 trials: the paper's 120 updates × 5
CART_UPDATES=${CART_UPDATES:-20}      # 100 trials: the paper's ~20 updates
raw=build/compare
out=targets/host-sim/results
bin=build/release/targets/host-sim/iwpgpe-host-sim

bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target iwpgpe-host-sim >/dev/null
mkdir -p "$raw" "$out"

# name | options (beyond --task/--seed/--updates); ε = 0.6 and τ0 = 0.5
# (host-sim defaults) for every method
methods=(
  "iwpgpe-paper|--learner iwpgpe --N 5 --Nprime 10"
  "iwpgpe-bh40|--learner iwpgpe --N 5 --Nprime 40 --weighting balance"
  "iwpgpe-adaptive|--learner iwpgpe-adaptive --N 5 --Nprime 40 --weighting balance"
  "pgpe|--learner pgpe --N 5"
  "pgpe-N10|--learner pgpe --N 10"
  "reinforce|--learner reinforce --N 5"
)

jobs_file=$(mktemp)
for task in reaching cart-pole; do
  updates=$REACH_UPDATES; [ "$task" = cart-pole ] && updates=$CART_UPDATES
  for m in "${methods[@]}"; do
    name=${m%%|*}; opts=${m#*|}
    # same trial budget for every method: N = 10 gets half the updates
    u=$updates; case "$opts" in *"--N 10"*) u=$((updates / 2)) ;; esac
    for seed in $(seq 1 "$SEEDS"); do
      echo "$bin --task $task --seed $seed --updates $u $opts --quiet --csv $raw/$task-$name.s$seed.csv" >> "$jobs_file"
    done
  done
done
start=$SECONDS
[ -n "${AGGREGATE_ONLY:-}" ] || xargs -P "$JOBS" -I{} sh -c '{}' < "$jobs_file"
rm -f "$jobs_file"
echo "compare: $(( SECONDS - start )) s of learning runs on $JOBS jobs" >&2

# --- aggregation (POSIX awk) ----------------------------------------------
# per-update median / quartiles of column `col` across seeds, keyed by trials
aggregate() {  # files... > dat: trials q1 median q3
  awk -F, -v col="$AGG_COL" '
    function sortn(a, n,   i, j, t) { for (i = 2; i <= n; i++) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; j--) a[j+1] = a[j]; a[j+1] = t } }
    function q(a, n, p,   h, lo) { h = (n - 1) * p + 1; lo = int(h); return (lo >= n) ? a[n] : a[lo] + (h - lo) * (a[lo+1] - a[lo]) }
    FNR == 1 { next }
    { n[$1]++; v[$1, n[$1]] = $col; trials[$1] = $2; if ($1 > maxu) maxu = $1 }
    END { for (u = 0; u <= maxu; u++) { if (!(u in n)) continue; k = n[u]; for (i = 1; i <= k; i++) b[i] = v[u, i]; sortn(b, k)
          printf "%d %.6g %.6g %.6g\n", trials[u], q(b, k, 0.25), q(b, k, 0.5), q(b, k, 0.75) } }' "$@"
}
# first trial count at which column `col` satisfies `cmp thr`, per seed; median over seeds (censored runs count as "not reached")
first_hit() {  # files...: prints "median reached/total"
  for f in "$@"; do
    awk -F, -v col="$HIT_COL" -v thr="$HIT_THR" -v dir="$HIT_DIR" 'FNR > 1 && !h { if ((dir == "ge" && $col >= thr) || (dir == "lt" && $col < thr)) h = $2 } END { print (h == "" ? "inf" : h) }' "$f"
  done | awk '{ if ($1 == "inf") { miss++; v[++n] = 1e18 } else v[++n] = $1 }
    END { for (i = 2; i <= n; i++) { t = v[i]; for (j = i - 1; j >= 1 && v[j] > t; j--) v[j+1] = v[j]; v[j+1] = t }
          hi = (n % 2) ? v[(n + 1) / 2] : v[n/2 + 1]; m = (n % 2) ? hi : (v[n/2] + hi) / 2
          printf "%s %d/%d\n", (hi >= 1e18 ? "not_reached" : sprintf("%g", m)), n - miss, n }'
}

table=$out/table.md
{
  echo "# Learner comparison on the host simulation"
  echo
  echo "Made by \`bash targets/host-sim/compare.sh\` (SEEDS=$SEEDS; reaching $REACH_UPDATES updates × 5 trials, cart-pole $CART_UPDATES × 5; the N = 10 method gets half the updates, so every method has the same trial budget). Trials count learning rollouts only (the mean-policy evaluation after each update is not a learning sample). Machine: $(nproc) cores, $(date -u +%F)."
  echo
} > "$table"

for task in reaching cart-pole; do
  metric_col=10   # final_hand_distance_m (reaching) / min_abs_pole_angle_rad (cart-pole)
  if [ "$task" = reaching ]; then goal="mean policy's hand within 2 cm of the target at the end of the trial"; goal_thr=0.02; metric="final hand distance (m)"
  else goal="mean policy swings the pole up, |θ| < 0.3 rad at some point of the trial"; goal_thr=0.3; metric="min abs(θ) in the trial (rad)"; fi
  # threshold: 90 % of the best median mean-policy return of any method at any update
  best=0
  for m in "${methods[@]}"; do
    name=${m%%|*}
    AGG_COL=4 aggregate "$raw/$task-$name.s"*.csv > "$raw/$task-$name.dat"
    AGG_COL=$metric_col aggregate "$raw/$task-$name.s"*.csv > "$raw/$task-$name-metric.dat"
    b=$(awk 'BEGIN { m = -1e300 } { if ($3 > m) m = $3 } END { print m }' "$raw/$task-$name.dat")
    best=$(awk -v a="$best" -v b="$b" 'BEGIN { print (b > a ? b : a) }')
  done
  thr=$(awk -v b="$best" 'BEGIN { printf "%.4g", 0.9 * b }')
  half=$(awk -v b="$best" 'BEGIN { printf "%.4g", 0.5 * b }')
  {
    echo "## $task"
    echo
    echo "Threshold: 90 % of the best median mean-policy return of any method = **$thr** (and 50 % = $half). Goal: $goal."
    echo
    echo "| method | median trials to 90 % (seeds reaching it) | median trials to 50 % (seeds reaching it) | median trials to goal (seeds reaching it) | final mean-policy return, median [q1, q3] | $metric after the last update, median |"
    echo "| --- | --- | --- | --- | --- | --- |"
  } >> "$table"
  for m in "${methods[@]}"; do
    name=${m%%|*}
    to_thr=$(HIT_COL=4 HIT_THR=$thr HIT_DIR=ge first_hit "$raw/$task-$name.s"*.csv)
    to_half=$(HIT_COL=4 HIT_THR=$half HIT_DIR=ge first_hit "$raw/$task-$name.s"*.csv)
    to_goal=$(HIT_COL=$metric_col HIT_THR=$goal_thr HIT_DIR=lt first_hit "$raw/$task-$name.s"*.csv)
    final=$(tail -1 "$raw/$task-$name.dat" | awk '{ printf "%.4g [%.4g, %.4g]", $3, $2, $4 }')
    final_metric=$(tail -1 "$raw/$task-$name-metric.dat" | awk '{ printf "%.3g", $3 }')
    echo "| $name | ${to_thr% *} (${to_thr##* }) | ${to_half% *} (${to_half##* }) | ${to_goal% *} (${to_goal##* }) | $final | $final_metric |" | sed 's/not_reached/not reached/g' >> "$table"
  done
  echo >> "$table"

  plot="plot "
  colors=(1 2 3 4 6 7)
  i=0
  for m in "${methods[@]}"; do
    name=${m%%|*}; c=${colors[$i]}
    plot+="'$raw/$task-$name.dat' using 1:2:4 with filledcurves lc $c fs transparent solid 0.15 notitle, '' using 1:3 with lines lw 2 lc $c title '$name', "
    i=$((i + 1))
  done
  gnuplot <<GP
set terminal pngcairo size 900,560 font ",11"
set output "$out/$task-learning-curves.png"
set title "$task: mean-policy return, median and quartiles over $SEEDS seeds"
set xlabel "trials (learning rollouts)"
set ylabel "return of the mean policy"
set key left top
set grid
${plot%, }
GP
  echo "![${task} learning curves](${task}-learning-curves.png)" >> "$table"
  echo >> "$table"
done
echo "compare: wrote $table and $out/*.png" >&2
cat "$table"
