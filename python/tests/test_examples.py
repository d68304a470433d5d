"""Each example runs with a small budget and does what it says."""

import importlib.util
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_optuna_improves_on_the_pneumatic_truck():
    out = load("optuna_study").main(trials=48, batch=8)
    assert out["trials"] == 48
    assert out["best_mean_gamma_rms_ms2"] < out["reference_mean_gamma_rms_ms2"], out
    # The returned truck is the design found, scored again: the same number.
    s = out["truck"].sweep("2:15:1")
    assert s["mean_gamma_rms_ms2"] == out["best_mean_gamma_rms_ms2"]


def test_pymoo_nsga2_gives_a_feasible_front():
    out = load("pymoo_nsga2").main(generations=4, pop_size=12)
    f = np.atleast_2d(out["F"])
    assert f.shape[1] == 2 and len(f) >= 1 and np.isfinite(f).all()
    # Laden and unladen are different objectives (the payload reaches the model).
    assert not np.array_equal(f[:, 0], f[:, 1])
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
