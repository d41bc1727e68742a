# The ask/tell contract of iwpgpe.Pgpe: shapes, the errors (ValueError with
# the library's status name first), the options from the schema, the
# compiled-in dimensions, save/load.
import math

import numpy as np
import pytest

import iwpgpe


def sphere(theta):
    return -float(np.sum((theta - 1.0) ** 2))


def test_ask_gives_n_mirrored_rows_of_p():
    opt = iwpgpe.Pgpe(55, seed=1)
    x = opt.ask()
    assert x.shape == (2, 55) and x.dtype == np.float64
    assert np.array_equal(x[0] - opt.mean, -(x[1] - opt.mean))  # one mirrored pair around eta = 0
    opt6 = iwpgpe.Pgpe(7, seed=1, samples_per_update=6)
    assert opt6.ask().shape == (6, 7) and opt6.population == 6


def test_a_second_ask_before_tell_gives_the_same_batch():
    opt = iwpgpe.Pgpe(10, seed=4)
    assert np.array_equal(opt.ask(), opt.ask())


def test_tell_updates_the_mean_and_writes_the_report():
    opt = iwpgpe.Pgpe(10, seed=4)
    before = opt.mean
    x = opt.ask()
    opt.tell([sphere(t) for t in x])
    r = opt.report
    assert r["status"] == "ok" and r["window"] == 2 and r["generation"] == 1
    assert set(r) >= {"effective_sample_size", "kl_divergence", "step_norm", "baseline", "mean_return"}
    assert not np.array_equal(opt.mean, before)
    assert opt.stddev.shape == (10,) and opt.generation == 1


def test_report_is_none_before_the_first_tell():
    assert iwpgpe.Pgpe(3).report is None


@pytest.mark.parametrize("returns,status", [
    ([math.nan, 1.0], "non_finite_input"),
    ([1.0, math.inf], "non_finite_input"),
    ([1.0], "shape_mismatch"),
    ([1.0, 2.0, 3.0], "shape_mismatch"),
    ([[1.0, 2.0]], "shape_mismatch"),
])
def test_bad_returns_raise_the_status_and_change_nothing(returns, status):
    opt = iwpgpe.Pgpe(5, seed=2)
    x = opt.ask()
    saved = opt.save()
    with pytest.raises(ValueError, match=f"^{status}:"):
        opt.tell(returns)
    assert opt.save() == saved and opt.pending
    opt.tell([1.0, 2.0])  # the batch is still asked: finite returns go in
    assert opt.tells == 1 and x.shape == (2, 5)


def test_a_second_tell_and_a_tell_without_ask_raise_no_pending_rollout():
    opt = iwpgpe.Pgpe(5, seed=2)
    with pytest.raises(ValueError, match="^no_pending_rollout:"):
        opt.tell([1.0, 2.0])
    opt.ask()
    opt.tell([1.0, 2.0])
    with pytest.raises(ValueError, match="^no_pending_rollout:"):
        opt.tell([1.0, 2.0])


def test_every_compiled_dimension_asks_its_shape():
    assert iwpgpe.DIMENSIONS == list(range(1, 65)) + [75]
    for p in iwpgpe.DIMENSIONS:
        opt = iwpgpe.Pgpe(p, seed=p)
        x = opt.ask()
        assert x.shape == (2, p)
        opt.tell([sphere(t) for t in x])
        assert opt.mean.shape == (p,) and opt.dimension == p


@pytest.mark.parametrize("p,nearest", [(0, "1"), (65, "64 or 75"), (70, "64 or 75"), (76, "75"), (1000, "75")])
def test_another_dimension_names_the_nearest_compiled_ones(p, nearest):
    with pytest.raises(ValueError, match=f"^unsupported: .*the nearest: {nearest};"):
        iwpgpe.Pgpe(p)


def test_options_are_the_schema_rows_with_defaults_ranges_and_help():
    rows = iwpgpe.Pgpe.options()
    names = [r["name"] for r in rows]
    assert names[:3] == ["estimator", "weighting", "baseline"]
    assert {"samples_per_update", "reuse_window", "learning_rate", "max_stddev", "learn_stddev"} <= set(names)
    by = {r["name"]: r for r in rows}
    assert by["samples_per_update"]["default"] == 2 and by["samples_per_update"]["range"] == "1 .. 64"
    assert by["samples_per_update"]["flag"] == "--N"
    assert by["learning_rate"]["range"] == "(0, inf)" and by["learning_rate"]["kind"] == "REAL"
    assert by["step_rule"]["default"] == "natural" and by["step_rule"]["choices"] == "fixed|normalized|natural|clipup"
    assert by["symmetric_sampling"]["flag_off"] == "--no-symmetric"
    assert all(r["help"] for r in rows)
    cfg = iwpgpe.Pgpe(4).config
    assert all(cfg[r["name"]] == r["default"] for r in rows)
    text = iwpgpe.Pgpe.help()
    assert all(f"  {n}=" in text for n in names)


