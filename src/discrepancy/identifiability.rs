//! Identifiability of the named model: the Fisher information F = JᵀJ of the
//! residuals in the normalised parameter box (J at the fit on every speed), its condition
//! number, and the parameter pairs whose estimates are correlated beyond 0.95 (from F⁻¹):
//! those the data cannot separate. A confounded pair across two effects means the data cannot
//! say which of the two is present; the verdict then names both together.

use nalgebra::DMatrix;
use serde::Serialize;

use super::calibrate::fitted_params;

/// Correlation beyond which two parameters are reported as confounded.
pub const CONFOUNDED: f64 = 0.95;

#[derive(Debug, Clone, Serialize)]
pub struct Confounded {
    /// `effect.parameter`.
    pub a: String,
    pub b: String,
    pub correlation: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Identifiability {
    /// Largest over smallest eigenvalue of the Fisher information (infinite: singular).
    pub condition_number: f64,
    pub confounded: Vec<Confounded>,
    /// Pairs of distinct effects with a confounded parameter pair.
    pub confounded_effects: Vec<(String, String)>,
}

pub(crate) fn check(names: &[&'static str], flexible: bool, j: &DMatrix<f64>) -> Identifiability {
    let f = j.transpose() * j;
    let eig = f.clone().symmetric_eigen().eigenvalues;
    let (lo, hi) = eig
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let condition_number = if lo > hi * 1e-15 && lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    };
    let labels: Vec<(String, String)> = names
        .iter()
        .flat_map(|n| {
            fitted_params(n, flexible)
                .iter()
                .map(move |p| (n.to_string(), format!("{n}.{}", p.name)))
        })
        .collect();
    let mut confounded = vec![];
    let mut confounded_effects: Vec<(String, String)> = vec![];
    if let Ok(c) = f.pseudo_inverse(1e-12) {
        for a in 0..labels.len() {
            for b in a + 1..labels.len() {
                let d = (c[(a, a)] * c[(b, b)]).sqrt();
                // A parameter the data do not inform at all (zero column): confounded with
                // every other, reported as correlation 1.
                let rho = if d > 0.0 { c[(a, b)] / d } else { 1.0 };
                if rho.abs() > CONFOUNDED {
                    confounded.push(Confounded {
                        a: labels[a].1.clone(),
                        b: labels[b].1.clone(),
                        correlation: rho,
                    });
                    let pair = (labels[a].0.clone(), labels[b].0.clone());
                    if pair.0 != pair.1 && !confounded_effects.contains(&pair) {
                        confounded_effects.push(pair);
                    }
                }
            }
        }
    }
    Identifiability {
        condition_number,
        confounded,
        confounded_effects,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinear_columns_are_confounded() {
        // Two effects whose parameters move the residuals the same way, and one independent.
        let j = DMatrix::from_row_slice(
            4,
            3,
            &[1.0, 2.0, 0.0, 2.0, 4.01, 1.0, 3.0, 6.0, 0.0, 1.0, 2.0, -1.0],
        );
        let id = check(&["obstacle-height", "stiffness-error"], false, &j);
        assert!(id.condition_number > 1e3, "{}", id.condition_number);
        assert!(id
            .confounded
            .iter()
            .any(|c| c.a == "obstacle-height.height_m" && c.b == "stiffness-error.front_factor"));
        assert_eq!(
            id.confounded_effects,
            [("obstacle-height".to_string(), "stiffness-error".to_string())]
        );
    }
}
