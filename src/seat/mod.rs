//! The seat and its occupant between the cab floor and the seat surface
//! (docs/model.md#seat).
//!
//! The truck model gives the vertical acceleration of the seat base, the floor of the cab
//! (`Response::seat_accel_ms2`, docs/model.md#vehicle). A driver feels the seat surface: the
//! acceleration at the seat/occupant interface, where ISO 10326-1 places the seat-pad
//! accelerometer. This module carries the floor signal through a seat and a seated human:
//!
//! * [`SeatModel::Rigid`]: the surface is the floor;
//! * [`SeatModel::Cushion`]: a foam cushion (spring and damper) under the occupant;
//! * [`SeatModel::Suspension`]: a suspension seat (spring and damper on a scissor mechanism that
//!   carries a suspended frame) with end-stops, and the cushion on top;
//! * the occupant ([`Occupant`]): the biodynamic model of Fairley & Griffin (1989), a moving mass
//!   on a spring and damper beside a support mass that moves with the seat surface, or a rigid
//!   mass.
//!
//! Every model is driven by the floor acceleration alone, in coordinates relative to the floor
//! (one-way coupling: the seat and the driver do not act back on the 3.5 t truck; why that is
//! acceptable is in docs/model.md#seat). A seat is a built-in ([`Seat::builtin`]) or a TOML file
//! ([`Seat::from_toml_str`], [`Seat::load`]), checked like a tire file; its parameters are design
//! variables ([`SeatParameter`]).
//!
//! ```
//! use tirelab::seat::Seat;
//!
//! let seat = Seat::builtin("suspension").unwrap();
//! // A 2 s floor record at 1 kHz: a 4 Hz sine of 1 m/s².
//! let dt = 1e-3;
//! let floor: Vec<f64> = (0..2000)
//!     .map(|i| (2.0 * std::f64::consts::PI * 4.0 * i as f64 * dt).sin())
//!     .collect();
//! let response = seat.surface_acceleration(&floor, dt).unwrap();
//! assert_eq!(response.surface_accel_ms2.len(), floor.len());
//! // At 4 Hz the suspension seat isolates: |T| is about 0.26 (docs/model.md#seat).
//! assert!(seat.transmissibility(4.0).norm() < 0.3);
//! ```

mod factor;
mod freq;
mod sim;

#[cfg(test)]
mod tests;

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

pub use factor::{seat_factor, SeatFactor};
pub use sim::{SeatResponse, SuspensionUse};

use crate::error::{Error, InputError};
use crate::limits::{
    Limit, OCCUPANT_MASS_KG, SEAT_DAMPING_N_S_PER_M, SEAT_FRAME_MASS_KG, SEAT_STIFFNESS_N_PER_M,
    SEAT_STOP_STIFFNESS_N_PER_M, SEAT_TRAVEL_M,
};

/// Names of the built-in seats ([`Seat::builtin`]).
pub const BUILTIN_SEATS: [&str; 3] = ["rigid", "cushion", "suspension"];

/// The built-in occupant's natural angular frequency (rad/s): Fairley & Griffin (1989), as
/// Griffin reports it in the *Biomedical Engineering and Design Handbook*, ch. 11
/// (docs/model.md#seat).
pub const FAIRLEY_GRIFFIN_OMEGA_RAD_S: f64 = 31.4;
/// The built-in occupant's damping ratio: Fairley & Griffin (1989), as above.
pub const FAIRLEY_GRIFFIN_DAMPING_RATIO: f64 = 0.475;
/// The static mass of the built-in occupant on the seat pan (kg), a chosen value
/// (docs/model.md#seat): [`OCCUPANT_SUPPORT_MASS_KG`] + [`OCCUPANT_MOVING_MASS_KG`].
pub const OCCUPANT_SEATED_MASS_KG: f64 = 60.0;
/// The built-in occupant's moving mass (kg): Giacomin's allometric regression
/// m1 = 0.6949 M^1.0485 at M = 60 kg, rounded (docs/model.md#seat).
pub const OCCUPANT_MOVING_MASS_KG: f64 = 50.85;
/// The built-in occupant's support mass (kg): the rest of the 60 kg.
pub const OCCUPANT_SUPPORT_MASS_KG: f64 = 9.15;

