//! Shift studies (docs/model.md#shift, docs/guide/shift.md): `tirelab study studies/shift.toml`
//! prints each design's day and writes `results.json` with the documented names; the day
//! recomposes from its segments by the closed forms of docs/model.md#exposure; the same bytes at
//! any thread count; a rigid seat is the seat base; bad shift input is one line, exit 2.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

fn tirelab(args: &[&str]) -> Output {
    common::bin().args(args).output().unwrap()
}

fn study() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/shift.toml")
}

fn run(file: &Path, out: &Path, extra: &[&str]) -> (String, serde_json::Value) {
    let mut args = vec![
        "study",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    let o = tirelab(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json = std::fs::read_to_string(out.join("results.json")).unwrap();
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        serde_json::from_str(&json).unwrap(),
    )
}

/// The text of `studies/shift-optimise.toml`.
fn shift_optimise() -> String {
    std::fs::read_to_string(study().parent().unwrap().join("shift-optimise.toml")).unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn the_shift_study_prints_each_designs_day_and_its_segments_recompose_it() {
    let d = tempfile::tempdir().unwrap();
    let (stdout, res) = run(&study(), &d.path().join("out"), &["--quiet"]);
    let designs = res["shift"]["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 6);
    // The values the hours count to are stated beside them (Directive 2002/44/EC Art. 3.2).
    assert_eq!(
        res["directive"],
        serde_json::json!({"a8_action_ms2": 0.5, "a8_limit_ms2": 1.15,
            "vdv_action_ms175": 9.1, "vdv_limit_ms175": 21.0})
    );
    for x in designs {
        let name = x["name"].as_str().unwrap();
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("{name} not printed: {stdout}"));
        let a8 = f(&x["a8_ms2"]);
        assert!(line.contains(&format!("A(8) {a8:.3} m/s²")), "{line}");
        assert!(
            line.contains("hours to action") && line.contains("shares:"),
            "{line}"
        );
        // A(8)² = Σ a_w² T / 8 h over the segments, the shares their parts, the VDVs a
        // fourth-power sum (docs/model.md#exposure).
        let segs = x["segments"].as_array().unwrap();
        let energy: f64 = segs
            .iter()
            .map(|s| f(&s["aw_ms2"]).powi(2) * f(&s["hours"]))
            .sum();
        assert!(((energy / 8.0).sqrt() / a8 - 1.0).abs() < 1e-12, "{name}");
        let shares: f64 = segs.iter().map(|s| f(&s["share"])).sum();
        assert!((shares - 1.0).abs() < 1e-12, "{name}: {shares}");
        for s in segs {
            let part = f(&s["aw_ms2"]).powi(2) * f(&s["hours"]) / energy;
            assert!((f(&s["share"]) - part).abs() < 1e-12);
            assert!(line.contains(&format!(
                "{} {:.0} %",
                s["name"].as_str().unwrap(),
                100.0 * f(&s["share"])
            )));
        }
        let vdv4: f64 = segs.iter().map(|s| f(&s["vdv_ms175"]).powi(4)).sum();
        assert!((vdv4.powf(0.25) / f(&x["vdv_day_ms175"]) - 1.0).abs() < 1e-12);
        let hours: f64 = segs.iter().map(|s| f(&s["hours"])).sum();
        assert_eq!(hours, 5.0);
        let to_action = hours * (0.5 / a8).powi(2);
        assert!((f(&x["hours_to_action_h"]) / to_action - 1.0).abs() < 1e-12);
        let to_limit = hours * (1.15 / a8).powi(2);
        assert!((f(&x["hours_to_limit_h"]) / to_limit - 1.0).abs() < 1e-12);
        // Each segment's a_w is its floor speeds' and events' energies over its hours.
        for s in segs {
            let parts: f64 = s["speeds"]
                .as_array()
                .unwrap()
                .iter()
                .chain(s["events"].as_array().unwrap())
                .map(|p| f(&p["aw_ms2"]).powi(2) * f(&p["hours"]))
                .sum();
            assert!(((parts / f(&s["hours"])).sqrt() / f(&s["aw_ms2"]) - 1.0).abs() < 1e-12);
        }
    }
    assert!(res["ranking"]["kendall_tau"].is_number());
    // The design with its own seat is left out of the ranking of tire designs.
    assert_eq!(res["ranking"]["by_a8"].as_array().unwrap().len(), 5);
    assert_eq!(
        res["ranking"]["left_out"],
        serde_json::json!(["tire and seat optimised"])
    );
    for name in [
        "results.json",
        "shift.csv",
        "report.md",
        "a8_by_segment.svg",
    ] {
        assert!(d.path().join("out").join(name).is_file(), "{name}");
    }
}

/// Same inputs and seeds, same bytes, whatever the thread count.
#[test]
fn a_shift_study_gives_the_same_bytes_on_one_thread_and_two() {
    let d = tempfile::tempdir().unwrap();
    let strip = |dir: &Path| {
        let t = std::fs::read_to_string(dir.join("results.json")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&t).unwrap();
        v["timing"] = serde_json::Value::Null;
        v
    };
    let (a, b) = (d.path().join("1"), d.path().join("2"));
    run(&study(), &a, &["--quiet", "--threads", "1"]);
    run(&study(), &b, &["--quiet", "--threads", "2"]);
    assert_eq!(strip(&a), strip(&b));
    // A rerun replaces its own outputs.
    run(&study(), &b, &["--quiet"]);
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(
        std::fs::read(a.join("shift.csv")).unwrap(),
        std::fs::read(b.join("shift.csv")).unwrap()
    );
}

fn edited(dir: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(study()).unwrap();
    assert!(text.contains(from), "{from}");
    // The designs' tire and seat files, where the study finds them.
    let studies = study().parent().unwrap().to_path_buf();
    let text = text
        .replacen(from, to, 1)
        .replace("\"tires/", &format!("\"{}/tires/", studies.display()))
        .replace("\"seats/", &format!("\"{}/seats/", studies.display()));
    let f = dir.join("s.toml");
    std::fs::write(&f, text).unwrap();
    f
}

/// On a rigid seat the seat surface is the seat base: SEAT factors 1 and the surface A(8) the
/// base's. A design with its own (suspension) seat keeps it, and only its seat-base day is the
/// others' kind.
#[test]
fn on_a_rigid_seat_the_day_is_the_seat_bases() {
    let d = tempfile::tempdir().unwrap();
    let file = edited(d.path(), "seat = \"suspension\"", "seat = \"rigid\"");
    let (_, res) = run(&file, &d.path().join("out"), &["--quiet"]);
    let mut own = 0;
    for x in res["shift"]["designs"].as_array().unwrap() {
        if x.get("seat").is_some() {
            own += 1;
            assert!(f(&x["seat_factor"]) < 0.5, "{}", x["name"]);
            continue;
        }
        assert_eq!(f(&x["a8_ms2"]), f(&x["floor_a8_ms2"]));
        assert_eq!(f(&x["seat_factor"]), 1.0);
    }
    assert_eq!(own, 1);
}

#[test]
fn bad_shift_input_is_one_line_naming_the_field() {
    let d = tempfile::tempdir().unwrap();
    for (from, to, want) in [
        (
            "floor = \"yard\"",
            "floor = \"attic\"",
            "shift.segments[2].floor = attic: no such floor",
        ),
        (
            "hours = 0.5",
            "hours = 0.5\nshare = 0.1",
            "shift.segments[2].share = 0.1: give either",
        ),
        (
            "class = \"B\"",
            "class = \"Q\"",
            "shift.floors.yard.class = Q",
        ),
        (
            "seat = \"suspension\"",
            "seat = \"armchair\"",
            "shift.seat = armchair",
        ),
        (
            "per_hour = 8",
            "per_hour = -8",
            "shift.segments[1].events[0].per_hour = -8",
        ),
        (
            "speeds_kmh = [8, 12]",
            "speeds_kmh = [8, 40]",
            "shift.segments[2].speeds_kmh = 40",
        ),
        ("warm_up_s = 5.0", "warm_up_s = 5.0\nwarmup = 1", "warmup"),
        // A design's own seat is resolved like the shift's.
        (
            "seat = \"seats/shift-seat-optimised.toml\"",
            "seat = \"armchair\"",
            "designs[5].seat = armchair",
        ),
        // 3000 crossings an hour, each record several seconds long, take more than the hour.
        (
            "per_hour = 40",
            "per_hour = 3000",
            "take longer than the segment",
        ),
    ] {
        let file = edited(d.path(), from, to);
        let o = tirelab(&[
            "study",
            file.to_str().unwrap(),
            "--out",
            d.path().join("o").to_str().unwrap(),
            "--quiet",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want), "{to}: {err}");
    }
}

/// `studies/shift-optimise.toml` optimises for the very day `studies/shift.toml` evaluates: its
/// `[problem.shift]` is the shift study's `[shift]`, key for key.
#[test]
fn the_shift_optimisation_optimises_the_shift_studys_day() {
    let read = |name: &str| -> toml::Value {
        let p = study().parent().unwrap().join(name);
        toml::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    assert_eq!(
        read("shift-optimise.toml")["problem"]["shift"],
        read("shift.toml")["shift"]
    );
}

/// A shift measure on a Pareto front: `a8_ms2` against the laden-raised lateral tip angle
/// (softer tires shake the driver less and tip sooner), the seat's suspension damper a design
/// variable too. The front trades one for the other, and each front design's exported tire and
/// seat files re-simulate to its reported dose within 5e-4 (the files' numbers are the run's to
/// an ulp; the shift-optimised law's measured 4e-5).
#[test]
fn a_front_of_dose_against_stability_re_simulates_from_its_tire_and_seat_files() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(study()).unwrap();
    let day = &text[text.find("[shift]").unwrap()..text.find("[[designs]]").unwrap()];
    let day = day
        .replace("[shift", "[problem.shift")
        .replace("[[shift.", "[[problem.shift.");
    let file = d.path().join("pareto.toml");
    std::fs::write(
        &file,
        format!(
            r#"schema_version = 1
name = "shift-pareto"
kind = "optimise"
[problem]
tire = "pneumatic"
[problem.design]
family = "linear"
c1_n_per_cm = [3000, 9000]
damping_n_s_per_m = [1000, 2000]
[problem.design.seat]
suspension_damping_n_s_per_m = [150, 1500]
[problem.constraints]
min_stiffness_n_per_cm = 1000
[[problem.objectives]]
name = "dose"
measure = "a8_ms2"
[[problem.objectives]]
name = "lateral_tip"
measure = "lateral_tip_deg"
{day}
[[runs]]
name = "front"
optimiser = "nsga2"
seed = 1
budget = 24
population = 12
"#
        ),
    )
    .unwrap();
    let out = d.path().join("out");
    let (_, res) = run(&file, &out, &["--quiet"]);
    let mut front: Vec<(f64, f64, String, String)> = res["pareto"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                f(&p["objectives"]["dose"]),
                f(&p["objectives"]["lateral_tip"]),
                p["tire_file"].as_str().unwrap().to_string(),
                p["seat_file"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert!(front.len() >= 3, "{front:?}");
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Non-dominated: a higher dose buys a larger tip angle.
    for w in front.windows(2) {
        assert!(w[1].1 > w[0].1, "{front:?}");
    }
    let raw: tirelab::study::optimise::RawOptimiseStudy =
        toml::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let s = tirelab::study::optimise::OptimiseStudy::validate(raw, d.path()).unwrap();
    let p = &s.runs[0].problem;
    for (dose, _, tire, seat) in &front {
        assert!(seat.starts_with("seats/pareto/"), "{seat}");
        let set = tirelab::tire::TireSet::from_file(&out.join(tire)).unwrap();
        let truck = tirelab::Truck::new(p.vehicle.clone(), set).unwrap();
        let mut shift = p.shift.clone().unwrap();
        shift.seat = tirelab::seat::Seat::load(out.join(seat)).unwrap();
        let again = shift.evaluate(&truck, &p.sim).unwrap().a8_ms2;
        assert!(
            (again / dose - 1.0).abs() < 5e-4,
            "{tire}: {again} vs {dose}"
        );
    }
}

/// An exposure objective or measure without a `[problem.shift]` table, or a shift measure given
/// a load case, is one line naming the key (exit 2), not a failure at the first evaluation.
#[test]
fn a_shift_objective_without_a_shift_is_refused_by_name() {
    let text = shift_optimise();
    let no_shift = &text[..text.find("\n[problem.shift]\n").unwrap() + 1];
    let runs = &text[text.find("\n[[runs]]\n").unwrap() + 1..];
    let with_measure = text.replace(
        "objective = \"a8_ms2\"\n",
        "[[problem.objectives]]\nname = \"dose\"\nmeasure = \"a8_ms2\"\nload_case = \"laden\"\n[[problem.objectives]]\nname = \"tip\"\nmeasure = \"lateral_tip_deg\"\n",
    );
    for (body, want) in [
        (
            format!("{no_shift}{runs}"),
            "problem.objective = a8_ms2: a shift objective needs a [problem.shift] table",
        ),
        (with_measure, "load_case = laden: a8_ms2 is the shift's"),
    ] {
        common::check_fails(&body, &[want]);
    }
}

/// Seat variables (`[design.seat]`) that could not act are refused by name at `--check`: without
/// a `[problem.shift]`, with an objective the seat cannot change, or on a seat that has no such
/// parameter.
#[test]
fn seat_variables_that_cannot_act_are_refused_by_name() {
    let text = shift_optimise();
    assert!(text.contains("[runs.design.seat]\n"));
    let mean = text.replace("objective = \"a8_ms2\"\n", "objective = \"mean\"\n");
    let no_shift = format!(
        "{}{}",
        &mean[..mean.find("\n[problem.shift]\n").unwrap() + 1],
        &mean[mean.find("\n[[runs]]\n").unwrap() + 1..]
    );
    for (body, want) in [
        (
            no_shift,
            "runs[1].design.seat: seat variables need a [problem.shift] table",
        ),
        (
            mean,
            "runs[1].design.seat: seat variables change only the driver's day, and objective mean is not a shift's",
        ),
        (
            text.replace("seat = \"suspension\"\n", "seat = \"cushion\"\n"),
            "runs[1].design.seat.suspension_stiffness_n_per_m = cushion: a cushion seat has no such parameter",
        ),
        (
            text.replace(
                "suspension_damping_n_s_per_m = [150, 1500]",
                "suspension_damping_n_s_per_m = [150, 1e9]",
            ),
            "runs[1].design.seat.suspension_damping_n_s_per_m = [150, 1e9]: upper bound must be in",
        ),
    ] {
        common::check_fails(&body, &[want]);
    }
}

/// `studies/shift-optimise.toml`'s tire-and-seat problem (a small budget), with `extra` added to
/// its `[problem]` tables.
fn seat_problem(dir: &Path, extra: &str, budget: usize) -> PathBuf {
    let text = shift_optimise();
    let head = &text[..text.find("\n[[runs]]\n").unwrap() + 1];
    let f = dir.join("seat.toml");
    std::fs::write(
        &f,
        format!(
            "{head}{extra}\n[[runs]]\nname = \"tire-and-seat\"\noptimiser = \"cmaes\"\nseed = 1\nbudget = {budget}\n\n\
             [runs.design.seat]\nsuspension_stiffness_n_per_m = [4000, 20000]\nsuspension_damping_n_s_per_m = [150, 1500]\n"
        ),
    )
    .unwrap();
    f
}

/// A robust run on the day's A(8) with seat variables: each robust sample is the day of the
/// design built under its condition, on the design's own seat, bit for bit (the conditions
/// scale the tires; the seat is built as designed); on the shift's own seat the samples differ,
/// so the seat is carried through the conditions, not dropped.
#[test]
fn a_robust_day_is_the_day_of_each_condition_on_the_designs_seat() {
    use tirelab::design::Design;
    use tirelab::study::optimise::{OptimiseStudy, RawOptimiseStudy};
    let d = tempfile::tempdir().unwrap();
    let file = seat_problem(
        d.path(),
        "[problem.robust]\nsamples = 3\nseed = 1\nstiffness_tolerance = 0.05\ndamping_tolerance = 0.10\nstatistic = \"mean\"\n",
        4,
    );
    // The convex rows alone (Clarabel's projection makes every design feasible at once): the
    // black-box rows need some hundred evaluations to meet, and they are not what is tested.
    let text = std::fs::read_to_string(&file).unwrap();
    let mut kept = String::new();
    for line in text.lines() {
        if ![
            "tip_floor_fraction",
            "max_air_time_s",
            "laden_max_air_time_s",
            "max_peak_force_factor",
        ]
        .iter()
        .any(|k| line.starts_with(&format!("{k} =")))
        {
            kept += line;
            kept.push('\n');
        }
    }
    assert_eq!(text.lines().count(), kept.lines().count() + 4);
    std::fs::write(&file, kept).unwrap();
    let out = d.path().join("out");
    let (_, res) = run(&file, &out, &["--quiet"]);
    let raw: RawOptimiseStudy = toml::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let study = OptimiseStudy::validate(raw, d.path()).unwrap();
    let p = &study.runs[0].problem;
    let sample = p.robust.as_ref().unwrap();
    let rec = &res["recommended"][0];
    let design: Design = serde_json::from_value(rec["design"].clone()).unwrap();
    assert!(!design.seat.is_empty());
    let samples: Vec<f64> = rec["robust"]["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    assert_eq!(samples.len(), 3);
    for (c, want) in sample.conditions.iter().zip(&samples) {
        let built = c.apply(&design);
        assert_eq!(built.seat, design.seat);
        let truck = p.truck(&built);
        let got = p.shift_dose(&truck, &built.seat).unwrap().a8_ms2;
        assert_eq!(got, *want);
        let base = p.shift_dose(&truck, &Default::default()).unwrap().a8_ms2;
        assert!((base - want).abs() > 1e-3 * want, "{base} {want}");
    }
    // The robust objective (the mean) is what the run minimised and reported.
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    assert!((f(&rec["objective"]) - mean).abs() <= 1e-15 * mean);
}

/// A sensitivity analysis of the day's A(8) over tire and seat variables (Morris, 3
/// trajectories over the whole box): the seat's suspension spring and damper are the two most
/// influential variables (μ* above every tire variable's), with every elementary effect positive
/// (a softer, less damped suspension passes less of the 2–8 Hz floor vibration in these ranges:
/// docs/model.md#seat). Were the seat variables not applied, their μ* would be 0.
#[test]
fn a_sensitivity_of_the_day_ranks_the_seat_first() {
    let d = tempfile::tempdir().unwrap();
    let file = seat_problem(d.path(), "", 4);
    let out = d.path().join("sens");
    let o = tirelab(&[
        "sensitivity",
        file.to_str().unwrap(),
        "--method",
        "morris",
        "--trajectories",
        "3",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sensitivity.json")).unwrap())
            .unwrap();
    assert!(
        r["objective"]
            .as_str()
            .unwrap()
            .starts_with("the shift's A(8)"),
        "{}",
        r["objective"]
    );
    let names: Vec<&str> = r["variable_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let m = &r["analysis"]["morris"];
    let mu_star: Vec<f64> = m["mu_star"].as_array().unwrap().iter().map(f).collect();
    let mu: Vec<f64> = m["mu"].as_array().unwrap().iter().map(f).collect();
    let seat: Vec<usize> = (0..names.len())
        .filter(|&i| names[i].starts_with("seat "))
        .collect();
    assert_eq!(seat.len(), 2, "{names:?}");
    let best_tire = (0..names.len())
        .filter(|i| !seat.contains(i))
        .map(|i| mu_star[i])
        .fold(0.0, f64::max);
    for &i in &seat {
        println!(
            "{}: μ* {:.4}, μ {:.4}; best tire μ* {best_tire:.4}",
            names[i], mu_star[i], mu[i]
        );
        assert!(mu_star[i] > best_tire, "{}", names[i]);
        assert_eq!(mu[i], mu_star[i], "{}: an effect of each sign", names[i]);
    }
}
