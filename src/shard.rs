//! Sharded studies on a batch scheduler [issue 12 §2]: `tirelab study FILE --shard I/N` runs
//! only shard I of N of a study's independent items and journals them in its own folder;
//! `tirelab merge DIR... --out DIR` checks that the shards are one study's, complete and
//! disjoint, and writes the outputs of an unsharded run.
//!
//! * Items: a parametric study's (configuration, speed) runs and each configuration's EN 13059
//!   run ([`crate::study::run::Job`]); an optimisation study's reference truck (its sweep,
//!   EN 13059 run and stability table) and each of its runs (one optimiser and seed, whole:
//!   an optimisation is sequential). Each has a canonical key naming it, not its place in the
//!   file (`speed|lin 5000|3`, `en13059|lin 5000`, `reference`, `run|cma`).
//!   A sensitivity analysis (`tirelab sensitivity STUDY --shard I/N`, [`Target::Sensitivity`])
//!   shards its sample blocks: fixed-size blocks of the Saltelli or Morris design
//!   ([`crate::sensitivity::Design::blocks`]: `rows|0-3`, `trajectory|5`), each journaled with
//!   the value of every point.
//! * Dealing: the items are sorted by a stable 64-bit hash of their key ([`key_hash`]: FNV-1a
//!   64, then the MurmurHash3 finaliser so that the low bits mix; fixed constants, the same on
//!   every machine and build) and dealt round-robin: shard I gets ranks I, I + N, I + 2N...
//!   Shards differ by at most one item, and a configuration's speeds spread over the shards.
//! * Numbering: I is 0-based, 0 <= I < N, as Kubernetes' `JOB_COMPLETION_INDEX`; a Slurm array
//!   task is shard `(SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP`
//!   of `SLURM_ARRAY_TASK_COUNT`, so `--array=0-6` and `--array=1-7` both give shards 0..7.
//! * Journal: `DIR/shard.jsonl`, a header (the study, the shard, the simulation settings, an
//!   analysis's options, and every input by content, [`ShardHeader::inputs`], summed up in [`ShardHeader::fingerprint`])
//!   then one line per finished item, flushed as it ends. A rerun of a shard reads it back and
//!   runs only the items not journaled yet (a killed shard, a requeued task); a journal of other
//!   inputs is refused, naming what changed. Floats are written shortest-round-trip and read
//!   back exactly (serde_json `float_roundtrip`), so a merge assembles the very bits a whole run
//!   would have.
//! * Merge: the outputs of an unsharded run (`results.json`, CSVs, figures, report; an
//!   optimisation's journals and tire files; a sensitivity analysis's `sensitivity.json` and
//!   chart), through the same assembly as a whole run ([`crate::study::run::assemble`],
//!   [`crate::study::optimise::assemble`], [`crate::sensitivity::problem::Prepared::report`]). `results.json`
//!   differs only in its timing: `timing` (the merge's own wall time and threads) and, for an
//!   optimisation, each run's `wall_time_s` (measured by its shard); `sensitivity.json` has no
//!   timing and is byte-identical.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, InputError};
use crate::fsutil;
use crate::limits::SHARD_COUNT;
use crate::optimise::InputHash;
use crate::sensitivity::problem::{Evaluated, Options as SensitivityOptions, Prepared};
use crate::sim::SimParams;
use crate::study::optimise::{fnv, OptimiseStudy, ReferenceResult, RunItem};
use crate::study::run::{Job, JobOut, RunOptions, Timing};
use crate::study::AnyStudy;

/// The journal file of a shard folder.
pub const SHARD_FILE: &str = "shard.jsonl";

/// The shard journal format this tirelab reads and writes.
pub const SHARD_FORMAT: u32 = 1;

/// Shard `index` (0-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

const INDEX_RULE: &str = "0-based, 0 <= I < N";

impl Shard {
    /// `I/N` as `--shard` takes it.
    pub fn parse(text: &str) -> Result<Shard, InputError> {
        let bad = |why: String| InputError::new("--shard", text, why);
        let (i, n) = text.split_once('/').ok_or_else(|| {
            bad(format!(
                "expected I/N: shard I of N ({INDEX_RULE}), e.g. 0/3"
            ))
        })?;
        let num = |s: &str, what: &str| -> Result<u64, InputError> {
            s.trim().parse::<u64>().map_err(|_| {
                bad(format!(
                    "{what} {s:?} is not a whole number: expected I/N ({INDEX_RULE}), e.g. 0/3"
                ))
            })
        };
        let (i, n) = (num(i, "I")?, num(n, "N")?);
        let count = SHARD_COUNT
            .check_count("--shard", n)
            .map_err(|e| bad(format!("N: {}", e.reason)))?;
        if i >= n {
            return Err(bad(format!("I = {i} is not below N = {n} ({INDEX_RULE})")));
        }
        Ok(Shard {
            index: i as usize,
            count,
        })
    }

