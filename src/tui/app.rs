//! The console's UI state and its update: an [`Action`] (from a key) changes the UI state
//! and may ask the loop for an [`Effect`] (a simulation command, a pause, a rewind…).
//! Pure: it reads the simulation but never steps it or does I/O.

use super::prompt::{Edit, Prompt, PromptKind};
use crate::session::Sim;
use descent_core::control::{ControlMode, JetId, Parameter};
use descent_core::integrate::{Method, StepControl, ticks};
use descent_core::sim::{Call, Command};
use descent_scenario::{KeyPath, Override, set_value};

/// How far `b` goes back without a count (s of sim time).
pub const REWIND_STEP_S: f64 = 10.0;
/// Frames a status message stays on the key line (5 s at 30 fps).
pub const STATUS_FRAMES: u32 = 150;
/// What the console says to a flight command while a journal is being replayed.
pub const TAKE_OVER_FIRST: &str = "replaying the journal: press t to take over";

/// What the operator asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    TogglePause,
    /// One control period while paused.
    Step,
    Faster,
    Slower,
    /// Fixed ↔ variable Euler.
    ToggleMethod,
    /// Halve the fixed step, or tighten the tolerance tenfold.
    Finer,
    /// Double the fixed step, or loosen the tolerance tenfold.
    Coarser,
    /// Every registered law → off → manual → the first law.
    CycleControl,
    /// A digit: a manual pulse (1–4 in manual mode) or a count for the next key (`3b`).
    Digit(u32),
    /// Select the next jet for fault commands.
    NextJet,
    FailJet,
    StickJet,
    RestoreJet,
    /// Select the next weight of the law.
    NextWeight,
    WeightUp,
    WeightDown,
    /// Longer / shorter manual pulses.
    LongerPulse,
    ShorterPulse,
    /// Go back in the flight (10 s, times the count).
    Rewind,
    /// Acknowledge every alarm (the master alarms go dark).
    Acknowledge,
    /// Answer the deploy go/no-go call.
    Call(Call),
    /// Check off the next step of the procedure on screen.
    CheckNextStep,
    /// The event log: a page older / newer, the oldest entry, back to following the newest.
    LogOlder,
    LogNewer,
    LogOldest,
    LogNewest,
    /// Open the prompt for text to find in the event log.
    OpenSearch,
    /// Show the timeline (any key closes it).
    ToggleTimeline,
    /// The outcome panel: hide / show it; scroll it up / down a page.
    ToggleOutcome,
    OutcomeUp,
    OutcomeDown,
    /// Open the prompt for a mark's note, or for `key=value`.
    OpenMark,
    OpenSet,
    /// An edit of the prompt's line.
    PromptEdit(Edit),
    PromptComplete,
    PromptSubmit,
    PromptCancel,
    ZoomIn,
    ZoomOut,
    ToggleHelp,
    /// Esc: closes the help or the quit question.
    Dismiss,
    Restart,
    WriteScenario,
    /// Stop replaying a journal; the operator flies from here.
    TakeOver,
    /// `q`: asks first while the flight is going.
    Quit,
    /// Ctrl-C: stops at once, as a signal does.
    Interrupt,
    /// A key that acts elsewhere but not here: the key line says why.
    Refuse(&'static str),
}

/// What the loop must do for an action.
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    Sim(Command),
    Pause,
    Resume,
    StepOnce,
    Faster,
    Slower,
    /// Back `seconds` of sim time; the operator flies on from there.
    Rewind {
        seconds: f64,
    },
    Restart,
    WriteScenario,
    TakeOver,
    /// The answer to the deploy go/no-go call: applied, and the flight flies on.
    Call(Call),
    /// Find this text in the event log, older than the entry shown last (empty: the last
    /// search again).
    Search(String),
    /// The operator's quit (the flight ends as `quit`).
    Quit,
    /// Ctrl-C (the flight ends as `interrupted`).
    Interrupt,
    /// Something the operator typed was refused: into the log as well as the key line.
    Refused(String),
}

/// The chart window: the last so many seconds, or the whole flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Window {
    Last(u32),
    Whole,
}

const WINDOWS: [Window; 6] = [
    Window::Last(30),
    Window::Last(60),
    Window::Last(120),
    Window::Last(300),
    Window::Last(600),
    Window::Whole,
];

/// The parameters `w` cycles through and `{`/`}` halve and double: those of the law in
/// command (or of the law `c` would put back in command while control is off or manual).
pub fn tuned_parameters(sim: &Sim) -> &'static [Parameter] {
    sim.physics().law.kind().parameters()
}

