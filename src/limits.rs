//! Plausible ranges of every numeric input, in one place, each with its reason [issue #8 §2-3].
//!
//! A value outside its range is bad input (exit 2, naming the field); it must never surface
//! later as "integrator step size underflow" or "diverged". Where a value is legal but
//! suspicious, the caller warns on standard error (see [`Limit::warn_outside`], [`warn_once`]).
//!
//! The README's "Bad input" table is generated from [`ALL`] ([`markdown_table`]) and a unit test
//! keeps the two equal, so the documented ranges cannot drift from the checked ones.

use std::collections::BTreeSet;
use std::sync::Mutex;

use crate::error::InputError;

/// A closed range `[lo, hi]` with its unit and why it is what it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    pub lo: f64,
    pub hi: f64,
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

// ---------------------------------------------------------------------------------------------
// Runs and numerics
// ---------------------------------------------------------------------------------------------

/// Travel speed of a run (km/h). Below 0.5 km/h a run lasts minutes of simulated time for
/// nothing (the record is the crossing time plus 2 s); above 30 km/h the model (no tire slip,
/// forklift truck) does not apply.
pub const SPEED_KMH: Limit = Limit {
    lo: 0.5,
    hi: 30.0,
    unit: "km/h",
    reason: "a forklift truck's travel speeds; the model has no tire slip",
    usual: None,
};

/// Speeds of one sweep: each is one run (about 5 ms); 10 000 is a dense sweep of minutes.
pub const SPEED_COUNT: Limit = Limit {
    lo: 1.0,
    hi: 10_000.0,
    unit: "speeds",
    reason: "each speed is one simulation; more is a typing error in the step",
    usual: None,
};

/// Worker threads (`--threads`, `RAYON_NUM_THREADS`). Results do not depend on it; beyond 256
/// threads only add scheduling overhead (and 100 000 took minutes to start).
pub const THREADS: Limit = Limit {
    lo: 1.0,
    hi: 256.0,
    unit: "threads",
    reason: "results do not depend on the thread count; more threads than cores only add overhead",
    usual: None,
};

/// Shards of a sharded study (`--shard I/N`, `--shard-count`, `SLURM_ARRAY_TASK_COUNT`): a
/// study has a few hundred to a few thousand independent items; beyond 10 000 shards most would
/// be empty, and a merge opens one folder per shard.
pub const SHARD_COUNT: Limit = Limit {
    lo: 1.0,
    hi: 10_000.0,
    unit: "shards",
    reason: "one batch task per shard; more shards than items leave shards empty",
    usual: None,
};

/// RK4 step (ms). [conv §8]: 3.5 ms is within 0.1 % of the converged γRMS and 10 ms within 1 %;
/// beyond 10 ms the step is as long as the obstacle crossing at 30 km/h (18 ms) and γRMS goes
/// wrong silently (−28 % at 50 ms, measured). Below 0.01 ms a 0.5 km/h run takes millions of
/// steps for no gain (0.3 s per run at 0.01 ms; 1e-6 ms ran for minutes).
pub const RK4_STEP_MS: Limit = Limit {
    lo: 0.01,
    hi: 10.0,
    unit: "ms",
    reason: "conv §8: 10 ms is within 1 % of the converged answer; below 0.01 ms a run takes millions of steps",
    usual: None,
};

/// DOPRI5 tolerance, relative to the 1 cm / 10 mrad / 0.1 m/s state scales. Above 1e-2 the
/// error control is off in the first digit; below 1e-10 it asks for more than f64 round-off
/// gives near the contact kinks (1e-14 ended in "step size underflow", measured).
pub const DOPRI5_TOLERANCE: Limit = Limit {
    lo: 1e-10,
    hi: 1e-2,
    unit: "(relative)",
    reason: "above 1e-2 the answer is off in the first digit; below 1e-10 round-off defeats the error control",
    usual: None,
};

/// DOPRI5 largest step (s): the library knob [`crate::sim::Method::Dopri5`]; 0.05 s (the
/// default) already lets the controller take its longest steps in the free decay.
pub const DOPRI5_MAX_STEP_S: Limit = Limit {
    lo: 1e-4,
    hi: 0.05,
    unit: "s",
    reason:
        "a cap on the adaptive step; 0.05 s is the default, below 0.1 ms the adaptivity is lost",
    usual: None,
};

