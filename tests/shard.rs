//! Sharded studies: a study run as 3 and as 7 shards (separate processes of the
//! built binary) and merged gives the unsharded outputs, `results.json` apart from its wall
//! times; a merge refuses a missing, duplicated or foreign shard; a shard is picked up from a
//! Slurm array task's or a Kubernetes Indexed Job pod's environment; bad shard input is exit 2;
//! a rerun of a shard does only what is left. The same for a sensitivity analysis's sample blocks
//! (Sobol and Morris): the merge gives the unsharded `sensitivity.json` and chart byte for byte.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

/// The built binary, without the scheduler's variables (`common::bin`) unless `env` sets them.
fn tirelab(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = common::bin();
    c.args(args).args(
        ["--quiet"]
            .iter()
            .filter(|_| args[0] == "study" || args[0] == "sensitivity"),
    );
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit 2 with one line on standard error; that line.
fn fails(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

fn chapter5() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("studies/chapter5.toml")
        .display()
        .to_string()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `results.json` with exactly its timing masked: every `wall_time_s` (the study's, and an
/// optimisation's per run) and the thread count of the `timing` block.
fn masked(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let mut in_timing = false;
    let mut masked = 0;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with("\"timing\": {") {
                in_timing = true;
            }
            let hide =
                t.starts_with("\"wall_time_s\": ") || (in_timing && t.starts_with("\"threads\": "));
            if t.starts_with('}') {
                in_timing = false;
            }
            if hide {
                masked += 1;
                let key = &t[..t.find(':').unwrap()];
                format!("{}{key}: <timing>", &l[..l.len() - t.len()])
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(masked >= 2, "no timing block in {}", dir.display());
    out.join("\n")
}

/// Run `study` as `n` shards into `root/n-I`, then merge into `root/merged-n`.
fn shard_and_merge(study: &str, root: &Path, n: usize) -> PathBuf {
    let mut dirs = vec![];
    for i in 0..n {
        let d = root.join(format!("{n}-{i}"));
        ok(&tirelab(
            &[
                "study",
                study,
                "--shard",
                &format!("{i}/{n}"),
                "--out",
                s(&d),
            ],
            &[],
        ));
        dirs.push(d.display().to_string());
    }
    let out = root.join(format!("merged-{n}"));
    let mut args = vec!["merge"];
    args.extend(dirs.iter().map(String::as_str));
    args.extend(["--out", s(&out)]);
    let text = ok(&tirelab(&args, &[]));
    assert!(text.contains(&format!("merged {n} shards")), "{text}");
    out
}

fn files_all(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

#[test]
fn chapter5_as_3_and_7_shards_merges_to_the_unsharded_run() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let whole = d.path().join("whole");
    ok(&tirelab(&["study", &study, "--out", s(&whole)], &[]));
    for n in [3, 7] {
        let merged = shard_and_merge(&study, d.path(), n);
        assert_eq!(masked(&merged), masked(&whole), "{n} shards");
        // Every other output is the same file, byte for byte.
        assert_eq!(files(&merged), files(&whole));
        for f in files(&whole).iter().filter(|f| *f != "results.json") {
            assert!(
                std::fs::read(merged.join(f)).unwrap() == std::fs::read(whole.join(f)).unwrap(),
                "{n} shards: {f} differs"
            );
        }
    }
    // The shards split the 24 x 15 items evenly (dealt by hash rank).
    for i in 0..7 {
        let j = std::fs::read_to_string(d.path().join(format!("7-{i}/shard.jsonl"))).unwrap();
        let items = j.lines().count() - 1;
        assert!(items == 51 || items == 52, "shard {i}: {items}");
    }
}

const OPT: &str = r#"
schema_version = 1
name = "opt-shard"
kind = "optimise"
[problem]
tire = "pneumatic"
speeds_kmh = [4, 7, 10, 13]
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
budget = 12
[[runs]]
name = "rand"
optimiser = "random"
seed = 1
budget = 10
[[runs]]
name = "swarm"
optimiser = "particle-swarm"
seed = 2
budget = 10
"#;

#[test]
fn an_optimisation_as_3_and_7_shards_merges_to_the_unsharded_run() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("o.toml");
    std::fs::write(&f, OPT).unwrap();
    let whole = d.path().join("whole");
    ok(&tirelab(&["study", s(&f), "--out", s(&whole)], &[]));
    for n in [3, 7] {
        let merged = shard_and_merge(s(&f), d.path(), n);
        assert_eq!(masked(&merged), masked(&whole), "{n} shards");
        // The exported tire sets are the same files; the journals the same evaluations.
        for run in ["cma", "rand", "swarm"] {
            let t = format!("tires/{run}.toml");
            assert_eq!(
                std::fs::read_to_string(merged.join(&t)).unwrap(),
                std::fs::read_to_string(whole.join(&t)).unwrap(),
                "{t}"
            );
            let j = format!("journals/{run}.jsonl");
            let n_lines = |p: PathBuf| std::fs::read_to_string(p).unwrap().lines().count();
            assert_eq!(n_lines(merged.join(&j)), n_lines(whole.join(&j)), "{j}");
        }
    }
}

/// A robust study's pooling (a robust run recommending another run's design) is made when the
/// results are assembled, from the runs' results alone: as two shards (each with some of the four
/// runs) and merged, the study gives the whole run's results and tire files, pooled
/// recommendations included.
#[test]
fn a_robust_studys_pooled_recommendations_merge_to_the_unsharded_run() {
    let d = tempfile::tempdir().unwrap();
    let f = common::short_robust_study(d.path(), 4, 100);
    let whole = d.path().join("whole");
    ok(&tirelab(&["study", s(&f), "--out", s(&whole)], &[]));
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("results.json")).unwrap())
            .unwrap();
    let pooled: Vec<&str> = res["recommended"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r.get("design_from").is_some())
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert!(
        !pooled.is_empty(),
        "this study pools no design: the test shows nothing"
    );
    let merged = shard_and_merge(s(&f), d.path(), 2);
    assert_eq!(masked(&merged), masked(&whole));
    for run in ["nominal-1", "robust-1", "nominal-2", "robust-2"] {
        let t = format!("tires/{run}.toml");
        assert_eq!(
            std::fs::read_to_string(merged.join(&t)).unwrap(),
            std::fs::read_to_string(whole.join(&t)).unwrap(),
            "{t}"
        );
    }
}

/// Chapter 5 as 3 shards in `root/3-I`.
fn three_shards(root: &Path, study: &str) -> Vec<PathBuf> {
    (0..3)
        .map(|i| {
            let d = root.join(format!("3-{i}"));
            ok(&tirelab(
                &["study", study, "--shard", &format!("{i}/3"), "--out", s(&d)],
                &[],
            ));
            d
        })
        .collect()
}

fn merge(dirs: &[&Path], out: &Path) -> Output {
    let mut args = vec!["merge"];
    args.extend(dirs.iter().map(|d| s(d)));
    args.extend(["--out", s(out)]);
    tirelab(&args, &[])
}

#[test]
fn a_merge_refuses_missing_duplicated_and_foreign_shards() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let sh = three_shards(d.path(), &study);
    let out = d.path().join("out");
    // Missing: shard 2 not given; the message names it and some of its items.
    let e = fails(&merge(&[&sh[0], &sh[1]], &out));
    assert!(
        e.contains("120 of 360 missing")
            && e.contains("shard 2 of 3 not given")
            && e.contains("'speed|")
            // The four keys listed and the count of the others (docs/guide/clusters.md quotes it).
            && e.contains("and 116 more"),
        "{e}"
    );
    assert!(!out.exists(), "a refused merge writes nothing");
    // Unfinished: a shard journal cut after 10 items.
    let cut = d.path().join("cut");
    std::fs::create_dir(&cut).unwrap();
    let j = std::fs::read_to_string(sh[2].join("shard.jsonl")).unwrap();
    let head: String = j.lines().take(11).map(|l| format!("{l}\n")).collect();
    std::fs::write(cut.join("shard.jsonl"), head).unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &cut], &out));
    assert!(
        e.contains("110 of 360 missing")
            && e.contains("shard 2/3 in")
            && e.contains("unfinished (110 items to go"),
        "{e}"
    );
    // Duplicated: the same folder twice, or a copy of a shard.
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2], &sh[1]], &out));
    assert!(e.contains("given twice"), "{e}");
    let copy = d.path().join("copy");
    std::fs::create_dir(&copy).unwrap();
    std::fs::copy(sh[1].join("shard.jsonl"), copy.join("shard.jsonl")).unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2], &copy], &out));
    assert!(e.contains("shard 1/3 is given twice"), "{e}");
    // Foreign: a shard of an edited copy of the study (one stiffness changed).
    let other = d.path().join("other");
    std::fs::create_dir(&other).unwrap();
    let text = std::fs::read_to_string(&study).unwrap().replacen(
        "stiffness_n_per_cm = 5000",
        "stiffness_n_per_cm = 5100",
        1,
    );
    let f = other.join("chapter5.toml");
    std::fs::write(&f, text).unwrap();
    let foreign = d.path().join("foreign");
    ok(&tirelab(
        &["study", s(&f), "--shard", "2/3", "--out", s(&foreign)],
        &[],
    ));
    let e = fails(&merge(&[&sh[0], &sh[1], &foreign], &out));
    assert!(
        e.contains("not a shard of the same study")
            && e.contains("fingerprint")
            && e.contains("the study file"),
        "{e}"
    );
    // Not a shard folder: named, and left as it was (no lock file).
    let plain = d.path().join("plain");
    std::fs::create_dir(&plain).unwrap();
    let e = fails(&merge(&[&sh[0], &plain], &out));
    assert!(e.contains("no shard.jsonl: not a shard folder"), "{e}");
    assert!(files_all(&plain).is_empty());
    // Into one of the shards: refused.
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2]], &sh[0]));
    assert!(
        e.contains("--out") && e.contains("is the shard folder"),
        "{e}"
    );
    // And the three good ones merge.
    ok(&merge(&[&sh[2], &sh[0], &sh[1]], &out));
}

