"""One long-lived `iwpgpe-host-sim --evaluate` process: write one θ per
line, read back "return metric". Shared by reference_search.py,
cmaes_baseline.py and search.py (Debian's /usr/bin/python3, standard library
only). `ev(theta)` evaluates one θ; `ev.many(thetas)` writes a whole batch
(a CMA-ES generation) before reading its answers, so the pipe is never idle."""
import subprocess


class Evaluator:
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
