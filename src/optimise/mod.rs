//! Optimisers and their single driver.
//!
//! The [`Driver`] owns everything that is not an optimiser's own logic: the evaluation budget,
//! the seed, projection of every candidate onto the feasible set (no infeasible design is ever
//! simulated), parallel batches, the journal (JSON lines) that lets a killed run resume and give
//! the same result as an uninterrupted one, the progress bar and the best-so-far history. An
//! [`Optimiser`] only proposes points and reads back costs through `Driver::evaluate`.

pub mod cmaes;
pub mod feasibility;
pub mod gp;
pub mod journal;
pub mod methods;
pub mod nsga2;
pub mod parego;
pub mod random;
pub mod surrogate;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Instant;

use indicatif::ProgressBar;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::Serialize;

use crate::constraints::fixed_point::{
    project_at_own_loads, FixedPoint, LOAD_TOLERANCE, MAX_ITERATIONS,
};
use crate::error::{Error, InputError};
use crate::objective::{Evaluation, Problem, Sense};
pub use journal::{InputHash, Journal, JournalEntry, JournalHeader, Replay, JOURNAL_VERSION};

/// The optimisers tirelab has.
pub const OPTIMISERS: [&str; 7] = [
    "random",
    "nelder-mead",
    "particle-swarm",
    "cmaes",
    "surrogate",
    "nsga2",
    "parego",
];

/// The optimisers that need several named objectives (they search for a Pareto front).
pub const MULTI_OBJECTIVE: [&str; 2] = ["nsga2", "parego"];

/// Penalty per unit of normalised projection distance added to the cost the optimiser sees
/// (the recorded objective is the projected design's own): it points optimisers that step out
/// of the feasible set back into it.
pub const PROJECTION_PENALTY: f64 = 1.0;

/// Cost an optimiser sees for a failed simulation (recorded as an infinite cost).
pub const FAILED_COST: f64 = 1e6;

/// Why an optimiser stops.
#[derive(Debug)]
pub enum Stop {
    /// The evaluation budget is spent (the normal end).
    Budget,
    /// An error stopped the run (a failed projection, a journal write, an interrupt).
    Error(Error),
}

impl From<Error> for Stop {
    fn from(e: Error) -> Self {
        Stop::Error(e)
    }
}

/// What the driver optimises: a dimension, a projection onto the feasible set and a pure
/// evaluation. Tire design problems ([`Problem`]) project with Clarabel; calibrations of model
/// effects (the discrepancy workflow) clamp to their box.
pub trait Objective: Sync {
    /// Number of normalised variables.
    fn dim(&self) -> usize;
    /// The feasible point nearest to `x` and its distance (normalised metric).
    fn project(&self, x: &[f64]) -> Result<(Vec<f64>, f64), Error>;
    /// Score a projected point (pure: the same point gives the same evaluation).
    fn evaluate(&self, x: &[f64]) -> Evaluation;
    /// The sense of each named objective ([`Evaluation::objectives`]); empty for a
    /// single-objective problem.
    fn senses(&self) -> Vec<Sense> {
        vec![]
    }
}

impl Objective for Problem {
    fn dim(&self) -> usize {
        self.space.dim()
    }

    /// The projection at the design's own equilibrium loads (a fixed point); a design whose
    /// fixed point stalls or does not converge is still simulated, and the own-equilibrium
    /// constraints of its evaluation say whether it holds.
    fn project(&self, x: &[f64]) -> Result<(Vec<f64>, f64), Error> {
        let fp = project_at_own_loads(
            &self.space,
            &self.constraints,
            x,
            |p| self.own_loads(&self.space.decode(p)),
            LOAD_TOLERANCE,
            MAX_ITERATIONS,
        );
        match fp {
            FixedPoint::Converged { x, distance, .. }
            | FixedPoint::NotConverged { x, distance, .. }
            | FixedPoint::Stalled { x, distance, .. } => Ok((x, distance)),
            FixedPoint::Failed { status } => Err(InputError::new(
                "constraints",
                status,
                "Clarabel could not project a candidate onto the feasible set",
            )
            .into()),
        }
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Problem::evaluate(self, x)
    }

    fn senses(&self) -> Vec<Sense> {
        self.objectives.iter().map(|o| o.sense).collect()
    }
}

/// One optimisation method: proposes points, reads costs through the driver.
pub trait Optimiser {
    /// The optimiser's study-file name (`cmaes`, `nelder-mead`...).
    fn name(&self) -> &'static str;
    /// Iterate until the driver's budget is spent (`Err(Stop::Budget)`) or the method converges.
    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop>;
}

