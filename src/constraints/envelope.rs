//! Every constraint of a design, assessed where it holds: at the design's own equilibria
//! (unladen, laden, rated load) and over the deflections its own sweeps reach.
//!
//! The convex rows (static deflection, stiffness floors, monotonicity, capacity) are enforced
//! by the projection and re-checked here at the design's own loads; the black-box ones need a
//! simulation: the working range (k ≥ k_min up to the largest dynamic deflection + a margin)
//! and contact loss (time in the air per wheel). Pure: the caller supplies the equilibria and
//! the sweep statistics.

use serde::{Deserialize, Serialize};

use super::{min_stiffness_n_per_cm, Constraints, Monotonicity};
use crate::design::Design;
use crate::tire::LoadLaw;

/// Relative tolerance of a margin before a constraint counts as violated (the projection and
/// the equilibrium are solved to ~1e-9; the fixed point to 1e-7 on the loads).
pub const FEASIBILITY_TOLERANCE: f64 = 1e-5;
/// A constraint is active when its relative margin is below this (1 %).
pub const ACTIVE_MARGIN: f64 = 0.01;
/// Largest certified range (cm): no 54–68 cm forklift tire deflects further before its rim
/// [R §II: the laws are measured up to ~4 cm].
pub const CERTIFIED_RANGE_CAP_CM: f64 = 10.0;

/// One assessed constraint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConstraintValue {
    /// The constraint's name, with its axle or wheel and load case (`static_deflection_max_front`,
    /// `stiffness_floor_rear`, `peak_force_unladen_FL`...).
    pub name: String,
    /// The assessed quantity, in the constraint's own unit (cm, N/cm, s, a force ratio, degrees).
    /// JSON has no infinity: a non-finite value (no deflection carries the load, no tip angle)
    /// is written as `null` and read back as NaN, so that a journal holding one can be resumed.
    #[serde(deserialize_with = "null_as_nan")]
    pub value: f64,
    /// The bound it is held to, in the same unit.
    pub limit: f64,
    /// Relative margin, positive when satisfied: (limit − value)/scale for an upper limit,
    /// (value − limit)/scale for a floor.
    pub margin: f64,
    /// Whether the constraint is active: its margin is below [`ACTIVE_MARGIN`] (1 %), violated
    /// constraints included.
    pub active: bool,
}

/// A number, or `null` (what serde_json writes for a non-finite one) as NaN.
fn null_as_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl ConstraintValue {
    /// `value ≤ limit`.
    pub fn upper(name: impl Into<String>, value: f64, limit: f64) -> Self {
        Self::make(
            name.into(),
            value,
            limit,
            (limit - value) / limit.abs().max(1e-12),
        )
    }

    /// `value ≥ limit` (relative to `scale`, e.g. the limit itself).
    pub fn lower(name: impl Into<String>, value: f64, limit: f64, scale: f64) -> Self {
        Self::make(
            name.into(),
            value,
            limit,
            (value - limit) / scale.abs().max(1e-12),
        )
    }

    fn make(name: String, value: f64, limit: f64, margin: f64) -> Self {
        // A NaN or infinite value (no deflection reaches the load) is a full violation.
        let margin = if margin.is_finite() { margin } else { -1.0 };
        ConstraintValue {
            name,
            value,
            limit,
            margin,
            active: margin < ACTIVE_MARGIN,
        }
    }

    /// Whether the margin is below −[`FEASIBILITY_TOLERANCE`]: the constraint does not hold.
    pub fn violated(&self) -> bool {
        self.margin < -FEASIBILITY_TOLERANCE
    }

    /// This constraint's share of the total violation (0 when satisfied).
    pub fn violation(&self) -> f64 {
        if self.violated() {
            -self.margin
        } else {
            0.0
        }
    }
}

/// Total violation (Deb's rules rank infeasible designs by it) and the violated names.
pub fn total_violation(cs: &[ConstraintValue]) -> (f64, Vec<String>) {
    let v = cs.iter().map(|c| c.violation()).sum();
    let names = cs
        .iter()
        .filter(|c| c.violated())
        .map(|c| c.name.clone())
        .collect();
    (v, names)
}

