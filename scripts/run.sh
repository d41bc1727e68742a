#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs what is missing,
# builds the host simulation (Release) and learns the paper's reaching task
# on the simulated CB-i arm with the library's default IW-PGPE
# (PgpeConfig{}: one symmetric pair per update, 32 reused rollouts under the
# balance heuristic, b*, the bounded natural step with the ESS-scaled rate;
# `--print-config` shows every field) through the same tick controller the
# robot runs: 600 learning trials, the paper's budget. Progress goes to the
# terminal, the learning curve to build/host-sim.csv and its plot (gnuplot) to
# build/host-sim.png; the last line says how it went (the final mean-policy
# return as a % of the best known R*, the hand's distance to the target, trials,
# time) and where both files are (with --quiet, only that line). Extra arguments go to
# iwpgpe-host-sim (try --help), e.g.
#   bash scripts/run.sh --task cart-pole --trials 100
#   bash scripts/run.sh --preset paper          # the paper's literal N = 5, N' = 10, eps = 0.1 (the default is the search's winner)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target iwpgpe-host-sim
budget=(--trials 600)
outputs=(--csv build/host-sim.csv --plot build/host-sim.png)
for a in "$@"; do
  case $a in
    --trials|--trials=*|--updates|--updates=*) budget=() ;;
    --csv|--csv=*|--no-csv) outputs=() ;;  # the user's own curve: no plot unless asked for
  esac
done
exec build/release/targets/host-sim/iwpgpe-host-sim --task reaching --learner iwpgpe \
  "${budget[@]}" "${outputs[@]}" "$@"
