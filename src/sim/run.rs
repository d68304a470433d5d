//! One run over the course at constant speed: the outcome is a [`Response`].

use std::cell::RefCell;

use serde::{Deserialize, Serialize};

use super::equilibrium::Equilibrium;
use super::integrate::{
    horner, integrate, Dense, IntegrationError, IntegrationStats, Method, OdeSystem, SampleGrid,
};
use super::lanes::WheelLanes;
use super::model::{State, TruckModel, N_STATE};
use crate::error::{InputError, SimError};
use crate::tire::ContactTire;

/// Knobs of a simulation (one source of defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimParams {
    /// Integration method; default [`Method::DEFAULT`] (DOPRI5, tolerance 1e-5).
    pub method: Method,
    /// Output sample rate of the seat acceleration (Hz) (docs/model.md#gamma-rms): 1000.
    pub sample_rate_hz: f64,
    /// Skip the integration while the truck provably sits still at its static pose (before any
    /// print reaches an obstacle): exact, since the equilibrium is solved to 1e-11 m g.
    pub skip_rest: bool,
    /// Keep per-wheel deflection and force histories (for traces and plots).
    pub record_wheels: bool,
    /// Measure the time each wheel spends in the air (needs the contact geometry at every
    /// sample near an obstacle; off in the γRMS-only fast path).
    pub contact_stats: bool,
    /// Factor on the integration tolerance once every print is clear of the last obstacle's
    /// zone of influence for good (the free decay, docs/lab/integrator.md); 1 keeps one
    /// tolerance for the whole run.
    #[serde(default = "default_tail_tolerance_factor")]
    pub tail_tolerance_factor: f64,
}

fn default_tail_tolerance_factor() -> f64 {
    SimParams::default().tail_tolerance_factor
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            method: Method::DEFAULT,
            sample_rate_hz: 1000.0,
            skip_rest: true,
            record_wheels: false,
            contact_stats: true,
            tail_tolerance_factor: TAIL_TOLERANCE_FACTOR,
        }
    }
}

impl SimParams {
    /// Every knob inside its range in [`crate::limits`].
    pub fn validate(&self) -> Result<(), InputError> {
        self.method.validate()?;
        crate::limits::SAMPLE_RATE_HZ.check("sample_rate_hz", self.sample_rate_hz)?;
        let f = self.tail_tolerance_factor;
        if !(f.is_finite() && (1.0..=1000.0).contains(&f)) {
            return Err(InputError::new(
                "tail_tolerance_factor",
                f,
                "must be within 1..=1000",
            ));
        }
        Ok(())
    }
}

/// Default of [`SimParams::tail_tolerance_factor`], chosen by measurement
/// (docs/lab/integrator.md, "The looser tolerance in the free decay").
pub const TAIL_TOLERANCE_FACTOR: f64 = 10.0;

/// The model with a coarser error tolerance after `tail_from_s` (the free decay), where the
/// flat-ground right-hand side is used from `flat_from_s` on.
struct TailRelaxed<'a> {
    model: &'a TruckModel,
    /// The model's wheels as lanes: its right-hand side 4-wide, the same bits.
    lanes: WheelLanes,
    tail_from_s: f64,
    /// One micrometre of travel after `tail_from_s`: every print is then past the last
    /// obstacle's reach by far more than the ~1e-15 m rounding of the track positions, so no
    /// obstacle is in reach and the flat-ground evaluation gives the same bits.
    flat_from_s: f64,
    factor: f64,
}

impl OdeSystem<N_STATE> for TailRelaxed<'_> {
    #[inline(always)]
    fn rhs(&self, t: f64, y: &State) -> State {
        self.lanes.rhs(self.model, t, y, t >= self.flat_from_s)
    }
    #[inline(always)]
    fn switches(&self, t: f64, y: &State, g: &mut [f64; super::integrate::MAX_SWITCHES]) -> usize {
        if t >= self.flat_from_s {
            self.model.switches_flat(y, g)
        } else {
            self.model.switches(t, y, g)
        }
    }
    const FUSED_SWITCHES: bool = true;
    #[inline(always)]
    fn rhs_switches(
        &self,
        t: f64,
        y: &State,
        g: &mut [f64; super::integrate::MAX_SWITCHES],
    ) -> (State, usize) {
        if t >= self.flat_from_s {
            let n = self.model.switches_flat(y, g);
            (self.lanes.rhs(self.model, t, y, true), n)
        } else {
            self.lanes.rhs_switches(self.model, t, y, g)
        }
    }
    #[inline(always)]
    fn switch(&self, t: f64, y: &State, j: usize) -> f64 {
        self.model.switch(t, y, j)
    }
    #[inline(always)]
    fn tolerance_factor(&self, t: f64) -> f64 {
        if t >= self.tail_from_s {
            self.factor
        } else {
            1.0
        }
    }
}

