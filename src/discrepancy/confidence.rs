//! The verdict's confidence: the probability that it is right, for a measurement set drawn from
//! the stated prior ([`super::prior`]). A logistic map from what the run itself shows — how
//! often its decision replays over bootstrap resamples ([`Stability`]), whether a named
//! parameter stopped on a limit ([`super::Status::Doubtful`]), whether the verdict is
//! "unexplained" — fitted on the sets of one seed by `tirelab discrepancy-calibration --fit`
//! and checked on the sets of another (docs/guide/discrepancy.md#confidence).
//!
//! The bootstrap replay alone is not a probability: it measures how stable the decision is
//! against the scatter of the runs, not whether the effect named is the one hidden (a stand-in
//! effect can replay every time), nor how often effects too weak to see hide behind "no
//! effect". The map turns it into one, for data like the prior's.

use serde::{Deserialize, Serialize};

use super::evidence::Stability;
use super::{Outcome, Status};

/// What the map reads from an outcome.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Features {
    /// ln(q / (1 − q)) of the replayed fraction q ([`Stability::fraction`]).
    pub stability_log_odds: f64,
    pub doubtful: bool,
    pub unexplained: bool,
    /// No effect named (the base model stands).
    pub no_effect: bool,
    /// The best single effect's ΔBIC over the base model: how near an effect came to being
    /// named (read for "no effect" verdicts).
    pub best_delta_bic: f64,
    /// The named effect's BIC margin over the runner-up single effect (read for named
    /// verdicts; none for a mix or no name).
    pub evidence_margin: Option<f64>,
}

impl Features {
    pub fn of(out: &Outcome) -> Features {
        let best = out
            .ranking
            .iter()
            .filter(|c| c.name != "none")
            .map(|c| c.delta_bic)
            .fold(f64::NEG_INFINITY, f64::max);
        Features {
            best_delta_bic: best,
            evidence_margin: out.evidence_margin.filter(|_| out.second_effect.is_none()),
            ..Features::new(
                &out.verdict_stability,
                out.status == Status::Doubtful,
                out.named_effect.as_deref(),
            )
        }
    }

    fn new(s: &Stability, doubtful: bool, named: Option<&str>) -> Features {
        let q = s.fraction();
        Features {
            stability_log_odds: (q / (1.0 - q)).ln(),
            doubtful,
            unexplained: named == Some("unexplained"),
            no_effect: named.is_none(),
            best_delta_bic: f64::NAN,
            evidence_margin: None,
        }
    }

    /// The map's inputs, in [`Map::coefficients`] order (the first is the intercept's 1).
    /// Evidence enters in units of 10 (the selection's threshold), clamped to ±30 so that one
    /// overwhelming set does not set a slope.
    fn row(&self) -> [f64; N] {
        let ind = |b: bool| f64::from(u8::from(b));
        let named = !self.no_effect && !self.unexplained;
        let clamp = |x: f64| {
            if x.is_finite() {
                x.clamp(-30.0, 30.0) / 10.0
            } else {
                0.0
            }
        };
        [
            1.0,
            self.stability_log_odds,
            ind(self.doubtful),
            ind(self.unexplained),
            ind(self.no_effect),
            ind(self.no_effect) * clamp(self.best_delta_bic),
            ind(named) * self.evidence_margin.map_or(3.0, |m| clamp(m.max(0.0))),
        ]
    }
}

/// Inputs of the map ([`Features::row`]).
const N: usize = 7;

/// p = 1 / (1 + exp(−c·f)) over the features f of an outcome ([`Features`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Map {
    /// Intercept; stability log-odds; doubtful; unexplained; no effect; (no effect) × the best
    /// single ΔBIC / 10; (an effect named) × its margin over the runner-up / 10 (a mix: 3).
    pub coefficients: [f64; N],
}

/// The shipped map: fitted by `tirelab discrepancy-calibration --seed 1 --sets 200 --fit`
/// (its `confidence_map.json`; docs/guide/discrepancy.md#confidence), checked on seed 2 by
/// tests/discrepancy_confidence.rs.
pub const MAP: Map = Map {
    coefficients: [
        -0.562_171_943_540_171_1,
        0.220_140_754_270_960_2,
        -2.848_777_380_319_495_6,
        -1.195_038_246_028_504_7,
        0.655_647_633_663_805_6,
        -0.836_215_853_106_972_7,
        0.477_798_693_170_491_1,
    ],
};