/// The item keys a shard journaled, sorted.
fn keys(dir: &Path) -> Vec<String> {
    let j = std::fs::read_to_string(dir.join("shard.jsonl")).unwrap();
    let mut k: Vec<String> = j
        .lines()
        .skip(1)
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["key"].as_str().unwrap().to_string()
        })
        .collect();
    k.sort();
    k
}

#[test]
fn the_shard_comes_from_a_slurm_array_or_an_indexed_job() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let flag = d.path().join("flag");
    ok(&tirelab(
        &["study", &study, "--shard", "1/3", "--out", s(&flag)],
        &[],
    ));
    // `sbatch --array=1-3`: task 2 is shard 1 of 3.
    let slurm = d.path().join("slurm");
    let text = ok(&tirelab(
        &["study", &study, "--out", s(&slurm)],
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    ));
    assert!(
        text.contains("shard 1/3 (from SLURM_ARRAY_TASK_ID = 2"),
        "{text}"
    );
    assert_eq!(keys(&slurm), keys(&flag));
    // A Kubernetes Indexed Job's pod 1 of 3.
    let k8s = d.path().join("k8s");
    let text = ok(&tirelab(
        &["study", &study, "--shard-count", "3", "--out", s(&k8s)],
        &[("JOB_COMPLETION_INDEX", "1")],
    ));
    assert!(
        text.contains("shard 1/3 (from JOB_COMPLETION_INDEX = 1"),
        "{text}"
    );
    assert_eq!(keys(&k8s), keys(&flag));
    // Bad values name the variable.
    let bad = d.path().join("bad");
    let e = fails(&tirelab(
        &["study", &study, "--out", s(&bad)],
        &[
            ("SLURM_ARRAY_TASK_ID", "two"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    ));
    assert_eq!(
        e.trim_end(),
        "error: environment: SLURM_ARRAY_TASK_ID = \"two\": not a whole number"
    );
    let e = fails(&tirelab(
        &["study", &study, "--out", s(&bad)],
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    ));
    assert!(
        e.contains("SLURM_ARRAY_TASK_ID = 3: not a task of the array"),
        "{e}"
    );
    let e = fails(&tirelab(
        &["study", &study, "--out", s(&bad)],
        &[("JOB_COMPLETION_INDEX", "1")],
    ));
    assert!(
        e.contains("JOB_COMPLETION_INDEX = 1") && e.contains("--shard-count"),
        "{e}"
    );
    let e = fails(&tirelab(
        &["study", &study, "--out", s(&bad), "--shard-count", "3"],
        &[("JOB_COMPLETION_INDEX", "3")],
    ));
    assert!(
        e.contains("JOB_COMPLETION_INDEX = 3: not below --shard-count 3"),
        "{e}"
    );
    assert!(!bad.exists(), "bad input writes nothing");
}

#[test]
fn bad_shard_flags_are_exit_2_naming_the_flag() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let out = d.path().join("out");
    for (v, why) in [
        ("3/3", "I = 3 is not below N = 3 (0-based, 0 <= I < N)"),
        ("1", "expected I/N"),
        ("x/3", "\"x\" is not a whole number"),
        ("0/0", "N: must be in [1, 10000] shards"),
        ("0/10001", "N: must be in [1, 10000] shards"),
        // A negative index is a value, not an unknown flag.
        ("-1/3", "\"-1\" is not a whole number"),
    ] {
        let e = fails(&tirelab(
            &["study", &study, "--shard", v, "--out", s(&out)],
            &[],
        ));
        assert!(
            e.starts_with(&format!("error: command line: --shard = {v}: ")) && e.contains(why),
            "{v}: {e}"
        );
    }
    assert!(!out.exists(), "bad input writes nothing");
}

