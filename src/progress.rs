//! Progress bars on standard error, only when it is a terminal (never in pipes, logs or CI), so
//! that every command that can take more than a second shows where it is (a silent minute looks
//! like a hang).

use std::io::IsTerminal;
use std::time::Duration;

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

/// A bar like [`bar`] whose ETA is the caller's, given in the message ([`eta_text`]): for work
/// that advances in uneven jumps (replayed journal entries, parallel batches), where
/// indicatif's running estimate is far off.
pub fn bar_with_message(len: u64, prefix: &str, unit: &str, enabled: bool) -> ProgressBar {
    if !(enabled && available()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let template =
        format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, {{msg}}");
    bar.set_style(
        ProgressStyle::with_template(&template)
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(prefix.to_string());
    bar
}

/// "ETA 9 s": the mean time per step so far (`elapsed` over `done` steps) times the `remaining`
/// steps; "ETA ?" before the first step.
pub fn eta_text(elapsed: Duration, done: u64, remaining: u64) -> String {
    if done == 0 {
        return "ETA ?".into();
    }
    let s = elapsed.as_secs_f64() / done as f64 * remaining as f64;
    if s < 60.0 {
        format!("ETA {s:.0} s")
    } else {
        format!("ETA {}:{:02}", (s / 60.0) as u64, (s % 60.0) as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eta_is_the_mean_step_time_times_the_steps_left() {
        // An optimisation: 4 of 40 evaluations in 1 s leave 9 s.
        assert_eq!(eta_text(Duration::from_secs(1), 4, 36), "ETA 9 s");
        assert_eq!(eta_text(Duration::from_secs(10), 1, 9), "ETA 1:30");
        assert_eq!(eta_text(Duration::from_secs(3), 0, 9), "ETA ?");
    }
}
