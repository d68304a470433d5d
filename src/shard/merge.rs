//! Merging shard folders into the outputs of an unsharded run: the shards must be one study's
//! (the same fingerprint), each given once, each item journaled once by the shard it was dealt
//! to, and the study file unchanged since; then the same assembly as a whole run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::journal::{
    differs, header, read_journal, sim_difference, ItemOut, ShardJournal, SHARD_FILE,
};
use super::plan::{deal, items, Target};
use crate::error::{Error, InputError};
use crate::fsutil;
use crate::sensitivity::problem::{Evaluated, Prepared};
use crate::study::optimise::OptimiseStudy;
use crate::study::run::{JobOut, RunOptions, Timing};
use crate::study::AnyStudy;

/// What a merge wrote.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The study's name (its `name` key).
    pub study: String,
    /// `parametric`, `optimise` or `sensitivity`.
    pub kind: &'static str,
    /// The shard count N the shards were dealt with.
    pub shards: usize,
    /// Items of the whole study (or analysis), every one merged.
    pub items: usize,
    /// Every file written, under the merge's output folder.
    pub files: Vec<PathBuf>,
    /// A sensitivity analysis's report (what `sensitivity.json` holds).
    pub sensitivity: Option<Box<crate::sensitivity::problem::Report>>,
    /// Wall time of the merge itself (s): `results.json`'s `timing`
    /// (docs/guide/clusters.md#how-it-works).
    pub wall_time_s: f64,
}

/// A few keys, for an error line.
fn some_keys<'a>(keys: impl Iterator<Item = &'a String>) -> String {
    let keys: Vec<&String> = keys.collect();
    let mut s = keys
        .iter()
        .take(4)
        .map(|k| format!("'{k}'"))
        .collect::<Vec<_>>()
        .join(", ");
    if keys.len() > 4 {
        s += &format!(" and {} more", keys.len() - 4);
    }
    s
}

