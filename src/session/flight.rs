//! The one flight driver every front end uses: headless runs, replays, campaign runs,
//! re-flown worst runs and the console. A [`Flight`] owns the simulation, the front end's
//! own observer, the recorders, an optional journal being replayed and an optional journal
//! file being written; it advances in chunks (so an interrupt acts within one), applies
//! journal commands at their ticks and the operator's commands where the flight stands,
//! and at the end closes every output once.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use super::interrupt::Interrupt;
use super::law::{LawError, LawHandle, Verification, VerifyPort};
use crate::session::Sim;
use descent_core::control::external::TapePort;
use descent_core::integrate::ticks;
use descent_core::sim::{
    Command, CommandError, EndReason, Level, LogEntry, Observer, RunEnd, Status, Summary,
};
use descent_core::sim::{Expected, Replayer};
use descent_record::Recorder;
use descent_scenario::Scenario;
use descent_scenario::journal::{Journal, JournalError};

/// Why a flight with an external law cannot rewind.
pub const NO_REWIND_WITH_A_LAW: &str =
    "a flight with an external law cannot go back: the law would have to fly it again from its start";

/// Simulated time between two looks at the interrupt, at the most.
const CHUNK_S: f64 = 0.05;

/// Steps between two looks at the interrupt, at the most: at a 1 ns step 50 ms of flight
/// are 50 million steps (seconds of computing), 20 000 are a few milliseconds at any step.
const CHUNK_STEPS: f64 = 20_000.0;

/// A journal file kept up to date as the flight goes (the console's).
struct JournalFile {
    journal: Journal,
    path: PathBuf,
}

/// What a finished flight leaves.
#[derive(Debug)]
pub struct Finished {
    pub summary: Summary,
    /// The first error of an output (recording, CSV) while it was written or closed.
    pub output_error: Option<std::io::Error>,
}

/// What a rewind did.
#[derive(Clone, Debug, PartialEq)]
pub struct Rewound {
    /// Where the flight stood, and where it stands now (the first step end at or after
    /// the asked time).
    pub from_ns: i64,
    pub to_ns: i64,
    /// Operator commands after `to_ns` that were dropped.
    pub discarded: usize,
    /// How many rewinds this flight has had, this one included.
    pub number: usize,
}

/// One flight and everything it writes to.
pub struct Flight<V: Observer = ()> {
    /// The scenario as the flight started, for re-flying it (a rewind).
    initial: Scenario,
    sim: Sim,
    view: V,
    recorders: Vec<Box<dyn Recorder>>,
    replayer: Option<Replayer>,
    journal: Option<JournalFile>,
    /// Problems with the journal file, said once the flight is over.
    notes: Vec<String>,
    rewinds: usize,
    /// The external law the flight asks, told of the flight's end.
    law: Option<LawHandle>,
    /// What checking a law against a replayed journal's tape found (`replay --verify-law`).
    verification: Option<Arc<Mutex<Verification>>>,
    /// Stop at the step that asks for the go/no-go call (a console waiting for it).
    holds_for_call: bool,
    /// The scored debrief, for the journal and the recordings at the finish.
    debrief: Option<descent_scenario::journal::JournalDebrief>,
}

impl<V: Observer> Flight<V> {
    /// A flight of `scenario` at its entry state, reporting to `view` and `recorders`.
    pub fn new(scenario: Scenario, view: V, recorders: Vec<Box<dyn Recorder>>) -> Self {
        Self {
            initial: scenario.clone(),
            sim: Sim::new(scenario),
            view,
            recorders,
            replayer: None,
            journal: None,
            notes: Vec::new(),
            rewinds: 0,
            law: None,
            verification: None,
            holds_for_call: false,
            debrief: None,
        }
    }

    /// Stops the flight at the step that asks for the go/no-go call (not while a journal is
    /// replayed: its call, or its silence, is in the journal).
    pub fn holding_for_call(mut self) -> Self {
        self.holds_for_call = true;
        self
    }

    /// Whether the flight stands where it asked for the go/no-go call, unanswered.
    pub fn awaits_call(&self) -> bool {
        self.sim.go_no_go().awaits_at(self.sim.t_ns())
    }

