//! Whole screens from a fixed simulation state (no wall clock), as insta snapshots at
//! 80×24 and 160×48, and the console's replay guarantee driven through the App.

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::style::Color;

use super::app::{Action, App, Effect, Window};
use super::history::History;
use super::view::{self, Pace, Screen, Theme};
use crate::session::Sim;
use descent_core::integrate::ticks;
use descent_scenario::{Override, load};

/// The paper's case at entry, for the console's pure tests.
pub fn sim() -> Sim {
    Sim::new(load("bakry2022", &[]).unwrap())
}

fn flown_to(seconds: f64, sets: &[&str]) -> (Sim, History) {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let mut sim = Sim::new(load("bakry2022", &overrides).unwrap());
    let mut flight = History::default();
    sim.advance_to(ticks(seconds), &mut flight);
    (sim, flight)
}

fn render(
    width: u16,
    height: u16,
    app: &App,
    sim: &Sim,
    flight: &History,
    theme: Theme,
) -> Terminal<TestBackend> {
    render_with(width, height, app, sim, flight, theme, None, None)
}

/// As `render`, with the question's seconds left and a debrief in the outcome panel.
#[allow(clippy::too_many_arguments)]
fn render_with(
    width: u16,
    height: u16,
    app: &App,
    sim: &Sim,
    flight: &History,
    theme: Theme,
    deploy_call_left_s: Option<f64>,
    debrief: Option<&crate::session::Debrief>,
) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    let pace = Pace { warp: "x10".into(), reading: super::pacer::PaceReading::Margin(42.0) };
    let screen = Screen {
        app,
        sim,
        flight,
        recording: "recordings/bakry2022-TEST.rrd",
        pace,
        theme,
        debrief,
        law: None,
        deploy_call_left_s,
        drill: false,
    };
    terminal.draw(|frame| view::draw(frame, &screen)).unwrap();
    terminal
}

const COLOR: Theme = Theme { color: true };

#[test]
fn running_at_80x24() {
    let (sim, flight) = flown_to(60.0, &[]);
    insta::assert_snapshot!(render(80, 24, &App::default(), &sim, &flight, COLOR).backend());
}

#[test]
fn running_at_160x48() {
    let (sim, flight) = flown_to(60.0, &[]);
    insta::assert_snapshot!(render(160, 48, &App::default(), &sim, &flight, COLOR).backend());
}

#[test]
fn paused_with_a_failed_jet_and_the_whole_flight_at_160x48() {
    let (mut sim, mut flight) = flown_to(30.0, &[]);
    let mut app = App { paused: true, window: Window::Whole, ..App::default() };
    app.update(Action::NextJet, &sim);
    let Some(Effect::Sim(command)) = app.update(Action::FailJet, &sim) else { panic!("a command") };
    sim.apply(command, &mut flight).unwrap();
    sim.advance_to(ticks(45.0), &mut flight);
    insta::assert_snapshot!(render(160, 48, &app, &sim, &flight, COLOR).backend());
}

#[test]
fn help_overlay_at_80x24() {
    let (sim, flight) = flown_to(5.0, &[]);
    let app = App { help: true, ..App::default() };
    insta::assert_snapshot!(render(80, 24, &app, &sim, &flight, COLOR).backend());
}

#[test]
fn outcome_at_deploy_at_160x48() {
    let (mut sim, mut flight) = flown_to(0.0, &[]);
    sim.run(&mut flight);
    insta::assert_snapshot!(render(160, 48, &App::default(), &sim, &flight, COLOR).backend());
}

#[test]
fn no_color_draws_no_colours() {
    let (sim, flight) = flown_to(20.0, &[]);
    let plain = render(80, 24, &App::default(), &sim, &flight, Theme { color: false });
    let coloured = render(80, 24, &App::default(), &sim, &flight, COLOR);
    let uses_colour = |t: &Terminal<TestBackend>| {
        t.backend().buffer().content().iter().any(|cell| cell.fg != Color::Reset || cell.bg != Color::Reset)
    };
    assert!(uses_colour(&coloured));
    assert!(!uses_colour(&plain), "NO_COLOR: no cell has a colour");
}

