//! `ringtire`: static shapes, modes and frequency responses of the ring tire model, its pictures,
//! and the coupled tyre + quarter-car reference.
//!
//! One module per subcommand ([`cmd`]); the argument groups they share in [`args`] (the physics
//! parameters' flags generated from the physics' table) and [`output`].

mod args;
mod cmd;
mod output;
mod stability;

use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "ringtire",
    version,
    about = "Nonlinear rotating ring tire model (Vu, Duhamel, Abbadi, Yin, Gaudin)",
    long_about = "Nonlinear rotating ring tire model (Vu, Duhamel, Abbadi, Yin, Gaudin): the stationary state, \
                  modes, frequency responses and the paper's pictures, and the tyre under a quarter car.\n\n\
                  Every command takes the model's parameters as flags with the FMU's names (--E, --kR, --Omega, \
                  ...; `ringtire static --help` lists them with units and ranges); the defaults are the FMU's: \
                  the paper's load case at 128 nodes and light Rayleigh damping."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    Static(cmd::stationary::Args),
    Modes(cmd::modes::Args),
    Frf(cmd::frf::Args),
    Shape(cmd::shape::Args),
    Campbell(cmd::campbell::Args),
    FrfMap(cmd::frf_map::Args),
    Road(cmd::road::Args),
    Coupled(cmd::coupled::Args),
    Footprint(cmd::footprint::Args),
    Cleat(cmd::cleat::Args),
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Static(a) => cmd::stationary::run(a),
        Command::Modes(a) => cmd::modes::run(a),
        Command::Frf(a) => cmd::frf::run(a),
        Command::Shape(a) => cmd::shape::run(a),
        Command::Campbell(a) => cmd::campbell::run(a),
        Command::FrfMap(a) => cmd::frf_map::run(a),
        Command::Road(a) => cmd::road::run(a),
        Command::Coupled(a) => cmd::coupled::run(a),
        Command::Footprint(a) => cmd::footprint::run(a),
        Command::Cleat(a) => cmd::cleat::run(a),
    }
}

/// Lower case without `-` and `_`: `--k-theta`, `--ktheta` and `--kTheta` are one flag.
fn normalised(flag: &str) -> String {
    flag.trim_start_matches('-').chars().filter(|c| *c != '-' && *c != '_').flat_map(char::to_lowercase).collect()
}

/// The flag to suggest for an unknown `--flag` of the subcommand named in `argv`: one that
/// differs only in case, `-` or `_` (`--kr` -> `--kR`), else clap's suggestion (by similarity),
/// given by its main name rather than an alias.
fn suggestion(argv: &[String], unknown: &str, clap_tip: Option<&str>) -> Option<String> {
    let root = Cli::command();
    let sub = argv.iter().skip(1).find(|a| !a.starts_with('-')).and_then(|name| root.find_subcommand(name))?;
    let key = normalised(unknown.split('=').next().unwrap_or(unknown));
    let tip = clap_tip.map(normalised);
    sub.get_arguments().find_map(|a| {
        let long = a.get_long()?;
        let names: Vec<&str> = std::iter::once(long).chain(a.get_all_aliases().into_iter().flatten()).collect();
        let hit = names.iter().any(|n| normalised(n) == key || tip.as_deref() == Some(&normalised(n)));
        hit.then(|| format!("--{long}"))
    })
}

/// The one line of a clap error: its message up to the usage block, with its tip (for an
/// unknown flag, the tip of [`suggestion`]).
fn one_line(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let text = e.to_string();
    let mut lines: Vec<String> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .map(str::to_string)
        .collect();
    let context = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.as_str()),
        _ => None,
    };
    if e.kind() == ErrorKind::UnknownArgument
        && let Some(unknown) = context(ContextKind::InvalidArg)
    {
        let argv: Vec<String> = std::env::args().collect();
        if let Some(better) = suggestion(&argv, unknown, context(ContextKind::SuggestedArg)) {
            lines.retain(|l| !l.starts_with("tip:"));
            lines.push(format!("tip: a similar argument exists: '{better}'"));
        }
    }
    // Lines joined by "; ", a list after its colon by a space.
    let mut message = String::new();
    for l in &lines {
        if !message.is_empty() {
            message.push_str(if message.ends_with(':') { " " } else { "; " });
        }
        message.push_str(l);
    }
    if message.is_empty() {
        message = "invalid arguments".to_string();
    }
    message.strip_prefix("error: ").unwrap_or(&message).to_string()
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            eprintln!("ringtire: error: {}", one_line(&e));
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("ringtire: error: {msg}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn near_misses_suggest_the_main_name() {
        let argv = |sub: &str| vec!["ringtire".to_string(), sub.to_string()];
        assert_eq!(suggestion(&argv("static"), "--kr", None).as_deref(), Some("--kR"));
        assert_eq!(suggestion(&argv("static"), "--ktheta=3", None).as_deref(), Some("--kTheta"));
        assert_eq!(suggestion(&argv("static"), "--k-thet", Some("--k-theta")).as_deref(), Some("--kTheta"));
        assert_eq!(suggestion(&argv("coupled"), "--ALPHA_M", None).as_deref(), Some("--alphaM"));
        assert_eq!(suggestion(&argv("static"), "--no-such-flag", None), None);
    }
}
