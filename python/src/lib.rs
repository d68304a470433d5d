//! Python bindings of tirelab: a thin layer over the library calls the `tirelab` CLI makes
//! (`src/main.rs`). No physics here: every number comes from the `tirelab` crate, the JSON
//! results are the CLI's own serialisations, and every error is the library's, with the CLI's
//! one-line message.
//!
//! Long calls run with the interpreter lock released (`Python::detach`), on rayon: one
//! `Problem.evaluate` batch projects and scores its rows in parallel, and other Python threads
//! keep running meanwhile.

use std::path::{Path, PathBuf};
use std::time::Instant;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rayon::prelude::*;

use tirelab::criteria::GammaRmsSettings;
use tirelab::effects::Effects;
use tirelab::error::{require_nonnegative, Error, InputError as LibInputError};
use tirelab::objective::{ObjectiveKind, Problem as LibProblem};
use tirelab::optimise::{Objective, FAILED_COST, PROJECTION_PENALTY};
use tirelab::output::{self, SimulateReport, SweepReport};
use tirelab::shard::Shard;
use tirelab::sim::{Method, SimParams};
use tirelab::study::AnyStudy;
use tirelab::tire::{LoadLawSpec, TireSet, BUILTIN_TIRE_SETS};
use tirelab::truck::{self, Truck};
use tirelab::vehicle::Vehicle;

mod exc {
    use pyo3::create_exception;
    use pyo3::exceptions::{PyRuntimeError, PyValueError};

    create_exception!(
        tirelab,
        InputError,
        PyValueError,
        "Bad input: a file, a field or an argument (the CLI's exit code 2). The message is the \
         CLI's one line: source, field, value and what was expected."
    );
    create_exception!(
        tirelab,
        SimulationError,
        PyRuntimeError,
        "A simulation that could not be carried out (divergence, step-size underflow, a failed \
         batch run): the CLI's exit code 1, with its one-line message (speed, time, wheel)."
    );
}

/// The library error as the Python exception of the CLI's exit code, with the CLI's message
/// (what `tirelab` prints after `error: `).
fn py_err(e: impl Into<Error>) -> PyErr {
    let e: Error = e.into();
    let msg = e.to_string();
    match e.exit_code() {
        2 => exc::InputError::new_err(msg),
        130 => PyKeyboardInterrupt::new_err(msg),
        _ => exc::SimulationError::new_err(msg),
    }
}

/// A bad Python argument, named as the Python argument.
fn arg_err(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> PyErr {
    py_err(LibInputError::new(field, value, reason))
}

/// Run `f` on a pool of `threads` workers (`None`: rayon's global pool, all cores), as the
/// CLI's `--threads` does. Returns the result and the thread count.
fn with_pool<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<(T, usize), Error> {
    match threads {
        None => Ok((f(), rayon::current_num_threads())),
        Some(0) => Err(LibInputError::new("threads", 0, "must be >= 1").into()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| LibInputError::new("threads", n, e.to_string()))?;
            Ok((pool.install(f), n))
        }
    }
}

/// The CLI's integrator settings (`--method`, `--tolerance`, `--step-ms`), validated.
fn sim_params(
    method: &str,
    tolerance: f64,
    step_ms: f64,
    record_wheels: bool,
) -> PyResult<SimParams> {
    let method = match method {
        "dopri5" => Method::Dopri5 {
            tolerance,
            max_step_s: 0.05,
            exact_output: false,
        },
        "rk4" => Method::Rk4 {
            step_s: step_ms * 1e-3,
        },
        other => return Err(arg_err("method", other, "expected dopri5 or rk4")),
    };
    let p = SimParams {
        method,
        record_wheels,
        ..Default::default()
    };
    p.validate().map_err(|e| {
        py_err(match (&method, e.field.as_str()) {
            (Method::Rk4 { .. }, "step_s") => {
                LibInputError::new("step_ms", step_ms, "must be in (0, 50] ms")
            }
            (_, "tolerance") => LibInputError::new("tolerance", tolerance, e.reason),
            _ => e,
        })
    })?;
    Ok(p)
}

/// Parse JSON text (one of the library's serialisations) into Python objects.
fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Speeds as the CLI's `--speeds` text (`"2:15:1"`, `"5,7.5,10"`) or a sequence of numbers.
fn speeds_arg(speeds: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(s) = speeds.cast::<PyString>() {
        let text: String = s.extract()?;
        return truck::parse_speeds(&text).map_err(|mut e| {
            e.field = "speeds".into();
            py_err(e)
        });
    }
    let v: Vec<f64> = speeds.extract().map_err(|_| {
        arg_err(
            "speeds",
            speeds.repr().map(|r| r.to_string()).unwrap_or_default(),
            "expected a sequence of speeds (km/h) or a range text such as \"2:15:1\"",
        )
    })?;
    if v.is_empty() {
        return Err(arg_err("speeds", "[]", "no speeds"));
    }
    for (i, &s) in v.iter().enumerate() {
        truck::validate_speed(&format!("speeds[{i}]"), s).map_err(py_err)?;
    }
    Ok(v)
}

/// `vehicle` carrying `payload_kg` as the CLI's `--payload-kg` puts it on: checked by
/// `statics::check_payload_kg`, the vehicle's own payload geometry if it has one (else the
/// rated-load cube of [conv §9] in travel), unladen for 0 or `None`.
fn laden(vehicle: Vehicle, payload_kg: Option<f64>) -> PyResult<Vehicle> {
    let p = match payload_kg {
        Some(kg) => {
            let kg = tirelab::statics::check_payload_kg("payload_kg", kg).map_err(py_err)?;
            tirelab::statics::payload_of(&vehicle, kg)
        }
        None => None,
    };
    Ok(vehicle.with_payload(p))
}

