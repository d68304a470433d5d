//! The measured side reduced to what the scores use (speeds, held-out split, γRMS rows, log
//! band spectra, noise levels, each run's actual speed), the model's predictions at the runs'
//! speeds, and the scores: χ² over fitted or held-out speeds and the held-out γRMS gap.

use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use serde::Serialize;

use super::align::{estimate_all, RunSpeed, SEARCH_AGAIN_BELOW};
use super::measured::MeasuredSet;
use super::spectra::{fingerprint_lowpassed, fingerprint_quiet, BANDS};
use super::{Options, RunSpeeds};
use crate::criteria::{self, GammaRmsSettings};
use crate::error::SimError;
use crate::road::Course;
use crate::sim::SimParams;
use crate::truck::Truck;

/// The speeds a model is simulated at, per nominal speed, a count of the simulations
/// [`predict`] ran at them (the cost of the fits that use them), and the predictions made so
/// far.
pub(crate) struct SimSpeeds {
    pub(crate) per_speed: Vec<Vec<f64>>,
    simulations: AtomicUsize,
    /// Every prediction made at these speeds, by the model's full description (its `Debug`
    /// form, which prints every number so that it reads back to the same bits) and whether it
    /// has the band levels. The fits ask for the same model again (a polish starts where its
    /// global calibration's best point was simulated, a fit is scored at its polished point): a
    /// run is deterministic, so the stored prediction is the one a new run would make.
    made: Mutex<HashMap<(String, bool), Vec<Prediction>>>,
    /// The base model's seat records at these speeds, by its description ([`base_records`]).
    base: Mutex<Option<(String, Arc<Records>)>>,
}

/// One seat-acceleration record and its sample step (s) per simulated run.
type Records = Vec<(Vec<f64>, f64)>;

impl SimSpeeds {
    pub(crate) fn new(per_speed: Vec<Vec<f64>>) -> SimSpeeds {
        SimSpeeds {
            per_speed,
            simulations: AtomicUsize::new(0),
            made: Mutex::new(HashMap::new()),
            base: Mutex::new(None),
        }
    }

    fn base(&self) -> std::sync::MutexGuard<'_, Option<(String, Arc<Records>)>> {
        self.base.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn made(&self) -> std::sync::MutexGuard<'_, HashMap<(String, bool), Vec<Prediction>>> {
        // A panic elsewhere cannot leave a half-inserted prediction: insertion is one call.
        self.made.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Simulations run at these speeds so far.
    pub(crate) fn simulations(&self) -> usize {
        self.simulations.load(Ordering::Relaxed)
    }
}

/// The step of the secant that gives d ln(prediction) / d ln(speed) ([`RunSpeeds::Corrected`]):
/// ±1 %, the size of the runs' spread around their mean (a driver's speed jitter), so the
/// secant is the slope over the range it is used on.
const SLOPE_STEP: f64 = 0.01;

/// The measured side, reduced to what the scores use.
#[derive(Clone)]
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
    /// Per nominal speed, the speeds the model is simulated at: the nominal
    /// speed ([`RunSpeeds::Nominal`], and the first pass), the mean of its runs' speeds
    /// ([`RunSpeeds::Corrected`]) or each run's own ([`RunSpeeds::Simulated`]).
    pub(crate) sim_speeds: std::sync::Arc<SimSpeeds>,
    /// Per row and per trace: which of its speed's `sim_speeds` it is compared with.
    pub(crate) row_sim: Vec<usize>,
    pub(crate) trace_sim: Vec<usize>,
    /// Per row, and per trace and band: ln(prediction at the run's speed / prediction at the
    /// simulated speed), to first order in ln(speed) ([`RunSpeeds::Corrected`]; else 0).
    pub(crate) row_dlog: Vec<f64>,
    pub(crate) trace_dlog: Vec<Vec<f64>>,
    /// Each trace's estimated speed and alignment (empty without traces or `use_traces`).
    pub(crate) run_speeds: Vec<RunSpeed>,
    /// Simulations of the first-order speed slopes ([`RunSpeeds::Corrected`]).
    pub(crate) slope_simulations: usize,
    /// Whether the first pass compared each run at its estimated speed ([`Data::remove_jitter`]).
    pub(crate) jitter: Option<Jitter>,
}

