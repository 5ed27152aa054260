//! The interactive console: terminal setup and restore, and the frame loop that follows
//! the wall clock at a warp factor, turns keys into simulation commands, and draws. The
//! simulation never runs inside the draw call, and frame times never shape its steps: it
//! advances whole steps toward each frame's target, and commands take effect at the step
//! boundary where they are applied (which the journal records).

pub mod app;
pub mod history;
pub mod keys;
pub mod pacer;
pub mod prompt;
mod terminal;
pub mod timeline;
pub mod view;
mod write_scenario;

#[cfg(test)]
pub(crate) mod tests;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use ratatui::DefaultTerminal;
use ratatui::crossterm::event::Event;

use crate::session::law::{self as session_law, LawHandle, LawOptions};
use crate::session::options::{ConsoleOptions, OutputOptions};
use crate::session::outputs::{self, RecordByDefault};
use crate::session::{Debrief, Failure, Flight, Interrupt, Outcome, interrupt, journal_scenario, print, say};
use app::{Action, App, Effect};
use descent_core::sim::{Command, Level};
use descent_core::sim::{Expected, Replayer};
use descent_scenario::{Briefing, Scenario};
use history::{History, Tick, TickKind};
use pacer::{PaceMeter, Pacer};
use view::{Pace, Screen, Theme};

/// A frame every 33 ms (30 fps).
const FRAME_S: f64 = 1.0 / 30.0;
/// Wall time a frame may spend stepping the simulation.
const STEP_BUDGET_S: f64 = 0.020;

/// The console on `scenario` (replaying `replayer` until the operator takes over); the
/// caller has checked that stdout is a terminal.
pub fn run(
    scenario: Scenario,
    replayer: Option<Replayer>,
    output: &OutputOptions,
    options: ConsoleOptions,
    law: &LawOptions,
) -> Result<Outcome, Failure> {
    interrupt::install();
    // The law is started before the terminal is taken, so its errors print as they are; its
    // stderr goes to a file (the console owns the terminal).
    let law = match replayer {
        Some(_) => None,
        None => {
            let log =
                outputs::default_recording_path(&scenario.config.name, Path::new(outputs::RECORDINGS_FOLDER))
                    .with_extension("law.log");
            if let Some(folder) = log.parent() {
                let _made = std::fs::create_dir_all(folder);
            }
            session_law::open(&scenario, law, Some(log), Interrupt::signals())?
        }
    };
    let mut console = Console::new(scenario, output.clone(), replayer, options, law)?;
    let mut terminal =
        ratatui::try_init().map_err(|e| Failure::setup(anyhow::anyhow!("cannot open the console: {e}")))?;
    let result = console.run(&mut terminal);
    if console.terminal_gone {
        // Nothing to restore, and writing to it fails: do not let the terminal's drop try.
        std::mem::forget(terminal);
    } else if ratatui::try_restore().is_err() {
        // The terminal is gone or refuses; there is nothing more to restore.
    }
    let (summary, debrief) = console.finish();
    // A terminal that failed mid-flight (it went away) ends the flight like a quit: the
    // recording and journal are kept; there may be nobody left to tell.
    if let Err(e) = result {
        say(&format!("the terminal failed ({e}); the flight was stopped and kept"));
    }
    // Stdout may have gone with the terminal; the journal and recording are written.
    let _nobody_to_tell = print(&summary.to_string());
    if let Some(debrief) = debrief {
        let _nobody_to_tell = print(&debrief.to_string());
    }
    for note in console.notes() {
        say(note);
    }
    Outcome::of_run(console.current.flight.sim().status(), &summary)
}

/// The external law as the header of the readouts names it: name, version, last round trip.
fn law_label(law: &LawHandle) -> String {
    law.with(|c| {
        let rtt = c
            .round_trips
            .last()
            .map_or_else(|| "-".to_string(), |d| format!("{:.2} ms", d.as_secs_f64() * 1e3));
        format!("law {} {} rtt {rtt}", c.name, c.version)
    })
}

