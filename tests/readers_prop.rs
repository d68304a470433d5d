//! Property tests on every reader (no input may panic one): tire, vehicle, model and study TOML,
//! the optimisation journal, `gamma_rms.csv` and trace CSVs. Each starts from a valid file and
//! mutates it (lines deleted, duplicated, swapped; characters flipped; numbers replaced by
//! extreme, NaN, huge or negative values; truncation), or feeds random text. A reader must not
//! panic (proptest fails the case if it does), and must return either a value that validates or
//! an error naming the file and a position (a line or a field).

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::Config;

use tirelab::discrepancy::measured::MeasuredSet;
use tirelab::optimise::journal::{self, JournalEntry, JournalHeader};
use tirelab::study::AnyStudy;
use tirelab::tire::TireSet;
use tirelab::vehicle::Vehicle;
use tirelab::{limits, model_file, Error};

/// One edit of a text.
#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapLines(Index, Index),
    FlipChar(Index, char),
    ReplaceNumber(Index, &'static str),
    InsertLine(Index, String),
    Truncate(Index),
}

/// Replacements for a number: extreme, non-finite, negative, not numbers at all.
const NUMBERS: [&str; 18] = [
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "1e-300",
    "0",
    "-0.0",
    "-1",
    "-5e3",
    "1e20",
    "9223372036854775807",
    "18446744073709551616",
    "1e",
    "",
    "abc",
    "0x10",
    "\"7\"",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let flip = prop::sample::select(vec![
        '0', '9', '-', '.', 'e', '=', '[', ']', '"', ',', '#', ' ', '\n', 'x', '{', 'é',
    ]);
    prop_oneof![
        1 => any::<Index>().prop_map(Mutation::DeleteLine),
        1 => any::<Index>().prop_map(Mutation::DuplicateLine),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => (any::<Index>(), flip).prop_map(|(i, c)| Mutation::FlipChar(i, c)),
        3 => (any::<Index>(), prop::sample::select(NUMBERS.to_vec()))
            .prop_map(|(i, n)| Mutation::ReplaceNumber(i, n)),
        1 => (any::<Index>(), "[ -~]{0,40}").prop_map(|(i, s)| Mutation::InsertLine(i, s)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
    ]
}

/// Byte spans of the numbers in `text` (a digit run with its sign, point and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric());
        if starts {
            let mut s = i;
            if s > 0 && b[s - 1] == b'-' {
                s -= 1;
            }
            let mut e = i;
            while e < b.len()
                && (b[e].is_ascii_digit()
                    || b[e] == b'.'
                    || b[e] == b'e'
                    || b[e] == b'E'
                    || ((b[e] == b'-' || b[e] == b'+') && (b[e - 1] == b'e' || b[e - 1] == b'E')))
            {
                e += 1;
            }
            out.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let joined = |l: Vec<String>| l.join("\n") + "\n";
    match m {
        Mutation::DeleteLine(i) if !lines.is_empty() => {
            lines.remove(i.index(lines.len()));
            joined(lines)
        }
        Mutation::DuplicateLine(i) if !lines.is_empty() => {
            let k = i.index(lines.len());
            lines.insert(k, lines[k].clone());
            joined(lines)
        }
        Mutation::SwapLines(a, b) if !lines.is_empty() => {
            let (a, b) = (a.index(lines.len()), b.index(lines.len()));
            lines.swap(a, b);
            joined(lines)
        }
        Mutation::InsertLine(i, s) => {
            let k = i.index(lines.len() + 1);
            lines.insert(k, s.clone());
            joined(lines)
        }
        Mutation::FlipChar(i, c) if !text.is_empty() => {
            let chars: Vec<char> = text.chars().collect();
            let k = i.index(chars.len());
            chars
                .iter()
                .enumerate()
                .map(|(j, x)| if j == k { *c } else { *x })
                .collect()
        }
        Mutation::ReplaceNumber(i, n) => {
            let spans = numbers(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (s, e) = spans[i.index(spans.len())];
            format!("{}{n}{}", &text[..s], &text[e..])
        }
        Mutation::Truncate(i) if !text.is_empty() => {
            let chars: Vec<char> = text.chars().collect();
            chars[..i.index(chars.len())].iter().collect()
        }
        _ => text.to_string(),
    }
}

fn mutated(text: &str, ms: &[Mutation]) -> String {
    ms.iter().fold(text.to_string(), |t, m| apply(&t, m))
}

/// The error names `file` (or, for a folder, a file in it) and a position: a line (`line N`)
/// or a field.
fn names_file_and_position(e: &Error, file: &Path) -> Result<(), String> {
    let f = file.display().to_string();
    let msg = e.to_string();
    let ok = match e {
        Error::Input(i) => {
            i.source.contains(&f)
                && (!i.field.is_empty()
                    || i.value.starts_with("line ")
                    || i.value.contains("line "))
        }
        // A file that cannot be read (not UTF-8...) names its path.
        Error::Io { path, .. } => path.starts_with(file),
        _ => false,
    };
    if ok && !msg.contains('\n') {
        Ok(())
    } else {
        Err(format!(
            "vague error (must name {f} and a line or field, on one line): {msg}"
        ))
    }
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 200,
        ..Config::default()
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, text).unwrap();
    p
}

fn check<T>(
    r: Result<T, Error>,
    file: &Path,
    valid: impl Fn(&T) -> Result<(), String>,
) -> Result<(), TestCaseError> {
    match r {
        Ok(v) => valid(&v).map_err(TestCaseError::fail),
        Err(e) => names_file_and_position(&e, file).map_err(TestCaseError::fail),
    }
}

fn tire_ok(t: &TireSet) -> Result<(), String> {
    // A set read from a file writes and reads back (its values are the validated ones).
    TireSet::from_toml(&t.to_toml())
        .map(|_| ())
        .map_err(|e| format!("accepted tire set does not read back: {e}"))
}

fn vehicle_ok(v: &Vehicle) -> Result<(), String> {
    v.validate()
        .map_err(|e| format!("accepted vehicle does not validate: {e}"))
}

fn truck_ok(t: &tirelab::Truck) -> Result<(), String> {
    vehicle_ok(&t.vehicle)?;
    tire_ok(&t.tires)?;
    for e in &t.effects.0 {
        model_file::check_effect(e, "effects").map_err(|e| format!("accepted effect: {e}"))?;
    }
    Ok(())
}

fn model_text() -> String {
    let effects = tirelab::effects::Effects(vec![tirelab::effects::Effect::parse(
        "speed-dependent-damping:front_c10=1350,front_slope=-82,rear_c10=1225,rear_slope=-25",
        "t",
    )
    .unwrap()]);
    let mut v = Vehicle::fd20();
    v.payload = Some(tirelab::vehicle::Payload::travel(800.0));
    model_file::write(
        &v,
        &TireSet::builtin("mixed").unwrap(),
        "mixed",
        &effects,
        "a model",
    )
}

fn set_ok(s: &MeasuredSet) -> Result<(), String> {
    if s.speeds().len() < limits::MIN_DISTINCT_SPEEDS {
        return Err(format!("accepted a set with {} speeds", s.speeds().len()));
    }
    for &(v, g) in &s.rows {
        limits::SPEED_KMH.check("v", v).map_err(|e| e.to_string())?;
        limits::GAMMA_RMS_MS2
            .check("g", g)
            .map_err(|e| e.to_string())?;
    }
    for t in &s.traces {
        if !s.speeds().contains(&t.speed_kmh) {
            return Err(format!("accepted {} with no γRMS row", t.file));
        }
        if (t.accel_ms2.len() as f64) * t.dt_s < limits::MIN_TRACE_DURATION_S - 1e-9 {
            return Err(format!("accepted the short trace {}", t.file));
        }
        if t.accel_ms2
            .iter()
            .any(|a| limits::TRACE_ACCEL_MS2.check("a", *a).is_err())
        {
            return Err(format!("accepted an implausible sample in {}", t.file));
        }
        if !t.gamma_rms().is_finite() {
            return Err(format!("{}: γRMS is not finite", t.file));
        }
    }
    Ok(())
}

/// A small synthesised measurement set (4 speeds, one run each, with traces), made once.
fn base_set() -> &'static (tempfile::TempDir, Vec<(String, String)>) {
    static SET: OnceLock<(tempfile::TempDir, Vec<(String, String)>)> = OnceLock::new();
    SET.get_or_init(|| {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("set");
        let spec = tirelab::discrepancy::synth::SynthSpec {
            tire: "pneumatic".into(),
            effects: Default::default(),
            noise_ms2: 0.05,
            seed: 5,
            speeds_kmh: vec![8.0, 10.0, 12.0, 15.0],
            runs_per_speed: 1,
            speed_jitter: 0.01,
            traces: true,
            sample_rate_hz: 1000.0,
            forms: vec![],
            coloured_noise: None,
        };
        tirelab::discrepancy::synth::synth(&spec, &out).unwrap();
        let mut files = vec![];
        for name in ["measured.toml", "gamma_rms.csv"] {
            files.push((
                name.to_string(),
                std::fs::read_to_string(out.join(name)).unwrap(),
            ));
        }
        let mut traces: Vec<String> = std::fs::read_dir(out.join("traces"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        traces.sort();
        for n in traces {
            let text = std::fs::read_to_string(out.join("traces").join(&n)).unwrap();
            files.push((format!("traces/{n}"), text));
        }
        (d, files)
    })
}

fn journal_header() -> JournalHeader {
    JournalHeader {
        tirelab_journal: tirelab::optimise::JOURNAL_VERSION,
        study: "s".into(),
        run: "r".into(),
        optimiser: "cmaes".into(),
        seed: 7,
        fingerprint: "abc123".into(),
        inputs: vec![],
    }
}

fn journal_text() -> String {
    let seal = |json: String| tirelab::checksum::seal(&json) + "\n";
    let mut s = seal(serde_json::to_string(&journal_header()).unwrap());
    for i in 0..4 {
        let e = JournalEntry {
            index: i,
            proposed: vec![0.25 * i as f64, 0.5],
            projected: vec![0.25 * i as f64, 0.5],
            projection_distance: 0.0,
            objective: if i == 2 { None } else { Some(3.1 + i as f64) },
            mean_gamma_rms_ms2: Some(3.0),
            gamma_rms_ms2: vec![2.5, 3.5],
            failed: (i == 2).then(|| "no static equilibrium".to_string()),
            time_s: 0.01,
            violation: None,
            failed_constraints: None,
            constraints: None,
            objectives: None,
        };
        s += &seal(serde_json::to_string(&e).unwrap());
    }
    s
}

/// The study files the properties start from: every shipped study (studies/, at least 12:
/// parametric, single-objective, Pareto and robust optimisation studies) and a grouped
/// multi-objective study (studies/pareto.toml with a front per run, as tests/pareto.rs runs it),
/// which no shipped study is. Names and texts, read once.
fn study_bases() -> &'static [(String, String)] {
    static BASES: OnceLock<Vec<(String, String)>> = OnceLock::new();
    BASES.get_or_init(|| {
        let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
        let files = common::files_in(&studies, "toml");
        assert!(
            files.len() >= 12,
            "{} studies in {}",
            files.len(),
            studies.display()
        );
        let mut bases: Vec<(String, String)> = files
            .iter()
            .map(|f| {
                let name = f.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read_to_string(f).unwrap())
            })
            .collect();
        let pareto = &bases.iter().find(|(n, _)| n == "pareto.toml").unwrap().1;
        let mut v: toml::Value = toml::from_str(pareto).unwrap();
        for r in v["runs"].as_array_mut().unwrap() {
            let name = r["name"].clone();
            r.as_table_mut().unwrap().insert("group".into(), name);
        }
        bases.push(("pareto.toml (grouped)".into(), toml::to_string(&v).unwrap()));
        bases
    })
}

