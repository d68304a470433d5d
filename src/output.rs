//! Rendering of results as a table, CSV or JSON, and the reports' provenance block.

use std::fmt::Write as _;

use serde::Serialize;

use crate::criteria::GammaRmsSettings;
use crate::criteria::WeightedValues;
use crate::error::SimError;
use crate::road::Course;
use crate::sim::modes::Modal;
use crate::sim::SimParams;
use crate::truck::{RunCriteria, RunOutcome, SweepResult, Truck};
use crate::vehicle::Wheel;

/// Output format of the CLI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A human-readable table.
    Table,
    /// Comma-separated values, one row per run or quantity.
    Csv,
    /// Pretty-printed JSON, the serialised report.
    Json,
}

/// What produced a result: version, revision and settings.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// The crate version (`CARGO_PKG_VERSION`).
    pub tirelab_version: &'static str,
    /// The git revision the binary was built from ([`GIT_REVISION`]).
    pub git_revision: &'static str,
    /// Name of the vehicle simulated (`fd20`, or a vehicle file's `name`).
    pub vehicle: String,
    /// The integrator and its settings (docs/model.md#integrator).
    pub method: crate::sim::Method,
    /// Output sample rate of the seat acceleration (Hz); 1 kHz by default
    /// (docs/model.md#gamma-rms).
    pub sample_rate_hz: f64,
    /// The γRMS low-pass and window the result was computed with (docs/model.md#gamma-rms).
    pub gamma: crate::criteria::GammaRmsSettings,
    /// Threads of the rayon pool the work ran on.
    pub threads: usize,
    /// Wall-clock time of the computation (s). It varies from run to run, unlike everything else
    /// in a report.
    pub wall_time_s: f64,
}

/// The git revision the build script found (`TIRELAB_GIT_REVISION`), or `unknown` outside a
/// git checkout.
pub const GIT_REVISION: &str = match option_env!("TIRELAB_GIT_REVISION") {
    Some(r) => r,
    None => "unknown",
};

impl Provenance {
    /// What a result was computed with: this crate's version and revision, the truck's
    /// vehicle, the integrator, the γRMS settings the result was computed with and the pool's
    /// thread count.
    pub fn new(
        truck: &Truck,
        p: &SimParams,
        gamma: &GammaRmsSettings,
        threads: usize,
        wall_time_s: f64,
    ) -> Provenance {
        Provenance {
            tirelab_version: env!("CARGO_PKG_VERSION"),
            git_revision: GIT_REVISION,
            vehicle: truck.vehicle.name.clone(),
            method: p.method,
            sample_rate_hz: p.sample_rate_hz,
            gamma: *gamma,
            threads,
            wall_time_s,
        }
    }
}

/// A sweep with its EN 13059 figure.
#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    /// The speed sweep, its fields flattened into the report.
    #[serde(flatten)]
    pub sweep: SweepResult,
    /// Damping used front / rear (N s/m).
    pub damping_n_s_per_m: [f64; 2],
    /// EN 13059 weighted RMS at 10 km/h over two obstacles [R §V-3].
    pub en13059: WeightedValues,
    /// What produced the report.
    pub provenance: Provenance,
}

/// One run with everything measured.
#[derive(Debug, Clone, Serialize)]
pub struct SimulateReport {
    /// Name of the tire set simulated.
    pub tire: String,
    /// The run's criteria, their fields flattened into the report.
    #[serde(flatten)]
    pub criteria: RunCriteria,
    /// EN 13059 values: ISO 2631-1 Wk-weighted figures at 10 km/h over two obstacles 10 m apart
    /// (report §V-3, docs/model.md#en13059), whatever the run's own speed.
    pub en13059: WeightedValues,
    /// Damping used front / rear (N s/m).
    pub damping_n_s_per_m: [f64; 2],
    /// What produced the report.
    pub provenance: Provenance,
}

impl SweepReport {
    /// The sweep of `truck` and its EN 13059 values side by side on the current rayon pool
    /// (the runs and the two-obstacle course share its threads), timed, with `done` called
    /// after each speed: what `tirelab sweep` and the Python `Truck.sweep` report.
    pub fn compute(
        truck: &Truck,
        speeds_kmh: &[f64],
        params: &SimParams,
        gamma: &GammaRmsSettings,
        done: &(dyn Fn() + Sync),
    ) -> Result<SweepReport, SimError> {
        let t0 = std::time::Instant::now();
        let (sweep, en) = rayon::join(
            || truck.sweep_observed(speeds_kmh, params, gamma, done),
            || {
                truck
                    .equilibrium()
                    .and_then(|eq| truck.en13059(&eq, params))
            },
        );
        let (sweep, en13059) = (sweep?, en?);
        let wall = t0.elapsed().as_secs_f64();
        Ok(SweepReport {
            damping_n_s_per_m: [
                truck.tires.front.damping_n_s_per_m,
                truck.tires.rear.damping_n_s_per_m,
            ],
            sweep,
            en13059,
            provenance: Provenance::new(truck, params, gamma, rayon::current_num_threads(), wall),
        })
    }
}

