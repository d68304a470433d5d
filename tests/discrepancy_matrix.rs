//! The discrepancy benchmark matrix: the scorer (an interval covers only with finite bounds
//! around the truth; the rates count what is right, not what ran), a CI-sized matrix (8 of the
//! full matrix's sets, every kind and every catalogue effect) whose right-verdict and coverage
//! rates are held to thresholds, and the full matrix of the headline in
//! docs/lab/discrepancy-matrix.md behind `--ignored`
//! (`cargo test --release --test discrepancy_matrix -- --ignored`, about 40 minutes on two idle
//! cores). The seeds are the full matrix's (11–14), fixed before the runs. What these hold is
//! in docs/testing/discrepancy.md.

use serde_json::Value;
use tirelab::discrepancy::benchmark::{
    benchmark, cases, covers, markdown, run_outcome, score, Benchmark, Case, Kind, Rates, Spec,
};
use tirelab::discrepancy::uncertainty::SIGMA_SCALE;
use tirelab::discrepancy::Options;
use tirelab::effects::CATALOGUE;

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
                speed_jitter: vec![0.02, 0.5],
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

fn stiffness_case() -> Case {
    let spec = Spec {
        seeds: vec![1],
        noise_ms2: vec![0.05],
        traces: vec![true],
        effects: vec!["stiffness-error".into()],
        kinds: vec![Kind::Exact],
        ..Spec::default()
    };
    cases(&spec).unwrap().remove(0)
}

/// An interval covers only with two finite bounds around the truth: a NaN or infinite bound
/// (a fit that gave no σ) is a miss, not a hit.
#[test]
fn an_interval_without_finite_bounds_never_covers() {
    assert!(covers(1.07, 1.09, 1.08));
    assert!(covers(1.08, 1.08, 1.08));
    assert!(!covers(1.09, 1.10, 1.08));
    assert!(
        !covers(1.09, 1.07, 1.08),
        "an inverted interval holds nothing"
    );
    for (lo, hi) in [
        (f64::NAN, 1.09),
        (1.07, f64::NAN),
        (f64::NAN, f64::NAN),
        (f64::NEG_INFINITY, 1.09),
        (1.07, f64::INFINITY),
        (f64::NEG_INFINITY, f64::INFINITY),
    ] {
        assert!(!covers(lo, hi, 1.08), "[{lo}, {hi}]");
    }
}

/// Through the serialised outcome: σ or bounds `null` (serde_json writes NaN and ±∞ so), a
/// parameter without σ, or one bound only: each is scored (counted in the denominator) and does
/// not cover.
#[test]
fn missing_or_null_bounds_are_scored_as_misses() {
    let case = stiffness_case();
    for params in [
        // Object form: the point estimate of a candidate that was not refitted.
        serde_json::json!([
            {"name": "front_factor", "value": 1.08, "sigma": null, "lo": null, "hi": null},
            {"name": "rear_factor", "value": 1.08, "sigma": 0.01, "lo": null, "hi": null}
        ]),
        // Array form: σ missing, σ null.
        serde_json::json!([["front_factor", 1.08], ["rear_factor", 1.08, 0.01]]),
        serde_json::json!([["front_factor", 1.08, null], ["rear_factor", 1.08, 0.01]]),
        // One bound only.
        serde_json::json!([
            {"name": "front_factor", "value": 1.08, "lo": 1.07},
            {"name": "rear_factor", "value": 1.08, "lo": 1.07, "hi": 1.09}
        ]),
    ] {
        let out = serde_json::json!({
            "named_effect": "stiffness-error", "verdict": "v",
            "ranking": [{"name": "stiffness-error", "parameters": params}]
        });
        let r = score(&case, &out);
        assert!(r.correct);
        let got: Vec<(&str, bool)> = r
            .coverage
            .iter()
            .map(|c| (c.param.as_str(), c.covered))
            .collect();
        assert_eq!(
            got,
            [("front_factor", false), ("rear_factor", true)],
            "{params}"
        );
        let rates = Rates::of(&[r]);
        assert_eq!((rates.covered, rates.intervals), (1, 2), "{params}");
    }
}