/// Per-wheel histories at the output samples.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WheelTraces {
    /// Ground deflection R − z of FL, FR, RL, RR (m).
    pub deflection_m: Vec<[f64; 4]>,
    /// Total contact force of FL, FR, RL, RR (N).
    pub force_n: Vec<[f64; 4]>,
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Forward speed of the run (km/h).
    pub speed_kmh: f64,
    /// Sample interval (s); sample k is at t = k dt.
    pub dt_s: f64,
    /// Raw seat-base vertical acceleration (m/s², gravity removed) at each sample.
    pub seat_accel_ms2: Vec<f64>,
    /// Per-wheel deflection and force histories, when [`SimParams::record_wheels`] is on.
    pub wheels: Option<WheelTraces>,
    /// Max / min ground deflection of each wheel over the run (m), at the samples.
    pub max_deflection_m: [f64; 4],
    /// Smallest ground deflection R − z of each wheel over the run (m), at the samples;
    /// negative when the wheel centre rose above its radius.
    pub min_deflection_m: [f64; 4],
    /// Time each wheel spends with no elastic contact force (in the air), s; `None` when
    /// [`SimParams::contact_stats`] is off.
    pub air_time_s: Option<[f64; 4]>,
    /// Largest total contact force of each wheel over the run (N), at the samples: the
    /// elastic force with its damping, clipped at zero (docs/model.md#contact); `None` when
    /// [`SimParams::contact_stats`] is off. Feeds the peak-force constraint of optimisation
    /// studies.
    pub peak_force_n: Option<[f64; 4]>,
    /// Work the integrator did.
    pub stats: IntegrationStats,
    /// Integration started here (s); before it the truck sat at its static pose.
    pub integration_start_s: f64,
}

impl Response {
    /// Length of the record (s): the time of its last sample.
    pub fn duration_s(&self) -> f64 {
        (self.seat_accel_ms2.len().saturating_sub(1)) as f64 * self.dt_s
    }
}

/// Characteristic magnitudes of the state for error control: 1 cm, 10 mrad, 10 mrad,
/// 0.1 m/s, 0.1 rad/s, 0.1 rad/s.
pub const STATE_SCALE: State = [1e-2, 1e-2, 1e-2, 0.1, 0.1, 0.1];

/// Simulate one run of `model` starting at rest in `eq`.
pub fn simulate(
    model: &TruckModel,
    eq: &Equilibrium,
    params: &SimParams,
) -> Result<Response, SimError> {
    run(model, eq.state(), params.skip_rest, params, None)
}

/// Simulate one run of `model` from an arbitrary initial state `y0` (no rest-phase skipping:
/// the truck need not be at rest). For free-vibration checks and initial-condition studies.
pub fn simulate_from(
    model: &TruckModel,
    y0: State,
    params: &SimParams,
) -> Result<Response, SimError> {
    run(model, y0, false, params, None)
}

/// The right-hand-side calls of one run, recorded in order, with the run's response: replayed
/// on the model alone ([`RhsCalls::replay`]) they are the run's cost with no integrator around
/// it, the floor a sweep's time is measured against (benches/simulate.rs).
pub struct RhsCalls<'a> {
    sys: TailRelaxed<'a>,
    calls: Vec<(f64, State)>,
    response: Response,
}

impl<'a> RhsCalls<'a> {
    /// Run `model` from `eq` as [`simulate`] does (same steps, same bits), recording every
    /// right-hand-side call the integrator makes.
    pub fn record(
        model: &'a TruckModel,
        eq: &Equilibrium,
        params: &SimParams,
    ) -> Result<Self, SimError> {
        let calls = RefCell::new(vec![]);
        let response = run(model, eq.state(), params.skip_rest, params, Some(&calls))?;
        Ok(RhsCalls {
            sys: tail_relaxed(model, params),
            calls: calls.into_inner(),
            response,
        })
    }

