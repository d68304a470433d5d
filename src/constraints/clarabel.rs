//! Projection onto the feasible set and infeasibility reports, with Clarabel (the only module
//! that imports it). Second-order cones only: no BLAS is needed.
//!
//! The projection of a candidate `x0` is the QP `min ½‖x − x0‖²` over the normalised box and the
//! constraints of [`super`]; the sum-of-squares certificates add four auxiliary variables
//! `(a, b, c, σ)` per stiffness floor and axle, with `q0 = a`, `q1 = 2b + Zσ`, `q2 = c − σ`,
//! `σ ≥ 0` and `(a + c, 2b, a − c)` in the second-order cone (i.e. `[[a, b], [b, c]] ⪰ 0`).

use ::clarabel::algebra::CscMatrix;
use ::clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::{Constraints, Monotonicity};
use crate::design::{DesignSpace, Split};

/// Outcome of a projection. Infeasible is a status, not an error.
#[derive(Debug, Clone, PartialEq)]
pub enum Projection {
    /// The nearest feasible point and its distance from the candidate (normalised metric).
    Solved {
        /// The projected point, in the normalised box [0, 1]ⁿ of the design space.
        x: Vec<f64>,
        /// Euclidean distance ‖x − x0‖ from the candidate, in normalised units.
        distance: f64,
    },
    /// The constraint set is empty (or the solver failed): Clarabel's status.
    Failed {
        /// Clarabel's solver status, as it prints it (`PrimalInfeasible`...).
        status: String,
    },
}

/// Constraint groups, for naming the culprits of an infeasible specification.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// The static deflection limit of the design wheel load, `max_static_deflection_cm`.
    StaticMax,
    /// The lower static deflection limit, `min_static_deflection_cm`.
    StaticMin,
    /// The stiffness floor k_min on the working range (sum-of-squares rows).
    StiffnessFloor,
    /// The stability floor on [0, δ_max] (sum-of-squares rows).
    StabilityFloor,
    /// The softening or hardening condition on k'(z).
    Monotonicity,
    /// The laden static deflection limit, one row per laden case and axle.
    LadenStatic,
    /// The load-capacity rows (capacity load reached, stiffness floor up to the capacity
    /// deflection).
    Capacity,
}

impl Group {
    /// Every group, in the order infeasibility reports list them.
    pub const ALL: [Group; 7] = [
        Group::StaticMax,
        Group::StaticMin,
        Group::StiffnessFloor,
        Group::StabilityFloor,
        Group::Monotonicity,
        Group::LadenStatic,
        Group::Capacity,
    ];

    fn describe(self, c: &Constraints) -> String {
        match self {
            Group::StaticMax => format!(
                "max_static_deflection_cm = {:?}",
                c.max_static_deflection_cm.unwrap_or_default()
            ),
            Group::StaticMin => format!(
                "min_static_deflection_cm = {:?}",
                c.min_static_deflection_cm.unwrap_or_default()
            ),
            Group::StiffnessFloor => format!(
                "min_stiffness_n_per_cm = {} on [0, {} cm]",
                c.min_stiffness_n_per_cm, c.stiffness_range_cm
            ),
            Group::StabilityFloor => format!(
                "stability_stiffness_n_per_cm = {}",
                c.stability_stiffness_n_per_cm.unwrap_or_default()
            ),
            Group::Monotonicity => format!("monotonicity = {:?}", c.monotonicity),
            Group::LadenStatic => format!(
                "laden_max_static_deflection_cm = {:?}",
                c.laden_max_static_deflection_cm.unwrap_or_default()
            ),
            Group::Capacity => match &c.capacity {
                Some(cap) => format!(
                    "capacity_factor = {} within capacity_deflection_cm = {}",
                    cap.factor, cap.deflection_cm
                ),
                None => "capacity".into(),
            },
        }
    }
}

