//! The digital Wk filter against ISO 2631-1 Table 3, and the evaluation values on signals with
//! closed-form answers.

use std::f64::consts::PI;

use tirelab::criteria::iso2631::{evaluate, wk_filter, WK_TABLE};

const FS: f64 = 1000.0;

/// Checks the digital gain at each 1/3-octave band of `table` between 0.5 and 80 Hz against the
/// tolerance: 1 % from 0.5 to 40 Hz, 2 % up to 80 Hz (docs/model.md#en13059). Returns the failing
/// bands.
fn failures(table: &[(f64, f64)]) -> Vec<(f64, f64, f64)> {
    let wk = wk_filter(FS);
    table
        .iter()
        .filter(|(f, _)| (0.5..=80.0).contains(f))
        .filter_map(|&(f, g)| {
            let got = wk.gain(f);
            let tol = if f <= 40.0 { 0.01 } else { 0.02 };
            ((got / g - 1.0).abs() > tol).then_some((f, g, got))
        })
        .collect()
}

#[test]
fn digital_wk_gain_matches_table_3_at_every_band() {
    let bands = WK_TABLE
        .iter()
        .filter(|(f, _)| (0.5..=80.0).contains(f))
        .count();
    assert_eq!(bands, 23, "0.5 .. 80 Hz is 23 one-third-octave bands");
    let bad = failures(&WK_TABLE);
    assert!(bad.is_empty(), "bands out of tolerance: {bad:?}");
}

#[test]
fn a_table_shifted_by_one_band_fails() {
    // Each frequency paired with its neighbour's weighting, in both directions.
    let up: Vec<(f64, f64)> = WK_TABLE.windows(2).map(|w| (w[0].0, w[1].1)).collect();
    let down: Vec<(f64, f64)> = WK_TABLE.windows(2).map(|w| (w[1].0, w[0].1)).collect();
    assert!(failures(&up).len() > 10, "{:?}", failures(&up));
    assert!(failures(&down).len() > 10, "{:?}", failures(&down));
}

/// A steady sine of amplitude A at a band centre: a_w = A |Wk(f)| / √2, crest factor √2,
/// VDV = |Wk| A (3T/8)^(1/4) — measured after the filter's start-up transient has died.
#[test]
fn evaluation_values_of_a_sine() {
    for (f, g) in [(1.0, 0.482), (4.0, 0.967), (6.3, 1.054), (16.0, 0.768)] {
        let a = 2.0;
        let n = 40_000; // 40 s
        let x: Vec<f64> = (0..n)
            .map(|k| a * (2.0 * PI * f * k as f64 / FS).sin())
            .collect();
        let (_, w) = evaluate(&x, 1.0 / FS);
        // Discard the first 10 s (start-up of the 0.4 Hz high-pass).
        let tail = &w[10_000..];
        let v = tirelab::criteria::iso2631::weighted_values(tail, 1.0 / FS);
        let t = (tail.len() - 1) as f64 / FS;
        let gain = wk_filter(FS).gain(f);
        assert!((gain / g - 1.0).abs() < 0.01);
        assert!(
            (v.aw_ms2 / (a * gain / 2f64.sqrt()) - 1.0).abs() < 2e-3,
            "{f} Hz aw {}",
            v.aw_ms2
        );
        assert!(
            (v.crest_factor / 2f64.sqrt() - 1.0).abs() < 5e-3,
            "{f} Hz crest {}",
            v.crest_factor
        );
        let vdv = a * gain * (3.0 * t / 8.0).powf(0.25);
        assert!(
            (v.vdv_ms175 / vdv - 1.0).abs() < 2e-3,
            "{f} Hz vdv {} vs {vdv}",
            v.vdv_ms175
        );
        // Max over t of the 1-s mean of sin²: 1/2 + |sin ωT| / (2ωT).
        let wt = 2.0 * PI * f;
        let ratio = (1.0 + wt.sin().abs() / wt).sqrt();
        assert!(
            (v.mtvv_ms2 / v.aw_ms2 / ratio - 1.0).abs() < 1e-3,
            "{f} Hz: MTVV {} a_w {}",
            v.mtvv_ms2,
            v.aw_ms2
        );
    }
}
