//! The equations of motion [R §IV-1] (docs/model.md#vehicle, docs/model.md#contact): a rigid
//! chassis (heave Z, pitch θ, roll φ) on four INRS tires, forward motion imposed at constant speed.
//!
//! State `y = [Z, θ, φ, Ż, θ̇, φ̇]`, measured from the undeflected level pose (wheel centres at
//! their radius above the ground). Generalised forces `ΣF_i − m g`, `Σa_i F_i`, `Σb_i F_i`.

use crate::road::Course;
use crate::tire::{ContactTire, TireSet};
use crate::vehicle::{Vehicle, Wheel};

use super::integrate::{OdeSystem, MAX_SWITCHES};

/// Size of the chassis state `[Z, θ, φ, Ż, θ̇, φ̇]`.
pub const N_STATE: usize = 6;
/// The chassis state `[Z, θ, φ, Ż, θ̇, φ̇]`: heave (m, up positive), pitch (rad, nose up),
/// roll (rad, left side up), then their rates, from the undeflected level pose.
pub type State = [f64; N_STATE];

/// One wheel station with its tire.
#[derive(Debug, Clone, PartialEq)]
pub struct Station {
    /// Which wheel (FL, FR, RL, RR).
    pub wheel: Wheel,
    /// Position forward of the CoG (m): a_i of `w_i = Z + a_i θ + b_i φ`.
    pub a_m: f64,
    /// Position left of the CoG (m): b_i.
    pub b_m: f64,
    /// Track position of this wheel centre relative to the front wheel centres (0 or −wheelbase).
    pub x_offset_m: f64,
    /// The wheel's tire contact model (the axle's tire).
    pub tire: ContactTire,
    /// Damping used in this run (N s/m).
    pub damping_n_s_per_m: f64,
}

/// Everything evaluated for one wheel at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelEval {
    /// Vertical displacement of the wheel centre from its undeflected height (m).
    pub w_m: f64,
    /// Ground deflection R − z (m): the report's "wheel deflection" [R §V-1-3-1].
    pub deflection_m: f64,
    /// Elastic force F_e (N), before damping and the unilateral clip (docs/model.md#contact).
    pub elastic_n: f64,
    /// Total contact force after damping and the unilateral clip (N).
    pub force_n: f64,
}

/// The truck on its tires over a course, at one speed.
#[derive(Debug, Clone)]
pub struct TruckModel {
    /// Truck body: mass, inertias, geometry and seat position (docs/model.md#vehicle).
    pub vehicle: Vehicle,
    /// The four wheel stations, FL, FR, RL, RR.
    pub stations: [Station; 4],
    /// The road the truck crosses: the obstacles along the track.
    pub course: Course,
    /// Imposed forward speed v (m/s).
    pub speed_m_s: f64,
    /// Front wheel centre track position at t = 0.
    pub x0_m: f64,
    /// A static point load on the chassis (N, downward) at (a, b) from the CoG: the weight of a
    /// secondary mass carried by the chassis (the mast-mode effect).
    pub static_load: Option<(f64, f64, f64)>,
    inv_mass: f64,
    inv_pitch: f64,
    inv_roll: f64,
    gravity: f64,
    seat_a_m: f64,
    seat_b_m: f64,
}

impl TruckModel {
    /// The model of `vehicle` on `tires` over `course` at `speed_m_s` (m/s), front wheel centres
    /// starting 1 m before the first obstacle (docs/model.md#obstacle).
    pub fn new(vehicle: &Vehicle, tires: &TireSet, course: &Course, speed_m_s: f64) -> Self {
        let station = |wheel: Wheel| {
            let (a, b) = vehicle.wheel_position_m(wheel);
            let t = if wheel.is_front() {
                &tires.front
            } else {
                &tires.rear
            };
            Station {
                wheel,
                a_m: a,
                b_m: b,
                x_offset_m: if wheel.is_front() {
                    0.0
                } else {
                    -vehicle.wheelbase_m
                },
                tire: t.contact(),
                damping_n_s_per_m: t.damping_n_s_per_m,
            }
        };
        TruckModel {
            vehicle: vehicle.clone(),
            stations: Wheel::ALL.map(station),
            course: course.clone(),
            speed_m_s,
            x0_m: course.start_front_m(),
            static_load: None,
            inv_mass: 1.0 / vehicle.mass_kg,
            inv_pitch: 1.0 / vehicle.pitch_inertia_kg_m2,
            inv_roll: 1.0 / vehicle.roll_inertia_kg_m2,
            gravity: vehicle.gravity_m_per_s2,
            seat_a_m: vehicle.seat_forward_of_cog_m,
            seat_b_m: vehicle.seat_left_of_cog_m,
        }
    }

