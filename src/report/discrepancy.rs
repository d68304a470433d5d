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
    let mut json = serde_json::json!({
        "measurement_set": set.dir.display().to_string(),
        "tirelab_version": env!("CARGO_PKG_VERSION"),
        "git_revision": crate::output::GIT_REVISION,
        "named_effect": out.named_effect,
        "second_effect": out.second_effect,
        "verdict": out.verdict,
        "status": out.status,
        "status_reason": out.status_reason,
        "indistinguishable": out.indistinguishable,
        "evidence_margin": out.evidence_margin,
        "ranking": out.ranking,
        "selection": out.selection,
        "models": out.models,
        "generic": out.generic,
        "unexplained": out.unexplained,
        "inclusion": out.inclusion,
        "intervals": out.intervals.iter().map(|(e, p)| serde_json::json!({
            "effect": e, "name": p.name, "value": p.value, "sigma": p.sigma,
            "lo": p.lo, "hi": p.hi, "on_bound": p.on_bound, "widened": p.widened
        })).collect::<Vec<_>>(),
        "warnings": out.warnings,
        "interval_inflation": out.interval_inflation,
        "identifiability": out.identifiability,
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
        "run_speeds": out.run_speeds,
        "second_pass": out.second_pass,
        "cost": out.cost,
        "timing": {
            "wall_time_s": wall_time_s,
            "threads": rayon::current_num_threads(),
            "stages": out.stage_times.iter().map(|(stage, s)| serde_json::json!({
                "stage": stage, "wall_time_s": s
            })).collect::<Vec<_>>(),
        },
    });
    // Beside the verdict (the macro's recursion limit holds no more keys above).
    json["confidence"] = serde_json::json!(out.confidence);
    json["verdict_stability"] = serde_json::json!(out.verdict_stability);
    json["jitter"] = serde_json::json!(out.jitter);
    json["residual"] = serde_json::json!(out.residual);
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
    if let Some(p) = out.confidence {
        let _ = writeln!(
            s,
            "Confidence that the verdict is right: **{:.0} %** (for sets like the prior's, docs/guide/discrepancy.md#confidence; the decision replays in {} of {} bootstrap resamples).\n",
            100.0 * p,
            out.verdict_stability.replayed,
            out.verdict_stability.resamples
        );
    }
    if let Some(why) = &out.status_reason {
        let _ = writeln!(s, "**Doubtful verdict**: {why}.\n");
    }
    if !out.warnings.is_empty() {
        s.push_str("**Warnings** (what the fits could not settle):\n\n");
        for w in &out.warnings {
            let _ = writeln!(s, "- {w}");
        }
        s.push('\n');
    }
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
    if let Some(j) = &out.jitter {
        let scatter = match (j.gamma_scatter_nominal, j.gamma_scatter_removed) {
            (Some(a), Some(b)) => format!(
                " (γRMS scatter between runs {:.2} % at the nominal speeds, {:.2} % at the estimated ones)",
                100.0 * a,
                100.0 * b
            ),
            (Some(a), None) => format!(" (γRMS scatter between runs {:.2} %)", 100.0 * a),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "\nSpeed jitter {} before the effects were compared: {}{scatter}.",
            if j.removed { "removed" } else { "not removed" },
            j.reason,
        );
    }
    if !c.run_speeds.is_empty() {
        let k = &out.cost;
        let _ = writeln!(
            s,
            "\nRun speeds: `{}`; {}. Simulations: {} at the first pass's speeds, {} at the second pass's, {} for the speed estimates, {} other (speed slopes, the augmented model at the nominal speeds).",
            out.run_speeds.name(),
            if out.second_pass && !out.effects.0.is_empty() {
                "the named model was refitted at the speeds estimated against it (second pass)"
            } else if out.second_pass {
                "no catalogue effect named: the verdict was taken again at the speeds estimated against the base model (second pass)"
            } else {
                "no second pass (no model named, or nominal speeds): the estimates are reported only"
            },
            k.first_pass_simulations,
            k.second_pass_simulations,
            k.speed_estimate_simulations,
            k.other_simulations
        );
    }
    for f in &overlay_files {
        let _ = writeln!(s, "\n![{f}]({f})");
    }
    s.push_str("\n## Explain: the candidates, ranked\n\nEach effect alone, fitted on the fitted speeds; χ² over them (γRMS and, with traces, band spectra); BIC = χ² + k ln n; ΔBIC against the base model; BIC weight among every model fitted (below). The named effects show their values refitted jointly on every speed, with 95 % intervals. Each effect is calibrated from independent starts (CMA-ES, each polished by Levenberg–Marquardt; one more start when the best two disagree); it has converged when the best two agree within Δχ² ≤ 1 + 0.1 % of χ². A fit that stops on the calibration box's edge is refitted in the parameters' plausible range (the range `--effect` accepts).\n\n| rank | effect | parameters | χ² (n) | BIC | ΔBIC | BIC weight | held-out gap | starts χ² | converged | evaluations |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (i, r) in out.ranking.iter().enumerate() {
        let p: Vec<String> = r
            .parameters
            .iter()
            .map(|p| param_text(&r.name, p))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} ({}) | {:.1} | {:+.1} | {:.3} | {:.2} % | {} | {} | {} |",
            i + 1,
            r.name,
            p.join(", "),
            r.chi2_fit,
            r.n_fit,
            r.bic,
            r.delta_bic,
            r.bic_weight,
            r.gap_held_out * 100.0,
            r.starts_chi2
                .iter()
                .map(|v| format!("{v:.1}"))
                .collect::<Vec<_>>()
                .join(" / "),
            match r.converged {
                Some(true) => "yes",
                Some(false) => "**no**",
                None => "–",
            },
            r.evaluations
        );
    }
    for r in &out.ranking {
        if let Some(t) = &r.form {
            let _ = writeln!(
                s,
                "\n{}'s {} form (per-axle (v − 10 km/h)² terms) against its straight line: ΔBIC {:.1}, held-out χ² {:.1} → {:.1}: {}.",
                r.name,
                t.form,
                t.delta_bic,
                t.chi2_held_out_plain,
                t.chi2_held_out_flexible,
                if t.adopted {
                    "it pays and is the form fitted"
                } else {
                    "it does not pay (ΔBIC > 2 and a held-out χ² 30 % lower are needed), the straight line is kept"
                }
            );
        }
    }
    if !out.indistinguishable.is_empty() {
        let _ = writeln!(
            s,
            "\nThe data cannot tell the winner apart from: {} (BIC within 2).",
            out.indistinguishable.join(", ")
        );
    }
    s.push_str(&selection_text(out));
    s.push_str(&uncertainty_text(out));
    let _ = writeln!(s, "\n## Add\n\nThe augmented model (base + the named effects with their parameters refitted jointly on every speed; the base model alone when nothing is named or the discrepancy is unexplained) is [`{model_name}`]({model_name}); every command accepts it with `--model {model_name}`.");
    write_file(&dir.join("report.md"), &s)?;
    files.push(dir.join("report.md"));
    // Last: the page reads the results just written.
    files.push(super::html::write_page(dir)?);
    Ok(files)
}

