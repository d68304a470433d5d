//! The figures a study's description quotes of tirelab runs, computed here with the library and
//! found in the description as printed (`common::assert_printed`: the value rounded to the
//! decimals the text prints), so that the test fails when either the code or the text drifts.
//! The settings a description states (its limits, speeds, budgets) are inputs, not checked here.
//!
//! * `studies/envelope.toml`: the pneumatic truck's figures that justify each limit (static
//!   deflections, stiffness, overload, capacity, tip angles, air times, peak forces), from the
//!   sweeps of the three built-in sets, unladen and with the rated 2000 kg in travel, over the
//!   study's 2–15 km/h;
//! * `studies/tire-sets.toml`: the critical speeds and the solid/mixed ratio, from the same
//!   unladen sweeps;
//! * `studies/same-tangent-stiffness.toml`: where the laws' stiffness reaches zero and where the
//!   1.0 cm law bottoms out.
//!
//! The "Reading the result" paragraphs of `same-static-point.toml` and
//! `same-tangent-stiffness.toml` are asserted by `tests/softening.rs`; those of the two
//! softening-vs-hardening studies, whose runs take minutes, by the ignored tests at the end
//! (`cargo test --release --test descriptions -- --ignored`).

use std::path::Path;
use std::sync::OnceLock;

use tirelab::constraints::min_stiffness_n_per_cm;
use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::SimParams;
use tirelab::statics;
use tirelab::tire::{LoadLaw, TireSet};
use tirelab::truck::{default_speeds, sweep_batch, SweepResult, Truck};
use tirelab::vehicle::{Payload, Vehicle, Wheel};

mod common;
use common::{assert_printed, one_line};

const SETS: [&str; 3] = ["pneumatic", "solid", "mixed"];

/// A study file's `description`, on one line.
fn description(study: &str) -> String {
    let text = std::fs::read_to_string(Path::new("studies").join(study)).unwrap();
    let v: toml::Value = toml::from_str(&text).unwrap();
    one_line(v["description"].as_str().unwrap())
}

/// `text` holds `phrase` (built from computed figures in the text's format).
fn says(text: &str, phrase: &str) {
    assert!(
        text.contains(phrase),
        "the description does not say `{phrase}`:\n{text}"
    );
}

fn truck(set: &str, payload_kg: f64) -> Truck {
    let v = Vehicle::fd20().with_payload(statics::payload_of(&Vehicle::fd20(), payload_kg));
    Truck::new(v, TireSet::builtin(set).unwrap()).unwrap()
}

/// The sweeps of each built-in set (SETS order), unladen then laden (the rated load in
/// travel), over 2–15 km/h with the default settings: one batch, shared by the tests.
fn sweeps() -> &'static [[SweepResult; 2]] {
    static SWEEPS: OnceLock<Vec<[SweepResult; 2]>> = OnceLock::new();
    SWEEPS.get_or_init(|| {
        let trucks: Vec<Truck> = SETS
            .iter()
            .flat_map(|s| [truck(s, 0.0), truck(s, Payload::RATED_KG)])
            .collect();
        let mut all = sweep_batch(
            &trucks,
            &default_speeds(),
            &SimParams::default(),
            &GammaRmsSettings::default(),
        )
        .unwrap()
        .into_iter();
        SETS.iter()
            .map(|_| [all.next().unwrap(), all.next().unwrap()])
            .collect()
    })
}

/// The wheel with the largest value, and the value (the first wheel on a tie).
fn largest(v: [f64; 4]) -> (&'static str, f64) {
    let i = (0..4).fold(0, |b, i| if v[i] > v[b] { i } else { b });
    (Wheel::ALL[i].label(), v[i])
}

/// The longest time a wheel spends in the air over a sweep: wheel, seconds, speed.
fn longest_air(s: &SweepResult) -> (&'static str, f64, f64) {
    let mut best = ("", f64::NEG_INFINITY, 0.0);
    for r in &s.runs {
        let (w, t) = largest(r.air_time_s.unwrap());
        if t > best.1 {
            best = (w, t, r.speed_kmh);
        }
    }
    best
}

/// The largest peak contact force over both load cases against the largest static load that
/// wheel carries in them (the rule of `max_peak_force_factor`, src/constraints/envelope.rs):
/// ratio, wheel, case, peak (N), static load (N).
fn peak_force(s: &[SweepResult; 2]) -> (f64, &'static str, &'static str, f64, f64) {
    let design = [0, 1, 2, 3]
        .map(|i| s[0].equilibrium.wheel_loads_n[i].max(s[1].equilibrium.wheel_loads_n[i]));
    let mut best = (f64::NEG_INFINITY, "", "", 0.0, 0.0);
    for (case, sw) in ["unladen", "laden"].into_iter().zip(s) {
        for r in &sw.runs {
            let peak = r.peak_force_n.unwrap();
            for i in 0..4 {
                if peak[i] / design[i] > best.0 {
                    best = (
                        peak[i] / design[i],
                        Wheel::ALL[i].label(),
                        case,
                        peak[i],
                        design[i],
                    );
                }
            }
        }
    }
    best
}

