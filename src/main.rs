//! The `tirelab` command line: parse, hand the request to the application layer, print
//! ([`cli`]).

mod cli;

use std::process::ExitCode;

use clap::Parser;
use tirelab::console::{self, note};
use tirelab::error::Error;

fn main() -> ExitCode {
    // clap's own printing (help, version, usage errors) must not panic or lie either.
    let args = match cli::args::Cli::try_parse() {
        Ok(a) => a,
        // A usage error is one line, like every other bad input.
        Err(e) if e.use_stderr() => {
            note(&cli::usage_error(&e));
            return ExitCode::from(e.exit_code() as u8);
        }
        Err(e) => {
            return match e.print() {
                Err(w) if !e.use_stderr() && w.kind() != std::io::ErrorKind::BrokenPipe => {
                    note(&format!("error: {}", console::stdout_error(w)));
                    ExitCode::FAILURE
                }
                _ => ExitCode::from(e.exit_code() as u8),
            };
        }
    };
    cli::install_ctrlc(args.cmd.stops_cooperatively());
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        // `tirelab ... | head -1`: the reader has what it wanted.
        Err(Error::BrokenPipe) => ExitCode::SUCCESS,
        Err(e) => {
            note(&format!("error: {e}"));
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
