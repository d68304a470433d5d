//! Per-run speeds and time alignment from the traces: the driver holds the speed
//! only "as much as possible" (report §III-1), so a run's speed is not its nominal one.
//!
//! A run's front and rear axles cross the obstacle one wheelbase apart in distance
//! ([`crate::vehicle::Vehicle::wheelbase_m`], 1.675 m, docs/model.md#vehicle; one obstacle per γRMS
//! run (docs/model.md#obstacle), [`crate::road::Course::single_obstacle`]), so the two impacts of a
//! trace lie `wheelbase / v` apart in time and the actual speed `v` is in the trace. It is found by
//! cross-correlating the trace with the base model's simulated response over a grid of speeds
//! around the nominal one, in a band ([`BAND_HZ`]) above the body modes: there the response
//! is the prints' entry and exit transients, whose times are the track geometry, and only at
//! the right speed do both axles' transients line up at one lag. The lag at that speed aligns
//! the trace's arbitrary time origin on the simulation's (t = 0: front wheel centres
//! `run_in_m` before the obstacle, docs/model.md#obstacle).
//!
//! The correlation still sees the base model's waveform: a hidden effect that reshapes the
//! transients (a mount resonance, a stiffness error) can bias a run's speed by a few tenths of
//! a per cent, and a few runs lock on a neighbouring correlation peak (errors of 1–5 %). The
//! test (tests/discrepancy_align.rs) states the tolerances measured on generated sets.

use rayon::prelude::*;
use serde::Serialize;

use super::measured::Trace;
use super::spectra::{fft, lowpassed_with_onset};
use crate::error::SimError;
use crate::limits;
use crate::road::Course;
use crate::sim::SimParams;
use crate::truck::Truck;

/// Largest speed deviation searched (fraction of the nominal speed): a driver holds the nominal
/// speed within a few per cent ([`limits::SPEED_JITTER`]'s reason).
pub const SEARCH_HALF_WIDTH: f64 = 0.08;

/// One run's speed and alignment, as estimated from its trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSpeed {
    /// The trace file (`traces/<name>`).
    pub trace: String,
    pub nominal_speed_kmh: f64,
    /// The speed the workflow simulates this run at: the estimate, or the nominal speed when
    /// the estimate failed (`estimated` false).
    pub speed_kmh: f64,
    /// Whether `speed_kmh` is the trace's estimate (false: the estimate lay beyond
    /// ±[`SEARCH_HALF_WIDTH`] of nominal).
    pub estimated: bool,
    /// Whether the workflow's final fit uses `speed_kmh` for this run (an estimate, with
    /// [`super::Options::run_speeds`] not [`super::RunSpeeds::Nominal`]); else the nominal speed.
    pub used: bool,
    /// The model the trace was correlated with: `"base model"`, or the fitted model of the
    /// first pass (`"fitted: <effects>"`), whose transients are the data's when it is right.
    pub against: String,
    /// The estimate against the base model (the first pass; equal to `speed_kmh` there).
    pub base_model_speed_kmh: f64,
    /// Normalised peak cross-correlation of the trace with that model's response at
    /// `speed_kmh` (1: the same waveform up to a factor).
    pub correlation: f64,
    /// Simulations this estimate ran (its cost).
    pub simulations: usize,
    /// Trace time (in the trace file's own `time_s`) of the simulation's t = 0.
    pub offset_s: f64,
    /// The same offset by the onset rule the spectral windows use (first time the 10 Hz
    /// low-passed signal exceeds 20 % of its peak, measured against simulated), minus
    /// `offset_s`: a check of the onset alignment (s).
    pub onset_minus_xcorr_s: f64,
}

/// The band the speed estimate correlates in (Hz): the wheels' impact transients, above the
/// body modes (heave and pitch at 2–6 Hz [R §IV]) that a hidden mast mode or stiffness error
/// reshapes most, below the bands where sensor noise dominates.
pub const BAND_HZ: (f64, f64) = (10.0, 40.0);

/// Band weight of frequency bin `k` of an `n`-point spectrum at step `dt` (the square of a
/// raised-cosine band-pass with 2-Hz flanks: the filter applied to both signals).
fn band_weight(k: usize, n: usize, dt: f64) -> f64 {
    let kk = if k <= n / 2 { k } else { n - k };
    let f = kk as f64 / (n as f64 * dt);
    let (lo, hi) = BAND_HZ;
    let edge = 2.0;
    let m = if f < lo - edge || f > hi + edge {
        0.0
    } else if f < lo {
        0.5 - 0.5 * (std::f64::consts::PI * (f - lo + edge) / edge).cos()
    } else if f > hi {
        0.5 + 0.5 * (std::f64::consts::PI * (f - hi) / edge).cos()
    } else {
        1.0
    };
    m * m
}