#[test]
fn the_envelope_limits_quote_the_pneumatic_truck() {
    let text = description("envelope.toml");
    let study: toml::Value =
        toml::from_str(&std::fs::read_to_string("studies/envelope.toml").unwrap()).unwrap();
    let limits = &study["problem"]["constraints"];
    let [unladen, laden] = &sweeps()[0];
    let pneumatic = TireSet::builtin("pneumatic").unwrap();

    // Static deflections at the truck's own equilibrium: the largest wheel, unladen and laden.
    let (w, z) = largest(unladen.equilibrium.deflections_m);
    says(&text, &format!("{w} {:.3} cm", z * 100.0));
    assert_printed(&text, "unladen static deflection", z * 100.0, "1.448");
    let (w, z) = largest(laden.equilibrium.deflections_m);
    says(&text, &format!("{w} {:.3} cm", z * 100.0));
    assert_printed(&text, "laden static deflection", z * 100.0, "2.998");

    // The lowest stiffness of either law on 0–4 cm is G2's at z = 0, and the floor is half of it.
    let range = limits["stiffness_range_cm"].as_float().unwrap();
    let front = min_stiffness_n_per_cm(&pneumatic.front.law.cm_coefficients(), range);
    let rear = min_stiffness_n_per_cm(&pneumatic.rear.law.cm_coefficients(), range);
    assert!(rear.0 < front.0 && rear.1 == 0.0, "{front:?} {rear:?}");
    says(&text, &format!("G2 at z = 0: {:.0} N/cm", rear.0));
    assert_eq!(
        limits["min_stiffness_n_per_cm"].as_integer().unwrap() as f64,
        (rear.0 / 2.0).round()
    );

    // The laden overload: the flat-ground force at FL's peak deflection against its static load.
    let (w, zmax) = largest(laden.max_deflection_m());
    assert_eq!(w, "FL");
    let fl = laden.equilibrium.wheel_loads_n[0];
    let g1 = pneumatic.front.contact();
    assert_printed(&text, "laden overload", g1.flat_force_n(zmax) / fl, "1.54");
    says(
        &text,
        &format!("(FL, flat-ground law at its {:.2} cm peak", zmax * 100.0),
    );
    // The capacity rule: G1 carries 1.8 × the rated-load static FL load (the front axle's most
    // loaded wheel) on flat ground, P_b(1) F(z) = 1.8 W.
    let factor = limits["capacity_factor"].as_float().unwrap();
    let z = pneumatic
        .front
        .law
        .deflection_at_load_m(factor * fl / g1.flat_factor, 0.2)
        .unwrap();
    says(
        &text,
        &format!(
            "G1 carries {factor} × its laden load at {:.2} cm",
            z * 100.0
        ),
    );

    // Laden-raised tip angles (2000 kg at 3.0 m).
    let st = statics::stability(&Vehicle::fd20(), &pneumatic, Payload::RATED_KG, 3.0).unwrap();
    let raised = st.case("laden-raised").unwrap();
    says(
        &text,
        &format!(
            "({:.2}° and {:.2}°",
            raised.lateral_tip_deg,
            raised.forward_tip_deg.unwrap()
        ),
    );

    // The longest time in the air, unladen and laden.
    let (w, t, v) = longest_air(unladen);
    says(
        &text,
        &format!("pneumatic worst: {w} {t:.3} s at {v} km/h, slightly above the limit)"),
    );
    let limit = limits["max_air_time_s"].as_float().unwrap();
    assert!(t > limit && t < 1.05 * limit, "{t} against {limit}");
    let (w, t, v) = longest_air(laden);
    says(
        &text,
        &format!("pneumatic worst: {w} {t:.3} s at {v} km/h;"),
    );
    // The laden rear wheels' static loads.
    let rear = 0.5 * (laden.equilibrium.wheel_loads_n[2] + laden.equilibrium.wheel_loads_n[3]);
    says(&text, &format!("carry ~{:.0} kN", rear / 1000.0));

    // Peak tire forces.
    let (r, w, case, peak, design) = peak_force(&sweeps()[0]);
    says(
        &text,
        &format!(
            "reaches {r:.2} ({w} {case}, {:.1} kN against {:.1} kN)",
            peak / 1000.0,
            design / 1000.0
        ),
    );
    let (solid, mixed) = (peak_force(&sweeps()[1]).0, peak_force(&sweeps()[2]).0);
    says(&text, &format!("solid {solid:.2}, mixed {mixed:.2}."));
    let limit = limits["max_peak_force_factor"].as_float().unwrap();
    assert!(r < limit && mixed < limit && solid > limit);
}

