//! Outputs that survive faults and each other: standard output full or closed,
//! a write that fails half-way (atomic outputs), two runs into one folder (the lock), a resume
//! after an input changed (the fingerprint), a killed resume (the journal appends), Ctrl-C, and
//! the optimisation studies' integrator flags; and the guard that every test runs its child
//! processes through the hermetic helpers of tests/common/mod.rs.
//!
//! The interrupted runs are synchronised on what the program does (the lock file, a number of
//! journal entries), never on a length of time, and each is long enough that it is certainly
//! still running when the signal lands: docs/testing/faults.md.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};

mod common;
use common::{bin, sigint, tirelab};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit `code`, one line on stderr starting with "error:" and holding every needle, no panic.
fn fails(o: &Output, code: i32, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    assert!(!e.contains("panicked"), "panic: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    assert!(e.starts_with("error:"), "{e}");
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in: {e}");
    }
}

/// The small optimisation study of tests/optimise.rs, with a vehicle file beside it.
const STUDY: &str = r#"
schema_version = 1
name = "fault-test"
kind = "optimise"
[problem]
tire = "pneumatic"
vehicle = "v.toml"
speeds_kmh = SPEEDS
[problem.design]
family = "quadratic"
c1_n_per_cm = [2000, 9000]
c2_n_per_cm2 = [-1500, 1500]
[problem.constraints]
max_static_deflection_cm = 1.6
min_stiffness_n_per_cm = 1000
[[runs]]
name = "cma"
optimiser = "cmaes"
seed = 3
budget = BUDGET
"#;

/// The speeds of the quick study: 4 simulations an evaluation.
const QUICK: &str = "[4, 7, 10, 13]";

/// The speeds of a study a test interrupts: 131 simulations an evaluation, ~45 ms of work on one
/// core, so that a run of 30 or 40 evaluations on [`THREADS`] threads still has ~0.5 s or more of
/// work left when the test has seen its first entries (against the milliseconds from seeing
/// them to the signal), whatever the machine's core count.
const SLOW: &str = "\"2:15:0.1\"";

/// The threads of an interrupted run: fixed, so that its length does not shrink on a machine with
/// more cores.
const THREADS: &str = "2";

/// A folder with the study (speeds `speeds`, budget `budget`) and its vehicle file; returns
/// (folder, study file).
fn study_dir_with(speeds: &str, budget: usize) -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let v = tirelab(&["vehicle", "show"]);
    assert!(v.status.success());
    std::fs::write(d.path().join("v.toml"), &v.stdout).unwrap();
    let f = d.path().join("o.toml");
    let text = STUDY
        .replace("BUDGET", &budget.to_string())
        .replace("SPEEDS", speeds);
    std::fs::write(&f, text).unwrap();
    (d, f)
}

/// The quick study (4 speeds) with budget `budget`.
fn study_dir(budget: usize) -> (tempfile::TempDir, PathBuf) {
    study_dir_with(QUICK, budget)
}

fn study_args<'a>(f: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "study",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    a.extend_from_slice(extra);
    a
}

/// A study run in the background on [`THREADS`] threads (unless `extra` says), its stderr
/// piped.
fn spawn_study(f: &Path, out: &Path, extra: &[&str]) -> Child {
    let threads: &[&str] = if extra.contains(&"--threads") {
        &[]
    } else {
        &["--threads", THREADS]
    };
    bin()
        .args(study_args(f, out, extra))
        .args(threads)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Complete entries in a journal (lines after the header).
fn journaled(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.matches('\n').count().saturating_sub(1)
}

/// Wait until the journal holds at least `n` entries; fails if the child ended first.
fn wait_for_entries(child: &mut Child, journal: &Path, n: usize) {
    common::wait_until(child, &format!("{n} journal entries"), || {
        journaled(journal) >= n
    });
}

fn results(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
}

/// results.json without what may change between two runs: timing, threads, replay counts.
fn without_timing(mut v: serde_json::Value) -> serde_json::Value {
    v["timing"] = serde_json::Value::Null;
    for r in v["runs"].as_array_mut().unwrap() {
        r["wall_time_s"] = serde_json::Value::Null;
        r["replayed"] = serde_json::Value::Null;
    }
    v
}

fn temporaries(dir: &Path) -> Vec<String> {
    let mut v = vec![];
    for e in walk(dir) {
        let name = e.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with(".tirelab-") {
            v.push(e.display().to_string());
        }
    }
    v
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut v = vec![];
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        }
        v.push(p);
    }
    v
}

