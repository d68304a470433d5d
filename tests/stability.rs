//! Tilt-table statics and stability (docs/model.md#stability): every reference figure for the
//! three built-in sets and the linear laws, the equations checked by hand on the solver's poses,
//! and the rigid-body limit.
//!
//! Tolerances (docs/testing/tolerances.md): the reference prints angles to 0.01° and loads to
//! 1 N. Every angle tirelab computes rounds to the printed figure (worst 0.0048°, the
//! 100 000 N/cm lateral tip 14.9452° against 14.95°), and every zero-tilt load too (worst
//! 0.49 N), so angles are held to 0.01° (the 0.005° rounding + 0.005° for the reference's own
//! event location; the conventions expect 0.05°) and loads to the 0.5 N rounding + 1e-5
//! relative. The three tip figures the reference corrected near the fold of the equilibrium
//! branch are held at their corrected values, and the earlier ones (0.09–0.16° lower) must fail
//! the same check.

use tirelab::statics::{self, Direction, Stability, Support, TiltPose};
use tirelab::tire::{LoadLaw, TireSet};
use tirelab::vehicle::{Payload, Vehicle};

const ANGLE_TOL_DEG: f64 = 0.01;
/// Loads: the 0.5 N rounding of the printed newton, + this relative margin.
const LOAD_REL: f64 = 1e-5;

fn table(set: &str) -> Stability {
    let tires = TireSet::builtin(set).unwrap();
    statics::stability(&Vehicle::fd20(), &tires, Payload::RATED_KG, 3.0).unwrap()
}

/// `Err` unless `got` is within [`ANGLE_TOL_DEG`] of the reference angle `want`.
fn angle_check(what: &str, got: f64, want: f64) -> Result<(), String> {
    if (got - want).abs() <= ANGLE_TOL_DEG {
        Ok(())
    } else {
        Err(format!(
            "{what}: {got:.4}° against {want}° (tolerance {ANGLE_TOL_DEG}°)"
        ))
    }
}

fn close_deg(what: &str, got: f64, want: f64) {
    angle_check(what, got, want).unwrap();
}

fn raised() -> Vehicle {
    Vehicle::fd20().with_payload(Some(Payload::travel(Payload::RATED_KG).raised(3.0)))
}

#[test]
fn zero_tilt_loads_of_the_pneumatic_truck_match_conv_9() {
    let s = table("pneumatic");
    let want = [
        ("unladen", [8685.0, 7424.0, 9271.0, 8170.0]),
        ("laden-travel", [24314.0, 22847.0, 3468.0, 2542.0]),
        ("laden-raised", [24641.0, 23035.0, 3250.0, 2244.0]),
    ];
    for (name, loads) in want {
        let c = s.case(name).unwrap();
        for (i, (got, want)) in c.loads_n.iter().zip(loads).enumerate() {
            assert!(
                (got - want).abs() <= 0.5 + LOAD_REL * want,
                "{name} wheel {i}: {got:.2} N against {want} N"
            );
        }
    }
    // The loads carry the weight at zero tilt.
    let w = 5420.0 * 9.81;
    let sum: f64 = s.case("laden-raised").unwrap().loads_n.iter().sum();
    assert!((sum - w).abs() < 1e-6 * w);
}