/// Output sample rate of the seat acceleration (Hz) [conv §5]: 1000. The ISO 2631-1 Wk band
/// ends at 100 Hz, so at least 200 Hz; above 100 kHz the record only costs memory.
pub const SAMPLE_RATE_HZ: Limit = Limit {
    lo: 200.0,
    hi: 100_000.0,
    unit: "Hz",
    reason: "conv §5 samples at 1 kHz; the Wk band reaches 100 Hz (Nyquist 200 Hz)",
    usual: None,
};

/// Evaluations of one optimisation run (`budget`). One evaluation is a 14-speed sweep (about
/// 0.1 s of CPU): 100 000 is days of work; 1e11 aborted and 2^63 panicked before this bound.
pub const BUDGET: Limit = Limit {
    lo: 1.0,
    hi: 100_000.0,
    unit: "evaluations",
    reason: "one evaluation is a full speed sweep; 100000 is days of computing",
    usual: None,
};

/// Points per parallel batch of an optimisation run (`batch`): at most one per thread is useful.
pub const BATCH: Limit = Limit {
    lo: 1.0,
    hi: 256.0,
    unit: "points",
    reason: "one point per worker thread; more than the thread limit only delays the optimiser's feedback",
    usual: None,
};

/// NSGA-II's population (`population`): binary tournaments need a few distinct members; one
/// generation of 1000 designs is already ~100 s of CPU (0.1 s per evaluation).
pub const POPULATION: Limit = Limit {
    lo: 4.0,
    hi: 1000.0,
    unit: "designs",
    reason: "binary tournaments need a few members; one generation of 1000 is ~100 s of CPU",
    usual: None,
};

/// Deflection range of a `load_curves` figure (cm): the tire radii are 27 and 34 cm.
pub const PLOT_DEFLECTION_CM: Limit = Limit {
    lo: 0.1,
    hi: 50.0,
    unit: "cm",
    reason: "a tire deflects at most its radius (27 / 34 cm on the FD20)",
    usual: None,
};

// ---------------------------------------------------------------------------------------------
// Tires [R §II], [conv §3-4]
// ---------------------------------------------------------------------------------------------

/// Unloaded wheel radius (m): 0.34 / 0.27 on the FD20 [conv §1]; industrial-truck wheels run
/// from about 0.1 m (small solid tires) to 0.6 m; above 1 m it is not a forklift wheel.
pub const TIRE_RADIUS_M: Limit = Limit {
    lo: 0.05,
    hi: 1.0,
    unit: "m",
    reason: "forklift wheels: 0.27 / 0.34 m on the FD20 (conv §1)",
    usual: Some((0.1, 0.6)),
};

/// Shock advance Δ (m) [App. 4]: 0.045 to 0.07 in [conv §4]; it must also stay below the radius.
pub const SHOCK_ADVANCE_M: Limit = Limit {
    lo: 0.0,
    hi: 0.3,
    unit: "m",
    reason: "the half-extension of the virtual obstacle: 0.045-0.07 m in conv §4",
    usual: Some((0.0, 0.15)),
};

/// Viscous damping C of one tire (N s/m): 1600 / 2500 / 3000 in [conv §4], 1000-5000 in the
/// report's study [R §V-2]. The critical damping of one FD20 wheel station is about
/// 2 √(k m/4) ≈ 45 000 N s/m: 1e5 is twice it, a rigid link rather than a tire (1e12 hung the
/// adaptive integrator).
pub const DAMPING_N_S_PER_M: Limit = Limit {
    lo: 0.0,
    hi: 1e5,
    unit: "N s/m",
    reason: "conv §4: 1600-3000; twice the critical damping of a wheel station is 1e5",
    usual: Some((100.0, 20_000.0)),
};

/// Linear coefficient c1 of the load law (N/cm) [R §II-2]: 2947-9454 in the report; 1e5 is the
/// "near rigid" tire of [conv §9]. Below 100 N/cm the truck's weight sinks a tire beyond its
/// radius.
pub const LAW_C1_N_PER_CM: Limit = Limit {
    lo: 100.0,
    hi: 1e5,
    unit: "N/cm",
    reason: "R §II-2: 2947-9454 N/cm; 1e5 is the near-rigid tire of conv §9",
    usual: Some((1000.0, 20_000.0)),
};

