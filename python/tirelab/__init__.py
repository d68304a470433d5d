"""tirelab from Python: the INRS NS 207 forklift-truck model (KOMATSU FD20 over the EN 13059
obstacle) and its tire-design studies, as a thin layer over the application layer of the Rust
library, which the ``tirelab`` CLI calls too: the same checks, numbers, JSON results and error
messages (arguments named as keywords).

Quick tour::

    import tirelab
    truck = tirelab.Truck.builtin("pneumatic")
    s = truck.sweep("2:15:1")               # γRMS per speed (numpy) + the CLI's JSON summary
    s["mean_gamma_rms_ms2"], s["critical_speed_kmh"], s["en13059"]["aw_ms2"]
    run = truck.simulate(10.0)              # time history (numpy) + every criterion
    problem = tirelab.Problem.from_study("studies/envelope.toml")
    r = problem.evaluate(X)                 # X: n x problem.dim, in [0, 1]; parallel, GIL released
    r["cost"], r["feasible"], r["constraints"]    # the driver's ranking; G <= 0 when feasible
    for i in range(2):                      # shards: anywhere, in any order, then merged
        tirelab.run_study("studies/chapter5.toml", out=f"s/{i}", shard=(i, 2))
    tirelab.merge(["s/0", "s/1"], out="merged")   # the unsharded results.json (timing aside)
"""

from ._native import (
    BUILTIN_TIRE_SETS,
    FAILED_COST,
    INFEASIBLE_COST,
    PROJECTION_PENALTY,
    InputError,
    Problem,
    SimulationError,
    Truck,
    __version__,
    discrepancy,
    merge,
    report,
    run_study,
    sensitivity,
)

__all__ = [
    "BUILTIN_TIRE_SETS",
    "FAILED_COST",
    "INFEASIBLE_COST",
    "PROJECTION_PENALTY",
    "InputError",
    "Problem",
    "SimulationError",
    "Truck",
    "__version__",
    "discrepancy",
    "merge",
    "report",
    "run_study",
    "sensitivity",
]
