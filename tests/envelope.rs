//! The operating envelope of optimisation studies: every exported tire file of every
//! optimisation study, re-simulated from the file alone, satisfies its study's constraints at
//! its own equilibria (unladen and laden) and stays inside its certified range; bad envelope
//! keys are one-line errors naming the key; `sweep` warns when a run leaves a tire's certified
//! range.

mod common;
use common::{check_fails, tirelab};

use std::path::Path;

use tirelab::constraints::envelope::certified_range_cm;
use tirelab::constraints::min_stiffness_n_per_cm;
use tirelab::criteria::GammaRmsSettings;
use tirelab::objective::ObjectiveKind;
use tirelab::study::optimise::{OptimiseStudy, RawOptimiseStudy};
use tirelab::tire::TireSet;
use tirelab::truck::Truck;
use tirelab::vehicle::Payload;

/// A study file of `studies/` with every run's budget cut to `budget` (CI time).
fn small_copy(name: &str, budget: i64, dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(Path::new("studies").join(name)).unwrap();
    let mut v: toml::Value = toml::from_str(&text).unwrap();
    for r in v["runs"].as_array_mut().unwrap() {
        r["budget"] = toml::Value::Integer(budget);
    }
    let f = dir.join(name);
    std::fs::write(&f, toml::to_string(&v).unwrap()).unwrap();
    f
}

/// Largest of the two wheels of each axle.
fn axles(v: [f64; 4]) -> [f64; 2] {
    [v[0].max(v[1]), v[2].max(v[3])]
}

