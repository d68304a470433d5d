//! `study`, `merge` and `sensitivity`: requests and printing.

use tirelab::app::sensitivity::{self as app_sa, SensitivityOutcome, SensitivityRequest};
use tirelab::app::study::{self as app_study, ShardArg, ShardRequest, StudyOutcome, StudyRequest};
use tirelab::console;
use tirelab::error::{Error, InputError};
use tirelab::limits;
use tirelab::sensitivity::{self, parse_count, Method};
use tirelab::shard::Target;

use super::args::{threads_only, MergeArgs, ReportArgs, SensitivityArgs, StudyArgs, FRONT};
use super::warn;

fn shard_request(shard: &Option<String>, count: Option<usize>) -> ShardRequest {
    ShardRequest {
        shard: shard.clone().map(ShardArg::Text),
        shard_count: count.map(|c| c.min(i64::MAX as usize) as i64),
    }
}

pub fn study(a: StudyArgs) -> Result<(), Error> {
    if let Some(dir) = &a.list {
        let mut text = String::new();
        for (path, s) in app_study::list(dir)? {
            text += &match s {
                Ok(s) => format!(
                    "{:<40} {:<45} {}\n",
                    path.display(),
                    s.summary(),
                    s.description().lines().next().unwrap_or("")
                ),
                Err(e) => format!("{:<40} invalid: {e}\n", path.display()),
            };
        }
        return console::out(&text);
    }
    let file = a.file.clone().expect("clap requires FILE unless --list");
    let req = StudyRequest {
        front: FRONT,
        file: file.clone(),
        out: a.out.clone(),
        check: a.check,
        resume: a.resume,
        shard: shard_request(&a.shard, a.shard_count),
        numerics: a.num.numerics(),
        progress: !a.quiet,
    };
    let mut warnings = vec![];
    let out = app_study::study(&req, &mut warnings);
    warn(&warnings);
    console::out(&study_text(&file, out?))
}

/// What a study outcome prints.
fn study_text(file: &std::path::Path, out: StudyOutcome) -> String {
    let mut text = String::new();
    match out {
        StudyOutcome::Checked { study, shard } => {
            let part = shard.map_or(String::new(), |(s, mine, all)| {
                format!("; shard {s}: {mine} of {all} items")
            });
            text += &format!(
                "{}: valid: study {}, {}{part}\n",
                file.display(),
                study.name(),
                study.summary()
            );
        }
        StudyOutcome::Parametric {
            study,
            results: res,
            files,
            dir,
        } => {
            let agree = res.statements.iter().filter(|s| s.agrees).count();
            text += &format!(
                "study {}: {} runs in {:.3} s on {} threads; {} files in {}\n",
                study.name,
                res.runs,
                res.timing.wall_time_s,
                res.timing.threads,
                files.len(),
                dir.display()
            );
            if !res.statements.is_empty() {
                text += &format!(
                    "  {agree} of {} statements of the report agree (see report.md)\n",
                    res.statements.len()
                );
            }
        }
        StudyOutcome::Optimise {
            results: res,
            files,
            dir,
            ..
        } => {
            text += &format!(
                "study {}: {} optimisation runs in {:.2} s on {} threads; {} files in {}\n",
                res.study,
                res.runs.len(),
                res.timing.wall_time_s,
                res.timing.threads,
                files.len(),
                dir.display()
            );
            for r in &res.recommended {
                let day = r
                    .shift
                    .as_ref()
                    .map_or(String::new(), |f| format!(", A(8) {:.4} m/s²", f.a8_ms2));
                let seat = r
                    .seat_file
                    .as_ref()
                    .map_or(String::new(), |f| format!(" and {}", dir.join(f).display()));
                let from = r
                    .design_from
                    .as_ref()
                    .map_or(String::new(), |f| format!(" ({f}'s design)"));
                text += &format!(
                    "  {:<28} mean γRMS {:.4} m/s² ({:+.1} % vs {}){day}, {} evaluations{from} -> {}{seat}\n",
                    r.name,
                    r.mean_gamma_rms_ms2,
                    -r.improvement * 100.0,
                    res.reference.name,
                    r.evaluations,
                    dir.join(&r.tire_file).display()
                );
            }
            // A robust run without a feasible design of its own may recommend another run's.
            let recommends = |n: &str| res.recommended.iter().any(|r| r.name == n);
            for r in res
                .runs
                .iter()
                .filter(|r| r.feasible_evaluations == 0 && !recommends(&r.name))
            {
                text += &format!(
                    "  {:<28} no feasible design in {} evaluations: nothing recommended\n",
                    r.name, r.evaluations
                );
            }
            if let Some(c) = &res.robust_comparison {
                text += &format!("  {}\n", c.verdict);
            }
        }
        StudyOutcome::Shift {
            results: res,
            files,
            dir,
        } => {
            let h = tirelab::exposure::DailyExposure::hours_text;
            text += &format!(
                "study {}: {} designs in {:.2} s on {} threads (seat {}); {} files in {}\n",
                res.study,
                res.shift.designs.len(),
                res.timing.wall_time_s,
                res.timing.threads,
                res.seat,
                files.len(),
                dir.display()
            );
            let width = res
                .shift
                .designs
                .iter()
                .map(|d| d.name.chars().count())
                .max()
                .unwrap_or(0);
            for d in &res.shift.designs {
                let x = &d.dose;
                let seat = d
                    .seat
                    .as_ref()
                    .map_or(String::new(), |s| format!(" (its own seat {s})"));
                let shares: Vec<String> = x
                    .segments
                    .iter()
                    .map(|g| format!("{} {:.0} %", g.name, 100.0 * g.share))
                    .collect();
                text += &format!(
                    "  {:<width$} A(8) {:.3} m/s², VDV {:.2} m/s^1.75, hours to action {} / limit {}; shares: {}{seat}\n",
                    d.name,
                    x.a8_ms2,
                    x.vdv_day_ms175,
                    h(x.hours_to_action_h),
                    h(x.hours_to_limit_h),
                    shares.join(", ")
                );
            }
            let r = &res.ranking;
            text += &format!(
                "  obstacle criterion and daily dose rank the designs {} (Kendall τ {:.2}){}\n",
                if r.same_order { "alike" } else { "differently" },
                r.kendall_tau,
                if r.left_out.is_empty() {
                    String::new()
                } else {
                    format!("; left out, with their own seat: {}", r.left_out.join(", "))
                }
            );
        }
        StudyOutcome::Shard {
            target,
            run: r,
            from,
            ..
        } => {
            let what = match *target {
                Target::Study { .. } => "study",
                Target::Sensitivity(_) => "sensitivity of study",
            };
            text += &format!(
                "{what} {} shard {} (from {from}): {} of {} items; {} run, {} skipped (journaled before) in {:.3} s; journal {}\n",
                target.name(),
                r.shard,
                r.assigned,
                r.total,
                r.ran,
                r.skipped,
                r.wall_time_s,
                r.journal.display()
            );
        }
    }
    text
}

