//! Property tests on every reader (no input may panic one): tire, vehicle, model and study TOML,
//! the optimisation journal, `gamma_rms.csv` and trace CSVs. Each starts from a valid file and
//! mutates it (lines deleted, duplicated, swapped; characters flipped; numbers replaced by
//! extreme, NaN, huge or negative values; truncation), or feeds random text. A reader must not
//! panic (proptest fails the case if it does), and must return either a value that validates or
//! an error naming the file and a position (a line or a field).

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
    fn study_files(ms in prop::collection::vec(mutation(), 1..4), which in 0usize..5) {
        let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
        let mut names: Vec<PathBuf> = std::fs::read_dir(&studies)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        names.sort();
        let src = &names[which % names.len()];
        let text = mutated(&std::fs::read_to_string(src).unwrap(), &ms);
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "s.toml", &text);
        check(AnyStudy::load(&p), &p, |s| {
            // An accepted study can say what it will do.
            let _ = s.summary();
            Ok(())
        })?;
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
