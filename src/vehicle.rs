//! The truck: a rigid chassis with three DOF (heave Z, pitch θ, roll φ) on four wheels attached
//! by spherical joints, no suspension [R §I, §IV-1] (docs/model.md#vehicle).
//!
//! Axes: x forward, y left, z up. Pitch is positive nose up, roll positive left side up. The
//! vertical position of wheel i is `w_i = Z + a_i θ + b_i φ`, (a_i, b_i) its position forward /
//! left of the centre of gravity.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, Error, InputError};

/// Wheel stations in a fixed order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    /// FL: front left.
    FrontLeft = 0,
    /// FR: front right.
    FrontRight = 1,
    /// RL: rear left.
    RearLeft = 2,
    /// RR: rear right.
    RearRight = 3,
}

impl Wheel {
    /// The four wheels in state and output order: FL, FR, RL, RR.
    pub const ALL: [Wheel; 4] = [
        Wheel::FrontLeft,
        Wheel::FrontRight,
        Wheel::RearLeft,
        Wheel::RearRight,
    ];
    /// The two-letter label of outputs and messages (`FL`...).
    pub const fn label(self) -> &'static str {
        match self {
            Wheel::FrontLeft => "FL",
            Wheel::FrontRight => "FR",
            Wheel::RearLeft => "RL",
            Wheel::RearRight => "RR",
        }
    }
    /// Whether the wheel is on the front axle (it carries the front tire).
    pub const fn is_front(self) -> bool {
        matches!(self, Wheel::FrontLeft | Wheel::FrontRight)
    }
}

/// The KOMATSU FD20 data (docs/model.md#vehicle), or a user's truck.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Name in outputs (`fd20`, or a vehicle file's own).
    pub name: String,
    /// Total mass, wheels included (kg) [R §I-1].
    pub mass_kg: f64,
    /// Roll inertia about the CoG, Ixx (kg m²) [R §I-3-1].
    pub roll_inertia_kg_m2: f64,
    /// Pitch inertia about the CoG, Iyy (kg m²) [R §I-3-2].
    pub pitch_inertia_kg_m2: f64,
    /// Front-to-rear axle distance (m) [A6 entraxe].
    pub wheelbase_m: f64,
    /// Distance of the CoG behind the front axle (m) [A6 x_cdg].
    pub cog_behind_front_axle_m: f64,
    /// Lateral CoG offset, positive to the left of the centre line (m) [R §I-2-4].
    pub cog_left_of_centre_m: f64,
    /// Full front track between tire centres (m) [A6 empatt_av]; a full track, not a half-track
    /// (docs/model.md#vehicle).
    pub front_track_m: f64,
    /// Full rear track between tire centres (m) [A6 empatt_ar]; a full track
    /// (docs/model.md#vehicle).
    pub rear_track_m: f64,
    /// Seat-base accelerometer position forward of the CoG (m); -0.13 = 13 cm behind [R §III-1].
    pub seat_forward_of_cog_m: f64,
    /// Seat-base accelerometer position left of the CoG (m) [R §III-1].
    pub seat_left_of_cog_m: f64,
    /// Gravity (m/s²). 9.81: the report's free-fall value, and it makes the reference wheel
    /// loads (docs/model.md#reference-figures) sum to m g.
    pub gravity_m_per_s2: f64,
    /// Height of the truck's own CoG above the ground (m) [R §I-2-3]: 0.64 for the FD20. Only
    /// the tilt-table statics use it (docs/model.md#stability); a vehicle file without it has no
    /// stability figures (the vibration model has vertical forces only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cog_height_m: Option<f64>,
    /// A payload on the forks (docs/model.md#payload), fixed to the chassis; `None`: unladen.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<Payload>,
}

/// A payload (docs/model.md#payload): a rigid uniform cube fixed to the chassis (the mast is rigid
/// in the base model). The seat and the accelerometer stay on the chassis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// Mass (kg); the FD20's rated capacity is 2000 kg.
    pub mass_kg: f64,
    /// Its CoG ahead of the front axle (m): 0.95 = fork face 0.45 m ahead of the axle + the
    /// standard 0.5 m load centre (docs/model.md#payload).
    #[serde(default = "Payload::default_ahead_m")]
    pub ahead_of_front_axle_m: f64,
    /// Its CoG left of the centre line (m): 0, on the centre line (docs/model.md#payload).
    #[serde(default)]
    pub left_of_centre_m: f64,
    /// Height of its CoG above the ground (m): 0.6 in travel, lift height + 0.5 raised
    /// (docs/model.md#payload).
    #[serde(default = "Payload::default_height_m")]
    pub height_m: f64,
    /// Side of the uniform cube (m): 1.0; it adds m s²/6 about each axis (docs/model.md#payload).
    #[serde(default = "Payload::default_side_m")]
    pub cube_side_m: f64,
}

