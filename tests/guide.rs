//! The guide's walk-throughs run as written: every command of every ```sh block of
//! `docs/guide/*.md`, in order, page by page, in a fresh folder that holds the repository's
//! `studies/` and `examples/` (the paths the pages use), with the `tirelab` binary on `PATH`.
//! Each must exit 0.
//!
//! Block annotations (the words after ```sh):
//! * `slow`: the block runs only with `TIRELAB_GUIDE_SLOW=1` (the discrepancy benchmark's
//!   matrix, analyses of thousands of evaluations), in `cargo test --release --test guide --
//!   --ignored`; CI runs the rest;
//! * `env=NAME=VALUE`: run with that variable set (an Indexed Job's pod index).
//!
//! A ```toml block annotated `file=NAME` is written to the folder before the next command: the
//! study file a page asks the reader to save.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// One step of a page: a file to write or a command to run.
#[derive(Debug)]
enum Step {
    File {
        name: String,
        text: String,
    },
    Run {
        line: String,
        slow: bool,
        env: Vec<(String, String)>,
        at: String,
    },
}

fn steps(page: &Path) -> Vec<Step> {
    let text = std::fs::read_to_string(page).expect("a guide page");
    let mut out = vec![];
    let mut block: Option<(String, Vec<String>)> = None;
    for (n, line) in text.lines().enumerate() {
        match &mut block {
            None => {
                if let Some(info) = line.strip_prefix("```") {
                    block = Some((info.trim().to_string(), vec![]));
                }
            }
            Some((info, lines)) => {
                if line.starts_with("```") {
                    let words: Vec<&str> = info.split_whitespace().collect();
                    match words.first().copied() {
                        Some("sh") => {
                            let slow = words.contains(&"slow");
                            let env = words
                                .iter()
                                .filter_map(|w| w.strip_prefix("env="))
                                .filter_map(|kv| kv.split_once('='))
                                .map(|(k, v)| (k.to_string(), v.to_string()))
                                .collect::<Vec<_>>();
                            for l in lines.iter() {
                                assert!(
                                    l.starts_with("tirelab "),
                                    "{}: a ```sh line that is not a tirelab command: {l}",
                                    page.display()
                                );
                                out.push(Step::Run {
                                    line: l.clone(),
                                    slow,
                                    env: env.clone(),
                                    at: format!("{}:{}", page.display(), n + 1),
                                });
                            }
                        }
                        Some("toml") => {
                            if let Some(name) = words.iter().find_map(|w| w.strip_prefix("file=")) {
                                out.push(Step::File {
                                    name: name.to_string(),
                                    text: lines.join("\n") + "\n",
                                });
                            }
                        }
                        _ => {}
                    }
                    block = None;
                } else if !line.trim().is_empty() {
                    lines.push(line.to_string());
                }
            }
        }
    }
    out
}

fn pages() -> Vec<PathBuf> {
    let mut p: Vec<PathBuf> = std::fs::read_dir(Path::new(REPO).join("docs/guide"))
        .expect("docs/guide")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    p.sort();
    p
}

/// Run every page; `slow`: the slow blocks too. Returns the commands run and skipped.
fn run_pages(slow: bool) -> (usize, usize) {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_tirelab"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let (mut ran, mut skipped) = (0, 0);
    for page in pages() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        for sub in ["studies", "examples"] {
            std::os::unix::fs::symlink(Path::new(REPO).join(sub), dir.path().join(sub))
                .expect("symlink");
        }
        for step in steps(&page) {
            match step {
                Step::File { name, text } => {
                    std::fs::write(dir.path().join(name), text).expect("write the page's file")
                }
                Step::Run { slow: true, .. } if !slow => skipped += 1,
                Step::Run { line, env, at, .. } => {
                    let mut c = Command::new("sh");
                    c.args(["-c", &line])
                        .current_dir(dir.path())
                        .env("PATH", &path);
                    common::hermetic(&mut c);
                    for (k, v) in env {
                        c.env(k, v);
                    }
                    let out = c.output().expect("run sh");
                    assert!(
                        out.status.success(),
                        "{at}: `{line}` failed ({}):\n{}",
                        out.status,
                        String::from_utf8_lossy(&out.stderr)
                    );
                    ran += 1;
                }
            }
        }
    }
    (ran, skipped)
}

#[test]
fn every_guide_command_runs_as_written() {
    let (ran, skipped) = run_pages(std::env::var_os("TIRELAB_GUIDE_SLOW").is_some());
    eprintln!("guide: {ran} commands run, {skipped} slow ones skipped");
    assert!(ran >= 50, "only {ran} guide commands found");
}

#[test]
#[ignore = "the slow blocks: hours of the discrepancy benchmark; run on a schedule"]
fn every_guide_command_including_the_slow_ones_runs_as_written() {
    let (_, skipped) = run_pages(true);
    assert_eq!(skipped, 0);
}