/// A tire set as TOML with its laws in SI keys: the library stores SI coefficients, so this
/// text reads back bit for bit (the cm form of `tirelab tire show` rounds through 1e-2 factors).
fn tire_toml_exact(set: &TireSet) -> String {
    let mut spec = set.to_spec();
    for (t, law) in [
        (&mut spec.front, &set.front.law),
        (&mut spec.rear, &set.rear.law),
    ] {
        t.law = LoadLawSpec {
            c1_n_per_m: Some(law.c1_n_per_m),
            c2_n_per_m2: Some(law.c2_n_per_m2),
            c3_n_per_m3: Some(law.c3_n_per_m3),
            ..Default::default()
        };
    }
    toml_text(&spec)
}

fn toml_text<T: serde::Serialize>(v: &T) -> String {
    toml::to_string(v).expect("a tire-set spec always serialises")
}

/// A truck: vehicle (with its payload) + tire set + model extensions, validated by the library.
///
/// Build it with :meth:`Truck.builtin` or :meth:`Truck.from_files`. It pickles through its
/// specification (tire-set TOML, vehicle TOML, effects), so Ray or Dask can ship it to workers,
/// and the copy gives bit-identical results.
#[pyclass(frozen, module = "tirelab", name = "Truck")]
#[derive(Clone)]
struct PyTruck {
    truck: Truck,
}

#[pymethods]
impl PyTruck {
    /// The KOMATSU FD20 on a built-in tire set (``"pneumatic"``, ``"solid"`` or ``"mixed"``),
    /// optionally carrying ``payload_kg`` on the forks in the travel position [conv §9].
    #[staticmethod]
    #[pyo3(signature = (name = "pneumatic", *, payload_kg = None))]
    fn builtin(name: &str, payload_kg: Option<f64>) -> PyResult<Self> {
        let set = TireSet::builtin(name).ok_or_else(|| {
            arg_err(
                "name",
                name,
                format!(
                    "unknown tire set: expected one of {}",
                    BUILTIN_TIRE_SETS.join(", ")
                ),
            )
        })?;
        let vehicle = laden(Vehicle::fd20(), payload_kg)?;
        Ok(PyTruck {
            truck: Truck::new(vehicle, set).map_err(py_err)?,
        })
    }

    /// A truck as the CLI's ``--tire``, ``--vehicle``, ``--model`` and ``--damping*`` flags
    /// build it: ``tire`` is a built-in name or a tire-set TOML path, ``vehicle`` is ``"fd20"``
    /// or a vehicle TOML path, ``model`` a model file (it replaces both). ``payload_kg`` puts a
    /// load on the forks in the travel position [conv §9], as ``--payload-kg``: with the vehicle
    /// file's ``[payload]`` geometry if it has one, else the rated-load cube; 0 unladen.
    #[staticmethod]
    #[pyo3(signature = (*, tire = "pneumatic", vehicle = "fd20", model = None, payload_kg = None,
                        damping = None, damping_front = None, damping_rear = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_files(
        tire: &str,
        vehicle: &str,
        model: Option<PathBuf>,
        payload_kg: Option<f64>,
        damping: Option<f64>,
        damping_front: Option<f64>,
        damping_rear: Option<f64>,
    ) -> PyResult<Self> {
        let tire = if model.is_some() { "model" } else { tire };
        let (v, mut set, effects) = match &model {
            Some(p) => {
                let m = tirelab::model_file::load(p).map_err(py_err)?;
                (m.vehicle, m.tires, m.effects)
            }
            None => (
                Vehicle::load(vehicle).map_err(py_err)?,
                TireSet::load(tire).map_err(py_err)?,
                Effects::default(),
            ),
        };
        let check = |field: &str, x: Option<f64>| -> PyResult<Option<f64>> {
            x.map(|x| require_nonnegative(field, x).map_err(py_err))
                .transpose()
        };
        let all = check("damping", damping)?;
        let front = check("damping_front", damping_front)?.or(all);
        let rear = check("damping_rear", damping_rear)?.or(all);
        if let Some(c) = front {
            set.front.damping_n_s_per_m = c;
        }
        if let Some(c) = rear {
            set.rear.damping_n_s_per_m = c;
        }
        let v = match payload_kg {
            Some(_) => laden(v, payload_kg)?,
            None => v,
        };
        Ok(PyTruck {
            truck: Truck::new(v, set)
                .map_err(|e| py_err(e.in_source(vehicle)))?
                .with_effects(effects),
        })
    }

    /// The same truck carrying ``payload_kg`` in the travel position (``None`` or 0: unladen),
    /// with the geometry of its current payload if it has one.
    #[pyo3(signature = (payload_kg))]
    fn with_payload(&self, payload_kg: Option<f64>) -> PyResult<Self> {
        let v = laden(self.truck.vehicle.clone(), payload_kg)?;
        Ok(PyTruck {
            truck: Truck::new(v, self.truck.tires.clone())
                .map_err(py_err)?
                .with_effects(self.truck.effects.clone()),
        })
    }

    /// Name of the tire set.
    #[getter]
    fn tire(&self) -> String {
        self.truck.tires.name.clone()
    }

    /// Name of the vehicle.
    #[getter]
    fn vehicle(&self) -> String {
        self.truck.vehicle.name.clone()
    }