/// One parameter of effect `effect`, marked when it sits on a limit or beyond the calibration box.
fn param_text(effect: &str, p: &crate::discrepancy::uncertainty::ParamValue) -> String {
    let outside = crate::effects::params(effect)
        .and_then(|ps| ps.iter().find(|q| q.name == p.name))
        .is_some_and(|q| !(q.lo..=q.hi).contains(&p.value));
    let bound = match (p.on_bound, p.widened, outside) {
        (true, true, _) => " (on its plausible limit)",
        (true, false, _) => " (on the box's edge)",
        (false, _, true) => " (beyond the calibration box)",
        _ => "",
    };
    if p.sigma.is_finite() {
        format!(
            "{} = {:.4} ± {:.4} [{:.4}, {:.4}]{bound}",
            p.name, p.value, p.sigma, p.lo, p.hi
        )
    } else {
        format!("{} = {:.4}{bound}", p.name, p.value)
    }
}

fn effects_text(e: &[String]) -> String {
    if e.is_empty() {
        "base".into()
    } else {
        e.join(" + ")
    }
}

/// The selection path, the generic discrepancy and (when it won) where the discrepancy lies.
fn selection_text(out: &crate::discrepancy::Outcome) -> String {
    let mut s = String::from("\n## Select: forward selection and backward check\n\nAn effect is added only if the joint refit with the chosen ones pays on the fitted speeds (ΔBIC > 10) and on the held-out speeds (χ² lower by 30 % and by more than 10); nothing is added once the model is within the noise. The backward check drops a chosen effect that no longer pays with the others in. Named effects are listed largest first (by the BIC cost of removing each).\n\n| step | from | tried | χ² fit | BIC | ΔBIC | held-out χ² | pays |\n|---|---|---|---|---|---|---|---|\n");
    for (i, st) in out.selection.iter().enumerate() {
        if st.tried.is_empty() {
            let _ = writeln!(
                s,
                "| {} {} | {} | – | | | | | {} |",
                i + 1,
                st.action,
                effects_text(&st.from),
                st.note
            );
        }
        for t in &st.tried {
            let _ = writeln!(
                s,
                "| {} {} | {} | {} | {:.1} | {:.1} | {:+.1} | {:.1} | {} |",
                i + 1,
                st.action,
                effects_text(&st.from),
                effects_text(&t.effects),
                t.chi2_fit,
                t.bic,
                t.delta_bic,
                t.chi2_held_out,
                if t.pays { "yes" } else { "no" }
            );
        }
        if !st.tried.is_empty() {
            let _ = writeln!(
                s,
                "| {} {} | {} | → {} | | | | | {} |",
                i + 1,
                st.action,
                effects_text(&st.from),
                st.chosen.as_deref().unwrap_or("nothing"),
                st.note
            );
        }
    }
    let g = &out.generic;
    let _ = writeln!(
        s,
        "\n**The generic discrepancy** (the unexplained hypothesis: ln of measured over base γRMS a Legendre polynomial of degree {} in speed{}; {} parameters): χ² {:.1} ({}), BIC {:.1}, held-out χ² {:.1}, held-out gap {:.2} %.",
        g.gamma_degree,
        g.band_degree
            .map_or(String::new(), |d| format!(", and per band one of degree {d}")),
        g.n_params,
        g.chi2_fit,
        g.n_fit,
        g.bic,
        g.chi2_held_out,
        g.gap_held_out * 100.0
    );
    if let Some(loc) = &out.unexplained {
        let _ = writeln!(
            s,
            "\n**Unexplained discrepancy.** It lies at the speeds {} km/h (base residual beyond twice the noise of a mean), in the bands {}{}. No catalogue effect is named: adding one would be a wrong name.",
            if loc.speeds_kmh.is_empty() {
                "–".to_string()
            } else {
                loc.speeds_kmh.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ")
            },
            if loc.bands_hz.is_empty() {
                "–".to_string()
            } else {
                loc.bands_hz.iter().map(|(a, b)| format!("{a}–{b} Hz")).collect::<Vec<_>>().join(", ")
            },
            loc.crossing_part
                .as_ref()
                .map_or(String::new(), |p| format!("; the largest time-domain residual is in the {p}"))
        );
    }
    s.push_str("\n**Every model fitted**, with its BIC weight exp(−BIC/2) normalised:\n\n| model | k | χ² fit | BIC | held-out χ² | held-out gap | BIC weight |\n|---|---|---|---|---|---|---|\n");
    for m in &out.models {
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} | {:.1} | {:.1} | {:.2} % | {:.3} |",
            effects_text(&m.effects),
            m.n_params,
            m.chi2_fit,
            m.bic,
            m.chi2_held_out,
            m.gap_held_out * 100.0,
            m.bic_weight
        );
    }
    s
}

