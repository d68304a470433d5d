//! Time integrators: fixed-step classical RK4 (the reference method, docs/model.md#integrator) and
//! Dormand–Prince 5(4) with step-size control and its C¹ 4th-order dense output (Hairer, Nørsett
//! & Wanner, *Solving ODEs I*, §II.5–6). Both produce uniformly spaced output samples through a
//! callback; neither allocates per step.
//!
//! The tire forces are continuous but only piecewise smooth (print edges crossing obstacle edges,
//! shape-factor clamps, the unilateral clip, touchdown of the damper): the adaptive controller
//! shortens the step around each kink by rejecting the step that straddles it, which is what
//! makes it cheap on this problem — long steps in the free decay, short ones over the obstacle.

use serde::{Deserialize, Serialize};

/// Most switching functions a system may declare.
pub const MAX_SWITCHES: usize = 96;

/// A first-order system `y' = f(t, y)` with a fixed state size.
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N];

    /// Switching functions: the right-hand side is smooth between their sign changes, and may
    /// have a kink or a jump where one changes sign. The adaptive integrator locates each
    /// crossing on the dense output and ends a step on it, so that no step straddles a kink.
    /// A value of exactly 0 means "not active" (never an event). Writes into `g`, returns how
    /// many were written; the default declares none.
    fn switches(&self, _t: f64, _y: &[f64; N], _g: &mut [f64; MAX_SWITCHES]) -> usize {
        0
    }

    /// Factor (≥ 1) on the error tolerance for a step starting at `t`: where the solution is
    /// known to matter less (the free decay after the last obstacle, see
    /// [`crate::sim::SimParams::tail_tolerance_factor`]) the step may be coarser. Default 1.
    fn tolerance_factor(&self, _t: f64) -> f64 {
        1.0
    }

    /// Switching function `j` alone (used by the root finder); the default evaluates all.
    fn switch(&self, t: f64, y: &[f64; N], j: usize) -> f64 {
        let mut g = [0.0; MAX_SWITCHES];
        self.switches(t, y, &mut g);
        g[j]
    }
}

/// The integration method and its knobs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Method {
    /// Classical RK4 with a fixed step (s). Output samples between steps use a cubic Hermite
    /// interpolant of the state and an exact right-hand-side evaluation for the derivative.
    Rk4 { step_s: f64 },
    /// Dormand–Prince 5(4). `tolerance` is relative to the characteristic scale of each state
    /// component (see [`integrate`]); `max_step_s` caps the step. With `exact_output` the output
    /// derivative is the right-hand side at the interpolated state (one evaluation per sample);
    /// without, it is the derivative of the dense-output polynomial (no evaluation).
    Dopri5 {
        tolerance: f64,
        max_step_s: f64,
        exact_output: bool,
    },
}

impl Method {
    /// The production default, chosen by measurement (see README, "Integrator").
    pub const DEFAULT: Method = Method::Dopri5 {
        tolerance: 1e-5,
        max_step_s: 0.05,
        exact_output: false,
    };

    /// Knobs inside their documented ranges ([`crate::limits`]): the RK4 step within
    /// [`crate::limits::RK4_STEP_MS`] (field `step_s`, in s), the DOPRI5 tolerance within
    /// [`crate::limits::DOPRI5_TOLERANCE`], its largest step within
    /// [`crate::limits::DOPRI5_MAX_STEP_S`].
    pub fn validate(&self) -> Result<(), crate::error::InputError> {
        use crate::limits::{DOPRI5_MAX_STEP_S, DOPRI5_TOLERANCE, RK4_STEP_MS};
        match *self {
            Method::Rk4 { step_s } => {
                RK4_STEP_MS.check("step_s", step_s * 1e3).map_err(|e| {
                    crate::error::InputError {
                        value: format!(
                            "{} s ({} ms)",
                            crate::limits::fmt_num(step_s),
                            crate::limits::fmt_num(step_s * 1e3)
                        ),
                        ..e
                    }
                })?;
            }
            Method::Dopri5 {
                tolerance,
                max_step_s,
                ..
            } => {
                DOPRI5_TOLERANCE.check("tolerance", tolerance)?;
                DOPRI5_MAX_STEP_S.check("max_step_s", max_step_s)?;
            }
        }
        Ok(())
    }
}