/// One flight in the console: the flight driver with the console's history as its view,
/// and what the console says about its outputs.
struct ConsoleFlight {
    flight: Flight<History>,
    recording_label: String,
    recording_path: Option<PathBuf>,
    notes: Vec<String>,
    /// While a journal is replayed: the end it recorded (None: it has none, the flight
    /// was killed), said once the replay ends.
    replay_expected: Option<Option<Expected>>,
    /// The console's own lines at the top of the log (a restart, the scheduled events),
    /// for a rewind's fresh log too.
    opening: Vec<(Level, String)>,
    /// Which procedures the log has announced as called.
    announced: Vec<bool>,
}

/// A campaign case's drawn values, for the top of the log (its jet faults are among the
/// scheduled events, masked in a drill).
fn drawn_values(scenario: &Scenario) -> Option<String> {
    let case = scenario.case?;
    let drawn: Vec<String> = scenario
        .overrides
        .iter()
        .skip(case.base_overrides)
        .map(|o| o.text.trim_end_matches(" (dispersed)").replace('=', " = "))
        .collect();
    Some(format!("campaign run {} of seed {}: {}", case.run_index, case.seed, drawn.join(", ")))
}

/// A history whose log starts with the console's `opening` lines.
fn fresh_history(opening: &[(Level, String)]) -> History {
    let mut history = History::default();
    for (level, line) in opening {
        history.note(0.0, *level, line.clone());
    }
    history
}

