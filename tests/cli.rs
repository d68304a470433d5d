//! The `tirelab` binary: good paths produce the documented fields; every bad input gives a
//! one-line error naming the field and value, exit code 2 (bad input) or 1 (a run that failed),
//! and never a panic.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

fn tirelab(args: &[&str]) -> Output {
    common::bin().args(args).output().expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Assert a clean failure: exit `code`, one line on stderr starting with "error:", containing
/// every `needle`, no panic.
fn fails(o: &Output, code: i32, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    assert!(!e.contains("panicked"), "panic: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    assert!(e.starts_with("error:"), "{e}");
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in: {e}");
    }
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn pneumatic_toml() -> String {
    stdout(&tirelab(&["tire", "show", "pneumatic"]))
}

#[test]
fn sweep_json_has_the_documented_fields() {
    let o = tirelab(&["sweep", "--tire", "pneumatic", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["tire"], "pneumatic");
    let speeds: Vec<f64> = serde_json::from_value(v["speeds_kmh"].clone()).unwrap();
    assert_eq!(speeds, (2..=15).map(f64::from).collect::<Vec<_>>());
    let g: Vec<f64> = serde_json::from_value(v["gamma_rms_ms2"].clone()).unwrap();
    assert_eq!(g.len(), 14);
    let mean = v["mean_gamma_rms_ms2"].as_f64().unwrap();
    assert!((mean / 3.099 - 1.0).abs() < 0.01, "{mean}");
    assert!((g.iter().sum::<f64>() / 14.0 - mean).abs() < 1e-12);
    assert!(v["en13059"]["aw_ms2"].as_f64().unwrap() > 0.0);
    assert_eq!(
        v["provenance"]["tirelab_version"],
        env!("CARGO_PKG_VERSION")
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |n: &str| {
        let o = tirelab(&[
            "sweep",
            "--tire",
            "mixed",
            "--speeds",
            "2:15:0.5",
            "--format",
            "json",
            "--threads",
            n,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (v["gamma_rms_ms2"].clone(), v["runs"].clone())
    };
    let (g1, r1) = run("1");
    let (g2, r2) = run("2");
    assert_eq!(g1, g2);
    assert_eq!(r1, r2);
}

#[test]
fn a_tire_file_from_tire_show_reproduces_the_built_in_set() {
    let d = tmp();
    let f = write(d.path(), "mine.toml", &pneumatic_toml());
    let a = tirelab(&["sweep", "--tire", "pneumatic", "--format", "csv"]);
    let b = tirelab(&["sweep", "--tire", f.to_str().unwrap(), "--format", "csv"]);
    assert!(b.status.success(), "{}", stderr(&b));
    assert_eq!(stdout(&a), stdout(&b));
}

#[test]
fn simulate_writes_criteria_trace_and_plot() {
    let d = tmp();
    let trace = d.path().join("trace.csv");
    let plot = d.path().join("trace.svg");
    let o = tirelab(&[
        "simulate",
        "--tire",
        "pneumatic",
        "--speed",
        "10",
        "--out",
        trace.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let g = v["gamma_rms_ms2"].as_f64().unwrap();
    assert!((g / 4.549 - 1.0).abs() < 0.03, "{g}");
    for key in ["aw_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor"] {
        assert!(v["weighted"][key].as_f64().unwrap() > 0.0, "{key}");
    }
    assert_eq!(v["air_time_s"].as_array().unwrap().len(), 4);
    let csv = std::fs::read_to_string(&trace).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("time_s,accel_raw_ms2,accel_filtered_ms2"),
        "{header}"
    );
    assert!(header.contains("deflection_RR_m") && header.contains("force_FL_n"));
    // 1 kHz over the whole record.
    let rows = lines.count();
    let dur = v["duration_s"].as_f64().unwrap();
    assert_eq!(rows, (dur * 1000.0).round() as usize + 1);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("time (s)") && svg.contains("acceleration (m/s²)")
    );
}

#[test]
fn sweep_plot_png_and_modes_table() {
    let d = tmp();
    let plot = d.path().join("sweep.png");
    let o = tirelab(&[
        "sweep",
        "--speeds",
        "4,8,12",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&plot).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let o = tirelab(&["modes", "--tire", "solid"]);
    let t = stdout(&o);
    assert!(
        t.contains("heave") && t.contains("pitch") && t.contains("roll"),
        "{t}"
    );
}

#[test]
fn unknown_tire_name() {
    fails(
        &tirelab(&["sweep", "--tire", "pnuematic"]),
        2,
        &["--tire", "pnuematic", "unknown tire set"],
    );
    fails(&tirelab(&["tire", "show", "slick"]), 2, &["slick"]);
}

#[test]
fn malformed_and_incomplete_tire_files() {
    let d = tmp();
    let f = write(
        d.path(),
        "broken.toml",
        "name = \"x\"\n[front\nradius_m = 0.3\n",
    );
    fails(
        &tirelab(&["sweep", "--tire", f.to_str().unwrap()]),
        2,
        &["broken.toml", "line 2"],
    );
    let text = pneumatic_toml();
    let cut = &text[..text.find("[rear]").unwrap()];
    let f = write(d.path(), "norear.toml", cut);
    fails(
        &tirelab(&["modes", "--tire", f.to_str().unwrap()]),
        2,
        &["norear.toml", "rear"],
    );
    let f = write(
        d.path(),
        "typo.toml",
        &text.replacen("shock_advance_m", "shock_advanse_m", 1),
    );
    fails(
        &tirelab(&["modes", "--tire", f.to_str().unwrap()]),
        2,
        &["typo.toml", "shock_advanse_m"],
    );
    let f = write(
        d.path(),
        "str.toml",
        &text.replacen("radius_m = 0.34", "radius_m = \"big\"", 1),
    );
    fails(
        &tirelab(&["modes", "--tire", f.to_str().unwrap()]),
        2,
        &["str.toml", "line"],
    );
    let missing = d.path().join("nope.toml");
    fails(
        &tirelab(&["modes", "--tire", missing.to_str().unwrap()]),
        2,
        &["nope.toml"],
    );
}

#[test]
fn nan_and_negative_tire_values() {
    let d = tmp();
    let text = pneumatic_toml();
    let cases = [
        ("radius_m = 0.34", "radius_m = nan", "front.radius_m"),
        ("radius_m = 0.27", "radius_m = -0.27", "rear.radius_m"),
        (
            "c1_n_per_cm = 5788.0",
            "c1_n_per_cm = -5788.0",
            "front.law.c1_n_per_cm",
        ),
        (
            "damping_n_s_per_m = 1600.0",
            "damping_n_s_per_m = -1.0",
            "front.damping_n_s_per_m",
        ),
        (
            "shock_advance_m = 0.07",
            "shock_advance_m = inf",
            "front.shock_advance_m",
        ),
    ];
    for (i, (from, to, field)) in cases.iter().enumerate() {
        let f = write(
            d.path(),
            &format!("bad{i}.toml"),
            &text.replacen(from, to, 1),
        );
        fails(
            &tirelab(&["sweep", "--tire", f.to_str().unwrap()]),
            2,
            &[field, &format!("bad{i}.toml")],
        );
    }
}

#[test]
fn bad_vehicle_files() {
    let d = tmp();
    let text = stdout(&tirelab(&["vehicle", "show"]));
    let f = write(
        d.path(),
        "v.toml",
        &text.replacen("mass_kg = 3420.0", "mass_kg = -3420.0", 1),
    );
    fails(
        &tirelab(&["modes", "--vehicle", f.to_str().unwrap()]),
        2,
        &["mass_kg", "-3420", "v.toml"],
    );
    let f = write(
        d.path(),
        "w.toml",
        &text.replacen(
            "pitch_inertia_kg_m2 = 3100.0",
            "pitch_inertia_kg_m2 = nan",
            1,
        ),
    );
    fails(
        &tirelab(&["simulate", "--vehicle", f.to_str().unwrap()]),
        2,
        &["pitch_inertia_kg_m2"],
    );
    fails(
        &tirelab(&["modes", "--vehicle", "fd30"]),
        2,
        &["--vehicle", "fd30"],
    );
}

#[test]
fn speeds_out_of_range() {
    fails(
        &tirelab(&["simulate", "--speed", "0"]),
        2,
        &["--speed", "0"],
    );
    fails(
        &tirelab(&["simulate", "--speed", "-3"]),
        2,
        &["--speed", "-3"],
    );
    fails(
        &tirelab(&["simulate", "--speed", "31"]),
        2,
        &["--speed", "31", "30"],
    );
    fails(
        &tirelab(&["simulate", "--speed", "nan"]),
        2,
        &["--speed", "NaN"],
    );
    fails(
        &tirelab(&["sweep", "--speeds", "0:5:1"]),
        2,
        &["--speeds", "0"],
    );
    fails(
        &tirelab(&["sweep", "--speeds", "2,45"]),
        2,
        &["--speeds", "45"],
    );
    fails(
        &tirelab(&["sweep", "--speeds", "2:15"]),
        2,
        &["--speeds", "start:stop:step"],
    );
    fails(
        &tirelab(&["sweep", "--speeds", "2,x"]),
        2,
        &["--speeds", "x"],
    );
}

#[test]
fn bad_knobs() {
    fails(
        &tirelab(&["sweep", "--damping", "-5"]),
        2,
        &["--damping", "-5"],
    );
    fails(
        &tirelab(&["sweep", "--tolerance", "0"]),
        2,
        &["--tolerance"],
    );
    fails(
        &tirelab(&["sweep", "--method", "rk4", "--step-ms", "0"]),
        2,
        &["--step-ms"],
    );
    fails(&tirelab(&["sweep", "--threads", "0"]), 2, &["--threads"]);
    fails(
        &tirelab(&["sweep", "--speeds", "5", "--plot", "x.jpg"]),
        2,
        &["--plot", "x.jpg"],
    );
}

#[test]
fn a_law_without_static_equilibrium() {
    // F(z) = 3000 z − 1000 z² (cm, N) peaks at 2250 N: it cannot carry a ~8500 N wheel load.
    let d = tmp();
    let text = pneumatic_toml()
        .replacen("c1_n_per_cm = 5788.0", "c1_n_per_cm = 3000.0", 1)
        .replacen("c2_n_per_cm2 = 1024.0", "c2_n_per_cm2 = -1000.0", 1)
        .replacen("c3_n_per_cm3 = -86.0", "c3_n_per_cm3 = 0.0", 1);
    let f = write(d.path(), "weak.toml", &text);
    fails(
        &tirelab(&["sweep", "--tire", f.to_str().unwrap()]),
        2,
        &["no static equilibrium", "front law peaks at 2"],
    );
}

#[test]
fn a_diverging_run_names_speed_and_time() {
    // Softening laws that carry the static load but collapse under the obstacle's dynamic load:
    // F = 9000 z − 2000 z² peaks at 2.25 cm; at 2 km/h the rear tires are pushed past the peak.
    let d = tmp();
    let text = pneumatic_toml()
        .replacen("c1_n_per_cm = 5788.0", "c1_n_per_cm = 9000.0", 1)
        .replacen("c2_n_per_cm2 = 1024.0", "c2_n_per_cm2 = -2000.0", 1)
        .replacen("c3_n_per_cm3 = -86.0", "c3_n_per_cm3 = 0.0", 1)
        .replacen("c1_n_per_cm = 5719.0", "c1_n_per_cm = 9000.0", 1)
        .replacen("c2_n_per_cm2 = 474.0", "c2_n_per_cm2 = -2000.0", 1);
    let f = write(d.path(), "collapse.toml", &text);
    fails(
        &tirelab(&["simulate", "--tire", f.to_str().unwrap(), "--speed", "2"]),
        1,
        &["diverged at 2 km/h", "t = ", "bottomed out"],
    );
}

#[test]
fn every_subcommand_has_help() {
    for sub in ["simulate", "sweep", "modes", "tire", "vehicle"] {
        let o = tirelab(&[sub, "--help"]);
        assert!(o.status.success(), "{sub}");
        assert!(stdout(&o).contains("Usage"), "{sub}");
    }
}

/// The flags agree: every command that runs long enough to show a progress bar (on a terminal;
/// never in pipes) takes `--quiet` to turn it off.
#[test]
fn every_long_command_takes_quiet() {
    for cmd in [
        "study",
        "sensitivity",
        "discrepancy",
        "synth",
        "discrepancy-benchmark",
        "discrepancy-calibration",
    ] {
        let o = tirelab(&[cmd, "--help"]);
        assert!(o.status.success(), "{cmd}: {}", stderr(&o));
        assert!(
            stdout(&o).contains("--quiet"),
            "{cmd} --help has no --quiet:\n{}",
            stdout(&o)
        );
    }
}
