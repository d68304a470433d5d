"""NSGA-II (pymoo) on two objectives of one design problem under the operating envelope: the
mean γRMS of the unladen truck and of the truck carrying its rated 2000 kg load in travel
(docs/model.md#payload), over the design space and every constraint of the first run of
studies/envelope.toml. Each row's constraints go to pymoo as ``G`` (``G <= 0``: feasible), so
the front holds only designs that ``tirelab study`` calls feasible; each generation is one
parallel ``evaluate`` call per objective.

    python examples/pymoo_nsga2.py [GENERATIONS]
"""

import sys
from pathlib import Path

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.optimize import minimize

import tirelab

STUDY = Path(__file__).resolve().parents[2] / "studies" / "envelope.toml"


class UnladenLaden(Problem):
    """The envelope study's problem with its two load cases as two objectives."""

    def __init__(self):
        self.envelope = tirelab.Problem.from_study(STUDY)
        cases = [c[0] for c in self.envelope.load_cases]
        assert cases == ["unladen", "laden"], cases
        n = len(self.envelope.constraint_names)
        super().__init__(n_var=self.envelope.dim, n_obj=2, n_ieq_constr=n, xl=0.0, xu=1.0)

    def _evaluate(self, x, out, *args, **kwargs):
        r = self.envelope.evaluate(x)
        f = r["case_mean_gamma_rms_ms2"]
        # A failed simulation is the worst possible point (pymoo needs finite objectives).
        out["F"] = np.where(np.isfinite(f), f, tirelab.FAILED_COST)
        g = r["constraints"]
        out["G"] = np.where(np.isfinite(g), g, tirelab.FAILED_COST)


def main(generations: int = 20, pop_size: int = 24, seed: int = 1) -> dict:
    problem = UnladenLaden()
    # Start from the convex feasible set: a random population projected onto it (a random
    # point of the box is seldom certified, so an unprojected start can be all infeasible).
    start = np.random.default_rng(seed).random((pop_size, problem.n_var))
    sampling = problem.envelope.evaluate(start)["projected"]
    res = minimize(
        problem,
        NSGA2(pop_size=pop_size, sampling=sampling),
        ("n_gen", generations),
        seed=seed,
        verbose=False,
    )
    if res.X is None:
        return {"X": None, "F": None, "problem": problem.envelope}
    # The designs simulated for the front: the rows as projected (what `tirelab study` would
    # export), with the objectives pymoo saw for them.
    sim = problem.envelope.evaluate(np.atleast_2d(res.X))
    return {"X": sim["projected"], "F": res.F, "problem": problem.envelope}


if __name__ == "__main__":
    out = main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
    if out["F"] is None:
        print("no feasible design found")
    else:
        print("Pareto front (unladen, laden mean γRMS, m/s²):")
        for f in sorted(map(tuple, np.atleast_2d(out["F"]))):
            print(f"  {f[0]:.4f}  {f[1]:.4f}")
