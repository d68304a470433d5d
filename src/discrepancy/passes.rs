//! The two passes over the runs' speeds: how the speeds estimated from the
//! traces ([`super::align`]) enter the final fit, and what the passes cost in simulations.

use serde::Serialize;

/// How the runs' actual speeds enter the fit. The selection (first pass) simulates at
/// the nominal speeds whatever the mode: estimated against the base model, a run's speed errs
/// by up to 4 % where a hidden effect reshapes the transients the estimate correlates (the
/// shared stiffer-tires example at 6 km/h), more than a driver's jitter; the jitter is taken
/// out of its comparison only where the estimates lower the runs' scatter (the data's
/// `remove_jitter`; not with [`RunSpeeds::Nominal`]). Once a model is
/// named, every run's speed is estimated again against it (its transients are then the
/// data's: on that example every correlation rises from 0.77–0.99 to 0.99–1.00 above 2 km/h)
/// and the named model is refitted at those speeds (second pass).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunSpeeds {
    /// Every run at its nominal speed; the estimates are reported only.
    Nominal,
    /// One simulation per nominal speed at the mean of its runs' estimated speeds, each run's
    /// prediction corrected to first order in ln(speed) by slopes computed once per pass:
    /// the cost of [`RunSpeeds::Nominal`]. Not the default: on the benchmark matrix (noise
    /// 0.05 m/s², 2 % jitter, seeds 11 and 12) its remainder biased the sensor offsets (dx
    /// 0.34 for 0.3, dy −0.07 to −0.25 for −0.3), and 92 of 102 intervals covered the truth
    /// against 101 with [`RunSpeeds::Simulated`].
    Corrected,
    /// Each run simulated at its own estimated speed (twice the second pass's simulations with
    /// two runs per speed: on the shared example 1 904 against 952, of about 61 000 in the
    /// run): the default, and the reference [`RunSpeeds::Corrected`] approximates.
    Simulated,
}

impl RunSpeeds {
    pub const NAMES: [&'static str; 3] = ["nominal", "corrected", "simulated"];

    /// The mode named `s` (one of [`RunSpeeds::NAMES`]).
    pub fn parse(s: &str) -> Option<RunSpeeds> {
        match s {
            "nominal" => Some(RunSpeeds::Nominal),
            "corrected" => Some(RunSpeeds::Corrected),
            "simulated" => Some(RunSpeeds::Simulated),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            RunSpeeds::Nominal => "nominal",
            RunSpeeds::Corrected => "corrected",
            RunSpeeds::Simulated => "simulated",
        }
    }
}

/// The simulations a run cost, counted (the same whatever the thread count).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Cost {
    /// The fits and scores at the first pass's (nominal) speeds: comparison, calibrations,
    /// selection, evidence.
    pub first_pass_simulations: usize,
    /// The second pass at the re-estimated speeds: the refit, the named model's polish and
    /// intervals.
    pub second_pass_simulations: usize,
    /// The speed estimates of both passes (each trace against a grid of speeds).
    pub speed_estimate_simulations: usize,
    /// The first-order speed slopes ([`RunSpeeds::Corrected`]) and the augmented model's
    /// predictions at the nominal speeds.
    pub other_simulations: usize,
}
