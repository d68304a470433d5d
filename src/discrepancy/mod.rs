//! The model-discrepancy workflow: compare a measurement set with the base model, explain the
//! gap by calibrating each catalogued physical effect ([`crate::effects`]) with the optimisation
//! driver, score the candidates by BIC on fitted speeds and by their error on held-out speeds,
//! name the winner (or "no significant missing effect"), and write the augmented model.

pub mod measured;
pub mod model_file;
pub mod synth;

use rayon::prelude::*;
use serde::Serialize;

use crate::criteria::{self, GammaRmsSettings};
use crate::effects::{params, Effect, Effects, CATALOGUE};
use crate::error::{Error, SimError};
use crate::objective::Evaluation;
use crate::optimise::{optimise, Objective};
use crate::road::Course;
use crate::sim::SimParams;
use crate::truck::Truck;
use measured::MeasuredSet;

/// Frequency bands of the trace spectra (Hz).
pub const BANDS: [(f64, f64); 6] = [
    (0.5, 2.0),
    (2.0, 5.0),
    (5.0, 10.0),
    (10.0, 20.0),
    (20.0, 40.0),
    (40.0, 80.0),
];

/// Knobs of the workflow.
#[derive(Debug, Clone)]
pub struct Options {
    /// Hold out every `held_out_every`-th distinct speed (from the second).
    pub held_out_every: usize,
    /// Calibration evaluations per parameter (at least 40 per candidate).
    pub evaluations_per_param: usize,
    pub seed: u64,
    /// Use the traces' spectra when the set has traces.
    pub use_traces: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            held_out_every: 3,
            evaluations_per_param: 60,
            seed: 1,
            use_traces: true,
        }
    }
}