/// A range of the "accepted" column of docs/reference/study-files.md.
#[derive(Debug, Clone, Copy)]
struct Range {
    lo: f64,
    lo_open: bool,
    hi: f64,
    hi_open: bool,
}

impl Range {
    fn holds(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.lo_open {
                x > self.lo
            } else {
                x >= self.lo
            })
            && (if self.hi_open {
                x < self.hi
            } else {
                x <= self.hi
            })
    }
}

/// The first range the text states: `[lo, hi]` (either end open with `(` `)`), `>= lo`, or
/// "finite".
fn parse_range(accepted: &str) -> Option<Range> {
    let num = |t: &str| t.trim().parse::<f64>().ok();
    for (i, c) in accepted.char_indices() {
        if c == '[' || c == '(' {
            let rest = &accepted[i + 1..];
            let Some(end) = rest.find([']', ')']) else {
                continue;
            };
            let Some((a, b)) = rest[..end].split_once(',') else {
                continue;
            };
            if let (Some(lo), Some(hi)) = (num(a), num(b)) {
                return Some(Range {
                    lo,
                    lo_open: c == '(',
                    hi,
                    hi_open: rest[end..].starts_with(')'),
                });
            }
        }
    }
    if let Some(rest) = accepted.trim().strip_prefix(">= ") {
        let lo = num(rest.split([' ', ';']).next().unwrap())?;
        return Some(Range {
            lo,
            lo_open: false,
            hi: f64::INFINITY,
            hi_open: false,
        });
    }
    if accepted.contains("finite") {
        return Some(Range {
            lo: f64::NEG_INFINITY,
            lo_open: false,
            hi: f64::INFINITY,
            hi_open: false,
        });
    }
    None
}