/// The rates count verdicts over cases and covering intervals over intervals scored; no
/// name where one is hidden is wrong, and a named effect that reports no parameter counts its
/// parameters as misses (not as no intervals).
#[test]
fn rates_count_what_is_right_not_what_ran() {
    let case = stiffness_case();
    let silent = score(&case, &serde_json::json!({"named_effect": null}));
    assert_eq!(
        (silent.top1, silent.all_found, silent.correct),
        (Some(false), Some(false), false)
    );
    assert!(silent.coverage.is_empty());
    let named_no_intervals = score(
        &case,
        &serde_json::json!({"named_effect": "stiffness-error"}),
    );
    assert!(named_no_intervals.correct);
    assert_eq!(named_no_intervals.coverage.len(), 2);
    assert!(named_no_intervals.coverage.iter().all(|c| !c.covered));
    let wrong = score(&case, &serde_json::json!({"named_effect": "mast-mode"}));
    assert_eq!((wrong.top1, wrong.correct), (Some(false), false));
    let r = Rates::of(&[silent, named_no_intervals, wrong]);
    assert_eq!(
        r,
        Rates {
            correct: 1,
            cases: 3,
            covered: 0,
            intervals: 2
        }
    );
}

/// The CI-sized matrix: one seed of the full matrix's (11), with traces, noise 0.05 m/s², and
/// one cell per catalogue effect, the kinds taken in turn along the catalogue's order (exact,
/// alternative, paired, exact, …), plus no effect and the pitch-inertia error: every kind and
/// every effect, 8 cases, 21 intervals. The cells are picked from [`cases`] of the full spec, so
/// their generator seeds are the full matrix's: these are 8 of its 160 sets.
fn ci_cases() -> Vec<Case> {
    let spec = Spec {
        seeds: vec![11],
        noise_ms2: vec![0.05],
        traces: vec![true],
        ..Spec::default()
    };
    let turn = [Kind::Exact, Kind::Alternative, Kind::Paired];
    let mut picks: Vec<(Kind, String)> = CATALOGUE
        .iter()
        .enumerate()
        .map(|(i, e)| (turn[i % 3], e.to_string()))
        .collect();
    picks.push((Kind::Absent, "none".into()));
    picks.push((Kind::Unexplained, "pitch-inertia".into()));
    cases(&spec)
        .unwrap()
        .into_iter()
        .filter(|c| picks.contains(&(c.kind, c.effect.clone())))
        .collect()
}

/// The CI-sized matrix's thresholds. Verdicts: all 8 right (measured 8/8; the full matrix's
/// headline is 159/160, so one wrong verdict in these 8 is already a rate of 88 %). Intervals:
/// at least 19 of 21 cover (measured 21/21): two misses is the most 21 intervals with a true
/// 95 % coverage show with probability 0.92 (binomial), so a third says the σ are too small.
const CI_CORRECT: usize = 8;
const CI_COVERED: usize = 19;

fn ci_holds(r: &Rates) -> Result<(), String> {
    let mut e = vec![];
    if r.correct < CI_CORRECT {
        e.push(format!(
            "{}/{} verdicts right, below {CI_CORRECT}",
            r.correct, r.cases
        ));
    }
    if r.covered < CI_COVERED {
        e.push(format!(
            "{}/{} intervals cover the truth, below {CI_COVERED}",
            r.covered, r.intervals
        ));
    }
    if e.is_empty() {
        Ok(())
    } else {
        Err(e.join("; "))
    }
}

/// A workflow that names the best-ranked catalogue effect alone, whatever the evidence (the
/// selection broken to its first step): the outcome with its names replaced.
fn first_ranked_alone(v: &Value) -> Value {
    let mut v = v.clone();
    let first = v["ranking"]
        .as_array()
        .and_then(|r| r.iter().find(|c| c["name"] != "none"))
        .map(|c| c["name"].clone())
        .unwrap_or(Value::Null);
    v["named_effect"] = first;
    v["second_effect"] = Value::Null;
    v["effects"] = Value::Array(vec![]);
    v
}

/// The outcome with every reported interval `factor` times as wide about its value.
fn intervals_scaled(v: &Value, factor: f64) -> Value {
    let mut v = v.clone();
    for c in v["ranking"].as_array_mut().into_iter().flatten() {
        for p in c["parameters"].as_array_mut().into_iter().flatten() {
            if let (Some(x), Some(lo), Some(hi)) =
                (p["value"].as_f64(), p["lo"].as_f64(), p["hi"].as_f64())
            {
                p["lo"] = (x - (x - lo) * factor).into();
                p["hi"] = (x + (hi - x) * factor).into();
            }
        }
    }
    v
}

