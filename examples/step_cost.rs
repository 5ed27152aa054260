//! Quick measurement of the engine's cost per step on the `bakry2022` descent (ideal jets,
//! fixed 1 ms Euler, no output): `cargo run --release --example step_cost [SET ...]`.
//! The criterion bench (`cargo bench --bench engine`) is the reference measurement.

use std::time::Instant;

use descent::session::Sim;
use descent_scenario::{Override, load};

fn main() {
    let mut sets = vec!["thrusters.mode=ideal".to_string()];
    sets.extend(std::env::args().skip(1));
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).expect("KEY=VALUE")).collect();
    let scenario = load("bakry2022", &overrides).expect("scenario");
    let mut best = f64::INFINITY;
    for _ in 0..40 {
        let mut sim = Sim::new(scenario.clone());
        let start = Instant::now();
        sim.run(&mut ());
        let ns = start.elapsed().as_nanos() as f64 / sim.counters().steps as f64;
        best = best.min(ns);
    }
    println!("best of 40 runs: {best:.1} ns per step ({})", sets.join(" "));
    println!("physics only (rates + Euler): {:.1} ns per step", physics_only(&scenario));
}

#[allow(dead_code)]
fn physics_only(scenario: &descent_scenario::Scenario) -> f64 {
    use descent_core::integrate::OdeState;
    let c = &scenario.config;
    let physics = descent_core::motion::Physics::new(&c.model, &c.thrusters, &c.control, c.control.mode);
    let mut best = f64::INFINITY;
    for _ in 0..40 {
        let mut x = c.entry;
        let mut steps = 0u64;
        let start = Instant::now();
        while x.altitude_m > 10_000.0 {
            let f = physics.rates(&x);
            x = x.add_scaled(&f, 1e-3);
            steps += 1;
        }
        best = best.min(start.elapsed().as_nanos() as f64 / steps as f64);
        std::hint::black_box(x);
    }
    best
}