    /// The calls recorded (the integrator's; the run's `rhs_evals` adds the static pose's one
    /// call when the run starts at rest).
    pub fn len(&self) -> usize {
        self.calls.len()
    }

    /// No call recorded (a run that never left its static pose).
    pub fn is_empty(&self) -> bool {
        self.calls.is_empty()
    }

    /// The run's response (its samples are those of [`simulate`]).
    pub fn response(&self) -> &Response {
        &self.response
    }

    /// Every recorded call again, on the model alone, in order; returns the sum of the
    /// derivatives' heave-rate components. In the integrator each call waits for the one before
    /// (a stage's state is built from the previous stages' derivatives), so here too each
    /// call's state is made to depend on the previous call's result, by adding zero times it
    /// (the same state, bit for bit up to the sign of a zero): the replay is as latency-bound
    /// as the integration, not the throughput of independent calls.
    pub fn replay(&self) -> f64 {
        // On the vector width a run uses (see `run`).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.replay_avx2() };
        }
        self.replay_body()
    }

    /// [`Self::replay_body`] compiled with AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn replay_avx2(&self) -> f64 {
        self.replay_body()
    }

    #[inline(always)]
    fn replay_body(&self) -> f64 {
        let mut prev = 0.0;
        let mut sum = 0.0;
        for (t, y) in &self.calls {
            let dep = 0.0 * prev;
            let y = y.map(|v| v + dep);
            prev = self.sys.rhs(*t, &y)[3];
            sum += prev;
        }
        sum
    }
}

/// `sys` with every right-hand-side call recorded.
struct Tapped<'a, S> {
    sys: &'a S,
    calls: &'a RefCell<Vec<(f64, State)>>,
}

impl<S: OdeSystem<N_STATE>> OdeSystem<N_STATE> for Tapped<'_, S> {
    fn rhs(&self, t: f64, y: &State) -> State {
        self.calls.borrow_mut().push((t, *y));
        self.sys.rhs(t, y)
    }
    fn switches(&self, t: f64, y: &State, g: &mut [f64; super::integrate::MAX_SWITCHES]) -> usize {
        self.sys.switches(t, y, g)
    }
    const FUSED_SWITCHES: bool = S::FUSED_SWITCHES;
    fn rhs_switches(
        &self,
        t: f64,
        y: &State,
        g: &mut [f64; super::integrate::MAX_SWITCHES],
    ) -> (State, usize) {
        self.calls.borrow_mut().push((t, *y));
        self.sys.rhs_switches(t, y, g)
    }
    fn switch(&self, t: f64, y: &State, j: usize) -> f64 {
        self.sys.switch(t, y, j)
    }
    fn tolerance_factor(&self, t: f64) -> f64 {
        self.sys.tolerance_factor(t)
    }
}

/// The system a run integrates: the model, its wheels as lanes, the relaxed tail.
fn tail_relaxed<'a>(model: &'a TruckModel, params: &SimParams) -> TailRelaxed<'a> {
    let v = model.speed_m_s;
    let tail_from_s = model.clear_of_obstacles_s().unwrap_or(f64::INFINITY);
    TailRelaxed {
        model,
        lanes: WheelLanes::new(model),
        tail_from_s,
        flat_from_s: if v > 0.0 {
            tail_from_s + 1e-6 / v
        } else {
            f64::INFINITY
        },
        factor: params.tail_tolerance_factor,
    }
}

/// The recorded right-hand-side calls of a run, when they are being recorded.
type Tap<'a> = Option<&'a RefCell<Vec<(f64, State)>>>;

/// [`integrate`] on the run's system, recording its calls into `tap` when there is one.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn integrate_run(
    sys: &TailRelaxed,
    tap: Tap,
    t_start: f64,
    y0: State,
    t_end: f64,
    method: Method,
    check: impl FnMut(f64, &State) -> Result<(), String>,
    on_step: impl FnMut(&Dense<N_STATE>),
) -> Result<IntegrationStats, IntegrationError> {
    match tap {
        None => integrate(
            sys,
            t_start,
            y0,
            t_end,
            method,
            &STATE_SCALE,
            check,
            on_step,
        ),
        Some(calls) => integrate(
            &Tapped { sys, calls },
            t_start,
            y0,
            t_end,
            method,
            &STATE_SCALE,
            check,
            on_step,
        ),
    }
}

