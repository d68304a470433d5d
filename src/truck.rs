//! A validated truck configuration (vehicle + tire set) and the analyses run on it: one run with
//! all its criteria, the EN 13059 run, speed sweeps in parallel, the modal view.

use rayon::prelude::*;
use serde::Serialize;

use crate::criteria::{self, GammaRmsSettings, WeightedValues};
use crate::effects::Effects;
use crate::error::{InputError, SimError};
use crate::road::Course;
use crate::sim::{self, modes, Equilibrium, IntegrationStats, Response, SimParams, TruckModel};
use crate::tire::TireSet;
use crate::vehicle::{Vehicle, Wheel};

/// Highest travel speed (km/h): [`crate::limits::SPEED_KMH`].
pub const MAX_SPEED_KMH: f64 = crate::limits::SPEED_KMH.hi;

/// EN 13059 test speed (km/h) [R §V-3].
pub const EN13059_SPEED_KMH: f64 = 10.0;

/// One travel speed, inside [`crate::limits::SPEED_KMH`] (0.5..30 km/h).
pub fn validate_speed(field: &str, speed_kmh: f64) -> Result<f64, InputError> {
    crate::limits::SPEED_KMH.check(field, speed_kmh)
}

/// The speeds of one sweep: each valid, at most [`crate::limits::SPEED_COUNT`] of them, none
/// twice (a repeated speed would count twice in the mean γRMS [R §V-1-1]). `field_of(i)`
/// names the `i`-th value in errors.
pub fn validate_speeds(
    speeds_kmh: &[f64],
    field: &str,
    field_of: impl Fn(usize) -> String,
) -> Result<(), InputError> {
    if speeds_kmh.is_empty() {
        return Err(InputError::new(field, "[]", "no speeds"));
    }
    crate::limits::SPEED_COUNT.check_count(field, speeds_kmh.len() as u64)?;
    for (i, &v) in speeds_kmh.iter().enumerate() {
        validate_speed(&field_of(i), v)?;
        if let Some(j) = speeds_kmh[..i].iter().position(|&w| w == v) {
            return Err(InputError::new(
                field_of(i),
                v,
                format!(
                    "duplicate speed (also value {} of the list): each speed counts once in the mean γRMS",
                    j + 1
                ),
            ));
        }
    }
    Ok(())
}

/// Vehicle + tires, validated: the truck every run, sweep and study simulates.
///
/// ```
/// use tirelab::{criteria::GammaRmsSettings, sim::SimParams, tire::TireSet, vehicle::Vehicle, Truck};
///
/// // The report's FD20 on its pneumatic tires, one crossing of the obstacle at 10 km/h.
/// let truck = Truck::new(Vehicle::fd20(), TireSet::builtin("pneumatic").unwrap()).unwrap();
/// let eq = truck.equilibrium().unwrap();
/// let (gamma_rms, _response) = truck
///     .gamma_rms(&eq, 10.0, &SimParams::default(), &GammaRmsSettings::default())
///     .unwrap();
/// // 4.549 m/s² in the independent reference (docs/model.md#reference-figures).
/// assert!((gamma_rms - 4.549).abs() < 0.01 * 4.549, "{gamma_rms}");
/// ```
#[derive(Debug, Clone)]
pub struct Truck {
    /// The truck's body and geometry (docs/model.md#vehicle), with its payload when laden.
    pub vehicle: Vehicle,
    /// The four tires (FL, FR, RL, RR by axle) and their laws (docs/model.md#tire-data).
    pub tires: TireSet,
    /// Model extensions (none for the base model), see [`crate::effects`].
    pub effects: Effects,
}

