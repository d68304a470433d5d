//! Evidence for the models and the effects: BIC weights, exp(−BIC/2) normalised
//! over every model fitted (the base model, each effect alone, the joint fits of the selection
//! and the generic discrepancy), and bootstrap inclusion probabilities: how often, over seeded
//! resamples of the runs, each decision of the selection (an effect's ΔBIC > 10 against the
//! model without it) holds, each model refitted on the resample by a weighted Gauss–Newton step
//! on its Jacobian at its fit (a linearised refit: no simulation per resample).

use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;

use super::local::{jacobian, residuals, step};
use super::select::{predicts_better, Ctx, Fitted};
use super::uncertainty::{resample, resample_seed};
use crate::error::Error;

/// exp(−(BIC − min)/2), normalised to sum 1.
pub(crate) fn bic_weights(bics: &[f64]) -> Vec<f64> {
    let m = bics.iter().copied().fold(f64::INFINITY, f64::min);
    let w: Vec<f64> = bics.iter().map(|b| (-(b - m) / 2.0).exp()).collect();
    let s: f64 = w.iter().sum();
    w.iter().map(|v| v / s).collect()
}

/// One model's evidence.
#[derive(Debug, Clone, Serialize)]
pub struct ModelScore {
    /// The effects of the model (empty: the base model; ["generic"]: the generic discrepancy).
    pub effects: Vec<String>,
    pub n_params: usize,
    pub chi2_fit: f64,
    pub bic: f64,
    pub chi2_held_out: f64,
    pub gap_held_out: f64,
    pub bic_weight: f64,
}

/// How often an effect's test of the final decision holds over bootstrap resamples.
#[derive(Debug, Clone, Serialize)]
pub struct Inclusion {
    pub effect: String,
    /// Whether the effect is in the chosen model.
    pub chosen: bool,
    /// The fraction of resamples in which the model with it beats the model without it by
    /// ΔBIC > 10.
    pub probability: f64,
    pub resamples: usize,
}

/// Linearised refit pieces of one model: residuals and Jacobian at its fit.
struct Lin {
    names: Vec<&'static str>,
    r: DVector<f64>,
    j: Option<nalgebra::DMatrix<f64>>,
    ln_n: f64,
}

impl Lin {
    fn bic(&self, w: &DVector<f64>) -> f64 {
        let (chi2, k) = match &self.j {
            Some(j) => {
                let fitted = match step(j, &self.r, w, 0.0) {
                    Some(d) => &self.r + j * d,
                    None => self.r.clone(),
                };
                (fitted.component_mul(&fitted).dot(w), j.ncols())
            }
            None => (self.r.component_mul(&self.r).dot(w), 0),
        };
        chi2 + k as f64 * self.ln_n
    }
}

/// The bootstrap's answer: each tested effect's inclusion probability, and how often the
/// selection's whole decision replays.
pub(crate) struct Bootstrap {
    pub(crate) inclusion: Vec<Inclusion>,
    /// The fraction of resamples in which the decision comes out as the selection's
    /// ([`Stability`]).
    pub(crate) stability: Stability,
}

/// How often, over the inclusion bootstrap's resamples, the selection's decision replays: with
/// effects chosen, the single effect of lowest BIC is one of them and pays over the base model,
/// every chosen effect's test passes and no other tested effect's does; with none chosen, the
/// base model is within the noise or the single effect of lowest BIC does not pay. A test
/// passes as the selection's own test does: ΔBIC > 10 on the resampled fitted speeds and,
/// unchanged from the original fits, a clearly better prediction of the held-out speeds. The
/// raw input of the verdict's confidence ([`super::confidence`]).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Stability {
    pub replayed: usize,
    pub resamples: usize,
}

impl Stability {
    /// The replayed fraction, kept off 0 and 1 by half a resample ((k + ½)/(B + 1)) so that
    /// its log-odds are finite.
    pub fn fraction(&self) -> f64 {
        (self.replayed as f64 + 0.5) / (self.resamples as f64 + 1.0)
    }
}