/// The CI-sized matrix through the real workflow: the right-verdict rate and the interval
/// coverage rate against [`CI_CORRECT`] and [`CI_COVERED`]. The same outcomes with the selection
/// broken (the first-ranked effect named alone: the two pairs lose their second effect, no effect
/// and the pitch-inertia error get a name, at most 4/8 right) or the intervals shrunk to
/// a fifth of their width before the σ scale calibrated on the prior's sets
/// (`uncertainty::SIGMA_SCALE`; measured 15/21 cover) must fail the same check. Before that
/// scale the intervals were already wide on these sets (median |error| 0.12 of the half-width,
/// 0.23 σ against 0.67 for a right σ; the largest 0.83, the obstacle height), so the coverage
/// threshold catches a σ shrunk about four times or more below its uncalibrated value, about six
/// below the calibrated one (a fifth of the calibrated width: 19/21 still cover).
#[test]
fn ci_matrix_rates() {
    let cs = ci_cases();
    assert_eq!(cs.len(), 8);
    let o = Options::default();
    let mut outcomes = vec![];
    let mut results = vec![];
    for c in &cs {
        let v = run_outcome(c, &o).unwrap();
        let r = score(c, &v);
        eprintln!(
            "{} {} (generator seed {}): named {:?}, {}; intervals {}",
            c.kind.name(),
            c.effect,
            c.synth_seed,
            r.named,
            if r.correct { "right" } else { "wrong" },
            r.coverage
                .iter()
                .map(|k| format!(
                    "{}.{} {:.5} [{:.5}, {:.5}] for {} {}",
                    k.effect,
                    k.param,
                    k.value,
                    k.lo,
                    k.hi,
                    k.truth,
                    if k.covered { "covers" } else { "MISSES" }
                ))
                .collect::<Vec<_>>()
                .join(", ")
        );
        outcomes.push(v);
        results.push(r);
    }
    let rates = Rates::of(&results);
    eprintln!("{rates:?}");
    // Every catalogue effect's parameters are scored where it is hidden and named.
    assert_eq!(rates.intervals, 21, "{rates:?}");
    let rescored = |f: &dyn Fn(&Value) -> Value| {
        Rates::of(
            &cs.iter()
                .zip(&outcomes)
                .map(|(c, v)| score(c, &f(v)))
                .collect::<Vec<_>>(),
        )
    };
    let broken_selection = rescored(&first_ranked_alone);
    let narrow = rescored(&|v| intervals_scaled(v, 0.2 / SIGMA_SCALE));
    eprintln!("first-ranked alone: {broken_selection:?}; intervals a fifth as wide as before the σ scale: {narrow:?}");
    assert!(ci_holds(&broken_selection).is_err(), "{broken_selection:?}");
    assert!(ci_holds(&narrow).is_err(), "{narrow:?}");
    // The rescoring is the scoring: unchanged outcomes give the same rates.
    assert_eq!(rescored(&|v| v.clone()), rates);
    ci_holds(&rates).unwrap();
    let b = Benchmark {
        seeds: vec![11],
        run_speeds: o.run_speeds,
        speed_jitter: Spec::default().speed_jitter,
        summary: vec![],
        results,
    };
    let md = markdown(&b);
    assert!(
        md.contains("| exact | speed-dependent-damping | 11 | 0.05 | yes |"),
        "{md}"
    );
}

/// The full matrix behind the headline of docs/lab/discrepancy-matrix.md: seeds 11–14, noise
/// 0.05 and 0.15 m/s², with traces: 160 cases, 408 intervals. Measured: 159/160 verdicts right
/// and 396/408 intervals cover. Thresholds: at least 158/160 right (one more wrong verdict than
/// measured) and 390/408 covering (95.6 %: six more misses than measured, still above the
/// nominal 95 %'s 388). About 40 minutes on two idle cores:
/// `cargo test --release --test discrepancy_matrix -- --ignored`.
#[test]
#[ignore = "the full matrix: about 40 minutes on two idle cores; run with --ignored"]
fn full_matrix() {
    let spec = Spec {
        seeds: vec![11, 12, 13, 14],
        traces: vec![true],
        progress: true,
        ..Spec::default()
    };
    let b = benchmark(&spec, &Options::default()).unwrap();
    println!("{}", markdown(&b));
    let r = Rates::of(&b.results);
    println!("{r:?}");
    assert_eq!((r.cases, r.intervals), (160, 408), "{r:?}");
    assert!(
        r.correct >= 158,
        "{}/160 verdicts right, below 158",
        r.correct
    );
    assert!(
        r.covered >= 390,
        "{}/408 intervals cover, below 390",
        r.covered
    );
}
