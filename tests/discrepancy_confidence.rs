//! The discrepancy verdicts' confidence is calibrated, and the named model's 90 % intervals
//! cover the truth 85–95 % of the time, on sets the confidence map never saw: the first 100
//! sets of the prior's seed 2 (the shipped map was fitted on seed 1;
//! docs/guide/discrepancy.md#confidence). Plus the command's journal: resumed, and run on
//! another thread count, it gives the same sets.

mod common;

use common::tirelab;
use serde_json::Value;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn run(args: &[&str]) -> std::process::Output {
    let o = tirelab(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

/// The journal's lines with the timing removed.
fn sets(dir: &std::path::Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("sets.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).unwrap();
            if let Some(m) = v.as_object_mut() {
                m.remove("wall_time_s");
            }
            v
        })
        .collect()
}

#[test]
fn on_a_fresh_seed_the_stated_confidence_is_the_fraction_right_and_90_percent_intervals_cover_the_truth_85_to_95_percent(
) {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("cal");
    run(&[
        "discrepancy-calibration",
        "--seed",
        "2",
        "--sets",
        "100",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let c: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    let md = std::fs::read_to_string(out.join("calibration.md")).unwrap();
    assert!(out.join("reliability.svg").exists());
    assert_eq!(c["sets"], 100);
    // Every bin of stated confidence holds a fraction right whose Clopper–Pearson interval
    // (95 % family-wise over the bins) contains the bin's mean stated confidence.
    for b in c["bins"].as_array().unwrap() {
        if b["sets"].as_u64().unwrap() == 0 {
            continue;
        }
        assert!(
            b["within"].as_bool().unwrap(),
            "bin {}–{}: {} of {} right, stated {:.3}, interval {:.3}–{:.3}\n{md}",
            b["lo"],
            b["hi"],
            b["right"],
            b["sets"],
            b["mean_confidence"].as_f64().unwrap(),
            b["observed_lo"].as_f64().unwrap(),
            b["observed_hi"].as_f64().unwrap()
        );
    }
    // Calibrated overall: the stated confidences sum to the verdicts right within 2.58 of
    // their binomial σ (√Σ p(1 − p)).
    let rs = c["results"].as_array().unwrap();
    let p: Vec<f64> = rs
        .iter()
        .map(|r| r["confidence"].as_f64().unwrap())
        .collect();
    let right = rs.iter().filter(|r| r["right"] == true).count() as f64;
    let sum: f64 = p.iter().sum();
    let sd = p.iter().map(|p| p * (1.0 - p)).sum::<f64>().sqrt();
    assert!(
        (sum - right).abs() <= 2.58 * sd,
        "stated {sum:.1} right against {right} (σ {sd:.2})\n{md}"
    );
    // And it tells right from wrong: a constant at the base rate would be calibrated too. The
    // previous map's 10-fold cross-validated Brier score on its 320 training sets was 0.71 of
    // the base rate's, and the shipped map's on these 100 sets is 0.61; 0.85 leaves room for
    // the sampling of 100 sets and fails a confidence that carries nothing beyond the base
    // rate (1).
    let (brier, base) = (
        c["brier"].as_f64().unwrap(),
        c["brier_base_rate"].as_f64().unwrap(),
    );
    assert!(brier < 0.85 * base, "Brier {brier} against {base}\n{md}");
    // Simulation-based calibration of the intervals.
    let (n, k) = (
        c["intervals"].as_u64().unwrap(),
        c["intervals_covered"].as_u64().unwrap(),
    );
    assert!(n >= 60, "only {n} intervals scored\n{md}");
    let cov = k as f64 / n as f64;
    assert!((0.85..=0.95).contains(&cov), "{k}/{n} cover\n{md}");
    assert!(c["calibrated"].as_bool().unwrap(), "{md}");
}

#[test]
fn a_resumed_check_on_another_thread_count_gives_the_same_sets_and_a_wrong_journal_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let cal = |out: &str, sets: &str, extra: &[&str]| {
        let mut args = vec![
            "discrepancy-calibration",
            "--seed",
            "3",
            "--sets",
            sets,
            "--out",
            out,
            "--quiet",
        ];
        args.extend(extra);
        tirelab(&args)
    };
    assert!(cal(a, "2", &["--threads", "1"]).status.success());
    assert!(cal(b, "1", &[]).status.success());
    // Without --resume the folder's journal is refused, whole.
    let o = cal(b, "2", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    let o = run(&[
        "discrepancy-calibration",
        "--seed",
        "3",
        "--sets",
        "2",
        "--out",
        b,
        "--quiet",
        "--resume",
    ]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("(1 run now"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let (sa, sb) = (sets(a.as_ref()), sets(b.as_ref()));
    assert_eq!(sa.len(), 3);
    assert_eq!(sa, sb);
    // A journal of another seed is not continued.
    let o = tirelab(&[
        "discrepancy-calibration",
        "--seed",
        "4",
        "--sets",
        "3",
        "--out",
        b,
        "--quiet",
        "--resume",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("sets.jsonl"), "{}", stderr(&o));
    // No set at all is an error, not an empty check.
    let o = cal(d.path().join("c").to_str().unwrap(), "0", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--sets"), "{}", stderr(&o));
}
