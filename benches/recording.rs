//! What a Rerun recording costs (issue: every run leaves an .rrd):
//! - the fixed cost of a recording: SDK start, static entries, flush and footer;
//! - the cost per logged sample, and the file size;
//! - recorded / unrecorded for a full `bakry2022` descent at fixed 0.01 ms steps (about
//!   15.6 million steps) logged at 100 Hz (goal: at most 1.2×), and logging every step.
//!
//! cargo bench --bench recording        (best of 3 wall-clock runs each; takes about a minute)

use std::time::Instant;

use descent::record::Recorder;
use descent::record::rerun::{RerunRecorder, RerunTarget};
use descent::scenario::{Override, Scenario, load};
use descent::sim::Sim;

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
            let target = RerunTarget { path: Some(path.to_path_buf()), connect_url: None, exclusive: false };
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

impl descent::sim::Observer for SampleCounter {
    fn sample(&mut self, _: &descent::sim::Sample) {
        self.0 += 1;
    }
}

fn best_of(n: usize, mut f: impl FnMut() -> (f64, u64, u64)) -> (f64, u64, u64) {
    (0..n).map(|_| f()).min_by(|a, b| a.0.total_cmp(&b.0)).unwrap()
}

fn main() {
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