/// All criteria of one single-obstacle run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunCriteria {
    /// Forward speed of the run (km/h).
    pub speed_kmh: f64,
    /// γRMS (m/s²) [R eq. 7].
    pub gamma_rms_ms2: f64,
    /// Start of the 1-s window where γRMS is reached (s).
    pub gamma_window_start_s: f64,
    /// ISO 2631-1 Wk evaluation of this run's record (unfiltered seat acceleration).
    pub weighted: WeightedValues,
    /// Peak |raw seat acceleration| (m/s²).
    pub peak_accel_ms2: f64,
    /// Largest ground deflection R − z of FL, FR, RL, RR over the run (m), at the output samples.
    pub max_deflection_m: [f64; 4],
    /// Smallest ground deflection R − z of FL, FR, RL, RR over the run (m), at the output samples;
    /// negative when the wheel centre rose above its radius (the tire left the ground).
    pub min_deflection_m: [f64; 4],
    /// Time each wheel (FL, FR, RL, RR) spent with no elastic contact force, in the air (s);
    /// absent when contact statistics are off.
    pub air_time_s: Option<[f64; 4]>,
    /// Largest total contact force per wheel (N), with contact statistics on.
    pub peak_force_n: Option<[f64; 4]>,
    /// Length of the record (s): from the front wheels 1 m before the first obstacle to 2 s
    /// after the rear wheels are 0.3 m past the last one (docs/model.md#obstacle).
    pub duration_s: f64,
    /// Work the integrator did (steps, rejections, right-hand-side calls).
    pub stats: IntegrationStats,
}

/// A run with its filtered signal.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The simulated record: seat acceleration, deflections and wheel traces.
    pub response: Response,
    /// Seat acceleration after the γRMS low-pass of the run's `GammaRmsSettings` (by default a
    /// 4th-order 10 Hz Butterworth, zero phase; m/s², on the samples of `response`): the signal
    /// γRMS is computed on (docs/model.md#gamma-rms).
    pub filtered_ms2: Vec<f64>,
    /// Seat acceleration weighted by ISO 2631-1 Wk, applied causally to the raw signal (m/s², on
    /// the samples of `response`; docs/model.md#en13059).
    pub weighted_ms2: Vec<f64>,
    /// The run's scalar criteria.
    pub criteria: RunCriteria,
}

impl Truck {
    /// Vehicle and tire set, each value inside its range in [`crate::limits`].
    pub fn new(vehicle: Vehicle, tires: TireSet) -> Result<Self, InputError> {
        vehicle.validate()?;
        tires.validate()?;
        Ok(Truck {
            vehicle,
            tires,
            effects: Effects::default(),
        })
    }

    /// The same truck with model extensions.
    pub fn with_effects(mut self, effects: Effects) -> Self {
        self.effects = effects;
        self
    }

    /// The model of one run, with every effect that acts on the equations of motion applied:
    /// stiffness error (laws scaled), sensor position (seat offsets), speed-dependent damping
    /// (per-axle C(v) = C10 + slope (v − 10 km/h) + curv (v − 10 km/h)², ≥ 0), obstacle height, and the mast's weight
    /// as a static load (its dynamics are added by [`Truck::simulate`]).
    pub fn model(&self, course: &Course, speed_kmh: f64) -> TruckModel {
        // The equations of motion see the truck and its payload as one rigid body
        // (docs/model.md#payload).
        let mut vehicle = self.vehicle.combined();
        let mut tires = self.tires.clone();
        let mut course = course.clone();
        if let Some(e) = self.effects.find("sensor-position") {
            vehicle.seat_forward_of_cog_m += e.get("dx_m");
            vehicle.seat_left_of_cog_m += e.get("dy_m");
        }
        if let Some(e) = self.effects.find("stiffness-error") {
            tires.front.law = tires.front.law.scaled(e.get("front_factor"));
            tires.rear.law = tires.rear.law.scaled(e.get("rear_factor"));
        }
        if let Some(e) = self.effects.find("obstacle-height") {
            for o in course.obstacles.iter_mut() {
                o.height_m = e.get("height_m");
            }
        }
        let mut m = TruckModel::new(&vehicle, &tires, &course, speed_kmh / 3.6);
        if let Some(e) = self.effects.find("speed-dependent-damping") {
            let dv = speed_kmh - 10.0;
            for st in m.stations.iter_mut() {
                let (c10, slope, curv) = if st.wheel.is_front() {
                    (
                        e.get("front_c10"),
                        e.get("front_slope"),
                        e.get("front_curv"),
                    )
                } else {
                    (e.get("rear_c10"), e.get("rear_slope"), e.get("rear_curv"))
                };
                st.damping_n_s_per_m = (c10 + slope * dv + curv * dv * dv).max(0.0);
            }
        }
        if let Some(e) = self.effects.find("mast-mode") {
            m.static_load = Some((
                e.get("mass_kg") * vehicle.gravity_m_per_s2,
                e.get("position_m"),
                0.0,
            ));
        }
        m
    }

