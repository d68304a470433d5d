//! The report's shock criterion [R §III-3, eq. 7] (docs/model.md#gamma-rms):
//! `γRMS = max_t √(∫_t^{t+1 s} a² dt)`, the maximum 1-s moving RMS of the 10 Hz low-passed seat
//! acceleration, with a trapezoidal integral on the sample grid.

use super::filter::Cascade;

/// Settings of the γRMS processing (defaults: docs/model.md#gamma-rms).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GammaRmsSettings {
    /// Low-pass cut-off (Hz) [R §III-3 footnote]: 10.
    pub lowpass_hz: f64,
    /// Butterworth order, applied forward and backward (zero phase, docs/model.md#gamma-rms): 4.
    pub lowpass_order: usize,
    /// Moving window (s) [R eq. 7]: 1.
    pub window_s: f64,
}

impl Default for GammaRmsSettings {
    fn default() -> Self {
        GammaRmsSettings {
            lowpass_hz: 10.0,
            lowpass_order: 4,
            window_s: 1.0,
        }
    }
}

/// Result of the windowed-RMS search.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WindowMax {
    /// max over window start times of √(∫ a² dt) over the window (m/s²·√s / √s = m/s² for 1 s).
    pub value: f64,
    /// Start time of the maximising window, relative to the first sample (s).
    pub window_start_s: f64,
}

/// Maximum over all window positions of `√(∫_t^{t+T} a² dt / T)` (trapezoidal, windows on the
/// sample grid). For T = 1 s this is the report's γRMS. A record shorter than the window gives
/// the RMS over the whole record.
pub fn max_moving_rms(a: &[f64], dt_s: f64, window_s: f64) -> WindowMax {
    let n = a.len();
    if n < 2 {
        return WindowMax {
            value: a.first().map_or(0.0, |v| v.abs()),
            window_start_s: 0.0,
        };
    }
    let w = ((window_s / dt_s).round() as usize).clamp(1, n - 1);
    // Trapezoid over samples k..=k+w: Σ a_j² − (a_k² + a_{k+w}²)/2, with Σ a_j² kept as a
    // running sum (one sample in, one out per window position; no prefix array). The rounding
    // error of the running sum is ~n ε times the largest window sum, far below the 1e-6 of the
    // maximum the criterion needs (the same bound as prefix sums of the ~1e4 positive terms).
    let mut sum: f64 = a[..=w].iter().map(|v| v * v).sum();
    let mut best = f64::NEG_INFINITY;
    let mut best_k = 0;
    let mut head = a[0] * a[0];
    for k in 0..n - w {
        let tail = a[k + w] * a[k + w];
        let s = sum - 0.5 * (head + tail);
        if s > best {
            best = s;
            best_k = k;
        }
        if let Some(&next) = a.get(k + w + 1) {
            sum += next * next - head;
            head = a[k + 1] * a[k + 1];
        }
    }
    let t = w as f64 * dt_s;
    WindowMax {
        value: (best.max(0.0) * dt_s / t).sqrt(),
        window_start_s: best_k as f64 * dt_s,
    }
}

/// Low-pass filter the raw seat acceleration as docs/model.md#gamma-rms prescribes.
pub fn lowpass(raw: &[f64], dt_s: f64, s: &GammaRmsSettings) -> Vec<f64> {
    Cascade::butterworth_lowpass(s.lowpass_order, s.lowpass_hz, 1.0 / dt_s).filtfilt(raw)
}

/// [`lowpass`] in place: the record is overwritten with its filtered values (no copy).
pub fn lowpass_in_place(record: &mut [f64], dt_s: f64, s: &GammaRmsSettings) {
    Cascade::butterworth_lowpass(s.lowpass_order, s.lowpass_hz, 1.0 / dt_s)
        .filtfilt_in_place(record)
}

/// γRMS of a raw seat-acceleration record: low-pass, then the max 1-s moving RMS.
pub fn gamma_rms(raw: &[f64], dt_s: f64, s: &GammaRmsSettings) -> (f64, Vec<f64>) {
    let f = lowpass(raw, dt_s, s);
    (max_moving_rms(&f, dt_s, s.window_s).value, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_rms_is_amplitude_over_root_two() {
        let dt = 1e-3;
        let a: Vec<f64> = (0..5000)
            .map(|k| 3.0 * (2.0 * std::f64::consts::PI * 5.0 * k as f64 * dt).sin())
            .collect();
        let r = max_moving_rms(&a, dt, 1.0);
        assert!((r.value - 3.0 / 2f64.sqrt()).abs() < 1e-6, "{}", r.value);
    }

    #[test]
    fn finds_the_window_of_a_burst() {
        let dt = 1e-3;
        let mut a = vec![0.0; 6000];
        for v in a.iter_mut().skip(3000).take(500) {
            *v = 2.0;
        }
        let r = max_moving_rms(&a, dt, 1.0);
        // ∫ a² over the burst = 4 * 0.5 s = 2 (plus trapezoid ends) -> sqrt(2)
        assert!((r.value - 2f64.sqrt()).abs() < 2e-3, "{}", r.value);
        assert!(
            r.window_start_s > 2.49 && r.window_start_s <= 3.0,
            "{}",
            r.window_start_s
        );
    }

    /// A window longer than the record is the whole record (trapezoid RMS over it): a short
    /// run's γRMS and MTVV are its overall RMS, not an out-of-range read.
    #[test]
    fn a_window_longer_than_the_record_is_the_whole_record() {
        let dt = 1e-3;
        let a: Vec<f64> = (0..400).map(|k| 1.0 + (k as f64 * 0.05).sin()).collect();
        let t = (a.len() - 1) as f64 * dt;
        let energy: f64 = a
            .windows(2)
            .map(|p| 0.5 * (p[0] * p[0] + p[1] * p[1]) * dt)
            .sum();
        for window_s in [0.399, 1.0, 10.0] {
            let r = max_moving_rms(&a, dt, window_s);
            assert!(
                (r.value - (energy / t).sqrt()).abs() < 1e-12,
                "{window_s} s: {} vs {}",
                r.value,
                (energy / t).sqrt()
            );
            assert_eq!(r.window_start_s, 0.0);
        }
    }

    #[test]
    fn brute_force_agrees() {
        let dt = 1e-3;
        let a: Vec<f64> = (0..12000)
            .map(|k| ((k as f64) * 0.37).sin() * (k as f64 * 1e-3).cos())
            .collect();
        let fast = max_moving_rms(&a, dt, 1.0).value;
        let mut best: f64 = 0.0;
        for k in (0..a.len() - 1000).step_by(7) {
            let s: f64 = (k..k + 1000)
                .map(|j| 0.5 * (a[j] * a[j] + a[j + 1] * a[j + 1]) * dt)
                .sum();
            best = best.max(s.sqrt());
        }
        assert!(fast >= best - 1e-12 && fast - best < 1e-3, "{fast} {best}");
    }
}
