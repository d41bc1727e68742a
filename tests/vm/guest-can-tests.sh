#!/bin/sh
# guest-can-tests.sh — the CB-i port's tests on the real Linux CAN stack. Run
# inside the VM by can-vm.sh (busybox sh, cwd /iwpgpe, vcan0 up with MTU 72),
# with these files put in /iwpgpe by the caller:
#   iwpgpe-socketcan-selftest  iwpgpe-virtual-cbi  iwpgpe-cbi-controller
#   iwpgpe-dbc-decode  cbi.dbc
# and, for check_python_robot / check_python_robot_canary, cbi_robot.py with
# /usr/bin/python3 and what it imports (can-vm.sh --python cbi_robot.py).
# Exit 0 = every check passed. Each check is one function; the list at the
# bottom runs them all in order (check_dbc_decode reads check_controller_loop's
# bus log) and reports each.
#
# Knobs (can-vm.sh --env NAME=VALUE):
#   VM_RATE_HZ      controller --rate-hz (default: the program's own, 1 kHz)
#   VM_UPDATES      learner updates for the loop check (2)
#   VM_AFTER_UPDATES  learner updates the flood check's controller must log
#                   after the robot came back before it is stopped by SIGTERM
#                   (2: the second holds only trials run after the resumption)
#   VM_FLOOD_S      the longest wait for them (120 s; the run used to last a
#                   fixed 65 s, ≈ 50 s of it after the check was decided)
#   VM_FLOOD_N      frames per cangen run in the flood (200)
#   VM_FLOOD_GAP_MS cangen -g (1)
#   VM_STALL_S      how long the virtual robot is stopped (1)
#   VM_CHECKS       space-separated subset of the checks to run
#   VM_LIMIT_S      time limit of one controller run (360 s)
#   VM_CONTROLLER_ARGS, VM_ROBOT_ARGS  more options for iwpgpe-cbi-controller
#                   and iwpgpe-virtual-cbi (e.g. looser timeouts for the slow
#                   emulated guest: "--stale-ms 100", "--command-timeout-ms 200")
#   VM_PY_ANSWER    Syncs the python robot answers before going silent (300)
#   VM_PY_STALE_MS  the controller's --stale-ms in the python robot checks (10)
#   VM_PY_WAIT_US   the controller's --state-wait-us there (200000: the python
#                   robot under TCG answers in milliseconds, README.md)
#   VM_PY_CONTROLLER_ARGS  more controller options there
set -u
iface=vcan0
task=reaching
rate_hz=${VM_RATE_HZ:-}
updates=${VM_UPDATES:-2}
flood_s=${VM_FLOOD_S:-120}
after_updates=${VM_AFTER_UPDATES:-2}
flood_n=${VM_FLOOD_N:-200}
flood_gap=${VM_FLOOD_GAP_MS:-1}
stall_s=${VM_STALL_S:-1}
limit_s=${VM_LIMIT_S:-360}  # per controller run; the VM itself has can-vm.sh's timeout
out=/tmp/iwpgpe-tests
mkdir -p "$out"

say() { echo "guest-can-tests: $*"; }
up() { read -r u _ </proc/uptime; echo "$u"; }
elapsed() { awk -v a="$1" -v b="$(up)" 'BEGIN { printf "%.2f", b - a }'; }
need() {
  for b in "$@"; do
    command -v "$b" >/dev/null 2>&1 || [ -e "$b" ] || { say "FAIL: $b not in the guest (pass it to can-vm.sh)"; return 1; }
  done
}

