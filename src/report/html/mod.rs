//! `report.html`: one self-contained page per results folder, to open offline in a browser.
//!
//! The page is made from the folder's own files (its `results.json` or `sensitivity.json`, and an
//! optimisation's journals), never by simulating again: a study run writes it last, and
//! `tirelab report DIR` rebuilds it from a finished or merged folder by the same code. It holds
//! three parts inlined into one file: the plotting library (ECharts, vendored in `vendor/echarts`
//! with its licence; docs/reference/report.md says why it was chosen), the page's own renderer
//! (`assets/*.js`, written for tirelab), and one JSON document with the typed results. The
//! renderer only draws: every number it shows is in that document, and the only arithmetic it
//! does is to plot a load law F(δ) = c1 δ + c2 δ² + c3 δ³ (docs/model.md) and its slope from
//! the coefficients the document gives.

mod evaluations;

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use crate::error::{Error, InputError};

/// The kinds of results folder a page is made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PageKind {
    /// A parametric study (chapter 5 and its variants).
    Parametric,
    /// An optimisation study, with one or several objectives, robust or not.
    Optimise,
    /// A shift study (daily exposure).
    Shift,
    /// `tirelab discrepancy`.
    Discrepancy,
    /// `tirelab sensitivity`.
    Sensitivity,
    /// `tirelab discrepancy-calibration`.
    Calibration,
}

impl PageKind {
    fn name(self) -> &'static str {
        match self {
            PageKind::Parametric => "parametric",
            PageKind::Optimise => "optimise",
            PageKind::Shift => "shift",
            PageKind::Discrepancy => "discrepancy",
            PageKind::Sensitivity => "sensitivity",
            PageKind::Calibration => "calibration",
        }
    }
}

/// The name of the page in a results folder.
pub const PAGE: &str = "report.html";

const ECHARTS: &str = include_str!("../../../vendor/echarts/echarts.min.js");
const TEMPLATE: &str = include_str!("assets/page.html");
const CSS: &str = include_str!("assets/report.css");
/// The renderer: shared helpers first, then one file per page kind.
const SCRIPTS: [&str; 7] = [
    include_str!("assets/common.js"),
    include_str!("assets/parametric.js"),
    include_str!("assets/optimise.js"),
    include_str!("assets/shift.js"),
    include_str!("assets/discrepancy.js"),
    include_str!("assets/sensitivity.js"),
    include_str!("assets/calibration.js"),
];

/// Which results file a folder holds, and its kind.
fn find_results(dir: &Path) -> Result<(PageKind, PathBuf, Value), Error> {
    let results = dir.join("results.json");
    let sensitivity = dir.join("sensitivity.json");
    let calibration = dir.join("calibration.json");
    let (path, kind) = if results.is_file() {
        (results, None)
    } else if sensitivity.is_file() {
        (sensitivity, Some(PageKind::Sensitivity))
    } else if calibration.is_file() {
        (calibration, Some(PageKind::Calibration))
    } else {
        return Err(InputError::new(
            "DIR",
            dir.display(),
            "expected a results folder: one with the results.json of `tirelab study`, \
             `tirelab merge` or `tirelab discrepancy`, the sensitivity.json of \
             `tirelab sensitivity` or the calibration.json of `tirelab discrepancy-calibration`",
        )
        .into());
    };
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let value: Value = serde_json::from_str(&text).map_err(|e| {
        InputError::new(
            format!("line {}", e.line()),
            "",
            format!("not valid JSON ({e}); rerun the command that wrote it"),
        )
        .in_source(path.display().to_string())
    })?;
    let kind = match kind {
        Some(k) => k,
        None => match value.get("kind").and_then(Value::as_str) {
            Some("parametric") => PageKind::Parametric,
            Some("optimise") => PageKind::Optimise,
            Some("shift") => PageKind::Shift,
            None if value.get("measurement_set").is_some() => PageKind::Discrepancy,
            other => {
                return Err(InputError::new(
                    "kind",
                    other.map_or("(none)".to_string(), |k| format!("\"{k}\"")),
                    "expected the results of a parametric, optimise or shift study, or of \
                     `tirelab discrepancy`",
                )
                .in_source(path.display().to_string())
                .into())
            }
        },
    };
    Ok((kind, path, value))
}

