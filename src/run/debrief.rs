//! `descent debrief JOURNAL`: a journal's flight flown again headless, and its scored
//! debrief (as a table, or `--json`), checked against the one the console saved in it.

use std::path::Path;

use crate::session::load::read_journal;
use crate::session::{Debrief, Failure, Flight, Interrupt, Outcome, print, say};
use descent_core::sim::{EndReason, Status};

/// Prints the debrief of the journal at `path`: exit 0 when it matches the one the journal
/// saved (or it saved none), 3 when it differs.
pub fn run(path: &Path, json: bool) -> Result<Outcome, Failure> {
    let (journal, scenario) = read_journal(path)?;
    let replayer =
        journal.replayer().map_err(|e| Failure::setup(anyhow::anyhow!("{}: {e}", path.display())))?;
    let mut flight = Flight::new(scenario.clone(), (), Vec::new()).replaying(replayer);
    flight.run_to_end(&Interrupt::signals()).map_err(|e| {
        Failure::running(anyhow::anyhow!("{}: the journal does not replay: {e}", path.display()))
    })?;
    if *flight.sim().status() == Status::Ended(EndReason::Interrupted) && journal.interrupted_at_ns.is_none()
    {
        return Ok(Outcome::Interrupted);
    }
    flight.finish();
    let debrief = Debrief::of(&scenario, flight.sim());
    if json {
        let text = serde_json::to_string_pretty(&debrief)
            .map_err(|e| Failure::running(anyhow::anyhow!("cannot write the debrief as JSON: {e}")))?;
        print(&format!("{text}\n"))?;
    } else {
        print(&debrief.to_string())?;
    }
    if journal.expected.is_none() {
        say(
            "the journal recorded no end (its flight was killed): debriefed as flown on to its end with no further command",
        );
    }
    match &journal.debrief {
        None => say("the journal saved no debrief to check this one against"),
        Some(saved) if *saved == debrief.record() => {
            say("it matches the debrief the console saved in the journal, bit for bit")
        }
        Some(saved) => {
            return Err(Failure::running(anyhow::anyhow!(
                "it differs from the debrief the console saved in the journal (score {} there, {} here)",
                saved.score,
                debrief.score.score
            )));
        }
    }
    Ok(Outcome::Done)
}
