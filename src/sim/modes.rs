//! Modal view: linearise the truck at its static equilibrium on flat ground and decompose
//! [R §IV-2-1]: the critical speeds come from the interference of the front and rear impacts
//! with these modes.
//!
//! The state-space Jacobian `A = ∂f/∂y` is taken by central differences of the very right-hand
//! side that is integrated (so it agrees with the simulation by construction); its complex
//! eigenvalues give natural frequencies and damping ratios, and the eigenvectors (null vectors
//! of `A − λI` by complex SVD) name each mode by the DOF that holds most of its kinetic energy.

use nalgebra::{Complex, SMatrix};
use serde::Serialize;

use super::equilibrium::Equilibrium;
use super::integrate::OdeSystem;
use super::model::{TruckModel, N_STATE};

/// Names of the three degrees of freedom, in state order; a mode is named after the one holding
/// most of its kinetic energy.
pub const DOF_NAMES: [&str; 3] = ["heave", "pitch", "roll"];

/// One mode of the linearised truck.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// DOF holding most of the modal kinetic energy.
    pub name: String,
    /// Undamped natural frequency |λ| / 2π (Hz).
    pub natural_hz: f64,
    /// Damped frequency Im λ / 2π (Hz).
    pub damped_hz: f64,
    /// Damping ratio −Re λ / |λ|.
    pub damping_ratio: f64,
    /// Kinetic-energy fractions in heave, pitch, roll.
    pub participation: [f64; 3],
    /// Mode shape amplitude (real part, phase-aligned on the largest component), normalised:
    /// heave (m), pitch (rad), roll (rad) per unit of the largest.
    pub shape: [f64; 3],
}

/// Modal analysis at the static equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Modal {
    /// The static pose the truck is linearised at.
    pub equilibrium: Equilibrium,
    /// Modes sorted by natural frequency.
    pub modes: Vec<Mode>,
    /// Real eigenvalues (overdamped parts), 1/s.
    pub real_eigenvalues: Vec<f64>,
}

/// Linearise `model` (course ignored: flat ground) at `eq`.
pub fn jacobian(model: &TruckModel, eq: &Equilibrium) -> SMatrix<f64, N_STATE, N_STATE> {
    let mut flat = model.clone();
    flat.course.obstacles.clear();
    let y0 = eq.state();
    let scale = super::run::STATE_SCALE;
    let mut a = SMatrix::<f64, N_STATE, N_STATE>::zeros();
    for j in 0..N_STATE {
        let h = 1e-7 * scale[j];
        let mut yp = y0;
        let mut ym = y0;
        yp[j] += h;
        ym[j] -= h;
        let fp = flat.rhs(0.0, &yp);
        let fm = flat.rhs(0.0, &ym);
        for i in 0..N_STATE {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    a
}

/// The modes of `model` at `eq`: eigenvalues of the central-difference Jacobian of the very
/// right-hand side that is integrated, so they agree with the simulation by construction
/// (docs/model.md#vehicle, "Modes"); complex pairs become modes, real eigenvalues are listed
/// apart.
pub fn analyse(model: &TruckModel, eq: &Equilibrium) -> Modal {
    let a = jacobian(model, eq);
    let mass = model.mass_diag();
    let eig = a.complex_eigenvalues();
    let mut modes = vec![];
    let mut real = vec![];
    for lam in eig.iter() {
        if lam.im.abs() < 1e-9 * lam.norm().max(1.0) {
            real.push(lam.re);
            continue;
        }
        if lam.im < 0.0 {
            continue;
        }
        // Null vector of A − λI.
        let mut m = a.map(|v| Complex::new(v, 0.0));
        for i in 0..N_STATE {
            m[(i, i)] -= *lam;
        }
        let svd = m.svd(false, true);
        let vt = svd.v_t.expect("requested");
        let (imin, _) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|x, y| x.1.total_cmp(y.1))
            .expect("non-empty");
        let v: Vec<Complex<f64>> = (0..N_STATE).map(|j| vt[(imin, j)].conj()).collect();
        let energy: Vec<f64> = (0..3).map(|j| mass[j] * v[j].norm_sqr()).collect();
        let total: f64 = energy.iter().sum();
        let part = [energy[0] / total, energy[1] / total, energy[2] / total];
        let (jmax, _) = part
            .iter()
            .enumerate()
            .max_by(|x, y| x.1.total_cmp(y.1))
            .expect("three");
        let phase = v[jmax] / v[jmax].norm();
        let shape = [0, 1, 2].map(|j| (v[j] / phase).re / v[jmax].norm());
        modes.push(Mode {
            name: DOF_NAMES[jmax].to_string(),
            natural_hz: lam.norm() / (2.0 * std::f64::consts::PI),
            damped_hz: lam.im / (2.0 * std::f64::consts::PI),
            damping_ratio: -lam.re / lam.norm(),
            participation: part,
            shape,
        });
    }
    modes.sort_by(|x, y| x.natural_hz.total_cmp(&y.natural_hz));
    real.sort_by(|x, y| x.total_cmp(y));
    Modal {
        equilibrium: *eq,
        modes,
        real_eigenvalues: real,
    }
}
