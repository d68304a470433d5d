//! The tilt-table static pose (docs/model.md#stability): the truck standing on a platform tilted by
//! β about x (left side up positive) or by α about y (front down positive), on its tires with the
//! full ground print (`P_b(1) F(δ)`), unilateral (a lifted tire carries nothing, never pulls), the
//! body in the small-angle pose (Z, θ, φ) of docs/model.md#vehicle relative to the platform, the
//! tires' in-plane forces rigid (no slip). With the CoG at height h above the platform:
//!
//! ```text
//! Σ F_i     = M g cos β cos α
//! Σ a_i F_i =  M g h (sin α − θ cos β cos α)
//! Σ b_i F_i = −M g h (sin β + φ cos β cos α)
//! ```
//!
//! The θ and φ terms are the tire compliance: the body leans on its tires and its CoG moves by
//! h θ, h φ over the platform (the pendulum term).
//!
//! Solving at a given tilt is the natural problem, but near the tip the equilibrium branch
//! folds (the tilt reaches a maximum and turns back) and the Jacobian in (Z, θ, φ) becomes
//! singular: Newton at a given tilt cannot tell "no equilibrium" from "a poor start". The
//! envelope is therefore traced with the body's rotation about the tilt axis as the parameter
//! (roll for a lateral tilt, pitch for a forward one) and the tilt angle as an unknown: that
//! problem stays regular through the fold, and every event along the branch (a wheel lifting,
//! the tilt turning back, a tire bottoming out, Newton failing) is located by halving the
//! step on a yes/no test down to 1e-9 of the pose scale.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use crate::error::{InputError, SimError};
use crate::tire::{LoadLaw, TireSet};
use crate::vehicle::{Vehicle, Wheel};

/// One wheel on the tilt table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportWheel {
    /// Which wheel (FL, FR, RL, RR).
    pub wheel: Wheel,
    /// Position forward of the CoG (m).
    pub a_m: f64,
    /// Position left of the CoG (m).
    pub b_m: f64,
    /// Ground shape factor on flat ground, P_b(1) (docs/model.md#contact).
    pub flat_factor: f64,
    /// Load/deflection law of the wheel's tire (SI).
    pub law: LoadLaw,
    /// Unloaded radius R of the tire (m): a loaded tire reaching it has bottomed out.
    pub radius_m: f64,
}

impl SupportWheel {
    /// Tire load (N) and tangent stiffness (N/m) at ground deflection `deflection_m`: unilateral,
    /// a tire whose law has turned negative carries nothing (docs/model.md#contact).
    fn load(&self, deflection_m: f64) -> (f64, f64) {
        if deflection_m <= 0.0 {
            return (0.0, 0.0);
        }
        let f = self.flat_factor * self.law.force_n(deflection_m);
        if f <= 0.0 {
            return (0.0, 0.0);
        }
        (
            f,
            self.flat_factor * self.law.stiffness_n_per_m(deflection_m),
        )
    }
}

/// A rigid body on four tires, as the tilt table sees it: the truck (or the truck and its
/// payload combined, docs/model.md#payload) with the CoG height the vibration model does not need.
#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    /// The four wheels, FL, FR, RL, RR.
    pub wheels: [SupportWheel; 4],
    /// M g (N).
    pub weight_n: f64,
    /// Height h of the CoG above the platform (m).
    pub cog_height_m: f64,
    /// Smallest full track and the wheelbase (m): the levers that scale the pose.
    pub track_m: f64,
    /// Wheelbase (m).
    pub wheelbase_m: f64,
}

impl Support {
    /// The body of `vehicle` as it is (call [`Vehicle::combined`] first for a laden truck) on
    /// `tires`. Needs the vehicle's `cog_height_m`.
    pub fn new(vehicle: &Vehicle, tires: &TireSet) -> Result<Support, InputError> {
        let body = vehicle.combined();
        let h = body.cog_height_m.ok_or_else(|| {
            InputError::new(
                "cog_height_m",
                "",
                "missing: the tilt-table statics need the height of the CoG above the ground \
                 (0.64 m for the FD20 [R §I-2-3])",
            )
        })?;
        let wheels = Wheel::ALL.map(|w| {
            let (a, b) = body.wheel_position_m(w);
            let t = if w.is_front() {
                &tires.front
            } else {
                &tires.rear
            };
            SupportWheel {
                wheel: w,
                a_m: a,
                b_m: b,
                flat_factor: t.lower_shape.eval(1.0),
                law: t.law,
                radius_m: t.radius_m,
            }
        });
        Ok(Support {
            wheels,
            weight_n: body.weight_n(),
            cog_height_m: h,
            track_m: body.front_track_m.min(body.rear_track_m),
            wheelbase_m: body.wheelbase_m,
        })
    }
}

