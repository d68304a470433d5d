//! Digital filters: second-order sections, the bilinear transform with prewarping, Butterworth
//! low-pass design and zero-phase (forward-backward) filtering.

use std::f64::consts::PI;

/// A second-order section `H(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`, run in
/// transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator coefficients b0, b1, b2.
    pub b: [f64; 3],
    /// Denominator coefficients a1, a2 (a0 = 1).
    pub a: [f64; 2],
}

impl Biquad {
    /// Bilinear transform of the analog section `(n2 s² + n1 s + n0) / (d2 s² + d1 s + d0)` at
    /// sample rate `fs`, prewarped so that the digital response equals the analog one exactly at
    /// `prewarp_hz` (which should be the section's characteristic frequency).
    pub fn bilinear(num: [f64; 3], den: [f64; 3], fs: f64, prewarp_hz: f64) -> Biquad {
        let [n0, n1, n2] = num;
        let [d0, d1, d2] = den;
        let wp = 2.0 * PI * prewarp_hz;
        // s = k (1 − z⁻¹)/(1 + z⁻¹), k = wp / tan(wp / (2 fs)) (k = 2 fs without prewarping).
        let k = wp / (wp / (2.0 * fs)).tan();
        let k2 = k * k;
        let b0 = n2 * k2 + n1 * k + n0;
        let b1 = 2.0 * (n0 - n2 * k2);
        let b2 = n2 * k2 - n1 * k + n0;
        let a0 = d2 * k2 + d1 * k + d0;
        let a1 = 2.0 * (d0 - d2 * k2);
        let a2 = d2 * k2 - d1 * k + d0;
        Biquad {
            b: [b0 / a0, b1 / a0, b2 / a0],
            a: [a1 / a0, a2 / a0],
        }
    }

    /// Complex gain |H(e^{jωT})| at `f_hz`.
    pub fn gain(&self, f_hz: f64, fs: f64) -> f64 {
        let w = 2.0 * PI * f_hz / fs;
        let (c1, s1) = (w.cos(), -w.sin());
        let (c2, s2) = ((2.0 * w).cos(), -(2.0 * w).sin());
        let nr = self.b[0] + self.b[1] * c1 + self.b[2] * c2;
        let ni = self.b[1] * s1 + self.b[2] * s2;
        let dr = 1.0 + self.a[0] * c1 + self.a[1] * c2;
        let di = self.a[0] * s1 + self.a[1] * s2;
        ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt()
    }

    /// DC gain.
    pub fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }

    /// State (z1, z2) at steady state for a constant input `x0`.
    #[inline(always)]
    fn steady_state(&self, x0: f64) -> [f64; 2] {
        let yss = self.dc_gain() * x0;
        let z2 = self.b[2] * x0 - self.a[1] * yss;
        [self.b[1] * x0 - self.a[0] * yss + z2, z2]
    }

    /// One sample through the section.
    #[inline(always)]
    fn step(&self, z: &mut [f64; 2], x: f64) -> f64 {
        let y = self.b[0] * x + z[0];
        z[0] = self.b[1] * x - self.a[0] * y + z[1];
        z[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Whether the numerator is `b0 (1 + 2 z⁻¹ + z⁻²)`, exactly: the form of every low-pass
    /// section of [`Cascade::butterworth_lowpass`] (the bilinear transform of `n0 / D(s)`
    /// gives `b1 = 2 n0 / a0` and `b0 = b2 = n0 / a0`, and doubling is exact).
    #[inline(always)]
    fn is_lowpass_form(&self) -> bool {
        self.b[1] == 2.0 * self.b[0] && self.b[2] == self.b[0]
    }

    /// [`Self::step`] for a section of the low-pass form: `b1 x = 2 (b0 x)` and `b2 x = b0 x`
    /// exactly (doubling a double is exact, outside the subnormal range), so one product
    /// replaces three and the result is the same bits.
    #[inline(always)]
    fn step_lowpass(&self, z: &mut [f64; 2], x: f64) -> f64 {
        let bx = self.b[0] * x;
        let y = bx + z[0];
        z[0] = 2.0 * bx - self.a[0] * y + z[1];
        z[1] = bx - self.a[1] * y;
        y
    }

    /// Filter in place, starting from the steady state of a constant input `x0`.
    #[inline]
    pub fn run(&self, x: &mut [f64], x0: f64) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let yss = self.dc_gain() * x0;
        let mut z2 = b2 * x0 - a2 * yss;
        let mut z1 = b1 * x0 - a1 * yss + z2;
        for v in x.iter_mut() {
            let xi = *v;
            let yi = b0 * xi + z1;
            z1 = b1 * xi - a1 * yi + z2;
            z2 = b2 * xi - a2 * yi;
            *v = yi;
        }
    }
}

