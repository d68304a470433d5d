//! Shift studies (`kind = "shift"`): tire designs compared by a driver's day at the seat
//! (docs/model.md#shift), beside the report's obstacle criterion, and whether the two rank the
//! designs the same way.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{as_input, resolve_source, SCHEMA_VERSION};
use crate::criteria::GammaRmsSettings;
use crate::error::{Error, InputError};
use crate::seat::Seat;
use crate::shift::{RawShift, Shift, ShiftDose};
use crate::sim::{Method, SimParams};
use crate::tire::{TireSet, BUILTIN_TIRE_SETS};
use crate::truck::{default_speeds, Truck};
use crate::vehicle::Vehicle;

/// A shift study file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawShiftStudy {
    /// The study file schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// Name (the default output folder `results/<name>/`).
    pub name: String,
    /// `shift`.
    pub kind: String,
    /// What the study is for.
    #[serde(default)]
    pub description: String,
    /// The day.
    pub shift: RawShift,
    /// The tire designs compared.
    pub designs: Vec<RawDesign>,
}

/// One design as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// Name in reports.
    pub name: String,
    /// A built-in tire set or a tire-set file, relative to the study file.
    pub tire: String,
    /// `fd20` (default) or a vehicle file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// Its own seat (a built-in seat or a seat file, e.g. one an optimisation exported) in
    /// place of the shift's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat: Option<String>,
}

/// One validated design of a shift study.
#[derive(Debug, Clone)]
pub struct ShiftDesign {
    /// Name in reports.
    pub name: String,
    /// Its tire set (built-in name or resolved path).
    pub tire: String,
    /// The unladen truck on its tires.
    pub truck: Truck,
    /// Its own seat and where it came from, if it has one (else the shift's).
    pub seat: Option<(String, Seat)>,
}

/// A validated shift study.
#[derive(Debug, Clone)]
pub struct ShiftStudy {
    /// The file it was read from.
    pub path: Option<PathBuf>,
    /// The file as parsed.
    pub raw: RawShiftStudy,
    /// The day.
    pub shift: Shift,
    /// The designs, in the file's order.
    pub designs: Vec<ShiftDesign>,
}

impl ShiftStudy {
    /// Validate a parsed file; relative paths resolve against `dir`.
    pub fn validate(raw: RawShiftStudy, dir: &Path) -> Result<ShiftStudy, InputError> {
        if raw.schema_version != SCHEMA_VERSION {
            return Err(InputError::new(
                "schema_version",
                raw.schema_version,
                format!("this tirelab reads schema_version = {SCHEMA_VERSION}"),
            ));
        }
        if raw.kind != "shift" {
            return Err(InputError::new("kind", &raw.kind, "expected \"shift\""));
        }
        if raw.name.trim().is_empty() {
            return Err(InputError::new("name", "\"\"", "a study needs a name"));
        }
        let shift = raw.shift.validate(dir).map_err(|e| e.under("shift"))?;
        if raw.designs.is_empty() {
            return Err(InputError::new(
                "designs",
                "[]",
                "a shift study compares at least one design",
            ));
        }
        let mut designs = vec![];
        for (i, d) in raw.designs.iter().enumerate() {
            let field = format!("designs[{i}]");
            if designs.iter().any(|o: &ShiftDesign| o.name == d.name) {
                return Err(InputError::new(
                    format!("{field}.name"),
                    &d.name,
                    "design names must be unique",
                ));
            }
            let tfield = format!("{field}.tire");
            let tsrc = resolve_source(&d.tire, &BUILTIN_TIRE_SETS, dir, &tfield)?;
            let tires = TireSet::load_as(&tsrc, "").map_err(|e| as_input(e, &tfield))?;
            let vfield = format!("{field}.vehicle");
            let vsrc = resolve_source(
                d.vehicle.as_deref().unwrap_or("fd20"),
                &["fd20"],
                dir,
                &vfield,
            )?;
            let vehicle = Vehicle::load_as(&vsrc, "").map_err(|e| as_input(e, &vfield))?;
            let truck = Truck::new(vehicle, tires).map_err(|e| e.under(&field))?;
            shift.check_event_time(truck.vehicle.wheelbase_m)?;
            let seat = match &d.seat {
                None => None,
                Some(s) => {
                    let sfield = format!("{field}.seat");
                    let (seat, source) = crate::shift::resolve_seat(s, dir, &sfield)?;
                    Some((source, seat))
                }
            };
            designs.push(ShiftDesign {
                name: d.name.clone(),
                tire: tsrc,
                truck,
                seat,
            });
        }
        Ok(ShiftStudy {
            path: None,
            raw,
            shift,
            designs,
        })
    }

