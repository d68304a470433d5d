//! `report.html` (src/report/html, docs/reference/report.md): every kind of results folder gets
//! one, `tirelab report DIR` makes the same bytes again from the folder alone, its document holds
//! what the results and journals hold, and bad folders get one clear line. What the page draws
//! is checked in a real browser by tests/browser/test_reports.py.

mod common;

use std::path::Path;

use serde_json::Value;

use common::{bin, tirelab};

/// A small two-objective problem under the envelope's constraints: infeasible and feasible
/// evaluations, a front, and a constraint value that can be infinite.
const SMALL_PARETO: &str = r#"
schema_version = 1
name = "small-pareto"
kind = "optimise"
description = "A small front for the page's tests; a </script> in a description stays text."

[problem]
tire = "pneumatic"
speeds_kmh = "4:12:4"

[[problem.load_cases]]
name = "unladen"
payload_kg = 0
weight = 0.5

[[problem.load_cases]]
name = "laden"
payload_kg = 2000
weight = 0.5

[problem.design]
family = "cubic"
split = "independent"
c1_n_per_cm = [2000, 12000]
c2_n_per_cm2 = [-2000, 2000]
c3_n_per_cm3 = [-400, 400]
damping_n_s_per_m = [1000, 2000]

[problem.constraints]
max_static_deflection_cm = 1.45
laden_max_static_deflection_cm = 3.0
min_stiffness_n_per_cm = 2860
stiffness_range_cm = 4.0
capacity_factor = 1.8
capacity_deflection_cm = 5.0
max_air_time_s = 0.10
laden_max_air_time_s = 1.25

[[problem.objectives]]
name = "unladen"
measure = "mean_gamma_rms"
load_case = "unladen"
sense = "min"

[[problem.objectives]]
name = "laden"
measure = "mean_gamma_rms"
load_case = "laden"
sense = "min"

[[runs]]
name = "nsga2"
optimiser = "nsga2"
seed = 2
budget = 48
population = 12

[[runs]]
name = "random"
optimiser = "random"
seed = 5
budget = 24
"#;

/// The page's JSON document, read back as a browser would (the `<\/` escapes undone).
fn document(page: &str) -> Value {
    let open = r#"<script type="application/json" id="tirelab-data">"#;
    let start = page.find(open).expect("the data element") + open.len();
    let len = page[start..].find("</script>").expect("its end");
    serde_json::from_str(&page[start..start + len].replace("<\\/", "</")).expect("valid JSON")
}

