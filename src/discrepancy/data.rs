//! The measured side reduced to what the scores use (speeds, held-out split, γRMS rows, log
//! band spectra, noise levels, each run's actual speed), the model's predictions at the runs'
//! speeds, and the scores: χ² over fitted or held-out speeds and the held-out γRMS gap.

use rayon::prelude::*;

use super::align::{estimate_all, RunSpeed};
use super::measured::MeasuredSet;
use super::spectra::{fingerprint, fingerprint_quiet, BANDS};
use super::Options;
use crate::criteria::{self, GammaRmsSettings};
use crate::error::SimError;
use crate::road::Course;
use crate::sim::SimParams;
use crate::truck::Truck;

/// The measured side, reduced to what the scores use.
pub(crate) struct Data {
    /// The distinct nominal speeds, sorted (the held-out split and the per-speed views).
    pub(crate) speeds: Vec<f64>,
    pub(crate) held: Vec<bool>,
    /// (speed index, γRMS) per row.
    pub(crate) rows: Vec<(usize, f64)>,
    /// (speed index, ln band RMS, noise σ, dt) per trace.
    pub(crate) traces: Vec<(usize, Vec<f64>, f64, f64)>,
    pub(crate) s_rel: f64,
    pub(crate) s_band: f64,
    pub(crate) bands_used: usize,
    /// Per nominal speed, the speeds the model is simulated at: the runs' estimated speeds
    /// with traces ([`super::align`]), else the nominal speed alone [issue 11 §5].
    pub(crate) sim_speeds: Vec<Vec<f64>>,
    /// Per row and per trace: which of its speed's `sim_speeds` it is compared with.
    pub(crate) row_sim: Vec<usize>,
    pub(crate) trace_sim: Vec<usize>,
    /// Each trace's estimated speed and alignment (empty without traces or `use_traces`).
    pub(crate) run_speeds: Vec<RunSpeed>,
}

/// Which measured run a residual comes from: a γRMS row or a trace (indices into
/// [`Data::rows`] and [`Data::traces`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Term {
    Row(usize),
    Trace(usize),
}

/// What a model predicts at one nominal speed: the mean over the speed's simulated runs, and
/// each run's own prediction (in the order of [`Data::sim_speeds`]).
#[derive(Clone)]
pub(crate) struct Prediction {
    pub(crate) gamma: f64,
    pub(crate) bands: Vec<f64>,
    pub(crate) runs: Vec<(f64, Vec<f64>)>,
}

/// Predictions at every nominal speed (`speeds[i]`: the speeds simulated for nominal speed i;
/// [`Data::sim_speeds`], or `[[v]]` per speed for the nominal speeds alone).
pub(crate) fn predict(
    truck: &Truck,
    speeds: &[Vec<f64>],
    want_bands: bool,
) -> Result<Vec<Prediction>, SimError> {
    let eq = truck.equilibrium()?;
    let p = SimParams {
        contact_stats: false,
        ..Default::default()
    };
    let flat: Vec<f64> = speeds.iter().flatten().copied().collect();
    let mut one: Vec<(f64, Vec<f64>)> = flat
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
            Ok((g, bands))
        })
        .collect::<Result<Vec<_>, SimError>>()?
        .into_iter()
        .rev()
        .collect();
    Ok(speeds
        .iter()
        .map(|vs| {
            let runs: Vec<(f64, Vec<f64>)> = (0..vs.len())
                .map(|_| one.pop().expect("one per speed"))
                .collect();
            let n = runs.len() as f64;
            let gamma = runs.iter().map(|r| r.0).sum::<f64>() / n;
            let nb = runs[0].1.len();
            let bands = (0..nb)
                .map(|b| runs.iter().map(|r| r.1[b]).sum::<f64>() / n)
                .collect();
            Prediction { gamma, bands, runs }
        })
        .collect())
}

/// The nominal speeds alone, in [`predict`]'s form.
pub(crate) fn nominal(speeds: &[f64]) -> Vec<Vec<f64>> {
    speeds.iter().map(|&v| vec![v]).collect()
}