/// One load case of a design: its own static equilibrium and, when simulated, its sweep's
/// largest deflection and air time per wheel (FL, FR, RL, RR).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseState {
    /// Name of the load case (`unladen`, or the load case's own name).
    pub name: String,
    /// Payload of the case in the travel position (kg; 0 unladen).
    pub payload_kg: f64,
    /// Static ground deflection of FL, FR, RL, RR at the case's own equilibrium (m).
    pub static_deflection_m: [f64; 4],
    /// Largest ground deflection of each wheel over the case's sweep (m); `None` when not
    /// simulated.
    pub max_deflection_m: Option<[f64; 4]>,
    /// Longest time each wheel spent in the air in one run of the sweep (s); `None` when not
    /// simulated or without contact statistics.
    pub air_time_s: Option<[f64; 4]>,
    /// Static wheel loads of this case's own equilibrium (N).
    pub static_load_n: [f64; 4],
    /// Largest total contact force per wheel over the case's sweep (N), when simulated with
    /// contact statistics.
    pub peak_force_n: Option<[f64; 4]>,
}

/// The largest Z ≤ [`CERTIFIED_RANGE_CAP_CM`] with k(z) ≥ k_min on [0, Z] (cm): the first
/// crossing of k = k_min, 0 if k(0) < k_min or k starts at k_min and falls.
pub fn certified_range_cm(c: &[f64; 3], k_min: f64) -> f64 {
    let k = |z: f64| c[0] + 2.0 * c[1] * z + 3.0 * c[2] * z * z;
    // Below the floor at 0, or on it (within round-off) and falling: nothing is certified.
    if k(0.0) < k_min * (1.0 - 1e-9) || (k(0.0) <= k_min && k(1e-6) < k_min) {
        return 0.0;
    }
    // k(z) − k_min = a z² + b z + cc with cc ≥ 0 from here on.
    let (a, b, cc) = (3.0 * c[2], 2.0 * c[1], c[0] - k_min);
    let crossing = if a.abs() < 1e-12 {
        (b.abs() > 1e-12).then(|| -cc / b)
    } else {
        // Only the root (−b − √disc)/(2a) can be where k falls through k_min: for a > 0 it is
        // the smaller root (k < k_min between the two, so the larger is where k climbs back);
        // for a < 0 with cc ≥ 0 the other root is ≤ 0.
        let disc = b * b - 4.0 * a * cc;
        (disc >= 0.0).then(|| (-b - disc.sqrt()) / (2.0 * a))
    };
    crossing
        // A tangency (k touches k_min) is not a crossing.
        .filter(|&z| z > 1e-12 && k(z + 1e-6) < k_min)
        .map_or(CERTIFIED_RANGE_CAP_CM, |z| z.min(CERTIFIED_RANGE_CAP_CM))
}

const AXLES: [&str; 2] = ["front", "rear"];
const WHEELS: [&str; 4] = ["FL", "FR", "RL", "RR"];

