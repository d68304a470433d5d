//! Study reports: `results.json` (every number with its inputs and provenance), CSV tables, SVG
//! figures and a human-readable `report.md` that shows them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::plot::{self, Chart, Series};
use crate::study::run::{ConfigResult, StudyResults};
use crate::study::{Figure, FigureKind, Study};
use crate::vehicle::Wheel;

/// Every report file is written atomically: a failed rerun leaves the previous one intact.
fn write_file(path: &Path, text: &str) -> Result<(), Error> {
    crate::fsutil::write_atomic(path, text.as_bytes())
}

/// The JSON of a study's results.
pub fn results_json(res: &StudyResults) -> String {
    serde_json::to_string_pretty(res).expect("serialisable") + "\n"
}

/// Write every output of a study into `dir` (created if needed); returns the files written.
pub fn write_study(study: &Study, res: &StudyResults, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::fsutil::ensure_dir(dir)?;
    let mut files = vec![];
    let mut put = |name: &str, text: String| -> Result<(), Error> {
        let p = dir.join(name);
        write_file(&p, &text)?;
        files.push(p);
        Ok(())
    };
    put("results.json", results_json(res))?;
    put("gamma_rms.csv", runs_csv(res))?;
    put("summary.csv", summary_csv(res))?;
    let mut figure_files = vec![];
    for f in &study.figures {
        let name = format!("{}.svg", file_stem(&f.id));
        let path = dir.join(&name);
        plot::draw(&path, &figure_charts(f, study, res))?;
        figure_files.push(name);
    }
    put("report.md", report_md(study, res, &figure_files))?;
    for f in figure_files {
        files.push(dir.join(f));
    }
    Ok(files)
}

