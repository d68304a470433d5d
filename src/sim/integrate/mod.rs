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
    /// The right-hand side f(t, y): the time derivative of the state `y` at time `t` (s).
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N];

    /// Switching functions: the right-hand side is smooth between their sign changes, and may
    /// have a kink or a jump where one changes sign. The adaptive integrator locates each
    /// crossing on the dense output and ends a step on it, so that no step straddles a kink.
    /// A value of exactly 0 means "not active" (never an event). Writes into `g`, returns how
    /// many were written; the default declares none.
    fn switches(&self, _t: f64, _y: &[f64; N], _g: &mut [f64; MAX_SWITCHES]) -> usize {
        0
    }

    /// Whether [`Self::rhs_switches`] is cheaper than [`Self::rhs`] and [`Self::switches`]
    /// apart. DOPRI5 then calls it for the last stage of every trial step (that stage is at
    /// the step's end, where the switching functions are wanted), rejected trials included;
    /// otherwise it calls `switches` only for the steps it accepts. Default false.
    const FUSED_SWITCHES: bool = false;

    /// The right-hand side and, into `g`, the switching functions at the same point: the two
    /// values [`Self::rhs`] and [`Self::switches`] give, and the count. Default: the two apart.
    fn rhs_switches(&self, t: f64, y: &[f64; N], g: &mut [f64; MAX_SWITCHES]) -> ([f64; N], usize) {
        let n = self.switches(t, y, g);
        (self.rhs(t, y), n)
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
    Rk4 {
        /// The fixed step (s).
        step_s: f64,
    },
    /// Dormand–Prince 5(4). `tolerance` is relative to the characteristic scale of each state
    /// component (see [`integrate`]); `max_step_s` caps the step. With `exact_output` the output
    /// derivative is the right-hand side at the interpolated state (one evaluation per sample);
    /// without, it is the derivative of the dense-output polynomial (no evaluation).
    Dopri5 {
        /// Error tolerance per step, relative to each state component's scale (default 1e-5).
        tolerance: f64,
        /// Largest step (s; default 0.05).
        max_step_s: f64,
        /// Output derivatives from the right-hand side (true) or the dense polynomial (false).
        exact_output: bool,
    },
}

impl Method {
    /// The production default, chosen by measurement (docs/lab/integrator.md, "Integrators compared").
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
    /// Time of sample 0 (s).
    pub t0: f64,
    /// Sample interval (s).
    pub dt: f64,
    /// Number of samples.
    pub count: usize,
}

impl SampleGrid {
    /// Time of sample `k` (s).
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
    /// Right-hand-side evaluations, output samples' evaluations included: the cost measure.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
    /// Steps rejected by the error control (DOPRI5), redone shorter.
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
    Check {
        /// End of the step whose state was rejected (s).
        time_s: f64,
        /// What the check found.
        reason: String,
    },
    /// The state became NaN or infinite.
    NonFinite {
        /// Where it happened (s).
        time_s: f64,
    },
    /// The adaptive step shrank below what the tolerance allows.
    StepTooSmall {
        /// Where the integrator stalled (s).
        time_s: f64,
        /// The step it had shrunk to (s).
        step_s: f64,
    },
}

/// `y + h Σ c_j k_j`, component-wise as one expression (vectorises; no re-loads per term).
macro_rules! comb {
    ($y:expr, $h:expr; $c0:expr, $k0:expr $(; $c:expr, $k:expr)*) => {{
        let y = &$y;
        let h = $h;
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = y[i] + h * ($c0 * $k0[i] $(+ $c * $k[i])*);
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

mod dense;
mod dopri5;
mod rk4;

pub use dense::Dense;
use dopri5::dopri5;
use rk4::rk4;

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
// Inlined so that a caller compiled for a wider vector unit (`sim::run`'s AVX2 path) compiles
// the integrator for it too.
#[inline(always)]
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

/// Integrate and call `on_sample(k, t, d, θ)` for every grid sample k (time t) in
/// `[t_start, t_end]`, with the dense output `d` of the accepted step it lies in and its θ on
/// that step: the caller evaluates as much of the state as it records ([`Dense::state_of`],
/// [`Dense::derivative_of`]). [`integrate_sampled`] is this with the whole state.
#[allow(clippy::too_many_arguments)]
// Inlined for the same reason as `integrate` (`sim::mast`'s AVX2 path).
#[inline(always)]
pub fn integrate_on_grid<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t_start: f64,
    y0: [f64; N],
    t_end: f64,
    grid: SampleGrid,
    method: Method,
    scale: &[f64; N],
    check: impl FnMut(f64, &[f64; N]) -> Result<(), String>,
    mut on_sample: impl FnMut(usize, f64, &Dense<N>, f64),
) -> Result<IntegrationStats, IntegrationError> {
    let mut k = grid.first_at_or_after(t_start);
    // A closure is compiled for the features of the function it is written in, not of the
    // one it is inlined into: forced inline, it is compiled with its caller's (AVX2 in a
    // run's vector path); left out of line, it stays baseline.
    integrate(
        sys,
        t_start,
        y0,
        t_end,
        method,
        scale,
        check,
        #[inline(always)]
        |d| {
            let t1 = d.t1();
            while k < grid.count {
                let ts = grid.time(k);
                if ts > t1 + 1e-12 * t1.abs().max(1.0) {
                    break;
                }
                let th = ((ts - d.t0) / d.h).clamp(0.0, 1.0);
                on_sample(k, ts, d, th);
                k += 1;
            }
        },
    )
}

/// Integrate and deliver uniformly spaced samples `on_sample(k, t, y, y')` for every grid
/// sample in `[t_start, t_end]`, with exact or interpolated derivatives per the method.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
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
    let mut extra = 0u64;
    let mut st = integrate_on_grid(
        sys,
        t_start,
        y0,
        t_end,
        grid,
        method,
        scale,
        check,
        |k, ts, d, th| {
            let y = d.state(th);
            let dy = if exact {
                extra += 1;
                sys.rhs(ts, &y)
            } else {
                d.derivative(th)
            };
            on_sample(k, ts, &y, &dy);
        },
    )?;
    st.rhs_evals += extra;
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
