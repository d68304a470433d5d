//! The validated optimisation study ([`OptimiseStudy`], [`Run`]) and what its journals and
//! shards identify it by: the content hash of its inputs ([`fnv`]), its simulation settings
//! and each run's journal header. Validation itself is `validation.rs`'s.

use std::path::{Path, PathBuf};

use super::schema::RawOptimiseStudy;
use crate::objective::Problem;
use crate::optimise::{InputHash, JournalHeader, JOURNAL_VERSION};
use crate::sim::{Method, SimParams};
use crate::truck::Truck;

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
    /// The group whose front this run's evaluations join ([`RawRun::group`](super::RawRun::group)).
    pub group: Option<String>,
    pub problem: Problem,
    /// Fingerprint of the resolved problem and run settings (journal ownership).
    pub fingerprint: String,
    /// Fingerprint of what scores a design under the robust sample (the problem less the run's
    /// own settings and `robust_objective`): runs that share it can compare their designs.
    pub sample_key: String,
}

/// A validated optimisation study: the reference truck, one resolved problem per run, the
/// simulation settings and every input by content.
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

pub(crate) use crate::checksum::fnv;

/// The optimisation studies' simulation settings by default: the production integrator, no
/// contact statistics (not reported).
pub(super) fn default_sim() -> SimParams {
    SimParams {
        contact_stats: false,
        ..Default::default()
    }
}

impl OptimiseStudy {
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
