//! What a Rerun recording costs (issue: every run leaves an .rrd):
//! - the fixed cost of a recording: SDK start, static entries, flush and footer;
//! - the cost per logged sample, and the file size;
//! - recorded / unrecorded for a full `bakry2022` descent at fixed 0.01 ms steps (about
//!   15.6 million steps) logged at 100 Hz (goal: at most 1.2×), and logging every step.
//!
//! - a console rewind at the end of a whole flight (back 10 s): the recorder's part (the
//!   recording written again) alone, and the whole rewind (re-flight included) with and
//!   without the recorder, at the scenario's output rate (0.1 s) and at 0.01 s (about 16k
//!   samples); the console's budget is one frame at x1, 50 ms.
//!
//! cargo bench --bench recording        (best of 3 wall-clock runs each; takes about a minute)
//! cargo bench --bench recording -- rewind     (the rewinds only)

use std::time::Instant;

use descent::session::Sim;
use descent_record::Recorder;
use descent_record::rerun::{RerunRecorder, RerunTarget};
use descent_scenario::{Override, Scenario, load};

fn scenario(sets: &[&str]) -> Scenario {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    load("bakry2022", &overrides).unwrap()
}

/// One run; returns (seconds, samples emitted, file bytes).
fn fly(scenario: &Scenario, record_to: Option<&std::path::Path>) -> (f64, u64, u64) {
    let start = Instant::now();
    let mut sim = Sim::new(scenario.clone());
    let mut counter = SampleCounter(0);
    match record_to {
        None => {
            sim.run(&mut counter);
        }
        Some(path) => {
            let target = RerunTarget {
                path: Some(path.to_path_buf()),
                connect_url: None,
                exclusive: false,
                rewindable: false,
            };
            let mut recorder = RerunRecorder::start(scenario, &target).unwrap();
            sim.run(&mut (&mut counter, &mut recorder));
            recorder.finish(&sim.summary()).unwrap();
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let bytes = record_to.and_then(|p| std::fs::metadata(p).ok()).map_or(0, |m| m.len());
    (elapsed, counter.0, bytes)
}

/// Counts samples (costs nothing measurable next to the run).
struct SampleCounter(u64);

impl descent_core::sim::Observer for SampleCounter {
    fn sample(&mut self, _: &descent_core::sim::Sample) {
        self.0 += 1;
    }
}

fn best_of(n: usize, mut f: impl FnMut() -> (f64, u64, u64)) -> (f64, u64, u64) {
    (0..n).map(|_| f()).min_by(|a, b| a.0.total_cmp(&b.0)).unwrap()
}

fn main() {
    if std::env::args().any(|a| a == "rewind") {
        rewinds();
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bench.rrd");

    // Fixed cost: a run that ends after one step, recorded vs not.
    let tiny = scenario(&["end.max_time_s=0.001"]);
    let (tiny_plain, _, _) = best_of(5, || fly(&tiny, None));
    let (tiny_recorded, _, tiny_bytes) = best_of(5, || fly(&tiny, Some(&file)));
    println!(
        "fixed cost of a recording (start, static entries, layout, flush, footer): {:.1} ms, {} bytes",
        (tiny_recorded - tiny_plain) * 1e3,
        tiny_bytes
    );

    // Every step at 1 ms: the cost per logged sample.
    let every = scenario(&["output.sample_every_s=0"]);
    let (plain, _, _) = best_of(3, || fly(&every, None));
    let (recorded, samples, bytes) = best_of(3, || fly(&every, Some(&file)));
    let per_sample_us = (recorded - plain - (tiny_recorded - tiny_plain)) / samples as f64 * 1e6;
    println!(
        "every step, h = 1 ms: {samples} samples, unrecorded {plain:.3} s, recorded {recorded:.3} s \
         ({:.2}x), {per_sample_us:.2} us per sample, {:.1} MB ({:.0} bytes per sample)",
        recorded / plain,
        bytes as f64 / 1e6,
        bytes as f64 / samples as f64
    );

    // The goal: h = 0.01 ms, logged at 100 Hz.
    let fine = scenario(&["integrator.step_s=1e-5", "output.sample_every_s=0.01"]);
    let (plain, _, _) = best_of(3, || fly(&fine, None));
    let (recorded, samples, bytes) = best_of(3, || fly(&fine, Some(&file)));
    println!(
        "h = 0.01 ms, logged at 100 Hz: {samples} samples, unrecorded {plain:.3} s, recorded {recorded:.3} s, \
         ratio {:.3}x (goal <= 1.2x), {:.1} MB",
        recorded / plain,
        bytes as f64 / 1e6
    );
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// A whole flight recorded to `path`, flown to its end: its recorder and summary.
fn recorded_flight(
    scenario: &Scenario,
    path: &std::path::Path,
) -> (Box<dyn Recorder>, descent_core::sim::Summary) {
    let target =
        RerunTarget { path: Some(path.to_path_buf()), connect_url: None, exclusive: false, rewindable: true };
    let mut recorder: Box<dyn Recorder> = Box::new(RerunRecorder::start(scenario, &target).unwrap());
    let mut sim = Sim::new(scenario.clone());
    sim.run(&mut recorder);
    (recorder, sim.summary())
}

/// The rewind's times at the end of `scenario`'s flight: (from, to) in ns.
fn end_and_back(scenario: &Scenario) -> (i64, i64) {
    let mut sim = Sim::new(scenario.clone());
    sim.run(&mut ());
    (sim.t_ns(), sim.t_ns() - descent_core::integrate::ticks(10.0))
}

/// The console's rewind, `Flight::rewind` with the console's history as the view, median
/// of `n`: each time the flight flies on to its end first (a new 10 s branch each time).
fn console_rewinds(scenario: &Scenario, recorders: impl Fn() -> Vec<Box<dyn Recorder>>, n: usize) -> f64 {
    use descent::session::{Flight, Interrupt};
    use descent::tui::history::History;
    let mut flight = Flight::new(scenario.clone(), History::default(), recorders());
    let never = Interrupt::never();
    let times = (0..n)
        .map(|_| {
            flight.run_to_end(&never).unwrap();
            let back_to_ns = flight.sim().t_ns() - descent_core::integrate::ticks(10.0);
            let start = Instant::now();
            flight.rewind(back_to_ns, History::default()).unwrap();
            start.elapsed().as_secs_f64()
        })
        .collect();
    flight.finish();
    median(times)
}

fn rewinds() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("rewind.rrd");
    for (label, sets) in
        [("output every 0.1 s", vec![]), ("output every 0.01 s", vec!["output.sample_every_s=0.01"])]
    {
        let scenario = scenario(&sets);
        let (from_ns, to_ns) = end_and_back(&scenario);
        let (alone, in_place): (Vec<f64>, Vec<f64>) = (0..5)
            .map(|_| {
                let (mut recorder, summary) = recorded_flight(&scenario, &file);
                let start = Instant::now();
                recorder.rewind(1, from_ns, to_ns);
                let took = start.elapsed().as_secs_f64();
                assert!(recorder.error().is_none(), "{:?}", recorder.error());
                // The end waits for the rewritten file to be in place (and writes the footer).
                recorder.finish(&summary).unwrap();
                (took, start.elapsed().as_secs_f64())
            })
            .unzip();
        let bytes = std::fs::metadata(&file).map_or(0, |m| m.len());
        let recorded = console_rewinds(
            &scenario,
            || {
                let target = RerunTarget {
                    path: Some(file.clone()),
                    connect_url: None,
                    exclusive: false,
                    rewindable: true,
                };
                vec![Box::new(RerunRecorder::start(&scenario, &target).unwrap()) as Box<dyn Recorder>]
            },
            9,
        );
        let plain = console_rewinds(&scenario, Vec::new, 9);
        println!(
            "rewind at the end of a whole flight, {label}: the recorder's part {:.1} ms (median of 5; the \
             rewritten file, {:.2} MB, in place and finished {:.1} ms after the rewind began); the console's \
             whole rewind {:.1} ms recorded, {:.1} ms unrecorded (medians of 9); budget 50 ms",
            median(alone) * 1e3,
            bytes as f64 / 1e6,
            median(in_place) * 1e3,
            recorded * 1e3,
            plain * 1e3
        );
    }
}
