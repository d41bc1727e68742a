# IW-PGPE (this module) and CMA-ES (python3-cmaes) side by side in one run,
# on the same functions from the same start and on the reaching task
# through the same trials: the evaluations each needs to a threshold. The
# figures go to the README (and to side_by_side.txt in IWPGPE_PY_OUTDIR,
# which ctest sets to build/release/tests/python, else the test's temporary
# directory); they are asserted only to exist, not as a race.
#   functions: f(mean) < 1e-6, budget 200,000 evaluations
#   reaching:  the mean policy's return >= 80 % of R* (results/
#              reference_returns.csv), budget 3,000 learning trials; the
#              mean's own trial after each update/generation is not counted
#              (host-sim's "trials" column counts learning trials only).
import os

import numpy as np

import iwpgpe
from objectives import FUNCTIONS, cma_evaluations_to, pgpe_evaluations_to

REACH_FRACTION = 0.8
REACH_BUDGET = 3000


def pgpe_reaching(seed):
    task = iwpgpe.tasks.Reaching()
    opt = iwpgpe.Pgpe(task.dimension, seed=seed)  # the library default, host-sim's
    used = 0
    while used < REACH_BUDGET:
        x = opt.ask()
        opt.tell(task.evaluate_many(x)[:, 0])
        used += len(x)
        if task.evaluate(opt.mean)[0] >= REACH_FRACTION * task.reference_return:
            return used
    return None


def cma_reaching(seed):
    from cmaes import CMA
    task = iwpgpe.tasks.Reaching()
    # sigma: the library default's tau0 (initial_stddev), the same exploration to start
    sigma = iwpgpe.Pgpe.options()[[o["name"] for o in iwpgpe.Pgpe.options()].index("initial_stddev")]["default"]
    opt = CMA(mean=np.zeros(task.dimension), sigma=sigma, seed=seed)
    used = 0
    while used < REACH_BUDGET:
        x = np.array([opt.ask() for _ in range(opt.population_size)])
        r = task.evaluate_many(x)[:, 0]
        opt.tell([(xi, -ri) for xi, ri in zip(x, r)])
        used += len(x)
        if task.evaluate(opt._mean)[0] >= REACH_FRACTION * task.reference_return:
            return used
    return None


def test_side_by_side_with_cmaes(capsys, tmp_path):
    rows = []
    for name, f in sorted(FUNCTIONS.items()):
        for seed in (1, 2, 3):
            rows.append((name, seed, pgpe_evaluations_to(f, 200000, seed=seed)[0],
                         cma_evaluations_to(f, 200000, seed=seed)[0]))
    for seed in (1, 2, 3):
        rows.append(("reaching (80 % R*)", seed, pgpe_reaching(seed), cma_reaching(seed)))
    lines = ["task seed iwpgpe cmaes"] + [f"{t} {s} {a} {b}" for t, s, a, b in rows]
    with open(os.path.join(os.environ.get("IWPGPE_PY_OUTDIR", tmp_path), "side_by_side.txt"), "w") as out:
        out.write("\n".join(lines) + "\n")
    with capsys.disabled():
        print("\n" + "\n".join(lines))
    # Both ran (a None is "not within the budget"); the sphere, which both solve, for each.
    assert all(a is not None and b is not None for t, _, a, b in rows if t == "sphere")
