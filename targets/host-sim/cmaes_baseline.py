#!/usr/bin/python3
"""CMA-ES side by side with host-sim's learners: the same trial budget and
seeds, θ evaluated through the Python module iwpgpe of the build tree
(--via module, the default: host-sim's trials in-process, results rounded to
the 10 digits host-sim prints) or one streaming `iwpgpe-host-sim --evaluate`
process (--via subprocess: any binary, e.g. an older frozen one); both give
the same CSVs, with exactly host-sim's --csv header so compare.sh aggregates
them (elapsed_s aside).

The optimiser is search.py's `cmaes_run` (imported, not copied; the search
itself steps the same CmaesRun round-robin over its seeds): python3-cmaes
in coordinates x = θ / σ₀ with σ₀ a per-parameter vector (σ = 1, C = I at the
start), x0 = η0 = 0, full generations only (trials + popsize ≤ budget). σ₀
comes from exactly one of
  --sigma0 S                  uniform: σ₀ᵢ = S
  --feature-stddev [--stddev-position a] [--stddev-velocity b] [--stddev-bias c]
                              the vector the library derives from the feature
                              scales (search.py's initial_stddev_vector, i.e.
                              `iwpgpe-host-sim --feature-stddev
                              --initial-stddev-position a … --print-initial-stddev`;
                              a scale left out keeps the library's default)
  --best-json PATH            popsize and σ₀ of a search result
                              (results/search/cmaes-best.json: best_params
                              popsize, feature_stddev, stddev_* or sigma0)
  --library-default           σ₀ = τ₀ of the library default learner
                              (`iwpgpe-host-sim --task T --print-initial-stddev`);
                              also what is used when none is given
--popsize N: 0 (default) = python3-cmaes' default 4 + floor(3 ln n)
(n = 55 reaching: 16, n = 75 cart-pole: 16); not with --best-json.

One CSV row per generation (row 0 = the initial mean): `trials` counts the
sampled θ (the learning trials); `mean_policy_return` and the task metric are
one extra trial of the distribution mean, like host-sim's mean-policy
evaluation (not counted); `mean_return_new` = mean return of the generation
(nan in row 0, as host-sim); `eta_norm` = ‖mean θ‖; `mean_tau` =
σ·mean(σ₀ ⊙ √diag C); `ess` and `window` = the population size;
`update_status` none / ok; `elapsed_s` since the start of the run; every
other column (KL, Rényi, step and path diagnostics, median τ per feature
group) has no CMA-ES analogue and is 0. The header is checked against the
binary's own (`--updates 0 --csv -`) at start-up.

  /usr/bin/python3 targets/host-sim/cmaes_baseline.py --task reaching --library-default \
      --seeds 101-120 --trials 2400 --outdir build/compare --name cmaes-default
  /usr/bin/python3 targets/host-sim/cmaes_baseline.py --task cart-pole \
      --best-json targets/host-sim/results/search/auc-2026-12-17/cmaes-best.json \
      --seeds 101-120 --trials 600 --outdir build/compare --name cmaes-tuned
  /usr/bin/python3 targets/host-sim/cmaes_baseline.py --task reaching --popsize 10 \
      --feature-stddev --stddev-position 0.05 --stddev-velocity 0.05 --stddev-bias 0.1 ...
(Debian's /usr/bin/python3: python3-cmaes, numpy; search.py also imports optuna.)
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import search  # noqa: E402  (cmaes_run, initial_stddev_vector, PARAMS, seeds)
import evaluator  # noqa: E402

ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
PARAMS = search.PARAMS
METRIC = {"reaching": "final_hand_distance_m", "cart-pole": "upright_time_s"}


def header(task):
    return ("update,trials,mean_return_new,mean_policy_return,eta_norm,mean_tau,ess,window,update_status,"
            f"{METRIC[task]},kl_divergence,renyi2_divergence,step_shrink,return_spread,step_z_norm,step_cosine,"
            "inner_steps,final_ess,rate_factor,path_length,median_tau_position,median_tau_velocity,"
            "median_tau_bias,elapsed_s")


def check_header(binary, task):
    p = subprocess.run([binary, "--task", task, "--updates", "0", "--quiet", "--csv", "-"],
                       check=True, capture_output=True, text=True)
    theirs = p.stdout.splitlines()[0].strip()
    if theirs != header(task):
        sys.exit(f"cmaes_baseline: {binary}'s CSV header changed:\n  {theirs}\nexpected\n  {header(task)}")


def default_popsize(n):
    return 4 + math.floor(3 * math.log(n))  # python3-cmaes' default


class LastResult:
    """Wraps an Evaluator and remembers the last θ and its (return, metric):
    cmaes_run evaluates the distribution mean just before it calls `record`."""

    def __init__(self, ev):
        self.ev = ev
        self.theta = None
        self.result = None

    def __call__(self, theta):
        self.theta = np.array(theta, dtype=float)
        self.result = self.ev(theta)
        return self.result

    def of(self, theta):
        if self.theta is None or not np.array_equal(self.theta, np.asarray(theta, dtype=float)):
            return self.ev(theta)  # not expected; one more (uncounted) evaluation of the mean
        return self.result


def run(ev, task, popsize, sigma_vector, seed, budget, path):
    lam = popsize or default_popsize(PARAMS[task])
    last = LastResult(ev)
    t0 = time.time()
    with open(path + ".tmp", "w") as f:  # renamed when complete: a killed run leaves no CSV
        f.write(header(task) + "\n")

        def record(g, trials, mean_new, mean_theta, tau):
            r, m = last.of(mean_theta)
            f.write(f"{g},{trials},{mean_new:.8g},{r:.8g},{np.linalg.norm(mean_theta):.8g},{tau:.8g},{lam},{lam},"
                    f"{'none' if g == 0 else 'ok'},{m:.8g},0,0,0,0,0,0,0,0,0,0,0,0,0,{time.time() - t0:.4g}\n")

        search.cmaes_run(last, task, seed, popsize or None, sigma_vector, budget, record=record)
    os.replace(path + ".tmp", path)


def sigma_vector_and_popsize(a):
    P = PARAMS[a.task]
    chosen = [x for x in (a.sigma0 is not None, a.feature_stddev, a.best_json is not None, a.library_default) if x]
    if len(chosen) > 1:
        sys.exit("cmaes_baseline: give one of --sigma0, --feature-stddev, --best-json, --library-default")
    scales = {g: v for g, v in (("position", a.stddev_position), ("velocity", a.stddev_velocity),
                                ("bias", a.stddev_bias)) if v is not None}
    if scales and not a.feature_stddev:
        sys.exit("cmaes_baseline: --stddev-position/-velocity/-bias need --feature-stddev")
    popsize = a.popsize or 0
    if a.best_json is not None:
        if a.popsize is not None:
            sys.exit("cmaes_baseline: --best-json sets the popsize; do not give --popsize")
        with open(a.best_json) as f:
            p = json.load(f)["best_params"]
        popsize = int(p["popsize"])
        if p.get("feature_stddev"):
            vec = search.initial_stddev_vector(a.task, {g: float(p["stddev_" + g]) for g in ("position", "velocity", "bias")
                                                        if "stddev_" + g in p})
            how = "best-json feature stddev " + ", ".join(f"{g} {p['stddev_' + g]:.6g}" for g in ("position", "velocity", "bias")
                                                          if "stddev_" + g in p)
        else:
            vec = np.full(P, float(p["sigma0"]))
            how = f"best-json uniform sigma0 {float(p['sigma0']):.6g}"
    elif a.sigma0 is not None:
        vec, how = np.full(P, a.sigma0), f"uniform sigma0 {a.sigma0:g}"
    elif a.feature_stddev:
        vec = search.initial_stddev_vector(a.task, scales)
        how = "feature stddev " + ", ".join(f"{g} {v:g}" for g, v in scales.items())
    elif a.via == "module":
        vec, how = np.asarray(evaluator.module_task(a.task).initial_stddev()), "library default tau0"
    else:
        out = subprocess.run([a.bin, "--task", a.task, "--print-initial-stddev"], check=True, capture_output=True,
                             text=True).stdout
        vec, how = np.array([float(x) for x in out.split()]), "library default tau0"
    if vec.shape != (P,) or not np.all(np.isfinite(vec)) or not np.all(vec > 0):
        sys.exit(f"cmaes_baseline: bad sigma0 vector ({vec.shape[0]} values, {P} expected)")
    return vec, popsize, how


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build/release/targets/host-sim/iwpgpe-host-sim"))
    ap.add_argument("--task", required=True, choices=sorted(PARAMS))
    ap.add_argument("--popsize", type=int, default=None, help="0 (default): python3-cmaes' 4 + floor(3 ln n)")
    ap.add_argument("--sigma0", type=float, default=None, help="uniform sigma0")
    ap.add_argument("--feature-stddev", action="store_true", help="sigma0 vector from the feature scales")
    ap.add_argument("--stddev-position", type=float, default=None)
    ap.add_argument("--stddev-velocity", type=float, default=None)
    ap.add_argument("--stddev-bias", type=float, default=None)
    ap.add_argument("--best-json", default=None, help="popsize and sigma0 from a cmaes-best.json")
    ap.add_argument("--library-default", action="store_true", help="sigma0 = the library default's tau0 vector")
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--trials", type=int, required=True, help="learning-trial budget per run")
    ap.add_argument("--outdir", required=True)
    ap.add_argument("--via", choices=evaluator.VIAS, default="auto",
                    help="module: trials through the Python module iwpgpe; subprocess: an iwpgpe-host-sim --evaluate "
                         "process; auto (default): module for a build tree's binary with the module beside it")
    ap.add_argument("--name", default=None, help="method name in the file names (default cmaes-p<popsize>)")
    a = ap.parse_args()
    if a.popsize is not None and a.popsize < 0:
        sys.exit("cmaes_baseline: --popsize must be ≥ 0")
    search.BIN = a.bin  # initial_stddev_vector runs this binary (--via subprocess)
    search.set_via(a.via, a.bin)
    a.via = search.VIA
    check_header(a.bin, a.task)
    vec, popsize, how = sigma_vector_and_popsize(a)
    name = a.name or ("cmaes-pdefault" if popsize == 0 else f"cmaes-p{popsize}")
    print(f"cmaes_baseline: {a.task} {name}: popsize {popsize or default_popsize(PARAMS[a.task])}"
          f"{' (default)' if popsize == 0 else ''}, {how} (mean sigma0 {np.mean(vec):.4g})", file=sys.stderr)
    os.makedirs(a.outdir, exist_ok=True)
    with evaluator.make_evaluator(a.via, a.bin, a.task) as ev:
        for s in search.seeds(a.seeds):
            run(ev, a.task, popsize, vec, s, a.trials, os.path.join(a.outdir, f"{a.task}-{name}.s{s}.csv"))


if __name__ == "__main__":
    main()
