//! Helpers shared by the integration tests that drive the CLI (`mod common;` in each).

use std::process::{Command, Output};

/// Run the built `tirelab` binary (no backtraces, so a panic shows as one "panicked" line).
pub fn tirelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tirelab"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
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
