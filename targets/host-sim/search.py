#!/usr/bin/python3
"""The hyper-parameter search that scores the long run: Optuna (Debian's
python3-optuna 3.1: TPE, multivariate, constant liar, median pruning) over
every knob of one method at once, on BOTH tasks together, on training seeds
only (reaching 41-45, cart-pole 41-56 unless told; never the held-out 101-120).

  methods (their search spaces: the marked "SEARCH SPACES" section below,
  one function per method):
    iwpgpe       the library's PGPE learner with reuse (natural or ClipUp step)
    pgpe-clipup  on-policy PGPE (`--learner pgpe`) with the ClipUp step, pairs
    reinforce    REINFORCE on the same linear policy
    cmaes        python3-cmaes through one streaming `--evaluate` per task

Objective. Each run's mean-policy return curve (CSV column mean_policy_return
against trials) is read at the budgets B: reaching 300, 600, 1200, 2400
trials; cart-pole 100, 300, 600. The value at B is the mean of the curve's
points with trials in (0.9 B, B] (the last point <= B if there is none), as a
fraction of the fixed reference return R* (results/reference_returns.csv).
Score of a trial = mean over the two tasks of (mean over the task's budgets
of (mean over seeds of that fraction)). The old score (0.5 x the area under
the curve + 0.5 x its last 10 %, reaching 600, cart-pole 100: `run_score`) is
still computed for the record (user attribute / log field "old_score"), but
is not the objective.

Pruning (MedianPruner, n_startup_trials = --startup, n_warmup_steps = 0) at
the steps 0: {reaching 300, cart-pole 100}, 1: {600, 300}, 2: {1200, 600},
3: {reaching 2400}; the value reported at step s is the objective restricted
to the budgets reached so far.

How the runs are made (--via). `module` (the default for the build tree's
binary, --via auto): in the worker's process through the Python module
iwpgpe beside the binary (<build>/targets/python, targets/python/; found as
evaluator.py says, a clear exit if it is not built): a PGPE run is
iwpgpe.tasks.X().pgpe(seed, **the flags as options) driven update by update
(ask, evaluate_many, tell, the mean policy's trial every --eval-every), its
curve rounded to the 8 digits host-sim's CSV prints; a CMA-ES trial's θ go
to evaluate_many, rounded to the 10 digits `--evaluate` prints. Same curves,
same objective values as `subprocess` (ctest python:search_via_module);
REINFORCE (not in the module) always runs the binary. `subprocess` (and
auto with a binary that has no module beside it, e.g. a frozen copy): a
host-sim trial starts all its seed runs (both
tasks) at once as subprocesses streaming their CSV (`--csv - --quiet`,
`--eval-every max(1, 10 // N)`: a CSV row at most every 10 learning trials),
reads them as they come, holds (SIGSTOP) a run that has passed the step's
budget until every run has, reports, and on a prune kills them all. CMA-ES
steps the same way in Python, round-robin over the seeds' CMA objects (one
`--evaluate` process per task serves every seed; the mean is evaluated every
max(1, 10 // popsize) generations and after the last). A local worker
(`--workers N`) is pinned to one CPU (the runs of its trial time-slice it);
--no-pin leaves the scheduler free.

Workers share one study storage: SQLite by default (local processes), any
SQLAlchemy URL (e.g. postgresql://user@host/db) for many machines. A study
records its objective; a study or log of another objective (the old
AUC + final search) is refused, not mixed.

  /usr/bin/python3 targets/host-sim/search.py --method iwpgpe --trials 150 --workers 2
  /usr/bin/python3 targets/host-sim/search.py --method iwpgpe --via subprocess --bin build/search/frozen/BIN ...
  /usr/bin/python3 targets/host-sim/search.py --method pgpe-clipup --report     # best trial, its JSON
  /usr/bin/python3 targets/host-sim/search.py --method iwpgpe --worker \\
      --storage postgresql://iwpgpe@localhost/iwpgpe_search     # one more worker on a shared study
  /usr/bin/python3 targets/host-sim/search.py --noise default                  # seed noise, seeds 1-40
  /usr/bin/python3 targets/host-sim/search.py --noise "--N 4 --Nprime 20" --noise-seeds 2 --out /tmp/n

--noise CONFIG runs one host-sim configuration (its flags, or `default` for the
library default) on seeds 1-40 (--noise-seeds K: 1-K) of both tasks to the
last budget, prints per task the mean and the seed-to-seed standard deviation
of the per-seed score component (mean over the task's budgets of the
fraction) and the seeds n = ceil((sd / 0.01)^2) a standard error of 0.01
needs, and writes OUT/noise.md (command, date, commit).

Writes OUT/<study>.log (one JSON line per finished trial: state, value,
intermediate values, per-budget fractions, old score, params, flags, wall and
CPU seconds, the commit at start with "-dirty" if tracked files were modified,
the binary's sha256, via, the module's sha256 when via module) and OUT/<study>-best.json; OUT = results/search unless
--out; the study lives in the storage (default build/search/<study>.db).
"""
import argparse
import datetime
import hashlib
import json
import math
import os
import selectors
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import evaluator  # noqa: E402
from evaluator import Evaluator, load_module, make_evaluator, module_task  # noqa: E402

BIN = os.path.join(ROOT, "build/release/targets/host-sim/iwpgpe-host-sim")
PARAMS = {"reaching": 55, "cart-pole": 75}
TASKS = ("reaching", "cart-pole")
OUT = os.path.join(HERE, "results", "search")
METHODS = ("iwpgpe", "pgpe-clipup", "reinforce", "cmaes")
# How the runs and trials are made (--via): "module" = in this process through
# the Python module iwpgpe (targets/python: the learner's ask/tell and host-sim's
# trials; REINFORCE, which the module does not have, still runs iwpgpe-host-sim);
# "subprocess" = iwpgpe-host-sim processes (any binary, e.g. an older frozen one).
# The two give the same curves, hence the same objective values.
VIA = "module"

# ---- the objective's budgets --------------------------------------------------
BUDGETS = {"reaching": (300, 600, 1200, 2400), "cart-pole": (100, 300, 600)}
STEPS = ({"reaching": 300, "cart-pole": 100}, {"reaching": 600, "cart-pole": 300},
         {"reaching": 1200, "cart-pole": 600}, {"reaching": 2400})
MAX_BUDGET = {t: max(b) for t, b in BUDGETS.items()}
OLD_BUDGET = {"reaching": 600, "cart-pole": 100}  # the paper's budgets, of the old score
BUDGET = OLD_BUDGET  # the old name (the old score's budgets), for older callers
CSV_RESOLUTION = 10  # at most this many learning trials between two rows of the curve
OBJECTIVE = ("longrun-1: mean over tasks of mean over budgets (reaching 300/600/1200/2400, cart-pole "
             "100/300/600) of mean over seeds of the mean-policy return in (0.9 B, B] / R*")
# Training seeds none of the earlier work tuned on: 1-10 were the last
# search's (its default reaches 0.85 of R* on reaching seeds 1-5, averaged
# over the four budgets, and 0.68 on seeds 201-205: it fits them), 21-40 its
# finalists' validation, 101-120 are held out.
REACH_SEEDS, CART_SEEDS = "41-45", "41-56"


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