/// A seat with its occupant: a name, a description and the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Seat {
    /// The seat's name (`suspension`, or a seat file's `name`).
    pub name: String,
    /// One line saying what it is (empty when a file gives none).
    pub description: String,
    /// The mechanical model.
    pub model: SeatModel,
}

/// The seat models: a closed set (docs/model.md#seat).
#[derive(Debug, Clone, PartialEq)]
pub enum SeatModel {
    /// The seat surface is the floor: no seat dynamics (the occupant plays no part).
    Rigid,
    /// A foam cushion on the floor, the occupant on the cushion.
    Cushion {
        /// The cushion between the floor and the seat surface.
        cushion: Cushion,
        /// The occupant on the seat surface.
        occupant: Occupant,
    },
    /// A suspension seat: the suspended frame on the suspension (with end-stops), the cushion on
    /// the frame, the occupant on the cushion.
    Suspension {
        /// The suspension between the floor and the suspended frame.
        suspension: Suspension,
        /// The cushion between the frame and the seat surface.
        cushion: Cushion,
        /// The occupant on the seat surface.
        occupant: Occupant,
    },
}

/// The `kind` tag of a seat file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SeatKind {
    /// [`SeatModel::Rigid`].
    Rigid,
    /// [`SeatModel::Cushion`].
    Cushion,
    /// [`SeatModel::Suspension`].
    Suspension,
}

impl SeatKind {
    /// The tag as a file writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            SeatKind::Rigid => "rigid",
            SeatKind::Cushion => "cushion",
            SeatKind::Suspension => "suspension",
        }
    }
}

impl fmt::Display for SeatKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A foam cushion: a linear spring and a viscous damper between the seat pan (the floor, or
/// a suspension seat's frame) and the seat surface (docs/model.md#seat).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cushion {
    /// Stiffness of the foam (N/m).
    pub stiffness_n_per_m: f64,
    /// Viscous damping of the foam (N s/m).
    pub damping_n_s_per_m: f64,
}

/// A suspension seat's mechanism: the suspended frame on a linear spring and damper (the
/// scissor's spring and shock absorber reduced to the vertical), with an elastomer bump-stop at
/// each end of its travel (docs/model.md#seat).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Suspension {
    /// The suspended frame's mass (kg): seat pan, cushion shell, upper scissor.
    pub frame_mass_kg: f64,
    /// Stiffness of the suspension (N/m), at the seat surface's vertical.
    pub stiffness_n_per_m: f64,
    /// Damping of the suspension (N s/m).
    pub damping_n_s_per_m: f64,
    /// Free travel each way from the ride position (m): the weight adjustment sets the ride
    /// position at mid-stroke (docs/model.md#seat).
    pub travel_m: f64,
    /// Stiffness of a bump-stop (N/m), acting only past the travel.
    pub stop_stiffness_n_per_m: f64,
    /// Damping of a bump-stop (N s/m), acting only past the travel and only while it pushes.
    pub stop_damping_n_s_per_m: f64,
}

/// The seated human, as the seat surface carries it (docs/model.md#seat).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Occupant {
    /// A rigid mass on the seat surface (a test dummy of sand bags, ISO 10326-1's inert mass).
    Rigid {
        /// The mass on the seat surface (kg).
        mass_kg: f64,
    },
    /// The one-degree-of-freedom apparent-mass model with a support mass (Fairley & Griffin,
    /// 1989): `support_mass_kg` moves with the seat surface (thighs and pelvis on the cushion);
    /// `moving_mass_kg` (the upper body) hangs on a spring and damper from it.
    OneDof {
        /// The mass that moves with the seat surface (kg).
        support_mass_kg: f64,
        /// The mass on the body's spring and damper (kg).
        moving_mass_kg: f64,
        /// The body's stiffness (N/m).
        stiffness_n_per_m: f64,
        /// The body's damping (N s/m).
        damping_n_s_per_m: f64,
    },
}

