//! The truck: a rigid chassis with three DOF (heave Z, pitch θ, roll φ) on four wheels attached
//! by spherical joints, no suspension [R §I, §IV-1], [conv §1].
//!
//! Axes: x forward, y left, z up. Pitch is positive nose up, roll positive left side up. The
//! vertical position of wheel i is `w_i = Z + a_i θ + b_i φ`, (a_i, b_i) its position forward /
//! left of the centre of gravity.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, require_positive, Error, InputError};

/// Wheel stations in a fixed order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wheel {
    FrontLeft = 0,
    FrontRight = 1,
    RearLeft = 2,
    RearRight = 3,
}

impl Wheel {
    pub const ALL: [Wheel; 4] = [
        Wheel::FrontLeft,
        Wheel::FrontRight,
        Wheel::RearLeft,
        Wheel::RearRight,
    ];
    pub const fn label(self) -> &'static str {
        match self {
            Wheel::FrontLeft => "FL",
            Wheel::FrontRight => "FR",
            Wheel::RearLeft => "RL",
            Wheel::RearRight => "RR",
        }
    }
    pub const fn is_front(self) -> bool {
        matches!(self, Wheel::FrontLeft | Wheel::FrontRight)
    }
}

/// The KOMATSU FD20 data [conv §1] (or a user's truck).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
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
    /// Full front track between tire centres (m) [A6 empatt_av, conv].
    pub front_track_m: f64,
    /// Full rear track between tire centres (m) [A6 empatt_ar, conv].
    pub rear_track_m: f64,
    /// Seat-base accelerometer position forward of the CoG (m); -0.13 = 13 cm behind [R §III-1].
    pub seat_forward_of_cog_m: f64,
    /// Seat-base accelerometer position left of the CoG (m) [R §III-1].
    pub seat_left_of_cog_m: f64,
    /// Gravity (m/s²). 9.81: the report's free-fall value, and it makes the conventions' wheel
    /// loads sum to m g.
    pub gravity_m_per_s2: f64,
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

    pub fn weight_n(&self) -> f64 {
        self.mass_kg * self.gravity_m_per_s2
    }

    pub fn validate(&self) -> Result<(), InputError> {
        require_positive("mass_kg", self.mass_kg)?;
        require_positive("roll_inertia_kg_m2", self.roll_inertia_kg_m2)?;
        require_positive("pitch_inertia_kg_m2", self.pitch_inertia_kg_m2)?;
        require_positive("wheelbase_m", self.wheelbase_m)?;
        require_positive("front_track_m", self.front_track_m)?;
        require_positive("rear_track_m", self.rear_track_m)?;
        require_positive("gravity_m_per_s2", self.gravity_m_per_s2)?;
        require_finite("cog_behind_front_axle_m", self.cog_behind_front_axle_m)?;
        require_finite("cog_left_of_centre_m", self.cog_left_of_centre_m)?;
        require_finite("seat_forward_of_cog_m", self.seat_forward_of_cog_m)?;
        require_finite("seat_left_of_cog_m", self.seat_left_of_cog_m)?;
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

    pub fn from_toml(text: &str) -> Result<Vehicle, InputError> {
        let v: Vehicle = crate::toml_util::parse(text)?;
        v.validate()?;
        Ok(v)
    }

    /// `fd20` (built-in) or a vehicle TOML file.
    pub fn load(name_or_path: &str) -> Result<Vehicle, Error> {
        if name_or_path == "fd20" {
            return Ok(Self::fd20());
        }
        let path = std::path::Path::new(name_or_path);
        if !path.exists() {
            return Err(InputError::new(
                "--vehicle",
                name_or_path,
                "unknown vehicle: expected fd20 or the path of a vehicle TOML file",
            )
            .into());
        }
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml(&text).map_err(|e| e.in_source(path.display().to_string()).into())
    }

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
    fn bad_vehicle_values_are_named() {
        let text = Vehicle::fd20()
            .to_toml()
            .replace("mass_kg = 3420.0", "mass_kg = -3420.0");
        let e = Vehicle::from_toml(&text).unwrap_err();
        assert_eq!(e.field, "mass_kg");
        assert!(e.to_string().contains("must be > 0"));
        let text = Vehicle::fd20().to_toml().replace("mass_kg = 3420.0\n", "");
        let e = Vehicle::from_toml(&text).unwrap_err();
        assert!(e.to_string().contains("mass_kg"), "{e}");
    }
}