#[test]
fn the_tire_sets_notes_quote_the_model() {
    let text = description("tire-sets.toml");
    let s = sweeps();
    let critical: Vec<String> = s
        .iter()
        .map(|c| format!("{}", c[0].critical_speed_kmh))
        .collect();
    says(
        &text,
        &format!("critical speeds of {} km/h", critical.join(" / ")),
    );
    let at = |c: &[SweepResult; 2], v: f64| {
        c[0].gamma_rms_ms2[c[0].speeds_kmh.iter().position(|&x| x == v).unwrap()]
    };
    let ratio = at(&s[1], 12.0) / at(&s[2], 12.0);
    says(
        &text,
        &format!("a solid/mixed ratio of {ratio:.2} rather than 1.7 at 12 km/h"),
    );
    // "mixed is best on the mean, not at every speed".
    let mean = |i: usize| s[i][0].mean_gamma_rms_ms2;
    assert!(mean(2) < mean(0) && mean(2) < mean(1));
    let everywhere = (0..s[2][0].runs.len())
        .all(|j| (0..2).all(|i| s[2][0].gamma_rms_ms2[j] < s[i][0].gamma_rms_ms2[j]));
    assert!(!everywhere);
    says(&text, "mixed is best on the mean, not at every speed");
}

/// The §V-1-3-2 law through (z_s, 8500 N) with 6000 N/cm there.
fn same_tangent(zs_cm: f64) -> LoadLaw {
    let c2 = (6000.0 * zs_cm - 8500.0) / (zs_cm * zs_cm);
    LoadLaw::from_cm(6000.0 - 2.0 * c2 * zs_cm, c2, 0.0)
}

#[test]
fn the_same_tangent_stiffness_range_quotes_its_laws() {
    let text = description("same-tangent-stiffness.toml");
    // Where k(z) reaches zero (cm), within the 4 cm working range below z_s = 1.2 cm only.
    let zero = |zs: f64| {
        same_tangent(zs)
            .first_nonpositive_stiffness_m(0.2)
            .map(|z| z * 100.0)
            .unwrap()
    };
    assert!(zero(1.2) > 4.0 && zero(1.1) < 4.0);
    says(&text, "Below z_s = 1.2 cm the law's stiffness reaches zero");
    says(&text, &format!("(1.1 cm: at {:.1} cm)", zero(1.1)));
    says(
        &text,
        &format!("at z_s = 1.0 cm it does so at {:.1} cm", zero(1.0)),
    );
    // The 1.0 cm law on all four wheels: the first speed of the sweep whose run fails, and
    // the wheel that bottoms out there.
    let mut set = TireSet::builtin("pneumatic").unwrap();
    set.front.law = same_tangent(1.0);
    set.rear.law = same_tangent(1.0);
    let t = Truck::new(Vehicle::fd20(), set).unwrap();
    let (p, g) = (SimParams::default(), GammaRmsSettings::default());
    let (v, e) = default_speeds()
        .into_iter()
        .find_map(|v| t.sweep(&[v], &p, &g).err().map(|e| (v, e.to_string())))
        .expect("a speed where the 1.0 cm law fails");
    let wheel = Wheel::ALL
        .iter()
        .map(|w| w.label())
        .find(|w| e.contains(&format!("wheel {w}: centre reached the ground")))
        .unwrap_or_else(|| panic!("not a bottoming out: {e}"));
    says(
        &text,
        &format!("the truck bottoms out ({wheel} at {v} km/h)"),
    );
}

