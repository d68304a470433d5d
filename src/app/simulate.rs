//! One run at one speed (`tirelab simulate`, `Truck.simulate`) and speed sweeps
//! (`tirelab sweep`, `Truck.sweep`): the criteria, the time history and the plots.

use std::path::PathBuf;

use crate::criteria::GammaRmsSettings;
use crate::error::Error;
use crate::output::{self, SimulateReport, SweepReport};
use crate::plot::{self, Chart, Series};
use crate::truck::{self, RunOutcome, Truck};
use crate::vehicle::Wheel;

use super::truck::TruckRequest;
use super::{Front, Numerics};

/// Speeds as a front end gives them.
#[derive(Debug, Clone, PartialEq)]
pub enum Speeds {
    /// The range or list text of `--speeds` (`2:15:1`, `5,7.5,10`).
    Text(String),
    /// A list of values (km/h).
    List(Vec<f64>),
}

impl Speeds {
    /// The speeds, validated: each in range, at most the speed count, none twice (a repeated
    /// speed would count twice in the mean γRMS).
    pub fn resolve(&self, front: Front, key: &str) -> Result<Vec<f64>, Error> {
        match self {
            Speeds::Text(t) => truck::parse_speeds(t).map_err(|e| front.rename(key, e)),
            Speeds::List(v) => {
                let name = front.arg(key);
                truck::validate_speeds(v, &name, |i| format!("{name}[{i}]"))
                    .map_err(|e| front.named(e))?;
                Ok(v.clone())
            }
        }
    }
}

/// `tirelab simulate`: one crossing of the single obstacle.
#[derive(Debug, Clone)]
pub struct SimulateRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// The truck: `--tire`, `--vehicle`, `--model`, the damping and payload flags.
    pub truck: TruckRequest,
    /// Speed over the obstacle (km/h): `--speed`.
    pub speed_kmh: f64,
    /// The integrator and threads: `--method`, `--tolerance`, `--step-ms`, `--threads`.
    pub numerics: Numerics,
    /// Write the time history as CSV here (docs/reference/outputs.md#tirelab-simulate): `--out`.
    pub trace_csv: Option<PathBuf>,
    /// Plot the seat acceleration and the wheel deflections here (.svg or .png): `--plot`.
    pub plot: Option<PathBuf>,
}

impl SimulateRequest {
    /// The FD20 on `tire` at `speed_kmh`, default numerics, no files.
    pub fn new(front: Front, tire: &str, speed_kmh: f64) -> Self {
        SimulateRequest {
            front,
            truck: TruckRequest::new(tire),
            speed_kmh,
            numerics: Numerics::default(),
            trace_csv: None,
            plot: None,
        }
    }
}

/// What one run gives.
#[derive(Debug)]
pub struct SimulateOutcome {
    /// The truck that ran.
    pub truck: Truck,
    /// The speed it ran at (km/h).
    pub speed_kmh: f64,
    /// Every criterion, the EN 13059 values and the provenance.
    pub report: SimulateReport,
    /// The run itself: the seat signals and, when recorded, the wheel histories.
    pub run: RunOutcome,
    /// Lines to show the user (a tire pressed beyond its law's range...).
    pub warnings: Vec<String>,
}

/// One run of the request's truck; writes the trace and the plot the request asks for.
///
/// ```
/// use tirelab::app::{simulate, Front};
///
/// // `tirelab simulate --tire pneumatic --speed 10`.
/// let out = simulate::simulate(&simulate::SimulateRequest::new(Front::Cli, "pneumatic", 10.0)).unwrap();
/// let g = out.report.criteria.gamma_rms_ms2;
/// // 4.549 m/s² in the independent reference (docs/model.md#reference-figures).
/// assert!((g - 4.549).abs() < 0.01 * 4.549, "{g}");
/// ```
pub fn simulate(req: &SimulateRequest) -> Result<SimulateOutcome, Error> {
    let front = req.front;
    let speed =
        truck::validate_speed(&front.arg("speed"), req.speed_kmh).map_err(|e| front.named(e))?;
    let truck = req.truck.build(front)?;
    let record = req.trace_csv.is_some() || req.plot.is_some();
    let out = simulate_truck(front, truck, speed, &req.numerics, record)?;
    let wheels = out.run.response.wheels.as_ref();
    if let (Some(path), Some(w)) = (req.trace_csv.as_ref(), wheels) {
        let r = &out.run;
        crate::fsutil::write_atomic(
            path,
            output::trace_csv(
                r.response.dt_s,
                &r.response.seat_accel_ms2,
                &r.filtered_ms2,
                &r.weighted_ms2,
                w,
            )
            .as_bytes(),
        )?;
    }
    if let Some(path) = &req.plot {
        plot_run(path, &out)?;
    }
    Ok(out)
}

