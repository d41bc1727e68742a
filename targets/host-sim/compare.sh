#!/usr/bin/env bash
# The comparison of issue 7: host-sim's learners (the library default
# `iwpgpe`, on-policy `pgpe` with the same step, the paper's `iwpgpe-paper`,
# `reinforce`) and CMA-ES (python3-cmaes, popsize 5, 10 and its default, σ0 =
# τ0, x0 = η0 = 0, through --evaluate) at the same trial budget and seeds on
# both tasks; thresholds as 90 % / 95 % of the fixed reference returns
# (results/reference_returns.csv, made by reference_search.py); trials to
# threshold as first touch and sustained; a collapse check over
# COLLAPSE_SEEDS seeds; gnuplot learning curves with quartile bands.
# Writes targets/host-sim/results/{table.md,*-learning-curves.png} (committed)
# and the raw CSVs under build/compare/ (not committed).
#
#   bash targets/host-sim/compare.sh                     # 10 seeds, collapse check over 20
#   SEEDS=3 COLLAPSE_SEEDS=3 bash targets/host-sim/compare.sh   # smoke test
#   AGGREGATE_ONLY=1 bash targets/host-sim/compare.sh    # re-tabulate build/compare
# Environment: SEEDS (10), COLLAPSE_SEEDS (20), JOBS (2), REACH_TRIALS (600),
# CART_TRIALS (100), BIN (the release build's iwpgpe-host-sim), RAW (build/compare),
# REFERENCE (results/reference_returns.csv).
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=${SEEDS:-10}
COLLAPSE_SEEDS=${COLLAPSE_SEEDS:-20}
JOBS=${JOBS:-2}
REACH_TRIALS=${REACH_TRIALS:-600}   # the paper's 120 updates × 5
CART_TRIALS=${CART_TRIALS:-100}     # the paper's ~20 updates × 5
raw=${RAW:-build/compare}
out=targets/host-sim/results
py=/usr/bin/python3   # Debian's python3 (cmaes, numpy, scipy); not the first python3 on PATH
here=targets/host-sim

if [ -z "${BIN:-}" ]; then
  bash scripts/setup.sh
  cmake --preset release >/dev/null
  cmake --build --preset release --target iwpgpe-host-sim >/dev/null
  cmake --build --preset release --target iwpgpe-host-sim-filmstrip >/dev/null 2>&1 ||
    echo "compare: no iwpgpe-host-sim-filmstrip (needs MuJoCo, EGL, zlib); no filmstrip" >&2
  BIN=build/release/targets/host-sim/iwpgpe-host-sim
fi
ref=${REFERENCE:-$out/reference_returns.csv}
[ -f "$ref" ] || { echo "compare: $ref missing: run $py $here/reference_search.py" >&2; exit 2; }
mkdir -p "$raw" "$out"
nseeds=$(( SEEDS > COLLAPSE_SEEDS ? SEEDS : COLLAPSE_SEEDS ))

# name | host-sim options beyond --task/--seed/--updates
learners=(
  "iwpgpe|--learner iwpgpe"
  "pgpe|--learner pgpe"
  "iwpgpe-paper|--learner iwpgpe-paper"
  "reinforce|--learner reinforce"
)
cmaes=("cmaes-p5|5" "cmaes-p10|10" "cmaes-pdefault|0")

