//! The module functions: studies (whole or sharded), discrepancy, sensitivity, merge, report.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::types::PyDict;

use tirelab::app::discrepancy::DiscrepancyRequest;
use tirelab::app::sensitivity::{SensitivityOutcome, SensitivityRequest};
use tirelab::app::study::{ShardArg, ShardRequest, StudyOutcome, StudyRequest};
use tirelab::app::{self, Numerics};
use tirelab::error::Error;

use crate::{interruptible, json_to_py, numerics, py_err, warn, FRONT};

fn read_results<'py>(py: Python<'py>, dir: &Path) -> PyResult<Bound<'py, PyAny>> {
    let p = dir.join("results.json");
    let text = std::fs::read_to_string(&p).map_err(|e| py_err(Error::io(&p, e)))?;
    json_to_py(py, &text)
}

/// ``shard=(i, n)`` and ``shard_count`` as the request's shard options.
fn shard_request(shard: Option<(i64, i64)>, shard_count: Option<i64>) -> ShardRequest {
    ShardRequest {
        shard: shard.map(|(i, n)| ShardArg::Pair(i, n)),
        shard_count,
    }
}

/// What a shard did, as a dict.
fn shard_dict<'py>(py: Python<'py>, out: &StudyOutcome) -> PyResult<Bound<'py, PyAny>> {
    let StudyOutcome::Shard { target, run: r, .. } = out else {
        unreachable!("a shard outcome")
    };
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
/// earlier run of the shard), ``journal``, ``wall_time_s``. ``merge`` joins the shards. Inside
/// a Slurm array task or a Kubernetes Indexed Job (with ``shard_count``) the task's own shard
/// runs, as on the command line.
#[pyfunction]
#[pyo3(signature = (path, out = None, *, shard = None, shard_count = None, resume = false,
                    progress = false, method = "dopri5", tolerance = 1e-5, step_ms = 1.0,
                    threads = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_study<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    shard: Option<(i64, i64)>,
    shard_count: Option<i64>,
    resume: bool,
    progress: bool,
    method: &str,
    tolerance: f64,
    step_ms: f64,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let req = StudyRequest {
        front: FRONT,
        file: path,
        out,
        check: false,
        resume,
        shard: shard_request(shard, shard_count),
        numerics: numerics(method, tolerance, step_ms, threads)?,
        progress,
    };
    let mut warnings = vec![];
    let res = interruptible(py, || app::study::study(&req, &mut warnings));
    warn(py, &warnings)?;
    match res? {
        s @ StudyOutcome::Shard { .. } => shard_dict(py, &s),
        StudyOutcome::Parametric { dir, .. }
        | StudyOutcome::Optimise { dir, .. }
        | StudyOutcome::Shift { dir, .. } => read_results(py, &dir),
        StudyOutcome::Checked { .. } => unreachable!("check is false"),
    }
}

/// Run the discrepancy workflow on a measurement set folder exactly as
/// ``tirelab discrepancy DIR --out OUT`` does (default ``results/discrepancy-<folder>``) and
/// return its parsed ``results.json`` (``named_effect``, ``verdict``, ``ranking``,
/// ``effects``...). The augmented model file is written next to it. ``run_speeds`` is
/// ``--run-speeds``: ``"simulated"`` (default), ``"corrected"`` or ``"nominal"``.
#[pyfunction]
#[pyo3(signature = (path, out = None, *, no_traces = false, seed = 1, threads = None, run_speeds = "simulated"))]
pub(crate) fn discrepancy<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    no_traces: bool,
    seed: u64,
    threads: Option<i64>,
    run_speeds: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let req = DiscrepancyRequest {
        front: FRONT,
        dir: path,
        out,
        use_traces: !no_traces,
        run_speeds: app::discrepancy::run_speeds(FRONT, run_speeds).map_err(py_err)?,
        seed,
        numerics: Numerics {
            threads,
            ..Numerics::default()
        },
        progress: false,
    };
    let out = interruptible(py, || app::discrepancy::discrepancy(&req))?;
    warn(py, &out.warnings)?;
    read_results(py, &out.dir)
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
                    run = None, shard = None, shard_count = None, progress = false,
                    threads = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sensitivity<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    method: &str,
    samples: i64,
    seed: i64,
    bootstrap: i64,
    trajectories: i64,
    levels: i64,
    around: Option<String>,
    radius: Option<f64>,
    run: Option<String>,
    shard: Option<(i64, i64)>,
    shard_count: Option<i64>,
    progress: bool,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let req = SensitivityRequest {
        front: FRONT,
        file: path,
        method: tirelab::sensitivity::Method::parse("method", method).map_err(py_err)?,
        samples,
        seed,
        bootstrap,
        trajectories,
        levels,
        around,
        radius,
        run,
        out,
        shard: shard_request(shard, shard_count),
        numerics: Numerics {
            threads,
            ..Numerics::default()
        },
        progress,
    };
    let mut warnings = vec![];
    let res = interruptible(py, || app::sensitivity::sensitivity(&req, &mut warnings));
    warn(py, &warnings)?;
    match res? {
        SensitivityOutcome::Shard(s) => shard_dict(py, &s),
        SensitivityOutcome::Report { report, .. } => {
            json_to_py(py, &tirelab::sensitivity::output::to_json(&report))
        }
    }
}

/// Write ``report.html`` again from a finished (or merged) results folder, exactly as
/// ``tirelab report DIR`` does, without simulating; returns the page's path.
#[pyfunction]
#[pyo3(signature = (dir))]
pub(crate) fn report(py: Python<'_>, dir: PathBuf) -> PyResult<String> {
    py.detach(|| app::report::report(FRONT, &dir))
        .map(|p| p.display().to_string())
        .map_err(py_err)
}

/// Merge shard folders exactly as ``tirelab merge DIR... --out OUT`` does: it checks that they
/// are the shards of one study or analysis (the same fingerprint), each once, every item
/// present, writes the outputs of an unsharded run into ``out`` and returns the parsed
/// ``results.json`` (a study's; the same as unsharded apart from its timing) or
/// ``sensitivity.json`` (an analysis's; the same bytes).
#[pyfunction]
#[pyo3(signature = (dirs, out))]
pub(crate) fn merge<'py>(
    py: Python<'py>,
    dirs: Vec<PathBuf>,
    out: PathBuf,
) -> PyResult<Bound<'py, PyAny>> {
    let m = py
        .detach(|| app::study::merge(&dirs, &out))
        .map_err(py_err)?;
    match &m.sensitivity {
        Some(r) => json_to_py(py, &tirelab::sensitivity::output::to_json(r)),
        None => read_results(py, &out),
    }
}