#[test]
fn a_rerun_of_a_shard_does_only_what_is_left() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let sh = three_shards(d.path(), &study);
    // Finished: nothing runs, the journal is untouched.
    let before = std::fs::read(sh[1].join("shard.jsonl")).unwrap();
    let text = ok(&tirelab(
        &["study", &study, "--shard", "1/3", "--out", s(&sh[1])],
        &[],
    ));
    assert!(
        text.contains("120 of 360 items; 0 run, 120 skipped"),
        "{text}"
    );
    assert_eq!(std::fs::read(sh[1].join("shard.jsonl")).unwrap(), before);
    // Killed: 40 items and half a line journaled; the rerun does the 80 others.
    let j = String::from_utf8(before.clone()).unwrap();
    let lines: Vec<&str> = j.lines().collect();
    let mut cut: String = lines[..41].iter().map(|l| format!("{l}\n")).collect();
    cut += &lines[41][..20];
    std::fs::write(sh[1].join("shard.jsonl"), cut).unwrap();
    let o = tirelab(
        &["study", &study, "--shard", "1/3", "--out", s(&sh[1])],
        &[],
    );
    let text = ok(&o);
    assert!(
        text.contains("120 of 360 items; 80 run, 40 skipped"),
        "{text}"
    );
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("truncated last line dropped"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(keys(&sh[1]).len(), 120);
    // The resumed shard merges to the unsharded results.
    let whole = d.path().join("whole");
    ok(&tirelab(&["study", &study, "--out", s(&whole)], &[]));
    let merged = d.path().join("merged");
    ok(&merge(&[&sh[0], &sh[1], &sh[2]], &merged));
    assert_eq!(masked(&merged), masked(&whole));
    // Another shard into a finished shard's folder: refused, naming both.
    let e = fails(&tirelab(
        &["study", &study, "--shard", "2/3", "--out", s(&sh[1])],
        &[],
    ));
    assert!(
        e.contains("holds shard 1/3 of this study with another shard (this run is 2/3)"),
        "{e}"
    );
}

