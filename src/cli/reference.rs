//! `docs/reference/commands.md`, generated from the clap definitions: every subcommand and
//! flag with its help, default and accepted values. A unit test keeps the committed file equal
//! to the generated text (`TIRELAB_WRITE_REFERENCE=1 cargo test --release --bin tirelab
//! reference` rewrites it).

use clap::CommandFactory;

use super::args::Cli;

/// The reference of every command, as Markdown.
pub fn markdown() -> String {
    let mut out = String::from(
        "# Command reference\n\n\
         Generated from the command line's own definitions (`src/cli/args.rs`); a test fails \
         when this file and the code differ. `tirelab COMMAND --help` prints the same text.\n",
    );
    let root = Cli::command();
    for cmd in root.get_subcommands() {
        section(&mut out, "tirelab", cmd);
    }
    out
}

fn section(out: &mut String, parent: &str, cmd: &clap::Command) {
    let name = format!("{parent} {}", cmd.get_name());
    if cmd.has_subcommands() {
        for sub in cmd.get_subcommands() {
            section(out, &name, sub);
        }
        return;
    }
    out.push_str(&format!("\n## `{name}`\n\n"));
    if let Some(about) = cmd.get_long_about().or(cmd.get_about()) {
        out.push_str(&format!("{}\n", flat(&about.to_string())));
    }
    let args: Vec<&clap::Arg> = cmd
        .get_arguments()
        .filter(|a| !a.is_hide_set() && a.get_id() != "help")
        .collect();
    if args.is_empty() {
        return;
    }
    out.push_str("\n| argument | default | values | meaning |\n|---|---|---|---|\n");
    for a in args {
        let usage = match (a.get_long(), a.get_value_names()) {
            (Some(l), Some(v)) if a.get_action().takes_values() => {
                format!(
                    "`--{l} <{}>`",
                    v.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(" ")
                )
            }
            (Some(l), _) => format!("`--{l}`"),
            (None, _) => format!("`{}`", a.get_id().as_str().to_uppercase()),
        };
        let defaults: Vec<String> = a
            .get_default_values()
            .iter()
            .map(|d| d.to_string_lossy().into_owned())
            .collect();
        let values: Vec<String> = a
            .get_possible_values()
            .iter()
            .map(|v| v.get_name().to_string())
            .collect();
        let help = a
            .get_long_help()
            .or(a.get_help())
            .map(|h| flat(&h.to_string()))
            .unwrap_or_default();
        out.push_str(&format!(
            "| {usage} | {} | {} | {} |\n",
            cell(&defaults.join(", ")),
            cell(&values.join(", ")),
            cell(&help)
        ));
    }
}

/// One line: the help's paragraphs joined.
fn flat(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A table cell: pipes escaped.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_committed_command_reference_is_the_generated_one() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reference/commands.md");
        let text = super::markdown();
        if std::env::var_os("TIRELAB_WRITE_REFERENCE").is_some() {
            std::fs::write(path, &text).expect("write the reference");
        }
        let committed = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            committed == text,
            "docs/reference/commands.md differs from the command line's definitions: regenerate it \
             with TIRELAB_WRITE_REFERENCE=1 cargo test --release --bin tirelab reference"
        );
    }
}
