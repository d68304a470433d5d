//! Sensitivity of a tire design problem: an optimisation study's design variables (over the
//! whole box, or a neighbourhood of a design), its projection onto the feasible set and its
//! objective ([`crate::objective::Problem::evaluate`]).
//!
//! What is analysed is the objective of the *projected* design, `f(P(x))`: the same map every
//! optimiser sees (no infeasible design is ever simulated, [`crate::optimise`]). Where the
//! convex constraints cut the region, the projection folds the cut-off part onto the
//! constraint boundary, and the indices describe the objective as the optimiser can reach it.
//! The report states the fraction of points the projection moved, and how many projected
//! designs still violate a black-box constraint (their objective is counted like any other).
//! A failed simulation (or projection) is a failed evaluation ([`super`]): counted, listed,
//! left out of the estimators.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::design::DesignSpace;
use crate::error::{Error, InputError};
use crate::limits::SENSITIVITY_RADIUS;
use crate::objective::{ObjectiveKind, Problem};
use crate::optimise::Objective;
use crate::study::optimise::OptimiseStudy;
use crate::tire::TireSet;

use super::{Analysis, Design, Settings};

/// A projection that moves a point by more than this (normalised metric) counts as projected
/// (Clarabel's own tolerance is ~1e-8).
pub const PROJECTED_DISTANCE: f64 = 1e-6;

/// A variable whose projected designs span no more than this (normalised: a fraction of its
/// range) over the whole sample is pinned by the constraints: every point projects onto the
/// same value of it. The threshold is [`PROJECTED_DISTANCE`], well above Clarabel's ~1e-8
/// tolerance and far below the smallest region a free variable spans (`--radius` ≥ 1e-3,
/// docs/reference/limits.md). A pinned variable's indices are the integration noise of
/// designs that do not differ (the exact projection onto a set where it is fixed ignores it),
/// so they are reported as undefined (`null`); with every variable pinned there is nothing to
/// analyse, and the analysis is refused.
pub const PINNED_SPREAD: f64 = PROJECTED_DISTANCE;

/// The region of the analysis, in normalised design coordinates (`[0, 1]` per variable).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Region {
    /// `box` for the study's whole box, else what `--around` named.
    pub around: String,
    /// The neighbourhood's half-width as a fraction of each variable's range.
    pub radius: Option<f64>,
    /// The centre (normalised), with a neighbourhood.
    pub centre: Option<Vec<f64>>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

impl Region {
    /// The study's whole box.
    pub fn full(dim: usize) -> Self {
        Region {
            around: "box".into(),
            radius: None,
            centre: None,
            lo: vec![0.0; dim],
            hi: vec![1.0; dim],
        }
    }

    /// `centre ± radius` per variable (normalised: ± radius × the variable's range), cut to
    /// the box: near a bound the neighbourhood is one-sided, never shifted.
    pub fn around(name: &str, centre: Vec<f64>, radius: f64) -> Self {
        Region {
            around: name.into(),
            radius: Some(radius),
            lo: centre.iter().map(|c| (c - radius).max(0.0)).collect(),
            hi: centre.iter().map(|c| (c + radius).min(1.0)).collect(),
            centre: Some(centre),
        }
    }

    /// The normalised design of a unit-cube point.
    pub fn map(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(self.lo.iter().zip(&self.hi))
            .map(|(u, (a, b))| a + u * (b - a))
            .collect()
    }
}

