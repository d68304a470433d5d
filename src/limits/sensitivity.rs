//! Ranges of a sensitivity analysis (`tirelab sensitivity`): Sobol samples, seed and bootstrap,
//! Morris trajectories and levels, and the neighbourhood's radius.

use super::Limit;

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