jobs_file=$(mktemp)
trap 'rm -f "$jobs_file"' EXIT
for task in reaching cart-pole; do
  budget=$REACH_TRIALS; [ "$task" = cart-pole ] && budget=$CART_TRIALS
  for c in "${cmaes[@]}"; do   # longest jobs first
    echo "$py $here/cmaes_baseline.py --bin $BIN --task $task --popsize ${c#*|} --seeds 1-$nseeds --trials $budget --outdir $raw --name ${c%%|*}" >> "$jobs_file"
  done
  for m in "${learners[@]}"; do
    name=${m%%|*}; opts=${m#*|}
    # same trial budget for every learner: updates = budget / N of its configuration
    n=$($BIN $opts --print-config | awk '$1 == "samples_per_update" { print $2 }')
    for seed in $(seq 1 "$nseeds"); do
      echo "$BIN --task $task --seed $seed --updates $((budget / n)) $opts --quiet --csv $raw/$task-$name.s$seed.csv" >> "$jobs_file"
    done
  done
done
start=$SECONDS
if [ -z "${AGGREGATE_ONLY:-}" ]; then
  xargs -P "$JOBS" -I{} sh -c '{}' < "$jobs_file"
  echo "$(( SECONDS - start )) s of runs on $JOBS jobs" > "$raw/runs.txt"
fi
runs=$(cat "$raw/runs.txt" 2>/dev/null || echo "runs of an earlier invocation")
echo "compare: $runs" >&2

methods=""
for m in "${learners[@]}" "${cmaes[@]}"; do methods+="${m%%|*},"; done
methods=${methods%,}
table=$out/table.md
header="# Learner comparison on the host simulation

Made by \`SEEDS=$SEEDS COLLAPSE_SEEDS=$COLLAPSE_SEEDS bash targets/host-sim/compare.sh\` ($runs, $(nproc) cores, $(date -u +%F)). Methods: \`iwpgpe\` = the library default \`PgpeConfig{}\` (\`default_config()\`), \`pgpe\` = the same with the on-policy estimator, \`iwpgpe-paper\` = \`PgpeConfig::paper()\`, \`reinforce\` = \`ReinforceConfig{}\`; \`cmaes-p5/p10/pdefault\` = python3-cmaes with population 5, 10 and its default (16), σ0 = τ0, x0 = 0, through \`iwpgpe-host-sim --evaluate\` (\`cmaes_baseline.py\`). Every method gets the same learning-trial budget and seeds; the mean-policy (CMA-ES: distribution-mean) evaluation after each update is not counted as a learning trial. Reaching metric: final hand-to-target distance of the mean-policy trial; cart-pole metric: the longest time the pole stays within 0.3 rad of upright in it (a spin through upright scores ~0.6/ω s)."
$py $here/aggregate.py "$raw" "$table" --methods "$methods" --seeds "$SEEDS" --collapse-seeds "$COLLAPSE_SEEDS" --reference "$ref" --header "$header"

for task in reaching cart-pole; do
  R=$(awk -F, -v t="$task" '$1 == t { print $2 }' "$ref")
  plot="plot "
  colors=("#c0392b" "#27ae60" "#5dade2" "#e67e22" "#1f3a93" "#8e44ad" "#7b5b2e")
  i=0
  for m in "${learners[@]}" "${cmaes[@]}"; do
    name=${m%%|*}; c=${colors[$i]}
    dt=1; case $name in cmaes*) dt=2 ;; esac
    plot+="'$raw/$task-$name.dat' using 1:2:4 with filledcurves lc rgb '$c' fs transparent solid 0.12 notitle, '' using 1:3 with lines lw 2 dt $dt lc rgb '$c' title '$name', "
    i=$((i + 1))
  done
  plot+="$R * 0.9 with lines lc rgb 'gray50' dt 3 lw 1.5 title '90 % of R*', $R * 0.95 with lines lc rgb 'gray20' dt 3 lw 1.5 title '95 % of R*'"
  gnuplot <<GP
set terminal pngcairo size 1150,620 font ",11"
set output "$out/$task-learning-curves.png"
set title sprintf("$task: mean-policy return, median and quartile band over $SEEDS seeds (CMA-ES dashed; R* = %.1f)", $R)
set yrange [0:$R * 1.05]
set xlabel "trials (learning rollouts)"
set ylabel "return of the mean policy"
set key outside right top
set grid
$plot
GP
done
# Filmstrip of the default learner's final mean-policy reaching trial, for
# the seed with the median final return.
film=$(dirname "$BIN")/iwpgpe-host-sim-filmstrip
if [ -x "$film" ]; then
  seed=$(for s in $(seq 1 "$SEEDS"); do tail -1 "$raw/reaching-iwpgpe.s$s.csv" | awk -F, -v s="$s" '{ print $4, s }'; done |
         sort -g | awk '{ a[NR] = $2 } END { print a[int((NR + 1) / 2)] }')
  n=$($BIN --learner iwpgpe --print-config | awk '$1 == "samples_per_update" { print $2 }')
  $BIN --task reaching --learner iwpgpe --seed "$seed" --updates $((REACH_TRIALS / n)) --quiet --no-csv \
       --trace "$raw/reaching-iwpgpe.s$seed.trace.csv"
  "$film" "$raw/reaching-iwpgpe.s$seed.trace.csv" "$out/reaching-filmstrip.png" >&2
  printf '\n## Filmstrip\n\nThe default learner'"'"'s mean policy after %s trials, reaching, seed %s (the median final return of %s seeds): `iwpgpe-host-sim --task reaching --seed %s --updates %s --trace FILE`, rendered by `iwpgpe-host-sim-filmstrip FILE OUT.png` (MuJoCo offscreen EGL, the model of sim/README'"'"'s picture). Red: the target; green: the hand path so far; grey: the rest of it.\n\n![filmstrip](reaching-filmstrip.png)\n' \
    "$REACH_TRIALS" "$seed" "$SEEDS" "$seed" "$((REACH_TRIALS / n))" >> "$table"
fi
echo "compare: wrote $table and $out/*.png" >&2
cat "$table"
