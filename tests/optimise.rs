//! Feasibility (Clarabel), the optimisation driver (journal, resume, determinism) and bad input
//! of optimisation studies.

mod common;
use common::check_fails;

use std::path::Path;
use std::process::Output;

use tirelab::constraints::clarabel::{check_feasible, project, Projection};
use tirelab::constraints::{min_stiffness_n_per_cm, RawConstraints};
use tirelab::design::RawDesign;
use tirelab::optimise::{optimise, JournalHeader};
use tirelab::study::optimise::{OptimiseStudy, RawOptimiseStudy};

fn design(text: &str) -> tirelab::design::DesignSpace {
    toml::from_str::<RawDesign>(text)
        .unwrap()
        .resolve()
        .unwrap()
}

fn constraints(text: &str) -> tirelab::constraints::Constraints {
    // Design loads of the pneumatic truck (most loaded wheel per axle) and P_b(1) = 1.
    toml::from_str::<RawConstraints>(text)
        .unwrap()
        .resolve(
            &tirelab::constraints::LoadSet {
                unladen: [8673.0, 9246.0],
                laden: vec![],
                rated: None,
            },
            &[],
            [1.0, 1.0],
            None,
        )
        .unwrap()
}

fn solved(p: Projection) -> (Vec<f64>, f64) {
    match p {
        Projection::Solved { x, distance } => (x, distance),
        Projection::Failed { status } => panic!("{status}"),
    }
}

#[test]
fn projection_onto_a_box_is_clamping() {
    let s =
        design("family = \"linear\"\nc1_n_per_cm = [1000, 9000]\ndamping_n_s_per_m = [1000, 2000]");
    let c = constraints("min_stiffness_n_per_cm = 500");
    for (x0, want) in [
        ([1.7, -0.3], [1.0, 0.0]),
        ([0.4, 0.6], [0.4, 0.6]),
        ([-2.0, 0.5], [0.0, 0.5]),
    ] {
        let (x, d) = solved(project(&s, &c, &x0));
        for i in 0..2 {
            assert!((x[i] - want[i]).abs() < 1e-6, "{x0:?} -> {x:?}");
        }
        let dd = ((x0[0] - want[0]).powi(2) + (x0[1] - want[1]).powi(2)).sqrt();
        assert!((d - dd).abs() < 1e-6);
    }
}

#[test]
fn projection_onto_the_static_deflection_half_space() {
    // c1 ≥ W / δ_max: with δ_max = 1.5 cm the rear wheel (9246 N) needs c1 ≥ 6164 N/cm, i.e.
    // x ≥ (6164 − 1000) / 8000 = 0.6455 in the normalised box; damping untouched.
    let s =
        design("family = \"linear\"\nc1_n_per_cm = [1000, 9000]\ndamping_n_s_per_m = [1000, 2000]");
    let c = constraints("min_stiffness_n_per_cm = 500\nmax_static_deflection_cm = 1.5");
    let xmin = (9246.0 / 1.5 - 1000.0) / 8000.0;
    let (x, d) = solved(project(&s, &c, &[0.2, 0.3]));
    assert!(
        (x[0] - xmin).abs() < 1e-6 && (x[1] - 0.3).abs() < 1e-6,
        "{x:?}"
    );
    assert!((d - (xmin - 0.2)).abs() < 1e-6);
    // A feasible point does not move.
    let (x, d) = solved(project(&s, &c, &[0.9, 0.3]));
    assert!((x[0] - 0.9).abs() < 1e-7 && d < 1e-6);
}