/// Build an optimiser by name (`population`: NSGA-II's, default [`nsga2::default_population`]).
pub fn make(
    name: &str,
    dim: usize,
    batch: usize,
    population: Option<usize>,
) -> Result<Box<dyn Optimiser>, InputError> {
    Ok(match name {
        "random" => Box::new(random::LatinHypercube { batch }),
        "nelder-mead" => Box::new(methods::NelderMead),
        "particle-swarm" => Box::new(methods::ParticleSwarm {
            particles: (10 + 2 * dim).max(batch),
        }),
        "cmaes" => Box::new(cmaes::CmaEs::new(dim)),
        "surrogate" => Box::new(surrogate::Surrogate::new(dim, batch)),
        "nsga2" => Box::new(nsga2::Nsga2::new(
            population.unwrap_or_else(|| nsga2::default_population(dim)),
        )),
        "parego" => Box::new(parego::ParEgo::new(dim, batch)),
        other => {
            return Err(InputError::new(
                "optimiser",
                other,
                format!(
                    "unknown optimiser: expected one of {}",
                    OPTIMISERS.join(", ")
                ),
            ))
        }
    })
}

/// The driver of one optimisation run.
pub struct Driver<'a> {
    /// What is optimised.
    pub problem: &'a dyn Objective,
    /// Evaluations allowed, replayed ones included.
    pub budget: usize,
    /// Points evaluated in parallel per batch (at least 1).
    pub batch: usize,
    entries: Vec<JournalEntry>,
    /// Journaled entries not replayed yet, with the byte offset of each one's end.
    replay: VecDeque<(JournalEntry, u64)>,
    /// End of the last journal line that belongs to `entries` (what a divergence cuts back to).
    journal_end: u64,
    journal: Option<Journal>,
    bar: ProgressBar,
    best: Option<(usize, f64)>,
    t0: Instant,
    /// Entries taken from the journal of a resumed run rather than simulated.
    pub replayed: usize,
}

/// The outcome of an optimisation run.
#[derive(Debug, Clone, Serialize)]
pub struct RunOutcome {
    /// The optimiser's name.
    pub optimiser: String,
    /// Seed of the run's random stream.
    pub seed: u64,
    /// Evaluations made (replayed ones included).
    pub evaluations: usize,
    /// Evaluations whose simulation failed (no objective).
    pub failed_evaluations: usize,
    /// Index of the best entry.
    pub best_index: Option<usize>,
    /// The best entry's objective (as measured, in the objective's unit).
    pub best_objective: Option<f64>,
    /// Best feasible objective after each evaluation (for the convergence plot).
    pub best_so_far: Vec<Option<f64>>,
    /// Entries replayed from the journal of a resumed run.
    pub replayed: usize,
    /// Every evaluation, in order.
    pub entries: Vec<JournalEntry>,
}

impl<'a> Driver<'a> {
    /// A driver; with a journal, previous entries (from a resumed run, already in the journal,
    /// which goes on after them) are replayed first.
    pub fn new(
        problem: &'a dyn Objective,
        budget: usize,
        batch: usize,
        journal: Option<Journal>,
        replay: Replay,
        progress: Option<String>,
    ) -> Self {
        let bar = crate::progress::bar_with_message(
            budget as u64,
            progress.as_deref().unwrap_or(""),
            "evaluations",
            progress.is_some(),
        );
        bar.set_message("ETA ?");
        let journal_end = replay.ends.first().copied().unwrap_or(0);
        Driver {
            problem,
            budget,
            batch: batch.max(1),
            entries: vec![],
            replay: replay
                .entries
                .into_iter()
                .zip(replay.ends.into_iter().skip(1))
                .collect(),
            journal_end,
            journal,
            bar,
            best: None,
            t0: Instant::now(),
            replayed: 0,
        }
    }

    /// Number of normalised variables of the problem.
    pub fn dim(&self) -> usize {
        self.problem.dim()
    }

    /// Evaluations left in the budget.
    pub fn remaining(&self) -> usize {
        self.budget - self.entries.len()
    }

    /// The evaluations so far, in order.
    pub fn entries(&self) -> &[JournalEntry] {
        &self.entries
    }

    /// Best (index, objective) so far by Deb's rules (a feasible design if there is one).
    pub fn best(&self) -> Option<(usize, f64)> {
        self.best
    }

