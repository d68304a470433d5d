//! Per-run speeds from the traces: on sets made by `synth` with speed jitter
//! (1 % and 4 %), with no hidden effect and with effects that reshape the response, each run's
//! speed is recovered from its trace within a stated tolerance, against the base model (the
//! first pass) and against the model with the hidden effect (what the second pass correlates
//! with once the right model is named); the workflow's verdict, held-out gap and intervals do
//! not get worse with the estimated speeds than with the nominal ones, and the first-order
//! correction gives the factors that simulating every run gives.

use tirelab::discrepancy::align::{estimate_all, RunSpeed};
use tirelab::discrepancy::measured::MeasuredSet;
use tirelab::discrepancy::synth::{synth, SynthSpec, TRUTH_FILE};
use tirelab::discrepancy::{run, Options, Outcome, RunSpeeds};
use tirelab::effects::{Effect, Effects};
use tirelab::truck::Truck;

fn set(effects: &[&str], jitter: f64, seed: u64, dir: &std::path::Path) -> MeasuredSet {
    load(&spec(effects, jitter, seed), dir)
}

fn load(spec: &SynthSpec, dir: &std::path::Path) -> MeasuredSet {
    synth(spec, dir).unwrap();
    MeasuredSet::load(dir).unwrap()
}

/// The sets of this file: 2–15 km/h, two traced runs per speed, 0.05 m/s² of noise.
fn spec(effects: &[&str], jitter: f64, seed: u64) -> SynthSpec {
    SynthSpec {
        tire: "pneumatic".into(),
        effects: Effects(
            effects
                .iter()
                .map(|e| Effect::parse(e, "effect").unwrap())
                .collect(),
        ),
        noise_ms2: 0.05,
        seed,
        speeds_kmh: (2..=15).map(f64::from).collect(),
        runs_per_speed: 2,
        speed_jitter: jitter,
        traces: true,
        sample_rate_hz: 1000.0,
        forms: vec![],
        coloured_noise: None,
    }
}

/// (nominal, run) -> actual speed, from the generator's disclosure.
fn truth(dir: &std::path::Path) -> Vec<(f64, u32, f64)> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(TRUTH_FILE)).unwrap()).unwrap();
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r[0].as_f64().unwrap(),
                r[1].as_u64().unwrap() as u32,
                r[2].as_f64().unwrap(),
            )
        })
        .collect()
}

/// Relative speed errors of the estimated runs (sorted by size), and the number not estimated.
fn run_errors(runs: &[RunSpeed], s: &MeasuredSet, t: &[(f64, u32, f64)]) -> (Vec<f64>, usize) {
    let mut errs = vec![];
    let mut missed = 0;
    for (r, tr) in runs.iter().zip(&s.traces) {
        let actual = t
            .iter()
            .find(|x| x.0 == tr.speed_kmh && Some(x.1) == tr.run)
            .unwrap()
            .2;
        if !r.estimated {
            missed += 1;
            continue;
        }
        errs.push(r.speed_kmh / actual - 1.0);
    }
    errs.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    (errs, missed)
}

/// (median, 90th percentile, worst) of sorted |errors|.
fn quantiles(errs: &[f64]) -> (f64, f64, f64) {
    let n = errs.len();
    (
        errs[n / 2].abs(),
        errs[(9 * n) / 10].abs(),
        errs[n - 1].abs(),
    )
}

/// The speed errors against the base model and against the model with the hidden effect.
fn errors(effects: &[&str], jitter: f64, seed: u64) -> [(Vec<f64>, usize); 2] {
    let d = tempfile::tempdir().unwrap();
    let s = set(effects, jitter, seed, d.path());
    let t = truth(d.path());
    let base = Truck::new(s.vehicle.clone(), s.tires.clone()).unwrap();
    let hidden = base.clone().with_effects(Effects(
        effects
            .iter()
            .map(|e| Effect::parse(e, "effect").unwrap())
            .collect(),
    ));
    [
        run_errors(
            &estimate_all(&base, &s.traces, "base model").unwrap(),
            &s,
            &t,
        ),
        run_errors(&estimate_all(&hidden, &s.traces, "hidden").unwrap(), &s, &t),
    ]
}