/// Uniform output grid: sample k is at `t0 + k dt`, k < count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleGrid {
    pub t0: f64,
    pub dt: f64,
    pub count: usize,
}

impl SampleGrid {
    #[inline(always)]
    pub fn time(&self, k: usize) -> f64 {
        self.t0 + k as f64 * self.dt
    }
    /// First sample index at or after `t`.
    pub fn first_at_or_after(&self, t: f64) -> usize {
        let k = ((t - self.t0) / self.dt - 1e-9).ceil();
        if k <= 0.0 {
            0
        } else {
            (k as usize).min(self.count)
        }
    }
}

/// Work counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct IntegrationStats {
    pub rhs_evals: u64,
    pub steps: u64,
    pub rejected: u64,
    /// Steps shortened to end on a switching-function crossing (kink of the right-hand side).
    pub events: u64,
}

impl std::ops::AddAssign for IntegrationStats {
    fn add_assign(&mut self, o: Self) {
        self.rhs_evals += o.rhs_evals;
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.events += o.events;
    }
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum IntegrationError {
    /// The state check rejected the state (divergence); carries time and reason.
    Check { time_s: f64, reason: String },
    /// The state became NaN or infinite.
    NonFinite { time_s: f64 },
    /// The adaptive step shrank below what the tolerance allows.
    StepTooSmall { time_s: f64, step_s: f64 },
}

/// `y + h Σ c_j k_j`, component-wise as one expression (vectorises; no re-loads per term).
macro_rules! comb {
    ($y:expr, $h:expr; $($c:expr, $k:expr);+) => {{
        let y = &$y;
        let h = $h;
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = y[i] + h * (0.0 $(+ $c * $k[i])+);
        }
        out
    }};
}

#[inline(always)]
fn axpy<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (c, k) in terms {
        let hc = h * c;
        for i in 0..N {
            out[i] += hc * k[i];
        }
    }
    out
}

#[inline(always)]
fn finite<const N: usize>(y: &[f64; N]) -> bool {
    y.iter().all(|v| v.is_finite())
}

/// The dense output of one accepted step on `[t0, t0 + h]`:
/// `y(θ) = y0 + θ (r2 + (1 − θ)(r3 + θ (r4 + (1 − θ) r5)))`, θ = (t − t0)/h.
/// For DOPRI5 this is Hairer's 4th-order C¹ continuous extension; for RK4 it is the cubic
/// Hermite interpolant (r5 = 0). Both match y and y' at both ends of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dense<const N: usize> {
    pub t0: f64,
    pub h: f64,
    pub y0: [f64; N],
    pub r2: [f64; N],
    pub r3: [f64; N],
    pub r4: [f64; N],
    pub r5: [f64; N],
}

impl<const N: usize> Dense<N> {
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// Interpolated state at θ ∈ [0, 1].
    #[inline(always)]
    pub fn state(&self, th: f64) -> [f64; N] {
        let th1 = 1.0 - th;
        let mut y = [0.0; N];
        for i in 0..N {
            let g = self.r3[i] + th * (self.r4[i] + th1 * self.r5[i]);
            y[i] = self.y0[i] + th * (self.r2[i] + th1 * g);
        }
        y
    }

    /// Time derivative of the interpolant at θ.
    #[inline(always)]
    pub fn derivative(&self, th: f64) -> [f64; N] {
        let th1 = 1.0 - th;
        let mut d = [0.0; N];
        for i in 0..N {
            let g = self.r3[i] + th * (self.r4[i] + th1 * self.r5[i]);
            let gp = self.r4[i] + (th1 - th) * self.r5[i];
            d[i] = (self.r2[i] + (th1 - th) * g + th * th1 * gp) / self.h;
        }
        d
    }

    fn combine(&self, c: &[f64; N]) -> [f64; 5] {
        let mut s = [0.0; 5];
        for i in 0..N {
            if c[i] != 0.0 {
                s[0] += c[i] * self.y0[i];
                s[1] += c[i] * self.r2[i];
                s[2] += c[i] * self.r3[i];
                s[3] += c[i] * self.r4[i];
                s[4] += c[i] * self.r5[i];
            }
        }
        s
    }