#[test]
fn shard_folders_and_the_merge_output_are_locked() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let sh = three_shards(d.path(), &study);
    // A shard still running (its folder locked): a second run into it and a merge both refuse.
    let held = tirelab::fsutil::lock_dir(&sh[1]).unwrap();
    let e = fails(&tirelab(
        &["study", &study, "--shard", "1/3", "--out", s(&sh[1])],
        &[],
    ));
    assert!(e.contains(".tirelab.lock"), "{e}");
    let out = d.path().join("out");
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    assert!(e.contains(".tirelab.lock") && e.contains("3-1"), "{e}");
    drop(held);
    // A merge output another run is writing into.
    let held = tirelab::fsutil::lock_dir(&out).unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    assert!(e.contains(".tirelab.lock") && e.contains("out"), "{e}");
    drop(held);
    ok(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
}

/// The analysis of `OPT` (two variables) with `args`, whole into `root/whole-tag`, and its
/// printed table without the closing timing line.
fn sensitivity_whole(study: &str, args: &[&str], out: &Path) -> String {
    let mut a = vec!["sensitivity", study, "--out", s(out)];
    a.extend_from_slice(args);
    let text = ok(&tirelab(&a, &[]));
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines.last().unwrap().contains("evaluations in"), "{text}");
    lines[..lines.len() - 1].join("\n")
}