/// A platform tilt (rad): `about_x_rad` = β, left side up positive; `about_y_rad` = α, front
/// down positive (docs/model.md#stability).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Tilt {
    /// β, the tilt about x (rad, left side up positive).
    pub about_x_rad: f64,
    /// α, the tilt about y (rad, front down positive).
    pub about_y_rad: f64,
}

/// The direction a platform is tilted in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// β > 0: the left side up, the truck leans onto its right wheels.
    LeftUp,
    /// β < 0.
    RightUp,
    /// α > 0: the front down, the truck leans onto its front axle.
    FrontDown,
    /// α < 0.
    RearDown,
}

impl Direction {
    /// The direction's name in outputs (`left-up`, `right-up`, `front-down`, `rear-down`).
    pub const fn label(self) -> &'static str {
        match self {
            Direction::LeftUp => "left-up",
            Direction::RightUp => "right-up",
            Direction::FrontDown => "front-down",
            Direction::RearDown => "rear-down",
        }
    }

    /// The tilt of magnitude `angle_rad` in this direction.
    pub fn tilt(self, angle_rad: f64) -> Tilt {
        let (ax, ay) = self.unit();
        Tilt {
            about_x_rad: ax * angle_rad,
            about_y_rad: ay * angle_rad,
        }
    }

    /// (dβ, dα) per unit tilt.
    fn unit(self) -> (f64, f64) {
        match self {
            Direction::LeftUp => (1.0, 0.0),
            Direction::RightUp => (-1.0, 0.0),
            Direction::FrontDown => (0.0, 1.0),
            Direction::RearDown => (0.0, -1.0),
        }
    }

    /// The pose coordinate that grows as the platform tilts (index into [Z, θ, φ]) and its sign:
    /// a left-up tilt rolls the body left side up (φ > 0), a front-down tilt pitches it nose
    /// down (θ < 0).
    fn driver(self) -> (usize, f64) {
        match self {
            Direction::LeftUp => (2, 1.0),
            Direction::RightUp => (2, -1.0),
            Direction::FrontDown => (1, -1.0),
            Direction::RearDown => (1, 1.0),
        }
    }
}

/// The static pose on the tilted platform.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TiltPose {
    /// The platform tilt of this pose.
    pub tilt: Tilt,
    /// Heave of the CoG from the undeflected pose, normal to the platform (m, up positive).
    pub heave_m: f64,
    /// Pitch relative to the platform (rad, nose up positive).
    pub pitch_rad: f64,
    /// Roll relative to the platform (rad, left side up positive).
    pub roll_rad: f64,
    /// Wheel loads normal to the platform FL, FR, RL, RR (N).
    pub wheel_loads_n: [f64; 4],
    /// Ground deflections FL, FR, RL, RR (m); negative: the wheel is off the platform.
    pub deflections_m: [f64; 4],
}

impl TiltPose {
    /// Number of wheels carrying a load.
    pub fn loaded_wheels(&self) -> usize {
        self.wheel_loads_n.iter().filter(|&&f| f > 0.0).count()
    }
}

/// Residual of the three equations at pose q and tilt, with its derivatives.
struct Eval {
    r: Vector3<f64>,
    /// ∂r/∂q.
    jq: Matrix3<f64>,
    /// ∂r/∂β, ∂r/∂α.
    dr_dbeta: Vector3<f64>,
    dr_dalpha: Vector3<f64>,
    loads: [f64; 4],
    deflections: [f64; 4],
}

