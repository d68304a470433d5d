//! What a parametric study computes: each configuration's figures ([`ConfigResult`]), each
//! statement's verdict ([`StatementResult`]) and the whole outcome ([`StudyResults`]), as
//! `results.json` holds them. Running a study ([`super::run`]) fills them in; the statements
//! ([`super::statements`]) read the configurations' figures.

use serde::Serialize;

use super::RawStudy;
use crate::criteria::{GammaRmsSettings, WeightedValues};
use crate::sim::{Equilibrium, Method};

/// Everything computed for one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfigResult {
    pub name: String,
    pub speeds_kmh: Vec<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    pub mean_gamma_rms_ms2: f64,
    pub max_gamma_rms_ms2: f64,
    pub critical_speed_kmh: f64,
    /// EN 13059: Wk-weighted values at 10 km/h over two obstacles.
    pub en13059: WeightedValues,
    /// Max / min ground deflection per run (FL, FR, RL, RR), m.
    pub max_deflection_m: Vec<[f64; 4]>,
    pub min_deflection_m: Vec<[f64; 4]>,
    /// The resolved inputs.
    pub front_law_cm: [f64; 3],
    pub rear_law_cm: [f64; 3],
    pub damping_n_s_per_m: [f64; 2],
    pub shock_advance_m: [f64; 2],
    pub vehicle: String,
    pub tire: String,
    /// Payload carried in travel (kg; see docs/model.md#payload); 0: unladen.
    pub payload_kg: f64,
    pub equilibrium: Equilibrium,
    pub rhs_evals: u64,
}

/// A checked statement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StatementResult {
    pub text: String,
    pub source: String,
    pub check: String,
    /// What tirelab finds, in numbers.
    pub finding: String,
    pub agrees: bool,
}

/// Timing and machine facts: the only part of `results.json` that may change between two runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    pub wall_time_s: f64,
    pub threads: usize,
}

/// The outcome of a study.
#[derive(Debug, Clone, Serialize)]
pub struct StudyResults {
    pub study: String,
    pub kind: String,
    pub description: String,
    pub study_file: Option<String>,
    pub tirelab_version: &'static str,
    pub git_revision: &'static str,
    /// Parametric studies draw no random numbers.
    pub seed: Option<u64>,
    pub method: Method,
    pub sample_rate_hz: f64,
    pub gamma: GammaRmsSettings,
    /// The study file as parsed.
    pub inputs: RawStudy,
    pub runs: usize,
    pub configurations: Vec<ConfigResult>,
    pub statements: Vec<StatementResult>,
    pub timing: Timing,
}
