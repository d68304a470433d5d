//! Multi-objective optimisation: NSGA-II and ParEGO on the driver reach the
//! known front of ZDT1; every Pareto design a study exports re-simulates, from its tire file
//! alone, to its reported objectives and satisfies every constraint at its own equilibria; a
//! resumed NSGA-II study gives the same results as an uninterrupted one; bad objective keys are
//! one-line errors naming the key.

mod common;
use common::{check_fails, tirelab};

use std::path::Path;
use std::process::Output;

use tirelab::constraints::envelope::{certified_range_cm, FEASIBILITY_TOLERANCE};
use tirelab::constraints::min_stiffness_n_per_cm;
use tirelab::criteria::GammaRmsSettings;
use tirelab::error::Error;
use tirelab::objective::{Evaluation, Sense};
use tirelab::optimise::{optimise_with, Objective, RunOutcome};
use tirelab::pareto;
use tirelab::study::optimise::{OptimiseStudy, RawOptimiseStudy};
use tirelab::tire::TireSet;
use tirelab::truck::Truck;
use tirelab::vehicle::Payload;

/// ZDT1 (Zitzler, Deb & Thiele 2000) in `n` variables: f1 = x1, g = 1 + 9 Σ x_i / (n − 1),
/// f2 = g (1 − √(f1 / g)); its front is f2 = 1 − √f1 on [0, 1] (g = 1).
struct Zdt1 {
    n: usize,
}

impl Objective for Zdt1 {
    fn dim(&self) -> usize {
        self.n
    }
    fn project(&self, x: &[f64]) -> Result<(Vec<f64>, f64), Error> {
        let c: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        let d = x.iter().zip(&c).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        Ok((c, d.sqrt()))
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let f1 = x[0];
        let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (self.n - 1) as f64;
        let f2 = g * (1.0 - (f1 / g).sqrt());
        Evaluation {
            objective: Some(f1 + f2),
            objectives: vec![f1, f2],
            ..Default::default()
        }
    }
    fn senses(&self) -> Vec<Sense> {
        vec![Sense::Min; 2]
    }
}

/// ZDT1's true hypervolume under (1.1, 1.1): ∫₀¹ (1.1 − (1 − √x)) dx + 0.1 · 1.1.
const ZDT1_HV: f64 = 0.1 + 2.0 / 3.0 + 0.11;

fn front_hv(o: &RunOutcome) -> f64 {
    let pts: Vec<Vec<f64>> = o
        .entries
        .iter()
        .filter(|e| e.feasible())
        .filter_map(|e| e.objectives.clone())
        .collect();
    pareto::hypervolume(&pts, &[1.1, 1.1])
}

#[test]
fn the_true_zdt1_front_has_the_closed_form_hypervolume() {
    // The hypervolume routine on a dense sample of the true front: below the closed form by
    // the staircase's gaps only (O(1/n)).
    let n = 20_000;
    let pts: Vec<Vec<f64>> = (0..=n)
        .map(|i| {
            let x = i as f64 / n as f64;
            vec![x, 1.0 - x.sqrt()]
        })
        .collect();
    let hv = pareto::hypervolume(&pts, &[1.1, 1.1]);
    assert!(hv < ZDT1_HV && hv > ZDT1_HV - 1e-3, "{hv} vs {ZDT1_HV}");
}

#[test]
fn nsga2_and_parego_reach_the_zdt1_front() {
    // NSGA-II: 4 variables, population 40, 50 generations.
    let p = Zdt1 { n: 4 };
    let o = optimise_with(&p, "nsga2", Some(40), 1, 2000, 2, None, false, None).unwrap();
    assert_eq!(o.evaluations, 2000);
    let hv = front_hv(&o);
    eprintln!("NSGA-II ZDT1 hypervolume {hv:.5} of {ZDT1_HV:.5}");
    assert!(hv > 0.97 * ZDT1_HV, "NSGA-II hypervolume {hv} vs {ZDT1_HV}");
    // Seeded: the same seed gives the same evaluations.
    let again = optimise_with(&p, "nsga2", Some(40), 1, 2000, 2, None, false, None).unwrap();
    assert_eq!(front_hv(&again), hv);
    // ParEGO, 3 variables, 60 evaluations (the GP's budget).
    let p = Zdt1 { n: 3 };
    let o = optimise_with(&p, "parego", None, 1, 60, 2, None, false, None).unwrap();
    assert_eq!(o.evaluations, 60);
    let hv = front_hv(&o);
    eprintln!("ParEGO ZDT1 hypervolume {hv:.5} of {ZDT1_HV:.5}");
    assert!(hv > 0.90 * ZDT1_HV, "ParEGO hypervolume {hv} vs {ZDT1_HV}");
    // A single-objective problem is refused by both.
    struct One;
    impl Objective for One {
        fn dim(&self) -> usize {
            2
        }
        fn project(&self, x: &[f64]) -> Result<(Vec<f64>, f64), Error> {
            Ok((x.to_vec(), 0.0))
        }
        fn evaluate(&self, x: &[f64]) -> Evaluation {
            Evaluation {
                objective: Some(x[0]),
                ..Default::default()
            }
        }
    }
    for m in ["nsga2", "parego"] {
        let e = optimise_with(&One, m, None, 1, 10, 2, None, false, None).unwrap_err();
        assert!(e.to_string().contains("at least two objectives"), "{e}");
    }
}