impl Support {
    fn eval(&self, q: &Vector3<f64>, tilt: Tilt) -> Eval {
        let (w, h) = (self.weight_n, self.cog_height_m);
        let (sb, cb) = tilt.about_x_rad.sin_cos();
        let (sa, ca) = tilt.about_y_rad.sin_cos();
        let (theta, phi) = (q[1], q[2]);
        let mut r = Vector3::new(
            -w * cb * ca,
            -w * h * (sa - theta * cb * ca),
            w * h * (sb + phi * cb * ca),
        );
        let mut jq = Matrix3::zeros();
        jq[(1, 1)] = w * h * cb * ca;
        jq[(2, 2)] = w * h * cb * ca;
        let mut loads = [0.0; 4];
        let mut deflections = [0.0; 4];
        for (i, wh) in self.wheels.iter().enumerate() {
            let s = Vector3::new(1.0, wh.a_m, wh.b_m);
            let d = -s.dot(q);
            let (f, k) = wh.load(d);
            deflections[i] = d;
            loads[i] = f;
            r += s * f;
            jq -= s * s.transpose() * k;
        }
        let dr_dbeta = Vector3::new(
            w * sb * ca,
            -w * h * theta * sb * ca,
            w * h * (cb - phi * sb * ca),
        );
        let dr_dalpha = Vector3::new(
            w * cb * sa,
            -w * h * (ca + theta * cb * sa),
            -w * h * phi * cb * sa,
        );
        Eval {
            r,
            jq,
            dr_dbeta,
            dr_dalpha,
            loads,
            deflections,
        }
    }

    fn pose_at(&self, q: &Vector3<f64>, tilt: Tilt) -> TiltPose {
        let e = self.eval(q, tilt);
        TiltPose {
            tilt,
            heave_m: q[0],
            pitch_rad: q[1],
            roll_rad: q[2],
            wheel_loads_n: e.loads,
            deflections_m: e.deflections,
        }
    }

    /// The first loaded wheel at or past its radius (the tire bottoms out), if any.
    fn bottomed(&self, p: &TiltPose) -> Option<usize> {
        (0..4).find(|&i| p.wheel_loads_n[i] > 0.0 && p.deflections_m[i] >= self.wheels[i].radius_m)
    }

    fn tolerance(&self) -> f64 {
        1e-10 * self.weight_n
    }

    /// Pose at a given tilt by Newton from `start` (pose [Z, θ, φ]); `None` when Newton does not
    /// converge. No check of stability or bottoming.
    fn newton_at_tilt(&self, tilt: Tilt, start: Vector3<f64>) -> Option<Vector3<f64>> {
        newton(
            |q| {
                let e = self.eval(q, tilt);
                (e.r, e.jq)
            },
            start,
            self.tolerance(),
        )
    }

    /// Pose with the driving coordinate of `dir` fixed at `c` (signed as in
    /// [`Direction::driver`]) and the tilt magnitude free: unknowns u = (the other two pose
    /// coordinates, tilt). `None` when Newton does not converge.
    fn newton_at_driver(
        &self,
        dir: Direction,
        c: f64,
        start_q: Vector3<f64>,
        start_tilt: f64,
    ) -> Option<(Vector3<f64>, f64)> {
        let (j, sign) = dir.driver();
        let (ub, ua) = dir.unit();
        let others: [usize; 2] = match j {
            1 => [0, 2],
            _ => [0, 1],
        };
        let to_q = |u: &Vector3<f64>| {
            let mut q = Vector3::zeros();
            q[j] = sign * c;
            q[others[0]] = u[0];
            q[others[1]] = u[1];
            q
        };
        let u0 = Vector3::new(start_q[others[0]], start_q[others[1]], start_tilt);
        let u = newton(
            |u| {
                let e = self.eval(&to_q(u), dir.tilt(u[2]));
                let mut jac = Matrix3::zeros();
                jac.set_column(0, &e.jq.column(others[0]));
                jac.set_column(1, &e.jq.column(others[1]));
                jac.set_column(2, &(e.dr_dbeta * ub + e.dr_dalpha * ua));
                (e.r, jac)
            },
            u0,
            self.tolerance(),
        )?;
        Some((to_q(&u), u[2]))
    }

