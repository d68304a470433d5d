//! Statics of the operating envelope (docs/model.md#stability): the truck (and its payload) on a
//! tilt table, and the stability figures a safety engineer reads off it: the lift angle (the
//! largest tilt with every wheel loaded) and the tip angle (the largest tilt with an equilibrium on
//! at least three loaded wheels), laterally (the smaller of left side up and right side up) and
//! forward (front down, laden).
//!
//! Pure functions of a vehicle and a tire set: nothing here runs a simulation.

pub mod tilt;

use serde::Serialize;

pub use tilt::{Direction, Envelope, Support, Tilt, TiltPose, TipCause};

use crate::effects::Effects;
use crate::error::{Error, InputError};
use crate::tire::TireSet;
use crate::vehicle::{Payload, Vehicle};

/// A payload above this is not a forklift load (kg): five times the FD20's rating.
pub const MAX_PAYLOAD_KG: f64 = 10_000.0;
/// A fork lift height above this is not a forklift mast (m).
pub const MAX_LIFT_M: f64 = 10.0;
/// The raised case of docs/model.md#stability: a 3.0 m lift.
pub const DEFAULT_LIFT_M: f64 = 3.0;

/// Check a payload mass (kg) given under `field`: finite, >= 0, at most [`MAX_PAYLOAD_KG`].
pub fn check_payload_kg(field: &str, kg: f64) -> Result<f64, InputError> {
    if !kg.is_finite() || !(0.0..=MAX_PAYLOAD_KG).contains(&kg) {
        return Err(InputError::new(
            field,
            kg,
            format!(
                "payload must be in [0, {MAX_PAYLOAD_KG}] kg (the FD20's rated load is {} kg)",
                Payload::RATED_KG
            ),
        ));
    }
    Ok(kg)
}

/// Check a fork lift height (m) given under `field`: finite, >= 0, at most [`MAX_LIFT_M`].
pub fn check_lift_m(field: &str, m: f64) -> Result<f64, InputError> {
    if !m.is_finite() || !(0.0..=MAX_LIFT_M).contains(&m) {
        return Err(InputError::new(
            field,
            m,
            format!(
                "lift height must be in [0, {MAX_LIFT_M}] m (the raised case of docs/model.md#stability is 3.0 m)"
            ),
        ));
    }
    Ok(m)
}

/// The payload `vehicle` carries with `mass_kg`: the vehicle's own payload geometry (a vehicle
/// file's `[payload]`) if it has one, else the rated-load cube of docs/model.md#payload in travel.
/// `None` for a zero mass.
pub fn payload_of(vehicle: &Vehicle, mass_kg: f64) -> Option<Payload> {
    (mass_kg > 0.0).then(|| {
        let template = vehicle.payload.unwrap_or_else(|| Payload::travel(mass_kg));
        Payload {
            mass_kg,
            ..template
        }
    })
}

/// One load case of the stability table (docs/model.md#stability).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct StabilityCase {
    /// `unladen`, `laden-travel` or `laden-raised`.
    pub name: String,
    /// Tilt-table wheel loads at zero tilt, FL, FR, RL, RR (N).
    pub loads_n: [f64; 4],
    /// The smaller lift angle of left-up and right-up (degrees).
    pub lateral_lift_deg: f64,
    /// The smaller tip angle of left-up and right-up (degrees).
    pub lateral_tip_deg: f64,
    /// Front-down tip angle (degrees), laden cases.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forward_tip_deg: Option<f64>,
}

/// The stability of a truck on one tire set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// Name of the tire set.
    pub tire: String,
    /// Unladen, laden in travel and laden raised (rated load at 3.0 m lift), in that order,
    /// where the truck has them (docs/model.md#stability).
    pub cases: Vec<StabilityCase>,
}

impl Stability {
    /// The case of that name.
    pub fn case(&self, name: &str) -> Option<&StabilityCase> {
        self.cases.iter().find(|c| c.name == name)
    }

    /// A fixed-width table: one row per case, loads in N, angles in degrees.
    pub fn to_table(&self) -> String {
        use std::fmt::Write;
        let mut s = format!(
            "{}: tilt-table stability (docs/model.md#stability) (loads at zero tilt; lateral = the smaller of left-up and right-up; forward = front down)\n",
            self.tire
        );
        let _ = writeln!(
            s,
            "{:<14} {:>8} {:>8} {:>8} {:>8}  {:>9} {:>9} {:>9}",
            "case", "FL N", "FR N", "RL N", "RR N", "lift °", "tip °", "fwd tip °"
        );
        for c in &self.cases {
            let fwd = c
                .forward_tip_deg
                .map_or_else(|| "-".to_string(), |f| format!("{f:.2}"));
            let _ = writeln!(
                s,
                "{:<14} {:>8.0} {:>8.0} {:>8.0} {:>8.0}  {:>9.2} {:>9.2} {:>9}",
                c.name,
                c.loads_n[0],
                c.loads_n[1],
                c.loads_n[2],
                c.loads_n[3],
                c.lateral_lift_deg,
                c.lateral_tip_deg,
                fwd
            );
        }
        s
    }

