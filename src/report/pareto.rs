//! The Pareto front section of a multi-objective optimisation report: the front
//! table, the objectives and the hypervolume's reference point, the knee, a scatter plot of
//! every pair of objectives and the hypervolume against evaluations.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::law_text;
use crate::error::Error;
use crate::objective::Sense;
use crate::plot::{self, Chart, Series};
use crate::study::front::Front;
use crate::study::optimise::OptimiseResults;

/// Axis label of an objective.
fn label(f: &Front, k: usize) -> String {
    let o = &f.objectives[k];
    let unit = if o.measure.has_load_case() {
        "m/s²"
    } else {
        "°"
    };
    format!(
        "{} ({unit}, {})",
        o.name,
        if o.sense == Sense::Min { "min" } else { "max" }
    )
}

/// Write `pareto.svg` (one panel per pair of objectives) and `hypervolume.svg`.
pub(super) fn write_figures(res: &OptimiseResults, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let Some(f) = &res.front else {
        return Ok(vec![]);
    };
    let m = f.objectives.len();
    let value = |d: &crate::study::front::ParetoDesign, k: usize| {
        d.objectives
            .get(&f.objectives[k].name)
            .copied()
            .unwrap_or(f64::NAN)
    };
    let mut charts = vec![];
    for a in 0..m {
        for b in a + 1..m {
            let mut series = vec![Series {
                label: format!("Pareto designs ({})", f.pareto.len()),
                x: f.pareto.iter().map(|d| value(d, a)).collect(),
                y: f.pareto.iter().map(|d| value(d, b)).collect(),
                markers: false,
            }];
            for d in f.pareto.iter().filter(|d| d.knee) {
                series.push(Series {
                    label: format!("knee {}", d.name),
                    x: vec![value(d, a)],
                    y: vec![value(d, b)],
                    markers: true,
                });
            }
            let rt = &f.hypervolume.reference_truck;
            let name = |k: usize| &f.objectives[k].name;
            if let (Some(x), Some(y)) = (rt.get(name(a)), rt.get(name(b))) {
                series.push(Series {
                    label: format!("reference truck {}", res.reference.name),
                    x: vec![*x],
                    y: vec![*y],
                    markers: true,
                });
            }
            let mut c = Chart::new(
                format!("Pareto front: {} against {}", name(b), name(a)),
                label(f, a),
                label(f, b),
                series,
            );
            c.points_only = true;
            charts.push(c);
        }
    }
    plot::draw(&dir.join("pareto.svg"), &charts)?;
    let mut files = vec![dir.join("pareto.svg")];
    if !f.groups.is_empty() {
        // One front per group, every pair of objectives.
        let mut charts = vec![];
        for a in 0..m {
            for b in a + 1..m {
                let at = |d: &crate::study::front::GroupDesign, k: usize| {
                    d.objectives
                        .get(&f.objectives[k].name)
                        .copied()
                        .unwrap_or(f64::NAN)
                };
                let mut c = Chart::new(
                    format!(
                        "Front of each group: {} against {}",
                        f.objectives[b].name, f.objectives[a].name
                    ),
                    label(f, a),
                    label(f, b),
                    f.groups
                        .iter()
                        .map(|g| Series {
                            label: format!("{} ({})", g.name, g.pareto.len()),
                            x: g.pareto.iter().map(|d| at(d, a)).collect(),
                            y: g.pareto.iter().map(|d| at(d, b)).collect(),
                            markers: false,
                        })
                        .collect(),
                );
                c.points_only = true;
                charts.push(c);
            }
        }
        plot::draw(&dir.join("groups.svg"), &charts)?;
        files.push(dir.join("groups.svg"));
    }
    let hv = Chart::new(
        "Hypervolume of each run's feasible non-dominated set",
        "evaluations",
        "hypervolume",
        f.hypervolume
            .runs
            .iter()
            .map(|r| Series {
                label: r.run.clone(),
                x: (1..=r.per_evaluation.len()).map(|i| i as f64).collect(),
                y: r.per_evaluation.clone(),
                markers: false,
            })
            .collect(),
    );
    plot::draw(&dir.join("hypervolume.svg"), &[hv])?;
    files.push(dir.join("hypervolume.svg"));
    Ok(files)
}