/// Quadratic coefficient c2 (N/cm²): −1570 to 5188 in the report [R §II-2, §V-1-3].
pub const LAW_C2_N_PER_CM2: Limit = Limit {
    lo: -2e4,
    hi: 2e4,
    unit: "N/cm²",
    reason: "R §II-2, §V-1-3: -1570 to 5188 N/cm²",
    usual: None,
};

/// Cubic coefficient c3 (N/cm³): −86 to 810 in the report [R §II-2].
pub const LAW_C3_N_PER_CM3: Limit = Limit {
    lo: -1e4,
    hi: 1e4,
    unit: "N/cm³",
    reason: "R §II-2: -86 to 810 N/cm³",
    usual: None,
};

/// A shape-factor coefficient (a0..a5, dimensionless) [R §II-1]: |a_i| ≤ 28.1 in [conv §4]. The
/// clamped polynomial is a fraction in [0, 1]; far larger coefficients are a typing error (and
/// 1e300 overflows to NaN forces).
pub const SHAPE_COEFFICIENT: Limit = Limit {
    lo: -100.0,
    hi: 100.0,
    unit: "",
    reason: "conv §4: the measured coefficients are within ±28.1",
    usual: None,
};

// ---------------------------------------------------------------------------------------------
// Vehicle [R §I], [conv §1, §9]
// ---------------------------------------------------------------------------------------------

/// Total mass (kg): 3420 for the FD20 [R §I-1]; counterbalance forklift trucks weigh 1-50 t,
/// the smallest stackers about 0.5 t. A lighter body on stiff, heavily damped tires has modes
/// of 1e5 1/s that no explicit integrator crosses in reasonable time (measured: 100 kg with
/// 1e5 N s/m dampers gives |λ| = 2.8e5 1/s).
pub const VEHICLE_MASS_KG: Limit = Limit {
    lo: 500.0,
    hi: 50_000.0,
    unit: "kg",
    reason: "R §I-1: 3420 kg; forklift trucks weigh 1-50 t",
    usual: Some((1000.0, 50_000.0)),
};

/// Roll / pitch inertia about the CoG (kg m²): 1450 / 3100 for the FD20 [R §I-3].
pub const INERTIA_KG_M2: Limit = Limit {
    lo: 1.0,
    hi: 1e6,
    unit: "kg m²",
    reason: "R §I-3: 1450 / 3100 kg m²",
    usual: None,
};

/// Radius of gyration √(I/m) of roll and pitch (m): 0.65 / 0.95 for the FD20 [R §I-3], 1.19 laden
/// [conv §9]. A body of a few metres cannot have 3 m; a truck about 1 m wide cannot have less
/// than 0.25 m, and below it the roll/pitch modes reach hundreds of hertz (a tiny inertia) and
/// the integrator crawls.
pub const GYRATION_RADIUS_M: Limit = Limit {
    lo: 0.25,
    hi: 3.0,
    unit: "m",
    reason: "√(I/m): 0.65 m roll, 0.95 m pitch for the FD20 (R §I-3)",
    usual: None,
};

/// Wheelbase (m): 1.675 for the FD20 [A6].
pub const WHEELBASE_M: Limit = Limit {
    lo: 0.5,
    hi: 5.0,
    unit: "m",
    reason: "A6: 1.675 m for the FD20",
    usual: None,
};

/// Front / rear track between tire centres (m): 0.965 / 0.94 for the FD20 [A6, conv §1].
pub const TRACK_M: Limit = Limit {
    lo: 0.3,
    hi: 3.0,
    unit: "m",
    reason: "conv §1: 0.965 / 0.94 m for the FD20",
    usual: None,
};

/// Seat-base accelerometer forward / left of the CoG (m): −0.13 / 0.32 [R §III-1]. The seat is
/// on the chassis, so within a few metres of the CoG (1e6 m was accepted before).
pub const SEAT_OFFSET_M: Limit = Limit {
    lo: -3.0,
    hi: 3.0,
    unit: "m",
    reason: "R §III-1: -0.13 / 0.32 m; the seat is on the chassis",
    usual: None,
};

