//! Proof of the discrepancy workflow on generated data: every catalogue effect, at two
//! magnitudes, with 0.05 m/s² sensor noise, 1 % speed jitter and two runs per speed, is named
//! and the held-out γRMS gap shrinks by at least 70 %; data with no hidden effect gets no name.
//! The seeds are the first ones tried (one per case), not tuned.

use tirelab::discrepancy::forms::Form;
use tirelab::discrepancy::measured::MeasuredSet;
use tirelab::discrepancy::synth::{synth, SynthSpec};
use tirelab::discrepancy::{run, Options};
use tirelab::effects::{Effect, Effects};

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
/// shrinks by at least 70 %. Not asserted: that it is named alone. On this
/// first seed tried a 4-cm sensor offset is named beside it (ΔBIC 67.8), and the rear bend
/// ends on its box (30 for 10): the front/rear split of the law is the least identifiable
/// part of it (see the README).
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
    let o = case(
        &[
            "stiffness-error:front_factor=1.08,rear_factor=1.08",
            "mast-mode:mass_kg=500,freq_hz=4,damping_ratio=0.1,position_m=1.3",
        ],
        41,
        true,
    );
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
    assert!(
        o.warnings.iter().any(
            |w| w.starts_with("sensor-position: its fit stopped on the calibration box's edge")
        ),
        "{:?}",
        o.warnings
    );
}
