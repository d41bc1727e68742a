#!/usr/bin/env python3
"""The module's two speed goals (issue 34), measured on one core:

1. Python overhead per ask/tell round of the default (N = 2, P = 55): a
   round from Python (opt.ask(); opt.tell(returns)) minus the same round in
   C++ (iwpgpe-py-checkpoint-peer --bench: draw, record_return, update on
   the same learner with the same returns), best of 5 repeats each.
   Goal: <= 20 us.
2. Reaching trials per second: tasks.Reaching().evaluate_many (one thread)
   against iwpgpe-host-sim --evaluate on the same theta rows (the same
   trials, bit for bit). Goal: >= 90 % of host-sim's.

  PYTHONPATH=build/release/targets/python /usr/bin/python3 targets/python/bench.py \\
      build/release/targets/python/iwpgpe-py-checkpoint-peer build/release/targets/host-sim/iwpgpe-host-sim
"""
import subprocess
import sys
import time

import numpy as np

import iwpgpe

ROUNDS = 20000
TRIALS = 400
REPEATS = 5


def bench_return(k, i):  # checkpoint_peer.cpp's bench_return
    return ((k * 7 + i * 3) % 11) * 0.1


def python_round_ns():
    best = float("inf")
    returns = [np.array([bench_return(k, 0), bench_return(k, 1)]) for k in range(ROUNDS)]
    for _ in range(REPEATS):
        opt = iwpgpe.Pgpe(55, seed=1)
        t0 = time.perf_counter_ns()
        for k in range(ROUNDS):
            opt.ask()
            opt.tell(returns[k])
        best = min(best, (time.perf_counter_ns() - t0) / ROUNDS)
    return best, opt.mean[0]


def cpp_round_ns(peer):
    best = float("inf")
    for _ in range(REPEATS):
        out = subprocess.run([peer, "--bench", str(ROUNDS)], check=True, capture_output=True, text=True).stdout
        fields = dict(line.split() for line in out.splitlines())
        best = min(best, float(fields["ns_per_round"]))
    return best, float(fields["mean0"])


def trials_per_second(host_sim):
    thetas = np.random.default_rng(5).normal(0.0, 0.2, (TRIALS, 55))
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in thetas) + "\n"
    best_py, best_hs = 0.0, 0.0
    for _ in range(REPEATS):
        task = iwpgpe.tasks.Reaching()
        t0 = time.perf_counter()
        mine = task.evaluate_many(thetas)
        best_py = max(best_py, TRIALS / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        out = subprocess.run([host_sim, "--task", "reaching", "--evaluate"], input=text, check=True,
                             capture_output=True, text=True).stdout
        best_hs = max(best_hs, TRIALS / (time.perf_counter() - t0))
    theirs = np.array([[float(v) for v in line.split()] for line in out.splitlines()])
    # host-sim prints 10 digits: the same trials
    assert np.allclose(mine, theirs, rtol=1e-9, atol=0), "evaluate_many and host-sim --evaluate disagree"
    return best_py, best_hs


def main():
    peer, host_sim = sys.argv[1], sys.argv[2]
    py_ns, py_mean0 = python_round_ns()
    cpp_ns, cpp_mean0 = cpp_round_ns(peer)
    assert py_mean0 == cpp_mean0, "the Python and C++ rounds did not run the same learner"
    print(f"ask/tell round N=2 P=55: python {py_ns / 1000:.2f} us, C++ {cpp_ns / 1000:.2f} us, "
          f"overhead {(py_ns - cpp_ns) / 1000:.2f} us (goal <= 20)")
    py_tps, hs_tps = trials_per_second(host_sim)
    print(f"reaching trials/s: evaluate_many {py_tps:.0f}, iwpgpe-host-sim --evaluate {hs_tps:.0f}, "
          f"ratio {100 * py_tps / hs_tps:.1f} % (goal >= 90 %)")


if __name__ == "__main__":
    main()
