//! Feasibility of a tire design: what a tire maker can build and what keeps the truck safe.
//!
//! * static deflection limits: under its design wheel load W each tire deflects at most
//!   `max_static_deflection` (and optionally at least `min_static_deflection`) — linear in the
//!   coefficients, `P_b(1) F(δ_max) ≥ W`;
//! * positive stiffness over the whole working range: `k(z) = F'(z) ≥ k_min` for **every**
//!   z ∈ [0, z_range], enforced exactly by a sum-of-squares certificate (a quadratic is
//!   nonnegative on [0, Z] iff `q = σ0 + z (Z − z) σ1` with σ0 an SOS quadratic and σ1 ≥ 0
//!   (Markov–Lukács), which is one 3-dimensional second-order cone);
//! * an optional stability floor `k(z) ≥ k_stability` on [0, δ_max] [R §V-1-3-2: soft tires
//!   hurt stability];
//! * an optional monotonicity of the stiffness (softening: k' ≤ 0, hardening: k' ≥ 0 on the
//!   range; k' is linear in z, so two linear constraints);
//! * the box of the design space.
//!
//! [`clarabel`] (the only module that imports Clarabel) projects candidates onto this convex set
//! and reports infeasible specifications with the solver's status.

pub mod clarabel;

use serde::{Deserialize, Serialize};

use crate::design::Design;
use crate::error::InputError;
use crate::limits::{
    CONSTRAINT_STIFFNESS_N_PER_CM, DESIGN_LOAD_N, STATIC_DEFLECTION_CM, STIFFNESS_RANGE_CM,
};
use crate::tire::LoadLaw;

/// Monotonicity of the stiffness over the working range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Monotonicity {
    Any,
    /// Stiffness decreasing with deflection (p1, p2, q1, q2 of the report).
    Softening,
    /// Stiffness increasing with deflection (p3, p4, q3, q4).
    Hardening,
}

/// Raw constraint table of a study file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConstraints {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_static_deflection_cm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_static_deflection_cm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_range_cm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_stiffness_n_per_cm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stability_stiffness_n_per_cm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monotonicity: Option<Monotonicity>,
    /// One design wheel load for both axles (N), e.g. the report's 8500 N static point
    /// [R §V-1-3]; default: the most loaded wheel of each axle of the reference truck.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design_load_n: Option<f64>,
}

impl RawConstraints {
    pub fn merged(&self, over: &RawConstraints) -> RawConstraints {
        RawConstraints {
            max_static_deflection_cm: over
                .max_static_deflection_cm
                .or(self.max_static_deflection_cm),
            min_static_deflection_cm: over
                .min_static_deflection_cm
                .or(self.min_static_deflection_cm),
            stiffness_range_cm: over.stiffness_range_cm.or(self.stiffness_range_cm),
            min_stiffness_n_per_cm: over.min_stiffness_n_per_cm.or(self.min_stiffness_n_per_cm),
            stability_stiffness_n_per_cm: over
                .stability_stiffness_n_per_cm
                .or(self.stability_stiffness_n_per_cm),
            monotonicity: over.monotonicity.or(self.monotonicity),
            design_load_n: over.design_load_n.or(self.design_load_n),
        }
    }

