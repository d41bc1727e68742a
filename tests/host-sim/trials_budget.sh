#!/usr/bin/env bash
# host-sim --trials T: a budget below N (the learning trials per update)
# buys no update and is refused (exit 2, a message naming T and N), for both
# learner families and an explicit --N; T = 0 asks for no update and runs
# none (exit 0, as --updates 0); a T that is no multiple of N runs T / N
# updates and says so. Usage: trials_budget.sh BIN. A second.
set -u
bin=$1
fail=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# run WANT_RC "stderr fragment" args...
run() {
  local want_rc=$1 want=$2; shift 2
  local rc
  timeout 60 "$bin" --no-csv "$@" < /dev/null > "$tmp/out" 2> "$tmp/err"; rc=$?
  if [ "$rc" -ne "$want_rc" ] || ! grep -qF -- "$want" "$tmp/err"; then
    echo "FAIL: iwpgpe-host-sim --no-csv $*: exit $rc (want $want_rc), stderr: $(head -c 400 "$tmp/err")"
    fail=1
  else
    echo "ok   exit $rc: $* -> $(grep -F -- "$want" "$tmp/err" | head -1)"
  fi
}
# below N: refused before anything runs
run 2 "--trials 1 is below N = 2 (the learning trials per update): it buys no update" --trials 1
run 2 "--trials 1 is below N = 2" --trials 1 --quiet
run 2 "--trials 3 is below N = 4" --N 4 --Nprime 8 --trials 3
run 2 "--trials 4 is below N = 5" --learner reinforce --trials 4
run 2 "--trials 1 is below N = 2" --task cart-pole --trials 1
# T = 0: no update asked, none run
run 0 "after 0 trials (0 updates)" --trials 0
# N itself: one update; no multiple of N: T / N updates, said so
run 0 "after 2 trials (1 updates)" --trials 2
run 0 "--trials 3 with N = 2: 1 updates, 2 learning trials (the last 1 buy no update and are not run)" --trials 3
run 0 "after 2 trials (1 updates)" --trials 3
exit $fail