/// Gravity (m/s²): 9.81 [conv §1]; the Earth's surface spans 9.78 (equator) to 9.83 (poles).
pub const GRAVITY_M_PER_S2: Limit = Limit {
    lo: 9.7,
    hi: 9.9,
    unit: "m/s²",
    reason: "Earth's surface gravity is 9.78-9.83 m/s²; the report uses 9.81",
    usual: None,
};

/// Height of the truck's own CoG above the ground (m): 0.64 for the FD20 [R §I-2-3].
pub const COG_HEIGHT_M: Limit = Limit {
    lo: 0.05,
    hi: 5.0,
    unit: "m",
    reason: "R §I-2-3: 0.64 m for the FD20",
    usual: None,
};

/// Payload mass (kg) [conv §9]: the FD20 is rated 2000 kg; counterbalance trucks carry up to
/// about their own mass, so more than 5000 kg is unusual and more than 20 000 kg is not a
/// forklift load.
pub const PAYLOAD_MASS_KG: Limit = Limit {
    lo: 0.0,
    hi: 20_000.0,
    unit: "kg",
    reason: "conv §9: the FD20 is rated 2000 kg",
    usual: Some((0.0, 5000.0)),
};

/// Payload CoG ahead of the front axle (m) [conv §9]: 0.95 (fork face 0.45 m + load centre
/// 0.5 m). Load centres run to about 1.2 m; negative is a load behind the front axle.
pub const PAYLOAD_AHEAD_M: Limit = Limit {
    lo: -1.0,
    hi: 3.0,
    unit: "m",
    reason: "conv §9: 0.95 m (fork face 0.45 m + 0.5 m load centre)",
    usual: Some((0.0, 1.5)),
};

/// Payload CoG left of the centre line (m) [conv §9]: 0.
pub const PAYLOAD_LEFT_M: Limit = Limit {
    lo: -1.0,
    hi: 1.0,
    unit: "m",
    reason: "conv §9: 0 (on the centre line); the forks are about 1 m wide",
    usual: None,
};

/// Payload CoG height (m) [conv §9]: 0.6 in travel, lift + 0.5 raised (3.5 m at a 3.0 m lift);
/// forklift masts lift to about 7.5 m.
pub const PAYLOAD_HEIGHT_M: Limit = Limit {
    lo: 0.05,
    hi: 8.0,
    unit: "m",
    reason: "conv §9: 0.6 m in travel, 3.5 m raised; masts lift to about 7.5 m",
    usual: None,
};

/// Side of the payload cube (m) [conv §9]: 1.0.
pub const PAYLOAD_CUBE_SIDE_M: Limit = Limit {
    lo: 0.1,
    hi: 3.0,
    unit: "m",
    reason: "conv §9: a 1 m cube (a pallet load)",
    usual: None,
};

// ---------------------------------------------------------------------------------------------
// Optimisation studies: design bounds, constraints, objective [R §V]
// ---------------------------------------------------------------------------------------------

/// Static-deflection limits of a design (cm): the report's static points are 1.1-1.9 cm
/// [R §V-1-3]; a tire deflects at most its radius (27 / 34 cm).
pub const STATIC_DEFLECTION_CM: Limit = Limit {
    lo: 0.01,
    hi: 20.0,
    unit: "cm",
    reason: "R §V-1-3: static points of 1.1-1.9 cm; a tire deflects less than its radius",
    usual: None,
};

/// Working range of the positive-stiffness certificate (cm): 4 cm by default.
pub const STIFFNESS_RANGE_CM: Limit = Limit {
    lo: 0.1,
    hi: 30.0,
    unit: "cm",
    reason: "the deflections a tire sees (4 cm by default); less than the radius",
    usual: None,
};

/// Stiffness floors of the constraints (N/cm): k_min and the stability floor; the same scale as
/// the laws' c1.
/// Load-capacity factor of an optimisation study (`constraints.capacity_factor`): the law must
/// stay monotone up to this multiple of the rated-load static wheel load [issue #9]. Below 1 it
/// is no margin; above 5 no tire is specified that way.
pub const CAPACITY_FACTOR: Limit = Limit {
    lo: 1.0,
    hi: 5.0,
    unit: "x the laden static wheel load",
    reason: "a margin over the rated-load wheel load (1.8 in envelope.toml)",
    usual: None,
};

