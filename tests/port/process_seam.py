#!/usr/bin/python3
"""The two CAN processes end to end on a host without CAN: iwpgpe-virtual-cbi
and iwpgpe-cbi-controller, each given one end of a socketpair(AF_UNIX,
SOCK_SEQPACKET) carrying struct canfd_frame datagrams (--seam-fd), in real
time with their own absolute-deadline loops.

  process_seam.py CONTROLLER ROBOT WORKDIR

Run 1: the controller learns reaching for one update (plus the mean-policy
trials), while the robot is frozen (SIGSTOP) for 0.5 s mid-run: the
controller must report a safe stop and a resumption and still finish, exit 0,
CSV with the learning curve. Run 2: the controller is stopped by SIGTERM: a
clean exit 0 with its summary, and the robot saw the final heartbeat with the
enable request off (it brakes). Run 3: the controller checkpoints after
every recorded trial (--checkpoint), is killed with SIGKILL mid-run, and a new
one started with --resume continues from the checkpointed trial count to its
update; its learning curve (--csv, both lives) must hold each update's row
once: the killed life's row 0 kept, a row the checkpoint does not account for
(appended here, as a kill right after writing a row leaves one) cut, row 1
from the resumed life. Standard library only; exits non-zero
on any failure.
"""
import os
import signal
import struct
import socket
import subprocess
import sys
import time

from cbi_summary import summary

# The paper's 1 kHz. Both processes ask for SCHED_FIFO + mlockall as on the
# robot (granted to root, as in CI; without it they run, with more late
# replies); ctest runs this test alone (RUN_SERIAL).
RATE_HZ = "1000"
# A shared CI host is no real-time machine: even at SCHED_FIFO its virtual
# CPUs stall for milliseconds now and then, and the controller's loop then
# skips those cycles. Measured on the 2-core machine, 2026-12-22, with
# `tests/vm/bench/tick_latency --rate-hz 1000 --cycles 5000 --no-can`'s loop:
# worst wake-up 3-49 ms in 5 s at busy minutes (0.2-0.7 ms at quiet ones);
# `tests/port/seam_probe.py build/release --seconds 20` then counted 16-30
# faults in 20 s, all `watchdog` once lost samples were handled. With the
# robot's default tolerance (2 cycles) each such stall is a watchdog fault
# and one trial lost: no update in 150 s on a bad day. The seam
# test is about the two processes, so it tolerates stalls up to 50 ms
# (the lost-sample handling this exercises is the tick controller's,
# tests/control "lost samples tolerated by max_missed_ticks").
CONTROLLER_TOLERANCE = ["--max-missed-cycles", "50"]


