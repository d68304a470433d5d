//! The operating envelope section of an optimisation report (docs/model.md#payload,
//! docs/model.md#stability).

use std::fmt::Write as _;

/// The operating envelope of each recommended law: unladen and laden comfort, the
/// certified range, and every constraint with its margin and whether it is active.
pub(super) fn envelope_md(s: &mut String, res: &crate::study::optimise::OptimiseResults) {
    let rf = &res.reference;
    let laden_ref = rf
        .laden_mean_gamma_rms_ms2
        .map_or("–".into(), |v| format!("{v:.4}"));
    let _ = writeln!(
        s,
        "\n## Operating envelope\n\nLaden: {} kg in the travel position (docs/model.md#payload). Reference `{}`: mean γRMS {:.4} m/s² unladen, {} laden.\n",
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
        "Stability (docs/model.md#stability) (rated load, raised 3.0 m) of the reference: lateral tip unladen / laden raised / lateral lift laden raised {} forward tip laden travel / raised (°).\n",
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
