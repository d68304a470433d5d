"""NSGA-II (pymoo) on two objectives of one design space: the mean γRMS of the unladen truck and
of the truck carrying its rated 2000 kg load [conv §9]. The design space and constraints are those
of studies/optimise-cubic-split.toml; tirelab projects each candidate onto the feasible set (the
projection distance is returned as pymoo's inequality constraint, so the front holds only
feasible designs), and each generation is one parallel ``evaluate`` call per objective.

    python examples/pymoo_nsga2.py [GENERATIONS]
"""

import sys
from pathlib import Path

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.optimize import minimize

import tirelab

STUDY = Path(__file__).resolve().parents[2] / "studies" / "optimise-cubic-split.toml"

#: A row counts as feasible within this normalised projection distance.
FEASIBILITY_TOL = 1e-6


class UnladenLaden(Problem):
    def __init__(self, payload_kg: float = 2000.0):
        self.unladen = tirelab.Problem.from_study(STUDY)
        self.laden = self.unladen.with_payload(payload_kg)
        super().__init__(n_var=self.unladen.dim, n_obj=2, n_ieq_constr=1, xl=0.0, xu=1.0)

    def _evaluate(self, x, out, *args, **kwargs):
        a = self.unladen.evaluate(x)
        # The laden truck is scored on the same (projected) designs.
        b = self.laden.evaluate(a["projected"])
        out["F"] = np.column_stack([a["cost"], b["cost"]])
        out["G"] = a["projection_distance"][:, None] - FEASIBILITY_TOL


def main(generations: int = 20, pop_size: int = 24, seed: int = 1) -> dict:
    problem = UnladenLaden()
    res = minimize(
        problem, NSGA2(pop_size=pop_size), ("n_gen", generations), seed=seed, verbose=False
    )
    pneumatic = tirelab.Truck.builtin("pneumatic")
    speeds = problem.unladen.speeds_kmh
    ref = (
        pneumatic.sweep(speeds)["mean_gamma_rms_ms2"],
        pneumatic.with_payload(2000.0).sweep(speeds)["mean_gamma_rms_ms2"],
    )
    return {"X": res.X, "F": res.F, "reference_F": ref}


if __name__ == "__main__":
    out = main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
    print("Pareto front (unladen, laden mean γRMS, m/s²):")
    for f in sorted(map(tuple, out["F"])):
        print(f"  {f[0]:.4f}  {f[1]:.4f}")
    print("pneumatic truck: {:.4f}  {:.4f}".format(*out["reference_F"]))
