//! The numerical settings every simulating workflow takes — integrator, tolerance, RK4 step,
//! worker threads — validated once, and the worker pool they run on.

use crate::error::{Error, InputError};
use crate::limits;
use crate::sim::{Method, SimParams};
use crate::truck::Truck;

use super::Front;

/// The integrators a request can choose (the closed set of `--method` / `method=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Integrator {
    /// Dormand–Prince 5(4), adaptive, stepping onto the contact kinks (default).
    #[default]
    Dopri5,
    /// Classical RK4, fixed step (reference).
    Rk4,
}

impl Integrator {
    /// The names a front end accepts, in order.
    pub const NAMES: [&'static str; 2] = ["dopri5", "rk4"];

    /// Parse a name (`dopri5`, `rk4`), naming the field `key` of `front` when it is unknown.
    pub fn parse(front: Front, key: &str, name: &str) -> Result<Self, Error> {
        match name {
            "dopri5" => Ok(Integrator::Dopri5),
            "rk4" => Ok(Integrator::Rk4),
            other => Err(front.bad(
                key,
                other,
                format!("expected one of {}", Self::NAMES.join(", ")),
            )),
        }
    }
}

/// Integrator settings and threads, as a front end received them.
#[derive(Debug, Clone, PartialEq)]
pub struct Numerics {
    /// The integrator.
    pub method: Integrator,
    /// DOPRI5 tolerance (relative to 1 cm / 10 mrad / 0.1 m/s state scales); default 1e-5.
    pub tolerance: f64,
    /// RK4 step (ms); default 1.
    pub step_ms: f64,
    /// Worker threads (`None`: `RAYON_NUM_THREADS`, else all cores). A signed number, so that a
    /// negative one is refused with the range rather than failing to convert.
    pub threads: Option<i64>,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            method: Integrator::Dopri5,
            tolerance: 1e-5,
            step_ms: 1.0,
            threads: None,
        }
    }
}

/// The DOPRI5 step cap every workflow uses (s).
const MAX_STEP_S: f64 = 0.05;

impl Numerics {
    /// The simulation settings, validated (`record_wheels`: keep the wheel histories).
    pub fn sim_params(&self, front: Front, record_wheels: bool) -> Result<SimParams, Error> {
        let method = match self.method {
            Integrator::Dopri5 => Method::Dopri5 {
                tolerance: self.tolerance,
                max_step_s: MAX_STEP_S,
                exact_output: false,
            },
            Integrator::Rk4 => Method::Rk4 {
                step_s: self.step_ms * 1e-3,
            },
        };
        let p = SimParams {
            method,
            record_wheels,
            ..Default::default()
        };
        p.validate()
            .map_err(|e| match (self.method, e.field.as_str()) {
                (Integrator::Rk4, "step_s") => front.bad(
                    "step_ms",
                    limits::fmt_num(self.step_ms),
                    limits::RK4_STEP_MS.expected(),
                ),
                (_, "tolerance") => {
                    front.bad("tolerance", limits::fmt_num(self.tolerance), e.reason)
                }
                _ => front.named(e),
            })?;
        Ok(p)
    }

    /// [`Self::sim_params`] for batch runs (no wheel histories, no contact statistics).
    pub fn batch_params(&self, front: Front) -> Result<SimParams, Error> {
        Ok(SimParams {
            contact_stats: false,
            ..self.sim_params(front, false)?
        })
    }

    /// The RK4 step against the truck's fastest mode ([`Truck::check_step`]).
    pub fn check_step(&self, front: Front, truck: &Truck, p: &SimParams) -> Result<(), Error> {
        truck.check_step(&p.method).map_err(|e| {
            front.named(InputError {
                field: front.arg("step_ms"),
                value: limits::fmt_num(self.step_ms),
                ..e
            })
        })
    }

    /// The worker count: the request's, else `RAYON_NUM_THREADS`, both checked against
    /// [`limits::THREADS`]; `None` leaves rayon's global pool (all cores).
    pub fn threads(&self, front: Front) -> Result<Option<usize>, Error> {
        threads(front, self.threads)
    }

    /// Run `f` on the request's worker pool; returns its result and the thread count.
    pub fn with_pool<T: Send>(
        &self,
        front: Front,
        f: impl FnOnce() -> T + Send,
    ) -> Result<(T, usize), Error> {
        with_pool(front, self.threads, f)
    }
}

/// `threads` (a request's) and `RAYON_NUM_THREADS`, checked against [`limits::THREADS`].
pub fn threads(front: Front, threads: Option<i64>) -> Result<Option<usize>, Error> {
    let env = std::env::var_os("RAYON_NUM_THREADS");
    let flag = match threads {
        Some(n) if n < 0 => {
            return Err(front.bad("threads", n, limits::THREADS.expected()));
        }
        Some(n) => Some(n as usize),
        None => None,
    };
    limits::threads(flag, env.as_deref()).map_err(|e| {
        if e.field == "--threads" {
            front.rename("threads", e)
        } else {
            e.into()
        }
    })
}

/// Run `f` on a pool of `threads` workers (checked by [`threads`]; `None`: rayon's global
/// pool). Returns the result and the thread count.
pub fn with_pool<T: Send>(
    front: Front,
    threads: Option<i64>,
    f: impl FnOnce() -> T + Send,
) -> Result<(T, usize), Error> {
    match self::threads(front, threads)? {
        None => Ok((f(), rayon::current_num_threads())),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| front.bad("threads", n, e.to_string()))?;
            Ok((pool.install(f), n))
        }
    }
}
