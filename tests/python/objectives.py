# The test functions of the solve and side-by-side tests (maximised: the
# returns are −f): the 20-d sphere and the rotated ellipsoid, optimum at 1.
import numpy as np

DIM = 20
TOLERANCE = 1e-6  # solved: f(mean) = |x − x*|²-like value below this


def _rotation(n, seed=0):
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(n, n)))
    return q * np.sign(np.diag(r))


ROTATION = _rotation(DIM)
CONDITION = 1e3
AXES = CONDITION ** (np.arange(DIM) / (DIM - 1))  # axis weights 1 .. 1e3
OPTIMUM = np.ones(DIM)


def sphere(x):
    d = np.asarray(x) - OPTIMUM
    return float(d @ d)


def rotated_ellipsoid(x):
    y = ROTATION @ (np.asarray(x) - OPTIMUM)
    return float(np.sum(AXES * y * y))


FUNCTIONS = {"sphere": sphere, "rotated_ellipsoid": rotated_ellipsoid}

# IW-PGPE's setting for these functions (not the reaching default, whose
# stall rule restarts exploration and keeps the mean from settling to 1e-6):
# the paper's preset (PgpeConfig::paper(): plain weights, N' = 10, one step
# per update, no stall rule) with the default's natural step and rate, in
# batches of N = 10 mirrored pairs' halves.
PGPE_OPTIONS = {"preset": "paper", "step_rule": "natural", "learning_rate": 0.461575, "samples_per_update": 10,
                "reuse_window": 10, "symmetric_sampling": True}


def pgpe_evaluations_to(f, budget, seed=1, tol=TOLERANCE, **options):
    """Evaluations (tell()ed returns) until f(mean) < tol, or None within budget."""
    import iwpgpe
    opt = iwpgpe.Pgpe(DIM, seed=seed, **{**PGPE_OPTIONS, **options})
    used = 0
    while used < budget:
        x = opt.ask()
        opt.tell([-f(t) for t in x])
        used += len(x)
        if f(opt.mean) < tol:
            return used, f(opt.mean)
    return None, f(opt.mean)


def cma_evaluations_to(f, budget, seed=1, tol=TOLERANCE, sigma=0.5, dim=DIM):
    """python3-cmaes from the same start (0) on the same f: evaluations until f(mean) < tol."""
    from cmaes import CMA
    opt = CMA(mean=np.zeros(dim), sigma=sigma, seed=seed)
    used = 0
    while used < budget:
        batch = []
        for _ in range(opt.population_size):
            x = opt.ask()
            batch.append((x, f(x)))
        used += len(batch)
        opt.tell(batch)
        if f(opt._mean) < tol:  # python3-cmaes 0.9 has no public mean
            return used, f(opt._mean)
    return None, f(opt._mean)