# value of KEY in the `summary: key=value ...` lines of FILE (last one wins)
summary_value() {
  sed -n 's/^summary: *//p' "$1" | tr -s ' \t' '\n' | sed -n "s/^$2=//p" | tail -n1
}
# check FILE KEY OP VALUE: summary value compared with test(1)'s OP
expect() {
  v=$(summary_value "$1" "$2")
  if [ -z "$v" ]; then say "FAIL: no 'summary: $2=' in $(basename "$1")"; return 1; fi
  case "$3" in
    -eq) [ "$v" -eq "$4" ] 2>/dev/null; ok=$? ;;
    -ge) [ "$v" -ge "$4" ] 2>/dev/null; ok=$? ;;
    -gt) [ "$v" -gt "$4" ] 2>/dev/null; ok=$? ;;
    -le) [ "$v" -le "$4" ] 2>/dev/null; ok=$? ;;
    *) say "expect: unknown operator $3"; return 1 ;;
  esac
  if [ "$ok" -eq 0 ]; then
    say "  ok   $2=$v ($3 $4)"
  else
    say "FAIL: $2=$v, want $3 $4 ($(basename "$1"))"; return 1
  fi
}
show() { sed "s|^|  [$(basename "$1")] |" "$1"; }
# follow FILE on the console as it grows (progress of a long run); one at a time
follow_start() {
  rm -f /tmp/follow.fifo; mkfifo /tmp/follow.fifo
  (tag=$(basename "$1"); while IFS= read -r l; do echo "  [$tag] $l"; done) </tmp/follow.fifo &
  follow_sed=$!
  tail -n +1 -f "$1" >/tmp/follow.fifo 2>/dev/null &
  follow_tail=$!
}
follow_stop() {
  sleep 1.2   # busybox tail -f looks once a second: let it print the last lines
  kill "$follow_tail" 2>/dev/null; wait "$follow_tail" 2>/dev/null
  wait "$follow_sed" 2>/dev/null
}

# busybox timeout passes the program's status on (and the controller exits 0
# on SIGTERM): a run that lasted the whole limit was stopped by it
timed_out() { awk -v t="$1" -v l="$limit_s" 'BEGIN { exit !(t >= l - 0.5) }'; }

controller_args() {  # $1 = updates, $2 = CSV file, $3... = more options
  u=$1; csv=$2; shift 2
  echo "--interface $iface --task $task --updates $u --csv $csv${rate_hz:+ --rate-hz $rate_hz} ${VM_CONTROLLER_ARGS:-} $*"
}

start_robot() {   # $1 = output file; sets robot_pid
  # shellcheck disable=SC2086  # ${rate_hz:+...} is meant to split
  iwpgpe-virtual-cbi --interface "$iface" --task "$task" ${rate_hz:+--rate-hz $rate_hz} ${VM_ROBOT_ARGS:-} >"$1" 2>&1 &
  robot_pid=$!
  sleep 0.3
  kill -0 "$robot_pid" 2>/dev/null || { say "FAIL: iwpgpe-virtual-cbi exited at start"; show "$1"; return 1; }
}
stop_robot() {    # $1 = output file
  kill -TERM "$robot_pid" 2>/dev/null || { say "FAIL: iwpgpe-virtual-cbi died during the run"; show "$1"; return 1; }
  wait "$robot_pid"; robot_rc=$?   # its own variable: the caller's rc holds the controller's status
  [ "$robot_rc" -eq 0 ] || { say "FAIL: iwpgpe-virtual-cbi exit status $robot_rc after SIGTERM"; show "$1"; return 1; }
}

# The end of a controller run against the virtual robot, once the caller
# has said how it went: a run that took the whole $limit_s is a timeout
# (rc=124), the robot is stopped (robot_ok), the bus recorder $dump_pid ends,
# and the robot's output is shown.
end_controller_run() {   # $1 = the robot's output file; reads took, sets rc, robot_ok
  timed_out "$took" && { say "FAIL: the controller ran into the ${limit_s} s limit (slow guest? try VM_RATE_HZ)"; rc=124; }
  stop_robot "$1"; robot_ok=$?
  kill "$dump_pid" 2>/dev/null; wait "$dump_pid" 2>/dev/null
  show "$1"
}

# (a) the SocketCAN transport's own tests on a real interface
check_socketcan_selftest() {
  need iwpgpe-socketcan-selftest || return 1
  iwpgpe-socketcan-selftest "$iface" >"$out/selftest.out" 2>&1; rc=$?
  show "$out/selftest.out"
  [ "$rc" -eq 0 ] || { say "FAIL: iwpgpe-socketcan-selftest exit status $rc"; return 1; }
}

