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
use super::select::{Ctx, Fitted};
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

/// The inclusion probability of each tested effect: `tests` are (effect, model with it, model
/// without it).
pub(crate) fn inclusion(
    ctx: &Ctx,
    tests: &[(&'static str, Fitted, Fitted)],
    chosen: &[&'static str],
    seed: u64,
    resamples: usize,
) -> Result<Vec<Inclusion>, Error> {
    if tests.is_empty() {
        return Ok(vec![]);
    }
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
    let mut pairs = vec![];
    for (e, with, without) in tests {
        crate::cancel::check("the discrepancy run", Some(super::calibrate::RERUN))?;
        pairs.push((*e, index(with, &mut models)?, index(without, &mut models)?));
    }
    // The fitted terms are the same for every model: one resample weighs them all.
    let terms = residuals(&ctx.cal(vec![], true, false), &[])?;
    let wins: Vec<Vec<bool>> = (0..resamples)
        .into_par_iter()
        .map(|b| {
            let w = resample(ctx.data, &terms, resample_seed(seed, 2, b));
            let bics: Vec<f64> = models.iter().map(|m| m.bic(&w)).collect();
            pairs
                .iter()
                .map(|(_, a, b)| bics[*b] - bics[*a] > 10.0)
                .collect()
        })
        .collect();
    Ok(pairs
        .iter()
        .enumerate()
        .map(|(p, (e, ..))| Inclusion {
            effect: e.to_string(),
            chosen: chosen.contains(e),
            probability: wins.iter().filter(|w| w[p]).count() as f64 / resamples.max(1) as f64,
            resamples,
        })
        .collect())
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
