//! The `tirelab` command line: clap's types ([`args`]), their translation into the
//! application layer's requests, and the printing of what comes back. Every rule — what is
//! accepted, refused or computed — lives in [`tirelab::app`], so the Python binding follows
//! the same rules.

pub mod args;
mod discrepancy;
#[cfg(test)]
mod reference;
mod runs;
mod study;

use tirelab::console::{self, note};
use tirelab::error::Error;

use args::{Cli, Cmd, TireCmd, VehicleCmd};

/// Run one parsed command line.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.cmd {
        Cmd::Tire(TireCmd::Show { name }) => {
            console::out(&tirelab::app::statics::tire_show(&name)?)
        }
        Cmd::Tire(TireCmd::Linearise { name, truck }) => runs::linearise(name.as_deref(), &truck),
        Cmd::Tire(TireCmd::List) => console::out(&tirelab::app::statics::tire_list()),
        Cmd::Vehicle(VehicleCmd::Show) => console::out(&tirelab::app::statics::vehicle_show()),
        Cmd::Modes(a) => runs::modes(a),
        Cmd::Stability(a) => runs::stability(a),
        Cmd::Study(a) => study::study(a),
        Cmd::Merge(a) => study::merge(a),
        Cmd::Report(a) => study::report(a),
        Cmd::Sensitivity(a) => study::sensitivity(a),
        Cmd::Discrepancy(a) => discrepancy::discrepancy(a),
        Cmd::Synth(a) => discrepancy::synth(a),
        Cmd::DiscrepancyBenchmark(a) => discrepancy::benchmark(a),
        Cmd::DiscrepancyCalibration(a) => discrepancy::calibration(a),
        Cmd::Simulate(a) => runs::simulate(a),
        Cmd::Sweep(a) => runs::sweep(a),
    }
}

/// clap's usage error as one line: its first line (what is wrong, with the flag and the value),
/// the values a flag accepts when there is a fixed list, and clap's suggestion when it has one.
pub fn usage_error(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let rendered = e.render().to_string();
    let mut line = rendered
        .lines()
        .next()
        .unwrap_or("error: bad usage")
        .trim_end()
        .to_string();
    let strings = |k| match e.get(k) {
        Some(ContextValue::Strings(v)) if !v.is_empty() => Some(v.join(", ")),
        Some(ContextValue::String(v)) => Some(v.clone()),
        _ => None,
    };
    // "the following required arguments were not provided:" lists them on the next lines.
    if e.kind() == clap::error::ErrorKind::MissingRequiredArgument {
        if let Some(missing) = strings(ContextKind::InvalidArg) {
            line += &format!(" {missing}");
        }
    }
    if let Some(valid) = strings(ContextKind::ValidValue) {
        line += &format!(": expected one of {valid}");
    }
    if let Some(similar) = strings(ContextKind::SuggestedArg)
        .or_else(|| strings(ContextKind::SuggestedValue))
        .or_else(|| strings(ContextKind::SuggestedSubcommand))
    {
        line += &format!(" (did you mean {similar}?)");
    }
    line
}

impl Cmd {
    /// Whether the command's library loops check [`tirelab::cancel`] (then Ctrl-C stops them
    /// cleanly: journals intact, no partial file); the others end at once on Ctrl-C.
    pub fn stops_cooperatively(&self) -> bool {
        matches!(
            self,
            Cmd::Study(_)
                | Cmd::Sensitivity(_)
                | Cmd::Discrepancy(_)
                | Cmd::Synth(_)
                | Cmd::DiscrepancyBenchmark(_)
                | Cmd::DiscrepancyCalibration(_)
        )
    }
}

/// Ctrl-C: ask the running loops to stop at their next check ([`tirelab::cancel::request`]),
/// which ends the run with one line "error: interrupted: ..." and 130; a second Ctrl-C, or one
/// during a command that does not check, ends the process at once with 130 (128 + SIGINT).
pub fn install_ctrlc(cooperative: bool) {
    let r = ctrlc::set_handler(move || {
        if !cooperative || tirelab::cancel::requested() {
            std::process::exit(130);
        }
        tirelab::cancel::request();
    });
    if let Err(e) = r {
        note(&format!("warning: no Ctrl-C handler: {e}"));
    }
}

/// Print the application layer's warnings, one `warning:` line each on standard error.
fn warn(warnings: &[String]) {
    for w in warnings {
        note(&format!("warning: {w}"));
    }
}

/// `text` to the `--out` file (atomically: see `tirelab::fsutil`) or to standard output.
fn emit(text: &str, out: Option<&std::path::PathBuf>) -> Result<(), Error> {
    match out {
        Some(path) => tirelab::fsutil::write_atomic(path, text.as_bytes()),
        None => console::out(text),
    }
}