    /// Payload mass on the forks (kg), ``None`` when unladen.
    #[getter]
    fn payload_kg(&self) -> Option<f64> {
        self.truck.vehicle.payload.map(|p| p.mass_kg)
    }

    /// Model extensions, each as ``name:param=value,...`` (the ``--effect`` syntax).
    #[getter]
    fn effects(&self) -> Vec<String> {
        self.truck.effects.0.iter().map(|e| e.describe()).collect()
    }

    /// Damping of the front and rear tires (N s/m).
    #[getter]
    fn damping_n_s_per_m(&self) -> (f64, f64) {
        (
            self.truck.tires.front.damping_n_s_per_m,
            self.truck.tires.rear.damping_n_s_per_m,
        )
    }

    /// The tire set as TOML (laws in SI keys, exact); ``Truck.from_files(tire=path)`` reads it.
    fn tire_toml(&self) -> String {
        tire_toml_exact(&self.truck.tires)
    }

    /// The vehicle (with its payload) as TOML; ``Truck.from_files(vehicle=path)`` reads it.
    fn vehicle_toml(&self) -> String {
        self.truck.vehicle.to_toml()
    }

    /// γRMS over one 1 x 15 cm obstacle at each speed, in parallel, and the EN 13059 a_w: the
    /// dict ``tirelab sweep --format json`` prints (``mean_gamma_rms_ms2``,
    /// ``max_gamma_rms_ms2``, ``critical_speed_kmh``, ``en13059``, ``equilibrium``, ``runs``,
    /// ``provenance``...), with ``speeds_kmh`` and ``gamma_rms_ms2`` as numpy arrays.
    ///
    /// ``speeds``: a range text (``"2:15:1"``, the default) or a sequence of km/h values.
    #[pyo3(signature = (speeds = None, *, method = "dopri5", tolerance = 1e-5, step_ms = 1.0,
                        threads = None))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        speeds: Option<&Bound<'py, PyAny>>,
        method: &str,
        tolerance: f64,
        step_ms: f64,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let speeds = match speeds {
            Some(s) => speeds_arg(s)?,
            None => truck::default_speeds(),
        };
        let params = SimParams {
            contact_stats: false,
            ..sim_params(method, tolerance, step_ms, false)?
        };
        let truck = &self.truck;
        let gamma = GammaRmsSettings::default();
        let report = py
            .detach(|| -> Result<SweepReport, Error> {
                let (report, _) = with_pool(threads, || {
                    SweepReport::compute(truck, &speeds, &params, &gamma, &|| {})
                })?;
                Ok(report?)
            })
            .map_err(py_err)?;
        let d = json_to_py(py, &output::sweep_json(std::slice::from_ref(&report)))?;
        d.set_item(
            "speeds_kmh",
            report.sweep.speeds_kmh.clone().into_pyarray(py),
        )?;
        d.set_item(
            "gamma_rms_ms2",
            report.sweep.gamma_rms_ms2.clone().into_pyarray(py),
        )?;
        Ok(d)
    }

    /// One run over one obstacle at ``speed`` (km/h) and the EN 13059 run, as
    /// ``tirelab simulate --format json`` (every criterion: ``gamma_rms_ms2``, ``weighted``
    /// (a_w, MTVV, VDV, crest factor), ``peak_accel_ms2``, deflections, air times,
    /// ``en13059``...), plus the time history as numpy arrays: ``time_s``,
    /// ``seat_accel_ms2`` (raw), ``filtered_ms2`` (10 Hz low-pass), ``weighted_ms2`` (Wk),
    /// ``deflection_m`` and ``force_n`` (n x 4: FL, FR, RL, RR).
    #[pyo3(signature = (speed = 10.0, *, method = "dopri5", tolerance = 1e-5, step_ms = 1.0,
                        threads = None))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        speed: f64,
        method: &str,
        tolerance: f64,
        step_ms: f64,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let speed = truck::validate_speed("speed", speed).map_err(py_err)?;
        let params = sim_params(method, tolerance, step_ms, true)?;
        let truck = &self.truck;
        let gamma = GammaRmsSettings::default();
        let (report, run) = py
            .detach(|| -> Result<_, Error> {
                let (res, _) = with_pool(threads, || {
                    SimulateReport::compute(truck, speed, &params, &gamma)
                })?;
                Ok(res?)
            })
            .map_err(py_err)?;
        let d = json_to_py(py, &output::json(&report))?;
        let r = &run.response;
        let n = r.seat_accel_ms2.len();
        let t: Vec<f64> = (0..n).map(|k| k as f64 * r.dt_s).collect();
        d.set_item("time_s", t.into_pyarray(py))?;
        d.set_item("seat_accel_ms2", r.seat_accel_ms2.clone().into_pyarray(py))?;
        d.set_item("filtered_ms2", run.filtered_ms2.clone().into_pyarray(py))?;
        d.set_item("weighted_ms2", run.weighted_ms2.clone().into_pyarray(py))?;
        if let Some(w) = &r.wheels {
            let rows = |v: &[[f64; 4]]| {
                Array2::from_shape_fn((v.len(), 4), |(i, j)| v[i][j]).into_pyarray(py)
            };
            d.set_item("deflection_m", rows(&w.deflection_m))?;
            d.set_item("force_n", rows(&w.force_n))?;
        }
        Ok(d)
    }

    /// Static equilibrium and the heave / pitch / roll modes of the linearised truck, as
    /// ``tirelab modes --format json``: ``{"tire", "modal": {"equilibrium", "modes",
    /// "real_eigenvalues"}}``.
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let truck = &self.truck;
        let m = py.detach(|| truck.modes()).map_err(py_err)?;
        json_to_py(
            py,
            &output::json(&serde_json::json!({ "tire": truck.tires.name, "modal": m })),
        )
    }

    /// The tilt-table stability table [conv §9] (``tirelab::statics::stability``): the
    /// ``unladen`` case and, with a payload, ``laden-travel`` and ``laden-raised`` (lifted to
    /// ``lift_m``), each with its zero-tilt wheel loads ``loads_n``, ``lateral_lift_deg``,
    /// ``lateral_tip_deg`` and (laden) ``forward_tip_deg``. ``payload_kg`` defaults to the
    /// truck's own payload (0 when unladen); the truck's payload lends its geometry. A stiffness
    /// error effect scales the laws; a mast-mode effect cannot be placed (an ``InputError``).
    #[pyo3(signature = (payload_kg = None, lift_m = tirelab::statics::DEFAULT_LIFT_M))]
    fn stability<'py>(
        &self,
        py: Python<'py>,
        payload_kg: Option<f64>,
        lift_m: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = &self.truck;
        let kg = payload_kg.unwrap_or_else(|| t.vehicle.payload.map_or(0.0, |p| p.mass_kg));
        let s = py
            .detach(|| -> Result<_, Error> {
                let tires = tirelab::statics::static_tires(&t.tires, &t.effects)?;
                tirelab::statics::stability(&t.vehicle, &tires, kg, lift_m)
            })
            .map_err(py_err)?;
        json_to_py(py, &output::json(&s))
    }

    /// Rebuild a truck from its specification (what pickling ships).
    #[staticmethod]
    fn _from_state(tire_toml: &str, vehicle_toml: &str, effects_json: &str) -> PyResult<Self> {
        let set = TireSet::from_toml(tire_toml).map_err(|e| py_err(e.in_source("tire_toml")))?;
        let v =
            Vehicle::from_toml(vehicle_toml).map_err(|e| py_err(e.in_source("vehicle_toml")))?;
        let effects: Effects = serde_json::from_str(effects_json)
            .map_err(|e| arg_err("effects_json", effects_json, e.to_string()))?;
        Ok(PyTruck {
            truck: Truck::new(v, set).map_err(py_err)?.with_effects(effects),
        })
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, String, String))> {
        let t = &slf.get().truck;
        let effects = serde_json::to_string(&t.effects).expect("effects serialise");
        Ok((
            slf.get_type().getattr("_from_state")?,
            (tire_toml_exact(&t.tires), t.vehicle.to_toml(), effects),
        ))
    }

    fn __repr__(&self) -> String {
        let t = &self.truck;
        let mut s = format!(
            "Truck(tire={:?}, vehicle={:?}",
            t.tires.name, t.vehicle.name
        );
        if let Some(p) = t.vehicle.payload {
            s += &format!(", payload_kg={}", p.mass_kg);
        }
        if !t.effects.0.is_empty() {
            s += &format!(", effects={:?}", self.effects());
        }
        s + ")"
    }
}

