//! A `set` during a flight, by a scenario event or the operator, checked by the scenario's
//! rules. One that takes effect exactly on a control-period start (docs/model.md section 7,
//! "Order of things at one instant"): the sample due at that instant is taken, with the
//! environment refreshed after the set, and a new period starts the grid from there.

use descent_core::config::SetValue;
use descent_core::control::{Channel, ControlMode, Polarity};
use descent_core::integrate::{seconds, ticks};
use descent_core::sim::{AnySim, Command, Firing, MemoryRecorder};
use descent_scenario::{KeyPath, Override, Scenario, load};

type Sim = AnySim<Scenario>;

fn scenario(sets: &[&str]) -> Scenario {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    load("bakry2022", &overrides).unwrap()
}

/// An event list of one `set` of `key` to `value` at `time_s`.
fn set_event(time_s: f64, key: &str, value: &str) -> String {
    format!("events=[{{time_s = {time_s}, action = \"set\", key = \"{key}\", value = {value}}}]")
}

fn fly(sets: &[&str]) -> (Sim, MemoryRecorder) {
    let mut sim = Sim::new(scenario(sets));
    let mut memory = MemoryRecorder::default();
    sim.run(&mut memory);
    (sim, memory)
}

fn roll_firings(memory: &MemoryRecorder) -> Vec<&Firing> {
    memory.firings.iter().filter(|f| f.jet.channel() == Channel::Roll).collect()
}

/// What the jets delivered on each channel equals what the modulator booked as fired: no
/// pulse was cut short or stretched by the next period's plan.
fn assert_ledger_balances(sim: &Sim) {
    let thrusters = sim.config().thrusters;
    for channel in Channel::ALL {
        let ledger = &sim.pulse_channels()[channel.index()];
        let on = |polarity| seconds(sim.jets().get(channel.jet(polarity)).on_ns);
        let delivered = (on(Polarity::Plus) - on(Polarity::Minus)) * thrusters.pair(channel).authority_n_m();
        assert!((delivered - ledger.fired_n_m_s).abs() < 1e-9, "{channel:?}: {delivered} vs {ledger:?}");
    }
}

#[test]
fn the_roll_jets_fire_every_period_early_in_the_flight() {
    // The premise of the tests below: at entry the roll demand needs a pulse every period.
    let (_, memory) = fly(&["end.max_time_s=3"]);
    let starts: Vec<i64> = roll_firings(&memory).iter().map(|f| f.t_ns).collect();
    let grid: Vec<i64> = (0..12).map(|k| k * ticks(0.25)).collect();
    assert_eq!(starts, grid);
}

#[test]
fn a_new_period_set_on_a_period_start_keeps_the_sample_of_that_instant() {
    let event = set_event(2.0, "control.period_s", "0.125");
    let (sim, memory) = fly(&["end.max_time_s=3", &event]);
    let firings = roll_firings(&memory);
    let at_event = firings.iter().find(|f| f.t_ns == ticks(2.0));
    let at_event = at_event.expect("the law is sampled at the instant of the set");
    assert!(at_event.duration_ns.unwrap() <= ticks(0.125), "planned for the new period: {at_event:?}");
    let starts: Vec<i64> = firings.iter().map(|f| f.t_ns).filter(|&t| t >= ticks(2.0)).collect();
    let new_grid: Vec<i64> = (0..8).map(|k| ticks(2.0) + k * ticks(0.125)).collect();
    assert_eq!(starts, new_grid, "then every 0.125 s from the set on");
    assert_ledger_balances(&sim);
}

#[test]
fn a_new_period_off_its_own_grid_first_runs_to_the_next_point_of_that_grid() {
    // 2.0 s is not a multiple of 0.3 s: the period starting at 2.0 s ends at 2.1 s, and the
    // pulses planned at 2.0 s fit in it.
    let event = set_event(2.0, "control.period_s", "0.3");
    let (sim, memory) = fly(&["end.max_time_s=3", &event]);
    let firings = roll_firings(&memory);
    let at_event = firings.iter().find(|f| f.t_ns == ticks(2.0)).expect("a sample at the set");
    assert!(at_event.duration_ns.unwrap() <= ticks(0.1), "{at_event:?}");
    let starts: Vec<i64> = firings.iter().map(|f| f.t_ns).filter(|&t| t >= ticks(2.0)).collect();
    assert_eq!(starts, [ticks(2.0), ticks(2.1), ticks(2.4), ticks(2.7)]);
    assert_ledger_balances(&sim);
}

#[test]
fn a_new_period_set_between_period_starts_takes_effect_at_the_next_point_of_its_grid() {
    let event = set_event(2.1, "control.period_s", "0.125");
    let (_, memory) = fly(&["end.max_time_s=3", &event]);
    let starts: Vec<i64> =
        roll_firings(&memory).iter().map(|f| f.t_ns).filter(|&t| t >= ticks(2.0)).collect();
    assert_eq!(starts[..3], [ticks(2.0), ticks(2.125), ticks(2.25)]);
}

