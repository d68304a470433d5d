//! The operating envelope on the command line: `tirelab stability`, `--payload-kg` / `--lift-m`
//! on the vibration commands, a vehicle file's `[payload]`, and the zero-stiffness warning.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
#[path = "common/reference.rs"]
mod reference;
use reference::{check_loads, within, GAMMA_ROUNDING_MS2, LADEN_MAX_REL};

fn tirelab(args: &[&str]) -> Output {
    common::bin().args(args).output().expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

/// A clean failure: exit 2, one line naming every needle, no panic.
fn fails(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {e}");
    assert!(!e.contains("panicked"), "panic: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    assert!(e.starts_with("error:"), "{e}");
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in: {e}");
    }
}

/// Four wheel loads from a JSON array.
fn loads4(v: &serde_json::Value) -> [f64; 4] {
    let a = v.as_array().expect("an array of loads");
    assert_eq!(a.len(), 4, "{v}");
    std::array::from_fn(|i| a[i].as_f64().unwrap())
}

/// The FD20 with the rated load in travel as a vehicle file's `[payload]`.
fn laden_vehicle_file(dir: &Path) -> PathBuf {
    let fd20 = String::from_utf8(tirelab(&["vehicle", "show"]).stdout).unwrap();
    let path = dir.join("laden.toml");
    std::fs::write(&path, format!("{fd20}\n[payload]\nmass_kg = 2000.0\n")).unwrap();
    path
}

/// The pneumatic set with the report's q1 law, 9454 z − 1570 z² (k = 0 at 3.01 cm), on both
/// axles.
fn q1_tire_file(dir: &Path) -> PathBuf {
    let set = String::from_utf8(tirelab(&["tire", "show", "pneumatic"]).stdout).unwrap();
    let mut out = String::new();
    for line in set.lines() {
        let line = if line.starts_with("c1_n_per_cm") {
            "c1_n_per_cm = 9454.0"
        } else if line.starts_with("c2_n_per_cm2") {
            "c2_n_per_cm2 = -1570.0"
        } else if line.starts_with("c3_n_per_cm3") {
            "c3_n_per_cm3 = 0.0"
        } else if line == "name = \"pneumatic\"" {
            "name = \"q1\""
        } else {
            line
        };
        out += line;
        out.push('\n');
    }
    assert_eq!(out.matches("9454").count(), 2);
    let path = dir.join("q1.toml");
    std::fs::write(&path, out).unwrap();
    path
}

#[test]
fn stability_json_reproduces_conv_9_for_the_pneumatic_truck() {
    let v = json(&tirelab(&[
        "stability",
        "--tire",
        "pneumatic",
        "--payload-kg",
        "2000",
        "--lift-m",
        "3.0",
        "--format",
        "json",
    ]));
    assert_eq!(v["tire"], "pneumatic");
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    let raised = &cases[2];
    assert_eq!(raised["name"], "laden-raised");
    let f = |k: &str| raised[k].as_f64().unwrap();
    // The conventions' figures at their printed 0.01°, as tests/stability.rs holds them.
    for (key, want) in [
        ("lateral_lift_deg", 3.09),
        ("lateral_tip_deg", 12.19),
        ("forward_tip_deg", 5.53),
    ] {
        assert!(
            (f(key) - want).abs() <= 0.005 + 0.005,
            "{key} {} vs {want}",
            f(key)
        );
    }
    check_loads(
        "laden-raised",
        &loads4(&raised["loads_n"]),
        &[24641.0, 23035.0, 3250.0, 2244.0],
    )
    .unwrap();
    // Default: no payload, the unladen case only; table and CSV print the same figures.
    let v = json(&tirelab(&["stability", "--format", "json"]));
    assert_eq!(v["cases"].as_array().unwrap().len(), 1);
    assert!(v["cases"][0].get("forward_tip_deg").is_none());
    let t = tirelab(&["stability", "--tire", "solid", "--payload-kg", "2000"]);
    let text = String::from_utf8_lossy(&t.stdout);
    assert!(t.status.success() && text.contains("laden-raised") && text.contains("13.78"));
    let c = tirelab(&[
        "stability",
        "--tire",
        "mixed",
        "--format",
        "csv",
        "--payload-kg",
        "2000",
    ]);
    let csv = String::from_utf8_lossy(&c.stdout);
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(csv
        .lines()
        .nth(3)
        .unwrap()
        .starts_with("mixed,laden-raised,"));
}

#[test]
fn payload_and_lift_flags_are_validated() {
    for bad in ["-1", "nan", "inf", "20000"] {
        fails(
            &tirelab(&["stability", "--payload-kg", bad]),
            &["--payload-kg", "payload must be in [0, 10000] kg"],
        );
        fails(
            &tirelab(&["sweep", "--tire", "pneumatic", "--payload-kg", bad]),
            &["--payload-kg"],
        );
    }
    for bad in ["-0.5", "nan", "11"] {
        fails(
            &tirelab(&["stability", "--payload-kg", "2000", "--lift-m", bad]),
            &["--lift-m", "lift height must be in [0, 10] m"],
        );
    }
    // Vibration runs carry the load in travel only (docs/model.md#payload): --lift-m is a static
    // flag.
    for cmd in [
        vec!["sweep", "--tire", "pneumatic"],
        vec!["simulate"],
        vec!["modes"],
    ] {
        let mut args = cmd.clone();
        args.extend(["--payload-kg", "2000", "--lift-m", "3"]);
        fails(
            &tirelab(&args),
            &["--lift-m = 3", "travel only", "tirelab stability --lift-m"],
        );
    }
}

#[test]
fn a_vehicle_file_payload_gives_the_laden_loads() {
    let dir = tempfile::tempdir().unwrap();
    let path = laden_vehicle_file(dir.path());
    let p = path.to_str().unwrap();
    // The vibration model's laden static loads (docs/model.md#reference-figures).
    let m = json(&tirelab(&["modes", "--vehicle", p, "--format", "json"]));
    check_loads(
        "laden",
        &loads4(&m["modal"]["equilibrium"]["wheel_loads_n"]),
        &[24134.0, 22737.0, 3592.0, 2706.0],
    )
    .unwrap();
    // The same loads from the built-in truck with --payload-kg.
    let m2 = json(&tirelab(&[
        "modes",
        "--payload-kg",
        "2000",
        "--format",
        "json",
    ]));
    assert_eq!(m["modal"]["equilibrium"], m2["modal"]["equilibrium"]);
    // --payload-kg 0 unloads the file's truck.
    let m0 = json(&tirelab(&[
        "modes",
        "--vehicle",
        p,
        "--payload-kg",
        "0",
        "--format",
        "json",
    ]));
    let fl = m0["modal"]["equilibrium"]["wheel_loads_n"][0]
        .as_f64()
        .unwrap();
    assert!(within(fl, 8673.0, 0.5, 1e-5), "{fl}");
    // stability takes the file's payload as its default mass.
    let s = json(&tirelab(&["stability", "--vehicle", p, "--format", "json"]));
    let travel = &s["cases"][1];
    assert_eq!(travel["name"], "laden-travel");
    let fl = travel["loads_n"][0].as_f64().unwrap();
    assert!(within(fl, 24314.0, 0.5, 1e-5), "{fl}");
    // The file's payload is a payload to lift: --lift-m applies to it (a lower lift, a larger
    // tip angle), and only --payload-kg 0 leaves nothing to lift.
    let tip = |s: &serde_json::Value| s["cases"][2]["lateral_tip_deg"].as_f64().unwrap();
    let low = json(&tirelab(&[
        "stability",
        "--vehicle",
        p,
        "--lift-m",
        "1.5",
        "--format",
        "json",
    ]));
    assert_eq!(low["cases"][2]["name"], "laden-raised");
    assert!(tip(&low) > tip(&s) + 1.0, "{} vs {}", tip(&low), tip(&s));
    fails(
        &tirelab(&[
            "stability",
            "--vehicle",
            p,
            "--payload-kg",
            "0",
            "--lift-m",
            "1.5",
        ]),
        &["--lift-m = 1.5", "no payload to lift (--payload-kg is 0)"],
    );
}

/// A model file replaces the tire set and the vehicle: alone it is accepted by every command
/// that takes one; beside `--tire` or `--vehicle` (even their default values written out) it is
/// refused, since one of the two would be dropped.
#[test]
fn a_model_file_is_accepted_alone_and_refused_beside_a_tire_or_a_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.toml");
    std::fs::write(&model, "tire = \"solid\"\n").unwrap();
    let m = model.to_str().unwrap();
    let alone = json(&tirelab(&["stability", "--model", m, "--format", "json"]));
    assert_eq!(alone["tire"], "solid");
    let modes = json(&tirelab(&["modes", "--model", m, "--format", "json"]));
    assert_eq!(modes["tire"], "solid");
    let lin = tirelab(&["tire", "linearise", "--model", m]);
    assert!(lin.status.success(), "{}", stderr(&lin));
    assert!(String::from_utf8_lossy(&lin.stdout).contains("tangent-linear"));
    for (cmd, flag, value) in [
        ("stability", "--tire", "pneumatic"),
        ("stability", "--vehicle", "fd20"),
        ("modes", "--tire", "solid"),
        ("simulate", "--vehicle", "fd20"),
        ("sweep", "--tire", "pneumatic"),
    ] {
        fails(
            &tirelab(&[cmd, "--model", m, flag, value]),
            &[
                &format!("command line: {flag} = {value}"),
                &format!("--model {m} replaces the tire set and the vehicle"),
            ],
        );
    }
}

