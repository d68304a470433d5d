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
//!
//! What a page quotes of a run is checked, so that a quoted figure cannot go stale:
//! * a ```text block annotated `expect`, right after a ```sh block, holds lines that the output
//!   of that block's commands (stdout then stderr of each, in order) must contain: each line,
//!   trimmed, as a substring. Quote no figure that varies across machines (timings);
//! * a ```text block annotated `json=PATH` (PATH relative to the page's folder, written by an
//!   earlier command) holds lines `FIELD = VALUE`: FIELD is a path of object keys and array
//!   indices joined by `.`, where an index may be `[KEY=VALUE]`, the first element whose KEY is
//!   VALUE (`intervals.[name=front_factor].lo`). A number must equal VALUE to the precision
//!   VALUE is printed to (half a unit of its last digit: `1.0813` is 1.08125..1.08135), or
//!   within `VALUE ~ TOL` when given; a string must equal VALUE.
//!
//! An `expect` or `json=` block after a `slow` block is checked only when that block runs.

use std::path::{Path, PathBuf};

mod common;

const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// One step of a page: a file to write, a command to run, or a check of what ran.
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
        /// The ```sh block it belongs to (its number on the page).
        block: usize,
    },
    /// Lines the output of the preceding ```sh block must contain.
    Expect {
        lines: Vec<String>,
        slow: bool,
        at: String,
    },
    /// `FIELD = VALUE` lines a JSON file written by an earlier command must hold.
    Json {
        path: String,
        lines: Vec<String>,
        slow: bool,
        at: String,
    },
}

fn steps(page: &Path) -> Vec<Step> {
    let text = std::fs::read_to_string(page).expect("a guide page");
    let mut out = vec![];
    let mut block: Option<(String, Vec<String>)> = None;
    // The words of the last block closed, its number, and whether the last ```sh block was slow.
    let mut previous: Option<String> = None;
    let mut blocks = 0;
    let mut slow_sh = false;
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
                    let at = format!("{}:{}", page.display(), n + 1);
                    match words.first().copied() {
                        Some("sh") => {
                            let slow = words.contains(&"slow");
                            slow_sh = slow;
                            blocks += 1;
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
                                    at: at.clone(),
                                    block: blocks,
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
                        Some("text") if words.contains(&"expect") => {
                            assert!(
                                previous.as_deref().is_some_and(|p| p.starts_with("sh")),
                                "{at}: a ```text expect block must follow a ```sh block"
                            );
                            out.push(Step::Expect {
                                lines: lines.iter().map(|l| l.trim().to_string()).collect(),
                                slow: slow_sh,
                                at,
                            });
                        }
                        Some("text") => {
                            if let Some(path) = words.iter().find_map(|w| w.strip_prefix("json=")) {
                                out.push(Step::Json {
                                    path: path.to_string(),
                                    lines: lines.clone(),
                                    slow: slow_sh,
                                    at,
                                });
                            }
                        }
                        _ => {}
                    }
                    previous = Some(info.clone());
                    block = None;
                } else if !line.trim().is_empty() {
                    lines.push(line.to_string());
                }
            }
        }
    }
    out
}