/// The page without the bodies of its scripts and style: the markup that could load a file.
fn markup_outside_scripts(page: &str) -> String {
    let mut out = String::new();
    let mut rest = page;
    loop {
        let next = ["<script", "<style"]
            .iter()
            .filter_map(|t| rest.find(t).map(|i| (i, *t)))
            .min();
        let Some((i, tag)) = next else { break };
        let close = if tag == "<script" {
            "</script>"
        } else {
            "</style>"
        };
        let open_end = rest[i..].find('>').map_or(rest.len(), |j| i + j + 1);
        out.push_str(&rest[..open_end]);
        let body_end = rest[open_end..]
            .find(close)
            .map_or(rest.len(), |j| open_end + j);
        rest = &rest[body_end..];
    }
    out.push_str(rest);
    out
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn study(file: &Path, out: &Path, threads: &str) {
    let o = bin()
        .env("RAYON_NUM_THREADS", threads)
        .args([
            "study",
            file.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// 4 significant digits, as the page's document stores everything but the objectives.
fn near(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 5e-4 * b.abs().max(1e-12),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn an_optimisation_page_holds_every_journaled_evaluation_and_rebuilds_to_the_same_bytes() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("small-pareto.toml");
    std::fs::write(&file, SMALL_PARETO).unwrap();
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    study(&file, &a, "1");
    study(&file, &b, "2");
    let page = read(&a.join("report.html"));
    // Timing and thread counts are not in the page: two runs give the same bytes.
    assert!(
        page == read(&b.join("report.html")),
        "the page differs between two runs"
    );
    // `tirelab report` makes the same page from the folder alone.
    std::fs::remove_file(a.join("report.html")).unwrap();
    let o = tirelab(&["report", a.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        read(&a.join("report.html")) == page,
        "tirelab report wrote another page"
    );
    // Self-contained: one inline style, three inline scripts, nothing loaded from elsewhere;
    // the description's "</script>" did not end an element early.
    assert_eq!(page.matches("</script>").count(), 3);
    let markup = markup_outside_scripts(&page);
    for attr in ["src=", "href=", "<link", "@import", "url("] {
        assert!(
            !markup.contains(attr),
            "the page loads something: {attr} in {markup}"
        );
    }
    let doc = document(&page);
    let results: Value = serde_json::from_str(&read(&a.join("results.json"))).unwrap();
    assert_eq!(doc["kind"], "optimise");
    assert_eq!(doc["results"]["study"], results["study"]);
    assert!(doc["results"].get("timing").is_none());
    let evs = doc["evaluations"].as_array().unwrap();
    assert_eq!(evs.len(), 2);
    for (e, run) in evs.iter().zip(results["runs"].as_array().unwrap()) {
        assert_eq!(e["run"], run["name"]);
        // Every line of the journal, in order, with its feasibility as the run counted it.
        let lines = read(&a.join(run["journal"].as_str().unwrap()))
            .lines()
            .count()
            - 1;
        let n = e["n"].as_u64().unwrap() as usize;
        assert_eq!(
            (n, run["evaluations"].as_u64().unwrap() as usize),
            (lines, lines)
        );
        let index: Vec<u64> = e["index"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        assert_eq!(index, (0..n as u64).collect::<Vec<_>>());
        let feasible = e["feasible"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|f| f.as_u64() == Some(1))
            .count();
        assert_eq!(
            feasible as u64,
            run["feasible_evaluations"].as_u64().unwrap()
        );
        assert!(
            feasible > 0 && feasible < n,
            "{feasible} of {n}: both kinds expected"
        );
        for col in ["objective", "violation"] {
            assert_eq!(e[col].as_array().unwrap().len(), n, "{col}");
        }
        for group in ["x", "design", "gamma_rms_ms2", "objectives"] {
            for c in e[group].as_array().unwrap() {
                assert_eq!(c.as_array().unwrap().len(), n, "{group}");
            }
        }
        assert_eq!(e["x"].as_array().unwrap().len(), 8);
        assert_eq!(e["gamma_rms_ms2"].as_array().unwrap().len(), 3);
        let cons = e["constraints"].as_array().unwrap();
        assert!(cons.iter().any(|c| c["broken"].as_u64().unwrap() > 0));
    }
    // Each Pareto member is its run's evaluation: the decoded design and the objectives of that
    // row are the ones results.json exports for it.
    let front = results["pareto"].as_array().unwrap();
    assert!(!front.is_empty());
    for m in front {
        let e = evs.iter().find(|e| e["run"] == m["run"]).unwrap();
        let i = m["evaluation"].as_u64().unwrap() as usize;
        let col = |g: &str, j: usize| e[g][j][i].as_f64().unwrap();
        let d = &m["design"];
        for j in 0..3 {
            near(
                col("design", j),
                d["front_cm"][j].as_f64().unwrap(),
                "front law",
            );
            near(
                col("design", 3 + j),
                d["rear_cm"][j].as_f64().unwrap(),
                "rear law",
            );
        }
        near(
            col("design", 6),
            d["front_damping_n_s_per_m"].as_f64().unwrap(),
            "damping",
        );
        for (j, name) in ["unladen", "laden"].iter().enumerate() {
            let got = col("objectives", j);
            let want = m["objectives"][name].as_f64().unwrap();
            assert!((got - want).abs() <= 1e-6 * want, "{name}: {got} vs {want}");
        }
        assert_eq!(e["feasible"][i], 1);
        // The page keeps the member's name and objectives; its design is its evaluation's.
        let slim = doc["results"]["pareto"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == m["name"])
            .unwrap();
        assert!(slim.get("constraints").is_none() && slim.get("design").is_none());
        assert_eq!(slim["objectives"], m["objectives"]);
    }
}

#[test]
fn every_kind_of_results_folder_gets_a_page_of_its_kind() {
    let d = tempfile::tempdir().unwrap();
    let out = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    let cases: [(&str, Vec<String>, &str); 4] = [
        (
            "parametric",
            vec!["study".into(), "studies/tire-sets.toml".into()],
            "results.json",
        ),
        (
            "shift",
            vec!["study".into(), "studies/shift.toml".into()],
            "results.json",
        ),
        (
            "sensitivity",
            [
                "sensitivity",
                "studies/optimise-cubic-split.toml",
                "--method",
                "morris",
                "--trajectories",
                "2",
            ]
            .map(String::from)
            .to_vec(),
            "sensitivity.json",
        ),
        (
            "discrepancy",
            [
                "discrepancy",
                "examples/measured/stiffer-tires",
                "--no-traces",
            ]
            .map(String::from)
            .to_vec(),
            "results.json",
        ),
    ];
    for (kind, args, results) in cases {
        let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
        let dir = out(kind);
        a.extend(["--quiet", "--out", &dir]);
        let o = tirelab(&a);
        assert!(
            o.status.success(),
            "{kind}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let page = read(&Path::new(&dir).join("report.html"));
        let doc = document(&page);
        assert_eq!(doc["kind"], kind);
        assert_eq!(doc["results_file"], results);
        let mut on_disk: Value =
            serde_json::from_str(&read(&Path::new(&dir).join(results))).unwrap();
        // The document is the results file without its timing.
        for m in [&mut on_disk] {
            if let Some(o) = m.as_object_mut() {
                for k in ["timing", "wall_time_s", "threads", "git_revision"] {
                    o.remove(k);
                }
            }
        }
        assert_eq!(doc["results"].get("study"), on_disk.get("study"), "{kind}");
        assert_eq!(
            doc["results"].get("verdict"),
            on_disk.get("verdict"),
            "{kind}"
        );
        let again = tirelab(&["report", &dir]);
        assert!(
            again.status.success(),
            "{kind}: {}",
            String::from_utf8_lossy(&again.stderr)
        );
        assert!(
            read(&Path::new(&dir).join("report.html")) == page,
            "{kind}: another page"
        );
    }
}

/// One line on stderr, exit 2, every needle in it.
fn refused(args: &[&str], needles: &[&str]) {
    let o = tirelab(args);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(!e.contains("panicked"), "{e}");
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in {e}");
    }
}

#[test]
fn a_folder_without_readable_results_is_one_line_and_left_as_it_was() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("plain");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let p = dir.to_str().unwrap();
    refused(&["report", p], &["DIR = ", "expected a results folder"]);
    // No lock file, no page: the folder is as it was.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("notes.txt")]);
    refused(
        &["report", d.path().join("absent").to_str().unwrap()],
        &["no such folder"],
    );
    refused(
        &["report", dir.join("notes.txt").to_str().unwrap()],
        &["not a file"],
    );
    std::fs::write(dir.join("results.json"), "{\"kind\": \"optimise\",\n  oops").unwrap();
    refused(&["report", p], &["results.json: line 2", "not valid JSON"]);
    std::fs::write(dir.join("results.json"), r#"{"kind": "sweep"}"#).unwrap();
    refused(
        &["report", p],
        &["kind = \"sweep\"", "expected the results of"],
    );
    assert!(!dir.join("report.html").exists());
}

#[test]
fn an_optimisation_folder_missing_a_journal_names_it() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("small-pareto.toml");
    std::fs::write(&file, SMALL_PARETO.replace("budget = 48", "budget = 12")).unwrap();
    let a = d.path().join("a");
    study(&file, &a, "2");
    std::fs::remove_file(a.join("journals/random.jsonl")).unwrap();
    refused(&["report", a.to_str().unwrap()], &["journals/random.jsonl"]);
    // The page the study wrote is still there, untouched.
    assert!(read(&a.join("report.html")).contains("tirelab-data"));
}