/// Tolerances, with the errors measured on these sets (docs/lab/discrepancy-run-speeds.md#speed-estimates-against-the-truth)
/// and their reasons. The estimate's fine grid steps 0.2 % of nominal and a parabola refines
/// the best step (src/discrepancy/align.rs, `estimate`): where the model is right, an estimate
/// a whole fine step off means the refinement failed, so 0.2 % is the tolerance there, against
/// the worst measured 0.06 % (no effect) and 0.07 % (against the hidden effect's model: the
/// second pass, once the model is named; every run estimated). Against the base model with
/// an effect that reshapes the transients the error is a bias of the base model's waveform,
/// not noise: the claim (align.rs's header) is "a few tenths of a per cent" with "a few runs"
/// on a neighbouring correlation peak. Held as median below 0.5 % (measured 0.07–0.40 %) and
/// 90th percentile below 2 % (measured 0.52–1.45 %), every run estimated. A 500-kg mast mode
/// reshapes the response most: median below 1 % (measured 0.75 %) and at most 6 of the 28
/// runs kept at nominal (measured 5: the estimate on the edge of the ±8 % search).
#[test]
fn speeds_are_recovered_from_the_traces() {
    let mut failures = vec![];
    for (effects, jitter, seed) in [
        (vec![], 0.01, 201),
        (vec![], 0.04, 202),
        (vec!["stiffness-error:front_factor=1.08,rear_factor=1.08"], 0.04, 203),
        (vec!["mast-mode:mass_kg=500,freq_hz=4,damping_ratio=0.1,position_m=1.3"], 0.04, 204),
        (vec!["sensor-mount-resonance:freq_hz=15,damping_ratio=0.1"], 0.04, 205),
        (vec!["speed-dependent-damping:front_c10=1000,front_slope=-150,rear_c10=1000,rear_slope=-120"], 0.04, 206),
    ] {
        let [(errs, missed), (errs_h, missed_h)] = errors(&effects, jitter, seed);
        let (median, p90, worst) = quantiles(&errs);
        let (median_h, p90_h, worst_h) = quantiles(&errs_h);
        eprintln!(
            "{effects:?} jitter {jitter}: {} runs; against the base model: median |error| {:.2} %, 90th percentile {:.2} %, worst {:.2} %, {missed} not estimated; against the hidden effect's model: {:.2} %, {:.2} %, {:.2} %, {missed_h} not estimated",
            errs.len() + missed,
            median * 100.0,
            p90 * 100.0,
            worst * 100.0,
            median_h * 100.0,
            p90_h * 100.0,
            worst_h * 100.0
        );
        let mast = effects.iter().any(|e| e.starts_with("mast-mode"));
        let ok = if effects.is_empty() {
            missed == 0 && worst < 0.002
        } else if mast {
            missed <= 6 && median < 0.01
        } else {
            missed == 0 && median < 0.005 && p90 < 0.02
        };
        if !ok {
            failures.push(format!("{effects:?} jitter {jitter}: base model"));
        }
        if missed_h != 0 || worst_h >= 0.002 {
            failures.push(format!("{effects:?} jitter {jitter}: hidden effect's model"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

fn workflow(s: &MeasuredSet, mode: RunSpeeds) -> Outcome {
    run(
        s,
        &Options {
            run_speeds: mode,
            ..Default::default()
        },
    )
    .unwrap()
}

/// The workflow on a set like the shared example (8 % stiffer tires, 2 % jitter, seed 211):
/// the default (`simulated`: every run simulated at its speed) names the same effect as the
/// nominal speeds, runs the second pass, recovers every run's speed within 0.2 % of the
/// truth (one step of the estimate's fine grid; measured worst 0.07 %, median 0.02 %), its
/// held-out gap after is not worse than with the nominal speeds (measured 0.14 % against
/// 1.24 %), both 95 % intervals cover 1.08; `corrected` (one simulation per speed,
/// first-order correction per run) fits the same factors within half their σ, a shift the
/// intervals cannot resolve (measured: front 1.0811 against 1.0805, a third of σ; it was a
/// fifth before the first pass took the jitter out, both then 1.0806).
#[test]
fn the_second_pass_uses_the_real_speeds() {
    let d = tempfile::tempdir().unwrap();
    let s = set(
        &["stiffness-error:front_factor=1.08,rear_factor=1.08"],
        0.02,
        211,
        d.path(),
    );
    let t = truth(d.path());
    let nominal = workflow(&s, RunSpeeds::Nominal);
    let corrected = workflow(&s, RunSpeeds::Corrected);
    let simulated = workflow(&s, RunSpeeds::Simulated);
    let show = |o: &Outcome| {
        let f: Vec<String> = o
            .intervals
            .iter()
            .map(|(_, p)| format!("{} {:.4} [{:.4}, {:.4}]", p.name, p.value, p.lo, p.hi))
            .collect();
        format!(
            "{:?}, gap {:.2} % -> {:.2} %, {}, second pass {}, {:?}",
            o.named_effect,
            o.gap_before * 100.0,
            o.gap_after * 100.0,
            f.join(", "),
            o.second_pass,
            o.cost
        )
    };
    for (m, o) in [
        ("nominal", &nominal),
        ("corrected", &corrected),
        ("simulated", &simulated),
    ] {
        eprintln!("{m}: {}", show(o));
    }
    let named = Some("stiffness-error".to_string());
    assert_eq!(nominal.named_effect, named);
    assert_eq!(simulated.named_effect, named);
    assert_eq!(corrected.named_effect, named);
    assert!(!nominal.second_pass && corrected.second_pass && simulated.second_pass);
    let (errs, missed) = run_errors(&simulated.compare.run_speeds, &s, &t);
    let (median, _, worst) = quantiles(&errs);
    eprintln!(
        "second-pass speeds: median |error| {:.2} %, worst {:.2} %, {missed} not estimated",
        median * 100.0,
        worst * 100.0
    );
    // One fine grid step (see `speeds_are_recovered_from_the_traces`); measured worst 0.16 %.
    assert!(missed == 0 && worst < 0.002, "worst {worst}");
    assert!(simulated.compare.run_speeds.iter().all(|r| r.used));
    assert!(
        simulated.gap_after <= nominal.gap_after,
        "{}",
        show(&simulated)
    );
    for (_, p) in &simulated.intervals {
        assert!(p.lo <= 1.08 && 1.08 <= p.hi, "{}", show(&simulated));
    }
    for ((_, c), (_, e)) in corrected.intervals.iter().zip(&simulated.intervals) {
        assert!(
            (c.value - e.value).abs() < e.sigma / 2.0,
            "{}: corrected {} simulated {} σ {}",
            c.name,
            c.value,
            e.value,
            c.sigma
        );
    }
    // Simulating every run costs more than one simulation per speed and its correction.
    let sims = |o: &Outcome| o.cost.first_pass_simulations + o.cost.second_pass_simulations;
    assert!(sims(&simulated) > sims(&corrected));
}

/// The sensor offsets at the default run speeds (`simulated`), on the benchmark matrix's two
/// exact sensor-position sets (noise 0.05 m/s², 2 % jitter; generator seeds 11000494 and
/// 12000497): named, and both 95 % intervals cover the truth (dx 0.3, dy −0.3 m). With the
/// first-order correction (`corrected`, the default before) the same sets gave dx 0.338 and
/// 0.342 [0.31, 0.37] and dy −0.18 and −0.13, none of the four covering: the correction's
/// remainder, not the noise, moved them (at 0 % jitter the corrected fit was unbiased).
#[test]
fn the_sensor_offsets_are_covered_at_the_runs_speeds() {
    assert_eq!(Options::default().run_speeds, RunSpeeds::Simulated);
    for seed in [11000494, 12000497] {
        let d = tempfile::tempdir().unwrap();
        let s = set(
            &["sensor-position:dx_m=0.3,dy_m=-0.3"],
            0.02,
            seed,
            d.path(),
        );
        let o = run(&s, &Options::default()).unwrap();
        assert_eq!(
            o.named_effect.as_deref(),
            Some("sensor-position"),
            "seed {seed}"
        );
        for ((_, p), truth) in o.intervals.iter().zip([0.3, -0.3]) {
            eprintln!(
                "seed {seed}: {} {:.4} [{:.4}, {:.4}]",
                p.name, p.value, p.lo, p.hi
            );
            assert!(
                p.lo <= truth && truth <= p.hi,
                "seed {seed}: {} {} [{}, {}] against {truth}",
                p.name,
                p.value,
                p.lo,
                p.hi
            );
        }
    }
}

/// A driver's 5 % jitter on a damping law: counted as noise, it hides the effect (the first
/// pass at the nominal speeds named nothing on this set); taken out before the effects are
/// compared, γRMS's run-to-run scatter falls to the sensor noise's and the law is named. The
/// set is the benchmark matrix's exact damping cell at seed 11, 5 % jitter.
#[test]
fn jitter_is_removed_before_the_effects_are_compared() {
    let dir = tempfile::tempdir().unwrap();
    let s = set(
        &["speed-dependent-damping:front_c10=1300,front_slope=-80,rear_c10=1250,rear_slope=-40"],
        0.05,
        11_000_090,
        dir.path(),
    );
    let out = workflow(&s, RunSpeeds::Simulated);
    let j = out.jitter.as_ref().expect("estimated speeds");
    println!("{j:?}\n{}", out.verdict);
    assert!(j.removed, "{j:?}");
    // Measured: 6.75 % at the nominal speeds, 0.93 % at the estimated ones (the sensor noise's
    // share: 0.05 m/s² on γRMS of 0.5–1.5 m/s²); the band levels' 0.118 to 0.088.
    assert!(j.gamma_scatter_nominal.unwrap() > 0.05, "{j:?}");
    assert!(j.gamma_scatter_removed.unwrap() < 0.015, "{j:?}");
    assert!(j.band_scatter_removed.unwrap() < j.band_scatter_nominal.unwrap());
    assert_eq!(out.named_effect.as_deref(), Some("speed-dependent-damping"));
    assert_eq!(out.second_effect, None);
    // With `--run-speeds nominal` nothing is estimated into the first pass.
    let nominal = workflow(&s, RunSpeeds::Nominal);
    assert!(nominal.jitter.is_none());
}

/// A best candidate whose two starts agree on a poor valley: the benchmark's bent damping
/// table at seed 12 and 1 % jitter. Both starts of the damping fit stopped at χ² 332.7 with a
/// held-out χ² of 1731 against the base model's 2153 (not 30 % lower), so nothing paid and the
/// verdict was "unexplained"; a fit that far better on the fitted speeds but no better on the
/// held-out ones now gets the two more starts, which found χ² 99.5 (held-out 113), and the
/// flexible form tried again from there names the law (measured: held-out gap 8.7 % → 0.5 %).
#[test]
fn a_best_fit_the_held_out_speeds_refute_is_searched_again() {
    let dir = tempfile::tempdir().unwrap();
    let spec = SynthSpec {
        forms: vec![tirelab::discrepancy::forms::Form::parse(
            "damping-table:speeds_kmh=5/10/12,front=1650/1350/1075,rear=1400/1225/1225",
            "form",
        )
        .unwrap()],
        ..spec(&[], 0.01, 12_000_699)
    };
    let s = load(&spec, dir.path());
    let out = run(
        &s,
        &Options {
            seed: 12,
            ..Default::default()
        },
    )
    .unwrap();
    println!("{}", out.verdict);
    assert_eq!(out.named_effect.as_deref(), Some("speed-dependent-damping"));
    assert!(out.unexplained.is_none(), "{}", out.verdict);
    assert!(out.gap_after < 0.01, "held-out gap after {}", out.gap_after);
    // The flexible form adopted from the better valley had two starts of its own (χ² 83.2 from
    // the plain optimum, 240.2 from a half-budget global one) and got the two further starts
    // too (84.4 and 974.9): its convergence is judged on four, and said once.
    let damping: Vec<&String> = out
        .warnings
        .iter()
        .filter(|w| w.starts_with("speed-dependent-damping") && w.contains("converge"))
        .collect();
    assert_eq!(damping.len(), 1, "{:#?}", out.warnings);
    assert!(damping[0].contains("after 4 starts"), "{}", damping[0]);
}
