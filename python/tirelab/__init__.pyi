"""Type stubs of tirelab (the Rust extension ``tirelab._native``, re-exported here)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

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

__version__: str
BUILTIN_TIRE_SETS: List[str]
#: Cost per unit of normalised projection distance added to the objective (``cost``).
PROJECTION_PENALTY: float
#: Cost of a design whose simulation failed.
FAILED_COST: float
#: Base of the cost of a design that violates a black-box constraint (its violation is added).
INFEASIBLE_COST: float

_Path = Union[str, "PathLike[str]"]
_Speeds = Union[str, Sequence[float], npt.NDArray[np.float64]]

class InputError(ValueError):
    """Bad input (a file, a field, an argument): the CLI's exit code 2, its one-line message."""

class SimulationError(RuntimeError):
    """A simulation that could not be carried out: the CLI's exit code 1, its one-line message."""

@final
class Truck:
    """Vehicle (with its payload) + tire set + model extensions, validated by the library.

    Pickles through its specification (tire-set TOML, vehicle TOML, effects); the copy gives
    bit-identical results.
    """

    @staticmethod
    def builtin(name: str = "pneumatic", *, payload_kg: Optional[float] = None) -> "Truck":
        """The FD20 on a built-in tire set (pneumatic, solid, mixed), optionally laden."""
    @staticmethod
    def from_files(
        *,
        tire: Optional[str] = None,
        vehicle: Optional[str] = None,
        model: Optional[_Path] = None,
        payload_kg: Optional[float] = None,
        damping: Optional[float] = None,
        damping_front: Optional[float] = None,
        damping_rear: Optional[float] = None,
    ) -> "Truck":
        """A truck as the CLI's --tire / --vehicle / --model / --damping* flags build it
        (default tire "pneumatic", vehicle "fd20"; ``model`` replaces both and is refused beside
        either, ``damping`` is refused beside ``damping_front`` / ``damping_rear``)."""
    def with_payload(self, payload_kg: Optional[float]) -> "Truck":
        """The same truck carrying ``payload_kg`` in the travel position (None: unladen)."""
    @property
    def tire(self) -> str:
        """Name of the tire set."""
    @property
    def vehicle(self) -> str:
        """Name of the vehicle."""
    @property
    def payload_kg(self) -> Optional[float]:
        """Payload on the forks (kg), None when unladen."""
    @property
    def effects(self) -> List[str]:
        """Model extensions as ``name:param=value,...``."""
    @property
    def damping_n_s_per_m(self) -> Tuple[float, float]:
        """Front and rear tire damping (N s/m)."""
    def tire_toml(self) -> str:
        """The tire set as TOML (laws in SI keys, exact)."""
    def vehicle_toml(self) -> str:
        """The vehicle (with its payload) as TOML."""
    def sweep(
        self,
        speeds: Optional[_Speeds] = None,
        *,
        method: str = "dopri5",
        tolerance: float = 1e-5,
        step_ms: float = 1.0,
        threads: Optional[int] = None,
    ) -> Dict[str, Any]:
        """γRMS per speed and the summary of ``tirelab sweep --format json``.

        ``speeds_kmh`` and ``gamma_rms_ms2`` are numpy arrays; ``mean_gamma_rms_ms2``,
        ``max_gamma_rms_ms2``, ``critical_speed_kmh``, ``en13059``, ``equilibrium``, ``runs``,
        ``rhs_evals``, ``damping_n_s_per_m``, ``provenance`` as the CLI prints them.
        """
    def simulate(
        self,
        speed: float = 10.0,
        *,
        method: str = "dopri5",
        tolerance: float = 1e-5,
        step_ms: float = 1.0,
        threads: Optional[int] = None,
    ) -> Dict[str, Any]:
        """One run at ``speed`` km/h: every criterion of ``tirelab simulate --format json``
        and the time history (numpy): ``time_s``, ``seat_accel_ms2``, ``filtered_ms2``,
        ``weighted_ms2``, ``deflection_m`` (n x 4), ``force_n`` (n x 4)."""
    def modes(self) -> Dict[str, Any]:
        """Static equilibrium and modes, as ``tirelab modes --format json``."""
    def stability(
        self, payload_kg: Optional[float] = None, lift_m: Optional[float] = None
    ) -> Dict[str, Any]:
        """Tilt-table stability table (docs/model.md#stability): cases unladen / laden-travel / laden-raised
        with loads_n, lateral_lift_deg, lateral_tip_deg, forward_tip_deg."""
    def __reduce__(self) -> Tuple[Any, Tuple[str, str, str]]: ...

