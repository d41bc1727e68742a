# A learning run driven from Python (iwpgpe.Pgpe ask/tell, iwpgpe.tasks
# evaluate in iwpgpe-host-sim's trial order) is iwpgpe-host-sim's run with
# the same seed and options: every CSV column the learner and the trials
# write is the same text, and the final learner is the same bytes (its
# checkpoint equals host-sim's --checkpoint file's learner).
import csv
import math
import subprocess

import numpy as np
import pytest

import iwpgpe

# host-sim's --checkpoint file: the FileStore header (port/file_store.hpp), the run record's
# (iwpgpe/port/run_record.hpp: kRunRecordHeaderBytes), then the learner's checkpoint.
LEARNER_OFFSET = 16 + 60


def host_sim_flags(options):
    """The iwpgpe-host-sim flags of Pgpe(**options), through Pgpe.options()'s flag column."""
    rows = {o["name"]: o for o in iwpgpe.Pgpe.options()}
    flags = []
    for name, value in options.items():
        row = rows[name]
        if isinstance(value, bool):
            flags.append(row["flag"] if value else row["flag_off"])
        else:
            flags += [row["flag"], str(value)]
    return flags


def g8(x):
    """A double as host-sim's CSV writes it (std::ostream, precision 8)."""
    return f"{x:.8g}"


def python_run(task_cls, seed, updates, options):
    task = task_cls()
    opt = iwpgpe.Pgpe(task.dimension, seed=seed, **options)
    rows = []

    def row(k, trials, mean_new):
        ret, metric = task.evaluate(opt.mean)  # the mean policy's trial after update k
        r = opt.report or {}
        z = (lambda key: g8(r[key]) if k > 0 else "0")
        rows.append([str(k), str(trials), g8(mean_new), g8(ret),
                     z("effective_sample_size"), str(r["window"]) if k > 0 else "0",
                     r["status"] if k > 0 else "none", g8(metric), z("kl_divergence"),
                     z("renyi2_divergence"), z("step_shrink"), z("return_stddev"), z("step_z_norm"),
                     z("step_cosine"), str(r["inner_steps"]) if k > 0 else "0", z("final_ess"),
                     z("rate_factor"), z("path_length")])

    row(0, 0, math.nan)
    trials = 0
    for k in range(1, updates + 1):
        thetas = opt.ask()
        returns = task.evaluate_many(thetas)[:, 0]
        opt.tell(returns)
        trials += len(returns)
        total = 0.0
        for r in returns:  # host-sim's batch_return_sum, in trial order
            total += r
        row(k, trials, total / len(returns))
    return rows, opt


def host_sim_run(host_sim, tmp_path, task_name, seed, updates, options):
    curve = tmp_path / "curve.csv"
    checkpoint = tmp_path / "run.ckpt"
    subprocess.run([host_sim, "--task", task_name, "--seed", str(seed), "--updates", str(updates),
                    "--csv", str(curve), "--checkpoint", str(checkpoint), "--checkpoint-every", "update",
                    "--quiet"] + host_sim_flags(options), check=True, capture_output=True)
    with open(curve, newline="") as f:
        table = list(csv.reader(f))
    header, data = table[0], table[1:]
    cols = ["update", "trials", "mean_return_new", "mean_policy_return", "ess", "window", "update_status",
            header[9], "kl_divergence", "renyi2_divergence", "step_shrink", "return_spread", "step_z_norm",
            "step_cosine", "inner_steps", "final_ess", "rate_factor", "path_length"]
    idx = [header.index(c) for c in cols]
    norms = [(float(r[header.index("eta_norm")]), float(r[header.index("mean_tau")])) for r in data]
    return [[r[i] for i in idx] for r in data], norms, checkpoint.read_bytes()


CASES = [
    ("reaching", iwpgpe.tasks.Reaching, 3, 40, {}),
    ("cart-pole", iwpgpe.tasks.CartPole, 5, 25,
     {"samples_per_update": 4, "reuse_window": 20, "symmetric_sampling": False, "weighting": "truncated"}),
    ("reaching", iwpgpe.tasks.Reaching, 2, 25,
     {"step_rule": "clipup", "baseline": "mean", "learning_rate": 0.3, "samples_per_update": 6}),
]


@pytest.mark.parametrize("task_name,task_cls,seed,updates,options", CASES,
                         ids=[f"{c[0]}-seed{c[2]}-{len(c[4])}options" for c in CASES])
def test_python_run_is_host_sims_run_bit_for_bit(host_sim, tmp_path, task_name, task_cls, seed, updates, options):
    rows, opt = python_run(task_cls, seed, updates, options)
    hs_rows, hs_norms, record = host_sim_run(host_sim, tmp_path, task_name, seed, updates, options)
    assert len(rows) == len(hs_rows) == updates + 1
    for mine, theirs in zip(rows, hs_rows):
        assert mine == theirs
    # |eta| and mean tau: host-sim's Eigen sums, here numpy's (another order): to 8 digits.
    assert hs_norms[-1][0] == pytest.approx(float(np.linalg.norm(opt.mean)), rel=1e-7)
    assert hs_norms[-1][1] == pytest.approx(float(np.mean(opt.stddev)), rel=1e-7)
    # The learner itself, every byte: mean, stddev, ring, generator, counters.
    assert record[LEARNER_OFFSET:] == opt.save()
    loaded = iwpgpe.Pgpe.load(record)
    assert np.array_equal(loaded.mean, opt.mean) and np.array_equal(loaded.stddev, opt.stddev)
