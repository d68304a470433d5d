//! The static workflows: modes of the linearised truck (`tirelab modes`), tilt-table
//! stability (`tirelab stability`, docs/model.md#stability) and the tire and vehicle
//! templates (`tirelab tire ...`, `tirelab vehicle show`).

use std::path::PathBuf;

use crate::error::{Error, InputError, SimError};
use crate::sim::modes::Modal;
use crate::statics::{self, Stability};
use crate::tire::{TireSet, BUILTIN_TIRE_SETS};
use crate::truck::Truck;
use crate::vehicle::Vehicle;

use super::truck::TruckRequest;
use super::Front;

/// The static pose and the heave / pitch / roll modes of the request's truck.
pub fn modes(front: Front, truck: &TruckRequest) -> Result<(Truck, Modal), Error> {
    let truck = truck.build(front)?;
    let m = truck.modes()?;
    Ok((truck, m))
}

/// `tirelab stability`: a tire set and a vehicle (or a model file), a payload and a lift.
#[derive(Debug, Clone)]
pub struct StabilityRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// A built-in tire set or a tire-set TOML file; `None`: `pneumatic`.
    pub tire: Option<String>,
    /// `fd20` or a vehicle TOML file (its `[payload]` gives the load's geometry and default
    /// mass); `None`: `fd20`.
    pub vehicle: Option<String>,
    /// A model file; it replaces `tire` and `vehicle`, so it is refused beside either.
    pub model: Option<PathBuf>,
    /// Payload (kg); 0: the unladen case only; `None`: the vehicle's own payload, else 0.
    pub payload_kg: Option<f64>,
    /// Fork lift height of the raised case (m); `None`: [`statics::DEFAULT_LIFT_M`]. Refused
    /// without a payload: there is no raised case to lift.
    pub lift_m: Option<f64>,
}

impl StabilityRequest {
    /// The FD20 on `tire`, unladen, the default lift.
    pub fn new(front: Front, tire: &str) -> Self {
        StabilityRequest {
            front,
            tire: Some(tire.into()),
            vehicle: None,
            model: None,
            payload_kg: None,
            lift_m: None,
        }
    }
}

/// The stability table of the request.
pub fn stability(req: &StabilityRequest) -> Result<Stability, Error> {
    let front = req.front;
    super::truck::model_alone(front, req.model.as_deref(), &req.tire, &req.vehicle)?;
    let (vehicle, tires, named) = match &req.model {
        Some(p) => {
            let m = crate::model_file::load(p)?;
            let tires = statics::static_tires(&m.tires, &m.effects)
                .map_err(|e| e.in_source(p.display().to_string()))?;
            (m.vehicle, tires, ("model", p.display().to_string()))
        }
        None => {
            let tire = req.tire.as_deref().unwrap_or("pneumatic");
            (
                Vehicle::load(req.vehicle.as_deref().unwrap_or("fd20"))?,
                TireSet::load(tire)?,
                ("tire", tire.to_string()),
            )
        }
    };
    stability_of(front, &vehicle, &tires, req.payload_kg, req.lift_m, named)
}

/// The stability table of a built truck (its model extensions' static view of the tires),
/// `payload_kg` defaulting to the truck's own payload.
pub fn truck_stability(
    front: Front,
    truck: &Truck,
    payload_kg: Option<f64>,
    lift_m: Option<f64>,
) -> Result<Stability, Error> {
    let tires = statics::static_tires(&truck.tires, &truck.effects)?;
    let named = ("tire", truck.tires.name.clone());
    stability_of(front, &truck.vehicle, &tires, payload_kg, lift_m, named)
}

fn stability_of(
    front: Front,
    vehicle: &Vehicle,
    tires: &TireSet,
    payload_kg: Option<f64>,
    lift_m: Option<f64>,
    (key, name): (&str, String),
) -> Result<Stability, Error> {
    let kg = match payload_kg {
        Some(kg) => {
            statics::check_payload_kg(&front.arg("payload_kg"), kg).map_err(|e| front.named(e))?
        }
        None => vehicle.payload.map_or(0.0, |p| p.mass_kg),
    };
    let lift = match lift_m {
        None => statics::DEFAULT_LIFT_M,
        Some(m) => {
            let m = statics::check_lift_m(&front.arg("lift_m"), m).map_err(|e| front.named(e))?;
            // Without a payload the table has the unladen case only (docs/model.md#stability):
            // a lift height would change nothing, so it is refused rather than ignored.
            if kg == 0.0 {
                let why = match payload_kg {
                    Some(_) => format!("{} is 0", front.arg("payload_kg")),
                    None => match front {
                        Front::Cli => "no --payload-kg and the vehicle has no [payload]".into(),
                        Front::Python => "no payload_kg and the truck carries none".into(),
                    },
                };
                return Err(front.bad(
                    "lift_m",
                    m,
                    format!(
                        "there is no payload to lift ({why}): the laden-raised case needs a load \
                         on the forks (docs/model.md#stability)"
                    ),
                ));
            }
            m
        }
    };
    // A tire set that cannot hold a case is bad input: name the set (`key` = `name`, its
    // file or built-in name), the case and its load, and what each axle's law can carry.
    statics::stability(vehicle, tires, kg, lift).map_err(|e| match e {
        Error::Sim(SimError::NoEquilibrium { reason }) => {
            let covers = if reason.contains("carries at most") {
                String::new()
            } else {
                format!(
                    "; the laws cover: front {}, rear {}",
                    tires.front.capacity_text(),
                    tires.rear.capacity_text()
                )
            };
            front.bad(
                key,
                name,
                format!("no static equilibrium in {reason}{covers}"),
            )
        }
        other => other,
    })
}

/// A built-in tire set as TOML (a template for a tire file).
pub fn tire_show(name: &str) -> Result<String, Error> {
    let set = TireSet::builtin(name).ok_or_else(|| {
        InputError::new(
            "tire show",
            name,
            format!(
                "unknown tire set: expected one of {}",
                BUILTIN_TIRE_SETS.join(", ")
            ),
        )
    })?;
    Ok(set.to_toml())
}

/// The built-in tire sets, one line each: name, front / rear tire, description.
pub fn tire_list() -> String {
    let mut text = String::new();
    for n in BUILTIN_TIRE_SETS {
        let s = TireSet::builtin(n).expect("built-in");
        text += &format!(
            "{n:<10} {} / {}: {}\n",
            s.front.name, s.rear.name, s.description
        );
    }
    text
}

/// The linear tire set with the request's tangent stiffness at its own static point, as TOML:
/// the "same static stiffness, no curvature" counterpart of a non-linear law.
pub fn tire_linearise(front: Front, truck: &TruckRequest) -> Result<String, Error> {
    // The command names its tire set by position, not by `--tire`: say so.
    if let (Some(m), Some(name)) = (&truck.model, &truck.tire) {
        return Err(front.named(InputError::new(
            "tire linearise",
            name,
            format!(
                "{} {} replaces the tire set: give the tire set or the model file, not both",
                front.arg("model"),
                m.display()
            ),
        )));
    }
    let tr = truck.build(front)?;
    let (set, _) = tr.tangent_linear_tires().map_err(|e| {
        InputError::new(
            "tire linearise",
            truck.model.as_ref().map_or_else(
                || truck.tire_name().to_string(),
                |m| m.display().to_string(),
            ),
            format!("no static equilibrium: {e}"),
        )
    })?;
    Ok(set.to_toml())
}

/// The built-in FD20 as TOML (a template for a vehicle file).
pub fn vehicle_show() -> String {
    Vehicle::fd20().to_toml()
}