def test_options_set_their_fields():
    opt = iwpgpe.Pgpe(4, samples_per_update=6, reuse_window=30, step_rule="clipup", learn_stddev=False,
                      learning_rate=0.25, weighting="truncated")
    c = opt.config
    assert (c["samples_per_update"], c["reuse_window"], c["step_rule"], c["learn_stddev"], c["learning_rate"],
            c["weighting"]) == (6, 30, "clipup", False, 0.25, "truncated")
    assert iwpgpe.Pgpe(4, preset="paper").config["step_rule"] == "fixed"
    assert iwpgpe.Pgpe(4, preset="pgpe-clipup").config["estimator"] == "pgpe"


@pytest.mark.parametrize("options,error,match", [
    ({"learning_rate": -1.0}, ValueError, r"learning_rate=-1.0 is out of range \(0, inf\)"),
    ({"samples_per_update": 65}, ValueError, r"out of range 1 \.\. 64"),
    ({"samples_per_update": 2.0}, TypeError, "takes an integer"),
    ({"symmetric_sampling": 1}, TypeError, "True or False"),
    ({"step_rule": "steepest"}, ValueError, "expected one of fixed|normalized|natural|clipup"),
    ({"learning_rte": 0.1}, TypeError, "unknown option 'learning_rte'"),
    ({"samples_per_update": 8, "reuse_window": 4}, ValueError, "^invalid_config: reuse_window 4 is below"),
    ({"samples_per_update": 3}, ValueError, "^invalid_config: symmetric_sampling needs an even"),
    ({"initial_stddev": 20.0}, ValueError, "^invalid_config: need min_stddev <= initial_stddev"),
])
def test_bad_options_are_refused_by_name(options, error, match):
    with pytest.raises(error, match=match):
        iwpgpe.Pgpe(4, **options)


def test_save_and_load_continue_bit_for_bit():
    a = iwpgpe.Pgpe(20, seed=9)
    for _ in range(5):
        a.tell([sphere(t) for t in a.ask()])
    blob = a.save()
    assert isinstance(blob, bytes) and blob[:4] == b"IWPC"
    b = iwpgpe.Pgpe.load(blob)
    assert b.save() == blob and b.dimension == 20
    for _ in range(5):
        xa, xb = a.ask(), b.ask()
        assert np.array_equal(xa, xb)
        a.tell([sphere(t) for t in xa])
        b.tell([sphere(t) for t in xb])
    assert a.save() == b.save()


def test_an_asked_batch_is_not_saved_and_is_asked_again_after_load():
    a = iwpgpe.Pgpe(6, seed=3)
    x = a.ask()
    b = iwpgpe.Pgpe.load(a.save())
    assert not b.pending and np.array_equal(b.ask(), x)


@pytest.mark.parametrize("mutate,status", [
    (lambda b: b[:10], "truncated"),
    (lambda b: b[:-1] + bytes([b[-1] ^ 1]), "corrupt_data"),
    (lambda b: b"XXXX" + b[4:], "corrupt_data"),
    (lambda b: b[:4] + bytes([b[4] + 1]) + b[5:], "version_mismatch"),
])
def test_a_bad_checkpoint_raises_the_librarys_status(mutate, status):
    blob = iwpgpe.Pgpe(8, seed=1).save()
    with pytest.raises(ValueError, match=f"^{status}:"):
        iwpgpe.Pgpe.load(mutate(blob))


def test_a_checkpoint_of_an_uncompiled_dimension_is_refused():
    blob = bytearray(iwpgpe.Pgpe(8, seed=1).save())
    blob[8:10] = (70).to_bytes(2, "little")
    with pytest.raises(ValueError, match="^unsupported: no learner of dimension 70"):
        iwpgpe.Pgpe.load(bytes(blob))


def test_tasks_evaluate_checks_theta():
    task = iwpgpe.tasks.Reaching()
    assert task.dimension == 55 and iwpgpe.tasks.CartPole.dimension == 75
    with pytest.raises(ValueError, match="^shape_mismatch:"):
        task.evaluate(np.zeros(54))
    with pytest.raises(ValueError, match="^non_finite_input:"):
        task.evaluate(np.full(55, np.nan))
    with pytest.raises(ValueError, match="^shape_mismatch:"):
        task.evaluate_many(np.zeros((3, 75)))
    r, m = task.evaluate(np.zeros(55))
    assert math.isfinite(r) and 0 < m < 2


def test_evaluate_many_is_evaluate_in_row_order_on_any_number_of_threads():
    x = np.random.default_rng(1).normal(0.0, 0.3, (7, 75))
    task = iwpgpe.tasks.CartPole()
    one = np.array([task.evaluate(t) for t in x])
    assert task.attempts == 7
    for threads in (1, 2, 3):
        task.attempts = 0
        assert np.array_equal(task.evaluate_many(x, threads=threads), one)


def test_a_task_object_refuses_a_second_thread_while_it_runs_trials():
    import threading
    task = iwpgpe.tasks.Reaching()
    x = np.zeros((150, 55))
    errors = []

    def run():
        try:
            task.evaluate_many(x)
        except RuntimeError as e:
            errors.append(str(e))

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == ["this task object is running trials for another thread: give each thread its own"]
    assert task.attempts == 150
