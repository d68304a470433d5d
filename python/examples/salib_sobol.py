"""Sobol sensitivity (SALib) of the mean γRMS to the 8 design variables of
studies/optimise-cubic-split.toml, over the whole box (points outside the feasible set are
projected onto it, so the indices describe the designs actually simulated). All Saltelli samples
are scored in one parallel ``evaluate`` call.

    python examples/salib_sobol.py [N]
"""

import sys
from pathlib import Path

import numpy as np
from SALib.analyze import sobol
from SALib.sample import sobol as sobol_sample

import tirelab

STUDY = Path(__file__).resolve().parents[2] / "studies" / "optimise-cubic-split.toml"


def main(n: int = 256, seed: int = 1) -> dict:
    problem = tirelab.Problem.from_study(STUDY)
    spec = {"num_vars": problem.dim, "names": problem.names, "bounds": [[0.0, 1.0]] * problem.dim}
    x = sobol_sample.sample(spec, n, calc_second_order=False, seed=seed)
    y = problem.evaluate(x)["objective"]
    if np.isnan(y).any():
        raise RuntimeError("a simulation failed: see evaluate()['failed']")
    s = sobol.analyze(spec, y, calc_second_order=False, seed=seed)
    return {"names": problem.names, "S1": s["S1"], "ST": s["ST"], "samples": len(y)}


if __name__ == "__main__":
    out = main(int(sys.argv[1]) if len(sys.argv) > 1 else 256)
    print(f"{out['samples']} simulations (14-speed sweeps)")
    print(f"{'variable':<28} {'S1':>7} {'ST':>7}")
    for name, s1, st in sorted(zip(out["names"], out["S1"], out["ST"]), key=lambda r: -r[2]):
        print(f"{name:<28} {s1:7.3f} {st:7.3f}")
