//! The interactive console: terminal setup and restore, and the frame loop that follows
//! the wall clock at a warp factor, turns keys into simulation commands, and draws. The
//! simulation never runs inside the draw call, and frame times never shape its steps: it
//! advances whole steps toward each frame's target, and commands take effect at the step
//! boundary where they are applied (which the journal records).

pub mod app;
pub mod flight;
pub mod input;
pub mod pacer;
mod terminal;
pub mod view;

#[cfg(test)]
mod tests;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use ratatui::DefaultTerminal;
use ratatui::crossterm::event::Event;

use crate::cli::{OutputArgs, RunArgs};
use crate::record::Recorder;
use crate::run::output::{self, RecordByDefault};
use crate::run::{Failure, Outcome, interrupt, report};
use crate::scenario::Scenario;
use crate::sim::journal::{Journal, Replayer};
use crate::sim::{Level, Sim, Status};
use app::{Action, App, Effect};
use flight::Flight;
use pacer::Pacer;
use view::{Pace, Screen, Theme};

/// A frame every 33 ms (30 fps).
const FRAME_S: f64 = 1.0 / 30.0;
/// Wall time a frame may spend stepping the simulation.
const STEP_BUDGET_S: f64 = 0.020;

/// `descent` / `descent run [SCENARIO]`: the console, or headless when stdout is not a
/// terminal.
pub fn run(args: &RunArgs) -> Result<Outcome, Failure> {
    let (scenario, replayer) = match &args.replay {
        Some(journal) => {
            let (scenario, replayer) = crate::run::load_journal(journal)?;
            (scenario, Some(replayer))
        }
        None => {
            let name = args.scenario.as_deref().unwrap_or(crate::scenario::builtin::DEFAULT);
            (crate::run::load_scenario(name, &args.set)?, None)
        }
    };
    if !std::io::stdout().is_terminal() {
        crate::run::say("stdout is not a terminal, so the console cannot open; running headless instead");
        return match &args.replay {
            Some(journal) => crate::run::headless::replay(journal, &args.output),
            None => crate::run::headless::run(scenario, &args.output),
        };
    }
    interrupt::install();
    let mut console = Console::new(scenario, args.output.clone(), replayer)?;
    let mut terminal =
        ratatui::try_init().map_err(|e| Failure::setup(anyhow::anyhow!("cannot open the console: {e}")))?;
    let result = console.run(&mut terminal);
    if console.terminal_gone {
        // Nothing to restore, and writing to it fails: do not let the terminal's drop try.
        std::mem::forget(terminal);
    } else {
        let _ = ratatui::try_restore();
    }
    let summary = console.finish();
    // A terminal that failed mid-flight (it went away) ends the flight like a quit: the
    // recording and journal are kept; there may be nobody left to tell.
    if let Err(e) = result {
        crate::run::say(&format!("the terminal failed ({e}); the flight was stopped and kept"));
    }
    let _ = crate::run::print(&report::summary_text(&summary));
    for note in console.notes() {
        crate::run::say(note);
    }
    Outcome::of_run(console.session.sim.status(), &summary)
}

/// One flight: the simulation, what the console keeps of it, its outputs and its journal.
struct Session {
    sim: Sim,
    flight: Flight,
    recorders: Vec<Box<dyn Recorder>>,
    recording_label: String,
    journal: Journal,
    journal_path: PathBuf,
    replayer: Option<Replayer>,
    notes: Vec<String>,
}

/// Feeds the console's copy and every recorder (the tuple observer calls both in turn).
type Feed<'a> = (&'a mut Flight, &'a mut Vec<Box<dyn Recorder>>);

