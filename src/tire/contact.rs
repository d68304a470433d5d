//! The INRS tire contact model [R §II-1, App. 4], \[A6\], as fixed in docs/model.md#contact.
//!
//! A tire with wheel-centre height `z` above the ground and centre at `x` relative to an
//! obstacle's leading edge carries
//!
//! `F_e = P_b(r_b) F(δ) [δ > 0] + P_h(r_h) F(δ_o) [δ_o > 0]`
//!
//! with ground deflection `δ = R − z`, obstacle-top deflection `δ_o = R − z + h`, and the print
//! ratios `r_h` (fraction of the obstacle-plane print on the obstacle) and `r_b` (fraction of the
//! ground print outside the "virtual obstacle" `[−Δ, l + Δ]`, Δ the shock advance). `P_b`, `P_h`
//! are the measured shape factors, clamped to [0, 1].

use serde::{Deserialize, Serialize};

use super::LoadLaw;
use crate::error::InputError;

/// Highest number of shape-factor coefficients (degree 5, as measured in the report).
pub const MAX_SHAPE_COEFFICIENTS: usize = 6;

/// A shape-factor polynomial in ascending powers (a0 + a1 r + ... + a5 r⁵), clamped to [0, 1]
/// when evaluated (docs/model.md#contact). Stored zero-padded in a fixed array: it is evaluated
/// eight times per right-hand side.
#[derive(Debug, Clone, Copy)]
pub struct ShapeFactor {
    c: [f64; MAX_SHAPE_COEFFICIENTS],
    len: usize,
    kinks: [f64; 4],
}

impl PartialEq for ShapeFactor {
    fn eq(&self, other: &Self) -> bool {
        self.coefficients() == other.coefficients()
    }
}

impl ShapeFactor {
    /// From ascending coefficients: 1 to 6 values, each within
    /// [`crate::limits::SHAPE_COEFFICIENT`].
    pub fn new(coefficients: &[f64]) -> Result<Self, InputError> {
        if coefficients.is_empty() || coefficients.len() > MAX_SHAPE_COEFFICIENTS {
            return Err(InputError::new(
                "",
                format!("{} coefficients", coefficients.len()),
                "a shape factor needs 1 to 6 coefficients (ascending powers a0..a5)",
            ));
        }
        let mut c = [0.0; MAX_SHAPE_COEFFICIENTS];
        for (i, &a) in coefficients.iter().enumerate() {
            c[i] = crate::limits::SHAPE_COEFFICIENT.check(&format!("[{i}]"), a)?;
        }
        let mut p = ShapeFactor {
            c,
            len: coefficients.len(),
            kinks: [f64::NAN; 4],
        };
        p.kinks = p.find_clamp_kinks();
        Ok(p)
    }

    /// The coefficients as given (ascending powers).
    pub fn coefficients(&self) -> &[f64] {
        &self.c[..self.len]
    }

    /// The coefficients zero-padded to six (what [`Self::raw`] evaluates).
    pub fn padded_coefficients(&self) -> &[f64; MAX_SHAPE_COEFFICIENTS] {
        &self.c
    }

    /// Unclamped polynomial value.
    #[inline(always)]
    pub fn raw(&self, r: f64) -> f64 {
        // Estrin's scheme: three independent pairs, so the latency is three multiply-adds
        // rather than five (this sits on the critical path of every contact evaluation).
        let c = &self.c;
        let r2 = r * r;
        let lo = c[0] + r * c[1];
        let mid = c[2] + r * c[3];
        let hi = c[4] + r * c[5];
        lo + r2 * (mid + r2 * hi)
    }

    /// Clamped value in [0, 1].
    #[inline(always)]
    pub fn eval(&self, ratio: f64) -> f64 {
        self.raw(ratio).clamp(0.0, 1.0)
    }

    /// Ratios in (0, 1) where the polynomial crosses 0 or 1: the kinks of the clamped factor.
    /// Up to four, the unused slots NaN.
    pub fn clamp_kinks(&self) -> [f64; 4] {
        self.kinks
    }

    fn find_clamp_kinks(&self) -> [f64; 4] {
        let mut out = [f64::NAN; 4];
        let mut n = 0;
        let m = 2000;
        for level in [0.0, 1.0] {
            let f = |r: f64| self.raw(r) - level;
            for i in 0..m {
                let (mut a, mut b) = (i as f64 / m as f64, (i + 1) as f64 / m as f64);
                let (fa, fb) = (f(a), f(b));
                if fa == 0.0 || fa * fb >= 0.0 {
                    continue;
                }
                for _ in 0..60 {
                    let c = 0.5 * (a + b);
                    if f(c) * fa > 0.0 {
                        a = c;
                    } else {
                        b = c;
                    }
                }
                if n < 4 {
                    out[n] = 0.5 * (a + b);
                    n += 1;
                }
            }
        }
        out
    }
}