/// Shard `i` of `n` of the analysis into `dir`.
fn sensitivity_shard(study: &str, args: &[&str], i: usize, n: usize, dir: &Path) -> Output {
    let shard = format!("{i}/{n}");
    let mut a = vec!["sensitivity", study, "--shard", &shard, "--out", s(dir)];
    a.extend_from_slice(args);
    tirelab(&a, &[])
}

fn opt_study(root: &Path) -> PathBuf {
    let f = root.join("o.toml");
    std::fs::write(&f, OPT).unwrap();
    f
}

const SOBOL: [&str; 4] = ["--samples", "32", "--seed", "5"];

#[test]
fn a_sensitivity_analysis_as_3_and_7_shards_merges_to_the_unsharded_run() {
    let d = tempfile::tempdir().unwrap();
    let f = opt_study(d.path());
    let study = s(&f);
    let morris = [
        "--method",
        "morris",
        "--trajectories",
        "9",
        "--around",
        "centre",
        "--radius",
        "0.3",
    ];
    for (tag, args) in [("sobol", &SOBOL[..]), ("morris", &morris[..])] {
        let whole = d.path().join(format!("whole-{tag}"));
        let table = sensitivity_whole(study, args, &whole);
        for n in [3, 7] {
            let mut dirs = vec![];
            let mut blocks = 0;
            for i in 0..n {
                let dir = d.path().join(format!("{tag}-{n}-{i}"));
                let text = ok(&sensitivity_shard(study, args, i, n, &dir));
                assert!(
                    text.starts_with(&format!("sensitivity of study opt-shard shard {i}/{n}")),
                    "{text}"
                );
                blocks += keys(&dir).len();
                dirs.push(dir);
            }
            // Sobol: 32 rows in blocks of 4; Morris: 9 trajectories, one a block.
            assert_eq!(blocks, if tag == "sobol" { 8 } else { 9 }, "{tag}");
            let merged = d.path().join(format!("{tag}-merged-{n}"));
            let refs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
            let text = ok(&merge(&refs, &merged));
            assert!(
                text.starts_with(&table) && text.contains(&format!("merged {n} shards")),
                "{tag}, {n} shards: the merge prints the table of the unsharded run\n{text}\n{table}"
            );
            assert_eq!(files(&merged), files(&whole), "{tag}, {n} shards");
            for file in ["sensitivity.json", "sensitivity.svg"] {
                assert!(
                    std::fs::read(merged.join(file)).unwrap()
                        == std::fs::read(whole.join(file)).unwrap(),
                    "{tag}, {n} shards: {file} differs"
                );
            }
        }
    }
    // The same shard from a Kubernetes Indexed Job's pod and from a Slurm array task.
    let flag = d.path().join("sobol-3-1");
    for (tag, env) in [
        ("k8s", &[("JOB_COMPLETION_INDEX", "1")][..]),
        (
            "slurm",
            &[
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ][..],
        ),
    ] {
        let dir = d.path().join(tag);
        let mut a = vec!["sensitivity", study, "--out", s(&dir)];
        if tag == "k8s" {
            a.extend(["--shard-count", "3"]);
        }
        a.extend_from_slice(&SOBOL);
        let text = ok(&tirelab(&a, env));
        assert!(text.contains("shard 1/3 (from "), "{text}");
        assert_eq!(keys(&dir), keys(&flag), "{tag}");
    }
}