/// Intervals, inclusion probabilities and identifiability.
fn uncertainty_text(out: &crate::discrepancy::Outcome) -> String {
    let mut s = String::new();
    if !out.inclusion.is_empty() {
        s.push_str("\n## Evidence: bootstrap inclusion probabilities\n\nThe fraction of resamples (each speed's runs drawn with replacement, every model refitted by a linearised step) in which the model with the effect beats the model without it by ΔBIC > 10.\n\n| effect | chosen | probability | resamples |\n|---|---|---|---|\n");
        for i in &out.inclusion {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {} |",
                i.effect,
                if i.chosen { "yes" } else { "no" },
                i.probability,
                i.resamples
            );
        }
    }
    if !out.intervals.is_empty() {
        let _ = writeln!(
            s,
            "\n## Uncertainty of the named model\n\nRefitted on every speed. σ: the cluster bootstrap over runs per speed (refitted from the best point), never below the Fisher-information σ, times √(χ²/ν) = {:.2} (1 when the fit is within the noise); interval: value ± 1.96 σ.\n\n| effect | parameter | value | σ | 95 % interval | box | on its limit |\n|---|---|---|---|---|---|---|",
            out.interval_inflation.unwrap_or(1.0)
        );
        for (e, p) in &out.intervals {
            let _ = writeln!(
                s,
                "| {e} | {} | {:.4} | {:.4} | [{:.4}, {:.4}] | {} | {} |",
                p.name,
                p.value,
                p.sigma,
                p.lo,
                p.hi,
                if p.widened {
                    "plausible range"
                } else {
                    "calibration"
                },
                if p.on_bound {
                    "**yes**: a bound, not an estimate"
                } else {
                    ""
                }
            );
        }
    }
    if let Some(id) = &out.identifiability {
        let _ = writeln!(
            s,
            "\n**Identifiability.** Condition number of the Fisher information in the normalised box: {:.3e}.",
            id.condition_number
        );
        if id.confounded.is_empty() {
            let _ = writeln!(
                s,
                "No parameter pair is correlated beyond {}.",
                crate::discrepancy::identifiability::CONFOUNDED
            );
        } else {
            s.push_str("Confounded parameter pairs (the data cannot separate them):\n\n| a | b | correlation |\n|---|---|---|\n");
            for c in &id.confounded {
                let _ = writeln!(s, "| {} | {} | {:+.3} |", c.a, c.b, c.correlation);
            }
        }
    }
    s
}