/// A numeric key's documented rule: its range, whether it is an integer, the text.
#[derive(Debug, Clone)]
struct Rule {
    range: Range,
    integer: bool,
    accepted: String,
}

/// The numeric keys of docs/reference/study-files.md with a range, by study kind and dotted key
/// (`runs[].budget`): the statement of the rule a user reads, parsed from the page's tables
/// (not from src/study/keys.rs, which generates it).
fn documented_rules() -> &'static std::collections::BTreeMap<(String, String), Rule> {
    static RULES: OnceLock<std::collections::BTreeMap<(String, String), Rule>> = OnceLock::new();
    RULES.get_or_init(|| {
        let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference/study-files.md");
        let text = std::fs::read_to_string(&doc).unwrap();
        let mut kind = String::new();
        let mut rules = std::collections::BTreeMap::new();
        for line in text.lines() {
            if let Some(h) = line.strip_prefix("## ") {
                kind = h
                    .split('`')
                    .nth(1)
                    .unwrap_or("")
                    .replace("kind = ", "")
                    .replace('"', "");
                continue;
            }
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            // | key | type | unit | default | accepted | meaning |
            if cells.len() != 8 || !cells[1].starts_with('`') {
                continue;
            }
            let (key, ty, accepted) = (cells[1].trim_matches('`'), cells[2], cells[5]);
            let numeric = ty.contains("number") || ty == "integer";
            if let (true, Some(range)) = (numeric, parse_range(accepted)) {
                let rule = Rule {
                    range,
                    integer: ty == "integer",
                    accepted: accepted.into(),
                };
                rules.insert((kind.clone(), key.to_string()), rule);
            }
        }
        rules
    })
}