    /// The shard of a batch task, from its environment (`get` reads a variable): a Slurm array
    /// task (`SLURM_ARRAY_TASK_ID`, `_MIN`, `_STEP`, `_MAX`, `_COUNT`), else a Kubernetes
    /// Indexed Job's pod (`JOB_COMPLETION_INDEX`, the count from `count`, `--shard-count`).
    /// `None` outside both. The string says where the shard came from.
    pub fn from_env(
        get: &dyn Fn(&str) -> Option<String>,
        count: Option<usize>,
    ) -> Result<Option<(Shard, String)>, InputError> {
        let var = |name: &str| -> Result<Option<u64>, InputError> {
            match get(name) {
                None => Ok(None),
                Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| {
                    InputError::new(name, format!("{v:?}"), "not a whole number")
                        .in_source("environment")
                }),
            }
        };
        let env_err = |name: &str, v: u64, why: String| {
            InputError::new(name, v, why).in_source("environment")
        };
        if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
            let need = |name: &str| -> Result<u64, InputError> {
                var(name)?.ok_or_else(|| {
                    InputError::new(
                        name,
                        "",
                        format!("missing: SLURM_ARRAY_TASK_ID = {id} is set, so is a Slurm array's {name}"),
                    )
                    .in_source("environment")
                })
            };
            let n = need("SLURM_ARRAY_TASK_COUNT")?;
            let n = SHARD_COUNT
                .check_count("SLURM_ARRAY_TASK_COUNT", n)
                .map_err(|e| e.in_source("environment"))?;
            // Arrays may start at 1 (`--array=1-7`) or step (`0-12:2`): the shard is the task's
            // rank in its range.
            let min = var("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = var("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
            if step == 0 {
                return Err(env_err("SLURM_ARRAY_TASK_STEP", 0, "must be >= 1".into()));
            }
            if let Some(max) = var("SLURM_ARRAY_TASK_MAX")? {
                if max < min || (max - min) / step + 1 != n as u64 {
                    return Err(env_err(
                        "SLURM_ARRAY_TASK_COUNT",
                        n as u64,
                        format!(
                            "the array is not one range MIN-MAX[:STEP] (MIN {min}, MAX {max}, STEP {step}): give --array as a range, e.g. 0-{}",
                            n - 1
                        ),
                    ));
                }
            }
            if id < min || (id - min) % step != 0 || (id - min) / step >= n as u64 {
                return Err(env_err(
                    "SLURM_ARRAY_TASK_ID",
                    id,
                    format!("not a task of the array MIN {min}, STEP {step}, COUNT {n}"),
                ));
            }
            if let Some(c) = count {
                if c != n {
                    return Err(InputError::new(
                        "--shard-count",
                        c,
                        format!("differs from SLURM_ARRAY_TASK_COUNT = {n}"),
                    ));
                }
            }
            let index = ((id - min) / step) as usize;
            return Ok(Some((
                Shard { index, count: n },
                format!(
                    "SLURM_ARRAY_TASK_ID = {id} (MIN {min}, STEP {step}), SLURM_ARRAY_TASK_COUNT = {n}"
                ),
            )));
        }
        if let Some(i) = var("JOB_COMPLETION_INDEX")? {
            let n = count.ok_or_else(|| {
                InputError::new(
                    "JOB_COMPLETION_INDEX",
                    i,
                    "needs the shard count: give --shard-count N (the Job's completions)",
                )
                .in_source("environment")
            })?;
            let n = SHARD_COUNT.check_count("--shard-count", n as u64)?;
            if i >= n as u64 {
                return Err(env_err(
                    "JOB_COMPLETION_INDEX",
                    i,
                    format!("not below --shard-count {n} ({INDEX_RULE})"),
                ));
            }
            return Ok(Some((
                Shard {
                    index: i as usize,
                    count: n,
                },
                format!("JOB_COMPLETION_INDEX = {i}, --shard-count {n}"),
            )));
        }
        match count {
            Some(c) => Err(InputError::new(
                "--shard-count",
                c,
                "needs JOB_COMPLETION_INDEX in the environment (a Kubernetes Indexed Job); elsewhere give --shard I/N",
            )),
            None => Ok(None),
        }
    }

    /// The shard of a run: `--shard` if given, else the batch task's ([`Shard::from_env`]).
    pub fn resolve(
        flag: Option<&str>,
        count: Option<usize>,
        get: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Option<(Shard, String)>, InputError> {
        match flag {
            Some(text) => {
                if let Some(c) = count {
                    return Err(InputError::new(
                        "--shard-count",
                        c,
                        "goes with JOB_COMPLETION_INDEX; --shard I/N already gives the count",
                    ));
                }
                Ok(Some((Shard::parse(text)?, "--shard".into())))
            }
            None => Shard::from_env(get, count),
        }
    }
}

