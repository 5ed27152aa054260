//! Malfunctions flown by the simulation on the paper's case: each trigger starts its
//! malfunction at the tick it names, each action does to the flight what its equivalent
//! does by other means, and a non-recoverable jet stays broken.

use std::sync::Arc;

use super::*;
use crate::config::{Config, Event};
use crate::integrate::ticks;
use crate::malfunction::{Comparison, Condition, Malfunction, Quantity, Sensor, Trigger};
use crate::motion::Paper;
use crate::reference;

type PaperSim = Sim<Paper, Config>;

fn malfunction(id: &str, trigger: Trigger, actions: Vec<FaultAction>) -> Malfunction {
    Malfunction { id: id.into(), trigger, actions, recoverable: true, expect: Default::default() }
}

fn flying(malfunctions: Vec<Malfunction>, edit: impl FnOnce(&mut Config)) -> Config {
    let mut config = reference::bakry2022();
    config.malfunctions = Arc::new(malfunctions);
    edit(&mut config);
    config
}

fn fly(config: Config) -> (PaperSim, MemoryRecorder) {
    let mut sim = PaperSim::new(config);
    let mut memory = MemoryRecorder::default();
    sim.run(&mut memory);
    (sim, memory)
}

fn short(c: &mut Config) {
    c.end.max_time_ns = ticks(60.0);
}

#[test]
fn a_timed_jet_failure_flies_as_the_scheduled_event_does() {
    let at = ticks(40.0);
    let (by_malfunction, memory) = fly(flying(
        vec![malfunction(
            "roll-off",
            Trigger::At { at_ns: at },
            vec![FaultAction::FailOff(JetId::RollMinus)],
        )],
        short,
    ));
    let (by_event, _) = fly(flying(vec![], |c| {
        short(c);
        c.events = Arc::new(vec![Event {
            at_ns: at,
            action: EventAction::FailOff(JetId::RollMinus),
            file_index: 0,
        }]);
    }));
    assert_eq!(by_malfunction.model_state(), by_event.model_state(), "bit for bit");
    assert_eq!(by_malfunction.malfunction_started_ns(0), Some(at));
    let reported =
        memory.log.iter().find(|l| l.text == "jet roll- failed off").expect("the hardware reports it");
    assert_eq!((reported.t_ns, reported.level), (at, Level::Warning));
    assert!(memory.log.iter().all(|l| !l.text.contains("roll-off")), "the trainee never sees the id");
}

#[test]
fn a_condition_starts_its_malfunction_at_the_first_step_end_where_it_holds() {
    let condition =
        Condition { quantity: Quantity::AltitudeM, comparison: Comparison::Below, threshold: 60_000.0 };
    let (sim, memory) = fly(flying(
        vec![malfunction("low", Trigger::When(condition), vec![FaultAction::StuckOn(JetId::RollPlus)])],
        |c| c.sample_every_ns = 0,
    ));
    let started = sim.malfunction_started_ns(0).expect("the descent passes 60 km");
    let index = memory.samples.iter().position(|s| s.t_ns == started).expect("a sample every step");
    assert!(memory.samples[index].state.altitude_m < 60_000.0);
    assert!(memory.samples[index - 1].state.altitude_m >= 60_000.0, "not a step later");
    assert!(sim.jets().get(JetId::RollPlus).is_on(), "stuck on from there");
    let stuck = memory.firings.iter().find(|f| f.jet == JetId::RollPlus && f.duration_ns.is_none()).unwrap();
    assert_eq!(stuck.t_ns, started);
}

#[test]
fn a_condition_that_holds_at_entry_starts_at_t_zero_and_one_that_never_holds_never_starts() {
    let holds = Condition { quantity: Quantity::AlphaRad, comparison: Comparison::AtLeast, threshold: 0.32 };
    let never = Condition { quantity: Quantity::Mach, comparison: Comparison::Above, threshold: 1e6 };
    let (sim, _) = fly(flying(
        vec![
            malfunction("entry", Trigger::When(holds), vec![FaultAction::FailOff(JetId::RollPlus)]),
            malfunction("never", Trigger::When(never), vec![FaultAction::FailOff(JetId::RollMinus)]),
        ],
        short,
    ));
    assert_eq!(sim.malfunction_started_ns(0), Some(0));
    assert_eq!(sim.malfunction_started_ns(1), None);
    assert_eq!(sim.jets().fault(JetId::RollMinus), JetFault::Nominal);
}

