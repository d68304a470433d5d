//! The discrepancy workflow on data tirelab did not make (the shared example, whose README
//! discloses tires 8 % stiffer than G1/G2), on data with no hidden effect, and the measured-data
//! format's bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tirelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tirelab"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/measured-example/stiffer-tires")
}

#[test]
fn the_independent_example_names_the_stiffness_error_and_the_model_file_works() {
    let set = example();
    if !set.exists() {
        // The shared folder sits beside the repository on every machine of this project.
        panic!("missing {}", set.display());
    }
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = tirelab(&[
        "discrepancy",
        set.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(v["named_effect"], "stiffness-error", "{}", v["verdict"]);
    let (before, after) = (
        v["gap_before"].as_f64().unwrap(),
        v["gap_after"].as_f64().unwrap(),
    );
    assert!(after < 0.3 * before, "held-out gap {before} -> {after}");
    // The fitted factors are near the disclosed 1.08: within 3 % (this build finds the front
    // factor within 0.2 % and the rear one about 2 % low, see the issue #5 notes).
    let eff = &v["effects"][0];
    assert_eq!(eff["name"], "stiffness-error");
    for f in eff["values"].as_array().unwrap() {
        assert!((f.as_f64().unwrap() - 1.08).abs() < 0.03, "{f}");
    }
    assert!(v["ranking"].as_array().unwrap().len() == 7);
    // The augmented model file is accepted by `--model` and predicts the measured γRMS better.
    let model = out.join(v["model_file"].as_str().unwrap());
    let o = tirelab(&[
        "sweep",
        "--model",
        model.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let g: Vec<f64> = serde_json::from_value(s["gamma_rms_ms2"].clone()).unwrap();
    let aug: Vec<f64> = serde_json::from_value(v["augmented_gamma_rms_ms2"].clone()).unwrap();
    for (a, b) in g.iter().zip(&aug) {
        assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
    }
    assert!(std::fs::read_to_string(out.join("report.md"))
        .unwrap()
        .contains("stiffness-error"));
}

#[test]
fn no_hidden_effect_no_named_effect() {
    let d = tempfile::tempdir().unwrap();
    let set = d.path().join("set");
    let o = tirelab(&[
        "synth",
        "--effect",
        "none",
        "--noise",
        "0.05",
        "--seed",
        "101",
        "--out",
        set.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = d.path().join("out");
    let o = tirelab(&[
        "discrepancy",
        set.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert!(v["named_effect"].is_null(), "{}", v["verdict"]);
    assert!(v["verdict"]
        .as_str()
        .unwrap()
        .starts_with("no significant missing effect"));
}

fn write_set(dir: &Path, gamma: &str, traces: &[(&str, String)]) {
    std::fs::create_dir_all(dir.join("traces")).unwrap();
    std::fs::write(
        dir.join("measured.toml"),
        "tire = \"pneumatic\"\nnoise_ms2 = 0.05\n",
    )
    .unwrap();
    std::fs::write(dir.join("gamma_rms.csv"), gamma).unwrap();
    for (n, t) in traces {
        std::fs::write(dir.join("traces").join(n), t).unwrap();
    }
}

fn trace(n: usize, dt: f64) -> String {
    let mut s = String::from("time_s,accel_ms2\n");
    for k in 0..n {
        s += &format!("{},{}\n", 12.5 + k as f64 * dt, (k as f64 * 0.1).sin());
    }
    s
}

fn fails(dir: &Path, needles: &[&str]) {
    let o = tirelab(&[
        "discrepancy",
        dir.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        !e.contains("panicked") && e.trim_end().lines().count() == 1,
        "{e}"
    );
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in {e}");
    }
    assert!(!dir.join("out").exists(), "nothing is written on bad input");
}

#[test]
fn bad_measurement_sets() {
    let d = tempfile::tempdir().unwrap();
    let good = "speed_kmh,gamma_rms_ms2\n5,2.8\n10,4.5\n";
    let case = |name: &str, gamma: &str, traces: &[(&str, String)], needles: &[&str]| {
        let dir = d.path().join(name);
        write_set(&dir, gamma, traces);
        fails(&dir, needles);
    };
    case(
        "header",
        "speed,gamma\n5,2.8\n",
        &[],
        &["gamma_rms.csv", "line 1", "header"],
    );
    case(
        "nan",
        "speed_kmh,gamma_rms_ms2\n5,nan\n",
        &[],
        &["gamma_rms.csv", "line 2", "finite"],
    );
    case(
        "text",
        "speed_kmh,gamma_rms_ms2\n5,2.8\nfast,1\n",
        &[],
        &["gamma_rms.csv", "line 3", "not a number"],
    );
    case(
        "speed",
        "speed_kmh,gamma_rms_ms2\n45,2.8\n",
        &[],
        &["line 2", "speed out of range"],
    );
    case(
        "theader",
        good,
        &[("5kmh.csv", "t,a\n0,1\n".into())],
        &["5kmh.csv", "line 1", "time_s,accel_ms2"],
    );
    let mut unsorted = trace(400, 1e-3);
    unsorted = unsorted.replacen("12.5,", "13.5,", 1);
    case(
        "unsorted",
        good,
        &[("5kmh.csv", unsorted)],
        &["5kmh.csv", "line 3", "increase"],
    );
    let mut uneven = trace(400, 1e-3);
    uneven = uneven.replace("\n12.51,", "\n12.5105,");
    case(
        "uneven",
        good,
        &[("5kmh.csv", uneven)],
        &["5kmh.csv", "non-uniform"],
    );
    case(
        "slow",
        good,
        &[("5kmh.csv", trace(400, 0.01))],
        &["5kmh.csv", "200 Hz"],
    );
    case(
        "dup",
        good,
        &[
            ("5kmh.csv", trace(400, 1e-3)),
            ("5.0kmh.csv", trace(400, 1e-3)),
        ],
        &["duplicate trace"],
    );
    case(
        "name",
        good,
        &[("five.csv", trace(400, 1e-3))],
        &["five.csv", "<speed>kmh"],
    );
    let dir = d.path().join("missing");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("measured.toml"), "tire = \"pneumatic\"\n").unwrap();
    fails(&dir, &["gamma_rms.csv"]);
    let dir = d.path().join("tire");
    write_set(&dir, good, &[]);
    std::fs::write(dir.join("measured.toml"), "tire = \"slick\"\n").unwrap();
    fails(&dir, &["measured.toml", "slick"]);
}

#[test]
fn trace_names() {
    use tirelab::discrepancy::measured::parse_trace_name;
    assert_eq!(parse_trace_name("10kmh.csv"), Some((10.0, None)));
    assert_eq!(parse_trace_name("7.5kmh_2.csv"), Some((7.5, Some(2))));
    assert_eq!(parse_trace_name("10kmh-2.csv"), None);
    assert_eq!(parse_trace_name("kmh.csv"), None);
}

#[test]
fn model_files_work_in_commands_and_studies() {
    let d = tempfile::tempdir().unwrap();
    let model = d.path().join("m.toml");
    std::fs::write(
        &model,
        "tire = \"pneumatic\"\n[[effects]]\nname = \"stiffness-error\"\nfront_factor = 1.08\nrear_factor = 1.08\n",
    )
    .unwrap();
    let o = tirelab(&[
        "sweep",
        "--model",
        model.to_str().unwrap(),
        "--speeds",
        "5,10",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let base = tirelab(&[
        "sweep",
        "--tire",
        "pneumatic",
        "--speeds",
        "5,10",
        "--format",
        "json",
    ]);
    let b: serde_json::Value = serde_json::from_slice(&base.stdout).unwrap();
    assert_ne!(m["gamma_rms_ms2"], b["gamma_rms_ms2"]);
    let study = d.path().join("s.toml");
    std::fs::write(
        &study,
        "schema_version = 1\nname = \"m\"\nkind = \"parametric\"\n[base]\nmodel = \"m.toml\"\nspeeds_kmh = [5, 10]\n[[variants]]\nname = \"corrected\"\n",
    )
    .unwrap();
    let out = d.path().join("out");
    let o = tirelab(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(r["configurations"][0]["gamma_rms_ms2"], m["gamma_rms_ms2"]);
    // A broken model file is a one-line input error.
    std::fs::write(
        &model,
        "tire = \"pneumatic\"\n[[effects]]\nname = \"wobble\"\n",
    )
    .unwrap();
    let o = tirelab(&["modes", "--model", model.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown effect"));
}

#[test]
fn bad_synth_arguments() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("s");
    for (args, needle) in [
        (vec!["--effect", "wobble"], "unknown effect"),
        (
            vec!["--effect", "stiffness-error:front_factor=abc"],
            "not a number",
        ),
        (vec!["--effect", "mast-mode:freq_hz=4"], "mass"),
        (vec!["--effect", "none", "--noise", "-1"], "--noise"),
        (vec!["--effect", "none", "--speeds", "0:5:1"], "--speeds"),
        (vec!["--effect", "none", "--tire", "slick"], "slick"),
    ] {
        let mut a = vec!["synth", "--out", out.to_str().unwrap()];
        a.extend(args.iter());
        let o = tirelab(&a);
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains(needle) && e.trim_end().lines().count() == 1 && !e.contains("panicked"),
            "{args:?}: {e}"
        );
    }
}
