//! The generic discrepancy hypothesis, in the spirit of Kennedy and O'Hagan
//! (2001): the measurements are the base model times a smooth function of speed that no
//! physics names, ln(measured γRMS / model γRMS) = Σ a_j P_j(u) with P_j the Legendre
//! polynomials of the speed mapped onto [−1, 1], and with traces, per band, ln(measured band
//! RMS / model band RMS) = Σ b_{band,j} P_j(u). It is fitted on the fitted speeds only (linear
//! least squares in the logarithms), its degrees chosen by BIC with every coefficient counted,
//! and judged by the same χ² on the held-out speeds as the named effects. When it beats every
//! named model, the data hold a discrepancy the catalogue does not explain.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::compare::Compare;
use super::data::{Data, Prediction};
use super::select::{form_pays, within_noise, Fitted};
use super::spectra::BANDS;

/// Highest polynomial degree in speed of the γRMS and of the band terms: cubic is as much
/// shape as 9–10 fitted speeds support with a held-out speed between every two fitted ones.
const MAX_GAMMA_DEGREE: usize = 3;
const MAX_BAND_DEGREE: usize = 2;

/// The fitted generic hypothesis.
#[derive(Debug, Clone, Serialize)]
pub struct Generic {
    pub gamma_degree: usize,
    /// `None` without traces.
    pub band_degree: Option<usize>,
    pub n_params: usize,
    pub chi2_fit: f64,
    pub n_fit: usize,
    pub bic: f64,
    pub chi2_held_out: f64,
    pub gap_fit: f64,
    pub gap_held_out: f64,
    /// Coefficients of ln(γRMS ratio) on the Legendre polynomials, lowest first.
    pub gamma_coefficients: Vec<f64>,
}

/// Where an unexplained discrepancy lies (from the compare step's residuals of the base model).
#[derive(Debug, Clone, Serialize)]
pub struct Location {
    /// Speeds where the base model's γRMS residual exceeds twice the noise of a mean.
    pub speeds_kmh: Vec<f64>,
    /// Bands whose mean log residual exceeds twice its noise.
    pub bands_hz: Vec<(f64, f64)>,
    /// The part of the crossing with the largest time-domain residual, with traces.
    pub crossing_part: Option<String>,
}

fn legendre(u: f64, degree: usize) -> Vec<f64> {
    let mut p = vec![1.0, u];
    for n in 1..degree {
        let n = n as f64;
        let next = ((2.0 * n + 1.0) * u * p[n as usize] - n * p[n as usize - 1]) / (n + 1.0);
        p.push(next);
    }
    p.truncate(degree + 1);
    p
}

/// Weighted linear least squares: the coefficients minimising Σ w (y − X a)².
fn lsq(rows: &[(Vec<f64>, f64, f64)]) -> Option<Vec<f64>> {
    let k = rows.first()?.0.len();
    if rows.len() <= k {
        return None;
    }
    let x = DMatrix::from_fn(rows.len(), k, |i, j| rows[i].0[j] * rows[i].2.sqrt());
    let y = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1 * r.2.sqrt()));
    let svd = x.svd(true, true);
    svd.solve(&y, 1e-12)
        .ok()
        .map(|a| a.iter().copied().collect())
}

/// Fit the generic hypothesis on top of the base model's predictions `base`.
pub(crate) fn fit(data: &Data, base: &[Prediction]) -> Generic {
    fit_with(data, base, false)
}

