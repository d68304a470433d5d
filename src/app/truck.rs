//! The truck a request names: a tire set and a vehicle (built-in names or files) or a model
//! file, with optional damping and payload overrides, validated into a [`Truck`] that has a
//! static pose.

use std::path::PathBuf;

use crate::effects::Effects;
use crate::error::{Error, InputError};
use crate::tire::TireSet;
use crate::truck::Truck;
use crate::vehicle::Vehicle;

use super::Front;

/// How a request names its truck (`--tire`, `--vehicle`, `--model`, `--damping*`,
/// `--payload-kg`, `--lift-m` on the command line; the same keywords in Python).
#[derive(Debug, Clone, PartialEq)]
pub struct TruckRequest {
    /// A built-in tire set (`pneumatic`, `solid`, `mixed`) or a tire-set TOML file; `None`:
    /// `pneumatic`.
    pub tire: Option<String>,
    /// `fd20` (built-in) or a vehicle TOML file; `None`: `fd20`.
    pub vehicle: Option<String>,
    /// A model file (a truck with model extensions, as `tirelab discrepancy` writes it); it
    /// replaces `tire` and `vehicle`, so it is refused beside either ([`model_alone`]).
    pub model: Option<PathBuf>,
    /// Viscous damping of all four tires (N s/m), replacing the tire set's own.
    pub damping: Option<f64>,
    /// Viscous damping of the front tires (N s/m); refused beside `damping`.
    pub damping_front: Option<f64>,
    /// Viscous damping of the rear tires (N s/m); refused beside `damping`.
    pub damping_rear: Option<f64>,
    /// Payload on the forks (kg), carried in travel (docs/model.md#payload): with the vehicle
    /// file's `[payload]` geometry if it has one, else the rated-load cube; 0 unladen; `None`
    /// keeps the vehicle file's own payload.
    pub payload_kg: Option<f64>,
    /// A fork lift height: refused, since vibration runs carry the load in travel.
    pub lift_m: Option<f64>,
}

impl TruckRequest {
    /// The FD20 on the tire set `tire`, nothing overridden.
    pub fn new(tire: impl Into<String>) -> Self {
        TruckRequest {
            tire: Some(tire.into()),
            vehicle: None,
            model: None,
            damping: None,
            damping_front: None,
            damping_rear: None,
            payload_kg: None,
            lift_m: None,
        }
    }

    /// The same request on another tire set.
    pub fn with_tire(&self, tire: &str) -> Self {
        TruckRequest {
            tire: Some(tire.into()),
            ..self.clone()
        }
    }

    /// The tire set the request names (`pneumatic` when it names none).
    pub fn tire_name(&self) -> &str {
        self.tire.as_deref().unwrap_or("pneumatic")
    }

    /// The vehicle the request names (`fd20` when it names none).
    pub fn vehicle_name(&self) -> &str {
        self.vehicle.as_deref().unwrap_or("fd20")
    }

