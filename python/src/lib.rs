//! Python bindings of tirelab: a thin translation of keyword arguments into the requests of
//! the application layer (`tirelab::app`), which the `tirelab` CLI calls too. No physics here: every number comes from the `tirelab` crate, the JSON
//! results are the CLI's own serialisations, and every error is the library's, with the CLI's
//! one-line message.
//!
//! Long calls run with the interpreter lock released (`Python::detach`), on rayon: one
//! `Problem.evaluate` batch projects and scores its rows in parallel, and other Python threads
//! keep running meanwhile.

mod problem;
mod runs;
mod truck;

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyString;

use tirelab::app::simulate::Speeds;
use tirelab::app::{self, Front, Integrator, Numerics};
use tirelab::error::{Error, InputError as LibInputError};
use tirelab::optimise::{FAILED_COST, PROJECTION_PENALTY};
use tirelab::tire::BUILTIN_TIRE_SETS;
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

/// Run `work` with the interpreter lock released, and stop it on Ctrl-C. The work runs on its
/// own thread while this one waits, checking Python's signals every 50 ms (a signal handler runs
/// only on the main thread, holding the lock): on `KeyboardInterrupt` it asks the library to
/// stop (`tirelab::cancel`, checked between work items, so journals stay consistent and a study
/// can be resumed), waits for the work to stop and raises the library's message (what was
/// interrupted, how to resume it). The request is process-wide: a Ctrl-C stops every
/// cooperative call running in the process.
fn interruptible<T: Send, E: Into<Error> + Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, E> + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let handle = s.spawn(work);
        let joined = loop {
            if handle.is_finished() {
                break py.detach(|| handle.join());
            }
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(50)));
            if let Err(signal) = py.check_signals() {
                tirelab::cancel::request();
                let joined = py.detach(|| handle.join());
                tirelab::cancel::reset();
                return match joined {
                    Ok(Err(e)) => Err(py_err(e)),
                    // Finished before it saw the request: the interrupt still stands.
                    Ok(Ok(_)) => Err(signal),
                    Err(panic) => std::panic::resume_unwind(panic),
                };
            }
        };
        match joined {
            Ok(r) => r.map_err(py_err),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// The front end every request of this binding names: messages spell keyword arguments.
const FRONT: Front = Front::Python;

/// Numerics from the keyword arguments of a simulating call.
fn numerics(
    method: &str,
    tolerance: f64,
    step_ms: f64,
    threads: Option<i64>,
) -> PyResult<Numerics> {
    Ok(Numerics {
        method: Integrator::parse(FRONT, "method", method).map_err(py_err)?,
        tolerance,
        step_ms,
        threads,
    })
}

/// The application layer's warnings as Python `UserWarning`s.
fn warn(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    for w in warnings {
        let c = std::ffi::CString::new(w.as_str()).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<pyo3::exceptions::PyUserWarning>(), &c, 1)?;
    }
    Ok(())
}

/// Parse JSON text (one of the library's serialisations) into Python objects.
fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Speeds as the CLI's `--speeds` text (`"2:15:1"`, `"5,7.5,10"`) or a sequence of numbers
/// (a list, a tuple, a numpy array of any real dtype), checked by the application layer.
fn speeds_arg(speeds: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let s = if let Ok(s) = speeds.cast::<PyString>() {
        Speeds::Text(s.extract()?)
    } else {
        Speeds::List(float_list(speeds, "speeds")?)
    };
    s.resolve(FRONT, "speeds").map_err(py_err)
}

/// A sequence of real numbers as `Vec<f64>` (ints and numpy scalars of any real dtype too).
fn float_list(v: &Bound<'_, PyAny>, key: &str) -> PyResult<Vec<f64>> {
    let np = v.py().import("numpy")?;
    let bad = || {
        arg_err(
            key,
            v.repr().map(|r| r.to_string()).unwrap_or_default(),
            "expected a sequence of real numbers",
        )
    };
    let a = np
        .call_method1("asarray", (v, "float64"))
        .map_err(|_| bad())?;
    if a.getattr("ndim")?.extract::<usize>()? != 1 {
        return Err(bad());
    }
    a.call_method0("tolist")?.extract().map_err(|_| bad())
}

/// `vehicle` carrying `payload_kg` as the CLI's `--payload-kg` puts it on; unladen for `None`.
fn laden(vehicle: Vehicle, payload_kg: Option<f64>) -> PyResult<Vehicle> {
    match payload_kg {
        Some(kg) => app::truck::laden(FRONT, vehicle, kg).map_err(py_err),
        None => Ok(vehicle.with_payload(None)),
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<truck::PyTruck>()?;
    m.add_class::<problem::PyProblem>()?;
    m.add_function(wrap_pyfunction!(runs::run_study, m)?)?;
    m.add_function(wrap_pyfunction!(runs::discrepancy, m)?)?;
    m.add_function(wrap_pyfunction!(runs::sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(runs::merge, m)?)?;
    m.add_function(wrap_pyfunction!(runs::report, m)?)?;
    m.add("InputError", py.get_type::<exc::InputError>())?;
    m.add("SimulationError", py.get_type::<exc::SimulationError>())?;
    m.add("BUILTIN_TIRE_SETS", BUILTIN_TIRE_SETS.to_vec())?;
    m.add("PROJECTION_PENALTY", PROJECTION_PENALTY)?;
    m.add("FAILED_COST", FAILED_COST)?;
    m.add(
        "INFEASIBLE_COST",
        tirelab::optimise::feasibility::INFEASIBLE_COST,
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
