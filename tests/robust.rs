//! Robust designs: a study with `[problem.robust]` runs from the CLI, every
//! recommended design's robust figures re-simulate from its exported tire file alone under the
//! sample drawn from the study's seed, the sample does not depend on the thread count, and bad
//! robust settings are one-line errors naming the key.

mod common;
use common::{check_fails, short_robust_study, tirelab};

use std::path::Path;

use tirelab::criteria::GammaRmsSettings;
use tirelab::design::Design;
use tirelab::optimise::Objective;
use tirelab::robust::{quantile, RawRobust};
use tirelab::sim::SimParams;
use tirelab::study::optimise::{OptimiseStudy, RawOptimiseStudy};
use tirelab::tire::TireSet;
use tirelab::truck::Truck;
use tirelab::vehicle::Payload;

/// `studies/robust.toml` with its first two runs, small budgets and a small sample (CI time).
fn small(dir: &Path) -> std::path::PathBuf {
    short_robust_study(dir, 2, 30)
}

#[test]
fn robust_figures_re_simulate_from_the_tire_files() {
    let d = tempfile::tempdir().unwrap();
    let f = small(d.path());
    let out = d.path().join("out");
    let o = tirelab(&[
        "study",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&f).unwrap();
    let raw: RawOptimiseStudy = toml::from_str(&text).unwrap();
    let rraw: RawRobust = raw.problem.robust.clone().unwrap();
    let study = OptimiseStudy::validate(raw, Path::new("studies")).unwrap();
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let recs = res["recommended"].as_array().unwrap();
    assert_eq!(recs.len(), 2, "both runs recommend a design");
    let sample = rraw.resolve("problem.robust").unwrap();
    assert_eq!(sample.conditions.len(), 4);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Under uncertain conditions"), "{report}");
    for rec in recs {
        let name = rec["name"].as_str().unwrap();
        let run = study.runs.iter().find(|r| r.name == name).unwrap();
        let p = &run.problem;
        let st = &rec["robust"];
        let samples: Vec<f64> = st["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(samples.len(), 4, "{name}");
        // The tire file alone, built under each condition, swept with the payload drawn.
        let set = TireSet::from_file(&out.join(rec["tire_file"].as_str().unwrap())).unwrap();
        let nominal = Design {
            front_cm: set.front.law.cm_coefficients(),
            rear_cm: set.rear.law.cm_coefficients(),
            front_damping_n_s_per_m: set.front.damping_n_s_per_m,
            rear_damping_n_s_per_m: set.rear.damping_n_s_per_m,
            seat: Default::default(),
        };
        // The design of results.json gives the reported figures bit for bit.
        let dj: Design = serde_json::from_value(rec["design"].clone()).unwrap();
        assert_eq!(p.robust_stats(&dj, 0.0).unwrap().samples, samples, "{name}");
        for (c, want) in sample.conditions.iter().zip(&samples) {
            let built = c.apply(&nominal);
            let mut t = set.clone();
            t.front.law = built.front_law();
            t.rear.law = built.rear_law();
            t.front.damping_n_s_per_m = built.front_damping_n_s_per_m;
            t.rear.damping_n_s_per_m = built.rear_damping_n_s_per_m;
            let kg = c.payload_kg.expect("the study samples the payload");
            let v = p
                .vehicle
                .clone()
                .with_payload((kg > 0.0).then(|| Payload::travel(kg)));
            let got = Truck::new(v, t)
                .unwrap()
                .sweep(&p.speeds_kmh, &p.sim, &GammaRmsSettings::default())
                .unwrap()
                .mean_gamma_rms_ms2;
            // The tire file stores the law in SI, so its coefficients come back within an ulp
            // or two of the design's, and an ulp can move an adaptive step (a wheel leaving the
            // ground is located to the integrator's tolerance): the re-simulation agrees to the
            // integration accuracy the convergence tests hold (0.1 %), here seen at ~5e-5.
            assert!(
                (got - want).abs() <= 1e-3 * want,
                "{name}: {got} against {want}"
            );
        }
        let mean = samples.iter().sum::<f64>() / 4.0;
        assert!((st["mean"].as_f64().unwrap() - mean).abs() < 1e-12);
        assert!((st["quantile_value"].as_f64().unwrap() - quantile(&samples, 0.9)).abs() < 1e-12);
        // A robust run minimised the mean: its recorded objective is the mean; a nominal
        // run's is its nominal objective.
        let obj = rec["objective"].as_f64().unwrap();
        if p.robust_objective {
            assert!((obj - mean).abs() < 1e-12, "{name}: {obj} {mean}");
        } else {
            assert!(
                (obj - st["nominal"].as_f64().unwrap()).abs() < 1e-12,
                "{name}"
            );
        }
    }
}

#[test]
fn a_robust_run_recommends_the_best_design_the_study_put_through_its_sample() {
    // All four runs (two seeds of each kind), short budgets, the sample of 4: a robust search
    // this short ends worse on the sample than another run's design (robust-2 here).
    let d = tempfile::tempdir().unwrap();
    let f = short_robust_study(d.path(), 4, 100);
    let out = d.path().join("out");
    let o = tirelab(&["study", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let c = &res["robust_comparison"];
    let runs = c["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    let val = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    let mut pooled = 0;
    for rec in res["recommended"].as_array().unwrap() {
        let name = rec["name"].as_str().unwrap();
        let row = runs.iter().find(|r| r["name"] == name).unwrap();
        let mean = val(&rec["robust"], "mean");
        assert_eq!(val(row, "recommended_value"), mean, "{name}");
        if !row["robust_objective"].as_bool().unwrap() {
            assert!(
                rec.get("design_from").is_none(),
                "{name}: a nominal run keeps its own"
            );
            continue;
        }
        // At least as good on its own statistic as every design the study put through the
        // sample, and exactly the best of them (the pool's choice, not merely a good one).
        let best = runs
            .iter()
            .map(|r| val(r, "own_value"))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(mean, best, "{name}");
        assert_eq!(val(rec, "objective"), mean, "{name}");
        if let Some(from) = rec["design_from"].as_str() {
            pooled += 1;
            // The design is that run's, and the figures are its (nothing re-scored).
            let src = res["recommended"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["name"] == from)
                .unwrap();
            assert_eq!(rec["design"], src["design"], "{name}");
            assert_eq!(rec["robust"], src["robust"], "{name}");
            assert!(
                val(row, "own_value") > mean,
                "{name}: its own search was worse"
            );
            assert_eq!(val(rec, "own_search_objective"), val(row, "own_value"));
            let stdout = String::from_utf8_lossy(&o.stdout);
            assert!(stdout.contains(&format!("({from}'s design)")), "{stdout}");
        }
    }
    // The figures of this study (seeds 1 and 2, budget 100) do pool: else the test shows nothing.
    assert!(pooled >= 1, "{c}");
    // The verdict compares the kinds' difference with the seed spread, as stated.
    let own = |robust: bool| -> Vec<f64> {
        runs.iter()
            .filter(|r| r["robust_objective"].as_bool().unwrap() == robust)
            .map(|r| val(r, "own_value"))
            .collect()
    };
    let (n, r) = (own(false), own(true));
    let diff = (n[0] + n[1]) / 2.0 - (r[0] + r[1]) / 2.0;
    let spread = (n[0] - n[1]).abs().max((r[0] - r[1]).abs());
    assert!((val(c, "difference") - diff).abs() < 1e-12);
    assert!((val(c, "seed_spread") - spread).abs() < 1e-12);
    assert_eq!(
        c["within_seed_spread"].as_bool().unwrap(),
        diff.abs() <= spread
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains(c["verdict"].as_str().unwrap()));
}

#[test]
fn robust_figures_do_not_depend_on_the_thread_count() {
    let d = tempfile::tempdir().unwrap();
    let f = small(d.path());
    let text = std::fs::read_to_string(&f).unwrap();
    let raw: RawOptimiseStudy = toml::from_str(&text).unwrap();
    let study = OptimiseStudy::validate(raw, Path::new("studies")).unwrap();
    let p = &study.runs[1].problem;
    assert!(p.robust_objective);
    // A feasible design: the projection of the box's centre.
    let (x, _) = p.project(&vec![0.5; p.space.dim()]).unwrap();
    let design = p.space.decode(&x);
    let at = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| p.robust_stats(&design, 1.0).unwrap())
    };
    let (a, b) = (at(1), at(2));
    assert_eq!(a, b);
    assert!(a.samples.iter().all(|v| v.is_finite() && *v > 0.0));
    // The sample spreads the objective: the conditions matter.
    let spread = a.samples.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - a.samples.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 1e-3, "{a:?}");
    let _ = SimParams::default();
}

#[test]
fn bad_robust_settings_are_one_line_errors_naming_the_key() {
    let b = std::fs::read_to_string("studies/robust.toml").unwrap();
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.toml");
    std::fs::write(&f, &b).unwrap();
    let o = tirelab(&["study", "--check", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sub = |from: &str, to: &str| {
        assert!(b.contains(from), "{from}");
        b.replacen(from, to, 1)
    };
    check_fails(
        &sub("stiffness_tolerance = 0.05", "stiffness_tolerance = 0.9"),
        &["problem.robust.stiffness_tolerance", "0.9"],
    );
    check_fails(
        &sub("samples = 12", "samples = 0"),
        &["problem.robust.samples", "0"],
    );
    check_fails(
        &sub("statistic = \"mean\"", "statistic = \"median\""),
        &["problem.robust.statistic", "median"],
    );
    check_fails(
        &sub("quantile = 0.9", "quantile = 0.2"),
        &["problem.robust.quantile", "0.2"],
    );
    check_fails(
        &sub("payload_kg = [0, 2000]", "payload_kg = [2000, 0]"),
        &["problem.robust.payload_kg", "lo <= hi"],
    );
    check_fails(
        &sub("seed = 1\nstiffness", "sead = 1\nstiffness"),
        &["sead"],
    );
    check_fails(
        &sub("robust_objective = false", "robust_objective = 3"),
        &["robust_objective"],
    );
}
