//! `descent sim` and `descent replay`: a scenario (and a journal's commands) flown
//! headless as fast as possible, with a progress bar on a terminal, the outputs asked for,
//! and the summary at the end.

use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use crate::session::law::{self, LawHandle, LawOptions};
use crate::session::options::OutputOptions;
use crate::session::outputs::{self, RecordByDefault};
use crate::session::{Failure, Flight, Interrupt, Outcome, print, say};
use descent_core::integrate::ticks;
use descent_core::sim::Replayer;
use descent_scenario::Scenario;

/// Simulated time between two updates of the progress bar.
const PROGRESS_S: f64 = 0.5;

/// What a headless flight flies with beyond its scenario.
#[derive(Clone, Debug, Default)]
pub struct Flying {
    /// The external law the command line asks for.
    pub law: LawOptions,
    /// Where to keep the flight's journal.
    pub journal: Option<PathBuf>,
}

/// Flies `scenario` to its end and reports as `output` asks.
pub fn run(scenario: Scenario, output: &OutputOptions, flying: &Flying) -> Result<Outcome, Failure> {
    if !output.quiet
        && let Some(warning) = descent_core::analysis::energy::coning_energy_warning(&scenario.config)
    {
        say(&format!("warning: {warning}"));
    }
    fly(scenario, output, Launch::Fresh(flying))
}

/// `descent replay JOURNAL`: the journal's scenario with its commands at their ticks (and
/// its external law's answers from its tape), checked against the end the journal recorded.
pub fn replay(scenario: Scenario, replayer: Replayer, output: &OutputOptions) -> Result<Outcome, Failure> {
    fly(scenario, output, Launch::Replay(replayer, None))
}

/// How a headless flight starts.
pub enum Launch<'a> {
    Fresh(&'a Flying),
    /// A journal, with the law to check against its tape (`--verify-law`), if asked.
    Replay(Replayer, Option<LawHandle>),
}

pub fn fly(scenario: Scenario, output: &OutputOptions, launch: Launch<'_>) -> Result<Outcome, Failure> {
    let outputs = outputs::open(&scenario, output, RecordByDefault::Yes)?;
    let interrupt = Interrupt::signals();
    let journal_path = match &launch {
        Launch::Fresh(flying) => flying.journal.clone(),
        Launch::Replay(..) => None,
    };
    if let Some(path) = &journal_path {
        check_journal_path(path, &scenario, output, outputs.recording_path.as_deref())?;
    }
    let law = match &launch {
        Launch::Fresh(flying) => {
            let beside =
                outputs.recording_path.clone().or_else(|| journal_path.clone()).or(output.csv.clone());
            law::open(&scenario, &flying.law, beside.as_deref().map(law::log_path), interrupt)?
        }
        Launch::Replay(..) => None,
    };
    let mut flight = Flight::new(scenario, (), outputs.recorders);
    let mut expected = None;
    let replaying = matches!(launch, Launch::Replay(..));
    match launch {
        Launch::Replay(replayer, verifying) => {
            expected = replayer.expected.clone();
            flight = flight.replaying(replayer);
            if let Some(law) = verifying {
                flight = flight.verifying_law(law).map_err(Failure::setup)?;
            }
        }
        Launch::Fresh(_) => {
            if let Some(law) = law {
                flight = flight.with_law(law).map_err(Failure::setup)?;
            }
        }
    }
    if let Some(path) = journal_path {
        flight = flight.journaled(path, jiff::Timestamp::now().to_string());
    }
    let progress = progress_bar(&flight, output);
    let mut journal_error = None;
    while flight.sim().is_running() {
        let target = flight.sim().t_ns().saturating_add(ticks(PROGRESS_S));
        if let Err(e) = flight.advance_to(target, &interrupt) {
            // The summary says the flight failed, and why, as the exit code does.
            flight.fail_replay(e.to_string());
            journal_error = Some(e);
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
    if let Some(verification) = flight.verification() {
        return report_verification(&verification, output, &interrupt, summary);
    }
    if replaying && expected.is_none() && !output.quiet {
        say(
            "the journal recorded no end (its flight was killed): the replay flew on to the flight's own end, with nothing to check it against",
        );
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

/// `replay --verify-law`: 0 when every demand matched the journal's, 1 when one differed
/// (the criteria do not count), 130 when interrupted.
fn report_verification(
    verification: &law::Verification,
    output: &OutputOptions,
    interrupt: &Interrupt,
    summary: &descent_core::sim::Summary,
) -> Result<Outcome, Failure> {
    if interrupt.requested() {
        say(&format!(
            "interrupted at t = {:.3} s, after {} period(s) compared",
            summary.end_time_s, verification.periods
        ));
        return Ok(Outcome::Interrupted);
    }
    match &verification.first_difference {
        Some(difference) => {
            say(&format!("the law differs from the journal: {difference}"));
            Ok(Outcome::Criteria { met: false })
        }
        None => {
            if !output.quiet {
                say(&format!(
                    "every demand of the law matched the journal's, bit for bit ({} periods)",
                    verification.periods
                ));
            }
            Ok(Outcome::Done)
        }
    }
}

/// A journal may not overwrite an input of the run or another of its outputs.
fn check_journal_path(
    path: &Path,
    scenario: &Scenario,
    output: &OutputOptions,
    recording: Option<&Path>,
) -> Result<(), Failure> {
    let same = |other: &Path| {
        let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        canonical(other) == canonical(path)
    };
    let taken = scenario.input_files().iter().any(|f| same(f))
        || output.csv.as_deref().is_some_and(same)
        || recording.is_some_and(same);
    if taken {
        return Err(Failure::setup(anyhow::anyhow!(
            "--journal {}: that is an input or another output of the run",
            path.display()
        )));
    }
    if path.is_dir() {
        return Err(Failure::setup(anyhow::anyhow!("--journal {}: is a folder", path.display())));
    }
    Ok(())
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