def start(controller, robot, args, task="reaching"):
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    rob = subprocess.Popen([robot, "--seam-fd", str(b.fileno()), "--task", task, "--rate-hz", RATE_HZ],
                           pass_fds=[b.fileno()], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ctl = subprocess.Popen([controller, "--seam-fd", str(a.fileno()), "--task", task, "--rate-hz", RATE_HZ]
                           + CONTROLLER_TOLERANCE + args,
                           pass_fds=[a.fileno()], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    a.close()
    b.close()
    return ctl, rob


def finish(proc, timeout):
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        err += "\n(killed after %g s)" % timeout
    return proc.returncode, out, err


def check(cond, what, failures):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def main():
    controller, robot, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    failures = []

    csv = os.path.join(work, "seam-curve.csv")
    t0 = time.monotonic()
    ctl, rob = start(controller, robot, ["--updates", "1", "--csv", csv, "--quiet"])
    time.sleep(3.0)
    rob.send_signal(signal.SIGSTOP)
    time.sleep(0.5)
    rob.send_signal(signal.SIGCONT)
    rc, out, err = finish(ctl, 150)
    rob.send_signal(signal.SIGTERM)
    rrc, rout, rerr = finish(rob, 10)
    s, rs = summary(out), summary(rout)
    print(out + rout, end="")
    print("run 1: %.1f s" % (time.monotonic() - t0))
    check(rc == 0, "controller exit 0 after --updates 1 (rc %d; stderr: %s)" % (rc, err.strip()[-300:]), failures)
    check(rrc == 0, "virtual robot exit 0 on SIGTERM (rc %d)" % rrc, failures)
    check(s.get("updates") == "1", "one learner update", failures)
    n_per_update = int(s.get("trials", "0"))  # the default learner's N: the trials of its one update
    check(n_per_update >= 2, "the update took N = %d >= 2 trials" % n_per_update, failures)
    check(int(s.get("safe_stops", "0")) >= 1, "a safe stop while the robot was frozen", failures)
    check(int(s.get("resumptions", "0")) >= 1, "a resumption when its states came back", failures)
    check(s.get("malformed_frames") == "0", "no malformed frames on a clean seam", failures)
    rows = open(csv).read().splitlines() if os.path.exists(csv) else []
    check(len(rows) == 3 and rows[0].startswith("update,"), "CSV: header + rows for updates 0 and 1 (%d lines)" % len(rows), failures)

    t0 = time.monotonic()
    ctl, rob = start(controller, robot, ["--quiet"])
    time.sleep(1.5)
    ctl.send_signal(signal.SIGTERM)
    rc, out, err = finish(ctl, 20)
    time.sleep(0.2)
    rob.send_signal(signal.SIGTERM)
    rrc, rout, rerr = finish(rob, 10)
    s, rs = summary(out), summary(rout)
    print("run 2: %.1f s" % (time.monotonic() - t0))
    check(rc == 0 and "cycles" in s, "controller: SIGTERM gives a clean exit 0 with its summary (rc %d)" % rc, failures)
    check(int(rs.get("heartbeats", "0")) >= 1, "the robot received heartbeats", failures)
    check(int(s.get("commands_sent", "0")) > 0, "commands were sent", failures)

    # Run 3: SIGKILL and --resume. The checkpoint file is the port FileStore's
    # (16-byte header) around the run record (port/README.md): trials at byte 16 + 24.
    ckpt = os.path.join(work, "seam.ckpt")
    kcsv = os.path.join(work, "seam-kill-curve.csv")
    for f in (ckpt, ckpt + ".tmp", kcsv):
        if os.path.exists(f):
            os.remove(f)
    t0 = time.monotonic()
    ctl, rob = start(controller, robot, ["--checkpoint", ckpt, "--csv", kcsv, "--quiet"])
    deadline = time.monotonic() + 60
    trials = 0
    part = max(1, n_per_update - 1)  # kill it with part of an update's trials checkpointed
    while time.monotonic() < deadline and trials < part:
        time.sleep(0.2)
        if os.path.exists(ckpt):
            with open(ckpt, "rb") as fh:
                head = fh.read(16 + 28)
            if len(head) == 44:
                trials = struct.unpack_from("<I", head, 40)[0]
    ctl.send_signal(signal.SIGKILL)
    finish(ctl, 10)
    rob.send_signal(signal.SIGTERM)
    finish(rob, 10)
    with open(ckpt, "rb") as fh:
        checkpointed = struct.unpack_from("<I", fh.read(44), 40)[0]
    check(1 <= checkpointed < max(2, n_per_update), "the killed controller had checkpointed %d trials" % checkpointed,
          failures)
    killed_rows = open(kcsv).read().splitlines()
    check(len(killed_rows) == 2 and killed_rows[1].startswith("0,"),
          "the killed life's curve: header + row 0 (%d lines)" % len(killed_rows), failures)
    with open(kcsv, "a") as fh:  # a row written just before the kill, its checkpoint never written
        fh.write("1,%d,0.5,0.5,1,ok,9.9\n" % checkpointed)
    ctl, rob = start(controller, robot, ["--checkpoint", ckpt, "--resume", "--updates", "1", "--csv", kcsv,
                                         "--quiet"])
    rc, out, err = finish(ctl, 120)
    rob.send_signal(signal.SIGTERM)
    finish(rob, 10)
    s = summary(out)
    print("run 3: %.1f s" % (time.monotonic() - t0))
    check(rc == 0, "the resumed controller finished its update (rc %d; stderr: %s)" % (rc, err.strip()[-300:]), failures)
    check(("resumed: updates 0 trials %d" % checkpointed) in err, "it resumed from the %d checkpointed trials" % checkpointed, failures)
    check(s.get("resumed_trials") == str(checkpointed) and s.get("updates") == "1",
          "summary: resumed_trials=%s updates=%s" % (s.get("resumed_trials"), s.get("updates")), failures)
    check(int(s.get("trials", "0")) == n_per_update and int(s.get("checkpoint_failures", "1")) == 0,
          "%d trials in all for the update (%s), every checkpoint written" % (n_per_update, s.get("trials")), failures)
    rows = open(kcsv).read().splitlines() if os.path.exists(kcsv) else []
    updates_col = [r.split(",")[0] for r in rows[1:]]
    check(len(rows) >= 1 and rows[0].startswith("update,") and updates_col == ["0", "1"]
          and rows[1] == killed_rows[1] and rows[2].split(",")[1] == str(n_per_update),
          "the resumed curve: the killed life's row 0, then row 1 of the resumed life, each once (updates %s)"
          % updates_col, failures)

    print("process seam: %d failed" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
