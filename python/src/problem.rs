//! The `Problem` class: the design problem of one study run, ranked as the driver ranks it.

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use tirelab::app::problem::{LoadedProblem, ProblemRequest, Score};
use tirelab::app::{self, Numerics};
use tirelab::error::Error;
use tirelab::objective::{ObjectiveKind, Problem as LibProblem};
use tirelab::optimise::Objective;
use tirelab::output;

use crate::truck::PyTruck;
use crate::{arg_err, float_list, interruptible, json_to_py, py_err, FRONT};

/// The design problem of one run of an optimisation study (``kind = "optimise"``): its design
/// space (normalised to [0, 1]^dim), constraints and objective, scored exactly as ``tirelab
/// study``'s optimisers score it: each row is projected onto the convex feasible set at its own
/// equilibrium loads (Clarabel), the projected design is simulated, and its ``cost`` is the
/// driver's (violations of the black-box constraints ranked after every feasible design).
///
/// ``evaluate(X)`` scores a batch of rows in parallel with the interpreter lock released.
/// Pickles by its study file (an absolute path: workers need the same file system) and the
/// content hash of every input: an unpickled problem whose files changed is refused.
#[pyclass(frozen, module = "tirelab", name = "Problem")]
pub(crate) struct PyProblem {
    loaded: LoadedProblem,
    request: ProblemRequest,
}

impl PyProblem {
    fn build(request: ProblemRequest) -> PyResult<Self> {
        let loaded = app::problem::load(&request).map_err(py_err)?;
        Ok(PyProblem { loaded, request })
    }

    fn problem(&self) -> &LibProblem {
        &self.loaded.problem
    }

    /// The rows of ``x`` (anything numpy reads as an n x dim array of real numbers).
    fn rows(&self, x: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<f64>>> {
        let d = self.problem().dim();
        let np = x.py().import("numpy")?;
        let bad = |what: String| {
            arg_err(
                "X",
                what,
                format!("expected n x {d}: one normalised design vector per row, real numbers"),
            )
        };
        let a = np
            .call_method1("asarray", (x, "float64"))
            .map_err(|_| bad(x.repr().map(|r| r.to_string()).unwrap_or_default()))?;
        let shape: Vec<usize> = a.getattr("shape")?.extract()?;
        if shape.len() != 2 || shape[1] != d {
            let dims: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
            return Err(bad(dims.join(" x ")));
        }
        let rows: Vec<Vec<f64>> = a.call_method0("tolist")?.extract()?;
        app::problem::check_rows(FRONT, "X", &rows, d).map_err(py_err)?;
        Ok(rows)
    }

    /// One row ``x`` (anything numpy reads as dim real numbers).
    fn vector(&self, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let d = self.problem().dim();
        let v = float_list(x, "x")?;
        if v.len() != d || v.iter().any(|x| !x.is_finite()) {
            return Err(arg_err(
                "x",
                format!("{v:?}"),
                format!("expected {d} finite normalised values"),
            ));
        }
        Ok(v)
    }

    fn score_rows(
        &self,
        py: Python<'_>,
        rows: &[Vec<f64>],
        project: bool,
        threads: Option<i64>,
    ) -> PyResult<Vec<Score>> {
        let problem = self.problem();
        interruptible(py, || -> Result<Vec<Score>, Error> {
            let (r, _) = app::numerics::with_pool(FRONT, threads, || {
                rows.par_iter()
                    .with_max_len(1)
                    .map(|row| {
                        tirelab::cancel::check("Problem.evaluate", None)?;
                        app::problem::score(problem, row, project)
                    })
                    .collect()
            })?;
            r
        })
    }
}

#[pymethods]
impl PyProblem {
    /// The problem of run ``run`` (default: the first) of the optimisation study at ``path``;
    /// ``payload_kg`` loads the truck (the design space and constraints stay the study's);
    /// ``objective`` (``"mean"``, ``"max"``, ``"weighted"`` with ``weights``, ``"en13059"``)
    /// replaces the study's.
    #[staticmethod]
    #[pyo3(signature = (path, run = None, *, payload_kg = None, objective = None, weights = None))]
    fn from_study(
        path: PathBuf,
        run: Option<String>,
        payload_kg: Option<f64>,
        objective: Option<String>,
        weights: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        Self::build(ProblemRequest {
            front: FRONT,
            study: std::path::absolute(&path).unwrap_or(path.clone()),
            run,
            payload_kg,
            objective,
            weights,
            numerics: Numerics::default(),
        })
    }