    /// The static pose at `tilt`, found from the level pose by continuation in the tilt (so the
    /// pose is on the branch the truck follows as the platform is raised). An error when the
    /// truck cannot stand there: no equilibrium, a tire bottoming out, or an unstable pose.
    pub fn pose(&self, tilt: Tilt) -> Result<TiltPose, SimError> {
        let level = self.level()?;
        let mut q = Vector3::new(level.heave_m, level.pitch_rad, level.roll_rad);
        let n = 64;
        for k in 1..=n {
            let f = k as f64 / n as f64;
            let t = Tilt {
                about_x_rad: tilt.about_x_rad * f,
                about_y_rad: tilt.about_y_rad * f,
            };
            q = self
                .newton_at_tilt(t, q)
                .ok_or_else(|| SimError::NoEquilibrium {
                    reason: format!(
                        "no tilt-table pose at β = {:.3}°, α = {:.3}° (the truck tips before it)",
                        t.about_x_rad.to_degrees(),
                        t.about_y_rad.to_degrees()
                    ),
                })?;
        }
        let p = self.pose_at(&q, tilt);
        self.check_standing(&p, &q, tilt)?;
        Ok(p)
    }

    /// Standing: at least three loaded wheels, none bottomed out, the pose stable (the
    /// stiffness of the tires exceeds the pendulum's).
    fn check_standing(&self, p: &TiltPose, q: &Vector3<f64>, tilt: Tilt) -> Result<(), SimError> {
        let at = format!(
            "β = {:.3}°, α = {:.3}°",
            tilt.about_x_rad.to_degrees(),
            tilt.about_y_rad.to_degrees()
        );
        if let Some(i) = self.bottomed(p) {
            return Err(SimError::NoEquilibrium {
                reason: format!(
                    "wheel {}: deflection {:.1} cm reaches the radius {:.0} cm at {at} (the tire bottoms out)",
                    self.wheels[i].wheel.label(),
                    p.deflections_m[i] * 100.0,
                    self.wheels[i].radius_m * 100.0
                ),
            });
        }
        if p.loaded_wheels() < 3 {
            return Err(SimError::NoEquilibrium {
                reason: format!(
                    "only {} loaded wheels at {at}: the truck tips",
                    p.loaded_wheels()
                ),
            });
        }
        let k = -self.eval(q, tilt).jq;
        let k = 0.5 * (k + k.transpose());
        if k.cholesky().is_none() {
            return Err(SimError::NoEquilibrium {
                reason: format!(
                    "the pose at {at} is unstable: the tires' stiffness does not hold the CoG's \
                     pendulum (h = {:.3} m)",
                    self.cog_height_m
                ),
            });
        }
        Ok(())
    }

    /// The pose on the level platform: the tilt-table statics at zero tilt (they differ from
    /// the vibration model's level equilibrium, docs/model.md#vehicle, by the pendulum term of
    /// docs/model.md#stability).
    pub fn level(&self) -> Result<TiltPose, SimError> {
        // Linear start: the initial slopes with the pendulum term.
        let w = self.weight_n;
        let mut k0 = Matrix3::zeros();
        for wh in &self.wheels {
            let s = Vector3::new(1.0, wh.a_m, wh.b_m);
            k0 += s * s.transpose() * (wh.flat_factor * wh.law.c1_n_per_m);
        }
        k0[(1, 1)] -= w * self.cog_height_m;
        k0[(2, 2)] -= w * self.cog_height_m;
        let start = k0
            .lu()
            .solve(&Vector3::new(-w, 0.0, 0.0))
            .unwrap_or_else(Vector3::zeros);
        let tilt = Tilt::default();
        let q = self
            .newton_at_tilt(tilt, start)
            .ok_or_else(|| self.why_no_level(&start))?;
        let p = self.pose_at(&q, tilt);
        self.check_standing(&p, &q, tilt)?;
        Ok(p)
    }