/// Peak of the band-passed cross-correlation of `x` (its spectrum `xf`, padded length `n`)
/// with `s`: (lag in samples of `s`'s start in `x`, sub-sample refined; the peak normalised by
/// both band-passed norms).
fn xcorr_peak(xf: &(Vec<f64>, Vec<f64>), n: usize, s: &[f64], dt: f64) -> (f64, f64) {
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    re[..s.len()].copy_from_slice(s);
    fft(&mut re, &mut im);
    let (mut es, mut ex) = (0.0, 0.0);
    // R = X · conj(S) · W; the inverse FFT by conjugation: ifft(R) = conj(fft(conj(R))) / n.
    for k in 0..n {
        let w = band_weight(k, n, dt);
        let (a, b) = (xf.0[k], xf.1[k]);
        let (c, d) = (re[k], -im[k]);
        es += (c * c + d * d) * w;
        ex += (a * a + b * b) * w;
        re[k] = (a * c - b * d) * w;
        im[k] = -(a * d + b * c) * w;
    }
    fft(&mut re, &mut im);
    let norm = (es * ex).sqrt().max(1e-300);
    let (mut best, mut kbest) = (f64::NEG_INFINITY, 0usize);
    for (k, &r) in re.iter().enumerate() {
        if r > best {
            best = r;
            kbest = k;
        }
    }
    // Parabolic refinement of the peak between its neighbours (circular indices).
    let (rm, rp) = (re[(kbest + n - 1) % n], re[(kbest + 1) % n]);
    let den = rm - 2.0 * best + rp;
    let frac = if den < 0.0 {
        (0.5 * (rm - rp) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    let lag = if kbest > n / 2 {
        kbest as f64 - n as f64
    } else {
        kbest as f64
    };
    // Parseval: Σ x y = (1/n) Σ X conj(Y); the norms carry the same 1/n each.
    (lag + frac, best / norm)
}

/// Estimate one run's speed and alignment against `base` (the set's base model, or the model
/// fitted to it: `against` names it).
///
/// The trace is cross-correlated, in the band [`BAND_HZ`], with the base model's response at
/// speeds within ±[`SEARCH_HALF_WIDTH`] of nominal (1 % steps, then 0.2 % steps around the
/// best, then a parabola through the best three): in that band the response is the wheels'
/// impact transients, whose timing is the geometry (entry and exit of each print, the axles one
/// wheelbase apart), so the correlation peaks where both axles' transients line up at one lag.
/// The lag at the chosen speed aligns the record.
pub fn estimate(base: &Truck, trace: &Trace, against: &str) -> Result<RunSpeed, SimError> {
    let eq = base.equilibrium()?;
    let dt = trace.dt_s;
    let p = SimParams {
        contact_stats: false,
        sample_rate_hz: 1.0 / dt,
        ..Default::default()
    };
    let v0 = trace.speed_kmh;
    let course = Course::single_obstacle();
    let sim = |v: f64| -> Result<Vec<f64>, SimError> {
        Ok(base.simulate(&course, v, &eq, &p)?.seat_accel_ms2)
    };
    let (coarse_step, fine_step) = (0.01, 0.002);
    let v_lo = (v0 * (1.0 - SEARCH_HALF_WIDTH - 2.0 * fine_step)).max(limits::SPEED_KMH.lo);
    let v_hi = (v0 * (1.0 + SEARCH_HALF_WIDTH + 2.0 * fine_step)).min(limits::SPEED_KMH.hi);
    let (xf, n) = spectrum(base, trace, &course, v_lo);
    let score = |v: f64| -> Result<(f64, f64, f64), SimError> {
        let (lag, c) = xcorr_peak(&xf, n, &sim(v)?, dt);
        Ok((v, lag, c))
    };
    let grid = |centre: f64, half: f64, step: f64| -> Vec<f64> {
        let m = (half / step).round() as i64;
        (-m..=m)
            .map(|k| v0 * (centre + k as f64 * step))
            .filter(|v| (v_lo..=v_hi).contains(v))
            .collect()
    };
    let scored = |vs: Vec<f64>| -> Result<Vec<(f64, f64, f64)>, SimError> {
        vs.into_iter().map(score).collect()
    };
    let best = |xs: &[(f64, f64, f64)]| -> usize {
        (0..xs.len())
            .max_by(|&a, &b| xs[a].2.total_cmp(&xs[b].2))
            .expect("a grid of at least one speed")
    };
    let coarse = scored(grid(1.0, SEARCH_HALF_WIDTH, coarse_step))?;
    let ib = best(&coarse);
    let on_edge = ib == 0 || ib + 1 == coarse.len();
    let fine = scored(grid(coarse[ib].0 / v0, coarse_step, fine_step))?;
    let jb = best(&fine);
    let mut v_hat = fine[jb].0;
    if jb > 0 && jb + 1 < fine.len() {
        let (c0, c1, c2) = (fine[jb - 1].2, fine[jb].2, fine[jb + 1].2);
        let den = c0 - 2.0 * c1 + c2;
        if den < 0.0 {
            v_hat += (0.5 * (c0 - c2) / den).clamp(-0.5, 0.5) * (fine[jb + 1].0 - fine[jb].0);
        }
    }
    let estimated = !on_edge && fine[jb].2 > 0.0;
    let v = if estimated { v_hat } else { v0 };
    let s = sim(v)?;
    let (lag, c) = xcorr_peak(&xf, n, &s, dt);
    let offset_s = trace.t0_s + lag * dt;
    // The onset rule: first |low-passed| > 20 % of the peak, in both signals.
    let (_, om) = lowpassed_with_onset(&trace.accel_ms2, dt);
    let (_, os) = lowpassed_with_onset(&s, dt);
    let onset_offset_s = trace.t0_s + (om as f64 - os as f64) * dt;
    Ok(RunSpeed {
        trace: trace.file.clone(),
        nominal_speed_kmh: v0,
        speed_kmh: v,
        estimated,
        used: false,
        against: against.to_string(),
        base_model_speed_kmh: v,
        correlation: c,
        simulations: coarse.len() + fine.len() + 1,
        offset_s,
        onset_minus_xcorr_s: onset_offset_s - offset_s,
    })
}

/// The trace's spectrum (mean removed), zero-padded to hold a simulation as slow as `v_lo`
/// beside it, and the padded length.
fn spectrum(
    base: &Truck,
    trace: &Trace,
    course: &Course,
    v_lo: f64,
) -> ((Vec<f64>, Vec<f64>), usize) {
    let longest = course.duration_s(v_lo / 3.6, base.vehicle.wheelbase_m) / trace.dt_s;
    let n = (trace.accel_ms2.len() + longest.ceil() as usize + 2).next_power_of_two();
    let mean = trace.accel_ms2.iter().sum::<f64>() / trace.accel_ms2.len() as f64;
    let mut xr = vec![0.0; n];
    let mut xi = vec![0.0; n];
    for (k, a) in trace.accel_ms2.iter().enumerate() {
        xr[k] = a - mean;
    }
    fft(&mut xr, &mut xi);
    ((xr, xi), n)
}

/// A trace whose speed, as the trace itself shows it, differs from its file name's by more
/// than this fraction is named in a warning ([`file_speed_warnings`]). It is the estimate's
/// own search half-width: on the shipped example (examples/measured/stiffer-tires, actual
/// speeds within about 1 % of nominal) the estimates lie within 4.2 % of the file-name speeds
/// against the base model (two 6 km/h runs locked on a neighbouring peak) and within 2.2 %
/// against the fitted model, so 8 % is about twice the largest deviation a correctly named
/// trace showed, and below the 9–50 % between neighbouring speeds of a 2–15 km/h set.
pub const FILE_SPEED_TOLERANCE: f64 = SEARCH_HALF_WIDTH;

/// A run whose estimate correlates less than this with the model is searched again over the
/// whole speed range ([`file_speed_warnings`]): the estimate can settle on a spurious interior
/// peak near a wrong file-name speed. The shipped example's correctly named traces correlate
/// at 0.83–0.85 (2 km/h, where the impacts are weakest) and 0.97–1.00 above; its traces given
/// another run's name, 0.58–0.62.
pub const SEARCH_AGAIN_BELOW: f64 = 0.9;

/// The speed a trace implies, searched over `[lo_kmh, hi_kmh]` rather than around its
/// file-name speed: the base model's response at speeds 2 % apart, the best correlation
/// refined by [`estimate`] around it. `None` when no speed of the range correlates.
pub fn implied_speed(
    base: &Truck,
    trace: &Trace,
    lo_kmh: f64,
    hi_kmh: f64,
) -> Result<Option<RunSpeed>, SimError> {
    let eq = base.equilibrium()?;
    let p = SimParams {
        contact_stats: false,
        sample_rate_hz: 1.0 / trace.dt_s,
        ..Default::default()
    };
    let course = Course::single_obstacle();
    let lo = lo_kmh.max(limits::SPEED_KMH.lo);
    let hi = hi_kmh.min(limits::SPEED_KMH.hi);
    let (xf, n) = spectrum(base, trace, &course, lo);
    let steps = ((hi / lo).ln() / 1.02f64.ln()).ceil().max(0.0) as usize;
    let grid: Vec<f64> = (0..=steps)
        .map(|k| lo * 1.02f64.powi(k as i32))
        .filter(|v| *v <= hi)
        .collect();
    let scores = grid
        .par_iter()
        .map(|&v| {
            let s = base.simulate(&course, v, &eq, &p)?.seat_accel_ms2;
            Ok((v, xcorr_peak(&xf, n, &s, trace.dt_s).1))
        })
        .collect::<Result<Vec<(f64, f64)>, SimError>>()?;
    let Some(&(v, c)) = scores.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
        return Ok(None);
    };
    if c <= 0.0 {
        return Ok(None);
    }
    let at = Trace {
        speed_kmh: v,
        ..trace.clone()
    };
    let r = estimate(base, &at, "base model")?;
    Ok(Some(if r.estimated {
        r
    } else {
        RunSpeed {
            speed_kmh: v,
            correlation: c,
            ..r
        }
    }))
}

/// Warnings for the traces whose speed is not their file name's (a file named after another
/// run, two names swapped): each run whose estimate in `runs` (one per trace, in order) found
/// no speed within [`FILE_SPEED_TOLERANCE`] of the file-name speed, or correlates below
/// [`SEARCH_AGAIN_BELOW`], is searched over the set's whole speed range ([`implied_speed`]),
/// and named when the speed it implies lies beyond the tolerance and correlates better than
/// the estimate did. Well-correlated, correctly named traces cost nothing more.
pub fn file_speed_warnings(
    base: &Truck,
    traces: &[Trace],
    runs: &[RunSpeed],
) -> Result<Vec<String>, SimError> {
    let speeds = traces.iter().map(|t| t.speed_kmh);
    let lo = speeds.clone().fold(f64::INFINITY, f64::min) * (1.0 - 2.0 * FILE_SPEED_TOLERANCE);
    let hi = speeds.fold(0.0, f64::max) * (1.0 + 2.0 * FILE_SPEED_TOLERANCE);
    let off = |v: f64, nominal: f64| (v / nominal - 1.0).abs() > FILE_SPEED_TOLERANCE;
    let mut out = vec![];
    for (t, r) in traces.iter().zip(runs) {
        if r.estimated && !off(r.speed_kmh, t.speed_kmh) && r.correlation >= SEARCH_AGAIN_BELOW {
            continue;
        }
        let Some(i) = implied_speed(base, t, lo, hi)? else {
            continue;
        };
        if off(i.speed_kmh, t.speed_kmh) && i.correlation > r.correlation {
            out.push(format!(
                "traces/{}: its file name says {} km/h, but the trace implies {:.2} km/h (the \
                 impacts of the front and rear axles, one wheelbase apart, line up with the \
                 model's at that speed: correlation {:.3}, against {:.3} within ±{:.0} % of {} km/h): \
                 is the file named after another run? It is analysed at {} km/h",
                t.file,
                t.speed_kmh,
                i.speed_kmh,
                i.correlation,
                r.correlation,
                100.0 * FILE_SPEED_TOLERANCE,
                t.speed_kmh,
                t.speed_kmh
            ));
        }
    }
    Ok(out)
}

/// [`estimate`] for every trace, in parallel, in the traces' order.
pub fn estimate_all(
    base: &Truck,
    traces: &[Trace],
    against: &str,
) -> Result<Vec<RunSpeed>, SimError> {
    traces
        .par_iter()
        .with_max_len(1)
        .map(|t| estimate(base, t, against))
        .collect()
}
