//! Optimisation studies: `results.json` with the recommended designs, their tire files, the
//! convergence, γRMS and law figures, and `report.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::envelope::envelope_md;
use super::{law_text, write_file};
use crate::error::Error;
use crate::plot::{self, Chart, Series};

/// Write every output of an optimisation study into `dir`: `results.json` (with
/// `"recommended"`), the exported tire sets under `tires/`, the convergence plot, γRMS of the
/// optima against the reference truck, their load curves, and `report.md`.
pub fn write_optimise(
    res: &crate::study::optimise::OptimiseResults,
    tires: &[(String, crate::study::optimise::Export)],
    dir: &Path,
) -> Result<Vec<PathBuf>, Error> {
    crate::fsutil::ensure_dir(&dir.join("tires"))?;
    let mut files = vec![];
    for (rel, file) in tires {
        let p = dir.join(rel);
        if let Some(parent) = p.parent() {
            crate::fsutil::ensure_dir(parent)?;
        }
        write_file(&p, &file.to_toml())?;
        files.push(p);
    }
    // A rerun's front replaces the previous one: Pareto tire and seat files it no longer has go.
    for folder in ["tires", "seats"] {
        if let Ok(old) = std::fs::read_dir(dir.join(folder).join("pareto")) {
            for e in old.flatten() {
                let p = e.path();
                if p.extension().is_some_and(|x| x == "toml") && !files.contains(&p) {
                    std::fs::remove_file(&p).map_err(|err| Error::write(&p, err))?;
                }
            }
        }
    }
    let json = serde_json::to_string_pretty(res).expect("serialisable") + "\n";
    write_file(&dir.join("results.json"), &json)?;
    files.push(dir.join("results.json"));
    // Convergence: best objective against evaluations, one line per run.
    let conv = Chart::new(
        "Best objective against evaluations",
        "evaluations",
        "best objective (m/s²)",
        res.runs
            .iter()
            .map(|r| {
                let pts: Vec<(f64, f64)> = r
                    .best_so_far
                    .iter()
                    .enumerate()
                    .filter_map(|(i, b)| b.map(|b| ((i + 1) as f64, b)))
                    .collect();
                Series {
                    label: r.name.clone(),
                    x: pts.iter().map(|p| p.0).collect(),
                    y: pts.iter().map(|p| p.1).collect(),
                    markers: false,
                }
            })
            .collect(),
    );
    plot::draw(&dir.join("convergence.svg"), &[conv])?;
    files.push(dir.join("convergence.svg"));
    let mut series = vec![Series {
        label: format!(
            "{} (reference, mean {:.3})",
            res.reference.name, res.reference.mean_gamma_rms_ms2
        ),
        x: res.reference.speeds_kmh.clone(),
        y: res.reference.gamma_rms_ms2.clone(),
        markers: true,
    }];
    for r in &res.recommended {
        series.push(Series {
            label: format!("{} (mean {:.3})", r.name, r.mean_gamma_rms_ms2),
            x: r.speeds_kmh.clone(),
            y: r.gamma_rms_ms2.clone(),
            markers: true,
        });
    }
    plot::draw(
        &dir.join("gamma_vs_speed.svg"),
        &[Chart::new(
            "γRMS of the recommended designs and of the reference truck",
            "speed (km/h)",
            "γRMS (m/s²)",
            series,
        )],
    )?;
    files.push(dir.join("gamma_vs_speed.svg"));
    let z: Vec<f64> = (0..=200).map(|i| 4.0 * i as f64 / 200.0).collect();
    let mut laws = vec![];
    for r in &res.recommended {
        for (axle, c) in [("front", r.design.front_cm), ("rear", r.design.rear_cm)] {
            laws.push(Series {
                label: format!("{} {axle}", r.name),
                x: z.clone(),
                y: z.iter()
                    .map(|&v| c[0] * v + c[1] * v * v + c[2] * v * v * v)
                    .collect(),
                markers: false,
            });
        }
    }
    plot::draw(
        &dir.join("laws.svg"),
        &[Chart::new(
            "Recommended load/deflection laws",
            "deflection z (cm)",
            "load F (N)",
            laws,
        )],
    )?;
    files.push(dir.join("laws.svg"));
    files.extend(super::pareto::write_figures(res, dir)?);
    write_file(&dir.join("report.md"), &optimise_md(res))?;
    files.push(dir.join("report.md"));
    // Last: the page reads the results and journals just written.
    files.push(super::html::write_page(dir)?);
    Ok(files)
}

