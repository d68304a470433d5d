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
pub mod envelope;
pub mod fixed_point;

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
    /// No condition on the sign of k'(z).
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
    /// Largest static deflection of each axle's design wheel load (cm): `P_b(1) F(δ_max) ≥ W`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_static_deflection_cm: Option<f64>,
    /// Smallest static deflection of the design wheel load (cm): the tire must not be too stiff
    /// either; at most `max_static_deflection_cm`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_static_deflection_cm: Option<f64>,
    /// Upper end Z of the working range [0, Z] on which the stiffness floor holds (cm; default 4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_range_cm: Option<f64>,
    /// Stiffness floor k_min (N/cm): `F'(z) ≥ k_min` on the whole working range; required.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_stiffness_n_per_cm: Option<f64>,
    /// Stability floor (N/cm): `F'(z) ≥` this on [0, δ_max], the static range (report §V-1-3-2:
    /// soft tires hurt stability); needs `max_static_deflection_cm`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stability_stiffness_n_per_cm: Option<f64>,
    /// Sign of the stiffness's slope over the working range; default `any`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monotonicity: Option<Monotonicity>,
    /// One design wheel load for both axles (N), e.g. the report's 8500 N static point
    /// [R §V-1-3]; default: the most loaded wheel of each axle of the reference truck.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design_load_n: Option<f64>,
    /// Static deflection limit of every laden load case (payload > 0) and of the rated load, at
    /// the design's own laden equilibrium (cm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub laden_max_static_deflection_cm: Option<f64>,
    /// Load capacity: the law reaches `capacity_factor` × the rated-load static wheel load
    /// within `capacity_deflection_cm`, with k ≥ k_min on [0, capacity_deflection_cm].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub capacity_factor: Option<f64>,
    /// Deflection (cm) within which the law must reach the capacity load; with `capacity_factor`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub capacity_deflection_cm: Option<f64>,
    /// Working range: k ≥ k_min up to the largest dynamic deflection of the design's own sweeps
    /// (every load case) plus this margin (cm, default 0: the check is always on); a black-box
    /// constraint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub working_range_margin_cm: Option<f64>,
    /// Contact loss: the longest time any wheel spends in the air in one run (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_air_time_s: Option<f64>,
    /// The same for the laden load cases (default: `max_air_time_s`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub laden_max_air_time_s: Option<f64>,
    /// Peak tire force: the largest total contact force of each wheel in any run of any load
    /// case, as a multiple of the largest static load that wheel carries in the load cases
    /// (its design load); a black-box constraint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_peak_force_factor: Option<f64>,
    /// Stability floors (docs/model.md#stability), rated load raised 3.0 m: lateral and forward tip
    /// angles (degrees), absolute...
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_lateral_tip_deg: Option<f64>,
    /// Floor of the laden-raised forward tip angle (degrees), absolute.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_forward_tip_deg: Option<f64>,
    /// ... or as a fraction of the reference truck's (e.g. 0.95: no worse than 95 %).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_floor_fraction: Option<f64>,
}