/// The traced runs' estimated speeds and alignments, a Markdown section (empty
/// without traces).
fn run_speeds_table(runs: &[crate::discrepancy::align::RunSpeed]) -> String {
    if runs.is_empty() {
        return String::new();
    }
    let mut s = String::from("\n### Run speeds and alignment\n\nEach traced run's actual speed, estimated from its trace (front- and rear-axle impacts one wheelbase apart: cross-correlation, over speeds within ±8 % of nominal, with the base model and, once a model is named, again with that model: `against`); the named model's final fit uses them where `used` says so (`--run-speeds`), else the nominal speed. Offset: the trace time of the simulation's start; check: the onset rule's offset minus it.\n\n| trace | nominal km/h | estimated km/h | ratio | against | base-model estimate km/h | used | correlation | offset (s) | check (ms) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for r in runs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.4} | {} | {:.3} | {} | {:.3} | {:.4} | {:+.1} |",
            r.trace,
            r.nominal_speed_kmh,
            if r.estimated {
                format!("{:.3}", r.speed_kmh)
            } else {
                format!("{} (not estimated: nominal kept)", r.nominal_speed_kmh)
            },
            r.speed_kmh / r.nominal_speed_kmh,
            r.against,
            r.base_model_speed_kmh,
            if r.used { "yes" } else { "no" },
            r.correlation,
            r.offset_s,
            r.onset_minus_xcorr_s * 1000.0
        );
    }
    s
}