    /// Power-basis coefficients (ascending in θ, degree 4) of `Σ c_i y_i(θ)`.
    pub fn value_poly(&self, c: &[f64; N]) -> [f64; 5] {
        let [s1, s2, s3, s4, s5] = self.combine(c);
        [s1, s2 + s3, -s3 + s4 + s5, -s4 - 2.0 * s5, s5]
    }

    /// [`Self::value_poly`] of the four combinations `y_0 + a_i y_1 + b_i y_2` (the wheel
    /// displacements `Z + a θ + b φ`), coefficient-major (`[j][i]`: θ^j of combination i) so
    /// that each line is one 4-wide operation. With every `a_i`, `b_i` nonzero these are the
    /// sums of `Self::combine` in the same order (`0 + 1·x = x`), so the same values.
    #[inline(always)]
    pub fn value_polys4(&self, a: &[f64; 4], b: &[f64; 4]) -> [[f64; 4]; 5] {
        let comb = |r: &[f64; N]| {
            let mut o = [0.0; 4];
            for i in 0..4 {
                o[i] = r[0] + a[i] * r[1] + b[i] * r[2];
            }
            o
        };
        let (s1, s2, s3, s4, s5) = (
            comb(&self.y0),
            comb(&self.r2),
            comb(&self.r3),
            comb(&self.r4),
            comb(&self.r5),
        );
        let mut p = [[0.0; 4]; 5];
        for i in 0..4 {
            p[0][i] = s1[i];
            p[1][i] = s2[i] + s3[i];
            p[2][i] = -s3[i] + s4[i] + s5[i];
            p[3][i] = -s4[i] - 2.0 * s5[i];
            p[4][i] = s5[i];
        }
        p
    }

    /// Power-basis coefficients (ascending in θ, degree 3) of `d/dt Σ c_i y_i` (per second).
    pub fn rate_poly(&self, c: &[f64; N]) -> [f64; 4] {
        let [_, s2, s3, s4, s5] = self.combine(c);
        let ih = 1.0 / self.h;
        [
            (s2 + s3) * ih,
            (-2.0 * s3 + 2.0 * s4 + 2.0 * s5) * ih,
            (-3.0 * s4 - 6.0 * s5) * ih,
            4.0 * s5 * ih,
        ]
    }
}

/// Evaluate an ascending power-basis polynomial.
#[inline(always)]
pub fn horner<const M: usize>(p: &[f64; M], x: f64) -> f64 {
    let mut acc = 0.0;
    for i in (0..M).rev() {
        acc = acc * x + p[i];
    }
    acc
}

/// Integrate from `(t_start, y0)` to `t_end`, calling `on_step` with the dense output of each
/// accepted step (in order, covering `[t_start, t_end]`) and `check(t, y)` after it.
/// `scale[i]` is the characteristic magnitude of component i (error control of DOPRI5).
#[allow(clippy::too_many_arguments)]
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t_start: f64,
    y0: [f64; N],
    t_end: f64,
    method: Method,
    scale: &[f64; N],
    mut check: impl FnMut(f64, &[f64; N]) -> Result<(), String>,
    mut on_step: impl FnMut(&Dense<N>),
) -> Result<IntegrationStats, IntegrationError> {
    match method {
        Method::Rk4 { step_s } => rk4(sys, t_start, y0, t_end, step_s, &mut check, &mut on_step),
        Method::Dopri5 {
            tolerance,
            max_step_s,
            ..
        } => dopri5(
            sys,
            t_start,
            y0,
            t_end,
            tolerance,
            max_step_s,
            scale,
            &mut check,
            &mut on_step,
        ),
    }
}

impl Method {
    /// Whether output derivatives should be exact right-hand-side evaluations at the
    /// interpolated state (RK4 always: it is the reference method).
    pub fn exact_output(&self) -> bool {
        match *self {
            Method::Rk4 { .. } => true,
            Method::Dopri5 { exact_output, .. } => exact_output,
        }
    }
}