# (b) controller ↔ virtual robot over vcan0 for $updates learner updates,
# (c) with the whole bus recorded by candump for check_dbc_decode
check_controller_loop() {
  need iwpgpe-virtual-cbi iwpgpe-cbi-controller || return 1
  candump -L "$iface" >/tmp/bus.log 2>/dev/null &
  dump_pid=$!
  start_robot "$out/robot.out" || { kill "$dump_pid"; return 1; }
  t=$(up)
  : >"$out/ctrl.out"; follow_start "$out/ctrl.out"
  # shellcheck disable=SC2046  # word splitting of the argument list is meant
  timeout "$limit_s" iwpgpe-cbi-controller $(controller_args "$updates" /tmp/curve.csv) >"$out/ctrl.out" 2>&1
  rc=$?
  took=$(elapsed "$t")
  follow_stop
  say "controller: asked for $updates updates, ran $took s, exit status $rc"
  end_controller_run "$out/robot.out"
  [ "$robot_ok" -eq 0 ] || return 1
  [ "$rc" -eq 0 ] || { say "FAIL: iwpgpe-cbi-controller exit status $rc"; return 1; }
  expect "$out/ctrl.out" updates -eq "$updates" || return 1
  [ -s /tmp/curve.csv ] || { say "FAIL: no learning curve in /tmp/curve.csv"; return 1; }
  say "  learning curve: $(wc -l </tmp/curve.csv) line(s); bus log: $(wc -l </tmp/bus.log) frame(s)"
  for k in malformed_frames safe_stops resumptions deadline_misses; do
    say "  info $k=$(summary_value "$out/ctrl.out" "$k")"
  done
}

# (c) every frame recorded during the clean run decodes against the DBC
check_dbc_decode() {
  need iwpgpe-dbc-decode cbi.dbc || return 1
  [ -s /tmp/bus.log ] || { say "FAIL: /tmp/bus.log is empty (check_controller_loop first)"; return 1; }
  iwpgpe-dbc-decode --dbc cbi.dbc --log /tmp/bus.log >"$out/decode.out" 2>&1; rc=$?
  tail -n 20 "$out/decode.out" | sed 's|^|  [decode.out] |'
  [ "$rc" -eq 0 ] || { say "FAIL: iwpgpe-dbc-decode exit status $rc"; return 1; }
}