/// The stable hash that deals items to shards: FNV-1a 64 over the key's UTF-8 bytes, then the
/// MurmurHash3 64-bit finaliser (FNV's low bits mix poorly on short keys that differ at the
/// end). Fixed constants: the same on every machine, build and run (unlike std's RandomState).
pub fn key_hash(key: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in key.as_bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^ (h >> 33)
}

/// The shard of each key (in the keys' order): sorted by ([`key_hash`], key), dealt round-robin.
pub fn deal(keys: &[String], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&a, &b| (key_hash(&keys[a]), &keys[a]).cmp(&(key_hash(&keys[b]), &keys[b])));
    let mut shard = vec![0; keys.len()];
    for (rank, &i) in order.iter().enumerate() {
        shard[i] = rank % count.max(1);
    }
    shard
}

/// What is sharded: a study with the simulation settings of its items (the command line's
/// `--method`, `--tolerance`, `--step-ms`), or a sensitivity analysis of an optimisation study
/// (simulated with the study's own settings, as unsharded).
#[derive(Debug, Clone)]
pub enum Target {
    Study { study: AnyStudy, sim: SimParams },
    Sensitivity(Box<Prepared>),
}

impl Target {
    /// The study's name.
    pub fn name(&self) -> &str {
        match self {
            Target::Study { study, .. } => study.name(),
            Target::Sensitivity(p) => &p.study.name,
        }
    }

    /// `parametric`, `optimise` or `sensitivity` (the header's `kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Target::Study {
                study: AnyStudy::Parametric(_),
                ..
            } => "parametric",
            Target::Study {
                study: AnyStudy::Optimise(_),
                ..
            } => "optimise",
            Target::Sensitivity(_) => "sensitivity",
        }
    }

    /// The simulation settings of every item.
    pub fn sim(&self) -> SimParams {
        match self {
            Target::Study { sim, .. } => *sim,
            Target::Sensitivity(p) => p.study.sim,
        }
    }

    fn path(&self) -> Option<PathBuf> {
        match self {
            Target::Study {
                study: AnyStudy::Parametric(s),
                ..
            } => s.path.clone(),
            Target::Study {
                study: AnyStudy::Optimise(s),
                ..
            } => s.path.clone(),
            Target::Sensitivity(p) => p.study.path.clone(),
        }
    }

    /// The default folder of a shard: `results/<study>-shard-I-of-N`, or
    /// `results/sensitivity-<study>-shard-I-of-N`.
    pub fn default_dir(&self, shard: Shard) -> PathBuf {
        let prefix = match self {
            Target::Study { .. } => "",
            Target::Sensitivity(_) => "sensitivity-",
        };
        PathBuf::from("results").join(format!(
            "{prefix}{}-shard-{}-of-{}",
            self.name(),
            shard.index,
            shard.count
        ))
    }
}

/// One independent unit of a study's work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Work {
    /// A parametric study's simulation.
    Job(Job),
    /// An optimisation study's reference truck.
    Reference,
    /// An optimisation study's run (index into its runs).
    Run(usize),
    /// A sensitivity analysis's sample block (index into [`crate::sensitivity::Design::blocks`]).
    Block(usize),
}

/// Every item of a target with its canonical key, in the order its assembly reads them.
pub fn items(target: &Target) -> Vec<(String, Work)> {
    match target {
        Target::Study {
            study: AnyStudy::Parametric(s),
            ..
        } => crate::study::run::jobs(s)
            .into_iter()
            .map(|j| (crate::study::run::job_key(s, j), Work::Job(j)))
            .collect(),
        Target::Study {
            study: AnyStudy::Optimise(s),
            ..
        } => std::iter::once(("reference".to_string(), Work::Reference))
            .chain(
                s.runs
                    .iter()
                    .enumerate()
                    .map(|(i, r)| (format!("run|{}", r.name), Work::Run(i))),
            )
            .collect(),
        Target::Sensitivity(p) => p
            .design
            .blocks()
            .into_iter()
            .enumerate()
            .map(|(i, b)| (b.key, Work::Block(i)))
            .collect(),
    }
}

/// How many of `target`'s items shard `shard` holds, and how many it has in all.
pub fn count(target: &Target, shard: Shard) -> (usize, usize) {
    let keys: Vec<String> = items(target).into_iter().map(|(k, _)| k).collect();
    let mine = deal(&keys, shard.count)
        .iter()
        .filter(|&&i| i == shard.index)
        .count();
    (mine, keys.len())
}

/// What an item computed, as journaled.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ItemOut {
    Job(JobOut),
    Reference(ReferenceResult),
    Run(Box<RunItem>),
    /// A sensitivity block: the value of each of its points, in order.
    Block(Evaluated),
}