#[test]
fn a_full_standard_output_is_one_line_exit_1_for_every_command() {
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    for args in [
        &["tire", "list"][..],
        &["tire", "show", "solid"],
        &["vehicle", "show"],
        &["modes"],
        &[
            "sweep", "--speeds", "10", "--tire", "solid", "--format", "csv",
        ],
        &["simulate", "--speed", "10"],
        &["study", "--list", "studies"],
        &["--help"],
    ] {
        let o = bin().args(args).stdout(full()).output().unwrap();
        fails(&o, 1, &["standard output", "No space left on device"]);
    }
    // An --out file on a full device: named, exit 1, and the device is still a device.
    let o = tirelab(&["modes", "--out", "/dev/full"]);
    fails(&o, 1, &["/dev/full: cannot write"]);
    assert!(!Path::new("/dev/full").is_file());
}

#[test]
fn a_closed_pipe_ends_quietly() {
    // The case that once failed: more output than a pipe holds, the reader leaves after one line.
    let mut child = bin()
        .args([
            "sweep",
            "--speeds",
            "2:15:0.02",
            "--tire",
            "solid",
            "--format",
            "csv",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert!(line.starts_with("tire,speed_kmh"), "{line}");
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(
        matches!(status.code(), Some(0) | Some(141)),
        "{status:?}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.is_empty(), "{err}");
}

#[test]
fn a_failed_rerun_leaves_the_previous_results_and_nothing_partial() {
    let (d, f) = study_dir(4);
    let out = d.path().join("out");
    let o = tirelab(&study_args(&f, &out, &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    let good = std::fs::read(out.join("results.json")).unwrap();
    // The rerun may write no file over a limit just above the journal's size (RLIMIT_FSIZE in
    // sh's 512-byte blocks; SIGXFSZ ignored, so the write fails with EFBIG as on a full disk):
    // the journal is written, results.json (larger) cannot be.
    let journal = std::fs::metadata(out.join("journals/cma.jsonl"))
        .unwrap()
        .len() as usize;
    let blocks = journal / 512 + 2;
    assert!(
        good.len() > blocks * 512,
        "{} vs {}",
        good.len(),
        blocks * 512
    );
    let args = study_args(&f, &out, &[])
        .iter()
        .map(|a| format!("'{a}'"))
        .collect::<Vec<_>>()
        .join(" ");
    // `tirelab` on the helper's PATH is this build.
    let o = common::sh(&format!(
        "trap '' XFSZ; ulimit -f {blocks}; exec tirelab {args}"
    ))
    .output()
    .unwrap();
    fails(&o, 1, &["results.json: cannot write", "too large"]);
    assert_eq!(std::fs::read(out.join("results.json")).unwrap(), good);
    assert_eq!(temporaries(&out), Vec::<String>::new());
    // A parent that is a file is named as such.
    let o = tirelab(&study_args(&f, &out.join("results.json").join("x"), &[]));
    fails(&o, 2, &["results.json: is not a folder"]);
}

#[test]
fn a_second_run_into_the_same_folder_fails_at_once() {
    let (d, f) = study_dir_with(SLOW, 40);
    let out = d.path().join("out");
    let mut first = spawn_study(&f, &out, &[]);
    // The first run holds the lock from before its first entry; 39 evaluations are left.
    wait_for_entries(&mut first, &out.join("journals/cma.jsonl"), 1);
    let o = tirelab(&study_args(&f, &out, &["--resume"]));
    fails(
        &o,
        2,
        &[
            out.to_str().unwrap(),
            "another tirelab run is writing into this folder",
            ".tirelab.lock",
        ],
    );
    // "At once": refused while the first run still holds the lock, not after waiting for it.
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first run ended before the second was refused: the second waited for the lock"
    );
    assert!(first.wait().unwrap().success());
    // The journal is the first run's alone: every line parses.
    let text = std::fs::read_to_string(out.join("journals/cma.jsonl")).unwrap();
    assert_eq!(text.lines().count(), 41);
    for l in text.lines() {
        serde_json::from_str::<serde_json::Value>(l).unwrap();
    }
}

#[test]
fn a_resume_after_an_input_changed_is_refused_naming_it() {
    let (d, f) = study_dir(4);
    let out = d.path().join("out");
    let o = tirelab(&study_args(&f, &out, &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    // Other integrator settings.
    let o = tirelab(&study_args(&f, &out, &["--resume", "--method", "rk4"]));
    fails(
        &o,
        2,
        &[
            "journals/cma.jsonl",
            "the simulation settings",
            "rk4",
            "changed since this journal was written",
        ],
    );
    // The vehicle file: 1 kg more on the chassis.
    let v = d.path().join("v.toml");
    let text = std::fs::read_to_string(&v).unwrap();
    let (key, rest) = text.split_once("mass_kg = ").unwrap();
    let (num, tail) = rest.split_once('\n').unwrap();
    let heavier = num.trim().parse::<f64>().unwrap() + 1.0;
    std::fs::write(&v, format!("{key}mass_kg = {heavier}\n{tail}")).unwrap();
    let o = tirelab(&study_args(&f, &out, &["--resume"]));
    fails(
        &o,
        2,
        &[
            "journals/cma.jsonl",
            "the vehicle file",
            "v.toml",
            "changed since this journal was written",
        ],
    );
    // The study file itself.
    std::fs::write(&v, &text).unwrap();
    let o = tirelab(&study_args(&f, &out, &["--resume"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = std::fs::read_to_string(&f).unwrap();
    std::fs::write(
        &f,
        s.replace(
            "min_stiffness_n_per_cm = 1000",
            "min_stiffness_n_per_cm = 1001",
        ),
    )
    .unwrap();
    let o = tirelab(&study_args(&f, &out, &["--resume"]));
    fails(&o, 2, &["the study file", "o.toml", "changed"]);
}

#[test]
fn killing_a_resume_loses_nothing_that_was_journaled() {
    let budget = 30;
    let (d, f) = study_dir_with(SLOW, budget);
    let full = d.path().join("full");
    let o = tirelab(&study_args(&f, &full, &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    let out = d.path().join("out");
    let journal = out.join("journals/cma.jsonl");
    // Kill (SIGKILL) the first run, then a resume, each once it journaled 6 new entries (with
    // 18 or more evaluations left).
    let mut child = spawn_study(&f, &out, &[]);
    wait_for_entries(&mut child, &journal, 6);
    child.kill().unwrap();
    child.wait().unwrap();
    let after_first = journaled(&journal);
    let mut child = spawn_study(&f, &out, &["--resume"]);
    wait_for_entries(&mut child, &journal, after_first + 6);
    child.kill().unwrap();
    child.wait().unwrap();
    let after_second = journaled(&journal);
    assert!(
        after_second >= after_first + 6,
        "{after_first} -> {after_second}"
    );
    let o = tirelab(&study_args(&f, &out, &["--resume"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let r = results(&out);
    assert!(
        r["runs"][0]["replayed"].as_u64().unwrap() >= after_second as u64,
        "{}",
        r["runs"][0]["replayed"]
    );
    assert_eq!(journaled(&journal), budget);
    assert_eq!(without_timing(r), without_timing(results(&full)));
}

#[test]
fn ctrl_c_stops_an_optimisation_study_cleanly_and_it_resumes() {
    let (d, f) = study_dir_with(SLOW, 40);
    let out = d.path().join("out");
    let journal = out.join("journals/cma.jsonl");
    let mut child = spawn_study(&f, &out, &[]);
    // Ctrl-C once 4 entries are journaled: 36 evaluations are left.
    wait_for_entries(&mut child, &journal, 4);
    sigint(child.id());
    let o = child.wait_with_output().unwrap();
    fails(
        &o,
        130,
        &[
            "interrupted: study fault-test run cma stopped",
            "journals",
            "intact",
            "--resume",
        ],
    );
    // No output file, a journal of whole entries.
    assert!(!out.join("results.json").exists());
    let at_stop = journaled(&journal);
    assert!(std::fs::read_to_string(&journal).unwrap().ends_with('\n'));
    assert!(
        at_stop < 40,
        "{at_stop} entries: the run was not interrupted"
    );
    let o = tirelab(&study_args(&f, &out, &["--resume"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let r = results(&out);
    assert_eq!(r["runs"][0]["replayed"].as_u64().unwrap(), at_stop as u64);
    assert_eq!(r["recommended"][0]["evaluations"], 40);
}

#[test]
fn ctrl_c_stops_a_parametric_study_without_output() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("p.toml");
    // 2 × 5901 speeds: ~12000 simulations of ~0.35 ms, about 4 s of work on one thread.
    std::fs::write(
        &f,
        "schema_version = 1\nname = \"long\"\nkind = \"parametric\"\n[base]\nspeeds_kmh = \"0.5:30:0.005\"\n\
         [[variants]]\nname = \"pneumatic\"\ntire = \"pneumatic\"\n[[variants]]\nname = \"solid\"\ntire = \"solid\"\n",
    )
    .unwrap();
    let out = d.path().join("out");
    // On one thread, so that the run stays long on any machine.
    let mut child = spawn_study(&f, &out, &["--threads", "1"]);
    // Ctrl-C once the lock exists: the handler is installed before the command starts and the
    // lock is taken before the first simulation, so the signal lands while the run simulates.
    common::wait_for_file(&mut child, &out.join(".tirelab.lock"));
    sigint(child.id());
    let o = child.wait_with_output().unwrap();
    fails(
        &o,
        130,
        &["interrupted: study long stopped", "nothing was written"],
    );
    // Nothing left behind: the folder the run created is removed with its lock file.
    assert!(!out.exists());
}

#[test]
fn an_optimisation_study_honours_and_checks_the_integrator_flags() {
    let (d, f) = study_dir(2);
    let run = |extra: &[&str], name: &str| {
        let out = d.path().join(name);
        let o = tirelab(&study_args(&f, &out, extra));
        assert!(o.status.success(), "{}", stderr(&o));
        results(&out)
    };
    let dopri = run(&[], "dopri");
    let rk4 = run(&["--method", "rk4", "--step-ms", "0.5"], "rk4");
    assert_eq!(dopri["method"]["method"], "dopri5");
    assert_eq!(rk4["method"]["method"], "rk4");
    assert_eq!(rk4["method"]["step_s"], 0.0005);
    // The same problem integrated two ways: close (both converged), not bitwise equal.
    let m = |v: &serde_json::Value| v["reference"]["mean_gamma_rms_ms2"].as_f64().unwrap();
    assert_ne!(m(&dopri), m(&rk4));
    assert!(
        (m(&dopri) / m(&rk4) - 1.0).abs() < 0.01,
        "{} {}",
        m(&dopri),
        m(&rk4)
    );
    let tight = run(&["--tolerance", "1e-7"], "tight");
    assert_ne!(m(&tight), m(&dopri));
    // Invalid values are refused as for sweep, by --check too.
    for (flags, needle) in [
        (&["--method", "rk4", "--step-ms", "0"][..], "--step-ms"),
        (&["--tolerance", "-1"], "--tolerance"),
    ] {
        let out = d.path().join("bad");
        fails(&tirelab(&study_args(&f, &out, flags)), 2, &[needle]);
        let mut check = vec!["study", f.to_str().unwrap(), "--check"];
        check.extend_from_slice(flags);
        fails(&tirelab(&check), 2, &[needle]);
        assert!(!out.exists());
    }
}

#[test]
fn bad_input_found_under_the_lock_leaves_no_folder_behind() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("set");
    let o = tirelab(&[
        "synth",
        "--effect",
        "none",
        "--tire",
        "no-such-tire.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    fails(&o, 2, &["no-such-tire.toml"]);
    assert!(!out.exists());
}

/// Hermetic child processes: every test that runs the binary or a shell builds the command with
/// `common::bin()` or `common::sh()`, which remove the scheduler's variables
/// (`common::SCHEDULER_VARIABLES`, every `SLURM_*`); inside a Slurm array task a test that ran
/// the binary directly would run every study as a shard and find no results.json. A source
/// scan: no `Command::new` and no path of the binary outside tests/common/.
#[test]
fn every_child_process_starts_from_the_hermetic_helpers() {
    // Spelt in two pieces, so that this test's own source does not match.
    let needles = [concat!("Command", "::new("), concat!("CARGO_BIN", "_EXE_")];
    let tests = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let files = common::files_in(&tests, "rs");
    assert!(
        files.len() >= 20,
        "{} test files in {}",
        files.len(),
        tests.display()
    );
    let mut found = vec![];
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            if needles.iter().any(|n| line.contains(n)) {
                found.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "child processes built outside tests/common/mod.rs (use common::bin() or common::sh()):\n{}",
        found.join("\n")
    );
    // The helpers remove the variables (explicitly: whatever the test's own environment)...
    for c in [bin(), common::sh("true")] {
        let removed: Vec<_> = c
            .get_envs()
            .filter(|(_, v)| v.is_none())
            .map(|(k, _)| k.to_string_lossy().into_owned())
            .collect();
        for v in common::SCHEDULER_VARIABLES {
            assert!(
                removed.iter().any(|r| r == v),
                "{v} not removed: {removed:?}"
            );
        }
    }
    // ... and a shell's children do not see them (a real check when the suite runs inside a
    // batch task, as .ci/run runs it).
    let o = common::sh("env").output().unwrap();
    let env = String::from_utf8_lossy(&o.stdout);
    for line in env.lines() {
        let name = line.split('=').next().unwrap_or_default();
        assert!(
            !name.starts_with("SLURM_") && !common::SCHEDULER_VARIABLES.contains(&name),
            "{line} reached a child"
        );
    }
}
