//! The calibration check of the verdict's confidence ([`super::confidence`]) and of the named
//! model's intervals: sets drawn from the prior ([`super::prior`]) go through the workflow
//! ([`super::run`]) with its default options; each verdict is scored right or wrong against
//! what the set hides, its stated confidence binned (the reliability diagram), and each
//! drawn parameter of a named hidden effect checked against its 90 % interval
//! (value ± 1.645 σ: simulation-based calibration of the intervals).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::benchmark::joined;
use super::confidence::{self, Features, Map};
use super::measured::MeasuredSet;
use super::prior::{draw, Draw};
use super::synth::synth;
use super::{run, Options, Outcome};
use crate::error::Error;

/// The 90 % normal quantile of the intervals checked.
pub const Z90: f64 = 1.644_853_626_951_472_2;

/// Edges of the reliability diagram's bins of stated confidence.
pub const BIN_EDGES: [f64; 8] = [0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 1.0];

/// One parameter's 90 % interval against the value the prior drew.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Covered {
    pub effect: String,
    pub param: String,
    pub truth: f64,
    pub value: f64,
    pub sigma: f64,
    pub covered: bool,
}

/// One set's verdict and scores.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SetResult {
    pub index: usize,
    pub kind: String,
    pub hidden: Vec<String>,
    pub truth: Vec<String>,
    pub named: Vec<String>,
    pub right: bool,
    pub confidence: f64,
    pub features: Features,
    /// The replay count behind the stability feature.
    pub replayed: usize,
    /// The named effect's BIC margin over the runner-up single effect, and the best single
    /// effect's ΔBIC over the base model: evidence the map does not read, kept to judge it.
    pub evidence_margin: Option<f64>,
    pub best_delta_bic: f64,
    pub status: String,
    pub coverage: Vec<Covered>,
    pub noise_ms2: f64,
    pub coloured_noise_ms2: Option<f64>,
    pub speed_jitter: f64,
    pub runs_per_speed: usize,
    pub speeds: usize,
    pub traces: bool,
    pub wall_time_s: f64,
}

/// The names a verdict gives, in order (none for "no significant missing effect").
pub fn named(out: &Outcome) -> Vec<String> {
    out.named_effect
        .iter()
        .chain(&out.second_effect)
        .cloned()
        .collect()
}

/// Score an outcome against the draw it came from.
pub fn score(d: &Draw, out: &Outcome, wall_time_s: f64) -> SetResult {
    let names = named(out);
    let features = Features::of(out);
    let right = names.len() == d.truth.len() && d.truth.iter().all(|t| names.contains(t));
    let mut coverage = vec![];
    for e in &d.drawn.0 {
        if !names.contains(&e.name) {
            continue;
        }
        let ps = crate::effects::params(&e.name).unwrap_or(&[]);
        for (p, truth) in ps.iter().zip(&e.values) {
            // The fitted form reports the parameters it has (the damping law's straight form
            // no curvatures, whose truth, 0, is the form's own).
            let Some((_, v)) = out
                .intervals
                .iter()
                .find(|(n, v)| *n == e.name && v.name == p.name)
            else {
                continue;
            };
            coverage.push(Covered {
                effect: e.name.clone(),
                param: p.name.to_string(),
                truth: *truth,
                value: v.value,
                sigma: v.sigma,
                // A missing σ covers nothing.
                covered: v.sigma.is_finite() && (v.value - truth).abs() <= Z90 * v.sigma,
            });
        }
    }
    SetResult {
        index: d.index,
        kind: d.kind.name().to_string(),
        hidden: d.hidden.clone(),
        truth: d.truth.clone(),
        named: names,
        right,
        confidence: out.confidence.unwrap_or(f64::NAN),
        features,
        replayed: out.verdict_stability.replayed,
        evidence_margin: out.evidence_margin,
        best_delta_bic: features.best_delta_bic,
        status: serde_json::to_value(out.status)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        coverage,
        noise_ms2: d.noise_ms2,
        coloured_noise_ms2: d.coloured_noise.map(|c| c.rms_ms2),
        speed_jitter: d.speed_jitter,
        runs_per_speed: d.runs_per_speed,
        speeds: d.speeds_kmh.len(),
        traces: d.traces,
        wall_time_s,
    }
}

