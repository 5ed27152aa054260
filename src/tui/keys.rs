//! The console's keys as data: one table gives every key its action, its line in the help
//! and the contexts it acts in (flying, paused, a replay, the outcome, a prompt, the quit
//! question, the help). The same table drives dispatch ([`action_for`]) and the help
//! overlay, so the two cannot disagree. Pure.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::app::{Action, App, TAKE_OVER_FIRST};
use super::prompt::Edit;

/// Where the console stands when a key arrives, from the most to the least specific.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Context {
    /// A `:` or mark prompt is open: printable keys are text.
    Prompt,
    /// `q` asked "quit?": `q` or `y` quits, any other key cancels.
    QuitQuestion,
    /// The help is shown: any key closes it.
    Help,
    /// The flight asks `DEPLOY: go / no-go?` (paused): `g` or `n` answers.
    DeployCall,
    /// The flight has ended (the outcome panel).
    Outcome,
    /// A journal is being replayed (paused or not) until the operator takes over.
    Replay,
    Paused,
    Flying,
}

impl Context {
    pub const ALL: [Context; 8] = [
        Context::Prompt,
        Context::QuitQuestion,
        Context::Help,
        Context::DeployCall,
        Context::Outcome,
        Context::Replay,
        Context::Paused,
        Context::Flying,
    ];

    /// The context of `app`, with the flight `ended` or not.
    pub fn of(app: &App, ended: bool) -> Context {
        if app.prompt.is_some() {
            Context::Prompt
        } else if app.confirm_quit {
            Context::QuitQuestion
        } else if app.help || app.timeline {
            Context::Help
        } else if app.deploy_call.is_some() && !ended {
            Context::DeployCall
        } else if ended {
            Context::Outcome
        } else if app.replaying {
            Context::Replay
        } else if app.paused {
            Context::Paused
        } else {
            Context::Flying
        }
    }

    /// What a key does here when no binding of this context names it.
    fn fallback(self, key: Key) -> Option<Action> {
        match (self, key) {
            (Context::Prompt, Key::Char(c)) => Some(Action::PromptEdit(Edit::Insert(c))),
            (Context::QuitQuestion | Context::Help, _) => Some(Action::Dismiss),
            _ => None,
        }
    }

    /// What the key line says of a key that acts elsewhere but not here.
    fn refusal(self) -> Option<&'static str> {
        match self {
            Context::Replay => Some(TAKE_OVER_FIRST),
            Context::Outcome => Some(FLIGHT_ENDED),
            Context::DeployCall => Some(CALL_FIRST),
            _ => None,
        }
    }
}

/// What the key line says of a flight key once the flight has ended.
pub const FLIGHT_ENDED: &str = "the flight has ended: b goes back into it, R flies it again, q quits";

/// What the key line says of a key while the flight waits for the deploy call.
pub const CALL_FIRST: &str = "DEPLOY: go / no-go? answer first: g go, n no-go";

/// What `g` and `n` say when no deploy call is asked.
const NOT_ASKED: &str = "g and n answer the deploy go/no-go call when the flight asks for it";

/// A key as the table names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    Char(char),
    /// Ctrl and a letter.
    Ctrl(char),
    Code(KeyCode),
}

impl Key {
    /// The key of a press (Shift is in the character itself).
    pub fn of(event: &KeyEvent) -> Key {
        match event.code {
            KeyCode::Char(c) if event.modifiers.contains(KeyModifiers::CONTROL) => {
                Key::Ctrl(c.to_ascii_lowercase())
            }
            KeyCode::Char(c) => Key::Char(c),
            code => Key::Code(code),
        }
    }
}

/// One key: what it does, where, and what it says where it does not act (when the
/// context's own refusal would not fit).
#[derive(Clone, Debug, PartialEq)]
pub struct Binding {
    pub key: Key,
    pub action: Action,
    pub contexts: &'static [Context],
    pub elsewhere: Option<&'static str>,
}

/// One line of the help: the keys as it names them, what they do, and their bindings.
#[derive(Clone, Debug, PartialEq)]
pub struct HelpRow {
    pub keys: &'static str,
    pub help: &'static str,
    pub bindings: &'static [Binding],
}

