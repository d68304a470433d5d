//! Softening vs hardening [R §V-1-3]: the report's two framings as the report
//! states them, and the split of a law's gain into static stiffness and curvature.
//!
//! * §V-1-3-2 (`studies/same-tangent-stiffness.toml`): F(z_s) = 8500 N, F'(z_s) = 6000 N/cm,
//!   z_s free. The study file's laws are the closed form, and its mean γRMS reproduces the five
//!   figures computed when this comparison was specified (2.015 at 1.1 cm, 2.233 at 1.2, 2.376 at
//!   1.5, 2.290 at 1.9, 2.259 at 2.0).
//! * §V-1-3-1: the softening optimum through (1.5 cm, 8500 N) with k ≥ 1000 N/cm over 0–4 cm is
//!   the corner 6743.6 z − 717.9 z² (1.4874 m/s², the specified figure), and the linear law with
//!   its tangent stiffness at the static point (4533 N/cm as specified) gives 1.4899.
//! * The tangent-linear set of `tirelab tire linearise` / `Truck::tangent_linear_tires`.
//!
//! Every figure of the two study files' "Reading the result" paragraphs is asserted here as the
//! description prints it (`common::assert_printed`: rounded to the printed decimals, and found in
//! the text), so that the test fails when the code or the text drifts.

use std::path::Path;
use std::process::Output;

use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::SimParams;
use tirelab::tire::{LoadLaw, TireSet};
use tirelab::truck::{default_speeds, Truck};
use tirelab::vehicle::Vehicle;

mod common;
use common::{assert_printed, one_line};

/// A study file's `description`, on one line.
fn description(study: &str) -> String {
    let text = std::fs::read_to_string(Path::new("studies").join(study)).unwrap();
    let v: toml::Value = toml::from_str(&text).unwrap();
    one_line(v["description"].as_str().unwrap())
}

fn tirelab(args: &[&str]) -> Output {
    common::bin().args(args).output().unwrap()
}

/// The pneumatic set (G1/G2 shape factors, C = 1600 N s/m) with `law` on all four wheels.
fn set_with(law: LoadLaw) -> TireSet {
    let mut s = TireSet::builtin("pneumatic").unwrap();
    s.front.law = law;
    s.rear.law = law;
    s
}

fn truck(set: TireSet) -> Truck {
    Truck::new(Vehicle::fd20(), set).unwrap()
}

fn mean(set: TireSet) -> f64 {
    truck(set)
        .sweep(
            &default_speeds(),
            &SimParams::default(),
            &GammaRmsSettings::default(),
        )
        .unwrap()
        .mean_gamma_rms_ms2
}

/// The §V-1-3-2 law through (z_s, 8500 N) with 6000 N/cm there: (c1 N/cm, c2 N/cm²).
fn same_tangent(zs_cm: f64) -> (f64, f64) {
    let c2 = (6000.0 * zs_cm - 8500.0) / (zs_cm * zs_cm);
    (6000.0 - 2.0 * c2 * zs_cm, c2)
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got / want - 1.0).abs() < tol,
        "{what}: {got} against {want} (tolerance {tol})"
    );
}