impl Payload {
    /// The FD20's rated load (kg) (docs/model.md#payload).
    pub const RATED_KG: f64 = 2000.0;
    /// Payload CoG height in travel (m) (docs/model.md#payload).
    pub const TRAVEL_HEIGHT_M: f64 = 0.6;
    /// Load CoG above the fork lift height (m) (docs/model.md#payload): h_L = lift + 0.5.
    pub const ABOVE_LIFT_M: f64 = 0.5;

    fn default_ahead_m() -> f64 {
        0.95
    }
    fn default_height_m() -> f64 {
        Self::TRAVEL_HEIGHT_M
    }
    fn default_side_m() -> f64 {
        1.0
    }

    /// A load of `mass_kg` in the travel position (docs/model.md#payload).
    pub fn travel(mass_kg: f64) -> Self {
        Payload {
            mass_kg,
            ahead_of_front_axle_m: Self::default_ahead_m(),
            left_of_centre_m: 0.0,
            height_m: Self::TRAVEL_HEIGHT_M,
            cube_side_m: Self::default_side_m(),
        }
    }

    /// The same load raised to a fork lift height of `lift_m` (h_L = lift + 0.5 m,
    /// docs/model.md#payload).
    pub fn raised(self, lift_m: f64) -> Self {
        Payload {
            height_m: lift_m + Self::ABOVE_LIFT_M,
            ..self
        }
    }

    /// Moment of inertia of the cube about any axis through its centre (kg m²).
    pub fn cube_inertia_kg_m2(&self) -> f64 {
        self.mass_kg * self.cube_side_m * self.cube_side_m / 6.0
    }
}

impl Default for Vehicle {
    fn default() -> Self {
        Self::fd20()
    }
}

impl Vehicle {
    /// The KOMATSU FD20 of the report.
    pub fn fd20() -> Self {
        Vehicle {
            name: "KOMATSU FD20".into(),
            mass_kg: 3420.0,
            roll_inertia_kg_m2: 1450.0,
            pitch_inertia_kg_m2: 3100.0,
            wheelbase_m: 1.675,
            cog_behind_front_axle_m: 0.87,
            cog_left_of_centre_m: 0.0325,
            front_track_m: 0.965,
            rear_track_m: 0.94,
            seat_forward_of_cog_m: -0.13,
            seat_left_of_cog_m: 0.32,
            gravity_m_per_s2: 9.81,
            cog_height_m: Some(0.64),
            payload: None,
        }
    }

    /// The same vehicle carrying `payload` (replacing any payload it had).
    pub fn with_payload(mut self, payload: Option<Payload>) -> Self {
        self.payload = payload;
        self
    }

    /// The rigid body the equations of motion see (docs/model.md#payload): the truck and its
    /// payload combined (mass, CoG by moments, Iyy/Ixx by the parallel-axis theorem over the
    /// horizontal offsets, the cube adding m s²/6 about each axis), with the seat where it is on
    /// the chassis and so at a new offset from the combined CoG. Unladen, the vehicle itself.
    pub fn combined(&self) -> Vehicle {
        let Some(p) = self.payload.filter(|p| p.mass_kg > 0.0) else {
            let mut v = self.clone();
            v.payload = None;
            return v;
        };
        let (m, ml) = (self.mass_kg, p.mass_kg);
        let mt = m + ml;
        // Positions forward of the front axle (x) and left of the centre line (y).
        let (xt, yt) = (-self.cog_behind_front_axle_m, self.cog_left_of_centre_m);
        let (xl, yl) = (p.ahead_of_front_axle_m, p.left_of_centre_m);
        let x = (m * xt + ml * xl) / mt;
        let y = (m * yt + ml * yl) / mt;
        let iyy = self.pitch_inertia_kg_m2
            + m * (xt - x).powi(2)
            + ml * (xl - x).powi(2)
            + p.cube_inertia_kg_m2();
        let ixx = self.roll_inertia_kg_m2
            + m * (yt - y).powi(2)
            + ml * (yl - y).powi(2)
            + p.cube_inertia_kg_m2();
        // The seat stays on the chassis: its absolute position, then its offset from the new CoG.
        let seat_x = xt + self.seat_forward_of_cog_m;
        let seat_y = yt + self.seat_left_of_cog_m;
        Vehicle {
            name: format!("{} + {} kg payload", self.name, ml),
            mass_kg: mt,
            roll_inertia_kg_m2: ixx,
            pitch_inertia_kg_m2: iyy,
            cog_behind_front_axle_m: -x,
            cog_left_of_centre_m: y,
            seat_forward_of_cog_m: seat_x - x,
            seat_left_of_cog_m: seat_y - y,
            cog_height_m: self.cog_height_m.map(|h| (m * h + ml * p.height_m) / mt),
            payload: None,
            ..self.clone()
        }
    }

