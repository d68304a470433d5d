//! The right-hand side with the four wheels as lanes (for speed: four wheels, one
//! vector operation): the same contact model as
//! `TruckModel::rhs` (docs/model.md#contact), laid out as a structure of arrays (`[f64; 4]` per
//! quantity, FL, FR, RL, RR) and written without per-wheel branches, so that each line is one
//! 4-wide operation the compiler vectorises.
//!
//! Every value is the plain form's bit for bit (`tests/fast_paths.rs` pins it): the same
//! expressions in the same order, each `if` of the plain form turned into a select between
//! both sides, both computed. A side that is not selected may divide by a zero print length or
//! evaluate a shape factor at a meaningless ratio; its value is discarded, so that is harmless.
//! `f64::max(x, 0.0)`, `min`, `max` and `clamp` are written as the comparisons `x > 0 ? x : 0`
//! etc., which compile to one `maxpd` / `minpd` instead of the NaN-aware sequence of `f64::max`.
//! They differ from `f64::max` only for NaN (the state is finite: checked every step) and in the
//! sign of a zero, which no result here depends on: a zero overlap or force is only added,
//! divided and compared with zero.
//!
//! The lanes are built from a model at the start of a run (the stations may be edited after
//! [`TruckModel::new`], e.g. the speed-dependent damping of [`crate::truck`]), not cached in it.

use super::integrate::MAX_SWITCHES;
use super::model::{obstacle_switches, State, TruckModel, SWITCHES_PER_WHEEL};

/// Per-wheel constants of a model, one lane per wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelLanes {
    a_m: [f64; 4],
    b_m: [f64; 4],
    radius_m: [f64; 4],
    shock_advance_m: [f64; 4],
    /// Radius plus shock advance: the reach of [`TruckModel`]'s obstacle test.
    reach_m: [f64; 4],
    x_offset_m: [f64; 4],
    damping_n_s_per_m: [f64; 4],
    /// P_b(1).
    flat_factor: [f64; 4],
    c1: [f64; 4],
    c2: [f64; 4],
    c3: [f64; 4],
    /// Shape-factor coefficients, coefficient-major (`[j][i]`: a_j of wheel i).
    lower: [[f64; 4]; 6],
    upper: [[f64; 4]; 6],
    /// Each wheel's shape-factor clamp kinks (`[i][k]`, NaN where none): the switching
    /// functions r_b − k and r_h − k of [`TruckModel`]'s.
    lower_kinks: [[f64; 4]; 4],
    upper_kinks: [[f64; 4]; 4],
}

/// `x.clamp(0.0, 1.0)` written as the two selects of [`f64::clamp`].
#[inline(always)]
fn clamp01(x: f64) -> f64 {
    let x = if x < 0.0 { 0.0 } else { x };
    if x > 1.0 {
        1.0
    } else {
        x
    }
}

/// `x.max(0.0)` for finite x.
#[inline(always)]
fn pos(x: f64) -> f64 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// [`crate::tire::contact::print_length_m`] with both sides computed.
#[inline(always)]
fn print_length_m(radius_m: f64, centre_above_plane_m: f64) -> f64 {
    let d = centre_above_plane_m;
    let chord = 2.0 * pos(radius_m * radius_m - d * d).sqrt();
    if d >= radius_m {
        0.0
    } else {
        chord
    }
}

/// [`crate::tire::contact`]'s `overlap`.
#[inline(always)]
fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    let hi = if a1 < b1 { a1 } else { b1 };
    let lo = if a0 > b0 { a0 } else { b0 };
    pos(hi - lo)
}

/// [`crate::tire::ShapeFactor::raw`] (Estrin's scheme, the same pairs).
#[inline(always)]
fn shape_raw(c: &[[f64; 4]; 6], i: usize, r: f64) -> f64 {
    let r2 = r * r;
    let lo = c[0][i] + r * c[1][i];
    let mid = c[2][i] + r * c[3][i];
    let hi = c[4][i] + r * c[5][i];
    lo + r2 * (mid + r2 * hi)
}