/// The state check after each step: no wheel centre at or below the ground (the tire
/// bottomed out), none lifted by more than a metre, pitch and roll inside the small-angle
/// model.
#[inline(always)]
fn state_check(model: &TruckModel, radii: &[f64; 4], y: &State) -> Result<(), String> {
    let w = model.wheel_displacements_m(y);
    for i in 0..4 {
        if radii[i] + w[i] <= 0.0 {
            return Err(format!(
                "wheel {}: centre reached the ground (deflection {:.1} cm, tire bottomed out)",
                model.stations[i].wheel.label(),
                -w[i] * 100.0
            ));
        }
        if w[i] > 1.0 {
            return Err(format!(
                "wheel {} lifted {:.2} m",
                model.stations[i].wheel.label(),
                w[i]
            ));
        }
    }
    if y[1].abs() > 0.2 || y[2].abs() > 0.2 {
        return Err(format!(
            "pitch {:.3} rad / roll {:.3} rad beyond the small-angle model (0.2 rad)",
            y[1], y[2]
        ));
    }
    Ok(())
}

/// One run, on the widest vector unit the CPU has: the same code ([`run_body`]) compiled for
/// the baseline x86-64 (SSE2, two lanes) and with AVX2 (the four wheel lanes in one register),
/// chosen at run time by the CPU's features. Floating-point results are the same bits on both
/// (no operation is fused or reordered: Rust does not contract `a * b + c`), which
/// `tests::both_vector_widths_give_the_same_bits` holds; only the speed differs.
fn run(
    model: &TruckModel,
    y_eq: State,
    skip_rest: bool,
    params: &SimParams,
    tap: Tap,
) -> Result<Response, SimError> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { run_avx2(model, y_eq, skip_rest, params, tap) };
    }
    run_body(model, y_eq, skip_rest, params, tap)
}

/// [`run_body`] compiled with AVX2: the integrator and the right-hand side are inlined into it
/// (`#[inline(always)]` down to the wheel lanes), so they are compiled with AVX2 too.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2(
    model: &TruckModel,
    y_eq: State,
    skip_rest: bool,
    params: &SimParams,
    tap: Tap,
) -> Result<Response, SimError> {
    run_body(model, y_eq, skip_rest, params, tap)
}