    /// Simulate one run over `course`, with every effect: the mast's extra degree of freedom
    /// and the accelerometer mount's resonance (a base-excited single-DOF filter on the
    /// measured signal) included.
    pub fn simulate(
        &self,
        course: &Course,
        speed_kmh: f64,
        eq: &Equilibrium,
        params: &SimParams,
    ) -> Result<Response, SimError> {
        let model = self.model(course, speed_kmh);
        let mut r = match self.effects.find("mast-mode") {
            Some(e) => {
                let m = sim::mast::MastTruck::new(
                    &model,
                    e.get("mass_kg"),
                    e.get("freq_hz"),
                    e.get("damping_ratio"),
                    e.get("position_m"),
                );
                sim::mast::simulate(&m, eq, params)?
            }
            None => sim::simulate(&model, eq, params)?,
        };
        self.measure(&mut r.seat_accel_ms2, r.dt_s);
        Ok(r)
    }

    /// The truck whose equations of motion this one's are: the same, without the effects that
    /// act on the measured signal alone (the accelerometer mount's resonance). Its runs'
    /// records, passed through [`Truck::measure`], are this truck's runs' records, bit for bit.
    pub fn dynamics(&self) -> Truck {
        let mut t = self.clone();
        t.effects.0.retain(|e| e.name != "sensor-mount-resonance");
        t
    }

    /// What the accelerometer reads of a seat-acceleration record sampled every `dt_s`: the
    /// record itself, or, with the mount's resonance, the absolute acceleration of a mass on a
    /// spring-damper driven by it, (2ζω s + ω²) / (s² + 2ζω s + ω²), in place.
    pub fn measure(&self, seat_accel_ms2: &mut [f64], dt_s: f64) {
        if let Some(e) = self.effects.find("sensor-mount-resonance") {
            let f = e.get("freq_hz");
            let w = 2.0 * std::f64::consts::PI * f;
            let z = e.get("damping_ratio");
            let fs = 1.0 / dt_s;
            if f < 0.45 * fs {
                let bq = crate::criteria::filter::Biquad::bilinear(
                    [w * w, 2.0 * z * w, 0.0],
                    [w * w, 2.0 * z * w, 1.0],
                    fs,
                    f,
                );
                let x0 = seat_accel_ms2.first().copied().unwrap_or(0.0);
                bq.run(seat_accel_ms2, x0);
            }
        }
    }

    /// The truck's static equilibrium at rest on flat ground: the pose a run starts from, and the
    /// static wheel loads (docs/model.md#vehicle, "Where a run starts").
    pub fn equilibrium(&self) -> Result<Equilibrium, SimError> {
        sim::equilibrium::solve(&self.model(&Course::flat(), 1.0))
    }

    /// The linear tire set with the same tangent stiffness as this truck's laws at its own
    /// static point: per axle, the law's F'(z) at the static deflection of the axle's most
    /// loaded wheel (the wheel the static-deflection constraints hold, docs/model.md#vehicle). The
    /// gain of a non-linear law over a linear one then splits into its static stiffness (this set
    /// against the linear reference) and its curvature (the law against this set)
    /// (the softening-vs-hardening question of report §V-1-3). Returns the set and the two static
    /// deflections (m).
    pub fn tangent_linear_tires(&self) -> Result<(TireSet, [f64; 2]), SimError> {
        let eq = self.equilibrium()?;
        let heaviest = |a: usize, b: usize| {
            if eq.wheel_loads_n[a] >= eq.wheel_loads_n[b] {
                eq.deflections_m[a]
            } else {
                eq.deflections_m[b]
            }
        };
        let z = [heaviest(0, 1), heaviest(2, 3)];
        Ok((self.tires.tangent_linear(z), z))
    }

