//! Every evaluation of an optimisation study, read from its journals for the page: the design
//! each one simulated (decoded by the run's own design space, rebuilt from the study's inputs
//! that `results.json` holds), its objective(s), feasibility and constraint values.

use std::path::Path;

use serde_json::{json, Value};

use crate::error::{Error, InputError};
use crate::optimise::journal::{self, JournalHeader};
use crate::study::optimise::RawOptimiseStudy;

/// `x` to `digits` significant digits (null if not finite): the page shows four, and the
/// document stays small (10 000 evaluations with 30 constraints are megabytes, not tens).
fn short(x: f64, digits: usize) -> Value {
    if !x.is_finite() {
        return Value::Null;
    }
    let r: f64 = format!("{x:.*e}", digits - 1).parse().unwrap_or(x);
    json!(r)
}

/// Digits of the objectives (the best-so-far line and the ranking read them) and of the rest.
const OBJECTIVE_DIGITS: usize = 7;
const DIGITS: usize = 4;

fn column(xs: impl Iterator<Item = f64>, digits: usize) -> Value {
    Value::Array(xs.map(|x| short(x, digits)).collect())
}

fn bad(source: &Path, field: &str, value: impl std::fmt::Display, reason: &str) -> Error {
    InputError::new(field, value, reason)
        .in_source(source.display().to_string())
        .into()
}