/// A cascade of second-order sections.
#[derive(Debug, Clone, PartialEq)]
pub struct Cascade {
    /// The sections, applied in order.
    pub sections: Vec<Biquad>,
    /// Sample rate the sections were designed for (Hz).
    pub sample_rate_hz: f64,
}

impl Cascade {
    /// Butterworth low-pass of even `order` at `cutoff_hz`, by the prewarped bilinear transform
    /// (the same design as SciPy's `butter(order, cutoff, fs=fs)`).
    pub fn butterworth_lowpass(order: usize, cutoff_hz: f64, fs: f64) -> Cascade {
        assert!(order >= 2 && order % 2 == 0, "even Butterworth orders only");
        let wc = 2.0 * PI * cutoff_hz;
        let sections = (0..order / 2)
            .map(|k| {
                // Pole pair at angle θ_k from the negative real axis: s² + 2 cos θ wc s + wc².
                let theta = PI * (2 * k + 1) as f64 / (2 * order) as f64;
                Biquad::bilinear(
                    [wc * wc, 0.0, 0.0],
                    [wc * wc, 2.0 * theta.cos() * wc, 1.0],
                    fs,
                    cutoff_hz,
                )
            })
            .collect();
        Cascade {
            sections,
            sample_rate_hz: fs,
        }
    }

    /// Magnitude of the cascade's frequency response at `f_hz` (Hz): the product of its sections'.
    pub fn gain(&self, f_hz: f64) -> f64 {
        self.sections
            .iter()
            .map(|s| s.gain(f_hz, self.sample_rate_hz))
            .product()
    }

    /// Causal filtering in place, from the steady state of the first sample. Two sections are
    /// run in one pass (their recursions are independent chains the CPU overlaps).
    pub fn filter(&self, x: &mut [f64]) {
        self.pass(&mut [x], false);
    }

    /// One causal pass over the concatenation of `segs` (or over it reversed: last sample
    /// first), in place, from the steady state of the first sample it sees.
    fn pass(&self, segs: &mut [&mut [f64]], reverse: bool) {
        let x0 = if reverse {
            segs.iter().rev().find_map(|s| s.last())
        } else {
            segs.iter().find_map(|s| s.first())
        };
        let mut dc = x0.copied().unwrap_or(0.0);
        let mut pairs = self.sections.chunks_exact(2);
        for pair in &mut pairs {
            let (p, q) = (&pair[0], &pair[1]);
            let (s1, s2) = (dc, dc * p.dc_gain());
            dc = s2 * q.dc_gain();
            let mut zp = p.steady_state(s1);
            let mut zq = q.steady_state(s2);
            if p.is_lowpass_form() && q.is_lowpass_form() {
                each_sample(segs, reverse, |v| {
                    let u = p.step_lowpass(&mut zp, *v);
                    *v = q.step_lowpass(&mut zq, u);
                });
            } else {
                each_sample(segs, reverse, |v| {
                    let u = p.step(&mut zp, *v);
                    *v = q.step(&mut zq, u);
                });
            }
        }
        for s in pairs.remainder() {
            let mut z = s.steady_state(dc);
            dc *= s.dc_gain();
            each_sample(segs, reverse, |v| *v = s.step(&mut z, *v));
        }
    }

    /// Zero-phase filtering (forward, then backward), with odd extension at both ends over
    /// `3 × (2 × sections + 1)` samples and steady-state initial conditions, as SciPy's
    /// `sosfiltfilt` does, so that a signal that does not start or end at zero is not ringing.
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        self.filtfilt_in_place(&mut y);
        y
    }

    /// [`Self::filtfilt`] in place, with no copy of the record: the two extensions live in
    /// small buffers of their own, and the front one is not filtered backward, since the
    /// backward pass reaches it last and its outputs are dropped. The same operations in the
    /// same order as on one extended buffer, so the same bits.
    pub fn filtfilt_in_place(&self, x: &mut [f64]) {
        let n = x.len();
        if n == 0 {
            return;
        }
        let pad = (3 * (2 * self.sections.len() + 1)).min(n - 1);
        let mut front: Vec<f64> = (1..=pad).rev().map(|i| 2.0 * x[0] - x[i]).collect();
        let mut back: Vec<f64> = (1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]).collect();
        self.pass(&mut [&mut front, x, &mut back], false);
        self.pass(&mut [x, &mut back], true);
    }
}