impl SimulateReport {
    /// One single-obstacle run at `speed_kmh` with every criterion and, beside it on the
    /// current rayon pool, the EN 13059 values (no wheel records), both from the static pose,
    /// timed: what `tirelab simulate` and the Python `Truck.simulate` report. The run itself
    /// is returned too, for its traces.
    pub fn compute(
        truck: &Truck,
        speed_kmh: f64,
        params: &SimParams,
        gamma: &GammaRmsSettings,
    ) -> Result<(SimulateReport, RunOutcome), SimError> {
        let t0 = std::time::Instant::now();
        let eq = truck.equilibrium()?;
        let (run, en) = rayon::join(
            || truck.run(&eq, &Course::single_obstacle(), speed_kmh, params, gamma),
            || {
                truck.en13059(
                    &eq,
                    &SimParams {
                        record_wheels: false,
                        ..*params
                    },
                )
            },
        );
        let (run, en13059) = (run?, en?);
        let wall = t0.elapsed().as_secs_f64();
        let report = SimulateReport {
            tire: truck.tires.name.clone(),
            criteria: run.criteria.clone(),
            en13059,
            damping_n_s_per_m: [
                truck.tires.front.damping_n_s_per_m,
                truck.tires.rear.damping_n_s_per_m,
            ],
            provenance: Provenance::new(truck, params, gamma, rayon::current_num_threads(), wall),
        };
        Ok((report, run))
    }
}

