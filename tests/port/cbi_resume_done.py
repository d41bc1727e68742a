#!/usr/bin/python3
"""iwpgpe-cbi-controller --resume after a finished run: it must say the run
had already reached --updates and run nothing (no cycle, no checkpoint
written, the checkpoint and the CSV unchanged byte for byte). Before the
final checkpoint after the last row (run_loop.hpp), the last one came
before the final update's evaluation trial: the resumed run reported
"resumed: updates 2" of 3 and learned update 3 again. Then the finished
run resumed with a larger --updates goes on from where it ended: one more
update, the curve's rows 0..4 each once. A record of the controller's
format before the run record ("IWCC") is refused as an older format (exit
2, the file left as it is), a run record of the other task as such.

Both processes over a socketpair seam (--seam-fd) as in process_seam.py,
but in --lockstep and --no-realtime: no deadlines, no SCHED_FIFO, about a
second per run. Each checkpoint mode (after every trial, every update) with
and without the mean-policy trials (--no-evaluate).

  cbi_resume_done.py CONTROLLER ROBOT WORKDIR
"""
import os
import signal
import socket
import struct
import subprocess
import sys
import zlib

from cbi_summary import summary

UPDATES = 3


def run(controller, robot, args):
    """One controller life against a fresh virtual robot: (rc, stdout, stderr)."""
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    rob = subprocess.Popen([robot, "--seam-fd", str(b.fileno()), "--task", "reaching", "--no-realtime"],
                           pass_fds=[b.fileno()], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ctl = subprocess.Popen([controller, "--seam-fd", str(a.fileno()), "--task", "reaching", "--lockstep",
                            "--no-realtime", "--quiet"] + args,
                           pass_fds=[a.fileno()], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    a.close()
    b.close()
    try:
        out, err = ctl.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        ctl.kill()
        out, err = ctl.communicate()
        err += "\n(killed after 120 s)"
    rob.send_signal(signal.SIGTERM)
    rob.wait(timeout=10)
    return ctl.returncode, out, err


def read(path):
    with open(path, "rb") as fh:
        return fh.read()


def check(cond, what, failures):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def one_mode(controller, robot, work, mode, evaluate, failures):
    name = "%s%s" % (mode, "" if evaluate else "-no-evaluate")
    ckpt = os.path.join(work, name + ".ckpt")
    csv = os.path.join(work, name + ".csv")
    for f in (ckpt, ckpt + ".tmp", csv):
        if os.path.exists(f):
            os.remove(f)
    extra = ["--checkpoint-every", mode] + ([] if evaluate else ["--no-evaluate"])
    common = ["--checkpoint", ckpt, "--csv", csv] + extra
    rc, out, err = run(controller, robot, common + ["--updates", str(UPDATES)])
    s = summary(out)
    check(rc == 0 and s.get("updates") == str(UPDATES),
          "%s: the run reached update %d (rc %d, %s)" % (name, UPDATES, rc, err.strip()[-200:]), failures)
    trials = s.get("trials")
    ckpt_done, csv_done = read(ckpt), read(csv)

    rc, out, err = run(controller, robot, common + ["--updates", str(UPDATES), "--resume"])
    s = summary(out)
    check(rc == 0, "%s: the resumed finished run exits 0 (rc %d)" % (name, rc), failures)
    check(("resumed: updates %d trials %s" % (UPDATES, trials)) in err,
          "%s: it resumed at updates %d trials %s (%s)" % (name, UPDATES, trials,
                                                         [l for l in err.splitlines() if "resumed:" in l]), failures)
    check("update %d was already reached" % UPDATES in err, "%s: it says update %d was already reached" % (name, UPDATES),
          failures)
    check(s.get("cycles") == "0" and s.get("checkpoints_written") == "0" and s.get("updates") == str(UPDATES),
          "%s: no cycle, no checkpoint, updates %d (cycles=%s checkpoints_written=%s updates=%s)"
          % (name, UPDATES, s.get("cycles"), s.get("checkpoints_written"), s.get("updates")), failures)
    check(read(ckpt) == ckpt_done and read(csv) == csv_done, "%s: checkpoint and CSV unchanged" % name, failures)

    rc, out, err = run(controller, robot, common + ["--updates", str(UPDATES + 1), "--resume"])
    s = summary(out)
    rows = [r.split(",")[0] for r in read(csv).decode().splitlines()[1:]]
    want = [str(k) for k in range(0 if evaluate else 1, UPDATES + 2)]
    check(rc == 0 and s.get("updates") == str(UPDATES + 1) and rows == want,
          "%s: resumed with --updates %d: one more update, rows %s (rc %d, updates=%s, rows %s)"
          % (name, UPDATES + 1, want, rc, s.get("updates"), rows), failures)


def file_store(payload):
    """The FileStore's framing (port/README.md): "IWF1", length, CRC-32s."""
    head = struct.pack("<4sII", b"IWF1", len(payload), zlib.crc32(payload))
    return head + struct.pack("<I", zlib.crc32(head)) + payload


def refusals(controller, robot, work, failures):
    # IWCC as the controller wrote it: magic, u16 version 1, u16 task 0, u32
    # trials, u32 updates, f64 sum, u32 batch trials, u32 learner bytes, learner.
    old = os.path.join(work, "iwcc.ckpt")
    learner = bytes(100)
    with open(old, "wb") as fh:
        fh.write(file_store(struct.pack("<4sHHIIdII", b"IWCC", 1, 0, 4, 2, 0.5, 0, len(learner)) + learner))
    before = read(old)
    rc, out, err = run(controller, robot, ["--checkpoint", old, "--resume", "--updates", "1"])
    check(rc == 2 and "older format" in err and read(old) == before,
          "an IWCC record (before the run record) is refused as an older format, exit 2, the file kept "
          "(rc %d, %s)" % (rc, err.strip()[-200:]), failures)
    # A run record (port/README.md) of task 1, cart-pole, for the reaching controller.
    other = os.path.join(work, "cart-pole.ckpt")
    with open(other, "wb") as fh:
        fh.write(file_store(struct.pack("<4sHHQIIIIdQQI", b"IWRR", 1, 1, 0, 1, 0, 0, 0, 0.0, 0, 0, len(learner))
                            + learner))
    rc, out, err = run(controller, robot, ["--checkpoint", other, "--resume", "--updates", "1"])
    check(rc == 2 and "other --task" in err, "a run record of the other task is refused as such (rc %d, %s)"
          % (rc, err.strip()[-200:]), failures)


def main():
    controller, robot, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    failures = []
    for mode in ("trial", "update"):
        for evaluate in (True, False):
            one_mode(controller, robot, work, mode, evaluate, failures)
    refusals(controller, robot, work, failures)
    print("cbi resume after the end: %d failed" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