impl ConsoleFlight {
    /// A new flight; `first_note` goes to the top of its log, before the flight's own lines.
    fn start(
        scenario: Scenario,
        output: &OutputOptions,
        replayer: Option<Replayer>,
        first_note: Option<&str>,
        options: ConsoleOptions,
        law: Option<LawHandle>,
    ) -> Result<Self, Failure> {
        let faults = options.briefing;
        let shown =
            if options.briefing == Briefing::Drill { scenario.drill_view() } else { scenario.clone() };
        // A console flight can be rewound: its recording keeps what it logged.
        let mut output = output.clone();
        output.recording.rewindable = true;
        let output = &output;
        let outputs = outputs::open(&shown, output, RecordByDefault::Yes)?;
        let journal_path = match &outputs.recording_path {
            Some(path) => path.with_extension("journal.toml"),
            None => {
                outputs::default_recording_path(&scenario.config.name, Path::new(outputs::RECORDINGS_FOLDER))
                    .with_extension("journal.toml")
            }
        };
        if let Some(folder) = journal_path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(folder)
                .map_err(|e| Failure::setup(anyhow::anyhow!("cannot create {}: {e}", folder.display())))?;
        }
        let recording_label = match &outputs.recording_path {
            Some(path) => path.display().to_string(),
            None if output.recording.connect.is_some() => "live viewer".to_string(),
            None => "off".to_string(),
        };
        let mut lines: Vec<String> = first_note.map(str::to_string).into_iter().collect();
        lines.extend(drawn_values(&scenario));
        lines.extend(scenario.event_lines(faults).into_iter().map(|line| format!("scheduled: {line}")));
        let mut opening: Vec<(Level, String)> = lines.into_iter().map(|line| (Level::Info, line)).collect();
        // The numerics' warning, as `sim` and `check` give it: the operator sees it first.
        opening.extend(
            descent_core::analysis::energy::coning_energy_warning(&scenario.config)
                .map(|warning| (Level::Warning, warning)),
        );
        let history = fresh_history(&opening);
        let mut flight = Flight::new(scenario, history, outputs.recorders)
            .journaled(journal_path, jiff::Timestamp::now().to_string())
            .holding_for_call();
        if let Some(replayer) = replayer {
            flight = flight.replaying(replayer);
        }
        if let Some(law) = law {
            flight = flight.with_law(law).map_err(Failure::setup)?;
        }
        let replay_expected = flight.is_replaying().then(|| flight.expected().cloned());
        let mut current = Self {
            flight,
            recording_label,
            recording_path: outputs.recording_path,
            notes: outputs.notes,
            replay_expected,
            opening,
            announced: Vec::new(),
        };
        // Start the flight (the entry sample, the commands due at t = 0).
        current.advance_to(0);
        Ok(current)
    }

    /// A log line for each procedure called since the last frame, at the time it was called.
    fn announce_procedures(&mut self) {
        let sim = self.flight.sim();
        let procedures = sim.config().procedures.clone();
        let called: Vec<Option<i64>> = sim.procedures().iter().map(|p| p.called_ns).collect();
        self.announced.resize(procedures.len(), false);
        for (index, called_ns) in called.into_iter().enumerate() {
            let Some(t_ns) = called_ns.filter(|_| !self.announced[index]) else { continue };
            self.announced[index] = true;
            let procedure = &procedures[index];
            let text = format!(
                "procedure: {} ({} steps; Enter or :step N checks one off)",
                procedure.title,
                procedure.steps.len()
            );
            self.flight.view_mut().note(descent_core::integrate::seconds(t_ns), Level::Info, text);
        }
    }

    /// Whole steps up to `target_ns`; a journal that stops fitting hands over the controls.
    fn advance_to(&mut self, target_ns: i64) {
        if let Err(e) = self.flight.advance_to(target_ns, &Interrupt::signals()) {
            let time_s = self.flight.sim().time_s();
            let note = format!("journal stopped: {e}; you have the controls");
            self.flight.view_mut().note(time_s, Level::Error, note);
        }
    }

    /// Once a replayed flight has ended: whether it matched the journal's recorded end.
    fn replay_verdict(&mut self) -> Option<(Level, String)> {
        if self.flight.sim().is_running() {
            return None;
        }
        let expected = self.replay_expected.take()?;
        let summary = self.flight.sim().summary();
        Some(match expected {
            None => (
                Level::Warning,
                "replay over: the journal recorded no end (its flight was killed), nothing to check".into(),
            ),
            Some(expected) => match expected.differences(&summary).as_slice() {
                [] => (Level::Info, "replay over: it matches the journal's recorded end bit for bit".into()),
                differences => (
                    Level::Error,
                    format!("replay over: it differs from the journal: {}", differences.join("; ")),
                ),
            },
        })
    }

    /// Ends the flight where it stands, works out its debrief (unless `known`: the one the
    /// outcome panel showed), writes the journal and closes the recorders.
    fn finish(&mut self, known: Option<Debrief>) -> (descent_core::sim::Summary, Option<Debrief>) {
        self.flight.interrupt();
        let debrief = known.or_else(|| self.debrief());
        if let Some(debrief) = &debrief {
            self.flight.set_debrief(debrief.record());
        }
        let finished = self.flight.finish();
        if let Some(e) = finished.output_error {
            self.notes.push(format!("writing output: {e}"));
        }
        self.notes.extend(self.flight.notes().iter().cloned());
        if let Some(path) = &self.recording_path {
            self.notes.push(format!("recording {} (open it with: rerun {})", path.display(), path.display()));
        }
        if let Some(path) = self.flight.journal_path() {
            self.notes.push(format!(
                "journal {} (replay it with: descent replay {})",
                path.display(),
                path.display()
            ));
        }
        (finished.summary, debrief)
    }

    /// The scored debrief of the ended flight: the flight beside the same flight (as it
    /// started, from its journal) flown by the law alone.
    fn debrief(&self) -> Option<Debrief> {
        let initial = self.flight.journal().map(journal_scenario)?.ok()?;
        Some(Debrief::of(&initial, self.flight.sim()))
    }
}

struct Console {
    current: ConsoleFlight,
    input: terminal::Input,
    /// The terminal hung up or failed: the flight ends without writing to it again.
    terminal_gone: bool,
    app: App,
    output: OutputOptions,
    pacer: Pacer,
    clock: Instant,
    theme: Theme,
    meter: PaceMeter,
    finished_notes: Vec<String>,
    options: ConsoleOptions,
    /// Worked out once, when a flight that has one ends (a drill, a campaign case).
    debrief: Option<Debrief>,
    /// The external law, reset for every flight (a restart) of the console.
    law: Option<LawHandle>,
    /// The terminal is below the console's size: the flight waits.
    held_small: bool,
    /// The flight was paused because a prompt opened: it resumes when the prompt closes.
    paused_for_prompt: bool,
    /// The log's entries at the last frame (a scrolled log keeps its place as it grows).
    log_entries_seen: usize,
}

