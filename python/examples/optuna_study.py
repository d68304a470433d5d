"""Optuna over a tirelab design space: the 8-variable cubic front/rear design of
studies/optimise-cubic-split.toml, mean γRMS over 2–15 km/h, constraints enforced by tirelab's
projection. Trials are asked in batches and scored in parallel by one ``Problem.evaluate`` call.

    python examples/optuna_study.py [TRIALS]
"""

import sys
from pathlib import Path

import numpy as np
import optuna

import tirelab

STUDY = Path(__file__).resolve().parents[2] / "studies" / "optimise-cubic-split.toml"


def main(trials: int = 120, batch: int = 8, seed: int = 1) -> dict:
    problem = tirelab.Problem.from_study(STUDY)
    reference = tirelab.Truck.builtin("pneumatic").sweep(problem.speeds_kmh)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        direction="minimize", sampler=optuna.samplers.TPESampler(seed=seed)
    )
    best = {"objective": np.inf}
    while len(study.trials) < trials:
        asked = [study.ask() for _ in range(min(batch, trials - len(study.trials)))]
        x = np.array([[t.suggest_float(n, 0.0, 1.0) for n in problem.names] for t in asked])
        r = problem.evaluate(x)
        for i, t in enumerate(asked):
            study.tell(t, float(r["cost"][i]))
            if r["objective"][i] < best["objective"]:
                best = {"objective": float(r["objective"][i]), "x": r["projected"][i]}
    ref = reference["mean_gamma_rms_ms2"]
    return {
        "trials": len(study.trials),
        "reference_mean_gamma_rms_ms2": ref,
        "best_mean_gamma_rms_ms2": best["objective"],
        "improvement": 1.0 - best["objective"] / ref,
        "design": problem.decode(best["x"]),
        "truck": problem.truck(best["x"], project=False),
    }


if __name__ == "__main__":
    out = main(int(sys.argv[1]) if len(sys.argv) > 1 else 120)
    print(
        f"{out['trials']} trials: mean γRMS {out['best_mean_gamma_rms_ms2']:.4f} m/s² vs "
        f"{out['reference_mean_gamma_rms_ms2']:.4f} for the pneumatic truck "
        f"({100 * out['improvement']:.1f} % better)"
    )
    print("design:", out["design"])
