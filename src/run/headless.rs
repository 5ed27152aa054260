//! `descent sim` and `descent replay`: a scenario (and a journal's commands) flown
//! headless as fast as possible, with a progress bar on a terminal, the outputs asked for,
//! and the summary at the end.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::session::options::OutputOptions;
use crate::session::outputs::{self, RecordByDefault};
use crate::session::{Failure, Flight, Interrupt, Outcome, print, say};
use descent_core::integrate::ticks;
use descent_core::sim::Replayer;
use descent_scenario::Scenario;

/// Simulated time between two updates of the progress bar.
const PROGRESS_S: f64 = 0.5;

/// Flies `scenario` to its end and reports as `output` asks.
pub fn run(scenario: Scenario, output: &OutputOptions) -> Result<Outcome, Failure> {
    fly(scenario, output, None)
}

/// `descent replay JOURNAL`: the journal's scenario with its commands at their ticks,
/// checked against the end the journal recorded.
pub fn replay(scenario: Scenario, replayer: Replayer, output: &OutputOptions) -> Result<Outcome, Failure> {
    fly(scenario, output, Some(replayer))
}

fn fly(scenario: Scenario, output: &OutputOptions, replayer: Option<Replayer>) -> Result<Outcome, Failure> {
    let outputs = outputs::open(&scenario, output, RecordByDefault::Yes)?;
    let interrupt = Interrupt::signals();
    let mut flight = Flight::new(scenario, (), outputs.recorders);
    let expected = replayer.as_ref().and_then(|r| r.expected.clone());
    if let Some(replayer) = replayer {
        flight = flight.replaying(replayer);
    }
    let progress = progress_bar(&flight, output);
    let mut journal_error = None;
    while flight.sim().is_running() {
        let target = flight.sim().t_ns().saturating_add(ticks(PROGRESS_S));
        if let Err(e) = flight.advance_to(target, &interrupt) {
            journal_error = Some(e);
            flight.interrupt();
        }
        progress.set_position(altitude_progress(&flight));
    }
    progress.finish_and_clear();

    let finished = flight.finish();
    let summary = &finished.summary;
    if !output.quiet {
        if output.json {
            let text = serde_json::to_string_pretty(summary)
                .context("formatting the summary")
                .map_err(Failure::running)?;
            print(&format!("{text}\n"))?;
        } else {
            print(&summary.to_string())?;
        }
        if let (Some(path), None) = (&outputs.recording_path, &finished.output_error) {
            say(&format!("recording {} (open it with: rerun {})", path.display(), path.display()));
        }
        for note in &outputs.notes {
            say(note);
        }
    }
    if let Some(e) = finished.output_error {
        return Err(Failure::running(anyhow::Error::new(e).context("writing output")));
    }
    if let Some(e) = journal_error {
        return Err(Failure::running(anyhow::Error::new(e).context("the journal does not replay")));
    }
    // A replay the user stopped (Ctrl-C) is not expected to match.
    if let Some(expected) = expected.filter(|_| !interrupt.requested()) {
        let differences = expected.differences(summary);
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
    let outcome = Outcome::of_run(flight.sim().status(), summary)?;
    if outcome == Outcome::Interrupted && !output.quiet {
        say(&format!("interrupted at t = {:.3} s; outputs written up to there", summary.end_time_s));
    }
    Ok(outcome)
}

fn progress_bar(flight: &Flight, output: &OutputOptions) -> ProgressBar {
    if output.quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    let style = ProgressStyle::with_template(
        "{spinner} {msg} [{bar:40}] {percent:>3}% of the descent, {elapsed} elapsed",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_message(flight.sim().config().name.clone());
    bar
}

/// How far down the descent is, in thousandths of the way to the end altitude.
fn altitude_progress(flight: &Flight) -> u64 {
    let scenario = flight.sim().scenario();
    let start = scenario.config.entry.altitude_m;
    let end = scenario.config.end.parachute_altitude_m;
    let fraction = (start - flight.sim().state().altitude_m) / (start - end);
    (fraction.clamp(0.0, 1.0) * 1000.0) as u64
}