    /// Diagonal of the mass matrix (kg, kg m², kg m²) for [Z, θ, φ].
    pub fn mass_diag(&self) -> [f64; 3] {
        [
            self.vehicle.mass_kg,
            self.vehicle.pitch_inertia_kg_m2,
            self.vehicle.roll_inertia_kg_m2,
        ]
    }

    /// Track position of the front wheel centres at time t.
    #[inline(always)]
    pub fn front_x_m(&self, t: f64) -> f64 {
        self.x0_m + self.speed_m_s * t
    }

    /// The obstacle (and the wheel's position relative to its leading edge) that can touch a
    /// print centred at track position `x_m`, or `None` when every obstacle is farther than
    /// the radius plus the shock advance: then `r_b = 1`, `r_h = 0` exactly and the contact is
    /// the flat-ground one (P_h(0) = 0 is validated), which needs no print geometry.
    #[inline(always)]
    fn obstacle_in_reach(&self, s: &Station, x_m: f64) -> Option<(f64, &crate::tire::Obstacle)> {
        let ob = self.course.obstacle_near(x_m)?;
        let rel = x_m - ob.start_m;
        let reach = s.tire.radius_m + s.tire.shock_advance_m;
        (rel > -reach && rel < ob.length_m + reach).then_some((rel, ob))
    }

    /// Evaluate one wheel.
    #[inline(always)]
    pub fn wheel(&self, i: usize, t: f64, y: &State) -> WheelEval {
        self.wheel_on(i, t, y, false)
    }

    /// Evaluate one wheel; with `flat` the caller guarantees that no obstacle is in reach
    /// ([`Self::obstacle_in_reach`] is `None`), so the test is skipped: the same value, bit
    /// for bit, since the `None` branch is the one taken.
    #[inline(always)]
    fn wheel_on(&self, i: usize, t: f64, y: &State, flat: bool) -> WheelEval {
        let s = &self.stations[i];
        let w = y[0] + s.a_m * y[1] + s.b_m * y[2];
        let wdot = y[3] + s.a_m * y[4] + s.b_m * y[5];
        let z = s.tire.radius_m + w;
        let x = self.front_x_m(t) + s.x_offset_m;
        let near = if flat {
            None
        } else {
            self.obstacle_in_reach(s, x)
        };
        let elastic = match near {
            Some((rel, ob)) => s.tire.elastic(rel, z, Some(ob)).elastic_n,
            None => s.tire.flat_force_n(-w),
        };
        WheelEval {
            w_m: w,
            deflection_m: -w,
            elastic_n: elastic,
            force_n: ContactTire::total_force_n(elastic, s.damping_n_s_per_m, wdot),
        }
    }

    /// Accelerations [Z̈, θ̈, φ̈] and the four wheel evaluations.
    #[inline(always)]
    pub fn accelerations(&self, t: f64, y: &State) -> ([f64; 3], [WheelEval; 4]) {
        self.accelerations_on(t, y, false)
    }

    /// [`Self::accelerations`]; `flat` as in [`Self::wheel_on`].
    #[inline(always)]
    fn accelerations_on(&self, t: f64, y: &State, flat: bool) -> ([f64; 3], [WheelEval; 4]) {
        let ev = [
            self.wheel_on(0, t, y, flat),
            self.wheel_on(1, t, y, flat),
            self.wheel_on(2, t, y, flat),
            self.wheel_on(3, t, y, flat),
        ];
        let mut fz = 0.0;
        let mut my = 0.0;
        let mut mx = 0.0;
        for (s, e) in self.stations.iter().zip(&ev) {
            fz += e.force_n;
            my += s.a_m * e.force_n;
            mx += s.b_m * e.force_n;
        }
        (self.generalised_accelerations(fz, my, mx), ev)
    }

