//! Keys → actions (pure). While a prompt is open, printable keys are text.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::app::{Action, App};
use crate::control::JetId;

/// The keys, for the help overlay and the key line: (keys, what they do).
pub const KEYS: [(&str, &str); 24] = [
    ("Space", "pause / resume"),
    (".", "one control period (while paused)"),
    ("+ / -", "warp faster / slower (x0.1 ... x1000, max)"),
    ("f", "fixed <-> variable Euler"),
    ("[ / ]", "finer / coarser: halve or double h, or rtol / 10 or x 10"),
    ("c", "control: bellman -> off -> manual"),
    ("1 2 3 4", "manual: fire roll+ roll- transverse+ transverse-"),
    ("< / >", "manual pulse shorter / longer"),
    ("j", "select the next jet"),
    ("x", "fail the selected jet off"),
    ("k", "make the selected jet stuck on"),
    ("r", "restore the selected jet"),
    ("w", "select the next weight a/b of the law"),
    ("{ / }", "halve / double the selected weight"),
    (":", "set any scenario key: key=value"),
    ("m", "drop a mark with a note"),
    ("z / Z", "chart window shorter / longer (30 s ... whole flight)"),
    ("W", "write the current parameters as a scenario file"),
    ("R", "restart the scenario"),
    ("t", "take over from a journal being replayed"),
    ("?", "this help"),
    ("q", "quit (the recording and journal are kept)"),
    ("Ctrl-C", "quit"),
    ("Esc", "close the help or a prompt"),
];

/// The action for a key press, if any.
pub fn action_for(key: KeyEvent, app: &App) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    if ctrl && matches!(key.code, KeyCode::Char('c') | KeyCode::Char('C')) {
        return Some(Action::Quit);
    }
    if app.prompt.is_some() {
        return match key.code {
            KeyCode::Enter => Some(Action::PromptSubmit),
            KeyCode::Esc => Some(Action::PromptCancel),
            KeyCode::Backspace => Some(Action::PromptBackspace),
            KeyCode::Char(c) if !ctrl => Some(Action::PromptChar(c)),
            _ => None,
        };
    }
    if app.help && key.code == KeyCode::Esc {
        return Some(Action::ToggleHelp);
    }
    let action = match key.code {
        KeyCode::Char(' ') => Action::TogglePause,
        KeyCode::Char('.') => Action::Step,
        KeyCode::Char('+') | KeyCode::Char('=') => Action::Faster,
        KeyCode::Char('-') | KeyCode::Char('_') => Action::Slower,
        KeyCode::Char('f') => Action::ToggleMethod,
        KeyCode::Char('[') => Action::Finer,
        KeyCode::Char(']') => Action::Coarser,
        KeyCode::Char('c') => Action::CycleControl,
        KeyCode::Char('1') => Action::Fire(JetId::RollPlus),
        KeyCode::Char('2') => Action::Fire(JetId::RollMinus),
        KeyCode::Char('3') => Action::Fire(JetId::TransversePlus),
        KeyCode::Char('4') => Action::Fire(JetId::TransverseMinus),
        KeyCode::Char('<') => Action::ShorterPulse,
        KeyCode::Char('>') => Action::LongerPulse,
        KeyCode::Char('j') => Action::NextJet,
        KeyCode::Char('x') => Action::FailJet,
        KeyCode::Char('k') => Action::StickJet,
        KeyCode::Char('r') => Action::RestoreJet,
        KeyCode::Char('w') => Action::NextWeight,
        KeyCode::Char('{') => Action::WeightDown,
        KeyCode::Char('}') => Action::WeightUp,
        KeyCode::Char(':') => Action::OpenSet,
        KeyCode::Char('m') => Action::OpenMark,
        KeyCode::Char('z') => Action::ZoomIn,
        KeyCode::Char('Z') => Action::ZoomOut,
        KeyCode::Char('W') => Action::WriteScenario,
        KeyCode::Char('R') => Action::Restart,
        KeyCode::Char('t') => Action::TakeOver,
        KeyCode::Char('?') => Action::ToggleHelp,
        KeyCode::Char('q') => Action::Quit,
        _ => return None,
    };
    Some(action)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::app::Prompt;

    fn press(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    #[test]
    fn the_required_keys_map_to_their_actions() {
        let app = App::default();
        assert_eq!(action_for(press(KeyCode::Char(' ')), &app), Some(Action::TogglePause));
        assert_eq!(action_for(press(KeyCode::Char('.')), &app), Some(Action::Step));
        assert_eq!(action_for(press(KeyCode::Char('+')), &app), Some(Action::Faster));
        assert_eq!(action_for(press(KeyCode::Char('-')), &app), Some(Action::Slower));
        assert_eq!(action_for(press(KeyCode::Char('f')), &app), Some(Action::ToggleMethod));
        assert_eq!(action_for(press(KeyCode::Char('c')), &app), Some(Action::CycleControl));
        assert_eq!(action_for(press(KeyCode::Char('?')), &app), Some(Action::ToggleHelp));
        assert_eq!(action_for(press(KeyCode::Char('q')), &app), Some(Action::Quit));
        assert_eq!(
            action_for(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL), &app),
            Some(Action::Quit)
        );
        assert_eq!(action_for(press(KeyCode::Char('3')), &app), Some(Action::Fire(JetId::TransversePlus)));
        assert_eq!(action_for(press(KeyCode::F(5)), &app), None);
    }

    #[test]
    fn a_prompt_takes_the_keys_as_text() {
        let app = App { prompt: Some(Prompt::Mark(String::new())), ..App::default() };
        assert_eq!(action_for(press(KeyCode::Char('q')), &app), Some(Action::PromptChar('q')));
        assert_eq!(action_for(press(KeyCode::Enter), &app), Some(Action::PromptSubmit));
        assert_eq!(action_for(press(KeyCode::Esc), &app), Some(Action::PromptCancel));
        assert_eq!(
            action_for(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL), &app),
            Some(Action::Quit)
        );
    }

    #[test]
    fn key_releases_are_ignored() {
        let mut key = press(KeyCode::Char('q'));
        key.kind = KeyEventKind::Release;
        assert_eq!(action_for(key, &App::default()), None);
    }
}