/// One run of a built truck at `speed_kmh` (already validated), with the wheel histories when
/// `record_wheels`.
pub fn simulate_truck(
    front: Front,
    truck: Truck,
    speed_kmh: f64,
    numerics: &Numerics,
    record_wheels: bool,
) -> Result<SimulateOutcome, Error> {
    let params = numerics.sim_params(front, record_wheels)?;
    numerics.check_step(front, &truck, &params)?;
    let gamma = GammaRmsSettings::default();
    let (res, _) = numerics.with_pool(front, || {
        SimulateReport::compute(&truck, speed_kmh, &params, &gamma)
    })?;
    let (report, run) = res?;
    let mut warnings = vec![];
    for w in truck
        .tires
        .stiffness_warnings(&run.criteria.max_deflection_m)
    {
        warnings.push(format!("{speed_kmh} km/h: {w}"));
    }
    warnings.extend(truck.tires.range_warnings(run.response.max_deflection_m));
    Ok(SimulateOutcome {
        truck,
        speed_kmh,
        report,
        run,
        warnings,
    })
}

fn plot_run(path: &std::path::Path, out: &SimulateOutcome) -> Result<(), Error> {
    let run = &out.run;
    let Some(w) = run.response.wheels.as_ref() else {
        return Ok(());
    };
    let dt = run.response.dt_s;
    let t: Vec<f64> = (0..run.response.seat_accel_ms2.len())
        .map(|k| k as f64 * dt)
        .collect();
    let accel = Chart::new(
        format!(
            "{} at {} km/h: seat-base vertical acceleration",
            out.truck.tires.name, out.speed_kmh
        ),
        "time (s)",
        "acceleration (m/s²)",
        vec![
            Series {
                label: "raw".into(),
                x: t.clone(),
                y: run.response.seat_accel_ms2.clone(),
                markers: false,
            },
            Series {
                label: "10 Hz low-pass (γRMS input)".into(),
                x: t.clone(),
                y: run.filtered_ms2.clone(),
                markers: false,
            },
        ],
    );
    let defl = Chart::new(
        "tire deflection (R − z)",
        "time (s)",
        "deflection (cm)",
        Wheel::ALL
            .iter()
            .enumerate()
            .map(|(i, wh)| Series {
                label: wh.label().into(),
                x: t.clone(),
                y: w.deflection_m.iter().map(|d| d[i] * 100.0).collect(),
                markers: false,
            })
            .collect(),
    );
    plot::draw(path, &[accel, defl])
}

/// `tirelab sweep`: γRMS per speed for one or more tire sets.
#[derive(Debug, Clone)]
pub struct SweepRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// The tire sets (built-in names or files); `None`: the three built-in sets, or with
    /// `truck.model` the model file's set alone (a list beside a model file is refused: the
    /// model replaces the tire sets).
    pub tires: Option<Vec<String>>,
    /// The truck options every tire set shares (`truck.tire` must be `None`: `tires` names
    /// them): `--vehicle`, `--model`, the damping and payload flags.
    pub truck: TruckRequest,
    /// The speeds of the sweep (km/h): `--speeds`.
    pub speeds: Speeds,
    /// The integrator and threads: `--method`, `--tolerance`, `--step-ms`, `--threads`.
    pub numerics: Numerics,
    /// Plot γRMS against speed here (.svg or .png): `--plot`.
    pub plot: Option<PathBuf>,
    /// A progress bar on a terminal.
    pub progress: bool,
}

impl SweepRequest {
    /// The FD20 on `tires` over 2..15 km/h, default numerics.
    pub fn new(front: Front, tires: &[&str]) -> Self {
        SweepRequest {
            front,
            tires: Some(tires.iter().map(|t| t.to_string()).collect()),
            truck: TruckRequest {
                tire: None,
                ..TruckRequest::new("pneumatic")
            },
            speeds: Speeds::List(truck::default_speeds()),
            numerics: Numerics::default(),
            plot: None,
            progress: false,
        }
    }
}