/// In-place radix-2 FFT (length a power of two).
fn fft(re: &mut [f64], im: &mut [f64]) {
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

/// The measured side, reduced to what the scores use.
struct Data {
    speeds: Vec<f64>,
    held: Vec<bool>,
    /// (speed index, γRMS) per row.
    rows: Vec<(usize, f64)>,
    /// (speed index, ln band RMS, noise σ, dt) per trace.
    traces: Vec<(usize, Vec<f64>, f64, f64)>,
    s_rel: f64,
    s_band: f64,
    bands_used: usize,
}

/// What a model predicts at one speed.
struct Prediction {
    gamma: f64,
    bands: Vec<f64>,
}

fn predict(truck: &Truck, speeds: &[f64], want_bands: bool) -> Result<Vec<Prediction>, SimError> {
    let eq = truck.equilibrium()?;
    let p = SimParams {
        contact_stats: false,
        ..Default::default()
    };
    speeds
        .par_iter()
        .with_max_len(1)
        .map(|&v| {
            let r = truck.simulate(&Course::single_obstacle(), v, &eq, &p)?;
            let g = criteria::gamma_rms(&r.seat_accel_ms2, r.dt_s, &GammaRmsSettings::default()).0;
            let bands = if want_bands {
                fingerprint(&r.seat_accel_ms2, r.dt_s).0
            } else {
                vec![]
            };
            Ok(Prediction { gamma: g, bands })
        })
        .collect()
}

impl Data {
    fn new(set: &MeasuredSet, o: &Options) -> Data {
        let speeds = set.speeds();
        let idx = |v: f64| speeds.iter().position(|s| *s == v).expect("speed listed");
        let held: Vec<bool> = (0..speeds.len())
            .map(|i| speeds.len() >= 4 && o.held_out_every > 0 && i % o.held_out_every == 1)
            .collect();
        let rows: Vec<(usize, f64)> = set.rows.iter().map(|&(v, g)| (idx(v), g)).collect();
        // Pooled relative scatter of repeated runs (floor 1 %, 3 % without repeats).
        let mut ss = 0.0;
        let mut dof = 0usize;
        for i in 0..speeds.len() {
            let g: Vec<f64> = rows.iter().filter(|r| r.0 == i).map(|r| r.1).collect();
            if g.len() > 1 {
                let m = g.iter().sum::<f64>() / g.len() as f64;
                ss += g.iter().map(|x| (x / m - 1.0).powi(2)).sum::<f64>();
                dof += g.len() - 1;
            }
        }
        let s_rel = if dof > 0 {
            (ss / dof as f64).sqrt().max(0.01)
        } else {
            0.03
        };
        let fs_min = set
            .traces
            .iter()
            .map(|t| 1.0 / t.dt_s)
            .fold(f64::INFINITY, f64::min);
        let bands_used = BANDS.iter().filter(|b| b.1 < 0.45 * fs_min).count();
        // The sensor noise: the set's `noise_ms2`, else the quiet head of the traces (the truck
        // at rest before the first impact), pooled over traces with at least 200 quiet samples.
        let fps: Vec<(usize, Vec<f64>, f64, usize, f64)> = if o.use_traces {
            set.traces
                .iter()
                .filter(|t| speeds.contains(&t.speed_kmh))
                .map(|t| {
                    let (b, noise, quiet) = fingerprint_quiet(&t.accel_ms2, t.dt_s);
                    (
                        idx(t.speed_kmh),
                        b[..bands_used].iter().map(|v| v.max(1e-9).ln()).collect(),
                        noise,
                        quiet,
                        t.dt_s,
                    )
                })
                .collect()
        } else {
            vec![]
        };
        let pooled = {
            let (mut ss, mut n) = (0.0, 0usize);
            for f in fps.iter().filter(|f| f.3 >= 200) {
                ss += f.2 * f.2 * f.3 as f64;
                n += f.3;
            }
            if n > 0 {
                (ss / n as f64).sqrt()
            } else {
                0.0
            }
        };
        let noise = set.noise_ms2.unwrap_or(pooled);
        let traces: Vec<(usize, Vec<f64>, f64, f64)> =
            fps.into_iter().map(|f| (f.0, f.1, noise, f.4)).collect();
        let mut ss = 0.0;
        let mut dof = 0usize;
        for i in 0..speeds.len() {
            let tr: Vec<&Vec<f64>> = traces.iter().filter(|t| t.0 == i).map(|t| &t.1).collect();
            if tr.len() > 1 {
                for b in 0..bands_used {
                    let m = tr.iter().map(|t| t[b]).sum::<f64>() / tr.len() as f64;
                    ss += tr.iter().map(|t| (t[b] - m).powi(2)).sum::<f64>();
                }
                dof += (tr.len() - 1) * bands_used;
            }
        }
        let s_band = if dof > 0 {
            (ss / dof as f64).sqrt().max(0.03)
        } else {
            0.1
        };
        Data {
            speeds,
            held,
            rows,
            traces,
            s_rel,
            s_band,
            bands_used,
        }
    }

    /// χ² of a prediction over the fitted (`fit`) or held-out rows and traces, and the number
    /// of terms.
    fn chi2(&self, pred: &[Prediction], fit: bool) -> (f64, usize) {
        let mut c = 0.0;
        let mut n = 0;
        for &(i, g) in &self.rows {
            if self.held[i] == fit {
                continue;
            }
            let m = pred[i].gamma;
            c += ((g - m) / (self.s_rel * m.max(1e-6))).powi(2);
            n += 1;
        }
        for (i, lb, noise, dt) in &self.traces {
            if self.held[*i] == fit {
                continue;
            }
            for b in 0..self.bands_used {
                // The measured spectrum carries the sensor noise: add its share of the band.
                let (lo, hi) = BANDS[b];
                let pn = noise * noise * (hi - lo) / (0.5 / dt);
                let m = (pred[*i].bands[b].powi(2) + pn).sqrt().max(1e-9).ln();
                c += ((lb[b] - m) / self.s_band).powi(2);
                n += 1;
            }
        }
        (c, n)
    }

    /// RMS relative error of the mean γRMS per speed (held-out or fitted speeds).
    fn gap(&self, pred: &[Prediction], held: bool) -> f64 {
        let mut s = 0.0;
        let mut n = 0;
        for i in 0..self.speeds.len() {
            if self.held[i] != held {
                continue;
            }
            let g: Vec<f64> = self.rows.iter().filter(|r| r.0 == i).map(|r| r.1).collect();
            let m = g.iter().sum::<f64>() / g.len() as f64;
            s += ((m - pred[i].gamma) / m).powi(2);
            n += 1;
        }
        if n == 0 {
            0.0
        } else {
            (s / n as f64).sqrt()
        }
    }
}

/// Calibration of one or more effects (normalised box [0, 1]^k).
struct Calibration<'a> {
    base: &'a Truck,
    names: Vec<&'static str>,
    data: &'a Data,
    /// Fit on the fitted speeds only (else on all).
    fit_only: bool,
}

