//! The discrepancy workflow on data tirelab did not make (the example in
//! `examples/measured/stiffer-tires`, whose README discloses tires 8 % stiffer than G1/G2), on
//! data with no hidden effect, and the measured-data format's bad input.

use std::path::{Path, PathBuf};
use std::process::Output;
use tirelab::discrepancy::uncertainty::SIGMA_SCALE;

mod common;

fn tirelab(args: &[&str]) -> Output {
    common::bin().args(args).output().unwrap()
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/measured/stiffer-tires")
}

#[test]
fn the_independent_example_names_the_stiffness_error_and_the_model_file_works() {
    let set = example();
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = tirelab(&[
        "discrepancy",
        set.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    // Every trace is at its file name's speed: no warning says otherwise.
    assert!(!err.contains("warning: traces/"), "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    // Named alone: no second effect, one effect in the model, intervals for its two factors
    // only (docs/guide/discrepancy.md#walk-through-the-shipped-example).
    assert_eq!(v["named_effect"], "stiffness-error", "{}", v["verdict"]);
    assert!(v["second_effect"].is_null(), "{}", v["verdict"]);
    let effects = v["effects"].as_array().unwrap();
    assert_eq!(effects.len(), 1, "{}", v["effects"]);
    assert_eq!(effects[0]["name"], "stiffness-error");
    let (before, after) = (
        v["gap_before"].as_f64().unwrap(),
        v["gap_after"].as_f64().unwrap(),
    );
    assert!(after < 0.3 * before, "held-out gap {before} -> {after}");
    // Held to its intervals. The README discloses 1.08 front and rear. Before the σ scale
    // calibrated on the prior's sets (SIGMA_SCALE), front was 1.0813 [1.0776, 1.0850]
    // and rear 1.0785 [1.0726, 1.0844]; the scale widens the half-widths to 0.0056 and 0.0089.
    // Both cover 1.08, each factor within its half-width of it. The half-widths are held below
    // 0.008 × the scale, so that a σ widened beyond it cannot cover by being wide; and a truth
    // 1.5 % off (1.065 or 1.095) lies outside both: the intervals tell 1.08 from its neighbours.
    let intervals = v["intervals"].as_array().unwrap();
    let names: Vec<&str> = intervals
        .iter()
        .map(|i| i["name"].as_str().unwrap_or_default())
        .collect();
    assert_eq!(names, ["front_factor", "rear_factor"], "{}", v["intervals"]);
    for i in intervals {
        assert_eq!(i["effect"], "stiffness-error");
        let p = i;
        let f = |k: &str| p[k].as_f64().unwrap_or(f64::NAN);
        let (x, lo, hi) = (f("value"), f("lo"), f("hi"));
        let half = (hi - lo) / 2.0;
        let show = format!("{} {x} [{lo}, {hi}]", p["name"]);
        assert!(lo <= 1.08 && 1.08 <= hi, "does not cover 1.08: {show}");
        assert!(
            half > 0.0 && half < 0.008 * SIGMA_SCALE,
            "half-width {half}: {show}"
        );
        assert!((x - 1.08).abs() <= half, "{show}");
        for off in [1.065, 1.095] {
            assert!(!(lo <= off && off <= hi), "also covers {off}: {show}");
        }
    }
    // The model's values are the intervals' values.
    for (f, i) in effects[0]["values"]
        .as_array()
        .unwrap()
        .iter()
        .zip(intervals)
    {
        assert_eq!(f.as_f64(), i["value"].as_f64());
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
    let good = "speed_kmh,gamma_rms_ms2\n5,2.8\n7,3.5\n10,4.5\n12,4.1\n";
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
        &["line 2", "speed_kmh", "must be in [0.5, 30] km/h"],
    );
    case(
        "theader",
        good,
        &[("5kmh.csv", "t,a\n0,1\n".into())],
        &["5kmh.csv", "line 1", "time_s,accel_ms2"],
    );
    let mut unsorted = trace(1500, 1e-3);
    unsorted = unsorted.replacen("12.5,", "13.5,", 1);
    case(
        "unsorted",
        good,
        &[("5kmh.csv", unsorted)],
        &["5kmh.csv", "line 3", "increase"],
    );
    let mut uneven = trace(1500, 1e-3);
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
        &["5kmh.csv", "sampling rate", "100.0 Hz", "[200, 100000] Hz"],
    );
    case(
        "dup",
        good,
        &[
            ("5kmh.csv", trace(1500, 1e-3)),
            ("5.0kmh.csv", trace(1500, 1e-3)),
        ],
        &["duplicate trace"],
    );
    case(
        "name",
        good,
        &[("five.csv", trace(1500, 1e-3))],
        &["five.csv", "<speed>kmh"],
    );
    // One distinct speed (repeated): nothing could be held out.
    case(
        "one-speed",
        "speed_kmh,gamma_rms_ms2\n5,2.8\n5,2.9\n5,2.7\n",
        &[],
        &[
            "gamma_rms.csv",
            "1 distinct speed(s) [5] km/h",
            "at least 4 distinct speeds",
        ],
    );
    case(
        "three-speeds",
        "speed_kmh,gamma_rms_ms2\n5,2.8\n7,3.1\n9,3.3\n",
        &[],
        &["gamma_rms.csv", "3 distinct speed(s)", "held-out"],
    );
    case(
        "huge-gamma",
        "speed_kmh,gamma_rms_ms2\n5,2.8\n7,1e300\n10,4.5\n12,4.1\n",
        &[],
        &["gamma_rms.csv", "line 3", "1e300", "±50 g"],
    );
    // Shorter than the 1-s γRMS window (plus the spectral lead): 0.8 s at 1 kHz.
    case(
        "short",
        good,
        &[("5kmh.csv", trace(800, 1e-3))],
        &[
            "5kmh.csv",
            "duration = 0.800 s (800 samples)",
            "at least 1.3 s",
        ],
    );
    // One absurd sample: every χ² would be null.
    let huge = trace(1500, 1e-3).replacen(&format!(",{}\n", (10.0f64 * 0.1).sin()), ",1e300\n", 1);
    case(
        "huge-sample",
        good,
        &[("5kmh.csv", huge)],
        &["5kmh.csv", "line 12", "accel_ms2", "1e300", "±50 g"],
    );
    case(
        "orphan-trace",
        good,
        &[("6kmh.csv", trace(1500, 1e-3))],
        &["6kmh.csv", "6 km/h", "no row of gamma_rms.csv"],
    );
    case(
        "fast-logger",
        good,
        &[("5kmh.csv", trace(1500, 1e-6))],
        &["5kmh.csv", "sampling rate", "1000000.0 Hz"],
    );
    let dir = d.path().join("noise");
    write_set(&dir, good, &[]);
    std::fs::write(
        dir.join("measured.toml"),
        "tire = \"pneumatic\"\nnoise_ms2 = 1e20\n",
    )
    .unwrap();
    fails(&dir, &["measured.toml", "noise_ms2 = 1e20", "[0, 5]"]);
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
        (
            vec!["--effect", "none", "--noise", "1e20"],
            "--noise = 1e20",
        ),
        (vec!["--effect", "none", "--noise", "nan"], "--noise = NaN"),
        (
            vec!["--effect", "none", "--jitter", "0.5"],
            "--jitter = 0.5",
        ),
        (vec!["--effect", "none", "--runs", "0"], "--runs = 0"),
        (vec!["--effect", "none", "--runs", "1000"], "--runs = 1000"),
        (
            vec!["--effect", "none", "--speeds", "5"],
            "at least 4 distinct speeds",
        ),
        (
            vec!["--effect", "none", "--speeds", "5,5,7,9,11"],
            "--speeds",
        ),
        (
            vec!["--effect", "none", "--speeds", "2,5,10,30"],
            "actual speed reaches",
        ),
        (
            vec!["--effect", "none", "--speeds", "0.1,5,10,20"],
            "--speeds = 0.1",
        ),
        (
            vec!["--effect", "stiffness-error:front_factor=1000"],
            "--effect.front_factor = 1000: must be in [0.25, 4]",
        ),
        (
            vec!["--effect", "obstacle-height:height_m=2"],
            "--effect.height_m = 2: must be in [0.001, 0.05] m",
        ),
        (
            vec!["--effect", "speed-dependent-damping:front_curv=500"],
            "--effect.front_curv = 500: must be in [-200, 200] N s/m per (km/h)²",
        ),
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
        assert!(!out.exists(), "{args:?}: nothing is written on bad input");
    }
}

/// Whatever `synth` writes, the reader accepts: the extremes of every range synth allows
/// (noise, jitter, runs, fewest speeds, the speed bounds with jitter, effect parameters at the
/// ends of their ranges), read back by the measurement-set loader.
#[test]
fn what_synth_writes_the_reader_accepts() {
    use tirelab::discrepancy::measured::MeasuredSet;
    use tirelab::discrepancy::synth::{synth, SynthSpec};
    use tirelab::effects::{Effect, Effects};
    use tirelab::limits;
    let d = tempfile::tempdir().unwrap();
    // The extreme nominal speeds whose jittered actual speeds stay legal.
    let hi = (limits::SPEED_KMH.hi / (1.0 + limits::SPEED_JITTER.hi) * 100.0).floor() / 100.0;
    let lo = (limits::SPEED_KMH.lo / (1.0 - limits::SPEED_JITTER.hi) * 100.0).ceil() / 100.0;
    // (noise, jitter, runs, speeds, effects)
    type Case = (f64, f64, usize, Vec<f64>, Vec<&'static str>);
    let cases: Vec<Case> = vec![
        (
            limits::NOISE_MS2.hi,
            limits::SPEED_JITTER.hi,
            1,
            vec![lo, 5.0, 10.0, hi],
            vec![],
        ),
        (
            0.0,
            0.0,
            2,
            vec![0.5, 7.5, 12.25, 30.0],
            vec!["stiffness-error:front_factor=0.25,rear_factor=4"],
        ),
        (
            0.05,
            0.01,
            1,
            vec![3.0, 6.0, 9.0, 12.0],
            vec![
                "obstacle-height:height_m=0.05",
                "sensor-position:dx_m=2,dy_m=-2",
            ],
        ),
    ];
    for (i, (noise, jitter, runs, speeds, effects)) in cases.into_iter().enumerate() {
        let spec = SynthSpec {
            tire: "pneumatic".into(),
            effects: Effects(
                effects
                    .iter()
                    .map(|e| Effect::parse(e, "--effect").unwrap())
                    .collect(),
            ),
            noise_ms2: noise,
            seed: 3,
            speeds_kmh: speeds.clone(),
            runs_per_speed: runs,
            speed_jitter: jitter,
            traces: true,
            sample_rate_hz: 1000.0,
            forms: vec![],
            coloured_noise: None,
        };
        let out = d.path().join(format!("set{i}"));
        synth(&spec, &out).unwrap_or_else(|e| panic!("case {i}: {e}"));
        let set = MeasuredSet::load(&out).unwrap_or_else(|e| panic!("case {i}: {e}"));
        assert_eq!(set.speeds().len(), speeds.len());
        assert_eq!(set.traces.len(), speeds.len() * runs);
    }
    // A rate whose period is not a round number of milliseconds still reads back uniform.
    let spec = SynthSpec {
        tire: "solid".into(),
        effects: Effects::default(),
        noise_ms2: 0.05,
        seed: 1,
        speeds_kmh: vec![4.0, 8.0, 12.0, 16.0],
        runs_per_speed: 1,
        speed_jitter: 0.0,
        traces: true,
        sample_rate_hz: 300.0,
        forms: vec![],
        coloured_noise: None,
    };
    let out = d.path().join("rate300");
    synth(&spec, &out).unwrap();
    let set = MeasuredSet::load(&out).unwrap();
    assert!((1.0 / set.traces[0].dt_s - 300.0).abs() < 1e-3);
}

/// A model file reproduces the fitted model bit for bit wherever it is read from: a set whose
/// `vehicle_file` and `tire_file` sit in other folders, its model file copied to a third one.
#[test]
fn model_files_reproduce_the_fitted_model_anywhere() {
    use tirelab::discrepancy::measured::MeasuredSet;
    use tirelab::effects::{Effect, Effects};
    use tirelab::{criteria::GammaRmsSettings, sim::SimParams, tire::TireSet, vehicle::Vehicle};
    let d = tempfile::tempdir().unwrap();
    // A heavier truck on a softer, user-defined tire set, in folders of their own.
    std::fs::create_dir_all(d.path().join("trucks")).unwrap();
    std::fs::create_dir_all(d.path().join("tires")).unwrap();
    let mut v = Vehicle::fd20();
    v.name = "FD20 with a counterweight".into();
    v.mass_kg = 3700.123456789;
    v.pitch_inertia_kg_m2 = 3333.3333333333335;
    std::fs::write(d.path().join("trucks/heavy.toml"), v.to_toml()).unwrap();
    let mut tires = TireSet::builtin("pneumatic").unwrap();
    tires.name = "soft".into();
    tires.front.law = tires.front.law.scaled(0.9137);
    std::fs::write(d.path().join("tires/soft.toml"), tires.to_toml()).unwrap();
    let set_dir = d.path().join("sets/heavy");
    std::fs::create_dir_all(&set_dir).unwrap();
    std::fs::write(
        set_dir.join("measured.toml"),
        "tire_file = \"../../tires/soft.toml\"\nvehicle_file = \"../../trucks/heavy.toml\"\n",
    )
    .unwrap();
    std::fs::write(
        set_dir.join("gamma_rms.csv"),
        "speed_kmh,gamma_rms_ms2\n4,2\n8,3\n12,4\n14,4\n",
    )
    .unwrap();
    let set = MeasuredSet::load(&set_dir).unwrap();
    assert_eq!(set.vehicle.mass_kg, 3700.123456789);
    let effects = Effects(vec![Effect::parse(
        "stiffness-error:front_factor=1.0712345678901234,rear_factor=0.987654321",
        "t",
    )
    .unwrap()]);
    let fitted = tirelab::Truck::new(set.vehicle.clone(), set.tires.clone())
        .unwrap()
        .with_effects(effects.clone());
    let text =
        tirelab::model_file::write(&set.vehicle, &set.tires, &set.tire_source, &effects, "t");
    let third = d.path().join("elsewhere/deep");
    std::fs::create_dir_all(&third).unwrap();
    let path = third.join("augmented-model.toml");
    std::fs::write(&path, &text).unwrap();
    let back = tirelab::model_file::load(&path).unwrap();
    assert_eq!(back.vehicle, fitted.vehicle);
    assert_eq!(back.tires, fitted.tires);
    assert_eq!(back.effects, fitted.effects);
    let speeds = [4.0, 12.0];
    let (p, g) = (SimParams::default(), GammaRmsSettings::default());
    let a = fitted.sweep(&speeds, &p, &g).unwrap();
    let b = back.sweep(&speeds, &p, &g).unwrap();
    for (x, y) in a.gamma_rms_ms2.iter().zip(&b.gamma_rms_ms2) {
        assert_eq!(x.to_bits(), y.to_bits(), "{x} vs {y}");
    }
    // The FD20 on pneumatic tires gives other numbers: the file did not fall back to them.
    let fd20 = tirelab::Truck::new(Vehicle::fd20(), TireSet::builtin("pneumatic").unwrap())
        .unwrap()
        .with_effects(effects);
    assert_ne!(
        fd20.sweep(&speeds, &p, &g).unwrap().gamma_rms_ms2,
        b.gamma_rms_ms2
    );
    // A hand-written model file's references resolve against its own folder, not the
    // working directory.
    let hand = third.join("hand.toml");
    std::fs::write(
        &hand,
        "tire_file = \"../../tires/soft.toml\"\nvehicle_file = \"../../trucks/heavy.toml\"\n",
    )
    .unwrap();
    let h = tirelab::model_file::load(&hand).unwrap();
    assert_eq!(h.vehicle, set.vehicle);
    assert_eq!(h.tires, set.tires);
}

/// Speeds come from the trace file names: two traces whose names are swapped (a 5 km/h and a
/// 12 km/h run) are each named in a warning with the file-name speed and the speed the trace
/// implies, and the run still succeeds; the other 26 traces are not named.
#[test]
fn traces_with_swapped_file_names_are_named_in_warnings() {
    let d = tempfile::tempdir().unwrap();
    let set = d.path().join("swapped");
    std::fs::create_dir_all(set.join("traces")).unwrap();
    let src = example();
    for f in ["measured.toml", "gamma_rms.csv"] {
        std::fs::copy(src.join(f), set.join(f)).unwrap();
    }
    for e in std::fs::read_dir(src.join("traces")).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        let to = match name.as_str() {
            "5kmh_1.csv" => "12kmh_2.csv",
            "12kmh_2.csv" => "5kmh_1.csv",
            other => other,
        };
        std::fs::copy(src.join("traces").join(&name), set.join("traces").join(to)).unwrap();
    }
    let out = d.path().join("out");
    let o = tirelab(&[
        "discrepancy",
        set.to_str().unwrap(),
        "--run-speeds",
        "nominal",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let warnings: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("warning: traces/"))
        .collect();
    assert_eq!(warnings.len(), 2, "{err}");
    // The implied speed is the trace's own (the 5 km/h run was at 4.90 km/h, the 12 km/h one
    // at 12.00 km/h, within 1 %).
    let implied = |w: &str| -> f64 {
        let rest = w.split("the trace implies ").nth(1).unwrap();
        rest.split(" km/h").next().unwrap().parse().unwrap()
    };
    for (file, named, truth) in [("5kmh_1.csv", "5", 12.0), ("12kmh_2.csv", "12", 4.9)] {
        let w = warnings
            .iter()
            .find(|w| {
                w.starts_with(&format!(
                    "warning: traces/{file}: its file name says {named} km/h"
                ))
            })
            .unwrap_or_else(|| panic!("no warning for {file}: {err}"));
        let v = implied(w);
        assert!((v / truth - 1.0).abs() < 0.02, "{file}: {v} km/h: {w}");
    }
}