/// The normalised design of a tire set in `space`: each variable's physical value read from
/// the set's laws and dampings (and a seat variable's from `seat`, the problem's shift seat). A
/// value outside the study's bounds is an error naming it. With one law for both axles
/// (`split = "same"`) the front law is read (`notes` says so when the rear differs). Quantities
/// the study fixes keep the study's values.
pub fn centre_of(
    space: &DesignSpace,
    tires: &TireSet,
    seat: Option<&crate::seat::Seat>,
    field: &str,
    notes: &mut Vec<String>,
) -> Result<Vec<f64>, InputError> {
    use crate::design::Quantity;
    let f = tires.front.law.cm_coefficients();
    let r = tires.rear.law.cm_coefficients();
    let mut x = vec![];
    for v in &space.variables {
        let value = match v.quantity {
            Quantity::Coefficient { rear, index } => [f, r][usize::from(rear)][index],
            Quantity::Damping { rear: false } => tires.front.damping_n_s_per_m,
            Quantity::Damping { rear: true } => tires.rear.damping_n_s_per_m,
            Quantity::SplitRatio => {
                if f[0] == 0.0 {
                    return Err(InputError::new(
                        field,
                        &tires.name,
                        "front c1 = 0: no split ratio",
                    ));
                }
                r[0] / f[0]
            }
            Quantity::Seat(p) => seat.and_then(|s| s.get(p)).ok_or_else(|| {
                InputError::new(field, &tires.name, format!("no seat gives {}", p.name()))
            })?,
        };
        if !(v.lo..=v.hi).contains(&value) {
            return Err(InputError::new(
                field,
                &tires.name,
                format!(
                    "its {} = {} {} is outside the study's bounds [{}, {}]",
                    v.name,
                    crate::limits::fmt_num(value),
                    v.unit,
                    crate::limits::fmt_num(v.lo),
                    crate::limits::fmt_num(v.hi)
                ),
            ));
        }
        x.push((value - v.lo) / (v.hi - v.lo));
    }
    let same = space.split == crate::design::Split::Same;
    if same && (f != r || tires.front.damping_n_s_per_m != tires.rear.damping_n_s_per_m) {
        notes.push(format!(
            "the design space has one law and damping for both axles: the centre is {}'s front law and damping",
            tires.name
        ));
    }
    Ok(x)
}

/// What to analyse (a sharded analysis journals it: [`crate::shard::ShardHeader::sensitivity`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    pub settings: Settings,
    /// The study run whose problem is analysed (default: the first).
    pub run: Option<String>,
    /// `reference` (the study's reference truck), `centre` (of the box), or a tire set (a
    /// built-in name or a tire-set file): the centre of a neighbourhood; `None`: the whole box.
    pub around: Option<String>,
    /// The neighbourhood's half-width, a fraction of each variable's range (default 0.1).
    pub radius: Option<f64>,
    #[serde(skip)]
    pub progress: bool,
}

/// Default `--radius`: ±10 % of each variable's range.
pub const DEFAULT_RADIUS: f64 = 0.1;

/// One variable of the report, with its range in the region (physical units).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportVariable {
    pub name: String,
    pub unit: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub centre: Option<f64>,
}

/// The content of `sensitivity.json` (no timing: the same inputs and seed give the same
/// bytes on any thread count).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub tirelab_version: &'static str,
    pub git_revision: &'static str,
    pub study: String,
    pub study_file: Option<String>,
    pub run: String,
    pub objective: String,
    pub settings: Settings,
    pub region: Region,
    pub variable_names: Vec<String>,
    pub variables: Vec<ReportVariable>,
    pub evaluations: usize,
    pub failed_evaluations: usize,
    /// Evaluations whose design the projection moved (by more than [`PROJECTED_DISTANCE`]).
    pub projected_evaluations: usize,
    pub projected_fraction: f64,
    /// Projected designs that still violate a black-box constraint (objective counted).
    pub infeasible_evaluations: usize,
    /// Variables every projected design shares (spread ≤ [`PINNED_SPREAD`]): their indices
    /// are undefined (`null`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pinned_variables: Vec<String>,
    pub treatment: &'static str,
    pub notes: Vec<String>,
    pub analysis: Analysis,
}

/// How the report treats projection and failures, as written into it.
pub const TREATMENT: &str = "the objective of the projected design f(P(x)) (Clarabel, at the design's own loads) is analysed; \
failed evaluations are left out (Sobol: the whole row; Morris: the elementary effects that need them) and counted";