#[test]
fn stability_angles_of_the_built_in_sets_match_conv_9() {
    // (set, lateral lift / tip unladen, lateral lift / tip laden raised, forward tip laden
    // travel / raised) (docs/model.md#stability, the corrected figures).
    type Row = (&'static str, [f64; 2], [f64; 2], [f64; 2]);
    let rows: [Row; 3] = [
        ("pneumatic", [31.28, 33.82], [3.09, 12.19], [16.59, 5.53]),
        ("solid", [30.65, 34.05], [6.27, 13.78], [17.02, 6.02]),
        ("mixed", [29.37, 33.90], [5.59, 13.46], [16.89, 5.88]),
    ];
    for (set, unladen, raised, forward) in rows {
        let s = table(set);
        let u = s.case("unladen").unwrap();
        let r = s.case("laden-raised").unwrap();
        let t = s.case("laden-travel").unwrap();
        assert!(u.forward_tip_deg.is_none());
        for (what, got, want) in [
            ("unladen lateral lift", u.lateral_lift_deg, unladen[0]),
            ("unladen lateral tip", u.lateral_tip_deg, unladen[1]),
            ("raised lateral lift", r.lateral_lift_deg, raised[0]),
            ("raised lateral tip", r.lateral_tip_deg, raised[1]),
            ("travel forward tip", t.forward_tip_deg.unwrap(), forward[0]),
            ("raised forward tip", r.forward_tip_deg.unwrap(), forward[1]),
        ] {
            close_deg(&format!("{set} {what}"), got, want);
        }
    }
}

/// The reference's earlier tip figures near the fold (docs/model.md#stability, "The
/// Corrected figures near the fold"), 0.09–0.16° below the corrected ones, must fail the same
/// angle check: the check can tell a search that stopped short of the fold.
#[test]
fn the_earlier_fold_figures_fail_the_angle_check() {
    for (set, case, earlier) in [
        ("pneumatic", "unladen", 33.73),
        ("solid", "unladen", 33.89),
        ("mixed", "laden-raised", 13.30),
    ] {
        let got = table(set).case(case).unwrap().lateral_tip_deg;
        let e = angle_check(&format!("{set} {case} lateral tip"), got, earlier);
        assert!(e.is_err(), "{set} {case}: {got} passes against {earlier}");
    }
    let got = table("solid").case("laden-travel").unwrap().forward_tip_deg;
    assert!(angle_check("solid forward tip", got.unwrap(), 16.98).is_err());
}

/// The three equations of docs/model.md#stability evaluated by hand on a pose (not by the solver).
fn assert_equations_hold(v: &Vehicle, p: &TiltPose) {
    let body = v.combined();
    let (w, h) = (body.weight_n(), body.cog_height_m.unwrap());
    let (b, a) = (p.tilt.about_x_rad, p.tilt.about_y_rad);
    let (mut sf, mut saf, mut sbf) = (0.0, 0.0, 0.0);
    for (i, wheel) in tirelab::vehicle::Wheel::ALL.iter().enumerate() {
        let (ai, bi) = body.wheel_position_m(*wheel);
        // Kinematics (docs/model.md#vehicle): the deflection follows from the pose.
        let d = -(p.heave_m + ai * p.pitch_rad + bi * p.roll_rad);
        assert!((d - p.deflections_m[i]).abs() < 1e-12);
        sf += p.wheel_loads_n[i];
        saf += ai * p.wheel_loads_n[i];
        sbf += bi * p.wheel_loads_n[i];
    }
    let tol = 1e-7 * w;
    assert!((sf - w * b.cos() * a.cos()).abs() < tol, "ΣF");
    assert!(
        (saf - w * h * (a.sin() - p.pitch_rad * b.cos() * a.cos())).abs() < tol,
        "ΣaF"
    );
    assert!(
        (sbf + w * h * (b.sin() + p.roll_rad * b.cos() * a.cos())).abs() < tol,
        "ΣbF"
    );
}

/// The tip figures near the fold of the equilibrium branch (the ones the reference corrected,
/// docs/model.md#stability), by a path independent of the envelope march: continuation in the
/// tilt itself, then the standing check (>= 3 loaded wheels, none bottomed out, stable:
/// Cholesky of the stiffness minus the pendulum). The truck stands on three wheels one
/// tolerance below the corrected figure, and no pose exists one tolerance above it.
#[test]
fn near_fold_tip_figures_by_an_independent_path() {
    // (set, vehicle, direction of the smaller tip, the corrected reference figure)
    let cases = [
        ("pneumatic", Vehicle::fd20(), Direction::RightUp, 33.82),
        ("solid", Vehicle::fd20(), Direction::RightUp, 34.05),
        ("mixed", raised(), Direction::RightUp, 13.46),
    ];
    for (set, v, dir, reference) in cases {
        let tires = TireSet::builtin(set).unwrap();
        let support = Support::new(&v, &tires).unwrap();
        let below = (reference - ANGLE_TOL_DEG).to_radians();
        let pose = support.pose(dir.tilt(below)).unwrap_or_else(|e| {
            panic!("{set}: no standing pose at {reference} - {ANGLE_TOL_DEG}°: {e}")
        });
        assert_equations_hold(&v, &pose);
        // Three wheels carry it: the one that lifted at the lift angle is off the platform,
        // and the others are loaded.
        assert_eq!(pose.loaded_wheels(), 3, "{set}: {:?}", pose.wheel_loads_n);
        let above = (reference + ANGLE_TOL_DEG).to_radians();
        assert!(
            support.pose(dir.tilt(above)).is_err(),
            "{set}: stands above"
        );
        let e = support.envelope(dir).unwrap();
        assert!(
            below < e.tip_rad && e.tip_rad < above,
            "{set}: {}",
            e.tip_rad.to_degrees()
        );
    }
}

#[test]
fn the_envelope_ends_where_the_second_wheel_lifts_and_equations_hold_there() {
    let tires = TireSet::builtin("pneumatic").unwrap();
    for v in [Vehicle::fd20(), raised()] {
        let s = Support::new(&v, &tires).unwrap();
        for dir in [Direction::LeftUp, Direction::RightUp, Direction::FrontDown] {
            let e = s.envelope(dir).unwrap();
            assert!(e.lift_rad <= e.tip_rad);
            assert!(e.lift_wheel.is_some());
            let p = e.tip_pose;
            assert_equations_hold(&v, &p);
            // At the tip the third wheel's load has run out (within the event resolution).
            let third_min = p
                .wheel_loads_n
                .iter()
                .copied()
                .filter(|&f| f > 0.0)
                .fold(f64::INFINITY, f64::min);
            assert!(
                third_min < 1e-3 * s.weight_n,
                "{dir:?}: {:?}",
                p.wheel_loads_n
            );
            // Past the tip no standing pose exists.
            let past = dir.tilt(e.tip_rad + 0.02f64.to_radians());
            assert!(s.pose(past).is_err(), "{dir:?}");
            // Just before the lift angle all four wheels carry load.
            let before = s.pose(dir.tilt(e.lift_rad - 0.02f64.to_radians())).unwrap();
            assert_eq!(before.loaded_wheels(), 4);
            assert_equations_hold(&v, &before);
        }
    }
}

fn linear(k_n_per_cm: f64) -> TireSet {
    let mut t = TireSet::builtin("pneumatic").unwrap();
    t.name = format!("lin {k_n_per_cm}");
    t.front.law = LoadLaw::linear_n_per_cm(k_n_per_cm);
    t.rear.law = LoadLaw::linear_n_per_cm(k_n_per_cm);
    t
}

fn raised_angles(k_n_per_cm: f64) -> (f64, f64) {
    let s = statics::stability(&Vehicle::fd20(), &linear(k_n_per_cm), 2000.0, 3.0).unwrap();
    let r = s.case("laden-raised").unwrap();
    (r.lateral_tip_deg, r.forward_tip_deg.unwrap())
}

#[test]
fn linear_laws_match_conv_9() {
    for (k, lateral, forward) in [
        (3000.0, 5.24, 3.31),
        (6000.0, 10.65, 5.08),
        (100_000.0, 14.95, 6.58),
    ] {
        let (l, f) = raised_angles(k);
        close_deg(&format!("lin {k} raised lateral tip"), l, lateral);
        close_deg(&format!("lin {k} raised forward tip"), f, forward);
    }
}

#[test]
fn at_1500_n_per_cm_the_raised_load_has_no_equilibrium_and_the_error_is_clean() {
    let err = statics::stability(&Vehicle::fd20(), &linear(1500.0), 2000.0, 3.0).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    let msg = err.to_string();
    assert!(msg.starts_with("no static equilibrium"), "{msg}");
    // No tire bottoms out: the truck carries its weight but falls over (the reference says "the
    // tire bottoms out", docs/model.md#stability; the front deflection is 17 cm of a 34 cm radius).
    assert!(msg.contains("falls over"), "{msg}");
    // In travel the same truck stands, 16.8 cm deep on its front tires.
    let travel = Vehicle::fd20().with_payload(Some(Payload::travel(2000.0)));
    let p = Support::new(&travel, &linear(1500.0))
        .unwrap()
        .level()
        .unwrap();
    assert!(p.deflections_m[0] > 0.15 && p.deflections_m[0] < 0.34);
    // A law that really cannot carry the load: the tire bottoms out.
    let err = statics::stability(&Vehicle::fd20(), &linear(200.0), 0.0, 3.0).unwrap_err();
    assert!(err.to_string().contains("bottoms out"), "{err}");
    assert_eq!(err.exit_code(), 2);
}

/// The rigid-body tip angle (rad), closed form: the CoG's distance to the support line it
/// crosses, along the tilt's direction, over its height (atan). Lateral: the line through the
/// two wheels on one side, at the CoG's station; forward: the front axle.
fn rigid_tip_rad(v: &Vehicle) -> (f64, f64) {
    let body = v.combined();
    let h = body.cog_height_m.unwrap();
    let x = body.cog_behind_front_axle_m / body.wheelbase_m;
    let y = body.cog_left_of_centre_m;
    let side = |front_half: f64, rear_half: f64| front_half + x * (rear_half - front_half);
    let left = side(0.5 * body.front_track_m, 0.5 * body.rear_track_m) - y;
    let right = side(0.5 * body.front_track_m, 0.5 * body.rear_track_m) + y;
    (
        (left.min(right) / h).atan(),
        (body.cog_behind_front_axle_m / h).atan(),
    )
}

#[test]
fn stiff_tires_approach_the_rigid_body_tip_from_below_monotonically() {
    let (rigid_lat, rigid_fwd) = rigid_tip_rad(&raised());
    let (rigid_lat, rigid_fwd) = (rigid_lat.to_degrees(), rigid_fwd.to_degrees());
    // 15.197° and 6.675° for the laden-raised FD20.
    assert!((rigid_lat - 15.197).abs() < 0.001 && (rigid_fwd - 6.675).abs() < 0.001);
    let mut prev = (0.0, 0.0);
    for k in [3000.0, 6000.0, 20_000.0, 100_000.0, 1e6, 1e7, 1e8] {
        let (l, f) = raised_angles(k);
        assert!(l > prev.0 && f > prev.1, "not monotone at {k} N/cm");
        assert!(
            l < rigid_lat && f < rigid_fwd,
            "above the rigid limit at {k} N/cm"
        );
        prev = (l, f);
    }
    // The deficit is the lean on the tires, O(1/k): at 1e8 N/cm it is below 0.001°.
    assert!(
        rigid_lat - prev.0 < 1e-3 && rigid_fwd - prev.1 < 1e-3,
        "{prev:?}"
    );
    // And ten times stiffer tires lean about ten times less.
    let (l6, _) = raised_angles(1e6);
    let (l7, _) = raised_angles(1e7);
    let ratio = (rigid_lat - l6) / (rigid_lat - l7);
    assert!((8.0..12.0).contains(&ratio), "{ratio}");
}

#[test]
fn stability_table_json_has_the_issue_fields() {
    let s = table("mixed");
    let v: serde_json::Value = serde_json::to_value(&s).unwrap();
    assert_eq!(v["tire"], "mixed");
    let cases = v["cases"].as_array().unwrap();
    let names: Vec<&str> = cases.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["unladen", "laden-travel", "laden-raised"]);
    let mut keys: Vec<&str> = cases[2]
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "forward_tip_deg",
            "lateral_lift_deg",
            "lateral_tip_deg",
            "loads_n",
            "name"
        ]
    );
    // Unladen: no forward figure.
    assert!(cases[0].get("forward_tip_deg").is_none());
    assert_eq!(cases[0]["loads_n"].as_array().unwrap().len(), 4);
}