    /// (a_i, b_i): position of wheel i forward / left of the CoG (m).
    pub fn wheel_position_m(&self, wheel: Wheel) -> (f64, f64) {
        let a_front = self.cog_behind_front_axle_m;
        let a_rear = a_front - self.wheelbase_m;
        let y = self.cog_left_of_centre_m;
        match wheel {
            Wheel::FrontLeft => (a_front, 0.5 * self.front_track_m - y),
            Wheel::FrontRight => (a_front, -0.5 * self.front_track_m - y),
            Wheel::RearLeft => (a_rear, 0.5 * self.rear_track_m - y),
            Wheel::RearRight => (a_rear, -0.5 * self.rear_track_m - y),
        }
    }

    /// Weight m g (N).
    pub fn weight_n(&self) -> f64 {
        self.mass_kg * self.gravity_m_per_s2
    }

    /// Every value inside its range in [`crate::limits`], and the geometry consistent: the CoG
    /// between the axles and inside the tracks, radii of gyration √(I/m) of a real body.
    pub fn validate(&self) -> Result<(), InputError> {
        use crate::limits::*;
        let m = VEHICLE_MASS_KG.check_warn("mass_kg", self.mass_kg)?;
        for (field, i) in [
            ("roll_inertia_kg_m2", self.roll_inertia_kg_m2),
            ("pitch_inertia_kg_m2", self.pitch_inertia_kg_m2),
        ] {
            INERTIA_KG_M2.check(field, i)?;
            let r = (i / m).sqrt();
            if GYRATION_RADIUS_M.check(field, r).is_err() {
                return Err(InputError::new(
                    field,
                    fmt_num(i),
                    format!(
                        "radius of gyration √(I / mass_kg) = {r:.3} m: {}",
                        GYRATION_RADIUS_M.expected()
                    ),
                ));
            }
        }
        WHEELBASE_M.check("wheelbase_m", self.wheelbase_m)?;
        TRACK_M.check("front_track_m", self.front_track_m)?;
        TRACK_M.check("rear_track_m", self.rear_track_m)?;
        GRAVITY_M_PER_S2.check("gravity_m_per_s2", self.gravity_m_per_s2)?;
        require_finite("cog_behind_front_axle_m", self.cog_behind_front_axle_m)?;
        require_finite("cog_left_of_centre_m", self.cog_left_of_centre_m)?;
        SEAT_OFFSET_M.check("seat_forward_of_cog_m", self.seat_forward_of_cog_m)?;
        SEAT_OFFSET_M.check("seat_left_of_cog_m", self.seat_left_of_cog_m)?;
        if !(0.0 < self.cog_behind_front_axle_m && self.cog_behind_front_axle_m < self.wheelbase_m)
        {
            return Err(InputError::new(
                "cog_behind_front_axle_m",
                self.cog_behind_front_axle_m,
                format!(
                    "the CoG must lie between the axles (0 < x < wheelbase_m = {})",
                    self.wheelbase_m
                ),
            ));
        }
        if let Some(h) = self.cog_height_m {
            COG_HEIGHT_M.check("cog_height_m", h)?;
        }
        if let Some(p) = &self.payload {
            PAYLOAD_MASS_KG.check_warn("payload.mass_kg", p.mass_kg)?;
            PAYLOAD_AHEAD_M.check_warn("payload.ahead_of_front_axle_m", p.ahead_of_front_axle_m)?;
            PAYLOAD_LEFT_M.check("payload.left_of_centre_m", p.left_of_centre_m)?;
            PAYLOAD_HEIGHT_M.check("payload.height_m", p.height_m)?;
            PAYLOAD_CUBE_SIDE_M.check("payload.cube_side_m", p.cube_side_m)?;
        }
        let half = 0.5 * self.front_track_m.min(self.rear_track_m);
        if self.cog_left_of_centre_m.abs() >= half {
            return Err(InputError::new(
                "cog_left_of_centre_m",
                self.cog_left_of_centre_m,
                format!("the CoG must lie inside the narrower half-track ({half} m)"),
            ));
        }
        Ok(())
    }