impl WheelLanes {
    /// The lanes of `model`'s four wheel stations, built at the start of a run.
    pub fn new(model: &TruckModel) -> Self {
        let st = &model.stations;
        let lane = |f: &dyn Fn(usize) -> f64| [f(0), f(1), f(2), f(3)];
        let coeffs = |upper: bool| {
            let mut c = [[0.0; 4]; 6];
            for (i, s) in st.iter().enumerate() {
                let p = if upper { &s.tire.upper } else { &s.tire.lower };
                for (j, &a) in p.padded_coefficients().iter().enumerate() {
                    c[j][i] = a;
                }
            }
            c
        };
        WheelLanes {
            a_m: lane(&|i| st[i].a_m),
            b_m: lane(&|i| st[i].b_m),
            radius_m: lane(&|i| st[i].tire.radius_m),
            shock_advance_m: lane(&|i| st[i].tire.shock_advance_m),
            reach_m: lane(&|i| st[i].tire.radius_m + st[i].tire.shock_advance_m),
            x_offset_m: lane(&|i| st[i].x_offset_m),
            damping_n_s_per_m: lane(&|i| st[i].damping_n_s_per_m),
            flat_factor: lane(&|i| st[i].tire.flat_factor),
            c1: lane(&|i| st[i].tire.law.c1_n_per_m),
            c2: lane(&|i| st[i].tire.law.c2_n_per_m2),
            c3: lane(&|i| st[i].tire.law.c3_n_per_m3),
            lower: coeffs(false),
            upper: coeffs(true),
            lower_kinks: st.each_ref().map(|s| s.tire.lower_kinks),
            upper_kinks: st.each_ref().map(|s| s.tire.upper_kinks),
        }
    }

    /// [`crate::tire::LoadLaw::force_n`] of wheel `i`.
    #[inline(always)]
    fn law(&self, i: usize, z: f64) -> f64 {
        z * (self.c1[i] + z * (self.c2[i] + z * self.c3[i]))
    }

    /// The right-hand side of `model` (built from it by [`Self::new`]); with `flat` the caller
    /// guarantees that no print is in reach of an obstacle, as for [`TruckModel::rhs_flat`].
    /// Equal to `TruckModel::rhs` (and to `rhs_flat` where that is valid) bit for bit.
    #[inline(always)]
    pub fn rhs(&self, model: &TruckModel, t: f64, y: &State, flat: bool) -> State {
        self.eval(model, t, y, flat, None)
    }

    /// [`Self::rhs`] (not flat) and, into `g`, `model`'s switching functions at the same point
    /// (`TruckModel::switches`, bit for bit; returns their count). The switching functions are
    /// the contact's own print lengths and ratios, so here they cost little more than the
    /// stores: the integrator asks for them at the end of each step, where its last stage
    /// evaluates the right-hand side anyway.
    #[inline(always)]
    pub fn rhs_switches(
        &self,
        model: &TruckModel,
        t: f64,
        y: &State,
        g: &mut [f64; MAX_SWITCHES],
    ) -> (State, usize) {
        (
            self.eval(model, t, y, false, Some(g)),
            4 * SWITCHES_PER_WHEEL,
        )
    }

    #[inline(always)]
    fn eval(
        &self,
        model: &TruckModel,
        t: f64,
        y: &State,
        flat: bool,
        mut g: Option<&mut [f64; MAX_SWITCHES]>,
    ) -> State {
        let mut w = [0.0; 4];
        let mut wdot = [0.0; 4];
        let mut elastic = [0.0; 4];
        for i in 0..4 {
            w[i] = y[0] + self.a_m[i] * y[1] + self.b_m[i] * y[2];
            wdot[i] = y[3] + self.a_m[i] * y[4] + self.b_m[i] * y[5];
            // Flat ground: P_b(1) F(δ) for δ = −w > 0 ([`ContactTire::flat_force_n`]).
            let d = -w[i];
            let f = self.flat_factor[i] * self.law(i, d);
            elastic[i] = if d > 0.0 { f } else { 0.0 };
        }
        if let Some(g) = g.as_deref_mut() {
            // Ground contact everywhere; the obstacle's functions are zero (inactive) out of
            // its reach and written by `axle_contacts` within it. Filled a wheel at a time:
            // a short fill of known length is a few vector stores, the whole array a call.
            for i in 0..4 {
                let o = &mut g[i * SWITCHES_PER_WHEEL..(i + 1) * SWITCHES_PER_WHEEL];
                o.fill(0.0);
                o[0] = -w[i];
            }
        }
        if !flat {
            self.obstacle_contacts(model, t, &w, &mut elastic, g);
        }
        // The damped, unilateral total force [`ContactTire::total_force_n`].
        let mut force = [0.0; 4];
        for i in 0..4 {
            let f = pos(elastic[i] - self.damping_n_s_per_m[i] * wdot[i]);
            force[i] = if elastic[i] > 0.0 { f } else { 0.0 };
        }
        // The generalised forces summed wheel after wheel, as in the plain form (not a tree:
        // a different order of the additions would change the last bits).
        let (mut fz, mut my, mut mx) = (0.0, 0.0, 0.0);
        for i in 0..4 {
            fz += force[i];
            my += self.a_m[i] * force[i];
            mx += self.b_m[i] * force[i];
        }
        let acc = model.generalised_accelerations(fz, my, mx);
        [y[3], y[4], y[5], acc[0], acc[1], acc[2]]
    }

