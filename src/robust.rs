//! Robust designs: a design's objective as an expectation (or a high quantile)
//! over uncertain conditions, drawn once from a seed — common random numbers, so that every
//! design of a run is scored on the same sample and every optimiser stays deterministic.
//!
//! The conditions: manufacturing tolerance of each axle's law (all coefficients × a factor
//! uniform in [1 − s, 1 + s]: the same compound, a stiffer or softer cure) and damping (× a
//! factor uniform in [1 − c, 1 + c]), drawn per axle (front and rear tires come from different
//! batches), and optionally the payload in travel, uniform in [lo, hi] kg (it then replaces the
//! load cases: each sample is one truck with its own load). A speed distribution instead of the
//! uniform 2–15 km/h is the study's `objective = "weighted"` with one weight per speed.
//!
//! The constraints are not sampled: they certify the nominal design at its own equilibria and
//! sweeps (a tolerance band on every limit would be a different, stricter envelope).

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::design::Design;
use crate::error::InputError;

/// The `[problem.robust]` table of a study file, as written.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawRobust {
    /// Size of the fixed sample (default 8).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// Seed of the sample (default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Relative half-width of the law tolerance (e.g. 0.05: ±5 %).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_tolerance: Option<f64>,
    /// Relative half-width of the damping tolerance (e.g. 0.10: ±10 %).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_tolerance: Option<f64>,
    /// Payload range in travel [lo, hi] (kg), uniform; replaces the load cases.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload_kg: Option<[f64; 2]>,
    /// `mean` (default) or `quantile`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statistic: Option<String>,
    /// The quantile of `statistic = "quantile"` (default 0.9).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantile: Option<f64>,
}

/// What the robust objective reports of the sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Statistic {
    /// The mean over the sample (an expectation).
    Mean,
    /// A high quantile of the sample (a bound most built designs stay under).
    Quantile,
}

/// One draw of the uncertain conditions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Condition {
    /// Law factor front, rear.
    pub stiffness_factor: [f64; 2],
    /// Damping factor front, rear.
    pub damping_factor: [f64; 2],
    /// Payload in travel (kg), when the payload is sampled.
    pub payload_kg: Option<f64>,
}

impl Condition {
    /// The design as built under this condition.
    pub fn apply(&self, d: &Design) -> Design {
        Design {
            front_cm: d.front_cm.map(|c| c * self.stiffness_factor[0]),
            rear_cm: d.rear_cm.map(|c| c * self.stiffness_factor[1]),
            front_damping_n_s_per_m: d.front_damping_n_s_per_m * self.damping_factor[0],
            rear_damping_n_s_per_m: d.rear_damping_n_s_per_m * self.damping_factor[1],
            // Tolerances are the tires' manufacturing spread; the seat is built as designed.
            seat: d.seat,
        }
    }
}

/// A validated robust setting with its fixed sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Robust {
    /// Seed the sample was drawn from.
    pub seed: u64,
    /// Relative half-width s of the law factor, uniform in [1 − s, 1 + s] (0: no tolerance).
    pub stiffness_tolerance: f64,
    /// Relative half-width c of the damping factor, uniform in [1 − c, 1 + c] (0: no tolerance).
    pub damping_tolerance: f64,
    /// Payload range in travel [lo, hi] (kg) when the payload is sampled.
    pub payload_kg: Option<[f64; 2]>,
    /// The statistic the robust objective takes.
    pub statistic: Statistic,
    /// The quantile level in (0, 1) of `Statistic::Quantile` (default 0.9).
    pub quantile: f64,
    /// The fixed sample: the same conditions for every design of the run.
    pub conditions: Vec<Condition>,
}

/// The robust figures of one design: its objective at each condition, their mean and quantile,
/// and the nominal objective beside them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustStats {
    /// The objective of the design as specified (no tolerance), in the objective's unit.
    pub nominal: f64,
    /// Mean of `samples`.
    pub mean: f64,
    /// The `quantile`-quantile of the sample (linear interpolation between order statistics).
    pub quantile_value: f64,
    /// The quantile level of `quantile_value`, in (0, 1).
    pub quantile: f64,
    /// The objective at each condition of the sample, in order.
    pub samples: Vec<f64>,
}

