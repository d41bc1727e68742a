#!/usr/bin/env bash
# The library configurations are the search's choices, row for row: the
# options `iwpgpe-host-sim --print-config` resolves for `--learner iwpgpe`
# (PgpeConfig{}) and `--learner pgpe-clipup` (PgpeConfig::pgpe_clipup())
# equal those of the flags in results/search/<method>-chosen.json, the
# finalists chosen on validation seeds. Two rules, each said where it
# applies: N' above 16 x N (the balance heuristic's 16 stored generations
# bound the window, so a larger N' is the same learner, bit for bit) is
# compared as 16 x N; pgpe-clipup's search did not search the stall rule
# (its study predates the rule's default), so its flags are laid over the
# preset (`--learner pgpe-clipup` instead of the trial's `--learner pgpe`):
# every searched row must equal the preset's, and the rule's being off is
# tests/core/test_stall_rule.cpp's to check.
# Usage: presets_match_search.sh IWPGPE_HOST_SIM SEARCH_DIR
set -euo pipefail
bin=$1 dir=$2
fail=0
flags_of() { /usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["best_flags"])' "$1"; }
config() { "$bin" "$@" --print-config | grep -v '^learner ' | grep -v '^seed '; }
check() {  # name, library flags, search flags...
  local name=$1 lib=$2; shift 2
  if diff <(config $lib) <(config "$@") > /tmp/presets_match_search.$$; then
    echo "ok: $name = its chosen search trial ($*)"
  else
    echo "FAIL: $name differs from its chosen search trial ($*): < library, > search" >&2
    cat /tmp/presets_match_search.$$ >&2; fail=1
  fi
  rm -f /tmp/presets_match_search.$$
}
# shellcheck disable=SC2207
iw=($(flags_of "$dir/iwpgpe-chosen.json"))
n=$(config "${iw[@]}" | awk '$1 == "samples_per_update" { print $2 }')
np=$(config "${iw[@]}" | awk '$1 == "reuse_window" { print $2 }')
[ "$np" -le $((16 * n)) ] || iw+=(--Nprime $((16 * n)))
check "PgpeConfig{}" "--learner iwpgpe" "${iw[@]}"
# shellcheck disable=SC2207
cu=($(flags_of "$dir/pgpe-clipup-chosen.json"))
[ "${cu[0]} ${cu[1]}" = "--learner pgpe" ] || { echo "FAIL: pgpe-clipup's chosen flags do not start with --learner pgpe" >&2; exit 1; }
check "PgpeConfig::pgpe_clipup()" "--learner pgpe-clipup" --learner pgpe-clipup "${cu[@]:2}"
exit $fail