    /// The scored debrief of the ended flight, kept in its journal and recordings when it
    /// finishes.
    pub fn set_debrief(&mut self, debrief: descent_scenario::journal::JournalDebrief) {
        self.debrief = Some(debrief);
    }

    /// Checks `law` against the replayed journal's tape: the law is asked every period and
    /// its demand compared with the journal's, which the flight keeps flying.
    pub fn verifying_law(mut self, law: LawHandle) -> Result<Self, LawError> {
        let (seed, run_index) = self.initial.case.map_or((0, 0), |c| (c.seed, c.run_index));
        law.with(|connection| connection.reset(seed, run_index))?;
        let tape = self.replayer.as_ref().map(|r| r.law_tape.clone()).unwrap_or_default();
        let verdict = Arc::new(Mutex::new(Verification::default()));
        self.sim.connect_law(Box::new(VerifyPort::new(law.clone(), tape, verdict.clone())));
        self.verification = Some(verdict);
        self.law = Some(law);
        Ok(self)
    }

    /// What checking the law against the journal's tape found, if it was checked.
    pub fn verification(&self) -> Option<Verification> {
        self.verification
            .as_ref()
            .map(|v| v.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone())
    }

    /// Flies with the external law `law`, reset for this flight (its campaign seed and run
    /// index, 0 and 0 for a flight that is no campaign run).
    pub fn with_law(mut self, law: LawHandle) -> Result<Self, LawError> {
        let (seed, run_index) = self.initial.case.map_or((0, 0), |c| (c.seed, c.run_index));
        law.with(|connection| connection.reset(seed, run_index))?;
        let (names, identity) = law.with(|connection| {
            (connection.log_names.clone(), format!("{} {}\n", connection.name, connection.version))
        });
        for recorder in &mut self.recorders {
            recorder.law_columns(&names);
            recorder.attach_document("law", &identity);
        }
        self.sim.connect_law(Box::new(law.clone()));
        self.law = Some(law);
        Ok(self)
    }

    /// The external law the flight asks, if it has one.
    pub fn law(&self) -> Option<&LawHandle> {
        self.law.as_ref()
    }

    /// Replays `replayer`'s commands at their ticks, and answers the external law of the
    /// flight from its tape (no law process is needed).
    pub fn replaying(mut self, replayer: Replayer) -> Self {
        if !replayer.law_tape.is_empty() {
            self.sim.connect_law(Box::new(TapePort::new(replayer.law_tape.clone())));
        }
        self.replayer = Some(replayer);
        self
    }

    /// Keeps a journal of the flight at `path` (written now and after every command), so a
    /// crash loses nothing already done.
    pub fn journaled(mut self, path: PathBuf, created: String) -> Self {
        let journal = Journal::new(self.sim.scenario(), created);
        self.journal = Some(JournalFile { journal, path });
        self.write_journal();
        self
    }

    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    pub fn view(&self) -> &V {
        &self.view
    }

    pub fn view_mut(&mut self) -> &mut V {
        &mut self.view
    }

    pub fn is_replaying(&self) -> bool {
        self.replayer.is_some()
    }

    /// The flown flight's end as the replayed journal recorded it.
    pub fn expected(&self) -> Option<&Expected> {
        self.replayer.as_ref().and_then(|r| r.expected.as_ref())
    }

    pub fn journal_path(&self) -> Option<&Path> {
        self.journal.as_ref().map(|j| j.path.as_path())
    }

    /// The journal as it stands (the scenario and every command so far).
    pub fn journal(&self) -> Option<&Journal> {
        self.journal.as_ref().map(|j| &j.journal)
    }

    /// Stops replaying: the operator flies from here.
    pub fn take_over(&mut self) {
        self.replayer = None;
    }