/// What a `Problem` was built from, to rebuild it on another process.
#[derive(Clone)]
struct ProblemSource {
    study_path: PathBuf,
    run: String,
    payload_kg: Option<f64>,
    objective: Option<(String, Option<Vec<f64>>)>,
}

/// The design problem of one run of an optimisation study (``kind = "optimise"``): its design
/// space (normalised to [0, 1]^dim), constraints (enforced by projection onto the feasible set,
/// with Clarabel) and objective (mean γRMS by default), exactly as ``tirelab study`` scores it.
///
/// ``evaluate(X)`` scores a batch of rows in parallel with the interpreter lock released.
/// Pickles by its study file (an absolute path: workers need the same file system).
#[pyclass(frozen, module = "tirelab", name = "Problem")]
struct PyProblem {
    problem: LibProblem,
    source: ProblemSource,
    study: String,
}

impl PyProblem {
    fn build(src: ProblemSource) -> PyResult<Self> {
        let any = AnyStudy::load(&src.study_path).map_err(py_err)?;
        let AnyStudy::Optimise(study) = any else {
            return Err(py_err(
                LibInputError::new(
                    "kind",
                    "parametric",
                    "not an optimisation study: Problem needs kind = \"optimise\"",
                )
                .in_source(src.study_path.display().to_string()),
            ));
        };
        let names: Vec<&str> = study.runs.iter().map(|r| r.name.as_str()).collect();
        let run = study
            .runs
            .iter()
            .find(|r| r.name == src.run)
            .ok_or_else(|| {
                arg_err(
                    "run",
                    &src.run,
                    format!("no run of this name: expected one of {}", names.join(", ")),
                )
            })?;
        let mut problem = run.problem.clone();
        if src.payload_kg.is_some() {
            let v = laden(problem.vehicle.clone(), src.payload_kg)?;
            v.validate().map_err(py_err)?;
            // The problem's load cases set the payload of every evaluation: one case, this load.
            let kg = v.payload.map_or(0.0, |p| p.mass_kg);
            problem.vehicle = v;
            problem.load_cases = vec![tirelab::objective::LoadCase {
                name: if kg > 0.0 {
                    "laden".into()
                } else {
                    "unladen".into()
                },
                payload_kg: kg,
                weight: 1.0,
            }];
        }
        if let Some((name, weights)) = &src.objective {
            problem.objective =
                ObjectiveKind::parse(name, weights.as_deref(), problem.speeds_kmh.len())
                    .map_err(py_err)?;
        }
        Ok(PyProblem {
            problem,
            study: study.name.clone(),
            source: src,
        })
    }