/// The `sweep` table: γRMS per speed (rows) for each tire set (columns), then each set's mean,
/// maximum, critical speed and EN 13059 a_w, and the cost.
pub fn sweep_table(reports: &[SweepReport]) -> String {
    let mut s = String::new();
    let _ = write!(s, "{:>10}", "km/h");
    for r in reports {
        let _ = write!(s, " {:>12}", r.sweep.tire);
    }
    s.push_str("   γRMS (m/s²)\n");
    let speeds = &reports[0].sweep.speeds_kmh;
    for (i, v) in speeds.iter().enumerate() {
        let _ = write!(s, "{v:>10.2}");
        for r in reports {
            let _ = write!(s, " {:>12.4}", r.sweep.gamma_rms_ms2[i]);
        }
        s.push('\n');
    }
    type Row = (&'static str, fn(&SweepReport) -> String);
    let rows: [Row; 4] = [
        ("mean", |r| format!("{:.4}", r.sweep.mean_gamma_rms_ms2)),
        ("max", |r| format!("{:.4}", r.sweep.max_gamma_rms_ms2)),
        ("at km/h", |r| format!("{}", r.sweep.critical_speed_kmh)),
        ("EN13059 aw", |r| format!("{:.4}", r.en13059.aw_ms2)),
    ];
    for (name, f) in rows {
        let _ = write!(s, "{name:>10}");
        for r in reports {
            let _ = write!(s, " {:>12}", f(r));
        }
        s.push('\n');
    }
    let evals: u64 = reports.iter().map(|r| r.sweep.rhs_evals).sum();
    let wall: f64 = reports.iter().map(|r| r.provenance.wall_time_s).sum();
    let _ = writeln!(
        s,
        "({} runs, {} right-hand-side evaluations, {:.1} ms wall)",
        reports.iter().map(|r| r.sweep.runs.len()).sum::<usize>(),
        evals,
        wall * 1e3
    );
    s
}

/// The `sweep` CSV: one row per tire set and speed, with γRMS, its window start and each
/// wheel's largest and smallest deflection.
pub fn sweep_csv(reports: &[SweepReport]) -> String {
    let mut s = String::from("tire,speed_kmh,gamma_rms_ms2,gamma_window_start_s");
    for w in Wheel::ALL {
        let _ = write!(
            s,
            ",max_deflection_{}_m,min_deflection_{}_m",
            w.label(),
            w.label()
        );
    }
    s.push('\n');
    for r in reports {
        for p in &r.sweep.runs {
            let _ = write!(
                s,
                "{},{},{:.6},{:.3}",
                r.sweep.tire, p.speed_kmh, p.gamma_rms_ms2, p.gamma_window_start_s
            );
            for i in 0..4 {
                let _ = write!(
                    s,
                    ",{:.6},{:.6}",
                    p.max_deflection_m[i], p.min_deflection_m[i]
                );
            }
            s.push('\n');
        }
    }
    s
}

/// The `sweep` JSON: the report itself for one tire set, `{"sweeps": [...]}` for several.
pub fn sweep_json(reports: &[SweepReport]) -> String {
    if reports.len() == 1 {
        serde_json::to_string_pretty(&reports[0])
    } else {
        serde_json::to_string_pretty(&serde_json::json!({ "sweeps": reports }))
    }
    .expect("serialisable")
        + "\n"
}

fn criteria_rows(r: &SimulateReport) -> Vec<(String, f64, &'static str)> {
    let c = &r.criteria;
    let mut rows = vec![
        ("gamma_rms".to_string(), c.gamma_rms_ms2, "m/s2"),
        ("gamma_window_start".into(), c.gamma_window_start_s, "s"),
        ("aw".into(), c.weighted.aw_ms2, "m/s2"),
        ("mtvv".into(), c.weighted.mtvv_ms2, "m/s2"),
        ("vdv".into(), c.weighted.vdv_ms175, "m/s1.75"),
        ("crest_factor".into(), c.weighted.crest_factor, "-"),
        ("peak_accel".into(), c.peak_accel_ms2, "m/s2"),
        ("en13059_aw".into(), r.en13059.aw_ms2, "m/s2"),
        ("duration".into(), c.duration_s, "s"),
    ];
    for (i, w) in Wheel::ALL.iter().enumerate() {
        rows.push((
            format!("max_deflection_{}", w.label()),
            c.max_deflection_m[i],
            "m",
        ));
        rows.push((
            format!("min_deflection_{}", w.label()),
            c.min_deflection_m[i],
            "m",
        ));
        if let Some(a) = c.air_time_s {
            rows.push((format!("air_time_{}", w.label()), a[i], "s"));
        }
        if let Some(f) = c.peak_force_n {
            rows.push((format!("peak_force_{}", w.label()), f[i], "N"));
        }
    }
    rows
}

/// The `simulate` table: the run's criteria with units, its EN 13059 values and its cost.
pub fn simulate_table(r: &SimulateReport) -> String {
    let c = &r.criteria;
    let mut s = format!(
        "{} at {} km/h over one 1 x 15 cm obstacle (damping {} / {} N s/m)\n",
        r.tire, c.speed_kmh, r.damping_n_s_per_m[0], r.damping_n_s_per_m[1]
    );
    let rows: [(&str, f64, &str); 7] = [
        (
            "γRMS (max 1-s RMS, 10 Hz low-pass)",
            c.gamma_rms_ms2,
            "m/s²",
        ),
        ("ISO 2631-1 Wk a_w", c.weighted.aw_ms2, "m/s²"),
        ("MTVV", c.weighted.mtvv_ms2, "m/s²"),
        ("VDV", c.weighted.vdv_ms175, "m/s^1.75"),
        ("crest factor", c.weighted.crest_factor, ""),
        ("peak |raw seat acceleration|", c.peak_accel_ms2, "m/s²"),
        (
            "EN 13059 a_w (10 km/h, 2 obstacles)",
            r.en13059.aw_ms2,
            "m/s²",
        ),
    ];
    for (label, value, unit) in rows {
        let _ = writeln!(s, "  {label:<36}{value:>10.4} {unit}");
    }
    let _ = writeln!(s, "  γRMS window starts at {:.3} s", c.gamma_window_start_s);
    let _ = writeln!(
        s,
        "  wheel  max deflection  min deflection  time in air  peak force"
    );
    for (i, w) in Wheel::ALL.iter().enumerate() {
        let air = c
            .air_time_s
            .map_or("-".to_string(), |a| format!("{:.3} s", a[i]));
        let peak = c
            .peak_force_n
            .map_or("-".to_string(), |f| format!("{:.0} N", f[i]));
        let _ = writeln!(
            s,
            "  {:<5} {:>10.3} cm   {:>10.3} cm   {:>10}  {:>10}",
            w.label(),
            c.max_deflection_m[i] * 100.0,
            c.min_deflection_m[i] * 100.0,
            air,
            peak
        );
    }
    let _ = writeln!(
        s,
        "  ({:.2} s simulated, {} right-hand-side evaluations, {} steps, {} events)",
        c.duration_s, c.stats.rhs_evals, c.stats.steps, c.stats.events
    );
    s
}

/// The `simulate` CSV: one `quantity,value,unit` row per criterion.
pub fn simulate_csv(r: &SimulateReport) -> String {
    let mut s = String::from("quantity,value,unit\n");
    for (n, v, u) in criteria_rows(r) {
        let _ = writeln!(s, "{n},{v:.6},{u}");
    }
    s
}

/// Pretty-printed JSON of any serialisable result, with a final newline.
pub fn json<T: Serialize>(v: &T) -> String {
    serde_json::to_string_pretty(v).expect("serialisable") + "\n"
}

/// The `modes` table: the static equilibrium, then each mode's natural and damped
/// frequency, damping ratio and energy shares, then any overdamped real eigenvalues.
pub fn modes_table(tire: &str, m: &Modal) -> String {
    let eq = &m.equilibrium;
    let mut s = format!("{tire}: static equilibrium (from the undeflected level pose)\n");
    let _ = writeln!(
        s,
        "  heave {:.3} mm, pitch {:+.4} mrad (nose up +), roll {:+.4} mrad (left up +), {} Newton iterations",
        eq.heave_m * 1e3,
        eq.pitch_rad * 1e3,
        eq.roll_rad * 1e3,
        eq.newton_iterations
    );
    let _ = writeln!(
        s,
        "  wheel      load (N)  deflection (cm)  stiffness (N/cm)"
    );
    for (i, w) in Wheel::ALL.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {:<5} {:>12.1} {:>16.4} {:>17.1}",
            w.label(),
            eq.wheel_loads_n[i],
            eq.deflections_m[i] * 100.0,
            eq.stiffness_n_per_m[i] * 1e-2
        );
    }
    let _ = writeln!(
        s,
        "  sum of loads {:.3} N",
        eq.wheel_loads_n.iter().sum::<f64>()
    );
    let _ = writeln!(s, "modes of the linearised truck:");
    let _ = writeln!(
        s,
        "  mode     f_n (Hz)  f_d (Hz)  damping ratio   heave  pitch   roll (kinetic energy share)"
    );
    for md in &m.modes {
        let _ = writeln!(
            s,
            "  {:<7} {:>9.4} {:>9.4} {:>14.4}   {:>5.2}  {:>5.2}  {:>5.2}",
            md.name,
            md.natural_hz,
            md.damped_hz,
            md.damping_ratio,
            md.participation[0],
            md.participation[1],
            md.participation[2]
        );
    }
    for r in &m.real_eigenvalues {
        let _ = writeln!(s, "  overdamped real eigenvalue {r:.4} 1/s");
    }
    s
}