impl Session {
    fn start(scenario: Scenario, output: &OutputArgs, replayer: Option<Replayer>) -> Result<Self, Failure> {
        let outputs = output::open(&scenario, output, RecordByDefault::Yes)?;
        let journal_path = match &outputs.recording_path {
            Some(path) => path.with_extension("journal.toml"),
            None => output::default_recording_path(&scenario.name, Path::new(output::RECORDINGS_FOLDER))
                .with_extension("journal.toml"),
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
        let journal = Journal::new(&scenario, jiff::Timestamp::now().to_string());
        let mut session = Self {
            sim: Sim::new(scenario),
            flight: Flight::default(),
            recorders: outputs.recorders,
            recording_label,
            journal,
            journal_path,
            replayer,
            notes: outputs.notes,
        };
        session.write_journal();
        // Start the flight (the entry sample, the commands due at t = 0).
        session.advance_to(0);
        Ok(session)
    }

    fn feed(&mut self) -> (&mut Sim, Feed<'_>) {
        (&mut self.sim, (&mut self.flight, &mut self.recorders))
    }

    /// Whole steps up to `target_ns`, stopping at journal commands to apply them.
    fn advance_to(&mut self, target_ns: i64) {
        loop {
            let goal =
                self.replayer.as_ref().and_then(Replayer::next_tick).map_or(target_ns, |t| t.min(target_ns));
            let (sim, mut feed) = self.feed();
            sim.advance_to(goal, &mut feed);
            self.apply_journal();
            if goal >= target_ns || !self.sim.is_running() {
                break;
            }
        }
    }

    fn apply_journal(&mut self) {
        let Some(replayer) = self.replayer.as_mut() else { return };
        let mut feed: Feed<'_> = (&mut self.flight, &mut self.recorders);
        let applied = self.sim.journal().len();
        if let Err(e) = replayer.apply_due(&mut self.sim, &mut feed) {
            let time_s = self.sim.time_s();
            self.flight.note(time_s, Level::Error, format!("journal stopped: {e}; you have the controls"));
            self.replayer = None;
        }
        if self.sim.journal().len() != applied {
            self.write_journal();
        }
    }

    fn apply(&mut self, command: crate::sim::Command) -> Result<(), String> {
        let (sim, mut feed) = self.feed();
        let result = sim.apply(command, &mut feed).map_err(|e| e.to_string());
        if result.is_ok() {
            self.write_journal();
        }
        result
    }

    /// Rewrites the journal file (a few kB), so a crash loses nothing already done.
    fn write_journal(&mut self) {
        self.journal.record(self.sim.journal());
        self.journal.interrupted_at_ns = match self.sim.status() {
            Status::Ended(crate::sim::EndReason::Interrupted) => Some(self.sim.t_ns()),
            _ => None,
        };
        let written = self
            .journal
            .to_toml()
            .map_err(|e| e.to_string())
            .and_then(|text| std::fs::write(&self.journal_path, text).map_err(|e| e.to_string()));
        if let Err(e) = written {
            let note = format!("cannot write the journal {}: {e}", self.journal_path.display());
            self.flight.note(self.sim.time_s(), Level::Error, note.clone());
            if !self.notes.contains(&note) {
                self.notes.push(note);
            }
        }
    }

    /// Ends the flight where it stands, writes the journal into the recording and to its
    /// file, and closes the recorders.
    fn finish(&mut self) -> crate::sim::Summary {
        let (sim, mut feed) = self.feed();
        sim.interrupt(&mut feed);
        let summary = self.sim.summary();
        self.journal.expected = Some(crate::sim::journal::Expected::of(&summary));
        self.write_journal();
        let journal_text = self.journal.to_toml().unwrap_or_default();
        for recorder in &mut self.recorders {
            recorder.attach_document("journal", &journal_text);
            if let Err(e) = recorder.finish(&summary) {
                self.notes.push(format!("writing output: {e}"));
            }
        }
        self.recorders.clear();
        if self.recording_label != "off" && self.recording_label != "live viewer" {
            self.notes.push(format!(
                "recording {} (open it with: rerun {})",
                self.recording_label, self.recording_label
            ));
        }
        self.notes.push(format!(
            "journal {} (replay it with: descent replay {})",
            self.journal_path.display(),
            self.journal_path.display()
        ));
        summary
    }
}

struct Console {
    session: Session,
    input: terminal::Input,
    /// The terminal hung up or failed: the flight ends without writing to it again.
    terminal_gone: bool,
    app: App,
    output: OutputArgs,
    pacer: Pacer,
    clock: Instant,
    theme: Theme,
    margin: Option<f64>,
    behind: bool,
    finished_notes: Vec<String>,
}

impl Console {
    fn new(scenario: Scenario, output: OutputArgs, replayer: Option<Replayer>) -> Result<Self, Failure> {
        let replaying = replayer.is_some();
        let session = Session::start(scenario, &output, replayer)?;
        let clock = Instant::now();
        let app = App { replaying, ..App::default() };
        Ok(Self {
            pacer: Pacer::new(0.0, session.sim.t_ns()),
            session,
            input: terminal::Input::spawn(),
            terminal_gone: false,
            app,
            output,
            clock,
            theme: Theme::from_env(),
            margin: None,
            behind: false,
            finished_notes: Vec::new(),
        })
    }