    fn rows(&self, x: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec<f64>>> {
        let a = x.as_array();
        let d = self.problem.dim();
        if a.ncols() != d {
            return Err(arg_err(
                "X",
                format!("{} x {}", a.nrows(), a.ncols()),
                format!("expected n x {d}: one normalised design vector per row"),
            ));
        }
        let rows: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.to_vec()).collect();
        for (i, r) in rows.iter().enumerate() {
            if r.iter().any(|v| !v.is_finite()) {
                return Err(arg_err(
                    &format!("X[{i}]"),
                    format!("{r:?}"),
                    "must be finite",
                ));
            }
        }
        Ok(rows)
    }

    fn vector(&self, x: PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
        let v = x.as_array().to_vec();
        let d = self.problem.dim();
        if v.len() != d || v.iter().any(|x| !x.is_finite()) {
            return Err(arg_err(
                "x",
                format!("{v:?}"),
                format!("expected {d} finite normalised values"),
            ));
        }
        Ok(v)
    }
}

/// One scored row: projected point, distance, evaluation, feasibility of the proposed point.
type Scored = (Vec<f64>, f64, tirelab::objective::Evaluation, bool);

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
        let study_path = std::path::absolute(&path).unwrap_or(path.clone());
        let run = match run {
            Some(r) => r,
            None => match AnyStudy::load(&path).map_err(py_err)? {
                AnyStudy::Optimise(s) => s.runs[0].name.clone(),
                AnyStudy::Parametric(_) => String::new(),
            },
        };
        if weights.is_some() && objective.is_none() {
            return Err(arg_err(
                "weights",
                format!("{weights:?}"),
                "only with objective=\"weighted\"",
            ));
        }
        Self::build(ProblemSource {
            study_path,
            run,
            payload_kg,
            objective: objective.map(|o| (o, weights)),
        })
    }

    /// The same problem with ``payload_kg`` on the forks (``None``: unladen).
    #[pyo3(signature = (payload_kg))]
    fn with_payload(&self, payload_kg: Option<f64>) -> PyResult<Self> {
        Self::build(ProblemSource {
            payload_kg,
            ..self.source.clone()
        })
    }

    /// The same problem with another objective (``"mean"``, ``"max"``, ``"weighted"`` with one
    /// weight per speed, ``"en13059"``).
    #[pyo3(signature = (objective, weights = None))]
    fn with_objective(&self, objective: String, weights: Option<Vec<f64>>) -> PyResult<Self> {
        Self::build(ProblemSource {
            objective: Some((objective, weights)),
            ..self.source.clone()
        })
    }

    /// Number of design variables.
    #[getter]
    fn dim(&self) -> usize {
        self.problem.dim()
    }

    /// Name of the study.
    #[getter]
    fn study(&self) -> String {
        self.study.clone()
    }

    /// Name of the run of the study whose problem this is.
    #[getter]
    fn run(&self) -> String {
        self.source.run.clone()
    }

    /// Variable names, in the order of the normalised vector.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.problem
            .space
            .variables
            .iter()
            .map(|v| v.name.clone())
            .collect()
    }

    /// Variable units.
    #[getter]
    fn units(&self) -> Vec<String> {
        self.problem
            .space
            .variables
            .iter()
            .map(|v| v.unit.to_string())
            .collect()
    }

    /// Physical lower bounds of the variables (x = 0 maps to them).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.problem.space.variables.iter().map(|v| v.lo).collect();
        v.into_pyarray(py)
    }

    /// Physical upper bounds of the variables (x = 1 maps to them).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.problem.space.variables.iter().map(|v| v.hi).collect();
        v.into_pyarray(py)
    }

    /// Speeds of the objective (km/h).
    #[getter]
    fn speeds_kmh<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.problem.speeds_kmh.clone().into_pyarray(py)
    }

    /// The objective: ``"mean"``, ``"max"``, ``"weighted"`` or ``"en13059"``.
    #[getter]
    fn objective(&self) -> &'static str {
        match self.problem.objective {
            ObjectiveKind::Mean => "mean",
            ObjectiveKind::Max => "max",
            ObjectiveKind::Weighted(_) => "weighted",
            ObjectiveKind::En13059 => "en13059",
        }
    }

    /// Score a batch: ``X`` is n x dim, one normalised design vector per row (rows outside the
    /// feasible set or the unit box are projected onto it first, as the optimisers' driver
    /// does). Rows run in parallel on rayon with the interpreter lock released. Returns a dict
    /// of numpy arrays:
    ///
    /// * ``objective`` (n): the objective of the projected design (NaN if its simulation failed);
    /// * ``cost`` (n): what tirelab's optimisers minimise: objective + PROJECTION_PENALTY x
    ///   projection distance (FAILED_COST if the simulation failed) — hand it to Optuna, scipy
    ///   or pymoo as the objective;
    /// * ``projection_distance`` (n): distance of the row to the feasible set (normalised);
    /// * ``feasible`` (n, bool): the row itself satisfies every constraint and the box;
    /// * ``projected`` (n x dim): the designs actually simulated;
    /// * ``gamma_rms_ms2`` (n x speeds), ``mean_gamma_rms_ms2`` (n): per-speed and mean γRMS
    ///   (NaN for the ``en13059`` objective or a failure);
    /// * ``failed``: list of the failure messages (``None`` where the row succeeded);
    /// * ``objectives`` (n x objectives), only for a study with ``[[problem.objectives]]``: each
    ///   named objective as measured (maximised ones not negated; NaN on a failure) — for pymoo.
    #[pyo3(signature = (x, *, threads = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let rows = self.rows(&x)?;
        let problem = &self.problem;
        let scored: Vec<Scored> = py
            .detach(|| -> Result<Vec<Scored>, Error> {
                let (r, _) = with_pool(threads, || {
                    rows.par_iter()
                        .with_max_len(1)
                        .map(|row| -> Result<Scored, Error> {
                            let (p, distance) = problem.project(row)?;
                            let ev = problem.evaluate(&p);
                            let inside = row.iter().all(|v| (0.0..=1.0).contains(v));
                            let cert = problem.constraints.certify(
                                &problem.space.decode(row),
                                [0.0; 4],
                                [0.0; 4],
                            );
                            Ok((p, distance, ev, inside && cert.feasible))
                        })
                        .collect()
                })?;
                r
            })
            .map_err(py_err)?;
        let n = scored.len();
        let d = problem.dim();
        let ns = problem.speeds_kmh.len();
        let nan = f64::NAN;
        let objective: Vec<f64> = scored
            .iter()
            .map(|s| s.2.objective.unwrap_or(nan))
            .collect();
        let cost: Vec<f64> = scored
            .iter()
            .map(|s| {
                s.2.objective
                    .map_or(FAILED_COST, |o| o + PROJECTION_PENALTY * s.1)
            })
            .collect();
        let distance: Vec<f64> = scored.iter().map(|s| s.1).collect();
        let feasible: Vec<bool> = scored.iter().map(|s| s.3).collect();
        let projected = Array2::from_shape_fn((n, d), |(i, j)| scored[i].0[j]);
        let gamma = Array2::from_shape_fn((n, ns), |(i, j)| {
            scored[i].2.gamma_rms_ms2.get(j).copied().unwrap_or(nan)
        });
        let mean: Vec<f64> = scored
            .iter()
            .map(|s| s.2.mean_gamma_rms_ms2.unwrap_or(nan))
            .collect();
        let failed: Vec<Option<String>> = scored.iter().map(|s| s.2.failed.clone()).collect();
        let out = PyDict::new(py);
        out.set_item("objective", objective.into_pyarray(py))?;
        out.set_item("cost", cost.into_pyarray(py))?;
        out.set_item("projection_distance", distance.into_pyarray(py))?;
        out.set_item("feasible", feasible.into_pyarray(py))?;
        out.set_item("projected", projected.into_pyarray(py))?;
        out.set_item("gamma_rms_ms2", gamma.into_pyarray(py))?;
        out.set_item("mean_gamma_rms_ms2", mean.into_pyarray(py))?;
        out.set_item("failed", failed)?;
        let m = problem.objectives.len();
        if m > 0 {
            let objs = Array2::from_shape_fn((n, m), |(i, j)| {
                scored[i].2.objectives.get(j).copied().unwrap_or(nan)
            });
            out.set_item("objectives", objs.into_pyarray(py))?;
        }
        Ok(out)
    }

    /// ``evaluate(X)["cost"]``: one number per row, for optimisers that want only that.
    #[pyo3(signature = (x, *, threads = None))]
    fn cost<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.evaluate(py, x, threads)?.as_any().get_item("cost")
    }

    /// The cost of one normalised vector ``x`` (``scipy.optimize.minimize(problem, x0)``).
    fn __call__(&self, py: Python<'_>, x: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
        let v = self.vector(x)?;
        let problem = &self.problem;
        let (p, distance) = py.detach(|| problem.project(&v)).map_err(py_err)?;
        let ev = py.detach(|| problem.evaluate(&p));
        Ok(ev
            .objective
            .map_or(FAILED_COST, |o| o + PROJECTION_PENALTY * distance))
    }

    /// The feasible point nearest to ``x`` and its distance (Clarabel).
    fn project<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        let v = self.vector(x)?;
        let (p, d) = self.problem.project(&v).map_err(py_err)?;
        Ok((p.into_pyarray(py), d))
    }

    /// The physical design of a normalised vector (no projection): laws in the report's units
    /// (``front_cm``, ``rear_cm``: N/cm, N/cm², N/cm³) and dampings (N s/m).
    fn decode<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v = self.vector(x)?;
        json_to_py(py, &output::json(&self.problem.space.decode(&v)))
    }

    /// The truck of the design ``x`` after projection (what ``evaluate`` simulates for that
    /// row); ``project=False`` takes ``x`` as it is, e.g. a row of ``evaluate(X)["projected"]``
    /// (projecting it again would move it by the solver's tolerance).
    #[pyo3(signature = (x, *, project = true))]
    fn truck(&self, x: PyReadonlyArray1<'_, f64>, project: bool) -> PyResult<PyTruck> {
        let v = self.vector(x)?;
        let p = if project {
            self.problem.project(&v).map_err(py_err)?.0
        } else {
            v
        };
        Ok(PyTruck {
            truck: self.problem.truck(&self.problem.space.decode(&p)),
        })
    }

    #[staticmethod]
    #[pyo3(signature = (path, run, payload_kg, objective, weights))]
    fn _from_state(
        path: PathBuf,
        run: String,
        payload_kg: Option<f64>,
        objective: Option<String>,
        weights: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        Self::build(ProblemSource {
            study_path: path,
            run,
            payload_kg,
            objective: objective.map(|o| (o, weights)),
        })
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
        ),
    )> {
        let s = &slf.get().source;
        let (o, w) = match &s.objective {
            Some((o, w)) => (Some(o.clone()), w.clone()),
            None => (None, None),
        };
        Ok((
            slf.get_type().getattr("_from_state")?,
            (s.study_path.clone(), s.run.clone(), s.payload_kg, o, w),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem(study={:?}, run={:?}, dim={}, objective={:?})",
            self.study,
            self.source.run,
            self.problem.dim(),
            self.objective()
        )
    }
}

