//! The console's UI state and its update: an [`Action`] (from a key) changes the UI state
//! and may ask the loop for an [`Effect`] (a simulation command, a pause, a restart…).
//! Pure: it reads the simulation but never steps it or does I/O.

use crate::control::{JetId, Parameter};
use crate::integrate::{Method, ticks};
use crate::scenario::{KeyPath, Override};
use crate::sim::{Command, Sim};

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
    /// Bellman → off → manual → Bellman.
    CycleControl,
    /// Manual mode: a pulse on a jet.
    Fire(JetId),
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
    /// Open the prompt for a mark's note, or for `key=value`.
    OpenMark,
    OpenSet,
    PromptChar(char),
    PromptBackspace,
    PromptSubmit,
    PromptCancel,
    ZoomIn,
    ZoomOut,
    ToggleHelp,
    Restart,
    WriteScenario,
    /// Stop replaying a journal; the operator flies from here.
    TakeOver,
    Quit,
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
    Restart,
    WriteScenario,
    TakeOver,
    Quit,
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

/// A prompt line the operator is typing into.
#[derive(Clone, Debug, PartialEq)]
pub enum Prompt {
    Mark(String),
    Set(String),
}

/// The parameters `w` cycles through and `{`/`}` halve and double: those of the law in
/// command (or of the law `c` would put back in command while control is off or manual).
pub fn tuned_parameters(sim: &Sim) -> &'static [Parameter] {
    sim.physics().law.kind().parameters()
}

/// UI state only; the flight lives in the simulation and the `History` observer.
#[derive(Clone, Debug, PartialEq)]
pub struct App {
    pub help: bool,
    pub prompt: Option<Prompt>,
    pub window: Window,
    pub selected_jet: JetId,
    pub selected_weight: usize,
    /// Manual pulse length (ms).
    pub pulse_ms: u32,
    /// A one-line message for the operator (errors, confirmations).
    pub status: Option<String>,
    pub paused: bool,
    pub replaying: bool,
    pub quitting: bool,
}

impl Default for App {
    fn default() -> Self {
        Self {
            help: false,
            prompt: None,
            window: Window::Last(60),
            selected_jet: JetId::RollPlus,
            selected_weight: 0,
            pulse_ms: 50,
            status: None,
            paused: false,
            replaying: false,
            quitting: false,
        }
    }
}

fn set(key: &str, value: toml::Value) -> Option<Effect> {
    KeyPath::parse(key).ok().map(|key| Effect::Sim(Command::Set { key, value }))
}

