# IW-PGPE through the module solves the 20-d sphere and the rotated
# ellipsoid (condition 1e3, a random rotation) to f(mean) < 1e-6 from θ = 0
# (optimum at 1), the paper preset with the natural step, N = 10
# (objectives.py), within the evaluation budgets below (measured, seeds 1-3:
# sphere 1,190 / 1,310 / 1,260, ellipsoid 88,340 / 82,660 / 104,860; the
# budgets leave ~1.4x). python3-cmaes on the same: test_side_by_side.py.
import pytest

from objectives import FUNCTIONS, TOLERANCE, pgpe_evaluations_to

BUDGET = {"sphere": 3000, "rotated_ellipsoid": 150000}


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_pgpe_solves_to_tolerance_within_budget(name, seed):
    used, value = pgpe_evaluations_to(FUNCTIONS[name], BUDGET[name], seed=seed)
    assert used is not None, f"{name}: f(mean) = {value:.3g} after {BUDGET[name]} evaluations (tolerance {TOLERANCE})"
    assert value < TOLERANCE