#[inline(always)]
fn run_body(
    model: &TruckModel,
    y_eq: State,
    skip_rest: bool,
    params: &SimParams,
    tap: Tap,
) -> Result<Response, SimError> {
    let v = model.speed_m_s;
    let speed_kmh = v * 3.6;
    let fs = params.sample_rate_hz;
    let dt = 1.0 / fs;
    let t_end = model.course.duration_s(v, model.vehicle.wheelbase_m);
    let count = (t_end * fs + 1e-9).floor() as usize + 1;
    let grid = SampleGrid { t0: 0.0, dt, count };
    let exact = params.method.exact_output();
    let contact_stats = params.contact_stats || params.record_wheels;

    let mut rec = Recorder {
        // Filled in sample order by pushes (no zeroing pass over the record).
        accel: Vec::with_capacity(count),
        traces: params.record_wheels.then(|| WheelTraces {
            deflection_m: vec![[0.0; 4]; count],
            force_n: vec![[0.0; 4]; count],
        }),
        max_d: [f64::NEG_INFINITY; 4],
        min_d: [f64::INFINITY; 4],
        air: [0; 4],
        peak_f: [0.0; 4],
    };

    let t_start = if skip_rest {
        model.quiet_until_s(&y_eq).unwrap_or(t_end).min(t_end)
    } else {
        0.0
    };
    let mut stats = IntegrationStats::default();
    let mut k = grid.first_at_or_after(t_start);
    if k > 0 {
        let f_eq = model.rhs(0.0, &y_eq);
        stats.rhs_evals += 1;
        let a = model.seat_acceleration(&f_eq);
        if contact_stats {
            for j in 0..k {
                rec.sample_full(model, j, grid.time(j), &y_eq, a, contact_stats);
            }
        } else {
            // Every sample at rest is the static pose: the same acceleration, and the same
            // deflections, whose extremes one sample sets (a max or min taken again over the
            // same value leaves it).
            rec.sample_full(model, 0, grid.time(0), &y_eq, a, false);
            rec.accel.resize(k, a);
        }
    }
    if k < count {
        let radii = model.stations.each_ref().map(|s| s.tire.radius_m);
        // Output weights: seat acceleration from the velocity components, wheel displacement
        // from the positions.
        let seat_c: State = [
            0.0,
            0.0,
            0.0,
            1.0,
            model.vehicle.seat_forward_of_cog_m,
            model.vehicle.seat_left_of_cog_m,
        ];
        let wheel_c: [State; 4] = model
            .stations
            .each_ref()
            .map(|s| [1.0, s.a_m, s.b_m, 0.0, 0.0, 0.0]);
        let (wa, wb) = (wheel_c.map(|c| c[1]), wheel_c.map(|c| c[2]));
        let wheels_4wide = wa.iter().chain(&wb).all(|&v| v != 0.0);
        let damping = model.stations.each_ref().map(|s| s.damping_n_s_per_m);
        let mut extra = 0u64;
        let sys = tail_relaxed(model, params);
        // Both closures are written in the call, so that they can be forced inline: a closure
        // is compiled for the features of the function it is written in, and out of line it
        // would stay baseline in the AVX2 path (see `integrate_on_grid`).
        let st = integrate_run(
            &sys,
            tap,
            t_start,
            y_eq,
            t_end,
            params.method,
            #[inline(always)]
            |_t: f64, y: &State| state_check(model, &radii, y),
            #[inline(always)]
            |d: &Dense<N_STATE>| {
                let t1 = d.t1();
                let tol = 1e-12 * t1.abs().max(1.0);
                if k >= count || grid.time(k) > t1 + tol {
                    return;
                }
                if exact || rec.traces.is_some() || contact_stats && near_obstacle(model, d.t0, t1)
                {
                    while k < count && grid.time(k) <= t1 + tol {
                        let ts = grid.time(k);
                        let th = ((ts - d.t0) / d.h).clamp(0.0, 1.0);
                        let y = d.state(th);
                        let a = if exact {
                            extra += 1;
                            model.seat_acceleration(&model.rhs(ts, &y))
                        } else {
                            horner(&d.rate_poly(&seat_c), th)
                        };
                        rec.sample_full(model, k, ts, &y, a, contact_stats);
                        k += 1;
                    }
                } else {
                    // Fast path: cubic seat acceleration and quartic wheel displacements per step,
                    // the four wheels laid out coefficient-major so the loop vectorises.
                    let pa = d.rate_poly(&seat_c);
                    let pw: [[f64; 4]; 5] = if wheels_4wide {
                        d.value_polys4(&wa, &wb)
                    } else {
                        let pw = wheel_c.each_ref().map(|c| d.value_poly(c));
                        [0, 1, 2, 3, 4].map(|j| [pw[0][j], pw[1][j], pw[2][j], pw[3][j]])
                    };
                    let mut hi = rec.max_d;
                    let mut lo = rec.min_d;
                    // Samples k..k_end lie in this step; θ advances by dt / h per sample.
                    let k_end = (((t1 + tol - grid.t0) / grid.dt).floor() as usize + 1).min(count);
                    let dth = grid.dt / d.h;
                    let th0 = (grid.time(k) - d.t0) / d.h;
                    // Without air-time counting, the deflections only feed the running max / min.
                    // On θ ∈ [0, 1] each term −p_j θ^j of the deflection lies between min(−p_j, 0)
                    // and max(−p_j, 0), so when that range sits inside [min, max] so far (with a
                    // margin of 1e-12 m, far above the rounding of the samples) no sample of this
                    // step can move them: only the acceleration is sampled.
                    // Plain loops, not `all` and `extend` over a closure: those are generic
                    // functions the compiler leaves out of line, and out of line they run
                    // baseline code in the AVX2 path (see above).
                    if !contact_stats {
                        let mut inside = true;
                        for i in 0..4 {
                            let (mut up, mut down) = (-pw[0][i], -pw[0][i]);
                            for c in &pw[1..] {
                                up += (-c[i]).max(0.0);
                                down += (-c[i]).min(0.0);
                            }
                            inside &= up + 1e-12 < hi[i] && down - 1e-12 > lo[i];
                        }
                        if inside {
                            // Written into the reserved capacity: `push` checks it per
                            // sample and `resize` is a call and a fill.
                            let n = k_end.saturating_sub(k);
                            rec.accel.reserve(n);
                            let free = &mut rec.accel.spare_capacity_mut()[..n];
                            for (j, a) in free.iter_mut().enumerate() {
                                let th = (th0 + j as f64 * dth).min(1.0);
                                a.write(((pa[3] * th + pa[2]) * th + pa[1]) * th + pa[0]);
                            }
                            // SAFETY: the `n` slots past the length were written just above.
                            unsafe { rec.accel.set_len(rec.accel.len() + n) };
                            k = k_end.max(k);
                            return;
                        }
                    }
                    let mut air = [0usize; 4];
                    // With contact statistics, the wheel velocity (the derivative of the same
                    // quartic) gives the damped force at each sample; far from obstacles the
                    // force is the flat-ground law P_b(1) F(δ) − C ẇ, clipped at zero
                    // (docs/model.md#contact).
                    let pv: [[f64; 4]; 4] = if contact_stats {
                        let pv = wheel_c.each_ref().map(|c| d.rate_poly(c));
                        [0, 1, 2, 3].map(|j| [pv[0][j], pv[1][j], pv[2][j], pv[3][j]])
                    } else {
                        [[0.0; 4]; 4]
                    };
                    let mut peak = rec.peak_f;
                    for j in 0..k_end.saturating_sub(k) {
                        let th = (th0 + j as f64 * dth).min(1.0);
                        rec.accel
                            .push(((pa[3] * th + pa[2]) * th + pa[1]) * th + pa[0]);
                        for i in 0..4 {
                            let defl = -((((pw[4][i] * th + pw[3][i]) * th + pw[2][i]) * th
                                + pw[1][i])
                                * th
                                + pw[0][i]);
                            // Plain comparisons: the values are finite (checked per step).
                            hi[i] = if defl > hi[i] { defl } else { hi[i] };
                            lo[i] = if defl < lo[i] { defl } else { lo[i] };
                            // Far from obstacles the tire touches iff it is deflected.
                            air[i] += usize::from(defl <= 0.0);
                        }
                        if contact_stats {
                            for i in 0..4 {
                                let defl = -((((pw[4][i] * th + pw[3][i]) * th + pw[2][i]) * th
                                    + pw[1][i])
                                    * th
                                    + pw[0][i]);
                                if defl > 0.0 {
                                    let wdot = ((pv[3][i] * th + pv[2][i]) * th + pv[1][i]) * th
                                        + pv[0][i];
                                    let f = ContactTire::total_force_n(
                                        model.stations[i].tire.flat_force_n(defl),
                                        damping[i],
                                        wdot,
                                    );
                                    peak[i] = peak[i].max(f);
                                }
                            }
                        }
                    }
                    k = k_end.max(k);
                    if contact_stats {
                        for i in 0..4 {
                            rec.air[i] += air[i];
                        }
                        rec.peak_f = peak;
                    }
                    rec.max_d = hi;
                    rec.min_d = lo;
                }
            },
        )
        .map_err(|e| integration_error(e, speed_kmh))?;
        stats += st;
        stats.rhs_evals += extra;
    }
    // Every sample was recorded; the resize only guards the length.
    rec.accel.resize(count, 0.0);
    if let Some(bad) = rec.accel.iter().position(|a| !a.is_finite()) {
        return Err(SimError::Diverged {
            speed_kmh,
            time_s: bad as f64 * dt,
            wheel: None,
            reason: "seat acceleration is not finite".into(),
        });
    }
    Ok(Response {
        speed_kmh,
        dt_s: dt,
        seat_accel_ms2: rec.accel,
        wheels: rec.traces,
        max_deflection_m: rec.max_d,
        min_deflection_m: rec.min_d,
        air_time_s: contact_stats.then(|| rec.air.map(|n| n as f64 * dt)),
        peak_force_n: contact_stats.then_some(rec.peak_f),
        stats,
        integration_start_s: t_start,
    })
}