    /// Validate, with the design wheel loads and flat-ground factors of each axle.
    pub fn resolve(
        &self,
        wheel_load_n: [f64; 2],
        flat_factor: [f64; 2],
    ) -> Result<Constraints, InputError> {
        // Each value inside its physical range [crate::limits].
        let pos = |k: &str, v: Option<f64>| {
            let limit = match k {
                "max_static_deflection_cm" | "min_static_deflection_cm" => STATIC_DEFLECTION_CM,
                "stiffness_range_cm" => STIFFNESS_RANGE_CM,
                "design_load_n" => DESIGN_LOAD_N,
                _ => CONSTRAINT_STIFFNESS_N_PER_CM,
            };
            v.map(|v| limit.check(&format!("constraints.{k}"), v))
                .transpose()
        };
        let max = pos("max_static_deflection_cm", self.max_static_deflection_cm)?;
        let min = pos("min_static_deflection_cm", self.min_static_deflection_cm)?;
        if let (Some(lo), Some(hi)) = (min, max) {
            if lo > hi {
                return Err(InputError::new(
                    "constraints.min_static_deflection_cm",
                    lo,
                    format!("must be <= max_static_deflection_cm ({hi})"),
                ));
            }
        }
        let range = pos("stiffness_range_cm", self.stiffness_range_cm)?.unwrap_or(4.0);
        let kmin =
            pos("min_stiffness_n_per_cm", self.min_stiffness_n_per_cm)?.ok_or_else(|| {
                InputError::new(
                    "constraints.min_stiffness_n_per_cm",
                    "",
                    "missing: the stiffness floor k_min > 0 over the working range",
                )
            })?;
        let stab = pos(
            "stability_stiffness_n_per_cm",
            self.stability_stiffness_n_per_cm,
        )?;
        // A design load is a property of the law (the report's static point F(z0) = F0), so
        // the flat-ground factor P_b(1) does not enter then.
        let (wheel_load_n, flat_factor) = match pos("design_load_n", self.design_load_n)? {
            Some(w) => ([w, w], [1.0, 1.0]),
            None => (wheel_load_n, flat_factor),
        };
        if stab.is_some() && max.is_none() {
            return Err(InputError::new(
                "constraints.stability_stiffness_n_per_cm",
                stab.unwrap_or_default(),
                "needs max_static_deflection_cm (the floor holds on [0, δ_max])",
            ));
        }
        Ok(Constraints {
            max_static_deflection_cm: max,
            min_static_deflection_cm: min,
            stiffness_range_cm: range,
            min_stiffness_n_per_cm: kmin,
            stability_stiffness_n_per_cm: stab,
            monotonicity: self.monotonicity.unwrap_or(Monotonicity::Any),
            wheel_load_n,
            flat_factor,
        })
    }
}

/// A validated constraint set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constraints {
    pub max_static_deflection_cm: Option<f64>,
    pub min_static_deflection_cm: Option<f64>,
    pub stiffness_range_cm: f64,
    pub min_stiffness_n_per_cm: f64,
    pub stability_stiffness_n_per_cm: Option<f64>,
    pub monotonicity: Monotonicity,
    /// Design load of the most loaded wheel of each axle (front, rear), N.
    pub wheel_load_n: [f64; 2],
    /// P_b(1) of each axle's tire: the flat-ground force is P_b(1) F(δ).
    pub flat_factor: [f64; 2],
}

/// Minimum of the stiffness `k(z) = c1 + 2 c2 z + 3 c3 z²` (cm units, N/cm) on `[0, zmax]`,
/// exactly (endpoints and the vertex).
pub fn min_stiffness_n_per_cm(c: &[f64; 3], zmax_cm: f64) -> (f64, f64) {
    let k = |z: f64| c[0] + 2.0 * c[1] * z + 3.0 * c[2] * z * z;
    let mut best = (k(0.0), 0.0);
    let mut try_z = |z: f64| {
        if (0.0..=zmax_cm).contains(&z) && k(z) < best.0 {
            best = (k(z), z);
        }
    };
    try_z(zmax_cm);
    if c[2] != 0.0 {
        try_z(-c[1] / (3.0 * c[2]));
    }
    best
}

/// What a reported design certifies, per axle (front, rear).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    /// min k(z) on [0, stiffness_range] (N/cm) and where (cm).
    pub min_stiffness_n_per_cm: [f64; 2],
    pub min_stiffness_at_cm: [f64; 2],
    /// min k(z) on [0, δ_max] (N/cm), if a stability floor is set.
    pub min_stiffness_static_range_n_per_cm: Option<[f64; 2]>,
    /// Static deflection of the design wheel load (cm), from the law alone.
    pub design_static_deflection_cm: [f64; 2],
    /// Static deflection of each wheel FL, FR, RL, RR at the truck's equilibrium (cm).
    pub static_deflection_cm: [f64; 4],
    /// Stiffness at the static point of each wheel (N/cm).
    pub static_stiffness_n_per_cm: [f64; 4],
    /// Every constraint holds (tolerance 1e-6 relative) at the design loads.
    pub feasible: bool,
    /// Whether the stability floor is active (within 1 %) at the optimum.
    pub stability_floor_active: Option<bool>,
    /// Whether the static-deflection limit is active (within 1 %).
    pub deflection_limit_active: Option<bool>,
}