/// One line of a shard journal after its header.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardEntry {
    pub key: String,
    /// Wall time of the item (s).
    pub time_s: f64,
    pub out: ItemOut,
}

/// What a shard journal belongs to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardHeader {
    pub tirelab_shard: u32,
    pub study: String,
    /// `parametric`, `optimise` or `sensitivity` ([`Target::kind`]).
    pub kind: String,
    /// The study file as the shard was given it (the merge reads it from there, else from
    /// `study_file_absolute`), and as `results.json` names it.
    pub study_file: String,
    pub study_file_absolute: String,
    pub shard: Shard,
    /// Items of the whole study.
    pub items: usize,
    /// The simulation settings of every item (`--method`, `--tolerance`, `--step-ms`).
    pub sim: SimParams,
    /// A sensitivity analysis's options (`--method`, `--samples`, `--seed`...): the merge
    /// draws the same design from them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<SensitivityOptions>,
    /// FNV-1a 64 of every input hash below: equal for the shards of one study.
    pub fingerprint: String,
    /// Every input that changes a result, by content: the study file, each file it names,
    /// the resolved configurations or runs, the simulation settings and the tirelab version.
    pub inputs: Vec<InputHash>,
}

fn hash_input(input: &str, source: &str, bytes: &[u8]) -> InputHash {
    InputHash {
        input: input.into(),
        source: source.into(),
        hash: fnv(bytes),
    }
}

/// The inputs of a target, by content (see [`ShardHeader::inputs`]).
pub fn inputs(target: &Target) -> Result<Vec<InputHash>, Error> {
    let sim = &target.sim();
    let study = match target {
        Target::Study { study, .. } => study,
        Target::Sensitivity(p) => {
            // The study's inputs (its file, the files it names, the simulation settings, the
            // version), the analysed run's resolved problem, the options and the region they
            // resolve to (an --around tire file by its values).
            let run = p.run();
            let mut v = p.study.journal_header(run).inputs;
            v.push(hash_input("run", &run.name, run.fingerprint.as_bytes()));
            let options = serde_json::to_string(&p.options).expect("serialisable");
            v.push(hash_input(
                "sensitivity settings",
                "(--method, --samples, --seed, --bootstrap, --trajectories, --levels, --around, --radius, --run)",
                options.as_bytes(),
            ));
            v.push(hash_input(
                "region",
                &p.region.around,
                format!("{:?}", p.region).as_bytes(),
            ));
            return Ok(v);
        }
    };
    Ok(match study {
        AnyStudy::Parametric(s) => {
            let mut v = vec![];
            if let Some(p) = &s.path {
                let text = std::fs::read(p).map_err(|e| Error::io(p, e))?;
                v.push(hash_input("study file", &p.display().to_string(), &text));
            }
            let mut files = BTreeSet::new();
            for c in &s.configurations {
                for src in [&c.vehicle_source, &c.tire_source] {
                    let p = Path::new(src);
                    if p.is_file() && files.insert(src.clone()) {
                        let bytes = std::fs::read(p).map_err(|e| Error::io(p, e))?;
                        v.push(hash_input("input file", src, &bytes));
                    }
                }
            }
            let resolved: String = s
                .configurations
                .iter()
                .map(|c| format!("{}{:?}{:?}", c.name, c.truck, c.speeds_kmh))
                .collect();
            v.push(hash_input("configurations", "", resolved.as_bytes()));
            let gamma = RunOptions::default().gamma;
            v.push(hash_input(
                "simulation settings",
                "(--method, --tolerance, --step-ms)",
                format!("{sim:?}{gamma:?}").as_bytes(),
            ));
            let version = env!("CARGO_PKG_VERSION");
            v.push(hash_input("tirelab version", version, version.as_bytes()));
            v
        }
        AnyStudy::Optimise(s) => {
            let mut s = s.as_ref().clone();
            s.set_sim(*sim);
            let mut v = s.journal_header(&s.runs[0]).inputs;
            let runs: String = s
                .runs
                .iter()
                .map(|r| format!("{}|{}|{}|{}|", r.name, r.optimiser, r.seed, r.fingerprint))
                .collect();
            v.push(hash_input("runs", "", runs.as_bytes()));
            v
        }
    })
}

fn fingerprint(inputs: &[InputHash]) -> String {
    let all: String = inputs
        .iter()
        .map(|i| format!("{}={};", i.input, i.hash))
        .collect();
    fnv(all.as_bytes())
}