    /// CSV: one row per case; an empty `forward_tip_deg` for the unladen case.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "tire,case,load_fl_n,load_fr_n,load_rl_n,load_rr_n,lateral_lift_deg,lateral_tip_deg,forward_tip_deg\n",
        );
        for c in &self.cases {
            let fwd = c
                .forward_tip_deg
                .map_or_else(String::new, |f| format!("{f:.4}"));
            s += &format!(
                "{},{},{:.1},{:.1},{:.1},{:.1},{:.4},{:.4},{}\n",
                self.tire,
                c.name,
                c.loads_n[0],
                c.loads_n[1],
                c.loads_n[2],
                c.loads_n[3],
                c.lateral_lift_deg,
                c.lateral_tip_deg,
                fwd
            );
        }
        s
    }
}

/// Lateral lift and tip angles (rad): the smaller of left-up and right-up
/// (docs/model.md#stability).
pub fn lateral(support: &Support) -> Result<(f64, f64), Error> {
    let l = support.envelope(Direction::LeftUp)?;
    let r = support.envelope(Direction::RightUp)?;
    Ok((l.lift_rad.min(r.lift_rad), l.tip_rad.min(r.tip_rad)))
}

/// One load case: the body of `vehicle` (combined with its payload) on `tires`.
pub fn case(
    name: &str,
    vehicle: &Vehicle,
    tires: &TireSet,
    forward: bool,
) -> Result<StabilityCase, Error> {
    let support = Support::new(vehicle, tires)?;
    let level = support.level()?;
    let (lift, tip) = lateral(&support)?;
    let forward_tip_deg = if forward {
        Some(support.envelope(Direction::FrontDown)?.tip_rad.to_degrees())
    } else {
        None
    };
    Ok(StabilityCase {
        name: name.into(),
        loads_n: level.wheel_loads_n,
        lateral_lift_deg: lift.to_degrees(),
        lateral_tip_deg: tip.to_degrees(),
        forward_tip_deg,
    })
}

/// The stability table (docs/model.md#stability) of `vehicle` (the unladen truck: a payload it
/// carries only lends its geometry, see [`payload_of`]) on `tires`: `unladen`, and with
/// `payload_kg > 0` also `laden-travel` (the load at its travel height) and `laden-raised`
/// (lifted to `lift_m`, its CoG at lift + 0.5 m).
pub fn stability(
    vehicle: &Vehicle,
    tires: &TireSet,
    payload_kg: f64,
    lift_m: f64,
) -> Result<Stability, Error> {
    check_payload_kg("payload_kg", payload_kg)?;
    check_lift_m("lift_m", lift_m)?;
    vehicle.validate()?;
    let truck = vehicle.clone().with_payload(None);
    let g = vehicle.gravity_m_per_s2;
    // A case without a pose says which case and which load it is (the unladen truck may
    // stand where the laden one cannot).
    let named = |name: &str, load: String, r: Result<StabilityCase, Error>| {
        r.map_err(|e| match e {
            Error::Sim(crate::error::SimError::NoEquilibrium { reason }) => {
                crate::error::SimError::NoEquilibrium {
                    reason: format!("the {name} case ({load}): {reason}"),
                }
                .into()
            }
            other => other,
        })
    };
    let unladen = format!("no payload, weight {:.0} N", vehicle.mass_kg * g);
    let mut cases = vec![named(
        "unladen",
        unladen,
        case("unladen", &truck, tires, false),
    )?];
    if let Some(p) = payload_of(vehicle, payload_kg) {
        let weight = (vehicle.mass_kg + p.mass_kg) * g;
        let travel = truck.clone().with_payload(Some(p));
        cases.push(named(
            "laden-travel",
            format!("payload {} kg in travel, weight {weight:.0} N", p.mass_kg),
            case("laden-travel", &travel, tires, true),
        )?);
        let raised = truck.clone().with_payload(Some(p.raised(lift_m)));
        cases.push(named(
            "laden-raised",
            format!(
                "payload {} kg raised {lift_m} m, weight {weight:.0} N",
                p.mass_kg
            ),
            case("laden-raised", &raised, tires, true),
        )?);
    }
    Ok(Stability {
        tire: tires.name.clone(),
        cases,
    })
}

/// The tire set the statics of a truck with model extensions see [crate::effects]: a
/// stiffness error scales the laws; the other effects act on the dynamics or the measurement
/// only, except the mast mode, whose extra mass has no height in the model file.
pub fn static_tires(tires: &TireSet, effects: &Effects) -> Result<TireSet, InputError> {
    if effects.find("mast-mode").is_some() {
        return Err(InputError::new(
            "effects",
            "mast-mode",
            "the mast mode adds a mass without a height: the tilt-table statics cannot place it",
        ));
    }
    let mut t = tires.clone();
    if let Some(e) = effects.find("stiffness-error") {
        t.front.law = t.front.law.scaled(e.get("front_factor"));
        t.rear.law = t.rear.law.scaled(e.get("rear_factor"));
    }
    Ok(t)
}
