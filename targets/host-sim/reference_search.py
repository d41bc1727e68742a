#!/usr/bin/python3
"""Reference returns: a long, bounded search for the best-known return of
each host-sim task, through one streaming `iwpgpe-host-sim --evaluate`
process per task (deterministic trials: host-sim resets the plant to the
exact start state after every trial; ~2–4 ms each).

  * CMA-ES (Debian's python3-cmaes) from several starts: x0 = 0 with
    σ0 = 0.5 (the default τ0) and two seeds, x0 = 0 with a larger population
    and σ0 = 1, and a local refinement (σ0 = 0.05) from the best point so far;
    for reaching also a start from the hand-made exact-reach policy.
  * reaching: the hand-made exact-reach policy ψ̇^des = −k(ψ − ψ*), ψ* from
    inverse kinematics (`iwpgpe-host-sim --reach-policy k`), for several k.

Writes targets/host-sim/results/reference_returns.{csv,md} and the best θ of
each task (reference_theta_<task>.txt, one line, --evaluate format).

  /usr/bin/python3 targets/host-sim/reference_search.py [--budget TRIALS_PER_START]
"""
import argparse
import math
import os
import subprocess
import sys
import time

import numpy as np
from cmaes import CMA

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from evaluator import Evaluator  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
PARAMS = {"reaching": 55, "cart-pole": 75}
METRIC = {"reaching": "final hand distance (m)", "cart-pole": "longest time within 0.3 rad of upright (s)"}


def cmaes_run(ev, x0, sigma0, popsize, seed, budget, best, log):
    opt = CMA(mean=np.array(x0, dtype=float), sigma=sigma0, population_size=popsize, seed=seed)
    used = 0
    run_best = (-math.inf, None, None)
    while used + opt.population_size <= budget:
        sols = []
        for _ in range(opt.population_size):
            x = opt.ask()
            r, m = ev(x)
            used += 1
            sols.append((x, -r))
            if r > run_best[0]:
                run_best = (r, m, x.copy())
            if r > best[0]:
                best[0], best[1], best[2] = r, m, x.copy()
        opt.tell(sols)
        if opt.should_stop():
            break
    log.append((x0 is not None, sigma0, opt.population_size, seed, used, run_best[0], run_best[1]))
    return run_best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "build/release/targets/host-sim/iwpgpe-host-sim"))
    ap.add_argument("--budget", type=int, default=12000, help="trials per CMA-ES start (default 12000)")
    ap.add_argument("--tasks", default="reaching,cart-pole")
    ap.add_argument("--out", default=os.path.join(ROOT, "targets/host-sim/results"))
    a = ap.parse_args()
    t_start = time.time()
    rows, sections = [], []
    for task in a.tasks.split(","):
        P = PARAMS[task]
        t0 = time.time()
        best = [-math.inf, None, None]
        runs = []   # (label, trials, best return, metric)
        log = []
        with Evaluator(a.bin, task) as ev:
            reach = []
            if task == "reaching":
                for k in (2.5, 5, 10, 20, 40, 80):
                    th = subprocess.run([a.bin, "--task", "reaching", "--reach-policy", str(k)], check=True,
                                        capture_output=True, text=True)
                    theta = np.array([float(v) for v in th.stdout.split()])
                    r, m = ev(theta)
                    reach.append((k, r, m, theta))
                    if r > best[0]:
                        best[0], best[1], best[2] = r, m, theta.copy()
                kbest = max(reach, key=lambda t: t[1])
            starts = [("x0 = 0, σ0 = 0.5, default popsize, seed 1", np.zeros(P), 0.5, None, 1),
                      ("x0 = 0, σ0 = 0.5, default popsize, seed 2", np.zeros(P), 0.5, None, 2),
                      ("x0 = 0, σ0 = 1, popsize 40, seed 3", np.zeros(P), 1.0, 40, 3)]
            if task == "reaching":
                starts.append((f"x0 = exact-reach θ (k = {kbest[0]:g}), σ0 = 0.2, seed 4", kbest[3], 0.2, None, 4))
            for label, x0, s0, pop, seed in starts:
                rb = cmaes_run(ev, x0, s0, pop, seed, a.budget, best, log)
                runs.append((label, log[-1][4], rb[0], rb[1]))
                print(f"{task}: {label}: best {rb[0]:.4f} ({rb[1]:.4g}) after {log[-1][4]} trials, "
                      f"{time.time() - t0:.0f} s", file=sys.stderr, flush=True)
            label = "local refinement from the best so far, σ0 = 0.05, seed 5"
            rb = cmaes_run(ev, best[2], 0.05, None, 5, a.budget, best, log)
            runs.append((label, log[-1][4], rb[0], rb[1]))
            print(f"{task}: {label}: best {rb[0]:.4f} after {log[-1][4]} trials", file=sys.stderr, flush=True)
            trials = ev.trials
        secs = time.time() - t0
        with open(os.path.join(a.out, f"reference_theta_{task}.txt"), "w") as f:
            f.write(" ".join(repr(float(v)) for v in best[2]) + "\n")
        rows.append((task, best[0], best[1], trials, secs))
        md = [f"## {task}", "",
              f"Best-known return **{best[0]:.2f}** ({METRIC[task]}: {best[1]:.4g}); "
              f"{trials} trials in {secs:.0f} s. Its θ: `reference_theta_{task}.txt` "
              f"(`iwpgpe-host-sim --task {task} --evaluate < targets/host-sim/results/reference_theta_{task}.txt`).", "",
              "| search | trials | best return | " + METRIC[task] + " |", "| --- | --- | --- | --- |"]
        if task == "reaching":
            for k, r, m, _ in reach:
                md.append(f"| exact-reach policy ψ̇ᵈᵉˢ = −k(ψ − ψ*), k = {k:g} /s | 1 | {r:.2f} | {m:.3g} |")
        for label, n, r, m in runs:
            md.append(f"| CMA-ES, {label} | {n} | {r:.2f} | {m:.3g} |")
        sections.append("\n".join(md) + "\n")
    with open(os.path.join(a.out, "reference_returns.csv"), "w") as f:
        f.write("task,reference_return,metric,trials,seconds\n")
        for task, r, m, n, s in rows:
            f.write(f"{task},{r:.6f},{m:.6g},{n},{s:.0f}\n")
    cmd = "/usr/bin/python3 targets/host-sim/reference_search.py" + (
        f" --budget {a.budget}" if a.budget != 12000 else "")
    with open(os.path.join(a.out, "reference_returns.md"), "w") as f:
        f.write("# Reference returns of the host-sim tasks\n\n"
                "The best-known return of each task, the denominator of every threshold in `table.md` "
                "(90 % and 95 % of it). Found by a bounded long search through "
                "`iwpgpe-host-sim --evaluate` (deterministic trials: the same θ always gives the same return), "
                "made by\n\n"
                f"    cmake --preset release && cmake --build --preset release --target iwpgpe-host-sim\n    {cmd}\n\n"
                f"({sum(r[3] for r in rows)} trials, {time.time() - t_start:.0f} s on one core, {time.strftime('%Y-%m-%d')}). "
                "CMA-ES is Debian's python3-cmaes (`cmaes.CMA`, minimising −R); the default population for "
                "n = 55 / 75 parameters is 4 + ⌊3 ln n⌋ = 16 / 16. `reference_returns.csv` holds the numbers "
                "compare.sh reads.\n\n" + "\n".join(sections))
    print(open(os.path.join(a.out, "reference_returns.csv")).read())


if __name__ == "__main__":
    main()