/// The first pass's removal of the runs' speed jitter (`Data::remove_jitter`;
/// docs/guide/discrepancy.md#speed-jitter).
#[derive(Debug, Clone, Serialize)]
pub struct Jitter {
    /// Each run's γRMS and band levels were compared with the model's at its estimated speed
    /// (the model at the nominal speed times the base model's ratio between the two speeds)
    /// before the effects were compared, and the noise pooled from what scatter that left.
    pub removed: bool,
    /// Why it was, or was not.
    pub reason: String,
    /// The pooled relative run-to-run scatter of γRMS, and of the log band levels, at the
    /// nominal speeds and with the runs' speeds removed: `None` where there is none to pool
    /// (no repeated runs, no repeated traced runs) or the removal was not tried.
    pub gamma_scatter_nominal: Option<f64>,
    pub gamma_scatter_removed: Option<f64>,
    pub band_scatter_nominal: Option<f64>,
    pub band_scatter_removed: Option<f64>,
    /// Per nominal speed: the range of the base model's γRMS at the runs' estimated speeds
    /// over its γRMS at the nominal speed (what the removal divides the runs' rows by).
    pub gamma_ratio_range: Vec<(f64, f64)>,
    /// Simulations of the base model at the nominal and the runs' speeds.
    pub simulations: usize,
}

/// The pooled run-to-run scatter of `rows` and `traces` after each is divided by its
/// prediction factor `exp(row_dlog)` (rows, relative) or has `trace_dlog` taken off (log bands,
/// the sensor noise's share kept out of it through `model_bands`): (Σ squares, degrees of
/// freedom) for the rows, then for the bands.
fn scatter(
    d: &Data,
    row_dlog: &[f64],
    trace_dlog: &[Vec<f64>],
    model_bands: &[Vec<f64>],
) -> ((f64, usize), (f64, usize)) {
    let (mut ss, mut dof) = (0.0, 0usize);
    for i in 0..d.speeds.len() {
        let q: Vec<f64> = d
            .rows
            .iter()
            .zip(row_dlog)
            .filter(|(r, _)| r.0 == i)
            .map(|(r, dl)| r.1 * (-dl).exp())
            .collect();
        if q.len() > 1 {
            let m = q.iter().sum::<f64>() / q.len() as f64;
            ss += q.iter().map(|x| (x / m - 1.0).powi(2)).sum::<f64>();
            dof += q.len() - 1;
        }
    }
    let (mut sb, mut db) = (0.0, 0usize);
    for i in 0..d.speeds.len() {
        let tr: Vec<usize> = (0..d.traces.len())
            .filter(|&t| d.traces[t].0 == i)
            .collect();
        if tr.len() < 2 {
            continue;
        }
        for b in 0..d.bands_used {
            let (lo, hi) = BANDS[b];
            let res: Vec<f64> = tr
                .iter()
                .map(|&t| {
                    let (_, lb, noise, dt) = &d.traces[t];
                    let pn = noise * noise * (hi - lo) / (0.5 / dt);
                    let m = model_bands[i][b] * trace_dlog[t][b].exp();
                    lb[b] - (m * m + pn).sqrt().max(1e-9).ln()
                })
                .collect();
            let m = res.iter().sum::<f64>() / res.len() as f64;
            sb += res.iter().map(|x| (x - m).powi(2)).sum::<f64>();
        }
        db += (tr.len() - 1) * d.bands_used;
    }
    ((ss, dof), (sb, db))
}

