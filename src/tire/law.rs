//! Load/deflection law of a tire on a flat plane [R §II-2]: `F(z) = c1 z + c2 z² + c3 z³`.
//!
//! The report writes the coefficients for z in cm and F in N; internally everything is SI
//! (z in m): c1 in N/m, c2 in N/m², c3 in N/m³ (docs/model.md#tire-data: multiply the cm
//! coefficients by 1e2, 1e4, 1e6).

use serde::{Deserialize, Serialize};

use crate::error::InputError;
use crate::limits::{LAW_C1_N_PER_CM, LAW_C2_N_PER_CM2, LAW_C3_N_PER_CM3};

/// A cubic load/deflection law with SI coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadLaw {
    /// Linear coefficient, N/m.
    pub c1_n_per_m: f64,
    /// Quadratic coefficient, N/m².
    pub c2_n_per_m2: f64,
    /// Cubic coefficient, N/m³.
    pub c3_n_per_m3: f64,
}

impl LoadLaw {
    /// Law from the report's cm coefficients (N/cm, N/cm², N/cm³).
    pub const fn from_cm(c1: f64, c2: f64, c3: f64) -> Self {
        LoadLaw {
            c1_n_per_m: c1 * 1e2,
            c2_n_per_m2: c2 * 1e4,
            c3_n_per_m3: c3 * 1e6,
        }
    }

    /// Linear law F = k z with k in N/cm (the report's unit).
    pub const fn linear_n_per_cm(k: f64) -> Self {
        Self::from_cm(k, 0.0, 0.0)
    }

    /// Coefficients in the report's cm units `[c1 N/cm, c2 N/cm², c3 N/cm³]`.
    pub fn cm_coefficients(&self) -> [f64; 3] {
        [
            self.c1_n_per_m * 1e-2,
            self.c2_n_per_m2 * 1e-4,
            self.c3_n_per_m3 * 1e-6,
        ]
    }

    /// Force (N) at deflection `deflection_m` (m). Not clipped: the caller decides contact.
    #[inline(always)]
    pub fn force_n(&self, deflection_m: f64) -> f64 {
        let z = deflection_m;
        z * (self.c1_n_per_m + z * (self.c2_n_per_m2 + z * self.c3_n_per_m3))
    }

    /// Tangent stiffness dF/dz (N/m) at `deflection_m`.
    #[inline(always)]
    pub fn stiffness_n_per_m(&self, deflection_m: f64) -> f64 {
        let z = deflection_m;
        self.c1_n_per_m + z * (2.0 * self.c2_n_per_m2 + 3.0 * z * self.c3_n_per_m3)
    }

    /// Scale the whole law by a factor (all coefficients).
    pub fn scaled(&self, factor: f64) -> Self {
        LoadLaw {
            c1_n_per_m: self.c1_n_per_m * factor,
            c2_n_per_m2: self.c2_n_per_m2 * factor,
            c3_n_per_m3: self.c3_n_per_m3 * factor,
        }
    }

