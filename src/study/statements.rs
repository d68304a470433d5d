//! The report's statements, checked against a study's results: each says what tirelab finds
//! and whether it agrees.

use super::results::ConfigResult;
pub use super::results::StatementResult;
use super::schema::{CheckSpec, RawStatement};
use crate::error::{require_finite, require_nonnegative, InputError};

/// (min, max) of a list.
fn range(v: &[f64]) -> (f64, f64) {
    (
        v.iter().cloned().fold(f64::INFINITY, f64::min),
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// A finite range `[lo, hi]` with lo ≤ hi.
fn ordered(lo: (&str, f64), hi: (&str, f64)) -> Result<(), InputError> {
    require_finite(lo.0, lo.1)?;
    require_finite(hi.0, hi.1)?;
    if lo.1 > hi.1 {
        return Err(InputError::new(
            lo.0,
            lo.1,
            format!("must be <= {} ({})", hi.0, hi.1),
        ));
    }
    Ok(())
}

/// Parameter checks that need no results.
pub fn validate(c: &CheckSpec) -> Result<(), InputError> {
    let at_least_two = |f: &str, v: &[String]| {
        if v.len() < 2 {
            Err(InputError::new(f, v.len(), "needs at least two variants"))
        } else {
            Ok(())
        }
    };
    match c {
        CheckSpec::MeanIncreasing { variants }
        | CheckSpec::CriticalSpeedNondecreasing { variants }
        | CheckSpec::PointwiseDecreasing { variants }
        | CheckSpec::BestDiffers { variants } => at_least_two("variants", variants),
        CheckSpec::SpreadSmaller { group, than } => {
            at_least_two("group", group)?;
            at_least_two("than", than)
        }
        CheckSpec::AllBelow { group, than } => {
            if group.is_empty() || than.is_empty() {
                return Err(InputError::new(
                    "group",
                    "[]",
                    "both groups need at least one variant",
                ));
            }
            Ok(())
        }
        CheckSpec::CriticalSpeedBetween {
            variants,
            low_kmh,
            high_kmh,
        } => {
            if variants.is_empty() {
                return Err(InputError::new("variants", "[]", "empty list"));
            }
            ordered(("low_kmh", *low_kmh), ("high_kmh", *high_kmh))
        }
        CheckSpec::RatioBetween {
            speed_kmh,
            low,
            high,
            ..
        } => {
            if let Some(v) = speed_kmh {
                crate::truck::validate_speed("speed_kmh", *v)?;
            }
            ordered(("low", *low), ("high", *high))
        }
        CheckSpec::OutlierLow {
            group,
            margin,
            spread,
            ..
        } => {
            at_least_two("group", group)?;
            require_nonnegative("margin", *margin)?;
            require_nonnegative("spread", *spread)?;
            Ok(())
        }
        CheckSpec::DeflectionRange {
            variants,
            front_max_cm,
            rear_max_cm,
            front_min_cm,
            rear_min_cm,
            tolerance_cm,
        } => {
            if variants.is_empty() {
                return Err(InputError::new("variants", "[]", "empty list"));
            }
            for (k, r) in [
                ("front_max_cm", front_max_cm),
                ("rear_max_cm", rear_max_cm),
                ("front_min_cm", front_min_cm),
                ("rear_min_cm", rear_min_cm),
            ] {
                require_finite(k, r[0])?;
                require_finite(k, r[1])?;
                if r[0] > r[1] {
                    return Err(InputError::new(
                        k,
                        format!("{r:?}"),
                        "range must be [low, high]",
                    ));
                }
            }
            require_nonnegative("tolerance_cm", *tolerance_cm)?;
            Ok(())
        }
        CheckSpec::RatioAtSpeed {
            variants,
            at_least,
            speed_kmh,
        } => {
            at_least_two("variants", variants)?;
            crate::truck::validate_speed("speed_kmh", *speed_kmh)?;
            require_nonnegative("at_least", *at_least).map(|_| ())
        }
        CheckSpec::En13059Ratio { variants, at_least } => {
            at_least_two("variants", variants)?;
            require_nonnegative("at_least", *at_least).map(|_| ())
        }
    }
}

fn kind_name(c: &CheckSpec) -> &'static str {
    match c {
        CheckSpec::MeanIncreasing { .. } => "mean_increasing",
        CheckSpec::CriticalSpeedNondecreasing { .. } => "critical_speed_nondecreasing",
        CheckSpec::SpreadSmaller { .. } => "spread_smaller",
        CheckSpec::AllBelow { .. } => "all_below",
        CheckSpec::PointwiseDecreasing { .. } => "pointwise_decreasing",
        CheckSpec::OutlierLow { .. } => "outlier_low",
        CheckSpec::DeflectionRange { .. } => "deflection_range",
        CheckSpec::BestDiffers { .. } => "best_differs",
        CheckSpec::RatioAtSpeed { .. } => "ratio_at_speed",
        CheckSpec::En13059Ratio { .. } => "en13059_ratio",
        CheckSpec::CriticalSpeedBetween { .. } => "critical_speed_between",
        CheckSpec::RatioBetween { .. } => "ratio_between",
    }
}

/// Evaluate a statement on the results (variant names were validated).
pub fn evaluate(s: &RawStatement, results: &[ConfigResult]) -> StatementResult {
    let get = |n: &String| {
        results
            .iter()
            .find(|r| &r.name == n)
            .expect("statement variants are validated against the study")
    };
    let means = |v: &[String]| {
        v.iter()
            .map(|n| get(n).mean_gamma_rms_ms2)
            .collect::<Vec<f64>>()
    };
    let list = |v: &[String], xs: &[f64]| {
        v.iter()
            .zip(xs)
            .map(|(n, x)| format!("{n} {x:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let spread = |xs: &[f64]| {
        let (lo, hi) = range(xs);
        hi - lo
    };
    let (finding, agrees) = match &s.check {
        CheckSpec::MeanIncreasing { variants } => {
            let m = means(variants);
            let ok = m.windows(2).all(|w| w[1] > w[0]);
            (format!("mean γRMS (m/s²): {}", list(variants, &m)), ok)
        }
        CheckSpec::CriticalSpeedNondecreasing { variants } => {
            let c: Vec<f64> = variants.iter().map(|n| get(n).critical_speed_kmh).collect();
            let ok = c.windows(2).all(|w| w[1] >= w[0]);
            let txt = variants
                .iter()
                .zip(&c)
                .map(|(n, x)| format!("{n} {x} km/h"))
                .collect::<Vec<_>>()
                .join(", ");
            (format!("critical speed: {txt}"), ok)
        }
        CheckSpec::SpreadSmaller { group, than } => {
            let (a, b) = (spread(&means(group)), spread(&means(than)));
            (
                format!("spread of the mean γRMS {a:.3} m/s² against {b:.3} m/s²"),
                a < b,
            )
        }
        CheckSpec::AllBelow { group, than } => {
            let (a, b) = (means(group), means(than));
            let amax = a.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let bmin = b.iter().cloned().fold(f64::INFINITY, f64::min);
            (
                format!("means {} against {}", list(group, &a), list(than, &b)),
                amax < bmin,
            )
        }
        CheckSpec::PointwiseDecreasing { variants } => {
            let rs: Vec<&ConfigResult> = variants.iter().map(get).collect();
            let mut worst: Option<(f64, String)> = None;
            let mut ok = true;
            for w in rs.windows(2) {
                for (i, (a, b)) in w[0]
                    .gamma_rms_ms2
                    .iter()
                    .zip(&w[1].gamma_rms_ms2)
                    .enumerate()
                {
                    if b >= a {
                        ok = false;
                        worst.get_or_insert((
                            w[0].speeds_kmh[i],
                            format!("{} → {}", w[0].name, w[1].name),
                        ));
                    }
                }
            }
            let m = means(variants);
            let txt = match worst {
                None => format!(
                    "γRMS decreases at every speed; means {}",
                    list(variants, &m)
                ),
                Some((v, pair)) => {
                    format!("not at {v} km/h ({pair}); means {}", list(variants, &m))
                }
            };
            (txt, ok)
        }
        CheckSpec::OutlierLow {
            variant,
            group,
            margin,
            spread: sp,
        } => {
            let x = get(variant).mean_gamma_rms_ms2;
            let g = means(group);
            let gm = g.iter().sum::<f64>() / g.len() as f64;
            let rel = spread(&g) / gm;
            let lowest = g.iter().cloned().fold(f64::INFINITY, f64::min);
            let gap = 1.0 - x / lowest;
            (
                format!(
                    "{variant} {x:.3} is {:.1} % below the lowest of {}; their spread is {:.1} % of their mean",
                    gap * 100.0,
                    list(group, &g),
                    rel * 100.0
                ),
                gap > *margin && rel <= *sp,
            )
        }
        CheckSpec::DeflectionRange {
            variants,
            front_max_cm,
            rear_max_cm,
            front_min_cm,
            rear_min_cm,
            tolerance_cm,
        } => {
            let mut fmax = [f64::INFINITY, f64::NEG_INFINITY];
            let mut rmax = fmax;
            let mut fmin = fmax;
            let mut rmin = fmax;
            let widen = |r: &mut [f64; 2], v: f64| {
                r[0] = r[0].min(v * 100.0);
                r[1] = r[1].max(v * 100.0);
            };
            for n in variants {
                let c = get(n);
                for (mx, mn) in c.max_deflection_m.iter().zip(&c.min_deflection_m) {
                    for w in 0..4 {
                        if w < 2 {
                            widen(&mut fmax, mx[w]);
                            widen(&mut fmin, mn[w]);
                        } else {
                            widen(&mut rmax, mx[w]);
                            widen(&mut rmin, mn[w]);
                        }
                    }
                }
            }
            let within = |got: [f64; 2], want: &[f64; 2]| {
                (got[0] - want[0]).abs() <= *tolerance_cm
                    && (got[1] - want[1]).abs() <= *tolerance_cm
            };
            let ok = within(fmax, front_max_cm)
                && within(rmax, rear_max_cm)
                && within(fmin, front_min_cm)
                && within(rmin, rear_min_cm);
            let r = |x: [f64; 2]| format!("{:.2}–{:.2}", x[0], x[1]);
            (
                format!(
                    "max deflection front {} cm, rear {} cm; min front {} cm, rear {} cm (report: {} / {} / {} / {}, ±{} cm)",
                    r(fmax),
                    r(rmax),
                    r(fmin),
                    r(rmin),
                    r(*front_max_cm),
                    r(*rear_max_cm),
                    r(*front_min_cm),
                    r(*rear_min_cm),
                    tolerance_cm
                ),
                ok,
            )
        }
        CheckSpec::BestDiffers { variants } => {
            let best = |key: &dyn Fn(&ConfigResult) -> f64| {
                variants
                    .iter()
                    .map(|n| (n, key(get(n))))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("validated: at least two")
            };
            let (bg, g) = best(&|c| c.mean_gamma_rms_ms2);
            let (be, e) = best(&|c| c.en13059.aw_ms2);
            (
                format!(
                    "lowest mean γRMS: {bg} ({g:.3} m/s²); lowest EN 13059 a_w: {be} ({e:.3} m/s²)"
                ),
                bg != be,
            )
        }
        CheckSpec::RatioAtSpeed {
            variants,
            speed_kmh,
            at_least,
        } => {
            let vals: Vec<Option<f64>> = variants
                .iter()
                .map(|n| {
                    let c = get(n);
                    c.speeds_kmh
                        .iter()
                        .position(|v| (v - speed_kmh).abs() < 1e-9)
                        .map(|i| c.gamma_rms_ms2[i])
                })
                .collect();
            if vals.iter().any(Option::is_none) {
                (
                    format!("not every variant was run at {speed_kmh} km/h"),
                    false,
                )
            } else {
                let v: Vec<f64> = vals.into_iter().flatten().collect();
                let (lo, hi) = range(&v);
                (
                    format!(
                        "γRMS at {speed_kmh} km/h from {lo:.3} to {hi:.3} m/s²: ratio {:.2}",
                        hi / lo
                    ),
                    hi / lo >= *at_least,
                )
            }
        }
        CheckSpec::En13059Ratio { variants, at_least } => {
            let v: Vec<f64> = variants.iter().map(|n| get(n).en13059.aw_ms2).collect();
            let (lo, hi) = range(&v);
            (
                format!(
                    "EN 13059 a_w from {lo:.3} to {hi:.3} m/s²: ratio {:.2}",
                    hi / lo
                ),
                hi / lo >= *at_least,
            )
        }
        CheckSpec::CriticalSpeedBetween {
            variants,
            low_kmh,
            high_kmh,
        } => {
            let c: Vec<f64> = variants.iter().map(|n| get(n).critical_speed_kmh).collect();
            let ok = c.iter().all(|v| v >= low_kmh && v <= high_kmh);
            let txt = variants
                .iter()
                .zip(&c)
                .map(|(n, x)| format!("{n} {x} km/h"))
                .collect::<Vec<_>>()
                .join(", ");
            (
                format!("critical speed: {txt} (expected {low_kmh}–{high_kmh} km/h)"),
                ok,
            )
        }
        CheckSpec::RatioBetween {
            numerator,
            denominator,
            speed_kmh,
            low,
            high,
        } => {
            let (a, b) = (get(numerator), get(denominator));
            let v = speed_kmh.unwrap_or(a.critical_speed_kmh);
            let at = |c: &ConfigResult| {
                c.speeds_kmh
                    .iter()
                    .position(|x| (x - v).abs() < 1e-9)
                    .map(|i| c.gamma_rms_ms2[i])
            };
            match (at(a), at(b)) {
                (Some(x), Some(y)) => {
                    let r = x / y;
                    (
                        format!("γRMS at {v} km/h: {numerator} {x:.3} / {denominator} {y:.3} = {r:.2} (expected {low}–{high})"),
                        r >= *low && r <= *high,
                    )
                }
                _ => (format!("not both variants were run at {v} km/h"), false),
            }
        }
    };
    StatementResult {
        text: s.text.clone(),
        source: s.source.clone(),
        check: kind_name(&s.check).to_string(),
        finding,
        agrees,
    }
}