fn rms((ss, dof): (f64, usize)) -> f64 {
    (ss / dof.max(1) as f64).sqrt()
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
    sim: &SimSpeeds,
    want_bands: bool,
) -> Result<Vec<Prediction>, SimError> {
    let key = (format!("{truck:?}"), want_bands);
    if let Some(p) = sim.made().get(&key) {
        return Ok(p.clone());
    }
    let speeds = &sim.per_speed;
    let flat: Vec<f64> = speeds.iter().flatten().copied().collect();
    // The base model's equations of motion (the base model itself, or it with the mount's
    // resonance alone) are run once at these speeds; every such model reads its records.
    let dynamics = truck.dynamics();
    let runs = if dynamics.effects.0.is_empty() {
        Runs::Shared(base_records(&dynamics, sim, &flat)?)
    } else {
        Runs::Own(truck.equilibrium()?)
    };
    let criteria_of = |a: &[f64], dt_s: f64| {
        let (g, lp) = criteria::gamma_rms(a, dt_s, &GammaRmsSettings::default());
        let bands = if want_bands {
            fingerprint_lowpassed(a, &lp, dt_s).0
        } else {
            vec![]
        };
        (g, bands)
    };
    let mut one: Vec<(f64, Vec<f64>)> = (0..flat.len())
        .into_par_iter()
        .with_max_len(1)
        .map(|i| match &runs {
            Runs::Shared(records) => {
                let (a, dt_s) = &records[i];
                if truck.effects.0.is_empty() {
                    return Ok(criteria_of(a, *dt_s));
                }
                let mut a = a.clone();
                truck.measure(&mut a, *dt_s);
                Ok(criteria_of(&a, *dt_s))
            }
            Runs::Own(eq) => {
                let r = truck.simulate(&Course::single_obstacle(), flat[i], eq, &run_params())?;
                Ok(criteria_of(&r.seat_accel_ms2, r.dt_s))
            }
        })
        .collect::<Result<Vec<_>, SimError>>()
        .inspect_err(|_| {
            sim.simulations.fetch_add(flat.len(), Ordering::Relaxed);
        })?
        .into_iter()
        .rev()
        .collect();
    let out: Vec<Prediction> = speeds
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
        .collect();
    // Counted once per model: two threads that made the same prediction at once (two points
    // of one optimiser batch) count it once, so the count does not depend on their timing.
    if let Entry::Vacant(e) = sim.made().entry(key) {
        if matches!(runs, Runs::Own(_)) {
            sim.simulations.fetch_add(flat.len(), Ordering::Relaxed);
        }
        e.insert(out.clone());
    }
    Ok(out)
}

/// Where a prediction's runs come from: the base model's shared records, or runs of its own
/// from this equilibrium.
enum Runs {
    Shared(Arc<Records>),
    Own(crate::sim::Equilibrium),
}

/// The settings of every run a prediction makes (no contact statistics: the scores do not use
/// them).
fn run_params() -> SimParams {
    SimParams {
        contact_stats: false,
        ..Default::default()
    }
}

/// The seat records (and sample steps) of the model `dynamics`, which has no effects, at the
/// speeds `flat` (`sim`'s, flattened): simulated the first time, read after.
fn base_records(dynamics: &Truck, sim: &SimSpeeds, flat: &[f64]) -> Result<Arc<Records>, SimError> {
    let key = format!("{dynamics:?}");
    if let Some((k, r)) = sim.base().as_ref() {
        if *k == key {
            return Ok(r.clone());
        }
    }
    let eq = dynamics.equilibrium()?;
    let records: Records = flat
        .par_iter()
        .with_max_len(1)
        .map(|&v| {
            let r = dynamics.simulate(&Course::single_obstacle(), v, &eq, &run_params())?;
            Ok((r.seat_accel_ms2, r.dt_s))
        })
        .collect::<Result<_, SimError>>()
        .inspect_err(|_| {
            sim.simulations.fetch_add(flat.len(), Ordering::Relaxed);
        })?;
    let records = Arc::new(records);
    let mut slot = sim.base();
    // Counted unless another thread stored the same records meanwhile; another base model's
    // runs (not stored: the slot keeps the first) were made and are counted too.
    match slot.as_ref() {
        Some((k, r)) if *k == key => Ok(r.clone()),
        Some(_) => {
            sim.simulations.fetch_add(flat.len(), Ordering::Relaxed);
            Ok(records)
        }
        None => {
            sim.simulations.fetch_add(flat.len(), Ordering::Relaxed);
            *slot = Some((key, records.clone()));
            Ok(records)
        }
    }
}

