//! Calibration of one or more catalogue effects against the data: an [`Objective`] for the
//! optimisation driver over the effects' normalised parameter box.

use indicatif::ProgressBar;

use super::data::{predict, Data, Prediction};
use crate::effects::{params, Effect, Effects, Param};
use crate::error::{Error, SimError};
use crate::objective::Evaluation;
use crate::optimise::{optimise, Objective};
use crate::truck::Truck;

/// What an interrupted run tells the user: the workflow keeps no journal, nothing is written.
pub(crate) const RERUN: &str = "nothing was written; rerun the same command to start again";

/// Calibration of one or more effects (normalised box [0, 1]^k).
pub(crate) struct Calibration<'a> {
    pub(crate) base: &'a Truck,
    pub(crate) names: Vec<&'static str>,
    pub(crate) data: &'a Data,
    /// Fit on the fitted speeds only (else on all).
    pub(crate) fit_only: bool,
    /// The box is each parameter's plausible range ([`crate::limits::effect_param`]), not the
    /// calibration box: the refit of a fit that stopped on the calibration box's edge
    /// (docs/model.md#effects). The coordinates stay normalised on the calibration box, so a wide
    /// point lies outside [0, 1].
    pub(crate) wide: bool,
    /// Effects with a flexible form fit it ([`fitted_params`]): the damping law's quadratic
    /// terms are free, else held at 0.
    pub(crate) flexible: bool,
}

impl Calibration<'_> {
    /// Each coordinate's limits in the normalised box: [0, 1], or the plausible range.
    pub(crate) fn bounds(&self) -> Vec<(f64, f64)> {
        bounds(&self.names, self.wide, self.flexible)
    }

    /// `x` clamped into [`Self::bounds`].
    pub(crate) fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.bounds())
            .map(|(v, (lo, hi))| v.clamp(lo, hi))
            .collect()
    }

    pub(crate) fn effects(&self, x: &[f64]) -> Effects {
        let mut k = 0;
        Effects(
            self.names
                .iter()
                .map(|n| {
                    let free = fitted_params(n, self.flexible).len();
                    // The parameters held fixed (the last of the list) keep their neutral value.
                    let values = params(n)
                        .expect("catalogue")
                        .iter()
                        .enumerate()
                        .map(|(i, p)| {
                            if i >= free {
                                return p.neutral;
                            }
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

    pub(crate) fn chi2_at(&self, x: &[f64]) -> Result<(f64, usize, Vec<Prediction>), SimError> {
        let truck = self.base.clone().with_effects(self.effects(x));
        let pred = predict(&truck, &self.data.sim_speeds, !self.data.traces.is_empty())?;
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
            .map(|n| fitted_params(n, self.flexible).len())
            .sum()
    }

    fn project(&self, x: &[f64]) -> Result<(Vec<f64>, f64), Error> {
        let p = self.clamp(x);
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

/// Effects whose shape is not known in advance and so have a flexible form: the
/// speed-dependent damping, whose quadratic terms (`front_curv`, `rear_curv`, the last two of its
/// parameters) bend the per-axle law like Table II-8 [R §II-3].
pub(crate) fn has_flexible_form(name: &str) -> bool {
    name == "speed-dependent-damping"
}

/// The parameters of `name` a calibration fits, in order: the catalogue's, without the damping
/// law's quadratic terms unless `flexible` (they then stay at their neutral 0: the straight
/// line C10 + slope (v − 10 km/h) per axle).
pub(crate) fn fitted_params(name: &str, flexible: bool) -> &'static [Param] {
    let ps = params(name).expect("catalogue");
    if has_flexible_form(name) && !flexible {
        &ps[..ps.len() - 2]
    } else {
        ps
    }
}

/// The normalised limits of every fitted parameter of `names`: the calibration box [0, 1], or
/// (when `wide`) each parameter's plausible range.
pub(crate) fn bounds(names: &[&'static str], wide: bool, flexible: bool) -> Vec<(f64, f64)> {
    names
        .iter()
        .flat_map(|n| {
            fitted_params(n, flexible).iter().map(move |p| match wide {
                false => (0.0, 1.0),
                true => wide_bounds(n, p),
            })
        })
        .collect()
}

/// A normalised coordinate within 10⁻³ of the box's span from one of its limits `(lo, hi)`.
pub(crate) fn on_limit(x: f64, (lo, hi): (f64, f64)) -> bool {
    x <= lo + 1e-3 || x >= hi - 1e-3
}

/// The plausible range of parameter `p` of effect `name` in `p`'s normalised calibration box.
fn wide_bounds(name: &str, p: &Param) -> (f64, f64) {
    let l =
        crate::limits::effect_param(name, p.name).expect("every catalogue parameter has a range");
    let span = p.hi - p.lo;
    ((l.lo - p.lo) / span, (l.hi - p.lo) / span)
}

/// One global calibration of `cal` (CMA-ES with IPOP restarts, `evaluations_per_param` per
/// fitted parameter, at least 40): the best point and the evaluations spent.
pub(crate) fn calibrate(
    cal: &Calibration,
    seed: u64,
    evaluations_per_param: usize,
    bar: &ProgressBar,
) -> Result<(Vec<f64>, usize), Error> {
    // Between calibrations: a Ctrl-C stops here, before any output is written, so nothing
    // half-written is left behind.
    crate::cancel::check("the discrepancy run", Some(RERUN))?;
    let k = cal.dim();
    let budget = (evaluations_per_param * k).max(40);
    let out = optimise(cal, "cmaes", seed, budget, 4, None, false, None)?;
    let best = out
        .best_index
        .map(|i| out.entries[i].projected.clone())
        .unwrap_or_else(|| vec![0.5; k]);
    bar.inc(1);
    Ok((best, out.evaluations))
}