fn read_results<'py>(py: Python<'py>, dir: &Path) -> PyResult<Bound<'py, PyAny>> {
    let p = dir.join("results.json");
    let text = std::fs::read_to_string(&p).map_err(|e| py_err(Error::io(&p, e)))?;
    json_to_py(py, &text)
}

/// ``shard=(i, n)`` as ``--shard I/N``: checked by the CLI's rules, named ``shard``.
fn shard_arg(shard: Option<(u64, u64)>) -> PyResult<Option<Shard>> {
    shard
        .map(|(i, n)| {
            Shard::parse(&format!("{i}/{n}")).map_err(|e| {
                py_err(LibInputError {
                    field: "shard".into(),
                    value: format!("({i}, {n})"),
                    ..e
                })
            })
        })
        .transpose()
}

/// Run one shard into ``out`` (default ``results/<study>-shard-I-of-N``) as the CLI does, with
/// the interpreter lock released; what it did, as a dict.
fn run_shard<'py>(
    py: Python<'py>,
    target: &tirelab::shard::Target,
    shard: Shard,
    out: Option<PathBuf>,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let dir = out.unwrap_or_else(|| target.default_dir(shard));
    let r = py
        .detach(|| -> Result<tirelab::shard::ShardRun, Error> {
            let _lock = tirelab::fsutil::lock_dir(&dir)?;
            let (r, _) = with_pool(threads, || {
                tirelab::shard::run_shard(target, shard, &dir, progress)
            })?;
            r
        })
        .map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("study", target.name())?;
    d.set_item("kind", target.kind())?;
    d.set_item("shard", (r.shard.index, r.shard.count))?;
    d.set_item("items", r.total)?;
    d.set_item("assigned", r.assigned)?;
    d.set_item("ran", r.ran)?;
    d.set_item("skipped", r.skipped)?;
    d.set_item("journal", r.journal.display().to_string())?;
    d.set_item("wall_time_s", r.wall_time_s)?;
    Ok(d.into_any())
}