#[test]
fn an_after_trigger_starts_its_delay_after_the_one_it_follows_and_a_chain_without_delay_at_once() {
    let condition = Condition { quantity: Quantity::TimeS, comparison: Comparison::AtLeast, threshold: 10.0 };
    let (sim, _) = fly(flying(
        vec![
            malfunction(
                "second",
                Trigger::After { index: 1, delay_ns: ticks(2.5) },
                vec![FaultAction::StuckOn(JetId::TransversePlus)],
            ),
            malfunction("first", Trigger::When(condition), vec![FaultAction::FailOff(JetId::RollMinus)]),
            malfunction(
                "with-first",
                Trigger::After { index: 1, delay_ns: 0 },
                vec![FaultAction::FailOff(JetId::RollPlus)],
            ),
        ],
        short,
    ));
    let first = sim.malfunction_started_ns(1).unwrap();
    assert!(first >= ticks(10.0) && first < ticks(10.0) + ticks(0.01), "{first}");
    assert_eq!(sim.malfunction_started_ns(0), Some(first + ticks(2.5)), "a step lands on it");
    assert_eq!(sim.malfunction_started_ns(2), Some(first));
}

#[test]
fn the_operator_cannot_restore_a_jet_a_non_recoverable_malfunction_broke() {
    let mut broken =
        malfunction("broken", Trigger::At { at_ns: ticks(1.0) }, vec![FaultAction::StuckOn(JetId::RollPlus)]);
    broken.recoverable = false;
    let weak =
        malfunction("weak", Trigger::At { at_ns: ticks(1.0) }, vec![FaultAction::FailOff(JetId::RollMinus)]);
    let mut sim = PaperSim::new(flying(vec![broken, weak], short));
    let mut memory = MemoryRecorder::default();
    sim.advance_to(ticks(2.0), &mut memory);
    let restore = |jet| Command::SetJetFault { jet, fault: JetFault::Nominal };
    let refused = sim.apply(restore(JetId::RollPlus), &mut memory).unwrap_err();
    assert!(matches!(refused, CommandError::NotRecoverable));
    assert_eq!(refused.to_string(), "hardware failure: not recoverable");
    assert_eq!(sim.jets().fault(JetId::RollPlus), JetFault::StuckOn);
    // Isolating it is allowed (a stuck jet's valve closed), restoring the recoverable one too.
    sim.apply(Command::SetJetFault { jet: JetId::RollPlus, fault: JetFault::FailedOff }, &mut memory)
        .unwrap();
    sim.apply(restore(JetId::RollMinus), &mut memory).unwrap();
    assert_eq!(sim.jets().fault(JetId::RollMinus), JetFault::Nominal);
    assert!(sim.apply(restore(JetId::RollPlus), &mut memory).is_err(), "still broken");
}

/// Every jet, not only the first of the bank, stays broken (cargo-mutants: `1 << index`
/// turned into `1 >> index` locked roll+ alone and survived the test above).
#[test]
fn each_jet_a_non_recoverable_malfunction_broke_stays_broken() {
    for jet in JetId::ALL {
        let mut broken =
            malfunction("broken", Trigger::At { at_ns: ticks(1.0) }, vec![FaultAction::FailOff(jet)]);
        broken.recoverable = false;
        let mut sim = PaperSim::new(flying(vec![broken], short));
        sim.advance_to(ticks(2.0), &mut ());
        let refused = sim.apply(Command::SetJetFault { jet, fault: JetFault::Nominal }, &mut ());
        assert!(matches!(refused, Err(CommandError::NotRecoverable)), "{jet}");
        assert_eq!(sim.jets().fault(jet), JetFault::FailedOff, "{jet}");
    }
}