pub fn merge(a: MergeArgs) -> Result<(), Error> {
    let m = app_study::merge(&a.dirs, &a.out)?;
    // A sensitivity analysis prints its table, as unsharded.
    let table = m
        .sensitivity
        .as_ref()
        .map_or(String::new(), |r| sensitivity::output::to_text(r));
    let what = if m.sensitivity.is_some() {
        "sensitivity of study"
    } else {
        "study"
    };
    console::out(&format!(
        "{table}{what} {}: merged {} shards, {} items in {:.3} s; {} files in {}\n",
        m.study,
        m.shards,
        m.items,
        m.wall_time_s,
        m.files.len(),
        a.out.display()
    ))
}

pub fn report(a: ReportArgs) -> Result<(), Error> {
    let page = tirelab::app::report::report(FRONT, &a.dir)?;
    console::out(&format!("wrote {}\n", page.display()))
}

pub fn sensitivity(a: SensitivityArgs) -> Result<(), Error> {
    let cl = |e: InputError| Error::from(e.in_source("command line"));
    // The counts are read as text so that `-1` or `1.5` gets the range in its message.
    let count = |flag: &str, text: &str, l: &limits::Limit| -> Result<i64, Error> {
        parse_count(flag, text, l).map(|n| n as i64).map_err(cl)
    };
    let json = match a.format.as_str() {
        "text" => false,
        "json" => true,
        other => {
            return Err(cl(InputError::new(
                "--format",
                other,
                "expected text or json",
            )))
        }
    };
    let radius = match &a.radius {
        None => None,
        Some(t) => Some(t.trim().parse::<f64>().map_err(|_| {
            cl(InputError::new(
                "--radius",
                t,
                format!("not a number: {}", limits::SENSITIVITY_RADIUS.expected()),
            ))
        })?),
    };
    let req = SensitivityRequest {
        front: FRONT,
        file: a.file.clone(),
        method: Method::parse("--method", &a.method).map_err(cl)?,
        samples: count("--samples", &a.samples, &limits::SENSITIVITY_SAMPLES)?,
        seed: count("--seed", &a.seed, &limits::SENSITIVITY_SEED)?,
        bootstrap: count("--bootstrap", &a.bootstrap, &limits::SENSITIVITY_BOOTSTRAP)?,
        trajectories: count(
            "--trajectories",
            &a.trajectories,
            &limits::MORRIS_TRAJECTORIES,
        )?,
        levels: count("--levels", &a.levels, &limits::MORRIS_LEVELS)?,
        around: a.around.clone(),
        radius,
        run: a.run.clone(),
        out: a.out.clone(),
        shard: shard_request(&a.shard, a.shard_count),
        numerics: threads_only(a.threads),
        progress: !a.quiet,
    };
    if json && req.shard.resolve(FRONT, &mut vec![])?.is_some() {
        return Err(cl(InputError::new(
            "--format",
            "json",
            "a shard writes only its journal, not sensitivity.json: merge the shards (tirelab merge DIR... --out DIR)",
        )));
    }
    let mut warnings = vec![];
    let out = app_sa::sensitivity(&req, &mut warnings);
    warn(&warnings);
    match out? {
        SensitivityOutcome::Shard(s) => console::out(&study_text(&a.file, s)),
        SensitivityOutcome::Report {
            report,
            files,
            dir,
            wall_time_s,
            threads,
        } => {
            let mut text = if json {
                sensitivity::output::to_json(&report)
            } else {
                sensitivity::output::to_text(&report)
            };
            if !json {
                text += &format!(
                    "{} evaluations in {:.2} s on {} threads; {} files in {}\n",
                    report.evaluations,
                    wall_time_s,
                    threads,
                    files.len(),
                    dir.display()
                );
            }
            console::out(&text)
        }
    }
}
