//! Model extensions: physical effects the base model may miss, each with named parameters,
//! units and bounds. They are what the discrepancy workflow calibrates and names, what `synth`
//! hides in generated data, and what a model file (`--model FILE`) adds to a truck.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, InputError};

/// One parameter of an effect.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Param {
    /// Parameter name, as a model file and `--effect` spell it (`front_c10`, `freq_hz`...).
    pub name: &'static str,
    /// Unit of the value (`N s/m`, `Hz`, `-`...).
    pub unit: &'static str,
    /// Lower end of the calibration box, where the fits search (docs/model.md#effects); the
    /// plausible range a model file may hold is wider ([`crate::limits`]).
    pub lo: f64,
    /// Upper end of the calibration box, in `unit`.
    pub hi: f64,
    /// The value at which the effect vanishes (or the base model's value).
    pub neutral: f64,
}

/// The catalogue.
pub const CATALOGUE: [&str; 6] = [
    "speed-dependent-damping",
    "mast-mode",
    "sensor-mount-resonance",
    "stiffness-error",
    "sensor-position",
    "obstacle-height",
];

/// Parameters of each catalogue effect.
pub fn params(name: &str) -> Option<&'static [Param]> {
    const SDD: [Param; 6] = [
        Param {
            name: "front_c10",
            unit: "N s/m",
            lo: 200.0,
            hi: 6000.0,
            neutral: 1600.0,
        },
        Param {
            name: "front_slope",
            unit: "N s/m per km/h",
            lo: -300.0,
            hi: 300.0,
            neutral: 0.0,
        },
        Param {
            name: "rear_c10",
            unit: "N s/m",
            lo: 200.0,
            hi: 6000.0,
            neutral: 1600.0,
        },
        Param {
            name: "rear_slope",
            unit: "N s/m per km/h",
            lo: -300.0,
            hi: 300.0,
            neutral: 0.0,
        },
        // The quadratic terms let the law bend like Table II-8 (steeper at high speed,
        // docs/model.md#effects): a quadratic through its three speeds has -11 (front) and +5
        // (rear).
        Param {
            name: "front_curv",
            unit: "N s/m per (km/h)²",
            lo: -30.0,
            hi: 30.0,
            neutral: 0.0,
        },
        Param {
            name: "rear_curv",
            unit: "N s/m per (km/h)²",
            lo: -30.0,
            hi: 30.0,
            neutral: 0.0,
        },
    ];
    const MAST: [Param; 4] = [
        Param {
            name: "mass_kg",
            unit: "kg",
            lo: 20.0,
            hi: 1500.0,
            neutral: 0.0,
        },
        Param {
            name: "freq_hz",
            unit: "Hz",
            lo: 1.5,
            hi: 15.0,
            neutral: 5.0,
        },
        Param {
            name: "damping_ratio",
            unit: "-",
            lo: 0.01,
            hi: 0.5,
            neutral: 0.1,
        },
        Param {
            name: "position_m",
            unit: "m forward of the CoG",
            lo: 0.9,
            hi: 1.8,
            neutral: 1.3,
        },
    ];
    const MOUNT: [Param; 2] = [
        Param {
            name: "freq_hz",
            unit: "Hz",
            lo: 4.0,
            hi: 80.0,
            neutral: 1e9,
        },
        Param {
            name: "damping_ratio",
            unit: "-",
            lo: 0.02,
            hi: 0.7,
            neutral: 0.7,
        },
    ];
    const STIFF: [Param; 2] = [
        Param {
            name: "front_factor",
            unit: "-",
            lo: 0.7,
            hi: 1.3,
            neutral: 1.0,
        },
        Param {
            name: "rear_factor",
            unit: "-",
            lo: 0.7,
            hi: 1.3,
            neutral: 1.0,
        },
    ];
    const POS: [Param; 2] = [
        Param {
            name: "dx_m",
            unit: "m forward",
            lo: -0.6,
            hi: 0.6,
            neutral: 0.0,
        },
        Param {
            name: "dy_m",
            unit: "m left",
            lo: -0.6,
            hi: 0.6,
            neutral: 0.0,
        },
    ];
    const OBST: [Param; 1] = [Param {
        name: "height_m",
        unit: "m",
        lo: 0.004,
        hi: 0.025,
        neutral: 0.01,
    }];
    Some(match name {
        "speed-dependent-damping" => &SDD,
        "mast-mode" => &MAST,
        "sensor-mount-resonance" => &MOUNT,
        "stiffness-error" => &STIFF,
        "sensor-position" => &POS,
        "obstacle-height" => &OBST,
        _ => return None,
    })
}

/// An effect with parameter values (in the order of [`params`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Effect {
    /// The effect's catalogue name ([`CATALOGUE`]), or `none`.
    pub name: String,
    /// Parameter values in `unit` of each [`Param`], in the order of [`params`].
    pub values: Vec<f64>,
}

impl Effect {
    /// The empty effect (the base model).
    pub fn none() -> Effect {
        Effect {
            name: "none".into(),
            values: vec![],
        }
    }