/// Every constraint of `c` for design `d` in the load cases `cases` (the first with payload 0
/// is the unladen one) and, for the capacity, the rated-load static equilibrium (`rated`:
/// most loaded wheel per axle, N; `Err` when it has none).
pub fn assess(
    c: &Constraints,
    d: &Design,
    cases: &[CaseState],
    rated: Option<Result<[f64; 2], String>>,
) -> Vec<ConstraintValue> {
    let laws = [d.front_cm, d.rear_cm];
    let mut out = vec![];
    let axle_max = |v: [f64; 4], a: usize| v[2 * a].max(v[2 * a + 1]);
    let unladen = cases.iter().find(|s| s.payload_kg == 0.0);
    for a in 0..2 {
        let ax = AXLES[a];
        let law = LoadLaw::from_cm(laws[a][0], laws[a][1], laws[a][2]);
        // Static deflection: at the design load (law alone) when one is given [R §V-1-3],
        // else at the unladen own equilibrium.
        let static_cm = if c.design_load_fixed {
            Some(
                law.deflection_at_load_m(c.wheel_load_n[a] / c.flat_factor[a], 0.2)
                    .map_or(f64::INFINITY, |z| z * 100.0),
            )
        } else {
            unladen.map(|s| axle_max(s.static_deflection_m, a) * 100.0)
        };
        if let Some(z) = static_cm {
            if let Some(m) = c.max_static_deflection_cm {
                out.push(ConstraintValue::upper(
                    format!("static_deflection_max_{ax}"),
                    z,
                    m,
                ));
            }
            if let Some(m) = c.min_static_deflection_cm {
                out.push(ConstraintValue::lower(
                    format!("static_deflection_min_{ax}"),
                    z,
                    m,
                    m,
                ));
            }
        }
        if let Some(m) = c.laden_max_static_deflection_cm {
            for s in cases.iter().filter(|s| s.payload_kg > 0.0) {
                out.push(ConstraintValue::upper(
                    format!("static_deflection_{}_{ax}", s.name),
                    axle_max(s.static_deflection_m, a) * 100.0,
                    m,
                ));
            }
        }
        let kmin = c.min_stiffness_n_per_cm;
        let (k, _) = min_stiffness_n_per_cm(&laws[a], c.stiffness_range_cm);
        out.push(ConstraintValue::lower(
            format!("stiffness_floor_{ax}"),
            k,
            kmin,
            kmin,
        ));
        if let (Some(ks), Some(dm)) = (c.stability_stiffness_n_per_cm, c.max_static_deflection_cm) {
            let (k, _) = min_stiffness_n_per_cm(&laws[a], dm);
            out.push(ConstraintValue::lower(
                format!("stability_stiffness_{ax}"),
                k,
                ks,
                ks,
            ));
        }
        if c.monotonicity != Monotonicity::Any {
            // k'(z) = 2 c2 + 6 c3 z is linear: its extremes are at 0 and the range's end.
            let kp = |z: f64| 2.0 * laws[a][1] + 6.0 * laws[a][2] * z;
            let ends = [kp(0.0), kp(c.stiffness_range_cm)];
            let scale = laws[a][0].abs().max(1.0);
            let (name, v) = match c.monotonicity {
                Monotonicity::Softening => ("softening", ends[0].max(ends[1])),
                _ => ("hardening", -ends[0].min(ends[1])),
            };
            // k' ≤ 0 (softening) or −k' ≤ 0 (hardening), relative to c1 per cm.
            out.push(ConstraintValue::make(
                format!("monotonicity_{name}_{ax}"),
                v,
                0.0,
                if v <= 1e-9 * scale { 0.0 } else { -v / scale },
            ));
        }
        if let Some(cap) = &c.capacity {
            let zlim = cap.deflection_cm;
            match &rated {
                Some(Ok(w)) => {
                    let load = cap.factor * w[a] / c.tire_flat_factor[a];
                    let z = law
                        .deflection_at_load_m(load, 0.2)
                        .map_or(f64::INFINITY, |z| z * 100.0);
                    out.push(ConstraintValue::upper(
                        format!("capacity_deflection_{ax}"),
                        z,
                        zlim,
                    ));
                    let zk = if z.is_finite() { z } else { zlim };
                    let (k, _) = min_stiffness_n_per_cm(&laws[a], zk);
                    out.push(ConstraintValue::lower(
                        format!("capacity_stiffness_{ax}"),
                        k,
                        kmin,
                        kmin,
                    ));
                }
                _ => out.push(ConstraintValue::make(
                    format!("capacity_deflection_{ax}"),
                    f64::INFINITY,
                    zlim,
                    -1.0,
                )),
            }
        }
        if let Some(margin) = c.working_range_margin_cm {
            let reach = cases
                .iter()
                .filter_map(|s| s.max_deflection_m.map(|m| axle_max(m, a) * 100.0))
                .fold(f64::NEG_INFINITY, f64::max);
            if reach.is_finite() {
                out.push(ConstraintValue::upper(
                    format!("working_range_{ax}"),
                    reach + margin,
                    certified_range_cm(&laws[a], kmin),
                ));
            }
        }
    }
    if let Some(factor) = c.max_peak_force_factor {
        // A tire is specified for the largest static load it carries (unladen front / laden
        // rear differ); the peak of every simulated case is held against that one load.
        let design_load = cases.iter().fold([0.0f64; 4], |m, s| {
            [0, 1, 2, 3].map(|i| m[i].max(s.static_load_n[i]))
        });
        for s in cases {
            if let Some(peak) = s.peak_force_n {
                for (w, name) in WHEELS.iter().enumerate() {
                    out.push(ConstraintValue::upper(
                        format!("peak_force_{}_{name}", s.name),
                        peak[w] / design_load[w].max(1.0),
                        factor,
                    ));
                }
            }
        }
    }
    for s in cases {
        let limit = if s.payload_kg > 0.0 {
            c.laden_max_air_time_s
        } else {
            c.max_air_time_s
        };
        if let (Some(limit), Some(air)) = (limit, s.air_time_s) {
            for (w, name) in WHEELS.iter().enumerate() {
                // Relative to the limit (or 10 ms for a zero limit).
                out.push(ConstraintValue::make(
                    format!("air_time_{}_{name}", s.name),
                    air[w],
                    limit,
                    (limit - air[w]) / limit.max(0.01),
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An infinite value (a law that never carries the capacity load) goes to a journal as
    /// `null` and comes back as NaN with its margin, so that the run can be resumed.
    #[test]
    fn a_non_finite_value_survives_a_journal_round_trip() {
        let c = ConstraintValue::make("capacity_deflection_front".into(), f64::INFINITY, 5.0, -1.0);
        let text = serde_json::to_string(&c).unwrap();
        assert!(text.contains(r#""value":null"#), "{text}");
        let back: ConstraintValue = serde_json::from_str(&text).unwrap();
        assert!(back.value.is_nan());
        assert_eq!((back.limit, back.margin, back.active), (5.0, -1.0, true));
        assert!(back.violated());
        let finite: ConstraintValue = serde_json::from_str(
            r#"{"name":"a","value":1.5,"limit":2,"margin":0.25,"active":false}"#,
        )
        .unwrap();
        assert_eq!(finite.value, 1.5);
    }

    /// Constraints from a `[constraints]` table at unladen design loads (front, rear; N) alone.
    fn resolved(text: &str, unladen: [f64; 2]) -> Constraints {
        let raw: super::super::RawConstraints = toml::from_str(text).unwrap();
        raw.resolve(
            &super::super::LoadSet {
                unladen,
                laden: vec![],
                rated: None,
            },
            &[],
            [1.0, 1.0],
            None,
        )
        .unwrap()
    }

    #[test]
    fn certified_range_is_the_first_crossing_of_the_floor() {
        // Linear: never crosses.
        assert_eq!(
            certified_range_cm(&[6000.0, 0.0, 0.0], 1000.0),
            CERTIFIED_RANGE_CAP_CM
        );
        // Softening quadratic: k = 6000 − 1000 z crosses 1000 at 5 cm.
        assert!((certified_range_cm(&[6000.0, -500.0, 0.0], 1000.0) - 5.0).abs() < 1e-12);
        // Below the floor at 0.
        assert_eq!(certified_range_cm(&[500.0, 0.0, 0.0], 1000.0), 0.0);
        // Cubic dipping below the floor and back: the first crossing counts.
        let c = [5000.0, -3000.0, 500.0];
        let z = certified_range_cm(&c, 1000.0);
        let k = |z: f64| c[0] + 2.0 * c[1] * z + 3.0 * c[2] * z * z;
        assert!((k(z) - 1000.0).abs() < 1e-6 && z < 2.0, "{z}");
        assert!(min_stiffness_n_per_cm(&c, z * 0.999).0 >= 1000.0);
        // A hump (c3 < 0): k = 100 − 3 z² reaches 73 at 3 cm (the root (−b − √disc)/(2a)).
        assert!((certified_range_cm(&[100.0, 0.0, -1.0], 73.0) - 3.0).abs() < 1e-12);
        // Rising first, then falling: k = 100 + 12 z − 3 z² is back at 100 at 4 cm and at 73
        // at 2 + √13 cm.
        let z = certified_range_cm(&[100.0, 6.0, -1.0], 73.0);
        assert!((z - (2.0 + 13f64.sqrt())).abs() < 1e-12, "{z}");
        // Starting on the floor: falling certifies nothing, rising (or flat) the whole cap.
        assert_eq!(certified_range_cm(&[1000.0, -500.0, 100.0], 1000.0), 0.0);
        assert_eq!(certified_range_cm(&[1000.0, 0.0, -1.0], 1000.0), 0.0);
        assert_eq!(
            certified_range_cm(&[1000.0, 500.0, 0.0], 1000.0),
            CERTIFIED_RANGE_CAP_CM
        );
        // A tangency: k = 1000 + 3 (z − 2)² touches 1000 at 2 cm and does not cross it.
        assert_eq!(
            certified_range_cm(&[1012.0, -6.0, 1.0], 1000.0),
            CERTIFIED_RANGE_CAP_CM
        );
        // A crossing beyond the cap is the cap.
        assert_eq!(
            certified_range_cm(&[6000.0, -1.0, 0.0], 1000.0),
            CERTIFIED_RANGE_CAP_CM
        );
    }

    /// The peak force of every simulated case is held against the largest static load each
    /// wheel carries in any case (the laden front, the unladen rear), not the case's own.
    #[test]
    fn peak_force_is_relative_to_the_wheels_design_load() {
        let c = resolved(
            "max_peak_force_factor = 2.5\nmin_stiffness_n_per_cm = 1000",
            [8673.0, 9246.0],
        );
        let d = Design {
            front_cm: [6000.0, 0.0, 0.0],
            rear_cm: [6000.0, 0.0, 0.0],
            front_damping_n_s_per_m: 1500.0,
            rear_damping_n_s_per_m: 1500.0,
            seat: Default::default(),
        };
        let case = |name: &str, p: f64, load: [f64; 4], peak: [f64; 4]| CaseState {
            name: name.into(),
            payload_kg: p,
            static_deflection_m: [0.01; 4],
            max_deflection_m: None,
            air_time_s: None,
            static_load_n: load,
            peak_force_n: Some(peak),
        };
        let cases = [
            case(
                "unladen",
                0.0,
                [8000.0, 8000.0, 9000.0, 9000.0],
                [16000.0, 16000.0, 27000.0, 18000.0],
            ),
            // Laden rear wheels carry 3 kN: 9 kN there is 3 × their own load but 1 × the
            // unladen load the tire is specified for.
            case(
                "laden",
                2000.0,
                [24000.0, 24000.0, 3000.0, 3000.0],
                [48000.0, 61200.0, 9000.0, 9000.0],
            ),
        ];
        let out = assess(&c, &d, &cases, None);
        let get = |n: &str| out.iter().find(|v| v.name == n).unwrap().clone();
        assert!((get("peak_force_unladen_FL").value - 16000.0 / 24000.0).abs() < 1e-12);
        assert!((get("peak_force_unladen_RL").value - 3.0).abs() < 1e-12);
        assert!(get("peak_force_unladen_RL").violated());
        assert!(!get("peak_force_unladen_RR").violated());
        assert!((get("peak_force_laden_RL").value - 1.0).abs() < 1e-12);
        assert!(get("peak_force_laden_FR").violated() && !get("peak_force_laden_FL").violated());
        assert!(!get("peak_force_laden_FL").active);
        // No peak recorded (contact statistics off): no row.
        let mut quiet = cases.clone();
        quiet.iter_mut().for_each(|s| s.peak_force_n = None);
        assert!(assess(&c, &d, &quiet, None)
            .iter()
            .all(|v| !v.name.starts_with("peak_force")));
    }

    /// The monotonicity rows hold k'(z) = 2 c2 + 6 c3 z at both ends of the range
    /// (docs/model.md): the larger end for softening (k' ≤ 0), minus the smaller for hardening.
    #[test]
    fn monotonicity_is_held_at_both_ends_of_the_range() {
        let d = Design {
            // k'(0) = −1200, k'(4) = −240: softening.
            front_cm: [6000.0, -600.0, 40.0],
            // k'(0) = −1200, k'(4) = +1200: neither.
            rear_cm: [6000.0, -600.0, 100.0],
            front_damping_n_s_per_m: 1500.0,
            rear_damping_n_s_per_m: 1500.0,
            seat: Default::default(),
        };
        let case = CaseState {
            name: "unladen".into(),
            payload_kg: 0.0,
            static_deflection_m: [0.01; 4],
            max_deflection_m: None,
            air_time_s: None,
            static_load_n: [8000.0; 4],
            peak_force_n: None,
        };
        for (rule, front, rear) in [("softening", -240.0, 1200.0), ("hardening", 1200.0, 1200.0)] {
            let c = resolved(
                &format!(
                    "min_stiffness_n_per_cm = 10\nstiffness_range_cm = 4\nmonotonicity = \"{rule}\""
                ),
                [8000.0, 8000.0],
            );
            let out = assess(&c, &d, std::slice::from_ref(&case), None);
            let get = |ax: &str| {
                let name = format!("monotonicity_{rule}_{ax}");
                out.iter().find(|v| v.name == name).unwrap().clone()
            };
            let (f, r) = (get("front"), get("rear"));
            assert!((f.value - front).abs() < 1e-9, "{rule} front {f:?}");
            assert!((r.value - rear).abs() < 1e-9, "{rule} rear {r:?}");
            assert!(r.violated());
            assert_eq!(f.violated(), rule == "hardening", "{rule} front {f:?}");
        }
    }

    #[test]
    fn margins_are_signed_and_relative() {
        let a = ConstraintValue::upper("x", 1.612, 1.6);
        assert!(a.violated() && a.active && (a.violation() - 0.0075).abs() < 1e-12);
        let b = ConstraintValue::lower("k", 1500.0, 1000.0, 1000.0);
        assert!(!b.violated() && !b.active && (b.margin - 0.5).abs() < 1e-12);
        let c = ConstraintValue::upper("z", f64::INFINITY, 5.0);
        assert!(c.violated() && c.violation() == 1.0);
        let (v, names) = total_violation(&[a, b, c]);
        assert!((v - 1.0075).abs() < 1e-12 && names == ["x", "z"]);
    }
}