impl Console {
    fn new(
        scenario: Scenario,
        output: OutputOptions,
        replayer: Option<Replayer>,
        options: ConsoleOptions,
        law: Option<LawHandle>,
    ) -> Result<Self, Failure> {
        let replaying = replayer.is_some();
        let current = ConsoleFlight::start(scenario, &output, replayer, None, options, law.clone())?;
        let clock = Instant::now();
        let completions = current.flight.sim().scenario().settable_keys();
        let app = App { replaying, completions, ..App::default() };
        Ok(Self {
            pacer: Pacer::new(0.0, current.flight.sim().t_ns()),
            current,
            input: terminal::Input::spawn(),
            terminal_gone: false,
            app,
            output,
            clock,
            theme: Theme::from_env(),
            meter: PaceMeter::default(),
            finished_notes: Vec::new(),
            options,
            debrief: None,
            law,
            held_small: false,
            paused_for_prompt: false,
            log_entries_seen: 0,
        })
    }

    fn now_s(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    fn run(&mut self, terminal: &mut DefaultTerminal) -> std::io::Result<()> {
        while !self.app.quitting {
            let frame_start = self.now_s();
            let small = terminal
                .size()
                .is_ok_and(|size| size.width < view::MIN_WIDTH || size.height < view::MIN_HEIGHT);
            self.hold_while_small(small);
            if !small {
                self.advance(frame_start);
            }
            self.app.tick();
            if let Some((level, text)) = self.current.replay_verdict() {
                self.log(level, text.clone());
                self.app.say(text);
                self.app.replaying = false;
            }
            if self.debrief.is_none() && !self.current.flight.sim().is_running() {
                self.debrief = self.current.debrief();
            }
            self.review_deploy_call();
            self.current.announce_procedures();
            // SIGTERM/SIGHUP, or a terminal that went away: close down cleanly.
            if terminal::hung_up() || self.input.disconnected() {
                self.terminal_gone = true;
                break;
            }
            if interrupt::requested() {
                break;
            }
            let mut area = ratatui::layout::Rect::default();
            let drawn = terminal.draw(|frame| {
                area = frame.area();
                view::draw(frame, &self.screen());
            });
            // PgDn stops where the outcome's last row shows (there is an outcome only once
            // the flight has ended: its summary is not worked out every frame in flight).
            if !self.current.flight.sim().is_running() {
                let overflow = view::outcome_overflow_rows(&self.screen(), area);
                self.app.clamp_outcome_scroll(overflow);
            }
            // PgUp stops at the log's oldest entry; a log scrolled back stays on the entries
            // it shows as new ones arrive.
            let entries = self.current.flight.view().log.len();
            if self.app.log_scroll > 0 {
                self.app.log_scroll += entries.saturating_sub(self.log_entries_seen);
            }
            self.log_entries_seen = entries;
            self.app.log_scroll = app::clamp_log_scroll(self.app.log_scroll, entries);
            if let Err(e) = drawn {
                self.terminal_gone = true;
                return Err(e);
            }
            self.handle_input(frame_start + FRAME_S)?;
        }
        Ok(())
    }

    /// Steps toward the pacer's target within the frame's budget, and tells the pace meter
    /// how it went.
    fn advance(&mut self, now_s: f64) {
        let Some(target) = self.pacer.target_ns(now_s) else { return };
        if !self.current.flight.sim().is_running() {
            return;
        }
        let start_ns = self.current.flight.sim().t_ns();
        let chunk_ns = descent_core::integrate::ticks(
            (self.current.flight.sim().stepper().current_step_s() * 1000.0).max(1e-3),
        );
        let compute_start = self.now_s();
        let alarms_before = self.loud_alarms();
        while self.current.flight.sim().is_running() && self.current.flight.sim().t_ns() < target {
            let goal = target.min(self.current.flight.sim().t_ns().saturating_add(chunk_ns));
            self.current.advance_to(goal);
            if self.current.flight.awaits_call() {
                // The flight asks for the deploy call: the question opens this frame.
                break;
            }
            if self.options.pause_on_alarm && self.loud_alarms() > alarms_before {
                self.app.paused = true;
                self.pacer.pause();
                self.meter.reset();
                self.log(Level::Warning, "paused at a new alarm (--pause-on-alarm): Space resumes");
                return;
            }
            if self.now_s() - compute_start > STEP_BUDGET_S {
                break;
            }
        }
        let compute_s = self.now_s() - compute_start;
        let sim_ns = self.current.flight.sim().t_ns();
        let advanced_s = (sim_ns - start_ns) as f64 * 1e-9;
        let speed = (compute_s > 0.0 && advanced_s > 0.0).then(|| advanced_s / compute_s);
        let dropped = self.pacer.settle(self.now_s(), sim_ns);
        self.meter.frame(self.now_s(), sim_ns, self.pacer.warp(), dropped, speed);
    }

    /// How many warnings and cautions the flight has raised.
    fn loud_alarms(&self) -> usize {
        let alarms = self.current.flight.sim().alarms().list();
        alarms.iter().filter(|a| a.class != descent_core::sim::AlarmClass::Advisory).count()
    }

    fn log(&mut self, level: Level, text: impl Into<String>) {
        let time_s = self.current.flight.sim().time_s();
        self.current.flight.view_mut().note(time_s, level, text);
    }

    fn handle_input(&mut self, deadline_s: f64) -> std::io::Result<()> {
        loop {
            let remaining = (deadline_s - self.now_s()).max(0.0);
            let Some(event) = self.input.next(Duration::from_secs_f64(remaining)) else { return Ok(()) };
            match event {
                Event::Key(key) => {
                    let ended = !self.current.flight.sim().is_running();
                    if let Some(action) = keys::action_for(key, &self.app, ended) {
                        self.act(action);
                    }
                    if self.app.quitting {
                        return Ok(());
                    }
                }
                // The next draw fits the new size.
                Event::Resize(_, _) => return Ok(()),
                _ => {}
            }
        }
    }

    fn act(&mut self, action: Action) {
        let opens_prompt = matches!(action, Action::OpenMark | Action::OpenSet);
        let effect = self.app.update(action, self.current.flight.sim());
        self.hold_for_prompt(opens_prompt);
        let Some(effect) = effect else { return };
        let (now, t) = (self.now_s(), self.current.flight.sim().t_ns());
        match effect {
            Effect::Sim(command) => {
                if let Err(e) = self.current.flight.apply(command) {
                    self.refuse(format!("refused: {e}"));
                }
            }
            Effect::Pause => {
                self.pacer.pause();
                self.meter.reset();
            }
            Effect::Resume => self.pacer.resume(now, t),
            Effect::StepOnce => {
                let period_ns = self.current.flight.sim().config().control.period_ns;
                self.current.advance_to(t.saturating_add(period_ns));
            }
            Effect::Faster | Effect::Slower => {
                if effect == Effect::Faster {
                    self.pacer.faster(now, t);
                } else {
                    self.pacer.slower(now, t);
                }
                self.meter.reset();
            }
            Effect::Rewind { seconds } => self.rewind(seconds),
            Effect::Restart => self.restart(),
            Effect::WriteScenario => self.write_scenario(),
            Effect::TakeOver => {
                self.current.flight.take_over();
                self.current.replay_expected = None;
                self.log(Level::Info, "operator took over from the journal");
            }
            Effect::Call(call) => match self.current.flight.apply(Command::GoNoGo(call)) {
                Ok(()) => {
                    self.app.deploy_call = None;
                    self.app.say(format!("deploy call: {}; flying on", call.name()));
                    self.resume();
                }
                Err(e) => self.refuse(format!("refused: {e}")),
            },
            Effect::Search(text) => self.search_log(text),
            Effect::Quit => self.current.flight.quit(),
            Effect::Interrupt => self.current.flight.interrupt(),
            Effect::Refused(why) => self.refuse(why),
        }
    }

    /// What the operator typed was refused: on the key line and kept in the log.
    fn refuse(&mut self, why: String) {
        self.log(Level::Error, why.clone());
        self.app.say(why);
    }

    fn write_scenario(&mut self) {
        let (level, text) = match write_scenario::write_scenario(self.current.flight.sim()) {
            Ok(path) => (
                Level::Info,
                format!(
                    "scenario written to {} (it loads: descent check {})",
                    path.display(),
                    path.display()
                ),
            ),
            Err(e) => (Level::Error, format!("cannot write the scenario: {e}")),
        };
        // In the log as well as on the key line: the status line does not stay.
        self.log(level, text.clone());
        self.app.say(text);
    }

    /// Back `seconds` of sim time: the flight is re-flown from the journal up to there and
    /// lands paused, with the operator at the controls.
    fn rewind(&mut self, seconds: f64) {
        let t_ns = self.current.flight.sim().t_ns();
        let to_ns = t_ns.saturating_sub(descent_core::integrate::ticks(seconds)).max(0);
        let earlier: Vec<Tick> = self
            .current
            .flight
            .view()
            .ticks
            .iter()
            .filter(|tick| {
                tick.kind == TickKind::Rewind && tick.time_s <= descent_core::integrate::seconds(to_ns)
            })
            .cloned()
            .collect();
        let started = Instant::now();
        match self.current.flight.rewind(to_ns, fresh_history(&self.current.opening)) {
            Ok(rewound) => {
                let took_ms = started.elapsed().as_secs_f64() * 1e3;
                let (from_s, to_s) = (
                    descent_core::integrate::seconds(rewound.from_ns),
                    descent_core::integrate::seconds(rewound.to_ns),
                );
                let view = self.current.flight.view_mut();
                for tick in earlier {
                    view.ticks.push(tick);
                }
                view.ticks.push(Tick { time_s: to_s, kind: TickKind::Rewind });
                let text = format!(
                    "rewind {}: back from {from_s:.2} s to {to_s:.2} s, {} later command(s) dropped (re-flown in {took_ms:.0} ms); paused, Space flies on",
                    rewound.number, rewound.discarded
                );
                self.log(Level::Warning, text);
                self.app.say(format!("back at t = {to_s:.2} s, paused: Space flies on from here"));
                self.app.paused = true;
                self.pacer.pause();
                self.meter.reset();
                // The fresh log announces the procedures called up to here again.
                self.current.announced.clear();
                // The flight goes on: its debrief is made again when it ends, and shown.
                self.debrief = None;
                self.app.outcome_hidden = false;
                self.app.outcome_scroll = 0;
            }
            Err(e) => self.refuse(format!("cannot rewind: {e}")),
        }
    }

    /// A new flight of the same scenario (as it started: a campaign case drawn again), with
    /// new outputs.
    fn restart(&mut self) {
        let initial = match self.initial_scenario() {
            Ok(s) => s,
            Err(e) => {
                self.refuse(format!("cannot restart: {}", e.error));
                return;
            }
        };
        self.current.finish(self.debrief.take());
        self.finished_notes.append(&mut self.current.notes);
        let mut output = self.output.clone();
        if let Some(path) = &output.recording.record {
            output.recording.record = Some(next_free(path));
        }
        match ConsoleFlight::start(initial, &output, None, Some("restarted"), self.options, self.law.clone())
        {
            Ok(current) => {
                self.current = current;
                self.debrief = None;
                let completions = std::mem::take(&mut self.app.completions);
                let set_history = std::mem::take(&mut self.app.set_history);
                self.app = App { paused: self.app.paused, completions, set_history, ..App::default() };
                self.meter.reset();
                self.pacer = Pacer::new(self.now_s(), 0);
                if self.app.paused {
                    self.pacer.pause();
                }
            }
            Err(e) => self.app.say(format!("cannot restart: {}", e.error)),
        }
    }

    /// The scenario the flight started with (before the operator's `set`s), from its journal.
    fn initial_scenario(&self) -> Result<Scenario, Failure> {
        match self.current.flight.journal() {
            Some(journal) => journal_scenario(journal),
            None => Err(Failure::setup(anyhow::anyhow!("the flight has no journal"))),
        }
    }

    /// Opens the deploy go/no-go question where the flight stopped to ask it (pausing the
    /// flight), and closes it when answered, gone (a rewind before it, the end) or timed
    /// out: then the flight flies on without a call.
    fn review_deploy_call(&mut self) {
        let flight = &self.current.flight;
        let timeout_s = flight.sim().config().rehearsal.go_no_go_timeout_s;
        match self.app.deploy_call {
            None if flight.awaits_call() && !self.app.replaying => {
                self.app.deploy_call = Some(self.now_s());
                self.app.paused = true;
                self.pacer.pause();
                self.meter.reset();
                let text = format!("DEPLOY: go / no-go? g go, n no-go (the flight waits {timeout_s:.0} s)");
                self.log(Level::Warning, text);
            }
            Some(_) if !flight.sim().is_running() || !flight.sim().go_no_go().is_pending() => {
                self.app.deploy_call = None;
            }
            Some(asked_s) if self.now_s() - asked_s >= timeout_s => {
                self.app.deploy_call = None;
                self.log(
                    Level::Warning,
                    format!("no go/no-go call within {timeout_s:.0} s: the flight flies on"),
                );
                self.resume();
            }
            _ => {}
        }
    }

    /// Behind "terminal too small" the flight does not fly: it waits, paused, until the
    /// terminal is big enough again (then it flies on unless the operator had paused it).
    fn hold_while_small(&mut self, small: bool) {
        if small == self.held_small {
            return;
        }
        self.held_small = small;
        if self.app.paused {
            return;
        }
        if small {
            self.pacer.pause();
            self.meter.reset();
            self.log(Level::Warning, "terminal too small: paused until it is 80x24 again");
        } else {
            self.resume();
        }
    }

    /// The flight stands still while the operator types at a prompt it opened flying, so
    /// that a mark or a command takes effect at the tick the prompt opened; it flies on when
    /// the prompt closes (before what was typed is applied, at that same tick).
    fn hold_for_prompt(&mut self, opened: bool) {
        let running = self.current.flight.sim().is_running();
        if opened && self.app.prompt.is_some() && !self.app.paused && running {
            self.app.paused = true;
            self.pacer.pause();
            self.meter.reset();
            self.paused_for_prompt = true;
        } else if self.paused_for_prompt && self.app.prompt.is_none() {
            self.paused_for_prompt = false;
            self.resume();
        }
    }

    /// Scrolls the log to the newest entry older than those shown that holds `text` (empty:
    /// the last search again), from the newest again when none is.
    fn search_log(&mut self, text: String) {
        let text = if text.is_empty() { self.app.log_search.clone().unwrap_or_default() } else { text };
        if text.is_empty() {
            return;
        }
        let log = &self.current.flight.view().log;
        let texts: Vec<&str> = log.iter().map(|line| line.text.as_str()).collect();
        let scroll = app::clamp_log_scroll(self.app.log_scroll, texts.len());
        match app::find_in_log(&texts, scroll, &text) {
            Some(found) => {
                let at_s = log.iter().rev().nth(found).map_or(0.0, |line| line.time_s);
                self.app.log_scroll = found;
                self.app
                    .say(format!("`{text}` at t = {at_s:.2} s (/ and Enter: the next older; End follows)"));
            }
            None => self.app.say(format!("`{text}` is not in the log")),
        }
        self.app.log_search = Some(text);
    }

    /// Flies on from where the flight stands.
    fn resume(&mut self) {
        self.app.paused = false;
        let (now, t) = (self.now_s(), self.current.flight.sim().t_ns());
        self.pacer.resume(now, t);
    }

    fn screen(&self) -> Screen<'_> {
        let warp = self.pacer.warp_label();
        Screen {
            app: &self.app,
            sim: self.current.flight.sim(),
            flight: self.current.flight.view(),
            recording: &self.current.recording_label,
            pace: Pace { warp, reading: self.meter.reading(self.pacer.warp(), self.pacer.paused()) },
            theme: self.theme,
            debrief: self.debrief.as_ref(),
            drill: self.options.briefing == Briefing::Drill,
            law: self.current.flight.law().map(law_label),
            deploy_call_left_s: self.app.deploy_call.map(|asked_s| {
                let timeout_s = self.current.flight.sim().config().rehearsal.go_no_go_timeout_s;
                (timeout_s - (self.now_s() - asked_s)).max(0.0)
            }),
        }
    }

    fn finish(&mut self) -> (descent_core::sim::Summary, Option<Debrief>) {
        let finished = self.current.finish(self.debrief.take());
        self.finished_notes.append(&mut self.current.notes);
        finished
    }

    fn notes(&self) -> &[String] {
        &self.finished_notes
    }
}

/// `PATH` with `-2`, `-3`… before the extension, the first that does not exist.
fn next_free(path: &Path) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let extension = path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
    (2..)
        .map(|n| path.with_file_name(format!("{stem}-{n}.{extension}")))
        .find(|candidate| !candidate.exists())
        .unwrap_or_else(|| path.to_path_buf())
}