def commit_stamp():
    """Short HEAD, "-dirty" if tracked files are modified (as compare.sh)."""
    try:
        c = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], check=True, capture_output=True,
                           text=True).stdout.strip()
        st = subprocess.run(["git", "-C", ROOT, "status", "--porcelain"], check=True, capture_output=True,
                            text=True).stdout
        return c + ("-dirty" if any(l and not l.startswith("??") for l in st.splitlines()) else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()[:16]


# ---- scoring -------------------------------------------------------------------

def value_at(trials, returns, budget):
    """The curve's value at a budget: mean of its points with trials in
    (0.9 B, B], or its last point <= B if there is none (nan if none at all)."""
    t = np.asarray(trials, dtype=float)
    y = np.asarray(returns, dtype=float)
    win = (t > 0.9 * budget) & (t <= budget)
    if win.any():
        return float(np.mean(y[win]))
    before = np.nonzero(t <= budget)[0]
    return float(y[before[-1]]) if len(before) else math.nan


def fraction_at(trials, returns, task, budget):
    """value_at as a fraction of R*; a non-finite value counts 0."""
    v = value_at(trials, returns, budget) / R_STAR[task]
    return v if math.isfinite(v) else 0.0


def budgets_through(task, step):
    """The task's budgets reached at pruning step `step` (all of them for None)."""
    if step is None:
        return list(BUDGETS[task])
    return [st[task] for st in STEPS[:step + 1] if task in st]


def seed_component(curve, task, step=None):
    """One run's share of the score: mean over the task's budgets (through
    `step`) of its fraction of R*."""
    return float(np.mean([fraction_at(curve[0], curve[1], task, b) for b in budgets_through(task, step)]))


def long_run_score(curves, step=None):
    """The objective (step None) or its value at pruning step `step`.
    curves: {task: [(trials, returns) per seed]}. Returns (score,
    {task: {budget: mean fraction over seeds}})."""
    parts, task_means = {}, []
    for task in TASKS:
        if not curves.get(task):
            continue
        per = {b: float(np.mean([fraction_at(t, r, task, b) for t, r in curves[task]]))
               for b in budgets_through(task, step)}
        parts[task] = per
        task_means.append(np.mean(list(per.values())))
    return float(np.mean(task_means)), parts


def run_score(trials, returns, task, budget=None):
    """The OLD score, kept for the record: 0.5 AUC + 0.5 final, as fractions
    of R*, of a mean-policy curve over `budget` (default the paper's, reaching
    600, cart-pole 100): returns[k] holds from trials[k] until trials[k+1] (the
    last to the budget); points beyond the budget are ignored."""
    budget = budget or OLD_BUDGET[task]
    t = np.asarray(trials, dtype=float)
    keep = t <= budget
    t = t[keep]
    y = np.asarray(returns, dtype=float)[keep] / R_STAR[task]
    y = np.where(np.isfinite(y), y, 0.0)
    ends = np.append(t[1:], budget)
    auc = float(np.sum(y * np.maximum(ends - t, 0.0)) / budget)
    tail = y[t >= 0.9 * budget]
    final = float(np.mean(tail)) if len(tail) else float(y[-1])
    return 0.5 * auc + 0.5 * final


def old_score(curves):
    return float(np.mean([run_score(t, r, task) for task in TASKS for t, r in curves.get(task, [])]))


# ==== SEARCH SPACES (one function per method; edit here) =========================
# Each host-sim space returns (flags, N): the iwpgpe-host-sim flags of one
# Optuna trial beyond --task/--seed/--updates, and the rollouts per update.
# cmaes returns (popsize, per-feature scales or None, uniform sigma0 or None).
# A parameter name must keep its kind (float / int / categorical) in every
# trial of a study; names differ where the meaning differs (natural vs ClipUp).

CLIPUP_STEP_AS_RATIO = True  # pgpelib's parametrisation: step size = ratio x max speed


def clipup_knobs(trial):
    """ClipUp's step (both PGPE families): step size (--learning-rate), max
    speed (θ per update), momentum, τ's rate and pgpelib's bounded relative τ
    change per update."""
    speed = trial.suggest_float("clipup_max_speed", 1e-3, 1.0, log=True)
    if CLIPUP_STEP_AS_RATIO:
        step = speed * trial.suggest_float("clipup_step_ratio", 0.05, 1.0, log=True)
    else:
        step = trial.suggest_float("clipup_step_size", 1e-3, 1.0, log=True)
    return ["--step-rule", "clipup", "--learning-rate", f"{step:.6g}", "--clipup-max-speed", f"{speed:.6g}",
            "--clipup-momentum", f"{trial.suggest_float('clipup_momentum', 0.5, 0.99):.6g}",
            "--stddev-learning-rate",
            f"{trial.suggest_float('clipup_stddev_learning_rate', 1e-3, 1.0, log=True):.6g}",
            "--max-stddev-change", f"{trial.suggest_float('max_stddev_change', 0.02, 0.5):.6g}"]


def initial_stddev_knobs(trial, uniform_lo):
    """τ₀: uniform (log uniform_lo .. 1 for ClipUp, 0.02 .. 2 before) or per feature group."""
    if trial.suggest_categorical("feature_stddev", [False, True]):
        flags = ["--feature-stddev"]
        for g in ("position", "velocity", "bias"):
            flags += [f"--initial-stddev-{g}", f"{trial.suggest_float('stddev_' + g, 0.003, 1.0, log=True):.6g}"]
        return flags
    lo, hi = uniform_lo
    return ["--uniform-stddev", "--initial-stddev", f"{trial.suggest_float('initial_stddev', lo, hi, log=True):.6g}"]


def min_stddev_knob(trial):
    """τ's floor (--min-stddev, units of θ) as a fraction of the smallest τ₀
    the τ₀ knobs give (uniform: initial_stddev; per feature group: ≈ 0.76 × the
    smallest group scale, the smallest entry --print-initial-stddev shows for
    either task), so the floor never lies above τ₀."""
    p = trial.params
    if p.get("feature_stddev"):
        ref = 0.76 * min(p["stddev_position"], p["stddev_velocity"], p["stddev_bias"])
    else:
        ref = p["initial_stddev"]
    frac = trial.suggest_float("min_stddev_fraction", 0.004, 0.3, log=True)
    return ["--min-stddev", f"{max(frac * ref, 1e-6):.6g}"]


def rank_knob(trial):
    return ["--rank-returns" if trial.suggest_categorical("rank_returns", [False, True]) else "--raw-returns"]


def space_iwpgpe(trial):
    """The library learner with reuse: the issue-17 space (natural step) plus
    the step rule natural | clipup, rank returns, the step-size path's input
    (fresh / step), shape-only τ gradient and the stall rule."""
    pairs = trial.suggest_categorical("symmetric", [False, True])
    n = 2 * trial.suggest_int("pairs_per_update", 1, 5) if pairs else trial.suggest_int("N", 2, 10)
    flags = ["--learner", "iwpgpe", "--N", str(n), "--symmetric" if pairs else "--no-symmetric"]
    flags += ["--Nprime", str(max(n, trial.suggest_int("Nprime", 5, 64)))]
    if trial.suggest_categorical("step_rule", ["natural", "clipup"]) == "clipup":
        flags += clipup_knobs(trial)
    else:
        flags += ["--step-rule", "natural"]
        flags += ["--learning-rate", f"{trial.suggest_float('learning_rate', 0.1, 3.0, log=True):.6g}"]
        flags += ["--stddev-learning-rate", f"{trial.suggest_float('stddev_learning_rate', 0.02, 1.0, log=True):.6g}"]
        flags += ["--max-log-stddev-step", f"{trial.suggest_float('max_log_stddev_step', 0.05, 0.3465):.6g}"]
        flags += ["--max-kl-step", f"{trial.suggest_float('max_kl_step', 0.1, 100.0, log=True):.6g}"]
        # K = 1: the recursive step was inert or worse in the last search
        # (results/search/auc-2026-12-17/ablation.md); one fewer dimension.
        flags += ["--inner-steps", "1"]
        flags += ["--ess-rate-exponent", f"{trial.suggest_float('ess_rate_exponent', 0.0, 1.0):.6g}"]
    flags += initial_stddev_knobs(trial, (0.02, 2.0))
    flags += min_stddev_knob(trial)
    flags += rank_knob(trial)
    if trial.suggest_categorical("stddev_path", [False, True]):
        flags += ["--stddev-path-gain", f"{trial.suggest_float('stddev_path_gain', 0.005, 0.5, log=True):.6g}",
                  "--stddev-path-rate", f"{trial.suggest_float('stddev_path_rate', 0.005, 1.0, log=True):.6g}",
                  "--stddev-path-" + trial.suggest_categorical("stddev_path_input", ["fresh", "step"])]
    else:
        flags += ["--stddev-path-gain", "0"]
    flags += ["--stddev-shape-only" if trial.suggest_categorical("stddev_shape_only", [False, True])
              else "--stddev-full-gradient"]
    if trial.suggest_categorical("stall", [False, True]):
        flags += ["--stall-updates", str(trial.suggest_int("stall_updates", 10, 400, log=True)),
                  "--stall-min-gain", f"{trial.suggest_float('stall_min_gain', 1e-4, 1e-1, log=True):.6g}",
                  "--restart-stddev", f"{trial.suggest_float('restart_stddev', 0.05, 1.0):.6g}"]
    else:
        flags += ["--stall-updates", "0"]
    return flags, n


def space_pgpe_clipup(trial):
    """On-policy PGPE with ClipUp (the pgpelib family): mirrored pairs only."""
    n = 2 * trial.suggest_int("pairs_per_update", 1, 16)
    flags = ["--learner", "pgpe", "--N", str(n), "--symmetric"]
    flags += clipup_knobs(trial)
    flags += initial_stddev_knobs(trial, (0.01, 1.0))
    flags += min_stddev_knob(trial)
    flags += rank_knob(trial)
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


def space_cmaes(trial):
    popsize = trial.suggest_int("popsize", 4, 40)
    if trial.suggest_categorical("feature_stddev", [False, True]):
        scales = {g: trial.suggest_float("stddev_" + g, 0.003, 1.0, log=True) for g in ("position", "velocity", "bias")}
        return popsize, scales, None
    return popsize, None, trial.suggest_float("sigma0", 0.02, 2.0, log=True)


HOST_SPACES = {"iwpgpe": space_iwpgpe, "pgpe-clipup": space_pgpe_clipup, "reinforce": space_reinforce}
cmaes_space = space_cmaes  # the old name
# ==== end of SEARCH SPACES ========================================================


class RunError(RuntimeError):
    pass


def _die_with_parent():
    """preexec_fn: SIGKILL the child if the worker dies (a held run would
    otherwise stay stopped forever)."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def eval_every(n):
    return max(1, CSV_RESOLUTION // n)


def host_sim_cmd(task, seed, flags, n, budget=None):
    budget = budget or MAX_BUDGET[task]
    return [BIN, "--task", task, "--seed", str(seed), "--updates", str(budget // n), "--eval-every",
            str(eval_every(n)), "--quiet", "--csv", "-"] + list(flags)


def parse_curve(text):
    """(trials, returns) of a host-sim CSV."""
    lines = text.strip().splitlines()
    head = lines[0].split(",")
    ti, ri = head.index("trials"), head.index("mean_policy_return")
    rows = [l.split(",") for l in lines[1:] if l]
    return [int(r[ti]) for r in rows], [float(r[ri]) for r in rows]


def host_sim_run(task, seed, flags, n, budget=None):
    """One whole run (no streaming): its mean-policy curve (trials, returns)."""
    cmd = host_sim_cmd(task, seed, flags, n, budget)
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RunError(f"{' '.join(cmd)}: {p.stderr.strip()}")
    return parse_curve(p.stdout)


# host-sim's CSV goes through std::cout, block-buffered on a pipe: a row would
# arrive up to ~4 kB (~20 rows) late, so a run would overshoot the step it is
# held at and a prune would come late. coreutils' stdbuf makes it line-buffered.
LINE_BUFFERED = ["stdbuf", "-oL"] if shutil.which("stdbuf") else []


class StreamRun:
    """One host-sim run whose CSV is read as it is written (line-buffered)."""

    def __init__(self, task, seed, flags, n):
        self.task, self.seed = task, seed
        self.cmd = host_sim_cmd(task, seed, flags, n)
        self.err = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(LINE_BUFFERED + self.cmd, stdout=subprocess.PIPE, stderr=self.err, stdin=subprocess.DEVNULL,
                                     preexec_fn=_die_with_parent)
        self.fd = self.proc.stdout.fileno()
        self.buf = b""
        self.cols = None
        self.trials, self.returns = [], []
        self.done = False
        self.held = False

    def feed(self, data):
        if not data:
            self.done = True
            rc = self.proc.wait()
            if rc != 0:
                self.err.seek(0)
                msg = self.err.read().decode(errors="replace").strip()
                raise RunError(f"{shlex.join(self.cmd)}: exit {rc}: {msg[-300:]}")
            return
        self.buf += data
        *lines, self.buf = self.buf.split(b"\n")
        for line in lines:
            parts = line.decode().split(",")
            if self.cols is None:
                self.cols = (parts.index("trials"), parts.index("mean_policy_return"))
                continue
            self.trials.append(int(parts[self.cols[0]]))
            self.returns.append(float(parts[self.cols[1]]))

    def passed(self, budget):
        return self.done or (bool(self.trials) and self.trials[-1] >= budget)

    def hold(self, on):
        if on != self.held and not self.done and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGSTOP if on else signal.SIGCONT)
        self.held = on

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        self.proc.stdout.close()
        self.err.close()


class Batch:
    """What HostSimBatch and ModuleBatch share: the runs' curves per task and
    reading every run to its end (each subclass defines runs and advance)."""

    def curves(self):
        out = {t: [] for t in TASKS}
        for r in self.runs:
            out[r.task].append((r.trials, r.returns))
        return out

    def finish(self):
        """Reads every run to its end."""
        self.advance({t: math.inf for t in TASKS})


class HostSimBatch(Batch):
    """Every seed run of one trial (both tasks), started at once."""

    def __init__(self, flags, n, seed_lists):
        self.runs = []
        try:
            for task in TASKS:
                for s in seed_lists[task]:
                    self.runs.append(StreamRun(task, s, flags, n))
        except BaseException:
            self.close()
            raise
        self.sel = selectors.DefaultSelector()
        for r in self.runs:
            self.sel.register(r.fd, selectors.EVENT_READ, r)

    def advance(self, step):
        """Reads until every run has passed the step's budget of its task;
        a run ahead of the others is held meanwhile."""
        def need(r):
            return r.task in step and not r.passed(step[r.task])
        while any(need(r) for r in self.runs):
            for r in self.runs:
                r.hold(not need(r) and not r.done)
            for key, _ in self.sel.select():
                r = key.data
                data = os.read(r.fd, 1 << 16)
                if not data:
                    self.sel.unregister(r.fd)
                r.feed(data)
        for r in self.runs:
            r.hold(False)

    def close(self):
        for r in self.runs:
            r.kill()
        if hasattr(self, "sel"):
            self.sel.close()


# ---- the same runs through the Python module ------------------------------------

def module_options(flags):
    """(preset, options) of iwpgpe.tasks.X().pgpe(...) for iwpgpe-host-sim's
    learner flags (Pgpe.options()' flag / flag_off columns; --learner and
    --preset as host-sim reads them). ValueError for a flag the module does
    not take (e.g. --learner reinforce)."""
    iw = load_module()
    by_flag = {}
    for row in iw.Pgpe.options():
        if row["flag"]:
            by_flag[row["flag"]] = (row, True)
        if row["flag_off"]:
            by_flag[row["flag_off"]] = (row, False)
    preset, learner_opts, opts = None, {}, {}
    args = []
    for f in flags:
        args += f.split("=", 1) if f.startswith("--") and "=" in f else [f]
    i = 0
    while i < len(args):
        f = args[i]
        row, on = by_flag.get(f, (None, None))
        if f in ("--learner", "--preset") or (row and row["kind"] != "BOOL"):
            if i + 1 >= len(args):
                raise ValueError(f"{f} needs a value")
            v = args[i + 1]
            i += 2
        else:
            v = None
            i += 1
        if f == "--learner":
            learner_opts = {"iwpgpe": {}, "pgpe": {"estimator": "pgpe"}, "iwpgpe-adaptive": {"window": "adaptive_ess"}}.get(v)
            if v == "iwpgpe-paper":
                preset, learner_opts = "paper", {}
            elif v == "pgpe-clipup":
                preset, learner_opts = "pgpe-clipup", {}
            elif learner_opts is None:
                raise ValueError(f"--learner {v}: the Python module has the PGPE learner only")
        elif f == "--preset":
            preset = v
        elif row is None:
            raise ValueError(f"{f}: not a learner option of the Python module")
        elif row["kind"] == "BOOL":
            opts[row["name"]] = on
        elif row["kind"] == "U32":
            opts[row["name"]] = int(v)
        elif row["kind"] == "REAL":
            opts[row["name"]] = float(v)
        else:
            opts[row["name"]] = v
    return preset, {**learner_opts, **opts}


def g8(x):
    """A double as host-sim's CSV writes it (precision 8) and read back."""
    return float(f"{x:.8g}")


class ModuleRun:
    """host_sim_cmd's run in this process: the task's learner (tasks.X().pgpe,
    configured as iwpgpe-host-sim configures it), per update ask, the N trials
    (evaluate_many), tell; the mean policy's trial and its row at row 0, every
    eval_every(N) updates and after the last; mean_policy_return rounded as the
    CSV prints it. (trials, returns) is host-sim's curve (python:search_via_module
    and python:host_sim_curve check it). A run whose trial fails (a rollout that
    does not complete: host-sim re-arms and retries it) is run again by
    iwpgpe-host-sim from the start, so its curve is still host-sim's."""

    def __init__(self, task, seed, flags, n, budget=None):
        self.task, self.seed, self.flags, self.n = task, seed, list(flags), n
        self.updates = (budget or MAX_BUDGET[task]) // n
        self.every = eval_every(n)
        preset, opts = module_options(flags)
        self.env = module_task(task)
        try:
            self.opt = self.env.pgpe(seed=seed, preset=preset, **opts)
        except (ValueError, TypeError) as e:  # host-sim exits 2 on the same refusal
            raise RunError(f"{task} seed {seed}: the module refused {shlex.join(flags)}: {e}") from e
        if self.opt.population != n:
            raise RunError(f"{task} seed {seed}: the module's N = {self.opt.population}, host-sim's {n}")
        self.k = self.t = 0
        self.done = False
        self.fallback = False
        self.trials, self.returns = [], []
        try:
            self._row()
        except RuntimeError:
            self._by_host_sim()

    def _row(self):
        self.trials.append(self.t)
        self.returns.append(g8(self.env.evaluate(self.opt.mean)[0]))

    def _by_host_sim(self):
        self.trials, self.returns = host_sim_run(self.task, self.seed, self.flags, self.n, self.updates * self.n)
        self.done = self.fallback = True

    def step(self):
        """One update and, when due, the mean policy's row."""
        try:
            thetas = self.opt.ask()
            self.opt.tell(self.env.evaluate_many(thetas)[:, 0])
            self.k += 1
            self.t += len(thetas)
            if self.k % self.every == 0 or self.k == self.updates:
                self._row()
        except RuntimeError:
            self._by_host_sim()
            return
        self.done = self.k >= self.updates

    def passed(self, budget):
        return self.done or (bool(self.trials) and self.trials[-1] >= budget)

    def advance(self, budget):
        while not self.passed(budget):
            self.step()


def module_run(task, seed, flags, n, budget=None):
    """host_sim_run through the module: the whole run's curve (trials, returns)."""
    r = ModuleRun(task, seed, flags, n, budget)
    r.advance(math.inf)
    return r.trials, r.returns


class ModuleBatch(Batch):
    """HostSimBatch's runs in this process, one after the other (each to the step's budget)."""

    def __init__(self, flags, n, seed_lists):
        self.runs = [ModuleRun(task, s, flags, n) for task in TASKS for s in seed_lists[task]]

    def advance(self, step):
        for r in self.runs:
            if r.task in step:
                r.advance(step[r.task])

    def close(self):
        pass


def host_batch(flags, n, seed_lists):
    """The runs of one configuration: ModuleBatch via the module unless the
    module cannot run the flags (REINFORCE), HostSimBatch otherwise."""
    if VIA == "module" and module_can_run(flags):
        return ModuleBatch(flags, n, seed_lists)
    return HostSimBatch(flags, n, seed_lists)


def module_can_run(flags):
    try:
        module_options(flags)
        return True
    except ValueError:
        return False


def whole_run(task, seed, flags, n, budget=None):
    """One whole run's curve, via the module when it can run the flags."""
    if VIA == "module" and module_can_run(flags):
        return module_run(task, seed, flags, n, budget)
    return host_sim_run(task, seed, flags, n, budget)


# ---- CMA-ES -------------------------------------------------------------------

def initial_stddev_vector(task, scales):
    """τ₀ per parameter as the library derives it (--print-initial-stddev;
    via the module: the task's initial_stddev(), the same numbers)."""
    if VIA == "module":
        return np.asarray(module_task(task).initial_stddev(
            scale_initial_stddev=True, **{f"initial_stddev_{g}": float(f"{v:.6g}") for g, v in scales.items()}))
    cmd = [BIN, "--task", task, "--feature-stddev", "--print-initial-stddev"]
    for g, v in scales.items():
        cmd += [f"--initial-stddev-{g}", f"{v:.6g}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return np.array([float(x) for x in out.split()])


class CmaesRun:
    """CMA-ES in coordinates x = θ / σ₀ (σ₀ per parameter, σ = 1 in x): the
    same initial exploration vector the PGPE learner gets; x0 = η0 = 0; full
    generations only (trials + popsize <= budget). The distribution mean is
    evaluated at the start, every `every` generations and after the last
    generation of the budget; (trials, returns) is that curve."""

    def __init__(self, ev, task, seed, popsize, sigma_vector, budget, every=1, record=None):
        from cmaes import CMA
        self.ev, self.task, self.sv, self.budget, self.every, self.record = ev, task, sigma_vector, budget, every, record
        P = PARAMS[task]
        self.opt = CMA(mean=np.zeros(P), sigma=1.0, seed=seed, population_size=popsize)
        self.lam = self.opt.population_size
        self.trials = self.g = 0
        self.curve_t, self.curve_r = [0], [ev(np.zeros(P))[0]]
        if record:
            record(0, 0, float("nan"), np.zeros(P), float(np.mean(sigma_vector)))

    def can(self, budget):
        return self.trials + self.lam <= min(budget, self.budget)

    def generation(self):
        xs = [self.opt.ask() for _ in range(self.lam)]
        thetas = [self.sv * x for x in xs]
        res = self.ev.many(thetas) if hasattr(self.ev, "many") else [self.ev(t) for t in thetas]
        rets = [r for r, _ in res]
        self.opt.tell([(x, -r) for x, r in zip(xs, rets)])
        self.trials += self.lam
        self.g += 1
        if self.g % self.every == 0 or not self.can(self.budget):
            mean = self.sv * self.opt._mean  # python3-cmaes 0.9 keeps the distribution mean here
            self.curve_t.append(self.trials)
            self.curve_r.append(self.ev(mean)[0])
            if self.record:
                tau = self.opt._sigma * float(np.mean(self.sv * np.sqrt(np.diag(self.opt._C))))
                self.record(self.g, self.trials, float(np.mean(rets)), mean, tau)

    def advance(self, budget):
        while self.can(budget):
            self.generation()


def cmaes_run(ev, task, seed, popsize, sigma_vector, budget, record=None):
    """One CMA-ES run to `budget`, the mean evaluated after every generation
    (cmaes_baseline.py). Returns the mean-policy curve (trials, returns);
    `record(g, trials, mean_new, mean_theta, sigma_theta_mean)` per generation
    if given."""
    run = CmaesRun(ev, task, seed, popsize, sigma_vector, budget, every=1, record=record)
    run.advance(budget)
    return run.curve_t, run.curve_r


class CmaesBatch:
    """Every seed of one CMA-ES trial, both tasks; one evaluator per task."""

    def __init__(self, popsize, vectors, seed_lists):
        self.evs = {}
        try:
            for t in TASKS:
                if seed_lists[t]:
                    self.evs[t] = make_evaluator(VIA, BIN, t)
            every = eval_every(popsize)
            self.runs = {t: [CmaesRun(self.evs[t], t, s, popsize, vectors[t], MAX_BUDGET[t], every)
                             for s in seed_lists[t]] for t in self.evs}
        except BaseException:
            self.close()
            raise

    def advance(self, step):
        for task, budget in step.items():
            runs = self.runs.get(task, [])
            while any(r.can(budget) for r in runs):  # round-robin: one generation of each seed at a time
                for r in runs:
                    if r.can(budget):
                        r.generation()

    def curves(self):
        return {t: [(r.curve_t, r.curve_r) for r in runs] for t, runs in self.runs.items()}

    def finish(self):
        self.advance(MAX_BUDGET)

    def close(self):
        for ev in self.evs.values():
            ev.close()


# ---- the objective --------------------------------------------------------------

def seed_lists_of(a):
    return {"reaching": seeds(a.reach_seeds), "cart-pole": seeds(a.cart_seeds)}


def set_via(via, binary=None):
    """--via: "module" loads the module now (a clear exit when it is not built);
    "auto" is resolved against the binary (evaluator.resolve_via)."""
    global VIA
    VIA = via = evaluator.resolve_via(via, binary or BIN)
    if via == "module":
        iw = load_module(binary)
        print(f"search: via the module {iw.__file__}", file=sys.stderr)


def module_hash():
    return sha256(load_module().__file__) if VIA == "module" else None


def make_objective(method, seed_lists, commit="unknown", bin_hash=None):
    import optuna

    def objective(trial):
        trial.set_user_attr("commit", commit)
        trial.set_user_attr("via", VIA if method != "reinforce" else "subprocess")
        if VIA == "module" and method != "reinforce":
            trial.set_user_attr("module_sha256", module_hash())
        if bin_hash:
            trial.set_user_attr("bin_sha256", bin_hash)
        cpu0 = os.times()
        try:
            if method == "cmaes":
                popsize, scales, sigma = space_cmaes(trial)
                vectors = {t: (initial_stddev_vector(t, scales) if scales else np.full(PARAMS[t], sigma))
                           for t in TASKS}
                trial.set_user_attr("flags", f"cmaes popsize {popsize} " + (
                    "feature stddev " + " ".join(f"{g} {v:.6g}" for g, v in scales.items()) if scales
                    else f"sigma0 {sigma:.6g}"))
                batch = CmaesBatch(popsize, vectors, seed_lists)
            else:
                flags, n = HOST_SPACES[method](trial)
                trial.set_user_attr("flags", " ".join(flags))
                batch = host_batch(flags, n, seed_lists)
        except (RunError, OSError, subprocess.CalledProcessError) as e:
            trial.set_user_attr("error", str(e)[-300:])
            return 0.0
        try:
            for s, step in enumerate(STEPS):
                batch.advance(step)
                value, parts = long_run_score(batch.curves(), s)
                trial.report(value, s)
                if s < len(STEPS) - 1 and trial.should_prune():
                    trial.set_user_attr("per_budget", parts)
                    raise optuna.TrialPruned()
            batch.finish()
            value, parts = long_run_score(batch.curves())
            trial.set_user_attr("per_budget", parts)
            trial.set_user_attr("old_score", round(old_score(batch.curves()), 5))
            return value
        except RunError as e:
            trial.set_user_attr("error", str(e)[-300:])
            return 0.0
        finally:
            batch.close()
            cpu1 = os.times()
            trial.set_user_attr("cpu_seconds", round(sum(cpu1[:4]) - sum(cpu0[:4]), 1))
    return objective


# ---- the study, its log, its workers -------------------------------------------

def enqueue(study, method, path):
    """The method's known starting points (results/search/starting-points.json:
    the library default before this search, the published recipes) as the
    study's first trials, in order; they count against its budget like any
    other trial, and every method gets its own."""
    with open(path) as f:
        points = json.load(f).get(method, [])
    for params in points:
        study.enqueue_trial(params)
    print(f"search: {method}: {len(points)} starting points enqueued from {path}", file=sys.stderr)


def log_path(a):
    return os.path.join(OUT, f"{a.study or a.method}.log")


def check_log(a):
    """Refuse to append to a log of another objective (the old AUC + final search)."""
    p = log_path(a)
    if os.path.exists(p) and os.path.getsize(p):
        with open(p) as f:
            first = json.loads(f.readline())
        if first.get("objective") != OBJECTIVE:
            sys.exit(f"search: {p} holds trials of another objective ({first.get('objective') or 'the old 0.5 AUC + 0.5 final'}): "
                     f"move it away (git mv it, e.g. to {os.path.basename(p)[:-4]}-auc.log) or give --study / --out")


def log_line(study, trial):
    os.makedirs(OUT, exist_ok=True)
    u = trial.user_attrs
    rec = {"number": trial.number, "state": trial.state.name, "value": trial.value, "objective": OBJECTIVE,
           "intermediate": {str(k): round(v, 5) for k, v in sorted(trial.intermediate_values.items())},
           "per_budget": u.get("per_budget"), "old_score": u.get("old_score"),
           "params": trial.params, "flags": u.get("flags"), "error": u.get("error"),
           "commit": u.get("commit"), "bin_sha256": u.get("bin_sha256"), "cpu_seconds": u.get("cpu_seconds"),
           "via": u.get("via"), "module_sha256": u.get("module_sha256"),
           "seconds": round((trial.datetime_complete - trial.datetime_start).total_seconds(), 1)
           if trial.datetime_complete else None, "host": socket.gethostname()}
    with open(os.path.join(OUT, f"{study.study_name}.log"), "a") as f:
        f.write(json.dumps(rec, sort_keys=True) + "\n")


def storage_for(a):
    import optuna
    url = a.storage or f"sqlite:///{os.path.join(ROOT, 'build', 'search', (a.study or a.method) + '.db')}"
    if url.startswith("sqlite:///"):
        os.makedirs(os.path.dirname(url[len("sqlite:///"):]), exist_ok=True)
        return optuna.storages.RDBStorage(url, engine_kwargs={"connect_args": {"timeout": 120}})
    return optuna.storages.RDBStorage(url)


def study_for(a, worker_seed):
    import optuna
    sampler = optuna.samplers.TPESampler(multivariate=True, group=True, constant_liar=True,
                                         n_startup_trials=a.startup, seed=worker_seed)
    pruner = optuna.pruners.MedianPruner(n_startup_trials=a.startup, n_warmup_steps=0)
    study = optuna.create_study(study_name=a.study or a.method, storage=storage_for(a), sampler=sampler,
                                pruner=pruner, direction="maximize", load_if_exists=True)
    have = study.user_attrs.get("objective")
    if have is None and not study.trials:
        study.set_user_attr("objective", OBJECTIVE)
        study.set_user_attr("method", a.method)
        study.set_user_attr("reach_seeds", a.reach_seeds)
        study.set_user_attr("cart_seeds", a.cart_seeds)
    elif have != OBJECTIVE:
        sys.exit(f"search: study {study.study_name} in {a.storage or 'build/search'} was made with another objective "
                 f"({have or 'the old 0.5 AUC + 0.5 final'}): give a new --study")
    elif (study.user_attrs.get("reach_seeds"), study.user_attrs.get("cart_seeds")) != (a.reach_seeds, a.cart_seeds):
        sys.exit(f"search: study {study.study_name} runs reaching seeds {study.user_attrs.get('reach_seeds')}, "
                 f"cart-pole seeds {study.user_attrs.get('cart_seeds')}, not {a.reach_seeds} / {a.cart_seeds}")
    return study


def private_binary(src, name):
    """A private copy of the binary: a rebuild of the release tree during a
    search (the linker replaces the file) cannot fail or change a trial."""
    private = os.path.join(ROOT, "build", "search", "bin", f"{name}-iwpgpe-host-sim")
    os.makedirs(os.path.dirname(private), exist_ok=True)
    shutil.copy2(src, private + ".tmp")
    os.replace(private + ".tmp", private)
    return private


def worker(a):
    import optuna
    global BIN
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    if a.cpu is not None:
        os.sched_setaffinity(0, {a.cpu})  # this worker and every run it starts share one core
    check_log(a)
    time.sleep(a.start_delay)
    study = study_for(a, a.sampler_seed)
    own = not a.private  # a worker started on its own: its own copy of the binary, removed at the end
    if own:
        BIN = private_binary(BIN, f"{a.study or a.method}-{socket.gethostname()}-{os.getpid()}")
    try:
        cb = optuna.study.MaxTrialsCallback(a.trials, states=(optuna.trial.TrialState.COMPLETE,
                                                              optuna.trial.TrialState.PRUNED))
        study.optimize(make_objective(a.method, seed_lists_of(a), a.commit or commit_stamp(), sha256(BIN)),
                       n_trials=a.trials, callbacks=[cb, log_line])
    finally:
        if own:
            os.remove(BIN)


def report(a):
    import optuna
    study = study_for(a, a.sampler_seed)
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    pruned = [t for t in study.trials if t.state == optuna.trial.TrialState.PRUNED]
    if not done:
        sys.exit(f"search: study {study.study_name}: no complete trial yet ({len(pruned)} pruned)")
    best = study.best_trial
    u = best.user_attrs
    info = {"method": a.method, "study": study.study_name, "objective": OBJECTIVE,
            "reach_seeds": a.reach_seeds, "cart_seeds": a.cart_seeds,
            "seeds": f"reaching {a.reach_seeds}, cart-pole {a.cart_seeds}",
            "trials_complete": len(done), "trials_pruned": len(pruned),
            "best_number": best.number, "best_value": best.value, "best_params": best.params,
            "best_flags": u.get("flags") if a.method != "cmaes" else None,
            "best_per_budget": u.get("per_budget"), "best_old_score": u.get("old_score"),
            "best_intermediate": {str(k): v for k, v in sorted(best.intermediate_values.items())},
            "commit": u.get("commit"), "bin_sha256": u.get("bin_sha256"),
            "worker_seconds": round(sum((t.datetime_complete - t.datetime_start).total_seconds()
                                        for t in done + pruned if t.datetime_complete), 1)}
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, f"{study.study_name}-best.json"), "w") as f:
        json.dump(info, f, indent=1, sort_keys=True)
        f.write("\n")
    print(json.dumps(info, indent=1, sort_keys=True))
    for t in sorted(done, key=lambda t: -t.value)[:a.top]:
        print(f"#{t.number} {t.value:.4f} {t.user_attrs.get('flags', t.params)}")