impl Map {
    pub fn probability(&self, f: &Features) -> f64 {
        let z: f64 = self
            .coefficients
            .iter()
            .zip(f.row())
            .map(|(c, x)| c * x)
            .sum();
        1.0 / (1.0 + (-z).exp())
    }
}

/// The confidence of an outcome's verdict under the shipped map.
pub fn of(out: &Outcome) -> f64 {
    MAP.probability(&Features::of(out))
}

/// The ridge weight on every coefficient but the intercept: a prior N(0, 1/λ) that keeps a
/// feature the training sets barely show (a handful of doubtful verdicts) from a coefficient
/// it cannot support.
const RIDGE: f64 = 0.1;

/// Fit the map to (features, verdict right) by penalised maximum likelihood (Newton's method
/// on the logistic log-likelihood with a ridge of 0.1 on every coefficient but the intercept).
/// A column that never varies keeps a zero coefficient.
pub fn fit(samples: &[(Features, bool)]) -> Map {
    let n = N;
    let rows: Vec<[f64; N]> = samples.iter().map(|(f, _)| f.row()).collect();
    let used: Vec<bool> = (0..n)
        .map(|j| j == 0 || rows.iter().any(|r| r[j] != rows[0][j]))
        .collect();
    let mut c = [0.0; N];
    for _ in 0..100 {
        let mut g = nalgebra::DVector::<f64>::zeros(n);
        let mut h = nalgebra::DMatrix::<f64>::zeros(n, n);
        for (r, (_, right)) in rows.iter().zip(samples) {
            let z: f64 = c.iter().zip(r).map(|(a, b)| a * b).sum();
            let p = 1.0 / (1.0 + (-z).exp());
            let y = f64::from(u8::from(*right));
            for a in 0..n {
                g[a] += (y - p) * r[a];
                for b in 0..n {
                    h[(a, b)] += p * (1.0 - p) * r[a] * r[b];
                }
            }
        }
        for a in 0..n {
            if a > 0 {
                g[a] -= RIDGE * c[a];
                h[(a, a)] += RIDGE;
            }
            if !used[a] {
                // Pinned at zero.
                g[a] = 0.0;
                for b in 0..n {
                    h[(a, b)] = 0.0;
                    h[(b, a)] = 0.0;
                }
                h[(a, a)] = 1.0;
            }
        }
        let Some(d) = h.lu().solve(&g) else { break };
        for a in 0..n {
            c[a] += d[a];
        }
        if d.amax() < 1e-10 {
            break;
        }
    }
    Map { coefficients: c }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feat(replayed: usize, named: Option<&str>) -> Features {
        Features::new(
            &Stability {
                replayed,
                resamples: 200,
            },
            false,
            named,
        )
    }

    #[test]
    fn the_fit_recovers_the_rate_of_each_stability_and_is_monotone_in_it() {
        // 40 verdicts at a stability of 190/200, 36 right; 40 at 110/200, 20 right.
        let mut s = vec![];
        for i in 0..40 {
            s.push((feat(190, Some("mast-mode")), i < 36));
            s.push((feat(110, Some("mast-mode")), i < 20));
        }
        let m = fit(&s);
        let hi = m.probability(&feat(190, Some("mast-mode")));
        let lo = m.probability(&feat(110, Some("mast-mode")));
        // Two points, two free coefficients: the fit passes through both rates, up to the
        // ridge's pull on the slope.
        assert!((hi - 0.9).abs() < 0.01, "{hi}");
        assert!((lo - 0.5).abs() < 0.02, "{lo}");
        assert!(m.probability(&feat(200, Some("mast-mode"))) > hi);
        // The unexplained and no-effect columns never varied: pinned at zero.
        assert_eq!(m.coefficients[3], 0.0);
        assert_eq!(m.coefficients[4], 0.0);
    }
}
