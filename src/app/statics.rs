//! The static workflows: modes of the linearised truck (`tirelab modes`), tilt-table
//! stability (`tirelab stability`, docs/model.md#stability) and the tire and vehicle
//! templates (`tirelab tire ...`, `tirelab vehicle show`).

use std::path::PathBuf;

use crate::error::{Error, InputError};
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
    /// A built-in tire set or a tire-set TOML file.
    pub tire: String,
    /// `fd20` or a vehicle TOML file (its `[payload]` gives the load's geometry and default
    /// mass).
    pub vehicle: String,
    /// A model file; it replaces `tire` and `vehicle`.
    pub model: Option<PathBuf>,
    /// Payload (kg); 0: the unladen case only; `None`: the vehicle's own payload, else 0.
    pub payload_kg: Option<f64>,
    /// Fork lift height of the raised case (m).
    pub lift_m: f64,
}

impl StabilityRequest {
    /// The FD20 on `tire`, unladen, the default lift.
    pub fn new(front: Front, tire: &str) -> Self {
        StabilityRequest {
            front,
            tire: tire.into(),
            vehicle: "fd20".into(),
            model: None,
            payload_kg: None,
            lift_m: statics::DEFAULT_LIFT_M,
        }
    }
}

/// The stability table of the request.
pub fn stability(req: &StabilityRequest) -> Result<Stability, Error> {
    let front = req.front;
    let (vehicle, tires) = match &req.model {
        Some(p) => {
            let m = crate::model_file::load(p)?;
            let tires = statics::static_tires(&m.tires, &m.effects)
                .map_err(|e| e.in_source(p.display().to_string()))?;
            (m.vehicle, tires)
        }
        None => (Vehicle::load(&req.vehicle)?, TireSet::load(&req.tire)?),
    };
    stability_of(front, &vehicle, &tires, req.payload_kg, req.lift_m)
}

/// The stability table of a built truck (its model extensions' static view of the tires),
/// `payload_kg` defaulting to the truck's own payload.
pub fn truck_stability(
    front: Front,
    truck: &Truck,
    payload_kg: Option<f64>,
    lift_m: f64,
) -> Result<Stability, Error> {
    let tires = statics::static_tires(&truck.tires, &truck.effects)?;
    stability_of(front, &truck.vehicle, &tires, payload_kg, lift_m)
}

fn stability_of(
    front: Front,
    vehicle: &Vehicle,
    tires: &TireSet,
    payload_kg: Option<f64>,
    lift_m: f64,
) -> Result<Stability, Error> {
    let kg = match payload_kg {
        Some(kg) => {
            statics::check_payload_kg(&front.arg("payload_kg"), kg).map_err(|e| front.named(e))?
        }
        None => vehicle.payload.map_or(0.0, |p| p.mass_kg),
    };
    let lift = statics::check_lift_m(&front.arg("lift_m"), lift_m).map_err(|e| front.named(e))?;
    statics::stability(vehicle, tires, kg, lift)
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
    let tr = truck.build(front)?;
    let (set, _) = tr.tangent_linear_tires().map_err(|e| {
        InputError::new(
            "tire linearise",
            &truck.tire,
            format!("no static equilibrium: {e}"),
        )
    })?;
    Ok(set.to_toml())
}

/// The built-in FD20 as TOML (a template for a vehicle file).
pub fn vehicle_show() -> String {
    Vehicle::fd20().to_toml()
}
