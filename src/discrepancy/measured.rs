//! Measurement sets (a folder): `measured.toml`, `gamma_rms.csv` and optional `traces/`. The
//! format is fixed (other tools write it); everything is read and checked before anything is
//! used, and every error names the file and the line.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::criteria::{self, GammaRmsSettings};
use crate::error::{Error, InputError};
use crate::limits;
use crate::model_file::{resolve_tires, resolve_vehicle};
use crate::tire::TireSet;
use crate::vehicle::Vehicle;

#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawMeasured {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire_file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle_file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_ms2: Option<f64>,
    #[serde(default)]
    pub description: String,
}

/// One measured run's time history.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub file: String,
    pub speed_kmh: f64,
    pub run: Option<u32>,
    pub dt_s: f64,
    /// The first sample's time (arbitrary origin).
    pub t0_s: f64,
    /// Raw dynamic seat-base acceleration (m/s², gravity removed).
    pub accel_ms2: Vec<f64>,
}

impl Trace {
    /// γRMS by the model's own processing (10 Hz zero-phase low-pass at the trace's rate, max
    /// 1-s moving RMS).
    pub fn gamma_rms(&self) -> f64 {
        criteria::gamma_rms(&self.accel_ms2, self.dt_s, &GammaRmsSettings::default()).0
    }
}

/// A validated measurement set: every row and sample within [`crate::limits`]'s ranges, at
/// least [`limits::MIN_DISTINCT_SPEEDS`] distinct speeds, every trace at a speed of
/// `gamma_rms.csv`.
#[derive(Debug, Clone)]
pub struct MeasuredSet {
    pub dir: PathBuf,
    pub raw: RawMeasured,
    pub tire_source: String,
    pub tires: TireSet,
    pub vehicle: Vehicle,
    pub noise_ms2: Option<f64>,
    /// (speed km/h, γRMS m/s²) rows of `gamma_rms.csv`, in file order.
    pub rows: Vec<(f64, f64)>,
    pub traces: Vec<Trace>,
}

fn err(file: &Path, line: usize, what: &str, reason: impl Into<String>) -> Error {
    InputError::new(format!("line {line}"), what, reason)
        .in_source(file.display().to_string())
        .into()
}

fn number(file: &Path, line: usize, cell: &str, name: &str) -> Result<f64, Error> {
    let v: f64 = cell
        .trim()
        .parse()
        .map_err(|_| err(file, line, cell.trim(), format!("{name}: not a number")))?;
    if !v.is_finite() {
        return Err(err(
            file,
            line,
            cell.trim(),
            format!("{name}: must be a finite number"),
        ));
    }
    Ok(v)
}

/// A number as an error shows it: exponent form when very large or small (`1e300`, not 301
/// digits).
fn shown(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-6..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

fn speed_ok(file: &Path, line: usize, v: f64) -> Result<f64, Error> {
    limits::SPEED_KMH
        .check("speed_kmh", v)
        .map_err(|e| err(file, line, &shown(v), format!("speed_kmh {}", e.reason)))
}

/// Parse a trace file name: `<speed>kmh.csv` or `<speed>kmh_<run>.csv`.
pub fn parse_trace_name(name: &str) -> Option<(f64, Option<u32>)> {
    let stem = name.strip_suffix(".csv")?;
    let (speed, run) = match stem.split_once("kmh") {
        Some((s, "")) => (s, None),
        Some((s, r)) => (s, Some(r.strip_prefix('_')?.parse::<u32>().ok()?)),
        None => return None,
    };
    let v: f64 = speed.parse().ok()?;
    v.is_finite().then_some((v, run))
}

/// Read a two-column numeric CSV with the exact header `a,b`: the (line number, a, b) rows,
/// blank lines skipped; every cell must be a finite number.
fn read_two_columns(path: &Path, a: &str, b: &str) -> Result<Vec<(usize, f64, f64)>, Error> {
    let header = format!("{a},{b}");
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim() == header => {}
        Some((_, h)) => {
            return Err(err(
                path,
                1,
                h.trim(),
                format!("the header must be {header}"),
            ))
        }
        None => return Err(err(path, 1, "", "empty file")),
    }
    let mut rows = vec![];
    for (i, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = l.split(',').collect();
        if cells.len() != 2 {
            return Err(err(
                path,
                i + 1,
                l.trim(),
                format!("expected two columns {header}"),
            ));
        }
        rows.push((
            i + 1,
            number(path, i + 1, cells[0], a)?,
            number(path, i + 1, cells[1], b)?,
        ));
    }
    Ok(rows)
}

