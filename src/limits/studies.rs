//! Ranges of optimisation studies [R §V]: a run's budget, batch and population, design
//! bounds, constraints, objective weights and robust objectives; and of a study's figures.

use super::Limit;

// ---- runs and figures ---------------------------------------------------------------------------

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

// ---- design bounds, constraints, objective --------------------------------------------------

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

/// Load-capacity factor of an optimisation study (`constraints.capacity_factor`): the law must stay
/// monotone up to this multiple of the rated-load static wheel load. Below 1 it is no margin; above
/// 5 no tire is specified that way.
pub const CAPACITY_FACTOR: Limit = Limit {
    lo: 1.0,
    hi: 5.0,
    unit: "x the laden static wheel load",
    reason: "a margin over the rated-load wheel load (1.8 in envelope.toml)",
    usual: None,
};

/// Peak-force limit of an optimisation study: the largest contact force of a wheel over its sweeps
/// as a multiple of its largest static load. The peak is never below the static load (the rest
/// phase is sampled), so a factor below 1 admits nothing; above 10 it constrains nothing the 15 cm
/// obstacle can produce (over the default sweep, unladen and with 2000 kg, the built-in sets peak
/// at 2.54 (mixed), 2.57 (pneumatic), 3.16 (solid)).
pub const PEAK_FORCE_FACTOR: Limit = Limit {
    lo: 1.0,
    hi: 10.0,
    unit: "x the wheel's largest static load",
    reason: "the peak is at least the static load; the built-in sets reach 2.5-3.2",
    usual: None,
};

/// Size of a robust objective's fixed sample: every evaluation simulates the design once per
/// condition, so 256 is already 256 sweeps per design.
pub const ROBUST_SAMPLES: Limit = Limit {
    lo: 1.0,
    hi: 256.0,
    unit: "conditions",
    reason: "each condition is one more sweep per evaluation",
    usual: None,
};

/// Relative half-width of a manufacturing tolerance (law or damping): ±5 % on stiffness and ±10 %
/// on damping are typical; beyond ±50 % it is another tire.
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

/// Stiffness floors of the constraints (N/cm): k_min and the stability floor; the same scale as
/// the laws' c1.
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