/// UI state only; the flight lives in the simulation and the `History` observer.
#[derive(Clone, Debug, PartialEq)]
pub struct App {
    pub help: bool,
    /// The timeline overlay is shown (any key closes it, as the help).
    pub timeline: bool,
    pub prompt: Option<Prompt>,
    /// Lines submitted at the `:` prompt, oldest first (↑/↓ browse them).
    pub set_history: Vec<String>,
    /// Key paths Tab completes at the `:` prompt.
    pub completions: Vec<String>,
    pub window: Window,
    pub selected_jet: JetId,
    pub selected_weight: usize,
    /// Manual pulse length (ms).
    pub pulse_ms: u32,
    /// A one-line message for the operator (errors, confirmations); it clears itself.
    pub status: Option<String>,
    /// Frames the status message has been shown.
    pub status_age_frames: u32,
    /// A count typed before a key (`3b`: back 30 s).
    pub count: Option<u32>,
    /// `q` was pressed mid-flight: `q` or `y` quits, any other key cancels.
    pub confirm_quit: bool,
    pub paused: bool,
    pub replaying: bool,
    pub quitting: bool,
    /// The deploy go/no-go question is open: the console's clock (s) when it was asked.
    pub deploy_call: Option<f64>,
    /// The outcome panel is hidden (Esc), to see the charts.
    pub outcome_hidden: bool,
    /// The outcome panel's first row shown (the view keeps it within the panel's lines).
    pub outcome_scroll: u16,
    /// How many of the newest log entries are scrolled past (0: the log follows the flight).
    pub log_scroll: usize,
    /// The text the log was last searched for (its entries are highlighted).
    pub log_search: Option<String>,
}

impl Default for App {
    fn default() -> Self {
        Self {
            help: false,
            timeline: false,
            prompt: None,
            set_history: Vec::new(),
            completions: Vec::new(),
            window: Window::Last(60),
            selected_jet: JetId::RollPlus,
            selected_weight: 0,
            pulse_ms: 50,
            status: None,
            status_age_frames: 0,
            count: None,
            confirm_quit: false,
            paused: false,
            replaying: false,
            quitting: false,
            deploy_call: None,
            outcome_hidden: false,
            outcome_scroll: 0,
            log_scroll: 0,
            log_search: None,
        }
    }
}

/// What Enter and `:step` say when no procedure is on screen.
pub const NO_PROCEDURE: &str = "no procedure is open: an alarm or a malfunction calls one";

/// The procedure on screen: the latest called with a step left to check.
pub fn current_procedure(sim: &Sim) -> Option<usize> {
    sim.procedures()
        .iter()
        .enumerate()
        .filter(|(_, p)| p.is_open())
        .max_by_key(|(index, p)| (p.called_ns, *index))
        .map(|(index, _)| index)
}

/// How far PgUp / PgDn move the event log (entries).
pub const LOG_PAGE_ENTRIES: usize = 5;

/// Keeps the log's scroll within its `entries` (the oldest shown at the bottom at most).
pub fn clamp_log_scroll(scroll: usize, entries: usize) -> usize {
    scroll.min(entries.saturating_sub(1))
}

/// The newest entry older than the `scroll` shown ones whose text holds `text` (any case),
/// searching from the newest again when none is: the scroll that shows it at the bottom.
pub fn find_in_log(texts: &[&str], scroll: usize, text: &str) -> Option<usize> {
    let wanted = text.to_lowercase();
    let newest_first = || texts.iter().rev().map(|t| t.to_lowercase().contains(&wanted));
    let older = newest_first().enumerate().skip(scroll + 1).find(|(_, hit)| *hit);
    older.or_else(|| newest_first().enumerate().take(scroll + 1).find(|(_, hit)| *hit)).map(|(i, _)| i)
}

/// How far PgUp / PgDn move the outcome panel.
pub const OUTCOME_PAGE_ROWS: u16 = 8;

fn set(key: &str, value: toml::Value) -> Option<Effect> {
    KeyPath::parse(key).ok().map(|key| Effect::Sim(Command::Set { key, value: set_value(&value) }))
}

impl App {
    /// Keeps the outcome panel's scroll within the `overflow_rows` its lines do not fit by
    /// (so that PgUp after many PgDn moves at once).
    pub fn clamp_outcome_scroll(&mut self, overflow_rows: u16) {
        self.outcome_scroll = self.outcome_scroll.min(overflow_rows);
    }

    /// Shows `text` on the key line for a while.
    pub fn say(&mut self, text: impl Into<String>) {
        self.status = Some(text.into());
        self.status_age_frames = 0;
    }

    /// One frame has passed: an old status message clears.
    pub fn tick(&mut self) {
        if self.status.is_some() {
            self.status_age_frames += 1;
            if self.status_age_frames >= STATUS_FRAMES {
                self.status = None;
            }
        }
    }

    /// Applies `action`; `sim` is read for the values a command changes.
    pub fn update(&mut self, action: Action, sim: &Sim) -> Option<Effect> {
        if action == Action::Interrupt {
            self.prompt = None;
            self.quitting = true;
            return Some(Effect::Interrupt);
        }
        if self.prompt.is_some() {
            return self.update_prompt(action, sim);
        }
        if self.help || self.timeline {
            // Any key closes the help (or the timeline) and does nothing else: `q` here must
            // not quit.
            self.help = false;
            self.timeline = false;
            return None;
        }
        if self.confirm_quit {
            self.confirm_quit = false;
            if action == Action::Quit {
                return self.quit();
            }
            self.say("quit cancelled");
            return None;
        }
        let count = match action {
            Action::Digit(_) | Action::Rewind => self.count,
            _ => self.count.take(),
        };
        self.update_flying(action, sim, count)
    }