impl Data {
    pub(crate) fn new(set: &MeasuredSet, o: &Options, base: &Truck) -> Result<Data, SimError> {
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
        // Each traced run's actual speed [issue 11 §5]. A γRMS row takes the speed of the
        // trace of the same run: the rows of one speed pair with its traces in run order when
        // there are as many of each (the files a set's writer makes per run), else every row
        // of that speed takes the mean of its traces' speeds. Speeds without traces keep the
        // nominal one.
        let mut run_speeds = if o.use_traces && !set.traces.is_empty() {
            estimate_all(base, &set.traces)?
        } else {
            vec![]
        };
        for r in run_speeds.iter_mut() {
            r.used = o.estimate_speeds && r.estimated;
        }
        let mut sim_speeds: Vec<Vec<f64>> = vec![vec![]; speeds.len()];
        let mut slot = |i: usize, v: f64| -> usize {
            match sim_speeds[i].iter().position(|w| *w == v) {
                Some(k) => k,
                None => {
                    sim_speeds[i].push(v);
                    sim_speeds[i].len() - 1
                }
            }
        };
        let mut trace_sim = vec![0; traces.len()];
        let mut row_sim = vec![0; rows.len()];
        for i in 0..speeds.len() {
            // The traces of this speed in run order (then file order), with their speeds.
            let mut tr: Vec<(Option<u32>, &str, usize, f64)> = run_speeds
                .iter()
                .zip(&set.traces)
                .enumerate()
                .filter(|(_, (_, t))| idx(t.speed_kmh) == i)
                .map(|(k, (r, t))| {
                    let v = if r.used { r.speed_kmh } else { t.speed_kmh };
                    (t.run, t.file.as_str(), k, v)
                })
                .collect();
            tr.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
            let row_ids: Vec<usize> = (0..rows.len()).filter(|&r| rows[r].0 == i).collect();
            for &(_, _, k, v) in &tr {
                trace_sim[k] = slot(i, v);
            }
            if tr.is_empty() {
                let k = slot(i, speeds[i]);
                row_ids.iter().for_each(|&r| row_sim[r] = k);
            } else if tr.len() == row_ids.len() {
                for (r, t) in row_ids.iter().zip(&tr) {
                    row_sim[*r] = slot(i, t.3);
                }
            } else {
                let m = tr.iter().map(|t| t.3).sum::<f64>() / tr.len() as f64;
                let k = slot(i, m);
                row_ids.iter().for_each(|&r| row_sim[r] = k);
            }
        }
        Ok(Data {
            speeds,
            held,
            rows,
            traces,
            s_rel,
            s_band,
            bands_used,
            sim_speeds,
            row_sim,
            trace_sim,
            run_speeds,
        })
    }

    /// χ² of a prediction over the fitted (`fit`) or held-out rows and traces, and the number
    /// of terms.
    pub(crate) fn chi2(&self, pred: &[Prediction], fit: bool) -> (f64, usize) {
        let r = self.residuals(pred, fit);
        (r.iter().map(|t| t.1 * t.1).sum(), r.len())
    }

    /// The normalised residuals (χ² = Σ r²) over the fitted (`fit`) or held-out rows and
    /// traces, each with the run it comes from (the bootstrap resamples runs).
    pub(crate) fn residuals(&self, pred: &[Prediction], fit: bool) -> Vec<(Term, f64)> {
        let mut out = vec![];
        for (r, (&(i, g), &k)) in self.rows.iter().zip(&self.row_sim).enumerate() {
            if self.held[i] == fit {
                continue;
            }
            let m = pred[i].runs[k].0;
            out.push((Term::Row(r), (g - m) / (self.s_rel * m.max(1e-6))));
        }
        for (t, ((i, lb, noise, dt), &k)) in self.traces.iter().zip(&self.trace_sim).enumerate() {
            if self.held[*i] == fit {
                continue;
            }
            for b in 0..self.bands_used {
                // The measured spectrum carries the sensor noise: add its share of the band.
                let (lo, hi) = BANDS[b];
                let pn = noise * noise * (hi - lo) / (0.5 / dt);
                let m = (pred[*i].runs[k].1[b].powi(2) + pn).sqrt().max(1e-9).ln();
                out.push((Term::Trace(t), (lb[b] - m) / self.s_band));
            }
        }
        out
    }

    /// RMS relative error of the mean γRMS per speed (held-out or fitted speeds), each row
    /// against the prediction at its own run's speed.
    pub(crate) fn gap(&self, pred: &[Prediction], held: bool) -> f64 {
        let mut s = 0.0;
        let mut n = 0;
        for i in 0..self.speeds.len() {
            if self.held[i] != held {
                continue;
            }
            let (mut gm, mut pm, mut c) = (0.0, 0.0, 0.0);
            for (r, &k) in self.rows.iter().zip(&self.row_sim) {
                if r.0 == i {
                    gm += r.1;
                    pm += pred[i].runs[k].0;
                    c += 1.0;
                }
            }
            let (m, p) = (gm / c, pm / c);
            s += ((m - p) / m).powi(2);
            n += 1;
        }
        if n == 0 {
            0.0
        } else {
            (s / n as f64).sqrt()
        }
    }
}