    /// Whole steps until the clock reaches `target_ns` (the last step may end past it) or
    /// the flight ends, applying journal commands at their ticks and stopping at an
    /// interrupt. A journal that does not fit the flight stops being replayed and is the
    /// error (the flight itself goes on: the caller decides).
    pub fn advance_to(&mut self, target_ns: i64, interrupt: &Interrupt) -> Result<&Status, JournalError> {
        self.apply_due()?;
        while self.sim.is_running() && self.sim.t_ns() < target_ns {
            let chunk_ns = ticks((CHUNK_STEPS * self.sim.stepper().current_step_s()).min(CHUNK_S)).max(1);
            let mut goal = target_ns.min(self.sim.t_ns().saturating_add(chunk_ns));
            if let Some(next) = self.replayer.as_ref().and_then(Replayer::next_tick) {
                goal = goal.min(next);
            }
            let holding = self.holds_for_call && self.replayer.is_none();
            self.sim.stop_at_call(holding);
            let mut feed = (&mut self.view, &mut self.recorders);
            self.sim.advance_to(goal, &mut feed);
            self.apply_due()?;
            self.check_outputs();
            if self.sim.is_running() && interrupt.requested() {
                self.interrupt();
            }
            if holding && self.awaits_call() {
                break;
            }
        }
        self.check_nothing_left_to_replay()?;
        Ok(self.sim.status())
    }

    /// To the end of the flight.
    pub fn run_to_end(&mut self, interrupt: &Interrupt) -> Result<&Status, JournalError> {
        self.advance_to(i64::MAX, interrupt)
    }

    /// The operator's command, at the step boundary where the flight stands (journaled).
    pub fn apply(&mut self, command: Command) -> Result<(), CommandError> {
        let mut feed = (&mut self.view, &mut self.recorders);
        self.sim.apply(command, &mut feed)?;
        self.write_journal();
        Ok(())
    }

    /// Goes back to `to_ns`: the flight is re-flown from its start with the operator's
    /// commands up to `to_ns` (deterministic, so exactly as it was), reporting to `view`
    /// (a fresh one: it sees the flight again from the start) but not to the recorders,
    /// which saw it already. Later commands are dropped; the journal records the rewind
    /// and from now on holds the final flight's commands. The operator flies on from the
    /// first step end at or after `to_ns`.
    pub fn rewind(&mut self, to_ns: i64, view: V) -> Result<Rewound, JournalError> {
        if self.law.is_some() {
            return Err(JournalError::Unavailable(NO_REWIND_WITH_A_LAW.to_string()));
        }
        let from_ns = self.sim.t_ns();
        let to_ns = to_ns.clamp(0, from_ns);
        let commands: Vec<(i64, Command)> =
            self.sim.journal().iter().map(|e| (e.t_ns, e.command.clone())).collect();
        let kept = commands.iter().take_while(|(t, _)| *t <= to_ns).count();
        self.sim = Sim::new(self.initial.clone());
        self.view = view;
        self.replayer = Some(Replayer::first(&commands[..kept]));
        let recorders = std::mem::take(&mut self.recorders);
        let result = self.advance_to(to_ns, &Interrupt::never()).map(|_| ());
        self.recorders = recorders;
        self.replayer = None;
        result?;
        self.rewinds += 1;
        let rewound = Rewound {
            from_ns,
            to_ns: self.sim.t_ns(),
            discarded: commands.len() - kept,
            number: self.rewinds,
        };
        for recorder in &mut self.recorders {
            recorder.rewind(rewound.number, from_ns, rewound.to_ns);
        }
        if let Some(file) = &mut self.journal {
            file.journal.rewinds.push(descent_scenario::journal::Rewind {
                from_ns,
                to_ns: rewound.to_ns,
                discarded: rewound.discarded,
            });
        }
        self.write_journal();
        Ok(rewound)
    }

    /// Ends the flight where it stands because a signal asked.
    pub fn interrupt(&mut self) {
        let mut feed = (&mut self.view, &mut self.recorders);
        self.sim.interrupt(&mut feed);
    }

    /// Ends the flight where it stands as failed: its journal cannot be replayed further.
    pub fn fail_replay(&mut self, message: String) {
        let mut feed = (&mut self.view, &mut self.recorders);
        self.sim.fail_replay(message, &mut feed);
    }

    /// Ends the flight where it stands because the operator quit (journaled as a quit, so
    /// its replay ends the same way).
    pub fn quit(&mut self) {
        let mut feed = (&mut self.view, &mut self.recorders);
        self.sim.quit(&mut feed);
        self.write_journal();
    }

