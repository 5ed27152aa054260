//! A full `bakry2022` descent (ideal jets, fixed 1 ms Euler, no output) through the
//! engine, against a hand-written tight loop of the same equations (no framework, no
//! allocation): the engine's overhead per step is the ratio of the two. Then the same
//! descent with pulse jets on both attitude models (docs/model.md section 13): the cost of
//! a rigid-body step against a paper-model step.
//!
//! cargo bench --bench engine

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use descent::session::Sim;
use descent_scenario::{Override, Scenario, load};

#[path = "support/tight_loop.rs"]
mod tight_loop;
use tight_loop::TightLoop;

fn scenario() -> Scenario {
    let overrides = [Override::parse("thrusters.mode=ideal").unwrap()];
    load("bakry2022", &overrides).unwrap()
}

fn descent_benchmarks(c: &mut Criterion) {
    let base = scenario();
    let mut probe = Sim::new(base.clone());
    probe.run(&mut ());
    let engine_steps = probe.counters().steps;
    let baseline = TightLoop::new();
    let (loop_steps, loop_alpha) = baseline.run();
    eprintln!(
        "engine: {engine_steps} steps, alpha at the end {:.6}; tight loop: {loop_steps} steps, alpha {loop_alpha:.6}",
        probe.state().alpha_rad
    );

    let mut group = c.benchmark_group("bakry2022_descent_ideal_fixed_1ms");
    group.sample_size(30);
    group.throughput(Throughput::Elements(engine_steps));
    group.bench_function("engine", |b| {
        b.iter(|| {
            let mut sim = Sim::new(black_box(base.clone()));
            sim.run(&mut ());
            black_box(sim.state().alpha_rad)
        })
    });
    group.throughput(Throughput::Elements(loop_steps));
    group.bench_function("tight_loop", |b| b.iter(|| black_box(baseline.run())));
    group.finish();
    report_ratio(&base, &baseline, engine_steps);
    attitude_models(c);
}

fn pulse_scenario(model: &str) -> Scenario {
    let overrides = [Override::parse(&format!("attitude.model={model}")).unwrap()];
    load("bakry2022", &overrides).unwrap()
}

fn fly(scenario: &Scenario) -> u64 {
    let mut sim = Sim::new(scenario.clone());
    sim.run(&mut ());
    black_box(sim.state().alpha_rad);
    sim.counters().steps
}

/// Pulse jets, fixed 1 ms: ns per step of each attitude model, from criterion and from
/// interleaved medians.
fn attitude_models(c: &mut Criterion) {
    let models = ["paper", "rigid_body"].map(|m| (m, pulse_scenario(m)));
    let mut group = c.benchmark_group("bakry2022_descent_pulse_fixed_1ms");
    group.sample_size(10);
    for (name, scenario) in &models {
        group.throughput(Throughput::Elements(fly(scenario)));
        group.bench_function(*name, |b| b.iter(|| fly(black_box(scenario))));
    }
    group.finish();
    let mut times = [Vec::new(), Vec::new()];
    let mut steps = [0; 2];
    for _ in 0..15 {
        for (i, (_, scenario)) in models.iter().enumerate() {
            let start = Instant::now();
            steps[i] = fly(scenario);
            times[i].push(start.elapsed().as_secs_f64());
        }
    }
    let ns = |i: usize| {
        let mut v = times[i].clone();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2] * 1e9 / steps[i] as f64
    };
    eprintln!(
        "interleaved medians, pulse jets: paper {:.1} ns/step, rigid_body {:.1} ns/step, ratio {:.2}x",
        ns(0),
        ns(1),
        ns(1) / ns(0)
    );
}

/// The ratio engine / tight loop from interleaved runs (medians of 41 each), which is less
/// sensitive than two separate criterion groups to a busy machine.
fn report_ratio(base: &Scenario, baseline: &TightLoop, steps: u64) {
    let time = |f: &mut dyn FnMut()| {
        let start = Instant::now();
        f();
        start.elapsed().as_secs_f64()
    };
    let (mut engine, mut tight) = (Vec::new(), Vec::new());
    for _ in 0..41 {
        engine.push(time(&mut || {
            let mut sim = Sim::new(base.clone());
            sim.run(&mut ());
            black_box(sim.state().alpha_rad);
        }));
        tight.push(time(&mut || {
            black_box(baseline.run());
        }));
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (e, t) = (median(&mut engine), median(&mut tight));
    let ns = |s: f64| s * 1e9 / steps as f64;
    eprintln!(
        "interleaved medians: engine {:.1} ns/step, tight loop {:.1} ns/step, ratio {:.2}x (goal <= 1.5x)",
        ns(e),
        ns(t),
        e / t
    );
}

criterion_group!(benches, descent_benchmarks);
criterion_main!(benches);
