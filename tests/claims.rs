//! A quantitative claim of the README, the guide or the testing pages names the test that holds
//! it, written `` `tests/FILE.rs::NAME` `` (or `` `src/PATH.rs::NAME` `` for a unit test). This
//! file checks that every such name is a test that runs: the file exists, it has a function
//! `NAME` marked `#[test]`, and when that test is `#[ignore]`d (a full-size check run on demand,
//! docs/testing/README.md) the text says so within the same sentence. A renamed or deleted test
//! cannot leave a claim pointing at nothing.

mod common;

use std::path::{Path, PathBuf};

const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// The pages whose claims name tests.
fn pages() -> Vec<PathBuf> {
    let repo = Path::new(REPO);
    let mut pages = vec![repo.join("README.md")];
    for dir in ["docs/guide", "docs/testing"] {
        pages.extend(common::files_in(&repo.join(dir), "md"));
    }
    pages
}

/// A reference to a test: where it was found, the source file and the function's name.
#[derive(Debug)]
struct Reference {
    at: String,
    file: String,
    name: String,
    /// The sentence around the reference (to find the word "ignored" for an ignored test).
    sentence: String,
}

/// Every `` `tests/…rs::NAME` `` and `` `src/…rs::NAME` `` of a page.
fn references(page: &Path) -> Vec<Reference> {
    let text = std::fs::read_to_string(page).unwrap();
    let mut out = vec![];
    for (start, _) in text.match_indices('`') {
        let rest = &text[start + 1..];
        let Some(end) = rest.find('`') else { break };
        let inner = &rest[..end];
        if !(inner.starts_with("tests/") || inner.starts_with("src/")) {
            continue;
        }
        let Some((file, name)) = inner.split_once(".rs::") else {
            continue;
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        let line = text[..start].matches('\n').count() + 1;
        // The sentence: back to the previous full stop or blank line, on to the next one.
        let from = text[..start]
            .rfind(". ")
            .max(text[..start].rfind("\n\n"))
            .unwrap_or(0);
        let to = text[start..]
            .find(". ")
            .or_else(|| text[start..].find("\n\n"))
            .map_or(text.len(), |i| start + i);
        out.push(Reference {
            at: format!(
                "{}:{line}",
                page.strip_prefix(REPO).unwrap_or(page).display()
            ),
            file: format!("{file}.rs"),
            name: name.to_string(),
            sentence: text[from..to].to_string(),
        });
    }
    // Each backtick opens and closes a span: the loop above also sees closing backticks, whose
    // "inner" text is the prose between two spans; such text never starts with `tests/`.
    out
}

/// The attributes written above `fn NAME(` in `source` (None when there is no such function).
fn attributes(source: &str, name: &str) -> Option<Vec<String>> {
    let lines: Vec<&str> = source.lines().collect();
    let at = lines.iter().position(|l| {
        let l = l.trim_start();
        l.starts_with(&format!("fn {name}(")) || l.starts_with(&format!("pub fn {name}("))
    })?;
    let mut attrs = vec![];
    for l in lines[..at].iter().rev() {
        let l = l.trim();
        if l.starts_with("#[") {
            attrs.push(l.to_string());
        } else if l.starts_with("///") || l.starts_with("//") || l.ends_with(")]") {
            // Doc comments, and the continuation lines of a multi-line attribute.
            continue;
        } else {
            break;
        }
    }
    Some(attrs)
}

#[test]
fn every_test_a_page_names_exists_and_runs() {
    let mut problems = vec![];
    let mut count = 0;
    for page in pages() {
        for r in references(&page) {
            count += 1;
            let path = Path::new(REPO).join(&r.file);
            let Ok(source) = std::fs::read_to_string(&path) else {
                problems.push(format!("{}: {} does not exist", r.at, r.file));
                continue;
            };
            let Some(attrs) = attributes(&source, &r.name) else {
                problems.push(format!("{}: {} has no fn {}", r.at, r.file, r.name));
                continue;
            };
            if !attrs.iter().any(|a| a == "#[test]") {
                problems.push(format!("{}: {}::{} is not a #[test]", r.at, r.file, r.name));
            }
            if attrs.iter().any(|a| a.starts_with("#[ignore"))
                && !r.sentence.to_lowercase().contains("ignore")
            {
                problems.push(format!(
                    "{}: {}::{} is #[ignore]d, and the sentence naming it does not say so",
                    r.at, r.file, r.name
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // The pages do name tests: an empty scan would pass the loop above vacuously.
    assert!(count >= 20, "only {count} test references found");
}

/// The scanner itself: a reference is found with its sentence, a missing function is reported,
/// and an ignored test named without saying so is caught.
#[test]
fn the_scanner_finds_references_and_their_attributes() {
    let d = tempfile::tempdir().unwrap();
    let page = d.path().join("p.md");
    std::fs::write(
        &page,
        "The mean agrees (`tests/reference.rs::mean_gamma_rms_of_the_three_sets`). \
         The full one is ignored: `tests/x.rs::full`.\n",
    )
    .unwrap();
    let refs = references(&page);
    assert_eq!(refs.len(), 2, "{refs:?}");
    assert_eq!(refs[0].file, "tests/reference.rs");
    assert_eq!(refs[0].name, "mean_gamma_rms_of_the_three_sets");
    assert!(
        refs[1].sentence.contains("ignored"),
        "{:?}",
        refs[1].sentence
    );
    let source = "/// doc\n#[test]\n#[ignore = \"an hour\"]\nfn full() {}\nfn helper() {}\n";
    let a = attributes(source, "full").unwrap();
    assert!(a.contains(&"#[test]".to_string()) && a.iter().any(|x| x.starts_with("#[ignore")));
    assert_eq!(attributes(source, "helper").unwrap(), Vec::<String>::new());
    assert!(attributes(source, "absent").is_none());
}