/// The nominal speeds alone, in [`predict`]'s form.
pub(crate) fn nominal(speeds: &[f64]) -> SimSpeeds {
    SimSpeeds::new(speeds.iter().map(|&v| vec![v]).collect())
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
        // Each traced run's actual speed, estimated against the base model; the
        // first pass simulates at the nominal speeds ([`Data::at_speeds`] uses the estimates).
        let run_speeds = if o.use_traces && !set.traces.is_empty() {
            estimate_all(base, &set.traces, "base model")?
        } else {
            vec![]
        };
        let mut d = Data {
            speeds,
            held,
            rows,
            traces,
            s_rel,
            s_band,
            bands_used,
            sim_speeds: std::sync::Arc::new(SimSpeeds::new(vec![])),
            row_sim: vec![],
            trace_sim: vec![],
            row_dlog: vec![],
            trace_dlog: vec![],
            run_speeds,
            slope_simulations: 0,
            jitter: None,
        };
        d.assign(set, RunSpeeds::Nominal, base)?;
        if o.run_speeds != RunSpeeds::Nominal {
            d.remove_jitter(set, base)?;
        }
        Ok(d)
    }

    /// The same data with the runs' speeds `runs` (estimated against `model`), simulated as
    /// `mode` says; the first-order speed slopes of [`RunSpeeds::Corrected`] are `model`'s.
    pub(crate) fn at_speeds(
        &self,
        set: &MeasuredSet,
        runs: Vec<RunSpeed>,
        mode: RunSpeeds,
        model: &Truck,
    ) -> Result<Data, SimError> {
        let mut d = self.clone();
        d.run_speeds = runs;
        d.assign(set, mode, model)?;
        Ok(d)
    }

    /// Take the runs' speed jitter out of the first pass: each run's γRMS row and band levels
    /// are compared with the model's at the run's estimated speed, taken as the model at the
    /// nominal speed times the base model's ratio between the two speeds (one simulation of
    /// the base model per run, once; the effects change that ratio by a small fraction over a
    /// few per cent of speed, where a first-order slope does not hold: γRMS against speed turns
    /// within a per cent or two, d ln γRMS / d ln v ranging from −5 to +7 on the pneumatic
    /// set), and the noise is pooled from the run-to-run scatter that leaves. Without it a
    /// driver's jitter is counted as noise every effect must beat.
    ///
    /// Estimated against the base model, a run's speed can err where a hidden effect reshapes
    /// the transients (docs/lab/discrepancy-run-speeds.md): only estimates that correlate at
    /// [`SEARCH_AGAIN_BELOW`] or more are taken, and the removal is kept only when it lowers
    /// the run-to-run scatter it should explain: the mean, over γRMS and the band
    /// levels, of the pooled variance's ratio (removed / nominal) below 1. Without repeated
    /// runs nothing can check it, and the runs stay at their nominal speeds.
    fn remove_jitter(&mut self, set: &MeasuredSet, base: &Truck) -> Result<(), SimError> {
        // A run's estimate is taken where its trace lines up with the base model's response:
        // below the correlation at which a trace is searched again over the whole speed range
        // (`align::SEARCH_AGAIN_BELOW`), the hidden effect has reshaped the transients the
        // estimate correlates, and the speed it gives is the effect's as much as the driver's.
        let trusted = |r: &RunSpeed| r.estimated && r.correlation >= SEARCH_AGAIN_BELOW;
        let (row_v, trace_v) = self.runs_speeds(set, trusted);
        let nb = self.bands_used;
        let with_bands = nb > 0 && !self.traces.is_empty();
        let zero_rows = vec![0.0; self.rows.len()];
        let zero_traces = vec![vec![0.0; nb]; self.traces.len()];
        let model_free = vec![vec![1.0; nb]; self.speeds.len()];
        let (rows_nominal, bands_nominal) = scatter(self, &zero_rows, &zero_traces, &model_free);
        // Not tried: the scatter at the nominal speeds is the one measured (not the noise
        // level's floored figure), and there is none with the speeds removed.
        let not = |reason: &str| Jitter {
            removed: false,
            reason: reason.into(),
            gamma_scatter_nominal: (rows_nominal.1 > 0).then(|| rms(rows_nominal)),
            gamma_scatter_removed: None,
            band_scatter_nominal: None,
            band_scatter_removed: None,
            gamma_ratio_range: vec![],
            simulations: 0,
        };
        if !self.run_speeds.iter().any(trusted) {
            self.jitter = Some(not(if self.run_speeds.is_empty() {
                "no traces: the runs' speeds are not estimated"
            } else {
                "no run's speed could be estimated"
            }));
            return Ok(());
        }
        if rows_nominal.1 == 0 && bands_nominal.1 == 0 {
            self.jitter = Some(not(
                "one run per speed: no run-to-run scatter can show whether the estimated speeds explain it",
            ));
            return Ok(());
        }
        // The base model at each nominal speed (first) and at every run's estimated speed.
        let mut at: Vec<Vec<f64>> = self.speeds.iter().map(|&v| vec![v]).collect();
        for (&(i, _), &v) in self.rows.iter().zip(&row_v) {
            if !at[i].contains(&v) {
                at[i].push(v);
            }
        }
        for (t, &v) in self.traces.iter().zip(&trace_v) {
            if !at[t.0].contains(&v) {
                at[t.0].push(v);
            }
        }
        let sims = SimSpeeds::new(at);
        let pr = predict(base, &sims, with_bands)?;
        let slot = |i: usize, v: f64| {
            sims.per_speed[i]
                .iter()
                .position(|w| *w == v)
                .expect("simulated")
        };
        let model_bands: Vec<Vec<f64>> = pr.iter().map(|p| p.runs[0].1.clone()).collect();
        let row_dlog: Vec<f64> = self
            .rows
            .iter()
            .zip(&row_v)
            .map(|(&(i, _), &v)| {
                let p = &pr[i].runs;
                (p[slot(i, v)].0.max(1e-12) / p[0].0.max(1e-12)).ln()
            })
            .collect();
        let trace_dlog: Vec<Vec<f64>> = self
            .traces
            .iter()
            .zip(&trace_v)
            .map(|(t, &v)| {
                let p = &pr[t.0].runs;
                let k = slot(t.0, v);
                (0..nb)
                    .map(|b| (p[k].1[b].max(1e-12) / p[0].1[b].max(1e-12)).ln())
                    .collect()
            })
            .collect();
        let gamma_ratio_range: Vec<(f64, f64)> = (0..self.speeds.len())
            .map(|i| {
                let q = pr[i].runs[1..].iter().map(|r| r.0 / pr[i].runs[0].0);
                match q.clone().next() {
                    None => (1.0, 1.0),
                    Some(_) => (
                        q.clone().fold(f64::INFINITY, f64::min),
                        q.fold(f64::NEG_INFINITY, f64::max),
                    ),
                }
            })
            .collect();
        let (rows0, bands0) = scatter(self, &zero_rows, &zero_traces, &model_bands);
        let (rows1, bands1) = scatter(self, &row_dlog, &trace_dlog, &model_bands);
        let ratios: Vec<f64> = [(rows0, rows1), (bands0, bands1)]
            .iter()
            .filter(|(a, _)| a.1 > 0 && a.0 > 0.0)
            .map(|(a, b)| b.0 / a.0)
            .collect();
        let ratio = ratios.iter().sum::<f64>() / ratios.len().max(1) as f64;
        let removed = !ratios.is_empty() && ratio < 1.0;
        let band = |x: (f64, usize)| (x.1 > 0).then(|| rms(x));
        let j = Jitter {
            removed,
            reason: if removed {
                format!(
                    "the runs' estimated speeds explain part of their scatter (pooled variance {:.0} % of the nominal speeds')",
                    100.0 * ratio
                )
            } else {
                format!(
                    "the runs' estimated speeds do not lower their scatter (pooled variance {:.0} % of the nominal speeds'): the runs stay at their nominal speeds",
                    100.0 * ratio
                )
            },
            gamma_scatter_nominal: (rows0.1 > 0).then(|| rms(rows0)),
            gamma_scatter_removed: (rows1.1 > 0).then(|| rms(rows1)),
            band_scatter_nominal: band(bands0),
            band_scatter_removed: band(bands1),
            gamma_ratio_range,
            simulations: sims.simulations(),
        };
        if removed {
            self.row_dlog = row_dlog;
            self.trace_dlog = trace_dlog;
            if rows1.1 > 0 {
                self.s_rel = rms(rows1).max(0.01);
            }
            if bands1.1 > 0 {
                self.s_band = rms(bands1).max(0.03);
            }
        }
        self.jitter = Some(j);
        Ok(())
    }

    /// Per row and per trace: the speed of its run, the estimate of each trace `take` accepts
    /// and the nominal speed of the others. A γRMS row takes the speed of the trace of the same
    /// run: the rows of one speed pair with its traces in run order when there are as many of
    /// each (the files a set's writer makes per run), else every row of that speed takes the
    /// mean of its traces' speeds. Speeds without traces keep the nominal one.
    fn runs_speeds(
        &self,
        set: &MeasuredSet,
        take: impl Fn(&RunSpeed) -> bool,
    ) -> (Vec<f64>, Vec<f64>) {
        let speeds = &self.speeds;
        let idx = |v: f64| speeds.iter().position(|s| *s == v).expect("speed listed");
        let mut row_v: Vec<f64> = self.rows.iter().map(|r| speeds[r.0]).collect();
        let mut trace_v: Vec<f64> = vec![0.0; self.traces.len()];
        for i in 0..speeds.len() {
            // The traces of this speed in run order (then file order), with their speeds.
            let mut tr: Vec<(Option<u32>, &str, usize, f64)> = self
                .run_speeds
                .iter()
                .zip(&set.traces)
                .enumerate()
                .filter(|(_, (_, t))| idx(t.speed_kmh) == i)
                .map(|(k, (r, t))| {
                    let v = if take(r) { r.speed_kmh } else { t.speed_kmh };
                    (t.run, t.file.as_str(), k, v)
                })
                .collect();
            tr.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
            let row_ids: Vec<usize> = (0..self.rows.len())
                .filter(|&r| self.rows[r].0 == i)
                .collect();
            for &(_, _, k, v) in &tr {
                trace_v[k] = v;
            }
            if tr.len() == row_ids.len() {
                for (r, t) in row_ids.iter().zip(&tr) {
                    row_v[*r] = t.3;
                }
            } else if !tr.is_empty() {
                let m = tr.iter().map(|t| t.3).sum::<f64>() / tr.len() as f64;
                row_ids.iter().for_each(|&r| row_v[r] = m);
            }
        }
        (row_v, trace_v)
    }

    /// Which speeds the model is simulated at, and which each row and trace is compared with
    /// (each run at its speed from [`Data::runs_speeds`]).
    fn assign(
        &mut self,
        set: &MeasuredSet,
        mode: RunSpeeds,
        model: &Truck,
    ) -> Result<(), SimError> {
        for r in self.run_speeds.iter_mut() {
            r.used = mode != RunSpeeds::Nominal && r.estimated;
        }
        let (row_v, trace_v) = self.runs_speeds(set, |r| r.used);
        let speeds = &self.speeds;
        let row_i: Vec<usize> = self.rows.iter().map(|r| r.0).collect();
        let trace_i: Vec<usize> = self.traces.iter().map(|t| t.0).collect();
        let mut sim: Vec<Vec<f64>> = vec![vec![]; speeds.len()];
        let mut slot = |i: usize, v: f64| -> usize {
            match sim[i].iter().position(|w| *w == v) {
                Some(k) => k,
                None => {
                    sim[i].push(v);
                    sim[i].len() - 1
                }
            }
        };
        let nb = self.bands_used;
        self.row_dlog = vec![0.0; row_v.len()];
        self.trace_dlog = vec![vec![0.0; nb]; trace_v.len()];
        match mode {
            RunSpeeds::Nominal | RunSpeeds::Simulated => {
                // (Nominal: every run's speed is its nominal one, as `used` is false.)
                self.row_sim = row_i
                    .iter()
                    .zip(&row_v)
                    .map(|(&i, &v)| slot(i, v))
                    .collect();
                self.trace_sim = trace_i
                    .iter()
                    .zip(&trace_v)
                    .map(|(&i, &v)| slot(i, v))
                    .collect();
            }
            RunSpeeds::Corrected => {
                // One simulation per nominal speed, at the mean of its runs' speeds (rows and
                // traces), and each run's prediction to first order in ln(v / mean): the
                // runs of one speed lie within a few per cent of each other, where γRMS and
                // the band levels are smooth in speed. The slopes come from `model` once.
                let mean: Vec<f64> = (0..speeds.len())
                    .map(|i| {
                        let vs: Vec<f64> = row_i
                            .iter()
                            .zip(&row_v)
                            .chain(trace_i.iter().zip(&trace_v))
                            .filter(|(&j, _)| j == i)
                            .map(|(_, &v)| v)
                            .collect();
                        if vs.is_empty() {
                            speeds[i]
                        } else {
                            vs.iter().sum::<f64>() / vs.len() as f64
                        }
                    })
                    .collect();
                let secant = SimSpeeds::new(
                    mean.iter()
                        .map(|&v| vec![v * (1.0 - SLOPE_STEP), v * (1.0 + SLOPE_STEP)])
                        .collect(),
                );
                let pr = predict(model, &secant, nb > 0 && !self.traces.is_empty())?;
                self.slope_simulations = secant.simulations();
                let dl = ((1.0 + SLOPE_STEP) / (1.0 - SLOPE_STEP)).ln();
                let slope = |a: f64, b: f64| (b.max(1e-12) / a.max(1e-12)).ln() / dl;
                for (r, (&i, &v)) in row_i.iter().zip(&row_v).enumerate() {
                    let (lo, hi) = (&pr[i].runs[0], &pr[i].runs[1]);
                    self.row_dlog[r] = slope(lo.0, hi.0) * (v / mean[i]).ln();
                }
                for (t, (&i, &v)) in trace_i.iter().zip(&trace_v).enumerate() {
                    let (lo, hi) = (&pr[i].runs[0], &pr[i].runs[1]);
                    for b in 0..nb {
                        self.trace_dlog[t][b] = slope(lo.1[b], hi.1[b]) * (v / mean[i]).ln();
                    }
                }
                self.row_sim = row_i.iter().map(|&i| slot(i, mean[i])).collect();
                self.trace_sim = trace_i.iter().map(|&i| slot(i, mean[i])).collect();
            }
        }
        // A speed with neither rows nor traces is still simulated (the per-speed views).
        for (i, s) in sim.iter_mut().enumerate() {
            if s.is_empty() {
                s.push(speeds[i]);
            }
        }
        self.sim_speeds = std::sync::Arc::new(SimSpeeds::new(sim));
        Ok(())
    }

    /// The model's γRMS for row `r` (at its run's speed).
    pub(crate) fn row_model(&self, pred: &[Prediction], r: usize) -> f64 {
        pred[self.rows[r].0].runs[self.row_sim[r]].0 * self.row_dlog[r].exp()
    }

    /// The model's RMS in band `b` for trace `t` (at its run's speed).
    pub(crate) fn trace_model(&self, pred: &[Prediction], t: usize, b: usize) -> f64 {
        pred[self.traces[t].0].runs[self.trace_sim[t]].1[b] * self.trace_dlog[t][b].exp()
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
        for (r, &(i, g)) in self.rows.iter().enumerate() {
            if self.held[i] == fit {
                continue;
            }
            let m = self.row_model(pred, r);
            out.push((Term::Row(r), (g - m) / (self.s_rel * m.max(1e-6))));
        }
        for (t, (i, lb, noise, dt)) in self.traces.iter().enumerate() {
            if self.held[*i] == fit {
                continue;
            }
            for b in 0..self.bands_used {
                // The measured spectrum carries the sensor noise: add its share of the band.
                let (lo, hi) = BANDS[b];
                let pn = noise * noise * (hi - lo) / (0.5 / dt);
                let m = (self.trace_model(pred, t, b).powi(2) + pn)
                    .sqrt()
                    .max(1e-9)
                    .ln();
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
            for (r, row) in self.rows.iter().enumerate() {
                if row.0 == i {
                    gm += row.1;
                    pm += self.row_model(pred, r);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::{Effect, Effects};
    use crate::tire::TireSet;
    use crate::vehicle::Vehicle;

    fn truck(effects: &[&str]) -> Truck {
        let t = Truck::new(Vehicle::fd20(), TireSet::builtin("pneumatic").unwrap()).unwrap();
        let e = effects
            .iter()
            .map(|s| Effect::parse(s, "test").unwrap())
            .collect();
        t.with_effects(Effects(e))
    }

    /// What [`predict`] must equal: each run simulated by the truck itself.
    fn direct(t: &Truck, speeds: &[Vec<f64>]) -> Vec<Vec<u64>> {
        let eq = t.equilibrium().unwrap();
        speeds
            .iter()
            .map(|vs| {
                vs.iter()
                    .map(|&v| {
                        let r = t
                            .simulate(&Course::single_obstacle(), v, &eq, &run_params())
                            .unwrap();
                        let (g, _) = criteria::gamma_rms(
                            &r.seat_accel_ms2,
                            r.dt_s,
                            &GammaRmsSettings::default(),
                        );
                        g.to_bits()
                    })
                    .collect()
            })
            .collect()
    }

    fn bits(p: &[Prediction]) -> Vec<Vec<u64>> {
        p.iter()
            .map(|s| s.runs.iter().map(|r| r.0.to_bits()).collect())
            .collect()
    }

    /// The stored predictions and the base model's shared records give the bits a truck's own
    /// runs give, and each simulation is counted once: the base model's runs serve the mount's
    /// resonance, a repeated model is not simulated again, another effect is.
    #[test]
    fn stored_and_shared_runs_are_the_trucks_own() {
        let speeds = vec![vec![3.0, 3.1], vec![9.0]];
        let sim = SimSpeeds::new(speeds.clone());
        let mount = truck(&["sensor-mount-resonance:freq_hz=15,damping_ratio=0.1"]);
        let stiff = truck(&["stiffness-error:front_factor=1.1,rear_factor=0.95"]);
        // The mount first: the base records are made for it.
        assert_eq!(
            bits(&predict(&mount, &sim, true).unwrap()),
            direct(&mount, &speeds)
        );
        assert_eq!(sim.simulations(), 3);
        let base = truck(&[]);
        assert_eq!(
            bits(&predict(&base, &sim, false).unwrap()),
            direct(&base, &speeds)
        );
        assert_eq!(
            bits(&predict(&mount, &sim, true).unwrap()),
            direct(&mount, &speeds)
        );
        assert_eq!(sim.simulations(), 3);
        assert_eq!(
            bits(&predict(&stiff, &sim, true).unwrap()),
            direct(&stiff, &speeds)
        );
        assert_eq!(
            bits(&predict(&stiff, &sim, true).unwrap()),
            direct(&stiff, &speeds)
        );
        assert_eq!(sim.simulations(), 6);
        // The resonance changes what is read: the shared records are not returned unfiltered.
        assert_ne!(direct(&mount, &speeds), direct(&base, &speeds));
    }

    fn synthetic(runs: usize, dir: &std::path::Path) -> MeasuredSet {
        let spec = crate::discrepancy::synth::SynthSpec {
            tire: "pneumatic".into(),
            effects: Effects::default(),
            noise_ms2: 0.05,
            seed: 3,
            speeds_kmh: vec![3.0, 6.0, 9.0, 12.0],
            runs_per_speed: runs,
            speed_jitter: 0.02,
            traces: true,
            sample_rate_hz: 1000.0,
            forms: vec![],
            coloured_noise: None,
        };
        crate::discrepancy::synth::synth(&spec, dir).unwrap();
        MeasuredSet::load(dir).unwrap()
    }

    /// When the jitter's removal is not tried, the record says what was measured: the
    /// runs' scatter at the nominal speeds where there are repeats (not the noise level's
    /// floored or default figure), and no scatter "with the speeds removed".
    #[test]
    fn an_untried_removal_reports_only_what_was_measured() {
        let base = truck(&[]);
        let dir = tempfile::tempdir().unwrap();
        let two = synthetic(2, dir.path());
        let o = Options {
            use_traces: false,
            ..Options::default()
        };
        let d = Data::new(&two, &o, &base).unwrap();
        let j = d.jitter.as_ref().unwrap();
        assert!(!j.removed && j.reason.contains("no traces"), "{j:?}");
        assert_eq!(j.gamma_scatter_removed, None);
        // The pooled scatter of the rows' ratios to their speed's mean, by hand.
        let (mut ss, mut dof) = (0.0, 0);
        for v in two.speeds() {
            let g: Vec<f64> = two.rows.iter().filter(|r| r.0 == v).map(|r| r.1).collect();
            let m = g.iter().sum::<f64>() / g.len() as f64;
            ss += g.iter().map(|x| (x / m - 1.0).powi(2)).sum::<f64>();
            dof += g.len() - 1;
        }
        let by_hand = (ss / dof as f64).sqrt();
        assert_eq!(j.gamma_scatter_nominal, Some(by_hand));

        let dir = tempfile::tempdir().unwrap();
        let one = synthetic(1, dir.path());
        let d = Data::new(&one, &Options::default(), &base).unwrap();
        let j = d.jitter.as_ref().unwrap();
        assert!(
            !j.removed && j.reason.contains("one run per speed"),
            "{j:?}"
        );
        assert_eq!(
            (j.gamma_scatter_nominal, j.gamma_scatter_removed),
            (None, None)
        );
        assert_eq!(d.s_rel, 0.03, "the default without repeats");
    }
}
