"""Optuna's ask/tell over a tirelab design problem, its batches scored on a Dask cluster: the
first run of studies/envelope.toml, as in optuna_study.py, but each batch of asked trials is split
into chunks that Dask workers evaluate (``Problem.evaluate`` on each), then told back in the
order they were asked. A ``Problem`` pickles (it is rebuilt from its study file on the worker, and
refuses to if an input file changed), so it is scattered to the workers once.

The scores do not depend on the cluster: every row is the same as one serial
``Problem.evaluate`` call would give, so a seeded sampler proposes the same trials whatever the
number of workers. Here a ``LocalCluster`` of worker processes stands in for a real one; give
``main`` the address of a running scheduler (``tcp://host:8786``) to use that instead.

    python examples/dask_optuna.py [TRIALS]
"""

import sys
from pathlib import Path

import numpy as np
import optuna
from dask.distributed import Client, LocalCluster

import tirelab

STUDY = Path(__file__).resolve().parents[2] / "studies" / "envelope.toml"


def score(problem, x):
    """One chunk on a worker: the rows' cost, objective, constraints and feasibility."""
    r = problem.evaluate(np.asarray(x))
    return {k: r[k] for k in ("cost", "objective", "constraints", "violation", "failed", "projected")}


def main(trials=48, batch=8, chunks=4, seed=1, workers=2, address=None):
    problem = tirelab.Problem.from_study(STUDY)
    cluster = None if address else LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )
    client = Client(address or cluster)
    try:
        remote = client.scatter(problem, broadcast=True)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        study = optuna.create_study(
            direction="minimize", sampler=optuna.samplers.TPESampler(seed=seed)
        )
        best = {"objective": np.inf, "x": None}
        rows = []
        while len(study.trials) < trials:
            asked = [study.ask() for _ in range(min(batch, trials - len(study.trials)))]
            x = np.array([[t.suggest_float(n, 0.0, 1.0) for n in problem.names] for t in asked])
            parts = [p for p in np.array_split(x, min(chunks, len(x))) if len(p)]
            results = client.gather([client.submit(score, remote, p, pure=False) for p in parts])
            i = 0
            for part in results:
                for j in range(len(part["cost"])):
                    t = asked[i]
                    for name, g in zip(problem.constraint_names, part["constraints"][j]):
                        t.set_constraint(name, float(g))
                    study.tell(t, float(part["cost"][j]))
                    rows.append((x[i], float(part["cost"][j])))
                    feasible = part["violation"][j] == 0.0 and not part["failed"][j]
                    if feasible and part["objective"][j] < best["objective"]:
                        best = {"objective": float(part["objective"][j]), "x": part["projected"][j]}
                    i += 1
        return {
            "trials": len(study.trials),
            "rows": rows,
            "best_objective": best["objective"],
            "x": best["x"],
            "problem": problem,
            "workers": len(client.scheduler_info()["workers"]),
        }
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    out = main(int(sys.argv[1]) if len(sys.argv) > 1 else 48)
    print(
        f"{out['trials']} trials on {out['workers']} Dask workers: best feasible objective "
        f"{out['best_objective']:.4f} m/s²"
    )