    fn now_s(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    fn run(&mut self, terminal: &mut DefaultTerminal) -> std::io::Result<()> {
        while !self.app.quitting {
            let frame_start = self.now_s();
            self.advance(frame_start);
            // SIGTERM/SIGHUP, or a terminal that went away: close down cleanly.
            if terminal::hung_up() || self.input.disconnected() {
                self.terminal_gone = true;
                break;
            }
            if interrupt::requested() {
                break;
            }
            if let Err(e) = terminal.draw(|frame| view::draw(frame, &self.screen())) {
                self.terminal_gone = true;
                return Err(e);
            }
            self.handle_input(frame_start + FRAME_S)?;
        }
        Ok(())
    }

    /// Steps toward the pacer's target within the frame's budget, and measures how much
    /// faster than the asked warp the machine could go.
    fn advance(&mut self, now_s: f64) {
        let Some(target) = self.pacer.target_ns(now_s) else { return };
        if !self.session.sim.is_running() {
            return;
        }
        let start_ns = self.session.sim.t_ns();
        let chunk_ns =
            crate::integrate::ticks((self.session.sim.stepper().current_step_s() * 1000.0).max(1e-3));
        let compute_start = self.now_s();
        while self.session.sim.is_running() && self.session.sim.t_ns() < target {
            let goal = target.min(self.session.sim.t_ns().saturating_add(chunk_ns));
            self.session.advance_to(goal);
            if self.now_s() - compute_start > STEP_BUDGET_S {
                break;
            }
        }
        let compute_s = self.now_s() - compute_start;
        let advanced_s = (self.session.sim.t_ns() - start_ns) as f64 * 1e-9;
        if compute_s > 0.0 && advanced_s > 0.0 {
            let rate = advanced_s / compute_s;
            let margin = self.pacer.warp().map_or(rate, |warp| rate / warp);
            self.margin = Some(self.margin.map_or(margin, |m| 0.8 * m + 0.2 * margin));
        }
        self.behind = self.pacer.settle(self.now_s(), self.session.sim.t_ns());
    }

    fn handle_input(&mut self, deadline_s: f64) -> std::io::Result<()> {
        loop {
            let remaining = (deadline_s - self.now_s()).max(0.0);
            let Some(event) = self.input.next(Duration::from_secs_f64(remaining)) else { return Ok(()) };
            match event {
                Event::Key(key) => {
                    if let Some(action) = input::action_for(key, &self.app) {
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
        self.app.status = None;
        let Some(effect) = self.app.update(action, &self.session.sim) else { return };
        let (now, t) = (self.now_s(), self.session.sim.t_ns());
        match effect {
            Effect::Sim(command) => {
                if let Err(e) = self.session.apply(command) {
                    self.app.status = Some(e);
                }
            }
            Effect::Pause => self.pacer.pause(),
            Effect::Resume => self.pacer.resume(now, t),
            Effect::StepOnce => {
                let period_ns = self.session.sim.scenario().control.period_ns;
                self.session.advance_to(t.saturating_add(period_ns));
            }
            Effect::Faster => self.pacer.faster(now, t),
            Effect::Slower => self.pacer.slower(now, t),
            Effect::Restart => self.restart(),
            Effect::WriteScenario => {
                self.app.status = Some(match write_scenario(&self.session.sim) {
                    Ok(path) => format!(
                        "scenario written to {} (it loads: descent check {})",
                        path.display(),
                        path.display()
                    ),
                    Err(e) => format!("cannot write the scenario: {e}"),
                })
            }
            Effect::TakeOver => {
                self.session.replayer = None;
                let time_s = self.session.sim.time_s();
                self.session.flight.note(time_s, Level::Info, "operator took over from the journal");
            }
            Effect::Quit => {}
        }
    }

    /// A new flight of the same scenario (as it started), with new outputs.
    fn restart(&mut self) {
        let scenario = self.session.sim.scenario().clone();
        let initial =
            match crate::scenario::from_source((*scenario.source).clone(), &self.initial_overrides()) {
                Ok(s) => s,
                Err(e) => {
                    self.app.status = Some(format!("cannot restart: {e}"));
                    return;
                }
            };
        self.session.finish();
        self.finished_notes.append(&mut self.session.notes);
        let mut output = self.output.clone();
        if let Some(path) = &output.recording.record {
            output.recording.record = Some(next_free(path));
        }
        match Session::start(initial, &output, None) {
            Ok(session) => {
                self.session = session;
                self.app = App { paused: self.app.paused, ..App::default() };
                self.pacer = Pacer::new(self.now_s(), 0);
                if self.app.paused {
                    self.pacer.pause();
                }
                self.session.flight.note(0.0, Level::Info, "restarted");
            }
            Err(e) => self.app.status = Some(format!("cannot restart: {}", e.error)),
        }
    }

    fn initial_overrides(&self) -> Vec<crate::scenario::Override> {
        self.session.journal.parsed_overrides().unwrap_or_default()
    }

    fn screen(&self) -> Screen<'_> {
        let warp = self.pacer.warp_label();
        Screen {
            app: &self.app,
            sim: &self.session.sim,
            flight: &self.session.flight,
            recording: &self.session.recording_label,
            pace: Pace { warp, behind: self.behind, margin: self.margin },
            theme: self.theme,
        }
    }

    fn finish(&mut self) -> crate::sim::Summary {
        let summary = self.session.finish();
        self.finished_notes.append(&mut self.session.notes);
        summary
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

/// Writes the current parameters (every value set during the flight, the jets' faults as
/// events at t = 0) as a scenario file that loads on its own, and checks that it does.
fn write_scenario(sim: &Sim) -> Result<PathBuf, String> {
    let scenario = sim.scenario();
    let folder = Path::new(output::RECORDINGS_FOLDER);
    std::fs::create_dir_all(folder).map_err(|e| e.to_string())?;
    let path =
        output::default_recording_path(&format!("{}-edited", scenario.name), folder).with_extension("toml");
    let mut doc = scenario.doc.clone();
    pin_table(&mut doc, scenario, folder)?;
    // The law as it stands: off is a scenario value; manual control exists only here.
    let law = match sim.control_mode() {
        crate::control::ControlMode::Off => Some("off"),
        crate::control::ControlMode::Bellman => Some("bellman"),
        crate::control::ControlMode::Manual => None,
    };
    if let (Some(law), Some(toml::Value::Table(control))) = (law, doc.get_mut("control")) {
        control.insert("law".into(), law.into());
    }
    let faults: Vec<toml::Value> = crate::control::JetId::ALL
        .iter()
        .filter_map(|&jet| {
            let action = match sim.jets().get(jet).fault {
                crate::control::JetFault::Nominal => return None,
                crate::control::JetFault::FailedOff => "fail_off",
                crate::control::JetFault::StuckOn => "stuck_on",
            };
            let mut event = toml::Table::new();
            event.insert("time_s".into(), toml::Value::Float(0.0));
            event.insert("action".into(), action.into());
            event.insert("jet".into(), jet.name().into());
            Some(toml::Value::Table(event))
        })
        .collect();
    if !faults.is_empty() {
        let events = doc.entry("events").or_insert_with(|| toml::Value::Array(Vec::new()));
        if let toml::Value::Array(list) = events {
            list.extend(faults);
        }
    }
    let body = toml::to_string(&doc).map_err(|e| e.to_string())?;
    let header = format!(
        "# Written by the descent console at t = {:.3} s of a `{}` flight: the scenario with every\n# value changed during the flight, the control law in command (manual control is kept as\n# the scenario's law), and the jets' faults at that time as events at t = 0.\n",
        sim.time_s(),
        scenario.name
    );
    std::fs::write(&path, header + &body).map_err(|e| e.to_string())?;
    let path_text = path.display().to_string();
    crate::scenario::load(&path_text, &[]).map_err(|e| format!("the written file does not load: {e}"))?;
    Ok(path)
}

/// Points the written scenario's atmosphere table at a file that exists beside it: the
/// embedded table of a built-in scenario is written out, a file's table is referred to by
/// its absolute path.
fn pin_table(doc: &mut toml::Table, scenario: &Scenario, folder: &Path) -> Result<(), String> {
    let Some(toml::Value::Table(atmosphere)) = doc.get_mut("atmosphere") else { return Ok(()) };
    let Some(relative) = atmosphere.get("table").and_then(|v| v.as_str()).map(str::to_string) else {
        return Ok(());
    };
    let pinned = match &scenario.source.origin {
        crate::scenario::Origin::Builtin(_) => {
            let text = crate::scenario::builtin::table(&relative).ok_or("the embedded table is missing")?;
            let target = folder.join(&relative);
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
            }
            if !target.exists() {
                std::fs::write(&target, text).map_err(|e| e.to_string())?;
            }
            relative
        }
        crate::scenario::Origin::File(path) => {
            let original = path.parent().unwrap_or(Path::new(".")).join(&relative);
            let absolute =
                std::fs::canonicalize(&original).map_err(|e| format!("{}: {e}", original.display()))?;
            absolute.display().to_string()
        }
    };
    atmosphere.insert("table".into(), pinned.into());
    Ok(())
}