    /// Diagnose a failed level solve. Without the pendulum term (a CoG on the platform) the
    /// problem is the vibration model's level statics (docs/model.md#vehicle): if that has a pose,
    /// the tires carry the weight and it is the CoG height that throws the truck over; if not, the
    /// laws cannot carry the weight before a tire bottoms out.
    fn why_no_level(&self, start: &Vector3<f64>) -> SimError {
        // A CoG outside the wheelbase (a heavy load far ahead of the front axle): the truck
        // tips over an axle whatever its tires, so the laws are not the reason.
        let (front_a, rear_a) = (self.wheels[0].a_m, self.wheels[2].a_m);
        if front_a <= 0.0 || rear_a >= 0.0 {
            let (d, where_) = if front_a <= 0.0 {
                (
                    -front_a,
                    "ahead of the front axle: the truck tips forward over it",
                )
            } else {
                (
                    rear_a,
                    "behind the rear axle: the truck tips backward over it",
                )
            };
            return SimError::NoEquilibrium {
                reason: format!(
                    "the CoG (with the payload) lies {d:.3} m {where_}, whatever its tires"
                ),
            };
        }
        let low = Support {
            cog_height_m: 0.0,
            ..self.clone()
        };
        let tilt = Tilt::default();
        let grounded = low
            .newton_at_tilt(tilt, *start)
            .map(|q| low.pose_at(&q, tilt))
            .filter(|p| p.loaded_wheels() == 4 && low.bottomed(p).is_none());
        if let Some(p) = grounded {
            let d = p
                .deflections_m
                .map(|d| format!("{:.1}", d * 100.0))
                .join(" / ");
            return SimError::NoEquilibrium {
                reason: format!(
                    "the truck falls over on the level platform: its tires carry the weight {:.0} N \
                     (deflections FL/FR/RL/RR {d} cm without the lean) but are too soft to hold \
                     the CoG {:.3} m high once it leans on them",
                    self.weight_n, self.cog_height_m
                ),
            };
        }
        // Each axle's share of the weight is statically determinate (the CoG is between the
        // axles here): half of it per wheel is what each law must carry.
        let share = |a: f64| self.weight_n * a.abs() / (front_a - rear_a) / 2.0;
        let mut parts = vec![];
        for (i, need) in [(0usize, share(rear_a)), (2, share(front_a))] {
            let wh = &self.wheels[i];
            let (fmax, zmax) = crate::tire::law_capacity(&wh.law, wh.flat_factor, wh.radius_m);
            let axle = if wh.wheel.is_front() { "front" } else { "rear" };
            parts.push(format!(
                "{axle} tire carries at most {fmax:.0} N (at {:.1} cm) before it bottoms out at {:.0} cm, \
                 its wheels need about {need:.0} N each",
                zmax * 100.0,
                wh.radius_m * 100.0,
            ));
        }
        SimError::NoEquilibrium {
            reason: format!(
                "no level tilt-table pose carries the weight {:.0} N: {}",
                self.weight_n,
                parts.join("; ")
            ),
        }
    }
}

/// Where the envelope of one direction ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TipCause {
    /// A second wheel lifted: two wheels left, the body turns about their line.
    SecondWheelLifts,
    /// The tilt reached a maximum and turns back: the tires' stiffness no longer holds the
    /// pendulum (a fold of the equilibrium branch).
    Fold,
    /// A loaded tire reached its radius.
    BottomsOut,
    /// Newton found no pose beyond this point.
    NoSolution,
}

/// The lift and tip angles of one tilt direction (docs/model.md#stability).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Envelope {
    /// The tilt direction's label ([`Direction::label`]).
    pub direction: &'static str,
    /// The largest tilt with every wheel load > 0 (rad).
    pub lift_rad: f64,
    /// The wheel that lifts first (`None`: none lifts before the tip).
    pub lift_wheel: Option<&'static str>,
    /// The largest tilt with an equilibrium on at least three loaded wheels (rad).
    pub tip_rad: f64,
    /// Which event along the equilibrium branch ended it (the tip).
    pub tip_cause: TipCause,
    /// The last standing pose, at the tip.
    pub tip_pose: TiltPose,
}

/// Relative resolution of the events along the branch (fraction of the pose scale).
const EVENT_RESOLUTION: f64 = 1e-9;
/// The march gives up past this tilt: no truck stands on a vertical platform.
const MAX_TILT_RAD: f64 = 85.0 * std::f64::consts::PI / 180.0;

