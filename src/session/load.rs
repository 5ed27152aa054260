//! Loading what a run flies: a scenario argument with its `--set` overrides, a console
//! journal with the scenario it flew, and one run of a campaign. Every error here happens
//! before a run starts (exit 2).

use std::path::Path;

use super::{Failure, say};
use descent_core::sim::Replayer;
use descent_scenario::dispersion::Dispersions;
use descent_scenario::journal::Journal;
use descent_scenario::{Briefing, Override, Scenario};

/// Loads a scenario argument with its `--set` overrides.
pub fn load_scenario(argument: &str, set: &[String]) -> Result<Scenario, Failure> {
    let overrides = set
        .iter()
        .map(|text| Override::parse(text).map_err(|e| Failure::setup(anyhow::anyhow!("--set {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    descent_scenario::load(argument, &overrides).map_err(Failure::setup)
}

/// Reads a journal file and the scenario it flew.
pub fn load_journal(path: &Path) -> Result<(Scenario, Replayer), Failure> {
    let (journal, scenario) = read_journal(path)?;
    let replayer =
        journal.replayer().map_err(|e| Failure::setup(anyhow::anyhow!("{}: {e}", path.display())))?;
    Ok((scenario, replayer))
}

/// Reads a journal file, and the scenario its flight started with.
pub fn read_journal(path: &Path) -> Result<(Journal, Scenario), Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::setup(anyhow::anyhow!("{}: {e}", path.display()));
    let text = descent_scenario::read_input(path).map_err(|e| fail(&format!("cannot read: {e}")))?;
    let journal = Journal::from_toml(&text).map_err(|e| fail(&e))?;
    let scenario = journal_scenario(&journal).map_err(|e| fail(&e.error))?;
    Ok((journal, scenario))
}

/// The scenario a journal's flight started with: its text with its overrides and, for a
/// campaign run, the same draw again (the draw is a function of the seed and index only).
pub fn journal_scenario(journal: &Journal) -> Result<Scenario, Failure> {
    let fail = |e: &dyn std::fmt::Display| Failure::setup(anyhow::anyhow!("the journal's scenario: {e}"));
    let overrides = journal.parsed_overrides().map_err(|e| fail(&e))?;
    let scenario = descent_scenario::from_source(journal.source(), &overrides).map_err(|e| fail(&e))?;
    let scenario = match journal.campaign {
        Some(run) => campaign_case(&scenario, run.seed, run.run_index, None)?,
        None => scenario,
    };
    scenario.arming(&journal.malfunctions).map_err(|e| fail(&e))
}

/// The scenario flying the library's malfunctions `ids` (`--malfunction`): an unknown id, or
/// one that follows a malfunction not armed, is a usage error.
pub fn arm_malfunctions(scenario: Scenario, ids: &[String]) -> Result<Scenario, Failure> {
    if ids.is_empty() {
        return Ok(scenario);
    }
    scenario.arming(ids).map_err(|e| Failure::setup(anyhow::anyhow!("--malfunction: {e}")))
}

/// Run `index` of a campaign with master seed `seed`, as `descent mc` flies it. With a
/// briefing, the user is told the drawn values and, unless it is a drill, the jet faults
/// drawn with their jets and times.
pub fn campaign_case(
    base: &Scenario,
    seed: u64,
    index: u64,
    briefing: Option<Briefing>,
) -> Result<Scenario, Failure> {
    let dispersions = Dispersions::parse(base).map_err(Failure::setup)?;
    let draw = dispersions.draw(seed, index).map_err(|e| Failure::setup(anyhow::anyhow!(e)))?;
    let scenario = draw.apply(base).map_err(Failure::setup)?;
    let Some(briefing) = briefing else { return Ok(scenario) };
    if dispersions.is_empty() {
        // `mc` flies such a scenario too (every run the same), and prints run indices for it.
        say(&format!("{} has no dispersions: run {index} is its nominal flight", base.config.name));
        return Ok(scenario);
    }
    let values: Vec<String> = draw.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    say(&format!("run {index} of seed {seed} (run seed {:#018x}): {}", draw.seed, values.join(", ")));
    if briefing == Briefing::Drill {
        // Not even whether there are any: that would be a clue too.
        say("jet failures: hidden until they happen (a drill)");
    } else if !draw.failures.is_empty() {
        let failures: Vec<String> = draw
            .failures
            .iter()
            .map(|(jet, fault, at)| format!("{jet} {} at {at} s", fault.name()))
            .collect();
        say(&format!("jet failures: {}", failures.join(", ")));
    }
    Ok(scenario)
}
