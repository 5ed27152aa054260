//! Whole screens from a fixed simulation state (no wall clock), as insta snapshots at
//! 80×24 and 160×48, and the console's replay guarantee driven through the App.

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::style::Color;

use super::app::{Action, App, Effect, Window};
use super::history::History;
use super::view::{self, Pace, Screen, Theme};
use crate::integrate::ticks;
use crate::scenario::{Override, load};
use crate::sim::Sim;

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
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    let pace = Pace { warp: "x10".into(), behind: false, margin: Some(42.0) };
    let screen =
        Screen { app, sim, flight, recording: "recordings/bakry2022-TEST.rrd", pace, theme, debrief: None };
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
    let stuck = crate::sim::Command::SetJetFault {
        jet: crate::control::JetId::TransversePlus,
        fault: crate::control::JetFault::StuckOn,
    };
    sim.apply(stuck, &mut flight).unwrap();
    for (width, height) in [(80, 24), (160, 48)] {
        let terminal = render(width, height, &App::default(), &sim, &flight, COLOR);
        let text: String = terminal.backend().buffer().content().iter().map(|c| c.symbol()).collect();
        assert!(text.contains("transverse+ STCK"), "at {width}x{height}");
    }
}