impl Calibration<'_> {
    fn effects(&self, x: &[f64]) -> Effects {
        let mut k = 0;
        Effects(
            self.names
                .iter()
                .map(|n| {
                    let ps = params(n).expect("catalogue");
                    let values = ps
                        .iter()
                        .map(|p| {
                            let v = p.lo + x[k] * (p.hi - p.lo);
                            k += 1;
                            v
                        })
                        .collect();
                    Effect {
                        name: n.to_string(),
                        values,
                    }
                })
                .collect(),
        )
    }

    fn chi2_at(&self, x: &[f64]) -> Result<(f64, usize, Vec<Prediction>), SimError> {
        let truck = self.base.clone().with_effects(self.effects(x));
        let pred = predict(&truck, &self.data.speeds, !self.data.traces.is_empty())?;
        let (mut c, mut n) = self.data.chi2(&pred, true);
        if !self.fit_only {
            let (c2, n2) = self.data.chi2(&pred, false);
            c += c2;
            n += n2;
        }
        Ok((c, n, pred))
    }
}

impl Objective for Calibration<'_> {
    fn dim(&self) -> usize {
        self.names
            .iter()
            .map(|n| params(n).map_or(0, |p| p.len()))
            .sum()
    }

    fn project(&self, x: &[f64]) -> Result<(Vec<f64>, f64), Error> {
        let p: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let d = p
            .iter()
            .zip(x)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        Ok((p, d))
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.chi2_at(x) {
            Ok((c, _, _)) => Evaluation {
                objective: Some(c),
                gamma_rms_ms2: vec![],
                mean_gamma_rms_ms2: None,
                failed: None,
                ..Default::default()
            },
            Err(e) => Evaluation {
                objective: None,
                gamma_rms_ms2: vec![],
                mean_gamma_rms_ms2: None,
                failed: Some(e.to_string()),
                ..Default::default()
            },
        }
    }
}

/// One ranked candidate.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    pub name: String,
    pub parameters: Vec<(String, f64, f64)>,
    pub n_params: usize,
    pub chi2_fit: f64,
    pub n_fit: usize,
    pub bic: f64,
    /// BIC of the base model minus this candidate's (positive: evidence for the effect).
    pub delta_bic: f64,
    pub gap_fit: f64,
    pub gap_held_out: f64,
    /// χ² on the held-out speeds (predicted, not fitted).
    pub chi2_held_out: f64,
    pub evaluations: usize,
}

