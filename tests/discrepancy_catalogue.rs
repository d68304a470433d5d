//! Proof of the discrepancy workflow on generated data: every catalogue effect, at two
//! magnitudes, with 0.05 m/s² sensor noise, 1 % speed jitter and two runs per speed, is named
//! and the held-out γRMS gap shrinks by at least 70 %; data with no hidden effect gets no name.
//! The seeds are the first ones tried (one per case), not tuned.
//!
//! Every fitted parameter is also held against the truth that generated the data: the truth
//! inside its reported 95 % interval (value ± 1.96 σ), the value off its box, and the interval
//! narrower than a stated fraction of the parameter's calibration box ([`max_width`]). The
//! measured values and widths: docs/testing/effects.md.

use tirelab::discrepancy::forms::Form;
use tirelab::discrepancy::measured::MeasuredSet;
use tirelab::discrepancy::synth::{synth, SynthSpec};
use tirelab::discrepancy::uncertainty::{ParamValue, SIGMA_SCALE};
use tirelab::discrepancy::{run, Options};
use tirelab::effects::{params, Effect, Effects};

fn case(effects: &[&str], seed: u64, traces: bool) -> tirelab::discrepancy::Outcome {
    case_with_forms(effects, vec![], seed, traces)
}

fn case_with_forms(
    effects: &[&str],
    forms: Vec<Form>,
    seed: u64,
    traces: bool,
) -> tirelab::discrepancy::Outcome {
    let d = tempfile::tempdir().unwrap();
    let spec = SynthSpec {
        tire: "pneumatic".into(),
        effects: Effects(
            effects
                .iter()
                .filter(|e| **e != "none")
                .map(|e| Effect::parse(e, "effect").unwrap())
                .collect(),
        ),
        noise_ms2: 0.05,
        seed,
        speeds_kmh: (2..=15).map(f64::from).collect(),
        runs_per_speed: 2,
        speed_jitter: 0.01,
        traces,
        sample_rate_hz: 1000.0,
        forms,
        coloured_noise: None,
    };
    synth(&spec, d.path()).unwrap();
    let set = MeasuredSet::load(d.path()).unwrap();
    run(
        &set,
        &Options {
            use_traces: traces,
            ..Default::default()
        },
    )
    .unwrap()
}

/// Largest width of a 95 % interval, as a fraction of the parameter's calibration box
/// (docs/model.md#effects). Measured widest over the cases of this file: 9 % (the bent law's
/// rear slope) for the parameters of the default, 15 % for the lateral sensor offset, which acts
/// through the roll term only, the weakest in the seat signal, and 27 % for the damping law's
/// curvature, whose front/rear split is the least identifiable part of the law
/// (docs/testing/effects.md, docs/lab/discrepancy-catalogue.md). Those widths were measured before every σ was widened by
/// the scale calibrated on the prior's sets ([`SIGMA_SCALE`]); the limits widen with it. A fit
/// that has lost a parameter spans its box.
fn max_width(param: &str) -> f64 {
    SIGMA_SCALE
        * match param {
            "dy_m" => 0.25,
            "front_curv" | "rear_curv" => 0.4,
            _ => 0.15,
        }
}