/// Length of the chord cut by a plane at height `height_m` below a wheel centre... i.e. the
/// theoretical print length `2 √(R² − d²)` for a centre at distance `d` above the plane, zero if
/// the circle does not reach the plane [App. 4].
#[inline(always)]
pub fn print_length_m(radius_m: f64, centre_above_plane_m: f64) -> f64 {
    let d = centre_above_plane_m;
    if d >= radius_m {
        0.0
    } else {
        2.0 * (radius_m * radius_m - d * d).max(0.0).sqrt()
    }
}

#[inline(always)]
fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// Upper ratio r_h: fraction of the obstacle-plane print `[x − L_o/2, x + L_o/2]` lying on the
/// obstacle `[0, l]`. A zero-length print is a point: 1 on the obstacle, 0 off it.
#[inline(always)]
pub fn upper_ratio(x_m: f64, print_m: f64, length_m: f64) -> f64 {
    if print_m > 0.0 {
        overlap(x_m - 0.5 * print_m, x_m + 0.5 * print_m, 0.0, length_m) / print_m
    } else if (0.0..=length_m).contains(&x_m) {
        1.0
    } else {
        0.0
    }
}

/// Lower ratio r_b: fraction of the ground print `[x − L/2, x + L/2]` lying outside the virtual
/// obstacle `[−Δ, l + Δ]`. Where the print spans the whole virtual obstacle this is the
/// continuous `1 − (l + 2Δ)/L` (docs/model.md#contact). A zero-length print is a point.
#[inline(always)]
pub fn lower_ratio(x_m: f64, print_m: f64, length_m: f64, shock_advance_m: f64) -> f64 {
    let (v0, v1) = (-shock_advance_m, length_m + shock_advance_m);
    if print_m > 0.0 {
        1.0 - overlap(x_m - 0.5 * print_m, x_m + 0.5 * print_m, v0, v1) / print_m
    } else if x_m > v0 && x_m < v1 {
        0.0
    } else {
        1.0
    }
}

/// A rectangular obstacle across the whole track [R §III-1]: leading edge at `start_m` along
/// the track, `length_m` long, `height_m` high.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Position of the leading edge along the track (m; the first obstacle of a course is at 0).
    pub start_m: f64,
    /// Length along the track (m; 0.15 for EN 13059, docs/model.md#obstacle).
    pub length_m: f64,
    /// Height above the ground (m; 0.01 for EN 13059).
    pub height_m: f64,
}

/// Everything the contact force of one tire needs, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTire {
    /// Unloaded wheel radius R (m).
    pub radius_m: f64,
    /// Shock advance Δ (m): the virtual obstacle extends the real one by Δ on each side.
    pub shock_advance_m: f64,
    /// Viscous damping C on the wheel-centre vertical velocity (N s/m).
    pub damping_n_s_per_m: f64,
    /// Load/deflection law F(δ) on a flat plane (SI).
    pub law: LoadLaw,
    /// Upper shape factor P_h of the upper ratio (the obstacle's share), clamped to [0, 1].
    pub upper: ShapeFactor,
    /// Lower shape factor P_b of the lower ratio (the ground's share), clamped to [0, 1].
    pub lower: ShapeFactor,
    /// P_b(1): the ground factor on flat ground.
    pub flat_factor: f64,
    /// Ratios where P_h hits its clamps (kinks), NaN when unused.
    pub upper_kinks: [f64; 4],
    /// Ratios where P_b hits its clamps (kinks), NaN when unused.
    pub lower_kinks: [f64; 4],
}

/// Details of one contact evaluation (for outputs and tests).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactState {
    /// Elastic force F_e (N), before damping and the unilateral clip.
    pub elastic_n: f64,
    /// Upper ratio r_h: fraction of the obstacle-plane print lying on the obstacle.
    pub upper_ratio: f64,
    /// Lower ratio r_b: fraction of the ground print lying outside the virtual obstacle.
    pub lower_ratio: f64,
    /// P_h(r_h), clamped to [0, 1].
    pub upper_factor: f64,
    /// P_b(r_b), clamped to [0, 1].
    pub lower_factor: f64,
}

impl ContactTire {
    /// Elastic force on flat ground at ground deflection `deflection_m`: `P_b(1) F(δ)`.
    #[inline(always)]
    pub fn flat_force_n(&self, deflection_m: f64) -> f64 {
        if deflection_m > 0.0 {
            self.flat_factor * self.law.force_n(deflection_m)
        } else {
            0.0
        }
    }

