//! Model files: a truck (vehicle + tire set) with model extensions ([`crate::effects`]), as the
//! discrepancy workflow writes it and every command reads it (`--model FILE`). Model files belong
//! to the model, not to the workflow that fits them.
//!
//! A written model file is self-contained: the vehicle and the tire set are embedded inline
//! (`[vehicle]`, `[tires]`, the tire laws in SI keys so every coefficient reads back to the same
//! bits), so it reproduces the fitted model exactly wherever it is copied. A
//! hand-written one may instead name a built-in set (`tire = "pneumatic"`) or files
//! (`tire_file`, `vehicle_file`), resolved relative to the model file's own folder.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::effects::{Effect, Effects};
use crate::error::{Error, InputError};
use crate::tire::{LoadLawSpec, TireSet, TireSetSpec, TireSpec, BUILTIN_TIRE_SETS};
use crate::truck::Truck;
use crate::vehicle::Vehicle;

/// A model file as written, before its references are resolved: one source for the tire set
/// (`tire`, `tire_file` or `[tires]`) and at most one for the vehicle (`vehicle_file` or
/// `[vehicle]`; the FD20 when absent), plus the effects.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    /// A built-in tire set by name (`pneumatic`, `solid`, `mixed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tire: Option<String>,
    /// A tire-set file, relative to the model file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tire_file: Option<String>,
    /// A vehicle file, relative to the model file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle_file: Option<String>,
    /// Free text: what the model is and where it came from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The vehicle, inline (what `tirelab vehicle show` prints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<Vehicle>,
    /// The tire set, inline (what `tirelab tire show NAME` prints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tires: Option<TireSetSpec>,
    /// Each effect: `name = "..."` and its parameters.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub effects: Vec<toml::Table>,
}

fn no_such_file(key: &str, value: &str, p: &Path, src: &str) -> Error {
    InputError::new(key, value, format!("no such file ({})", p.display()))
        .in_source(src)
        .into()
}

/// Resolve the `tire` / `tire_file` keys (a file relative to `dir`): the tire source (the
/// built-in name or the file's path) and the set. `src` names the file holding the keys.
pub fn resolve_tires(
    tire: Option<&str>,
    tire_file: Option<&str>,
    dir: &Path,
    src: &str,
) -> Result<(String, TireSet), Error> {
    match (tire, tire_file) {
        (Some(_), Some(_)) => Err(
            InputError::new("tire", "", "give tire or tire_file, not both")
                .in_source(src)
                .into(),
        ),
        (None, None) => Err(InputError::new(
            "tire",
            "",
            "missing: tire = \"pneumatic\" or tire_file = \"path.toml\"",
        )
        .in_source(src)
        .into()),
        (Some(t), None) => match TireSet::builtin(t) {
            Some(set) => Ok((t.to_string(), set)),
            None => Err(InputError::new(
                "tire",
                t,
                format!(
                    "unknown tire set: expected one of {}",
                    BUILTIN_TIRE_SETS.join(", ")
                ),
            )
            .in_source(src)
            .into()),
        },
        (None, Some(f)) => {
            let p = dir.join(f);
            if !p.is_file() {
                return Err(no_such_file("tire_file", f, &p, src));
            }
            Ok((p.display().to_string(), TireSet::from_file(&p)?))
        }
    }
}

/// Resolve the `vehicle_file` key (relative to `dir`; none: the FD20).
pub fn resolve_vehicle(
    vehicle_file: Option<&str>,
    dir: &Path,
    src: &str,
) -> Result<Vehicle, Error> {
    let Some(f) = vehicle_file else {
        return Ok(Vehicle::fd20());
    };
    let p = dir.join(f);
    if !p.is_file() {
        return Err(no_such_file("vehicle_file", f, &p, src));
    }
    let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
    Ok(Vehicle::from_toml(&text).map_err(|e| e.in_source(p.display().to_string()))?)
}

/// Load a model file: the truck it describes, with its effects.
pub fn load(path: &Path) -> Result<Truck, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    parse(&text, dir, &path.display().to_string())
}

/// A model file's text: `dir` is its folder (file references are relative to it), `src` names
/// it in errors.
pub fn parse(text: &str, dir: &Path, src: &str) -> Result<Truck, Error> {
    let raw: RawModel = crate::toml_util::parse(text).map_err(|e| e.in_source(src))?;
    let in_src = |e: InputError| -> Error { e.in_source(src).into() };
    let tires = match &raw.tires {
        Some(spec) => {
            if raw.tire.is_some() || raw.tire_file.is_some() {
                return Err(in_src(InputError::new(
                    "tires",
                    "",
                    "give one of tire, tire_file or an inline [tires] table",
                )));
            }
            spec.resolve().map_err(|e| in_src(e.under("tires")))?
        }
        None => resolve_tires(raw.tire.as_deref(), raw.tire_file.as_deref(), dir, src)?.1,
    };
    let vehicle = match &raw.vehicle {
        Some(v) => {
            if raw.vehicle_file.is_some() {
                return Err(in_src(InputError::new(
                    "vehicle",
                    "",
                    "give vehicle_file or an inline [vehicle] table, not both",
                )));
            }
            v.validate().map_err(|e| in_src(e.under("vehicle")))?;
            v.clone()
        }
        None => resolve_vehicle(raw.vehicle_file.as_deref(), dir, src)?,
    };
    let mut effects = vec![];
    for (i, t) in raw.effects.iter().enumerate() {
        let field = format!("effects[{i}]");
        let name = t
            .get("name")
            .and_then(|v| v.as_str())
            .ok_or_else(|| in_src(InputError::new(format!("{field}.name"), "", "missing")))?;
        let mut given = vec![];
        for (k, v) in t.iter().filter(|(k, _)| k.as_str() != "name") {
            let x = v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| {
                    in_src(InputError::new(format!("{field}.{k}"), v, "not a number"))
                })?;
            given.push((k.clone(), x));
        }
        let e = Effect::new(name, &given, &field).map_err(in_src)?;
        check_effect(&e, &field).map_err(in_src)?;
        if effects.iter().any(|o: &Effect| o.name == e.name) {
            return Err(in_src(InputError::new(
                format!("{field}.name"),
                name,
                "the effect is given twice (only the first would act)",
            )));
        }
        if !e.is_none() {
            effects.push(e);
        }
    }
    Ok(Truck::new(vehicle, tires)
        .map_err(in_src)?
        .with_effects(Effects(effects)))
}