#[test]
fn the_law_sampled_on_a_period_start_sees_the_environment_after_a_set() {
    // A new transverse inertia changes the precession frequency ω, and the transverse demand
    // is −2·I·ω·ε·u_α: the law must use the new I with the new ω.
    for key in ["vehicle.inertia_transverse_kg_m2", "aero.mz10"] {
        let value = if key == "aero.mz10" { "-0.002" } else { "400.0" };
        let event = set_event(2.0, key, value);
        let mut sim = Sim::new(scenario(&["end.max_time_s=3", &event]));
        sim.advance_to(ticks(2.0), &mut ());
        assert_eq!(sim.t_ns(), ticks(2.0));
        let after = *sim.environment();
        let before = scenario(&[]).config.model.environment(sim.state());
        assert_ne!(before.precession_rad_s, after.precession_rad_s, "{key}: the set changes omega");
        assert_eq!(after, sim.physics().model.environment(sim.state()));
        let commanded = sim.sample_now().commanded;
        assert_eq!(commanded, sim.physics().demand(sim.state(), &after), "{key}");
    }
}

#[test]
fn a_law_with_memory_is_sampled_once_at_the_instant_of_a_new_period() {
    let event = set_event(2.0, "control.period_s", "0.125");
    let (_, memory) = fly(&["control.law=deadband", "end.max_time_s=4", &event]);
    for firing in &memory.firings {
        let period = if firing.t_ns < ticks(2.0) { ticks(0.25) } else { ticks(0.125) };
        assert_eq!(firing.t_ns % period, 0, "a firing off the grid at {} ns", firing.t_ns);
        assert!(firing.duration_ns.unwrap() <= period, "{firing:?}");
    }
}

#[test]
fn an_operator_set_on_a_period_start_follows_that_instants_sample() {
    // The operator's command is applied where the flight stands, after the instant: the
    // sample of 2.0 s was taken with the old period, the next comes on the new grid.
    let mut sim = Sim::new(scenario(&["end.max_time_s=3"]));
    let mut memory = MemoryRecorder::default();
    sim.advance_to(ticks(2.0), &mut memory);
    assert_eq!(sim.t_ns(), ticks(2.0));
    let set =
        Command::Set { key: KeyPath::parse("control.period_s").unwrap(), value: SetValue::new("0.125") };
    sim.apply(set, &mut memory).unwrap();
    sim.run(&mut memory);
    let starts: Vec<i64> =
        roll_firings(&memory).iter().map(|f| f.t_ns).filter(|&t| t >= ticks(2.0)).collect();
    assert_eq!(starts[..3], [ticks(2.0), ticks(2.125), ticks(2.25)]);
    assert_ledger_balances(&sim);
}

#[test]
fn a_set_of_control_law_takes_command_at_its_instant() {
    let off = "events=[{time_s = 20.0, action = \"set\", key = \"control.law\", value = \"off\"}]";
    let (sim, memory) = fly(&["end.max_time_s=40", off]);
    assert_eq!(sim.control_mode(), ControlMode::Off);
    assert!(memory.firings.iter().any(|f| f.t_ns < ticks(20.0)));
    assert!(memory.firings.iter().all(|f| f.t_ns < ticks(20.0)), "the Bellman law kept firing after the set");
}

#[test]
fn an_operator_set_takes_effect_at_the_boundary_and_a_frozen_key_is_refused() {
    let mut sim = Sim::new(scenario(&["end.max_time_s=40"]));
    let mut memory = MemoryRecorder::default();
    sim.advance_to(ticks(10.0) + 123, &mut memory);
    let t = sim.t_ns();
    let set = Command::Set { key: KeyPath::parse("control.a_alpha").unwrap(), value: SetValue::new("8.0") };
    sim.apply(set, &mut memory).unwrap();
    assert_eq!(sim.config().control.law_values.get("control.a_alpha"), 8.0);
    let frozen =
        Command::Set { key: KeyPath::parse("entry.alpha_rad").unwrap(), value: SetValue::new("0.1") };
    assert!(sim.apply(frozen, &mut memory).is_err());
    assert_eq!(sim.journal().len(), 1);
    assert_eq!(sim.journal()[0].t_ns, t);
}

#[test]
fn attitude_keys_cannot_be_set_during_a_run_and_the_gate_is_checked() {
    let s = scenario(&[]);
    for (key, value) in [("attitude.model", "\"rigid_body\""), ("attitude.transverse_gate_rad", "0.3")] {
        let set = descent_core::config::Reconfigurable::with_set(
            &s,
            &KeyPath::parse(key).unwrap(),
            &SetValue::new(value),
        );
        assert!(set.is_err(), "{key}");
    }
    let overrides = [Override::parse("attitude.transverse_gate_rad=0").unwrap()];
    assert!(load("bakry2022", &overrides).is_err());
}
