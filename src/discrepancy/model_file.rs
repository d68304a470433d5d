//! Model files: a truck (vehicle + tire set) with model extensions, as the discrepancy
//! workflow writes it and every command reads it (`--model FILE`).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::effects::{Effect, Effects};
use crate::error::{Error, InputError};
use crate::tire::BUILTIN_TIRE_SETS;
use crate::truck::Truck;

#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire_file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle_file: Option<String>,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Each effect: `name = "..."` and its parameters.
    #[serde(default)]
    pub effects: Vec<toml::Table>,
}

/// Load a model file: the truck it describes, with its effects.
pub fn load(path: &Path) -> Result<Truck, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let src = path.display().to_string();
    let raw: RawModel = crate::toml_util::parse(&text).map_err(|e| e.in_source(&src))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let (_, tires, vehicle) = super::measured::truck_sources(
        raw.tire.as_deref(),
        raw.tire_file.as_deref(),
        raw.vehicle_file.as_deref(),
        dir,
        &src,
    )?;
    let mut effects = vec![];
    for (i, t) in raw.effects.iter().enumerate() {
        let field = format!("effects[{i}]");
        let name = t.get("name").and_then(|v| v.as_str()).ok_or_else(|| {
            InputError::new(format!("{field}.name"), "", "missing").in_source(&src)
        })?;
        let mut given = vec![];
        for (k, v) in t.iter().filter(|(k, _)| k.as_str() != "name") {
            let x = v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| {
                    InputError::new(format!("{field}.{k}"), v, "not a number").in_source(&src)
                })?;
            given.push((k.clone(), x));
        }
        effects.push(Effect::new(name, &given, &field).map_err(|e| e.in_source(&src))?);
    }
    Ok(Truck::new(vehicle, tires)
        .map_err(|e| e.in_source(&src))?
        .with_effects(Effects(effects)))
}

/// The text of a model file for a tire source (built-in name or path) and effects.
pub fn write(tire_source: &str, effects: &Effects, description: &str) -> String {
    let mut s =
        String::from("# tirelab model file: a truck with model extensions (`--model FILE`)\n");
    if BUILTIN_TIRE_SETS.contains(&tire_source) {
        s += &format!("tire = \"{tire_source}\"\n");
    } else {
        s += &format!("tire_file = \"{}\"\n", tire_source.replace('\\', "/"));
    }
    s += &format!("description = \"{}\"\n", description.replace('"', "'"));
    for e in &effects.0 {
        s += &format!("\n[[effects]]\nname = \"{}\"\n", e.name);
        for (p, v) in crate::effects::params(&e.name)
            .unwrap_or(&[])
            .iter()
            .zip(&e.values)
        {
            s += &format!("{} = {v}\n", p.name);
        }
    }
    s
}
