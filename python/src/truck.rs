//! The `Truck` class: a validated truck, its sweeps, runs, modes and stability.

use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use std::path::PathBuf;

use tirelab::app;
use tirelab::effects::Effects;
use tirelab::output;
use tirelab::tire::{LoadLawSpec, TireSet};
use tirelab::truck::{self, Truck};
use tirelab::vehicle::Vehicle;

use crate::{arg_err, json_to_py, laden, numerics, py_err, speeds_arg, warn, FRONT};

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
pub(crate) struct PyTruck {
    pub(crate) truck: Truck,
}

#[pymethods]
impl PyTruck {
    /// The KOMATSU FD20 on a built-in tire set (``"pneumatic"``, ``"solid"`` or ``"mixed"``),
    /// optionally carrying ``payload_kg`` on the forks in the travel position (docs/model.md#payload).
    #[staticmethod]
    #[pyo3(signature = (name = "pneumatic", *, payload_kg = None))]
    fn builtin(name: &str, payload_kg: Option<f64>) -> PyResult<Self> {
        let set = app::truck::builtin_tires(FRONT, "name", name).map_err(py_err)?;
        let vehicle = laden(Vehicle::fd20(), payload_kg)?;
        Ok(PyTruck {
            truck: Truck::new(vehicle, set).map_err(py_err)?,
        })
    }

    /// A truck as the CLI's ``--tire``, ``--vehicle``, ``--model`` and ``--damping*`` flags
    /// build it: ``tire`` is a built-in name or a tire-set TOML path, ``vehicle`` is ``"fd20"``
    /// or a vehicle TOML path, ``model`` a model file (it replaces both, so it is refused beside
    /// either; the defaults are ``"pneumatic"`` and ``"fd20"``). ``payload_kg`` puts a
    /// load on the forks in the travel position (docs/model.md#payload), as ``--payload-kg``: with the vehicle
    /// file's ``[payload]`` geometry if it has one, else the rated-load cube; 0 unladen.
    #[staticmethod]
    #[pyo3(signature = (*, tire = None, vehicle = None, model = None, payload_kg = None,
                        damping = None, damping_front = None, damping_rear = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_files(
        tire: Option<&str>,
        vehicle: Option<&str>,
        model: Option<PathBuf>,
        payload_kg: Option<f64>,
        damping: Option<f64>,
        damping_front: Option<f64>,
        damping_rear: Option<f64>,
    ) -> PyResult<Self> {
        let req = app::truck::TruckRequest {
            tire: tire.map(str::to_string),
            vehicle: vehicle.map(str::to_string),
            model,
            damping,
            damping_front,
            damping_rear,
            payload_kg,
            lift_m: None,
        };
        Ok(PyTruck {
            truck: req.build(FRONT).map_err(py_err)?,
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
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let speeds = match speeds {
            Some(s) => speeds_arg(s)?,
            None => truck::default_speeds(),
        };
        let num = numerics(method, tolerance, step_ms, threads)?;
        let truck = &self.truck;
        let out = py
            .detach(|| app::simulate::sweep_truck(FRONT, truck, &speeds, &num, &|| {}))
            .map_err(py_err)?;
        warn(py, &out.warnings)?;
        let report = &out.reports[0];
        let d = json_to_py(py, &output::sweep_json(std::slice::from_ref(report)))?;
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
        threads: Option<i64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let speed = truck::validate_speed("speed", speed).map_err(py_err)?;
        let num = numerics(method, tolerance, step_ms, threads)?;
        let truck = self.truck.clone();
        let out = py
            .detach(|| app::simulate::simulate_truck(FRONT, truck, speed, &num, true))
            .map_err(py_err)?;
        warn(py, &out.warnings)?;
        let (report, run) = (&out.report, &out.run);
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

    /// The tilt-table stability table (docs/model.md#stability) (``tirelab::statics::stability``): the
    /// ``unladen`` case and, with a payload, ``laden-travel`` and ``laden-raised`` (lifted to
    /// ``lift_m``), each with its zero-tilt wheel loads ``loads_n``, ``lateral_lift_deg``,
    /// ``lateral_tip_deg`` and (laden) ``forward_tip_deg``. ``payload_kg`` defaults to the
    /// truck's own payload (0 when unladen); the truck's payload lends its geometry. ``lift_m``
    /// defaults to 3.0 and is refused without a payload (there is no raised case). A stiffness
    /// error effect scales the laws; a mast-mode effect cannot be placed (an ``InputError``).
    #[pyo3(signature = (payload_kg = None, lift_m = None))]
    fn stability<'py>(
        &self,
        py: Python<'py>,
        payload_kg: Option<f64>,
        lift_m: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = &self.truck;
        let s = py
            .detach(|| app::statics::truck_stability(FRONT, t, payload_kg, lift_m))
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
