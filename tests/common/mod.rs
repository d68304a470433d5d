//! Helpers shared by the integration tests that drive the CLI (`mod common;` in each).

// Each test binary uses some of these helpers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

/// The variables of a batch scheduler or a thread pool that change what a run does: inside a
/// Slurm array task or a Kubernetes Indexed Job pod every study would run as a shard (and write
/// no results.json), and `RAYON_NUM_THREADS` sets the worker count. [`hermetic`] also removes
/// every other `SLURM_*` variable of the test's own environment.
pub const SCHEDULER_VARIABLES: [&str; 9] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_JOB_ID",
    "SLURM_JOB_ID",
    "JOB_COMPLETION_INDEX",
    "RAYON_NUM_THREADS",
];

/// The files of `dir` whose extension is `ext`, sorted: the tests' scans of the test sources,
/// the manual's pages and the shipped studies.
pub fn files_in(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    files.sort();
    files
}

/// `c` without the scheduler's variables, so that a test runs the same inside a batch task. A
/// test that wants one sets it on the command after this.
pub fn hermetic(c: &mut Command) -> &mut Command {
    for v in SCHEDULER_VARIABLES {
        c.env_remove(v);
    }
    for (k, _) in std::env::vars_os() {
        if k.to_str().is_some_and(|k| k.starts_with("SLURM_")) {
            c.env_remove(k);
        }
    }
    c
}

/// The built `tirelab` binary, hermetic, without backtraces (a panic shows as one "panicked"
/// line). Every test that runs the binary starts from this command or from [`sh`]: the guard
/// `every_child_process_starts_from_the_hermetic_helpers` (tests/faults.rs) fails on any other
/// `Command::new` in tests/.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tirelab"));
    hermetic(&mut c).env("RUST_BACKTRACE", "0");
    c
}

/// `sh -c script`, hermetic (its children inherit the cleaned environment), with the built
/// binary's folder first on `PATH` so that the script's `tirelab` is this build.
pub fn sh(script: &str) -> Command {
    let bin = Path::new(env!("CARGO_BIN_EXE_tirelab"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut c = Command::new("sh");
    hermetic(&mut c)
        .args(["-c", script])
        .env("PATH", path)
        .env("RUST_BACKTRACE", "0");
    c
}

/// Send SIGINT (Ctrl-C) to process `pid` with kill(1).
pub fn sigint(pid: u32) {
    let s = Command::new("kill")
        .args(["-INT", &pid.to_string()])
        .status()
        .unwrap();
    assert!(s.success(), "kill -INT {pid}: {s}");
}

/// Poll (every 2 ms) until `ready()` holds: a fault test waits for what the program did (a lock
/// file, journal lines), never for a length of time. Fails if `child` ends first (the run was
/// too short to be interrupted: the test would prove nothing), or after 120 s (a last-resort
/// guard against a hung run, not a timing).
pub fn wait_until(child: &mut Child, what: &str, mut ready: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before {what}");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "still waiting for {what} after 120 s: the run hangs"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// [`wait_until`] the file `path` exists.
pub fn wait_for_file(child: &mut Child, path: &Path) {
    wait_until(child, &format!("{} appeared", path.display()), || {
        path.exists()
    });
}

/// Run the built `tirelab` binary ([`bin`]) with `args`.
pub fn tirelab(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// `tirelab study --check` on a study file with this text must fail with exit 2, one line on
/// stderr, no panic, and every needle in the message.
pub fn check_fails(text: &str, needles: &[&str]) {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("s.toml");
    std::fs::write(&f, text).unwrap();
    let o = tirelab(&["study", "--check", f.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in {e}");
    }
}

/// `text` with every run of whitespace made one space: a figure of a wrapped paragraph (a study
/// description, a guide page) reads the same wherever its line breaks.
pub fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A figure as a text prints it (`figure`, e.g. "2.338") is `value` rounded to the decimals
/// printed, and `text` holds it as a number of its own (not inside a longer one): the test fails
/// when either the text or the code drifts. `what` names the figure in the message.
pub fn assert_printed(text: &str, what: &str, value: f64, figure: &str) {
    let decimals = figure.split_once('.').map_or(0, |(_, d)| d.len());
    let got = format!("{value:.decimals$}");
    assert_eq!(
        got, figure,
        "{what}: the code gives {value} ({got} at the printed precision), the text prints {figure}"
    );
    let text = one_line(text);
    let number_char = |c: Option<char>| c.is_some_and(|c| c.is_ascii_digit() || c == '.');
    let stands_alone = text.match_indices(figure).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let mut after = text[i + figure.len()..].chars();
        let (a, b) = (after.next(), after.next());
        // A full stop after the figure ends the sentence unless a digit follows it.
        !(number_char(before)
            || a.is_some_and(|c| c.is_ascii_digit())
            || (a == Some('.') && b.is_some_and(|c| c.is_ascii_digit())))
    });
    assert!(stands_alone, "{what}: the text does not print {figure}");
}

/// `studies/robust.toml` with a sample of 4, its first `runs` runs and `budget` evaluations each,
/// written to `dir/robust.toml` (CI time): the same robust problem, conditions and pool.
pub fn short_robust_study(dir: &Path, runs: usize, budget: i64) -> PathBuf {
    let text = std::fs::read_to_string("studies/robust.toml").unwrap();
    let mut v: toml::Value = toml::from_str(&text).unwrap();
    v["problem"]["robust"]["samples"] = toml::Value::Integer(4);
    let all = v["runs"].as_array_mut().unwrap();
    assert!(
        all.len() >= runs,
        "studies/robust.toml has {} runs",
        all.len()
    );
    all.truncate(runs);
    for r in all.iter_mut() {
        r["budget"] = toml::Value::Integer(budget);
    }
    let f = dir.join("robust.toml");
    std::fs::write(&f, toml::to_string(&v).unwrap()).unwrap();
    f
}