fn file_stem(id: &str) -> String {
    id.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// One row per (configuration, speed): γRMS and the max / min deflection of each wheel.
pub fn runs_csv(res: &StudyResults) -> String {
    let mut s = String::from("configuration,speed_kmh,gamma_rms_ms2");
    for w in Wheel::ALL {
        let _ = write!(s, ",max_deflection_{}_m", w.label());
    }
    for w in Wheel::ALL {
        let _ = write!(s, ",min_deflection_{}_m", w.label());
    }
    s.push('\n');
    for c in &res.configurations {
        for (i, v) in c.speeds_kmh.iter().enumerate() {
            let _ = write!(s, "{},{},{:.6}", csv_field(&c.name), v, c.gamma_rms_ms2[i]);
            for d in c.max_deflection_m[i] {
                let _ = write!(s, ",{d:.6}");
            }
            for d in c.min_deflection_m[i] {
                let _ = write!(s, ",{d:.6}");
            }
            s.push('\n');
        }
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row per configuration.
pub fn summary_csv(res: &StudyResults) -> String {
    let mut s = String::from(
        "configuration,mean_gamma_rms_ms2,max_gamma_rms_ms2,critical_speed_kmh,en13059_aw_ms2,\
         front_c1_n_per_cm,front_c2_n_per_cm2,front_c3_n_per_cm3,rear_c1_n_per_cm,rear_c2_n_per_cm2,\
         rear_c3_n_per_cm3,front_damping_n_s_per_m,rear_damping_n_s_per_m,static_deflection_FL_m,\
         static_deflection_FR_m,static_deflection_RL_m,static_deflection_RR_m\n",
    );
    for c in &res.configurations {
        let _ = write!(
            s,
            "{},{:.6},{:.6},{},{:.6}",
            csv_field(&c.name),
            c.mean_gamma_rms_ms2,
            c.max_gamma_rms_ms2,
            c.critical_speed_kmh,
            c.en13059.aw_ms2
        );
        for v in c
            .front_law_cm
            .iter()
            .chain(&c.rear_law_cm)
            .chain(&c.damping_n_s_per_m)
        {
            let _ = write!(s, ",{v}");
        }
        for d in c.equilibrium.deflections_m {
            let _ = write!(s, ",{d:.6}");
        }
        s.push('\n');
    }
    s
}

fn law_text(l: &[f64; 3]) -> String {
    let mut t = format!("{:.0} z", l[0]);
    for (c, p) in [(l[1], "z²"), (l[2], "z³")] {
        if c != 0.0 {
            let _ = write!(t, " {} {:.0} {p}", if c < 0.0 { "−" } else { "+" }, c.abs());
        }
    }
    t
}

fn figure_charts(f: &Figure, study: &Study, res: &StudyResults) -> Vec<Chart> {
    let cs: Vec<&ConfigResult> = f.variants.iter().map(|&i| &res.configurations[i]).collect();
    let names: Vec<String> = cs.iter().map(|c| c.name.clone()).collect();
    let title = format!("{} — {}", f.id, f.title);
    match f.kind {
        FigureKind::GammaVsSpeed => vec![Chart::new(
            title,
            "speed (km/h)",
            "γRMS (m/s²)",
            cs.iter()
                .map(|c| Series {
                    label: c.name.clone(),
                    x: c.speeds_kmh.clone(),
                    y: c.gamma_rms_ms2.clone(),
                    markers: true,
                })
                .collect(),
        )],
        FigureKind::MeanGamma | FigureKind::En13059 => {
            let (y, label): (Vec<f64>, &str) = if f.kind == FigureKind::MeanGamma {
                (
                    cs.iter().map(|c| c.mean_gamma_rms_ms2).collect(),
                    "mean γRMS 2–15 km/h (m/s²)",
                )
            } else {
                (
                    cs.iter().map(|c| c.en13059.aw_ms2).collect(),
                    "EN 13059 a_w at 10 km/h (m/s²)",
                )
            };
            let mut ch = Chart::new(
                title,
                "configuration",
                label,
                vec![Series {
                    label: String::new(),
                    x: (0..cs.len()).map(|i| i as f64).collect(),
                    y,
                    markers: true,
                }],
            );
            ch.x_categories = names;
            vec![ch]
        }
        FigureKind::Deflection => cs
            .iter()
            .map(|c| {
                let mut series = vec![];
                for (i, w) in Wheel::ALL.iter().enumerate() {
                    for (kind, data) in [("max", &c.max_deflection_m), ("min", &c.min_deflection_m)]
                    {
                        series.push(Series {
                            label: format!("{} {kind}", w.label()),
                            x: c.speeds_kmh.clone(),
                            y: data.iter().map(|d| d[i] * 100.0).collect(),
                            markers: true,
                        });
                    }
                }
                Chart::new(
                    format!("{} — {}: {}", f.id, f.title, c.name),
                    "speed (km/h)",
                    "dynamic deflection (cm)",
                    series,
                )
            })
            .collect(),
        FigureKind::LoadCurves => {
            let n = 200;
            let zmax = f.max_deflection_cm;
            let z: Vec<f64> = (0..=n).map(|i| zmax * i as f64 / n as f64).collect();
            let mut series = vec![];
            for (c, &ci) in cs.iter().zip(&f.variants) {
                let t = &study.configurations[ci].truck.tires;
                let curve = |law: &crate::tire::LoadLaw| {
                    z.iter().map(|&zc| law.force_n(zc * 1e-2)).collect()
                };
                let same = c.front_law_cm == c.rear_law_cm;
                series.push(Series {
                    label: if same {
                        c.name.clone()
                    } else {
                        format!("{} front", c.name)
                    },
                    x: z.clone(),
                    y: curve(&t.front.law),
                    markers: false,
                });
                if !same {
                    series.push(Series {
                        label: format!("{} rear", c.name),
                        x: z.clone(),
                        y: curve(&t.rear.law),
                        markers: false,
                    });
                }
            }
            vec![Chart::new(title, "deflection z (cm)", "load F (N)", series)]
        }
    }
}

fn figure_table(f: &Figure, res: &StudyResults) -> String {
    let cs: Vec<&ConfigResult> = f.variants.iter().map(|&i| &res.configurations[i]).collect();
    let mut s = String::new();
    match f.kind {
        FigureKind::GammaVsSpeed => {
            let _ = write!(s, "| km/h |");
            for c in &cs {
                let _ = write!(s, " {} |", c.name);
            }
            s.push('\n');
            s.push_str(&format!("|---|{}\n", "---|".repeat(cs.len())));
            let speeds = &cs[0].speeds_kmh;
            for (i, v) in speeds.iter().enumerate() {
                let _ = write!(s, "| {v} |");
                for c in &cs {
                    match c.speeds_kmh.iter().position(|x| x == v) {
                        Some(j) => {
                            let _ = write!(s, " {:.3} |", c.gamma_rms_ms2[j]);
                        }
                        None => s.push_str(" – |"),
                    }
                }
                let _ = i;
                s.push('\n');
            }
            let _ = write!(s, "| **mean** |");
            for c in &cs {
                let _ = write!(s, " **{:.3}** |", c.mean_gamma_rms_ms2);
            }
            s.push('\n');
        }
        FigureKind::MeanGamma => {
            s.push_str("| configuration | mean γRMS (m/s²) | max γRMS (m/s²) | at km/h |\n|---|---|---|---|\n");
            for c in &cs {
                let _ = writeln!(
                    s,
                    "| {} | {:.3} | {:.3} | {} |",
                    c.name, c.mean_gamma_rms_ms2, c.max_gamma_rms_ms2, c.critical_speed_kmh
                );
            }
        }
        FigureKind::En13059 => {
            s.push_str("| configuration | EN 13059 a_w (m/s²) | MTVV (m/s²) | VDV (m/s^1.75) | γRMS at 10 km/h (m/s²) |\n|---|---|---|---|---|\n");
            for c in &cs {
                let g10 = c
                    .speeds_kmh
                    .iter()
                    .position(|v| (*v - 10.0).abs() < 1e-9)
                    .map_or("–".to_string(), |i| format!("{:.3}", c.gamma_rms_ms2[i]));
                let _ = writeln!(
                    s,
                    "| {} | {:.3} | {:.3} | {:.3} | {} |",
                    c.name, c.en13059.aw_ms2, c.en13059.mtvv_ms2, c.en13059.vdv_ms175, g10
                );
            }
        }
        FigureKind::Deflection => {
            s.push_str("| configuration | km/h | max FL | max FR | max RL | max RR | min FL | min FR | min RL | min RR |\n|---|---|---|---|---|---|---|---|---|---|\n");
            for c in &cs {
                for (i, v) in c.speeds_kmh.iter().enumerate() {
                    let _ = write!(s, "| {} | {v} |", c.name);
                    for d in c.max_deflection_m[i].iter().chain(&c.min_deflection_m[i]) {
                        let _ = write!(s, " {:.2} |", d * 100.0);
                    }
                    s.push('\n');
                }
            }
            s.push_str("\n(deflections in cm: R − z, the report's \"wheel deflection\")\n");
        }
        FigureKind::LoadCurves => {
            s.push_str("| configuration | front law F(z), z in cm | rear law | static deflection front / rear (cm) | static stiffness front / rear (N/cm) |\n|---|---|---|---|---|\n");
            for c in &cs {
                let e = &c.equilibrium;
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {:.3} / {:.3} | {:.0} / {:.0} |",
                    c.name,
                    law_text(&c.front_law_cm),
                    law_text(&c.rear_law_cm),
                    0.5 * (e.deflections_m[0] + e.deflections_m[1]) * 100.0,
                    0.5 * (e.deflections_m[2] + e.deflections_m[3]) * 100.0,
                    0.5 * (e.stiffness_n_per_m[0] + e.stiffness_n_per_m[1]) * 1e-2,
                    0.5 * (e.stiffness_n_per_m[2] + e.stiffness_n_per_m[3]) * 1e-2,
                );
            }
        }
    }
    s
}

/// The human-readable report.
pub fn report_md(study: &Study, res: &StudyResults, figure_files: &[String]) -> String {
    let mut s = format!("# Study `{}`\n\n", res.study);
    let intro = res.description.split("\n---\n").next().unwrap_or("").trim();
    if !intro.is_empty() {
        let _ = writeln!(s, "{intro}\n");
    }
    let _ = writeln!(
        s,
        "Run by tirelab {} (git {}), {} simulations ({} configurations), {:?} integrator, {} Hz output, \
         γRMS with a {} Hz order-{} zero-phase low-pass and a {} s window. Study file: `{}`. \
         Every number below is in `results.json`; the tables are also in `summary.csv` and `gamma_rms.csv`.\n",
        res.tirelab_version,
        res.git_revision,
        res.runs,
        res.configurations.len(),
        res.method,
        res.sample_rate_hz,
        res.gamma.lowpass_hz,
        res.gamma.lowpass_order,
        res.gamma.window_s,
        res.study_file.as_deref().unwrap_or("-"),
    );
    s.push_str("## Configurations\n\n");
    s.push_str("| configuration | tire set | front law (z in cm) | rear law | damping front / rear (N s/m) | mean γRMS (m/s²) | critical speed (km/h) | EN 13059 a_w (m/s²) |\n|---|---|---|---|---|---|---|---|\n");
    for c in &res.configurations {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} / {} | {:.3} | {} | {:.3} |",
            c.name,
            c.tire,
            law_text(&c.front_law_cm),
            law_text(&c.rear_law_cm),
            c.damping_n_s_per_m[0],
            c.damping_n_s_per_m[1],
            c.mean_gamma_rms_ms2,
            c.critical_speed_kmh,
            c.en13059.aw_ms2
        );
    }
    s.push('\n');
    for (f, file) in study.figures.iter().zip(figure_files) {
        let _ = writeln!(s, "## {} — {}\n\n![{}]({})\n", f.id, f.title, f.id, file);
        s.push_str(&figure_table(f, res));
        s.push('\n');
    }
    if !res.statements.is_empty() {
        s.push_str("## The report's statements, checked\n\n| # | the report says | section | tirelab finds | agrees |\n|---|---|---|---|---|\n");
        for (i, st) in res.statements.iter().enumerate() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                i + 1,
                st.text,
                st.source,
                st.finding,
                if st.agrees { "yes" } else { "**no**" }
            );
        }
        let n = res.statements.iter().filter(|s| s.agrees).count();
        let _ = writeln!(s, "\n{n} of {} statements agree.", res.statements.len());
        if let Some(notes) = study_notes(study) {
            let _ = writeln!(s, "\n{notes}");
        }
    }
    s
}

