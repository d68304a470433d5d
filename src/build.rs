// Records the git revision in the binary for result provenance (falls back to "unknown").
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
}

fn main() {
    if let Some(rev) = git(&["rev-parse", "--short=12", "HEAD"]) {
        println!("cargo:rustc-env=TIRELAB_GIT_REVISION={rev}");
    }
    // Watch the files that actually move with HEAD. In a linked worktree `.git` is a file and
    // HEAD lives under the common git folder, so ask git where they are rather than assuming
    // `.git/HEAD` (a path that does not exist makes cargo rerun this script on every build).
    for (flag, rel) in [("--git-path", "HEAD"), ("--git-common-dir", "")] {
        let path = if rel.is_empty() {
            git(&["rev-parse", flag]).map(|d| format!("{d}/refs"))
        } else {
            git(&["rev-parse", flag, rel])
        };
        match path {
            Some(p) if std::path::Path::new(&p).exists() => {
                println!("cargo:rerun-if-changed={p}")
            }
            // Not a git checkout (a source archive): nothing to watch but this script.
            _ => println!("cargo:rerun-if-changed=src/build.rs"),
        }
    }
}
