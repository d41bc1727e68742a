#!/usr/bin/python3
"""CMA-ES side by side with host-sim's learners: the same trial budget and
seeds, θ evaluated through one streaming `iwpgpe-host-sim --evaluate`
process, CSVs in host-sim's --csv shape so compare.sh aggregates them.

One row per CMA-ES generation (row 0 = the initial mean): `trials` counts the
sampled θ (the learning trials); `mean_policy_return` is one extra trial of
the distribution mean, like host-sim's mean-policy evaluation (not counted);
`mean_tau` = σ·mean(√diag C); `ess` and `window` = the population size.
x0 = η0 = 0 and σ0 = τ0 of the library default (`iwpgpe-host-sim
--print-config`), as in issue 7.

  /usr/bin/python3 targets/host-sim/cmaes_baseline.py --task reaching --popsize 5 \
      --seeds 1-10 --trials 600 --outdir build/compare [--name cmaes-p5]
  (--popsize 0 = python3-cmaes' default, 4 + floor(3 ln n))
"""
import argparse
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
METRIC = {"reaching": "final_hand_distance_m", "cart-pole": "upright_time_s"}


def seeds(text):
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def default_tau0(binary):
    cfg = subprocess.run([binary, "--print-config"], check=True, capture_output=True, text=True).stdout
    return float(dict(line.split(" ", 1) for line in cfg.splitlines())["initial_stddev"])


def run(ev, task, popsize, seed, budget, sigma0, path):
    P = PARAMS[task]
    opt = CMA(mean=np.zeros(P), sigma=sigma0, seed=seed, population_size=popsize or None)
    t0 = time.time()
    with open(path, "w") as f:
        f.write("update,trials,mean_return_new,mean_policy_return,eta_norm,mean_tau,ess,window,update_status,"
                f"{METRIC[task]},kl_divergence,renyi2_divergence,step_shrink,elapsed_s\n")

        def row(g, trials, mean_new, status):
            mean = opt._mean  # python3-cmaes 0.9 keeps the distribution mean here
            r, m = ev(mean)
            tau = opt._sigma * float(np.mean(np.sqrt(np.diag(opt._C))))
            lam = opt.population_size
            f.write(f"{g},{trials},{mean_new:.8g},{r:.8g},{np.linalg.norm(mean):.8g},{tau:.8g},{lam},{lam},"
                    f"{status},{m:.8g},0,0,0,{time.time() - t0:.4g}\n")

        row(0, 0, float("nan"), "none")
        trials = g = 0
        while trials + opt.population_size <= budget:
            sols, rets = [], []
            for _ in range(opt.population_size):
                x = opt.ask()
                r, _ = ev(x)
                sols.append((x, -r))  # cmaes minimises
                rets.append(r)
            trials += len(sols)
            opt.tell(sols)
            g += 1
            row(g, trials, float(np.mean(rets)), "ok")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "build/release/targets/host-sim/iwpgpe-host-sim"))
    ap.add_argument("--task", required=True, choices=sorted(PARAMS))
    ap.add_argument("--popsize", type=int, default=0, help="0: the library default 4 + floor(3 ln n)")
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--trials", type=int, required=True, help="learning-trial budget per run")
    ap.add_argument("--outdir", required=True)
    ap.add_argument("--name", default=None, help="method name in the file names (default cmaes-p<popsize>)")
    a = ap.parse_args()
    name = a.name or ("cmaes-pdefault" if a.popsize == 0 else f"cmaes-p{a.popsize}")
    sigma0 = default_tau0(a.bin)
    os.makedirs(a.outdir, exist_ok=True)
    with Evaluator(a.bin, a.task) as ev:
        for s in seeds(a.seeds):
            run(ev, a.task, a.popsize, s, a.trials, sigma0, os.path.join(a.outdir, f"{a.task}-{name}.s{s}.csv"))


if __name__ == "__main__":
    main()