impl Constraints {
    /// The certificate of a design; `static_*` come from the truck's equilibrium.
    pub fn certify(
        &self,
        d: &Design,
        static_deflection_m: [f64; 4],
        static_stiffness_n_per_m: [f64; 4],
    ) -> Certificate {
        let laws = [d.front_cm, d.rear_cm];
        let mut mink = [0.0; 2];
        let mut minz = [0.0; 2];
        let mut minstab = [0.0; 2];
        let mut ddefl = [0.0; 2];
        let mut ok = true;
        let tol = 1e-6;
        for a in 0..2 {
            let (k, z) = min_stiffness_n_per_cm(&laws[a], self.stiffness_range_cm);
            mink[a] = k;
            minz[a] = z;
            ok &= k >= self.min_stiffness_n_per_cm * (1.0 - tol);
            let law = LoadLaw::from_cm(laws[a][0], laws[a][1], laws[a][2]);
            let w = self.wheel_load_n[a] / self.flat_factor[a];
            ddefl[a] = law
                .deflection_at_load_m(w, 0.2)
                .map_or(f64::INFINITY, |z| z * 100.0);
            if let Some(dmax) = self.max_static_deflection_cm {
                ok &= ddefl[a] <= dmax * (1.0 + tol);
                if let Some(ks) = self.stability_stiffness_n_per_cm {
                    minstab[a] = min_stiffness_n_per_cm(&laws[a], dmax).0;
                    ok &= minstab[a] >= ks * (1.0 - tol);
                }
            }
            if let Some(dmin) = self.min_static_deflection_cm {
                ok &= ddefl[a] >= dmin * (1.0 - tol);
            }
            let kp = |z: f64| 2.0 * laws[a][1] + 6.0 * laws[a][2] * z;
            let scale = laws[a][0].abs().max(1.0) * 1e-9;
            match self.monotonicity {
                Monotonicity::Any => {}
                Monotonicity::Softening => {
                    ok &= kp(0.0) <= scale && kp(self.stiffness_range_cm) <= scale
                }
                Monotonicity::Hardening => {
                    ok &= kp(0.0) >= -scale && kp(self.stiffness_range_cm) >= -scale
                }
            }
        }
        Certificate {
            min_stiffness_n_per_cm: mink,
            min_stiffness_at_cm: minz,
            min_stiffness_static_range_n_per_cm: self.stability_stiffness_n_per_cm.map(|_| minstab),
            design_static_deflection_cm: ddefl,
            static_deflection_cm: static_deflection_m.map(|d| d * 100.0),
            static_stiffness_n_per_cm: static_stiffness_n_per_m.map(|k| k * 1e-2),
            feasible: ok,
            stability_floor_active: self
                .stability_stiffness_n_per_cm
                .map(|ks| minstab.iter().any(|&m| (m / ks - 1.0).abs() < 0.01)),
            deflection_limit_active: self
                .max_static_deflection_cm
                .map(|dm| ddefl.iter().any(|&d| (d / dm - 1.0).abs() < 0.01)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_minimum_of_the_stiffness_agrees_with_dense_sampling() {
        for c in [
            [6000.0, -444.0, 0.0],
            [9454.0, -1570.0, 0.0],
            [5000.0, 800.0, -300.0],
            [3000.0, -2000.0, 600.0],
        ] {
            let (k, _) = min_stiffness_n_per_cm(&c, 4.0);
            let dense = (0..=40000)
                .map(|i| {
                    let z = 4.0 * i as f64 / 40000.0;
                    c[0] + 2.0 * c[1] * z + 3.0 * c[2] * z * z
                })
                .fold(f64::INFINITY, f64::min);
            assert!((k - dense).abs() < 1e-3, "{c:?}: {k} vs {dense}");
        }
    }
}