#[test]
fn a_sensitivity_merge_refuses_mismatched_missing_and_duplicated_shards() {
    let d = tempfile::tempdir().unwrap();
    let f = opt_study(d.path());
    let study = s(&f);
    let sh: Vec<PathBuf> = (0..3)
        .map(|i| {
            let dir = d.path().join(format!("3-{i}"));
            ok(&sensitivity_shard(study, &SOBOL, i, 3, &dir));
            dir
        })
        .collect();
    let out = d.path().join("out");
    // Mismatched: shard 2 of another seed, of other samples, of another method.
    for (tag, args, why) in [
        (
            "seed",
            &["--samples", "32", "--seed", "6"][..],
            "the sensitivity settings differ:|has --seed 6, |has --seed 5",
        ),
        (
            "samples",
            &["--samples", "64", "--seed", "5"][..],
            "the sensitivity settings differ:|has --samples 64, |has --samples 32",
        ),
        (
            "method",
            &["--method", "morris", "--seed", "5", "--samples", "32"][..],
            "has --method \"morris\", |has --method \"sobol\"",
        ),
    ] {
        let other = d.path().join(tag);
        ok(&sensitivity_shard(study, args, 2, 3, &other));
        let e = fails(&merge(&[&sh[0], &sh[1], &other], &out));
        assert!(
            e.contains("not a shard of the same study") && why.split('|').all(|w| e.contains(w)),
            "{tag}: {e}"
        );
    }
    // A shard of the study itself, not of its analysis.
    let st = d.path().join("study-shard");
    ok(&tirelab(
        &["study", study, "--shard", "2/3", "--out", s(&st)],
        &[],
    ));
    let e = fails(&merge(&[&sh[0], &sh[1], &st], &out));
    assert!(e.contains("study-shard is of kind optimise"), "{e}");
    // Missing: shard 2 not given, or cut short (a block lost).
    let e = fails(&merge(&[&sh[0], &sh[1]], &out));
    let n2 = keys(&sh[2]).len();
    assert!(
        e.contains(&format!("items = {n2} of 8 missing"))
            && e.contains("shard 2 of 3 not given")
            && e.contains("'rows|"),
        "{e}"
    );
    let cut = d.path().join("cut");
    std::fs::create_dir(&cut).unwrap();
    let j = std::fs::read_to_string(sh[2].join("shard.jsonl")).unwrap();
    let head: String = j.lines().take(n2).map(|l| format!("{l}\n")).collect();
    std::fs::write(cut.join("shard.jsonl"), head).unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &cut], &out));
    assert!(
        e.contains("items = 1 of 8 missing") && e.contains("unfinished (1 items to go"),
        "{e}"
    );
    // Duplicated: a copy of a shard, and a block journaled twice.
    let copy = d.path().join("copy");
    std::fs::create_dir(&copy).unwrap();
    std::fs::copy(sh[1].join("shard.jsonl"), copy.join("shard.jsonl")).unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2], &copy], &out));
    assert!(e.contains("shard 1/3 is given twice"), "{e}");
    let twice = d.path().join("twice");
    std::fs::create_dir(&twice).unwrap();
    let last = j.lines().last().unwrap();
    std::fs::write(twice.join("shard.jsonl"), format!("{j}{last}\n")).unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &twice], &out));
    assert!(e.contains("journaled twice"), "{e}");
    assert!(!out.exists(), "a refused merge writes nothing");
    // A shard of other settings into a shard's folder: refused, naming the setting.
    let e = fails(&sensitivity_shard(
        study,
        &["--samples", "32", "--seed", "9"],
        1,
        3,
        &sh[1],
    ));
    assert!(
        e.contains("the folder's journal has --seed 5, this run has --seed 9"),
        "{e}"
    );
    ok(&merge(&[&sh[2], &sh[0], &sh[1]], &out));
}