    fn quit(&mut self) -> Option<Effect> {
        self.quitting = true;
        Some(Effect::Quit)
    }

    fn update_flying(&mut self, action: Action, sim: &Sim, count: Option<u32>) -> Option<Effect> {
        let scenario = sim.scenario();
        match action {
            Action::TogglePause => {
                self.paused = !self.paused;
                Some(if self.paused { Effect::Pause } else { Effect::Resume })
            }
            Action::Step if self.paused => Some(Effect::StepOnce),
            Action::Step => {
                self.say("single step works while paused (Space)");
                None
            }
            Action::Faster => Some(Effect::Faster),
            Action::Slower => Some(Effect::Slower),
            Action::ToggleMethod => {
                // `f` flips between Euler on the grid and Euler with error control; any
                // other method goes back to the grid.
                let next = match scenario.config.integrator.method {
                    Method::Fixed => Method::Variable,
                    _ => Method::Fixed,
                };
                set("integrator.method", next.name().into())
            }
            Action::Finer | Action::Coarser => self.finer_or_coarser(action == Action::Finer, sim),
            Action::CycleControl => Some(Effect::Sim(Command::SetControl(sim.control_mode().next()))),
            Action::Digit(digit) => self.digit(digit, sim, count),
            Action::NextJet => {
                let next = (self.selected_jet.index() + 1) % JetId::ALL.len();
                self.selected_jet = JetId::ALL[next];
                None
            }
            Action::FailJet => self.fault(descent_core::control::JetFault::FailedOff),
            Action::StickJet => self.fault(descent_core::control::JetFault::StuckOn),
            Action::RestoreJet => self.fault(descent_core::control::JetFault::Nominal),
            Action::NextWeight => {
                self.selected_weight = (self.selected_weight + 1) % tuned_parameters(sim).len().max(1);
                None
            }
            Action::WeightUp | Action::WeightDown => {
                let parameter = self.selected_parameter(sim)?;
                let value = scenario.config.control.law_values.get(parameter.key);
                let factor = if action == Action::WeightUp { 2.0 } else { 0.5 };
                set(parameter.key, toml::Value::Float(value * factor))
            }
            Action::LongerPulse => {
                self.pulse_ms = (self.pulse_ms * 2).min(2000);
                None
            }
            Action::ShorterPulse => {
                self.pulse_ms = (self.pulse_ms / 2).max(10);
                None
            }
            Action::Rewind => {
                self.count = None;
                Some(Effect::Rewind { seconds: REWIND_STEP_S * f64::from(count.unwrap_or(1)) })
            }
            Action::Acknowledge => Some(Effect::Sim(Command::Acknowledge)),
            Action::Call(call) => Some(Effect::Call(call)),
            Action::CheckNextStep => {
                let next = current_procedure(sim).and_then(|index| {
                    let step = sim.procedures()[index].next_step()?;
                    Some(Command::CheckStep { procedure: sim.config().procedures[index].id.clone(), step })
                });
                match next {
                    Some(command) => Some(Effect::Sim(command)),
                    None => {
                        self.say(NO_PROCEDURE);
                        None
                    }
                }
            }
            Action::LogOlder => {
                self.log_scroll = self.log_scroll.saturating_add(LOG_PAGE_ENTRIES);
                None
            }
            Action::LogNewer => {
                self.log_scroll = self.log_scroll.saturating_sub(LOG_PAGE_ENTRIES);
                None
            }
            Action::LogOldest => {
                self.log_scroll = usize::MAX;
                None
            }
            Action::LogNewest => {
                self.log_scroll = 0;
                self.log_search = None;
                None
            }
            Action::OpenMark | Action::OpenSet | Action::OpenSearch => {
                let kind = match action {
                    Action::OpenMark => PromptKind::Mark,
                    Action::OpenSet => PromptKind::Set,
                    _ => PromptKind::Search,
                };
                self.prompt = Some(Prompt::new(kind));
                // The prompt's line shows completions in the status: start it clean.
                self.status = None;
                None
            }
            Action::ZoomIn | Action::ZoomOut => {
                self.zoom(action == Action::ZoomIn);
                None
            }
            Action::ToggleHelp => {
                self.help = true;
                None
            }
            Action::ToggleTimeline => {
                self.timeline = true;
                None
            }
            Action::Dismiss => None,
            Action::ToggleOutcome => {
                self.outcome_hidden = !self.outcome_hidden;
                None
            }
            Action::OutcomeUp => {
                self.outcome_scroll = self.outcome_scroll.saturating_sub(OUTCOME_PAGE_ROWS);
                None
            }
            Action::OutcomeDown => {
                self.outcome_scroll = self.outcome_scroll.saturating_add(OUTCOME_PAGE_ROWS);
                None
            }
            Action::Restart => Some(Effect::Restart),
            Action::WriteScenario => Some(Effect::WriteScenario),
            Action::TakeOver if self.replaying => {
                self.replaying = false;
                Some(Effect::TakeOver)
            }
            Action::TakeOver => {
                self.say("t takes over from a replayed journal; this flight is not a replay");
                None
            }
            // After the flight there is nothing to lose: `q` closes at once.
            Action::Quit if !sim.is_running() => self.quit(),
            Action::Quit => {
                self.confirm_quit = true;
                None
            }
            Action::Refuse(why) => {
                self.count = None;
                self.say(why);
                None
            }
            Action::Interrupt
            | Action::PromptEdit(_)
            | Action::PromptComplete
            | Action::PromptSubmit
            | Action::PromptCancel => None,
        }
    }