impl Occupant {
    /// The built-in occupant: Fairley & Griffin's model (ω0 = 31.4 rad/s, ζ = 0.475) with 60 kg
    /// on the seat pan, 50.85 kg of it moving (docs/model.md#seat).
    pub fn fairley_griffin() -> Occupant {
        Occupant::one_dof(
            OCCUPANT_SUPPORT_MASS_KG,
            OCCUPANT_MOVING_MASS_KG,
            FAIRLEY_GRIFFIN_OMEGA_RAD_S,
            FAIRLEY_GRIFFIN_DAMPING_RATIO,
        )
    }

    /// A one-degree-of-freedom occupant from its natural angular frequency `omega_rad_s` and its
    /// damping ratio: k = m ω², c = 2 ζ √(k m) on the moving mass.
    pub fn one_dof(
        support_mass_kg: f64,
        moving_mass_kg: f64,
        omega_rad_s: f64,
        damping_ratio: f64,
    ) -> Occupant {
        let k = moving_mass_kg * omega_rad_s * omega_rad_s;
        Occupant::OneDof {
            support_mass_kg,
            moving_mass_kg,
            stiffness_n_per_m: k,
            damping_n_s_per_m: 2.0 * damping_ratio * (k * moving_mass_kg).sqrt(),
        }
    }

    /// The static mass on the seat surface (kg): what the apparent mass tends to at 0 Hz.
    pub fn static_mass_kg(&self) -> f64 {
        match *self {
            Occupant::Rigid { mass_kg } => mass_kg,
            Occupant::OneDof {
                support_mass_kg,
                moving_mass_kg,
                ..
            } => support_mass_kg + moving_mass_kg,
        }
    }

    /// Every value inside its range ([`crate::limits`]); a field is named as in a seat file
    /// (`mass_kg`, `stiffness_n_per_m`...).
    pub fn validate(&self) -> Result<(), InputError> {
        match *self {
            Occupant::Rigid { mass_kg } => {
                OCCUPANT_MASS_KG.check_warn("mass_kg", mass_kg)?;
            }
            Occupant::OneDof {
                support_mass_kg,
                moving_mass_kg,
                stiffness_n_per_m,
                damping_n_s_per_m,
            } => {
                OCCUPANT_MASS_KG.check_warn("support_mass_kg", support_mass_kg)?;
                OCCUPANT_MASS_KG.check_warn("moving_mass_kg", moving_mass_kg)?;
                SEAT_STIFFNESS_N_PER_M.check_warn("stiffness_n_per_m", stiffness_n_per_m)?;
                SEAT_DAMPING_N_S_PER_M.check_warn("damping_n_s_per_m", damping_n_s_per_m)?;
            }
        }
        Ok(())
    }
}

impl Cushion {
    /// Every value inside its range.
    pub fn validate(&self) -> Result<(), InputError> {
        SEAT_STIFFNESS_N_PER_M.check_warn("stiffness_n_per_m", self.stiffness_n_per_m)?;
        SEAT_DAMPING_N_S_PER_M.check_warn("damping_n_s_per_m", self.damping_n_s_per_m)?;
        Ok(())
    }
}