/// The simulation error of an integration that failed at `speed_kmh`.
pub(crate) fn integration_error(e: IntegrationError, speed_kmh: f64) -> SimError {
    match e {
        IntegrationError::Check { time_s, reason } => SimError::Diverged {
            speed_kmh,
            time_s,
            wheel: None,
            reason,
        },
        IntegrationError::NonFinite { time_s } => SimError::Diverged {
            speed_kmh,
            time_s,
            wheel: None,
            reason: "state became NaN or infinite".into(),
        },
        IntegrationError::StepTooSmall { time_s, step_s } => SimError::StepSizeTooSmall {
            speed_kmh,
            time_s,
            step_s,
        },
    }
}

/// Whether any wheel can touch an obstacle's zone of influence during `[t0, t1]`.
fn near_obstacle(model: &TruckModel, t0: f64, t1: f64) -> bool {
    let (x0, x1) = (model.front_x_m(t0), model.front_x_m(t1));
    model.stations.iter().any(|s| {
        let reach = s.tire.radius_m + s.tire.shock_advance_m + 0.01;
        model.course.obstacles.iter().any(|o| {
            x1 + s.x_offset_m > o.start_m - reach
                && x0 + s.x_offset_m < o.start_m + o.length_m + reach
        })
    })
}

struct Recorder {
    accel: Vec<f64>,
    traces: Option<WheelTraces>,
    max_d: [f64; 4],
    min_d: [f64; 4],
    air: [usize; 4],
    peak_f: [f64; 4],
}

