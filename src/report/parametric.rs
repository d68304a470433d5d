//! Parametric studies: `results.json`, the CSV tables, the figures and `report.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{law_text, put};
use crate::error::Error;
use crate::plot::{self, Chart, Series};
use crate::study::run::{ConfigResult, StudyResults};
use crate::study::{Figure, FigureKind, Study};
use crate::vehicle::Wheel;

/// The JSON of a study's results.
pub fn results_json(res: &StudyResults) -> String {
    serde_json::to_string_pretty(res).expect("serialisable") + "\n"
}

/// Write every output of a study into `dir` (created if needed); returns the files written.
pub fn write_study(study: &Study, res: &StudyResults, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::fsutil::ensure_dir(dir)?;
    let mut files = vec![];
    put(dir, &mut files, "results.json", &results_json(res))?;
    put(dir, &mut files, "gamma_rms.csv", &runs_csv(res))?;
    put(dir, &mut files, "summary.csv", &summary_csv(res))?;
    let mut figure_files = vec![];
    for f in &study.figures {
        let name = format!("{}.svg", file_stem(&f.id));
        let path = dir.join(&name);
        plot::draw(&path, &figure_charts(f, study, res))?;
        figure_files.push(name);
    }
    put(
        dir,
        &mut files,
        "report.md",
        &report_md(study, res, &figure_files),
    )?;
    for f in figure_files {
        files.push(dir.join(f));
    }
    // Last: the page reads the results just written.
    files.push(super::html::write_page(dir)?);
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
