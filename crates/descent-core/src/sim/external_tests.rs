//! The external law flown through a port: an answer the built-in law would give flies the
//! same flight to the bit, a tape replays it, and each fault policy acts as it says.

use super::*;
use crate::config::Config;
use crate::control::external::{FaultPolicy, LawFault, LawPort, LawReply, LawRequest, TapePort};
use crate::control::{BellmanLaw, Demand, LawKind};
use crate::motion::Paper;
use crate::reference;

type PaperSim = Sim<Paper, Config>;

/// The paper's law outside the engine, failing from period `fail_at` on if asked to.
struct OutsideBellman {
    law: BellmanLaw,
    fail_at: Option<u64>,
    asked: u64,
}

impl OutsideBellman {
    fn new(config: &Config, fail_at: Option<u64>) -> Self {
        let law = match LawKind::Bellman.build(&config.control.law_values) {
            crate::control::Law::Bellman(law) => law,
            _ => unreachable!("the Bellman kind builds the Bellman law"),
        };
        Self { law, fail_at, asked: 0 }
    }
}

impl LawPort for OutsideBellman {
    fn step(&mut self, request: &LawRequest) -> Result<LawReply, LawFault> {
        self.asked += 1;
        assert_eq!(request.seq, self.asked, "periods are numbered 1, 2, …");
        if self.fail_at.is_some_and(|n| request.seq >= n) {
            return Err(LawFault::Failed("the law died".into()));
        }
        let demand = Demand::Signals(self.law.signals(&request.state));
        Ok(LawReply { demand, log: vec![("u_alpha".into(), -self.law.k_alpha * request.state.alpha_rad)] })
    }
}

fn external(fault: FaultPolicy) -> Config {
    let mut config = reference::bakry2022();
    config.control.mode = ControlMode::External;
    config.control.law_fault = fault;
    config
}

fn fly(config: Config, port: Option<Box<dyn LawPort + Send>>) -> (PaperSim, MemoryRecorder) {
    let mut sim = PaperSim::new(config);
    if let Some(port) = port {
        sim.connect_law(port);
    }
    let mut memory = MemoryRecorder::default();
    sim.run(&mut memory);
    (sim, memory)
}

#[test]
fn the_papers_law_outside_flies_the_same_flight_to_the_bit() {
    let config = external(FaultPolicy::Abort);
    let (outside, _) = fly(config.clone(), Some(Box::new(OutsideBellman::new(&config, None))));
    let (inside, _) = fly(reference::bakry2022(), None);
    let (a, b) = (outside.summary(), inside.summary());
    assert_eq!(a.end_reason, RunEnd::PARACHUTE);
    assert_eq!(a.alpha_end_rad.to_bits(), b.alpha_end_rad.to_bits());
    assert_eq!(a.omega_x_end_rad_s.to_bits(), b.omega_x_end_rad_s.to_bits());
    assert_eq!(a.pulses, b.pulses);
    assert_eq!(a.propellant_kg.to_bits(), b.propellant_kg.to_bits());
    // An outside law has no gains the engine knows: no averaged prediction.
    assert_eq!(a.alpha_avg_end_rad, None);
    assert_eq!(outside.law_tape().len() as u64, outside.law_tape().last().unwrap().seq);
}

#[test]
fn a_tape_flies_the_flight_again_without_the_law() {
    let config = external(FaultPolicy::Abort);
    let (flown, memory) = fly(config.clone(), Some(Box::new(OutsideBellman::new(&config, None))));
    let tape = TapePort::new(flown.law_tape().to_vec());
    let (replayed, again) = fly(config, Some(Box::new(tape)));
    assert_eq!(again.samples, memory.samples);
    assert_eq!(replayed.summary(), flown.summary());
}

#[test]
fn a_fault_under_abort_ends_the_flight_as_a_law_fault() {
    let config = external(FaultPolicy::Abort);
    let (sim, _) = fly(config.clone(), Some(Box::new(OutsideBellman::new(&config, Some(10)))));
    let summary = sim.summary();
    assert_eq!(summary.end_reason, RunEnd::LawFault);
    assert!(summary.error.as_deref().unwrap().contains("the law died"), "{summary:?}");
    // Period 10 starts at 9 × 0.25 s.
    assert_eq!(sim.t_ns(), crate::integrate::ticks(2.25));
    assert_eq!(sim.law_tape().last().unwrap().answer, Err("the law died".into()));
}

#[test]
fn a_fault_under_hold_keeps_the_last_demand_and_under_fallback_the_bellman_law_takes_over() {
    let config = external(FaultPolicy::Hold);
    let (held, memory) = fly(config.clone(), Some(Box::new(OutsideBellman::new(&config, Some(10)))));
    assert_eq!(held.summary().end_reason, RunEnd::PARACHUTE);
    assert!(memory.log.iter().any(|l| l.level == Level::Warning && l.text.contains("holds")));
    assert_eq!(held.law_tape().len(), 10, "the law is not asked again after its fault");

    let config = external(FaultPolicy::Fallback);
    let (fallen_back, memory) = fly(config.clone(), Some(Box::new(OutsideBellman::new(&config, Some(10)))));
    assert_eq!(fallen_back.control_mode(), ControlMode::BELLMAN);
    assert!(memory.log.iter().any(|l| l.text.contains("bellman law takes over")));
    assert!(fallen_back.summary().alpha_end_rad.abs() < 0.1);
}

#[test]
fn no_law_connected_is_a_fault_at_the_first_period() {
    let (sim, _) = fly(external(FaultPolicy::Abort), None);
    assert_eq!(sim.summary().end_reason, RunEnd::LawFault);
    assert_eq!(sim.t_ns(), 0);
}

/// A law that waits for ever is the driver's to time out; an interrupt while waiting ends
/// the flight as interrupted, at the period's start.
#[test]
fn an_interrupt_while_waiting_ends_the_flight_as_interrupted() {
    struct Interrupted;
    impl LawPort for Interrupted {
        fn step(&mut self, _: &LawRequest) -> Result<LawReply, LawFault> {
            Err(LawFault::Interrupted)
        }
    }
    let (sim, _) = fly(external(FaultPolicy::Abort), Some(Box::new(Interrupted)));
    assert_eq!(*sim.status(), Status::Ended(EndReason::Interrupted));
    assert!(sim.law_tape().is_empty());
}