    /// The truck, validated: dampings in range, payload in range, a static pose (or bad input
    /// naming the tire source and the axle's law, or the vehicle's field).
    pub fn build(&self, front: Front) -> Result<Truck, Error> {
        model_alone(front, self.model.as_deref(), &self.tire, &self.vehicle)?;
        let (mut vehicle, mut set, effects) = match &self.model {
            Some(p) => {
                let m = crate::model_file::load(p)?;
                (m.vehicle, m.tires, m.effects)
            }
            None => (
                Vehicle::load(self.vehicle_name())?,
                TireSet::load(self.tire_name())?,
                Effects::default(),
            ),
        };
        let check = |key: &str, v: Option<f64>| -> Result<Option<f64>, Error> {
            v.map(|x| {
                // Truck::new warns about an unusual value (once); here the range.
                crate::limits::DAMPING_N_S_PER_M
                    .check(&front.arg(key), x)
                    .map_err(|e| front.named(e))
            })
            .transpose()
        };
        let all = check("damping", self.damping)?;
        let front_c = check("damping_front", self.damping_front)?;
        let rear_c = check("damping_rear", self.damping_rear)?;
        // `damping` sets all four tires: an axle's own damping beside it would override it on
        // that axle and drop it there without a word, so the pair is refused.
        if all.is_some() {
            for (key, v) in [("damping_front", front_c), ("damping_rear", rear_c)] {
                if let Some(v) = v {
                    return Err(front.bad(
                        key,
                        v,
                        format!(
                            "{} already sets all four tires: give {} alone, or {} / {} per axle",
                            front.arg("damping"),
                            front.arg("damping"),
                            front.arg("damping_front"),
                            front.arg("damping_rear")
                        ),
                    ));
                }
            }
        }
        let front_c = front_c.or(all);
        let rear_c = rear_c.or(all);
        if let Some(c) = front_c {
            set.front.damping_n_s_per_m = c;
        }
        if let Some(c) = rear_c {
            set.rear.damping_n_s_per_m = c;
        }
        if let Some(h) = self.lift_m {
            return Err(front.bad(
                "lift_m",
                h,
                format!(
                    "vibration runs carry the load in travel only (docs/model.md#payload); a \
                     raised load is a tilt-table case: use {}",
                    match front {
                        Front::Cli => "`tirelab stability --lift-m`",
                        Front::Python => "Truck.stability(lift_m=...)",
                    }
                ),
            ));
        }
        if let Some(kg) = self.payload_kg {
            vehicle = laden(front, vehicle, kg)?;
        }
        let (tire_source, vehicle_source) = match (&self.model, front) {
            (Some(p), Front::Cli) => (
                format!("--model {}", p.display()),
                format!("--model {}", p.display()),
            ),
            (Some(p), Front::Python) => (
                format!("model={}", p.display()),
                format!("model={}", p.display()),
            ),
            (None, Front::Cli) => (
                format!("--tire {}", self.tire_name()),
                format!("--vehicle {}", self.vehicle_name()),
            ),
            (None, Front::Python) => (
                format!("tire={}", self.tire_name()),
                format!("vehicle={}", self.vehicle_name()),
            ),
        };
        let truck = Truck::new(vehicle, set)
            .map_err(|e| e.in_source(self.vehicle_name()))?
            .with_effects(effects);
        // No static pose is bad input: say which file and which law (or payload).
        truck.checked_equilibrium(&tire_source, &vehicle_source)?;
        Ok(truck)
    }
}

/// A model file defines the whole truck (docs/guide/discrepancy.md: its tire set, vehicle and
/// effects): a tire set or a vehicle named beside it would be dropped, so the pair is refused.
/// `tire` and `vehicle` are what the request names (`None`: nothing given).
pub fn model_alone(
    front: Front,
    model: Option<&std::path::Path>,
    tire: &Option<String>,
    vehicle: &Option<String>,
) -> Result<(), Error> {
    let Some(m) = model else {
        return Ok(());
    };
    for (key, given) in [("tire", tire), ("vehicle", vehicle)] {
        if let Some(v) = given {
            return Err(front.bad(
                key,
                v,
                format!(
                    "{} {} replaces the tire set and the vehicle: give the model file or {}, not both",
                    front.arg("model"),
                    m.display(),
                    front.arg(key)
                ),
            ));
        }
    }
    Ok(())
}

/// `vehicle` carrying `kg` in the travel position (checked against the payload's range): the
/// vehicle file's payload geometry if it has one, else the rated-load cube; 0 unladen.
pub fn laden(front: Front, vehicle: Vehicle, kg: f64) -> Result<Vehicle, Error> {
    let kg = crate::statics::check_payload_kg(&front.arg("payload_kg"), kg)
        .map_err(|e| front.named(e))?;
    let p = crate::statics::payload_of(&vehicle, kg);
    Ok(vehicle.with_payload(p))
}

/// A built-in tire set by name, or bad input listing the built-in names.
pub fn builtin_tires(front: Front, key: &str, name: &str) -> Result<TireSet, Error> {
    TireSet::builtin(name).ok_or_else(|| {
        front.named(InputError::new(
            front.arg(key),
            name,
            format!(
                "unknown tire set: expected one of {}",
                crate::tire::BUILTIN_TIRE_SETS.join(", ")
            ),
        ))
    })
}
