#!/usr/bin/python3
"""The hyper-parameter search: Optuna (Debian's python3-optuna,
TPE, multivariate, median pruning) over every knob of one method at once,
scored on BOTH tasks together (reaching 600 learning trials, cart-pole 100)
on the training seeds only (1-10 unless told). Every method gets the same
budget: the same number of Optuna trials, the same seeds, the same score, the
same pruner.

  methods: iwpgpe (the library's PGPE learner with reuse), pgpe (the same
  learner, on-policy: no reuse), reinforce, cmaes (python3-cmaes through one
  streaming `iwpgpe-host-sim --evaluate` per task).

Score of one run: 0.5 x the area under the mean-policy return curve over the
trial budget + 0.5 x the mean of the last 10 % of it, both as fractions of the
fixed reference return R* (results/reference_returns.csv); the trial's score is
the mean over tasks and seeds. Intermediate values (for pruning) are the
running mean after each seed, seeds in a fixed order.

Workers share one study storage: SQLite by default (local processes), any
SQLAlchemy URL (e.g. postgresql://user@host/db) for many machines.

  /usr/bin/python3 targets/host-sim/search.py --method iwpgpe --trials 150 --workers 2
  /usr/bin/python3 targets/host-sim/search.py --method iwpgpe --report        # best trial, log
  /usr/bin/python3 targets/host-sim/search.py --method iwpgpe --worker \\
      --storage postgresql://iwpgpe@localhost/iwpgpe_search     # one more worker on a shared study

Writes results/search/<method>.log (one line per finished trial) and
results/search/<method>-best.json; the study itself lives in the storage
(default build/search/<method>.db).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import optuna

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
from evaluator import Evaluator  # noqa: E402

BIN = os.path.join(ROOT, "build/release/targets/host-sim/iwpgpe-host-sim")
BUDGET = {"reaching": 600, "cart-pole": 100}
PARAMS = {"reaching": 55, "cart-pole": 75}
TASKS = ("reaching", "cart-pole")
OUT = os.path.join(HERE, "results", "search")


def reference_returns():
    out = {}
    with open(os.path.join(HERE, "results", "reference_returns.csv")) as f:
        next(f)
        for line in f:
            task, r = line.strip().split(",")[:2]
            out[task] = float(r)
    return out


R_STAR = reference_returns()


def seeds(text):
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def run_score(trials, returns, task):
    """0.5 AUC + 0.5 final, as fractions of R*, of a mean-policy curve:
    returns[k] holds from trials[k] until trials[k+1] (the last to the budget)."""
    budget = BUDGET[task]
    t = np.minimum(np.asarray(trials, dtype=float), budget)
    y = np.asarray(returns, dtype=float) / R_STAR[task]
    y = np.where(np.isfinite(y), y, 0.0)
    ends = np.append(t[1:], budget)
    auc = float(np.sum(y * np.maximum(ends - t, 0.0)) / budget)
    tail = y[t >= 0.9 * budget]
    final = float(np.mean(tail)) if len(tail) else float(y[-1])
    return 0.5 * auc + 0.5 * final


# ---- the methods: a search space and one run ---------------------------------

def space_pgpe(trial, reuse):
    """Flags of iwpgpe-host-sim for one trial (PGPE family)."""
    pairs = trial.suggest_categorical("symmetric", [False, True])
    n = 2 * trial.suggest_int("pairs_per_update", 1, 5) if pairs else trial.suggest_int("N", 2, 10)
    flags = ["--learner", "iwpgpe" if reuse else "pgpe", "--N", str(n)]
    flags += ["--symmetric" if pairs else "--no-symmetric"]
    if reuse:
        flags += ["--Nprime", str(max(n, trial.suggest_int("Nprime", 5, 64)))]
    flags += ["--learning-rate", f"{trial.suggest_float('learning_rate', 0.1, 3.0, log=True):.6g}"]
    flags += ["--stddev-learning-rate", f"{trial.suggest_float('stddev_learning_rate', 0.02, 1.0, log=True):.6g}"]
    flags += ["--max-log-stddev-step", f"{trial.suggest_float('max_log_stddev_step', 0.05, 0.3465):.6g}"]
    flags += ["--max-kl-step", f"{trial.suggest_float('max_kl_step', 0.1, 100.0, log=True):.6g}"]
    if trial.suggest_categorical("feature_stddev", [False, True]):
        flags += ["--feature-stddev"]
        for g in ("position", "velocity", "bias"):
            flags += [f"--initial-stddev-{g}", f"{trial.suggest_float('stddev_' + g, 0.003, 1.0, log=True):.6g}"]
    else:
        flags += ["--uniform-stddev", "--initial-stddev",
                  f"{trial.suggest_float('initial_stddev', 0.02, 2.0, log=True):.6g}"]
    k = trial.suggest_int("inner_steps", 1, 8)
    flags += ["--inner-steps", str(k)]
    if k > 1:
        flags += ["--inner-min-ess-fraction",
                  f"{trial.suggest_float('inner_min_ess_fraction', 0.02, 0.5, log=True):.6g}"]
    flags += ["--ess-rate-exponent", f"{trial.suggest_float('ess_rate_exponent', 0.0, 1.0):.6g}"]
    if trial.suggest_categorical("stddev_path", [False, True]):
        flags += ["--stddev-path-gain", f"{trial.suggest_float('stddev_path_gain', 0.005, 0.5, log=True):.6g}",
                  "--stddev-path-rate", f"{trial.suggest_float('stddev_path_rate', 0.05, 1.0, log=True):.6g}"]
    else:
        flags += ["--stddev-path-gain", "0"]
    return flags, n


def space_reinforce(trial):
    n = trial.suggest_int("N", 2, 20)
    flags = ["--learner", "reinforce", "--N", str(n)]
    flags += ["--learning-rate", f"{trial.suggest_float('learning_rate', 1e-3, 3.0, log=True):.6g}"]
    flags += ["--initial-stddev", f"{trial.suggest_float('initial_stddev', 0.01, 3.0, log=True):.6g}"]
    flags += ["--step-rule", trial.suggest_categorical("step_rule", ["normalized", "fixed"])]
    flags += ["--baseline", trial.suggest_categorical("baseline", ["optimal", "mean", "zero"])]
    flags += ["--learn-stddev" if trial.suggest_categorical("learn_stddev", [True, False]) else "--fixed-stddev"]
    return flags, n


def host_sim_run(task, seed, flags, n):
    updates = BUDGET[task] // n
    cmd = [BIN, "--task", task, "--seed", str(seed), "--updates", str(updates), "--quiet", "--csv", "-"] + flags
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {p.stderr.strip()}")
    lines = p.stdout.strip().splitlines()
    head = lines[0].split(",")
    ti, ri = head.index("trials"), head.index("mean_policy_return")
    rows = [l.split(",") for l in lines[1:]]
    return [int(r[ti]) for r in rows], [float(r[ri]) for r in rows]


def cmaes_space(trial):
    popsize = trial.suggest_int("popsize", 4, 40)
    feature = trial.suggest_categorical("feature_stddev", [False, True])
    if feature:
        scales = {g: trial.suggest_float("stddev_" + g, 0.003, 1.0, log=True) for g in ("position", "velocity", "bias")}
        sigma = None
    else:
        scales = None
        sigma = trial.suggest_float("sigma0", 0.02, 2.0, log=True)
    return popsize, scales, sigma


def initial_stddev_vector(task, scales):
    """τ₀ per parameter as the library derives it (--print-initial-stddev)."""
    cmd = [BIN, "--task", task, "--feature-stddev", "--print-initial-stddev"]
    for g, v in scales.items():
        cmd += [f"--initial-stddev-{g}", f"{v:.6g}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return np.array([float(x) for x in out.split()])


def cmaes_run(ev, task, seed, popsize, sigma_vector, budget, record=None):
    """CMA-ES in coordinates x = θ / σ₀ (σ₀ per parameter, σ = 1 in x):
    the same initial exploration vector the PGPE learner gets. Returns the
    mean-policy curve (trials, returns); `record(g, trials, mean_new, mean_theta,
    sigma_theta_mean)` per generation if given."""
    from cmaes import CMA
    P = PARAMS[task]
    opt = CMA(mean=np.zeros(P), sigma=1.0, seed=seed, population_size=popsize)
    trials_curve, returns_curve = [0], [ev(np.zeros(P))[0]]
    if record:
        record(0, 0, float("nan"), np.zeros(P), float(np.mean(sigma_vector)))
    trials = g = 0
    while trials + opt.population_size <= budget:
        sols, rets = [], []
        for _ in range(opt.population_size):
            x = opt.ask()
            r, _ = ev(sigma_vector * x)
            sols.append((x, -r))
            rets.append(r)
        trials += len(sols)
        opt.tell(sols)
        g += 1
        mean = sigma_vector * opt._mean  # python3-cmaes 0.9 keeps the distribution mean here
        trials_curve.append(trials)
        returns_curve.append(ev(mean)[0])
        if record:
            tau = opt._sigma * float(np.mean(sigma_vector * np.sqrt(np.diag(opt._C))))
            record(g, trials, float(np.mean(rets)), mean, tau)
    return trials_curve, returns_curve


def make_objective(method, seed_list):
    def objective(trial):
        scores = []
        if method == "cmaes":
            popsize, scales, sigma = cmaes_space(trial)
            vectors = {t: (initial_stddev_vector(t, scales) if scales else np.full(PARAMS[t], sigma)) for t in TASKS}
            evs = {t: Evaluator(BIN, t) for t in TASKS}
        else:
            flags, n = space_reinforce(trial) if method == "reinforce" else space_pgpe(trial, method == "iwpgpe")
            trial.set_user_attr("flags", " ".join(flags))
        try:
            for step, seed in enumerate(seed_list):
                for task in TASKS:
                    if method == "cmaes":
                        tr, rr = cmaes_run(evs[task], task, seed, popsize, vectors[task], BUDGET[task])
                    else:
                        try:
                            tr, rr = host_sim_run(task, seed, flags, n)
                        except RuntimeError as e:
                            trial.set_user_attr("error", str(e)[-300:])
                            return 0.0
                    scores.append(run_score(tr, rr, task))
                trial.report(float(np.mean(scores)), step)
                if trial.should_prune():
                    raise optuna.TrialPruned()
        finally:
            if method == "cmaes":
                for ev in evs.values():
                    ev.close()
        return float(np.mean(scores))
    return objective


def log_line(study, trial):
    os.makedirs(OUT, exist_ok=True)
    rec = {"number": trial.number, "state": trial.state.name, "value": trial.value,
           "intermediate": {str(k): round(v, 5) for k, v in sorted(trial.intermediate_values.items())},
           "params": trial.params, "flags": trial.user_attrs.get("flags"),
           "seconds": round((trial.datetime_complete - trial.datetime_start).total_seconds(), 1)
           if trial.datetime_complete else None}
    with open(os.path.join(OUT, f"{study.study_name}.log"), "a") as f:
        f.write(json.dumps(rec, sort_keys=True) + "\n")


def storage_for(a):
    url = a.storage or f"sqlite:///{os.path.join(ROOT, 'build', 'search', a.method + '.db')}"
    if url.startswith("sqlite:///"):
        os.makedirs(os.path.dirname(url[len("sqlite:///"):]), exist_ok=True)
        return optuna.storages.RDBStorage(url, engine_kwargs={"connect_args": {"timeout": 120}})
    return optuna.storages.RDBStorage(url)


def study_for(a, worker_seed):
    sampler = optuna.samplers.TPESampler(multivariate=True, group=True, constant_liar=True,
                                         n_startup_trials=a.startup, seed=worker_seed)
    pruner = optuna.pruners.MedianPruner(n_startup_trials=a.startup, n_warmup_steps=2)
    return optuna.create_study(study_name=a.study or a.method, storage=storage_for(a), sampler=sampler, pruner=pruner,
                               direction="maximize", load_if_exists=True)


def worker(a):
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = study_for(a, a.sampler_seed)
    cb = optuna.study.MaxTrialsCallback(a.trials, states=(optuna.trial.TrialState.COMPLETE,
                                                          optuna.trial.TrialState.PRUNED))
    study.optimize(make_objective(a.method, seeds(a.seeds)), n_trials=a.trials, callbacks=[cb, log_line])


def report(a):
    study = study_for(a, a.sampler_seed)
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    pruned = [t for t in study.trials if t.state == optuna.trial.TrialState.PRUNED]
    best = study.best_trial
    info = {"method": a.method, "seeds": a.seeds, "trials_complete": len(done), "trials_pruned": len(pruned),
            "best_number": best.number, "best_value": best.value, "best_params": best.params,
            "best_flags": best.user_attrs.get("flags")}
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, f"{a.study or a.method}-best.json"), "w") as f:
        json.dump(info, f, indent=1, sort_keys=True)
        f.write("\n")
    print(json.dumps(info, indent=1, sort_keys=True))
    top = sorted(done, key=lambda t: -t.value)[:a.top]
    for t in top:
        print(f"#{t.number} {t.value:.4f} {t.user_attrs.get('flags', t.params)}")


def main():
    global BIN, OUT
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--method", required=True, choices=["iwpgpe", "pgpe", "reinforce", "cmaes"])
    ap.add_argument("--trials", type=int, default=150, help="total Optuna trials of the study (all workers)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes")
    ap.add_argument("--worker", action="store_true", help="run as one worker of an existing or new study")
    ap.add_argument("--storage", default=None, help="SQLAlchemy URL (default sqlite:///build/search/METHOD.db)")
    ap.add_argument("--seeds", default="1-10", help="training seeds (never the held-out 101-120)")
    ap.add_argument("--startup", type=int, default=20, help="random trials before TPE, and before pruning")
    ap.add_argument("--sampler-seed", type=int, default=17)
    ap.add_argument("--report", action="store_true", help="print and write the best trial")
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--bin", default=BIN)
    ap.add_argument("--study", default=None, help="study name (default: the method)")
    ap.add_argument("--out", default=OUT, help="where the log and the best trial go (default results/search)")
    a = ap.parse_args()
    BIN = a.bin
    OUT = os.path.abspath(a.out)
    if a.report:
        report(a)
        return
    if a.worker:
        worker(a)
        return
    study_for(a, a.sampler_seed)  # create it once before the workers race for it
    # The workers run a private copy of the binary: a rebuild of the release
    # tree during a search (the linker replaces the file) cannot fail a trial.
    private = os.path.join(ROOT, "build", "search", "bin", f"{a.study or a.method}-iwpgpe-host-sim")
    os.makedirs(os.path.dirname(private), exist_ok=True)
    shutil.copy2(BIN, private + ".tmp")
    os.replace(private + ".tmp", private)
    BIN = private
    t0 = time.time()
    procs = [subprocess.Popen([sys.executable, __file__, "--worker", "--method", a.method, "--trials", str(a.trials),
                               "--seeds", a.seeds, "--startup", str(a.startup), "--sampler-seed",
                               str(a.sampler_seed * 10 + i), "--bin", BIN, "--out", OUT]
                              + (["--study", a.study] if a.study else [])
                              + (["--storage", a.storage] if a.storage else []))
             for i in range(a.workers)]
    rc = max(p.wait() for p in procs)
    print(f"search: {a.method}: {time.time() - t0:.0f} s with {a.workers} workers", file=sys.stderr)
    report(a)
    sys.exit(rc)


if __name__ == "__main__":
    main()