/// Integrate and deliver uniformly spaced samples `on_sample(k, t, y, y')` for every grid
/// sample in `[t_start, t_end]`, with exact or interpolated derivatives per the method.
#[allow(clippy::too_many_arguments)]
pub fn integrate_sampled<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t_start: f64,
    y0: [f64; N],
    t_end: f64,
    grid: SampleGrid,
    method: Method,
    scale: &[f64; N],
    check: impl FnMut(f64, &[f64; N]) -> Result<(), String>,
    mut on_sample: impl FnMut(usize, f64, &[f64; N], &[f64; N]),
) -> Result<IntegrationStats, IntegrationError> {
    let exact = method.exact_output();
    let mut k = grid.first_at_or_after(t_start);
    let mut extra = 0u64;
    let mut st = integrate(sys, t_start, y0, t_end, method, scale, check, |d| {
        let t1 = d.t1();
        while k < grid.count {
            let ts = grid.time(k);
            if ts > t1 + 1e-12 * t1.abs().max(1.0) {
                break;
            }
            let th = ((ts - d.t0) / d.h).clamp(0.0, 1.0);
            let y = d.state(th);
            let dy = if exact {
                extra += 1;
                sys.rhs(ts, &y)
            } else {
                d.derivative(th)
            };
            on_sample(k, ts, &y, &dy);
            k += 1;
        }
    })?;
    st.rhs_evals += extra;
    Ok(st)
}

fn rk4<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t_start: f64,
    y0: [f64; N],
    t_end: f64,
    h_nominal: f64,
    check: &mut impl FnMut(f64, &[f64; N]) -> Result<(), String>,
    on_step: &mut impl FnMut(&Dense<N>),
) -> Result<IntegrationStats, IntegrationError> {
    let mut st = IntegrationStats::default();
    let mut t = t_start;
    let mut y = y0;
    let mut f = sys.rhs(t, &y);
    st.rhs_evals += 1;
    // Steps are counted, not accumulated, so that t stays on the grid t_start + n h.
    let mut n: u64 = 0;
    while t < t_end {
        let t_next = (t_start + (n + 1) as f64 * h_nominal).min(t_end);
        let h = t_next - t;
        let k1 = f;
        let k2 = sys.rhs(t + 0.5 * h, &axpy(&y, 0.5 * h, &[(1.0, &k1)]));
        let k3 = sys.rhs(t + 0.5 * h, &axpy(&y, 0.5 * h, &[(1.0, &k2)]));
        let k4 = sys.rhs(t + h, &axpy(&y, h, &[(1.0, &k3)]));
        let y1 = axpy(
            &y,
            h / 6.0,
            &[(1.0, &k1), (2.0, &k2), (2.0, &k3), (1.0, &k4)],
        );
        if !finite(&y1) {
            return Err(IntegrationError::NonFinite { time_s: t_next });
        }
        let f1 = sys.rhs(t_next, &y1);
        st.rhs_evals += 4;
        st.steps += 1;
        let mut d = Dense {
            t0: t,
            h,
            y0: y,
            r2: [0.0; N],
            r3: [0.0; N],
            r4: [0.0; N],
            r5: [0.0; N],
        };
        for i in 0..N {
            let dy = y1[i] - y[i];
            d.r2[i] = dy;
            d.r3[i] = h * f[i] - dy;
            d.r4[i] = 2.0 * dy - h * f[i] - h * f1[i];
        }
        on_step(&d);
        check(t_next, &y1).map_err(|reason| IntegrationError::Check {
            time_s: t_next,
            reason,
        })?;
        t = t_next;
        y = y1;
        f = f1;
        n += 1;
    }
    Ok(st)
}

