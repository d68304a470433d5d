//! Ranges of the runs and the numerics: travel speeds and sweeps, worker threads and shards,
//! the integrators' steps and tolerance, and the output sample rate.

use super::Limit;
use crate::error::InputError;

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

/// RK4 step (ms). Against the reference figures (docs/model.md#reference-figures), 3.5 ms is within
/// 0.1 % of the converged γRMS and 10 ms within 1 %; beyond 10 ms the step is as long as the
/// obstacle crossing at 30 km/h (18 ms) and γRMS goes wrong silently (−28 % at 50 ms, measured).
/// Below 0.01 ms a 0.5 km/h run takes millions of steps for no gain (0.3 s per run at 0.01 ms; 1e-6
/// ms ran for minutes).
pub const RK4_STEP_MS: Limit = Limit {
    lo: 0.01,
    hi: 10.0,
    unit: "ms",
    reason: "docs/model.md#integrator: 10 ms is within 1 % of the converged answer; below 0.01 ms a run takes millions of steps",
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

/// Output sample rate of the seat acceleration (Hz): 1000, the rate of the γRMS criterion
/// (docs/model.md#gamma-rms). The ISO 2631-1 Wk band ends at 100 Hz, so at least 200 Hz; above 100
/// kHz the record only costs memory.
pub const SAMPLE_RATE_HZ: Limit = Limit {
    lo: 200.0,
    hi: 100_000.0,
    unit: "Hz",
    reason: "docs/model.md#gamma-rms samples at 1 kHz; the Wk band reaches 100 Hz (Nyquist 200 Hz)",
    usual: None,
};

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