impl Suspension {
    /// Every value inside its range.
    pub fn validate(&self) -> Result<(), InputError> {
        SEAT_FRAME_MASS_KG.check_warn("frame_mass_kg", self.frame_mass_kg)?;
        SEAT_STIFFNESS_N_PER_M.check_warn("stiffness_n_per_m", self.stiffness_n_per_m)?;
        SEAT_DAMPING_N_S_PER_M.check_warn("damping_n_s_per_m", self.damping_n_s_per_m)?;
        SEAT_TRAVEL_M.check_warn("travel_m", self.travel_m)?;
        SEAT_STOP_STIFFNESS_N_PER_M
            .check_warn("stop_stiffness_n_per_m", self.stop_stiffness_n_per_m)?;
        SEAT_DAMPING_N_S_PER_M.check_warn("stop_damping_n_s_per_m", self.stop_damping_n_s_per_m)?;
        Ok(())
    }
}

/// The built-in cushion: 1e5 N/m and 600 N s/m, chosen so that the cushion seat with the
/// built-in occupant peaks near 4 Hz (docs/model.md#seat).
pub const BUILTIN_CUSHION: Cushion = Cushion {
    stiffness_n_per_m: 1.0e5,
    damping_n_s_per_m: 600.0,
};

/// The built-in suspension: a 1.8 Hz, ζ = 0.3 suspension under 72 kg (12 kg frame, 60 kg
/// occupant), ±40 mm of travel, 2e5 N/m and 2000 N s/m bump-stops; chosen values
/// (docs/model.md#seat).
pub const BUILTIN_SUSPENSION: Suspension = Suspension {
    frame_mass_kg: 12.0,
    stiffness_n_per_m: 9210.0,
    damping_n_s_per_m: 490.0,
    travel_m: 0.04,
    stop_stiffness_n_per_m: 2.0e5,
    stop_damping_n_s_per_m: 2000.0,
};

impl Seat {
    /// A built-in seat by name ([`BUILTIN_SEATS`]; the table of docs/model.md#seat).
    pub fn builtin(name: &str) -> Option<Seat> {
        let (model, description) = match name {
            "rigid" => (
                SeatModel::Rigid,
                "rigid seat: the seat surface moves with the cab floor",
            ),
            "cushion" => (
                SeatModel::Cushion {
                    cushion: BUILTIN_CUSHION,
                    occupant: Occupant::fairley_griffin(),
                },
                "foam cushion on the floor (1e5 N/m, 600 N s/m) under the Fairley & Griffin occupant",
            ),
            "suspension" => (
                SeatModel::Suspension {
                    suspension: BUILTIN_SUSPENSION,
                    cushion: BUILTIN_CUSHION,
                    occupant: Occupant::fairley_griffin(),
                },
                "suspension seat (1.8 Hz, ζ 0.3, ±40 mm, elastomer end-stops) with the built-in cushion \
                 and the Fairley & Griffin occupant",
            ),
            _ => return None,
        };
        Some(Seat {
            name: name.into(),
            description: description.into(),
            model,
        })
    }

    /// The seat file's `kind`.
    pub fn kind(&self) -> SeatKind {
        match self.model {
            SeatModel::Rigid => SeatKind::Rigid,
            SeatModel::Cushion { .. } => SeatKind::Cushion,
            SeatModel::Suspension { .. } => SeatKind::Suspension,
        }
    }

    /// The occupant, when the seat has one that matters (none on a rigid seat).
    pub fn occupant(&self) -> Option<&Occupant> {
        match &self.model {
            SeatModel::Rigid => None,
            SeatModel::Cushion { occupant, .. } | SeatModel::Suspension { occupant, .. } => {
                Some(occupant)
            }
        }
    }

    /// Every value inside its range; a bad one is named by its seat-file path
    /// (`suspension.travel_m`, `occupant.stiffness_n_per_m`).
    pub fn validate(&self) -> Result<(), InputError> {
        match &self.model {
            SeatModel::Rigid => Ok(()),
            SeatModel::Cushion { cushion, occupant } => {
                cushion.validate().map_err(|e| e.under("cushion"))?;
                occupant.validate().map_err(|e| e.under("occupant"))
            }
            SeatModel::Suspension {
                suspension,
                cushion,
                occupant,
            } => {
                suspension.validate().map_err(|e| e.under("suspension"))?;
                cushion.validate().map_err(|e| e.under("cushion"))?;
                occupant.validate().map_err(|e| e.under("occupant"))
            }
        }
    }

