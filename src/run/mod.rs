//! The drivers: thin loops around the core for each subcommand, and the mapping of
//! their outcomes to exit codes.

pub mod campaign;
pub mod check;
pub mod compare;
pub mod headless;
pub mod interrupt;
pub mod output;
pub mod report;
pub mod sweep;

use crate::cli::{Cli, Command};
use crate::scenario::{Override, Scenario};
use crate::sim::{EndReason, Status, Summary};

/// How a command ended, for the exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Nothing to judge (listing, checking, comparing).
    Done,
    /// A run ended; criteria met or not.
    Criteria {
        met: bool,
    },
    Interrupted,
}

impl Outcome {
    pub fn exit_code(self) -> u8 {
        match self {
            Outcome::Done | Outcome::Criteria { met: true } => 0,
            Outcome::Criteria { met: false } => 1,
            Outcome::Interrupted => 130,
        }
    }

    /// The outcome of a finished simulation, or the failure it ended in.
    pub fn of_run(status: &Status, summary: &Summary) -> Result<Self, Failure> {
        match status {
            Status::Ended(EndReason::Interrupted) => Ok(Outcome::Interrupted),
            Status::Ended(_) => Ok(Outcome::Criteria { met: summary.criteria_met }),
            Status::Failed(e) => Err(Failure::running(anyhow::anyhow!("run failed: {e}"))),
            Status::Running => Err(Failure::running(anyhow::anyhow!("the run did not finish"))),
        }
    }
}

/// An error and the exit code it maps to.
#[derive(Debug)]
pub struct Failure {
    pub error: anyhow::Error,
    pub exit_code: u8,
}

impl Failure {
    /// Something wrong before the run started (exit 2).
    pub fn setup(error: impl Into<anyhow::Error>) -> Self {
        Self { error: error.into(), exit_code: 2 }
    }

    /// The run failed while running (exit 3).
    pub fn running(error: impl Into<anyhow::Error>) -> Self {
        Self { error: error.into(), exit_code: 3 }
    }
}

pub fn dispatch(cli: Cli) -> Result<Outcome, Failure> {
    match cli.command {
        None => crate::tui::run(&crate::cli::RunArgs::default()),
        Some(Command::Run(args)) => crate::tui::run(&args),
        Some(Command::Sim(args)) => {
            let mut scenario = load_scenario(&args.scenario.scenario, &args.scenario.set)?;
            if let Some(index) = args.run_index {
                scenario = campaign_run(&scenario, args.seed, index, args.output.quiet)?;
            }
            headless::run(scenario, &args.output)
        }
        Some(Command::Check(args)) => {
            let scenario = load_scenario(&args.scenario.scenario, &args.scenario.set)?;
            print(&check::describe(&scenario))?;
            Ok(Outcome::Done)
        }
        Some(Command::Compare(args)) => {
            let scenario = load_scenario(&args.scenario.scenario, &args.scenario.set)?;
            compare::run(&scenario, args.json)
        }
        Some(Command::Replay(args)) => headless::replay(&args.journal, &args.output),
        Some(Command::Mc(args)) => {
            let scenario = load_scenario(&args.scenario.scenario, &args.scenario.set)?;
            let campaign = campaign::Campaign {
                runs: args.runs,
                seed: args.seed,
                jobs: args.jobs,
                shard: args.shard,
                csv: args.csv.clone(),
                record_worst: args.record_worst,
                min_pass_rate: args.min_pass_rate,
                quiet: args.quiet,
            };
            campaign::run(scenario, &campaign)
        }
        Some(Command::Sweep(args)) => {
            let scenario = load_scenario(&args.scenario.scenario, &args.scenario.set)?;
            sweep::run(scenario, &args.set_range, args.csv.as_deref(), args.jobs)
        }
        Some(Command::Scenarios) => {
            print(&report::scenario_list())?;
            Ok(Outcome::Done)
        }
    }
}

/// Tells the user something on stderr, prefixed `descent: `. A stderr that cannot be
/// written (a closed terminal) is not worth a panic, so errors are ignored.
pub fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "descent: {text}");
}

/// Writes `text` to stdout. A reader that went away (`descent sim … | head`) is not an
/// error; any other write failure is a failure of the run's output (exit 3).
pub fn print(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Failure::running(anyhow::Error::new(e).context("writing to stdout"))),
    }
}

/// Reads a journal file and the scenario it flew (errors exit 2).
pub fn load_journal(path: &std::path::Path) -> Result<(Scenario, crate::sim::journal::Replayer), Failure> {
    use crate::sim::journal::{Journal, Replayer};
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::setup(anyhow::anyhow!("{}: cannot read: {e}", path.display())))?;
    let journal =
        Journal::from_toml(&text).map_err(|e| Failure::setup(anyhow::anyhow!("{}: {e}", path.display())))?;
    let overrides =
        journal.parsed_overrides().map_err(|e| Failure::setup(anyhow::anyhow!("{}: {e}", path.display())))?;
    let scenario = crate::scenario::from_source(journal.source(), &overrides)
        .map_err(|e| Failure::setup(anyhow::anyhow!("{}: the journal's scenario: {e}", path.display())))?;
    let replayer =
        Replayer::new(&journal).map_err(|e| Failure::setup(anyhow::anyhow!("{}: {e}", path.display())))?;
    Ok((scenario, replayer))
}

/// Run `index` of a campaign with master seed `seed`, as `descent mc` flies it.
fn campaign_run(base: &Scenario, seed: u64, index: u64, quiet: bool) -> Result<Scenario, Failure> {
    let dispersions = crate::scenario::dispersion::Dispersions::parse(base).map_err(Failure::setup)?;
    let (draw, scenario) = campaign::run_scenario(base, &dispersions, seed, index)
        .map_err(|e| Failure::setup(anyhow::anyhow!(e)))?;
    if !quiet {
        let values: Vec<String> = draw.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        let failures: Vec<String> = draw
            .failures
            .iter()
            .map(|(jet, fault, at)| format!("{jet} {} at {at} s", fault.name()))
            .collect();
        say(&format!("run {index} of seed {seed} (run seed {:#018x}): {}", draw.seed, values.join(", ")));
        if !failures.is_empty() {
            say(&format!("jet failures: {}", failures.join(", ")));
        }
    }
    Ok(scenario)
}

/// Loads a scenario argument with its `--set` overrides (errors exit 2).
pub fn load_scenario(argument: &str, set: &[String]) -> Result<Scenario, Failure> {
    let overrides = set
        .iter()
        .map(|text| Override::parse(text).map_err(|e| Failure::setup(anyhow::anyhow!("--set {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    crate::scenario::load(argument, &overrides).map_err(Failure::setup)
}