#[test]
fn a_killed_sensitivity_shard_resumes() {
    let d = tempfile::tempdir().unwrap();
    let f = opt_study(d.path());
    let study = s(&f);
    let args = ["--samples", "64", "--seed", "5"];
    let whole = d.path().join("whole");
    sensitivity_whole(study, &args, &whole);
    // Shard 0 of 1 (16 blocks) on one thread, killed (SIGKILL) once it journaled a block: the
    // test waits for the journal's header and first block, not for a time. The 15 blocks left
    // are ~0.35 s of work on one thread (~24 ms a block), against the microseconds from seeing
    // the line to the kill; `done < 16` below fails if the run ever finished first.
    let dir = d.path().join("shard");
    let mut child = common::bin()
        .args(["sensitivity", study, "--shard", "0/1", "--out", s(&dir)])
        .args(args)
        .args(["--threads", "1", "--quiet"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let journal = dir.join("shard.jsonl");
    common::wait_until(&mut child, "a block was journaled", || {
        std::fs::read_to_string(&journal).map_or(0, |j| j.lines().count()) >= 2
    });
    child.kill().unwrap();
    child.wait().unwrap();
    let done = keys(&dir).len();
    assert!(
        (1..16).contains(&done),
        "{done} blocks journaled before the kill"
    );
    // The rerun evaluates only the blocks left, and the merge is the unsharded analysis.
    let o = sensitivity_shard(study, &args, 0, 1, &dir);
    let text = ok(&o);
    assert!(
        text.contains(&format!(
            "16 of 16 items; {} run, {done} skipped",
            16 - done
        )),
        "{text}"
    );
    let merged = d.path().join("merged");
    ok(&merge(&[&dir], &merged));
    assert!(
        std::fs::read(merged.join("sensitivity.json")).unwrap()
            == std::fs::read(whole.join("sensitivity.json")).unwrap(),
        "the resumed shard merges to the unsharded analysis"
    );
}

/// `dir/file` with line `n` (1-based) changed by `edit`.
fn edit_line(path: &Path, n: usize, edit: impl Fn(&str) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let new = edit(&lines[n - 1]);
    assert_ne!(new, lines[n - 1], "the edit changed nothing");
    lines[n - 1] = new;
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn an_edited_journal_line_is_refused_by_the_merge_and_the_rerun_naming_file_and_line() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let sh = three_shards(d.path(), &study);
    let out = d.path().join("out");
    // One value of item 17 of shard 1, edited by hand: the line still parses.
    let journal = sh[1].join("shard.jsonl");
    let good = std::fs::read(&journal).unwrap();
    let line: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&good).lines().nth(16).unwrap()).unwrap();
    let key = line["key"].as_str().unwrap().to_string();
    edit_line(&journal, 17, |l| {
        let (head, tail) = l.split_once("\"gamma_rms_ms2\":").unwrap_or_else(|| {
            l.split_once("\"aw_ms2\":")
                .expect("a γRMS or an EN 13059 value")
        });
        let field = &l[head.len()..l.len() - tail.len()];
        format!("{head}{field}9{tail}")
    });
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    assert!(
        e.starts_with(&format!("error: {}:17: checksum = ", journal.display()))
            && e.contains(&format!("(item '{key}')"))
            && e.contains("the line was edited or damaged")
            && e.contains("rerun the shard"),
        "{e}"
    );
    assert!(!out.exists(), "a refused merge writes nothing");
    // A rerun of the shard refuses it too (it would skip the item as done).
    let e = fails(&tirelab(
        &["study", &study, "--shard", "1/3", "--out", s(&sh[1])],
        &[],
    ));
    assert!(
        e.contains(&format!("{}:17: checksum", journal.display())),
        "{e}"
    );
    // Without that line, the rerun runs the item again and the merge goes through.
    let text = String::from_utf8(good.clone()).unwrap();
    let kept: String = text
        .lines()
        .enumerate()
        .filter(|(i, _)| *i != 16)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    std::fs::write(&journal, kept).unwrap();
    let text = ok(&tirelab(
        &["study", &study, "--shard", "1/3", "--out", s(&sh[1])],
        &[],
    ));
    assert!(text.contains("1 run, 119 skipped"), "{text}");
    ok(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    // A torn last line (a killed shard) is still dropped with a warning, not refused.
    let torn = String::from_utf8(good).unwrap();
    let torn = &torn[..torn.len() - 30];
    std::fs::write(&journal, torn).unwrap();
    let o = tirelab(
        &["study", &study, "--shard", "1/3", "--out", s(&sh[1])],
        &[],
    );
    assert!(ok(&o).contains("1 run, 119 skipped"));
    assert!(String::from_utf8_lossy(&o.stderr).contains("truncated last line dropped"));
    // A journal of the format before checksums: refused, saying what to do.
    let h = std::fs::read_to_string(sh[2].join("shard.jsonl")).unwrap();
    let first = h.lines().next().unwrap();
    let (old, _) = first.rsplit_once(",\"checksum\":").unwrap();
    let old = old.replace("\"tirelab_shard\":2", "\"tirelab_shard\":1") + "}";
    std::fs::write(sh[2].join("shard.jsonl"), old + "\n").unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    assert!(
        e.contains("tirelab_shard = 1: this tirelab reads shard journal format 2 only")
            && e.contains("rerun the shard into an empty folder"),
        "{e}"
    );
}

#[test]
fn an_edited_optimisation_journal_in_a_shard_is_refused_by_the_merge() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("o.toml");
    std::fs::write(&f, OPT).unwrap();
    let dirs: Vec<PathBuf> = (0..2)
        .map(|i| {
            let dir = d.path().join(format!("2-{i}"));
            ok(&tirelab(
                &[
                    "study",
                    s(&f),
                    "--shard",
                    &format!("{i}/2"),
                    "--out",
                    s(&dir),
                ],
                &[],
            ));
            dir
        })
        .collect();
    let journal = dirs
        .iter()
        .map(|d| d.join("journals/rand.jsonl"))
        .find(|p| p.is_file())
        .unwrap();
    edit_line(&journal, 4, |l| {
        l.replacen("\"time_s\":", "\"time_s\":1", 1)
    });
    let out = d.path().join("out");
    let e = fails(&merge(&[&dirs[0], &dirs[1]], &out));
    assert!(
        e.starts_with(&format!("error: {}:4: checksum = ", journal.display()))
            && e.contains("(evaluation 2)")
            && e.contains("rerun the shard"),
        "{e}"
    );
}