/// Rows of `A v + s = b` by cone.
struct Rows {
    n: usize,
    eq: Vec<(Vec<f64>, f64)>,
    ineq: Vec<(Vec<f64>, f64)>,
    soc: Vec<[(Vec<f64>, f64); 3]>,
}

impl Rows {
    fn row(&self) -> Vec<f64> {
        vec![0.0; self.n]
    }
}

fn build(space: &DesignSpace, c: &Constraints, x0: &[f64], skip: Option<Group>) -> (Rows, usize) {
    let nx = space.dim();
    let family_deg = space.family.degree();
    // Floors: (k, range) per axle.
    let mut floors = vec![(
        c.min_stiffness_n_per_cm,
        c.stiffness_range_cm,
        Group::StiffnessFloor,
    )];
    if let (Some(ks), Some(dm)) = (c.stability_stiffness_n_per_cm, c.max_static_deflection_cm) {
        floors.push((ks, dm, Group::StabilityFloor));
    }
    if let Some(cap) = &c.capacity {
        // Monotone up to the capacity load: k ≥ k_min on [0, capacity deflection]: a tire must
        // not soften before it carries its rated load.
        floors.push((c.min_stiffness_n_per_cm, cap.deflection_cm, Group::Capacity));
    }
    let floors: Vec<_> = floors.into_iter().filter(|f| Some(f.2) != skip).collect();
    let naux = 4 * floors.len() * 2;
    let n = nx + naux;
    let mut r = Rows {
        n,
        eq: vec![],
        ineq: vec![],
        soc: vec![],
    };
    // Box.
    for i in 0..nx {
        let mut a = r.row();
        a[i] = -1.0;
        r.ineq.push((a, 0.0));
        let mut a = r.row();
        a[i] = 1.0;
        r.ineq.push((a, 1.0));
    }
    // In ratio mode the rear maps use the candidate's (clamped) ratio, held fixed.
    let ratio = {
        let xc: Vec<f64> = x0.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        space.ratio_of(&xc)
    };
    if space.split == Split::Ratio {
        if let Some(crate::design::Source::Var(i)) = space.ratio {
            let mut a = r.row();
            a[i] = 1.0;
            r.eq.push((a, x0[i].clamp(0.0, 1.0)));
        }
    }
    let axles: &[usize] = &[0, 1];
    let mut aux = nx;
    for &ax in axles {
        let rear = ax == 1;
        let maps: Vec<(f64, Vec<f64>)> = (0..3)
            .map(|j| space.coefficient_map(rear, j, ratio))
            .collect();
        // Static rows in units of the design load W (so of order one): F(δ)/W.
        let w_n = c.wheel_load_n[ax] / c.flat_factor[ax];
        let w = 1.0;
        // F(δ) = Σ c_j δ^(j+1): constant and gradient.
        let force_at = |d: f64| {
            let mut k = 0.0;
            let mut g = vec![0.0; n];
            for (j, (c0, gj)) in maps.iter().enumerate() {
                let p = d.powi(j as i32 + 1) / w_n;
                k += c0 * p;
                for i in 0..nx {
                    g[i] += gj[i] * p;
                }
            }
            (k, g)
        };
        let same_deflection = matches!((c.min_static_deflection_cm, c.max_static_deflection_cm), (Some(a), Some(b)) if a == b);
        if let Some(dm) = c.max_static_deflection_cm {
            if skip != Some(Group::StaticMax) {
                let (k, g) = force_at(dm);
                if same_deflection && skip != Some(Group::StaticMin) {
                    // F(δ) = W: an equality.
                    r.eq.push((g, w - k));
                } else {
                    // F(δ_max) ≥ W  ⇔  −g·x ≤ k − W
                    r.ineq.push((g.iter().map(|v| -v).collect(), k - w));
                }
            }
        }
        if let Some(dm) = c.min_static_deflection_cm {
            if skip != Some(Group::StaticMin)
                && !(same_deflection && skip != Some(Group::StaticMax))
            {
                // F(δ_min) ≤ W
                let (k, g) = force_at(dm);
                r.ineq.push((g, w - k));
            }
        }
        // Laden cases and the capacity load: P_b(1) F(δ) ≥ W_case, rows scaled by W_case.
        let mut lower_force_rows: Vec<(f64, f64, Group)> = vec![];
        if let Some(dm) = c.laden_max_static_deflection_cm {
            for case in &c.laden {
                lower_force_rows.push((dm, case.wheel_load_n[ax], Group::LadenStatic));
            }
        }
        if let Some(cap) = &c.capacity {
            lower_force_rows.push((
                cap.deflection_cm,
                cap.factor * cap.wheel_load_n[ax],
                Group::Capacity,
            ));
        }
        for (dm, load_n, group) in lower_force_rows {
            if skip == Some(group) {
                continue;
            }
            // Relative to this row's own load: F(δ)·(W_n/W) with force_at scaled by 1/W_n.
            let (k, g) = force_at(dm);
            let s = w_n * c.tire_flat_factor[ax] / load_n;
            r.ineq
                .push((g.iter().map(|v| -v * s).collect(), k * s - 1.0));
        }
        if skip != Some(Group::Monotonicity)
            && c.monotonicity != Monotonicity::Any
            && family_deg >= 2
        {
            // k'(z) = 2 c2 + 6 c3 z at z = 0 and z = range.
            for z in [0.0, c.stiffness_range_cm] {
                let mut g = r.row();
                let mut k = 0.0;
                for (j, f) in [(1usize, 2e-3), (2usize, 6e-3 * z)] {
                    k += f * maps[j].0;
                    for i in 0..nx {
                        g[i] += f * maps[j].1[i];
                    }
                }
                match c.monotonicity {
                    // k' ≤ 0  ⇔  g·x ≤ −k
                    Monotonicity::Softening => r.ineq.push((g, -k)),
                    Monotonicity::Hardening => r.ineq.push((g.iter().map(|v| -v).collect(), k)),
                    Monotonicity::Any => unreachable!(),
                }
            }
        }
        for &(kf, z, _) in &floors {
            let (ia, ib, ic, is) = (aux, aux + 1, aux + 2, aux + 3);
            aux += 4;
            // q(z) = (c1 − kf) + 2 c2 z + 3 c3 z², scaled by 1/kf so that the rows and the
            // certificate variables are of order one.
            let ks = 1.0 / kf;
            let q = |j: usize, f: f64| -> (f64, Vec<f64>) {
                let mut g = vec![0.0; n];
                for i in 0..nx {
                    g[i] = ks * f * maps[j].1[i];
                }
                (ks * f * maps[j].0, g)
            };
            // q0 − a = 0  ⇔  g0·x − a = kf − c0
            let (k0, mut g0) = q(0, 1.0);
            g0[ia] = -1.0;
            r.eq.push((g0, 1.0 - k0));
            // q1 − 2b − Zσ = 0
            let (k1, mut g1) = q(1, 2.0);
            g1[ib] = -2.0;
            g1[is] = -z;
            r.eq.push((g1, -k1));
            // q2 − c + σ = 0
            let (k2, mut g2) = q(2, 3.0);
            g2[ic] = -1.0;
            g2[is] = 1.0;
            r.eq.push((g2, -k2));
            // σ ≥ 0
            let mut gs = r.row();
            gs[is] = -1.0;
            r.ineq.push((gs, 0.0));
            // (a + c, 2b, a − c) ∈ SOC: s = b − A v with A = −(…)
            let mut s0 = r.row();
            s0[ia] = -1.0;
            s0[ic] = -1.0;
            let mut s1 = r.row();
            s1[ib] = -2.0;
            let mut s2 = r.row();
            s2[ia] = -1.0;
            s2[ic] = 1.0;
            r.soc.push([(s0, 0.0), (s1, 0.0), (s2, 0.0)]);
        }
    }
    // Identical rows (the same law front and rear under the same load) would make the equality
    // system rank-deficient: keep one of each.
    let dedupe = |rows: &mut Vec<(Vec<f64>, f64)>| {
        let mut kept: Vec<(Vec<f64>, f64)> = Vec::with_capacity(rows.len());
        for row in rows.drain(..) {
            if !kept.iter().any(|k| k == &row) {
                kept.push(row);
            }
        }
        *rows = kept;
    };
    dedupe(&mut r.eq);
    dedupe(&mut r.ineq);
    (r, nx)
}

