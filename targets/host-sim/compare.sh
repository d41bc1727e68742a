#!/usr/bin/env bash
# The held-out comparison, on both tasks at the same learning-trial budget
# (reaching 2400, cart-pole 600: the long run issue 31 asks about) and on seeds
# the search never saw (SEED_FIRST.. = 101..120; search.py tunes on reaching
# 41-45, cart-pole 41-56, and validates its finalists on 61-70 and 61-100):
#   iwpgpe           the library default (`--learner iwpgpe`, nothing else)
#   iwpgpe-paper     `--learner iwpgpe-paper` (PgpeConfig::paper())
#   pgpe             the library default's on-policy ablation (`--learner pgpe`)
#   pgpe-clipup      `--learner pgpe-clipup` (PgpeConfig::pgpe_clipup(): on-policy
#                    PGPE with ClipUp on ranks, the library configuration its
#                    search chose; the on-policy family the goals compare with)
#   reinforce-tuned  best_flags of SEARCH_DIR/reinforce-chosen.json (the search's
#                    finalist chosen on validation seeds; -best.json without it;
#                    OLD_SEARCH_DIR's without a study of today's objective)
#   cmaes-tuned      cmaes_baseline.py --best-json SEARCH_DIR/cmaes-chosen.json (or -best.json)
#   cmaes-default    cmaes_baseline.py --library-default --popsize 0
# A searched method whose best JSON is missing is skipped with a message.
# Host-sim learners run budget / N updates (N = samples_per_update of
# `--print-config` with the method's flags), the mean-policy trial every
# EVAL_EVERY updates and after the last; CMA-ES runs full generations within
# the budget, its mean evaluated after every generation.
# aggregate.py tabulates, per task and method: the final return (quartiles,
# Mann–Whitney p against iwpgpe), the task metric, the return at each budget
# (reaching 150/300/600/1200/2400, cart-pole 100/300/600) as median and % of
# the fixed reference return R* (results/reference_returns.csv, made by
# reference_search.py), trials to a sustained 80 / 90 / 95 % of R*, the
# stalled runs (last 600 trials gained < 1 % of R*), the worst run at the
# budget; then the goals of issue 31 (and issue 17's, on the runs cut at its
# budgets) as met / not met with the figure. This script then draws the
# gnuplot learning curves (median + quartile band, CMA-ES dashed, 80/90/95 %
# lines, x up to the budget) and the filmstrip of iwpgpe's median-seed final
# reaching trial (skipped, with a message, when iwpgpe-host-sim-filmstrip is
# not built).
#
# Writes OUT/{table.md,summary.json,<task>-learning-curves.png,reaching-filmstrip.png}
# and, under RAW, the per-seed CSVs, the .dat curves, methods.tsv (what ran,
# with which options), stamp.tsv (commit, "-dirty" if tracked files were
# modified, date, this command line with its environment, seconds of runs)
# and search/ (copies of the best JSONs used). Every table in table.md carries
# that stamp.
#
#   bash targets/host-sim/compare.sh                         # 20 held-out seeds, 2400 / 600 trials
#   OUT=/tmp/cmp-out RAW=/tmp/cmp-raw SEEDS=2 REACH_TRIALS=60 CART_TRIALS=30 JOBS=2 \
#     bash targets/host-sim/compare.sh                       # smoke test
#   AGGREGATE_ONLY=1 bash targets/host-sim/compare.sh        # re-tabulate RAW (its stamp.tsv, methods.tsv)
# Environment: SEED_FIRST (101), SEEDS (20), JOBS (2), REACH_TRIALS (2400),
# CART_TRIALS (600), EVAL_EVERY (1: a mean-policy row after every update),
# BIN (the release build's iwpgpe-host-sim; when unset it is built first —
# give a private copy when someone may rebuild meanwhile), RAW (build/compare),
# OUT (targets/host-sim/results), SEARCH_DIR (targets/host-sim/results/search), OLD_SEARCH_DIR
# (SEARCH_DIR/auc-2026-12-17: the earlier search, for a method without a study of today's objective),
# REFERENCE (results/reference_returns.csv), FILMSTRIP (iwpgpe-host-sim-filmstrip
# beside BIN, else the release build's), AGGREGATE_ONLY (1: no runs; seeds,
# budgets and methods come from RAW), RESUME (1: runs whose CSV is in RAW are kept, the
# rest run — after an interruption, or to add a method; same seeds, budgets and BIN,
# which the caller must keep), METHODS (names: run only these now — with RESUME, a
# first pass of some methods and a last pass of all, which runs the rest and tabulates
# everything), EXTRA ("name|host-sim flags" rows separated by ';': more host-sim
# configurations, e.g. an earlier default by its flags). Paths are relative to the
# repository root.
set -euo pipefail
cd "$(dirname "$0")/../.."
# this command line with the environment variables that shape it, for the stamp
cmdline=""
for v in SEED_FIRST SEEDS JOBS REACH_TRIALS CART_TRIALS EVAL_EVERY BIN FILMSTRIP RAW OUT SEARCH_DIR OLD_SEARCH_DIR REFERENCE AGGREGATE_ONLY RESUME METHODS EXTRA; do
  if [ -n "${!v+x}" ]; then cmdline+="$v=$(printf '%q' "${!v}") "; fi