/// The report section.
pub(super) fn pareto_md(s: &mut String, res: &OptimiseResults) {
    let Some(f) = &res.front else {
        return;
    };
    let hv = &f.hypervolume;
    s.push_str("\n## Pareto front\n\nOnly designs that satisfy every constraint at their own equilibria and sweeps enter the front.\n\n| objective | measure | load case | sense | reference truck | hypervolume reference point |\n|---|---|---|---|---|---|\n");
    for o in &f.objectives {
        let measure = crate::objective::Measure::ALL
            .iter()
            .find(|(_, m)| *m == o.measure)
            .map_or("", |(n, _)| n);
        let _ = writeln!(
            s,
            "| {} | `{measure}` | {} | {} | {:.4} | {:.4} |",
            o.name,
            o.load_case
                .as_deref()
                .unwrap_or("laden raised (rated load, 3.0 m)"),
            if o.sense == Sense::Min { "min" } else { "max" },
            hv.reference_truck.get(&o.name).copied().unwrap_or(f64::NAN),
            hv.reference_point.get(&o.name).copied().unwrap_or(f64::NAN)
        );
    }
    let _ = writeln!(
        s,
        "\nReference point: {}. Hypervolume of the study's front: **{:.6}** ({} designs).\n",
        hv.reference_rule,
        hv.value,
        f.pareto.len()
    );
    s.push_str("| run | hypervolume of its own front | evaluations |\n|---|---|---|\n");
    for r in &hv.runs {
        let _ = writeln!(
            s,
            "| {} | {:.6} | {} |",
            r.run,
            r.final_value,
            r.per_evaluation.len()
        );
    }
    match &f.knee {
        Some(k) => {
            let _ = writeln!(
                s,
                "\nRecommended compromise (knee): **{}**. Rule: {}.\n",
                k.name, k.rule
            );
        }
        None => s.push_str("\nNo feasible design: no front and no knee.\n\n"),
    }
    let mut head = "| design | knee |".to_string();
    let mut rule = "|---|---|".to_string();
    for o in &f.objectives {
        let _ = write!(head, " {} |", o.name);
        rule.push_str("---|");
    }
    let _ = writeln!(
        s,
        "{head} front law | rear law | damping front / rear (N s/m) | tire file |\n{rule}---|---|---|---|"
    );
    for d in &f.pareto {
        let _ = write!(
            s,
            "| {} | {} |",
            d.name,
            if d.knee { "**yes**" } else { "" }
        );
        for o in &f.objectives {
            let _ = write!(
                s,
                " {:.4} |",
                d.objectives.get(&o.name).copied().unwrap_or(f64::NAN)
            );
        }
        let _ = writeln!(
            s,
            " {} | {} | {:.0} / {:.0} | [{}]({}) |",
            law_text(&d.design.front_cm),
            law_text(&d.design.rear_cm),
            d.design.front_damping_n_s_per_m,
            d.design.rear_damping_n_s_per_m,
            d.tire_file,
            d.tire_file
        );
    }
    s.push_str("\n![Pareto front](pareto.svg)\n\n![hypervolume](hypervolume.svg)\n");
    groups_md(s, f);
}

/// The fronts per group: sizes, hypervolumes (the study's reference point), ideal points and
/// cross-domination, then each group's front.
fn groups_md(s: &mut String, f: &Front) {
    if f.groups.is_empty() {
        return;
    }
    s.push_str("\n## Fronts per group\n\nEach group's front is the non-dominated set of the feasible evaluations of its runs; its hypervolume uses the study's reference point. \"Dominates\" counts the designs of another group's front that some design of this front dominates.\n\n");
    let mut head =
        "| group | runs | feasible evaluations | front | on the study's front | hypervolume |"
            .to_string();
    let mut rule = "|---|---|---|---|---|---|".to_string();
    for o in &f.objectives {
        let _ = write!(head, " best {} |", o.name);
        rule.push_str("---|");
    }
    let _ = writeln!(s, "{head} dominates |\n{rule}---|");
    for g in &f.groups {
        let _ = write!(
            s,
            "| {} | {} | {} | {} | {} | {:.6} |",
            g.name,
            g.runs.join(", "),
            g.feasible_evaluations,
            g.pareto.len(),
            g.in_study_front,
            g.hypervolume
        );
        for o in &f.objectives {
            match g.ideal.get(&o.name) {
                Some(v) => {
                    let _ = write!(s, " {v:.4} |");
                }
                None => s.push_str(" – |"),
            }
        }
        let dom: Vec<String> = g
            .dominates
            .iter()
            .map(|d| format!("{} of {} {}", d.count, d.of, d.group))
            .collect();
        let _ = writeln!(s, " {} |", dom.join("; "));
    }
    s.push_str("\n![fronts per group](groups.svg)\n");
    for g in &f.groups {
        let _ = writeln!(s, "\n### Front of group {}\n", g.name);
        let mut head = "| design |".to_string();
        let mut rule = "|---|".to_string();
        for o in &f.objectives {
            let _ = write!(head, " {} |", o.name);
            rule.push_str("---|");
        }
        let _ = writeln!(
            s,
            "{head} on the study's front | tire file |\n{rule}---|---|"
        );
        for d in &g.pareto {
            let _ = write!(s, "| {} |", d.name);
            for o in &f.objectives {
                let _ = write!(
                    s,
                    " {:.4} |",
                    d.objectives.get(&o.name).copied().unwrap_or(f64::NAN)
                );
            }
            let _ = writeln!(
                s,
                " {} | [{}]({}) |",
                if d.in_study_front { "yes" } else { "" },
                d.tire_file,
                d.tire_file
            );
        }
    }
}