/// Compare step: per-speed residuals of the base model, and spectral residuals with traces.
#[derive(Debug, Clone, Serialize)]
pub struct Compare {
    pub speeds_kmh: Vec<f64>,
    pub measured_mean_gamma_rms_ms2: Vec<f64>,
    pub base_gamma_rms_ms2: Vec<f64>,
    pub relative_residual: Vec<f64>,
    pub held_out: Vec<bool>,
    /// Mean over traces of ln(measured band RMS / base band RMS), per band.
    pub band_log_residual: Vec<f64>,
    pub bands_hz: Vec<(f64, f64)>,
    pub noise_rel_gamma: f64,
    pub noise_log_band: f64,
    /// Time-domain residual of the base model (RMS of measured − simulated over RMS of measured,
    /// 10 Hz low-passed, aligned on the first impact), mean over traces, per part of the
    /// crossing: front-axle impact, rear-axle impact, free decay.
    pub phase_residual: Option<PhaseResidual>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PhaseResidual {
    pub front_impact: f64,
    pub rear_impact: f64,
    pub free_decay: f64,
}

/// Measured against simulated at one speed (10 Hz low-passed, aligned on the first impact,
/// 200 Hz), with the band spectra.
#[derive(Debug, Clone, Serialize)]
pub struct Overlay {
    pub speed_kmh: f64,
    pub trace: String,
    pub time_s: Vec<f64>,
    pub measured_ms2: Vec<f64>,
    pub base_ms2: Vec<f64>,
    pub augmented_ms2: Vec<f64>,
    pub bands_measured: Vec<f64>,
    pub bands_base: Vec<f64>,
    pub bands_augmented: Vec<f64>,
}

/// 10 Hz low-pass and the onset index (first |a| > 20 % of the peak).
fn lowpassed_with_onset(a: &[f64], dt: f64) -> (Vec<f64>, usize) {
    let lp = criteria::gamma_rms::lowpass(a, dt, &GammaRmsSettings::default());
    let peak = lp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let onset = lp.iter().position(|v| v.abs() > 0.2 * peak).unwrap_or(0);
    (lp, onset)
}

fn raw_trace(truck: &Truck, v: f64) -> Result<(Vec<f64>, f64), SimError> {
    let eq = truck.equilibrium()?;
    let p = SimParams {
        contact_stats: false,
        ..Default::default()
    };
    let r = truck.simulate(&Course::single_obstacle(), v, &eq, &p)?;
    Ok((r.seat_accel_ms2, r.dt_s))
}

/// Value of an onset-aligned low-passed signal at time `t` after the onset (linear
/// interpolation, 0 outside).
fn at(lp: &[f64], onset: usize, dt: f64, t: f64) -> f64 {
    let x = onset as f64 + t / dt;
    if x < 0.0 || x >= (lp.len() - 1) as f64 {
        return 0.0;
    }
    let i = x.floor() as usize;
    let f = x - i as f64;
    lp[i] * (1.0 - f) + lp[i + 1] * f
}

fn phase_residuals(set: &MeasuredSet, base: &Truck) -> Result<Option<PhaseResidual>, SimError> {
    if set.traces.is_empty() {
        return Ok(None);
    }
    let wb = set.vehicle.wheelbase_m;
    let per: Vec<[f64; 3]> = set
        .traces
        .par_iter()
        .map(|tr| {
            let (m, om) = lowpassed_with_onset(&tr.accel_ms2, tr.dt_s);
            let (sraw, sdt) = raw_trace(base, tr.speed_kmh)?;
            let (sl, os) = lowpassed_with_onset(&sraw, sdt);
            let tau = wb / (tr.speed_kmh / 3.6);
            let windows = [
                (-0.3, tau - 0.15),
                (tau - 0.15, tau + 0.6),
                (tau + 0.6, tau + 2.5),
            ];
            let mut out = [0.0; 3];
            for (w, (a, b)) in windows.iter().enumerate() {
                let (mut num, mut den) = (0.0, 0.0);
                let mut t = *a;
                while t < *b {
                    let (x, y) = (at(&m, om, tr.dt_s, t), at(&sl, os, sdt, t));
                    num += (x - y) * (x - y);
                    den += x * x;
                    t += 0.005;
                }
                out[w] = if den > 0.0 { (num / den).sqrt() } else { 0.0 };
            }
            Ok(out)
        })
        .collect::<Result<_, SimError>>()?;
    let n = per.len() as f64;
    let mean = |k: usize| per.iter().map(|p| p[k]).sum::<f64>() / n;
    Ok(Some(PhaseResidual {
        front_impact: mean(0),
        rear_impact: mean(1),
        free_decay: mean(2),
    }))
}

fn overlays(set: &MeasuredSet, base: &Truck, aug: &Truck) -> Result<Vec<Overlay>, SimError> {
    if set.traces.is_empty() {
        return Ok(vec![]);
    }
    let mut speeds: Vec<f64> = set.traces.iter().map(|t| t.speed_kmh).collect();
    speeds.sort_by(|a, b| a.total_cmp(b));
    speeds.dedup();
    let picks: Vec<f64> = {
        let mut p = vec![
            speeds[0],
            speeds[speeds.len() / 2],
            speeds[speeds.len() - 1],
        ];
        p.dedup();
        p
    };
    picks
        .iter()
        .map(|&v| {
            let tr = set
                .traces
                .iter()
                .find(|t| t.speed_kmh == v)
                .expect("picked from the traces");
            let (m, om) = lowpassed_with_onset(&tr.accel_ms2, tr.dt_s);
            let (braw, bdt) = raw_trace(base, v)?;
            let (araw, adt) = raw_trace(aug, v)?;
            let (bl, ob) = lowpassed_with_onset(&braw, bdt);
            let (al, oa) = lowpassed_with_onset(&araw, adt);
            let time_s: Vec<f64> = (0..700).map(|k| -0.5 + k as f64 * 0.005).collect();
            Ok(Overlay {
                speed_kmh: v,
                trace: tr.file.clone(),
                measured_ms2: time_s.iter().map(|&t| at(&m, om, tr.dt_s, t)).collect(),
                base_ms2: time_s.iter().map(|&t| at(&bl, ob, bdt, t)).collect(),
                augmented_ms2: time_s.iter().map(|&t| at(&al, oa, adt, t)).collect(),
                time_s,
                bands_measured: fingerprint(&tr.accel_ms2, tr.dt_s).0,
                bands_base: fingerprint(&braw, bdt).0,
                bands_augmented: fingerprint(&araw, adt).0,
            })
        })
        .collect()
}
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// A catalogue name, or `None`: "no significant missing effect".
    pub named_effect: Option<String>,
    /// A second effect whose addition to the first is still significant (a mix).
    pub second_effect: Option<String>,
    pub verdict: String,
    /// Candidates whose evidence is within 2 (BIC) of the winner: the data cannot tell them apart.
    pub indistinguishable: Vec<String>,
    pub evidence_margin: Option<f64>,
    pub ranking: Vec<Candidate>,
    pub compare: Compare,
    /// Held-out RMS relative error of γRMS, base and augmented model.
    pub gap_before: f64,
    pub gap_after: f64,
    pub gap_before_fit: f64,
    pub gap_after_fit: f64,
    /// The augmented model's effects, refitted on every speed.
    pub effects: Effects,
    /// The augmented model's predictions at the measured speeds.
    pub augmented_gamma_rms_ms2: Vec<f64>,
    pub base_consistent_with_noise: bool,
    pub used_traces: bool,
    /// Measured against simulated traces and spectra at a few speeds.
    pub overlays: Vec<Overlay>,
}

