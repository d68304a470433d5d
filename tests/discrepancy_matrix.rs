//! The discrepancy benchmark matrix: a fast subset in CI (one seed, traces, the
//! low noise level: stiffness error exact and alternative, and no effect), and the full matrix
//! behind `--ignored` (`cargo test --release --test discrepancy_matrix -- --ignored`, about an
//! hour on two idle cores; the README's table comes from `tirelab discrepancy-benchmark`).
//! The seeds are fixed in advance (21 here, 11 and 12 for the README), not picked after runs.

use tirelab::discrepancy::benchmark::{benchmark, cases, markdown, score, Kind, Spec};
use tirelab::discrepancy::Options;

#[test]
fn the_matrix_has_its_cells_and_rejects_bad_specs() {
    let all = cases(&Spec::default()).unwrap();
    // 6 exact + 6 alternative + 6 paired + absent + unexplained, × 2 noise × 2 traces × 2 seeds.
    assert_eq!(all.len(), 20 * 2 * 2 * 2);
    assert!(all
        .iter()
        .filter(|c| c.kind == Kind::Paired)
        .all(|c| c.truth.len() == 2 && c.truth[0] != c.truth[1]));
    // Every set is its own draw.
    let mut seeds: Vec<u64> = all.iter().map(|c| c.synth_seed).collect();
    seeds.sort();
    seeds.dedup();
    assert_eq!(seeds.len(), all.len());
    for (spec, says) in [
        (
            Spec {
                effects: vec!["wobble".into()],
                ..Spec::default()
            },
            "unknown effect",
        ),
        (
            Spec {
                seeds: vec![],
                ..Spec::default()
            },
            "seed",
        ),
        (
            Spec {
                noise_ms2: vec![-1.0],
                ..Spec::default()
            },
            "--noise",
        ),
        (
            Spec {
                speed_jitter: 0.5,
                ..Spec::default()
            },
            "--jitter",
        ),
    ] {
        let e = cases(&spec).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
}

/// The scoring reads the workflow's serialised output, in today's form and in the reworked
/// one (an `effects` list of names, intervals as bounds).
#[test]
fn scoring_reads_both_output_forms() {
    let spec = Spec {
        seeds: vec![1],
        noise_ms2: vec![0.05],
        traces: vec![true],
        effects: vec!["stiffness-error".into(), "mast-mode".into()],
        kinds: vec![Kind::Paired, Kind::Absent, Kind::Unexplained],
        ..Spec::default()
    };
    let cs = cases(&spec).unwrap();
    let pair = cs.iter().find(|c| c.kind == Kind::Paired).unwrap();
    assert_eq!(pair.truth, ["stiffness-error", "sensor-position"]);
    let today = serde_json::json!({
        "named_effect": "stiffness-error", "second_effect": null, "verdict": "v",
        "effects": [{"name": "stiffness-error", "values": [1.07, 1.1]}],
        "ranking": [{"name": "stiffness-error", "parameters": [["front_factor", 1.07, 0.01], ["rear_factor", 1.1, 0.001]]}],
        "gap_before": 0.1, "gap_after": 0.05
    });
    let r = score(pair, &today);
    assert_eq!(r.top1, Some(true));
    assert_eq!(r.all_found, Some(false));
    assert!(!r.correct);
    // 1.08 within 1.07 ± 1.96·0.01; not within 1.1 ± 1.96·0.001.
    assert_eq!(
        r.coverage.iter().map(|c| c.covered).collect::<Vec<_>>(),
        [true, false]
    );
    let reworked = serde_json::json!({
        "named_effect": "stiffness-error", "verdict": "v",
        "effects": ["stiffness-error", "sensor-position"],
        "ranking": [{"name": "sensor-position", "parameters": [{"name": "dx_m", "value": 0.31, "lo": 0.25, "hi": 0.35}]}],
        "gap_before": 0.1, "gap_after": 0.01
    });
    let r = score(pair, &reworked);
    assert!(r.correct && r.all_found == Some(true));
    assert!(r.coverage.iter().any(|c| c.param == "dx_m" && c.covered));
    let absent = cs.iter().find(|c| c.kind == Kind::Absent).unwrap();
    assert!(score(absent, &serde_json::json!({"named_effect": null})).correct);
    assert!(!score(absent, &today).correct);
    let unexplained = cs.iter().find(|c| c.kind == Kind::Unexplained).unwrap();
    assert!(
        score(
            unexplained,
            &serde_json::json!({"named_effect": "unexplained"})
        )
        .correct
    );
    assert!(!score(unexplained, &serde_json::json!({"named_effect": null})).correct);
}

/// The CI subset, through the real workflow: the exact stiffness error is named with intervals
/// that are scored, no effect gets no name, and the alternative (progressive) stiffness error
/// is run and scored (its verdict is what the matrix measures, not asserted here).
#[test]
fn fast_subset() {
    let spec = Spec {
        seeds: vec![21],
        noise_ms2: vec![0.05],
        traces: vec![true],
        effects: vec!["stiffness-error".into()],
        kinds: vec![Kind::Exact, Kind::Alternative, Kind::Absent],
        ..Spec::default()
    };
    let b = benchmark(&spec, &Options::default()).unwrap();
    assert_eq!(b.results.len(), 3);
    let exact = &b.results[0];
    assert_eq!(exact.case.kind, Kind::Exact);
    assert_eq!(exact.top1, Some(true), "{}", exact.verdict);
    assert_eq!(exact.coverage.len(), 2, "{:?}", exact.coverage);
    let alt = &b.results[1];
    assert!(alt.top1.is_some() && alt.case.hidden[0].starts_with("progressive-stiffness"));
    let absent = &b.results[2];
    assert!(absent.correct, "{}", absent.verdict);
    let md = markdown(&b);
    assert!(md.contains("| exact | yes | 0.05 | 1 |"), "{md}");
}

#[test]
#[ignore = "the full matrix: about an hour; run with --ignored"]
fn full_matrix() {
    let spec = Spec {
        progress: true,
        ..Spec::default()
    };
    let b = benchmark(&spec, &Options::default()).unwrap();
    assert_eq!(b.results.len(), 160);
    println!("{}", markdown(&b));
}