    /// Whether this is the empty effect (the base model).
    pub fn is_none(&self) -> bool {
        self.name == "none"
    }

    /// From a name and `param=value` pairs; missing parameters take their neutral values, except
    /// that every parameter of an effect that has no neutral (mast mass...) must be given.
    pub fn new(name: &str, given: &[(String, f64)], field: &str) -> Result<Effect, InputError> {
        if name == "none" {
            if let Some((k, _)) = given.first() {
                return Err(InputError::new(
                    field,
                    k,
                    "the effect \"none\" takes no parameters",
                ));
            }
            return Ok(Effect::none());
        }
        let ps = params(name).ok_or_else(|| {
            InputError::new(
                field,
                name,
                format!(
                    "unknown effect: expected none or one of {}",
                    CATALOGUE.join(", ")
                ),
            )
        })?;
        let mut values: Vec<Option<f64>> = vec![None; ps.len()];
        for (k, v) in given {
            let i = ps.iter().position(|p| p.name == k).ok_or_else(|| {
                InputError::new(
                    field,
                    k,
                    format!(
                        "unknown parameter of {name}: expected {}",
                        ps.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                    ),
                )
            })?;
            let v = require_finite(&format!("{field}.{k}"), *v)?;
            let p = &ps[i];
            // Calibration bounds are soft for users: only physical validity is enforced.
            let ok = match (name, p.name) {
                (_, "mass_kg")
                | (_, "freq_hz")
                | (_, "height_m")
                | (_, "front_factor")
                | (_, "rear_factor") => v > 0.0,
                (_, "damping_ratio") => v >= 0.0,
                ("speed-dependent-damping", "front_c10" | "rear_c10") => v >= 0.0,
                _ => true,
            };
            if !ok {
                return Err(InputError::new(
                    format!("{field}.{k}"),
                    v,
                    "must be > 0 (>= 0 for damping)",
                ));
            }
            values[i] = Some(v);
        }
        let mut out = vec![];
        for (p, v) in ps.iter().zip(values) {
            match v {
                Some(v) => out.push(v),
                None if name == "mast-mode" && p.name == "mass_kg" => {
                    return Err(InputError::new(
                        format!("{field}.mass_kg"),
                        "",
                        "missing: the mast-mode effect needs its mass",
                    ))
                }
                None => out.push(p.neutral),
            }
        }
        Ok(Effect {
            name: name.to_string(),
            values: out,
        })
    }

    /// Parse `NAME:param=value,param=value` (the `--effect` syntax).
    pub fn parse(text: &str, field: &str) -> Result<Effect, InputError> {
        let (name, rest) = text.split_once(':').unwrap_or((text, ""));
        let mut given = vec![];
        for kv in rest.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| InputError::new(field, kv, "expected param=value"))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| InputError::new(field, kv, "not a number"))?;
            given.push((k.trim().to_string(), v));
        }
        Effect::new(name.trim(), &given, field)
    }

    /// The value of parameter `param`; NaN when the effect has no such parameter.
    pub fn get(&self, param: &str) -> f64 {
        let ps = params(&self.name).unwrap_or(&[]);
        ps.iter()
            .position(|p| p.name == param)
            .map_or(f64::NAN, |i| self.values[i])
    }

    /// `name:param=value,...`
    pub fn describe(&self) -> String {
        if self.is_none() {
            return "none".into();
        }
        let ps = params(&self.name).unwrap_or(&[]);
        let kv: Vec<String> = ps
            .iter()
            .zip(&self.values)
            .map(|(p, v)| format!("{}={}", p.name, fmt_num(*v)))
            .collect();
        format!("{}:{}", self.name, kv.join(","))
    }
}

fn fmt_num(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Several effects at once (a mix), applied in order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Effects(pub Vec<Effect>);

impl Effects {
    /// The effect of that catalogue name, if the mix has it.
    pub fn find(&self, name: &str) -> Option<&Effect> {
        self.0.iter().find(|e| e.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_describe() {
        let e = Effect::parse(
            "stiffness-error:front_factor=1.08,rear_factor=1.08",
            "--effect",
        )
        .unwrap();
        assert_eq!(e.values, vec![1.08, 1.08]);
        assert_eq!(
            e.describe(),
            "stiffness-error:front_factor=1.08,rear_factor=1.08"
        );
        assert!(Effect::parse("mast-mode:freq_hz=4", "--effect")
            .unwrap_err()
            .to_string()
            .contains("mass"));
        assert!(Effect::parse("wobble", "--effect")
            .unwrap_err()
            .to_string()
            .contains("unknown effect"));
        assert!(Effect::parse("stiffness-error:front=1", "--effect")
            .unwrap_err()
            .to_string()
            .contains("front_factor"));
        assert!(Effect::parse("stiffness-error:front_factor=-1", "--effect").is_err());
        assert!(Effect::parse("none", "--effect").unwrap().is_none());
    }
}
