//! Optimisation studies (`kind = "optimise"`): a design problem (design space, constraints,
//! objective) and one or more optimisation runs (optimiser, seed, budget), each of which may
//! override parts of the problem. The outcome: the recommended tire laws with their certificates.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::constraints::clarabel::check_feasible;
use crate::constraints::envelope::ConstraintValue;
use crate::constraints::LoadSet;
use crate::constraints::{Certificate, RawConstraints};
use crate::criteria::{GammaRmsSettings, WeightedValues};
use crate::design::{Design, RawDesign};
use crate::error::{Error, InputError};
use crate::objective::{
    laden_payloads, LoadCase, Measure, NamedObjective, ObjectiveKind, Problem, Sense,
};
use crate::optimise::{self, InputHash, JournalHeader, RunOutcome, JOURNAL_VERSION, OPTIMISERS};
use crate::sim::{Method, SimParams};
use crate::tire::{TireSet, BUILTIN_TIRE_SETS};
use crate::truck::{default_speeds, Truck};
use crate::vehicle::Payload;
use crate::vehicle::Vehicle;

#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawOptimiseStudy {
    pub schema_version: u32,
    pub name: String,
    pub kind: String,
    #[serde(default)]
    pub description: String,
    pub problem: RawProblem,
    pub runs: Vec<RawRun>,
}

#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawProblem {
    /// A model file (a truck with model extensions): its vehicle, tires (shape factors, shock
    /// advances) and effects are the problem's; the reference defaults to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// Base tire set: shape factors and shock advances are kept from it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire: Option<String>,
    /// The nominal truck the optimum is compared with (default: the base tire set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speeds_kmh: Option<toml::Value>,
    /// mean | max | weighted | en13059 (default mean).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
    #[serde(default)]
    pub design: RawDesign,
    #[serde(default)]
    pub constraints: RawConstraints,
    /// Load cases the objective weights (`[[problem.load_cases]]` name, payload_kg, weight);
    /// default: the unladen truck alone [issue 9].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_cases: Option<Vec<LoadCase>>,
    /// Several objectives (`[[problem.objectives]]` name, measure, load_case, sense,
    /// reference): a multi-objective problem whose Pareto front is reported [issue 10 §1].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objectives: Option<Vec<RawObjective>>,
    /// Uncertain conditions (`[problem.robust]`: manufacturing tolerances, payload range) whose
    /// fixed sample scores every design [issue 10 §3].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::robust::RawRobust>,
}

/// One objective of a multi-objective study, as written.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawObjective {
    pub name: String,
    /// mean_gamma_rms | max_gamma_rms | en13059_aw | lateral_tip_deg | forward_tip_deg.
    pub measure: String,
    /// The load case of a comfort measure (a name of `problem.load_cases`; "unladen" without
    /// load cases); not allowed for the tip angles (always laden raised [conv §9]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_case: Option<String>,
    /// min | max (default: min for comfort, max for the tip angles).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sense: Option<String>,
    /// Hypervolume reference coordinate (default: the reference truck's value, 10 % worse).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<f64>,
}

/// Most objectives a study may name (the exact hypervolume's cost grows quickly with them).
pub const MAX_OBJECTIVES: usize = 5;

