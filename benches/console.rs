//! Frame render time of the console at 160×48 (ratatui drawing into a buffer, the part
//! that runs every frame on the UI thread; the terminal's own output is not included), and
//! the time a rewind near the end of a whole flight takes (the flight re-flown from its
//! start to 10 s before deploy, with the console's history as its view).
//!
//! cargo bench --bench console

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use descent::session::Sim;
use descent::tui::app::{App, Window};
use descent::tui::history::History;
use descent::tui::view::{self, Pace, Screen, Theme};
use descent_scenario::load;
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn frame_benchmarks(c: &mut Criterion) {
    let mut group = c.benchmark_group("console_frame_160x48");
    for (name, until_s, window) in
        [("t60_last60s", 60.0, Window::Last(60)), ("deployed_whole_flight", f64::INFINITY, Window::Whole)]
    {
        let mut sim = Sim::new(load("bakry2022", &[]).unwrap());
        let mut flight = History::default();
        if until_s.is_finite() {
            sim.advance_to(descent_core::integrate::ticks(until_s), &mut flight);
        } else {
            sim.run(&mut flight);
        }
        let app = App { window, ..App::default() };
        let mut terminal = Terminal::new(TestBackend::new(160, 48)).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| {
                let screen = Screen {
                    app: &app,
                    sim: &sim,
                    flight: &flight,
                    recording: "recordings/bench.rrd",
                    pace: Pace {
                        warp: "x1".into(),
                        reading: descent::tui::pacer::PaceReading::Margin(400.0),
                    },
                    theme: Theme { color: true },
                    debrief: None,
                    law: None,
                    deploy_call_left_s: None,
                    drill: false,
                };
                terminal.draw(|frame| view::draw(frame, black_box(&screen))).unwrap();
            })
        });
    }
    group.finish();
}

fn rewind_benchmark(c: &mut Criterion) {
    use descent::session::{Flight, Interrupt};
    let mut flight = Flight::new(load("bakry2022", &[]).unwrap(), History::default(), Vec::new());
    flight.run_to_end(&Interrupt::never()).unwrap();
    let back_to_ns = flight.sim().t_ns() - descent_core::integrate::ticks(10.0);
    let mut group = c.benchmark_group("console_rewind");
    group.sample_size(20);
    group.bench_function("whole_flight_back_10s", |b| {
        b.iter(|| flight.rewind(black_box(back_to_ns), History::default()).unwrap())
    });
    group.finish();
}

criterion_group!(benches, frame_benchmarks, rewind_benchmark);
criterion_main!(benches);