/// Generate set `index` of `seed` (in a temporary folder), run the workflow on it and score it.
pub fn run_set(seed: u64, index: usize) -> Result<SetResult, Error> {
    let d = draw(seed, index);
    let t0 = std::time::Instant::now();
    let dir = tempfile::tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
    synth(&d.spec, dir.path())?;
    let set = MeasuredSet::load(dir.path())?;
    let out = run(
        &set,
        &Options {
            use_traces: d.traces,
            seed: d.synth_seed,
            ..Options::default()
        },
    )?;
    Ok(score(&d, &out, t0.elapsed().as_secs_f64()))
}

/// One bin of the reliability diagram.
#[derive(Debug, Clone, Serialize)]
pub struct Bin {
    pub lo: f64,
    pub hi: f64,
    pub sets: usize,
    pub right: usize,
    /// The mean confidence stated in the bin.
    pub mean_confidence: f64,
    /// right / sets.
    pub observed: f64,
    /// The Clopper–Pearson interval of `observed` at the family-wise level of
    /// [`Check::level`], Bonferroni-split over the bins that hold sets.
    pub observed_lo: f64,
    pub observed_hi: f64,
    /// The mean stated confidence lies in the interval.
    pub within: bool,
}

/// The whole check.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    pub seed: u64,
    pub sets: usize,
    /// The map that stated the confidences.
    pub map: Map,
    pub level: f64,
    pub bins: Vec<Bin>,
    pub right: usize,
    pub mean_confidence: f64,
    /// Mean squared difference of confidence and outcome; and of the base rate (every verdict
    /// stated at the fraction right): a confidence that tells right from wrong scores lower.
    pub brier: f64,
    pub brier_base_rate: f64,
    pub intervals: usize,
    pub intervals_covered: usize,
    /// intervals_covered / intervals, with its 95 % Clopper–Pearson interval.
    pub coverage_90: f64,
    pub coverage_lo: f64,
    pub coverage_hi: f64,
    /// Every bin within, and the confidence better than the base rate.
    pub calibrated: bool,
    pub results: Vec<SetResult>,
}

