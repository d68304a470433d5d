"""Problem.evaluate: the study's objective, in parallel, with the interpreter lock released."""

import threading
import time

import numpy as np
import pytest

import tirelab


@pytest.fixture(scope="module")
def problem():
    from conftest import STUDIES

    return tirelab.Problem.from_study(STUDIES / "optimise-cubic-split.toml")


def test_design_space_is_the_studys(problem):
    assert problem.study == "optimise-cubic-split" and problem.run == "surrogate"
    assert problem.dim == 8 and len(problem.names) == 8 and len(problem.units) == 8
    assert problem.objective == "mean"
    assert problem.lower.shape == (8,) and (problem.upper > problem.lower).all()
    assert problem.speeds_kmh.tolist() == [float(v) for v in range(2, 16)]


def test_evaluate_shapes_and_agreement_with_a_sweep(problem):
    x = np.random.default_rng(1).random((5, problem.dim))
    r = problem.evaluate(x)
    assert r["objective"].shape == (5,) and r["cost"].shape == (5,)
    assert r["projected"].shape == (5, 8) and r["gamma_rms_ms2"].shape == (5, 14)
    assert r["feasible"].dtype == bool and len(r["failed"]) == 5
    assert all(f is None for f in r["failed"])
    # cost = objective + penalty x distance, the optimisers' cost.
    assert np.array_equal(
        r["cost"], r["objective"] + tirelab.PROJECTION_PENALTY * r["projection_distance"]
    )
    # The objective is the mean γRMS of the projected design's truck, bit for bit.
    t = problem.truck(x[2])
    s = t.sweep(problem.speeds_kmh)
    assert r["objective"][2] == s["mean_gamma_rms_ms2"]
    assert r["gamma_rms_ms2"][2].tolist() == s["gamma_rms_ms2"].tolist()
    # A projected point is feasible and projects onto itself.
    p, d = problem.project(r["projected"][0])
    assert d < 1e-5 and np.allclose(p, r["projected"][0], atol=1e-5)
    # Row order and thread count do not change a result.
    r1 = problem.evaluate(x[::-1], threads=1)
    assert r1["objective"].tolist() == r["objective"][::-1].tolist()
    assert problem(x[3]) == r["cost"][3]


def test_infeasible_rows_are_flagged_and_projected(problem):
    x = np.zeros((1, problem.dim))  # c1 at its lower bound: too soft for 1.6 cm
    r = problem.evaluate(x)
    assert not r["feasible"][0] and r["projection_distance"][0] > 1e-3
    assert r["cost"][0] > r["objective"][0]
    inside = problem.evaluate(r["projected"])
    assert inside["projection_distance"][0] < 1e-5


def test_en13059_and_laden_variants(problem):
    x = np.full((2, problem.dim), 0.6)
    en = problem.with_objective("en13059").evaluate(x)
    assert np.isnan(en["mean_gamma_rms_ms2"]).all() and (en["objective"] > 0).all()
    t = problem.truck(x[0])
    assert en["objective"][0] == t.sweep("10")["en13059"]["aw_ms2"]
    laden = problem.with_payload(2000.0).evaluate(x)
    assert laden["objective"][0] == t.with_payload(2000.0).sweep(problem.speeds_kmh)[
        "mean_gamma_rms_ms2"
    ]
    assert laden["objective"][0] != problem.evaluate(x)["objective"][0]


def test_another_python_thread_runs_while_evaluate_holds_no_lock(problem):
    # While a batch is evaluated, a pure-Python counter in another thread keeps counting. With
    # the lock held for the whole call it could not advance at all (robust under any load).
    x = np.random.default_rng(2).random((24, problem.dim))
    done = threading.Event()
    counts = []

    def count():
        n = 0
        while not done.is_set():
            n += 1
        counts.append(n)

    started = threading.Event()

    def work():
        started.set()
        problem.evaluate(x, threads=1)
        done.set()

    counter = threading.Thread(target=count)
    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    counter.start()
    worker.join()
    counter.join()
    assert counts[0] > 10_000, counts


def _pair(call):
    """Run `call` in two threads started together; return each call's (start, end) time."""
    barrier = threading.Barrier(2)
    spans = [None, None]

    def run(i):
        barrier.wait()
        t0 = time.perf_counter()
        call()
        spans[i] = (t0, time.perf_counter())

    ts = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return spans


def _apart(call):
    """How far apart two calls released together start, as a fraction of the longer span.

    A thread can only start its call once it holds the lock, so if the other thread's call
    holds it throughout, the second start comes one call-length after the first."""
    (a0, a1), (b0, b1) = _pair(call)
    return abs(a0 - b0) / max(a1 - a0, b1 - b0)


def test_two_concurrent_evaluates_run_side_by_side(problem):
    # Whatever the load on the machine. The measure is checked on a C call that holds the lock
    # (libc usleep through ctypes.PyDLL) and on one that releases it (ctypes.CDLL).
    import ctypes

    holds, releases = ctypes.PyDLL(None).usleep, ctypes.CDLL(None).usleep
    assert _apart(lambda: holds(200_000)) > 0.4
    assert _apart(lambda: releases(200_000)) < 0.1
    x = np.random.default_rng(3).random((12, problem.dim))
    call = lambda: problem.evaluate(x, threads=1)
    call()
    assert min(_apart(call) for _ in range(2)) < 0.1


def _speedup_once(call):
    """(two calls side by side) / (two calls in a row), once."""
    t0 = time.perf_counter()
    call()
    call()
    sequential = time.perf_counter() - t0
    (a0, a1), (b0, b1) = _pair(call)
    return (max(a1, b1) - min(a0, b0)) / sequential


def test_two_concurrent_evaluates_take_less_than_twice_one(problem):
    # The speed-up needs two free cores, and whether the machine has them changes from one
    # moment to the next. So each round measures a control known to release the lock (hashing a
    # large buffer) right beside the evaluations: a round counts only when the control shows
    # two free cores, and the evaluations must then run side by side too.
    import hashlib

    blob = b"\0" * (64 << 20)
    control_call = lambda: hashlib.sha256(blob).digest()
    x = np.random.default_rng(3).random((16, problem.dim))
    call = lambda: problem.evaluate(x, threads=1)
    control_call()
    call()
    rounds = []
    for _ in range(6):
        control = _speedup_once(control_call)
        ratio = _speedup_once(call)
        rounds.append((round(control, 2), round(ratio, 2)))
        if control < 0.8 and ratio < 0.8:
            return
    free = [r for r in rounds if r[0] < 0.8]
    if not free:
        pytest.skip(f"no two free cores now (GIL-free control, evaluate: {rounds})")
    assert False, f"rounds with two free cores, yet no speed-up (control, evaluate): {rounds}"


def test_a_multi_objective_study_returns_its_objective_vectors(problem):
    from conftest import STUDIES

    p = tirelab.Problem.from_study(STUDIES / "pareto.toml")
    x = np.full((2, p.dim), 0.5)
    out = p.evaluate(x)
    # unladen and laden mean γRMS, laden-raised lateral tip angle (degrees), as measured.
    assert out["objectives"].shape == (2, 3)
    assert 1.0 < out["objectives"][0, 0] < 5.0 and 5.0 < out["objectives"][0, 2] < 20.0
    assert "objectives" not in problem.evaluate(np.full((1, problem.dim), 0.5))