/// `studies/pareto.toml` with small budgets (CI time).
fn small_pareto(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string("studies/pareto.toml").unwrap();
    let mut v: toml::Value = toml::from_str(&text).unwrap();
    for r in v["runs"].as_array_mut().unwrap() {
        let nsga = r["optimiser"].as_str() == Some("nsga2");
        r["budget"] = toml::Value::Integer(if nsga { 96 } else { 40 });
        // A front per method: the fronts per group ride along every check below.
        let method = r["optimiser"].clone();
        r.as_table_mut().unwrap().insert("group".into(), method);
        if nsga {
            r["population"] = toml::Value::Integer(16);
        }
    }
    let f = dir.join("pareto.toml");
    std::fs::write(&f, toml::to_string(&v).unwrap()).unwrap();
    f
}

/// Run a study (`threads`: RAYON_NUM_THREADS, else the machine's).
fn run_study(f: &Path, out: &Path, extra: &[&str], threads: Option<&str>) -> serde_json::Value {
    let mut args = vec![
        "study",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let mut cmd = common::bin();
    cmd.args(&args);
    if let Some(t) = threads {
        cmd.env("RAYON_NUM_THREADS", t);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let o = tirelab(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Largest of the two wheels of each axle.
fn axles(v: [f64; 4]) -> [f64; 2] {
    [v[0].max(v[1]), v[2].max(v[3])]
}

/// Every Pareto design of a finished study, re-simulated from its tire file alone: its
/// objectives (CLI `sweep` and `stability`) within 0.5 %, and every constraint of the study at
/// its own equilibria and sweeps. Returns the number of designs checked.
fn recheck(study_file: &Path, out: &Path, res: &serde_json::Value) -> usize {
    let text = std::fs::read_to_string(study_file).unwrap();
    let raw: RawOptimiseStudy = toml::from_str(&text).unwrap();
    let study = OptimiseStudy::validate(raw, Path::new("studies")).unwrap();
    let p = &study.runs[0].problem;
    let c = &p.constraints;
    let front = res["pareto"].as_array().unwrap();
    let tol = 1e-4;
    let speeds = p
        .speeds_kmh
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(",");
    for d in front {
        let name = d["name"].as_str().unwrap();
        let file = out.join(d["tire_file"].as_str().unwrap());
        let f = file.to_str().unwrap();
        let obj = &d["objectives"];
        let close = |got: f64, key: &str| {
            let want = obj[key].as_f64().unwrap();
            assert!(
                (got / want - 1.0).abs() < 0.005,
                "{name} {key}: re-simulated {got}, reported {want}"
            );
        };
        let unladen = json_of(&[
            "sweep", "--tire", f, "--speeds", &speeds, "--format", "json",
        ]);
        close(unladen["mean_gamma_rms_ms2"].as_f64().unwrap(), "unladen");
        let laden = json_of(&[
            "sweep",
            "--tire",
            f,
            "--speeds",
            &speeds,
            "--payload-kg",
            "2000",
            "--format",
            "json",
        ]);
        close(laden["mean_gamma_rms_ms2"].as_f64().unwrap(), "laden");
        let st = json_of(&[
            "stability",
            "--tire",
            f,
            "--payload-kg",
            "2000",
            "--lift-m",
            "3.0",
            "--format",
            "json",
        ]);
        let raised = st["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == "laden-raised")
            .unwrap();
        close(raised["lateral_tip_deg"].as_f64().unwrap(), "lateral_tip");
        // Every constraint at the design's own equilibria, from the file alone.
        let set = TireSet::from_file(&file).unwrap();
        let laws = [
            set.front.law.cm_coefficients(),
            set.rear.law.cm_coefficients(),
        ];
        let range = [
            set.front.certified_range_cm.unwrap(),
            set.rear.certified_range_cm.unwrap(),
        ];
        let pb = [
            set.front.lower_shape.eval(1.0),
            set.rear.lower_shape.eval(1.0),
        ];
        let truck = |kg: f64| {
            let v = p
                .vehicle
                .clone()
                .with_payload((kg > 0.0).then(|| Payload::travel(kg)));
            Truck::new(v, set.clone()).unwrap()
        };
        let kmin = c.min_stiffness_n_per_cm;
        for a in 0..2 {
            assert!(min_stiffness_n_per_cm(&laws[a], range[a]).0 >= kmin * (1.0 - 1e-6));
            assert!((certified_range_cm(&laws[a], kmin) - range[a]).abs() < 1e-6);
            assert!(range[a] >= c.stiffness_range_cm - 1e-9, "{name}");
        }
        let eq0 = truck(0.0).equilibrium().unwrap();
        for dz in axles(eq0.deflections_m) {
            let m = c.max_static_deflection_cm.unwrap();
            assert!(dz * 100.0 <= m * (1.0 + tol), "{name}: unladen {dz}");
        }
        let eq = truck(Payload::RATED_KG).equilibrium().unwrap();
        for dz in axles(eq.deflections_m) {
            let m = c.laden_max_static_deflection_cm.unwrap();
            assert!(dz * 100.0 <= m * (1.0 + tol), "{name}: laden {dz}");
        }
        let cap = c.capacity.as_ref().unwrap();
        let w = axles(eq.wheel_loads_n);
        for a in 0..2 {
            let law = if a == 0 { set.front.law } else { set.rear.law };
            let z = law
                .deflection_at_load_m(cap.factor * w[a] / pb[a], 0.2)
                .expect("carries the capacity load")
                * 100.0;
            assert!(z <= cap.deflection_cm * (1.0 + tol), "{name}: capacity {z}");
            assert!(min_stiffness_n_per_cm(&laws[a], z).0 > 0.0, "{name}");
        }
        let margin = c.working_range_margin_cm.unwrap_or(0.0);
        for lc in &p.load_cases {
            let s = truck(lc.payload_kg)
                .sweep(&p.speeds_kmh, &p.sim, &GammaRmsSettings::default())
                .unwrap();
            let limit = if lc.payload_kg > 0.0 {
                c.laden_max_air_time_s
            } else {
                c.max_air_time_s
            }
            .unwrap();
            for r in &s.runs {
                let reach = axles(r.max_deflection_m).map(|d| d * 100.0);
                for a in 0..2 {
                    assert!(reach[a] + margin <= range[a] * (1.0 + tol), "{name}");
                }
                let air = r.air_time_s.expect("contact statistics on");
                assert!(air.iter().all(|&t| t <= limit + 1e-9), "{name}: {air:?}");
            }
        }
        let [lat, fwd] = c.tip_floor_deg.unwrap();
        assert!(raised["lateral_tip_deg"].as_f64().unwrap() >= lat * (1.0 - 1e-6));
        assert!(raised["forward_tip_deg"].as_f64().unwrap() >= fwd * (1.0 - 1e-6));
        // The study's own record agrees: every constraint satisfied (within the projection's
        // solver tolerance, as the driver judges feasibility).
        for k in d["constraints"].as_array().unwrap() {
            let m = k["margin"].as_f64().unwrap();
            assert!(m >= -FEASIBILITY_TOLERANCE, "{name}: {k}");
        }
    }
    front.len()
}

/// `results.json` without what depends on the clock or on the resume itself.
fn comparable(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().unwrap().remove("timing");
    for r in v["runs"].as_array_mut().unwrap() {
        let r = r.as_object_mut().unwrap();
        r.remove("wall_time_s");
        r.remove("replayed");
    }
    v
}

#[test]
fn a_pareto_study_exports_a_front_that_re_simulates_and_resumes_identically() {
    let d = tempfile::tempdir().unwrap();
    let f = small_pareto(d.path());
    let out = d.path().join("full");
    let a = run_study(&f, &out, &[], None);
    // The front: named designs with tire files and every objective; the hypervolume with its
    // reference point, per evaluation of each run, never decreasing; one knee.
    let front = a["pareto"].as_array().unwrap();
    assert!(front.len() >= 3, "{}", front.len());
    for p in front {
        for k in ["name", "tire_file", "objectives"] {
            assert!(!p[k].is_null(), "{k}");
        }
        assert_eq!(p["objectives"].as_object().unwrap().len(), 3);
        assert!(out.join(p["tire_file"].as_str().unwrap()).exists());
    }
    assert_eq!(front.iter().filter(|p| p["knee"] == true).count(), 1);
    assert!(a["knee"]["rule"].as_str().unwrap().contains("normalised"));
    let hv = &a["hypervolume"];
    assert!(hv["value"].as_f64().unwrap() > 0.0);
    assert_eq!(hv["reference_point"].as_object().unwrap().len(), 3);
    for r in hv["runs"].as_array().unwrap() {
        let per: Vec<f64> = r["per_evaluation"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(per.windows(2).all(|w| w[1] >= w[0]), "{per:?}");
        assert!(hv["value"].as_f64().unwrap() >= per[per.len() - 1] - 1e-12);
    }
    // No design of the front dominates another (as minimised).
    let senses = [1.0, 1.0, -1.0];
    let keys = ["unladen", "laden", "lateral_tip"];
    let pts: Vec<Vec<f64>> = front
        .iter()
        .map(|p| {
            keys.iter()
                .zip(senses)
                .map(|(k, s)| s * p["objectives"][k].as_f64().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(pareto::non_dominated(&pts).len(), pts.len());
    // The fronts per group (one per method here): each is non-dominated within itself, holds
    // every study-front design of its runs (flagged as such) and no other, has at most the
    // study's hypervolume, and the cross-domination counts are those of its points.
    let groups = a["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 2);
    let point = |p: &serde_json::Value| -> Vec<f64> {
        keys.iter()
            .zip(senses)
            .map(|(k, s)| s * p["objectives"][k].as_f64().unwrap())
            .collect()
    };
    let gpts: Vec<Vec<Vec<f64>>> = groups
        .iter()
        .map(|g| g["pareto"].as_array().unwrap().iter().map(point).collect())
        .collect();
    for (g, ps) in groups.iter().zip(&gpts) {
        let name = g["name"].as_str().unwrap();
        assert_eq!(g["runs"], serde_json::json!([name]));
        assert_eq!(pareto::non_dominated(ps).len(), ps.len(), "{name}");
        let members = g["pareto"].as_array().unwrap();
        for d in members {
            assert!(out.join(d["tire_file"].as_str().unwrap()).exists());
            let on = front.iter().any(|p| p["name"] == d["name"]);
            assert_eq!(d["in_study_front"], on, "{}", d["name"]);
        }
        for p in front.iter().filter(|p| p["run"] == name) {
            assert!(
                members.iter().any(|d| d["name"] == p["name"]),
                "{}",
                p["name"]
            );
        }
        assert!(g["hypervolume"].as_f64().unwrap() <= hv["value"].as_f64().unwrap() + 1e-12);
        let run_hv = hv["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["run"] == name)
            .unwrap()["final_value"]
            .as_f64()
            .unwrap();
        assert!((g["hypervolume"].as_f64().unwrap() - run_hv).abs() < 1e-12);
    }
    for (i, g) in groups.iter().enumerate() {
        let d = &g["dominates"][0];
        let j = 1 - i;
        assert_eq!(d["group"], groups[j]["name"]);
        let count = gpts[j]
            .iter()
            .filter(|q| gpts[i].iter().any(|p| pareto::dominates(p, q)))
            .count();
        assert_eq!(d["count"], count);
        assert_eq!(d["of"], gpts[j].len());
    }
    for fig in ["pareto.svg", "hypervolume.svg", "groups.svg", "report.md"] {
        assert!(out.join(fig).exists(), "{fig}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Pareto front") && md.contains("knee"));
    assert!(md.contains("## Fronts per group") && md.contains("### Front of group parego"));
    assert_eq!(recheck(&f, &out, &a), front.len());

    // Resume: the NSGA-II journal cut in the middle of a generation (a killed run) and no
    // ParEGO journal; the resumed study, on one thread, gives the same results.
    let out2 = d.path().join("resumed");
    std::fs::create_dir_all(out2.join("journals")).unwrap();
    let j = std::fs::read_to_string(out.join("journals/nsga2.jsonl")).unwrap();
    let keep: Vec<&str> = j.lines().take(1 + 37).collect();
    std::fs::write(out2.join("journals/nsga2.jsonl"), keep.join("\n") + "\n").unwrap();
    // A stale Pareto tire file of an earlier run in the folder goes.
    std::fs::create_dir_all(out2.join("tires/pareto")).unwrap();
    std::fs::write(out2.join("tires/pareto/stale-0001.toml"), "x").unwrap();
    let b = run_study(&f, &out2, &["--resume"], Some("1"));
    assert!(!out2.join("tires/pareto/stale-0001.toml").exists());
    assert_eq!(b["runs"][0]["replayed"], 37);
    assert_eq!(comparable(a.clone()), comparable(b));
    // The exported Pareto tire files are the same bytes.
    for p in front {
        let t = p["tire_file"].as_str().unwrap();
        assert_eq!(
            std::fs::read(out.join(t)).unwrap(),
            std::fs::read(out2.join(t)).unwrap(),
            "{t}"
        );
    }
}

fn check(text: &str) -> Output {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("p.toml");
    std::fs::write(&f, text).unwrap();
    tirelab(&["study", "--check", f.to_str().unwrap()])
}

#[test]
fn bad_objective_keys_are_one_line_errors_naming_the_key() {
    let base = std::fs::read_to_string("studies/pareto.toml").unwrap();
    assert!(check(&base).status.success());
    let lat = "name = \"lateral_tip\"\nmeasure = \"lateral_tip_deg\"\nsense = \"max\"";
    for (from, to, needles) in [
        (
            "measure = \"lateral_tip_deg\"",
            "measure = \"tip\"",
            &["problem.objectives[2].measure", "tip", "lateral_tip_deg"][..],
        ),
        (
            "sense = \"max\"",
            "sense = \"up\"",
            &["problem.objectives[2].sense", "up", "min or max"][..],
        ),
        (
            "load_case = \"laden\"",
            "load_case = \"heavy\"",
            &["problem.objectives[1].load_case", "heavy", "unladen, laden"][..],
        ),
        (
            "load_case = \"laden\"\n",
            "",
            &["problem.objectives[1].load_case", "missing"][..],
        ),
        (
            lat,
            "name = \"lateral_tip\"\nmeasure = \"lateral_tip_deg\"\nload_case = \"laden\"",
            &["problem.objectives[2].load_case", "laden-raised"][..],
        ),
        (
            "name = \"laden\"\nmeasure",
            "name = \"unladen\"\nmeasure",
            &["problem.objectives[1].name", "duplicate"][..],
        ),
        (
            lat,
            "name = \"lateral_tip\"\nmeasure = \"lateral_tip_deg\"\nreference = nan",
            &["problem.objectives[2].reference", "finite"][..],
        ),
        (
            lat,
            "name = \"lateral_tip\"\nmeasure = \"lateral_tip_deg\"\nweight = 2",
            &["weight"][..],
        ),
        (
            "population = 24",
            "population = 2",
            &["runs[0].population", "[4, 1000] designs"][..],
        ),
        (
            "optimiser = \"parego\"",
            "optimiser = \"parego\"\npopulation = 10",
            &["runs[1].population", "nsga2"][..],
        ),
    ] {
        assert!(base.contains(from), "{from}");
        check_fails(&base.replacen(from, to, 1), needles);
    }
    // One objective is not a front; a Pareto method without objectives is refused.
    let one = base
        .split("[[problem.objectives]]")
        .take(2)
        .collect::<Vec<_>>()
        .join("[[problem.objectives]]")
        + "\n[[runs]]\nname = \"x\"\noptimiser = \"nsga2\"\nseed = 1\nbudget = 10\n";
    check_fails(&one, &["problem.objectives", "2 to 5"]);
    let none = std::fs::read_to_string("studies/envelope.toml")
        .unwrap()
        .replacen("optimiser = \"surrogate\"", "optimiser = \"nsga2\"", 1);
    check_fails(
        &none,
        &["runs[0].optimiser", "nsga2", "[[problem.objectives]]"],
    );
    // Groups: every run names one or none does, a group is a name, and only a front has them.
    let grouped = base
        .replacen(
            "optimiser = \"nsga2\"",
            "optimiser = \"nsga2\"\ngroup = \"a\"",
            1,
        )
        .replacen(
            "optimiser = \"parego\"",
            "optimiser = \"parego\"\ngroup = \"b\"",
            1,
        );
    assert!(check(&grouped).status.success());
    check_fails(
        &base.replacen(
            "optimiser = \"nsga2\"",
            "optimiser = \"nsga2\"\ngroup = \"a\"",
            1,
        ),
        &["runs[1].group", "every run needs one"],
    );
    check_fails(
        &grouped.replacen("group = \"b\"", "group = \"b/c\"", 1),
        &["runs[1].group", "b/c"],
    );
    let single = std::fs::read_to_string("studies/envelope.toml")
        .unwrap()
        .replacen(
            "optimiser = \"surrogate\"",
            "optimiser = \"surrogate\"\ngroup = \"a\"",
            1,
        );
    check_fails(&single, &["runs[0].group", "[[problem.objectives]]"]);
}

#[test]
fn every_measure_is_the_trucks_own() {
    // All five measures on one problem, evaluated at one design, against the truck's own sweep,
    // EN 13059 run and stability table.
    let base = std::fs::read_to_string("studies/pareto.toml").unwrap();
    let head = base.split("[[problem.objectives]]").next().unwrap();
    let text = head.to_string()
        + r#"
[[problem.objectives]]
name = "mean_unladen"
measure = "mean_gamma_rms"
load_case = "unladen"

[[problem.objectives]]
name = "max_laden"
measure = "max_gamma_rms"
load_case = "laden"

[[problem.objectives]]
name = "aw_laden"
measure = "en13059_aw"
load_case = "laden"

[[problem.objectives]]
name = "lateral"
measure = "lateral_tip_deg"

[[problem.objectives]]
name = "forward"
measure = "forward_tip_deg"
sense = "min"

[[runs]]
name = "n"
optimiser = "nsga2"
seed = 1
budget = 10
"#;
    let raw: RawOptimiseStudy = toml::from_str(&text).unwrap();
    let study = OptimiseStudy::validate(raw, Path::new("studies")).unwrap();
    let p = &study.runs[0].problem;
    assert_eq!(
        p.senses(),
        [Sense::Min, Sense::Min, Sense::Min, Sense::Max, Sense::Min]
    );
    let (x, _) = p.project(&vec![0.5; p.dim()]).unwrap();
    let ev = Objective::evaluate(p, &x);
    assert!(ev.failed.is_none(), "{:?}", ev.failed);
    let truck = p.truck(&p.space.decode(&x));
    let laden = {
        let mut t = truck.clone();
        t.vehicle = t.vehicle.with_payload(Some(Payload::travel(2000.0)));
        t
    };
    let g = GammaRmsSettings::default();
    let s0 = truck.sweep(&p.speeds_kmh, &p.sim, &g).unwrap();
    let s1 = laden.sweep(&p.speeds_kmh, &p.sim, &g).unwrap();
    let aw = laden
        .en13059(&laden.equilibrium().unwrap(), &p.sim)
        .unwrap()
        .aw_ms2;
    let st = tirelab::statics::stability(&p.vehicle, &truck.tires, Payload::RATED_KG, 3.0).unwrap();
    let r = st.case("laden-raised").unwrap();
    let want = [
        s0.mean_gamma_rms_ms2,
        s1.max_gamma_rms_ms2,
        aw,
        r.lateral_tip_deg,
        r.forward_tip_deg.unwrap(),
    ];
    assert_eq!(ev.objectives.len(), 5);
    for (got, want) in ev.objectives.iter().zip(want) {
        assert!((got / want - 1.0).abs() < 1e-12, "{got} vs {want}");
    }
    // The reference truck's values, which build the default hypervolume reference point.
    let rv = p.objective_values(&study.reference).unwrap();
    assert!(
        (rv[3] - 12.19).abs() < 0.05,
        "pneumatic lateral tip (docs/model.md#stability): {}",
        rv[3]
    );
}

#[test]
fn a_population_larger_than_the_budget_is_refused() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/pareto.toml"))
        .unwrap();
    assert!(text.contains("budget = 480\npopulation = 24"));
    let text = text.replace(
        "budget = 480\npopulation = 24",
        "budget = 20\npopulation = 24",
    );
    check_fails(
        &text,
        &[
            "runs[0].population",
            "24",
            "larger than the run's budget (20)",
        ],
    );
}