/// The header of `shard` of `target`.
pub fn header(target: &Target, shard: Shard) -> Result<ShardHeader, Error> {
    let path = target
        .path()
        .ok_or_else(|| InputError::new("study", target.name(), "a sharded study needs its file"))?;
    let inputs = inputs(target)?;
    Ok(ShardHeader {
        tirelab_shard: SHARD_FORMAT,
        study: target.name().into(),
        kind: target.kind().into(),
        study_file: path.display().to_string(),
        study_file_absolute: std::fs::canonicalize(&path)
            .unwrap_or(path.clone())
            .display()
            .to_string(),
        shard,
        items: items(target).len(),
        sim: target.sim(),
        sensitivity: match target {
            Target::Study { .. } => None,
            Target::Sensitivity(p) => Some(p.options.clone()),
        },
        fingerprint: fingerprint(&inputs),
        inputs,
    })
}

/// Why `found` is not `want`'s journal, naming the first input that differs.
fn differs(found: &ShardHeader, want: &ShardHeader) -> Option<String> {
    if found.fingerprint == want.fingerprint && found.study == want.study {
        return None;
    }
    if found.kind != want.kind {
        return Some(format!(
            "its kind is {} (study {}), not {}",
            found.kind, found.study, want.kind
        ));
    }
    // A sensitivity option that differs is named with both values (`--seed 2, not 1`).
    let flags = |h: &ShardHeader| -> BTreeMap<String, serde_json::Value> {
        let v = serde_json::to_value(&h.sensitivity).expect("serialisable");
        let mut m = BTreeMap::new();
        let mut flat = |obj: &serde_json::Value| {
            if let Some(o) = obj.as_object() {
                for (k, v) in o {
                    if k != "settings" {
                        m.insert(format!("--{k}"), v.clone());
                    }
                }
            }
        };
        flat(&v);
        flat(&v["settings"]);
        m
    };
    let (f, w) = (flags(found), flags(want));
    if let Some((k, a)) = f.iter().find(|(k, a)| w.get(*k) != Some(a)) {
        let b = w.get(k).cloned().unwrap_or_default();
        return Some(format!(
            "fingerprint {} is not {}: the sensitivity settings differ: {k} {a}, not {b}",
            found.fingerprint, want.fingerprint
        ));
    }
    let what = want
        .inputs
        .iter()
        .zip(&found.inputs)
        .find(|(a, b)| a.input != b.input || a.hash != b.hash)
        .map(|(a, _)| {
            if a.source.is_empty() {
                format!("the {} differ", a.input)
            } else {
                format!("the {} {} differs", a.input, a.source)
            }
        })
        .unwrap_or_else(|| "the inputs differ".into());
    Some(format!(
        "fingerprint {} (study {}) is not {} (study {}): {what}",
        found.fingerprint, found.study, want.fingerprint, want.study
    ))
}

/// A shard journal read back: its header, its entries and where its last complete line ends.
pub struct ShardJournal {
    pub header: ShardHeader,
    pub entries: Vec<ShardEntry>,
    end: u64,
}

/// Read `dir`'s shard journal (`None` if there is none, or only a header cut short by a kill).
pub fn read_journal(dir: &Path) -> Result<Option<ShardJournal>, Error> {
    let path = dir.join(SHARD_FILE);
    let src = path.display().to_string();
    let raw = match std::fs::read(&path) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io(&path, e)),
    };
    let bad = |line: usize, why: String| -> Error {
        InputError::new(format!("line {line}"), "", why)
            .in_source(&src)
            .into()
    };
    let mut lines = vec![];
    let mut start = 0;
    while start < raw.len() {
        let end = raw[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(raw.len(), |p| start + p + 1);
        if raw[end - 1] != b'\n' {
            // A line without its newline: what a killed shard leaves; dropped and cut off.
            crate::console::note(&format!(
                "warning: {src}: line {}: truncated last line dropped",
                lines.len() + 1
            ));
            break;
        }
        lines.push((&raw[start..end], end as u64));
        start = end;
    }
    let Some(&(first, header_end)) = lines.first() else {
        return Ok(None);
    };
    let text = |b: &[u8]| String::from_utf8_lossy(b).trim_end().to_string();
    let value: serde_json::Value = serde_json::from_str(&text(first))
        .map_err(|e| bad(1, format!("not a tirelab shard journal header: {e}")))?;
    let version = value.get("tirelab_shard").and_then(|v| v.as_u64());
    if version != Some(u64::from(SHARD_FORMAT)) {
        return Err(InputError::new(
            "tirelab_shard",
            version.map_or("none".into(), |v| v.to_string()),
            format!("this tirelab reads shard journal format {SHARD_FORMAT} only"),
        )
        .in_source(&src)
        .into());
    }
    let header: ShardHeader = serde_json::from_value(value)
        .map_err(|e| bad(1, format!("not a tirelab shard journal header: {e}")))?;
    let mut entries = vec![];
    let mut end = header_end;
    for (i, &(bytes, e)) in lines.iter().enumerate().skip(1) {
        let entry: ShardEntry = serde_json::from_str(&text(bytes))
            .map_err(|err| bad(i + 1, format!("bad shard journal entry: {err}")))?;
        entries.push(entry);
        end = e;
    }
    Ok(Some(ShardJournal {
        header,
        entries,
        end,
    }))
}

