//! Study files: every shipped study validates; malformed files give the expected one-line error;
//! the chapter-5 study reproduces the reference means and the report's statements it can; runs
//! are deterministic across thread counts.

use std::path::{Path, PathBuf};
use std::process::Output;

#[path = "common/reference.rs"]
mod reference;

use tirelab::study::run::{run, RunOptions};
use tirelab::study::Study;

mod common;

fn tirelab(args: &[&str]) -> Output {
    common::bin().args(args).output().expect("runs")
}

fn studies_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("studies")
}

#[test]
fn every_shipped_study_validates() {
    let files = tirelab::study::list(&studies_dir()).unwrap();
    assert!(!files.is_empty());
    for (p, s) in files {
        let s = s.unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(!s.summary().is_empty());
    }
    let o = tirelab(&["study", "--list", studies_dir().to_str().unwrap()]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("chapter5.toml"));
}

const GOOD: &str = r#"
schema_version = 1
name = "t"
kind = "parametric"
[base]
tire = "pneumatic"
speeds_kmh = [5, 10]
[[variants]]
name = "a"
stiffness_n_per_cm = 6000
[[variants]]
name = "b"
law = { c1_n_per_cm = 6000, c2_n_per_cm2 = 100 }
"#;

/// `tirelab study --check` on `text` (written next to a tire file `tires/mine.toml`).
fn check(text: &str) -> Output {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir(d.path().join("tires")).unwrap();
    let tire = tirelab(&["tire", "show", "pneumatic"]).stdout;
    std::fs::write(d.path().join("tires/mine.toml"), tire).unwrap();
    let f = d.path().join("study.toml");
    std::fs::write(&f, text).unwrap();
    tirelab(&["study", "--check", f.to_str().unwrap()])
}

fn fails(text: &str, needles: &[&str]) {
    let o = check(text);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("study.toml"), "{e}");
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in {e}");
    }
}

#[test]
fn a_good_study_checks_and_relative_paths_resolve() {
    let o = check(GOOD);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = check(&GOOD.replace("tire = \"pneumatic\"", "tire = \"tires/mine.toml\""));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 configurations, 6 runs"));
}

#[test]
fn malformed_study_files() {
    fails(
        &GOOD.replace("name = \"a\"", "name = \"a\"\nstifness_n_per_cm = 5"),
        &["stifness_n_per_cm", "line"],
    );
    fails(
        &GOOD.replace("stiffness_n_per_cm = 6000", "stiffness_n_per_cm = \"soft\""),
        &["line", "stiffness_n_per_cm"],
    );
    fails(&GOOD.replace("kind = \"parametric\"\n", ""), &["kind"]);
    fails(
        &GOOD.replace("schema_version = 1", "schema_version = 7"),
        &["schema_version = 7"],
    );
    fails(
        &GOOD.replace("stiffness_n_per_cm = 6000", "stiffness_n_per_cm = -5"),
        &["variants[0].stiffness_n_per_cm = -5", "must be in ["],
    );
    fails(
        &GOOD.replace("c1_n_per_cm = 6000", "c1_n_per_cm = -5"),
        &["variants[1].law.c1_n_per_cm = -5", "must be in ["],
    );
    let empty = GOOD.split("[[variants]]").next().unwrap().replace(
        "kind = \"parametric\"\n",
        "kind = \"parametric\"\nvariants = []\n",
    );
    fails(&empty, &["variants", "empty list"]);
    fails(
        &GOOD.replace("stiffness_n_per_cm = 6000", "law = \"p9\""),
        &["variants[0].law = p9", "unknown named law"],
    );
    fails(
        &GOOD.replace("tire = \"pneumatic\"", "tire = \"tires/none.toml\""),
        &["base.tire = tires/none.toml", "no such file"],
    );
    fails(
        &GOOD.replace("name = \"b\"", "name = \"a\""),
        &["variants[1].name = a", "duplicate"],
    );
    fails(
        &GOOD.replace("speeds_kmh = [5, 10]", "speeds_kmh = [5, 40]"),
        &["base.speeds_kmh[1] = 40"],
    );
    fails(
        &GOOD.replace(
            "stiffness_n_per_cm = 6000",
            "stiffness_n_per_cm = 6000\nlaw = \"p1\"",
        ),
        &["conflicts"],
    );
    fails(
        &GOOD.replace(
            "stiffness_n_per_cm = 6000",
            "law = { c1_n_per_cm = 1000, c2_n_per_cm2 = -500 }",
        ),
        &["variants[0]", "no static equilibrium"],
    );
    fails(
        &(GOOD.to_string() + "[[figures]]\nid = \"F\"\ntitle = \"x\"\nkind = \"pie\"\n"),
        &["figures[0].kind = pie"],
    );
    fails(&(GOOD.to_string() + "[[statements]]\ntext = \"x\"\nsource = \"y\"\ncheck = { kind = \"mean_increasing\", variants = [\"a\", \"zz\"] }\n"), &["statements[0].check = zz", "no variant"]);
}