    /// Independent simulations of a run: each design's shift and its obstacle sweep.
    pub fn runs(&self) -> usize {
        self.designs.len() * (self.shift.runs() + default_speeds().len())
    }
}

/// One design's day and its obstacle criterion (a shard journals it whole).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignDose {
    /// Its name.
    pub name: String,
    /// Its tire set (built-in name or file).
    pub tire: String,
    /// Its own seat (built-in name or file), when it has one; else the shift's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat: Option<String>,
    /// The day at the seat.
    #[serde(flatten)]
    pub dose: ShiftDose,
    /// The report's criterion: mean γRMS over 2..15 km/h, unladen [R §V-1-1] (m/s²).
    pub mean_gamma_rms_ms2: f64,
}

/// Whether the day and the obstacle criterion order the designs alike.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranking {
    /// Design names from the lowest A(8) up.
    pub by_a8: Vec<String>,
    /// Design names from the lowest mean γRMS up.
    pub by_gamma_rms: Vec<String>,
    /// Whether the two orders are the same.
    pub same_order: bool,
    /// Kendall's τ between the two orders (1: the same, −1: reversed).
    pub kendall_tau: f64,
    /// Designs left out: those with their own seat (they differ by more than their tires, and
    /// the obstacle criterion, at the seat base, cannot see a seat).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub left_out: Vec<String>,
}

/// The shift table of `results.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShiftTable {
    /// Every design's day, in the study's order.
    pub designs: Vec<DesignDose>,
}

/// The outcome of a shift study, as `results.json` holds it.
#[derive(Debug, Clone, Serialize)]
pub struct ShiftResults {
    /// Study name.
    pub study: String,
    /// `shift`.
    pub kind: String,
    /// Its description.
    pub description: String,
    /// The file it was read from.
    pub study_file: Option<String>,
    /// The tirelab version that ran it.
    pub tirelab_version: &'static str,
    /// The source revision that ran it.
    pub git_revision: &'static str,
    /// The floors' seeds, by floor name (the only random numbers).
    pub seeds: std::collections::BTreeMap<String, u64>,
    /// The integration method.
    pub method: Method,
    /// Output sample rate (Hz).
    pub sample_rate_hz: f64,
    /// The seat and where it came from.
    pub seat: String,
    /// The study file as parsed.
    pub inputs: RawShiftStudy,
    /// Every design's day.
    pub shift: ShiftTable,
    /// The values each day is judged against (its hours to each).
    pub directive: crate::exposure::DirectiveValues,
    /// The two criteria's orders.
    pub ranking: Ranking,
    /// Wall time and threads: the only part that changes between runs.
    pub timing: super::results::Timing,
}

/// Run a shift study: every design's day and its obstacle sweep, with a progress bar.
pub fn run(study: &ShiftStudy, sim: &SimParams, progress: bool) -> Result<ShiftResults, Error> {
    let t0 = Instant::now();
    let bar = crate::progress::bar(study.runs() as u64, &study.raw.name, "runs", progress);
    let tick = || bar.inc(1);
    let designs = (0..study.designs.len())
        .map(|i| evaluate_design(study, i, sim, &tick))
        .collect::<Result<Vec<_>, _>>()?;
    bar.finish_and_clear();
    Ok(assemble(
        study,
        designs,
        sim,
        super::results::Timing {
            wall_time_s: t0.elapsed().as_secs_f64(),
            threads: rayon::current_num_threads(),
        },
    ))
}

/// The canonical key of design `i` (the unit a shard deals): `design|<name>`.
pub fn design_key(study: &ShiftStudy, i: usize) -> String {
    format!("design|{}", study.designs[i].name)
}