/// What a sweep gives: one report per tire set.
#[derive(Debug)]
pub struct SweepOutcome {
    /// One report per tire set, in the request's order (docs/reference/outputs.md#tirelab-sweep).
    pub reports: Vec<SweepReport>,
    /// Lines to show the user (a tire pressed beyond its law's range...).
    pub warnings: Vec<String>,
}

/// The sweeps of the request's tire sets; draws the plot it asks for.
pub fn sweep(req: &SweepRequest) -> Result<SweepOutcome, Error> {
    let front = req.front;
    let speeds = req.speeds.resolve(front, "speeds")?;
    let params = req.numerics.batch_params(front)?;
    let given = req.tires.as_ref().map(|t| t.join(","));
    super::truck::model_alone(
        front,
        req.truck.model.as_deref(),
        &given,
        &req.truck.vehicle,
    )?;
    let trucks = match &req.tires {
        // A model file defines the truck: one sweep.
        None if req.truck.model.is_some() => vec![req.truck.build(front)?],
        None => crate::tire::BUILTIN_TIRE_SETS
            .iter()
            .map(|n| req.truck.with_tire(n).build(front))
            .collect::<Result<Vec<_>, _>>()?,
        Some(tires) => {
            let names: Vec<&str> = tires
                .iter()
                .map(|s| s.trim())
                .filter(|s| !s.is_empty())
                .collect();
            if names.is_empty() {
                return Err(front.bad("tire", tires.join(","), "no tire set given"));
            }
            names
                .iter()
                .map(|n| req.truck.with_tire(n).build(front))
                .collect::<Result<Vec<_>, _>>()?
        }
    };
    // Every truck's step is checked before the first (slow) run.
    for truck in &trucks {
        req.numerics.check_step(front, truck, &params)?;
    }
    let bar = crate::progress::bar(
        (trucks.len() * speeds.len()) as u64,
        "sweep",
        "runs",
        req.progress,
    );
    let step = || bar.inc(1);
    let mut out = SweepOutcome {
        reports: vec![],
        warnings: vec![],
    };
    for truck in &trucks {
        let r = sweep_truck(front, truck, &speeds, &req.numerics, &step)?;
        out.reports.extend(r.reports);
        out.warnings.extend(r.warnings);
    }
    bar.finish_and_clear();
    if let Some(path) = &req.plot {
        plot_sweep(path, &out.reports)?;
    }
    Ok(out)
}

/// The sweep of one built truck over validated speeds; `done` is called after each run.
pub fn sweep_truck(
    front: Front,
    truck: &Truck,
    speeds_kmh: &[f64],
    numerics: &Numerics,
    done: &(dyn Fn() + Sync),
) -> Result<SweepOutcome, Error> {
    let params = numerics.batch_params(front)?;
    numerics.check_step(front, truck, &params)?;
    let gamma = GammaRmsSettings::default();
    let (report, _) = numerics.with_pool(front, || {
        SweepReport::compute(truck, speeds_kmh, &params, &gamma, done)
    })?;
    let report = report?;
    let sweep = &report.sweep;
    let mut warnings = vec![];
    for w in truck.tires.stiffness_warnings(&sweep.max_deflection_m()) {
        warnings.push(format!("{}: {w}", sweep.tire));
    }
    warnings.extend(truck.tires.range_warnings(sweep.max_deflection_m()));
    Ok(SweepOutcome {
        reports: vec![report],
        warnings,
    })
}

fn plot_sweep(path: &std::path::Path, reports: &[SweepReport]) -> Result<(), Error> {
    let chart = Chart::new(
        "γRMS over one 1 x 15 cm obstacle (max 1-s RMS, 10 Hz low-pass)",
        "speed (km/h)",
        "γRMS (m/s²)",
        reports
            .iter()
            .map(|r| Series {
                label: format!("{} (mean {:.3})", r.sweep.tire, r.sweep.mean_gamma_rms_ms2),
                x: r.sweep.speeds_kmh.clone(),
                y: r.sweep.gamma_rms_ms2.clone(),
                markers: true,
            })
            .collect(),
    );
    plot::draw(path, &[chart])
}