/// Peak-force limit of an optimisation study: the largest contact force of a wheel over its
/// sweeps as a multiple of its largest static load [issue #9]. The peak is never below the
/// static load (the rest phase is sampled), so a factor below 1 admits nothing; above 10 it
/// constrains nothing the 15 cm obstacle can produce (over the default sweep, unladen and
/// with 2000 kg, the built-in sets peak at 2.54 (mixed), 2.57 (pneumatic), 3.16 (solid)).
pub const PEAK_FORCE_FACTOR: Limit = Limit {
    lo: 1.0,
    hi: 10.0,
    unit: "x the wheel's largest static load",
    reason: "the peak is at least the static load; the built-in sets reach 2.5-3.2",
    usual: None,
};

/// Size of a robust objective's fixed sample [issue 10 §3]: every evaluation simulates the design
/// once per condition, so 256 is already 256 sweeps per design.
pub const ROBUST_SAMPLES: Limit = Limit {
    lo: 1.0,
    hi: 256.0,
    unit: "conditions",
    reason: "each condition is one more sweep per evaluation",
    usual: None,
};

/// Relative half-width of a manufacturing tolerance (law or damping) [issue 10 §3]: ±5 % on
/// stiffness and ±10 % on damping are typical; beyond ±50 % it is another tire.
pub const ROBUST_TOLERANCE: Limit = Limit {
    lo: 0.0,
    hi: 0.5,
    unit: "(fraction)",
    reason: "±5 % stiffness, ±10 % damping are typical; ±50 % is another tire",
    usual: None,
};

/// Quantile of a robust objective: a high quantile (0.9) guards the worse-built tires; below the
/// median it would reward the lucky ones.
pub const ROBUST_QUANTILE: Limit = Limit {
    lo: 0.5,
    hi: 1.0,
    unit: "",
    reason: "a high quantile guards the worse-built tires",
    usual: None,
};

pub const CONSTRAINT_STIFFNESS_N_PER_CM: Limit = Limit {
    lo: 1.0,
    hi: 1e5,
    unit: "N/cm",
    reason: "the scale of the laws' c1 (R §II-2: 2947-9454 N/cm)",
    usual: None,
};

/// Design wheel load (N): 8500 N is the report's static point [R §V-1-3].
pub const DESIGN_LOAD_N: Limit = Limit {
    lo: 100.0,
    hi: 2e5,
    unit: "N",
    reason: "R §V-1-3: 8500 N per wheel; 2e5 N is 20 t on one wheel",
    usual: None,
};

/// Weight of one speed in a weighted objective: only the ratios matter; bounded so the sum stays
/// finite.
pub const OBJECTIVE_WEIGHT: Limit = Limit {
    lo: 0.0,
    hi: 1e6,
    unit: "",
    reason: "only the ratios matter (e.g. a site's speed distribution)",
    usual: None,
};

/// Rear/front law ratio of `split = "ratio"` designs [R §V-1-2]: the report's pairs span
/// 5000/7500 = 0.67 to 1.5.
pub const SPLIT_RATIO: Limit = Limit {
    lo: 0.1,
    hi: 10.0,
    unit: "rear/front",
    reason: "R §V-1-2: front/rear pairs from 0.67 to 1.5",
    usual: None,
};

// ---- sensitivity analysis ---------------------------------------------------------------------

/// Base samples N of a Sobol analysis (`--samples`, a power of two): N (d + 2) evaluations.
/// At least 4 rows for a bootstrap to resample; sobol_burley's sequence has 2^16 points.
pub const SENSITIVITY_SAMPLES: Limit = Limit {
    lo: 4.0,
    hi: 65_536.0,
    unit: "samples (a power of two)",
    reason:
        "N (d + 2) evaluations; the Owen-scrambled Sobol sequence (sobol_burley) has 2^16 points",
    usual: None,
};

/// Seed of a sensitivity analysis (`--seed`): sobol_burley scrambles with a 32-bit seed.
pub const SENSITIVITY_SEED: Limit = Limit {
    lo: 0.0,
    hi: 4_294_967_295.0,
    unit: "",
    reason: "the Sobol scramble takes a 32-bit seed",
    usual: None,
};

