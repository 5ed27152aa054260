//! The top of the program: dispatches each subcommand to its front end, building the
//! front ends' option structs from the command line once. The only module that knows
//! `cli`, `run` and `tui` together.

use std::io::IsTerminal;

use crate::cli::{Cli, Command, LawArgs, RunArgs, StudyCommand};
use crate::run::{
    campaign, check, compare, compare_models, headless, law_check, report, study_truth, summarize, sweep,
};
use crate::session::law::LawOptions;
use crate::session::options::{ConsoleOptions, OutputOptions, Shard, SweepOptions};
use crate::session::outputs;
use crate::session::scheduler::ShardSpec;
use descent_scenario::Briefing;

use crate::session::{Failure, Outcome, campaign_case, load_journal, load_scenario, print, say};

/// Runs the command line; the outcome or the failure carries the exit code.
pub fn dispatch(cli: Cli) -> Result<Outcome, Failure> {
    match cli.command {
        None => console(&RunArgs::default()),
        Some(Command::Run(args)) => console(&args),
        Some(Command::Sim(args)) => {
            let law = law_options(&args.law)?;
            let mut scenario = load_with_law(&args.scenario.scenario, &args.scenario.set, &law)?;
            if let Some(index) = args.run_index {
                let tell = (!args.output.quiet).then_some(Briefing::Full);
                scenario = campaign_case(&scenario, args.seed, index, tell)?;
            }
            let scenario = crate::session::load::arm_malfunctions(scenario, &args.malfunction)?;
            let flying = headless::Flying { law, journal: args.journal.clone() };
            headless::run(scenario, &OutputOptions::from(&args.output), &flying)
        }
        Some(Command::Check(args)) => {
            let scenario = load_scenario(&args.scenario.scenario, &args.scenario.set)?;
            print(&check::describe(&scenario))?;
            Ok(Outcome::Done)
        }
        Some(Command::Compare(args)) => {
            let scenario = load_scenario(&args.scenario.scenario, &args.scenario.set)?;
            if args.models {
                if let Some(csv) = &args.csv {
                    outputs::refuse_overwriting(&scenario, &[], &[("--csv", csv)])?;
                }
                compare_models::run(&scenario, args.json, args.csv.as_deref())
            } else {
                compare::run(&scenario, args.json)
            }
        }
        Some(Command::Replay(args)) => {
            let (scenario, replayer) = load_journal(&args.journal)?;
            let output = OutputOptions::from(&args.output);
            let named: Vec<(&str, &std::path::Path)> =
                [("--csv", &output.csv), ("--record", &output.recording.record)]
                    .into_iter()
                    .filter_map(|(flag, path)| Some((flag, path.as_deref()?)))
                    .collect();
            outputs::refuse_overwriting(&scenario, &[&args.journal], &named)?;
            match &args.verify_law {
                Some(command) => law_check::verify(scenario, replayer, &output, command),
                None => headless::replay(scenario, replayer, &output),
            }
        }
        Some(Command::Debrief(args)) => crate::run::debrief::run(&args.journal, args.json),
        Some(Command::Mc(args)) => {
            let law = law_options(&args.law)?;
            let scenario = load_with_law(&args.scenario.scenario, &args.scenario.set, &law)?;
            let shard = resolve_shard(args.shard)?;
            campaign::run(scenario, &args.campaign_options(shard), &law)
        }
        Some(Command::Sweep(args)) => {
            let law = law_options(&args.law)?;
            let scenario = load_with_law(&args.scenario.scenario, &args.scenario.set, &law)?;
            sweep::run(scenario, &SweepOptions::from(&args), &law)
        }
        Some(Command::Study(StudyCommand::Truth(args))) => {
            let law = law_options(&args.law)?;
            let scenario = load_with_law(&args.scenario.scenario, &args.scenario.set, &law)?;
            let options = study_truth::TruthOptions { csv: args.csv.clone(), jobs: args.jobs };
            study_truth::run(scenario, &options, &law)
        }
        Some(Command::LawCheck(args)) => {
            law_check::run(&args.command, args.law_timeout, args.law_start_timeout)
        }
        Some(Command::Summarize(args)) => summarize::run(&summarize::SummarizeOptions {
            files: args.files.clone(),
            parquet: args.parquet.clone(),
            json: args.json,
            missing: args.missing,
        }),
        Some(Command::Scenarios) => {
            print(&report::scenario_list())?;
            Ok(Outcome::Done)
        }
    }
}

/// The external law the flags ask for (a bad address is a usage error).
/// `--shard`, read from the scheduler's environment for `auto` (saying which it used).
fn resolve_shard(spec: Option<ShardSpec>) -> Result<Option<Shard>, Failure> {
    let Some(spec) = spec else { return Ok(None) };
    let (shard, source) =
        spec.resolve(|name| std::env::var(name).ok()).map_err(|e| Failure::setup(anyhow::anyhow!(e)))?;
    if let Some(source) = source {
        say(&source);
    }
    Ok(Some(shard))
}

fn law_options(args: &LawArgs) -> Result<LawOptions, Failure> {
    args.options().map_err(|e| Failure::setup(anyhow::Error::new(e)))
}

/// A scenario with its `--set`s and those the law flags stand for.
fn load_with_law(
    argument: &str,
    set: &[String],
    law: &LawOptions,
) -> Result<descent_scenario::Scenario, Failure> {
    let sets: Vec<String> = set.iter().cloned().chain(law.overrides()).collect();
    load_scenario(argument, &sets)
}

/// `descent` / `descent run`: the console, or the same flight headless when stdout is not a
/// terminal (then what `descent sim` with the same flags prints).
fn console(args: &RunArgs) -> Result<Outcome, Failure> {
    let output = OutputOptions::from(&args.output);
    let law = law_options(&args.law)?;
    let (scenario, replayer) = match &args.replay {
        Some(journal) => {
            let (scenario, replayer) = load_journal(journal)?;
            (scenario, Some(replayer))
        }
        None => {
            let name = args.scenario.as_deref().unwrap_or(descent_scenario::builtin::DEFAULT);
            let mut scenario = load_with_law(name, &args.set, &law)?;
            if let Some(index) = args.run_index {
                let briefing = if args.drill { Briefing::Drill } else { Briefing::Full };
                let tell = (!args.output.quiet).then_some(briefing);
                scenario = campaign_case(&scenario, args.seed, index, tell)?;
            }
            (crate::session::load::arm_malfunctions(scenario, &args.malfunction)?, None)
        }
    };
    if args.drill
        && scenario.case.is_none()
        && !scenario.has_jet_faults()
        && scenario.config.malfunctions.is_empty()
    {
        return Err(Failure::setup(anyhow::anyhow!(
            "--drill hides jet faults and malfunctions, and `{}` schedules none: fly a campaign case (--seed S --run-index K), a scenario with jet-fault events, or --malfunction ID",
            scenario.config.name
        )));
    }
    if !std::io::stdout().is_terminal() {
        say("stdout is not a terminal, so the console cannot open; running headless instead");
        return match replayer {
            Some(replayer) => headless::replay(scenario, replayer, &output),
            None => headless::run(scenario, &output, &headless::Flying { law, journal: None }),
        };
    }
    crate::tui::run(scenario, replayer, &output, ConsoleOptions::from(args), &law)
}