/// Run a study file exactly as ``tirelab study FILE --out OUT`` does (parametric or
/// optimisation; every output file written to ``out``, default ``results/<study name>``) and
/// return its parsed ``results.json``. ``resume``: optimisation studies continue from their
/// journals in ``out``.
///
/// ``shard=(i, n)`` runs only shard ``i`` of ``n`` (0-based) of the study's items, as
/// ``tirelab study FILE --shard I/N --out OUT`` (default ``results/<study>-shard-I-of-N``), and
/// returns what the shard did: ``items``, ``assigned``, ``ran``, ``skipped`` (journaled by an
/// earlier run of the shard), ``journal``, ``wall_time_s``. ``merge`` joins the shards.
#[pyfunction]
#[pyo3(signature = (path, out = None, *, shard = None, resume = false, progress = false,
                    method = "dopri5", tolerance = 1e-5, step_ms = 1.0, threads = None))]
#[allow(clippy::too_many_arguments)]
fn run_study<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    shard: Option<(u64, u64)>,
    resume: bool,
    progress: bool,
    method: &str,
    tolerance: f64,
    step_ms: f64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let shard = shard_arg(shard)?;
    let any = AnyStudy::load(&path).map_err(py_err)?;
    let sim = SimParams {
        contact_stats: false,
        ..sim_params(method, tolerance, step_ms, false)?
    };
    if let Some(shard) = shard {
        if resume {
            return Err(arg_err(
                "resume",
                true,
                "a shard always resumes from its journal: leave resume out",
            ));
        }
        let target = tirelab::shard::Target::Study { study: any, sim };
        return run_shard(py, &target, shard, out, threads, progress);
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(any.name()));
    py.detach(|| -> Result<(), Error> {
        // One run per output folder, as on the command line.
        let _lock = tirelab::fsutil::lock_dir(&dir)?;
        match any {
            AnyStudy::Parametric(study) => {
                let opts = tirelab::study::run::RunOptions {
                    sim,
                    progress,
                    ..Default::default()
                };
                let (res, _) = with_pool(threads, || tirelab::study::run::run(&study, &opts))?;
                tirelab::report::write_study(&study, &res?, &dir)?;
            }
            AnyStudy::Optimise(study) => {
                let (res, _) = with_pool(threads, || {
                    tirelab::study::optimise::run(&study, &dir, resume, progress)
                })?;
                let (res, tires) = res?;
                tirelab::report::write_optimise(&res, &tires, &dir)?;
            }
        }
        Ok(())
    })
    .map_err(py_err)?;
    read_results(py, &dir)
}

