//! Static equilibrium on flat ground, solved directly by Newton's method
//! (docs/model.md#vehicle: exact, where the report's source lets the truck settle for 2 s).
//!
//! The static problem is statically indeterminate (four tires, three DOF): the wheel loads
//! depend on the tire laws. Unknowns `q = [Z, θ, φ]`; on flat ground each tire carries
//! `P_b(1) F(δ_i)` with `δ_i = −(Z + a_i θ + b_i φ)`.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use super::model::{State, TruckModel};
use crate::error::SimError;

/// The static pose and what it implies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Equilibrium {
    /// Heave of the CoG from the undeflected level pose (m, up positive).
    pub heave_m: f64,
    /// Pitch (rad, nose up positive).
    pub pitch_rad: f64,
    /// Roll (rad, left side up positive).
    pub roll_rad: f64,
    /// Static wheel loads FL, FR, RL, RR (N).
    pub wheel_loads_n: [f64; 4],
    /// Static ground deflections FL, FR, RL, RR (m).
    pub deflections_m: [f64; 4],
    /// Tangent stiffness of each tire at its static point, P_b(1) F'(δ) (N/m).
    pub stiffness_n_per_m: [f64; 4],
    /// Newton iterations the solver took to reach the residual of 1e-11 m g.
    pub newton_iterations: usize,
}

impl Equilibrium {
    /// The state at rest in this pose.
    pub fn state(&self) -> State {
        [self.heave_m, self.pitch_rad, self.roll_rad, 0.0, 0.0, 0.0]
    }
}

/// Solve the static problem for `model` (its course is ignored: flat ground).
pub fn solve(model: &TruckModel) -> Result<Equilibrium, SimError> {
    let weight = model.vehicle.weight_n();
    let st = &model.stations;
    let s = |i: usize| Vector3::new(1.0, st[i].a_m, st[i].b_m);
    let pb1: [f64; 4] = [0, 1, 2, 3].map(|i| st[i].tire.lower.eval(1.0));

    // Residual r(q) = [ΣF − W, Σ a F, Σ b F] and its Jacobian.
    let (ld, la, lb) = model.static_load.unwrap_or((0.0, 0.0, 0.0));
    let load = Vector3::new(weight + ld, la * ld, lb * ld);
    let eval = |q: &Vector3<f64>| {
        let mut r = -load;
        let mut j = Matrix3::zeros();
        let mut f = [0.0; 4];
        let mut k = [0.0; 4];
        let mut d = [0.0; 4];
        for i in 0..4 {
            let si = s(i);
            let delta = -si.dot(q);
            d[i] = delta;
            if delta > 0.0 {
                f[i] = pb1[i] * st[i].tire.law.force_n(delta);
                k[i] = pb1[i] * st[i].tire.law.stiffness_n_per_m(delta);
            }
            r += si * f[i];
            j -= si * si.transpose() * k[i];
        }
        (r, j, f, k, d)
    };

    // Linear start: K q = −[W, 0, 0] with the initial slopes.
    let mut k0 = Matrix3::zeros();
    for i in 0..4 {
        k0 += s(i) * s(i).transpose() * (pb1[i] * st[i].tire.law.c1_n_per_m);
    }
    let mut q = k0
        .lu()
        .solve(&(-load))
        .ok_or_else(|| SimError::NoEquilibrium {
            reason: "singular wheel layout (tracks or wheelbase of zero?)".into(),
        })?;

    let tol = 1e-11 * weight;
    let mut iterations = 0;
    let (mut r, mut j, _, _, _) = eval(&q);
    while r.norm() > tol {
        iterations += 1;
        if iterations > 100 {
            return Err(no_root(model, weight));
        }
        let Some(dq) = j.lu().solve(&(-r)) else {
            return Err(no_root(model, weight));
        };
        // Backtracking on |r|.
        let mut lambda = 1.0;
        let r0 = r.norm();
        loop {
            let qn = q + dq * lambda;
            let (rn, jn, _, _, _) = eval(&qn);
            if rn.norm() < (1.0 - 1e-4 * lambda) * r0 || lambda < 1e-6 {
                q = qn;
                r = rn;
                j = jn;
                break;
            }
            lambda *= 0.5;
        }
        if lambda < 1e-6 && r.norm() > tol {
            return Err(no_root(model, weight));
        }
    }
    let (_, _, f, k, d) = eval(&q);
    for i in 0..4 {
        let name = st[i].wheel.label();
        if d[i] <= 0.0 || f[i] <= 0.0 {
            return Err(SimError::NoEquilibrium {
                reason: format!(
                    "wheel {name} carries no load at the static pose (the truck would tip)"
                ),
            });
        }
        if d[i] >= st[i].tire.radius_m {
            return Err(SimError::NoEquilibrium {
                reason: format!(
                    "wheel {name}: static deflection {:.1} cm reaches the radius (tire bottoms out)",
                    d[i] * 100.0
                ),
            });
        }
        if k[i] <= 0.0 {
            return Err(SimError::NoEquilibrium {
                reason: format!(
                    "wheel {name}: stiffness {:.0} N/cm <= 0 at the static deflection {:.2} cm (unstable static point)",
                    k[i] * 1e-2,
                    d[i] * 100.0
                ),
            });
        }
    }
    Ok(Equilibrium {
        heave_m: q[0],
        pitch_rad: q[1],
        roll_rad: q[2],
        wheel_loads_n: f,
        deflections_m: d,
        stiffness_n_per_m: k,
        newton_iterations: iterations,
    })
}

/// Diagnose a failed solve: which axle's law cannot carry its share.
fn no_root(model: &TruckModel, weight: f64) -> SimError {
    let mut parts = vec![];
    for (axle, idx) in [("front", 0usize), ("rear", 2usize)] {
        let t = &model.stations[idx].tire;
        let pb1 = t.lower.eval(1.0);
        let n = 2000;
        let (mut fmax, mut zmax) = (f64::MIN, 0.0);
        for i in 1..=n {
            let z = t.radius_m * i as f64 / n as f64;
            let f = pb1 * t.law.force_n(z);
            if f > fmax {
                fmax = f;
                zmax = z;
            }
        }
        parts.push(format!(
            "{axle} law peaks at {:.0} N (z = {:.1} cm) before the tire bottoms out at {:.0} cm",
            fmax,
            zmax * 100.0,
            t.radius_m * 100.0
        ));
    }
    SimError::NoEquilibrium {
        reason: format!(
            "Newton found no pose carrying the weight {:.0} N on four loaded tires; {}",
            weight,
            parts.join("; ")
        ),
    }
}
