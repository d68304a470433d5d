//! The mast-mode extension: a secondary mass (a load on the forks, on a compliant mast) on a
//! vertical spring-damper attached to the chassis ahead of the front axle. Two more states
//! (the mass's displacement and velocity); its weight is a static point load on the chassis.

use super::equilibrium::Equilibrium;
use super::integrate::{integrate_on_grid, Dense, OdeSystem, SampleGrid, MAX_SWITCHES};
use super::lanes::WheelLanes;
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
    /// The rigid truck's wheels as lanes: its right-hand side 4-wide, the same bits
    /// (`tests/fast_paths.rs`).
    lanes: WheelLanes,
    /// From here on no print is in reach of an obstacle (one micrometre of travel past the
    /// last one's reach, as in `sim::run`): the flat-ground evaluation gives the same bits.
    flat_from_s: f64,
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
        let v = inner.speed_m_s;
        MastTruck {
            inner,
            mass_kg,
            stiffness_n_per_m: mass_kg * w * w,
            damping_n_s_per_m: 2.0 * damping_ratio * mass_kg * w,
            position_m,
            lanes: WheelLanes::new(inner),
            flat_from_s: match inner.clear_of_obstacles_s() {
                Some(t) if v > 0.0 => t + 1e-6 / v,
                _ => f64::INFINITY,
            },
        }
    }

    #[inline(always)]
    fn chassis(y: &[f64; 8]) -> State {
        [y[0], y[1], y[2], y[4], y[5], y[6]]
    }

    /// The state derivative from the chassis's `f` (its right-hand side without the mast) and
    /// the mast's spring and damper between the chassis and the mass.
    #[inline(always)]
    fn with_mast(&self, y: &[f64; 8], f: State) -> [f64; 8] {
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
}

// Inlined so that `simulate`'s AVX2 compilation compiles them for it too.
impl OdeSystem<8> for MastTruck<'_> {
    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64; 8]) -> [f64; 8] {
        let f = self
            .lanes
            .rhs(self.inner, t, &Self::chassis(y), t >= self.flat_from_s);
        self.with_mast(y, f)
    }

    const FUSED_SWITCHES: bool = true;
    #[inline(always)]
    fn rhs_switches(&self, t: f64, y: &[f64; 8], g: &mut [f64; MAX_SWITCHES]) -> ([f64; 8], usize) {
        let c = Self::chassis(y);
        let (f, n) = if t >= self.flat_from_s {
            let n = self.inner.switches_flat(&c, g);
            (self.lanes.rhs(self.inner, t, &c, true), n)
        } else {
            self.lanes.rhs_switches(self.inner, t, &c, g)
        };
        (self.with_mast(y, f), n)
    }

    #[inline(always)]
    fn switches(&self, t: f64, y: &[f64; 8], g: &mut [f64; MAX_SWITCHES]) -> usize {
        if t >= self.flat_from_s {
            self.inner.switches_flat(&Self::chassis(y), g)
        } else {
            self.inner.switches(t, &Self::chassis(y), g)
        }
    }

    #[inline(always)]
    fn switch(&self, t: f64, y: &[f64; 8], j: usize) -> f64 {
        self.inner.switch(t, &Self::chassis(y), j)
    }
}

/// One run of the truck with its mast mass, from rest at `eq` (solved with the mast's weight as
/// a static load on the chassis, the mass at rest on its mast). On the widest vector unit the
/// CPU has, as `sim::run` does: the same code compiled for the baseline and with AVX2, the same
/// bits (`tests::both_vector_widths_give_the_same_bits`).
pub fn simulate(m: &MastTruck, eq: &Equilibrium, params: &SimParams) -> Result<Response, SimError> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { simulate_avx2(m, eq, params) };
    }
    simulate_body(m, eq, params)
}

/// [`simulate_body`] compiled with AVX2 (the integrator and the right-hand side inlined into it).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn simulate_avx2(
    m: &MastTruck,
    eq: &Equilibrium,
    params: &SimParams,
) -> Result<Response, SimError> {
    simulate_body(m, eq, params)
}

#[inline(always)]
fn simulate_body(
    m: &MastTruck,
    eq: &Equilibrium,
    params: &SimParams,
) -> Result<Response, SimError> {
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
    // Only the components the record needs (the chassis positions for the wheels, the chassis
    // accelerations for the seat), each by the expression the whole state's would use.
    let exact = params.method.exact_output();
    let seat = |a: [f64; 3]| {
        a[0] + model.vehicle.seat_forward_of_cog_m * a[1] + model.vehicle.seat_left_of_cog_m * a[2]
    };
    let mut extra = 0u64;
    let stats = integrate_on_grid(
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
        // Inlined into the vector path (see `integrate_on_grid`).
        #[inline(always)]
        |k, ts, d: &Dense<8>, th| {
            accel[k] = if exact {
                extra += 1;
                let dy = m.rhs(ts, &d.state(th));
                seat([dy[4], dy[5], dy[6]])
            } else {
                // Written out: `[4, 5, 6].map(..)` was left as a call (perf).
                seat([
                    d.derivative_of(th, 4),
                    d.derivative_of(th, 5),
                    d.derivative_of(th, 6),
                ])
            };
            let (z, p, r) = (d.state_of(th, 0), d.state_of(th, 1), d.state_of(th, 2));
            let w = model.wheel_displacements_m(&[z, p, r, 0.0, 0.0, 0.0]);
            // Plain comparisons (one `maxsd` each, not `f64::max`'s NaN-aware sequence): a
            // non-finite state fails the step's check and the run with it.
            for i in 0..4 {
                let d = -w[i];
                max_d[i] = if d > max_d[i] { d } else { max_d[i] };
                min_d[i] = if d < min_d[i] { d } else { min_d[i] };
            }
        },
    )
    .map(|mut st| {
        st.rhs_evals += extra;
        st
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 compilation of a mast run and the baseline one give the same response bit for
    /// bit, at low, middle and high speed on every built-in tire set.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn both_vector_widths_give_the_same_bits() {
        let params = SimParams::default();
        let cases = super::super::avx2_bit_cases();
        for (case, model, eq) in &cases {
            let m = MastTruck::new(model, 300.0, 4.0, 0.1, 1.3);
            let a = simulate_body(&m, eq, &params).unwrap();
            // SAFETY: the CPU has AVX2 (the cases are empty otherwise).
            let b = unsafe { simulate_avx2(&m, eq, &params) }.unwrap();
            let bits = |r: &Response| -> Vec<u64> {
                r.seat_accel_ms2.iter().map(|x| x.to_bits()).collect()
            };
            assert_eq!(bits(&a), bits(&b), "{case}");
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{case}");
        }
    }
}