fn optimise_md(res: &crate::study::optimise::OptimiseResults) -> String {
    let mut s = format!("# Optimisation study `{}`\n\n", res.study);
    let intro = res.description.split("\n---\n").next().unwrap_or("").trim();
    if !intro.is_empty() {
        let _ = writeln!(s, "{intro}\n");
    }
    let _ = writeln!(
        s,
        "Run by tirelab {} (git {}). Reference truck: `{}`, mean γRMS {:.4} m/s², EN 13059 a_w {:.4} m/s². \
         Every candidate was projected onto the feasible set (Clarabel) before it was simulated. \
         Every number is in `results.json`; each run's evaluations are in `journals/`.\n",
        res.tirelab_version, res.git_revision, res.reference.name, res.reference.mean_gamma_rms_ms2, res.reference.en13059.aw_ms2
    );
    s.push_str("## Recommended tire laws\n\nz in cm, F in N; stiffness in N/cm. The tire files are accepted by `tirelab sweep --tire FILE`.\n\n");
    s.push_str("| run | front law | rear law | damping front / rear (N s/m) | static deflection FL/FR/RL/RR (cm) | static stiffness FL/RL (N/cm) | min k on range front / rear (N/cm) | feasible | objective | mean γRMS | vs reference | EN 13059 a_w | tire file |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &res.recommended {
        let c = &r.certificate;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.0} / {:.0} | {:.2} / {:.2} / {:.2} / {:.2} | {:.0} / {:.0} | {:.0} / {:.0} | {} | {:.4} | {:.4} | {:+.1} % | {:.3} | [{}]({}) |",
            r.name,
            law_text(&r.design.front_cm),
            law_text(&r.design.rear_cm),
            r.design.front_damping_n_s_per_m,
            r.design.rear_damping_n_s_per_m,
            c.static_deflection_cm[0],
            c.static_deflection_cm[1],
            c.static_deflection_cm[2],
            c.static_deflection_cm[3],
            c.static_stiffness_n_per_cm[0],
            c.static_stiffness_n_per_cm[2],
            c.min_stiffness_n_per_cm[0],
            c.min_stiffness_n_per_cm[1],
            if c.feasible { "yes" } else { "**no**" },
            r.objective,
            r.mean_gamma_rms_ms2,
            -r.improvement * 100.0,
            r.en13059.aw_ms2,
            r.tire_file,
            r.tire_file
        );
    }
    shift_md(&mut s, res);
    envelope_md(&mut s, res);
    robust_md(&mut s, res);
    super::pareto::pareto_md(&mut s, res);
    s.push_str("\n![γRMS](gamma_vs_speed.svg)\n\n![laws](laws.svg)\n\n## Runs\n\n");
    s.push_str("| run | optimiser | seed | family | split | variables | evaluations | best objective | mean projection distance | stability floor active | deflection limit active | wall (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &res.runs {
        let rec = res.recommended.iter().find(|x| x.name == r.name);
        let act = |v: Option<bool>| {
            v.map_or("–".to_string(), |b| {
                if b {
                    "yes".into()
                } else {
                    "no".into()
                }
            })
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:?} | {:?} | {} | {} | {} | {:.4} | {} | {} | {:.2} |",
            r.name,
            r.optimiser,
            r.seed,
            r.family,
            r.split,
            r.variables.len(),
            r.evaluations,
            r.best_objective.map_or("–".into(), |b| format!("{b:.4}")),
            r.mean_projection_distance,
            act(rec.and_then(|x| x.certificate.stability_floor_active)),
            act(rec.and_then(|x| x.certificate.deflection_limit_active)),
            r.wall_time_s
        );
    }
    for r in res.runs.iter().filter(|r| r.feasible_evaluations == 0) {
        let _ = writeln!(
            s,
            "\nRun `{}` found no feasible design in {} evaluations (smallest total violation {}): nothing is recommended.",
            r.name,
            r.evaluations,
            r.best_violation.map_or("–".into(), |v| format!("{v:.4}"))
        );
    }
    s.push_str("\n![convergence](convergence.svg)\n");
    if let Some((_, notes)) = res.description.split_once("\n---\n") {
        let _ = writeln!(s, "\n## Notes\n\n{}", notes.trim());
    }
    s
}