    /// Deflection (m) at which the law carries `load_n`, searched on `[0, max_deflection_m]`
    /// for the first crossing. `None` when the law never reaches the load there.
    pub fn deflection_at_load_m(&self, load_n: f64, max_deflection_m: f64) -> Option<f64> {
        // March until the first bracket, then bisect: the law may be non-monotone.
        let n = 400;
        let mut lo = 0.0;
        for i in 1..=n {
            let z = max_deflection_m * i as f64 / n as f64;
            if self.force_n(z) >= load_n {
                let mut hi = z;
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if self.force_n(mid) >= load_n {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            lo = z;
        }
        None
    }

    /// The smallest deflection (m) in `[0, up_to_m]` where the tangent stiffness
    /// `k(z) = c1 + 2 c2 z + 3 c3 z²` is zero or below (the law stops carrying more load: in
    /// rubber, a buckling structure), or `None`. Exact: the first root of the quadratic.
    pub fn first_nonpositive_stiffness_m(&self, up_to_m: f64) -> Option<f64> {
        let (c1, c2, c3) = (self.c1_n_per_m, self.c2_n_per_m2, self.c3_n_per_m3);
        if c1 <= 0.0 {
            return Some(0.0);
        }
        // k(0) = c1 > 0: the first zero of k is its smallest positive root.
        let root = if c3 == 0.0 {
            (c2 < 0.0).then(|| -c1 / (2.0 * c2))
        } else {
            let disc = 4.0 * c2 * c2 - 12.0 * c3 * c1;
            if disc < 0.0 {
                None
            } else {
                let sq = disc.sqrt();
                // The roots of A z² + B z + C (A = 3 c3, B = 2 c2, C = c1) without cancellation:
                // q = −(B + sign(B) √disc) / 2, roots q / A and C / q.
                let sign = if c2 >= 0.0 { 1.0 } else { -1.0 };
                let q = -0.5 * (2.0 * c2 + sign * sq);
                let r1 = q / (3.0 * c3);
                let r2 = if q != 0.0 { c1 / q } else { f64::NAN };
                [r1, r2]
                    .into_iter()
                    .filter(|r| r.is_finite() && *r > 0.0)
                    .reduce(f64::min)
            }
        };
        root.filter(|&z| z <= up_to_m)
    }

    /// Validate: each coefficient inside its range in [`crate::limits`] (report units:
    /// [`LAW_C1_N_PER_CM`], [`LAW_C2_N_PER_CM2`], [`LAW_C3_N_PER_CM3`]); an unusual initial
    /// stiffness is warned about.
    pub fn validate(&self) -> Result<(), InputError> {
        let [c1, c2, c3] = self.cm_coefficients();
        LAW_C1_N_PER_CM.check_warn("c1_n_per_cm", c1)?;
        LAW_C2_N_PER_CM2.check("c2_n_per_cm2", c2)?;
        LAW_C3_N_PER_CM3.check("c3_n_per_cm3", c3)?;
        Ok(())
    }

    /// [`LoadLaw::validate`] with the errors named by the SI keys (`c1_n_per_m`...) and their
    /// ranges converted to SI.
    pub fn validate_si(&self) -> Result<(), InputError> {
        LAW_C1_N_PER_CM
            .scaled(1e2, "N/m")
            .check_warn("c1_n_per_m", self.c1_n_per_m)?;
        LAW_C2_N_PER_CM2
            .scaled(1e4, "N/m²")
            .check("c2_n_per_m2", self.c2_n_per_m2)?;
        LAW_C3_N_PER_CM3
            .scaled(1e6, "N/m³")
            .check("c3_n_per_m3", self.c3_n_per_m3)?;
        Ok(())
    }
}

/// The serde form of a law: coefficients with their units in the key names. Exactly one unit
/// system per law: the report's cm form (`c1_n_per_cm`, `c2_n_per_cm2`, `c3_n_per_cm3`) or SI
/// (`c1_n_per_m`, `c2_n_per_m2`, `c3_n_per_m3`). Missing higher-order terms are zero.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoadLawSpec {
    /// Linear term c1 of F(z) = c1 z + c2 z² + c3 z³ with z in cm, F in N (N/cm; report §II-2).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c1_n_per_cm: Option<f64>,
    /// Quadratic term c2, z in cm (N/cm²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c2_n_per_cm2: Option<f64>,
    /// Cubic term c3, z in cm (N/cm³).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c3_n_per_cm3: Option<f64>,
    /// Linear term c1 with z in m (N/m): the SI form of the same law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c1_n_per_m: Option<f64>,
    /// Quadratic term c2, z in m (N/m²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c2_n_per_m2: Option<f64>,
    /// Cubic term c3, z in m (N/m³).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c3_n_per_m3: Option<f64>,
}

impl LoadLawSpec {
    /// The cm form of a law (what `tire show` prints: the report's units).
    pub fn from_law_cm(law: &LoadLaw) -> Self {
        let [c1, c2, c3] = law.cm_coefficients();
        LoadLawSpec {
            c1_n_per_cm: Some(c1),
            c2_n_per_cm2: Some(c2),
            c3_n_per_cm3: Some(c3),
            ..Default::default()
        }
    }

