//! Feasibility-first ranking (Deb's rules) for black-box constraints (a simulated constraint has no
//! projection).
//!
//! A feasible evaluation beats an infeasible one; two feasible ones are ranked by objective; two
//! infeasible ones by total violation (the sum of their constraints' relative shortfalls). The
//! driver hands optimisers one scalar cost that respects this order:
//! * feasible: objective + [`super::PROJECTION_PENALTY`] × projection distance (< [`INFEASIBLE_COST`]
//!   for every tire design: γRMS and a_w are a few m/s², the distance at most √n);
//! * infeasible: [`INFEASIBLE_COST`] + violation (capped below [`super::FAILED_COST`]);
//! * failed simulation: [`super::FAILED_COST`].
//!
//! So every feasible cost is below every infeasible one, and infeasible costs are ordered by
//! violation: methods that compare costs (Nelder–Mead, particle swarm, CMA-ES, random) apply
//! Deb's rules without knowing about constraints.

use super::{FAILED_COST, PROJECTION_PENALTY};

/// Base of the cost of an infeasible evaluation.
pub const INFEASIBLE_COST: f64 = 1e3;

/// The cost an optimiser sees.
pub fn cost(objective: Option<f64>, violation: f64, projection_distance: f64) -> f64 {
    match objective {
        None => FAILED_COST,
        Some(_) if violation > 0.0 => {
            INFEASIBLE_COST + violation.min(0.5 * (FAILED_COST - INFEASIBLE_COST))
        }
        Some(o) => o + PROJECTION_PENALTY * projection_distance,
    }
}

/// Rank key of an evaluation (lexicographic, smaller is better): failed last, then infeasible
/// by violation, then feasible by objective.
pub fn rank(objective: Option<f64>, violation: f64) -> (u8, f64) {
    match objective {
        None => (2, 0.0),
        Some(_) if violation > 0.0 => (1, violation),
        Some(o) => (0, o),
    }
}

/// Whether evaluation `a` is strictly better than `b` by Deb's rules.
pub fn better(a: (Option<f64>, f64), b: (Option<f64>, f64)) -> bool {
    let (ra, rb) = (rank(a.0, a.1), rank(b.0, b.1));
    ra.0 < rb.0 || (ra.0 == rb.0 && ra.1 < rb.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_feasible_point_beats_every_infeasible_one() {
        for (obj, viol) in [(0.1, 1e-9), (5.0, 0.001), (100.0, 1e9)] {
            assert!(better((Some(50.0), 0.0), (Some(obj), viol)));
            assert!(cost(Some(50.0), 0.0, 2.0) < cost(Some(obj), viol, 0.0));
        }
        // A failed simulation is worse than the worst infeasible design.
        assert!(cost(Some(1.0), 1e12, 0.0) < cost(None, 0.0, 0.0));
        assert!(better((Some(1.0), 1e12), (None, 0.0)));
    }

    #[test]
    fn infeasible_points_are_ordered_by_violation_and_feasible_by_objective() {
        assert!(better((Some(9.0), 0.01), (Some(1.0), 0.02)));
        assert!(cost(Some(9.0), 0.01, 0.0) < cost(Some(1.0), 0.02, 0.0));
        assert!(better((Some(1.0), 0.0), (Some(2.0), 0.0)));
        assert!(!better((Some(2.0), 0.0), (Some(2.0), 0.0)));
        assert!(cost(Some(1.0), 0.0, 0.0) < cost(Some(2.0), 0.0, 0.0));
    }
}
