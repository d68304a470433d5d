//! Projection at the design's own equilibrium loads.
//!
//! The static-deflection and capacity rows are linear in the law's coefficients for given wheel
//! loads, but the loads themselves depend on the laws (the left/right and, laden, the
//! front/rear split move with the tires' compliance, docs/model.md#vehicle). So the projection is
//! iterated: project with loads W_k, compute the projected design's own equilibrium loads W_{k+1},
//! and repeat until the loads change by less than `tol` (relative), or stop at `max_iterations`
//! with a status saying so. The map is a strong contraction in practice (the loads move by well
//! under 1 % when the laws change by tens of percent), so two to four iterations suffice.

use super::clarabel::{project, Projection};
use super::{Constraints, LoadSet};
use crate::design::DesignSpace;

/// Default tolerance on the relative change of the wheel loads between iterations.
pub const LOAD_TOLERANCE: f64 = 1e-7;
/// Default iteration cap.
pub const MAX_ITERATIONS: usize = 12;

/// Outcome of the fixed point.
#[derive(Debug, Clone, PartialEq)]
pub enum FixedPoint {
    /// The loads of the projected design reproduce the loads it was projected with.
    Converged {
        /// The projected point, in the normalised box [0, 1]ⁿ.
        x: Vec<f64>,
        /// Its distance from the candidate, in normalised units.
        distance: f64,
        /// Projections made.
        iterations: usize,
        /// The design's own equilibrium loads, which it was projected with.
        loads: LoadSet,
    },
    /// The cap was reached; `change` is the last relative change of the loads.
    NotConverged {
        /// The projected point, in the normalised box [0, 1]ⁿ.
        x: Vec<f64>,
        /// Its distance from the candidate, in normalised units.
        distance: f64,
        /// Projections made.
        iterations: usize,
        /// Largest relative change of the wheel loads in the last iteration.
        change: f64,
    },
    /// The last projected design has no static equilibrium in some load case (`reason`), or
    /// the constraints at its loads are empty: `x` is the last projected point (the driver
    /// simulates it and the own-equilibrium check reports the violation).
    Stalled {
        /// The projected point, in the normalised box [0, 1]ⁿ.
        x: Vec<f64>,
        /// Its distance from the candidate, in normalised units.
        distance: f64,
        /// Projections made.
        iterations: usize,
        /// Why: the missing equilibrium or the solver's status.
        reason: String,
    },
    /// The first projection failed: the constraint set is empty at the starting loads.
    Failed {
        /// Clarabel's solver status.
        status: String,
    },
}