// Dormand–Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn fill_dense<const N: usize>(
    d: &mut Dense<N>,
    y1: &[f64; N],
    k1: &[f64; N],
    k3: &[f64; N],
    k4: &[f64; N],
    k5: &[f64; N],
    k6: &[f64; N],
    k7: &[f64; N],
) {
    let h = d.h;
    for i in 0..N {
        let dy = y1[i] - d.y0[i];
        let bspl = h * k1[i] - dy;
        d.r2[i] = dy;
        d.r3[i] = bspl;
        d.r4[i] = dy - h * k7[i] - bspl;
        d.r5[i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
    }
}

#[allow(clippy::too_many_arguments)]
fn dopri5<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t_start: f64,
    y0: [f64; N],
    t_end: f64,
    tol: f64,
    max_step: f64,
    scale: &[f64; N],
    check: &mut impl FnMut(f64, &[f64; N]) -> Result<(), String>,
    on_step: &mut impl FnMut(&Dense<N>),
) -> Result<IntegrationStats, IntegrationError> {
    let mut st = IntegrationStats::default();
    let mut inv_w = [0.0; N];
    let mut tol_factor = f64::NAN;
    let mut t = t_start;
    let mut y = y0;
    let mut k1 = sys.rhs(t, &y);
    st.rhs_evals += 1;
    let mut h = max_step.min(1e-3).min(t_end - t_start);
    // Hairer's PI controller, fac = err^0.17 / err_old^0.04, kept in logarithms: one ln and
    // one exp per step instead of two powers (err = 0 gives ln = −∞ and fac = 0, as the
    // powers do).
    let mut ln_facold: f64 = 1e-4f64.ln();
    let mut last_rejected = false;
    // Switching functions at the start (g0) and at the end (g1) of the trial step; an accepted
    // step swaps the two references, not the 96-value arrays.
    let (mut ga, mut gb) = ([0.0; MAX_SWITCHES], [0.0; MAX_SWITCHES]);
    let (mut g0, mut g1) = (&mut ga, &mut gb);
    let ng = sys.switches(t, &y, g0);
    // Set when the current trial step was shortened to end on a located crossing.
    let mut landing = false;
    let mut h_after_landing = h;
    while t < t_end {
        if t + 1.01 * h >= t_end {
            h = t_end - t;
        }
        let f = sys.tolerance_factor(t);
        if f != tol_factor {
            tol_factor = f;
            for i in 0..N {
                inv_w[i] = 1.0 / (f * tol * scale[i]);
            }
        }
        let k2 = sys.rhs(t + C2 * h, &comb!(y, h; A21, k1));
        let k3 = sys.rhs(t + C3 * h, &comb!(y, h; A31, k1; A32, k2));
        let k4 = sys.rhs(t + C4 * h, &comb!(y, h; A41, k1; A42, k2; A43, k3));
        let k5 = sys.rhs(t + C5 * h, &comb!(y, h; A51, k1; A52, k2; A53, k3; A54, k4));
        let ys = comb!(y, h; A61, k1; A62, k2; A63, k3; A64, k4; A65, k5);
        let k6 = sys.rhs(t + h, &ys);
        let y1 = comb!(y, h; A71, k1; A73, k3; A74, k4; A75, k5; A76, k6);
        let t1 = t + h;
        let k7 = sys.rhs(t1, &y1);
        st.rhs_evals += 6;
        let mut err2 = 0.0;
        for i in 0..N {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let r = e * inv_w[i];
            err2 += r * r;
        }
        let err = (err2 / N as f64).sqrt();
        if !err.is_finite() {
            // A non-finite trial: shrink hard and retry, unless the step is already tiny.
            if h < 1e-12 {
                return Err(IntegrationError::NonFinite { time_s: t });
            }
            h *= 0.1;
            st.rejected += 1;
            last_rejected = true;
            continue;
        }
        let ln_err = err.ln();
        if err <= 1.0 && ng > 0 && !landing {
            sys.switches(t1, &y1, g1);
            // No short-circuit: a branch-free pass over all functions vectorises.
            let crossed = g0[..ng]
                .iter()
                .zip(&g1[..ng])
                .fold(false, |c, (a, b)| c | (a * b < 0.0));
            if crossed {
                // Locate the first crossing on the trial step's dense output.
                let mut d = Dense {
                    t0: t,
                    h,
                    y0: y,
                    r2: [0.0; N],
                    r3: [0.0; N],
                    r4: [0.0; N],
                    r5: [0.0; N],
                };
                fill_dense(&mut d, &y1, &k1, &k3, &k4, &k5, &k6, &k7);
                // Illinois (modified regula falsi) on each crossed function; the earliest wins.
                // The functions are nearly linear in time over a step (x grows linearly, the
                // print length slowly), so a few iterations locate a crossing to ~1e-9 of h.
                let mut hi = 1.0f64;
                for j in 0..ng {
                    if g0[j] * g1[j] >= 0.0 {
                        continue;
                    }
                    let (mut a, mut fa, mut b, mut fb) = (0.0, g0[j], 1.0, g1[j]);
                    let mut side = 0i8;
                    for _ in 0..12 {
                        let c = (a * fb - b * fa) / (fb - fa);
                        let fc = sys.switch(t + c * h, &d.state(c), j);
                        if fc * fb > 0.0 {
                            b = c;
                            fb = fc;
                            if side == 1 {
                                fa *= 0.5;
                            }
                            side = 1;
                        } else if fc * fa > 0.0 {
                            a = c;
                            fa = fc;
                            if side == -1 {
                                fb *= 0.5;
                            }
                            side = -1;
                        } else {
                            b = c;
                            break;
                        }
                        if b - a < 1e-9 {
                            break;
                        }
                    }
                    hi = hi.min(b);
                }
                // End just past the crossing so the next step starts on the far side.
                let h_event = hi * h;
                if h_event > 1e-9 && hi < 1.0 - 1e-6 {
                    st.events += 1;
                    h_after_landing = h;
                    h = h_event;
                    landing = true;
                    continue;
                }
            }
        }
        if err <= 1.0 {
            st.steps += 1;
            let mut d = Dense {
                t0: t,
                h,
                y0: y,
                r2: [0.0; N],
                r3: [0.0; N],
                r4: [0.0; N],
                r5: [0.0; N],
            };
            fill_dense(&mut d, &y1, &k1, &k3, &k4, &k5, &k6, &k7);
            on_step(&d);
            check(t1, &y1).map_err(|reason| IntegrationError::Check { time_s: t1, reason })?;
            t = t1;
            y = y1;
            k1 = k7;
            let mut fac = (0.17 * ln_err - 0.04 * ln_facold).exp();
            fac = (fac / 0.9).clamp(0.2, 10.0);
            let mut hnew = h / fac;
            if last_rejected {
                hnew = hnew.min(h);
            }
            let was_landing = landing;
            if landing {
                // The shortened step says nothing about the smoothness beyond the kink: resume
                // with the step the controller had before, capped by what this one allows.
                hnew = h_after_landing.min(hnew.max(h));
                landing = false;
            }
            if ng > 0 {
                if was_landing {
                    sys.switches(t, &y, g0);
                } else {
                    // g1 was evaluated at this very point when the step was checked.
                    std::mem::swap(&mut g0, &mut g1);
                }
            }
            ln_facold = ln_err.max(1e-4f64.ln());
            h = hnew.min(max_step);
            last_rejected = false;
        } else {
            st.rejected += 1;
            h /= ((0.17 * ln_err).exp() / 0.9).min(5.0);
            last_rejected = true;
            landing = false;
            if h < 1e-10 * t.abs().max(1.0) {
                return Err(IntegrationError::StepTooSmall {
                    time_s: t,
                    step_s: h,
                });
            }
        }
    }
    Ok(st)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Damped oscillator x'' + 2ζω x' + ω² x = 0 with a closed-form solution.
    struct Osc {
        w: f64,
        z: f64,
    }
    impl OdeSystem<2> for Osc {
        fn rhs(&self, _t: f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -2.0 * self.z * self.w * y[1] - self.w * self.w * y[0]]
        }
    }
    fn exact(o: &Osc, t: f64) -> (f64, f64) {
        let wd = o.w * (1.0 - o.z * o.z).sqrt();
        let s = o.z * o.w;
        let e = (-s * t).exp();
        let x = e * ((wd * t).cos() + s / wd * (wd * t).sin());
        let v = -e * (o.w * o.w / wd) * (wd * t).sin();
        (x, v)
    }

    fn max_err(method: Method) -> (f64, IntegrationStats) {
        let o = Osc {
            w: 2.0 * std::f64::consts::PI * 3.0,
            z: 0.1,
        };
        let grid = SampleGrid {
            t0: 0.0,
            dt: 1e-3,
            count: 2001,
        };
        let mut e: f64 = 0.0;
        let st = integrate_sampled(
            &o,
            0.0,
            [1.0, 0.0],
            2.0,
            grid,
            method,
            &[1.0, 20.0],
            |_, _| Ok(()),
            |_, t, y, d| {
                let (x, v) = exact(&o, t);
                e = e.max((y[0] - x).abs()).max((d[0] - v).abs() / 20.0);
            },
        )
        .unwrap();
        (e, st)
    }

    /// The 4-wide wheel polynomials are [`Dense::value_poly`] of each combination, bit for bit.
    #[test]
    fn four_wide_wheel_polynomials_equal_the_general_ones() {
        let (a, b) = ([0.87, 0.87, -0.805, -0.805], [0.515, -0.45, 0.503, -0.437]);
        for seed in 0..200u32 {
            let v = |k: u32| {
                ((seed * 31 + k * 17) as f64 * 0.618).sin() * 10f64.powi((k % 5) as i32 - 3)
            };
            let arr = |o: u32| [v(o), v(o + 1), v(o + 2), v(o + 3), v(o + 4), v(o + 5)];
            let d = Dense::<6> {
                t0: 1.0,
                h: 1e-3 * (1.0 + v(40).abs()),
                y0: arr(0),
                r2: arr(6),
                r3: arr(12),
                r4: arr(18),
                r5: arr(24),
            };
            let p4 = d.value_polys4(&a, &b);
            for i in 0..4 {
                let p = d.value_poly(&[1.0, a[i], b[i], 0.0, 0.0, 0.0]);
                for j in 0..5 {
                    assert_eq!(
                        p4[j][i].to_bits(),
                        p[j].to_bits(),
                        "seed {seed} wheel {i} θ^{j}"
                    );
                }
            }
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let (e1, _) = max_err(Method::Rk4 { step_s: 4e-3 });
        let (e2, _) = max_err(Method::Rk4 { step_s: 2e-3 });
        let ratio = e1 / e2;
        assert!(
            ratio > 12.0 && ratio < 20.0,
            "ratio {ratio} (expect ~16), {e1} {e2}"
        );
    }

    #[test]
    fn dopri5_meets_its_tolerance_and_dense_output_is_accurate() {
        for tol in [1e-5, 1e-7, 1e-9] {
            let (e, st) = max_err(Method::Dopri5 {
                tolerance: tol,
                max_step_s: 0.1,
                exact_output: false,
            });
            assert!(e < 50.0 * tol, "tol {tol}: err {e}");
            assert!(st.steps > 0 && st.rhs_evals == 6 * (st.steps + st.rejected) + 1);
        }
    }

    #[test]
    fn every_sample_is_delivered_once_in_order() {
        let o = Osc { w: 10.0, z: 0.05 };
        let grid = SampleGrid {
            t0: 0.0,
            dt: 1e-3,
            count: 1501,
        };
        for m in [Method::Rk4 { step_s: 3.5e-3 }, Method::DEFAULT] {
            let mut seen = vec![];
            integrate_sampled(
                &o,
                0.25,
                [1.0, 0.0],
                1.5,
                grid,
                m,
                &[1.0, 10.0],
                |_, _| Ok(()),
                |k, _, _, _| seen.push(k),
            )
            .unwrap();
            assert_eq!(seen, (250..1501).collect::<Vec<_>>(), "{m:?}");
        }
    }

    #[test]
    fn check_failure_stops_with_time() {
        let o = Osc { w: 10.0, z: 0.05 };
        let grid = SampleGrid {
            t0: 0.0,
            dt: 1e-3,
            count: 1001,
        };
        let r = integrate_sampled(
            &o,
            0.0,
            [1.0, 0.0],
            1.0,
            grid,
            Method::DEFAULT,
            &[1.0, 10.0],
            |t, _| {
                if t > 0.5 {
                    Err("boom".into())
                } else {
                    Ok(())
                }
            },
            |_, _, _, _| {},
        );
        match r {
            Err(IntegrationError::Check { time_s, reason }) => {
                assert!(time_s > 0.5 && time_s < 0.6);
                assert_eq!(reason, "boom");
            }
            other => panic!("{other:?}"),
        }
    }
}
