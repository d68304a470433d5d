//! Compare step: where the base model and the measurements disagree, per speed, per band and
//! per part of the crossing, and the overlays of measured against simulated traces.

use rayon::prelude::*;
use serde::Serialize;

use super::align::RunSpeed;
use super::measured::{MeasuredSet, Trace};
use super::spectra::{at, fingerprint, lowpassed_with_onset};
use crate::error::SimError;
use crate::road::Course;
use crate::sim::SimParams;
use crate::truck::Truck;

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
    /// 10 Hz low-passed, the trace aligned on the simulation by cross-correlation at the run's
    /// estimated speed), mean over traces, per part of the crossing: front-axle impact,
    /// rear-axle impact, free decay.
    pub phase_residual: Option<PhaseResidual>,
    /// Each traced run's estimated speed and alignment (empty without traces).
    pub run_speeds: Vec<RunSpeed>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PhaseResidual {
    pub front_impact: f64,
    pub rear_impact: f64,
    pub free_decay: f64,
}

/// Measured against simulated at one speed (10 Hz low-passed, 200 Hz; time from the simulated
/// first impact, the trace aligned by cross-correlation), with the band spectra.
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

fn raw_trace(truck: &Truck, v: f64) -> Result<(Vec<f64>, f64), SimError> {
    let eq = truck.equilibrium()?;
    let p = SimParams {
        contact_stats: false,
        ..Default::default()
    };
    let r = truck.simulate(&Course::single_obstacle(), v, &eq, &p)?;
    Ok((r.seat_accel_ms2, r.dt_s))
}

/// The run's speed (estimated when the workflow uses it, else nominal) and the trace's 10 Hz
/// low-passed signal.
fn aligned(tr: &Trace, run: Option<&RunSpeed>) -> (f64, Vec<f64>) {
    (
        run.filter(|r| r.used).map_or(tr.speed_kmh, |r| r.speed_kmh),
        lowpassed_with_onset(&tr.accel_ms2, tr.dt_s).0,
    )
}

/// The trace's sample at the simulation's onset sample `os` (step `sdt`): by the
/// cross-correlation alignment when the run has one, else the trace's own onset.
fn measured_onset(tr: &Trace, run: Option<&RunSpeed>, os: usize, sdt: f64) -> usize {
    match run {
        Some(r) => {
            let k = (r.offset_s - tr.t0_s + os as f64 * sdt) / tr.dt_s;
            k.round().max(0.0) as usize
        }
        None => lowpassed_with_onset(&tr.accel_ms2, tr.dt_s).1,
    }
}

pub(crate) fn phase_residuals(
    set: &MeasuredSet,
    base: &Truck,
    runs: &[RunSpeed],
) -> Result<Option<PhaseResidual>, SimError> {
    if set.traces.is_empty() {
        return Ok(None);
    }
    let wb = set.vehicle.wheelbase_m;
    let per: Vec<[f64; 3]> = set
        .traces
        .par_iter()
        .enumerate()
        .map(|(k, tr)| {
            let (v, m) = aligned(tr, runs.get(k));
            let (sraw, sdt) = raw_trace(base, v)?;
            let (sl, os) = lowpassed_with_onset(&sraw, sdt);
            let om = measured_onset(tr, runs.get(k), os, sdt);
            let tau = wb / (v / 3.6);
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

pub(crate) fn overlays(
    set: &MeasuredSet,
    base: &Truck,
    aug: &Truck,
    runs: &[RunSpeed],
) -> Result<Vec<Overlay>, SimError> {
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
            let k = set
                .traces
                .iter()
                .position(|t| t.speed_kmh == v)
                .expect("picked from the traces");
            let tr = &set.traces[k];
            let (va, m) = aligned(tr, runs.get(k));
            let (braw, bdt) = raw_trace(base, va)?;
            let (araw, adt) = raw_trace(aug, va)?;
            let (bl, ob) = lowpassed_with_onset(&braw, bdt);
            // Both simulations share their time origin: the augmented one on the base's onset.
            let (al, _) = lowpassed_with_onset(&araw, adt);
            let om = measured_onset(tr, runs.get(k), ob, bdt);
            let time_s: Vec<f64> = (0..700).map(|k| -0.5 + k as f64 * 0.005).collect();
            Ok(Overlay {
                speed_kmh: v,
                trace: tr.file.clone(),
                measured_ms2: time_s.iter().map(|&t| at(&m, om, tr.dt_s, t)).collect(),
                base_ms2: time_s.iter().map(|&t| at(&bl, ob, bdt, t)).collect(),
                augmented_ms2: time_s.iter().map(|&t| at(&al, ob, adt, t)).collect(),
                time_s,
                bands_measured: fingerprint(&tr.accel_ms2, tr.dt_s).0,
                bands_base: fingerprint(&braw, bdt).0,
                bands_augmented: fingerprint(&araw, adt).0,
            })
        })
        .collect()
}