/// Free-text notes a study carries in its description after a line `---` (rendered after the
/// statements): where the model and the report part ways, and why.
fn study_notes(study: &Study) -> Option<String> {
    let d = &study.raw.description;
    d.split_once("\n---\n")
        .map(|(_, notes)| notes.trim().to_string())
}

/// Write every output of an optimisation study into `dir`: `results.json` (with
/// `"recommended"`), the exported tire sets under `tires/`, the convergence plot, γRMS of the
/// optima against the reference truck, their load curves, and `report.md`.
pub fn write_optimise(
    res: &crate::study::optimise::OptimiseResults,
    tires: &[(String, crate::tire::TireSet)],
    dir: &Path,
) -> Result<Vec<PathBuf>, Error> {
    crate::fsutil::ensure_dir(&dir.join("tires"))?;
    let mut files = vec![];
    for (rel, set) in tires {
        let p = dir.join(rel);
        write_file(&p, &set.to_toml())?;
        files.push(p);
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
    write_file(&dir.join("report.md"), &optimise_md(res))?;
    files.push(dir.join("report.md"));
    Ok(files)
}

/// The operating envelope of each recommended law [issue 9]: unladen and laden comfort, the
/// certified range, and every constraint with its margin and whether it is active.
fn envelope_md(s: &mut String, res: &crate::study::optimise::OptimiseResults) {
    let rf = &res.reference;
    let laden_ref = rf
        .laden_mean_gamma_rms_ms2
        .map_or("–".into(), |v| format!("{v:.4}"));
    let _ = writeln!(
        s,
        "\n## Operating envelope\n\nLaden: {} kg in the travel position [conv §9]. Reference `{}`: mean γRMS {:.4} m/s² unladen, {} laden.\n",
        rf.laden_payload_kg, rf.name, rf.mean_gamma_rms_ms2, laden_ref
    );
    let tips = |cases: &[crate::statics::StabilityCase]| -> String {
        let get = |n: &str| cases.iter().find(|c| c.name == n);
        match (get("unladen"), get("laden-travel"), get("laden-raised")) {
            (Some(u), Some(t), Some(r)) => format!(
                "{:.2} / {:.2} / {:.2} | {:.2} / {:.2}",
                u.lateral_tip_deg,
                r.lateral_tip_deg,
                r.lateral_lift_deg,
                t.forward_tip_deg.unwrap_or(f64::NAN),
                r.forward_tip_deg.unwrap_or(f64::NAN)
            ),
            _ => "no static equilibrium | –".into(),
        }
    };
    let _ = writeln!(
        s,
        "Stability [conv §9] (rated load, raised 3.0 m) of the reference: lateral tip unladen / laden raised / lateral lift laden raised {} forward tip laden travel / raised (°).\n",
        tips(&rf.stability).replace(" | ", "; ")
    );
    s.push_str("| run | feasible | mean γRMS unladen (vs reference) | mean γRMS laden (vs reference) | lateral tip unladen / laden raised, lateral lift laden raised (°) | forward tip laden travel / raised (°) | certified range front / rear (cm) | active constraints |\n|---|---|---|---|---|---|---|---|\n");
    for r in &res.recommended {
        let active: Vec<&str> = r
            .constraints
            .iter()
            .filter(|c| c.active)
            .map(|c| c.name.as_str())
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} ({:+.1} %) | {} | {} | {:.2} / {:.2} | {} |",
            r.name,
            if r.feasible { "yes" } else { "**no**" },
            r.mean_gamma_rms_ms2,
            -r.improvement * 100.0,
            match (r.laden_mean_gamma_rms_ms2, r.laden_improvement) {
                (Some(v), Some(i)) => format!("{v:.4} ({:+.1} %)", -i * 100.0),
                (Some(v), None) => format!("{v:.4}"),
                _ => "no laden run".into(),
            },
            tips(&r.stability),
            r.certified_range_cm[0],
            r.certified_range_cm[1],
            if active.is_empty() {
                "none".into()
            } else {
                active.join(", ")
            }
        );
    }
    for r in &res.recommended {
        let _ = writeln!(
            s,
            "\n### Constraints of `{}`\n\nMargin: relative, positive when satisfied; active: margin < 1 %.\n\n| constraint | value | limit | margin | active |\n|---|---|---|---|---|",
            r.name
        );
        for c in &r.constraints {
            let _ = writeln!(
                s,
                "| {} | {:.4} | {:.4} | {:+.2} % | {} |",
                c.name,
                c.value,
                c.limit,
                c.margin * 100.0,
                if c.active { "**yes**" } else { "no" }
            );
        }
    }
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
    envelope_md(&mut s, res);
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