    /// The static equilibrium, or bad input naming where it comes from: the tire set and the
    /// axle's law that cannot carry its load (`--tire t.toml: front.law: no static
    /// equilibrium: ...`), or the vehicle (`payload.mass_kg`, `cog_behind_front_axle_m`) when
    /// a wheel is left without load. `tire_source` and `vehicle_source` name the two inputs
    /// (a flag and its value, or a file).
    pub fn checked_equilibrium(
        &self,
        tire_source: &str,
        vehicle_source: &str,
    ) -> Result<Equilibrium, InputError> {
        let reason = match self.equilibrium() {
            Ok(eq) => return Ok(eq),
            Err(SimError::NoEquilibrium { reason }) => reason,
            Err(other) => return Err(InputError::new("", "", other.to_string())),
        };
        let reason = format!("no static equilibrium: {reason}");
        let wheel_axle = Wheel::ALL.iter().find_map(|w| {
            reason
                .contains(&format!("wheel {}", w.label()))
                .then_some(if w.is_front() { "front" } else { "rear" })
        });
        if reason.contains("carries no load") {
            // A wheel lifts: the mass distribution, not a law.
            let field = match self.vehicle.payload {
                Some(p) if p.mass_kg > 0.0 => "payload.mass_kg",
                _ => "cog_behind_front_axle_m",
            };
            return Err(InputError::new(field, "", reason).in_source(vehicle_source));
        }
        let axle = wheel_axle.or_else(|| self.weakest_axle());
        let field = match axle {
            Some(a) => format!("{a}.law"),
            None => "law".to_string(),
        };
        Err(InputError::new(field, "", reason).in_source(tire_source))
    }

    /// The axle whose law cannot carry its share of the weight on flat ground before the tire
    /// bottoms out (the axle loads are statically determinate), if one cannot.
    fn weakest_axle(&self) -> Option<&'static str> {
        let v = self.vehicle.combined();
        let w = v.weight_n();
        let x = v.cog_behind_front_axle_m / v.wheelbase_m;
        let mut worst: Option<(&'static str, f64)> = None;
        for (axle, tire, share) in [
            ("front", &self.tires.front, 1.0 - x),
            ("rear", &self.tires.rear, x),
        ] {
            let pb1 = tire.lower_shape.eval(1.0);
            let capacity = (1..=400)
                .map(|i| pb1 * tire.law.force_n(tire.radius_m * i as f64 / 400.0))
                .fold(f64::MIN, f64::max);
            // Half the axle load per wheel, with a margin for the left/right split.
            let ratio = capacity / (0.5 * share * w);
            if ratio < 1.2 && worst.is_none_or(|(_, r)| ratio < r) {
                worst = Some((axle, ratio));
            }
        }
        worst.map(|(a, _)| a)
    }

    /// A fixed step must resolve the truck's fastest linearised mode: classical RK4 is stable
    /// for |λ| h < 2.78 on the negative real axis (2.83 on the imaginary one); the obstacle's
    /// contact stiffens the tires beyond the static tangent, so |λ| h ≤ 1 is required. Without
    /// it an in-range but stiff truck (a light body on near-rigid tires, a huge damper) ends as
    /// "diverged" instead of bad input. Adaptive methods choose their own step: always `Ok`.
    /// The error names `step_s` and the largest step that is allowed.
    pub fn check_step(&self, method: &sim::Method) -> Result<(), InputError> {
        let sim::Method::Rk4 { step_s } = *method else {
            return Ok(());
        };
        let Ok(m) = self.modes() else {
            // No static pose: reported by [`Truck::checked_equilibrium`].
            return Ok(());
        };
        let fastest = m
            .modes
            .iter()
            .map(|md| 2.0 * std::f64::consts::PI * md.natural_hz)
            .chain(m.real_eigenvalues.iter().map(|l| l.abs()))
            .fold(0.0f64, f64::max);
        if fastest * step_s > 1.0 {
            return Err(InputError::new(
                "step_s",
                format!("{} ms", crate::limits::fmt_num(step_s * 1e3)),
                format!(
                    "too long for this truck: its fastest linearised mode has |λ| = {fastest:.0} 1/s, and RK4 needs |λ| h <= 1, i.e. a step <= {:.3} ms (or use the adaptive dopri5)",
                    1e3 / fastest
                ),
            ));
        }
        Ok(())
    }