/// Run the discrepancy workflow on a measurement set folder exactly as
/// ``tirelab discrepancy DIR --out OUT`` does (default ``results/discrepancy-<folder>``) and
/// return its parsed ``results.json`` (``named_effect``, ``verdict``, ``ranking``,
/// ``effects``...). The augmented model file is written next to it. ``run_speeds`` is
/// ``--run-speeds``: ``"simulated"`` (default), ``"corrected"`` or ``"nominal"``.
#[pyfunction]
#[pyo3(signature = (path, out = None, *, no_traces = false, seed = 1, threads = None, run_speeds = "simulated"))]
fn discrepancy<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    no_traces: bool,
    seed: u64,
    threads: Option<usize>,
    run_speeds: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let run_speeds = tirelab::discrepancy::RunSpeeds::parse(run_speeds).ok_or_else(|| {
        arg_err(
            "run_speeds",
            run_speeds,
            format!(
                "expected one of {}",
                tirelab::discrepancy::RunSpeeds::NAMES.join(", ")
            ),
        )
    })?;
    let name = path
        .file_name()
        .map_or("set".to_string(), |n| n.to_string_lossy().into_owned());
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(format!("discrepancy-{name}")));
    py.detach(|| -> Result<(), Error> {
        let set = tirelab::discrepancy::measured::MeasuredSet::load(&path)?;
        let _lock = tirelab::fsutil::lock_dir(&dir)?;
        let opts = tirelab::discrepancy::Options {
            use_traces: !no_traces,
            seed,
            run_speeds,
            ..Default::default()
        };
        let t0 = Instant::now();
        let (res, _) = with_pool(threads, || tirelab::discrepancy::run(&set, &opts))?;
        let res = res?;
        tirelab::report::write_discrepancy(&set, &res, &dir, t0.elapsed().as_secs_f64())?;
        Ok(())
    })
    .map_err(py_err)?;
    read_results(py, &dir)
}

/// The global sensitivity of an optimisation study's objective, exactly as ``tirelab
/// sensitivity STUDY --out OUT`` (default ``results/sensitivity-<study>``): Sobol indices
/// (``samples`` N, a power of two) or Morris screening (``trajectories``, ``levels``), over the
/// box or ``around`` a design (``reference``, ``centre``, a tire set) within ``radius``. Writes
/// ``sensitivity.json`` and ``sensitivity.svg`` and returns the parsed ``sensitivity.json``.
///
/// ``shard=(i, n)`` evaluates only shard ``i`` of ``n`` of the design's sample blocks, as
/// ``--shard I/N`` (default ``results/sensitivity-<study>-shard-I-of-N``), and returns what the
/// shard did (as ``run_study`` with ``shard``); ``merge`` joins the shards.
#[pyfunction]
#[pyo3(signature = (path, out = None, *, method = "sobol", samples = 64, seed = 1,
                    bootstrap = 1000, trajectories = 10, levels = 4, around = None, radius = None,
                    run = None, shard = None, progress = false, threads = None))]
#[allow(clippy::too_many_arguments)]
fn sensitivity<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    method: &str,
    samples: usize,
    seed: u32,
    bootstrap: usize,
    trajectories: usize,
    levels: usize,
    around: Option<String>,
    radius: Option<f64>,
    run: Option<String>,
    shard: Option<(u64, u64)>,
    progress: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    use tirelab::sensitivity::{self, problem, Method as SaMethod, Settings};
    let shard = shard_arg(shard)?;
    let settings = Settings {
        method: SaMethod::parse("method", method).map_err(py_err)?,
        samples,
        seed,
        bootstrap,
        trajectories,
        levels,
    };
    let study = match AnyStudy::load(&path).map_err(py_err)? {
        AnyStudy::Optimise(s) => s,
        AnyStudy::Parametric(s) => {
            return Err(py_err(
                LibInputError::new(
                    "kind",
                    "parametric",
                    format!(
                        "study {} has no design variables: sensitivity needs an optimisation study (kind = \"optimise\")",
                        s.name
                    ),
                )
                .in_source(path.display().to_string()),
            ))
        }
    };
    let opts = problem::Options {
        settings,
        run,
        around,
        radius,
        progress,
    };
    let prepared = problem::Prepared::new(&study, &opts).map_err(py_err)?;
    if let Some(shard) = shard {
        let target = tirelab::shard::Target::Sensitivity(Box::new(prepared));
        return run_shard(py, &target, shard, out, threads, progress);
    }
    let dir = out.unwrap_or_else(|| problem::default_dir(&study));
    let text = py
        .detach(|| -> Result<String, Error> {
            let _lock = tirelab::fsutil::lock_dir(&dir)?;
            let (res, _) = with_pool(threads, || problem::run(&study, &opts))?;
            let (report, _) = res?;
            sensitivity::output::write(&report, &dir)?;
            Ok(sensitivity::output::to_json(&report))
        })
        .map_err(py_err)?;
    json_to_py(py, &text)
}

/// Merge shard folders exactly as ``tirelab merge DIR... --out OUT`` does: it checks that they
/// are the shards of one study or analysis (the same fingerprint), each once, every item
/// present, writes the outputs of an unsharded run into ``out`` and returns the parsed
/// ``results.json`` (a study's; the same as unsharded apart from its timing) or
/// ``sensitivity.json`` (an analysis's; the same bytes).
#[pyfunction]
#[pyo3(signature = (dirs, out))]
fn merge<'py>(py: Python<'py>, dirs: Vec<PathBuf>, out: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let m = py
        .detach(|| tirelab::shard::merge(&dirs, &out))
        .map_err(py_err)?;
    match &m.sensitivity {
        Some(r) => json_to_py(py, &tirelab::sensitivity::output::to_json(r)),
        None => read_results(py, &out),
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyTruck>()?;
    m.add_class::<PyProblem>()?;
    m.add_function(wrap_pyfunction!(run_study, m)?)?;
    m.add_function(wrap_pyfunction!(discrepancy, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add("InputError", py.get_type::<exc::InputError>())?;
    m.add("SimulationError", py.get_type::<exc::SimulationError>())?;
    m.add("BUILTIN_TIRE_SETS", BUILTIN_TIRE_SETS.to_vec())?;
    m.add("PROJECTION_PENALTY", PROJECTION_PENALTY)?;
    m.add("FAILED_COST", FAILED_COST)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