# ---- seed noise of one configuration --------------------------------------------

def noise(a):
    global BIN
    commit = commit_stamp()
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    BIN = private_binary(BIN, f"noise-{os.getpid()}")
    try:
        noise_runs(a, commit, date)
    finally:
        os.remove(BIN)


def noise_runs(a, commit, date):
    flags = [] if a.noise.strip() == "default" else shlex.split(a.noise)
    cfg = subprocess.run([BIN, "--print-config"] + flags, capture_output=True, text=True)
    if cfg.returncode != 0:
        sys.exit(f"search: --noise: iwpgpe-host-sim --print-config rejects '{a.noise}': {cfg.stderr.strip()}")
    n = int(dict(l.split(" ", 1) for l in cfg.stdout.splitlines())["samples_per_update"])
    seed_list = list(range(a.noise_first, a.noise_first + a.noise_seeds))
    jobs = [(t, s) for t in TASKS for s in seed_list]
    t0 = time.time()
    with ThreadPoolExecutor(max(1, a.workers)) as pool:
        curves = dict(zip(jobs, pool.map(lambda j: whole_run(j[0], j[1], flags, n), jobs)))
    secs = time.time() - t0
    rows, res = [], {}
    for task in TASKS:
        comp = np.array([seed_component(curves[(task, s)], task) for s in seed_list])
        per_b = {b: np.array([fraction_at(*curves[(task, s)], task, b) for s in seed_list]) for b in BUDGETS[task]}
        sd = float(np.std(comp, ddof=1)) if len(comp) > 1 else math.nan
        need = math.ceil((sd / 0.01) ** 2) if math.isfinite(sd) else None
        res[task] = {"mean": float(np.mean(comp)), "sd": sd, "n_for_se_0.01": need, "components": comp.tolist(),
                     "per_budget": {b: (float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else math.nan)
                                    for b, v in per_b.items()}}
        print(f"{task}: mean {res[task]['mean']:.4f}, sd {sd:.4f} over {len(comp)} seeds; "
              f"n for SE 0.01: {need}")
        rows.append(f"| {task} | {len(comp)} | {res[task]['mean']:.4f} | {sd:.4f} | {need} | "
                    + ", ".join(f"{b}: {m:.3f} ± {s:.3f}" for b, (m, s) in res[task]["per_budget"].items()) + " |")
    n_r, n_c = len(seeds(a.reach_seeds)), len(seeds(a.cart_seeds))
    se = 0.5 * math.sqrt(res["reaching"]["sd"] ** 2 / n_r + res["cart-pole"]["sd"] ** 2 / n_c)
    print(f"the objective's standard error with reaching seeds {a.reach_seeds} ({n_r}) and cart-pole seeds "
          f"{a.cart_seeds} ({n_c}): {se:.4f}")
    cmd = "/usr/bin/python3 targets/host-sim/search.py " + shlex.join(sys.argv[1:])
    md = ["# Seed noise of the search's objective", "",
          f"Measured at commit `{commit}` (the checkout; binary sha256 `{sha256(BIN)}`) on {date}, "
          f"{os.cpu_count()} cores, {secs:.0f} s, with", "", f"    {cmd}", "",
          f"Configuration: `{a.noise}` (N = {n}; `--eval-every {eval_every(n)}`), seeds {seed_list[0]}–{seed_list[-1]} of both "
          "tasks. Per-seed score component = mean over the task's budgets (reaching 300/600/1200/2400, cart-pole "
          "100/300/600 trials) of the mean-policy return in (0.9 B, B] as a fraction of R*; sd = seed-to-seed "
          "standard deviation (ddof 1); n = ⌈(sd / 0.01)²⌉ seeds for a standard error of 0.01 on the task's mean.",
          "", "| task | seeds | mean | sd | n for SE 0.01 | per budget: mean ± sd of the fraction |",
          "| --- | --- | --- | --- | --- | --- |"] + rows + [
          "", f"Standard error of the objective (0.5 × the two task means) with the search's seeds (reaching "
          f"{a.reach_seeds}: {n_r}, cart-pole {a.cart_seeds}: {n_c}): **{se:.4f}**.", "",
          "Per-seed components: " + "; ".join(f"{t}: " + ", ".join(f"{x:.3f}" for x in res[t]["components"])
                                             for t in TASKS) + "."]
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "noise.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print(f"search: wrote {os.path.join(OUT, 'noise.md')} ({secs:.0f} s)", file=sys.stderr)


