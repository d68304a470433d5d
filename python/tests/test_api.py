"""The public surface: stubs and module agree, everything has a docstring, and scipy.optimize
drives a Problem directly."""

import ast
import subprocess
import sys
from pathlib import Path

import numpy as np

import tirelab

STUB = Path(tirelab.__file__).with_name("__init__.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            }
    return top, members


def test_stubs_cover_the_module_and_everything_is_documented():
    top, members = stub_names()
    public = {n for n in tirelab.__all__}
    assert public == top, (public ^ top)
    for cls in (tirelab.Truck, tirelab.Problem):
        native = {n for n in dir(cls) if not n.startswith("_")}
        assert native == members[cls.__name__] - {"__reduce__", "__call__"}, (
            native ^ members[cls.__name__]
        )
        assert cls.__doc__
        for n in native:
            assert getattr(cls, n).__doc__, f"{cls.__name__}.{n} has no docstring"
    for f in (tirelab.run_study, tirelab.discrepancy, tirelab.sensitivity, tirelab.merge,
              tirelab.InputError, tirelab.SimulationError):
        assert f.__doc__


def test_scipy_optimize_drives_a_problem(cubic_study):
    from scipy.optimize import differential_evolution, minimize

    p = tirelab.Problem.from_study(cubic_study)
    x0 = np.full(p.dim, 0.5)
    res = minimize(p, x0, method="Nelder-Mead", options={"maxfev": 25})
    assert res.fun < p(x0) and res.nfev <= 26
    # Vectorised: scipy passes dim x S, evaluate takes S x dim.
    de = differential_evolution(
        lambda X: p.cost(np.atleast_2d(X.T)), [(0.0, 1.0)] * p.dim, vectorized=True,
        updating="deferred", maxiter=2, popsize=3, seed=1, polish=False,
    )
    assert np.isfinite(de.fun) and de.fun < p(x0)


def test_stubtest_finds_no_difference_between_the_stubs_and_the_module(tmp_path):
    # Run from an empty folder, so that the installed package is the one checked.
    p = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "tirelab"],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert p.returncode == 0, p.stdout + p.stderr