impl App {
    /// Applies `action`; `sim` is read for the values a command changes.
    pub fn update(&mut self, action: Action, sim: &Sim) -> Option<Effect> {
        if self.prompt.is_some() {
            return self.update_prompt(action);
        }
        if self.help && !matches!(action, Action::ToggleHelp | Action::Quit) {
            self.help = false;
            return None;
        }
        let scenario = sim.scenario();
        match action {
            Action::TogglePause => {
                self.paused = !self.paused;
                Some(if self.paused { Effect::Pause } else { Effect::Resume })
            }
            Action::Step if self.paused => Some(Effect::StepOnce),
            Action::Step => {
                self.status = Some("single step works while paused (Space)".into());
                None
            }
            Action::Faster => Some(Effect::Faster),
            Action::Slower => Some(Effect::Slower),
            Action::ToggleMethod => {
                let next = match scenario.integrator.method {
                    Method::Fixed => "variable",
                    Method::Variable | Method::Rk4 => "fixed",
                };
                set("integrator.method", next.into())
            }
            Action::Finer | Action::Coarser => {
                let finer = action == Action::Finer;
                match scenario.integrator.method {
                    Method::Variable => {
                        // On the decade grid (1e-5, 1e-6…), so repeated presses do not drift.
                        let decade = scenario.integrator.tolerance.rtol.log10().round() as i32;
                        let exponent = if finer { decade - 1 } else { decade + 1 };
                        let rtol = format!("1e{exponent}").parse::<f64>().unwrap_or(1e-6);
                        set("integrator.rtol", toml::Value::Float(rtol))
                    }
                    Method::Fixed | Method::Rk4 => {
                        let step = crate::integrate::seconds(scenario.integrator.step_ns)
                            * if finer { 0.5 } else { 2.0 };
                        set("integrator.step_s", toml::Value::Float(step))
                    }
                }
            }
            Action::CycleControl => Some(Effect::Sim(Command::SetControl(sim.control_mode().next()))),
            Action::Fire(jet) => {
                Some(Effect::Sim(Command::Fire { jet, duration_ns: ticks(f64::from(self.pulse_ms) * 1e-3) }))
            }
            Action::NextJet => {
                let next = (self.selected_jet.index() + 1) % JetId::ALL.len();
                self.selected_jet = JetId::ALL[next];
                None
            }
            Action::FailJet => self.fault(crate::control::JetFault::FailedOff),
            Action::StickJet => self.fault(crate::control::JetFault::StuckOn),
            Action::RestoreJet => self.fault(crate::control::JetFault::Nominal),
            Action::NextWeight => {
                self.selected_weight = (self.selected_weight + 1) % tuned_parameters(sim).len().max(1);
                None
            }
            Action::WeightUp | Action::WeightDown => {
                let parameter = self.selected_parameter(sim)?;
                let value = scenario.control.law_values.get(parameter.key);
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
            Action::OpenMark => {
                self.prompt = Some(Prompt::Mark(String::new()));
                None
            }
            Action::OpenSet => {
                self.prompt = Some(Prompt::Set(String::new()));
                None
            }
            Action::ZoomIn | Action::ZoomOut => {
                let i = WINDOWS.iter().position(|w| *w == self.window).unwrap_or(1);
                let j = if action == Action::ZoomIn {
                    i.saturating_sub(1)
                } else {
                    (i + 1).min(WINDOWS.len() - 1)
                };
                self.window = WINDOWS[j];
                None
            }
            Action::ToggleHelp => {
                self.help = !self.help;
                None
            }
            Action::Restart => Some(Effect::Restart),
            Action::WriteScenario => Some(Effect::WriteScenario),
            Action::TakeOver if self.replaying => {
                self.replaying = false;
                Some(Effect::TakeOver)
            }
            Action::TakeOver => {
                self.status =
                    Some("t takes over from a replayed journal; this flight is not a replay".into());
                None
            }
            Action::Quit => {
                self.quitting = true;
                Some(Effect::Quit)
            }
            Action::PromptChar(_) | Action::PromptBackspace | Action::PromptSubmit | Action::PromptCancel => {
                None
            }
        }
    }

    /// The parameter `{`/`}` act on.
    pub fn selected_parameter(&self, sim: &Sim) -> Option<&'static Parameter> {
        let parameters = tuned_parameters(sim);
        parameters.get(self.selected_weight % parameters.len().max(1))
    }

    fn fault(&self, fault: crate::control::JetFault) -> Option<Effect> {
        Some(Effect::Sim(Command::SetJetFault { jet: self.selected_jet, fault }))
    }