/// [`fit`], with (`gamma_only`) the choice of no band terms at all among the degrees BIC
/// chooses from: on top of a named model whose spectra already fit, the band terms are
/// parameters the residual need not pay for.
fn fit_with(data: &Data, base: &[Prediction], gamma_only: bool) -> Generic {
    let (lo, hi) = data
        .speeds
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let u = |i: usize| {
        if hi > lo {
            2.0 * (data.speeds[i] - lo) / (hi - lo) - 1.0
        } else {
            0.0
        }
    };
    // ln(measured / model) per fitted γRMS row, weight 1/σ².
    let gamma_rows = |deg: usize| -> Vec<(Vec<f64>, f64, f64)> {
        data.rows
            .iter()
            .enumerate()
            .filter(|(_, (i, _))| !data.held[*i])
            .map(|(r, &(i, g))| {
                let m = data.row_model(base, r).max(1e-6);
                (
                    legendre(u(i), deg),
                    (g.max(1e-6) / m).ln(),
                    data.s_rel.powi(-2),
                )
            })
            .collect()
    };
    // Per band: the log ratio of the measured band RMS, less the sensor noise's share, to the
    // model's (floored where the noise dominates the band: there the ratio says nothing).
    let band_rows = |b: usize, deg: usize| -> Vec<(Vec<f64>, f64, f64)> {
        let (flo, fhi) = BANDS[b];
        data.traces
            .iter()
            .enumerate()
            .filter(|(_, (i, ..))| !data.held[*i])
            .map(|(t, (i, lb, noise, dt))| {
                let pn = noise * noise * (fhi - flo) / (0.5 / dt);
                let meas2 = (2.0 * lb[b]).exp();
                let signal2 = (meas2 - pn).max(0.1 * meas2);
                let m = data.trace_model(base, t, b).max(1e-9);
                (
                    legendre(u(*i), deg),
                    0.5 * (signal2 / (m * m)).ln(),
                    data.s_band.powi(-2),
                )
            })
            .collect()
    };
    let apply = |ga: &[f64], ba: &[Vec<f64>]| -> Vec<Prediction> {
        base.iter()
            .enumerate()
            .map(|(i, p)| {
                let lg = legendre(u(i), ga.len() - 1);
                let fg: f64 = ga.iter().zip(&lg).map(|(a, l)| a * l).sum::<f64>().exp();
                let fb: Vec<f64> = ba
                    .iter()
                    .map(|c| {
                        let l = legendre(u(i), c.len() - 1);
                        c.iter().zip(&l).map(|(a, l)| a * l).sum::<f64>().exp()
                    })
                    .collect();
                let scale = |v: &[f64]| -> Vec<f64> {
                    v.iter()
                        .enumerate()
                        .map(|(b, x)| x * fb.get(b).copied().unwrap_or(1.0))
                        .collect()
                };
                Prediction {
                    gamma: p.gamma * fg,
                    bands: scale(&p.bands),
                    runs: p.runs.iter().map(|r| (r.0 * fg, scale(&r.1))).collect(),
                }
            })
            .collect()
    };
    let with_bands = !data.traces.is_empty() && data.bands_used > 0;
    let band_degrees: Vec<Option<usize>> = if with_bands {
        let mut d: Vec<Option<usize>> = (0..=MAX_BAND_DEGREE).map(Some).collect();
        if gamma_only {
            d.insert(0, None);
        }
        d
    } else {
        vec![None]
    };
    let mut best: Option<Generic> = None;
    for dg in 0..=MAX_GAMMA_DEGREE {
        let Some(ga) = lsq(&gamma_rows(dg)) else {
            continue;
        };
        for &db in &band_degrees {
            let ba: Option<Vec<Vec<f64>>> = match db {
                Some(d) => (0..data.bands_used)
                    .map(|b| lsq(&band_rows(b, d)))
                    .collect(),
                None => Some(vec![]),
            };
            let Some(ba) = ba else { continue };
            let pred = apply(&ga, &ba);
            let (c, n) = data.chi2(&pred, true);
            let k = ga.len() + ba.iter().map(Vec::len).sum::<usize>();
            let bic = c + k as f64 * (n as f64).ln();
            if best.as_ref().is_none_or(|b| bic < b.bic) {
                best = Some(Generic {
                    gamma_degree: dg,
                    band_degree: db,
                    n_params: k,
                    chi2_fit: c,
                    n_fit: n,
                    bic,
                    chi2_held_out: data.chi2(&pred, false).0,
                    gap_fit: data.gap(&pred, false),
                    gap_held_out: data.gap(&pred, true),
                    gamma_coefficients: ga.clone(),
                });
            }
        }
    }
    best.expect("a constant fits whenever there are more fitted rows than one")
}

/// A smooth discrepancy fitted on top of the named model: whether the catalogue's form of the
/// named effect leaves a structured residual, and whether the flexible form (the named model
/// times the generic discrepancy of `fit`, its coefficients counted) beats the catalogue's
/// form by the held-out rule a flexible form must pass (`select::form_pays`).
#[derive(Debug, Clone, Serialize)]
pub struct Residual {
    /// The noise floor of the held-out gap: the relative γRMS noise of a speed's mean
    /// (`noise_rel_gamma` / √(runs per speed)).
    pub gap_noise_floor: f64,
    /// The named model's held-out χ² is beyond the noise and its held-out gap above twice that
    /// floor: the residual has structure, and the flexible form is tried.
    pub structured: bool,
    /// The form that won: `"catalogue"` or `"catalogue + smooth residual"`.
    pub form: String,
    /// BIC of the catalogue's form minus the flexible form's (`None` when not tried).
    pub delta_bic: Option<f64>,
    pub chi2_held_out_catalogue: f64,
    pub chi2_held_out_flexible: Option<f64>,
    /// Held-out γRMS gap of the base model, of the named effect in the catalogue's form, and
    /// with the smooth residual on top.
    pub gap_held_out_base: f64,
    pub gap_held_out_catalogue: f64,
    pub gap_held_out_flexible: Option<f64>,
    /// The share of the base model's held-out gap the catalogue's form leaves:
    /// gap (catalogue) / gap (base).
    pub unexplained_fraction: f64,
}

