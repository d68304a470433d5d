//! Synthetic measurement sets: the model with effects hidden in it, sensor noise, speed jitter
//! and an arbitrary time origin, written in the measured-data format.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::forms::Form;
use super::measured::MeasuredSet;
use crate::criteria::{self, GammaRmsSettings};
use crate::effects::Effects;
use crate::error::{Error, InputError};
use crate::fsutil::write_atomic;
use crate::limits;
use crate::optimise::cmaes::normal;
use crate::road::Course;
use crate::sim::SimParams;
use crate::tire::TireSet;
use crate::truck::Truck;

/// What to generate.
#[derive(Debug, Clone)]
pub struct SynthSpec {
    /// `pneumatic`, `solid`, `mixed` or a tire-set file.
    pub tire: String,
    pub effects: Effects,
    /// White noise on the raw trace (m/s² RMS).
    pub noise_ms2: f64,
    pub seed: u64,
    pub speeds_kmh: Vec<f64>,
    pub runs_per_speed: usize,
    /// Actual speed = nominal × (1 + U(−jitter, jitter)).
    pub speed_jitter: f64,
    pub traces: bool,
    pub sample_rate_hz: f64,
    /// Alternative forms hidden with (or instead of) the catalogue effects (so that the workflow is
    /// tested on shapes it was not built around).
    pub forms: Vec<Form>,
    /// Low-frequency sensor noise added to the white noise (a drifting sensor or a mount's
    /// slow motion), or none.
    pub coloured_noise: Option<ColouredNoise>,
}

/// Sensor noise with its power below a corner frequency: white noise through a first-order
/// low-pass (an AR(1) sequence, x ← a x + √(1 − a²) σ w with a = exp(−2π f_c Δt)), of RMS
/// `rms_ms2` on the raw trace.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ColouredNoise {
    pub rms_ms2: f64,
    pub corner_hz: f64,
}

/// What a generated set hides, written beside it as `truth.json` (the measured-data reader
/// ignores it): each run's actual speed, the effects and the forms.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Truth {
    pub seed: u64,
    pub effects: Effects,
    pub forms: Vec<Form>,
    pub noise_ms2: f64,
    pub coloured_noise: Option<ColouredNoise>,
    pub speed_jitter: f64,
    /// (nominal km/h, run from 1, actual km/h) in the order the runs were made.
    pub runs: Vec<(f64, usize, f64)>,
}

/// The file name of [`Truth`] in a generated set.
pub const TRUTH_FILE: &str = "truth.json";

fn speed_name(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v}")
    }
}