use Context::{DeployCall, Flying, Help, Outcome, Paused, Prompt, QuitQuestion, Replay};

const WATCHING: &[Context] = &[Replay, Paused, Flying];
const FLYING: &[Context] = &[Paused, Flying];
const FLYING_OR_AFTER: &[Context] = &[Outcome, Paused, Flying];
const VIEWING: &[Context] = &[DeployCall, Outcome, Replay, Paused, Flying];

const fn bind(key: Key, action: Action, contexts: &'static [Context]) -> Binding {
    Binding { key, action, contexts, elsewhere: None }
}

const fn char(c: char, action: Action, contexts: &'static [Context]) -> Binding {
    bind(Key::Char(c), action, contexts)
}

const fn digit(d: u32) -> Binding {
    let c = match char::from_digit(d, 10) {
        Some(c) => c,
        None => '0',
    };
    char(c, Action::Digit(d), FLYING_OR_AFTER)
}

const fn edit(code: KeyCode, edit: Edit) -> Binding {
    bind(Key::Code(code), Action::PromptEdit(edit), &[Prompt])
}

/// The keys, in the order the help shows them (it must fit 24 rows).
pub const KEY_TABLE: &[HelpRow] = &[
    HelpRow {
        keys: "Space / .",
        help: "pause / resume; one control period while paused",
        bindings: &[
            char(' ', Action::TogglePause, WATCHING),
            Binding {
                key: Key::Char('.'),
                action: Action::Step,
                contexts: &[Replay, Paused],
                elsewhere: Some("single step works while paused (Space)"),
            },
        ],
    },
    HelpRow {
        keys: "+ / -",
        help: "warp faster / slower (x0.1 ... x1000, max)",
        bindings: &[
            char('+', Action::Faster, WATCHING),
            char('=', Action::Faster, WATCHING),
            char('-', Action::Slower, WATCHING),
            char('_', Action::Slower, WATCHING),
        ],
    },
    HelpRow {
        keys: "f, [ / ]",
        help: "fixed <-> variable Euler; finer / coarser h or rtol",
        bindings: &[
            char('f', Action::ToggleMethod, FLYING),
            char('[', Action::Finer, FLYING),
            char(']', Action::Coarser, FLYING),
        ],
    },
    HelpRow {
        keys: "c",
        help: "control: each law -> off -> manual",
        bindings: &[char('c', Action::CycleControl, FLYING)],
    },
    HelpRow {
        keys: "1-4, < / >",
        help: "manual: fire roll+ roll- transverse+ transverse-; pulse length",
        bindings: &[
            digit(0),
            digit(1),
            digit(2),
            digit(3),
            digit(4),
            digit(5),
            digit(6),
            digit(7),
            digit(8),
            digit(9),
            char('<', Action::ShorterPulse, WATCHING),
            char('>', Action::LongerPulse, WATCHING),
        ],
    },
    HelpRow { keys: "j", help: "select the next jet", bindings: &[char('j', Action::NextJet, WATCHING)] },
    HelpRow {
        keys: "x / k / r",
        help: "fail the selected jet off / stuck on / restore it",
        bindings: &[
            char('x', Action::FailJet, FLYING),
            char('k', Action::StickJet, FLYING),
            char('r', Action::RestoreJet, FLYING),
        ],
    },
    HelpRow {
        keys: "w, { / }",
        help: "select a parameter of the law; halve / double it",
        bindings: &[
            char('w', Action::NextWeight, WATCHING),
            char('{', Action::WeightDown, FLYING),
            char('}', Action::WeightUp, FLYING),
        ],
    },
    HelpRow {
        keys: "b",
        help: "back 10 s (a count first: 3b = 30 s); you fly on from there",
        bindings: &[char('b', Action::Rewind, FLYING_OR_AFTER)],
    },
    HelpRow {
        keys: ": /",
        help: "key=value, rewind S, goto T, step N; / finds in the log",
        bindings: &[char(':', Action::OpenSet, FLYING_OR_AFTER), char('/', Action::OpenSearch, VIEWING)],
    },
    HelpRow {
        keys: "m / a",
        help: "drop a mark with a note / acknowledge every alarm",
        bindings: &[
            char('m', Action::OpenMark, FLYING),
            char('a', Action::Acknowledge, &[DeployCall, Paused, Flying]),
        ],
    },
    HelpRow {
        keys: "g / n",
        help: "deploy: go / no-go, when the flight asks (they do nothing else)",
        bindings: &[
            Binding {
                key: Key::Char('g'),
                action: Action::Call(descent_core::sim::Call::Go),
                contexts: &[DeployCall],
                elsewhere: Some(NOT_ASKED),
            },
            Binding {
                key: Key::Char('n'),
                action: Action::Call(descent_core::sim::Call::NoGo),
                contexts: &[DeployCall],
                elsewhere: Some(NOT_ASKED),
            },
        ],
    },
    HelpRow {
        keys: "z / Z",
        help: "chart window shorter / longer (30 s ... whole flight)",
        bindings: &[char('z', Action::ZoomIn, VIEWING), char('Z', Action::ZoomOut, VIEWING)],
    },
    HelpRow {
        keys: "W",
        help: "write the current parameters as a scenario file",
        bindings: &[char('W', Action::WriteScenario, VIEWING)],
    },
    HelpRow { keys: "R", help: "restart the scenario", bindings: &[char('R', Action::Restart, VIEWING)] },
    HelpRow {
        keys: "t",
        help: "take over from a journal being replayed",
        bindings: &[Binding {
            key: Key::Char('t'),
            action: Action::TakeOver,
            contexts: &[Replay],
            elsewhere: Some("t takes over from a replayed journal; this flight is not a replay"),
        }],
    },
    HelpRow {
        keys: "? / T",
        help: "this help / the timeline (any key closes them)",
        bindings: &[char('?', Action::ToggleHelp, VIEWING), char('T', Action::ToggleTimeline, VIEWING)],
    },
    HelpRow {
        keys: "q q",
        help: "quit: q asks, q or y confirms (recording and journal kept)",
        bindings: &[
            char('q', Action::Quit, &[QuitQuestion, DeployCall, Outcome, Replay, Paused, Flying]),
            char('y', Action::Quit, &[QuitQuestion]),
            char('Y', Action::Quit, &[QuitQuestion]),
        ],
    },
    HelpRow {
        keys: "Ctrl-C",
        help: "stop at once, as a signal does (exit 130)",
        bindings: &[bind(Key::Ctrl('c'), Action::Interrupt, &Context::ALL)],
    },
    HelpRow {
        keys: "Esc, PgDn",
        help: "close a prompt, hide the outcome; PgUp/PgDn Home/End scroll",
        bindings: &[
            bind(Key::Code(KeyCode::PageUp), Action::LogOlder, WATCHING),
            bind(Key::Code(KeyCode::PageDown), Action::LogNewer, WATCHING),
            bind(Key::Code(KeyCode::Home), Action::LogOldest, WATCHING),
            bind(Key::Code(KeyCode::End), Action::LogNewest, WATCHING),
            bind(Key::Code(KeyCode::Esc), Action::Dismiss, &[QuitQuestion, Help]),
            bind(Key::Code(KeyCode::Esc), Action::PromptCancel, &[Prompt]),
            bind(Key::Code(KeyCode::Esc), Action::ToggleOutcome, &[Outcome]),
            bind(Key::Code(KeyCode::PageUp), Action::OutcomeUp, &[Outcome]),
            bind(Key::Code(KeyCode::PageDown), Action::OutcomeDown, &[Outcome]),
        ],
    },
    HelpRow {
        keys: "Enter, Tab",
        help: "check the procedure's next step; prompt: submit, complete",
        bindings: &[
            bind(Key::Code(KeyCode::Enter), Action::PromptSubmit, &[Prompt]),
            bind(Key::Code(KeyCode::Enter), Action::CheckNextStep, FLYING),
            bind(Key::Code(KeyCode::Tab), Action::PromptComplete, &[Prompt]),
            edit(KeyCode::Backspace, Edit::Backspace),
            edit(KeyCode::Delete, Edit::Delete),
            edit(KeyCode::Left, Edit::Left),
            edit(KeyCode::Right, Edit::Right),
            edit(KeyCode::Home, Edit::Home),
            edit(KeyCode::End, Edit::End),
            edit(KeyCode::Up, Edit::Older),
            edit(KeyCode::Down, Edit::Newer),
            bind(Key::Ctrl('a'), Action::PromptEdit(Edit::Home), &[Prompt]),
            bind(Key::Ctrl('e'), Action::PromptEdit(Edit::End), &[Prompt]),
            bind(Key::Ctrl('u'), Action::PromptEdit(Edit::DeleteToStart), &[Prompt]),
            bind(Key::Ctrl('w'), Action::PromptEdit(Edit::DeleteWord), &[Prompt]),
        ],
    },
];

