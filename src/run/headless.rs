//! `descent sim` and `descent replay`: a scenario (and a journal's commands) run headless
//! as fast as possible, with a progress bar on a terminal, the outputs asked for, and the
//! summary at the end.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use super::output::RecordByDefault;
use super::{Failure, Outcome, interrupt, report, say};
use crate::cli::OutputArgs;
use crate::integrate::ticks;
use crate::scenario::Scenario;
use crate::sim::Sim;
use crate::sim::journal::Replayer;

/// Simulated time between two looks at the interrupt flag and the progress bar.
const CHUNK_S: f64 = 0.05;

/// Runs `scenario` to its end and reports as `output` asks.
pub fn run(scenario: Scenario, output: &OutputArgs) -> Result<Outcome, Failure> {
    fly(scenario, output, None)
}

/// `descent replay JOURNAL`: the journal's scenario with its commands at their ticks.
pub fn replay(journal_path: &std::path::Path, output: &OutputArgs) -> Result<Outcome, Failure> {
    let (scenario, replayer) = super::load_journal(journal_path)?;
    fly(scenario, output, Some(replayer))
}

fn fly(scenario: Scenario, output: &OutputArgs, mut replayer: Option<Replayer>) -> Result<Outcome, Failure> {
    let expected = replayer.as_ref().and_then(|r| r.expected.clone());
    let outputs = super::output::open(&scenario, output, RecordByDefault::Yes)?;
    let mut recorders = outputs.recorders;
    interrupt::install();
    let mut sim = Sim::new(scenario);
    let progress = progress_bar(&sim, output);
    let chunk_ns = ticks(CHUNK_S);
    let mut journal_error = None;
    while sim.is_running() {
        if let Some(replayer) = &mut replayer
            && let Err(e) = replayer.apply_due(&mut sim, &mut recorders)
        {
            journal_error = Some(e);
            sim.interrupt(&mut recorders);
            break;
        }
        let mut target = sim.t_ns().saturating_add(chunk_ns);
        if let Some(next) = replayer.as_ref().and_then(Replayer::next_tick) {
            target = target.min(next);
        }
        sim.advance_to(target, &mut recorders);
        if sim.is_running() && interrupt::requested() {
            sim.interrupt(&mut recorders);
        }
        progress.set_position(altitude_progress(&sim));
    }
    progress.finish_and_clear();

    let summary = sim.summary();
    for recorder in &mut recorders {
        recorder
            .finish(&summary)
            .map_err(|e| Failure::running(anyhow::Error::new(e).context("writing output")))?;
    }
    if !output.quiet {
        if output.json {
            let text = serde_json::to_string_pretty(&summary)
                .context("formatting the summary")
                .map_err(Failure::running)?;
            super::print(&format!("{text}\n"))?;
        } else {
            super::print(&report::summary_text(&summary))?;
        }
    }
    if !output.quiet {
        if let Some(path) = &outputs.recording_path {
            say(&format!("recording {} (open it with: rerun {})", path.display(), path.display()));
        }
        for note in &outputs.notes {
            say(note);
        }
    }
    if let Some(e) = journal_error {
        return Err(Failure::running(anyhow::Error::new(e).context("the journal does not replay")));
    }
    // A replay the user stopped (Ctrl-C) is not expected to match.
    if let Some(expected) = expected.filter(|_| !interrupt::requested()) {
        let differences = expected.differences(&summary);
        if !differences.is_empty() {
            let list = differences.join("; ");
            return Err(Failure::running(anyhow::anyhow!(
                "the replay differs from the journal's flight: {list}"
            )));
        }
        if !output.quiet {
            say("the replay matches the journal's flight bit for bit");
        }
    }
    let outcome = Outcome::of_run(sim.status(), &summary)?;
    if outcome == Outcome::Interrupted && !output.quiet {
        say(&format!("interrupted at t = {:.3} s; outputs written up to there", summary.end_time_s));
    }
    Ok(outcome)
}

fn progress_bar(sim: &Sim, output: &OutputArgs) -> ProgressBar {
    if output.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    let style = ProgressStyle::with_template(
        "{spinner} {msg} [{bar:40}] {percent:>3}% of the descent, {elapsed} elapsed",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_message(sim.scenario().name.clone());
    bar
}

/// How far down the descent is, in thousandths of the way to the end altitude.
fn altitude_progress(sim: &Sim) -> u64 {
    let start = sim.scenario().entry.altitude_m;
    let end = sim.scenario().end.parachute_altitude_m;
    let fraction = (start - sim.state().altitude_m) / (start - end);
    (fraction.clamp(0.0, 1.0) * 1000.0) as u64
}