    /// Evaluate a batch of proposed points (normalised; may lie outside the feasible set): each
    /// is projected, then the batch's simulations run in parallel. Returns the costs the
    /// optimiser sees ([`feasibility::cost`]: objective + projection penalty when feasible, a
    /// violation-ranked cost above every feasible one when a black-box constraint fails,
    /// [`FAILED_COST`] for a failure), for as many points as the budget allows;
    /// `Err(Stop::Budget)` when none is left.
    pub fn evaluate(&mut self, proposed: &[Vec<f64>]) -> Result<Vec<f64>, Stop> {
        if self.remaining() == 0 {
            return Err(Stop::Budget);
        }
        let take = proposed.len().min(self.remaining());
        let proposed = &proposed[..take];
        for p in proposed {
            if p.len() != self.dim() || p.iter().any(|v| !v.is_finite()) {
                return Err(Stop::Error(
                    InputError::new(
                        "optimiser",
                        format!("{p:?}"),
                        "proposed a non-finite or wrong-sized point",
                    )
                    .into(),
                ));
            }
        }
        crate::cancel::check("optimisation", None).map_err(Stop::Error)?;
        // Journal replay: the same seed proposes the same points, in the same order.
        // Each point's entry, and whether it is fresh (to be journaled) or replayed.
        let mut out: Vec<Option<(JournalEntry, bool)>> = vec![None; take];
        for (i, p) in proposed.iter().enumerate() {
            if let Some((e, end)) = self.replay.front() {
                if e.proposed.len() == p.len()
                    && e.proposed
                        .iter()
                        .zip(p)
                        .all(|(a, b)| (a - b).abs() <= 1e-12 * (1.0 + b.abs()))
                {
                    self.journal_end = *end;
                    out[i] = self.replay.pop_front().map(|(e, _)| (e, false));
                    self.replayed += 1;
                } else {
                    // The journal diverged from this run: its entries from here on are not this
                    // run's, and new ones go after the last that is.
                    self.drop_unreplayed().map_err(Stop::Error)?;
                }
            }
        }
        let todo: Vec<usize> = (0..take).filter(|&i| out[i].is_none()).collect();
        type Fresh = Result<(Vec<f64>, f64, Evaluation, f64), Error>;
        let problem = self.problem;
        let fresh: Vec<Fresh> = todo
            .par_iter()
            .map(|&i| {
                // Ctrl-C: the batch is dropped unjournaled; every earlier entry is in the journal.
                crate::cancel::check("optimisation", None)?;
                let t = Instant::now();
                let (x, distance) = problem.project(&proposed[i])?;
                let ev = problem.evaluate(&x);
                Ok((x, distance, ev, t.elapsed().as_secs_f64()))
            })
            .collect();
        for (i, r) in todo.into_iter().zip(fresh) {
            let (x, distance, ev, time) = r.map_err(Stop::Error)?;
            out[i] = Some((
                JournalEntry {
                    index: 0,
                    proposed: proposed[i].clone(),
                    projected: x,
                    projection_distance: distance,
                    objective: ev.objective,
                    mean_gamma_rms_ms2: ev.mean_gamma_rms_ms2,
                    gamma_rms_ms2: ev.gamma_rms_ms2,
                    failed: ev.failed,
                    time_s: time,
                    violation: (ev.violation > 0.0).then_some(ev.violation),
                    failed_constraints: (!ev.violated.is_empty()).then_some(ev.violated),
                    constraints: (!ev.constraints.is_empty()).then_some(ev.constraints),
                    objectives: (!ev.objectives.is_empty()).then_some(ev.objectives),
                },
                true,
            ));
        }
        let mut costs = Vec::with_capacity(take);
        for e in out.into_iter() {
            let (mut e, fresh) = e.expect("every point evaluated or replayed");
            e.index = self.entries.len();
            if fresh {
                if let Some(j) = self.journal.as_mut() {
                    j.append(&e).map_err(Stop::Error)?;
                }
            }
            let cost = feasibility::cost(e.objective, e.violation(), e.projection_distance);
            if e.objective.is_some()
                && self.best.is_none_or(|(b, _)| {
                    let eb = &self.entries[b];
                    feasibility::better(
                        (e.objective, e.violation()),
                        (eb.objective, eb.violation()),
                    )
                })
            {
                self.best = Some((e.index, e.objective.unwrap_or(f64::INFINITY)));
            }
            costs.push(cost);
            self.entries.push(e);
        }
        self.bar.set_position(self.entries.len() as u64);
        // The ETA from the fresh evaluations alone: replayed ones take no time, and indicatif's
        // own estimate, fed whole batches at once, said 1 s with 9 s left.
        let done = (self.entries.len() - self.replayed) as u64;
        let eta = crate::progress::eta_text(self.t0.elapsed(), done, self.remaining() as u64);
        self.bar.set_message(match self.best {
            Some((_, b)) => format!("best {b:.4}, {eta}"),
            None => eta,
        });
        Ok(costs)
    }