/// P(X ≤ k) for X ~ Binomial(n, p).
fn binomial_cdf(k: usize, n: usize, p: f64) -> f64 {
    if p <= 0.0 {
        return 1.0;
    }
    if p >= 1.0 {
        return if k >= n { 1.0 } else { 0.0 };
    }
    let (lp, lq) = (p.ln(), (1.0 - p).ln());
    let mut ln_choose = 0.0; // ln C(n, 0)
    let mut sum = 0.0;
    for i in 0..=k.min(n) {
        if i > 0 {
            ln_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        sum += (ln_choose + i as f64 * lp + (n - i) as f64 * lq).exp();
    }
    sum.min(1.0)
}

/// The two-sided Clopper–Pearson interval of k successes in n at confidence `level`.
pub fn clopper_pearson(k: usize, n: usize, level: f64) -> (f64, f64) {
    let a = (1.0 - level) / 2.0;
    let solve = |f: &dyn Fn(f64) -> f64| {
        // f is increasing in p from negative to positive on (0, 1): bisection.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let lower = if k == 0 {
        0.0
    } else {
        // P(X ≥ k | p) = a.
        solve(&|p| (1.0 - binomial_cdf(k - 1, n, p)) - a)
    };
    let upper = if k == n {
        1.0
    } else {
        // P(X ≤ k | p) = a, decreasing in p.
        solve(&|p| a - binomial_cdf(k, n, p))
    };
    (lower, upper)
}

/// Bin the results and score them (`level`: the family-wise level of the bins' intervals).
pub fn check(seed: u64, map: Map, results: Vec<SetResult>, level: f64) -> Check {
    let mut bins: Vec<Bin> = BIN_EDGES
        .windows(2)
        .map(|w| Bin {
            lo: w[0],
            hi: w[1],
            sets: 0,
            right: 0,
            mean_confidence: f64::NAN,
            observed: f64::NAN,
            observed_lo: f64::NAN,
            observed_hi: f64::NAN,
            within: true,
        })
        .collect();
    let last = bins.len() - 1;
    let mut sums = vec![0.0; bins.len()];
    for r in &results {
        let i = bins
            .iter()
            .position(|b| r.confidence < b.hi)
            .unwrap_or(last);
        bins[i].sets += 1;
        bins[i].right += usize::from(r.right);
        sums[i] += r.confidence;
    }
    let occupied = bins.iter().filter(|b| b.sets > 0).count().max(1);
    let per_bin = 1.0 - (1.0 - level) / occupied as f64;
    for (b, s) in bins.iter_mut().zip(&sums) {
        if b.sets == 0 {
            continue;
        }
        b.mean_confidence = s / b.sets as f64;
        b.observed = b.right as f64 / b.sets as f64;
        (b.observed_lo, b.observed_hi) = clopper_pearson(b.right, b.sets, per_bin);
        b.within = b.observed_lo <= b.mean_confidence && b.mean_confidence <= b.observed_hi;
    }
    let n = results.len().max(1) as f64;
    let right = results.iter().filter(|r| r.right).count();
    let rate = right as f64 / n;
    let y = |r: &SetResult| f64::from(u8::from(r.right));
    let brier = results
        .iter()
        .map(|r| (r.confidence - y(r)).powi(2))
        .sum::<f64>()
        / n;
    let brier_base_rate = results.iter().map(|r| (rate - y(r)).powi(2)).sum::<f64>() / n;
    let cov: Vec<&Covered> = results.iter().flat_map(|r| &r.coverage).collect();
    let covered = cov.iter().filter(|c| c.covered).count();
    let (clo, chi) = clopper_pearson(covered, cov.len(), 0.95);
    Check {
        seed,
        sets: results.len(),
        map,
        level,
        calibrated: bins.iter().all(|b| b.within) && brier < brier_base_rate,
        bins,
        right,
        mean_confidence: results.iter().map(|r| r.confidence).sum::<f64>() / n,
        brier,
        brier_base_rate,
        intervals: cov.len(),
        intervals_covered: covered,
        coverage_90: covered as f64 / cov.len().max(1) as f64,
        coverage_lo: clo,
        coverage_hi: chi,
        results,
    }
}

/// Refit the map on finished results (`tirelab discrepancy-calibration --fit`).
pub fn refit(results: &[SetResult]) -> Map {
    confidence::fit(
        &results
            .iter()
            .map(|r| (r.features, r.right))
            .collect::<Vec<_>>(),
    )
}

/// The σ scale ([`super::uncertainty::SIGMA_SCALE`]) that makes the 90 % intervals of
/// `results` cover 90 %: the shipped scale times the 90th percentile of |value − truth| / σ
/// over their scored parameters, divided by 1.645. None without a scored parameter.
pub fn refit_sigma_scale(results: &[SetResult]) -> Option<f64> {
    let mut z: Vec<f64> = results
        .iter()
        .flat_map(|r| &r.coverage)
        .map(|c| {
            if c.sigma.is_finite() && c.sigma > 0.0 {
                (c.value - c.truth).abs() / c.sigma
            } else {
                f64::INFINITY
            }
        })
        .collect();
    if z.is_empty() {
        return None;
    }
    z.sort_by(f64::total_cmp);
    // The smallest |z| with at least 90 % of the scored parameters at or below it.
    let k = ((0.9 * z.len() as f64).ceil() as usize).clamp(1, z.len()) - 1;
    Some(super::uncertainty::SIGMA_SCALE * z[k] / Z90)
}

/// The results restated under another map (the fitted one, to show what it would give on
/// its own training sets).
pub fn restate(results: &[SetResult], map: &Map) -> Vec<SetResult> {
    results
        .iter()
        .map(|r| SetResult {
            confidence: map.probability(&r.features),
            ..r.clone()
        })
        .collect()
}

/// The reliability diagram: stated against observed, with each bin's interval.
pub fn diagram(c: &Check, path: &Path) -> Result<(), Error> {
    use crate::plot::{Chart, Series};
    let used: Vec<&Bin> = c.bins.iter().filter(|b| b.sets > 0).collect();
    let x: Vec<f64> = used.iter().map(|b| b.mean_confidence).collect();
    let series = vec![
        Series {
            label: "perfect calibration".into(),
            x: vec![0.0, 1.0],
            y: vec![0.0, 1.0],
            markers: false,
        },
        Series {
            label: "fraction right, per bin of stated confidence".into(),
            x: x.clone(),
            y: used.iter().map(|b| b.observed).collect(),
            markers: true,
        },
        Series {
            label: format!(
                "its Clopper–Pearson bounds ({:.0} % over the bins)",
                c.level * 100.0
            ),
            x: x.clone(),
            y: used.iter().map(|b| b.observed_lo).collect(),
            markers: true,
        },
        Series {
            label: String::new(),
            x,
            y: used.iter().map(|b| b.observed_hi).collect(),
            markers: true,
        },
    ];
    crate::plot::draw(
        path,
        &[Chart::new(
            format!(
                "Reliability of the verdicts' confidence: {} sets of seed {}",
                c.sets, c.seed
            ),
            "stated confidence",
            "fraction of verdicts right",
            series,
        )],
    )
}

/// The check as Markdown.
pub fn markdown(c: &Check) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "Seed {}, {} sets drawn from the prior (docs/guide/discrepancy.md#confidence); {} verdicts right ({:.1} %), mean stated confidence {:.3}.\n\nBrier score {:.4} (stating every verdict at the base rate: {:.4}). Calibrated: {}.\n\n| stated confidence | sets | right | mean stated | observed | interval ({:.0} % over the bins) | within |\n|---|---|---|---|---|---|---|\n",
        c.seed,
        c.sets,
        c.right,
        100.0 * c.right as f64 / c.sets.max(1) as f64,
        c.mean_confidence,
        c.brier,
        c.brier_base_rate,
        if c.calibrated { "yes" } else { "no" },
        c.level * 100.0
    );
    for b in &c.bins {
        if b.sets == 0 {
            let _ = writeln!(s, "| {}–{} | 0 | | | | | |", b.lo, b.hi);
            continue;
        }
        let _ = writeln!(
            s,
            "| {}–{} | {} | {} | {:.3} | {:.3} | {:.3}–{:.3} | {} |",
            b.lo,
            b.hi,
            b.sets,
            b.right,
            b.mean_confidence,
            b.observed,
            b.observed_lo,
            b.observed_hi,
            if b.within { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        s,
        "\n90 % intervals (value ± 1.645 σ) of the named hidden effects' drawn parameters: {}/{} cover the truth ({:.1} %, 95 % interval {:.1}–{:.1} %).\n",
        c.intervals_covered,
        c.intervals,
        100.0 * c.coverage_90,
        100.0 * c.coverage_lo,
        100.0 * c.coverage_hi
    );
    let kinds = ["absent", "exact", "paired", "alternative", "unexplained"];
    s.push_str("| hidden | sets | right | mean stated |\n|---|---|---|---|\n");
    for k in kinds {
        let rs: Vec<&SetResult> = c.results.iter().filter(|r| r.kind == k).collect();
        if rs.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "| {k} | {} | {} | {:.3} |",
            rs.len(),
            rs.iter().filter(|r| r.right).count(),
            rs.iter().map(|r| r.confidence).sum::<f64>() / rs.len() as f64
        );
    }
    s.push_str(
        "\n| set | hidden | named | right | confidence | status |\n|---|---|---|---|---|---|\n",
    );
    for r in &c.results {
        let _ = writeln!(
            s,
            "| {} | `{}` | {} | {} | {:.3} | {} |",
            r.index,
            joined(&r.hidden, "none"),
            joined(&r.named, "—"),
            if r.right { "yes" } else { "no" },
            r.confidence,
            r.status
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clopper_pearson_matches_its_tabulated_values() {
        // 7 of 20 at 95 %: 0.1539–0.5922 (the exact interval, as R's binom.test gives it).
        let (lo, hi) = clopper_pearson(7, 20, 0.95);
        assert!((lo - 0.1539).abs() < 1e-4, "{lo}");
        assert!((hi - 0.5922).abs() < 1e-4, "{hi}");
        // The ends: 0 of n has lower bound 0 and upper 1 − (α/2)^(1/n).
        let (lo, hi) = clopper_pearson(0, 10, 0.95);
        assert_eq!(lo, 0.0);
        assert!((hi - (1.0 - 0.025f64.powf(0.1))).abs() < 1e-9, "{hi}");
        let (lo, hi) = clopper_pearson(10, 10, 0.95);
        assert!((lo - 0.025f64.powf(0.1)).abs() < 1e-9, "{lo}");
        assert_eq!(hi, 1.0);
    }
}