/// Design `i`'s day and obstacle sweep, calling `done` after each run.
pub fn evaluate_design(
    study: &ShiftStudy,
    i: usize,
    sim: &SimParams,
    done: &(dyn Fn() + Sync),
) -> Result<DesignDose, Error> {
    let ShiftDesign {
        name,
        tire,
        truck,
        seat,
    } = &study.designs[i];
    let file = study
        .path
        .as_ref()
        .map_or("study".into(), |p| p.display().to_string());
    let fail = |error| Error::Run {
        context: format!("{file}: design '{name}'"),
        error,
    };
    let own;
    let shift = match seat {
        None => &study.shift,
        Some((source, seat)) => {
            own = Shift {
                seat: seat.clone(),
                seat_source: source.clone(),
                ..study.shift.clone()
            };
            &own
        }
    };
    let dose = shift
        .evaluate_observed(truck, sim, done)
        .map_err(|e| match e {
            Error::Sim(s) => fail(s),
            other => other,
        })?;
    let sweep = truck
        .sweep_observed(&default_speeds(), sim, &GammaRmsSettings::default(), done)
        .map_err(fail)?;
    Ok(DesignDose {
        name: name.clone(),
        tire: tire.clone(),
        seat: seat.as_ref().map(|s| s.0.clone()),
        dose,
        mean_gamma_rms_ms2: sweep.mean_gamma_rms_ms2,
    })
}

/// The results of a run from its designs' days (in the study's order).
pub fn assemble(
    study: &ShiftStudy,
    designs: Vec<DesignDose>,
    sim: &SimParams,
    timing: super::results::Timing,
) -> ShiftResults {
    let ranking = ranking(&designs);
    ShiftResults {
        study: study.raw.name.clone(),
        kind: study.raw.kind.clone(),
        description: study.raw.description.clone(),
        study_file: study.path.as_ref().map(|p| p.display().to_string()),
        tirelab_version: env!("CARGO_PKG_VERSION"),
        git_revision: crate::output::GIT_REVISION,
        seeds: study
            .shift
            .segments
            .iter()
            .map(|s| (s.floor_name.clone(), s.floor.seed))
            .collect(),
        method: sim.method,
        sample_rate_hz: sim.sample_rate_hz,
        seat: study.shift.seat_source.clone(),
        inputs: study.raw.clone(),
        shift: ShiftTable { designs },
        directive: crate::exposure::DIRECTIVE,
        ranking,
        timing,
    }
}

/// The two orders and Kendall's τ between them (ties count as neither concordant nor
/// discordant).
pub fn ranking(all: &[DesignDose]) -> Ranking {
    let designs: Vec<&DesignDose> = all.iter().filter(|d| d.seat.is_none()).collect();
    let order = |key: &dyn Fn(&DesignDose) -> f64| {
        let mut idx: Vec<usize> = (0..designs.len()).collect();
        idx.sort_by(|&a, &b| key(designs[a]).total_cmp(&key(designs[b])));
        idx
    };
    let a8 = order(&|d| d.dose.a8_ms2);
    let g = order(&|d| d.mean_gamma_rms_ms2);
    let n = designs.len();
    let (mut conc, mut disc) = (0i64, 0i64);
    for i in 0..n {
        for j in i + 1..n {
            let da = designs[i].dose.a8_ms2 - designs[j].dose.a8_ms2;
            let dg = designs[i].mean_gamma_rms_ms2 - designs[j].mean_gamma_rms_ms2;
            let s = da * dg;
            if s > 0.0 {
                conc += 1;
            } else if s < 0.0 {
                disc += 1;
            }
        }
    }
    let pairs = (n * n.saturating_sub(1) / 2) as f64;
    let names = |o: &[usize]| {
        o.iter()
            .map(|&i| designs[i].name.clone())
            .collect::<Vec<_>>()
    };
    Ranking {
        same_order: a8 == g,
        by_a8: names(&a8),
        by_gamma_rms: names(&g),
        kendall_tau: if pairs > 0.0 {
            (conc - disc) as f64 / pairs
        } else {
            1.0
        },
        left_out: all
            .iter()
            .filter(|d| d.seat.is_some())
            .map(|d| d.name.clone())
            .collect(),
    }
}