fn chapter5() -> (Study, tirelab::study::run::StudyResults) {
    let s = Study::load(&studies_dir().join("chapter5.toml")).unwrap();
    let r = run(&s, &RunOptions::default()).unwrap();
    (s, r)
}

/// Every chapter-5 configuration against the independent reference means
/// (docs/model.md#reference-figures), within the printed rounding + 0.01 %.
#[test]
fn chapter5_means_match_the_reference() {
    let reference = [
        ("pneumatic", 3.099),
        ("lin 5000", 1.805),
        ("lin 5500", 2.142),
        ("lin 6000", 2.373),
        ("lin 6500", 2.558),
        ("lin 7000", 2.804),
        ("lin 7500", 3.012),
        ("7500-5000", 2.655),
        ("7000-5500", 2.654),
        ("6500-6000", 2.557),
        ("6000-6500", 2.381),
        ("5500-7000", 2.532),
        ("5000-7500", 2.854),
        ("p1", 1.780),
        ("p2", 2.136),
        ("p3", 2.544),
        ("p4", 2.730),
        ("q1", 2.015),
        ("q2", 2.334),
        ("q3", 2.344),
        ("q4", 2.289),
        ("C 1000", 3.536),
        ("C 3000", 2.399),
        ("C 5000", 1.848),
    ];
    let (_, r) = chapter5();
    assert_eq!(r.configurations.len(), 24);
    assert_eq!(r.runs, 24 * 15);
    for (name, mean) in reference {
        let c = r.configurations.iter().find(|c| c.name == name).unwrap();
        // The printed rounding (0.0005 m/s²) + 0.01 %, as tests/reference.rs holds the means
        // (tests/common/reference.rs, `MEAN_REL`). Achieved: all 24 within the rounding plus
        // 0.0042 % (C 5000, 1.84742 against 1.848).
        assert!(
            reference::within(
                c.mean_gamma_rms_ms2,
                mean,
                reference::GAMMA_ROUNDING_MS2,
                reference::MEAN_REL
            ),
            "{name}: {:.5} vs {mean}",
            c.mean_gamma_rms_ms2
        );
    }
}