    /// The same problem with ``payload_kg`` on the forks (``None``: the study's load cases).
    #[pyo3(signature = (payload_kg))]
    fn with_payload(&self, payload_kg: Option<f64>) -> PyResult<Self> {
        Self::build(ProblemRequest {
            payload_kg,
            ..self.request.clone()
        })
    }

    /// The same problem with another objective (``"mean"``, ``"max"``, ``"weighted"`` with one
    /// weight per speed, ``"en13059"``, or with a ``[problem.shift]`` ``"a8_ms2"``,
    /// ``"vdv_day_ms175"``, ``"hours_to_action_h"``).
    #[pyo3(signature = (objective, weights = None))]
    fn with_objective(&self, objective: String, weights: Option<Vec<f64>>) -> PyResult<Self> {
        Self::build(ProblemRequest {
            objective: Some(objective),
            weights,
            ..self.request.clone()
        })
    }

    /// Number of design variables.
    #[getter]
    fn dim(&self) -> usize {
        self.problem().dim()
    }

    /// Name of the study.
    #[getter]
    fn study(&self) -> String {
        self.loaded.study.clone()
    }

    /// Name of the run of the study whose problem this is.
    #[getter]
    fn run(&self) -> String {
        self.loaded.run.clone()
    }

    /// Variable names, in the order of the normalised vector.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.problem()
            .space
            .variables
            .iter()
            .map(|v| v.name.clone())
            .collect()
    }

    /// Variable units.
    #[getter]
    fn units(&self) -> Vec<String> {
        self.problem()
            .space
            .variables
            .iter()
            .map(|v| v.unit.to_string())
            .collect()
    }