    /// Elastic contact force F_e (N) for a wheel centre at height `z_m` above the ground and at
    /// `x_m` relative to `obstacle`'s leading edge (`None`: flat ground).
    #[inline(always)]
    pub fn elastic(&self, x_m: f64, z_m: f64, obstacle: Option<&Obstacle>) -> ContactState {
        let r = self.radius_m;
        let delta = r - z_m;
        let Some(ob) = obstacle else {
            let lf = self.flat_factor;
            return ContactState {
                elastic_n: if delta > 0.0 {
                    lf * self.law.force_n(delta)
                } else {
                    0.0
                },
                upper_ratio: 0.0,
                lower_ratio: 1.0,
                upper_factor: self.upper.eval(0.0),
                lower_factor: lf,
            };
        };
        let h = ob.height_m;
        let l = ob.length_m;
        let delta_o = delta + h;
        let mut f = 0.0;
        // Ground part.
        let lg = print_length_m(r, z_m);
        let rb = lower_ratio(x_m, lg, l, self.shock_advance_m);
        // A print wholly clear of the virtual obstacle has ratio exactly 1: P_b(1) is cached.
        let pb = if rb == 1.0 {
            self.flat_factor
        } else {
            self.lower.eval(rb)
        };
        if delta > 0.0 {
            f += pb * self.law.force_n(delta);
        }
        // Obstacle-top part. Off the obstacle r_h = 0 exactly and P_h(0) = 0 (validated).
        let lo = print_length_m(r, z_m - h);
        let rh = upper_ratio(x_m, lo, l);
        let ph = if rh == 0.0 { 0.0 } else { self.upper.eval(rh) };
        if delta_o > 0.0 && ph > 0.0 {
            f += ph * self.law.force_n(delta_o);
        }
        ContactState {
            elastic_n: f,
            upper_ratio: rh,
            lower_ratio: rb,
            upper_factor: ph,
            lower_factor: pb,
        }
    }

    /// Total vertical force (N): `max(F_e − C ẇ, 0)` while `F_e > 0`, zero in the air
    /// (unilateral contact, docs/model.md#contact). `damping` overrides the tire's own constant (N
    /// s/m).
    #[inline(always)]
    pub fn total_force_n(elastic_n: f64, damping_n_s_per_m: f64, wheel_velocity_m_s: f64) -> f64 {
        if elastic_n > 0.0 {
            (elastic_n - damping_n_s_per_m * wheel_velocity_m_s).max(0.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_match_the_source_branches() {
        // Appendix 6 branch formulas, checked piecewise for a print shorter than the obstacle
        // (L = 0.1 < l = 0.15) and longer (L = 0.2).
        let l = 0.15;
        for &lo in &[0.1, 0.2] {
            for i in 0..=400 {
                let x = -0.3 + 0.75 * i as f64 / 400.0;
                let src = if x < -lo / 2.0 {
                    0.0
                } else if x < lo / 2.0 {
                    if x < l - lo / 2.0 {
                        0.5 + x / lo
                    } else {
                        l / lo
                    }
                } else if x < l - lo / 2.0 {
                    1.0
                } else if x < l + lo / 2.0 {
                    0.5 - (x - l) / lo
                } else {
                    0.0
                };
                assert!((upper_ratio(x, lo, l) - src).abs() < 1e-12, "x={x} L={lo}");
            }
        }
        let d = 0.05;
        for &lg in &[0.1, 0.3] {
            for i in 0..=400 {
                let x = -0.4 + 0.9 * i as f64 / 400.0;
                let src = if x + d < -lg / 2.0 {
                    1.0
                } else if x + d < lg / 2.0 {
                    if x - d < l - lg / 2.0 {
                        0.5 - (x + d) / lg
                    } else {
                        1.0 - (l + 2.0 * d) / lg // the continuous form (docs/model.md#contact)
                    }
                } else if x - d < l - lg / 2.0 {
                    0.0
                } else if x - d < l + lg / 2.0 {
                    0.5 + (x - l - d) / lg
                } else {
                    1.0
                };
                assert!(
                    (lower_ratio(x, lg, l, d) - src).abs() < 1e-12,
                    "x={x} L={lg}"
                );
            }
        }
    }

    #[test]
    fn ratios_are_continuous_and_bounded() {
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..=20000 {
            let x = -0.5 + i as f64 * 1e-4;
            let rh = upper_ratio(x, 0.24, 0.15);
            let rb = lower_ratio(x, 0.18, 0.15, 0.07);
            assert!((0.0..=1.0).contains(&rh) && (0.0..=1.0).contains(&rb));
            if let Some((ph, pb)) = prev {
                assert!((rh - ph).abs() < 1e-3 && (rb - pb).abs() < 1e-3);
            }
            prev = Some((rh, rb));
        }
    }

    #[test]
    fn print_length_is_a_chord() {
        assert_eq!(print_length_m(0.34, 0.35), 0.0);
        let l = print_length_m(0.34, 0.33);
        assert!((l - 2.0 * (0.34f64.powi(2) - 0.33f64.powi(2)).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn unilateral_force_never_pulls() {
        assert_eq!(ContactTire::total_force_n(0.0, 1600.0, -1.0), 0.0);
        assert_eq!(ContactTire::total_force_n(100.0, 1600.0, 1.0), 0.0);
        assert_eq!(ContactTire::total_force_n(100.0, 1600.0, -0.1), 260.0);
    }

    #[test]
    fn shape_factor_is_clamped() {
        let p = ShapeFactor::new(&[-0.5, 3.0]).unwrap();
        assert!(ShapeFactor::new(&[0.0; 7]).is_err());
        assert!(ShapeFactor::new(&[f64::NAN]).is_err());
        assert_eq!(p.eval(0.0), 0.0);
        assert_eq!(p.eval(1.0), 1.0);
        assert!((p.eval(0.25) - 0.25).abs() < 1e-15);
    }
}
