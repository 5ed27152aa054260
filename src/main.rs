//! The `descent` binary: parse the command line, dispatch, map the outcome to an exit code.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = descent::cli::Cli::parse();
    match descent::app::dispatch(cli) {
        Ok(outcome) => ExitCode::from(outcome.exit_code()),
        Err(failure) => {
            descent::session::say(&format!("{:#}", failure.error));
            ExitCode::from(failure.exit_code)
        }
    }
}