impl Recorder {
    /// Record sample k from a full state (contact evaluated when needed).
    #[inline]
    fn sample_full(
        &mut self,
        model: &TruckModel,
        k: usize,
        t: f64,
        y: &State,
        accel: f64,
        contact: bool,
    ) {
        debug_assert_eq!(self.accel.len(), k, "samples are recorded in order");
        self.accel.push(accel);
        let w = model.wheel_displacements_m(y);
        for i in 0..4 {
            let d = -w[i];
            self.max_d[i] = self.max_d[i].max(d);
            self.min_d[i] = self.min_d[i].min(d);
        }
        if !contact {
            return;
        }
        let cheap = [0, 1, 2, 3].map(|i| model.touches_cheap(i, t, w[i]));
        if self.traces.is_none() && cheap.iter().all(|c| c.is_some()) {
            for i in 0..4 {
                if cheap[i] == Some(false) {
                    self.air[i] += 1;
                } else {
                    // Flat ground: the wheel's own force (no obstacle in reach).
                    self.peak_f[i] = self.peak_f[i].max(model.wheel(i, t, y).force_n);
                }
            }
            return;
        }
        let (_, ev) = model.accelerations(t, y);
        for i in 0..4 {
            if ev[i].elastic_n <= 0.0 {
                self.air[i] += 1;
            }
            self.peak_f[i] = self.peak_f[i].max(ev[i].force_n);
        }
        if let Some(tr) = self.traces.as_mut() {
            tr.deflection_m[k] = [0, 1, 2, 3].map(|i| -w[i]);
            tr.force_n[k] = [0, 1, 2, 3].map(|i| ev[i].force_n);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 compilation of a run and the baseline one give the same response bit for bit:
    /// every built-in tire set at low, middle and high speed, on the fast γRMS path and on the
    /// full path with contact statistics and wheel traces.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn both_vector_widths_give_the_same_bits() {
        let fast = SimParams {
            contact_stats: false,
            ..Default::default()
        };
        let full = SimParams {
            record_wheels: true,
            ..Default::default()
        };
        let cases = super::super::avx2_bit_cases();
        for (case, m, eq) in &cases {
            for params in [fast, full] {
                let y = eq.state();
                let a = run_body(m, y, params.skip_rest, &params, None).unwrap();
                // SAFETY: the CPU has AVX2 (the cases are empty otherwise).
                let b = unsafe { run_avx2(m, y, params.skip_rest, &params, None) }.unwrap();
                let bits = |r: &Response| -> Vec<u64> {
                    r.seat_accel_ms2.iter().map(|x| x.to_bits()).collect()
                };
                assert_eq!(bits(&a), bits(&b), "{case}");
                assert!(!a.seat_accel_ms2.is_empty());
                // Every other field, to the last digit Debug prints (shortest round trip).
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "{case}");
            }
        }
    }
}