    /// Physical lower bounds of the variables (x = 0 maps to them).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .problem()
            .space
            .variables
            .iter()
            .map(|v| v.lo)
            .collect();
        v.into_pyarray(py)
    }

    /// Physical upper bounds of the variables (x = 1 maps to them).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .problem()
            .space
            .variables
            .iter()
            .map(|v| v.hi)
            .collect();
        v.into_pyarray(py)
    }

    /// Speeds of the objective (km/h).
    #[getter]
    fn speeds_kmh<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.problem().speeds_kmh.clone().into_pyarray(py)
    }

    /// The objective: ``"mean"``, ``"max"``, ``"weighted"``, ``"en13059"``, or a shift's
    /// ``"a8_ms2"``, ``"vdv_day_ms175"``, ``"hours_to_action_h"`` (negated: minimised).
    #[getter]
    fn objective(&self) -> &'static str {
        match self.problem().objective {
            ObjectiveKind::Mean => "mean",
            ObjectiveKind::Max => "max",
            ObjectiveKind::Weighted(_) => "weighted",
            ObjectiveKind::En13059 => "en13059",
            ObjectiveKind::A8 => "a8_ms2",
            ObjectiveKind::VdvDay => "vdv_day_ms175",
            ObjectiveKind::HoursToAction => "hours_to_action_h",
        }
    }

    /// The load cases the objective weights: ``(name, payload_kg, weight)`` each, in the order
    /// of ``evaluate(X)["case_mean_gamma_rms_ms2"]``'s columns.
    #[getter]
    fn load_cases(&self) -> Vec<(String, f64, f64)> {
        self.problem()
            .load_cases
            .iter()
            .map(|c| (c.name.clone(), c.payload_kg, c.weight))
            .collect()
    }

    /// The names of the columns of ``evaluate(X)["constraints"]``.
    #[getter]
    fn constraint_names(&self) -> Vec<String> {
        app::problem::CONSTRAINT_NAMES
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    /// Score a batch: ``X`` is n x dim (a list, a numpy array of any real dtype), one
    /// normalised design vector per row. Each row is projected onto the feasible set first, as
    /// the optimisers' driver does (``project=False`` simulates the rows as they are, e.g. the
    /// ``projected`` rows of an earlier call). Rows run in parallel on rayon with the
    /// interpreter lock released. Returns a dict of numpy arrays:
    ///
    /// * ``cost`` (n): what tirelab's optimisers minimise (the driver's ranking: objective +
    ///   PROJECTION_PENALTY x projection distance when every black-box constraint holds,
    ///   INFEASIBLE_COST + violation when one fails, FAILED_COST when the simulation failed) —
    ///   hand it to Optuna, scipy or pymoo as the objective;
    /// * ``objective`` (n): the objective of the simulated design (NaN if its simulation failed);
    /// * ``feasible`` (n, bool): the row is inside the box, certified by the convex constraints
    ///   at its own loads, simulated, and violates no black-box constraint;
    /// * ``violation`` (n): the simulated design's total black-box violation (0: none);
    /// * ``constraints`` (n x 2, names ``constraint_names``): ``G <= 0`` when feasible — the
    ///   row's projection distance (0 when certified) and the violation (inf on a failure): for
    ///   pymoo's ``G`` and Optuna's ``constraints_func``;
    /// * ``failed_constraints``: per row, the names of the violated black-box constraints;
    /// * ``projection_distance`` (n): the row's distance to the convex feasible set (measured
    ///   with ``project=False`` too); ``projected`` (n x dim): the designs simulated;
    /// * ``gamma_rms_ms2`` (n x speeds), ``mean_gamma_rms_ms2`` (n): per-speed and mean γRMS
    ///   of the first load case (NaN for the ``en13059`` objective or a failure);
    /// * ``case_mean_gamma_rms_ms2`` (n x load cases): the mean γRMS of each load case
    ///   (``load_cases``);
    /// * ``failed``: list of the failure messages (``None`` where the row succeeded);
    /// * ``objectives`` (n x objectives), only for a study with ``[[problem.objectives]]``: each
    ///   named objective as measured (maximised ones not negated; NaN on a failure) — for pymoo;
    /// * ``a8_ms2``, ``vdv_day_ms175``, ``hours_to_action_h``, ``hours_to_limit_h`` (n each),
    ///   only for a study with ``[problem.shift]``: the row's day at the seat (NaN where it was
    ///   not evaluated: a failure, or an objective that does not need the shift).
    #[pyo3(signature = (x, *, project = true, threads = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        project: bool,
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let rows = self.rows(x)?;
        let scored = self.score_rows(py, &rows, project, threads)?;
        let problem = self.problem();
        let n = scored.len();
        let d = problem.dim();
        let ns = problem.speeds_kmh.len();
        let nan = f64::NAN;
        let col = |f: &dyn Fn(&Score) -> f64| -> Vec<f64> { scored.iter().map(f).collect() };
        let out = PyDict::new(py);
        out.set_item("cost", col(&|s| s.cost).into_pyarray(py))?;
        out.set_item(
            "objective",
            col(&|s| s.evaluation.objective.unwrap_or(nan)).into_pyarray(py),
        )?;
        let feasible: Vec<bool> = scored.iter().map(|s| s.feasible).collect();
        out.set_item("feasible", feasible.into_pyarray(py))?;
        out.set_item("violation", col(&|s| s.violation()).into_pyarray(py))?;
        let g = Array2::from_shape_fn((n, 2), |(i, j)| app::problem::constraint_row(&scored[i])[j]);
        out.set_item("constraints", g.into_pyarray(py))?;
        let failed_constraints: Vec<Vec<String>> = scored
            .iter()
            .map(|s| s.evaluation.violated.clone())
            .collect();
        out.set_item("failed_constraints", failed_constraints)?;
        out.set_item(
            "projection_distance",
            col(&|s| s.projection_distance).into_pyarray(py),
        )?;
        let projected = Array2::from_shape_fn((n, d), |(i, j)| scored[i].projected[j]);
        out.set_item("projected", projected.into_pyarray(py))?;
        let gamma = Array2::from_shape_fn((n, ns), |(i, j)| {
            scored[i]
                .evaluation
                .gamma_rms_ms2
                .get(j)
                .copied()
                .unwrap_or(nan)
        });
        out.set_item("gamma_rms_ms2", gamma.into_pyarray(py))?;
        out.set_item(
            "mean_gamma_rms_ms2",
            col(&|s| s.evaluation.mean_gamma_rms_ms2.unwrap_or(nan)).into_pyarray(py),
        )?;
        let nc = problem.load_cases.len();
        let cases = Array2::from_shape_fn((n, nc), |(i, j)| {
            scored[i]
                .evaluation
                .case_mean_gamma_rms_ms2
                .get(j)
                .copied()
                .unwrap_or(nan)
        });
        out.set_item("case_mean_gamma_rms_ms2", cases.into_pyarray(py))?;
        let failed: Vec<Option<String>> =
            scored.iter().map(|s| s.evaluation.failed.clone()).collect();
        out.set_item("failed", failed)?;
        if problem.shift.is_some() {
            // The day of each row on the study's shift (NaN where it was not evaluated).
            let day = |f: &dyn Fn(&tirelab::objective::ShiftFigures) -> f64| -> Vec<f64> {
                scored
                    .iter()
                    .map(|s| s.evaluation.shift.as_ref().map_or(nan, f))
                    .collect()
            };
            out.set_item("a8_ms2", day(&|d| d.a8_ms2).into_pyarray(py))?;
            out.set_item("vdv_day_ms175", day(&|d| d.vdv_day_ms175).into_pyarray(py))?;
            out.set_item(
                "hours_to_action_h",
                day(&|d| d.hours_to_action_h.unwrap_or(f64::INFINITY)).into_pyarray(py),
            )?;
            out.set_item(
                "hours_to_limit_h",
                day(&|d| d.hours_to_limit_h.unwrap_or(f64::INFINITY)).into_pyarray(py),
            )?;
        }
        let m = problem.objectives.len();
        if m > 0 {
            let objs = Array2::from_shape_fn((n, m), |(i, j)| {
                scored[i]
                    .evaluation
                    .objectives
                    .get(j)
                    .copied()
                    .unwrap_or(nan)
            });
            out.set_item("objectives", objs.into_pyarray(py))?;
        }
        Ok(out)
    }

    /// ``evaluate(X)["cost"]``: one number per row, for optimisers that want only that.
    #[pyo3(signature = (x, *, project = true, threads = None))]
    fn cost<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        project: bool,
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.evaluate(py, x, project, threads)?
            .as_any()
            .get_item("cost")
    }

    /// The cost of one normalised vector ``x`` (``scipy.optimize.minimize(problem, x0)``):
    /// the driver's, as ``evaluate``'s ``cost``.
    fn __call__(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let v = self.vector(x)?;
        let s = self.score_rows(py, &[v], true, None)?;
        Ok(s[0].cost)
    }

    /// The feasible point nearest to ``x`` and its distance (Clarabel, at the design's own
    /// loads: the driver's projection).
    fn project<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        let v = self.vector(x)?;
        let problem = self.problem();
        let (p, d) = py
            .detach(|| Objective::project(problem, &v))
            .map_err(py_err)?;
        Ok((p.into_pyarray(py), d))
    }

    /// The physical design of a normalised vector (no projection): laws in the report's units
    /// (``front_cm``, ``rear_cm``: N/cm, N/cm², N/cm³) and dampings (N s/m).
    fn decode<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.vector(x)?;
        json_to_py(py, &output::json(&self.problem().space.decode(&v)))
    }

    /// The truck of the design ``x`` after projection (what ``evaluate`` simulates for that
    /// row); ``project=False`` takes ``x`` as it is, e.g. a row of ``evaluate(X)["projected"]``
    /// (projecting it again would move it by the solver's tolerance).
    #[pyo3(signature = (x, *, project = true))]
    fn truck(&self, x: &Bound<'_, PyAny>, project: bool) -> PyResult<PyTruck> {
        let v = self.vector(x)?;
        let problem = self.problem();
        let p = if project {
            Objective::project(problem, &v).map_err(py_err)?.0
        } else {
            v
        };
        Ok(PyTruck {
            truck: problem.truck(&problem.space.decode(&p)),
        })
    }

    /// The seat of the design ``x`` as a seat file's TOML (the file an optimisation exports as
    /// ``seats/RUN.toml``), or ``None`` when the problem has no seat variables; projected first
    /// unless ``project=False``, as ``truck``.
    #[pyo3(signature = (x, *, project = true))]
    fn seat_toml(&self, x: &Bound<'_, PyAny>, project: bool) -> PyResult<Option<String>> {
        let v = self.vector(x)?;
        let problem = self.problem();
        if problem.space.seat.is_empty() {
            return Ok(None);
        }
        let p = if project {
            Objective::project(problem, &v).map_err(py_err)?.0
        } else {
            v
        };
        let seat = problem
            .seat(&problem.space.decode(&p).seat)
            .map_err(pyo3::exceptions::PyValueError::new_err)?;
        Ok(Some(seat.to_toml()))
    }

    #[staticmethod]
    #[pyo3(signature = (path, run, payload_kg, objective, weights, inputs))]
    fn _from_state(
        path: PathBuf,
        run: String,
        payload_kg: Option<f64>,
        objective: Option<String>,
        weights: Option<Vec<f64>>,
        inputs: String,
    ) -> PyResult<Self> {
        let p = Self::build(ProblemRequest {
            front: FRONT,
            study: path.clone(),
            run: Some(run),
            payload_kg,
            objective,
            weights,
            numerics: Numerics::default(),
        })?;
        let now = serde_json::to_string(&p.loaded.inputs).expect("inputs serialise");
        if now != inputs {
            let was: Vec<tirelab::optimise::journal::InputHash> =
                serde_json::from_str(&inputs).unwrap_or_default();
            let changed: Vec<String> = p
                .loaded
                .inputs
                .iter()
                .filter(|i| !was.contains(i))
                .map(|i| format!("{} {}", i.input, i.source))
                .collect();
            return Err(arg_err(
                "Problem",
                path.display(),
                format!(
                    "an input changed since the problem was pickled ({}): rebuild it with Problem.from_study",
                    changed.join("; ")
                ),
            ));
        }
        Ok(p)
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (
            PathBuf,
            String,
            Option<f64>,
            Option<String>,
            Option<Vec<f64>>,
            String,
        ),
    )> {
        let p = slf.get();
        let r = &p.request;
        Ok((
            slf.get_type().getattr("_from_state")?,
            (
                r.study.clone(),
                p.loaded.run.clone(),
                r.payload_kg,
                r.objective.clone(),
                r.weights.clone(),
                serde_json::to_string(&p.loaded.inputs).expect("inputs serialise"),
            ),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem(study={:?}, run={:?}, dim={}, objective={:?})",
            self.loaded.study,
            self.loaded.run,
            self.problem().dim(),
            self.objective()
        )
    }
}