/// Re-simulate every recommended design of a finished study (and every Pareto design of a
/// multi-objective one) from its tire file and check every constraint of its run there;
/// returns the number of designs checked.
fn recheck(study_file: &Path, out: &Path) -> usize {
    let text = std::fs::read_to_string(study_file).unwrap();
    let raw: RawOptimiseStudy = toml::from_str(&text).unwrap();
    let study = OptimiseStudy::validate(raw, Path::new("studies")).unwrap();
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    // The recommended design of every run, and (multi-objective studies) every Pareto design,
    // which names its run.
    let recs = res["recommended"].as_array().unwrap();
    let front = res["pareto"].as_array().map(Vec::as_slice).unwrap_or(&[]);
    // The designs of the fronts per group that are not on the study's front: exported too.
    let groups: Vec<&serde_json::Value> = res["groups"]
        .as_array()
        .map(Vec::as_slice)
        .unwrap_or(&[])
        .iter()
        .flat_map(|g| g["pareto"].as_array().unwrap())
        .filter(|d| d["in_study_front"] == false)
        .collect();
    let entries = recs
        .iter()
        .map(|r| (r, r["name"].as_str().unwrap(), true))
        .chain(front.iter().map(|d| (d, d["run"].as_str().unwrap(), false)))
        .chain(
            groups
                .into_iter()
                .map(|d| (d, d["run"].as_str().unwrap(), false)),
        );
    let tol = 1e-4;
    for (rec, run_name, recommended) in entries {
        let name = rec["name"].as_str().unwrap();
        let file = out.join(rec["tire_file"].as_str().unwrap());
        // A group's design lists no constraints (the study front's and the recommended do);
        // it is re-checked below all the same.
        if rec.get("in_study_front").is_none() {
            for c in rec["constraints"].as_array().unwrap() {
                for k in ["name", "value", "limit", "active", "margin"] {
                    assert!(c.get(k).is_some(), "{name}: constraint without {k}");
                }
            }
        }
        let run = study.runs.iter().find(|r| r.name == run_name).unwrap();
        let p = &run.problem;
        if recommended {
            assert!(rec["mean_gamma_rms_ms2"].as_f64().unwrap() > 0.0);
            assert!(rec["evaluations"].as_u64().unwrap() > 0);
            assert_eq!(rec["feasible"], true, "{name}");
            // Laden comfort is reported whenever the design carries the rated load (always
            // when a load case or the capacity asks for it).
            let laden_mean = rec["laden_mean_gamma_rms_ms2"].as_f64();
            if p.load_cases.iter().any(|l| l.payload_kg > 0.0) || p.constraints.capacity.is_some() {
                assert!(laden_mean.unwrap() > 0.0, "{name}");
            }
        }
        let c = &p.constraints;
        let set = TireSet::from_file(&file).unwrap();
        let laws = [
            set.front.law.cm_coefficients(),
            set.rear.law.cm_coefficients(),
        ];
        let range = [
            set.front
                .certified_range_cm
                .expect("certified range exported"),
            set.rear
                .certified_range_cm
                .expect("certified range exported"),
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
            Truck::new(v, set.clone())
                .unwrap()
                .with_effects(p.effects.clone())
        };
        for a in 0..2 {
            // The exported range is certified: k ≥ k_min on it, and it covers the prior range.
            let kmin = c.min_stiffness_n_per_cm;
            assert!(
                min_stiffness_n_per_cm(&laws[a], range[a]).0 >= kmin * (1.0 - 1e-6),
                "{name}: k < k_min inside the certified range"
            );
            assert!((certified_range_cm(&laws[a], kmin) - range[a]).abs() < 1e-6);
            assert!(range[a] >= c.stiffness_range_cm - 1e-9, "{name}");
        }
        // Static deflections at the design's own equilibria.
        let eq0 = truck(0.0).equilibrium().unwrap();
        let d0 = axles(eq0.deflections_m).map(|d| d * 100.0);
        for d in d0.iter().filter(|_| !c.design_load_fixed) {
            if let Some(m) = c.max_static_deflection_cm {
                assert!(*d <= m * (1.0 + tol), "{name}: unladen {d} > {m}");
            }
            if let Some(m) = c.min_static_deflection_cm {
                assert!(*d >= m * (1.0 - tol), "{name}: unladen {d} < {m}");
            }
        }
        let mut laden: Vec<f64> = p
            .load_cases
            .iter()
            .map(|l| l.payload_kg)
            .filter(|&m| m > 0.0)
            .collect();
        if c.capacity.is_some() {
            laden.push(Payload::RATED_KG);
        }
        for &kg in &laden {
            let eq = truck(kg)
                .equilibrium()
                .unwrap_or_else(|e| panic!("{name}: no equilibrium with {kg} kg: {e}"));
            if let Some(m) = c.laden_max_static_deflection_cm {
                for d in axles(eq.deflections_m) {
                    assert!(d * 100.0 <= m * (1.0 + tol), "{name}: laden {d} > {m}");
                }
            }
            if let (Some(cap), true) = (&c.capacity, kg == Payload::RATED_KG) {
                let w = axles(eq.wheel_loads_n);
                for a in 0..2 {
                    let law = if a == 0 { set.front.law } else { set.rear.law };
                    let z = law
                        .deflection_at_load_m(cap.factor * w[a] / pb[a], 0.2)
                        .expect("carries the capacity load")
                        * 100.0;
                    assert!(z <= cap.deflection_cm * (1.0 + tol), "{name}: capacity {z}");
                    assert!(
                        min_stiffness_n_per_cm(&laws[a], z).0 > 0.0,
                        "{name}: not monotone up to the capacity load"
                    );
                }
            }
        }
        // Every load case's sweep stays inside the certified range (with the margin), and
        // within the contact-loss limits.
        if p.objective != ObjectiveKind::En13059 {
            let margin = c.working_range_margin_cm.unwrap_or(0.0);
            // The peak force is held against each wheel's largest static load in the cases.
            let design_load = p
                .load_cases
                .iter()
                .map(|l| l.payload_kg)
                .chain(laden.iter().copied())
                .map(|kg| truck(kg).equilibrium().unwrap().wheel_loads_n)
                .fold([0.0f64; 4], |m, w| [0, 1, 2, 3].map(|i| m[i].max(w[i])));
            for lc in &p.load_cases {
                let s = truck(lc.payload_kg)
                    .sweep(&p.speeds_kmh, &p.sim, &GammaRmsSettings::default())
                    .unwrap();
                for r in &s.runs {
                    if let Some(f) = c.max_peak_force_factor {
                        let peak = r.peak_force_n.expect("contact statistics on");
                        for i in 0..4 {
                            assert!(
                                peak[i] <= f * design_load[i] * (1.0 + tol),
                                "{name} {}: peak {} N at {} km/h over {f} x {} N",
                                lc.name,
                                peak[i],
                                r.speed_kmh,
                                design_load[i]
                            );
                        }
                    }
                    let reach = axles(r.max_deflection_m).map(|d| d * 100.0);
                    for a in 0..2 {
                        assert!(
                            reach[a] + margin <= range[a] * (1.0 + tol),
                            "{name} {}: {} cm at {} km/h leaves the certified {} cm",
                            lc.name,
                            reach[a],
                            r.speed_kmh,
                            range[a]
                        );
                    }
                    let limit = if lc.payload_kg > 0.0 {
                        c.laden_max_air_time_s
                    } else {
                        c.max_air_time_s
                    };
                    if let Some(limit) = limit {
                        let air = r.air_time_s.expect("contact statistics on");
                        assert!(air.iter().all(|&t| t <= limit + 1e-9), "{name}: {air:?}");
                    }
                }
            }
        }
        if let Some([lat, fwd]) = c.tip_floor_deg {
            let s = tirelab::statics::stability(&p.vehicle, &set, Payload::RATED_KG, 3.0).unwrap();
            let r = s.case("laden-raised").unwrap();
            assert!(r.lateral_tip_deg >= lat * (1.0 - 1e-6), "{name}: {r:?}");
            assert!(
                r.forward_tip_deg.unwrap() >= fwd * (1.0 - 1e-6),
                "{name}: {r:?}"
            );
            // The reported table is the statics' own.
            if recommended {
                let rep = &rec["stability"];
                assert_eq!(rep.as_array().unwrap().len(), 3);
            }
        }
    }
    recs.len() + front.len()
}

