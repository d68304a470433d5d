//! The prior the verdict's confidence is calibrated against ([`super::confidence`]): a seeded
//! generator of synthetic measurement sets, each one draw of what is hidden in it (nothing,
//! one catalogue effect, two, another form of an effect's physics, or a discrepancy no
//! catalogue effect makes), how large, and how it was measured (white and low-frequency sensor
//! noise, speed jitter, runs per speed, a dense or sparse grid of speeds, with or without
//! traces). docs/guide/discrepancy.md#confidence states it as a table; this file is that table.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;

use super::benchmark::{alternative, described, Kind};
use super::forms::Form;
use super::synth::{ColouredNoise, SynthSpec};
use crate::effects::{Effect, Effects, CATALOGUE};

/// What is hidden: the kind's probability.
pub const KINDS: [(Kind, f64); 5] = [
    (Kind::Absent, 0.20),
    (Kind::Exact, 0.45),
    (Kind::Paired, 0.15),
    (Kind::Alternative, 0.10),
    (Kind::Unexplained, 0.10),
];

/// One parameter's range in the prior: (name, lo, hi).
pub type Size = (&'static str, f64, f64);

/// Each catalogue effect's parameters in the prior: uniform on [lo, hi] (inside the calibration
/// box, docs/model.md#effects), from sizes no fit can see to clear ones. A parameter not listed
/// keeps its neutral value (the damping law's curvatures: its straight form).
pub const SIZES: [(&str, &[Size]); 6] = [
    (
        "speed-dependent-damping",
        &[
            ("front_c10", 1100.0, 2100.0),
            ("front_slope", -100.0, 60.0),
            ("rear_c10", 1100.0, 2100.0),
            ("rear_slope", -100.0, 60.0),
        ],
    ),
    (
        "mast-mode",
        &[
            ("mass_kg", 100.0, 700.0),
            ("freq_hz", 2.5, 8.0),
            ("damping_ratio", 0.05, 0.3),
            ("position_m", 1.0, 1.7),
        ],
    ),
    (
        "sensor-mount-resonance",
        &[("freq_hz", 8.0, 40.0), ("damping_ratio", 0.05, 0.4)],
    ),
    (
        "stiffness-error",
        &[("front_factor", 0.85, 1.15), ("rear_factor", 0.85, 1.15)],
    ),
    (
        "sensor-position",
        &[("dx_m", -0.45, 0.45), ("dy_m", -0.45, 0.45)],
    ),
    ("obstacle-height", &[("height_m", 0.007, 0.014)]),
];

/// White sensor noise (m/s² RMS on the raw trace): uniform on this range.
pub const WHITE_NOISE_MS2: (f64, f64) = (0.02, 0.2);
/// Probability of low-frequency noise beside the white noise, its RMS (m/s²) and corner
/// frequency (Hz), each uniform.
pub const COLOURED: (f64, (f64, f64), (f64, f64)) = (0.5, (0.02, 0.1), (0.5, 3.0));
/// Speed jitter (fraction): uniform on [0, 5 %].
pub const JITTER: f64 = 0.05;
/// Runs per speed: 1, 2 or 3, equally likely.
pub const RUNS: (usize, usize) = (1, 3);
/// The grids of nominal speeds (km/h), equally likely: dense, and sparse.
pub const GRIDS: [&[f64]; 2] = [
    &[
        2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0,
    ],
    &[2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0],
];
/// Probability that the set has traces (else γRMS only).
pub const TRACES: f64 = 0.75;
/// The pitch-inertia factor of the sets with a discrepancy no catalogue effect makes: uniform.
pub const PITCH_INERTIA: (f64, f64) = (1.2, 1.4);

/// One set of the prior.
#[derive(Debug, Clone, Serialize)]
pub struct Draw {
    /// Its place in the seed's sequence, from 0.
    pub index: usize,
    pub kind: Kind,
    /// The set's generator seed (the sensor noise and jitter), and the workflow's.
    pub synth_seed: u64,
    /// The hidden effects and forms, as `synth --effect` / `--form` write them.
    pub hidden: Vec<String>,
    /// The names a right verdict gives (empty: no effect; `["unexplained"]`).
    pub truth: Vec<String>,
    pub noise_ms2: f64,
    pub coloured_noise: Option<ColouredNoise>,
    pub speed_jitter: f64,
    pub runs_per_speed: usize,
    pub speeds_kmh: Vec<f64>,
    pub traces: bool,
    /// The hidden catalogue effects whose parameters the prior drew (the truth their intervals
    /// are scored against).
    pub drawn: Effects,
    #[serde(skip)]
    pub spec: SynthSpec,
}

/// SplitMix64: the seed of set `index` of `seed`, independent of every other set's.
fn mix(seed: u64, index: usize) -> u64 {
    let mut z = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(index as u64 + 1)
        .wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn uniform(rng: &mut Xoshiro256PlusPlus, (lo, hi): (f64, f64)) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// An effect of the catalogue at sizes drawn from [`SIZES`].
fn sized(rng: &mut Xoshiro256PlusPlus, name: &str) -> Effect {
    let (_, ps) = SIZES
        .iter()
        .find(|(n, _)| *n == name)
        .expect("every catalogue effect has sizes");
    let given: Vec<(String, f64)> = ps
        .iter()
        .map(|(p, lo, hi)| {
            // Rounded to 4 significant digits: the hidden value reads back as written.
            let v = uniform(rng, (*lo, *hi));
            let v = format!("{v:.4e}").parse::<f64>().expect("a number");
            (p.to_string(), v)
        })
        .collect();
    Effect::new(name, &given, "prior").expect("the prior's sizes lie in the calibration box")
}

/// Set `index` of the prior's sequence for `seed`.
pub fn draw(seed: u64, index: usize) -> Draw {
    let synth_seed = mix(seed, index);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(synth_seed);
    let u = rng.random::<f64>();
    let mut acc = 0.0;
    let kind = KINDS
        .iter()
        .find(|(_, p)| {
            acc += p;
            u < acc
        })
        .map_or(Kind::Exact, |k| k.0);
    let pick = |rng: &mut Xoshiro256PlusPlus| CATALOGUE[rng.random_range(0..CATALOGUE.len())];
    let (effects, forms, truth): (Vec<Effect>, Vec<Form>, Vec<String>) = match kind {
        Kind::Absent => (vec![], vec![], vec![]),
        Kind::Exact => {
            let e = pick(&mut rng);
            (vec![sized(&mut rng, e)], vec![], vec![e.to_string()])
        }
        Kind::Paired => {
            let a = pick(&mut rng);
            let b = loop {
                let b = pick(&mut rng);
                if b != a {
                    break b;
                }
            };
            (
                vec![sized(&mut rng, a), sized(&mut rng, b)],
                vec![],
                vec![a.to_string(), b.to_string()],
            )
        }
        Kind::Alternative => {
            let e = pick(&mut rng);
            let (ef, fo) = alternative(e);
            (ef, fo, vec![e.to_string()])
        }
        Kind::Unexplained => {
            let factor = uniform(&mut rng, PITCH_INERTIA);
            let factor = (factor * 1000.0).round() / 1000.0;
            (
                vec![],
                vec![Form::PitchInertia { factor }],
                vec!["unexplained".to_string()],
            )
        }
    };
    let noise_ms2 = (uniform(&mut rng, WHITE_NOISE_MS2) * 1e4).round() / 1e4;
    let coloured_noise = (rng.random::<f64>() < COLOURED.0).then(|| ColouredNoise {
        rms_ms2: (uniform(&mut rng, COLOURED.1) * 1e4).round() / 1e4,
        corner_hz: (uniform(&mut rng, COLOURED.2) * 100.0).round() / 100.0,
    });
    let speed_jitter = (uniform(&mut rng, (0.0, JITTER)) * 1e4).round() / 1e4;
    let runs_per_speed = rng.random_range(RUNS.0..=RUNS.1);
    let speeds_kmh = GRIDS[rng.random_range(0..GRIDS.len())].to_vec();
    let traces = rng.random::<f64>() < TRACES;
    let hidden = described(&effects, &forms);
    let drawn = Effects(if matches!(kind, Kind::Exact | Kind::Paired) {
        effects.clone()
    } else {
        vec![]
    });
    let spec = SynthSpec {
        tire: "pneumatic".into(),
        effects: Effects(effects),
        noise_ms2,
        seed: synth_seed,
        speeds_kmh: speeds_kmh.clone(),
        runs_per_speed,
        speed_jitter,
        traces,
        sample_rate_hz: 1000.0,
        forms,
        coloured_noise,
    };
    Draw {
        index,
        kind,
        synth_seed,
        hidden,
        truth,
        noise_ms2,
        coloured_noise,
        speed_jitter,
        runs_per_speed,
        speeds_kmh,
        traces,
        drawn,
        spec,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_draw_is_a_set_synth_accepts_and_the_kinds_follow_their_probabilities() {
        let n = 2000;
        let draws: Vec<Draw> = (0..n).map(|i| draw(7, i)).collect();
        for d in &draws {
            super::super::synth::validate(&d.spec).unwrap_or_else(|e| panic!("{}: {e}", d.index));
        }
        for (k, p) in KINDS {
            let f = draws.iter().filter(|d| d.kind == k).count() as f64 / n as f64;
            // Binomial σ at n = 2000 is at most 1.1 %: 4σ.
            assert!((f - p).abs() < 0.045, "{k:?}: {f} against {p}");
        }
        // The same seed and index give the same set; another seed another.
        assert_eq!(draw(7, 5).hidden, draws[5].hidden);
        assert_eq!(draw(7, 5).synth_seed, draws[5].synth_seed);
        assert_ne!(draw(8, 5).synth_seed, draws[5].synth_seed);
        let total = KINDS.iter().map(|k| k.1).sum::<f64>();
        assert!((total - 1.0).abs() < 1e-12);
    }
}
