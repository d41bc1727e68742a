# A learner saved in Python resumes in C++ and back: iwpgpe-py-checkpoint-peer
# is the library's PgpeLearner<double, 55, 64, 16> with no module in between
# (draw, record_return, update on the sphere f(θ) = −|θ − 1|²); the same
# rounds in Python after either hand-over give the same bytes.
import subprocess

import numpy as np

import iwpgpe


def sphere(theta):
    """-sum (theta_i - 1)^2 in index order, as the peer sums it."""
    total = 0.0
    for v in theta:
        d = float(v) - 1.0
        total += d * d
    return -total


def python_rounds(opt, k):
    for _ in range(k):
        x = opt.ask()
        opt.tell([sphere(t) for t in x])


def peer_run(peer, tmp_path, blob, k, name):
    src = "-"
    if blob is not None:
        src = tmp_path / f"{name}.in"
        src.write_bytes(blob)
    out = tmp_path / f"{name}.out"
    res = subprocess.run([peer, str(src), str(out), str(k)], check=True, capture_output=True, text=True)
    mean = np.array([float(v) for v in res.stdout.split()])
    return out.read_bytes(), mean


def test_a_cpp_learner_resumes_in_python_as_it_would_in_cpp(peer, tmp_path):
    cpp_then_cpp, _ = peer_run(peer, tmp_path, None, 12, "a")
    half, _ = peer_run(peer, tmp_path, None, 6, "b")
    opt = iwpgpe.Pgpe.load(half)
    python_rounds(opt, 6)
    assert opt.save() == cpp_then_cpp


def test_a_python_learner_resumes_in_cpp_as_it_would_in_python(peer, tmp_path):
    opt = iwpgpe.Pgpe(55, seed=11)
    python_rounds(opt, 5)
    handed, mean = peer_run(peer, tmp_path, opt.save(), 7, "c")
    python_rounds(opt, 7)
    assert handed == opt.save()
    assert np.array_equal(mean, opt.mean)


def test_the_cpp_learner_refuses_another_dimension_from_python(peer, tmp_path):
    blob = iwpgpe.Pgpe(54, seed=1).save()
    src = tmp_path / "p54"
    src.write_bytes(blob)
    res = subprocess.run([peer, str(src), str(tmp_path / "x"), "1"], capture_output=True, text=True)
    assert res.returncode == 2 and "shape_mismatch" in res.stderr