/// The documented key a dotted path of a study of `kind` is stated under: `[base]` takes the
/// `variants[].*` keys, `front_law` / `rear_law` the `law.*` keys, a run's `design` /
/// `constraints` the problem's.
fn documented_key(kind: &str, generic: &str) -> String {
    let mut k = generic.to_string();
    if kind == "parametric" {
        if let Some(rest) = k.strip_prefix("base.") {
            k = format!("variants[].{rest}");
        }
        for side in ["front_law.", "rear_law."] {
            k = k.replace(side, "law.");
        }
    } else {
        for part in ["design.", "constraints."] {
            k = k.replace(&format!("runs[].{part}"), &format!("problem.{part}"));
        }
    }
    k
}

/// One step of a path into a TOML value.
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    At(usize),
}

/// A number of a study file under a documented range.
#[derive(Debug, Clone)]
struct Slot {
    /// Where it is in the parsed file.
    at: Vec<Step>,
    /// The key as an error names it: `runs[1].budget` (an element of a number array: the
    /// array's key).
    path: String,
    range: Range,
    integer: bool,
    doc: String,
}

/// Every number of `text` (scalars, elements of number arrays) whose key has a documented range.
fn ranged_numbers(text: &str) -> Vec<Slot> {
    fn walk(
        v: &toml::Value,
        at: &mut Vec<Step>,
        path: &str,
        generic: &str,
        kind: &str,
        out: &mut Vec<Slot>,
    ) {
        match v {
            toml::Value::Table(t) => {
                for (k, x) in t {
                    let join = |p: &str| {
                        if p.is_empty() {
                            k.clone()
                        } else {
                            format!("{p}.{k}")
                        }
                    };
                    at.push(Step::Key(k.clone()));
                    walk(x, at, &join(path), &join(generic), kind, out);
                    at.pop();
                }
            }
            toml::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    at.push(Step::At(i));
                    if x.is_table() {
                        walk(
                            x,
                            at,
                            &format!("{path}[{i}]"),
                            &format!("{generic}[]"),
                            kind,
                            out,
                        );
                    } else {
                        walk(x, at, path, generic, kind, out);
                    }
                    at.pop();
                }
            }
            toml::Value::Integer(_) | toml::Value::Float(_) => {
                let key = documented_key(kind, generic);
                if let Some(rule) = documented_rules().get(&(kind.to_string(), key.clone())) {
                    out.push(Slot {
                        at: at.clone(),
                        path: path.to_string(),
                        range: rule.range,
                        integer: rule.integer,
                        doc: format!("`{key}`: {}", rule.accepted),
                    });
                }
            }
            _ => {}
        }
    }
    let v: toml::Value = toml::from_str(text).unwrap();
    let kind = v
        .get("kind")
        .and_then(|k| k.as_str())
        .unwrap_or("parametric")
        .to_string();
    let mut out = vec![];
    walk(&v, &mut vec![], "", "", &kind, &mut out);
    out
}