    /// The truck's linearised modes at its static pose: natural and damped frequencies, damping
    /// ratios, and the degree of freedom each is named after (docs/model.md#vehicle, "Modes").
    pub fn modes(&self) -> Result<modes::Modal, SimError> {
        let m = self.model(&Course::flat(), 1.0);
        let eq = sim::equilibrium::solve(&m)?;
        Ok(modes::analyse(&m, &eq))
    }

    /// One run over `course` at `speed_kmh`, from the static pose `eq`, with all criteria.
    pub fn run(
        &self,
        eq: &Equilibrium,
        course: &Course,
        speed_kmh: f64,
        params: &SimParams,
        gamma: &GammaRmsSettings,
    ) -> Result<RunOutcome, SimError> {
        let response = self.simulate(course, speed_kmh, eq, params)?;
        let dt = response.dt_s;
        let filtered = criteria::gamma_rms::lowpass(&response.seat_accel_ms2, dt, gamma);
        let g = criteria::max_moving_rms(&filtered, dt, gamma.window_s);
        let (weighted, wsig) = criteria::iso2631_evaluate(&response.seat_accel_ms2, dt);
        let peak = response
            .seat_accel_ms2
            .iter()
            .fold(0.0f64, |m, a| m.max(a.abs()));
        let criteria = RunCriteria {
            speed_kmh,
            gamma_rms_ms2: g.value,
            gamma_window_start_s: g.window_start_s,
            weighted,
            peak_accel_ms2: peak,
            max_deflection_m: response.max_deflection_m,
            min_deflection_m: response.min_deflection_m,
            air_time_s: response.air_time_s,
            peak_force_n: response.peak_force_n,
            duration_s: response.duration_s(),
            stats: response.stats,
        };
        Ok(RunOutcome {
            response,
            filtered_ms2: filtered,
            weighted_ms2: wsig,
            criteria,
        })
    }

    /// γRMS only (the fast path of sweeps and objectives): no Wk filtering, no traces.
    pub fn gamma_rms(
        &self,
        eq: &Equilibrium,
        speed_kmh: f64,
        params: &SimParams,
        gamma: &GammaRmsSettings,
    ) -> Result<(f64, Response), SimError> {
        let response = self.simulate(&Course::single_obstacle(), speed_kmh, eq, params)?;
        let (g, _) = criteria::gamma_rms(&response.seat_accel_ms2, response.dt_s, gamma);
        Ok((g, response))
    }

    /// EN 13059: Wk-weighted RMS at 10 km/h over two obstacles 10 m apart (docs/model.md#en13059).
    pub fn en13059(
        &self,
        eq: &Equilibrium,
        params: &SimParams,
    ) -> Result<WeightedValues, SimError> {
        let response = self.simulate(&Course::en13059(), EN13059_SPEED_KMH, eq, params)?;
        Ok(criteria::iso2631_evaluate(&response.seat_accel_ms2, response.dt_s).0)
    }

    /// Speed sweep: one single-obstacle run per speed, in parallel on the current rayon pool
    /// (scheduled as [`sweep_batch`] does). Results are in speed order and identical whatever
    /// the number of threads (each run is independent and deterministic).
    pub fn sweep(
        &self,
        speeds_kmh: &[f64],
        params: &SimParams,
        gamma: &GammaRmsSettings,
    ) -> Result<SweepResult, SimError> {
        self.sweep_observed(speeds_kmh, params, gamma, &|| {})
    }