#[test]
fn the_new_study_files_validate() {
    for f in [
        "same-tangent-stiffness.toml",
        "same-static-point.toml",
        "softening-vs-hardening.toml",
        "softening-vs-hardening-envelope.toml",
    ] {
        let p = Path::new("studies").join(f);
        let o = tirelab(&["study", "--check", p.to_str().unwrap()]);
        assert!(
            o.status.success(),
            "{f}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn the_same_tangent_stiffness_curve_reproduces_its_reading() {
    let d = tempfile::tempdir().unwrap();
    let o = tirelab(&[
        "study",
        "studies/same-tangent-stiffness.toml",
        "--out",
        d.path().to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("results.json")).unwrap())
            .unwrap();
    let configs = res["configurations"].as_array().unwrap();
    let by_name = |n: &str| {
        configs
            .iter()
            .find(|c| c["name"] == n)
            .unwrap_or_else(|| panic!("no configuration {n}"))
    };
    // Every z_s variant is the closed form: F(z_s) = 8500 N and F'(z_s) = 6000 N/cm.
    let text = std::fs::read_to_string("studies/same-tangent-stiffness.toml").unwrap();
    let study: toml::Value = toml::from_str(&text).unwrap();
    let mut n = 0;
    for v in study["variants"].as_array().unwrap() {
        let name = v["name"].as_str().unwrap();
        let Some(zs) = name.strip_prefix("zs ") else {
            continue;
        };
        let zs: f64 = zs.parse().unwrap();
        let law = &v["law"];
        let (c1, c2) = (
            law["c1_n_per_cm"].as_float().unwrap(),
            law["c2_n_per_cm2"].as_float().unwrap(),
        );
        // The static point where the stiffness is 6000 N/cm is the variant's z_s (to the
        // digits of its name), and the law carries 8500 N there.
        let z = (6000.0 - c1) / (2.0 * c2);
        assert!((z - zs).abs() < 5e-5, "{name}: z_s {z}");
        assert!((c1 * z + c2 * z * z - 8500.0).abs() < 1e-3, "{name}");
        // (Two conditions fix a quadratic through the origin: this is the closed form.)
        assert_eq!(c2 < 0.0, zs < 8500.0 / 6000.0, "{name}: family");
        n += 1;
    }
    assert!(n >= 10, "{n} z_s variants");
    let mean_of = |n: &str| by_name(n)["mean_gamma_rms_ms2"].as_f64().unwrap();
    let reading = description("same-tangent-stiffness.toml");
    for (zs, want) in [
        ("zs 1.1", "2.015"),
        ("zs 1.2", "2.233"),
        ("zs 1.5", "2.376"),
        ("zs 1.9", "2.290"),
        ("zs 2.0", "2.259"),
    ] {
        assert_printed(&reading, zs, mean_of(zs), want);
        let cm = zs.trim_start_matches("zs ");
        assert!(
            reading.contains(&format!("{want} ({cm}")),
            "{zs}: {reading}"
        );
    }
    // The linear boundary (z_s = 1.4167 cm) is chapter 5's lin 6000 (2.373,
    // docs/model.md#reference-figures).
    assert_printed(&reading, "lin 6000", mean_of("lin 6000"), "2.373");
    assert!(reading.contains("6000 z gives 2.373"));
    // The softest law with k(4 cm) = 1000 N/cm: 7 z_s² − 65 z_s + 68 = 0 (k(4) = c1 + 8 c2 with
    // the closed form), the variant the study runs.
    let softest = (65.0 - (65.0f64 * 65.0 - 4.0 * 7.0 * 68.0).sqrt()) / 14.0;
    let (c1, c2) = same_tangent(softest);
    assert!((c1 + 8.0 * c2 - 1000.0).abs() < 1e-9);
    assert_printed(&reading, "softest z_s", softest, "1.2017");
    assert_printed(&reading, "zs 1.2017", mean_of("zs 1.2017"), "2.235");
    assert!(reading.contains("(z_s = 1.2017 cm, 2.235)"));
    // Both sides of the boundary gain: the curve peaks near z_s = 1.5 cm, and the hardening
    // end (2.0 cm) is within 1.1 % of the floor-limited softening law (1.2017 cm).
    let soft = mean_of("zs 1.2017");
    let hard = mean_of("zs 2.0");
    assert!(soft < mean_of("lin 6000") && hard < mean_of("lin 6000"));
    assert!(mean_of("zs 1.5") > mean_of("zs 1.4") && mean_of("zs 1.5") > mean_of("zs 1.6"));
    assert!((hard / soft - 1.0).abs() < 0.011, "{soft} {hard}");
    assert!(reading.contains("within 1.1 %"));
}

#[test]
fn the_same_static_point_winner_gains_through_its_static_stiffness() {
    // The corner of §V-1-3-1 with k ≥ 1000 N/cm over 0–4 cm: F(1.5) = 8500 and k(4) = 1000.
    let c2: f64 = (1000.0 - 8500.0 / 1.5) / (8.0 - 1.5);
    let c1: f64 = 8500.0 / 1.5 - 1.5 * c2;
    assert!((c1 - 6743.59).abs() < 0.01 && (c2 + 717.95).abs() < 0.01);
    let reading = description("same-static-point.toml");
    assert!(
        reading.contains(&format!("{c1:.0} z − {:.0} z²", -c2)),
        "{reading}"
    );
    let winner = set_with(LoadLaw::from_cm(c1, c2, 0.0));
    let j = mean(winner.clone());
    assert_printed(&reading, "softening winner", j, "1.4874");
    // The linear law through the same static point (5667 N/cm), the hardening family's optimum.
    let through = mean(set_with(LoadLaw::linear_n_per_cm(8500.0 / 1.5)));
    assert_printed(
        &reading,
        "linear through (1.5 cm, 8500 N)",
        through,
        "2.229",
    );
    assert!(reading.contains(&format!("the linear {:.0} z ({through:.3})", 8500.0 / 1.5)));
    // The tangent-linear law as first specified, 4533 N/cm on all four wheels.
    let issue = mean(set_with(LoadLaw::linear_n_per_cm(4533.0)));
    assert_printed(&reading, "linear 4533 N/cm", issue, "1.4899");
    assert!(reading.contains("4533 N/cm on all four wheels 1.4899"));
    // Per axle at the most loaded wheel's own static deflection (FL 1.5421, RL 1.6775 cm).
    let t = truck(winner.clone());
    let (lin, z) = t.tangent_linear_tires().unwrap();
    assert!((z[0] * 100.0 - 1.5421).abs() < 1e-3 && (z[1] * 100.0 - 1.6775).abs() < 1e-3);
    let k = [
        lin.front.law.cm_coefficients(),
        lin.rear.law.cm_coefficients(),
    ];
    // `tirelab tire linearise` of the winner: its front / rear tangent stiffnesses.
    assert!(reading.contains(&format!(
        "`tirelab tire linearise`: {:.0} / {:.0} N/cm",
        k[0][0], k[1][0]
    )));
    close(
        k[0][0],
        c1 + 2.0 * c2 * z[0] * 100.0,
        1e-12,
        "front tangent",
    );
    close(k[1][0], c1 + 2.0 * c2 * z[1] * 100.0, 1e-12, "rear tangent");
    assert!(k.iter().all(|k| k[1] == 0.0 && k[2] == 0.0));
    assert_eq!(lin.front.damping_n_s_per_m, winner.front.damping_n_s_per_m);
    assert_eq!(lin.front.lower_shape, winner.front.lower_shape);
    let per_axle = mean(lin);
    assert_printed(&reading, "tangent-linear per axle", per_axle, "1.4784");
    assert!(reading.contains("N/cm) gives 1.4784"));
    // The gain over the linear law through the static point is almost all static stiffness:
    // the curvature changes the mean by under 1 % of the gain (either linear counterpart).
    let gain = through - j;
    assert!(gain > 0.7);
    assert!((issue - j).abs() < 0.01 * gain && (per_axle - j).abs() < 0.013 * gain);
}

#[test]
fn the_same_tangent_stiffness_winners_gain_through_their_curvature() {
    // §V-1-3-2: the linear reference is 6000 N/cm (the boundary); the winners' tangent-linear
    // sets are close to it, so the gain is the curvature's.
    let boundary = mean(set_with(LoadLaw::linear_n_per_cm(6000.0)));
    let reading = description("same-tangent-stiffness.toml");
    let mut tangent = vec![];
    for (zs, law_mean) in [(1.2017, "2.235"), (2.0, "2.259")] {
        let (c1, c2) = same_tangent(zs);
        let set = set_with(LoadLaw::from_cm(c1, c2, 0.0));
        let j = mean(set.clone());
        assert_printed(&reading, "winner", j, law_mean);
        let (lin, _) = truck(set).tangent_linear_tires().unwrap();
        let jl = mean(lin);
        tangent.push(jl);
        let gain = boundary - j;
        assert!(gain > 0.1, "{zs}: {gain}");
        // The curvature's share (tangent-linear against the law) is ≥ 70 % of the gain.
        assert!(jl - j >= 0.7 * gain, "{zs}: {jl} {j} {boundary}");
    }
    assert_printed(
        &reading,
        "tangent-linear of z_s = 1.2017",
        tangent[0],
        "2.338",
    );
    assert_printed(&reading, "tangent-linear of z_s = 2.0", tangent[1], "2.391");
    assert!(reading.contains("their tangent-linear sets give 2.338 and 2.391"));
}

#[test]
fn the_same_static_point_study_finds_the_corner() {
    // The study's own optimisation (CMA-ES, seed 1; seconds): the reading's winners are its
    // recommended laws, not only the closed-form corner above.
    let d = tempfile::tempdir().unwrap();
    let o = tirelab(&[
        "study",
        "studies/same-static-point.toml",
        "--out",
        d.path().to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("results.json")).unwrap())
            .unwrap();
    let reading = description("same-static-point.toml");
    let run = |n: &str| {
        let r = res["recommended"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["name"] == n)
            .unwrap_or_else(|| panic!("no run {n}"));
        let set = TireSet::from_file(&d.path().join(r["tire_file"].as_str().unwrap())).unwrap();
        (
            r["mean_gamma_rms_ms2"].as_f64().unwrap(),
            set.front.law.cm_coefficients(),
        )
    };
    let (soft, law) = run("softening");
    assert_printed(&reading, "softening optimum", soft, "1.4874");
    assert!(reading.contains(&format!(
        "softening 1.4874 m/s² at the corner {:.0} z − {:.0} z²",
        law[0], -law[1]
    )));
    let (hard, law) = run("hardening");
    assert!(
        law[1].abs() < 1e-3,
        "hardening ends on its linear boundary: {law:?}"
    );
    assert!(reading.contains(&format!("the linear {:.0} z ({hard:.3})", law[0])));
}

#[test]
fn linearise_prints_the_tangent_linear_set_and_rejects_bad_input() {
    let d = tempfile::tempdir().unwrap();
    let o = tirelab(&["tire", "linearise", "pneumatic"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = d.path().join("lin.toml");
    std::fs::write(&f, &o.stdout).unwrap();
    let set = TireSet::from_file(&f).unwrap();
    // G1 (FL, most loaded front wheel, 1.256 cm, docs/model.md#reference-figures) and G2 (RL, 1.448
    // cm).
    let pn = TireSet::builtin("pneumatic").unwrap();
    let (want, _) = truck(pn).tangent_linear_tires().unwrap();
    assert_eq!(set.front.law, want.front.law);
    assert_eq!(set.rear.law, want.rear.law);
    close(
        set.front.law.cm_coefficients()[0],
        5788.0 + 2.0 * 1024.0 * 1.256 - 3.0 * 86.0 * 1.256 * 1.256,
        2e-4,
        "G1 tangent",
    );
    // Laden, the front axle's static point moves to ≈ 3 cm.
    let laden = tirelab(&["tire", "linearise", "pneumatic", "--payload-kg", "2000"]);
    assert!(laden.status.success());
    assert_ne!(laden.stdout, o.stdout);
    let bad = tirelab(&["tire", "linearise", "nope"]);
    assert_eq!(bad.status.code(), Some(2));
    let e = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("nope"), "{e}");
}