impl Residual {
    /// The smooth residual won: the named effect explains only part of the discrepancy.
    pub fn flexible_won(&self) -> bool {
        self.form != "catalogue"
    }
}

/// The named model's residual test ([`Residual`]): `named` is its fit on the fitted speeds of
/// `data`, `pred` its predictions there, `gap_base` the base model's held-out gap.
pub(crate) fn residual(
    data: &Data,
    named: &Fitted,
    pred: &[Prediction],
    gap_base: f64,
) -> Residual {
    let runs = data.rows.len() as f64 / data.speeds.len().max(1) as f64;
    let floor = data.s_rel / runs.max(1.0).sqrt();
    // Beyond the noise on both counts: the held-out χ² (rows and bands) above n + 3√(2n), and
    // the held-out γRMS gap above twice the RMS a speed's mean errs by from noise alone.
    let (chi2_held, n_held) = data.chi2(pred, false);
    let structured = !within_noise(chi2_held, n_held) && named.gap_held > 2.0 * floor;
    let mut r = Residual {
        gap_noise_floor: floor,
        structured,
        form: "catalogue".into(),
        delta_bic: None,
        chi2_held_out_catalogue: named.chi2_held,
        chi2_held_out_flexible: None,
        gap_held_out_base: gap_base,
        gap_held_out_catalogue: named.gap_held,
        gap_held_out_flexible: None,
        unexplained_fraction: if gap_base > 0.0 {
            named.gap_held / gap_base
        } else {
            0.0
        },
    };
    if !structured {
        return r;
    }
    let g = fit_with(data, pred, true);
    let flex = Fitted {
        chi2_fit: g.chi2_fit,
        bic: g.chi2_fit + (named.x.len() + g.n_params) as f64 * (g.n_fit as f64).ln(),
        chi2_held: g.chi2_held_out,
        gap_fit: g.gap_fit,
        gap_held: g.gap_held_out,
        ..named.clone()
    };
    r.delta_bic = Some(named.bic - flex.bic);
    r.chi2_held_out_flexible = Some(flex.chi2_held);
    r.gap_held_out_flexible = Some(flex.gap_held);
    if form_pays(named, &flex) {
        r.form = "catalogue + smooth residual".into();
    }
    r
}

/// Where the base model's residuals exceed their noise: speeds (the mean of a speed's rows),
/// bands (the mean over traces) and the part of the crossing with the largest time-domain
/// residual.
pub(crate) fn locate(data: &Data, c: &Compare) -> Location {
    let speeds_kmh = (0..data.speeds.len())
        .filter(|&i| {
            let n = data.rows.iter().filter(|r| r.0 == i).count().max(1) as f64;
            c.relative_residual[i].abs() > 2.0 * data.s_rel / n.sqrt()
        })
        .map(|i| data.speeds[i])
        .collect();
    let nt = data.traces.len().max(1) as f64;
    let bands_hz = c
        .band_log_residual
        .iter()
        .zip(&c.bands_hz)
        .filter(|(r, _)| r.abs() > 2.0 * data.s_band / nt.sqrt())
        .map(|(_, b)| *b)
        .collect();
    let crossing_part = c.phase_residual.as_ref().map(|p| {
        let parts = [
            ("front-axle impact", p.front_impact),
            ("rear-axle impact", p.rear_impact),
            ("free decay", p.free_decay),
        ];
        parts
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|p| p.0.to_string())
            .expect("three parts")
    });
    Location {
        speeds_kmh,
        bands_hz,
        crossing_part,
    }
}

#[cfg(test)]
mod tests {
    use super::legendre;
    use super::{residual, Data, Fitted, Prediction};
    use crate::discrepancy::data::SimSpeeds;