    /// [`Truck::sweep`], calling `done` after each speed (from the worker that ran it): the
    /// CLI's progress bar.
    pub fn sweep_observed(
        &self,
        speeds_kmh: &[f64],
        params: &SimParams,
        gamma: &GammaRmsSettings,
        done: &(dyn Fn() + Sync),
    ) -> Result<SweepResult, SimError> {
        let mut out =
            sweep_batch_observed(std::slice::from_ref(self), speeds_kmh, params, gamma, done)?;
        Ok(out.pop().expect("one sweep per truck"))
    }

    /// One speed of a sweep: the γRMS-only path (no Wk filtering, no traces).
    fn sweep_point(
        &self,
        eq: &Equilibrium,
        speed_kmh: f64,
        params: &SimParams,
        gamma: &GammaRmsSettings,
    ) -> Result<SweepPoint, SimError> {
        let mut r = self.simulate(&Course::single_obstacle(), speed_kmh, eq, params)?;
        criteria::gamma_rms::lowpass_in_place(&mut r.seat_accel_ms2, r.dt_s, gamma);
        let w = criteria::max_moving_rms(&r.seat_accel_ms2, r.dt_s, gamma.window_s);
        Ok(SweepPoint {
            speed_kmh,
            gamma_rms_ms2: w.value,
            gamma_window_start_s: w.window_start_s,
            max_deflection_m: r.max_deflection_m,
            min_deflection_m: r.min_deflection_m,
            air_time_s: r.air_time_s,
            peak_force_n: r.peak_force_n,
            stats: r.stats,
        })
    }
}

/// The same speed sweep of several trucks as one batch of independent runs, on the current
/// rayon pool. A run's cost grows with its record length (∝ 1/speed plus the settling time),
/// so the runs are handed out longest first from one shared queue (greedy list scheduling):
/// the long low-speed runs of every sweep start first and the short ones fill the gaps at the
/// end, so that no long run is left for one core alone. Results are in truck
/// order, each in speed order, and bitwise identical whatever the number of threads (every run
/// is independent and deterministic); with several failures the first in truck, then speed,
/// order is reported.
pub fn sweep_batch(
    trucks: &[Truck],
    speeds_kmh: &[f64],
    params: &SimParams,
    gamma: &GammaRmsSettings,
) -> Result<Vec<SweepResult>, SimError> {
    sweep_batch_observed(trucks, speeds_kmh, params, gamma, &|| {})
}

/// [`sweep_batch`], calling `done` after each run (from the worker that ran it).
pub fn sweep_batch_observed(
    trucks: &[Truck],
    speeds_kmh: &[f64],
    params: &SimParams,
    gamma: &GammaRmsSettings,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<SweepResult>, SimError> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let eqs = trucks
        .iter()
        .map(Truck::equilibrium)
        .collect::<Result<Vec<_>, _>>()?;
    let ns = speeds_kmh.len();
    let course = Course::single_obstacle();
    let cost = |j: usize| {
        let t = &trucks[j / ns];
        course.duration_s(speeds_kmh[j % ns] / 3.6, t.vehicle.wheelbase_m)
    };
    let mut order: Vec<usize> = (0..trucks.len() * ns).collect();
    // Stable sort: equal costs keep their index order, so the schedule is deterministic.
    order.sort_by(|&a, &b| cost(b).total_cmp(&cost(a)));
    let next = AtomicUsize::new(0);
    let workers = rayon::current_num_threads().min(order.len()).max(1);
    let done: Vec<Vec<(usize, Result<SweepPoint, SimError>)>> = (0..workers)
        .into_par_iter()
        .with_max_len(1)
        .map(|_| {
            let mut mine = vec![];
            loop {
                let q = next.fetch_add(1, Ordering::Relaxed);
                let Some(&j) = order.get(q) else { break };
                let (ti, si) = (j / ns, j % ns);
                let p = trucks[ti].sweep_point(&eqs[ti], speeds_kmh[si], params, gamma);
                done();
                mine.push((j, p));
            }
            mine
        })
        .collect();
    let mut slots: Vec<Option<Result<SweepPoint, SimError>>> =
        (0..trucks.len() * ns).map(|_| None).collect();
    for (j, p) in done.into_iter().flatten() {
        slots[j] = Some(p);
    }
    let mut points = slots
        .into_iter()
        .map(|p| p.expect("every run of the batch was taken from the queue"));
    trucks
        .iter()
        .zip(eqs)
        .map(|(t, eq)| {
            let runs = points.by_ref().take(ns).collect::<Result<Vec<_>, _>>()?;
            Ok(SweepResult::new(t.tires.name.clone(), eq, runs))
        })
        .collect()
}