/// Apply `step` to every sample of the concatenation of `segs`, in order or reversed.
#[inline(always)]
fn each_sample(segs: &mut [&mut [f64]], reverse: bool, mut step: impl FnMut(&mut f64)) {
    if reverse {
        for s in segs.iter_mut().rev() {
            s.iter_mut().rev().for_each(&mut step);
        }
    } else {
        for s in segs.iter_mut() {
            s.iter_mut().for_each(&mut step);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn butterworth_has_its_textbook_magnitude() {
        let c = Cascade::butterworth_lowpass(4, 10.0, 1000.0);
        assert!((c.gain(0.0) - 1.0).abs() < 1e-12);
        assert!((c.gain(10.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        // Analog |H| = 1/sqrt(1 + (f/fc)^8) at the prewarped frequency.
        for f in [2.0, 5.0, 20.0, 40.0] {
            let fa = 1000.0 / PI * (PI * f / 1000.0).tan();
            let fca = 1000.0 / PI * (PI * 10.0 / 1000.0).tan();
            let exact = 1.0 / (1.0 + (fa / fca).powi(8)).sqrt();
            assert!((c.gain(f) - exact).abs() < 1e-10, "{f}");
        }
    }

    #[test]
    fn scipy_butter_coefficients() {
        // scipy.signal.butter(4, 10, fs=1000, output='sos') (SciPy 1.x), first section b0 and
        // the denominators of both sections.
        let c = Cascade::butterworth_lowpass(4, 10.0, 1000.0);
        let mut num = 1.0;
        for s in &c.sections {
            num *= s.b[0];
        }
        assert!((num - 8.984861463970648e-07).abs() < 1e-15, "{num}");
        let mut a: Vec<[f64; 2]> = c.sections.iter().map(|s| s.a).collect();
        a.sort_by(|x, y| x[1].total_cmp(&y[1]));
        assert!(
            (a[0][0] + 1.88660958).abs() < 1e-8 && (a[0][1] - 0.890339736).abs() < 1e-8,
            "{a:?}"
        );
        assert!(
            (a[1][0] + 1.94921596).abs() < 1e-8 && (a[1][1] - 0.953069895).abs() < 1e-8,
            "{a:?}"
        );
    }

    /// The in-place zero-phase filter (extensions in their own buffers, one product per
    /// low-pass step) gives the bits of the textbook form: one extended buffer, each section
    /// run alone with the three-product step, forward then backward, the extensions dropped.
    #[test]
    fn in_place_filtfilt_equals_the_extended_buffer() {
        let c = Cascade::butterworth_lowpass(4, 10.0, 1000.0);
        assert!(c.sections.iter().all(Biquad::is_lowpass_form));
        let reference = |x: &[f64]| -> Vec<f64> {
            let n = x.len();
            let pad = (3 * (2 * c.sections.len() + 1)).min(n - 1);
            let mut ext: Vec<f64> = (1..=pad).rev().map(|i| 2.0 * x[0] - x[i]).collect();
            ext.extend_from_slice(x);
            ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
            for reverse in [false, true] {
                let mut dc = if reverse { ext[ext.len() - 1] } else { ext[0] };
                for s in &c.sections {
                    let mut z = s.steady_state(dc);
                    dc *= s.dc_gain();
                    if reverse {
                        ext.iter_mut().rev().for_each(|v| *v = s.step(&mut z, *v));
                    } else {
                        ext.iter_mut().for_each(|v| *v = s.step(&mut z, *v));
                    }
                }
            }
            ext[pad..pad + n].to_vec()
        };
        for n in [1, 2, 5, 16, 17, 300, 4001] {
            let x: Vec<f64> = (0..n)
                .map(|k| (k as f64 * 0.37).sin() * 3.0 + 0.5 * (k % 7) as f64 - 1.0)
                .collect();
            let got = c.filtfilt(&x);
            let want = reference(&x);
            assert_eq!(got.len(), n);
            for (k, (a, b)) in got.iter().zip(&want).enumerate() {
                assert_eq!(a.to_bits(), b.to_bits(), "n = {n}, sample {k}: {a} vs {b}");
            }
        }
        // A section not of the low-pass form takes the general step.
        let hp = Biquad::bilinear([0.0, 0.0, 1.0], [1.0, 1.4, 1.0], 1000.0, 10.0);
        assert!(!hp.is_lowpass_form());
    }

    #[test]
    fn filtfilt_is_zero_phase_and_squares_the_gain() {
        let fs = 1000.0;
        let c = Cascade::butterworth_lowpass(4, 10.0, fs);
        let f = 8.0;
        let x: Vec<f64> = (0..8000)
            .map(|k| (2.0 * PI * f * k as f64 / fs).sin())
            .collect();
        let y = c.filtfilt(&x);
        let g = c.gain(f).powi(2);
        for k in 3000..5000 {
            assert!(
                (y[k] - g * x[k]).abs() < 1e-6,
                "{k}: {} vs {}",
                y[k],
                g * x[k]
            );
        }
    }
}