@final
class Problem:
    """The design problem of one run of an optimisation study, as ``tirelab study`` scores it.

    Design vectors are normalised to [0, 1]^dim; each row is projected onto the convex feasible
    set at its own loads (Clarabel) before it is simulated, and ranked by the driver's cost.
    Pickles by its study file (absolute path) and the content hash of every input.
    """

    @staticmethod
    def from_study(
        path: _Path,
        run: Optional[str] = None,
        *,
        payload_kg: Optional[float] = None,
        objective: Optional[str] = None,
        weights: Optional[Sequence[float]] = None,
    ) -> "Problem":
        """Run ``run`` (default: the first) of the optimisation study at ``path``."""
    def with_payload(self, payload_kg: Optional[float]) -> "Problem":
        """The same problem with a laden truck (design space and constraints unchanged)."""
    def with_objective(
        self, objective: str, weights: Optional[Sequence[float]] = None
    ) -> "Problem":
        """The same problem with another objective: mean, max, weighted, en13059, or with a
        ``[problem.shift]`` a8_ms2, vdv_day_ms175, hours_to_action_h."""
    @property
    def dim(self) -> int:
        """Number of design variables."""
    @property
    def study(self) -> str:
        """Name of the study."""
    @property
    def run(self) -> str:
        """Name of the run."""
    @property
    def names(self) -> List[str]:
        """Variable names."""
    @property
    def units(self) -> List[str]:
        """Variable units."""
    @property
    def lower(self) -> npt.NDArray[np.float64]:
        """Physical lower bounds (x = 0)."""
    @property
    def upper(self) -> npt.NDArray[np.float64]:
        """Physical upper bounds (x = 1)."""
    @property
    def speeds_kmh(self) -> npt.NDArray[np.float64]:
        """Speeds of the objective (km/h)."""
    @property
    def objective(self) -> str:
        """mean, max, weighted, en13059, a8_ms2, vdv_day_ms175 or hours_to_action_h."""
    @property
    def load_cases(self) -> List[Tuple[str, float, float]]:
        """The load cases the objective weights: (name, payload_kg, weight) each."""
    @property
    def constraint_names(self) -> List[str]:
        """Names of the columns of ``evaluate(x)["constraints"]``."""
    def evaluate(
        self, x: npt.ArrayLike, *, project: bool = True, threads: Optional[int] = None
    ) -> Dict[str, Any]:
        """Score a batch (n x dim), in parallel with the interpreter lock released.

        Returns numpy arrays ``cost`` (n, the driver's), ``objective`` (n), ``feasible`` (n,
        bool), ``violation`` (n), ``constraints`` (n x m, ``G <= 0`` when feasible),
        ``projection_distance`` (n), ``projected`` (n x dim), ``gamma_rms_ms2``
        (n x speeds), ``mean_gamma_rms_ms2`` (n), and the lists ``failed`` (Optional[str])
        and ``failed_constraints`` (List[str]); ``objectives`` for a multi-objective study;
        with a ``[problem.shift]``, the day of each row: ``a8_ms2``, ``vdv_day_ms175``,
        ``hours_to_action_h``, ``hours_to_limit_h`` (n each; NaN where not evaluated).
        ``project=False`` simulates the rows as they are.
        """
    def cost(
        self, x: npt.ArrayLike, *, project: bool = True, threads: Optional[int] = None
    ) -> npt.NDArray[np.float64]:
        """``evaluate(x)["cost"]``."""
    def __call__(self, x: npt.ArrayLike) -> float:
        """The cost of one normalised vector (for ``scipy.optimize.minimize``)."""
    def project(self, x: npt.ArrayLike) -> Tuple[npt.NDArray[np.float64], float]:
        """Nearest feasible point and its distance."""
    def decode(self, x: npt.ArrayLike) -> Dict[str, Any]:
        """Physical design of a normalised vector (no projection)."""
    def truck(self, x: npt.ArrayLike, *, project: bool = True) -> Truck:
        """The truck of design ``x``, projected first unless ``project=False``."""
    def seat_toml(self, x: npt.ArrayLike, *, project: bool = True) -> Optional[str]:
        """The seat file (TOML) of design ``x``; ``None`` without seat variables."""
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

def run_study(
    path: _Path,
    out: Optional[_Path] = None,
    *,
    shard: Optional[Tuple[int, int]] = None,
    shard_count: Optional[int] = None,
    resume: bool = False,
    progress: bool = False,
    method: str = "dopri5",
    tolerance: float = 1e-5,
    step_ms: float = 1.0,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Run a study file as ``tirelab study FILE --out OUT``; returns its results.json.

    ``shard=(i, n)``: only shard ``i`` of ``n`` (0-based), as ``--shard I/N``, journaled in
    ``out`` (default ``results/<study>-shard-I-of-N``); a rerun skips the items journaled.
    Returns what the shard did: ``study``, ``kind``, ``shard``, ``items``, ``assigned``,
    ``ran``, ``skipped``, ``journal``, ``wall_time_s``. ``merge`` joins the shards.
    """

def sensitivity(
    path: _Path,
    out: Optional[_Path] = None,
    *,
    method: str = "sobol",
    samples: int = 64,
    seed: int = 1,
    bootstrap: int = 1000,
    trajectories: int = 10,
    levels: int = 4,
    around: Optional[str] = None,
    radius: Optional[float] = None,
    run: Optional[str] = None,
    shard: Optional[Tuple[int, int]] = None,
    shard_count: Optional[int] = None,
    progress: bool = False,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Run ``tirelab sensitivity STUDY --out OUT``; returns its sensitivity.json.

    ``shard=(i, n)``: only shard ``i`` of ``n`` of the design's sample blocks (4 Sobol rows or
    one Morris trajectory each), as ``--shard I/N``; returns what the shard did (as
    ``run_study`` with ``shard``). ``merge`` joins the shards.
    """

def merge(dirs: Sequence[_Path], out: _Path) -> Dict[str, Any]:
    """Run ``tirelab merge DIR... --out OUT``: check that the shard folders are one study's (or
    one analysis's), each shard once, every item present; write the outputs of the unsharded
    run; return its results.json (the same apart from timing) or sensitivity.json (the same
    bytes)."""

def report(dir: _Path) -> str:
    """Run ``tirelab report DIR``: write ``report.html`` again from a finished (or merged)
    results folder of a study, sensitivity analysis or discrepancy run, without simulating;
    return the page's path. The same bytes as the page the run wrote."""

def discrepancy(
    path: _Path,
    out: Optional[_Path] = None,
    *,
    no_traces: bool = False,
    seed: int = 1,
    threads: Optional[int] = None,
    run_speeds: str = "simulated",
) -> Dict[str, Any]:
    """Run ``tirelab discrepancy DIR --out OUT [--run-speeds M]`` (``"simulated"``,
    the default, ``"corrected"`` or ``"nominal"``); returns its results.json."""