    /// Parse and check a seat TOML text; `source` (a file path, `built-in`) names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Seat, InputError> {
        crate::toml_util::parse::<SeatFile>(text)
            .and_then(SeatFile::resolve)
            .map_err(|e| e.in_source(source))
    }

    /// Read and check a seat file; an error names the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Seat, Error> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Ok(Self::from_toml_str(&text, &path.display().to_string())?)
    }

    /// A built-in name or the path of a seat file, `field` naming the flag or key in errors.
    pub fn load_as(name_or_path: &str, field: &str) -> Result<Seat, Error> {
        if let Some(seat) = Self::builtin(name_or_path) {
            return Ok(seat);
        }
        let path = Path::new(name_or_path);
        if path.is_file() {
            return Self::load(path);
        }
        Err(InputError::new(
            field,
            name_or_path,
            format!(
                "unknown seat and no such file: expected one of {} or the path of a seat TOML file",
                BUILTIN_SEATS.join(", ")
            ),
        )
        .into())
    }

    /// The seat as a seat TOML file, readable by [`Seat::from_toml_str`].
    pub fn to_toml(&self) -> String {
        toml::to_string(&SeatFile::from_seat(self)).expect("a seat always serialises")
    }

    /// The value of a design variable, if this kind of seat has it.
    pub fn get(&self, parameter: SeatParameter) -> Option<f64> {
        let (suspension, cushion) = match &self.model {
            SeatModel::Rigid => (None, None),
            SeatModel::Cushion { cushion, .. } => (None, Some(cushion)),
            SeatModel::Suspension {
                suspension,
                cushion,
                ..
            } => (Some(suspension), Some(cushion)),
        };
        match parameter {
            SeatParameter::SuspensionStiffness => suspension.map(|s| s.stiffness_n_per_m),
            SeatParameter::SuspensionDamping => suspension.map(|s| s.damping_n_s_per_m),
            SeatParameter::SuspensionTravel => suspension.map(|s| s.travel_m),
            SeatParameter::CushionStiffness => cushion.map(|c| c.stiffness_n_per_m),
            SeatParameter::CushionDamping => cushion.map(|c| c.damping_n_s_per_m),
        }
    }

    /// The same seat with one design variable changed: an error, named by the variable's key
    /// ([`SeatParameter::name`]), when this kind of seat has no such parameter or the value is
    /// out of its range.
    pub fn with(&self, parameter: SeatParameter, value: f64) -> Result<Seat, InputError> {
        let mut seat = self.clone();
        let slot: Option<&mut f64> = match &mut seat.model {
            SeatModel::Rigid => None,
            SeatModel::Cushion { cushion, .. } => match parameter {
                SeatParameter::CushionStiffness => Some(&mut cushion.stiffness_n_per_m),
                SeatParameter::CushionDamping => Some(&mut cushion.damping_n_s_per_m),
                _ => None,
            },
            SeatModel::Suspension {
                suspension,
                cushion,
                ..
            } => Some(match parameter {
                SeatParameter::SuspensionStiffness => &mut suspension.stiffness_n_per_m,
                SeatParameter::SuspensionDamping => &mut suspension.damping_n_s_per_m,
                SeatParameter::SuspensionTravel => &mut suspension.travel_m,
                SeatParameter::CushionStiffness => &mut cushion.stiffness_n_per_m,
                SeatParameter::CushionDamping => &mut cushion.damping_n_s_per_m,
            }),
        };
        let Some(slot) = slot else {
            let has: Vec<&str> = SeatParameter::ALL
                .iter()
                .filter(|p| self.get(**p).is_some())
                .map(|p| p.name())
                .collect();
            let has = if has.is_empty() {
                "it has no design variable".to_string()
            } else {
                format!("its design variables are {}", has.join(", "))
            };
            return Err(InputError::new(
                parameter.name(),
                value,
                format!("a {} seat has no such parameter: {has}", self.kind()),
            ));
        };
        parameter.limit().check(parameter.name(), value)?;
        *slot = value;
        Ok(seat)
    }
}