#[test]
fn negative_stiffness_between_grid_points_is_caught_exactly() {
    // k(z) = 2450 − 3900 z + 1500 z² (N/cm): 50 at z = 1, 650 at z = 2, but −85 at z = 1.3.
    let s = design(
        "family = \"cubic\"\nc1_n_per_cm = [1000, 9000]\nc2_n_per_cm2 = [-3000, 3000]\nc3_n_per_cm3 = [-1000, 1000]",
    );
    let c = constraints("min_stiffness_n_per_cm = 10\nstiffness_range_cm = 4");
    let x0 = [
        (2450.0 - 1000.0) / 8000.0,
        (-1950.0 + 3000.0) / 6000.0,
        (500.0 + 1000.0) / 2000.0,
    ];
    let d0 = s.decode(&x0);
    assert!((d0.front_cm[0] - 2450.0).abs() < 1e-9 && (d0.front_cm[1] + 1950.0).abs() < 1e-9);
    let k = |c: &[f64; 3], z: f64| c[0] + 2.0 * c[1] * z + 3.0 * c[2] * z * z;
    // A coarse sampled check passes it...
    assert!((0..=4).all(|z| k(&d0.front_cm, z as f64) >= 10.0));
    // ...the exact certificate does not,
    let (kmin, zmin) = min_stiffness_n_per_cm(&d0.front_cm, 4.0);
    assert!(kmin < 0.0 && (zmin - 1.3).abs() < 1e-9, "{kmin} at {zmin}");
    let cert = c.certify(&d0, [0.01; 4], [1e5; 4]);
    assert!(!cert.feasible);
    // ...and the projection moves it to a law whose stiffness is ≥ k_min everywhere.
    let (x, d) = solved(project(&s, &c, &x0));
    assert!(d > 1e-4);
    let d1 = s.decode(&x);
    let dense = (0..=40_000)
        .map(|i| k(&d1.front_cm, 4.0 * i as f64 / 40_000.0))
        .fold(f64::INFINITY, f64::min);
    assert!(dense >= 10.0 - 1e-3, "min k {dense}");
    let (exact, _) = min_stiffness_n_per_cm(&d1.front_cm, 4.0);
    assert!(
        (exact - dense).abs() < 1e-3,
        "certificate {exact} vs sampled {dense}"
    );
    assert!(c.certify(&d1, [0.01; 4], [1e5; 4]).feasible);
}

#[test]
fn an_infeasible_specification_is_a_status_not_a_panic() {
    // δ_max = 0.3 cm would need c1 ≥ 30 820 N/cm for the rear wheel; the bounds stop at 9000.
    let s = design("family = \"linear\"\nc1_n_per_cm = [1000, 9000]");
    let c = constraints("min_stiffness_n_per_cm = 500\nmax_static_deflection_cm = 0.3");
    let (status, culprits) = check_feasible(&s, &c).unwrap_err();
    assert!(status.contains("Infeasible"), "{status}");
    assert_eq!(culprits.len(), 1, "{culprits:?}");
    assert!(culprits[0].contains("max_static_deflection_cm"));
    assert!(matches!(project(&s, &c, &[0.5]), Projection::Failed { .. }));
}

const STUDY: &str = r#"
schema_version = 1
name = "opt-test"
kind = "optimise"
[problem]
tire = "pneumatic"
speeds_kmh = [4, 7, 10, 13]
[problem.design]
family = "quadratic"
c1_n_per_cm = [2000, 9000]
c2_n_per_cm2 = [-1500, 1500]
[problem.constraints]
max_static_deflection_cm = 1.6
min_stiffness_n_per_cm = 1000
[[runs]]
name = "cma"
optimiser = "cmaes"
seed = 3
budget = 24
"#;

fn study(text: &str) -> OptimiseStudy {
    let raw: RawOptimiseStudy = toml::from_str(text).unwrap();
    OptimiseStudy::validate(raw, Path::new(".")).unwrap()
}

fn header(s: &OptimiseStudy) -> JournalHeader {
    s.journal_header(&s.runs[0])
}

fn objectives(o: &tirelab::optimise::RunOutcome) -> Vec<Option<f64>> {
    o.entries.iter().map(|e| e.objective).collect()
}

