//! Loading and flying a scenario with many `set` events: both must grow linearly with the
//! number of events (each `set` used to re-read the file and re-apply every earlier one).
//!
//! cargo bench --bench set_events

use std::time::Instant;

use descent::session::Sim;
use descent_scenario::{Origin, Source, from_source};

fn scenario_text(events: usize) -> String {
    let mut text = include_str!("../scenarios/bakry2022.toml").to_string();
    for i in 0..events {
        let time_s = 0.01 * (i + 1) as f64;
        let value = 4.0 + 0.001 * i as f64;
        text += &format!(
            "\n[[events]]\ntime_s = {time_s}\naction = \"set\"\nkey = \"control.a_alpha\"\nvalue = {value}\n"
        );
    }
    text
}

fn main() {
    println!("{:>7} {:>10} {:>10} {:>12}", "events", "load s", "fly s", "load ns/event");
    for events in [500, 1000, 2000, 4000] {
        let source = Source { origin: Origin::Builtin("bakry2022"), text: scenario_text(events) };
        let start = Instant::now();
        let scenario = from_source(source, &[]).expect("the scenario loads");
        let load_s = start.elapsed().as_secs_f64();
        let start = Instant::now();
        Sim::new(scenario).run(&mut ());
        let fly_s = start.elapsed().as_secs_f64();
        println!("{events:>7} {load_s:>10.4} {fly_s:>10.4} {:>12.0}", load_s * 1e9 / events as f64);
    }
}