fn csc(rows: &[&Vec<f64>], ncol: usize) -> CscMatrix<f64> {
    let mut colptr = vec![0usize];
    let mut rowval = vec![];
    let mut nzval = vec![];
    for j in 0..ncol {
        for (i, r) in rows.iter().enumerate() {
            if r[j] != 0.0 {
                rowval.push(i);
                nzval.push(r[j]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows.len(), ncol, colptr, rowval, nzval)
}

fn solve(space: &DesignSpace, c: &Constraints, x0: &[f64], skip: Option<Group>) -> Projection {
    let (rows, nx) = build(space, c, x0, skip);
    let n = rows.n;

    let mut colptr = vec![0usize];
    let mut rowval = vec![];
    let mut nzval = vec![];
    for j in 0..n {
        rowval.push(j);
        nzval.push(1.0);
        colptr.push(rowval.len());
        if j + 1 == nx {
            break;
        }
    }
    // P: identity on x, zero on the auxiliaries (any regulariser there would pull the
    // certificate variables, and through them the design, towards zero).
    while colptr.len() < n + 1 {
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(n, n, colptr, rowval, nzval);
    let mut q = vec![0.0; n];
    for i in 0..nx {
        q[i] = -x0[i];
    }
    let mut arows: Vec<&Vec<f64>> = vec![];
    let mut b = vec![];
    for (a, v) in &rows.eq {
        arows.push(a);
        b.push(*v);
    }
    for (a, v) in &rows.ineq {
        arows.push(a);
        b.push(*v);
    }
    for blk in &rows.soc {
        for (a, v) in blk {
            arows.push(a);
            b.push(*v);
        }
    }
    let a = csc(&arows, n);
    let mut cones = vec![];
    if !rows.eq.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(rows.eq.len()));
    }
    cones.push(SupportedConeT::NonnegativeConeT(rows.ineq.len()));
    for _ in &rows.soc {
        cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .max_iter(200)
        .build()
        .expect("valid Clarabel settings");
    let mut solver = match DefaultSolver::new(&p, &q, &a, &b, &cones, settings) {
        Ok(s) => s,
        Err(e) => {
            return Projection::Failed {
                status: format!("setup error: {e}"),
            }
        }
    };
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x: Vec<f64> = solver.solution.x[..nx]
                .iter()
                .map(|v| v.clamp(0.0, 1.0))
                .collect();
            let distance = x
                .iter()
                .zip(x0)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            Projection::Solved { x, distance }
        }
        s => Projection::Failed {
            status: format!("{s:?}"),
        },
    }
}

/// The nearest feasible point to `x0` (normalised metric).
pub fn project(space: &DesignSpace, c: &Constraints, x0: &[f64]) -> Projection {
    solve(space, c, x0, None)
}

/// Check that the constraint set is non-empty before any simulation. On failure: Clarabel's
/// status and the constraint groups whose removal makes the set feasible.
pub fn check_feasible(space: &DesignSpace, c: &Constraints) -> Result<(), (String, Vec<String>)> {
    let centre = vec![0.5; space.dim()];
    match solve(space, c, &centre, None) {
        Projection::Solved { .. } => Ok(()),
        Projection::Failed { status } => {
            let culprits = Group::ALL
                .iter()
                .filter(|g| {
                    matches!(
                        solve(space, c, &centre, Some(**g)),
                        Projection::Solved { .. }
                    )
                })
                .map(|g| g.describe(c))
                .collect();
            Err((status, culprits))
        }
    }
}