fn read_trace(path: &Path, name: &str) -> Result<Trace, Error> {
    let (speed, run) = parse_trace_name(name).ok_or_else(|| {
        InputError::new(
            "file name",
            name,
            "trace files are named <speed>kmh.csv or <speed>kmh_<run>.csv",
        )
        .in_source(path.display().to_string())
    })?;
    let speed = speed_ok(path, 1, speed)?;
    let rows = read_two_columns(path, "time_s", "accel_ms2")?;
    if rows.len() < 200 {
        return Err(err(
            path,
            rows.last().map_or(1, |r| r.0),
            &format!("{} samples", rows.len()),
            "a trace needs at least 200 samples",
        ));
    }
    for &(line, _, a) in &rows {
        limits::TRACE_ACCEL_MS2
            .check("accel_ms2", a)
            .map_err(|e| err(path, line, &shown(a), format!("accel_ms2 {}", e.reason)))?;
    }
    let t: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let a: Vec<f64> = rows.iter().map(|r| r.2).collect();
    let span = t[t.len() - 1] - t[0];
    let dt = span / (t.len() - 1) as f64;
    for k in 1..t.len() {
        let d = t[k] - t[k - 1];
        if d <= 0.0 {
            return Err(err(
                path,
                rows[k].0,
                &shown(t[k]),
                "time must increase strictly",
            ));
        }
        if (d - dt).abs() > 1e-3 * dt + 1e-9 {
            return Err(err(
                path,
                rows[k].0,
                &shown(t[k]),
                format!("non-uniform sampling (step {d} s, mean {dt} s)"),
            ));
        }
    }
    let rate = 1.0 / dt;
    let (lo, hi) = (limits::TRACE_RATE_HZ.lo, limits::TRACE_RATE_HZ.hi);
    if !(lo - 1e-6..=hi + 1e-6).contains(&rate) {
        return Err(err(
            path,
            2,
            &format!("{rate:.1} Hz"),
            format!(
                "the sampling rate must be in [{lo}, {hi}] Hz ({})",
                limits::TRACE_RATE_HZ.reason
            ),
        ));
    }
    // The span of n samples is (n - 1) dt; the trace covers n dt of signal.
    let duration = span + dt;
    if duration < limits::MIN_TRACE_DURATION_S {
        return Err(InputError::new(
            "duration",
            format!("{duration:.3} s ({} samples)", t.len()),
            format!(
                "a trace must last at least {} s (the 1-s γRMS window plus the 0.3-s lead of the spectral window)",
                limits::MIN_TRACE_DURATION_S
            ),
        )
        .in_source(path.display().to_string())
        .into());
    }
    Ok(Trace {
        file: name.to_string(),
        speed_kmh: speed,
        run,
        dt_s: dt,
        t0_s: t[0],
        accel_ms2: a,
    })
}

impl MeasuredSet {
    /// Read and validate a measurement set folder.
    pub fn load(dir: &Path) -> Result<MeasuredSet, Error> {
        let mt = dir.join("measured.toml");
        let text = std::fs::read_to_string(&mt).map_err(|e| Error::io(&mt, e))?;
        let src = mt.display().to_string();
        let raw: RawMeasured = crate::toml_util::parse(&text).map_err(|e| e.in_source(&src))?;
        let (tire_source, tires) =
            resolve_tires(raw.tire.as_deref(), raw.tire_file.as_deref(), dir, &src)?;
        let vehicle = resolve_vehicle(raw.vehicle_file.as_deref(), dir, &src)?;
        crate::truck::Truck::new(vehicle.clone(), tires.clone()).map_err(|e| e.in_source(&src))?;
        if let Some(n) = raw.noise_ms2 {
            limits::NOISE_MS2
                .check("noise_ms2", n)
                .map_err(|e| e.in_source(&src))?;
        }
        let gp = dir.join("gamma_rms.csv");
        let mut rows = vec![];
        for (line, v, g) in read_two_columns(&gp, "speed_kmh", "gamma_rms_ms2")? {
            let v = speed_ok(&gp, line, v)?;
            limits::GAMMA_RMS_MS2
                .check("gamma_rms_ms2", g)
                .map_err(|e| err(&gp, line, &shown(g), format!("gamma_rms_ms2 {}", e.reason)))?;
            rows.push((v, g));
        }
        let mut distinct: Vec<f64> = rows.iter().map(|r| r.0).collect();
        distinct.sort_by(|a, b| a.total_cmp(b));
        distinct.dedup();
        if distinct.len() < limits::MIN_DISTINCT_SPEEDS {
            let listed: Vec<String> = distinct.iter().map(|v| v.to_string()).collect();
            return Err(InputError::new(
                "speed_kmh",
                format!("{} distinct speed(s) [{}] km/h", distinct.len(), listed.join(", ")),
                format!(
                    "a measurement set needs at least {} distinct speeds: the workflow holds out every 3rd speed from the second and fits the others, so both fitted and held-out speeds exist",
                    limits::MIN_DISTINCT_SPEEDS
                ),
            )
            .in_source(gp.display().to_string())
            .into());
        }
        let mut traces = vec![];
        let td = dir.join("traces");
        if td.is_dir() {
            let mut names: Vec<String> = std::fs::read_dir(&td)
                .map_err(|e| Error::io(&td, e))?
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".csv"))
                .collect();
            names.sort();
            for n in &names {
                let t = read_trace(&td.join(n), n)?;
                if !distinct.contains(&t.speed_kmh) {
                    return Err(InputError::new(
                        "speed",
                        format!("{} km/h", t.speed_kmh),
                        format!(
                            "no row of gamma_rms.csv at this speed (measured speeds: {} km/h)",
                            distinct
                                .iter()
                                .map(|v| v.to_string())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                    .in_source(td.join(n).display().to_string())
                    .into());
                }
                if let Some(o) = traces
                    .iter()
                    .find(|o: &&Trace| o.speed_kmh == t.speed_kmh && o.run == t.run)
                {
                    return Err(InputError::new(
                        "traces",
                        n,
                        format!("duplicate trace name: {} is the same run", o.file),
                    )
                    .in_source(td.display().to_string())
                    .into());
                }
                traces.push(t);
            }
        }
        Ok(MeasuredSet {
            dir: dir.to_path_buf(),
            noise_ms2: raw.noise_ms2,
            raw,
            tire_source,
            tires,
            vehicle,
            rows,
            traces,
        })
    }

    /// The distinct measured speeds, sorted.
    pub fn speeds(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.rows.iter().map(|r| r.0).collect();
        v.sort_by(|a, b| a.total_cmp(b));
        v.dedup();
        v
    }
}