# (d) garbage on the bus, then the robot stalls: the controller must reject
# the garbage, stop safely, resume, and run at least one whole trial after
# the resumption (learning goes on); it is stopped by SIGTERM once it has
# logged $after_updates updates after the robot came back
flood_sent=0
flood_to_ctrl=0   # of them on the IDs the controller receives (robot -> ctrl)
flood() {   # cangen args...: one flood run of $flood_n frames, counted
  cangen "$iface" -g "$flood_gap" -p 10 -n "$flood_n" "$@" || { say "FAIL: cangen $* failed"; return 1; }
  flood_sent=$((flood_sent + flood_n))
  case " $* " in *" -I 010 "*|*" -I 180 "*|*" -I 190 "*) flood_to_ctrl=$((flood_to_ctrl + flood_n)) ;; esac
}
run_flood() {
  # random IDs, lengths and payloads: classic, FD, FD with BRS, mixed
  flood || return 1
  flood -f || return 1
  flood -f -b || return 1
  flood -m || return 1
  # the protocol's own IDs (PROTOCOL.md), right FD lengths, random payloads
  # (so bad CRCs and counters), and wrong lengths and classic frames too
  for idlen in 010:8 020:8 080:8 100:32 180:48 190:12; do
    id=${idlen%%:*}; len=${idlen#*:}
    flood -I "$id" -L "$len" -f -b || return 1
    flood -I "$id" -L r -f || return 1
    flood -I "$id" -L 8 || return 1
  done
}
check_flood_and_stall() {
  need iwpgpe-virtual-cbi iwpgpe-cbi-controller || return 1
  candump -L "$iface" >/tmp/flood-bus.log 2>/dev/null &
  dump_pid=$!
  start_robot "$out/robot-flood.out" || { kill "$dump_pid"; return 1; }
  t=$(up)
  : >"$out/ctrl-flood.out"; follow_start "$out/ctrl-flood.out"
  # shellcheck disable=SC2046
  timeout "$limit_s" iwpgpe-cbi-controller $(controller_args 0 /tmp/curve-flood.csv) >"$out/ctrl-flood.out" 2>&1 &
  ctrl_pid=$!
  sleep 1
  run_flood; flood_ok=$?
  say "flood: $flood_sent frames sent by cangen in $(elapsed "$t") s"
  if kill -0 "$ctrl_pid" 2>/dev/null; then
    kill -STOP "$robot_pid"; sleep "$stall_s"; kill -CONT "$robot_pid"
    say "stall: virtual robot stopped for $stall_s s and continued"
    stall_ok=0
    logged() { grep -c '^update ' "$out/ctrl-flood.out"; }
    want=$(($(logged) + after_updates)); waited=0
    while [ "$(logged)" -lt "$want" ] && kill -0 "$ctrl_pid" 2>/dev/null && [ "$waited" -lt $((flood_s * 5)) ]; do
      sleep 0.2; waited=$((waited + 1))
    done
    [ "$(logged)" -ge "$want" ] || { say "FAIL: fewer than $after_updates updates logged within $flood_s s after the stall"; stall_ok=1; }
    kill -TERM "$ctrl_pid" 2>/dev/null
  else
    say "FAIL: the controller ended before the stall"; stall_ok=1
  fi
  wait "$ctrl_pid"; rc=$?
  took=$(elapsed "$t")
  follow_stop
  say "controller: exit status $rc after $took s"
  end_controller_run "$out/robot-flood.out"
  bus=$(wc -l </tmp/flood-bus.log)
  malformed=$(summary_value "$out/ctrl-flood.out" malformed_frames)
  say "flood: sent $flood_sent ($flood_to_ctrl on the robot->controller IDs 0x010/0x180/0x190, the rest random IDs or controller->robot IDs); candump saw $bus frames on the bus in all; controller counted malformed_frames=${malformed:-?}"
  [ "$flood_ok" -eq 0 ] && [ "$stall_ok" -eq 0 ] && [ "$robot_ok" -eq 0 ] || return 1
  [ "$bus" -ge "$flood_sent" ] || { say "FAIL: candump saw fewer frames ($bus) than cangen sent ($flood_sent)"; return 1; }
  [ "$rc" -eq 0 ] || { say "FAIL: iwpgpe-cbi-controller exit status $rc (it must survive the flood)"; return 1; }
  expect "$out/ctrl-flood.out" malformed_frames -gt 0 || return 1
  expect "$out/ctrl-flood.out" safe_stops -ge 1 || return 1
  expect "$out/ctrl-flood.out" resumptions -ge 1 || return 1
  expect "$out/ctrl-flood.out" rollouts_since_resumption -ge 1 || return 1
  for k in bad_crc counter_jump repeated wrong_length unknown_id out_of_range rx_frames; do
    say "  info $k=$(summary_value "$out/ctrl-flood.out" "$k")"
  done
}

# (e) an independent robot: cbi_robot.py (python-can, the frame layouts from
# cbi.dbc by canmatrix; its docstring has the details) answers the
# controller's Syncs with a still posture, checks the CRC and the +1 counters
# of every controller frame, then goes silent and checks the safe stop within
# the stale limit; here the controller's own counters must agree with what
# the client sent (no CRC or counter rejection, every state accepted).
py_stale_ms=${VM_PY_STALE_MS:-10}
py_rate=${rate_hz:-1000}
py_wait_us=${VM_PY_WAIT_US:-200000}
py_answer=${VM_PY_ANSWER:-300}
# the controller's stale limit in cycles as main.cpp computes it: max(1, round(ms x rate / 1000))
py_stale_cycles=$(awk -v m="$py_stale_ms" -v r="$py_rate" 'BEGIN { c = int(m * r / 1000 + 0.5); print (c < 1 ? 1 : c) }')

wait_for_line() {  # FILE TEXT SECONDS PID: 0 once FILE holds TEXT; 1 if PID ended or time ran out first
  n=0
  while ! grep -q "$2" "$1" 2>/dev/null; do
    kill -0 "$4" 2>/dev/null || return 1
    n=$((n + 1)); [ "$n" -le $(($3 * 5)) ] || return 1
    sleep 0.2
  done
}
# FILE KEY WANT: the summary value must equal WANT, else TAG goes to $fails
agree() {
  v=$(summary_value "$1" "$2")
  if [ "$v" = "$3" ]; then say "  ok   controller $2=$v (= $4)"; else say "  FAIL controller $2=${v:-?}, want $3 ($4)"; echo "ctrl-$2" >>"$fails"; fi
}
# TAG [cbi_robot.py options...]: one run of the client against the controller;
# every failure found goes into $out/pyrobot-TAG.fails as a tag (client-KIND
# for the client's FAIL[KIND] lines, ctrl-KEY for a controller counter that
# disagrees with the client), so a canary can tell which checks caught it.
python_robot_run() {
  tag=$1; shift
  rout=$out/pyrobot-$tag.out; cout=$out/ctrl-py-$tag.out; fails=$out/pyrobot-$tag.fails
  : >"$fails"
  t=$(up)
  timeout "$limit_s" /usr/bin/python3 -I cbi_robot.py --dbc cbi.dbc --interface "$iface" \
    --stale-cycles "$py_stale_cycles" --answer "$py_answer" "$@" >"$rout" 2>&1 &
  py_pid=$!
  if ! wait_for_line "$rout" "cbi_robot: ready" 180 "$py_pid"; then
    say "FAIL: cbi_robot.py not ready within 180 s"; show "$rout"
    kill "$py_pid" 2>/dev/null; wait "$py_pid"; echo client-setup >>"$fails"; return 0
  fi
  say "cbi_robot.py $* ready $(elapsed "$t") s after its start (python, imports, DBC)"
  t=$(up)
  # shellcheck disable=SC2086  # VM_PY_CONTROLLER_ARGS is meant to split
  timeout "$limit_s" iwpgpe-cbi-controller --interface "$iface" --task "$task" --rate-hz "$py_rate" \
    --lockstep --state-wait-us "$py_wait_us" --stale-ms "$py_stale_ms" ${VM_PY_CONTROLLER_ARGS:-} >"$cout" 2>&1 &
  ctl_pid=$!
  if wait_for_line "$rout" "waiting for the final stop" "$limit_s" "$py_pid"; then
    say "client watched the safe stop after $(elapsed "$t") s; SIGTERM to the controller"
  else
    say "FAIL: the client ended or ran out of time before watching the safe stop"; echo client-run >>"$fails"
  fi
  kill -TERM "$ctl_pid" 2>/dev/null
  wait "$ctl_pid"; crc=$?
  wait "$py_pid"; prc=$?
  say "controller exit status $crc, cbi_robot.py exit status $prc, $(elapsed "$t") s"
  show "$rout"
  grep '^summary:' "$cout" | sed 's|^|  [ctrl-py] |'
  [ "$crc" -eq 0 ] || { echo ctrl-exit >>"$fails"; show "$cout"; }
  [ "$prc" -eq 0 ] || echo client-exit >>"$fails"
  # shellcheck disable=SC2013  # the tags are single words
  for k in $(sed -n 's/^cbi_robot: FAIL\[\([a-z-]*\)\].*/\1/p' "$rout" | sort -u); do echo "client-$k" >>"$fails"; done
  sent=$(summary_value "$rout" states_sent); bad=$(summary_value "$rout" bad_crc_sent)
  if [ -z "$sent" ] || [ -z "$bad" ]; then echo client-summary >>"$fails"; return 0; fi
  agree "$cout" accepted_frames $((sent - bad)) "JointStates sent $sent - declared bad CRCs $bad"
  agree "$cout" bad_crc "$bad" "declared bad CRCs"
  agree "$cout" frames_lost "$bad" "one gap per bad CRC"
  for k in counter_jump repeated wrong_length unknown_id out_of_range; do agree "$cout" "$k" 0 "none"; done
  for k in states late_states missed_states safe_stops faults commands_sent; do
    say "  info $k=$(summary_value "$cout" "$k")"
  done
}
check_python_robot() {
  need /usr/bin/python3 cbi_robot.py cbi.dbc iwpgpe-cbi-controller || return 1
  python_robot_run clean
  [ -s "$fails" ] || return 0
  say "FAIL: $(tr '\n' ' ' <"$fails")"; return 1
}
# The canary: cbi_robot.py --canary sends 3 JointStates with a wrong CRC it
# does not declare, drops one received JointCommand and flips a bit of one
# heartbeat before its checks, and expects the safe stop one Sync early.
# Passes only if every one of these is caught.
check_python_robot_canary() {
  need /usr/bin/python3 cbi_robot.py cbi.dbc iwpgpe-cbi-controller || return 1
  python_robot_run canary --canary
  ok=0
  for k in ctrl-bad_crc client-counter client-crc client-safe-stop; do
    if grep -qx "$k" "$fails"; then say "  ok   canary caught: $k"; else say "FAIL: canary not caught: $k"; ok=1; fi
  done
  return "$ok"
}

checks=${VM_CHECKS:-check_socketcan_selftest check_controller_loop check_dbc_decode check_flood_and_stall}
passed=0; failed=0
for c in $checks; do
  say "--- $c"
  t=$(up)
  if "$c"; then
    say "PASS $c ($(elapsed "$t") s)"; passed=$((passed + 1))
  else
    say "FAIL $c ($(elapsed "$t") s)"; failed=$((failed + 1))
  fi
done
say "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