/// `text` with the number at `at` replaced by `value` (the file written anew from its parse).
fn with_number(text: &str, at: &[Step], value: toml::Value) -> String {
    let mut v: toml::Value = toml::from_str(text).unwrap();
    let mut x = &mut v;
    for s in at {
        x = match s {
            Step::Key(k) => x.get_mut(k.as_str()).unwrap(),
            Step::At(i) => x.get_mut(*i).unwrap(),
        };
    }
    *x = value;
    toml::to_string(&v).unwrap()
}

/// A number drawn against a range: at, just inside and just outside each end, anywhere inside,
/// far outside, not finite.
#[derive(Debug, Clone)]
enum Draw {
    AtLow,
    AtHigh,
    BelowLow,
    AboveHigh,
    Inside(f64),
    FarOut(bool),
    NotFinite(usize),
}

fn drawn_number() -> impl Strategy<Value = Draw> {
    prop_oneof![
        1 => Just(Draw::AtLow),
        1 => Just(Draw::AtHigh),
        2 => Just(Draw::BelowLow),
        2 => Just(Draw::AboveHigh),
        3 => (0.0..1.0f64).prop_map(Draw::Inside),
        1 => any::<bool>().prop_map(Draw::FarOut),
        1 => (0usize..3).prop_map(Draw::NotFinite),
    ]
}

impl Draw {
    /// The value written (an integer for an integer key) and whether the documented range holds.
    fn value(&self, r: &Range, integer: bool) -> (toml::Value, bool) {
        // A bounded stand-in for an unbounded end, for drawing inside.
        let lo = if r.lo.is_finite() { r.lo } else { -1e6 };
        let hi = if r.hi.is_finite() {
            r.hi
        } else {
            lo.abs().max(1.0) * 1e3
        };
        // Just outside an end: a relative step (the bounds are exact in the code and the doc).
        let step = |b: f64| {
            if integer {
                1.0
            } else {
                b.abs().max(1.0) * 1e-6
            }
        };
        let x = match self {
            Draw::AtLow => lo,
            Draw::AtHigh => hi,
            Draw::BelowLow => lo - step(lo),
            Draw::AboveHigh => hi + step(hi),
            Draw::Inside(u) => lo + u * (hi - lo),
            Draw::FarOut(low) => {
                if *low {
                    -1e15
                } else {
                    1e15
                }
            }
            Draw::NotFinite(i) => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][*i],
        };
        if integer {
            if !x.is_finite() {
                // An integer key cannot hold nan: a float in its place, refused by type.
                return (toml::Value::Float(x), false);
            }
            let n = x.round().clamp(-9e15, 9e15) as i64;
            (toml::Value::Integer(n), r.holds(n as f64))
        } else {
            (toml::Value::Float(x), r.holds(x))
        }
    }
}