#[test]
fn every_optimiser_respects_the_budget_and_never_simulates_an_infeasible_design() {
    // The multi-objective methods need named objectives (tests/pareto.rs).
    let single = tirelab::optimise::OPTIMISERS
        .into_iter()
        .filter(|o| !tirelab::optimise::MULTI_OBJECTIVE.contains(o));
    for opt in single {
        let s = study(&STUDY.replace("cmaes", opt));
        let r = &s.runs[0];
        let o = optimise(&r.problem, opt, 1, 20, 2, None, false, None).unwrap();
        assert_eq!(o.evaluations, 20, "{opt}");
        assert!(
            o.best_objective.unwrap() < 3.0,
            "{opt}: {:?}",
            o.best_objective
        );
        for e in &o.entries {
            let d = r.problem.space.decode(&e.projected);
            assert!(
                r.problem
                    .constraints
                    .certify(&d, [0.01; 4], [1e5; 4])
                    .feasible,
                "{opt}: {d:?}"
            );
        }
    }
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one_and_threads_do_not_matter() {
    let s = study(STUDY);
    let r = &s.runs[0];
    let d = tempfile::tempdir().unwrap();
    let full_path = d.path().join("full.jsonl");
    let full = optimise(
        &r.problem,
        &r.optimiser,
        r.seed,
        r.budget,
        2,
        Some((full_path.clone(), header(&s))),
        false,
        None,
    )
    .unwrap();
    // "Kill" a run after 9 entries, mid-way through writing the 10th line.
    let text = std::fs::read_to_string(&full_path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let cut = lines[..10].join("\n") + "\n" + &lines[10][..lines[10].len() / 2];
    let part = d.path().join("part.jsonl");
    std::fs::write(&part, cut).unwrap();
    let resumed = optimise(
        &r.problem,
        &r.optimiser,
        r.seed,
        r.budget,
        2,
        Some((part.clone(), header(&s))),
        true,
        None,
    )
    .unwrap();
    assert_eq!(resumed.replayed, 9);
    assert_eq!(objectives(&resumed), objectives(&full));
    assert_eq!(resumed.best_index, full.best_index);
    // The resumed journal is complete and resumable again (no new evaluations needed).
    let again = optimise(
        &r.problem,
        &r.optimiser,
        r.seed,
        r.budget,
        2,
        Some((part, header(&s))),
        true,
        None,
    )
    .unwrap();
    assert_eq!(again.replayed, r.budget);
    // One thread gives the same numbers.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let single = pool.install(|| {
        optimise(
            &r.problem,
            &r.optimiser,
            r.seed,
            r.budget,
            2,
            None,
            false,
            None,
        )
        .unwrap()
    });
    assert_eq!(objectives(&single), objectives(&full));
}

/// The surrogate proposes beyond the unit box (its candidates span [−m, 1 + m]ⁿ, m =
/// `BEYOND_BOX`) and every simulated design is the projection, inside the box; its result does
/// not depend on the thread count (the batch's simulations run in parallel, the model does
/// not); and it lands on the optimum (a vertex of two active constraints here) that CMA-ES finds.
#[test]
fn the_surrogate_proposes_beyond_the_box_and_threads_do_not_matter() {
    let s = study(&STUDY.replace("cmaes", "surrogate"));
    let r = &s.runs[0];
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| optimise(&r.problem, "surrogate", 3, 24, 2, None, false, None).unwrap())
    };
    let (one, two) = (run(1), run(2));
    let proposed = |o: &tirelab::optimise::RunOutcome| -> Vec<Vec<u64>> {
        o.entries
            .iter()
            .map(|e| e.proposed.iter().map(|v| v.to_bits()).collect())
            .collect()
    };
    assert_eq!(proposed(&one), proposed(&two));
    assert_eq!(objectives(&one), objectives(&two));
    let m = tirelab::optimise::surrogate::BEYOND_BOX;
    let mut beyond = 0;
    for e in &one.entries {
        assert!(
            e.proposed.iter().all(|v| (-m..=1.0 + m).contains(v)),
            "{e:?}"
        );
        assert!(e.projected.iter().all(|v| (0.0..=1.0).contains(v)), "{e:?}");
        beyond += e.proposed.iter().any(|v| !(0.0..=1.0).contains(v)) as usize;
    }
    assert!(beyond > 0, "no proposal beyond the box");
    let cma = optimise(&r.problem, "cmaes", 3, 24, 2, None, false, None).unwrap();
    let (b, c) = (one.best_objective.unwrap(), cma.best_objective.unwrap());
    assert!(b <= c * (1.0 + 1e-4), "surrogate {b} against CMA-ES {c}");
}