/// Project `x0` onto the constraints of `c` evaluated at the projected design's own loads.
/// `own_loads(x)` returns the equilibrium loads of the (normalised) design `x`.
pub fn project_at_own_loads(
    space: &DesignSpace,
    c: &Constraints,
    x0: &[f64],
    own_loads: impl Fn(&[f64]) -> Result<LoadSet, String>,
    tol: f64,
    max_iterations: usize,
) -> FixedPoint {
    let mut cons = c.clone();
    let (mut x, mut distance) = match project(space, &cons, x0) {
        Projection::Solved { x, distance } => (x, distance),
        Projection::Failed { status } => return FixedPoint::Failed { status },
    };
    if !c.needs_own_loads() {
        return FixedPoint::Converged {
            x,
            distance,
            iterations: 1,
            loads: c.loads(),
        };
    }
    let mut change = f64::INFINITY;
    for it in 1..=max_iterations {
        let loads = match own_loads(&x) {
            Ok(l) => l,
            Err(reason) => {
                return FixedPoint::Stalled {
                    x,
                    distance,
                    iterations: it,
                    reason,
                }
            }
        };
        change = cons.loads().relative_change(&loads);
        if change <= tol {
            return FixedPoint::Converged {
                x,
                distance,
                iterations: it,
                loads,
            };
        }
        cons = cons.with_loads(&loads);
        match project(space, &cons, x0) {
            Projection::Solved {
                x: xn,
                distance: dn,
            } => {
                x = xn;
                distance = dn;
            }
            Projection::Failed { status } => {
                return FixedPoint::Stalled {
                    x,
                    distance,
                    iterations: it,
                    reason: format!("Clarabel status {status} at the design's own loads"),
                }
            }
        }
    }
    FixedPoint::NotConverged {
        x,
        distance,
        iterations: max_iterations,
        change,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::RawConstraints;
    use crate::design::RawDesign;

    fn setup() -> (DesignSpace, Constraints) {
        let space: RawDesign = toml::from_str(
            "family = \"linear\"\nc1_n_per_cm = [2000, 12000]\ndamping_n_s_per_m = 1600",
        )
        .unwrap();
        let raw: RawConstraints =
            toml::from_str("max_static_deflection_cm = 1.6\nmin_stiffness_n_per_cm = 1000")
                .unwrap();
        let loads = LoadSet {
            unladen: [8000.0, 8000.0],
            laden: vec![],
            rated: None,
        };
        let c = raw.resolve(&loads, &[], [1.0, 1.0], None).unwrap();
        (space.resolve().unwrap(), c)
    }

    /// Loads that grow with the stiffness (as a stiffer axle takes more of the load): W =
    /// 8000 + 0.1 c1 N. The fixed point is c1 = W/1.6 ⇒ c1 = 8000 / (1.6 − 0.1) N/cm.
    fn stiffening_loads(space: &DesignSpace) -> impl Fn(&[f64]) -> Result<LoadSet, String> + '_ {
        move |x: &[f64]| {
            let c1 = space.decode(x).front_cm[0];
            let w = 8000.0 + 0.1 * c1;
            Ok(LoadSet {
                unladen: [w, w],
                laden: vec![],
                rated: None,
            })
        }
    }

    #[test]
    fn the_fixed_point_certifies_at_the_designs_own_loads() {
        let (space, c) = setup();
        // A soft candidate: the projection must stiffen it to carry its own load at 1.6 cm.
        let r = project_at_own_loads(&space, &c, &[0.0], stiffening_loads(&space), 1e-9, 50);
        let FixedPoint::Converged {
            x,
            iterations,
            loads,
            ..
        } = r
        else {
            panic!("{r:?}")
        };
        let c1 = space.decode(&x).front_cm[0];
        let exact = 8000.0 / 1.5;
        assert!((c1 - exact).abs() < 1e-3 * exact, "{c1} vs {exact}");
        assert!(iterations > 1, "the loads moved, so it iterated");
        // At its own load the design deflects exactly the limit.
        let defl = loads.unladen[0] / c1;
        assert!((defl - 1.6).abs() < 1e-5, "{defl}");
        // The one-shot projection at the reference loads would not hold at its own loads.
        let Projection::Solved { x: x1, .. } = project(&space, &c, &[0.0]) else {
            panic!()
        };
        let c1_once = space.decode(&x1).front_cm[0];
        assert!((8000.0 + 0.1 * c1_once) / c1_once > 1.6 * 1.01);
    }

    #[test]
    fn the_cap_and_missing_loads_give_a_status() {
        let (space, c) = setup();
        let r = project_at_own_loads(&space, &c, &[0.0], stiffening_loads(&space), 1e-12, 1);
        assert!(
            matches!(r, FixedPoint::NotConverged { iterations: 1, change, .. } if change > 1e-3),
            "{r:?}"
        );
        let r = project_at_own_loads(
            &space,
            &c,
            &[0.0],
            |_| Err("no equilibrium".into()),
            1e-9,
            5,
        );
        assert!(
            matches!(&r, FixedPoint::Stalled { reason, .. } if reason == "no equilibrium"),
            "{r:?}"
        );
        // Loads that the box cannot carry at 1.6 cm: the projection at them is empty.
        let r = project_at_own_loads(
            &space,
            &c,
            &[0.5],
            |_| {
                Ok(LoadSet {
                    unladen: [1e6, 1e6],
                    laden: vec![],
                    rated: None,
                })
            },
            1e-9,
            5,
        );
        // The last projected point is kept: the driver simulates it and reports the violation.
        assert!(
            matches!(&r, FixedPoint::Stalled { reason, x, .. } if reason.contains("Clarabel") && x.len() == 1),
            "{r:?}"
        );
    }
}