/// The inclusion probability of each tested effect (`tests` are (effect, model with it, model
/// without it)) and the stability of the whole decision: the base model `base`, the single
/// fits `singles` and the `chosen` effects replayed on each resample.
pub(crate) fn inclusion(
    ctx: &Ctx,
    base: &Fitted,
    singles: &[Fitted],
    tests: &[(&'static str, Fitted, Fitted)],
    chosen: &[&'static str],
    seed: u64,
    resamples: usize,
) -> Result<Bootstrap, Error> {
    let mut models: Vec<Lin> = vec![];
    let index = |f: &Fitted, models: &mut Vec<Lin>| -> Result<usize, Error> {
        if let Some(i) = models.iter().position(|m| m.names == f.names) {
            return Ok(i);
        }
        let cal = ctx.cal_of(f, true);
        let r = residuals(&cal, &f.x)?;
        let j = if f.x.is_empty() {
            None
        } else {
            Some(jacobian(&cal, &f.x, &r)?)
        };
        models.push(Lin {
            names: f.names.clone(),
            ln_n: (r.len() as f64).ln(),
            r: DVector::from_iterator(r.len(), r.iter().map(|t| t.1)),
            j,
        });
        Ok(models.len() - 1)
    };
    // The held-out speeds are not resampled: whether a model predicts them better is the
    // original fits' answer in every resample.
    let mut pairs = vec![];
    let mut held_ok = vec![];
    for (e, with, without) in tests {
        crate::cancel::check("the discrepancy run", Some(super::calibrate::RERUN))?;
        pairs.push((*e, index(with, &mut models)?, index(without, &mut models)?));
        held_ok.push(predicts_better(without, with));
    }
    let base_i = index(base, &mut models)?;
    let mut single_i = vec![];
    for f in singles {
        crate::cancel::check("the discrepancy run", Some(super::calibrate::RERUN))?;
        single_i.push((f.names[0], index(f, &mut models)?, predicts_better(base, f)));
    }
    let n_fit = base.n_fit;
    // The fitted terms are the same for every model: one resample weighs them all.
    let terms = residuals(&ctx.cal(vec![], true, false), &[])?;
    let draws: Vec<(Vec<bool>, bool)> = (0..resamples)
        .into_par_iter()
        .map(|b| {
            let w = resample(ctx.data, &terms, resample_seed(seed, 2, b));
            let bics: Vec<f64> = models.iter().map(|m| m.bic(&w)).collect();
            let wins: Vec<bool> = pairs
                .iter()
                .map(|(_, a, b)| bics[*b] - bics[*a] > 10.0)
                .collect();
            // The base model has no parameter: its BIC is its χ².
            let base_chi2 = bics[base_i];
            // The forward selection's first step: the single effect of lowest BIC, if it pays.
            let first = single_i
                .iter()
                .min_by(|a, b| bics[a.1].total_cmp(&bics[b.1]))
                .filter(|(_, i, held)| *held && bics[base_i] - bics[*i] > 10.0);
            let replays = if chosen.is_empty() {
                super::select::within_noise(base_chi2, n_fit) || first.is_none()
            } else {
                first.is_some_and(|(n, ..)| chosen.contains(n))
                    && pairs
                        .iter()
                        .zip(&wins)
                        .zip(&held_ok)
                        .all(|(((e, ..), won), held)| chosen.contains(e) == (*won && *held))
            };
            (wins, replays)
        })
        .collect();
    Ok(Bootstrap {
        inclusion: pairs
            .iter()
            .enumerate()
            .map(|(p, (e, ..))| Inclusion {
                effect: e.to_string(),
                chosen: chosen.contains(e),
                probability: draws.iter().filter(|w| w.0[p]).count() as f64
                    / resamples.max(1) as f64,
                resamples,
            })
            .collect(),
        stability: Stability {
            replayed: draws.iter().filter(|d| d.1).count(),
            resamples,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::bic_weights;

    #[test]
    fn weights_sum_to_one_and_follow_bic() {
        let w = bic_weights(&[100.0, 102.0, 140.0]);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((w[1] / w[0] - (-1.0f64).exp()).abs() < 1e-12);
        assert!(w[2] < 1e-8);
    }
}
