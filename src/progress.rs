//! Progress bars on standard error, only when it is a terminal (never in pipes, logs or CI), so
//! that every command that can take more than a second shows where it is [issue #8 §6].

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Whether progress can be shown at all: standard error is a terminal.
pub fn available() -> bool {
    std::io::stderr().is_terminal()
}

/// A bar of `len` steps labelled `prefix`, counting `unit` (e.g. "runs"); hidden unless
/// `enabled` and standard error is a terminal. The ETA is indicatif's running estimate.
pub fn bar(len: u64, prefix: &str, unit: &str, enabled: bool) -> ProgressBar {
    if !(enabled && available()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let template = format!(
        "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, ETA {{eta}} {{msg}}"
    );
    bar.set_style(
        ProgressStyle::with_template(&template)
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(prefix.to_string());
    bar
}