done
cmdline+="bash targets/host-sim/compare.sh"
SEED_FIRST=${SEED_FIRST:-101}
SEEDS=${SEEDS:-20}
JOBS=${JOBS:-2}
REACH_TRIALS=${REACH_TRIALS:-2400}  # issue 31's long run (the paper's 600 is a column of the table)
CART_TRIALS=${CART_TRIALS:-600}     # (the paper's 100 likewise)
EVAL_EVERY=${EVAL_EVERY:-1}
raw=${RAW:-build/compare}
out=${OUT:-targets/host-sim/results}
search=${SEARCH_DIR:-targets/host-sim/results/search}
old_search=${OLD_SEARCH_DIR:-$search/auc-2026-12-17}
py=/usr/bin/python3   # Debian's python3 (cmaes, numpy, scipy, optuna); not the first python3 on PATH
here=targets/host-sim
ref=${REFERENCE:-$here/results/reference_returns.csv}
[ -f "$ref" ] || { echo "compare: $ref missing: run $py $here/reference_search.py" >&2; exit 2; }

commit_stamp() {
  local c; c=$(git rev-parse --short HEAD)
  if git status --porcelain | grep -qv '^??'; then c+="-dirty"; fi
  echo "$c"
}
stamp_get() { awk -F'\t' -v k="$1" '$1 == k { print $2 }' "$raw/stamp.tsv"; }

if [ -z "${BIN:-}" ]; then
  BIN=build/release/targets/host-sim/iwpgpe-host-sim
  if [ -z "${AGGREGATE_ONLY:-}" ]; then
    bash scripts/setup.sh
    cmake --preset release >/dev/null
    cmake --build --preset release --target iwpgpe-host-sim >/dev/null
    cmake --build --preset release --target iwpgpe-host-sim-filmstrip >/dev/null 2>&1 || true
  fi
fi
mkdir -p "$raw" "$out"