/// The robust figures of each recommended design under the study's `[problem.robust]`
/// conditions: nominal, mean and quantile of the objective, and what the design
/// loses from nominal to the quantile.
fn robust_md(s: &mut String, res: &crate::study::optimise::OptimiseResults) {
    use std::fmt::Write;
    let rows: Vec<_> = res
        .recommended
        .iter()
        .filter_map(|r| r.robust.as_ref().map(|st| (r, st)))
        .collect();
    let Some((_, first)) = rows.first() else {
        return;
    };
    let _ = writeln!(
        s,
        "\n## Under uncertain conditions\n\nEach design re-simulated under the study's fixed sample of {} conditions (`[problem.robust]`: manufacturing tolerances, payload); objective values in the study's units.\n",
        first.samples.len()
    );
    let _ = writeln!(
        s,
        "| run | design | nominal | mean | {q:.0} % quantile | worst | quantile vs nominal |\n|---|---|---|---|---|---|---|",
        q = first.quantile * 100.0
    );
    for (r, st) in rows {
        let worst = st.samples.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {:+.2} % |",
            r.name,
            r.design_from
                .as_ref()
                .map_or("its own search's".to_string(), |f| format!("{f}'s")),
            st.nominal,
            st.mean,
            st.quantile_value,
            worst,
            (st.quantile_value / st.nominal - 1.0) * 100.0
        );
    }
    let Some(c) = &res.robust_comparison else {
        return;
    };
    let _ = writeln!(
        s,
        "\nA robust run recommends the best design on its sample {} among its own search's and every other run's recommendation put through the same sample, the nominal optima included.\n\n| run | seed | objective | own search's design | recommended |\n|---|---|---|---|---|",
        c.statistic
    );
    let v = |x: Option<f64>| x.map_or("none feasible".to_string(), |x| format!("{x:.4}"));
    for r in &c.runs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {}{} |",
            r.name,
            r.seed,
            if r.robust_objective {
                "robust"
            } else {
                "nominal"
            },
            v(r.own_value),
            v(r.recommended_value),
            r.design_from
                .as_ref()
                .map_or(String::new(), |f| format!(" ({f}'s)"))
        );
    }
    let _ = writeln!(s, "\n{}", c.verdict);
}

/// The day of the reference and of each recommended design on the study's shift, when it has one.
fn shift_md(s: &mut String, res: &crate::study::optimise::OptimiseResults) {
    let Some(rf) = &res.reference.shift else {
        return;
    };
    let h = crate::exposure::DailyExposure::hours_text;
    s.push_str("\n## The driver's day (`[problem.shift]`, docs/model.md#shift)\n\nAt the seat surface, vertical axis. A shift objective's value above is A(8), the daily VDV, or the hours to the action value negated (minimised).\n\n| truck | A(8) (m/s²) | VDV (m/s^1.75) | hours to action | hours to limit |\n|---|---|---|---|---|\n");
    let row = |s: &mut String, name: &str, f: &crate::objective::ShiftFigures| {
        let _ = writeln!(
            s,
            "| {name} | {:.4} | {:.3} | {} | {} |",
            f.a8_ms2,
            f.vdv_day_ms175,
            h(f.hours_to_action_h),
            h(f.hours_to_limit_h)
        );
    };
    row(s, &format!("{} (reference)", res.reference.name), rf);
    for r in &res.recommended {
        if let Some(f) = &r.shift {
            row(s, &r.name, f);
        }
    }
    for r in &res.recommended {
        if let Some(file) = &r.seat_file {
            let _ = writeln!(
                s,
                "\n`{}` tunes the seat too: {} ([{file}]({file})).",
                r.name,
                seat_values_text(&r.design.seat)
            );
        }
    }
}

/// The seat parameters a design sets, with their units (`seat suspension stiffness 4000 N/m, ...`).
pub(super) fn seat_values_text(seat: &crate::design::SeatValues) -> String {
    crate::seat::SeatParameter::ALL
        .iter()
        .filter_map(|p| {
            seat.get(*p).map(|v| {
                let v = crate::limits::fmt_significant(v, 4);
                format!("{} {v} {}", p.label(), p.unit())
            })
        })
        .collect::<Vec<_>>()
        .join(", ")
}