impl RawRobust {
    /// Check every value against its range in [`crate::limits`] and draw the sample from `seed`;
    /// `field` prefixes the error's field (`problem.robust`).
    pub fn resolve(&self, field: &str) -> Result<Robust, InputError> {
        use crate::limits::{ROBUST_QUANTILE, ROBUST_SAMPLES, ROBUST_TOLERANCE};
        let n =
            ROBUST_SAMPLES.check_count(&format!("{field}.samples"), self.samples.unwrap_or(8))?;
        let seed = self.seed.unwrap_or(1);
        let s = ROBUST_TOLERANCE.check(
            &format!("{field}.stiffness_tolerance"),
            self.stiffness_tolerance.unwrap_or(0.0),
        )?;
        let c = ROBUST_TOLERANCE.check(
            &format!("{field}.damping_tolerance"),
            self.damping_tolerance.unwrap_or(0.0),
        )?;
        let payload = match self.payload_kg {
            None => None,
            Some([lo, hi]) => {
                let f = format!("{field}.payload_kg");
                crate::limits::PAYLOAD_MASS_KG.check(&f, lo)?;
                crate::limits::PAYLOAD_MASS_KG.check(&f, hi)?;
                if lo > hi {
                    return Err(InputError::new(
                        f,
                        format!("[{lo}, {hi}]"),
                        "must be [lo, hi] with lo <= hi",
                    ));
                }
                Some([lo, hi])
            }
        };
        let statistic = match self.statistic.as_deref() {
            None | Some("mean") => Statistic::Mean,
            Some("quantile") => Statistic::Quantile,
            Some(other) => {
                return Err(InputError::new(
                    format!("{field}.statistic"),
                    other,
                    "expected mean or quantile",
                ))
            }
        };
        let q =
            ROBUST_QUANTILE.check(&format!("{field}.quantile"), self.quantile.unwrap_or(0.9))?;
        if s == 0.0 && c == 0.0 && payload.is_none() {
            return Err(InputError::new(
                field,
                "",
                "nothing is uncertain: give stiffness_tolerance, damping_tolerance or payload_kg",
            ));
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut u = |half: f64| 1.0 + half * (2.0 * rng.random::<f64>() - 1.0);
        let mut conditions = Vec::with_capacity(n);
        for _ in 0..n {
            let stiffness_factor = [u(s), u(s)];
            let damping_factor = [u(c), u(c)];
            conditions.push(Condition {
                stiffness_factor,
                damping_factor,
                payload_kg: None,
            });
        }
        // The payloads from their own stream, so that adding a payload range leaves the
        // tolerance draws of the same seed unchanged.
        if let Some([lo, hi]) = payload {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
            for c in &mut conditions {
                c.payload_kg = Some(lo + (hi - lo) * rng.random::<f64>());
            }
        }
        Ok(Robust {
            seed,
            stiffness_tolerance: s,
            damping_tolerance: c,
            payload_kg: payload,
            statistic,
            quantile: q,
            conditions,
        })
    }
}

impl Robust {
    /// The figures of a sample of objective values (in the conditions' order).
    pub fn stats(&self, nominal: f64, samples: Vec<f64>) -> RobustStats {
        let mean = samples.iter().sum::<f64>() / samples.len().max(1) as f64;
        RobustStats {
            nominal,
            mean,
            quantile_value: quantile(&samples, self.quantile),
            quantile: self.quantile,
            samples,
        }
    }

    /// The value the optimiser minimises.
    pub fn objective(&self, s: &RobustStats) -> f64 {
        match self.statistic {
            Statistic::Mean => s.mean,
            Statistic::Quantile => s.quantile_value,
        }
    }
}

/// The q-quantile of `v` by linear interpolation between order statistics (type 7, the
/// default of R and NumPy).
pub fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let h = (s.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_matches_numpy_type_7() {
        // numpy.quantile([3, 1, 4, 1, 5], 0.9) = 4.6; q = 0.5 → 3; q = 0 and 1 → the extremes.
        let v = [3.0, 1.0, 4.0, 1.0, 5.0];
        assert!((quantile(&v, 0.9) - 4.6).abs() < 1e-12);
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 5.0);
    }

    #[test]
    fn sample_is_fixed_by_the_seed_and_inside_the_tolerances() {
        let raw = RawRobust {
            samples: Some(64),
            seed: Some(7),
            stiffness_tolerance: Some(0.05),
            damping_tolerance: Some(0.10),
            payload_kg: Some([0.0, 2000.0]),
            ..Default::default()
        };
        let a = raw.resolve("problem.robust").unwrap();
        let b = raw.resolve("problem.robust").unwrap();
        assert_eq!(a, b);
        for c in &a.conditions {
            assert!(c.stiffness_factor.iter().all(|f| (0.95..=1.05).contains(f)));
            assert!(c.damping_factor.iter().all(|f| (0.9..=1.1).contains(f)));
            assert!((0.0..=2000.0).contains(&c.payload_kg.unwrap()));
        }
        // The draws spread over the band (not all at one end).
        let lo = a
            .conditions
            .iter()
            .filter(|c| c.stiffness_factor[0] < 1.0)
            .count();
        assert!(lo > 16 && lo < 48, "{lo}");
        // Adding the payload range leaves the tolerance draws alone.
        let no_payload = RawRobust {
            payload_kg: None,
            ..raw.clone()
        }
        .resolve("problem.robust")
        .unwrap();
        for (x, y) in a.conditions.iter().zip(&no_payload.conditions) {
            assert_eq!(x.stiffness_factor, y.stiffness_factor);
            assert_eq!(x.damping_factor, y.damping_factor);
        }
        let other = RawRobust {
            seed: Some(8),
            ..raw
        }
        .resolve("problem.robust")
        .unwrap();
        assert_ne!(a.conditions, other.conditions);
    }

    #[test]
    fn bad_settings_name_the_field() {
        let e = RawRobust {
            stiffness_tolerance: Some(0.9),
            ..Default::default()
        }
        .resolve("problem.robust")
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("problem.robust.stiffness_tolerance") && e.contains("0.9"),
            "{e}"
        );
        let e = RawRobust::default()
            .resolve("problem.robust")
            .unwrap_err()
            .to_string();
        assert!(e.contains("nothing is uncertain"), "{e}");
        let e = RawRobust {
            damping_tolerance: Some(0.1),
            statistic: Some("median".into()),
            ..Default::default()
        }
        .resolve("problem.robust")
        .unwrap_err()
        .to_string();
        assert!(e.contains("statistic") && e.contains("median"), "{e}");
    }
}
