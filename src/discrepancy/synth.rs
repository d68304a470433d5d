//! Synthetic measurement sets: the model with effects hidden in it, sensor noise, speed jitter
//! and an arbitrary time origin, written in the measured-data format.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::criteria::{self, GammaRmsSettings};
use crate::effects::Effects;
use crate::error::{Error, InputError};
use crate::fsutil::write_atomic;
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
}

fn speed_name(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        format!("{v}")
    }
}

/// Write the set into `out` (created).
pub fn synth(spec: &SynthSpec, out: &Path) -> Result<(), Error> {
    synth_with_progress(spec, out, false)
}

/// [`synth`] with a progress bar on a terminal; stops between runs on Ctrl-C
/// ([`crate::cancel`]) before `measured.toml` is written, so an interrupted set is never
/// mistaken for a complete one.
pub fn synth_with_progress(spec: &SynthSpec, out: &Path, progress: bool) -> Result<(), Error> {
    if !(spec.noise_ms2.is_finite() && spec.noise_ms2 >= 0.0) {
        return Err(InputError::new("--noise", spec.noise_ms2, "must be >= 0").into());
    }
    if spec.runs_per_speed == 0 {
        return Err(InputError::new("--runs", 0, "must be >= 1").into());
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
    crate::fsutil::ensure_dir(&out.join(if spec.traces { "traces" } else { "" }))?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(spec.seed);
    let mut csv = String::from("speed_kmh,gamma_rms_ms2\n");
    let bar = crate::progress::bar(
        (spec.speeds_kmh.len() * spec.runs_per_speed) as u64,
        "synth",
        "runs",
        progress,
    );
    for &v in &spec.speeds_kmh {
        for run in 1..=spec.runs_per_speed {
            crate::cancel::check(
                "synth",
                Some(&format!(
                    "{} is incomplete (no measured.toml): run synth again",
                    out.display()
                )),
            )?;
            let actual = v * (1.0 + spec.speed_jitter * (2.0 * rng.random::<f64>() - 1.0));
            let r = truck.simulate(&Course::single_obstacle(), actual, &eq, &params)?;
            let a: Vec<f64> = r
                .seat_accel_ms2
                .iter()
                .map(|x| x + spec.noise_ms2 * normal(&mut rng))
                .collect();
            let g = criteria::gamma_rms(&a, r.dt_s, &GammaRmsSettings::default()).0;
            csv += &format!("{},{g:.6}\n", speed_name(v));
            let t0 = (rng.random::<f64>() * 1000.0 * 1000.0).round() / 1000.0;
            if spec.traces {
                let mut t = String::with_capacity(a.len() * 24);
                t.push_str("time_s,accel_ms2\n");
                for (k, x) in a.iter().enumerate() {
                    t += &format!("{:.4},{x:.6}\n", t0 + k as f64 * r.dt_s);
                }
                let name = if spec.runs_per_speed > 1 {
                    format!("{}kmh_{run}.csv", speed_name(v))
                } else {
                    format!("{}kmh.csv", speed_name(v))
                };
                let p = out.join("traces").join(name);
                write_atomic(&p, t.as_bytes())?;
            }
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let p = out.join("gamma_rms.csv");
    write_atomic(&p, csv.as_bytes())?;
    let tire_line = if crate::tire::BUILTIN_TIRE_SETS.contains(&spec.tire.as_str()) {
        format!("tire = \"{}\"", spec.tire)
    } else {
        let p = out.join("tire.toml");
        write_atomic(&p, tires.to_toml().as_bytes())?;
        "tire_file = \"tire.toml\"".to_string()
    };
    let hidden: Vec<String> = spec.effects.0.iter().map(|e| e.describe()).collect();
    let mt = format!(
        "{tire_line}\nnoise_ms2 = {}\ndescription = \"synthetic set by tirelab {} (seed {}): hidden effect {}; noise {} m/s2; speed jitter {} %; {} run(s) per speed\"\n",
        spec.noise_ms2,
        env!("CARGO_PKG_VERSION"),
        spec.seed,
        if hidden.is_empty() { "none".to_string() } else { hidden.join(" + ") },
        spec.noise_ms2,
        spec.speed_jitter * 100.0,
        spec.runs_per_speed
    );
    let p = out.join("measured.toml");
    write_atomic(&p, mt.as_bytes())?;
    Ok(())
}
