//! Plausible ranges of every numeric input, each with its reason, and one table of them all
//! ([`ALL`]).
//!
//! A value outside its range is bad input (exit 2, naming the field); it must never surface
//! later as "integrator step size underflow" or "diverged". Where a value is legal but
//! suspicious, the caller warns on standard error (see [`Limit::warn_outside`], [`warn_once`]).
//!
//! The table of docs/reference/limits.md is generated from [`ALL`] ([`markdown_table`]) and a unit test
//! keeps the two equal, so the documented ranges cannot drift from the checked ones.
//!
//! The ranges are declared by what they limit: runs and numerics (speeds, threads, shards, the
//! integrators; `simulation.rs`), the tires and the vehicle with its payload (`tire_vehicle.rs`),
//! optimisation studies (budgets, design bounds, constraints, robust objectives; `studies.rs`),
//! sensitivity analyses (`sensitivity.rs`), measurement sets and model extensions
//! (`measured.rs`), the seat and its occupant (`seat.rs`), and random floors and shifts
//! (`shift.rs`). All of them are re-exported here,
//! at `limits::NAME`.

use std::collections::BTreeSet;
use std::sync::Mutex;

use crate::error::InputError;

mod measured;
mod seat;
mod sensitivity;
mod shift;
mod simulation;
mod studies;
mod tire_vehicle;

pub use measured::*;
pub use seat::*;
pub use sensitivity::*;
pub use shift::*;
pub use simulation::*;
pub use studies::*;
pub use tire_vehicle::*;

/// A closed range `[lo, hi]` with its unit and why it is what it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Smallest value accepted, in `unit`.
    pub lo: f64,
    /// Largest value accepted, in `unit`.
    pub hi: f64,
    /// Unit of the bounds, as messages print it (`m`, `N/cm`, `Hz`...).
    pub unit: &'static str,
    /// Why: the physical or computational reason for the bounds.
    pub reason: &'static str,
    /// Optional "usual" range: inside the limit but outside this, a warning is printed.
    pub usual: Option<(f64, f64)>,
}

