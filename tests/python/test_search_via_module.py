# targets/host-sim/search.py and cmaes_baseline.py through the module
# (--via module, the default) give what they give through iwpgpe-host-sim
# subprocesses (--via subprocess): the same objective value and per-budget
# fractions of a search trial (one Optuna trial's objective, the real
# make_objective, on a FixedTrial), the same curves, and the same baseline
# CSVs (every column but elapsed_s).
import csv
import json
import math
import os
import subprocess
import sys

import pytest

HOST_SIM_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "targets", "host-sim"))
sys.path.insert(0, HOST_SIM_DIR)
import search  # noqa: E402

# The search's own starting points (results/search/starting-points.json):
# iwpgpe's second (natural step, ranks, the step path) with tau0 per feature
# group instead of uniform; pgpe-clipup's (ClipUp, uniform tau0); cmaes with
# per-group sigma0.
with open(os.path.join(HOST_SIM_DIR, "results", "search", "starting-points.json")) as _f:
    _POINTS = json.load(_f)
IWPGPE_PARAMS = dict(_POINTS["iwpgpe"][1], feature_stddev=True, stddev_position=0.08, stddev_velocity=0.2,
                     stddev_bias=0.15)
CLIPUP_PARAMS = dict(_POINTS["pgpe-clipup"][0])
CMAES_PARAMS = {"popsize": 12, "feature_stddev": True, "stddev_position": 0.1, "stddev_velocity": 0.3,
                "stddev_bias": 0.2}


@pytest.fixture(autouse=True)
def _binary(host_sim):
    search.BIN = host_sim
    yield
    search.set_via("module")


def trial_both_ways(method, params, seed_lists):
    from optuna.trial import FixedTrial
    out = {}
    for via in ("subprocess", "module"):
        search.set_via(via, search.BIN)
        trial = FixedTrial(dict(params))
        value = search.make_objective(method, seed_lists)(trial)
        assert "error" not in trial.user_attrs, trial.user_attrs["error"]
        assert trial.user_attrs["via"] == via
        out[via] = (value, trial.user_attrs["per_budget"], trial.user_attrs.get("old_score"),
                    trial.user_attrs["flags"])
    return out


@pytest.mark.parametrize("method,params", [("iwpgpe", IWPGPE_PARAMS), ("pgpe-clipup", CLIPUP_PARAMS)])
def test_a_search_trial_through_the_module_scores_as_through_host_sim(method, params):
    got = trial_both_ways(method, params, {"reaching": [41], "cart-pole": [42]})
    assert got["module"] == got["subprocess"]
    assert 0 < got["module"][0] < 1.5


def test_a_cmaes_search_trial_through_the_module_scores_as_through_host_sim():
    got = trial_both_ways("cmaes", CMAES_PARAMS, {"reaching": [], "cart-pole": [43]})
    assert got["module"] == got["subprocess"]


def test_module_runs_are_host_sims_curves_and_reinforce_stays_on_the_binary(host_sim):
    search.set_via("module", host_sim)
    flags = ["--learner", "pgpe-clipup", "--N", "4", "--initial-stddev", "0.3"]
    assert search.module_run("cart-pole", 7, flags, 4, 120) == search.host_sim_run("cart-pole", 7, flags, 4, 120)
    assert not search.module_can_run(["--learner", "reinforce", "--N", "4"])
    assert isinstance(search.host_batch(["--learner", "reinforce", "--N", "4"], 4, {"reaching": [], "cart-pole": []}),
                      search.HostSimBatch)


@pytest.mark.parametrize("sigma", [[], ["--feature-stddev", "--stddev-position", "0.05"]], ids=["library-default", "feature"])
def test_the_cmaes_baseline_writes_the_same_csvs_both_ways(host_sim, tmp_path, sigma):
    tables = {}
    for via in ("subprocess", "module"):
        out = tmp_path / via
        subprocess.run([sys.executable, os.path.join(HOST_SIM_DIR, "cmaes_baseline.py"), "--bin", host_sim,
                        "--task", "reaching", "--seeds", "3", "--trials", "120", "--outdir", str(out), "--via", via]
                       + sigma, check=True, capture_output=True, text=True)
        (f,) = os.listdir(out)
        with open(out / f, newline="") as fh:
            rows = list(csv.reader(fh))
        assert rows[0][-1] == "elapsed_s" and len(rows) > 5
        tables[via] = (f, [r[:-1] for r in rows])
    assert tables["module"] == tables["subprocess"]
    assert math.isfinite(float(tables["module"][1][-1][3]))


def test_via_auto_takes_the_module_beside_a_build_trees_binary_and_the_binary_elsewhere(host_sim, tmp_path, monkeypatch):
    import evaluator
    monkeypatch.delenv("IWPGPE_PYTHON_DIR", raising=False)
    assert evaluator.resolve_via("auto", host_sim) == "module"
    frozen = tmp_path / "frozen" / "iwpgpe-host-sim"  # a frozen copy: no module beside it
    frozen.parent.mkdir()
    frozen.write_bytes(open(host_sim, "rb").read())
    assert evaluator.resolve_via("auto", str(frozen)) == "subprocess"
    assert evaluator.resolve_via("module", str(frozen)) == "module"