impl RawConstraints {
    /// `self` with the keys set in `over` replacing its own (a run's table over the problem's).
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
            laden_max_static_deflection_cm: over
                .laden_max_static_deflection_cm
                .or(self.laden_max_static_deflection_cm),
            capacity_factor: over.capacity_factor.or(self.capacity_factor),
            capacity_deflection_cm: over.capacity_deflection_cm.or(self.capacity_deflection_cm),
            working_range_margin_cm: over
                .working_range_margin_cm
                .or(self.working_range_margin_cm),
            max_air_time_s: over.max_air_time_s.or(self.max_air_time_s),
            laden_max_air_time_s: over.laden_max_air_time_s.or(self.laden_max_air_time_s),
            max_peak_force_factor: over.max_peak_force_factor.or(self.max_peak_force_factor),
            min_lateral_tip_deg: over.min_lateral_tip_deg.or(self.min_lateral_tip_deg),
            min_forward_tip_deg: over.min_forward_tip_deg.or(self.min_forward_tip_deg),
            tip_floor_fraction: over.tip_floor_fraction.or(self.tip_floor_fraction),
        }
    }

    /// Validate, with the reference truck's wheel loads (starting point of the own-equilibrium
    /// fixed point) and the flat-ground factors of each axle.
    /// `reference_tip_deg`: the reference truck's laden-raised lateral and forward tip angles
    /// (needed with `tip_floor_fraction`).
    pub fn resolve(
        &self,
        loads: &LoadSet,
        laden_cases: &[String],
        flat_factor: [f64; 2],
        reference_tip_deg: Option<[f64; 2]>,
    ) -> Result<Constraints, InputError> {
        let wheel_load_n = loads.unladen;
        let tire_flat_factor = flat_factor;
        // Each value inside its physical range [crate::limits].
        let pos = |k: &str, v: Option<f64>| {
            let limit = match k {
                "max_static_deflection_cm"
                | "min_static_deflection_cm"
                | "laden_max_static_deflection_cm"
                | "capacity_deflection_cm" => STATIC_DEFLECTION_CM,
                "capacity_factor" => crate::limits::CAPACITY_FACTOR,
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
        let laden_max = pos(
            "laden_max_static_deflection_cm",
            self.laden_max_static_deflection_cm,
        )?;
        if laden_max.is_some() && laden_cases.is_empty() && loads.rated.is_none() {
            return Err(InputError::new(
                "constraints.laden_max_static_deflection_cm",
                laden_max.unwrap_or_default(),
                "needs a laden load case (problem.load_cases with payload_kg > 0) or capacity_factor",
            ));
        }
        if laden_cases.len() != loads.laden.len() {
            return Err(InputError::new(
                "problem.load_cases",
                laden_cases.len(),
                format!("{} laden reference loads given", loads.laden.len()),
            ));
        }
        let laden = match laden_max {
            None => vec![],
            Some(_) => laden_cases
                .iter()
                .zip(&loads.laden)
                .map(|(n, w)| StaticCase {
                    name: n.clone(),
                    wheel_load_n: *w,
                })
                .collect(),
        };
        let factor = pos("capacity_factor", self.capacity_factor)?;
        let zcap = pos("capacity_deflection_cm", self.capacity_deflection_cm)?;
        let capacity = match (factor, zcap, loads.rated) {
            (None, None, _) => None,
            (Some(f), Some(z), Some(w)) => {
                if f < 1.0 {
                    return Err(InputError::new(
                        "constraints.capacity_factor",
                        f,
                        "must be >= 1 (a multiple of the rated-load static wheel load)",
                    ));
                }
                Some(Capacity {
                    factor: f,
                    deflection_cm: z,
                    wheel_load_n: w,
                })
            }
            (Some(_), Some(_), None) => {
                return Err(InputError::new(
                    "constraints.capacity_factor",
                    factor.unwrap_or_default(),
                    "the reference truck has no static equilibrium at the rated load",
                ))
            }
            (Some(f), None, _) => {
                return Err(InputError::new(
                    "constraints.capacity_factor",
                    f,
                    "needs capacity_deflection_cm (the deflection allowed at the capacity load)",
                ))
            }
            (None, Some(z), _) => {
                return Err(InputError::new(
                    "constraints.capacity_deflection_cm",
                    z,
                    "needs capacity_factor (the capacity load as a multiple of the rated-load static wheel load)",
                ))
            }
        };
        // Always on: a design that leaves its certified range is infeasible (its
        // stiffness floor is not certified there).
        let margin = Some(crate::error::require_nonnegative(
            "constraints.working_range_margin_cm",
            self.working_range_margin_cm.unwrap_or(0.0),
        )?);
        let air = self
            .max_air_time_s
            .map(|v| crate::error::require_nonnegative("constraints.max_air_time_s", v))
            .transpose()?;
        let laden_air = self
            .laden_max_air_time_s
            .map(|v| crate::error::require_nonnegative("constraints.laden_max_air_time_s", v))
            .transpose()?;
        if laden_air.is_some() && air.is_none() {
            return Err(InputError::new(
                "constraints.laden_max_air_time_s",
                laden_air.unwrap_or_default(),
                "needs max_air_time_s (the unladen limit)",
            ));
        }
        let peak = self
            .max_peak_force_factor
            .map(|v| crate::limits::PEAK_FORCE_FACTOR.check("constraints.max_peak_force_factor", v))
            .transpose()?;
        let tip_floor = match (
            self.tip_floor_fraction,
            self.min_lateral_tip_deg,
            self.min_forward_tip_deg,
        ) {
            (None, None, None) => None,
            (Some(f), None, None) => {
                if !(f > 0.0 && f <= 1.0) {
                    return Err(InputError::new(
                        "constraints.tip_floor_fraction",
                        f,
                        "must be within (0, 1] (a fraction of the reference truck's tip angles)",
                    ));
                }
                let r = reference_tip_deg.ok_or_else(|| {
                    InputError::new(
                        "constraints.tip_floor_fraction",
                        f,
                        "the reference truck's stability could not be computed",
                    )
                })?;
                Some([f * r[0], f * r[1]])
            }
            (Some(f), _, _) => {
                return Err(InputError::new(
                    "constraints.tip_floor_fraction",
                    f,
                    "give either tip_floor_fraction or min_lateral_tip_deg/min_forward_tip_deg",
                ))
            }
            (None, lat, fwd) => {
                let check = |k: &str, v: Option<f64>| -> Result<f64, InputError> {
                    match v {
                        None => Ok(0.0),
                        Some(v) if v.is_finite() && (0.0..90.0).contains(&v) => Ok(v),
                        Some(v) => Err(InputError::new(
                            format!("constraints.{k}"),
                            v,
                            "must be an angle within [0, 90) degrees",
                        )),
                    }
                };
                Some([
                    check("min_lateral_tip_deg", lat)?,
                    check("min_forward_tip_deg", fwd)?,
                ])
            }
        };
        Ok(Constraints {
            tip_floor_deg: tip_floor,
            laden_max_static_deflection_cm: laden_max,
            laden,
            capacity,
            working_range_margin_cm: margin,
            max_air_time_s: air,
            laden_max_air_time_s: laden_air.or(air),
            max_peak_force_factor: peak,
            design_load_fixed: self.design_load_n.is_some(),
            tire_flat_factor,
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

/// Wheel loads (most loaded wheel of each axle: front, rear; N) of the truck's static
/// equilibria: unladen, each laden load case, and the rated load in travel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadSet {
    /// Unladen truck (N, front and rear).
    pub unladen: [f64; 2],
    /// Each laden load case, in the order of the problem's load cases (N, front and rear).
    pub laden: Vec<[f64; 2]>,
    /// The rated load in travel (N, front and rear), when a capacity constraint needs it.
    pub rated: Option<[f64; 2]>,
}

impl LoadSet {
    /// The most loaded wheel of each axle from FL, FR, RL, RR.
    pub fn axle_max(wheel_loads_n: [f64; 4]) -> [f64; 2] {
        [
            wheel_loads_n[0].max(wheel_loads_n[1]),
            wheel_loads_n[2].max(wheel_loads_n[3]),
        ]
    }

    /// Largest relative difference of two load sets of the same shape (∞ if they differ).
    pub fn relative_change(&self, other: &LoadSet) -> f64 {
        let mut a: Vec<f64> = self.unladen.to_vec();
        let mut b: Vec<f64> = other.unladen.to_vec();
        if self.laden.len() != other.laden.len() || self.rated.is_some() != other.rated.is_some() {
            return f64::INFINITY;
        }
        for (x, y) in self.laden.iter().zip(&other.laden) {
            a.extend(x);
            b.extend(y);
        }
        if let (Some(x), Some(y)) = (self.rated, other.rated) {
            a.extend(x);
            b.extend(y);
        }
        a.iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs() / x.abs().max(y.abs()).max(1.0))
            .fold(0.0, f64::max)
    }
}

/// A laden load case's static deflection limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticCase {
    /// Name of the load case.
    pub name: String,
    /// Most loaded wheel of each axle (N), updated to the design's own equilibrium.
    pub wheel_load_n: [f64; 2],
}

/// Load capacity: `P_b(1) F(capacity_deflection) ≥ factor × W_rated` and
/// `k ≥ k_min` on `[0, capacity_deflection]`. The exact condition (k > 0 up to the deflection
/// z_cap where the law carries factor × W) is not convex in the coefficients, since z_cap
/// depends on them; fixing the deflection bound at `capacity_deflection_cm` ≥ z_cap makes both
/// rows convex (one linear row, one sum-of-squares floor), a conservative restriction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Capacity {
    /// The capacity load as a multiple of the rated-load static wheel load (≥ 1).
    pub factor: f64,
    /// Deflection (cm) within which the law must carry the capacity load.
    pub deflection_cm: f64,
    /// Most loaded wheel of each axle at the rated load in travel (N), own equilibrium.
    pub wheel_load_n: [f64; 2],
}

/// A validated constraint set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constraints {
    /// Static deflection limit of the laden cases (cm), at each design's own laden equilibrium.
    pub laden_max_static_deflection_cm: Option<f64>,
    /// Laden static cases (empty without `laden_max_static_deflection_cm`).
    pub laden: Vec<StaticCase>,
    /// The load-capacity rows, when the study sets them.
    pub capacity: Option<Capacity>,
    /// Working-range margin (cm): k ≥ k_min up to the sweeps' largest dynamic deflection plus this;
    /// always set (0 by default).
    pub working_range_margin_cm: Option<f64>,
    /// Longest time any wheel may spend in the air in one unladen run (s).
    pub max_air_time_s: Option<f64>,
    /// The same for the laden load cases (s); `max_air_time_s` unless the study gives its own.
    pub laden_max_air_time_s: Option<f64>,
    /// Peak contact force per wheel ≤ this × the wheel's largest static load in the load cases.
    pub max_peak_force_factor: Option<f64>,
    /// Floors of the laden-raised lateral and forward tip angles (degrees)
    /// (docs/model.md#stability).
    pub tip_floor_deg: Option<[f64; 2]>,
    /// The unladen design load is the study's `design_load_n` (not the equilibrium's).
    pub design_load_fixed: bool,
    /// P_b(1) of each axle's tire, whatever the design load (laden and capacity rows).
    pub tire_flat_factor: [f64; 2],
    /// Largest static deflection of the design wheel load (cm).
    pub max_static_deflection_cm: Option<f64>,
    /// Smallest static deflection of the design wheel load (cm).
    pub min_static_deflection_cm: Option<f64>,
    /// Upper end Z of the working range [0, Z] of the stiffness floor (cm).
    pub stiffness_range_cm: f64,
    /// Stiffness floor k_min on [0, Z] (N/cm).
    pub min_stiffness_n_per_cm: f64,
    /// Stability floor on [0, δ_max] (N/cm).
    pub stability_stiffness_n_per_cm: Option<f64>,
    /// Sign required of k'(z) on the working range.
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// min k(z) on [0, stiffness_range] (N/cm) and where (cm).
    pub min_stiffness_n_per_cm: [f64; 2],
    /// Where on [0, stiffness_range] that minimum is reached (cm of deflection).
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
    /// The wheel loads the convex rows use.
    pub fn loads(&self) -> LoadSet {
        LoadSet {
            unladen: self.wheel_load_n,
            laden: self.laden.iter().map(|c| c.wheel_load_n).collect(),
            rated: self.capacity.as_ref().map(|c| c.wheel_load_n),
        }
    }

    /// The same constraints at other wheel loads (a fixed design load stays).
    pub fn with_loads(&self, loads: &LoadSet) -> Constraints {
        let mut c = self.clone();
        if !self.design_load_fixed {
            c.wheel_load_n = loads.unladen;
        }
        for (case, w) in c.laden.iter_mut().zip(&loads.laden) {
            case.wheel_load_n = *w;
        }
        if let (Some(cap), Some(w)) = (c.capacity.as_mut(), loads.rated) {
            cap.wheel_load_n = w;
        }
        c
    }

    /// Whether any convex row depends on the design's own loads.
    pub fn needs_own_loads(&self) -> bool {
        (!self.design_load_fixed
            && (self.max_static_deflection_cm.is_some() || self.min_static_deflection_cm.is_some()))
            || !self.laden.is_empty()
            || self.capacity.is_some()
    }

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
