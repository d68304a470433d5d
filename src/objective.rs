//! The objective of a tire design: one speed sweep (speeds in parallel) reduced to one number.
//! Pure: no budget, journal or threads here (the optimisation driver owns those).

use serde::{Deserialize, Serialize};

use crate::constraints::Constraints;
use crate::criteria::GammaRmsSettings;
use crate::design::{Design, DesignSpace};
use crate::error::InputError;
use crate::sim::SimParams;
use crate::tire::TireSet;
use crate::truck::Truck;
use crate::vehicle::Vehicle;

/// What is minimised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveKind {
    /// Mean γRMS over the speeds: the report's global criterion [R §V-1-1].
    Mean,
    /// Highest γRMS over the speeds.
    Max,
    /// Weighted mean (one weight per speed, e.g. a site's speed distribution).
    Weighted(Vec<f64>),
    /// EN 13059 a_w at 10 km/h [R §V-3].
    En13059,
}

impl ObjectiveKind {
    pub fn parse(name: &str, weights: Option<&[f64]>, n_speeds: usize) -> Result<Self, InputError> {
        match (name, weights) {
            ("mean", None) => Ok(Self::Mean),
            ("max", None) => Ok(Self::Max),
            ("en13059", None) => Ok(Self::En13059),
            ("weighted", Some(w)) => {
                if w.len() != n_speeds {
                    return Err(InputError::new(
                        "weights",
                        w.len(),
                        format!("one weight per speed: {n_speeds} expected"),
                    ));
                }
                for (i, &v) in w.iter().enumerate() {
                    crate::limits::OBJECTIVE_WEIGHT.check(&format!("weights[{i}]"), v)?;
                }
                if w.iter().sum::<f64>() <= 0.0 {
                    return Err(InputError::new(
                        "weights",
                        format!("{w:?}"),
                        "weights must be finite, >= 0 and not all zero",
                    ));
                }
                Ok(Self::Weighted(w.to_vec()))
            }
            ("weighted", None) => Err(InputError::new(
                "weights",
                "",
                "missing: the weighted objective needs one weight per speed",
            )),
            (_, Some(_)) => Err(InputError::new(
                "weights",
                "",
                "only with objective = \"weighted\"",
            )),
            (other, None) => Err(InputError::new(
                "objective",
                other,
                "unknown objective: expected mean, max, weighted or en13059",
            )),
        }
    }
}

/// A design problem: everything needed to score a normalised design.
#[derive(Debug, Clone)]
pub struct Problem {
    pub vehicle: Vehicle,
    /// The base tire set: its shape factors and shock advances are kept [R §V: "the shape
    /// factors were always considered as constant"]; laws and dampings come from the design.
    pub base: TireSet,
    pub space: DesignSpace,
    pub constraints: Constraints,
    pub speeds_kmh: Vec<f64>,
    pub objective: ObjectiveKind,
    pub sim: SimParams,
    pub gamma: GammaRmsSettings,
    /// Model extensions of the truck the design is optimised for (a model file's effects).
    pub effects: crate::effects::Effects,
}

/// The score of one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// `None` when the simulation failed (an infinite cost).
    pub objective: Option<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    pub mean_gamma_rms_ms2: Option<f64>,
    pub failed: Option<String>,
}

impl Problem {
    /// The tire set of a design.
    pub fn tires(&self, d: &Design) -> TireSet {
        let mut t = self.base.clone();
        t.front.law = d.front_law();
        t.rear.law = d.rear_law();
        t.front.damping_n_s_per_m = d.front_damping_n_s_per_m;
        t.rear.damping_n_s_per_m = d.rear_damping_n_s_per_m;
        t
    }

    pub fn truck(&self, d: &Design) -> Truck {
        Truck {
            vehicle: self.vehicle.clone(),
            tires: self.tires(d),
            effects: self.effects.clone(),
        }
    }

    /// Score a (projected) normalised design.
    pub fn evaluate(&self, x: &[f64]) -> Evaluation {
        let truck = self.truck(&self.space.decode(x));
        let fail = |e: String| Evaluation {
            objective: None,
            gamma_rms_ms2: vec![],
            mean_gamma_rms_ms2: None,
            failed: Some(e),
        };
        if self.objective == ObjectiveKind::En13059 {
            return match truck
                .equilibrium()
                .and_then(|eq| truck.en13059(&eq, &self.sim))
            {
                Ok(w) => Evaluation {
                    objective: Some(w.aw_ms2),
                    gamma_rms_ms2: vec![],
                    mean_gamma_rms_ms2: None,
                    failed: None,
                },
                Err(e) => fail(e.to_string()),
            };
        }
        match truck.sweep(&self.speeds_kmh, &self.sim, &self.gamma) {
            Ok(s) => {
                let g = s.gamma_rms_ms2;
                let obj = match &self.objective {
                    ObjectiveKind::Mean => s.mean_gamma_rms_ms2,
                    ObjectiveKind::Max => s.max_gamma_rms_ms2,
                    ObjectiveKind::Weighted(w) => {
                        g.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / w.iter().sum::<f64>()
                    }
                    ObjectiveKind::En13059 => unreachable!("handled above"),
                };
                Evaluation {
                    objective: Some(obj),
                    mean_gamma_rms_ms2: Some(s.mean_gamma_rms_ms2),
                    gamma_rms_ms2: g,
                    failed: None,
                }
            }
            Err(e) => fail(e.to_string()),
        }
    }
}