    fn finer_or_coarser(&mut self, finer: bool, sim: &Sim) -> Option<Effect> {
        let integrator = &sim.config().integrator;
        match integrator.method.step_control() {
            StepControl::ErrorEstimate => {
                // On the decade grid (1e-5, 1e-6…), so repeated presses do not drift.
                let decade = integrator.tolerance.rtol.log10().round() as i32;
                let exponent = if finer { decade - 1 } else { decade + 1 };
                let rtol = format!("1e{exponent}").parse::<f64>().unwrap_or(1e-6);
                set("integrator.rtol", toml::Value::Float(rtol))
            }
            StepControl::Grid => {
                // Steps are cut at every control-period start: a step longer than the period
                // would change nothing but the label, so `]` stops there.
                let period_ns = sim.config().control.period_ns;
                if !finer && integrator.step_ns >= period_ns {
                    let period_s = descent_core::integrate::seconds(period_ns);
                    self.say(format!(
                        "h = {period_s} s is the control period: steps are cut there, a longer h changes nothing"
                    ));
                    return None;
                }
                let step_ns =
                    if finer { integrator.step_ns / 2 } else { (integrator.step_ns * 2).min(period_ns) };
                if step_ns < 1 {
                    self.say("h = 1 ns is the clock's tick: no finer step");
                    return None;
                }
                set("integrator.step_s", toml::Value::Float(descent_core::integrate::seconds(step_ns)))
            }
        }
    }

    /// In manual mode 1–4 fire their jets; otherwise digits make a count for the next key.
    fn digit(&mut self, digit: u32, sim: &Sim, count: Option<u32>) -> Option<Effect> {
        let jet = usize::try_from(digit).ok().and_then(|d| d.checked_sub(1)).and_then(|i| JetId::ALL.get(i));
        if let (ControlMode::Manual, Some(&jet)) = (sim.control_mode(), jet) {
            self.count = None;
            let duration_ns = ticks(f64::from(self.pulse_ms) * 1e-3);
            return Some(Effect::Sim(Command::Fire { jet, duration_ns }));
        }
        if count.is_none() && digit == 0 {
            self.say("a count starts with 1-9, e.g. 3b: back 30 s");
            return None;
        }
        let next = count.unwrap_or(0).saturating_mul(10).saturating_add(digit).min(999);
        self.count = Some(next).filter(|&n| n > 0);
        None
    }

    fn zoom(&mut self, shorter: bool) {
        let i = WINDOWS.iter().position(|w| *w == self.window).unwrap_or(1);
        let j = if shorter { i.saturating_sub(1) } else { (i + 1).min(WINDOWS.len() - 1) };
        self.window = WINDOWS[j];
    }