if [ -z "${AGGREGATE_ONLY:-}" ]; then
  commit=$(commit_stamp)
  date=$(date -u '+%F %H:%M UTC')
  rm -rf "$raw/search" "$raw/stamp.tsv"; mkdir -p "$raw/search"   # no stamp until every run has finished
  # name | kind | options (host: host-sim flags beyond --task/--seed/--updates; cmaes: cmaes_baseline.py's)
  methods=("iwpgpe|host|--learner iwpgpe" "iwpgpe-paper|host|--learner iwpgpe-paper" "pgpe|host|--learner pgpe"
           "pgpe-clipup|host|--learner pgpe-clipup")
  skipped=()
  # the finalist chosen on validation seeds, else the search's best trial, else (a method
  # without a study of the current objective) its best trial of the earlier search
  chosen() {
    local d
    for d in "$search" "$old_search"; do
      if [ -f "$d/$1-chosen.json" ]; then echo "$d/$1-chosen.json"; return; fi
      if [ -f "$d/$1-best.json" ]; then
        [ "$d" = "$search" ] || echo "compare: $1: no study of the current objective; the earlier search's $d/$1-best.json" >&2
        echo "$d/$1-best.json"; return
      fi
    done
    echo "$search/$1-best.json"
  }
  keep() {  # the method's search record(s) beside the runs, for the table
    local d; d=$(dirname "$2")
    cp "$2" "$raw/search/"
    [ -f "$d/$1-best.json" ] && cp "$d/$1-best.json" "$raw/search/"
    return 0
  }
  for s in iwpgpe pgpe-clipup; do   # the library configurations' search records, for the table
    f=$(chosen "$s" 2>/dev/null)
    if [ -f "$f" ]; then keep "$s" "$f"; fi
  done
  for s in reinforce:reinforce-tuned; do   # search result : method name
    f=$(chosen "${s%%:*}")
    name=${s#*:}
    flags=""
    [ -f "$f" ] && flags=$($py -c 'import json, sys; print(json.load(open(sys.argv[1])).get("best_flags") or "")' "$f")
    if [ -n "$flags" ]; then
      keep "${s%%:*}" "$f"; methods+=("$name|host|$flags")
    else
      echo "compare: $f missing (or without best_flags): $name skipped" >&2; skipped+=("$name")
    fi
  done
  f=$(chosen cmaes)
  if [ -f "$f" ] && $py -c 'import json, sys; sys.exit(0 if "popsize" in (json.load(open(sys.argv[1])).get("best_params") or {}) else 1)' "$f"; then
    keep cmaes "$f"; methods+=("cmaes-tuned|cmaes|--best-json $f")
  else
    echo "compare: $f missing (or without best_params): cmaes-tuned skipped" >&2; skipped+=("cmaes-tuned")
  fi
  methods+=("cmaes-default|cmaes|--library-default --popsize 0")
  if [ -n "${EXTRA:-}" ]; then   # more host-sim rows: "name|flags" separated by ';'
    IFS=';' read -ra extra <<< "$EXTRA"
    for e in "${extra[@]}"; do methods+=("${e%%|*}|host|${e#*|}"); done
  fi

  last=$(( SEED_FIRST + SEEDS - 1 ))
  jobs_file=$(mktemp)
  trap 'rm -f "$jobs_file"' EXIT
  : > "$raw/methods.tsv"
  declare -A per_update
  for m in "${methods[@]}"; do
    IFS='|' read -r name k opts <<< "$m"
    if [ "$k" = cmaes ]; then
      case $opts in
        --best-json*) n="tuned: $($py -c 'import json, sys; print(json.load(open(sys.argv[1]))["best_params"]["popsize"])' "${opts#--best-json }")" ;;
        *) n="default (4 + ⌊3 ln n⌋ = 16)" ;;
      esac
    else
      # same trial budget for every learner: updates = budget / N of its configuration
      n=$($BIN $opts --print-config | awk '$1 == "samples_per_update" { print $2 }') || n=""
      [ -n "$n" ] || { echo "compare: $name: iwpgpe-host-sim --print-config rejects '$opts'" >&2; exit 2; }
    fi
    per_update[$name]=$n
    printf '%s\t%s\t%s\t%s\n' "$name" "$k" "$n" "$opts" >> "$raw/methods.tsv"
  done
  for kind in cmaes host; do   # CMA-ES first: one process per task and method, the longest jobs
    for m in "${methods[@]}"; do
      IFS='|' read -r name k opts <<< "$m"
      [ "$k" = "$kind" ] || continue
      case " ${METHODS:-$name} " in *" $name "*) ;; *) continue ;; esac   # METHODS: run only these now
      for task in reaching cart-pole; do
        budget=$REACH_TRIALS; [ "$task" = cart-pole ] && budget=$CART_TRIALS
        if [ "$k" = cmaes ]; then
          have=0
          for seed in $(seq "$SEED_FIRST" "$last"); do [ -f "$raw/$task-$name.s$seed.csv" ] && have=$((have + 1)); done
          [ -n "${RESUME:-}" ] && [ "$have" = "$SEEDS" ] && continue
          echo "$py $here/cmaes_baseline.py --bin $BIN --task $task $opts --seeds $SEED_FIRST-$last --trials $budget --outdir $raw --name $name" >> "$jobs_file"
        else
          for seed in $(seq "$SEED_FIRST" "$last"); do
            csv=$raw/$task-$name.s$seed.csv
            [ -n "${RESUME:-}" ] && [ -f "$csv" ] && continue
            # written under .tmp and renamed when complete: a killed run leaves no CSV
            echo "$BIN --task $task --seed $seed --updates $((budget / ${per_update[$name]})) --eval-every $EVAL_EVERY $opts --quiet --csv $csv.tmp && mv $csv.tmp $csv" >> "$jobs_file"
          done
        fi
      done
    done
  done
  start=$SECONDS
  xargs -P "$JOBS" -I{} sh -c '{}' < "$jobs_file"
  {
    printf 'commit\t%s\ndate\t%s\ncommand\t%s\nrun_seconds\t%s\njobs\t%s\ncores\t%s\n' \
      "$commit" "$date" "$cmdline" "$(( SECONDS - start ))" "$JOBS" "$(nproc)"
    printf 'seed_first\t%s\nseeds\t%s\nreach_trials\t%s\ncart_trials\t%s\neval_every\t%s\nbin\t%s\nskipped\t%s\n' \
      "$SEED_FIRST" "$SEEDS" "$REACH_TRIALS" "$CART_TRIALS" "$EVAL_EVERY" "$BIN" "${skipped[*]:-}"
  } > "$raw/stamp.tsv"
  tabulated=""
else
  [ -f "$raw/stamp.tsv" ] && [ -f "$raw/methods.tsv" ] ||
    { echo "compare: AGGREGATE_ONLY: $raw/stamp.tsv or methods.tsv missing (run without AGGREGATE_ONLY first)" >&2; exit 2; }
  # the run's seeds and budgets, whatever the environment says now
  SEED_FIRST=$(stamp_get seed_first); SEEDS=$(stamp_get seeds)
  REACH_TRIALS=$(stamp_get reach_trials); CART_TRIALS=$(stamp_get cart_trials)
  tabulated="commit \`$(commit_stamp)\` on $(date -u '+%F %H:%M UTC') by \`$cmdline\`"