fn arg(flag: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Error {
    InputError::new(flag, value, reason)
        .in_source("command line")
        .into()
}

/// Check every argument against the ranges the measurement-set reader enforces
/// ([`crate::limits`]), so that every set `synth` writes is one [`MeasuredSet::load`] accepts.
pub fn validate(spec: &SynthSpec) -> Result<(), Error> {
    let in_cli = |e: InputError| -> Error { e.in_source("command line").into() };
    limits::NOISE_MS2
        .check("--noise", spec.noise_ms2)
        .map_err(in_cli)?;
    if let Some(c) = spec.coloured_noise {
        limits::NOISE_MS2
            .check("coloured noise", c.rms_ms2)
            .map_err(in_cli)?;
        if !(c.corner_hz > 0.0 && c.corner_hz * 4.0 <= spec.sample_rate_hz) {
            return Err(arg(
                "coloured noise corner",
                c.corner_hz,
                "a corner frequency (Hz) above 0 and at most a quarter of the sample rate",
            ));
        }
    }
    limits::RUNS_PER_SPEED
        .check("--runs", spec.runs_per_speed as f64)
        .map_err(in_cli)?;
    limits::SPEED_JITTER
        .check("--jitter", spec.speed_jitter)
        .map_err(in_cli)?;
    limits::TRACE_RATE_HZ
        .check("sample_rate_hz", spec.sample_rate_hz)
        .map_err(in_cli)?;
    let mut seen: Vec<f64> = vec![];
    for &v in &spec.speeds_kmh {
        limits::SPEED_KMH.check("--speeds", v).map_err(in_cli)?;
        // The actual speeds (nominal ± jitter) are simulated: they must be legal speeds too.
        for actual in [v * (1.0 - spec.speed_jitter), v * (1.0 + spec.speed_jitter)] {
            if limits::SPEED_KMH.check("--speeds", actual).is_err() {
                return Err(arg(
                    "--speeds",
                    v,
                    format!(
                        "with --jitter {} the actual speed reaches {actual} km/h, outside [{}, {}] km/h",
                        spec.speed_jitter,
                        limits::SPEED_KMH.lo,
                        limits::SPEED_KMH.hi
                    ),
                ));
            }
        }
        if seen.contains(&v) {
            return Err(arg(
                "--speeds",
                v,
                "a speed is listed twice: give each speed once and repeats with --runs",
            ));
        }
        seen.push(v);
    }
    if seen.len() < limits::MIN_DISTINCT_SPEEDS {
        return Err(arg(
            "--speeds",
            format!("{} speed(s)", seen.len()),
            format!(
                "a measurement set needs at least {} distinct speeds (the workflow holds out some and fits the others)",
                limits::MIN_DISTINCT_SPEEDS
            ),
        ));
    }
    for e in &spec.effects.0 {
        crate::model_file::check_effect(e, "--effect").map_err(in_cli)?;
    }
    for f in &spec.forms {
        f.validate("--form").map_err(in_cli)?;
        if let Some(e) = f
            .catalogue_effect()
            .filter(|n| spec.effects.find(n).is_some())
        {
            return Err(arg(
                "--form",
                f.describe(),
                format!("is a form of {e}, which --effect also hides: give one of the two"),
            ));
        }
    }
    Ok(())
}

/// Digits after the point that write every sample time of step `dt` within the reader's
/// uniformity tolerance (a thousandth of a step).
fn time_decimals(dt: f64) -> usize {
    ((-dt.log10()).ceil().max(0.0) as usize + 4).min(15)
}

/// Write the set into `out` (created; it must not hold files yet). Everything is simulated
/// before anything is written, and the written set is read back by [`MeasuredSet::load`]: on
/// any failure the folder is removed again.
pub fn synth(spec: &SynthSpec, out: &Path) -> Result<(), Error> {
    synth_with_progress(spec, out, false)
}

/// [`synth`] with a progress bar on a terminal; stops between runs on Ctrl-C
/// ([`crate::cancel`]) before anything is written.
pub fn synth_with_progress(spec: &SynthSpec, out: &Path, progress: bool) -> Result<(), Error> {
    validate(spec)?;
    if let Ok(entries) = std::fs::read_dir(out) {
        // The CLI's own lock on the folder (crate::fsutil::lock_dir) is not a file of a set.
        let mut entries = entries.filter(|e| {
            e.as_ref()
                .map_or(true, |e| e.file_name() != crate::fsutil::LOCK_FILE)
        });
        if entries.next().is_some() {
            return Err(arg(
                "--out",
                out.display(),
                "the folder exists and is not empty: a new set would mix with the files there",
            ));
        }
    }
    let tires = TireSet::load(&spec.tire)?;
    let truck = Truck::new(crate::vehicle::Vehicle::fd20(), tires.clone())?
        .with_effects(spec.effects.clone());
    let eq = truck.equilibrium()?;
    let params = SimParams {
        contact_stats: false,
        sample_rate_hz: spec.sample_rate_hz,
        ..Default::default()
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(spec.seed);
    let mut csv = String::from("speed_kmh,gamma_rms_ms2\n");
    let mut files: Vec<(String, String)> = vec![];
    let mut runs = vec![];
    let bar = crate::progress::bar(
        (spec.speeds_kmh.len() * spec.runs_per_speed) as u64,
        "synth",
        "runs",
        progress,
    );
    for &v in &spec.speeds_kmh {
        for run in 1..=spec.runs_per_speed {
            // Nothing is written before every run is simulated: an interrupt leaves no set.
            crate::cancel::check("synth", None)?;
            let actual = v * (1.0 + spec.speed_jitter * (2.0 * rng.random::<f64>() - 1.0));
            runs.push((v, run, actual));
            let mut r = if spec.forms.is_empty() {
                truck.simulate(&Course::single_obstacle(), actual, &eq, &params)?
            } else {
                let t = spec
                    .forms
                    .iter()
                    .fold(truck.clone(), |t, f| f.apply_truck(t, actual, run));
                t.simulate(
                    &Course::single_obstacle(),
                    actual,
                    &t.equilibrium()?,
                    &params,
                )?
            };
            for f in &spec.forms {
                f.apply_signal(&mut r.seat_accel_ms2, r.dt_s);
            }
            let mut a: Vec<f64> = r
                .seat_accel_ms2
                .iter()
                .map(|x| x + spec.noise_ms2 * normal(&mut rng))
                .collect();
            if let Some(c) = spec.coloured_noise {
                let k = (-2.0 * std::f64::consts::PI * c.corner_hz * r.dt_s).exp();
                let gain = (1.0 - k * k).sqrt() * c.rms_ms2;
                // Started from its stationary distribution: no transient at the trace's start.
                let mut x = c.rms_ms2 * normal(&mut rng);
                for v in a.iter_mut() {
                    *v += x;
                    x = k * x + gain * normal(&mut rng);
                }
            }
            let g = criteria::gamma_rms(&a, r.dt_s, &GammaRmsSettings::default()).0;
            csv += &format!("{},{g:.6}\n", speed_name(v));
            let t0 = (rng.random::<f64>() * 1000.0 * 1000.0).round() / 1000.0;
            if spec.traces {
                let digits = time_decimals(r.dt_s);
                let mut t = String::with_capacity(a.len() * 24);
                t.push_str("time_s,accel_ms2\n");
                for (k, x) in a.iter().enumerate() {
                    t += &format!("{:.digits$},{x:.6}\n", t0 + k as f64 * r.dt_s);
                }
                let name = if spec.runs_per_speed > 1 {
                    format!("{}kmh_{run}.csv", speed_name(v))
                } else {
                    format!("{}kmh.csv", speed_name(v))
                };
                files.push((format!("traces/{name}"), t));
            }
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    files.push(("gamma_rms.csv".into(), csv));
    let tire_line = if crate::tire::BUILTIN_TIRE_SETS.contains(&spec.tire.as_str()) {
        format!("tire = \"{}\"", spec.tire)
    } else {
        // SI keys: the laws read back to the bits the set was simulated with.
        let text = toml::to_string(&crate::model_file::exact_tire_spec(&tires))
            .expect("a tire set always serialises");
        files.push(("tire.toml".into(), text));
        "tire_file = \"tire.toml\"".to_string()
    };
    let hidden: Vec<String> = spec
        .effects
        .0
        .iter()
        .map(|e| e.describe())
        .chain(spec.forms.iter().map(|f| format!("form {}", f.describe())))
        .collect();
    let truth = Truth {
        seed: spec.seed,
        effects: spec.effects.clone(),
        forms: spec.forms.clone(),
        noise_ms2: spec.noise_ms2,
        coloured_noise: spec.coloured_noise,
        speed_jitter: spec.speed_jitter,
        runs,
    };
    files.push((
        TRUTH_FILE.into(),
        serde_json::to_string_pretty(&truth).expect("serialisable") + "\n",
    ));
    let mt = format!(
        "{tire_line}\nnoise_ms2 = {}\ndescription = \"synthetic set by tirelab {} (seed {}): hidden effect {}; noise {} m/s2{}; speed jitter {} %; {} run(s) per speed\"\n",
        spec.noise_ms2,
        env!("CARGO_PKG_VERSION"),
        spec.seed,
        if hidden.is_empty() { "none".to_string() } else { hidden.join(" + ") },
        spec.noise_ms2,
        spec.coloured_noise.map_or(String::new(), |c| format!(
            " white and {} m/s2 below {} Hz",
            c.rms_ms2, c.corner_hz
        )),
        spec.speed_jitter * 100.0,
        spec.runs_per_speed
    );
    files.push(("measured.toml".into(), mt));
    let existed = out.exists();
    let written = write_all(out, &files).and_then(|()| MeasuredSet::load(out).map(|_| ()));
    if written.is_err() {
        // Leave nothing half-written behind (the folder held no files before).
        for (n, _) in &files {
            let _ = std::fs::remove_file(out.join(n));
        }
        let _ = std::fs::remove_dir(out.join("traces"));
        if !existed {
            let _ = std::fs::remove_dir(out);
        }
    }
    written
}

fn write_all(out: &Path, files: &[(String, String)]) -> Result<(), Error> {
    let dir = if files.iter().any(|f| f.0.starts_with("traces/")) {
        out.join("traces")
    } else {
        out.to_path_buf()
    };
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    for (name, text) in files {
        let p = out.join(name);
        write_atomic(&p, text.as_bytes())?;
    }
    Ok(())
}