    /// Ends the flight if it is still going, writes the journal (with the end a replay
    /// must reproduce) into its file and the recording, and closes every recorder.
    pub fn finish(&mut self) -> Finished {
        self.interrupt();
        let summary = self.sim.summary();
        if let Some(law) = &self.law {
            law.with(|connection| connection.end(&summary));
        }
        if let Some(file) = &mut self.journal {
            file.journal.expected = Some(Expected::of(&summary));
            file.journal.debrief = self.debrief.clone();
        }
        self.write_journal();
        if let Some(text) = self.journal.as_ref().and_then(|file| file.journal.to_toml().ok()) {
            for recorder in &mut self.recorders {
                recorder.attach_document("journal", &text);
            }
        }
        if let Some(debrief) = &self.debrief {
            let table = debrief.table.join("\n");
            for recorder in &mut self.recorders {
                recorder.attach_document("debrief", &table);
            }
        }
        let mut output_error = None;
        for recorder in &mut self.recorders {
            if let Err(e) = recorder.finish(&summary) {
                output_error.get_or_insert(e);
            }
        }
        self.recorders.clear();
        let mut summary = summary;
        if let Some(e) = &output_error
            && summary.error.is_none()
        {
            // The flight ended, but what it wrote did not: the run has failed all the same.
            summary.end_reason = RunEnd::Failed;
            summary.error = Some(format!("an output failed at the end: {e}"));
            summary.criteria_met = false;
        }
        Finished { summary, output_error }
    }

    /// Stops the flight as failed when an output has failed (a full disk): going on would
    /// lose what the outputs should have kept without anybody knowing.
    fn check_outputs(&mut self) {
        if !self.sim.is_running() {
            return;
        }
        if let Some(message) = self.recorders.iter().find_map(|r| r.error()) {
            let mut feed = (&mut self.view, &mut self.recorders);
            self.sim.fail_output(message, &mut feed);
        }
    }

    /// What went wrong with the journal file, for after the flight.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// A flight that ended (not interrupted here) with journal commands still to apply: the
    /// journal has commands after its own end, which would otherwise be dropped unseen.
    fn check_nothing_left_to_replay(&mut self) -> Result<(), JournalError> {
        if self.sim.is_running() || *self.sim.status() == Status::Ended(EndReason::Interrupted) {
            return Ok(());
        }
        let Some((index, t_ns)) = self.replayer.as_ref().and_then(Replayer::unapplied) else { return Ok(()) };
        self.replayer = None;
        let message = format!("comes after the flight's end at t = {} ns", self.sim.t_ns());
        Err(JournalError::Command { index, t_ns, message })
    }

    /// Applies the replayed journal's commands due now; drops the replayer on an error.
    fn apply_due(&mut self) -> Result<(), JournalError> {
        let Some(replayer) = self.replayer.as_mut() else { return Ok(()) };
        let applied = self.sim.journal().len();
        let mut feed = (&mut self.view, &mut self.recorders);
        let result = replayer.apply_due(&mut self.sim, &mut feed);
        if self.sim.journal().len() != applied {
            self.write_journal();
        }
        if result.is_err() {
            self.replayer = None;
        }
        result.map_err(JournalError::from)
    }

