//! Spectral and time-domain views of a seat-acceleration trace: band RMS over a window aligned
//! on the first impact, the sensor noise from the quiet head of a trace, and the onset-aligned
//! 10 Hz low-passed signal the overlays and phase residuals use.

use crate::criteria::{self, GammaRmsSettings};

/// Frequency bands of the trace spectra (Hz).
pub const BANDS: [(f64, f64); 6] = [
    (0.5, 2.0),
    (2.0, 5.0),
    (5.0, 10.0),
    (10.0, 20.0),
    (20.0, 40.0),
    (40.0, 80.0),
];

/// Forward DFT in place, X_k = Σ_j x_j e^(−2πi jk/n), of the signal `re + i·im`.
///
/// By rustfft: the workflow transforms one trace per simulation (tens of thousands of
/// 4096-point transforms in a run), and the radix-2 loop this replaced spent most of its time in
/// the `sin_cos` of its twiddle factors (half of a shared-example run). Plans and scratch are
/// kept per thread, so the result does not depend on the thread that computes it.
pub(crate) fn fft(re: &mut [f64], im: &mut [f64]) {
    use rustfft::{num_complex::Complex, FftPlanner};
    use std::cell::RefCell;
    /// The signal and the plan's scratch.
    type Buffers = (Vec<Complex<f64>>, Vec<Complex<f64>>);
    thread_local! {
        static PLANNER: RefCell<FftPlanner<f64>> = RefCell::new(FftPlanner::new());
        static BUFFERS: RefCell<Buffers> = const { RefCell::new((Vec::new(), Vec::new())) };
    }
    debug_assert_eq!(re.len(), im.len());
    let n = re.len();
    if n < 2 {
        return;
    }
    let plan = PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n));
    BUFFERS.with(|b| {
        let (buf, scratch) = &mut *b.borrow_mut();
        buf.clear();
        buf.extend(re.iter().zip(im.iter()).map(|(&r, &i)| Complex::new(r, i)));
        scratch.resize(plan.get_inplace_scratch_len(), Complex::default());
        plan.process_with_scratch(buf, scratch);
        for ((r, i), c) in re.iter_mut().zip(im.iter_mut()).zip(buf.iter()) {
            *r = c.re;
            *i = c.im;
        }
    });
}

/// Spectral fingerprint of a trace: band RMS (m/s²) over a window aligned on the first impact
/// (the first time the 10 Hz low-passed signal exceeds 20 % of its peak: 0.3 s before to 3 s
/// after), plus the noise level estimated before that onset (the truck is still at rest there).
pub fn fingerprint(a: &[f64], dt: f64) -> (Vec<f64>, f64) {
    let (b, n, _) = fingerprint_quiet(a, dt);
    (b, n)
}

/// [`fingerprint`], with the number of quiet samples the noise estimate rests on.
pub fn fingerprint_quiet(a: &[f64], dt: f64) -> (Vec<f64>, f64, usize) {
    let lp = criteria::gamma_rms::lowpass(a, dt, &GammaRmsSettings::default());
    fingerprint_lowpassed(a, &lp, dt)
}

