//! The hand-written tight loop of the `bakry2022` descent as a whole process, to time
//! against `descent sim` on the same steps:
//! `cargo run --release --example tight_loop [STEP_S]` (default 1e-4 s).

// The bench uses the 1 ms entry point; this example only the one with a given step.
#[allow(dead_code)]
#[path = "../benches/support/tight_loop.rs"]
mod tight_loop;

fn main() {
    let step_s = std::env::args().nth(1).and_then(|a| a.parse::<f64>().ok()).unwrap_or(1e-4);
    let (steps, alpha) = tight_loop::TightLoop::new().run_with_step(step_s);
    println!("{steps} steps, alpha at the end {alpha}");
}
