#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs what is missing,
# builds the host simulation (Release) and learns the paper's reaching task
# on the simulated CB-i arm with IW-PGPE (N = 5, N' = 10, ε = 0.1, γ = 0.999)
# through the same tick controller the robot runs: 120 updates, 600 trials.
# Progress goes to the terminal, the learning curve to build/host-sim.csv.
# Extra arguments go to iwpgpe-host-sim (try --help), e.g.
#   bash scripts/run.sh --task cart-pole --updates 30
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target iwpgpe-host-sim
exec build/release/targets/host-sim/iwpgpe-host-sim --task reaching --learner iwpgpe \
  --updates 120 --csv build/host-sim.csv "$@"