    /// [Z̈, θ̈, φ̈] from the summed tire force `fz` and its moments `my`, `mx` about the CoG:
    /// the static point load subtracted, gravity added.
    #[inline(always)]
    pub fn generalised_accelerations(&self, mut fz: f64, mut my: f64, mut mx: f64) -> [f64; 3] {
        if let Some((l, a, b)) = self.static_load {
            fz -= l;
            my -= a * l;
            mx -= b * l;
        }
        [
            fz * self.inv_mass - self.gravity,
            my * self.inv_pitch,
            mx * self.inv_roll,
        ]
    }

    /// Seat-base vertical acceleration `Z̈ + a_s θ̈ + b_s φ̈` (docs/model.md#vehicle) from a state
    /// derivative.
    #[inline(always)]
    pub fn seat_acceleration(&self, ydot: &State) -> f64 {
        ydot[3] + self.seat_a_m * ydot[4] + self.seat_b_m * ydot[5]
    }

    /// Vertical displacement of each wheel centre from a state.
    #[inline(always)]
    pub fn wheel_displacements_m(&self, y: &State) -> [f64; 4] {
        // Written out: `[0, 1, 2, 3].map(..)` was left as a call (callgrind).
        let w = |s: &Station| y[0] + s.a_m * y[1] + s.b_m * y[2];
        let st = &self.stations;
        [w(&st[0]), w(&st[1]), w(&st[2]), w(&st[3])]
    }

    /// Whether wheel `i` has an elastic contact force, decided cheaply when the answer does not
    /// need the contact geometry: far (more than a radius plus the shock advance) from every
    /// obstacle, the tire touches iff its ground deflection is positive (P_b(1) > 0 is
    /// validated). `None`: near an obstacle, evaluate the contact.
    #[inline(always)]
    pub fn touches_cheap(&self, i: usize, t: f64, w_m: f64) -> Option<bool> {
        let s = &self.stations[i];
        let x = self.front_x_m(t) + s.x_offset_m;
        let reach = s.tire.radius_m + s.tire.shock_advance_m + 0.01;
        let near = self
            .course
            .obstacles
            .iter()
            .any(|o| x > o.start_m - reach && x < o.start_m + o.length_m + reach);
        if near {
            None
        } else {
            Some(w_m < 0.0)
        }
    }

    /// Time (s) before which nothing can happen: all prints are clear of every obstacle's zone of
    /// influence (the virtual obstacle `[−Δ, l+Δ]` for the ground print, `[0, l]` for the upper
    /// print) when the truck sits at its static pose `y_eq`. `None` with no obstacle.
    pub fn quiet_until_s(&self, y_eq: &State) -> Option<f64> {
        let first = self.course.obstacles.first()?;
        let w = self.wheel_displacements_m(y_eq);
        let mut t_min = f64::INFINITY;
        for (s, wi) in self.stations.iter().zip(w) {
            let r = s.tire.radius_m;
            let z = r + wi;
            let lg = crate::tire::contact::print_length_m(r, z);
            let lo = crate::tire::contact::print_length_m(r, z - first.height_m);
            // Leading edge of the wider influence zone, in track coordinates.
            let reach = (0.5 * lg + s.tire.shock_advance_m).max(0.5 * lo);
            let x_hit = first.start_m - reach - s.x_offset_m; // front-axle position at contact
            let t = (x_hit - self.x0_m) / self.speed_m_s;
            t_min = t_min.min(t);
        }
        // Stay a millimetre of travel clear of the geometric first contact.
        Some((t_min - 1e-3 / self.speed_m_s).max(0.0))
    }
}

