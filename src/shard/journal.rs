//! The shard journal (`DIR/shard.jsonl`): a header naming the study, the shard, the
//! simulation settings and every input by content ([`ShardHeader`]), then one line per
//! finished item ([`ShardEntry`]); how a header is built from a target, how two headers differ,
//! and how a journal is read back (a line cut short by a kill is dropped; a line whose
//! checksum fails, [`crate::checksum`], is refused).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::plan::{items, Shard, Target};
use crate::checksum::Unsealed;
use crate::error::{Error, InputError};
use crate::optimise::InputHash;
use crate::sensitivity::problem::{Evaluated, Options as SensitivityOptions};
use crate::sim::SimParams;
use crate::study::optimise::{fnv, ReferenceResult, RunItem};
use crate::study::run::{JobOut, RunOptions};
use crate::study::AnyStudy;

/// The journal file of a shard folder.
pub const SHARD_FILE: &str = "shard.jsonl";

/// The shard journal format this tirelab reads and writes (2: a checksum on every line).
pub const SHARD_FORMAT: u32 = 2;

/// What an item computed, as journaled.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ItemOut {
    /// A parametric study's (configuration, speed) run or EN 13059 run (keys `speed|...`,
    /// `en13059|...`).
    Job(JobOut),
    /// An optimisation study's reference truck: its sweep, EN 13059 run and stability table
    /// (key `reference`).
    Reference(ReferenceResult),
    /// One optimisation run, whole (key `run|NAME`): an optimisation is sequential.
    Run(Box<RunItem>),
    /// A sensitivity block: the value of each of its points, in order.
    Block(Evaluated),
    /// A shift study's design: its day and obstacle sweep (key `design|NAME`).
    Design(Box<crate::study::shift::DesignDose>),
}

/// One line of a shard journal after its header.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardEntry {
    /// The item's canonical key (`speed|lin 5000|3`, `reference`, `rows|0-3`...; [`items`]),
    /// which names it independently of its place in the study file.
    pub key: String,
    /// Wall time of the item (s).
    pub time_s: f64,
    /// What the item computed.
    pub out: ItemOut,
}

