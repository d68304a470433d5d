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
use crate::vehicle::Vehicle;

/// Speeds must lie in (0, 30] km/h: a forklift truck, and the model has no tire slip.
pub const MAX_SPEED_KMH: f64 = 30.0;

/// EN 13059 test speed (km/h) [R §V-3].
pub const EN13059_SPEED_KMH: f64 = 10.0;

pub fn validate_speed(field: &str, speed_kmh: f64) -> Result<f64, InputError> {
    if !speed_kmh.is_finite() || speed_kmh <= 0.0 || speed_kmh > MAX_SPEED_KMH {
        return Err(InputError::new(
            field,
            speed_kmh,
            format!("speed must be in (0, {MAX_SPEED_KMH}] km/h"),
        ));
    }
    Ok(speed_kmh)
}

/// Vehicle + tires, validated.
#[derive(Debug, Clone)]
pub struct Truck {
    pub vehicle: Vehicle,
    pub tires: TireSet,
    /// Model extensions (none for the base model), see [`crate::effects`].
    pub effects: Effects,
}

/// All criteria of one single-obstacle run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunCriteria {
    pub speed_kmh: f64,
    /// γRMS (m/s²) [R eq. 7].
    pub gamma_rms_ms2: f64,
    /// Start of the 1-s window where γRMS is reached (s).
    pub gamma_window_start_s: f64,
    /// ISO 2631-1 Wk evaluation of this run's record (unfiltered seat acceleration).
    pub weighted: WeightedValues,
    /// Peak |raw seat acceleration| (m/s²).
    pub peak_accel_ms2: f64,
    pub max_deflection_m: [f64; 4],
    pub min_deflection_m: [f64; 4],
    pub air_time_s: Option<[f64; 4]>,
    pub duration_s: f64,
    pub stats: IntegrationStats,
}

/// A run with its filtered signal.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub response: Response,
    pub filtered_ms2: Vec<f64>,
    pub weighted_ms2: Vec<f64>,
    pub criteria: RunCriteria,
}

impl Truck {
    pub fn new(vehicle: Vehicle, tires: TireSet) -> Result<Self, InputError> {
        vehicle.validate()?;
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
    /// (per-axle C(v) = C10 + slope (v − 10 km/h), ≥ 0), obstacle height, and the mast's weight
    /// as a static load (its dynamics are added by [`Truck::simulate`]).
    pub fn model(&self, course: &Course, speed_kmh: f64) -> TruckModel {
        // The equations of motion see the truck and its payload as one rigid body [conv §9].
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
                let (c10, slope) = if st.wheel.is_front() {
                    (e.get("front_c10"), e.get("front_slope"))
                } else {
                    (e.get("rear_c10"), e.get("rear_slope"))
                };
                st.damping_n_s_per_m = (c10 + slope * dv).max(0.0);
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
        if let Some(e) = self.effects.find("sensor-mount-resonance") {
            let f = e.get("freq_hz");
            let w = 2.0 * std::f64::consts::PI * f;
            let z = e.get("damping_ratio");
            // Absolute acceleration of a mass on a spring-damper driven by the base:
            // (2ζω s + ω²) / (s² + 2ζω s + ω²).
            let fs = 1.0 / r.dt_s;
            if f < 0.45 * fs {
                let bq = crate::criteria::filter::Biquad::bilinear(
                    [w * w, 2.0 * z * w, 0.0],
                    [w * w, 2.0 * z * w, 1.0],
                    fs,
                    f,
                );
                let x0 = r.seat_accel_ms2.first().copied().unwrap_or(0.0);
                bq.run(&mut r.seat_accel_ms2, x0);
            }
        }
        Ok(r)
    }

    pub fn equilibrium(&self) -> Result<Equilibrium, SimError> {
        sim::equilibrium::solve(&self.model(&Course::flat(), 1.0))
    }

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

    /// EN 13059: Wk-weighted RMS at 10 km/h over two obstacles 10 m apart [conv §6].
    pub fn en13059(
        &self,
        eq: &Equilibrium,
        params: &SimParams,
    ) -> Result<WeightedValues, SimError> {
        let response = self.simulate(&Course::en13059(), EN13059_SPEED_KMH, eq, params)?;
        Ok(criteria::iso2631_evaluate(&response.seat_accel_ms2, response.dt_s).0)
    }

    /// Speed sweep: one single-obstacle run per speed, in parallel on the current rayon pool.
    /// Results are in speed order and identical whatever the number of threads (each run is
    /// independent and deterministic).
    pub fn sweep(
        &self,
        speeds_kmh: &[f64],
        params: &SimParams,
        gamma: &GammaRmsSettings,
    ) -> Result<SweepResult, SimError> {
        let eq = self.equilibrium()?;
        // One speed per task: the low speeds take several times longer than the high ones, so
        // rayon's default halving would leave one core idle for much of the sweep.
        let runs: Vec<SweepPoint> = speeds_kmh
            .par_iter()
            .with_max_len(1)
            .map(|&v| {
                let r = self.simulate(&Course::single_obstacle(), v, &eq, params)?;
                let (g, filtered) = criteria::gamma_rms(&r.seat_accel_ms2, r.dt_s, gamma);
                let w = criteria::max_moving_rms(&filtered, r.dt_s, gamma.window_s);
                debug_assert!((w.value - g).abs() < 1e-12);
                Ok(SweepPoint {
                    speed_kmh: v,
                    gamma_rms_ms2: g,
                    gamma_window_start_s: w.window_start_s,
                    max_deflection_m: r.max_deflection_m,
                    min_deflection_m: r.min_deflection_m,
                    air_time_s: r.air_time_s,
                    stats: r.stats,
                })
            })
            .collect::<Result<_, SimError>>()?;
        Ok(SweepResult::new(self.tires.name.clone(), eq, runs))
    }
}

/// One speed of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    pub speed_kmh: f64,
    pub gamma_rms_ms2: f64,
    pub gamma_window_start_s: f64,
    pub max_deflection_m: [f64; 4],
    pub min_deflection_m: [f64; 4],
    pub air_time_s: Option<[f64; 4]>,
    pub stats: IntegrationStats,
}

/// A speed sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    pub tire: String,
    pub speeds_kmh: Vec<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    /// Mean γRMS over the speeds: the report's global criterion [R §V-1-1].
    pub mean_gamma_rms_ms2: f64,
    pub max_gamma_rms_ms2: f64,
    /// Speed of the highest γRMS ("critical speed" [R §III-3]).
    pub critical_speed_kmh: f64,
    pub equilibrium: Equilibrium,
    pub runs: Vec<SweepPoint>,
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

/// Parse `a:b:step` (inclusive) or a comma list `2,3,7.5`.
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, InputError> {
    let field = "--speeds";
    let num = |s: &str| -> Result<f64, InputError> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| InputError::new(field, s.trim(), "not a number"))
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
        let (a, b, s) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if !(s.is_finite() && s > 0.0) {
            return Err(InputError::new(field, text, "step must be > 0"));
        }
        if b < a {
            return Err(InputError::new(field, text, "stop must be >= start"));
        }
        let n = ((b - a) / s + 1e-9).floor() as usize;
        if n > 10_000 {
            return Err(InputError::new(field, text, "more than 10000 speeds"));
        }
        (0..=n).map(|i| a + i as f64 * s).collect()
    } else {
        text.split(',').map(num).collect::<Result<Vec<_>, _>>()?
    };
    if speeds.is_empty() {
        return Err(InputError::new(field, text, "no speeds"));
    }
    for &v in &speeds {
        validate_speed(field, v)?;
    }
    Ok(speeds)
}