/// The `modes` CSV: one row per mode with its frequencies, damping ratio and energy shares.
pub fn modes_csv(m: &Modal) -> String {
    let mut s = String::from(
        "mode,natural_hz,damped_hz,damping_ratio,heave_share,pitch_share,roll_share\n",
    );
    for md in &m.modes {
        let _ = writeln!(
            s,
            "{},{:.6},{:.6},{:.6},{:.4},{:.4},{:.4}",
            md.name,
            md.natural_hz,
            md.damped_hz,
            md.damping_ratio,
            md.participation[0],
            md.participation[1],
            md.participation[2]
        );
    }
    s
}

/// Time-history CSV: time, raw and filtered seat acceleration, Wk-weighted acceleration,
/// per-wheel deflection and force.
pub fn trace_csv(
    dt_s: f64,
    raw: &[f64],
    filtered: &[f64],
    weighted: &[f64],
    wheels: &crate::sim::run::WheelTraces,
) -> String {
    let mut s = String::with_capacity(raw.len() * 160);
    s.push_str("time_s,accel_raw_ms2,accel_filtered_ms2,accel_wk_ms2");
    for w in Wheel::ALL {
        let _ = write!(s, ",deflection_{}_m", w.label());
    }
    for w in Wheel::ALL {
        let _ = write!(s, ",force_{}_n", w.label());
    }
    s.push('\n');
    for k in 0..raw.len() {
        let _ = write!(
            s,
            "{:.3},{:.6},{:.6},{:.6}",
            k as f64 * dt_s,
            raw[k],
            filtered[k],
            weighted[k]
        );
        for d in wheels.deflection_m[k] {
            let _ = write!(s, ",{d:.7}");
        }
        for f in wheels.force_n[k] {
            let _ = write!(s, ",{f:.2}");
        }
        s.push('\n');
    }
    s
}