fn objective_text(p: &Problem) -> String {
    let kind = match &p.objective {
        ObjectiveKind::Mean => "mean γRMS (m/s²)".to_string(),
        ObjectiveKind::Max => "max γRMS (m/s²)".to_string(),
        ObjectiveKind::Weighted(_) => "speed-weighted mean γRMS (m/s²)".to_string(),
        ObjectiveKind::En13059 => "EN 13059 a_w (m/s²)".to_string(),
        ObjectiveKind::A8 => "the shift's A(8) at the seat (m/s²)".to_string(),
        ObjectiveKind::VdvDay => "the shift's daily VDV at the seat (m/s^1.75)".to_string(),
        ObjectiveKind::HoursToAction => {
            "the shift's hours to the A(8) action value, negated (h)".to_string()
        }
    };
    let speeds = match (p.speeds_kmh.first(), p.speeds_kmh.last()) {
        (Some(a), Some(b)) => format!("{a}–{b} km/h ({} speeds)", p.speeds_kmh.len()),
        _ => String::new(),
    };
    let cases: Vec<String> = p
        .load_cases
        .iter()
        .map(|c| format!("{} (weight {})", c.name, c.weight))
        .collect();
    if p.objective.is_shift() {
        // The day's segments carry their own payloads and speeds; the sweeps feed only the
        // envelope's constraints.
        return format!(
            "{kind} (docs/model.md#shift); the constraints on the sweeps over {speeds}, load cases {}",
            cases.join(", ")
        );
    }
    format!("{kind} over {speeds}, load cases {}", cases.join(", "))
}

/// What a set of points gave: the value of each, in order, and how many the projection moved
/// or left infeasible (a sharded analysis journals it per block and sums the counts).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evaluated {
    pub values: Vec<Result<f64, String>>,
    pub projected: usize,
    pub infeasible: usize,
    /// Per variable, the least and greatest normalised value of the projected designs that
    /// were simulated (empty when unknown: a journal written before it was kept).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spread: Vec<[f64; 2]>,
}

/// `a` widened to hold `b` (per variable).
fn widen(a: &mut [[f64; 2]], b: &[f64]) {
    for (r, &x) in a.iter_mut().zip(b) {
        r[0] = r[0].min(x);
        r[1] = r[1].max(x);
    }
}

impl Evaluated {
    /// The evaluations of consecutive point ranges, joined in order.
    pub fn join(parts: impl IntoIterator<Item = Evaluated>) -> Evaluated {
        let mut all = Evaluated {
            values: vec![],
            projected: 0,
            infeasible: 0,
            spread: vec![],
        };
        // The spread is known only if every part that simulated a design knows it.
        let mut known = true;
        for p in parts {
            let simulated = p.values.iter().any(|v| v.is_ok());
            all.values.extend(p.values);
            all.projected += p.projected;
            all.infeasible += p.infeasible;
            if p.spread.is_empty() {
                known &= !simulated;
            } else if all.spread.is_empty() {
                all.spread = p.spread;
            } else {
                for (r, q) in all.spread.iter_mut().zip(&p.spread) {
                    r[0] = r[0].min(q[0]);
                    r[1] = r[1].max(q[1]);
                }
            }
        }
        if !known {
            all.spread.clear();
        }
        all
    }
}

/// An analysis ready to evaluate: the study's run, the region and the sample design, every
/// option checked. The unsharded run evaluates the whole design at once, a shard its blocks
/// ([`Design::blocks`]); both end in [`Prepared::report`].
#[derive(Debug, Clone)]
pub struct Prepared {
    pub study: OptimiseStudy,
    pub options: Options,
    /// Index of the analysed run in the study's runs.
    pub run: usize,
    pub region: Region,
    pub notes: Vec<String>,
    pub design: Design,
}