/// The evaluations of every run in `results` (the parsed `results.json` at `path` in `dir`):
/// one object per run, its columns of equal length `n` (docs/reference/report.md).
pub fn read(dir: &Path, path: &Path, results: &Value) -> Result<Value, Error> {
    let inputs: RawOptimiseStudy =
        serde_json::from_value(results["inputs"].clone()).map_err(|e| {
            bad(
                path,
                "inputs",
                "",
                &format!("not an optimisation study's inputs ({e})"),
            )
        })?;
    let objective_names: Vec<String> = results["objectives"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|o| o["name"].as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    let runs = results["runs"]
        .as_array()
        .ok_or_else(|| bad(path, "runs", "", "expected the list of runs"))?;
    let mut out = vec![];
    for (k, run) in runs.iter().enumerate() {
        let name = run["name"].as_str().unwrap_or_default();
        let field = format!("runs[{k}]");
        let raw = inputs
            .runs
            .iter()
            .find(|r| r.name == name)
            .ok_or_else(|| bad(path, &field, name, "expected a run of the study's inputs"))?;
        let space = inputs
            .problem
            .design
            .merged(&raw.design)
            .resolve()
            .map_err(|e| Error::from(e.in_source(path.display().to_string())))?;
        let rel = run["journal"].as_str().ok_or_else(|| {
            bad(
                path,
                &format!("{field}.journal"),
                "",
                "expected a file name",
            )
        })?;
        let jpath = dir.join(rel);
        let header = read_header(&jpath)?;
        let entries = journal::read_with(&jpath, &header, "rerun the study to write it again")?
            .unwrap_or_default()
            .entries;
        for e in &entries {
            if e.projected.len() != space.dim() {
                return Err(bad(
                    &jpath,
                    &format!("evaluation {}", e.index),
                    e.projected.len(),
                    &format!(
                        "expected {} design variables, as the study's run has",
                        space.dim()
                    ),
                ));
            }
        }
        let designs: Vec<_> = entries.iter().map(|e| space.decode(&e.projected)).collect();
        let x: Vec<Value> = space
            .variables
            .iter()
            .enumerate()
            .map(|(j, v)| {
                column(
                    entries
                        .iter()
                        .map(|e| v.lo + e.projected[j] * (v.hi - v.lo)),
                    DIGITS,
                )
            })
            .collect();
        let design: Vec<Value> = (0..8)
            .map(|j| {
                column(
                    designs.iter().map(|d| match j {
                        0..=2 => d.front_cm[j],
                        3..=5 => d.rear_cm[j - 3],
                        6 => d.front_damping_n_s_per_m,
                        _ => d.rear_damping_n_s_per_m,
                    }),
                    DIGITS,
                )
            })
            .collect();
        let speeds = entries
            .iter()
            .map(|e| e.gamma_rms_ms2.len())
            .max()
            .unwrap_or(0);
        let gamma: Vec<Value> = (0..speeds)
            .map(|j| {
                column(
                    entries
                        .iter()
                        .map(|e| e.gamma_rms_ms2.get(j).copied().unwrap_or(f64::NAN)),
                    DIGITS,
                )
            })
            .collect();
        let objectives = if objective_names.is_empty() {
            Value::Null
        } else {
            Value::Array(
                (0..objective_names.len())
                    .map(|j| {
                        column(
                            entries.iter().map(|e| {
                                e.objectives
                                    .as_ref()
                                    .and_then(|o| o.get(j).copied())
                                    .unwrap_or(f64::NAN)
                            }),
                            OBJECTIVE_DIGITS,
                        )
                    })
                    .collect(),
            )
        };
        // One entry per named constraint (in the order of the first evaluation that has them):
        // value, limit (one number when every evaluation has the same) and margin columns, null
        // where an evaluation has none (a failed simulation), and how many evaluations break it.
        let names: Vec<String> = entries
            .iter()
            .find_map(|e| e.constraints.as_ref())
            .map(|c| c.iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default();
        let constraints: Vec<Value> = names
            .iter()
            .map(|n| {
                let of: Vec<_> = entries
                    .iter()
                    .map(|e| {
                        e.constraints
                            .as_deref()
                            .unwrap_or_default()
                            .iter()
                            .find(|c| &c.name == n)
                    })
                    .collect();
                let get = |f: fn(&crate::constraints::envelope::ConstraintValue) -> f64| {
                    column(of.iter().map(|c| c.map_or(f64::NAN, f)), DIGITS)
                };
                let limits: Vec<f64> = of.iter().flatten().map(|c| c.limit).collect();
                let limit = if limits.windows(2).all(|w| w[0] == w[1]) {
                    limits.first().map_or(Value::Null, |&l| short(l, DIGITS))
                } else {
                    get(|c| c.limit)
                };
                json!({
                    "name": n,
                    "value": get(|c| c.value),
                    "limit": limit,
                    "margin": get(|c| c.margin),
                    "broken": of.iter().flatten().filter(|c| c.violated()).count(),
                })
            })
            .collect();
        let failed: serde_json::Map<String, Value> = entries
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.failed.as_ref().map(|f| (i.to_string(), json!(f))))
            .collect();
        out.push(json!({
            "run": name,
            "optimiser": run["optimiser"],
            "journal": rel,
            "n": entries.len(),
            "variables": space.variables.iter().map(|v| json!({"name": v.name, "unit": v.unit})).collect::<Vec<_>>(),
            "objective_names": if objective_names.is_empty() { Value::Null } else { json!(objective_names) },
            "design_columns": ["front c1 (N/cm)", "front c2 (N/cm²)", "front c3 (N/cm³)",
                "rear c1 (N/cm)", "rear c2 (N/cm²)", "rear c3 (N/cm³)",
                "front damping (N s/m)", "rear damping (N s/m)"],
            "index": entries.iter().map(|e| e.index).collect::<Vec<_>>(),
            "objective": column(entries.iter().map(|e| e.objective.unwrap_or(f64::NAN)), OBJECTIVE_DIGITS),
            "objectives": objectives,
            "feasible": entries.iter().map(|e| u8::from(e.feasible())).collect::<Vec<_>>(),
            "violation": column(entries.iter().map(|e| e.violation()), DIGITS),
            "failed": failed,
            "x": x,
            "design": design,
            "gamma_rms_ms2": gamma,
            "constraints": constraints,
        }));
    }
    Ok(Value::Array(out))
}

/// A journal's own header, to read it back without knowing the inputs it was made with: the
/// study that wrote `results.json` has already checked them.
fn read_header(path: &Path) -> Result<JournalHeader, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let first = text.lines().next().unwrap_or_default();
    let body = match crate::checksum::unseal(first) {
        crate::checksum::Unsealed::Valid(t) => t,
        _ => first.to_string(),
    };
    serde_json::from_str(&body).map_err(|e| {
        bad(
            path,
            "line 1",
            "",
            &format!("expected a tirelab journal header ({e}); rerun the study to write it again"),
        )
    })
}