#[test]
fn laden_sweep_json_keeps_the_sweep_fields() {
    let o = tirelab(&[
        "sweep",
        "--tire",
        "pneumatic",
        "--payload-kg",
        "2000",
        "--speeds",
        "13",
        "--format",
        "json",
    ]);
    let v = json(&o);
    let r = if v.is_array() { &v[0] } else { &v };
    for key in [
        "tire",
        "speeds_kmh",
        "gamma_rms_ms2",
        "mean_gamma_rms_ms2",
        "max_gamma_rms_ms2",
        "critical_speed_kmh",
        "equilibrium",
        "runs",
    ] {
        assert!(r.get(key).is_some(), "missing {key}");
    }
    // Laden: the front wheels carry the load (docs/model.md#payload); laden max 3.143 m/s² at 13
    // km/h.
    let fl = r["equilibrium"]["wheel_loads_n"][0].as_f64().unwrap();
    assert!(within(fl, 24134.0, 0.5, 1e-5), "{fl}");
    let g = r["gamma_rms_ms2"][0].as_f64().unwrap();
    assert!(within(g, 3.143, GAMMA_ROUNDING_MS2, LADEN_MAX_REL), "{g}");
}

#[test]
fn zero_stiffness_inside_the_reached_deflection_warns() {
    let dir = tempfile::tempdir().unwrap();
    let q1 = q1_tire_file(dir.path());
    let q1 = q1.to_str().unwrap();
    // At 6 km/h the rear tires of q1 reach 3.3 cm, past the 3.01 cm where k = 0.
    let o = tirelab(&["simulate", "--tire", q1, "--speed", "6", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("warning: 6 km/h: wheel RL (tire G2)"), "{e}");
    assert!(e.contains("reaches zero at 3.01 cm"), "{e}");
    assert!(
        !e.contains("wheel FL"),
        "the front stays below 3.01 cm at 6 km/h: {e}"
    );
    serde_json::from_slice::<serde_json::Value>(&o.stdout).expect("stdout stays JSON");
    // At 10 km/h no wheel gets there: no warning.
    let o = tirelab(&["simulate", "--tire", q1, "--speed", "10"]);
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
    // A sweep warns once per wheel, naming the set.
    let o = tirelab(&[
        "sweep", "--tire", q1, "--speeds", "2:15:1", "--format", "csv",
    ]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("warning: q1: wheel RL") && e.contains("warning: q1: wheel RR"),
        "{e}"
    );
    assert_eq!(e.matches("warning").count(), 2, "{e}");
    // The built-in sets never get there.
    let o = tirelab(&["sweep", "--tire", "pneumatic", "--speeds", "6,8"]);
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
}

const LADEN_STUDY: &str = r#"
schema_version = 1
name = "laden"
kind = "parametric"
[base]
tire = "pneumatic"
speeds_kmh = [13]
[[variants]]
name = "unladen"
[[variants]]
name = "laden"
payload_kg = 2000
[[variants]]
name = "solid laden"
tire = "solid"
payload_kg = 2000
"#;

#[test]
fn study_variants_can_carry_a_payload() {
    let dir = tempfile::tempdir().unwrap();
    let study = tirelab::study::Study::from_toml(LADEN_STUDY, dir.path()).unwrap();
    let loads = |i: usize| {
        study.configurations[i]
            .truck
            .equilibrium()
            .unwrap()
            .wheel_loads_n
    };
    assert!(within(loads(0)[0], 8673.0, 0.5, 1e-5), "{:?}", loads(0));
    check_loads("laden", &loads(1), &[24134.0, 22737.0, 3592.0, 2706.0]).unwrap();
    check_loads(
        "laden, mixed",
        &loads(2),
        &[24302.0, 22570.0, 3421.0, 2878.0],
    )
    .unwrap();
    // The whole study runs, and the laden variant's γRMS at 13 km/h is the reference's 3.143
    // (docs/model.md#reference-figures).
    let res = tirelab::study::run::run(&study, &Default::default()).unwrap();
    let laden = &res.configurations[1];
    assert!(
        within(
            laden.gamma_rms_ms2[0],
            3.143,
            GAMMA_ROUNDING_MS2,
            LADEN_MAX_REL
        ),
        "{:?}",
        laden.gamma_rms_ms2
    );
    assert_eq!(
        (res.configurations[0].payload_kg, laden.payload_kg),
        (0.0, 2000.0)
    );
    // A base payload applies to every variant unless a variant overrides it (0 unloads).
    let text = LADEN_STUDY
        .replace("speeds_kmh = [13]", "speeds_kmh = [13]\npayload_kg = 2000")
        .replace("name = \"unladen\"", "name = \"unladen\"\npayload_kg = 0");
    let s = tirelab::study::Study::from_toml(&text, dir.path()).unwrap();
    assert!(s.configurations[0].truck.vehicle.payload.is_none());
    assert_eq!(
        s.configurations[1].truck.vehicle.payload.unwrap().mass_kg,
        2000.0
    );
    // Bad values name the variant's key.
    for (bad, field) in [
        ("payload_kg = -5", "variants[1].payload_kg = -5"),
        ("payload_kg = nan", "variants[1].payload_kg = NaN"),
        ("payload_kg = 1e9", "variants[1].payload_kg = 1000000000"),
    ] {
        let text = LADEN_STUDY.replacen("payload_kg = 2000", bad, 1);
        let f = dir.path().join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let o = tirelab(&["study", "--check", f.to_str().unwrap()]);
        fails(&o, &[field, "payload must be in [0, 10000] kg"]);
    }
}

#[test]
fn stability_on_a_model_file_scales_the_laws_and_refuses_a_mast_it_cannot_place() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("stiff.toml");
    std::fs::write(
        &model,
        "tire = \"pneumatic\"\n[[effects]]\nname = \"stiffness-error\"\nfront_factor = 1.08\nrear_factor = 1.08\n",
    )
    .unwrap();
    let m = model.to_str().unwrap();
    let v = json(&tirelab(&[
        "stability",
        "--model",
        m,
        "--payload-kg",
        "2000",
        "--format",
        "json",
    ]));
    // The library on the same laws scaled by 1.08.
    let mut tires = tirelab::tire::TireSet::builtin("pneumatic").unwrap();
    tires.front.law = tires.front.law.scaled(1.08);
    tires.rear.law = tires.rear.law.scaled(1.08);
    let want = tirelab::statics::stability(&tirelab::vehicle::Vehicle::fd20(), &tires, 2000.0, 3.0)
        .unwrap();
    let got = v["cases"][2]["lateral_tip_deg"].as_f64().unwrap();
    let want = want.case("laden-raised").unwrap().lateral_tip_deg;
    assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    // Stiffer tires: the raised load tips later than on the plain set (12.19°).
    assert!(got > 12.19 + 0.05, "{got}");
    let mast = dir.path().join("mast.toml");
    std::fs::write(
        &mast,
        "tire = \"pneumatic\"\n[[effects]]\nname = \"mast-mode\"\nmass_kg = 300\nfreq_hz = 4\ndamping_ratio = 0.1\nposition_m = 1.0\n",
    )
    .unwrap();
    fails(
        &tirelab(&["stability", "--model", mast.to_str().unwrap()]),
        &["mast-mode", "cannot place it"],
    );
}