/// The statements of chapter 5 that this model reproduces, asserted directly on the numbers.
#[test]
fn chapter5_statements_the_model_reproduces() {
    let (_, r) = chapter5();
    let c = |n: &str| r.configurations.iter().find(|c| c.name == n).unwrap();
    let m = |n: &str| c(n).mean_gamma_rms_ms2;
    // Lower stiffness, lower vibration (§V-1-1): monotone in the linear stiffness.
    let lin = [
        "lin 5000", "lin 5500", "lin 6000", "lin 6500", "lin 7000", "lin 7500",
    ];
    assert!(lin.windows(2).all(|w| m(w[0]) < m(w[1])));
    // The front/rear split is not efficient (§V-1-2): smaller spread than the linear family.
    let split = [
        "7500-5000",
        "7000-5500",
        "6500-6000",
        "6000-6500",
        "5500-7000",
        "5000-7500",
    ];
    let spread = |v: &[&str]| {
        let x: Vec<f64> = v.iter().map(|n| m(n)).collect();
        x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(spread(&split) < spread(&lin));
    // Softening p1, p2 below hardening p3, p4 (§V-1-3-1).
    assert!(m("p1").max(m("p2")) < m("p3").min(m("p4")));
    // Damping lowers γRMS at every speed (§V-2).
    let damp = ["C 1000", "pneumatic", "C 3000", "C 5000"];
    for w in damp.windows(2) {
        for (a, b) in c(w[0]).gamma_rms_ms2.iter().zip(&c(w[1]).gamma_rms_ms2) {
            assert!(b < a, "{} -> {}", w[0], w[1]);
        }
    }
    // q laws: little influence except q1 (§V-1-3-2).
    assert!(m("q1") < 0.95 * m("q2").min(m("q3")).min(m("q4")));
    // p1..p4 deflection ranges (§V-1-3-1 remark), ±0.3 cm. Seven of the eight bounds agree; the
    // upper end of the front minimum (the report: 1.2 cm) does not: the model's front tires
    // always unload to below 0.9 cm, see the study report: the reference gives
    // no deflections, so this cannot be settled against it.
    let (mut fmax, mut rmax, mut fmin, mut rmin) = (
        [f64::MAX, f64::MIN],
        [f64::MAX, f64::MIN],
        [f64::MAX, f64::MIN],
        [f64::MAX, f64::MIN],
    );
    for n in ["p1", "p2", "p3", "p4"] {
        for (mx, mn) in c(n).max_deflection_m.iter().zip(&c(n).min_deflection_m) {
            for w in 0..4 {
                let (a, b) = if w < 2 {
                    (&mut fmax, &mut fmin)
                } else {
                    (&mut rmax, &mut rmin)
                };
                a[0] = a[0].min(mx[w] * 100.0);
                a[1] = a[1].max(mx[w] * 100.0);
                b[0] = b[0].min(mn[w] * 100.0);
                b[1] = b[1].max(mn[w] * 100.0);
            }
        }
    }
    let near = |got: f64, want: f64| (got - want).abs() <= 0.3;
    assert!(
        near(fmax[0], 1.6) && near(fmax[1], 3.2),
        "front max {fmax:?}"
    );
    assert!(
        near(rmax[0], 1.7) && near(rmax[1], 3.2),
        "rear max {rmax:?}"
    );
    assert!(near(fmin[0], -0.4), "front min {fmin:?}");
    assert!(
        near(rmin[0], -1.2) && near(rmin[1], 1.0),
        "rear min {rmin:?}"
    );
    assert!(
        !near(fmin[1], 1.2),
        "front min upper bound now agrees ({fmin:?}): update the study notes"
    );
    // The statement table reports exactly that one disagreement.
    let disagree: Vec<&str> = r
        .statements
        .iter()
        .filter(|s| !s.agrees)
        .map(|s| s.source.as_str())
        .collect();
    assert_eq!(disagree, ["§V-1-3-1, remark"]);
}

fn results_without_timing(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut()
        .unwrap()
        .remove("timing")
        .expect("a timing block");
    v
}

#[test]
fn study_runs_are_deterministic_across_thread_counts_and_write_every_output() {
    let d = tempfile::tempdir().unwrap();
    let file = studies_dir().join("chapter5.toml");
    let mut outs = vec![];
    for threads in ["1", "2", "2"] {
        let out = d.path().join(format!("run{}", outs.len()));
        let o = tirelab(&[
            "study",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outs.push(out);
    }
    let a = results_without_timing(&outs[0]);
    assert_eq!(a, results_without_timing(&outs[1]));
    assert_eq!(a, results_without_timing(&outs[2]));
    // The documented fields.
    let c = &a["configurations"][0];
    for k in ["name", "speeds_kmh", "gamma_rms_ms2", "mean_gamma_rms_ms2"] {
        assert!(!c[k].is_null(), "{k}");
    }
    assert_eq!(a["tirelab_version"], env!("CARGO_PKG_VERSION"));
    assert!(a["inputs"]["variants"].as_array().unwrap().len() == 24);
    // Byte-identical apart from the timing block.
    let strip = |p: &Path| {
        let t = std::fs::read_to_string(p.join("results.json")).unwrap();
        t[..t.find("\"timing\"").unwrap()].to_string()
    };
    assert_eq!(strip(&outs[0]), strip(&outs[1]));
    // Report, tables, one SVG per figure.
    let md = std::fs::read_to_string(outs[0].join("report.md")).unwrap();
    for id in ["V-1", "V-5", "V-8", "V-15", "V-19"] {
        assert!(md.contains(&format!("![{id}]({id}.svg)")), "{id}");
        let svg = std::fs::read_to_string(outs[0].join(format!("{id}.svg"))).unwrap();
        assert!(svg.contains("<svg"));
    }
    assert!(md.contains("statements of the report") || md.contains("statements, checked"));
    let csv = std::fs::read_to_string(outs[0].join("gamma_rms.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 24 * 14);
    let summary = std::fs::read_to_string(outs[0].join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 24);
}

const OPT: &str = r#"
schema_version = 1
name = "opt-out"
kind = "optimise"
[problem]
tire = "pneumatic"
speeds_kmh = [4, 10]
[problem.design]
family = "quadratic"
c1_n_per_cm = [2000, 9000]
c2_n_per_cm2 = [-1500, 1500]
[problem.constraints]
max_static_deflection_cm = 1.6
min_stiffness_n_per_cm = 1000
[[runs]]
name = "rand"
optimiser = "random"
seed = 1
budget = 6
"#;

fn names_under(dir: &Path) -> Vec<String> {
    let mut v = vec![];
    for e in walk(dir) {
        v.push(
            e.strip_prefix(dir)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/"),
        );
    }
    v.sort();
    v
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = vec![];
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn an_output_folder_holds_one_run_alone() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("t.toml");
    std::fs::write(&f, GOOD).unwrap();
    let out = d.path().join("out");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "study",
            f.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        tirelab(&a)
    };
    // A foreign file: refused, the folder named with one file and how many more; untouched.
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("data.csv"), "mine").unwrap();
    let o = run(&[]);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(
        e.trim_end(),
        format!(
            "error: command line: --out = {}: is not empty and holds no tirelab study output: data.csv and 1 more; give an empty or new folder, or move those files away",
            out.display()
        )
    );
    assert_eq!(names_under(&out), ["data.csv", "notes.txt"]);
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    std::fs::remove_file(out.join("data.csv")).unwrap();
    // A first run, then files of an earlier run of a study into the same folder: a rerun
    // replaces the output whole.
    assert!(run(&[]).status.success());
    let first = names_under(&out);
    std::fs::write(out.join("V-9.svg"), "<svg/>").unwrap();
    std::fs::create_dir_all(out.join("journals")).unwrap();
    std::fs::write(out.join("journals/gone.jsonl"), "{}\n").unwrap();
    let o = run(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names_under(&out), first);
    assert!(!out.join("journals").exists());
    // A previous output with a foreign file beside it: refused, naming it; nothing removed.
    std::fs::write(out.join("README"), "mine").unwrap();
    let o = run(&[]);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("holds a previous tirelab study output, but also README, which tirelab did not write there"),
        "{e}"
    );
    assert!(out.join("results.json").is_file() && out.join("README").is_file());
    // An optimisation resumes from its own folder; a journal of a run the study no longer has
    // goes with the rest of the old output.
    std::fs::write(&f, OPT).unwrap();
    let out = d.path().join("opt");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "study",
            f.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        tirelab(&a)
    };
    assert!(run(&[]).status.success());
    let first = names_under(&out);
    assert!(
        first.contains(&"journals/rand.jsonl".to_string()),
        "{first:?}"
    );
    std::fs::copy(
        out.join("journals/rand.jsonl"),
        out.join("journals/old.jsonl"),
    )
    .unwrap();
    let o = run(&["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(r["runs"][0]["replayed"], 6);
    assert_eq!(names_under(&out), first);
}