# ---- the finalists on validation seeds ---------------------------------------------

VAL_REACH_SEEDS, VAL_CART_SEEDS = "61-70", "61-100"


def finalist_batch(method, trial):
    """The batch of runs that re-runs a finished trial's configuration."""
    if method == "cmaes":
        p = trial.params
        scales = ({g: float(p["stddev_" + g]) for g in ("position", "velocity", "bias")}
                  if p.get("feature_stddev") else None)
        vectors = {t: (initial_stddev_vector(t, scales) if scales else np.full(PARAMS[t], float(p["sigma0"])))
                   for t in TASKS}
        return lambda seed_lists: CmaesBatch(int(p["popsize"]), vectors, seed_lists)
    flags = shlex.split(trial.user_attrs["flags"])
    cfg = subprocess.run([BIN, "--print-config"] + flags, capture_output=True, text=True, check=True).stdout
    n = int(dict(l.split(" ", 1) for l in cfg.splitlines())["samples_per_update"])
    return lambda seed_lists: host_batch(flags, n, seed_lists)


def validate(a):
    """The study's --top complete trials re-run on validation seeds (reaching
    61-70, cart-pole 61-100 unless told: neither training nor held out); the
    one with the best validation score is the method's choice. Writes
    OUT/<study>-validation.md and OUT/<study>-chosen.json."""
    import optuna
    global BIN
    study = study_for(a, a.sampler_seed)
    done = sorted([t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE], key=lambda t: -t.value)
    top = done[:a.top]
    if not top:
        sys.exit(f"search: study {study.study_name}: no complete trial to validate")
    commit = a.commit or commit_stamp()  # --commit: the frozen binary's commit
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    BIN = private_binary(BIN, f"validate-{os.getpid()}")
    seed_lists = {"reaching": seeds(a.val_reach_seeds), "cart-pole": seeds(a.val_cart_seeds)}
    rows, results = [], []
    t0 = time.time()
    try:
        for t in top:
            batch = finalist_batch(a.method, t)(seed_lists)
            try:
                batch.finish()
                value, parts = long_run_score(batch.curves())
            finally:
                batch.close()
            results.append((value, t, parts))
            print(f"#{t.number}: training {t.value:.4f}, validation {value:.4f}", file=sys.stderr)
    finally:
        os.remove(BIN)
    secs = time.time() - t0
    best_value, best, best_parts = max(results, key=lambda r: r[0])
    for value, t, parts in results:
        per = "; ".join(f"{task} " + " / ".join(f"{parts[task][b]:.3f}" for b in BUDGETS[task]) for task in TASKS)
        rows.append(f"| {'**' if t is best else ''}#{t.number}{'**' if t is best else ''} | {t.value:.4f} | "
                    f"{value:.4f} | {per} | `{t.user_attrs.get('flags')}` |")
    cmd = "/usr/bin/python3 targets/host-sim/search.py " + shlex.join(sys.argv[1:])
    md = [f"# {study.study_name}: the search's {len(top)} best trials on validation seeds", "",
          f"Measured at commit `{commit}` on {date}, {os.cpu_count()} cores, {secs:.0f} s, with", "", f"    {cmd}", "",
          f"Training seeds reaching {study.user_attrs.get('reach_seeds')}, cart-pole "
          f"{study.user_attrs.get('cart_seeds')}; validation seeds reaching {a.val_reach_seeds}, cart-pole "
          f"{a.val_cart_seeds} (neither training nor the held-out 101-120). Score = the search's objective; "
          "per budget: the mean fraction of R* at reaching 300 / 600 / 1200 / 2400 and cart-pole 100 / 300 / 600 "
          f"trials. The choice (bold): #{best.number}, validation {best_value:.4f}.", "",
          "| trial | training | validation | per budget (validation) | configuration |", "| --- | --- | --- | --- | --- |"]
    md += rows
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, f"{study.study_name}-validation.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    info = {"method": a.method, "study": study.study_name, "chosen_number": best.number,
            "training_value": best.value, "validation_value": best_value, "validation_per_budget": best_parts,
            "val_reach_seeds": a.val_reach_seeds, "val_cart_seeds": a.val_cart_seeds,
            "best_params": best.params, "best_flags": best.user_attrs.get("flags") if a.method != "cmaes" else None,
            "commit": commit}
    with open(os.path.join(OUT, f"{study.study_name}-chosen.json"), "w") as f:
        json.dump(info, f, indent=1, sort_keys=True)
        f.write("\n")
    print("\n".join(md))