/// A seat parameter that an optimisation may vary: a closed set, each with its key and range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum SeatParameter {
    /// `seat.suspension_stiffness_n_per_m`: the suspension's spring (N/m).
    SuspensionStiffness,
    /// `seat.suspension_damping_n_s_per_m`: the suspension's damper (N s/m).
    SuspensionDamping,
    /// `seat.suspension_travel_m`: the free travel each way (m).
    SuspensionTravel,
    /// `seat.cushion_stiffness_n_per_m`: the cushion's spring (N/m).
    CushionStiffness,
    /// `seat.cushion_damping_n_s_per_m`: the cushion's damper (N s/m).
    CushionDamping,
}

impl SeatParameter {
    /// Every parameter, in a fixed order.
    pub const ALL: [SeatParameter; 5] = [
        SeatParameter::SuspensionStiffness,
        SeatParameter::SuspensionDamping,
        SeatParameter::SuspensionTravel,
        SeatParameter::CushionStiffness,
        SeatParameter::CushionDamping,
    ];

    /// The key a study file gives it (`seat.suspension_stiffness_n_per_m`).
    pub fn name(self) -> &'static str {
        match self {
            SeatParameter::SuspensionStiffness => "seat.suspension_stiffness_n_per_m",
            SeatParameter::SuspensionDamping => "seat.suspension_damping_n_s_per_m",
            SeatParameter::SuspensionTravel => "seat.suspension_travel_m",
            SeatParameter::CushionStiffness => "seat.cushion_stiffness_n_per_m",
            SeatParameter::CushionDamping => "seat.cushion_damping_n_s_per_m",
        }
    }

    /// Its key inside a `seat` table (`suspension_stiffness_n_per_m`): the name without `seat.`.
    pub fn key(self) -> &'static str {
        &self.name()["seat.".len()..]
    }

    /// Its name among an optimisation's variables (`seat suspension stiffness`).
    pub fn label(self) -> &'static str {
        match self {
            SeatParameter::SuspensionStiffness => "seat suspension stiffness",
            SeatParameter::SuspensionDamping => "seat suspension damping",
            SeatParameter::SuspensionTravel => "seat suspension travel",
            SeatParameter::CushionStiffness => "seat cushion stiffness",
            SeatParameter::CushionDamping => "seat cushion damping",
        }
    }

    /// The unit of its values.
    pub fn unit(self) -> &'static str {
        match self {
            SeatParameter::SuspensionStiffness | SeatParameter::CushionStiffness => "N/m",
            SeatParameter::SuspensionDamping | SeatParameter::CushionDamping => "N s/m",
            SeatParameter::SuspensionTravel => "m",
        }
    }

    /// Where a seat file holds it (`suspension.stiffness_n_per_m`).
    pub fn field(self) -> &'static str {
        match self {
            SeatParameter::SuspensionStiffness => "suspension.stiffness_n_per_m",
            SeatParameter::SuspensionDamping => "suspension.damping_n_s_per_m",
            SeatParameter::SuspensionTravel => "suspension.travel_m",
            SeatParameter::CushionStiffness => "cushion.stiffness_n_per_m",
            SeatParameter::CushionDamping => "cushion.damping_n_s_per_m",
        }
    }

    /// The parameter of a key ([`SeatParameter::name`]), if it is one.
    pub fn from_name(name: &str) -> Option<SeatParameter> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The range a value must be in.
    pub fn limit(self) -> Limit {
        match self {
            SeatParameter::SuspensionStiffness | SeatParameter::CushionStiffness => {
                SEAT_STIFFNESS_N_PER_M
            }
            SeatParameter::SuspensionDamping | SeatParameter::CushionDamping => {
                SEAT_DAMPING_N_S_PER_M
            }
            SeatParameter::SuspensionTravel => SEAT_TRAVEL_M,
        }
    }
}