/// Timing is not a result: a page made twice from the same inputs is the same file.
fn drop_timing(v: &mut Value) {
    match v {
        Value::Object(m) => {
            for k in ["timing", "wall_time_s", "time_s", "threads", "git_revision"] {
                m.remove(k);
            }
            for (_, x) in m.iter_mut() {
                drop_timing(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(drop_timing),
        _ => {}
    }
}

/// A Pareto member's design and constraint values are its evaluation's, which the page has from
/// the journal: only what names the member stays (a front of a thousand designs is otherwise
/// most of the document).
fn slim_front(results: &mut Value) {
    if let Some(front) = results.get_mut("pareto").and_then(Value::as_array_mut) {
        for m in front.iter_mut().filter_map(Value::as_object_mut) {
            m.remove("constraints");
            m.remove("design");
        }
    }
}

/// The page's JSON document for the results folder `dir`.
pub fn page_data(dir: &Path) -> Result<Value, Error> {
    let (kind, path, mut results) = find_results(dir)?;
    let evaluations = match kind {
        PageKind::Optimise => evaluations::read(dir, &path, &results)?,
        _ => Value::Null,
    };
    drop_timing(&mut results);
    if kind == PageKind::Optimise {
        slim_front(&mut results);
    }
    Ok(json!({
        "kind": kind.name(),
        "results_file": path.file_name().map(|f| f.to_string_lossy().into_owned()),
        "results": results,
        "evaluations": evaluations,
    }))
}

/// JSON inside a `<script>` element: `</` and the comment openers are escaped so that no string
/// in the results can end the element.
fn script_json(v: &Value) -> String {
    serde_json::to_string(v)
        .expect("serialisable")
        .replace("</", "<\\/")
        .replace("<!--", "<\\u0021--")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page for the results folder `dir`, as text.
pub fn page(dir: &Path) -> Result<String, Error> {
    let data = page_data(dir)?;
    let title = data["results"]
        .get("study")
        .and_then(Value::as_str)
        .or_else(|| {
            data["results"]
                .get("measurement_set")
                .and_then(Value::as_str)
        })
        .map(str::to_string)
        .or_else(|| {
            (data["kind"] == "calibration").then(|| format!("seed {}", data["results"]["seed"]))
        })
        .unwrap_or_else(|| "tirelab".to_string());
    let kind = data["kind"].as_str().unwrap_or("").to_string();
    let title = html_escape(&format!("{title} · tirelab {kind} report"));
    let renderer = SCRIPTS.join("\n");
    let data = script_json(&data);
    Ok(fill(
        TEMPLATE,
        &[
            ("title", &title),
            ("css", CSS),
            ("echarts", ECHARTS),
            ("renderer", &renderer),
            ("data", &data),
        ],
    ))
}

/// The template with each `{{key}}` replaced in one pass (an inserted text is never searched
/// again, so a script holding `{{` is left alone).
fn fill(template: &str, parts: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + parts.iter().map(|p| p.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        match after
            .find("}}")
            .and_then(|j| parts.iter().find(|p| p.0 == &after[..j]).map(|p| (j, p.1)))
        {
            Some((j, text)) => {
                out.push_str(text);
                rest = &after[j + 2..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// Write `dir/report.html` from the folder's results; returns its path.
pub fn write_page(dir: &Path) -> Result<PathBuf, Error> {
    let text = page(dir)?;
    let path = dir.join(PAGE);
    crate::fsutil::write_atomic(&path, text.as_bytes())?;
    Ok(path)
}