/// Validate the objectives of a multi-objective study (one-line errors naming the key).
pub fn validate_objectives(
    raw: &[RawObjective],
    cases: &[LoadCase],
    field: &str,
) -> Result<Vec<NamedObjective>, InputError> {
    if raw.len() < 2 || raw.len() > MAX_OBJECTIVES {
        return Err(InputError::new(
            field,
            raw.len(),
            format!("a multi-objective study names 2 to {MAX_OBJECTIVES} objectives"),
        ));
    }
    let mut out: Vec<NamedObjective> = vec![];
    for (i, o) in raw.iter().enumerate() {
        let f = format!("{field}[{i}]");
        let name = super::validate_name(&format!("{f}.name"), &o.name)?;
        if out.iter().any(|p| p.name == name) {
            return Err(InputError::new(
                format!("{f}.name"),
                &o.name,
                "duplicate objective name",
            ));
        }
        let measure = Measure::ALL
            .iter()
            .find(|(n, _)| *n == o.measure)
            .map(|(_, m)| *m)
            .ok_or_else(|| {
                InputError::new(
                    format!("{f}.measure"),
                    &o.measure,
                    format!(
                        "unknown measure: expected one of {}",
                        Measure::ALL.map(|(n, _)| n).join(", ")
                    ),
                )
            })?;
        let load_case = match (&o.load_case, measure.has_load_case()) {
            (Some(c), true) => {
                if !cases.iter().any(|l| &l.name == c) {
                    return Err(InputError::new(
                        format!("{f}.load_case"),
                        c,
                        format!(
                            "no such load case: expected one of {}",
                            cases
                                .iter()
                                .map(|l| l.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ));
                }
                Some(c.clone())
            }
            (None, true) if cases.len() == 1 => Some(cases[0].name.clone()),
            (None, true) => {
                return Err(InputError::new(
                    format!("{f}.load_case"),
                    "",
                    format!(
                        "missing: {} is measured on one load case ({})",
                        o.measure,
                        cases
                            .iter()
                            .map(|l| l.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ))
            }
            (Some(c), false) => {
                return Err(InputError::new(
                    format!("{f}.load_case"),
                    c,
                    format!(
                        "{} is the laden-raised case (rated load at 3.0 m) [conv §9]: no load case",
                        o.measure
                    ),
                ))
            }
            (None, false) => None,
        };
        let sense = match o.sense.as_deref() {
            None => measure.natural_sense(),
            Some("min") => Sense::Min,
            Some("max") => Sense::Max,
            Some(other) => {
                return Err(InputError::new(
                    format!("{f}.sense"),
                    other,
                    "expected min or max",
                ))
            }
        };
        if let Some(r) = o.reference {
            if !r.is_finite() {
                return Err(InputError::new(
                    format!("{f}.reference"),
                    r,
                    "must be a finite number (the hypervolume reference coordinate)",
                ));
            }
        }
        out.push(NamedObjective {
            name,
            measure,
            load_case,
            sense,
            reference: o.reference,
        });
    }
    Ok(out)
}

/// Validate the load cases of a study (one-line errors naming the key).
pub fn validate_load_cases(cases: &[LoadCase], field: &str) -> Result<(), InputError> {
    if cases.is_empty() {
        return Err(InputError::new(field, "[]", "give at least one load case"));
    }
    for (i, c) in cases.iter().enumerate() {
        let f = format!("{field}[{i}]");
        super::validate_name(&format!("{f}.name"), &c.name)?;
        if cases[..i].iter().any(|o| o.name == c.name) {
            return Err(InputError::new(
                format!("{f}.name"),
                &c.name,
                "duplicate load case name",
            ));
        }
        let max = 2.0 * Payload::RATED_KG;
        if !c.payload_kg.is_finite() || !(0.0..=max).contains(&c.payload_kg) {
            return Err(InputError::new(
                format!("{f}.payload_kg"),
                c.payload_kg,
                format!("must be within 0..={max} kg (twice the FD20's rated load)"),
            ));
        }
        if !c.weight.is_finite() || c.weight < 0.0 {
            return Err(InputError::new(
                format!("{f}.weight"),
                c.weight,
                "must be finite and >= 0",
            ));
        }
    }
    if cases.iter().map(|c| c.weight).sum::<f64>() <= 0.0 {
        return Err(InputError::new(
            format!("{field}[*].weight"),
            0,
            "the weights must not all be zero",
        ));
    }
    Ok(())
}

#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawRun {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    pub budget: usize,
    /// Points per parallel batch (default 2: both cores).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub batch: Option<usize>,
    /// NSGA-II's population (default: 4 per design variable within 12..=40).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
    /// With `[problem.robust]`: optimise the robust statistic (default true) or the nominal
    /// objective (false; the robust figures are still reported, to show what the nominal
    /// optimum loses under the conditions).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust_objective: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    /// A multi-objective study reports a front per group of runs (a design family, say) beside
    /// the study's own [issue 10 §2]; either every run names its group or none does.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
    #[serde(default)]
    pub design: RawDesign,
    #[serde(default)]
    pub constraints: RawConstraints,
}

/// One validated run.
#[derive(Debug, Clone)]
pub struct Run {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    pub budget: usize,
    pub batch: usize,
    /// NSGA-II's population (`None`: its default).
    pub population: Option<usize>,
    /// The group whose front this run's evaluations join ([`RawRun::group`]).
    pub group: Option<String>,
    pub problem: Problem,
    /// Fingerprint of the resolved problem and run settings (journal ownership).
    pub fingerprint: String,
}

#[derive(Debug, Clone)]
pub struct OptimiseStudy {
    pub path: Option<PathBuf>,
    pub raw: RawOptimiseStudy,
    pub name: String,
    pub reference: Truck,
    pub reference_name: String,
    pub runs: Vec<Run>,
    /// The simulation settings of every run and of the reference sweep ([`Self::set_sim`]).
    pub sim: SimParams,
    /// Every file the study names (the study file once loaded, tire, vehicle and model
    /// files), by content: a journal written with other contents is not resumed.
    pub inputs: Vec<InputHash>,
}

/// FNV-1a 64, hex: a content hash to notice a changed input (not a defence against forgery).
pub(crate) fn fnv(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// The hash of an input file: its bytes and the values resolved from it (which cover the files
/// it names in turn, such as a model file's tire and vehicle files).
fn file_input(input: &str, path: &Path, resolved: &str) -> Result<InputHash, InputError> {
    let mut bytes =
        std::fs::read(path).map_err(|e| InputError::new(input, path.display(), e.to_string()))?;
    bytes.extend_from_slice(resolved.as_bytes());
    Ok(InputHash {
        input: input.into(),
        source: path.display().to_string(),
        hash: fnv(&bytes),
    })
}

/// The optimisation studies' simulation settings by default: the production integrator, no
/// contact statistics (not reported).
fn default_sim() -> SimParams {
    SimParams {
        contact_stats: false,
        ..Default::default()
    }
}

fn load_tires(v: &str, dir: &Path, field: &str) -> Result<TireSet, InputError> {
    let src = if BUILTIN_TIRE_SETS.contains(&v) {
        v.to_string()
    } else {
        let p = dir.join(v);
        if let Err(e) = std::fs::metadata(&p) {
            return Err(InputError::new(
                field,
                v,
                format!(
                    "not a built-in ({}) and {} (looked for {})",
                    BUILTIN_TIRE_SETS.join(", "),
                    crate::error::os_reason(&e),
                    p.display()
                ),
            ));
        }
        p.display().to_string()
    };
    TireSet::load_as(&src, field).map_err(|e| match e {
        Error::Input(i) => i,
        other => InputError::new(field, v, other.to_string()),
    })
}

/// Stability table of a truck [conv §9]: rated load, raised 3.0 m.
pub fn truck_stability(t: &Truck) -> Result<crate::statics::Stability, Error> {
    let tires = crate::statics::static_tires(&t.tires, &t.effects)?;
    crate::statics::stability(
        &t.vehicle,
        &tires,
        Payload::RATED_KG,
        crate::statics::DEFAULT_LIFT_M,
    )
}

/// The reference truck's laden-raised lateral and forward tip angles (degrees).
fn reference_tip(t: &Truck) -> Result<[f64; 2], Error> {
    let s = truck_stability(t)?;
    let c = s.case("laden-raised").ok_or_else(|| {
        InputError::new(
            "problem.reference",
            &s.tire,
            "no laden-raised stability case",
        )
    })?;
    Ok([c.lateral_tip_deg, c.forward_tip_deg.unwrap_or(0.0)])
}

impl OptimiseStudy {
    pub fn validate(raw: RawOptimiseStudy, dir: &Path) -> Result<OptimiseStudy, InputError> {
        if raw.schema_version != super::SCHEMA_VERSION {
            return Err(InputError::new(
                "schema_version",
                raw.schema_version,
                format!(
                    "this tirelab reads schema version {}",
                    super::SCHEMA_VERSION
                ),
            ));
        }
        let name = super::validate_name("name", &raw.name)?;
        if raw.runs.is_empty() {
            return Err(InputError::new(
                "runs",
                "[]",
                "empty list: an optimisation study needs at least one run",
            ));
        }
        let p = &raw.problem;
        let model_truck = match &p.model {
            None => None,
            Some(m) => {
                if p.vehicle.is_some() || p.tire.is_some() {
                    return Err(InputError::new(
                        "problem.model",
                        m,
                        "a model file replaces vehicle and tire: give one or the other",
                    ));
                }
                let path = dir.join(m);
                Some(
                    crate::model_file::load(&path)
                        .map_err(|e| InputError::new("problem.model", m, e.to_string()))?,
                )
            }
        };
        let mut inputs = vec![];
        if let (Some(t), Some(m)) = (&model_truck, &p.model) {
            inputs.push(file_input(
                "model file",
                &dir.join(m),
                &format!("{:?}{:?}{:?}", t.vehicle, t.tires, t.effects),
            )?);
        }
        let vehicle = match (&model_truck, p.vehicle.as_deref()) {
            (Some(t), _) => t.vehicle.clone(),
            (None, None | Some("fd20")) => Vehicle::fd20(),
            (None, Some(v)) => {
                let path = dir.join(v);
                let vehicle = Vehicle::load(&path.display().to_string())
                    .map_err(|e| InputError::new("problem.vehicle", v, e.to_string()))?;
                inputs.push(file_input("vehicle file", &path, &format!("{vehicle:?}"))?);
                vehicle
            }
        };
        let base_name = p.tire.clone().unwrap_or_else(|| {
            if model_truck.is_some() {
                "model".into()
            } else {
                "pneumatic".into()
            }
        });
        let base = match &model_truck {
            Some(t) => t.tires.clone(),
            None => load_tires(&base_name, dir, "problem.tire")?,
        };
        if model_truck.is_none() && !BUILTIN_TIRE_SETS.contains(&base_name.as_str()) {
            inputs.push(file_input(
                "tire file",
                &dir.join(&base_name),
                &format!("{base:?}"),
            )?);
        }
        if let Some(r) = p.reference.as_deref() {
            if !BUILTIN_TIRE_SETS.contains(&r) {
                let t = load_tires(r, dir, "problem.reference")?;
                inputs.push(file_input(
                    "reference tire file",
                    &dir.join(r),
                    &format!("{t:?}"),
                )?);
            }
        }
        let effects = model_truck
            .as_ref()
            .map(|t| t.effects.clone())
            .unwrap_or_default();
        let (reference_name, reference) = match (&p.reference, &model_truck) {
            (Some(r), _) => (
                r.clone(),
                Truck::new(vehicle.clone(), load_tires(r, dir, "problem.reference")?)?,
            ),
            (None, Some(t)) => (
                format!("model {}", p.model.clone().unwrap_or_default()),
                t.clone(),
            ),
            (None, None) => (
                base_name.clone(),
                Truck::new(vehicle.clone(), base.clone())?,
            ),
        };
        let speeds_kmh = match &p.speeds_kmh {
            None => default_speeds(),
            Some(v) => super::parse_speed_value(v, "problem.speeds_kmh")?,
        };
        // Design wheel loads: the most loaded wheel of each axle in the reference truck's
        // static equilibrium (the axle loads are statically determinate; the left/right split
        // depends weakly on the laws, and every reported design is re-certified at its own
        // equilibrium).
        let eq = reference
            .checked_equilibrium(
                &format!("problem.reference {reference_name}"),
                &format!("problem.vehicle {}", p.vehicle.as_deref().unwrap_or("fd20")),
            )
            .map_err(|e| {
                let src = e.source.clone();
                InputError {
                    source: String::new(),
                    reason: format!("{} (with {src})", e.reason),
                    ..e
                }
            })?;
        let w = LoadSet::axle_max(eq.wheel_loads_n);
        let load_cases = match &p.load_cases {
            None => vec![LoadCase::unladen()],
            Some(c) => {
                validate_load_cases(c, "problem.load_cases")?;
                c.clone()
            }
        };
        let objectives = match &p.objectives {
            None => vec![],
            Some(o) => validate_objectives(o, &load_cases, "problem.objectives")?,
        };
        let robust = p
            .robust
            .as_ref()
            .map(|r| r.resolve("problem.robust"))
            .transpose()?;
        if robust.is_some() && !objectives.is_empty() {
            return Err(InputError::new(
                "problem.robust",
                "",
                "robust objectives are single-objective: remove [[problem.objectives]] or [problem.robust]",
            ));
        }
        // The reference truck's laden equilibria start the own-load fixed point of every
        // laden static case (and of the capacity, at the rated load).
        let reference_loads = |payload_kg: f64| -> Result<[f64; 2], InputError> {
            let mut t = reference.clone();
            t.vehicle = t.vehicle.with_payload(Some(Payload::travel(payload_kg)));
            t.equilibrium()
                .map(|eq| LoadSet::axle_max(eq.wheel_loads_n))
                .map_err(|e| {
                    InputError::new(
                        "problem.reference",
                        &reference_name,
                        format!("no static equilibrium with {payload_kg} kg: {e}"),
                    )
                })
        };
        let pb = [
            base.front.lower_shape.eval(1.0),
            base.rear.lower_shape.eval(1.0),
        ];
        let mut runs = vec![];
        for (i, r) in raw.runs.iter().enumerate() {
            let f = format!("runs[{i}]");
            if raw.runs[..i].iter().any(|o| o.name == r.name) {
                return Err(InputError::new(
                    format!("{f}.name"),
                    &r.name,
                    "duplicate run name",
                ));
            }
            super::validate_name(&format!("{f}.name"), &r.name)?;
            if !OPTIMISERS.contains(&r.optimiser.as_str()) {
                return Err(InputError::new(
                    format!("{f}.optimiser"),
                    &r.optimiser,
                    format!(
                        "unknown optimiser: expected one of {}",
                        OPTIMISERS.join(", ")
                    ),
                ));
            }
            crate::limits::BUDGET.check_count(&format!("{f}.budget"), r.budget as u64)?;
            let batch = r.batch.unwrap_or(2);
            crate::limits::BATCH.check_count(&format!("{f}.batch"), batch as u64)?;
            let multi = crate::optimise::MULTI_OBJECTIVE.contains(&r.optimiser.as_str());
            if multi && objectives.is_empty() {
                return Err(InputError::new(
                    format!("{f}.optimiser"),
                    &r.optimiser,
                    "searches for a Pareto front: name at least two [[problem.objectives]]",
                ));
            }
            match &r.group {
                Some(_) if objectives.is_empty() => {
                    return Err(InputError::new(
                        format!("{f}.group"),
                        r.group.as_deref().unwrap_or_default(),
                        "groups are fronts: only for a study with [[problem.objectives]]",
                    ))
                }
                Some(g) => {
                    super::validate_name(&format!("{f}.group"), g)?;
                }
                None if raw.runs.iter().any(|o| o.group.is_some()) => {
                    return Err(InputError::new(
                        format!("{f}.group"),
                        "(missing)",
                        "another run names a group: every run needs one",
                    ))
                }
                None => {}
            }
            if let Some(n) = r.population {
                if r.optimiser != "nsga2" {
                    return Err(InputError::new(
                        format!("{f}.population"),
                        n,
                        "only for optimiser = \"nsga2\"",
                    ));
                }
                crate::limits::POPULATION.check_count(&format!("{f}.population"), n as u64)?;
            }
            let design = p.design.merged(&r.design);
            let space = design.resolve().map_err(|e| e.under(&f))?;
            let raw_cons = p.constraints.merged(&r.constraints);
            let capacity = raw_cons.capacity_factor.is_some();
            let laden_p = laden_payloads(&load_cases, capacity);
            let laden_names: Vec<String> = laden_p
                .iter()
                .map(|&m| {
                    load_cases
                        .iter()
                        .find(|c| c.payload_kg == m)
                        .map_or("rated".to_string(), |c| c.name.clone())
                })
                .collect();
            let loads = LoadSet {
                unladen: w,
                laden: laden_p
                    .iter()
                    .map(|&m| reference_loads(m))
                    .collect::<Result<_, _>>()?,
                rated: if capacity {
                    Some(reference_loads(Payload::RATED_KG)?)
                } else {
                    None
                },
            };
            let tip_ref = match raw_cons.tip_floor_fraction {
                None => None,
                Some(_) => Some(reference_tip(&reference).map_err(|e| {
                    InputError::new(
                        "problem.reference",
                        &reference_name,
                        format!("no stability table: {e}"),
                    )
                })?),
            };
            let cons = raw_cons
                .resolve(&loads, &laden_names, pb, tip_ref)
                .map_err(|e| e.under(&f))?;
            // Air times and peak forces need the contact state at every sample.
            let air_time = cons.max_air_time_s.is_some() || cons.max_peak_force_factor.is_some();
            let objective_name = r
                .objective
                .clone()
                .or_else(|| p.objective.clone())
                .unwrap_or_else(|| "mean".into());
            let objective =
                ObjectiveKind::parse(&objective_name, p.weights.as_deref(), speeds_kmh.len())
                    .map_err(|e| e.under(&f))?;
            if let Err((status, culprits)) = check_feasible(&space, &cons) {
                return Err(InputError::new(
                    format!("{f}.constraints"),
                    format!("Clarabel status {status}"),
                    if culprits.is_empty() {
                        "the constraint set is empty within the design bounds".to_string()
                    } else {
                        format!("no design within the bounds satisfies the constraints; relaxing any of [{}] makes it feasible", culprits.join("; "))
                    },
                ));
            }
            let fingerprint = fnv((format!(
                "{}|{}|{:?}|{:?}|{:?}|{:?}|{}|{}|{}|{}|{}",
                env!("CARGO_PKG_VERSION"),
                raw.name,
                serde_json::to_string(&design).unwrap_or_default(),
                serde_json::to_string(&cons).unwrap_or_default(),
                objective,
                speeds_kmh,
                r.optimiser,
                r.seed,
                r.budget,
                batch,
                serde_json::to_string(&load_cases).unwrap_or_default()
            ) + &match (&robust, r.robust_objective.unwrap_or(true)) {
                (Some(rb), on) => format!(
                    "|robust {}|{on}",
                    serde_json::to_string(rb).unwrap_or_default()
                ),
                (None, _) => String::new(),
            } + &if objectives.is_empty() {
                String::new()
            } else {
                format!(
                    "|{}|{:?}",
                    serde_json::to_string(&objectives).unwrap_or_default(),
                    r.population
                )
            })
                .as_bytes());
            runs.push(Run {
                name: r.name.clone(),
                optimiser: r.optimiser.clone(),
                seed: r.seed,
                budget: r.budget,
                batch,
                population: r.population,
                group: r.group.clone(),
                problem: Problem {
                    vehicle: vehicle.clone(),
                    base: base.clone(),
                    space,
                    constraints: cons,
                    speeds_kmh: speeds_kmh.clone(),
                    objective,
                    load_cases: load_cases.clone(),
                    // Air times need the contact geometry at every sample near an obstacle.
                    sim: SimParams {
                        contact_stats: air_time,
                        ..default_sim()
                    },
                    gamma: GammaRmsSettings::default(),
                    effects: effects.clone(),
                    objectives: objectives.clone(),
                    robust: robust.clone(),
                    robust_objective: robust.is_some() && r.robust_objective.unwrap_or(true),
                },
                fingerprint,
            });
        }
        Ok(OptimiseStudy {
            path: None,
            raw,
            name,
            reference,
            reference_name,
            runs,
            sim: default_sim(),
            inputs,
        })
    }

    /// Record the study file it was read from (`text`: its content, part of every journal's
    /// fingerprint).
    pub fn set_source(&mut self, path: &Path, text: &str) {
        self.path = Some(path.to_path_buf());
        self.inputs.retain(|i| i.input != "study file");
        self.inputs.insert(
            0,
            InputHash {
                input: "study file".into(),
                source: path.display().to_string(),
                hash: fnv(text.as_bytes()),
            },
        );
    }

    /// Simulate every run and the reference with `sim` (the CLI's `--method`, `--tolerance`,
    /// `--step-ms`), already validated; contact statistics stay off (not reported).
    pub fn set_sim(&mut self, sim: SimParams) {
        self.sim = SimParams {
            contact_stats: false,
            ..sim
        };
        for r in &mut self.runs {
            // A run that constrains air times keeps the contact statistics it needs.
            r.problem.sim = SimParams {
                contact_stats: r.problem.sim.contact_stats,
                ..self.sim
            };
        }
    }

    /// The header of run `run`'s journal: the run, its resolved problem's fingerprint and every
    /// input by content, the simulation settings and the tirelab version included.
    pub fn journal_header(&self, run: &Run) -> JournalHeader {
        let mut inputs = self.inputs.clone();
        let gamma = run.problem.gamma;
        inputs.push(InputHash {
            input: "simulation settings".into(),
            source: format!(
                "(--method, --tolerance, --step-ms: now {})",
                method_text(&self.sim.method)
            ),
            hash: fnv(format!("{:?}{gamma:?}", self.sim).as_bytes()),
        });
        let version = env!("CARGO_PKG_VERSION");
        inputs.push(InputHash {
            input: "tirelab version".into(),
            source: version.into(),
            hash: fnv(version.as_bytes()),
        });
        JournalHeader {
            tirelab_journal: JOURNAL_VERSION,
            study: self.name.clone(),
            run: run.name.clone(),
            optimiser: run.optimiser.clone(),
            seed: run.seed,
            fingerprint: run.fingerprint.clone(),
            inputs,
        }
    }

    pub fn evaluations(&self) -> usize {
        self.runs.iter().map(|r| r.budget).sum()
    }
}

fn method_text(m: &Method) -> String {
    match *m {
        Method::Rk4 { step_s } => format!("rk4, step {} ms", step_s * 1e3),
        Method::Dopri5 { tolerance, .. } => format!("dopri5, tolerance {tolerance:e}"),
    }
}

/// A recommended design with everything a tire maker needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Recommended {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    /// Exported tire set (relative to the output folder); `--tire` accepts it.
    pub tire_file: String,
    pub objective: f64,
    pub mean_gamma_rms_ms2: f64,
    pub gamma_rms_ms2: Vec<f64>,
    pub speeds_kmh: Vec<f64>,
    pub evaluations: usize,
    pub failed_evaluations: usize,
    pub design: Design,
    pub certificate: Certificate,
    pub en13059: WeightedValues,
    /// Improvement of the mean γRMS over the reference truck (fraction, positive = better).
    pub improvement: f64,
    /// Mean γRMS laden (the first laden load case, else the rated load in travel).
    pub laden_mean_gamma_rms_ms2: Option<f64>,
    pub laden_improvement: Option<f64>,
    /// Every constraint at the design's own equilibria and sweeps [issue 9].
    pub constraints: Vec<ConstraintValue>,
    /// No constraint violated (Deb's best is infeasible when the run found no feasible design).
    pub feasible: bool,
    /// Certified stiffness range of each axle (cm): k ≥ k_min on [0, range]; exported.
    pub certified_range_cm: [f64; 2],
    /// Mean γRMS of each load case.
    pub load_cases: Vec<CaseResult>,
    /// The stability table [conv §9] (rated load; raised 3.0 m); empty if it has none.
    pub stability: Vec<crate::statics::StabilityCase>,
    /// Under the study's `[problem.robust]` conditions: the objective at each, their mean and
    /// quantile, and the nominal objective [issue 10 §3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::robust::RobustStats>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseResult {
    pub name: String,
    pub payload_kg: f64,
    pub weight: f64,
    pub mean_gamma_rms_ms2: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReferenceResult {
    pub name: String,
    pub speeds_kmh: Vec<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    pub mean_gamma_rms_ms2: f64,
    pub en13059: WeightedValues,
    /// Laden (as [`Recommended::laden_mean_gamma_rms_ms2`]) and its payload.
    pub laden_mean_gamma_rms_ms2: Option<f64>,
    pub laden_payload_kg: f64,
    pub stability: Vec<crate::statics::StabilityCase>,
}

#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    pub budget: usize,
    pub family: crate::design::Family,
    pub split: crate::design::Split,
    pub constraints: crate::constraints::Constraints,
    pub variables: Vec<crate::design::Variable>,
    pub evaluations: usize,
    pub replayed: usize,
    pub best_objective: Option<f64>,
    pub best_so_far: Vec<Option<f64>>,
    pub mean_projection_distance: f64,
    /// Evaluations that satisfied every constraint; 0 means no design is recommended.
    pub feasible_evaluations: usize,
    /// The smallest total violation seen when none was feasible.
    pub best_violation: Option<f64>,
    pub journal: String,
    pub wall_time_s: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct OptimiseResults {
    pub study: String,
    pub kind: String,
    pub description: String,
    pub study_file: Option<String>,
    pub tirelab_version: &'static str,
    pub git_revision: &'static str,
    pub inputs: RawOptimiseStudy,
    /// The integrator of every run (`--method`, `--tolerance`, `--step-ms`).
    pub method: Method,
    pub sample_rate_hz: f64,
    pub reference: ReferenceResult,
    pub recommended: Vec<Recommended>,
    pub runs: Vec<RunReport>,
    /// A multi-objective study's `objectives`, `pareto` front, `hypervolume` and `knee`
    /// [issue 10 §1].
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub front: Option<super::front::Front>,
    pub timing: super::run::Timing,
}

/// What one optimisation run computed: the run's report (less what the study says about it) and
/// its recommended design, if any. The unit of work that [`crate::shard`] deals to shards.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunItem {
    pub name: String,
    pub evaluations: usize,
    pub replayed: usize,
    pub best_objective: Option<f64>,
    pub best_so_far: Vec<Option<f64>>,
    pub mean_projection_distance: f64,
    pub feasible_evaluations: usize,
    pub best_violation: Option<f64>,
    pub wall_time_s: f64,
    pub recommended: Option<Recommended>,
}

/// The payload of the laden comparison: the first laden load case, else the rated load in travel.
fn laden_kg(study: &OptimiseStudy) -> f64 {
    study.runs[0]
        .problem
        .load_cases
        .iter()
        .find(|c| c.payload_kg > 0.0)
        .map_or(Payload::RATED_KG, |c| c.payload_kg)
}

/// Mean γRMS of `t` laden with `kg` (None when it has no laden equilibrium).
fn laden_mean(t: &Truck, kg: f64, speeds: &[f64], params: &SimParams) -> Option<f64> {
    let mut t = t.clone();
    t.vehicle = t.vehicle.with_payload(Some(Payload::travel(kg)));
    t.sweep(speeds, params, &GammaRmsSettings::default())
        .ok()
        .map(|s| s.mean_gamma_rms_ms2)
}

/// The reference truck's sweep, EN 13059 run, laden mean and stability table.
pub fn reference(study: &OptimiseStudy) -> Result<ReferenceResult, Error> {
    let params = study.sim;
    let gamma = GammaRmsSettings::default();
    let speeds = study.runs[0].problem.speeds_kmh.clone();
    let rs = study.reference.sweep(&speeds, &params, &gamma)?;
    let laden_kg = laden_kg(study);
    Ok(ReferenceResult {
        name: study.reference_name.clone(),
        speeds_kmh: rs.speeds_kmh.clone(),
        gamma_rms_ms2: rs.gamma_rms_ms2.clone(),
        mean_gamma_rms_ms2: rs.mean_gamma_rms_ms2,
        en13059: study.reference.en13059(&rs.equilibrium, &params)?,
        laden_mean_gamma_rms_ms2: laden_mean(&study.reference, laden_kg, &speeds, &params),
        laden_payload_kg: laden_kg,
        stability: truck_stability(&study.reference)
            .map(|s| s.cases)
            .unwrap_or_default(),
    })
}

/// The resume hint of an interrupted run, and the error naming what was interrupted.
fn interrupted(study: &OptimiseStudy, dir: &Path, e: Error, what: String) -> Error {
    match e {
        // Ctrl-C: the journals hold every finished evaluation; say how to go on from them.
        Error::Interrupted { .. } => Error::Interrupted {
            what,
            resume: Some(format!(
                "the journals in {} are intact: resume with `tirelab study {} --out {} --resume`",
                dir.join("journals").display(),
                study
                    .path
                    .as_ref()
                    .map_or("FILE".into(), |p| p.display().to_string()),
                dir.display()
            )),
        },
        e => e,
    }
}

/// Run optimisation `run` of `study` (journal `dir/journals/<run>.jsonl`, resumed if `resume`)
/// and evaluate its recommended design (the improvements over the reference are [`assemble`]'s).
pub fn run_one(
    study: &OptimiseStudy,
    run: &Run,
    dir: &Path,
    resume: bool,
    progress: bool,
) -> Result<RunItem, Error> {
    let tr = Instant::now();
    let params = study.sim;
    let gamma = GammaRmsSettings::default();
    let speeds = run.problem.speeds_kmh.clone();
    let laden_kg = laden_kg(study);
    let journal = dir.join("journals").join(format!("{}.jsonl", run.name));
    let header: JournalHeader = study.journal_header(run);
    crate::cancel::check("", None)
        .map_err(|e| interrupted(study, dir, e, format!("study {}", study.name)))?;
    let out: RunOutcome = optimise::optimise_with(
        &run.problem,
        &run.optimiser,
        run.population,
        run.seed,
        run.budget,
        run.batch,
        Some((journal, header)),
        resume,
        progress.then(|| format!("{}/{}", study.name, run.name)),
    )
    .map_err(|e| {
        interrupted(
            study,
            dir,
            e,
            format!("study {} run {}", study.name, run.name),
        )
    })?;
    let mean_dist = out
        .entries
        .iter()
        .map(|e| e.projection_distance)
        .sum::<f64>()
        / out.entries.len().max(1) as f64;
    // Only a feasible design is recommended (Deb's best is infeasible when the run found
    // none: the run report says so).
    let mut recommended = None;
    if let Some(bi) = out.best_index.filter(|&i| out.entries[i].feasible()) {
        let e = &out.entries[bi];
        let design = run.problem.space.decode(&e.projected);
        let truck = run.problem.truck(&design);
        let eq = truck.equilibrium()?;
        let sweep = truck.sweep(&speeds, &params, &gamma)?;
        let en = truck.en13059(&eq, &params)?;
        // Certified at the design's own loads (the fixed point's), not the reference's.
        let own = match run.problem.own_loads(&design) {
            Ok(l) => run.problem.constraints.with_loads(&l),
            Err(_) => run.problem.constraints.clone(),
        };
        let certificate = own.certify(&design, eq.deflections_m, eq.stiffness_n_per_m);
        let ev = run.problem.evaluate(&e.projected);
        let kmin = run.problem.constraints.min_stiffness_n_per_cm;
        let range = [design.front_cm, design.rear_cm]
            .map(|c| crate::constraints::envelope::certified_range_cm(&c, kmin));
        let laden = laden_mean(&truck, laden_kg, &speeds, &params);
        // A robust run's evaluation carries its figures; a nominal run in a robust study is
        // put through the same conditions, to show what it loses under them.
        let robust = match (&ev.robust, &run.problem.robust) {
            (Some(st), _) => Some(st.clone()),
            (None, Some(_)) => Some(
                run.problem
                    .robust_stats(&design, ev.objective.unwrap_or(f64::NAN))
                    .map_err(|e| InputError::new(format!("runs.{}", run.name), "robust", e))?,
            ),
            (None, None) => None,
        };
        recommended = Some(Recommended {
            name: run.name.clone(),
            optimiser: run.optimiser.clone(),
            seed: run.seed,
            tire_file: format!("tires/{}.toml", run.name),
            objective: e.objective.unwrap_or(f64::INFINITY),
            mean_gamma_rms_ms2: sweep.mean_gamma_rms_ms2,
            gamma_rms_ms2: sweep.gamma_rms_ms2.clone(),
            speeds_kmh: speeds.clone(),
            evaluations: out.evaluations,
            failed_evaluations: out.failed_evaluations,
            design,
            certificate,
            en13059: en,
            improvement: 0.0,
            laden_improvement: None,
            laden_mean_gamma_rms_ms2: laden,
            feasible: ev.failed.is_none() && ev.violation <= 0.0,
            constraints: ev.constraints,
            certified_range_cm: range,
            stability: run
                .problem
                .stability(&design)
                .map(|s| s.cases)
                .unwrap_or_default(),
            robust,
            load_cases: run
                .problem
                .load_cases
                .iter()
                .zip(&ev.case_mean_gamma_rms_ms2)
                .map(|(c, m)| CaseResult {
                    name: c.name.clone(),
                    payload_kg: c.payload_kg,
                    weight: c.weight,
                    mean_gamma_rms_ms2: *m,
                })
                .collect(),
        });
    }
    Ok(RunItem {
        name: run.name.clone(),
        evaluations: out.evaluations,
        replayed: out.replayed,
        best_objective: out.best_objective,
        best_so_far: out.best_so_far,
        mean_projection_distance: mean_dist,
        feasible_evaluations: out.entries.iter().filter(|e| e.feasible()).count(),
        best_violation: out
            .best_index
            .map(|i| out.entries[i].violation())
            .filter(|v| *v > 0.0),
        wall_time_s: tr.elapsed().as_secs_f64(),
        recommended,
    })
}

/// The exported tire set of a recommended design (`tires/<run>.toml`): the design's laws with
/// their certified ranges.
fn recommended_tires(study: &OptimiseStudy, run: &Run, rec: &Recommended) -> TireSet {
    let mut set = run.problem.truck(&rec.design).tires;
    set.front.certified_range_cm = Some(rec.certified_range_cm[0]);
    set.rear.certified_range_cm = Some(rec.certified_range_cm[1]);
    set.name = format!("{}-{}", study.name, run.name);
    set.description = format!(
        "tirelab {} optimum of study {} run {} ({}, seed {}): mean γRMS {:.4} m/s² over {} speeds",
        env!("CARGO_PKG_VERSION"),
        study.name,
        run.name,
        run.optimiser,
        run.seed,
        rec.mean_gamma_rms_ms2,
        rec.speeds_kmh.len()
    );
    set
}

/// The results of `study` from its reference and one [`RunItem`] per run, in the study's order
/// (a whole run's, or a merge of shards'); with the exported tire sets.
///
/// A multi-objective study's front is selected from every run's evaluations, read back from
/// `dir/journals/` (where a whole run writes them and a merge copies them), so that a merge of
/// shards selects from the very entries an unsharded run holds.
pub fn assemble(
    study: &OptimiseStudy,
    reference: ReferenceResult,
    items: Vec<RunItem>,
    timing: super::run::Timing,
    dir: &Path,
) -> Result<(OptimiseResults, Vec<(String, TireSet)>), Error> {
    let params = study.sim;
    let mut recommended = vec![];
    let mut reports = vec![];
    let mut tires = vec![];
    for (run, item) in study.runs.iter().zip(items) {
        if let Some(mut rec) = item.recommended {
            rec.improvement = 1.0 - rec.mean_gamma_rms_ms2 / reference.mean_gamma_rms_ms2;
            rec.laden_improvement = rec
                .laden_mean_gamma_rms_ms2
                .zip(reference.laden_mean_gamma_rms_ms2)
                .map(|(a, b)| 1.0 - a / b);
            tires.push((rec.tire_file.clone(), recommended_tires(study, run, &rec)));
            recommended.push(rec);
        }
        reports.push(RunReport {
            name: run.name.clone(),
            optimiser: run.optimiser.clone(),
            seed: run.seed,
            budget: run.budget,
            family: run.problem.space.family,
            split: run.problem.space.split,
            constraints: run.problem.constraints.clone(),
            variables: run.problem.space.variables.clone(),
            evaluations: item.evaluations,
            replayed: item.replayed,
            best_objective: item.best_objective,
            best_so_far: item.best_so_far,
            mean_projection_distance: item.mean_projection_distance,
            feasible_evaluations: item.feasible_evaluations,
            best_violation: item.best_violation,
            journal: format!("journals/{}.jsonl", run.name),
            wall_time_s: item.wall_time_s,
        });
    }
    let front = if study.runs.iter().any(|r| !r.problem.objectives.is_empty()) {
        let mut outcomes = vec![];
        for run in &study.runs {
            let path = dir.join("journals").join(format!("{}.jsonl", run.name));
            let entries = crate::optimise::journal::read(&path, &study.journal_header(run))?
                .map(|r| r.entries)
                .unwrap_or_default();
            outcomes.push((run, entries));
        }
        match super::front::select(study, &outcomes)? {
            Some((f, t)) => {
                tires.extend(t);
                Some(f)
            }
            None => None,
        }
    } else {
        None
    };
    Ok((
        OptimiseResults {
            study: study.name.clone(),
            kind: "optimise".into(),
            description: study.raw.description.clone(),
            study_file: study.path.as_ref().map(|p| p.display().to_string()),
            tirelab_version: env!("CARGO_PKG_VERSION"),
            git_revision: crate::output::GIT_REVISION,
            inputs: study.raw.clone(),
            method: params.method,
            sample_rate_hz: params.sample_rate_hz,
            reference,
            recommended,
            runs: reports,
            front,
            timing,
        },
        tires,
    ))
}

/// Run every optimisation of the study; journals go to `dir/journals/`.
pub fn run(
    study: &OptimiseStudy,
    dir: &Path,
    resume: bool,
    progress: bool,
) -> Result<(OptimiseResults, Vec<(String, TireSet)>), Error> {
    let t0 = Instant::now();
    let reference = reference(study)?;
    let mut items = vec![];
    for run in &study.runs {
        items.push(run_one(study, run, dir, resume, progress)?);
    }
    let timing = super::run::Timing {
        wall_time_s: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    };
    assemble(study, reference, items, timing, dir)
}