/// A shard journal open for appending.
struct Appender {
    path: PathBuf,
    file: File,
}

impl Appender {
    fn append(&mut self, e: &ShardEntry) -> Result<(), Error> {
        let line = serde_json::to_string(e).expect("serialisable") + "\n";
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|err| Error::write(&self.path, err))
    }
}

/// What a shard run did.
#[derive(Debug, Clone)]
pub struct ShardRun {
    pub shard: Shard,
    /// Items of the whole study, of this shard, run now, and skipped (journaled before).
    pub total: usize,
    pub assigned: usize,
    pub ran: usize,
    pub skipped: usize,
    pub journal: PathBuf,
    pub wall_time_s: f64,
}

/// Run shard `shard` of `target` into `dir` (which the caller has locked): the items the
/// journal there does not hold yet, each journaled as it ends; on the current rayon pool.
pub fn run_shard(
    target: &Target,
    shard: Shard,
    dir: &Path,
    progress: bool,
) -> Result<ShardRun, Error> {
    let t0 = Instant::now();
    let sim = target.sim();
    let header = header(target, shard)?;
    let path = dir.join(SHARD_FILE);
    let all = items(target);
    let keys: Vec<String> = all.iter().map(|(k, _)| k.clone()).collect();
    let dealt = deal(&keys, shard.count);
    let mine: Vec<(String, Work)> = all
        .into_iter()
        .zip(&dealt)
        .filter(|(_, &s)| s == shard.index)
        .map(|(i, _)| i)
        .collect();
    fsutil::ensure_dir(dir)?;
    let (done, file) = match read_journal(dir)? {
        Some(j) => {
            if let Some(why) = differs(&j.header, &header) {
                return Err(InputError::new(
                    "header",
                    "",
                    format!("this folder holds the shard of another study or analysis: {why}; give another --out or remove the folder"),
                )
                .in_source(path.display().to_string())
                .into());
            }
            if j.header.shard != shard || j.header.sim != sim {
                return Err(InputError::new(
                    "header",
                    "",
                    format!(
                        "this folder holds shard {} of this study with {}; give another --out",
                        j.header.shard,
                        if j.header.shard != shard {
                            format!("another shard (this run is {shard})")
                        } else {
                            "other simulation settings".into()
                        }
                    ),
                )
                .in_source(path.display().to_string())
                .into());
            }
            let done: BTreeSet<String> = j.entries.into_iter().map(|e| e.key).collect();
            let file = OpenOptions::new()
                .append(true)
                .open(&path)
                .and_then(|f| f.set_len(j.end).map(|_| f))
                .map_err(|e| Error::write(&path, e))?;
            (done, file)
        }
        None => {
            let mut file = File::create(&path).map_err(|e| Error::write(&path, e))?;
            let text = serde_json::to_string(&header).expect("serialisable") + "\n";
            file.write_all(text.as_bytes())
                .and_then(|_| file.flush())
                .map_err(|e| Error::write(&path, e))?;
            (BTreeSet::new(), file)
        }
    };
    let journal = Mutex::new(Appender {
        path: path.clone(),
        file,
    });
    let pending: Vec<&(String, Work)> = mine.iter().filter(|(k, _)| !done.contains(k)).collect();
    let record = |key: &str, t: Instant, out: ItemOut| -> Result<(), Error> {
        let e = ShardEntry {
            key: key.into(),
            time_s: t.elapsed().as_secs_f64(),
            out,
        };
        journal.lock().unwrap_or_else(|p| p.into_inner()).append(&e)
    };
    let what = match target {
        Target::Study { study, .. } => format!("study {} shard {shard}", study.name()),
        Target::Sensitivity(p) => format!("{} shard {shard}", p.label()),
    };
    // Ctrl-C: every finished item is journaled; the same command goes on from there.
    let hint = format!(
        "{} keeps every finished item: rerun the same command to go on",
        path.display()
    );
    let interrupted = |e: Error| match e {
        Error::Interrupted { what, .. } => Error::Interrupted {
            what,
            resume: Some(hint.clone()),
        },
        e => e,
    };
    // The items of a parametric study or a sensitivity analysis are short and independent: in
    // parallel, one per task (a block's points nest in rayon), each journaled as it finishes.
    let in_parallel = |unit: &str,
                       eval: &(dyn Fn(&Work) -> Result<ItemOut, Error> + Sync)|
     -> Result<(), Error> {
        let bar = crate::progress::bar(pending.len() as u64, &what, unit, progress);
        pending
            .par_iter()
            .with_max_len(1)
            .try_for_each(|(key, work)| -> Result<(), Error> {
                crate::cancel::check(&what, None)?;
                let t = Instant::now();
                let out = eval(work)?;
                record(key, t, out)?;
                bar.inc(1);
                Ok(())
            })
            .inspect_err(|_| bar.abandon())
            .map_err(interrupted)?;
        bar.finish_and_clear();
        Ok(())
    };
    if !pending.is_empty() {
        match target {
            Target::Sensitivity(p) => {
                let blocks = p.design.blocks();
                in_parallel("blocks", &|work| {
                    let Work::Block(b) = *work else {
                        unreachable!("a sensitivity analysis's items are blocks")
                    };
                    let ev = p.evaluate(&p.design.points[blocks[b].points.clone()], false)?;
                    Ok(ItemOut::Block(ev))
                })?;
            }
            Target::Study {
                study: AnyStudy::Parametric(s),
                ..
            } => {
                let opts = RunOptions {
                    sim,
                    ..Default::default()
                };
                let eqs = crate::study::run::equilibria(s)?;
                in_parallel("runs", &|work| {
                    let Work::Job(job) = *work else {
                        unreachable!("a parametric study's items are jobs")
                    };
                    let ci = match job {
                        Job::Speed(ci, _) | Job::En13059(ci) => ci,
                    };
                    let out = crate::study::run::run_job(s, job, &eqs[ci], &opts)?;
                    Ok(ItemOut::Job(out))
                })?;
            }
            Target::Study {
                study: AnyStudy::Optimise(s),
                ..
            } => {
                let mut s = s.as_ref().clone();
                s.set_sim(sim);
                for (key, work) in &pending {
                    crate::cancel::check(&what, None).map_err(interrupted)?;
                    let t = Instant::now();
                    let out = match *work {
                        Work::Reference => {
                            ItemOut::Reference(crate::study::optimise::reference(&s)?)
                        }
                        Work::Run(i) => {
                            // The run's own journal resumes a run the shard was killed in.
                            ItemOut::Run(Box::new(
                                crate::study::optimise::run_one(
                                    &s, &s.runs[i], dir, true, progress,
                                )
                                .map_err(interrupted)?,
                            ))
                        }
                        Work::Job(_) | Work::Block(_) => {
                            unreachable!("an optimisation study's items are its reference and runs")
                        }
                    };
                    record(key, t, out)?;
                }
            }
        }
    }
    Ok(ShardRun {
        shard,
        total: keys.len(),
        assigned: mine.len(),
        ran: pending.len(),
        skipped: mine.len() - pending.len(),
        journal: path,
        wall_time_s: t0.elapsed().as_secs_f64(),
    })
}