/// Check every parameter of an effect against its plausible range
/// ([`crate::limits::effect_param`]); `field` names the effect (`--effect`, `effects[0]`).
pub fn check_effect(e: &Effect, field: &str) -> Result<(), InputError> {
    let ps = crate::effects::params(&e.name).unwrap_or(&[]);
    for (p, &v) in ps.iter().zip(&e.values) {
        if let Some(l) = crate::limits::effect_param(&e.name, p.name) {
            l.check(&format!("{field}.{}", p.name), v)?;
        }
    }
    Ok(())
}

/// The serde form of a tire set whose laws read back to the same bits: SI keys (the values the
/// model uses) instead of the report's cm units, which would round.
pub fn exact_tire_spec(tires: &TireSet) -> TireSetSpec {
    let one = |t: &crate::tire::Tire| TireSpec {
        law: LoadLawSpec {
            c1_n_per_m: Some(t.law.c1_n_per_m),
            c2_n_per_m2: Some(t.law.c2_n_per_m2),
            c3_n_per_m3: Some(t.law.c3_n_per_m3),
            ..Default::default()
        },
        ..TireSpec::from_tire(t)
    };
    TireSetSpec {
        name: tires.name.clone(),
        description: Some(tires.description.clone()).filter(|d| !d.is_empty()),
        front: one(&tires.front),
        rear: one(&tires.rear),
    }
}

/// The text of a self-contained model file: the vehicle and the tire set inline, then the
/// effects. `tire_source` (a built-in name or a path) is recorded as a comment.
pub fn write(
    vehicle: &Vehicle,
    tires: &TireSet,
    tire_source: &str,
    effects: &Effects,
    description: &str,
) -> String {
    let raw = RawModel {
        tire: None,
        tire_file: None,
        vehicle_file: None,
        description: description.to_string(),
        vehicle: Some(vehicle.clone()),
        tires: Some(exact_tire_spec(tires)),
        effects: vec![],
    };
    let mut s = String::from(
        "# tirelab model file: a truck with model extensions (`--model FILE`).\n\
         # Self-contained: the vehicle and the tire set are embedded (laws in SI units).\n",
    );
    s += &format!(
        "# fitted on: vehicle {:?}, tire set {:?}\n",
        vehicle.name,
        tire_source.replace('\\', "/")
    );
    s += &toml::to_string(&raw).expect("a model always serialises");
    for e in &effects.0 {
        s += &format!("\n[[effects]]\nname = {:?}\n", e.name);
        for (p, v) in crate::effects::params(&e.name)
            .unwrap_or(&[])
            .iter()
            .zip(&e.values)
        {
            // `{:?}` keeps a decimal point or an exponent (a TOML float) and every bit.
            s += &format!("{} = {v:?}\n", p.name);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_files_read_back_to_the_same_truck() {
        let mut v = Vehicle::fd20();
        v.mass_kg = 3333.3333333333335;
        let tires = TireSet::builtin("mixed").unwrap();
        let e = Effects(vec![
            Effect::parse("stiffness-error:front_factor=1.0812345678901234", "t").unwrap(),
            Effect::parse("obstacle-height:height_m=0.012", "t").unwrap(),
        ]);
        let text = write(&v, &tires, "mixed", &e, "a \"quoted\" description\\");
        let t = parse(&text, Path::new("/nonexistent"), "m.toml").unwrap();
        assert_eq!(t.vehicle, v);
        assert_eq!(t.tires, tires);
        assert_eq!(t.effects, e);
    }

    #[test]
    fn conflicting_and_implausible_keys_are_named() {
        let d = Path::new(".");
        let both = format!(
            "tire = \"solid\"\n{}",
            write(
                &Vehicle::fd20(),
                &TireSet::builtin("solid").unwrap(),
                "solid",
                &Effects::default(),
                ""
            )
        );
        let e = parse(&both, d, "m.toml").unwrap_err();
        assert!(e.to_string().contains("m.toml: tires"), "{e}");
        let e = parse(
            "tire = \"solid\"\n[[effects]]\nname = \"stiffness-error\"\nfront_factor = 1e6\n",
            d,
            "m.toml",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("effects[0].front_factor = 1e6"),
            "{e}"
        );
        let e = parse("tire_file = \"nope.toml\"\n", d, "m.toml").unwrap_err();
        assert!(e.to_string().contains("no such file"), "{e}");
    }
}