proptest! {
    #![proptest_config(config(1024))]

    #[test]
    fn tire_files(ms in prop::collection::vec(mutation(), 1..4), which in 0usize..3) {
        let name = tirelab::tire::BUILTIN_TIRE_SETS[which];
        let text = mutated(&TireSet::builtin(name).unwrap().to_toml(), &ms);
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "t.toml", &text);
        check(TireSet::load(p.to_str().unwrap()), &p, tire_ok)?;
    }

    #[test]
    fn vehicle_files(ms in prop::collection::vec(mutation(), 1..4)) {
        let mut v = Vehicle::fd20();
        if ms.len() == 2 {
            v.payload = Some(tirelab::vehicle::Payload::travel(2000.0));
        }
        let text = mutated(&v.to_toml(), &ms);
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "v.toml", &text);
        check(Vehicle::load(p.to_str().unwrap()), &p, vehicle_ok)?;
    }

    #[test]
    fn model_files(ms in prop::collection::vec(mutation(), 1..4), inline in any::<bool>()) {
        let d = tempfile::tempdir().unwrap();
        let base = if inline {
            model_text()
        } else {
            write(d.path(), "tires/t.toml", &TireSet::builtin("solid").unwrap().to_toml());
            write(d.path(), "trucks/v.toml", &Vehicle::fd20().to_toml());
            "tire_file = \"../tires/t.toml\"\nvehicle_file = \"../trucks/v.toml\"\n\
             [[effects]]\nname = \"mast-mode\"\nmass_kg = 300\nfreq_hz = 4.5\n\
             [[effects]]\nname = \"obstacle-height\"\nheight_m = 0.012\n"
                .to_string()
        };
        let p = write(d.path(), "models/m.toml", &mutated(&base, &ms));
        match model_file::load(&p) {
            Ok(t) => truck_ok(&t).map_err(TestCaseError::fail)?,
            // A broken referenced file is named instead of the model file: both are fine.
            Err(e) => {
                let msg = e.to_string();
                if !(msg.contains("tires/t.toml") || msg.contains("trucks/v.toml")) {
                    names_file_and_position(&e, &p).map_err(TestCaseError::fail)?;
                }
            }
        }
    }

    #[test]
    fn random_text_in_toml_readers(text in "[ -~\n]{0,300}") {
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "x.toml", &text);
        check(TireSet::load(p.to_str().unwrap()), &p, tire_ok)?;
        check(Vehicle::load(p.to_str().unwrap()), &p, vehicle_ok)?;
        check(model_file::load(&p), &p, truck_ok)?;
        check(AnyStudy::load(&p), &p, |_| Ok(()))?;
        let j = write(d.path(), "journal.jsonl", &text);
        check(journal::read(&j, &journal_header()), &j, |_| Ok(()))?;
    }
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn study_files(ms in prop::collection::vec(mutation(), 1..4), which in any::<Index>()) {
        let (name, base) = &study_bases()[which.index(study_bases().len())];
        let text = mutated(base, &ms);
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "s.toml", &text);
        check(AnyStudy::load(&p), &p, |s| {
            // An accepted study can say what it will do.
            let _ = s.summary();
            Ok(())
        })
        .map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
    }

    #[test]
    fn study_numbers_against_the_documented_ranges(
        which in any::<Index>(),
        key in any::<Index>(),
        draw in drawn_number(),
    ) {
        let (name, base) = &study_bases()[which.index(study_bases().len())];
        let slots = ranged_numbers(base);
        prop_assume!(!slots.is_empty());
        let slot = &slots[key.index(slots.len())];
        let (value, inside) = draw.value(&slot.range, slot.integer);
        let text = with_number(base, &slot.at, value.clone());
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "s.toml", &text);
        let shown = match &value {
            toml::Value::Float(f) => format!("{f}"),
            v => v.to_string(),
        };
        let what = format!("{name}: {} = {shown} (documented {})", slot.path, slot.doc);
        match (AnyStudy::load(&p), inside) {
            (Ok(_), true) => {}
            (Ok(_), false) => {
                return Err(TestCaseError::fail(format!(
                    "{what}: outside the documented range, accepted"
                )))
            }
            (Err(e), inside) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n'), "{what}: {msg}");
                let range_refusal = msg.contains(&format!("{} = ", slot.path));
                if inside {
                    // Inside the range, refused by another rule only (the bounds of a pair in
                    // order, speeds not twice, a constraint the design space cannot meet...),
                    // never for this key's own range.
                    let own_range = range_refusal
                        && msg.contains("must be")
                        && !msg.contains("<=")
                        && !msg.contains("twice");
                    prop_assert!(
                        !own_range,
                        "{what}: inside the documented range, refused for it: {msg}"
                    );
                } else {
                    // The refusal names the file and the key as written (with its index), or
                    // for a value its type cannot hold (a negative count), the line that holds it.
                    let leaf = slot.path.rsplit('.').next().unwrap();
                    let line = msg.contains(" line ") && msg.contains(&format!("`{leaf} = "));
                    // A problem key a run's own `constraints` table inherits is named as the
                    // run's (runs[0].constraints.x for problem.constraints.x): the key, in the
                    // table the run validates.
                    let inherited = msg.contains(&format!(".{leaf} = "));
                    prop_assert!(
                        msg.contains(&p.display().to_string()) && (range_refusal || line || inherited),
                        "{what}: the refusal does not name {}: {msg}", slot.path
                    );
                }
            }
        }
    }

    #[test]
    fn journals(ms in prop::collection::vec(mutation(), 1..4)) {
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "j.jsonl", &mutated(&journal_text(), &ms));
        check(journal::read(&p, &journal_header()), &p, |replay| {
            // A journal with nothing replayable (no file) reads as `None`.
            let Some(replay) = replay else { return Ok(()) };
            replay
                .entries
                .iter()
                .enumerate()
                .all(|(i, e)| e.index == i)
                .then_some(())
                .ok_or_else(|| "entries out of sequence".to_string())
        })?;
    }

    #[test]
    fn measurement_sets(ms in prop::collection::vec(mutation(), 1..4), which in any::<Index>()) {
        let (_, files) = base_set();
        let d = tempfile::tempdir().unwrap();
        let k = which.index(files.len());
        for (i, (name, text)) in files.iter().enumerate() {
            let t = if i == k { mutated(text, &ms) } else { text.clone() };
            write(d.path(), name, &t);
        }
        // The error may name another file of the set (a γRMS row deleted: its trace has no
        // row left), always inside the set.
        match MeasuredSet::load(d.path()) {
            Ok(s) => set_ok(&s).map_err(TestCaseError::fail)?,
            Err(e) => names_file_and_position(&e, d.path()).map_err(TestCaseError::fail)?,
        }
    }
}

/// The unmutated bases are valid: the properties above start from files the readers accept.
#[test]
fn the_bases_are_valid() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "m.toml", &model_text());
    truck_ok(&model_file::load(&p).unwrap()).unwrap();
    let p = write(d.path(), "j.jsonl", &journal_text());
    assert_eq!(
        journal::read(&p, &journal_header())
            .unwrap()
            .map(|r| r.entries.len()),
        Some(4)
    );
    let (_, files) = base_set();
    for (name, text) in files {
        write(d.path(), &format!("set/{name}"), text);
    }
    set_ok(&MeasuredSet::load(&d.path().join("set")).unwrap()).unwrap();
    assert_eq!(numbers("a = -1.5e-3, b=2"), vec![(4, 11), (15, 16)]);
}