fi
commit=$(stamp_get commit)
echo "compare: $(stamp_get run_seconds) s of runs (JOBS = $(stamp_get jobs)) at $commit" >&2
if [ -n "${METHODS:-}" ] && [ -z "${AGGREGATE_ONLY:-}" ]; then
  echo "compare: METHODS: a partial pass ($METHODS); RESUME=1 without METHODS runs the rest and tabulates" >&2
  exit 0
fi

$py $here/aggregate.py "$raw" "$out" --reference "$ref" ${tabulated:+--tabulated "$tabulated"}
table=$out/table.md

colors=("#c0392b" "#e67e22" "#27ae60" "#7b5b2e" "#8e44ad" "#1f3a93" "#5dade2" "#d4ac0d" "#16a085")
for task in reaching cart-pole; do
  budget=$REACH_TRIALS; [ "$task" = cart-pole ] && budget=$CART_TRIALS
  R=$(awk -F, -v t="$task" '$1 == t { print $2 }' "$ref")
  plot="plot "
  i=0
  while IFS=$'\t' read -r name k n opts; do
    c=${colors[$((i % ${#colors[@]}))]}
    dt=1; [ "$k" = cmaes ] && dt=2
    plot+="'$raw/$task-$name.dat' using 1:2:4 with filledcurves lc rgb '$c' fs transparent solid 0.12 notitle, '' using 1:3 with lines lw 2 dt $dt lc rgb '$c' title '$name', "
    i=$((i + 1))
  done < "$raw/methods.tsv"
  plot+="$R * 0.8 with lines lc rgb 'gray55' dt 4 lw 1.5 title '80 % of R*', "
  plot+="$R * 0.9 with lines lc rgb 'gray35' dt 2 lw 1.5 title '90 % of R*', "
  plot+="$R * 0.95 with lines lc rgb 'gray10' dt 3 lw 2 title '95 % of R*'"
  gnuplot <<GP
set terminal pngcairo size 1150,620 font ",11"
set output "$out/$task-learning-curves.png"
set title sprintf("$task: mean-policy return, median and quartile band over $SEEDS held-out seeds (CMA-ES dashed; R* = %.1f; $commit)", $R)
set yrange [0:$R * 1.05]
set xrange [0:$budget]
set xlabel "trials (learning rollouts)"
set ylabel "return of the mean policy"
set key outside right top
set grid
$plot
GP
done

# Filmstrip of the default learner's final mean-policy reaching trial, for the
# held-out seed with the median final return.
film=${FILMSTRIP:-$(dirname "$BIN")/iwpgpe-host-sim-filmstrip}
[ -x "$film" ] || film=build/release/targets/host-sim/iwpgpe-host-sim-filmstrip   # BIN a private copy
if [ -x "$film" ]; then
  seed=$(for s in $(seq "$SEED_FIRST" $((SEED_FIRST + SEEDS - 1))); do
           tail -1 "$raw/reaching-iwpgpe.s$s.csv" | awk -F, -v s="$s" '{ print $4, s }'; done |
         sort -g | awk '{ a[NR] = $2 } END { print a[int((NR + 1) / 2)] }')
  n=$(awk -F'\t' '$1 == "iwpgpe" { print $3 }' "$raw/methods.tsv")
  $BIN --task reaching --learner iwpgpe --seed "$seed" --updates $((REACH_TRIALS / n)) --quiet --no-csv \
       --trace "$raw/reaching-iwpgpe.s$seed.trace.csv"
  "$film" "$raw/reaching-iwpgpe.s$seed.trace.csv" "$out/reaching-filmstrip.png" >&2
  printf '\n## Filmstrip\n\nThe default learner'"'"'s mean policy after %s trials, reaching, held-out seed %s (the median final return of %s seeds): `iwpgpe-host-sim --task reaching --learner iwpgpe --seed %s --updates %s --trace FILE`, rendered by `iwpgpe-host-sim-filmstrip FILE OUT.png` (MuJoCo offscreen EGL, the model of sim/README'"'"'s picture). Red: the target; green: the hand path so far; grey: the rest of it.\n\n![filmstrip](reaching-filmstrip.png)\n' \
    "$REACH_TRIALS" "$seed" "$SEEDS" "$seed" "$((REACH_TRIALS / n))" >> "$table"
else
  echo "compare: no $film (needs MuJoCo, EGL, zlib): no filmstrip" >&2
fi
echo "compare: wrote $table, $out/summary.json and $out/*-learning-curves.png" >&2
cat "$table"