#[test]
fn a_merge_replaces_its_previous_output_and_refuses_a_foreign_folder() {
    let d = tempfile::tempdir().unwrap();
    let study = chapter5();
    let sh = three_shards(d.path(), &study);
    let out = d.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let e = fails(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    assert!(
        e.contains(&format!(
            "--out = {}: is not empty and holds no tirelab study output: notes.txt;",
            out.display()
        )),
        "{e}"
    );
    assert_eq!(files_all(&out), ["notes.txt"]);
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    ok(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    let first = files(&out);
    // A stale figure of an earlier output goes; the merge's own files stay.
    std::fs::write(out.join("V-99.svg"), "<svg/>").unwrap();
    ok(&merge(&[&sh[0], &sh[1], &sh[2]], &out));
    assert_eq!(files(&out), first);
    // A shard folder is no study output: a whole run into one is refused.
    let e = fails(&tirelab(&["study", &study, "--out", s(&sh[0])], &[]));
    assert!(
        e.contains("holds no tirelab study output: shard.jsonl"),
        "{e}"
    );
}

#[test]
fn merge_mismatches_name_both_values_and_the_folder_of_each() {
    let d = tempfile::tempdir().unwrap();
    let f = opt_study(d.path());
    let run = |i: usize, n: usize, seed: &str, dir: &Path| {
        ok(&tirelab(
            &[
                "sensitivity",
                s(&f),
                "--samples",
                "4",
                "--bootstrap",
                "100",
                "--seed",
                seed,
                "--shard",
                &format!("{i}/{n}"),
                "--out",
                s(dir),
            ],
            &[],
        ))
    };
    let (a, b, c) = (d.path().join("a"), d.path().join("b"), d.path().join("c"));
    run(0, 2, "1", &a);
    run(1, 2, "7", &b);
    let e = fails(&merge(&[&a, &b], &d.path().join("out")));
    assert!(
        e.contains(&format!(
            "{} has --seed 7, {} has --seed 1",
            b.display(),
            a.display()
        )),
        "{e}"
    );
    run(1, 3, "1", &c);
    let e = fails(&merge(&[&a, &c], &d.path().join("out")));
    assert!(
        e.contains(&format!(
            "another shard count: {} has 3 shards, {} has 2",
            c.display(),
            a.display()
        )),
        "{e}"
    );
}

/// A shift study's designs as 3 shards merge to the unsharded run: the same `results.json`
/// (timing apart), table and report.
#[test]
fn a_shift_study_as_3_shards_merges_to_the_unsharded_run() {
    let d = tempfile::tempdir().unwrap();
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/shift.toml");
    let whole = d.path().join("whole");
    ok(&tirelab(&["study", s(&study), "--out", s(&whole)], &[]));
    let merged = shard_and_merge(s(&study), d.path(), 3);
    assert_eq!(masked(&merged), masked(&whole));
    for f in ["shift.csv", "report.md"] {
        let read = |p: &Path| std::fs::read_to_string(p.join(f)).unwrap();
        let strip = |t: String| {
            t.lines()
                .filter(|l| !l.contains(" s on "))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(strip(read(&merged)), strip(read(&whole)), "{f}");
    }
}