    /// Parse and check a vehicle TOML text (every value inside its range, the CoG between the
    /// axles and inside the narrower half-track).
    pub fn from_toml(text: &str) -> Result<Vehicle, InputError> {
        let v: Vehicle = crate::toml_util::parse(text)?;
        v.validate()?;
        Ok(v)
    }

    /// `fd20` (built-in) or a vehicle TOML file (named `--vehicle` in errors).
    pub fn load(name_or_path: &str) -> Result<Vehicle, Error> {
        Self::load_as(name_or_path, "--vehicle")
    }

    /// `fd20` or a vehicle TOML file, `field` naming the flag or key in errors; a path that
    /// cannot be read says why (the OS's reason), a bare unknown name says what is expected.
    pub fn load_as(name_or_path: &str, field: &str) -> Result<Vehicle, Error> {
        if name_or_path == "fd20" {
            return Ok(Self::fd20());
        }
        let path = std::path::Path::new(name_or_path);
        let expected = "expected fd20 or the path of a vehicle TOML file";
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => {
                return Err(InputError::new(
                    field,
                    name_or_path,
                    "is a folder: expected a vehicle TOML file",
                )
                .into())
            }
            Ok(_) => {}
            Err(e) if crate::error::looks_like_path(name_or_path) => {
                return Err(InputError::new(
                    field,
                    name_or_path,
                    format!("{} ({expected})", crate::error::os_reason(&e)),
                )
                .into())
            }
            Err(_) => {
                return Err(InputError::new(
                    field,
                    name_or_path,
                    format!("unknown vehicle and no such file: {expected}"),
                )
                .into())
            }
        }
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml(&text).map_err(|e| e.in_source(path.display().to_string()).into())
    }

    /// The vehicle as a vehicle TOML file, readable by [`Vehicle::from_toml`].
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a vehicle always serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_positions_follow_the_conventions() {
        let v = Vehicle::fd20();
        let (a, b) = v.wheel_position_m(Wheel::FrontLeft);
        assert!((a - 0.87).abs() < 1e-12 && (b - 0.45).abs() < 1e-12);
        let (a, b) = v.wheel_position_m(Wheel::RearRight);
        assert!((a + 0.805).abs() < 1e-12 && (b + 0.5025).abs() < 1e-12);
    }

    #[test]
    fn rated_payload_gives_the_combined_body_of_conv_9() {
        // The reference figures of docs/model.md#payload: 5420 kg, CoG 0.19841 m behind the front
        // axle, 0.02051 m left, 0.6252 m high (1.6954 m raised to 3.0 m), Iyy 7613.6, Ixx 1784.7 kg
        // m², seat (-0.8016, +0.3320) from the combined CoG.
        let v = Vehicle::fd20().with_payload(Some(Payload::travel(Payload::RATED_KG)));
        let c = v.combined();
        let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol;
        assert!(close(c.mass_kg, 5420.0, 1e-9));
        assert!(close(c.cog_behind_front_axle_m, 0.19841, 5e-6));
        assert!(close(c.cog_left_of_centre_m, 0.02051, 5e-6));
        assert!(close(c.cog_height_m.unwrap(), 0.6252, 5e-5));
        assert!(close(c.pitch_inertia_kg_m2, 7613.6, 0.05));
        assert!(close(c.roll_inertia_kg_m2, 1784.7, 0.05));
        assert!(close(c.seat_forward_of_cog_m, -0.8016, 5e-5));
        assert!(close(c.seat_left_of_cog_m, 0.3320, 5e-5));
        let raised = Vehicle::fd20()
            .with_payload(Some(Payload::travel(Payload::RATED_KG).raised(3.0)))
            .combined();
        assert!(close(raised.cog_height_m.unwrap(), 1.6954, 5e-5));
        // Unladen, and a zero payload, are the truck itself.
        assert_eq!(Vehicle::fd20().combined(), Vehicle::fd20());
        let zero = Vehicle::fd20().with_payload(Some(Payload::travel(0.0)));
        assert_eq!(zero.combined(), Vehicle::fd20());
    }

    #[test]
    fn bad_vehicle_values_are_named() {
        let text = Vehicle::fd20()
            .to_toml()
            .replace("mass_kg = 3420.0", "mass_kg = -3420.0");
        let e = Vehicle::from_toml(&text).unwrap_err();
        assert_eq!(e.field, "mass_kg");
        assert!(e.to_string().contains("must be in [500, 50000] kg"), "{e}");
        let text = Vehicle::fd20().to_toml().replace("mass_kg = 3420.0\n", "");
        let e = Vehicle::from_toml(&text).unwrap_err();
        assert!(e.to_string().contains("mass_kg"), "{e}");
    }
}