impl TruckModel {
    /// The right-hand side on flat ground: valid (and equal to [`OdeSystem::rhs`] bit for bit)
    /// only where no print is in reach of an obstacle, e.g. from
    /// [`Self::clear_of_obstacles_s`] on; it skips the obstacle tests of the four wheels.
    #[inline(always)]
    pub fn rhs_flat(&self, t: f64, y: &State) -> State {
        let (acc, _) = self.accelerations_on(t, y, true);
        [y[3], y[4], y[5], acc[0], acc[1], acc[2]]
    }

    /// [`OdeSystem::switches`] on flat ground (same validity as [`Self::rhs_flat`]): only the
    /// ground contacts are active.
    #[inline(always)]
    pub fn switches_flat(&self, y: &State, g: &mut [f64; MAX_SWITCHES]) -> usize {
        // A wheel at a time: a short fill of known length is a few vector stores, the whole
        // array a call.
        for i in 0..4 {
            let s = &self.stations[i];
            let o = &mut g[i * SWITCHES_PER_WHEEL..(i + 1) * SWITCHES_PER_WHEEL];
            o.fill(0.0);
            o[0] = -(y[0] + s.a_m * y[1] + s.b_m * y[2]);
        }
        4 * SWITCHES_PER_WHEEL
    }

    /// Time (s) after which every wheel centre is past the last obstacle's zone of influence
    /// (its trailing edge plus the radius and the shock advance, the reach of
    /// `Self::obstacle_in_reach`) for good: from then on every contact is the flat-ground
    /// one and the truck decays freely. `None` with no obstacle.
    pub fn clear_of_obstacles_s(&self) -> Option<f64> {
        let last = self
            .course
            .obstacles
            .iter()
            .map(|o| o.start_m + o.length_m)
            .reduce(f64::max)?;
        let x_clear = self
            .stations
            .iter()
            .map(|s| last + s.tire.radius_m + s.tire.shock_advance_m - s.x_offset_m)
            .fold(f64::NEG_INFINITY, f64::max);
        Some((x_clear - self.x0_m) / self.speed_m_s)
    }
}

/// Switching functions per wheel (see [`OdeSystem::switches`]).
pub const SWITCHES_PER_WHEEL: usize = 18;

impl OdeSystem<N_STATE> for TruckModel {
    #[inline(always)]
    fn rhs(&self, t: f64, y: &State) -> State {
        let (acc, _) = self.accelerations(t, y);
        [y[3], y[4], y[5], acc[0], acc[1], acc[2]]
    }

    /// The kinks of the contact force (docs/model.md#integrator): ground contact (δ = 0) anywhere,
    /// and near an obstacle the obstacle-top contact (δ_o = 0), the four print-edge /
    /// virtual-obstacle-edge coincidences of the ground print, the four print-edge / obstacle-edge
    /// coincidences of the upper print, and the ratios where the shape factors reach their clamps.
    // Inlined, like `rhs`, so that a run's AVX2 compilation (`sim::run`) compiles them for it.
    #[inline(always)]
    fn switches(&self, t: f64, y: &State, g: &mut [f64; MAX_SWITCHES]) -> usize {
        for i in 0..4 {
            let o = &mut g[i * SWITCHES_PER_WHEEL..(i + 1) * SWITCHES_PER_WHEEL];
            self.wheel_switches(i, t, y, o);
        }
        4 * SWITCHES_PER_WHEEL
    }