    /// Resolve to a validated SI law.
    pub fn resolve(&self) -> Result<LoadLaw, InputError> {
        let cm = self.c1_n_per_cm.is_some()
            || self.c2_n_per_cm2.is_some()
            || self.c3_n_per_cm3.is_some();
        let si =
            self.c1_n_per_m.is_some() || self.c2_n_per_m2.is_some() || self.c3_n_per_m3.is_some();
        let law = match (cm, si) {
            (true, true) => {
                return Err(InputError::new(
                    "",
                    "",
                    "mixes cm keys (c1_n_per_cm...) and SI keys (c1_n_per_m...): use one unit system",
                ))
            }
            (false, false) => {
                return Err(InputError::new(
                    "c1_n_per_cm",
                    "",
                    "missing: give c1_n_per_cm (and optionally c2_n_per_cm2, c3_n_per_cm3) or the SI keys c1_n_per_m...",
                ))
            }
            (true, false) => {
                let c1 = self.c1_n_per_cm.ok_or_else(|| {
                    InputError::new("c1_n_per_cm", "", "missing: the linear coefficient is required")
                })?;
                LoadLaw::from_cm(c1, self.c2_n_per_cm2.unwrap_or(0.0), self.c3_n_per_cm3.unwrap_or(0.0))
            }
            (false, true) => {
                let c1 = self.c1_n_per_m.ok_or_else(|| {
                    InputError::new("c1_n_per_m", "", "missing: the linear coefficient is required")
                })?;
                LoadLaw {
                    c1_n_per_m: c1,
                    c2_n_per_m2: self.c2_n_per_m2.unwrap_or(0.0),
                    c3_n_per_m3: self.c3_n_per_m3.unwrap_or(0.0),
                }
            }
        };
        if si {
            // Report SI fields under their SI names.
            law.validate_si()?;
        } else {
            law.validate()?;
        }
        Ok(law)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cm_and_si_agree() {
        let law = LoadLaw::from_cm(5788.0, 1024.0, -86.0);
        // F(1 cm) = 5788 + 1024 - 86 N
        assert!((law.force_n(0.01) - 6726.0).abs() < 1e-9);
        // k(1 cm) = 5788 + 2*1024 - 3*86 N/cm
        assert!((law.stiffness_n_per_m(0.01) - 7578.0e2).abs() < 1e-6);
    }

    #[test]
    fn first_nonpositive_stiffness_is_the_first_root_of_k() {
        // The report's q1 = 9454 z − 1570 z²: k = 0 at 9454 / 3140 = 3.011 cm.
        let q1 = LoadLaw::from_cm(9454.0, -1570.0, 0.0);
        let z = q1.first_nonpositive_stiffness_m(0.05).unwrap();
        assert!((z - 9454.0 / 3140.0 * 1e-2).abs() < 1e-12, "{z}");
        assert!(q1.stiffness_n_per_m(z).abs() < 1e-6);
        assert!(q1.first_nonpositive_stiffness_m(0.03).is_none());
        // Hardening and the built-in pneumatic front law: none in the working range.
        assert!(LoadLaw::from_cm(5719.0, 474.0, 0.0)
            .first_nonpositive_stiffness_m(1.0)
            .is_none());
        let g1 = LoadLaw::from_cm(5788.0, 1024.0, -86.0);
        let z = g1.first_nonpositive_stiffness_m(1.0).unwrap();
        assert!(
            z > 0.05 && g1.stiffness_n_per_m(z).abs() < 1e-3 * g1.c1_n_per_m,
            "{z}"
        );
        // Cubic with both roots positive (c2 < 0, c3 > 0; k = 0 at 1.14 and 2.19 cm): the
        // smaller one, checked on a 5-µm grid over 0..5 cm.
        let law = LoadLaw::from_cm(3000.0, -2000.0, 400.0);
        let z = law.first_nonpositive_stiffness_m(1.0).unwrap();
        let grid = (0..10_000)
            .map(|i| i as f64 * 5e-6)
            .find(|&z| law.stiffness_n_per_m(z) <= 0.0)
            .unwrap();
        assert!(z <= grid && grid - z < 5e-6, "{z} vs {grid}");
        assert!((z - 0.011396).abs() < 1e-5, "{z}");
        // Discriminant < 0: k stays positive.
        assert!(LoadLaw::from_cm(3000.0, -100.0, 400.0)
            .first_nonpositive_stiffness_m(1.0)
            .is_none());
    }

    #[test]
    fn deflection_at_load_inverts_force() {
        let law = LoadLaw::from_cm(6333.0, -444.0, 0.0); // p1: 8500 N at 1.5 cm
        let z = law.deflection_at_load_m(8500.0, 0.1).unwrap();
        assert!((z - 0.015).abs() < 1e-5, "{z}");
        assert!(LoadLaw::from_cm(100.0, -50.0, 0.0)
            .deflection_at_load_m(8500.0, 0.1)
            .is_none());
    }

    #[test]
    fn spec_rejects_mixed_units_and_negative_stiffness() {
        let mixed = LoadLawSpec {
            c1_n_per_cm: Some(1.0),
            c1_n_per_m: Some(1.0),
            ..Default::default()
        };
        assert!(mixed.resolve().is_err());
        let neg = LoadLawSpec {
            c1_n_per_cm: Some(-5.0),
            ..Default::default()
        };
        let e = neg.resolve().unwrap_err();
        assert_eq!(e.field, "c1_n_per_cm");
        assert!(e.to_string().contains("must be in [100, 1e5] N/cm"), "{e}");
        let stiff = LoadLawSpec {
            c1_n_per_cm: Some(1e12),
            ..Default::default()
        };
        let e = stiff.resolve().unwrap_err();
        assert_eq!(e.field, "c1_n_per_cm");
        let si = LoadLawSpec {
            c1_n_per_m: Some(5e5),
            c3_n_per_m3: Some(1e12),
            ..Default::default()
        };
        let e = si.resolve().unwrap_err();
        assert_eq!(e.field, "c3_n_per_m3");
        assert!(e.to_string().contains("N/m³"), "{e}");
        let nan = LoadLawSpec {
            c1_n_per_m: Some(f64::NAN),
            ..Default::default()
        };
        assert!(nan.resolve().unwrap_err().to_string().contains("finite"));
    }
}
