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

/// In-place radix-2 FFT (length a power of two).
pub(crate) fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (ang * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let (xr, xi) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - xr;
                im[b] = im[a] - xi;
                re[a] += xr;
                im[a] += xi;
            }
        }
        len <<= 1;
    }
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
    let peak = lp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let onset = lp.iter().position(|v| v.abs() > 0.2 * peak).unwrap_or(0);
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
            let mut p = 0.0;
            for (k, (r, i)) in re.iter().zip(&im).enumerate().take(n / 2).skip(1) {
                let f = k as f64 * df;
                if f >= lo && f < hi {
                    p += r * r + i * i;
                }
            }
            // Parseval: mean power over the window from the one-sided spectrum.
            (2.0 * p / (n as f64 * len as f64)).sqrt()
        })
        .collect();
    (bands, noise, nq)
}

/// 10 Hz low-pass and the onset index (first |a| > 20 % of the peak).
pub(crate) fn lowpassed_with_onset(a: &[f64], dt: f64) -> (Vec<f64>, usize) {
    let lp = criteria::gamma_rms::lowpass(a, dt, &GammaRmsSettings::default());
    let peak = lp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let onset = lp.iter().position(|v| v.abs() > 0.2 * peak).unwrap_or(0);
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