fn calibrate(
    base: &Truck,
    data: &Data,
    names: Vec<&'static str>,
    fit_only: bool,
    o: &Options,
) -> Result<(Vec<f64>, usize), Error> {
    let cal = Calibration {
        base,
        names,
        data,
        fit_only,
    };
    let k = cal.dim();
    let budget = (o.evaluations_per_param * k).max(40);
    let out = optimise(&cal, "cmaes", o.seed, budget, 4, None, false, None)?;
    let best = out
        .best_index
        .map(|i| out.entries[i].projected.clone())
        .unwrap_or_else(|| vec![0.5; k]);
    Ok((best, out.evaluations))
}

/// Run the workflow on a measurement set.
pub fn run(set: &MeasuredSet, o: &Options) -> Result<Outcome, Error> {
    let data = Data::new(set, o);
    let base = Truck::new(set.vehicle.clone(), set.tires.clone())?;
    let with_bands = !data.traces.is_empty();
    let base_pred = predict(&base, &data.speeds, with_bands)?;
    let (c_base, n_fit) = data.chi2(&base_pred, true);
    let consistent = c_base <= n_fit as f64 + 3.0 * (2.0 * n_fit as f64).sqrt();
    let chi2_held_base = data.chi2(&base_pred, false).0;
    let bic_base = c_base;
    let gap_before = data.gap(&base_pred, true);
    let gap_before_fit = data.gap(&base_pred, false);
    let mean_meas: Vec<f64> = (0..data.speeds.len())
        .map(|i| {
            let g: Vec<f64> = data.rows.iter().filter(|r| r.0 == i).map(|r| r.1).collect();
            g.iter().sum::<f64>() / g.len() as f64
        })
        .collect();
    let mut band_res = vec![0.0; data.bands_used];
    for (i, lb, _, _) in &data.traces {
        for b in 0..data.bands_used {
            band_res[b] +=
                (lb[b] - base_pred[*i].bands[b].max(1e-9).ln()) / data.traces.len() as f64;
        }
    }
    let compare = Compare {
        speeds_kmh: data.speeds.clone(),
        relative_residual: mean_meas
            .iter()
            .zip(&base_pred)
            .map(|(m, p)| m / p.gamma - 1.0)
            .collect(),
        measured_mean_gamma_rms_ms2: mean_meas.clone(),
        base_gamma_rms_ms2: base_pred.iter().map(|p| p.gamma).collect(),
        held_out: data.held.clone(),
        band_log_residual: band_res,
        bands_hz: BANDS[..data.bands_used].to_vec(),
        noise_rel_gamma: data.s_rel,
        noise_log_band: data.s_band,
        phase_residual: if o.use_traces {
            phase_residuals(set, &base)?
        } else {
            None
        },
    };
    let mut ranking = vec![Candidate {
        name: "none".into(),
        parameters: vec![],
        n_params: 0,
        chi2_fit: c_base,
        n_fit,
        bic: bic_base,
        delta_bic: 0.0,
        gap_fit: gap_before_fit,
        gap_held_out: gap_before,
        chi2_held_out: data.chi2(&base_pred, false).0,
        evaluations: 0,
    }];
    for name in CATALOGUE {
        let (x, evals) = calibrate(&base, &data, vec![name], true, o)?;
        let cal = Calibration {
            base: &base,
            names: vec![name],
            data: &data,
            fit_only: true,
        };
        let (c, n, pred) = cal.chi2_at(&x)?;
        let k = x.len();
        let bic = c + k as f64 * (n as f64).ln();
        let eff = cal.effects(&x);
        let ps = params(name).expect("catalogue");
        ranking.push(Candidate {
            name: name.into(),
            parameters: ps
                .iter()
                .zip(&eff.0[0].values)
                .map(|(p, v)| (p.name.to_string(), *v, f64::NAN))
                .collect(),
            n_params: k,
            chi2_fit: c,
            n_fit: n,
            bic,
            delta_bic: bic_base - bic,
            gap_fit: data.gap(&pred, false),
            gap_held_out: data.gap(&pred, true),
            chi2_held_out: data.chi2(&pred, false).0,
            evaluations: evals,
        });
    }
    ranking.sort_by(|a, b| a.bic.total_cmp(&b.bic));
    let best = ranking[0].clone();
    let runner = ranking.iter().skip(1).find(|c| c.name != "none").cloned();
    // Named only if it wins on the fitted speeds (ΔBIC > 10) *and* predicts the held-out speeds,
    // which it never saw, clearly better than the base model (χ² down by 30 % and by more than
    // 10): an effect that merely absorbs noise on the fitted speeds fails the second test.
    let significant = !consistent
        && best.name != "none"
        && best.delta_bic > 10.0
        && best.chi2_held_out < 0.7 * chi2_held_base
        && chi2_held_base - best.chi2_held_out > 10.0;
    let mut second = None;
    let mut effects = Effects::default();
    let mut aug_pred_gamma: Vec<f64> = base_pred.iter().map(|p| p.gamma).collect();
    let mut gap_after = gap_before;
    let mut gap_after_fit = gap_before_fit;
    let mut verdict = if consistent {
        "no significant missing effect: the base model explains the data within the noise"
            .to_string()
    } else {
        format!("no significant missing effect: no candidate improves the evidence enough (best: {}, ΔBIC {:.1})", best.name, best.delta_bic)
    };
    let mut indistinguishable = vec![];
    let mut named_out = None;
    let mut margin_out = None;
    if significant {
        let name: &'static str = CATALOGUE
            .iter()
            .copied()
            .find(|n| *n == best.name)
            .expect("catalogue");
        let named = Some(name.to_string());
        gap_after = best.gap_held_out;
        gap_after_fit = best.gap_fit;
        indistinguishable = ranking
            .iter()
            .skip(1)
            .filter(|c| c.name != "none" && c.bic - best.bic < 2.0)
            .map(|c| c.name.clone())
            .collect();
        // Refit on every speed for the model file, then the parameter uncertainty from the
        // curvature of χ² (Δχ² = 1 at one standard deviation).
        let (x, _) = calibrate(&base, &data, vec![name], false, o)?;
        let cal = Calibration {
            base: &base,
            names: vec![name],
            data: &data,
            fit_only: false,
        };
        let (c0, _, pred) = cal.chi2_at(&x)?;
        let ps = params(name).expect("catalogue");
        let mut params_out = vec![];
        for (j, p) in ps.iter().enumerate() {
            let h = 0.02;
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[j] = (x[j] + h).min(1.0);
            xm[j] = (x[j] - h).max(0.0);
            let (cp, _, _) = cal.chi2_at(&xp)?;
            let (cm, _, _) = cal.chi2_at(&xm)?;
            let (hp, hm) = (xp[j] - x[j], x[j] - xm[j]);
            let curv = if hp > 0.0 && hm > 0.0 {
                2.0 * (hm * cp + hp * cm - (hp + hm) * c0) / (hp * hm * (hp + hm))
            } else {
                f64::NAN
            };
            let sigma_x = if curv > 0.0 {
                (2.0 / curv).sqrt()
            } else {
                f64::INFINITY
            };
            let v = p.lo + x[j] * (p.hi - p.lo);
            params_out.push((p.name.to_string(), v, sigma_x * (p.hi - p.lo)));
        }
        effects = cal.effects(&x);
        aug_pred_gamma = pred.iter().map(|p| p.gamma).collect();
        if let Some(c) = ranking.iter_mut().find(|c| c.name == name) {
            c.parameters = params_out;
        }
        // A mix: does a second effect on top still pay for itself?
        let (c_one, n_one) = {
            let calf = Calibration {
                base: &base,
                names: vec![name],
                data: &data,
                fit_only: true,
            };
            let xf = calibrate(&base, &data, vec![name], true, o)?.0;
            let (c, n, _) = calf.chi2_at(&xf)?;
            (c, n)
        };
        // Only a clear misfit (χ² per term above 2) is worth a second effect, and the pair must
        // both win on evidence and cut the remaining held-out gap by a quarter: a calibration
        // that merely absorbs noise does not generalise to the held-out speeds.
        if c_one > 2.0 * n_one as f64 {
            let bic_one = best.bic;
            let mut best_pair: Option<(f64, &'static str)> = None;
            for other in CATALOGUE.iter().copied().filter(|n| *n != name) {
                let (x2, _) = calibrate(&base, &data, vec![name, other], true, o)?;
                let cal2 = Calibration {
                    base: &base,
                    names: vec![name, other],
                    data: &data,
                    fit_only: true,
                };
                let (c2, n2, pred2) = cal2.chi2_at(&x2)?;
                let bic2 = c2 + x2.len() as f64 * (n2 as f64).ln();
                let held2 = data.gap(&pred2, true);
                if bic_one - bic2 > (0.25 * c_one).max(10.0)
                    && held2 < 0.75 * best.gap_held_out
                    && best_pair.is_none_or(|b| bic2 < b.0)
                {
                    best_pair = Some((bic2, other));
                }
            }
            if let Some((_, other)) = best_pair {
                second = Some(other.to_string());
            }
        }
        let margin = runner.as_ref().map(|r| r.bic - best.bic);
        verdict = format!(
            "missing effect: {name}{} (ΔBIC {:.1} over the base model{}; held-out γRMS gap {:.1} % → {:.1} %)",
            second.as_ref().map_or(String::new(), |s| format!(" + {s}")),
            best.delta_bic,
            margin.map_or(String::new(), |m| format!(", {m:.1} over the runner-up")),
            gap_before * 100.0,
            gap_after * 100.0
        );
        named_out = named;
        margin_out = margin;
    }

    let augmented = base.clone().with_effects(effects.clone());
    Ok(Outcome {
        named_effect: named_out,
        second_effect: second,
        verdict,
        indistinguishable,
        evidence_margin: margin_out,
        ranking,
        compare,
        gap_before,
        gap_after,
        gap_before_fit,
        gap_after_fit,
        effects,
        augmented_gamma_rms_ms2: aug_pred_gamma,
        base_consistent_with_noise: consistent,
        used_traces: with_bands,
        overlays: if with_bands {
            overlays(set, &base, &augmented)?
        } else {
            vec![]
        },
    })
}
