"""Optuna over a tirelab design problem under the operating envelope: the first run of
studies/envelope.toml (independent cubic front/rear laws and dampings, mean γRMS of the
unladen and the rated-load truck, every envelope constraint). Trials are asked in batches and
scored in parallel by one ``Problem.evaluate`` call; each trial's constraints go to Optuna
(``Trial.set_constraint``, Optuna 5; the older ``constraints_func`` takes the same values) in its
``G <= 0`` convention, so the sampler learns the feasible region.

The design reported is the best one that ``tirelab study`` calls feasible: a design the
projection put inside the convex set that violates no black-box constraint.

    python examples/optuna_study.py [TRIALS]
"""

import sys
from pathlib import Path

import numpy as np
import optuna

import tirelab

STUDY = Path(__file__).resolve().parents[2] / "studies" / "envelope.toml"


def main(trials: int = 120, batch: int = 8, seed: int = 1) -> dict:
    problem = tirelab.Problem.from_study(STUDY)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    sampler = optuna.samplers.TPESampler(seed=seed)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    best = {"objective": np.inf, "x": None}
    while len(study.trials) < trials:
        asked = [study.ask() for _ in range(min(batch, trials - len(study.trials)))]
        x = np.array([[t.suggest_float(n, 0.0, 1.0) for n in problem.names] for t in asked])
        r = problem.evaluate(x)
        for i, t in enumerate(asked):
            for name, g in zip(problem.constraint_names, r["constraints"][i]):
                t.set_constraint(name, float(g))
            study.tell(t, float(r["cost"][i]))
            # The simulated (projected) design is what the driver would record.
            driver_feasible = r["violation"][i] == 0.0 and not r["failed"][i]
            if driver_feasible and r["objective"][i] < best["objective"]:
                best = {"objective": float(r["objective"][i]), "x": r["projected"][i]}
    return {
        "trials": len(study.trials),
        "feasible_trials": sum(
            all(g <= 0 for g in t.constraints.values()) for t in study.trials
        ),
        "best_objective": best["objective"],
        "x": best["x"],
        "problem": problem,
        "design": None if best["x"] is None else problem.decode(best["x"]),
    }


if __name__ == "__main__":
    out = main(int(sys.argv[1]) if len(sys.argv) > 1 else 120)
    print(
        f"{out['trials']} trials ({out['feasible_trials']} feasible as proposed): best "
        f"feasible objective {out['best_objective']:.4f} m/s²"
    )
    print("design:", out["design"])