/// Merge the shard folders `dirs` into `out`: one study's shards (the same fingerprint), every
/// shard once, every item once; then the outputs of an unsharded run. Holds the lock of `out`
/// and of every shard folder (a shard still running is refused) for its whole length.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged, Error> {
    let t0 = Instant::now();
    if dirs.is_empty() {
        return Err(InputError::new("DIR", "", "give the shard folders to merge").into());
    }
    let same = |a: &Path, b: &Path| {
        a == b
            || std::fs::canonicalize(a)
                .ok()
                .zip(std::fs::canonicalize(b).ok())
                .is_some_and(|(x, y)| x == y)
    };
    if let Some(d) = dirs.iter().find(|d| same(d, out)) {
        return Err(InputError::new(
            "--out",
            out.display(),
            format!(
                "is the shard folder {}: merge into another folder",
                d.display()
            ),
        )
        .into());
    }
    let mut locks = vec![];
    let mut journals: Vec<(PathBuf, ShardJournal)> = vec![];
    for d in dirs {
        if let Some((other, _)) = journals.iter().find(|(o, _)| same(o, d)) {
            return Err(InputError::new(
                "DIR",
                d.display(),
                format!("given twice (as {})", other.display()),
            )
            .into());
        }
        if !d.is_dir() {
            return Err(InputError::new("DIR", d.display(), "no such folder").into());
        }
        let not_shard = || {
            InputError::new(
                "DIR",
                d.display(),
                format!(
                    "no {SHARD_FILE}: not a shard folder (tirelab study|sensitivity FILE --shard I/N --out DIR)"
                ),
            )
        };
        // Checked before the lock, which would leave its file in a folder that is not a shard's.
        if !d.join(SHARD_FILE).is_file() {
            return Err(not_shard().into());
        }
        locks.push(fsutil::lock_dir(d)?);
        let j = read_journal(d)?.ok_or_else(not_shard)?;
        journals.push((d.clone(), j));
    }
    let (d0, first) = (&journals[0].0, journals[0].1.header.clone());
    let src = |d: &Path| d.join(SHARD_FILE).display().to_string();
    let at = |d: &Path| d.display().to_string();
    // Every mismatch names both values and the folder that holds each.
    for (d, j) in &journals[1..] {
        if let Some(why) = differs(&j.header, &first, &at(d), &at(d0)) {
            return Err(InputError::new(
                "header",
                "",
                format!("not a shard of the same study as {}: {why}", src(d0)),
            )
            .in_source(src(d))
            .into());
        }
        if j.header.shard.count != first.shard.count || j.header.sim != first.sim {
            return Err(InputError::new(
                "header",
                "",
                format!(
                    "shard {} is not of the same split as {}'s shard {} ({})",
                    j.header.shard,
                    src(d0),
                    first.shard,
                    if j.header.sim != first.sim {
                        sim_difference(&j.header.sim, &first.sim, &at(d), &at(d0))
                    } else {
                        format!(
                            "another shard count: {} has {} shards, {} has {}",
                            at(d),
                            j.header.shard.count,
                            at(d0),
                            first.shard.count
                        )
                    }
                ),
            )
            .in_source(src(d))
            .into());
        }
    }
    let mut by_index: BTreeMap<usize, &Path> = BTreeMap::new();
    for (d, j) in &journals {
        if let Some(o) = by_index.insert(j.header.shard.index, d) {
            return Err(InputError::new(
                "header",
                "",
                format!(
                    "shard {} is given twice: {} holds it, {} holds it too",
                    j.header.shard,
                    d.display(),
                    o.display()
                ),
            )
            .in_source(src(d))
            .into());
        }
    }
    // The study itself, as the shards read it: it must not have changed since.
    let path = [&first.study_file, &first.study_file_absolute]
        .into_iter()
        .map(PathBuf::from)
        .find(|p| p.is_file())
        .ok_or_else(|| {
            InputError::new(
                "study_file",
                &first.study_file,
                format!(
                    "the shards' study file is gone (nor at {})",
                    first.study_file_absolute
                ),
            )
            .in_source(src(d0))
        })?;
    let study = AnyStudy::load(&path)?;
    let mut target = match (&first.sensitivity, study) {
        (None, study) => Target::Study {
            study,
            sim: first.sim,
        },
        (Some(o), AnyStudy::Optimise(s)) => Target::Sensitivity(Box::new(Prepared::new(&s, o)?)),
        (Some(_), study @ (AnyStudy::Parametric(_) | AnyStudy::Shift(_))) => {
            let kind = if matches!(study, AnyStudy::Shift(_)) {
                "shift"
            } else {
                "parametric"
            };
            return Err(InputError::new(
                "header",
                "",
                format!(
                    "{} holds a sensitivity shard (kind sensitivity), but its study file {} is now a {kind} study; rerun the shards",
                    at(d0),
                    path.display()
                ),
            )
            .in_source(src(d0))
            .into());
        }
    };
    let now = header(&target, first.shard)?;
    let now_is = format!("the study file {} now", path.display());
    if let Some(why) = differs(&first, &now, &at(d0), &now_is) {
        return Err(InputError::new(
            "header",
            "",
            format!("the study changed since the shards ran ({why}); rerun the shards"),
        )
        .in_source(src(d0))
        .into());
    }
    // Named as the shards were given it (`study_file` of results.json).
    let given = PathBuf::from(&first.study_file);
    let text = || std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e));
    match &mut target {
        Target::Study {
            study: AnyStudy::Parametric(s),
            ..
        } => s.path = Some(given),
        Target::Study {
            study: AnyStudy::Optimise(s),
            ..
        } => s.set_source(&given, &text()?),
        Target::Study {
            study: AnyStudy::Shift(s),
            ..
        } => s.path = Some(given),
        Target::Sensitivity(p) => p.study.set_source(&given, &text()?),
    }
    // Every item exactly once, each in the shard it was dealt to.
    let all = items(&target);
    let keys: Vec<String> = all.iter().map(|(k, _)| k.clone()).collect();
    let dealt = deal(&keys, first.shard.count);
    let shard_of: BTreeMap<&String, usize> = keys.iter().zip(dealt.iter().copied()).collect();
    let mut outs: BTreeMap<String, (ItemOut, &Path)> = BTreeMap::new();
    for (d, j) in &journals {
        for e in &j.entries {
            match shard_of.get(&e.key) {
                Some(&i) if i == j.header.shard.index => {}
                dealt => {
                    return Err(InputError::new(
                        "key",
                        &e.key,
                        match dealt {
                            Some(i) => format!(
                                "{} (shard {}) journals it, but it is an item of shard {i}/{}",
                                at(d),
                                j.header.shard,
                                j.header.shard.count
                            ),
                            None => format!(
                                "{} (shard {}) journals it, but the study has no such item",
                                at(d),
                                j.header.shard
                            ),
                        },
                    )
                    .in_source(src(d))
                    .into())
                }
            }
            if let Some((_, o)) = outs.insert(e.key.clone(), (e.out.clone(), d)) {
                let twice = if o == d.as_path() {
                    format!("journaled twice by {}", at(d))
                } else {
                    format!("journaled by {} and by {}", at(o), at(d))
                };
                return Err(InputError::new("key", &e.key, twice)
                    .in_source(src(d))
                    .into());
            }
        }
    }
    let missing: Vec<&String> = keys.iter().filter(|k| !outs.contains_key(*k)).collect();
    if !missing.is_empty() {
        let absent: Vec<usize> = (0..first.shard.count)
            .filter(|i| !by_index.contains_key(i))
            .collect();
        let mut why = vec![];
        if !absent.is_empty() {
            why.push(format!(
                "shard{} {} of {} not given",
                if absent.len() > 1 { "s" } else { "" },
                absent
                    .iter()
                    .map(|i| i.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                first.shard.count
            ));
        }
        for (d, j) in &journals {
            let n = missing
                .iter()
                .filter(|k| shard_of[*k] == j.header.shard.index)
                .count();
            if n > 0 {
                why.push(format!(
                    "shard {} in {} unfinished ({n} items to go: rerun it)",
                    j.header.shard,
                    d.display()
                ));
            }
        }
        return Err(InputError::new(
            "items",
            format!("{} of {} missing", missing.len(), keys.len()),
            format!("{}: {}", why.join("; "), some_keys(missing.into_iter())),
        )
        .in_source(format!("merge of {}", target.name()))
        .into());
    }
    // The merge's folder holds its outputs alone: a previous output of the same kind is
    // replaced whole, anything else refuses the merge.
    let kind = match &target {
        Target::Sensitivity(_) => fsutil::SENSITIVITY_OUTPUT,
        Target::Study { .. } => fsutil::STUDY_OUTPUT,
    };
    let (_out_lock, claim) = fsutil::lock_output(out, kind)?;
    let mut take = |k: &String| outs.remove(k).expect("every item checked present").0;
    let timing = |t0: Instant| Timing {
        wall_time_s: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    };
    let mut sensitivity = None;
    let files = match &target {
        Target::Sensitivity(p) => {
            let blocks = p.design.blocks();
            let mut parts = vec![];
            for (k, b) in keys.iter().zip(&blocks) {
                let ev = match take(k) {
                    ItemOut::Block(ev) => ev,
                    o => return Err(kind_error(k, &src(by_index[&shard_of[k]]), &o, "block")),
                };
                if ev.values.len() != b.points.len() {
                    return Err(InputError::new(
                        "key",
                        k,
                        format!(
                            "journaled with {} values, not the block's {}",
                            ev.values.len(),
                            b.points.len()
                        ),
                    )
                    .in_source(src(by_index[&shard_of[k]]))
                    .into());
                }
                parts.push(ev);
            }
            let report = p.report(&Evaluated::join(parts))?;
            let mut files = crate::sensitivity::output::write(&report, out)?;
            files.push(crate::report::write_page(out)?);
            sensitivity = Some(Box::new(report));
            files
        }
        Target::Study {
            study: AnyStudy::Parametric(s),
            ..
        } => {
            let opts = RunOptions {
                sim: first.sim,
                ..Default::default()
            };
            let jobs: Vec<JobOut> = keys
                .iter()
                .map(|k| match take(k) {
                    ItemOut::Job(o) => Ok(o),
                    o => Err(kind_error(k, &src(by_index[&shard_of[k]]), &o, "job")),
                })
                .collect::<Result<_, Error>>()?;
            let res = crate::study::run::assemble(s, &opts, jobs, timing(t0))?;
            crate::report::write_study(s, &res, out)?
        }
        Target::Study {
            study: AnyStudy::Shift(s),
            ..
        } => {
            let designs = keys
                .iter()
                .map(|k| match take(k) {
                    ItemOut::Design(d) => Ok(*d),
                    o => Err(kind_error(k, &src(by_index[&shard_of[k]]), &o, "design")),
                })
                .collect::<Result<Vec<_>, Error>>()?;
            let res = crate::study::shift::assemble(s, designs, &first.sim, timing(t0));
            crate::report::write_shift(&res, out)?
        }
        Target::Study {
            study: AnyStudy::Optimise(s),
            ..
        } => {
            let mut s: OptimiseStudy = s.as_ref().clone();
            s.set_sim(first.sim);
            let reference = match take(&keys[0]) {
                ItemOut::Reference(r) => r,
                o => {
                    let from = src(by_index[&shard_of[&keys[0]]]);
                    return Err(kind_error(&keys[0], &from, &o, "reference"));
                }
            };
            let mut runs = vec![];
            let mut files = vec![];
            for k in &keys[1..] {
                let r = match take(k) {
                    ItemOut::Run(r) => r,
                    o => return Err(kind_error(k, &src(by_index[&shard_of[k]]), &o, "run")),
                };
                // The run's evaluations, as an unsharded run leaves them.
                let rel = Path::new("journals").join(format!("{}.jsonl", r.name));
                let from = by_index[&shard_of[k]].join(&rel);
                // Checked line by line (checksums, header) where the shard wrote it, so that
                // a refusal names the shard's file.
                if let Some(run) = s.runs.iter().find(|x| x.name == r.name) {
                    crate::optimise::journal::read_with(
                        &from,
                        &s.journal_header(run),
                        "rerun the shard into an empty folder",
                    )?;
                }
                let bytes = std::fs::read(&from).map_err(|e| Error::io(&from, e))?;
                fsutil::write_atomic(&out.join(&rel), &bytes)?;
                files.push(out.join(&rel));
                runs.push(*r);
            }
            let (res, tires) =
                crate::study::optimise::assemble(&s, reference, runs, timing(t0), out)?;
            files.extend(crate::report::write_optimise(&res, &tires, out)?);
            files
        }
    };
    claim.replace(&files)?;
    Ok(Merged {
        study: target.name().into(),
        kind: target.kind(),
        shards: first.shard.count,
        items: keys.len(),
        files,
        sensitivity,
        wall_time_s: t0.elapsed().as_secs_f64(),
    })
}

/// An item journaled with the output of another kind (`found`) than its key names (`want`).
fn kind_error(key: &str, src: &str, found: &ItemOut, want: &str) -> Error {
    let found = match found {
        ItemOut::Job(_) => "job",
        ItemOut::Reference(_) => "reference",
        ItemOut::Run(_) => "run",
        ItemOut::Block(_) => "block",
        ItemOut::Design(_) => "design",
    };
    InputError::new(
        "key",
        key,
        format!("journaled with the output of a {found}, not of the {want} its key names"),
    )
    .in_source(src)
    .into()
}
