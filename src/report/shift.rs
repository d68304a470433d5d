//! Shift studies: `results.json`, `shift.csv` (one row per design and segment), a bar chart of
//! each design's A(8) by segment and `report.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::put;
use crate::error::Error;
use crate::exposure::{
    DailyExposure, A8_ACTION_MS2, A8_LIMIT_MS2, VDV_ACTION_MS175, VDV_LIMIT_MS175,
};
use crate::plot::{self, BarChart, BarGroup};
use crate::study::shift::ShiftResults;

/// Write every output of a shift study into `dir`; returns the files written.
pub fn write_shift(res: &ShiftResults, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::fsutil::ensure_dir(dir)?;
    let mut files = vec![];
    let json = serde_json::to_string_pretty(res).expect("serialisable") + "\n";
    put(dir, &mut files, "results.json", &json)?;
    put(dir, &mut files, "shift.csv", &shift_csv(res))?;
    put(dir, &mut files, "report.md", &shift_md(res))?;
    let chart = dir.join("a8_by_segment.svg");
    plot::draw_bars(&chart, &a8_chart(res))?;
    files.push(chart);
    // Last: the page reads the results just written.
    files.push(super::html::write_page(dir)?);
    Ok(files)
}

/// One row per (design, segment).
pub fn shift_csv(res: &ShiftResults) -> String {
    let mut s = String::from(
        "design,segment,hours,aw_ms2,vdv_ms175,share,floor_aw_ms2,seat_factor,a8_ms2,vdv_day_ms175\n",
    );
    for d in &res.shift.designs {
        for g in &d.dose.segments {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{}",
                d.name,
                g.name,
                g.hours,
                g.aw_ms2,
                g.vdv_ms175,
                g.share,
                g.floor_aw_ms2,
                g.seat_factor,
                d.dose.a8_ms2,
                d.dose.vdv_day_ms175
            );
        }
    }
    s
}

/// Each segment's contribution to each design's A(8): `A(8) · share` stacks are not additive,
/// so the bars are each segment's own A(8) (`a_w √(T / 8 h)`), whose squares add to the day's.
fn a8_chart(res: &ShiftResults) -> BarChart {
    let segments: Vec<String> = res
        .shift
        .designs
        .first()
        .map(|d| d.dose.segments.iter().map(|g| g.name.clone()).collect())
        .unwrap_or_default();
    let mut categories = segments.clone();
    categories.push("day".into());
    BarChart {
        title: "A(8) at the seat: each segment's own and the day's".into(),
        y_label: "A(8) (m/s²)".into(),
        categories,
        groups: res
            .shift
            .designs
            .iter()
            .map(|d| BarGroup {
                label: d.name.clone(),
                values: d
                    .dose
                    .segments
                    .iter()
                    .map(|g| g.aw_ms2 * (g.hours / 8.0).sqrt())
                    .chain(std::iter::once(d.dose.a8_ms2))
                    .collect(),
                intervals: None,
            })
            .collect(),
    }
}

fn shift_md(res: &ShiftResults) -> String {
    let h = DailyExposure::hours_text;
    let mut s = format!("# Shift study `{}`\n\n", res.study);
    let intro = res.description.trim();
    if !intro.is_empty() {
        let _ = writeln!(s, "{intro}\n");
    }
    let _ = writeln!(
        s,
        "Run by tirelab {} (git {}). Seat: `{}`. Every figure is at the seat surface, vertical axis, Wk-weighted \
         (docs/model.md#shift); the Directive 2002/44/EC values are A(8) {A8_ACTION_MS2} / {A8_LIMIT_MS2} m/s² \
         (action / limit) and VDV {VDV_ACTION_MS175} / {VDV_LIMIT_MS175} m/s^1.75. Hours to a value are how long this \
         day's mix may last before reaching it. Every number is in `results.json`.\n",
        res.tirelab_version, res.git_revision, res.seat
    );
    s.push_str("## The day of each design\n\n");
    s.push_str("| design | A(8) (m/s²) | VDV (m/s^1.75) | hours to action | hours to limit | hours to VDV action | dominant segment (share of A(8)²) | A(8) at the seat base | SEAT | mean γRMS, obstacle (m/s²) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for d in &res.shift.designs {
        let x = &d.dose;
        let dom = x
            .segments
            .iter()
            .max_by(|a, b| a.share.total_cmp(&b.share))
            .map(|g| format!("{} ({:.0} %)", g.name, 100.0 * g.share))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "| {}{} | {:.3} | {:.2} | {} | {} | {} | {} | {:.3} | {:.2} | {:.3} |",
            d.name,
            d.seat
                .as_ref()
                .map_or(String::new(), |s| format!(" (seat `{s}`)")),
            x.a8_ms2,
            x.vdv_day_ms175,
            h(x.hours_to_action_h),
            h(x.hours_to_limit_h),
            h(x.hours_to_vdv_action_h),
            dom,
            x.floor_a8_ms2,
            x.seat_factor,
            d.mean_gamma_rms_ms2
        );
    }
    s.push_str("\n![A(8) by segment](a8_by_segment.svg)\n\n");
    let r = &res.ranking;
    let _ = writeln!(
        s,
        "## Do the obstacle criterion and the daily dose rank the designs alike?\n\n{}: by A(8) {}; by the \
         report's mean γRMS {}. Kendall's τ = {:.2}.{}\n",
        if r.same_order { "Yes" } else { "No" },
        r.by_a8.join(" < "),
        r.by_gamma_rms.join(" < "),
        r.kendall_tau,
        if r.left_out.is_empty() {
            String::new()
        } else {
            format!(
                " Left out of the ranking, with their own seat (the obstacle criterion is taken at the seat base and cannot see a seat): {}.",
                r.left_out.join(", ")
            )
        }
    );
    s.push_str("## Segments\n\n");
    for d in &res.shift.designs {
        let _ = writeln!(s, "### {}\n", d.name);
        s.push_str("| segment | hours | a_w (m/s²) | VDV (m/s^1.75) | share | a_w at the base | SEAT |\n|---|---|---|---|---|---|---|\n");
        for g in &d.dose.segments {
            let _ = writeln!(
                s,
                "| {} | {:.2} | {:.3} | {:.2} | {:.1} % | {:.3} | {:.2} |",
                g.name,
                g.hours,
                g.aw_ms2,
                g.vdv_ms175,
                100.0 * g.share,
                g.floor_aw_ms2,
                g.seat_factor
            );
        }
        s.push('\n');
        s.push_str("| segment | part | hours | a_w (m/s²) | VDV (m/s^1.75) | wheels in the air (s per record) |\n|---|---|---|---|---|---|\n");
        for g in &d.dose.segments {
            for v in &g.speeds {
                let air = v.air_time_s.map_or("—".into(), |a| {
                    format!("{:.3} / {:.3} / {:.3} / {:.3}", a[0], a[1], a[2], a[3])
                });
                let _ = writeln!(
                    s,
                    "| {} | floor at {} km/h | {:.2} | {:.3} | {:.2} | {air} |",
                    g.name, v.speed_kmh, v.hours, v.aw_ms2, v.vdv_ms175
                );
            }
            for e in &g.events {
                let _ = writeln!(
                    s,
                    "| {} | {} × {:.0} at {} km/h | {:.3} | {:.3} per crossing | {:.2} | — |",
                    g.name, e.name, e.count, e.speed_kmh, e.hours, e.aw_ms2, e.vdv_ms175
                );
            }
        }
        s.push('\n');
    }
    s
}