/// [`fingerprint_quiet`] of `a` whose 10 Hz low-passed signal `lp` (the γRMS criterion's,
/// [`criteria::gamma_rms::lowpass`] with the default settings) is already at hand: each
/// simulated run has it from its γRMS, and filtering it a second time was 6 % of a
/// discrepancy run (`perf record` on the shared example).
pub(crate) fn fingerprint_lowpassed(a: &[f64], lp: &[f64], dt: f64) -> (Vec<f64>, f64, usize) {
    debug_assert_eq!(a.len(), lp.len());
    let onset = onset(lp);
    let k0 = onset.saturating_sub((0.3 / dt) as usize);
    let nq = onset.saturating_sub((0.3 / dt) as usize).max(1);
    let quiet = &a[..nq];
    let m = quiet.iter().sum::<f64>() / quiet.len() as f64;
    let noise = (quiet.iter().map(|v| (v - m).powi(2)).sum::<f64>() / quiet.len() as f64).sqrt();
    let len = (3.3 / dt) as usize;
    let n = len.next_power_of_two();
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    for i in 0..len {
        if let Some(v) = a.get(k0 + i) {
            re[i] = *v;
        }
    }
    fft(&mut re, &mut im);
    let df = 1.0 / (n as f64 * dt);
    let bands = BANDS
        .iter()
        .map(|&(lo, hi)| {
            // Only the bins near the band are visited (the bands end at 80 Hz, a sixth of the
            // spectrum); the test on each is the same, so the sum is too.
            let first = ((lo / df).floor() as usize).saturating_sub(1).max(1);
            let last = ((hi / df).ceil() as usize + 1).min(n / 2);
            let mut p = 0.0;
            for k in first..last {
                let f = k as f64 * df;
                if f >= lo && f < hi {
                    p += re[k] * re[k] + im[k] * im[k];
                }
            }
            // Parseval: mean power over the window from the one-sided spectrum.
            (2.0 * p / (n as f64 * len as f64)).sqrt()
        })
        .collect();
    (bands, noise, nq)
}

/// The onset of a 10 Hz low-passed signal: its first sample above 20 % of its peak in absolute
/// value (0 if none). The fingerprint's window and the overlays' alignment share this rule.
fn onset(lp: &[f64]) -> usize {
    let peak = lp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    lp.iter().position(|v| v.abs() > 0.2 * peak).unwrap_or(0)
}

/// 10 Hz low-pass and the onset index (first |a| > 20 % of the peak).
pub(crate) fn lowpassed_with_onset(a: &[f64], dt: f64) -> (Vec<f64>, usize) {
    let lp = criteria::gamma_rms::lowpass(a, dt, &GammaRmsSettings::default());
    let onset = onset(&lp);
    (lp, onset)
}

/// Value of an onset-aligned low-passed signal at time `t` after the onset (linear
/// interpolation, 0 outside).
pub(crate) fn at(lp: &[f64], onset: usize, dt: f64, t: f64) -> f64 {
    let x = onset as f64 + t / dt;
    if x < 0.0 || x >= (lp.len() - 1) as f64 {
        return 0.0;
    }
    let i = x.floor() as usize;
    let f = x - i as f64;
    lp[i] * (1.0 - f) + lp[i + 1] * f
}

#[cfg(test)]
mod tests {
    use super::fft;

    /// The transform against the DFT's definition, summed directly, on an irregular complex
    /// signal of a power-of-two length and of another length.
    #[test]
    fn fft_is_the_discrete_fourier_transform() {
        for n in [16usize, 4096, 12] {
            let x: Vec<(f64, f64)> = (0..n)
                .map(|j| {
                    let t = j as f64;
                    (
                        (0.7 * t).sin() + 0.1 * t,
                        (1.3 * t).cos() - 0.05 * t * t / n as f64,
                    )
                })
                .collect();
            let (mut re, mut im): (Vec<f64>, Vec<f64>) = x.iter().copied().unzip();
            fft(&mut re, &mut im);
            let scale = x.iter().map(|(a, b)| a.abs() + b.abs()).sum::<f64>();
            for k in [0, 1, n / 3, n / 2, n - 1] {
                let (mut sr, mut si) = (0.0, 0.0);
                for (j, &(a, b)) in x.iter().enumerate() {
                    let ang = -2.0 * std::f64::consts::PI * ((j * k) % n) as f64 / n as f64;
                    let (s, c) = ang.sin_cos();
                    sr += a * c - b * s;
                    si += a * s + b * c;
                }
                assert!(
                    (re[k] - sr).abs() < 1e-12 * scale && (im[k] - si).abs() < 1e-12 * scale,
                    "n = {n}, k = {k}: ({}, {}) against ({sr}, {si})",
                    re[k],
                    im[k]
                );
            }
        }
    }
}