/// One speed of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Forward speed (km/h).
    pub speed_kmh: f64,
    /// γRMS at this speed (m/s²; report eq. 7, docs/model.md#gamma-rms).
    pub gamma_rms_ms2: f64,
    /// Start of the 1-s window where γRMS is reached (s from the start of the record).
    pub gamma_window_start_s: f64,
    /// Largest ground deflection R − z of FL, FR, RL, RR during this run (m).
    pub max_deflection_m: [f64; 4],
    /// Smallest ground deflection R − z of FL, FR, RL, RR during this run (m); negative once the
    /// wheel centre rose above its radius.
    pub min_deflection_m: [f64; 4],
    /// Time each wheel (FL, FR, RL, RR) spent in the air (s); absent when contact statistics are
    /// off.
    pub air_time_s: Option<[f64; 4]>,
    /// Largest total contact force per wheel (N), with contact statistics on.
    pub peak_force_n: Option<[f64; 4]>,
    /// Work the integrator did on this run.
    pub stats: IntegrationStats,
}

/// A speed sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    /// Name of the tire set swept.
    pub tire: String,
    /// The speeds of the sweep (km/h), in the order given.
    pub speeds_kmh: Vec<f64>,
    /// γRMS at each speed of `speeds_kmh` (m/s²).
    pub gamma_rms_ms2: Vec<f64>,
    /// Mean γRMS over the speeds: the report's global criterion [R §V-1-1].
    pub mean_gamma_rms_ms2: f64,
    /// The highest γRMS of the sweep (m/s²), reached at `critical_speed_kmh`.
    pub max_gamma_rms_ms2: f64,
    /// Speed of the highest γRMS ("critical speed" [R §III-3]).
    pub critical_speed_kmh: f64,
    /// The static equilibrium every run of the sweep starts from.
    pub equilibrium: Equilibrium,
    /// One entry per speed, in the order of `speeds_kmh`.
    pub runs: Vec<SweepPoint>,
    /// Right-hand-side evaluations summed over the runs: the sweep's cost.
    pub rhs_evals: u64,
}

impl SweepResult {
    fn new(tire: String, equilibrium: Equilibrium, runs: Vec<SweepPoint>) -> Self {
        let speeds: Vec<f64> = runs.iter().map(|r| r.speed_kmh).collect();
        let g: Vec<f64> = runs.iter().map(|r| r.gamma_rms_ms2).collect();
        let (mean, gmax, critical) = summarise(&speeds, &g);
        SweepResult {
            tire,
            critical_speed_kmh: critical,
            speeds_kmh: speeds,
            gamma_rms_ms2: g,
            mean_gamma_rms_ms2: mean,
            max_gamma_rms_ms2: gmax,
            equilibrium,
            rhs_evals: runs.iter().map(|r| r.stats.rhs_evals).sum(),
            runs,
        }
    }
}

impl SweepResult {
    /// The largest ground deflection each wheel (FL, FR, RL, RR) reached over the sweep (m).
    pub fn max_deflection_m(&self) -> [f64; 4] {
        let mut m = self.equilibrium.deflections_m;
        for r in &self.runs {
            for i in 0..4 {
                m[i] = m[i].max(r.max_deflection_m[i]);
            }
        }
        m
    }
}

