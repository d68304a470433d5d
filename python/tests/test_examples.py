"""Each example runs with a small budget and does what it says."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def driver_feasible(problem, x):
    """Whether `tirelab study`'s rule calls the designs x feasible: each certified by the
    convex constraints at its own loads, simulated, and no black-box constraint violated."""
    r = problem.evaluate(np.atleast_2d(x), project=False)
    return r["feasible"].all() and (r["violation"] == 0).all(), r


def test_optuna_reports_only_a_design_tirelab_calls_feasible():
    out = load("optuna_study").main(trials=48, batch=8)
    assert out["trials"] == 48
    assert out["x"] is not None, "no feasible design in 48 trials"
    ok, r = driver_feasible(out["problem"], out["x"])
    assert ok, r["failed_constraints"]
    # Re-simulated, the design gives the objective reported.
    assert r["objective"][0] == out["best_objective"]


@pytest.mark.parametrize("seed", [1, 2])
def test_pymoo_nsga2_front_holds_only_feasible_designs(seed):
    out = load("pymoo_nsga2").main(generations=12, pop_size=16, seed=seed)
    assert out["F"] is not None, "no feasible design in 12 generations"
    f = np.atleast_2d(out["F"])
    assert f.shape[1] == 2 and len(f) >= 1 and np.isfinite(f).all()
    ok, r = driver_feasible(out["problem"], out["X"])
    assert ok, r["failed_constraints"]
    # The front's objectives are the re-simulated designs' load-case means.
    assert np.array_equal(np.atleast_2d(r["case_mean_gamma_rms_ms2"]), f)
    # No front member is dominated by another.
    for a in f:
        assert not any((b <= a).all() and (b < a).any() for b in f)


def test_salib_sobol_indices():
    out = load("salib_sobol").main(n=16)
    assert out["samples"] == 16 * (8 + 2)
    st = np.asarray(out["ST"])
    assert st.shape == (8,) and np.isfinite(st).all()
    # The laws matter (a constant or broken objective gives indices near 0 or NaN); with 64
    # base samples the rear law's c2 and c1 lead (ST 0.46, 0.26), the dampings come last (< 0.03).
    assert st.max() > 0.05


def test_dask_workers_score_as_one_serial_call():
    """Batches scored in chunks on two Dask worker processes give every row's cost as one serial
    ``Problem.evaluate`` does, bit for bit; so the seeded sampler asks the same trials on one
    worker with one chunk per batch."""
    example = load("dask_optuna")
    two = example.main(trials=16, batch=8, chunks=4, workers=2)
    assert two["trials"] == 16 and two["workers"] == 2
    x = np.array([row[0] for row in two["rows"]])
    serial = two["problem"].evaluate(x)
    assert np.array_equal(serial["cost"], np.array([row[1] for row in two["rows"]]))
    one = example.main(trials=16, batch=8, chunks=1, workers=1)
    assert one["workers"] == 1
    for a, b in zip(two["rows"], one["rows"]):
        assert np.array_equal(a[0], b[0]) and a[1] == b[1]