def main():
    global BIN, OUT
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--method", choices=METHODS)
    ap.add_argument("--trials", type=int, default=150, help="total Optuna trials of the study (all workers)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (--noise: concurrent runs)")
    ap.add_argument("--worker", action="store_true", help="run as one worker of an existing or new study")
    ap.add_argument("--storage", default=None, help="SQLAlchemy URL (default sqlite:///build/search/STUDY.db)")
    ap.add_argument("--reach-seeds", default=REACH_SEEDS, help=f"reaching training seeds ({REACH_SEEDS})")
    ap.add_argument("--cart-seeds", default=CART_SEEDS, help=f"cart-pole training seeds ({CART_SEEDS})")
    ap.add_argument("--seeds", default=None, help="the same training seeds for both tasks (overrides both)")
    ap.add_argument("--startup", type=int, default=20, help="random trials before TPE, and before pruning")
    ap.add_argument("--sampler-seed", type=int, default=17)
    ap.add_argument("--report", action="store_true", help="print and write the best trial")
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--bin", default=BIN)
    ap.add_argument("--via", choices=evaluator.VIAS, default="auto",
                    help="module: the runs and trials through the Python module iwpgpe of the build tree (REINFORCE "
                         "still runs the binary); subprocess: iwpgpe-host-sim processes (same values; any binary); "
                         "auto (default): module for a build tree's binary with the module beside it, else subprocess")
    ap.add_argument("--study", default=None, help="study name (default: the method)")
    ap.add_argument("--out", default=OUT, help="where the log, the best trial and noise.md go (default results/search)")
    ap.add_argument("--no-pin", action="store_true", help="local workers not pinned to one CPU each")
    ap.add_argument("--enqueue", default=None, metavar="FILE",
                    help="JSON {method: [params, ...]}: known starting points, the study's first trials "
                         "(counted in its budget; only into a study without trials)")
    ap.add_argument("--noise", default=None, metavar="CONFIG",
                    help="seed noise of one host-sim configuration (its flags, or 'default'); no search")
    ap.add_argument("--noise-seeds", type=int, default=40, help="--noise: seeds FIRST..FIRST+K-1 of both tasks (40)")
    ap.add_argument("--noise-first", type=int, default=1, help="--noise: the first seed (1)")
    ap.add_argument("--validate", action="store_true",
                    help="re-run the study's --top complete trials on the validation seeds; write the choice")
    ap.add_argument("--val-reach-seeds", default=VAL_REACH_SEEDS, help=f"--validate: reaching seeds ({VAL_REACH_SEEDS})")
    ap.add_argument("--val-cart-seeds", default=VAL_CART_SEEDS, help=f"--validate: cart-pole seeds ({VAL_CART_SEEDS})")
    ap.add_argument("--cpu", type=int, default=None, help=argparse.SUPPRESS)  # set by the local launcher
    # Local workers start 5 s apart: two that start at once can both take the
    # same enqueued trial from SQLite (optuna 3.1), and the second one fails.
    ap.add_argument("--start-delay", type=float, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--commit", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--private", action="store_true", help=argparse.SUPPRESS)  # --bin is already a private copy
    a = ap.parse_args()
    if a.seeds:
        a.reach_seeds = a.cart_seeds = a.seeds
    BIN = a.bin
    OUT = os.path.abspath(a.out)
    set_via(a.via, a.bin)
    if a.noise is not None:
        if a.noise_seeds < 1:
            ap.error("--noise-seeds must be >= 1")
        noise(a)
        return
    if not a.method:
        ap.error("--method is required (or --noise)")
    if a.report:
        report(a)
        return
    if a.validate:
        validate(a)
        return
    if a.worker:
        worker(a)
        return
    check_log(a)
    study = study_for(a, a.sampler_seed)  # create it once before the workers race for it
    if a.enqueue and not study.trials:
        enqueue(study, a.method, a.enqueue)
    commit = a.commit or commit_stamp()  # --commit: the frozen binary's, passed to every worker
    BIN = private_binary(BIN, a.study or a.method)
    cpus = sorted(os.sched_getaffinity(0))
    t0 = time.time()
    procs = [subprocess.Popen([sys.executable, __file__, "--worker", "--private", "--method", a.method,
                               "--trials", str(a.trials), "--reach-seeds", a.reach_seeds, "--cart-seeds", a.cart_seeds,
                               "--startup", str(a.startup), "--sampler-seed", str(a.sampler_seed * 10 + i),
                               "--bin", BIN, "--out", OUT, "--commit", commit, "--start-delay", str(5 * i),
                               "--via", VIA]
                              + ([] if a.no_pin else ["--cpu", str(cpus[i % len(cpus)])])
                              + (["--study", a.study] if a.study else [])
                              + (["--storage", a.storage] if a.storage else []))
             for i in range(a.workers)]
    rc = max(p.wait() for p in procs)
    print(f"search: {a.method}: {time.time() - t0:.0f} s with {a.workers} workers", file=sys.stderr)
    report(a)
    sys.exit(rc)


if __name__ == "__main__":
    main()