    /// The senses of the problem's named objectives (empty: single-objective).
    pub fn senses(&self) -> Vec<Sense> {
        self.problem.senses()
    }

    /// Entry `i`'s named objectives as minimised (maximised ones negated); `None` for a
    /// failed simulation or a single-objective problem.
    pub fn minimised(&self, i: usize) -> Option<Vec<f64>> {
        let senses = self.senses();
        let e = &self.entries[i];
        match (&e.objectives, e.objective) {
            (Some(v), Some(_)) if v.len() == senses.len() => Some(
                v.iter()
                    .zip(&senses)
                    .map(|(v, s)| s.minimised(*v))
                    .collect(),
            ),
            _ => None,
        }
    }

    /// Forget the journaled entries not replayed yet and cut them off the journal.
    fn drop_unreplayed(&mut self) -> Result<(), Error> {
        if !self.replay.is_empty() {
            self.replay.clear();
            if let Some(j) = self.journal.as_mut() {
                j.truncate(self.journal_end)?;
            }
        }
        Ok(())
    }

    /// Evaluate one point.
    pub fn evaluate_one(&mut self, p: &[f64]) -> Result<f64, Stop> {
        Ok(self.evaluate(&[p.to_vec()])?[0])
    }

    /// End the run: its outcome with the best-so-far history (the progress bar is cleared).
    pub fn finish(self, optimiser: &str, seed: u64) -> RunOutcome {
        self.bar.finish_and_clear();
        let mut best = None::<f64>;
        let best_so_far = self
            .entries
            .iter()
            .map(|e| {
                if let (Some(o), true) = (e.objective, e.feasible()) {
                    best = Some(best.map_or(o, |b: f64| b.min(o)));
                }
                best
            })
            .collect();
        RunOutcome {
            optimiser: optimiser.to_string(),
            seed,
            evaluations: self.entries.len(),
            failed_evaluations: self
                .entries
                .iter()
                .filter(|e| e.objective.is_none())
                .count(),
            best_index: self.best.map(|b| b.0),
            best_objective: self.best.map(|b| b.1),
            best_so_far,
            replayed: self.replayed,
            entries: self.entries,
        }
    }
}

/// Run `optimiser` on `problem` with `budget` evaluations from `seed`. `journal`: the path of the
/// run's journal; with `resume`, its entries are replayed (an absent journal starts afresh).
#[allow(clippy::too_many_arguments)]
pub fn optimise(
    problem: &dyn Objective,
    optimiser: &str,
    seed: u64,
    budget: usize,
    batch: usize,
    journal: Option<(PathBuf, JournalHeader)>,
    resume: bool,
    progress: Option<String>,
) -> Result<RunOutcome, Error> {
    optimise_with(
        problem, optimiser, None, seed, budget, batch, journal, resume, progress,
    )
}

/// [`optimise`] with NSGA-II's population size (`None`: its default).
#[allow(clippy::too_many_arguments)]
pub fn optimise_with(
    problem: &dyn Objective,
    optimiser: &str,
    population: Option<usize>,
    seed: u64,
    budget: usize,
    batch: usize,
    journal: Option<(PathBuf, JournalHeader)>,
    resume: bool,
    progress: Option<String>,
) -> Result<RunOutcome, Error> {
    if budget == 0 {
        return Err(InputError::new("budget", 0, "must be >= 1").into());
    }
    if MULTI_OBJECTIVE.contains(&optimiser) && problem.senses().len() < 2 {
        return Err(InputError::new(
            "optimiser",
            optimiser,
            "searches for a Pareto front: the problem needs at least two objectives",
        )
        .into());
    }
    let mut opt = make(optimiser, problem.dim(), batch, population)?;
    let (journal, replay) = match journal {
        None => (None, Replay::default()),
        Some((path, header)) => {
            let previous = if resume {
                journal::read(&path, &header)?
            } else {
                None
            };
            match previous {
                // A resume appends after the last complete entry: killing it at any point
                // loses nothing that was journaled.
                Some(r) => {
                    let end = *r.ends.last().expect("the header's end");
                    (Some(Journal::append_after(&path, end)?), r)
                }
                None => (Some(Journal::create(&path, &header)?), Replay::default()),
            }
        }
    };
    let mut driver = Driver::new(problem, budget, batch, journal, replay, progress);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    match opt.run(&mut driver, &mut rng) {
        Ok(()) | Err(Stop::Budget) => {}
        Err(Stop::Error(e)) => {
            driver.bar.abandon();
            return Err(e);
        }
    }
    driver.drop_unreplayed()?;
    Ok(driver.finish(opt.name(), seed))
}
