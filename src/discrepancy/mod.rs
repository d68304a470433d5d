//! The model-discrepancy workflow: compare a measurement set with the base model, explain the
//! gap by calibrating each catalogued physical effect ([`crate::effects`]) with the optimisation
//! driver, score the candidates by BIC on fitted speeds and by their error on held-out speeds,
//! name the winner (or "no significant missing effect"), and write the augmented model.

pub mod align;
pub mod benchmark;
pub mod forms;
pub mod measured;
pub mod synth;

mod calibrate;
pub mod compare;
mod data;
pub mod spectra;

use serde::Serialize;

use crate::effects::{params, Effects, CATALOGUE};
use crate::error::Error;
use crate::truck::Truck;
use calibrate::{calibrate, Calibration};
use compare::{overlays, phase_residuals};
pub use compare::{Compare, Overlay, PhaseResidual};
use data::{nominal, predict, Data};
use measured::MeasuredSet;
pub use spectra::{fingerprint, fingerprint_quiet, BANDS};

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
    /// Show a progress bar (calibrations) on standard error when it is a terminal.
    pub progress: bool,
    /// Simulate each traced run at the speed estimated from its trace ([`align`]) instead of
    /// the nominal one. Off by default: on the shared stiffer-tires example the estimates
    /// err by up to 4 % at some speeds (the 8 % stiffer tires reshape the transients the
    /// estimate correlates) and the held-out gap after grows from 1.5 % to 4.7 %, though both
    /// fitted factors land within 0.1 % of the disclosed 1.08. The estimates are reported
    /// either way.
    pub estimate_speeds: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            held_out_every: 3,
            evaluations_per_param: 60,
            seed: 1,
            use_traces: true,
            progress: false,
            estimate_speeds: false,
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

/// Run the workflow on a measurement set.
pub fn run(set: &MeasuredSet, o: &Options) -> Result<Outcome, Error> {
    // One step per calibration: the catalogue, the refit of the winner and (for a mix) the
    // second-effect candidates, added to the length when they start.
    let bar = crate::progress::bar(
        CATALOGUE.len() as u64 + 1,
        "discrepancy",
        "calibrations",
        o.progress,
    );
    let base = Truck::new(set.vehicle.clone(), set.tires.clone())?;
    let data = Data::new(set, o, &base)?;
    let with_bands = !data.traces.is_empty();
    let base_pred = predict(&base, &data.sim_speeds, with_bands)?;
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
            phase_residuals(set, &base, &data.run_speeds)?
        } else {
            None
        },
        run_speeds: data.run_speeds.clone(),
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
        let (x, evals) = calibrate(&base, &data, vec![name], true, o, &bar)?;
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
        let (x, _) = calibrate(&base, &data, vec![name], false, o, &bar)?;
        let cal = Calibration {
            base: &base,
            names: vec![name],
            data: &data,
            fit_only: false,
        };
        let (c0, _, _) = cal.chi2_at(&x)?;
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
            bar.inc_length(1);
            let xf = calibrate(&base, &data, vec![name], true, o, &bar)?.0;
            let (c, n, _) = calf.chi2_at(&xf)?;
            (c, n)
        };
        // Only a clear misfit (χ² per term above 2) is worth a second effect, and the pair must
        // both win on evidence and cut the remaining held-out gap by a quarter: a calibration
        // that merely absorbs noise does not generalise to the held-out speeds.
        if c_one > 2.0 * n_one as f64 {
            bar.inc_length(CATALOGUE.len() as u64 - 1);
            let bic_one = best.bic;
            let mut best_pair: Option<(f64, &'static str)> = None;
            for other in CATALOGUE.iter().copied().filter(|n| *n != name) {
                let (x2, _) = calibrate(&base, &data, vec![name, other], true, o, &bar)?;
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

    bar.finish_and_clear();
    let augmented = base.clone().with_effects(effects.clone());
    // At the nominal speeds: what `sweep --model` on the written model file gives.
    let aug_pred_gamma: Vec<f64> = predict(&augmented, &nominal(&data.speeds), false)?
        .iter()
        .map(|p| p.gamma)
        .collect();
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
            overlays(set, &base, &augmented, &data.run_speeds)?
        } else {
            vec![]
        },
    })
}