impl Support {
    /// The lift and tip angles of one direction, traced from the level pose along the
    /// equilibrium branch with the body's rotation about the tilt axis as the parameter.
    pub fn envelope(&self, dir: Direction) -> Result<Envelope, SimError> {
        let level = self.level()?;
        let (j, sign) = dir.driver();
        let mut q = Vector3::new(level.heave_m, level.pitch_rad, level.roll_rad);
        let mut tilt = 0.0;
        let mut pose = level;
        let mut c = sign * q[j];
        // Pose scale: the mean level deflection over the lever of the rotation.
        let mean_d = level.deflections_m.iter().map(|d| d.max(0.0)).sum::<f64>() / 4.0;
        let lever = if j == 2 {
            0.5 * self.track_m
        } else {
            self.wheelbase_m
        };
        let scale = mean_d.max(1e-4) / lever;
        let (h_max, h_min) = (scale / 20.0, scale * EVENT_RESOLUTION);
        let mut h = h_max / 4.0;
        let loaded_level = level.loaded_wheels();
        let mut lift: Option<(f64, &'static str)> = (loaded_level < 4).then_some((0.0, "level"));
        let mut best = 0.0f64;
        let mut best_pose = level;
        #[derive(PartialEq)]
        enum Step {
            Fine,
            LoadChange,
            TurnsBack,
            Bottoms,
            Fails,
        }
        let mut steps = 0usize;
        let cause = loop {
            steps += 1;
            if steps > 200_000 {
                return Err(SimError::NoEquilibrium {
                    reason: format!("{} tilt: the envelope march did not end", dir.label()),
                });
            }
            let c_try = c + h;
            let attempt = self.newton_at_driver(dir, c_try, q, tilt);
            let (kind, next) = match attempt {
                None => (Step::Fails, None),
                Some((qn, tn)) => {
                    let p = self.pose_at(&qn, dir.tilt(tn));
                    let kind = if self.bottomed(&p).is_some() {
                        Step::Bottoms
                    } else if p.loaded_wheels() != pose.loaded_wheels() {
                        Step::LoadChange
                    } else if tn < tilt {
                        Step::TurnsBack
                    } else {
                        Step::Fine
                    };
                    (kind, Some((qn, tn, p)))
                }
            };
            if kind == Step::Fine {
                let (qn, tn, p) = next.expect("a fine step has a pose");
                (c, q, tilt, pose) = (c_try, qn, tn, p);
                if tilt > best {
                    best = tilt;
                    best_pose = pose;
                }
                if tilt > MAX_TILT_RAD {
                    return Err(SimError::NoEquilibrium {
                        reason: format!(
                            "{} tilt: the truck still stands at {:.0}°",
                            dir.label(),
                            tilt.to_degrees()
                        ),
                    });
                }
                h = (2.0 * h).min(h_max);
                continue;
            }
            if h > h_min {
                h *= 0.5;
                continue;
            }
            // The event is located to within h_min.
            match kind {
                Step::Fails => break TipCause::NoSolution,
                Step::Bottoms => break TipCause::BottomsOut,
                Step::TurnsBack => break TipCause::Fold,
                Step::LoadChange => {
                    let (qn, tn, p) = next.expect("a load change has a pose");
                    if p.loaded_wheels() < pose.loaded_wheels() && lift.is_none() {
                        let i = (0..4)
                            .find(|&i| pose.wheel_loads_n[i] > 0.0 && p.wheel_loads_n[i] <= 0.0)
                            .expect("a wheel lifted");
                        lift = Some((best, self.wheels[i].wheel.label()));
                    }
                    if p.loaded_wheels() < 3 {
                        break TipCause::SecondWheelLifts;
                    }
                    (c, q, tilt, pose) = (c_try, qn, tn, p);
                    if tilt > best {
                        best = tilt;
                        best_pose = pose;
                    }
                    h = h_max / 4.0;
                }
                Step::Fine => unreachable!("handled above"),
            }
        };
        let (lift_rad, lift_wheel) = match lift {
            Some((a, w)) => (a, Some(w)),
            None => (best, None),
        };
        Ok(Envelope {
            direction: dir.label(),
            lift_rad,
            lift_wheel,
            tip_rad: best,
            tip_cause: cause,
            tip_pose: best_pose,
        })
    }
}

/// Newton's method with backtracking on |r|; `None` when it does not reach `tol`.
fn newton(
    f: impl Fn(&Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>),
    x0: Vector3<f64>,
    tol: f64,
) -> Option<Vector3<f64>> {
    let mut x = x0;
    let (mut r, mut j) = f(&x);
    if !r.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut iterations = 0;
    while r.norm() > tol {
        iterations += 1;
        if iterations > 60 {
            return None;
        }
        let dx = j.lu().solve(&(-r))?;
        let r0 = r.norm();
        let mut lambda = 1.0;
        loop {
            let xn = x + dx * lambda;
            let (rn, jn) = f(&xn);
            if rn.iter().all(|v| v.is_finite()) && rn.norm() < (1.0 - 1e-4 * lambda) * r0 {
                x = xn;
                r = rn;
                j = jn;
                break;
            }
            lambda *= 0.5;
            if lambda < 1e-8 {
                return None;
            }
        }
    }
    Some(x)
}
