//! The outputs of a sensitivity analysis: `sensitivity.json`, a bar chart `sensitivity.svg` and
//! a text table, every file written atomically ([`crate::fsutil`]).

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::limits::fmt_significant;
use crate::plot::{self, BarChart, BarGroup};

use super::problem::Report;

/// The report as JSON (pretty, newline-terminated).
pub fn to_json(r: &Report) -> String {
    crate::output::json(r)
}

/// A bound as the table prints it: 6 significant digits (a neighbourhood's ends carry the
/// round-off of the normalised map).
fn num(v: f64) -> String {
    fmt_significant(v, 6)
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// The text table: one row per variable, ranked by ST (Sobol) or μ* (Morris).
pub fn to_text(r: &Report) -> String {
    let a = &r.analysis;
    let mut s = format!(
        "sensitivity of study {} run {}: {}\n",
        r.study, r.run, r.objective
    );
    s += &match r.region.radius {
        None => "region: the study's whole box\n".to_string(),
        Some(rad) => format!(
            "region: ±{} of each variable's range around {}\n",
            pct(rad),
            r.region.around
        ),
    };
    s += &format!(
        "{} evaluations, {} failed ({} {} left out), {} projected onto the feasible set, {} still infeasible; objective mean {:.4}, variance {:.4e}\n",
        r.evaluations,
        r.failed_evaluations,
        a.excluded,
        if a.sobol.is_some() { "rows" } else { "elementary effects" },
        pct(r.projected_fraction),
        r.infeasible_evaluations,
        a.mean,
        a.variance
    );
    let width = r
        .variables
        .iter()
        .map(|v| v.name.len())
        .max()
        .unwrap_or(8)
        .max(8);
    let range = |i: usize| {
        let v = &r.variables[i];
        format!("{} – {} {}", num(v.lo), num(v.hi), v.unit)
    };
    let ci = |c: &[f64; 2]| {
        if c[0].is_nan() {
            "undefined".to_string()
        } else {
            format!("[{:.3}, {:.3}]", c[0], c[1])
        }
    };
    // A pinned variable's index is undefined (NaN, `null` in JSON): printed as `-`, ranked last.
    let ix = |v: f64, digits: usize| {
        if v.is_nan() {
            "-".to_string()
        } else {
            format!("{v:.digits$}")
        }
    };
    let rank = |v: f64| if v.is_nan() { f64::NEG_INFINITY } else { v };
    if let Some(so) = &a.sobol {
        s += &format!(
            "Sobol indices, N = {} ({} rows used), first order: {}, total: {}; {} bootstrap replicates, {:.0} % percentile intervals\n",
            so.samples,
            so.rows_used,
            so.first_order_estimator,
            so.total_estimator,
            r.settings.bootstrap,
            100.0 * a.confidence
        );
        s += &format!(
            "{:<width$}  {:<26}  {:>7} {:<18}  {:>7} {:<18}\n",
            "variable", "range", "S1", "95 % CI", "ST", "95 % CI"
        );
        let mut order: Vec<usize> = (0..so.st.len()).collect();
        order.sort_by(|&i, &j| rank(so.st[j]).total_cmp(&rank(so.st[i])));
        for i in order {
            s += &format!(
                "{:<width$}  {:<26}  {:>7} {:<18}  {:>7} {:<18}\n",
                r.variables[i].name,
                range(i),
                ix(so.s1[i], 3),
                ci(&so.s1_ci[i]),
                ix(so.st[i], 3),
                ci(&so.st_ci[i])
            );
        }
        s += &format!("sum of S1 = {:.3}\n", so.sum_s1);
    }
    if let Some(m) = &a.morris {
        s += &format!(
            "Morris screening, {} trajectories on {} levels (Δ = {:.3} of each range); μ* and σ in objective units per range width\n",
            m.trajectories, m.levels, m.delta
        );
        s += &format!(
            "{:<width$}  {:<26}  {:>9} {:<20}  {:>9}  {:>9}  {:>7}\n",
            "variable", "range", "μ*", "95 % CI", "μ", "σ", "effects"
        );
        let mut order: Vec<usize> = (0..m.mu_star.len()).collect();
        order.sort_by(|&i, &j| rank(m.mu_star[j]).total_cmp(&rank(m.mu_star[i])));
        for i in order {
            let c = &m.mu_star_ci[i];
            s += &format!(
                "{:<width$}  {:<26}  {:>9} {:<20}  {:>9}  {:>9}  {:>7}\n",
                r.variables[i].name,
                range(i),
                ix(m.mu_star[i], 4),
                if c[0].is_nan() {
                    "undefined".to_string()
                } else {
                    format!("[{:.4}, {:.4}]", c[0], c[1])
                },
                ix(m.mu[i], 4),
                ix(m.sigma[i], 4),
                m.effects[i]
            );
        }
    }
    for f in &a.failures {
        s += &format!("failed: u = {:?}: {}\n", f.u, f.reason);
    }
    for n in &r.notes {
        s += &format!("note: {n}\n");
    }
    s
}

/// The bar chart: S1 and ST with their intervals, or μ* (with its interval) and σ.
pub fn chart(r: &Report) -> BarChart {
    let a = &r.analysis;
    let region = match r.region.radius {
        None => "whole box".to_string(),
        Some(rad) => format!("±{} around {}", pct(rad), r.region.around),
    };
    let (title, y_label, groups) = match (&a.sobol, &a.morris) {
        (Some(so), _) => (
            format!(
                "Sobol indices of {} ({}, N = {})",
                r.study, region, so.samples
            ),
            "index (share of variance)".to_string(),
            vec![
                BarGroup {
                    label: "S1 (first order)".into(),
                    values: so.s1.clone(),
                    intervals: Some(so.s1_ci.clone()),
                },
                BarGroup {
                    label: "ST (total)".into(),
                    values: so.st.clone(),
                    intervals: Some(so.st_ci.clone()),
                },
            ],
        ),
        (None, Some(m)) => (
            format!(
                "Morris screening of {} ({}, r = {})",
                r.study, region, m.trajectories
            ),
            "objective per range width".to_string(),
            vec![
                BarGroup {
                    label: "μ*".into(),
                    values: m.mu_star.clone(),
                    intervals: Some(m.mu_star_ci.clone()),
                },
                BarGroup {
                    label: "σ".into(),
                    values: m.sigma.clone(),
                    intervals: None,
                },
            ],
        ),
        (None, None) => (String::new(), String::new(), vec![]),
    };
    // An undefined index (a pinned variable) is drawn as no bar.
    let groups = groups
        .into_iter()
        .map(|mut g| {
            for v in &mut g.values {
                if v.is_nan() {
                    *v = 0.0;
                }
            }
            if let Some(iv) = &mut g.intervals {
                for c in iv.iter_mut() {
                    if c[0].is_nan() {
                        *c = [0.0, 0.0];
                    }
                }
            }
            g
        })
        .collect();
    BarChart {
        title,
        y_label,
        categories: r.variable_names.clone(),
        groups,
    }
}

/// Write `sensitivity.json` and `sensitivity.svg` into `dir`; returns their paths.
pub fn write(r: &Report, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let json = dir.join("sensitivity.json");
    crate::fsutil::write_atomic(&json, to_json(r).as_bytes())?;
    let svg = dir.join("sensitivity.svg");
    plot::draw_bars(&svg, &chart(r))?;
    Ok(vec![json, svg])
}
