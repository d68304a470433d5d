//! The discrepancy workflow's outputs.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::write_file;
use crate::error::Error;
use crate::plot::{self, Chart, Series};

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
    s.push_str(&run_speeds_table(&c.run_speeds));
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

/// The traced runs' estimated speeds and alignments [issue 11 §5], a Markdown section (empty
/// without traces).
fn run_speeds_table(runs: &[crate::discrepancy::align::RunSpeed]) -> String {
    if runs.is_empty() {
        return String::new();
    }
    let mut s = String::from("\n### Run speeds and alignment\n\nEach traced run's actual speed, estimated from its trace (front- and rear-axle impacts one wheelbase apart: cross-correlation with the base model over speeds within ±8 % of nominal); the model is simulated at them where `used` says so (`--estimate-speeds`), else at the nominal speed. Offset: the trace time of the simulation's start; check: the onset rule's offset minus it.\n\n| trace | nominal km/h | estimated km/h | ratio | used | correlation | offset (s) | check (ms) |\n|---|---|---|---|---|---|---|---|\n");
    for r in runs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.4} | {} | {:.3} | {:.4} | {:+.1} |",
            r.trace,
            r.nominal_speed_kmh,
            if r.estimated {
                format!("{:.3}", r.speed_kmh)
            } else {
                format!("{} (not estimated: nominal kept)", r.nominal_speed_kmh)
            },
            r.speed_kmh / r.nominal_speed_kmh,
            if r.used { "yes" } else { "no" },
            r.correlation,
            r.offset_s,
            r.onset_minus_xcorr_s * 1000.0
        );
    }
    s
}