/// What a shard journal belongs to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardHeader {
    /// The journal format ([`SHARD_FORMAT`]); a journal of another format is refused
    /// (docs/reference/outputs.md#shards-and-tirelab-merge).
    pub tirelab_shard: u32,
    /// The study's name (its `name` key).
    pub study: String,
    /// `parametric`, `optimise` or `sensitivity` ([`Target::kind`]).
    pub kind: String,
    /// The study file as the shard was given it (the merge reads it from there, else from
    /// `study_file_absolute`), and as `results.json` names it.
    pub study_file: String,
    /// The study file's canonical absolute path when the shard ran, for a merge run from
    /// another working directory.
    pub study_file_absolute: String,
    /// Which shard of how many wrote the journal.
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
        AnyStudy::Shift(s) => {
            let mut v = vec![];
            if let Some(p) = &s.path {
                let text = std::fs::read(p).map_err(|e| Error::io(p, e))?;
                v.push(hash_input("study file", &p.display().to_string(), &text));
            }
            let mut files = BTreeSet::new();
            let sources = s
                .designs
                .iter()
                .flat_map(|d| std::iter::once(&d.tire).chain(d.seat.as_ref().map(|s| &s.0)))
                .chain(std::iter::once(&s.shift.seat_source));
            for src in sources {
                let p = Path::new(src);
                if p.is_file() && files.insert(src.clone()) {
                    let bytes = std::fs::read(p).map_err(|e| Error::io(p, e))?;
                    v.push(hash_input("input file", src, &bytes));
                }
            }
            let resolved = format!("{:?}{:?}", s.designs, s.shift);
            v.push(hash_input("designs and shift", "", resolved.as_bytes()));
            v.push(hash_input(
                "simulation settings",
                "(--method, --tolerance, --step-ms)",
                format!("{sim:?}").as_bytes(),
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

/// The first field whose value differs between two JSON objects (nested objects flattened to
/// dotted names), with both values.
pub(super) fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
) -> Option<(String, String, String)> {
    fn flat(v: &serde_json::Value, at: &str, m: &mut BTreeMap<String, String>) {
        match v.as_object() {
            Some(o) => {
                for (k, v) in o {
                    let name = if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    };
                    flat(v, &name, m);
                }
            }
            None => {
                m.insert(at.to_string(), v.to_string());
            }
        }
    }
    let (mut fa, mut fb) = (BTreeMap::new(), BTreeMap::new());
    flat(a, "", &mut fa);
    flat(b, "", &mut fb);
    let keys: BTreeSet<&String> = fa.keys().chain(fb.keys()).collect();
    let found = keys.into_iter().find_map(|k| {
        let none = || "none".to_string();
        let (x, y) = (fa.get(k).cloned(), fb.get(k).cloned());
        (x != y).then(|| (k.clone(), x.unwrap_or_else(none), y.unwrap_or_else(none)))
    });
    found
}

/// How two simulation settings differ, with both values (`other simulation settings: the
/// folder's journal has method {"rk4":...}, this run has ...`).
pub(super) fn sim_difference(a: &SimParams, b: &SimParams, a_is: &str, b_is: &str) -> String {
    let json = |s: &SimParams| serde_json::to_value(s).expect("serialisable");
    match first_difference(&json(a), &json(b)) {
        Some((k, x, y)) => {
            format!("other simulation settings: {a_is} has {k} {x}, {b_is} has {k} {y}")
        }
        None => "other simulation settings".into(),
    }
}

/// Why `found` (held by `found_is`, e.g. `shards/2`) is not `want`'s journal (held by
/// `want_is`), naming the first thing that differs with both values and who holds each
/// (`shards/2 has --seed 7, shards/0 has --seed 1`).
pub(super) fn differs(
    found: &ShardHeader,
    want: &ShardHeader,
    found_is: &str,
    want_is: &str,
) -> Option<String> {
    if found.fingerprint == want.fingerprint && found.study == want.study {
        return None;
    }
    if found.kind != want.kind {
        return Some(format!(
            "{found_is} is of kind {} (study {}), {want_is} of kind {} (study {})",
            found.kind, found.study, want.kind, want.study
        ));
    }
    let fingerprints = format!(
        "{found_is} has fingerprint {} (study {}), {want_is} has {} (study {})",
        found.fingerprint, found.study, want.fingerprint, want.study
    );
    // A sensitivity option that differs is named as its flag (`--seed`).
    let options = |h: &ShardHeader| {
        let mut v = serde_json::to_value(&h.sensitivity).expect("serialisable");
        if let Some(o) = v.as_object_mut() {
            if let Some(serde_json::Value::Object(inner)) = o.remove("settings") {
                o.extend(inner);
            }
        }
        v
    };
    if let Some((k, a, b)) = first_difference(&options(found), &options(want)) {
        return Some(format!(
            "{fingerprints}: the sensitivity settings differ: {found_is} has --{k} {a}, {want_is} has --{k} {b}"
        ));
    }
    let label = |i: &InputHash| {
        if i.source.is_empty() {
            i.input.clone()
        } else {
            format!("{} {}", i.input, i.source)
        }
    };
    let what = (0..found.inputs.len().max(want.inputs.len()))
        .find_map(|n| match (found.inputs.get(n), want.inputs.get(n)) {
            (Some(a), Some(b)) if a == b => None,
            (Some(a), Some(b)) if a.input == b.input && a.source == b.source => Some(format!(
                "the {} differs: {found_is} has hash {}, {want_is} has {}",
                label(a),
                a.hash,
                b.hash
            )),
            (Some(a), Some(b)) => Some(format!(
                "the inputs differ: {found_is} has the {} (hash {}), {want_is} the {} (hash {})",
                label(a),
                a.hash,
                label(b),
                b.hash
            )),
            (Some(a), None) => Some(format!(
                "the inputs differ: {found_is} has the {}, {want_is} has no such input",
                label(a)
            )),
            (None, Some(b)) => Some(format!(
                "the inputs differ: {want_is} has the {}, {found_is} has no such input",
                label(b)
            )),
            (None, None) => None,
        })
        .unwrap_or_else(|| "the inputs differ".into());
    Some(format!("{fingerprints}: {what}"))
}

/// A shard journal read back: its header, its entries and where its last complete line ends.
pub struct ShardJournal {
    /// The first line: what the journal belongs to.
    pub header: ShardHeader,
    /// Every complete item line, in the order written.
    pub entries: Vec<ShardEntry>,
    pub(super) end: u64,
}

/// The item a journal line names (`item 'KEY'`), as far as it can be read.
fn key_of(line: &str) -> String {
    serde_json::from_str::<serde_json::Value>(line)
        .ok()
        .and_then(|v| v.get("key").and_then(|k| k.as_str()).map(str::to_string))
        .map_or("an item whose key cannot be read".into(), |k| {
            format!("item '{k}'")
        })
}

/// A journal of another format (1: without checksums).
fn old_format(src: &str, version: Option<u64>) -> Error {
    InputError::new(
        "tirelab_shard",
        version.map_or("none".into(), |v| v.to_string()),
        format!(
            "this tirelab reads shard journal format {SHARD_FORMAT} only (a checksum on every line): rerun the shard into an empty folder"
        ),
    )
    .in_source(src)
    .into()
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
    let first = text(first);
    // The format first: a journal of format 1 has no checksums, and a merge or a rerun can
    // only start it over.
    let header_text = match crate::checksum::unseal(&first) {
        Unsealed::Valid(t) => t,
        other => {
            let version = serde_json::from_str::<serde_json::Value>(&first)
                .ok()
                .and_then(|v| v.get("tirelab_shard").and_then(|v| v.as_u64()));
            if version.is_some_and(|v| v != u64::from(SHARD_FORMAT)) {
                return Err(old_format(&src, version));
            }
            return Err(crate::checksum::refused(
                &src,
                1,
                other,
                "the header",
                "rerun the shard into an empty folder",
            ));
        }
    };
    let value: serde_json::Value = serde_json::from_str(&header_text)
        .map_err(|e| bad(1, format!("not a tirelab shard journal header: {e}")))?;
    let version = value.get("tirelab_shard").and_then(|v| v.as_u64());
    if version != Some(u64::from(SHARD_FORMAT)) {
        return Err(old_format(&src, version));
    }
    let header: ShardHeader = serde_json::from_value(value)
        .map_err(|e| bad(1, format!("not a tirelab shard journal header: {e}")))?;
    let mut entries = vec![];
    let mut end = header_end;
    for (i, &(bytes, e)) in lines.iter().enumerate().skip(1) {
        let line = text(bytes);
        let canonical = match crate::checksum::unseal(&line) {
            Unsealed::Valid(t) => t,
            other => {
                let item = match &other {
                    Unsealed::Wrong { canonical, .. } => key_of(canonical),
                    _ => key_of(&line),
                };
                return Err(crate::checksum::refused(
                    &src,
                    i + 1,
                    other,
                    &item,
                    "remove that line and rerun the shard (it runs again what is not journaled)",
                ));
            }
        };
        let entry: ShardEntry = serde_json::from_str(&canonical)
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
