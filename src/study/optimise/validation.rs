//! Validation of an optimisation study file into an [`OptimiseStudy`]: the problem's model,
//! vehicle, tires and reference truck, its load cases and objectives, and one resolved problem
//! per run (design space, constraints checked feasible with Clarabel, objective, fingerprint).
//! Every error is one line naming the key and the value.

use std::path::Path;

use super::run::truck_stability;
use super::schema::{RawObjective, RawOptimiseStudy};
use super::study::{default_sim, fnv, OptimiseStudy, Run};
use crate::constraints::clarabel::check_feasible;
use crate::constraints::LoadSet;
use crate::criteria::GammaRmsSettings;
use crate::error::{Error, InputError};
use crate::objective::{
    laden_payloads, LoadCase, Measure, NamedObjective, ObjectiveKind, Problem, Sense,
};
use crate::optimise::{InputHash, OPTIMISERS};
use crate::sim::SimParams;
use crate::tire::{TireSet, BUILTIN_TIRE_SETS};
use crate::truck::{default_speeds, Truck};
use crate::vehicle::{Payload, Vehicle};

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
        let name = crate::study::validate_name(&format!("{f}.name"), &o.name)?;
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
            (Some(c), false) if measure.is_shift() => {
                return Err(InputError::new(
                    format!("{f}.load_case"),
                    c,
                    format!(
                        "{} is the shift's (its segments carry their own payloads): no load case",
                        o.measure
                    ),
                ))
            }
            (Some(c), false) => {
                return Err(InputError::new(
                    format!("{f}.load_case"),
                    c,
                    format!(
                        "{} is the laden-raised case (rated load at 3.0 m, docs/model.md#stability): no load case",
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
        // The same objective twice: the same measure on the same load (a load case's payload,
        // so that two cases carrying the same mass count as one; the tip angles have none:
        // always laden raised), sense and reference aside. Every objective is measured over the
        // problem's one speed list, so the speeds cannot tell two apart. A repeat adds nothing
        // to the front (or, with the opposite sense, makes every design Pareto-optimal) and
        // counts that measure twice in the hypervolume.
        let load_of = |c: &Option<String>| {
            c.as_ref()
                .and_then(|c| cases.iter().find(|l| &l.name == c))
                .map(|l| l.payload_kg)
        };
        if let Some(j) = out
            .iter()
            .position(|p| p.measure == measure && load_of(&p.load_case) == load_of(&load_case))
        {
            let on = match (&out[j].load_case, &load_case) {
                (Some(a), Some(b)) if a == b => format!(" on the same load case ({a})"),
                (Some(a), Some(b)) => format!(
                    " on the same load ({a} and {b} both carry {} kg)",
                    load_of(&load_case).unwrap_or_default()
                ),
                _ => String::new(),
            };
            return Err(InputError::new(
                format!("{f}.measure"),
                &o.measure,
                format!(
                    "repeats {field}[{j}] (\"{}\"): the same measure{on} is one objective",
                    out[j].name
                ),
            ));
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
        crate::study::validate_name(&format!("{f}.name"), &c.name)?;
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

/// Where a key of a run's problem was written: in the run, or in `[problem]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Table {
    Run,
    Problem,
}

impl Table {
    /// The prefix of an error's key: the run's (`runs[i]`) or `problem`.
    fn of(self, run: &str) -> &str {
        match self {
            Table::Run => run,
            Table::Problem => "problem",
        }
    }
}

/// Which table wrote the key an error of the merged `table` (`design`, `constraints`) names:
/// the run when the run sets it (its value wins), `[problem]` when only the problem does; an
/// error about a combination or a missing key (no single key, or one neither sets) is the
/// run's merged problem, as before.
fn origin<T: serde::Serialize>(field: &str, problem: &T, run: &T, table: &str) -> Table {
    let Some(rest) = field.strip_prefix(table).and_then(|r| r.strip_prefix('.')) else {
        return Table::Run;
    };
    let key = rest.split(['.', '[', ' ']).next().unwrap_or_default();
    let sets = |t: &T| {
        serde_json::to_value(t)
            .ok()
            .and_then(|v| v.get(key).map(|x| !x.is_null()))
            .unwrap_or(false)
    };
    if sets(run) || !sets(problem) {
        Table::Run
    } else {
        Table::Problem
    }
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
        if raw.schema_version != crate::study::SCHEMA_VERSION {
            return Err(InputError::new(
                "schema_version",
                raw.schema_version,
                format!(
                    "this tirelab reads schema version {}",
                    crate::study::SCHEMA_VERSION
                ),
            ));
        }
        let name = crate::study::validate_name("name", &raw.name)?;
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
            Some(v) => crate::study::parse_speed_value(v, "problem.speeds_kmh")?,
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
        let shift = p
            .shift
            .as_ref()
            .map(|s| s.validate(dir).map_err(|e| e.under("problem.shift")))
            .transpose()?;
        if let Some(s) = &shift {
            s.check_event_time(vehicle.wheelbase_m)
                .map_err(|e| e.under("problem"))?;
        }
        if let Some(o) = objectives.iter().find(|o| o.measure.is_shift()) {
            if shift.is_none() {
                return Err(InputError::new(
                    "problem.objectives",
                    &o.name,
                    "a shift measure needs a [problem.shift] table (docs/reference/study-files.md#shift)",
                ));
            }
        }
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
            crate::study::validate_name(&format!("{f}.name"), &r.name)?;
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
            // A setting without the table that gives it meaning would be ignored: refuse it.
            if let (Some(v), None) = (r.robust_objective, &robust) {
                return Err(InputError::new(
                    format!("{f}.robust_objective"),
                    v,
                    "there is no [problem.robust] table: add one, or leave robust_objective out",
                ));
            }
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
                    crate::study::validate_name(&format!("{f}.group"), g)?;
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
                if n > r.budget {
                    return Err(InputError::new(
                        format!("{f}.population"),
                        n,
                        format!(
                            "larger than the run's budget ({}): not even the first generation would be evaluated",
                            r.budget
                        ),
                    ));
                }
            }
            // The run's problem is [problem] with the run's own keys over it: an error names the
            // table the key was written in.
            let run_key = |e: &InputError| origin(&e.field, &p.design, &r.design, "design");
            let design = p.design.merged(&r.design);
            let space = design.resolve().map_err(|e| {
                let at = run_key(&e);
                e.under(at.of(&f))
            })?;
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
                .map_err(|e| {
                    if e.field.starts_with("problem.") {
                        return e;
                    }
                    let at = origin(&e.field, &p.constraints, &r.constraints, "constraints");
                    e.under(at.of(&f))
                })?;
            // Air times and peak forces need the contact state at every sample.
            let air_time = cons.max_air_time_s.is_some() || cons.max_peak_force_factor.is_some();
            let objective_name = r
                .objective
                .clone()
                .or_else(|| p.objective.clone())
                .unwrap_or_else(|| "mean".into());
            // `weights` is a [problem] key only; `objective` the run's when it names one.
            let objective =
                ObjectiveKind::parse(&objective_name, p.weights.as_deref(), speeds_kmh.len())
                    .map_err(|e| {
                        let at = if e.field.starts_with("objective") && r.objective.is_some() {
                            Table::Run
                        } else {
                            Table::Problem
                        };
                        e.under(at.of(&f))
                    })?;
            if objective.is_shift() && shift.is_none() {
                let at = if r.objective.is_some() {
                    Table::Run
                } else {
                    Table::Problem
                };
                return Err(InputError::new(
                    format!("{}.objective", at.of(&f)),
                    &objective_name,
                    "a shift objective needs a [problem.shift] table (docs/reference/study-files.md#shift)",
                ));
            }
            if let (true, Some(rb)) = (objective.is_shift(), &robust) {
                if rb.conditions.iter().any(|c| c.payload_kg.is_some()) {
                    return Err(InputError::new(
                        "problem.robust",
                        "",
                        "a payload range with a shift objective: the shift's segments set their payloads",
                    ));
                }
            }
            if !space.seat.is_empty() {
                let at = origin("design.seat", &p.design, &r.design, "design").of(&f);
                let field = format!("{at}.design.seat");
                let Some(sh) = &shift else {
                    return Err(InputError::new(
                        field,
                        "",
                        "seat variables need a [problem.shift] table with the seat they tune (docs/reference/study-files.md#shift)",
                    ));
                };
                if !objective.is_shift() && !objectives.iter().any(|o| o.measure.is_shift()) {
                    return Err(InputError::new(
                        field,
                        "",
                        format!(
                            "seat variables change only the driver's day, and objective {objective_name} is not a shift's: use a8_ms2, vdv_day_ms175 or hours_to_action_h"
                        ),
                    ));
                }
                // The shift's seat must have each parameter, over the whole of its bounds.
                for &(q, src) in &space.seat {
                    let values = match src {
                        crate::design::Source::Fixed(x) => vec![x],
                        crate::design::Source::Var(i) => {
                            vec![space.variables[i].lo, space.variables[i].hi]
                        }
                    };
                    for x in values {
                        sh.seat.with(q, x).map_err(|e| {
                            InputError::new(
                                format!("{at}.design.seat.{}", q.key()),
                                &sh.seat_source,
                                e.reason,
                            )
                        })?;
                    }
                }
            }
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
            let design_json = serde_json::to_string(&design).unwrap_or_default();
            let cons_json = serde_json::to_string(&cons).unwrap_or_default();
            let cases_json = serde_json::to_string(&load_cases).unwrap_or_default();
            // "null" without conditions.
            let robust_json = serde_json::to_string(&robust).unwrap_or_default();
            let fingerprint = fnv((format!(
                "{}|{}|{:?}|{:?}|{:?}|{:?}|{}|{}|{}|{}|{}",
                env!("CARGO_PKG_VERSION"),
                raw.name,
                design_json,
                cons_json,
                objective,
                speeds_kmh,
                r.optimiser,
                r.seed,
                r.budget,
                batch,
                cases_json
            ) + &match (&robust, r.robust_objective.unwrap_or(true)) {
                (Some(_), on) => format!("|robust {robust_json}|{on}"),
                (None, _) => String::new(),
            } + &match &shift {
                Some(sh) => format!("|shift {sh:?}"),
                None => String::new(),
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
            // Runs with the same key score any design alike under the robust sample: the same
            // space, constraints, objective, speeds, load cases, conditions and shift (what a
            // run's own settings and `robust_objective` do not change).
            let sample_key = fnv(format!(
                "{design_json}|{cons_json}|{objective:?}|{speeds_kmh:?}|{cases_json}|{robust_json}|{shift:?}"
            )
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
                    shift: shift.clone(),
                },
                fingerprint,
                sample_key,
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
}