/// Every binding of the table.
pub fn bindings() -> impl Iterator<Item = &'static Binding> {
    KEY_TABLE.iter().flat_map(|row| row.bindings)
}

/// The action for a key press in `app`'s context, the flight having `ended` or not.
pub fn action_for(event: KeyEvent, app: &App, ended: bool) -> Option<Action> {
    if event.kind == KeyEventKind::Release {
        return None;
    }
    let key = Key::of(&event);
    let context = Context::of(app, ended);
    let mut named = bindings().filter(|b| b.key == key).peekable();
    if named.peek().is_none() {
        return context.fallback(key);
    }
    let mut refusal = None;
    for binding in named {
        if binding.contexts.contains(&context) {
            return Some(binding.action.clone());
        }
        refusal = refusal.or(binding.elsewhere);
    }
    match context.fallback(key) {
        Some(action) => Some(action),
        // Where the whole context refuses (a replay, the end of the flight) it says so;
        // elsewhere the key says why it does not act here.
        None => context.refusal().or(refusal).map(Action::Refuse),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tui::prompt::{Prompt as Line, PromptKind};

    fn press(key: Key) -> KeyEvent {
        match key {
            Key::Char(c) => KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE),
            Key::Ctrl(c) => KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL),
            Key::Code(code) => KeyEvent::new(code, KeyModifiers::NONE),
        }
    }

    /// An app standing in `context` (and whether its flight has ended).
    fn app_in(context: Context) -> (App, bool) {
        let mut app = App::default();
        match context {
            Context::Prompt => {
                // A line with text on both sides of the cursor, a history and a completion,
                // so that every edit has something to act on.
                let mut line = Line::new(PromptKind::Set);
                line.text = "control.a".into();
                line.cursor = 4;
                app.prompt = Some(line);
                app.set_history = vec!["control.a_alpha=8".into()];
                app.completions = vec!["control.a_alpha".into()];
            }
            Context::QuitQuestion => app.confirm_quit = true,
            Context::Help => app.help = true,
            Context::DeployCall => {
                app.paused = true;
                app.deploy_call = Some(0.0);
            }
            Context::Outcome => return (app, true),
            Context::Replay => app.replaying = true,
            Context::Paused => app.paused = true,
            Context::Flying => {}
        }
        (app, false)
    }

    /// Every key anybody could press: printable ASCII, Ctrl and a letter, the named keys.
    fn every_key() -> Vec<Key> {
        let mut keys: Vec<Key> = (' '..='~').map(Key::Char).collect();
        keys.extend(('a'..='z').map(Key::Ctrl));
        keys.extend(
            [
                KeyCode::Esc,
                KeyCode::Enter,
                KeyCode::Tab,
                KeyCode::Backspace,
                KeyCode::Delete,
                KeyCode::Left,
                KeyCode::Right,
                KeyCode::Up,
                KeyCode::Down,
                KeyCode::Home,
                KeyCode::End,
                KeyCode::PageUp,
                KeyCode::PageDown,
                KeyCode::F(1),
                KeyCode::F(5),
            ]
            .map(Key::Code),
        );
        keys
    }

    #[test]
    fn every_listed_key_is_handled_where_it_is_listed() {
        let sim = crate::tui::tests::sim();
        for binding in bindings() {
            for &context in binding.contexts {
                let (mut app, ended) = app_in(context);
                let action = action_for(press(binding.key), &app, ended);
                assert_eq!(action.as_ref(), Some(&binding.action), "{binding:?} in {context:?}");
                match binding.action {
                    // Newer comes back from an older line; Tab completes at the line's end.
                    Action::PromptEdit(Edit::Newer) => {
                        app.update(Action::PromptEdit(Edit::Older), &sim);
                    }
                    Action::PromptComplete => {
                        app.update(Action::PromptEdit(Edit::End), &sim);
                    }
                    // Up comes back from a page down, the log's newer pages from an older one.
                    Action::OutcomeUp => {
                        app.update(Action::OutcomeDown, &sim);
                    }
                    Action::LogNewer | Action::LogNewest => {
                        app.update(Action::LogOlder, &sim);
                    }
                    _ => {}
                }
                let before = app.clone();
                let effect = app.update(binding.action.clone(), &sim);
                assert!(
                    effect.is_some() || app != before,
                    "{:?} in {context:?} is listed but does nothing",
                    binding.key
                );
            }
        }
    }

    #[test]
    fn every_handled_key_is_listed() {
        // A key the table does not name acts only through its context's rule for other
        // keys (text in a prompt, cancel at the quit question, close the help).
        for context in Context::ALL {
            let (app, ended) = app_in(context);
            for key in every_key() {
                let listed = bindings().any(|b| b.key == key);
                let action = action_for(press(key), &app, ended);
                if !listed {
                    assert_eq!(
                        action,
                        context.fallback(key),
                        "{key:?} in {context:?} is handled but not listed"
                    );
                }
            }
        }
    }

    #[test]
    fn a_key_that_acts_elsewhere_says_why_it_does_not_act_here() {
        let (app, ended) = app_in(Context::Replay);
        assert_eq!(action_for(press(Key::Char('x')), &app, ended), Some(Action::Refuse(TAKE_OVER_FIRST)));
        let (app, ended) = app_in(Context::Flying);
        let step = action_for(press(Key::Char('.')), &app, ended);
        assert_eq!(step, Some(Action::Refuse("single step works while paused (Space)")));
        let (app, ended) = app_in(Context::Outcome);
        assert_eq!(action_for(press(Key::Char('f')), &app, ended), Some(Action::Refuse(FLIGHT_ENDED)));
        assert_eq!(action_for(press(Key::Char('t')), &app, ended), Some(Action::Refuse(FLIGHT_ENDED)));
    }

    #[test]
    fn the_required_keys_map_to_their_actions() {
        let (app, ended) = app_in(Context::Flying);
        let at = |key| action_for(press(key), &app, ended);
        assert_eq!(at(Key::Char(' ')), Some(Action::TogglePause));
        assert_eq!(at(Key::Char('+')), Some(Action::Faster));
        assert_eq!(at(Key::Char('f')), Some(Action::ToggleMethod));
        assert_eq!(at(Key::Char('q')), Some(Action::Quit));
        assert_eq!(at(Key::Ctrl('c')), Some(Action::Interrupt));
        assert_eq!(at(Key::Char('3')), Some(Action::Digit(3)));
        assert_eq!(at(Key::Code(KeyCode::F(5))), None);
    }

    #[test]
    fn a_prompt_takes_the_keys_as_text_and_the_quit_question_cancels_on_any_other_key() {
        let (app, ended) = app_in(Context::Prompt);
        assert_eq!(
            action_for(press(Key::Char('q')), &app, ended),
            Some(Action::PromptEdit(Edit::Insert('q')))
        );
        assert_eq!(action_for(press(Key::Code(KeyCode::Tab)), &app, ended), Some(Action::PromptComplete));
        assert_eq!(action_for(press(Key::Ctrl('c')), &app, ended), Some(Action::Interrupt));
        let (app, ended) = app_in(Context::QuitQuestion);
        assert_eq!(action_for(press(Key::Char('y')), &app, ended), Some(Action::Quit));
        assert_eq!(action_for(press(Key::Char('x')), &app, ended), Some(Action::Dismiss));
    }

    #[test]
    fn key_releases_are_ignored() {
        let mut key = press(Key::Char('q'));
        key.kind = KeyEventKind::Release;
        assert_eq!(action_for(key, &App::default(), false), None);
    }
}