/// Bootstrap replicates of the intervals (`--bootstrap`): 2.5 % and 97.5 % percentiles need
/// at least 100; beyond 10 000 the interval ends move by less than their own sampling noise.
pub const SENSITIVITY_BOOTSTRAP: Limit = Limit {
    lo: 100.0,
    hi: 10_000.0,
    unit: "replicates",
    reason: "95 % percentile intervals need >= 100 replicates; 10000 is plenty",
    usual: None,
};

/// Morris trajectories r (`--trajectories`): σ needs two elementary effects per variable; each
/// trajectory is d + 1 evaluations.
pub const MORRIS_TRAJECTORIES: Limit = Limit {
    lo: 2.0,
    hi: 10_000.0,
    unit: "trajectories",
    reason: "σ needs two elementary effects; each trajectory costs d + 1 evaluations",
    usual: None,
};

/// Morris grid levels p (`--levels`, even): 4 is the usual choice [Saltelli et al. 2008].
pub const MORRIS_LEVELS: Limit = Limit {
    lo: 2.0,
    hi: 64.0,
    unit: "levels (even)",
    reason: "an even p makes the step p/(2(p-1)) land on the grid; 4 is usual",
    usual: None,
};

/// Half-width of a sensitivity neighbourhood (`--radius`), a fraction of each variable's
/// range: 0.5 around the centre is the whole box; below 0.1 % the objective's changes are
/// at the integrator's tolerance.
pub const SENSITIVITY_RADIUS: Limit = Limit {
    lo: 0.001,
    hi: 0.5,
    unit: "(fraction of the range)",
    reason: "0.5 around the centre is the whole box; below 1e-3 the changes are integration noise",
    usual: None,
};

/// Every limit above, by name, with the inputs it applies to: the README table is generated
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
];

/// The README's table of ranges (one row per entry of [`ALL`]).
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

/// Worker threads: `--threads` if given, else `RAYON_NUM_THREADS` if set, else `None` (all
/// cores). The variable is checked whenever it is set, even under `--threads`: rayon silently
/// ignores a value it cannot parse, and a typo there should not pass unseen.
pub fn threads(
    flag: Option<usize>,
    env: Option<&std::ffi::OsStr>,
) -> Result<Option<usize>, InputError> {
    let from_env = match env {
        None => None,
        Some(raw) => {
            let field = "RAYON_NUM_THREADS";
            let text = raw.to_string_lossy();
            let n: u64 = text.trim().parse().map_err(|_| {
                InputError::new(
                    field,
                    format!("{text:?}"),
                    format!("not a whole number: {}", THREADS.expected()),
                )
                .in_source("environment")
            })?;
            Some(
                THREADS
                    .check_count(field, n)
                    .map_err(|e| e.in_source("environment"))?,
            )
        }
    };
    match flag {
        Some(n) => THREADS.check_count("--threads", n as u64).map(Some),
        None => Ok(from_env),
    }
}

// ---- measurement sets and effects ----------------------------------------------------------
//
// The ranges of the measured-data format (`measured.toml`, `gamma_rms.csv`, `traces/*.csv`) and
// of the model extensions. The measurement-set reader enforces them, and `synth` checks its
// arguments against the same ranges, so that every set `synth` writes is one the reader
// accepts.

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
            "a low step: 1 mm to 5 cm, well below the rear wheel radius (0.27 m) [conv §2: 0.01 m]",
        ),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `pub const NAME: Limit` of this file is in [`ALL`] (so in the README table), and
    /// the README carries the table generated from [`ALL`]: documented and checked ranges
    /// cannot drift apart.
    #[test]
    fn every_limit_is_in_the_readme_table() {
        let source = include_str!("limits.rs");
        let declared: Vec<&str> = source
            .lines()
            .filter_map(|l| l.strip_prefix("pub const "))
            .filter_map(|l| l.strip_suffix(": Limit = Limit {"))
            .collect();
        assert!(declared.len() >= 30, "{declared:?}");
        for name in &declared {
            assert!(
                ALL.iter().any(|(n, ..)| n == name),
                "{name} is declared but missing from limits::ALL (and so from the README table)"
            );
        }
        let readme = include_str!("../README.md");
        let table = markdown_table();
        assert!(
            readme.contains(&table),
            "README.md's \"Bad input\" table differs from limits::markdown_table(); replace it with:\n{table}"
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