impl fmt::Display for SeatParameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The serde form of a seat file: `kind` says which tables it must have.
///
/// ```toml
/// name = "suspension"
/// kind = "suspension"
///
/// [suspension]
/// frame_mass_kg = 12.0
/// stiffness_n_per_m = 9210.0
/// damping_n_s_per_m = 490.0
/// travel_m = 0.04
/// stop_stiffness_n_per_m = 200000.0
/// stop_damping_n_s_per_m = 2000.0
///
/// [cushion]
/// stiffness_n_per_m = 100000.0
/// damping_n_s_per_m = 600.0
///
/// [occupant]
/// kind = "one-dof"
/// support_mass_kg = 9.15
/// moving_mass_kg = 50.85
/// stiffness_n_per_m = 50136.066
/// damping_n_s_per_m = 1516.8555
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeatFile {
    /// The seat's name.
    pub name: String,
    /// One line saying what it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Which model: `rigid`, `cushion` or `suspension`.
    pub kind: SeatKind,
    /// The suspension (`kind = "suspension"` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub suspension: Option<Suspension>,
    /// The cushion (`cushion` and `suspension`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cushion: Option<Cushion>,
    /// The occupant (`cushion` and `suspension`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupant: Option<Occupant>,
}

impl SeatFile {
    /// The file form of a seat.
    pub fn from_seat(seat: &Seat) -> SeatFile {
        let (suspension, cushion, occupant) = match &seat.model {
            SeatModel::Rigid => (None, None, None),
            SeatModel::Cushion { cushion, occupant } => (None, Some(*cushion), Some(*occupant)),
            SeatModel::Suspension {
                suspension,
                cushion,
                occupant,
            } => (Some(*suspension), Some(*cushion), Some(*occupant)),
        };
        SeatFile {
            name: seat.name.clone(),
            description: (!seat.description.is_empty()).then(|| seat.description.clone()),
            kind: seat.kind(),
            suspension,
            cushion,
            occupant,
        }
    }

    /// The seat, with every table its kind needs and none it has no use for, and every value
    /// in range.
    pub fn resolve(self) -> Result<Seat, InputError> {
        let kind = self.kind;
        let need = |table: &str| {
            InputError::new(
                table,
                "",
                format!("a `kind = \"{kind}\"` seat needs a [{table}] table"),
            )
        };
        let unused = |table: &str| {
            InputError::new(
                table,
                "",
                format!("a `kind = \"{kind}\"` seat has no {table}: remove the [{table}] table"),
            )
        };
        let model = match kind {
            SeatKind::Rigid => {
                for (present, table) in [
                    (self.suspension.is_some(), "suspension"),
                    (self.cushion.is_some(), "cushion"),
                    (self.occupant.is_some(), "occupant"),
                ] {
                    if present {
                        return Err(unused(table));
                    }
                }
                SeatModel::Rigid
            }
            SeatKind::Cushion => {
                if self.suspension.is_some() {
                    return Err(unused("suspension"));
                }
                SeatModel::Cushion {
                    cushion: self.cushion.ok_or_else(|| need("cushion"))?,
                    occupant: self.occupant.ok_or_else(|| need("occupant"))?,
                }
            }
            SeatKind::Suspension => SeatModel::Suspension {
                suspension: self.suspension.ok_or_else(|| need("suspension"))?,
                cushion: self.cushion.ok_or_else(|| need("cushion"))?,
                occupant: self.occupant.ok_or_else(|| need("occupant"))?,
            },
        };
        let seat = Seat {
            name: self.name,
            description: self.description.unwrap_or_default(),
            model,
        };
        seat.validate()?;
        Ok(seat)
    }
}