#[test]
fn a_journal_that_diverges_is_cut_where_it_does_and_the_run_goes_on_from_there() {
    let s = study(STUDY);
    let r = &s.runs[0];
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("j.jsonl");
    let go = |resume: bool| {
        optimise(
            &r.problem,
            &r.optimiser,
            r.seed,
            r.budget,
            2,
            Some((p.clone(), header(&s))),
            resume,
            None,
        )
        .unwrap()
    };
    let full = go(false);
    // Entry 5 is not what this run proposes: the replay stops there, the journal is cut after
    // entry 4 and the run appends its own entries from 5 on.
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // (A line as a run writes it, checksum included: an edited line is refused instead.)
    let mut e: serde_json::Value = serde_json::from_str(&lines[6]).unwrap();
    e["proposed"][0] = serde_json::json!(0.123456);
    e.as_object_mut().unwrap().remove("checksum");
    lines[6] = tirelab::checksum::seal(&e.to_string());
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    let resumed = go(true);
    assert_eq!(resumed.replayed, 5);
    assert_eq!(objectives(&resumed), objectives(&full));
    let text = std::fs::read_to_string(&p).unwrap();
    assert_eq!(text.lines().count(), r.budget + 1);
    for (i, l) in text.lines().skip(1).enumerate() {
        let e: serde_json::Value = serde_json::from_str(l).unwrap();
        assert_eq!(e["index"], i);
    }
    assert_eq!(go(true).replayed, r.budget);
}

#[test]
fn a_journal_of_another_study_is_refused() {
    let s = study(STUDY);
    let r = &s.runs[0];
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("j.jsonl");
    optimise(
        &r.problem,
        &r.optimiser,
        r.seed,
        6,
        2,
        Some((p.clone(), header(&s))),
        false,
        None,
    )
    .unwrap();
    let mut other = header(&s);
    other.study = "another".into();
    let e = optimise(
        &r.problem,
        &r.optimiser,
        r.seed,
        6,
        2,
        Some((p, other)),
        true,
        None,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("belongs to another study"), "{msg}");
    assert_eq!(e.exit_code(), 2);
}

fn check(text: &str) -> Output {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("o.toml");
    std::fs::write(&f, text).unwrap();
    common::bin()
        .args(["study", "--check", f.to_str().unwrap()])
        .output()
        .unwrap()
}

#[test]
fn bad_optimisation_studies() {
    assert!(check(STUDY).status.success());
    check_fails(
        &STUDY.replace("[2000, 9000]", "[9000, 2000]"),
        &["design.c1_n_per_cm", "lower bound > upper bound"],
    );
    check_fails(
        &STUDY.replace(
            "c1_n_per_cm = [2000, 9000]\nc2_n_per_cm2 = [-1500, 1500]",
            "c1_n_per_cm = 6000\nc2_n_per_cm2 = 0",
        ),
        &["empty design space"],
    );
    check_fails(
        &STUDY.replace("optimiser = \"cmaes\"", "optimiser = \"simplex\""),
        &["runs[0].optimiser = simplex", "unknown optimiser"],
    );
    check_fails(
        &STUDY.replace("budget = 24", "budget = 0"),
        &["runs[0].budget = 0"],
    );
    check_fails(
        &STUDY.replace("[-1500, 1500]", "[-1500, nan]"),
        &["c2_n_per_cm2", "finite"],
    );
    check_fails(
        &STUDY.replace(
            "max_static_deflection_cm = 1.6",
            "max_static_deflection_cm = 0.3",
        ),
        &["Clarabel status", "max_static_deflection_cm = 0.3"],
    );
    check_fails(
        &STUDY.replace(
            "min_stiffness_n_per_cm = 1000",
            "min_stiffness_n_per_cm = -1",
        ),
        &["min_stiffness_n_per_cm = -1"],
    );
    check_fails(
        &STUDY
            .replace(
                "[[runs]]\nname = \"cma\"\noptimiser = \"cmaes\"\nseed = 3\nbudget = 24\n",
                "runs = []\n",
            )
            .replace("[problem]", "runs = []\n[problem]")
            .replacen("runs = []\n", "", 0),
        &["runs"],
    );
}