#[test]
fn small_and_odd_sizes_draw_without_panicking() {
    let (sim, flight) = flown_to(10.0, &[]);
    for (w, h) in [(80, 24), (81, 25), (100, 30), (60, 15), (20, 8), (1, 1), (300, 90)] {
        render(w, h, &App::default(), &sim, &flight, COLOR);
        render(w, h, &App { help: true, ..App::default() }, &sim, &flight, COLOR);
    }
}

#[test]
fn a_stuck_transverse_jet_reads_apart_from_its_name() {
    let (mut sim, mut flight) = flown_to(5.0, &[]);
    let stuck = descent_core::sim::Command::SetJetFault {
        jet: descent_core::control::JetId::TransversePlus,
        fault: descent_core::control::JetFault::StuckOn,
    };
    sim.apply(stuck, &mut flight).unwrap();
    for (width, height) in [(80, 24), (160, 48)] {
        let terminal = render(width, height, &App::default(), &sim, &flight, COLOR);
        let text: String = terminal.backend().buffer().content().iter().map(|c| c.symbol()).collect();
        assert!(text.contains("transverse+ STCK"), "at {width}x{height}");
    }
}

fn screen_text(terminal: &Terminal<TestBackend>) -> Vec<String> {
    let buffer = terminal.backend().buffer();
    let width = buffer.area.width as usize;
    let symbols: Vec<&str> = buffer.content().iter().map(|c| c.symbol()).collect();
    symbols.chunks(width).map(|row| row.concat()).collect()
}

#[test]
fn a_replay_waiting_for_t_at_120x40() {
    let (sim, flight) = flown_to(40.0, &[]);
    let mut app = App { replaying: true, window: Window::Last(30), ..App::default() };
    let x = ratatui::crossterm::event::KeyEvent::from(ratatui::crossterm::event::KeyCode::Char('x'));
    let refused = super::keys::action_for(x, &app, false).expect("x is a key");
    app.update(refused, &sim);
    insta::assert_snapshot!(render(120, 40, &app, &sim, &flight, COLOR).backend());
}

#[test]
fn the_quit_question_and_a_mark_at_120x40() {
    let (mut sim, mut flight) = flown_to(20.0, &[]);
    sim.apply(descent_core::sim::Command::Mark { note: "gust".into() }, &mut flight).unwrap();
    sim.advance_to(ticks(30.0), &mut flight);
    assert_eq!(flight.ticks.len(), 1, "the mark is kept for the charts");
    let mut app = App::default();
    app.update(Action::Quit, &sim);
    insta::assert_snapshot!(render(120, 40, &app, &sim, &flight, COLOR).backend());
}

#[test]
fn state_time_help_and_quit_stay_visible_at_every_width() {
    let (sim, flight) = flown_to(30.0, &[]);
    for replaying in [false, true] {
        let app = App { replaying, ..App::default() };
        for width in (80..=160).step_by(3) {
            let lines = screen_text(&render(width, 24, &app, &sim, &flight, COLOR));
            assert!(lines[0].contains("RUNNING") && lines[0].contains("t 30.000 s"), "{width}: {}", lines[0]);
            assert_eq!(lines[0].contains("REPLAY"), replaying, "{width}: {}", lines[0]);
            assert!(lines[23].contains("? help  q quit"), "{width}: {}", lines[23]);
        }
    }
    let mut app = App::default();
    app.say("x".repeat(300));
    let lines = screen_text(&render(100, 30, &app, &sim, &flight, COLOR));
    assert!(lines[29].contains("? help  q quit") && lines[29].contains("..."), "{}", lines[29]);
}

#[test]
fn below_80x24_the_console_says_it_is_too_small() {
    let (sim, flight) = flown_to(1.0, &[]);
    for (width, height) in [(79, 24), (80, 23), (40, 10), (30, 10)] {
        let text = screen_text(&render(width, height, &App::default(), &sim, &flight, COLOR)).concat();
        // Wrapped at spaces: every word is there, in order.
        let words: Vec<String> = text.split_whitespace().map(str::to_string).collect();
        let expected =
            format!("terminal too small: {width}x{height}, need 80x24; the flight is paused until then");
        let wanted: Vec<&str> = expected.split_whitespace().collect();
        assert_eq!(words, wanted, "{width}x{height}: the whole message, wrapped: {text}");
    }
}