/// What a merge wrote.
#[derive(Debug, Clone)]
pub struct Merged {
    pub study: String,
    /// `parametric`, `optimise` or `sensitivity`.
    pub kind: &'static str,
    pub shards: usize,
    pub items: usize,
    pub files: Vec<PathBuf>,
    /// A sensitivity analysis's report (what `sensitivity.json` holds).
    pub sensitivity: Option<Box<crate::sensitivity::problem::Report>>,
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
    for (d, j) in &journals[1..] {
        if let Some(why) = differs(&j.header, &first) {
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
                        "other simulation settings"
                    } else {
                        "another shard count"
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
                    "shard {} is given twice: {} holds it too",
                    j.header.shard,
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
        (Some(_), AnyStudy::Parametric(_)) => {
            return Err(InputError::new(
                "header",
                "",
                format!(
                    "a sensitivity shard, but its study file {} is now a parametric study; rerun the shards",
                    path.display()
                ),
            )
            .in_source(src(d0))
            .into())
        }
    };
    let now = header(&target, first.shard)?;
    if let Some(why) = differs(&first, &now) {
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
        Target::Sensitivity(p) => p.study.set_source(&given, &text()?),
    }
    // Every item exactly once, each in the shard it was dealt to.
    let all = items(&target);
    let keys: Vec<String> = all.iter().map(|(k, _)| k.clone()).collect();
    let dealt = deal(&keys, first.shard.count);
    let shard_of: BTreeMap<&String, usize> = keys.iter().zip(dealt.iter().copied()).collect();
    let mut outs: BTreeMap<String, ItemOut> = BTreeMap::new();
    for (d, j) in &journals {
        for e in &j.entries {
            if shard_of.get(&e.key) != Some(&j.header.shard.index) {
                return Err(InputError::new(
                    "key",
                    &e.key,
                    format!("not an item of shard {}", j.header.shard),
                )
                .in_source(src(d))
                .into());
            }
            if outs.insert(e.key.clone(), e.out.clone()).is_some() {
                return Err(InputError::new("key", &e.key, "journaled twice")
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
    let _out_lock = fsutil::lock_dir(out)?;
    let mut take = |k: &String| outs.remove(k).expect("every item checked present");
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
                let ItemOut::Block(ev) = take(k) else {
                    return Err(kind_error(k, &src(d0)));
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
            let files = crate::sensitivity::output::write(&report, out)?;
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
                    _ => Err(kind_error(k, &src(d0))),
                })
                .collect::<Result<_, Error>>()?;
            let res = crate::study::run::assemble(s, &opts, jobs, timing(t0))?;
            crate::report::write_study(s, &res, out)?
        }
        Target::Study {
            study: AnyStudy::Optimise(s),
            ..
        } => {
            let mut s: OptimiseStudy = s.as_ref().clone();
            s.set_sim(first.sim);
            let reference = match take(&keys[0]) {
                ItemOut::Reference(r) => r,
                _ => return Err(kind_error(&keys[0], &src(d0))),
            };
            let mut runs = vec![];
            let mut files = vec![];
            for k in &keys[1..] {
                let ItemOut::Run(r) = take(k) else {
                    return Err(kind_error(k, &src(d0)));
                };
                // The run's evaluations, as an unsharded run leaves them.
                let rel = Path::new("journals").join(format!("{}.jsonl", r.name));
                let from = by_index[&shard_of[k]].join(&rel);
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

fn kind_error(key: &str, src: &str) -> Error {
    InputError::new(
        "key",
        key,
        "journaled with the output of another kind of item",
    )
    .in_source(src)
    .into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_is_fixed_and_dealing_balances() {
        assert_ne!(key_hash("speed|a|2"), key_hash("speed|a|3"));
        let keys: Vec<String> = (0..100).map(|i| format!("speed|v|{i}")).collect();
        for n in [1, 3, 7, 100, 150] {
            let d = deal(&keys, n);
            let mut count = vec![0; n];
            for s in &d {
                count[*s] += 1;
            }
            let (lo, hi) = (count.iter().min().unwrap(), count.iter().max().unwrap());
            assert!(hi - lo <= 1, "{n}: {count:?}");
        }
        // Stable: the same keys in another order are dealt the same.
        let mut rev = keys.clone();
        rev.reverse();
        let (a, b) = (deal(&keys, 7), deal(&rev, 7));
        for i in 0..keys.len() {
            assert_eq!(a[i], b[keys.len() - 1 - i]);
        }
    }

    #[test]
    fn a_pinned_hash() {
        // Pinned (values from an independent Python implementation of FNV-1a 64 + fmix64): a
        // change of the hash would deal an existing study's items anew, and shards run by two
        // builds would not merge.
        assert_eq!(key_hash("reference"), 0xbd4b_044e_8129_f780);
        assert_eq!(key_hash("speed|lin 5000|3"), 0xa686_e865_25e2_5055);
    }

    #[test]
    fn shard_flags_and_the_environment() {
        assert_eq!(Shard::parse("0/3").unwrap(), Shard { index: 0, count: 3 });
        for bad in ["3/3", "1", "a/3", "0/0", "0/10001", "-1/3"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--shard = {bad}: ")), "{e}");
        }
        let env = |vars: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                vars.iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        let slurm1 = env(&[
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_ARRAY_TASK_COUNT", "7"),
        ]);
        let (s, _) = Shard::from_env(&slurm1, None).unwrap().unwrap();
        assert_eq!(s, Shard { index: 6, count: 7 });
        let list = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "9"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ]);
        let e = Shard::from_env(&list, None).unwrap_err().to_string();
        assert!(
            e.contains("SLURM_ARRAY_TASK_COUNT = 3") && e.contains("range"),
            "{e}"
        );
        let k8s = env(&[("JOB_COMPLETION_INDEX", "2")]);
        let (s, _) = Shard::from_env(&k8s, Some(4)).unwrap().unwrap();
        assert_eq!(s, Shard { index: 2, count: 4 });
        let e = Shard::from_env(&k8s, None).unwrap_err().to_string();
        assert!(
            e.contains("JOB_COMPLETION_INDEX = 2") && e.contains("--shard-count"),
            "{e}"
        );
        let e = Shard::from_env(&k8s, Some(2)).unwrap_err().to_string();
        assert!(
            e.starts_with("environment: JOB_COMPLETION_INDEX = 2:"),
            "{e}"
        );
        let bad = env(&[("SLURM_ARRAY_TASK_ID", "x")]);
        let e = Shard::from_env(&bad, None).unwrap_err().to_string();
        assert_eq!(
            e,
            "environment: SLURM_ARRAY_TASK_ID = \"x\": not a whole number"
        );
        assert!(Shard::from_env(&env(&[]), None).unwrap().is_none());
    }
}