/// Split a FIELD of a `json=` line on the dots outside `[...]`.
fn field_parts(field: &str) -> Vec<String> {
    let (mut parts, mut cur, mut depth) = (vec![], String::new(), 0);
    for ch in field.chars() {
        match ch {
            '[' => depth += 1,
            ']' => depth -= 1,
            '.' if depth == 0 => {
                parts.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    parts.push(cur);
    parts
}

/// The value at `field` of `root`, or why there is none.
fn lookup<'a>(root: &'a serde_json::Value, field: &str) -> Result<&'a serde_json::Value, String> {
    let mut v = root;
    for part in field_parts(field) {
        let next = if let Some(sel) = part.strip_prefix('[').and_then(|p| p.strip_suffix(']')) {
            let (k, want) = sel
                .split_once('=')
                .ok_or_else(|| format!("`{part}`: a selector is [KEY=VALUE]"))?;
            v.as_array().and_then(|a| {
                a.iter().find(|e| match &e[k] {
                    serde_json::Value::String(s) => s == want,
                    other => want.parse::<serde_json::Value>().is_ok_and(|w| w == *other),
                })
            })
        } else if let Ok(i) = part.parse::<usize>() {
            v.as_array().and_then(|a| a.get(i))
        } else {
            v.as_object().and_then(|o| o.get(&part))
        };
        v = next.ok_or_else(|| format!("no `{part}`"))?;
    }
    Ok(v)
}

/// Check one `FIELD = VALUE [~ TOL]` line against `root`; `Err` says what differs.
fn check_json_line(root: &serde_json::Value, line: &str) -> Result<(), String> {
    let (field, want) = line
        .split_once(" = ")
        .ok_or_else(|| "not a `FIELD = VALUE` line".to_string())?;
    let (want, tol) = match want.split_once(" ~ ") {
        Some((w, t)) => (w.trim(), Some(t.trim())),
        None => (want.trim(), None),
    };
    let got = lookup(root, field.trim())?;
    match got {
        serde_json::Value::Number(x) => {
            let x = x.as_f64().unwrap();
            let w: f64 = want
                .parse()
                .map_err(|_| format!("{want} is not a number (the field is {x})"))?;
            // The precision the figure is printed to: half a unit of its last digit.
            let tol = match tol {
                Some(t) => t.parse::<f64>().map_err(|_| format!("tolerance {t}"))?,
                None => {
                    0.5 * 10f64.powi(-(want.split_once('.').map_or(0, |(_, d)| d.len()) as i32))
                }
            };
            if (x - w).abs() <= tol * (1.0 + 1e-9) {
                Ok(())
            } else {
                Err(format!("{x} is not {want} (tolerance {tol})"))
            }
        }
        serde_json::Value::String(s) if s == want => Ok(()),
        other if want.parse::<serde_json::Value>().is_ok_and(|w| w == *other) => Ok(()),
        other => Err(format!("{other} is not {want}")),
    }
}

fn pages() -> Vec<PathBuf> {
    common::files_in(&Path::new(REPO).join("docs/guide"), "md")
}

/// Run every page; `slow`: the slow blocks too. Returns the commands run and skipped.
fn run_pages(slow: bool) -> (usize, usize) {
    let (mut ran, mut skipped) = (0, 0);
    for page in pages() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        for sub in ["studies", "examples"] {
            std::os::unix::fs::symlink(Path::new(REPO).join(sub), dir.path().join(sub))
                .expect("symlink");
        }
        // The output of the last ```sh block run: its number and the text.
        let mut output: Option<(usize, String)> = None;
        for step in steps(&page) {
            match step {
                Step::File { name, text } => {
                    std::fs::write(dir.path().join(name), text).expect("write the page's file")
                }
                Step::Run { slow: true, .. }
                | Step::Expect { slow: true, .. }
                | Step::Json { slow: true, .. }
                    if !slow =>
                {
                    if matches!(step, Step::Run { .. }) {
                        skipped += 1
                    }
                }
                Step::Run {
                    line,
                    env,
                    at,
                    block,
                    ..
                } => {
                    // Hermetic (common::sh): the page's commands and their children run
                    // as outside a batch task; the page's own variables are set after.
                    let mut c = common::sh(&line);
                    c.current_dir(dir.path());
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
                    if output.as_ref().is_none_or(|(b, _)| *b != block) {
                        output = Some((block, String::new()));
                    }
                    let text = &mut output.as_mut().unwrap().1;
                    text.push_str(&String::from_utf8_lossy(&out.stdout));
                    text.push_str(&String::from_utf8_lossy(&out.stderr));
                    ran += 1;
                }
                Step::Expect { lines, at, .. } => {
                    let (_, text) = output
                        .as_ref()
                        .expect("an expect block follows a ```sh block");
                    for l in lines {
                        assert!(
                            text.contains(&l),
                            "{at}: the output does not contain `{l}`; it is:\n{text}"
                        );
                    }
                }
                Step::Json {
                    path: file,
                    lines,
                    at,
                    ..
                } => {
                    let f = dir.path().join(&file);
                    let text =
                        std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{at}: {file}: {e}"));
                    let root: serde_json::Value =
                        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{at}: {file}: {e}"));
                    for l in lines {
                        if let Err(e) = check_json_line(&root, l.trim()) {
                            panic!("{at}: {file}: `{}`: {e}", l.trim());
                        }
                    }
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

#[test]
fn json_lines_hold_a_figure_to_its_printed_precision() {
    let v: serde_json::Value = serde_json::from_str(
        r#"{"knee": {"name": "parego-0059"}, "intervals": [{"name": "a", "lo": 1.07755}, {"name": "b", "lo": 2.5}]}"#,
    )
    .unwrap();
    assert!(check_json_line(&v, "knee.name = parego-0059").is_ok());
    assert!(check_json_line(&v, "knee.name = parego-0060").is_err());
    assert!(check_json_line(&v, "intervals.[name=a].lo = 1.0776").is_ok());
    assert!(check_json_line(&v, "intervals.[name=a].lo = 1.0777").is_err());
    assert!(check_json_line(&v, "intervals.1.lo = 2.5").is_ok());
    assert!(check_json_line(&v, "intervals.[name=b].lo = 2.4 ~ 0.2").is_ok());
    assert!(check_json_line(&v, "intervals.[name=b].lo = 2 ~ 0.2").is_err());
    assert!(check_json_line(&v, "intervals.[name=c].lo = 2.5").is_err());
}