    /// Replace the elastic force of every wheel whose print is in reach of an obstacle by the
    /// full contact ([`crate::tire::ContactTire::elastic`]). All four lanes are computed once any
    /// wheel is in reach, and selected per lane.
    #[inline(always)]
    fn obstacle_contacts(
        &self,
        model: &TruckModel,
        t: f64,
        w: &[f64; 4],
        elastic: &mut [f64; 4],
        mut g: Option<&mut [f64; MAX_SWITCHES]>,
    ) {
        let obstacles = &model.course.obstacles;
        let fx = model.front_x_m(t);
        let mut x = [0.0; 4];
        for i in 0..4 {
            x[i] = fx + self.x_offset_m[i];
        }
        // The obstacle each print can touch ([`crate::road::Course::obstacle_near`]).
        let (mut start, mut len, mut height) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        match obstacles.len() {
            0 => return,
            1 => {
                let o = &obstacles[0];
                start = [o.start_m; 4];
                len = [o.length_m; 4];
                height = [o.height_m; 4];
            }
            _ => {
                for i in 0..4 {
                    let o = model.course.obstacle_near(x[i]).expect("obstacles");
                    (start[i], len[i], height[i]) = (o.start_m, o.length_m, o.height_m);
                }
            }
        }
        let mut rel = [0.0; 4];
        let mut near = [false; 4];
        for i in 0..4 {
            rel[i] = x[i] - start[i];
            near[i] = rel[i] > -self.reach_m[i] && rel[i] < len[i] + self.reach_m[i];
        }
        // The two wheels of an axle share their track position and tire, so they are in
        // reach together: the contact is computed an axle (two lanes) at a time.
        if near[0] | near[1] {
            let g = g.as_deref_mut();
            self.axle_contacts::<0>(&rel, &len, &height, w, &near, elastic, g);
        }
        if near[2] | near[3] {
            self.axle_contacts::<2>(&rel, &len, &height, w, &near, elastic, g);
        }
    }

    /// [`Self::obstacle_contacts`] for the two wheels of an axle, lanes `FIRST` and `FIRST + 1`
    /// (a constant, so that the pair is one 2-wide operation); with `g`, their switching
    /// functions too (written by the plain model's own `obstacle_switches`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn axle_contacts<const FIRST: usize>(
        &self,
        rel: &[f64; 4],
        len: &[f64; 4],
        height: &[f64; 4],
        w: &[f64; 4],
        near: &[bool; 4],
        elastic: &mut [f64; 4],
        mut g: Option<&mut [f64; MAX_SWITCHES]>,
    ) {
        for k in 0..2 {
            let i = FIRST + k;
            if !near[i] {
                continue;
            }
            let (r, l, h, d) = (self.radius_m[i], len[i], height[i], self.shock_advance_m[i]);
            let xr = rel[i];
            let z = r + w[i];
            let delta = r - z;
            let delta_o = delta + h;
            let mut f = 0.0;
            // Ground part: r_b, the share of the ground print outside [−Δ, l + Δ].
            let lg = print_length_m(r, z);
            let (v0, v1) = (-d, l + d);
            let rb = if lg > 0.0 {
                1.0 - overlap(xr - 0.5 * lg, xr + 0.5 * lg, v0, v1) / lg
            } else if xr > v0 && xr < v1 {
                0.0
            } else {
                1.0
            };
            let pb = if rb == 1.0 {
                self.flat_factor[i]
            } else {
                clamp01(shape_raw(&self.lower, i, rb))
            };
            if delta > 0.0 {
                f += pb * self.law(i, delta);
            }
            // Obstacle-top part: r_h, the share of the obstacle-plane print on [0, l].
            let lo = print_length_m(r, z - h);
            let rh = if lo > 0.0 {
                overlap(xr - 0.5 * lo, xr + 0.5 * lo, 0.0, l) / lo
            } else if 0.0 <= xr && xr <= l {
                1.0
            } else {
                0.0
            };
            let ph = if rh == 0.0 {
                0.0
            } else {
                clamp01(shape_raw(&self.upper, i, rh))
            };
            if delta_o > 0.0 && ph > 0.0 {
                f += ph * self.law(i, delta_o);
            }
            elastic[i] = f;
            if let Some(g) = g.as_deref_mut() {
                let o = &mut g[i * SWITCHES_PER_WHEEL..(i + 1) * SWITCHES_PER_WHEEL];
                let kinks = [&self.lower_kinks[i], &self.upper_kinks[i]];
                obstacle_switches(o, w[i], xr, [lg, lo], [l, h, d], [rb, rh], kinks);
            }
        }
    }
}