#[test]
fn a_sensor_bias_moves_what_the_law_reads_and_not_the_truth() {
    let bias = 0.05;
    let biased = flying(
        vec![malfunction(
            "alpha-bias",
            Trigger::At { at_ns: 0 },
            vec![FaultAction::Bias { sensor: Sensor::AlphaRad, offset: bias }],
        )],
        short,
    );
    // The law at t = 0 reads α0 + bias: what it commands a flight entering at α0 + bias.
    let mut sim = PaperSim::new(biased);
    sim.advance_to(0, &mut ());
    let mut entering = reference::bakry2022();
    entering.entry.alpha_rad += bias;
    let mut reference_sim = PaperSim::new(entering);
    reference_sim.advance_to(0, &mut ());
    let (seen, truth) = (sim.sample_now(), reference_sim.sample_now());
    assert_eq!(seen.commanded, truth.commanded);
    let mut unbiased = PaperSim::new(flying(vec![], short));
    unbiased.advance_to(0, &mut ());
    assert_ne!(seen.commanded, unbiased.sample_now().commanded);
    assert_eq!(seen.state.alpha_rad, reference::bakry2022().entry.alpha_rad, "the truth is not biased");
    assert_eq!(seen.sensed().alpha_rad, truth.state.alpha_rad);
    assert_eq!(seen.sensor_bias.alpha_rad, bias);
}

/// A scenario whose every `set` halves the control period (what the test needs of a set:
/// that the model is rebuilt).
#[derive(Clone)]
struct Settable(Config);

impl crate::config::Reconfigurable for Settable {
    type SetError = std::convert::Infallible;
    fn config(&self) -> &Config {
        &self.0
    }
    fn with_set(
        &self,
        _key: &crate::config::KeyPath,
        _value: &crate::config::SetValue,
    ) -> Result<Self, Self::SetError> {
        let mut changed = self.0.clone();
        changed.control.period_ns /= 2;
        Ok(Settable(changed))
    }
}

#[test]
fn a_density_shift_scales_the_dynamic_pressure_from_its_tick_and_survives_a_set() {
    let shift = malfunction(
        "dense",
        Trigger::At { at_ns: ticks(5.0) },
        vec![FaultAction::DensityScale { factor: 1.5 }],
    );
    let mut sim = Sim::<Paper, Settable>::new(Settable(flying(vec![shift], short)));
    sim.advance_to(ticks(5.0), &mut ());
    let nominal = sim.physics().model.clone();
    let x = *sim.state();
    let q = sim.environment().dynamic_pressure_pa;
    let mut unshifted = nominal.clone();
    unshifted.set_density_scale(1.0);
    assert!((q / unshifted.environment(&x).dynamic_pressure_pa - 1.5).abs() < 1e-14, "{q}");
    let set = Command::Set {
        key: crate::config::KeyPath::parse("control.period_s").unwrap(),
        value: crate::config::SetValue::new("0.5"),
    };
    sim.apply(set, &mut ()).unwrap();
    assert_eq!(sim.physics().model.density_scale(), 1.5, "a set rebuilds the model and keeps the shift");
}

#[test]
fn a_degraded_stuck_jet_pushes_as_a_jet_of_that_thrust() {
    let weak = |factor| {
        vec![malfunction(
            "weak",
            Trigger::At { at_ns: 0 },
            vec![
                FaultAction::StuckOn(JetId::RollPlus),
                FaultAction::Degrade { jet: JetId::RollPlus, factor },
            ],
        )]
    };
    let off = |c: &mut Config| {
        short(c);
        c.control.mode = ControlMode::Off;
    };
    let (degraded, _) = fly(flying(weak(0.5), off));
    let (halved, _) = fly(flying(weak(1.0), |c| {
        off(c);
        c.thrusters.roll.thrust_n *= 0.5;
    }));
    let (a, b) = (degraded.state(), halved.state());
    assert!((a.roll_rate_rad_s - b.roll_rate_rad_s).abs() <= 1e-12 * b.roll_rate_rad_s.abs(), "{a:?} {b:?}");
    let impulse = |sim: &PaperSim| sim.jets().get(JetId::RollPlus).impulse_n_s;
    assert!((impulse(&degraded) - impulse(&halved)).abs() <= 1e-12 * impulse(&halved));
}