#[test]
fn zero_payload_gives_the_unladen_case_only_and_bad_values_are_named() {
    let tires = TireSet::builtin("pneumatic").unwrap();
    let s = statics::stability(&Vehicle::fd20(), &tires, 0.0, 3.0).unwrap();
    assert_eq!(s.cases.len(), 1);
    for (kg, lift, field) in [
        (f64::NAN, 3.0, "payload_kg"),
        (-1.0, 3.0, "payload_kg"),
        (1e6, 3.0, "payload_kg"),
        (2000.0, -0.5, "lift_m"),
        (2000.0, f64::INFINITY, "lift_m"),
    ] {
        let e = statics::stability(&Vehicle::fd20(), &tires, kg, lift).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().starts_with(field), "{e}");
    }
    // A vehicle without a CoG height has no stability figures.
    let mut v = Vehicle::fd20();
    v.cog_height_m = None;
    let e = statics::stability(&v, &tires, 0.0, 3.0).unwrap_err();
    assert!(e.to_string().contains("cog_height_m"), "{e}");
}

#[test]
fn the_vehicle_payload_lends_its_geometry() {
    // A load carried 0.2 m right of the centre line: the truck tips onto its right wheels
    // (left side up) earlier than with a centred load; the file's mass is replaced.
    let tires = TireSet::builtin("pneumatic").unwrap();
    let centred = statics::stability(&Vehicle::fd20(), &tires, 2000.0, 3.0).unwrap();
    let mut p = Payload::travel(1.0);
    p.left_of_centre_m = -0.2;
    let v = Vehicle::fd20().with_payload(Some(p));
    let off = statics::stability(&v, &tires, 2000.0, 3.0).unwrap();
    let tip = |s: &Stability| s.case("laden-raised").unwrap().lateral_tip_deg;
    assert!(
        tip(&off) < tip(&centred) - 1.0,
        "{} vs {}",
        tip(&off),
        tip(&centred)
    );
}