    /// Twelve speeds, two γRMS rows each (no traces), every third held out from the second; the
    /// rows are the model's γRMS 1 + 0.1 i times `shape(u)` (u the speed on [−1, 1]) times
    /// 1 ± 0.5 %, with a relative noise of 1 %.
    fn set(shape: impl Fn(f64) -> f64) -> (Data, Vec<Prediction>) {
        let speeds: Vec<f64> = (2..14).map(f64::from).collect();
        let n = speeds.len();
        let model = |i: usize| 1.0 + 0.1 * i as f64;
        let u = |i: usize| 2.0 * i as f64 / (n - 1) as f64 - 1.0;
        let rows: Vec<(usize, f64)> = (0..n)
            .flat_map(|i| [0.995, 1.005].map(|e| (i, model(i) * shape(u(i)) * e)))
            .collect();
        let data = Data {
            held: (0..n).map(|i| i % 3 == 1).collect(),
            row_sim: vec![0; rows.len()],
            row_dlog: vec![0.0; rows.len()],
            rows,
            traces: vec![],
            s_rel: 0.01,
            s_band: 0.1,
            bands_used: 0,
            sim_speeds: std::sync::Arc::new(SimSpeeds::new(
                speeds.iter().map(|&v| vec![v]).collect(),
            )),
            trace_sim: vec![],
            trace_dlog: vec![],
            run_speeds: vec![],
            slope_simulations: 0,
            jitter: None,
            speeds,
        };
        let pred = (0..n)
            .map(|i| Prediction {
                gamma: model(i),
                bands: vec![],
                runs: vec![(model(i), vec![])],
            })
            .collect();
        (data, pred)
    }

    /// The named model as the selection scores it (two parameters).
    fn named(data: &Data, pred: &[Prediction]) -> Fitted {
        let (c, n) = data.chi2(pred, true);
        Fitted {
            names: vec!["stiffness-error"],
            x: vec![0.5, 0.5],
            chi2_fit: c,
            n_fit: n,
            bic: c + 2.0 * (n as f64).ln(),
            chi2_held: data.chi2(pred, false).0,
            gap_fit: data.gap(pred, false),
            gap_held: data.gap(pred, true),
            evaluations: 0,
            wide: false,
            starts: vec![],
            flexible: false,
            form: None,
        }
    }

    #[test]
    fn a_smooth_residual_the_named_form_leaves_is_found_and_wins() {
        // ln(measured / named) = 0.08 P2(u): a bend in speed the named form does not have.
        let (data, pred) = set(|u| (0.08 * (1.5 * u * u - 0.5)).exp());
        let r = residual(&data, &named(&data, &pred), &pred, 0.1);
        assert!(r.structured, "{r:?}");
        assert!(r.flexible_won(), "{r:?}");
        // The smooth residual takes the held-out gap from about 4 % to the rows' own ±0.5 %
        // (zero in a speed's mean).
        assert!(r.gap_held_out_catalogue > 0.03, "{r:?}");
        assert!(r.gap_held_out_flexible.unwrap() < 1e-3, "{r:?}");
        assert!((r.unexplained_fraction - r.gap_held_out_catalogue / 0.1).abs() < 1e-12);
        assert!((r.gap_noise_floor - 0.01 / 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_residual_within_the_noise_is_not_structured() {
        // Speed means off by at most 0.4 %: under twice the noise floor (1.4 %).
        let (data, pred) = set(|u| 1.0 + 0.004 * (7.0 * u).sin());
        let r = residual(&data, &named(&data, &pred), &pred, 0.1);
        assert!(!r.structured, "{r:?}");
        assert_eq!(r.form, "catalogue");
        assert_eq!(r.gap_held_out_flexible, None);
    }

    #[test]
    fn a_structured_residual_no_smooth_form_predicts_stays_with_the_catalogue() {
        // Every held-out speed 5 % high, the fitted ones exact: no function smooth in speed
        // fitted on the fitted speeds predicts it.
        let (data, pred) = set(|u| {
            let i = ((u + 1.0) * 5.5).round() as usize;
            if i % 3 == 1 {
                1.05
            } else {
                1.0
            }
        });
        let r = residual(&data, &named(&data, &pred), &pred, 0.1);
        assert!(r.structured, "{r:?}");
        assert!(!r.flexible_won(), "{r:?}");
        assert!(r.gap_held_out_flexible.unwrap() > 0.04, "{r:?}");
    }

    #[test]
    fn legendre_polynomials() {
        let p = legendre(0.5, 3);
        assert_eq!(p.len(), 4);
        assert!((p[2] - (3.0 * 0.25 - 1.0) / 2.0).abs() < 1e-12);
        assert!((p[3] - (5.0 * 0.125 - 3.0 * 0.5) / 2.0).abs() < 1e-12);
        assert_eq!(legendre(0.3, 0), vec![1.0]);
    }
}