#[test]
fn every_exported_tire_of_every_optimisation_study_holds_its_envelope() {
    let d = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for (name, budget) in [
        ("envelope.toml", 30),
        ("optimise-cubic-split.toml", 24),
        ("softening-vs-hardening.toml", 24),
        ("softening-vs-hardening-envelope.toml", 24),
        ("same-static-point.toml", 12),
        ("optimiser-benchmark.toml", 6),
        ("robust.toml", 30),
    ] {
        let f = small_copy(name, budget, d.path());
        let out = d.path().join(name.trim_end_matches(".toml"));
        let o = tirelab(&[
            "study",
            f.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let n = recheck(&f, &out);
        assert!(n > 0, "{name}: no recommended design to check");
        checked += n;
    }
    assert!(checked >= 6, "{checked}");
}

fn base() -> String {
    std::fs::read_to_string("studies/envelope.toml").unwrap()
}

#[test]
fn bad_envelope_keys_are_one_line_errors_naming_the_key() {
    let b = base();
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.toml");
    std::fs::write(&f, &b).unwrap();
    assert!(tirelab(&["study", "--check", f.to_str().unwrap()])
        .status
        .success());
    let sub = |from: &str, to: &str| {
        assert!(b.contains(from), "{from}");
        b.replacen(from, to, 1)
    };
    check_fails(
        &sub("capacity_factor = 1.8", "capacity_factr = 1.8"),
        &["capacity_factr"],
    );
    check_fails(
        &sub("capacity_deflection_cm = 5.0\n", ""),
        &["capacity_factor", "capacity_deflection_cm"],
    );
    check_fails(
        &sub("capacity_factor = 1.8", "capacity_factor = 0.5"),
        &["capacity_factor", "0.5", "must be in [1, 5]"],
    );
    check_fails(
        &sub("tip_floor_fraction = 0.95", "tip_floor_fraction = 1.5"),
        &["tip_floor_fraction", "1.5"],
    );
    check_fails(
        &sub(
            "tip_floor_fraction = 0.95",
            "tip_floor_fraction = 0.95\nmin_lateral_tip_deg = 10",
        ),
        &["tip_floor_fraction", "min_lateral_tip_deg"],
    );
    check_fails(
        &sub("tip_floor_fraction = 0.95", "min_forward_tip_deg = 95"),
        &["min_forward_tip_deg", "95"],
    );
    check_fails(
        &sub("max_peak_force_factor = 2.6", "max_peak_force_factor = 0.9"),
        &["max_peak_force_factor", "0.9", "must be in [1, 10]"],
    );
    check_fails(
        &sub(
            "max_peak_force_factor = 2.6",
            "max_peak_force_factor = \"high\"",
        ),
        &["max_peak_force_factor"],
    );
    check_fails(
        &sub("max_air_time_s = 0.10\n", ""),
        &["laden_max_air_time_s", "max_air_time_s"],
    );
    check_fails(
        &sub(
            "working_range_margin_cm = 0.5",
            "working_range_margin_cm = -1",
        ),
        &["working_range_margin_cm", "-1"],
    );
    check_fails(
        &sub("payload_kg = 2000", "payload_kg = -5"),
        &["problem.load_cases[1].payload_kg", "-5"],
    );
    check_fails(
        &sub("name = \"laden\"", "name = \"unladen\""),
        &["problem.load_cases[1].name", "duplicate"],
    );
    check_fails(
        &sub("weight = 0.5", "weight = -1"),
        &["problem.load_cases[0].weight", "-1"],
    );
    check_fails(
        &b.replace("weight = 0.5", "weight = 0"),
        &["weight", "not all be zero"],
    );
    check_fails(
        &sub(
            "payload_kg = 2000\nweight = 0.5\n",
            "payload_kg = 2000\nweight = 0.5\nmass = 3\n",
        ),
        &["mass"],
    );
    // A laden limit without a laden case or a capacity.
    let unladen_only = b
        .replace(
            "[[problem.load_cases]]\nname = \"laden\"\npayload_kg = 2000\nweight = 0.5\n",
            "",
        )
        .replace("capacity_factor = 1.8\n", "")
        .replace("capacity_deflection_cm = 5.0\n", "");
    check_fails(
        &unladen_only,
        &["laden_max_static_deflection_cm", "laden load case"],
    );
}

#[test]
fn sweep_warns_when_a_run_leaves_the_certified_range_and_bad_ranges_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let spec = TireSet::builtin("pneumatic").unwrap().to_toml();
    // The pneumatic truck's wheels reach ~2.4–3.1 cm over the obstacle unladen.
    let narrow = spec.replacen("[front]\n", "[front]\ncertified_range_cm = 1.0\n", 1);
    assert!(narrow.contains("certified_range_cm = 1.0"), "{narrow}");
    let f = d.path().join("narrow.toml");
    std::fs::write(&f, &narrow).unwrap();
    let o = tirelab(&["sweep", "--tire", f.to_str().unwrap(), "--speeds", "10"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("warning") && e.contains("beyond its certified range of 1 cm"),
        "{e}"
    );
    // A wide range: no warning.
    let wide = narrow.replace("certified_range_cm = 1.0", "certified_range_cm = 8.0");
    std::fs::write(&f, &wide).unwrap();
    let o = tirelab(&["sweep", "--tire", f.to_str().unwrap(), "--speeds", "10"]);
    assert!(o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("certified"));
    let bad = narrow.replace("certified_range_cm = 1.0", "certified_range_cm = -2.0");
    std::fs::write(&f, &bad).unwrap();
    let o = tirelab(&["sweep", "--tire", f.to_str().unwrap(), "--speeds", "10"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("certified_range_cm") && e.contains("-2"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
}
