//! Dormand–Prince 5(4) with step-size control, switching-function location on its dense output
//! and Hairer's C¹ 4th-order continuous extension (Hairer, Nørsett & Wanner, *Solving ODEs I*,
//! §II.5–6).

use super::{Dense, IntegrationError, IntegrationStats, OdeSystem, MAX_SWITCHES};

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

/// Switching functions per block of the crossing scan (a block's flags fit one `u16` bit:
/// [`MAX_SWITCHES`] / `BLOCK` ≤ 16).
const BLOCK: usize = 8;
const _: () = assert!(MAX_SWITCHES.div_ceil(BLOCK) <= 16);

#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn dopri5<const N: usize, S: OdeSystem<N>>(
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
        // With a fused system the switching functions at the step's end come with its last
        // stage (into g1; g0 keeps the step's start).
        let fused = S::FUSED_SWITCHES && ng > 0;
        let k7 = if fused {
            sys.rhs_switches(t1, &y1, g1).0
        } else {
            sys.rhs(t1, &y1)
        };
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
        // The controller's factor for an accepted step, computed here rather than where it is
        // used: the step's serial chain runs k7 → err → ln → exp → next h → next stages, and
        // written before the crossing scan, the dense output and the sampling, its latency
        // overlaps them (the same value: it depends on `ln_err` and `ln_facold` alone).
        let fac_accepted = (0.17 * ln_err - 0.04 * ln_facold).exp();
        if err <= 1.0 && ng > 0 && !landing {
            if !fused {
                sys.switches(t1, &y1, g1);
            }
            // Which blocks of functions crossed. No short-circuit: a branch-free pass over a
            // block vectorises; the root finder then looks inside the blocks that did. Past
            // `ng` both arrays hold the zeros they started with, which never cross.
            let mut blocks = 0u16;
            for b in 0..ng.div_ceil(BLOCK) {
                let r = b * BLOCK..(b + 1) * BLOCK;
                let c = g0[r.clone()]
                    .iter()
                    .zip(&g1[r])
                    .fold(false, |c, (a, b)| c | (a * b < 0.0));
                blocks |= u16::from(c) << b;
            }
            if blocks != 0 {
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
                let crossed_blocks = std::iter::successors(Some(blocks), |m| Some(m & (m - 1)))
                    .take_while(|&m| m != 0)
                    .map(|m| m.trailing_zeros() as usize);
                for j in crossed_blocks.flat_map(|b| b * BLOCK..((b + 1) * BLOCK).min(ng)) {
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
            let fac = (fac_accepted / 0.9).clamp(0.2, 10.0);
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
                if was_landing && !fused {
                    sys.switches(t, &y, g0);
                } else {
                    // g1 was evaluated at this very point: when the step was checked, or with
                    // its last stage.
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