#[test]
fn the_help_fits_24_rows_whole() {
    let (sim, flight) = flown_to(1.0, &[]);
    let app = App { help: true, ..App::default() };
    let text = screen_text(&render(80, 24, &app, &sim, &flight, COLOR)).concat();
    for row in super::keys::KEY_TABLE {
        assert!(text.contains(row.help), "{} is cut off the help", row.keys);
    }
}

#[test]
fn the_deploy_question_takes_the_key_line_and_only_g_and_n_answer_it() {
    let (sim, flight) = flown_to(5.0, &[]);
    let app = App { paused: true, deploy_call: Some(0.0), ..App::default() };
    let screen = render_with(80, 24, &app, &sim, &flight, COLOR, Some(24.6), None);
    let footer: String = (0..80).map(|x| screen.backend().buffer()[(x, 23)].symbol().to_string()).collect();
    assert!(footer.starts_with(" DEPLOY: go / no-go?   g go   n no-go   (25 s left"), "{footer}");
    use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    let key = |c: char| KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE);
    let action = |app: &App, c: char| super::keys::action_for(key(c), app, false);
    assert_eq!(action(&app, 'g'), Some(Action::Call(descent_core::sim::Call::Go)));
    assert_eq!(action(&app, 'n'), Some(Action::Call(descent_core::sim::Call::NoGo)));
    assert_eq!(action(&app, 'a'), Some(Action::Acknowledge), "alarms can be acknowledged while asked");
    assert_eq!(action(&app, ' '), Some(Action::Refuse(super::keys::CALL_FIRST)));
    let flying = App::default();
    let Some(Action::Refuse(why)) = action(&flying, 'g') else { panic!("g refuses when nothing is asked") };
    assert!(why.contains("when the flight asks"), "{why}");
    assert!(matches!(action(&flying, 'n'), Some(Action::Refuse(_))));
}

/// The text of a screen, row by row.
fn rows(terminal: &Terminal<TestBackend>) -> Vec<String> {
    let buffer = terminal.backend().buffer();
    (0..buffer.area.height)
        .map(|y| (0..buffer.area.width).map(|x| buffer[(x, y)].symbol().to_string()).collect())
        .collect()
}

#[test]
fn at_80x24_the_outcome_scrolls_to_its_score_and_esc_hides_it() {
    let scenario = load("bakry2022", &[]).unwrap();
    let mut sim = Sim::new(scenario.clone());
    let mut flight = History::default();
    sim.run(&mut flight);
    let debrief = crate::session::Debrief::of(&scenario, &sim);
    let mut app = App::default();
    let draw = |app: &App| rows(&render_with(80, 24, app, &sim, &flight, COLOR, None, Some(&debrief)));
    let top = draw(&app);
    let title = top.iter().find(|r| r.contains("outcome (rows 1-")).expect("a title that says it scrolls");
    assert!(title.contains("more below"), "{title}");
    assert!(top.iter().any(|r| r.contains("PgUp/PgDn scroll   Esc hides")), "{}", top.join("\n"));
    assert!(!top.iter().any(|r| r.contains("score ")), "the score is below the fold at first");
    let screen_of = |app: &App| {
        let pace = Pace { warp: "x10".into(), reading: super::pacer::PaceReading::Margin(42.0) };
        let screen = Screen {
            app,
            sim: &sim,
            flight: &flight,
            recording: "",
            pace,
            theme: COLOR,
            debrief: Some(&debrief),
            law: None,
            deploy_call_left_s: None,
            drill: false,
        };
        view::outcome_overflow_rows(&screen, ratatui::layout::Rect::new(0, 0, 80, 24))
    };
    for _ in 0..10 {
        app.update(Action::OutcomeDown, &sim);
        let overflow = screen_of(&app);
        app.clamp_outcome_scroll(overflow);
    }
    assert!(app.outcome_scroll > 0 && app.outcome_scroll == screen_of(&app), "clamped to the overflow");
    let bottom = draw(&app);
    assert!(
        bottom.iter().any(|r| r.contains(&format!("score {} / 100", debrief.score.score))),
        "{}",
        bottom.join("\n")
    );
    assert!(bottom.iter().any(|r| r.contains("; 0 more below)")), "{}", bottom.join("\n"));
    app.update(Action::OutcomeUp, &sim);
    assert_ne!(draw(&app), bottom, "back up a page");
    app.update(Action::ToggleOutcome, &sim);
    let hidden = draw(&app);
    assert!(!hidden.iter().any(|r| r.contains("outcome")), "{}", hidden.join("\n"));
    assert!(hidden.iter().any(|r| r.contains("altitude km")), "the charts show");
    app.update(Action::ToggleOutcome, &sim);
    assert!(draw(&app).iter().any(|r| r.contains("outcome (rows")));
    let roomy = rows(&render_with(160, 48, &App::default(), &sim, &flight, COLOR, None, Some(&debrief)));
    assert!(roomy.iter().any(|r| r.contains("┌outcome─")), "{}", roomy.join("\n"));
    assert!(roomy.iter().any(|r| r.contains("score ")), "it all fits at 160x48");
}

