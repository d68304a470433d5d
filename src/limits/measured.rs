//! Ranges of the measured-data format (`measured.toml`, `gamma_rms.csv`, `traces/*.csv`) and of
//! the model extensions (effects). The measurement-set reader enforces them, and `synth` checks
//! its arguments against the same ranges, so that every set `synth` writes is one the reader
//! accepts.

use super::Limit;

/// Standard gravity (m/s²), to state acceleration bounds in g.
const G_MS2: f64 = 9.80665;

/// One sample of a seat-base acceleration trace (m/s², gravity removed). The report's runs read
/// peaks of a few g at most [R §III]; the usual seat-base accelerometers span ±50 g. A larger
/// value is a corrupt file, not a measurement.
pub const TRACE_ACCEL_MS2: Limit = Limit {
    lo: -50.0 * G_MS2,
    hi: 50.0 * G_MS2,
    unit: "m/s²",
    reason: "±50 g, the range of a seat-base accelerometer",
    usual: None,
};

/// A measured γRMS (m/s²): the RMS of the 10 Hz low-passed trace over 1 s, so it cannot exceed
/// the largest plausible sample ([`TRACE_ACCEL_MS2`]).
pub const GAMMA_RMS_MS2: Limit = Limit {
    lo: 0.0,
    hi: 50.0 * G_MS2,
    unit: "m/s²",
    reason: "an RMS of accelerations within ±50 g",
    usual: None,
};

/// Sensor noise of a set (`noise_ms2`, `synth --noise`), RMS on the raw trace (m/s²). The
/// report's γRMS are 2 to 6 m/s²; a noise of 5 m/s² already hides the whole signal, and a
/// larger one would push samples towards the ±50 g bound of [`TRACE_ACCEL_MS2`].
pub const NOISE_MS2: Limit = Limit {
    lo: 0.0,
    hi: 5.0,
    unit: "m/s² RMS",
    reason: "above 5 m/s² the noise exceeds the whole γRMS signal (2-6 m/s²)",
    usual: Some((0.0, 0.5)),
};

/// Sampling rate of a trace (Hz): at least 200 Hz so the 10 Hz low-pass and the 40-80 Hz band
/// of the spectral fingerprint are resolved; at most 100 kHz, beyond any vibration logger (and
/// the 10 Hz filter loses precision at such a ratio of rates).
pub const TRACE_RATE_HZ: Limit = Limit {
    lo: 200.0,
    hi: 100_000.0,
    unit: "Hz",
    reason: "the 10 Hz low-pass and the 80 Hz band need >= 200 Hz; 100 kHz is beyond any vibration logger",
    usual: None,
};

/// Shortest trace (s): the 1-s γRMS window [R eq. 7] plus the 0.3-s lead of the spectral
/// fingerprint before the first impact ([`crate::discrepancy::fingerprint`]).
pub const MIN_TRACE_DURATION_S: f64 = 1.3;

/// Fewest distinct speeds of a measurement set. The workflow holds out every
/// `Options::held_out_every`-th distinct speed from the second (3 by default), and only when
/// there are at least 4 speeds: with 4 speeds, one is held out and three are fitted. Fewer, and
/// nothing is held out (a "held-out gap" of nothing) and a 4-parameter effect fits the points
/// exactly.
pub const MIN_DISTINCT_SPEEDS: usize = 4;

/// Runs per speed of a synthetic set (`synth --runs`): at least one; at most 20, the scatter of
/// repeated runs is estimated well long before.
pub const RUNS_PER_SPEED: Limit = Limit {
    lo: 1.0,
    hi: 20.0,
    unit: "runs",
    reason: "repeated runs estimate the scatter; 20 is plenty",
    usual: None,
};

/// Speed jitter of a synthetic set (`synth --jitter`, a fraction): actual = nominal × (1 ±
/// jitter). Above 10 % a run is no longer at its nominal speed in any useful sense.
pub const SPEED_JITTER: Limit = Limit {
    lo: 0.0,
    hi: 0.1,
    unit: "(fraction)",
    reason: "a driver holds the nominal speed within a few per cent",
    usual: None,
};

/// Plausible range of one effect parameter (`--effect`, a model file's `[[effects]]`), wider
/// than the calibration box of [`crate::effects::params`]: what a physical truck, sensor and
/// track can be. `None` for a name the catalogue does not know.
pub fn effect_param(effect: &str, param: &str) -> Option<Limit> {
    let l = |lo, hi, unit, reason| Limit {
        lo,
        hi,
        unit,
        reason,
        usual: None,
    };
    Some(match (effect, param) {
        ("speed-dependent-damping", "front_c10" | "rear_c10") => l(
            0.0,
            20_000.0,
            "N s/m",
            "a tire's damping at 10 km/h; the report's values are 1000-3000 N s/m [R Table II-8]",
        ),
        ("speed-dependent-damping", "front_slope" | "rear_slope") => l(
            -2000.0,
            2000.0,
            "N s/m per km/h",
            "the report's damping changes by under 100 N s/m per km/h [R Table II-8]",
        ),
        ("speed-dependent-damping", "front_curv" | "rear_curv") => l(
            -200.0,
            200.0,
            "N s/m per (km/h)²",
            "a bend that turns the slope by its whole plausible range over 5 km/h; Table II-8's is about 11 [R Table II-8]",
        ),
        ("mast-mode", "mass_kg") => l(
            1.0,
            3000.0,
            "kg",
            "a mast's moving mass, below the truck's own 3420 kg",
        ),
        ("mast-mode", "freq_hz") => l(0.5, 50.0, "Hz", "a mast's fore-aft mode"),
        ("mast-mode", "damping_ratio") => l(0.0, 2.0, "-", "a structural damping ratio"),
        ("mast-mode", "position_m") => l(
            -3.0,
            3.0,
            "m forward of the CoG",
            "within the truck's length",
        ),
        ("sensor-mount-resonance", "freq_hz") => l(
            1.0,
            1e9,
            "Hz",
            "a mount's resonance; 1e9 Hz is a rigid mount (the neutral value)",
        ),
        ("sensor-mount-resonance", "damping_ratio") => l(0.0, 2.0, "-", "a mount's damping ratio"),
        ("stiffness-error", "front_factor" | "rear_factor") => l(
            0.25,
            4.0,
            "-",
            "a tire law off by more than a factor 4 is a different tire, not an error",
        ),
        ("sensor-position", "dx_m" | "dy_m") => l(
            -2.0,
            2.0,
            "m",
            "the sensor stays on the truck (the FD20's wheelbase is 1.675 m)",
        ),
        ("obstacle-height", "height_m") => l(
            0.001,
            0.05,
            "m",
            "a low step: 1 mm to 5 cm, well below the rear wheel radius (0.27 m); the EN 13059 obstacle is 0.01 m (docs/model.md#obstacle)",
        ),
        _ => return None,
    })
}