/// A number as the tables and messages print it: `1e-10`, `100000` → `1e5`, `0.5`.
pub fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `v` rounded to `digits` significant digits, then written as [`fmt_num`] writes it (a value
/// carrying the round-off of a normalised map, 74.00000000000045, reads 74).
pub fn fmt_significant(v: f64, digits: usize) -> String {
    let precision = digits.max(1) - 1;
    let r: f64 = format!("{v:.precision$e}").parse().unwrap_or(v);
    fmt_num(r)
}

impl Limit {
    /// `value` if it is finite and inside `[lo, hi]`, else an error naming `field`.
    pub fn check(&self, field: &str, value: f64) -> Result<f64, InputError> {
        if !value.is_finite() {
            return Err(InputError::new(field, value, "must be a finite number"));
        }
        if value < self.lo || value > self.hi {
            return Err(InputError::new(field, fmt_num(value), self.expected()));
        }
        Ok(value)
    }

    /// What a valid value is: `must be in [lo, hi] unit (reason)`.
    pub fn expected(&self) -> String {
        format!(
            "must be in [{}, {}] {} ({})",
            fmt_num(self.lo),
            fmt_num(self.hi),
            self.unit,
            self.reason
        )
    }

    /// An integer count (threads, budget, batch) inside `[lo, hi]`.
    pub fn check_count(&self, field: &str, value: u64) -> Result<usize, InputError> {
        // The bounds are small integers: the comparison in f64 is exact below 2^53, and any
        // larger value is out of range anyway.
        let v = value as f64;
        if v < self.lo || v > self.hi {
            return Err(InputError::new(field, value, self.expected()));
        }
        Ok(value as usize)
    }

    /// The same range in another unit (`factor` × the bounds), e.g. a law coefficient in SI.
    pub fn scaled(&self, factor: f64, unit: &'static str) -> Limit {
        Limit {
            lo: self.lo * factor,
            hi: self.hi * factor,
            unit,
            usual: self.usual.map(|(a, b)| (a * factor, b * factor)),
            ..*self
        }
    }

    /// A warning line when `value` is legal but outside the usual range.
    pub fn warn_outside(&self, field: &str, value: f64) -> Option<String> {
        let (lo, hi) = self.usual?;
        (value < lo || value > hi).then(|| {
            format!(
                "warning: {field} = {} {} is outside the usual range [{}, {}] ({})",
                fmt_num(value),
                self.unit,
                fmt_num(lo),
                fmt_num(hi),
                self.reason
            )
        })
    }

    /// [`Limit::check`], then a warning (once per message) when the value is unusual.
    pub fn check_warn(&self, field: &str, value: f64) -> Result<f64, InputError> {
        let v = self.check(field, value)?;
        if let Some(w) = self.warn_outside(field, v) {
            warn_once(w);
        }
        Ok(v)
    }
}

/// Print a warning line on standard error, once per distinct line for the whole process (a
/// study re-validates its tire sets per variant; the user needs to read each warning once).
pub fn warn_once(line: String) {
    static SEEN: Mutex<BTreeSet<String>> = Mutex::new(BTreeSet::new());
    let mut seen = SEEN.lock().unwrap_or_else(|p| p.into_inner());
    if seen.insert(line.clone()) {
        eprintln!("{line}");
    }
}

/// Every limit above, by name, with the inputs it applies to: the reference table is generated
/// from this list ([`markdown_table`]).
pub const ALL: &[(&str, &str, Limit)] = &[
    ("SPEED_KMH", "`--speed`, `--speeds`, `speeds_kmh`, statement speeds", SPEED_KMH),
    ("SPEED_COUNT", "speeds per `--speeds` / `speeds_kmh`", SPEED_COUNT),
    ("THREADS", "`--threads`, `RAYON_NUM_THREADS`", THREADS),
    ("SHARD_COUNT", "N of `--shard I/N`, `--shard-count`, `SLURM_ARRAY_TASK_COUNT`", SHARD_COUNT),
    ("RK4_STEP_MS", "`--step-ms` (with `--method rk4`)", RK4_STEP_MS),
    ("DOPRI5_TOLERANCE", "`--tolerance`", DOPRI5_TOLERANCE),
    ("DOPRI5_MAX_STEP_S", "`SimParams` (library)", DOPRI5_MAX_STEP_S),
    ("SAMPLE_RATE_HZ", "`SimParams.sample_rate_hz` (library)", SAMPLE_RATE_HZ),
    ("BUDGET", "optimisation `budget`", BUDGET),
    ("BATCH", "optimisation `batch`", BATCH),
    ("POPULATION", "optimisation `population` (NSGA-II)", POPULATION),
    ("PLOT_DEFLECTION_CM", "figure `max_deflection_cm`", PLOT_DEFLECTION_CM),
    ("TIRE_RADIUS_M", "tire `radius_m`", TIRE_RADIUS_M),
    ("SHOCK_ADVANCE_M", "tire `shock_advance_m` (and < radius), study `*shock_advance_m`", SHOCK_ADVANCE_M),
    ("DAMPING_N_S_PER_M", "tire `damping_n_s_per_m`, `--damping*`, study `*damping_n_s_per_m`, design damping bounds", DAMPING_N_S_PER_M),
    ("LAW_C1_N_PER_CM", "law `c1_n_per_cm` (or `c1_n_per_m` / 100), study `*stiffness_n_per_cm`, design `c1` bounds", LAW_C1_N_PER_CM),
    ("LAW_C2_N_PER_CM2", "law `c2_n_per_cm2` (or `c2_n_per_m2` / 1e4), design `c2` bounds", LAW_C2_N_PER_CM2),
    ("LAW_C3_N_PER_CM3", "law `c3_n_per_cm3` (or `c3_n_per_m3` / 1e6), design `c3` bounds", LAW_C3_N_PER_CM3),
    ("SHAPE_COEFFICIENT", "`upper_shape`, `lower_shape`, study `*_shape` coefficients", SHAPE_COEFFICIENT),
    ("VEHICLE_MASS_KG", "vehicle `mass_kg`", VEHICLE_MASS_KG),
    ("INERTIA_KG_M2", "vehicle `roll_inertia_kg_m2`, `pitch_inertia_kg_m2`", INERTIA_KG_M2),
    ("GYRATION_RADIUS_M", "√(inertia / mass) of the vehicle", GYRATION_RADIUS_M),
    ("WHEELBASE_M", "vehicle `wheelbase_m`", WHEELBASE_M),
    ("TRACK_M", "vehicle `front_track_m`, `rear_track_m`", TRACK_M),
    ("SEAT_OFFSET_M", "vehicle `seat_forward_of_cog_m`, `seat_left_of_cog_m`", SEAT_OFFSET_M),
    ("GRAVITY_M_PER_S2", "vehicle `gravity_m_per_s2`", GRAVITY_M_PER_S2),
    ("COG_HEIGHT_M", "vehicle `cog_height_m`", COG_HEIGHT_M),
    ("PAYLOAD_MASS_KG", "`payload.mass_kg`", PAYLOAD_MASS_KG),
    ("PAYLOAD_AHEAD_M", "`payload.ahead_of_front_axle_m`", PAYLOAD_AHEAD_M),
    ("PAYLOAD_LEFT_M", "`payload.left_of_centre_m`", PAYLOAD_LEFT_M),
    ("PAYLOAD_HEIGHT_M", "`payload.height_m`", PAYLOAD_HEIGHT_M),
    ("PAYLOAD_CUBE_SIDE_M", "`payload.cube_side_m`", PAYLOAD_CUBE_SIDE_M),
    ("STATIC_DEFLECTION_CM", "`constraints.max_static_deflection_cm`, `min_static_deflection_cm`", STATIC_DEFLECTION_CM),
    ("STIFFNESS_RANGE_CM", "`constraints.stiffness_range_cm`", STIFFNESS_RANGE_CM),
    ("CONSTRAINT_STIFFNESS_N_PER_CM", "`constraints.min_stiffness_n_per_cm`, `stability_stiffness_n_per_cm`", CONSTRAINT_STIFFNESS_N_PER_CM),
    ("DESIGN_LOAD_N", "`constraints.design_load_n`", DESIGN_LOAD_N),
    ("OBJECTIVE_WEIGHT", "each of `weights`", OBJECTIVE_WEIGHT),
    ("SPLIT_RATIO", "`design.split_ratio`", SPLIT_RATIO),
    ("CAPACITY_FACTOR", "optimisation `constraints.capacity_factor`", CAPACITY_FACTOR),
    ("PEAK_FORCE_FACTOR", "optimisation `constraints.max_peak_force_factor`", PEAK_FORCE_FACTOR),
    ("ROBUST_SAMPLES", "optimisation `problem.robust.samples`", ROBUST_SAMPLES),
    ("ROBUST_TOLERANCE", "`problem.robust.stiffness_tolerance`, `damping_tolerance`", ROBUST_TOLERANCE),
    ("ROBUST_QUANTILE", "`problem.robust.quantile`", ROBUST_QUANTILE),
    ("SENSITIVITY_SAMPLES", "`sensitivity --samples`", SENSITIVITY_SAMPLES),
    ("SENSITIVITY_SEED", "`sensitivity --seed`", SENSITIVITY_SEED),
    ("SENSITIVITY_BOOTSTRAP", "`sensitivity --bootstrap`", SENSITIVITY_BOOTSTRAP),
    ("MORRIS_TRAJECTORIES", "`sensitivity --trajectories`", MORRIS_TRAJECTORIES),
    ("MORRIS_LEVELS", "`sensitivity --levels`", MORRIS_LEVELS),
    ("SENSITIVITY_RADIUS", "`sensitivity --radius`", SENSITIVITY_RADIUS),
    ("TRACE_ACCEL_MS2", "trace samples (`traces/*.csv` `accel_ms2`)", TRACE_ACCEL_MS2),
    ("GAMMA_RMS_MS2", "`gamma_rms.csv` `gamma_rms_ms2`", GAMMA_RMS_MS2),
    ("NOISE_MS2", "`measured.toml` `noise_ms2`, `synth --noise`", NOISE_MS2),
    ("TRACE_RATE_HZ", "trace sampling rate (from `time_s`)", TRACE_RATE_HZ),
    ("RUNS_PER_SPEED", "`synth --runs`", RUNS_PER_SPEED),
    ("SPEED_JITTER", "`synth --jitter`", SPEED_JITTER),
    ("OCCUPANT_MASS_KG", "seat file `occupant.mass_kg`, `support_mass_kg`, `moving_mass_kg`", OCCUPANT_MASS_KG),
    ("SEAT_FRAME_MASS_KG", "seat file `suspension.frame_mass_kg`", SEAT_FRAME_MASS_KG),
    ("SEAT_STIFFNESS_N_PER_M", "seat file `suspension.`, `cushion.`, `occupant.stiffness_n_per_m`; `seat.*_stiffness_n_per_m`", SEAT_STIFFNESS_N_PER_M),
    ("SEAT_DAMPING_N_S_PER_M", "seat file `*.damping_n_s_per_m`, `suspension.stop_damping_n_s_per_m`; `seat.*_damping_n_s_per_m`", SEAT_DAMPING_N_S_PER_M),
    ("SEAT_STOP_STIFFNESS_N_PER_M", "seat file `suspension.stop_stiffness_n_per_m`", SEAT_STOP_STIFFNESS_N_PER_M),
    ("SEAT_TRAVEL_M", "seat file `suspension.travel_m`; `seat.suspension_travel_m`", SEAT_TRAVEL_M),
    ("FLOOR_GD_N0_M3", "floor `gd_n0_m3`", FLOOR_GD_N0_M3),
    ("FLOOR_WAVINESS", "floor `waviness`", FLOOR_WAVINESS),
    ("FLOOR_N_MIN_CYCLES_PER_M", "floor `n_min_cycles_per_m`", FLOOR_N_MIN_CYCLES_PER_M),
    ("FLOOR_N_MAX_CYCLES_PER_M", "floor `n_max_cycles_per_m`", FLOOR_N_MAX_CYCLES_PER_M),
    ("FLOOR_LENGTH_M", "floor `length_m`", FLOOR_LENGTH_M),
    ("FLOOR_CORRELATION", "floor `left_right_correlation`", FLOOR_CORRELATION),
    ("SHIFT_WARM_UP_S", "shift `warm_up_s`", SHIFT_WARM_UP_S),
    ("SEGMENT_HOURS", "segment `hours`", SEGMENT_HOURS),
    ("SEGMENT_SHARE", "segment `share`", SEGMENT_SHARE),
    ("EVENTS_PER_HOUR", "event `per_hour`", EVENTS_PER_HOUR),
    ("EVENT_HEIGHT_M", "event `height_m`", EVENT_HEIGHT_M),
    ("EVENT_LENGTH_M", "event `length_m`", EVENT_LENGTH_M),
];

/// The reference's table of ranges (one row per entry of [`ALL`]).
pub fn markdown_table() -> String {
    let mut s = String::from(
        "| limit | applies to | min | max | unit | usual (warns outside) | why |\n|---|---|---|---|---|---|---|\n",
    );
    for (name, applies, l) in ALL {
        let usual = l.usual.map_or(String::new(), |(a, b)| {
            format!("{} – {}", fmt_num(a), fmt_num(b))
        });
        s.push_str(&format!(
            "| `{name}` | {applies} | {} | {} | {} | {usual} | {} |\n",
            fmt_num(l.lo),
            fmt_num(l.hi),
            l.unit,
            l.reason
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rounded to its significant digits, a map's round-off goes and zero stays zero.
    #[test]
    fn significant_digits_round_and_keep_zero() {
        assert_eq!(fmt_significant(74.00000000000045, 6), "74");
        assert_eq!(fmt_significant(4000.000000364245, 4), "4000");
        assert_eq!(fmt_significant(299.66341398821385, 4), "299.7");
        assert_eq!(fmt_significant(0.0, 4), "0");
        assert_eq!(fmt_significant(-0.0123456, 3), "-0.0123");
    }

    /// Every `pub const NAME: Limit` of this folder is in [`ALL`] (so in the reference table),
    /// and docs/reference/limits.md carries the table generated from [`ALL`]: documented and
    /// checked ranges cannot drift apart.
    #[test]
    fn every_limit_is_in_the_reference_table() {
        let sources = [
            include_str!("simulation.rs"),
            include_str!("tire_vehicle.rs"),
            include_str!("studies.rs"),
            include_str!("sensitivity.rs"),
            include_str!("measured.rs"),
            include_str!("seat.rs"),
            include_str!("shift.rs"),
        ];
        let declared: Vec<&str> = sources
            .iter()
            .flat_map(|s| s.lines())
            .filter_map(|l| l.strip_prefix("pub const "))
            .filter_map(|l| l.strip_suffix(": Limit = Limit {"))
            .collect();
        assert!(declared.len() >= 30, "{declared:?}");
        for name in &declared {
            assert!(
                ALL.iter().any(|(n, ..)| n == name),
                "{name} is declared but missing from limits::ALL (and so from the reference table)"
            );
        }
        let reference = include_str!("../../docs/reference/limits.md");
        let table = markdown_table();
        assert!(
            reference.contains(&table),
            "docs/reference/limits.md's table differs from limits::markdown_table(); replace it with:\n{table}"
        );
    }

    #[test]
    fn limits_are_ordered_and_usual_ranges_inside() {
        for (name, _, l) in ALL {
            assert!(l.lo < l.hi, "{name}");
            if let Some((a, b)) = l.usual {
                assert!(l.lo <= a && a < b && b <= l.hi, "{name}");
            }
            assert!(!l.reason.is_empty(), "{name}");
        }
    }

    #[test]
    fn check_names_field_value_and_range() {
        let e = SPEED_KMH.check("--speed", 1e-5).unwrap_err();
        assert_eq!(e.field, "--speed");
        assert!(e.to_string().contains("1e-5"), "{e}");
        assert!(e.to_string().contains("[0.5, 30] km/h"), "{e}");
        assert!(SPEED_KMH.check("--speed", f64::NAN).is_err());
        assert_eq!(SPEED_KMH.check("--speed", 0.5), Ok(0.5));
        let e = BUDGET.check_count("budget", u64::MAX).unwrap_err();
        assert!(e.to_string().contains("18446744073709551615"), "{e}");
        assert!(DAMPING_N_S_PER_M.warn_outside("d", 0.0).is_some());
        assert!(DAMPING_N_S_PER_M.warn_outside("d", 1600.0).is_none());
    }

    #[test]
    fn thread_counts_from_flag_and_environment() {
        use std::ffi::OsStr;
        assert_eq!(threads(None, None), Ok(None));
        assert_eq!(threads(None, Some(OsStr::new("4"))), Ok(Some(4)));
        assert_eq!(threads(Some(2), Some(OsStr::new("4"))), Ok(Some(2)));
        let e = threads(None, Some(OsStr::new("abc"))).unwrap_err();
        assert_eq!(e.field, "RAYON_NUM_THREADS");
        let e = threads(Some(8), Some(OsStr::new("abc"))).unwrap_err();
        assert_eq!(e.field, "RAYON_NUM_THREADS");
        assert!(threads(Some(100_000), None).is_err());
        assert!(threads(Some(0), None).is_err());
        assert!(threads(None, Some(OsStr::new("0"))).is_err());
    }
}