    fn update_prompt(&mut self, action: Action) -> Option<Effect> {
        let buffer = match self.prompt.as_mut()? {
            Prompt::Mark(text) | Prompt::Set(text) => text,
        };
        match action {
            Action::PromptChar(c) => {
                if buffer.len() < 200 {
                    buffer.push(c);
                }
                None
            }
            Action::PromptBackspace => {
                buffer.pop();
                None
            }
            Action::PromptCancel => {
                self.prompt = None;
                None
            }
            Action::PromptSubmit => match self.prompt.take()? {
                Prompt::Mark(note) => Some(Effect::Sim(Command::Mark { note: note.trim().to_string() })),
                Prompt::Set(text) => match Override::parse(text.trim()) {
                    Ok(o) => Some(Effect::Sim(Command::Set { key: o.path, value: o.value })),
                    Err(e) => {
                        self.status = Some(e.to_string());
                        None
                    }
                },
            },
            // Ctrl-C still quits from a prompt.
            Action::Quit => {
                self.prompt = None;
                self.quitting = true;
                Some(Effect::Quit)
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControlMode;
    use crate::control::JetFault;

    fn sim() -> Sim {
        Sim::new(crate::scenario::load("bakry2022", &[]).unwrap())
    }

    #[test]
    fn space_pauses_and_resumes_and_step_needs_a_pause() {
        let (mut app, sim) = (App::default(), sim());
        assert_eq!(app.update(Action::Step, &sim), None);
        assert!(app.status.is_some());
        assert_eq!(app.update(Action::TogglePause, &sim), Some(Effect::Pause));
        assert_eq!(app.update(Action::Step, &sim), Some(Effect::StepOnce));
        assert_eq!(app.update(Action::TogglePause, &sim), Some(Effect::Resume));
    }

    #[test]
    fn method_and_step_changes_become_set_commands() {
        let (mut app, sim) = (App::default(), sim());
        let expect = |key: &str, value: toml::Value| {
            Some(Effect::Sim(Command::Set { key: KeyPath::parse(key).unwrap(), value }))
        };
        assert_eq!(app.update(Action::ToggleMethod, &sim), expect("integrator.method", "variable".into()));
        assert_eq!(app.update(Action::Finer, &sim), expect("integrator.step_s", toml::Value::Float(0.0005)));
        assert_eq!(app.update(Action::Coarser, &sim), expect("integrator.step_s", toml::Value::Float(0.002)));
    }

    #[test]
    fn control_cycles_through_its_modes() {
        let (mut app, mut sim) = (App::default(), sim());
        let deadband = ControlMode::Law(crate::control::LawKind::Deadband);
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
        assert_eq!(effect, Some(Effect::Sim(Command::Set { key, value: toml::Value::Float(0.0002) })));
    }

    #[test]
    fn prompts_collect_text_and_submit_a_command() {
        let (mut app, sim) = (App::default(), sim());
        app.update(Action::OpenMark, &sim);
        for c in "gust".chars() {
            assert_eq!(app.update(Action::PromptChar(c), &sim), None);
        }
        app.update(Action::PromptBackspace, &sim);
        assert_eq!(
            app.update(Action::PromptSubmit, &sim),
            Some(Effect::Sim(Command::Mark { note: "gus".into() }))
        );
        assert_eq!(app.prompt, None);
        app.update(Action::OpenSet, &sim);
        for c in "control.a_alpha=8".chars() {
            app.update(Action::PromptChar(c), &sim);
        }
        let key = KeyPath::parse("control.a_alpha").unwrap();
        assert_eq!(
            app.update(Action::PromptSubmit, &sim),
            Some(Effect::Sim(Command::Set { key, value: 8.into() }))
        );
        app.update(Action::OpenSet, &sim);
        app.update(Action::PromptChar('x'), &sim);
        assert_eq!(app.update(Action::PromptSubmit, &sim), None, "no `=`: an error message, no command");
        assert!(app.status.as_deref().unwrap_or("").contains("KEY=VALUE"));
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
            Command::Set { key: KeyPath::parse("integrator.method").unwrap(), value: "variable".into() },
            &mut (),
        )
        .unwrap();
        for expected in [1e-7, 1e-8, 1e-9] {
            let Some(Effect::Sim(command)) = app.update(Action::Finer, &sim) else { panic!("a set") };
            assert_eq!(
                command,
                Command::Set { key: KeyPath::parse("integrator.rtol").unwrap(), value: expected.into() }
            );
            sim.apply(command, &mut ()).unwrap();
        }
        for _ in 0..3 {
            let Some(Effect::Sim(command)) = app.update(Action::Coarser, &sim) else { panic!("a set") };
            sim.apply(command, &mut ()).unwrap();
        }
        assert_eq!(sim.scenario().integrator.tolerance.rtol, 1e-6, "back exactly, no 9.999999999999999e-7");
    }
}
