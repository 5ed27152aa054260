//! The command line (clap derive): subcommands and their flags, no logic.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

pub const EXIT_CODES: &str = "\
Exit codes:
  0    run completed and criteria met
  1    run completed, criteria not met (including ending at the ground or the time limit)
  2    something was wrong before the run started (usage, scenario, an unwritable output path)
  3    the run failed while running (divergence, I/O)
  130  interrupted (Ctrl-C / SIGINT / SIGTERM)";

#[derive(Debug, Parser)]
#[command(
    name = "descent",
    version,
    about = "Mission-rehearsal console for a Mars lander's attitude-controlled descent (Bakry 2022)",
    long_about = "Flies a capsule's entry from 100 km to parachute deploy: spatial angle of attack and roll \
rate under aerodynamic and mass asymmetry, controlled by an approximately optimal discrete law through \
small pulsed jets. Without a subcommand, opens the console on the built-in `bakry2022` scenario.",
    after_help = EXIT_CODES
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly a scenario in the interactive console (headless when stdout is not a terminal)
    #[command(after_help = EXIT_CODES)]
    Run(RunArgs),
    /// Run a scenario headless as fast as possible and print its summary
    #[command(after_help = EXIT_CODES)]
    Sim(SimArgs),
    /// Validate a scenario and print its resolved parameters
    #[command(after_help = EXIT_CODES)]
    Check(CheckArgs),
    /// Compare fixed- and variable-step Euler against a high-accuracy reference solution
    #[command(after_help = EXIT_CODES)]
    Compare(CompareArgs),
    /// Re-run a console flight's journal headless, to a bit-identical result
    #[command(after_help = EXIT_CODES)]
    Replay(ReplayArgs),
    /// List the built-in scenarios
    Scenarios,
}

/// A scenario and its overrides.
#[derive(Debug, Args, Clone)]
pub struct ScenarioArgs {
    /// A scenario file (an existing path or a name ending in .toml) or a built-in scenario's name
    #[arg(value_name = "SCENARIO")]
    pub scenario: String,
    /// Override any scenario key, e.g. --set integrator.method=variable (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Where a run's Rerun recording goes.
#[derive(Debug, Args, Clone, Default)]
pub struct RecordArgs {
    /// Write the Rerun recording to PATH (default: recordings/<scenario>-<UTC time>.rrd)
    #[arg(long, value_name = "PATH", conflicts_with = "no_record")]
    pub record: Option<PathBuf>,
    /// Do not write a recording
    #[arg(long)]
    pub no_record: bool,
    /// Stream live to a running Rerun viewer (default 127.0.0.1:9876) instead of the file; with --record, to both
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
    pub connect: Option<String>,
}

/// Output of a headless run.
#[derive(Debug, Args, Clone, Default)]
pub struct OutputArgs {
    /// Print the summary as one JSON object
    #[arg(long)]
    pub json: bool,
    /// Write the time series as CSV to PATH
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// Print nothing but errors
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub recording: RecordArgs,
}

#[derive(Debug, Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args, Default)]
pub struct RunArgs {
    /// A scenario file or built-in name (default: bakry2022)
    #[arg(value_name = "SCENARIO", conflicts_with = "replay")]
    pub scenario: Option<String>,
    /// Override any scenario key (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "replay")]
    pub set: Vec<String>,
    /// Play a journal back in the console (the operator can take over with `t`)
    #[arg(long, value_name = "JOURNAL")]
    pub replay: Option<PathBuf>,
    /// Output flags (used as `descent sim` uses them; the CSV/JSON ones when there is no terminal)
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// A journal written by the console (*.journal.toml)
    #[arg(value_name = "JOURNAL")]
    pub journal: PathBuf,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print the rows as a JSON array
    #[arg(long)]
    pub json: bool,
}
