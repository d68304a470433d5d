//! Running an optimisation study: the reference truck's figures (sweep, EN 13059 run, laden
//! mean, stability table), each optimisation run (its journal, the optimiser, the evaluation of
//! its recommended design) and the whole study, assembled into its results.

use std::path::Path;
use std::time::Instant;

use super::results::{
    assemble, CaseResult, OptimiseResults, Recommended, ReferenceResult, RunItem,
};
use super::study::{OptimiseStudy, Run};
use crate::criteria::GammaRmsSettings;
use crate::error::{Error, InputError};
use crate::optimise::{self, JournalHeader, RunOutcome};
use crate::sim::SimParams;
use crate::study::results::Timing;
use crate::truck::Truck;
use crate::vehicle::Payload;

/// Stability table of a truck (docs/model.md#stability): rated load, raised 3.0 m.
pub fn truck_stability(t: &Truck) -> Result<crate::statics::Stability, Error> {
    let tires = crate::statics::static_tires(&t.tires, &t.effects)?;
    crate::statics::stability(
        &t.vehicle,
        &tires,
        Payload::RATED_KG,
        crate::statics::DEFAULT_LIFT_M,
    )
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
        shift: match &study.runs[0].problem.shift {
            Some(sh) => Some(crate::objective::ShiftFigures::from(
                &sh.evaluate(&study.reference, &params)?,
            )),
            None => None,
        },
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
            seat_file: (!design.seat.is_empty()).then(|| format!("seats/{}.toml", run.name)),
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
            shift: ev.shift,
            design_from: None,
            own_search_objective: None,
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

/// Run every optimisation of the study; journals go to `dir/journals/`.
pub fn run(
    study: &OptimiseStudy,
    dir: &Path,
    resume: bool,
    progress: bool,
) -> Result<(OptimiseResults, super::export::Exports), Error> {
    let t0 = Instant::now();
    let reference = reference(study)?;
    let mut items = vec![];
    for run in &study.runs {
        items.push(run_one(study, run, dir, resume, progress)?);
    }
    let timing = Timing {
        wall_time_s: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    };
    assemble(study, reference, items, timing, dir)
}