/// Every reported parameter belongs to a hidden effect, is off its box, its interval holds the
/// generating truth and is narrower than [`max_width`] of its calibration box; every hidden
/// effect has its parameters reported. The error names each parameter that fails.
fn truth_check(intervals: &[(String, ParamValue)], hidden: &[&str]) -> Result<(), String> {
    let truths: Vec<Effect> = hidden
        .iter()
        .map(|h| Effect::parse(h, "effect").unwrap())
        .collect();
    let mut bad = vec![];
    for (e, p) in intervals {
        let Some(t) = truths.iter().find(|t| &t.name == e) else {
            bad.push(format!("{e}.{}: not a hidden effect", p.name));
            continue;
        };
        let truth = t.get(&p.name);
        let b = params(e)
            .unwrap()
            .iter()
            .find(|b| b.name == p.name)
            .unwrap();
        let width = (p.hi - p.lo) / (b.hi - b.lo);
        if p.on_bound
            || !(p.lo..=p.hi).contains(&truth)
            || width.is_nan()
            || width > max_width(&p.name)
        {
            bad.push(format!(
                "{e}.{} = {} [{}, {}] (truth {truth}, width {:.1} % of the box, on_bound {})",
                p.name,
                p.value,
                p.lo,
                p.hi,
                100.0 * width,
                p.on_bound
            ));
        }
    }
    for t in &truths {
        if !intervals.iter().any(|(e, _)| e == &t.name) {
            bad.push(format!("{}: no interval reported", t.name));
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(bad.join("; "))
    }
}

fn assert_truth(o: &tirelab::discrepancy::Outcome, hidden: &[&str]) {
    if let Err(e) = truth_check(&o.intervals, hidden) {
        panic!("fitted values against the truth: {e} ({})", o.verdict);
    }
}

/// The truth check fails where it should: a truth outside the interval, an interval too wide,
/// a value on its box, a parameter of an effect not hidden. The intervals are those measured
/// for the first mast case (docs/testing/effects.md).
#[test]
fn the_truth_check_fails_when_the_fit_is_wrong() {
    let iv = |name: &str, value: f64, sigma: f64| ParamValue {
        name: name.into(),
        value,
        sigma,
        lo: value - 1.96 * sigma,
        hi: value + 1.96 * sigma,
        on_bound: false,
        widened: false,
    };
    let fitted = vec![
        ("mast-mode".to_string(), iv("mass_kg", 297.06, 3.756)),
        ("mast-mode".to_string(), iv("freq_hz", 5.983, 0.0391)),
        ("mast-mode".to_string(), iv("damping_ratio", 0.0986, 0.0053)),
        ("mast-mode".to_string(), iv("position_m", 1.3066, 0.00759)),
    ];
    let truth = "mast-mode:mass_kg=300,freq_hz=6,damping_ratio=0.1,position_m=1.3";
    truth_check(&fitted, &[truth]).unwrap();
    // The truth moved by 3 σ of the mass.
    let e = truth_check(
        &fitted,
        &["mast-mode:mass_kg=308,freq_hz=6,damping_ratio=0.1,position_m=1.3"],
    )
    .unwrap_err();
    assert!(e.contains("mass_kg") && !e.contains("freq_hz"), "{e}");
    // An interval over a quarter of the frequency's box (the limit: 0.15 × the σ scale, 23 %).
    let mut wide = fitted.clone();
    wide[1].1 = iv("freq_hz", 6.0, 0.9);
    assert!(truth_check(&wide, &[truth])
        .unwrap_err()
        .contains("freq_hz"));
    let mut held = fitted.clone();
    held[2].1.on_bound = true;
    assert!(truth_check(&held, &[truth])
        .unwrap_err()
        .contains("damping_ratio"));
    assert!(truth_check(&fitted, &["stiffness-error:front_factor=1.08"])
        .unwrap_err()
        .contains("not a hidden effect"));
}

fn named(hidden: &str, seed: u64) -> tirelab::discrepancy::Outcome {
    let o = case(&[hidden], seed, true);
    let name = hidden.split(':').next().unwrap();
    assert_eq!(
        o.named_effect.as_deref(),
        Some(name),
        "{hidden}: {}",
        o.verdict
    );
    assert!(
        o.second_effect.is_none(),
        "{hidden}: spurious second effect: {}",
        o.verdict
    );
    assert!(
        o.gap_after <= 0.3 * o.gap_before,
        "{hidden}: held-out gap {} -> {}",
        o.gap_before,
        o.gap_after
    );
    assert_truth(&o, &[hidden]);
    o
}

/// Whether the damping law's quadratic form was tried and adopted.
fn quadratic_adopted(o: &tirelab::discrepancy::Outcome) -> bool {
    let c = o
        .ranking
        .iter()
        .find(|c| c.name == "speed-dependent-damping")
        .expect("the damping is a candidate");
    c.form
        .as_ref()
        .expect("its flexible form was tried")
        .adopted
}

/// A straight damping line keeps its straight form: the quadratic terms do not pay on the
/// held-out speeds.
#[test]
fn speed_dependent_damping() {
    for (hidden, seed) in [
        (
            "speed-dependent-damping:front_c10=1300,front_slope=-80,rear_c10=1250,rear_slope=-40",
            21,
        ),
        (
            "speed-dependent-damping:front_c10=1000,front_slope=-150,rear_c10=1000,rear_slope=-120",
            22,
        ),
    ] {
        let o = named(hidden, seed);
        assert!(!quadratic_adopted(&o), "{hidden}: bent: {:?}", o.effects);
    }
}

/// A damping law bent like Table II-8 (steeper at high speed in front) is named first and
/// fitted in its quadratic form, with both bends of the right sign, and the held-out gap
/// shrinks by at least 70 %; every fitted value holds its truth (the rear bend the loosest:
/// 10.7 ± 8.2 for 10, the front/rear split of the law is the least identifiable part of it, see
/// docs/lab/discrepancy-catalogue.md). Not asserted: that it is named alone.
#[test]
fn speed_dependent_damping_bent() {
    let hidden = "speed-dependent-damping:front_c10=1300,front_slope=-80,rear_c10=1250,rear_slope=-40,front_curv=-15,rear_curv=10";
    let o = case(&[hidden], 44, true);
    assert_eq!(
        o.named_effect.as_deref(),
        Some("speed-dependent-damping"),
        "{}",
        o.verdict
    );
    assert!(o.gap_after <= 0.3 * o.gap_before, "{}", o.verdict);
    assert!(quadratic_adopted(&o), "{}", o.verdict);
    let e = o.effects.find("speed-dependent-damping").unwrap();
    assert!(e.get("front_curv") < -5.0, "{:?}", o.effects);
    assert!(e.get("rear_curv") > 0.0, "{:?}", o.effects);
    assert_truth(&o, &[hidden]);
}

#[test]
fn mast_mode() {
    named(
        "mast-mode:mass_kg=300,freq_hz=6,damping_ratio=0.1,position_m=1.3",
        23,
    );
    named(
        "mast-mode:mass_kg=800,freq_hz=3.5,damping_ratio=0.15,position_m=1.5",
        24,
    );
}

#[test]
fn sensor_mount_resonance() {
    named("sensor-mount-resonance:freq_hz=15,damping_ratio=0.1", 25);
    named("sensor-mount-resonance:freq_hz=25,damping_ratio=0.05", 26);
}

#[test]
fn stiffness_error() {
    named("stiffness-error:front_factor=1.08,rear_factor=1.08", 27);
    named("stiffness-error:front_factor=0.85,rear_factor=0.9", 28);
}

#[test]
fn sensor_position() {
    named("sensor-position:dx_m=0.3,dy_m=-0.3", 29);
    named("sensor-position:dx_m=-0.4,dy_m=0.2", 30);
}

#[test]
fn obstacle_height() {
    named("obstacle-height:height_m=0.013", 31);
    named("obstacle-height:height_m=0.008", 32);
}

#[test]
fn no_hidden_effect() {
    for seed in [33, 34] {
        let o = case(&["none"], seed, true);
        assert!(o.named_effect.is_none(), "seed {seed}: {}", o.verdict);
        assert_eq!(o.gap_after, o.gap_before);
    }
}

/// γRMS only (no traces): the effects γRMS reveals are still named; where it cannot separate
/// two effects, the outcome says so (BIC within 2).
#[test]
fn gamma_rms_only() {
    for (hidden, seed) in [
        ("stiffness-error:front_factor=1.08,rear_factor=1.08", 27),
        ("sensor-position:dx_m=0.3,dy_m=-0.3", 29),
    ] {
        let o = case(&[hidden], seed, false);
        assert!(!o.used_traces);
        assert_eq!(
            o.named_effect.as_deref(),
            Some(hidden.split(':').next().unwrap()),
            "{}",
            o.verdict
        );
        assert_truth(&o, &[hidden]);
    }
    let o = case(
        &["sensor-mount-resonance:freq_hz=25,damping_ratio=0.05"],
        26,
        false,
    );
    let named = o.named_effect.clone().unwrap_or_default();
    assert!(
        named == "sensor-mount-resonance"
            || o.indistinguishable
                .iter()
                .any(|n| n == "sensor-mount-resonance"),
        "{} / {:?}",
        o.verdict,
        o.indistinguishable
    );
    assert!(
        !o.indistinguishable.is_empty(),
        "a 25 Hz mount is not separable from γRMS alone: {}",
        o.verdict
    );
}

/// A mix of two effects: both are named, the larger (here the mast) first, and the model with
/// both closes the held-out gap.
#[test]
fn a_mix_names_the_larger_first() {
    let hidden = [
        "stiffness-error:front_factor=1.08,rear_factor=1.08",
        "mast-mode:mass_kg=500,freq_hz=4,damping_ratio=0.1,position_m=1.3",
    ];
    let o = case(&hidden, 41, true);
    assert_eq!(
        o.named_effect.as_deref(),
        Some("mast-mode"),
        "{}",
        o.verdict
    );
    assert_eq!(
        o.second_effect.as_deref(),
        Some("stiffness-error"),
        "{}",
        o.verdict
    );
    let names: Vec<&str> = o.effects.0.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["mast-mode", "stiffness-error"], "{}", o.verdict);
    assert!(o.gap_after < 0.5 * o.gap_before);
    // Each is in with bootstrap inclusion probability above one half, and both carry intervals.
    for n in names {
        let p = o.inclusion.iter().find(|i| i.effect == n).unwrap();
        assert!(p.chosen && p.probability > 0.5, "{n}: {p:?}");
        assert!(o.intervals.iter().any(|(e, v)| e == n && v.sigma > 0.0));
    }
    assert_truth(&o, &hidden);
}