/// Mean γRMS, highest γRMS and the speed where it occurs (the "critical speed" [R §III-3]) of
/// a sweep; the first speed wins a tie. Empty input gives (0, 0, 0).
pub fn summarise(speeds_kmh: &[f64], gamma_rms_ms2: &[f64]) -> (f64, f64, f64) {
    if gamma_rms_ms2.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mean = gamma_rms_ms2.iter().sum::<f64>() / gamma_rms_ms2.len() as f64;
    let (imax, gmax) =
        gamma_rms_ms2
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &v)| {
                if v > bv {
                    (i, v)
                } else {
                    (bi, bv)
                }
            });
    (mean, gmax, speeds_kmh[imax])
}

/// The report's sweep: 2, 3, ..., 15 km/h [R §IV-2].
pub fn default_speeds() -> Vec<f64> {
    (2..=15).map(f64::from).collect()
}

/// Parse `a:b:step` (inclusive) or a comma list `2,3,7.5`; every speed in
/// [`crate::limits::SPEED_KMH`], no duplicates, at most [`crate::limits::SPEED_COUNT`].
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, InputError> {
    let field = "--speeds";
    let num = |what: &str, s: &str| -> Result<f64, InputError> {
        let v = s.trim().parse::<f64>().map_err(|_| {
            InputError::new(
                field,
                text,
                format!("{what} {:?} is not a number", s.trim()),
            )
        })?;
        if !v.is_finite() {
            return Err(InputError::new(
                field,
                text,
                format!("{what} {:?} must be a finite number", s.trim()),
            ));
        }
        Ok(v)
    };
    let speeds = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(InputError::new(
                field,
                text,
                "range form is start:stop:step, e.g. 2:15:1",
            ));
        }
        let (a, b, s) = (
            num("start", parts[0])?,
            num("stop", parts[1])?,
            num("step", parts[2])?,
        );
        validate_speed(field, a).map_err(|e| InputError {
            value: text.into(),
            reason: format!("start: {}", e.reason),
            ..e
        })?;
        validate_speed(field, b).map_err(|e| InputError {
            value: text.into(),
            reason: format!("stop: {}", e.reason),
            ..e
        })?;
        if s <= 0.0 {
            return Err(InputError::new(field, text, "step must be > 0"));
        }
        if b < a {
            return Err(InputError::new(field, text, "stop must be >= start"));
        }
        // Count in f64 first: a tiny step must not become an enormous allocation.
        let n = ((b - a) / s + 1e-9).floor();
        let max = crate::limits::SPEED_COUNT.hi;
        if n + 1.0 > max {
            return Err(InputError::new(
                field,
                text,
                format!(
                    "{} speeds: {}",
                    n + 1.0,
                    crate::limits::SPEED_COUNT.expected()
                ),
            ));
        }
        (0..=n as usize).map(|i| a + i as f64 * s).collect()
    } else {
        text.split(',')
            .map(|s| num("speed", s))
            .collect::<Result<Vec<_>, _>>()?
    };
    validate_speeds(&speeds, field, |_| field.to_string())?;
    Ok(speeds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_parse_and_reject_nonsense() {
        assert_eq!(parse_speeds("2:4:1").unwrap(), vec![2.0, 3.0, 4.0]);
        assert_eq!(parse_speeds("5, 7.5").unwrap(), vec![5.0, 7.5]);
        for (bad, needle) in [
            ("2:nan:1", "finite"),
            ("2:15:nan", "finite"),
            ("2:15:0", "step must be > 0"),
            ("2:15:1e-9", "speeds"),
            ("5,5,5", "duplicate speed"),
            ("5,7,5.0", "duplicate speed"),
            ("0.00001", "[0.5, 30] km/h"),
            ("0.00001:1:0.1", "start"),
            ("2:45:1", "stop"),
            ("2,x", "not a number"),
            ("", "not a number"),
            ("2:15", "start:stop:step"),
        ] {
            let e = parse_speeds(bad).unwrap_err();
            assert_eq!(e.field, "--speeds", "{bad}");
            assert!(e.to_string().contains(needle), "{bad}: {e}");
        }
    }
}
