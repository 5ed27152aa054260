//! Keys → actions (pure). While a prompt is open, printable keys are text.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::app::{Action, App};
use super::prompt::Edit;

/// The keys, for the help overlay (which must fit 24 rows): (keys, what they do).
pub const KEYS: [(&str, &str); 19] = [
    ("Space / .", "pause / resume; one control period while paused"),
    ("+ / -", "warp faster / slower (x0.1 ... x1000, max)"),
    ("f, [ / ]", "fixed <-> variable Euler; finer / coarser h or rtol"),
    ("c", "control: each law -> off -> manual"),
    ("1-4, < / >", "manual: fire roll+ roll- transverse+ transverse-; pulse length"),
    ("j", "select the next jet"),
    ("x / k / r", "fail the selected jet off / stuck on / restore it"),
    ("w, { / }", "select a parameter of the law; halve / double it"),
    ("b", "back 10 s (a count first: 3b = 30 s); you fly on from there"),
    (":", "key=value or rewind SECONDS (Tab completes, Up/Down recall)"),
    ("m", "drop a mark with a note"),
    ("z / Z", "chart window shorter / longer (30 s ... whole flight)"),
    ("W", "write the current parameters as a scenario file"),
    ("R", "restart the scenario"),
    ("t", "take over from a journal being replayed"),
    ("?", "this help (any key closes it)"),
    ("q q", "quit: q asks, q or y confirms (recording and journal kept)"),
    ("Ctrl-C", "stop at once, as a signal does (exit 130)"),
    ("Esc", "close a prompt or the quit question"),
];

/// The action for a key press, if any.
pub fn action_for(key: KeyEvent, app: &App) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    if ctrl && matches!(key.code, KeyCode::Char('c') | KeyCode::Char('C')) {
        return Some(Action::Interrupt);
    }
    if app.prompt.is_some() {
        return prompt_action(key.code, ctrl);
    }
    if app.confirm_quit {
        // `q` or `y` quits; any other key cancels (and does nothing else).
        return Some(match key.code {
            KeyCode::Char('q') | KeyCode::Char('y') | KeyCode::Char('Y') => Action::Quit,
            _ => Action::Dismiss,
        });
    }
    let action = match key.code {
        KeyCode::Esc => Action::Dismiss,
        KeyCode::Char(' ') => Action::TogglePause,
        KeyCode::Char('.') => Action::Step,
        KeyCode::Char('+') | KeyCode::Char('=') => Action::Faster,
        KeyCode::Char('-') | KeyCode::Char('_') => Action::Slower,
        KeyCode::Char('f') => Action::ToggleMethod,
        KeyCode::Char('[') => Action::Finer,
        KeyCode::Char(']') => Action::Coarser,
        KeyCode::Char('c') => Action::CycleControl,
        KeyCode::Char(c @ '0'..='9') => Action::Digit(c.to_digit(10).unwrap_or(0)),
        KeyCode::Char('<') => Action::ShorterPulse,
        KeyCode::Char('>') => Action::LongerPulse,
        KeyCode::Char('j') => Action::NextJet,
        KeyCode::Char('x') => Action::FailJet,
        KeyCode::Char('k') => Action::StickJet,
        KeyCode::Char('r') => Action::RestoreJet,
        KeyCode::Char('w') => Action::NextWeight,
        KeyCode::Char('{') => Action::WeightDown,
        KeyCode::Char('}') => Action::WeightUp,
        KeyCode::Char('b') => Action::Rewind,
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

/// Keys while a prompt is open: printable keys are text.
fn prompt_action(code: KeyCode, ctrl: bool) -> Option<Action> {
    let edit = match code {
        KeyCode::Enter => return Some(Action::PromptSubmit),
        KeyCode::Esc => return Some(Action::PromptCancel),
        KeyCode::Tab => return Some(Action::PromptComplete),
        KeyCode::Backspace => Edit::Backspace,
        KeyCode::Delete => Edit::Delete,
        KeyCode::Left => Edit::Left,
        KeyCode::Right => Edit::Right,
        KeyCode::Home => Edit::Home,
        KeyCode::End => Edit::End,
        KeyCode::Up => Edit::Older,
        KeyCode::Down => Edit::Newer,
        KeyCode::Char(c) if !ctrl => Edit::Insert(c),
        _ => return None,
    };
    Some(Action::PromptEdit(edit))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::prompt::{Prompt, PromptKind};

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
        assert_eq!(action_for(press(KeyCode::Char('b')), &app), Some(Action::Rewind));
        assert_eq!(
            action_for(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL), &app),
            Some(Action::Interrupt)
        );
        assert_eq!(action_for(press(KeyCode::Char('3')), &app), Some(Action::Digit(3)));
        assert_eq!(action_for(press(KeyCode::F(5)), &app), None);
    }

    #[test]
    fn a_prompt_takes_the_keys_as_text() {
        let app = App { prompt: Some(Prompt::new(PromptKind::Mark)), ..App::default() };
        assert_eq!(action_for(press(KeyCode::Char('q')), &app), Some(Action::PromptEdit(Edit::Insert('q'))));
        assert_eq!(action_for(press(KeyCode::Tab), &app), Some(Action::PromptComplete));
        assert_eq!(action_for(press(KeyCode::Up), &app), Some(Action::PromptEdit(Edit::Older)));
        assert_eq!(action_for(press(KeyCode::Enter), &app), Some(Action::PromptSubmit));
        assert_eq!(action_for(press(KeyCode::Esc), &app), Some(Action::PromptCancel));
        assert_eq!(
            action_for(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL), &app),
            Some(Action::Interrupt)
        );
    }

    #[test]
    fn while_asking_to_quit_q_or_y_quits_and_other_keys_cancel() {
        let app = App { confirm_quit: true, ..App::default() };
        assert_eq!(action_for(press(KeyCode::Char('y')), &app), Some(Action::Quit));
        assert_eq!(action_for(press(KeyCode::Char('q')), &app), Some(Action::Quit));
        assert_eq!(action_for(press(KeyCode::Char('x')), &app), Some(Action::Dismiss));
        assert_eq!(action_for(press(KeyCode::Esc), &app), Some(Action::Dismiss));
    }

    #[test]
    fn key_releases_are_ignored() {
        let mut key = press(KeyCode::Char('q'));
        key.kind = KeyEventKind::Release;
        assert_eq!(action_for(key, &App::default()), None);
    }
}