/// Run a shipped study with the binary into a temporary folder; its `results.json` and folder.
fn run_study(name: &str) -> (serde_json::Value, tempfile::TempDir) {
    let d = tempfile::tempdir().unwrap();
    let o = common::tirelab(&[
        "study",
        &format!("studies/{name}"),
        "--quiet",
        "--out",
        d.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = serde_json::from_str(&std::fs::read_to_string(d.path().join("results.json")).unwrap())
        .unwrap();
    (r, d)
}

fn group<'a>(r: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    r["groups"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["name"] == name)
        .unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
#[ignore = "minutes: the twelve optimisation runs of studies/softening-vs-hardening.toml"]
fn the_softening_vs_hardening_reading_is_its_result() {
    let text = description("softening-vs-hardening.toml");
    let (r, _d) = run_study("softening-vs-hardening.toml");
    let (lin, soft, hard) = (
        group(&r, "linear"),
        group(&r, "softening"),
        group(&r, "hardening"),
    );
    says(
        &text,
        &format!(
            "hypervolume ({:.3}, against softening {:.3} and linear {:.3})",
            f(&hard["hypervolume"]),
            f(&soft["hypervolume"]),
            f(&lin["hypervolume"])
        ),
    );
    says(
        &text,
        &format!(
            "{} of the {} designs of the union front (softening {}, linear {})",
            hard["in_study_front"],
            r["pareto"].as_array().unwrap().len(),
            soft["in_study_front"],
            lin["in_study_front"]
        ),
    );
    let ideal = |g: &serde_json::Value, k: &str| f(&g["ideal"][k]);
    says(
        &text,
        &format!(
            "the best unladen comfort ({:.3} against {:.3} m/s²)",
            ideal(hard, "unladen"),
            ideal(soft, "unladen")
        ),
    );
    // The only designs above the other families' largest tip.
    let others = ideal(soft, "lateral_tip").max(ideal(lin, "lateral_tip"));
    says(
        &text,
        &format!(
            "only designs above {others:.2}° (to {:.2}°)",
            ideal(hard, "lateral_tip")
        ),
    );
    says(
        &text,
        &format!(
            "the best laden comfort ({:.3} against {:.3})",
            ideal(soft, "laden"),
            ideal(hard, "laden")
        ),
    );
    let dominates = |g: &serde_json::Value, other: &str| {
        let d = g["dominates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|d| d["group"] == other)
            .unwrap();
        format!("{} of {other}'s {} front designs", d["count"], d["of"])
    };
    says(
        &text,
        &format!("hardening dominates {}", dominates(hard, "softening")),
    );
    let s6 = dominates(soft, "hardening");
    says(
        &text,
        &format!("softening {}", s6.trim_end_matches(" front designs")),
    );
}

#[test]
#[ignore = "minutes: the six optimisation runs of studies/softening-vs-hardening-envelope.toml"]
fn the_softening_vs_hardening_envelope_reading_is_its_result() {
    let text = description("softening-vs-hardening-envelope.toml");
    let (r, d) = run_study("softening-vs-hardening-envelope.toml");
    for fam in ["linear", "softening"] {
        assert_eq!(group(&r, fam)["feasible_evaluations"], 0, "{fam}");
    }
    says(
        &text,
        "no linear or softening law is feasible in 640 evaluations",
    );
    // The shortest unladen FR air time of any evaluation of each family, from the journals.
    let shortest = |fam: &str| {
        let mut m = f64::INFINITY;
        for run in ["nsga2", "parego"] {
            let j = std::fs::read_to_string(d.path().join(format!("journals/{fam}-{run}.jsonl")))
                .unwrap();
            for line in j.lines() {
                let e: serde_json::Value = serde_json::from_str(line).unwrap();
                for c in e["constraints"].as_array().into_iter().flatten() {
                    if c["name"] == "air_time_unladen_FR" {
                        m = m.min(f(&c["value"]));
                    }
                }
            }
        }
        m
    };
    let (s, l, h) = (
        shortest("softening"),
        shortest("linear"),
        shortest("hardening"),
    );
    assert!(s > 0.10 && l > 0.10);
    says(
        &text,
        &format!("(shortest {s:.3} s softening, {l:.3} s linear; hardening {h:.3} s)"),
    );
    let front = r["pareto"].as_array().unwrap();
    assert_eq!(group(&r, "hardening")["in_study_front"], front.len());
    says(
        &text,
        &format!("The hardening front has {} designs", front.len()),
    );
    // Its best weighted comfort, 0.5 unladen + 0.5 laden (the envelope's objective).
    let weighted = |p: &serde_json::Value| {
        0.5 * f(&p["objectives"]["unladen"]) + 0.5 * f(&p["objectives"]["laden"])
    };
    let best = front
        .iter()
        .min_by(|a, b| weighted(a).total_cmp(&weighted(b)))
        .unwrap();
    says(
        &text,
        &format!(
            "best weighted comfort is {:.3} m/s² ({:.3} unladen, {:.3} laden)",
            weighted(best),
            f(&best["objectives"]["unladen"]),
            f(&best["objectives"]["laden"])
        ),
    );
}

#[test]
fn the_readme_picture_is_the_default_sweep_plot() {
    // README.md shows docs/sweep.svg as the plot of its quick start's `sweep --plot sweep.svg`
    // (docs/guide/first-sweep.md says the same): the picture is that run's, byte for byte.
    let readme = std::fs::read_to_string("README.md").unwrap();
    assert!(readme.contains("(docs/sweep.svg)") && readme.contains("sweep --plot sweep.svg"));
    let d = tempfile::tempdir().unwrap();
    let svg = d.path().join("sweep.svg");
    let o = common::tirelab(&["sweep", "--plot", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::read(&svg).unwrap() == std::fs::read("docs/sweep.svg").unwrap(),
        "docs/sweep.svg is not what `tirelab sweep --plot sweep.svg` draws: regenerate it"
    );
}