/// A discrepancy no catalogue effect makes (the chassis pitch inertia 30 % off, a form of
/// `synth --form`): the verdict is "unexplained", with where it lies, and no effect is added.
#[test]
fn pitch_inertia_is_unexplained() {
    let o = case_with_forms(
        &["none"],
        vec![Form::PitchInertia { factor: 1.3 }],
        42,
        true,
    );
    assert_eq!(
        o.named_effect.as_deref(),
        Some("unexplained"),
        "{}",
        o.verdict
    );
    assert!(o.second_effect.is_none() && o.effects.0.is_empty());
    let loc = o.unexplained.as_ref().unwrap();
    assert!(!loc.speeds_kmh.is_empty(), "{loc:?}");
    assert!(loc.crossing_part.is_some());
    assert!(
        o.verdict.starts_with("unexplained discrepancy"),
        "{}",
        o.verdict
    );
}

/// A sensor 0.8 m forward of where the vehicle data put it, beyond the calibration box's
/// ±0.6 m (docs/model.md#effects): the fit stops on the box's edge, is refitted in the plausible
/// range, reaches the truth, and says so; no second effect makes up for a fit held by its box.
#[test]
fn a_value_beyond_the_box_is_refitted_wide() {
    let o = case(&["sensor-position:dx_m=0.8,dy_m=-0.4"], 43, true);
    assert_eq!(
        o.named_effect.as_deref(),
        Some("sensor-position"),
        "{}",
        o.verdict
    );
    assert!(o.second_effect.is_none(), "{}", o.verdict);
    let dx = &o
        .intervals
        .iter()
        .find(|(e, p)| e == "sensor-position" && p.name == "dx_m")
        .unwrap()
        .1;
    assert!(dx.widened && !dx.on_bound, "{dx:?}");
    assert!(dx.value > 0.6 && (dx.value - 0.8).abs() < 0.1, "{dx:?}");
    assert_truth(&o, &["sensor-position:dx_m=0.8,dy_m=-0.4"]);
    assert!(
        o.warnings.iter().any(
            |w| w.starts_with("sensor-position: its fit stopped on the calibration box's edge")
        ),
        "{:?}",
        o.warnings
    );
}
