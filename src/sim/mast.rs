//! The mast-mode extension: a secondary mass (a load on the forks, on a compliant mast) on a
//! vertical spring-damper attached to the chassis ahead of the front axle. Two more states
//! (the mass's displacement and velocity); its weight is a static point load on the chassis.

use super::equilibrium::Equilibrium;
use super::integrate::{integrate_sampled, OdeSystem, SampleGrid, MAX_SWITCHES};
use super::model::{State, TruckModel};
use super::run::{Response, SimParams, STATE_SCALE};
use crate::error::SimError;

/// The truck with its mast mass.
pub struct MastTruck<'a> {
    /// The rigid truck the mast is attached to.
    pub inner: &'a TruckModel,
    /// The secondary mass (kg) on the mast (docs/model.md#effects, `mast-mode`).
    pub mass_kg: f64,
    /// Vertical spring stiffness of the mast, m (2π f)² (N/m).
    pub stiffness_n_per_m: f64,
    /// Vertical viscous damping of the mast, 2 ζ m (2π f) (N s/m).
    pub damping_n_s_per_m: f64,
    /// Attachment forward of the CoG (m), on the centre line.
    pub position_m: f64,
}

impl<'a> MastTruck<'a> {
    /// From natural frequency and damping ratio of the mass on its mast.
    pub fn new(
        inner: &'a TruckModel,
        mass_kg: f64,
        freq_hz: f64,
        damping_ratio: f64,
        position_m: f64,
    ) -> Self {
        let w = 2.0 * std::f64::consts::PI * freq_hz;
        MastTruck {
            inner,
            mass_kg,
            stiffness_n_per_m: mass_kg * w * w,
            damping_n_s_per_m: 2.0 * damping_ratio * mass_kg * w,
            position_m,
        }
    }

    fn chassis(y: &[f64; 8]) -> State {
        [y[0], y[1], y[2], y[4], y[5], y[6]]
    }
}

impl OdeSystem<8> for MastTruck<'_> {
    fn rhs(&self, t: f64, y: &[f64; 8]) -> [f64; 8] {
        let f = self.inner.rhs(t, &Self::chassis(y));
        let a = self.position_m;
        let rel = y[3] - (y[0] + a * y[1]);
        let relv = y[7] - (y[4] + a * y[5]);
        // Force of the mast on the chassis (up), beyond the static load.
        let force = self.stiffness_n_per_m * rel + self.damping_n_s_per_m * relv;
        let v = &self.inner.vehicle;
        [
            y[4],
            y[5],
            y[6],
            y[7],
            f[3] + force / v.mass_kg,
            f[4] + a * force / v.pitch_inertia_kg_m2,
            f[5],
            -force / self.mass_kg,
        ]
    }

    fn switches(&self, t: f64, y: &[f64; 8], g: &mut [f64; MAX_SWITCHES]) -> usize {
        self.inner.switches(t, &Self::chassis(y), g)
    }

    fn switch(&self, t: f64, y: &[f64; 8], j: usize) -> f64 {
        self.inner.switch(t, &Self::chassis(y), j)
    }
}

/// One run of the truck with its mast mass, from rest at `eq` (solved with the mast's weight as
/// a static load on the chassis, the mass at rest on its mast).
pub fn simulate(m: &MastTruck, eq: &Equilibrium, params: &SimParams) -> Result<Response, SimError> {
    let model = m.inner;
    let v = model.speed_m_s;
    let fs = params.sample_rate_hz;
    let dt = 1.0 / fs;
    let t_end = model.course.duration_s(v, model.vehicle.wheelbase_m);
    let count = (t_end * fs + 1e-9).floor() as usize + 1;
    let grid = SampleGrid { t0: 0.0, dt, count };
    let q = eq.state();
    let y0 = [
        q[0],
        q[1],
        q[2],
        q[0] + m.position_m * q[1],
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    let t_start = if params.skip_rest {
        model.quiet_until_s(&q).unwrap_or(t_end).min(t_end)
    } else {
        0.0
    };
    let mut accel = vec![0.0; count];
    let mut max_d = [f64::NEG_INFINITY; 4];
    let mut min_d = [f64::INFINITY; 4];
    let k0 = grid.first_at_or_after(t_start);
    let rest = model.seat_acceleration(&model.rhs(0.0, &q));
    let w_eq = model.wheel_displacements_m(&q);
    for a in accel.iter_mut().take(k0) {
        *a = rest;
    }
    if k0 > 0 {
        for i in 0..4 {
            max_d[i] = max_d[i].max(-w_eq[i]);
            min_d[i] = min_d[i].min(-w_eq[i]);
        }
    }
    let mut scale = [0.0; 8];
    scale[..3].copy_from_slice(&STATE_SCALE[..3]);
    scale[3] = STATE_SCALE[0];
    scale[4..7].copy_from_slice(&STATE_SCALE[3..]);
    scale[7] = STATE_SCALE[3];
    let speed_kmh = v * 3.6;
    let stats = integrate_sampled(
        m,
        t_start,
        y0,
        t_end,
        grid,
        params.method,
        &scale,
        |_, y| {
            if y.iter().all(|v| v.is_finite()) && y[1].abs() < 0.2 && y[2].abs() < 0.2 {
                Ok(())
            } else {
                Err("state left the small-angle domain or became non-finite".into())
            }
        },
        |k, _t, y, d| {
            accel[k] = d[4]
                + model.vehicle.seat_forward_of_cog_m * d[5]
                + model.vehicle.seat_left_of_cog_m * d[6];
            let w = model.wheel_displacements_m(&MastTruck::chassis(y));
            for i in 0..4 {
                max_d[i] = max_d[i].max(-w[i]);
                min_d[i] = min_d[i].min(-w[i]);
            }
        },
    )
    .map_err(|e| SimError::Diverged {
        speed_kmh,
        time_s: match e {
            super::integrate::IntegrationError::Check { time_s, .. }
            | super::integrate::IntegrationError::NonFinite { time_s }
            | super::integrate::IntegrationError::StepTooSmall { time_s, .. } => time_s,
        },
        wheel: None,
        reason: format!("{e:?}"),
    })?;
    Ok(Response {
        speed_kmh,
        dt_s: dt,
        seat_accel_ms2: accel,
        wheels: None,
        max_deflection_m: max_d,
        min_deflection_m: min_d,
        air_time_s: None,
        peak_force_n: None,
        stats,
        integration_start_s: t_start,
    })
}