impl Prepared {
    /// Check `o` against `study` (run, region, settings) and draw the design.
    pub fn new(study: &OptimiseStudy, o: &Options) -> Result<Prepared, Error> {
        let run = match &o.run {
            None => 0,
            Some(name) => study
                .runs
                .iter()
                .position(|r| &r.name == name)
                .ok_or_else(|| {
                    InputError::new(
                        "--run",
                        name,
                        format!(
                            "no such run in study {}: expected one of {}",
                            study.name,
                            study
                                .runs
                                .iter()
                                .map(|r| r.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?,
        };
        let space = &study.runs[run].problem.space;
        let seat = study.runs[run].problem.shift.as_ref().map(|s| &s.seat);
        let dim = space.dim();
        o.settings.validate(dim)?;
        if o.radius.is_some() && o.around.is_none() {
            return Err(InputError::new(
                "--radius",
                o.radius.map(crate::limits::fmt_num).unwrap_or_default(),
                "only with --around DESIGN (the whole box is analysed without it)",
            )
            .into());
        }
        let mut notes = vec![];
        let region = match &o.around {
            None => Region::full(dim),
            Some(a) => {
                let radius =
                    SENSITIVITY_RADIUS.check("--radius", o.radius.unwrap_or(DEFAULT_RADIUS))?;
                let centre = match a.as_str() {
                    "centre" => vec![0.5; dim],
                    "reference" => centre_of(
                        space,
                        &study.reference.tires,
                        seat,
                        "--around reference",
                        &mut notes,
                    )?,
                    other => {
                        let tires = TireSet::load_as(other, "--around").map_err(|e| match e {
                            Error::Input(i) => Error::Input(i.in_source("command line")),
                            e => e,
                        })?;
                        centre_of(space, &tires, seat, "--around", &mut notes)
                            .map_err(|e| e.in_source("command line"))?
                    }
                };
                Region::around(a, centre, radius)
            }
        };
        Ok(Prepared {
            study: study.clone(),
            options: o.clone(),
            run,
            region,
            notes,
            design: Design::new(dim, &o.settings)?,
        })
    }

    /// The run whose problem is analysed.
    pub fn run(&self) -> &crate::study::optimise::Run {
        &self.study.runs[self.run]
    }

    /// What the progress bar and a Ctrl-C name.
    pub fn label(&self) -> String {
        format!("sensitivity {}/{}", self.study.name, self.run().name)
    }

    /// Evaluate `points` of the unit cube (in parallel, in order): the objective of each
    /// projected design.
    pub fn evaluate(&self, points: &[Vec<f64>], progress: bool) -> Result<Evaluated, Error> {
        let problem = &self.run().problem;
        let space = &problem.space;
        let projected = AtomicUsize::new(0);
        let infeasible = AtomicUsize::new(0);
        // Least and greatest of each projected coordinate: min and max do not depend on the
        // order the threads reach them in.
        let spread = Mutex::new(vec![[f64::INFINITY, f64::NEG_INFINITY]; space.dim()]);
        let f = |u: &[f64]| -> Result<f64, String> {
            let x = self.region.map(u);
            let (xp, distance) = Objective::project(problem, &x)
                .map_err(|e| format!("projection of x = {x:?}: {e}"))?;
            if distance > PROJECTED_DISTANCE {
                projected.fetch_add(1, Ordering::Relaxed);
            }
            let ev = problem.evaluate(&xp);
            match ev.objective {
                Some(v) => {
                    if ev.violation > 0.0 {
                        infeasible.fetch_add(1, Ordering::Relaxed);
                    }
                    widen(&mut spread.lock().expect("not poisoned"), &xp);
                    Ok(v)
                }
                None => Err(format!(
                    "design {:?}: {}",
                    space.decode(&xp),
                    ev.failed.unwrap_or_else(|| "no objective".into())
                )),
            }
        };
        let values = super::evaluate(points, &f, &self.label(), progress)?;
        let spread = spread.into_inner().expect("not poisoned");
        Ok(Evaluated {
            spread: if values.iter().any(|v| v.is_ok()) {
                spread
            } else {
                vec![]
            },
            values,
            projected: projected.into_inner(),
            infeasible: infeasible.into_inner(),
        })
    }

    /// The report from the evaluation of every point of the design, in its order.
    pub fn report(&self, ev: &Evaluated) -> Result<Report, Error> {
        let (study, run, region) = (&self.study, self.run(), &self.region);
        let space = &run.problem.space;
        let pinned: Vec<usize> = ev
            .spread
            .iter()
            .enumerate()
            .filter(|(_, r)| r[1] - r[0] <= PINNED_SPREAD)
            .map(|(i, _)| i)
            .collect();
        if !pinned.is_empty() && pinned.len() == space.dim() {
            let ok = ev.values.iter().filter(|v| v.is_ok()).count();
            return Err(InputError::new(
                format!("runs[{}]", self.run),
                &run.name,
                format!(
                    "every one of the {ok} simulated samples projects onto the same design (each \
                     variable spans at most {PINNED_SPREAD:e} of its range once projected): the \
                     constraints leave one feasible design in the {}, so the objective varies by \
                     integration noise only and no sensitivity index is defined",
                    if region.radius.is_some() {
                        "neighbourhood"
                    } else {
                        "box"
                    }
                ),
            )
            .in_source(
                study
                    .path
                    .as_ref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| study.name.clone()),
            )
            .into());
        }
        let mut analysis = super::reduce(&self.design, &ev.values)?;
        super::undefine(&mut analysis, &pinned);
        let mut notes = self.notes.clone();
        let pinned_variables: Vec<String> = pinned
            .iter()
            .map(|&i| space.variables[i].name.clone())
            .collect();
        if !pinned_variables.is_empty() {
            notes.push(pinned_note(&pinned_variables));
        }
        let variables = space
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let phys = |t: f64| v.lo + t * (v.hi - v.lo);
                ReportVariable {
                    name: v.name.clone(),
                    unit: v.unit,
                    lo: phys(region.lo[i]),
                    hi: phys(region.hi[i]),
                    centre: region.centre.as_ref().map(|c| phys(c[i])),
                }
            })
            .collect();
        Ok(Report {
            tirelab_version: env!("CARGO_PKG_VERSION"),
            git_revision: crate::output::GIT_REVISION,
            study: study.name.clone(),
            study_file: study.path.as_ref().map(|p| p.display().to_string()),
            run: run.name.clone(),
            objective: objective_text(&run.problem),
            settings: self.options.settings,
            region: region.clone(),
            variable_names: space.variables.iter().map(|v| v.name.clone()).collect(),
            variables,
            evaluations: analysis.evaluations,
            failed_evaluations: analysis.failed_evaluations,
            projected_evaluations: ev.projected,
            projected_fraction: ev.projected as f64 / analysis.evaluations.max(1) as f64,
            infeasible_evaluations: ev.infeasible,
            pinned_variables,
            treatment: TREATMENT,
            notes,
            analysis,
        })
    }
}

/// What the report (and the warning of `tirelab sensitivity`) says of pinned variables.
pub fn pinned_note(names: &[String]) -> String {
    format!(
        "every projected design has the same {} (the constraints pin {}): {} indices are \
         undefined (null), not integration noise",
        names.join(", "),
        if names.len() == 1 { "it" } else { "them" },
        if names.len() == 1 { "its" } else { "their" }
    )
}

/// Run the analysis on a run of `study`; returns the report and the wall time (s).
pub fn run(study: &OptimiseStudy, o: &Options) -> Result<(Report, f64), Error> {
    let p = Prepared::new(study, o)?;
    let t0 = Instant::now();
    let ev = p.evaluate(&p.design.points, o.progress)?;
    let report = p.report(&ev)?;
    Ok((report, t0.elapsed().as_secs_f64()))
}

/// The default output folder of a study's analysis.
pub fn default_dir(study: &OptimiseStudy) -> std::path::PathBuf {
    Path::new("results").join(format!("sensitivity-{}", study.name))
}