    /// Rewrites the journal file (a few kB) from the simulation's commands.
    fn write_journal(&mut self) {
        let Some(file) = &mut self.journal else { return };
        file.journal.record(self.sim.journal());
        file.journal.record_law_tape(self.sim.law_tape());
        let stopped_at = |reason: EndReason| match self.sim.status() {
            Status::Ended(r) if *r == reason => Some(self.sim.t_ns()),
            _ => None,
        };
        file.journal.interrupted_at_ns = stopped_at(EndReason::Interrupted);
        file.journal.quit_at_ns = stopped_at(EndReason::Quit);
        let written = match file.journal.to_toml() {
            Ok(text) => std::fs::write(&file.path, text).map_err(|e| e.to_string()),
            Err(e) => Err(e.to_string()),
        };
        if let Err(e) = written {
            let note = format!("cannot write the journal {}: {e}", file.path.display());
            let entry = LogEntry { t_ns: self.sim.t_ns(), level: Level::Error, text: note.clone() };
            self.view.log(&entry);
            if !self.notes.contains(&note) {
                self.notes.push(note.clone());
            }
            let mut feed = (&mut self.view, &mut self.recorders);
            self.sim.fail_output(note, &mut feed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use descent_core::config::SetValue;
    use descent_core::control::{ControlMode, JetId};
    use descent_record::MemoryRecorder;
    use descent_scenario::{KeyPath, Override};

    fn scenario() -> Scenario {
        descent_scenario::load("bakry2022", &[Override::parse("end.max_time_s=60").unwrap()]).unwrap()
    }

    #[test]
    fn replaying_a_journal_reproduces_the_flight_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("flight.journal.toml");
        // The original flight, driven in uneven chunks as a console would.
        let never = Interrupt::never();
        let mut original = Flight::new(scenario(), MemoryRecorder::default(), Vec::new())
            .journaled(path.clone(), String::new());
        original.advance_to(ticks(2.0) + 777, &never).unwrap();
        original.apply(Command::SetControl(ControlMode::Manual)).unwrap();
        original.advance_to(ticks(4.1), &never).unwrap();
        original.apply(Command::Fire { jet: JetId::RollPlus, duration_ns: 80_000_000 }).unwrap();
        original.advance_to(ticks(9.3), &never).unwrap();
        original.apply(Command::SetControl(ControlMode::BELLMAN)).unwrap();
        let set = Command::Set {
            key: KeyPath::parse("integrator.method").unwrap(),
            value: SetValue::new("\"variable\""),
        };
        original.apply(set).unwrap();
        original.advance_to(ticks(20.0) + 12_345, &never).unwrap();
        let flown = original.finish();

        let (replay_scenario, replayer) = super::super::load_journal(&path).unwrap();
        let mut replay =
            Flight::new(replay_scenario, MemoryRecorder::default(), Vec::new()).replaying(replayer);
        let expected = replay.expected().cloned().unwrap();
        replay.run_to_end(&never).unwrap();
        let replayed = replay.finish();

        assert_eq!(replayed.summary, flown.summary);
        assert!(expected.differences(&replayed.summary).is_empty());
        assert_eq!(replay.view().samples, original.view().samples);
        assert_eq!(replay.view().edges, original.view().edges);
        assert_eq!(replay.sim().t_ns(), original.sim().t_ns());
    }

    #[test]
    fn a_campaign_cases_journal_draws_the_case_again_and_replays_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("case.journal.toml");
        let base =
            descent_scenario::load("bakry2022-dispersed", &[Override::parse("end.max_time_s=60").unwrap()])
                .unwrap();
        // Seed 3, run 52 draws transverse+ failing off at 48.7 s: the fault must come back too.
        let case = super::super::campaign_case(&base, 3, 52, None).unwrap();
        assert!(case.has_jet_faults(), "{:?}", case.config.events);
        let never = Interrupt::never();
        let mut original = Flight::new(case.clone(), MemoryRecorder::default(), Vec::new())
            .journaled(path.clone(), String::new());
        original.advance_to(ticks(3.0) + 321, &never).unwrap();
        original.apply(Command::SetControl(ControlMode::Manual)).unwrap();
        original.apply(Command::Fire { jet: JetId::RollMinus, duration_ns: 60_000_000 }).unwrap();
        original.apply(Command::SetControl(ControlMode::BELLMAN)).unwrap();
        original.run_to_end(&never).unwrap();
        let flown = original.finish();

        let text = std::fs::read_to_string(&path).unwrap();
        let journal = Journal::from_toml(&text).unwrap();
        assert_eq!(journal.overrides, ["end.max_time_s=60"], "the base's overrides only");
        let run = journal.campaign.expect("the campaign run is journaled");
        assert_eq!((run.seed, run.run_index), (3, 52));

        let (replay_scenario, replayer) = super::super::load_journal(&path).unwrap();
        assert_eq!(replay_scenario.config.events, case.config.events, "the drawn faults, drawn again");
        assert_eq!(replay_scenario.case, case.case);
        let mut replay =
            Flight::new(replay_scenario, MemoryRecorder::default(), Vec::new()).replaying(replayer);
        replay.run_to_end(&never).unwrap();
        let replayed = replay.finish();
        assert_eq!(replayed.summary, flown.summary);
        assert!(journal.expected.unwrap().differences(&replayed.summary).is_empty());
        assert_eq!(replay.view().samples, original.view().samples);
        assert_eq!(replay.view().firings, original.view().firings);
    }

    #[test]
    fn a_master_seed_beyond_toml_integers_survives_the_journal() {
        let base = descent_scenario::load("bakry2022-dispersed", &[]).unwrap();
        let case = super::super::campaign_case(&base, u64::MAX, 2, None).unwrap();
        let journal = Journal::new(&case, String::new());
        let back = Journal::from_toml(&journal.to_toml().unwrap()).unwrap();
        let run = back.campaign.unwrap();
        assert_eq!((run.seed, run.run_index), (u64::MAX, 2));
        let again = super::super::journal_scenario(&back).unwrap();
        assert_eq!(again.config.events, case.config.events);
    }

    #[test]
    fn a_journal_that_cannot_be_written_fails_the_flight_at_once() {
        let mut flight = Flight::new(scenario(), MemoryRecorder::default(), Vec::new())
            .journaled("/dev/full".into(), String::new());
        flight.run_to_end(&Interrupt::never()).unwrap();
        let finished = flight.finish();
        assert_eq!(finished.summary.end_reason, RunEnd::Failed);
        let error = finished.summary.error.unwrap_or_default();
        assert!(error.contains("/dev/full") && error.contains("No space left"), "{error}");
        assert!(flight.sim().time_s() < 0.1, "stopped where it failed, at the start");
    }

    #[test]
    fn a_command_off_the_step_grid_stops_the_replay_with_a_reason() {
        let mut journal = Journal::new(&scenario(), String::new());
        journal.commands.push(descent_scenario::journal::JournalLine {
            t_ns: 1_500,
            action: descent_scenario::journal::JournalCommand::Mark { note: "odd".into() },
        });
        let replayer = journal.replayer().unwrap();
        let mut flight = Flight::new(scenario(), (), Vec::new()).replaying(replayer);
        let error = flight.run_to_end(&Interrupt::never()).unwrap_err();
        assert!(error.to_string().contains("without a step boundary"), "{error}");
        assert!(!flight.is_replaying());
    }

    #[test]
    fn a_rewind_re_flies_exactly_drops_later_commands_and_its_journal_replays_the_final_flight() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("flight.journal.toml");
        let never = Interrupt::never();
        let mut flight = Flight::new(scenario(), MemoryRecorder::default(), Vec::new())
            .journaled(path.clone(), String::new());
        flight.advance_to(ticks(5.0), &never).unwrap();
        flight.apply(Command::SetControl(ControlMode::Manual)).unwrap();
        flight.advance_to(ticks(12.0), &never).unwrap();
        flight.apply(Command::SetControl(ControlMode::BELLMAN)).unwrap();
        flight.advance_to(ticks(30.0), &never).unwrap();

        // The same flight with only the first command, flown straight to 9 s.
        let mut straight = Flight::new(scenario(), MemoryRecorder::default(), Vec::new());
        straight.advance_to(ticks(5.0), &never).unwrap();
        straight.apply(Command::SetControl(ControlMode::Manual)).unwrap();
        straight.advance_to(ticks(9.0), &never).unwrap();

        let rewound = flight.rewind(ticks(9.0), MemoryRecorder::default()).unwrap();
        assert_eq!((rewound.discarded, rewound.number), (1, 1));
        assert_eq!(rewound.to_ns, straight.sim().t_ns());
        assert_eq!(flight.sim().state(), straight.sim().state(), "re-flown exactly");
        assert_eq!(flight.view().samples, straight.view().samples, "the view sees the flight again");
        assert_eq!(flight.sim().journal().len(), 1);

        flight.advance_to(ticks(20.0), &never).unwrap();
        flight.apply(Command::Mark { note: "after the rewind".into() }).unwrap();
        let flown = flight.finish();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("[[rewind]]") && text.contains("discarded = 1"), "{text}");
        let (replay_scenario, replayer) = super::super::load_journal(&path).unwrap();
        let mut replay = Flight::new(replay_scenario, (), Vec::new()).replaying(replayer);
        replay.run_to_end(&never).unwrap();
        let replayed = replay.finish();
        assert_eq!(replayed.summary, flown.summary, "the journal replays the final flight");
    }
}