/// Write the discrepancy workflow's outputs: `results.json`, `report.md`, the augmented model
/// file and the plots (γRMS against speed; with traces, measured against simulated spectra).
pub fn write_discrepancy(
    set: &crate::discrepancy::measured::MeasuredSet,
    out: &crate::discrepancy::Outcome,
    dir: &Path,
    wall_time_s: f64,
) -> Result<Vec<PathBuf>, Error> {
    crate::fsutil::ensure_dir(dir)?;
    let mut files = vec![];
    let model_name = "augmented-model.toml";
    let desc = format!("base {} + {}", set.tire_source, out.verdict);
    let model_text = crate::model_file::write(
        &set.vehicle,
        &set.tires,
        &set.tire_source,
        &out.effects,
        &desc,
    );
    write_file(&dir.join(model_name), &model_text)?;
    files.push(dir.join(model_name));
    let c = &out.compare;
    let json = serde_json::json!({
        "measurement_set": set.dir.display().to_string(),
        "tirelab_version": env!("CARGO_PKG_VERSION"),
        "git_revision": crate::output::GIT_REVISION,
        "named_effect": out.named_effect,
        "second_effect": out.second_effect,
        "verdict": out.verdict,
        "indistinguishable": out.indistinguishable,
        "evidence_margin": out.evidence_margin,
        "ranking": out.ranking,
        "gap_before": out.gap_before,
        "gap_after": out.gap_after,
        "gap_before_fit": out.gap_before_fit,
        "gap_after_fit": out.gap_after_fit,
        "model_file": model_name,
        "effects": out.effects,
        "compare": c,
        "augmented_gamma_rms_ms2": out.augmented_gamma_rms_ms2,
        "base_consistent_with_noise": out.base_consistent_with_noise,
        "used_traces": out.used_traces,
        "timing": { "wall_time_s": wall_time_s, "threads": rayon::current_num_threads() },
    });
    write_file(
        &dir.join("results.json"),
        &(serde_json::to_string_pretty(&json).expect("serialisable") + "\n"),
    )?;
    files.push(dir.join("results.json"));
    let pts: Vec<(f64, f64)> = set.rows.clone();
    let chart = Chart::new(
        "γRMS: measured, base model, augmented model",
        "speed (km/h)",
        "γRMS (m/s²)",
        vec![
            Series {
                label: "measured (each run)".into(),
                x: pts.iter().map(|p| p.0).collect(),
                y: pts.iter().map(|p| p.1).collect(),
                markers: true,
            },
            Series {
                label: "base model".into(),
                x: c.speeds_kmh.clone(),
                y: c.base_gamma_rms_ms2.clone(),
                markers: false,
            },
            Series {
                label: "augmented model".into(),
                x: c.speeds_kmh.clone(),
                y: out.augmented_gamma_rms_ms2.clone(),
                markers: false,
            },
        ],
    );
    plot::draw(&dir.join("gamma_vs_speed.svg"), &[chart])?;
    files.push(dir.join("gamma_vs_speed.svg"));
    if !c.band_log_residual.is_empty() {
        let mut ch = Chart::new(
            "Mean spectral residual of the base model, ln(measured / model band RMS)",
            "band",
            "log residual (-)",
            vec![Series {
                label: String::new(),
                x: (0..c.band_log_residual.len()).map(|i| i as f64).collect(),
                y: c.band_log_residual.clone(),
                markers: true,
            }],
        );
        ch.x_categories = c
            .bands_hz
            .iter()
            .map(|(a, b)| format!("{a}–{b} Hz"))
            .collect();
        plot::draw(&dir.join("spectral_residual.svg"), &[ch])?;
        files.push(dir.join("spectral_residual.svg"));
    }
    let mut overlay_files = vec![];
    for ov in &out.overlays {
        let name = format!("trace_{}kmh.svg", ov.speed_kmh);
        let series = |label: &str, y: &Vec<f64>| Series {
            label: label.into(),
            x: ov.time_s.clone(),
            y: y.clone(),
            markers: false,
        };
        let t = Chart::new(
            format!(
                "{} km/h ({}): seat acceleration, 10 Hz low-pass, aligned on the first impact",
                ov.speed_kmh, ov.trace
            ),
            "time after the first impact (s)",
            "acceleration (m/s²)",
            vec![
                series("measured", &ov.measured_ms2),
                series("base model", &ov.base_ms2),
                series("augmented model", &ov.augmented_ms2),
            ],
        );
        let bx: Vec<f64> = (0..ov.bands_measured.len()).map(|i| i as f64).collect();
        let bs = |label: &str, y: &Vec<f64>| Series {
            label: label.into(),
            x: bx.clone(),
            y: y.clone(),
            markers: true,
        };
        let mut sp = Chart::new(
            "band RMS of the raw signal (first impact − 0.3 s to + 3 s)",
            "band",
            "band RMS (m/s²)",
            vec![
                bs("measured", &ov.bands_measured),
                bs("base model", &ov.bands_base),
                bs("augmented model", &ov.bands_augmented),
            ],
        );
        sp.x_categories = crate::discrepancy::BANDS
            .iter()
            .map(|(a, b)| format!("{a}–{b} Hz"))
            .collect();
        plot::draw(&dir.join(&name), &[t, sp])?;
        files.push(dir.join(&name));
        overlay_files.push(name);
    }
    let mut s = format!(
        "# Model discrepancy: `{}`\n\n**{}**\n\n",
        set.dir.display(),
        out.verdict
    );
    let _ = writeln!(
        s,
        "Measurement set: tire `{}`, {} rows at {} speeds, {} traces ({}); {}. Noise: relative γRMS scatter {:.2} % and log band-RMS scatter {:.3} (from repeated runs, or defaults).\n",
        set.tire_source,
        set.rows.len(),
        c.speeds_kmh.len(),
        set.traces.len(),
        if out.used_traces { "used" } else { "not used" },
        set.raw.description.replace('\n', " "),
        c.noise_rel_gamma * 100.0,
        c.noise_log_band
    );
    s.push_str("## The gap\n\n| model | held-out RMS relative error of γRMS | fitted speeds |\n|---|---|---|\n");
    let _ = writeln!(
        s,
        "| base | {:.2} % | {:.2} % |",
        out.gap_before * 100.0,
        out.gap_before_fit * 100.0
    );
    let _ = writeln!(
        s,
        "| augmented | {:.2} % | {:.2} % |\n",
        out.gap_after * 100.0,
        out.gap_after_fit * 100.0
    );
    s.push_str("![γRMS](gamma_vs_speed.svg)\n\n## Compare: base model against the measurements\n\n| km/h | measured mean γRMS | base | residual | held out |\n|---|---|---|---|---|\n");
    for i in 0..c.speeds_kmh.len() {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:+.1} % | {} |",
            c.speeds_kmh[i],
            c.measured_mean_gamma_rms_ms2[i],
            c.base_gamma_rms_ms2[i],
            c.relative_residual[i] * 100.0,
            if c.held_out[i] { "yes" } else { "" }
        );
    }
    if !c.band_log_residual.is_empty() {
        s.push_str("\nSpectral residual of the traces (mean ln of measured over base band RMS, aligned on the first impact):\n\n| band | residual |\n|---|---|\n");
        for ((a, b), r) in c.bands_hz.iter().zip(&c.band_log_residual) {
            let _ = writeln!(s, "| {a}–{b} Hz | {r:+.3} |");
        }
        s.push_str("\n![spectra](spectral_residual.svg)\n");
    }
    if let Some(p) = &c.phase_residual {
        let _ = writeln!(
            s,
            "\nTime-domain residual of the base model (RMS(measured − model) / RMS(measured), 10 Hz low-pass, aligned on the first impact), mean over traces: front-axle impact {:.2}, rear-axle impact {:.2}, free decay {:.2}.",
            p.front_impact, p.rear_impact, p.free_decay
        );
    }
    for f in &overlay_files {
        let _ = writeln!(s, "\n![{f}]({f})");
    }
    s.push_str("\n## Explain: the candidates, ranked\n\nχ² over the fitted speeds (γRMS and, with traces, band spectra); BIC = χ² + k ln n; ΔBIC against the base model.\n\n| rank | effect | parameters | χ² (n) | BIC | ΔBIC | held-out gap | evaluations |\n|---|---|---|---|---|---|---|---|\n");
    for (i, r) in out.ranking.iter().enumerate() {
        let p: Vec<String> = r
            .parameters
            .iter()
            .map(|(n, v, sd)| {
                if sd.is_finite() {
                    format!("{n} = {v:.4} ± {sd:.4}")
                } else {
                    format!("{n} = {v:.4}")
                }
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} ({}) | {:.1} | {:+.1} | {:.2} % | {} |",
            i + 1,
            r.name,
            p.join(", "),
            r.chi2_fit,
            r.n_fit,
            r.bic,
            r.delta_bic,
            r.gap_held_out * 100.0,
            r.evaluations
        );
    }
    if !out.indistinguishable.is_empty() {
        let _ = writeln!(
            s,
            "\nThe data cannot tell the winner apart from: {} (BIC within 2).",
            out.indistinguishable.join(", ")
        );
    }
    let _ = writeln!(s, "\n## Add\n\nThe augmented model (base + the named effect with the parameters refitted on every speed) is [`{model_name}`]({model_name}); every command accepts it with `--model {model_name}`.");
    write_file(&dir.join("report.md"), &s)?;
    files.push(dir.join("report.md"));
    Ok(files)
}
