#!/usr/bin/python3
"""Runs iwpgpe-virtual-cbi and iwpgpe-cbi-controller over a socketpair seam
(as process_seam.py does) for a fixed time and prints the controller's
summary lines: how many faults, and of which cause (`fault_causes`), at a
given rate, in real time or --lockstep. A measuring tool, not a test.

  seam_probe.py BUILD_DIR [--rate-hz R] [--seconds S] [--task T] [-- controller options...]
  e.g. seam_probe.py build/release --seconds 20 -- --lockstep
"""
import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("--rate-hz", default="1000")
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--task", default="reaching")
    p.add_argument("extra", nargs="*")
    a = p.parse_args()
    robot = os.path.join(a.build, "targets/virtual-cbi/iwpgpe-virtual-cbi")
    controller = os.path.join(a.build, "targets/cbi-controller/iwpgpe-cbi-controller")
    x, y = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    with tempfile.TemporaryFile("w+") as rout, tempfile.TemporaryFile("w+") as cout, \
            tempfile.TemporaryFile("w+") as cerr:
        rob = subprocess.Popen([robot, "--seam-fd", str(y.fileno()), "--task", a.task, "--rate-hz", a.rate_hz],
                               pass_fds=[y.fileno()], stdout=rout, stderr=subprocess.DEVNULL)
        ctl = subprocess.Popen([controller, "--seam-fd", str(x.fileno()), "--task", a.task, "--rate-hz", a.rate_hz,
                                "--quiet"] + a.extra, pass_fds=[x.fileno()], stdout=cout, stderr=cerr)
        x.close()
        y.close()
        time.sleep(a.seconds)
        for proc in (ctl, rob):
            proc.send_signal(signal.SIGTERM)
            proc.wait()
        cout.seek(0)
        cerr.seek(0)
        sys.stdout.write(cout.read())
        sys.stderr.write(cerr.read())
    return 0


if __name__ == "__main__":
    sys.exit(main())
