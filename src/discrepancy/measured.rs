//! Measurement sets (a folder): `measured.toml`, `gamma_rms.csv` and optional `traces/`. The
//! format is fixed (other tools write it); everything is read and checked before anything is
//! used, and every error names the file and the line.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::criteria::{self, GammaRmsSettings};
use crate::error::{Error, InputError};
use crate::tire::{TireSet, BUILTIN_TIRE_SETS};
use crate::truck::MAX_SPEED_KMH;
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

/// A validated measurement set.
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

fn speed_ok(file: &Path, line: usize, v: f64) -> Result<f64, Error> {
    if v <= 0.0 || v > MAX_SPEED_KMH {
        return Err(err(
            file,
            line,
            &v.to_string(),
            format!("speed out of range (0, {MAX_SPEED_KMH}] km/h"),
        ));
    }
    Ok(v)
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
    let t: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let a: Vec<f64> = rows.iter().map(|r| r.2).collect();
    if t.len() < 200 {
        return Err(err(
            path,
            t.len() + 1,
            "",
            "a trace needs at least 200 samples",
        ));
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for k in 1..t.len() {
        let d = t[k] - t[k - 1];
        if d <= 0.0 {
            return Err(err(
                path,
                k + 2,
                &t[k].to_string(),
                "time must increase strictly",
            ));
        }
        if (d - dt).abs() > 1e-3 * dt + 1e-9 {
            return Err(err(
                path,
                k + 2,
                &t[k].to_string(),
                format!("non-uniform sampling (step {d} s, mean {dt} s)"),
            ));
        }
    }
    if 1.0 / dt < 200.0 - 1e-6 {
        return Err(err(
            path,
            2,
            &format!("{:.1} Hz", 1.0 / dt),
            "the sampling rate must be >= 200 Hz",
        ));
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

/// Resolve the `tire` / `tire_file` / `vehicle_file` keys shared by measurement sets and model
/// files (paths relative to `dir`): the tire source, the tire set and the vehicle.
pub(crate) fn truck_sources(
    tire: Option<&str>,
    tire_file: Option<&str>,
    vehicle_file: Option<&str>,
    dir: &Path,
    src: &str,
) -> Result<(String, TireSet, Vehicle), Error> {
    let missing = |key: &str, f: &str, p: &Path| -> Error {
        InputError::new(key, f, format!("no such file ({})", p.display()))
            .in_source(src)
            .into()
    };
    let (source, tires) = match (tire, tire_file) {
        (Some(_), Some(_)) => {
            return Err(
                InputError::new("tire", "", "give tire or tire_file, not both")
                    .in_source(src)
                    .into(),
            )
        }
        (None, None) => {
            return Err(InputError::new(
                "tire",
                "",
                "missing: tire = \"pneumatic\" or tire_file = \"path.toml\"",
            )
            .in_source(src)
            .into())
        }
        (Some(t), None) => match TireSet::builtin(t) {
            Some(set) => (t.to_string(), set),
            None => {
                return Err(InputError::new(
                    "tire",
                    t,
                    format!(
                        "unknown tire set: expected one of {}",
                        BUILTIN_TIRE_SETS.join(", ")
                    ),
                )
                .in_source(src)
                .into())
            }
        },
        (None, Some(f)) => {
            let p = dir.join(f);
            if !p.exists() {
                return Err(missing("tire_file", f, &p));
            }
            (p.display().to_string(), TireSet::from_file(&p)?)
        }
    };
    let vehicle = match vehicle_file {
        None => Vehicle::fd20(),
        Some(f) => {
            let p = dir.join(f);
            if !p.exists() {
                return Err(missing("vehicle_file", f, &p));
            }
            Vehicle::load(&p.display().to_string())?
        }
    };
    Ok((source, tires, vehicle))
}

impl MeasuredSet {
    /// Read and validate a measurement set folder.
    pub fn load(dir: &Path) -> Result<MeasuredSet, Error> {
        let mt = dir.join("measured.toml");
        let text = std::fs::read_to_string(&mt).map_err(|e| Error::io(&mt, e))?;
        let src = mt.display().to_string();
        let raw: RawMeasured = crate::toml_util::parse(&text).map_err(|e| e.in_source(&src))?;
        let (tire_source, tires, vehicle) = truck_sources(
            raw.tire.as_deref(),
            raw.tire_file.as_deref(),
            raw.vehicle_file.as_deref(),
            dir,
            &src,
        )?;
        if let Some(n) = raw.noise_ms2 {
            crate::error::require_nonnegative("noise_ms2", n).map_err(|e| e.in_source(&src))?;
        }
        let gp = dir.join("gamma_rms.csv");
        let mut rows = vec![];
        for (line, v, g) in read_two_columns(&gp, "speed_kmh", "gamma_rms_ms2")? {
            let v = speed_ok(&gp, line, v)?;
            if g < 0.0 {
                return Err(err(&gp, line, &g.to_string(), "gamma_rms_ms2 must be >= 0"));
            }
            rows.push((v, g));
        }
        if rows.is_empty() {
            return Err(err(&gp, 2, "", "no measured speed"));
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