    /// One function alone, computing only the print it depends on (the root finder calls this
    /// a few times per located kink); the same expressions as [`Self::switches`], bit for bit.
    #[inline(always)]
    fn switch(&self, t: f64, y: &State, j: usize) -> f64 {
        use crate::tire::contact::{lower_ratio, print_length_m, upper_ratio};
        let (i, k) = (j / SWITCHES_PER_WHEEL, j % SWITCHES_PER_WHEEL);
        let s = &self.stations[i];
        let w = y[0] + s.a_m * y[1] + s.b_m * y[2];
        if k == 0 {
            return -w;
        }
        let r = s.tire.radius_m;
        let z = r + w;
        let x = self.front_x_m(t) + s.x_offset_m;
        let Some((rel, ob)) = self.obstacle_in_reach(s, x) else {
            return 0.0;
        };
        let (l, h, d) = (ob.length_m, ob.height_m, s.tire.shock_advance_m);
        match k {
            1 => h - w,
            2..=5 | 10..=13 => {
                let lg = print_length_m(r, z);
                match k {
                    2 => rel + 0.5 * lg + d,
                    3 => rel - 0.5 * lg + d,
                    4 => rel + 0.5 * lg - l - d,
                    5 => rel - 0.5 * lg - l - d,
                    _ => {
                        let kb = s.tire.lower_kinks[k - 10];
                        if kb.is_nan() {
                            0.0
                        } else {
                            lower_ratio(rel, lg, l, d) - kb
                        }
                    }
                }
            }
            _ => {
                let lo = print_length_m(r, z - h);
                match k {
                    6 => rel + 0.5 * lo,
                    7 => rel - 0.5 * lo,
                    8 => rel + 0.5 * lo - l,
                    9 => rel - 0.5 * lo - l,
                    _ => {
                        let kh = s.tire.upper_kinks[k - 14];
                        if kh.is_nan() {
                            0.0
                        } else {
                            upper_ratio(rel, lo, l) - kh
                        }
                    }
                }
            }
        }
    }
}

/// One wheel's switching functions beyond the ground contact, `o[1..18]` of
/// [`TruckModel::switches`], while its print is in reach of an obstacle. From the wheel's
/// displacement `w_m` and position `rel_m` past the obstacle's leading edge; the ground and
/// obstacle-plane print lengths `[L, L_o]`; the obstacle's length and height and the tire's shock
/// advance `[l, h, Δ]`; the lower and upper ratios `[r_b, r_h]`; and the tire's clamp kinks of
/// each (NaN where none). The plain model and the wheel lanes both write them here, so that the
/// two give the same values.
#[inline(always)]
pub(super) fn obstacle_switches(
    o: &mut [f64],
    w_m: f64,
    rel_m: f64,
    [lg, lo]: [f64; 2],
    [l, h, d]: [f64; 3],
    [rb, rh]: [f64; 2],
    [lower_kinks, upper_kinks]: [&[f64; 4]; 2],
) {
    o[1] = h - w_m;
    o[2] = rel_m + 0.5 * lg + d;
    o[3] = rel_m - 0.5 * lg + d;
    o[4] = rel_m + 0.5 * lg - l - d;
    o[5] = rel_m - 0.5 * lg - l - d;
    o[6] = rel_m + 0.5 * lo;
    o[7] = rel_m - 0.5 * lo;
    o[8] = rel_m + 0.5 * lo - l;
    o[9] = rel_m - 0.5 * lo - l;
    for k in 0..4 {
        let kb = lower_kinks[k];
        o[10 + k] = if kb.is_nan() { 0.0 } else { rb - kb };
        let kh = upper_kinks[k];
        o[14 + k] = if kh.is_nan() { 0.0 } else { rh - kh };
    }
}

impl TruckModel {
    #[inline(always)]
    fn wheel_switches(&self, i: usize, t: f64, y: &State, o: &mut [f64]) {
        use crate::tire::contact::{lower_ratio, print_length_m, upper_ratio};
        {
            let s = &self.stations[i];
            let w = y[0] + s.a_m * y[1] + s.b_m * y[2];
            let r = s.tire.radius_m;
            let z = r + w;
            o[0] = -w;
            let x = self.front_x_m(t) + s.x_offset_m;
            match self.obstacle_in_reach(s, x) {
                None => o[1..].fill(0.0),
                Some((rel, ob)) => {
                    let (l, h, d) = (ob.length_m, ob.height_m, s.tire.shock_advance_m);
                    let lg = print_length_m(r, z);
                    let lo = print_length_m(r, z - h);
                    let ratios = [lower_ratio(rel, lg, l, d), upper_ratio(rel, lo, l)];
                    let kinks = [&s.tire.lower_kinks, &s.tire.upper_kinks];
                    obstacle_switches(o, w, rel, [lg, lo], [l, h, d], ratios, kinks);
                }
            }
        }
    }
}