#[test]
fn any_law_in_a_wide_box_gives_figures_below_the_rigid_limit_or_a_clean_error() {
    // A deterministic grid over softening and hardening cubics (N/cm, N/cm², N/cm³), the kind
    // of law an optimiser proposes: never a panic or a hang; figures ordered and bounded.
    let (rigid_lat, rigid_fwd) = rigid_tip_rad(&raised());
    let mut ok = 0;
    let mut errors = 0;
    for c1 in [1500.0, 4000.0, 8000.0, 12000.0] {
        for c2 in [-3000.0, -1000.0, 0.0, 2000.0] {
            for c3 in [-400.0, 0.0, 800.0] {
                let mut t = TireSet::builtin("pneumatic").unwrap();
                t.front.law = LoadLaw::from_cm(c1, c2, c3);
                t.rear.law = LoadLaw::from_cm(c1, c2, c3);
                match statics::stability(&Vehicle::fd20(), &t, 2000.0, 3.0) {
                    Ok(s) => {
                        ok += 1;
                        for c in &s.cases {
                            assert!(
                                0.0 <= c.lateral_lift_deg
                                    && c.lateral_lift_deg <= c.lateral_tip_deg
                            );
                            assert!(c.lateral_tip_deg < 60.0);
                        }
                        let r = s.case("laden-raised").unwrap();
                        assert!(r.lateral_tip_deg < rigid_lat.to_degrees());
                        assert!(r.forward_tip_deg.unwrap() < rigid_fwd.to_degrees());
                    }
                    Err(e) => {
                        errors += 1;
                        assert_eq!(e.exit_code(), 2, "{e}");
                        assert!(e.to_string().starts_with("no static equilibrium"), "{e}");
                    }
                }
            }
        }
    }
    assert!(ok > 20 && errors > 0, "{ok} standing, {errors} not");
}