#[test]
fn the_header_names_the_scenario_first_and_control_off_shows_no_law_parameter() {
    let (mut sim, flight) = flown_to(5.0, &[]);
    let narrow = screen_text(&render(80, 24, &App::default(), &sim, &flight, COLOR)).concat();
    assert!(narrow.contains(" bakry2022 ") && !narrow.contains(" descent "), "{narrow}");
    sim.apply(descent_core::sim::Command::SetControl(descent_core::control::ControlMode::Off), &mut ())
        .unwrap();
    let wide = screen_text(&render(160, 48, &App::default(), &sim, &flight, COLOR)).concat();
    assert!(wide.contains("| control off |"), "{wide}");
    assert!(!wide.contains("control off a_alpha"), "{wide}");
}

#[test]
fn a_long_prompt_scrolls_sideways_and_keeps_its_cursor_on_screen() {
    let (sim, flight) = flown_to(1.0, &[]);
    let mut app = App::default();
    app.update(Action::OpenMark, &sim);
    let note: String = (0..150).map(|i| char::from(b'a' + (i % 26) as u8)).collect();
    for c in note.chars() {
        app.update(Action::PromptEdit(super::prompt::Edit::Insert(c)), &sim);
    }
    let screen = render(80, 24, &app, &sim, &flight, COLOR);
    let footer: String = (0..80).map(|x| screen.backend().buffer()[(x, 23)].symbol().to_string()).collect();
    assert!(footer.starts_with(" mark note: "), "{footer}");
    let tail: String = note.chars().skip(150 - 20).collect();
    assert!(footer.contains(&tail), "the end of the line, where the cursor is, shows: {footer}");
    let reversed = |x: u16| {
        screen.backend().buffer()[(x, 23)].style().add_modifier.contains(ratatui::style::Modifier::REVERSED)
    };
    let cursor = (0..80).find(|x| reversed(*x)).expect("the cursor on the line");
    assert!(cursor >= 75, "the cursor at the line's end, on screen: column {cursor}");
}

#[test]
fn the_timeline_shows_the_past_a_line_at_now_and_what_is_ahead() {
    let mut sim = Sim::new(load("bakry2022-jet-failure", &[]).unwrap());
    let mut flight = History::default();
    sim.advance_to(ticks(20.0), &mut flight);
    sim.apply(descent_core::sim::Command::Mark { note: "gust".into() }, &mut flight).unwrap();
    let app = App { timeline: true, ..App::default() };
    let text = screen_text(&render(120, 40, &app, &sim, &flight, COLOR)).join("\n");
    let (now, mark, fault) = (
        text.find("-- now --").unwrap(),
        text.find("mark: gust").unwrap(),
        text.find("roll- fails off").unwrap(),
    );
    assert!(mark < now && now < fault, "the past above now, the scheduled failure below:\n{text}");
    assert!(text.contains("timeline: ") && text.contains("scheduled (any key closes)"), "{text}");
    let narrow = screen_text(&render(80, 24, &app, &sim, &flight, COLOR)).join("\n");
    assert!(narrow.contains("-- now --"), "{narrow}");
    let mut closing = app.clone();
    assert_eq!(closing.update(Action::Quit, &sim), None, "any key closes it and does nothing else");
    assert!(!closing.timeline && !closing.quitting);
}
