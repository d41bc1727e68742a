"""The trials of θ for reference_search.py, cmaes_baseline.py and search.py
(Debian's /usr/bin/python3), two ways that give the same numbers:

  via "module" (ModuleEvaluator): the Python module iwpgpe of the build tree
      (targets/python; iwpgpe.tasks.X().evaluate_many, host-sim's trials
      in-process), each return and metric rounded to 10 significant digits,
      the text `iwpgpe-host-sim --evaluate` prints, so every recorded result
      is the subprocess path's;
  via "subprocess" (Evaluator): one long-lived `iwpgpe-host-sim --evaluate`
      process: write one θ per line, read back "return metric" (any binary,
      e.g. an older frozen one, build/compare-bin).

`ev(theta)` evaluates one θ; `ev.many(thetas)` a whole batch (a CMA-ES
generation; the subprocess path writes it all before reading its answers,
so the pipe is never idle). `make_evaluator(via, binary, task)` picks one.

The module is found (load_module) in IWPGPE_PYTHON_DIR if set, else next to
the binary (<build>/targets/python beside <build>/targets/host-sim), else
build/release/targets/python of this checkout, else on PYTHONPATH; not
built: the scripts stop saying how to build it (or to give --via subprocess).
--via auto (the scripts' default): "module" when the binary is a build
tree's (<build>/targets/host-sim/iwpgpe-host-sim with <build>/targets/python
holding the module beside it) or IWPGPE_PYTHON_DIR is set, else
"subprocess": a frozen or older binary (build/compare-bin, build/search/
frozen/...) keeps its own trials instead of this checkout's module's."""
import glob
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
VIAS = ("auto", "module", "subprocess")
_MODULE = None


def module_dirs(binary=None):
    """Where load_module looks, in order."""
    out = []
    if os.environ.get("IWPGPE_PYTHON_DIR"):
        out.append(os.environ["IWPGPE_PYTHON_DIR"])
    if binary:
        out.append(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(binary))), "python"))
    out.append(os.path.join(ROOT, "build", "release", "targets", "python"))
    return out


def module_beside(binary):
    """<build>/targets/python of a build tree's binary if the module is there, else None."""
    d = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(binary))), "python")
    return d if glob.glob(os.path.join(d, "iwpgpe.cpython-*.so")) else None


def resolve_via(via, binary):
    """--via auto → "module" or "subprocess" (the module docstring's rule)."""
    if via != "auto":
        return via
    if os.environ.get("IWPGPE_PYTHON_DIR") or module_beside(binary):
        return "module"
    print(f"{os.path.basename(sys.argv[0])}: --via auto: no Python module beside {binary}: its "
          "iwpgpe-host-sim subprocesses run the trials", file=sys.stderr)
    return "subprocess"


def load_module(binary=None):
    """The module iwpgpe (imported once per process); exits with how to
    build it when it is not found."""
    global _MODULE
    if _MODULE is not None:
        return _MODULE
    for d in module_dirs(binary):
        if glob.glob(os.path.join(d, "iwpgpe.cpython-*.so")):
            sys.path.insert(0, d)
            break
    try:
        import iwpgpe
        import iwpgpe.tasks  # noqa: F401
    except ImportError as e:
        sys.exit(f"the Python module iwpgpe is not built (looked in {', '.join(module_dirs(binary))} and on "
                 f"PYTHONPATH: {e}): `cmake --build --preset release --target iwpgpe_python`, or set "
                 "IWPGPE_PYTHON_DIR, or give --via subprocess")
    _MODULE = iwpgpe
    return iwpgpe


def module_task(task, binary=None):
    """A new iwpgpe.tasks object of the task (host-sim's --task name)."""
    iw = load_module(binary)
    return {"reaching": iw.tasks.Reaching, "cart-pole": iw.tasks.CartPole}[task]()


def g10(x):
    """A double as `iwpgpe-host-sim --evaluate` prints it (precision 10) and read back."""
    return float(f"{x:.10g}")


class ModuleEvaluator:
    """host-sim's --evaluate trials in-process, through the module."""

    def __init__(self, task, binary=None):
        self.task = task
        self.trials = 0
        self.env = module_task(task, binary)

    def __call__(self, theta):
        """Returns (return, metric) of one deterministic trial of θ."""
        return self.many([theta])[0]

    def many(self, thetas):
        """[(return, metric)] of a batch of θ, in order."""
        rows = np.array([np.asarray(t, dtype=float) for t in thetas], dtype=float)
        if len(rows) == 0:
            return []
        res = self.env.evaluate_many(rows.reshape(len(rows), self.env.dimension))
        self.trials += len(rows)
        return [(g10(r), g10(m)) for r, m in res]

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Evaluator:
    """One long-lived `iwpgpe-host-sim --evaluate` process."""

    def __init__(self, binary, task):
        self.task = task
        self.trials = 0
        self.proc = subprocess.Popen(
            [binary, "--task", task, "--evaluate"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)

    def __call__(self, theta):
        """Returns (return, metric) of one deterministic trial of θ."""
        return self.many([theta])[0]

    def many(self, thetas):
        """[(return, metric)] of a batch of θ, in order. The answers are a few
        bytes each, so the evaluator never blocks on its output while the
        batch is written."""
        thetas = list(thetas)
        for theta in thetas:
            self.proc.stdin.write(" ".join(repr(float(v)) for v in theta) + "\n")
        self.proc.stdin.flush()
        out = []
        for _ in thetas:
            line = self.proc.stdout.readline()
            if not line:
                rc = self.proc.wait()
                raise RuntimeError(f"iwpgpe-host-sim --evaluate exited ({rc}) on trial {self.trials + 1}")
            self.trials += 1
            r, m = line.split()
            out.append((float(r), float(m)))
        return out

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def make_evaluator(via, binary, task):
    """ModuleEvaluator (via "module") or Evaluator (via "subprocess"; "auto": resolve_via)."""
    via = resolve_via(via, binary)
    if via == "module":
        return ModuleEvaluator(task, binary)
    if via == "subprocess":
        return Evaluator(binary, task)
    raise ValueError(f"via {via!r}: expected one of {VIAS}")