#[test]
fn an_optimisation_study_end_to_end_with_resume() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("o.toml");
    std::fs::write(&f, STUDY).unwrap();
    let out = d.path().join("out");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "study",
            f.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        let o = common::bin().args(&args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap())
                .unwrap();
        v
    };
    let a = run(&[]);
    let rec = &a["recommended"][0];
    for k in ["name", "tire_file", "mean_gamma_rms_ms2", "evaluations"] {
        assert!(!rec[k].is_null(), "{k}");
    }
    assert_eq!(rec["evaluations"], 24);
    assert_eq!(rec["certificate"]["feasible"], true);
    assert!(
        rec["mean_gamma_rms_ms2"].as_f64().unwrap()
            < a["reference"]["mean_gamma_rms_ms2"].as_f64().unwrap()
    );
    // The exported law is a tire file `--tire` accepts, and it reproduces the reported mean
    // over the study's speeds.
    let tire = out.join(rec["tire_file"].as_str().unwrap());
    let o = common::bin()
        .args([
            "sweep",
            "--tire",
            tire.to_str().unwrap(),
            "--speeds",
            "4,7,10,13",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = s["mean_gamma_rms_ms2"].as_f64().unwrap();
    // 1e-8: the file's N/cm coefficients round-trip the N/m laws to ~1e-16, which the adaptive
    // step control can amplify to ~1e-9 on γRMS (seen: 1.5e-9 for a design on its limits).
    assert!(
        (m / rec["mean_gamma_rms_ms2"].as_f64().unwrap() - 1.0).abs() < 1e-8,
        "{m}"
    );
    // Resuming a finished run replays every evaluation and changes nothing.
    let b = run(&["--resume"]);
    assert_eq!(b["runs"][0]["replayed"], 24);
    assert_eq!(
        a["recommended"][0]["objective"],
        b["recommended"][0]["objective"]
    );
    assert_eq!(a["runs"][0]["best_so_far"], b["runs"][0]["best_so_far"]);
    for f in [
        "report.md",
        "convergence.svg",
        "gamma_vs_speed.svg",
        "laws.svg",
        "journals/cma.jsonl",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn the_selectable_objectives() {
    let base = study(STUDY);
    let x = vec![0.5, 0.5];
    let p = &base.runs[0].problem;
    let mean = p.evaluate(&x);
    let g = mean.gamma_rms_ms2.clone();
    assert_eq!(g.len(), 4);
    assert!((mean.objective.unwrap() - g.iter().sum::<f64>() / 4.0).abs() < 1e-12);
    let with = |extra: &str| {
        study(&STUDY.replace(
            "speeds_kmh = [4, 7, 10, 13]",
            &format!("speeds_kmh = [4, 7, 10, 13]\n{extra}"),
        ))
    };
    let max = with("objective = \"max\"");
    let m = max.runs[0].problem.evaluate(&x).objective.unwrap();
    assert_eq!(m, g.iter().cloned().fold(f64::MIN, f64::max));
    // One-hot weights pick one speed.
    let w = with("objective = \"weighted\"\nweights = [0, 0, 1, 0]");
    assert_eq!(w.runs[0].problem.evaluate(&x).objective.unwrap(), g[2]);
    let en = with("objective = \"en13059\"");
    let e = en.runs[0].problem.evaluate(&x).objective.unwrap();
    let d = base.runs[0].problem.space.decode(&x);
    let truck = base.runs[0].problem.truck(&d);
    let eq = truck.equilibrium().unwrap();
    let want = truck
        .en13059(
            &eq,
            &tirelab::sim::SimParams {
                contact_stats: false,
                ..Default::default()
            },
        )
        .unwrap()
        .aw_ms2;
    assert!((e - want).abs() < 1e-12);
    let raw: RawOptimiseStudy = toml::from_str(&STUDY.replace(
        "speeds_kmh = [4, 7, 10, 13]",
        "speeds_kmh = [4, 7, 10, 13]\nobjective = \"weighted\"\nweights = [1, 2]",
    ))
    .unwrap();
    let e = OptimiseStudy::validate(raw, Path::new(".")).unwrap_err();
    assert!(e.to_string().contains("one weight per speed"), "{e}");
}

#[test]
fn the_split_ratio_is_one_variable_and_projection_keeps_it() {
    let s = design("family = \"linear\"\nsplit = \"ratio\"\nc1_n_per_cm = [2000, 10000]\nsplit_ratio = [0.5, 1.5]");
    assert_eq!(s.dim(), 2);
    let c = constraints("min_stiffness_n_per_cm = 3000");
    // Front c1 = 4000 is feasible; rear = 0.5 × ... the ratio 0.6 gives a rear c1 of 2400 < k_min:
    // the projection raises the front law (ratio held) until 0.6 c1 ≥ 3000, i.e. c1 ≥ 5000.
    let x0 = [(4000.0 - 2000.0) / 8000.0, (0.6 - 0.5) / 1.0];
    let (x, _) = solved(project(&s, &c, &x0));
    let d = s.decode(&x);
    assert!((x[1] - x0[1]).abs() < 1e-9, "ratio kept");
    assert!((d.front_cm[0] - 5000.0).abs() < 1e-3, "{d:?}");
    assert!((d.rear_cm[0] - 3000.0).abs() < 1e-3, "{d:?}");
}

/// The certificate's monotonicity check (docs/model.md: softening means k' ≤ 0 on the whole
/// range) allows only round-off, 1e-9 of c1: a law hardening by 1 N/cm² is not softening, and
/// the mirror image is not hardening.
#[test]
fn the_monotonicity_certificate_allows_round_off_only() {
    let s = design(
        "family = \"cubic\"\nc1_n_per_cm = [1000, 9000]\nc2_n_per_cm2 = [-3000, 3000]\nc3_n_per_cm3 = [-1000, 1000]",
    );
    let x = |c2: f64| [(6000.0 - 1000.0) / 8000.0, (c2 + 3000.0) / 6000.0, 0.5];
    for (rule, good, bad) in [("softening", -1.0, 1.0), ("hardening", 1.0, -1.0)] {
        let c = constraints(&format!(
            "min_stiffness_n_per_cm = 10\nstiffness_range_cm = 4\nmonotonicity = \"{rule}\""
        ));
        let certify = |c2| c.certify(&s.decode(&x(c2)), [0.01; 4], [1e5; 4]).feasible;
        assert!(certify(good), "{rule}: c2 = {good} must be certified");
        assert!(!certify(bad), "{rule}: c2 = {bad} must not be certified");
    }
}

/// Clarabel's monotonicity rows (docs/model.md: k'(z) = 2 c2 + 6 c3 z, held at z = 0 and at the
/// range's end) project onto the exact half-plane. With c1 ∈ [1000, 9000], c2 ∈ [−3000, 3000],
/// c3 ∈ [−1000, 1000] and a 4 cm range, k'(4) ≤ 0 is x₁ + 4 x₂ ≤ 2.5 in the normalised box, so
/// the projection of a point beyond it is the orthogonal one, and a point inside does not move.
#[test]
fn the_monotonicity_rows_project_onto_the_exact_half_plane() {
    let s = design(
        "family = \"cubic\"\nc1_n_per_cm = [1000, 9000]\nc2_n_per_cm2 = [-3000, 3000]\nc3_n_per_cm3 = [-1000, 1000]",
    );
    let x = |c2: f64, c3: f64| {
        [
            (6000.0 - 1000.0) / 8000.0,
            (c2 + 3000.0) / 6000.0,
            (c3 + 1000.0) / 2000.0,
        ]
    };
    // (rule, a law inside, a law beyond, the side of x₁ + 4 x₂ = 2.5 that is feasible)
    for (rule, inside, beyond, sign) in [
        ("softening", (-600.0, 40.0), (-600.0, 100.0), -1.0),
        ("hardening", (600.0, -40.0), (600.0, -100.0), 1.0),
    ] {
        let c = constraints(&format!(
            "min_stiffness_n_per_cm = 10\nstiffness_range_cm = 4\nmonotonicity = \"{rule}\""
        ));
        let x0 = x(inside.0, inside.1);
        let (p, d) = solved(project(&s, &c, &x0));
        assert!(d < 1e-6, "{rule}: a law inside moved by {d}: {p:?}");
        let x0 = x(beyond.0, beyond.1);
        let excess = x0[1] + 4.0 * x0[2] - 2.5;
        assert!(
            excess * sign < 0.0,
            "{rule}: the test point is beyond the half-plane"
        );
        let want = [x0[0], x0[1] - excess / 17.0, x0[2] - 4.0 * excess / 17.0];
        let (p, d) = solved(project(&s, &c, &x0));
        for i in 0..3 {
            assert!((p[i] - want[i]).abs() < 1e-6, "{rule}: {p:?} vs {want:?}");
        }
        assert!(
            (d - excess.abs() / 17f64.sqrt()).abs() < 1e-6,
            "{rule}: distance {d}"
        );
        assert!(
            c.certify(&s.decode(&p), [0.01; 4], [1e5; 4]).feasible,
            "{rule}"
        );
    }
}