    /// The parameter `{`/`}` act on.
    pub fn selected_parameter(&self, sim: &Sim) -> Option<&'static Parameter> {
        let parameters = tuned_parameters(sim);
        parameters.get(self.selected_weight % parameters.len().max(1))
    }

    fn fault(&self, fault: descent_core::control::JetFault) -> Option<Effect> {
        Some(Effect::Sim(Command::SetJetFault { jet: self.selected_jet, fault }))
    }

    fn update_prompt(&mut self, action: Action, sim: &Sim) -> Option<Effect> {
        let prompt = self.prompt.as_mut()?;
        match action {
            Action::PromptEdit(edit) => {
                self.status = None;
                let full = matches!(edit, Edit::Insert(_)) && prompt.is_full();
                let history = if prompt.kind == PromptKind::Set { self.set_history.as_slice() } else { &[] };
                prompt.edit(edit, history);
                if full {
                    self.say(format!("the line is full ({} characters)", super::prompt::MAX_CHARS));
                }
                None
            }
            Action::PromptComplete if prompt.kind == PromptKind::Set => {
                let matches = prompt.complete(&self.completions);
                if !matches.is_empty() {
                    let shown: Vec<&str> = matches.iter().take(6).map(String::as_str).collect();
                    let more = if matches.len() > 6 {
                        format!(" (+{} more)", matches.len() - 6)
                    } else {
                        String::new()
                    };
                    self.say(format!("{}{more}", shown.join("  ")));
                }
                None
            }
            Action::PromptCancel => {
                self.prompt = None;
                None
            }
            Action::PromptSubmit => {
                let prompt = self.prompt.take()?;
                let text = prompt.text.trim().to_string();
                match prompt.kind {
                    PromptKind::Mark => Some(Effect::Sim(Command::Mark { note: text })),
                    PromptKind::Set => self.submit_set(text, sim),
                    PromptKind::Search => Some(Effect::Search(text)),
                }
            }
            _ => None,
        }
    }

    /// A `:` line: `rewind [SECONDS]`, `goto T`, `step N` or `key=value`.
    fn submit_set(&mut self, text: String, sim: &Sim) -> Option<Effect> {
        if text.is_empty() {
            return None;
        }
        if self.set_history.last() != Some(&text) {
            self.set_history.push(text.clone());
        }
        if let Some(rest) = text.strip_prefix("rewind").filter(|r| r.is_empty() || r.starts_with(' ')) {
            return Some(match rest.trim() {
                "" => Effect::Rewind { seconds: REWIND_STEP_S },
                n => match n.parse::<f64>() {
                    Ok(seconds) if seconds.is_finite() && seconds > 0.0 => Effect::Rewind { seconds },
                    _ => Effect::Refused(format!("rewind takes seconds > 0, e.g. `rewind 30`, not `{n}`")),
                },
            });
        }
        if let Some(rest) = text.strip_prefix("goto").filter(|r| r.is_empty() || r.starts_with(' ')) {
            let now_s = sim.time_s();
            return Some(match rest.trim().parse::<f64>() {
                Ok(to_s) if (0.0..now_s).contains(&to_s) => Effect::Rewind { seconds: now_s - to_s },
                Ok(to_s) if to_s.is_finite() && to_s >= now_s => {
                    Effect::Refused(format!("goto goes back: t = {to_s} s is not before t = {now_s:.3} s"))
                }
                _ => Effect::Refused(format!(
                    "goto takes a sim time in seconds, e.g. `goto 40`, not `{}`",
                    rest.trim()
                )),
            });
        }
        if let Some(rest) = text.strip_prefix("step").filter(|r| r.starts_with(' ')) {
            return Some(match (current_procedure(sim), rest.trim().parse::<usize>()) {
                (None, _) => Effect::Refused(NO_PROCEDURE.to_string()),
                (Some(index), Ok(step)) => {
                    let procedure = sim.config().procedures[index].id.clone();
                    Effect::Sim(Command::CheckStep { procedure, step })
                }
                (Some(_), Err(_)) => {
                    Effect::Refused(format!("step takes a step number, e.g. `step 2`, not `{}`", rest.trim()))
                }
            });
        }
        Some(match Override::parse(&text) {
            Ok(o) => Effect::Sim(Command::Set { key: o.path, value: set_value(&o.value) }),
            Err(e) => Effect::Refused(e.to_string()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use descent_core::config::SetValue;
    use descent_core::control::ControlMode;
    use descent_core::control::JetFault;

    use crate::tui::tests::sim;

    #[test]
    fn space_pauses_and_resumes_and_step_needs_a_pause() {
        let (mut app, sim) = (App::default(), sim());
        assert_eq!(app.update(Action::Step, &sim), None);
        assert!(app.status.is_some());
        assert_eq!(app.update(Action::TogglePause, &sim), Some(Effect::Pause));
        assert_eq!(app.update(Action::Step, &sim), Some(Effect::StepOnce));
        assert_eq!(app.update(Action::TogglePause, &sim), Some(Effect::Resume));
    }

    /// `]` doubles h up to the control period (0.25 s), where steps are cut anyway, and then
    /// says so instead of doubling on (21 presses once gave h = 2097 s).
    #[test]
    fn coarser_steps_stop_at_the_control_period() {
        let (mut app, mut sim) = (App::default(), sim());
        let mut presses = 0;
        while let Some(Effect::Sim(command)) = app.update(Action::Coarser, &sim) {
            sim.apply(command, &mut ()).unwrap();
            presses += 1;
            assert!(presses < 20, "no end to the doubling");
        }
        assert_eq!(sim.config().integrator.step_ns, sim.config().control.period_ns);
        assert_eq!(presses, 8, "1 ms doubled 7 times is 0.128 s, then the period itself");
        assert!(app.status.as_deref().is_some_and(|s| s.contains("control period")), "{:?}", app.status);
        // And `[` halves from there as before.
        let Some(Effect::Sim(command)) = app.update(Action::Finer, &sim) else { panic!("a set") };
        sim.apply(command, &mut ()).unwrap();
        assert_eq!(sim.config().integrator.step_ns, 125_000_000);
    }

    #[test]
    fn method_and_step_changes_become_set_commands() {
        let (mut app, sim) = (App::default(), sim());
        let expect = |key: &str, value: toml::Value| {
            Some(Effect::Sim(Command::Set { key: KeyPath::parse(key).unwrap(), value: set_value(&value) }))
        };
        assert_eq!(app.update(Action::ToggleMethod, &sim), expect("integrator.method", "variable".into()));
        assert_eq!(app.update(Action::Finer, &sim), expect("integrator.step_s", toml::Value::Float(0.0005)));
        assert_eq!(app.update(Action::Coarser, &sim), expect("integrator.step_s", toml::Value::Float(0.002)));
    }

    #[test]
    fn control_cycles_through_its_modes() {
        let (mut app, mut sim) = (App::default(), sim());
        let deadband = ControlMode::Law(descent_core::control::LawKind::Deadband);
        for expected in [deadband, ControlMode::Off, ControlMode::Manual, ControlMode::BELLMAN] {
            let effect = app.update(Action::CycleControl, &sim);
            assert_eq!(effect, Some(Effect::Sim(Command::SetControl(expected))));
            sim.apply(Command::SetControl(expected), &mut ()).unwrap();
        }
    }

    #[test]
    fn jet_faults_act_on_the_selected_jet() {
        let (mut app, sim) = (App::default(), sim());
        app.update(Action::NextJet, &sim);
        assert_eq!(app.selected_jet, JetId::RollMinus);
        assert_eq!(
            app.update(Action::FailJet, &sim),
            Some(Effect::Sim(Command::SetJetFault { jet: JetId::RollMinus, fault: JetFault::FailedOff }))
        );
        assert_eq!(
            app.update(Action::StickJet, &sim),
            Some(Effect::Sim(Command::SetJetFault { jet: JetId::RollMinus, fault: JetFault::StuckOn }))
        );
    }

    #[test]
    fn weights_double_and_halve() {
        let (mut app, sim) = (App::default(), sim());
        app.update(Action::NextWeight, &sim);
        let effect = app.update(Action::WeightUp, &sim);
        let key = KeyPath::parse("control.b_alpha").unwrap();
        assert_eq!(effect, Some(Effect::Sim(Command::Set { key, value: SetValue::new("0.0002") })));
    }

    fn type_in(app: &mut App, sim: &Sim, text: &str) {
        for c in text.chars() {
            assert_eq!(app.update(Action::PromptEdit(Edit::Insert(c)), sim), None);
        }
    }

    #[test]
    fn the_log_scrolls_by_pages_and_a_search_finds_older_entries_first_then_wraps() {
        let texts =
            ["loaded", "CAUTION: JET roll- FAILED OFF", "mark: gust", "jet roll- failed off", "mark: two"];
        // Newest first: "mark: two" is 0, "jet roll- failed off" 1, … "loaded" 4.
        assert_eq!(find_in_log(&texts, 0, "failed off"), Some(1), "the newest hit older than the bottom one");
        assert_eq!(find_in_log(&texts, 1, "FAILED"), Some(3), "the next older, any case");
        assert_eq!(find_in_log(&texts, 3, "failed"), Some(1), "past the oldest: from the newest again");
        assert_eq!(find_in_log(&texts, 0, "mark"), Some(2));
        assert_eq!(find_in_log(&texts, 2, "two"), Some(0), "the bottom entry itself, on the way round");
        assert_eq!(find_in_log(&texts, 0, "nothing"), None);
        assert_eq!(clamp_log_scroll(usize::MAX, 5), 4);
        assert_eq!(clamp_log_scroll(3, 0), 0);
        let (mut app, sim) = (App::default(), sim());
        app.update(Action::LogOlder, &sim);
        app.update(Action::LogOlder, &sim);
        assert_eq!(app.log_scroll, 2 * LOG_PAGE_ENTRIES);
        app.update(Action::LogNewer, &sim);
        assert_eq!(app.log_scroll, LOG_PAGE_ENTRIES);
        app.update(Action::LogOldest, &sim);
        assert_eq!(app.log_scroll, usize::MAX);
        app.log_search = Some("x".into());
        app.update(Action::LogNewest, &sim);
        assert_eq!((app.log_scroll, app.log_search.as_deref()), (0, None), "back to following the flight");
        app.update(Action::OpenSearch, &sim);
        type_in(&mut app, &sim, "roll");
        assert_eq!(app.update(Action::PromptSubmit, &sim), Some(Effect::Search("roll".into())));
    }

    #[test]
    fn goto_flies_back_to_a_sim_time_and_a_full_line_says_so() {
        let mut sim = sim();
        sim.advance_to(ticks(30.0), &mut ());
        let mut app = App::default();
        let submit = |app: &mut App, line: &str| {
            app.update(Action::OpenSet, &sim);
            type_in(app, &sim, line);
            app.update(Action::PromptSubmit, &sim)
        };
        assert_eq!(submit(&mut app, "goto 12"), Some(Effect::Rewind { seconds: 18.0 }));
        for (line, why) in
            [("goto 45", "goto goes back"), ("goto x", "goto takes a sim time"), ("goto -1", "goto takes")]
        {
            let Some(Effect::Refused(said)) = submit(&mut app, line) else { panic!("{line} refused") };
            assert!(said.contains(why), "{line}: {said}");
        }
        app.update(Action::OpenMark, &sim);
        type_in(&mut app, &sim, &"n".repeat(super::super::prompt::MAX_CHARS));
        assert_eq!(app.status, None);
        app.update(Action::PromptEdit(Edit::Insert('x')), &sim);
        assert_eq!(app.status.as_deref(), Some("the line is full (200 characters)"));
    }

    #[test]
    fn enter_and_step_check_off_steps_of_the_open_procedure() {
        let mut sim = sim();
        let mut app = App::default();
        assert_eq!(app.update(Action::CheckNextStep, &sim), None, "nothing called before the flight starts");
        assert_eq!(app.status.as_deref(), Some(NO_PROCEDURE));
        sim.advance_to(0, &mut ());
        let index =
            current_procedure(&sim).expect("bakry2022's deploy is predicted out of the envelope at entry");
        assert_eq!(sim.config().procedures[index].id, "chute-envelope");
        let check = |step| Some(Effect::Sim(Command::CheckStep { procedure: "chute-envelope".into(), step }));
        assert_eq!(app.update(Action::CheckNextStep, &sim), check(1));
        let Some(Effect::Sim(first)) = check(1) else { unreachable!() };
        sim.apply(first, &mut ()).unwrap();
        assert_eq!(app.update(Action::CheckNextStep, &sim), check(2), "the next step");
        app.update(Action::OpenSet, &sim);
        type_in(&mut app, &sim, "step 3");
        assert_eq!(app.update(Action::PromptSubmit, &sim), check(3));
        app.update(Action::OpenSet, &sim);
        type_in(&mut app, &sim, "step two");
        let Some(Effect::Refused(why)) = app.update(Action::PromptSubmit, &sim) else { panic!("refused") };
        assert!(why.contains("step takes a step number"), "{why}");
        for step in 2..=3 {
            sim.apply(Command::CheckStep { procedure: "chute-envelope".into(), step }, &mut ()).unwrap();
        }
        assert_eq!(current_procedure(&sim), None, "every step checked: the panel closes");
        app.update(Action::OpenSet, &sim);
        type_in(&mut app, &sim, "step 1");
        assert_eq!(app.update(Action::PromptSubmit, &sim), Some(Effect::Refused(NO_PROCEDURE.to_string())));
    }

    #[test]
    fn prompts_collect_text_and_submit_a_command() {
        let (mut app, sim) = (App::default(), sim());
        app.update(Action::OpenMark, &sim);
        type_in(&mut app, &sim, "gust");
        app.update(Action::PromptEdit(Edit::Backspace), &sim);
        assert_eq!(
            app.update(Action::PromptSubmit, &sim),
            Some(Effect::Sim(Command::Mark { note: "gus".into() }))
        );
        assert_eq!(app.prompt, None);
        app.update(Action::OpenSet, &sim);
        type_in(&mut app, &sim, "control.a_alpha=8");
        let key = KeyPath::parse("control.a_alpha").unwrap();
        assert_eq!(
            app.update(Action::PromptSubmit, &sim),
            Some(Effect::Sim(Command::Set { key, value: SetValue::new("8") }))
        );
        app.update(Action::OpenSet, &sim);
        app.update(Action::PromptEdit(Edit::Insert('x')), &sim);
        let Some(Effect::Refused(why)) = app.update(Action::PromptSubmit, &sim) else {
            panic!("no `=`: refused, for the log")
        };
        assert!(why.contains("KEY=VALUE"), "{why}");
    }

    #[test]
    fn the_set_prompt_remembers_lines_and_completes_keys() {
        let (mut app, sim) = (App::default(), sim());
        app.completions = vec!["control.law".into(), "control.period_s".into()];
        app.update(Action::OpenSet, &sim);
        type_in(&mut app, &sim, "control.l");
        app.update(Action::PromptComplete, &sim);
        assert_eq!(app.prompt.as_ref().unwrap().text, "control.law=");
        type_in(&mut app, &sim, "off");
        app.update(Action::PromptSubmit, &sim);
        app.update(Action::OpenSet, &sim);
        app.update(Action::PromptEdit(Edit::Older), &sim);
        assert_eq!(app.prompt.as_ref().unwrap().text, "control.law=off");
    }

    #[test]
    fn rewind_goes_back_ten_seconds_times_the_count() {
        let (mut app, sim) = (App::default(), sim());
        assert_eq!(app.update(Action::Rewind, &sim), Some(Effect::Rewind { seconds: 10.0 }));
        app.update(Action::Digit(3), &sim);
        assert_eq!(app.count, Some(3));
        assert_eq!(app.update(Action::Rewind, &sim), Some(Effect::Rewind { seconds: 30.0 }));
        assert_eq!(app.count, None);
        app.update(Action::Digit(2), &sim);
        app.update(Action::ZoomIn, &sim);
        assert_eq!(app.count, None, "another key drops the count");
        app.update(Action::OpenSet, &sim);
        type_in(&mut app, &sim, "rewind 45");
        assert_eq!(app.update(Action::PromptSubmit, &sim), Some(Effect::Rewind { seconds: 45.0 }));
        app.update(Action::OpenSet, &sim);
        type_in(&mut app, &sim, "rewind -3");
        assert!(matches!(app.update(Action::PromptSubmit, &sim), Some(Effect::Refused(_))));
    }

    #[test]
    fn digits_fire_in_manual_mode_only() {
        let (mut app, mut sim) = (App::default(), sim());
        sim.apply(Command::SetControl(ControlMode::Manual), &mut ()).unwrap();
        let duration_ns = ticks(0.05);
        assert_eq!(
            app.update(Action::Digit(3), &sim),
            Some(Effect::Sim(Command::Fire { jet: JetId::TransversePlus, duration_ns }))
        );
        assert_eq!(app.update(Action::Digit(7), &sim), None);
        assert_eq!(app.count, Some(7), "5-9 count even in manual mode");
    }

    #[test]
    fn q_asks_first_mid_flight_and_any_other_key_cancels() {
        let (mut app, sim) = (App::default(), sim());
        assert_eq!(app.update(Action::Quit, &sim), None);
        assert!(app.confirm_quit && !app.quitting);
        assert_eq!(app.update(Action::Faster, &sim), None, "the cancelling key does nothing else");
        assert!(!app.confirm_quit && !app.quitting);
        app.update(Action::Quit, &sim);
        assert_eq!(app.update(Action::Quit, &sim), Some(Effect::Quit));
        assert!(app.quitting);
    }

    #[test]
    fn q_on_the_help_only_closes_it_and_ctrl_c_stops_at_once() {
        let (mut app, sim) = (App::default(), sim());
        app.update(Action::ToggleHelp, &sim);
        assert_eq!(app.update(Action::Quit, &sim), None);
        assert!(!app.help && !app.quitting && !app.confirm_quit);
        app.update(Action::ToggleHelp, &sim);
        assert_eq!(app.update(Action::Dismiss, &sim), None);
        assert!(!app.help);
        app.update(Action::OpenSet, &sim);
        assert_eq!(app.update(Action::Interrupt, &sim), Some(Effect::Interrupt));
        assert!(app.quitting);
    }

    #[test]
    fn after_the_flight_q_quits_at_once() {
        let (mut app, mut sim) = (App::default(), sim());
        sim.interrupt(&mut ());
        assert_eq!(app.update(Action::Quit, &sim), Some(Effect::Quit));
    }

    #[test]
    fn a_replay_refuses_flight_commands_until_t_but_keeps_the_view_keys() {
        use crate::tui::keys::action_for;
        use ratatui::crossterm::event::{KeyCode, KeyEvent};
        let (mut app, sim) = (App { replaying: true, ..App::default() }, sim());
        let press = |app: &mut App, c: char| {
            let action =
                action_for(KeyEvent::from(KeyCode::Char(c)), app, false).expect("a key of the table");
            app.update(action, &sim)
        };
        for key in ['x', ':', 'c', 'b', '}'] {
            assert_eq!(press(&mut app, key), None, "{key}");
            assert_eq!(app.status.as_deref(), Some(TAKE_OVER_FIRST));
            assert_eq!(app.prompt, None);
        }
        assert_eq!(press(&mut app, '+'), Some(Effect::Faster));
        assert_eq!(press(&mut app, ' '), Some(Effect::Pause));
        press(&mut app, 'Z');
        assert_eq!(app.window, Window::Last(120));
        assert_eq!(press(&mut app, 't'), Some(Effect::TakeOver));
        assert!(matches!(press(&mut app, 'x'), Some(Effect::Sim(_))));
    }

    #[test]
    fn a_status_message_clears_itself() {
        let mut app = App::default();
        app.say("hello");
        for _ in 0..STATUS_FRAMES - 1 {
            app.tick();
        }
        assert!(app.status.is_some());
        app.tick();
        assert_eq!(app.status, None);
    }

    #[test]
    fn help_swallows_the_next_key_and_zoom_is_bounded() {
        let (mut app, sim) = (App::default(), sim());
        app.update(Action::ToggleHelp, &sim);
        assert!(app.help);
        assert_eq!(app.update(Action::Faster, &sim), None);
        assert!(!app.help);
        for _ in 0..10 {
            app.update(Action::ZoomOut, &sim);
        }
        assert_eq!(app.window, Window::Whole);
        for _ in 0..10 {
            app.update(Action::ZoomIn, &sim);
        }
        assert_eq!(app.window, Window::Last(30));
    }

    #[test]
    fn take_over_only_means_something_during_a_replay() {
        let (mut app, sim) = (App::default(), sim());
        assert_eq!(app.update(Action::TakeOver, &sim), None);
        assert!(
            app.status.as_deref().is_some_and(|s| s.contains("not a replay")),
            "t says why it did nothing"
        );
        app.replaying = true;
        assert_eq!(app.update(Action::TakeOver, &sim), Some(Effect::TakeOver));
        assert!(!app.replaying);
    }

    #[test]
    fn the_tolerance_moves_on_the_decade_grid() {
        let (mut app, mut sim) = (App::default(), sim());
        sim.apply(
            Command::Set {
                key: KeyPath::parse("integrator.method").unwrap(),
                value: SetValue::new("\"variable\""),
            },
            &mut (),
        )
        .unwrap();
        for expected in [1e-7, 1e-8, 1e-9] {
            let Some(Effect::Sim(command)) = app.update(Action::Finer, &sim) else { panic!("a set") };
            assert_eq!(
                command,
                Command::Set {
                    key: KeyPath::parse("integrator.rtol").unwrap(),
                    value: set_value(&expected.into())
                }
            );
            sim.apply(command, &mut ()).unwrap();
        }
        for _ in 0..3 {
            let Some(Effect::Sim(command)) = app.update(Action::Coarser, &sim) else { panic!("a set") };
            sim.apply(command, &mut ()).unwrap();
        }
        assert_eq!(sim.config().integrator.tolerance.rtol, 1e-6, "back exactly, no 9.999999999999999e-7");
    }
}
